"""Resumable training (stage `train@<model>`): a killed run continues from its last completed epoch
and writes the same bytes as a run never interrupted; Lightning DDP on two CPU processes."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import torch
from conftest import ROOT
from test_training import NAMES, synthetic_maps

import spcomapgan.completion.training as training
import spcomapgan.pipeline.train as stage
from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.training import MapCompletionModule
from spcomapgan.core import io
from spcomapgan.pipeline.compose import compose
from spcomapgan.pipeline.train import RESUME_CHECKPOINT, run_train

G = 32
MODEL = "sngan"
pytestmark = pytest.mark.filterwarnings("ignore::UserWarning", "ignore::DeprecationWarning", "ignore::FutureWarning")

# The training run as the stage runs it, in a process of its own. With "block_epoch" it stops
# (sleeps) inside the first batch of that epoch (0-based), after the previous epoch's resume
# checkpoint is written, so that the test can kill it there.
DRIVER = textwrap.dedent("""
    import json, logging, sys, time, warnings
    warnings.filterwarnings("ignore")
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    args = json.loads(sys.argv[1])
    from spcomapgan.completion.training import MapCompletionModule
    from spcomapgan.pipeline.train import run_train
    if args.get("block_epoch") is not None:
        original = MapCompletionModule.training_step
        def blocking(self, batch, batch_idx):
            out = original(self, batch, batch_idx)
            if self.current_epoch == args["block_epoch"]:
                print("BLOCKED", flush=True)
                time.sleep(600)
            return out
        MapCompletionModule.training_step = blocking
    t0 = time.perf_counter()
    run_train(args["name"], args["cfg"], args["raster"], args["out"], args["reports"], args["resume"])
    print(f"WALL {time.perf_counter() - t0:.2f}", flush=True)
""")


@pytest.fixture(scope="module")
def raster(tmp_path_factory):
    """A tiny raster store (classes.json, one train and one val shard) of synthetic homes."""
    root = tmp_path_factory.mktemp("raster")
    io.write_json(root / "classes.json", {"classes": NAMES, "grid_size": G})
    for split, n, seed in (("train", 24, 0), ("val", 6, 1)):
        arrays = synthetic_maps(n, seed=seed)
        io.write_npz(root / split / "shard_00000.npz", {
            **arrays, "plan_ids": np.array([f"{split}_{i}" for i in range(n)]),
            "metres_per_cell": np.full(n, 0.1, np.float32),
        })
    return root


@pytest.fixture(autouse=True, scope="module")
def _restore_torch_threads():
    """The runs here use one thread (num_threads: 1; a shared 2-core machine stays fast); others' stay."""
    threads = torch.get_num_threads()
    yield
    torch.set_num_threads(threads)


def smoke_cfg(**kw):
    cfg = dict(compose(ROOT / "conf", ["experiment=smoke"])["train"][MODEL])
    cfg.update(max_epochs=3, progress_bar=False, num_threads=1, warm_start=None)  # trained alone, from scratch
    cfg.update(kw)
    return cfg


def layout(root):
    return dict(out=root / "models" / MODEL, reports=root / "reports" / MODEL, resume=root / "resume" / MODEL)


def train_here(raster, root, cfg):
    p = layout(root)
    return run_train(MODEL, cfg, raster, p["out"], p["reports"], p["resume"])


def driver(tmp_path, raster, root, cfg, block_epoch=None, env=None):
    script = tmp_path / "driver.py"
    script.write_text(DRIVER)
    args = {"name": MODEL, "cfg": cfg, "raster": str(raster), "block_epoch": block_epoch,
            **{k: str(v) for k, v in layout(root).items()}}
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
           **(env or {})}
    return [sys.executable, str(script), json.dumps(args)], env


def outputs(root):
    p = layout(root)
    files = {f.name: f.read_bytes() for f in sorted(p["out"].iterdir())}
    files["reports/metrics.csv"] = (p["reports"] / "metrics.csv").read_bytes()
    return files


@pytest.fixture(scope="module")
def reference(raster, tmp_path_factory):
    """An uninterrupted run of 3 epochs."""
    root = tmp_path_factory.mktemp("reference")
    train_here(raster, root, smoke_cfg())
    assert not layout(root)["resume"].exists(), "a successful run removes its resume folder"
    return outputs(root)


