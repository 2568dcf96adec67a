"""Networks of the inference models (docs/method.md#networks): a U-Net generator and a PatchGAN discriminator.

The layout follows the pix2pix family of networks (encoder-decoder with skip
connections; 4x4 convolutions with stride 2), with spectral normalisation on
every convolution (SNGAN).

Tensors
-------
- condition ``I(m, x, C)``: ``(N, L + 3, G, G)`` float, channels ``0..L-1`` class
  distribution of labelled cells, ``L`` occupied, ``L + 1`` unknown, ``L + 2`` free
  but unlabelled (docs/method.md#completed-map);
- generator output: ``(N, L, G, G)`` logits over the ``L`` classes;
- discriminator input: the condition concatenated with a class map, ``(N, 2L + 3, G, G)``;
  output: ``(N, 1, P, P)`` patch scores (unbounded, hinge loss).

Helpers :func:`overwrite_known`, :func:`complete` and :func:`predict_labels` turn
logits into the completed map of docs/method.md#completed-map: the softmax over the class
channels, with occupied and unknown cells taken from the input (where the input's
class channels are all zero), and the argmax class on every free cell.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn
from torch.nn.utils import parametrize
from torch.nn.utils.parametrizations import spectral_norm as _spectral_norm

from spcomapgan.completion.numpy_unet import NORMS
from spcomapgan.core.geodesic import geodesic_seeds
from spcomapgan.core.grid import NO_LABEL

__all__ = [
    "ArrayGenerator",
    "UNetGenerator",
    "PatchDiscriminator",
    "HingeGANLoss",
    "hinge_d_loss",
    "hinge_g_loss",
    "check_condition",
    "known_mask",
    "overwrite_known",
    "complete",
    "class_argmax",
    "predict_labels",
    "count_parameters",
    "has_spectral_norm",
    "inference_copy",
]

_NORMS = NORMS  # the torch-free twin's (completion.numpy_unet)


def _sn(module: nn.Module, enabled: bool) -> nn.Module:
    """Wrap ``module`` in spectral normalisation (one power iteration per training forward)."""
    return _spectral_norm(module) if enabled else module


def _norm_layer(kind: str, channels: int) -> nn.Module:
    if kind == "batch":
        return nn.BatchNorm2d(channels)
    if kind == "instance":
        return nn.InstanceNorm2d(channels, affine=True)
    return nn.Identity()


def _is_power_of_two(n: int) -> bool:
    return isinstance(n, int) and n > 0 and (n & (n - 1)) == 0


def check_condition(tensor: torch.Tensor, n_classes: int, grid_size: int | None = None) -> None:
    """Raise ``ValueError`` unless ``tensor`` is a condition batch ``(N, n_classes + 3, G, G)``.

    ``grid_size``, when given, must match ``G``.
    """
    if not isinstance(tensor, torch.Tensor):
        raise TypeError(f"condition must be a torch.Tensor, got {type(tensor).__name__}")
    if tensor.ndim != 4:
        raise ValueError(
            f"condition must have shape (N, L+3, G, G) = (N, {n_classes + 3}, G, G); "
            f"got {tuple(tensor.shape)} ({tensor.ndim} dimensions)"
        )
    if tensor.shape[1] != n_classes + 3:
        raise ValueError(
            f"condition has {tensor.shape[1]} channels but the model expects L+3 = {n_classes + 3} "
            f"(L = {n_classes} classes + occupied, unknown, free-unlabelled); "
            "was it encoded with another class vocabulary?"
        )
    if tensor.shape[2] != tensor.shape[3]:
        raise ValueError(f"condition grid must be square, got {tuple(tensor.shape[2:])}")
    if grid_size is not None and tensor.shape[2] != grid_size:
        raise ValueError(
            f"condition grid is {tensor.shape[2]}x{tensor.shape[3]} but the model was built for "
            f"{grid_size}x{grid_size}"
        )


class UNetGenerator(nn.Module):
    """U-Net generator ``(N, in_channels, G, G) -> (N, n_classes, G, G)`` class logits.

    The encoder halves the resolution ``log2(G / bottleneck_size)`` times with
    4x4 stride-2 convolutions (channels ``base_channels * 2**i`` capped at
    ``max_channels``); the decoder mirrors it with 4x4 stride-2 transposed
    convolutions, each taking the previous decoder output concatenated with the
    encoder feature map of the same resolution (skip connection).

    Args:
        in_channels: condition channels, normally ``n_classes + 3``.
        n_classes: ``L``.
        grid_size: ``G``; a power of two, at least ``2 * bottleneck_size``.
        base_channels: channels after the first convolution.
        max_channels: cap on the channel count of deeper levels.
        spectral_norm: spectral normalisation on every (transposed) convolution.
        bottleneck_size: spatial size of the innermost feature map (1 as in
            pix2pix or 2, the default).
        norm: ``"batch"`` (pix2pix), ``"instance"`` or ``"none"``; never on the
            outermost and innermost layers.
        dropout: dropout probability on the three innermost decoder layers (pix2pix uses 0.5).
        seed_propagation: **[choice, beyond the paper]** also feed the network the result of
            propagating the condition's seeds through free space (:func:`propagate_seeds`:
            the wall-aware nearest seed's class, one-hot, and the geodesic distance to it).
            It is a fixed function of the input, so the generator is still ``G(I(m, x, C))``;
            the convolutions no longer have to learn long-range flood filling and can spend
            their capacity on what seeds do not say (rooms without seeds, wrong seeds).
    """

    def __init__(
        self,
        in_channels: int,
        n_classes: int,
        grid_size: int,
        base_channels: int = 32,
        max_channels: int = 128,
        spectral_norm: bool = True,
        bottleneck_size: int = 2,
        norm: str = "batch",
        dropout: float = 0.0,
        seed_propagation: bool = False,
    ) -> None:
        super().__init__()
        if not _is_power_of_two(bottleneck_size):
            raise ValueError(f"bottleneck_size must be a power of two, got {bottleneck_size!r}")
        if not _is_power_of_two(grid_size) or grid_size < 2 * bottleneck_size:
            raise ValueError(
                f"grid_size must be a power of two >= {2 * bottleneck_size} (e.g. 32, 64, 128, 256); "
                f"got {grid_size!r}"
            )
        if n_classes < 1 or in_channels < 1:
            raise ValueError(f"need n_classes >= 1 and in_channels >= 1, got {n_classes}, {in_channels}")
        if base_channels < 1 or max_channels < base_channels:
            raise ValueError(f"need 1 <= base_channels <= max_channels, got {base_channels}, {max_channels}")
        if norm not in _NORMS:
            raise ValueError(f"norm must be one of {_NORMS}, got {norm!r}")
        if not 0.0 <= dropout < 1.0:
            raise ValueError(f"dropout must be in [0, 1), got {dropout}")

        self.in_channels = int(in_channels)
        self.n_classes = int(n_classes)
        self.grid_size = int(grid_size)
        self.config: dict[str, Any] = dict(
            in_channels=int(in_channels),
            n_classes=int(n_classes),
            grid_size=int(grid_size),
            base_channels=int(base_channels),
            max_channels=int(max_channels),
            spectral_norm=bool(spectral_norm),
            bottleneck_size=int(bottleneck_size),
            norm=str(norm),
            dropout=float(dropout),
            seed_propagation=bool(seed_propagation),
        )
        self.seed_propagation = bool(seed_propagation)

        depth = int(round(math.log2(grid_size // bottleneck_size)))
        self.depth = depth
        chans = [min(base_channels * 2**i, max_channels) for i in range(depth)]
        use_bias = norm != "batch"

        downs = []
        for i in range(depth):
            c_in = (in_channels + (n_classes + 1) * self.seed_propagation) if i == 0 else chans[i - 1]
            layers: list[nn.Module] = []
            if i > 0:
                layers.append(nn.LeakyReLU(0.2))
            innermost = i == depth - 1
            layers.append(
                _sn(nn.Conv2d(c_in, chans[i], 4, 2, 1, bias=use_bias or i == 0 or innermost), spectral_norm)
            )
            if 0 < i < depth - 1:
                layers.append(_norm_layer(norm, chans[i]))
            downs.append(nn.Sequential(*layers))
        self.downs = nn.ModuleList(downs)

        ups = []
        for i in range(depth):
            innermost = i == depth - 1
            c_in = chans[i] if innermost else 2 * chans[i]
            c_out = n_classes if i == 0 else chans[i - 1]
            layers = [nn.ReLU()]
            layers.append(_sn(nn.ConvTranspose2d(c_in, c_out, 4, 2, 1, bias=use_bias or i == 0), spectral_norm))
            if i > 0:
                layers.append(_norm_layer(norm, c_out))
                if dropout > 0 and i >= depth - 3:
                    layers.append(nn.Dropout(dropout))
            ups.append(nn.Sequential(*layers))
        self.ups = nn.ModuleList(ups)

    def forward(self, inputs: torch.Tensor, seed_features: torch.Tensor | None = None) -> torch.Tensor:
        """Class logits ``(N, L, G, G)`` for a condition batch ``(N, in_channels, G, G)``.

        ``seed_features``: :func:`propagate_seeds` of ``inputs`` ``(N, L + 1, G, G)``, when the caller
        has it already (the training data pipeline computes it in its workers); ``None``: computed here.
        Ignored without ``seed_propagation``.
        """
        if inputs.ndim != 4 or inputs.shape[1] != self.in_channels:
            if self.in_channels == self.n_classes + 3:
                check_condition(inputs, self.n_classes, self.grid_size)
            raise ValueError(
                f"expected input (N, {self.in_channels}, {self.grid_size}, {self.grid_size}), "
                f"got {tuple(inputs.shape)}"
            )
        if inputs.shape[2] != self.grid_size or inputs.shape[3] != self.grid_size:
            raise ValueError(
                f"input grid is {inputs.shape[2]}x{inputs.shape[3]} but the generator was built for "
                f"{self.grid_size}x{self.grid_size}"
            )
        skips = []
        h = inputs
        if self.seed_propagation:
            if seed_features is None:
                seed_features = propagate_seeds(inputs, self.n_classes)
            elif seed_features.shape != (inputs.shape[0], self.n_classes + 1, *inputs.shape[2:]):
                raise ValueError(f"seed_features must have shape (N, L+1, G, G) = "
                                 f"{(inputs.shape[0], self.n_classes + 1, *inputs.shape[2:])}, got {tuple(seed_features.shape)}")
            h = torch.cat([inputs, seed_features.to(inputs.dtype)], dim=1)
        for down in self.downs:
            h = down(h)
            skips.append(h)
        h = self.ups[-1](skips[-1])
        for i in range(self.depth - 2, -1, -1):
            h = self.ups[i](torch.cat([h, skips[i]], dim=1))
        return h

    def complete(self, inputs: torch.Tensor) -> torch.Tensor:
        """Class probabilities with occupied/unknown cells overwritten by the input (see :func:`complete`)."""
        return complete(self, inputs)


@torch.no_grad()
def propagate_seeds(inputs: torch.Tensor, n_classes: int) -> torch.Tensor:
    """Wall-aware seed propagation features ``(N, L + 1, G, G)`` of a condition batch.

    Every free cell takes the class of the nearest seed by 4-connected path length through
    free cells (ties: the lowest class), as the wall-aware NN baseline does; channels
    ``0..L-1`` hold that class one-hot (all zero where no seed reaches), channel ``L`` the
    path length in cells divided by ``G``. A soft seed counts with its most probable class.
    The flood runs in numpy on the CPU (a batched frontier search, ~0.3 ms per 64x64 map),
    several times faster than the same flood as torch ops.
    """

    cls = inputs[:, :n_classes]
    seeded = (cls.amax(dim=1) > 0).cpu().numpy()
    free = seeded | (inputs[:, n_classes + 2] > 0.5).cpu().numpy()
    # numpy's argmax (the first maximum, as torch's): torch's over the channels of an NCHW batch
    # was ~6x slower on CPU, a third of the training data pipeline
    cond = np.where(seeded, cls.detach().float().cpu().numpy().argmax(axis=1), -1)
    dist, label = geodesic_seeds(free, cond)
    label_t = torch.from_numpy(label.astype(np.int64)).to(inputs.device)
    onehot = F.one_hot(label_t.clamp(min=0), n_classes).permute(0, 3, 1, 2).to(inputs.dtype)
    onehot = onehot * (label_t >= 0).unsqueeze(1).to(inputs.dtype)
    dist_t = torch.from_numpy(np.maximum(dist, 0).astype(np.float32)).to(inputs.device, inputs.dtype)
    return torch.cat([onehot, (dist_t / float(inputs.shape[-2])).unsqueeze(1)], dim=1)


class PatchDiscriminator(nn.Module):
    """PatchGAN discriminator on (condition, class map) pairs, spectrally normalised, no other norm.

    ``n_layers`` stride-2 4x4 convolutions (channels ``base_channels * 2**i``
    capped at ``max_channels``), one stride-1 4x4 convolution and a final
    stride-1 4x4 convolution to one score per patch. At G = 64 with
    ``n_layers = 3`` the output is ``6 x 6`` patches with a 70-cell receptive field.

    Args:
        in_channels: ``(L + 3) + L`` for a condition and a class map.
    """

    def __init__(
        self,
        in_channels: int,
        base_channels: int = 32,
        n_layers: int = 3,
        spectral_norm: bool = True,
        max_channels: int = 256,
    ) -> None:
        super().__init__()
        if n_layers < 1:
            raise ValueError(f"n_layers must be >= 1, got {n_layers}")
        if base_channels < 1 or max_channels < base_channels:
            raise ValueError(f"need 1 <= base_channels <= max_channels, got {base_channels}, {max_channels}")
        self.config: dict[str, Any] = dict(
            in_channels=int(in_channels),
            base_channels=int(base_channels),
            n_layers=int(n_layers),
            spectral_norm=bool(spectral_norm),
            max_channels=int(max_channels),
        )
        layers: list[nn.Module] = []
        c_prev = in_channels
        for i in range(n_layers):
            c = min(base_channels * 2**i, max_channels)
            layers += [_sn(nn.Conv2d(c_prev, c, 4, 2, 1), spectral_norm), nn.LeakyReLU(0.2)]
            c_prev = c
        c = min(base_channels * 2**n_layers, max_channels)
        layers += [_sn(nn.Conv2d(c_prev, c, 4, 1, 1), spectral_norm), nn.LeakyReLU(0.2)]
        layers += [_sn(nn.Conv2d(c, 1, 4, 1, 1), spectral_norm)]
        self.model = nn.Sequential(*layers)

    def forward(self, pair: torch.Tensor) -> torch.Tensor:
        return self.model(pair)


# --------------------------------------------------------------------------- losses


def hinge_d_loss(real_scores: torch.Tensor, fake_scores: torch.Tensor) -> torch.Tensor:
    """Discriminator hinge loss ``E[relu(1 - D(real))] + E[relu(1 + D(fake))]``."""
    return F.relu(1.0 - real_scores).mean() + F.relu(1.0 + fake_scores).mean()


def hinge_g_loss(fake_scores: torch.Tensor) -> torch.Tensor:
    """Generator hinge loss ``-E[D(fake)]``."""
    return -fake_scores.mean()


class HingeGANLoss(nn.Module):
    """Hinge adversarial loss (Lim & Ye 2017; used by SNGAN / SAGAN).

    - discriminator: ``mean(relu(1 - D(c, y))) + mean(relu(1 + D(c, G(c))))``;
      scores of real pairs are pushed above +1 and of fake pairs below -1, and
      beyond the margin they give no gradient;
    - generator: ``-mean(D(c, G(c)))``.

    ``loss(scores, real=True/False, for_discriminator=True)`` gives one term; the
    helpers :func:`hinge_d_loss` and :func:`hinge_g_loss` give the full losses.
    """

    def forward(self, scores: torch.Tensor, real: bool, for_discriminator: bool = True) -> torch.Tensor:
        if for_discriminator:
            return F.relu(1.0 - scores).mean() if real else F.relu(1.0 + scores).mean()
        if real:
            raise ValueError("the generator's hinge loss is defined on fake scores only (real=False)")
        return -scores.mean()

    d_loss = staticmethod(hinge_d_loss)
    g_loss = staticmethod(hinge_g_loss)


# --------------------------------------------------------------------------- completion helpers


def known_mask(inputs: torch.Tensor, n_classes: int | None = None) -> torch.Tensor:
    """Boolean ``(N, G, G)``: cells that the input marks occupied or unknown (not free)."""
    if n_classes is None:
        n_classes = inputs.shape[1] - 3
    return (inputs[:, n_classes] + inputs[:, n_classes + 1]) > 0.5


def overwrite_known(probs: torch.Tensor, inputs: torch.Tensor) -> torch.Tensor:
    """Copy the input onto occupied and unknown cells of a class map (docs/method.md#completed-map).

    ``probs``: ``(N, L, G, G)``; ``inputs``: the condition ``(N, L + 3, G, G)``. On
    occupied/unknown cells the result takes the input's class channels (all zero
    there), on free cells it keeps ``probs``. Returns a new tensor.
    """
    n_classes = probs.shape[1]
    check_condition(inputs, n_classes)
    if probs.shape[0] != inputs.shape[0] or probs.shape[2:] != inputs.shape[2:]:
        raise ValueError(f"probs {tuple(probs.shape)} and inputs {tuple(inputs.shape)} do not match")
    known = known_mask(inputs, n_classes).unsqueeze(1)
    return torch.where(known, inputs[:, :n_classes].to(probs.dtype), probs)


def complete(generator: nn.Module, inputs: torch.Tensor) -> torch.Tensor:
    """Completed class distribution ``(N, L, G, G)``: softmax of the logits, input on known cells.

    Runs the generator in its current mode with gradients (call ``generator.eval()``
    and ``torch.no_grad()`` for inference; in training mode spectral norm advances
    its power iteration and batch norm uses batch statistics).
    """
    logits = generator(inputs)
    return overwrite_known(torch.softmax(logits, dim=1), inputs)


class ArrayGenerator:
    """A torch generator as a :class:`spcomapgan.concepts.base.Generator`: numpy condition batches
    in, numpy class probabilities out, for the semantic-mapping samplers.

    ``module``: a :class:`UNetGenerator` (any ``torch.nn.Module`` giving ``(N, L, G, G)`` logits),
    run through :func:`complete` in eval mode without gradients on the module's device and dtype,
    its mode restored afterwards; or any callable mapping an ``(N, L+3, G, G)`` float tensor to
    ``(N, L, G, G)`` class probabilities (tensor or array). A call takes the ``(N, L+3, G, G)``
    float32 array and returns ``(N, L, G, G)`` float64. ``n_classes`` and ``grid_size`` are the
    module's, when it has them.
    """

    def __init__(self, module) -> None:
        if not callable(module):
            raise ValueError(f"generator: expected a torch module or a callable, got {type(module).__name__}")
        self.module = module
        for name in ("n_classes", "grid_size"):
            if hasattr(module, name):
                setattr(self, name, getattr(module, name))

    def __call__(self, condition: np.ndarray) -> np.ndarray:
        t = torch.from_numpy(condition)
        gen = self.module
        if isinstance(gen, nn.Module):
            try:
                param = next(gen.parameters())
                t = t.to(device=param.device, dtype=param.dtype)
            except StopIteration:
                pass
            was = gen.training
            gen.eval()
            try:
                with torch.no_grad():
                    out = complete(gen, t)
            finally:
                gen.train(was)
        else:
            with torch.no_grad():
                out = gen(t)
        return out.detach().cpu().double().numpy() if isinstance(out, torch.Tensor) else np.asarray(out, np.float64)


def class_argmax(logits: torch.Tensor) -> torch.Tensor:
    """``(N, G, G)`` int64 index of the largest of the ``L`` class scores ``(N, L, G, G)`` (the first on ties).

    ``max(dim=1).indices``, which equals ``argmax(dim=1)`` but runs ~5x faster on CPU for this
    layout (46 vs 9 ms for 64 maps of 13 classes).
    """
    return logits.max(dim=1).indices


@torch.no_grad()
def predict_labels(generator: nn.Module, inputs: torch.Tensor) -> torch.Tensor:
    """Predicted class per cell ``(N, G, G)`` int64: argmax over the ``L`` classes on free cells,
    ``NO_LABEL`` (-1) on occupied and unknown cells.

    The generator runs in eval mode (running batch-norm statistics, no dropout)
    and is put back into its previous mode afterwards.
    """
    was_training = generator.training
    generator.eval()
    try:
        logits = generator(inputs)
    finally:
        generator.train(was_training)
    labels = class_argmax(logits)
    known = known_mask(inputs, logits.shape[1])
    return labels.masked_fill(known, NO_LABEL)


# --------------------------------------------------------------------------- introspection


def count_parameters(module: nn.Module) -> int:
    """Number of trainable parameters (spectral norm's ``_u``/``_v`` buffers excluded)."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad)


def has_spectral_norm(module: nn.Module) -> bool:
    """Whether ``module`` has a spectral-norm parametrisation on its ``weight``."""

    if not parametrize.is_parametrized(module, "weight"):
        return False
    return any(type(p).__name__ == "_SpectralNorm" for p in module.parametrizations["weight"])


def inference_copy(module: nn.Module) -> nn.Module:
    """An eval-mode copy of a :class:`UNetGenerator` or :class:`PatchDiscriminator` without gradients
    and without spectral normalisation, whose weights are those the spectral norm computes in eval
    mode (``W / sigma`` from the stored power-iteration vectors): the same outputs, bit for bit,
    without recomputing ``W / sigma`` on every forward pass (a Gibbs loop calls the generator
    hundreds of times per home). ``module`` is unchanged; another module comes back as it is.
    """
    if type(module) not in (UNetGenerator, PatchDiscriminator) or not module.config.get("spectral_norm"):
        return module
    was = module.training
    module.eval()
    try:
        with torch.no_grad():
            state = {k: v for k, v in module.state_dict().items() if ".parametrizations." not in k}
            for name, sub in module.named_modules():
                if has_spectral_norm(sub):
                    state[f"{name}.weight"] = sub.weight.detach().clone()
    finally:
        module.train(was)
    out = type(module)(**{**module.config, "spectral_norm": False})
    out.load_state_dict(state)
    param = next(module.parameters())
    return out.to(device=param.device, dtype=param.dtype).eval().requires_grad_(False)
