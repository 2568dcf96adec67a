"""Stage `observe`: pseudo-observations of the first test homes.

``data/observations/``
    ``runs.csv``: one row per (home, seed): file, home (test-split index), plan_id, seed, steps, half
    (the number of steps kept in the *missing* condition) and the home's local names as JSON.
    ``home<h>_seed<s>.npz``: ``cells`` (T,) flat cell index, ``features`` (T, K) float32,
    ``words`` (T,) str, ``true_class``, ``view_class``, ``word_class`` (T,) int.
    ``place_words.json``: the place-name word of every class (the name a person uses).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.core import io
from spcomapgan.observe.features import features_model_from_config
from spcomapgan.observe.observations import Observations, synthesise
from spcomapgan.observe.words import word_model_from_config
from spcomapgan.raster.shards import load_classes, load_split

CONDITIONS = ("all", "half")


RUN_COLUMNS = ["file", "home", "plan_id", "seed", "steps", "half", "local_names"]


def run_observe(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                out_dir: str | Path = "data/observations") -> pd.DataFrame:
    """Synthesise observations for the first ``n_homes`` test homes, once per seed."""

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

    with np.load(obs_dir / row["file"], allow_pickle=False) as z:
        obs = Observations(z["cells"], z["features"].astype(np.float64), [str(w) for w in z["words"]],
                           z["true_class"], grid_size, view_class=z["view_class"], word_class=z["word_class"])
    if condition == "half":
        obs = obs.select(np.arange(int(row["half"])))
    elif condition != "all":
        raise ValueError(f"unknown observation condition '{condition}' (expected one of {CONDITIONS})")
    return obs
