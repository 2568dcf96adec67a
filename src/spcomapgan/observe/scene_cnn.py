"""Scene-classification CNNs (ResNet-18, AlexNet) for the image features ``f_t`` (docs/method.md#image-features).

The networks are defined here, without torchvision, with torchvision's layer names, so that
the published Places weights load directly:

* ``resnet18``: the ResNet-18 of ``resnet18_places365.pth.tar`` (CSAIL Places365; keys
  ``conv1.weight``, ``bn1.*``, ``layer1.0.conv1.weight`` ... ``layer4.1.bn2.*``,
  ``fc.weight``/``fc.bias``, saved with a ``module.`` prefix under a ``state_dict`` key).
* ``alexnet``: torchvision's AlexNet layout (``features.{0,3,6,8,10}`` convolutions,
  ``classifier.{1,4,6}`` linear layers), as in ``alexnet_places365.pth.tar`` and Places205
  AlexNets converted to that layout. The channel widths, the hidden width and the
  convolution groups are read from the weights (so 64-192-384-256-256 torchvision weights
  and 96-256-384-384-256 Caffe-style weights with grouped convolutions both load); layers
  the torchvision layout lacks (Caffe's local response normalisation) are not modelled.

No weights are downloaded: :func:`load_scene_cnn` reads a local file.
:func:`classify` applies the standard ImageNet/Places preprocessing: BGR to RGB, resize
the shorter side to 256 (bilinear, OpenCV), centre crop 224 x 224, scale to ``[0, 1]``,
normalise by the ImageNet mean ``(0.485, 0.456, 0.406)`` and std ``(0.229, 0.224, 0.225)``;
it returns the softmax over the network's classes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn

__all__ = [
    "ARCHS",
    "AlexNet",
    "IMAGENET_MEAN",
    "IMAGENET_STD",
    "ResNet18",
    "build_scene_cnn",
    "classify",
    "load_scene_cnn",
    "preprocess",
    "read_state_dict",
]

ARCHS = ("resnet18", "alexnet")
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
RESIZE = 256
CROP = 224


# --------------------------------------------------------------------------- networks


class BasicBlock(nn.Module):
    """ResNet basic block (two 3x3 convolutions), torchvision names ``conv1 bn1 conv2 bn2 downsample``."""

    def __init__(self, in_ch: int, out_ch: int, stride: int = 1):
        super().__init__()
        self.conv1 = nn.Conv2d(in_ch, out_ch, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(out_ch)
        self.relu = nn.ReLU(inplace=True)
        self.conv2 = nn.Conv2d(out_ch, out_ch, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(out_ch)
        self.downsample = None
        if stride != 1 or in_ch != out_ch:
            self.downsample = nn.Sequential(
                nn.Conv2d(in_ch, out_ch, 1, stride, bias=False), nn.BatchNorm2d(out_ch)
            )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        return self.relu(out + identity)


class ResNet18(nn.Module):
    """ResNet-18 with torchvision's parameter names; ``n_classes`` outputs (logits)."""

    arch = "resnet18"

    def __init__(self, n_classes: int = 365):
        super().__init__()
        self.conv1 = nn.Conv2d(3, 64, 7, 2, 3, bias=False)
        self.bn1 = nn.BatchNorm2d(64)
        self.relu = nn.ReLU(inplace=True)
        self.maxpool = nn.MaxPool2d(3, 2, 1)
        widths = (64, 128, 256, 512)
        in_ch = 64
        for i, w in enumerate(widths):
            stride = 1 if i == 0 else 2
            setattr(self, f"layer{i + 1}", nn.Sequential(BasicBlock(in_ch, w, stride), BasicBlock(w, w)))
            in_ch = w
        self.avgpool = nn.AdaptiveAvgPool2d(1)
        self.fc = nn.Linear(512, int(n_classes))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        x = self.layer4(self.layer3(self.layer2(self.layer1(x))))
        return self.fc(torch.flatten(self.avgpool(x), 1))


