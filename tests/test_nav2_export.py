"""The Nav2 navigation layer (spcomapgan.ros.nav2): ``semantic_regions.yaml``, the zone and keep-out
filter masks, ``map-session --keepout`` and ``spcomapgan export``.

Most tests need no checkpoint: a hand-built :class:`SemanticMap` (rooms, furniture, unknown pockets, a
rotated origin) is written with ``write_outputs`` as map-session does. The CLI tests map the synthetic
two-room home of ``test_session_mapping.py`` with the smoke checkpoint; one test maps the SIGVerse home
room1dk5 (skipped without the shared data set). Masks are read back with our map_server reader and
compared pixel by pixel with the semantic map's labels; polygons are checked with ``cv2.pointPolygonTest``
against every cell centre of their region.
"""

from __future__ import annotations

import csv
import math

import cv2
import numpy as np
import pytest
import yaml
from conftest import ROOT, shared_dataset
from scipy import ndimage
from test_session_mapping import (
    CLASSES,
    smoke_checkpoint_path,
    two_room_map,
    two_room_session,
)

from spcomapgan.cli import main
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.ros import nav2
from spcomapgan.commands.map_session import write_outputs
from spcomapgan.ros.mapserver import (
    occupancy_image,
    read_map,
    read_map_values,
    write_map,
)
from spcomapgan.sessions.grid_frame import GridFrame, full_resolution_source
from spcomapgan.sessions.semantic_map import SemanticMap
from spcomapgan.sessions.session import write_csv_session

CONF = str(ROOT / "conf")
SMOKE = ["--conf", CONF, "-o", "experiment=smoke", "-q"]
NAV_FILES = ("semantic_regions.yaml", "zone_mask.yaml", "zone_mask.png")
KEEPOUT_FILES = ("keepout_mask.yaml", "keepout_mask.png")
VOCAB = ["kitchen", "bed", "toilet", "sofa", "wall"]

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


# =========================================================================== a hand-built semantic map


def synthetic_map(seed: int, yaw: float = 0.0) -> SemanticMap:
    """A 96 x 128 px home (0.05 m) with walls, doors, furniture and an unknown pocket; classes by
    random 2 x 2-cell blocks (some unlabelled) on a 16 x 16 grid of 8 px cells."""
    rng = np.random.default_rng(seed)
    H, W, res = 96, 128, 0.05
    occ = np.full((H, W), UNKNOWN, np.int8)
    occ[2:94, 2:126] = OCCUPIED
    occ[3:93, 3:125] = FREE
    occ[3:93, 64] = OCCUPIED
    occ[40:52, 64] = FREE  # door
    occ[48, 65:125] = OCCUPIED
    occ[48, 90:100] = FREE  # door
    for _ in range(5):  # furniture: holes in the regions around it
        r, c = rng.integers(8, 84), rng.integers(8, 116)
        occ[r : r + rng.integers(2, 6), c : c + rng.integers(2, 6)] = OCCUPIED
    occ[20:24, 20:23] = UNKNOWN  # an unknown pocket inside a room
    frame = GridFrame(0, 0, 8, 16, (H, W), res)
    grid = frame.resample(occ)
    free = grid.reshape(-1) == FREE
    coarse = np.kron(rng.integers(-1, 4, (8, 8)), np.ones((2, 2), dtype=np.int64)).reshape(-1)
    labels = np.where(free, coarse, NO_LABEL).astype(np.int16)
    wp = rng.dirichlet(np.ones(len(VOCAB)), size=16 * 16).astype(np.float32) * free[:, None]
    names = np.array([CLASSES[k] if k >= 0 else "" for k in labels], dtype=object)
    return SemanticMap(
        occupancy=occ, source=full_resolution_source(frame, occ, grid), resolution=res,
        origin=(-1.0, -2.0, yaw), class_names=list(CLASSES), place_words=[[c] for c in CLASSES],
        vocabulary=list(VOCAB), cell_labels=labels, cell_names=names,
        cell_entropy=np.zeros(16 * 16, np.float32), word_probs=wp, frame=frame, grid_occupancy=grid,
        meta={"map": "synthetic.yaml", "method": "synthetic",
              "session_config": {"top_words": 3, "min_region_m2": 0.05}},
    )


