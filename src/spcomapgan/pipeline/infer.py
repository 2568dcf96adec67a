"""Stage `infer`: every semantic-mapping method on every test observation run (docs/method.md#semantic-mapping-table).

``data/semantic_maps/<method>.npz``: for the R runs (the ``split == test`` rows of ``runs.csv``
x parts ``all``/``half``, in that order): ``pred_labels`` (R, G, G) int16, ``pred_names``
(R, G, G) str, ``entropy`` (R, G, G) float32 (the sampler's ``entropy_``; NaN for samplers
without one: ``has_entropy``), ``observed`` (R, G, G) bool (the cells with at least one
observation in that run and part), ``home`` (R,) int (test-split index), ``seed`` (R,) int,
``tour`` (R,) str and ``condition`` (R,) str, the observation condition key
(:func:`spcomapgan.pipeline.observe.observation_condition`: ``all``, ``half``, ``detour_all``, ...).

Each method's sampler comes from :mod:`spcomapgan.concepts.registry`, built from its
``infer.<method>`` section; a section with ``tuned: true`` first gets the hyperparameters the
``tune`` stage chose on the validation homes (``data/tuned/best.json``, ``{method: {param:
value}}``) merged over it (:func:`resolve_tuned`). :func:`fit_run` (one method on one run and
part) and :func:`run_seed` (its sampler seed) are shared with the ``tune`` stage.

``infer.n_jobs`` worker processes (:func:`spcomapgan.core.parallel.run_tasks`; ``-1`` every core,
``1`` none) fit the runs, one test run (both parts, every method) per task, each worker loading
the generators and the homes once; the results are put together in run order, so the npz files
are byte-identical for any ``n_jobs``.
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
from spcomapgan.completion.networks import ArrayGenerator, inference_copy
from spcomapgan.concepts.base import ConceptSampler
from spcomapgan.concepts.registry import build_sampler
from spcomapgan.core import io
from spcomapgan.core.checks import single_thread_blas
from spcomapgan.core.parallel import resolve_n_jobs, run_tasks
from spcomapgan.observe.counts import aggregate_observations
from spcomapgan.observe.observations import Observations
from spcomapgan.pipeline.observe import PARTS, load_observations, observation_condition
from spcomapgan.raster.shards import load_classes, load_split

log = logging.getLogger(__name__)


def load_generators(cfg: Mapping[str, Any], models_dir: Path, class_names: list[str], grid_size: int) -> dict:
    """Every generator the configured methods name, loaded (and checked) once, as
    :func:`~spcomapgan.completion.networks.inference_copy` (the same outputs, faster forwards) in an
    :class:`~spcomapgan.completion.networks.ArrayGenerator` (the samplers' generator protocol)."""
    names = sorted({cfg[m]["generator"] for m in cfg["methods"] if cfg[m].get("generator")})
    return {n: ArrayGenerator(inference_copy(load_generator(Path(models_dir) / n / "generator.pt",
                                                            expected_grid_size=grid_size,
                                                            expected_classes=class_names)[0])) for n in names}


def method_outputs(model: ConceptSampler, place_words: list[list[str]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One fitted sampler's rows of the npz: ``labels_`` (G, G) int16, the predicted place names
    (G, G) str and ``entropy_`` (G, G) float32 (NaN when the sampler has none)."""
    names = np.asarray(model.predicted_place_names(place_words), dtype=str)
    if model.has_entropy:
        ent = model.entropy_.astype(np.float32)
    else:
        ent = np.full(model.labels_.shape, np.nan, np.float32)
    return np.asarray(model.labels_, dtype=np.int16), names, ent


def resolve_tuned(cfg: Mapping[str, Any], tuned_path: str | Path = "data/tuned/best.json") -> dict[str, Any]:
    """``cfg`` (the ``infer`` section) with every ``tuned: true`` method section's hyperparameters
    replaced by the tune stage's choice in ``tuned_path`` (``{method: {param: value}}``) and the
    ``tuned`` key dropped from every method section. ``tuned_path`` is read only when a method is
    tuned; a missing file or entry is a ``ValueError`` naming the method and the file."""
    out = dict(cfg)
    tuned = [m for m in cfg["methods"] if bool(cfg[m].get("tuned", False))]
    best: dict[str, Any] = {}
    if tuned:
        path = Path(tuned_path)
        if not path.is_file():
            raise ValueError(f"infer.{tuned[0]}: tuned: true, but {path} does not exist (run the tune stage)")
        best = json.loads(path.read_text())
    for m in cfg["methods"]:
        section = dict(cfg[m])
        if section.pop("tuned", False):
            if not isinstance(best.get(m), Mapping):
                raise ValueError(f"infer.{m}: tuned: true, but {tuned_path} has no entry '{m}' "
                                 f"(it has {sorted(best)}): rerun the tune stage with '{m}' in tune.methods")
            section.update(best[m])
        out[m] = section
    return out


def run_seed(seed: int, home: int, condition_index: int) -> int:
    """The sampler seed of a run: ``SeedSequence([seed, home, condition_index]).generate_state(1)[0]``
    with ``condition_index`` the part's index in :data:`~spcomapgan.pipeline.observe.PARTS`
    (0 ``all``, 1 ``half``), the same for every tour and split (docs/method.md#seeds)."""
    return int(np.random.SeedSequence([int(seed), int(home), int(condition_index)]).generate_state(1)[0])


def run_counts(obs: Observations, infer_cfg: Mapping[str, Any]) -> tuple:
    """``(F, S, observed, vocabulary)`` of one run part (``count_scale``, ``tfidf`` of ``infer_cfg``):
    aggregated once and shared by every method (and grid point) fitted on it."""
    return aggregate_observations(obs, scale=float(infer_cfg["count_scale"]), tfidf=bool(infer_cfg["tfidf"]))


def fit_run(method: str, infer_cfg: Mapping[str, Any], generators: Mapping[str, Any], classes: list[str],
            place_words: list[list[str]], occupancy: np.ndarray, counts: tuple, seed: int) -> ConceptSampler:
    """The sampler of ``method`` built from its section ``infer_cfg[method]`` and fitted on one run.

    ``infer_cfg``: the ``infer`` section (``count_scale``, ``tfidf`` and the method's section,
    already through :func:`resolve_tuned`: a section still saying ``tuned: true`` is a
    ``ValueError``); ``generators``: :func:`load_generators`; ``place_words``: one word list per
    class; ``occupancy``: the home's ``(G, G)`` grid; ``counts``: :func:`run_counts` of the
    run's observations (one part, :func:`~spcomapgan.pipeline.observe.load_observations`); ``seed``: the
    sampler's ``random_state`` (:func:`run_seed`).
    """
    section = dict(infer_cfg[method])
    if section.pop("tuned", False):
        raise ValueError(f"infer.{method}: tuned: true; merge the tune stage's choice first (resolve_tuned)")
    F, S, observed, vocab = counts
    model = build_sampler(method, {method: section}, generators, classes, place_words, seed)
    with single_thread_blas():
        model.fit(occupancy, F, S, observed, vocabulary=vocab)
    return model


def _infer_context(cfg: Mapping[str, Any], obs_dir: Path, raster_dir: str | Path, models_dir: Path) -> dict[str, Any]:
    """What fitting a test run needs (``cfg``: the ``infer`` section through :func:`resolve_tuned`),
    loaded once per process: the stage's own, and each worker's on its first run."""
    classes = load_classes(raster_dir)
    homes = load_split(raster_dir, "test")
    words_meta = json.loads((obs_dir / "place_words.json").read_text())
    if words_meta["classes"] != classes:
        raise ValueError(f"{obs_dir}/place_words.json was written for classes {words_meta['classes']}, "
                         f"not {classes}: rerun the observe stage")
    G = homes["occupancy"].shape[-1]
    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    return {"cfg": cfg, "obs_dir": obs_dir, "classes": classes, "occupancy": homes["occupancy"], "G": G,
            "place_words": [[w] for w in words_meta["place_words"]],
            "generators": load_generators(cfg, models_dir, classes, G)}


def _infer_run(ctx: Mapping[str, Any], row: Mapping[str, Any]) -> list[tuple]:
    """Every method on one test run (a ``runs.csv`` record), per part of :data:`PARTS`:
    ``(observed mask, (home, seed, tour, condition), {method: ((labels, names, entropy), seconds)})``."""
    cfg, G, place_words = ctx["cfg"], ctx["G"], ctx["place_words"]
    home, seed, tour = int(row["home"]), int(row["seed"]), str(row["tour"])
    occ = ctx["occupancy"][home]
    out = []
    with single_thread_blas():  # in the stage's process and in a worker alike
        for k, part in enumerate(PARTS):
            obs = load_observations(ctx["obs_dir"], row, G, part)
            counts = run_counts(obs, cfg)
            sampler_seed = run_seed(seed, home, k)
            fits = {}
            for method in cfg["methods"]:
                t0 = time.perf_counter()
                model = fit_run(method, cfg, ctx["generators"], ctx["classes"], place_words, occ, counts, sampler_seed)
                fits[method] = (method_outputs(model, place_words), time.perf_counter() - t0)
            out.append((obs.observed_mask, (home, seed, tour, observation_condition(tour, part)), fits))
    return out


def run_infer(cfg: Mapping[str, Any], obs_dir: str | Path = "data/observations", raster_dir: str | Path = "data/raster",
              models_dir: str | Path = "data/models", out_dir: str | Path = "data/semantic_maps",
              tuned_path: str | Path = "data/tuned/best.json") -> dict[str, float]:
    """Every method on every test run x part; returns seconds per run per method (summed over the
    processes that fitted them). ``cfg['n_jobs']`` (default 1; :func:`spcomapgan.core.parallel.resolve_n_jobs`)
    worker processes fit the runs, one run (both parts, every method) per task; the outputs do not depend on it."""
    obs_dir, models_dir = Path(obs_dir), Path(models_dir)
    n_jobs = resolve_n_jobs(cfg.get("n_jobs", 1), "infer.n_jobs")
    cfg = resolve_tuned(cfg, tuned_path)
    runs = pd.read_csv(obs_dir / "runs.csv")
    runs = runs[runs["split"] == "test"].to_dict("records")
    build_args = (cfg, obs_dir, raster_dir, models_dir)
    ctx = _infer_context(*build_args)  # here too: its errors come before any worker starts
    methods = list(cfg["methods"])
    results: dict[str, dict[str, list]] = {m: {"pred": [], "names": [], "ent": []} for m in methods}
    seconds = dict.fromkeys(methods, 0.0)
    meta, observed_maps = [], []
    with tqdm(total=len(runs), desc="infer", unit="run") as bar:
        done = run_tasks(_infer_run, runs, n_jobs, _infer_context, build_args, ctx, on_result=lambda _: bar.update())
    for parts in done:
        for observed, run_meta, fits in parts:
            observed_maps.append(observed)
            meta.append(run_meta)
            for method in methods:
                (labels, names, ent), secs = fits[method]
                seconds[method] += secs
                results[method]["pred"].append(labels)
                results[method]["names"].append(names)
                results[method]["ent"].append(ent)
    if not meta:
        raise ValueError(f"{obs_dir}/runs.csv has no test-split run: rerun the observe stage with observe.splits.test > 0")
    timings = {m: seconds[m] / len(meta) for m in methods}
    with io.atomic_dir(out_dir) as tmp:
        for method in methods:
            r = results[method]
            io.write_npz(tmp / f"{method}.npz", {
                "pred_labels": np.stack(r["pred"]), "pred_names": np.stack(r["names"]), "entropy": np.stack(r["ent"]),
                "observed": np.stack(observed_maps),
                "home": np.array([m[0] for m in meta]), "seed": np.array([m[1] for m in meta]),
                "tour": np.array([m[2] for m in meta], dtype=str), "condition": np.array([m[3] for m in meta], dtype=str),
            })
            log.info("infer %s: %.2f s per run", method, timings[method])
    return timings
