"""What ``spcomapgan ros2`` publishes, as plain arrays and dicts (no rclpy here, so it is tested without ROS).

* :func:`grid_data`: an ``(H, W)`` uint8 map_server image (row 0 the top) -> the ``int8`` data of a
  ``nav_msgs/OccupancyGrid`` (row 0 the bottom; 255 -> -1);
* :func:`semantic_grid`, :func:`zone_grid`, :func:`keepout_grid`: the values ``map-session``
  writes to ``semantic_map_layer.png``, ``zone_mask.png`` and ``keepout_mask.png``, as grid data
  (the keep-out mask as OccupancyGrid values: 100 on the keep-out classes, 0 elsewhere, as Nav2's
  map server gives its trinary image);
* :func:`region_markers`: per listed region an outline (the polygons of ``semantic_regions.yaml``)
  and a label (place name and its probability) for ``visualization_msgs/MarkerArray``;
* :func:`where_goal`: "where is X": the most probable region for the word (``query --where``'s
  rule) and a reachable point of it, the free pixel of the region farthest from its walls.

Positions are metres in the map frame, colours RGBA in [0, 1].
"""

from __future__ import annotations

from typing import Any, Sequence

import cv2
import numpy as np

from spcomapgan.core.grid import OCCUPIED
from spcomapgan.core.render import class_colours
from spcomapgan.ros.nav2 import keepout_mask, regions_document, zone_mask
from spcomapgan.sessions.semantic_map import SemanticMap, most_probable_regions

LABEL_HEIGHT_M = 0.25  # text size of the region labels
OUTLINE_WIDTH_M = 0.04


def semantic_layer(smap: SemanticMap) -> tuple[np.ndarray, dict[str, Any]]:
    """The ROS map_server semantic layer: ``(H, W)`` uint8 values and the extra yaml keys.

    ``mode: raw``: value ``k < 100`` = class ``k``; 100 = occupied; 255 (-1) = unknown or
    no label. Read as an occupancy grid it gives free / occupied / unknown.
    """
    if len(smap.class_names) >= 100:
        raise ValueError("the semantic layer encodes at most 99 classes")
    img = np.full(smap.occupancy.shape, 255, np.uint8)
    img[smap.occupancy == OCCUPIED] = 100
    lab = smap.labels
    img[lab >= 0] = lab[lab >= 0].astype(np.uint8)
    extra = {
        "semantic_classes": {int(i): str(n) for i, n in enumerate(smap.class_names)},
        "semantic_encoding": "mode raw: value k < 100 = class k (semantic_classes); 100 = occupied; "
                             "255 = unknown or no label",
    }
    return img, extra


def grid_data(image: np.ndarray) -> np.ndarray:
    """``(H, W)`` uint8, row 0 the top -> ``(H * W,)`` int8 OccupancyGrid data, row 0 the bottom."""
    img = np.asarray(image, dtype=np.uint8)
    return img[::-1].reshape(-1).view(np.int8).copy()  # 255 -> -1 (unknown)


def semantic_grid(smap: SemanticMap) -> tuple[np.ndarray, dict[str, Any]]:
    """``(data, legend)``: class ``k`` -> ``k``, occupied -> 100, unknown or no label -> -1."""
    img, extra = semantic_layer(smap)
    return grid_data(img), extra


def zone_grid(smap: SemanticMap) -> tuple[np.ndarray, dict[str, Any]]:
    img, extra = zone_mask(smap)
    return grid_data(img), extra


def keepout_grid(smap: SemanticMap, names: Sequence[str]) -> tuple[np.ndarray, dict[str, Any]]:
    img, extra = keepout_mask(smap, names)
    return np.where(img[::-1].reshape(-1) == 0, 100, 0).astype(np.int8), extra


