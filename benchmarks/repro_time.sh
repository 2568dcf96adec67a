#!/usr/bin/env bash
# Time a full default `dvc repro` from a fresh clone, stage by stage.
#
#   benchmarks/repro_time.sh [REPOSITORY [WORKDIR]]
#
# Clones REPOSITORY (default: this checkout's committed HEAD) into WORKDIR (default: a new
# temporary folder), runs `dvc repro` there with an empty DVC cache (so every stage runs) and an
# empty torch kernel cache (TORCHINDUCTOR_CACHE_DIR, unless set), and prints
# one row per stage (wall seconds from "Running stage" to the next), the total, the machine's
# cores, load and dense-convolution rate (train_throughput.dense_conv_rate, 3 s) before and after,
# and whether every output equals the committed dvc.lock's. The rate says how fast the machine
# was: a shared VM's speed moves by up to ~1.7x between runs, so compare totals at similar rates.
# The clone is kept (its path is printed); the log is WORKDIR/repro.log. Run it on an idle
# machine: anything beside it slows the trainings (two torch jobs on 2 cores: ~10x).
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
repo="${1:-$here}"
work="${2:-$(mktemp -d -t spcomapgan-repro-XXXXXX)}"
mkdir -p "$work"
git clone -q "$repo" "$work/repo"
cd "$work/repo"
cp dvc.lock "$work/dvc.lock.committed"
# a fresh machine has no compiled kernels either (compile: auto): an empty torch inductor cache,
# unless the caller names one
export TORCHINDUCTOR_CACHE_DIR="${TORCHINDUCTOR_CACHE_DIR:-$work/torchinductor}"
echo "clone: $work/repo (commit $(git rev-parse --short HEAD)), $(nproc) cores"
echo "load before: $(uptime)"
conv_rate() {
    python -c "import sys; sys.path.insert(0, '$here/benchmarks'); from train_throughput import dense_conv_rate; print(f'{dense_conv_rate(2, 3.0):.1f}')" 2>/dev/null
}
echo "dense convolution before: $(conv_rate) GFLOP/s"

python - "$work" <<'PY'
import os, subprocess, sys, time, yaml
from pathlib import Path

work = Path(sys.argv[1])
t0 = time.monotonic()
starts, order = {}, []
with open(work / "repro.log", "w") as log:
    # unbuffered: DVC's "Running stage" lines must arrive when printed, not when the pipe's buffer fills
    proc = subprocess.Popen(["dvc", "repro"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    for line in proc.stdout:
        log.write(line)
        if line.startswith("Running stage '"):
            name = line.split("'")[1]
            starts[name] = time.monotonic()
            order.append(name)
    rc = proc.wait()
end = time.monotonic()
bounds = [starts[n] for n in order] + [end]
print(f"\n| stage | wall s |\n|---|---:|")
for i, name in enumerate(order):
    print(f"| {name} | {bounds[i + 1] - bounds[i]:.1f} |")
print(f"| **total** (dvc repro, {len(order)} stages) | **{end - t0:.1f}** ({(end - t0) / 60:.1f} min) |")
if rc != 0:
    sys.exit(f"dvc repro failed (exit {rc}); see {work / 'repro.log'}")

committed = yaml.safe_load((work / "dvc.lock.committed").read_text())["stages"]
fresh = yaml.safe_load(Path("dvc.lock").read_text())["stages"]
differ = [f"{stage}: {out['path']}" for stage, entry in fresh.items() for out in entry.get("outs", [])
          if {o["path"]: o.get("md5") for o in committed.get(stage, {}).get("outs", [])}.get(out["path"]) != out.get("md5")]
print("\noutputs equal to the committed dvc.lock: " + ("all" if not differ else f"no, {len(differ)} differ: " + "; ".join(differ)))
PY
echo "load after: $(uptime)"
echo "dense convolution after: $(conv_rate) GFLOP/s"
