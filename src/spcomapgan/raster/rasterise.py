"""Rasterisation: one :class:`~spcomapgan.plans.Plan` → a ``G x G`` occupancy grid and ground truth.

Rules (docs/method.md#rasterisation):

* The plan's drawn extent is scaled uniformly to fit ``G - 2 * margin_cells`` cells and
  centred, so the aspect ratio is kept; ``metres_per_cell`` records the scale.
* Walls are drawn ``max(min_wall_cells, round(wall_thickness / unit_per_cell))`` cells wide
  (OpenCV lines, 8-connected, so they block 4-connected regions).
* The home's interior is the plan outline when there is one, else every cell that is not
  4-connected to the grid border once walls and doors are drawn closed. Outside is UNKNOWN.
* Doors are open (FREE) in the occupancy grid, but closed when rooms are partitioned:
  only the wall cells a door opens are door cells, and they carry no room label.
* Polygon rooms (procedural, HouseExpo boxes) are filled largest first, so where boxes
  overlap **the smaller box wins**, then clipped to free space.
* Seed rooms (HOME'S) label the wall-enclosed region that contains their seed; a region
  holding seeds of different rooms is split by nearest seed (Euclidean). Seeds of one
  category in one region are one room. A seed that lands on a wall is moved to the
  nearest free cell within two cells; a seed outside the interior is dropped (counted).
* Free cells that no room covers get ``NO_LABEL`` (-1).

:func:`rasterise_splits` runs it over every split of the plans store and writes the raster
store (layout in :mod:`spcomapgan.raster.shards`), skipping bad plans with a count and a list
(or stopping at the first, ``strict``); memory stays bounded by one shard. With ``n_jobs`` other
than 1 the plans are rasterised by worker processes in chunks of :data:`CHUNK_PLANS` records,
a bounded number of chunks in flight; the parent reads the records, takes the rasters back in
order and cuts the shards (written by the workers), so the outputs are byte-identical for any ``n_jobs``.

Arrays: ``occupancy`` int8 in {FREE, OCCUPIED, UNKNOWN}; ``labels`` int8 class index or -1;
``rooms`` int16 room instance (``0..R-1``, in plan order of the rooms that got cells) or -1.
"""

from __future__ import annotations

import gzip
import itertools
import json
import multiprocessing
import warnings
from collections import deque
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping

import cv2
import numpy as np
from tqdm import tqdm

from spcomapgan.core import io
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.core.parallel import resolve_n_jobs as _resolve_n_jobs
from spcomapgan.plans.model import Plan, PlanError, polygon_area
from spcomapgan.plans.sources import SPLITS

_SHIFT = 4  # OpenCV fixed-point sub-pixel bits
_ONE = 1 << _SHIFT


@dataclass
class RasterPlan:
    """The rasterised plan; all grids are ``(G, G)`` with row = y, column = x."""

    occupancy: np.ndarray
    labels: np.ndarray
    rooms: np.ndarray
    metres_per_cell: float
    room_categories: list[str]
    dropped_rooms: int


@dataclass
class GridTransform:
    """Plan units → continuous grid coordinates (cell ``(r, c)`` spans ``[c, c+1) x [r, r+1)``)."""

    cells_per_unit: float
    offset: np.ndarray  # (2,) added after scaling

    def to_grid(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, dtype=np.float64) * self.cells_per_unit + self.offset

    def to_cv(self, points: np.ndarray) -> np.ndarray:
        """Fixed-point OpenCV pixel coordinates (pixel centres at integers)."""
        return np.round((self.to_grid(points) - 0.5) * _ONE).astype(np.int32)


def fit_transform(plan: Plan, grid_size: int, margin_cells: int) -> GridTransform:
    xmin, ymin, xmax, ymax = plan.bounds()
    span = max(xmax - xmin, ymax - ymin)
    usable = grid_size - 2 * margin_cells
    if usable < 4:
        raise ValueError(f"grid_size {grid_size} too small for margin_cells {margin_cells}")
    if not span > 0:
        raise PlanError(plan.source, "outline" if plan.outline is not None else "walls", "plan has zero extent")
    scale = usable / span
    offset = np.array([(grid_size - (xmax - xmin) * scale) / 2 - xmin * scale,
                       (grid_size - (ymax - ymin) * scale) / 2 - ymin * scale])
    return GridTransform(scale, offset)


