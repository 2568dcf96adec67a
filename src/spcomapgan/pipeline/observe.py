"""Stage `observe`: pseudo-observations of the first homes of the validation and test splits (docs/method.md#pseudo-observations).

Every home of ``observe.splits`` (``{split: n}``: the first ``n`` homes of the ``val`` and
``test`` splits) is toured once per tour of ``observe.tours`` (``{name: {policy: ..., <its
parameters>}}``, policies of :mod:`spcomapgan.observe.tour`, docs/method.md#the-robots-tour)
and seed of ``observe.seeds``: one *run* each.

``data/observations/``
    ``runs.csv``: one row per run (:data:`RUN_COLUMNS`): file, split, tour (a key of
    ``observe.tours``), home (index in its split), plan_id, seed, steps, half (the number of
    steps kept in the *missing* condition) and the home's local names as JSON; rows ordered by
    split (config order), tour (config order), home, seed.
    ``<split>_<tour>_home<hhh>_seed<s>.npz``: ``cells`` (T,) flat cell index, ``features``
    (T, K) float32, ``words`` (T,) str, ``true_class``, ``view_class``, ``word_class`` (T,) int.
    ``place_words.json``: the place-name word of every class (the name a person uses).

Seeds (:func:`observation_seed`): the runs of the tour named ``greedy`` (:data:`DEFAULT_TOUR`)
in the test split use ``SeedSequence([s, h])``, as before there were tours and splits, so the
default rows of the table keep their observations; every other (split, tour) has its own
stream ``SeedSequence([s, h, SPLIT_CODES[split], crc32(tour)])``.

Observation conditions (the semantic-mapping table's columns): a run's ``part`` (``all``
steps or the first ``half``, :data:`PARTS`) of a tour, keyed by :func:`observation_condition`:
``all``, ``half`` for the greedy tour, ``<tour>_all``, ``<tour>_half`` for the others.
"""

from __future__ import annotations

import json
import zlib
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.core import io
from spcomapgan.core.checks import int_param
from spcomapgan.observe.features import features_model_from_config
from spcomapgan.observe.observations import Observations, synthesise
from spcomapgan.observe.tour import (  # noqa: F401 - observation_condition(s): re-exported, the stages' names
    DEFAULT_TOUR,
    PARTS,
    TOUR_NAME,
    observation_condition,
    observation_conditions,
    tour_policy,
)
from spcomapgan.observe.words import word_model_from_config
from spcomapgan.raster.shards import load_classes, load_split

CONDITIONS = PARTS  # the parts' former name
SPLIT_CODES = {"val": 1, "test": 2}
"""Split -> its code in the seed of a run (:func:`observation_seed`)."""
RUN_COLUMNS = ["file", "split", "tour", "home", "plan_id", "seed", "steps", "half", "local_names"]

def observation_seed(seed: int, home: int, split: str, tour: str) -> np.random.SeedSequence:
    """The seed of run (``seed``, ``home`` index in ``split``, ``tour``) (module docstring)."""
    if split not in SPLIT_CODES:
        raise ValueError(f"unknown split '{split}' (expected one of {list(SPLIT_CODES)})")
    if split == "test" and tour == DEFAULT_TOUR:
        return np.random.SeedSequence([int(seed), int(home)])
    return np.random.SeedSequence([int(seed), int(home), SPLIT_CODES[split], zlib.crc32(tour.encode())])


def observe_plan(cfg: Mapping[str, Any]) -> tuple[dict[str, int], dict[str, dict[str, Any]]]:
    """``observe.splits`` (``{split: n homes}``) and ``observe.tours`` (``{name: checked policy}``) checked."""
    if "splits" not in cfg or "tours" not in cfg:
        raise ValueError("observe: needs `splits` ({val: n, test: n}; it replaces `n_homes`) and `tours` "
                         "({name: {policy: ...}})")
    splits = {}
    for split, n in dict(cfg["splits"]).items():
        if split not in SPLIT_CODES:
            raise ValueError(f"observe.splits: unknown split '{split}' (expected some of {list(SPLIT_CODES)})")
        splits[split] = int_param(f"observe.splits.{split}", n, 0)
    tours = {}
    for name, spec in dict(cfg["tours"]).items():
        if not isinstance(name, str) or not TOUR_NAME.fullmatch(name):
            raise ValueError(f"observe.tours: tour name {name!r} must be lower-case letters and digits")
        tours[name] = tour_policy(spec, f"observe.tours.{name}")
    if not tours:
        raise ValueError("observe.tours: needs at least one tour")
    return splits, tours


def _write_run(path: Path, obs: Observations) -> None:
    io.write_npz(path, {
        "cells": obs.cells, "features": obs.features.astype(np.float32),
        "words": np.asarray(obs.words, dtype=str), "true_class": obs.true_class,
        "view_class": obs.view_class, "word_class": obs.word_class,
    })


def run_observe(cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
                out_dir: str | Path = "data/observations") -> pd.DataFrame:
    """Synthesise a run per (split, tour, home, seed) of ``observe.splits`` x ``observe.tours`` x
    ``observe.seeds``; returns ``runs.csv`` as a frame (:data:`RUN_COLUMNS`)."""

    splits, tours = observe_plan(cfg)
    classes = load_classes(raster_dir)
    features = features_model_from_config(dict(cfg["features"]), classes)
    words = word_model_from_config(dict(cfg.get("words") or {}), classes)
    fraction = float(cfg["missing_fraction"])
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"observe.missing_fraction must lie in (0, 1], got {fraction}")
    homes = {split: load_split(raster_dir, split, limit=n) for split, n in splits.items() if n > 0}
    total = sum(len(h["plan_ids"]) for h in homes.values()) * len(tours)
    rows = []
    with io.atomic_dir(out_dir) as tmp, tqdm(total=total, desc="observe", unit="home") as bar:
        for split, split_homes in homes.items():
            for tour_name, tour in tours.items():
                for h in range(len(split_homes["plan_ids"])):
                    for seed in cfg["seeds"]:
                        rng = np.random.default_rng(observation_seed(seed, h, split, tour_name))
                        obs = synthesise(split_homes["occupancy"][h], split_homes["labels"][h], split_homes["rooms"][h],
                                         classes, rng, int(cfg["n_steps"]), features, words, tour=tour)
                        name = f"{split}_{tour_name}_home{h:03d}_seed{int(seed)}.npz"
                        _write_run(tmp / name, obs)
                        local = json.dumps({str(k): v for k, v in sorted(obs.local_names.items())}, sort_keys=True)
                        rows.append([name, split, tour_name, h, str(split_homes["plan_ids"][h]), int(seed), len(obs),
                                     int(np.floor(fraction * len(obs))), local])
                    bar.update()
        io.write_csv(tmp / "runs.csv", RUN_COLUMNS, rows)
        io.write_json(tmp / "place_words.json", {"classes": classes, "place_words": words.place_words})
    return pd.DataFrame(rows, columns=RUN_COLUMNS)


def load_observations(obs_dir: Path, row: Mapping[str, Any], grid_size: int, part: str) -> Observations:
    """The observations of one run (a ``runs.csv`` row) and ``part`` (:data:`PARTS`)."""

    with np.load(Path(obs_dir) / row["file"], allow_pickle=False) as z:
        obs = Observations(z["cells"], z["features"].astype(np.float64), [str(w) for w in z["words"]],
                           z["true_class"], grid_size, view_class=z["view_class"], word_class=z["word_class"])
    if part == "half":
        obs = obs.select(np.arange(int(row["half"])))
    elif part != "all":
        raise ValueError(f"unknown part '{part}' of a run (expected one of {PARTS})")
    return obs
