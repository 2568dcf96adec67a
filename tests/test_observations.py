import re

import numpy as np
import pytest
from conftest import shared_dataset
from scipy import sparse

from spcomapgan.core.geodesic import geodesic_distance, greedy_room_tour, shortest_leg
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.observe.counts import aggregate, aggregate_observations, bag_of_words, to_counts
from spcomapgan.observe.features import (
    DEFAULT_BANK_PLACES,
    BankFeatures,
    PlaceModelFeatures,
    features_model_from_config,
)
from spcomapgan.observe.observations import Observations, synthesise
from spcomapgan.observe.session_files import SessionError
from spcomapgan.observe.tour import detour_room_tour, robot_path, tour_policy
from spcomapgan.observe.words import TEMPLATE_STOP_WORDS, WordModel, word_model_from_config
from spcomapgan.plans.procedural.generator import generate_plan
from spcomapgan.raster.rasterise import rasterise_plan
from spcomapgan.sessions.session import read_spcomapping

CLASSES = ["living_room", "kitchen", "bedroom", "bathroom", "toilet", "washroom", "closet", "balcony",
           "corridor", "entrance"]


def _procedural_homes(n):
    gen = {"min_rooms": 3, "max_rooms": 12, "outline_weights": {"rect": 0.4, "L": 0.25, "T": 0.15, "U": 0.2},
           "wall_thickness": 0.12, "door_width": 0.8}
    cmap = {c: c for c in CLASSES}
    return [rasterise_plan(generate_plan(np.random.default_rng(s), f"h{s}", gen, cmap), CLASSES, 64)
            for s in range(n)]


@pytest.fixture(scope="module")
def homes():
    return _procedural_homes(5)


@pytest.fixture(scope="module")
def big_home(homes):
    return max(homes, key=lambda r: len(np.unique(r.rooms[r.labels >= 0])))


def corridor_home(G=16):
    """Three rooms in a row joined by doors: classes bedroom, corridor, bedroom."""
    occ = np.full((G, G), UNKNOWN, np.int8)
    occ[2:9, 1:15] = OCCUPIED
    occ[3:8, 2:14] = FREE
    occ[3:8, 6] = OCCUPIED
    occ[3:8, 10] = OCCUPIED
    occ[5, 6] = FREE
    occ[5, 10] = FREE
    labels = np.full((G, G), NO_LABEL, np.int8)
    rooms = np.full((G, G), -1, np.int16)
    for k, (c0, c1, cls) in enumerate([(2, 6, 2), (7, 10, 8), (11, 14, 2)]):
        labels[3:8, c0:c1] = cls
        rooms[3:8, c0:c1] = k
    return occ, labels, rooms


def _rooms(r):
    return set(np.unique(r.rooms[(r.labels >= 0) & (r.occupancy == FREE)]).tolist())


# --------------------------------------------------------------------------- path


@pytest.mark.parametrize("n_steps", [40, 400])
def test_robot_path_visits_every_room(homes, n_steps):
    for r in homes:
        cells = robot_path(r.occupancy, r.labels, r.rooms, np.random.default_rng(1), n_steps)
        assert cells.shape == (n_steps,)
        assert (r.occupancy.reshape(-1)[cells] == FREE).all()
        seen = set(np.unique(r.rooms.reshape(-1)[cells])) - {-1}
        assert seen == _rooms(r)


def test_robot_path_resampling_and_dwell():
    occ, labels, rooms = corridor_home()
    long = robot_path(occ, labels, rooms, np.random.default_rng(0), 200)  # path is shorter: dwell
    rc = np.stack(np.divmod(long, 16), 1)
    steps = np.abs(np.diff(rc, axis=0)).sum(1)
    assert set(np.unique(steps)) <= {0, 1}  # stays or moves to a 4-neighbour
    assert (steps == 0).any()
    assert set(np.unique(rooms.reshape(-1)[long])) - {-1} == {0, 1, 2}
    short = robot_path(occ, labels, rooms, np.random.default_rng(0), 3)
    assert set(rooms.reshape(-1)[short].tolist()) == {0, 1, 2}
    with pytest.raises(ValueError, match="n_steps"):
        robot_path(occ, labels, rooms, np.random.default_rng(0), 2)
    with pytest.raises(ValueError, match="n_steps"):
        robot_path(occ, labels, rooms, 0, 0)
    np.testing.assert_array_equal(long, robot_path(occ, labels, rooms, np.random.default_rng(0), 200))


