"""The robot's path through a home: a tour of every room, resampled to ``T`` steps (docs/method.md#path-and-views).

**Policies** (docs/method.md#the-robots-tour; the ``tour`` argument of :func:`robot_path`, an
``observe.tours`` entry ``{policy: ..., <parameters>}``; :func:`tour_policy` checks it):

- ``greedy`` (the default, no parameters): :func:`spcomapgan.core.geodesic.greedy_room_tour`
  asked to visit every room: start at a random labelled cell of a random room, then repeatedly
  go to the geodesically nearest remaining room's target cell (a random labelled cell of it)
  along a shortest 4-connected path through free cells (doors open). Rooms in a free-space
  component the start cannot reach are skipped.
- ``detour`` (:func:`detour_room_tour`; ``p_detour``, ``p_revisit`` in ``[0, 1]``, default
  0.3 each): a tour that is *not* nearest-first, so its seeds look unlike the path-shaped
  training seeds. The rooms are visited in a uniformly random order (the first is the start;
  each room's target is a uniformly drawn labelled cell of it). Before each next room, with
  probability ``p_detour`` the leg first goes to a waypoint, a uniformly drawn free cell of the
  start's free-space component; after each room (but the start), with probability
  ``p_revisit`` the robot first returns to a uniformly drawn earlier-visited room (a uniformly
  drawn labelled cell of it, reachable from the start). Legs are shortest 4-connected paths
  with random tie-breaks (:func:`spcomapgan.core.geodesic.shortest_leg`). Rooms the start
  cannot reach are skipped.

**Resampling** (both policies). The cell sequence (length ``P``) is resampled to exactly
``n_steps`` positions at evenly spaced path indices ``round(i * (P - 1) / (T - 1))``; when
``P < T`` that repeats cells (the robot dwells). When ``P > T`` and a room lost every sample,
the sample nearest to the middle of that room's stretch of path (among samples whose room
keeps another one) is moved there, so every visited room keeps at least one step;
``n_steps`` smaller than the number of rooms raises ``ValueError``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from spcomapgan.core.checks import as_rng, check_occupancy, float_param, int_param
from spcomapgan.core.geodesic import geodesic_distance, greedy_room_tour, shortest_leg
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.observe.checks import square_grid

__all__ = ["DEFAULT_TOUR", "PARTS", "TOUR_NAME", "TOUR_POLICIES", "detour_room_tour", "observation_condition",
           "observation_conditions", "robot_path", "tour_policy"]

PARTS = ("all", "half")
"""The parts of a run: every step, or the steps of the *missing* condition (``half`` of runs.csv)."""
DEFAULT_TOUR = "greedy"
"""The tour whose conditions are plain ``all`` / ``half`` and whose test runs keep the original seeds."""
TOUR_NAME = re.compile(r"[a-z][a-z0-9]*")
"""A tour's name (a key of ``observe.tours``): lower-case letters and digits."""


def observation_condition(tour: str, part: str) -> str:
    """The observation-condition key of ``part`` (``all`` / ``half``) of a ``tour``'s runs:
    ``part`` for the greedy tour (:data:`DEFAULT_TOUR`), ``f"{tour}_{part}"`` otherwise."""
    if part not in PARTS:
        raise ValueError(f"unknown part '{part}' of a run (expected one of {PARTS})")
    return part if tour == DEFAULT_TOUR else f"{tour}_{part}"


def observation_conditions(tours: Iterable[str]) -> list[str]:
    """Every condition key of ``tours`` (names, in order), the greedy tour's first."""
    ordered = sorted(tours, key=lambda t: t != DEFAULT_TOUR)  # stable: the rest keep their order
    return [observation_condition(t, p) for t in ordered for p in PARTS]


def tour_policy(tour: Mapping[str, Any] | None, where: str = "tour") -> dict[str, Any]:
    """``tour`` (``{policy: name, <parameter>: value}``; ``None``: greedy) checked, defaults filled in.

    ``ValueError`` (naming ``where``) for an unknown policy, an unknown parameter or a
    probability outside ``[0, 1]``.
    """
    spec = dict(tour or {"policy": "greedy"})
    name = spec.pop("policy", None)
    if name not in TOUR_POLICIES:
        raise ValueError(f"{where}.policy: unknown tour policy {name!r} (expected one of {', '.join(TOUR_POLICIES)})")
    defaults = TOUR_POLICIES[name][1]
    unknown = sorted(set(spec) - set(defaults))
    if unknown:
        raise ValueError(f"{where}: unknown parameters {unknown} for policy '{name}' (accepted: {sorted(defaults)})")
    params = {k: float_param(f"{where}.{k}", spec.get(k, v), 0.0, strict=False, maximum=1.0) for k, v in defaults.items()}
    return {"policy": name, **params}


