"""Parallel rasterisation at scale: plans/s and peak memory per ``rasterise.n_jobs``. Run by hand, never by CI.

    python benchmarks/rasterise_scale.py                          # 100,000 procedural plans, n_jobs 1, 2, -1
    python benchmarks/rasterise_scale.py --plans 20000 --jobs 1 2 # fewer plans, some settings

The plans stage generates the procedural plans once, streaming them into the plans store
(``<tmp>/plans/train.jsonl.gz``; no more than one plan in memory at a time). Then the rasterise
stage (``run_rasterise``: shards, index, stats.json, skipped.csv, preview) runs on that store
once per ``n_jobs`` setting, each in a fresh Python process, so each peak-memory figure is
that setting's own: ``resource.getrusage`` of the process itself (the parent: it reads the
records and writes the shards) and of its children (the worker processes; Linux reports the
largest one). ``total`` is parent + workers x largest worker, an upper bound on the memory held at once.
Every setting's outputs are hashed; the table says whether they equal the first setting's.
The load average (``os.getloadavg``, 1 min) is printed before and after each setting:
the machine may be shared, so read the figures with it.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import shutil
import subprocess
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
from spcomapgan.raster.rasterise import resolve_n_jobs  # noqa: E402


def config(n: int, grid_size: int, shard_size: int | None) -> dict:
    overrides = [f"plans.splits.train={n}", "plans.splits.val=0", "plans.splits.test=0", f"rasterise.grid_size={grid_size}"]
    if shard_size:
        overrides.append(f"rasterise.shard_size={shard_size}")
    return compose(ROOT / "conf", overrides)


def usage() -> dict:
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return {"rss_self_mib": me.ru_maxrss / 1024, "rss_child_mib": kids.ru_maxrss / 1024,
            "cpu_self_s": me.ru_utime + me.ru_stime, "cpu_children_s": kids.ru_utime + kids.ru_stime}


def child(args: argparse.Namespace) -> None:
    """One stage in this (fresh) process; the last stdout line is a JSON record."""
    cfg = config(args.plans, args.grid_size, args.shard_size)
    work = Path(args.workdir)
    t0 = time.perf_counter()
    if args.child == "plans":
        run_plans(cfg["plans"], work / "plans")
    else:
        raster_cfg = dict(cfg["rasterise"], n_jobs=args.n_jobs)
        out = work / f"out_{args.n_jobs}"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run_rasterise(raster_cfg, work / "plans", out / "raster", out / "reports")
    print(json.dumps({"seconds": time.perf_counter() - t0, **usage()}))


def run_child(args: argparse.Namespace, stage: str, work: Path, n_jobs: int = 1) -> dict:
    cmd = [sys.executable, __file__, "--child", stage, "--workdir", str(work), "--plans", str(args.plans),
           "--grid-size", str(args.grid_size), "--n-jobs", str(n_jobs)]
    if args.shard_size:
        cmd += ["--shard-size", str(args.shard_size)]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)  # progress bars go to the terminal (stderr)
    if proc.returncode:
        sys.exit(f"{stage} (n_jobs={n_jobs}) failed with status {proc.returncode}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def digest(folder: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(str(f.relative_to(folder)).encode() + b"\0")
        h.update(hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "load average: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plans", type=int, default=100_000, help="procedural plans (train split; default 100,000)")
    ap.add_argument("--jobs", type=int, nargs="+", default=[1, 2, -1], help="rasterise.n_jobs settings (default 1 2 -1)")
    ap.add_argument("--grid-size", type=int, default=64)
    ap.add_argument("--shard-size", type=int, default=None, help="rasterise.shard_size (default: conf/rasterise)")
    ap.add_argument("--workdir", default=None, help="keep the plans store and outputs here (default: a temporary folder)")
    ap.add_argument("--child", choices=["plans", "rasterise"], help=argparse.SUPPRESS)
    ap.add_argument("--n-jobs", type=int, default=1, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args)
        return
    cores = resolve_n_jobs(-1)
    print(f"{args.plans:,} procedural plans, G = {args.grid_size}, {cores} core(s) available; {uptime()}")
    tmp = None if args.workdir else tempfile.mkdtemp(prefix="rasterise_scale_")
    work = Path(args.workdir or tmp)
    work.mkdir(parents=True, exist_ok=True)
    try:
        if not (work / "plans" / "train.jsonl.gz").exists():
            p = run_child(args, "plans", work)
            store = (work / "plans" / "train.jsonl.gz").stat().st_size / 2**20
            print(f"plans stage: {p['seconds']:.1f} s ({args.plans / p['seconds']:.0f} plans/s), "
                  f"peak RSS {p['rss_self_mib']:.0f} MiB, store {store:.0f} MiB")
        rows, first = [], None
        for n_jobs in args.jobs:
            load0 = os.getloadavg()[0]
            r = run_child(args, "rasterise", work, n_jobs)
            load1 = os.getloadavg()[0]
            out = work / f"out_{n_jobs}"
            d = digest(out)
            size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file()) / 2**20
            first = first or d
            if not args.workdir:
                shutil.rmtree(out)
            workers = resolve_n_jobs(n_jobs)
            total = r["rss_self_mib"] + (workers * r["rss_child_mib"] if workers > 1 else 0)
            rows.append([f"{n_jobs}", f"{workers}", f"{r['seconds']:.1f}", f"{args.plans / r['seconds']:.0f}",
                         f"{r['rss_self_mib']:.0f}", f"{r['rss_child_mib']:.0f}" if workers > 1 else "-", f"{total:.0f}",
                         f"{r['cpu_self_s']:.0f} / {r['cpu_children_s']:.0f}", f"{load0:.2f} → {load1:.2f}",
                         f"{size:.0f}", "yes" if d == first else "NO"])
            print(f"n_jobs={n_jobs}: {r['seconds']:.1f} s", file=sys.stderr)
        base = float(rows[0][2])
        head = ["n_jobs", "workers", "seconds", "plans/s", "speed-up", "peak RSS parent MiB", "largest worker MiB",
                "total MiB", "CPU s parent / workers", "load 1 min", "outputs MiB", "bytes = first"]
        body = [r[:4] + [f"{base / float(r[2]):.2f}x"] + r[4:] for r in rows]
        print("\n| " + " | ".join(head) + " |\n|" + "---|" * len(head))
        for r in body:
            print("| " + " | ".join(r) + " |")
        print(f"\n{uptime()}")
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