def geometry_map(H: int, W: int, origin=(0.0, 0.0, 0.0), res: float = 0.05) -> SemanticMap:
    """A SemanticMap with only a geometry (for :func:`nav2.region_polygons`)."""
    frame = GridFrame(0, 0, 1, max(H, W), (H, W), res)
    return SemanticMap(np.full((H, W), FREE, np.int8), np.full((H, W), -1, np.int32), res, origin, ["a"], [["a"]],
                       ["a"], np.zeros(1, np.int16), np.array([""], dtype=object), np.zeros(1, np.float32),
                       np.zeros((1, 1), np.float32), frame, np.zeros((1, 1), np.int8))


def _signed_area(ring) -> float:
    r = np.asarray(ring, dtype=np.float64)
    x, y = r[:, 0], r[:, 1]
    return 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum())


def _cv_test(ring, xy) -> np.ndarray:
    """``cv2.pointPolygonTest`` of each point of ``xy`` ``(N, 2)`` (+1 inside, 0 on the edge, -1 outside),
    in coordinates relative to the ring's first vertex (float32 keeps its precision there)."""
    r = np.asarray(ring, dtype=np.float64)
    contour = (r - r[0]).astype(np.float32).reshape(-1, 1, 2)
    rel = np.asarray(xy, dtype=np.float64) - r[0]
    return np.array([cv2.pointPolygonTest(contour, (float(x), float(y)), False) for x, y in rel])


def assert_polygons_hold_cells(parts, centres: np.ndarray) -> None:
    """Every cell centre ``(N, 2)`` strictly inside one polygon's outer ring and outside its holes;
    outer rings counter-clockwise, holes clockwise."""
    held = np.zeros(len(centres), dtype=int)
    for p in parts:
        outer = np.asarray(p["outer"])
        assert outer.shape[0] >= 3 and _signed_area(outer) > 0
        inside = _cv_test(outer, centres) > 0
        for h in p["holes"]:
            assert _signed_area(h) < 0
            inside &= _cv_test(h, centres) < 0
        held += inside
    assert (held >= 1).all(), f"{int((held == 0).sum())} of {len(centres)} cells lie outside their polygons"


# =========================================================================== polygons


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("tolerance", [0.0, 1.0, 3.0])
def test_region_polygons_contain_every_cell(seed, tolerance):
    rng = np.random.default_rng(seed)
    H, W = rng.integers(10, 40, 2)
    mask = rng.random((H, W)) < rng.uniform(0.3, 0.9)
    if seed % 2:
        mask = ndimage.binary_closing(mask, iterations=2) & ~(rng.random((H, W)) < 0.05)  # blobs with holes
    yaw = float(rng.uniform(-math.pi, math.pi)) if seed >= 3 else 0.0
    smap = geometry_map(H, W, origin=(-3.2, 1.7, yaw))
    parts = nav2.region_polygons(smap, mask, tolerance)
    rr, cc = np.nonzero(mask)
    assert sum(p["cells"] for p in parts) == rr.size
    assert len(parts) == ndimage.label(mask, structure=np.ones((3, 3)))[1]  # one per 8-connected piece
    assert [p["cells"] for p in parts] == sorted((p["cells"] for p in parts), reverse=True)
    assert_polygons_hold_cells(parts, smap.map_geometry().pixel_to_world(rr, cc))
    if tolerance == 0:  # the exact outline of the pixel squares: its area is the cells' area
        area = sum(_signed_area(p["outer"]) + sum(_signed_area(h) for h in p["holes"]) for p in parts)
        assert area == pytest.approx(rr.size * smap.resolution ** 2, rel=1e-5)  # vertices rounded to 1 µm
        assert all(p["tolerance_px"] == 0 for p in parts)
    assert any(p["holes"] for p in parts) or seed % 2 == 0  # the blob masks do have holes