def detour_room_tour(free: np.ndarray, cells: np.ndarray, cell_room: np.ndarray, rng: np.random.Generator,
                     p_detour: float, p_revisit: float) -> list[int]:
    """The ``detour`` tour as flat cell indices, start cell included once (module docstring).

    ``free``: ``(H, W)`` bool; ``cells``: ``(n,)`` flat indices of the labelled free cells
    (non-empty); ``cell_room``: ``(n,)`` their room instance. Draws, in this order: the room
    permutation, one target cell per room (permutation order); then per next reachable room a
    uniform number (detour?), the waypoint, the legs' tie-breaks, and after it a uniform number
    (revisit?), the earlier room, its cell and that leg's tie-breaks. Consecutive cells are
    4-neighbours on ``free`` cells.
    """
    ids = np.unique(cell_room)
    order = rng.permutation(ids.size)  # first entry: the start room
    targets = [int(rng.choice(cells[cell_room == r])) for r in ids[order]]
    start = targets[0]
    src = np.zeros(free.shape, dtype=bool)
    src.flat[start] = True
    reach = (geodesic_distance(free, src) >= 0).reshape(-1)  # the start's free-space component
    waypoints = np.flatnonzero(reach)
    legs = [(int(ids[k]), t) for k, t in zip(order, targets) if reach[t]]
    path, cur, visited = [start], start, [legs[0][0]]
    for room, target in legs[1:]:
        if rng.random() < p_detour:
            waypoint = int(waypoints[rng.integers(waypoints.size)])
            path.extend(shortest_leg(free, cur, waypoint, rng))
            cur = waypoint
        path.extend(shortest_leg(free, cur, target, rng))
        cur = target
        if rng.random() < p_revisit:
            back = visited[int(rng.integers(len(visited)))]
            members = cells[(cell_room == back) & reach[cells]]
            goal = int(rng.choice(members))
            path.extend(shortest_leg(free, cur, goal, rng))
            cur = goal
        visited.append(room)
    return path


def _greedy_every_room(free: np.ndarray, cells: np.ndarray, cell_room: np.ndarray, rng: np.random.Generator) -> list[int]:
    """The ``greedy`` tour: every room (``n_rooms`` >= R), no step limit, so it draws nothing beyond its own choices."""
    return greedy_room_tour(free, cells, cell_room, rng, n_rooms=int(free.size), n_steps=None)


TOUR_POLICIES: dict[str, tuple[Callable[..., list[int]], dict[str, float]]] = {
    "greedy": (_greedy_every_room, {}),
    "detour": (detour_room_tour, {"p_detour": 0.3, "p_revisit": 0.3}),
}
"""Tour policy name -> (its tour ``(free, cells, cell_room, rng, **parameters)``, its parameters' defaults)."""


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


def robot_path(occupancy, labels, rooms, rng, n_steps: int, tour: Mapping[str, Any] | None = None) -> np.ndarray:
    """``(n_steps,)`` int64 flat cell indices ``r * G + c`` of a tour that visits every reachable room.

    ``occupancy``, ``labels``, ``rooms``: ``(G, G)`` integer grids (cell states, class index or
    ``-1``, room instance or ``-1``); ``tour``: the policy (:func:`tour_policy`; ``None``:
    greedy). See the module docstring: the policy's tour over every room with no step limit,
    resampled to ``n_steps`` evenly spaced positions with every visited room kept.
    Deterministic given ``rng``. Raises ``ValueError`` for a home without labelled free cells.
    """
    n_steps = int_param("n_steps", n_steps, 1)
    spec = tour_policy(tour)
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
    tour_fn = TOUR_POLICIES[spec.pop("policy")][0]
    path = np.asarray(tour_fn(free, cells, rooms.reshape(-1)[cells], rng, **spec), dtype=np.int64)
    room_of_step = rooms.reshape(-1)[path].astype(np.int64)
    room_of_step[labels.reshape(-1)[path] < 0] = -1
    return _resample_path(path, room_of_step, n_steps)
