"""Training schedules and the input pipeline (issue #14): the cosine learning rate, warm starts from
another model's generator, bf16 precision, seed propagation in the DataLoader's workers."""

from __future__ import annotations

import math

import lightning as L
import numpy as np
import pytest
import torch
from conftest import ROOT
from test_training import N_CLASSES, NAMES, TINY, checkpoint_digest, synthetic_maps
from test_training_resume import (  # noqa: F401  (raster: a fixture)
    G,
    _crash_in_epoch,
    _Interrupted,
    layout,
    outputs,
    raster,
    smoke_cfg,
    train_here,
)

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.datamodule import ConditionDataModule
from spcomapgan.completion.networks import propagate_seeds
from spcomapgan.completion.runtime import resolve_precision
from spcomapgan.completion.training import MapCompletionModule, train_model
from spcomapgan.core.params import ParamsError
from spcomapgan.pipeline.compose import compose
from spcomapgan.pipeline.train import run_train

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning", "ignore::DeprecationWarning", "ignore::FutureWarning")


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)




def _cfg(**kw):
    return {**dict(mode="sngan", max_epochs=2, batch_size=8, seed_propagation=True, progress_bar=False, **TINY), **kw}


# --------------------------------------------------------------------------- input pipeline


def test_seed_features_come_with_the_batch_and_equal_the_in_network_flood():
    dm = ConditionDataModule(synthetic_maps(12), synthetic_maps(4, seed=1), N_CLASSES, batch_size=6, seed_features=True)
    dm.set_epoch(1)
    batch = next(iter(dm.train_dataloader()))
    assert batch["seeds"].shape == (6, N_CLASSES + 1, G, G)
    assert torch.equal(batch["seeds"], propagate_seeds(batch["input"], N_CLASSES))
    assert "seeds" in next(iter(dm.val_dataloader()))
    assert "seeds" not in next(iter(ConditionDataModule(synthetic_maps(12), None, N_CLASSES, batch_size=6).train_dataloader()))
    # the generator gives the same logits from the batch's features as from its own flood
    module = MapCompletionModule(N_CLASSES, G, mode="unet", seed_propagation=True,
                                 base_channels=TINY["base_channels"], max_channels=TINY["max_channels"])
    module.eval()
    with torch.no_grad():
        assert torch.equal(module(batch["input"], batch["seeds"]), module(batch["input"]))
    with pytest.raises(ValueError, match="seed_features must have shape"):
        module(batch["input"], batch["seeds"][:, :2])


@pytest.mark.parametrize("mode", ["sngan", "unet"])
def test_weights_do_not_depend_on_num_workers(tmp_path, mode):
    train, val = synthetic_maps(24), synthetic_maps(6, seed=1)
    digests = {w: checkpoint_digest(train_model(train, val, NAMES, _cfg(mode=mode, num_workers=w), tmp_path / str(w)))
               for w in (0, 2)}
    assert digests[0] == digests[2]
    assert (tmp_path / "0" / "metrics.csv").read_bytes() == (tmp_path / "2" / "metrics.csv").read_bytes()


def test_negative_num_workers_is_refused():
    with pytest.raises(ValueError, match="num_workers must be >= 0"):
        ConditionDataModule(synthetic_maps(4), None, N_CLASSES, num_workers=-1)


# --------------------------------------------------------------------------- the cosine schedule


def test_cosine_schedule_scales_both_rates_per_batch(tmp_path):
    module = MapCompletionModule(N_CLASSES, G, lr=1e-3, lr_d=4e-4, lr_schedule="cosine", **TINY)
    module.total_steps = 10
    assert [round(module.lr_factor(t), 6) for t in (0, 5, 10, 12)] == [1.0, 0.5, 0.0, 0.0]
    assert module.lr_factor(2) == pytest.approx(0.5 * (1 + math.cos(math.pi * 0.2)))
    rates = []

    # through train_model: 24 maps, batch 8, 2 epochs = 6 batches; after the last one both rates are 0
    class LastRates(L.Callback):
        def on_train_end(self, trainer, pl_module):
            rates.extend(o.param_groups[0]["lr"] for o in pl_module.optimizers())

    train_model(synthetic_maps(24), None, NAMES, _cfg(lr=1e-3, lr_d=4e-4, lr_schedule="cosine"), tmp_path,
                callbacks=[LastRates()])
    assert rates == [0.0, 0.0]
    with pytest.raises(ValueError, match="lr_schedule must be one of"):
        MapCompletionModule(N_CLASSES, G, lr_schedule="linear", **TINY)


def test_cosine_run_resumes_to_the_same_bytes(tmp_path, raster, monkeypatch):  # noqa: F811
    """The scheduler's state travels in the resume checkpoint (a killed cosine run continues its schedule)."""
    cfg = smoke_cfg(lr_schedule="cosine")  # (the default schedule now; said for the reader)
    train_here(raster, tmp_path / "uninterrupted", cfg)
    with monkeypatch.context() as m:
        _crash_in_epoch(m, 1)
        with pytest.raises(_Interrupted):
            train_here(raster, tmp_path / "run", cfg)
    train_here(raster, tmp_path / "run", cfg)
    assert outputs(tmp_path / "run") == outputs(tmp_path / "uninterrupted")


# --------------------------------------------------------------------------- warm starts


