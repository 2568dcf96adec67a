"""Training module, train_model, checkpoints and the condition data module (tiny synthetic homes)."""

from __future__ import annotations

import csv
import hashlib
import logging
import math
import warnings

import lightning as L
import numpy as np
import pytest
import torch
import torch.nn.functional as F

from spcomapgan.completion.checkpoint import (
    check_condition,
    checkpoint_bytes,
    load_generator,
    save_checkpoint,
)
from spcomapgan.completion.datamodule import ConditionDataModule
from spcomapgan.completion.networks import UNetGenerator
from spcomapgan.completion.synthetic import box_homes
from spcomapgan.completion.training import (
    METRIC_COLUMNS,
    MapCompletionModule,
    train_model,
)
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

N_CLASSES = 4
NAMES = ["bedroom", "kitchen", "living", "bath"]
G = 32
TINY = dict(base_channels=4, max_channels=16, d_base_channels=4, d_max_channels=16)

logging.getLogger("lightning.pytorch").setLevel(logging.ERROR)
logging.getLogger("lightning").setLevel(logging.ERROR)
# Lightning's advice (few workers, no logger) and torch's pytree deprecation notices
pytestmark = pytest.mark.filterwarnings("ignore::UserWarning", "ignore::DeprecationWarning", "ignore::FutureWarning")


def synthetic_maps(n: int, g: int = G, n_classes: int = N_CLASSES, seed: int = 0) -> dict[str, np.ndarray]:
    """Tiny rectangular homes whose room class follows its size, so the task is learnable."""
    return box_homes(n, g, n_classes, seed=seed, labels="by_size")


@pytest.fixture(scope="module")
def train_arrays():
    return synthetic_maps(32, seed=0)


@pytest.fixture(scope="module")
def val_arrays():
    return synthetic_maps(8, seed=1)


def test_box_homes_label_rooms_by_size_or_at_random():
    homes = box_homes(6, G, N_CLASSES, seed=2, labels="by_size")
    for occ, lab, rooms in zip(homes["occupancy"], homes["labels"], homes["rooms"]):
        assert np.array_equal(rooms >= 0, lab >= 0) and np.all(occ[rooms >= 0] == FREE)
        ids = np.unique(rooms[rooms >= 0])
        sizes = np.array([(rooms == k).sum() for k in ids])
        classes = np.array([lab[rooms == k][0] for k in ids])
        assert np.array_equal(classes[np.argsort(-sizes, kind="stable")], np.sort(classes)), (sizes, classes)
    drawn = box_homes(6, G, N_CLASSES, seed=2)
    # the random classes draw from the same generator, so only the first home's layout is shared
    assert np.array_equal(drawn["rooms"][0], homes["rooms"][0]) and not np.array_equal(drawn["labels"], homes["labels"])
    assert drawn["labels"].max() < N_CLASSES and all(np.array_equal(a, b) for a, b in
                                                      zip(drawn.values(), box_homes(6, G, N_CLASSES, seed=2).values()))
    with pytest.raises(ValueError, match=r"^labels: expected one of \('random', 'by_size'\), got 'size'$"):
        box_homes(1, G, N_CLASSES, labels="size")


def _cfg(**kw):
    cfg = dict(TINY, batch_size=8, max_epochs=2, progress_bar=False, seed=0)
    cfg.update(kw)
    return cfg


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def _val_ce(generator, arrays, seed=0):
    dm = ConditionDataModule(arrays, arrays, N_CLASSES, batch_size=64, seed=seed)
    batch = next(iter(dm.val_dataloader()))
    generator.eval()
    with torch.no_grad():
        return F.cross_entropy(generator(batch["input"]), batch["target"], ignore_index=-1).item()


# --------------------------------------------------------------------------- training


@pytest.mark.parametrize("mode", ["sngan", "unet"])
def test_training_lowers_reconstruction_loss(tmp_path, train_arrays, val_arrays, mode):
    cfg = _cfg(mode=mode, max_epochs=6, lr=2e-3)
    L.seed_everything(0, verbose=False)
    init = UNetGenerator(N_CLASSES + 3, N_CLASSES, G, base_channels=4, max_channels=16)
    ckpt = train_model(train_arrays, val_arrays, NAMES, cfg, tmp_path / "out")
    assert ckpt == tmp_path / "out" / "generator.pt"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["generator.pt", "metrics.csv"]

    rows = _read_csv(tmp_path / "out" / "metrics.csv")
    assert tuple(rows[0]) == METRIC_COLUMNS
    body = [dict(zip(rows[0], r)) for r in rows[1:]]
    assert [int(r["epoch"]) for r in body] == list(range(6))
    assert [int(r["step"]) for r in body] == [4 * (e + 1) for e in range(6)]
    rec = [float(r["train_loss_rec"]) for r in body]
    assert rec[-1] < rec[0]
    assert all(0.0 <= float(r["val_acc"]) <= 1.0 and -1.0 <= float(r["val_ari"]) <= 1.0 for r in body)
    if mode == "sngan":
        assert all(math.isfinite(float(r["train_loss_d"])) for r in body)
    else:
        assert all(r["train_loss_d"] == "" for r in body)

    gen, meta = load_generator(ckpt, expected_grid_size=G, expected_classes=NAMES)
    assert meta["mode"] == mode and meta["class_names"] == NAMES
    assert _val_ce(gen, val_arrays) < _val_ce(init, val_arrays) - 0.05


