"""Reading a generator checkpoint without torch, for ``map-session``'s start-up.

A checkpoint (:mod:`spcomapgan.completion.checkpoint`) is a ``torch.save`` zip: ``<top>/data.pkl``
pickles ``{"state_dict": {name: tensor}, "meta": {...}}``, and each tensor's bytes are the
file ``<top>/data/<key>`` (raw, little-endian). :func:`read_checkpoint` unpickles it with a
closed list of globals -- ``torch._utils._rebuild_tensor_v2``, the ``torch.*Storage`` types of
plain numeric dtypes and ``collections.OrderedDict`` -- and builds each tensor as a numpy array
from its storage, offset, size and strides. Nothing else is loaded (no code from the file runs).

:func:`load_numpy_generator` then checks the metadata and the weights as
:func:`~spcomapgan.completion.checkpoint.load_generator` does and returns a
:class:`~spcomapgan.completion.numpy_unet.NumpyUNet`. A file it does not accept -- missing, not a
zip, another pickle, a format version or dtype it does not know, metadata or weights
``load_generator`` would refuse -- raises :class:`NotReadable`, and the caller falls back to
``load_generator`` (torch), which reads what it can and otherwise names the problem in its own
words, so every error a user sees stays the one it was.
"""

from __future__ import annotations

import collections
import pickle
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from spcomapgan.completion.numpy_unet import NumpyUNet

__all__ = ["FORMAT", "FORMAT_VERSION", "NotReadable", "load_numpy_generator", "load_session_generator", "read_checkpoint"]

FORMAT = "spcomapgan.generator"  # completion.checkpoint.FORMAT (tests/test_numpy_unet.py checks)
FORMAT_VERSION = 1  # completion.checkpoint.FORMAT_VERSION, the newest this reader knows

_STORAGE_DTYPES = {
    "FloatStorage": "<f4", "DoubleStorage": "<f8", "HalfStorage": "<f2", "LongStorage": "<i8", "IntStorage": "<i4",
    "ShortStorage": "<i2", "CharStorage": "i1", "ByteStorage": "u1", "BoolStorage": "?",
}


class NotReadable(Exception):
    """The file is not a checkpoint this reader accepts; ``load_generator`` (torch) says why, or reads it."""


class _StorageType:
    """What ``torch.<Name>Storage`` unpickles to here: only the dtype of the storage's bytes."""

    def __init__(self, dtype: str) -> None:
        self.dtype = np.dtype(dtype)


def _rebuild_tensor(storage: np.ndarray, offset: int, size, stride, requires_grad=False, hooks=None, metadata=None):
    """``torch._utils._rebuild_tensor_v2`` in numpy: the ``size``/``stride`` view of ``storage``
    from element ``offset``, copied (``ValueError`` if it would reach beyond the storage)."""
    size, stride = tuple(int(s) for s in size), tuple(int(s) for s in stride)
    if not isinstance(storage, np.ndarray) or len(size) != len(stride) or min(size + stride + (offset,), default=0) < 0:
        raise ValueError("a tensor with a bad storage, size or stride")
    if 0 in size:
        return np.zeros(size, storage.dtype)
    last = offset + sum((n - 1) * s for n, s in zip(size, stride))
    if last >= storage.size:
        raise ValueError("a tensor that reaches beyond its storage")
    view = np.lib.stride_tricks.as_strided(storage[offset:], size, tuple(s * storage.itemsize for s in stride),
                                           writeable=False)
    return np.array(view)


class _Unpickler(pickle.Unpickler):
    """``data.pkl`` with tensors as numpy arrays; any global outside the closed list is refused."""

    def __init__(self, file, archive: zipfile.ZipFile, top: str) -> None:
        super().__init__(file)
        self._archive, self._top = archive, top

    def find_class(self, module: str, name: str):
        if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
            return _rebuild_tensor
        if module == "torch" and name in _STORAGE_DTYPES:
            return _StorageType(_STORAGE_DTYPES[name])
        if (module, name) == ("collections", "OrderedDict"):
            return collections.OrderedDict
        raise NotReadable(f"the pickle refers to {module}.{name}")

    def persistent_load(self, pid):
        if not (isinstance(pid, tuple) and len(pid) == 5 and pid[0] == "storage" and isinstance(pid[1], _StorageType)):
            raise NotReadable(f"an unknown persistent id {pid!r:.80}")
        _, storage_type, key, _location, numel = pid
        data = self._archive.read(f"{self._top}/data/{key}")
        storage = np.frombuffer(data, dtype=storage_type.dtype)
        if storage.size != int(numel):
            raise NotReadable(f"storage {key}: {storage.size} elements, {numel} expected")
        return storage


