"""Read and write ROS ``map_server`` occupancy maps (a ``.yaml`` file plus a ``.pgm``/``.png`` image).

This is how a robot's recorded map comes in, and how a semantic layer goes back out in
a form a robot can load (ROS1 ``map_server`` / ROS2 ``nav2_map_server``).

The yaml keys are ``image`` (relative to the yaml's folder, or absolute), ``resolution``
(metres per pixel), ``origin`` ``[x, y, yaw]``, ``negate`` (0/1), ``occupied_thresh``,
``free_thresh`` and the optional ``mode`` (``trinary`` by default, ``scale`` or ``raw``).
Any other key is kept and ignored (semantic layers add a class legend, for example). Numbers
may be written as strings (``resolution: 1e-9`` is a string to PyYAML, a double to ROS's
yaml-cpp); ``resolution`` must lie in ``[MIN_RESOLUTION_M, MAX_RESOLUTION_M]`` (0.001 to
100 m per pixel) and the origin's x, y within ``MAX_ORIGIN_M``, so that the grid fitted over
the map stays a bounded allocation.

How a pixel becomes a cell state (:data:`~spcomapgan.core.grid.FREE` / ``OCCUPIED`` / ``UNKNOWN``):

* ``trinary`` and ``scale``: the grey value ``v`` (colour images: the mean of the colour
  channels, alpha ignored) gives ``p = (255 - v) / 255`` (``p = v / 255`` when
  ``negate: 1``); ``p > occupied_thresh`` is occupied, ``p < free_thresh`` is free and
  anything between is unknown. ``scale`` would give intermediate occupancy percentages in
  ROS; with only three states here they are unknown. Beware: in ``trinary`` mode ROS1
  map_server and nav2 average an alpha channel *in* with the colours, so an opaque RGBA
  205 reads as free there; :func:`write_map` writes greyscale PNGs, which avoids this.
* ``raw``: ``v`` itself is the occupancy in percent; ``v > 100`` (255 is ``-1``) is unknown,
  ``v / 100 >= occupied_thresh`` occupied, ``v / 100 <= free_thresh`` free, the rest
  unknown. ``negate`` is not applied to raw values (as in nav2; ROS1 applies it, which is
  why :func:`write_map` refuses ``negate: 1`` with ``mode: raw``).

Geometry: image row 0 is the *top* of the map. ``origin`` is the world pose of the
lower-left corner of the lower-left pixel, so pixel ``(r, c)`` has its centre at
map-frame ``((c + 0.5) * res, (H - 1 - r + 0.5) * res)``, which is then rotated by
``yaw`` and translated by ``(x, y)`` into the world frame.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any, Mapping

import cv2
import numpy as np
import yaml

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.core.io import write_bytes, write_png, write_text
from spcomapgan.sessions.occupancy import (  # noqa: F401  (MapError, OccupancyMap: what read_map gives)
    MAX_ORIGIN_M, MAX_RESOLUTION_M, MIN_RESOLUTION_M, MapError, OccupancyMap, _as_number, check_origin, check_resolution,
)

MODES = ("trinary", "scale", "raw")
REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
STANDARD_KEYS = ("image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")


# map_server's trinary colours (what ``map_saver`` writes), indexed by cell state.
TRINARY_FREE = 254
TRINARY_OCCUPIED = 0
TRINARY_UNKNOWN = 205
_TRINARY_LUT = np.zeros(3, dtype=np.uint8)
_TRINARY_LUT[[FREE, OCCUPIED, UNKNOWN]] = [TRINARY_FREE, TRINARY_OCCUPIED, TRINARY_UNKNOWN]


def _check_negate(source, value) -> int:
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return int(value)
    if isinstance(value, str) and value.strip() in ("0", "1"):  # as yaml-cpp reads a quoted 0 / 1
        return int(value.strip())
    raise MapError(source, "negate", f"expected 0 or 1, got {value!r}")


def _check_thresholds(source, occupied, free) -> tuple[float, float]:
    values = []
    for name, value in (("occupied_thresh", occupied), ("free_thresh", free)):
        v = _as_number(value)
        if v is None or not (0.0 <= v <= 1.0):
            raise MapError(source, name, f"expected a number in [0, 1], got {value!r}")
        values.append(v)
    occupied, free = values
    if free >= occupied:
        raise MapError(source, "free_thresh", f"must be < occupied_thresh ({occupied!r}), got {free!r}")
    return occupied, free


def _check_mode(source, value) -> str:
    if not isinstance(value, str) or value not in MODES:
        raise MapError(source, "mode", f"expected one of {', '.join(MODES)}, got {value!r}")
    return value


# --------------------------------------------------------------------------- reading


def _load_yaml(yaml_path) -> dict:
    path = Path(yaml_path)
    if not path.is_file():
        raise MapError(path, None, "map yaml file not found")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MapError(path, None, f"not parseable as YAML ({first})") from exc
    if not isinstance(doc, dict):
        raise MapError(path, None, f"expected a mapping of map_server keys, got {type(doc).__name__}")
    for key in REQUIRED_KEYS:
        if key not in doc:
            raise MapError(path, key, "required key missing")
    return doc


def _parse(yaml_path) -> tuple[dict, dict]:
    """The raw yaml mapping and its validated standard fields (``image`` as a resolved Path)."""
    path = Path(yaml_path)
    doc = _load_yaml(path)
    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise MapError(path, "image", f"expected a non-empty file path, got {image!r}")
    occupied, free = _check_thresholds(path, doc["occupied_thresh"], doc["free_thresh"])
    fields = {
        # map_server resolves a relative image path against the yaml's folder, not the cwd.
        "image": Path(image) if os.path.isabs(image) else path.parent / image,
        "resolution": check_resolution(path, doc["resolution"]),
        "origin": check_origin(path, doc["origin"]),
        "negate": _check_negate(path, doc["negate"]),
        "occupied_thresh": occupied,
        "free_thresh": free,
        "mode": _check_mode(path, doc.get("mode", "trinary")),
    }
    return doc, fields


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_NETPBM_CHANNELS = {b"P5": 1, b"P6": 3}  # binary PGM, PPM


def _netpbm_header(head: bytes) -> tuple[int, int, int, int] | None:
    """``(width, height, maxval, raster offset)`` of the header ``head`` after a PGM/PPM magic; None if not one."""
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 3:
        while head[pos:pos + 1].isspace():
            pos += 1
        if head[pos:pos + 1] == b"#":  # a comment, to the end of its line
            end = head.find(b"\n", pos)
            if end < 0:
                return None
            pos = end + 1
            continue
        end = pos
        while end < len(head) and not head[end:end + 1].isspace() and head[end:end + 1] != b"#":
            end += 1
        if end == pos or end >= len(head):
            return None
        tokens.append(head[pos:end])
        pos = end
    if not all(t.isdigit() for t in tokens):
        return None
    return int(tokens[0]), int(tokens[1]), int(tokens[2]), pos + 1  # one whitespace byte ends the header


def _check_image_bytes(source, image_path: Path) -> None:
    """A binary PGM/PPM whose header promises more pixel data than the file holds: named before decoding."""
    size = image_path.stat().st_size
    with open(image_path, "rb") as f:
        head = f.read(4096)
    channels = _NETPBM_CHANNELS.get(head[:2])
    header = _netpbm_header(head[2:]) if channels else None
    if header is None:
        return
    w, h, maxval, offset = header
    kind = "PGM" if channels == 1 else "PPM"
    if w < 1 or h < 1 or not 1 <= maxval <= 65535:
        raise MapError(source, "image", f"bad {kind} header ({w}x{h} pixels, maxval {maxval}): {image_path}")
    need = w * h * channels * (1 if maxval < 256 else 2)
    have = size - 2 - offset
    if have < need:
        raise MapError(source, "image", f"image file truncated: its {kind} header says {w}x{h} pixels "
                                        f"({need} bytes of pixel data) but the file holds {max(have, 0)}: {image_path}")


@contextlib.contextmanager
def _opencv_quiet():
    """No ``[ERROR:0@...]`` lines of OpenCV's own on stderr while we read: our message says what is wrong."""
    log = getattr(getattr(cv2, "utils", None), "logging", None)
    if log is None or not hasattr(log, "setLogLevel"):
        yield
        return
    previous = log.getLogLevel()
    log.setLogLevel(log.LOG_LEVEL_SILENT)
    try:
        yield
    finally:
        log.setLogLevel(previous)


