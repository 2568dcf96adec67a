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
(formats: :mod:`spcomapgan.evaluation.tuning`).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
from tqdm import tqdm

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


def run_tune(cfg: Mapping[str, Any], obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
             models_dir: str | Path = "data/models", out_dir: str | Path = "data/tuned",
             reports_dir: str | Path = "reports/tune") -> dict[str, Any]:
    """Fit, score and choose; returns :func:`spcomapgan.evaluation.tuning.flat_metrics` plus
    ``seconds`` (the wall time) and ``fits`` (the number of fitted runs)."""
    t0 = time.perf_counter()
    spec = check_tune_config(cfg)
    infer = dict(cfg["infer"])
    obs_dir = Path(obs_dir)
    classes = load_classes(raster_dir)
    runs = val_runs(pd.read_csv(obs_dir / "runs.csv"), spec["tour"], str(obs_dir / "runs.csv"))
    homes = load_split(raster_dir, VAL_SPLIT, limit=int(runs["home"].max()) + 1)
    words_meta = json.loads((obs_dir / "place_words.json").read_text())
    if words_meta["classes"] != classes:
        raise ValueError(f"{obs_dir}/place_words.json was written for classes {words_meta['classes']}, "
                         f"not {classes}: rerun the observe stage")
    true_names = list(words_meta["place_words"])
    place_words = [[w] for w in true_names]
    G = homes["occupancy"].shape[-1]
    points = [(name, i, tuned_section(infer, name, m["base"], p))
              for name, m in spec["methods"].items() for i, p in enumerate(grid_points(m["grid"]))]
    sections = {f"{name}/{i}": section for name, i, section in points}  # every generator any point names
    generators = load_generators({**sections, "methods": list(sections)}, Path(models_dir), classes, G)

    rows = []
    bar = tqdm(total=len(runs) * len(PARTS) * len(points), desc="tune", unit="fit")
    for run in runs.to_dict("records"):
        h = int(run["home"])
        if h >= len(homes["plan_ids"]) or str(homes["plan_ids"][h]) != str(run["plan_id"]):
            raise ValueError(f"{obs_dir}/runs.csv: val home {h} is plan {run['plan_id']!r}, but the raster "
                             f"store's val split disagrees: rerun the observe stage")
        occ, truth, step = homes["occupancy"][h], homes["labels"][h], float(homes["metres_per_cell"][h])
        for k, part in enumerate(PARTS):
            obs = load_observations(obs_dir, run, G, part)
            observed = obs.observed_mask
            counts = run_counts(obs, infer)
            condition = observation_condition(spec["tour"], part)
            seed = run_seed(int(run["seed"]), h, k)  # the same sampler seed for every grid point
            for name, i, section in points:
                model = fit_run(name, {**infer, name: section}, generators, classes, place_words, occ, counts, seed)
                pred_labels, pred_names, _ = method_outputs(model, place_words)
                scores = score_run(occ, truth, pred_labels, pred_names, true_names, observed=observed,
                                   metres_per_cell=step, far_radius_m=spec["far_radius_m"])
                crit, n_nan = run_criterion(scores, spec["criterion"])
                rows.append({"method": name, "point": i, "condition": condition, "home": h,
                             "plan_id": str(run["plan_id"]), "seed": int(run["seed"]),
                             **{s: float(scores[s]) for s in STATS}, "criterion": crit, "n_nan": n_nan})
                bar.update()
    bar.close()
    per_fit = pd.DataFrame(rows, columns=FIT_COLUMNS)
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