def test_robot_path_needs_labels():
    occ, labels, rooms = corridor_home()
    with pytest.raises(ValueError, match="labels"):
        robot_path(occ, np.full_like(labels, NO_LABEL), rooms, 0, 10)
    with pytest.raises(ValueError, match="labels"):
        robot_path(occ, labels[:5], rooms, 0, 10)


# --------------------------------------------------------------------------- detour tour

DETOUR = {"policy": "detour", "p_detour": 0.3, "p_revisit": 0.3}


def _tour_inputs(r):
    free = r.occupancy == FREE
    cells = np.flatnonzero(free & (r.labels >= 0))
    return free, cells, r.rooms.reshape(-1)[cells]


def _room_visits(r, path):
    """The rooms along ``path`` (unlabelled cells skipped), consecutive repeats collapsed."""
    rooms = r.rooms.reshape(-1)[np.asarray(path)]
    rooms = rooms[(r.labels.reshape(-1)[np.asarray(path)] >= 0) & (rooms >= 0)]
    return [int(x) for i, x in enumerate(rooms) if i == 0 or x != rooms[i - 1]]


def test_shortest_leg_is_a_shortest_free_path():
    occ, _, _ = corridor_home()
    free = occ == FREE
    start, goal = 4 * 16 + 2, 6 * 16 + 13
    leg = shortest_leg(free, start, goal, np.random.default_rng(0))
    src = np.zeros_like(free)
    src.flat[start] = True
    assert len(leg) == geodesic_distance(free, src).reshape(-1)[goal] and leg[-1] == goal
    rc = np.stack(np.divmod(np.array([start, *leg]), 16), 1)
    assert (np.abs(np.diff(rc, axis=0)).sum(1) == 1).all() and free.reshape(-1)[leg].all()
    assert shortest_leg(free, start, start, np.random.default_rng(0)) == []
    closed = free.copy()
    closed[5, 6] = False
    with pytest.raises(ValueError, match="goal"):
        shortest_leg(closed, start, goal, np.random.default_rng(0))


@pytest.mark.parametrize("n_steps", [40, 400])
def test_detour_tour_visits_every_room(homes, n_steps):
    for r in homes:
        cells = robot_path(r.occupancy, r.labels, r.rooms, np.random.default_rng(1), n_steps, DETOUR)
        assert cells.shape == (n_steps,)
        assert (r.occupancy.reshape(-1)[cells] == FREE).all()
        assert set(np.unique(r.rooms.reshape(-1)[cells])) - {-1} == _rooms(r)


@pytest.mark.parametrize("p", [0.0, 0.5, 1.0])
def test_detour_legs_are_4_neighbour_moves_on_free_cells(homes, p):
    for r in homes:
        free, cells, cell_room = _tour_inputs(r)
        path = detour_room_tour(free, cells, cell_room, np.random.default_rng(2), p_detour=p, p_revisit=p)
        assert path[0] in set(cells.tolist())
        assert free.reshape(-1)[path].all()
        rc = np.stack(np.divmod(np.asarray(path), free.shape[1]), 1)
        assert (np.abs(np.diff(rc, axis=0)).sum(1) == 1).all()
        assert set(_room_visits(r, path)) == _rooms(r)


