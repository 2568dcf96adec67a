"""Select a floor-plan source by config and assign plans to train/val/test splits.

Procedural plans are generated per split (plan ``i`` of a split has its own seed).
File sources (HouseExpo, HOME'S) are split by a seeded hash of the plan id: ids are
ordered by ``sha1(f"{seed}:{plan_id}")``, the first ``test`` go to test, the next
``val`` to validation, the rest (or the next ``train`` when it is not -1) to train.
Adding plans to a folder therefore moves few existing plans between splits.

:data:`SOURCES` maps each ``plans.source`` name to its entry point
``(plans cfg, split sizes, seed) -> (split, plan_id, Plan or PlanError), ...``. Adding a
floor-plan source: a reader module (list the files below ``plans.root``, read one into a
:class:`Plan`), its entry point here (for a folder of files, :func:`_read_folder` with the
reader), one line in :data:`SOURCES` and ``conf/plans/<name>.yaml``.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

from spcomapgan.plans.homes_r2v import list_homes_r2v, read_homes_r2v
from spcomapgan.plans.houseexpo import list_houseexpo, read_houseexpo
from spcomapgan.plans.model import Plan, PlanError, plan_id_from_path
from spcomapgan.plans.procedural.generator import generate_split

SPLITS = ("train", "val", "test")

#: ``(split, plan_id, plan)``; a plan that could not be read is its :class:`PlanError`
SplitPlan = tuple[str, str, Plan | PlanError]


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


def _procedural_plans(cfg: Mapping[str, Any], sizes: Mapping[str, int], seed: int) -> Iterator[SplitPlan]:
    """Generated plans, ``sizes[split]`` of each split (a count: -1 is refused)."""
    cmap = dict(cfg["category_map"])
    for split in SPLITS:
        n = sizes[split]
        if n < 0:
            raise ValueError(f"plans.splits.{split} must be a count (>= 0) for the procedural source")
        for plan in generate_split(seed, split, n, dict(cfg.get("generator", {})), cmap):
            yield split, plan.plan_id, plan


def _read_folder(cfg: Mapping[str, Any], sizes: Mapping[str, int], seed: int,
                 list_files: Callable[[Path], list[Path]],
                 read: Callable[[Path, Path], Plan]) -> Iterator[SplitPlan]:
    """The plan files ``list_files(plans.root)``, split by :func:`assign_splits`, each read by
    ``read(path, root)``; a file that fails comes out as its :class:`PlanError`."""
    source = cfg["source"]
    if cfg.get("root") is None:
        raise ValueError(f"plans.root must name the folder of the {source} plans")
    root = Path(cfg["root"])
    if not root.is_dir():
        raise FileNotFoundError(f"plans.root: folder '{root}' not found (source {source})")
    files = list_files(root)
    ids = [plan_id_from_path(p, root) for p in files]
    assignment = assign_splits(ids, seed, sizes)
    for split in SPLITS:
        for i in assignment[split]:
            try:
                yield split, ids[i], read(files[i], root)
            except Exception as exc:  # noqa: BLE001 - every failure becomes a recorded skip
                yield split, ids[i], _as_plan_error(files[i], exc)


def _houseexpo_plans(cfg: Mapping[str, Any], sizes: Mapping[str, int], seed: int) -> Iterator[SplitPlan]:
    """HouseExpo JSON files below ``plans.root``."""
    cmap = dict(cfg["category_map"])
    return _read_folder(cfg, sizes, seed, list_houseexpo, lambda path, root: read_houseexpo(path, root, cmap))


def _homes_r2v_plans(cfg: Mapping[str, Any], sizes: Mapping[str, int], seed: int) -> Iterator[SplitPlan]:
    """HOME'S R2V text files below ``plans.root`` (``plans.icons``, ``plans.door_width_m``)."""
    cmap = dict(cfg["category_map"])
    icons = list(cfg.get("icons", []))
    door_width = float(cfg.get("door_width_m", 0.8))
    return _read_folder(cfg, sizes, seed, list_homes_r2v,
                        lambda path, root: read_homes_r2v(path, root, cmap, icons, door_width))


#: ``plans.source`` -> entry point ``(plans cfg, split sizes, seed) -> iterator of SplitPlan``
SOURCES: dict[str, Callable[[Mapping[str, Any], Mapping[str, int], int], Iterator[SplitPlan]]] = {
    "procedural": _procedural_plans,
    "houseexpo": _houseexpo_plans,
    "homes_r2v": _homes_r2v_plans,
}


def iter_plans(cfg: Mapping[str, Any]) -> Iterator[SplitPlan]:
    """Yield ``(split, plan_id, plan_or_error)`` for every plan of the configured source.

    Bad plans come out as :class:`PlanError` values instead of stopping the iteration,
    so that the caller decides whether to skip them or stop. An unknown ``plans.source``
    raises ``ValueError`` listing the known ones.
    """
    source = cfg["source"]
    if source not in SOURCES:
        raise ValueError(f"plans.source: unknown source {source!r}; known sources: {sorted(SOURCES)}")
    sizes = split_sizes(cfg)
    seed = int(cfg.get("seed", 0))
    yield from SOURCES[source](cfg, sizes, seed)
