"""Stage `conditions`: seeded test conditions C_tmp for the val and test splits."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

from spcomapgan.completion.heldout_conditions import make_test_conditions
from spcomapgan.core import io
from spcomapgan.raster.shards import load_classes, load_split

log = logging.getLogger(__name__)


def run_conditions(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                   out_dir: str | Path = "data/conditions") -> None:
    """Test conditions ``C_tmp`` for every rate x {clean, noisy} x {complete, missing}, per split.

    ``<split>.npz`` holds one ``(N, G, G)`` int8 condition-label array per condition key
    (see :func:`spcomapgan.completion.heldout_conditions.condition_key`) and ``plan_ids``.
    """
    classes = load_classes(raster_dir)
    with io.atomic_dir(out_dir) as tmp:
        for split in cfg["splits"]:
            arrays = load_split(raster_dir, split)
            conds = make_test_conditions(arrays, len(classes), rates=tuple(cfg["rates"]),
                                         noise=float(cfg["noise"]), seed=int(cfg["seed"]))
            io.write_npz(tmp / f"{split}.npz", {**conds, "plan_ids": arrays["plan_ids"]})
            log.info("conditions %s: %d plans x %d conditions", split, len(arrays["plan_ids"]), len(conds))