def _draw_segments(mask: np.ndarray, tf: GridTransform, segs: np.ndarray, thickness: int) -> None:
    if len(segs) == 0:
        return
    pts = tf.to_cv(segs.reshape(-1, 2)).reshape(-1, 2, 2)
    for (x1, y1), (x2, y2) in pts:
        cv2.line(mask, (int(x1), int(y1)), (int(x2), int(y2)), 1, thickness, cv2.LINE_8, _SHIFT)


def _draw_strips(mask: np.ndarray, tf: GridTransform, segs: np.ndarray, width: float) -> None:
    """Fill a ``width``-cell-wide rectangle along each segment, exactly as long as the segment
    (thick OpenCV lines get round caps that would widen a door)."""
    if len(segs) == 0:
        return
    g = tf.to_grid(segs.reshape(-1, 2)).reshape(-1, 2, 2)
    d = g[:, 1] - g[:, 0]
    u = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
    n = np.stack([-u[:, 1], u[:, 0]], axis=1) * (width / 2.0)
    quads = np.stack([g[:, 0] + n, g[:, 1] + n, g[:, 1] - n, g[:, 0] - n], axis=1)
    for quad in np.round((quads - 0.5) * _ONE).astype(np.int32):
        cv2.fillConvexPoly(mask, quad.reshape(-1, 1, 2), 1, cv2.LINE_8, _SHIFT)


def _fill_polygon(mask: np.ndarray, tf: GridTransform, poly: np.ndarray, value: int) -> None:
    cv2.fillPoly(mask, [tf.to_cv(poly).reshape(-1, 1, 2)], value, cv2.LINE_8, _SHIFT)