def test_simplification_falls_back_where_it_would_cut_a_cell():
    # a 1-px spike out of a block: approxPolyDP at 3 px drops it, and with it the spike's cells
    mask = np.zeros((12, 30), dtype=bool)
    mask[4:12, 0:30] = True
    mask[0:4, 15] = True
    smap = geometry_map(*mask.shape)
    (part,) = nav2.region_polygons(smap, mask, 3.0)
    assert 0 <= part["tolerance_px"] < 3.0
    rr, cc = np.nonzero(mask)
    assert_polygons_hold_cells([part], smap.map_geometry().pixel_to_world(rr, cc))
    # the block alone simplifies to its 4 corners
    (block,) = nav2.region_polygons(smap, np.pad(np.ones((6, 9), bool), 2), 3.0)
    assert len(block["outer"]) == 4 and block["tolerance_px"] == 3.0
    with pytest.raises(ValueError, match="tolerance_px"):
        nav2.region_polygons(smap, mask, -1.0)


# =========================================================================== the files against the map


def check_navigation_layer(out, keepout=None):
    """Every check of the files of ``out`` against ``SemanticMap.load(out)``; returns the regions yaml."""
    smap = SemanticMap.load(out)
    labels = smap.labels
    geo = smap.map_geometry()
    region, rows = smap.regions()

    # zone mask: class index + 1 on every labelled pixel, 0 elsewhere
    values, doc = read_map_values(out / "zone_mask.yaml")
    assert doc["image"] == "zone_mask.png" and doc["mode"] == "raw" and doc["negate"] == 0
    assert doc["resolution"] == smap.resolution and tuple(doc["origin"]) == tuple(smap.origin)
    assert values.shape == labels.shape
    legend = {int(v): c for v, c in doc["zone_classes"].items()}
    assert legend == {k + 1: c for k, c in enumerate(smap.class_names)} and doc["zone_none"] == 0
    for value, name in legend.items():
        assert np.array_equal(values == value, labels == smap.class_names.index(name)), name
    assert np.array_equal(values == 0, labels < 0) and values.max() <= 100  # map_server raw: 0..100
    assert doc["filter_info"]["type"] == 4 and doc["filter_info"]["base"] == 0.0
    assert doc["filter_info"]["multiplier"] == 1.0

    # keep-out mask: lethal exactly on the keep-out classes' pixels, free everywhere else
    if keepout is None:
        assert not any((out / n).exists() for n in KEEPOUT_FILES)
    else:
        occ = read_map(out / "keepout_mask.yaml")
        values, doc = read_map_values(out / "keepout_mask.yaml")
        idx = [smap.class_names.index(c) for c in keepout]
        keep = np.isin(labels, idx)
        assert np.array_equal(occ.occupancy == OCCUPIED, keep) and np.array_equal(occ.occupancy == FREE, ~keep)
        assert set(np.unique(values)) <= {0, 254} and doc["mode"] == "trinary"
        assert occ.resolution == smap.resolution and occ.origin == tuple(smap.origin)
        assert sorted(doc["keepout_classes"]) == sorted(keepout)
        assert doc["filter_info"]["type"] == 0 and doc["filter_info"]["base"] == 0.0
        assert doc["filter_info"]["multiplier"] == 1.0
        assert doc["keepout_area_m2"] == pytest.approx(keep.sum() * smap.resolution ** 2)

    # semantic_regions.yaml
    text = (out / "semantic_regions.yaml").read_text()
    assert text.startswith("# Semantic regions")
    doc = yaml.safe_load(text)
    assert doc["format"] == "spcomapgan/semantic_regions" and doc["format_version"] == 1
    f = doc["frame"]
    assert f["frame_id"] == "map" and f["image"] == "zone_mask.png" and (out / f["image"]).is_file()
    assert (f["height"], f["width"]) == labels.shape and f["resolution"] == smap.resolution
    assert tuple(f["origin"]) == tuple(smap.origin) and f["map"] == smap.meta["map"]
    assert [c["class"] for c in doc["classes"]] == smap.class_names
    assert [c["zone_value"] for c in doc["classes"]] == [k + 1 for k in range(len(smap.class_names))]
    for c in doc["classes"]:
        assert c["area_m2"] == pytest.approx((labels == c["index"]).sum() * smap.resolution ** 2, abs=1e-4)
    assert [r["id"] for r in doc["regions"]] == [r["region"] for r in rows]
    top = min(int(smap.meta["session_config"]["top_words"]), len(smap.vocabulary))
    for got, want in zip(doc["regions"], rows):
        assert (got["class"], got["class_index"], got["place_name"]) == (want["class"], want["class_index"],
                                                                        want["place_name"])
        assert got["zone_value"] == want["class_index"] + 1
        assert got["area_m2"] == pytest.approx(want["area_m2"], abs=1e-4)
        assert got["centroid"] == pytest.approx([want["centroid_x"], want["centroid_y"]], abs=1e-4)
        assert [w["word"] for w in got["words"]] == [w for w, _ in want["words"][:top]]
        assert [w["p"] for w in got["words"]] == pytest.approx([p for _, p in want["words"][:top]], abs=1e-6)
        rr, cc = np.nonzero(region == got["id"])
        assert got["cells"] == rr.size == sum(1 for _ in rr)
        assert_polygons_hold_cells(got["polygons"], geo.pixel_to_world(rr, cc))
        assert got["polygon_area_m2"] == pytest.approx(sum(
            _signed_area(p["outer"]) + sum(_signed_area(h) for h in p["holes"]) for p in got["polygons"]), abs=1e-4)

    # areas and centroids agree with regions.csv (its rounding: 2 and 3 decimals)
    with open(out / "regions.csv", newline="") as fh:
        listed = {int(r["region"]): r for r in csv.DictReader(fh)}
    by_id = {r["id"]: r for r in doc["regions"]}
    assert listed and set(listed) <= set(by_id)
    for rid, r in listed.items():
        assert by_id[rid]["class"] == r["class"] and by_id[rid]["place_name"] == r["place_name"]
        assert by_id[rid]["area_m2"] == pytest.approx(float(r["area_m2"]), abs=0.005 + 1e-9)
        assert by_id[rid]["centroid"] == pytest.approx([float(r["centroid_x"]), float(r["centroid_y"])],
                                                       abs=0.0005 + 1e-9)
    return doc


