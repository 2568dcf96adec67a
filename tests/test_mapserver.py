"""Tests for the ROS map_server reader/writer (``spcomapgan.ros.mapserver``).

Real-data tests use ``../shared/data/spcomapping_sigverse`` (skipped when absent); the
round trips and the bad-input matrix run on small temporary files.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from conftest import shared_dataset

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.ros.mapserver import (
    MapError,
    OccupancyMap,
    occupancy_image,
    read_map,
    read_map_values,
    write_map,
)

HOMES = {  # name -> (H, W, origin xy) as documented with the data set
    "room1dk5": (384, 384, (-10.0, -10.0)),
    "room1ldk4": (384, 384, (-10.0, -10.0)),
    "room2ldk6": (800, 800, (-20.0, -20.0)),
    "room3ldk5": (800, 800, (-20.0, -20.0)),
    "room3ldk7": (800, 800, (-20.0, -20.0)),
}


def read_netpbm(path: Path) -> np.ndarray:
    """Binary PGM (P5) / PPM (P6), 8-bit, parsed by hand: (H, W) or (H, W, 3) uint8 in file order.

    Independent of OpenCV so the reader under test is checked against the bytes themselves.
    """
    data = path.read_bytes()
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":  # comment up to the end of the line
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    magic, w, h, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    assert magic in (b"P5", b"P6") and maxval == 255, (magic, maxval)
    channels = 1 if magic == b"P5" else 3
    pixels = np.frombuffer(data, dtype=np.uint8, count=w * h * channels, offset=pos + 1)  # one whitespace byte
    return pixels.reshape(h, w) if channels == 1 else pixels.reshape(h, w, 3)


def make_map(folder: Path, pixels: np.ndarray, text: str | None = None, name: str = "m") -> Path:
    """A hand-made map: ``<name>.pgm`` (P5) from ``pixels`` (H, W) uint8 and ``<name>.yaml``."""
    h, w = pixels.shape
    (folder / f"{name}.pgm").write_bytes(b"P5\n# test\n%d %d\n255\n" % (w, h) + pixels.astype(np.uint8).tobytes())
    if text is None:
        text = (f"image: {name}.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    path = folder / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


SMALL = np.array([[254, 254, 0, 205],
                  [254, 0, 0, 205],
                  [100, 200, 250, 10]], dtype=np.uint8)
GOOD_YAML = {"image": "m.pgm", "resolution": 0.05, "origin": [-1.0, -2.0, 0.0], "negate": 0,
             "occupied_thresh": 0.65, "free_thresh": 0.196}


# --------------------------------------------------------------------------- real data


@pytest.mark.parametrize("home", sorted(HOMES))
def test_reader_counts_on_shared_maps(home):
    root = shared_dataset("spcomapping_sigverse")
    yaml_path = root / "map" / f"{home}.yaml"
    pgm = read_netpbm(root / "map" / f"{home}.pgm")
    m = read_map(yaml_path)
    h, w, (ox, oy) = HOMES[home]
    assert m.shape == pgm.shape == (h, w)
    assert m.resolution == 0.05 and m.origin == (ox, oy, 0.0)
    assert m.occupancy.dtype == np.int8
    for state, value in ((FREE, 254), (OCCUPIED, 0), (UNKNOWN, 205)):
        assert (m.occupancy == state).sum() == (pgm == value).sum(), (home, state)
    # Cell by cell too, not only the totals; the maps hold nothing but these three values.
    assert np.array_equal(m.occupancy == FREE, pgm == 254)
    assert np.array_equal(m.occupancy == OCCUPIED, pgm == 0)
    assert m.bounds() == (ox, ox + w * 0.05, oy, oy + h * 0.05)


def _trial_slices(root: Path, home: str) -> list[slice]:
    """StXtx/StXty hold all trials one after the other; word_<k>.csv gives each trial's length."""
    counts = [len((root / home / f"word_{k}.csv").read_text().split()) for k in range(3)]
    starts = np.concatenate([[0], np.cumsum(counts)])
    return [slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]


def _coloured(ppm: np.ndarray) -> np.ndarray:
    return (ppm[..., 0] != ppm[..., 1]) | (ppm[..., 1] != ppm[..., 2])