def rasterise_plan(plan: Plan, classes: list[str], grid_size: int = 64, margin_cells: int = 2,
                   min_wall_cells: int = 1) -> RasterPlan:
    """Rasterise one plan. Raises :class:`PlanError` for a plan with no free space or no labelled room."""
    index = {name: i for i, name in enumerate(classes)}
    G = int(grid_size)
    tf = fit_transform(plan, G, margin_cells)
    thickness = max(int(min_wall_cells), int(round(plan.wall_thickness * tf.cells_per_unit)))

    wall = np.zeros((G, G), np.uint8)
    _draw_segments(wall, tf, plan.walls, thickness)
    if plan.outline is not None and plan.outline_is_wall:
        cv2.polylines(wall, [tf.to_cv(plan.outline).reshape(-1, 1, 2)], True, 1, thickness, cv2.LINE_8, _SHIFT)
    # Door segments are drawn two cells wider than walls so that slightly offset
    # annotations still open the wall; only the wall cells they cover become doors.
    door_brush = np.zeros((G, G), np.uint8)
    _draw_strips(door_brush, tf, plan.doors, thickness + 2)
    door = (door_brush.astype(bool) & wall.astype(bool))
    wall_b = wall.astype(bool)

    if plan.outline is not None:
        inside = np.zeros((G, G), np.uint8)
        _fill_polygon(inside, tf, plan.outline, 1)
        inside = inside.astype(bool) | wall_b
    else:
        open_space = (~wall_b).astype(np.uint8)
        _, comp = cv2.connectedComponents(open_space, connectivity=4)
        border = np.unique(np.concatenate([comp[0], comp[-1], comp[:, 0], comp[:, -1]]))
        border = border[border > 0]
        outside = np.isin(comp, border) & ~wall_b
        inside = ~outside

    free = (inside & ~wall_b) | door
    occupancy = np.full((G, G), UNKNOWN, np.int8)
    occupancy[wall_b] = OCCUPIED
    occupancy[free] = FREE
    # Unknown pockets enclosed by the home (solid wall masses, HouseExpo notches that close up)
    # are not "outside": they are obstacles.
    n_unk, unk = cv2.connectedComponents((occupancy == UNKNOWN).astype(np.uint8), connectivity=4)
    if n_unk > 2:
        border = np.unique(np.concatenate([unk[0], unk[-1], unk[:, 0], unk[:, -1]]))
        occupancy[(unk > 0) & ~np.isin(unk, border)] = OCCUPIED
    if not free.any():
        raise PlanError(plan.source, "outline" if plan.outline is not None else "walls", "plan has no free space")

    partition = free & ~door
    room_map = np.full((G, G), -1, np.int32)
    merged = 0
    poly_rooms = [(i, r) for i, r in enumerate(plan.rooms) if r.polygon is not None]
    seed_rooms = [(i, r) for i, r in enumerate(plan.rooms) if r.seed is not None]

    if poly_rooms:
        order = sorted(poly_rooms, key=lambda ir: -abs(polygon_area(ir[1].polygon)))
        canvas = np.zeros((G, G), np.int32)  # room index + 1
        for i, room in order:
            _fill_polygon(canvas, tf, room.polygon, i + 1)
        hit = partition & (canvas > 0)
        room_map[hit] = canvas[hit] - 1

    if seed_rooms:
        n_comp, comp = cv2.connectedComponents(partition.astype(np.uint8), connectivity=4)
        seeds_rc, seed_comp, seed_room = [], [], []
        first_of = {}  # (component, category) -> room index: one room per category and region
        for i, room in seed_rooms:
            gx, gy = tf.to_grid(room.seed)
            r, c = _snap_to_free(partition, int(np.floor(gy)), int(np.floor(gx)), radius=2)
            if r < 0:
                continue
            key = (int(comp[r, c]), room.category)
            owner = first_of.setdefault(key, i)
            merged += owner != i
            seeds_rc.append((gy, gx))
            seed_comp.append(key[0])
            seed_room.append(owner)
        if seeds_rc:
            seeds_rc = np.asarray(seeds_rc)
            seed_comp = np.asarray(seed_comp)
            seed_room = np.asarray(seed_room)
            rr, cc = np.nonzero(np.isin(comp, seed_comp) & partition)
            d2 = ((rr[None, :] + 0.5 - seeds_rc[:, :1]) ** 2 + (cc[None, :] + 0.5 - seeds_rc[:, 1:]) ** 2)
            d2[seed_comp[:, None] != comp[rr, cc][None, :]] = np.inf
            room_map[rr, cc] = seed_room[np.argmin(d2, axis=0)]

    present = np.unique(room_map[room_map >= 0])
    if len(present) == 0:
        raise PlanError(plan.source, "rooms", "no room label covers a free cell")
    renumber = np.full(len(plan.rooms) + 1, -1, np.int32)
    renumber[present] = np.arange(len(present))
    rooms = renumber[room_map].astype(np.int16)  # -1 maps to the last entry, which is -1
    cats = [plan.rooms[i].category for i in present]
    cls_of_room = np.array([index[c] for c in cats] + [NO_LABEL], np.int8)
    labels = cls_of_room[rooms.astype(np.int64)]
    labels[rooms < 0] = NO_LABEL
    return RasterPlan(
        occupancy=occupancy,
        labels=labels.astype(np.int8),
        rooms=rooms,
        metres_per_cell=float(plan.metres_per_unit / tf.cells_per_unit),
        room_categories=cats,
        # rooms that got no cell: too small for the grid, or a seed outside the interior
        dropped_rooms=int(len(plan.rooms) - merged - len(present)),
    )


def _snap_to_free(mask: np.ndarray, r: int, c: int, radius: int) -> tuple[int, int]:
    G = mask.shape[0]
    if 0 <= r < G and 0 <= c < G and mask[r, c]:
        return r, c
    r0, r1 = max(r - radius, 0), min(r + radius + 1, G)
    c0, c1 = max(c - radius, 0), min(c + radius + 1, G)
    if r0 >= r1 or c0 >= c1:
        return -1, -1
    rr, cc = np.nonzero(mask[r0:r1, c0:c1])
    if len(rr) == 0:
        return -1, -1
    k = np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2)
    return int(rr[k] + r0), int(cc[k] + c0)


