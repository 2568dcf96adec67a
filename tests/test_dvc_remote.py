"""A DVC remote round trip on a copy of :mod:`test_e2e`'s smoke build: ``dvc push`` to a
local-folder remote, then a fresh ``git clone`` with its own empty cache ``dvc pull``s: its outputs
are the build's bytes, ``dvc status`` is clean and ``dvc repro`` skips every stage.

The smoke build is the whole pipeline (plans to report: data folders, seven models, plots and the
``cache: false`` reports), so every kind of output travels. The commands are half a minute of
subprocesses, so the background queue (tests/background.py) runs them after the smoke build, on a
copy of its folder (:func:`push_and_pull`), while the other tests run; the tests here read what
each command printed and what the two folders hold.

Every command runs as :mod:`projects` says: this interpreter's DVC, the folder's own code.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from conftest import background_build
from projects import dvc, git, printed

pytestmark = pytest.mark.skipif(shutil.which("git") is None or shutil.which("dvc") is None,
                                reason="needs git and dvc")

OUTPUT_FOLDERS = ("data", "reports")  # DVC's cached outputs and the cache: false reports beside them


def _not_dvc_tmp(folder: str, names: list[str]) -> list[str]:
    # .dvc/tmp holds the locks of commands running in the smoke build (its tests read it too)
    return ["tmp"] if Path(folder).name == ".dvc" else []


def push_and_pull(dest: Path, smoke: Path) -> None:
    """Copy the smoke build ``smoke`` to ``dest/first``, push its outputs to ``dest/remote`` and
    commit it; ``git clone`` that commit to ``dest/second`` and pull there. Each command's output
    is ``dest/<step>.log``; ``dest/clone.json`` says what the fresh clone held before its pull."""
    if not (smoke / "dvc.lock").is_file():
        raise AssertionError(f"the smoke build this round trip starts from did not finish: {smoke}")
    first, second, remote = dest / "first", dest / "second", dest / "remote"
    shutil.copytree(smoke, first, symlinks=True, ignore=_not_dvc_tmp)
    dvc(first, "remote", "add", "-d", "local", str(remote), threads=1)
    (dest / "push.log").write_text(printed(dvc(first, "push", threads=1)))
    (dest / "cloud_status.log").write_text(printed(dvc(first, "status", "--cloud", threads=1)))
    git(first, "add", "-A")  # params.yaml, dvc.lock, .dvc/config (the remote), the cache: false reports
    git(first, "commit", "-q", "-m", "smoke outputs, pushed to a local remote")
    git(dest, "clone", "-q", str(first), str(second))
    (dest / "clone.json").write_text(json.dumps({"data": (second / "data").exists(),
                                                 "cache": (second / ".dvc" / "cache").exists()}))
    (dest / "pull.log").write_text(printed(dvc(second, "pull", threads=1)))
    (dest / "status.log").write_text(printed(dvc(second, "status", threads=1)))
    (dest / "repro.log").write_text(printed(dvc(second, "repro", threads=1)))
    (dest / "git_status.log").write_text(printed(git(second, "status", "--porcelain")))


@pytest.fixture(scope="module")
def round_trip(request) -> Path:
    return background_build(request, "test_dvc_remote.py")


def _outputs(repo: Path) -> dict[str, bytes]:
    files = [p for folder in OUTPUT_FOLDERS for p in sorted((repo / folder).rglob("*")) if p.is_file()]
    return {str(p.relative_to(repo)): p.read_bytes() for p in files}


def test_push_then_a_fresh_clone_pulls_the_same_bytes(round_trip):
    assert "pushed" in (round_trip / "push.log").read_text()
    assert "in sync" in (round_trip / "cloud_status.log").read_text()
    assert json.loads((round_trip / "clone.json").read_text()) == {"data": False, "cache": False}
    pull = (round_trip / "pull.log").read_text()
    assert "fetched" in pull or "added" in pull, pull
    built, pulled = _outputs(round_trip / "first"), _outputs(round_trip / "second")
    assert any(f.startswith("data/models/") for f in pulled) and any(f.startswith("data/raster/") for f in pulled)
    assert sorted(pulled) == sorted(built)
    assert not [f for f in built if built[f] != pulled[f]], "pulled outputs differ from the pushed ones"


def test_the_pulled_clone_is_up_to_date_and_reruns_nothing(round_trip):
    assert "Data and pipelines are up to date." in (round_trip / "status.log").read_text()
    out = (round_trip / "repro.log").read_text()
    assert "Running stage" not in out, out
    stages = {line.split("'")[1] for line in out.splitlines() if line.endswith("didn't change, skipping")}
    assert {"plans", "rasterise", "conditions", "train@unet", "infer", "report"} <= stages, out
    assert "Data and pipelines are up to date." in out, out
    assert (round_trip / "git_status.log").read_text().strip() == "", "the pulled clone's git tree changed"
