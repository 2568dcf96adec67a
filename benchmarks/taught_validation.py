"""The taught-homes protocols on procedural validation homes (not run by CI; benchmarks/LOG.md).

    python benchmarks/taught_validation.py [--raster data/raster] [--checkpoint data/models/sngan_path/generator.pt]
        [--homes 10] [--seeds 0 1 2] [--out reports/taught_homes]

The first validation plans made taught grid homes (:mod:`spcomapgan.sessions.taught_validation`:
every room a place of up to 15 positions, the name taught its class's usual word of the session's
aliases, bank features), the protocols of ``benchmarks/taught_homes.py``; rows: the nearest taught
position, SpCoMapGAN with the taught-homes settings (``session.taught_homes``; with and without
the dictionary, and without ``name_shared_classes`` and without the exclusion, to see what each
part does on homes of another kind, and with the geodesic gate), SpCoMapGAN with map-session's
session profile (the settings of a tour, ``--profile session``). Prints and writes the pooled
table (``<out>/procedural.md``, ``procedural.csv``). A
check of the settings chosen on the shared taught homes on homes of another kind, which no score
is taken on.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd
import torch

from spcomapgan.core import io
from spcomapgan.pipeline.compose import compose
from spcomapgan.sessions.mapping import class_place_words, session_infer_config
from spcomapgan.sessions.realspace import named_checkpoints
from spcomapgan.sessions.taught_eval import summarise_taught
from spcomapgan.sessions.taught_homes import taught_settings
from spcomapgan.sessions.taught_validation import evaluate_taught_grid, taught_grid_homes

ROOT = Path(__file__).resolve().parents[1]
PROTOCOLS = ["random:0.05", "random:0.1", "random:0.25", "first:0.5"]


def markdown(summary: pd.DataFrame, n_homes: int, seeds, gate_m) -> str:
    lines = [f"# Taught procedural validation homes ({n_homes} homes; random teaching over seeds "
             f"{', '.join(map(str, seeds))}, first-half once)", "",
             "The first validation plans, every room a place of up to 15 positions named with its class's usual word "
             "(`benchmarks/taught_validation.py`, docs/method.md#taught-homes); questions at every other position. "
             f"Gate {gate_m} m. A check on homes of another kind: nothing here chose the settings.", "",
             "| method | " + " | ".join(PROTOCOLS) + " | never-taught 5 % | never-taught 10 % |",
             "|---|" + "---:|" * (len(PROTOCOLS) + 2)]
    acc = summary.pivot(index="method", columns="teaching", values="acc")
    never = summary.pivot(index="method", columns="teaching", values="acc_untaught_place")
    for method in dict.fromkeys(summary["method"]):
        cells = [f"{acc.loc[method, p]:.3f}" for p in PROTOCOLS]
        cells += [f"{never.loc[method, p]:.3f}" for p in ("random:0.05", "random:0.1")]
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--raster", type=Path, default=ROOT / "data" / "raster")
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--homes", type=int, default=10)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--out", type=Path, default=ROOT / "reports" / "taught_homes")
    args = p.parse_args(argv)
    cfg = compose(ROOT / "conf")
    infer_cfg, scfg = cfg["infer"], dict(cfg["session"])
    vcfg = dict(scfg["validation"])
    if not (ROOT / vcfg["features"]["root"]).resolve().is_dir():
        print(f"skipped: the SIGVerse feature bank is not at {vcfg['features']['root']}")
        return 0
    if not args.checkpoint.is_file():
        print(f"error: no checkpoint at {args.checkpoint} (run `dvc repro` first, or pass --checkpoint)")
        return 2
    torch.set_num_threads(1)
    gen, classes = named_checkpoints([f"gen={args.checkpoint}"])["gen"][:2]
    place_words = class_place_words(classes, scfg.get("aliases"))
    homes = taught_grid_homes(args.raster, vcfg, classes, place_words, args.homes, base_dir=ROOT)
    taught = taught_settings(scfg)
    section = session_infer_config(infer_cfg, taught)["spcomapgan"]
    sections = {"SpCoMapGAN (taught homes, dictionary)": section,
                "  without name_shared_classes": {**section, "name_shared_classes": []},
                "  without the exclusion": {**section, "name_exclusion": 1.0},
                "  without the class shares": {**section, "name_share": 0.0},
                "  with a geodesic gate": {**section, "name_gate_metric": "geodesic"},
                "SpCoMapGAN (session profile)": session_infer_config(infer_cfg, scfg)["spcomapgan"]}
    gate_m = taught.get("name_gate_m")
    runs = evaluate_taught_grid(homes, sections, "spcomapgan", gen, classes, place_words, PROTOCOLS, args.seeds,
                                float(scfg["count_scale"]), scfg["stop_words"], True, gate_m)
    nodict = evaluate_taught_grid(homes, {"SpCoMapGAN (taught homes)": section}, "spcomapgan", gen, classes,
                                  place_words, PROTOCOLS, args.seeds, float(scfg["count_scale"]), scfg["stop_words"],
                                  False, gate_m, progress=False)
    runs = pd.concat([runs, nodict[nodict.method != "nearest utterance"]], ignore_index=True)
    summary = summarise_taught(runs)
    args.out.mkdir(parents=True, exist_ok=True)
    io.write_text(args.out / "procedural.csv", summary.to_csv(index=False, float_format="%.4f"))
    text = markdown(summary, len(homes), args.seeds, gate_m)
    io.write_text(args.out / "procedural.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
