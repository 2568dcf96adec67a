"""Condition maps ``C_tmp`` and the generator's input tensor ``I(m, x, C)`` (docs/method.md#conditions).

A *condition map* is a ``(G, G)`` int8 array like a ground-truth label grid: a class
index on the few seed cells, ``NO_LABEL`` (-1) everywhere else.

Sampling (:func:`sample_condition_labels`), in this order, each step using ``rng``:

1. **rate**: ``k = round(rho * n)`` of the ``n`` labelled cells (``labels >= 0``) keep
   their label, at least one when ``n > 0``; chosen uniformly without replacement.
   ``round`` is round-half-up (``floor(x + 0.5)``), not Python's banker's rounding.
2. **missing** (optional): ``floor(R / 2)`` of the ``R`` room instances present among
   the labelled cells are chosen uniformly and lose every kept seed. With ``R == 1``
   nothing is deleted (the map is not emptied). If the surviving rooms happen to hold
   no seed at all (low rates), the seeds of one uniformly chosen deleted room that had
   seeds are restored, so a non-empty map stays non-empty.
3. **noise** (optional): ``round(noise * k')`` of the ``k'`` surviving seeds (at least
   one when ``noise > 0`` and ``k' > 0``) get a class drawn uniformly from the
   ``n_classes - 1`` wrong ones. Noise is applied after the deletion so that the noisy
   fraction refers to the seeds the model actually sees.

Path-shaped seeds (:func:`path_condition_labels`, a choice beyond the paper, docs/method.md#path-shaped-seeds): a robot
starts at a random cell of a random room and tours a random subset of the rooms,
going each time to the geodesically nearest remaining room's target cell (a random
labelled cell of that room) along a shortest 4-connected path through free cells
(random among equally short paths). The tour is cut after ``n_steps`` cells. The
cells on the path -- optionally widened by a geodesic ``radius`` -- keep their true
labels; rooms never entered get no seed.
"""

from __future__ import annotations

import numpy as np

from spcomapgan.core.checks import as_rng, check_occupancy, int_array, round_half_up
from spcomapgan.core.geodesic import geodesic_distance, greedy_room_tour
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN

__all__ = [
    "decode_condition",
    "encode_batch",
    "encode_condition",
    "encode_soft_condition",
    "n_channels",
    "path_condition_labels",
    "sample_condition_labels",
]


def n_channels(n_classes: int) -> int:
    """Channels of the input tensor: ``L`` classes + occupied + unknown + free-unlabelled."""
    return int(n_classes) + 3


# --------------------------------------------------------------------------- checks


def _check_n_classes(n_classes, required: bool, minimum: int = 1) -> int | None:
    if n_classes is None:
        if required:
            raise ValueError("n_classes: required here (got None)")
        return None
    if isinstance(n_classes, bool) or not isinstance(n_classes, (int, np.integer)):
        raise ValueError(f"n_classes: expected an integer, got {n_classes!r}")
    if not minimum <= int(n_classes) <= 127:
        raise ValueError(f"n_classes: must lie in [{minimum}, 127] (int8 labels), got {n_classes}")
    return int(n_classes)


def _check_labels(name: str, labels: np.ndarray, n_classes: int | None) -> None:
    if labels.size == 0:
        return
    lo, hi = int(labels.min()), int(labels.max())
    if lo < NO_LABEL:
        raise ValueError(f"{name}: values must be >= {NO_LABEL}, got {lo}")
    top = 127 if n_classes is None else n_classes - 1
    if hi > top:
        raise ValueError(f"{name}: class index {hi} out of range (max {top})")


def _check_noise(noise, n_classes) -> tuple[float, int | None]:
    noise = float(noise)
    if not (0.0 <= noise < 1.0):
        raise ValueError(f"noise: must lie in [0, 1), got {noise}")
    n_classes = _check_n_classes(n_classes, required=noise > 0, minimum=2 if noise > 0 else 1)
    return noise, n_classes


def _apply_noise(values: np.ndarray, noise: float, n_classes: int, rng: np.random.Generator) -> None:
    """In place: relabel ``round(noise * len)`` (>= 1) entries with a uniform wrong class."""
    k = values.size
    if noise <= 0 or k == 0:
        return
    m = max(1, round_half_up(noise * k))
    pick = rng.choice(k, size=m, replace=False)
    shift = rng.integers(1, n_classes, size=m)  # 1..L-1: never the true class
    values[pick] = ((values[pick].astype(np.int64) + shift) % n_classes).astype(values.dtype)


