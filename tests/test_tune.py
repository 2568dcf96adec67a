"""The tune stage: grid expansion, the choice and its tie rule, the files, and the stage end to end
on a tiny store whose test runs are unreadable (the stage must not touch them)."""

from __future__ import annotations

import copy
import json
import math

import cv2
import numpy as np
import pandas as pd
import pytest
from conftest import ROOT

from spcomapgan.pipeline.compose import compose
from spcomapgan.evaluation.semantic_mapping import STATS
from spcomapgan.evaluation.tuning import (
    FIT_COLUMNS,
    check_tune_config,
    choose_best,
    figure_sensitivity,
    grid_columns,
    grid_points,
    run_criterion,
    summarise_grid,
    tuned_section,
    write_outputs,
)
from spcomapgan.pipeline.observe import run_observe
from spcomapgan.pipeline.plans import run_plans
from spcomapgan.pipeline.rasterise import run_rasterise
from spcomapgan.pipeline.tune import run_tune

INFER = {
    "methods": {"spcomapping": "SpCoMapping", "spcoa": "SpCoA"},
    "count_scale": 100, "tfidf": False,
    "spcomapping": {"sampler": "spcomapping", "n_concepts": 120, "gamma": 2.1, "n_sweeps": 100},
    "spcoa": {"sampler": "spcoa", "n_concepts": 10, "n_positions": 5, "n_sweeps": 100},
}


def _cfg(**methods):
    methods = methods or {"spcomapping_tuned": {"base": "spcomapping",
                                                "grid": {"n_concepts": [10, 30], "gamma": [1.5, 2.1, 3.0]}},
                          "spcoa_tuned": {"base": "spcoa", "grid": {"n_concepts": [5, 10], "n_positions": [5]}}}
    return {"infer": copy.deepcopy(INFER), "criterion": ["word_acc", "ari"], "methods": methods,
            "sensitivity": {"method": "spcomapping_tuned", "x": "gamma", "lines": "n_concepts"}}


# --------------------------------------------------------------------------- grid and config


def test_grid_points_in_config_order_last_param_fastest():
    pts = grid_points({"n_concepts": [10, 30], "gamma": [1.5, 2.1, 3.0]})
    assert pts == [{"n_concepts": 10, "gamma": 1.5}, {"n_concepts": 10, "gamma": 2.1},
                   {"n_concepts": 10, "gamma": 3.0}, {"n_concepts": 30, "gamma": 1.5},
                   {"n_concepts": 30, "gamma": 2.1}, {"n_concepts": 30, "gamma": 3.0}]
    assert grid_points({"b": ["x", "y"], "a": [1]}) == [{"b": "x", "a": 1}, {"b": "y", "a": 1}]
    assert grid_points({}) == [{}]


def test_tuned_section_replaces_the_base_keys_and_leaves_the_base_alone():
    cfg = _cfg()
    sec = tuned_section(cfg["infer"], "spcomapping_tuned", "spcomapping", {"n_concepts": np.int64(30), "gamma": 3.0})
    assert sec == {"sampler": "spcomapping", "n_concepts": 30, "gamma": 3.0, "n_sweeps": 100}
    assert type(sec["n_concepts"]) is int
    assert cfg["infer"]["spcomapping"]["n_concepts"] == 120
    with pytest.raises(ValueError, match=r"tune\.methods\.spcomapping_tuned\.grid\.beta"):
        tuned_section(cfg["infer"], "spcomapping_tuned", "spcomapping", {"beta": 0.5})


