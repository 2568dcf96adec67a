"""Shared test helpers: the repository root, the optional real data in ../shared/data."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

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
