"""``spcomapgan map-session``: read a session and its map, map it, write ``OUT_DIR``.

:func:`map_session` reads the session (:func:`spcomapgan.sessions.session.read_session`), the ROS
map (:func:`spcomapgan.ros.mapserver.read_map`) and the torch-free generator
(:func:`spcomapgan.completion.checkpoint_reader.load_session_generator`), maps the session
(:func:`spcomapgan.sessions.mapping.build_semantic_map`, whose docstring describes the steps) and
:func:`write_outputs` writes every output file: the figures, the region tables, the ROS semantic layer
(:func:`spcomapgan.ros.semantic_topics.semantic_layer`), the Nav2 navigation layer (:mod:`spcomapgan.ros.nav2`), the HTML page
(:mod:`spcomapgan.viewer.page`) and the npz ``query`` reads. ``OUT_DIR`` is checked before any
work and replaced as a whole in one rename (:mod:`spcomapgan.sessions.outdir`).
"""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path
from typing import Any, Mapping, Sequence

import cv2
import numpy as np
from tqdm import tqdm

from spcomapgan.completion.checkpoint_reader import load_session_generator
from spcomapgan.concepts.registry import SAMPLERS
from spcomapgan.core import io
from spcomapgan.core.render import caption, colour_map, with_legend
from spcomapgan.ros.mapserver import read_map, write_map
from spcomapgan.ros.nav2 import write_keepout, write_navigation_layer
from spcomapgan.ros.semantic_topics import semantic_layer
from spcomapgan.sessions.files import file_sha256
from spcomapgan.sessions.mapping import build_semantic_map, class_place_words
from spcomapgan.sessions.outdir import check_out_dir, owned_dir
from spcomapgan.sessions.query import display_scale, heat_png
from spcomapgan.sessions.semantic_map import NPZ_NAME, SemanticMap
from spcomapgan.sessions.session import read_session
from spcomapgan.sessions.taught_homes import (is_taught_home, read_taught_home, session_profile, taught_session,
                                              taught_settings, teach_index)
from spcomapgan.viewer.page import HTML_NAME, write_semantic_map_html

log = logging.getLogger(__name__)


