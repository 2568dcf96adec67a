"""The generator in numpy (``completion/numpy_unet.py``) and the torch-free checkpoint reader
(``completion/checkpoint_reader.py``) against torch.

- the layers: :func:`conv_down` / :func:`conv_up` against ``F.conv2d`` / ``F.conv_transpose2d``,
  :func:`seed_channels` against ``propagate_seeds``;
- whole networks of several settings (batch / instance / no norm, with and without spectral norm
  and seed propagation, bottleneck 1 and 2), their running statistics and power-iteration
  vectors moved off their initial values by training-mode passes: max abs logit difference below
  1e-4 and completed probabilities below 1e-5, in float32, on random conditions;
- a checkpoint written by ``save_checkpoint``: the same metadata and network as ``load_generator``;
  a file the reader does not accept falls back to ``load_generator`` and its error, word for word;
- map-session's result with the numpy generator against the torch generator on the SIGVerse home
  room1dk5 (smoke checkpoint): the same labels, probabilities within 1e-5.
"""

from __future__ import annotations

import inspect
import io
import os
import pickle
import zipfile

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from conftest import shared_dataset
from test_session_mapping import smoke_cfg, smoke_checkpoint_path

from spcomapgan.completion import checkpoint as torch_checkpoint
from spcomapgan.completion.checkpoint import load_generator, save_checkpoint
from spcomapgan.completion.conditions import encode_batch
from spcomapgan.completion.networks import ArrayGenerator, UNetGenerator, complete, propagate_seeds
from spcomapgan.concepts.registry import SAMPLERS
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.completion import checkpoint_reader
from spcomapgan.completion.checkpoint_reader import NotReadable, load_numpy_generator, load_session_generator
from spcomapgan.concepts.base import Generator
from spcomapgan.sessions.mapping import build_semantic_map
from spcomapgan.completion.numpy_unet import (
    GENERATOR_DEFAULTS,
    NumpyUNet,
    conv_down,
    conv_up,
    seed_channels,
    state_dict_shapes,
)

CLASSES = [f"class{k}" for k in range(5)]
CONFIGS = [
    dict(base_channels=8, max_channels=16, seed_propagation=True),
    dict(base_channels=6, max_channels=24, norm="instance", bottleneck_size=1),
    dict(base_channels=4, max_channels=8, norm="none", spectral_norm=False, seed_propagation=True),
    dict(base_channels=4, max_channels=16, spectral_norm=False, dropout=0.5),
]


def conditions(rng: np.random.Generator, n: int, grid: int, n_classes: int) -> np.ndarray:
    """``(n, L + 3, G, G)`` float32 conditions: random walls and unknown cells, a few seeds."""
    occ = np.where(rng.random((n, grid, grid)) < 0.75, FREE,
                   np.where(rng.random((n, grid, grid)) < 0.7, OCCUPIED, UNKNOWN)).astype(np.int8)
    cond = np.where((occ == FREE) & (rng.random(occ.shape) < 0.06), rng.integers(0, n_classes, occ.shape), -1)
    return encode_batch(occ, cond.astype(np.int8), n_classes)


def trained_like(config: dict, grid: int = 16, seed: int = 0) -> UNetGenerator:
    """A torch generator whose batch-norm statistics, affine weights and spectral-norm vectors
    are not their initial values (a few training-mode passes), then in eval mode."""
    torch.manual_seed(seed)
    gen = UNetGenerator(len(CLASSES) + 3, len(CLASSES), grid, **config)
    with torch.no_grad():
        for name, p in gen.named_parameters():
            if name.endswith(("weight", "bias")) and p.ndim == 1:
                p.add_(0.3 * torch.randn_like(p))
        gen.train()
        rng = np.random.default_rng(seed)
        for _ in range(3):
            gen(torch.from_numpy(conditions(rng, 4, grid, len(CLASSES))))
    return gen.eval()


def numpy_twin(gen: UNetGenerator) -> NumpyUNet:
    return NumpyUNet.from_state_dict(gen.config, {k: v.numpy() for k, v in gen.state_dict().items()})


# --------------------------------------------------------------------------- layers


def test_generator_settings_are_unetgenerators():
    params = inspect.signature(UNetGenerator.__init__).parameters
    defaults = {k: p.default for k, p in params.items() if k != "self" and p.default is not inspect.Parameter.empty}
    assert defaults == GENERATOR_DEFAULTS
    assert checkpoint_reader.FORMAT == torch_checkpoint.FORMAT
    assert checkpoint_reader.FORMAT_VERSION == torch_checkpoint.FORMAT_VERSION