def test_killed_training_resumes_byte_identically(tmp_path, raster, reference, caplog):
    cfg = smoke_cfg()
    root = tmp_path / "run"
    p = layout(root)
    # the killed process cannot remove its temporary folders: keep them under this test's folder
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    cmd, env = driver(tmp_path, raster, root, cfg, block_epoch=1, env={"TMPDIR": str(scratch)})
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not (p["resume"] / RESUME_CHECKPOINT).exists():
            assert proc.poll() is None, f"the training ended early:\n{proc.communicate()[1]}"
            assert time.monotonic() < deadline, "no resume checkpoint after 120 s"
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    stale = sorted(p["out"].parent.glob(f".{MODEL}.*.tmp"))
    assert len(stale) == 1 and stale[0].is_dir(), "the killed run left its temporary output folder"
    assert not p["out"].exists()
    legacy = p["out"].parent / f".{MODEL}.k3j2x9a1.tmp"  # left by a writer from before pids were in the names
    legacy.mkdir()

    caplog.set_level(logging.INFO, logger="spcomapgan")
    train_here(raster, root, cfg)
    text = caplog.text
    assert f"train {MODEL}: resuming from epoch 1/3" in text
    assert "removed stale temporary folders" in text and stale[0].name in text and legacy.name in text
    assert outputs(root) == reference, "generator.pt and metrics.csv differ from the uninterrupted run"
    assert not list(p["out"].parent.glob(".*.tmp")) and not p["resume"].exists()
    _, meta = load_generator(p["out"] / "generator.pt")
    assert meta["training"]["epochs_run"] == 3 and "resume" not in meta["training"]


class _Interrupted(Exception):
    pass


def _crash_in_epoch(monkeypatch, epoch):
    original = MapCompletionModule.training_step

    def crashing(self, batch, batch_idx):
        if self.current_epoch == epoch:
            raise _Interrupted("simulated interruption")
        return original(self, batch, batch_idx)

    monkeypatch.setattr(MapCompletionModule, "training_step", crashing)


@pytest.mark.parametrize("case", ["after_last_epoch", "max_steps", "dropout"])
def test_interrupted_run_resumes_to_the_same_bytes(tmp_path, raster, reference, monkeypatch, caplog, case):
    """after_last_epoch: interrupted after the last epoch, before generator.pt (the rerun trains
    nothing more); max_steps: a step-limited run (it ends mid-epoch) interrupted in its second
    epoch; dropout: the torch random stream matters (restored from the checkpoint)."""
    cfg = {"after_last_epoch": smoke_cfg(), "max_steps": smoke_cfg(max_epochs=None, max_steps=5),
           "dropout": smoke_cfg(dropout=0.3)}[case]
    if case == "after_last_epoch":
        expected, resumed = reference, "resuming from epoch 3/3"
    else:
        train_here(raster, tmp_path / "uninterrupted", cfg)
        expected, resumed = outputs(tmp_path / "uninterrupted"), "resuming from epoch 1"
    root = tmp_path / "run"
    with monkeypatch.context() as m:
        if case == "after_last_epoch":
            m.setattr(training, "save_checkpoint", lambda *a, **k: (_ for _ in ()).throw(_Interrupted()))
        else:
            _crash_in_epoch(m, 1)
        with pytest.raises(_Interrupted):
            train_here(raster, root, cfg)
    assert (layout(root)["resume"] / RESUME_CHECKPOINT).exists()
    caplog.set_level(logging.INFO, logger="spcomapgan")
    train_here(raster, root, cfg)
    assert f"train {MODEL}: {resumed}" in caplog.text
    assert outputs(root) == expected


