"""The plans and rasterise stages on a folder of bad HouseExpo files: skip with a list, or stop (strict)."""

from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest
from conftest import ROOT

from spcomapgan.pipeline.compose import compose
from spcomapgan.pipeline.plans import run_plans
from spcomapgan.pipeline.rasterise import run_rasterise
from spcomapgan.plans import PlanError
from spcomapgan.plans.sources import SOURCES, assign_splits
from spcomapgan.raster.rasterise import BadPlanWarning
from spcomapgan.raster.shards import load_split

GOOD = {
    "id": "good", "room_num": 2, "bbox": {"min": [0, 0], "max": [8, 5]},
    "verts": [[0, 0], [8, 0], [8, 5], [0, 5]],
    "room_category": {"Kitchen": [[0, 0, 3, 5]], "Living_Room": [[3, 0, 8, 5]]},
}


def _variant(**changes):
    d = json.loads(json.dumps(GOOD))
    d.update(changes)
    return json.dumps(d)


BAD_FILES = {
    "truncated": (json.dumps(GOOD)[:60], "file"),
    "empty": ("", "file"),
    "two_vertices": (_variant(verts=[[0, 0], [8, 0]]), "verts"),
    "nan_coordinate": (_variant(verts=[[0, 0], [8, 0], [8, float("nan")], [0, 5]]), "verts"),
    "unknown_category": (_variant(room_category={"Throne_Room": [[0, 0, 3, 5]]}), "room_category.Throne_Room"),
    "label_outside": (_variant(room_category={"Kitchen": [[50, 50, 53, 55]]}), "room_category.Kitchen"),
    # a contour that encloses nothing: every vertex on one line
    "no_free_space": (_variant(verts=[[0, 0], [4, 0], [8, 0]], room_category={"Kitchen": [[0, 0, 3, 0]]}), "verts"),
}


@pytest.fixture
def bad_folder(tmp_path):
    root = tmp_path / "houseexpo"
    root.mkdir()
    for i in range(3):
        (root / f"good_{i}.json").write_text(json.dumps(GOOD))
    for name, (text, _) in BAD_FILES.items():
        (root / f"{name}.json").write_text(text)
    return root


def _configs(root, strict=False):
    cfg = compose(ROOT / "conf", ["plans=houseexpo", f"plans.root={root}", "plans.splits.val=0",
                                  "plans.splits.test=0", "rasterise.grid_size=32", f"rasterise.strict={strict}"])
    return cfg["plans"], cfg["rasterise"]


def test_bad_plans_are_skipped_and_listed(bad_folder, tmp_path):
    plans_cfg, raster_cfg = _configs(bad_folder)
    run_plans(plans_cfg, tmp_path / "plans")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run_rasterise(raster_cfg, tmp_path / "plans", tmp_path / "raster", tmp_path / "reports")
    assert any(issubclass(w.category, BadPlanWarning) and f"skipped {len(BAD_FILES)}" in str(w.message)
               for w in caught)
    with open(tmp_path / "reports" / "skipped.csv") as fh:
        rows = {r["plan_id"]: r for r in csv.DictReader(fh)}
    assert set(rows) == set(BAD_FILES)
    for name, (_, field) in BAD_FILES.items():
        assert rows[name]["file"].endswith(f"{name}.json")
        if field is not None:
            assert rows[name]["field"].startswith(field), (name, rows[name])
        assert rows[name]["reason"]
    arrays = load_split(tmp_path / "raster", "train")
    assert sorted(arrays["plan_ids"]) == ["good_0", "good_1", "good_2"]
    stats = json.loads((tmp_path / "reports" / "stats.json").read_text())
    assert stats["skipped"] == len(BAD_FILES) and stats["splits"]["train"]["plans"] == 3
    assert (tmp_path / "reports" / "preview.png").stat().st_size > 0


def test_strict_stops_naming_file_and_field_and_writes_nothing(bad_folder, tmp_path):
    plans_cfg, raster_cfg = _configs(bad_folder, strict=True)
    run_plans(plans_cfg, tmp_path / "plans")
    with pytest.raises(PlanError) as err:
        run_rasterise(raster_cfg, tmp_path / "plans", tmp_path / "raster", tmp_path / "reports")
    assert ".json" in str(err.value) and "field" in str(err.value)
    assert not (tmp_path / "raster").exists(), "a failed run leaves no half-written output"


def test_outputs_are_byte_identical(bad_folder, tmp_path):
    plans_cfg, raster_cfg = _configs(bad_folder)
    digests = []
    for run in ("a", "b"):
        run_plans(plans_cfg, tmp_path / run / "plans")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run_rasterise(raster_cfg, tmp_path / run / "plans", tmp_path / run / "raster", tmp_path / run / "rep")
        files = sorted(p for p in (tmp_path / run).rglob("*") if p.is_file())
        digests.append({p.relative_to(tmp_path / run).as_posix(): p.read_bytes() for p in files})
    assert digests[0].keys() == digests[1].keys()
    for name in digests[0]:
        assert digests[0][name] == digests[1][name], name


def test_split_assignment_is_stable(bad_folder, tmp_path):
    ids = [f"plan_{i:03d}" for i in range(100)]
    a = assign_splits(ids, 0, {"train": -1, "val": 10, "test": 20})
    assert [len(a[s]) for s in ("train", "val", "test")] == [70, 10, 20]
    assert not set(a["train"]) & set(a["test"])
    b = assign_splits(ids + ["plan_new"], 0, {"train": -1, "val": 10, "test": 20})
    moved = set(a["test"]) ^ set(b["test"])
    assert len(moved) <= 2, "adding a plan moves at most one plan out of test"
    assert np.array_equal(a["val"], assign_splits(ids, 0, {"train": -1, "val": 10, "test": 20})["val"])


def test_unknown_source_is_refused_naming_the_known_ones(tmp_path):
    plans_cfg = compose(ROOT / "conf", ["plans.source=floorplanner"], validate=False)["plans"]  # the stage's own check
    with pytest.raises(ValueError, match=r"plans\.source.*'floorplanner'") as err:
        run_plans(plans_cfg, tmp_path / "plans")
    assert all(name in str(err.value) for name in ("procedural", "houseexpo", "homes_r2v"))
    assert not (tmp_path / "plans").exists(), "a refused source leaves no output"


def test_every_plans_config_names_a_registered_source():
    for path in sorted((ROOT / "conf" / "plans").glob("*.yaml")):
        plans_cfg = compose(ROOT / "conf", [f"plans={path.stem}"])["plans"]
        assert plans_cfg["source"] in SOURCES, path.name

