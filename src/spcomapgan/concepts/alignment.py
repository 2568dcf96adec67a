"""Concepts and classes through their place names (docs/method.md#concepts-to-classes).

- :func:`align_concepts`: concepts to classes, one-to-one, by the mass of the classes'
  place-name words in each concept's word weights (Hungarian matching);
- :func:`concept_place_names`: the most heard place-name word of each concept;
- :func:`place_word_class`: predicted place-name words back to class indices.

Words are matched case-insensitively; ``class_place_words`` follow
:func:`~spcomapgan.core.vocabulary.normalise_place_words`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from spcomapgan.core.checks import float_param
from spcomapgan.core.vocabulary import normalise_place_words

__all__ = ["align_concepts", "concept_place_names", "place_word_class", "place_word_matrix", "word_index"]


def word_index(vocabulary: Sequence[str]) -> dict[str, int]:
    """Lower-case word -> its first column in ``vocabulary``."""
    idx: dict[str, int] = {}
    for j, v in enumerate(vocabulary):
        idx.setdefault(str(v).lower(), j)
    return idx


def place_word_matrix(vocabulary: Sequence[str], class_place_words) -> np.ndarray:
    """``(V, L)`` 0/1 float64: word ``t`` of ``vocabulary`` is a place-name word of class ``k``
    (case-insensitive; a word's first column in ``vocabulary``)."""
    words, _ = normalise_place_words(list(class_place_words))
    index = word_index(list(vocabulary))
    A = np.zeros((len(vocabulary), len(words)))
    for k, toks in enumerate(words):
        for t in dict.fromkeys(toks):
            if t in index:
                A[index[t], k] = 1.0
    return A


def align_concepts(
    w,
    vocabulary: Sequence[str],
    class_place_words: Sequence[Sequence[str]],
    min_mass: float = 1e-3,
    return_scores: bool = False,
    one_to_one: bool = True,
):
    """Map concepts to classes through their place-name words (a choice beyond the paper, docs/method.md#concepts-to-classes).

    The score of concept ``l`` for class ``k`` is ``sum_t w[l, t]`` over the words ``t``
    of ``class_place_words[k]`` found in ``vocabulary`` (case-insensitive). Concepts and
    classes are matched one-to-one maximising the total score
    (``scipy.optimize.linear_sum_assignment``); a matched pair whose score is not above
    ``min_mass`` is dropped. With ``one_to_one=False`` every concept takes its best-scoring
    class instead (several concepts may share one: co-located names such as "kitchen" and
    "living" then keep a concept each and still reach their classes).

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
    min_mass = float_param("min_mass", min_mass, strict=False)
    scores = w @ place_word_matrix(voc, class_place_words)
    mapping = np.full(w.shape[0], -1, dtype=np.intp)
    if w.shape[0] and scores.shape[1] and not one_to_one:
        best = np.argmax(scores, axis=1)
        good = scores[np.arange(w.shape[0]), best] > min_mass
        mapping[good] = best[good]
    elif w.shape[0] and scores.shape[1]:
        rows, cols = linear_sum_assignment(scores, maximize=True)
        good = scores[rows, cols] > min_mass
        mapping[rows[good]] = cols[good]
    return (mapping, scores) if return_scores else mapping


def _place_vocabulary(vocabulary, class_place_words) -> tuple[np.ndarray, list[str]]:
    """Columns of the place-name words present in ``vocabulary`` (class order, no duplicates)."""
    index = word_index(vocabulary)
    cols, names = [], []
    for toks in class_place_words:
        for t in toks:
            if t in index and index[t] not in cols:
                cols.append(index[t])
                names.append(vocabulary[index[t]])
    return np.asarray(cols, dtype=np.intp), names


def concept_place_names(word_counts, vocabulary, place_words) -> list[str]:
    """Most probable place-name word of each concept (docs/method.md#place-names).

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

    ``words``: any-shaped array of words (e.g. the ``(H, W)`` grid of
    ``predicted_place_names``); returns int16 of the same shape, for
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
