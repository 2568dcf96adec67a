"""The semantic-mapping table (spcomapgan.evaluation.semantic_mapping, its figures in
spcomapgan.evaluation.semantic_figures): scores, summary, markdown, figures, files."""

import json
from pathlib import Path
import math

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import adjusted_rand_score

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
    assert list(s) == [*se.STATS, "far_frac"]
    assert se.STATS[:3] == ["word_acc", "class_f1", "ari"] and se.STATS[-1] == "class_acc"
    # no observation mask: no far cells to score
    assert math.isnan(s["word_acc_far"]) and math.isnan(s["ari_far"]) and math.isnan(s["far_frac"])
    # right: (0,0) (0,1) (1,0) (0,3) (1,2); wrong: (1,1) no name, (0,2) living for kitchen
    assert s["word_acc"] == pytest.approx(5 / 7)
    # living: TP 3, FP 1, FN 1, TN 2 -> acc 5/7, F1 6/8; kitchen: TP 2, FN 1, TN 4 -> acc 6/7, F1 4/5
    assert s["class_acc"] == pytest.approx((5 / 7 + 6 / 7) / 2)
    assert s["class_f1"] == pytest.approx((0.75 + 0.8) / 2)
    # contingency {0: {5: 3, 9: 1}, 1: {5: 1, 7: 2}}: sum C(n_ij, 2) = 4, rows 9, cols 7,
    # expected 9 * 7 / 21 = 3, max 8 -> (4 - 3) / (8 - 3)
    assert s["ari"] == pytest.approx(0.2)


def test_far_scores_by_hand():
    observed = np.zeros(OCC.shape, bool)
    observed[0, 0] = True
    # 1 m cells, radius 1.5 m: far are (0,2) (2 m), (0,3) (3 m), (1,2) (2.24 m), (1,3) (3.16 m, unlabelled);
    # (1,1) is 1.41 m away, row 2 is not free
    s = se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES, observed=observed, metres_per_cell=1.0,
                     far_radius_m=1.5)
    # E and far: (0,2) kitchen called living, (0,3) and (1,2) kitchen called kitchen
    assert s["word_acc_far"] == pytest.approx(2 / 3)
    assert s["ari_far"] == pytest.approx(adjusted_rand_score([1, 1, 1], [5, 7, 7]))
    assert s["far_frac"] == pytest.approx(3 / 7)
    # the scores over all of E do not change
    plain = se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES)
    assert all(s[k] == plain[k] for k in ("word_acc", "class_f1", "ari", "class_acc"))
    # half the cell size: every cell is within 1.5 m of (0, 0) -> no far cell, far scores NaN
    near = se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES, observed=observed, metres_per_cell=0.5,
                        far_radius_m=1.5)
    assert math.isnan(near["word_acc_far"]) and math.isnan(near["ari_far"]) and near["far_frac"] == 0.0
    assert near["word_acc"] == plain["word_acc"]
    # nothing observed: every free cell is far, the far scores are the scores over E
    blind = se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES, observed=np.zeros(OCC.shape, bool),
                         metres_per_cell=1.0)
    assert blind["word_acc_far"] == plain["word_acc"] and blind["ari_far"] == plain["ari"]
    assert blind["far_frac"] == 1.0
    with pytest.raises(ValueError, match="metres_per_cell"):
        se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES, observed=observed)
    with pytest.raises(ValueError, match="observed.*shape"):
        se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES, observed=observed[:2], metres_per_cell=1.0)
    with pytest.raises(ValueError, match="radius_m"):
        se.score_run(OCC, LAB, PRED_LABELS, PRED_NAMES, TRUE_NAMES, observed=observed, metres_per_cell=1.0,
                     far_radius_m=-1.0)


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
    observed = np.zeros(OCC.shape, bool)
    observed[0, 0] = True
    s = se.score_run(OCC, LAB, LAB, names, TRUE_NAMES, observed=observed, metres_per_cell=1.0, far_radius_m=1.5)
    assert {k: s[k] for k in se.STATS} == dict.fromkeys(se.STATS, 1.0)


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


def record(method, condition, h, seed, n_wrong=0, entropy=True, G=8, observed=True):
    """A run whose map is right except for the first ``n_wrong`` kitchen cells (called living).

    With ``observed``: the living room's first column is observed, cells of 0.25 m; at the default
    1 m radius the far cells of ``E`` are the kitchen's cells at least 5 cells to the right of it.
    """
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
    if observed:
        seen = np.zeros(occ.shape, bool)
        seen[1:-1, 1] = True
        rec |= {"observed": seen, "metres_per_cell": 0.25}
    return rec


