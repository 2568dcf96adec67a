"""Session settings chosen on validation homes (spcomapgan.sessions.validation), merged into the
session mapping (session.method_overrides), the open-plan prior (spcomapgan.completion.open_plan)
and the real-space benchmark's guarantee that a held-out trial never reaches the fit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import shared_dataset
from spcomapgan.completion.datamodule import TrainConditionDataset
from spcomapgan.completion.open_plan import open_interior_walls, zone_of_class
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.observe.observations import Observations
from spcomapgan.sessions.mapping import session_infer_config
from spcomapgan.sessions.validation import (
    ValidationHome,
    camera_classes,
    coordinate_search,
    evaluate_point,
    nearest_utterance_cells,
    person_vocab,
    summary,
    synthesise_homes,
)

ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------ open plan


def three_rooms():
    """Outside unknown; outer wall; rooms 0 (living, cols 2-5), 1 (kitchen, 7-10), 2 (bedroom, 12-14)
    split by walls in columns 6 and 11."""
    occ = np.full((10, 17), UNKNOWN, np.int8)
    occ[1:-1, 1:-1] = OCCUPIED
    occ[2:-2, 2:-2] = FREE
    occ[2:-2, 6] = OCCUPIED
    occ[2:-2, 11] = OCCUPIED
    rooms = np.full(occ.shape, -1)
    rooms[2:-2, 2:6], rooms[2:-2, 7:11], rooms[2:-2, 12:15] = 0, 1, 2
    labels = np.where(rooms >= 0, np.array([0, 1, 2])[np.maximum(rooms, 0)], -1)
    return occ, labels, rooms


def test_open_interior_walls_zone_and_all():
    occ, lab, rooms = three_rooms()
    zone = zone_of_class(["living_room", "kitchen", "bedroom"])
    np.testing.assert_array_equal(zone, [0, 0, -1])
    o, l, r = open_interior_walls(occ, lab, rooms, zone)
    assert (o[2:-2, 6] == FREE).all() and (l[2:-2, 6] == 0).all() and (r[2:-2, 6] == 0).all()
    assert (o[2:-2, 11] == OCCUPIED).all()  # living-kitchen opened, kitchen-bedroom kept
    o2, _, _ = open_interior_walls(occ, lab, rooms)
    assert (o2[2:-2, 6] == FREE).all() and (o2[2:-2, 11] == FREE).all()
    for out in (o, o2):  # the outer wall and the outside stay
        assert (out[1, :][1:-1] == OCCUPIED).all() and (out[:, 1][1:-1] == OCCUPIED).all()
        assert (out == UNKNOWN).sum() == (occ == UNKNOWN).sum()
    assert (occ[2:-2, 6] == OCCUPIED).all()  # inputs untouched
    with pytest.raises(ValueError, match="two zones"):
        zone_of_class(["kitchen"], [["kitchen"], ["kitchen"]])


def test_training_maps_get_the_open_plan_prior_only_when_asked():
    occ, lab, rooms = three_rooms()
    arrays = {"occupancy": np.repeat(occ[None], 40, 0), "labels": np.repeat(lab[None], 40, 0),
              "rooms": np.repeat(rooms[None], 40, 0)}
    # the grids are not square: use square crops
    arrays = {k: np.ascontiguousarray(v[:, :, :10]) for k, v in arrays.items()}
    plain = TrainConditionDataset(arrays, 3, augment=False)
    assert all((plain.sample(0, i)[0] == arrays["occupancy"][i]).all() for i in range(10))
    opened = TrainConditionDataset(arrays, 3, augment=False, p_open_all=1.0)
    assert all((opened.sample(0, i)[0][2:-2, 6] == FREE).all() for i in range(10))
    half = TrainConditionDataset(arrays, 3, augment=False, p_open_all=0.5)
    n_open = sum(bool((half.sample(0, i)[0][2:-2, 6] == FREE).all()) for i in range(40))
    assert 8 <= n_open <= 32
    np.testing.assert_array_equal(half.sample(3, 5)[2], half.sample(3, 5)[2])  # deterministic
    with pytest.raises(ValueError, match="open_zones"):
        TrainConditionDataset(arrays, 3, p_open=0.5)
    with pytest.raises(ValueError, match="p_open"):
        TrainConditionDataset(arrays, 3, p_open=0.7, p_open_all=0.7, open_zones=[0, 0, -1])


# ------------------------------------------------------------------ validation search


def test_coordinate_search_walks_one_parameter_at_a_time():
    calls = []

    def evaluate(point):
        calls.append(dict(point))
        return {"score": -abs(point["a"] - 2) - abs(point["b"] - 10) + (0.5 if point["c"] == "x" else 0.0)}

    best, table = coordinate_search(evaluate, {"a": 0, "b": 0, "c": "y", "fixed": 1},
                                    {"a": [1, 2, 3], "b": [10, 20], "c": ["y", "x"]}, progress=False)
    assert best == {"a": 2, "b": 10, "c": "x", "fixed": 1}
    assert list(table["param"]) == ["", "a", "a", "a", "b", "b", "c", "c"]
    assert len(calls) == len({repr(sorted(c.items())) for c in calls})  # each point evaluated once
    tie, _ = coordinate_search(lambda p: {"score": 0.0}, {"a": 5}, {"a": [1, 2]}, progress=False)
    assert tie == {"a": 5}  # the current value keeps its place on a tie
    tie, _ = coordinate_search(lambda p: {"score": 0.0}, {}, {"a": [1, 2]}, progress=False)
    assert tie == {"a": 1}  # other ties go to the earlier value
    # the current value competes: a grid without it cannot lower the score
    kept, _ = coordinate_search(lambda p: {"score": -abs(p["a"] - 3)}, {"a": 3}, {"a": [1, 5]}, progress=False)
    assert kept == {"a": 3}
    # a second pass revisits earlier parameters once later ones moved
    f = lambda p: {"score": float(p["a"] == 2 and p["b"] == 1) + 0.1 * (p["a"] == 1) + 0.05 * (p["b"] == 1)}  # noqa: E731
    one, _ = coordinate_search(f, {"a": 0, "b": 0}, {"a": [1, 2], "b": [0, 1]}, progress=False)
    two, t2 = coordinate_search(f, {"a": 0, "b": 0}, {"a": [1, 2], "b": [0, 1]}, passes=2, progress=False)
    assert one == {"a": 1, "b": 1} and two == {"a": 2, "b": 1} and set(t2["pass"]) == {0, 1, 2}
    # a bundle sets several parameters together
    g = lambda p: {"score": float(p["c"] == "s" and p["o"] == "m")}  # noqa: E731
    both, tb = coordinate_search(g, {"c": "a", "o": "f"}, {"post": [{"c": "a", "o": "f"}, {"c": "s", "o": "m"}]},
                                 progress=False)
    assert both == {"c": "s", "o": "m"} and list(tb["param"]) == ["", "post", "post"]


def corridor_home():
    """A 1 x 12 corridor of free cells: kitchen in cells 0-5, bedroom 6-11, three tours."""
    G = 12
    occ = np.full((G, G), OCCUPIED, np.int8)
    occ[0] = FREE
    labels = np.full((G, G), -1)
    labels[0, :6], labels[0, 6:] = 0, 1

    def tour(cells, words):
        n = len(cells)
        return Observations(np.asarray(cells), np.full((n, 3), 1 / 3), list(words), labels.reshape(-1)[cells], G)

    trials = [tour([0, 2, 9, 11], ["kitchen", "", "bedroom", "tv"]),
              tour([1, 10], ["kitchen", "bedroom"]),
              tour([4, 6], ["kitchen", "bedroom"])]
    return ValidationHome("corridor", occ, labels, 0.1, trials)


def test_evaluate_point_nearest_utterance_and_far_subset():
    home = corridor_home()
    rows = evaluate_point([home], None, ["kitchen", "bedroom"], 100, far_m=0.25)
    assert rows["n"].tolist() == [2, 2, 2]
    # held-out tour 2 (cells 4, 6): the nearest training place names are kitchen@1 and bedroom@9, and
    # both cells are 3 cells (0.3 m >= 0.25 m) from every training utterance
    assert rows.loc[2, "correct"] == 2 and rows.loc[2, "n_far"] == 2
    s = summary(rows)
    assert s["utterances"] == 6 and 0 <= s["accuracy"] <= 1 and s["score"] == pytest.approx(
        (s["accuracy"] + s["accuracy_far"]) / 2)
    np.testing.assert_array_equal(nearest_utterance_cells([0, 11], ["a", "b"], [1, 10, 5], 12), ["a", "b", "a"])

    def always(word):
        return lambda h, counts, seed: np.full(h.occupancy.shape, word, dtype=object)

    assert summary(evaluate_point([home], always("kitchen"), ["kitchen", "bedroom"], 100, 0.25))["accuracy"] == 0.5


# ------------------------------------------------------------------ views and people's words


def test_camera_classes_look_along_the_way_up_to_the_first_wall():
    occ, labels, _ = three_rooms()
    occ[4, 6] = FREE  # a door from the living room (cols 2-5) to the kitchen (7-10); bedroom walled off
    labels[4, 6] = 0
    G = occ.shape[1]
    pad = np.full((G, G), UNKNOWN, np.int8)  # square grids, as the raster store's
    pad[:10] = occ
    occ = pad
    lab = np.full((G, G), -1)
    lab[:10] = labels
    row4 = [4 * G + c for c in (2, 3, 4, 4)]  # along row 4 towards the door, then standing still
    row3 = [3 * G + c for c in (2, 3, 4, 5)]  # along row 3, into the wall beside the door (the last
    # step faces it: its camera sees its own room)
    back = [4 * G + c for c in (5, 4, 3, 2)]  # away from the door
    rng = np.random.default_rng(0)
    np.testing.assert_array_equal(camera_classes(occ, lab, row4, "cell", rng), [0, 0, 0, 0])
    # through the door the ray crosses the kitchen to its far wall (col 11); still, a step keeps its way
    np.testing.assert_array_equal(camera_classes(occ, lab, row4, "far", rng), [1, 1, 1, 1])
    np.testing.assert_array_equal(camera_classes(occ, lab, row3, "far", rng), [0, 0, 0, 0])
    np.testing.assert_array_equal(camera_classes(occ, lab, back, "far", rng), [0, 0, 0, 0])
    many = np.tile(row4, 200)[: 4 * 200].reshape(200, 4)[:, :3].reshape(-1)  # repeated short walks
    seen = camera_classes(occ, lab, many, "along", np.random.default_rng(1))
    assert set(np.unique(seen)) == {0, 1}  # a random point of the ray: the living room or the kitchen
    np.testing.assert_array_equal(seen, camera_classes(occ, lab, many, "along", np.random.default_rng(1)))
    # the ray from col 2 holds 5 living-room cells (its own and the door's included) and 4 kitchen cells
    assert 0.3 < (seen[::3] == 1).mean() < 0.6
    with pytest.raises(ValueError, match="view"):
        camera_classes(occ, lab, row4, "sideways", rng)


def test_person_vocab_gives_each_person_one_word_per_class():
    vocab = {"bathroom": {"names": ["shower"], "objects": ["bathtub"]}, "kitchen": ["kitchen"]}
    conventions = {"bathroom": ["shower", "washroom"], "entrance": ["entrance", "corridor"]}
    drawn = [person_vocab(vocab, conventions, np.random.default_rng(s)) for s in range(40)]
    for v in drawn:
        assert v["bathroom"]["objects"] == ["bathtub"] and v["kitchen"] == {"names": ["kitchen"]}
        assert len(v["bathroom"]["names"]) == 1 and len(v["entrance"]["names"]) == 1
    assert {v["bathroom"]["names"][0] for v in drawn} == {"shower", "washroom"}
    assert {v["entrance"]["names"][0] for v in drawn} == {"entrance", "corridor"}
    assert vocab["bathroom"]["names"] == ["shower"]  # not changed in place


def _raster(tmp_path):
    occ, labels, rooms = three_rooms()
    occ[4, [6, 11]] = FREE  # doors: living room - kitchen - bedroom
    labels[4, 6], rooms[4, 6], labels[4, 11], rooms[4, 11] = 0, 0, 1, 1
    G = occ.shape[1]
    grids = [np.full((G, G), fill, dt) for fill, dt in ((UNKNOWN, np.int8), (-1, np.int8), (-1, np.int16))]
    for grid, part in zip(grids, (occ, labels, rooms)):
        grid[:10] = part
    (tmp_path / "val").mkdir()
    np.savez(tmp_path / "val" / "shard_00000.npz", occupancy=grids[0][None], labels=grids[1][None],
             rooms=grids[2][None], plan_ids=np.array(["three_rooms"]), metres_per_cell=np.array([0.2], np.float32))
    return tmp_path


def test_synthesise_homes_with_views_and_conventions(tmp_path):
    raster = _raster(tmp_path)
    classes = ["living_room", "kitchen", "bedroom"]
    cfg = {"homes": 1, "trials": list(range(8)), "n_steps": 40, "tour": {"policy": "detour"},
           "features": {"name": "place_model"},
           "words": {"p_speak": 1.0, "p_primary": 1.0, "templates": {"place": ["{place}"]},
                     "template_weights": {"place": 1.0}}}
    plain = synthesise_homes(raster, cfg, classes)
    same = synthesise_homes(raster, {**cfg, "view": "cell", "conventions": {}}, classes)
    for a, b in zip(plain[0].trials, same[0].trials):
        np.testing.assert_array_equal(a.features, b.features)
        assert a.words == b.words
    conv = {"living_room": ["living", "lounge"], "bedroom": ["bedroom", "den"]}
    people = synthesise_homes(raster, {**cfg, "conventions": conv, "view": "far"}, classes)
    said = {cls: set() for cls in conv}
    for a, b in zip(plain[0].trials, people[0].trials):
        np.testing.assert_array_equal(a.cells, b.cells)  # the same tours
        for cls, k in (("living_room", 0), ("bedroom", 2)):
            words = {w for w, c in zip(b.words, b.word_class) if c == k}
            assert len(words) <= 1, words  # one person, one word for the place
            said[cls] |= words
        assert {w for w, c in zip(b.words, b.word_class) if c == 1} <= {"kitchen"}
    assert said == {"living_room": {"living", "lounge"}, "bedroom": {"bedroom", "den"}}
    again = synthesise_homes(raster, {**cfg, "conventions": conv, "view": "far"}, classes)
    for a, b in zip(people[0].trials, again[0].trials):
        np.testing.assert_array_equal(a.features, b.features)
        assert a.words == b.words
    with pytest.raises(ValueError, match="session.validation.conventions: unknown classes \\['garage'\\]"):
        synthesise_homes(raster, {**cfg, "conventions": {"garage": ["garage"]}}, classes)
    with pytest.raises(ValueError, match="session.validation.view"):
        synthesise_homes(raster, {**cfg, "view": "up"}, classes)


# ------------------------------------------------------------------ session overrides


def test_session_infer_config_merges_overrides():
    infer = {"count_scale": 100, "spcomapgan": {"sampler": "spcomapgan", "alpha": 1.0}}
    out = session_infer_config(infer, {"method_overrides": {"spcomapgan": {"condition": "words"}}})
    assert out["spcomapgan"] == {"sampler": "spcomapgan", "alpha": 1.0, "condition": "words"}
    assert infer["spcomapgan"] == {"sampler": "spcomapgan", "alpha": 1.0}
    assert session_infer_config(infer, {}) == infer
    with pytest.raises(ValueError, match="session.method_overrides.nope"):
        session_infer_config(infer, {"method_overrides": {"nope": {}}})
    with pytest.raises(ValueError, match="mapping"):
        session_infer_config(infer, {"method_overrides": {"spcomapgan": 3}})


def test_committed_session_overrides_are_the_validation_choice():
    """conf/session/default.yaml's method_overrides are what benchmarks/session_validation.py chose."""
    from spcomapgan.pipeline.compose import compose

    best = json.loads((ROOT / "reports/sigverse/validation_best.json").read_text())["method_overrides"]
    cfg = compose(ROOT / "conf")
    assert dict(cfg["session"]["method_overrides"]) == best
    for method, settings in best.items():
        assert method in cfg["infer"], method


