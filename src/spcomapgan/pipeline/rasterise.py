"""Stage `rasterise`: plans to sharded grids, split statistics and a preview sheet."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from spcomapgan.core import io, render
from spcomapgan.raster.rasterise import SKIPPED_COLUMNS, rasterise_splits, resolve_n_jobs
from spcomapgan.raster.shards import load_classes, load_split

log = logging.getLogger(__name__)


def run_rasterise(cfg: Mapping[str, Any], plans_dir: str | Path = "data/plans", out_dir: str | Path = "data/raster",
                  reports_dir: str | Path = "reports/rasterise") -> dict[str, Any]:
    """Rasterise every plan of the plans store into the raster store under ``out_dir`` and write
    ``skipped.csv``, ``stats.json`` (per-split statistics) and ``preview.png`` under ``reports_dir``;
    returns the statistics. ``cfg['n_jobs']`` processes rasterise (the outputs do not depend on it)."""
    log.info("rasterising with %d process(es) (rasterise.n_jobs: %s)", resolve_n_jobs(cfg.get("n_jobs", 1)),
             cfg.get("n_jobs", 1))
    result = rasterise_splits(plans_dir, cfg, out_dir)
    reports_dir = Path(reports_dir)
    classes = result["classes"]
    io.write_csv(reports_dir / "skipped.csv", SKIPPED_COLUMNS, result["skipped"])
    stats: dict[str, Any] = {"grid_size": int(cfg["grid_size"]), "skipped": len(result["skipped"]), "splits": {}}
    for split, s in result["stats"].items():
        total_cells = sum(s["class_cells"]) or 1
        total_rooms = sum(s["class_rooms"]) or 1
        stats["splits"][split] = {
            "plans": s["plans"],
            "rooms_per_plan": s["rooms_per_plan"],
            "metres_per_cell": s["metres_per_cell"],
            "dropped_rooms": s["dropped_rooms"],
            "labelled_fraction_of_free": s["labelled_fraction_of_free"],
            "class_cell_fraction": {c: round(n / total_cells, 4) for c, n in zip(classes, s["class_cells"])},
            "class_room_fraction": {c: round(n / total_rooms, 4) for c, n in zip(classes, s["class_rooms"])},
        }
    io.write_json(reports_dir / "stats.json", stats)
    write_preview(out_dir, reports_dir / "preview.png", cfg.get("preview", {}))
    return stats


def write_preview(raster_dir: str | Path, path: str | Path, cfg: Mapping[str, Any]) -> None:
    """Contact sheet of the first plans of the test split (train when test is empty), with a legend."""
    classes = load_classes(raster_dir)
    n = int(cfg.get("plans", 16))
    arrays = None
    for split in ("test", "val", "train"):
        try:
            arrays = load_split(raster_dir, split, limit=n)
            break
        except ValueError:
            continue
    if arrays is None:
        log.warning("no rasterised plans: preview not drawn")
        io.write_png(path, np.full((32, 32, 3), 255, np.uint8))
        return
    cell_px = int(cfg.get("cell_px", 4))
    tiles = [render.caption(render.colour_map(occupancy, labels, len(classes), cell_px), str(plan_id))
             for occupancy, labels, plan_id in zip(arrays["occupancy"], arrays["labels"], arrays["plan_ids"])]
    sheet = render.contact_sheet(tiles, int(cfg.get("columns", 8)))
    io.write_png(path, render.with_legend(sheet, classes))
