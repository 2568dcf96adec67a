"""The semantic-mapping stages: pseudo-observations of the test homes, and spatial-concept inference.

``data/observations/`` (observe stage)
    ``runs.csv``: one row per (home, seed): file, home (test-split index), plan_id, seed, steps, half
    (the number of steps kept in the *missing* condition) and the home's local names as JSON.
    ``home<h>_seed<s>.npz``: ``cells`` (T,) flat cell index, ``features`` (T, K) float32,
    ``words`` (T,) str, ``true_class``, ``view_class``, ``word_class`` (T,) int.
    ``place_words.json``: the place-name word of every class (the name a person uses).

``data/semantic_maps/`` (infer stage)
    ``<method>.npz``: for the R runs (rows of ``runs.csv`` x conditions ``all``/``half``):
    ``pred_labels`` (R, G, G) int16, ``pred_names`` (R, G, G) str, ``entropy`` (R, G, G) float32
    (NaN for methods without a posterior), ``home``, ``seed``, ``condition`` (R,).
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
from tqdm import tqdm

from . import io
from .datasets import load_classes, load_split

log = logging.getLogger(__name__)

CONDITIONS = ("all", "half")
RUN_COLUMNS = ["file", "home", "plan_id", "seed", "steps", "half", "local_names"]


def run_observe(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                out_dir: str | Path = "data/observations") -> pd.DataFrame:
    """Synthesise observations for the first ``n_homes`` test homes, once per seed."""
    from .observations import features_model_from_config, synthesise, word_model_from_config

    classes = load_classes(raster_dir)
    homes = load_split(raster_dir, "test", limit=int(cfg["n_homes"]))
    features = features_model_from_config(dict(cfg["features"]), classes)
    words = word_model_from_config(dict(cfg.get("words") or {}), classes)
    fraction = float(cfg["missing_fraction"])
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"observe.missing_fraction must lie in (0, 1], got {fraction}")
    rows = []
    with io.atomic_dir(out_dir) as tmp:
        for h in tqdm(range(len(homes["plan_ids"])), desc="observe", unit="home"):
            for seed in cfg["seeds"]:
                rng = np.random.default_rng(np.random.SeedSequence([int(seed), h]))
                obs = synthesise(homes["occupancy"][h], homes["labels"][h], homes["rooms"][h], classes, rng,
                                 int(cfg["n_steps"]), features, words)
                name = f"home{h:03d}_seed{int(seed)}.npz"
                io.write_npz(tmp / name, {
                    "cells": obs.cells, "features": obs.features.astype(np.float32),
                    "words": np.asarray(obs.words, dtype=str), "true_class": obs.true_class,
                    "view_class": obs.view_class, "word_class": obs.word_class,
                })
                local = json.dumps({str(k): v for k, v in sorted(obs.local_names.items())}, sort_keys=True)
                rows.append([name, h, str(homes["plan_ids"][h]), int(seed), len(obs),
                             int(np.floor(fraction * len(obs))), local])
        io.write_csv(tmp / "runs.csv", RUN_COLUMNS, rows)
        io.write_json(tmp / "place_words.json", {"classes": classes, "place_words": words.place_words})
    return pd.DataFrame(rows, columns=RUN_COLUMNS)


def load_observations(obs_dir: Path, row: Mapping[str, Any], grid_size: int, condition: str):
    from .observations import Observations

    with np.load(obs_dir / row["file"], allow_pickle=False) as z:
        obs = Observations(z["cells"], z["features"].astype(np.float64), [str(w) for w in z["words"]],
                           z["true_class"], grid_size, view_class=z["view_class"], word_class=z["word_class"])
    if condition == "half":
        obs = obs.select(np.arange(int(row["half"])))
    elif condition != "all":
        raise ValueError(f"unknown observation condition '{condition}' (expected one of {CONDITIONS})")
    return obs


def build_sampler(method: str, cfg: Mapping[str, Any], generators: Mapping[str, Any], class_names: list[str],
                  place_words: list[list[str]], seed: int):
    """A fitted-to-be sampler for ``method`` from its section of ``infer``; ``generators`` maps a
    model name to its loaded generator (see :func:`load_generators`)."""
    from .concepts import SpCoA, SpCoMapGAN, SpCoMapGANMRF, SpCoMapping

    spec = dict(cfg[method])
    kind = spec.pop("sampler")
    generator_name = spec.pop("generator", None)
    if kind in ("spcomapgan", "spcomapgan_mrf"):
        cls = SpCoMapGAN if kind == "spcomapgan" else SpCoMapGANMRF
        return cls(generators[generator_name], place_words, class_names=class_names, random_state=seed, **spec)
    if kind == "spcomapping":
        return SpCoMapping(random_state=seed, **spec)
    if kind == "spcoa":
        return SpCoA(random_state=seed, **spec)
    raise ValueError(f"infer.{method}.sampler: unknown sampler '{kind}'")


def load_generators(cfg: Mapping[str, Any], models_dir: Path, class_names: list[str], grid_size: int) -> dict:
    """Every generator the configured methods name, loaded (and checked) once."""
    from .checkpoint import load_generator

    names = sorted({cfg[m]["generator"] for m in cfg["methods"] if cfg[m].get("generator")})
    return {n: load_generator(models_dir / n / "generator.pt", expected_grid_size=grid_size,
                              expected_classes=class_names)[0] for n in names}


def run_infer(cfg: Mapping[str, Any], obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
              models_dir: str | Path = "data/models", out_dir: str | Path = "data/semantic_maps") -> dict[str, float]:
    """Every method on every (home, seed) x condition; returns seconds per run per method."""
    import torch
    from threadpoolctl import threadpool_limits

    from .observations import aggregate_observations

    obs_dir, models_dir = Path(obs_dir), Path(models_dir)
    classes = load_classes(raster_dir)
    homes = load_split(raster_dir, "test")
    runs = pd.read_csv(obs_dir / "runs.csv")
    words_meta = json.loads((obs_dir / "place_words.json").read_text())
    if words_meta["classes"] != classes:
        raise ValueError(f"{obs_dir}/place_words.json was written for classes {words_meta['classes']}, "
                         f"not {classes}: rerun the observe stage")
    place_words = [[w] for w in words_meta["place_words"]]
    G = homes["occupancy"].shape[-1]
    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    generators = load_generators(cfg, models_dir, classes, G)
    methods = list(cfg["methods"])
    results: dict[str, dict[str, list]] = {m: {"pred": [], "names": [], "ent": []} for m in methods}
    seconds = dict.fromkeys(methods, 0.0)
    meta = []
    for _, row in tqdm(list(runs.iterrows()), desc="infer", unit="home"):
        for condition in CONDITIONS:
            # observations are aggregated once per run and condition, then shared by every method
            obs = load_observations(obs_dir, row, G, condition)
            F, S, observed, vocab = aggregate_observations(
                obs, scale=float(cfg["count_scale"]), tfidf=bool(cfg["tfidf"]))
            occ = homes["occupancy"][int(row["home"])]
            seed = int(np.random.SeedSequence([int(row["seed"]), int(row["home"]),
                                                CONDITIONS.index(condition)]).generate_state(1)[0])
            meta.append((int(row["home"]), int(row["seed"]), condition))
            for method in methods:
                t0 = time.perf_counter()
                model = build_sampler(method, cfg, generators, classes, place_words, seed)
                with threadpool_limits(limits=1, user_api="blas"):
                    model.fit(occ, F, S, observed, vocabulary=vocab)
                if hasattr(model, "entropy_"):
                    pred_names = model.predicted_place_names()
                    ent = model.entropy_.astype(np.float32)
                else:
                    pred_names = model.predicted_place_names(place_words)
                    ent = np.full((G, G), np.nan, np.float32)
                seconds[method] += time.perf_counter() - t0
                results[method]["pred"].append(np.asarray(model.labels_, dtype=np.int16))
                results[method]["names"].append(np.asarray(pred_names, dtype=str))
                results[method]["ent"].append(ent)
    timings = {m: seconds[m] / max(1, len(meta)) for m in methods}
    with io.atomic_dir(out_dir) as tmp:
        for method in methods:
            r = results[method]
            io.write_npz(tmp / f"{method}.npz", {
                "pred_labels": np.stack(r["pred"]), "pred_names": np.stack(r["names"]), "entropy": np.stack(r["ent"]),
                "home": np.array([m[0] for m in meta]), "seed": np.array([m[1] for m in meta]),
                "condition": np.array([m[2] for m in meta]),
            })
            log.info("infer %s: %.2f s per run", method, timings[method])
    return timings


def run_semantic_mapping(cfg: Mapping[str, Any], maps_dir: str | Path = "data/semantic_maps",
                         obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
                         reports_dir: str | Path = "reports/semantic_mapping") -> dict[str, Any]:
    """The semantic-mapping table (paper Table II), the maps figure and the uncertainty figure."""
    from .semantic_eval import figure_maps, figure_uncertainty, flat_metrics, score_runs, summarise, write_reports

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
    methods = list(cfg["methods"])
    maps_png = figure_maps(figure_rows, classes, true_names, methods_order=methods) if figure_rows else None
    unc_png = (figure_uncertainty(figure_rows, methods_order=methods)
               if any(np.isfinite(r["entropy"]).any() for r in figure_rows) else None)
    write_reports(reports_dir, per_run, summary, maps_png, unc_png, str(cfg.get("dataset", "procedural")), methods)
    return flat_metrics(summary)
