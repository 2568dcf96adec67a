"""The alternative simple model of spatial concepts (docs/method.md#simple-concept-model).

A multinomial mixture over the observed cells, Gibbs-sampled; SpCoMapGAN's burn-in
(:mod:`spcomapgan.concepts.spcomapgan`) and the building block of the other samplers.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

from spcomapgan.concepts.base import (
    HomeData,
    check_init,
    concept_log_likelihood,
    fitted_place_names,
    init_labels,
    sample_parameters,
    sample_rows,
    set_mixture_params,
)
from spcomapgan.core.checks import as_rng, check_random_state, int_param, single_thread_blas
from spcomapgan.core.grid import NO_LABEL

__all__ = ["SimpleConceptModel"]


class SimpleConceptModel:
    """The alternative simple model of spatial concepts (docs/method.md#simple-concept-model).

    Concepts ``l = 1..L``; ``pi ~ Dir(alpha)``, ``theta_l ~ Dir(chi)``, ``w_l ~ Dir(beta)``;
    each observed cell ``i`` has a concept ``c_i`` with ``F_i ~ Mult(theta_{c_i})`` and
    ``S_i ~ Mult(w_{c_i})``. Unobserved cells carry no information and get no label.

    Gibbs sampler: initial assignments (``init``), parameters given them, then
    ``n_sweeps`` times: every ``c_i`` from ``log pi_l + F_i . log theta_l + S_i . log w_l``
    (vectorised over cells), then ``pi ~ Dir(alpha + n_l)``,
    ``theta_l ~ Dir(chi + sum F_i)``, ``w_l ~ Dir(beta + sum S_i)`` (sums over ``c_i = l``).

    Args:
        n_concepts: ``L``.
        alpha: Dirichlet concentration of ``pi`` (per concept; scalar or ``(L,)``).
        chi: Dirichlet concentration of ``theta_l`` (image features).
        beta: Dirichlet concentration of ``w_l`` (words).
        n_sweeps: Gibbs sweeps (0: initialisation only).
        init: ``"kmeans++"`` (D^2-seeded nearest seed on normalised histograms) or
            ``"random"`` (uniform) initial assignments.
        random_state: int seed, ``numpy.random.Generator`` or ``None``.

    Fitted attributes: ``assignments_`` ``(M,)`` concept of each observed cell,
    ``observed_cells_`` ``(M,)`` their flat indices, ``pi_`` ``(L,)``, ``theta_``
    ``(L, K)``, ``w_`` ``(L, V)`` (and ``log_pi_``, ``log_theta_``, ``log_w_``),
    ``n_cells_`` ``(L,)``, ``feature_counts_`` ``(L, K)``, ``word_counts_`` ``(L, V)`` (the
    statistics of the final assignments that the final parameters were drawn from),
    ``shape_``, ``vocabulary_``.
    """

    def __init__(
        self,
        n_concepts: int = 10,
        alpha: float = 1.0,
        chi: float = 1.0,
        beta: float = 0.1,
        n_sweeps: int = 100,
        init: str = "kmeans++",
        random_state=None,
    ) -> None:
        set_mixture_params(self, n_concepts, alpha, chi, beta)
        self.n_sweeps = int_param("n_sweeps", n_sweeps, 0)
        self.init = check_init(init)
        check_random_state(random_state)
        self.random_state = random_state

    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "SimpleConceptModel":
        """Run the Gibbs sampler on one home's observations; returns ``self``."""
        data = HomeData(occupancy, F, S, observed, vocabulary)
        rng = as_rng(self.random_state if random_state is None else random_state)
        with single_thread_blas():
            self.fit_data(data, rng)
        return self

    def fit_data(self, data: HomeData, rng: np.random.Generator) -> "SimpleConceptModel":
        """:meth:`fit` on validated ``data``, drawing from ``rng`` (the caller sets the BLAS threads)."""
        L = self.n_concepts
        z = init_labels(self.init, data.F, data.S, L, rng)
        params = sample_parameters(rng, z, data.F, data.S, L, self.alpha, self.chi, self.beta)
        for _ in range(self.n_sweeps):
            log_pi, log_theta, log_w = params[:3]
            logits = log_pi + concept_log_likelihood(data.F, data.S, log_theta, log_w)
            z = sample_rows(logits, rng.random(data.M))
            params = sample_parameters(rng, z, data.F, data.S, L, self.alpha, self.chi, self.beta)
        self._set_state(data, z, params)
        return self

    def _set_state(self, data: HomeData, z, params) -> None:
        log_pi, log_theta, log_w, n, fc, wc = params
        self.shape_ = data.shape
        self.vocabulary_ = data.vocabulary
        self.observed_cells_ = data.cells
        self.assignments_ = z.astype(np.intp)
        self.log_pi_, self.log_theta_, self.log_w_ = log_pi, log_theta, log_w
        self.pi_, self.theta_, self.w_ = np.exp(log_pi), np.exp(log_theta), np.exp(log_w)
        self.n_cells_ = n.astype(np.int64)
        self.feature_counts_, self.word_counts_ = fc, wc
        self._free_flat = data.free_flat

    def _check_fitted(self) -> None:
        if not hasattr(self, "assignments_"):
            raise RuntimeError(f"{type(self).__name__} is not fitted yet: call fit(...) first")

    def log_posterior(self, F, S, pi=None) -> np.ndarray:
        """``(M, L)`` normalised log posterior of the concept of cells with counts ``F``, ``S``."""
        self._check_fitted()
        F = np.atleast_2d(np.asarray(F, dtype=np.float64))
        S = np.atleast_2d(np.asarray(S, dtype=np.float64))
        if F.shape[1] != self.theta_.shape[1] or S.shape[1] != self.w_.shape[1] or F.shape[0] != S.shape[0]:
            raise ValueError(
                f"F, S: expected (M, {self.theta_.shape[1]}) and (M, {self.w_.shape[1]}), got {F.shape}, {S.shape}"
            )
        if pi is None:
            log_pi = self.log_pi_
        else:
            pi = np.asarray(pi, dtype=np.float64)
            if pi.shape != (self.n_concepts,) or (pi < 0).any() or pi.sum() <= 0:
                raise ValueError(f"pi: expected {self.n_concepts} non-negative weights, got shape {pi.shape}")
            with np.errstate(divide="ignore"):
                log_pi = np.log(pi / pi.sum())
        lp = log_pi + concept_log_likelihood(F, S, self.log_theta_, self.log_w_)
        return lp - logsumexp(lp, axis=1, keepdims=True)

    def posterior(self, F, S, pi=None) -> np.ndarray:
        """``(M, L)`` posterior ``p(c_i = l | F_i, S_i)`` under ``pi`` (default: ``pi_``)."""
        return np.exp(self.log_posterior(F, S, pi))

    def predict(self) -> np.ndarray:
        """``(H, W)`` int16 grid: the concept of each observed free cell, ``-1`` elsewhere."""
        self._check_fitted()
        out = np.full(self.shape_[0] * self.shape_[1], NO_LABEL, dtype=np.int16)
        out[self.observed_cells_] = self.assignments_
        out[~self._free_flat] = NO_LABEL
        return out.reshape(self.shape_)

    def place_names(self, place_words) -> list[str]:
        """Most probable place-name word of each concept (see :func:`~spcomapgan.concepts.alignment.concept_place_names`)."""
        self._check_fitted()
        return fitted_place_names(self.word_counts_, self.vocabulary_, place_words)