@pytest.mark.parametrize("edit, match", [
    (lambda c: c["methods"]["spcoa_tuned"].update(base="nope"), r"spcoa_tuned\.base: unknown method 'nope'"),
    (lambda c: c["methods"]["spcoa_tuned"].update(grid={}), r"spcoa_tuned\.grid: expected a non-empty"),
    (lambda c: c["methods"]["spcoa_tuned"]["grid"].update(n_concepts=5), r"grid\.n_concepts: expected a list"),
    (lambda c: c["methods"]["spcoa_tuned"]["grid"].update(n_concepts="5"), r"grid\.n_concepts: expected a list"),
    (lambda c: c["methods"]["spcoa_tuned"]["grid"].update(n_concepts=[]), r"grid\.n_concepts: the list .* empty"),
    (lambda c: c["methods"]["spcoa_tuned"]["grid"].update(n_concepts=[5, 5]), r"grid\.n_concepts: values repeat"),
    (lambda c: c["methods"]["spcoa_tuned"]["grid"].update(kappa0=[1.0]),
     r"tune\.methods\.spcoa_tuned\.grid\.kappa0: infer\.spcoa has no key"),
    (lambda c: c["methods"]["spcoa_tuned"]["grid"].update(sampler=["spcoa"]), r"grid\.sampler: not a hyperparameter"),
    (lambda c: c["infer"]["spcoa"].update(tuned=True), r"spcoa_tuned\.base: infer\.spcoa is itself tuned"),
    (lambda c: c.update(criterion=["word_acc", "accuracy"]), r"tune\.criterion: unknown"),
    (lambda c: c.update(criterion=[]), r"tune\.criterion: expected a non-empty list"),
    (lambda c: c.update(methods={}), r"tune\.methods: expected a non-empty mapping"),
    (lambda c: c.pop("infer"), r"tune\.infer"),
    (lambda c: c["sensitivity"].update(x="n_positions"), r"tune\.sensitivity\.x"),
])
def test_the_tune_section_is_validated(edit, match):
    cfg = _cfg()
    edit(cfg)
    with pytest.raises(ValueError, match=match):
        check_tune_config(cfg)


def test_the_proposed_default_config_validates_against_the_default_infer_section():
    params = compose(ROOT / "conf")
    # the search reads only the base sections of the infer section, so other infer edits do not rerun it
    assert set(params["tune"]["infer"]) == {"methods", "count_scale", "tfidf", "spcomapping", "spcoa"}
    assert params["tune"]["infer"]["spcomapping"] == params["infer"]["spcomapping"]
    cfg = check_tune_config(params["tune"])
    assert cfg["criterion"] == ["word_acc", "ari"] and cfg["tour"] == "greedy" and cfg["far_radius_m"] == 1.0
    assert len(grid_points(cfg["methods"]["spcomapping_tuned"]["grid"])) == 12
    assert len(grid_points(cfg["methods"]["spcoa_tuned"]["grid"])) == 9


# --------------------------------------------------------------------------- criterion and choice


def test_run_criterion_counts_nan_as_zero():
    assert run_criterion({"word_acc": 0.5, "ari": 0.3, "class_f1": 9.0}, ["word_acc", "ari"]) == (pytest.approx(0.4), 0)
    value, n_nan = run_criterion({"word_acc": 0.5, "ari": math.nan}, ["word_acc", "ari"])
    assert value == pytest.approx(0.25) and n_nan == 1


def _fake_fits(cfg, criterion_of):
    """Two fitted runs per point whose criterion stats average to ``criterion_of(method, point)``."""
    rows = []
    for name, spec in cfg["methods"].items():
        for i, _ in enumerate(grid_points(spec["grid"])):
            c = criterion_of(name, i)
            for home, d in ((0, -0.1), (1, 0.1)):
                scores = {s: 0.5 for s in STATS} | {"word_acc": c + d, "ari": c - d}
                crit, n_nan = run_criterion(scores, cfg["criterion"])
                rows.append({"method": name, "point": i, "condition": "all", "home": home, "plan_id": f"p{home}",
                             "seed": 0, **scores, "criterion": crit, "n_nan": n_nan})
    return pd.DataFrame(rows, columns=FIT_COLUMNS)


def test_choose_best_takes_the_largest_criterion_and_ties_go_to_the_first_point():
    cfg = check_tune_config(_cfg())
    # spcomapping_tuned: points 2 and 4 tie at the top -> point 2 (n_concepts 10, gamma 3.0)
    table = {"spcomapping_tuned": [0.1, 0.2, 0.6, 0.3, 0.6, 0.5], "spcoa_tuned": [0.4, 0.4]}
    per_fit = _fake_fits(cfg, lambda m, i: table[m][i])
    grid = summarise_grid(per_fit, cfg["methods"])
    assert list(grid["criterion"].round(6)) == [0.1, 0.2, 0.6, 0.3, 0.6, 0.5, 0.4, 0.4]
    assert list(grid["n"]) == [2] * 8
    assert grid.loc[0, "word_acc_mean"] == pytest.approx(0.1) and grid.loc[0, "word_acc_std"] == pytest.approx(
        np.std([0.0, 0.2], ddof=1))
    grid, best = choose_best(grid, cfg["methods"])
    assert best == {"spcomapping_tuned": {"gamma": 3.0, "n_concepts": 10},
                    "spcoa_tuned": {"n_concepts": 5, "n_positions": 5}}
    assert list(grid.index[grid["best"]]) == [2, 6]
    assert all(type(v) in (int, float) for b in best.values() for v in b.values())


