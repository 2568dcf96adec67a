"""The arrangement prior of cell naming (spcomapgan.concepts.arrangement, docs/method.md#arrangement-prior):
its fit, its factor, its file, and where map-session, the config and the benchmark baseline use it."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from conftest import shared_dataset
from test_cli_session import SMOKE, checkpoint  # noqa: F401  (fixture)
from test_session_mapping import smoke_checkpoint, smoke_generator  # noqa: F401  (fixtures)
from test_taught_homes import ALIASES, write_taught_home

from spcomapgan.cli import main
from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.concepts.naming import cell_name_posterior, gate_radii, gate_to_nearest_hearing
from spcomapgan.sessions.mapping import arrangement_in_cells
from spcomapgan.sessions.params import SessionParams
from spcomapgan.sessions.semantic_map import SemanticMap
from spcomapgan.sessions.taught_eval import PriorBaseline
from spcomapgan.commands.fit_arrangement import fit_arrangement

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


def _line_homes(n_homes=3, seed=0):
    """Homes on a line: 玄関 at 0-1 m, 風呂 at 1-2 m (always next to it), 寝室 at 6-7 m (far)."""
    rng = np.random.default_rng(seed)
    homes = []
    for _ in range(n_homes):
        xs = np.concatenate([rng.uniform(0, 1, 10), rng.uniform(1, 2, 10), rng.uniform(6, 7, 10)])
        homes.append((np.stack([xs, np.zeros_like(xs)], axis=1), ["玄関"] * 10 + ["風呂"] * 10 + ["寝室"] * 10))
    return homes


def test_fit_counts_every_pair_of_a_home_once_each_way_and_never_across_homes():
    homes = _line_homes()
    prior = ArrangementPrior.fit(homes, bin_m=0.5, n_bins=8)
    assert prior.names == ("寝室", "玄関", "風呂")  # sorted
    assert prior.counts.shape == (3, 3, 8)
    assert prior.counts.sum() == 3 * 30 * 29  # ordered pairs, none with itself, none across homes
    assert np.array_equal(prior.counts, prior.counts.transpose(1, 0, 2))
    # 寝室 lies 4-7 m from 玄関: bins 8 to 14, all in the open-ended last bin of 8 x 0.5 m
    assert prior.counts[0, 1, -1] == prior.counts[0, 1].sum() == 3 * 100
    with pytest.raises(ValueError, match="bin_m"):
        ArrangementPrior.fit(homes, bin_m=0)
    with pytest.raises(ValueError, match="two named positions"):
        ArrangementPrior.fit([(np.zeros((1, 2)), ["玄関"])])
    with pytest.raises(ValueError, match="home 0: 2 positions but 1 names"):
        ArrangementPrior.fit([(np.zeros((2, 2)), ["玄関"])])


def test_the_factor_favours_the_name_arranged_at_that_distance_and_a_name_votes_once():
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=16)
    candidates = ["風呂", "寝室", "物置き"]  # 物置き: a word the homes never used
    dist = np.array([[1.0], [5.5]])  # a point 1 m and one 5.5 m from a hearing of 玄関
    f = prior.log_factor(dist, np.ones((1, 1)), ["玄関"], candidates)
    assert f[0, 0] > f[0, 1] and f[1, 1] > f[1, 0]  # the bath next to the entrance, the bedroom far
    assert np.allclose(f[:, 2], f[:, :2].min(axis=1))  # unknown candidate: the lowest known factor
    # the same name heard twice at the same distance votes once
    twice = prior.log_factor(np.array([[1.0, 1.0]]), np.ones((2, 1)), ["玄関"], candidates)
    assert np.allclose(twice, f[:1])
    # a heard name the prior does not hold says nothing
    assert np.allclose(prior.log_factor(dist, np.ones((1, 1)), ["廊下"], candidates), 0.0)
    # the same prior in cells of 0.25 m gives the same factor at the same distance in cells
    assert np.allclose(prior.in_cells(0.25).log_factor(dist / 0.25, np.ones((1, 1)), ["玄関"], candidates), f)


def test_the_yaml_form_round_trips_and_bad_files_name_the_field(tmp_path):
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=6, smoothing=2.0, source="lines",
                                 home_names=["a", "b", "c"])
    back = ArrangementPrior.from_dict(yaml.safe_load(yaml.safe_dump(prior.to_dict(), allow_unicode=True)))
    assert back.names == prior.names and np.array_equal(back.counts, prior.counts)
    assert (back.bin, back.smoothing, back.source, back.homes) == (0.5, 2.0, "lines", ("a", "b", "c"))
    assert json.dumps(prior.summary())  # what a map's metadata records
    d = prior.to_dict()
    with pytest.raises(ValueError, match="arrangement: missing counts"):
        ArrangementPrior.from_dict({k: v for k, v in d.items() if k != "counts"})
    with pytest.raises(ValueError, match=r"my.yaml: counts: expected shape \(3, 3, bins\)"):
        ArrangementPrior.from_dict({**d, "counts": [[1, 2]]}, "my.yaml")
    assert d["counts"]["寝室"]["風呂"] == " ".join(str(int(v)) for v in prior.counts[0, 2])  # one line per pair
    with pytest.raises(ValueError, match="counts.寝室.寝室: missing"):
        ArrangementPrior.from_dict({**d, "counts": {"寝室": {}}})
    with pytest.raises(ValueError, match="counts.寝室.玄関: expected numbers"):
        bad = {**d["counts"], "寝室": {**d["counts"]["寝室"], "玄関": "1 x"}}
        ArrangementPrior.from_dict({**d, "counts": bad})
    with pytest.raises(ValueError, match="counts.玄関: expected a mapping"):
        ArrangementPrior.from_dict({**d, "counts": {**d["counts"], "玄関": "1 2"}})
    with pytest.raises(ValueError, match="smoothing"):
        ArrangementPrior.from_dict({**d, "smoothing": 0})
    with pytest.raises(ValueError, match="distinct"):
        ArrangementPrior.from_dict({**d, "names": ["寝室", "寝室", "風呂"]})


def test_cell_naming_with_the_prior_names_the_room_arranged_there():
    """A corridor of 20 cells: 玄関 heard at cell 0; the map's prior calls the rest 風呂 first (its
    class's first word); the arrangement puts 風呂 next to the entrance and 寝室 far from it."""
    free = np.ones((1, 20), bool)
    probs = np.ones((2, 1, 20)) / 2
    labels = np.zeros((1, 20), int)
    vocab = ["玄関", "風呂", "寝室"]
    S = np.array([[1.0, 0.0, 0.0]])
    words = [["玄関"], ["風呂", "寝室"]]
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=16).in_cells(0.5)  # cells of 0.5 m
    args = (probs, labels, free, np.array([0]), S, vocab, words, 0.9, 1.0, 0.1)
    cols, plain = cell_name_posterior(*args)
    _, arranged = cell_name_posterior(*args, arrangement=prior, arrangement_weight=1.0)
    _, off = cell_name_posterior(*args, arrangement=prior, arrangement_weight=0.0)
    assert np.allclose(off, plain)
    name = {w: list(cols).index(vocab.index(w)) for w in vocab}
    assert arranged[3, name["風呂"]] > arranged[3, name["寝室"]]  # 1.5 m from the entrance
    assert arranged[13, name["寝室"]] > arranged[13, name["風呂"]]  # 6.5 m from it
    assert plain[13, name["風呂"]] > plain[13, name["寝室"]]  # without it, the class's first word


