"""How often each kind of answer is right: a name heard nearby, or the map's (not run by CI; benchmarks/LOG.md).

    python benchmarks/answer_provenance.py [--checkpoint data/models/sngan_path/generator.pt]
        [--sessions ../shared/data/spcomapping_sigverse] [--taught ../shared/data/spcotmhp_3ldk]
        [--seeds 0 1 ... 9] [--taught-seeds 0 1 2 3 4] [--teaching random:0.05 random:0.1]
        [--edges 0 1 2 3 5]

``query --positions`` says where each answer comes from (``answer_from``, ``heard_m``:
:meth:`~spcomapgan.sessions.semantic_map.SemanticMap.provenance_at`): ``heard`` within the naming
gate of a hearing, else the map's. This scores SpCoMapGAN's answers, as map-session maps each
session, split that way and, for the map's answers, by the distance to the nearest hearing
(``--edges``, metres), beside the trivial answer on the same questions:

- the shared SIGVerse recordings, leave one trial out as ``benchmarks/realspace_trials.py`` (the
  session settings; each answer one of ``session.eval_place_names``; the nearest utterance);
- the shared taught homes as ``benchmarks/taught_homes.py``'s main row (the taught-homes settings,
  the arrangement prior refitted without the scored home; the nearest taught position).

Both are validation data. Each line: questions per run (``n``), then the map's accuracy and the
trivial answer's. Skips a data set whose folder is absent, with a message.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from taught_homes import main_row_homes  # noqa: E402  (the taught-homes benchmark's main row)

from spcomapgan.pipeline.compose import compose  # noqa: E402
from spcomapgan.ros.mapserver import read_map  # noqa: E402
from spcomapgan.sessions.mapping import build_semantic_map  # noqa: E402
from spcomapgan.sessions.realspace import _norm, named_checkpoints, nearest_utterance, place_utterances  # noqa: E402
from spcomapgan.sessions.session import read_session  # noqa: E402
from spcomapgan.sessions.taught_eval import QUESTION_RADIUS_M  # noqa: E402
from spcomapgan.sessions.taught_homes import answerable, taught_session, teach_index  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def quiet_map(*args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # dropped-observation counts are in the map's meta
        return build_semantic_map(*args)


def recordings(data: Path, generator, classes, cfg, seeds) -> tuple[np.ndarray, int]:
    """``((Q, 4) rows of map right, heard, heard_m, nearest utterance right), runs``."""
    scfg = dict(cfg["session"])
    names = list(scfg["eval_place_names"])
    rows, runs = [], 0
    for home in ("room1dk5", "room1ldk4"):
        session, occ = read_session(data / home), read_map(data / "map" / f"{home}.yaml")
        for held in session.trials:
            train = session.select_trials([t for t in session.trials if t != held])
            xy, truth = place_utterances(session, names, [held])
            near = _norm(nearest_utterance(*place_utterances(train, names), xy)) == truth
            for seed in seeds:
                smap = quiet_map(train, occ, generator, classes, "spcomapgan", cfg["infer"], scfg, int(seed))
                heard, heard_m = smap.provenance_at(xy, among=names)
                rows.append(np.column_stack([_norm(smap.place_names_at(xy, among=names)) == truth, heard,
                                             heard_m, near]))
                runs += 1
    return np.vstack(rows).astype(np.float64), runs


def taught(data: Path, generator, classes, cfg, protocol: str, seeds) -> tuple[np.ndarray, int]:
    """As :func:`recordings`, the nearest taught position for the nearest utterance."""
    rows, runs = [], 0
    for home, occ, method, run_cfg in main_row_homes(dict(cfg["session"]), data):
        truth = np.asarray(home.names, dtype=object)
        ok = answerable(occ, home.xy, QUESTION_RADIUS_M)
        for seed in seeds if protocol.startswith("random:") else [0]:
            idx = teach_index(len(home), protocol, int(seed))
            asked = ok.copy()
            asked[idx] = False
            xy = home.xy[asked]
            smap = quiet_map(taught_session(home, idx), occ, generator, classes, method, cfg["infer"], run_cfg,
                             int(seed))
            heard, heard_m = smap.provenance_at(xy)
            near = nearest_utterance(home.xy[idx], truth[idx], xy) == truth[asked]
            rows.append(np.column_stack([smap.place_names_at(xy) == truth[asked], heard, heard_m, near]))
            runs += 1
    return np.vstack(rows).astype(np.float64), runs


def lines(label: str, rows: np.ndarray, runs: int, edges: list[float]) -> list[str]:
    """The table's lines of one data set (module docstring)."""
    right, heard, dist, near = rows.T
    groups = [("all", np.ones(len(rows), bool)), ("heard", heard == 1), ("the map's", heard == 0)]
    bounds = [*edges, np.inf]
    groups += [(f"the map's, {lo:g}-{hi:g} m", (heard == 0) & (dist > lo) & (dist <= hi))
               for lo, hi in zip(bounds[:-1], bounds[1:])]
    return [f"| {label} | {what} | {sel.sum() / runs:.1f} | {right[sel].mean():.3f} | {near[sel].mean():.3f} |"
            for what, sel in groups if sel.any()]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--sessions", type=Path, default=ROOT.parent / "shared" / "data" / "spcomapping_sigverse")
    p.add_argument("--taught", type=Path, default=ROOT.parent / "shared" / "data" / "spcotmhp_3ldk")
    p.add_argument("--seeds", type=int, nargs="+", default=list(range(10)), help="the recordings' seeds")
    p.add_argument("--taught-seeds", type=int, nargs="+", default=list(range(5)))
    p.add_argument("--teaching", nargs="+", default=["random:0.05", "random:0.1"])
    p.add_argument("--edges", type=float, nargs="+", default=[0.0, 1.0, 2.0, 3.0, 5.0],
                   help="bins of the distance to the nearest hearing for the map's answers (metres)")
    args = p.parse_args(argv)
    if not args.checkpoint.is_file():
        print(f"error: no checkpoint at {args.checkpoint} (run `dvc repro` first, or pass --checkpoint)",
              file=sys.stderr)
        return 2
    torch.set_num_threads(1)
    cfg = compose(ROOT / "conf", [])
    generator, classes, _ = named_checkpoints([f"gen={args.checkpoint}"])["gen"]
    out = ["| data | answers | n per run | SpCoMapGAN | trivial answer |", "|---|---|---:|---:|---:|"]
    if args.sessions.is_dir():
        out += lines("recordings (nearest utterance)", *recordings(args.sessions, generator, classes, cfg, args.seeds),
                     args.edges)
    else:
        print(f"skipped: the SIGVerse recordings are not at {args.sessions} (pass --sessions)")
    if args.taught.is_dir():
        for protocol in args.teaching:
            out += lines(f"taught homes {protocol} (nearest taught position)",
                         *taught(args.taught, generator, classes, cfg, protocol, args.taught_seeds), args.edges)
    else:
        print(f"skipped: the taught homes are not at {args.taught} (pass --taught)")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
