"""Rule-based inference models (docs/method.md#baselines): nearest-neighbour label completion.

Both models turn a condition map ``C_tmp`` (``(G, G)`` int8, a class index on seed
cells and ``NO_LABEL`` elsewhere) into a full semantic map: every ``FREE`` cell gets
the label of its nearest seed, every other cell gets ``NO_LABEL``. Seeds on cells
that are not ``FREE`` are ignored (the condition tensor of the learned models
cannot show them either).

- :func:`nearest_neighbour` -- Euclidean distance, as in the paper.
- :func:`wall_aware_nearest` -- shortest 4-connected path through ``FREE`` cells
  (walls and unknown space block it). Ties between seeds at the same geodesic
  distance go to the **lowest class index** among them; the result therefore does
  not depend on the neighbour order or on how many maps are processed together.
  ``FREE`` cells that no seed can reach (a component without seeds) fall back to
  the Euclidean nearest seed.

The geodesic search is :func:`spcomapgan.core.geodesic.bfs`.

:class:`NearestSeedCompletion` wraps either model as a *generator* (condition tensor in,
class probabilities out), the idealised completion the real-space benchmark uses to tell
concept formation from completion.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from spcomapgan.completion.conditions import decode_condition
from spcomapgan.core.checks import check_occupancy
from spcomapgan.core.geodesic import bfs
from spcomapgan.core.grid import FREE, NO_LABEL

__all__ = [
    "METHODS",
    "NearestSeedCompletion",
    "nearest_neighbour",
    "predict_batch",
    "wall_aware_nearest",
]

METHODS = ("nn", "nn_wall")


# --------------------------------------------------------------------------- checks


def _check_grid(name: str, a, ndim: int) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim != ndim:
        want = "(G, G)" if ndim == 2 else "(N, G, G)"
        raise ValueError(f"{name}: expected a {want} array, got shape {a.shape}")
    if not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name}: expected an integer array, got dtype {a.dtype}")
    return a


def _check_pair(occupancy, cond_labels, ndim: int) -> tuple[np.ndarray, np.ndarray]:
    occupancy = _check_grid("occupancy", occupancy, ndim)
    cond_labels = _check_grid("cond_labels", cond_labels, ndim)
    if occupancy.shape != cond_labels.shape:
        raise ValueError(
            f"cond_labels: shape {cond_labels.shape} does not match occupancy shape {occupancy.shape}"
        )
    check_occupancy(occupancy)
    if cond_labels.size and (cond_labels.min() < NO_LABEL or cond_labels.max() > np.iinfo(np.int8).max):
        raise ValueError(f"cond_labels: values must lie in [{NO_LABEL}, 127]")
    return occupancy, cond_labels


# --------------------------------------------------------------------------- models


def _euclidean(free: np.ndarray, cond: np.ndarray) -> np.ndarray:
    """Euclidean NN on one (G, G) map; ``cond`` already restricted to free seeds."""
    out = np.full(free.shape, NO_LABEL, dtype=np.int8)
    seeds = cond >= 0
    if not seeds.any():
        return out
    idx = ndimage.distance_transform_edt(~seeds, return_distances=False, return_indices=True)
    near = cond[idx[0], idx[1]]
    out[free] = near[free]
    return out


def _free_seeds(occupancy: np.ndarray, cond_labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    free = occupancy == FREE
    cond = np.where(free & (cond_labels >= 0), cond_labels, NO_LABEL).astype(np.int8)
    return free, cond


def nearest_neighbour(occupancy, cond_labels) -> np.ndarray:
    """Every ``FREE`` cell takes the label of the Euclidean-nearest seed.

    ``occupancy`` and ``cond_labels`` are ``(G, G)`` integer arrays. Returns ``(G, G)``
    int8; non-free cells are ``NO_LABEL``; with no seed on a free cell, all
    ``NO_LABEL``. Ties are broken by ``scipy.ndimage.distance_transform_edt``
    (deterministic).
    """
    occupancy, cond_labels = _check_pair(occupancy, cond_labels, 2)
    free, cond = _free_seeds(occupancy, cond_labels)
    return _euclidean(free, cond)


def _wall_aware(occupancy: np.ndarray, cond_labels: np.ndarray) -> np.ndarray:
    """Batched wall-aware NN on ``(N, G, G)`` arrays (already validated)."""
    free, cond = _free_seeds(occupancy, cond_labels)
    seeds = cond >= 0
    dist, lab = bfs(free, seeds, seed_labels=cond)
    out = np.where(dist >= 0, lab, NO_LABEL).astype(np.int8)
    has_seed = seeds.any(axis=(-2, -1))
    unreached = free & (dist < 0)
    for i in np.flatnonzero(has_seed & unreached.any(axis=(-2, -1))):
        eu = _euclidean(free[i], cond[i])
        out[i][unreached[i]] = eu[unreached[i]]
    return out


def wall_aware_nearest(occupancy, cond_labels) -> np.ndarray:
    """Every ``FREE`` cell takes the label of the geodesically nearest seed.

    Distance is the 4-connected shortest path through ``FREE`` cells; ties go to the
    lowest class index among the equally near seeds. Free cells unreachable from every
    seed take the Euclidean-nearest seed's label. Non-free cells are ``NO_LABEL``; with
    no seed, all ``NO_LABEL``. Returns ``(G, G)`` int8.
    """
    occupancy, cond_labels = _check_pair(occupancy, cond_labels, 2)
    return _wall_aware(occupancy[None], cond_labels[None])[0]


def predict_batch(method: str, occupancy, cond_labels) -> np.ndarray:
    """Run a rule-based model on ``(N, G, G)`` batches; returns ``(N, G, G)`` int8.

    ``method``: ``"nn"`` (Euclidean) or ``"nn_wall"`` (wall-aware, processed as one
    batched search). The result equals the per-map functions map by map.
    """
    if method not in METHODS:
        raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
    occupancy, cond_labels = _check_pair(occupancy, cond_labels, 3)
    if method == "nn_wall":
        return _wall_aware(occupancy, cond_labels)
    free, cond = _free_seeds(occupancy, cond_labels)
    out = np.empty(occupancy.shape, dtype=np.int8)
    for i in range(occupancy.shape[0]):
        out[i] = _euclidean(free[i], cond[i])
    return out


class NearestSeedCompletion:
    """A rule-based model as a generator: ``(N, L+3, G, G)`` condition tensor -> ``(N, L, G, G)``
    class probabilities (docs/method.md#baselines).

    Every seed keeps its class and every other free cell takes its nearest seed's
    (``method``: ``"nn_wall"`` geodesic, ``"nn"`` Euclidean), as probabilities
    ``(1 - eps)`` for that class and ``eps / L`` spread over all; a map without seeds is
    uniform. It has no parameters to learn, so a semantic map made with it shows how good
    the condition alone is. ``grid_size``: the ``G`` a session is resampled to (any when
    ``None``).
    """

    def __init__(self, n_classes: int, grid_size: int | None = None, method: str = "nn_wall", eps: float = 0.01):
        if method not in METHODS:
            raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
        if not 0.0 <= float(eps) < 1.0:
            raise ValueError(f"eps: expected a number in [0, 1), got {eps!r}")
        self.n_classes = int(n_classes)
        self.grid_size = None if grid_size is None else int(grid_size)
        self.method = method
        self.eps = float(eps)

    def __call__(self, x) -> np.ndarray:
        t = x.detach().cpu().numpy() if hasattr(x, "detach") else np.asarray(x)
        occ, cond = decode_condition(t, self.n_classes)
        lab = predict_batch(self.method, occ, cond)
        L = self.n_classes
        probs = np.full((lab.shape[0], L) + lab.shape[1:], self.eps / L)
        n, r, c = np.nonzero(lab >= 0)
        probs[n, lab[n, r, c].astype(np.intp), r, c] += 1.0 - self.eps
        probs[~(lab >= 0).any(axis=(-2, -1))] = 1.0 / L
        return probs