def test_detour_tour_is_deterministic_and_unlike_greedy(homes):
    for r in homes:
        a = robot_path(r.occupancy, r.labels, r.rooms, np.random.default_rng(5), 200, DETOUR)
        np.testing.assert_array_equal(a, robot_path(r.occupancy, r.labels, r.rooms, np.random.default_rng(5), 200,
                                                    dict(DETOUR)))
        others = [robot_path(r.occupancy, r.labels, r.rooms, np.random.default_rng(s), 200, DETOUR) for s in (6, 7)]
        assert any(not np.array_equal(a, o) for o in others)
        greedy = [robot_path(r.occupancy, r.labels, r.rooms, np.random.default_rng(s), 200) for s in (5, 6, 7)]
        assert any(not np.array_equal(g, d) for g, d in zip(greedy, [a, *others]))
    # the greedy tour is the default and stays nearest-first: a random room order walks further
    r = max(homes, key=lambda h: len(_rooms(h)))
    free, cells, cell_room = _tour_inputs(r)
    np.testing.assert_array_equal(robot_path(r.occupancy, r.labels, r.rooms, 3, 50),
                                  robot_path(r.occupancy, r.labels, r.rooms, 3, 50, {"policy": "greedy"}))
    greedy_len = np.mean([len(greedy_room_tour(free, cells, cell_room, np.random.default_rng(s), n_rooms=free.size,
                                               n_steps=None)) for s in range(8)])
    random_len = np.mean([len(detour_room_tour(free, cells, cell_room, np.random.default_rng(s), 0.0, 0.0))
                          for s in range(8)])
    detour_len = np.mean([len(detour_room_tour(free, cells, cell_room, np.random.default_rng(s), 1.0, 0.0))
                          for s in range(8)])
    assert greedy_len < random_len < detour_len


def test_detour_revisits_earlier_rooms(homes):
    for r in homes:
        if len(_rooms(r)) < 2:
            continue
        free, cells, cell_room = _tour_inputs(r)
        for seed in range(3):
            path = detour_room_tour(free, cells, cell_room, np.random.default_rng(seed), p_detour=0.0, p_revisit=1.0)
            visits = _room_visits(r, path)
            # every room after the start is followed by a return to an earlier one
            assert len(visits) >= 2 * len(_rooms(r)) - 1 > len(set(visits))


def test_tour_policy_checks():
    assert tour_policy(None) == {"policy": "greedy"}
    assert tour_policy({"policy": "detour"}) == {"policy": "detour", "p_detour": 0.3, "p_revisit": 0.3}
    assert tour_policy({"policy": "detour", "p_revisit": 1}) == {"policy": "detour", "p_detour": 0.3, "p_revisit": 1.0}
    with pytest.raises(ValueError, match=r"observe\.tours\.x\.policy: unknown tour policy 'spiral'"):
        tour_policy({"policy": "spiral"}, "observe.tours.x")
    with pytest.raises(ValueError, match="unknown parameters"):
        tour_policy({"policy": "greedy", "p_detour": 0.5})
    with pytest.raises(ValueError, match="p_detour"):
        tour_policy({"policy": "detour", "p_detour": 1.5})
    with pytest.raises(ValueError, match="policy"):
        tour_policy({"p_detour": 0.5})


def test_synthesise_with_the_detour_tour(big_home):
    r = big_home
    pm = PlaceModelFeatures(CLASSES)
    a = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 4, 150, pm, WordModel(CLASSES), tour=DETOUR)
    a.check_cells(r.occupancy)
    b = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 4, 150, pm, WordModel(CLASSES))
    assert not np.array_equal(a.cells, b.cells)
    c = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 4, 150, pm, WordModel(CLASSES), tour={"policy": "greedy"})
    np.testing.assert_array_equal(b.cells, c.cells)
    np.testing.assert_array_equal(b.features, c.features)


# --------------------------------------------------------------------------- synthesis


