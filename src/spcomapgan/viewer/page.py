"""``OUT_DIR/semantic_map.html``: one self-contained page to look at a mapped session.

The page (written by :func:`write_semantic_map_html`, called from
:func:`spcomapgan.commands.map_session.write_outputs`) needs no server and loads nothing: its
script and style are inline (``page.js`` and ``page.css`` next to this module) and the
map is drawn on a canvas from JSON embedded in the page. It shows

* the semantic map of the crop (the window of :func:`~spcomapgan.commands.map_session.semantic_map_png`),
  a colour per class as in ``semantic_map.png`` (:func:`spcomapgan.core.render.class_colours`),
  walls dark, outside grey, each listed region (area at least ``session.min_region_m2``)
  labelled at its centroid with its id, class and place name, and a legend;
* on hover, in a panel beside the map (the pixel marked on the map), the grid cell behind
  the pixel: its ``top_words`` most probable words with ``p(word | cell)``, its posterior
  entropy (nats), class, place name, region, the pixel centre's map-frame ``x, y`` in
  metres, and where ``query --positions`` takes its answer there (a name heard within the naming
  gate, or the map's; :meth:`~spcomapgan.sessions.semantic_map.SemanticMap.provenance_at`);
* the session vocabulary as a list: choosing a word draws ``p(word | position)`` as
  :func:`~spcomapgan.sessions.query.where_word` does (viridis, ``0`` to the crop's
  maximum) and lists the regions where the word is most probable (the rule of
  ``query --where``: ``p(word | region)`` at least half the best listed region's), marked
  on the map.

**What is embedded**: per window pixel one code (uint16, uint32 past 65,532 cells; ``0``
outside, ``1`` wall, ``2`` free without a cell, ``3 + c`` = the ``c``-th used cell),
base64; per used cell (the grid cells behind the window's pixels) its flat grid index,
class, place name, entropy (the 3 decimals shown), region, the ids of its
``k = top_words`` top words (ranked on the float32 ``word_probs``, so the page's order is
the map's) and the whole ``p(word | cell)`` row quantised to uint16 (``round(p * 65535)``,
base64); per region its class, place name, area and centroid; per word the regions of its
``query --where`` answer; the hearings of place names and the naming gates (:func:`hearing_data`).
room1dk5 (36,864 window pixels, 2,001 used cells, 14 words, 42 hearings): 258 kB, 98 kB of it
the pixel index, 75 kB the word table and 4 kB the hearings. Binary blocks are base64url
(no ``/``) and the JSON escapes ``<``, ``>`` and ``&``, so the file holds no URL, no ``//``
and no ``</script>`` inside data. The bytes depend only on the map (no timings, no dates)
and the file is written atomically.
"""

from __future__ import annotations

import base64
import html
import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from spcomapgan.core import io
from spcomapgan.core.grid import FREE, OCCUPIED
from spcomapgan.core.render import UNKNOWN_BGR, UNLABELLED_BGR, WALL_BGR, class_colours
from spcomapgan.viewer.headless import HeadlessPage
from spcomapgan.sessions.semantic_map import POOL_M, TIMING_KEYS, SemanticMap, most_probable_regions

__all__ = ["HTML_NAME", "READY", "hearing_data", "page_data", "screenshot_page", "semantic_map_html",
           "where_regions", "write_semantic_map_html"]

HTML_NAME = "semantic_map.html"
CODE_OUTSIDE, CODE_WALL, CODE_FREE, CODE_CELL0 = 0, 1, 2, 3
PROB_LEVELS = 65535
TARGET_PX = 640  # the page draws the crop about this wide, like semantic_map.png
READY = "window.spcoViewer && window.spcoViewer.ready"  # true once the page has drawn


def _b64(array: np.ndarray) -> str:
    """base64url (``-``, ``_``, no padding) of an array's little-endian bytes."""
    a = np.ascontiguousarray(array)
    if a.dtype.byteorder == ">" or (a.dtype.byteorder == "=" and np.little_endian is False):
        a = a.byteswap().view(a.dtype.newbyteorder("<"))
    return base64.urlsafe_b64encode(a.tobytes()).decode("ascii").rstrip("=")