@pytest.mark.parametrize("seed,yaw", [(0, 0.0), (1, 0.0), (2, 0.4)])
def test_write_outputs_writes_the_navigation_layer(seed, yaw, tmp_path):
    smap = synthetic_map(seed, yaw)
    paths = write_outputs(tmp_path, smap, "synthetic")
    assert all((tmp_path / n) in paths and (tmp_path / n).is_file() for n in NAV_FILES)
    doc = check_navigation_layer(tmp_path)
    assert len(doc["regions"]) >= 3
    assert any(p["holes"] for r in doc["regions"] for p in r["polygons"])  # furniture inside rooms
    # the keep-out mask of two classes, from the saved map
    assert main(["export", str(tmp_path), "--keepout", "Kitchen, bedroom"]) == 0
    check_navigation_layer(tmp_path, keepout=["kitchen", "bedroom"])
    # deterministic bytes; a new map-session output drops the keep-out mask of the old map
    before = {n: (tmp_path / n).read_bytes() for n in NAV_FILES + KEEPOUT_FILES}
    assert main(["export", str(tmp_path), "--keepout", "bedroom,kitchen"]) == 0
    assert {n: (tmp_path / n).read_bytes() for n in before} == before
    write_outputs(tmp_path, smap, "synthetic")
    assert {n: (tmp_path / n).read_bytes() for n in NAV_FILES} == {n: before[n] for n in NAV_FILES}
    check_navigation_layer(tmp_path)


