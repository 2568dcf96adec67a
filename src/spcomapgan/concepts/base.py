"""The sampler interface and the parts every spatial-concept sampler shares (docs/method.md#spatial-concepts).

The sampler interface
---------------------
Every semantic-mapping sampler (:class:`ConceptSampler`; the registered ones are listed in
:mod:`spcomapgan.concepts.registry`) is a scikit-learn-like object: hyperparameters in
``__init__`` (checked there, with clear errors), fitted state in attributes with a trailing
underscore, and

- ``fit(occupancy, F, S, observed, vocabulary=None, random_state=None)`` runs the sampler on
  one home and returns ``self`` (inputs below; ``random_state`` overrides the constructor's);
- ``labels_``: ``(H, W)`` int, the class (SpCoMapGAN) or concept (SpCoMapping, SpCoA) of
  each free cell, ``NO_LABEL`` = -1 elsewhere; ``predict()`` returns a copy;
- ``vocabulary_`` (the ``V`` words of ``S``), ``word_counts_`` ``(L_c, V)`` (word counts per
  concept of the final state) and ``beta`` (the words' Dirichlet concentration);
- ``cell_posterior()``: ``(H, W, L)`` float64 probabilities over the ``L`` labels that
  ``labels_`` uses (classes or concepts), each free cell's row summing to 1, zeros off the
  free cells;
- ``cell_entropy()``: ``(H, W)`` float64 nats, the entropy of the sampler's posterior (zeros
  off the free cells);
- ``word_probs()``: ``(H*W, V)`` float64 ``p(word | cell)``, rows summing to 1 on the free
  cells, zeros elsewhere;
- ``predicted_place_names(place_words=None)``: ``(H, W)`` object array of words, each free
  cell's predicted place name (``""`` elsewhere); ``class_labels(place_words=None)``:
  ``(H, W)`` int16 class of each free cell (``-1``: none). ``place_words``, one list of
  place-name words per class, is how concept-labelled samplers reach the classes
  (:class:`ConceptLabelSampler`); samplers that label classes themselves ignore it;
- class attributes: ``needs_generator`` (the constructor takes a completion generator,
  ``class_place_words`` and ``class_names``) and ``has_entropy`` (``fit`` sets ``entropy_``
  ``(H, W)``, the sampler's own averaged posterior entropy, which the ``infer`` stage
  reports; other samplers report NaN there).

Inputs of every sampler (one home):

- ``occupancy``: ``(H, W)`` int cell states (``FREE``, ``OCCUPIED``, ``UNKNOWN``);
- ``F``: ``(H*W, K)`` non-negative image-feature counts per cell (place-classifier
  probabilities x100, floored, summed over the cell's observations), a numpy array or
  a ``scipy.sparse`` matrix (``(H, W, K)`` is accepted too);
- ``S``: ``(H*W, V)`` word counts per cell (the same forms);
- ``observed``: ``(H*W,)`` (or ``(H, W)``) bool, the cells with observations;
- ``vocabulary``: the ``V`` words of ``S``'s columns (needed for names and alignment).

Only the observed rows of ``F`` and ``S`` are read (:class:`HomeData`). Real-valued weights
(tf-idf) work wherever counts do.

Threads: every ``fit`` runs its numpy work with single-threaded BLAS
(:func:`~spcomapgan.core.checks.single_thread_blas`): the matrix products here are small
(``(M, K) @ (K, L)``), and multi-threaded OpenBLAS on small products is up to ~100x slower
when the cores are busy. The generator's forward pass is not affected (torch has its own
threads).

Numerics shared by all samplers: Dirichlet draws are made in log space
(``log Gamma(a) = log Gamma(a + 1) + log(U) / a``), so that the small concentrations of
sparse data (``beta = 0.1`` on 0 counts) never underflow to ``log 0``. Categorical draws
use the inverse CDF with one uniform per variable (exact, like Gumbel-max, and cheaper).
Sweeps are vectorised over cells; there is no Python loop over cells except in the
reference :meth:`~spcomapgan.concepts.potts.PottsSampler.sweep_loop`.
"""