INDEX_COLUMNS = ["shard", "row", "plan_id", "source", "n_rooms", "dropped_rooms",
                 "free_cells", "labelled_cells", "metres_per_cell"]


SKIPPED_COLUMNS = ["split", "plan_id", "file", "field", "reason"]


class BadPlanWarning(UserWarning):
    """Some plans were skipped; ``skipped.csv`` lists them."""


# records per task of the worker processes (the outputs do not depend on it)
CHUNK_PLANS = 128
# chunks in flight per worker: bounds the records and rasters held, for any number of plans
_CHUNKS_PER_WORKER = 3


def resolve_n_jobs(n_jobs: Any) -> int:
    """Worker processes for ``rasterise.n_jobs`` (:func:`spcomapgan.core.parallel.resolve_n_jobs`):
    ``n >= 1`` as given, ``-1`` every core, ``-2`` all but one, ..."""
    return _resolve_n_jobs(n_jobs, "rasterise.n_jobs")


def rasterise_splits(plans_dir: str | Path, cfg: Mapping[str, Any], out_dir: str | Path) -> dict[str, Any]:
    """Rasterise stage: every split's plans → shards + index. Returns skipped rows and statistics.

    With ``cfg['strict']`` the first bad plan raises :class:`PlanError` (nothing is written);
    otherwise bad plans are skipped, listed, and a :class:`BadPlanWarning` reports the count.
    ``cfg['n_jobs']`` (default 1) worker processes rasterise; the outputs do not depend on it.
    """
    plans_dir = Path(plans_dir)
    classes = json.loads((plans_dir / "classes.json").read_text())["classes"]
    G = int(cfg["grid_size"])
    shard_size = int(cfg["shard_size"])
    if shard_size < 1:
        raise ValueError(f"rasterise.shard_size must be >= 1, got {shard_size}")
    strict = bool(cfg.get("strict", False))
    n_jobs = resolve_n_jobs(cfg.get("n_jobs", 1))
    params = _ChunkParams(tuple(classes), G, int(cfg["margin_cells"]), int(cfg["min_wall_cells"]))
    skipped: list[list[Any]] = []
    stats: dict[str, Any] = {}
    seen: dict[Any, Any] = {}  # warnings registry: a worker's repeated warning is shown once, as in one process
    with io.atomic_dir(out_dir) as tmp, _Workers(n_jobs) as workers:
        io.write_json(tmp / "classes.json", {"classes": classes, "grid_size": G})
        for split in SPLITS:
            (tmp / split).mkdir()
            acc = _SplitAccumulator(tmp / split, shard_size, G, classes, workers.run)
            chunks = _chunked(_record_lines(plans_dir, split), CHUNK_PLANS)
            with tqdm(desc=f"rasterise {split}", unit="plan", mininterval=1.0) as bar:
                for results, caught in workers.map(_rasterise_chunk, chunks, params):
                    for message, category, filename, lineno in caught:
                        warnings.warn_explicit(message, category, filename, lineno, registry=seen)
                    for row, bad in results:
                        if bad is not None:
                            if strict:
                                raise PlanError(*bad[1:])
                            skipped.append([split, *bad])
                        else:
                            acc.add(row)
                    bar.update(len(results))
            stats[split] = acc.finish()
        io.write_csv(tmp / "skipped.csv", SKIPPED_COLUMNS, skipped)
        workers.join()  # every shard written before the folder is swapped in
    if skipped:
        warnings.warn(f"skipped {len(skipped)} bad plan(s); see skipped.csv", BadPlanWarning, stacklevel=2)
    return {"skipped": skipped, "stats": stats, "classes": classes}