def read_checkpoint(path: str | Path) -> Any:
    """The unpickled content of a ``torch.save`` zip at ``path``, tensors as numpy arrays (module
    docstring); :class:`NotReadable` for anything else."""
    path = Path(path)
    if not path.is_file():
        raise NotReadable(f"{path}: not a file")
    try:
        with zipfile.ZipFile(path) as archive:
            pickles = [n for n in archive.namelist() if n.endswith("/data.pkl") and n.count("/") == 1]
            if len(pickles) != 1:
                raise NotReadable(f"{path}: not one <top>/data.pkl in the zip")
            top = pickles[0].split("/")[0]
            if f"{top}/byteorder" in archive.namelist() and archive.read(f"{top}/byteorder") != b"little":
                raise NotReadable(f"{path}: tensors not stored little-endian")
            with archive.open(pickles[0]) as f:
                return _Unpickler(f, archive, top).load()
    except NotReadable:
        raise
    except Exception as exc:  # noqa: BLE001 - a damaged or foreign file: torch's loader names the problem
        raise NotReadable(f"{path}: {type(exc).__name__}: {exc}") from None


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def checked_meta(meta: Any) -> dict[str, Any]:
    """``meta`` if ``load_generator`` accepts it (format, version, grid size, class names, the
    generator's settings consistent with them), else :class:`NotReadable`."""
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise NotReadable("not a spcomapgan generator checkpoint")
    version, grid, names = meta.get("format_version"), meta.get("grid_size"), meta.get("class_names")
    if not _is_int(version) or version > FORMAT_VERSION or not _is_int(grid) or grid < 2:
        raise NotReadable("format_version or grid_size")
    if not (isinstance(names, (list, tuple)) and names and all(isinstance(n, str) for n in names)):
        raise NotReadable("class_names")
    if "n_classes" in meta and meta["n_classes"] != len(names):
        raise NotReadable("n_classes")
    config = meta.get("generator")
    if not isinstance(config, dict):
        raise NotReadable("generator settings")
    for key in ("grid_size", "n_classes", "in_channels"):
        if key in meta and key in config and config[key] != meta[key]:
            raise NotReadable(f"generator settings: {key}")
    return meta


def load_numpy_generator(path: str | Path) -> tuple[NumpyUNet, dict[str, Any]]:
    """``(NumpyUNet, meta)`` of the checkpoint at ``path``: what
    :func:`~spcomapgan.completion.checkpoint.load_generator` returns, with the network in numpy;
    :class:`NotReadable` where that function would fail, or for a file this reader cannot read."""
    blob = read_checkpoint(path)
    if not isinstance(blob, dict) or "meta" not in blob or not isinstance(blob.get("state_dict"), Mapping):
        raise NotReadable(f"{path}: not the 'state_dict' and 'meta' of a generator checkpoint")
    meta = checked_meta(blob["meta"])
    state = blob["state_dict"]
    if not all(isinstance(v, np.ndarray) for v in state.values()):
        raise NotReadable(f"{path}: 'state_dict' holds more than tensors")
    try:
        generator = NumpyUNet.from_state_dict(meta["generator"], state)
    except ValueError as exc:
        raise NotReadable(f"{path}: {exc}") from None
    return generator, meta


def load_session_generator(path: str | Path, torch_threads: int = 1) -> tuple[Any, dict[str, Any]]:
    """``(generator, meta)`` for ``map-session``: a :class:`NumpyUNet` when :func:`load_numpy_generator`
    reads ``path``, else :func:`~spcomapgan.completion.checkpoint.load_generator`'s torch module in an
    :class:`~spcomapgan.completion.networks.ArrayGenerator` (on
    ``torch_threads`` threads), which reads what this reader does not and raises the one-line
    ``FileNotFoundError`` / ``ValueError`` for a file that is no checkpoint."""
    try:
        return load_numpy_generator(path)
    except NotReadable:
        import torch  # lazy: only for a checkpoint the numpy reader does not accept

        from spcomapgan.completion.checkpoint import load_generator  # lazy: torch
        from spcomapgan.completion.networks import ArrayGenerator  # lazy: torch

        generator, meta = load_generator(path)
        torch.set_num_threads(int(torch_threads))
        return ArrayGenerator(generator), meta
