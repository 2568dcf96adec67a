"""``spcomapgan evaluate`` and ``spcomapgan complete`` through :func:`spcomapgan.cli.main` (in-process).

evaluate: on synthetic HouseExpo plans written here (no shared data), on a few of the shared
HOME'S plans and on the shared HouseExpo samples. The central check runs the pipeline's own
stage functions (plans, rasterise, conditions, inference_models) on the same folder and asks
for byte-identical table.csv / per_plan.csv / metrics.json / examples.png under ``--split test``.
complete: the synthetic two-room map of ``test_session_mapping.py`` and the SIGVerse map room1dk5
(skipped without the data set). Checkpoints: the smoke checkpoint (procedural classes, which
are the HOME'S classes; G = 32) and a seeded random-weight generator for the HouseExpo classes.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import ROOT, shared_dataset
from test_session_mapping import CLASSES, smoke_checkpoint_path, two_room_map

from spcomapgan.cli import main
from spcomapgan.completion.checkpoint import save_checkpoint
from spcomapgan.completion.networks import UNetGenerator
from spcomapgan.pipeline.compose import compose
from spcomapgan.core.grid import FREE
from spcomapgan.pipeline.conditions import run_conditions
from spcomapgan.pipeline.inference_models import run_inference_models
from spcomapgan.pipeline.plans import run_plans
from spcomapgan.pipeline.rasterise import run_rasterise
from spcomapgan.plans.homes_r2v import list_homes_r2v
from spcomapgan.plans.store import iter_plan_records
from spcomapgan.ros.mapserver import (
    occupancy_image,
    read_map,
    read_map_values,
    write_map,
)
from spcomapgan.sessions.semantic_map import NPZ_NAME, SemanticMap

CONF = str(ROOT / "conf")
TABLE_FILES = ("table.csv", "per_plan.csv", "metrics.json", "examples.png")
SPLIT_OVERRIDES = ["plans.splits.test=3", "plans.splits.val=2"]

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("spcomapgan ")]
    assert len(lines) == 1, err
    return lines[0]


def in_range(table) -> bool:
    """Accuracies in [0, 1]; ARI in [-1, 1] (a model worse than chance scores below 0), both finite."""
    return bool(table["acc_mean"].between(0, 1).all() and table["ari_mean"].between(-1, 1).all())


def npz_arrays(path):
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


# =========================================================================== checkpoints and plans


@pytest.fixture(scope="session")
def homes_checkpoint(tmp_path_factory):
    """The smoke checkpoint in a folder named ``smoke`` (its row id)."""
    path = tmp_path_factory.mktemp("models") / "smoke" / "generator.pt"
    path.parent.mkdir()
    shutil.copy(smoke_checkpoint_path(tmp_path_factory), path)
    return path


@pytest.fixture(scope="session")
def houseexpo_checkpoint(tmp_path_factory):
    """A seeded random-weight generator for the HouseExpo classes at G = 32 (row id ``rand``)."""
    classes = compose(CONF, ["plans=houseexpo"])["plans"]["classes"]
    torch.manual_seed(0)
    gen = UNetGenerator(len(classes) + 3, len(classes), 32, base_channels=4, max_channels=8, seed_propagation=True)
    path = tmp_path_factory.mktemp("models") / "rand" / "generator.pt"
    return save_checkpoint(path, gen.eval(), {"class_names": classes, "mode": "unet"})


def write_houseexpo_plans(folder, n=7, seed=0):
    """``n`` rectangular HouseExpo homes (a kitchen, a bedroom and a living room box each) and one
    file that is not JSON (``zz_broken.json``)."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(n):
        w, h = rng.uniform(6, 12), rng.uniform(5, 9)
        cut, mid = rng.uniform(0.35, 0.65) * w, rng.uniform(0.4, 0.6) * h
        plan = {"id": f"synthetic{i}", "verts": [[0, 0], [w, 0], [w, h], [0, h]],
                "room_category": {"Kitchen": [[0, 0, cut, h]], "Bedroom": [[cut, 0, w, mid]],
                                  "Living_Room": [[cut, mid, w, h]]}}
        (folder / f"{i:02d}{'abcdefgh'[i]}.json").write_text(json.dumps(plan))
    (folder / "zz_broken.json").write_text("{not json")
    return folder