def _read_grey(source, image_path: Path) -> np.ndarray:
    """The ``(H, W)`` float64 grey values (0..255) map_server sees in ``image_path``."""

    if not image_path.is_file():
        raise MapError(source, "image", f"image file not found: {image_path}")
    if image_path.stat().st_size == 0:
        raise MapError(source, "image", f"image file is empty (0 bytes): {image_path}")
    _check_image_bytes(source, image_path)
    with _opencv_quiet():
        img = cv2.imread(str(image_path), cv2.IMREAD_UNCHANGED)
    if img is None or img.size == 0:
        with open(image_path, "rb") as f:
            head = f.read(8)
        if head.startswith(_PNG_SIGNATURE):
            why = "a PNG that is truncated or corrupt"
        elif head[:2] in (b"P2", b"P5", b"P3", b"P6"):
            why = "a PGM/PPM whose pixel data is truncated or corrupt"
        else:
            why = "not a PGM/PNG image?"
        raise MapError(source, "image", f"image file unreadable ({why}): {image_path}")
    if img.dtype != np.uint8:
        # map_server maps 0..255; a 16-bit image has no agreed meaning there.
        raise MapError(source, "image", f"expected an 8-bit image, got {img.dtype} in {image_path}")
    if img.ndim == 2:
        return img.astype(np.float64)
    channels = img.shape[2]
    if channels == 1:
        return img[:, :, 0].astype(np.float64)
    if channels == 2:  # grey + alpha
        return img[:, :, 0].astype(np.float64)
    # Mean of the colour channels; the alpha channel (4th) is ignored.
    return img[:, :, :3].astype(np.float64).mean(axis=2)


