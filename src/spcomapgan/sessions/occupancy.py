"""The occupancy map of a home: an ``(H, W)`` grid of FREE/OCCUPIED/UNKNOWN pixels placed in the world frame.

:class:`OccupancyMap` is what every reader of a robot's map gives (the ROS map_server files of
:mod:`spcomapgan.ros.mapserver`, a bag's ``/map`` topic) and what :mod:`spcomapgan.sessions.semantic_map`
builds on. Geometry (ROS convention): image row 0 is the *top* of the map; ``origin`` is the world
pose of the lower-left corner of the lower-left pixel, so pixel ``(r, c)`` has its centre at
map-frame ``((c + 0.5) * res, (H - 1 - r + 0.5) * res)``, rotated by ``yaw`` and translated by
``(x, y)`` into the world frame. :class:`MapError` names the file and the field of bad map input;
:func:`check_resolution` and :func:`check_origin` are the checks every reader shares.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

# Sane map geometry. Robot occupancy maps use about 0.01-0.1 m per pixel; below a millimetre a
# margin of 0.3 m around the home is already 300 pixels per side, and the grid frame fitted over the
# map grows with the square of margin / resolution (1e-9 m asked for a 320 PiB array). Above 100 m a
# home is less than a pixel. An origin farther than 1e9 m (the Earth is 1.3e7 m across) is a typo,
# and would overflow the pixel indices of positions near it.
MIN_RESOLUTION_M = 1e-3
MAX_RESOLUTION_M = 100.0
MAX_ORIGIN_M = 1e9
_INDEX_LIMIT = float(2**62)  # pixel indices are clipped to this before the int64 cast


class MapError(ValueError):
    """Bad map input; the message names the file and the field.

    e.g. ``"maps/home.yaml: field 'resolution': expected a number > 0, got -1"``.
    ``field`` is ``None`` for problems with the yaml file as a whole (missing, not YAML,
    not a mapping); the message is then ``"<source>: <reason>"``.
    """

    def __init__(self, source: Any, field: str | None, reason: str):
        self.source = str(source)
        self.field = field
        self.reason = reason
        where = f"{self.source}: field '{field}'" if field else self.source
        super().__init__(f"{where}: {reason}")


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """An occupancy grid with its placement in the world frame.

    ``occupancy`` is an ``(H, W)`` ``int8`` array of FREE/OCCUPIED/UNKNOWN with row 0 the
    top row of the image (stored read-only); ``resolution`` is in metres per pixel;
    ``origin`` is ``(x, y, yaw)`` in metres and radians: the world pose of the lower-left
    pixel's lower-left corner (ROS convention); ``source`` is the yaml path, for messages.
    """

    occupancy: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    source: str = ""

    def __post_init__(self) -> None:
        occ = np.array(self.occupancy, dtype=np.int8, copy=True)
        if occ.ndim != 2 or occ.size == 0:
            raise ValueError(f"occupancy must be a non-empty (H, W) array, got shape {occ.shape}")
        if not np.isin(occ, (FREE, OCCUPIED, UNKNOWN)).all():
            raise ValueError("occupancy holds values other than FREE/OCCUPIED/UNKNOWN")
        occ.setflags(write=False)
        res = float(self.resolution)
        if not (math.isfinite(res) and res > 0):
            raise ValueError(f"resolution must be a finite number > 0, got {self.resolution!r}")
        origin = tuple(float(v) for v in self.origin)
        if len(origin) == 2:
            origin = origin + (0.0,)
        if len(origin) != 3 or not all(math.isfinite(v) for v in origin):
            raise ValueError(f"origin must be 2 or 3 finite numbers, got {self.origin!r}")
        # Frozen dataclass: normalise through object.__setattr__.
        object.__setattr__(self, "occupancy", occ)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "source", str(self.source))

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` in pixels."""
        return self.occupancy.shape  # type: ignore[return-value]

    def world_to_pixel(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """World points ``xy`` ``(N, 2)`` in metres -> ``(rows, cols)``, each ``(N,)`` int64.

        The pixel whose square contains the point (floor); the indices may lie outside the
        image (see :meth:`contains`).
        """
        pts = _points(xy)
        ox, oy, yaw = self.origin
        dx, dy = pts[:, 0] - ox, pts[:, 1] - oy
        # Undo the map's rotation about its origin (rotate by -yaw).
        c, s = math.cos(yaw), math.sin(yaw)
        mx, my = c * dx + s * dy, -s * dx + c * dy
        # clipped before the cast: a far-off point is outside the image either way, and must not wrap around
        cols = np.clip(np.floor(mx / self.resolution), -_INDEX_LIMIT, _INDEX_LIMIT).astype(np.int64)
        # Map-frame y grows upwards while image rows grow downwards.
        rows = (self.shape[0] - 1) - np.clip(np.floor(my / self.resolution), -_INDEX_LIMIT, _INDEX_LIMIT).astype(np.int64)
        return rows, cols

    def pixel_to_world(self, rows, cols) -> np.ndarray:
        """Pixel indices ``rows``, ``cols`` ``(N,)`` -> ``(N, 2)`` world metres of the pixel centres."""
        r = np.asarray(rows, dtype=np.float64).reshape(-1)
        col = np.asarray(cols, dtype=np.float64).reshape(-1)
        if r.shape != col.shape:
            raise ValueError(f"rows and cols differ in length: {r.shape[0]} vs {col.shape[0]}")
        mx = (col + 0.5) * self.resolution
        my = (self.shape[0] - 1 - r + 0.5) * self.resolution
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        return np.stack([ox + c * mx - s * my, oy + s * mx + c * my], axis=1)

    def contains(self, xy) -> np.ndarray:
        """``(N,)`` bool: whether each world point ``xy`` ``(N, 2)`` (metres) falls inside the image."""
        rows, cols = self.world_to_pixel(xy)
        h, w = self.shape
        return (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` in world metres.

        The map's extent for ``yaw == 0``; otherwise the axis-aligned box around the
        rotated map rectangle.
        """
        h, w = self.shape
        ox, oy, yaw = self.origin
        mx = np.array([0.0, w, w, 0.0]) * self.resolution
        my = np.array([0.0, 0.0, h, h]) * self.resolution
        c, s = math.cos(yaw), math.sin(yaw)
        x = ox + c * mx - s * my
        y = oy + s * mx + c * my
        return float(x.min()), float(x.max()), float(y.min()), float(y.max())


def clear_small_obstacles(occupancy: np.ndarray, resolution: float, max_area_m2: float) -> np.ndarray:
    """``(H, W)`` int8 copy of ``occupancy`` with every occupied blob (8-connected pixels) of less
    than ``max_area_m2`` square metres made FREE; ``resolution`` in metres per pixel.

    A robot's map holds furniture and scan specks that no floor plan has; the generator learned
    rooms from plans, so the grid it completes is given the walls without them
    (``session.clear_obstacles_m2``, docs/method.md#taught-homes). Thin walls broken into short
    pieces are blobs too: a threshold above a wall piece's area removes walls.
    """
    occ = np.array(occupancy, dtype=np.int8, copy=True)
    area = float(max_area_m2)
    if not (math.isfinite(area) and area >= 0):
        raise ValueError(f"max_area_m2: expected a number >= 0, got {max_area_m2!r}")
    if area == 0:
        return occ
    blobs, n = ndimage.label(occ == OCCUPIED, structure=np.ones((3, 3), dtype=bool))
    small = np.bincount(blobs.ravel(), minlength=n + 1) * float(resolution) ** 2 < area
    small[0] = False
    occ[small[blobs]] = FREE
    return occ


def _points(xy) -> np.ndarray:
    pts = np.asarray(xy, dtype=np.float64)
    if pts.ndim == 1 and pts.shape[0] == 2:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"expected points of shape (N, 2), got {pts.shape}")
    return pts


# --------------------------------------------------------------------------- validation


def _is_number(value: Any) -> bool:
    # YAML booleans load as bool, a subclass of int: they are not numbers here.
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


# a decimal number as ROS's yaml-cpp reads it with as<double>() (PyYAML reads 1e-9, without a dot, as a string)
_NUMBER_TEXT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def _as_number(value: Any) -> float | None:
    """``value`` as a float: a YAML number, or a string holding a decimal number (``"1e-9"``); else None."""
    if isinstance(value, str):
        text = value.strip()
        return float(text) if _NUMBER_TEXT.fullmatch(text) else None
    if not _is_number(value):
        return None
    try:
        return float(value)
    except OverflowError:  # an integer too large for a float
        return math.inf if value > 0 else -math.inf


def check_resolution(source, value) -> float:
    res = _as_number(value)
    if res is None or not math.isfinite(res) or res <= 0:
        raise MapError(source, "resolution", f"expected a finite number > 0 (metres per pixel), got {value!r}")
    if not MIN_RESOLUTION_M <= res <= MAX_RESOLUTION_M:
        raise MapError(source, "resolution",
                       f"{res:g} m per pixel is out of range: expected {MIN_RESOLUTION_M:g} to {MAX_RESOLUTION_M:g} "
                       "m per pixel (robot maps use about 0.01 to 0.1)")
    return res


def check_origin(source, value) -> tuple[float, float, float]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    out = [_as_number(v) for v in value] if isinstance(value, (list, tuple)) else []
    ok = len(out) in (2, 3) and all(v is not None and math.isfinite(v) for v in out)
    if not ok:
        raise MapError(source, "origin", f"expected [x, y] or [x, y, yaw] of finite numbers, got {value!r}")
    if max(abs(out[0]), abs(out[1])) > MAX_ORIGIN_M:
        raise MapError(source, "origin", f"x, y must lie within {MAX_ORIGIN_M:g} m of the map frame's origin, "
                                         f"got {value!r}")
    # map_server's yaw defaults to 0 when only [x, y] is given.
    return (out[0], out[1], out[2] if len(out) == 3 else 0.0)


