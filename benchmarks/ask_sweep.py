"""Where to ask: the choice of ``query --ask``'s spread on the shared taught homes (not run by CI; benchmarks/LOG.md).

    python benchmarks/ask_sweep.py [--checkpoint data/models/sngan_path/generator.pt]
        [--taught ../shared/data/spcotmhp_3ldk] [--seeds 0 1 2 3 4] [--teaching random:0.05]
        [--k 3 5] [--spreads 0.5 1 1.5 2]

Each run teaches a home as ``benchmarks/taught_homes.py``'s main row does (the taught-homes
settings, the arrangement prior refitted without the scored home), then asks at ``k`` more
places and adds their names as teachings, rebuilds the map and scores it on the answerable
positions not taught (against the nearest taught position with the same teachings). The places:
:func:`~spcomapgan.sessions.query.ask_positions` at each spread, the map's cells farthest from
every teaching (greedy, no entropy) and random cells. The truth is known only at the taught
positions, so each place is asked at the nearest answerable position not taught yet (the printed
median of that distance says how sharply this scores the rule). Skips with a message when the
homes are absent.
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
from spcomapgan.sessions.mapping import build_semantic_map  # noqa: E402
from spcomapgan.sessions.query import ask_positions  # noqa: E402
from spcomapgan.sessions.realspace import named_checkpoints, nearest_utterance  # noqa: E402
from spcomapgan.sessions.taught_eval import QUESTION_RADIUS_M  # noqa: E402
from spcomapgan.sessions.taught_homes import answerable, taught_session, teach_index  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def asked_at(xy: np.ndarray, free: np.ndarray, places: np.ndarray) -> tuple[list[int], list[float]]:
    """Per place, the nearest position of ``free`` (indices into ``xy``) not taken by an earlier place,
    and how far it lies."""
    taken, picked, dist = set(), [], []
    for p in places:
        d = np.sqrt(((xy[free] - p) ** 2).sum(axis=1))
        j = next(int(free[i]) for i in np.argsort(d, kind="stable") if int(free[i]) not in taken)
        taken.add(j)
        picked.append(j)
        dist.append(float(np.sqrt(((xy[j] - p) ** 2).sum())))
    return picked, dist


def farthest_cells(cells: np.ndarray, anchors: np.ndarray, k: int) -> np.ndarray:
    """Greedily the ``k`` cells farthest from ``anchors`` and from each other."""
    far = np.sqrt(((cells[:, None] - anchors[None]) ** 2).sum(axis=2)).min(axis=1)
    out = []
    for _ in range(k):
        j = int(np.argmax(far))
        out.append(cells[j])
        far = np.minimum(far, np.sqrt(((cells - cells[j]) ** 2).sum(axis=1)))
    return np.array(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--taught", type=Path, default=ROOT.parent / "shared" / "data" / "spcotmhp_3ldk")
    p.add_argument("--seeds", type=int, nargs="+", default=list(range(5)))
    p.add_argument("--teaching", default="random:0.05")
    p.add_argument("--k", type=int, nargs="+", default=[3, 5], help="places asked after the teaching")
    p.add_argument("--spreads", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0])
    args = p.parse_args(argv)
    if not args.taught.is_dir():
        print(f"skipped: the taught homes are not at {args.taught} (pass --taught)")
        return 0
    if not args.checkpoint.is_file():
        print(f"error: no checkpoint at {args.checkpoint} (run `dvc repro` first, or pass --checkpoint)",
              file=sys.stderr)
        return 2
    torch.set_num_threads(1)
    cfg = compose(ROOT / "conf", [])
    generator, classes, _ = named_checkpoints([f"gen={args.checkpoint}"])["gen"]
    scores, away = {}, {}
    for home, occ, method, run_cfg in main_row_homes(dict(cfg["session"]), args.taught):
        truth = np.asarray(home.names, dtype=object)
        ok = answerable(occ, home.xy, QUESTION_RADIUS_M)

        def mapped(teach, seed):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # dropped-observation counts are in the map's meta
                return build_semantic_map(taught_session(home, teach), occ, generator, classes, method,
                                          cfg["infer"], run_cfg, int(seed))

        for seed in args.seeds:
            idx = [int(i) for i in teach_index(len(home), args.teaching, int(seed))]
            smap = mapped(idx, seed)
            free = np.flatnonzero(ok & ~np.isin(np.arange(len(home)), idx))
            rr, cc = np.nonzero(smap.source >= 0)
            cells = smap.map_geometry().pixel_to_world(rr, cc)
            rng = np.random.default_rng(100 + int(seed))
            for k in args.k:
                rules = {f"ask, spread {s:g} m": np.array([[r["x"], r["y"]] for r in ask_positions(smap, k, s)])
                         for s in args.spreads}
                rules["farthest cells"] = farthest_cells(cells, home.xy[idx], k)
                rules["random cells"] = cells[rng.choice(len(cells), k, replace=False)]
                for rule, places in rules.items():
                    extra, dist = asked_at(home.xy, free, places.reshape(-1, 2))
                    teach = idx + extra
                    asked = ok.copy()
                    asked[teach] = False
                    pred = mapped(teach, seed).place_names_at(home.xy)
                    near = nearest_utterance(home.xy[teach], truth[teach], home.xy)
                    row = scores.setdefault((k, rule), [[], []])
                    row[0].append(float((pred == truth)[asked].mean()))
                    row[1].append(float((near == truth)[asked].mean()))
                    away.setdefault((k, rule), []).extend(dist)
    print("| k | places asked | SpCoMapGAN | nearest taught position | asked this far from the place (median, m) |\n"
          "|---:|---|---:|---:|---:|")
    for (k, rule), (ours, near) in sorted(scores.items()):
        print(f"| {k} | {rule} | {np.mean(ours):.3f} | {np.mean(near):.3f} | {np.median(away[(k, rule)]):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