# ------------------------------------------------------------------ held-out trial isolation


def test_poisoned_held_out_trial_never_reaches_the_fit():
    from dataclasses import replace

    from spcomapgan.completion.baselines import NearestSeedCompletion
    from spcomapgan.ros.mapserver import read_map
    from spcomapgan.sessions.realspace import MethodSpec, leave_one_trial_out, place_utterances
    from spcomapgan.sessions.session import read_session

    root = shared_dataset("spcomapping_sigverse")
    session = read_session(root / "room1ldk4")
    occ_map = read_map(root / "map" / "room1ldk4.yaml")
    cfg_infer = {"count_scale": 100, "spcomapgan": {"sampler": "spcomapgan", "generator": "g", "burn_in": 10,
                                                    "n_cycles": 2, "condition": "words", "name_fallback": False}}
    from spcomapgan.pipeline.compose import compose

    scfg = {**dict(compose(ROOT / "conf")["session"]), "method_overrides": {}}
    classes = ["living_room", "kitchen", "bedroom", "bathroom", "toilet", "washroom", "closet", "balcony",
               "corridor", "entrance"]
    gens = {"idealised": (NearestSeedCompletion(len(classes), grid_size=32), classes)}
    specs = [MethodSpec("gan", "spcomapgan", "idealised")]
    held = 2
    # poison trial 2: every image feature, and every utterance that is not a scored place name says
    # "the toilet" (a sentence, so not scored itself, but its word is toilet evidence)
    names = set(scfg["eval_place_names"])
    words = [w if (t != held or w.lower() in names) else "the toilet"
             for w, t in zip(session.utterances, session.word_trial)]
    feats = session.features.copy()
    rng = np.random.default_rng(0)
    feats[session.image_trial == held] = rng.dirichlet(np.ones(feats.shape[1]) * 0.05, int((session.image_trial == held).sum()))
    poisoned = replace(session, utterances=words, features=feats)
    clean = leave_one_trial_out(session, occ_map, gens, specs, cfg_infer, scfg, [0], progress=False)
    dirty = leave_one_trial_out(poisoned, occ_map, gens, specs, cfg_infer, scfg, [0], progress=False)
    a, b = clean[clean["held_out"] == held], dirty[dirty["held_out"] == held]
    assert a.reset_index(drop=True).equals(b.reset_index(drop=True))
    # the poison is strong: where trial 2 is training data, the answers change
    x, y = clean[clean["held_out"] != held], dirty[dirty["held_out"] != held]
    assert not x.reset_index(drop=True).equals(y.reset_index(drop=True))
    assert len(place_utterances(session, names, [held])[1]) > 0