def test_a_map_without_labels_has_no_regions_and_an_empty_zone_mask(tmp_path):
    smap = synthetic_map(0)
    smap.cell_labels = np.full_like(smap.cell_labels, NO_LABEL)
    nav2.write_navigation_layer(tmp_path, smap)
    doc = yaml.safe_load((tmp_path / "semantic_regions.yaml").read_text())
    assert doc["regions"] == [] and all(c["area_m2"] == 0 for c in doc["classes"])
    values, _ = read_map_values(tmp_path / "zone_mask.yaml")
    assert (values == 0).all()
    img, extra = nav2.keepout_mask(smap, ["toilet"])
    assert (img == nav2.KEEPOUT_FREE).all() and extra["keepout_area_m2"] == 0


def test_keepout_names_are_checked():
    assert nav2.parse_classes(" toilet, ,bathroom ") == ["toilet", "bathroom"]
    with pytest.raises(ValueError, match="one or more class names"):
        nav2.parse_classes(" , ")
    assert nav2.keepout_indices(["Toilet", "bathroom", "toilet"], CLASSES) == [3, 4]
    with pytest.raises(ValueError, match="'nosuchclass'.*classes are: living_room, kitchen.*entrance"):
        nav2.keepout_indices(["toilet", "nosuchclass"], CLASSES)


# =========================================================================== the command line


def _error_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("spcomapgan ")]
    assert len(lines) == 1, err
    return lines[0]


def test_export_errors(tmp_path, capsys):
    assert main(["export", str(tmp_path / "nothing")]) == 2
    line = _error_line(capsys.readouterr().err)
    assert "semantic_map.npz not found" in line and "map-session" in line
    (tmp_path / "not_a_map").mkdir()
    (tmp_path / "not_a_map" / "semantic_map.npz").write_bytes(b"no zip")
    assert main(["export", str(tmp_path / "not_a_map")]) == 2
    assert "not a readable semantic map" in _error_line(capsys.readouterr().err)
    write_outputs(tmp_path / "out", synthetic_map(0), "synthetic")
    for n in NAV_FILES:
        (tmp_path / "out" / n).unlink()
    assert main(["export", str(tmp_path / "out"), "--keepout", "toilet,nosuchclass"]) == 2
    line = _error_line(capsys.readouterr().err)
    assert "'nosuchclass'" in line and ", ".join(CLASSES) in line
    assert not any((tmp_path / "out" / n).exists() for n in NAV_FILES + KEEPOUT_FILES)  # nothing written
    with pytest.raises(SystemExit):
        main(["export", "--help"])
    assert "--keepout" in capsys.readouterr().out


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return smoke_checkpoint_path(tmp_path_factory)


@pytest.fixture(scope="module")
def two_rooms(tmp_path_factory):
    base = tmp_path_factory.mktemp("two_rooms")
    m = two_room_map()
    yaml_path = write_map(base / "home.yaml", occupancy_image(m.occupancy), m.resolution, m.origin)
    s, _, _ = two_room_session(m, source=str(base / "session"))
    write_csv_session(base / "session", s)
    return base / "session", yaml_path


def _map_session(session_dir, map_yaml, ckpt, out, *extra) -> int:
    return main(["map-session", str(session_dir), "--map", str(map_yaml), "--checkpoint", str(ckpt),
                 "--out", str(out), *SMOKE, *extra])


