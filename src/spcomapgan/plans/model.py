"""The one floor-plan model that every source (procedural, HouseExpo, HOME'S) produces.

Coordinates are 2-D points ``(x, y)`` in the plan's own units: metres for the
procedural and HouseExpo sources, image pixels for HOME'S (R2V), whose
``metres_per_unit`` is estimated from door widths. ``y`` grows downwards as in
image coordinates; nothing in the pipeline depends on handedness.

A file source names each plan by its path below the source root (:func:`plan_id_from_path`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


class PlanError(ValueError):
    """A plan that cannot be used. ``source`` names the file and ``field`` the bad entry."""

    def __init__(self, source: str, field: str, reason: str):
        self.source = str(source)
        self.field = str(field)
        self.reason = str(reason)
        super().__init__(f"{self.source}: field '{self.field}': {self.reason}")


@dataclass
class Room:
    """One room: a category name (already mapped to the class vocabulary) and its extent.

    Exactly one of ``polygon`` (``(V, 2)`` float, V >= 3, the room's outline) or
    ``seed`` (``(2,)`` float, a point somewhere inside the room, whose wall-enclosed
    region is the room) is set.
    """

    category: str
    polygon: np.ndarray | None = None
    seed: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"category": self.category}
        if self.polygon is not None:
            d["polygon"] = np.round(self.polygon, 4).tolist()
        if self.seed is not None:
            d["seed"] = np.round(self.seed, 4).tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Room":
        poly = d.get("polygon")
        seed = d.get("seed")
        return cls(
            category=d["category"],
            polygon=None if poly is None else np.asarray(poly, dtype=np.float64),
            seed=None if seed is None else np.asarray(seed, dtype=np.float64),
        )


@dataclass
class Plan:
    """One home.

    Attributes:
        plan_id: stable identifier (file path below the source root, or generator index).
        source: file (or generator) the plan came from, for error messages.
        outline: ``(V, 2)`` polygon of the home's interior (free space plus interior
            walls), or ``None`` when the interior is the region enclosed by ``walls``.
        walls: ``(W, 2, 2)`` wall segments ``[[x1, y1], [x2, y2]]``.
        doors: ``(D, 2, 2)`` door segments lying on walls; open in the occupancy grid,
            closed when rooms are partitioned.
        rooms: the labelled rooms.
        wall_thickness: wall width in plan units (drawn at least one cell wide).
        outline_is_wall: draw the outline's boundary as a wall (HouseExpo contours).
        metres_per_unit: size of one plan unit in metres.
    """

    plan_id: str
    source: str
    outline: np.ndarray | None
    walls: np.ndarray
    doors: np.ndarray
    rooms: list[Room] = field(default_factory=list)
    wall_thickness: float = 0.0
    outline_is_wall: bool = False
    metres_per_unit: float = 1.0

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of everything that is drawn."""
        pts = [self.walls.reshape(-1, 2), self.doors.reshape(-1, 2)]
        if self.outline is not None:
            pts.append(self.outline)
        pts = [p for p in pts if len(p)]
        if not pts:
            raise PlanError(self.source, "walls", "plan has no outline and no walls")
        allp = np.concatenate(pts)
        return (float(allp[:, 0].min()), float(allp[:, 1].min()),
                float(allp[:, 0].max()), float(allp[:, 1].max()))

    def validate(self, classes: list[str] | None = None) -> "Plan":
        """Raise :class:`PlanError` naming the field when the plan is unusable."""
        def finite(name: str, arr: np.ndarray) -> None:
            if arr.size and not np.all(np.isfinite(arr)):
                raise PlanError(self.source, name, "NaN or infinite coordinate")

        if self.outline is not None:
            finite("outline", self.outline)
            if self.outline.ndim != 2 or self.outline.shape[1] != 2 or len(self.outline) < 3:
                raise PlanError(self.source, "outline", "polygon needs at least 3 vertices")
            if abs(polygon_area(self.outline)) <= 0:
                raise PlanError(self.source, "outline", "polygon has zero area")
        for name, arr in (("walls", self.walls), ("doors", self.doors)):
            finite(name, arr)
            if arr.size and (arr.ndim != 3 or arr.shape[1:] != (2, 2)):
                raise PlanError(self.source, name, f"expected segments of shape (n, 2, 2), got {arr.shape}")
        if self.outline is None and len(self.walls) == 0:
            raise PlanError(self.source, "walls", "plan has no outline and no walls")
        if not (math.isfinite(self.metres_per_unit) and self.metres_per_unit > 0):
            raise PlanError(self.source, "metres_per_unit", f"must be positive, got {self.metres_per_unit}")
        if not self.rooms:
            raise PlanError(self.source, "rooms", "plan has no labelled room")
        xmin, ymin, xmax, ymax = self.bounds()
        tol = 1e-6 * max(xmax - xmin, ymax - ymin, 1.0)
        for i, room in enumerate(self.rooms):
            where = f"rooms[{i}]"
            if classes is not None and room.category not in classes:
                raise PlanError(self.source, f"{where}.category", f"unknown category '{room.category}'")
            if (room.polygon is None) == (room.seed is None):
                raise PlanError(self.source, where, "a room needs exactly one of polygon or seed")
            pts = room.polygon if room.polygon is not None else np.atleast_2d(room.seed)
            finite(f"{where}.{'polygon' if room.polygon is not None else 'seed'}", pts)
            if room.polygon is not None:
                if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
                    raise PlanError(self.source, f"{where}.polygon", "polygon needs at least 3 vertices")
            if (pts[:, 0].min() < xmin - tol or pts[:, 0].max() > xmax + tol
                    or pts[:, 1].min() < ymin - tol or pts[:, 1].max() > ymax + tol):
                raise PlanError(self.source, f"{where}", "room label lies outside the plan")
        return self

    def to_dict(self) -> dict[str, Any]:
        return {
            "plan_id": self.plan_id,
            "source": self.source,
            "outline": None if self.outline is None else np.round(self.outline, 4).tolist(),
            "walls": np.round(self.walls, 4).tolist(),
            "doors": np.round(self.doors, 4).tolist(),
            "rooms": [r.to_dict() for r in self.rooms],
            "wall_thickness": round(float(self.wall_thickness), 6),
            "outline_is_wall": bool(self.outline_is_wall),
            "metres_per_unit": round(float(self.metres_per_unit), 8),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Plan":
        outline = d.get("outline")
        return cls(
            plan_id=str(d["plan_id"]),
            source=str(d.get("source", d["plan_id"])),
            outline=None if outline is None else np.asarray(outline, dtype=np.float64),
            walls=segments(d.get("walls", [])),
            doors=segments(d.get("doors", [])),
            rooms=[Room.from_dict(r) for r in d.get("rooms", [])],
            wall_thickness=float(d.get("wall_thickness", 0.0)),
            outline_is_wall=bool(d.get("outline_is_wall", False)),
            metres_per_unit=float(d.get("metres_per_unit", 1.0)),
        )


def segments(values: Any) -> np.ndarray:
    """``(n, 2, 2)`` float array of segments from a nested list (``(0, 2, 2)`` when empty)."""
    arr = np.asarray(values, dtype=np.float64)
    if arr.size == 0:
        return np.zeros((0, 2, 2), dtype=np.float64)
    return arr.reshape(-1, 2, 2)


def polygon_area(poly: np.ndarray) -> float:
    """Signed shoelace area of a ``(V, 2)`` polygon."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def plan_id_from_path(path: Path, root: Path) -> str:
    """A file source's plan id: ``path`` below ``root`` without its suffix, with ``/`` separators."""
    try:
        rel = path.relative_to(root)
    except ValueError:
        try:
            rel = path.resolve().relative_to(root.resolve())
        except ValueError:
            raise ValueError(f"plan file {str(path)!r} is not below root {str(root)!r}") from None
    return rel.with_suffix("").as_posix()


def read_plan_text(path: Path) -> str:
    """A plan file's text (UTF-8); an unreadable or empty file is a :class:`PlanError` on its
    ``file`` field."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanError(str(path), "file", f"cannot read: {exc}") from exc
    if not text.strip():
        raise PlanError(str(path), "file", "file is empty")
    return text
