import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import ndimage

from spcomapgan.completion import heldout_conditions as tc
from spcomapgan.completion.baselines import predict_batch
from spcomapgan.completion.conditions import sample_condition_labels
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.core.metrics import ari, cell_accuracy
from spcomapgan.core.render import legend
from spcomapgan.evaluation import inference_models as ev
from spcomapgan.evaluation import tables

from spcomapgan.core.config import load_params

# the table's rows and printed names: the config's, the one place they are defined
LABELS = dict(load_params(Path(__file__).resolve().parents[1] / "params.yaml")["inference_models"]["methods"])

N_CLASSES = 4
CLASS_NAMES = ["living", "kitchen", "bedroom", "bath"]


# ------------------------------------------------------------------ synthetic plans


def make_plans(n=8, G=32, seed=0):
    """Rectangular homes: an outer wall ring (outside unknown), one vertical wall and a
    horizontal wall on each side, every wall with a 2-cell door. Rooms are the
    components with the doors closed; door cells carry no label (like the rasteriser)."""
    rng = np.random.default_rng(seed)
    occ = np.full((n, G, G), UNKNOWN, np.int8)
    labels = np.full((n, G, G), NO_LABEL, np.int8)
    rooms = np.full((n, G, G), -1, np.int16)
    for i in range(n):
        o = occ[i]
        o[1:G - 1, 1:G - 1] = OCCUPIED
        o[2:G - 2, 2:G - 2] = FREE
        doors = np.zeros((G, G), bool)
        x = int(rng.integers(G // 3, 2 * G // 3))
        o[2:G - 2, x] = OCCUPIED
        d = int(rng.integers(4, G - 6))
        doors[d:d + 2, x] = True
        for lo, hi in ((2, x), (x + 1, G - 2)):
            y = int(rng.integers(G // 3, 2 * G // 3))
            o[y, lo:hi] = OCCUPIED
            d = int(rng.integers(lo, hi - 2))
            doors[y, d:d + 2] = True
        closed = o == FREE
        o[doors] = FREE
        comp, n_rooms = ndimage.label(closed)
        classes = rng.permutation(N_CLASSES)  # four rooms, all classes distinct
        for r in range(n_rooms):
            m = comp == r + 1
            rooms[i][m] = r
            labels[i][m] = classes[r % N_CLASSES]
    ids = np.array([f"plan_{i:03d}" for i in range(n)])
    return {"occupancy": occ, "labels": labels, "rooms": rooms, "plan_ids": ids,
            "metres_per_cell": np.full(n, 0.1, np.float32)}


@pytest.fixture(scope="module")
def arrays():
    return make_plans()


@pytest.fixture(scope="module")
def conditions(arrays):
    return tc.make_test_conditions(arrays, N_CLASSES)


def oracle(arrays):
    occ, labels = arrays["occupancy"], arrays["labels"]
    lookup = {occ[i].tobytes(): labels[i] for i in range(len(occ))}

    def predict(o, c):
        return np.stack([lookup[x.tobytes()] for x in o])

    return predict


def constant(o, c):
    return np.where(o == FREE, 0, NO_LABEL).astype(np.int8)


@pytest.fixture(scope="module")
def predictors(arrays):
    p = ev.baseline_predictors()
    p["oracle"] = oracle(arrays)
    p["constant"] = constant
    return p


@pytest.fixture(scope="module")
def per_plan(arrays, conditions, predictors):
    return ev.evaluate(arrays, conditions, predictors, batch_size=3, progress=False)


# ------------------------------------------------------------------ keys


def test_condition_key_scheme():
    assert tc.condition_key(0.10, True, True) == "r10_noisy_missing"
    assert tc.condition_key(0.025, False, False) == "r2.5_clean_complete"
    assert tc.condition_key(0.05, False, True) == "r5_clean_missing"
    assert tc.condition_key(0.05, True, False) == "r5_noisy_complete"
    for rate in tc.RATES:
        for noisy, missing in tc.VARIANTS:
            assert tc.parse_condition_key(tc.condition_key(rate, noisy, missing)) == (rate, noisy, missing)
    for bad in ("r10_noisy", "10_clean_complete", "r10_dirty_complete", "rx_clean_complete", "r0_clean_complete"):
        with pytest.raises(ValueError, match="condition key"):
            tc.parse_condition_key(bad)
    with pytest.raises(ValueError):
        tc.condition_key(0.0, False, False)


def test_variants_cover_all_four():
    assert sorted(tc.VARIANTS) == [(False, False), (False, True), (True, False), (True, True)]
    assert tc.RATES == (0.025, 0.05, 0.10)


# ------------------------------------------------------------------ conditions


def test_make_test_conditions_keys_and_determinism(arrays, conditions):
    expect = [tc.condition_key(r, n, m) for r in tc.RATES for n, m in tc.VARIANTS]
    assert list(conditions) == expect
    again = tc.make_test_conditions(arrays, N_CLASSES)
    for k in expect:
        c = conditions[k]
        assert c.dtype == np.int8 and c.shape == arrays["occupancy"].shape
        np.testing.assert_array_equal(c, again[k])
    # plan i depends on (seed, rate, variant, i) only: a prefix of the plans gives a prefix
    sub = {k: v[:5] for k, v in arrays.items()}
    part = tc.make_test_conditions(sub, N_CLASSES)
    for k in expect:
        np.testing.assert_array_equal(part[k], conditions[k][:5])
    # the explicit seeding recipe
    rng = np.random.default_rng(np.random.SeedSequence([0, 2, 3, 4]))
    ref = sample_condition_labels(arrays["labels"][4], arrays["rooms"][4], 0.10, rng, noise=0.10,
                                  missing=True, n_classes=N_CLASSES)
    np.testing.assert_array_equal(conditions["r10_noisy_missing"][4], ref)
    # another seed gives other conditions; plans and variants differ from one another
    other = tc.make_test_conditions(arrays, N_CLASSES, seed=1)
    assert not np.array_equal(other["r10_clean_complete"], conditions["r10_clean_complete"])
    c = conditions["r10_clean_complete"]
    assert not np.array_equal(c[0] >= 0, c[1] >= 0)


def test_make_test_conditions_respects_rate_noise_missing(arrays, conditions):
    occ, labels, rooms = arrays["occupancy"], arrays["labels"], arrays["rooms"]
    for rate in tc.RATES:
        for i in range(len(occ)):
            lab = labels[i] >= 0
            n = int(lab.sum())
            k = max(1, math.floor(rate * n + 0.5))
            clean = conditions[tc.condition_key(rate, False, False)][i]
            seeds = clean >= 0
            assert seeds.sum() == k
            assert not (seeds & ~lab).any()
            assert (occ[i][seeds] == FREE).all()
            np.testing.assert_array_equal(clean[seeds], labels[i][seeds])
            # noisy: exactly round(0.1 * k) (>= 1) seeds carry a wrong class, same cells
            noisy = conditions[tc.condition_key(rate, True, False)][i]
            assert (noisy >= 0).sum() == k
            wrong = int((noisy[noisy >= 0] != labels[i][noisy >= 0]).sum())
            assert wrong == max(1, math.floor(0.1 * k + 0.5))
            # missing: seeds in at most R - R // 2 rooms, all correct
            miss = conditions[tc.condition_key(rate, False, True)][i]
            R = len(np.unique(rooms[i][lab]))
            seeded_rooms = np.unique(rooms[i][miss >= 0])
            assert 1 <= len(seeded_rooms) <= R - R // 2
            assert (miss >= 0).sum() <= k
            np.testing.assert_array_equal(miss[miss >= 0], labels[i][miss >= 0])
            nm = conditions[tc.condition_key(rate, True, True)][i]
            assert len(np.unique(rooms[i][nm >= 0])) <= R - R // 2
            assert (nm[nm >= 0] != labels[i][nm >= 0]).any()
    # zero noise: the noisy variants equal the clean ones
    quiet = tc.make_test_conditions(arrays, N_CLASSES, rates=[0.05], noise=0.0)
    assert list(quiet) == [tc.condition_key(0.05, n, m) for n, m in tc.VARIANTS]


def test_make_test_conditions_validates(arrays):
    with pytest.raises(ValueError, match="rooms"):
        tc.make_test_conditions({k: v for k, v in arrays.items() if k != "rooms"}, N_CLASSES)
    with pytest.raises(ValueError, match="rate"):
        tc.make_test_conditions(arrays, N_CLASSES, rates=(0.0,))
    with pytest.raises(ValueError, match="duplicate"):
        tc.make_test_conditions(arrays, N_CLASSES, rates=(0.1, 0.1))
    with pytest.raises(ValueError, match="noise"):
        tc.make_test_conditions(arrays, N_CLASSES, noise=1.5)
    with pytest.raises(ValueError, match="labels"):
        tc.make_test_conditions(dict(arrays, labels=arrays["labels"][:, :5]), N_CLASSES)


# ------------------------------------------------------------------ evaluate


def test_evaluate_rows_and_known_scores(arrays, conditions, predictors, per_plan):
    n = len(arrays["occupancy"])
    assert list(per_plan.columns) == ev.PER_PLAN_COLUMNS
    assert len(per_plan) == n * len(conditions) * len(predictors)
    assert set(per_plan["method"]) == set(predictors)
    assert set(per_plan["condition"]) == set(conditions)
    row = per_plan.iloc[0]
    assert (row["method"], row["condition"], row["plan"], row["plan_id"]) == (
        "nn", "r2.5_clean_complete", 0, "plan_000")
    for key, g in per_plan.groupby("condition"):
        rate, noisy, missing = tc.parse_condition_key(key)
        assert (g["rate"] == rate).all() and (g["noisy"] == noisy).all() and (g["missing"] == missing).all()

    orc = per_plan[per_plan["method"] == "oracle"]
    assert (orc["acc"] == 1.0).all() and np.allclose(orc["ari"], 1.0)
    const = per_plan[per_plan["method"] == "constant"]
    assert np.allclose(const["ari"], 0.0)
    lab = arrays["labels"]
    share0 = [(lab[i] == 0).sum() / (lab[i] >= 0).sum() for i in range(n)]
    np.testing.assert_allclose(const[const["condition"] == "r10_clean_complete"]["acc"], share0)

    # the real baselines, checked against a direct computation
    occ = arrays["occupancy"]
    for method in ("nn", "nn_wall"):
        for key in ("r2.5_noisy_missing", "r10_clean_complete"):
            pred = predict_batch(method, occ, conditions[key])
            got = per_plan[(per_plan["method"] == method) & (per_plan["condition"] == key)]
            np.testing.assert_allclose(got["acc"], [cell_accuracy(pred[i], lab[i], occ[i]) for i in range(n)])
            np.testing.assert_allclose(got["ari"], [ari(pred[i], lab[i], occ[i]) for i in range(n)])
    nnw = per_plan[per_plan["method"] == "nn_wall"]
    assert nnw["acc"].between(0, 1).all() and nnw["acc"].mean() > 0.5
    # wall-aware NN beats Euclidean NN on clean complete seeds (walls separate the rooms)
    clean = per_plan[per_plan["condition"] == "r10_clean_complete"]
    assert clean[clean["method"] == "nn_wall"]["acc"].mean() > clean[clean["method"] == "nn"]["acc"].mean()


def test_evaluate_batching_does_not_matter(arrays, conditions, predictors, per_plan):
    sub = {k: conditions[k] for k in ("r5_clean_missing", "r10_noisy_complete")}
    one = ev.evaluate(arrays, sub, predictors, batch_size=64, progress=False)
    ref = per_plan[per_plan["condition"].isin(list(sub))].reset_index(drop=True)
    pd.testing.assert_frame_equal(one, ref)


def test_evaluate_validates(arrays, conditions):
    one = {"r10_clean_complete": conditions["r10_clean_complete"]}
    with pytest.raises(ValueError, match="'broken'"):
        ev.evaluate(arrays, one, {"broken": lambda o, c: o[:, :-1]}, progress=False)
    with pytest.raises(ValueError, match="'floaty'"):
        ev.evaluate(arrays, one, {"floaty": lambda o, c: o.astype(float)}, progress=False)
    with pytest.raises(ValueError, match="'short'"):
        ev.evaluate(arrays, one, {"short": lambda o, c: o[:1]}, batch_size=4, progress=False)
    with pytest.raises(ValueError, match="callable"):
        ev.evaluate(arrays, one, {"x": 3}, progress=False)
    with pytest.raises(ValueError, match="method name"):
        ev.evaluate(arrays, one, {"a/b": constant}, progress=False)
    with pytest.raises(ValueError, match="condition key"):
        ev.evaluate(arrays, {"ten": one["r10_clean_complete"]}, {"c": constant}, progress=False)
    with pytest.raises(ValueError, match="shape"):
        ev.evaluate(arrays, {"r10_clean_complete": one["r10_clean_complete"][:3]}, {"c": constant},
                    progress=False)
    with pytest.raises(ValueError, match="batch_size"):
        ev.evaluate(arrays, one, {"c": constant}, batch_size=0, progress=False)


def test_model_predictor_wraps_a_tensor_model(arrays, conditions):
    torch = pytest.importorskip("torch")
    L = N_CLASSES

    def predict_labels(model, x):  # stand-in generator: argmax of the class channels, -1 off free
        assert isinstance(x, torch.Tensor) and x.shape[1] == L + 3
        lab = x[:, :L].argmax(1)
        free = x[:, L:L + 2].sum(1) == 0
        return torch.where(free, lab, torch.full_like(lab, -1))

    fn = ev.model_predictor(predict_labels, None, L)
    one = {"r10_clean_complete": conditions["r10_clean_complete"]}
    df = ev.evaluate(arrays, one, {"fake": fn}, progress=False)
    assert len(df) == len(arrays["occupancy"]) and df["acc"].between(0, 1).all()
    out = ev.run_predictors(arrays, one["r10_clean_complete"], {"fake": fn})
    assert out["fake"].dtype == np.int8 and out["fake"].shape == arrays["occupancy"].shape


# ------------------------------------------------------------------ summary


def test_summarise_table_and_flat_metrics(per_plan, conditions, predictors):
    summary = ev.summarise_table(per_plan)
    assert list(summary.columns) == ev.SUMMARY_COLUMNS
    assert len(summary) == len(conditions) * len(predictors)
    assert (summary["n"] == 8).all()
    orc = summary[summary["method"] == "oracle"]
    assert (orc["acc_mean"] == 1.0).all() and (orc["acc_std"] == 0.0).all()
    g = per_plan[(per_plan["method"] == "nn") & (per_plan["condition"] == "r5_noisy_missing")]
    row = summary[(summary["method"] == "nn") & (summary["condition"] == "r5_noisy_missing")].iloc[0]
    assert row["acc_mean"] == pytest.approx(g["acc"].mean())
    assert row["ari_std"] == pytest.approx(g["ari"].std(ddof=1))

    flat = ev.flat_metrics(summary)
    expect = {f"{m}/{k.split('_', 1)[0]}/{k.split('_', 1)[1]}/{s}"
              for m in predictors for k in conditions for s in ("acc", "acc_std", "ari", "ari_std")}
    assert set(flat) == expect
    assert "nn_wall/r10/clean_complete/acc" in flat and "oracle/r2.5/noisy_missing/ari" in flat
    assert list(flat) == sorted(flat)
    for v in flat.values():
        assert v is None or round(v, 4) == v
    assert flat["nn/r5/noisy_missing/acc"] == round(row["acc_mean"], 4)
    assert flat["oracle/r10/clean_complete/acc"] == 1.0


def test_summary_ignores_nan_plans():
    df = pd.DataFrame({"method": ["a"] * 3, "condition": ["r10_clean_complete"] * 3, "rate": [0.1] * 3,
                       "noisy": [False] * 3, "missing": [False] * 3, "plan": [0, 1, 2],
                       "plan_id": ["x", "y", "z"], "acc": [0.5, np.nan, 1.0], "ari": [0.2, np.nan, 0.4]})
    s = ev.summarise_table(df)
    assert s.iloc[0]["n"] == 2 and s.iloc[0]["acc_mean"] == pytest.approx(0.75)
    flat = ev.flat_metrics(s)
    assert flat["a/r10/clean_complete/ari"] == 0.3


# ------------------------------------------------------------------ markdown


def test_markdown_table_rows_and_paper_figures(per_plan):
    summary = ev.summarise_table(per_plan)
    order = ["oracle", "nn", "nn_wall", "sngan"]
    md = ev.markdown_table(summary, "HouseExpo", order, "Test split, 8 plans.", labels=LABELS)
    assert "Test split, 8 plans." in md
    for label in ("| NN |", "| NN (wall-aware) |", "| oracle |", "| constant |", "| SNGAN |"):
        assert label in md
    for fig in ("0.578 / 0.481", "0.552 / 0.343"):
        assert fig in md
    assert "protocol differs" in md
    for h in ("Clean, complete", "Clean, missing", "Noisy, complete", "Noisy, missing"):
        assert h in md
    # methods_order is honoured; listed methods without results get dashes
    table = md.split("### Clean, complete")[1].split("###")[0]
    rows = [ln for ln in table.splitlines() if ln.startswith("| ") and not ln.startswith("| method")]
    assert [r.split("|")[1].strip() for r in rows] == ["oracle", "NN", "NN (wall-aware)", "SNGAN", "constant"]
    assert rows[3].count("–") == 3
    assert "**1.000**±0.00 / **1.000**±0.00" in rows[0]
    # one cell: mean±std of acc / ari
    nn = summary[(summary["method"] == "nn") & (summary["condition"] == "r10_clean_complete")].iloc[0]
    assert f"{nn['acc_mean']:.3f}±{nn['acc_std']:.2f} / {nn['ari_mean']:.3f}±{nn['ari_std']:.2f}" in rows[1]

    homes = ev.markdown_table(summary, "homes_r2v", order, None)
    assert "0.741 / 0.576" in homes and "0.494 / 0.305" in homes and "0.578" not in homes
    proc = ev.markdown_table(summary, "procedural", order, None)
    for fig in ("0.578 / 0.481", "0.552 / 0.343", "0.741 / 0.576", "0.494 / 0.305"):
        assert fig in proc
    assert "reports no figures for procedural" in proc


def test_paper_figures_are_spec_figures():
    got = {(k, m, v["acc"], v["ari"]) for k, e in ev.PAPER.items() for m, v in e["methods"].items()}
    assert got == {("houseexpo", "sngan", 0.578, 0.481), ("houseexpo", "nn", 0.552, 0.343),
                   ("homes", "unet_noise", 0.741, 0.576), ("homes", "nn", 0.494, 0.305)}
    assert all(e["rate"] == 0.10 for e in ev.PAPER.values())
    assert ev.paper_entry("HOME'S (R2V)") is ev.PAPER["homes"]
    assert ev.paper_entry("houseexpo") is ev.PAPER["houseexpo"]
    assert ev.paper_entry("procedural") is None


# ------------------------------------------------------------------ figure and files


def _figure(arrays, conditions, predictors, idx=(0, 3, 5), cell_px=4):
    key = "r10_noisy_missing"
    preds = ev.run_predictors(arrays, conditions[key], predictors)
    return ev.figure_examples(arrays, conditions, preds, CLASS_NAMES, list(idx), key, cell_px=cell_px)


def test_figure_examples_size(arrays, conditions, predictors):
    G = arrays["occupancy"].shape[1]
    for idx, cell_px in (((0, 3, 5), 4), ((7,), 2)):
        img = _figure(arrays, conditions, predictors, idx, cell_px)
        cols = 2 + len(predictors)
        tile_h, tile_w = G * cell_px + 16, G * cell_px
        width = cols * (tile_w + 4) + 4
        height = len(idx) * (tile_h + 4) + 4 + legend(CLASS_NAMES, width).shape[0]
        assert img.shape == (height, width, 3) and img.dtype == np.uint8
    # the condition tile shows seeds in class colours and free unlabelled cells white
    img = _figure(arrays, conditions, predictors, (0,), 1)
    tile = img[4 + 16: 4 + 16 + G, 4 + G + 4: 4 + G + 4 + G]
    cond = conditions["r10_noisy_missing"][0]
    occ = arrays["occupancy"][0]
    assert (tile[(occ == FREE) & (cond < 0)] == 255).all()
    assert not (tile[cond >= 0] == 255).all(axis=-1).any()


def test_figure_examples_validates(arrays, conditions, predictors):
    key = "r10_clean_complete"
    preds = {"nn": predict_batch("nn", arrays["occupancy"], conditions[key])}
    with pytest.raises(ValueError, match="condition_key"):
        ev.figure_examples(arrays, conditions, preds, CLASS_NAMES, [0], "r11_clean_complete")
    with pytest.raises(ValueError, match="plan_indices"):
        ev.figure_examples(arrays, conditions, preds, CLASS_NAMES, [8], key)
    with pytest.raises(ValueError, match="class_names"):
        ev.figure_examples(arrays, conditions, preds, CLASS_NAMES[:2], [0], key)
    with pytest.raises(ValueError, match="'nn'"):
        ev.figure_examples(arrays, conditions, {"nn": preds["nn"][:2]}, CLASS_NAMES, [0], key)


def test_write_reports_is_byte_deterministic(tmp_path, arrays, conditions, predictors, per_plan):
    summary = ev.summarise_table(per_plan)
    fig = _figure(arrays, conditions, predictors)
    order = ["nn", "nn_wall", "oracle", "constant"]
    a, b = tmp_path / "a", tmp_path / "b"
    ev.write_reports(a, per_plan, summary, fig, "HouseExpo", order)
    # shuffled inputs give the same bytes
    ev.write_reports(b, per_plan.sample(frac=1.0, random_state=1), summary.sample(frac=1.0, random_state=2),
                     fig.copy(), "HouseExpo", order)
    names = ["metrics.json", "table.csv", "per_plan.csv", "table.md", "examples.png"]
    assert sorted(p.name for p in a.iterdir()) == sorted(names)
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name

    assert json.loads((a / "metrics.json").read_text()) == ev.flat_metrics(summary)
    back = pd.read_csv(a / "per_plan.csv")
    assert list(back.columns) == ev.PER_PLAN_COLUMNS and len(back) == len(per_plan)
    assert list(dict.fromkeys(back["method"])) == order
    assert back["noisy"].dtype == bool
    table = pd.read_csv(a / "table.csv")
    assert list(table.columns) == ev.SUMMARY_COLUMNS and len(table) == len(summary)
    np.testing.assert_allclose(
        table.sort_values(["method", "condition"])["acc_mean"].to_numpy(),
        summary.sort_values(["method", "condition"])["acc_mean"].to_numpy(), atol=1e-6)
    assert "0.578 / 0.481" in (a / "table.md").read_text()
    assert (a / "per_plan.csv").read_text().splitlines()[1].startswith("nn,r2.5_clean_complete,0.025,false,false,0,plan_000,")

    c = tmp_path / "c"
    ev.write_reports(c, per_plan, summary, None, "HouseExpo", order)
    assert not (c / "examples.png").exists() and (c / "table.md").exists()


# ------------------------------------------------------------------ shared table machinery


def test_label_from_the_given_names_else_the_id():
    assert tables.label("sngan", LABELS) == "SNGAN" and tables.label("nn_wall", LABELS) == "NN (wall-aware)"
    assert tables.label("oracle", LABELS) == "oracle" and tables.label("sngan") == "sngan"
    assert tables.label("sngan", {"sngan": "GAN"}) == "GAN"


def test_method_order_and_sort_rows():
    assert tables.ordered_methods(["b", "a", "z"], ["z", "y", "z"]) == ["z", "y", "a", "b"]
    rank = tables.method_rank(["c"], then=["b", "c"])
    assert sorted(["a", "b", "c", "d"], key=rank) == ["c", "b", "a", "d"]
    df = pd.DataFrame({"method": ["a", "b", "a", "b"], "condition": ["half", "all", "all", "half"],
                       "home": [1, 0, 0, 1]})
    out = tables.sort_rows(df, ["b"], ["condition", "home"],
                           column_ranks={"condition": {"all": 0, "half": 1}.get})
    assert list(zip(out["method"], out["condition"])) == [("b", "all"), ("b", "half"), ("a", "all"),
                                                          ("a", "half")]
    assert list(out.columns) == list(df.columns) and list(out.index) == [0, 1, 2, 3]


def test_number_and_csv_formats():
    assert tables.round_metric(float("nan")) is None and str(tables.round_metric(-0.00001)) == "0.0"
    assert tables.format_mean_std(0.51234, 0.0456) == "0.512±0.05"
    assert tables.format_mean_std(float("nan"), 0.1) == "–" and tables.format_mean_std(0.5, None) == "0.500"
    assert tables.best_mean([0.5004, float("nan"), 0.4]) == 0.5 and tables.best_mean([float("nan")]) is None
    assert tables.mean_std_cell(0.4996, 0.1, 0.5) == "**0.500**±0.10"
    assert tables.mean_std_cell(0.4, 0.1, 0.5) == "0.400±0.10"
    assert tables.count_range([3, 3]) == "3" and tables.count_range([4, 2]) == "2–4" and tables.count_range([]) == "–"
    df = pd.DataFrame({"method": ["x"], "rate": [0.025], "noisy": [True], "n": [np.int64(3)],
                       "acc": [-1e-9], "ari": [float("nan")]})
    assert tables.csv_rows(df, list(df.columns)) == [["x", "0.025", "true", "3", "0.000000", "nan"]]
    assert tables.table_lines(["a", "b"], [[1, "x"]]) == ["| a | b |", "|---|---|", "| 1 | x |"]
    with pytest.raises(ValueError, match="missing columns"):
        tables.check_columns("t", df, ["method", "plan"])
    with pytest.raises(ValueError, match="fig"):
        tables.check_image("fig", np.zeros((4, 4), np.uint8))


def test_tables_and_figures_print_own_labels(arrays, conditions, predictors, per_plan):
    summary = ev.summarise_table(per_plan)
    md = ev.markdown_table(summary, "HouseExpo", labels={"nn": "Nearest"})
    assert "| Nearest |" in md and "| NN |" not in md
    assert "| NN (wall-aware) |" not in md and "| nn_wall |" in md
    key = "r10_noisy_missing"
    preds = ev.run_predictors(arrays, conditions[key], predictors)
    default = ev.figure_examples(arrays, conditions, preds, CLASS_NAMES, [0], key)
    own = ev.figure_examples(arrays, conditions, preds, CLASS_NAMES, [0], key, labels={"nn": "Nearest"})
    assert default.shape == own.shape and not np.array_equal(default, own)


def test_headline_metrics_pick_the_best_member_and_name_missing_keys():
    from spcomapgan.evaluation.tables import headline_metrics

    flat = {"a/r10/x/acc": 0.5, "a/r10/x/ari": 0.1, "b/r10/x/acc": 0.7, "b/r10/x/ari": 0.2,
            "c/r10/x/acc": 0.7, "c/r10/x/ari": 0.9, "nn/r10/x/acc": 0.6, "nn/r10/x/ari": 0.3}
    out = headline_metrics(flat, ["r10/x"], ["acc", "ari"], methods=["nn"], best_of={"best": ["a", "b", "c"]})
    # ties on the first stat go to the first member listed
    assert out == {"r10/x/best/method": "b", "r10/x/best/acc": 0.7, "r10/x/best/ari": 0.2,
                   "r10/x/nn/acc": 0.6, "r10/x/nn/ari": 0.3}
    with pytest.raises(ValueError, match="inference_models.headline: the table has no metric 'd/r10/x/acc'"):
        headline_metrics(flat, ["r10/x"], ["acc"], methods=["d"], where="inference_models.headline")


def test_headline_config_names_rows_and_conditions_of_the_tables():
    """A method renamed in `infer.methods` must not leave the headline pointing at nothing."""
    import yaml

    params = yaml.safe_load((Path(__file__).resolve().parents[1] / "params.yaml").read_text())
    head = params["semantic_mapping"]["headline"]
    assert set(head["methods"]) <= set(params["semantic_mapping"]["methods"])
    assert set(head["conditions"]) <= {"all", "half", "detour_all", "detour_half"}
    im = params["inference_models"]["headline"]
    assert im["baseline"] in params["inference_models"]["methods"]