# --------------------------------------------------------------------------- sampling


def sample_condition_labels(
    labels,
    rooms,
    rho: float,
    rng,
    noise: float = 0.0,
    missing: bool = False,
    n_classes: int | None = None,
) -> np.ndarray:
    """Random condition map ``C_tmp`` from a ground-truth label grid.

    Args:
        labels: ``(G, G)`` int class index on labelled free cells, ``-1`` elsewhere
            (every cell with ``labels >= 0`` is taken to be a labelled free cell).
        rooms: ``(G, G)`` int room instance index on labelled cells (only read when
            ``missing``; may then be ``None`` otherwise).
        rho: assignment rate in ``(0, 1]``: ``round(rho * n)`` (at least 1) of the ``n``
            labelled cells keep their label.
        rng: ``numpy.random.Generator`` (or an integer seed).
        noise: fraction in ``[0, 1)`` of the kept labels replaced by a uniformly drawn
            wrong class (needs ``n_classes >= 2``).
        missing: delete every kept label of ``floor(R / 2)`` uniformly chosen room
            instances (nothing when ``R == 1``; see the module docstring).
        n_classes: ``L``; required when ``noise > 0``, otherwise only used to check
            ``labels``.

    Returns:
        ``(G, G)`` int8 condition labels, ``-1`` on every cell without a seed.
    """
    labels = int_array("labels", labels, 2)
    if isinstance(rho, bool) or not isinstance(rho, (int, float, np.integer, np.floating)):
        raise ValueError(f"rho: expected a number in (0, 1], got {rho!r}")
    rho = float(rho)
    if not (0.0 < rho <= 1.0):
        raise ValueError(f"rho: must lie in (0, 1], got {rho}")
    noise, n_classes = _check_noise(noise, n_classes)
    _check_labels("labels", labels, n_classes)
    rng = as_rng(rng, "rng")
    if missing or rooms is not None:
        if rooms is None:
            raise ValueError("rooms: required when missing=True (got None)")
        rooms = int_array("rooms", rooms, 2)
        if rooms.shape != labels.shape:
            raise ValueError(f"rooms: shape {rooms.shape} does not match labels shape {labels.shape}")

    flat = labels.reshape(-1)
    cells = np.flatnonzero(flat >= 0)
    out = np.full(flat.shape, NO_LABEL, dtype=np.int8)
    n = cells.size
    if n == 0:
        return out.reshape(labels.shape)
    k = min(n, max(1, round_half_up(rho * n)))
    kept = np.sort(rng.choice(cells, size=k, replace=False))

    if missing:
        room_flat = rooms.reshape(-1)
        if (room_flat[cells] < 0).any():
            raise ValueError("rooms: every labelled cell needs a room instance index >= 0 when missing=True")
        ids = np.unique(room_flat[cells])
        n_del = ids.size // 2
        if n_del:
            deleted = rng.choice(ids, size=n_del, replace=False)
            gone = np.isin(room_flat[kept], deleted)
            if gone.all():
                # keep the map non-empty: restore one deleted room that holds seeds
                with_seeds = np.unique(room_flat[kept])
                back = rng.choice(with_seeds)
                gone &= room_flat[kept] != back
            kept = kept[~gone]

    values = flat[kept].astype(np.int8)
    if noise > 0:
        _apply_noise(values, noise, n_classes, rng)
    out[kept] = values
    return out.reshape(labels.shape)