def test_changed_parameter_or_resume_false_discards_the_checkpoint(tmp_path, raster, reference, monkeypatch,
                                                                  caplog):
    root = tmp_path / "run"
    ckpt = layout(root)["resume"] / RESUME_CHECKPOINT
    caplog.set_level(logging.INFO, logger="spcomapgan")
    with monkeypatch.context() as m:
        _crash_in_epoch(m, 1)
        with pytest.raises(_Interrupted):
            train_here(raster, root, smoke_cfg())
    assert ckpt.exists() and not layout(root)["out"].exists()

    # another learning rate: the checkpoint is not used (the run equals a fresh one)
    train_here(raster, root, smoke_cfg(lr=3e-4))
    assert "discarding the resume checkpoint" in caplog.text and "other settings, data or code" in caplog.text
    assert "resuming" not in caplog.text
    changed = outputs(root)
    fresh = tmp_path / "fresh"
    train_here(raster, fresh, smoke_cfg(lr=3e-4))
    assert changed == outputs(fresh) != reference

    # resume: false: an interrupted run's checkpoint is removed and the run starts from epoch 1
    caplog.clear()
    with monkeypatch.context() as m:
        _crash_in_epoch(m, 1)
        with pytest.raises(_Interrupted):
            train_here(raster, root, smoke_cfg())
    assert ckpt.exists()
    train_here(raster, root, smoke_cfg(resume=False))
    assert "resume is false: removing the resume checkpoint" in caplog.text and "resuming" not in caplog.text
    assert outputs(root) == reference and not ckpt.parent.exists()

    # another accelerator or number of processes (devices: auto on another machine)
    caplog.clear()
    with monkeypatch.context() as m:
        _crash_in_epoch(m, 1)
        with pytest.raises(_Interrupted):
            train_here(raster, root, smoke_cfg())
    with monkeypatch.context() as m:
        m.setattr(stage, "_runtime", lambda trainer: "CUDAAccelerator x 4")
        train_here(raster, root, smoke_cfg())
    assert "it ran on CPUAccelerator x 1, this run on CUDAAccelerator x 4" in caplog.text
    assert outputs(root) == reference

    # an unreadable checkpoint is discarded too
    caplog.clear()
    ckpt.parent.mkdir(parents=True)
    ckpt.write_bytes(b"truncated")
    (ckpt.parent / f".{RESUME_CHECKPOINT}.999999999.tmp").write_bytes(b"left by a killed run")
    train_here(raster, root, smoke_cfg())
    assert "cannot be read" in caplog.text and "removed stale temporary files" in caplog.text
    assert outputs(root) == reference and not ckpt.parent.exists()


def test_distributed_sampler_shards_each_epoch():
    from spcomapgan.completion.datamodule import EpochSampler

    whole = list(EpochSampler(10, seed=3))
    shares = []
    for rank in range(3):
        s = EpochSampler(10, seed=3, num_replicas=3, rank=rank)
        shares.append(list(s))
        assert len(s) == 4 == len(shares[-1])
    assert sorted(set(sum(shares, []))) == sorted(whole)  # every map, two of them twice (padding)
    assert [x for trio in zip(*shares) for x in trio][:10] == whole
    s = EpochSampler(10, seed=3, num_replicas=3, rank=1)
    s.set_epoch(1)
    assert list(s) != shares[1] and all(e == 1 for e, _ in s)


def test_spawning_strategies_are_refused(tmp_path):
    cfg = {k: v for k, v in smoke_cfg(accelerator="cpu", devices=2, strategy="ddp_spawn").items() if k != "val_plans"}
    with pytest.raises(ValueError, match="use strategy 'ddp'"):
        training.train_model(synthetic_maps(8, seed=0), None, NAMES, cfg, tmp_path / "out")


@pytest.mark.skipif(not (torch.distributed.is_available() and torch.distributed.is_gloo_available()),
                    reason="torch.distributed with the gloo backend is not available in this torch build")
def test_ddp_on_two_cpu_processes(tmp_path, raster):
    cfg = smoke_cfg(max_epochs=2, accelerator="cpu", devices=2, strategy="ddp")
    root = tmp_path / "ddp"
    cmd, env = driver(tmp_path, raster, root, cfg)
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    p = layout(root)
    assert sorted(f.name for f in p["out"].iterdir()) == ["generator.pt", "metrics.csv"]
    assert not list(p["out"].parent.glob(".*.tmp")) and not p["resume"].exists()
    rows = (p["out"] / "metrics.csv").read_text().splitlines()
    assert len(rows) == 3 and [r.split(",")[:2] for r in rows[1:]] == [["0", "2"], ["1", "4"]]  # 24 maps / 2 / 8
    gen, meta = load_generator(p["out"] / "generator.pt", expected_grid_size=G, expected_classes=NAMES)
    assert meta["training"]["strategy"] == "ddp" and meta["training"]["devices"] == 2
    x = torch.zeros(2, len(NAMES) + 3, G, G)
    x[:, len(NAMES) + 2] = 1  # every cell free and unlabelled
    with torch.no_grad():
        y = gen(x)
    assert y.shape == (2, len(NAMES), G, G) and torch.isfinite(y).all()
    print(proc.stdout.strip().splitlines()[-1])
