"""One occupancy map completed from a few labelled points (``spcomapgan complete``).

Input: a trained generator checkpoint, a ROS map_server map (:mod:`spcomapgan.ros.mapserver`)
and a CSV of labelled points (:func:`read_labelled_points`: columns ``x``, ``y`` in metres in
the map frame and ``class``, a class name of the checkpoint). The map goes onto the model's
``G x G`` grid exactly as ``map-session`` puts it there (steps 1-3 and 5 of
:mod:`spcomapgan.sessions.mapping`):

1. **crop** (:func:`~spcomapgan.sessions.grid_frame.fit_frame`): the free components that
   hold a labelled point, plus ``session.margin_m``;
2. **resample** (:meth:`~spcomapgan.sessions.grid_frame.GridFrame.resample`);
3. **place** the points (:func:`~spcomapgan.sessions.grid_frame.place_observations`): a
   point off the map is an error naming its row; one on a cell that is not free after
   resampling (a wall, unknown space) moves to the nearest free cell within
   ``session.snap_radius_m`` (counted in ``n_snapped``, a note); a point farther from free
   space, or two points that put different classes on one grid cell, are errors naming
   the rows;
4. **complete**: the condition is the placed cells' classes (every other free cell
   unlabelled, docs/method.md#input-tensor); the generator's completed map
   (docs/method.md#completed-map: :func:`~spcomapgan.completion.networks.complete` for the
   class distribution, :func:`~spcomapgan.completion.networks.predict_labels` for the class)
   then has the labelled cells **pinned** to their given class (probability 1): unlike the
   inference-model table, where a model may relabel a seed, here a label is what the user
   knows. ``agreed`` counts the labelled cells whose class the model itself predicted.
5. **map back** (:func:`~spcomapgan.sessions.grid_frame.full_resolution_source`) to every
   free map pixel.

The result is a :class:`~spcomapgan.sessions.semantic_map.SemanticMap` whose "words" are the
checkpoint's class names (``word_probs`` = the class distribution per grid cell,
``cell_names`` the class name), so ``spcomapgan query OUT_DIR --positions ...`` answers the
most probable classes at positions and ``--where CLASS`` draws ``p(CLASS | position)``.
:func:`~spcomapgan.commands.map_session.write_outputs` writes it to ``OUT_DIR``, every file
atomically (the npz last) and byte-deterministic: ``semantic_map.png`` (a colour per class,
walls dark, region ids, legend), ``uncertainty.png`` (entropy of the class distribution, nats),
``regions.csv`` / ``regions.md`` (regions with their most probable classes),
``semantic_map.yaml`` + ``semantic_map_layer.png`` (the ROS map_server layer,
:func:`~spcomapgan.ros.semantic_topics.semantic_layer`: value ``k < 100`` = class ``k``),
``session.json`` (the run record) and ``semantic_map.npz`` (``SemanticMap.to_arrays`` plus
``class_probs`` ``(G*G, L)`` float32 and the points: ``label_xy`` ``(N, 2)`` metres,
``label_class`` ``(N,)``, ``label_cell`` ``(N,)`` flat grid cell), and whatever else
``write_outputs`` writes for ``map-session``. :func:`labels_png` adds
``labels.png``: the completed map with each labelled point marked by its CSV row.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.conditions import encode_batch
from spcomapgan.completion.networks import complete, predict_labels
from spcomapgan.core import io
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.core.render import caption, colour_map, with_legend
from spcomapgan.sessions.files import file_sha256, read_point_rows
from spcomapgan.commands.map_session import write_outputs
from spcomapgan.sessions.query import display_scale
from spcomapgan.sessions.outdir import check_out_dir, owned_dir
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.occupancy import OccupancyMap
from spcomapgan.sessions.grid_frame import check_on_map, fit_frame, full_resolution_source, place_observations
from spcomapgan.sessions.semantic_map import SemanticMap

__all__ = ["CompletedMap", "LabelledPoints", "complete_map", "describe", "labels_png", "read_labelled_points",
           "run_complete"]

_COLUMNS = ("x", "y", "class")


def _class_key(name: str) -> str:
    """Class names compare case-insensitively, with spaces and hyphens as underscores."""
    return re.sub(r"[\s\-]+", "_", str(name).strip().lower())


@dataclass
class LabelledPoints:
    """``xy`` ``(N, 2)`` float64 metres (map frame), ``classes`` ``(N,)`` int64 class index,
    ``lines`` ``(N,)`` the CSV line of each point (1-based, the header is line 1), ``source`` the file."""

    xy: np.ndarray
    classes: np.ndarray
    lines: list[int]
    source: str

    def where(self, i: int) -> str:
        return f"{self.source} row {self.lines[i]}"


def read_labelled_points(path: str | Path, class_names: Sequence[str]) -> LabelledPoints:
    """The points of a CSV with a header naming ``x``, ``y`` and ``class`` (any order, other columns
    ignored, blank lines skipped). ``ValueError`` naming the file and row for a missing column, a
    row of another length, a coordinate that is not a finite number, or a class that is not one
    of ``class_names`` (the message lists them); ``FileNotFoundError`` for a missing file."""
    path = Path(path)
    xy, extra, lines = read_point_rows(path, ["class"], "--labels",
                                       "the header must name x, y (metres, map frame) and class")
    index = {_class_key(c): i for i, c in enumerate(class_names)}
    cls = []
    for row, line in zip(extra, lines):
        given = row["class"]
        if _class_key(given) not in index:
            raise ValueError(f"{path} row {line}, field 'class': unknown class {given.strip()!r}; the checkpoint's "
                             f"classes are {', '.join(class_names)}")
        cls.append(index[_class_key(given)])
    if not len(xy):
        raise ValueError(f"{path}: no labelled point (only the header)")
    return LabelledPoints(xy, np.asarray(cls, np.int64), lines, str(path))


class CompletedMap(SemanticMap):
    """A :class:`SemanticMap` of class names (see the module docstring) that also saves the points."""

    def to_arrays(self, region: np.ndarray | None = None) -> dict[str, np.ndarray]:
        out = super().to_arrays(region)
        points = self.meta.get("points", {})
        out["class_probs"] = self.word_probs.astype(np.float32)
        out["label_xy"] = np.asarray(points.get("xy", np.zeros((0, 2))), np.float64).reshape(-1, 2)
        out["label_class"] = np.asarray(points.get("class", []), np.int64)
        out["label_cell"] = np.asarray(points.get("cell", []), np.int64)
        return out


def _grid_condition(points: LabelledPoints, cells: np.ndarray, G: int, class_names: Sequence[str]) -> np.ndarray:
    """``(G, G)`` int8 condition labels; ``ValueError`` naming both rows when two points put
    different classes on one cell."""
    order = np.lexsort((np.arange(cells.size), cells))
    c, k = cells[order], points.classes[order]
    clash = np.flatnonzero((c[1:] == c[:-1]) & (k[1:] != k[:-1]))
    if clash.size:
        a, b = order[clash[0]], order[clash[0] + 1]
        i, j = divmod(int(cells[a]), G)
        raise ValueError(f"{points.source} rows {points.lines[a]} and {points.lines[b]}: both lie on grid cell "
                         f"({i}, {j}) but say {class_names[points.classes[a]]} and {class_names[points.classes[b]]}; "
                         "move them apart or drop one")
    cond = np.full(G * G, NO_LABEL, np.int8)
    cond[cells] = points.classes.astype(np.int8)
    return cond.reshape(G, G)


def complete_map(occ_map: OccupancyMap, points: LabelledPoints, generator, class_names: Sequence[str],
                 margin_m: float = 0.3, snap_radius_m: float = 0.5) -> CompletedMap:
    """Steps 1-5 of the module docstring; ``generator``: the checkpoint's (its ``grid_size`` is ``G``).

    ``meta`` of the result: ``points`` (``xy``, ``class``, ``cell``, ``line``), ``n_points``,
    ``n_snapped``, ``labelled_cells``, ``agreed`` (labelled cells the model predicts as given), ``grid``.
    """
    class_names = list(class_names)
    G, L = int(generator.grid_size), len(class_names)
    check_on_map(occ_map, points.xy, points.where)
    anchors = np.stack(occ_map.world_to_pixel(points.xy), axis=1)
    frame = fit_frame(occ_map.occupancy, occ_map.resolution, G, float(margin_m), anchors)
    grid_occ = frame.resample(occ_map.occupancy)
    placed = place_observations(points.xy, occ_map, frame, grid_occ, float(snap_radius_m), points.where)
    if placed.n_dropped:
        i = int(np.flatnonzero(placed.cells < 0)[0])
        raise ValueError(f"{points.where(i)}: position ({points.xy[i, 0]:.3f}, {points.xy[i, 1]:.3f}) m lies more than "
                         f"{snap_radius_m:g} m from the home's free space on the {G}x{G} grid (a wall, unknown space "
                         f"or outside the home){f' ({placed.n_dropped - 1} more)' if placed.n_dropped > 1 else ''}")
    cells = placed.cells
    cond = _grid_condition(points, cells, G, class_names)
    x = torch.from_numpy(encode_batch(grid_occ[None], cond[None], L))
    with torch.no_grad():
        generator.eval()
        probs = complete(generator, x)[0].numpy().astype(np.float64)  # (L, G, G)
        labels = predict_labels(generator, x)[0].numpy().astype(np.int16)  # (G, G), -1 off free cells
    free = grid_occ == FREE
    agreed = int((labels.reshape(-1)[cells] == points.classes).sum())
    seeded = cond.reshape(-1) >= 0
    probs = probs.reshape(L, -1).T  # (G*G, L)
    probs[seeded] = np.eye(L)[cond.reshape(-1)[seeded]]  # pinned: a given label is certain
    probs[~free.reshape(-1)] = 0.0
    labels = labels.reshape(-1)
    labels[seeded] = cond.reshape(-1)[seeded]
    labels[~free.reshape(-1)] = NO_LABEL
    entropy = -(probs * np.log(np.where(probs > 0, probs, 1.0))).sum(axis=1)
    names = np.where(labels >= 0, np.asarray(class_names + [""], dtype=object)[labels], "").astype(str)
    source = full_resolution_source(frame, occ_map.occupancy, grid_occ)
    meta = {
        "method": "complete", "map": str(occ_map.source), "labels_file": points.source, "grid": frame.to_dict(),
        "n_points": int(points.xy.shape[0]), "n_snapped": int(placed.snapped.sum()),
        "labelled_cells": int(seeded.sum()), "agreed": agreed,
        "points": {"xy": points.xy.tolist(), "class": points.classes.tolist(), "cell": cells.tolist(),
                   "line": list(points.lines)},
        "session_config": {"margin_m": float(margin_m), "snap_radius_m": float(snap_radius_m)},
    }
    return CompletedMap(
        occupancy=np.asarray(occ_map.occupancy, np.int8), source=source, resolution=float(occ_map.resolution),
        origin=tuple(float(v) for v in occ_map.origin), class_names=class_names,
        place_words=[[c] for c in class_names], vocabulary=class_names, cell_labels=labels,
        cell_names=names, cell_entropy=np.where(free.reshape(-1), entropy, 0.0).astype(np.float32),
        word_probs=probs.astype(np.float32), frame=frame, grid_occupancy=grid_occ, meta=meta,
    )


def labels_png(cmap: CompletedMap, title: str) -> np.ndarray:
    """The completed map (as ``semantic_map.png`` draws it) with a cross and the CSV row at each labelled point."""
    win = cmap.window
    s = display_scale(win)
    img = colour_map(cmap.occupancy[win], cmap.labels[win], len(cmap.class_names), cell_px=s)
    points = cmap.meta["points"]
    xy = np.asarray(points["xy"], np.float64).reshape(-1, 2)
    rows, cols = cmap.map_geometry().world_to_pixel(xy)
    for r, c, line in zip(rows, cols, points["line"]):
        y, x = (int(r) - win[0].start) * s + s // 2, (int(c) - win[1].start) * s + s // 2
        cv2.drawMarker(img, (x, y), (0, 0, 0), cv2.MARKER_CROSS, 12, 2)
        cv2.putText(img, str(line), (x + 6, y - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return with_legend(caption(img, title), cmap.class_names)


def run_complete(checkpoint: str | Path, map_yaml: str | Path, labels_csv: str | Path, out_dir: str | Path,
                 session_cfg: Mapping[str, Any] | None = None) -> CompletedMap:
    """``spcomapgan complete``: read, complete, write ``out_dir`` (see the module docstring).

    ``session_cfg``: the ``session`` section (``margin_m``, ``snap_radius_m``, ``min_region_m2``,
    ``top_words``; defaults as ``map-session``'s).
    """
    cfg = {"margin_m": 0.3, "snap_radius_m": 0.5, "min_region_m2": 0.25, "top_words": 5, **dict(session_cfg or {})}
    out = Path(out_dir)
    check_out_dir(out, legacy=("semantic_map.npz", "session.json"))
    generator, meta = load_generator(checkpoint)
    class_names = list(meta["class_names"])
    points = read_labelled_points(labels_csv, class_names)
    occ_map = read_map(map_yaml)
    cmap = complete_map(occ_map, points, generator, class_names, cfg["margin_m"], cfg["snap_radius_m"])
    cmap.meta["session_config"].update(min_region_m2=float(cfg["min_region_m2"]), top_words=int(cfg["top_words"]))
    cmap.meta["checkpoint"] = {"path": str(checkpoint), "sha256": file_sha256(checkpoint),
                               "grid_size": int(meta["grid_size"]), "class_names": class_names}
    title = f"{Path(str(map_yaml)).stem} completed from {points.xy.shape[0]} labelled points ({Path(checkpoint).parent.name})"
    with owned_dir(out, "complete") as tmp:  # replaces out in one rename
        io.write_png(tmp / "labels.png", labels_png(cmap, title))
        write_outputs(tmp, cmap, title)
    return cmap


def describe(cmap: CompletedMap, out_dir: str | Path) -> str:
    """One line about a completed map, for the command line."""
    m = cmap.meta
    g = m["grid"]
    classes = np.unique(cmap.cell_labels[cmap.cell_labels >= 0])
    return (f"completed {m['map']} from {m['n_points']} labelled points ({m['labelled_cells']} grid cells, "
            f"{m['n_snapped']} snapped; the model itself agrees on {m['agreed']} of {m['n_points']}): "
            f"{classes.size} classes on grid {g['grid_size']}x{g['grid_size']} at {g['cell_m']:.3f} m per cell "
            f"-> {out_dir}")

