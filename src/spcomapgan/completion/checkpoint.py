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

import inspect
import io
import os
import pickle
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


_ZIP_MAGIC = b"PK\x03\x04"


def _read_blob(path: Path, map_location) -> Any:
    """``torch.load(weights_only=True)`` of ``path``; a ``ValueError`` that says in our words what is wrong."""
    size = path.stat().st_size
    if size == 0:
        raise ValueError(f"{path}: empty file (0 bytes), not a generator checkpoint (an interrupted copy or download?)")
    with open(path, "rb") as f:
        head = f.read(4)
    try:
        return torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as exc:
        torch_file = head == _ZIP_MAGIC or head[:1] == b"\x80"  # torch.save's zip, or a pickle (legacy torch format)
        if torch_file and ("weights only" in str(exc).lower() or "weights_only" in str(exc)):
            # torch's advice (weights_only=False) would run the file's code: not ours to give
            raise ValueError(f"{path}: not a generator checkpoint: it holds pickled Python objects besides tensors "
                             "and plain data, which are not loaded (loading them could run code); a checkpoint "
                             "written by spcomapgan's training holds only weights and metadata") from None
    except Exception:  # noqa: BLE001 - torch's many ways to fail on a bad file, told in our words
        pass
    reason = ("a truncated or corrupt zip archive (an interrupted copy or download?)" if head == _ZIP_MAGIC
              else f"not a torch.save archive (a zip file), its first bytes are {head!r}")
    raise ValueError(f"{path}: not a generator checkpoint: {reason}")


def _meta_field(path: Path, meta: Mapping[str, Any], key: str, check, expected: str) -> Any:
    """``meta[key]`` if ``check`` accepts it, else a ``ValueError`` naming the file and the field."""
    if key not in meta:
        raise ValueError(f"{path}: checkpoint metadata has no '{key}' ({expected}): a damaged or hand-made file?")
    value = meta[key]
    if not check(value):
        raise ValueError(f"{path}: checkpoint metadata '{key}': expected {expected}, got {value!r}")
    return value


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _generator_from_meta(path: Path, meta: Mapping[str, Any]) -> UNetGenerator:
    """The :class:`UNetGenerator` that ``meta['generator']`` describes (unknown or bad settings named)."""
    config = _meta_field(path, meta, "generator", lambda v: isinstance(v, dict),
                         "a mapping of UNetGenerator settings")
    params = inspect.signature(UNetGenerator.__init__).parameters
    known = [n for n in params if n != "self"]
    unknown = sorted(str(k) for k in config if k not in known)
    if unknown:
        raise ValueError(f"{path}: checkpoint metadata 'generator' has unknown setting(s) {unknown} (known: "
                         f"{', '.join(known)}); written by another version of spcomapgan?")
    missing = [n for n in known if params[n].default is inspect.Parameter.empty and n not in config]
    if missing:
        raise ValueError(f"{path}: checkpoint metadata 'generator' lacks the setting(s) {missing}")
    for key in ("grid_size", "n_classes", "in_channels"):
        if key in meta and config[key] != meta[key]:
            raise ValueError(f"{path}: checkpoint metadata 'generator' says {key} {config[key]!r}, but "
                             f"'{key}' says {meta[key]!r}")
    try:
        return UNetGenerator(**config)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: checkpoint metadata 'generator': {exc}") from None


def _check_state_dict(path: Path, state: Any, generator: UNetGenerator) -> None:
    """The weights of ``state`` fit ``generator`` exactly: names and shapes (one line if not)."""
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise ValueError(f"{path}: 'state_dict' is not a mapping of parameter names to tensors")
    want = generator.state_dict()
    missing = [k for k in want if k not in state]
    extra = [k for k in state if k not in want]
    wrong = [k for k in want if k in state and tuple(state[k].shape) != tuple(want[k].shape)]

    def few(names):
        return ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")

    problems = ([f"{len(missing)} missing ({few(missing)})"] if missing else []) + (
        [f"{len(extra)} unexpected ({few(extra)})"] if extra else []) + (
        [f"{len(wrong)} of another shape ({few(wrong)})"] if wrong else [])
    if problems:
        raise ValueError(f"{path}: the weights do not fit the generator its metadata describes: weights "
                         + "; ".join(problems))


def load_generator(
    path: str | os.PathLike,
    expected_grid_size: int | None = None,
    expected_classes: Sequence[str] | int | None = None,
    map_location: str | torch.device = "cpu",
) -> tuple[UNetGenerator, dict[str, Any]]:
    """Load a generator written by :func:`save_checkpoint`; returns ``(generator in eval mode, meta)``.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` (one line, naming the
    file and the field) when the file is not such a checkpoint (empty, not a torch archive,
    truncated, holding pickled objects, metadata missing a field or with unknown generator
    settings, weights that do not fit), when it was trained for another grid size than
    ``expected_grid_size``, or for another class vocabulary than ``expected_classes`` (a list
    of names, compared in order, or just the number of classes).
    """
    path = Path(path)
    if not path.is_file():
        if path.is_dir():
            raise ValueError(f"{path}: a folder, not a generator checkpoint file (data/models/<m>/generator.pt)")
        raise FileNotFoundError(f"generator checkpoint not found: {path} (train the model first)")
    blob = _read_blob(path, map_location)
    if not isinstance(blob, dict) or "meta" not in blob or "state_dict" not in blob:
        what = f"a {type(blob).__name__}" if not isinstance(blob, dict) else f"the keys {sorted(map(str, blob))[:5]}"
        raise ValueError(f"{path}: not a spcomapgan generator checkpoint: it holds {what}, not the 'state_dict' and "
                         "'meta' of one (a bare state_dict or another program's checkpoint?)")
    meta = blob["meta"]
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        fmt = meta.get("format") if isinstance(meta, dict) else None
        raise ValueError(f"{path} is not a spcomapgan generator checkpoint (format {fmt!r}, expected {FORMAT!r})")
    version = _meta_field(path, meta, "format_version", _is_int, "an integer")
    if version > FORMAT_VERSION:
        raise ValueError(f"{path} has checkpoint format version {version}; this code reads <= {FORMAT_VERSION}")
    grid = _meta_field(path, meta, "grid_size", lambda v: _is_int(v) and v >= 2, "an integer >= 2")
    names = list(_meta_field(path, meta, "class_names",
                             lambda v: isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(n, str) for n in v),
                             "a non-empty list of class names"))
    if "n_classes" in meta and meta["n_classes"] != len(names):
        raise ValueError(f"{path}: checkpoint metadata 'n_classes' is {meta['n_classes']!r} but 'class_names' "
                         f"lists {len(names)}")
    if expected_grid_size is not None and int(expected_grid_size) != grid:
        raise ValueError(
            f"{path} was trained on {grid}x{grid} grids, but {expected_grid_size}x{expected_grid_size} grids "
            "were asked for; rasterise at the checkpoint's grid size or retrain"
        )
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
    generator = _generator_from_meta(path, meta)
    _check_state_dict(path, blob["state_dict"], generator)
    try:
        generator.load_state_dict(blob["state_dict"], strict=True)
    except RuntimeError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{path}: weights do not fit the generator described in its metadata: {first}") from None
    generator.to(map_location)
    generator.eval()
    return generator, meta
