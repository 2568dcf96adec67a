"""Reader for HouseExpo plans (JSON, metres).

Format
------
HouseExpo (Li et al. 2019) stores one plan per JSON file, derived from SUNCG::

    {"id": "0004d52d...",
     "room_num": 4,
     "bbox": {"min": [x, y], "max": [x, y]},
     "verts": [[x, y], ...],
     "room_category": {"Kitchen": [[x1, y1, x2, y2], ...], "Bedroom": [...], ...}}

All coordinates are in metres.

* ``verts`` is one contour of the home's free space. It is implicitly closed (the
  files do not repeat the first vertex; a repeated closing vertex is dropped).
  Interior walls show up as thin notches in the contour, so the contour's boundary
  *is* the wall: the plan gets ``outline=verts``, ``outline_is_wall=True``, no wall
  segments, no doors, ``wall_thickness=0`` and ``metres_per_unit=1``.
* ``room_category`` maps a SUNCG room type to a list of axis-aligned boxes
  ``[x1, y1, x2, y2]`` (a single flat box ``[x1, y1, x2, y2]`` is accepted too).
  The boxes come from the SUNCG room meshes and therefore include the walls
  around a room: they overlap their neighbours and stick out of the contour by a
  wall's width (up to ~1 m in the samples). Two types can share one identical box
  (``Toilet`` + ``Bathroom``, ``Dining_Room`` + ``Office``).
* ``room_num`` counts SUNCG rooms; it is about the number of *distinct* boxes
  (rooms without a type have no box). It is not used.
* ``id`` and ``bbox`` are not used (``plan_id`` comes from the file path).

Mapping rules
-------------
* Each box becomes one :class:`Room` with ``category = category_map[type]`` and a
  4-corner rectangle ``polygon``, in file order (type order, then box order).
* A type mapped to ``None`` is dropped silently (its boxes are not checked); a
  type missing from ``category_map`` raises :class:`PlanError` (field
  ``room_category.<type>``). Real SUNCG types that the shipped map lacks (e.g.
  ``Passenger_elevator``) therefore reject the plan until they are mapped.
* Boxes are kept as they are, overlaps included (the rasteriser resolves overlaps,
  smaller box wins, and clips rooms to the free space). The reader only clips each
  box to the bounding box of ``verts`` so that it lies inside the plan (the
  model's :meth:`Plan.validate` requires that); a box that lies wholly outside
  raises ``room_category.<type>[i]``. Corner order is normalised (min, max).

Errors
------
Every problem raises :class:`PlanError` with ``source=str(path)`` and the field:
``file`` (unreadable, empty, invalid JSON with its line/column, not an object),
``verts`` (missing, not a list of ``[x, y]`` numbers, fewer than 3 vertices,
NaN/inf, zero area), ``room_category`` (missing, not an object),
``room_category.<type>`` (unknown type, not a list of boxes),
``room_category.<type>[i]`` (not 4 numbers, NaN/inf, zero width or height,
outside the plan), ``rooms`` (no room left after mapping).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from spcomapgan.plans.model import Plan, PlanError, Room, plan_id_from_path, polygon_area, read_plan_text

__all__ = ["read_houseexpo", "list_houseexpo"]


def list_houseexpo(root: Path) -> list[Path]:
    """All ``*.json`` plan files below ``root``, sorted by their path below ``root``.

    Hidden files (name starting with ``.``) are skipped. Raises
    :class:`FileNotFoundError` when ``root`` is not a directory.
    """
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"HouseExpo root {str(root)!r} is not a directory")
    files = [p for p in root.rglob("*.json") if p.is_file() and not p.name.startswith(".")]
    return sorted(files, key=lambda p: p.relative_to(root).as_posix())


def _number(value: Any) -> float | None:
    """``value`` as a float when it is a JSON number (not a bool), else ``None``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def _read_verts(src: str, data: dict[str, Any]) -> np.ndarray:
    if "verts" not in data:
        raise PlanError(src, "verts", "missing key 'verts'")
    raw = data["verts"]
    if not isinstance(raw, list):
        raise PlanError(src, "verts", f"expected a list of [x, y] vertices, got {type(raw).__name__}")
    pts = []
    for i, v in enumerate(raw):
        if not isinstance(v, list) or len(v) != 2:
            raise PlanError(src, "verts", f"vertex {i} is not an [x, y] pair: {v!r}")
        x, y = _number(v[0]), _number(v[1])
        if x is None or y is None:
            raise PlanError(src, "verts", f"vertex {i} is not numeric: {v!r}")
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PlanError(src, "verts", f"vertex {i} has a NaN or infinite coordinate: {v!r}")
        pts.append((x, y))
    if len(pts) >= 2 and pts[0] == pts[-1]:
        pts.pop()  # explicitly closed contour: drop the repeated vertex
    if len(pts) < 3:
        raise PlanError(src, "verts", f"polygon needs at least 3 vertices, got {len(pts)}")
    outline = np.asarray(pts, dtype=np.float64)
    if abs(polygon_area(outline)) <= 0:
        raise PlanError(src, "verts", "polygon has zero area")
    return outline