def test_max_steps_counts_batches_and_validates_last_weights(tmp_path, train_arrays, val_arrays):
    ckpt = train_model(train_arrays, val_arrays, NAMES, _cfg(max_epochs=None, max_steps=6), tmp_path)
    _, meta = load_generator(ckpt)
    assert meta["training"]["batches_run"] == 6  # not halved by the two optimisers
    rows = _read_csv(tmp_path / "metrics.csv")
    assert [r[1] for r in rows[1:]] == ["4", "6"]
    assert rows[-1][5] != ""  # stopped mid-epoch, still validated


def test_train_model_is_reproducible_across_folders(tmp_path, train_arrays, val_arrays):
    a = train_model(train_arrays, val_arrays, NAMES, _cfg(), tmp_path / "run_a")
    b = train_model(train_arrays, val_arrays, NAMES, _cfg(checkpoint_name="other.ckpt"), tmp_path / "b" / "deeper")
    assert a.read_bytes() == b.read_bytes()
    assert (a.parent / "metrics.csv").read_bytes() == (b.parent / "metrics.csv").read_bytes()
    c = train_model(train_arrays, val_arrays, NAMES, _cfg(seed=1), tmp_path / "run_c")
    assert c.read_bytes() != a.read_bytes()


def test_output_to_a_file_prints_one_line_per_epoch(tmp_path, train_arrays, val_arrays, capfd):
    """stderr not a terminal (CI, nohup, dvc exp --queue): a line per epoch, same bytes as without it."""
    a = train_model(train_arrays, val_arrays, NAMES, _cfg(mode="sngan", max_epochs=3, progress_bar=True),
                    tmp_path / "lines", label="tiny")
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("train tiny: epoch ")]
    assert [ln.split(" | ")[0] for ln in lines] == [f"train tiny: epoch {e}/3" for e in (1, 2, 3)]
    rows = _read_csv(tmp_path / "lines" / "metrics.csv")[1:]
    for line, row in zip(lines, rows):
        assert f"loss_rec {float(row[4]):.4f}" in line and f"val acc {float(row[5]):.4f}" in line
        assert "loss_d " in line and "maps/s" in line
    b = train_model(train_arrays, val_arrays, NAMES, _cfg(mode="sngan", max_epochs=3, progress_bar=False),
                    tmp_path / "quiet")
    assert "epoch" not in capfd.readouterr().err
    assert a.read_bytes() == b.read_bytes()


def _tiny_fit(module, train_arrays, max_steps=2, seed_features=False):
    dm = ConditionDataModule(train_arrays, None, N_CLASSES, batch_size=8, seed=0, seed_features=seed_features)
    trainer = L.Trainer(
        accelerator="cpu", devices=1, max_steps=max_steps, logger=False, enable_checkpointing=False,
        enable_progress_bar=False, enable_model_summary=False, limit_val_batches=0,
    )
    trainer.fit(module, datamodule=dm)


def state_digest(module) -> str:
    """SHA-256 of a module's state (names and bytes): equal digests, bit-for-bit equal weights."""
    h = hashlib.sha256()
    for key, value in sorted(module.state_dict().items()):
        h.update(key.encode())
        h.update(value.detach().contiguous().numpy().tobytes())
    return h.hexdigest()


def checkpoint_digest(path) -> str:
    """:func:`state_digest` of the generator in checkpoint ``path``."""
    return state_digest(load_generator(path)[0])


@pytest.mark.parametrize("mode", ["sngan", "unet"])
def test_channels_last_batches_change_no_result(train_arrays, mode):
    """Batches in the weights' layout (MapCompletionModule.on_after_batch_transfer) give the same
    weights, bit for bit, as the NCHW batches the convolutions used to transpose themselves."""
    states = []
    for channels_last_batches in (False, True):
        torch.manual_seed(0)
        module = MapCompletionModule(N_CLASSES, G, mode=mode, seed_propagation=True, **TINY)
        module._channels_last_batches = channels_last_batches
        _tiny_fit(module, train_arrays, max_steps=3)
        states.append(state_digest(module))
    assert states[0] == states[1]


