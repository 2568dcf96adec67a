"""Counting without scikit-learn: feature counts, per-cell sums and the bag of words' token counts.

The parts of :mod:`spcomapgan.observe.counts` that need neither scikit-learn nor anything heavy,
so that ``spcomapgan map-session`` starts without importing scikit-learn (about 2 s here):

- :func:`to_counts` (SpCoMapping's ``floor(100 * p)``) and :func:`aggregate` (per-cell sums),
  which :mod:`~spcomapgan.observe.counts` re-exports;
- :func:`count_words`: the token counts of :func:`~spcomapgan.observe.counts.bag_of_words`
  (scikit-learn's ``CountVectorizer`` with :data:`~spcomapgan.observe.words.TOKEN_PATTERN` and
  :func:`~spcomapgan.observe.words.normalise_text`) with the same vocabulary, column order and
  counts, in plain Python and numpy (``tests/test_counting.py`` compares them on random text);
- :data:`ENGLISH_STOP_WORDS`: scikit-learn's English stop-word list (``stop_words="english"``),
  word for word (the list of the Glasgow Information Retrieval Group that scikit-learn ships).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Sequence

import numpy as np
from scipy import sparse

from spcomapgan.core.checks import check_features, float_param, int_param
from spcomapgan.core.grid import FREE
from spcomapgan.observe.checks import square_grid, str_tuple
from spcomapgan.observe.words import TEMPLATE_STOP_WORDS, TOKEN_PATTERN, normalise_text

__all__ = ["ENGLISH_STOP_WORDS", "MAX_COUNT", "aggregate", "count_words", "to_counts", "word_columns"]

ENGLISH_STOP_WORDS: frozenset[str] = frozenset((
    "a about above across after afterwards again against all almost alone along already also although "
    "always am among amongst amoungst amount an and another any anyhow anyone anything anyway anywhere "
    "are around as at back be became because become becomes becoming been before beforehand behind being "
    "below beside besides between beyond bill both bottom but by call can cannot cant co con could "
    "couldnt cry de describe detail do done down due during each eg eight either eleven else elsewhere "
    "empty enough etc even ever every everyone everything everywhere except few fifteen fifty fill find "
    "fire first five for former formerly forty found four from front full further get give go had has "
    "hasnt have he hence her here hereafter hereby herein hereupon hers herself him himself his how "
    "however hundred i ie if in inc indeed interest into is it its itself keep last latter latterly least "
    "less ltd made many may me meanwhile might mill mine more moreover most mostly move much must my "
    "myself name namely neither never nevertheless next nine no nobody none noone nor not nothing now "
    "nowhere of off often on once one only onto or other others otherwise our ours ourselves out over own "
    "part per perhaps please put rather re same see seem seemed seeming seems serious several she should "
    "show side since sincere six sixty so some somehow someone something sometime sometimes somewhere "
    "still such system take ten than that the their them themselves then thence there thereafter thereby "
    "therefore therein thereupon these they thick thin third this those though three through throughout "
    "thru thus to together too top toward towards twelve twenty two un under until up upon us very via "
    "was we well were what whatever when whence whenever where whereafter whereas whereby wherein "
    "whereupon wherever whether which while whither who whoever whole whom whose why will with within "
    "without would yet you your yours yourself yourselves "
).split())
"""scikit-learn's ``ENGLISH_STOP_WORDS`` (318 words), what ``stop_words="english"`` drops."""

_TOKEN_RE = re.compile(TOKEN_PATTERN)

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


def word_columns(vocabulary: Sequence[str] | None, stop_words) -> tuple[list[str] | None, frozenset[str] | None]:
    """``(vocabulary, stop words)`` as the bag of words uses them (both ``bag_of_words`` and
    :func:`count_words`): a fixed vocabulary lower-cased and checked unique (then no stop words),
    else the stop words of ``stop_words`` (``"templates"``, ``"english"``, a list or ``None``)."""
    if vocabulary is not None:
        vocabulary = list(str_tuple("vocabulary", vocabulary)) if len(vocabulary) else []
        vocabulary = [normalise_text(v) for v in vocabulary]
        if len(set(vocabulary)) != len(vocabulary):
            raise ValueError("vocabulary: entries must be unique (after lower-casing)")
        return vocabulary, None
    if stop_words == "templates":
        return None, frozenset(TEMPLATE_STOP_WORDS)
    if stop_words is None:
        return None, None
    if stop_words == "english":
        return None, ENGLISH_STOP_WORDS
    if isinstance(stop_words, str):
        raise ValueError(f"stop_words: expected 'templates', 'english', a list or None, got {stop_words!r}")
    if not len(stop_words):
        return None, None
    return None, frozenset(normalise_text(s) for s in str_tuple("stop_words", stop_words))


def _warn_inconsistent_stop_words(stops: frozenset[str]) -> None:
    """scikit-learn's warning when a stop word's own tokens are not all stop words ("don't" -> "don")."""
    inconsistent = {t for w in stops for t in _TOKEN_RE.findall(normalise_text(w)) if t not in stops}
    if inconsistent:
        warnings.warn("Your stop_words may be inconsistent with your preprocessing. Tokenizing the stop words "
                      f"generated tokens {sorted(inconsistent)!r} not in stop_words.", stacklevel=3)


def count_words(utterances: Sequence[str], vocabulary: Sequence[str] | None = None,
                stop_words="templates") -> tuple[sparse.csr_matrix, list[str]]:
    """Token counts ``(X (T, V) int64 CSR, vocabulary)`` of ``T`` utterances, as
    :func:`~spcomapgan.observe.counts.bag_of_words` (without ``tfidf``) gives them.

    Tokens are :data:`~spcomapgan.observe.words.TOKEN_PATTERN` matches of
    :func:`~spcomapgan.observe.words.normalise_text` of each utterance. ``vocabulary``: fixed
    columns (other tokens ignored); ``None``: the sorted distinct tokens that are not
    ``stop_words`` (:func:`word_columns`). No token at all gives ``(T, 0)`` and ``[]``.
    """
    if isinstance(utterances, str):
        raise ValueError("words: expected a list of utterances, got a single string")
    utterances = list(utterances)
    if not all(isinstance(u, str) for u in utterances):
        raise ValueError("words: expected a list of strings")
    if len(utterances) == 0:
        raise ValueError("words: empty list of utterances (no observation steps)")
    vocabulary, stops = word_columns(vocabulary, stop_words)
    if stops:
        _warn_inconsistent_stop_words(stops)
    tokens = [_TOKEN_RE.findall(normalise_text(u)) for u in utterances]
    if stops:
        tokens = [[t for t in row if t not in stops] for row in tokens]
    if vocabulary is None:
        vocabulary = sorted({t for row in tokens for t in row})
    column = {word: j for j, word in enumerate(vocabulary)}
    rows = [np.array([column[t] for t in row if t in column], dtype=np.int64) for row in tokens]
    row_of = np.repeat(np.arange(len(rows)), [r.size for r in rows])
    cols = np.concatenate(rows) if rows else np.zeros(0, np.int64)
    X = sparse.csr_matrix((np.ones(cols.size, dtype=np.int64), (row_of, cols)),
                          shape=(len(utterances), len(vocabulary)), dtype=np.int64)
    X.sum_duplicates()
    return X, list(vocabulary)