def test_word_positions_land_on_coloured_pixels():
    """Trial 0 of room1dk5: the 20 places where a word was said are drawn in 1_0.ppm."""
    root = shared_dataset("spcomapping_sigverse")
    m = read_map(root / "map" / "room1dk5.yaml")
    xy = np.stack([np.loadtxt(root / "room1dk5" / "StXtx.csv"),
                   np.loadtxt(root / "room1dk5" / "StXty.csv")], axis=1)[:20]
    coloured = _coloured(read_netpbm(root / "room1dk5" / "1_0.ppm"))
    rows, cols = m.world_to_pixel(xy)
    assert m.contains(xy).all()
    hits = coloured[rows, cols]
    assert hits.mean() >= 0.9, f"only {hits.sum()}/20 word positions on coloured pixels"
    # Observed: all 20 hit, and 1_0.ppm has exactly 20 coloured pixels.
    assert hits.all() and coloured.sum() == 20
    # The check discriminates: one row or one column off (e.g. forgetting the H - 1) misses.
    for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        assert coloured[rows + dr, cols + dc].mean() < 0.5


@pytest.mark.parametrize("home", ["room1dk5", "room1ldk4"])
def test_word_positions_every_trial(home):
    root = shared_dataset("spcomapping_sigverse")
    if not (root / home / "StXtx.csv").is_file():
        pytest.skip(f"{root / home} has no word positions")
    m = read_map(root / "map" / f"{home}.yaml")
    xy = np.stack([np.loadtxt(root / home / "StXtx.csv"), np.loadtxt(root / home / "StXty.csv")], axis=1)
    for k, sl in enumerate(_trial_slices(root, home)):
        coloured = _coloured(read_netpbm(root / home / f"1_{k}.ppm"))
        rows, cols = m.world_to_pixel(xy[sl])
        assert coloured[rows, cols].mean() >= 0.9, (home, k, coloured[rows, cols].sum(), sl)


# --------------------------------------------------------------------------- semantics


def test_trinary_thresholds_and_relative_image(tmp_path):
    m = read_map(make_map(tmp_path, SMALL))
    # p = (255 - v) / 255: 254 -> 0.004 free, 0 -> 1 occupied, 205 -> 0.196078 unknown,
    # 100 -> 0.61 unknown, 200 -> 0.216 unknown, 250 -> 0.02 free, 10 -> 0.96 occupied.
    expected = np.array([[FREE, FREE, OCCUPIED, UNKNOWN],
                         [FREE, OCCUPIED, OCCUPIED, UNKNOWN],
                         [UNKNOWN, UNKNOWN, FREE, OCCUPIED]], dtype=np.int8)
    assert np.array_equal(m.occupancy, expected)
    assert m.source == str(tmp_path / "m.yaml")
    assert not m.occupancy.flags.writeable


def test_absolute_image_path_and_two_element_origin(tmp_path):
    make_map(tmp_path, SMALL)
    sub = tmp_path / "elsewhere"
    sub.mkdir()
    doc = dict(GOOD_YAML, image=str(tmp_path / "m.pgm"), origin=[1.5, -2.5], semantic_legend={0: "kitchen"})
    (sub / "a.yaml").write_text(yaml.safe_dump(doc))
    m = read_map(sub / "a.yaml")
    assert m.origin == (1.5, -2.5, 0.0) and m.shape == (3, 4)


def test_negate_one_reads_inverted_values(tmp_path):
    m = read_map(make_map(tmp_path, 255 - SMALL, yaml.safe_dump(dict(GOOD_YAML, negate=1))))
    assert np.array_equal(m.occupancy, read_map(make_map(tmp_path, SMALL, name="n")).occupancy)


def test_raw_and_scale_modes(tmp_path):
    raw = np.array([[0, 19, 20, 64], [65, 100, 101, 255]], dtype=np.uint8)
    m = read_map(make_map(tmp_path, raw, yaml.safe_dump(dict(GOOD_YAML, mode="raw"))))
    # 19/100 <= 0.196 free; 20, 64 between; 65/100 >= 0.65 occupied; > 100 unknown.
    assert np.array_equal(m.occupancy, [[FREE, FREE, UNKNOWN, UNKNOWN], [OCCUPIED, OCCUPIED, UNKNOWN, UNKNOWN]])
    scale = read_map(make_map(tmp_path, SMALL, yaml.safe_dump(dict(GOOD_YAML, mode="scale", image="s.pgm")), name="s"))
    assert np.array_equal(scale.occupancy, read_map(make_map(tmp_path, SMALL, name="t")).occupancy)


