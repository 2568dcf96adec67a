"""Stage `inference_models`: the inference-model table (paper Table III) and its figure."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.networks import inference_copy, predict_labels
from spcomapgan.completion.heldout_conditions import load_conditions
from spcomapgan.core import io
from spcomapgan.evaluation.inference_models import (
    baseline_predictors,
    evaluate,
    figure_examples,
    flat_metrics,
    model_predictor,
    run_predictors,
    summarise_table,
    write_reports,
)
from spcomapgan.evaluation.tables import headline_metrics
from spcomapgan.raster.shards import load_classes, load_split


def run_inference_models(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                         conditions_dir: str | Path = "data/conditions", models_dir: str | Path = "data/models",
                         reports_dir: str | Path = "reports/inference_models") -> dict[str, Any]:
    """The inference-model table (paper Table III) on the test split."""

    classes = load_classes(raster_dir)
    arrays = load_split(raster_dir, "test")
    conds, plan_ids = load_conditions(Path(conditions_dir) / "test.npz")
    if list(plan_ids) != list(arrays["plan_ids"]):
        raise ValueError(f"{conditions_dir}/test.npz was built for other plans than {raster_dir}/test: "
                         "rerun conditions")
    G = arrays["occupancy"].shape[-1]
    methods = list(cfg["methods"])  # rows of the table, in order
    labels = dict(cfg["methods"])  # their printed names
    predictors = {}
    baselines = baseline_predictors()
    for m in methods:
        if m in baselines:
            predictors[m] = baselines[m]
        else:
            generator, _ = load_generator(Path(models_dir) / m / "generator.pt", expected_grid_size=G,
                                          expected_classes=classes)
            predictors[m] = model_predictor(predict_labels, inference_copy(generator), len(classes))
    per_plan = evaluate(arrays, conds, predictors, batch_size=int(cfg["batch_size"]))
    summary = summarise_table(per_plan)
    key = cfg["figure_condition"]
    if key not in conds:
        raise KeyError(f"inference_models.figure_condition: no condition '{key}' (have {sorted(conds)})")
    idx = [i for i in cfg["figure_plans"] if i < len(arrays["plan_ids"])]
    sub = {k: v[idx] for k, v in arrays.items()}
    sub_cond = {key: conds[key][idx]}
    preds = run_predictors(sub, sub_cond[key], predictors, batch_size=int(cfg["batch_size"]))
    figure = figure_examples(sub, sub_cond, preds, classes, list(range(len(idx))), key, labels=labels)
    dataset = str(cfg.get("dataset", "procedural"))
    write_reports(reports_dir, per_plan, summary, figure, dataset, methods, labels=labels)
    flat = flat_metrics(summary)
    io.write_json(Path(reports_dir) / "headline.json", table_headline(flat, cfg["headline"], methods, list(baselines)))
    return flat


def table_headline(flat: Mapping[str, Any], cfg: Mapping[str, Any], methods: list[str],
                   baselines: list[str]) -> dict[str, Any]:
    """``headline.json``: at ``cfg["rate"]``, per condition, the best learned model of the table
    (and its id) beside ``cfg["baseline"]``, in ``cfg["stats"]`` (``inference_models.headline``)."""
    rate = str(cfg["rate"])
    conditions = sorted({k.split("/")[2] for k in flat if k.split("/")[1] == rate})
    if not conditions:
        raise ValueError(f"inference_models.headline.rate: no rate '{rate}' in the table "
                         f"(have {sorted({k.split('/')[1] for k in flat})})")
    learned = [m for m in methods if m not in baselines]
    return headline_metrics(flat, [f"{rate}/{c}" for c in conditions], list(cfg["stats"]),
                            methods=[str(cfg["baseline"])], best_of={"best_learned": learned} if learned else None,
                            where="inference_models.headline")
