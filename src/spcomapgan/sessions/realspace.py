"""Real-space evaluation of a recorded session without a ground-truth room map.

Leave one trial out: every method learns from the other trials of a home, then predicts
the place name at each position where the held-out trial's person said a place name
(``session.eval_place_names``: kitchen living bedroom entrance toilet washroom shower);
the score is the fraction of those utterances whose word the map predicts there, over all
of them and over the *far* ones: at least ``far_m`` (0.5 m) from every utterance of the
training trials, where an answer has to come from the map's completion.

Baselines a semantic map must beat (they need no model):

- ``nearest utterance``: the place name of the Euclidean-nearest place-name utterance of
  the training trials;
- ``nearest utterance (wall-aware)`` **[beyond the issue]**: the same with geodesic
  distance through the map's free pixels (4-connected; unreachable targets fall back to
  Euclidean).

A method's answer at a position is which of ``session.eval_place_names`` its map gives there,
the names the baselines choose among too
(:meth:`~spcomapgan.sessions.semantic_map.SemanticMap.place_names_at` with ``among``: the
position's pixel, or the nearest labelled one; within the naming gate, the nearest hearing of
those names, ties broken by the cell, then by the map's seed).
"""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd
from scipy import ndimage
from scipy.spatial import cKDTree
from tqdm import tqdm

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.networks import ArrayGenerator
from spcomapgan.core.geodesic import geodesic_seeds
from spcomapgan.core.grid import FREE
from spcomapgan.evaluation.tables import best_mean, mean_std_cell
from spcomapgan.sessions.mapping import build_semantic_map

log = logging.getLogger(__name__)

BASELINE_EUCLIDEAN = "nearest utterance"
BASELINE_GEODESIC = "nearest utterance (wall-aware)"


def _norm(words: Sequence[str]) -> np.ndarray:
    return np.asarray([str(w).strip().lower() for w in words], dtype=object)


def place_utterances(session, place_names: Sequence[str], trials: Sequence[int] | None = None):
    """``(xy (n, 2), words (n,))`` of the utterances that are a place name (whole utterance,
    case-insensitive), optionally only those of ``trials``."""
    names = set(_norm(place_names))
    words = _norm(session.utterances)
    keep = np.array([w in names for w in words], dtype=bool)
    if trials is not None:
        keep &= np.isin(session.word_trial, np.asarray(list(trials)))
    return session.word_xy[keep], words[keep]