def test_synthesise_and_truncate(big_home):
    r = big_home
    pm = PlaceModelFeatures(CLASSES)
    wm = WordModel(CLASSES, p_speak=0.4)
    obs = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 3, 201, pm, wm)
    assert len(obs) == 201 and obs.features.shape == (201, 205) and len(obs.words) == 201
    obs.check_cells(r.occupancy)
    lab = r.labels.reshape(-1)[obs.cells]
    np.testing.assert_array_equal(obs.true_class, lab)
    assert (obs.view_class[lab >= 0] == lab[lab >= 0]).all() and (obs.view_class >= 0).all()
    spoken = np.array([w != "" for w in obs.words])
    assert ((obs.word_class >= 0) == spoken).all() and 0.2 < spoken.mean() < 0.6

    half = obs.truncate()
    assert len(half) == 100  # t <= T/2 with T = 201
    np.testing.assert_array_equal(half.cells, obs.cells[:100])
    np.testing.assert_array_equal(half.features, obs.features[:100])
    assert half.words == obs.words[:100] and half.grid_size == obs.grid_size
    assert len(obs.truncate(1.0)) == 201
    with pytest.raises(ValueError, match="fraction"):
        obs.truncate(0.0)


def test_determinism(big_home):
    r = big_home
    pm = PlaceModelFeatures(CLASSES)
    a = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 7, 120, pm, WordModel(CLASSES))
    b = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 7, 120, pm, WordModel(CLASSES))
    np.testing.assert_array_equal(a.cells, b.cells)
    np.testing.assert_array_equal(a.features, b.features)
    assert a.words == b.words and a.local_names == b.local_names
    c = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 8, 120, pm, WordModel(CLASSES))
    assert not np.array_equal(a.features, c.features)
    # the word model has its own stream: path and features do not depend on it
    d = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 7, 120, pm, WordModel(CLASSES, p_speak=0.9))
    np.testing.assert_array_equal(a.cells, d.cells)
    np.testing.assert_array_equal(a.features, d.features)
    # prototypes depend on names and seed only
    p1, p2 = PlaceModelFeatures(CLASSES), PlaceModelFeatures(CLASSES[::-1])
    np.testing.assert_array_equal(p1.prototypes, p2.prototypes[::-1])
    assert not np.array_equal(p1.prototypes, PlaceModelFeatures(CLASSES, seed=1).prototypes)


def test_home_without_words_still_gets_features(big_home):
    r = big_home
    obs = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 0, 80, PlaceModelFeatures(CLASSES), None)
    assert obs.words == [""] * 80 and (obs.word_class == -1).all()
    F, S, observed, vocab = aggregate_observations(obs)
    assert vocab == [] and S.shape == (64 * 64, 0)
    assert F.sum() > 0 and observed.sum() == len(np.unique(obs.cells))
    np.testing.assert_array_equal(obs.observed_mask.reshape(-1), observed)
    silent = synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 0, 80, PlaceModelFeatures(CLASSES),
                        WordModel(CLASSES, p_speak=0.0))
    X, v = bag_of_words(silent)
    assert X.shape == (80, 0) and v == []


# --------------------------------------------------------------------------- features


