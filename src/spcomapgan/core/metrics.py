"""Evaluation metrics (docs/method.md#metrics), scikit-learn's definitions.

Every grid metric is computed over the evaluation set ``E``: ``FREE`` cells with a
ground-truth label (``labels >= 0``), observed or not. Grid arguments may be a single
``(G, G)`` map or any stack of maps of equal shape; a stack is pooled into one set
(compute per map and :func:`summarise` for mean and spread over homes and seeds).
A prediction of ``NO_LABEL`` on a cell of ``E`` counts as wrong for the accuracy and
as one more cluster for the ARI. Empty ``E`` gives ``NaN``.

Name-based metrics (semantic-mapping table) take 1-D sequences of place names, one
per cell of ``E`` (see :func:`names_of` to turn class indices into names).

:func:`far_cells` gives the cells of a map far from every observed cell, so a score can be
restricted to ``E`` ∩ far (docs/method.md#unobserved-cells).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd
from scipy import ndimage

from spcomapgan.core.checks import float_param
from spcomapgan.core.grid import FREE

__all__ = [
    "adjusted_rand",
    "ari",
    "cell_accuracy",
    "class_scores",
    "evaluation_mask",
    "far_cells",
    "names_of",
    "summarise",
    "word_accuracy",
]


def _same_shape(**arrays) -> list[np.ndarray]:
    out = [np.asarray(a) for a in arrays.values()]
    shapes = {a.shape for a in out}
    if len(shapes) != 1:
        desc = ", ".join(f"{k}={a.shape}" for k, a in zip(arrays, out))
        raise ValueError(f"shapes differ: {desc}")
    return out


def evaluation_mask(occupancy, labels) -> np.ndarray:
    """Boolean mask of ``E``: ``FREE`` cells with a ground-truth label ``>= 0``."""
    occupancy, labels = _same_shape(occupancy=occupancy, labels=labels)
    return (occupancy == FREE) & (labels >= 0)


def far_cells(observed, occupancy, metres_per_cell: float, radius_m: float) -> np.ndarray:
    """``(G, G)`` bool: the ``FREE`` cells farther than ``radius_m`` from every observed cell (docs/method.md#unobserved-cells).

    ``observed``: ``(G, G)`` bool, the cells with at least one observation; distances are
    Euclidean between cell centres in metres (cells x ``metres_per_cell``,
    ``scipy.ndimage.distance_transform_edt``), walls not in the way. A cell at exactly
    ``radius_m`` is not far. With no observed cell every free cell is far.
    """
    obs = np.asarray(observed)
    occ = np.asarray(occupancy)
    if obs.ndim != 2 or obs.dtype != bool:
        raise ValueError(f"observed: expected a 2-D boolean array, got {obs.dtype} {obs.shape}")
    if obs.shape != occ.shape:
        raise ValueError(f"observed: shape {obs.shape} does not match occupancy shape {occ.shape}")
    step = float_param("metres_per_cell", metres_per_cell)
    radius = float_param("radius_m", radius_m, strict=False)
    free = occ == FREE
    if not obs.any():
        return free
    return free & (ndimage.distance_transform_edt(~obs, sampling=step) > radius)


def _masked(pred, labels, occupancy) -> tuple[np.ndarray, np.ndarray]:
    pred, labels, occupancy = _same_shape(pred=pred, labels=labels, occupancy=occupancy)
    m = (occupancy == FREE) & (labels >= 0)
    return pred[m], labels[m]


def cell_accuracy(pred, labels, occupancy) -> float:
    """Fraction of cells of ``E`` whose predicted class equals the ground truth (``Acc.``)."""
    p, t = _masked(pred, labels, occupancy)
    if t.size == 0:
        return math.nan
    return float(np.mean(p == t))  # what accuracy_score gives, without its ~2 ms of checks (tested)


def adjusted_rand(labels_true, labels_pred) -> float:
    """``sklearn.metrics.adjusted_rand_score`` of two 1-D integer labelings, by its own formula.

    The pair counts come from one contingency table (a ``numpy.bincount`` of the two
    labelings' codes) and are combined exactly as scikit-learn's ``pair_confusion_matrix`` and
    ``adjusted_rand_score`` do (Python integers, the same special case), so the result is the
    same float (a test checks it); scikit-learn's input checks cost ~2.7 ms a call, 20x the
    arithmetic, and the inference-model table scores 8,400 maps.
    """
    t = np.unique(np.asarray(labels_true).ravel(), return_inverse=True)[1].astype(np.int64)
    p = np.unique(np.asarray(labels_pred).ravel(), return_inverse=True)[1].astype(np.int64)
    if t.size != p.size:
        raise ValueError(f"labels_pred: length {p.size} differs from labels_true length {t.size}")
    if t.size == 0:
        return 1.0  # scikit-learn's value for empty labelings
    k = int(p.max()) + 1
    contingency = np.bincount(t * k + p, minlength=(int(t.max()) + 1) * k).reshape(-1, k)
    n = t.size
    sum_squares = int((contingency**2).sum())
    fp = int((contingency @ contingency.sum(axis=0)).sum()) - sum_squares
    fn = int((contingency.T @ contingency.sum(axis=1)).sum()) - sum_squares
    tp = sum_squares - n
    tn = n * n - fp - fn - sum_squares
    if fn == 0 and fp == 0:
        return 1.0
    return 2.0 * (tp * tn - fn * fp) / ((tp + fn) * (fn + tn) + (tp + fp) * (fp + tn))


def ari(pred, labels, occupancy) -> float:
    """The adjusted Rand index (``sklearn.metrics.adjusted_rand_score``, :func:`adjusted_rand`)
    between ground truth and prediction over ``E``."""
    p, t = _masked(pred, labels, occupancy)
    if t.size == 0:
        return math.nan
    return adjusted_rand(t, p)


def names_of(indices, names: Sequence[str], unlabelled: str = "") -> np.ndarray:
    """Map class indices to place names; ``NO_LABEL`` (or any index < 0) -> ``unlabelled``."""
    idx = np.asarray(indices)
    if not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"indices: expected an integer array, got dtype {idx.dtype}")
    table = np.asarray(list(names) + [unlabelled], dtype=object)
    if idx.size and idx.max() >= len(names):
        raise ValueError(f"indices: class index {int(idx.max())} out of range for {len(names)} names")
    return table[np.where(idx >= 0, idx, len(names))]


def _name_codes(pred_names, true_names) -> tuple[np.ndarray, np.ndarray, list]:
    """Both name sequences as integer codes of one shared vocabulary (any hashable values), and
    that vocabulary (the names in order of first appearance, predictions first)."""
    p = np.asarray(pred_names, dtype=object).ravel()
    t = np.asarray(true_names, dtype=object).ravel()
    if p.size != t.size:
        raise ValueError(f"pred_names: length {p.size} differs from true_names length {t.size}")
    # one hash table in C (codes in order of first appearance) instead of a dict lookup per cell
    codes, vocab = pd.factorize(np.concatenate([p, t]), use_na_sentinel=False)
    codes = codes.astype(np.int64)
    return codes[: p.size], codes[p.size:], list(vocab)


def word_accuracy(pred_names, true_names) -> float:
    """Fraction of cells whose predicted place name equals the ground-truth name; NaN if empty."""
    pc, tc, _ = _name_codes(pred_names, true_names)
    if tc.size == 0:
        return math.nan
    # accuracy_score's checks cost ~2 ms a call, 20x the comparison (a test checks they agree)
    return float(np.mean(pc == tc))


def class_scores(pred_names, true_names, names: Iterable[str] | None = None) -> dict:
    """Per-place-name one-vs-rest accuracy and F1, macro-averaged (a choice beyond the paper, docs/method.md#class-accuracy-and-f1).

    For each name in ``names`` that occurs in the truth or in the prediction, the cells
    predicted with that name are scored against the cells truly of that name: the
    accuracy and F1 of the two binary vectors (what ``sklearn.metrics.accuracy_score`` and
    ``f1_score`` give; F1 is 0 where the name is predicted but absent from the truth, or the
    reverse), all names at once from one confusion matrix (a ``numpy.bincount``; those two
    functions' argument checks cost ~2 ms a call, 18 calls a map; a test checks they agree).
    ``names=None`` uses every name seen in either sequence.

    Returns ``dict(accuracy=..., f1=..., per_name={name: {"accuracy":, "f1":}}, n_names=...)``;
    ``accuracy`` and ``f1`` are NaN when no name is present.
    """
    pc, tc, vocab = _name_codes(pred_names, true_names)
    if names is None:  # the truth's names first, in order of first appearance, then the predictions' others
        names = [vocab[i] for i in dict.fromkeys([*pd.unique(tc), *range(len(vocab))])]
    code = {name: i for i, name in enumerate(vocab)}
    per_name: dict = {}
    if tc.size:
        V = len(vocab)
        conf = np.bincount(tc * V + pc, minlength=V * V).reshape(V, V)  # (true, predicted) counts
        tp = np.diag(conf)
        fn, fp = conf.sum(axis=1) - tp, conf.sum(axis=0) - tp
        n = tc.size
        for name in dict.fromkeys(names):
            i = code.get(name)
            if i is None:  # neither in the truth nor in the prediction (every name of vocab is in one of them)
                continue
            per_name[name] = {"accuracy": float((n - fn[i] - fp[i]) / n),
                              "f1": float(2 * tp[i] / (2 * tp[i] + fp[i] + fn[i]))}
    if not per_name:
        return {"accuracy": math.nan, "f1": math.nan, "per_name": {}, "n_names": 0}
    return {
        "accuracy": float(np.mean([v["accuracy"] for v in per_name.values()])),
        "f1": float(np.mean([v["f1"] for v in per_name.values()])),
        "per_name": per_name,
        "n_names": len(per_name),
    }


def summarise(values: Iterable[float], ddof: int = 1) -> dict:
    """Mean, standard deviation and count of ``values``, ignoring NaNs.

    ``std`` uses ``ddof`` (default 1, the sample standard deviation); it is 0.0 for a
    single value and NaN (like ``mean``) for none.
    """
    v = np.asarray([float(x) for x in values], dtype=np.float64)
    v = v[~np.isnan(v)]
    n = int(v.size)
    if n == 0:
        return {"mean": math.nan, "std": math.nan, "n": 0}
    std = float(np.std(v, ddof=ddof)) if n > ddof else 0.0
    return {"mean": float(v.mean()), "std": std, "n": n}
