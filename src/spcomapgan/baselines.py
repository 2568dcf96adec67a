"""Rule-based inference models (SPEC section 4): nearest-neighbour label completion.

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

The geodesic search is a multi-source breadth-first search done as a vectorised
frontier expansion: one numpy step per unit of path length, each step touching only
the current frontier (flat indices into a one-cell padded grid, so neighbours never
wrap around an edge or into the next map of a batch).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN

__all__ = [
    "METHODS",
    "geodesic_distance",
    "nearest_neighbour",
    "predict_batch",
    "wall_aware_nearest",
]

METHODS = ("nn", "nn_wall")

_UNSET = np.iinfo(np.int16).max  # label of a cell no seed has reached yet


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
    bad = (occupancy != FREE) & (occupancy != OCCUPIED) & (occupancy != UNKNOWN)
    if bad.any():
        raise ValueError(
            f"occupancy: values must be FREE={FREE}, OCCUPIED={OCCUPIED} or UNKNOWN={UNKNOWN}, "
            f"got {np.unique(occupancy[bad])[:5].tolist()}"
        )
    if cond_labels.size and (cond_labels.min() < NO_LABEL or cond_labels.max() > np.iinfo(np.int8).max):
        raise ValueError(f"cond_labels: values must lie in [{NO_LABEL}, 127]")
    return occupancy, cond_labels


# --------------------------------------------------------------------------- BFS core


def _pad_flat(a: np.ndarray, value) -> tuple[np.ndarray, tuple[int, ...]]:
    """Pad the last two axes by one cell of ``value`` and flatten."""
    pad = [(0, 0)] * (a.ndim - 2) + [(1, 1), (1, 1)]
    p = np.pad(a, pad, mode="constant", constant_values=value)
    return p.reshape(-1), p.shape


def _unpad(flat: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    return flat.reshape(shape)[..., 1:-1, 1:-1]


def _bfs(
    free: np.ndarray,
    seeds: np.ndarray,
    seed_labels: np.ndarray | None = None,
    max_steps: int | None = None,
    targets: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Multi-source 4-connected BFS over ``free`` cells of a ``(..., H, W)`` stack.

    Returns ``(dist, labels)``: ``dist`` int32 steps from the nearest seed (``-1`` where
    not reached), ``labels`` (only when ``seed_labels`` is given) int16 minimum seed
    label among the nearest seeds (``_UNSET`` where not reached). ``max_steps`` stops
    the expansion after that many steps; ``targets`` (bool mask) stops it as soon as
    every target cell has been reached.
    """
    seeds = seeds & free
    fp, shp = _pad_flat(free, False)
    width = shp[-1]
    offsets = np.array([-1, 1, -width, width], dtype=np.intp)  # left, right, up, down
    open_ = fp.copy()  # traversable and not yet reached
    front = np.flatnonzero(_pad_flat(seeds, False)[0])
    dist = np.full(fp.size, -1, dtype=np.int32)
    dist[front] = 0
    open_[front] = False
    lab = None
    if seed_labels is not None:
        lab = np.full(fp.size, _UNSET, dtype=np.int16)
        lab[front] = _pad_flat(np.asarray(seed_labels, dtype=np.int16), 0)[0][front]
    need = None
    if targets is not None:
        need = np.flatnonzero(_pad_flat(targets & free, False)[0])
    stamp = np.empty(fp.size, dtype=np.intp)
    step = 0
    while front.size and (max_steps is None or step < max_steps):
        if need is not None and (dist[need] >= 0).all():
            break
        nb = (front[:, None] + offsets).ravel()
        m = open_[nb]
        cand = nb[m]
        if cand.size == 0:
            break
        step += 1
        if lab is not None:
            # every reached neighbour of a new cell lies on the previous frontier, so
            # the minimum over them is the lowest label among the nearest seeds
            np.minimum.at(lab, cand, np.repeat(lab[front], 4)[m])
        open_[cand] = False
        order = np.arange(cand.size)
        stamp[cand] = order
        front = cand[stamp[cand] == order]  # one entry per new cell
        dist[front] = step
    return _unpad(dist, shp), (None if lab is None else _unpad(lab, shp))


def geodesic_distance(
    free, sources, max_steps: int | None = None, targets=None
) -> np.ndarray:
    """4-connected path length through ``free`` cells from the nearest ``sources`` cell.

    ``free`` and ``sources`` are boolean ``(G, G)`` (or ``(N, G, G)``) masks. Returns
    int32 steps, ``-1`` where unreachable (or beyond ``max_steps``, or not reached
    before every ``targets`` cell was). Sources outside ``free`` are ignored.
    """
    free = np.asarray(free, dtype=bool)
    sources = np.asarray(sources, dtype=bool)
    if free.ndim < 2 or free.shape != sources.shape:
        raise ValueError(f"sources: shape {sources.shape} must equal free shape {free.shape} (ndim >= 2)")
    if targets is not None:
        targets = np.asarray(targets, dtype=bool)
        if targets.shape != free.shape:
            raise ValueError(f"targets: shape {targets.shape} must equal free shape {free.shape}")
    if max_steps is not None and max_steps < 0:
        raise ValueError(f"max_steps: must be >= 0, got {max_steps}")
    return _bfs(free, sources, max_steps=max_steps, targets=targets)[0]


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


def geodesic_seeds(free: np.ndarray, cond_labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batched multi-source flood of ``(..., H, W)`` seed labels through ``free`` cells.

    Returns ``(dist, labels)``: int32 geodesic steps to the nearest seed and int16 the lowest
    label among the nearest seeds, both ``-1`` where no seed reaches. No Euclidean fallback.
    """
    free = np.asarray(free, dtype=bool)
    cond = np.asarray(cond_labels)
    dist, lab = _bfs(free, (cond >= 0) & free, seed_labels=np.where(cond >= 0, cond, 0))
    return dist, np.where(dist >= 0, lab, -1).astype(np.int16)


def _wall_aware(occupancy: np.ndarray, cond_labels: np.ndarray) -> np.ndarray:
    """Batched wall-aware NN on ``(N, G, G)`` arrays (already validated)."""
    free, cond = _free_seeds(occupancy, cond_labels)
    seeds = cond >= 0
    dist, lab = _bfs(free, seeds, seed_labels=cond)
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
