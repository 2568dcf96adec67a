"""The semantic-mapping table (spcomapgan.evaluation.semantic_mapping, its figures in
spcomapgan.evaluation.semantic_figures): scores, summary, markdown, figures, files."""

import json
from pathlib import Path
import math

import numpy as np
import pandas as pd
import pytest

from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.evaluation import semantic_figures as sf
from spcomapgan.evaluation import semantic_mapping as se
from spcomapgan.evaluation.tables import label

from spcomapgan.core.config import load_params

# the stage's methods and printed names: the config's, the one place they are defined
LABELS = dict(load_params(Path(__file__).resolve().parents[1] / "params.yaml")["semantic_mapping"]["methods"])
METHODS = list(LABELS)

F, O, U = FREE, OCCUPIED, UNKNOWN
TRUE_NAMES = ["living", "kitchen"]
CLASS_NAMES = ["living_room", "kitchen"]

# ------------------------------------------------------------------ a hand-made 3 x 4 grid
# E = the 7 free labelled cells; (1, 3) is free but unlabelled, row 2 is wall / outside.
OCC = np.array([[F, F, F, F],
                [F, F, F, F],
                [O, O, U, U]], np.int8)
LAB = np.array([[0, 0, 1, 1],
                [0, 0, 1, -1],
                [-1, -1, -1, -1]], np.int8)
PRED_NAMES = np.array([["living", "living", "living", "kitchen"],
                       ["living", "", "kitchen", "kitchen"],
                       ["", "", "", ""]])
PRED_LABELS = np.array([[5, 5, 5, 7],
                        [5, 9, 7, 7],
                        [-1, -1, -1, -1]])


def test_hand_computed_scores():
    s = se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES)
    assert set(s) == {"word_acc", "class_acc", "class_f1", "ari"}
    # right: (0,0) (0,1) (1,0) (0,3) (1,2); wrong: (1,1) no name, (0,2) living for kitchen
    assert s["word_acc"] == pytest.approx(5 / 7)
    # living: TP 3, FP 1, FN 1, TN 2 -> acc 5/7, F1 6/8; kitchen: TP 2, FN 1, TN 4 -> acc 6/7, F1 4/5
    assert s["class_acc"] == pytest.approx((5 / 7 + 6 / 7) / 2)
    assert s["class_f1"] == pytest.approx((0.75 + 0.8) / 2)
    # contingency {0: {5: 3, 9: 1}, 1: {5: 1, 7: 2}}: sum C(n_ij, 2) = 4, rows 9, cols 7,
    # expected 9 * 7 / 21 = 3, max 8 -> (4 - 3) / (8 - 3)
    assert s["ari"] == pytest.approx(0.2)


def test_name_predicted_but_absent_from_the_home_scores_f1_zero():
    occ = np.zeros((1, 2), np.int8)
    lab = np.zeros((1, 2), np.int8)
    s = se.score_run(occ, lab, np.array([[0, 1]]), np.array([["living", "kitchen"]]), TRUE_NAMES)
    assert s["word_acc"] == pytest.approx(0.5)
    # living: TP 1, FN 1 -> acc 1/2, F1 2/3; kitchen: FP 1 -> acc 1/2, F1 0
    assert s["class_acc"] == pytest.approx(0.5)
    assert s["class_f1"] == pytest.approx(1 / 3)


def test_unknown_names_are_misses_not_names():
    occ = np.zeros((1, 2), np.int8)
    lab = np.zeros((1, 2), np.int8)
    s = se.score_run(occ, lab, np.array([[0, 0]]), np.array([["living", "garage"]], dtype=object), TRUE_NAMES)
    # only 'living' is scored: TP 1, FN 1 -> acc 1/2, F1 2/3
    assert s["class_acc"] == pytest.approx(0.5)
    assert s["class_f1"] == pytest.approx(2 / 3)