def test_place_model_features():
    pm = PlaceModelFeatures(CLASSES)
    cls = np.repeat(np.arange(len(CLASSES)), 30)
    f = pm.sample(cls, np.random.default_rng(0))
    assert f.shape == (cls.size, 205) and (f >= 0).all()
    np.testing.assert_allclose(f.sum(1), 1.0, atol=1e-12)
    np.testing.assert_allclose(pm.prototypes.sum(1), 1.0)
    sup = pm.prototypes > 0
    i = {c: k for k, c in enumerate(CLASSES)}

    def shared(a, b):
        return np.flatnonzero(sup[i[a]] & sup[i[b]])

    common = shared("balcony", "bedroom")  # only the generic indoor classes
    assert common.size == 4
    for a, b in [("living_room", "kitchen"), ("bathroom", "washroom"), ("toilet", "washroom"),
                 ("corridor", "entrance")]:
        assert np.setdiff1d(shared(a, b), common).size > 0, (a, b)
    assert np.setdiff1d(shared("kitchen", "bedroom"), common).size == 0
    # the features follow the prototypes: nearest prototype mostly right
    acc = (np.argmax(np.log(pm.prototypes + 1e-3) @ f.T, axis=0) == cls).mean()
    assert 0.7 < acc < 1.0
    # any vocabulary works; custom groups; no sharing
    other = PlaceModelFeatures(["Living_Room", "Dining_Room", "Gym", "restroom", "Bathroom"], n_scene_classes=50)
    assert set(other.groups) == {"Dining_Room+Living_Room"}
    none = PlaceModelFeatures(CLASSES, shared=[], common_weight=0.0)
    assert (none.prototypes > 0).sum(0).max() == 1
    with pytest.raises(ValueError, match="n_scene_classes"):
        PlaceModelFeatures(CLASSES, n_scene_classes=20)
    with pytest.raises(ValueError, match="classes"):
        pm.sample(np.array([0, 10]), 0)


def test_to_counts():
    p = np.array([[0.29, 0.71, 0.0], [0.005, 0.995, 0.0]])
    np.testing.assert_array_equal(to_counts(p), [[29, 71, 0], [0, 99, 0]])
    assert to_counts(p).dtype == np.int64
    np.testing.assert_array_equal(to_counts(p, scale=10), [[2, 7, 0], [0, 9, 0]])
    with pytest.raises(ValueError, match="prob_vectors"):
        to_counts(np.array([[0.5, np.nan]]))
    with pytest.raises(ValueError, match="prob_vectors"):
        to_counts(np.array([[0.5, -0.1]]))


def test_aggregate_equals_loop():
    rng = np.random.default_rng(0)
    G, T, K, V = 8, 300, 6, 5
    cells = rng.integers(0, 20, T)  # many repeats
    fc = rng.integers(0, 100, (T, K))
    wc = rng.integers(0, 3, (T, V))
    F, S, obs = aggregate(cells, fc, wc, G)
    F2, S2 = np.zeros((G * G, K), np.int64), np.zeros((G * G, V), np.int64)
    for t in range(T):
        F2[cells[t]] += fc[t]
        S2[cells[t]] += wc[t]
    np.testing.assert_array_equal(F, F2)
    np.testing.assert_array_equal(S, S2)
    np.testing.assert_array_equal(obs, np.isin(np.arange(G * G), cells))
    Fs, Ss, _ = aggregate(cells, fc.astype(float) / 3, sparse.csr_matrix(wc), G)
    assert sparse.issparse(Ss)
    np.testing.assert_allclose(Fs, F2 / 3)
    np.testing.assert_array_equal(Ss.toarray(), S2)
    _, S0, _ = aggregate(cells, fc, None, G)
    assert S0.shape == (G * G, 0)


# --------------------------------------------------------------------------- words