def _classify(grey: np.ndarray, fields: dict) -> np.ndarray:
    """Cell states ``(H, W)`` int8 from grey values ``(H, W)`` under the yaml's mode."""
    occupied, free = fields["occupied_thresh"], fields["free_thresh"]
    occ = np.full(grey.shape, UNKNOWN, dtype=np.int8)
    if fields["mode"] == "raw":
        # Compare v / 100 rather than v against thresh * 100: 0.65 * 100 != 65 in floats.
        known = grey <= 100
        p = grey / 100.0
        occ[known & (p >= occupied)] = OCCUPIED
        occ[known & (p <= free)] = FREE
        return occ
    p = grey / 255.0 if fields["negate"] else (255.0 - grey) / 255.0
    occ[p > occupied] = OCCUPIED
    occ[p < free] = FREE
    return occ


def read_map(yaml_path) -> OccupancyMap:
    """Load a map_server map: yaml at ``yaml_path`` -> :class:`OccupancyMap` ``(H, W)``.

    Raises :class:`MapError` naming the file and field for any bad input, including a map
    without a single free cell (almost surely a wrong ``negate`` or threshold).
    """
    path = Path(yaml_path)
    _, fields = _parse(path)
    occ = _classify(_read_grey(path, fields["image"]), fields)
    if not (occ == FREE).any():
        raise MapError(path, "image",
                       f"no free cell in {fields['image']} (mode {fields['mode']}, negate {fields['negate']}, "
                       f"free_thresh {fields['free_thresh']}): wrong negate or thresholds?")
    return OccupancyMap(occ, fields["resolution"], fields["origin"], source=str(path))


def read_map_values(yaml_path) -> tuple[np.ndarray, dict]:
    """The raw image values ``(H, W)`` uint8 and the parsed yaml mapping (all keys, extras too).

    For semantic layers written with ``mode: raw``, where each value is a class code rather
    than an occupancy. Colour images give the rounded channel mean (alpha ignored). The
    yaml is validated as in :func:`read_map`, but a layer without free cells is allowed.
    """
    path = Path(yaml_path)
    doc, fields = _parse(path)
    values = np.rint(_read_grey(path, fields["image"])).astype(np.uint8)
    return values, dict(doc)


