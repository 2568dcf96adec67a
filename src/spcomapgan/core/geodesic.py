"""Geodesic search on occupancy grids: 4-connected shortest paths through free cells.

Used by the wall-aware baseline, the generator's seed propagation, path-shaped conditions,
the robot's tour and the real-space evaluation (docs/method.md#geodesic-search).

The search is a multi-source breadth-first search done as a vectorised frontier expansion:
one numpy step per unit of path length, each step touching only the current frontier (flat
indices into a one-cell padded grid, so neighbours never wrap around an edge or into the next
map of a batch). Ties between seeds at the same distance go to the **lowest label** among them,
so results do not depend on the neighbour order or on how many maps are processed together.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

__all__ = ["UNSET", "bfs", "geodesic_distance", "geodesic_fields", "geodesic_seeds", "greedy_room_tour",
           "shortest_leg", "walk_back"]

UNSET = np.iinfo(np.int16).max  # label of a cell no seed has reached yet


def _pad_flat(a: np.ndarray, value) -> tuple[np.ndarray, tuple[int, ...]]:
    """Pad the last two axes by one cell of ``value`` and flatten."""
    pad = [(0, 0)] * (a.ndim - 2) + [(1, 1), (1, 1)]
    p = np.pad(a, pad, mode="constant", constant_values=value)
    return p.reshape(-1), p.shape


def _unpad(flat: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    return flat.reshape(shape)[..., 1:-1, 1:-1]


def bfs(
    free: np.ndarray,
    seeds: np.ndarray,
    seed_labels: np.ndarray | None = None,
    max_steps: int | None = None,
    targets: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Multi-source 4-connected BFS over ``free`` cells of a ``(..., H, W)`` stack.

    Returns ``(dist, labels)``: ``dist`` int32 steps from the nearest seed (``-1`` where
    not reached), ``labels`` (only when ``seed_labels`` is given) int16 minimum seed
    label among the nearest seeds (:data:`UNSET` where not reached). ``max_steps`` stops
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
        lab = np.full(fp.size, UNSET, dtype=np.int16)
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
    return bfs(free, sources, max_steps=max_steps, targets=targets)[0]


def geodesic_seeds(free: np.ndarray, cond_labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batched multi-source flood of ``(..., H, W)`` seed labels through ``free`` cells.

    Returns ``(dist, labels)``: int32 geodesic steps to the nearest seed and int16 the lowest
    label among the nearest seeds, both ``-1`` where no seed reaches. No Euclidean fallback.
    """
    free = np.asarray(free, dtype=bool)
    cond = np.asarray(cond_labels)
    dist, lab = bfs(free, (cond >= 0) & free, seed_labels=np.where(cond >= 0, cond, 0))
    return dist, np.where(dist >= 0, lab, -1).astype(np.int16)


def greedy_room_tour(free: np.ndarray, cells: np.ndarray, cell_room: np.ndarray, rng: np.random.Generator,
                     n_rooms: int | None, n_steps: int | None) -> list[int]:
    """A robot's tour of rooms as flat cell indices (docs/method.md#the-robots-tour).

    ``free``: ``(H, W)`` bool; ``cells``: flat indices of the labelled free cells (non-empty);
    ``cell_room``: their room instance. The tour starts at a uniformly drawn cell of a uniformly
    drawn room and visits ``n_rooms`` rooms in all (``None``: uniform in ``1..R``; the start room
    counts, the others drawn uniformly without replacement). Each room's target is one of its
    cells, drawn uniformly; the next room is always the remaining one whose target is
    geodesically nearest, reached by a shortest 4-connected path through ``free`` cells (ties
    between equally short paths drawn at random). Unreachable rooms are skipped. The tour is cut
    after ``n_steps`` cells (``None``: no limit).
    """
    ids = np.unique(cell_room)
    R = ids.size
    if n_rooms is None:
        n_rooms = int(rng.integers(1, R + 1))
    elif isinstance(n_rooms, bool) or not isinstance(n_rooms, (int, np.integer)) or n_rooms < 1:
        raise ValueError(f"n_rooms: expected a positive integer or None, got {n_rooms!r}")
    n_rooms = min(int(n_rooms), R)

    order = rng.permutation(R)[:n_rooms]  # first entry: the start room
    targets = []
    for r in ids[order]:
        members = cells[cell_room == r]
        targets.append(int(rng.choice(members)))
    limit = np.inf if n_steps is None else int(n_steps)
    # every leg starts at a target, so one search from each target gives every distance the tour
    # reads (the same values as a BFS per leg stopped at the remaining targets)
    fields = geodesic_fields(free, targets) if len(targets) > 1 and limit > 1 else None
    path = [targets[0]]
    cur, remaining = 0, list(range(1, len(targets)))  # indices into targets
    while remaining and len(path) < limit:
        d_t = fields[cur, [targets[i] for i in remaining]]
        reach = d_t >= 0
        if not reach.any():
            break
        best = int(np.argmin(np.where(reach, d_t, np.iinfo(np.int32).max)))
        goal = remaining[best]
        remaining = [t for i, t in enumerate(remaining) if reach[i] and i != best]
        path.extend(walk_back(fields[cur].reshape(free.shape), targets[goal], rng))
        cur = goal
    if n_steps is not None:
        path = path[: int(n_steps)]
    return path


