"""Spatial concept formation and the semantic-mapping samplers (SPEC sections 6-8).

Every sampler is a scikit-learn-like object: hyperparameters in ``__init__`` (checked
there, with clear errors), ``fit(occupancy, F, S, observed, vocabulary=None,
random_state=None)`` runs the Gibbs sampler, fitted state lives in attributes with a
trailing underscore, and ``predict()`` returns a ``(G, G)`` label grid (``NO_LABEL`` =
-1 off the labelled cells).

Inputs of every sampler (one home):

- ``occupancy``: ``(H, W)`` int cell states (``FREE``, ``OCCUPIED``, ``UNKNOWN``);
- ``F``: ``(H*W, K)`` non-negative image-feature counts per cell (place-classifier
  probabilities x100, floored, summed over the cell's observations), a numpy array or
  a ``scipy.sparse`` matrix (``(H, W, K)`` is accepted too);
- ``S``: ``(H*W, V)`` word counts per cell (the same forms);
- ``observed``: ``(H*W,)`` (or ``(H, W)``) bool, the cells with observations;
- ``vocabulary``: the ``V`` words of ``S``'s columns (needed for names and alignment).

Only the observed rows of ``F`` and ``S`` are read. Real-valued weights (tf-idf) work
wherever counts do.

Models
------
- :class:`SimpleConceptModel`: the alternative simple model (Eqs. 6-10): a
  multinomial mixture over the observed cells, Gibbs-sampled.
- :func:`align_concepts`: concepts to the generator's classes through their place
  names, Hungarian matching.
- :class:`SpCoMapGAN`: the paper's inference loop (Eqs. 14-17): concepts give the
  generator its condition ``C_tmp``; the completed map ``C`` gives the concepts their
  cells.
- :class:`SpCoMapping`: the MRF baseline; every free cell is a latent concept, 4-neighbour
  Potts smoothing through free space; exact checkerboard-parallel Gibbs.
- :class:`SpCoA`: the position-Gaussian baseline (NIW prior; Gaussians ignore walls).
- :class:`SpCoMapGANMRF` **[beyond the paper]**: the SpCoMapGAN map refined by a few
  Potts-MRF Gibbs sweeps so that regions end at walls.

Threads: every ``fit`` runs its numpy work with single-threaded BLAS
(``threadpoolctl``): the matrix products here are small (``(M, K) @ (K, L)``), and
multi-threaded OpenBLAS on small products is up to ~100x slower when the cores are
busy. The generator's forward pass is not affected (torch has its own threads).

Numerics shared by all samplers: Dirichlet draws are made in log space
(``log Gamma(a) = log Gamma(a + 1) + log(U) / a``), so that the small concentrations
of sparse data (``beta = 0.1`` on 0 counts) never underflow to ``log 0``. Categorical
draws use the inverse CDF with one uniform per variable (exact, like Gumbel-max, and
cheaper). Sweeps are vectorised over cells; there is no Python loop over cells
except in the reference :meth:`PottsSampler.sweep_loop`.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy import sparse
from scipy.optimize import linear_sum_assignment
from scipy.special import logsumexp

from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.core.vocabulary import default_place_words, normalise_place_words

__all__ = [
    "PottsSampler",
    "SimpleConceptModel",
    "SpCoA",
    "SpCoMapGAN",
    "SpCoMapGANMRF",
    "SpCoMapping",
    "align_concepts",
    "concept_log_likelihood",
    "concept_place_names",
    "default_place_words",
    "place_word_class",
]

_MAX_LABELS = np.iinfo(np.int16).max


# =========================================================================== checks


def _single_thread_blas():
    """Context: numpy's BLAS on one thread (see the module docstring); no-op without threadpoolctl."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl ships with scikit-learn
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _as_rng(random_state) -> np.random.Generator:
    """A ``numpy.random.Generator`` from an int seed, a SeedSequence, ``None`` or a Generator."""
    if isinstance(random_state, np.random.Generator):
        return random_state
    if random_state is None or isinstance(random_state, np.random.SeedSequence):
        return np.random.default_rng(random_state)
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        if random_state < 0:
            raise ValueError(f"random_state: a seed must be >= 0, got {random_state}")
        return np.random.default_rng(int(random_state))
    raise ValueError(
        f"random_state: expected an integer seed, a numpy Generator or None, got {type(random_state).__name__}"
    )


def _check_random_state(random_state) -> None:
    if random_state is None or isinstance(random_state, (np.random.Generator, np.random.SeedSequence)):
        return
    _as_rng(random_state)


def _int_param(name: str, value, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    if value < minimum or (maximum is not None and value > maximum):
        rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name}: must be {rng}, got {value}")
    return int(value)


