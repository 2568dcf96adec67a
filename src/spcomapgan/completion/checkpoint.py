"""Weights-only generator checkpoints, byte-identical for the same weights and metadata.

File format: ``torch.save`` (zip) of ``{"state_dict": {name: tensor}, "meta": {...}}``
with only tensors, plain containers, strings, numbers, booleans and ``None``, so that
``torch.load(weights_only=True)`` reads it without executing code.

Determinism: ``torch.save`` names the zip's top folder after the *file name* it
writes to, so the archive is first serialised into an in-memory buffer (fixed
folder name ``archive``), then written atomically (temporary sibling +
``os.replace``, see :mod:`spcomapgan.core.io`). Tensors are copied to contiguous CPU
storage and metadata keys are sorted, so the same training gives the same bytes
in any folder and under any file name.

``meta`` always holds: ``format``, ``format_version``, ``class_names``,
``n_classes``, ``grid_size``, ``in_channels`` and ``generator`` (the
:class:`~spcomapgan.completion.networks.UNetGenerator` constructor arguments), plus whatever
the caller adds (``mode``, training settings, ...).
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from spcomapgan.completion.networks import UNetGenerator, check_condition
from spcomapgan.core.io import write_bytes

__all__ = ["FORMAT", "FORMAT_VERSION", "save_checkpoint", "load_generator", "checkpoint_bytes", "check_condition"]

FORMAT = "spcomapgan.generator"
FORMAT_VERSION = 1


def _plain(value: Any, where: str) -> Any:
    """Convert metadata to weights_only-loadable builtins (sorted dict keys); reject anything else."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, Mapping):
        out = {}
        for k in sorted(value, key=str):
            if not isinstance(k, str):
                raise TypeError(f"checkpoint meta{where}: keys must be strings, got {k!r}")
            out[k] = _plain(value[k], f"{where}[{k!r}]")
        return out
    if isinstance(value, (list, tuple)):
        items = [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if isinstance(value, tuple) else items
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), where)
    if isinstance(value, os.PathLike):
        raise TypeError(f"checkpoint meta{where}: paths are not stored (they would make the file folder-dependent)")
    raise TypeError(f"checkpoint meta{where}: unsupported type {type(value).__name__}")


def _build_meta(generator: UNetGenerator, meta: Mapping[str, Any]) -> dict[str, Any]:
    if not isinstance(generator, UNetGenerator):
        raise TypeError(f"generator must be a UNetGenerator, got {type(generator).__name__}")
    meta = dict(meta or {})
    names = meta.get("class_names")
    if names is None or isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise ValueError("checkpoint meta needs 'class_names': the list of class names (strings)")
    names = list(names)
    if len(names) != generator.n_classes:
        raise ValueError(f"meta has {len(names)} class names but the generator has {generator.n_classes} classes")
    for key, value in (("grid_size", generator.grid_size), ("n_classes", generator.n_classes),
                       ("in_channels", generator.in_channels)):
        if key in meta and int(meta[key]) != value:
            raise ValueError(f"meta[{key!r}] = {meta[key]} contradicts the generator ({value})")
    meta.update(
        format=FORMAT,
        format_version=FORMAT_VERSION,
        class_names=names,
        n_classes=generator.n_classes,
        grid_size=generator.grid_size,
        in_channels=generator.in_channels,
        generator=dict(generator.config),
    )
    return _plain(meta, "")


def checkpoint_bytes(generator: UNetGenerator, meta: Mapping[str, Any]) -> bytes:
    """The exact bytes :func:`save_checkpoint` writes."""
    full_meta = _build_meta(generator, meta)
    state = {k: v.detach().to("cpu").contiguous().clone() for k, v in generator.state_dict().items()}
    buf = io.BytesIO()
    torch.save({"state_dict": state, "meta": full_meta}, buf)
    return buf.getvalue()


def save_checkpoint(path: str | os.PathLike, generator: UNetGenerator, meta: Mapping[str, Any]) -> Path:
    """Write the generator's weights and ``meta`` (must hold ``class_names``) atomically to ``path``."""
    path = Path(path)
    write_bytes(path, checkpoint_bytes(generator, meta))
    return path


def _fmt_classes(names: Sequence[str]) -> str:
    return "[" + ", ".join(names) + "]"


def load_generator(
    path: str | os.PathLike,
    expected_grid_size: int | None = None,
    expected_classes: Sequence[str] | int | None = None,
    map_location: str | torch.device = "cpu",
) -> tuple[UNetGenerator, dict[str, Any]]:
    """Load a generator written by :func:`save_checkpoint`; returns ``(generator in eval mode, meta)``.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` when the file is
    not such a checkpoint, when it was trained for another grid size than
    ``expected_grid_size``, or for another class vocabulary than ``expected_classes``
    (a list of names, compared in order, or just the number of classes).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"generator checkpoint not found: {path} (train the model first)")
    try:
        blob = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:  # noqa: BLE001 - re-raised with the file named
        raise ValueError(f"{path} is not a readable weights-only torch checkpoint: {exc}") from exc
    if not isinstance(blob, dict) or "meta" not in blob or "state_dict" not in blob:
        raise ValueError(f"{path} is not a spcomapgan generator checkpoint (no 'state_dict'/'meta')")
    meta = blob["meta"]
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ValueError(f"{path} is not a spcomapgan generator checkpoint (format {meta.get('format')!r})")
    if int(meta.get("format_version", -1)) > FORMAT_VERSION:
        raise ValueError(
            f"{path} has checkpoint format version {meta['format_version']}; this code reads <= {FORMAT_VERSION}"
        )
    grid = int(meta["grid_size"])
    if expected_grid_size is not None and int(expected_grid_size) != grid:
        raise ValueError(
            f"{path} was trained on {grid}x{grid} grids, but {expected_grid_size}x{expected_grid_size} grids "
            "were asked for; rasterise at the checkpoint's grid size or retrain"
        )
    names = list(meta["class_names"])
    if expected_classes is not None:
        if isinstance(expected_classes, (int, np.integer)):
            if int(expected_classes) != len(names):
                raise ValueError(
                    f"{path} was trained for {len(names)} classes {_fmt_classes(names)}, "
                    f"but {int(expected_classes)} classes were asked for"
                )
        else:
            expected = list(expected_classes)
            if expected != names:
                only_ckpt = [n for n in names if n not in expected]
                only_exp = [n for n in expected if n not in names]
                detail = (
                    f"only in checkpoint: {only_ckpt}, only expected: {only_exp}"
                    if only_ckpt or only_exp
                    else "same names in another order"
                )
                raise ValueError(
                    f"{path} was trained for the class vocabulary {_fmt_classes(names)}, "
                    f"not {_fmt_classes(expected)} ({detail})"
                )
    generator = UNetGenerator(**meta["generator"])
    try:
        generator.load_state_dict(blob["state_dict"], strict=True)
    except RuntimeError as exc:
        raise ValueError(f"{path}: weights do not fit the generator described in its metadata: {exc}") from exc
    generator.to(map_location)
    generator.eval()
    return generator, meta
