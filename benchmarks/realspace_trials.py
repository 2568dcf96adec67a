"""Leave-one-trial-out place-name accuracy on the recorded SIGVerse sessions (not run by CI).

    python benchmarks/realspace_trials.py [--data ../shared/data/spcomapping_sigverse]
        [--homes room1dk5 room1ldk4] [--checkpoint procedural=data/models/sngan_path/generator.pt]
        [--checkpoint homes_r2v=PATH ...] [--seeds 0 1 ... 9] [--out reports/sigverse]
        [--figures-home room1dk5]

For every home and every held-out trial: learn from the other two trials, predict the place
name at the positions where the held-out trial's person said one of
``session.eval_place_names``, and score the fraction right (see :mod:`spcomapgan.sessions.realspace`).
Methods: SpCoMapGAN and SpCoMapGAN + MRF with every ``--checkpoint``, SpCoMapGAN with the
idealised generator (:class:`~spcomapgan.completion.baselines.NearestSeedCompletion`: keeps
``C_tmp``, fills every other cell with its nearest seed's class; it separates concept
formation from completion), SpCoMapping and SpCoA (on the grid of the first checkpoint), and
the nearest-utterance baselines. Every method runs as ``map-session`` does: its
``infer.<method>`` section with ``session.method_overrides.<method>`` merged over it (chosen
on procedural validation homes by ``benchmarks/session_validation.py``; nothing here is tuned
on these sessions). Accuracy over all scored utterances and over those at least 0.5 m from
every training utterance, and the difference from the nearest utterance with a bootstrap interval
(:func:`~spcomapgan.sessions.realspace.paired_difference`).

Writes ``<out>/realspace.md`` (the table), ``realspace.csv`` (summary),
``realspace_per_run.csv``, ``headline.json`` (accuracy per row, a DVC metric), and with
``--figures-home`` the ``map-session`` outputs of that home with all trials (PNG figures,
regions.md/csv, session.json, the HTML page, the Nav2 regions) under ``<out>/<home>/``.
Skips with a message when the data set is absent.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import torch

from spcomapgan.completion.baselines import NearestSeedCompletion
from spcomapgan.core import io
from spcomapgan.pipeline.compose import compose
from spcomapgan.commands.map_session import map_session
from spcomapgan.sessions.files import file_sha256
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.realspace import (
    BASELINE_EUCLIDEAN,
    MethodSpec,
    headline_metrics,
    leave_one_trial_out,
    markdown_table,
    named_checkpoints,
    summarise,
)
from spcomapgan.sessions.session import read_session

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "spcomapping_sigverse")
    p.add_argument("--homes", nargs="+", default=["room1dk5", "room1ldk4"])
    p.add_argument("--checkpoint", action="append", metavar="NAME=PATH",
                   help="generator checkpoint (repeatable); default procedural=data/models/sngan_path/generator.pt")
    p.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    p.add_argument("--out", type=Path, default=ROOT / "reports" / "sigverse")
    p.add_argument("--figures-home", default="room1dk5", help="home whose map-session figures are written ('' = none)")
    p.add_argument("--conf", type=Path, default=ROOT / "conf")
    args = p.parse_args(argv)

    if not args.data.is_dir():
        print(f"skipped: SIGVerse sessions not found at {args.data} (pass --data)")
        return 0
    torch.set_num_threads(1)
    cfg = compose(args.conf)
    infer_cfg, session_cfg = cfg["infer"], cfg["session"]
    try:
        ckpts = named_checkpoints(args.checkpoint or [f"procedural={ROOT / 'data/models/sngan_path/generator.pt'}"])
    except ValueError as e:
        p.error(str(e))
    generators = {n: (g, c) for n, (g, c, _) in ckpts.items()}
    first = next(iter(ckpts))
    classes = generators[first][1]
    generators["idealised"] = (NearestSeedCompletion(len(classes), generators[first][0].grid_size), classes)
    specs = []
    for name in ckpts:
        specs += [MethodSpec(f"SpCoMapGAN [{name}]", "spcomapgan", name),
                  MethodSpec(f"SpCoMapGAN + MRF [{name}]", "spcomapgan_mrf", name)]
    specs += [MethodSpec("SpCoMapGAN [idealised generator]", "spcomapgan", "idealised"),
              MethodSpec("SpCoMapping", "spcomapping", first), MethodSpec("SpCoA", "spcoa", first)]
    overrides = dict(session_cfg.get("method_overrides") or {})

    frames, t0 = [], time.perf_counter()
    for home in args.homes:
        session = read_session(args.data / home)
        occ_map = read_map(args.data / "map" / f"{home}.yaml")
        frames.append(leave_one_trial_out(session, occ_map, generators, specs, infer_cfg, session_cfg,
                                          args.seeds, home=home))
    per_run = pd.concat(frames, ignore_index=True)
    summary = summarise(per_run)
    seconds = time.perf_counter() - t0
    table = markdown_table(summary, far_m=0.5)
    base_rows = per_run[per_run["method"] == BASELINE_EUCLIDEAN]
    counts = base_rows.groupby("home")["n"].sum().to_dict()
    far_counts = base_rows.groupby("home")["n_far"].sum().to_dict()
    header = (
        "# Leave-one-trial-out place-name accuracy (SIGVerse sessions)\n\n"
        "Learn from two trials, predict the place name where the third trial's person said one of "
        f"{', '.join(session_cfg['eval_place_names'])}; accuracy over those utterances "
        "(utterance-weighted over homes and held-out trials; mean and sd over seeds "
        f"{' '.join(map(str, args.seeds))}). Scored utterances per home: "
        + ", ".join(f"{h} {n} ({far_counts[h]} far)" for h, n in counts.items())
        + ". Far: at least 0.5 m from every utterance of the training trials (where the answer has to come "
        "from the map's completion). Last column: the row's accuracy minus the nearest utterance's on the same "
        "utterances, with a 95 % bootstrap interval over the utterances (2,000 resamples; utterances of one "
        "trial are not independent, so a wider one would be fairer, not a narrower). Session settings merged "
        "over `infer.<method>` (`session.method_overrides`, chosen on procedural validation homes, `validation.md`): "
        + ("; ".join(f"{m} `{json.dumps(dict(o), sort_keys=True)}`" for m, o in overrides.items()) or "none")
        + ". Generator checkpoints (sngan_path unless named otherwise): "
        + ", ".join(f"{n} (sha256 {file_sha256(c[2])[:12]})" for n, c in ckpts.items())
        + f". Grid {next(iter(ckpts.values()))[0].grid_size}x{next(iter(ckpts.values()))[0].grid_size}.\n\n"
    )
    text = header + table
    print(text)
    print(f"{len(per_run)} runs in {seconds:.0f} s on {platform.processor() or platform.machine()}")
    args.out.mkdir(parents=True, exist_ok=True)
    io.write_text(args.out / "realspace.md", text)
    io.write_csv(args.out / "realspace.csv", list(summary.columns), summary.round(4).values.tolist())
    io.write_csv(args.out / "realspace_per_run.csv", list(per_run.columns), per_run.values.tolist())
    io.write_json(args.out / "headline.json", headline_metrics(summary))

    if args.figures_home:
        home = args.figures_home
        with tempfile.TemporaryDirectory() as tmp:
            smap = map_session(args.data / home, args.data / "map" / f"{home}.yaml", ckpts[first][2], tmp,
                               method="spcomapgan", seed=args.seeds[0], infer_cfg=infer_cfg,
                               session_cfg=session_cfg, show_progress=False)
            dest = args.out / home
            dest.mkdir(parents=True, exist_ok=True)
            for name in ("semantic_map.png", "uncertainty.png", "regions.md", "regions.csv", "session.json",
                         "semantic_map.html", "semantic_regions.yaml"):
                shutil.copyfile(Path(tmp) / name, dest / name)
        print(f"{home}: map-session figures in {dest} ({smap.meta['total_seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
