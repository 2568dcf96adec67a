"""SpCoA (docs/method.md#spcoa): spatial concepts over position Gaussians, image features and words.

The position-Gaussian baseline: a NIW prior on each position component; the Gaussians
ignore walls.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

from spcomapgan.concepts.base import (
    MAX_LABELS,
    ConceptLabelSampler,
    HomeData,
    set_modality_weights,
    check_init,
    concentration,
    concept_log_likelihood,
    init_labels,
    log_dirichlet,
    sample_parameters,
    sample_rows,
)
from spcomapgan.core.checks import as_rng, check_random_state, float_param, int_param, single_thread_blas
from spcomapgan.core.grid import FREE, NO_LABEL

__all__ = ["SpCoA"]


def _sample_niw(rng, n, sx, sxx, m0, kappa0, nu0, Psi0):
    """Batched draws ``(mu_k, Sigma_k)`` from NIW posteriors given counts ``n`` ``(K,)``,
    sums ``sx`` ``(K, d)`` and scatter sums ``sxx`` ``(K, d, d)`` (``sum x x^T``)."""
    K, d = sx.shape
    kn = kappa0 + n
    nun = nu0 + n
    mn = (kappa0 * m0 + sx) / kn[:, None]
    # Psi_n = Psi0 + sum x x^T + kappa0 m0 m0^T - kappa_n m_n m_n^T
    Psin = Psi0 + sxx + kappa0 * np.outer(m0, m0)[None] - kn[:, None, None] * np.einsum("ki,kj->kij", mn, mn)
    Psin = 0.5 * (Psin + np.swapaxes(Psin, 1, 2))
    # Sigma ~ IW(Psi_n, nu_n)  <=>  Sigma^-1 ~ W(Psi_n^-1, nu_n)  (Bartlett decomposition)
    Lw = np.linalg.cholesky(np.linalg.inv(Psin))
    A = np.zeros((K, d, d))
    tri = np.tril_indices(d, -1)
    A[:, tri[0], tri[1]] = rng.standard_normal((K, tri[0].size))
    dfs = nun[:, None] - np.arange(d)[None]
    A[:, np.arange(d), np.arange(d)] = np.sqrt(rng.chisquare(dfs))
    LA = Lw @ A
    prec = LA @ np.swapaxes(LA, 1, 2)
    Sigma = np.linalg.inv(prec)
    Sigma = 0.5 * (Sigma + np.swapaxes(Sigma, 1, 2))
    chol = np.linalg.cholesky(Sigma / kn[:, None, None])
    mu = mn + np.einsum("kij,kj->ki", chol, rng.standard_normal((K, d)))
    return mu, Sigma


def _gauss_logpdf(x, mu, Sigma) -> np.ndarray:
    """``(n, K)`` log densities of points ``x`` ``(n, d)`` under ``K`` Gaussians."""
    d = x.shape[1]
    chol = np.linalg.cholesky(Sigma)  # (K, d, d)
    diff = x[None] - mu[:, None]  # (K, n, d)
    sol = np.linalg.solve(chol, np.swapaxes(diff, 1, 2))  # (K, d, n)
    maha = (sol**2).sum(axis=1)  # (K, n)
    logdet = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
    return (-0.5 * (maha + logdet[:, None] + d * np.log(2.0 * np.pi))).T


class SpCoA(ConceptLabelSampler):
    """SpCoA baseline (docs/method.md#spcoa): concepts over position Gaussians, features and words.

    Generative model per observed cell ``t`` (position ``x_t``: the cell centre
    ``((row + 0.5) * cell_size, (col + 0.5) * cell_size)``):
    ``c_t ~ Cat(pi)``, ``k_t ~ Cat(phi_{c_t})``, ``x_t ~ N(mu_{k_t}, Sigma_{k_t})``,
    ``F_t ~ Mult(theta_{c_t})``, ``S_t ~ Mult(w_{c_t})``; ``pi ~ Dir(alpha)``,
    ``phi_c ~ Dir(gamma_pos)``, ``(mu_k, Sigma_k) ~ NIW(m0, kappa0, nu0, Psi0)``,
    ``theta_c ~ Dir(chi)``, ``w_c ~ Dir(beta)``.

    Gibbs sweep (vectorised over observations): ``(c_t, k_t)`` jointly (blocked) from
    ``log pi_c + log phi_ck + log N(x_t | mu_k, Sigma_k) + F_t . log theta_c + S_t . log w_c``,
    then every parameter from its conjugate posterior (``mu_k, Sigma_k`` from the NIW
    posterior). A free cell's label is ``argmax_c pi_c sum_k phi_ck N(x | mu_k, Sigma_k)``
    (the Gaussians ignore walls).

    Args:
        n_concepts: ``C``; n_positions: ``K`` position components.
        alpha: Dirichlet concentration of ``pi``; gamma_pos: of each ``phi_c``.
        chi, beta: of ``theta_c`` and ``w_c``.
        m0: prior mean (``None``: the mean of the observed positions).
        kappa0: prior strength of the mean.
        nu0: prior degrees of freedom (``None``: ``d + 2`` = 4, the weakest with a mean).
        Psi0: ``(2, 2)`` prior scale or a number ``s`` for ``s * I`` (``None``: with
            ``s = (max(H, W) * cell_size / 16)**2 * (nu0 - 3)``, i.e. a prior mean
            covariance of a Gaussian with standard deviation 1/16 of the map).
        n_sweeps: Gibbs sweeps; cell_size: metres (or any unit) per cell.
        init: initial concepts (``"kmeans++"`` or ``"random"``); initial components are
            the nearest of ``K`` observed positions drawn at random.
        word_weight, feature_weight: multiply the word and image-feature counts in the
            likelihood (modality weights, > 0; docs/method.md#modality-weights).
        random_state: int seed, ``numpy.random.Generator`` or ``None``.

    Fitted: ``labels_`` ``(H, W)`` int16, ``concepts_`` / ``components_`` ``(M,)``,
    ``observed_cells_``, ``positions_`` ``(M, 2)``, ``pi_`` ``(C,)``, ``phi_`` ``(C, K)``,
    ``mu_`` ``(K, 2)``, ``Sigma_`` ``(K, 2, 2)``, ``theta_``, ``w_``, ``word_counts_``,
    ``feature_counts_``, ``vocabulary_``, ``occupancy_``. :meth:`cell_posterior`: ``p(c | x)``
    at each free cell's centre (the sampler interface: :mod:`spcomapgan.concepts.base`).
    """

    def __init__(
        self,
        n_concepts: int = 10,
        n_positions: int = 10,
        alpha: float = 1.0,
        gamma_pos: float = 1.0,
        m0=None,
        kappa0: float = 0.01,
        nu0: float | None = None,
        Psi0=None,
        chi: float = 1.0,
        beta: float = 0.1,
        n_sweeps: int = 100,
        cell_size: float = 1.0,
        init: str = "kmeans++",
        word_weight: float = 1.0,
        feature_weight: float = 1.0,
        random_state=None,
    ) -> None:
        set_modality_weights(self, feature_weight, word_weight)
        self.n_concepts = int_param("n_concepts", n_concepts, 1, MAX_LABELS)
        self.n_positions = int_param("n_positions", n_positions, 1, MAX_LABELS)
        self.alpha = concentration("alpha", alpha, self.n_concepts)
        self.gamma_pos = concentration("gamma_pos", gamma_pos, self.n_positions)
        self.chi = float_param("chi", chi)
        self.beta = float_param("beta", beta)
        if m0 is not None:
            m = np.asarray(m0, dtype=np.float64)
            if m.shape != (2,) or not np.isfinite(m).all():
                raise ValueError(f"m0: expected two finite numbers (row, col position) or None, got {m0!r}")
        self.m0 = m0
        self.kappa0 = float_param("kappa0", kappa0)
        if nu0 is not None:
            float_param("nu0", nu0, minimum=1.0)  # nu0 > d - 1 = 1
        self.nu0 = nu0
        if Psi0 is not None:
            if np.ndim(Psi0) == 0:
                float_param("Psi0", Psi0)
            else:
                P = np.asarray(Psi0, dtype=np.float64)
                if P.shape != (2, 2) or not np.allclose(P, P.T) or np.any(np.linalg.eigvalsh(P) <= 0):
                    raise ValueError("Psi0: expected a positive number or a symmetric positive-definite (2, 2) matrix")
        self.Psi0 = Psi0
        self.n_sweeps = int_param("n_sweeps", n_sweeps, 0)
        self.cell_size = float_param("cell_size", cell_size)
        self.init = check_init(init)
        check_random_state(random_state)
        self.random_state = random_state

    def _prior(self, X: np.ndarray, shape) -> tuple[np.ndarray, float, float, np.ndarray]:
        d = 2
        nu0 = float(d + 2) if self.nu0 is None else float(self.nu0)
        m0 = X.mean(axis=0) if self.m0 is None else np.asarray(self.m0, dtype=np.float64)
        if self.Psi0 is None:
            s = max(shape) * self.cell_size / 16.0
            Psi0 = (s * s) * max(nu0 - d - 1.0, 1.0) * np.eye(d)
        elif np.ndim(self.Psi0) == 0:
            Psi0 = float(self.Psi0) * np.eye(d)
        else:
            Psi0 = np.asarray(self.Psi0, dtype=np.float64)
        return m0, self.kappa0, nu0, Psi0

    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "SpCoA":
        """Run the sampler on one home's observations (see the class docstring); returns ``self``."""
        with single_thread_blas():
            return self._fit(occupancy, F, S, observed, vocabulary, random_state)

    def _fit(self, occupancy, F, S, observed, vocabulary, random_state) -> "SpCoA":
        data = HomeData(occupancy, F, S, observed, vocabulary).weighted(self.feature_weight, self.word_weight)
        rng = as_rng(self.random_state if random_state is None else random_state)
        C, K = self.n_concepts, self.n_positions
        X = self._cell_positions(data.cells, data.shape[1])
        M = data.M
        if M == 0:
            raise ValueError("observed: SpCoA needs at least one observed cell")
        m0, kappa0, nu0, Psi0 = self._prior(X, data.shape)
        Fo, So = data.F, data.S

        zc = init_labels(self.init, Fo, So, C, rng)
        centres = X[rng.choice(M, size=K, replace=M < K)]
        zk = np.argmin(((X[:, None] - centres[None]) ** 2).sum(axis=2), axis=1).astype(np.intp)

        def params(zc, zk):
            log_pi, log_theta, log_w, n, fc, wc = sample_parameters(rng, zc, Fo, So, C, self.alpha, self.chi, self.beta)
            nck = np.zeros((C, K))
            np.add.at(nck, (zc, zk), 1.0)
            log_phi = log_dirichlet(rng, self.gamma_pos + nck)
            onehot = np.zeros((M, K))
            onehot[np.arange(M), zk] = 1.0
            nk = onehot.sum(axis=0)
            sx = onehot.T @ X
            sxx = np.einsum("mk,mi,mj->kij", onehot, X, X)
            mu, Sigma = _sample_niw(rng, nk, sx, sxx, m0, kappa0, nu0, Psi0)
            return log_pi, log_theta, log_w, log_phi, mu, Sigma, fc, wc

        p = params(zc, zk)
        for _ in range(self.n_sweeps):
            log_pi, log_theta, log_w, log_phi, mu, Sigma = p[:6]
            ll_c = log_pi + concept_log_likelihood(Fo, So, log_theta, log_w)  # (M, C)
            ll_k = _gauss_logpdf(X, mu, Sigma)  # (M, K)
            logits = ll_c[:, :, None] + log_phi[None] + ll_k[:, None, :]
            flat = sample_rows(logits.reshape(M, C * K), rng.random(M))
            zc, zk = np.divmod(flat, K)
            p = params(zc, zk)
        log_pi, log_theta, log_w, log_phi, mu, Sigma, fc, wc = p

        self.shape_ = data.shape
        self.vocabulary_ = data.vocabulary
        self.observed_cells_ = data.cells
        self.positions_ = X
        self.concepts_, self.components_ = zc.astype(np.intp), zk.astype(np.intp)
        self.log_pi_, self.log_phi_, self.log_theta_, self.log_w_ = log_pi, log_phi, log_theta, log_w
        self.pi_, self.phi_ = np.exp(log_pi), np.exp(log_phi)
        self.theta_, self.w_ = np.exp(log_theta), np.exp(log_w)
        self.mu_, self.Sigma_ = mu, Sigma
        self.feature_counts_, self.word_counts_ = fc, wc
        self.prior_ = dict(m0=m0, kappa0=kappa0, nu0=nu0, Psi0=Psi0)
        self.occupancy_ = data.occupancy
        self.labels_ = self._label_grid(data.occupancy)
        return self

    def position_log_scores(self, positions) -> np.ndarray:
        """``(n, C)``: ``log pi_c + log sum_k phi_ck N(x | mu_k, Sigma_k)`` at ``positions`` ``(n, 2)``."""
        x = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        a = _gauss_logpdf(x, self.mu_, self.Sigma_)  # (n, K)
        top = a.max(axis=1, keepdims=True)
        with np.errstate(divide="ignore"):
            mix = np.log(np.exp(a - top) @ self.phi_.T) + top
        return mix + self.log_pi_

    def _cell_positions(self, cells: np.ndarray, W: int) -> np.ndarray:
        """``(n, 2)`` cell-centre positions ``((row + 0.5) * cell_size, (col + 0.5) * cell_size)`` of flat cells."""
        r, c = np.divmod(cells, W)
        return np.stack([(r + 0.5) * self.cell_size, (c + 0.5) * self.cell_size], axis=1)

    def _free_posterior(self) -> np.ndarray:
        """``(n_free, C)``: ``p(c | x)`` at each free cell's centre from the position Gaussians."""
        self._check_fitted()
        lp = self.position_log_scores(self._cell_positions(self._free_cells(), self.occupancy_.shape[1]))
        return np.exp(lp - logsumexp(lp, axis=1, keepdims=True))

    def _label_grid(self, occupancy) -> np.ndarray:
        H, W = occupancy.shape
        cells = np.flatnonzero(occupancy.reshape(-1) == FREE)
        out = np.full(H * W, NO_LABEL, dtype=np.int16)
        for start in range(0, cells.size, 65536):  # chunks of cells bound the memory
            cc = cells[start : start + 65536]
            out[cc] = np.argmax(self.position_log_scores(self._cell_positions(cc, W)), axis=1)
        return out.reshape(H, W)
