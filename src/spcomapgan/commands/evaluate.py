"""A trained generator scored on a folder of plans outside the pipeline (``spcomapgan evaluate``).

The inference-model table (paper Table III, docs/method.md#inference-model-table) of one
checkpoint beside the rule-based baselines NN and wall-aware NN, on plans that the pipeline
never saw, built with the pipeline's own functions and settings so that the numbers mean
the same as the stage's:

1. **configuration**: ``conf/`` composed with ``plans=<source>`` and the caller's Hydra
   overrides (:func:`evaluation_config`); ``plans.root`` is the given folder.
2. **plans** (:func:`read_plan_set`): every file of the folder through the source's reader
   (:func:`spcomapgan.plans.sources.iter_plans`, which also assigns the plans stage's seeded
   hash split), validated like the plans stage (``Plan.validate``), stored and read back the
   way the plans store does (``Plan.to_dict`` / ``Plan.from_dict``, which rounds coordinates),
   then rasterised by :func:`spcomapgan.raster.rasterise.rasterise_plan` at the
   **checkpoint's** grid size with ``rasterise.margin_cells`` / ``min_wall_cells``. A plan
   that fails anywhere is skipped with a warning naming its file, field and reason (rows of
   :data:`~spcomapgan.raster.rasterise.SKIPPED_COLUMNS`); the run never stops on one.
   ``split``: ``all`` (default: every plan of the folder, in plan-id order) or one of
   ``test`` / ``val`` / ``train``: the plans the plans stage would put there with the
   composed ``plans.splits`` and ``plans.seed``, in the store's order, so ``test`` on the
   pipeline's own folder gives exactly the stage's test plans (and, with its settings, its
   table). A skipped plan keeps its place in the split: the split is the stage's.
3. **conditions**: :func:`spcomapgan.completion.heldout_conditions.make_test_conditions` with
   ``conditions.rates`` / ``noise`` / ``seed`` on the scored plans in order (plan ``i`` of the
   scored list gets the conditions stage's seed ``(seed, r, v, i)``).
4. **scores**: :func:`spcomapgan.evaluation.inference_models.evaluate` of the checkpoint
   (:func:`~spcomapgan.evaluation.inference_models.model_predictor` around
   :func:`~spcomapgan.completion.networks.predict_labels`), ``nn`` and ``nn_wall``
   (:func:`~spcomapgan.evaluation.inference_models.baseline_predictors`), then
   :func:`~spcomapgan.evaluation.inference_models.summarise_table`.

:func:`write_evaluation` writes ``table.md``, ``table.csv``, ``per_plan.csv``,
``metrics.json`` and ``examples.png`` through
:func:`spcomapgan.evaluation.inference_models.write_reports` (same formats and bytes as the
stage's, see that module), plus ``skipped.csv`` and ``evaluate.json`` (what was scored:
checkpoint and its sha256, folder, source, split, counts, the settings used). ``--out`` is
checked before scoring (absent, empty or an earlier ``evaluate`` output) and replaced as a
whole in one rename; the same inputs give the same bytes.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.networks import predict_labels
from spcomapgan.completion.heldout_conditions import make_test_conditions
from spcomapgan.core import io
from spcomapgan.evaluation.inference_models import (
    baseline_predictors,
    evaluate,
    figure_examples,
    markdown_table,
    model_predictor,
    run_predictors,
    summarise_table,
    write_reports,
)
from spcomapgan.pipeline.compose import compose
from spcomapgan.plans.model import Plan, PlanError
from spcomapgan.plans.sources import SOURCES, iter_plans
from spcomapgan.raster.rasterise import SKIPPED_COLUMNS, rasterise_plan
from spcomapgan.sessions.files import file_sha256
from spcomapgan.sessions.outdir import check_out_dir, owned_dir

log = logging.getLogger(__name__)

__all__ = ["BASELINES", "FILE_SOURCES", "SPLIT_CHOICES", "Evaluation", "PlanSet", "evaluate_checkpoint",
           "evaluation_config", "markdown", "read_plan_set", "row_name", "write_evaluation"]

#: sources that read a folder of plan files (the procedural source generates its plans)
FILE_SOURCES = tuple(sorted(s for s in SOURCES if s != "procedural"))
#: ``--split`` values: every plan of the folder, or one split of the plans stage's hash split
SPLIT_CHOICES = ("all", "test", "val", "train")
#: the rule-based rows printed beside the checkpoint
BASELINES = ("nn", "nn_wall")


def evaluation_config(conf_dir: str | Path, source: str, overrides: Sequence[str] = ()) -> dict[str, Any]:
    """``conf/`` composed with ``plans=<source>`` and then ``overrides`` (Hydra ``KEY=VALUE``).

    ``ValueError`` for an unknown source, a composition that fails (the message names the
    overrides) or one whose ``plans.source`` is not ``source``.
    """
    if source not in FILE_SOURCES:
        raise ValueError(f"--source: expected one of {', '.join(FILE_SOURCES)}, got {source!r}")
    overrides = [f"plans={source}", *overrides]
    try:
        cfg = compose(conf_dir, overrides)
    except Exception as exc:  # Hydra's errors have no common base: named here
        raise ValueError(f"composing {conf_dir} with {overrides}: {exc}") from exc
    got = cfg.get("plans", {}).get("source")
    if got != source:
        raise ValueError(f"the composed configuration reads plans.source = {got!r}, not --source {source!r} "
                         f"(overrides {overrides})")
    return cfg


def row_name(checkpoint: str | Path, name: str | None = None) -> str:
    """The checkpoint's method id in the table: ``name``, else its folder's name
    (``data/models/unet/generator.pt`` -> ``unet``); never a baseline's id nor holding ``/``."""
    out = str(name) if name is not None else (Path(checkpoint).resolve().parent.name or "model")
    if not out or "/" in out or out != out.strip():
        raise ValueError(f"--name: expected a non-empty id without '/', got {out!r}")
    if out in BASELINES:
        raise ValueError(f"--name: {out!r} is a baseline's row; name the checkpoint's row otherwise (--name)")
    return out


