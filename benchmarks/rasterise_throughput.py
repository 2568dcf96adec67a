"""Rasterisation throughput (plans/s on one core) and peak memory. Run by hand, never by CI.

    python benchmarks/rasterise_throughput.py                 # procedural + HOME'S at G=64
    python benchmarks/rasterise_throughput.py --stream 35000  # the full stages on 35,000 plans, peak RSS

The per-plan figure times `rasterise_plan` alone on plans already in memory (one process,
one thread). `--stream N` runs the plans and rasterise stages end to end on N procedural
plans in a temporary folder and prints the peak resident memory, which stays bounded
because both stages stream and the rasteriser holds one shard at a time.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
os.environ.setdefault("OMP_NUM_THREADS", "1")

from spcomapgan.pipeline.compose import compose  # noqa: E402
from spcomapgan.pipeline.plans import run_plans  # noqa: E402
from spcomapgan.pipeline.rasterise import run_rasterise  # noqa: E402
from spcomapgan.plans.homes_r2v import list_homes_r2v, read_homes_r2v  # noqa: E402
from spcomapgan.plans.model import PlanError  # noqa: E402
from spcomapgan.plans.procedural.generator import generate_split  # noqa: E402
from spcomapgan.raster.rasterise import rasterise_plan  # noqa: E402


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def time_rasterise(plans, classes, grid_size: int, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for p in plans:
            try:
                rasterise_plan(p, classes, grid_size)
            except ValueError:
                pass
        best = min(best, time.perf_counter() - t0)
    return len(plans) / best


def procedural(n: int, grid_size: int) -> None:
    cfg = compose(ROOT / "conf")["plans"]
    t0 = time.perf_counter()
    plans = list(generate_split(0, "train", n, cfg["generator"], cfg["category_map"]))
    gen = n / (time.perf_counter() - t0)
    rate = time_rasterise(plans, cfg["classes"], grid_size)
    print(f"procedural  G={grid_size}: generate {gen:8.0f} plans/s, rasterise {rate:8.0f} plans/s/core ({n} plans)")


def homes(grid_size: int) -> None:
    root = ROOT.parent / "shared" / "data" / "homes_r2v"
    if not root.is_dir():
        print(f"HOME'S: skipped ({root} not found)")
        return
    cfg = compose(ROOT / "conf", ["plans=homes_r2v"])["plans"]
    t0 = time.perf_counter()
    plans = []
    for f in list_homes_r2v(root):
        try:
            plans.append(read_homes_r2v(f, root, cfg["category_map"], cfg["icons"], cfg["door_width_m"]))
        except PlanError:
            pass
    read = len(plans) / (time.perf_counter() - t0)
    rate = time_rasterise(plans, cfg["classes"], grid_size)
    print(f"HOME'S R2V  G={grid_size}: read     {read:8.0f} plans/s, rasterise {rate:8.0f} plans/s/core ({len(plans)} plans)")


def stream(n: int, grid_size: int) -> None:
    cfg = compose(ROOT / "conf", [f"plans.splits.train={n}", "plans.splits.val=0", "plans.splits.test=0",
                                  f"rasterise.grid_size={grid_size}"])
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_plans(cfg["plans"], Path(tmp) / "plans")
        t1 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run_rasterise(cfg["rasterise"], Path(tmp) / "plans", Path(tmp) / "raster", Path(tmp) / "reports")
        t2 = time.perf_counter()
        size = sum(p.stat().st_size for p in Path(tmp).rglob("*") if p.is_file()) / 2**20
    print(f"stream {n} plans G={grid_size}: plans stage {t1 - t0:.1f} s, rasterise stage {t2 - t1:.1f} s "
          f"({n / (t2 - t1):.0f} plans/s incl. I/O), outputs {size:.0f} MiB, peak RSS {peak_rss_mib():.0f} MiB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid-size", type=int, default=64)
    ap.add_argument("--plans", type=int, default=2000, help="procedural plans for the per-plan timing")
    ap.add_argument("--stream", type=int, default=0, help="also run both stages on this many plans")
    args = ap.parse_args()
    procedural(args.plans, args.grid_size)
    homes(args.grid_size)
    print(f"peak RSS so far {peak_rss_mib():.0f} MiB")
    if args.stream:
        stream(args.stream, args.grid_size)


if __name__ == "__main__":
    main()
