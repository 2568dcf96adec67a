"""Evaluation metrics (docs/method.md#metrics), built on scikit-learn.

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
from scipy import ndimage
from sklearn.metrics import accuracy_score, adjusted_rand_score, f1_score

from spcomapgan.core.checks import float_param
from spcomapgan.core.grid import FREE

__all__ = [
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
    return float(accuracy_score(t, p))


def ari(pred, labels, occupancy) -> float:
    """``sklearn.metrics.adjusted_rand_score`` between ground truth and prediction over ``E``."""
    p, t = _masked(pred, labels, occupancy)
    if t.size == 0:
        return math.nan
    return float(adjusted_rand_score(t, p))


def names_of(indices, names: Sequence[str], unlabelled: str = "") -> np.ndarray:
    """Map class indices to place names; ``NO_LABEL`` (or any index < 0) -> ``unlabelled``."""
    idx = np.asarray(indices)
    if not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"indices: expected an integer array, got dtype {idx.dtype}")
    table = np.asarray(list(names) + [unlabelled], dtype=object)
    if idx.size and idx.max() >= len(names):
        raise ValueError(f"indices: class index {int(idx.max())} out of range for {len(names)} names")
    return table[np.where(idx >= 0, idx, len(names))]


def _name_codes(pred_names, true_names) -> tuple[np.ndarray, np.ndarray]:
    """Both name sequences as integer codes of one shared vocabulary (any hashable values)."""
    p = list(np.asarray(pred_names, dtype=object).ravel())
    t = list(np.asarray(true_names, dtype=object).ravel())
    if len(p) != len(t):
        raise ValueError(f"pred_names: length {len(p)} differs from true_names length {len(t)}")
    vocab: dict = {}
    pc = np.array([vocab.setdefault(x, len(vocab)) for x in p], dtype=np.int64)
    tc = np.array([vocab.setdefault(x, len(vocab)) for x in t], dtype=np.int64)
    return pc, tc


def word_accuracy(pred_names, true_names) -> float:
    """Fraction of cells whose predicted place name equals the ground-truth name; NaN if empty."""
    pc, tc = _name_codes(pred_names, true_names)
    if tc.size == 0:
        return math.nan
    return float(accuracy_score(tc, pc))


def class_scores(pred_names, true_names, names: Iterable[str] | None = None) -> dict:
    """Per-place-name one-vs-rest accuracy and F1, macro-averaged (a choice beyond the paper, docs/method.md#class-accuracy-and-f1).

    For each name in ``names`` that occurs in the truth or in the prediction, the cells
    predicted with that name are scored against the cells truly of that name
    (``sklearn.metrics.accuracy_score`` and ``f1_score`` on the two binary vectors;
    F1 is 0 where the name is predicted but absent from the truth, or the reverse).
    ``names=None`` uses every name seen in either sequence.

    Returns ``dict(accuracy=..., f1=..., per_name={name: {"accuracy":, "f1":}}, n_names=...)``;
    ``accuracy`` and ``f1`` are NaN when no name is present.
    """
    p = np.asarray(pred_names, dtype=object).ravel()
    t = np.asarray(true_names, dtype=object).ravel()
    if p.shape != t.shape:
        raise ValueError(f"pred_names: length {p.size} differs from true_names length {t.size}")
    if names is None:
        names = list(dict.fromkeys(list(t) + list(p)))
    per_name: dict = {}
    for name in dict.fromkeys(names):
        yt = t == name
        yp = p == name
        if not (yt.any() or yp.any()):
            continue
        per_name[name] = {
            "accuracy": float(accuracy_score(yt, yp)),
            "f1": float(f1_score(yt, yp, zero_division=0.0)),
        }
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
