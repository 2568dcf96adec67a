"""SpCoMapGAN's word-anchored options (docs/method.md#word-anchored-conditions): evidence from
heard place names, word-anchored seeds, local evidence, region naming, many-to-one alignment,
modality weights, the sampled posterior and the idealised generator.

The homes and the GAN test double (``oracle_generator``) are those of ``test_concepts``."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from spcomapgan.completion.baselines import NearestSeedCompletion
from spcomapgan.completion.conditions import encode_condition
from spcomapgan.concepts.alignment import align_concepts
from spcomapgan.concepts.anchoring import (
    LocalEvidence,
    class_word_evidence,
    region_place_names,
    word_anchored_seeds,
)
from spcomapgan.concepts.spcoa import SpCoA
from spcomapgan.concepts.spcomapgan import SpCoMapGAN, SpCoMapGANMRF
from spcomapgan.concepts.spcomapping import SpCoMapping
from spcomapgan.core.grid import FREE, NO_LABEL
from test_concepts import CLASS_WORDS, VOCAB, observe, oracle_generator, sparse_cells, two_rooms


def test_class_word_evidence_counts_each_class_words():
    S = np.array([[2, 0, 1, 0, 0, 5], [0, 1, 0, 3, 0, 0]], float)  # kitchen x2 + restroom; bedroom + table
    E = class_word_evidence(S, VOCAB, CLASS_WORDS)
    np.testing.assert_array_equal(E, [[2, 0, 1], [0, 1, 0]])


def test_word_anchored_seeds_leave_cells_without_evidence_unseeded():
    E = np.array([[0, 0, 0], [2, 1, 0], [1, 1, 0], [0, 0, 0]], float)
    q = np.array([[0.1, 0.1, 0.8], [0.0, 1.0, 0.0], [0.2, 0.7, 0.1], [0.6, 0.3, 0.1]])
    np.testing.assert_array_equal(word_anchored_seeds(E, None, 0.0), [-1, 0, 0, -1])
    np.testing.assert_array_equal(word_anchored_seeds(E, q, 0.0), [-1, 0, 1, -1])  # the tie goes to the image
    np.testing.assert_array_equal(word_anchored_seeds(E, q, 5.0), [2, 1, 1, 0])  # images seed too
    # drawn in proportion to the scores
    u = np.random.default_rng(0).random(4000)
    draws = word_anchored_seeds(np.repeat(E[1:2], 4000, axis=0), None, 0.0, u)
    assert abs((draws == 0).mean() - 2 / 3) < 0.03 and set(draws) == {0, 1}


def test_local_evidence_decays_and_stops_at_walls():
    occ, room = two_rooms()
    free = occ == FREE
    G = occ.shape[0]
    cell = 5 * G + 6  # room A, next to the wall
    ev = np.array([[3.0, 0.0, 0.0]])
    loc = LocalEvidence(free, np.array([cell]), ev, rho0=0.9, scale=2.0)
    lf = loc.log_factor.reshape(3, G, G)
    assert lf[0, 5, 6] == pytest.approx(3 * np.log1p(3 * 0.9 / 0.1))
    assert lf[0, 5, 4] < lf[0, 5, 5] < lf[0, 5, 6]
    assert (lf[0][room == 1] == 0).all()  # behind the closed wall: no evidence
    assert (lf[1:] == 0).all()
    probs = np.full((3, G, G), 1 / 3)
    out = loc.apply(probs, free)
    np.testing.assert_allclose(out[:, free].sum(axis=0), 1.0)
    assert out[0, 5, 6] > 0.99 and np.allclose(out[:, room == 1], 1 / 3)
    assert LocalEvidence(free, np.array([cell]), ev, 0.0, 2.0).apply(probs, free) is probs
    with pytest.raises(ValueError, match="local_rho"):
        LocalEvidence(free, np.array([cell]), ev, 1.0, 2.0)


def test_region_place_names_use_only_words_heard_in_the_region():
    labels = np.array([[0, 0, 1], [1, 1, -1]])
    cells = np.array([0, 1, 2, 3])
    S = np.zeros((4, len(VOCAB)))
    S[0, VOCAB.index("kitchen")] = 1
    S[2, VOCAB.index("restroom")] = 2  # a toilet word heard in the bedroom region: not the toilet's name
    S[3, VOCAB.index("bedroom")] = 1
    assert region_place_names(labels, cells, S, VOCAB, CLASS_WORDS, 3) == ["kitchen", "bedroom", ""]


def test_align_concepts_best_lets_two_concepts_share_a_class():
    w = np.array([[5.0, 0, 0, 0, 0, 0], [3.0, 0, 0, 0, 0, 0], [0, 4.0, 0, 0, 0, 0]])
    one = align_concepts(w, VOCAB, CLASS_WORDS, 0.5)
    many = align_concepts(w, VOCAB, CLASS_WORDS, 0.5, one_to_one=False)
    assert one.tolist() == [0, -1, 1]  # one-to-one: the second kitchen concept has no class
    assert many.tolist() == [0, 0, 1]


def words_only_home(seed=3):
    """Two rooms; image features alike everywhere; room A's cells said "kitchen" in its left
    half only, room B's said "bedroom" at a few cells."""
    occ, room = two_rooms()
    rng = np.random.default_rng(seed)
    cells = sparse_cells(occ, room, rng, per_room=(14, 10))
    F, S, observed = observe(occ, room, cells, rng, informative=False, p_word=0.5)
    return occ, room, F, S, observed