WRONG = {"spcomapgan": 0, "spcomapgan_noise": 2, "spcomapgan_path": 3, "spcomapgan_mrf": 1, "spcomapping": 4,
         "spcoa": 6}


def records():
    out = []
    for i, m in enumerate(METHODS):
        for c in se.CONDITIONS:
            for h in (0, 1):
                for seed in (0, 1):
                    n = WRONG.get(m, i) + (2 if c.endswith("half") else 0) + (1 if c.startswith("detour") else 0) + seed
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
    assert len(per_run) == len(METHODS) * 4 * 2 * 2
    assert list(se.CONDITIONS) == ["all", "half", "detour_all", "detour_half"]
    row = per_run[(per_run.method == "spcomapgan") & (per_run.condition == "all") & (per_run.seed == 0)]
    assert (row[se.STATS].to_numpy() == 1.0).all()
    assert set(per_run["plan_id"]) == {"home_00", "home_01"}
    r = record("x", "half", 0, 0, n_wrong=3)
    s = se.score_run(r["occupancy"], r["labels"], r["pred_labels"], r["pred_names"], TRUE_NAMES,
                     observed=r["observed"], metres_per_cell=r["metres_per_cell"])
    got = se.score_runs([r]).iloc[0]
    assert [got[k] for k in [*se.STATS, "far_frac"]] == [s[k] for k in [*se.STATS, "far_frac"]]
    n_e = int(((r["occupancy"] == FREE) & (r["labels"] >= 0)).sum())
    assert s["word_acc"] == pytest.approx(1 - 3 / n_e)
    # home 0: kitchen columns 4..6, observed column 1: only column 6 (1.25 m away) is far at 1 m;
    # the first 3 kitchen cells (row 1) are wrong, one of them, (1, 6), far
    assert s["far_frac"] == pytest.approx(6 / n_e)
    assert s["word_acc_far"] == pytest.approx(5 / 6)
    wide = se.score_runs([r], far_radius_m=0.5).iloc[0]  # columns 4..6 are far at 0.5 m
    assert wide["far_frac"] == pytest.approx(18 / n_e) and wide["word_acc_far"] == pytest.approx(15 / 18)
    assert wide["word_acc"] == got["word_acc"]
    # a run without an observation mask: far scores NaN, the others as before
    blind = se.score_runs([{k: v for k, v in r.items() if k not in ("observed", "metres_per_cell")}]).iloc[0]
    assert math.isnan(blind["word_acc_far"]) and math.isnan(blind["far_frac"])
    assert blind["word_acc"] == got["word_acc"]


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
    with pytest.raises(ValueError, match=r"records\[0\].*observed.*boolean"):
        se.score_runs([dict(good, observed=good["observed"].astype(int))])
    with pytest.raises(ValueError, match=r"records\[0\].*observed.*shape"):
        se.score_runs([dict(good, observed=good["observed"][:4])])
    with pytest.raises(ValueError, match=r"records\[0\].*metres_per_cell"):
        se.score_runs([{k: v for k, v in good.items() if k != "metres_per_cell"}])
    with pytest.raises(ValueError, match="far_radius_m"):
        se.score_runs([good], far_radius_m=-0.1)


def test_summary(per_run, summary):
    assert list(summary.columns) == se.SUMMARY_COLUMNS
    assert list(summary["method"]) == [m for m in sorted(METHODS) for _ in range(4)]  # table order: write_reports
    assert list(summary["condition"]) == list(se.CONDITIONS) * len(METHODS)
    assert (summary["n"] == 4).all() and (summary["n_homes"] == 2).all() and (summary["n_seeds"] == 2).all()
    assert (summary["n_far"] == 4).all()
    g = per_run[(per_run.method == "spcoa") & (per_run.condition == "detour_half")]
    r = summary[(summary.method == "spcoa") & (summary.condition == "detour_half")].iloc[0]
    for s in se.STATS:
        assert r[f"{s}_mean"] == pytest.approx(g[s].mean())
        assert r[f"{s}_std"] == pytest.approx(g[s].std(ddof=1))
    assert r["far_frac_mean"] == pytest.approx(g["far_frac"].mean())
    with pytest.raises(ValueError, match="missing columns"):
        se.summarise(per_run.drop(columns="ari_far"))
    with pytest.raises(ValueError, match="unknown conditions"):
        se.summarise(per_run.assign(condition="third"))


