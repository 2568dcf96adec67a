"""Argument checks shared by the observation modules: grids, class names, class indices, string lists.

Like :mod:`spcomapgan.core.checks` (which these build on), each raises ``ValueError`` with a
message that starts with the argument's name. :func:`plain_containers` turns a config section
(OmegaConf containers, tuples) into plain dicts and lists before the factories read it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from spcomapgan.core.checks import int_array

__all__ = ["class_indices", "class_list", "plain_containers", "square_grid", "str_tuple"]


def square_grid(name: str, a, shape: tuple[int, int] | None = None) -> np.ndarray:
    """``a`` as a square ``(G, G)`` integer array, of ``shape`` when given (the occupancy's)."""
    a = int_array(name, a, 2)
    if a.shape[0] != a.shape[1]:
        raise ValueError(f"{name}: expected a square (G, G) array, got shape {a.shape}")
    if shape is not None and a.shape != shape:
        raise ValueError(f"{name}: shape {a.shape} does not match occupancy shape {shape}")
    return a


def class_list(class_names) -> list[str]:
    """``class_names`` as a non-empty list of unique, non-empty strings."""
    if isinstance(class_names, str) or not isinstance(class_names, Sequence) or not class_names:
        raise ValueError(f"class_names: expected a non-empty list of names, got {class_names!r}")
    names = [str(c) for c in class_names]
    if len(set(names)) != len(names) or not all(names):
        raise ValueError(f"class_names: names must be unique and non-empty, got {names}")
    return names


def class_indices(name: str, classes, n_classes: int) -> np.ndarray:
    """``classes`` as a ``(T,)`` int64 array of class indices in ``[0, n_classes)``."""
    c = np.asarray(classes)
    if c.ndim != 1 or not (np.issubdtype(c.dtype, np.integer) or c.size == 0):
        raise ValueError(f"{name}: expected a 1-D integer array of class indices, got shape {c.shape} dtype {c.dtype}")
    c = c.astype(np.int64)
    if c.size and (c.min() < 0 or c.max() >= n_classes):
        raise ValueError(f"{name}: class indices must lie in [0, {n_classes}), got range [{c.min()}, {c.max()}]")
    return c


def str_tuple(name: str, v) -> tuple[str, ...]:
    """A string or a non-empty list of non-empty strings as a tuple of stripped strings."""
    if isinstance(v, str):
        v = (v,)
    if not isinstance(v, Sequence) or not v or not all(isinstance(s, str) and s.strip() for s in v):
        raise ValueError(f"{name}: expected a non-empty list of non-empty strings, got {v!r}")
    return tuple(s.strip() for s in v)


def plain_containers(v):
    """OmegaConf containers / tuples -> plain dicts and lists (leaves unchanged)."""
    if isinstance(v, Mapping):
        return {str(k): plain_containers(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)) or (isinstance(v, Sequence) and not isinstance(v, str)):
        return [plain_containers(x) for x in v]
    return v
