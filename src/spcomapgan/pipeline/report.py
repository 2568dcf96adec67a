"""Stage `report`: reports/index.md (every table and figure, the configuration hash) and the bar-plot data."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from spcomapgan.evaluation.report import check_stage_deps, config_labels, write_report


def run_report(cfg: Mapping[str, Any], reports_dir: str | Path = "reports",
               dvc_yaml: str | Path = "dvc.yaml") -> list[Path]:
    """Check that dvc.yaml lists every by-hand folder of the index, then write the index and plot data."""
    check_stage_deps(cfg, dvc_yaml, reports_dir)
    return write_report(cfg, reports_dir, labels=config_labels(cfg))
