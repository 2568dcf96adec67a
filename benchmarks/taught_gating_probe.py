"""Probe of gating rules for cell naming on the taught homes (not run by CI; benchmarks/LOG.md).

    python benchmarks/taught_gating_probe.py [--data ../shared/data/spcotmhp_3ldk]
        [--checkpoint data/models/sngan_path/generator.pt] [--seeds 0 1 2 3 4] [--out /tmp/taught_gating]

For every home, teaching protocol and seed of ``benchmarks/taught_homes.py`` the SpCoMapGAN map
is built once with the taught-homes settings and the dictionary (``name_gate`` forced to 0: the
ungated map), and each rule answers at the *positions* (post hoc, not through the map's cells):
a question position "in a taught room" takes the name taught at the nearest taught position (of
the same segment for a segment rule), the others take a fallback:

- gates: ``a rooms(core>=A)``: the free space of the occupancy map split into rooms (cores of the
  distance transform split hierarchically wherever >= 2 sub-cores of at least ``A`` m² appear,
  grown back over free space from the widest parts down: a watershed on ``-dt``);
  ``b class regions``: the connected regions of the map's class labels; ``c dist<=d``: the
  nearest taught position within ``d`` m; ``d sight<=d``: the nearest taught position within ``d``
  m whose straight line to the position crosses no occupied pixel of the map (the 0.15 m at either
  end not looked at: positions lie next to walls); ``e dist<=2 veto k``: ``c dist<=2`` unless the
  ungated map's most probable name at the position is another one, ``k`` times as probable as the
  nearest taught name (the completion overruling a teaching next door); ``oracle``: the place had
  a taught position (ground truth: a bound, not a rule);
- fallbacks: ``post``: the map's answer (its name posterior), ``prior``: the map's prior over the
  names alone (with the dictionary); ``w``: the names already taught in the home multiplied by
  ``w`` (0: never).

Prints the pooled table (accuracy, in taught / never-taught places, reproduced) and a
leave-one-home-out choice of each family's free parameter; writes ``<out>/probe.csv``. The
position-level gate is an upper reference of ``name_gate``: the map answers per grid cell, where
positions read at snapped cells (docs/method.md#cell-naming).
"""

from __future__ import annotations

import argparse
import itertools
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import yaml
from scipy import ndimage

from spcomapgan.concepts.base import HomeData
from spcomapgan.concepts.naming import cell_name_posterior
from spcomapgan.pipeline.compose import compose
from spcomapgan.ros.mapserver import OCCUPIED, read_map
from spcomapgan.sessions import mapping
from spcomapgan.sessions.realspace import named_checkpoints, nearest_utterance
from spcomapgan.sessions.taught_eval import QUESTION_RADIUS_M
from spcomapgan.sessions.taught_homes import answerable, is_taught_home, read_taught_home, taught_session, \
    taught_settings, teach_index

ROOT = Path(__file__).resolve().parents[1]
PROTOCOLS = ["random:0.05", "random:0.1", "random:0.25", "first:0.5"]
CORES_M2 = [0.05, 0.1, 0.2, 0.3, 0.5]
DISTANCES_M = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0]
SIGHT_M = [2.0, 3.0, 4.0, 6.0]
VETO = [2.0, 10.0, 100.0]
WEIGHTS = [1.0, 0.3, 0.1, 0.0]
COUNTS = ["n", "c", "nt", "ct", "nu", "cu", "nr", "cr"]


def room_segments(free: np.ndarray, res: float, min_core_m2: float, step_m: float = 0.05, t0_m: float = 0.15,
                  t_max_m: float = 2.0) -> np.ndarray:
    """``(H, W)`` int32 room id (0: not free): distance-transform cores split hierarchically, grown back."""
    dt = ndimage.distance_transform_edt(free) * res
    min_px = min_core_m2 / res ** 2

    def split(region, t):
        while t < t_max_m:
            t += step_m
            lab, n = ndimage.label(region & (dt > t))
            if n == 0:
                return [region]
            big = np.flatnonzero(np.bincount(lab.ravel(), minlength=n + 1)[1:] >= min_px) + 1
            if len(big) >= 2:
                return [leaf for b in big for leaf in split(lab == b, t)]
            if len(big) == 0:
                return [region]
            region = lab == big[0]
        return [region]

    lab, n = ndimage.label(free & (dt > t0_m))
    markers = np.zeros(free.shape, np.int32)
    k = 0
    for b in range(1, n + 1):
        if (lab == b).sum() >= min_px:
            for leaf in split(lab == b, t0_m):
                k += 1
                markers[leaf] = k
    cross = ndimage.generate_binary_structure(2, 1)
    for level in np.arange(dt.max(), -step_m, -step_m):  # flood from the widest parts down
        allowed = free & (dt >= level)
        while True:
            grown = ndimage.grey_dilation(markers, footprint=cross)
            new = (markers == 0) & allowed & (grown > 0)
            if not new.any():
                break
            markers[new] = grown[new]
    return np.where(free, markers, 0).astype(np.int32)