def _rgb(bgr) -> list[int]:
    return [int(v) for v in tuple(bgr)[::-1]]


def where_regions(rows: list[dict[str, Any]], vocabulary: list[str], min_area: float) -> list[list[list]]:
    """Per word of ``vocabulary``: ``[[region id, p], ...]`` (``p`` to 4 decimals), the regions
    :func:`~spcomapgan.sessions.semantic_map.most_probable_regions` names, as
    :func:`~spcomapgan.sessions.query.where_word` does. ``rows``: :meth:`SemanticMap.regions`' rows."""
    return [[[int(r["region"]), round(float(p), 4)] for r, p in per_word]
            for per_word in most_probable_regions(rows, vocabulary, min_area)]


def page_data(smap: SemanticMap, title: str, region: np.ndarray | None = None,
              rows: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The JSON the page draws from (see the module docstring for the fields).

    ``region``, ``rows``: :meth:`SemanticMap.regions` when already computed.
    """
    if region is None or rows is None:
        region, rows = smap.regions()
    min_area, top = smap.region_settings
    win = smap.window
    h, w = win[0].stop - win[0].start, win[1].stop - win[1].start
    if h <= 0 or w <= 0:
        raise ValueError("the semantic map's crop lies off its map: nothing to draw")
    scale = max(1, round(TARGET_PX / max(h, w)))
    occ = smap.occupancy[win]
    src = smap.source[win].astype(np.int64)
    used = np.unique(src[src >= 0])  # (m,) flat grid cells behind the window's pixels
    code = np.full((h, w), CODE_OUTSIDE, np.int64)
    code[occ == OCCUPIED] = CODE_WALL
    code[occ == FREE] = CODE_FREE
    code[src >= 0] = CODE_CELL0 + np.searchsorted(used, src[src >= 0])
    dtype = np.uint16 if CODE_CELL0 + used.size <= np.iinfo(np.uint16).max else np.uint32

    V = len(smap.vocabulary)
    probs = smap.word_probs[used].astype(np.float32)  # (m, V)
    top_ids = np.argsort(-probs, axis=1, kind="stable")[:, :top]
    quantised = np.clip(np.rint(probs.astype(np.float64) * PROB_LEVELS), 0, PROB_LEVELS).astype(np.uint16)
    names, name_index = np.unique(np.asarray(smap.cell_names, dtype=str).reshape(-1)[used], return_inverse=True)
    cell_region = np.zeros(used.size, np.int64)
    rr, cc = np.nonzero(src >= 0)
    cell_region[np.searchsorted(used, src[rr, cc])] = np.maximum(region[win][rr, cc], 0)

    geo = smap.map_geometry()
    regions = []
    for r in rows:
        pr, pc = geo.world_to_pixel(np.array([[r["centroid_x"], r["centroid_y"]]]))
        regions.append({
            "id": int(r["region"]), "class": r["class"], "place_name": r["place_name"],
            "area_m2": round(float(r["area_m2"]), 3), "x": round(float(r["centroid_x"]), 3),
            "y": round(float(r["centroid_y"]), 3), "row": int(pr[0]) - win[0].start,
            "col": int(pc[0]) - win[1].start, "listed": bool(r["area_m2"] >= min_area),
        })
    present = {int(k) for k in np.unique(smap.cell_labels) if k >= 0}
    colours = class_colours(len(smap.class_names))
    viridis = cv2.applyColorMap(np.arange(256, dtype=np.uint8)[None], cv2.COLORMAP_VIRIDIS)[0, :, ::-1]
    f = smap.frame
    meta = {k: v for k, v in smap.meta.items() if k not in TIMING_KEYS}
    return {
        "title": str(title),
        "summary": _summary(meta, f, V),
        "window": {"row0": win[0].start, "col0": win[1].start, "height": h, "width": w, "scale": scale},
        "map": {"height": int(smap.occupancy.shape[0]), "width": int(smap.occupancy.shape[1]),
                "resolution": float(smap.resolution), "origin": [float(v) for v in smap.origin]},
        "grid": {"size": f.grid_size, "block": f.block, "row0": f.row0, "col0": f.col0, "cell_m": round(f.cell_m, 6)},
        "classes": [{"name": n, "rgb": _rgb(colours[i]), "present": i in present}
                    for i, n in enumerate(smap.class_names)],
        "colours": {"wall": _rgb(WALL_BGR), "outside": _rgb(UNKNOWN_BGR), "unlabelled": _rgb(UNLABELLED_BGR),
                    "viridis": _b64(viridis.astype(np.uint8))},
        "vocabulary": list(smap.vocabulary),
        "place_names": [str(n) for n in names],
        "pixels": {"dtype": np.dtype(dtype).name, "codes": _b64(code.astype(dtype))},
        "cells": {
            "index": used.astype(int).tolist(),
            "label": smap.cell_labels.reshape(-1)[used].astype(int).tolist(),
            "name": name_index.astype(int).tolist(),
            "entropy": [round(float(e), 3) if math.isfinite(e) else None for e in smap.cell_entropy.reshape(-1)[used]],
            "region": cell_region.astype(int).tolist(),
            "top_k": top,
            "top": top_ids.reshape(-1).astype(int).tolist(),
            "probs": _b64(quantised),
            "prob_levels": PROB_LEVELS,
        },
        "regions": regions,
        "where": where_regions(rows, list(smap.vocabulary), min_area),
        "hearings": hearing_data(smap),
    }


def hearing_data(smap: SemanticMap) -> dict[str, Any]:
    """Where place names were heard, for the hover's line on where the answer comes from
    (:meth:`SemanticMap.provenance_at`, by :meth:`SemanticMap.gated_shares`' rule): the place names
    (``names``, the vocabulary's name columns), each name's gate in metres (``gates_m``; none when the
    map has no gate), and per hearing with a place name its position ``xy`` (metres, exact) and its
    names' ``shares``; hearings within ``pool_m`` of the nearest one pool."""
    shares, xy = smap.place_name_hearings()
    return {"names": [str(smap.vocabulary[c]) for c in smap.name_columns],
            "gates_m": smap.name_gate_radii.tolist() if smap.name_gate_m > 0 else [],
            "pool_m": POOL_M, "xy": xy.tolist(), "shares": shares.tolist()}


def _summary(meta: dict[str, Any], frame, n_words: int) -> str:
    """One line about the run: method, seed, trials, grid, vocabulary, checkpoint."""
    parts = []
    if "method" in meta:
        parts.append(f"method {meta['method']}")
    if "seed" in meta:
        parts.append(f"seed {meta['seed']}")
    if meta.get("trials"):
        parts.append("trials " + " ".join(str(t) for t in meta["trials"]))
    parts.append(f"grid {frame.grid_size}\u00d7{frame.grid_size}, {frame.cell_m:.3g} m per cell")
    parts.append(f"{n_words} words")
    sha = (meta.get("checkpoint") or {}).get("sha256")
    if sha:
        parts.append(f"checkpoint sha256 {sha[:12]}")
    return " \u00b7 ".join(parts)


def _json_for_script(obj: Any) -> str:
    """JSON safe inside ``<script>``: sorted keys, ASCII, ``<``, ``>``, ``&`` escaped; no NaN."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _asset(name: str) -> str:
    return resources.files("spcomapgan.viewer").joinpath(name).read_text(encoding="utf-8")


def semantic_map_html(smap: SemanticMap, title: str, region: np.ndarray | None = None,
                      rows: list[dict[str, Any]] | None = None) -> str:
    """The page's text (see the module docstring)."""
    data = page_data(smap, title, region, rows)
    esc = html.escape
    legend = "\n".join(
        f'<li><span class="swatch" style="background:rgb({c["rgb"][0]},{c["rgb"][1]},{c["rgb"][2]})"></span>'
        f'{esc(c["name"]) if c["present"] else "(" + esc(c["name"]) + ")"}</li>' for c in data["classes"])
    words = "\n".join(f'<li><button type="button" data-word="{esc(w, quote=True)}" aria-pressed="false">{esc(w)}'
                      f'</button></li>' for w in data["vocabulary"])
    w = data["window"]
    width, height = w["width"] * w["scale"], w["height"] * w["scale"]
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{esc(data["title"])}</title>
<style>
{_asset("page.css")}</style>
</head>
<body>
<header>
<h1>{esc(data["title"])}</h1>
<p id="summary">{esc(data["summary"])}</p>
</header>
<main>
<section id="mapbox" style="width:{width + 2}px">
<div id="stage" style="width:{width}px;height:{height}px">
<canvas id="map" width="{width}" height="{height}"></canvas>
<canvas id="hover" width="{width}" height="{height}"></canvas>
</div>
<div id="colourbar" hidden><span>0</span><canvas id="ramp" width="256" height="12"></canvas><span id="ramp-max"></span></div>
<ul id="legend">
{legend}
</ul>
<p class="note">Choose a word on the right: where it is likely, p(word | position), and the regions where
it is most probable (as <code>spcomapgan query --where WORD</code>).</p>
</section>
<aside>
<h2>At the cursor</h2>
<div id="info"><p id="tip-idle">Hover the map: the grid cell behind the pixel, whether a place name was heard
there or the map answers, its most probable words with p(word | cell), its entropy, and the position in
metres (map frame).</p><div id="tip" hidden></div></div>
<h2>Words</h2>
<ul id="words">
<li><button type="button" data-word="" aria-pressed="true" class="classes">classes (no word)</button></li>
{words}
</ul>
<div id="where"></div>
</aside>
</main>
<script type="application/json" id="spco-data">{_json_for_script(data)}</script>
<script>
{_asset("page.js")}</script>
</body>
</html>
"""


def write_semantic_map_html(path: str | Path, smap: SemanticMap, title: str, region: np.ndarray | None = None,
                            rows: list[dict[str, Any]] | None = None) -> Path:
    """Write :func:`semantic_map_html` to ``path`` atomically; returns ``path``."""
    path = Path(path)
    io.write_text(path, semantic_map_html(smap, title, region, rows))
    return path



def screenshot_page(html_path: str | Path, hover_xy: tuple[float, float] | None = None, word: str | None = None,
                    width: int = 1280, height: int = 900, crop: bool = True, timeout_s: float = 30.0) -> bytes:
    """PNG bytes of ``semantic_map.html`` in headless Chromium (:class:`HeadlessPage`).

    ``word``: click that word of the list first (its ``p(word | position)`` overlay);
    ``hover_xy``: then move the mouse onto that map-frame point (metres), default the
    centroid of region 1 (none when the map has no region). ``crop``: cut the empty margin
    right of and below the page's content (else the whole ``width x height`` viewport).
    Raises ``FileNotFoundError`` when there is no Chromium, ``ValueError`` for a word not
    in the page's vocabulary.
    """
    path = Path(html_path)
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: run `spcomapgan map-session ... --out {path.parent}` first")
    with HeadlessPage(width, height, timeout_s) as page:
        page.open(path)
        page.wait_for(READY)
        if word is not None:
            box = page.evaluate(f"(function () {{ var b = Array.prototype.find.call(document.querySelectorAll("
                                f"'#words button'), function (e) {{ return e.getAttribute('data-word') === "
                                f"{json.dumps(word)}; }}); if (!b) return null; var r = b.getBoundingClientRect();"
                                " return [r.left + r.width / 2, r.top + r.height / 2]; }())")
            if box is None:
                raise ValueError(f"--word {word!r}: not in the vocabulary of {path}")
            page.click(*box)
            page.wait_for(f"window.spcoViewer.word() === {json.dumps(word)}")
        if hover_xy is None:
            hover_xy = page.evaluate("(function () { var r = JSON.parse(document.getElementById('spco-data')"
                                     ".textContent).regions; return r.length ? [r[0].x, r[0].y] : null; }())")
        if hover_xy is not None:
            row, col = page.evaluate(f"window.spcoViewer.pixelOf({float(hover_xy[0])!r}, {float(hover_xy[1])!r})")
            point = page.evaluate(f"window.spcoViewer.clientPoint({int(row)}, {int(col)})")
            page.mouse_move(point["x"], point["y"])
        clip = None
        if crop:
            box = page.evaluate("window.spcoViewer.contentBox()")
            clip = {"x": 0, "y": 0, "width": min(width, box["width"]), "height": min(height, box["height"])}
        return page.screenshot(clip)