def test_map_session_keepout(two_rooms, checkpoint, tmp_path, capsys):
    session_dir, map_yaml = two_rooms
    out = tmp_path / "out"
    # an unknown class is refused before anything is mapped, naming the checkpoint's classes
    assert _map_session(session_dir, map_yaml, checkpoint, out, "--keepout", "toilet,nosuchclass") == 2
    line = _error_line(capsys.readouterr().err)
    assert line.startswith("spcomapgan map-session: error: --keepout") and ", ".join(CLASSES) in line
    assert not out.exists()
    aliases = tmp_path / "aliases.yaml"
    aliases.write_text("toilet: [restroom]\nliving_room: [lounge]\n")
    assert _map_session(session_dir, map_yaml, checkpoint, out, "--aliases", str(aliases), "--method", "spcomapping",
                        "--keepout", "toilet") == 0
    assert "keepout_mask.yaml (keep-out: toilet)" in capsys.readouterr().out
    doc = check_navigation_layer(out, keepout=["toilet"])
    assert {r["class"] for r in doc["regions"] if r["area_m2"] > 1} == {"toilet", "living_room"}
    # the keep-out mask covers the left room (where "restroom" was said)
    occ = read_map(out / "keepout_mask.yaml").occupancy
    assert (occ[10:60, 10:55] == OCCUPIED).mean() > 0.9 and (occ[10:60, 65:110] == FREE).all()
    # a new run without --keepout drops the old mask
    assert _map_session(session_dir, map_yaml, checkpoint, out, "--aliases", str(aliases), "--method", "spcoa") == 0
    check_navigation_layer(out)


def test_room1dk5_map_session_and_export(checkpoint, tmp_path, capsys):
    root = shared_dataset("spcomapping_sigverse")
    out = tmp_path / "room1dk5"
    assert _map_session(root / "room1dk5", root / "map" / "room1dk5.yaml", checkpoint, out,
                        "--keepout", "toilet,bathroom") == 0
    doc = check_navigation_layer(out, keepout=["toilet", "bathroom"])
    assert len(doc["regions"]) >= 3 and doc["frame"]["resolution"] == 0.05
    assert doc["frame"]["origin"] == [-10.0, -10.0, 0.0]
    made = {n: (out / n).read_bytes() for n in NAV_FILES + KEEPOUT_FILES}
    for n in made:
        (out / n).unlink()
    capsys.readouterr()
    assert main(["export", str(out), "--keepout", "toilet,bathroom"]) == 0
    assert f"({len(doc['regions'])} regions)" in capsys.readouterr().out
    assert {n: (out / n).read_bytes() for n in made} == made  # export gives map-session's bytes


# =========================================================================== the yaml emitter


def _dump(doc, dumper) -> str:
    return yaml.dump(doc, Dumper=dumper, sort_keys=False, default_flow_style=None, allow_unicode=True, width=1 << 20)


@pytest.mark.skipif(nav2._CDumper is None, reason="PyYAML without libyaml: only the Python emitter is used")
def test_libyaml_writes_the_bytes_of_the_python_emitter():
    """``_yaml_text`` uses libyaml's emitter for a document without the characters it writes otherwise
    (``_PYTHON_EMITTER_ONLY``): on random documents of that kind the two give the same text, and a
    document with such a character goes through the Python emitter."""
    import random

    rng = random.Random(0)
    allowed = [chr(c) for c in range(0xd800) if c != 0x85] + [chr(c) for c in range(0xe000, 0x10000)]
    common = list("abcdefghij klmnop'\"-_:#,.[]{}!?&*|>%@`0129\t\n") + ["true", "null", "~", "yes", "1e3", "- ", " #"]
    for _ in range(3000):
        pool = common if rng.random() < 0.6 else allowed
        word = "".join(rng.choice(pool) for _ in range(rng.randint(0, 6)))
        doc = {"regions": [{"class": word, "place_name": word[::-1], "words": nav2._Flow([{"word": word, "p": rng.random()}]),
                            "polygons": [nav2._Flow([[rng.uniform(-1e3, 1e3), rng.choice([0.0, -0.0, 1e-7, 1e20])]])]}]}
        assert _dump(doc, nav2._CDumper) == _dump(doc, nav2._Dumper), repr(word)
    for odd in ("\x85", "caf\U0001d400", "\U0001f600"):
        doc = {"regions": [{"class": odd}]}
        assert _dump(doc, nav2._CDumper) != _dump(doc, nav2._Dumper)
        assert nav2._yaml_text(doc, "") == _dump(doc, nav2._Dumper)