def test_sngan_step_copies_no_discriminator_input(train_arrays):
    """The discriminator's (2N, 2L + 3, G, G) pairs and the generator's input arrive in the weights'
    layout: no convolution of a training step transposes them (the copies were ~12 % of an SNGAN
    step on CPU)."""
    from torch.profiler import ProfilerActivity, profile

    pair_shapes = {(16, 2 * N_CLASSES + 3, G, G), (8, 2 * N_CLASSES + 3, G, G), (8, 2 * N_CLASSES + 4, G, G)}

    def copied_shapes(channels_last_batches):
        module = MapCompletionModule(N_CLASSES, G, mode="sngan", seed_propagation=True, **TINY)
        module._channels_last_batches = channels_last_batches
        with profile(activities=[ProfilerActivity.CPU], record_shapes=True) as prof:
            _tiny_fit(module, train_arrays, max_steps=1, seed_features=True)
        return {tuple(e.input_shapes[0]) for e in prof.key_averages(group_by_input_shape=True)
                if e.key == "aten::copy_" and e.input_shapes}

    assert copied_shapes(False) & pair_shapes  # the check sees the transposes where they happen
    assert not copied_shapes(True) & pair_shapes


def test_channels_last_batches_only_with_channels_last_weights(train_arrays):
    dm = ConditionDataModule(train_arrays, None, N_CLASSES, batch_size=8, seed=0, seed_features=True)
    dm.setup()
    batch = next(iter(dm.train_dataloader()))
    moved = MapCompletionModule(N_CLASSES, G, mode="unet", seed_propagation=True, **TINY).on_after_batch_transfer(batch, 0)
    for key in ("input", "seeds"):
        assert moved[key].is_contiguous(memory_format=torch.channels_last)
        assert torch.equal(moved[key], batch[key])
    assert moved["target"] is batch["target"]
    kept = MapCompletionModule(N_CLASSES, G, mode="unet", channels_last=False, **TINY).on_after_batch_transfer(batch, 0)
    assert kept is batch


@pytest.mark.parametrize("mode", ["sngan", "unet"])
def test_nan_loss_stops_training(train_arrays, mode):
    module = MapCompletionModule(N_CLASSES, G, mode=mode, **TINY)
    with torch.no_grad():
        module.generator.ups[0][1].parametrizations.weight.original.fill_(float("nan"))
    with pytest.raises(RuntimeError, match="non-finite"):
        _tiny_fit(module, train_arrays)


def test_module_rejects_unknown_mode():
    with pytest.raises(ValueError, match="mode"):
        MapCompletionModule(N_CLASSES, G, mode="gan")


# --------------------------------------------------------------------------- checkpoints


def _trained_generator(seed=0):
    torch.manual_seed(seed)
    gen = UNetGenerator(N_CLASSES + 3, N_CLASSES, G, base_channels=4, max_channels=16)
    gen.train()
    with torch.no_grad():  # move spectral-norm vectors and batch-norm statistics off their initial values
        for _ in range(3):
            gen(torch.rand(4, N_CLASSES + 3, G, G))
    return gen.eval()


def test_checkpoint_round_trip_and_byte_identity(tmp_path):
    gen = _trained_generator()
    meta = {"class_names": NAMES, "mode": "sngan", "training": {"rho": 0.1, "betas": (0.5, 0.999)}}
    p1 = save_checkpoint(tmp_path / "a" / "generator.pt", gen, meta)
    p2 = save_checkpoint(tmp_path / "elsewhere" / "x" / "another_name.ckpt", gen, meta)
    assert p1.read_bytes() == p2.read_bytes() == checkpoint_bytes(gen, meta)
    assert [p.name for p in p1.parent.iterdir()] == ["generator.pt"]  # no temporary left behind

    loaded, lmeta = load_generator(p1, expected_grid_size=G, expected_classes=NAMES)
    assert not loaded.training
    assert lmeta["class_names"] == NAMES and lmeta["grid_size"] == G and lmeta["in_channels"] == N_CLASSES + 3
    assert lmeta["mode"] == "sngan" and lmeta["training"]["betas"] == (0.5, 0.999)
    x = torch.rand(2, N_CLASSES + 3, G, G)
    with torch.no_grad():
        assert torch.equal(gen(x), loaded(x))
    # saving the loaded generator again gives the same bytes
    p3 = save_checkpoint(tmp_path / "resaved.pt", loaded, {k: lmeta[k] for k in ("class_names", "mode", "training")})
    assert p3.read_bytes() == p1.read_bytes()
    # other weights -> other bytes
    assert checkpoint_bytes(_trained_generator(seed=1), meta) != p1.read_bytes()


