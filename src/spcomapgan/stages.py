"""Stage bodies: read a params section, call the package, write outputs. ``stages/*.py`` call these."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import io, render
from .datasets import SKIPPED_COLUMNS, build_plans, load_classes, load_split, rasterise_splits

log = logging.getLogger(__name__)


def run_plans(cfg: Mapping[str, Any], out_dir: str | Path = "data/plans") -> dict[str, int]:
    counts = build_plans(cfg, out_dir)
    log.info("plans: %s", counts)
    return counts


def run_rasterise(cfg: Mapping[str, Any], plans_dir: str | Path = "data/plans", out_dir: str | Path = "data/raster",
                  reports_dir: str | Path = "reports/rasterise") -> dict[str, Any]:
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
    tiles = [render.caption(render.colour_map(o, l, len(classes), cell_px), str(pid))
             for o, l, pid in zip(arrays["occupancy"], arrays["labels"], arrays["plan_ids"])]
    sheet = render.contact_sheet(tiles, int(cfg.get("columns", 8)))
    io.write_png(path, render.with_legend(sheet, classes))


def run_conditions(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                   out_dir: str | Path = "data/conditions") -> None:
    """Test conditions ``C_tmp`` for every rate x {clean, noisy} x {complete, missing}, per split.

    ``<split>.npz`` holds one ``(N, G, G)`` int8 condition-label array per condition key
    (see :func:`spcomapgan.evaluation.condition_key`) and ``plan_ids``.
    """
    from .evaluation import make_test_conditions

    classes = load_classes(raster_dir)
    with io.atomic_dir(out_dir) as tmp:
        for split in cfg["splits"]:
            arrays = load_split(raster_dir, split)
            conds = make_test_conditions(arrays, len(classes), rates=tuple(cfg["rates"]),
                                         noise=float(cfg["noise"]), seed=int(cfg["seed"]))
            io.write_npz(tmp / f"{split}.npz", {**conds, "plan_ids": arrays["plan_ids"]})
            log.info("conditions %s: %d plans x %d conditions", split, len(arrays["plan_ids"]), len(conds))


def load_conditions(path: str | Path) -> tuple[dict[str, np.ndarray], np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        conds = {k: z[k] for k in z.files if k != "plan_ids"}
        return conds, z["plan_ids"]


# keys of a model's params section that the stage uses itself (not passed to train_model)
_STAGE_KEYS = {"val_plans"}


def run_train(name: str, cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
              out_dir: str | Path | None = None, reports_dir: str | Path | None = None) -> Path:
    """Train inference model ``name``: ``data/models/<name>/generator.pt`` and its training curve."""
    from .training import train_model

    out_dir = Path(out_dir or f"data/models/{name}")
    reports_dir = Path(reports_dir or f"reports/train/{name}")
    classes = load_classes(raster_dir)
    train = load_split(raster_dir, "train")
    val_plans = cfg.get("val_plans")
    val = load_split(raster_dir, "val", limit=None if val_plans is None else int(val_plans))
    model_cfg = {k: v for k, v in cfg.items() if k not in _STAGE_KEYS}
    with io.atomic_dir(out_dir) as tmp:
        train_model(train, val, classes, model_cfg, tmp)
        curve = (tmp / "metrics.csv").read_bytes()
    io.write_bytes(reports_dir / "metrics.csv", curve)
    return out_dir / "generator.pt"


def run_inference_models(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                         conditions_dir: str | Path = "data/conditions", models_dir: str | Path = "data/models",
                         reports_dir: str | Path = "reports/inference_models") -> dict[str, Any]:
    """The inference-model table (paper Table III) on the test split."""
    from .checkpoint import load_generator
    from .evaluation import (baseline_predictors, evaluate, figure_examples, flat_metrics, model_predictor,
                             run_predictors, summarise_table, write_reports)
    from .networks import predict_labels

    classes = load_classes(raster_dir)
    arrays = load_split(raster_dir, "test")
    conds, plan_ids = load_conditions(Path(conditions_dir) / "test.npz")
    if list(plan_ids) != list(arrays["plan_ids"]):
        raise ValueError(f"{conditions_dir}/test.npz was built for other plans than {raster_dir}/test: rerun conditions")
    G = arrays["occupancy"].shape[-1]
    methods = list(cfg["methods"])
    predictors = {}
    baselines = baseline_predictors()
    for m in methods:
        if m in baselines:
            predictors[m] = baselines[m]
        else:
            generator, _ = load_generator(Path(models_dir) / m / "generator.pt", expected_grid_size=G,
                                          expected_classes=classes)
            predictors[m] = model_predictor(predict_labels, generator, len(classes))
    per_plan = evaluate(arrays, conds, predictors, batch_size=int(cfg["batch_size"]))
    summary = summarise_table(per_plan)
    key = cfg["figure_condition"]
    if key not in conds:
        raise KeyError(f"inference_models.figure_condition: no condition '{key}' (have {sorted(conds)})")
    idx = [i for i in cfg["figure_plans"] if i < len(arrays["plan_ids"])]
    sub = {k: v[idx] for k, v in arrays.items()}
    sub_cond = {key: conds[key][idx]}
    preds = run_predictors(sub, sub_cond[key], predictors, batch_size=int(cfg["batch_size"]))
    figure = figure_examples(sub, sub_cond, preds, classes, list(range(len(idx))), key)
    dataset = str(cfg.get("dataset", "procedural"))
    write_reports(reports_dir, per_plan, summary, figure, dataset, methods)
    return flat_metrics(summary)