@pytest.fixture(scope="module")
def houseexpo_folder(tmp_path_factory):
    return write_houseexpo_plans(tmp_path_factory.mktemp("houseexpo") / "plans")


@pytest.fixture(scope="module")
def homes_folder(tmp_path_factory):
    """The first 12 shared HOME'S plans (relative paths kept) and a malformed file ``zz/broken.txt``."""
    root = shared_dataset("homes_r2v")
    dst = tmp_path_factory.mktemp("homes") / "plans"
    for src in list_homes_r2v(root)[:12]:
        target = dst / src.relative_to(root)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(src, target)
    (dst / "zz").mkdir()
    (dst / "zz" / "broken.txt").write_text("this is not a floor plan\n")
    return dst


def evaluate(ckpt, plans, source, out, *extra) -> int:
    return main(["evaluate", "--checkpoint", str(ckpt), "--plans", str(plans), "--source", source,
                 "--conf", CONF, "-q", *(["--out", str(out)] if out is not None else []), *map(str, extra)])


def stage_tables(tmp_path, plans, source, ckpt, overrides):
    """The pipeline's own stages on ``plans``: ``reports/inference_models`` of the checkpoint, nn and nn_wall."""
    cfg = compose(CONF, [f"plans={source}", f"plans.root={plans}", "rasterise.grid_size=32", *overrides])
    d = tmp_path / "stage"
    run_plans(cfg["plans"], d / "plans")
    run_rasterise(cfg["rasterise"], d / "plans", d / "raster", d / "reports_rasterise")
    run_conditions(cfg["conditions"], d / "raster", d / "conditions")
    name = ckpt.parent.name
    im = {**cfg["inference_models"], "methods": {name: name, "nn": "NN", "nn_wall": "NN (wall-aware)"}}
    run_inference_models(im, d / "raster", d / "conditions", ckpt.parent.parent, d / "reports")
    return d


# =========================================================================== evaluate


@pytest.mark.parametrize("which", ["houseexpo_synthetic", "homes_r2v"])
def test_evaluate_split_test_is_the_stage_table(which, request, tmp_path, capsys):
    """``--split test`` scores exactly the plans stage's test plans, and gives the stage's files byte for byte."""
    if which == "homes_r2v":
        plans, source, ckpt = request.getfixturevalue("homes_folder"), "homes_r2v", request.getfixturevalue(
            "homes_checkpoint")
    else:
        plans, source, ckpt = (request.getfixturevalue("houseexpo_folder"), "houseexpo",
                               request.getfixturevalue("houseexpo_checkpoint"))
    overrides = [a for o in SPLIT_OVERRIDES for a in ("-o", o)]
    assert evaluate(ckpt, plans, source, tmp_path / "out", "--split", "test", *overrides) == 0
    printed = capsys.readouterr().out
    stage = stage_tables(tmp_path, plans, source, ckpt, SPLIT_OVERRIDES)
    store_test = [r["plan_id"] for r in iter_plan_records(stage / "plans", "test") if "error" not in r]
    per_plan = pd.read_csv(tmp_path / "out" / "per_plan.csv")
    assert sorted(set(per_plan["plan_id"])) == sorted(store_test) and len(store_test) >= 2
    for name in TABLE_FILES:
        assert (tmp_path / "out" / name).read_bytes() == (stage / "reports" / name).read_bytes(), name
    table_md = (tmp_path / "out" / "table.md").read_text()
    assert printed.startswith(table_md) and "| NN (wall-aware) |" in table_md


@pytest.fixture(scope="module")
def houseexpo_all(houseexpo_folder, houseexpo_checkpoint, tmp_path_factory):
    out = tmp_path_factory.mktemp("houseexpo_all")
    codes = [evaluate(houseexpo_checkpoint, houseexpo_folder, "houseexpo", out / run) for run in ("a", "b")]
    return codes, out