# =========================================================================== plans


@dataclass
class PlanSet:
    """The rasterised plans of one split: ``arrays`` as :func:`spcomapgan.raster.shards.load_split`
    gives them (``occupancy``, ``labels`` ``(N, G, G)`` int8, ``rooms`` int16, ``plan_ids`` ``(N,)``
    str, ``metres_per_cell`` float32); ``skipped``: rows of ``SKIPPED_COLUMNS``; ``n_listed``:
    plans of the split in the folder (scored + skipped)."""

    arrays: dict[str, np.ndarray]
    skipped: list[list[str]] = field(default_factory=list)
    n_listed: int = 0


def _skip_row(split: str, plan_id: str, exc: Exception) -> list[str]:
    if isinstance(exc, PlanError):
        return [split, plan_id, exc.source, exc.field, exc.reason]
    return [split, plan_id, plan_id, "plan", f"{type(exc).__name__}: {exc}"]


def read_plan_set(plans_cfg: Mapping[str, Any], raster_cfg: Mapping[str, Any], split: str, grid_size: int,
                  progress: bool = False, on_skip: Callable[[list[str]], None] | None = None) -> PlanSet:
    """Read, validate and rasterise the plans of ``split`` (step 2 of the module docstring).

    ``plans_cfg``: the ``plans`` section (``root`` the folder); ``raster_cfg``: the
    ``rasterise`` section (``margin_cells``, ``min_wall_cells``); ``grid_size``: ``G``.
    ``on_skip(row)`` is called for each skipped plan (default: a warning in the log).
    ``ValueError`` when no plan of the split is left.
    """
    if split not in SPLIT_CHOICES:
        raise ValueError(f"--split: expected one of {', '.join(SPLIT_CHOICES)}, got {split!r}")
    classes = list(plans_cfg["classes"])
    G, margin, min_wall = int(grid_size), int(raster_cfg["margin_cells"]), int(raster_cfg["min_wall_cells"])
    report = on_skip or (lambda row: log.warning("skipped plan %s (%s): field '%s': %s", row[1], row[2], row[3], row[4]))
    kept: list[tuple[str, Plan, Any]] = []
    skipped: list[list[str]] = []
    listed = 0
    with tqdm(desc=f"read + rasterise {split}", unit="plan", disable=not progress, mininterval=1.0) as bar:
        for plan_split, plan_id, plan in iter_plans(plans_cfg):
            if split != "all" and plan_split != split:
                continue
            listed += 1
            bar.update(1)
            try:
                if isinstance(plan, PlanError):
                    raise plan
                plan.validate(classes)
                plan = Plan.from_dict(plan.to_dict())  # the plans store's round trip (rounded coordinates)
                kept.append((plan_id, plan, rasterise_plan(plan, classes, G, margin, min_wall)))
            except Exception as exc:  # noqa: BLE001 - every failure becomes a recorded skip
                row = _skip_row(plan_split, plan_id, exc)
                skipped.append(row)
                report(row)
    if split == "all":  # one order for the whole folder, whatever the hash split
        kept.sort(key=lambda item: item[0])
        skipped.sort(key=lambda row: row[1])
    if not kept:
        raise ValueError(f"{plans_cfg['root']}: no usable {plans_cfg['source']} plan in split '{split}' "
                         f"({listed} listed, {len(skipped)} skipped)")
    arrays = {
        "occupancy": np.stack([r.occupancy for _, _, r in kept]),
        "labels": np.stack([r.labels for _, _, r in kept]),
        "rooms": np.stack([r.rooms for _, _, r in kept]),
        "plan_ids": np.array([p.plan_id for _, p, _ in kept]),
        "metres_per_cell": np.array([r.metres_per_cell for _, _, r in kept], np.float32),
    }
    return PlanSet(arrays, skipped, listed)