@pytest.mark.parametrize("shape", [(1, 3, 8, 8), (2, 5, 4, 6), (1, 1, 2, 2)])
def test_conv_layers_equal_torch(shape):
    rng = np.random.default_rng(1)
    x = rng.standard_normal(shape).astype(np.float32)
    c_out = 7
    w_down, w_up = (rng.standard_normal(s).astype(np.float32) for s in ((c_out, shape[1], 4, 4), (shape[1], c_out, 4, 4)))
    b = rng.standard_normal(c_out).astype(np.float32)
    t = torch.from_numpy
    want_down = F.conv2d(t(x), t(w_down), t(b), stride=2, padding=1).numpy()
    want_up = F.conv_transpose2d(t(x), t(w_up), t(b), stride=2, padding=1).numpy()
    np.testing.assert_allclose(conv_down(x, w_down, b), want_down, atol=1e-5, rtol=0)
    np.testing.assert_allclose(conv_up(x, w_up, b), want_up, atol=1e-5, rtol=0)


def test_seed_channels_equal_propagate_seeds():
    x = conditions(np.random.default_rng(2), 3, 32, len(CLASSES))
    np.testing.assert_array_equal(seed_channels(x, len(CLASSES)), propagate_seeds(torch.from_numpy(x), len(CLASSES)).numpy())


@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: "-".join(f"{k}={v}" for k, v in c.items()))
def test_state_dict_shapes_are_unetgenerators(config):
    gen = UNetGenerator(len(CLASSES) + 3, len(CLASSES), 16, **config)
    want = {k: tuple(v.shape) for k, v in gen.state_dict().items()}
    assert state_dict_shapes(gen.config) == want
    assert list(state_dict_shapes(gen.config)) == list(want)  # the same order too


# --------------------------------------------------------------------------- networks


@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: "-".join(f"{k}={v}" for k, v in c.items()))
def test_numpy_unet_equals_torch_in_eval_mode(config):
    gen = trained_like(config)
    net = numpy_twin(gen)
    rng = np.random.default_rng(3)
    for x in (conditions(rng, 3, 16, len(CLASSES)), rng.random((2, len(CLASSES) + 3, 16, 16), dtype=np.float32)):
        with torch.no_grad():
            want_logits = gen(torch.from_numpy(x)).numpy()
            want_probs = complete(gen, torch.from_numpy(x)).numpy()
        logits, probs = net.logits(x), net(x)
        assert logits.dtype == np.float32 and probs.dtype == np.float32
        assert np.abs(logits - want_logits).max() < 1e-4
        assert np.abs(probs - want_probs).max() < 1e-5


def test_numpy_unet_refuses_weights_that_do_not_fit():
    gen = trained_like(CONFIGS[0])
    state = {k: v.numpy() for k, v in gen.state_dict().items()}
    with pytest.raises(ValueError, match="do not fit"):
        NumpyUNet.from_state_dict(dict(gen.config, base_channels=4), state)
    with pytest.raises(ValueError, match="do not fit"):
        NumpyUNet.from_state_dict(gen.config, {k: v for k, v in state.items() if "running_var" not in k})
    with pytest.raises(ValueError):
        NumpyUNet.from_state_dict(dict(gen.config, grid_size=12), state)
    with pytest.raises(ValueError, match="expected input"):
        numpy_twin(gen)(np.zeros((1, 3, 16, 16), np.float32))


# --------------------------------------------------------------------------- checkpoints


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    gen = trained_like(CONFIGS[0])
    path = save_checkpoint(tmp_path_factory.mktemp("ckpt") / "generator.pt", gen,
                           {"class_names": CLASSES, "training": {"betas": (0.5, 0.999), "note": None}})
    return path, gen


def test_reader_gives_load_generators_meta_and_network(saved):
    path, gen = saved
    net, meta = load_numpy_generator(path)
    torch_gen, torch_meta = load_generator(path)
    assert meta == torch_meta and meta["training"]["betas"] == (0.5, 0.999)
    x = conditions(np.random.default_rng(4), 2, 16, len(CLASSES))
    with torch.no_grad():
        want = torch_gen(torch.from_numpy(x)).numpy()
    assert np.abs(net.logits(x) - want).max() < 1e-4
    assert isinstance(load_session_generator(path)[0], NumpyUNet)


