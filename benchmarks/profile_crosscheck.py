"""Each map-session profile on the other profile's validation tours (not run by CI; benchmarks/LOG.md).

    python benchmarks/profile_crosscheck.py [--raster data/raster]
        [--checkpoint data/models/sngan_path/generator.pt] [--homes 10]

``session.profile`` chooses between two sets of settings (docs/robots.md#which-settings-map-a-session):
the session settings, chosen on procedural tours (``benchmarks/session_validation.py``), and the
taught settings, chosen on the shared taught homes (``benchmarks/taught_naming_sweep.py``). The
taught homes' table (``benchmarks/taught_homes.py``) already scores the session profile on taught
homes; this script scores SpCoMapGAN with either profile on the tours of session validation (the
same homes, tours, words and protocol as :mod:`spcomapgan.sessions.validation`), the taught
settings' gate converted with each home's cell size as map-session does (``grid_scale`` does not
apply: these homes are grids at the training scale already), and the taught settings with one of
their parts removed at a time. Prints one line per row: score (the mean of the two
accuracies), accuracy, accuracy far from every training utterance. Skips with a message when the
feature bank is absent.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch

from spcomapgan.pipeline.compose import compose
from spcomapgan.sessions.mapping import class_place_words, gate_in_cells, session_infer_config
from spcomapgan.sessions.realspace import named_checkpoints
from spcomapgan.sessions.taught_homes import taught_settings
from spcomapgan.sessions.validation import evaluate_point, sampler_runner, summary, synthesise_homes

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--raster", type=Path, default=ROOT / "data" / "raster")
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--homes", type=int, default=None, help="override session.validation.homes")
    args = p.parse_args(argv)

    cfg = compose(ROOT / "conf")
    infer_cfg, scfg = cfg["infer"], cfg["session"]
    vcfg = dict(scfg["validation"])
    if not (ROOT / vcfg["features"]["root"]).resolve().is_dir():
        print(f"skipped: the SIGVerse feature bank is not at {vcfg['features']['root']} "
              "(session.validation.features.root)")
        return 0
    if args.homes is not None:
        vcfg["homes"] = args.homes
    torch.set_num_threads(1)
    generator, classes, _ = named_checkpoints([f"gen={args.checkpoint}"])["gen"]
    place_words = class_place_words(classes, scfg.get("aliases"))
    homes = synthesise_homes(args.raster, vcfg, classes, base_dir=ROOT)
    names, scale, far_m = list(scfg["eval_place_names"]), float(scfg["count_scale"]), float(vcfg["far_m"])

    taught = taught_settings(scfg)
    section = session_infer_config(infer_cfg, taught)["spcomapgan"]
    rows = {"session profile": (session_infer_config(infer_cfg, scfg)["spcomapgan"], scfg.get("name_gate_m")),
            "taught profile": (section, taught.get("name_gate_m")),
            "  without the exclusion": ({**section, "name_exclusion": 1.0}, taught.get("name_gate_m")),
            "  without the class shares": ({**section, "name_share": 0.0}, taught.get("name_gate_m")),
            "  without either": ({**section, "name_exclusion": 1.0, "name_share": 0.0}, taught.get("name_gate_m")),
            "  without the gate": (section, None)}
    print(f"nearest utterance: {summary(evaluate_point(homes, None, names, scale, far_m))}")
    for label, (sec, gate_m) in rows.items():
        t0 = time.perf_counter()

        def predict(home, counts, seed, sec=sec, gate_m=gate_m):
            cells = gate_in_cells({"spcomapgan": sec}, "spcomapgan", gate_m, home.metres_per_cell)["spcomapgan"]
            return sampler_runner("spcomapgan", cells, generator, classes, place_words)(home, counts, seed)

        got = summary(evaluate_point(homes, predict, names, scale, far_m))
        print(f"{label}: score {got['score']:.3f}, accuracy {got['accuracy']:.3f}, far {got['accuracy_far']:.3f} "
              f"({got['utterances']} utterances, {got['utterances_far']} far; {time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
