"""The answer at a position when hearings tie and when the question names its candidates
(:meth:`SemanticMap.gated_shares`, :meth:`SemanticMap.place_names_at` with ``among``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_session_mapping import smoke_cfg, smoke_checkpoint, smoke_generator, two_room_smap  # noqa: F401

from spcomapgan.sessions.mapping import build_semantic_map


@pytest.fixture(scope="module")
def rooms(two_room_smap):  # noqa: F811
    """test_session_mapping's two-room map (restroom left, lounge right) with a third word, ``hall``,
    that no cell holds, and the gate's fields left for each test to set."""
    smap, _, wa, wb = two_room_smap
    assert sorted(smap.vocabulary) == ["lounge", "restroom"]
    vocab = list(smap.vocabulary) + ["hall"]
    probs = np.hstack([smap.word_probs, np.zeros((len(smap.word_probs), 1), np.float32)])
    smap = dataclasses.replace(smap, vocabulary=vocab, word_probs=probs, name_columns=np.arange(3, dtype=np.int64),
                               name_gate_m=0.5, name_gates_m=np.zeros(0),
                               hearing_xy=np.zeros((0, 2)), hearing_names=np.zeros((0, 3), np.float32))
    return smap, wa, wb


def heard(smap, points, names, **kw):
    """``smap`` with hearings at ``points`` ``(K, 2)`` of one name each (``names``, vocabulary words)."""
    H = np.zeros((len(points), len(smap.vocabulary)), np.float32)
    H[np.arange(len(points)), [smap.vocabulary.index(n) for n in names]] = 1.0
    return dataclasses.replace(smap, hearing_xy=np.asarray(points, dtype=np.float64), hearing_names=H, **kw)


def test_hearings_at_one_pose_are_pooled_and_the_cell_breaks_the_tie(rooms):
    smap, wa, wb = rooms
    p = wa[:1]
    tied = heard(smap, [p[0], p[0], p[0] + [3.0, 0.0]], ["lounge", "restroom", "lounge"])
    inside, shares = tied.gated_shares(p)
    assert inside.all()
    np.testing.assert_allclose(shares, [[0.5, 0.5, 0.0]])
    # p(word) splits the cell's place-name mass between the two names heard there
    before = smap.word_probs[smap.cells_at(p)[0]][0].astype(np.float64)
    after = tied.word_probs_at(p)[0]
    np.testing.assert_allclose(after[:2], [before[:2].sum() / 2] * 2, rtol=1e-6)
    # the names tie; the cell (the left room's, restroom's) decides, whichever hearing came first
    assert tied.place_names_at(p).tolist() == ["restroom"]
    swapped = heard(smap, [p[0], p[0]], ["restroom", "lounge"])
    assert swapped.place_names_at(p).tolist() == ["restroom"]
    # one hearing nearer than the other: no pooling, the nearest one's name (the old rule)
    near = heard(smap, [p[0], p[0] + [0.2, 0.0]], ["lounge", "restroom"])
    np.testing.assert_allclose(near.gated_shares(p)[1], [[1.0, 0.0, 0.0]])
    assert near.place_names_at(p).tolist() == ["lounge"]


def test_a_tie_the_cell_cannot_break_is_a_coin_of_the_maps_seed(rooms):
    smap, wa, _ = rooms
    p = wa[:1]
    cell = smap.cells_at(p)[0][0]
    probs = smap.word_probs.copy()
    probs[cell, :2] = probs[cell, :2].mean()
    flat = heard(dataclasses.replace(smap, word_probs=probs), [p[0], p[0]], ["lounge", "restroom"])
    answers = {}
    for seed in range(12):
        m = dataclasses.replace(flat, meta={**flat.meta, "seed": seed})
        answers[seed] = m.place_names_at(p).tolist()[0]
        assert m.place_names_at(p).tolist()[0] == answers[seed]  # the same map: the same answer
    assert set(answers.values()) == {"lounge", "restroom"}


