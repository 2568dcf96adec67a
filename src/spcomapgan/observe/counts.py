"""Per-cell counts of observations: bag of words, feature counts, aggregation (docs/method.md#counts-and-aggregation).

**Bag of words** (:func:`bag_of_words`). Tokens follow
:data:`spcomapgan.observe.words.TOKEN_PATTERN` (``"john's"`` is one token, distinct from
``"john"``), lower-cased, curly apostrophes normalised. By default the filler words of the
sentence templates (:data:`~spcomapgan.observe.words.TEMPLATE_STOP_WORDS`: "this", "is",
"the", "here"...) are dropped when a vocabulary is fitted, so the vocabulary is the place
names, objects and local names. Everyone silent gives a ``(T, 0)`` matrix, not an error.

**Counts.** :func:`to_counts` is SpCoMapping's convention ``floor(100 * p)`` (a ``1e-9``
tolerance keeps ``0.29 * 100`` at 29). :func:`aggregate` sums counts per cell into ``F``
(``G*G x K``) and ``S`` (``G*G x V``); :func:`aggregate_observations` does all three for one
home's :class:`~spcomapgan.observe.observations.Observations`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import sparse
from sklearn.feature_extraction.text import CountVectorizer, TfidfTransformer

from spcomapgan.core.checks import check_features, float_param, int_param
from spcomapgan.core.grid import FREE
from spcomapgan.observe.checks import square_grid, str_tuple
from spcomapgan.observe.observations import Observations
from spcomapgan.observe.words import TEMPLATE_STOP_WORDS, TOKEN_PATTERN, normalise_text

__all__ = ["aggregate", "aggregate_observations", "bag_of_words", "to_counts"]


def _words_of(obs_or_words) -> list[str]:
    if isinstance(obs_or_words, Observations):
        return list(obs_or_words.words)
    if isinstance(obs_or_words, str):
        raise ValueError("words: expected a list of utterances, got a single string")
    items = list(obs_or_words)
    if items and all(isinstance(o, Observations) for o in items):
        return [w for o in items for w in o.words]
    if not all(isinstance(w, str) for w in items):
        raise ValueError("words: expected Observations, a list of Observations, or a list of strings")
    return items


def bag_of_words(obs_or_words, vocabulary: Sequence[str] | None = None, tfidf: bool = False,
                 stop_words: str | Sequence[str] | None = "templates", sparse_output: bool = False):
    """Bag of words ``(counts (T, V), vocabulary)`` of utterances (scikit-learn ``CountVectorizer``).

    ``obs_or_words``: an :class:`Observations`, a list of them (rows concatenated in order)
    or a list of strings. Tokens follow :data:`TOKEN_PATTERN` (``"john's"`` kept whole),
    lower-cased. ``vocabulary``: fixed column words (others ignored); ``None`` fits the
    sorted vocabulary of these utterances, dropping ``stop_words`` (``"templates"``:
    :data:`TEMPLATE_STOP_WORDS`; ``"english"``: scikit-learn's list; a list; or ``None``).
    Utterances without any token (everyone silent) give a ``(T, 0)`` matrix and an empty
    vocabulary, not an error. ``tfidf``: apply ``TfidfTransformer`` (float result).
    Returns a dense array (int64 counts, float64 tf-idf) unless ``sparse_output``.
    """
    words = _words_of(obs_or_words)
    if len(words) == 0:
        raise ValueError("words: empty list of utterances (no observation steps)")
    if vocabulary is not None:
        vocabulary = list(str_tuple("vocabulary", vocabulary)) if len(vocabulary) else []
        vocabulary = [normalise_text(v) for v in vocabulary]
        if len(set(vocabulary)) != len(vocabulary):
            raise ValueError("vocabulary: entries must be unique (after lower-casing)")
        stops = None
    elif stop_words == "templates":
        stops = sorted(TEMPLATE_STOP_WORDS)
    elif stop_words is None or stop_words == "english":
        stops = stop_words
    elif isinstance(stop_words, str):
        raise ValueError(f"stop_words: expected 'templates', 'english', a list or None, got {stop_words!r}")
    else:
        stops = sorted(normalise_text(s) for s in str_tuple("stop_words", stop_words)) if len(stop_words) else None
    T = len(words)
    if vocabulary is not None and not vocabulary:
        X = sparse.csr_matrix((T, 0), dtype=np.int64)
        vocab: list[str] = []
    else:
        cv = CountVectorizer(token_pattern=TOKEN_PATTERN, preprocessor=normalise_text,
                             stop_words=stops, vocabulary=vocabulary, dtype=np.int64)
        try:
            X = cv.fit_transform(words)
            vocab = list(cv.get_feature_names_out())
        except ValueError as exc:
            if "empty vocabulary" not in str(exc):
                raise
            X = sparse.csr_matrix((T, 0), dtype=np.int64)
            vocab = []
    X = sparse.csr_matrix(X)
    if tfidf and X.shape[1]:
        X = sparse.csr_matrix(TfidfTransformer().fit_transform(X))
    elif tfidf:
        X = X.astype(np.float64)
    return (X if sparse_output else X.toarray()), vocab


# the largest count to_counts gives: integers up to 2**53 are exact in float64, and sums of many
# such counts per cell still fit int64 (a larger product used to wrap around to negative counts)
MAX_COUNT = float(2**53)


def to_counts(prob_vectors, scale: float = 100) -> np.ndarray:
    """SpCoMapping's feature counts ``floor(p * scale)`` as int64 (``1e-9`` tolerance).

    ``p * scale`` above :data:`MAX_COUNT` is a ``ValueError`` (naming the row and column), not
    an integer overflow.
    """
    p = check_features("prob_vectors", prob_vectors)
    scale = float_param("scale", scale, 0.0)
    scaled = p.astype(np.float64) * scale
    too_big = scaled > MAX_COUNT
    if too_big.any():
        r, c = np.argwhere(too_big)[0]
        raise ValueError(f"prob_vectors: row {r + 1}, value {c + 1}: {p[r, c]:g} x scale {scale:g} is too large to "
                         f"count (at most {MAX_COUNT:.3g}); features are probabilities or scores")
    return np.floor(scaled + 1e-9).astype(np.int64)


def aggregate(cells, feature_counts, word_counts, grid_size: int, occupancy=None):
    """Per-cell sums ``(F (G*G, K), S (G*G, V), observed (G*G,) bool)`` of per-step counts.

    ``cells``: ``(T,)`` flat indices; ``feature_counts``: ``(T, K)``; ``word_counts``:
    ``(T, V)`` dense or scipy-sparse (sparse in, sparse CSR out) or ``None`` (``V = 0``).
    With ``occupancy`` every cell must be ``FREE``. One sparse indicator product, no loop.
    """
    G = int_param("grid_size", grid_size, 1)
    cells = np.asarray(cells)
    if cells.ndim != 1 or not (np.issubdtype(cells.dtype, np.integer) or cells.size == 0):
        raise ValueError(f"cells: expected a 1-D integer array, got shape {cells.shape} dtype {cells.dtype}")
    cells = cells.astype(np.int64)
    T = cells.size
    if T and (cells.min() < 0 or cells.max() >= G * G):
        raise ValueError(f"cells: flat indices must lie in [0, {G * G}) for grid_size {G}")
    if occupancy is not None:
        occupancy = square_grid("occupancy", occupancy)
        if occupancy.shape[0] != G:
            raise ValueError(f"occupancy: grid size {occupancy.shape[0]} differs from grid_size {G}")
        bad = occupancy.reshape(-1)[cells] != FREE
        if bad.any():
            raise ValueError(f"cells: {int(bad.sum())} steps lie on non-free cells")
    fc = check_features("feature_counts", feature_counts, n_rows=T)
    M = sparse.csr_matrix((np.ones(T, dtype=fc.dtype if fc.dtype.kind in "iu" else np.float64),
                           (cells, np.arange(T))), shape=(G * G, T))
    F = np.asarray(M @ fc)
    if word_counts is None:
        S = np.zeros((G * G, 0), dtype=np.int64)
    elif sparse.issparse(word_counts):
        wc = sparse.csr_matrix(word_counts)
        if wc.shape[0] != T:
            raise ValueError(f"word_counts: {wc.shape[0]} rows, expected {T} (one per step)")
        if wc.nnz and (not np.isfinite(wc.data).all() or (wc.data < 0).any()):
            raise ValueError("word_counts: contains NaN, infinite or negative values")
        S = sparse.csr_matrix(M.astype(wc.dtype) @ wc)
    else:
        wc = check_features("word_counts", word_counts, n_rows=T)
        S = np.asarray(M.astype(wc.dtype) @ wc)
    observed = np.bincount(cells, minlength=G * G) > 0
    return F, S, observed


def aggregate_observations(obs: Observations, vocabulary: Sequence[str] | None = None, scale: float = 100,
                           tfidf: bool = False, stop_words="templates"):
    """``(F, S, observed, vocabulary)`` of one home: :func:`to_counts` of the features,
    :func:`bag_of_words` of the words, :func:`aggregate` per cell."""
    if len(obs) == 0:
        raise ValueError("obs: no observation steps")
    wc, vocab = bag_of_words(obs, vocabulary=vocabulary, tfidf=tfidf, stop_words=stop_words)
    F, S, observed = aggregate(obs.cells, to_counts(obs.features, scale), wc, obs.grid_size)
    return F, S, observed, vocab