from __future__ import annotations

import copy
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
from scipy import sparse

from spcomapgan.concepts.alignment import concept_place_names, place_word_class
from spcomapgan.core.checks import check_occupancy, float_param, int_array, int_param
from spcomapgan.core.grid import FREE, NO_LABEL

__all__ = [
    "INITS",
    "MAX_LABELS",
    "ConceptLabelSampler",
    "ConceptSampler",
    "Generator",
    "HomeData",
    "check_grid",
    "check_init",
    "concentration",
    "concept_log_likelihood",
    "entropy",
    "fitted_place_names",
    "init_labels",
    "kmeanspp_labels",
    "log_dirichlet",
    "sample_parameters",
    "sample_rows",
    "set_mixture_params",
    "set_modality_weights",
    "suff_stats",
    "word_means",
]

MAX_LABELS = np.iinfo(np.int16).max
"""The most labels (concepts, classes) a sampler takes: its label grids are int16."""

INITS = ("kmeans++", "random")
"""Initialisations of the concept assignments (:func:`init_labels`)."""


@runtime_checkable
class Generator(Protocol):
    """The completion generator a sampler with ``needs_generator`` is given: the one protocol
    between the samplers and the trained networks (docs/method.md#spcomapgan).

    A call maps a condition batch, an ``(N, L+3, G, G)`` float32 numpy array (``L`` class
    channels of seeds, then occupied, unknown, free; :func:`spcomapgan.completion.conditions.encode_condition`),
    to ``(N, L, G, G)`` class probabilities, an array (float32 or float64). An ``n_classes``
    attribute (``L``), when present, is checked against the sampler's classes. Two
    implementations wrap the trained U-Net: :class:`spcomapgan.completion.numpy_unet.NumpyUNet`
    (numpy, no torch) and :class:`spcomapgan.completion.networks.ArrayGenerator` (a torch
    module in eval mode without gradients); a test double is any such function.
    """

    def __call__(self, condition: np.ndarray) -> np.ndarray: ...


# =========================================================================== checks


def check_grid(occupancy) -> np.ndarray:
    """``occupancy`` as a ``(H, W)`` integer array of ``FREE``, ``OCCUPIED``, ``UNKNOWN`` values."""
    occ = np.asarray(occupancy)
    if occ.ndim != 2:
        raise ValueError(f"occupancy: expected a (H, W) array, got shape {occ.shape}")
    return check_occupancy(int_array("occupancy", occ, 2))


def concentration(name: str, value, size: int | None = None):
    """A positive scalar, or (with ``size``) a positive vector of that length."""
    if np.ndim(value) == 0:
        return float_param(name, value)
    a = np.asarray(value, dtype=np.float64)
    if a.ndim != 1 or (size is not None and a.size != size):
        raise ValueError(f"{name}: expected a positive number or a vector of length {size}, got shape {a.shape}")
    if not (np.isfinite(a).all() and (a > 0).all()):
        raise ValueError(f"{name}: every entry must be finite and > 0")
    return a


def check_init(init) -> str:
    """``init`` when it is one of :data:`INITS`."""
    if init not in INITS:
        raise ValueError(f"init: expected one of {INITS}, got {init!r}")
    return init


def set_mixture_params(model, n_concepts, alpha, chi, beta) -> None:
    """Validate and set the hyperparameters every concept mixture shares (docs/method.md#simple-concept-model)."""
    model.n_concepts = int_param("n_concepts", n_concepts, 1, MAX_LABELS)
    model.alpha = concentration("alpha", alpha, model.n_concepts)
    model.chi = float_param("chi", chi)
    model.beta = float_param("beta", beta)


# =========================================================================== data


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