def test_synthetic_png_colour_and_alpha(tmp_path):
    bgr = np.zeros((2, 3, 3), dtype=np.uint8)
    bgr[0, 0] = (254, 254, 254)  # free
    bgr[0, 1] = (0, 0, 255)  # mean 85 -> p 0.667 occupied
    bgr[0, 2] = (205, 205, 205)  # unknown
    bgr[1, :] = (250, 240, 255)  # mean 248.3 -> free
    bgra = np.dstack([bgr, np.full((2, 3), 7, np.uint8)])  # alpha is ignored
    expected = [[FREE, OCCUPIED, UNKNOWN], [FREE, FREE, FREE]]
    for name, img in (("bgr", bgr), ("bgra", bgra)):
        cv2.imwrite(str(tmp_path / f"{name}.png"), img)
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(dict(GOOD_YAML, image=f"{name}.png")))
        assert np.array_equal(read_map(tmp_path / f"{name}.yaml").occupancy, expected), name


# --------------------------------------------------------------------------- round trips


def test_trinary_round_trip_and_determinism(tmp_path):
    rng = np.random.default_rng(0)
    occ = rng.integers(0, 3, size=(37, 23)).astype(np.int8)
    out = write_map(tmp_path / "maps" / "home.yaml", occupancy_image(occ), 0.05, (-10.0, -7.25, 0.3))
    assert out == tmp_path / "maps" / "home.yaml"
    doc = yaml.safe_load(out.read_text())
    assert doc["image"] == "home.png" and doc["mode"] == "trinary"
    assert list(doc)[:7] == ["image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"]
    m = read_map(out)
    assert np.array_equal(m.occupancy, occ)
    assert m.resolution == 0.05 and m.origin == (-10.0, -7.25, 0.3)
    first = (out.read_bytes(), (tmp_path / "maps" / "home.png").read_bytes())
    write_map(out, occupancy_image(occ), 0.05, (-10.0, -7.25, 0.3))
    assert (out.read_bytes(), (tmp_path / "maps" / "home.png").read_bytes()) == first
    assert sorted(p.name for p in (tmp_path / "maps").iterdir()) == ["home.png", "home.yaml"]  # no temp files


def test_negate_round_trip(tmp_path):
    occ = np.array([[FREE, OCCUPIED], [UNKNOWN, FREE]], dtype=np.int8)
    img = occupancy_image(occ, negate=1)
    assert np.array_equal(img, 255 - occupancy_image(occ))
    assert np.array_equal(read_map(write_map(tmp_path / "n.yaml", img, 0.1, (0, 0), negate=1)).occupancy, occ)


def test_raw_round_trip_with_legend(tmp_path):
    codes = np.array([[0, 1, 2], [255, 3, 0]], dtype=np.uint8)
    legend = {"classes": {0: "none", 1: "kitchen", 2: "bedroom", 3: "living room"}, "unlabelled": 255}
    out = write_map(tmp_path / "sem.yaml", codes, 0.001, (2e-05, 3, -1.0), mode="raw", extra=legend)
    values, doc = read_map_values(out)
    assert values.dtype == np.uint8 and np.array_equal(values, codes)
    assert doc["mode"] == "raw" and doc["classes"] == legend["classes"] and doc["unlabelled"] == 255
    assert doc["resolution"] == 0.001 and doc["origin"][0] == 2e-05  # exponent floats must stay floats in YAML 1.1
    assert list(doc)[-2:] == ["classes", "unlabelled"]


def test_pixel_world_inverse_with_yaw():
    occ = np.zeros((5, 8), dtype=np.int8)
    m = OccupancyMap(occ, 0.25, (1.0, -2.0, 0.7))
    rows, cols = np.meshgrid(np.arange(5), np.arange(8), indexing="ij")
    xy = m.pixel_to_world(rows.ravel(), cols.ravel())
    r2, c2 = m.world_to_pixel(xy)
    assert r2.dtype == np.int64 and np.array_equal(r2, rows.ravel()) and np.array_equal(c2, cols.ravel())
    # Lower-left pixel (row H-1, col 0): centre half a pixel from the origin along the rotated axes.
    c, s = math.cos(0.7), math.sin(0.7)
    assert np.allclose(m.pixel_to_world([4], [0]), [[1.0 + 0.125 * (c - s), -2.0 + 0.125 * (s + c)]])
    assert m.contains(xy).all()
    xmin, xmax, ymin, ymax = m.bounds()
    assert (xy[:, 0] > xmin).all() and (xy[:, 0] < xmax).all() and (xy[:, 1] > ymin).all()
    assert not m.contains([[xmin - 0.01, 0.0], [0.0, ymax + 0.01]]).any()


