"""The robot's path through a test home: a greedy tour of every room, resampled to ``T`` steps (docs/method.md#path-and-views).

**Path** (:func:`robot_path`). The tour is :func:`spcomapgan.core.geodesic.greedy_room_tour`
asked to visit every room: start at a random labelled cell of a random room, then repeatedly
go to the geodesically nearest remaining room's target cell (a random labelled cell of it)
along a shortest 4-connected path through free cells (doors open). Rooms in a free-space
component the start cannot reach are skipped. The cell sequence (length ``P``) is resampled to
exactly ``n_steps`` positions at evenly spaced path indices ``round(i * (P - 1) / (T - 1))``;
when ``P < T`` that repeats cells (the robot dwells). When ``P > T`` and a room lost every
sample, the sample nearest to the middle of that room's stretch of path (among samples whose
room keeps another one) is moved there, so every visited room keeps at least one step;
``n_steps`` smaller than the number of rooms raises ``ValueError``.
"""

from __future__ import annotations

import numpy as np

from spcomapgan.core.checks import as_rng, check_occupancy, int_param
from spcomapgan.core.geodesic import greedy_room_tour
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.observe.checks import square_grid

__all__ = ["robot_path"]


def _resample_path(path: np.ndarray, room_of_step: np.ndarray, n_steps: int) -> np.ndarray:
    """``(n_steps,)`` cells of ``path`` (``(P,)`` flat cells) at evenly spaced indices, every room kept.

    ``room_of_step``: ``(P,)`` room instance of each path cell, ``-1`` on unlabelled cells.
    """
    P = path.size
    idx = np.floor(np.linspace(0, P - 1, n_steps) + 0.5).astype(np.int64)
    if P <= n_steps:
        return path[idx]
    rooms_seen, first = np.unique(room_of_step[room_of_step >= 0], return_index=True)
    want = rooms_seen[np.argsort(first)]  # in order of first visit
    if want.size > n_steps:
        raise ValueError(f"n_steps: {n_steps} steps cannot visit all {want.size} rooms of the path")
    protected: set[int] = set()
    for r in want:
        cur = room_of_step[idx]
        if (cur == r).any():
            continue
        occ = np.flatnonzero(room_of_step == r)
        k = int(occ[occ.size // 2])
        counts = {int(a): int(b) for a, b in zip(*np.unique(cur[cur >= 0], return_counts=True))}
        ok = np.array([(int(v) not in protected) and (c < 0 or counts[int(c)] > 1) for v, c in zip(idx, cur)])
        if not ok.any():
            raise ValueError(f"n_steps: {n_steps} steps cannot visit all {want.size} rooms of the path")
        cand = np.flatnonzero(ok)
        j = int(cand[np.argmin(np.abs(idx[cand] - k))])
        idx[j] = k
        protected.add(k)
        idx.sort()
    return path[idx]


def robot_path(occupancy, labels, rooms, rng, n_steps: int) -> np.ndarray:
    """``(n_steps,)`` int64 flat cell indices ``r * G + c`` of a tour that visits every reachable room.

    ``occupancy``, ``labels``, ``rooms``: ``(G, G)`` integer grids (cell states, class index or
    ``-1``, room instance or ``-1``). See the module docstring: the greedy nearest-room tour
    over every room with no step limit, resampled to ``n_steps`` evenly spaced positions with
    every visited room kept. Deterministic given ``rng``. Raises ``ValueError`` for a home
    without labelled free cells.
    """
    n_steps = int_param("n_steps", n_steps, 1)
    occupancy = square_grid("occupancy", occupancy)
    labels = square_grid("labels", labels, occupancy.shape)
    rooms = square_grid("rooms", rooms, occupancy.shape)
    check_occupancy(occupancy)
    if labels.size and labels.min() < NO_LABEL:
        raise ValueError(f"labels: values must be >= {NO_LABEL}, got {int(labels.min())}")
    rng = as_rng(rng, "rng")
    free = occupancy == FREE
    labelled = free & (labels >= 0)
    if not labelled.any():
        raise ValueError("labels: the home has no labelled free cell, so there is no room to visit")
    if (rooms[labelled] < 0).any():
        raise ValueError("rooms: every labelled free cell needs a room instance index >= 0")
    cells = np.flatnonzero(labelled)
    # every room (n_rooms >= R) and no step limit: the tour draws nothing beyond its own choices
    tour = greedy_room_tour(free, cells, rooms.reshape(-1)[cells], rng, n_rooms=int(occupancy.size), n_steps=None)
    path = np.asarray(tour, dtype=np.int64)
    room_of_step = rooms.reshape(-1)[path].astype(np.int64)
    room_of_step[labels.reshape(-1)[path] < 0] = -1
    return _resample_path(path, room_of_step, n_steps)
