"""A bad parameter stops `dvc exp run` in seconds, naming its key, before any stage's outputs are removed.

The ``check_params`` stage (first in dvc.yaml, every stage depends on its constant output)
validates the whole of params.yaml; DVC removes a stage's outputs only just before running it,
so a failing check leaves ``data/raster`` and the reports of the last good run in place.

The commands are a minute of subprocesses, so the background queue (tests/background.py) runs
them in the project it builds (:func:`build_project`), while the other tests run; the tests here
read what each command printed, how long it took and what ``data/raster`` held before and after.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT, background_build
from projects import dvc, git, run


# a value out of range and one of the wrong type through `dvc exp run` (about 9 s each); every
# field's own messages are tested without DVC (test_params_schema.py)
BAD = {"out_of_range": ("rasterise.grid_size=48", "rasterise.grid_size"),
       "wrong_type": ("rasterise.grid_size=abc", "rasterise.grid_size")}
NOISE, NOISE_CHANGED = "  noise: 0.1\n  seed: 0\n", "  noise: 0.2\n  seed: 0\n"  # conditions.noise in params.yaml


def _raster_digest(repo: Path) -> dict[str, str]:
    return {str(p.relative_to(repo)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((repo / "data" / "raster").rglob("*")) if p.is_file()}


def build_project(dest: Path) -> None:
    """A git + DVC copy of the project in ``dest/repo`` on the smoke configuration, rasterised once;
    then the commands the tests read, each one's result in ``dest/<name>.json``: every bad
    parameter of :data:`BAD` through ``dvc exp run`` (its exit status, output, seconds and
    ``data/raster`` before and after), then a good change of ``conditions.noise``
    (``good_change.json``: ``noise_lines`` in params.yaml before it and the stages ``dvc repro``
    ran)."""
    repo = dest / "repo"
    for name in ("src", "stages", "conf"):
        shutil.copytree(ROOT / name, repo / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    for name in ("dvc.yaml", ".dvcignore", ".gitignore"):
        shutil.copy(ROOT / name, repo / name)
    (repo / "conf" / "config.yaml").write_text(
        (repo / "conf" / "config.yaml").read_text().replace("  - experiment: null", "  - experiment: smoke"))
    run([sys.executable, "-m", "spcomapgan.cli", "compose"], repo)
    git(repo, "init", "-q")
    dvc(repo, "init", "-q")
    dvc(repo, "config", "hydra.enabled", "true")
    dvc(repo, "repro", "rasterise")
    git(repo, "add", "-A")
    git(repo, "commit", "-q", "-m", "smoke")

    for name, (override, _) in BAD.items():
        before = _raster_digest(repo)
        t0 = time.perf_counter()
        proc = dvc(repo, "exp", "run", "-S", override, check=False)
        seconds = time.perf_counter() - t0
        (dest / f"{name}.json").write_text(json.dumps({
            "returncode": proc.returncode, "output": proc.stdout + proc.stderr, "seconds": seconds,
            "raster_before": before, "raster_after": _raster_digest(repo)}))
        git(repo, "checkout", "--", "params.yaml")

    dvc(repo, "repro", "conditions")
    params = (repo / "params.yaml").read_text()
    (repo / "params.yaml").write_text(params.replace(NOISE, NOISE_CHANGED))
    proc = dvc(repo, "repro", "conditions")
    ran = [ln.split("'")[1] for ln in proc.stdout.splitlines() if ln.startswith("Running stage")]
    (dest / "good_change.json").write_text(json.dumps({"noise_lines": params.count(NOISE), "ran": ran,
                                                       "output": proc.stdout}))


@pytest.fixture(scope="module")
def project(request):
    """:func:`build_project`'s folder, built in the background from the session's start
    (conftest.BACKGROUND_BUILDS)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    return background_build(request, "test_params_gate.py")


@pytest.mark.parametrize("name", list(BAD))
def test_bad_parameter_stops_before_any_stage(project, name):
    key = BAD[name][1]
    got = json.loads((project / f"{name}.json").read_text())
    out = got["output"]
    assert got["returncode"] != 0, out
    assert f"stage check_params: error: params.yaml: {key}" in out, out
    assert "Traceback" not in out
    assert "Running stage 'rasterise'" not in out and "Running stage 'plans'" not in out
    assert got["raster_before"] and got["raster_after"] == got["raster_before"]  # nothing removed or rewritten
    assert got["seconds"] < 60, got["seconds"]


def test_good_parameter_change_reruns_only_what_it_touches(project):
    got = json.loads((project / "good_change.json").read_text())
    assert got["noise_lines"] == 1  # conditions.noise, once in params.yaml
    # the check reran (params.yaml changed) but its output did not, so plans and rasterise did not
    assert got["ran"] == ["check_params", "conditions"], got["output"]