def region_markers(smap: SemanticMap, region: np.ndarray, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Markers of the listed regions (area at least ``min_region_m2``): ``{"ns": "outline" | "label",
    "id", "points" [(x, y), ...] (a closed ring, outlines), "position" (x, y) (labels), "text",
    "rgba"}``; one outline per polygon piece (holes included as their own rings)."""
    min_area = smap.region_settings[0]
    listed = [r for r in rows if r["area_m2"] >= min_area]
    doc = regions_document(smap, region, listed)
    colours = class_colours(len(smap.class_names)) / 255.0
    out: list[dict[str, Any]] = []
    for r, d in zip(listed, doc["regions"]):
        k = int(r["class_index"])
        rgb = colours[k][::-1] if k >= 0 else np.array([0.5, 0.5, 0.5])  # class_colours are BGR
        rgba = (float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0)
        for poly in d["polygons"]:
            for ring in [poly["outer"], *poly["holes"]]:
                pts = [(float(x), float(y)) for x, y in ring]
                out.append({"ns": "outline", "id": len(out), "points": pts + pts[:1], "rgba": rgba,
                            "region": int(r["region"])})
        word, p = (r["words"][0] if r["words"] else ("", 0.0))
        name = r["place_name"] or r["class"] or word
        out.append({"ns": "label", "id": len(out), "position": (float(r["centroid_x"]), float(r["centroid_y"])),
                    "text": f"{r['region']}: {name} ({word} {p:.2f})", "rgba": (0.0, 0.0, 0.0, 1.0),
                    "region": int(r["region"])})
    return out


def reachable_point(smap: SemanticMap, region: np.ndarray, region_id: int) -> tuple[float, float]:
    """The free pixel of region ``region_id`` farthest from every pixel outside it (walls, other
    rooms, unknown), ties broken towards the region's centroid: a goal a planner can reach and
    that lies inside the room even when the room is L-shaped."""
    mask = (region == region_id).astype(np.uint8)
    dist = cv2.distanceTransform(np.pad(mask, 1), cv2.DIST_L2, 5)[1:-1, 1:-1]
    rr, cc = np.nonzero(mask)
    cy, cx = rr.mean(), cc.mean()
    d = dist[rr, cc]
    tie = (rr - cy) ** 2 + (cc - cx) ** 2
    best = np.lexsort((tie, -d))[0]
    xy = smap.map_geometry().pixel_to_world(rr[best : best + 1], cc[best : best + 1])
    return float(xy[0, 0]), float(xy[0, 1])


def where_goal(smap: SemanticMap | None, region: np.ndarray | None, rows: list[dict[str, Any]] | None,
               word: str) -> dict[str, Any]:
    """The answer to "where is ``word``": ``{"word", "goal": bool, ...}``. With a goal: ``x``, ``y``
    (the reachable point), ``region``, ``class``, ``place_name``, ``p`` (p(word | region)),
    ``heard_m`` (metres from the goal to the nearest place the word was said as a place name,
    :meth:`SemanticMap.provenance_at`: a goal far from every hearing is the map's inference; ``None``
    for a word that is no place name) and ``alternatives`` (the other regions ``query --where``
    lists); without: ``reason``."""
    text = " ".join(str(word).split())
    if not text:
        return {"word": text, "goal": False, "reason": "empty question: send a word, e.g. kitchen"}
    if smap is None:
        return {"word": text, "goal": False, "reason": "no semantic map yet (waiting for a map, poses and words)"}
    low = [v.lower() for v in smap.vocabulary]
    if text.lower() not in low:
        return {"word": text, "goal": False,
                "reason": f"'{text}' has never been heard here; known words: {', '.join(smap.vocabulary)}"}
    if not rows:
        return {"word": text, "goal": False, "reason": "the map has no region yet"}
    w = smap.vocabulary[low.index(text.lower())]
    ranked = most_probable_regions(rows, [w], smap.region_settings[0])[0]
    best, p = ranked[0]
    x, y = reachable_point(smap, region, int(best["region"]))
    heard_m = float(smap.provenance_at(np.array([[x, y]]), among=[w])[1][0])
    return {"word": w, "goal": True, "x": x, "y": y, "region": int(best["region"]), "class": best["class"],
            "place_name": best["place_name"], "p": round(float(p), 6),
            "heard_m": round(heard_m, 3) if np.isfinite(heard_m) else None,
            "alternatives": [{"region": int(r["region"]), "p": round(float(q), 6)} for r, q in ranked[1:]]}