def test_evaluate_all_rows_numbers_and_skipped(houseexpo_all):
    codes, out = houseexpo_all
    assert codes == [0, 0]
    table = pd.read_csv(out / "a" / "table.csv")
    assert list(dict.fromkeys(table["method"])) == ["rand", "nn", "nn_wall"]
    assert len(table) == 3 * 12 and (table["n"] == 7).all()
    assert in_range(table)
    per_plan = pd.read_csv(out / "a" / "per_plan.csv")
    assert sorted(set(per_plan["plan_id"])) == [f"{i:02d}{'abcdefgh'[i]}" for i in range(7)]
    assert per_plan["acc"].between(0, 1).all()
    skipped = pd.read_csv(out / "a" / "skipped.csv")
    assert list(skipped["plan_id"]) == ["zz_broken"] and skipped["file"][0].endswith("zz_broken.json")
    record = json.loads((out / "a" / "evaluate.json").read_text())
    assert (record["plans_listed"], record["plans_scored"], record["plans_skipped"]) == (8, 7, 1)


def test_evaluate_is_deterministic(houseexpo_all):
    _, out = houseexpo_all
    names = sorted(p.name for p in (out / "a").iterdir())
    assert set(TABLE_FILES) | {"table.md", "skipped.csv", "evaluate.json"} <= set(names)
    assert names == sorted(p.name for p in (out / "b").iterdir())
    for name in names:
        assert (out / "a" / name).read_bytes() == (out / "b" / name).read_bytes(), name


def test_evaluate_caption_names_the_folders_of_relative_paths(houseexpo_folder, houseexpo_checkpoint,
                                                              monkeypatch, capsys):
    """A checkpoint given by its bare file name (run in its folder) and plans given as ``.`` still name their
    folders in the table's caption, as an absolute path does."""
    monkeypatch.chdir(houseexpo_folder)
    rel = Path(os.path.relpath(houseexpo_checkpoint, houseexpo_folder))
    assert evaluate(rel, ".", "houseexpo", None) == 0
    assert f"checkpoint `generator.pt` of `rand` (32x32 grid) on the plans of `{houseexpo_folder.name}`" in (
        capsys.readouterr().out)
    monkeypatch.chdir(houseexpo_checkpoint.parent)
    assert evaluate("generator.pt", houseexpo_folder, "houseexpo", None) == 0
    assert "checkpoint `generator.pt` of `rand` " in capsys.readouterr().out


def test_evaluate_warns_naming_the_bad_plan(houseexpo_folder, houseexpo_checkpoint, caplog, capsys):
    with caplog.at_level("WARNING"):
        assert evaluate(houseexpo_checkpoint, houseexpo_folder, "houseexpo", None) == 0
    warned = [r.getMessage() for r in caplog.records if "skipped" in r.getMessage()]
    assert len(warned) == 1 and "zz_broken.json" in warned[0] and "file" in warned[0]
    assert "7 houseexpo plans" in capsys.readouterr().out


def test_evaluate_homes_all_skips_the_malformed_file(homes_folder, homes_checkpoint, tmp_path):
    assert evaluate(homes_checkpoint, homes_folder, "homes_r2v", tmp_path) == 0
    skipped = pd.read_csv(tmp_path / "skipped.csv")
    assert "zz/broken" in list(skipped["plan_id"]) and skipped["reason"].str.len().gt(0).all()
    table = pd.read_csv(tmp_path / "table.csv")
    assert list(dict.fromkeys(table["method"])) == ["smoke", "nn", "nn_wall"]
    assert (table["n"] == 12 - (len(skipped) - 1)).all()
    assert in_range(table)


def test_evaluate_houseexpo_samples(houseexpo_checkpoint, tmp_path):
    plans = shared_dataset("houseexpo_samples")
    assert evaluate(houseexpo_checkpoint, plans, "houseexpo", tmp_path, "--split", "all", "--name", "random") == 0
    table = pd.read_csv(tmp_path / "table.csv")
    assert list(dict.fromkeys(table["method"])) == ["random", "nn", "nn_wall"]
    assert in_range(table)
    assert "HouseExpo" in (tmp_path / "table.md").read_text()