def path_condition_labels(
    occupancy,
    labels,
    rooms,
    rng,
    n_steps: int | None,
    n_rooms: int | None = None,
    radius: int = 0,
    noise: float = 0.0,
    n_classes: int | None = None,
    return_path: bool = False,
):
    """Path-shaped condition map: seeds along a simulated robot tour.

    The tour is :func:`spcomapgan.core.geodesic.greedy_room_tour` over the labelled free
    cells: ``n_rooms`` rooms (default: uniform in ``1..R``), nearest room next, cut after
    ``n_steps`` cells (``None``: no limit).

    Every labelled cell within geodesic distance ``radius`` (through free cells) of the
    path keeps its true label; ``noise`` then relabels a fraction of those seeds as in
    :func:`sample_condition_labels`.

    Returns the ``(G, G)`` int8 condition map, and with ``return_path`` also the path
    as an ``(P, 2)`` int array of ``(row, col)`` cells.
    """
    occupancy = int_array("occupancy", occupancy, 2)
    labels = int_array("labels", labels, 2)
    rooms = int_array("rooms", rooms, 2)
    for name, a in (("labels", labels), ("rooms", rooms)):
        if a.shape != occupancy.shape:
            raise ValueError(f"{name}: shape {a.shape} does not match occupancy shape {occupancy.shape}")
    check_occupancy(occupancy)
    if n_steps is not None:
        if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
            raise ValueError(f"n_steps: expected a positive integer or None, got {n_steps!r}")
    if isinstance(radius, bool) or not isinstance(radius, (int, np.integer)) or radius < 0:
        raise ValueError(f"radius: expected a non-negative integer, got {radius!r}")
    noise, n_classes = _check_noise(noise, n_classes)
    _check_labels("labels", labels, n_classes)
    rng = as_rng(rng, "rng")

    G1 = occupancy.shape[1]
    free = occupancy == FREE
    labelled = free & (labels >= 0)
    out = np.full(occupancy.shape, NO_LABEL, dtype=np.int8)
    empty_path = np.zeros((0, 2), dtype=np.intp)
    if not labelled.any():
        return (out, empty_path) if return_path else out
    if (rooms[labelled] < 0).any():
        raise ValueError("rooms: every labelled free cell needs a room instance index >= 0")

    cells = np.flatnonzero(labelled)
    cell_room = rooms.reshape(-1)[cells]
    path = greedy_room_tour(free, cells, cell_room, rng, n_rooms, n_steps)

    on_path = np.zeros(occupancy.shape, dtype=bool)
    on_path.flat[path] = True
    if radius > 0:
        on_path = geodesic_distance(free, on_path, max_steps=radius) >= 0
    keep = np.flatnonzero((on_path & labelled).reshape(-1))
    values = labels.reshape(-1)[keep].astype(np.int8)
    if noise > 0:
        _apply_noise(values, noise, n_classes, rng)
    out.flat[keep] = values
    if return_path:
        p = np.asarray(path, dtype=np.intp)
        return out, np.stack([p // G1, p % G1], axis=1)
    return out


# --------------------------------------------------------------------------- encoding


def _channel_index(occupancy: np.ndarray, cond_labels: np.ndarray, n_classes: int) -> np.ndarray:
    L = n_classes
    idx = np.where(cond_labels >= 0, cond_labels, L + 2).astype(np.int16)
    idx[occupancy == OCCUPIED] = L
    idx[occupancy == UNKNOWN] = L + 1
    return idx


def encode_batch(occupancy, cond_labels, n_classes: int) -> np.ndarray:
    """``(N, L+3, G, G)`` float32 one-hot input tensors for a batch of condition maps.

    Channel of a cell: ``OCCUPIED`` -> ``L``, ``UNKNOWN`` -> ``L+1``, ``FREE`` with a
    seed -> its class, ``FREE`` without -> ``L+2``. Occupancy wins over a seed on a
    non-free cell. Exactly one channel is 1 per cell.
    """
    occupancy = int_array("occupancy", occupancy, 3)
    cond_labels = int_array("cond_labels", cond_labels, 3)
    if cond_labels.shape != occupancy.shape:
        raise ValueError(
            f"cond_labels: shape {cond_labels.shape} does not match occupancy shape {occupancy.shape}"
        )
    L = _check_n_classes(n_classes, required=True)
    check_occupancy(occupancy)
    _check_labels("cond_labels", cond_labels, L)
    idx = _channel_index(occupancy, cond_labels, L)
    out = np.zeros((occupancy.shape[0], L + 3) + occupancy.shape[1:], dtype=np.float32)
    np.put_along_axis(out, idx[:, None].astype(np.intp), np.float32(1.0), axis=1)
    return out


def encode_condition(occupancy, cond_labels, n_classes: int) -> np.ndarray:
    """``(L+3, G, G)`` float32 one-hot input tensor ``I(m, x, C)`` of one map (see :func:`encode_batch`)."""
    occupancy = int_array("occupancy", occupancy, 2)
    cond_labels = int_array("cond_labels", cond_labels, 2)
    return encode_batch(occupancy[None], cond_labels[None], n_classes)[0]


def encode_soft_condition(occupancy, probs, labelled_mask, channels_last: bool = False) -> np.ndarray:
    """Input tensor whose labelled cells carry a categorical distribution over classes.

    Args:
        occupancy: ``(G, G)`` (or ``(N, G, G)``) cell states.
        probs: ``(L, G, G)`` (or ``(N, L, G, G)``) non-negative class weights; with
            ``channels_last`` ``(G, G, L)`` (or ``(N, G, G, L)``). Read only on labelled
            free cells, where each cell's weights are normalised to sum to 1.
        labelled_mask: boolean, shape of ``occupancy``: cells that carry a distribution.
            Only ``FREE`` cells count; the others follow the occupancy.

    Returns:
        ``(L+3, G, G)`` (or ``(N, L+3, G, G)``) float32; channels ``L``, ``L+1``, ``L+2``
        one-hot as in :func:`encode_batch`; channels sum to 1 on every cell.
    """
    occupancy = int_array("occupancy", occupancy, (2, 3))
    batched = occupancy.ndim == 3
    probs = np.asarray(probs)
    if probs.ndim != occupancy.ndim + 1:
        raise ValueError(f"probs: expected {occupancy.ndim + 1}-D array, got shape {probs.shape}")
    if not (np.issubdtype(probs.dtype, np.floating) or np.issubdtype(probs.dtype, np.integer)):
        raise ValueError(f"probs: expected a numeric array, got dtype {probs.dtype}")
    if channels_last:
        probs = np.moveaxis(probs, -1, -3)
    if not batched:
        occupancy, probs = occupancy[None], probs[None]
    if probs.shape[:1] + probs.shape[2:] != occupancy.shape:
        raise ValueError(
            f"probs: shape {probs.shape[1:] if not batched else probs.shape} does not match occupancy "
            f"shape {occupancy.shape[1:] if not batched else occupancy.shape} (class axis "
            f"{'last' if channels_last else 'first'})"
        )
    L = _check_n_classes(probs.shape[1], required=True)
    labelled_mask = np.asarray(labelled_mask)
    if labelled_mask.dtype != bool:
        raise ValueError(f"labelled_mask: expected a boolean array, got dtype {labelled_mask.dtype}")
    if not batched:
        labelled_mask = labelled_mask[None]
    if labelled_mask.shape != occupancy.shape:
        raise ValueError(
            f"labelled_mask: shape {labelled_mask.shape[1:] if not batched else labelled_mask.shape} "
            f"does not match occupancy"
        )
    check_occupancy(occupancy)

    lab = labelled_mask & (occupancy == FREE)
    p = np.moveaxis(probs, 1, -1)[lab].astype(np.float64)  # (M, L)
    if p.size:
        if not np.isfinite(p).all() or (p < 0).any():
            raise ValueError("probs: weights on labelled cells must be finite and non-negative")
        s = p.sum(axis=1, keepdims=True)
        if (s <= 0).any():
            raise ValueError("probs: every labelled cell needs a positive total weight")
        p = p / s
    idx = _channel_index(occupancy, np.full(occupancy.shape, NO_LABEL, np.int8), L)
    out = np.zeros((occupancy.shape[0], L + 3) + occupancy.shape[1:], dtype=np.float32)
    np.put_along_axis(out, idx[:, None].astype(np.intp), np.float32(1.0), axis=1)
    view = np.moveaxis(out, 1, -1)  # (N, G, G, L+3) view
    cls = np.zeros((p.shape[0], L + 3), dtype=np.float32)
    cls[:, :L] = p
    view[lab] = cls
    return out if batched else out[0]


def decode_condition(tensor, n_classes: int) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`encode_condition` / :func:`encode_batch` (argmax per cell).

    ``tensor``: ``(L+3, G, G)`` or ``(N, L+3, G, G)``. Returns ``(occupancy,
    cond_labels)`` int8 arrays of shape ``(G, G)`` (or ``(N, G, G)``). A soft labelled
    cell decodes to its most probable class.
    """
    t = np.asarray(tensor)
    L = _check_n_classes(n_classes, required=True)
    if t.ndim not in (3, 4) or t.shape[-3] != L + 3:
        raise ValueError(f"tensor: expected (L+3, G, G) or (N, L+3, G, G) with L+3={L + 3}, got {t.shape}")
    idx = np.argmax(t, axis=-3)
    occ = np.full(idx.shape, FREE, dtype=np.int8)
    occ[idx == L] = OCCUPIED
    occ[idx == L + 1] = UNKNOWN
    cond = np.where(idx < L, idx, NO_LABEL).astype(np.int8)
    return occ, cond