# =========================================================================== scoring


@dataclass
class Evaluation:
    """One ``evaluate`` run: ``per_plan`` / ``summary`` (the stage's long and summary tables),
    the rows in order (``methods``), their printed names (``labels``), the plans, the Fig. 8-like
    ``figure`` (BGR uint8 or ``None``), the ``dataset`` name and ``caption`` of the markdown
    table, and ``record`` (what was scored, for ``evaluate.json``)."""

    per_plan: pd.DataFrame
    summary: pd.DataFrame
    methods: list[str]
    labels: dict[str, str]
    plans: PlanSet
    figure: np.ndarray | None
    dataset: str
    caption: str
    record: dict[str, Any]


def evaluate_checkpoint(checkpoint: str | Path, plans_dir: str | Path, source: str, cfg: Mapping[str, Any],
                        split: str = "all", name: str | None = None, progress: bool = False,
                        on_skip: Callable[[list[str]], None] | None = None) -> Evaluation:
    """Score ``checkpoint`` beside NN and wall-aware NN on the ``split`` plans of ``plans_dir``.

    ``cfg``: the composed configuration (:func:`evaluation_config`): ``plans``,
    ``rasterise``, ``conditions`` and ``inference_models`` (``batch_size``, the printed
    ``methods`` names, ``figure_plans`` / ``figure_condition``, ``dataset``) are used.
    The checkpoint must have been trained for ``plans.classes`` (``ValueError`` otherwise).
    """
    checkpoint, plans_dir = Path(checkpoint), Path(plans_dir)
    method = row_name(checkpoint, name)
    if not plans_dir.is_dir():
        raise FileNotFoundError(f"--plans {plans_dir}: no such folder")
    plans_cfg = {**dict(cfg["plans"]), "root": str(plans_dir)}
    if plans_cfg["source"] != source:
        raise ValueError(f"the configuration's plans.source is {plans_cfg['source']!r}, not {source!r}")
    generator, meta = load_generator(checkpoint, expected_classes=list(plans_cfg["classes"]))
    G = int(meta["grid_size"])
    plan_set = read_plan_set(plans_cfg, cfg["rasterise"], split, G, progress, on_skip)
    classes = list(plans_cfg["classes"])
    cond_cfg, im_cfg = cfg["conditions"], cfg["inference_models"]
    conds = make_test_conditions(plan_set.arrays, len(classes), rates=tuple(cond_cfg["rates"]),
                                 noise=float(cond_cfg["noise"]), seed=int(cond_cfg["seed"]))
    predictors = {method: model_predictor(predict_labels, generator, len(classes)), **baseline_predictors(BASELINES)}
    methods = list(predictors)
    labels = {m: str(im_cfg.get("methods", {}).get(m, m)) for m in methods}
    batch_size = int(im_cfg.get("batch_size", 64))
    per_plan = evaluate(plan_set.arrays, conds, predictors, batch_size=batch_size, progress=progress)
    summary = summarise_table(per_plan)
    figure = _figure(plan_set.arrays, conds, predictors, classes, im_cfg, labels, batch_size)
    n = len(plan_set.arrays["plan_ids"])
    # resolved, so that a bare file name or "." still names its folder
    caption = (f"`spcomapgan evaluate`: checkpoint `{checkpoint.name}` of `{checkpoint.resolve().parent.name}` "
               f"({G}x{G} grid) on the {'' if split == 'all' else split + ' '}plans of `{plans_dir.resolve().name}` "
               f"({source}, split `{split}`): {n} scored, {len(plan_set.skipped)} skipped.")
    record = {
        "checkpoint": {"path": str(checkpoint), "sha256": file_sha256(checkpoint), "grid_size": G,
                       "class_names": list(meta["class_names"]), "mode": meta.get("mode")},
        "method": method, "plans": str(plans_dir), "source": source, "split": split,
        "plans_listed": plan_set.n_listed, "plans_scored": n, "plans_skipped": len(plan_set.skipped),
        "conditions": {"rates": list(cond_cfg["rates"]), "noise": float(cond_cfg["noise"]),
                       "seed": int(cond_cfg["seed"]), "keys": list(conds)},
        "settings": {"plans_seed": int(plans_cfg.get("seed", 0)), "plans_splits": dict(plans_cfg["splits"]),
                     "margin_cells": int(cfg["rasterise"]["margin_cells"]),
                     "min_wall_cells": int(cfg["rasterise"]["min_wall_cells"])},
    }
    dataset = str(im_cfg.get("dataset", source))
    return Evaluation(per_plan, summary, methods, labels, plan_set, figure, dataset, caption, record)


