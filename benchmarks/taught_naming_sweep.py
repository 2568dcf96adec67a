"""Choice of the taught-homes naming settings on the shared homes (not run by CI; benchmarks/LOG.md).

    python benchmarks/taught_naming_sweep.py [--data ../shared/data/spcotmhp_3ldk]
        [--checkpoint data/models/sngan_path/generator.pt] [--seeds 0 1 2 3 4] [--jobs 2]
        [--out /tmp/taught_naming_sweep]

Every candidate of :data:`CANDIDATES` (``session.taught_homes`` with the rooms-nobody-named
factors of cell naming, docs/method.md#cell-naming: the names' prior tempered by ``name_prior``,
the home's class shares ``name_share``, the ``name_exclusion`` of names taught elsewhere but for
``name_shared_classes``, the gate ``name_gate_m``, the grid, ``session.grid_scale`` times the
checkpoint's 64 cells, ``session.clear_obstacles_m2``, and the arrangement prior's weight
``name_arrangement_weight`` and smoothing per home, docs/method.md#arrangement-prior, the map
prior's growth with the distance from the teachings ``name_prior_reach``, the prior
fitted on the other shared homes, never on the scored one) runs through map-session's mapping on
every shared home, teaching protocol and seed of ``benchmarks/taught_homes.py``; so does the
no-map arrangement baseline over :data:`BASELINE_GRID`. Prints the pooled accuracy per protocol,
and a leave-one-home-out choice (the candidate with the best mean
accuracy over the four protocols on three homes, scored on the fourth). These homes are the
validation homes: the settings chosen here are scored on homes that are not in ``shared/``.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd
import torch
import yaml

from spcomapgan.commands.fit_arrangement import fit_arrangement
from spcomapgan.pipeline.compose import compose
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.realspace import named_checkpoints
from spcomapgan.sessions.taught_eval import PriorBaseline, TaughtSpec, evaluate_home, summarise_taught
from spcomapgan.sessions.taught_homes import is_taught_home, read_taught_home, taught_settings

ROOT = Path(__file__).resolve().parents[1]
PROTOCOLS = ["random:0.05", "random:0.1", "random:0.25", "first:0.5"]


def candidate(name_prior, share, exclusion, gate_m, shared=("bedroom",), scale=2.0, metric="euclidean", grid=None,
              clear_m2=0.0, arrangement=0.0, smoothing=3.0, same=0.0, reach=0.0):
    label = (f"prior {name_prior} share {share} exclusion {exclusion} gate {gate_m} m {metric} scale {scale} "
             f"shared {','.join(shared) or '-'}" + (f" grid {grid}" if grid else "")
             + (f" clear {clear_m2} m2" if clear_m2 else "")
             + (f" arrangement {arrangement} smoothing {smoothing}" if arrangement else "")
             + (f" gate per name at {same}" if same else "")
             + (f" prior reach {reach} cells" if reach else ""))
    return label, {"session": {"name_gate_m": gate_m, "grid_scale": (grid or 64) / 64, "clear_obstacles_m2": clear_m2,
                               "arrangement": {"fit": {"smoothing_per_home": smoothing}} if arrangement else {}},
                   "method_overrides": {"spcomapgan": {"name_prior": name_prior, "name_share": share,
                                                       "name_exclusion": exclusion, "name_scale": scale,
                                                       "name_gate_metric": metric,
                                                       "name_shared_classes": list(shared),
                                                       "name_arrangement_weight": arrangement,
                                                       "name_gate_same": same, "name_prior_reach": reach}}}


CANDIDATES = dict([
    candidate(0.1, 0.0, 1.0, 1.5, ()),  # the gate alone (the last stop's settings, in metres)
    candidate(0.25, 1.0, 1.0, 2.0),
    candidate(0.25, 1.0, 0.3, 2.0, ()),
    candidate(0.25, 1.0, 0.3, 1.5),
    candidate(0.25, 1.0, 0.3, 2.0),
    candidate(0.25, 1.0, 0.3, 2.5),
    candidate(0.25, 1.0, 0.1, 2.0),
    candidate(0.5, 1.0, 0.3, 2.0),
    candidate(0.5, 1.0, 0.1, 2.0),
    candidate(0.5, 1.0, 0.03, 2.0),
    candidate(0.5, 1.0, 0.1, 2.0, scale=4.0),
    candidate(0.5, 1.0, 0.1, 2.0, scale=8.0),
    candidate(0.5, 1.0, 0.1, 2.5, scale=4.0),
    candidate(0.5, 1.0, 0.1, 2.5, scale=8.0),
    candidate(1.0, 1.0, 0.3, 2.0),
    candidate(0.5, 1.0, 0.1, 2.0, scale=4.0, metric="geodesic"),
    candidate(0.5, 1.0, 0.1, 2.5, scale=4.0, metric="geodesic"),
    candidate(0.5, 1.0, 0.1, 3.0, scale=4.0, metric="geodesic"),
    # a larger grid (name_scale in cells grows with it)
    candidate(0.5, 1.0, 0.1, 2.0, scale=6.0, grid=96),
    candidate(0.25, 1.0, 0.1, 2.0, scale=6.0, grid=96),
    candidate(0.25, 1.0, 0.1, 2.0, scale=4.0, grid=96),
    candidate(0.25, 1.0, 0.3, 2.0, scale=6.0, grid=96),
    candidate(0.25, 0.5, 0.1, 2.0, scale=6.0, grid=96),
    candidate(0.25, 1.0, 0.1, 1.5, scale=6.0, grid=96),
    candidate(0.5, 1.0, 0.1, 2.0, scale=8.0, grid=128),
    candidate(0.25, 1.0, 0.1, 2.0, scale=8.0, grid=128),
    # the generator's grid without furniture and scan specks (occupied blobs below the area freed)
    candidate(0.25, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=0.2),
    candidate(0.25, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=0.5),
    candidate(0.25, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0),
    candidate(0.25, 1.0, 0.1, 2.0, scale=6.0, grid=96, clear_m2=0.5),
    candidate(0.25, 1.0, 0.1, 2.0, scale=8.0, grid=128, clear_m2=0.5),
    # the arrangement prior, fitted on the other shared homes (never on the scored one)
    *[candidate(0.25, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0, arrangement=w, smoothing=sm)
      for w, sm in ((0.5, 1.0), (0.5, 3.0), (0.5, 5.0), (0.25, 3.0), (0.75, 3.0), (1.0, 3.0), (1.0, 1.0))],
    candidate(0.25, 0.0, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0, arrangement=0.5, smoothing=3.0),
    candidate(0.5, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0, arrangement=0.5, smoothing=3.0),
    # each name's gate from the arrangement prior: at most as far as its teaching names the space around
    # it in the fitted homes (name_gate_same), the gate above as the cap
    *[candidate(0.25, 0.5, 0.1, gate, scale=6.0, grid=96, clear_m2=1.0, arrangement=0.5, smoothing=3.0, same=same)
      for gate, same in ((2.0, 0.2), (2.0, 0.3), (2.0, 0.4), (2.0, 0.5), (2.5, 0.3), (3.0, 0.3))],
    candidate(0.5, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0, arrangement=0.5, smoothing=3.0, same=0.3),
    # the map's prior only where the teachings are far: its power grows from 0 at a teaching over `reach` cells
    *[candidate(prior, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0, arrangement=0.5, smoothing=3.0, same=0.2,
                reach=reach)
      for prior, reach in ((0.25, 5.0), (0.25, 10.0), (0.25, 20.0), (0.5, 10.0), (0.5, 20.0), (1.0, 20.0),
                           (0.25, 30.0), (0.25, 40.0), (0.25, 60.0), (0.5, 40.0))],
    # the gate per name at the no-map baseline's best share
    *[candidate(0.25, 0.5, 0.1, 2.0, scale=6.0, grid=96, clear_m2=1.0, arrangement=0.5, smoothing=3.0, same=same)
      for same in (0.1, 0.15)],  # the baseline's best gate per name
])

BASELINE_GRID = ([(w, sm, 0.0) for w in (0.25, 0.5, 1.0, 2.0) for sm in (0.5, 1.0, 3.0, 5.0)]
                 + [(0.5, 5.0, same) for same in (0.2, 0.3, 0.4, 0.5)] + [(0.25, 3.0, 0.2), (0.25, 3.0, 0.3),
                                                                          (1.0, 3.0, 0.3)]
                 # as many again as the method's prior-reach candidates
                 + [(w, sm, 0.2) for w, sm in ((0.5, 1.0), (0.5, 3.0), (0.25, 1.0), (0.25, 5.0), (1.0, 5.0), (0.75, 3.0),
                                                (2.0, 3.0))]
                 + [(0.5, 5.0, 0.1), (0.25, 3.0, 0.1), (0.5, 3.0, 0.3)])
"""The no-map arrangement baseline's grid (``PriorBaseline`` with an arrangement: weight, smoothing
per home, gate per name), as large as the method's arrangement and gate-per-name candidates."""


