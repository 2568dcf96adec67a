"""The infer and tune stages in worker processes (``infer.n_jobs``, ``tune.n_jobs``): the outputs are
byte-identical to the serial run's, ``n_jobs: 1`` starts no pool, a worker's error is the serial one.

Runs on the smoke store of ``test_infer.py`` (its ``store`` fixture: 2 val and 2 test homes, seeds
0 and 1, both tours), with a tiny random-weight generator saved as ``models/tiny/generator.pt``,
so the workers load a checkpoint too.
"""

from __future__ import annotations

import shutil

import pandas as pd
import pytest
import torch
from conftest import ROOT
from test_infer import infer_cfg, store  # noqa: F401  (store: the fixture)

from spcomapgan.completion.checkpoint import save_checkpoint
from spcomapgan.completion.networks import UNetGenerator
from spcomapgan.core import parallel
from spcomapgan.pipeline.compose import compose
from spcomapgan.pipeline.infer import run_infer
from spcomapgan.pipeline.tune import run_tune
from spcomapgan.raster.shards import load_classes, load_split

METHODS = ["spcomapgan", "spcomapping", "spcoa"]


def _files(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _same_bytes(a, b):
    fa, fb = _files(a), _files(b)
    assert sorted(fa) == sorted(fb) and fa
    different = [name for name in fa if fa[name] != fb[name]]
    assert not different, f"n_jobs=2 wrote other bytes than n_jobs=1: {different}"


@pytest.fixture(scope="module")
def models(store):  # noqa: F811
    root = store[0]
    classes = load_classes(root / "raster")
    G = load_split(root / "raster", "test")["occupancy"].shape[-1]
    torch.manual_seed(0)
    gen = UNetGenerator(len(classes) + 3, len(classes), G, base_channels=8, max_channels=16)
    save_checkpoint(root / "models" / "tiny" / "generator.pt", gen.eval(), {"class_names": classes, "mode": "unet"})
    return root / "models"


def _no_pool(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("n_jobs: 1 must not start a pool")
    monkeypatch.setattr(parallel, "ProcessPoolExecutor", refuse)


def test_infer_is_byte_identical_for_any_n_jobs(store, models, tmp_path, monkeypatch):  # noqa: F811
    root = store[0]
    obs, raster = root / "observations", root / "raster"
    with monkeypatch.context() as m:
        _no_pool(m)
        serial = run_infer(infer_cfg(METHODS, n_jobs=1), obs, raster, models, tmp_path / "1")
    parallel_ = run_infer(infer_cfg(METHODS, n_jobs=2), obs, raster, models, tmp_path / "2")
    assert sorted(_files(tmp_path / "1")) == [f"{m}.npz" for m in sorted(METHODS)]
    _same_bytes(tmp_path / "1", tmp_path / "2")
    assert set(serial) == set(parallel_) == set(METHODS) and all(v > 0 for v in parallel_.values())
    with pytest.raises(ValueError, match=r"^infer\.n_jobs: expected an integer >= 1"):
        run_infer(infer_cfg(METHODS, n_jobs=0), obs, raster, models, tmp_path / "0")


def test_a_worker_error_is_the_serial_error(store, models, tmp_path):  # noqa: F811
    """Two test runs' files missing: the first in run order is the error, for any n_jobs, and nothing is written."""
    root = store[0]
    obs = tmp_path / "observations"
    shutil.copytree(root / "observations", obs)
    runs = pd.read_csv(obs / "runs.csv")
    test_files = list(runs.loc[runs["split"] == "test", "file"])
    for f in (test_files[1], test_files[3]):
        (obs / f).unlink()
    errors = []
    for n_jobs in (1, 2):
        with pytest.raises(FileNotFoundError) as err:
            run_infer(infer_cfg(["spcoa"], n_jobs=n_jobs), obs, root / "raster", models, tmp_path / str(n_jobs))
        errors.append(str(err.value))
        assert not (tmp_path / str(n_jobs)).exists()
    assert errors[0] == errors[1] and test_files[1] in errors[0] and "\n" not in errors[0]


def test_tune_is_byte_identical_for_any_n_jobs(store, tmp_path, monkeypatch):  # noqa: F811
    root = store[0]
    smoke = compose(ROOT / "conf", ["experiment=smoke"])

    def cfg(n_jobs):
        return {**smoke["tune"], "n_jobs": n_jobs,
                "methods": {"spcomapping_tuned": {"base": "spcomapping", "grid": {"n_concepts": [5, 20], "gamma": [2.1, 3.0]}},
                            "spcoa_tuned": {"base": "spcoa", "grid": {"n_concepts": [3], "n_positions": [3, 10]}}}}

    outs = {}
    for n_jobs in (1, 2):
        with monkeypatch.context() as m:
            if n_jobs == 1:
                _no_pool(m)
            outs[n_jobs] = run_tune(cfg(n_jobs), root / "observations", root / "raster", root / "models",
                                    tmp_path / str(n_jobs) / "tuned", tmp_path / str(n_jobs) / "reports")
    assert sorted(_files(tmp_path / "1")) == ["reports/grid.csv", "reports/metrics.json", "reports/per_run.csv",
                                              "reports/sensitivity.png", "reports/table.md", "tuned/best.json"]
    _same_bytes(tmp_path / "1", tmp_path / "2")
    assert outs[1]["fits"] == outs[2]["fits"] == 4 * 2 * 6  # 2 val homes x 2 seeds (greedy) x parts x points
    assert {k: v for k, v in outs[1].items() if k != "seconds"} == {k: v for k, v in outs[2].items() if k != "seconds"}


def test_resolve_n_jobs_names_the_key():
    assert parallel.resolve_n_jobs(None) == 1 and parallel.resolve_n_jobs(3, "tune.n_jobs") == 3
    assert parallel.resolve_n_jobs(-1) >= 1 and parallel.resolve_n_jobs(-1000) == 1
    for bad in (0, True, 1.5, "2"):
        with pytest.raises(ValueError, match=r"^tune\.n_jobs: "):
            parallel.resolve_n_jobs(bad, "tune.n_jobs")
