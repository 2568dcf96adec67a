"""The navigation layer of a mapped session, for Nav2 (``map-session`` writes it; ``spcomapgan export``).

Three products, all in the frame of the session's ROS map (same size, resolution and origin, so
Nav2's ``map_server`` lays them exactly over the navigation map):

* ``semantic_regions.yaml`` (:func:`regions_document`): the map's frame, the class legend and, per
  region of :meth:`~spcomapgan.sessions.semantic_map.SemanticMap.regions` (a 4-connected area of
  grid cells of one class, mapped to the map's pixels), its id, class, place name, area (m²),
  centroid (m), most probable words and its polygons in map-frame metres.
* ``zone_mask.yaml`` + ``zone_mask.png`` (:func:`zone_mask`): a ``mode: raw`` filter mask whose
  value is ``class index + 1`` on every labelled pixel and :data:`ZONE_NONE` (0) elsewhere;
  ``zone_classes`` in the yaml is the legend. Loaded by a second ``map_server`` it answers "which
  room am I in?" (the OccupancyGrid value at the robot's cell), and it is the mask Nav2's
  ``ZoneParameterFilter`` (``CostmapFilterInfo`` type 4) expects: 0 = nominal, 1..N = a state.
* ``keepout_mask.yaml`` + ``keepout_mask.png`` (:func:`keepout_mask`, only for the classes a
  user names): a ``mode: trinary`` mask, black (OccupancyGrid 100, lethal) on the pixels of those
  classes and white (0, free) everywhere else, for Nav2's ``KeepoutFilter`` (type 0, base 0.0,
  multiplier 1.0).

Both mask yamls carry the ``CostmapFilterInfo`` settings that go with them under ``filter_info``
(extra keys, which map_server ignores); the filter info server's own parameters must match.

**Polygons.** A region's pixels can fall apart into several 8-connected pieces (a grid cell
split by a wall, say), so a region has a list of polygons, largest first, each an ``outer`` ring
and its ``holes`` (furniture, walls inside a room). A ring is built in three steps:

1. the **exact outline of the pixel squares**: OpenCV ``findContours`` (``RETR_CCOMP``) on the
   region's mask upsampled 2x traces the centres of the boundary sub-pixels; each sub-pixel index
   ``v`` maps to the pixel corner ``ceil(v / 2)`` on its own side of its pixel, which turns the
   traced ring into the outline of the pixel squares (vertices on pixel corners), holes included;
   straight runs are reduced to their end points. Every cell centre of the piece lies strictly
   inside it, half a pixel from its edges.
2. **simplified** with ``approxPolyDP`` at :data:`SIMPLIFY_PX` pixels;
3. **checked**, exactly, in pixel space: every cell centre of the piece must lie strictly inside
   the outer ring and outside every hole, more than :data:`MARGIN_PX` pixels from the ring's edges
   (and more than the rounding of the written metres, :data:`DECIMALS` decimals, can move an
   edge). A scanline test does it in ``O((cells + crossings) log)``: an edge that does not cross a
   centre's row stays half a pixel from it, so the crossings of the centres' rows decide both the
   even-odd test and the margin. A ring that fails is simplified again at half the tolerance,
   then a quarter, and finally kept exact (step 1), which passes by construction. So the written
   polygons contain every cell of their region, always.

Shapes and units: masks are ``(H, W)`` uint8, row 0 the top of the map; ring vertices are
``(N, 2)`` ``[x, y]`` metres in the map frame, outer rings counter-clockwise and holes clockwise
(positive / negative shoelace area), first vertex not repeated at the end.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml
from scipy import ndimage

from spcomapgan.core import io
from spcomapgan.ros.mapserver import write_map
from spcomapgan.sessions.occupancy import OccupancyMap
from spcomapgan.sessions.outdir import check_writable_result
from spcomapgan.sessions.semantic_map import SemanticMap

__all__ = [
    "KEEPOUT_FREE",
    "KEEPOUT_LETHAL",
    "KEEPOUT_NAME",
    "REGIONS_NAME",
    "SIMPLIFY_PX",
    "ZONE_NAME",
    "ZONE_NONE",
    "export",
    "keepout_indices",
    "keepout_mask",
    "parse_classes",
    "region_polygons",
    "regions_document",
    "write_keepout",
    "write_navigation_layer",
    "zone_mask",
]

REGIONS_NAME = "semantic_regions.yaml"
ZONE_NAME = "zone_mask.yaml"
KEEPOUT_NAME = "keepout_mask.yaml"
ZONE_NONE = 0  # zone value of every pixel without a class (walls, unknown, unlabelled free space)
KEEPOUT_LETHAL = 0  # trinary pixel value (black): OccupancyGrid 100, lethal in the KeepoutFilter
KEEPOUT_FREE = 254  # trinary pixel value (white): OccupancyGrid 0
SIMPLIFY_PX = 1.0  # approxPolyDP tolerance, map pixels
MARGIN_PX = 1e-3  # least distance of a cell centre from its ring's edges, map pixels
DECIMALS = 6  # metres are written to 1 micrometre

FORMAT = "spcomapgan/semantic_regions"
FORMAT_VERSION = 1

KEEPOUT_FILTER_INFO = {"type": 0, "base": 0.0, "multiplier": 1.0}
ZONE_FILTER_INFO = {"type": 4, "base": 0.0, "multiplier": 1.0}


# =========================================================================== polygons


def _clean_ring(corners: np.ndarray) -> np.ndarray:
    """``(N, 2)`` int64 ring without repeated vertices and without the inner points of straight runs."""
    ring = corners[np.any(corners != np.roll(corners, 1, axis=0), axis=1)]
    if ring.shape[0] < 3:
        return ring
    before, after = ring - np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0) - ring
    cross = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    dot = (before * after).sum(axis=1)
    return ring[(cross != 0) | (dot <= 0)]


def _exact_rings(mask: np.ndarray) -> list[tuple[np.ndarray, list[np.ndarray], np.ndarray]]:
    """The pixel-square outlines of ``mask`` ``(h, w)`` bool, one entry per 8-connected piece.

    Returns ``(outer, holes, cells)``: rings as ``(N, 2)`` int64 ``[x, y]`` pixel corners
    (x = column, y = row of the corner grid), ``cells`` ``(M, 2)`` the ``[row, col]`` of the
    piece's pixels. Pieces in decreasing size (ties: first in row-major order).
    """
    padded = np.pad(mask, 1)
    up = np.repeat(np.repeat(padded, 2, axis=0), 2, axis=1).astype(np.uint8)
    contours, hierarchy = cv2.findContours(up, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return []
    parent = hierarchy[0][:, 3]
    piece, _ = ndimage.label(padded, structure=np.ones((3, 3), dtype=bool))
    rings = [_clean_ring((c.reshape(-1, 2).astype(np.int64) + 1) // 2 - 1) for c in contours]
    out = []
    for i in np.flatnonzero(parent < 0):
        x2, y2 = contours[i][0, 0]
        label = piece[y2 // 2, x2 // 2]
        rr, cc = np.nonzero(piece == label)
        holes = [rings[j] for j in np.flatnonzero(parent == i)]
        out.append((rings[i], holes, np.stack([rr - 1, cc - 1], axis=1)))
    out.sort(key=lambda p: (-p[2].shape[0], int(p[2][0, 0]), int(p[2][0, 1])))
    return out


def _crossings(ring: np.ndarray, margin_px: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where ``ring`` ``(N, 2)`` (integer pixel corners ``[x, y]``) crosses the scanlines of the
    cell centres (``y = row + 0.5``): ``(rows, x, reach)``, one entry per crossing, ``reach`` the
    horizontal distance within which a centre of that row lies ``margin_px`` or less from the edge.

    An edge that does not cross a centre's scanline stays half a pixel or more from the centre
    (its end points have integer ``y``), so these crossings decide both the even-odd test and the
    margin of every centre.
    """
    x1, y1 = ring[:, 0].astype(np.float64), ring[:, 1].astype(np.int64)
    x2, y2 = np.roll(x1, -1), np.roll(y1, -1)
    lo, n = np.minimum(y1, y2), np.abs(y2 - y1)
    edge = np.repeat(np.arange(ring.shape[0]), n)
    first = np.repeat(np.cumsum(n) - n, n)
    rows = lo[edge] + (np.arange(edge.size) - first)
    dy, dx = (y2 - y1)[edge].astype(np.float64), (x2 - x1)[edge]
    x = x1[edge] + (rows + 0.5 - y1[edge]) * dx / np.where(dy == 0, 1.0, dy)
    reach = margin_px * np.hypot(dx, dy) / np.maximum(np.abs(dy), 1.0)
    return rows, x, reach


