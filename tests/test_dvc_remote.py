"""A DVC remote round trip: build, ``dvc push`` to a local-folder remote, then a fresh clone ``dvc pull``s
and ``dvc repro`` reruns nothing.

In a temporary folder: ``git clone`` this repository's committed HEAD (not the working tree, which
may hold others' uncommitted edits), compose the smoke configuration into ``params.yaml``,
``dvc repro`` the leading stages (plans, rasterise, conditions, ``train@unet``: every kind of
output, a data folder, a model, a plot and ``cache: false`` reports, in well under a minute; the
whole smoke pipeline trains seven models, which is :mod:`test_e2e`'s job), add a local-folder
remote as the default, ``dvc push``, and commit the smoke ``params.yaml`` and ``dvc.lock``. A
second ``git clone`` of that commit, with its own empty cache, ``dvc pull``s: its outputs are the
first clone's bytes, ``dvc status`` is clean and ``dvc repro`` skips every stage.

Every command runs with this interpreter: ``dvc`` as ``sys.executable -m dvc``, and the stages'
``python`` is this one (first on ``PATH``) importing the clone's own ``src/`` (``PYTHONPATH``),
so the code that runs is the code DVC hashes.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

TARGETS = ["conditions", "train@unet"]  # with their upstream stages: plans, rasterise (and any checks before them)
STAGES = {"plans", "rasterise", "conditions", "train@unet"}

pytestmark = pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(),
                                reason="needs git and a git checkout of the repository")


def _env(clone: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["PYTHONPATH"] = str(clone / "src")
    env["DVC_NO_ANALYTICS"] = "1"
    env.setdefault("OMP_NUM_THREADS", "1")
    for key in ("GIT_DIR", "GIT_WORK_TREE", "GIT_INDEX_FILE"):  # a git hook's variables would point at this repository
        env.pop(key, None)
    return env


def _run(args: list[str], cwd: Path) -> str:
    proc = subprocess.run(args, cwd=cwd, env=_env(cwd), capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(map(str, args))} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout + proc.stderr


def _dvc(cwd: Path, *args: str) -> str:
    return _run([sys.executable, "-m", "dvc", *args], cwd)


def _git(cwd: Path, *args: str) -> str:
    return _run(["git", "-c", "user.name=test", "-c", "user.email=test@example.invalid", *args], cwd)


def _outputs(clone: Path) -> dict[str, bytes]:
    files = [*sorted((clone / "data").rglob("*")), *sorted((clone / "reports" / "rasterise").rglob("*")),
             *sorted((clone / "reports" / "train" / "unet").rglob("*"))]
    return {str(p.relative_to(clone)): p.read_bytes() for p in files if p.is_file()}


def test_push_then_a_fresh_clone_pulls_and_reruns_nothing(tmp_path):
    first, second, remote = tmp_path / "first", tmp_path / "second", tmp_path / "remote"
    _git(tmp_path, "clone", "-q", str(ROOT), str(first))
    _run([sys.executable, "-m", "spcomapgan.cli", "compose", "experiment=smoke"], first)
    out = _dvc(first, "repro", *TARGETS)
    ran = {line.split("'")[1] for line in out.splitlines() if line.startswith("Running stage")}
    assert STAGES <= ran, out
    _dvc(first, "remote", "add", "-d", "local", str(remote))
    out = _dvc(first, "push", "--with-deps", *TARGETS)
    assert "pushed" in out, out
    assert "in sync" in _dvc(first, "status", "--cloud", "--with-deps", *TARGETS)
    _git(first, "add", "-A")  # params.yaml, dvc.lock, .dvc/config (the remote), the cache: false reports
    _git(first, "commit", "-q", "-m", "smoke outputs, pushed to a local remote")

    _git(tmp_path, "clone", "-q", str(first), str(second))
    assert not (second / "data").exists() and not (second / ".dvc" / "cache").exists()
    out = _dvc(second, "pull", "--with-deps", *TARGETS)
    assert "fetched" in out or "added" in out, out
    built, pulled = _outputs(first), _outputs(second)
    assert any(f.startswith("data/models/unet/") for f in pulled) and any(f.startswith("data/raster/") for f in pulled)
    assert sorted(pulled) == sorted(built)
    assert not [f for f in built if built[f] != pulled[f]], "pulled outputs differ from the pushed ones"

    assert "Data and pipelines are up to date." in _dvc(second, "status", "--with-deps", *TARGETS)
    out = _dvc(second, "repro", *TARGETS)
    assert "Running stage" not in out, out
    assert all(f"Stage '{s}' didn't change, skipping" in out for s in ran), out
    assert "Data and pipelines are up to date." in out, out
    assert _git(second, "status", "--porcelain").strip() == "", "the pulled clone's git tree changed"