def _float_param(name: str, value, minimum: float = 0.0, strict: bool = True, maximum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    ok = math.isfinite(v) and (v > minimum if strict else v >= minimum) and (maximum is None or v <= maximum)
    if not ok:
        lo = f"> {minimum}" if strict else f">= {minimum}"
        hi = "" if maximum is None else f" and <= {maximum}"
        raise ValueError(f"{name}: must be a finite number {lo}{hi}, got {value!r}")
    return v


def _concentration(name: str, value, size: int | None = None):
    """A positive scalar, or (with ``size``) a positive vector of that length."""
    if np.ndim(value) == 0:
        return _float_param(name, value)
    a = np.asarray(value, dtype=np.float64)
    if a.ndim != 1 or (size is not None and a.size != size):
        raise ValueError(f"{name}: expected a positive number or a vector of length {size}, got shape {a.shape}")
    if not (np.isfinite(a).all() and (a > 0).all()):
        raise ValueError(f"{name}: every entry must be finite and > 0")
    return a


def _check_occupancy(occupancy) -> np.ndarray:
    occ = np.asarray(occupancy)
    if occ.ndim != 2:
        raise ValueError(f"occupancy: expected a (H, W) array, got shape {occ.shape}")
    if not np.issubdtype(occ.dtype, np.integer):
        raise ValueError(f"occupancy: expected an integer array, got dtype {occ.dtype}")
    bad = (occ != FREE) & (occ != OCCUPIED) & (occ != UNKNOWN)
    if bad.any():
        raise ValueError(
            f"occupancy: values must be FREE={FREE}, OCCUPIED={OCCUPIED} or UNKNOWN={UNKNOWN}, "
            f"got {np.unique(occ[bad])[:5].tolist()}"
        )
    return occ


def _observed_rows(name: str, X, shape: tuple[int, int], rows: np.ndarray) -> tuple[np.ndarray, int]:
    """``X[rows]`` as float64 ``(M, D)`` from a dense or sparse ``(H*W, D)`` (or ``(H, W, D)``) matrix."""
    n = shape[0] * shape[1]
    if sparse.issparse(X):
        if X.ndim != 2 or X.shape[0] != n:
            raise ValueError(f"{name}: expected shape (H*W, D) = ({n}, D), got {X.shape}")
        out = np.asarray(sparse.csr_matrix(X)[rows].toarray(), dtype=np.float64)
        dim = X.shape[1]
    else:
        a = np.asarray(X)
        if a.ndim == 3 and a.shape[:2] == shape:
            a = a.reshape(n, a.shape[2])
        if a.ndim != 2 or a.shape[0] != n:
            raise ValueError(f"{name}: expected shape (H*W, D) = ({n}, D) or (H, W, D), got {a.shape}")
        if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
            raise ValueError(f"{name}: expected a numeric array, got dtype {a.dtype}")
        out = a[rows].astype(np.float64)
        dim = a.shape[1]
    if out.size and not (np.isfinite(out).all() and (out >= 0).all()):
        raise ValueError(f"{name}: counts on observed cells must be finite and non-negative")
    return out, dim


class _Data:
    """The validated observations of one home (observed rows only)."""

    def __init__(self, occupancy, F, S, observed, vocabulary=None, need_vocabulary: bool = False):
        self.occupancy = _check_occupancy(occupancy)
        self.shape = self.occupancy.shape
        n = self.occupancy.size
        obs = np.asarray(observed)
        if obs.dtype != bool:
            raise ValueError(f"observed: expected a boolean array, got dtype {obs.dtype}")
        if obs.shape == self.shape:
            obs = obs.reshape(-1)
        if obs.shape != (n,):
            raise ValueError(f"observed: expected shape (H*W,) = ({n},) or {self.shape}, got {obs.shape}")
        self.observed = obs
        self.cells = np.flatnonzero(obs)  # flat indices of the observed cells
        self.F, self.K = _observed_rows("F", F, self.shape, self.cells)
        self.S, self.V = _observed_rows("S", S, self.shape, self.cells)
        if vocabulary is None:
            if need_vocabulary:
                raise ValueError("vocabulary: required by this model (the words of S's columns)")
            self.vocabulary = None
        else:
            voc = list(vocabulary)
            if not all(isinstance(v, str) for v in voc):
                raise ValueError("vocabulary: expected a sequence of strings")
            if len(voc) != self.V:
                raise ValueError(f"vocabulary: {len(voc)} words, but S has {self.V} columns")
            self.vocabulary = voc
        self.free_flat = self.occupancy.reshape(-1) == FREE

    @property
    def M(self) -> int:
        return int(self.cells.size)


# =========================================================================== numerics


def _log_dirichlet(rng: np.random.Generator, conc: np.ndarray) -> np.ndarray:
    """Log of Dirichlet draws, one per row of ``conc`` (``(..., D)``, all > 0), no underflow.

    Uses ``Gamma(a) = Gamma(a + 1) * U**(1/a)`` in log space.
    """
    conc = np.asarray(conc, dtype=np.float64)
    g = rng.standard_gamma(conc + 1.0)
    u = 1.0 - rng.random(conc.shape)  # (0, 1]
    lg = np.log(g) + np.log(u) / conc
    return lg - logsumexp(lg, axis=-1, keepdims=True)


def _sample_rows(logits: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Inverse-CDF draw of one category per row of unnormalised ``logits`` with uniforms ``u``."""
    n, L = logits.shape
    if n == 0:
        return np.zeros(0, dtype=np.intp)
    m = logits.max(axis=1, keepdims=True)
    c = np.cumsum(np.exp(logits - m), axis=1)
    t = u * c[:, -1]
    return np.minimum((c <= t[:, None]).sum(axis=1), L - 1).astype(np.intp)


def _suff_stats(z: np.ndarray, X: np.ndarray, L: int) -> np.ndarray:
    """``(L, D)`` sums of the rows of ``X`` per label ``z`` (labels < 0 are skipped)."""
    keep = z >= 0
    if not keep.all():
        z, X = z[keep], X[keep]
    if z.size == 0:
        return np.zeros((L, X.shape[1]))
    onehot = sparse.csr_matrix((np.ones(z.size), (z, np.arange(z.size))), shape=(L, z.size))
    return np.asarray(onehot @ X)


def concept_log_likelihood(F: np.ndarray, S: np.ndarray, log_theta: np.ndarray, log_w: np.ndarray) -> np.ndarray:
    """``(M, L)``: ``F_i . log theta_l + S_i . log w_l`` (multinomial coefficients dropped)."""
    return F @ log_theta.T + S @ log_w.T


def _entropy(p: np.ndarray, axis: int = 0) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(p > 0, p * np.log(p), 0.0)
    return -t.sum(axis=axis)


def _kmeanspp_labels(F: np.ndarray, S: np.ndarray, L: int, rng: np.random.Generator) -> np.ndarray:
    """Initial concepts: k-means++ seeding on the normalised feature and word histograms.

    ``L`` seeds are drawn by D^2 sampling; every observation takes its nearest seed.
    """
    M = F.shape[0]
    if M == 0:
        return np.zeros(0, dtype=np.intp)

    def norm(X):
        s = X.sum(axis=1, keepdims=True)
        return np.divide(X, s, out=np.zeros_like(X), where=s > 0)

    X = np.hstack([norm(F), norm(S)])
    sq = (X * X).sum(axis=1)
    first = int(rng.integers(M))
    seeds = [first]
    d2 = np.maximum(sq - 2.0 * X @ X[first] + sq[first], 0.0)
    for _ in range(1, min(L, M)):
        tot = d2.sum()
        if tot <= 0:
            nxt = int(rng.integers(M))
        else:
            nxt = int(min(np.searchsorted(np.cumsum(d2), rng.random() * tot, side="right"), M - 1))
        seeds.append(nxt)
        d2 = np.minimum(d2, np.maximum(sq - 2.0 * X @ X[nxt] + sq[nxt], 0.0))
    C = X[seeds]
    dist = sq[:, None] - 2.0 * X @ C.T + (C * C).sum(axis=1)[None]
    return np.argmin(dist, axis=1).astype(np.intp)


def _init_labels(init: str, F, S, L, rng) -> np.ndarray:
    if init == "kmeans++":
        return _kmeanspp_labels(F, S, L, rng)
    return rng.integers(L, size=F.shape[0]).astype(np.intp)


_INITS = ("kmeans++", "random")


def _check_init(init) -> str:
    if init not in _INITS:
        raise ValueError(f"init: expected one of {_INITS}, got {init!r}")
    return init


# =========================================================================== words


def _word_index(vocabulary: Sequence[str]) -> dict[str, int]:
    idx: dict[str, int] = {}
    for j, v in enumerate(vocabulary):
        idx.setdefault(str(v).lower(), j)
    return idx


def align_concepts(
    w,
    vocabulary: Sequence[str],
    class_place_words: Sequence[Sequence[str]],
    min_mass: float = 1e-3,
    return_scores: bool = False,
):
    """Map concepts to classes through their place-name words (SPEC section 7 [choice]).

    The score of concept ``l`` for class ``k`` is ``sum_t w[l, t]`` over the words ``t``
    of ``class_place_words[k]`` found in ``vocabulary`` (case-insensitive). Concepts and
    classes are matched one-to-one maximising the total score
    (``scipy.optimize.linear_sum_assignment``); a matched pair whose score is not above
    ``min_mass`` is dropped.

    Args:
        w: ``(L_c, V)`` non-negative word weights per concept: probabilities ``w_l`` or
            word counts (with counts, ``min_mass=0.5`` means "heard the name at least once").
        vocabulary: the ``V`` words of ``w``'s columns.
        class_place_words: one list of place-name words per class (a plain string counts
            as one word).
        min_mass: the (near-)zero score under which a concept gets no class.

    Returns:
        ``(L_c,)`` int array: the class of each concept or ``-1``; with ``return_scores``
        also the ``(L_c, L)`` score matrix.
    """
    w = np.asarray(w, dtype=np.float64)
    if w.ndim != 2:
        raise ValueError(f"w: expected a (L_c, V) array, got shape {w.shape}")
    voc = list(vocabulary)
    if len(voc) != w.shape[1]:
        raise ValueError(f"vocabulary: {len(voc)} words, but w has {w.shape[1]} columns")
    if not (np.isfinite(w).all() and (w >= 0).all()):
        raise ValueError("w: entries must be finite and non-negative")
    words, _ = normalise_place_words(list(class_place_words))
    min_mass = _float_param("min_mass", min_mass, strict=False)
    index = _word_index(voc)
    A = np.zeros((w.shape[1], len(words)))  # word -> class indicator
    for k, toks in enumerate(words):
        for t in dict.fromkeys(toks):
            if t in index:
                A[index[t], k] = 1.0
    scores = w @ A
    mapping = np.full(w.shape[0], -1, dtype=np.intp)
    if w.shape[0] and len(words):
        rows, cols = linear_sum_assignment(scores, maximize=True)
        good = scores[rows, cols] > min_mass
        mapping[rows[good]] = cols[good]
    return (mapping, scores) if return_scores else mapping


def _place_vocabulary(vocabulary, class_place_words) -> tuple[np.ndarray, list[str]]:
    """Columns of the place-name words present in ``vocabulary`` (class order, no duplicates)."""
    index = _word_index(vocabulary)
    cols, names = [], []
    for toks in class_place_words:
        for t in toks:
            if t in index and index[t] not in cols:
                cols.append(index[t])
                names.append(vocabulary[index[t]])
    return np.asarray(cols, dtype=np.intp), names


def concept_place_names(word_counts, vocabulary, place_words) -> list[str]:
    """Most probable place-name word of each concept (SPEC section 9).

    ``word_counts``: ``(L_c, V)`` word counts per concept (the data part of ``w``'s
    posterior ``Dir(beta + counts)``, whose mean has the same argmax); ``place_words``: a
    list of words or one list per class. Returns one word per concept, the argmax over
    the place-name words present in ``vocabulary`` (ties: the first in ``place_words``
    order), or ``""`` for a concept that heard no place name.
    """
    word_counts = np.asarray(word_counts, dtype=np.float64)
    voc = list(vocabulary)
    if word_counts.ndim != 2 or word_counts.shape[1] != len(voc):
        raise ValueError(f"word_counts: expected (L_c, {len(voc)}), got {word_counts.shape}")
    groups = [[p] if isinstance(p, str) else list(p) for p in place_words]
    groups = [[str(t).lower() for t in g] for g in groups]
    cols, names = _place_vocabulary(voc, groups)
    out = [""] * word_counts.shape[0]
    if cols.size == 0:
        return out
    sub = word_counts[:, cols]
    best = np.argmax(sub, axis=1)
    for l in range(word_counts.shape[0]):
        if sub[l, best[l]] > 0:
            out[l] = names[best[l]]
    return out


def place_word_class(words, class_place_words) -> np.ndarray:
    """Class index of each predicted place-name word (``-1`` for ``""`` or an unknown word).

    Turns :meth:`SpCoMapGAN.predicted_place_names` into class indices for
    :mod:`spcomapgan.core.metrics` (a word shared by two classes goes to the first).
    """
    groups, _ = normalise_place_words(list(class_place_words))
    table: dict[str, int] = {}
    for k, toks in enumerate(groups):
        for t in toks:
            table.setdefault(t, k)
    arr = np.asarray(words, dtype=object)
    flat = [table.get(str(x).lower(), -1) if x else -1 for x in arr.ravel()]
    return np.asarray(flat, dtype=np.int16).reshape(arr.shape)


# =========================================================================== simple model


def _sample_parameters(rng, z, F, S, L, alpha, chi, beta, pi: bool = True):
    """Draw ``log pi, log theta, log w`` given assignments ``z`` (``-1``: unassigned)."""
    n = np.bincount(z[z >= 0], minlength=L).astype(np.float64)
    fc = _suff_stats(z, F, L)
    wc = _suff_stats(z, S, L)
    log_pi = _log_dirichlet(rng, alpha + n) if pi else None
    log_theta = _log_dirichlet(rng, chi + fc)
    log_w = _log_dirichlet(rng, beta + wc)
    return log_pi, log_theta, log_w, n, fc, wc


def _set_mixture_params(model, n_concepts, alpha, chi, beta) -> None:
    """Validate and set the hyperparameters every concept mixture shares (SPEC section 6)."""
    model.n_concepts = _int_param("n_concepts", n_concepts, 1, _MAX_LABELS)
    model.alpha = _concentration("alpha", alpha, model.n_concepts)
    model.chi = _float_param("chi", chi)
    model.beta = _float_param("beta", beta)


class SimpleConceptModel:
    """The alternative simple model of spatial concepts (SPEC section 6, Eqs. 6-10).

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
        _set_mixture_params(self, n_concepts, alpha, chi, beta)
        self.n_sweeps = _int_param("n_sweeps", n_sweeps, 0)
        self.init = _check_init(init)
        _check_random_state(random_state)
        self.random_state = random_state

    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "SimpleConceptModel":
        """Run the Gibbs sampler on one home's observations; returns ``self``."""
        data = _Data(occupancy, F, S, observed, vocabulary)
        rng = _as_rng(self.random_state if random_state is None else random_state)
        with _single_thread_blas():
            self._fit_data(data, rng)
        return self

    def _fit_data(self, data: _Data, rng: np.random.Generator) -> None:
        L = self.n_concepts
        z = _init_labels(self.init, data.F, data.S, L, rng)
        params = _sample_parameters(rng, z, data.F, data.S, L, self.alpha, self.chi, self.beta)
        for _ in range(self.n_sweeps):
            log_pi, log_theta, log_w = params[:3]
            logits = log_pi + concept_log_likelihood(data.F, data.S, log_theta, log_w)
            z = _sample_rows(logits, rng.random(data.M))
            params = _sample_parameters(rng, z, data.F, data.S, L, self.alpha, self.chi, self.beta)
        self._set_state(data, z, params)

    def _set_state(self, data: _Data, z, params) -> None:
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
        """Most probable place-name word of each concept (see :func:`concept_place_names`)."""
        self._check_fitted()
        if self.vocabulary_ is None:
            raise ValueError("place_names: fit(...) was given no vocabulary")
        return concept_place_names(self.word_counts_, self.vocabulary_, place_words)


# =========================================================================== Potts MRF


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
        occ = _check_occupancy(occupancy)
        self.shape = occ.shape
        self.n_labels = _int_param("n_labels", n_labels, 1, _MAX_LABELS)
        self._gamma = _float_param("gamma", gamma, strict=False, maximum=150.0)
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
        self._gamma = _float_param("gamma", value, strict=False, maximum=150.0)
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
            ze[c_dn] = _sample_rows(logits[:, :L], u[dn])

    # ---------------------------------------------------------------- sweeps
    def sweep(self, z, random_state=None, n_sweeps: int = 1) -> np.ndarray:
        """``n_sweeps`` checkerboard sweeps from labels ``z``; returns the new ``(N,)`` labels."""
        rng = _as_rng(random_state)
        ze = self._ext(z)
        for _ in range(_int_param("n_sweeps", n_sweeps, 0)):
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
        rng = _as_rng(random_state)
        ze = self._ext(z)
        L, g, N = self.n_labels, self.gamma, self.N
        seq = np.arange(N) if order == "raster" else np.concatenate(self.colours)
        if n_cells is not None:
            seq = seq[: _int_param("n_cells", n_cells, 0)]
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


# =========================================================================== SpCoMapping


class SpCoMapping:
    """SpCoMapping (SPEC section 8): the simple model with every free cell a latent concept.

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
        random_state: int seed, ``numpy.random.Generator`` or ``None``.

    Fitted: ``labels_`` ``(H, W)`` int16 (concept per free cell, final sample, ``-1``
    elsewhere), ``pi_``, ``theta_``, ``w_`` (+ ``log_*``), ``n_cells_``,
    ``feature_counts_``, ``word_counts_``, ``sampler_`` (the :class:`PottsSampler` with
    the final potentials), ``observed_cells_`` (flat indices of the observed free
    cells), ``n_dropped_``, ``vocabulary_``.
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
        random_state=None,
    ) -> None:
        _set_mixture_params(self, n_concepts, alpha, chi, beta)
        self.gamma = _float_param("gamma", gamma, strict=False, maximum=150.0)
        self.n_sweeps = _int_param("n_sweeps", n_sweeps, 0)
        self.init = _check_init(init)
        if init_unobserved not in ("random", "nearest"):
            raise ValueError(f"init_unobserved: expected 'random' or 'nearest', got {init_unobserved!r}")
        self.init_unobserved = init_unobserved
        _check_random_state(random_state)
        self.random_state = random_state

    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "SpCoMapping":
        """Run the sampler on one home's observations (see the class docstring); returns ``self``."""
        with _single_thread_blas():
            return self._fit(occupancy, F, S, observed, vocabulary, random_state)

    def _fit(self, occupancy, F, S, observed, vocabulary, random_state) -> "SpCoMapping":
        data = _Data(occupancy, F, S, observed, vocabulary)
        rng = _as_rng(self.random_state if random_state is None else random_state)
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
        z[obs_pos] = _init_labels(self.init, Fo, So, L, rng)
        if self.init_unobserved == "nearest" and cells.size:
            from spcomapgan.core.geodesic import geodesic_seeds

            seeds = np.full(data.occupancy.size, -1, dtype=np.int16)
            seeds[cells] = z[obs_pos]
            _, near = geodesic_seeds(data.occupancy == FREE, seeds.reshape(data.shape))
            near = near.reshape(-1)[sampler.cells]
            z = np.where(near >= 0, near, z).astype(np.intp)
        params = _sample_parameters(rng, z[obs_pos], Fo, So, L, self.alpha, self.chi, self.beta, pi=False)
        n = np.bincount(z, minlength=L).astype(np.float64)
        log_pi = _log_dirichlet(rng, self.alpha + n)
        for _ in range(self.n_sweeps):
            log_theta, log_w = params[1], params[2]
            sampler.set_potentials(log_pi, concept_log_likelihood(Fo, So, log_theta, log_w))
            z = sampler.sweep(z, rng)
            n = np.bincount(z, minlength=L).astype(np.float64)
            log_pi = _log_dirichlet(rng, self.alpha + n)
            params = _sample_parameters(rng, z[obs_pos], Fo, So, L, self.alpha, self.chi, self.beta, pi=False)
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
        self.labels_ = sampler.to_grid(z)
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "labels_"):
            raise RuntimeError("SpCoMapping is not fitted yet: call fit(...) first")

    def predict(self) -> np.ndarray:
        """``(H, W)`` int16 concept per free cell (``-1`` elsewhere)."""
        self._check_fitted()
        return self.labels_.copy()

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

    def place_names(self, place_words) -> list[str]:
        """Most probable place-name word of each concept (``""``: none heard)."""
        self._check_fitted()
        if self.vocabulary_ is None:
            raise ValueError("place_names: fit(...) was given no vocabulary")
        return concept_place_names(self.word_counts_, self.vocabulary_, place_words)

    def predicted_place_names(self, place_words) -> np.ndarray:
        """``(H, W)`` object grid: each free cell's concept's place name (``""`` elsewhere)."""
        names = np.asarray(self.place_names(place_words) + [""], dtype=object)
        return names[np.where(self.labels_ >= 0, self.labels_, self.n_concepts)]


# =========================================================================== SpCoA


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


class SpCoA:
    """SpCoA baseline (SPEC section 8): concepts over position Gaussians, features and words.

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
        random_state: int seed, ``numpy.random.Generator`` or ``None``.

    Fitted: ``labels_`` ``(H, W)`` int16, ``concepts_`` / ``components_`` ``(M,)``,
    ``observed_cells_``, ``positions_`` ``(M, 2)``, ``pi_`` ``(C,)``, ``phi_`` ``(C, K)``,
    ``mu_`` ``(K, 2)``, ``Sigma_`` ``(K, 2, 2)``, ``theta_``, ``w_``, ``word_counts_``,
    ``feature_counts_``, ``vocabulary_``.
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
        random_state=None,
    ) -> None:
        self.n_concepts = _int_param("n_concepts", n_concepts, 1, _MAX_LABELS)
        self.n_positions = _int_param("n_positions", n_positions, 1, _MAX_LABELS)
        self.alpha = _concentration("alpha", alpha, self.n_concepts)
        self.gamma_pos = _concentration("gamma_pos", gamma_pos, self.n_positions)
        self.chi = _float_param("chi", chi)
        self.beta = _float_param("beta", beta)
        if m0 is not None:
            m = np.asarray(m0, dtype=np.float64)
            if m.shape != (2,) or not np.isfinite(m).all():
                raise ValueError(f"m0: expected two finite numbers (row, col position) or None, got {m0!r}")
        self.m0 = m0
        self.kappa0 = _float_param("kappa0", kappa0)
        if nu0 is not None:
            _float_param("nu0", nu0, minimum=1.0)  # nu0 > d - 1 = 1
        self.nu0 = nu0
        if Psi0 is not None:
            if np.ndim(Psi0) == 0:
                _float_param("Psi0", Psi0)
            else:
                P = np.asarray(Psi0, dtype=np.float64)
                if P.shape != (2, 2) or not np.allclose(P, P.T) or np.any(np.linalg.eigvalsh(P) <= 0):
                    raise ValueError("Psi0: expected a positive number or a symmetric positive-definite (2, 2) matrix")
        self.Psi0 = Psi0
        self.n_sweeps = _int_param("n_sweeps", n_sweeps, 0)
        self.cell_size = _float_param("cell_size", cell_size)
        self.init = _check_init(init)
        _check_random_state(random_state)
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
        with _single_thread_blas():
            return self._fit(occupancy, F, S, observed, vocabulary, random_state)

    def _fit(self, occupancy, F, S, observed, vocabulary, random_state) -> "SpCoA":
        data = _Data(occupancy, F, S, observed, vocabulary)
        rng = _as_rng(self.random_state if random_state is None else random_state)
        C, K = self.n_concepts, self.n_positions
        H, W = data.shape
        r, c = np.divmod(data.cells, W)
        X = np.stack([(r + 0.5) * self.cell_size, (c + 0.5) * self.cell_size], axis=1)
        M = data.M
        if M == 0:
            raise ValueError("observed: SpCoA needs at least one observed cell")
        m0, kappa0, nu0, Psi0 = self._prior(X, data.shape)
        Fo, So = data.F, data.S

        zc = _init_labels(self.init, Fo, So, C, rng)
        centres = X[rng.choice(M, size=K, replace=M < K)]
        zk = np.argmin(((X[:, None] - centres[None]) ** 2).sum(axis=2), axis=1).astype(np.intp)

        def params(zc, zk):
            log_pi, log_theta, log_w, n, fc, wc = _sample_parameters(rng, zc, Fo, So, C, self.alpha, self.chi, self.beta)
            nck = np.zeros((C, K))
            np.add.at(nck, (zc, zk), 1.0)
            log_phi = _log_dirichlet(rng, self.gamma_pos + nck)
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
            flat = _sample_rows(logits.reshape(M, C * K), rng.random(M))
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

    def _label_grid(self, occupancy) -> np.ndarray:
        H, W = occupancy.shape
        cells = np.flatnonzero(occupancy.reshape(-1) == FREE)
        out = np.full(H * W, NO_LABEL, dtype=np.int16)
        for start in range(0, cells.size, 65536):  # chunks of cells bound the memory
            cc = cells[start : start + 65536]
            r, c = np.divmod(cc, W)
            x = np.stack([(r + 0.5) * self.cell_size, (c + 0.5) * self.cell_size], axis=1)
            out[cc] = np.argmax(self.position_log_scores(x), axis=1)
        return out.reshape(H, W)

    def predict(self) -> np.ndarray:
        """``(H, W)`` int16 concept per free cell (``-1`` elsewhere)."""
        if not hasattr(self, "labels_"):
            raise RuntimeError("SpCoA is not fitted yet: call fit(...) first")
        return self.labels_.copy()

    def place_names(self, place_words) -> list[str]:
        if self.vocabulary_ is None:
            raise ValueError("place_names: fit(...) was given no vocabulary")
        return concept_place_names(self.word_counts_, self.vocabulary_, place_words)

    def predicted_place_names(self, place_words) -> np.ndarray:
        names = np.asarray(self.place_names(place_words) + [""], dtype=object)
        return names[np.where(self.labels_ >= 0, self.labels_, self.n_concepts)]


# =========================================================================== SpCoMapGAN


def _generator_classes(generator) -> int | None:
    n = getattr(generator, "n_classes", None)
    return int(n) if isinstance(n, (int, np.integer)) else None


class SpCoMapGAN:
    """SpCoMapGAN inference (SPEC section 7, Eqs. 14-17).

    0. **burn-in**: :class:`SimpleConceptModel` for ``burn_in`` sweeps on the observed
       cells; concepts are aligned to classes (:func:`align_concepts` on each concept's
       word counts, ``align_min_count``).
    Each of ``n_cycles`` cycles:

    1. pseudo ``pi``: uniform in the first cycle, afterwards
       ``pi ~ Dir(alpha + n)``, ``n_l`` = free cells of the previous ``C`` whose class
       maps to concept ``l``;
    2. ``C_tmp`` (Eq. 15): every observed cell takes the argmax concept of its
       posterior ``log pi_l + F_i . log theta_l + S_i . log w_l``, mapped to its class;
       concepts without a class give no label; encoded with
       :func:`~spcomapgan.completion.conditions.encode_condition` (``soft_condition=True``: the
       seeds carry the class-aggregated posterior instead, via ``encode_soft_condition``);
    3. ``C`` (Eqs. 16-17): the generator's class distribution, argmax on free cells;
    4. ``theta_l, w_l`` are drawn given ``C``: every observed free cell belongs to the
       concept of its class in ``C`` (``concept_of_class_``; observed non-free cells keep
       their ``C_tmp`` concept);
    5. re-alignment: Hungarian on the new word counts; classes left unmatched keep their
       previous concept when it is free, else take the lowest free concept, so that
       every class (while concepts last) has a concept to train in step 4.

    Args:
        generator: a :class:`~spcomapgan.completion.networks.UNetGenerator` (any ``torch.nn.Module``
            giving ``(N, L, G, G)`` logits; completed with
            :func:`~spcomapgan.completion.networks.complete` in eval mode, no grad) or any callable
            mapping an ``(N, L+3, G, G)`` float tensor to ``(N, L, G, G)`` class
            probabilities (tensor or array).
        class_place_words: per generator class its place-name word(s): a list (class
            order) or a dict ``{class name: words}`` (then ordered by ``class_names``
            when given); ``None``: the tokens of ``class_names`` (:func:`default_place_words`).
        class_names: the generator's class names (checkpoint ``meta["class_names"]``).
        n_concepts: concepts of the simple model (``None``: the number of classes).
        alpha, chi, beta: Dirichlet concentrations (``pi``, ``theta``, ``w``).
        burn_in: simple-model sweeps before the first cycle.
        n_cycles: generator cycles (>= 1).
        align_min_count: a concept aligns to a class only with more than this many
            heard words of the class's name (0.5: at least one).
        soft_condition: seeds carry a class distribution instead of a one-hot label.
        output: ``"final"`` (``labels_`` = the last cycle's ``C``, as in the paper) or
            ``"mean"`` (argmax of ``class_probs_``).
        name_fallback: for :meth:`predicted_place_names`, a class whose concept heard no
            place name is named by its own first place word (else ``""``).
        init: the simple model's initialisation (``"kmeans++"`` or ``"random"``).
        random_state: int seed, ``numpy.random.Generator`` or ``None``.

    Fitted: ``labels_`` ``(G, G)`` int8 (class per free cell, ``-1`` elsewhere),
    ``class_probs_`` ``(L, G, G)`` float32 (mean over cycles; 0 on non-free cells),
    ``entropy_`` ``(G, G)`` (nats; 0 on non-free cells), ``condition_`` (the last
    ``C_tmp``), ``cycle_labels_`` ``(n_cycles, G, G)``, ``theta_``, ``w_`` (+ ``log_*``),
    ``feature_counts_``, ``word_counts_``, ``concept_of_class_`` ``(L,)``,
    ``class_of_concept_`` ``(n_concepts,)``, ``place_word_of_class_`` (list of ``L``
    words), ``burn_in_model_``, ``class_names_``, ``class_place_words_``, ``vocabulary_``.
    """

    def __init__(
        self,
        generator: Callable | Any,
        class_place_words=None,
        n_concepts: int | None = None,
        alpha: float = 1.0,
        chi: float = 1.0,
        beta: float = 0.1,
        burn_in: int = 100,
        n_cycles: int = 10,
        *,
        class_names: Sequence[str] | None = None,
        align_min_count: float = 0.5,
        soft_condition: bool = False,
        output: str = "final",
        name_fallback: bool = True,
        init: str = "kmeans++",
        random_state=None,
    ) -> None:
        if not callable(generator):
            raise ValueError(f"generator: expected a torch module or a callable, got {type(generator).__name__}")
        words, names = normalise_place_words(class_place_words, class_names)
        self.generator = generator
        self.class_place_words = class_place_words
        self.class_names = class_names
        self._words = words
        self._names = names
        L = len(words)
        gl = _generator_classes(generator)
        if gl is not None and gl != L:
            raise ValueError(
                f"the generator has {gl} classes but class_place_words gives {L}: "
                "pass one entry of place-name words per generator class, in the generator's class order"
            )
        self.n_classes = L
        self.n_concepts = L if n_concepts is None else _int_param("n_concepts", n_concepts, 1, _MAX_LABELS)
        self.alpha = _float_param("alpha", alpha)
        self.chi = _float_param("chi", chi)
        self.beta = _float_param("beta", beta)
        self.burn_in = _int_param("burn_in", burn_in, 0)
        self.n_cycles = _int_param("n_cycles", n_cycles, 1)
        self.align_min_count = _float_param("align_min_count", align_min_count, strict=False)
        if not isinstance(soft_condition, bool):
            raise ValueError(f"soft_condition: expected a bool, got {soft_condition!r}")
        self.soft_condition = soft_condition
        if output not in ("final", "mean"):
            raise ValueError(f"output: expected 'final' or 'mean', got {output!r}")
        self.output = output
        self.name_fallback = bool(name_fallback)
        self.init = _check_init(init)
        _check_random_state(random_state)
        self.random_state = random_state

    @classmethod
    def from_checkpoint(cls, path, class_place_words=None, grid_size: int | None = None, **kwargs):
        """Build the sampler around a generator checkpoint (:func:`~spcomapgan.completion.checkpoint.load_generator`).

        The class names come from the checkpoint's ``meta["class_names"]``;
        ``class_place_words`` may then be a dict keyed by those names (or ``None``: the
        names' tokens). ``grid_size`` is checked against the checkpoint when given.
        """
        from spcomapgan.completion.checkpoint import load_generator

        generator, meta = load_generator(path, expected_grid_size=grid_size)
        return cls(generator, class_place_words, class_names=list(meta["class_names"]), **kwargs)

    @property
    def resolved_place_words(self) -> list[list[str]]:
        """The place-name words of each class as used (lower case, defaults filled in)."""
        return [list(w) for w in self._words]

    # ---------------------------------------------------------------- generator
    def _complete(self, occupancy: np.ndarray, cond: np.ndarray, soft: np.ndarray | None) -> np.ndarray:
        """``(L, G, G)`` float64 class distribution of the generator for one condition."""
        import torch

        from spcomapgan.completion.conditions import (
            encode_condition,
            encode_soft_condition,
        )
        from spcomapgan.completion.networks import complete

        L = self.n_classes
        if soft is None:
            x = encode_condition(occupancy, cond, L)
        else:
            x = encode_soft_condition(occupancy, soft, cond >= 0)
        t = torch.from_numpy(x)[None]
        gen = self.generator
        if isinstance(gen, torch.nn.Module):
            try:
                param = next(gen.parameters())
                t = t.to(device=param.device, dtype=param.dtype)
            except StopIteration:
                pass
            was = gen.training
            gen.eval()
            try:
                with torch.no_grad():
                    out = complete(gen, t)
            finally:
                gen.train(was)
        else:
            with torch.no_grad():
                out = gen(t)
        p = out.detach().cpu().double().numpy() if isinstance(out, torch.Tensor) else np.asarray(out, np.float64)
        if p.shape != (1, L) + occupancy.shape:
            raise ValueError(
                f"generator output has shape {p.shape}, expected (1, {L}, {occupancy.shape[0]}, {occupancy.shape[1]}) "
                f"class probabilities ({L} classes from class_place_words)"
            )
        p = p[0]
        free = occupancy == FREE
        pf = p[:, free]
        if not (np.isfinite(pf).all() and (pf >= 0).all()):
            raise ValueError("generator output: class probabilities must be finite and non-negative on free cells")
        s = pf.sum(axis=0)
        pf = np.where(s > 0, pf / np.where(s > 0, s, 1.0), 1.0 / L)
        out = np.zeros_like(p)
        out[:, free] = pf
        return out

    # ---------------------------------------------------------------- alignment
    def _align(self, word_counts: np.ndarray, vocabulary, previous: np.ndarray | None):
        class_of_concept = align_concepts(word_counts, vocabulary, self._words, min_mass=self.align_min_count)
        L = self.n_classes
        concept_of_class = np.full(L, -1, dtype=np.intp)
        matched = class_of_concept >= 0
        concept_of_class[class_of_concept[matched]] = np.flatnonzero(matched)
        used = np.zeros(self.n_concepts, dtype=bool)
        used[matched] = True
        for k in range(L):  # unmatched classes: previous concept when free, else the lowest free
            if concept_of_class[k] >= 0:
                continue
            if previous is not None and previous[k] >= 0 and not used[previous[k]]:
                concept_of_class[k] = previous[k]
                used[previous[k]] = True
        for k in range(L):
            if concept_of_class[k] < 0:
                free = np.flatnonzero(~used)
                if free.size:
                    concept_of_class[k] = free[0]
                    used[free[0]] = True
        return class_of_concept, concept_of_class

    # ---------------------------------------------------------------- fit
    def fit(self, occupancy, F, S, observed, vocabulary, random_state=None) -> "SpCoMapGAN":
        """Burn-in and ``n_cycles`` generator cycles on one home (``vocabulary`` required); returns ``self``."""
        data = _Data(occupancy, F, S, observed, vocabulary, need_vocabulary=True)
        occ = data.occupancy
        if occ.shape[0] != occ.shape[1]:
            raise ValueError(f"occupancy: the generator needs a square (G, G) grid, got {occ.shape}")
        gs = getattr(self.generator, "grid_size", None)
        if isinstance(gs, (int, np.integer)) and int(gs) != occ.shape[0]:
            raise ValueError(
                f"the generator was built for {gs}x{gs} grids but occupancy is {occ.shape[0]}x{occ.shape[1]}"
            )
        rng = _as_rng(self.random_state if random_state is None else random_state)
        with _single_thread_blas():
            self._run(data, rng)
        return self

    def _run(self, data: _Data, rng: np.random.Generator) -> None:
        L, Lc = self.n_classes, self.n_concepts
        occ = data.occupancy
        G0, G1 = occ.shape
        free = occ == FREE
        Fo, So, cells = data.F, data.S, data.cells
        on_free = data.free_flat[cells]

        simple = SimpleConceptModel(Lc, self.alpha, self.chi, self.beta, self.burn_in, self.init)
        simple._fit_data(data, rng)
        log_theta, log_w = simple.log_theta_, simple.log_w_
        fc, wc = simple.feature_counts_, simple.word_counts_
        class_of_concept, concept_of_class = self._align(wc, data.vocabulary, None)

        probs_sum = np.zeros((L, G0, G1))
        cycle_labels = np.full((self.n_cycles, G0, G1), NO_LABEL, dtype=np.int8)
        C = None
        cond = np.full(G0 * G1, NO_LABEL, dtype=np.int8)
        for cycle in range(self.n_cycles):
            # 1. pseudo pi
            if C is None:
                log_pi = np.full(Lc, -np.log(Lc))
            else:
                n_cls = np.bincount(C[free], minlength=L).astype(np.float64)
                n = np.zeros(Lc)
                ok = concept_of_class >= 0
                np.add.at(n, concept_of_class[ok], n_cls[ok])
                log_pi = _log_dirichlet(rng, self.alpha + n)
            # 2. C_tmp (Eq. 15)
            lp = log_pi + concept_log_likelihood(Fo, So, log_theta, log_w)
            zc = np.argmax(lp, axis=1).astype(np.intp) if lp.size else np.zeros(0, np.intp)
            cls = class_of_concept[zc] if zc.size else zc
            cond = np.full(G0 * G1, NO_LABEL, dtype=np.int8)
            seed = (cls >= 0) & on_free
            cond[cells[seed]] = cls[seed]
            cond = cond.reshape(G0, G1)
            soft = None
            if self.soft_condition:
                post = np.exp(lp - logsumexp(lp, axis=1, keepdims=True)) if lp.size else lp
                agg = np.zeros((post.shape[0], L))
                m = class_of_concept >= 0
                agg += post[:, m] @ np.eye(L)[class_of_concept[m]]
                soft = np.zeros((G0 * G1, L))
                soft[cells[seed]] = agg[seed]
                soft = np.moveaxis(soft.reshape(G0, G1, L), -1, 0)
            # 3. C (Eqs. 16-17)
            probs = self._complete(occ, cond, soft)
            probs_sum += probs
            C = np.where(free, np.argmax(probs, axis=0), NO_LABEL).astype(np.int8)
            cycle_labels[cycle] = C
            # 4. theta, w given C
            c_obs = C.reshape(-1)[cells].astype(np.intp)
            z = np.where(c_obs >= 0, concept_of_class[np.maximum(c_obs, 0)], zc)
            z = np.where(z >= 0, z, zc)
            _, log_theta, log_w, _, fc, wc = _sample_parameters(
                rng, z, Fo, So, Lc, self.alpha, self.chi, self.beta, pi=False
            )
            # 5. re-align
            class_of_concept, concept_of_class = self._align(wc, data.vocabulary, concept_of_class)

        self.burn_in_model_ = simple
        mean = probs_sum / self.n_cycles
        self.class_probs_ = mean.astype(np.float32)
        self.entropy_ = np.where(free, _entropy(mean, axis=0), 0.0)
        if self.output == "final":
            self.labels_ = C
        else:
            self.labels_ = np.where(free, np.argmax(mean, axis=0), NO_LABEL).astype(np.int8)
        self.cycle_labels_ = cycle_labels
        self.condition_ = cond
        self.log_theta_, self.log_w_ = log_theta, log_w
        self.theta_, self.w_ = np.exp(log_theta), np.exp(log_w)
        self.feature_counts_, self.word_counts_ = fc, wc
        self.class_of_concept_ = class_of_concept
        self.concept_of_class_ = concept_of_class
        self.class_names_ = self._names
        self.class_place_words_ = self._words
        self.vocabulary_ = data.vocabulary
        self.shape_ = occ.shape
        self.observed_cells_ = cells
        self.place_word_of_class_ = self._class_place_names(wc, data.vocabulary)

    def _class_place_names(self, word_counts, vocabulary) -> list[str]:
        names = concept_place_names(word_counts, vocabulary, self._words)
        out = []
        for k in range(self.n_classes):
            c = self.concept_of_class_[k]
            name = names[c] if c >= 0 else ""
            if not name and self.name_fallback:
                name = self._words[k][0]
            out.append(name)
        return out

    def _check_fitted(self) -> None:
        if not hasattr(self, "labels_"):
            raise RuntimeError(f"{type(self).__name__} is not fitted yet: call fit(...) first")

    def predict(self) -> np.ndarray:
        """``(G, G)`` int8 class per free cell (``-1`` elsewhere)."""
        self._check_fitted()
        return self.labels_.copy()

    def predicted_place_names(self) -> np.ndarray:
        """``(G, G)`` object grid: each free cell's predicted place-name word (``""`` elsewhere).

        The word of a class is the most heard place-name word of its concept
        (``place_word_of_class_``, SPEC section 9).
        """
        self._check_fitted()
        table = np.asarray(self.place_word_of_class_ + [""], dtype=object)
        return table[np.where(self.labels_ >= 0, self.labels_, self.n_classes)]


class SpCoMapGANMRF(SpCoMapGAN):
    """**[beyond the paper]** SpCoMapGAN refined by a Potts MRF over free cells.

    After :class:`SpCoMapGAN`, each free cell's class ``z_i`` gets the unary
    ``gan_weight * log max(p_i(k), prob_floor)`` (the cycle-averaged class
    distribution) plus, on observed cells, ``obs_weight * (F_i . log theta_{c(k)} +
    S_i . log w_{c(k)})`` with ``c(k)`` the concept of class ``k`` (classes without a
    concept take the cell's lowest concept score); the neighbour term is ``gamma`` per
    4-neighbour with the same class, walls and unknown cells block it. Starting from
    the GAN's labels, ``n_mrf_sweeps`` exact checkerboard Gibbs sweeps
    (:class:`PottsSampler`) are run; ``labels_`` is each cell's most frequent class
    over the sweeps after ``mrf_burn_in`` (ties: the GAN's probability).

    Extra args: ``gamma`` (2.1), ``n_mrf_sweeps`` (50), ``mrf_burn_in`` (15),
    ``gan_weight`` (1.0), ``obs_weight`` (1.0), ``prob_floor`` (0.01).
    Fitted in addition: ``gan_labels_``, ``gan_class_probs_``, ``gan_entropy_`` (the
    SpCoMapGAN output); ``class_probs_`` and ``entropy_`` are the MRF's per-cell class
    frequencies and their entropy.
    """

    def __init__(
        self,
        generator,
        class_place_words=None,
        n_concepts=None,
        alpha: float = 1.0,
        chi: float = 1.0,
        beta: float = 0.1,
        burn_in: int = 100,
        n_cycles: int = 10,
        *,
        class_names=None,
        gamma: float = 2.1,
        n_mrf_sweeps: int = 50,
        mrf_burn_in: int = 15,
        gan_weight: float = 1.0,
        obs_weight: float = 1.0,
        prob_floor: float = 0.01,
        align_min_count: float = 0.5,
        soft_condition: bool = False,
        output: str = "final",
        name_fallback: bool = True,
        init: str = "kmeans++",
        random_state=None,
    ) -> None:
        super().__init__(
            generator, class_place_words, n_concepts, alpha, chi, beta, burn_in, n_cycles,
            class_names=class_names, align_min_count=align_min_count, soft_condition=soft_condition,
            output=output, name_fallback=name_fallback, init=init, random_state=random_state,
        )
        self.gamma = _float_param("gamma", gamma, strict=False, maximum=150.0)
        self.n_mrf_sweeps = _int_param("n_mrf_sweeps", n_mrf_sweeps, 1)
        self.mrf_burn_in = _int_param("mrf_burn_in", mrf_burn_in, 0)
        if self.mrf_burn_in >= self.n_mrf_sweeps:
            raise ValueError(f"mrf_burn_in ({mrf_burn_in}) must be < n_mrf_sweeps ({n_mrf_sweeps})")
        self.gan_weight = _float_param("gan_weight", gan_weight, strict=False)
        self.obs_weight = _float_param("obs_weight", obs_weight, strict=False)
        self.prob_floor = _float_param("prob_floor", prob_floor, maximum=1.0)

    def _run(self, data: _Data, rng: np.random.Generator) -> None:
        super()._run(data, rng)
        L = self.n_classes
        occ = data.occupancy
        free = occ == FREE
        self.gan_labels_ = self.labels_
        self.gan_class_probs_ = self.class_probs_
        self.gan_entropy_ = self.entropy_
        sampler = PottsSampler(occ, L, self.gamma, dense_cells=np.flatnonzero(free))
        pos_of_dense = np.empty(sampler.N, dtype=np.intp)
        pos_of_dense[sampler.dense_row] = np.arange(sampler.N)  # every free cell is dense
        probs = self.class_probs_.astype(np.float64).reshape(L, -1)[:, sampler.cells].T  # (N, L)
        unary = self.gan_weight * np.log(np.maximum(probs, self.prob_floor))
        on_free = data.free_flat[data.cells]
        if on_free.any():
            ll = concept_log_likelihood(data.F[on_free], data.S[on_free], self.log_theta_, self.log_w_)
            coc = self.concept_of_class_
            ll_cls = np.where(coc[None] >= 0, ll[:, np.maximum(coc, 0)], ll.min(axis=1, keepdims=True))
            pos = np.full(occ.size, -1, dtype=np.intp)
            pos[sampler.cells] = np.arange(sampler.N)
            rows = pos[data.cells[on_free]]
            unary[rows] += self.obs_weight * ll_cls
        sampler.set_potentials(np.zeros(L), unary[pos_of_dense])  # rows in dense order
        z = sampler.from_grid(np.where(free, self.gan_labels_, 0))
        counts = np.zeros((sampler.N, L))
        ar = np.arange(sampler.N)
        for s in range(self.n_mrf_sweeps):
            z = sampler.sweep(z, rng)
            if s >= self.mrf_burn_in:
                counts[ar, z] += 1.0
        freq = counts / counts.sum(axis=1, keepdims=True)
        best = np.argmax(freq + 1e-9 * probs, axis=1)
        labels = np.full(occ.size, NO_LABEL, dtype=np.int8)
        labels[sampler.cells] = best
        self.labels_ = labels.reshape(occ.shape)
        cp = np.zeros((L, occ.size))
        cp[:, sampler.cells] = freq.T
        self.class_probs_ = cp.reshape((L,) + occ.shape).astype(np.float32)
        self.entropy_ = np.where(free, _entropy(cp, axis=0).reshape(occ.shape), 0.0)
        self.sampler_ = sampler
