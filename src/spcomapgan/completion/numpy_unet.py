"""The trained U-Net generator's inference forward pass in numpy, so that ``map-session`` needs no torch.

:class:`NumpyUNet` computes what :class:`~spcomapgan.completion.networks.UNetGenerator` computes
in eval mode (``tests/test_numpy_unet.py`` compares the two: max abs logit difference below
1e-4 in float32), from the weights of its ``state_dict``:

- **spectral norm**: a parametrised weight is ``original / sigma`` with
  ``sigma = u . (W_mat v)`` from the stored power-iteration vectors ``_u`` and ``_v`` (eval mode
  runs no power iteration); ``W_mat`` is the weight with its output-channel dimension first
  (dimension 0 of a convolution's weight, 1 of a transposed convolution's), flattened;
- **batch norm** (running statistics) folded into the preceding (transposed) convolution:
  ``W' = W * s``, ``b' = (b - mean) * s + beta`` with ``s = gamma / sqrt(var + eps)``; instance
  norm (statistics of each map) is applied after the convolution; dropout is the identity;
- **4x4 stride-2 convolutions** (padding 1) as one matrix product over ``im2col`` patches, and
  **4x4 stride-2 transposed convolutions** as one matrix product followed by 16 strided adds;
- the **seed-propagation channels** (``seed_propagation=True``) as
  :func:`~spcomapgan.completion.networks.propagate_seeds` makes them, with
  :func:`~spcomapgan.core.geodesic.geodesic_seeds`.

Calling a :class:`NumpyUNet` on a condition batch gives what
:func:`~spcomapgan.completion.networks.complete` gives (the softmax, the input's class channels on
occupied and unknown cells): the generator interface of
:class:`~spcomapgan.concepts.spcomapgan.SpCoMapGAN`. Everything is float32, as torch runs it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from spcomapgan.core.geodesic import geodesic_seeds

__all__ = ["GENERATOR_DEFAULTS", "NumpyUNet", "conv_down", "conv_up", "seed_channels", "state_dict_shapes"]

GENERATOR_DEFAULTS: dict[str, Any] = {
    "base_channels": 32, "max_channels": 128, "spectral_norm": True, "bottleneck_size": 2, "norm": "batch",
    "dropout": 0.0, "seed_propagation": False,
}
"""``UNetGenerator``'s settings with defaults (``in_channels``, ``n_classes``, ``grid_size`` have none)."""

REQUIRED = ("in_channels", "n_classes", "grid_size")
NORM_EPS = 1e-5  # BatchNorm2d / InstanceNorm2d default
NORMS = ("batch", "instance", "none")


def _is_power_of_two(n) -> bool:
    return isinstance(n, int) and not isinstance(n, bool) and n > 0 and (n & (n - 1)) == 0


def check_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """The full settings (defaults filled in) of a ``UNetGenerator`` config; ``ValueError`` as its
    constructor raises for settings it refuses, or for names it does not know."""
    unknown = sorted(set(config) - set(REQUIRED) - set(GENERATOR_DEFAULTS))
    missing = [k for k in REQUIRED if k not in config]
    if unknown or missing:
        raise ValueError(f"generator settings: unknown {unknown}, missing {missing}")
    cfg = {**GENERATOR_DEFAULTS, **dict(config)}
    ints = ("in_channels", "n_classes", "grid_size", "base_channels", "max_channels", "bottleneck_size")
    if not all(isinstance(cfg[k], int) and not isinstance(cfg[k], bool) for k in ints):
        raise ValueError(f"generator settings: {ints} must be integers")
    if not _is_power_of_two(cfg["bottleneck_size"]):
        raise ValueError(f"bottleneck_size must be a power of two, got {cfg['bottleneck_size']!r}")
    if not _is_power_of_two(cfg["grid_size"]) or cfg["grid_size"] < 2 * cfg["bottleneck_size"]:
        raise ValueError(f"grid_size must be a power of two >= {2 * cfg['bottleneck_size']}, got {cfg['grid_size']!r}")
    if cfg["n_classes"] < 1 or cfg["in_channels"] < 1:
        raise ValueError("need n_classes >= 1 and in_channels >= 1")
    if cfg["base_channels"] < 1 or cfg["max_channels"] < cfg["base_channels"]:
        raise ValueError("need 1 <= base_channels <= max_channels")
    if cfg["norm"] not in NORMS:
        raise ValueError(f"norm must be one of {NORMS}, got {cfg['norm']!r}")
    if not isinstance(cfg["dropout"], (int, float)) or not 0.0 <= cfg["dropout"] < 1.0:
        raise ValueError(f"dropout must be in [0, 1), got {cfg['dropout']!r}")
    if not isinstance(cfg["spectral_norm"], bool) or not isinstance(cfg["seed_propagation"], bool):
        raise ValueError("spectral_norm and seed_propagation must be booleans")
    return cfg