def position_segments(seg: np.ndarray, occ_map, xy: np.ndarray) -> np.ndarray:
    """The segment of each position (of its nearest free pixel)."""
    _, (ir, ic) = ndimage.distance_transform_edt(seg == 0, return_indices=True)
    r, c = occ_map.world_to_pixel(np.asarray(xy, float))
    r, c = np.clip(r, 0, seg.shape[0] - 1), np.clip(c, 0, seg.shape[1] - 1)
    return seg[ir[r, c], ic[r, c]]


def in_sight(occ_map, xy: np.ndarray, targets: np.ndarray, end_m: float = 0.15, step_m: float = 0.05) -> np.ndarray:
    """``(N, M)`` bool: the straight line from each position to each target crosses no occupied pixel
    (but within ``end_m`` of either end)."""
    blocked = np.asarray(occ_map.occupancy) == OCCUPIED
    a, b = np.asarray(xy, float)[:, None, None], np.asarray(targets, float)[None, :, None]
    length = np.linalg.norm(b - a, axis=-1)  # (N, M, 1)
    t = np.linspace(0.0, 1.0, int(np.ceil(10.0 / step_m)) + 1)[None, None, :]  # lines up to 10 m
    pts = a + (b - a) * t[..., None]
    r, c = occ_map.world_to_pixel(pts.reshape(-1, 2))
    r, c = np.clip(r, 0, blocked.shape[0] - 1), np.clip(c, 0, blocked.shape[1] - 1)
    along = t * length
    looked = (along > end_m) & (along < length - end_m)
    return ~(blocked[r, c].reshape(pts.shape[:3]) & looked).any(axis=2)


def collect(home, occ_map, gen, classes, infer_cfg, tcfg, protocol, seed):
    """One run's map (ungated) and what the rules need, per position."""
    captured = {}
    fit = mapping.fit_method

    def keep(*a, **k):
        captured["model"], captured["args"] = fit(*a, **k), a
        return captured["model"]

    idx = teach_index(len(home), protocol, seed)
    mapping.fit_method = keep
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            smap = mapping.build_semantic_map(taught_session(home, idx), occ_map, gen, classes, "spcomapgan",
                                              infer_cfg, tcfg, seed)
    finally:
        mapping.fit_method = fit
    m, a = captured["model"], captured["args"]
    occ_g, F, S, observed, vocab = a[5:10]
    data = HomeData(occ_g, F, S, observed, vocab, need_vocabulary=True)
    cols, prior = cell_name_posterior(m.class_probs_, m.labels_, occ_g == 0, data.cells, data.S, data.vocabulary,
                                      m._words, 0.0, m.name_scale, m.beta, 1.0)
    lab = np.asarray(m.labels_)
    comp, n = np.full(lab.shape, -1, np.int64), 0
    for k in np.unique(lab[lab >= 0]):
        c, nk = ndimage.label(lab == k)
        comp[c > 0] = c[c > 0] - 1 + n
        n += nk
    cells = smap.cells_at(home.xy)[0]
    truth = np.asarray(home.names, dtype=object)
    return dict(idx=idx, truth=truth, cur=smap.place_names_at(home.xy), names=np.asarray(vocab, dtype=object)[cols],
                prior=prior[cells], post=m.name_probs_[cells], comp=comp.reshape(-1)[cells],
                nn=nearest_utterance(home.xy[idx], truth[idx], home.xy))


def variants(r, xy, segs, places, occ_map):
    """Every rule's answer at every position."""
    idx, truth = r["idx"], r["truth"]
    taught_names = list(set(truth[idx]))
    d = np.linalg.norm(xy[:, None] - xy[idx][None], axis=2)
    fb = {}
    for w in WEIGHTS:
        f = np.where(np.isin(r["names"], taught_names), w, 1.0)
        fb[f"prior w={w}"] = r["names"][np.argmax(r["prior"] * f, axis=1)]
        fb[f"post w={w}"] = r["names"][np.argmax(r["post"] * f, axis=1)]
    out = {"NN": r["nn"], "current (ungated map)": r["cur"]}
    gates = {}
    for name, seg in [*[(f"a rooms(core>={A})", segs[A]) for A in CORES_M2], ("b class regions", r["comp"])]:
        same = seg[:, None] == seg[idx][None]
        gates[name] = (same.any(axis=1), truth[idx][np.argmin(np.where(same, d, np.inf), axis=1)])
    for dm in DISTANCES_M:
        gates[f"c dist<={dm}"] = (d.min(axis=1) <= dm, r["nn"])
    d_sight = np.where(in_sight(occ_map, xy, xy[idx]), d, np.inf)
    for dm in SIGHT_M:
        gates[f"d sight<={dm}"] = (d_sight.min(axis=1) <= dm, truth[idx][np.argmin(d_sight, axis=1)])
    post = r["post"]
    at_nn = np.array([list(r["names"]).index(n) if n in list(r["names"]) else -1 for n in r["nn"]])
    p_nn = np.where(at_nn >= 0, post[np.arange(len(post)), np.maximum(at_nn, 0)], np.inf)
    for k in VETO:
        overruled = post.max(axis=1) > k * p_nn
        gates[f"e dist<=2 veto {k:g}"] = (d.min(axis=1) <= 2.0, np.where(overruled, r["names"][np.argmax(post, axis=1)],
                                                                          r["nn"]))
    gates["oracle(place taught)"] = (np.isin(places, places[idx]), r["nn"])
    for (g, (inside, name)), (f, fp) in itertools.product(gates.items(), fb.items()):
        out[f"{g} | {f}"] = np.where(inside, name, fp)
    return out


