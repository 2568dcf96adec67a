"""The observe stage's runs (runs.csv layout, seeds, observation conditions) and the infer stage
(tuned hyperparameters merged from the tune stage's best.json, fit_run, run_seed, the npz layout).

Unit tests use the two-room home of ``test_concepts.py`` (with a door) and a tiny, randomly
initialised ``UNetGenerator`` as ``test_sampler_interface.py`` does; the stage tests run
plans -> rasterise -> observe -> infer on the smoke configuration's tiny plans.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from conftest import ROOT
from test_concepts import small_unet, two_rooms

from spcomapgan.completion.networks import ArrayGenerator
from spcomapgan.concepts.registry import build_sampler
from spcomapgan.pipeline.compose import compose
from spcomapgan.core.grid import FREE
from spcomapgan.observe.counts import aggregate_observations
from spcomapgan.observe.features import PlaceModelFeatures
from spcomapgan.observe.observations import synthesise
from spcomapgan.observe.words import WordModel
from spcomapgan.pipeline.infer import fit_run, resolve_tuned, run_counts, run_infer, run_seed
from spcomapgan.pipeline.observe import (
    PARTS,
    RUN_COLUMNS,
    load_observations,
    observation_condition,
    observation_conditions,
    observation_seed,
    observe_plan,
    run_observe,
)
from spcomapgan.pipeline.plans import run_plans
from spcomapgan.pipeline.rasterise import run_rasterise
from spcomapgan.raster.shards import load_classes, load_split

CLASS_NAMES = ["kitchen", "bedroom", "toilet"]
PLACE_WORDS = [["kitchen"], ["bedroom"], ["toilet"]]
SMALL = {
    "spcomapgan": {"sampler": "spcomapgan", "generator": "tiny", "burn_in": 3, "n_cycles": 2, "n_concepts": 4},
    "spcomapping": {"sampler": "spcomapping", "n_concepts": 6, "n_sweeps": 3, "init_unobserved": "nearest"},
    "spcomapping_tuned": {"sampler": "spcomapping", "tuned": True, "n_concepts": 6, "gamma": 2.1, "n_sweeps": 3,
                          "init_unobserved": "nearest"},
    "spcoa": {"sampler": "spcoa", "n_concepts": 3, "n_positions": 3, "n_sweeps": 3},
}


def infer_cfg(methods, **extra):
    return {"methods": {m: m for m in methods}, "count_scale": 100, "tfidf": False, "torch_threads": 1,
            **{m: dict(SMALL[m]) for m in methods}, **extra}


@pytest.fixture(scope="module")
def home():
    """The two-room home with a door in the wall, its labels, and 60 steps of observations."""
    occ, room = two_rooms()
    occ[7, 8] = FREE
    labels = np.where(room >= 0, room, -1).astype(np.int8)
    obs = synthesise(occ, labels, room, CLASS_NAMES, 0, 60, PlaceModelFeatures(CLASS_NAMES),
                     WordModel(CLASS_NAMES, p_speak=0.9))
    return occ, obs


# ------------------------------------------------------------------ tuned hyperparameters


def test_resolve_tuned_merges_best_and_drops_the_key(tmp_path):
    cfg = infer_cfg(["spcomapping", "spcomapping_tuned"])
    best = tmp_path / "best.json"
    best.write_text(json.dumps({"spcomapping_tuned": {"n_concepts": 4, "gamma": 3.0}}))
    out = resolve_tuned(cfg, best)
    expected = {k: v for k, v in SMALL["spcomapping_tuned"].items() if k != "tuned"} | {"n_concepts": 4, "gamma": 3.0}
    assert out["spcomapping_tuned"] == expected
    assert out["spcomapping"] == SMALL["spcomapping"]
    assert cfg["spcomapping_tuned"]["tuned"] is True  # the input is left alone
    assert out["count_scale"] == 100 and out["methods"] == cfg["methods"]


def test_resolve_tuned_errors_name_the_method_and_the_file(tmp_path):
    cfg = infer_cfg(["spcomapping_tuned"])
    missing = tmp_path / "none.json"
    with pytest.raises(ValueError, match=r"infer\.spcomapping_tuned: tuned: true, but .*none\.json does not exist"):
        resolve_tuned(cfg, missing)
    other = tmp_path / "best.json"
    other.write_text(json.dumps({"spcoa_tuned": {"n_concepts": 5}}))
    with pytest.raises(ValueError, match=r"infer\.spcomapping_tuned: .*best\.json has no entry 'spcomapping_tuned'"):
        resolve_tuned(cfg, other)
    # nothing tuned: the file is not read at all
    plain = infer_cfg(["spcomapping", "spcoa"])
    assert resolve_tuned(plain, missing) == plain
    untuned = infer_cfg(["spcomapping"])
    untuned["spcomapping"]["tuned"] = False
    assert "tuned" not in resolve_tuned(untuned, missing)["spcomapping"]


def test_fit_run_uses_the_merged_hyperparameters(home, tmp_path):
    occ, obs = home
    best = tmp_path / "best.json"
    best.write_text(json.dumps({"spcomapping_tuned": {"n_concepts": 4, "gamma": 3.0}}))
    cfg = infer_cfg(["spcomapping_tuned"])
    with pytest.raises(ValueError, match="resolve_tuned"):  # the tuned key never reaches the sampler
        fit_run("spcomapping_tuned", cfg, {}, CLASS_NAMES, PLACE_WORDS, occ, run_counts(obs, cfg), 1)
    model = fit_run("spcomapping_tuned", resolve_tuned(cfg, best), {}, CLASS_NAMES, PLACE_WORDS, occ, run_counts(obs, cfg), 1)
    assert model.n_concepts == 4 and model.gamma == 3.0
    assert model.labels_.shape == occ.shape


@pytest.mark.parametrize("method", ["spcomapgan", "spcomapping", "spcoa"])
def test_fit_run_is_build_sampler_then_fit(home, method):
    occ, obs = home
    cfg = infer_cfg([method])
    generators = {"tiny": ArrayGenerator(small_unet())}
    seed = run_seed(0, 0, 1)
    a = fit_run(method, cfg, generators, CLASS_NAMES, PLACE_WORDS, occ, run_counts(obs, cfg), seed)
    F, S, observed, vocab = aggregate_observations(obs, scale=100, tfidf=False)
    b = build_sampler(method, cfg, generators, CLASS_NAMES, PLACE_WORDS, seed).fit(occ, F, S, observed, vocabulary=vocab)
    np.testing.assert_array_equal(a.labels_, b.labels_)
    assert a.vocabulary_ == vocab


def test_run_seed_is_the_seed_sequence_of_the_run():
    assert run_seed(2, 5, 1) == int(np.random.SeedSequence([2, 5, 1]).generate_state(1)[0])
    assert len({run_seed(0, 0, 0), run_seed(0, 0, 1), run_seed(1, 0, 0), run_seed(0, 1, 0)}) == 4


# ------------------------------------------------------------------ observation runs and conditions


def test_observation_conditions():
    assert [observation_condition("greedy", p) for p in PARTS] == ["all", "half"]
    assert [observation_condition("detour", p) for p in PARTS] == ["detour_all", "detour_half"]
    assert observation_conditions(["detour", "greedy"]) == ["all", "half", "detour_all", "detour_half"]
    with pytest.raises(ValueError, match="part"):
        observation_condition("greedy", "quarter")


def test_observation_seeds():
    # the greedy tour's test runs keep the seeds they had before tours and splits existed
    assert observation_seed(1, 3, "test", "greedy").entropy == np.random.SeedSequence([1, 3]).entropy
    states = {tuple(observation_seed(1, 3, split, tour).generate_state(4))
              for split in ("val", "test") for tour in ("greedy", "detour")}
    assert len(states) == 4
    with pytest.raises(ValueError, match="split"):
        observation_seed(0, 0, "train", "greedy")


def test_observe_plan_checks():
    tours = {"greedy": {"policy": "greedy"}}
    assert observe_plan({"splits": {"val": 0, "test": 3}, "tours": tours}) == ({"val": 0, "test": 3},
                                                                               {"greedy": {"policy": "greedy"}})
    with pytest.raises(ValueError, match="replaces `n_homes`"):
        observe_plan({"n_homes": 3, "tours": tours})
    with pytest.raises(ValueError, match="unknown split 'train'"):
        observe_plan({"splits": {"train": 3}, "tours": tours})
    with pytest.raises(ValueError, match="observe.splits.test"):
        observe_plan({"splits": {"test": -1}, "tours": tours})
    with pytest.raises(ValueError, match="tour name"):
        observe_plan({"splits": {"test": 1}, "tours": {"my_tour": {"policy": "greedy"}}})
    with pytest.raises(ValueError, match=r"observe\.tours\.d\.policy"):
        observe_plan({"splits": {"test": 1}, "tours": {"d": {"policy": "zigzag"}}})


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """Plans, raster store and observations of the smoke configuration (2 val + 2 test homes, both tours)."""
    root = tmp_path_factory.mktemp("store")
    cfg = compose(ROOT / "conf", ["experiment=smoke"])
    run_plans(cfg["plans"], root / "plans")
    run_rasterise(cfg["rasterise"], root / "plans", root / "raster", reports_dir=root / "reports")
    observe = dict(cfg["observe"], splits={"val": 2, "test": 2}, seeds=[0, 1],
                   tours={"greedy": {"policy": "greedy"}, "detour": {"policy": "detour"}})
    runs = run_observe(observe, root / "raster", root / "observations")
    return root, observe, runs


def test_runs_csv_layout(store):
    root, observe, runs = store
    obs_dir = root / "observations"
    on_disk = pd.read_csv(obs_dir / "runs.csv")
    assert list(on_disk.columns) == RUN_COLUMNS == ["file", "split", "tour", "home", "plan_id", "seed", "steps",
                                                    "half", "local_names"]
    assert len(on_disk) == 2 * 2 * 2 * 2  # splits x tours x homes x seeds
    assert list(on_disk["file"]) == list(runs["file"])
    assert list(dict.fromkeys(on_disk["split"])) == ["val", "test"]
    for r in on_disk.itertuples():
        assert r.file == f"{r.split}_{r.tour}_home{r.home:03d}_seed{r.seed}.npz" and (obs_dir / r.file).is_file()
        assert re.fullmatch(f"{r.split}_\\d+", r.plan_id) and r.steps == observe["n_steps"] and r.half == r.steps // 2
        assert isinstance(json.loads(r.local_names), dict)
    assert sorted(p.name for p in obs_dir.iterdir()) == sorted([*on_disk["file"], "runs.csv", "place_words.json"])
    # a greedy test run is today's observation of that home and seed: SeedSequence([s, h])
    classes = load_classes(root / "raster")
    homes = load_split(root / "raster", "test")
    row = on_disk[(on_disk["split"] == "test") & (on_disk["tour"] == "greedy")].iloc[-1]
    h, s = int(row["home"]), int(row["seed"])
    # (the path has its own stream: the features and word models do not change it)
    from_stage = load_observations(obs_dir, row, homes["occupancy"].shape[-1], "all")
    again = synthesise(homes["occupancy"][h], homes["labels"][h], homes["rooms"][h], classes,
                       np.random.default_rng(np.random.SeedSequence([s, h])), observe["n_steps"],
                       PlaceModelFeatures(classes), WordModel(classes))
    np.testing.assert_array_equal(from_stage.cells, again.cells)
    half = load_observations(obs_dir, row, homes["occupancy"].shape[-1], "half")
    np.testing.assert_array_equal(half.cells, again.cells[: int(row["half"])])
    detour = on_disk[(on_disk["split"] == "test") & (on_disk["tour"] == "detour")
                     & (on_disk["home"] == h) & (on_disk["seed"] == s)].iloc[0]
    assert not np.array_equal(load_observations(obs_dir, detour, homes["occupancy"].shape[-1], "all").cells, again.cells)


def test_run_infer_on_test_runs_with_a_tuned_method(store):
    root, _, runs = store
    best = root / "best.json"
    best.write_text(json.dumps({"spcomapping_tuned": {"n_concepts": 4, "gamma": 3.0}}))
    cfg = infer_cfg(["spcoa", "spcomapping_tuned"])
    out = root / "maps"
    timings = run_infer(cfg, root / "observations", root / "raster", root / "models", out, tuned_path=best)
    assert set(timings) == {"spcoa", "spcomapping_tuned"}
    test_runs = runs[runs["split"] == "test"].reset_index(drop=True)
    R = len(test_runs) * len(PARTS)
    G = load_split(root / "raster", "test")["occupancy"].shape[-1]
    for method in cfg["methods"]:
        with np.load(out / f"{method}.npz", allow_pickle=False) as z:
            assert set(z.files) == {"pred_labels", "pred_names", "entropy", "observed", "home", "seed", "tour",
                                    "condition"}
            assert z["pred_labels"].shape == z["observed"].shape == (R, G, G) and z["observed"].dtype == bool
            assert z["tour"].shape == z["condition"].shape == (R,)
            np.testing.assert_array_equal(z["tour"], np.repeat(test_runs["tour"].to_numpy(str), 2))
            np.testing.assert_array_equal(z["home"], np.repeat(test_runs["home"].to_numpy(), 2))
            expected = [observation_condition(t, p) for t in test_runs["tour"] for p in PARTS]
            assert list(z["condition"]) == expected
            assert set(expected) == {"all", "half", "detour_all", "detour_half"}
            for i, row in enumerate(test_runs.itertuples()):
                for k, part in enumerate(PARTS):
                    obs = load_observations(root / "observations", row._asdict(), G, part)
                    seen = np.zeros(G * G, bool)
                    seen[obs.cells] = True
                    np.testing.assert_array_equal(z["observed"][2 * i + k].reshape(-1), seen)
    with pytest.raises(ValueError, match="spcomapping_tuned"):
        run_infer(cfg, root / "observations", root / "raster", root / "models", root / "maps2",
                  tuned_path=root / "missing.json")
