"""An exact, checkerboard-parallel Gibbs sampler of a Potts MRF over the free cells of a grid.

The label sweeps of SpCoMapping (:mod:`spcomapgan.concepts.spcomapping`) and of the MRF
refinement of SpCoMapGAN (:class:`~spcomapgan.concepts.spcomapgan.SpCoMapGANMRF`).
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

from spcomapgan.concepts.base import MAX_LABELS, check_grid, sample_rows
from spcomapgan.core.checks import as_rng, float_param, int_param
from spcomapgan.core.grid import FREE, NO_LABEL

__all__ = ["PottsSampler"]


class PottsSampler:
    """Exact Gibbs sampler of a Potts MRF over the ``FREE`` cells of an occupancy grid.

    ``p(z) ∝ prod_i exp(phi_i(z_i)) * prod_{i~j} exp(gamma [z_i = z_j])`` over
    4-neighbour pairs of free cells; occupied and unknown cells are not variables and
    add nothing, so smoothing never crosses a wall. The unary ``phi_i`` is
    ``log_prior`` (shared) plus, for the *dense* cells, a row of ``unary``.

    :meth:`sweep` updates the two checkerboard colours in turn (cells of one colour
    have no neighbour of their own colour, so updating all of them at once is an
    exact Gibbs step). Cells with only the shared prior are drawn in ``O(4)`` each:
    ``p(l) ∝ pi_l + pi_l (exp(gamma n_l) - 1)`` is a mixture of the prior and at most
    four neighbour labels, so one uniform picks either a neighbour's label (mass
    ``pi_l (e^{gamma n_l} - 1)``, split over the ``n_l`` neighbours that carry ``l``) or
    a label from the prior's CDF. Dense cells use the full ``L``-way logits.
    :meth:`sweep_loop` is the plain per-cell loop of the same conditionals (the
    reference for tests and the benchmark).

    Label vectors are ``(N,)`` int arrays over the free cells in raster order
    (:attr:`cells` holds their flat grid indices).
    """

    def __init__(self, occupancy, n_labels: int, gamma: float, dense_cells=None) -> None:
        occ = check_grid(occupancy)
        self.shape = occ.shape
        self.n_labels = int_param("n_labels", n_labels, 1, MAX_LABELS)
        self._gamma = float_param("gamma", gamma, strict=False, maximum=150.0)
        H, W = occ.shape
        free = occ == FREE
        self.cells = np.flatnonzero(free)
        N = self.N = int(self.cells.size)
        index = np.full((H + 2, W + 2), N, dtype=np.intp)  # N = "no free neighbour"
        index[1:-1, 1:-1][free] = np.arange(N)
        r, c = np.divmod(self.cells, W)
        r1, c1 = r + 1, c + 1
        self.neighbours = np.stack(
            [index[r1 - 1, c1], index[r1 + 1, c1], index[r1, c1 - 1], index[r1, c1 + 1]], axis=1
        )
        colour = (r + c) % 2
        self.colours = [np.flatnonzero(colour == 0), np.flatnonzero(colour == 1)]
        # dense cells: positions in 0..N-1 that have an own unary row
        self.dense_row = np.full(N, -1, dtype=np.intp)
        if dense_cells is not None:
            flat = np.asarray(dense_cells, dtype=np.intp).ravel()
            pos = np.full(H * W, -1, dtype=np.intp)
            pos[self.cells] = np.arange(N)
            p = pos[flat]
            if (p < 0).any():
                raise ValueError("dense_cells: every dense cell must be a FREE cell (flat index)")
            if np.unique(p).size != p.size:
                raise ValueError("dense_cells: duplicate cells")
            self.dense_row[p] = np.arange(p.size)
        self.n_dense = int((self.dense_row >= 0).sum())
        # per colour: the prior-only ("sparse") and the dense cells, their neighbours as
        # contiguous (4, n) arrays and their positions among the colour's uniforms
        self._split = []
        for cells in self.colours:
            d = self.dense_row[cells] >= 0
            sp, dn = np.flatnonzero(~d), np.flatnonzero(d)
            self._split.append(
                (
                    sp, cells[sp], np.ascontiguousarray(self.neighbours[cells[sp]].T),
                    dn, cells[dn], np.ascontiguousarray(self.neighbours[cells[dn]].T),
                )
            )
        self.set_potentials(np.zeros(self.n_labels), np.zeros((self.n_dense, self.n_labels)))

    def set_potentials(self, log_prior, unary=None) -> None:
        """Shared ``log_prior`` ``(L,)`` (need not be normalised) and dense rows ``unary`` ``(n_dense, L)``."""
        L = self.n_labels
        lp = np.asarray(log_prior, dtype=np.float64)
        if lp.shape != (L,) or np.isnan(lp).any() or np.isposinf(lp).any() or np.isneginf(lp).all():
            raise ValueError(f"log_prior: expected {L} values (not NaN/+inf, not all -inf), got shape {lp.shape}")
        if unary is None:
            unary = np.zeros((self.n_dense, L))
        un = np.asarray(unary, dtype=np.float64)
        if un.shape != (self.n_dense, L):
            raise ValueError(f"unary: expected shape ({self.n_dense}, {L}), got {un.shape}")
        if np.isnan(un).any() or np.isposinf(un).any():
            raise ValueError("unary: NaN or +inf values")
        self.log_prior = lp
        self.unary = un
        top = lp.max()
        self._pi_ext = np.append(np.exp(lp - top), 0.0)  # shared prior, label L = "none"
        self._cum_pi = np.cumsum(self._pi_ext[:L])
        self._dense_base = lp + un  # (n_dense, L)
        self.gamma = self._gamma

    @property
    def gamma(self) -> float:
        """The neighbour coupling (settable)."""
        return self._gamma

    @gamma.setter
    def gamma(self, value: float) -> None:
        self._gamma = float_param("gamma", value, strict=False, maximum=150.0)
        c = np.arange(1, 5)
        self._boost = np.append(0.0, np.expm1(self._gamma * c) / c)  # (e^{gamma n} - 1) / n, n = 0..4

    # ---------------------------------------------------------------- helpers
    def _ext(self, z) -> np.ndarray:
        z = np.asarray(z)
        if z.shape != (self.N,):
            raise ValueError(f"z: expected ({self.N},) labels of the free cells, got shape {z.shape}")
        if self.N and (z.min() < 0 or z.max() >= self.n_labels):
            raise ValueError(f"z: labels must lie in [0, {self.n_labels - 1}]")
        return np.append(z.astype(np.intp), self.n_labels)

    def to_grid(self, z, fill: int = NO_LABEL) -> np.ndarray:
        """``(H, W)`` int16 grid with ``z`` on the free cells and ``fill`` elsewhere."""
        out = np.full(self.shape[0] * self.shape[1], fill, dtype=np.int16)
        out[self.cells] = np.asarray(z)[: self.N]
        return out.reshape(self.shape)

    def from_grid(self, labels) -> np.ndarray:
        labels = np.asarray(labels)
        if labels.shape != self.shape:
            raise ValueError(f"labels: expected shape {self.shape}, got {labels.shape}")
        return labels.reshape(-1)[self.cells].astype(np.intp)

    def neighbour_counts(self, z) -> np.ndarray:
        """``(N, L)`` number of 4-neighbours with each label (diagnostics, tests)."""
        ze = self._ext(z)
        out = np.zeros((self.N, self.n_labels + 1))
        rows = np.arange(self.N)
        for d in range(4):
            out[rows, ze[self.neighbours[:, d]]] += 1.0
        return out[:, : self.n_labels]

    def conditional(self, z, cells=None) -> np.ndarray:
        """Exact ``(n, L)`` conditional distribution of the given cells' labels given the rest."""
        cells = np.arange(self.N) if cells is None else np.asarray(cells, dtype=np.intp)
        logits = np.broadcast_to(self.log_prior, (cells.size, self.n_labels)).copy()
        d = self.dense_row[cells]
        logits[d >= 0] += self.unary[d[d >= 0]]
        logits += self.gamma * self.neighbour_counts(z)[cells]
        return np.exp(logits - logsumexp(logits, axis=1, keepdims=True))

    def _update(self, ze: np.ndarray, colour: int, rng: np.random.Generator) -> None:
        L = self.n_labels
        u = rng.random(self.colours[colour].size)
        sp, c_sp, nb_sp, dn, c_dn, nb_dn = self._split[colour]
        if sp.size:
            zn = ze[nb_sp]  # (4, n) neighbour labels, L = no neighbour
            same = (zn[:, None, :] == zn[None, :, :]).sum(axis=1, dtype=np.intp)  # n_l of each neighbour's l
            cw = np.cumsum(self._pi_ext[zn] * self._boost[same], axis=0)  # neighbour masses, cumulative
            extra = cw[3]
            t = u[sp] * (extra + self._cum_pi[-1])
            j = (cw <= t).sum(axis=0)  # 0..3: that neighbour's label; 4: from the prior
            out = zn[np.minimum(j, 3), np.arange(sp.size)]
            rest = np.flatnonzero(j == 4)
            if rest.size:
                out[rest] = np.minimum(np.searchsorted(self._cum_pi, t[rest] - extra[rest], side="right"), L - 1)
            ze[c_sp] = out
        if dn.size:
            zn = ze[nb_dn]
            logits = np.zeros((dn.size, L + 1))
            logits[:, :L] = self._dense_base[self.dense_row[c_dn]]
            rows = np.arange(dn.size)
            for d in range(4):
                logits[rows, zn[d]] += self.gamma
            ze[c_dn] = sample_rows(logits[:, :L], u[dn])

    # ---------------------------------------------------------------- sweeps
    def sweep(self, z, random_state=None, n_sweeps: int = 1) -> np.ndarray:
        """``n_sweeps`` checkerboard sweeps from labels ``z``; returns the new ``(N,)`` labels."""
        rng = as_rng(random_state)
        ze = self._ext(z)
        for _ in range(int_param("n_sweeps", n_sweeps, 0)):
            self._update(ze, 0, rng)
            self._update(ze, 1, rng)
        return ze[: self.N].copy()

    def sweep_loop(self, z, random_state=None, order: str = "raster", n_cells: int | None = None) -> np.ndarray:
        """Reference: one sweep as a plain per-cell Python loop over the same conditionals.

        ``order``: ``"raster"`` (sequential-scan Gibbs, cell by cell in raster order) or
        ``"checkerboard"`` (colour 0 cells, then colour 1 cells). Both leave the same
        distribution invariant as :meth:`sweep`. ``n_cells`` stops after that many cells
        (benchmarking a fraction of a sweep).
        """
        if order not in ("raster", "checkerboard"):
            raise ValueError(f"order: expected 'raster' or 'checkerboard', got {order!r}")
        rng = as_rng(random_state)
        ze = self._ext(z)
        L, g, N = self.n_labels, self.gamma, self.N
        seq = np.arange(N) if order == "raster" else np.concatenate(self.colours)
        if n_cells is not None:
            seq = seq[: int_param("n_cells", n_cells, 0)]
        nbrs, dense_row, lp, un = self.neighbours, self.dense_row, self.log_prior, self.unary
        for i in seq:
            counts = np.zeros(L)
            for j in nbrs[i]:
                if j < N:
                    counts[ze[j]] += 1.0
            logits = lp + g * counts
            if dense_row[i] >= 0:
                logits = logits + un[dense_row[i]]
            c = np.cumsum(np.exp(logits - logits.max()))
            ze[i] = min(int(np.searchsorted(c, rng.random() * c[-1], side="right")), L - 1)
        return ze[:N].copy()