def test_word_noise_fraction():
    T = 400
    classes = np.repeat(np.arange(5), T // 5)
    rooms = classes.copy()
    wm = WordModel(CLASSES, p_speak=1.0, word_noise=0.2, noise_classes="all")
    u = wm.sample(classes, rooms, np.random.default_rng(0))
    wrong = u.word_class != classes
    assert wrong.sum() == 80 and (u.word_class >= 0).all()
    vocab_tokens = {}
    for k, e in enumerate(wm.entries):
        vocab_tokens[k] = {t for s in e["names"] + e["objects"] for t in re.findall(r"[\w']+", s.lower())}
    for t in np.flatnonzero(wrong):  # a wrong utterance talks about the wrong class
        toks = set(re.findall(r"[\w']+", u.words[t].lower())) - TEMPLATE_STOP_WORDS
        assert toks & vocab_tokens[u.word_class[t]], u.words[t]
    # 'home': wrong classes come from the home's classes
    u2 = WordModel(CLASSES, p_speak=1.0, word_noise=0.25).sample(classes, rooms, 1, home_classes=[0, 1, 2, 3, 4])
    assert (u2.word_class != classes).sum() == 100 and u2.word_class.max() <= 4
    clean = WordModel(CLASSES, p_speak=1.0).sample(classes, rooms, 0)
    np.testing.assert_array_equal(clean.word_class, classes)
    with pytest.raises(ValueError, match="word_noise"):
        WordModel(CLASSES, word_noise=1.0)


def test_bag_of_words_local_names():
    occ, labels, rooms = corridor_home()
    wm = WordModel(CLASSES, p_speak=1.0, person_names=["John", "Mary"])
    obs = synthesise(occ, labels, rooms, CLASSES, 0, 300, PlaceModelFeatures(CLASSES), wm)
    assert sorted(obs.local_names.values()) == ["John", "Mary"]  # one person per bedroom
    X, vocab = bag_of_words(obs)
    assert X.shape == (300, len(vocab)) and X.dtype == np.int64
    assert {"john's", "mary's", "bedroom", "corridor"} <= set(vocab)
    assert not set(vocab) & TEMPLATE_STOP_WORDS
    assert vocab == sorted(vocab)
    # "John's room" is said only in John's bedroom
    j = vocab.index("john's")
    john_room = [r for r, n in obs.local_names.items() if n == "John"][0]
    said = X[:, j] > 0
    assert said.any() and (rooms.reshape(-1)[obs.cells[said]] == john_room).all()
    # fixed vocabulary, tf-idf, sparse, list of observations, plain strings
    Xf, vf = bag_of_words(obs, vocabulary=["bedroom", "john's", "zebra"])
    assert vf == ["bedroom", "john's", "zebra"] and Xf[:, 2].sum() == 0 and Xf[:, 1].sum() == X[:, j].sum()
    Xt, _ = bag_of_words(obs, tfidf=True)
    assert Xt.dtype == np.float64 and np.allclose(np.linalg.norm(Xt[Xt.sum(1) > 0], axis=1), 1)
    Xs, _ = bag_of_words([obs, obs], sparse_output=True)
    assert sparse.issparse(Xs) and Xs.shape == (600, len(vocab))
    Xw, vw = bag_of_words(["This is John\u2019s room", "", "the TV"])
    assert vw == ["john's", "room", "tv"] and Xw.tolist() == [[1, 1, 0], [0, 0, 0], [0, 0, 1]]
    with pytest.raises(ValueError, match="words"):
        bag_of_words([])
    with pytest.raises(ValueError, match="words"):
        bag_of_words("a single string")


def test_word_model_vocab():
    wm = WordModel(CLASSES + ["Gym"], vocab={"kitchen": {"objects": ["wok"]}, "Gym": ["fitness room"]})
    assert wm.place_words[:3] == ["living", "kitchen", "bedroom"]
    assert wm.place_word("Gym") == "fitness" and wm.entries[1]["objects"] == ("wok",)
    generic = WordModel(["Home_Cinema"])
    assert generic.entries[0]["names"] == ("home cinema",) and generic.place_word(0) == "home"
    assert WordModel(["restroom", "washing_room"]).place_words == ["toilet", "washroom"]
    with pytest.raises(ValueError, match=r"vocab\['kitchen'\]\.names"):
        WordModel(CLASSES, vocab={"kitchen": {"names": []}})
    with pytest.raises(ValueError, match="vocab"):
        WordModel(CLASSES, vocab={"attic": ["attic"]})
    with pytest.raises(ValueError, match="person_names"):
        WordModel(CLASSES, person_names=[])


# --------------------------------------------------------------------------- validation


def test_bad_inputs(big_home):
    r = big_home
    f = np.full((3, 4), 0.25)
    with pytest.raises(ValueError, match="features"):
        Observations(np.array([0, 1, 2]), np.array([[np.nan] * 4] * 3), ["", "", ""], np.zeros(3, int), 8)
    with pytest.raises(ValueError, match="features"):
        Observations(np.array([0, 1, 2]), -f, ["", "", ""], np.zeros(3, int), 8)
    with pytest.raises(ValueError, match="features"):
        Observations(np.array([0, 1]), f, ["", ""], np.zeros(2, int), 8)
    with pytest.raises(ValueError, match="cells"):
        Observations(np.array([0, 1, 64]), f, ["", "", ""], np.zeros(3, int), 8)
    with pytest.raises(ValueError, match="words"):
        Observations(np.array([0, 1, 2]), f, ["", ""], np.zeros(3, int), 8)
    obs = Observations(np.array([0, 1, 2]), f, ["", "", ""], np.zeros(3, int), 8)
    occ = np.zeros((8, 8), np.int8)
    occ[0, 1] = OCCUPIED
    with pytest.raises(ValueError, match="non-free"):
        obs.check_cells(occ)
    with pytest.raises(ValueError, match="non-free"):
        aggregate(obs.cells, f, None, 8, occupancy=occ)
    with pytest.raises(ValueError, match="cells"):
        aggregate(np.array([0, 1, 99]), f, None, 8)
    with pytest.raises(ValueError, match="word_counts"):
        aggregate(obs.cells, f, np.zeros((2, 3)), 8)
    with pytest.raises(ValueError, match="feature_counts"):
        aggregate(obs.cells, f[:, 0], None, 8)

    class WrongLength:
        class_names = CLASSES
        n_scene_classes = 205

        def sample(self, classes, rng):
            return np.full((len(classes), 204), 1 / 204)

    with pytest.raises(ValueError, match="feature length"):
        synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 0, 20, WrongLength(), None)
    with pytest.raises(ValueError, match="features_model"):
        synthesise(r.occupancy, r.labels, r.rooms, CLASSES, 0, 20, PlaceModelFeatures(CLASSES[:5]), None)
    with pytest.raises(ValueError, match="labels"):
        synthesise(r.occupancy, r.labels, r.rooms, CLASSES[:2], 0, 20, PlaceModelFeatures(CLASSES[:2]), None)
    with pytest.raises(ValueError, match="places"):
        BankFeatures(np.full((3, 5), 0.2), ["kitchen", "living"])