def test_summary_far_scores_without_far_cells():
    # observed everywhere: no far cell in any run; far means NaN, n_far 0, the rest scored
    rows = []
    for seed in (0, 1):
        r = record("spcoa", "half", 0, seed, n_wrong=seed)
        rows.append(dict(r, observed=r["occupancy"] == FREE))
    per_run = se.score_runs(rows)
    assert per_run["word_acc_far"].isna().all() and (per_run["far_frac"] == 0.0).all()
    row = se.summarise(per_run).iloc[0]
    assert math.isnan(row["word_acc_far_mean"]) and math.isnan(row["ari_far_std"])
    assert row["n_far"] == 0 and row["n"] == 2 and row["far_frac_mean"] == 0.0
    flat = se.flat_metrics(se.summarise(per_run))
    assert flat["spcoa/half/word_acc_far"] is None and flat["spcoa/half/far_frac"] == 0.0
    md = se.markdown_table(se.summarise(per_run), "x")
    assert "Far cells: 0.0 % of *E* on average; far scores over 0 runs." in md


def test_flat_metrics(summary):
    flat = se.flat_metrics(summary)
    expected = {f"{m}/{c}/{s}{x}" for m in METHODS for c in se.CONDITIONS for s in se.STATS
                for x in ("", "_std")}
    expected |= {f"{m}/{c}/far_frac" for m in METHODS for c in se.CONDITIONS}
    assert set(flat) == expected
    assert list(flat) == sorted(flat)
    assert 0.9 < flat["spcomapgan/all/word_acc"] < 1.0  # seed 1 gets one cell wrong
    r = summary[(summary.method == "spcomapping") & (summary.condition == "half")].iloc[0]
    assert flat["spcomapping/half/ari"] == round(r["ari_mean"], 4)
    assert flat["spcoa/detour_all/ari_far"] == round(
        summary[(summary.method == "spcoa") & (summary.condition == "detour_all")].iloc[0]["ari_far_mean"], 4)
    assert all(v == round(v, 4) for v in flat.values())


def _sub_table(md, condition):
    """The lines of the sub-table of ``condition``: from its heading to the next heading."""
    lines = md.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("### ") and f"(`{condition}`)" in line)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("#")), len(lines))
    return lines[start:end]


def test_markdown_table(summary):
    md = se.markdown_table(summary, "procedural", METHODS, caption="test caption", labels=LABELS, far_radius_m=1.0)
    assert md.startswith("## Semantic mapping: procedural\n") and "test caption" in md
    assert "farther than 1 m from every observed cell" in md and "dominated by true negatives" in md
    headings = [line for line in md.splitlines() if line.startswith("### ")]
    assert headings == ["### All observations (`all`)", "### Observations up to T/2 (`half`)",
                        "### Detour tour: all observations (`detour_all`)", "### Detour tour: up to T/2 (`detour_half`)",
                        "### The paper's figures (Table II)"]
    for c in se.CONDITIONS:
        sub = _sub_table(md, c)
        header = next(line for line in sub if line.startswith("| method"))
        # the lead scores first, class accuracy (the paper's) last
        assert header == "| method | word acc. | class F1 | ARI | far word acc. | far ARI | class acc. |"
        assert any(line.startswith("Far cells: ") and "of *E* on average; far scores over 4 runs." in line
                   for line in sub)
        for m in METHODS:
            assert any(line.startswith(f"| {label(m, LABELS)} |") for line in sub)
        row = next(line for line in sub if line.startswith(f"| {LABELS['spcomapgan']} |"))
        # the best in every column but far ARI, which is degenerate (0 for a perfect map whose far
        # cells hold one class) on these synthetic homes
        assert row.count("**") >= 2 * 5
        assert "±" in row
    for fig in ("0.444", "0.405", "0.284", "0.117", "0.248", "0.150"):
        assert fig in md
    assert "differ" in md
    # methods_order: listed first, a listed method without results gets dashes
    md2 = se.markdown_table(summary, "procedural", methods_order=["spcoa", "nothing"], labels=LABELS)
    rows = [line.split("|")[1].strip() for line in _sub_table(md2, "half") if line.startswith("| ")]
    # the unlisted ones follow by id
    rest = sorted(m for m in METHODS if m != "spcoa")
    assert rows[1:] == [LABELS["spcoa"], "nothing", *(LABELS[m] for m in rest)]
    assert "| nothing | " + " | ".join(["–"] * 6) + " |" in md2
    # own printed names, in the table and in the paper's block
    md3 = se.markdown_table(summary, "procedural", labels={"spcoa": "A"})
    assert md3.count("| A |") == 4 + 1 and "| spcomapgan |" in md3 and "SpCoA" not in md3
    assert "farther than 0.5 m" in se.markdown_table(summary, "x", far_radius_m=0.5)


