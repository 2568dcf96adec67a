"""Shared test helpers: the repository root, the optional real data in ../shared/data, the slow
module fixtures built in the background from the session's start (tests/background.py)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from background import Builds

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"


def shared_dataset(name: str) -> Path:
    """Path of a real data set in ../shared/data, or skip the test with a clear message."""
    path = SHARED_DATA / name
    if not path.is_dir():
        pytest.skip(f"real data set '{name}' not found at {path} (only present on the maintainers' machines)")
    return path


@pytest.fixture
def repo_root() -> Path:
    return ROOT


def refuse_writes_to(monkeypatch, folder: Path) -> None:
    """``folder`` read-only as ``os.access`` sees it: the check a user who is not root meets (root writes anywhere)."""
    real = os.access

    def access(path, mode, *a, **k):
        if os.path.realpath(path) == os.path.realpath(folder) and mode & os.W_OK:
            return False
        return real(path, mode, *a, **k)

    monkeypatch.setattr(os, "access", access)


@pytest.fixture(autouse=True, scope="session")
def _compose_cache(tmp_path_factory):
    """Keep the commands' composition cache (core.config.compose_cached) out of the user's ~/.cache;
    subprocesses inherit it through the environment."""
    old = os.environ.get("SPCOMAPGAN_CACHE_DIR")
    os.environ["SPCOMAPGAN_CACHE_DIR"] = str(tmp_path_factory.mktemp("spcomapgan-cache"))
    yield
    if old is None:
        os.environ.pop("SPCOMAPGAN_CACHE_DIR", None)
    else:
        os.environ["SPCOMAPGAN_CACHE_DIR"] = old


# the modules whose fixture is a minute or more of subprocesses or compilation: the function that builds its folder,
# started when the session starts (tests/background.py) so that it runs on the second core beside
# the other tests, which run first (pytest_collection_modifyitems); a build that starts from another
# module's folder names that module (its build is queued too, first)
BACKGROUND_BUILDS = {
    "test_training_compile.py": "test_training_compile:train_compiled",
    "test_e2e.py": "test_e2e:build_smoke_repo",
    "test_params_gate.py": "test_params_gate:build_project",
    "test_repro_reruns.py": ("test_repro_reruns:rerun_a_copy", "test_e2e.py"),
    "test_schema_rerun.py": "test_schema_rerun:build_recorded",
    "test_dvc_remote.py": ("test_dvc_remote:push_and_pull", "test_e2e.py"),
}
_BUILDS = pytest.StashKey()


def pytest_collection_modifyitems(session, config, items):
    """The modules that wait for a background build run last, in BACKGROUND_BUILDS' order (the
    queue's): the foreground runs everything else while the builds run, and waits for none of them."""
    last = list(BACKGROUND_BUILDS)
    items.sort(key=lambda item: last.index(item.path.name) + 1 if item.path.name in last else 0)


@pytest.fixture(autouse=True, scope="session")
def _background_builds(request, tmp_path_factory, _compose_cache):
    """Queue the builds of the collected modules of BACKGROUND_BUILDS, in the session's order
    (after the composition cache is set: the builds' subprocesses inherit it)."""
    specs = {m: b if isinstance(b, tuple) else (b,) for m, b in BACKGROUND_BUILDS.items()}  # (target, *after)
    collected = dict.fromkeys(item.path.name for item in request.session.items)
    jobs = {}
    for m in dict.fromkeys(m for c in collected if c in specs for m in (*specs[c][1:], c)):
        target, *after = specs[m]
        jobs[m] = (target, tmp_path_factory.mktemp(m.removesuffix(".py")), *(jobs[a][1] for a in after))
    builds = Builds(jobs, tmp_path_factory.mktemp("background") if jobs else None)
    request.config.stash[_BUILDS] = builds
    yield
    builds.stop()


def background_build(request, module: str) -> Path:
    """The folder that ``module``'s entry of BACKGROUND_BUILDS built (waits for it)."""
    return request.config.stash[_BUILDS].wait(module)
