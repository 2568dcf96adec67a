"""The raster store on disk, read side: ``load_split``, ``load_classes``.

``data/raster/`` (written by :func:`spcomapgan.raster.rasterise.rasterise_splits`)
    ``classes.json``: ``{"classes": [...], "grid_size": G}``.
    ``<split>/shard_<k>.npz`` with, for the ``N <= shard_size`` plans of the shard:
      ``occupancy`` (N,G,G) int8 FREE=0 / OCCUPIED=1 / UNKNOWN=2,
      ``labels`` (N,G,G) int8 class index or -1, ``rooms`` (N,G,G) int16 room instance or -1,
      ``plan_ids`` (N,) str, ``metres_per_cell`` (N,) float32.
    ``<split>/index.csv``: one row per plan: shard, row, plan_id, source, n_rooms,
      dropped_rooms, free_cells, labelled_cells, metres_per_cell.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["list_shards", "load_classes", "load_split"]


def list_shards(raster_dir: str | Path, split: str) -> list[Path]:
    """The shard files of one split, in order."""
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
    """The class vocabulary of a raster store (``classes.json``)."""
    return list(json.loads((Path(raster_dir) / "classes.json").read_text())["classes"])