def nearest_utterance(train_xy: np.ndarray, train_words: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """The word of the Euclidean-nearest training utterance for each position."""
    if len(train_xy) == 0:
        return np.full(len(xy), "", dtype=object)
    _, idx = cKDTree(train_xy).query(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
    return np.asarray(train_words, dtype=object)[idx]


def nearest_utterance_geodesic(occ_map, train_xy: np.ndarray, train_words: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """The word of the geodesically nearest training utterance (through free map pixels)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(train_xy) == 0:
        return np.full(len(xy), "", dtype=object)
    free = occ_map.occupancy == FREE
    _, (ni, nj) = ndimage.distance_transform_edt(~free, return_indices=True)

    def on_free(p):
        r, c = occ_map.world_to_pixel(p)
        r, c = np.clip(r, 0, free.shape[0] - 1), np.clip(c, 0, free.shape[1] - 1)
        return ni[r, c], nj[r, c]

    vocab, code = np.unique(np.asarray(train_words, dtype=str), return_inverse=True)
    seeds = np.full(free.shape, -1, dtype=np.int16)
    sr, sc = on_free(np.asarray(train_xy, dtype=np.float64))
    order = np.argsort(code, kind="stable")[::-1]  # the lowest code wins a shared pixel
    seeds[sr[order], sc[order]] = code[order]
    _, lab = geodesic_seeds(free, seeds)
    tr, tc = on_free(xy)
    got = lab[tr, tc]
    out = np.where(got >= 0, vocab[np.maximum(got, 0)].astype(object), None)
    miss = got < 0
    if miss.any():
        out[miss] = nearest_utterance(train_xy, train_words, xy[miss])
    return out.astype(object)


@dataclass(frozen=True)
class MethodSpec:
    """One row of the table, printed as ``label``: ``method`` (a sampler of
    :data:`~spcomapgan.concepts.registry.SAMPLERS`, run as in ``map-session``) with the generator
    ``checkpoint`` (its name in ``generators``)."""

    label: str
    method: str
    checkpoint: str


def far_from(train_xy: np.ndarray, xy: np.ndarray, far_m: float) -> np.ndarray:
    """``(n,)`` bool: positions ``xy`` at least ``far_m`` from every point of ``train_xy`` (same units)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(train_xy) == 0:
        return np.ones(len(xy), dtype=bool)
    d, _ = cKDTree(np.asarray(train_xy, dtype=np.float64).reshape(-1, 2)).query(xy)
    return d >= float(far_m)


def far_from_training(train, xy: np.ndarray, far_m: float) -> np.ndarray:
    """``(n,)`` bool: positions ``xy`` at least ``far_m`` metres from every utterance of ``train``."""
    return far_from(train.word_xy, xy, far_m)


def named_checkpoints(items: Sequence[str]) -> dict[str, tuple[Any, list[str], Path]]:
    """``NAME=PATH`` items (the benchmarks' ``--checkpoint``) -> ``{name: (generator, class names, path)}``
    in order; ``ValueError`` for an item without ``=PATH``."""
    out = {}
    for item in items:
        name, _, path = str(item).partition("=")
        if not path:
            raise ValueError(f"--checkpoint {item}: expected NAME=PATH")
        generator, meta = load_generator(path)
        out[name] = (ArrayGenerator(generator), list(meta["class_names"]), Path(path))
    return out


def leave_one_trial_out(session, occ_map, generators: Mapping[str, tuple[Any, list[str]]],
                        specs: Sequence[MethodSpec], infer_cfg: Mapping[str, Any],
                        session_cfg: Mapping[str, Any], seeds: Sequence[int], home: str = "",
                        progress: bool = True, far_m: float = 0.5) -> pd.DataFrame:
    """Per (held-out trial, method, seed): ``n`` scored utterances, ``correct``, ``accuracy``,
    ``n_far`` / ``correct_far`` for those :func:`far_from_training`, and ``hits``: one character
    per scored utterance, in the held-out trial's order, ``1`` where the answer was right (what
    :func:`paired_difference` resamples).

    ``generators``: checkpoint name -> ``(generator, class names)``. Baselines are
    deterministic and get one row per held-out trial (seed ``-1``). Each map is built from
    ``session.select_trials(rest)`` alone: nothing of the held-out trial but the scored
    positions and words reaches this function's scoring, and none of it reaches a fit.
    """
    place_names = list(session_cfg["eval_place_names"])
    trials = session.trials
    if len(trials) < 2:
        raise ValueError(f"{session.source}: leave-one-trial-out needs >= 2 trials, got {trials}")
    rows = []
    total = len(trials) * (2 + len(specs) * len(seeds))
    with tqdm(total=total, desc=f"realspace {home}", unit="run", disable=not progress) as bar:
        for held in trials:
            rest = [t for t in trials if t != held]
            train = session.select_trials(rest)
            xy, truth = place_utterances(session, place_names, [held])
            if len(xy) == 0:
                warnings.warn(f"{session.source}: trial {held} has no place-name utterance; skipped", stacklevel=2)
                bar.update(2 + len(specs) * len(seeds))
                continue
            txy, twords = place_utterances(train, place_names)
            far = far_from_training(train, xy, far_m)

            def add(label, seed, pred):
                ok = _norm(pred) == truth
                rows.append({"home": home, "held_out": int(held), "method": label, "seed": int(seed),
                             "n": int(len(truth)), "correct": int(ok.sum()), "accuracy": float(ok.mean()),
                             "n_far": int(far.sum()), "correct_far": int(ok[far].sum()),
                             "hits": "".join("1" if o else "0" for o in ok)})

            add(BASELINE_EUCLIDEAN, -1, nearest_utterance(txy, twords, xy))
            bar.update(1)
            add(BASELINE_GEODESIC, -1, nearest_utterance_geodesic(occ_map, txy, twords, xy))
            bar.update(1)
            for spec in specs:
                gen, classes = generators[spec.checkpoint]
                for seed in seeds:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")  # dropped-observation counts are in the meta
                        smap = build_semantic_map(train, occ_map, gen, classes, spec.method, infer_cfg,
                                                  session_cfg, int(seed))
                    add(spec.label, seed, smap.place_names_at(xy, among=place_names))
                    bar.update(1)
    return pd.DataFrame(rows)


def paired_difference(per_run: pd.DataFrame, method: str, baseline: str = BASELINE_EUCLIDEAN,
                      n_boot: int = 2000, level: float = 0.95, seed: int = 0) -> tuple[float, float, float]:
    """``(difference, low, high)``: ``method``'s accuracy minus ``baseline``'s over the same
    utterances (:func:`summarise`'s accuracy, mean over seeds) and its ``level`` bootstrap interval
    over the utterances (``n_boot`` resamples with replacement, the seed ``seed``). Utterances of
    one home and trial are not independent, so the interval is narrower than one over homes would
    be; with two homes there is none to draw."""
    folds = per_run.drop_duplicates(["home", "held_out"])[["home", "held_out"]].sort_values(["home", "held_out"])

    def hits(label: str) -> np.ndarray:  # (seeds, utterances): the folds one after another
        rows = per_run[per_run["method"] == label]
        if rows.empty:
            raise ValueError(f"paired_difference: no rows of {label!r}")
        seeds = sorted(rows["seed"].unique())
        by = {(r.home, r.held_out, r.seed): r.hits for r in rows.itertuples(index=False)}
        return np.array([[c == "1" for f in folds.itertuples(index=False) for c in by[(f.home, f.held_out, s)]]
                         for s in seeds], dtype=np.float64)

    d = hits(method).mean(axis=0) - hits(baseline).mean(axis=0)
    rng = np.random.default_rng(seed)
    boot = d[rng.integers(0, d.size, size=(int(n_boot), d.size))].mean(axis=1)
    lo, hi = np.quantile(boot, [(1 - level) / 2, (1 + level) / 2])
    return float(d.mean()), float(lo), float(hi)


def summarise(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per method: utterance-weighted accuracy over every home and held-out trial (all scored
    utterances, and the far ones), the mean and standard deviation over seeds, the accuracy
    per home, and, where ``per_run`` has its ``hits`` and the Euclidean baseline's rows, the
    difference from that baseline with its 95 % interval (:func:`paired_difference`;
    ``vs_nearest``, ``vs_nearest_lo``, ``vs_nearest_hi``; NaN on the baseline's own row)."""
    out = []
    for method, g in per_run.groupby("method", sort=False):
        by_seed = g.groupby("seed")[["correct", "n", "correct_far", "n_far"]].sum()
        acc = by_seed["correct"] / by_seed["n"]
        acc_far = by_seed["correct_far"] / by_seed["n_far"].where(by_seed["n_far"] > 0)
        row = {"method": method, "accuracy": float(acc.mean()),
               "sd_over_seeds": float(acc.std(ddof=0)) if len(acc) > 1 else 0.0,
               "accuracy_far": float(acc_far.mean()),
               "seeds": int(len(acc)), "utterances": int(by_seed["n"].iloc[0]),
               "utterances_far": int(by_seed["n_far"].iloc[0])}
        for home, h in g.groupby("home", sort=True):
            hs = h.groupby("seed")[["correct", "n"]].sum()
            row[f"acc_{home}"] = float((hs["correct"] / hs["n"]).mean())
        if "hits" in per_run.columns and (per_run["method"] == BASELINE_EUCLIDEAN).any():
            diff = (np.nan,) * 3 if method == BASELINE_EUCLIDEAN else paired_difference(per_run, method)
            row.update(zip(("vs_nearest", "vs_nearest_lo", "vs_nearest_hi"), diff))
        out.append(row)
    return pd.DataFrame(out)


def markdown_table(summary: pd.DataFrame, far_m: float = 0.5) -> str:
    homes = [c[4:] for c in summary.columns if c.startswith("acc_")]
    paired = "vs_nearest" in summary.columns
    head = (f"| method | accuracy | sd over seeds | far (>= {far_m:g} m) | " + " | ".join(homes)
            + (" | − nearest utterance (95 % interval) |" if paired else " |"))
    sep = "|---|---:|---:|---:|" + "---:|" * len(homes) + ("---:|" if paired else "")
    best, best_far = best_mean(summary["accuracy"]), best_mean(summary["accuracy_far"])
    lines = [head, sep]
    for r in summary.itertuples(index=False):
        d = r._asdict()
        sd = "—" if d["seeds"] <= 1 else f"{d['sd_over_seeds']:.3f}"
        vs = ("" if not paired else " | —" if np.isnan(d["vs_nearest"])
              else f" | {d['vs_nearest']:+.3f} [{d['vs_nearest_lo']:+.3f}, {d['vs_nearest_hi']:+.3f}]")
        acc, far = mean_std_cell(d["accuracy"], None, best), mean_std_cell(d["accuracy_far"], None, best_far)
        lines.append(f"| {d['method']} | {acc} | {sd} | {far} | "
                     + " | ".join(f"{d['acc_' + h]:.3f}" for h in homes) + vs + " |")
    return "\n".join(lines) + "\n"


def headline_metrics(summary: pd.DataFrame) -> dict[str, float]:
    """``headline.json`` of the real-space table (a DVC metric): ``<method>/accuracy`` per row,
    rounded to 4 decimals. The far accuracy stays in ``realspace.csv`` (too few utterances to
    compare across experiments)."""
    return {f"{r.method}/accuracy": round(float(r.accuracy), 4) for r in summary.itertuples(index=False)}
