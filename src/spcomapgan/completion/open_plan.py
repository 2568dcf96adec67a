"""Open-plan maps: interior walls removed, for the open-plan training prior (docs/method.md#open-plan-prior).

Recorded homes are often open-plan (a living-dining-kitchen without walls, an entrance open to
the corridor) while every training plan is fully walled, so a generator trained only on walled
plans has never had to place a room boundary without a wall. :func:`open_interior_walls`
removes the walls between rooms of one *zone* (``zones``: groups of class indices), or every
wall between two rooms; the training data set applies it to a fraction of its maps
(``p_open``, ``p_open_all``: :class:`~spcomapgan.completion.datamodule.TrainConditionDataset`).

A wall cell is *interior* when the free, labelled cells of its 4-neighbourhood belong to at
least two room instances and no cell of its 8-neighbourhood is unknown (outside); it is opened
(made ``FREE``) when it is interior and, in zone mode, the lowest and the highest of those
rooms' classes lie in one zone. An opened cell takes the
class and room of its lowest-numbered neighbouring room, so the room map keeps a boundary
where the wall was. Walls two cells thick are opened by a second pass (``passes``). Outer walls
(one room on their inside, unknown space beyond) are never opened.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

__all__ = ["DEFAULT_ZONES", "open_interior_walls", "zone_of_class"]

DEFAULT_ZONES = (("living_room", "kitchen", "dining_room"), ("entrance", "corridor"))
"""Classes that real homes often join without walls: living-dining-kitchen, entrance-corridor."""

_NEIGHBOURS4 = [(-1, 0), (1, 0), (0, -1), (0, 1)]
_NEIGHBOURS8 = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def zone_of_class(class_names: Sequence[str], zones: Sequence[Sequence[str]] | None = None) -> np.ndarray:
    """``(L,)`` int: the zone index of each class (``-1``: in no zone); ``zones`` default
    :data:`DEFAULT_ZONES`; names of a zone that are not classes are ignored."""
    out = np.full(len(class_names), -1, dtype=np.int64)
    index = {str(c): i for i, c in enumerate(class_names)}
    for z, group in enumerate(DEFAULT_ZONES if zones is None else zones):
        if isinstance(group, str):
            raise ValueError(f"zones[{z}]: expected a list of class names, got the string {group!r}")
        for name in group:
            if name in index:
                if out[index[name]] >= 0:
                    raise ValueError(f"zones: class '{name}' is in two zones")
                out[index[name]] = z
    return out


def _shifted(a: np.ndarray, dr: int, dc: int, fill) -> np.ndarray:
    """``out[r, c] = a[r + dr, c + dc]`` (``fill`` beyond the edge)."""
    H, W = a.shape
    return np.pad(a, 1, constant_values=fill)[1 + dr:1 + dr + H, 1 + dc:1 + dc + W]


def open_interior_walls(occupancy: np.ndarray, labels: np.ndarray, rooms: np.ndarray,
                        zone: np.ndarray | Mapping | None = None, passes: int = 2) -> tuple[np.ndarray, ...]:
    """``(occupancy, labels, rooms)`` with interior walls opened (module docstring).

    ``occupancy``, ``labels`` (class per cell, ``-1`` none), ``rooms`` (room instance per cell,
    ``-1`` none): ``(G, G)`` integer grids. ``zone``: ``(L,)`` zone of each class
    (:func:`zone_of_class`) to open only walls inside a zone; ``None`` opens every interior
    wall. Returns new arrays; the inputs are not changed.
    """
    occ, lab, rm = (np.array(a, copy=True) for a in (occupancy, labels, rooms))
    big = np.iinfo(np.int64).max
    for _ in range(int(passes)):
        room_ok = (occ == FREE) & (rm >= 0) & (lab >= 0)
        r64 = np.where(room_ok, rm, -1).astype(np.int64)
        lo = np.full(occ.shape, big, dtype=np.int64)
        hi = np.full(occ.shape, -1, dtype=np.int64)
        lo_cls = np.full(occ.shape, -1, dtype=np.int64)
        hi_cls = np.full(occ.shape, -1, dtype=np.int64)
        for dr, dc in _NEIGHBOURS4:
            nr = _shifted(r64, dr, dc, -1)
            nl = _shifted(np.where(room_ok, lab, -1).astype(np.int64), dr, dc, -1)
            has = nr >= 0
            take_lo = has & (nr < lo)
            lo = np.where(take_lo, nr, lo)
            lo_cls = np.where(take_lo, nl, lo_cls)
            take_hi = has & (nr > hi)
            hi = np.where(take_hi, nr, hi)
            hi_cls = np.where(take_hi, nl, hi_cls)
        outside = np.zeros(occ.shape, dtype=bool)
        for dr, dc in _NEIGHBOURS8:
            outside |= _shifted(occ == UNKNOWN, dr, dc, True)
        interior = (occ == OCCUPIED) & (hi >= 0) & (lo < hi) & ~outside
        if zone is not None:
            z = np.asarray(zone, dtype=np.int64)
            zl = np.where(lo_cls >= 0, z[np.maximum(lo_cls, 0)], -1)
            zh = np.where(hi_cls >= 0, z[np.maximum(hi_cls, 0)], -1)
            interior &= (zl >= 0) & (zl == zh)
        if not interior.any():
            break
        occ[interior] = FREE
        lab[interior] = lo_cls[interior]
        rm[interior] = lo[interior]
    return occ, lab, rm
