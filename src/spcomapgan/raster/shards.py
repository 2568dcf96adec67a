"""The plans and rasterise stages at data-set scale: streaming, sharded, skip-or-stop on bad input.

On-disk layout (all written atomically, byte-deterministic):

``data/plans/`` (plans stage)
    ``<split>.jsonl.gz``: one JSON record per plan, either ``Plan.to_dict()`` or
    ``{"plan_id", "source", "error": {"field", "reason"}}`` for a plan that could not be read.
    ``classes.json``: ``{"classes": [...]}``.

``data/raster/`` (rasterise stage)
    ``classes.json``: ``{"classes": [...], "grid_size": G}``.
    ``<split>/shard_<k>.npz`` with, for the ``N <= shard_size`` plans of the shard:
      ``occupancy`` (N,G,G) int8 FREE=0 / OCCUPIED=1 / UNKNOWN=2,
      ``labels`` (N,G,G) int8 class index or -1, ``rooms`` (N,G,G) int16 room instance or -1,
      ``plan_ids`` (N,) str, ``metres_per_cell`` (N,) float32.
    ``<split>/index.csv``: one row per plan: shard, row, plan_id, source, n_rooms,
      dropped_rooms, free_cells, labelled_cells, metres_per_cell.
"""

from __future__ import annotations

import logging
import warnings
from collections import Counter
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np
from tqdm import tqdm

from spcomapgan.core import io
from spcomapgan.core.grid import FREE
from spcomapgan.plans.model import Plan, PlanError
from spcomapgan.plans.sources import SPLITS, iter_plans
from spcomapgan.raster.rasterise import RasterPlan, rasterise_plan

log = logging.getLogger(__name__)

INDEX_COLUMNS = ["shard", "row", "plan_id", "source", "n_rooms", "dropped_rooms",
                 "free_cells", "labelled_cells", "metres_per_cell"]
SKIPPED_COLUMNS = ["split", "plan_id", "file", "field", "reason"]


class BadPlanWarning(UserWarning):
    """Some plans were skipped; ``skipped.csv`` lists them."""


def build_plans(cfg: Mapping[str, Any], out_dir: str | Path) -> dict[str, int]:
    """Plans stage: read or generate every plan, validate it, write ``<split>.jsonl.gz``.

    Never stops on a bad plan: it is recorded as an error record for the rasterise stage,
    which decides (``rasterise.strict``) whether to skip it or stop. Returns counts.
    """
    classes = list(cfg["classes"])
    unknown = sorted({v for v in cfg["category_map"].values() if v is not None} - set(classes))
    if unknown:
        raise ValueError(f"plans.category_map maps to classes not in plans.classes: {unknown}")
    counts: Counter[str] = Counter()
    with io.atomic_dir(out_dir) as tmp:
        writers = {s: io.JsonlGzWriter(tmp / f"{s}.jsonl.gz") for s in SPLITS}
        try:
            for split, plan_id, plan in tqdm(iter_plans(cfg), desc="plans", unit="plan", mininterval=1.0):
                if isinstance(plan, Plan):
                    try:
                        plan.validate(classes)
                    except PlanError as exc:
                        plan = exc
                if isinstance(plan, PlanError):
                    writers[split].write({"plan_id": plan_id, "source": plan.source,
                                          "error": {"field": plan.field, "reason": plan.reason}})
                    counts["errors"] += 1
                else:
                    writers[split].write(plan.to_dict())
                counts[split] += 1
        finally:
            for w in writers.values():
                w.close()
        io.write_json(tmp / "classes.json", {"classes": classes})
    return dict(counts)


def iter_plan_records(plans_dir: str | Path, split: str) -> Iterator[dict[str, Any]]:
    yield from io.read_jsonl_gz(Path(plans_dir) / f"{split}.jsonl.gz")