class AlexNet(nn.Module):
    """AlexNet in torchvision's layout; ``widths`` of the five convolutions, their ``groups``,
    and the ``hidden`` width of the two fully connected layers are configurable."""

    arch = "alexnet"

    def __init__(
        self,
        n_classes: int = 365,
        widths: Sequence[int] = (64, 192, 384, 256, 256),
        groups: Sequence[int] = (1, 1, 1, 1, 1),
        hidden: int = 4096,
    ):
        super().__init__()
        w = [int(v) for v in widths]
        g = [int(v) for v in groups]
        if len(w) != 5 or len(g) != 5:
            raise ValueError(f"widths/groups: expected 5 entries each, got {widths} / {groups}")
        self.features = nn.Sequential(
            nn.Conv2d(3, w[0], 11, 4, 2, groups=g[0]),
            nn.ReLU(inplace=True),
            nn.MaxPool2d(3, 2),
            nn.Conv2d(w[0], w[1], 5, padding=2, groups=g[1]),
            nn.ReLU(inplace=True),
            nn.MaxPool2d(3, 2),
            nn.Conv2d(w[1], w[2], 3, padding=1, groups=g[2]),
            nn.ReLU(inplace=True),
            nn.Conv2d(w[2], w[3], 3, padding=1, groups=g[3]),
            nn.ReLU(inplace=True),
            nn.Conv2d(w[3], w[4], 3, padding=1, groups=g[4]),
            nn.ReLU(inplace=True),
            nn.MaxPool2d(3, 2),
        )
        self.avgpool = nn.AdaptiveAvgPool2d((6, 6))
        self.classifier = nn.Sequential(
            nn.Dropout(0.5),
            nn.Linear(w[4] * 36, int(hidden)),
            nn.ReLU(inplace=True),
            nn.Dropout(0.5),
            nn.Linear(int(hidden), int(hidden)),
            nn.ReLU(inplace=True),
            nn.Linear(int(hidden), int(n_classes)),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.avgpool(self.features(x))
        return self.classifier(torch.flatten(x, 1))


_ALEX_CONVS = (0, 3, 6, 8, 10)


def _check_arch(arch: str) -> str:
    if arch not in ARCHS:
        raise ValueError(f"arch: expected one of {ARCHS}, got {arch!r}")
    return arch


def build_scene_cnn(arch: str, n_classes: int = 365, **kwargs) -> nn.Module:
    """A randomly initialised network (``kwargs`` go to :class:`AlexNet`)."""
    _check_arch(arch)
    if isinstance(n_classes, bool) or not isinstance(n_classes, (int, np.integer)) or n_classes < 1:
        raise ValueError(f"n_classes: expected a positive integer, got {n_classes!r}")
    if arch == "resnet18":
        if kwargs:
            raise ValueError(f"resnet18 takes no options, got {sorted(kwargs)}")
        return ResNet18(int(n_classes))
    return AlexNet(int(n_classes), **kwargs)


# --------------------------------------------------------------------------- weights


def read_state_dict(weights_path: str | Path, weights_only: bool = True) -> dict[str, torch.Tensor]:
    """Tensors of a ``.pth`` / ``.pth.tar`` file, ``module.`` prefixes stripped.

    Accepts a bare state dict or a checkpoint dict holding one under ``state_dict``
    (or ``model``). ``weights_only=True`` (default) refuses pickled code; set it to
    ``False`` only for a file you trust that needs it.
    """
    path = Path(weights_path)
    if not path.is_file():
        raise FileNotFoundError(f"weights_path: no file at {path}")
    try:
        obj = torch.load(path, map_location="cpu", weights_only=weights_only)
    except Exception as exc:  # corrupt file, or pickled objects refused by weights_only
        raise ValueError(f"weights_path: cannot read {path} as a torch checkpoint: {exc}") from exc
    if isinstance(obj, nn.Module):
        obj = obj.state_dict()
    if isinstance(obj, Mapping):
        for key in ("state_dict", "model"):
            if key in obj and isinstance(obj[key], Mapping):
                obj = obj[key]
                break
    if not isinstance(obj, Mapping) or not obj:
        raise ValueError(f"weights_path: {path} holds no state dict (got {type(obj).__name__})")
    out: dict[str, torch.Tensor] = {}
    for k, v in obj.items():
        if not isinstance(v, torch.Tensor):
            continue
        name = str(k)
        while name.startswith("module."):
            name = name[len("module.") :]
        out[name] = v
    if not out:
        raise ValueError(f"weights_path: {path} holds no tensors")
    return out


def _alexnet_shape(sd: Mapping[str, torch.Tensor]) -> dict:
    try:
        ws = [sd[f"features.{i}.weight"] for i in _ALEX_CONVS]
        hidden = int(sd["classifier.1.weight"].shape[0])
    except KeyError as exc:
        raise ValueError(f"weights: not an AlexNet state dict (missing key {exc.args[0]!r})") from None
    widths = [int(w.shape[0]) for w in ws]
    in_ch = [3] + widths[:-1]
    groups = []
    for name_i, w, c in zip(_ALEX_CONVS, ws, in_ch):
        if w.ndim != 4 or w.shape[1] == 0 or c % int(w.shape[1]):
            raise ValueError(f"weights: features.{name_i}.weight has shape {tuple(w.shape)}, "
                             f"which does not fit {c} input channels")
        groups.append(c // int(w.shape[1]))
    return {"widths": widths, "groups": groups, "hidden": hidden}


def _n_classes_of(arch: str, sd: Mapping[str, torch.Tensor]) -> int:
    key = "fc.weight" if arch == "resnet18" else "classifier.6.weight"
    if key not in sd:
        raise ValueError(f"weights: no {key!r} in the state dict; is this a {arch} checkpoint?")
    return int(sd[key].shape[0])


def load_scene_cnn(
    arch: str, weights_path: str | Path, n_classes: int | None = None, weights_only: bool = True
) -> nn.Module:
    """A network of ``arch`` with the weights of ``weights_path``, in eval mode on the CPU.

    ``n_classes`` defaults to the output size stored in the file; given, it must match.
    Missing or unexpected keys and shape mismatches raise ``ValueError`` listing them.
    """
    _check_arch(arch)
    sd = read_state_dict(weights_path, weights_only=weights_only)
    stored = _n_classes_of(arch, sd)
    if n_classes is not None and int(n_classes) != stored:
        raise ValueError(f"n_classes: {n_classes} requested but {weights_path} has {stored} outputs")
    kwargs = _alexnet_shape(sd) if arch == "alexnet" else {}
    model = build_scene_cnn(arch, stored, **kwargs)
    own = model.state_dict()
    missing = sorted(set(own) - set(sd))
    unexpected = sorted(set(sd) - set(own))
    bad_shape = [
        f"{k}: file {tuple(sd[k].shape)} vs model {tuple(own[k].shape)}"
        for k in own
        if k in sd and tuple(sd[k].shape) != tuple(own[k].shape)
    ]
    if missing or unexpected or bad_shape:
        parts = []
        if missing:
            parts.append(f"missing keys ({len(missing)}): {missing[:6]}")
        if unexpected:
            parts.append(f"unexpected keys ({len(unexpected)}): {unexpected[:6]}")
        if bad_shape:
            parts.append(f"shape mismatches ({len(bad_shape)}): {bad_shape[:4]}")
        raise ValueError(f"weights: {weights_path} does not fit {arch}: " + "; ".join(parts))
    model.load_state_dict({k: sd[k] for k in own}, strict=True)
    return model.eval()


# --------------------------------------------------------------------------- inference


def _read_image(item) -> np.ndarray:
    if isinstance(item, (str, Path)):
        img = cv2.imread(str(item), cv2.IMREAD_COLOR)
        if img is None:
            raise ValueError(f"images: cannot read an image from {item}")
        return img
    img = np.asarray(item)
    if img.dtype != np.uint8:
        raise ValueError(f"images: expected uint8 BGR arrays, got dtype {img.dtype}")
    if img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    if img.ndim != 3 or img.shape[2] not in (3, 4) or min(img.shape[:2]) < 1:
        raise ValueError(f"images: expected (H, W, 3) BGR arrays, got shape {img.shape}")
    if img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)
    return img


def preprocess(item) -> np.ndarray:
    """One image (BGR uint8 array or path) -> ``(3, 224, 224)`` float32 normalised RGB tensor data."""
    img = _read_image(item)
    h, w = img.shape[:2]
    s = RESIZE / min(h, w)
    nh, nw = max(RESIZE, int(round(h * s))), max(RESIZE, int(round(w * s)))
    img = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_LINEAR)
    top, left = (nh - CROP) // 2, (nw - CROP) // 2
    img = img[top : top + CROP, left : left + CROP, ::-1].astype(np.float32) / 255.0
    img = (img - np.asarray(IMAGENET_MEAN, np.float32)) / np.asarray(IMAGENET_STD, np.float32)
    return np.ascontiguousarray(img.transpose(2, 0, 1))


def classify(model: nn.Module, images, batch_size: int = 16) -> np.ndarray:
    """Softmax outputs ``(n, K)`` float64 of ``model`` for a list of BGR uint8 arrays or paths."""
    if isinstance(images, (str, Path, np.ndarray)):
        images = [images]
    images = list(images)
    if isinstance(batch_size, bool) or not isinstance(batch_size, (int, np.integer)) or batch_size < 1:
        raise ValueError(f"batch_size: expected a positive integer, got {batch_size!r}")
    was_training = model.training
    model.eval()
    try:
        param = next(model.parameters(), None)
        device = param.device if param is not None else torch.device("cpu")
        outs = []
        with torch.no_grad():
            for i in range(0, len(images), int(batch_size)):
                x = torch.from_numpy(np.stack([preprocess(im) for im in images[i : i + batch_size]]))
                logits = model(x.to(device))
                outs.append(torch.softmax(logits.double(), dim=1).cpu().numpy())
    finally:
        model.train(was_training)
    if not outs:
        k = getattr(getattr(model, "fc", None), "out_features", None)
        if k is None:
            k = model.classifier[-1].out_features
        return np.zeros((0, int(k)))
    return np.concatenate(outs, axis=0)