@dataclass(frozen=True)
class _ChunkParams:
    classes: tuple[str, ...]
    grid_size: int
    margin_cells: int
    min_wall_cells: int


@dataclass
class _PlanRow:
    """One rasterised plan as the shard writer needs it (what a worker sends back: grids and per-plan counts)."""

    plan_id: str
    source: str
    raster: RasterPlan
    n_rooms: int
    free_cells: int
    labelled_cells: int
    class_cells: np.ndarray  # (n_classes,) cells per class
    class_rooms: np.ndarray  # (n_classes,) room instances per class

    @classmethod
    def of(cls, plan: Plan, r: RasterPlan, n_classes: int) -> "_PlanRow":
        cats = r.labels[r.rooms >= 0]
        _, first = np.unique(r.rooms[r.rooms >= 0], return_index=True)
        return cls(plan.plan_id, plan.source, r, int(r.rooms.max()) + 1, int((r.occupancy == FREE).sum()),
                   int((r.labels >= 0).sum()), np.bincount(r.labels[r.labels >= 0], minlength=n_classes),
                   np.bincount(cats[first], minlength=n_classes))


def _record_lines(plans_dir: str | Path, split: str) -> Iterator[bytes]:
    """The records of one split of the plans store (:mod:`spcomapgan.plans.store`), as JSON lines:
    the workers parse them (:func:`spcomapgan.plans.store.iter_plan_records` parses here)."""
    with gzip.open(Path(plans_dir) / f"{split}.jsonl.gz", "rb") as fh:
        for line in fh:
            if line.strip():
                yield line


def _rasterise_chunk(lines: list[bytes], p: _ChunkParams) -> tuple[list, list]:
    """Rasterise a chunk of plan records (JSON lines), in order (a worker's task, and the serial run's).

    Returns ``([(row, None) | (None, (plan_id, file, field, reason)), ...], warnings)``; the
    warnings raised meanwhile are sent back as ``(message, category, filename, lineno)``.
    """
    out: list[tuple[_PlanRow | None, tuple[str, str, str, str] | None]] = []
    classes = list(p.classes)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for line in lines:
            rec = json.loads(line)
            try:
                if "error" in rec:
                    raise PlanError(rec["source"], rec["error"]["field"], rec["error"]["reason"])
                plan = Plan.from_dict(rec)
                raster = rasterise_plan(plan, classes, p.grid_size, p.margin_cells, p.min_wall_cells)
            except PlanError as exc:
                out.append((None, (rec.get("plan_id", ""), exc.source, exc.field, exc.reason)))
                continue
            out.append((_PlanRow.of(plan, raster, len(classes)), None))
    return out, [(str(w.message), w.category, w.filename, w.lineno) for w in caught]


def _chunked(items: Iterable[Any], n: int) -> Iterator[list[Any]]:
    it = iter(items)
    while chunk := list(itertools.islice(it, n)):
        yield chunk


def _init_worker() -> None:
    cv2.setNumThreads(1)  # one process per core already


class _Workers:
    """Runs tasks in this process (``n_jobs == 1``) or in a pool of ``n_jobs`` spawned processes
    (spawn, not fork: safe beside threads; a script that starts it needs ``if __name__ == "__main__"``).

    :meth:`map` keeps at most ``_CHUNKS_PER_WORKER`` chunks per worker in flight, so the input is
    read no faster than it is processed, and yields the results in input order; :meth:`run`
    queues a task whose result is not needed (a shard write), :meth:`join` waits for those.
    A stop (strict, an error, ^C) drops the tasks not started.
    """

    def __init__(self, n_jobs: int):
        self.n_jobs = n_jobs
        self.pool = None
        if n_jobs > 1:
            self.pool = ProcessPoolExecutor(n_jobs, mp_context=multiprocessing.get_context("spawn"),
                                            initializer=_init_worker)
        self.queued: deque = deque()

    def map(self, fn: Callable[..., Any], chunks: Iterable[Any], *args: Any) -> Iterator[Any]:
        if self.pool is None:
            yield from (fn(chunk, *args) for chunk in chunks)
            return
        pending: deque = deque()
        for chunk in chunks:
            pending.append(self.pool.submit(fn, chunk, *args))
            if len(pending) >= self.n_jobs * _CHUNKS_PER_WORKER:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()

    def run(self, fn: Callable[..., Any], *args: Any) -> None:
        if self.pool is None:
            fn(*args)
            return
        self.queued.append(self.pool.submit(fn, *args))
        while len(self.queued) > self.n_jobs or (self.queued and self.queued[0].done()):
            self.queued.popleft().result()  # a failed write raises here; at most n_jobs tasks' inputs held

    def join(self) -> None:
        while self.queued:
            self.queued.popleft().result()

    def __enter__(self) -> "_Workers":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=exc_type is not None)


