"""The choice of ``session.name_gate_m`` for tours (not run by CI; benchmarks/LOG.md).

    python benchmarks/session_gate_sweep.py [--raster data/raster]
        [--checkpoint data/models/sngan_path/generator.pt] [--sessions ../shared/data/spcomapping_sigverse]
        [--gates 0 0.3 0.45 0.6 0.75 1.0] [--seeds 0 1 ... 9] [-o session.validation.view=along ...]

A position asked within ``name_gate_m`` metres of a place name said in the session is answered
with that name (:meth:`~spcomapgan.sessions.semantic_map.SemanticMap.gated_shares`). For every
gate and SpCoMapGAN / SpCoMapGAN + MRF with the session settings (``session.method_overrides``),
this prints

- the procedural validation of ``benchmarks/session_validation.py`` (``session.validation``: 10
  homes x 3 tours, leave one trial out, cells as positions; ``score`` the mean of the accuracy and
  the far accuracy): the gate applied to each held-out utterance's cell from the training
  utterances of a place word; and, beyond the gate, the map's accuracy against the nearest
  utterance's (and how many utterances lie there);
- the leave-one-trial-out accuracy on the shared SIGVerse recordings
  (:mod:`spcomapgan.sessions.realspace`; every seed of ``--seeds``), through map-session's mapping
  and its gate at positions, each answer one of ``session.eval_place_names`` as there.

Both are validation data (the held-back recordings score the choice); the gate chosen has the best
mean of the two SpCoMapGAN figures. Skips with a message when the recordings are absent. ``-o``
overrides the configuration (Hydra syntax), e.g. the tours' ``session.validation.view`` or
``session.validation.conventions`` (:mod:`spcomapgan.sessions.validation`).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import warnings
from pathlib import Path

import numpy as np
import torch
from scipy.spatial import cKDTree

from spcomapgan.pipeline.compose import compose
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.mapping import build_semantic_map, class_place_words, session_infer_config
from spcomapgan.sessions.realspace import _norm, named_checkpoints, place_utterances
from spcomapgan.sessions.session import read_session
from spcomapgan.sessions.validation import _said, _xy, sampler_runner, synthesise_homes, trial_folds

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("spcomapgan", "spcomapgan_mrf")


def procedural(homes, method, section, generator, classes, place_words, scfg, far_m, gates):
    """``{gate: (score, map beyond the gate, nearest utterance beyond it, utterances beyond it)}`` on the
    procedural tours (module docstring)."""
    words = {w.lower() for ws in place_words for w in ws}
    run = sampler_runner(method, section, generator, classes, place_words)
    truth, pred, near, dist, far = [], [], [], [], []
    for fold in trial_folds(homes, scfg["eval_place_names"], far_m):
        G, m = fold.home.occupancy.shape[0], fold.home.metres_per_cell
        pc, pw = _said(fold.train, words)  # the training utterances of a place word
        d, i = (cKDTree(_xy(pc, G) * m).query(_xy(fold.cells, G) * m) if pc.size
                else (np.full(fold.cells.size, np.inf), np.zeros(fold.cells.size, int)))
        truth += list(fold.truth)
        pred += list(fold.predicted(run, float(scfg["count_scale"])))
        near += list(pw[i]) if pc.size else [""] * fold.cells.size
        dist += list(d)
        far += list(fold.far)
    truth, pred, near = (np.asarray(a, dtype=object) for a in (truth, pred, near))
    dist, far = np.asarray(dist, dtype=np.float64), np.asarray(far, dtype=bool)
    out = {}
    for gate in gates:
        ok = np.where(dist <= gate, near, pred) == truth
        beyond = dist > gate
        out[gate] = ((ok.mean() + ok[far].mean()) / 2, (pred == truth)[beyond].mean() if beyond.any() else np.nan,
                     (near == truth)[beyond].mean() if beyond.any() else np.nan, int(beyond.sum()))
    return out


def recordings(data, method, generator, classes, infer_cfg, scfg, seeds, gates):
    """``{gate: accuracy}`` leave one trial out on the recorded homes (module docstring)."""
    names = list(scfg["eval_place_names"])
    correct, n = {g: 0 for g in gates}, 0
    cfg = {**dict(scfg), "name_gate_m": max(max(gates), 1e-6)}  # the hearings are kept; each gate reads them
    for home in ("room1dk5", "room1ldk4"):
        session, occ = read_session(data / home), read_map(data / "map" / f"{home}.yaml")
        for held in session.trials:
            train = session.select_trials([t for t in session.trials if t != held])
            xy, truth = place_utterances(session, names, [held])
            n += len(truth) * len(seeds)
            for seed in seeds:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    smap = build_semantic_map(train, occ, generator, classes, method, infer_cfg, cfg, seed)
                for gate in gates:
                    gated = dataclasses.replace(smap, name_gate_m=float(gate),
                                                name_gates_m=np.full(len(smap.name_gates_m), float(gate)))
                    correct[gate] += int((_norm(gated.place_names_at(xy, among=names)) == truth).sum())
    return {g: correct[g] / n for g in gates}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--raster", type=Path, default=ROOT / "data" / "raster")
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--sessions", type=Path, default=ROOT.parent / "shared" / "data" / "spcomapping_sigverse")
    p.add_argument("--gates", type=float, nargs="+", default=[0.0, 0.3, 0.45, 0.6, 0.75, 1.0])
    p.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    p.add_argument("-o", "--override", action="append", default=[], metavar="KEY=VALUE",
                   help="a configuration override (Hydra syntax), e.g. session.validation.view=along")
    args = p.parse_args(argv)
    if not args.sessions.is_dir():
        print(f"skipped: the SIGVerse recordings are not at {args.sessions} (pass --sessions)")
        return 0
    torch.set_num_threads(1)
    cfg = compose(ROOT / "conf", args.override)
    scfg = {**dict(cfg["session"]), "name_gate_m": None}
    infer_cfg = session_infer_config(cfg["infer"], scfg)
    vcfg = dict(scfg["validation"])
    generator, classes, _ = named_checkpoints([f"gen={args.checkpoint}"])["gen"]
    place_words = class_place_words(classes, scfg.get("aliases"))
    homes = synthesise_homes(args.raster, vcfg, classes, base_dir=ROOT)
    print("| method | gate (m) | procedural score | beyond the gate: map / nearest utterance (n) "
          "| SIGVerse leave-one-trial-out | mean |\n|---|---:|---:|---:|---:|---:|")
    for method in METHODS:
        proc = procedural(homes, method, infer_cfg[method], generator, classes, place_words, scfg,
                          float(vcfg["far_m"]), args.gates)
        real = recordings(args.sessions, method, generator, classes, cfg["infer"], scfg, args.seeds, args.gates)
        for gate in args.gates:
            score, map_beyond, near_beyond, n_beyond = proc[gate]
            print(f"| {method} | {gate:g} | {score:.3f} | {map_beyond:.3f} / {near_beyond:.3f} ({n_beyond}) "
                  f"| {real[gate]:.3f} | {(score + real[gate]) / 2:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