def test_perfect_prediction_scores_one():
    names = np.where(LAB >= 0, np.array(TRUE_NAMES + [""])[LAB], "")
    s = se.score_run(OCC, LAB, LAB, names, TRUE_NAMES)
    assert s == {"word_acc": 1.0, "class_acc": 1.0, "class_f1": 1.0, "ari": 1.0}


def test_concept_relabelling_keeps_ari_but_names_decide_word_accuracy():
    concepts = np.where(LAB >= 0, 40 - 7 * LAB, -1)  # concept ids 40 and 33
    right = np.where(LAB >= 0, np.array(TRUE_NAMES + [""])[LAB], "")
    swapped = np.where(LAB >= 0, np.array(TRUE_NAMES[::-1] + [""])[LAB], "")
    a = se.score_run(OCC, LAB, concepts, right, TRUE_NAMES)
    b = se.score_run(OCC, LAB, concepts, swapped, TRUE_NAMES)
    assert a["ari"] == b["ari"] == pytest.approx(1.0)
    assert a["word_acc"] == 1.0 and b["word_acc"] == 0.0
    assert b["class_f1"] == 0.0


def test_empty_evaluation_set_gives_nan():
    occ = np.full((2, 2), OCCUPIED, np.int8)
    lab = np.full((2, 2), NO_LABEL, np.int8)
    s = se.score_run(occ, lab, lab, np.full((2, 2), ""), TRUE_NAMES)
    assert all(math.isnan(v) for v in s.values())


def test_score_run_validates_inputs():
    with pytest.raises(ValueError, match="pred_labels.*shape"):
        se.score_run(OCC, LAB, PRED_LABELS[:2], PRED_NAMES, TRUE_NAMES)
    with pytest.raises(ValueError, match="pred_names.*shape"):
        se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES[:, :3], TRUE_NAMES)
    with pytest.raises(ValueError, match="labels.*shape"):
        se.score_run(OCC, LAB.T, PRED_LABELS, PRED_NAMES, TRUE_NAMES)
    with pytest.raises(ValueError, match="pred_names.*strings"):
        se.score_run(OCC, LAB, PRED_LABELS, PRED_LABELS, TRUE_NAMES)
    with pytest.raises(ValueError, match="class index 1"):
        se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, ["living"])
    with pytest.raises(ValueError, match="integer"):
        se.score_run(OCC, LAB.astype(float), PRED_LABELS, PRED_NAMES, TRUE_NAMES)


# ------------------------------------------------------------------ run records


