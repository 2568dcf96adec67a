"""Select a floor-plan source by config and assign plans to train/val/test splits.

Procedural plans are generated per split (plan ``i`` of a split has its own seed).
File sources (HouseExpo, HOME'S) are split by a seeded hash of the plan id: ids are
ordered by ``sha1(f"{seed}:{plan_id}")``, the first ``test`` go to test, the next
``val`` to validation, the rest (or the next ``train`` when it is not -1) to train.
Adding plans to a folder therefore moves few existing plans between splits.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Iterator, Mapping

from spcomapgan.plans.model import Plan, PlanError

SPLITS = ("train", "val", "test")
SOURCES = ("procedural", "houseexpo", "homes_r2v")


def split_sizes(cfg: Mapping[str, Any]) -> dict[str, int]:
    sizes = {s: int(cfg["splits"].get(s, 0)) for s in SPLITS}
    for s, n in sizes.items():
        if n < -1:
            raise ValueError(f"plans.splits.{s} must be >= -1 (-1 = all remaining), got {n}")
    return sizes


def assign_splits(plan_ids: list[str], seed: int, sizes: Mapping[str, int]) -> dict[str, list[int]]:
    """Indices of ``plan_ids`` per split, in sorted-id order within each split."""
    order = sorted(range(len(plan_ids)),
                   key=lambda i: hashlib.sha1(f"{seed}:{plan_ids[i]}".encode()).hexdigest())
    out: dict[str, list[int]] = {}
    start = 0
    for split in ("test", "val", "train"):
        n = sizes[split]
        stop = len(order) if n == -1 else min(start + n, len(order))
        out[split] = sorted(order[start:stop], key=lambda i: plan_ids[i])
        start = stop
    return out


def _as_plan_error(path: Path, exc: Exception) -> PlanError:
    if isinstance(exc, PlanError):
        return exc
    return PlanError(str(path), "file", f"{type(exc).__name__}: {exc}")


def iter_plans(cfg: Mapping[str, Any]) -> Iterator[tuple[str, str, Plan | PlanError]]:
    """Yield ``(split, plan_id, plan_or_error)`` for every plan of the configured source.

    Bad plans come out as :class:`PlanError` values instead of stopping the iteration,
    so that the caller decides whether to skip them or stop.
    """
    source = cfg["source"]
    sizes = split_sizes(cfg)
    seed = int(cfg.get("seed", 0))
    cmap = dict(cfg["category_map"])
    if source == "procedural":
        from spcomapgan.plans.procedural import generate_split

        for split in SPLITS:
            n = sizes[split]
            if n < 0:
                raise ValueError(f"plans.splits.{split} must be a count (>= 0) for the procedural source")
            for plan in generate_split(seed, split, n, dict(cfg.get("generator", {})), cmap):
                yield split, plan.plan_id, plan
        return
    if source not in SOURCES:
        raise ValueError(f"plans.source must be one of {SOURCES}, got '{source}'")
    if cfg.get("root") is None:
        raise ValueError(f"plans.root must name the folder of the {source} plans")
    root = Path(cfg["root"])
    if not root.is_dir():
        raise FileNotFoundError(f"plans.root: folder '{root}' not found (source {source})")
    if source == "houseexpo":
        from spcomapgan.plans.houseexpo import list_houseexpo, read_houseexpo

        files = list_houseexpo(root)

        def read(path: Path) -> Plan:
            return read_houseexpo(path, root, cmap)
    else:
        from spcomapgan.plans.homes_r2v import list_homes_r2v, read_homes_r2v

        files = list_homes_r2v(root)
        icons = list(cfg.get("icons", []))
        door_width = float(cfg.get("door_width_m", 0.8))

        def read(path: Path) -> Plan:
            return read_homes_r2v(path, root, cmap, icons, door_width)

    ids = [p.relative_to(root).with_suffix("").as_posix() for p in files]
    assignment = assign_splits(ids, seed, sizes)
    for split in SPLITS:
        for i in assignment[split]:
            try:
                yield split, ids[i], read(files[i])
            except Exception as exc:  # noqa: BLE001 - every failure becomes a recorded skip
                yield split, ids[i], _as_plan_error(files[i], exc)