def test_choose_best_needs_a_scored_point():
    cfg = check_tune_config(_cfg())
    grid = summarise_grid(pd.DataFrame(columns=FIT_COLUMNS), cfg["methods"])
    with pytest.raises(ValueError, match="no grid point was scored"):
        choose_best(grid, cfg["methods"])


# --------------------------------------------------------------------------- files


def test_write_outputs_files(tmp_path):
    cfg = check_tune_config(_cfg())
    per_fit = _fake_fits(cfg, lambda m, i: 0.1 * (i + 1) if m == "spcomapping_tuned" else 0.3)
    per_fit.loc[0, "ari"] = math.nan  # a NaN score: counted as 0
    per_fit.loc[0, "criterion"], per_fit.loc[0, "n_nan"] = run_criterion(per_fit.loc[0], cfg["criterion"])
    grid, best = choose_best(summarise_grid(per_fit, cfg["methods"]), cfg["methods"])
    labels = {"spcomapping_tuned": "SpCoMapping (tuned)"}
    fig = figure_sensitivity(grid, "spcomapping_tuned", "gamma", "n_concepts", cfg["criterion"], labels)
    report_cfg = {**cfg, "infer": INFER}
    write_outputs(tmp_path / "tuned", tmp_path / "rep", per_fit, grid, best, report_cfg, fig, labels)

    assert json.loads((tmp_path / "tuned" / "best.json").read_text()) == {
        "spcoa_tuned": {"n_concepts": 5, "n_positions": 5}, "spcomapping_tuned": {"gamma": 3.0, "n_concepts": 30}}
    assert sorted(p.name for p in (tmp_path / "tuned").iterdir()) == ["best.json"]
    text = (tmp_path / "tuned" / "best.json").read_text()
    assert text.index('"spcoa_tuned"') < text.index('"spcomapping_tuned"') and text.index('"gamma"') < text.index(
        '"n_concepts": 30')

    csv = pd.read_csv(tmp_path / "rep" / "grid.csv", keep_default_na=False)
    assert list(csv.columns) == grid_columns(cfg["methods"])
    assert list(csv.columns[:5]) == ["method", "point", "n_concepts", "gamma", "n_positions"]
    assert len(csv) == 8 and list(csv["best"]) == [False] * 5 + [True, True, False]
    first = (tmp_path / "rep" / "grid.csv").read_text().splitlines()[1]
    assert first.startswith("spcomapping_tuned,0,10,1.5,,")  # param values as written, empty when not its own
    assert csv.loc[0, "n_nan"] == 1
    assert len(pd.read_csv(tmp_path / "rep" / "per_run.csv")) == len(per_fit)

    md = (tmp_path / "rep" / "table.md").read_text()
    assert "### SpCoMapping (tuned)" in md and "### spcoa_tuned" in md
    assert "ties go to the first point" in md and "chosen" in md and "**0.600**" in md
    assert "1 NaN scores counted as 0" in md
    assert md.count("base values") == 1  # spcoa_tuned's point 1 (n_concepts 10, n_positions 5)
    metrics = json.loads((tmp_path / "rep" / "metrics.json").read_text())
    assert metrics["spcomapping_tuned/gamma"] == 3.0 and metrics["spcomapping_tuned/n_concepts"] == 30
    assert metrics["spcomapping_tuned/criterion"] == pytest.approx(0.6)
    assert set(metrics) >= {"spcoa_tuned/criterion", "spcoa_tuned/word_acc", "spcoa_tuned/ari"}

    png = cv2.imread(str(tmp_path / "rep" / "sensitivity.png"))
    assert png.shape == fig.shape and (png == fig).all()
    # the same inputs give the same bytes
    before = {p.name: p.read_bytes() for p in (tmp_path / "rep").iterdir()}
    write_outputs(tmp_path / "tuned", tmp_path / "rep", per_fit, grid, best, report_cfg, fig, labels)
    assert {p.name: p.read_bytes() for p in (tmp_path / "rep").iterdir()} == before


def test_sensitivity_figure_draws_a_line_per_value_on_white():
    cfg = check_tune_config(_cfg())
    per_fit = _fake_fits(cfg, lambda m, i: 0.05 * i)
    grid, _ = choose_best(summarise_grid(per_fit, cfg["methods"]), cfg["methods"])
    img = figure_sensitivity(grid, "spcomapping_tuned", "gamma", "n_concepts", ["word_acc", "ari"])
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[1] == 2 * 360 and (img[0, 0] == 255).all()
    colours = {tuple(int(v) for v in c) for c in img.reshape(-1, 3)}
    assert len(colours) > 10  # lines, markers, text
    with pytest.raises(ValueError, match="no chosen point"):
        figure_sensitivity(grid.assign(best=False), "spcomapping_tuned", "gamma", "n_concepts", ["ari"])