def test_config_factories():
    pm = features_model_from_config({"name": "place_model", "concentration": 5.0, "n_scene_classes": 100}, CLASSES)
    assert isinstance(pm, PlaceModelFeatures) and pm.prototypes.shape == (10, 100) and pm.concentration == 5.0
    with pytest.raises(ValueError, match="unknown keys"):
        features_model_from_config({"name": "place_model", "concentraton": 5.0}, CLASSES)
    with pytest.raises(ValueError, match="features.name"):
        features_model_from_config({"name": "resnet"}, CLASSES)
    wm = word_model_from_config({"p_speak": 0.5, "word_noise": 0.1, "vocab": {"kitchen": ["cookery"]}}, CLASSES)
    assert wm.p_speak == 0.5 and wm.entries[1]["names"] == ("cookery",)
    with pytest.raises(ValueError, match="unknown keys"):
        word_model_from_config({"p_speek": 0.5}, CLASSES)


# --------------------------------------------------------------------------- SIGVerse bank


def test_bank_from_sigverse():
    root = shared_dataset("spcomapping_sigverse")
    bank = BankFeatures.from_sigverse(root)
    assert bank.features.shape[1] == 205 and bank.n_scene_classes == 205
    counts = bank.counts()
    for place in ("kitchen", "living", "bedroom", "entrance", "toilet", "washroom", "shower"):
        assert counts.get(place, 0) >= 3, (place, counts)
    assert sum(counts.values()) == bank.features.shape[0]
    np.testing.assert_allclose(bank.features.sum(1), 1.0, atol=1e-5)
    # each row is the Ft row recorded where (and in the trial where) the word was said
    home = root / "room1dk5"
    Ft = np.loadtxt(home / "Ft.csv", delimiter=",")
    one = BankFeatures.from_sigverse(root, homes=["room1dk5"], max_distance=1e-6)
    words = (home / "St.csv").read_text().strip().split(",")
    wanted = {"kitchen", "living", "bedroom", "entrance", "toilet", "washroom", "shower"}
    assert 0 < one.features.shape[0] <= sum(w in wanted for w in words)
    for row, src in zip(one.features, one.sources):
        np.testing.assert_array_equal(row, Ft[int(src.rsplit("row", 1)[1])])

    bound = bank.with_classes(CLASSES)
    f = bound.sample(np.array([0, 1, 2, 3, 7, 7]), np.random.default_rng(0))
    assert f.shape == (6, 205)
    kitchen_rows = bank.features[np.array(bank.places) == "kitchen"]
    assert np.isin(f[1], kitchen_rows).all() and any(np.array_equal(f[1], k) for k in kitchen_rows)
    with pytest.raises(ValueError, match="'bathroom'"):
        bound.sample(np.array([3]), 0, class_to_place={"bathroom": "sauna"})
    with pytest.raises(ValueError, match="'Garage'"):
        bank.with_classes(["Garage"]).sample(np.array([0]), 0)
    with pytest.raises(ValueError, match="class_names"):
        bank.sample(np.array([0]), 0)
    with pytest.raises(FileNotFoundError, match="homes"):
        BankFeatures.from_sigverse(root, homes=["no_such_home"])