def test_word_anchored_condition_seeds_only_where_a_place_name_was_heard():
    occ, room, F, S, observed = words_only_home()
    m = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=10, n_cycles=3, condition="words", random_state=0)
    m.fit(occ, F, S, observed, VOCAB)
    E = class_word_evidence(S, VOCAB, CLASS_WORDS)
    heard = E.sum(axis=1) > 0
    cond = m.condition_.reshape(-1)
    assert ((cond >= 0) == heard).all()  # every heard cell is a seed, nothing else is
    np.testing.assert_array_equal(cond[heard], np.argmax(E[heard], axis=1))
    free = occ == FREE
    assert (m.labels_[room == 0] == 0).all() and (m.labels_[room == 1] == 1).all()
    assert (m.labels_[~free] == NO_LABEL).all()
    # the paper's condition on the same data: every observed cell is seeded with its concept's class
    p = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=10, n_cycles=3, random_state=0).fit(occ, F, S, observed, VOCAB)
    assert ((p.condition_.reshape(-1) >= 0) == observed).sum() >= heard.sum()


def test_sampled_posterior_is_a_distribution_and_reproducible():
    occ, room, F, S, observed = words_only_home()
    gen = NearestSeedCompletion(3, grid_size=16, eps=0.3)
    kw = dict(burn_in=10, n_cycles=8, condition="words", completion="sample", output="mean", random_state=4)
    a = SpCoMapGAN(gen, CLASS_WORDS, **kw).fit(occ, F, S, observed, VOCAB)
    b = SpCoMapGAN(gen, CLASS_WORDS, **kw).fit(occ, F, S, observed, VOCAB)
    np.testing.assert_array_equal(a.class_probs_, b.class_probs_)
    free = occ == FREE
    np.testing.assert_allclose(a.class_probs_[:, free].sum(axis=0), 1.0, rtol=1e-5)
    # the cycles' maps are draws: with eps = 0.3 some cells differ between cycles
    assert (a.cycle_labels_[0] != a.cycle_labels_[-1]).any()
    np.testing.assert_array_equal(a.labels_, np.where(free, np.argmax(a.class_probs_, axis=0), NO_LABEL))


