"""A bad parameter stops `dvc exp run` in seconds, naming its key, before any stage's outputs are removed.

The ``check_params`` stage (first in dvc.yaml, every stage depends on its constant output)
validates the whole of params.yaml; DVC removes a stage's outputs only just before running it,
so a failing check leaves ``data/raster`` and the reports of the last good run in place.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT, background_build


# dvc exp run commits in the copy: a clean CI machine may have no git identity
GIT_IDENTITY = {"GIT_AUTHOR_NAME": "test", "GIT_AUTHOR_EMAIL": "test@example.invalid",
                "GIT_COMMITTER_NAME": "test", "GIT_COMMITTER_EMAIL": "test@example.invalid"}


def _run(args, cwd, check=True):
    proc = subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=900, env={**os.environ, **GIT_IDENTITY})
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, args))} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def build_project(repo: Path) -> None:
    """A git + DVC copy of the project in ``repo`` on the smoke configuration, rasterised once."""
    for name in ("src", "stages", "conf"):
        shutil.copytree(ROOT / name, repo / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    for name in ("dvc.yaml", ".dvcignore", ".gitignore"):
        shutil.copy(ROOT / name, repo / name)
    (repo / "conf" / "config.yaml").write_text(
        (repo / "conf" / "config.yaml").read_text().replace("  - experiment: null", "  - experiment: smoke"))
    _run([sys.executable, "-m", "spcomapgan.cli", "compose"], repo)
    _run(["git", "init", "-q"], repo)
    _run([sys.executable, "-m", "dvc", "init", "-q"], repo)
    _run([sys.executable, "-m", "dvc", "config", "hydra.enabled", "true"], repo)
    _run([sys.executable, "-m", "dvc", "repro", "rasterise"], repo)
    _run(["git", "add", "-A"], repo)
    _run(["git", "commit", "-q", "-m", "smoke"], repo)


@pytest.fixture(scope="module")
def project(request):
    """:func:`build_project`'s folder, built in the background from the session's start
    (conftest.BACKGROUND_BUILDS)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    return background_build(request, "test_params_gate.py")


# a value out of range and one of the wrong type through `dvc exp run` (about 9 s each); every
# field's own messages are tested without DVC (test_params_schema.py)
@pytest.mark.parametrize("override, key", [
    ("rasterise.grid_size=48", "rasterise.grid_size"),
    ("rasterise.grid_size=abc", "rasterise.grid_size"),
])
def test_bad_parameter_stops_before_any_stage(project, override, key):
    raster = {p.relative_to(project): p.read_bytes() for p in sorted((project / "data" / "raster").rglob("*"))
              if p.is_file()}
    assert raster
    t0 = time.perf_counter()
    proc = _run([sys.executable, "-m", "dvc", "exp", "run", "-S", override], project, check=False)
    seconds = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out
    assert f"stage check_params: error: params.yaml: {key}" in out, out
    assert "Traceback" not in out
    assert "Running stage 'rasterise'" not in out and "Running stage 'plans'" not in out
    assert {p.relative_to(project): p.read_bytes() for p in sorted((project / "data" / "raster").rglob("*"))
            if p.is_file()} == raster  # nothing removed or rewritten
    assert seconds < 60, seconds
    _run(["git", "checkout", "--", "params.yaml"], project)


def test_good_parameter_change_reruns_only_what_it_touches(project):
    _run([sys.executable, "-m", "dvc", "repro", "conditions"], project)
    params = (project / "params.yaml").read_text()
    assert params.count("  noise: 0.1\n  seed: 0\n") == 1  # conditions.noise
    (project / "params.yaml").write_text(params.replace("  noise: 0.1\n  seed: 0\n", "  noise: 0.2\n  seed: 0\n"))
    try:
        proc = _run([sys.executable, "-m", "dvc", "repro", "conditions"], project)
        ran = [ln.split("'")[1] for ln in proc.stdout.splitlines() if ln.startswith("Running stage")]
        # the check reran (params.yaml changed) but its output did not, so plans and rasterise did not
        assert ran == ["check_params", "conditions"], proc.stdout
    finally:
        (project / "params.yaml").write_text(params)