# --------------------------------------------------------------------------- the stage


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A tiny store (smoke plans, 32 x 32 grids): 2 val homes and 1 test home, one seed, the greedy
    tour; the test runs' files are then overwritten with garbage."""
    root = tmp_path_factory.mktemp("store")
    smoke = compose(ROOT / "conf", ["experiment=smoke"])
    run_plans(smoke["plans"], root / "plans")
    run_rasterise(smoke["rasterise"], root / "plans", root / "raster", root / "reports")
    observe = {**smoke["observe"], "splits": {"val": 2, "test": 1}, "tours": {"greedy": {"policy": "greedy"}}}
    runs = run_observe(observe, root / "raster", root / "obs")
    assert set(runs["split"]) == {"val", "test"}
    for f in runs.loc[runs["split"] == "test", "file"]:
        (root / "obs" / f).write_bytes(b"not an npz: the tune stage must not read test runs")
    return root, smoke, runs


def _stage_cfg(smoke):
    return {"infer": smoke["infer"], "criterion": ["word_acc", "ari"], "tour": "greedy",
            "methods": {"spcomapping_tuned": {"base": "spcomapping",
                                              "grid": {"n_concepts": [5, 20], "gamma": [2.1, 3.0]}},
                        "spcoa_tuned": {"base": "spcoa", "grid": {"n_concepts": [3], "n_positions": [3, 10]}}},
            "sensitivity": {"method": "spcomapping_tuned", "x": "gamma", "lines": "n_concepts"}}


def test_the_stage_end_to_end_reads_only_val_runs(store, tmp_path):
    root, smoke, runs = store
    out = run_tune(_stage_cfg(smoke), root / "obs", root / "raster", root / "models", tmp_path / "tuned",
                   tmp_path / "rep")
    val = runs[runs["split"] == "val"]
    per_run = pd.read_csv(tmp_path / "rep" / "per_run.csv")
    assert out["fits"] == len(per_run) == len(val) * 2 * (4 + 2)
    used = set(zip(per_run["home"], per_run["plan_id"], per_run["seed"]))
    assert used == set(zip(val["home"], val["plan_id"], val["seed"]))
    assert set(per_run["condition"]) == {"all", "half"}
    best = json.loads((tmp_path / "tuned" / "best.json").read_text())
    assert set(best) == {"spcoa_tuned", "spcomapping_tuned"}
    assert best["spcomapping_tuned"]["n_concepts"] in (5, 20) and best["spcomapping_tuned"]["gamma"] in (2.1, 3.0)
    assert best["spcoa_tuned"]["n_concepts"] == 3
    grid = pd.read_csv(tmp_path / "rep" / "grid.csv")
    assert len(grid) == 6 and grid["best"].sum() == 2 and (grid["n"] == len(val) * 2).all()
    assert out["spcomapping_tuned/criterion"] == pytest.approx(
        grid.loc[grid["best"] & (grid["method"] == "spcomapping_tuned"), "criterion"].item(), abs=1e-4)
    for name in ("table.md", "metrics.json", "sensitivity.png"):
        assert (tmp_path / "rep" / name).stat().st_size > 0
    # deterministic: a second run writes the same bytes
    run_tune(_stage_cfg(smoke), root / "obs", root / "raster", root / "models", tmp_path / "tuned2", tmp_path / "rep2")
    for name in ("grid.csv", "per_run.csv", "table.md", "metrics.json", "sensitivity.png"):
        assert (tmp_path / "rep" / name).read_bytes() == (tmp_path / "rep2" / name).read_bytes()
    assert (tmp_path / "tuned" / "best.json").read_bytes() == (tmp_path / "tuned2" / "best.json").read_bytes()


def test_the_stage_refuses_a_store_without_val_runs(store, tmp_path):
    root, smoke, _ = store
    cfg = _stage_cfg(smoke)
    cfg["tour"] = "detour"
    with pytest.raises(ValueError, match="no run of split 'val' and tour 'detour'"):
        run_tune(cfg, root / "obs", root / "raster", root / "models", tmp_path / "t", tmp_path / "r")