def test_local_evidence_overrides_a_wrong_generator_near_utterances():
    occ, room, F, S, observed = words_only_home()

    def always_toilet(x):
        out = np.full((x.shape[0], 3) + tuple(x.shape[2:]), 0.1)
        out[:, 2] = 0.8
        return out

    plain = SpCoMapGAN(always_toilet, CLASS_WORDS, burn_in=5, n_cycles=2, condition="words", random_state=0)
    local = SpCoMapGAN(always_toilet, CLASS_WORDS, burn_in=5, n_cycles=2, condition="words", local_rho=0.9,
                       local_scale=2.0, random_state=0)
    plain.fit(occ, F, S, observed, VOCAB)
    local.fit(occ, F, S, observed, VOCAB)
    E = class_word_evidence(S, VOCAB, CLASS_WORDS)
    heard = np.flatnonzero(E.sum(axis=1) > 0)  # E: one row per grid cell
    assert (plain.labels_.reshape(-1)[heard] == 2).all()
    np.testing.assert_array_equal(local.labels_.reshape(-1)[heard], np.argmax(E[heard], axis=1))
    assert (local.labels_ == 2).any()  # far from every utterance the generator's prior remains


def test_region_naming_and_mrf_accept_the_new_options():
    occ, room, F, S, observed = words_only_home()
    m = SpCoMapGANMRF(oracle_generator, CLASS_WORDS, burn_in=5, n_cycles=2, n_mrf_sweeps=6, mrf_burn_in=2,
                      condition="words", naming="region", alignment="best", word_weight=10.0, random_state=0)
    m.fit(occ, F, S, observed, VOCAB)
    assert m.place_word_of_class_[:2] == ["kitchen", "bedroom"] and m.place_word_of_class_[2] == ""
    names = m.predicted_place_names()
    assert set(names[room == 0]) == {"kitchen"} and set(names[room == 1]) == {"bedroom"}


@pytest.mark.parametrize("cls", [SpCoMapping, SpCoA])
def test_modality_weights_equal_scaled_counts(cls):
    occ, room, F, S, observed = words_only_home()
    kw = dict(n_concepts=4, n_sweeps=5, random_state=0)
    if cls is SpCoA:
        kw["n_positions"] = 3
    a = cls(word_weight=7.0, feature_weight=0.5, **kw).fit(occ, F, S, observed, VOCAB)
    b = cls(**kw).fit(occ, F * 0.5, S * 7.0, observed, VOCAB)
    np.testing.assert_array_equal(a.labels_, b.labels_)
    with pytest.raises(ValueError, match="word_weight"):
        cls(word_weight=0.0, **kw)


@pytest.mark.parametrize("kw, match", [
    ({"condition": "paper"}, "condition"), ({"completion": "mode"}, "completion"), ({"naming": "x"}, "naming"),
    ({"alignment": "greedy"}, "alignment"), ({"local_rho": 1.0}, "local_rho"), ({"local_scale": 0}, "local_scale"),
    ({"image_weight": -1}, "image_weight"), ({"condition": "words", "soft_condition": True}, "soft_condition"),
])
def test_spcomapgan_new_options_are_checked(kw, match):
    with pytest.raises(ValueError, match=match):
        SpCoMapGAN(oracle_generator, CLASS_WORDS, **kw)


def test_nearest_seed_completion_keeps_seeds_and_fills_by_geodesic_distance():
    occ, room = two_rooms()
    cond = np.full(occ.shape, NO_LABEL, np.int8)
    cond[5, 3], cond[5, 12] = 2, 1
    x = torch.from_numpy(encode_condition(occ, cond, 3))[None]
    p = NearestSeedCompletion(3)(x)
    assert p.shape == (1, 3) + occ.shape
    lab = p[0].argmax(axis=0)
    assert (lab[room == 0] == 2).all() and (lab[room == 1] == 1).all()
    free = occ == FREE
    np.testing.assert_allclose(p[0][:, free].sum(axis=0), 1.0)
    empty = NearestSeedCompletion(3)(torch.from_numpy(encode_condition(occ, np.full_like(cond, NO_LABEL), 3))[None])
    np.testing.assert_allclose(empty, 1 / 3)
    with pytest.raises(ValueError, match="method"):
        NearestSeedCompletion(3, method="bfs")
