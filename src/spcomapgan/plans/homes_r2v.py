"""Reader for LIFULL HOME'S floor plans in the Raster-to-Vector (R2V) annotation format.

Format
------
One plan per ``.txt`` file (Liu et al., ICCV 2017, ``data/floorplan_representation``),
one tab-separated row per element, in image pixels (``y`` down)::

    x1  y1  x2  y2  category  n1  n2

A trailing tab is common; rows are split on any whitespace, so it (and ``\\r``)
does no harm. Coordinates are numbers (mostly integers, some decimals); ``n1 n2``
are integers whose meaning the reader does not need: they are optional (six rows
of the shared copy end after ``n1``), checked to be numeric when present, then
ignored. Blank lines are skipped. Categories:

* ``wall``: a wall centre line from ``(x1, y1)`` to ``(x2, y2)`` -> ``Plan.walls``.
* ``door``: a door opening lying on a wall (walls run through doors) -> ``Plan.doors``.
* room types (``living_room kitchen bedroom bathroom restroom washing_room closet
  balcony corridor entrance PS stairs``): a small box lying somewhere *inside*
  the room; the room is the wall-enclosed region that contains it. Each becomes
  ``Room(category=category_map[type], seed=box centre)``.
* icons (``washing_basin cooking_counter bathtub toilet special point`` in the
  shipped config): fixture boxes, not rooms; ignored. Note that ``toilet`` is the
  fixture; the toilet *room* is ``restroom``.

Mapping rules
-------------
``wall`` and ``door`` are reserved; then a category listed in ``icons`` is
ignored (icons win over ``category_map``); then a category in ``category_map``
becomes a room, or is dropped silently when mapped to ``None``; any other
category raises :class:`PlanError` (field ``line N: category``). Rooms keep file
order. ``outline`` is ``None``: the interior is what the walls enclose.

Scale (``metres_per_unit``)
---------------------------
The images have no metric scale and their resolution varies a lot (wall extents
from ~130 to ~1900 px). The scale is estimated per plan from its doors::

    metres_per_unit = door_width_m / median(length of the plan's door segments, px)

Zero-length door segments are left out of the median (kept in ``Plan.doors``).
The median rather than the mean because doors mix hinged doors (~0.8 m) with
wider sliding doors and balcony windows; the median is a hinged door in most
plans. Cross-checked on the 1,151 plans of the shared copy with
``door_width_m=0.8``: the toilet fixture comes out at median 0.46 x 0.72 m and the
bathtub at 0.71 x 1.18 m (real: ~0.45 x 0.75 m and ~0.75 x 1.2 m), a bedroom's
wall-enclosed region at median 9.1 m^2 (a 6-tatami room is ~9.9 m^2), a home's
wall-enclosed area at median 35 m^2 (quartiles 25 / 49 m^2; HOME'S is a rental
portal with many one-room flats). The per-plan spread is real (a plan whose
doors are mostly sliding ones comes out too small): about 15% of plans fall
outside 20-120 m^2 (15% below 20 m^2).

Fallback for a plan without a usable door (one plan in the shared copy): the
home's size is assumed to be the dataset median measured in door widths,
``sqrt(w * h)`` of the walls' bounding box = ``FALLBACK_EXTENT_DOORS`` (7.84)
door widths, i.e. ``metres_per_unit = door_width_m * 7.84 / sqrt(w * h)``. This
tracks the varying image resolution, unlike a fixed pixels-per-metre (the
spread of log plan size in metres is 0.28, of log metres-per-pixel 0.50).

Wall thickness
--------------
R2V walls are centre lines without a width, so the thickness cannot be measured.
It is fixed in metres, ``WALL_THICKNESS_M`` = 0.15 m (a typical Japanese
apartment wall, between ~0.1 m partitions and ~0.2 m outer walls), converted to
pixels with the plan's scale: ``wall_thickness = 0.15 / metres_per_unit``.

Errors
------
Every problem raises :class:`PlanError` with ``source=str(path)`` and the field:
``file`` (unreadable, empty), ``line N: columns`` (fewer than 5 or more than 7),
``line N: x1`` ... ``line N: n2`` (not a number; NaN/inf for coordinates),
``line N: category`` (unknown category), ``line N: box`` (a room label whose
centre lies outside the bounding box of the walls), ``walls`` (no wall row),
``rooms`` (no room left after mapping). Line numbers count from 1. In the shared
copy 3 of 1,151 plans are rejected, all ``line N: box``: two balcony labels drawn
beyond the outer wall, and one plan whose walls stop short of a door and the
kitchen label behind it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from spcomapgan.plans.model import Plan, PlanError, Room, plan_id_from_path, read_plan_text, segments

__all__ = ["read_homes_r2v", "list_homes_r2v", "WALL_THICKNESS_M", "FALLBACK_EXTENT_DOORS"]

#: Wall width in metres (R2V walls are centre lines; see the module docstring).
WALL_THICKNESS_M = 0.15
#: Median over the shared copy of sqrt(w * h) of the walls' bounding box, in units
#: of the plan's median door length; used for the scale of a plan without doors.
FALLBACK_EXTENT_DOORS = 7.84

_COLUMNS = ("x1", "y1", "x2", "y2", "category", "n1", "n2")
_MIN_COLUMNS = 5  # n1 n2 are not used; 6 rows of the shared copy lack n2
_SKIP_PREFIXES = ("license", "readme")


def list_homes_r2v(root: Path) -> list[Path]:
    """All ``*.txt`` plan files below ``root``, sorted by their path below ``root``.

    Skips hidden files and ``LICENSE*`` / ``README*`` files. Raises
    :class:`FileNotFoundError` when ``root`` is not a directory.
    """
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"HOME'S R2V root {str(root)!r} is not a directory")
    files = [p for p in root.rglob("*.txt")
             if p.is_file() and not p.name.startswith(".")
             and not p.name.lower().startswith(_SKIP_PREFIXES)]
    return sorted(files, key=lambda p: p.relative_to(root).as_posix())


def _estimate_scale(src: str, walls: np.ndarray, doors: np.ndarray, door_width_m: float) -> float:
    """Metres per pixel: door width over the median door length (fallback: plan extent)."""
    if len(doors):
        lengths = np.hypot(*(doors[:, 1] - doors[:, 0]).T)
        lengths = lengths[lengths > 0]
        if len(lengths):
            return door_width_m / float(np.median(lengths))
    pts = walls.reshape(-1, 2)
    w, h = np.ptp(pts, axis=0)
    extent = math.sqrt(w * h) if w * h > 0 else float(max(w, h))
    if extent <= 0:
        raise PlanError(src, "walls", "walls have zero extent and there is no door: no scale")
    return door_width_m * FALLBACK_EXTENT_DOORS / extent


def read_homes_r2v(path: Path, root: Path, category_map: Mapping[str, str | None],
                   icons: Iterable[str], door_width_m: float = 0.8) -> Plan:
    """Read one HOME'S R2V plan (see the module docstring for format, rules and scale).

    Args:
        path: the ``.txt`` file.
        root: the source root; ``plan_id`` is ``path`` below it, without suffix.
        category_map: R2V room type -> class name, or ``None`` to drop the type.
        icons: fixture categories to ignore.
        door_width_m: assumed width of a typical door, sets the scale.

    Returns:
        A validated :class:`Plan` in pixels with ``metres_per_unit`` estimated.

    Raises:
        PlanError: naming the file and the bad field (``line N: ...`` for rows).
        ValueError: when ``door_width_m`` is not a positive number.
    """
    if not (isinstance(door_width_m, (int, float)) and math.isfinite(door_width_m) and door_width_m > 0):
        raise ValueError(f"door_width_m must be a positive number, got {door_width_m!r}")
    path, root = Path(path), Path(root)
    src = str(path)
    plan_id = plan_id_from_path(path, root)
    icon_set = frozenset(icons)
    text = read_plan_text(path)

    walls: list[list[list[float]]] = []
    doors: list[list[list[float]]] = []
    labels: list[tuple[int, str, str, float, float]] = []  # line, r2v type, class, centre
    for n, line in enumerate(text.splitlines(), start=1):
        cols = line.split()
        if not cols:
            continue
        if not _MIN_COLUMNS <= len(cols) <= len(_COLUMNS):
            raise PlanError(src, f"line {n}: columns",
                            f"expected {_MIN_COLUMNS} to {len(_COLUMNS)} columns "
                            f"({' '.join(_COLUMNS)}; n1 n2 optional), got {len(cols)}: {line!r}")
        xy = []
        for name, value in zip(_COLUMNS[:4], cols[:4]):
            try:
                v = float(value)
            except ValueError:
                raise PlanError(src, f"line {n}: {name}", f"not a number: {value!r}") from None
            if not math.isfinite(v):
                raise PlanError(src, f"line {n}: {name}", f"NaN or infinite coordinate: {value!r}")
            xy.append(v)
        for name, value in zip(_COLUMNS[5:], cols[5:]):
            try:
                float(value)
            except ValueError:
                raise PlanError(src, f"line {n}: {name}", f"not a number: {value!r}") from None
        x1, y1, x2, y2 = xy
        cat = cols[4]
        if cat == "wall":
            walls.append([[x1, y1], [x2, y2]])
        elif cat == "door":
            doors.append([[x1, y1], [x2, y2]])
        elif cat in icon_set:
            continue
        elif cat in category_map:
            mapped = category_map[cat]
            if mapped is not None:
                labels.append((n, cat, str(mapped), 0.5 * (x1 + x2), 0.5 * (y1 + y2)))
        else:
            raise PlanError(src, f"line {n}: category",
                            f"unknown category '{cat}' (neither wall, door, an icon nor in category_map)")

    if not walls:
        raise PlanError(src, "walls", "no wall rows")
    if not labels:
        raise PlanError(src, "rooms", "no labelled room after category mapping")
    wall_arr = segments(walls)
    door_arr = segments(doors)
    # a seed outside the walls' bounding box cannot lie in a wall-enclosed region
    # (stricter than Plan.validate, which also counts the doors)
    xmin, ymin = wall_arr.reshape(-1, 2).min(axis=0)
    xmax, ymax = wall_arr.reshape(-1, 2).max(axis=0)
    rooms = []
    for n, cat, mapped, cx, cy in labels:
        if not (xmin <= cx <= xmax and ymin <= cy <= ymax):
            raise PlanError(src, f"line {n}: box",
                            f"'{cat}' label centre ({cx:g}, {cy:g}) lies outside the walls' bounds "
                            f"x {xmin:g}..{xmax:g}, y {ymin:g}..{ymax:g}")
        rooms.append(Room(category=mapped, seed=np.array([cx, cy], dtype=np.float64)))

    mpu = _estimate_scale(src, wall_arr, door_arr, float(door_width_m))
    plan = Plan(
        plan_id=plan_id,
        source=src,
        outline=None,
        walls=wall_arr,
        doors=door_arr,
        rooms=rooms,
        wall_thickness=WALL_THICKNESS_M / mpu,
        outline_is_wall=False,
        metres_per_unit=mpu,
    )
    plan.validate()
    return plan