def rasterise_splits(plans_dir: str | Path, cfg: Mapping[str, Any], out_dir: str | Path) -> dict[str, Any]:
    """Rasterise stage: every split's plans → shards + index. Returns skipped rows and statistics.

    With ``cfg['strict']`` the first bad plan raises :class:`PlanError` (nothing is written);
    otherwise bad plans are skipped, listed, and a :class:`BadPlanWarning` reports the count.
    """
    plans_dir = Path(plans_dir)
    classes = io_json(plans_dir / "classes.json")["classes"]
    G = int(cfg["grid_size"])
    shard_size = int(cfg["shard_size"])
    if shard_size < 1:
        raise ValueError(f"rasterise.shard_size must be >= 1, got {shard_size}")
    strict = bool(cfg.get("strict", False))
    skipped: list[list[Any]] = []
    stats: dict[str, Any] = {}
    with io.atomic_dir(out_dir) as tmp:
        io.write_json(tmp / "classes.json", {"classes": classes, "grid_size": G})
        for split in SPLITS:
            (tmp / split).mkdir()
            acc = _SplitAccumulator(tmp / split, shard_size, G, classes)
            for rec in tqdm(iter_plan_records(plans_dir, split), desc=f"rasterise {split}", unit="plan",
                            mininterval=1.0):
                try:
                    if "error" in rec:
                        raise PlanError(rec["source"], rec["error"]["field"], rec["error"]["reason"])
                    plan = Plan.from_dict(rec)
                    raster = rasterise_plan(plan, classes, G, int(cfg["margin_cells"]), int(cfg["min_wall_cells"]))
                except PlanError as exc:
                    if strict:
                        raise
                    skipped.append([split, rec.get("plan_id", ""), exc.source, exc.field, exc.reason])
                    continue
                acc.add(plan, raster)
            stats[split] = acc.finish()
        io.write_csv(tmp / "skipped.csv", SKIPPED_COLUMNS, skipped)
    if skipped:
        warnings.warn(f"skipped {len(skipped)} bad plan(s); see skipped.csv", BadPlanWarning, stacklevel=2)
    return {"skipped": skipped, "stats": stats, "classes": classes}


def io_json(path: Path) -> dict[str, Any]:
    import json

    return json.loads(Path(path).read_text())


class _SplitAccumulator:
    """Buffers one shard at a time, so memory stays bounded for any number of plans."""

    def __init__(self, out_dir: Path, shard_size: int, grid_size: int, classes: list[str]):
        self.out_dir, self.shard_size, self.G = out_dir, shard_size, grid_size
        self.n_classes = len(classes)
        self.buf: list[tuple[Plan, RasterPlan]] = []
        self.index: list[list[Any]] = []
        self.shard = 0
        self.rooms_per_plan: list[int] = []
        self.class_cells = np.zeros(self.n_classes, np.int64)
        self.class_rooms = np.zeros(self.n_classes, np.int64)
        self.free_cells = 0
        self.labelled_cells = 0
        self.dropped = 0
        self.mpc: list[float] = []

    def add(self, plan: Plan, raster: RasterPlan) -> None:
        self.buf.append((plan, raster))
        if len(self.buf) >= self.shard_size:
            self._flush()

    def _flush(self) -> None:
        if not self.buf:
            return
        occ = np.stack([r.occupancy for _, r in self.buf])
        lab = np.stack([r.labels for _, r in self.buf])
        rooms = np.stack([r.rooms for _, r in self.buf])
        ids = np.array([p.plan_id for p, _ in self.buf])
        mpc = np.array([r.metres_per_cell for _, r in self.buf], np.float32)
        io.write_npz(self.out_dir / f"shard_{self.shard:05d}.npz",
                     {"occupancy": occ, "labels": lab, "rooms": rooms, "plan_ids": ids, "metres_per_cell": mpc})
        for row, (plan, r) in enumerate(self.buf):
            free = int((r.occupancy == FREE).sum())
            labelled = int((r.labels >= 0).sum())
            n_rooms = int(r.rooms.max()) + 1
            self.index.append([self.shard, row, plan.plan_id, plan.source, n_rooms, r.dropped_rooms,
                               free, labelled, round(r.metres_per_cell, 6)])
            self.rooms_per_plan.append(n_rooms)
            self.class_cells += np.bincount(r.labels[r.labels >= 0], minlength=self.n_classes)
            cats = r.labels[r.rooms >= 0]
            inst = r.rooms[r.rooms >= 0]
            _, first = np.unique(inst, return_index=True)
            self.class_rooms += np.bincount(cats[first], minlength=self.n_classes)
            self.free_cells += free
            self.labelled_cells += labelled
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


def list_shards(raster_dir: str | Path, split: str) -> list[Path]:
    d = Path(raster_dir) / split
    if not d.is_dir():
        raise FileNotFoundError(f"{d}: no rasterised split '{split}' (run the rasterise stage)")
    return sorted(d.glob("shard_*.npz"))


def load_split(raster_dir: str | Path, split: str, limit: int | None = None) -> dict[str, np.ndarray]:
    """All shards of one split concatenated: occupancy, labels, rooms, plan_ids, metres_per_cell."""
    parts: dict[str, list[np.ndarray]] = {}
    n = 0
    for shard in list_shards(raster_dir, split):
        with np.load(shard, allow_pickle=False) as z:
            for k in z.files:
                parts.setdefault(k, []).append(z[k])
            n += len(z["plan_ids"])
        if limit is not None and n >= limit:
            break
    if not parts:
        raise ValueError(f"{Path(raster_dir) / split}: split '{split}' holds no plans")
    out = {k: np.concatenate(v) for k, v in parts.items()}
    if limit is not None:
        out = {k: v[:limit] for k, v in out.items()}
    return out


def load_classes(raster_dir: str | Path) -> list[str]:
    return list(io_json(Path(raster_dir) / "classes.json")["classes"])