def test_world_to_pixel_yaw_zero():
    m = OccupancyMap(np.zeros((4, 6), dtype=np.int8), 0.5, (-1.0, 0.0))
    rows, cols = m.world_to_pixel([[-1.0, 0.0], [-0.01, 1.99], [2.0, 0.0], [-1.01, -0.01]])
    assert rows.tolist() == [3, 0, 3, 4] and cols.tolist() == [0, 1, 6, -1]
    assert m.contains([[-1.0, 0.0], [-0.01, 1.99], [2.0, 0.0], [-1.01, -0.01]]).tolist() == [True, True, False, False]
    assert m.bounds() == (-1.0, 2.0, 0.0, 2.0)


# --------------------------------------------------------------------------- errors


def _assert_map_error(path: Path, field: str | None, match: str):
    with pytest.raises(MapError) as info:
        read_map(path)
    err = info.value
    assert path.name in str(err) and err.source == str(path) and err.field == field, str(err)
    if field:
        assert f"field '{field}'" in str(err)
    assert match in err.reason, str(err)
    return err


YAML_CASES = [
    ("resolution", {"resolution": -1}, "> 0"),
    ("resolution", {"resolution": 0}, "> 0"),
    ("resolution", {"resolution": float("nan")}, "finite"),
    ("resolution", {"resolution": "fine"}, "number"),
    ("resolution", {"resolution": True}, "number"),
    ("resolution", {"resolution": 1e-9}, "out of range: expected 0.001 to 100"),
    ("resolution", {"resolution": "1e-9"}, "out of range"),  # a numeric string is a number (as for yaml-cpp)
    ("resolution", {"resolution": 1000}, "out of range"),
    ("resolution", {"resolution": 10**400}, "finite"),
    ("origin", {"origin": [1e300, 0.0, 0.0]}, "within 1e+09 m"),
    ("origin", {"origin": [1.0]}, "[x, y]"),
    ("origin", {"origin": [1.0, 2.0, 3.0, 4.0]}, "[x, y]"),
    ("origin", {"origin": [1.0, float("inf"), 0.0]}, "finite"),
    ("origin", {"origin": "0 0 0"}, "[x, y]"),
    ("negate", {"negate": 2}, "0 or 1"),
    ("negate", {"negate": 0.5}, "0 or 1"),
    ("occupied_thresh", {"occupied_thresh": 1.5}, "[0, 1]"),
    ("free_thresh", {"free_thresh": -0.1}, "[0, 1]"),
    ("free_thresh", {"free_thresh": 0.7}, "< occupied_thresh"),
    ("free_thresh", {"free_thresh": 0.65}, "< occupied_thresh"),
    ("mode", {"mode": "ternary"}, "one of trinary, scale, raw"),
    ("image", {"image": ""}, "non-empty"),
    ("image", {"image": 5}, "non-empty"),
    ("image", {"image": "nope.pgm"}, "not found"),
]


@pytest.mark.parametrize("field,change,match", YAML_CASES, ids=[f"{c[0]}-{c[1][c[0]]!r}" for c in YAML_CASES])
def test_bad_field(tmp_path, field, change, match):
    path = make_map(tmp_path, SMALL, yaml.safe_dump(dict(GOOD_YAML, **change)))
    _assert_map_error(path, field, match)


def test_numeric_strings_are_numbers(tmp_path):
    # PyYAML reads 1e-9 (no dot) as a string; ROS's yaml-cpp reads it as a double: so do we
    text = ("image: m.pgm\nresolution: 5e-2\norigin: [-1e0, '-2', 0]\nnegate: '0'\n"
            "occupied_thresh: 6.5e-1\nfree_thresh: '0.196'\n")
    m = read_map(make_map(tmp_path, SMALL, text))
    assert m.resolution == 0.05 and m.origin == (-1.0, -2.0, 0.0)