def test_checkpoint_errors(tmp_path):
    gen = _trained_generator()
    path = save_checkpoint(tmp_path / "generator.pt", gen, {"class_names": NAMES})
    with pytest.raises(FileNotFoundError, match="not found"):
        load_generator(tmp_path / "missing.pt")
    with pytest.raises(ValueError, match="32x32 grids"):
        load_generator(path, expected_grid_size=64)
    with pytest.raises(ValueError, match="class vocabulary"):
        load_generator(path, expected_classes=["bedroom", "kitchen", "living", "toilet"])
    with pytest.raises(ValueError, match="another order"):
        load_generator(path, expected_classes=list(reversed(NAMES)))
    with pytest.raises(ValueError, match="4 classes"):
        load_generator(path, expected_classes=5)
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="junk.pt"):
        load_generator(junk)
    with pytest.raises(ValueError, match="class_names"):
        save_checkpoint(tmp_path / "bad.pt", gen, {"mode": "unet"})
    with pytest.raises(ValueError, match="class names"):
        save_checkpoint(tmp_path / "bad.pt", gen, {"class_names": NAMES[:3]})
    with pytest.raises(TypeError, match="paths"):
        save_checkpoint(tmp_path / "bad.pt", gen, {"class_names": NAMES, "out": tmp_path})


def test_condition_channel_check():
    check_condition(torch.zeros(1, N_CLASSES + 3, G, G), N_CLASSES)
    with pytest.raises(ValueError, match=r"expects L\+3 = 7"):
        check_condition(torch.zeros(1, N_CLASSES + 2, G, G), N_CLASSES)


# --------------------------------------------------------------------------- data module


def _first_batch(dm, epoch):
    dm.set_epoch(epoch)
    return next(iter(dm.train_dataloader()))


def test_datamodule_is_deterministic_and_fresh_per_epoch(train_arrays, val_arrays):
    kw = dict(batch_size=8, seed=3, rho=0.1, p_missing=0.5, p_path=0.3)
    a = ConditionDataModule(train_arrays, val_arrays, N_CLASSES, **kw)
    b = ConditionDataModule(lambda: train_arrays, lambda: val_arrays, N_CLASSES, **kw)
    ba, bb = _first_batch(a, 2), _first_batch(b, 2)
    assert ba["input"].shape == (8, N_CLASSES + 3, G, G) and ba["input"].dtype == torch.float32
    assert ba["target"].shape == (8, G, G) and ba["target"].dtype == torch.int64
    for key in ("input", "target", "occupancy"):
        assert torch.equal(ba[key], bb[key])
    # another epoch: other order and other conditions for the same map
    assert not torch.equal(_first_batch(a, 3)["input"], ba["input"])
    assert not torch.equal(a.train_set[(0, 5)]["input"], a.train_set[(1, 5)]["input"])
    # another seed: other conditions
    c = ConditionDataModule(train_arrays, val_arrays, N_CLASSES, **{**kw, "seed": 4})
    c.setup()
    assert not torch.equal(c.train_set[(2, 5)]["input"], a.train_set[(2, 5)]["input"])
    # an item depends only on (seed, epoch, index): not on batch size or workers
    d = ConditionDataModule(train_arrays, val_arrays, N_CLASSES, **{**kw, "batch_size": 3, "num_workers": 2})
    bd = _first_batch(d, 2)
    assert torch.equal(bd["input"], ba["input"][:3])
    # validation conditions are fixed
    v1 = next(iter(a.val_dataloader()))
    v2 = next(iter(b.val_dataloader()))
    assert torch.equal(v1["input"], v2["input"])
    assert torch.equal(next(iter(a.val_dataloader()))["input"], v1["input"])


def test_trainer_sets_the_epoch_of_the_conditions(monkeypatch, train_arrays):
    from spcomapgan.completion.datamodule import TrainConditionDataset

    seen = []
    original = TrainConditionDataset.__getitem__

    def recording(self, key):
        seen.append(key)
        return original(self, key)

    monkeypatch.setattr(TrainConditionDataset, "__getitem__", recording)
    module = MapCompletionModule(N_CLASSES, G, mode="unet", **TINY)
    dm = ConditionDataModule(train_arrays, None, N_CLASSES, batch_size=8, seed=0)
    trainer = L.Trainer(
        accelerator="cpu", devices=1, max_epochs=3, logger=False, enable_checkpointing=False,
        enable_progress_bar=False, enable_model_summary=False, limit_val_batches=0,
    )
    trainer.fit(module, datamodule=dm)
    assert [e for e, _ in seen] == [0] * 32 + [1] * 32 + [2] * 32
    assert sorted(i for e, i in seen if e == 1) == list(range(32))
    assert [i for e, i in seen if e == 0] != [i for e, i in seen if e == 1]  # reshuffled