def semantic_map_png(smap: SemanticMap, region: np.ndarray, rows: list[dict[str, Any]], title: str) -> np.ndarray:
    """The colour figure: a colour per class, walls dark, region ids at their centroids, legend."""
    win = smap.window
    s = display_scale(win)
    img = colour_map(smap.occupancy[win], smap.labels[win], len(smap.class_names), cell_px=s)
    geo = smap.map_geometry()
    listed = [r for r in rows if r["area_m2"] >= float(smap.meta.get("session_config", {}).get("min_region_m2", 0))]
    for r in listed:
        pr, pc = geo.world_to_pixel(np.array([[r["centroid_x"], r["centroid_y"]]]))
        y, x = (int(pr[0]) - win[0].start) * s + s // 2, (int(pc[0]) - win[1].start) * s + s // 2
        cv2.putText(img, str(r["region"]), (x - 6, y + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    present = sorted({int(k) for k in np.unique(smap.cell_labels) if k >= 0})
    names = [n if i in present else f"({n})" for i, n in enumerate(smap.class_names)]
    return with_legend(caption(img, title), names)


def _region_tables(rows: list[dict[str, Any]], min_area: float, top: int, title: str) -> tuple[list, list, str]:
    listed = [r for r in rows if r["area_m2"] >= min_area]
    small = [r for r in rows if r["area_m2"] < min_area]
    header = ["region", "class", "place_name", "area_m2", "centroid_x", "centroid_y"]
    for i in range(1, top + 1):
        header += [f"word_{i}", f"p_{i}"]
    csv_rows = []
    md = [f"# Regions: {title}", "",
          "| region | class | place name | area (m²) | centroid (x, y) m | most probable words |",
          "|---:|---|---|---:|---|---|"]
    for r in listed:
        words = r["words"][:top]
        row = [r["region"], r["class"], r["place_name"], f"{r['area_m2']:.2f}", f"{r['centroid_x']:.3f}",
               f"{r['centroid_y']:.3f}"]
        for w, p in words:
            row += [w, f"{p:.4f}"]
        row += [""] * (len(header) - len(row))
        csv_rows.append(row)
        wtxt = ", ".join(f"{w} {p:.2f}" for w, p in words)
        md.append(f"| {r['region']} | {r['class'] or '—'} | {r['place_name'] or '—'} | {r['area_m2']:.2f} | "
                  f"({r['centroid_x']:.2f}, {r['centroid_y']:.2f}) | {wtxt} |")
    if small:
        md += ["", f"{len(small)} smaller regions ({sum(r['area_m2'] for r in small):.2f} m² in all, each under "
                   f"{min_area:g} m²) are not listed."]
    return header, csv_rows, "\n".join(md) + "\n"


def write_outputs(out_dir: str | Path, smap: SemanticMap, title: str) -> list[Path]:
    """Write every output file of ``map-session`` into ``out_dir`` (each file atomically;
    the npz last, so ``query`` never sees a half-written map). Returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    min_area, top = smap.region_settings
    region, rows = smap.regions()
    header, csv_rows, md = _region_tables(rows, min_area, top, title)
    io.write_png(out / "semantic_map.png", semantic_map_png(smap, region, rows, title))
    ent = smap.entropy
    io.write_png(out / "uncertainty.png", heat_png(smap, ent, f"posterior entropy (nats): {title}",
                                                   vmax=math.log(max(2, len(smap.class_names)))))
    io.write_csv(out / "regions.csv", header, csv_rows)
    io.write_text(out / "regions.md", md)
    layer, extra = semantic_layer(smap)
    write_map(out / "semantic_map.yaml", layer, smap.resolution, smap.origin, mode="raw",
              image_name="semantic_map_layer.png", extra=extra)
    nav_paths = write_navigation_layer(out, smap, region, rows)  # Nav2: regions yaml, zone mask
    meta = dict(smap.meta)
    meta["regions"] = len(rows)
    meta["regions_listed"] = len(csv_rows)
    io.write_json(out / "session.json", meta)
    for stale in out.glob("where_*.png"):  # answers about the previous map
        stale.unlink()
    write_semantic_map_html(out / HTML_NAME, smap, title, region, rows)
    io.write_npz(out / NPZ_NAME, smap.to_arrays(region))
    return [out / n for n in ("semantic_map.png", "uncertainty.png", "regions.csv", "regions.md",
                              "semantic_map.yaml", "semantic_map_layer.png", "session.json", HTML_NAME, NPZ_NAME)] + nav_paths


def read_session_folder(session_dir, map_yaml=None, trials=None, teach: str | None = None, seed: int = 0):
    """``(session, map yaml)`` of a session folder: a recorded session (SpCoMapping layout or our
    CSV format, :func:`~spcomapgan.sessions.session.read_session`; ``map_yaml`` required) or a
    taught home (:mod:`spcomapgan.sessions.taught_homes`: the positions taught under ``teach``,
    drawn with ``seed``; its own map unless ``map_yaml`` is given)."""
    if is_taught_home(session_dir):
        if trials is not None:
            raise ValueError(f"--trials: a taught home ({session_dir}) has no trials; choose positions with --teach")
        home = read_taught_home(session_dir)
        session = taught_session(home, teach_index(len(home), teach or "all", seed))
        return session, Path(map_yaml) if map_yaml is not None else home.map_yaml
    if teach is not None:
        raise ValueError(f"--teach: only for a taught-home folder (position/ and name/per_100/), not {session_dir}")
    if map_yaml is None:
        raise ValueError(f"--map: required for the session folder {session_dir} (the ROS map_server yaml of the home)")
    return read_session(session_dir, trials), Path(map_yaml)


def map_session(session_dir, map_yaml, checkpoint, out_dir, method: str = "spcomapgan", trials=None, seed: int = 0,
                infer_cfg: Mapping[str, Any] | None = None, session_cfg: Mapping[str, Any] | None = None,
                show_progress: bool = True, keepout: Sequence[str] | None = None,
                teach: str | None = None) -> SemanticMap:
    """``spcomapgan map-session``: read, map, write ``out_dir``; returns the :class:`SemanticMap`.

    ``out_dir`` is checked before any work and replaced as a whole in one rename
    (:mod:`spcomapgan.sessions.outdir`); ``keepout`` names classes for a Nav2 keep-out mask
    written with the rest. ``map_yaml`` may be ``None`` for a taught home (its own map), whose
    taught positions ``teach`` chooses (:func:`read_session_folder`). ``session.profile`` says
    which settings map the session (:func:`~spcomapgan.sessions.taught_homes.session_profile`;
    ``auto``: the taught-homes settings, :func:`~spcomapgan.sessions.taught_homes.taught_settings`,
    for a taught home and a teaching); ``meta["profile"]`` records the choice and why.
    """
    if method not in SAMPLERS:
        raise ValueError(f"--method: expected one of {', '.join(SAMPLERS)}, got {method!r}")
    if infer_cfg is None:
        raise ValueError("infer_cfg: the method hyperparameters (the `infer` section of the configuration)")
    check_out_dir(out_dir, legacy=(NPZ_NAME, "session.json"))
    t0 = time.perf_counter()
    with tqdm(total=5, desc="read session", unit="step", disable=not show_progress) as bar:
        session, map_yaml = read_session_folder(session_dir, map_yaml, trials, teach, seed)
        occ_map = read_map(map_yaml)
        generator, ck_meta = load_session_generator(checkpoint, int(infer_cfg.get("torch_threads", 1)))
        session_cfg = dict(session_cfg or {})
        profile, why = session_profile(session, class_place_words(ck_meta["class_names"], session_cfg.get("aliases")),
                                       session_cfg.get("profile", "auto"), session_cfg.get("teaching_share", 0.9))
        log.info("%s: mapped with the %s settings (%s)", session.source, profile, why)
        if profile == "taught":
            session_cfg = taught_settings(session_cfg)
        bar.update(1)
        smap = build_semantic_map(session, occ_map, generator, ck_meta["class_names"], method, infer_cfg,
                                  session_cfg, seed, progress=bar)
        smap.meta["profile"] = {"profile": profile, "why": why}
        smap.meta["checkpoint"] = {"path": str(checkpoint), "sha256": file_sha256(checkpoint),
                                   "grid_size": int(ck_meta["grid_size"]), "class_names": list(ck_meta["class_names"])}
        bar.set_description("write outputs")
        home = Path(str(session.source)).name or str(session.source)
        if session.fmt == "spcotmhp":
            smap.meta["teach"] = teach or "all"
            what = f"taught {smap.meta['teach']} ({len(session.word_xy)} positions)"
        else:
            what = "trials " + " ".join(str(t) for t in smap.meta["trials"])
        with owned_dir(out_dir, "map-session") as tmp:
            write_outputs(tmp, smap, f"{home}, {method}, {what}, seed {seed}")
            if keepout is not None:
                write_keepout(tmp, smap, keepout)
        bar.update(1)
    smap.meta["total_seconds"] = round(time.perf_counter() - t0, 3)
    return smap