class HomeData:
    """The validated observations of one home (the inputs of ``fit``; observed rows only).

    Attributes: ``occupancy`` ``(H, W)``, ``shape``, ``observed`` ``(H*W,)`` bool,
    ``cells`` ``(M,)`` flat indices of the observed cells, ``F`` ``(M, K)`` and ``S``
    ``(M, V)`` float64 counts of those cells, ``K``, ``V``, ``vocabulary`` (``None`` when
    not given) and ``free_flat`` ``(H*W,)`` bool.
    """

    def __init__(self, occupancy, F, S, observed, vocabulary=None, need_vocabulary: bool = False):
        self.occupancy = check_grid(occupancy)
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
        self.cells = np.flatnonzero(obs)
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
        """The number of observed cells."""
        return int(self.cells.size)

    def weighted(self, feature_weight: float = 1.0, word_weight: float = 1.0) -> "HomeData":
        """These data with ``F`` and ``S`` multiplied by the modality weights (a shallow copy;
        ``self`` when both are 1): likelihood tempering, docs/method.md#modality-weights."""
        if feature_weight == 1.0 and word_weight == 1.0:
            return self
        out = copy.copy(self)
        out.F = self.F * float(feature_weight)
        out.S = self.S * float(word_weight)
        return out


def set_modality_weights(model, feature_weight, word_weight) -> None:
    """Validate and set ``feature_weight`` and ``word_weight`` (> 0; docs/method.md#modality-weights)."""
    model.feature_weight = float_param("feature_weight", feature_weight)
    model.word_weight = float_param("word_weight", word_weight)


# =========================================================================== numerics


def log_dirichlet(rng: np.random.Generator, conc: np.ndarray) -> np.ndarray:
    """Log of Dirichlet draws, one per row of ``conc`` (``(..., D)``, all > 0), no underflow.

    Uses ``Gamma(a) = Gamma(a + 1) * U**(1/a)`` in log space.
    """
    conc = np.asarray(conc, dtype=np.float64)
    g = rng.standard_gamma(conc + 1.0)
    u = 1.0 - rng.random(conc.shape)  # (0, 1]
    lg = np.log(g) + np.log(u) / conc  # finite: g > 0, u in (0, 1]
    return lg - _logsumexp(lg)


def _logsumexp(a: np.ndarray) -> np.ndarray:
    """``scipy.special.logsumexp(a, axis=-1, keepdims=True)`` for finite real ``a``, the same floats.

    scipy's own steps (the maxima taken out of the sum, ``log1p``), without its ~0.2 ms a call
    of argument handling: as much as the Dirichlet draws themselves, three times a sweep
    (a test checks the results are identical).
    """
    if a.shape[-1] == 0:  # no categories (no words): scipy's -inf
        return np.full((*a.shape[:-1], 1), -np.inf)
    top = a.max(axis=-1, keepdims=True)
    is_top = a == top
    m = is_top.sum(axis=-1, keepdims=True, dtype=a.dtype)
    s = np.exp(np.where(is_top, -np.inf, a) - top).sum(axis=-1, keepdims=True, dtype=a.dtype)
    s = np.where(s == 0, s, s / m)
    return np.log1p(s) + np.log(m) + top


