"""Stage `infer`: every semantic-mapping method on every observation run.

``data/semantic_maps/<method>.npz``: for the R runs (rows of ``runs.csv`` x conditions ``all``/``half``):
``pred_labels`` (R, G, G) int16, ``pred_names`` (R, G, G) str, ``entropy`` (R, G, G) float32
(the sampler's ``entropy_``; NaN for samplers without one: ``has_entropy``), ``home``, ``seed``,
``condition`` (R,). Each method's sampler comes from :mod:`spcomapgan.concepts.registry`.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
import torch
from tqdm import tqdm

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.concepts.base import ConceptSampler
from spcomapgan.concepts.registry import build_sampler
from spcomapgan.core import io
from spcomapgan.core.checks import single_thread_blas
from spcomapgan.observe.counts import aggregate_observations
from spcomapgan.pipeline.observe import CONDITIONS, load_observations
from spcomapgan.raster.shards import load_classes, load_split

log = logging.getLogger(__name__)


def load_generators(cfg: Mapping[str, Any], models_dir: Path, class_names: list[str], grid_size: int) -> dict:
    """Every generator the configured methods name, loaded (and checked) once."""

    names = sorted({cfg[m]["generator"] for m in cfg["methods"] if cfg[m].get("generator")})
    return {n: load_generator(models_dir / n / "generator.pt", expected_grid_size=grid_size,
                              expected_classes=class_names)[0] for n in names}


def method_outputs(model: ConceptSampler, place_words: list[list[str]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One fitted sampler's rows of the npz: ``labels_`` (G, G) int16, the predicted place names
    (G, G) str and ``entropy_`` (G, G) float32 (NaN when the sampler has none)."""
    names = np.asarray(model.predicted_place_names(place_words), dtype=str)
    if model.has_entropy:
        ent = model.entropy_.astype(np.float32)
    else:
        ent = np.full(model.labels_.shape, np.nan, np.float32)
    return np.asarray(model.labels_, dtype=np.int16), names, ent


def run_infer(cfg: Mapping[str, Any], obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
              models_dir: str | Path = "data/models", out_dir: str | Path = "data/semantic_maps") -> dict[str, float]:
    """Every method on every (home, seed) x condition; returns seconds per run per method."""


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
                with single_thread_blas():
                    model.fit(occ, F, S, observed, vocabulary=vocab)
                labels, names, ent = method_outputs(model, place_words)
                seconds[method] += time.perf_counter() - t0
                results[method]["pred"].append(labels)
                results[method]["names"].append(names)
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