def test_truncated_pgm_is_named_before_decoding(tmp_path, capfd):
    path = make_map(tmp_path, SMALL)
    data = (tmp_path / "m.pgm").read_bytes()
    (tmp_path / "m.pgm").write_bytes(data[:-5])
    _assert_map_error(path, "image", "truncated: its PGM header says 4x3 pixels (12 bytes of pixel data)")
    png = cv2.imencode(".png", SMALL)[1].tobytes()
    (tmp_path / "m.png").write_bytes(png[: len(png) // 2])
    path.write_text(yaml.safe_dump(dict(GOOD_YAML, image="m.png")))
    _assert_map_error(path, "image", "a PNG that is truncated or corrupt")
    assert "ERROR" not in capfd.readouterr().err  # OpenCV's own log line is silenced


@pytest.mark.parametrize("key", sorted(GOOD_YAML))
def test_missing_key(tmp_path, key):
    doc = {k: v for k, v in GOOD_YAML.items() if k != key}
    _assert_map_error(make_map(tmp_path, SMALL, yaml.safe_dump(doc)), key, "missing")


@pytest.mark.parametrize("text,match", [
    ("image: [unclosed\n", "not parseable"),
    ("- a\n- b\n", "got list"),
    ("", "got NoneType"),
    ("just a string\n", "got str"),
])
def test_bad_yaml_file(tmp_path, text, match):
    _assert_map_error(make_map(tmp_path, SMALL, text), None, match)


def test_missing_yaml(tmp_path):
    _assert_map_error(tmp_path / "absent.yaml", None, "not found")


def test_bad_image_files(tmp_path):
    path = make_map(tmp_path, SMALL)
    (tmp_path / "m.pgm").write_bytes(b"")
    err = _assert_map_error(path, "image", "empty")
    assert "m.pgm" in str(err)
    (tmp_path / "m.pgm").write_bytes(b"this is not an image at all")
    _assert_map_error(path, "image", "unreadable")
    cv2.imwrite(str(tmp_path / "wide.png"), np.full((2, 2), 60000, np.uint16))
    path.write_text(yaml.safe_dump(dict(GOOD_YAML, image="wide.png")))
    _assert_map_error(path, "image", "8-bit")


def test_no_free_cell(tmp_path):
    # A map_saver map read with the wrong negate: every free 254 becomes occupied.
    path = make_map(tmp_path, SMALL, yaml.safe_dump(dict(GOOD_YAML, negate=1)))
    (tmp_path / "m.pgm").write_bytes(b"P5 2 1 255\n" + bytes([254, 205]))
    _assert_map_error(path, "image", "no free cell")
    values, _ = read_map_values(path)  # a raw layer may legitimately have no free cell
    assert values.tolist() == [[254, 205]]


def test_read_map_values_validates(tmp_path):
    with pytest.raises(MapError, match=r"m\.yaml: field 'resolution'"):
        read_map_values(make_map(tmp_path, SMALL, yaml.safe_dump(dict(GOOD_YAML, resolution=-1))))


@pytest.mark.parametrize("kwargs,field", [
    ({"mode": "ternary"}, "mode"),
    ({"negate": 3}, "negate"),
    ({"mode": "raw", "negate": 1}, "negate"),
    ({"free_thresh": 0.9}, "free_thresh"),
    ({"extra": {"resolution": 1.0}}, "extra"),
    ({"extra": {"legend": np.int64(3)}}, "extra"),
])
def test_write_map_rejects(tmp_path, kwargs, field):
    with pytest.raises(MapError) as info:
        write_map(tmp_path / "w.yaml", np.zeros((2, 2), np.uint8), 0.05, (0, 0, 0), **kwargs)
    assert info.value.field == field and "w.yaml" in str(info.value)
    assert not list(tmp_path.iterdir())  # nothing half-written


@pytest.mark.parametrize("image,resolution,origin,field", [
    (np.zeros((2, 2), np.int64), 0.05, (0, 0), "image"),
    (np.zeros((2, 2, 3), np.uint8), 0.05, (0, 0), "image"),
    (np.zeros((2, 2), np.uint8), -0.05, (0, 0), "resolution"),
    (np.zeros((2, 2), np.uint8), 0.05, (0,), "origin"),
])
def test_write_map_rejects_arguments(tmp_path, image, resolution, origin, field):
    with pytest.raises(MapError) as info:
        write_map(tmp_path / "w.yaml", image, resolution, origin)
    assert info.value.field == field


def test_occupancy_image_and_map_validation():
    assert occupancy_image(np.array([[FREE, OCCUPIED, UNKNOWN]])).tolist() == [[254, 0, 205]]
    with pytest.raises(ValueError):
        occupancy_image(np.array([[3]]))
    with pytest.raises(ValueError):
        OccupancyMap(np.zeros((2, 2), np.int8), 0.0, (0, 0, 0))
    with pytest.raises(ValueError):
        OccupancyMap(np.full((2, 2), 5, np.int8), 0.1, (0, 0, 0))