def test_evaluate_user_errors(houseexpo_folder, houseexpo_checkpoint, homes_checkpoint, tmp_path, capsys):
    # a checkpoint of other classes: named, before any plan is read
    assert evaluate(homes_checkpoint, houseexpo_folder, "houseexpo", None) == 2
    line = one_error_line(capsys.readouterr().err)
    assert str(homes_checkpoint) in line and "class vocabulary" in line
    assert evaluate(houseexpo_checkpoint, houseexpo_folder, "procedural", None) == 2
    assert "--source" in one_error_line(capsys.readouterr().err)
    assert evaluate(houseexpo_checkpoint, tmp_path / "none", "houseexpo", None) == 2
    assert "none" in one_error_line(capsys.readouterr().err)
    (tmp_path / "empty").mkdir()
    assert evaluate(houseexpo_checkpoint, tmp_path / "empty", "houseexpo", None) == 2
    assert "no usable houseexpo plan" in one_error_line(capsys.readouterr().err)
    assert evaluate(houseexpo_checkpoint, houseexpo_folder, "houseexpo", None, "--name", "nn") == 2
    assert "--name" in one_error_line(capsys.readouterr().err)
    assert evaluate(houseexpo_checkpoint, houseexpo_folder, "houseexpo", None, "-o", "plans.nope=1") == 2
    assert "plans.nope" in one_error_line(capsys.readouterr().err)


# =========================================================================== complete


def complete(ckpt, map_yaml, labels, out, *extra) -> int:
    return main(["complete", "--checkpoint", str(ckpt), "--map", str(map_yaml), "--labels", str(labels),
                 "--out", str(out), "--conf", CONF, *map(str, extra)])


@pytest.fixture(scope="module")
def two_rooms(tmp_path_factory):
    """The two-room map on disk and a labels CSV: bathroom left, bedroom right, one bedroom point on the
    partition wall (snapped)."""
    base = tmp_path_factory.mktemp("two_rooms")
    m = two_room_map()
    yaml_path = write_map(base / "home.yaml", occupancy_image(m.occupancy), m.resolution, m.origin)
    xy = m.pixel_to_world(np.array([30, 40, 30]), np.array([30, 90, 60]))
    rows = [f"{x:.4f},{y:.4f},{c}" for (x, y), c in zip(xy, ["bathroom", "Bedroom", "bedroom"])]
    labels = base / "labels.csv"
    labels.write_text("x,y,class\n" + "\n".join(rows) + "\n")
    return base, yaml_path, labels, m


