"""Evidence from the place names heard in a home, for SpCoMapGAN's word-anchored options.

docs/method.md#word-anchored-conditions. Three pieces, all on one home's grid:

- :func:`class_word_evidence`: per observed cell, how many of each class's place-name words
  were heard there (the counts behind a word-anchored ``C_tmp``);
- :func:`word_anchored_seeds`: the class of each observed cell from those counts plus an
  image-evidence term of chosen weight; cells without evidence get no seed (left to the
  generator, instead of all tying to one class);
- :class:`LocalEvidence`: a distance-decaying likelihood of the heard place names, wall-aware
  (geodesic through free cells), that multiplies the generator's class probabilities: near an
  utterance its class dominates, far away the generator's room-arrangement prior does;
- :func:`region_place_names`: a class named only from the place words heard in the cells the
  final map gives it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from spcomapgan.concepts.alignment import place_word_matrix, word_index
from spcomapgan.core.checks import float_param
from spcomapgan.core.geodesic import geodesic_distance

__all__ = ["METRICS", "POOLINGS", "LocalEvidence", "class_word_evidence", "region_place_names", "word_anchored_seeds"]

METRICS = ("geodesic", "euclidean")
"""How far a heard name is from a cell (:class:`LocalEvidence`): the path through free cells, or the straight line."""

POOLINGS = ("sum", "max")
"""How a label's hearings combine at a cell (:class:`LocalEvidence`): every one counts, or only the nearest."""


def class_word_evidence(S: np.ndarray, vocabulary: Sequence[str], class_place_words) -> np.ndarray:
    """``(M, L)`` float64: per observed cell (rows of ``S``, ``(M, V)`` word counts) the summed
    counts of each class's place-name words (a word listed for two classes counts for both)."""
    return np.asarray(S, dtype=np.float64) @ place_word_matrix(vocabulary, class_place_words)


def word_anchored_seeds(evidence: np.ndarray, image_probs: np.ndarray | None, image_weight: float,
                        u: np.ndarray | None = None) -> np.ndarray:
    """``(M,)`` intp class of each observed cell's seed, ``-1`` for none.

    The score of class ``k`` is ``evidence[:, k] + image_weight * image_probs[:, k]``
    (``image_probs`` ``(M, L)``: the class posterior of the cell's image features alone).
    A cell is seeded when some score is positive: with the argmax class (ties: the larger
    image probability, then the lowest class), or, given uniforms ``u`` ``(M,)``, with a class
    drawn in proportion to the scores.
    """
    score = np.asarray(evidence, dtype=np.float64)
    if image_probs is not None and image_weight > 0:
        score = score + image_weight * image_probs
    out = np.full(score.shape[0], -1, dtype=np.intp)
    has = score.max(axis=1, initial=0.0) > 0 if score.size else np.zeros(score.shape[0], bool)
    if not has.any():
        return out
    s = score[has]
    if u is None:
        tie = 1e-9 * image_probs[has] if image_probs is not None else 0.0
        out[has] = np.argmax(s + tie, axis=1)
    else:
        c = np.cumsum(s, axis=1)
        t = np.asarray(u)[has] * c[:, -1]
        out[has] = np.minimum((c <= t[:, None]).sum(axis=1), s.shape[1] - 1)
    return out


