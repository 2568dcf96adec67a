"""Taught homes: teach a few positions, ask the room name at all the others (not run by CI).

    python benchmarks/taught_homes.py [--data ../shared/data/spcotmhp_3ldk] [--homes 3LDK_01 ...]
        [--checkpoint data/models/sngan_path/generator.pt] [--aliases conf/session/aliases/ja.yaml]
        [--teaching random:0.05 random:0.1 random:0.25 first:0.5] [--seeds 0 1 2 3 4]
        [--out reports/taught_homes] [--generator homes_r2v=homes_r2v_sngan_path.pt ...]
        [--arrangement-homes ../shared/data/spcotmhp_3ldk] [-o session/arrangement=none ...]

For every home, teaching protocol and seed (:mod:`spcomapgan.sessions.taught_eval`): the map of
each method is built from the taught positions alone and asked the room name at every other
position within 0.5 m of the free space; the baselines answer with the name taught at the
nearest taught position (Euclidean and wall-aware). Rows:

- ``SpCoMapGAN (taught homes, dictionary)``: map-session on a taught home (its folder, or a
  teaching in another format: ``session.profile`` ``auto`` takes the taught profile), with the
  taught-homes settings (``session.taught_homes``: cell naming, chosen on the validation homes)
  and the room-type dictionary (the ``--aliases`` file's words; names a class nobody named);
- ``SpCoMapGAN (taught homes)``: the same without the dictionary (it can say only what it heard);
- ``SpCoMapGAN (taught homes, dictionary, no arrangement prior)``: an ablation,
  ``name_arrangement_weight`` 0 (docs/method.md#arrangement-prior; without the prior, also one gate
  for every name);
- ``SpCoMapGAN (taught homes, dictionary, one gate for every name)``: an ablation,
  ``name_gate_same`` 0 (the prior, but ``session.name_gate_m`` for every name);
- ``SpCoMapGAN (taught homes, dictionary, no per-cell prior)``: an ablation, ``name_prior`` 0: far
  from every teaching only the home's class shares and the exclusion name a cell, not where the
  completed map puts each class (what the generator's placement adds);
- ``SpCoMapGAN (taught homes, dictionary, <NAME> generator)``: the main row with another generator
  (``--generator NAME=CKPT``, repeatable; e.g. the HOME'S one, docs/experiments.md#the-homes-experiment),
  the same settings;
- ``SpCoMapGAN (session profile)``, ``SpCoMapGAN + MRF``, ``SpCoMapping``, ``SpCoA``: each
  method as map-session runs a tour (``--profile session``: ``session.method_overrides``, chosen on
  procedural tours), without a dictionary;
- the two nearest-taught-position baselines (no dictionary: they cannot use one), and a baseline
  with the dictionary and the training plans but no map (``PriorBaseline``): the nearest taught
  position within the taught settings' gate, else the dictionary's word of the class the training
  plans cover most (``--raster-stats``: the rasterise stage's class shares of the train split);
  and the same with the arrangement prior instead of that word beyond the gate (no map; its
  weight, smoothing and gate per name chosen on the shared homes by
  ``benchmarks/taught_naming_sweep.py``).

The arrangement prior (``session.arrangement``) is fitted on taught homes; a home it was fitted on
is scored with a prior refitted on its other homes (``--arrangement-homes``, the shared ones), so
no home is scored with a prior that saw it.

Columns: accuracy over the questions, at positions in taught places and in never-taught places,
the taught positions reproduced, seconds per map. Writes ``<out>/table.md``, ``summary.csv``,
``per_home.csv``, ``per_run.csv`` and ``headline.json``. Skips with a message when the data set
is absent. The settings were chosen on the shared homes (3LDK_01-04) and the procedural
validation homes: a table of the shared homes is a validation table, not a test.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
import torch
import yaml

from spcomapgan.commands.fit_arrangement import fit_arrangement
from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.core import io
from spcomapgan.evaluation.tables import best_mean, mean_std_cell
from spcomapgan.pipeline.compose import compose
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.realspace import named_checkpoints
from spcomapgan.sessions.mapping import class_place_words
from spcomapgan.sessions.taught_eval import PriorBaseline, TaughtSpec, evaluate_home, summarise_taught
from spcomapgan.sessions.taught_homes import is_taught_home, read_taught_home, taught_settings

ROOT = Path(__file__).resolve().parents[1]
TEACHING = ["random:0.05", "random:0.1", "random:0.25", "first:0.5"]
BASELINE_ARRANGEMENT = (0.5, 5.0, 0.1)
"""The no-map arrangement baseline's (weight, smoothing per home, gate per name), its best mean
accuracy over ``taught_naming_sweep.BASELINE_GRID`` on the shared homes (benchmarks/LOG.md)."""


def specs(session_cfg: dict, other_generators: Sequence[str] = ()) -> list[TaughtSpec]:
    """The method rows (module docstring) over the composed ``session`` section; one more main row
    for each name of ``other_generators`` (a key of the benchmark's generators)."""
    return [
        TaughtSpec("SpCoMapGAN (taught homes, dictionary)", "spcomapgan", "gen", taught_settings(session_cfg), True),
        *[TaughtSpec(f"SpCoMapGAN (taught homes, dictionary, {name} generator)", "spcomapgan", name,
                     taught_settings(session_cfg), True) for name in other_generators],
        TaughtSpec("SpCoMapGAN (taught homes)", "spcomapgan", "gen",
                   taught_settings(session_cfg, {"dictionary": False}), False),
        TaughtSpec("SpCoMapGAN (taught homes, dictionary, no arrangement prior)", "spcomapgan", "gen",
                   taught_settings(session_cfg, {"method_overrides": {"spcomapgan": {"name_arrangement_weight": 0.0}}}),
                   True),
        TaughtSpec("SpCoMapGAN (taught homes, dictionary, one gate for every name)", "spcomapgan", "gen",
                   taught_settings(session_cfg, {"method_overrides": {"spcomapgan": {"name_gate_same": 0.0}}}), True),
        TaughtSpec("SpCoMapGAN (taught homes, dictionary, no per-cell prior)", "spcomapgan", "gen",
                   taught_settings(session_cfg, {"method_overrides": {"spcomapgan": {"name_prior": 0.0}}}), True),
        TaughtSpec("SpCoMapGAN (session profile)", "spcomapgan", "gen", None, False),
        TaughtSpec("SpCoMapGAN + MRF", "spcomapgan_mrf", "gen", None, False),
        TaughtSpec("SpCoMapping", "spcomapping", "gen", None, False),
        TaughtSpec("SpCoA", "spcoa", "gen", None, False),
    ]


def prior_baseline(stats_json: Path, classes: list[str], session_cfg) -> PriorBaseline:
    """The :class:`PriorBaseline` of the class with the largest share of the training plans' cells
    (``stats_json``, the train split) and the taught settings' gate."""
    shares = json.loads(Path(stats_json).read_text())["splits"]["train"]["class_cell_fraction"]
    largest = max(shares, key=shares.get)
    words = class_place_words(classes, session_cfg.get("aliases"))[list(classes).index(largest)]
    return PriorBaseline(float(taught_settings(session_cfg)["name_gate_m"]), words[0])


def arrangement_for(configured: dict, home: str, arrangement_homes: Path) -> ArrangementPrior:
    """The arrangement prior that scores ``home``: ``configured`` (``session.arrangement``), refitted
    without ``home`` on the others of its homes (folders below ``arrangement_homes``) when it was
    fitted on ``home``."""
    prior = ArrangementPrior.from_dict(configured, "session.arrangement")
    if home not in prior.homes:
        return prior
    others = [arrangement_homes / h for h in prior.homes if h != home]
    missing = [str(o) for o in others if not is_taught_home(o)]
    if missing:
        raise FileNotFoundError(f"session.arrangement was fitted on {home}: refitting it without {home} needs "
                                f"{missing[0]} (pass --arrangement-homes)")
    return fit_arrangement(others, prior.bin, prior.n_bins, prior.smoothing / len(prior.homes))


def main_row_homes(session_cfg: dict, data: Path):
    """Per taught home below ``data``: ``(home, its map, the main row's method, the main row's session
    settings)``, with the Japanese aliases and the arrangement prior refitted without the home, as
    :func:`main` scores it (for the probes that rebuild its maps: answer_provenance.py, ask_sweep.py)."""
    cfg = {**session_cfg, "aliases": yaml.safe_load((ROOT / "conf" / "session" / "aliases" / "ja.yaml")
                                                    .read_text(encoding="utf-8"))}
    for name in sorted(d.name for d in data.iterdir() if is_taught_home(d)):
        home = read_taught_home(data / name)
        home_cfg = {**cfg, "arrangement": arrangement_for(cfg["arrangement"], name, data).to_dict()}
        row = specs(home_cfg)[0]
        yield home, read_map(home.map_yaml), row.method, {**home_cfg, **dict(row.session or {})}


def markdown(summary: pd.DataFrame, n_homes: int, seeds: list[int],
             fitted_on: dict[str, Sequence[str]] | None = None, per_home: pd.DataFrame | None = None) -> str:
    """The table; ``fitted_on``: per scored home, the homes its arrangement prior was fitted on;
    ``per_home`` (:func:`summarise_taught` by home, teaching and method): each teaching's accuracy per
    home too."""
    lines = [f"# Taught homes ({n_homes} homes; random teaching over seeds {', '.join(map(str, seeds))}, "
             "first-half once)", "",
             "Teach a few positions, ask the room name at every other position within 0.5 m of the free space "
             "(`benchmarks/taught_homes.py`, docs/method.md#taught-homes).", ""]
    if fitted_on:
        lines += ["The SpCoMapGAN taught rows (but the one without it) and the no-map arrangement baseline use the "
                  "arrangement prior (docs/method.md#arrangement-prior), fitted on SIGVerse 3LDK taught homes, the "
                  "kind of home scored here; no home is scored with a prior fitted on it: "
                  + "; ".join(f"{h} with {', '.join(o) or '(no homes named)'}" for h, o in fitted_on.items()) + ".",
                  ""]
    for teaching, part in summary.groupby("teaching", sort=False):
        lines += [f"## Teaching `{teaching}`", "",
                  "| method | dictionary | accuracy | in taught places | in never-taught places | "
                  "taught positions reproduced | s per map |", "|---|:---:|---:|---:|---:|---:|---:|"]
        for _, r in part.iterrows():
            cells = [f"{r[c]:.3f}" if pd.notna(r[c]) else "—" for c in
                     ("acc", "acc_taught_place", "acc_untaught_place", "reproduced")]
            lines.append(f"| {r['method']} | {'yes' if r['dictionary'] else 'no'} | " + " | ".join(cells)
                         + f" | {r['seconds']:.2f} |")
        lines.append("")
        if per_home is not None:
            lines += per_home_table(per_home[per_home["teaching"] == teaching], part["method"])
    return "\n".join(lines)


def per_home_table(rows: pd.DataFrame, methods: Sequence[str]) -> list[str]:
    """Markdown lines: the accuracy of each of ``methods`` (in that order) per home of ``rows``, the
    best of each home in bold."""
    acc = rows.pivot_table(index="method", columns="home", values="acc", sort=True).reindex(list(methods))
    homes = list(acc.columns)
    best = {h: best_mean(acc[h]) for h in homes}
    lines = ["Accuracy per home:", "", "| method | " + " | ".join(homes) + " |", "|---|" + "---:|" * len(homes)]
    for method, r in acc.iterrows():
        lines.append(f"| {method} | " + " | ".join(
            "—" if pd.isna(r[h]) else mean_std_cell(r[h], None, best[h]) for h in homes) + " |")
    return lines + [""]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "spcotmhp_3ldk")
    p.add_argument("--homes", nargs="+", default=None, help="home folders below --data (default: every one)")
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--aliases", type=Path, default=ROOT / "conf" / "session" / "aliases" / "ja.yaml")
    p.add_argument("--teaching", nargs="+", default=TEACHING)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--out", type=Path, default=ROOT / "reports" / "taught_homes")
    p.add_argument("--conf", type=Path, default=ROOT / "conf")
    p.add_argument("-o", "--override", action="append", default=[], metavar="KEY=VALUE",
                   help="Hydra override of conf/, e.g. session/arrangement=none (repeatable)")
    p.add_argument("--generator", nargs="+", default=[], metavar="NAME=CKPT",
                   help="more generators, one main row each with the same settings (e.g. homes_r2v=PATH)")
    p.add_argument("--arrangement-homes", type=Path, default=ROOT.parent / "shared" / "data" / "spcotmhp_3ldk",
                   help="the taught homes session.arrangement was fitted on (a scored home among them gets a "
                        "prior refitted on the others)")
    p.add_argument("--raster-stats", type=Path, default=ROOT / "reports" / "rasterise" / "stats.json",
                   help="the rasterise stage's stats.json: its train split's class shares pick the prior "
                        "baseline's class")
    args = p.parse_args(argv)

    if not args.data.is_dir():
        print(f"skipped: taught homes not found at {args.data} (pass --data)")
        return 0
    homes = args.homes or sorted(d.name for d in args.data.iterdir() if is_taught_home(d))
    if not args.checkpoint.is_file():
        print(f"error: no checkpoint at {args.checkpoint} (run `dvc repro` first, or pass --checkpoint)",
              file=sys.stderr)
        return 2
    torch.set_num_threads(1)
    cfg = compose(args.conf, args.override)
    infer_cfg, session_cfg = cfg["infer"], dict(cfg["session"])
    session_cfg["aliases"] = yaml.safe_load(args.aliases.read_text(encoding="utf-8"))
    try:
        others = {name: g[:2] for name, g in named_checkpoints(args.generator).items()}
    except ValueError as err:
        print(f"error: {err}".replace("--checkpoint", "--generator"), file=sys.stderr)
        return 2
    if "gen" in others:
        print("error: --generator gen=...: the name 'gen' is the --checkpoint's", file=sys.stderr)
        return 2
    generators = {"gen": named_checkpoints([f"gen={args.checkpoint}"])["gen"][:2], **others}
    prior = prior_baseline(args.raster_stats, generators["gen"][1], session_cfg)
    weight, smoothing, same = BASELINE_ARRANGEMENT
    t0 = time.perf_counter()
    per_run, fitted_on = [], {}
    for name in homes:
        home = read_taught_home(args.data / name)
        home_cfg, baselines = session_cfg, [prior]
        if session_cfg.get("arrangement"):  # -o session/arrangement=none: no arrangement prior anywhere
            arrangement = arrangement_for(session_cfg["arrangement"], name, args.arrangement_homes)
            home_cfg = {**session_cfg, "arrangement": arrangement.to_dict()}
            fitted_on[name] = arrangement.homes
            no_map = dataclasses.replace(arrangement, smoothing=smoothing * max(len(arrangement.homes), 1))
            baselines.append(dataclasses.replace(prior, arrangement=no_map, arrangement_weight=weight, same=same))
        per_run.append(evaluate_home(home, read_map(home.map_yaml), generators, specs(home_cfg, list(others)),
                                     infer_cfg, home_cfg, args.teaching, args.seeds, prior=baselines))
    runs = pd.concat(per_run, ignore_index=True)
    summary = summarise_taught(runs)
    per_home = summarise_taught(runs, by=("home", "teaching", "method"))
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    io.write_text(out / "per_run.csv", runs.to_csv(index=False))
    io.write_text(out / "summary.csv", summary.to_csv(index=False, float_format="%.4f"))
    io.write_text(out / "per_home.csv", per_home.to_csv(index=False, float_format="%.4f"))
    io.write_text(out / "table.md", markdown(summary, len(homes), args.seeds, fitted_on, per_home))
    headline = {f"{r['teaching']}/{r['method']}/acc": round(float(r["acc"]), 4) for _, r in summary.iterrows()}
    io.write_json(out / "headline.json", headline)
    print(markdown(summary, len(homes), args.seeds, fitted_on, per_home))
    print(f"{len(runs)} rows in {time.perf_counter() - t0:.0f} s on {platform.processor() or platform.machine()} "
          f"-> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
