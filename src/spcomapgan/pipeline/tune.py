"""Stage `tune`: the baselines' hyperparameters, chosen on the validation homes (docs/method.md#tuning-the-baselines).

Reads only the validation side of the stores: the rows of ``data/observations/runs.csv``
with ``split == "val"`` and ``tour == tune.tour`` (and their ``.npz`` files), the ``val``
split of ``data/raster`` (the ground truth) and the generators a tuned base section names
(none for SpCoMapping / SpCoA). Every grid point of every tuned method
(:func:`spcomapgan.evaluation.tuning.grid_points`) is fitted on every such run x part
(``all``, ``half``) with :func:`spcomapgan.pipeline.infer.fit_run`, scored with
:func:`spcomapgan.evaluation.semantic_mapping.score_run`, and the best point kept
(:func:`spcomapgan.evaluation.tuning.choose_best`). Writes ``data/tuned/best.json`` and
``reports/tune/{grid.csv, per_run.csv, table.md, metrics.json, sensitivity.png}``
(formats: :mod:`spcomapgan.evaluation.tuning`). ``tune.n_jobs`` worker processes
(:func:`spcomapgan.core.parallel.run_tasks`; ``-1`` every core, ``1`` none) fit, one val run
(both parts, every grid point) per task; the rows are put together in run order, so the outputs
are byte-identical for any ``n_jobs``.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import torch
from tqdm import tqdm

from spcomapgan.core.checks import single_thread_blas
from spcomapgan.core.parallel import resolve_n_jobs, run_tasks
from spcomapgan.evaluation.semantic_mapping import STATS, score_run
from spcomapgan.evaluation.tuning import (
    FIT_COLUMNS,
    check_tune_config,
    choose_best,
    figure_sensitivity,
    flat_metrics,
    grid_points,
    run_criterion,
    summarise_grid,
    tuned_section,
    write_outputs,
)
from spcomapgan.pipeline.infer import fit_run, load_generators, method_outputs, run_counts, run_seed
from spcomapgan.pipeline.observe import PARTS, load_observations, observation_condition
from spcomapgan.raster.shards import load_classes, load_split

log = logging.getLogger(__name__)

VAL_SPLIT = "val"
"""The only split the stage reads: the test homes never choose a hyperparameter."""


def val_runs(runs: pd.DataFrame, tour: str, where: str = "runs.csv") -> pd.DataFrame:
    """The rows of ``runs`` (``runs.csv``: one row per split x tour x home x seed) of the ``val``
    split and ``tour``, sorted by home and seed; ``ValueError`` when there are none."""
    missing = [c for c in ("file", "split", "tour", "home", "plan_id", "seed") if c not in runs.columns]
    if missing:
        raise ValueError(f"{where}: missing columns {missing}: rerun the observe stage")
    rows = runs[(runs["split"] == VAL_SPLIT) & (runs["tour"] == tour)]
    if rows.empty:
        raise ValueError(f"{where}: no run of split '{VAL_SPLIT}' and tour '{tour}' "
                         "(observe.splits.val must be >= 1 and observe.tours must hold the tour)")
    return rows.sort_values(["home", "seed"], kind="mergesort").reset_index(drop=True)


def _tune_context(spec: Mapping[str, Any], infer: Mapping[str, Any], points: list, obs_dir: Path,
                  raster_dir: str | Path, models_dir: str | Path, n_homes: int) -> dict[str, Any]:
    """What fitting and scoring a val run needs, loaded once per process (the stage's own, and each
    worker's on its first run): the first ``n_homes`` val homes, the place words, the generators."""
    classes = load_classes(raster_dir)
    homes = load_split(raster_dir, VAL_SPLIT, limit=n_homes)
    words_meta = json.loads((obs_dir / "place_words.json").read_text())
    if words_meta["classes"] != classes:
        raise ValueError(f"{obs_dir}/place_words.json was written for classes {words_meta['classes']}, "
                         f"not {classes}: rerun the observe stage")
    true_names = list(words_meta["place_words"])
    G = homes["occupancy"].shape[-1]
    sections = {f"{name}/{i}": section for name, i, section in points}  # every generator any point names
    torch.set_num_threads(int(infer.get("torch_threads", 1)))
    return {"spec": spec, "infer": infer, "points": points, "obs_dir": obs_dir, "classes": classes, "homes": homes,
            "true_names": true_names, "place_words": [[w] for w in true_names], "G": G,
            "generators": load_generators({**sections, "methods": list(sections)}, Path(models_dir), classes, G)}


def _tune_run(ctx: Mapping[str, Any], run: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every grid point fitted and scored on one val run (a ``runs.csv`` record) x part: its rows of ``per_run.csv``."""
    spec, infer, homes, obs_dir = ctx["spec"], ctx["infer"], ctx["homes"], ctx["obs_dir"]
    classes, place_words, true_names, generators = ctx["classes"], ctx["place_words"], ctx["true_names"], ctx["generators"]
    h = int(run["home"])
    if h >= len(homes["plan_ids"]) or str(homes["plan_ids"][h]) != str(run["plan_id"]):
        raise ValueError(f"{obs_dir}/runs.csv: val home {h} is plan {run['plan_id']!r}, but the raster "
                         f"store's val split disagrees: rerun the observe stage")
    occ, truth, step = homes["occupancy"][h], homes["labels"][h], float(homes["metres_per_cell"][h])
    rows = []
    with single_thread_blas():  # in the stage's process and in a worker alike
        for k, part in enumerate(PARTS):
            obs = load_observations(obs_dir, run, ctx["G"], part)
            observed = obs.observed_mask
            counts = run_counts(obs, infer)
            condition = observation_condition(spec["tour"], part)
            seed = run_seed(int(run["seed"]), h, k)  # the same sampler seed for every grid point
            for name, i, section in ctx["points"]:
                model = fit_run(name, {**infer, name: section}, generators, classes, place_words, occ, counts, seed)
                pred_labels, pred_names, _ = method_outputs(model, place_words)
                scores = score_run(occ, truth, pred_labels, pred_names, true_names, observed=observed,
                                   metres_per_cell=step, far_radius_m=spec["far_radius_m"])
                crit, n_nan = run_criterion(scores, spec["criterion"])
                rows.append({"method": name, "point": i, "condition": condition, "home": h,
                             "plan_id": str(run["plan_id"]), "seed": int(run["seed"]),
                             **{s: float(scores[s]) for s in STATS}, "criterion": crit, "n_nan": n_nan})
    return rows


def run_tune(cfg: Mapping[str, Any], obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
             models_dir: str | Path = "data/models", out_dir: str | Path = "data/tuned",
             reports_dir: str | Path = "reports/tune") -> dict[str, Any]:
    """Fit, score and choose; returns :func:`spcomapgan.evaluation.tuning.flat_metrics` plus
    ``seconds`` (the wall time) and ``fits`` (the number of fitted runs). ``cfg['n_jobs']`` (default 1;
    :func:`spcomapgan.core.parallel.resolve_n_jobs`) worker processes fit, one val run (both parts,
    every grid point) per task; the outputs do not depend on it."""
    t0 = time.perf_counter()
    spec = check_tune_config(cfg)
    n_jobs = resolve_n_jobs(cfg.get("n_jobs", 1), "tune.n_jobs")
    infer = dict(cfg["infer"])
    obs_dir = Path(obs_dir)
    runs = val_runs(pd.read_csv(obs_dir / "runs.csv"), spec["tour"], str(obs_dir / "runs.csv"))
    points = [(name, i, tuned_section(infer, name, m["base"], p))
              for name, m in spec["methods"].items() for i, p in enumerate(grid_points(m["grid"]))]
    build_args = (spec, infer, points, obs_dir, raster_dir, models_dir, int(runs["home"].max()) + 1)
    ctx = _tune_context(*build_args)  # here too: its errors come before any worker starts

    with tqdm(total=len(runs) * len(PARTS) * len(points), desc="tune", unit="fit") as bar:
        done = run_tasks(_tune_run, runs.to_dict("records"), n_jobs, _tune_context, build_args, ctx,
                         on_result=lambda rows: bar.update(len(rows)))
    per_fit = pd.DataFrame([row for rows in done for row in rows], columns=FIT_COLUMNS)
    n_nan = int(per_fit["n_nan"].sum())
    if n_nan:
        log.warning("tune: %d NaN scores (empty evaluation sets) counted as 0 in the criterion", n_nan)
    grid, best = choose_best(summarise_grid(per_fit, spec["methods"]), spec["methods"])
    labels = dict(infer.get("methods") or {})
    sens = spec["sensitivity"]
    figure = (figure_sensitivity(grid, sens["method"], sens["x"], sens["lines"], spec["criterion"], labels)
              if sens else None)
    report_cfg = {**spec, "infer": infer}
    # the infer stage takes each tuned method's whole section: its base with the chosen point
    chosen = {name: tuned_section(infer, name, spec["methods"][name]["base"], point) for name, point in best.items()}
    write_outputs(out_dir, reports_dir, per_fit, grid, chosen, report_cfg, figure, labels)
    seconds = time.perf_counter() - t0
    log.info("tune: %d fits in %.1f s; chosen %s", len(per_fit), seconds, best)
    return {**flat_metrics(grid, report_cfg), "seconds": seconds, "fits": len(per_fit)}