def sample_rows(logits: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Inverse-CDF draw of one category per row of unnormalised ``logits`` ``(n, L)`` with uniforms ``u`` ``(n,)``."""
    n, L = logits.shape
    if n == 0:
        return np.zeros(0, dtype=np.intp)
    m = logits.max(axis=1, keepdims=True)
    c = np.cumsum(np.exp(logits - m), axis=1)
    t = u * c[:, -1]
    return np.minimum((c <= t[:, None]).sum(axis=1), L - 1).astype(np.intp)


def suff_stats(z: np.ndarray, X: np.ndarray, L: int) -> np.ndarray:
    """``(L, D)`` float64 sums of the rows of ``X`` ``(M, D)`` per label ``z`` ``(M,)`` (labels < 0 are skipped)."""
    keep = z >= 0
    if not keep.all():
        z, X = z[keep], X[keep]
    D = X.shape[1]
    if z.size == 0:
        return np.zeros((L, D))
    # one bincount over (label, column) pairs: a tenth of building a sparse one-hot matrix per call
    pairs = (np.asarray(z, dtype=np.intp)[:, None] * D + np.arange(D)).ravel()
    return np.bincount(pairs, weights=np.asarray(X, dtype=np.float64).ravel(), minlength=L * D).reshape(L, D)


def concept_log_likelihood(F: np.ndarray, S: np.ndarray, log_theta: np.ndarray, log_w: np.ndarray) -> np.ndarray:
    """``(M, L)``: ``F_i . log theta_l + S_i . log w_l`` (multinomial coefficients dropped)."""
    return F @ log_theta.T + S @ log_w.T


def entropy(p: np.ndarray, axis: int = 0) -> np.ndarray:
    """Entropy in nats of the distributions ``p`` along ``axis`` (``0 log 0 = 0``)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(p > 0, p * np.log(p), 0.0)
    return -t.sum(axis=axis)


def word_means(word_counts: np.ndarray, beta: float) -> np.ndarray:
    """``(L_c, V)`` posterior means ``(beta + counts) / sum`` of the concepts' word distributions."""
    w = np.asarray(word_counts, dtype=np.float64) + float(beta)
    return w / w.sum(axis=1, keepdims=True)


def kmeanspp_labels(F: np.ndarray, S: np.ndarray, L: int, rng: np.random.Generator) -> np.ndarray:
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


def init_labels(init: str, F, S, L, rng) -> np.ndarray:
    """``(M,)`` initial concepts of the observed cells: ``"kmeans++"`` or uniform ``"random"``."""
    if init == "kmeans++":
        return kmeanspp_labels(F, S, L, rng)
    return rng.integers(L, size=F.shape[0]).astype(np.intp)


def sample_parameters(rng, z, F, S, L, alpha, chi, beta, pi: bool = True):
    """Draw ``log pi, log theta, log w`` given assignments ``z`` (``-1``: unassigned).

    Returns ``(log_pi (L,) or None without pi, log_theta (L, K), log_w (L, V), n (L,),
    feature counts (L, K), word counts (L, V))``.
    """
    n = np.bincount(z[z >= 0], minlength=L).astype(np.float64)
    fc = suff_stats(z, F, L)
    wc = suff_stats(z, S, L)
    log_pi = log_dirichlet(rng, alpha + n) if pi else None
    log_theta = log_dirichlet(rng, chi + fc)
    log_w = log_dirichlet(rng, beta + wc)
    return log_pi, log_theta, log_w, n, fc, wc


def fitted_place_names(word_counts, vocabulary, place_words) -> list[str]:
    """Most probable place-name word of each concept of a fitted model (``""``: none heard)."""
    if vocabulary is None:
        raise ValueError("place_names: fit(...) was given no vocabulary")
    return concept_place_names(word_counts, vocabulary, place_words)


# =========================================================================== the interface


class ConceptSampler:
    """A semantic-mapping sampler: the interface of the module docstring.

    Subclasses implement ``fit`` (setting ``labels_``, ``occupancy_``, ``vocabulary_``,
    ``word_counts_``), :meth:`cell_posterior`, :meth:`cell_entropy`,
    :meth:`predicted_place_names`, :meth:`class_labels` and :meth:`_word_mass`.
    """

    needs_generator: ClassVar[bool] = False
    """The constructor takes ``(generator, class_place_words, class_names=...)``."""

    has_entropy: ClassVar[bool] = False
    """``fit`` sets ``entropy_`` ``(H, W)``, the sampler's own posterior entropy (nats)."""

    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "ConceptSampler":
        raise NotImplementedError

    def _check_fitted(self) -> None:
        if not hasattr(self, "labels_"):
            raise RuntimeError(f"{type(self).__name__} is not fitted yet: call fit(...) first")

    def predict(self) -> np.ndarray:
        """``(H, W)`` int label per free cell (``-1`` elsewhere): a copy of ``labels_``."""
        self._check_fitted()
        return self.labels_.copy()

    def _free_cells(self) -> np.ndarray:
        """Flat indices of the free cells, raster order."""
        return np.flatnonzero(self.occupancy_.reshape(-1) == FREE)

    def cell_posterior(self) -> np.ndarray:
        """``(H, W, L)`` float64 posterior over the labels of ``labels_`` (zeros off free cells)."""
        raise NotImplementedError

    def cell_entropy(self) -> np.ndarray:
        """``(H, W)`` float64 entropy (nats) of the sampler's posterior, zeros off free cells."""
        raise NotImplementedError

    def predicted_place_names(self, place_words=None) -> np.ndarray:
        """``(H, W)`` object grid: each free cell's predicted place name (``""`` elsewhere)."""
        raise NotImplementedError

    def class_labels(self, place_words=None) -> np.ndarray:
        """``(H, W)`` int16 class of each free cell (``-1``: no class or not free)."""
        raise NotImplementedError

    def _word_mass(self) -> np.ndarray:
        """``(H*W, V)`` unnormalised ``p(word | cell)``."""
        raise NotImplementedError

    def word_probs(self) -> np.ndarray:
        """``(H*W, V)`` float64 ``p(word | cell)``: rows sum to 1 on free cells, zeros elsewhere."""
        self._check_fitted()
        mass = self._word_mass()
        s = mass.sum(axis=1, keepdims=True)
        out = np.where(s > 0, mass / np.where(s > 0, s, 1.0), 0.0)
        out[self.occupancy_.reshape(-1) != FREE] = 0.0
        return out


class ConceptLabelSampler(ConceptSampler):
    """A sampler whose ``labels_`` are concepts (``L = n_concepts``), named through place words.

    A concept's place name is its most heard place-name word (:func:`concept_place_names`);
    a cell's class is the class of its concept's place name (:func:`place_word_class`).
    ``cell_posterior`` is over concepts; ``p(word | cell) = sum_c p(c | cell) wbar_c(word)``
    with ``wbar_c`` the posterior mean of concept ``c``'s word distribution. Subclasses give
    :meth:`_free_posterior`.
    """

    def _free_posterior(self) -> np.ndarray:
        """``(n_free, n_concepts)`` posterior of the free cells' concepts, rows in raster order."""
        raise NotImplementedError

    def place_names(self, place_words) -> list[str]:
        """Most probable place-name word of each concept (``""``: none heard)."""
        self._check_fitted()
        return fitted_place_names(self.word_counts_, self.vocabulary_, place_words)

    def predicted_place_names(self, place_words=None) -> np.ndarray:
        """``(H, W)`` object grid: each free cell's concept's place name (``""`` elsewhere).

        ``place_words``: one list of place-name words per class (required).
        """
        if place_words is None:
            raise ValueError(f"place_words: {type(self).__name__} names its concepts through the classes' "
                             "place-name words; pass one list per class")
        names = np.asarray(self.place_names(place_words) + [""], dtype=object)
        return names[np.where(self.labels_ >= 0, self.labels_, self.n_concepts)]

    def class_labels(self, place_words=None) -> np.ndarray:
        """``(H, W)`` int16: the class of each free cell's place name (``-1``: none or not free)."""
        names = self.predicted_place_names(place_words)
        free = self.occupancy_ == FREE
        return np.where(free, place_word_class(names, place_words), NO_LABEL).astype(np.int16)

    def cell_posterior(self) -> np.ndarray:
        self._check_fitted()
        H, W = self.occupancy_.shape
        out = np.zeros((H * W, self.n_concepts))
        out[self._free_cells()] = self._free_posterior()
        return out.reshape(H, W, self.n_concepts)

    def cell_entropy(self) -> np.ndarray:
        self._check_fitted()
        H, W = self.occupancy_.shape
        out = np.zeros(H * W)
        out[self._free_cells()] = entropy(self._free_posterior(), axis=1)
        return out.reshape(H, W)

    def _word_mass(self) -> np.ndarray:
        H, W = self.occupancy_.shape
        mass = np.zeros((H * W, len(self.vocabulary_)))
        mass[self._free_cells()] = self._free_posterior() @ word_means(self.word_counts_, self.beta)
        return mass