def home(G=8, split=4):
    """A G x G home: outer wall ring, a vertical wall at ``split`` with a door; living | kitchen."""
    occ = np.full((G, G), OCCUPIED, np.int8)
    occ[1:-1, 1:-1] = FREE
    occ[1:-1, split] = OCCUPIED
    occ[G // 2, split] = FREE  # door, unlabelled
    occ[0, :2] = UNKNOWN
    lab = np.full((G, G), NO_LABEL, np.int8)
    lab[1:-1, 1:split] = 0
    lab[1:-1, split + 1:-1] = 1
    lab[occ != FREE] = NO_LABEL
    lab[G // 2, split] = NO_LABEL
    return occ, lab


def record(method, condition, h, seed, n_wrong=0, entropy=True, G=8):
    """A run whose map is right except for the first ``n_wrong`` kitchen cells (called living)."""
    occ, lab = home(G, split=3 + h % 2)
    names = np.where(lab >= 0, np.array(TRUE_NAMES + [""])[lab], "").astype(object)
    pred = np.where(lab >= 0, lab, -1).astype(np.int16)
    kitchen = np.argwhere(lab == 1)[:n_wrong]
    for y, x in kitchen:
        names[y, x] = "living"
        pred[y, x] = 0
    rec = {"method": method, "condition": condition, "home": h, "plan_id": f"home_{h:02d}", "seed": seed,
           "occupancy": occ, "labels": lab, "pred_labels": pred, "pred_names": names, "true_names": TRUE_NAMES}
    if entropy:
        rec["entropy"] = np.where(occ == FREE, np.linspace(0, math.log(2), occ.size).reshape(occ.shape), 0.0)
    return rec


def records():
    out = []
    wrong = {"spcomapgan": 0, "spcomapgan_noise": 2, "spcomapgan_path": 3, "spcomapgan_mrf": 1, "spcomapping": 4,
             "spcoa": 6}
    for m in METHODS:
        for c in se.CONDITIONS:
            for h in (0, 1):
                for seed in (0, 1):
                    n = wrong[m] + (2 if c == "half" else 0) + seed
                    out.append(record(m, c, h, seed, n_wrong=n, entropy=m.startswith("spcomapgan")))
    return out


@pytest.fixture(scope="module")
def per_run():
    return se.score_runs(records())


@pytest.fixture(scope="module")
def summary(per_run):
    return se.summarise(per_run)


def test_score_runs_rows(per_run):
    assert list(per_run.columns) == se.PER_RUN_COLUMNS
    assert len(per_run) == len(METHODS) * 2 * 2 * 2
    row = per_run[(per_run.method == "spcomapgan") & (per_run.condition == "all") & (per_run.seed == 0)]
    assert (row[["word_acc", "class_acc", "class_f1", "ari"]].to_numpy() == 1.0).all()
    assert set(per_run["plan_id"]) == {"home_00", "home_01"}
    r = record("x", "half", 0, 0, n_wrong=3)
    s = se.score_run(r["occupancy"], r["labels"], r["pred_labels"], r["pred_names"], TRUE_NAMES)
    got = se.score_runs([r]).iloc[0]
    assert [got[k] for k in se.STATS] == [s[k] for k in se.STATS]
    n_e = int(((r["occupancy"] == FREE) & (r["labels"] >= 0)).sum())
    assert s["word_acc"] == pytest.approx(1 - 3 / n_e)


def test_score_runs_validates_records():
    good = record("spcomapgan", "all", 0, 0)
    with pytest.raises(ValueError, match=r"records\[0\].*unknown condition 'quarter'"):
        se.score_runs([dict(good, condition="quarter")])
    with pytest.raises(ValueError, match=r"records\[1\].*pred_labels.*shape"):
        se.score_runs([good, dict(good, seed=1, pred_labels=good["pred_labels"][:4])])
    with pytest.raises(ValueError, match="entropy.*shape"):
        se.score_runs([dict(good, entropy=np.zeros((3, 3)))])
    with pytest.raises(ValueError, match="duplicate run"):
        se.score_runs([good, good])
    with pytest.raises(ValueError, match="missing.*pred_names"):
        se.score_runs([{k: v for k, v in good.items() if k != "pred_names"}])
    with pytest.raises(ValueError, match="method"):
        se.score_runs([dict(good, method="a/b")])
    with pytest.raises(ValueError, match="home"):
        se.score_runs([dict(good, home="0")])


def test_summary(per_run, summary):
    assert list(summary.columns) == se.SUMMARY_COLUMNS
    assert list(summary["method"]) == [m for m in sorted(METHODS) for _ in (0, 1)]  # table order: write_reports
    assert list(summary["condition"]) == ["all", "half"] * len(METHODS)
    assert (summary["n"] == 4).all() and (summary["n_homes"] == 2).all() and (summary["n_seeds"] == 2).all()
    g = per_run[(per_run.method == "spcoa") & (per_run.condition == "half")]
    r = summary[(summary.method == "spcoa") & (summary.condition == "half")].iloc[0]
    for s in se.STATS:
        assert r[f"{s}_mean"] == pytest.approx(g[s].mean())
        assert r[f"{s}_std"] == pytest.approx(g[s].std(ddof=1))
    with pytest.raises(ValueError, match="missing columns"):
        se.summarise(per_run.drop(columns="ari"))
    with pytest.raises(ValueError, match="unknown conditions"):
        se.summarise(per_run.assign(condition="third"))


def test_flat_metrics(summary):
    flat = se.flat_metrics(summary)
    expected = {f"{m}/{c}/{s}{x}" for m in METHODS for c in se.CONDITIONS for s in se.STATS
                for x in ("", "_std")}
    assert set(flat) == expected
    assert list(flat) == sorted(flat)
    assert 0.9 < flat["spcomapgan/all/word_acc"] < 1.0  # seed 1 gets one cell wrong
    r = summary[(summary.method == "spcomapping") & (summary.condition == "half")].iloc[0]
    assert flat["spcomapping/half/ari"] == round(r["ari_mean"], 4)
    assert all(v == round(v, 4) for v in flat.values())


def test_markdown_table(summary):
    md = se.markdown_table(summary, "procedural", METHODS, caption="test caption", labels=LABELS)
    assert md.startswith("## Semantic mapping: procedural\n") and "test caption" in md
    for m in METHODS:
        assert f"| {label(m, LABELS)} |" in md
    for group in ("all observations", "up to T/2"):
        for stat in ("word acc.", "class acc.", "class F1", "ARI"):
            assert f"{group}: {stat}" in md
    for fig in ("0.444", "0.405", "0.284", "0.117", "0.248", "0.150"):
        assert fig in md
    assert "differ" in md
    row = next(line for line in md.splitlines() if line.startswith("| SpCoMapGAN |"))
    assert row.count("**") == 2 * 8  # the best in every column
    assert "±" in row
    # methods_order: listed first, a listed method without results gets dashes
    md2 = se.markdown_table(summary, "procedural", methods_order=["spcoa", "nothing"], labels=LABELS)
    rows = [line.split("|")[1].strip() for line in md2.splitlines() if line.startswith("| ")]
    assert rows[1:4] == ["SpCoA", "nothing", "SpCoMapGAN"]  # the unlisted ones follow by id
    assert "| nothing | " + " | ".join(["–"] * 8) + " |" in md2
    # own printed names, in the table and in the paper's block
    md3 = se.markdown_table(summary, "procedural", labels={"spcoa": "A"})
    assert md3.count("| A |") == 2 and "| spcomapgan |" in md3 and "SpCoA" not in md3


def test_markdown_with_one_condition(summary):
    md = se.markdown_table(summary[summary.condition == "half"], "x", labels=LABELS)
    row = next(line for line in md.splitlines() if line.startswith("| SpCoA |"))
    cells = [c.strip() for c in row.split("|")[2:-1]]
    assert cells[:4] == ["–"] * 4 and all(c != "–" for c in cells[4:])


# ------------------------------------------------------------------ figures


def _sheet_size(n_rows, n_cols, G, cell_px, pad=4, caption=16):
    h, w = G * cell_px + caption, G * cell_px
    return n_rows * (h + pad) + pad, n_cols * (w + pad) + pad


def test_figure_maps_size_and_colours():
    rows = records()
    img = sf.figure_maps(rows, CLASS_NAMES, TRUE_NAMES, methods_order=METHODS, cell_px=4)
    H, W = _sheet_size(4, 1 + len(METHODS), 8, 4)  # 2 homes x 2 conditions
    legend_cols = max(1, W // 150)
    legend_h = -(-len(CLASS_NAMES) // legend_cols) * 18 + 6
    assert img.dtype == np.uint8 and img.shape == (H + legend_h, W, 3)
    # a perfect SpCoMapGAN map looks exactly like the ground truth
    gt = img[4 + 16: 4 + 16 + 32, 4: 4 + 32]
    gan = img[4 + 16: 4 + 16 + 32, 4 + 36: 4 + 36 + 32]
    assert np.array_equal(gt, gan)


def test_figure_maps_unknown_names_white_and_missing_runs():
    r = record("spcoa", "all", 0, 0)
    names = r["pred_names"].copy()
    names[names == "kitchen"] = "pantry"
    img = sf.figure_maps([dict(r, pred_names=names), record("spcomapgan", "half", 0, 0)],
                         CLASS_NAMES, TRUE_NAMES, cell_px=2)
    H, W = _sheet_size(2, 3, 8, 2)  # (home 0, all), (home 0, half); GT + 2 methods
    assert img.shape[:2][1] == W and img.shape[0] > H
    spcoa = img[4 + 16: 4 + 16 + 16, 4 + 2 * 20: 4 + 2 * 20 + 16]
    y, x = np.argwhere(r["labels"] == 1)[0]
    assert (spcoa[2 * y, 2 * x] == 255).all()  # 'pantry' is no class: white
    with pytest.raises(ValueError, match="class_names"):
        sf.figure_maps([r], ["living_room"], TRUE_NAMES)
    with pytest.raises(ValueError, match="same shape"):
        sf.figure_maps([r, record("spcomapgan", "all", 0, 0, G=10)], CLASS_NAMES, TRUE_NAMES)
    with pytest.raises(ValueError, match="cell_px"):
        sf.figure_maps([r], CLASS_NAMES, TRUE_NAMES, cell_px=0)


def test_figure_uncertainty_size():
    rows = records()
    img = sf.figure_uncertainty(rows, cell_px=4)
    H, W = _sheet_size(4, 4, 8, 4)  # four SpCoMapGAN variants give entropy
    assert img.dtype == np.uint8 and img.shape == (H + 34, W, 3)
    tile = img[4 + 16: 4 + 16 + 32, 4: 4 + 32]
    occ = rows[0]["occupancy"]
    assert (tile[0, 8] == (40, 40, 40)).all()  # a wall
    assert (tile[0, 0] == (205, 205, 205)).all()  # outside
    with pytest.raises(ValueError, match="no run gives an entropy map"):
        sf.figure_uncertainty([record("spcoa", "all", 0, 0, entropy=False)])
    # an all-NaN map (the infer stage's "no posterior") counts as none
    nan_map = dict(record("spcoa", "all", 0, 0), entropy=np.full((8, 8), np.nan, np.float32))
    one = sf.figure_uncertainty([nan_map, record("spcomapgan", "all", 0, 0)], cell_px=4)
    assert one.shape[:2] == (_sheet_size(1, 1, 8, 4)[0] + 34, _sheet_size(1, 1, 8, 4)[1])
    assert occ[0, 2] == OCCUPIED and occ[0, 0] == UNKNOWN


# ------------------------------------------------------------------ files


def test_write_reports_byte_identical(tmp_path, per_run, summary):
    rows = records()
    maps = sf.figure_maps(rows, CLASS_NAMES, TRUE_NAMES, methods_order=METHODS)
    unc = sf.figure_uncertainty(rows, methods_order=METHODS)
    files = ["metrics.json", "table.csv", "per_run.csv", "table.md", "maps.png", "uncertainty.png"]
    se.write_reports(tmp_path / "a", per_run, summary, maps, unc, "procedural", METHODS, labels=LABELS)
    shuffled = per_run.sample(frac=1.0, random_state=0)
    se.write_reports(tmp_path / "b", shuffled, summary.iloc[::-1], maps, unc, "procedural", METHODS, labels=LABELS)
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == sorted(files)
    flat = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert flat == se.flat_metrics(summary)
    lines = (tmp_path / "a" / "per_run.csv").read_text().splitlines()
    assert lines[0] == ",".join(se.PER_RUN_COLUMNS)
    assert lines[1] == "spcomapgan,all,0,home_00,0,1.000000,1.000000,1.000000,1.000000"
    table = pd.read_csv(tmp_path / "a" / "table.csv")
    assert list(table.columns) == se.SUMMARY_COLUMNS and len(table) == len(summary)
    se.write_reports(tmp_path / "c", per_run, summary, None, None, "procedural")
    assert not (tmp_path / "c" / "maps.png").exists()
    with pytest.raises(ValueError, match="maps_figure"):
        se.write_reports(tmp_path / "d", per_run, summary, maps[..., 0], None, "procedural")