def _figure(arrays, conds, predictors, classes, im_cfg, labels, batch_size) -> np.ndarray | None:
    """The stage's Fig. 8-like sheet on ``figure_plans`` under ``figure_condition`` (None when neither applies)."""
    key = im_cfg.get("figure_condition")
    idx = [int(i) for i in im_cfg.get("figure_plans", []) if int(i) < len(arrays["plan_ids"])]
    if key not in conds or not idx:
        return None
    sub = {k: v[idx] for k, v in arrays.items()}
    preds = run_predictors(sub, conds[key][idx], predictors, batch_size=batch_size)
    return figure_examples(sub, {key: conds[key][idx]}, preds, classes, list(range(len(idx))), key, labels=labels)


def markdown(result: Evaluation) -> str:
    """The run's ``table.md`` text (:func:`spcomapgan.evaluation.inference_models.markdown_table`)."""
    return markdown_table(result.summary, result.dataset, result.methods, result.caption, result.labels)


def check_evaluation_out(out_dir: str | Path) -> None:
    """``--out`` must be absent, empty or an earlier ``evaluate`` output (checked before scoring)."""
    check_out_dir(out_dir, commands=("evaluate",), legacy=("evaluate.json", "table.csv"))


def write_evaluation(out_dir: str | Path, result: Evaluation) -> list[Path]:
    """Write the run's files into a new folder that replaces ``out_dir`` in one rename
    (:mod:`spcomapgan.sessions.outdir`); returns the paths."""
    out = Path(out_dir)
    check_evaluation_out(out)
    with owned_dir(out, "evaluate") as tmp:
        io.write_csv(tmp / "skipped.csv", SKIPPED_COLUMNS, result.plans.skipped)
        io.write_json(tmp / "evaluate.json", result.record)
        write_reports(tmp, result.per_plan, result.summary, result.figure, result.dataset, result.methods,
                      result.caption, result.labels)
    names = ["table.md", "table.csv", "per_plan.csv", "metrics.json", "skipped.csv", "evaluate.json"]
    return [out / n for n in names + (["examples.png"] if result.figure is not None else [])]