def _layers(cfg: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The (transposed) convolutions of the U-Net, encoder first, as ``UNetGenerator`` builds them:
    per layer its ``state_dict`` prefix, ``kind`` (``down``/``up``), channels, bias and norm."""
    depth = int(round(math.log2(cfg["grid_size"] // cfg["bottleneck_size"])))
    chans = [min(cfg["base_channels"] * 2**i, cfg["max_channels"]) for i in range(depth)]
    use_bias = cfg["norm"] != "batch"
    in_first = cfg["in_channels"] + (cfg["n_classes"] + 1) * cfg["seed_propagation"]
    layers = []
    for i in range(depth):  # downs[i] = [LeakyReLU (i > 0)], Conv2d, [norm (0 < i < depth - 1)]
        conv = 0 if i == 0 else 1
        layers.append(dict(kind="down", index=i, prefix=f"downs.{i}.{conv}", c_in=in_first if i == 0 else chans[i - 1],
                           c_out=chans[i], bias=use_bias or i == 0 or i == depth - 1,
                           norm=f"downs.{i}.{conv + 1}" if 0 < i < depth - 1 and cfg["norm"] != "none" else None))
    for i in range(depth):  # ups[i] = ReLU, ConvTranspose2d, [norm (i > 0)], [Dropout]
        layers.append(dict(kind="up", index=i, prefix=f"ups.{i}.1", c_in=chans[i] if i == depth - 1 else 2 * chans[i],
                           c_out=cfg["n_classes"] if i == 0 else chans[i - 1], bias=use_bias or i == 0,
                           norm=f"ups.{i}.2" if i > 0 and cfg["norm"] != "none" else None))
    return layers


def state_dict_shapes(config: Mapping[str, Any]) -> dict[str, tuple[int, ...]]:
    """Every ``state_dict`` entry of the ``UNetGenerator`` that ``config`` describes, with its shape
    (in the module's order)."""
    cfg = check_config(config)
    shapes: dict[str, tuple[int, ...]] = {}
    for layer in _layers(cfg):
        c_in, c_out, p = layer["c_in"], layer["c_out"], layer["prefix"]
        weight = (c_out, c_in, 4, 4) if layer["kind"] == "down" else (c_in, c_out, 4, 4)
        if not cfg["spectral_norm"]:
            shapes[f"{p}.weight"] = weight
        if layer["bias"]:
            shapes[f"{p}.bias"] = (c_out,)
        if cfg["spectral_norm"]:  # (the parametrisation is registered after the bias)
            shapes[f"{p}.parametrizations.weight.original"] = weight
            shapes[f"{p}.parametrizations.weight.0._u"] = (c_out,)
            shapes[f"{p}.parametrizations.weight.0._v"] = (c_in * 16,)
        if layer["norm"] is not None:
            shapes[f"{layer['norm']}.weight"] = (c_out,)
            shapes[f"{layer['norm']}.bias"] = (c_out,)
            if cfg["norm"] == "batch":
                shapes[f"{layer['norm']}.running_mean"] = (c_out,)
                shapes[f"{layer['norm']}.running_var"] = (c_out,)
                shapes[f"{layer['norm']}.num_batches_tracked"] = ()
    return shapes


def spectral_normalised(original: np.ndarray, u: np.ndarray, v: np.ndarray, out_dim: int) -> np.ndarray:
    """``original / sigma``, ``sigma = u . (W_mat v)`` (torch's spectral norm in eval mode); ``W_mat``:
    ``original`` with dimension ``out_dim`` first, flattened to ``(len(u), len(v))``."""
    w_mat = np.moveaxis(original, out_dim, 0).reshape(original.shape[out_dim], -1)
    sigma = np.dot(u, w_mat @ v)
    return original / sigma


def conv_down(x: np.ndarray, weight: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """4x4 convolution, stride 2, padding 1: ``(N, C, H, W)`` -> ``(N, C_out, H/2, W/2)``.

    ``weight``: ``(C_out, C, 4, 4)``; ``bias``: ``(C_out,)``. The ``(C * 16, N * H/2 * W/2)``
    patches of the batch (``im2col``) times the ``(C_out, C * 16)`` weight matrix: one 2-D product.
    """
    n, c, h, w = x.shape
    c_out = weight.shape[0]
    padded = np.pad(x, ((0, 0), (0, 0), (1, 1), (1, 1)))
    sn, sc, sh, sw = padded.strides
    patches = np.lib.stride_tricks.as_strided(padded, (c, 4, 4, n, h // 2, w // 2), (sc, sh, sw, sn, 2 * sh, 2 * sw),
                                              writeable=False)
    out = weight.reshape(c_out, c * 16) @ patches.reshape(c * 16, n * (h // 2) * (w // 2)) + bias[:, None]
    return out.reshape(c_out, n, h // 2, w // 2).transpose(1, 0, 2, 3)


def conv_up(x: np.ndarray, weight: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """4x4 transposed convolution, stride 2, padding 1: ``(N, C, H, W)`` -> ``(N, C_out, 2H, 2W)``.

    ``weight``: ``(C, C_out, 4, 4)``; ``bias``: ``(C_out,)``. Input pixel ``(i, j)`` adds
    ``x[:, :, i, j] . weight[:, :, ky, kx]`` to output pixel ``(2i - 1 + ky, 2j - 1 + kx)``: one
    ``(C_out * 16, C)`` by ``(C, N * H * W)`` product, then one strided add per kernel tap.
    """
    n, c, h, w = x.shape
    c_out = weight.shape[1]
    pixels = x.transpose(1, 0, 2, 3).reshape(c, n * h * w)
    taps = (weight.reshape(c, c_out * 16).T @ pixels).reshape(c_out, 4, 4, n, h, w)
    full = np.zeros((c_out, n, 2 * h + 2, 2 * w + 2), dtype=taps.dtype)
    for ky in range(4):
        for kx in range(4):
            full[:, :, ky:ky + 2 * h:2, kx:kx + 2 * w:2] += taps[:, ky, kx]
    return full[:, :, 1:2 * h + 1, 1:2 * w + 1].transpose(1, 0, 2, 3) + bias[:, None, None]


def seed_channels(condition: np.ndarray, n_classes: int) -> np.ndarray:
    """The seed-propagation channels ``(N, L + 1, G, G)`` of a condition batch ``(N, L + 3, G, G)``,
    as :func:`~spcomapgan.completion.networks.propagate_seeds` computes them: the class of the
    wall-aware nearest seed one-hot (zero where no seed reaches), and the path length / ``G``."""
    cls = condition[:, :n_classes]
    seeded = cls.max(axis=1) > 0
    free = seeded | (condition[:, n_classes + 2] > 0.5)
    cond = np.where(seeded, cls.argmax(axis=1), -1)
    dist, label = geodesic_seeds(free, cond)
    onehot = (label[:, None] == np.arange(n_classes)[None, :, None, None]).astype(np.float32)
    dist_channel = np.maximum(dist, 0).astype(np.float32) / np.float32(condition.shape[-2])
    return np.concatenate([onehot, dist_channel[:, None]], axis=1)


def _instance_norm(h: np.ndarray, gamma: np.ndarray, beta: np.ndarray) -> np.ndarray:
    mean = h.mean(axis=(2, 3), keepdims=True)
    var = h.var(axis=(2, 3), keepdims=True)
    return (h - mean) / np.sqrt(var + np.float32(NORM_EPS)) * gamma[:, None, None] + beta[:, None, None]


class NumpyUNet:
    """A ``UNetGenerator`` in eval mode, in numpy: ``(N, in_channels, G, G)`` conditions -> class
    logits (:meth:`logits`) or completed class probabilities (``__call__``), float32.

    Build it with :meth:`from_state_dict` from a checkpoint's ``meta["generator"]`` settings and
    its ``state_dict`` (numpy arrays; :func:`spcomapgan.completion.checkpoint_reader.load_numpy_generator`).
    Attributes: ``config`` (the settings), ``in_channels``, ``n_classes``, ``grid_size``, ``depth``.
    """

    def __init__(self, config: Mapping[str, Any], layers: list[dict[str, Any]]) -> None:
        self.config = dict(config)
        self.in_channels = int(config["in_channels"])
        self.n_classes = int(config["n_classes"])
        self.grid_size = int(config["grid_size"])
        self.seed_propagation = bool(config["seed_propagation"])
        self.depth = len(layers) // 2
        self._downs = layers[:self.depth]
        self._ups = layers[self.depth:]

    @classmethod
    def from_state_dict(cls, config: Mapping[str, Any], state: Mapping[str, np.ndarray]) -> "NumpyUNet":
        """The network of ``config`` with the weights of ``state`` (names and shapes must be exactly
        those of :func:`state_dict_shapes`, else ``ValueError``); weights folded once here."""
        cfg = check_config(config)
        want = state_dict_shapes(cfg)
        got = {k: tuple(np.shape(v)) for k, v in state.items()}
        if got != want:
            wrong = sorted(set(want) ^ set(got)) or sorted(k for k in want if want[k] != got[k])
            raise ValueError(f"the weights do not fit the generator its settings describe: {wrong[:3]}")
        layers = []
        for spec in _layers(cfg):
            p, out_dim = spec["prefix"], 0 if spec["kind"] == "down" else 1
            if cfg["spectral_norm"]:
                weight = spectral_normalised(np.asarray(state[f"{p}.parametrizations.weight.original"], np.float32),
                                             np.asarray(state[f"{p}.parametrizations.weight.0._u"], np.float32),
                                             np.asarray(state[f"{p}.parametrizations.weight.0._v"], np.float32), out_dim)
            else:
                weight = np.asarray(state[f"{p}.weight"], np.float32)
            bias = (np.asarray(state[f"{p}.bias"], np.float32) if spec["bias"]
                    else np.zeros(spec["c_out"], np.float32))
            instance = None
            if spec["norm"] is not None and cfg["norm"] == "batch":
                n = spec["norm"]
                scale = (np.asarray(state[f"{n}.weight"], np.float32)
                         / np.sqrt(np.asarray(state[f"{n}.running_var"], np.float32) + np.float32(NORM_EPS)))
                shape = (-1, 1, 1, 1) if out_dim == 0 else (1, -1, 1, 1)
                weight = weight * scale.reshape(shape)
                bias = (bias - np.asarray(state[f"{n}.running_mean"], np.float32)) * scale + np.asarray(
                    state[f"{n}.bias"], np.float32)
            elif spec["norm"] is not None:
                instance = (np.asarray(state[f"{spec['norm']}.weight"], np.float32),
                            np.asarray(state[f"{spec['norm']}.bias"], np.float32))
            layers.append(dict(kind=spec["kind"], weight=np.ascontiguousarray(weight, np.float32),
                               bias=bias.astype(np.float32), instance=instance))
        return cls(cfg, layers)

    def _check_input(self, condition: np.ndarray) -> np.ndarray:
        x = np.asarray(condition)
        G = self.grid_size
        if x.ndim != 4 or x.shape[1] != self.in_channels or x.shape[2:] != (G, G):
            raise ValueError(f"expected input (N, {self.in_channels}, {G}, {G}), got {tuple(x.shape)}")
        return x.astype(np.float32, copy=False)

    @staticmethod
    def _apply(layer: dict[str, Any], h: np.ndarray) -> np.ndarray:
        conv = conv_down if layer["kind"] == "down" else conv_up
        h = conv(h, layer["weight"], layer["bias"])
        return h if layer["instance"] is None else _instance_norm(h, *layer["instance"])

    def logits(self, condition: np.ndarray) -> np.ndarray:
        """Class logits ``(N, L, G, G)`` float32 of a condition batch ``(N, in_channels, G, G)``."""
        x = self._check_input(condition)
        h = np.concatenate([x, seed_channels(x, self.n_classes)], axis=1) if self.seed_propagation else x
        skips = []
        for i, layer in enumerate(self._downs):
            h = self._apply(layer, h if i == 0 else np.where(h > 0, h, np.float32(0.2) * h))  # LeakyReLU(0.2)
            skips.append(h)
        h = self._apply(self._ups[-1], np.maximum(skips[-1], np.float32(0)))
        for i in range(self.depth - 2, -1, -1):
            h = self._apply(self._ups[i], np.maximum(np.concatenate([h, skips[i]], axis=1), np.float32(0)))
        return h

    def __call__(self, condition: np.ndarray) -> np.ndarray:
        """Completed class distribution ``(N, L, G, G)`` float32, as
        :func:`~spcomapgan.completion.networks.complete` gives it in eval mode: the softmax of the
        logits, and the input's class channels on cells it marks occupied or unknown."""
        x = self._check_input(condition)
        z = self.logits(x)
        e = np.exp(z - z.max(axis=1, keepdims=True))
        probs = e / e.sum(axis=1, keepdims=True)
        L = self.n_classes
        known = (x[:, L] + x[:, L + 1]) > 0.5
        return np.where(known[:, None], x[:, :L], probs)