def test_the_maps_prior_grows_with_the_distance_from_the_teachings():
    """prior_reach: at a hearing the names' prior has no weight (the posterior is the local
    evidence's, as with prior_weight 0), from ``prior_reach`` cells on its full weight, between the two."""
    free = np.ones((1, 20), bool)
    probs = np.stack([np.full((1, 20), 0.9), np.full((1, 20), 0.1)])  # the map calls every cell class 0
    labels = np.zeros((1, 20), int)
    vocab, words = ["a", "b"], [["a"], ["b"]]
    S = np.array([[0.0, 1.0]])  # "b" heard at cell 0
    args = (probs, labels, free, np.array([0]), S, vocab, words, 0.5, 3.0, 0.1)
    cols, full = cell_name_posterior(*args, prior_weight=1.0)
    _, none = cell_name_posterior(*args, prior_weight=0.0)
    _, reach = cell_name_posterior(*args, prior_weight=1.0, prior_reach=8.0)
    b = list(cols).index(1)
    np.testing.assert_allclose(reach[0], none[0])
    np.testing.assert_allclose(reach[8:], full[8:])
    assert none[4, b] > reach[4, b] > full[4, b]
    np.testing.assert_allclose(cell_name_posterior(*args, prior_weight=1.0, prior_reach=0.0)[1], full)
    # nothing heard: no distance to grow over, the prior as it is
    quiet = (probs, labels, free, np.array([0]), np.zeros((1, 2)), vocab, words, 0.5, 3.0, 0.1)
    np.testing.assert_allclose(cell_name_posterior(*quiet, prior_weight=1.0, prior_reach=8.0)[1],
                               cell_name_posterior(*quiet, prior_weight=1.0)[1])


