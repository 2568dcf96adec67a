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
home's :class:`~spcomapgan.observe.observations.Observations`. :func:`to_counts` and
:func:`aggregate` live in :mod:`spcomapgan.observe.counting` (no scikit-learn), which also counts
the bag of words' tokens without ``CountVectorizer`` (``count_words``, the same counts) for
``map-session``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import sparse
from sklearn.feature_extraction.text import CountVectorizer, TfidfTransformer

from spcomapgan.observe.counting import MAX_COUNT, aggregate, to_counts, word_columns
from spcomapgan.observe.observations import Observations
from spcomapgan.observe.words import TOKEN_PATTERN, normalise_text

__all__ = ["MAX_COUNT", "aggregate", "aggregate_observations", "bag_of_words", "to_counts"]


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
    vocabulary, stop_set = word_columns(vocabulary, stop_words)
    stops = None if stop_set is None else sorted(stop_set)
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


def aggregate_observations(obs: Observations, vocabulary: Sequence[str] | None = None, scale: float = 100,
                           tfidf: bool = False, stop_words="templates"):
    """``(F, S, observed, vocabulary)`` of one home: :func:`to_counts` of the features,
    :func:`bag_of_words` of the words, :func:`aggregate` per cell."""
    if len(obs) == 0:
        raise ValueError("obs: no observation steps")
    wc, vocab = bag_of_words(obs, vocabulary=vocabulary, tfidf=tfidf, stop_words=stop_words)
    F, S, observed = aggregate(obs.cells, to_counts(obs.features, scale), wc, obs.grid_size)
    return F, S, observed, vocab