def counts(r, pred, ok_pos, places):
    taught = np.zeros(len(pred), bool)
    taught[r["idx"]] = True
    q, tp = ok_pos & ~taught, np.isin(places, places[r["idx"]])
    ok = np.asarray(pred, object) == r["truth"]
    return dict(n=q.sum(), c=ok[q].sum(), nt=(q & tp).sum(), ct=ok[q & tp].sum(), nu=(q & ~tp).sum(),
                cu=ok[q & ~tp].sum(), nr=(taught & ok_pos).sum(), cr=ok[taught & ok_pos].sum())


def pooled(df: pd.DataFrame, by=("variant", "protocol")) -> pd.DataFrame:
    s = df.groupby(list(by))[COUNTS].sum()
    return pd.DataFrame({"acc": s.c / s.n, "taught places": s.ct / s.nt, "never-taught": s.cu / s.nu,
                         "reproduced": s.cr / s.nr})


def loho(df: pd.DataFrame, family: list[str]) -> pd.DataFrame:
    """Choose the family's variant on three homes (mean accuracy of the four protocols), score the fourth."""
    held = []
    for h in sorted(df.home.unique()):
        acc = pooled(df[(df.home != h) & df.variant.isin(family)])["acc"].unstack("protocol")
        best = acc[PROTOCOLS].mean(axis=1).idxmax()
        print(f"  held out {h}: chose {best}")
        held.append(df[(df.home == h) & (df.variant == best)].assign(variant="LOHO"))
    return pooled(pd.concat(held)).loc["LOHO"].loc[PROTOCOLS]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "spcotmhp_3ldk")
    p.add_argument("--checkpoint", type=Path, default=ROOT / "data" / "models" / "sngan_path" / "generator.pt")
    p.add_argument("--aliases", type=Path, default=ROOT / "conf" / "session" / "aliases" / "ja.yaml")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--out", type=Path, default=Path("/tmp/taught_gating"))
    args = p.parse_args(argv)
    if not args.data.is_dir():
        print(f"skipped: taught homes not found at {args.data}")
        return 0
    torch.set_num_threads(1)
    cfg = compose(ROOT / "conf")
    infer_cfg, scfg = cfg["infer"], dict(cfg["session"])
    scfg["aliases"] = yaml.safe_load(args.aliases.read_text(encoding="utf-8"))
    tcfg = taught_settings(scfg, {"method_overrides": {"spcomapgan": {"name_gate": 0.0}}})
    gen, classes = named_checkpoints([f"gen={args.checkpoint}"])["gen"][:2]
    rows = []
    for name in sorted(d.name for d in args.data.iterdir() if is_taught_home(d)):
        home = read_taught_home(args.data / name)
        occ = read_map(home.map_yaml)
        free = np.asarray(occ.occupancy) == 0
        segs = {A: position_segments(room_segments(free, occ.resolution, A), occ, home.xy) for A in CORES_M2}
        ok_pos = answerable(occ, home.xy, QUESTION_RADIUS_M)
        for protocol in PROTOCOLS:
            for seed in (args.seeds if protocol.startswith("random") else [0]):
                r = collect(home, occ, gen, classes, infer_cfg, tcfg, protocol, seed)
                for v, pred in variants(r, home.xy, segs, home.places, occ).items():
                    rows.append(dict(home=name, protocol=protocol, seed=seed, variant=v,
                                     **counts(r, pred, ok_pos, home.places)))
        print(f"{name} done", flush=True)
    df = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "probe.csv", index=False)
    t = pooled(df).unstack("protocol")
    cols = [("acc", p) for p in PROTOCOLS] + [(k, p) for p in PROTOCOLS[:2] for k in ("taught places", "never-taught")] \
        + [("reproduced", p) for p in PROTOCOLS]
    t = t[cols].sort_values(("acc", PROTOCOLS[0]), ascending=False)
    pd.set_option("display.width", 250)
    pd.set_option("display.max_rows", 500)
    print(t.round(3).to_string())
    for label, fam in (("a rooms + post", [v for v in t.index if v.startswith("a rooms") and v.endswith("post w=1.0")]),
                       ("c dist + post", [v for v in t.index if v.startswith("c dist") and v.endswith("post w=1.0")]),
                       ("c dist + any fallback", [v for v in t.index if v.startswith("c dist")]),
                       ("d sight + post", [v for v in t.index if v.startswith("d sight") and v.endswith("post w=1.0")]),
                       ("e veto + post", [v for v in t.index if v.startswith("e dist") and v.endswith("post w=1.0")])):
        print(f"leave-one-home-out, {label}:")
        print(loho(df, fam).round(3).to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