def test_complete_two_rooms(two_rooms, homes_checkpoint, tmp_path, capsys):
    _, yaml_path, labels, m = two_rooms
    assert complete(homes_checkpoint, yaml_path, labels, tmp_path / "a") == 0
    captured = capsys.readouterr()
    assert "1 labelled point(s)" in captured.err and "moved" in captured.err
    a = npz_arrays(tmp_path / "a" / NPZ_NAME)
    L = len(CLASSES)
    assert list(a["class_names"]) == CLASSES and a["class_probs"].shape == (32 * 32, L)
    # labelled cells keep their class
    assert list(a["cell_labels"][a["label_cell"]]) == list(a["label_class"]) == [3, 2, 2]
    px = a["labels"]
    assert px.shape == m.occupancy.shape and px.min() >= -1 and px.max() < L
    assert ((px >= 0) <= (m.occupancy == FREE)).all() and (px >= 0).sum() > 0.9 * (m.occupancy == FREE).sum()
    free_cells = a["grid_occupancy"].reshape(-1) == FREE
    assert np.allclose(a["class_probs"][free_cells].sum(axis=1), 1, atol=1e-5)
    # the map_server layer reads back with our readers
    values, doc = read_map_values(tmp_path / "a" / "semantic_map.yaml")
    assert doc["mode"] == "raw" and doc["semantic_classes"][3] == "bathroom"
    assert (values[px >= 0] == px[px >= 0]).all() and (values[m.occupancy == 1] == 100).all()
    assert (read_map(tmp_path / "a" / "semantic_map.yaml").occupancy[px >= 0] == FREE).all()
    # query answers from it: the labelled point's own class first
    smap = SemanticMap.load(tmp_path / "a")
    xy = a["label_xy"][:2]
    assert [w[0][0] for w in smap.words_at(xy, top=1)] == ["bathroom", "bedroom"]
    heard, heard_m = smap.provenance_at(xy)  # labelled classes are no hearings: every answer is the map's
    assert not heard.any() and np.isinf(heard_m).all()
    for name in ("semantic_map.png", "labels.png", "uncertainty.png", "regions.md", "session.json"):
        assert (tmp_path / "a" / name).stat().st_size > 0, name
    # deterministic
    assert complete(homes_checkpoint, yaml_path, labels, tmp_path / "b") == 0
    for name in (NPZ_NAME, "semantic_map.png", "labels.png", "semantic_map_layer.png"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


@pytest.mark.parametrize("text, row, needle", [
    ("x,y,class\n0.5,0.5,bathroom\n0.6,0.6,attic\n", "row 3", "unknown class 'attic'"),
    ("x,y,room\n0.5,0.5,bathroom\n", "row 1", "missing column(s) ['class']"),
    ("x,y,class\n0.5,0.5,bathroom\n\n90,0.5,kitchen\n", "row 4", "off the map"),
    ("x,y,class\n0.5,0.5,bathroom\n0.5,nan,kitchen\n", "row 3", "field 'y'"),
    ("x,y,class\n0.5,0.5,bathroom\n0.51,0.51,kitchen\n", "rows 2 and 3", "grid cell"),
    ("x,y,class\n", "labels.csv", "no labelled point"),
])
def test_complete_bad_labels(two_rooms, homes_checkpoint, tmp_path, capsys, text, row, needle):
    _, yaml_path, _, _ = two_rooms
    path = tmp_path / "labels.csv"
    path.write_text(text)
    assert complete(homes_checkpoint, yaml_path, path, tmp_path / "out") == 2
    line = one_error_line(capsys.readouterr().err)
    assert str(path) in line and row in line and needle in line, line
    if "unknown class" in needle:
        assert ", ".join(CLASSES) in line
    assert not (tmp_path / "out" / NPZ_NAME).exists()


def test_complete_point_too_far_from_free_space(two_rooms, homes_checkpoint, tmp_path, capsys):
    _, yaml_path, labels, _ = two_rooms
    assert complete(homes_checkpoint, yaml_path, labels, tmp_path, "-o", "session.snap_radius_m=0.05") == 2
    line = one_error_line(capsys.readouterr().err)
    assert f"{labels} row 4" in line and "more than 0.05 m" in line


def test_complete_room1dk5(homes_checkpoint, tmp_path):
    root = shared_dataset("spcomapping_sigverse")
    yaml_path = root / "map" / "room1dk5.yaml"
    m = read_map(yaml_path)
    pixels = [(240, 130, "living_room"), (175, 120, "kitchen"), (200, 205, "bedroom"), (95, 165, "bathroom"),
              (230, 88, "entrance")]
    xy = m.pixel_to_world(np.array([p[0] for p in pixels]), np.array([p[1] for p in pixels]))
    labels = tmp_path / "labels.csv"
    labels.write_text("class,x,y\n" + "".join(f"{c},{x:.4f},{y:.4f}\n" for (x, y), (_, _, c) in zip(xy, pixels)))
    assert complete(homes_checkpoint, yaml_path, labels, tmp_path / "out") == 0
    a = npz_arrays(tmp_path / "out" / NPZ_NAME)
    assert [CLASSES[k] for k in a["cell_labels"][a["label_cell"]]] == [p[2] for p in pixels]
    px = a["labels"]
    assert px.min() >= -1 and px.max() < len(CLASSES) and ((px >= 0) <= (m.occupancy == FREE)).all()
    values, _ = read_map_values(tmp_path / "out" / "semantic_map.yaml")
    assert values.shape == m.occupancy.shape and (values[px >= 0] == px[px >= 0]).all()