class _SplitAccumulator:
    """Buffers one shard at a time, so memory stays bounded for any number of plans."""

    def __init__(self, out_dir: Path, shard_size: int, grid_size: int, classes: list[str],
                 run: Callable[..., None] = lambda fn, *args: fn(*args)):
        self.out_dir, self.shard_size, self.G = out_dir, shard_size, grid_size
        self.run = run  # how a shard is written: here, or queued to a worker
        self.n_classes = len(classes)
        self.buf: list[_PlanRow] = []
        self.index: list[list[Any]] = []
        self.shard = 0
        self.rooms_per_plan: list[int] = []
        self.class_cells = np.zeros(self.n_classes, np.int64)
        self.class_rooms = np.zeros(self.n_classes, np.int64)
        self.free_cells = 0
        self.labelled_cells = 0
        self.dropped = 0
        self.mpc: list[float] = []

    def add(self, row: _PlanRow) -> None:
        self.buf.append(row)
        if len(self.buf) >= self.shard_size:
            self._flush()

    def _flush(self) -> None:
        if not self.buf:
            return
        occ = np.stack([b.raster.occupancy for b in self.buf])
        lab = np.stack([b.raster.labels for b in self.buf])
        rooms = np.stack([b.raster.rooms for b in self.buf])
        ids = np.array([b.plan_id for b in self.buf])
        mpc = np.array([b.raster.metres_per_cell for b in self.buf], np.float32)
        self.run(io.write_npz, self.out_dir / f"shard_{self.shard:05d}.npz",
                 {"occupancy": occ, "labels": lab, "rooms": rooms, "plan_ids": ids, "metres_per_cell": mpc})
        for row, b in enumerate(self.buf):
            r = b.raster
            self.index.append([self.shard, row, b.plan_id, b.source, b.n_rooms, r.dropped_rooms,
                               b.free_cells, b.labelled_cells, round(r.metres_per_cell, 6)])
            self.rooms_per_plan.append(b.n_rooms)
            self.class_cells += b.class_cells
            self.class_rooms += b.class_rooms
            self.free_cells += b.free_cells
            self.labelled_cells += b.labelled_cells
            self.dropped += r.dropped_rooms
            self.mpc.append(r.metres_per_cell)
        self.shard += 1
        self.buf = []

    def finish(self) -> dict[str, Any]:
        self._flush()
        io.write_csv(self.out_dir / "index.csv", INDEX_COLUMNS, self.index)
        rpp = np.asarray(self.rooms_per_plan, dtype=np.float64)
        return {
            "plans": len(self.index),
            "shards": self.shard,
            "rooms_per_plan": _describe(rpp),
            "metres_per_cell": _describe(np.asarray(self.mpc)),
            "dropped_rooms": int(self.dropped),
            "labelled_fraction_of_free": round(self.labelled_cells / self.free_cells, 4) if self.free_cells else None,
            "class_cells": self.class_cells.tolist(),
            "class_rooms": self.class_rooms.tolist(),
        }


def _describe(x: np.ndarray) -> dict[str, float | None]:
    if x.size == 0:
        return {"mean": None, "min": None, "max": None}
    return {"mean": round(float(x.mean()), 4), "min": round(float(x.min()), 4), "max": round(float(x.max()), 4)}