def test_datamodule_items_are_consistent(train_arrays):
    dm = ConditionDataModule(train_arrays, None, N_CLASSES, batch_size=4, seed=0, rho=0.2, p_path=0.5)
    dm.setup()
    ds = dm.train_set
    for i in range(8):
        item = ds[(1, i)]
        x, t, occ = item["input"].numpy(), item["target"].numpy(), item["occupancy"].numpy()
        assert np.allclose(x.sum(0), 1.0)  # one channel per cell
        # the same symmetry of the square was applied to occupancy and labels
        variants = []
        for k in range(4):
            for flip in (False, True):
                o = np.rot90(train_arrays["occupancy"][i], k)
                lab = np.rot90(train_arrays["labels"][i], k)
                if flip:
                    o, lab = np.fliplr(o), np.fliplr(lab)
                variants.append((o, lab))
        assert any(np.array_equal(o, occ) and np.array_equal(np.where(o == FREE, lab, -1), t) for o, lab in variants)
        assert np.array_equal(x[N_CLASSES] == 1, occ == OCCUPIED)
        assert np.array_equal(x[N_CLASSES + 1] == 1, occ == UNKNOWN)
        seeds = x[:N_CLASSES].argmax(0)
        seeded = x[:N_CLASSES].sum(0) > 0
        assert seeded.any()
        assert np.array_equal(seeds[seeded], t[seeded])  # clean seeds carry the true label


def test_datamodule_noise_and_missing(train_arrays):
    clean = ConditionDataModule(train_arrays, None, N_CLASSES, seed=0, rho=0.5, p_missing=0.0, augment=False)
    noisy = ConditionDataModule(train_arrays, None, N_CLASSES, seed=0, rho=0.5, noise=0.3, p_missing=0.0,
                                augment=False)
    gone = ConditionDataModule(train_arrays, None, N_CLASSES, seed=0, rho=0.5, p_missing=1.0, augment=False)
    for dm in (clean, noisy, gone):
        dm.setup()

    def stats(dm):
        wrong = seeded = 0
        for i in range(len(dm.train_set)):
            item = dm.train_set[(0, i)]
            x, t = item["input"].numpy(), item["target"].numpy()
            s = x[:N_CLASSES].sum(0) > 0
            seeded += int(s.sum())
            wrong += int((x[:N_CLASSES].argmax(0)[s] != t[s]).sum())
        return wrong, seeded

    w_clean, s_clean = stats(clean)
    w_noisy, _ = stats(noisy)
    _, s_gone = stats(gone)
    assert w_clean == 0 and w_noisy > 0
    assert s_gone < 0.8 * s_clean


def test_datamodule_rejects_bad_arrays(tmp_path, train_arrays):
    bad = dict(train_arrays)
    del bad["rooms"]
    with pytest.raises(ValueError, match="rooms"):
        ConditionDataModule(bad, None, N_CLASSES).setup()
    with pytest.raises(ValueError, match="shape"):
        ConditionDataModule({**train_arrays, "labels": train_arrays["labels"][:, :16]}, None, N_CLASSES).setup()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="grid_size"):
            train_model(train_arrays, None, NAMES, _cfg(grid_size=64), tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_rho_min_draws_a_rate_per_map():
    from spcomapgan.completion.datamodule import TrainConditionDataset

    occ = np.zeros((4, 32, 32), np.int8)
    lab = np.zeros((4, 32, 32), np.int8)
    lab[:, :, 16:] = 1
    rooms = lab.astype(np.int16)
    ds = TrainConditionDataset({"occupancy": occ, "labels": lab, "rooms": rooms}, 2, rho=0.10, rho_min=0.02,
                               p_missing=0.0, augment=False)
    kept = [int((ds.sample(e, 0)[2] >= 0).sum()) for e in range(30)]
    assert min(kept) >= round(0.02 * 1024) and max(kept) <= round(0.10 * 1024)
    assert len(set(kept)) > 10, "the rate varies from map to map"
    with pytest.raises(ValueError, match="rho_min"):
        TrainConditionDataset({"occupancy": occ, "labels": lab, "rooms": rooms}, 2, rho=0.05, rho_min=0.2)
