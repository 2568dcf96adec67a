"""Stage `semantic_mapping`: the semantic-mapping table (paper Table II) and its figures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from spcomapgan.evaluation.semantic_figures import figure_maps, figure_uncertainty
from spcomapgan.evaluation.semantic_mapping import flat_metrics, score_runs, summarise, write_reports
from spcomapgan.raster.shards import load_classes, load_split


def run_semantic_mapping(cfg: Mapping[str, Any], maps_dir: str | Path = "data/semantic_maps",
                         obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
                         reports_dir: str | Path = "reports/semantic_mapping") -> dict[str, Any]:
    """The semantic-mapping table (paper Table II), the maps figure and the uncertainty figure."""

    classes = load_classes(raster_dir)
    homes = load_split(raster_dir, "test")
    runs = pd.read_csv(Path(obs_dir) / "runs.csv")
    plan_of = {int(r.home): str(r.plan_id) for r in runs.itertuples()}
    true_names = json.loads((Path(obs_dir) / "place_words.json").read_text())["place_words"]
    records, figure_rows = [], []
    first_seed = int(runs["seed"].min())
    for method in cfg["methods"]:
        with np.load(Path(maps_dir) / f"{method}.npz", allow_pickle=False) as z:
            for i in range(len(z["home"])):
                h = int(z["home"][i])
                rec = {
                    "method": method, "condition": str(z["condition"][i]), "home": h, "plan_id": plan_of[h],
                    "seed": int(z["seed"][i]), "occupancy": homes["occupancy"][h], "labels": homes["labels"][h],
                    "pred_labels": z["pred_labels"][i].astype(np.int64), "pred_names": z["pred_names"][i],
                    "true_names": true_names, "entropy": z["entropy"][i],
                }
                records.append(rec)
                if h in cfg["figure_homes"] and rec["seed"] == first_seed:
                    figure_rows.append(rec)
    per_run = score_runs(records)
    summary = summarise(per_run)
    methods = list(cfg["methods"])  # rows of the table, in order
    labels = dict(cfg["methods"])  # their printed names
    maps_png = figure_maps(figure_rows, classes, true_names, methods_order=methods, labels=labels) if figure_rows else None
    unc_png = (figure_uncertainty(figure_rows, methods_order=methods, labels=labels)
               if any(np.isfinite(r["entropy"]).any() for r in figure_rows) else None)
    write_reports(reports_dir, per_run, summary, maps_png, unc_png, str(cfg.get("dataset", "procedural")), methods,
                  labels=labels)
    return flat_metrics(summary)