def test_markdown_with_one_condition(summary):
    md = se.markdown_table(summary[summary.condition == "detour_half"], "x", labels=LABELS)
    headings = [line for line in md.splitlines() if line.startswith("### ")]
    assert headings == ["### Detour tour: up to T/2 (`detour_half`)", "### The paper's figures (Table II)"]
    row = next(line for line in _sub_table(md, "detour_half") if line.startswith(f"| {LABELS['spcoa']} |"))
    cells = [c.strip() for c in row.split("|")[2:-1]]
    assert len(cells) == 6 and all(c != "–" for c in cells)
    # the paper's block compares the `half` condition, absent here
    paper = next(line for line in md.splitlines() if line.startswith(f"| {LABELS['spcoa']} | 0.248"))
    assert paper.endswith("| – | – |")


# ------------------------------------------------------------------ figures


def _sheet_size(n_rows, n_cols, G, cell_px, pad=4, caption=16):
    h, w = G * cell_px + caption, G * cell_px
    return n_rows * (h + pad) + pad, n_cols * (w + pad) + pad


def test_figure_maps_size_and_colours():
    rows = records()
    img = sf.figure_maps(rows, CLASS_NAMES, TRUE_NAMES, methods_order=METHODS, cell_px=4)
    H, W = _sheet_size(8, 1 + len(METHODS), 8, 4)  # 2 homes x 4 conditions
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
    n_entropy = sum(m.startswith("spcomapgan") for m in METHODS)  # the SpCoMapGAN variants give entropy
    H, W = _sheet_size(8, n_entropy, 8, 4)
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
    assert lines[1] == "spcomapgan,all,0,home_00,0," + ",".join(["1.000000"] * 6) + ",0.200000"
    table = pd.read_csv(tmp_path / "a" / "table.csv")
    assert list(table.columns) == se.SUMMARY_COLUMNS and len(table) == len(summary)
    se.write_reports(tmp_path / "c", per_run, summary, None, None, "procedural")
    assert not (tmp_path / "c" / "maps.png").exists()
    with pytest.raises(ValueError, match="maps_figure"):
        se.write_reports(tmp_path / "d", per_run, summary, maps[..., 0], None, "procedural")


def test_shuffled_runs_give_byte_identical_files(tmp_path, per_run):
    """Records in any order: the same per-run scores, summary and files, byte for byte."""
    rows = records()
    order = np.random.default_rng(1).permutation(len(rows))
    shuffled = se.score_runs([rows[i] for i in order])
    pd.testing.assert_frame_equal(se.summarise(shuffled), se.summarise(per_run))
    for name, df in (("a", per_run), ("b", shuffled)):
        se.write_reports(tmp_path / name, df, se.summarise(df), None, None, "procedural", METHODS, labels=LABELS,
                         far_radius_m=1.0)
    for f in ("metrics.json", "table.csv", "per_run.csv", "table.md"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f


def test_figures_draw_every_condition():
    rows = [record("spcomapgan", c, 0, 0) for c in reversed(list(se.CONDITIONS))]
    panels, _ = sf._panels(rows, None)
    assert list(panels) == [(0, c) for c in se.CONDITIONS]  # rows in table order
    img = sf.figure_maps(rows, CLASS_NAMES, TRUE_NAMES, cell_px=2)
    H, W = _sheet_size(4, 2, 8, 2)  # one row per condition: GT + 1 method
    assert img.shape[1] == W and img.shape[0] > H
    unc = sf.figure_uncertainty(rows, cell_px=2)
    assert unc.shape[:2] == (_sheet_size(4, 1, 8, 2)[0] + 34, _sheet_size(4, 1, 8, 2)[1])