# --------------------------------------------------------------------------- writing


def occupancy_image(occupancy, *, negate: int = 0) -> np.ndarray:
    """Cell states ``(H, W)`` -> ``(H, W)`` uint8 in map_server's trinary colours.

    254 free, 0 occupied, 205 unknown (as ``map_saver`` writes them); with ``negate=1``
    the inverted values (1, 255, 50), to be written with ``negate: 1``.
    """
    occ = np.asarray(occupancy)
    if occ.ndim != 2:
        raise ValueError(f"occupancy must be (H, W), got shape {occ.shape}")
    if not np.isin(occ, (FREE, OCCUPIED, UNKNOWN)).all():
        raise ValueError("occupancy holds values other than FREE/OCCUPIED/UNKNOWN")
    img = _TRINARY_LUT[occ.astype(np.intp)]
    return 255 - img if negate else img


def write_map(yaml_path, image, resolution, origin, *, mode: str = "trinary", negate: int = 0,
              occupied_thresh: float = 0.65, free_thresh: float = 0.196,
              extra: Mapping[str, Any] | None = None, image_name: str | None = None) -> Path:
    """Write a map_server map: ``<stem>.png`` (or ``image_name``: .png or .pgm) next to ``yaml_path``, then the yaml.

    ``image`` is ``(H, W)`` uint8, row 0 the top of the map (e.g. :func:`occupancy_image`,
    or class codes for ``mode="raw"``); ``resolution`` in metres per pixel; ``origin``
    ``(x, y[, yaw])`` in metres/radians. The yaml refers to the image by its bare file
    name (relative, so the pair can be moved together). ``extra`` keys (e.g. a class
    legend) follow the standard ones. Both files are written atomically, the image first
    so the yaml never points at a missing file. Returns the yaml path.
    """
    path = Path(yaml_path)
    img = np.asarray(image)
    if img.dtype != np.uint8 or img.ndim != 2 or img.size == 0:
        raise MapError(path, "image", f"expected a non-empty (H, W) uint8 array, got {img.dtype} {img.shape}")
    mode = _check_mode(path, mode)
    negate = _check_negate(path, negate)
    if mode == "raw" and negate:
        # ROS1 map_server negates raw values, nav2 does not: refuse the ambiguity.
        raise MapError(path, "negate", "must be 0 with mode raw (ROS1 and nav2 disagree on negated raw maps)")
    occupied_thresh, free_thresh = _check_thresholds(path, occupied_thresh, free_thresh)
    if image_name is not None and (Path(image_name).name != image_name or not image_name.endswith((".png", ".pgm"))):
        raise MapError(path, "image", f"image_name must be a bare .png or .pgm file name, got {image_name!r}")
    header = {
        "image": image_name or f"{path.stem}.png",
        "mode": mode,
        "resolution": check_resolution(path, resolution),
        "origin": list(check_origin(path, origin)),
        "negate": negate,
        "occupied_thresh": occupied_thresh,
        "free_thresh": free_thresh,
    }
    # PyYAML writes floats with repr (exact round trip) and fixes exponent forms like 1e-05.
    text = yaml.safe_dump(header, sort_keys=False, default_flow_style=None)
    if extra:
        if not isinstance(extra, Mapping):
            raise MapError(path, "extra", f"expected a mapping of yaml keys, got {type(extra).__name__}")
        clash = [k for k in extra if k in STANDARD_KEYS]
        if clash:
            raise MapError(path, "extra", f"may not override the standard keys {clash}")
        try:
            text += yaml.safe_dump(dict(extra), sort_keys=False, default_flow_style=False, allow_unicode=True)
        except yaml.YAMLError as exc:
            raise MapError(path, "extra", f"not representable in YAML ({exc})") from exc
    if header["image"].endswith(".pgm"):  # binary P5, as map_saver writes
        ok, encoded = cv2.imencode(".pgm", img)
        if not ok:
            raise MapError(path, "image", "could not encode the image as PGM")
        write_bytes(path.parent / header["image"], encoded.tobytes())
    else:
        write_png(path.parent / header["image"], img)
    write_text(path, text)
    return path