def _ring_holds(ring: np.ndarray, rows: np.ndarray, cols: np.ndarray, margin_px: float, hole: bool) -> bool:
    """Whether every cell ``(rows, cols)`` ``(P,)`` (row-major order) has its centre strictly inside
    ``ring`` (outside it when ``hole``), more than ``margin_px`` from its edges (pixel space, exact)."""
    if ring.shape[0] < 3:
        return False
    c_rows, c_x, reach = _crossings(ring, margin_px)
    stride = float(max(int(cols.max(initial=0)), int(ring[:, 0].max())) + 4 + int(np.ceil(reach.max(initial=0))))
    keys = rows * stride + cols + 0.5  # sorted: row-major cells
    cross = np.sort(c_rows * stride + c_x)
    # even-odd: the crossings left of the centre in its row
    left = np.searchsorted(cross, keys) - np.searchsorted(cross, rows * stride)
    if (left % 2 == 1).any() if hole else (left % 2 == 0).any():
        return False
    # margin: no centre within a crossing's reach
    near = np.searchsorted(keys, c_rows * stride + c_x + reach, "right")
    near -= np.searchsorted(keys, c_rows * stride + c_x - reach, "left")
    return not (near > 0).any()


def _signed_area(ring: np.ndarray) -> float:
    """Shoelace area of ``ring`` ``(N, 2)``: positive when counter-clockwise (x right, y up)."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum())


def _corners_to_world(geo: OccupancyMap, corners: np.ndarray) -> np.ndarray:
    """``(N, 2)`` map-frame metres of pixel corners ``[x, y]`` (column, row of the corner grid) on the
    map of ``geo`` (:meth:`SemanticMap.map_geometry`)."""
    # corner (y, x) is where pixel (y - 0.5, x - 0.5) would have its centre
    xy = geo.pixel_to_world(corners[:, 1] - 0.5, corners[:, 0] - 0.5)
    return np.round(xy, DECIMALS) + 0.0  # + 0.0: no negative zeros in the yaml


def _fitted_ring(exact: np.ndarray, rows: np.ndarray, cols: np.ndarray, hole: bool, tolerance_px: float,
                 margin_px: float) -> tuple[np.ndarray, float]:
    """The simplified ring (integer pixel corners; steps 2-3 of the module docstring) and the
    tolerance it kept. ``exact``: the pixel-corner ring; ``rows``/``cols`` ``(M,)``: the piece's
    cells (row-major), to keep inside an outer ring (``hole=False``) or outside a hole."""
    if hole:  # only the cells in the hole's rows and columns can fall inside it or near its edges
        lo, hi = exact.min(axis=0), exact.max(axis=0)
        pick = (rows >= lo[1] - 1) & (rows <= hi[1]) & (cols >= lo[0] - 1) & (cols <= hi[0])
        rows, cols = rows[pick], cols[pick]
    for eps in (tolerance_px, tolerance_px / 2, tolerance_px / 4):
        if eps <= 0:
            break
        simple = cv2.approxPolyDP(exact.reshape(-1, 1, 2).astype(np.int32), eps, True).reshape(-1, 2)
        if _ring_holds(simple.astype(np.int64), rows, cols, margin_px, hole):
            return simple.astype(np.int64), float(eps)
    return exact, 0.0


def _oriented(ring: np.ndarray, counter_clockwise: bool) -> np.ndarray:
    return ring if (_signed_area(ring) > 0) == counter_clockwise else ring[::-1].copy()


def region_polygons(smap: SemanticMap, region_mask: np.ndarray,
                    tolerance_px: float = SIMPLIFY_PX) -> list[dict[str, Any]]:
    """The polygons of one region (see the module docstring), largest piece first.

    ``region_mask``: ``(H, W)`` bool, the region's pixels on the map. Each entry:
    ``outer`` ``(N, 2)`` metres (counter-clockwise), ``holes`` (a list of ``(K, 2)``,
    clockwise), ``cells`` (the piece's pixel count) and ``tolerance_px`` (the largest
    tolerance its rings kept, 0 = exact outline).
    """
    if not (math.isfinite(tolerance_px) and tolerance_px >= 0):
        raise ValueError(f"tolerance_px: expected a number >= 0, got {tolerance_px}")
    rows, cols = np.nonzero(region_mask)
    if rows.size == 0:
        return []
    r0, c0 = int(rows.min()), int(cols.min())
    return _pieces(smap, region_mask[r0 : rows.max() + 1, c0 : cols.max() + 1], r0, c0, tolerance_px)


def _pieces(smap: SemanticMap, crop: np.ndarray, r0: int, c0: int, tolerance_px: float,
            geo: OccupancyMap | None = None) -> list[dict[str, Any]]:
    """:func:`region_polygons` of the region's pixels ``crop`` ``(h, w)`` bool, whose pixel
    ``(0, 0)`` is map pixel ``(r0, c0)``; ``geo``: ``smap.map_geometry()`` when the caller has it."""
    geo = smap.map_geometry() if geo is None else geo
    # rounding the metres moves an edge by at most 0.71 * 10**-DECIMALS m: keep the centres farther
    margin_px = max(MARGIN_PX, 2 * 10.0 ** -DECIMALS / smap.resolution)
    shift = np.array([c0, r0], dtype=np.int64)
    parts = []
    for outer, holes, cells in _exact_rings(crop):
        rows, cols = cells[:, 0] + r0, cells[:, 1] + c0
        ring, eps = _fitted_ring(outer + shift, rows, cols, False, tolerance_px, margin_px)
        ring = _corners_to_world(geo, ring)
        fitted_holes = []
        for h in holes:
            hring, heps = _fitted_ring(h + shift, rows, cols, True, tolerance_px, margin_px)
            fitted_holes.append(_oriented(_corners_to_world(geo, hring), counter_clockwise=False))
            eps = max(eps, heps)
        parts.append({"outer": _oriented(ring, counter_clockwise=True), "holes": fitted_holes,
                      "cells": int(cells.shape[0]), "tolerance_px": eps})
    return parts


# =========================================================================== the documents


class _Flow(list):
    """A list written on one (wrapped) line: ``[[x, y], ...]``."""


def _represent_flow(dumper, value):
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Flow, _represent_flow)

_CDumper = None  # the same document through libyaml's emitter (several times faster), when PyYAML has it
if getattr(yaml, "__with_libyaml__", False):
    class _CDumper(yaml.CSafeDumper):
        pass

    _CDumper.add_representer(_Flow, _represent_flow)

# characters libyaml writes otherwise than PyYAML's own emitter (escaped instead of verbatim): a
# document with any of them goes through the Python emitter, so the bytes never depend on libyaml
# (tests/test_nav2_export.py compares the two emitters on random documents)
_PYTHON_EMITTER_ONLY = re.compile("[\x85\U00010000-\U0010ffff]")


def _xy_list(ring: np.ndarray) -> _Flow:
    return _Flow([float(x), float(y)] for x, y in ring)


def class_legend(smap: SemanticMap) -> list[dict[str, Any]]:
    """One entry per class of the checkpoint: index, name, zone value, place words, labelled area (m²)."""
    labels = smap.labels
    counts = np.bincount(labels[labels >= 0].astype(np.int64), minlength=len(smap.class_names))
    return [{"index": k, "class": name, "zone_value": k + 1,
             "place_words": [str(w) for w in (smap.place_words[k] if k < len(smap.place_words) else [])],
             "area_m2": round(float(counts[k]) * smap.resolution ** 2, 4)}
            for k, name in enumerate(smap.class_names)]


def regions_document(smap: SemanticMap, region: np.ndarray | None = None, rows: list[dict] | None = None,
                     tolerance_px: float = SIMPLIFY_PX) -> dict[str, Any]:
    """The content of ``semantic_regions.yaml`` (see the module docstring).

    ``region``/``rows``: :meth:`SemanticMap.regions`' result when already computed.
    """
    if region is None or rows is None:
        region, rows = smap.regions()
    H, W = smap.occupancy.shape
    top = smap.region_settings[1]
    slices = ndimage.find_objects(np.maximum(region, 0))
    geo = smap.map_geometry()  # once: building it checks every map pixel
    out_rows = []
    for r in rows:
        rid = int(r["region"])
        sl = slices[rid - 1] if rid - 1 < len(slices) else None
        parts = [] if sl is None else _pieces(smap, region[sl] == rid, sl[0].start, sl[1].start, tolerance_px, geo)
        poly_area = sum(_signed_area(p["outer"]) + sum(_signed_area(h) for h in p["holes"]) for p in parts)
        out_rows.append({
            "id": rid,
            "class": r["class"],
            "class_index": int(r["class_index"]),
            "zone_value": int(r["class_index"]) + 1,
            "place_name": r["place_name"],
            "area_m2": round(float(r["area_m2"]), 4),
            "cells": int(sum(p["cells"] for p in parts)),
            "centroid": [round(float(r["centroid_x"]), 4), round(float(r["centroid_y"]), 4)],
            "words": _Flow({"word": w, "p": round(float(p), 6)} for w, p in r["words"][:top]),
            "polygon_area_m2": round(poly_area, 4),
            "polygons": [{"outer": _xy_list(p["outer"]), "holes": [_xy_list(h) for h in p["holes"]]}
                         for p in parts],
        })
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "frame": {
            "frame_id": "map",
            "map": str(smap.meta.get("map", "")),
            "image": "zone_mask.png",
            "width": int(W),
            "height": int(H),
            "resolution": float(smap.resolution),
            "origin": [float(v) for v in smap.origin],
        },
        "method": str(smap.meta.get("method", "")),
        "simplify_tolerance_m": round(tolerance_px * smap.resolution, DECIMALS),
        "zone_none": ZONE_NONE,
        "classes": class_legend(smap),
        "regions": out_rows,
    }


_REGIONS_HEADER = """\
# Semantic regions of a mapped session (spcomapgan map-session / spcomapgan export).
# frame: the map frame of the session's ROS map (map_server conventions: origin = pose of the
#   lower-left corner of the lower-left pixel); all coordinates are metres in that frame.
# classes: the checkpoint's classes; zone_value = the value of the class in zone_mask.png.
# regions: one per connected area of one class (ids as in regions.csv and semantic_map.npz),
#   largest first. polygons: one per 8-connected piece of the region, largest first; outer ring
#   counter-clockwise, holes clockwise, [x, y] metres, last vertex not repeated. Every cell of
#   the region lies inside its polygons (outside their holes).
#   area_m2 / centroid: of the region's cells; polygon_area_m2: of the (simplified) polygons.
#   words: the most probable words of the region, p(word | region).
"""


def _strings(node) -> Iterator[str]:
    """Every string of a document of dicts, lists and scalars (keys too)."""
    if isinstance(node, str):
        yield node
    elif isinstance(node, dict):
        for key, value in node.items():
            yield from _strings(key)
            yield from _strings(value)
    elif isinstance(node, (list, tuple)):
        for value in node:
            yield from _strings(value)


def _yaml_text(doc: dict[str, Any], header: str) -> str:
    fast = _CDumper is not None and not any(_PYTHON_EMITTER_ONLY.search(s) for s in _strings(doc))
    return header + yaml.dump(doc, Dumper=_CDumper if fast else _Dumper, sort_keys=False, default_flow_style=None,
                              allow_unicode=True, width=1 << 20)  # one line per ring


def zone_mask(smap: SemanticMap) -> tuple[np.ndarray, dict[str, Any]]:
    """``(H, W)`` uint8 zone values (``class index + 1``, :data:`ZONE_NONE` without a class) and
    the extra yaml keys (legend, encoding, filter info)."""
    if len(smap.class_names) > 100:
        raise ValueError(f"the zone mask encodes at most 100 classes (map_server raw values 0..100), "
                         f"the checkpoint has {len(smap.class_names)}")
    labels = smap.labels
    img = np.where(labels >= 0, labels.astype(np.int64) + 1, ZONE_NONE).astype(np.uint8)
    extra = {
        "zone_classes": {k + 1: str(n) for k, n in enumerate(smap.class_names)},
        "zone_none": ZONE_NONE,
        "zone_encoding": "mode raw: OccupancyGrid value v = pixel value; v = class index + 1 (zone_classes) "
                         "on the pixels of that class, 0 elsewhere (walls, unknown, no label)",
        "filter_info": dict(ZONE_FILTER_INFO, filter="nav2_costmap_2d::ZoneParameterFilter (states = zone values)"),
    }
    return img, extra


def parse_classes(text: str) -> list[str]:
    """``"toilet, bathroom"`` -> ``["toilet", "bathroom"]`` (comma-separated, blanks dropped)."""
    names = [n.strip() for n in str(text).split(",") if n.strip()]
    if not names:
        raise ValueError(f"--keepout: expected one or more class names separated by commas, got {text!r}")
    return names


def keepout_indices(names: Sequence[str], class_names: Sequence[str]) -> list[int]:
    """Class indices of ``names`` (case-insensitive); ``ValueError`` naming the known classes
    for a name that is not one of ``class_names``."""
    low = [c.lower() for c in class_names]
    unknown = [n for n in names if n.strip().lower() not in low]
    if unknown:
        raise ValueError(f"--keepout: unknown class(es) {', '.join(map(repr, unknown))}; "
                         f"the checkpoint's classes are: {', '.join(class_names)}")
    return sorted({low.index(n.strip().lower()) for n in names})


def keepout_mask(smap: SemanticMap, names: Sequence[str]) -> tuple[np.ndarray, dict[str, Any]]:
    """``(H, W)`` uint8 trinary keep-out mask of the classes ``names`` and the extra yaml keys."""
    idx = keepout_indices(names, smap.class_names)
    keep = np.isin(smap.labels, idx)
    img = np.where(keep, KEEPOUT_LETHAL, KEEPOUT_FREE).astype(np.uint8)
    extra = {
        "keepout_classes": [smap.class_names[k] for k in idx],
        "keepout_area_m2": round(float(keep.sum()) * smap.resolution ** 2, 4),
        "keepout_encoding": "mode trinary: black (0) = OccupancyGrid 100 (lethal) on the pixels of "
                            "keepout_classes, white (254) = 0 (free) everywhere else",
        "filter_info": dict(KEEPOUT_FILTER_INFO, filter="nav2_costmap_2d::KeepoutFilter"),
    }
    return img, extra


# =========================================================================== writing


def _mask_files(out: Path, yaml_name: str) -> list[Path]:
    return [out / yaml_name, out / (Path(yaml_name).stem + ".png")]


def write_navigation_layer(out_dir: str | Path, smap: SemanticMap, region: np.ndarray | None = None,
                           rows: list[dict] | None = None, drop_keepout: bool = True) -> list[Path]:
    """Write ``semantic_regions.yaml`` and the zone mask into ``out_dir`` (atomically).

    ``drop_keepout``: remove a keep-out mask left by an earlier map (map-session writes a new
    map; :func:`write_keepout` writes the new mask). Returns the paths written.
    """
    out = Path(out_dir)
    doc = regions_document(smap, region, rows)
    img, extra = zone_mask(smap)
    write_map(out / ZONE_NAME, img, smap.resolution, smap.origin, mode="raw", extra=extra)
    io.write_text(out / REGIONS_NAME, _yaml_text(doc, _REGIONS_HEADER))
    if drop_keepout:
        for stale in _mask_files(out, KEEPOUT_NAME):
            stale.unlink(missing_ok=True)
    return [out / REGIONS_NAME, *_mask_files(out, ZONE_NAME)]


def write_keepout(out_dir: str | Path, smap: SemanticMap, names: Sequence[str]) -> list[Path]:
    """Write ``keepout_mask.yaml`` + ``.png`` for the classes ``names`` (atomically); returns the paths."""
    out = Path(out_dir)
    img, extra = keepout_mask(smap, names)
    write_map(out / KEEPOUT_NAME, img, smap.resolution, smap.origin, mode="trinary", extra=extra)
    return _mask_files(out, KEEPOUT_NAME)


def export(out_dir: str | Path, keepout: Sequence[str] | None = None) -> tuple[SemanticMap, list[Path]]:
    """``spcomapgan export``: the navigation layer of an existing map-session ``out_dir``.

    Writes ``semantic_regions.yaml``, the zone mask and, when ``keepout`` names classes, the
    keep-out mask (validated, and ``out_dir`` checked writable, before anything is written).
    Returns the map and the paths.
    """
    smap = SemanticMap.load(out_dir)
    check_writable_result(out_dir)
    if keepout is not None:
        keepout_indices(keepout, smap.class_names)
    paths = write_navigation_layer(out_dir, smap, drop_keepout=False)
    if keepout is not None:
        paths += write_keepout(out_dir, smap, keepout)
    return smap, paths
