"""Stage `plans`: generate or read the floor plans and assign train/val/test."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

from spcomapgan.plans.store import build_plans

log = logging.getLogger(__name__)


def run_plans(cfg: Mapping[str, Any], out_dir: str | Path = "data/plans") -> dict[str, int]:
    """Write the plans store (``<split>.jsonl.gz``, ``classes.json``; see :mod:`spcomapgan.plans.store`)
    for the ``plans`` config; returns the plan count of each split and of ``errors``."""
    counts = build_plans(cfg, out_dir)
    log.info("plans: %s", counts)
    return counts
