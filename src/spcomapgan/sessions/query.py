"""``spcomapgan query --where WORD`` and the heat-map figure it draws, from a saved semantic map.

Light on purpose: numpy, scipy.ndimage, OpenCV and the semantic map's own modules, no torch,
Lightning or scikit-learn (``tests/test_cli_startup.py`` checks), so that answering from an
``OUT_DIR`` takes a fraction of a second. :mod:`spcomapgan.sessions.mapping` (map-session)
draws its uncertainty figure with the same :func:`heat_png` and re-exports :func:`where_word`.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Sequence

import cv2
import numpy as np

from spcomapgan.core import io
from spcomapgan.core.grid import OCCUPIED, UNKNOWN
from spcomapgan.core.render import UNKNOWN_BGR, WALL_BGR, caption
from spcomapgan.sessions.outdir import check_writable_result
from spcomapgan.sessions.semantic_map import SemanticMap, most_probable_regions


def display_scale(window: tuple[slice, slice], target_px: int = 640) -> int:
    """Integer upscaling that brings the longer side of ``window`` near ``target_px`` pixels."""
    side = max(window[0].stop - window[0].start, window[1].stop - window[1].start)
    return max(1, int(round(target_px / max(1, side))))


def heat_png(smap: SemanticMap, values: np.ndarray, title: str, vmax: float | None = None,
             markers: Sequence[tuple[float, float, str]] = ()) -> np.ndarray:
    """A heat map of per-pixel ``values`` (``(H, W)``, NaN = none) over the crop, walls dark, scale bar;
    ``markers``: ``(x, y, text)`` in metres, drawn as a cross with its text."""
    win = smap.window
    s = display_scale(win)
    v = values[win].astype(np.float64)
    occ = smap.occupancy[win]
    top = float(np.nanmax(v)) if vmax is None and np.isfinite(v).any() else float(vmax or 1.0)
    top = top if top > 0 else 1.0
    u8 = np.clip(np.nan_to_num(v / top, nan=0.0) * 255, 0, 255).astype(np.uint8)
    img = cv2.applyColorMap(u8, cv2.COLORMAP_VIRIDIS)
    img[~np.isfinite(v)] = (255, 255, 255)
    img[occ == UNKNOWN] = UNKNOWN_BGR
    img[occ == OCCUPIED] = WALL_BGR
    img = cv2.resize(img, None, fx=s, fy=s, interpolation=cv2.INTER_NEAREST)
    geo = smap.map_geometry()
    for x, y, text in markers:
        pr, pc = geo.world_to_pixel(np.array([[x, y]]))
        py, px = (int(pr[0]) - win[0].start) * s + s // 2, (int(pc[0]) - win[1].start) * s + s // 2
        cv2.drawMarker(img, (px, py), (0, 0, 255), cv2.MARKER_CROSS, 14, 2)
        cv2.putText(img, text, (px + 8, py - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 255), 1, cv2.LINE_AA)
    bar = np.full((28, img.shape[1], 3), 255, np.uint8)
    ramp = cv2.applyColorMap(np.linspace(0, 255, max(2, img.shape[1] - 120)).astype(np.uint8)[None], cv2.COLORMAP_VIRIDIS)
    bar[4:16, 60 : 60 + ramp.shape[1]] = ramp[0][None]
    cv2.putText(bar, "0", (40, 15), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(bar, f"{top:.3g}", (64 + ramp.shape[1], 15), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([caption(img, title), bar])


ASK_SPREAD_M = 1.5


def ask_positions(smap: SemanticMap, n: int, spread_m: float = ASK_SPREAD_M) -> list[dict[str, Any]]:
    """Where to ask a person for the place name next (``spcomapgan query --ask N``): up to ``n``
    positions, greedily the map's most uncertain cells (highest posterior entropy, ties by cell
    index) farther than ``spread_m`` metres from every hearing of a place name and from each earlier
    pick; fewer when no cell is left that far. A cell's position is its pixel nearest the centroid
    of its pixels (a free position of the map). Rows: ``x``, ``y`` (metres, map frame),
    ``entropy`` (nats), ``place_name`` (the map's answer there, :meth:`SemanticMap.place_names_at`)
    and ``heard_m`` (:meth:`SemanticMap.provenance_at`). Chosen on the shared taught homes:
    benchmarks/LOG.md, "Where to ask"."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"ask: expected a number of positions >= 1, got {n!r}")
    if not (isinstance(spread_m, (int, float)) and np.isfinite(spread_m) and spread_m >= 0):
        raise ValueError(f"spread: expected metres >= 0, got {spread_m!r}")
    rr, cc = np.nonzero(smap.source >= 0)
    if rr.size == 0:
        return []
    cells, inv = np.unique(smap.source[rr, cc], return_inverse=True)
    px = smap.map_geometry().pixel_to_world(rr, cc)
    count = np.bincount(inv).astype(np.float64)
    centre = np.column_stack([np.bincount(inv, px[:, 0]), np.bincount(inv, px[:, 1])]) / count[:, None]
    off = ((px - centre[inv]) ** 2).sum(axis=1)
    nearest = np.lexsort((off, inv))[np.r_[0, np.cumsum(np.bincount(inv))[:-1]]]  # per cell, its pixel nearest
    xy = px[nearest]
    entropy = np.nan_to_num(smap.cell_entropy.reshape(-1)[cells].astype(np.float64), nan=-np.inf)
    heard_m = smap.provenance_at(xy)[1]
    far = heard_m.copy()  # from every hearing and, as picks come, from each of them
    picks: list[int] = []
    for _ in range(n):  # n picks, each a vectorised pass over the cells
        left = np.flatnonzero(far > spread_m)
        if left.size == 0:
            break
        j = int(left[np.argmax(entropy[left])])
        picks.append(j)
        far = np.minimum(far, np.sqrt(((xy - xy[j]) ** 2).sum(axis=1)))
    if not picks:
        return []
    at = xy[picks]
    return [{"x": float(x), "y": float(y), "entropy": float(e), "place_name": str(name), "heard_m": float(m)}
            for (x, y), e, name, m in zip(at, entropy[picks], smap.place_names_at(at), heard_m[picks])]


def where_word(out_dir: str | Path, word: str) -> tuple[Path, list[dict[str, Any]]]:
    """``spcomapgan query --where WORD``: the heat map ``where_<WORD>.png`` of ``p(WORD | position)``
    and the regions where the word is most probable (``p`` at least half the best region's),
    best first; each row carries ``p`` besides the region fields. ``out_dir`` must be writable
    (checked before the work); the PNG is written atomically."""
    smap = SemanticMap.load(out_dir)  # names a folder that holds no map
    check_writable_result(out_dir)
    j = smap.word_index(word)
    _, rows = smap.regions()
    chosen = [{**r, "p": p} for r, p in most_probable_regions(rows, [smap.vocabulary[j]], smap.region_settings[0])[0]]
    p_px = np.where(smap.source >= 0, smap.word_probs[np.maximum(smap.source, 0), j], np.nan)
    img = heat_png(smap, p_px, f"p({smap.vocabulary[j]} | position); regions " +
                   ", ".join(str(r["region"]) for r in chosen),
                   markers=[(r["centroid_x"], r["centroid_y"], str(r["region"])) for r in chosen])
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", smap.vocabulary[j]) or "word"
    path = Path(out_dir) / f"where_{safe}.png"
    io.write_png(path, img)
    return path, chosen
