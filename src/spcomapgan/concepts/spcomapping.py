"""SpCoMapping (docs/method.md#spcomapping): the simple concept model with every free cell a latent concept.

A Potts MRF over the free cells (:class:`~spcomapgan.concepts.potts.PottsSampler`) smooths
the concepts through free space; walls block it.
"""

from __future__ import annotations

import numpy as np

from spcomapgan.concepts.base import (
    ConceptLabelSampler,
    HomeData,
    set_modality_weights,
    check_init,
    concept_log_likelihood,
    init_labels,
    log_dirichlet,
    sample_parameters,
    set_mixture_params,
)
from spcomapgan.concepts.potts import PottsSampler
from spcomapgan.core.checks import as_rng, check_random_state, float_param, int_param, single_thread_blas
from spcomapgan.core.geodesic import geodesic_seeds
from spcomapgan.core.grid import FREE

__all__ = ["SpCoMapping"]


class SpCoMapping(ConceptLabelSampler):
    """SpCoMapping (docs/method.md#spcomapping): the simple model with every free cell a latent concept.

    ``log p(z_i = l | rest) = log pi_l + [F_i . log theta_l + S_i . log w_l] +
    gamma * #{4-neighbours j of i with z_j = l}``; the bracket only on observed cells.
    Occupied and unknown cells are not variables and contribute nothing (walls block the
    smoothing); unobserved free cells have only the prior and the neighbour term.
    Observations on non-free cells are dropped (``n_dropped_``).

    Each sweep: the two checkerboard colours in turn (:class:`PottsSampler`, exact,
    vectorised), then ``pi ~ Dir(alpha + n_l)`` (``n_l`` over all free cells),
    ``theta_l ~ Dir(chi + sum F_i)``, ``w_l ~ Dir(beta + sum S_i)`` (observed cells with
    ``z_i = l``).

    Args:
        n_concepts: ``L`` (SpCoMapping used 120).
        alpha: per-concept Dirichlet concentration of ``pi``; huge (default ``1e5``) keeps
            ``pi`` near uniform, as in SpCoMapping.
        chi, beta: Dirichlet concentrations of ``theta_l``, ``w_l`` (reference 1.0, 0.1).
        gamma: neighbour coupling (reference 2.1).
        n_sweeps: Gibbs sweeps.
        init: initial labels of the observed cells, ``"kmeans++"`` or ``"random"``.
        init_unobserved: initial labels of the unobserved free cells: ``"random"``
            (uniform; the chain starts from scratch) or ``"nearest"`` (the initial label of
            the geodesically nearest observed cell through free space, ties to the lowest
            label; cells no observation reaches stay random). Single-site Gibbs removes
            the domains of a random start only slowly (a flat domain wall across a room
            survives hundreds of sweeps), so ``"nearest"`` reaches a smooth map in far
            fewer sweeps; both run the same exact sampler afterwards.
        word_weight, feature_weight: multiply the word and image-feature counts in the
            likelihood (modality weights, > 0; docs/method.md#modality-weights).
        random_state: int seed, ``numpy.random.Generator`` or ``None``.

    Fitted: ``labels_`` ``(H, W)`` int16 (concept per free cell, final sample, ``-1``
    elsewhere), ``pi_``, ``theta_``, ``w_`` (+ ``log_*``), ``n_cells_``,
    ``feature_counts_``, ``word_counts_``, ``sampler_`` (the :class:`PottsSampler` with
    the final potentials), ``observed_cells_`` (flat indices of the observed free
    cells), ``n_dropped_``, ``vocabulary_``, ``occupancy_``. :meth:`cell_posterior`: the
    exact conditional of each free cell's concept given its neighbours under the final
    state (the sampler interface: :mod:`spcomapgan.concepts.base`).
    """

    def __init__(
        self,
        n_concepts: int = 120,
        alpha: float = 1e5,
        chi: float = 1.0,
        beta: float = 0.1,
        gamma: float = 2.1,
        n_sweeps: int = 100,
        init: str = "kmeans++",
        init_unobserved: str = "random",
        word_weight: float = 1.0,
        feature_weight: float = 1.0,
        random_state=None,
    ) -> None:
        set_modality_weights(self, feature_weight, word_weight)
        set_mixture_params(self, n_concepts, alpha, chi, beta)
        self.gamma = float_param("gamma", gamma, strict=False, maximum=150.0)
        self.n_sweeps = int_param("n_sweeps", n_sweeps, 0)
        self.init = check_init(init)
        if init_unobserved not in ("random", "nearest"):
            raise ValueError(f"init_unobserved: expected 'random' or 'nearest', got {init_unobserved!r}")
        self.init_unobserved = init_unobserved
        check_random_state(random_state)
        self.random_state = random_state

    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "SpCoMapping":
        """Run the sampler on one home's observations (see the class docstring); returns ``self``."""
        with single_thread_blas():
            return self._fit(occupancy, F, S, observed, vocabulary, random_state)

    def _fit(self, occupancy, F, S, observed, vocabulary, random_state) -> "SpCoMapping":
        data = HomeData(occupancy, F, S, observed, vocabulary).weighted(self.feature_weight, self.word_weight)
        rng = as_rng(self.random_state if random_state is None else random_state)
        L = self.n_concepts
        on_free = data.free_flat[data.cells]
        self.n_dropped_ = int((~on_free).sum())
        cells = data.cells[on_free]
        Fo, So = data.F[on_free], data.S[on_free]
        sampler = PottsSampler(data.occupancy, L, self.gamma, dense_cells=cells)
        dense_pos = np.flatnonzero(sampler.dense_row >= 0)  # free-cell positions of the dense rows
        order = sampler.dense_row[dense_pos]
        obs_pos = np.empty(cells.size, dtype=np.intp)
        obs_pos[order] = dense_pos  # position of dense row r

        z = rng.integers(L, size=sampler.N).astype(np.intp)
        z[obs_pos] = init_labels(self.init, Fo, So, L, rng)
        if self.init_unobserved == "nearest" and cells.size:
            seeds = np.full(data.occupancy.size, -1, dtype=np.int16)
            seeds[cells] = z[obs_pos]
            _, near = geodesic_seeds(data.occupancy == FREE, seeds.reshape(data.shape))
            near = near.reshape(-1)[sampler.cells]
            z = np.where(near >= 0, near, z).astype(np.intp)
        params = sample_parameters(rng, z[obs_pos], Fo, So, L, self.alpha, self.chi, self.beta, pi=False)
        n = np.bincount(z, minlength=L).astype(np.float64)
        log_pi = log_dirichlet(rng, self.alpha + n)
        for _ in range(self.n_sweeps):
            log_theta, log_w = params[1], params[2]
            sampler.set_potentials(log_pi, concept_log_likelihood(Fo, So, log_theta, log_w))
            z = sampler.sweep(z, rng)
            n = np.bincount(z, minlength=L).astype(np.float64)
            log_pi = log_dirichlet(rng, self.alpha + n)
            params = sample_parameters(rng, z[obs_pos], Fo, So, L, self.alpha, self.chi, self.beta, pi=False)
        _, log_theta, log_w, _, fc, wc = params
        sampler.set_potentials(log_pi, concept_log_likelihood(Fo, So, log_theta, log_w))
        self.sampler_ = sampler
        self.shape_ = data.shape
        self.vocabulary_ = data.vocabulary
        self.observed_cells_ = cells
        self.log_pi_, self.log_theta_, self.log_w_ = log_pi, log_theta, log_w
        self.pi_, self.theta_, self.w_ = np.exp(log_pi), np.exp(log_theta), np.exp(log_w)
        self.n_cells_ = np.bincount(z, minlength=L).astype(np.int64)
        self.feature_counts_, self.word_counts_ = fc, wc
        self.occupancy_ = data.occupancy
        self.labels_ = sampler.to_grid(z)
        return self

    def _free_posterior(self) -> np.ndarray:
        """``(n_free, L)``: the exact conditional of each free cell's concept given the rest of the final state."""
        self._check_fitted()
        # the sampler's variables are the free cells in raster order, the rows asked for
        return self.sampler_.conditional(self.sampler_.from_grid(self.labels_))

    def sweep(self, labels=None, random_state=None, n_sweeps: int = 1) -> np.ndarray:
        """Checkerboard label sweeps under the fitted parameters (grid in, grid out)."""
        self._check_fitted()
        z = self.sampler_.from_grid(self.labels_ if labels is None else labels)
        return self.sampler_.to_grid(self.sampler_.sweep(z, random_state, n_sweeps))

    def sweep_loop(self, labels=None, random_state=None, order: str = "raster", n_cells: int | None = None):
        """The per-cell reference loop of :meth:`sweep` (see :meth:`PottsSampler.sweep_loop`)."""
        self._check_fitted()
        z = self.sampler_.from_grid(self.labels_ if labels is None else labels)
        return self.sampler_.to_grid(self.sampler_.sweep_loop(z, random_state, order, n_cells))