def fitted(settings: dict, others: list[Path]) -> dict:
    """``settings`` with a ``{"fit": {...}}`` arrangement replaced by the prior fitted on ``others``."""
    arr = (settings.get("arrangement") or {}).get("fit")
    if arr is None:
        return settings
    return {**settings, "arrangement": fit_arrangement(others, **arr).to_dict()}


def run_home(job):
    data, name, checkpoint, aliases, seeds, others, only = job
    items = list(CANDIDATES.items())
    torch.set_num_threads(1)
    cfg = compose(ROOT / "conf")
    infer_cfg, scfg = cfg["infer"], dict(cfg["session"])
    scfg["aliases"] = yaml.safe_load(Path(aliases).read_text(encoding="utf-8"))
    others = [Path(data) / h for h in others]  # never the scored home
    specs = [TaughtSpec(label, "spcomapgan", "gen", fitted(taught_settings(scfg, extra), others))
             for label, extra in (items if only is None else [items[i] for i in only])]
    priors = [PriorBaseline(2.0, "", fit_arrangement(others, smoothing_per_home=sm), w, same)
              for w, sm, same in BASELINE_GRID]
    generators = {"gen": named_checkpoints([f"gen={checkpoint}"])["gen"][:2]}
    home = read_taught_home(Path(data) / name)
    return evaluate_home(home, read_map(home.map_yaml), generators, specs, infer_cfg, scfg, PROTOCOLS, seeds,
                         progress=False, prior=priors)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "spcotmhp_3ldk")
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--aliases", type=Path, default=ROOT / "conf" / "session" / "aliases" / "ja.yaml")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--out", type=Path, default=Path("/tmp/taught_naming_sweep"))
    p.add_argument("--only", nargs="+", type=int, metavar="I",
                   help="run only these candidates (0-based positions in CANDIDATES; default all)")
    args = p.parse_args(argv)
    if not args.data.is_dir():
        print(f"skipped: taught homes not found at {args.data}")
        return 0
    homes = sorted(d.name for d in args.data.iterdir() if is_taught_home(d))
    if args.only and not all(0 <= i < len(CANDIDATES) for i in args.only):
        p.error(f"--only: positions 0..{len(CANDIDATES) - 1}")
    jobs = [(str(args.data), h, str(args.checkpoint), str(args.aliases), args.seeds, [o for o in homes if o != h],
             args.only) for h in homes]
    with ProcessPoolExecutor(args.jobs) as pool:
        runs = pd.concat(list(pool.map(run_home, jobs)), ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    runs.to_csv(args.out / "per_run.csv", index=False)
    pd.set_option("display.width", 250)
    pd.set_option("display.max_colwidth", 90)
    table = summarise_taught(runs).pivot(index="method", columns="teaching", values="acc")[PROTOCOLS]
    table["mean"] = table.mean(axis=1)
    print(table.sort_values("mean", ascending=False).round(3).to_string())
    held = []
    for h in homes:
        acc = summarise_taught(runs[runs.home != h]).pivot(index="method", columns="teaching", values="acc")
        best = acc[PROTOCOLS].mean(axis=1).idxmax()
        print(f"held out {h}: chose {best}")
        held.append(runs[(runs.home == h) & (runs.method == best)].assign(method="leave-one-home-out"))
    print(summarise_taught(pd.concat(held)).set_index("teaching")[["acc", "acc_taught_place", "acc_untaught_place",
                                                                  "reproduced"]].round(3).to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
