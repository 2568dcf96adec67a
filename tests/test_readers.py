"""Tests for the HouseExpo and HOME'S (R2V) plan readers.

Real-data tests read ``../shared/data`` next to the repository (skipped when it is
absent, as in a fresh clone); the bad-input matrix runs on small temporary files.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from spcomapgan.plans.homes_r2v import (
    FALLBACK_EXTENT_DOORS,
    WALL_THICKNESS_M,
    list_homes_r2v,
    read_homes_r2v,
)
from spcomapgan.plans.houseexpo import list_houseexpo, read_houseexpo
from spcomapgan.plans.model import PlanError, polygon_area

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared" / "data"
HOUSEEXPO_DIR = SHARED / "houseexpo_samples"
R2V_DIR = SHARED / "homes_r2v"


def _conf(name: str) -> dict:
    with open(REPO / "conf" / "plans" / f"{name}.yaml", encoding="utf-8") as fh:
        return yaml.safe_load(fh)


HE = _conf("houseexpo")
R2V = _conf("homes_r2v")


@pytest.fixture(scope="module")
def houseexpo_root() -> Path:
    if not HOUSEEXPO_DIR.is_dir():
        pytest.skip(f"../shared/data/houseexpo_samples not found at {HOUSEEXPO_DIR}: "
                    "real HouseExpo samples are not part of the repository")
    return HOUSEEXPO_DIR


@pytest.fixture(scope="module")
def r2v_root() -> Path:
    if not R2V_DIR.is_dir():
        pytest.skip(f"../shared/data/homes_r2v not found at {R2V_DIR}: "
                    "real HOME'S R2V plans are not part of the repository")
    return R2V_DIR


@pytest.fixture(scope="module")
def r2v_results(r2v_root):
    plans, errors = [], []
    for f in list_homes_r2v(r2v_root):
        try:
            plans.append(read_homes_r2v(f, r2v_root, R2V["category_map"], R2V["icons"],
                                        R2V["door_width_m"]))
        except PlanError as exc:
            errors.append(exc)
    return plans, errors


# ---------------------------------------------------------------- HouseExpo, real


def test_houseexpo_samples(houseexpo_root):
    files = list_houseexpo(houseexpo_root)
    assert len(files) == 5
    assert files == sorted(files)
    equal_counts = 0
    for f in files:
        raw = json.loads(f.read_text())
        plan = read_houseexpo(f, houseexpo_root, HE["category_map"])
        assert plan.plan_id == f.stem and plan.source == str(f)
        assert plan.outline_is_wall and plan.outline is not None
        assert plan.outline.shape == (len(raw["verts"]), 2)
        assert plan.walls.shape == (0, 2, 2) and plan.doors.shape == (0, 2, 2)
        assert plan.metres_per_unit == 1.0 and plan.wall_thickness == 0.0
        area = abs(polygon_area(plan.outline))
        bx = np.subtract(raw["bbox"]["max"], raw["bbox"]["min"])
        assert 10.0 < area <= bx[0] * bx[1] + 1e-6, (f.name, area)
        # one room per box of a mapped category; all categories are classes
        n_boxes = sum(len(v) for k, v in raw["room_category"].items()
                      if HE["category_map"][k] is not None)
        assert len(plan.rooms) == n_boxes
        assert all(r.category in HE["classes"] for r in plan.rooms)
        assert all(r.polygon.shape == (4, 2) and r.seed is None for r in plan.rooms)
        # room_num counts SUNCG rooms = distinct boxes (a room without a type has none)
        distinct = {tuple(b) for v in raw["room_category"].values() for b in v}
        assert raw["room_num"] - len(distinct) in (0, 1), f.name
        equal_counts += raw["room_num"] == len(distinct)
    assert equal_counts >= 4


def test_houseexpo_boxes_clipped_to_outline(houseexpo_root):
    f = houseexpo_root / "0a1b29dba355df2ab02630133187bfab.json"
    if not f.exists():
        pytest.skip(f"{f.name} not in {houseexpo_root}")
    plan = read_houseexpo(f, houseexpo_root, HE["category_map"])
    living = plan.rooms[0]
    assert living.category == "living_room"
    # file box [-0.73, 5.99, 6.36, 10.99]; outline spans 0.1..11.38 x 0.1..10.85
    np.testing.assert_allclose(living.polygon.min(axis=0), [0.1, 5.99])
    np.testing.assert_allclose(living.polygon.max(axis=0), [6.36, 10.85])


# ------------------------------------------------------------------ HOME'S, real


def test_r2v_list(r2v_root):
    files = list_homes_r2v(r2v_root)
    assert len(files) == 1151
    assert all(f.suffix == ".txt" and not f.name.startswith("LICENSE") for f in files)
    assert files == sorted(files, key=lambda p: p.relative_to(r2v_root).as_posix())


def test_r2v_all_plans(r2v_results, r2v_root):
    plans, errors = r2v_results
    # known: three plans have a room label outside the walls (field "line N: box")
    assert len(errors) <= 5, [str(e) for e in errors]
    assert all(e.field.startswith("line ") for e in errors)
    assert len(plans) + len(errors) == 1151
    classes = set(R2V["classes"])
    for p in plans:
        assert p.outline is None and not p.outline_is_wall
        assert "/" in p.plan_id and not p.plan_id.endswith(".txt")
        assert (r2v_root / (p.plan_id + ".txt")).is_file()
        assert len(p.walls) and p.rooms
        xmin, ymin, xmax, ymax = p.bounds()
        w = p.walls.reshape(-1, 2)
        for r in p.rooms:
            assert r.category in classes and r.polygon is None
            assert w[:, 0].min() <= r.seed[0] <= w[:, 0].max()
            assert w[:, 1].min() <= r.seed[1] <= w[:, 1].max()
        assert math.isclose(p.wall_thickness * p.metres_per_unit, WALL_THICKNESS_M)
    # toilet fixtures are icons; toilet rooms are 'restroom' -> toilet
    n_toilet = sum(r.category == "toilet" for p in plans for r in p.rooms)
    assert 900 < n_toilet < 1100


def test_r2v_scale_plausible(r2v_results):
    plans, _ = r2v_results
    mpu = np.array([p.metres_per_unit for p in plans])
    assert 0.012 < np.median(mpu) < 0.03          # ~0.0186 m/px (0.8 m / 43 px)
    area = np.array([(b[2] - b[0]) * (b[3] - b[1]) for b in (p.bounds() for p in plans)]) * mpu ** 2
    assert 25.0 < np.median(area) < 80.0          # wall bounding box, m^2 (~39)
    assert np.mean((area > 10) & (area < 200)) > 0.9
    rooms = np.array([len(p.rooms) for p in plans])
    assert 5 <= np.median(rooms) <= 15


# ------------------------------------------------------------- bad-input matrix


def _he_file(tmp_path: Path, name: str, content) -> Path:
    d = tmp_path / "he"
    d.mkdir(exist_ok=True)
    f = d / f"{name}.json"
    f.write_text(content if isinstance(content, str) else json.dumps(content))
    return f


SQUARE = [[0, 0], [5, 0], [5, 4], [0, 4]]


def _he(verts=None, cats=None) -> dict:
    return {"id": "x", "room_num": 1, "bbox": {"min": [0, 0], "max": [5, 4]},
            "verts": SQUARE if verts is None else verts,
            "room_category": {"Kitchen": [[0, 0, 5, 4]]} if cats is None else cats}


def _expect(f: Path, field: str, read) -> PlanError:
    with pytest.raises(PlanError) as info:
        read(f)
    err = info.value
    assert err.field == field, str(err)
    assert err.source == str(f) and f.name in str(err)
    return err


def _read_he(f):
    return read_houseexpo(f, f.parent, HE["category_map"])


def _read_r2v(f):
    return read_homes_r2v(f, f.parent, R2V["category_map"], R2V["icons"], R2V["door_width_m"])


def test_houseexpo_good_minimal(tmp_path):
    cats = {"Kitchen": [[-1, -1, 3, 5]], "Aeration": [[90, 90, 91, 91]], "Bedroom": [3, 0, 5, 4]}
    f = _he_file(tmp_path, "ok", _he(verts=SQUARE + [SQUARE[0]], cats=cats))
    plan = _read_he(f)
    assert plan.plan_id == "ok" and plan.outline.shape == (4, 2)   # closing vertex dropped
    assert [r.category for r in plan.rooms] == ["kitchen", "bedroom"]  # null dropped silently
    np.testing.assert_allclose(plan.rooms[0].polygon, [[0, 0], [3, 0], [3, 4], [0, 4]])


@pytest.mark.parametrize("name, content, field", [
    ("truncated", json.dumps(_he())[:40], "file"),
    ("empty", "", "file"),
    ("notobject", "[1, 2]", "file"),
    ("noverts", {"room_category": {"Kitchen": [[0, 0, 1, 1]]}}, "verts"),
    ("twoverts", _he(verts=[[0, 0], [1, 1]]), "verts"),
    ("nanvert", '{"verts": [[0, 0], [5, NaN], [5, 4]], "room_category": {"Kitchen": [[0, 0, 1, 1]]}}',
     "verts"),
    ("strvert", _he(verts=[[0, 0], [5, "0"], [5, 4]]), "verts"),
    ("flat", _he(verts=[[0, 0], [1, 1], [2, 2]]), "verts"),
    ("nocats", {"verts": SQUARE}, "room_category"),
    ("unknown", _he(cats={"Kitchen": [[0, 0, 1, 1]], "Foo": [[0, 0, 1, 1]]}), "room_category.Foo"),
    ("nanbox", '{"verts": [[0, 0], [5, 0], [5, 4]], "room_category": {"Kitchen": [[0, 0, Infinity, 1]]}}',
     "room_category.Kitchen[0]"),
    ("shortbox", _he(cats={"Kitchen": [[0, 0, 1, 1], [0, 0, 1]]}), "room_category.Kitchen[1]"),
    ("zerobox", _he(cats={"Kitchen": [[1, 0, 1, 3]]}), "room_category.Kitchen[0]"),
    ("outside", _he(cats={"Kitchen": [[50, 50, 52, 52]]}), "room_category.Kitchen[0]"),
    ("norooms", _he(cats={"Aeration": [[0, 0, 1, 1]]}), "rooms"),
])
def test_houseexpo_bad(tmp_path, name, content, field):
    err = _expect(_he_file(tmp_path, name, content), field, _read_he)
    if name == "truncated":
        assert "line 1 column" in err.reason and "char" in err.reason


def _r2v_file(tmp_path: Path, name: str, text: str) -> Path:
    d = tmp_path / "r2v" / "ab"
    d.mkdir(parents=True, exist_ok=True)
    f = d / f"{name}.txt"
    f.write_text(text)
    return f


BOX = ("0\t0\t100\t0\twall\t1\t1\t\n"
       "100\t0\t100\t80\twall\t1\t1\t\n"
       "100\t80\t0\t80\twall\t1\t1\t\n"
       "0\t80\t0\t0\twall\t1\t1\t\n"
       "30\t0\t70\t0\tdoor\t1\t1\t\n")


def test_r2v_good_minimal(tmp_path):
    text = (BOX + "10\t10\t30\t20\tbedroom\t1\t1\t\n"
            "50\t50\t60\t70\ttoilet\t1\t4\t\n"        # icon (fixture), ignored
            "70\t50\t90\t70\trestroom\t1\t1\n"        # no trailing tab
            "40\t40\t50\t50\tPS\t1\t1\t\n"            # mapped to null: dropped
            "60\t10\t80\t20\tspecial\t2\t\n"          # n2 missing: accepted
            "\n")
    f = _r2v_file(tmp_path, "0001", text)
    plan = read_homes_r2v(f, tmp_path / "r2v", R2V["category_map"], R2V["icons"], 0.8)
    assert plan.plan_id == "ab/0001" and plan.source == str(f)
    assert plan.walls.shape == (4, 2, 2) and plan.doors.shape == (1, 2, 2)
    assert [r.category for r in plan.rooms] == ["bedroom", "toilet"]
    np.testing.assert_allclose(plan.rooms[0].seed, [20, 15])
    assert math.isclose(plan.metres_per_unit, 0.8 / 40)
    assert math.isclose(plan.wall_thickness, WALL_THICKNESS_M / (0.8 / 40))
    assert plan.outline is None


def test_r2v_scale_fallback_without_doors(tmp_path):
    text = "".join(line + "\n" for line in BOX.splitlines() if "door" not in line) + "10\t10\t30\t20\tbedroom\t1\t1\n"
    f = _r2v_file(tmp_path, "nodoor", text)
    plan = _read_r2v(f)
    assert math.isclose(plan.metres_per_unit, 0.8 * FALLBACK_EXTENT_DOORS / math.sqrt(100 * 80))


def test_r2v_list_skips_license(tmp_path):
    for rel in ["b/2.txt", "a/1.txt", "a/LICENSE.txt", "README.txt", "x.json"]:
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("")
    assert [p.relative_to(tmp_path).as_posix() for p in list_homes_r2v(tmp_path)] == ["a/1.txt", "b/2.txt"]
    assert [p.name for p in list_houseexpo(tmp_path)] == ["x.json"]


@pytest.mark.parametrize("name, extra, field", [
    ("empty", None, "file"),
    ("columns", "10\t10\t30\t20\n", "line 6: columns"),
    ("toomany", "10\t10\t30\t20\tbedroom\t1\t1\t7\n", "line 6: columns"),
    ("nonnumeric", "10\tabc\t30\t20\tbedroom\t1\t1\n", "line 6: y1"),
    ("nonnumeric_n", "10\t10\t30\t20\tbedroom\tx\t1\n", "line 6: n1"),
    ("nan", "10\t10\t30\tnan\tbedroom\t1\t1\n", "line 6: y2"),
    ("inf", "inf\t10\t30\t20\twall\t1\t1\n", "line 6: x1"),
    ("unknown", "10\t10\t30\t20\tgarage\t1\t1\n", "line 6: category"),
    ("outside", "500\t500\t520\t510\tbedroom\t1\t1\n", "line 6: box"),
    ("norooms", "50\t50\t60\t70\ttoilet\t1\t4\n", "rooms"),
    ("nowalls", "10\t10\t30\t20\tbedroom\t1\t1\n", "walls"),
])
def test_r2v_bad(tmp_path, name, extra, field):
    if extra is None:
        text = ""
    elif name == "nowalls":
        text = extra
    else:
        text = BOX + extra
    _expect(_r2v_file(tmp_path, name, text), field, _read_r2v)


def test_r2v_bad_door_width(tmp_path):
    f = _r2v_file(tmp_path, "ok", BOX + "10\t10\t30\t20\tbedroom\t1\t1\n")
    with pytest.raises(ValueError):
        read_homes_r2v(f, f.parent, R2V["category_map"], R2V["icons"], door_width_m=0.0)