def test_an_asked_set_of_names(rooms):
    smap, wa, wb = rooms
    xy = np.vstack([wa, wb])
    plain = smap.place_names_at(xy)
    assert set(plain[: len(wa)]) == {"restroom"} and set(plain[len(wa):]) == {"lounge"}
    # the cell's name when it is asked (any case), else the cell's most probable asked name
    assert smap.place_names_at(xy, among=[" Restroom", "LOUNGE"]).tolist() == plain.tolist()
    assert set(smap.place_names_at(xy, among=["restroom"])) == {"restroom"}
    # names the vocabulary lacks cannot be answered
    assert set(smap.place_names_at(xy, among=["kitchen"])) == {""}
    assert smap.place_names_at(xy, among=["kitchen", "lounge"]).tolist() == ["lounge"] * len(xy)
    # the gate counts only hearings of asked names: "hall" said right there, "lounge" 0.3 m away
    p = wa[:1]
    both = heard(smap, [p[0], p[0] + [0.3, 0.0]], ["hall", "lounge"])
    assert both.place_names_at(p).tolist() == ["hall"]
    assert both.place_names_at(p, among=["lounge", "restroom"]).tolist() == ["lounge"]
    # ... within the gate only: 0.6 m away, the cell answers
    far = heard(smap, [p[0], p[0] + [0.6, 0.0]], ["hall", "lounge"])
    assert far.place_names_at(p, among=["lounge", "restroom"]).tolist() == ["restroom"]


def test_answers_at_is_place_names_at_and_words_at_in_one_reading(rooms):
    smap, wa, wb = rooms
    xy = np.vstack([wa, wb])
    for among in (None, ["lounge", "restroom"]):
        names, words = smap.answers_at(xy, 2, among=among)
        assert names.tolist() == smap.place_names_at(xy, among).tolist()
        assert words == smap.words_at(xy, 2, among=among)
    with pytest.raises(ValueError, match="among: none of kitchen is in the session vocabulary"):
        smap.answers_at(xy, among=["kitchen"])
    # a map without words says so (not an error about an `among` nobody gave)
    mute = dataclasses.replace(smap, vocabulary=[], word_probs=np.zeros((len(smap.word_probs), 0), np.float32),
                               name_columns=np.zeros(0, np.int64), hearing_names=np.zeros((0, 0), np.float32))
    with pytest.raises(ValueError, match=r"the session vocabulary has 0 words"):
        mute.answers_at(xy[:2])


def test_recorded_home_answers_among_the_scored_names(smoke_generator):
    """room1ldk4: trial 0's person said ``corridor`` where trial 2's said ``entrance``; a question
    among the scored names answers ``entrance`` there, and every answer is one of them."""
    from conftest import shared_dataset

    from spcomapgan.ros.mapserver import read_map
    from spcomapgan.sessions.realspace import place_utterances
    from spcomapgan.sessions.session import read_session

    root = shared_dataset("spcomapping_sigverse")
    session, occ = read_session(root / "room1ldk4"), read_map(root / "map" / "room1ldk4.yaml")
    gen, classes = smoke_generator
    infer, scfg = smoke_cfg()
    names = list(scfg["eval_place_names"])
    smap = build_semantic_map(session.select_trials([0, 2]), occ, gen, classes, "spcomapgan", infer, scfg, 0)
    assert smap.name_gate_m == pytest.approx(0.6) and "corridor" in smap.vocabulary
    xy, truth = place_utterances(session, names, [1])
    asked = smap.place_names_at(xy, among=names)
    assert set(asked) <= set(names)
    spot = np.array([[-3.93, -1.90]])  # trial 1's entrance; trial 0 said corridor 0.02 m away
    assert smap.place_names_at(spot).tolist() == ["corridor"]
    assert smap.place_names_at(spot, among=names).tolist() == ["entrance"]