def geodesic_fields(free: np.ndarray, sources) -> np.ndarray:
    """Single-source distances from each of ``sources`` (flat indices of ``(H, W)`` ``free`` cells).

    Returns ``(len(sources), H * W)`` int32 4-connected steps through free cells, ``-1`` where
    unreachable: row ``i`` equals :func:`geodesic_distance` from ``sources[i]`` alone. One
    breadth-first search per source in scipy's compiled graph code, on the grid's graph built
    once, which is what makes a tour's many single-source searches cheap.
    """
    free = np.asarray(free, dtype=bool)
    if free.ndim != 2:
        raise ValueError(f"free: expected a (H, W) mask, got shape {free.shape}")
    H, W = free.shape
    # the graph in both directions, built straight into CSR (rows sorted, so no conversion in scipy)
    cell = np.arange(H * W).reshape(H, W)
    right = free[:, :-1] & free[:, 1:]
    down = free[:-1, :] & free[1:, :]
    a = np.concatenate([cell[:, :-1][right], cell[:-1, :][down]])
    b = np.concatenate([cell[:, 1:][right], cell[1:, :][down]])
    src, dst = np.concatenate([a, b]), np.concatenate([b, a])
    order = np.argsort(src, kind="stable")
    indptr = np.zeros(H * W + 1, dtype=np.int32)
    np.cumsum(np.bincount(src, minlength=H * W), out=indptr[1:])
    graph = csr_matrix((np.ones(src.size), dst[order].astype(np.int32), indptr), shape=(H * W, H * W))
    sources = np.asarray(sources, dtype=np.intp)
    dist = shortest_path(graph, directed=True, unweighted=True, indices=sources)
    out = np.full(dist.shape, -1, dtype=np.int32)
    finite = np.isfinite(dist)
    out[finite] = dist[finite]
    out[~free.reshape(-1)[sources]] = -1  # as the BFS: a source off free space reaches nothing
    return out


def walk_back(dist: np.ndarray, goal: int, rng: np.random.Generator) -> list[int]:
    """The leg of a shortest 4-connected path to ``goal``, traced back along ``dist`` (docs/method.md#the-robots-tour).

    ``dist``: ``(H, W)`` int steps from a single source cell (:func:`geodesic_distance`, at
    least up to the goal's distance); ``goal``: a flat cell index it reached. Returns the flat
    cells after the source up to and including ``goal`` (``dist[goal]`` cells; ``[]`` when the
    goal is the source), in walking order. From the goal back, each step goes to a 4-neighbour
    at distance ``d - 1``, drawn uniformly by ``rng.integers`` when there are several (one draw
    per such step, none otherwise), so ties between equally short paths are random.
    """
    G0, G1 = dist.shape
    r, c = divmod(int(goal), G1)
    d = int(dist[r, c])
    if d < 0:
        raise ValueError(f"goal: cell ({r}, {c}) is not reached by the search")
    if d == 0:
        return []
    # a padded flat list: plain int lookups, and the border (-1) is never a candidate
    width = G1 + 2
    flat = np.pad(dist, 1, constant_values=-1).ravel().tolist()
    steps = (-1, 1, -width, width)  # left, right, up, down: the candidates' order
    p = (r + 1) * width + c + 1
    leg = [int(goal)]
    while d > 1:
        d -= 1
        ok = [p + s for s in steps if flat[p + s] == d]
        p = ok[int(rng.integers(len(ok)))] if len(ok) > 1 else ok[0]
        row, col = divmod(p, width)
        leg.append((row - 1) * G1 + col - 1)
    return leg[::-1]


def shortest_leg(free: np.ndarray, start: int, goal: int, rng: np.random.Generator) -> list[int]:
    """A shortest 4-connected path from flat cell ``start`` to ``goal`` through ``(H, W)`` ``free`` cells.

    One single-source search from ``start`` (stopped once ``goal`` is reached), then
    :func:`walk_back` (random tie-breaks): the cells after ``start`` up to ``goal``, ``[]`` when
    they are the same cell. ``ValueError`` when ``goal`` cannot be reached.
    """
    src = np.zeros(free.shape, dtype=bool)
    src.flat[int(start)] = True
    tmask = np.zeros(free.shape, dtype=bool)
    tmask.flat[int(goal)] = True
    return walk_back(geodesic_distance(free, src, targets=tmask), goal, rng)