def test_map_session_takes_the_prior_in_cells_only_with_a_weight():
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=8)
    infer = {"spcomapgan": {"sampler": "spcomapgan", "name_arrangement_weight": 0.5}, "spcoa": {"sampler": "spcoa"}}
    got = arrangement_in_cells(infer, "spcomapgan", prior.to_dict(), 0.25)["spcomapgan"]["name_arrangement"]
    assert isinstance(got, ArrangementPrior) and got.bin == 2.0  # 0.5 m in cells of 0.25 m
    assert arrangement_in_cells(infer, "spcoa", prior.to_dict(), 0.25) is infer  # no cell naming
    assert arrangement_in_cells(infer, "spcomapgan", {}, 0.25) is infer
    off = {"spcomapgan": {"sampler": "spcomapgan", "name_arrangement_weight": 0.0}}
    assert arrangement_in_cells(off, "spcomapgan", prior.to_dict(), 0.25) is off
    with pytest.raises(ValueError, match="session.arrangement: missing names"):
        arrangement_in_cells(infer, "spcomapgan", {"bin_m": 0.5, "counts": []}, 0.25)


def test_the_sampler_and_the_config_check_the_prior(smoke_generator):  # noqa: F811
    from spcomapgan.concepts.spcomapgan import SpCoMapGAN

    gen, classes = smoke_generator
    with pytest.raises(ValueError, match="name_arrangement: expected an ArrangementPrior"):
        SpCoMapGAN(gen, None, class_names=classes, name_arrangement={"names": []})
    with pytest.raises(ValueError, match="name_arrangement_weight"):
        SpCoMapGAN(gen, None, class_names=classes, name_arrangement_weight=-1.0)
    with pytest.raises(ValueError, match="name_gate_same"):
        SpCoMapGAN(gen, None, class_names=classes, name_gate_same=1.5)
    with pytest.raises(ValueError, match="name_prior_reach"):
        SpCoMapGAN(gen, None, class_names=classes, name_prior_reach=-1.0)
    problems = list(SessionParams.model_validate({"arrangement": {"names": ["a"], "bin_m": 0.5,
                                                                  "counts": [[[1, 2]]], "smoothing": -1}}).checks())
    assert problems and problems[0][0] == ("arrangement",) and "smoothing" in problems[0][1]


def test_the_committed_prior_is_the_fit_of_the_shared_homes_it_names():
    from conftest import ROOT

    from spcomapgan.pipeline.compose import compose

    cfg = compose(ROOT / "conf")["session"]
    prior = ArrangementPrior.from_dict(cfg["arrangement"])
    assert prior.homes == ("3LDK_01", "3LDK_02", "3LDK_03", "3LDK_04")
    assert "寝室" in prior.names and "風呂" in prior.names
    assert cfg["taught_homes"]["method_overrides"]["spcomapgan"]["name_arrangement_weight"] > 0
    assert compose(ROOT / "conf", ["session/arrangement=none"])["session"]["arrangement"] == {}
    data = shared_dataset("spcotmhp_3ldk")
    fresh = fit_arrangement([data / h for h in prior.homes], prior.bin, prior.n_bins,
                            prior.smoothing / len(prior.homes))
    assert fresh.names == prior.names and np.array_equal(fresh.counts, prior.counts)