class _RunsCode:
    """Unpickles to a call of ``os.system`` (what a checkpoint must never do)."""

    def __init__(self, mark):
        self.mark = mark

    def __reduce__(self):
        return os.system, (f"touch {self.mark}",)


def _rewrite(path, out, member: str, data: bytes) -> None:
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            dst.writestr(info, data if info.filename == member else src.read(info.filename))


def _bad_files(saved, tmp_path):
    path, gen = saved
    raw = path.read_bytes()
    files = {"empty": b"", "text": b"not a checkpoint\n", "truncated": raw[: len(raw) // 2]}
    for name, content in files.items():
        (tmp_path / name).write_bytes(content)
    buf = io.BytesIO()
    torch.save(gen.state_dict(), buf)  # a bare state_dict
    (tmp_path / "bare").write_bytes(buf.getvalue())
    buf = io.BytesIO()
    torch.save({"state_dict": gen.state_dict(), "meta": {"format": "other"}}, buf)
    (tmp_path / "other_format").write_bytes(buf.getvalue())
    other = UNetGenerator(len(CLASSES) + 3, len(CLASSES), 16, base_channels=4, max_channels=16)
    buf = io.BytesIO()
    torch.save({"state_dict": other.state_dict(), "meta": torch.load(path, weights_only=True)["meta"]}, buf)
    (tmp_path / "wrong_weights").write_bytes(buf.getvalue())
    meta = torch.load(path, weights_only=True)["meta"]
    for name, change in (("version_2", {"format_version": 2}), ("unknown_setting", {"generator": {**meta["generator"], "x": 1}})):
        buf = io.BytesIO()
        torch.save({"state_dict": gen.state_dict(), "meta": {**meta, **change}}, buf)
        (tmp_path / name).write_bytes(buf.getvalue())
    _rewrite(path, tmp_path / "foreign_global", "archive/data.pkl", pickle.dumps(_RunsCode(tmp_path / "ran"), protocol=2))
    return ["empty", "text", "truncated", "bare", "other_format", "wrong_weights", "version_2", "unknown_setting",
            "foreign_global", "missing", "."]


def test_files_the_reader_refuses_get_load_generators_error(saved, tmp_path):
    for name in _bad_files(saved, tmp_path):
        bad = tmp_path / name
        with pytest.raises(NotReadable):
            load_numpy_generator(bad)
        with pytest.raises((ValueError, FileNotFoundError)) as want:
            load_generator(bad)
        with pytest.raises(type(want.value)) as got:
            load_session_generator(bad)
        assert str(got.value) == str(want.value), name
    assert not (tmp_path / "ran").exists()  # the foreign global was never called


# --------------------------------------------------------------------------- map-session


def test_one_registry_and_both_generators_keep_the_protocol(saved):
    # one class per method: the registry's samplers take any concepts.base.Generator, numpy or torch
    path, _ = saved
    net, _ = load_numpy_generator(path)
    wrapped = ArrayGenerator(load_generator(path)[0])
    assert isinstance(net, Generator) and isinstance(wrapped, Generator)
    assert net.n_classes == wrapped.n_classes
    for cls in SAMPLERS.values():
        assert "Loop" not in cls.__name__ and cls.__module__.startswith("spcomapgan.concepts.")


@pytest.mark.parametrize("method", ["spcomapgan", "spcomapgan_mrf"])
def test_room1dk5_numpy_generator_maps_as_torch(tmp_path_factory, method):
    from spcomapgan.ros.mapserver import read_map
    from spcomapgan.sessions.session import read_session

    root = shared_dataset("spcomapping_sigverse")
    path = smoke_checkpoint_path(tmp_path_factory)
    net, meta = load_numpy_generator(path)
    torch_gen = ArrayGenerator(load_generator(path)[0])
    session, occ_map = read_session(root / "room1dk5", None), read_map(root / "map" / "room1dk5.yaml")
    maps = []
    for gen in (net, torch_gen):
        infer, session_cfg = smoke_cfg()
        maps.append(build_semantic_map(session, occ_map, gen, meta["class_names"], method, infer, session_cfg, seed=0))
    ours, theirs = maps
    np.testing.assert_array_equal(ours.cell_labels, theirs.cell_labels)
    np.testing.assert_array_equal(ours.labels, theirs.labels)
    assert ours.vocabulary == theirs.vocabulary
    assert np.abs(ours.word_probs - theirs.word_probs).max() < 1e-5
    assert np.abs(ours.cell_entropy - theirs.cell_entropy).max() < 1e-5