def _read_box(src: str, where: str, box: Any, bounds: tuple[float, float, float, float]) -> np.ndarray:
    if not isinstance(box, list) or len(box) != 4:
        raise PlanError(src, where, f"expected a box [x1, y1, x2, y2], got {box!r}")
    vals = [_number(b) for b in box]
    if any(v is None for v in vals):
        raise PlanError(src, where, f"box is not numeric: {box!r}")
    if not all(math.isfinite(v) for v in vals):
        raise PlanError(src, where, f"box has a NaN or infinite coordinate: {box!r}")
    x1, y1, x2, y2 = vals
    x1, x2 = min(x1, x2), max(x1, x2)
    y1, y2 = min(y1, y2), max(y1, y2)
    if x2 - x1 <= 0 or y2 - y1 <= 0:
        raise PlanError(src, where, f"box has zero width or height: {box!r}")
    bx1, by1, bx2, by2 = bounds
    cx1, cy1, cx2, cy2 = max(x1, bx1), max(y1, by1), min(x2, bx2), min(y2, by2)
    if cx2 - cx1 <= 0 or cy2 - cy1 <= 0:
        raise PlanError(src, where, f"box {box!r} lies outside the plan's outline "
                                    f"(bounds {list(bounds)!r})")
    return np.array([[cx1, cy1], [cx2, cy1], [cx2, cy2], [cx1, cy2]], dtype=np.float64)


def read_houseexpo(path: Path, root: Path, category_map: Mapping[str, str | None]) -> Plan:
    """Read one HouseExpo JSON plan (see the module docstring for format and rules).

    Args:
        path: the ``.json`` file.
        root: the source root; ``plan_id`` is ``path`` below it, without suffix.
        category_map: SUNCG room type -> class name, or ``None`` to drop the type.

    Returns:
        A validated :class:`Plan` in metres (``outline_is_wall=True``).

    Raises:
        PlanError: naming the file and the bad field.
    """
    path, root = Path(path), Path(root)
    src = str(path)
    plan_id = plan_id_from_path(path, root)
    text = read_plan_text(path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanError(src, "file", f"invalid JSON at line {exc.lineno} column {exc.colno} "
                                     f"(char {exc.pos}): {exc.msg}") from exc
    if not isinstance(data, dict):
        raise PlanError(src, "file", f"expected a JSON object, got {type(data).__name__}")

    outline = _read_verts(src, data)
    bounds = (float(outline[:, 0].min()), float(outline[:, 1].min()),
              float(outline[:, 0].max()), float(outline[:, 1].max()))

    if "room_category" not in data:
        raise PlanError(src, "room_category", "missing key 'room_category'")
    cats = data["room_category"]
    if not isinstance(cats, dict):
        raise PlanError(src, "room_category",
                        f"expected an object type -> boxes, got {type(cats).__name__}")
    rooms: list[Room] = []
    for name, boxes in cats.items():
        field = f"room_category.{name}"
        if name not in category_map:
            raise PlanError(src, field, f"unknown room category '{name}' (not in category_map)")
        mapped = category_map[name]
        if mapped is None:
            continue  # dropped type: its boxes are not even checked
        if not isinstance(boxes, list):
            raise PlanError(src, field, f"expected a list of boxes, got {type(boxes).__name__}")
        if len(boxes) == 4 and all(_number(b) is not None for b in boxes):
            boxes = [boxes]  # a single flat box
        for i, box in enumerate(boxes):
            poly = _read_box(src, f"{field}[{i}]", box, bounds)
            rooms.append(Room(category=str(mapped), polygon=poly))
    if not rooms:
        raise PlanError(src, "rooms", "no labelled room after category mapping")

    plan = Plan(
        plan_id=plan_id,
        source=src,
        outline=outline,
        walls=np.zeros((0, 2, 2), dtype=np.float64),
        doors=np.zeros((0, 2, 2), dtype=np.float64),
        rooms=rooms,
        wall_thickness=0.0,
        outline_is_wall=True,
        metres_per_unit=1.0,
    )
    plan.validate()
    return plan