def test_fit_arrangement_command_writes_a_prior_map_session_reads(tmp_path, capsys):
    a = write_taught_home(tmp_path / "3LDK_07", seed=1)
    b = write_taught_home(tmp_path / "3LDK_08", seed=2)
    out = tmp_path / "mine.yaml"
    assert main(["fit-arrangement", str(a), str(b), "--out", str(out), "--bins", "10"]) == 0
    assert "4 names" in capsys.readouterr().out
    prior = ArrangementPrior.from_dict(yaml.safe_load(out.read_text(encoding="utf-8")))
    assert prior.homes == ("3LDK_07", "3LDK_08") and prior.n_bins == 10 and prior.smoothing == 2 * 3.0
    assert main(["fit-arrangement", str(tmp_path), "--out", str(tmp_path / "x.yaml")]) == 2
    assert "not a taught-home folder" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text("names: [a]\n", encoding="utf-8")
    assert main(["map-session", str(a), "--checkpoint", str(tmp_path / "none.pt"), "--out", str(tmp_path / "o"),
                 "--arrangement", str(bad)]) == 2
    assert f"--arrangement {bad}: missing bin_m, counts" in capsys.readouterr().err


def test_the_no_map_baseline_answers_the_nearest_teaching_near_it_and_the_arrangement_beyond():
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=16)
    base = PriorBaseline(0.4, "寝室", prior, 1.0)
    taught_xy, names = np.array([[0.5, 0.0]]), np.array(["玄関"], dtype=object)
    got = base.answer(taught_xy, names, np.array([[0.6, 0.0], [1.6, 0.0], [6.5, 0.0]]))
    assert list(got) == ["玄関", "風呂", "寝室"]
    assert "arrangement prior" in base.label and "no map" in base.label


def test_the_factor_is_the_sum_over_hearings_of_each_names_share_of_the_log_ratio():
    """The vectorised factor against the definition, hearing by hearing, with mixed hearings."""
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=16)
    rng = np.random.default_rng(3)
    heard_names, candidates = ["玄関", "風呂", "廊下"], ["寝室", "風呂", "玄関", "物置き"]
    E = rng.random((6, 3)) * (rng.random((6, 3)) < 0.6)
    E[:, 0] += 1.0
    dist = rng.uniform(0, 9, (20, 6))
    got = prior.log_factor(dist, E, heard_names, candidates)
    index = {n: i for i, n in enumerate(prior.names)}
    ratio = prior._log_ratio
    want = np.zeros((20, 3))
    for h, a in enumerate(heard_names[:2]):  # 廊下: not in the prior, says nothing
        share = E[:, h] / E[:, h].sum()
        for j in range(6):
            bins = np.minimum((dist[:, j] / 0.5).astype(int), 15)
            want += share[j] * ratio[index[a]][[index[b] for b in candidates[:3]]][:, bins].T
    assert np.allclose(got[:, :3], want) and np.allclose(got[:, 3], want.min(axis=1))


def test_each_names_gate_reaches_as_far_as_its_rooms_do_in_the_fitted_homes():
    """On the line homes a 寝室 lies within 1 m of another 寝室 and 4 m or more from anything else:
    a third of the smoothed pairs at 1-4 m are 寝室 (the smoothing alone), none beyond."""
    prior = ArrangementPrior.fit(_line_homes(), bin_m=0.5, n_bins=16)
    radius = dict(zip(prior.names, prior.same_name_radius(0.5)))
    assert radius["寝室"] == 1.0  # at 1-1.5 m a third of the (pseudo-)pairs: below a half
    assert dict(zip(prior.names, prior.same_name_radius(0.2)))["寝室"] >= 4.0  # a third is not below a fifth
    assert radius["玄関"] <= 1.0 and radius["風呂"] <= 1.0  # the entrance and the bath adjoin
    lone = ArrangementPrior(("寝室",), np.ones((1, 1, 4)), 0.5)
    assert lone.same_name_radius(0.5)[0] == np.inf  # every pair the same name: never below
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match="share"):
            prior.same_name_radius(bad)
    vocab, words = ["寝室", "物置き", "玄関"], [["寝室", "物置き"], ["玄関"]]
    gates = gate_radii(2.0, vocab, words, prior, 0.5)  # the columns in vocabulary order
    assert list(gates) == [1.0, 2.0, min(2.0, radius["玄関"])]  # 物置き: a name the prior lacks keeps the gate
    assert list(gate_radii(2.0, vocab, words, prior, 0.0)) == [2.0] * 3
    assert list(gate_radii(2.0, vocab, words, None, 0.5)) == [2.0] * 3


