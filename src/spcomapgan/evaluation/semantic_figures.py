"""The semantic-mapping figures: semantic maps like the paper's Fig. 5 and the entropy maps.

Both draw run records (:mod:`spcomapgan.evaluation.semantic_mapping`, checked by its
:func:`~spcomapgan.evaluation.semantic_mapping.check_record`) as one BGR uint8 contact sheet:
one row per (home, condition) of the records given, one column per method; tiles are
``G * cell_px`` pixels square with a caption strip, laid out by
:func:`spcomapgan.core.render.contact_sheet` (pad 4). Methods are captioned with
:func:`spcomapgan.evaluation.tables.label` of the ``labels`` argument. Any of the
observation conditions (:data:`~spcomapgan.evaluation.semantic_mapping.CONDITIONS`) may be
drawn; the caller chooses which (the stage: ``semantic_mapping.figure_conditions``), since
each one adds a row per home.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import cv2
import numpy as np

from spcomapgan.core import metrics, render
from spcomapgan.core.checks import int_param
from spcomapgan.core.grid import NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.evaluation.semantic_mapping import (
    check_record,
    check_true_names,
    condition_rank,
    evaluated_names,
)
from spcomapgan.evaluation.tables import label, method_rank, score_caption

__all__ = ["figure_maps", "figure_uncertainty"]

_COLORMAP = cv2.COLORMAP_VIRIDIS
"""Colour map of the entropy heat maps and their colour bar."""


def _panels(rows, methods_order: Sequence[str] | None, need_entropy: bool = False):
    """Validated records grouped as ``{(home, condition): {method: record}}`` (sorted) and the methods
    (``methods_order``, then by name).

    Several seeds of one (home, condition, method): the lowest seed is shown.
    """
    if isinstance(rows, Mapping) or not isinstance(rows, Iterable):
        raise ValueError("rows: expected a list of run records")
    recs = [check_record(r, i) for i, r in enumerate(rows)]
    if need_entropy:
        recs = [r for r in recs if r["entropy"] is not None]
        if not recs:
            raise ValueError("rows: no run gives an entropy map")
    if not recs:
        raise ValueError("rows: expected at least one run record")
    shapes = {r["occupancy"].shape for r in recs}
    if len(shapes) != 1:
        raise ValueError(f"rows: all maps of one figure must have the same shape, got {sorted(shapes)}")
    panels: dict[tuple, dict[str, dict]] = {}
    for r in sorted(recs, key=lambda r: r["seed"]):
        panels.setdefault((r["home"], r["condition"]), {}).setdefault(r["method"], r)
    panels = dict(sorted(panels.items(), key=lambda kv: (kv[0][0], condition_rank(kv[0][1]))))
    methods = sorted({r["method"] for r in recs}, key=method_rank(methods_order))
    return panels, methods


def _blank(occ: np.ndarray, cell_px: int, text: str) -> np.ndarray:
    """An empty map of ``occ`` (free cells white) captioned ``text``: a run that is missing."""
    empty = np.full(occ.shape, NO_LABEL, np.int16)
    return render.caption(render.colour_map(occ, empty, 1, cell_px), text)


def figure_maps(rows: Sequence[Mapping], class_names: Sequence[str], true_names: Sequence[str],
                cell_px: int = 4, methods_order: Sequence[str] | None = None,
                labels: Mapping[str, str] | None = None) -> np.ndarray:
    """Semantic maps like the paper's Fig. 5, as a BGR uint8 image.

    One row per (home, condition) of the run records ``rows`` (sorted by home, then by
    condition in :data:`~spcomapgan.evaluation.semantic_mapping.CONDITIONS` order:
    ``all``, ``half``, ``detour_all``, ``detour_half``): the ground truth coloured by class (captioned
    ``h<home> <condition> GT``), then each method's map coloured by the class of its
    predicted place name (``pred_names`` -> the first class of ``true_names`` with that
    name; ``""`` or an unknown name: white), captioned with the word accuracy and the
    method's name (``labels``). Methods in ``methods_order`` order (then by name), one column each
    (a missing run: an empty map captioned ``n/a``); of several seeds the lowest is shown.
    A legend of ``class_names`` closes the sheet (pad 4).
    """
    cell_px = int_param("cell_px", cell_px, 1)
    names = check_true_names(true_names)
    if isinstance(class_names, str) or len(list(class_names)) != len(names):
        raise ValueError(f"class_names: expected {len(names)} class names (one per true name), got {class_names!r}")
    class_names = [str(c) for c in class_names]
    panels, methods = _panels(rows, methods_order)
    L = len(names)
    to_class: dict[str, int] = {}
    for k, n in enumerate(names):
        to_class.setdefault(n, k)
    tiles = []
    for (home, cond), runs in panels.items():
        first = next(iter(runs.values()))
        occ, lab = first["occupancy"], first["labels"]
        if lab.size and int(lab.max()) >= L:
            raise ValueError(f"true_names: {L} names, but class index {int(lab.max())} occurs in labels")
        tiles.append(render.caption(render.colour_map(occ, lab, L, cell_px), f"h{home} {cond} GT"))
        for m in methods:
            r = runs.get(m)
            if r is None:
                tiles.append(_blank(occ, cell_px, f"n/a {label(m, labels)}"))
                continue
            pn = r["pred_names"]
            pred = np.array([to_class.get(x, NO_LABEL) for x in pn.ravel()], np.int16).reshape(pn.shape)
            acc = metrics.word_accuracy(*evaluated_names(r["occupancy"], r["labels"], pn, names))
            tiles.append(render.caption(render.colour_map(r["occupancy"], pred, L, cell_px),
                                        score_caption(acc, m, labels)))
    sheet = render.contact_sheet(tiles, columns=1 + len(methods))
    return render.with_legend(sheet, class_names)


def _heat(occ: np.ndarray, entropy: np.ndarray, vmax: float, cell_px: int) -> np.ndarray:
    """``(G, G)`` entropy in nats as a heat-map tile (``0 .. vmax``), walls dark, outside grey."""
    v = np.nan_to_num(entropy, nan=0.0, posinf=vmax, neginf=0.0)
    v = np.clip(v / vmax, 0.0, 1.0)
    img = cv2.applyColorMap(np.round(v * 255.0).astype(np.uint8), _COLORMAP)
    img[occ == UNKNOWN] = render.UNKNOWN_BGR
    img[occ == OCCUPIED] = render.WALL_BGR
    return cv2.resize(img, None, fx=cell_px, fy=cell_px, interpolation=cv2.INTER_NEAREST)


def _colour_bar(width: int, L: int, vmax: float, height: int = 34) -> np.ndarray:
    """The heat maps' scale, ``0 .. vmax = log L`` nats, as a ``(height, width)`` strip."""
    img = np.full((height, width, 3), 255, np.uint8)
    x0, x1 = 6, max(7, width - 6)
    ramp = np.round(np.linspace(0.0, 255.0, x1 - x0)).astype(np.uint8)[None, :]
    img[4:16, x0:x1] = cv2.applyColorMap(np.repeat(ramp, 12, axis=0), _COLORMAP)
    font, scale, black = cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0)
    right = f"{vmax:.2f} = log {L}"
    (rw, _), _ = cv2.getTextSize(right, font, scale, 1)
    cv2.putText(img, "0", (x0, height - 6), font, scale, black, 1, cv2.LINE_AA)
    cv2.putText(img, right, (max(x0, x1 - rw), height - 6), font, scale, black, 1, cv2.LINE_AA)
    mid = "entropy [nats]"
    (mw, _), _ = cv2.getTextSize(mid, font, scale, 1)
    if width >= rw + mw + 40:
        cv2.putText(img, mid, ((width - mw) // 2, height - 6), font, scale, black, 1, cv2.LINE_AA)
    return img


def figure_uncertainty(rows: Sequence[Mapping], cell_px: int = 4, methods_order: Sequence[str] | None = None,
                       labels: Mapping[str, str] | None = None) -> np.ndarray:
    """Entropy maps of the runs that give one, as a BGR uint8 image.

    One row per (home, condition) (sorted like :func:`figure_maps`), one column per
    method with an ``entropy`` map (a missing run: an empty map captioned ``n/a``): the
    per-cell posterior entropy as a heat map (``cv2.COLORMAP_VIRIDIS``, fixed scale
    ``0 .. log L`` nats with ``L = len(true_names)``; values outside are clipped, NaN
    shown as 0), walls dark, outside grey; captioned with the method's name (``labels``;
    the first of a row with ``h<home> <condition>`` before it). A colour bar
    with its scale closes the sheet (pad 4). ``ValueError`` when no run gives an
    entropy map or the runs disagree on ``L``.
    """
    cell_px = int_param("cell_px", cell_px, 1)
    panels, methods = _panels(rows, methods_order, need_entropy=True)
    Ls = {len(r["true_names"]) for runs in panels.values() for r in runs.values()}
    if len(Ls) != 1:
        raise ValueError(f"rows: runs disagree on the number of classes L = len(true_names): {sorted(Ls)}")
    L = Ls.pop()
    vmax = math.log(L) if L > 1 else 1.0
    tiles = []
    for (home, cond), runs in panels.items():
        occ = next(iter(runs.values()))["occupancy"]
        for j, m in enumerate(methods):
            r = runs.get(m)
            text = f"h{home} {cond} {label(m, labels)}" if j == 0 else label(m, labels)
            if r is None:
                tiles.append(_blank(occ, cell_px, f"n/a {text}"))
            else:
                tiles.append(render.caption(_heat(r["occupancy"], r["entropy"], vmax, cell_px), text))
    sheet = render.contact_sheet(tiles, columns=len(methods))
    return np.vstack([sheet, _colour_bar(sheet.shape[1], L, vmax)])