def test_bank_agrees_with_read_spcomapping():
    """The bank's rows are the session reader's rows: same features, trials, positions and words."""
    root = shared_dataset("spcomapping_sigverse")
    bank = BankFeatures.from_sigverse(root)
    wanted = {p.lower() for p in DEFAULT_BANK_PLACES}
    expected = []  # (source, place) recomputed from the Session of each home
    for home in sorted(p.name for p in root.iterdir() if (p / "Ft.csv").is_file()):
        s = read_spcomapping(root / home)
        seen = set()
        for j, word in enumerate(s.utterances):
            if word.lower() not in wanted:
                continue
            rows = np.flatnonzero(s.image_trial == s.word_trial[j])
            dist = np.hypot(*(s.image_xy[rows] - s.word_xy[j]).T)
            i = int(rows[np.argmin(dist)])
            if dist.min() <= 0.5 and (i, word.lower()) not in seen:
                seen.add((i, word.lower()))
                expected.append((f"{home}/trial{int(s.word_trial[j])}/row{i}", word.lower(), s.features[i]))
    assert [(src, place) for src, place, _ in expected] == list(zip(bank.sources, bank.places))
    np.testing.assert_array_equal(bank.features, np.stack([f for _, _, f in expected]))


def test_bank_reads_with_the_session_rules(tmp_path):
    """Trailing commas are fine (as for read_spcomapping); a malformed St.csv names file, row and field."""
    home = tmp_path / "h"
    home.mkdir()
    (home / "Ft.csv").write_text("0.2,0.8,\n0.7,0.3,\n")
    (home / "Xtx.csv").write_text("0\n1\n")
    (home / "Xty.csv").write_text("0\n0\n")
    (home / "St.csv").write_text("kitchen,TV,")
    (home / "StXtx.csv").write_text("0.9\n0\n")
    (home / "StXty.csv").write_text("0\n0\n")
    bank = BankFeatures.from_sigverse(tmp_path)
    assert bank.places == ["kitchen"] and bank.sources == ["h/trial0/row1"]
    np.testing.assert_array_equal(bank.features, [[0.7, 0.3]])
    (home / "St.csv").write_text("kitchen,,TV,")
    with pytest.raises(SessionError, match=r"h/St.csv row 1, field 'word 2': empty word"):
        BankFeatures.from_sigverse(tmp_path)
