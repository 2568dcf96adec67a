"""torch.compile of the training forwards (cfg ``compile``) and the batches per epoch the cosine
schedule counts (``ConditionDataModule.train_batches``)."""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import torch
from conftest import background_build
from test_training import NAMES, TINY, checkpoint_digest, synthetic_maps

from spcomapgan.completion import runtime
from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.datamodule import ConditionDataModule
from spcomapgan.completion.runtime import resolve_compile
from spcomapgan.completion.training import train_model

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning", "ignore::DeprecationWarning", "ignore::FutureWarning")


def test_compile_auto_follows_the_compiler_on_the_path(monkeypatch):
    assert resolve_compile(True) is True and resolve_compile(False) is False
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    monkeypatch.setattr(runtime.sys, "platform", "linux")
    monkeypatch.setattr(runtime.shutil, "which", lambda name: None)
    assert resolve_compile("auto", "cpu") is False
    monkeypatch.setattr(runtime.shutil, "which", lambda name: f"/usr/bin/{name}" if name == "clang++" else None)
    assert resolve_compile("auto", "cpu") is True
    monkeypatch.setattr(runtime.sys, "platform", "win32")
    assert resolve_compile("auto", "cpu") is False


def test_compile_auto_skips_runs_too_short_to_earn_the_compilation_back(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    monkeypatch.setattr(runtime.sys, "platform", "linux")
    monkeypatch.setattr(runtime.shutil, "which", lambda name: f"/usr/bin/{name}")
    assert resolve_compile("auto", "cpu", batches=1999, min_batches=2000) is False
    assert resolve_compile("auto", "cpu", batches=2000, min_batches=2000) is True
    assert resolve_compile("auto", "cpu", batches=None, min_batches=2000) is True  # not counted
    assert resolve_compile(True, "cpu", batches=1, min_batches=2000) is True  # an explicit setting wins


def test_a_short_auto_run_trains_eager_and_says_so(tmp_path):
    cfg = dict(mode="unet", max_epochs=1, batch_size=4, progress_bar=False, compile="auto", compile_min_batches=10**6, **TINY)
    _, meta = load_generator(train_model(synthetic_maps(8, g=8), None, NAMES, cfg, tmp_path))
    assert meta["training"]["compile"] == "auto: off" and meta["training"]["compile_min_batches"] == 10**6


@pytest.mark.parametrize("bad", ["yes", 1, None])
def test_compile_setting_is_checked(bad, tmp_path):
    with pytest.raises(ValueError, match="compile"):
        train_model(synthetic_maps(4), None, NAMES, {"compile": bad, "max_epochs": 1}, tmp_path)


@pytest.mark.parametrize("bad", [-1, 2.5, True, "many"])
def test_compile_min_batches_is_checked(bad, tmp_path):
    with pytest.raises(ValueError, match="compile_min_batches"):
        train_model(synthetic_maps(4), None, NAMES, {"compile_min_batches": bad, "max_epochs": 1}, tmp_path)


@pytest.mark.parametrize("n, batch, world, drop_last, expected", [
    (20, 8, 1, False, 3), (20, 8, 1, True, 2), (16, 8, 1, True, 2), (8, 8, 1, True, 1), (5, 8, 1, True, 1),
    (20, 8, 2, False, 2), (20, 8, 2, True, 1), (21, 4, 3, True, 1), (21, 4, 3, False, 2),
])
def test_train_batches_is_what_the_loader_yields(n, batch, world, drop_last, expected):
    dm = ConditionDataModule(synthetic_maps(n, g=16), None, len(NAMES), batch_size=batch, drop_last=drop_last)
    assert dm.train_batches(world) == expected
    if world == 1:
        assert len(dm.train_dataloader()) == expected




COMPILER = resolve_compile("auto", "cpu")


def train_compiled(dest: Path) -> None:
    """One eager and two compiled trainings of the same tiny U-net, their folders ``dest/eager``,
    ``dest/compiled0`` and ``dest/compiled1``, with an inductor cache of their own (the first
    compiled run compiles, the second finds the kernels on disk). Seconds of compilation, so the
    background queue (tests/background.py) runs it while the other tests run; nothing where
    ``compile: auto`` is off (no C++ compiler)."""
    if not COMPILER:
        return
    with mock.patch.dict(os.environ, {"TORCHINDUCTOR_CACHE_DIR": str(dest / "inductor")}), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        train, val = synthetic_maps(24, g=8), synthetic_maps(4, g=8, seed=1)
        cfg = dict(mode="unet", max_epochs=2, batch_size=8, drop_last=True, seed_propagation=True,
                   progress_bar=False, lr=1e-3, lr_schedule="cosine", **TINY)
        train_model(train, val, NAMES, cfg, dest / "eager")
        for i in range(2):
            train_model(train, val, NAMES, {**cfg, "compile": True}, dest / f"compiled{i}")


@pytest.mark.skipif(not COMPILER,
                    reason="compile: auto is off here: torch.compile on CPU needs a C++ compiler ($CXX, g++, c++ or clang++) on the PATH, and not Windows")
def test_compiled_training_is_deterministic_and_writes_an_eager_checkpoint(request):
    runs = background_build(request, "test_training_compile.py")
    assert checkpoint_digest(runs / "compiled0" / "generator.pt") == checkpoint_digest(runs / "compiled1" / "generator.pt")
    (g_eager, meta_eager), (g_comp, meta) = load_generator(runs / "eager" / "generator.pt"), \
        load_generator(runs / "compiled0" / "generator.pt")
    assert list(g_comp.state_dict()) == list(g_eager.state_dict())  # in place: no "_orig_mod." names
    assert meta["training"]["compile"] is True and "compile" not in meta_eager["training"]
    rows = (runs / "compiled0" / "metrics.csv").read_text().splitlines()[1:]
    assert len(rows) == 2 and np.isfinite([float(r.split(",")[5]) for r in rows]).all()  # validated (eager forward)