class LocalEvidence:
    """A distance-decaying, wall-aware likelihood of the heard place names.

    An utterance heard at cell ``j`` names the class of a cell ``x`` with probability
    ``rho(d) = rho0 * exp(-d / scale)``, ``d`` the 4-connected path length (cells) from ``j``
    to ``x`` through free cells, and a uniformly random class otherwise. The likelihood
    ratio of class ``k`` at ``x`` is then ``prod_j (1 + L rho / (1 - rho))^{E_jk}``, with
    ``E_jk`` the count of class ``k``'s place words heard at ``j``; its log is
    :attr:`log_factor`, ``(L, H*W)``, added to the log of the generator's probabilities.
    Cells out of reach (more than ``6 * scale`` steps, or behind walls) get factor 1.

    Args:
        free: ``(H, W)`` bool free cells.
        cells: ``(M,)`` flat indices of the observed cells.
        evidence: ``(M, L)`` :func:`class_word_evidence` of those cells (or counts of any other
            labels, e.g. names: :func:`spcomapgan.concepts.naming.cell_name_posterior`).
        rho0: the probability that a name heard at a cell names that cell's class, ``[0, 1)``
            (0: no local evidence).
        scale: decay length in cells (> 0).
        metric: ``"geodesic"`` (the path length above) or ``"euclidean"`` (the straight-line
            distance between cell centres, walls ignored, no reach limit).
        pooling: ``"sum"`` (every hearing's log ratio adds, weighted by its count) or ``"max"``
            (per label only its nearest hearing's).
    """

    def __init__(self, free: np.ndarray, cells: np.ndarray, evidence: np.ndarray, rho0: float, scale: float,
                 metric: str = "geodesic", pooling: str = "sum"):
        free = np.asarray(free, dtype=bool)
        self.rho0 = float_param("local_rho", rho0, strict=False, maximum=0.999)
        self.scale = float_param("local_scale", scale)
        if metric not in METRICS or pooling not in POOLINGS:
            raise ValueError(f"metric / pooling: expected one of {METRICS} / {POOLINGS}, got {metric!r} / {pooling!r}")
        L = evidence.shape[1]
        self.log_factor = np.zeros((L, free.size))
        heard = evidence.sum(axis=1) > 0
        src = np.asarray(cells)[heard]
        on_free = free.reshape(-1)[src]
        src, E = src[on_free], evidence[heard][on_free]
        if self.rho0 == 0 or src.size == 0:
            return
        uniq, inv = np.unique(src, return_inverse=True)
        E_u = np.zeros((uniq.size, L))
        np.add.at(E_u, inv, E)
        if metric == "geodesic":
            stack = np.zeros((uniq.size,) + free.shape, dtype=bool)
            stack.reshape(uniq.size, -1)[np.arange(uniq.size), uniq] = True
            reach = int(np.ceil(6 * self.scale))
            d = geodesic_distance(np.broadcast_to(free, stack.shape), stack, max_steps=reach).reshape(uniq.size, -1)
        else:
            rows, cols = np.divmod(np.arange(free.size), free.shape[1])
            sr, sc = np.divmod(uniq, free.shape[1])
            d = np.hypot(rows[None] - sr[:, None], cols[None] - sc[:, None])
        rho = np.where(d >= 0, self.rho0 * np.exp(-np.maximum(d, 0) / self.scale), 0.0)
        log_lr = np.log1p(L * rho / (1.0 - rho))  # (n_src, H*W)
        if pooling == "sum":
            self.log_factor = E_u.T @ log_lr
            return
        for k in np.flatnonzero(E_u.sum(axis=0) > 0):
            self.log_factor[k] = log_lr[E_u[:, k] > 0].max(axis=0)

    def apply(self, probs: np.ndarray, free: np.ndarray) -> np.ndarray:
        """``(L, H, W)`` class probabilities times the local likelihood, renormalised on ``free`` cells."""
        if self.rho0 == 0:
            return probs
        L = probs.shape[0]
        fr = np.asarray(free, dtype=bool).reshape(-1)
        with np.errstate(divide="ignore"):
            logp = np.log(probs.reshape(L, -1)[:, fr]) + self.log_factor[:, fr]
        logp -= logp.max(axis=0, keepdims=True)
        p = np.exp(logp)
        out = np.zeros((L, fr.size))
        out[:, fr] = p / p.sum(axis=0, keepdims=True)
        return out.reshape(probs.shape)


def region_place_names(labels: np.ndarray, cells: np.ndarray, S: np.ndarray, vocabulary: Sequence[str],
                       class_place_words, n_classes: int) -> list[str]:
    """The name of each class from the place words heard in its own cells of ``labels``.

    ``labels``: ``(H, W)`` class per free cell (``-1`` elsewhere); ``cells`` ``(M,)`` and
    ``S`` ``(M, V)``: the observed cells and their word counts. Class ``k``'s name is the most
    heard of *its own* place-name words over the observed cells labelled ``k`` (ties: the
    first in its word list), ``""`` when none was heard there.
    """
    index = word_index(vocabulary)
    lab = np.asarray(labels).reshape(-1)[np.asarray(cells)]
    S = np.asarray(S, dtype=np.float64)
    names = []
    for k in range(n_classes):
        cols = [index[t] for t in dict.fromkeys(class_place_words[k]) if t in index]
        if not cols:
            names.append("")
            continue
        heard = S[lab == k][:, cols].sum(axis=0)
        names.append(vocabulary[cols[int(np.argmax(heard))]] if heard.max(initial=0) > 0 else "")
    return names