def test_warm_start_begins_from_the_other_generator(tmp_path):
    train, val = synthetic_maps(24), synthetic_maps(6, seed=1)
    unet = train_model(train, val, NAMES, _cfg(mode="unet"), tmp_path / "unet")
    started = {}

    class FirstWeights(L.Callback):
        def on_train_start(self, trainer, pl_module):
            started.update({k: v.detach().clone() for k, v in pl_module.generator.state_dict().items()})

    train_model(train, val, NAMES, _cfg(warm_start="unet"), tmp_path / "sngan", callbacks=[FirstWeights()],
                init_generator=unet)
    reference, _ = load_generator(unet)
    assert all(torch.equal(started[k], v) for k, v in reference.state_dict().items())
    # the curve begins with the warm start's own validation (epoch -1, no training losses), which is
    # the U-net's last validation: the same weights on the same conditions
    rows = [r.split(",") for r in (tmp_path / "sngan" / "metrics.csv").read_text().splitlines()[1:]]
    unet_rows = [r.split(",") for r in (tmp_path / "unet" / "metrics.csv").read_text().splitlines()[1:]]
    assert [r[0] for r in rows] == ["-1", "0", "1"] and rows[0][1:5] == ["0", "", "", ""]
    assert float(rows[0][5]) == pytest.approx(float(unet_rows[-1][5]))
    # the checkpoint records where it started
    _, meta = load_generator(tmp_path / "sngan" / "generator.pt")
    assert meta["training"]["warm_start"] == "unet"
    # another network is refused, naming the setting
    with pytest.raises(ValueError, match=r"its generator differs in \['base_channels'"):
        train_model(train, val, NAMES, _cfg(base_channels=8), tmp_path / "other", init_generator=unet)


def test_stage_warm_start_reads_the_named_model_and_fingerprints_it(tmp_path, raster):  # noqa: F811
    root = tmp_path
    unet_cfg = smoke_cfg(mode="unet", max_epochs=1)
    with pytest.raises(ValueError, match=r"train.sngan.warm_start: .*unet/generator.pt does not exist"):
        train_here(raster, root, smoke_cfg(warm_start="unet", warm_start_dep="data/models/unet", max_epochs=1))
    run_train("unet", unet_cfg, raster, root / "models" / "unet", root / "reports" / "unet", root / "resume" / "unet")
    train_here(raster, root, smoke_cfg(warm_start="unet", warm_start_dep="data/models/unet", max_epochs=1))
    _, meta = load_generator(layout(root)["out"] / "generator.pt")
    assert meta["training"]["warm_start"] == "unet" and "warm_start_dep" not in meta["training"]


def _problems(overrides):
    with pytest.raises(ParamsError) as err:  # compose validates what it composes
        compose(ROOT / "conf", overrides)
    return str(err.value)


def test_schema_checks_warm_starts():
    assert "train.sngan.warm_start: 'nope' is not a key of train" in _problems(
        ["train.sngan.warm_start=nope", "train.sngan.warm_start_dep=data/models/nope"])
    assert "train.unet_noise.warm_start_dep: must be data/models/unet" in _problems(
        ["train.unet_noise.warm_start_dep=data/params_checked.txt"])
    assert "train.sngan.warm_start_dep: must be data/params_checked.txt" in _problems(["train.sngan.warm_start=null"])
    assert "'sngan_paper' has another generator (seed_propagation: False vs True)" in _problems(
        ["train.sngan.warm_start=sngan_paper", "train.sngan.warm_start_dep=data/models/sngan_paper"])
    assert "warm starts form a cycle" in _problems(
        ["train.sngan.warm_start=sngan_noise", "train.sngan.warm_start_dep=data/models/sngan_noise",
         "train.sngan_noise.warm_start=sngan", "train.sngan_noise.warm_start_dep=data/models/sngan"])
    assert "train.unet.precision" in _problems(["train.unet.precision=fp8"])
    assert "train.unet.compile" in _problems(["train.unet.compile=yes"])


def test_the_committed_curves_end_on_their_validation_plateau():
    """Issue #14's target for the default run's models (the committed reports/train/<model>/metrics.csv,
    dvc repro's own): the last three validation accuracies within 0.003 (a one-epoch fine-tune: its
    warm start's validation and its epoch), and a warm start's curve begins at epoch -1."""
    import pandas as pd

    from spcomapgan.core.config import load_params

    models = load_params(ROOT / "params.yaml")["train"]
    for name, cfg in models.items():
        curve = pd.read_csv(ROOT / f"reports/train/{name}/metrics.csv")
        expected = ([-1] if cfg["warm_start"] else []) + list(range(cfg["max_epochs"]))
        assert curve["epoch"].tolist() == expected, name
        last = curve["val_acc"].to_numpy()[-3:]
        assert np.ptp(last) <= 0.003, f"{name}: the last validation accuracies {last} are not on a plateau"


# --------------------------------------------------------------------------- precision


def test_precision_auto_follows_the_hardware(monkeypatch):
    assert resolve_precision("32-true") == "32-true"
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    for native, expected in ((True, "bf16-mixed"), (False, "32-true")):
        monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda n=native: n)
        monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: False)
        assert resolve_precision("auto", "cpu") == expected


def test_bf16_training_learns_and_is_deterministic(tmp_path):
    train, val = synthetic_maps(24), synthetic_maps(6, seed=1)
    runs = [train_model(train, val, NAMES, _cfg(mode="unet", precision="bf16-mixed", max_epochs=3), tmp_path / str(i))
            for i in range(2)]
    assert checkpoint_digest(runs[0]) == checkpoint_digest(runs[1])
    rows = (tmp_path / "0" / "metrics.csv").read_text().splitlines()[1:]
    losses = [float(r.split(",")[4]) for r in rows]
    assert np.isfinite(losses).all() and losses[-1] < losses[0]
    _, meta = load_generator(runs[0])
    assert meta["training"]["precision"] == "bf16-mixed"