def test_the_gate_of_a_hearing_is_its_most_heard_names():
    """A corridor of 20 cells: name 0 heard at cell 0 with a gate of 2 cells, name 1 at cell 19 with 6."""
    free = np.ones((1, 20), bool)
    E = np.array([[1.0, 0.0], [0.0, 1.0]])
    probs = gate_to_nearest_hearing(np.full((20, 2), -1.0), free, np.array([0, 19]), E, np.array([2.0, 6.0]))
    gated = probs[:, 0] >= 0
    assert list(np.flatnonzero(gated)) == [0, 1, 2, *range(13, 20)]
    assert (probs[:3, 0] == 1).all() and (probs[13:, 1] == 1).all()
    same = gate_to_nearest_hearing(np.full((20, 2), -1.0), free, np.array([0, 19]), E, 6.0)
    assert np.array_equal(same, gate_to_nearest_hearing(np.full((20, 2), -1.0), free, np.array([0, 19]), E,
                                                        np.array([6.0, 6.0])))
    geo = gate_to_nearest_hearing(np.full((20, 2), -1.0), free, np.array([0, 19]), E, np.array([2.0, 6.0]),
                                  "geodesic")
    assert np.array_equal(geo >= 0, probs >= 0)
    with pytest.raises(ValueError, match="gate"):
        gate_to_nearest_hearing(np.zeros((20, 2)), free, np.array([0]), E[:1], np.array([-1.0, 1.0]))


def test_map_session_gates_each_name_at_positions_as_its_cells(tmp_path, checkpoint):  # noqa: F811
    home = write_taught_home(tmp_path / "3LDK_09", seed=3)
    aliases = tmp_path / "ja.yaml"
    aliases.write_text(yaml.safe_dump(ALIASES, allow_unicode=True), encoding="utf-8")
    common = ["map-session", str(home), "--teach", "random:0.2", "--checkpoint", str(checkpoint), "--aliases",
              str(aliases), *SMOKE]
    assert main([*common, "--out", str(tmp_path / "per_name")]) == 0
    assert main([*common, "--out", str(tmp_path / "one"), "-o",
                 "session.taught_homes.method_overrides.spcomapgan.name_gate_same=0"]) == 0
    per_name, one = SemanticMap.load(tmp_path / "per_name"), SemanticMap.load(tmp_path / "one")
    assert per_name.meta["hyperparameters"]["name_gate_same"] == 0.2
    names = np.asarray(per_name.vocabulary, dtype=object)[per_name.name_columns]
    from conftest import ROOT

    from spcomapgan.pipeline.compose import compose

    prior = ArrangementPrior.from_dict(compose(ROOT / "conf")["session"]["arrangement"])
    radius = dict(zip(prior.names, prior.same_name_radius(0.2)))
    expected = [min(2.0, radius.get(n, 2.0)) for n in names]
    assert np.allclose(per_name.name_gates_m, expected, atol=1e-9)
    assert per_name.name_gates_m.min() < 2.0 and np.allclose(one.name_gates_m, 2.0)
    # a position is gated as far as its nearest hearing's most heard name reaches
    import dataclasses

    two = np.zeros((2, len(names)), np.float32)
    two[0, 0], two[1, 1] = 1.0, 1.0
    gates = np.full(len(names), 2.0)
    gates[0] = 0.5
    probe = dataclasses.replace(per_name, hearing_xy=np.array([[0.0, 0.0], [10.0, 0.0]]), hearing_names=two,
                                name_gates_m=gates)
    inside, shares = probe.gated_shares(np.array([[0.4, 0.0], [0.8, 0.0], [11.5, 0.0], [12.5, 0.0]]))
    assert list(inside) == [True, False, True, False] and list(shares.argmax(axis=1)) == [0, 0, 1, 1]
