"""Taught homes (spcomapgan.sessions.taught_homes, .taught_eval) and cell naming (concepts.naming).

A synthetic taught home is written in the SpCoTMHP layout (two rooms of the test map of
``test_session_mapping.py``, 15 positions per place); the shared 3LDK homes are read when present.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import shared_dataset
from test_cli_session import CONF, SMOKE, checkpoint  # noqa: F401  (fixture)
from test_session_mapping import smoke_cfg, smoke_checkpoint, smoke_generator, two_room_map, xy_of  # noqa: F401  (fixtures)

from spcomapgan.cli import main
from spcomapgan.commands.map_session import write_outputs
from spcomapgan.concepts.naming import cell_name_posterior, gate_to_nearest_hearing, home_name_factor, name_columns
from spcomapgan.core.grid import FREE, OCCUPIED
from spcomapgan.observe.session_files import SessionError
from spcomapgan.ros.mapserver import occupancy_image, read_map, write_map
from spcomapgan.sessions.mapping import build_semantic_map
from spcomapgan.sessions.semantic_map import SemanticMap
from spcomapgan.sessions.taught_eval import TaughtSpec, evaluate_home, summarise_taught
from spcomapgan.sessions.taught_homes import (
    PLACE_SIZE,
    answerable,
    is_taught_home,
    read_taught_home,
    session_profile,
    taught_session,
    teach_index,
    teaching_shares,
)

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")

NAMES = ("キッチン", "寝室", "リビング", "トイレ")
ALIASES = {"kitchen": ["キッチン", "ダイニング"], "bedroom": ["寝室"], "living_room": ["リビング"], "toilet": ["トイレ"]}


def taught_benchmark():
    """``benchmarks/taught_homes.py`` as a module (the benchmarks are scripts, not a package)."""
    folder = str(Path(CONF).parent / "benchmarks")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    return importlib.import_module("taught_homes")


def write_taught_home(root, n_places: int = 4, seed: int = 0, extra_names: int = 0):
    """Two rooms, two places in each (left: キッチン, 寝室; right: リビング, トイレ), 15 positions each."""
    rng = np.random.default_rng(seed)
    m = two_room_map()
    (root / "position").mkdir(parents=True)
    (root / "name" / "per_100").mkdir(parents=True)
    (root / "googlenet_prob").mkdir()
    (root / "map").mkdir()
    boxes = [((10, 30), (10, 55)), ((40, 70), (10, 55)), ((10, 30), (65, 110)), ((40, 70), (65, 110))]
    lines = ["index,theta,x,y,sin,cos"]
    i = 0
    for place in range(n_places):
        (r0, r1), (c0, c1) = boxes[place]
        for _ in range(PLACE_SIZE):
            x, y = xy_of(m, [rng.integers(r0, r1)], [rng.integers(c0, c1)])[0]
            lines.append(f"{i},0.0,{x:.3f},{y:.3f},0.0,1.0")
            (root / "name" / "per_100" / f"word{i}.txt").write_text(NAMES[place] + " \n", encoding="utf-8")
            counts = np.zeros(6, int)
            counts[place] = 80
            counts[(place + 1) % 6] = 20
            (root / "googlenet_prob" / f"{i}.csv").write_text("\n".join(map(str, counts)) + "\n")
            i += 1
    for j in range(extra_names):  # more name files than positions: the CSV decides
        (root / "name" / "per_100" / f"word{i + j}.txt").write_text("廊下\n", encoding="utf-8")
    (root / "position" / "3LDK_9_position.csv").write_text("\n".join(lines) + "\n")
    write_map(root / "map" / "s3LDK_09.yaml", occupancy_image(m.occupancy), m.resolution, m.origin)
    return root


@pytest.fixture
def home_dir(tmp_path):
    return write_taught_home(tmp_path / "3LDK_09", extra_names=3)


def test_reader_gives_positions_names_normalised_features_and_the_map(home_dir):
    assert is_taught_home(home_dir) and not is_taught_home(home_dir / "name")
    home = read_taught_home(home_dir)
    assert len(home) == 4 * PLACE_SIZE and home.xy.shape == (60, 2)
    assert home.names[:2] == ["キッチン", "キッチン"] and home.names[-1] == "トイレ"  # trailing space stripped
    np.testing.assert_allclose(home.features.sum(axis=1), 1.0)
    assert home.features[0, 0] == pytest.approx(0.8)
    assert home.map_yaml.name == "s3LDK_09.yaml"
    np.testing.assert_array_equal(home.places, np.repeat(np.arange(4), PLACE_SIZE))


@pytest.mark.parametrize("case, match", [
    ("header", "missing column"), ("number", "row 3, field 'y': expected a number"),
    ("name", "word7.txt: missing"), ("feature", "2.csv: 3 values"), ("map", "no map_server yaml"),
])
def test_reader_errors_name_the_file_row_and_field(home_dir, case, match):
    pos = home_dir / "position" / "3LDK_9_position.csv"
    if case == "header":
        pos.write_text(pos.read_text().replace("index,theta,x,y", "index,theta,x,z"))
    elif case == "number":
        lines = pos.read_text().splitlines()
        lines[2] = "1,0.0,0.5,abc,0.0,1.0"
        pos.write_text("\n".join(lines) + "\n")
    elif case == "name":
        (home_dir / "name" / "per_100" / "word7.txt").unlink()
    elif case == "feature":
        (home_dir / "googlenet_prob" / "2.csv").write_text("1,2,3\n")
    else:
        for f in (home_dir / "map").iterdir():
            f.unlink()
    with pytest.raises(SessionError, match=match) as exc:
        read_taught_home(home_dir)
    assert "3LDK_09" in str(exc.value)


def test_teach_index_protocols():
    a = teach_index(150, "random:0.1", seed=3)
    assert a.size == 15 and (np.diff(a) > 0).all() and np.array_equal(a, teach_index(150, "random:0.1", seed=3))
    assert not np.array_equal(a, teach_index(150, "random:0.1", seed=4))
    np.testing.assert_array_equal(teach_index(150, "first:0.5"), np.arange(75))
    np.testing.assert_array_equal(teach_index(10, "all"), np.arange(10))
    assert teach_index(150, "random:0.001").size == 1
    for bad in ("random", "random:0", "random:1.5", "half:0.5", "all:0.5", "first:x"):
        with pytest.raises(ValueError, match="--teach"):
            teach_index(150, bad)


def test_taught_session_holds_only_the_taught_positions(home_dir):
    home = read_taught_home(home_dir)
    idx = teach_index(len(home), "random:0.2", 1)
    s = taught_session(home, idx)
    assert len(s.word_xy) == len(s.image_xy) == idx.size and s.fmt == "spcotmhp"
    assert s.utterances == [home.names[i] for i in idx]
    np.testing.assert_array_equal(s.word_xy, home.xy[idx])
    assert s.where("word", 0) == f"3LDK_09/position/3LDK_9_position.csv row {idx[0] + 2}"


def test_answerable_leaves_out_positions_on_walls_and_outside():
    m = two_room_map()
    inside, wall = xy_of(m, [30], [30]), xy_of(m, [30], [60])  # the dividing wall is 1 px
    far = np.array([[m.bounds()[0] - 5.0, 0.0]])
    np.testing.assert_array_equal(answerable(m, np.vstack([inside, wall, far]), 0.5), [True, True, False])
    assert not answerable(m, wall, 0.0)[0]


# --------------------------------------------------------------------------- naming


def _grid_home():
    """A 12 x 12 free grid with a wall at column 6 (a door at row 10); kitchen class on the left."""
    G = 12
    free = np.ones((G, G), bool)
    free[:, 6] = False
    free[10, 6] = True
    probs = np.zeros((2, G, G))
    probs[0, :, :6], probs[1, :, 6:] = 0.9, 0.9
    probs[1, :, :6], probs[0, :, 6:] = 0.1, 0.1
    labels = np.where(free, probs.argmax(axis=0), -1)
    return G, free, probs * free, labels


def test_cell_naming_reproduces_teaching_and_uses_the_dictionary():
    G, free, probs, labels = _grid_home()
    vocab = ["ダイニング", "キッチン", "寝室"]  # 寝室 never heard: only the dictionary has it
    words = [["キッチン", "ダイニング"], ["寝室"]]
    cells = np.array([2 * G + 1, 2 * G + 4])  # キッチン heard at (2, 1), ダイニング at (2, 4)
    S = np.array([[0, 1, 0], [1, 0, 0]])
    cols, member = name_columns(vocab, words)
    assert [vocab[c] for c in cols] == vocab and member[0, 1] == 1.0 and member[0, 0] == 0.5
    for metric, pooling in (("geodesic", "sum"), ("euclidean", "max"), ("euclidean", "sum")):
        cols, p = cell_name_posterior(probs, labels, free, cells, S, vocab, words, 0.99, 2.0, 0.1, 1.0, metric, pooling)
        best = np.asarray(vocab)[cols][p.argmax(axis=1)].reshape(G, G)
        assert best[2, 1] == "キッチン" and best[2, 4] == "ダイニング", metric  # the taught cells themselves
        assert best[5, 9] == "寝室", metric  # the bedroom class, where nothing was heard: the dictionary's word
        np.testing.assert_allclose(p[free.reshape(-1)].sum(axis=1), 1.0)
        assert (p[~free.reshape(-1)] == 0).all()
    # without the dictionary word in the vocabulary the bedroom side cannot be called 寝室
    cols, p = cell_name_posterior(probs, labels, free, cells, S[:, :2], vocab[:2], words, 0.99, 2.0, 0.1)
    assert set(np.asarray(vocab[:2])[cols][p.argmax(axis=1)]) <= {"キッチン", "ダイニング"}


def test_many_teachings_outweigh_one_stray_word_when_evidence_accumulates():
    G, free, probs, labels = _grid_home()
    vocab, words = ["キッチン", "寝室"], [["キッチン"], ["寝室"]]
    cells = np.array([3 * G + c for c in range(6)] + [3 * G + 2])  # キッチン 6 times; 寝室 once, amid them
    S = np.array([[1, 0]] * 6 + [[0, 1]])
    cols, p = cell_name_posterior(probs, labels, free, cells, S, vocab, words, 0.9, 3.0, 0.1, 1.0, "geodesic", "sum")
    best = np.asarray(vocab)[cols][p.argmax(axis=1)].reshape(G, G)
    assert best[3, 2] == "キッチン" and best[4, 1] == "キッチン"


def test_name_gate_answers_the_nearest_hearing_near_it_and_the_posterior_beyond():
    G, free, probs, labels = _grid_home()
    vocab = ["キッチン", "寝室"]
    words = [["キッチン"], ["寝室"]]
    # 寝室 heard once at (2, 1), amid the kitchen class; キッチン heard at (9, 4), 7 cells below
    cells, S = np.array([2 * G + 1, 9 * G + 4]), np.array([[0, 1], [1, 0]])
    args = (probs, labels, free, cells, S, vocab, words, 0.5, 1.0, 0.1, 1.0, "euclidean", "max")
    cols, plain = cell_name_posterior(*args)
    name = np.asarray(vocab)[cols]
    best = name[plain.argmax(axis=1)].reshape(G, G)
    assert best[2, 4] == "キッチン"  # 3 cells from the teaching: the kitchen prior outweighs one weak hearing
    cols, gated = cell_name_posterior(*args, gate=3.0)
    best = name[gated.argmax(axis=1)].reshape(G, G)
    assert best[2, 4] == "寝室" and best[4, 3] == "寝室"  # within 3 cells of 寝室's hearing: its name
    assert best[6, 4] == "キッチン"  # nearer the キッチン hearing (3 cells) than 寝室's (4.1)
    rr, cc = np.divmod(np.arange(G * G), G)
    out = free.reshape(-1) & (np.hypot(rr - 2, cc - 1) > 3) & (np.hypot(rr - 9, cc - 4) > 3)
    np.testing.assert_array_equal(gated[out], plain[out])  # beyond the gate: the posterior, untouched
    np.testing.assert_array_equal(gated[~free.reshape(-1)], 0.0)
    np.testing.assert_allclose(gated[free.reshape(-1)].sum(axis=1), 1.0)
    _, zero = cell_name_posterior(*args, gate=0.0)
    np.testing.assert_array_equal(zero, plain)  # gate 0: today's posterior, bit for bit
    # two names heard in one cell: the gated cells share them as heard (2:1)
    p = gate_to_nearest_hearing(np.zeros((G * G, 2)), free, np.array([5 * G + 2, 5 * G + 2]),
                                np.array([[2.0, 0.0], [0.0, 1.0]]), 1.0)
    np.testing.assert_allclose(p[5 * G + 3], [2 / 3, 1 / 3])
    assert (p[5 * G + 4] == 0).all()  # 2 cells away: beyond the gate
    with pytest.raises(ValueError, match="gate"):
        gate_to_nearest_hearing(p, free, cells, S.astype(float), -1.0)


# --------------------------------------------------------------------------- mapping and the benchmark


def test_spcomapgan_cell_naming_on_a_taught_home(home_dir, smoke_generator):
    gen, classes = smoke_generator
    home = read_taught_home(home_dir)
    occ = read_map(home.map_yaml)
    infer, scfg = smoke_cfg()
    scfg = dict(scfg, aliases=ALIASES, dictionary=True, place_as_read=True, snap_radius_m=2.0)
    scfg["method_overrides"]["spcomapgan"].update(naming="cell", name_rho=0.99, name_scale=3.0, name_prior=0.2,
                                                  name_metric="euclidean", name_pooling="max")  # over infer's
    idx = teach_index(len(home), "random:0.2", 0)
    smap = build_semantic_map(taught_session(home, idx), occ, gen, classes, "spcomapgan", infer, scfg, 0)
    assert smap.meta["hyperparameters"]["naming"] == "cell"
    assert "寝室" in smap.vocabulary and "ダイニング" in smap.vocabulary  # the dictionary's words are columns
    names = smap.place_names_at(home.xy)
    assert (names[idx] == np.asarray(home.names, dtype=object)[idx]).all()  # its teaching, given back
    specs = [TaughtSpec("map", "spcomapgan", "g", scfg)]
    rows = evaluate_home(home, occ, {"g": smoke_generator}, specs, infer, scfg, ["random:0.2", "first:0.5"], [0, 1],
                         progress=False)
    assert set(rows["method"]) == {"map", "nearest utterance", "nearest utterance (wall-aware)"}
    assert len(rows) == 3 * 3  # two random seeds and one first-half run, three rows each
    s = summarise_taught(rows).set_index(["teaching", "method"])
    assert s.loc[("random:0.2", "map"), "reproduced"] == 1.0
    assert s.loc[("random:0.2", "nearest utterance"), "reproduced"] == 1.0
    first = rows[rows["teaching"] == "first:0.5"].iloc[0]
    assert first["n_taught_place"] == 0 and first["n_untaught_place"] == first["n"] == 30  # two places never visited


def test_map_session_on_a_taught_home_folder(home_dir, checkpoint, tmp_path, capsys):  # noqa: F811
    aliases = tmp_path / "ja.yaml"
    aliases.write_text(yaml.safe_dump(ALIASES, allow_unicode=True), encoding="utf-8")
    out = tmp_path / "out"
    assert main(["map-session", str(home_dir), "--checkpoint", str(checkpoint), "--out", str(out), "--teach",
                 "random:0.2", "--seed", "1", "--aliases", str(aliases), *SMOKE]) == 0
    smap = SemanticMap.load(out)
    assert smap.meta["teach"] == "random:0.2" and smap.meta["utterances"]["total"] == 12
    assert smap.meta["session_format"] == "spcotmhp"
    assert "3LDK_09" in capsys.readouterr().out
    assert main(["map-session", str(home_dir), "--checkpoint", str(checkpoint), "--out", str(tmp_path / "x"),
                 "--teach", "half:0.5", *SMOKE]) == 2
    assert "--teach half:0.5" in capsys.readouterr().err


def test_the_shared_taught_homes_are_read():
    root = shared_dataset("spcotmhp_3ldk")
    for name in ("3LDK_01", "3LDK_02", "3LDK_03", "3LDK_04"):
        home = read_taught_home(root / name)
        assert len(home) == 150 and home.features.shape == (150, 1000)
        assert set(home.names) <= {"玄関", "リビング", "ダイニング", "キッチン", "風呂", "洗面所", "トイレ", "寝室",
                                   "物置き", "廊下"}
        occ = read_map(home.map_yaml)
        ok = answerable(occ, home.xy, 0.5)
        assert 0.6 < ok.mean() <= 1.0  # some whole places are misregistered in the source
        assert (occ.occupancy == FREE).any() and (occ.occupancy == OCCUPIED).any()


def test_home_factors_name_the_rooms_nobody_named():
    G, free, probs, labels = _grid_home()
    probs = probs.copy()
    probs[:, :, :6] = np.array([0.6, 0.4])[:, None, None]  # the left room is unsure: kitchen 0.6
    probs *= free
    vocab = ["キッチン", "ダイニング", "寝室"]
    words = [["キッチン", "ダイニング"], ["寝室"]]
    cells, S = np.array([1 * G + 1]), np.array([[1, 0, 0]])  # キッチン taught at (1, 1)
    args = (probs, labels, free, cells, S, vocab, words, 0.99, 2.0, 0.1, 1.0, "euclidean", "max")
    cols, plain = cell_name_posterior(*args)
    name = np.asarray(vocab)[cols]
    far = 8 * G + 3  # the left room, 7 cells from the teaching
    assert name[plain[far].argmax()] == "キッチン"
    _, same = cell_name_posterior(*args, share=0.0, exclusion=1.0, shared=[1])
    np.testing.assert_array_equal(same, plain)  # the factors off: the posterior, bit for bit
    # exclusion: one kitchen per home, so far from where キッチン was taught an unsure cell takes the
    # next name of its prior (within the gate the teaching's name, as ever)
    _, excl = cell_name_posterior(*args, exclusion=0.1, gate=2.0)
    assert name[excl[far].argmax()] == "寝室" and name[excl[1 * G + 2].argmax()] == "キッチン"
    assert excl[far, 0] < 0.25 * plain[far, 0]
    # a shared class's names are exempt: bedrooms share 寝室
    S2 = np.array([[0, 0, 1]])
    bed = (probs, labels, free, np.array([1 * G + 9]), S2, vocab, words, 0.5, 1.0, 0.1, 1.0, "euclidean", "max")
    _, exempt = cell_name_posterior(*bed, exclusion=0.1, shared=[1])
    _, excluded = cell_name_posterior(*bed, exclusion=0.1)
    np.testing.assert_allclose(exempt, cell_name_posterior(*bed)[1])  # exempt: as if no exclusion
    assert excluded[8 * G + 9, 2] < 0.6 * exempt[8 * G + 9, 2]
    # the home's class shares: with a flat prior (power 0) the larger class of the home wins
    big = probs.copy()
    big[0][free & (np.arange(G)[None, :] < 6)] = 0.5
    big[1][free & (np.arange(G)[None, :] < 6)] = 0.5
    big[0][:, 6:], big[1][:, 6:] = 0.0, 1.0
    big *= free
    _, p = cell_name_posterior(big, labels, free, cells, S, vocab, words, 0.5, 1.0, 0.1, 0.0, "euclidean", "max",
                               share=1.0)
    assert name[p[far].argmax()] == "寝室"  # the bedroom class covers 3/4 of the home
    f = home_name_factor(big.reshape(2, -1)[:, free.reshape(-1)], name_columns(vocab, words)[1],
                         np.array([True, False, False]), 1.0, 0.3)
    assert f.shape == (3,) and f[0] < f[1] < f[2]  # キッチン heard and excluded; ダイニング half its class's weight
    pi = big.reshape(2, -1)[:, free.reshape(-1)].mean(axis=1)  # the home's class shares
    np.testing.assert_allclose(np.exp(f), [pi[0] * 2 / 3 * 0.3, pi[0] / 3, pi[1]])
    for bad in ({"share": -1.0}, {"exclusion": 0.0}, {"exclusion": 1.5}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            cell_name_posterior(*args, **bad)


def test_the_naming_gate_at_positions_answers_from_the_position_not_its_cell(home_dir, smoke_generator, tmp_path):
    gen, classes = smoke_generator
    home = read_taught_home(home_dir)
    occ = read_map(home.map_yaml)
    infer, scfg = smoke_cfg()
    scfg = dict(scfg, aliases=ALIASES, dictionary=True, place_as_read=True, snap_radius_m=2.0, name_gate_m=0.5)
    scfg["method_overrides"]["spcomapgan"].update(naming="cell", name_rho=0.99, name_scale=3.0, name_prior=0.2,
                                                  name_metric="euclidean", name_pooling="max", name_share=1.0,
                                                  name_exclusion=0.3, name_shared_classes=["bedroom"])
    idx = teach_index(len(home), "random:0.2", 0)
    smap = build_semantic_map(taught_session(home, idx), occ, gen, classes, "spcomapgan", infer, scfg, 0)
    assert smap.name_gate_m == 0.5 and len(smap.hearing_xy) == len(idx)
    assert smap.meta["hyperparameters"]["name_gate"] == pytest.approx(0.5 / smap.frame.cell_m)  # metres -> cells
    truth = np.asarray(home.names, dtype=object)
    near = home.xy[idx] + np.array([0.3, 0.0])  # 0.3 m from a teaching: its name, whatever the cell says
    inside, _ = smap.gated_shares(near)
    nearest = np.argmin(((near[:, None] - smap.hearing_xy[None]) ** 2).sum(axis=2), axis=1)
    assert inside.all()
    names = smap.place_names_at(near)
    assert (names == truth[idx][nearest]).all()
    p = smap.word_probs_at(near)
    cols = smap.name_columns
    assert (np.asarray(smap.vocabulary, dtype=object)[cols][p[:, cols].argmax(axis=1)] == names).all()
    np.testing.assert_allclose(p.sum(axis=1), smap.word_probs[smap.cells_at(near)[0]].sum(axis=1), rtol=1e-5)
    far = np.array([[x, y] for x, y in home.xy if np.hypot(*(home.xy[idx] - (x, y)).T).min() > 0.5])
    np.testing.assert_array_equal(smap.place_names_at(far), smap.cell_names[smap.cells_at(far)[0]])  # beyond: the cell
    # saved and loaded, the gate answers the same
    write_outputs(tmp_path / "out", smap, "taught")
    back = SemanticMap.load(tmp_path / "out")
    np.testing.assert_array_equal(back.place_names_at(near), names)
    np.testing.assert_allclose(back.word_probs_at(near), p, rtol=1e-6)
    # another naming, and another method, gate at the positions too (session.name_gate_m), not at the cells
    scfg["method_overrides"]["spcomapgan"]["naming"] = "region"
    for method in ("spcomapgan", "spcoa"):
        plain = build_semantic_map(taught_session(home, idx), occ, gen, classes, method, infer, scfg, 0)
        assert plain.name_gate_m == 0.5 and len(plain.hearing_xy) == len(idx)
        assert np.allclose(plain.name_gates_m, 0.5)
        np.testing.assert_array_equal(plain.place_names_at(near), truth[idx][nearest])
        np.testing.assert_array_equal(plain.place_names_at(far), plain.cell_names[plain.cells_at(far)[0]])
    off = build_semantic_map(taught_session(home, idx), occ, gen, classes, "spcomapgan", infer,
                             dict(scfg, name_gate_m=None), 0)
    assert off.name_gate_m == 0 and len(off.hearing_xy) == 0


def test_map_session_taught_home_flag_maps_a_csv_session_as_a_taught_home_folder(home_dir, checkpoint, tmp_path,  # noqa: F811
                                                                                 capsys):
    from spcomapgan.sessions.session import write_csv_session

    aliases = tmp_path / "ja.yaml"
    aliases.write_text(yaml.safe_dump(ALIASES, allow_unicode=True), encoding="utf-8")
    home = read_taught_home(home_dir)
    write_csv_session(tmp_path / "csv", taught_session(home, teach_index(len(home), "random:0.2", 1)))
    common = ["--checkpoint", str(checkpoint), "--seed", "1", "--aliases", str(aliases), *SMOKE]
    assert main(["map-session", str(home_dir), "--teach", "random:0.2", "--out", str(tmp_path / "folder"), *common]) == 0
    csv_args = ["map-session", str(tmp_path / "csv"), "--map", str(home.map_yaml), *common]
    assert main([*csv_args, "--taught-home", "--out", str(tmp_path / "flag")]) == 0
    assert main([*csv_args, "--out", str(tmp_path / "auto")]) == 0  # every utterance a room name: a teaching
    assert "taught settings (a teaching: 100% of the utterances" in capsys.readouterr().out
    assert main([*csv_args, "--profile", "session", "--out", str(tmp_path / "plain")]) == 0
    folder, flag, auto, plain = (SemanticMap.load(tmp_path / d) for d in ("folder", "flag", "auto", "plain"))
    assert flag.meta["hyperparameters"] == folder.meta["hyperparameters"] == auto.meta["hyperparameters"]
    assert flag.meta["hyperparameters"]["naming"] == "cell" and plain.meta["hyperparameters"]["naming"] != "cell"
    assert folder.meta["profile"]["why"] == "a taught-home folder"
    assert plain.meta["profile"] == {"profile": "session", "why": "session.profile session"}
    for other in (flag, auto):
        np.testing.assert_array_equal(other.place_names_at(home.xy), folder.place_names_at(home.xy))
        np.testing.assert_array_equal(other.cell_names, folder.cell_names)
    assert main([*csv_args, "--taught-home", "--profile", "session", "--out", str(tmp_path / "both")]) == 2
    assert "--taught-home is --profile taught" in capsys.readouterr().err
    assert flag.name_gate_m == 2.0 and len(flag.hearing_xy) == 12  # the gate at the positions asked
    # query --positions answers a position next to a teaching with the name taught there
    taught_at = teach_index(len(home), "random:0.2", 1)[:3]
    near = home.xy[taught_at] + np.array([0.25, 0.0])
    (tmp_path / "q.csv").write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in near), encoding="utf-8")
    capsys.readouterr()
    assert main(["query", str(tmp_path / "flag"), "--positions", str(tmp_path / "q.csv"), "--top", "1"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()[1:]
    said = [line.split(",")[2] for line in lines]
    assert said == [str(home.names[i]) for i in taught_at]
    # ... and says so: heard there, a quarter of a metre from the teaching (or nearer, to another one)
    assert [line.split(",")[3] for line in lines] == ["heard"] * 3
    assert all(0 <= float(line.split(",")[4]) <= 0.25 + 1e-3 for line in lines)
    # the wall-aware gate of docs/robots.md: the cells' own, no gate at positions
    assert main([*csv_args, "--taught-home", "--out", str(tmp_path / "geo"), "-o",
                 "+session.taught_homes.method_overrides.spcomapgan.name_gate_metric=geodesic"]) == 0
    geo = SemanticMap.load(tmp_path / "geo")
    assert geo.meta["hyperparameters"]["name_gate_metric"] == "geodesic" and geo.name_gate_m == 0


def test_taught_grid_homes_on_procedural_plans_and_the_geodesic_gate(smoke_generator):
    from spcomapgan.observe.features import PlaceModelFeatures
    from spcomapgan.sessions.taught_validation import evaluate_taught_grid, taught_grid_home

    gen, classes = smoke_generator
    G = 32
    occ = np.full((G, G), OCCUPIED, np.int8)
    occ[2:30, 2:30] = FREE
    occ[2:30, 15] = OCCUPIED  # a wall with a door at rows 26-28
    occ[26:29, 15] = FREE
    rooms = np.zeros((G, G), int)
    rooms[2:30, 2:15], rooms[2:30, 16:30] = 1, 2
    k_kitchen, k_bed = classes.index("kitchen"), classes.index("bedroom")
    labels = np.where(rooms == 1, k_kitchen, np.where(rooms == 2, k_bed, -1))
    words = [[c.split("_")[0]] for c in classes]
    rng = np.random.default_rng(0)
    home = taught_grid_home("p0", occ, labels, rooms, 0.2, words, PlaceModelFeatures(classes), rng)
    assert len(home) == 30 and set(home.names) == {"kitchen", "bedroom"} and home.features.shape[0] == 30
    assert (home.places[:15] == 1).all() and (home.places[15:] == 2).all()  # rooms in order: first:0.5 = room 1
    assert taught_grid_home("none", occ, labels, np.zeros_like(rooms), 0.2, words, PlaceModelFeatures(classes),
                            rng) is None
    infer, scfg = smoke_cfg()
    section = {**infer["spcomapgan"], **scfg["method_overrides"]["spcomapgan"], "naming": "cell", "name_rho": 0.99,
               "name_scale": 3.0, "name_prior": 0.5, "name_metric": "euclidean", "name_pooling": "max"}
    rows = evaluate_taught_grid([home], {"map": section}, "spcomapgan", gen, classes, words,
                                ["random:0.2", "first:0.5"], [0], gate_m=1.0, progress=False)
    assert set(rows["method"]) == {"map", "nearest utterance"} and len(rows) == 4
    s = summarise_taught(rows).set_index(["teaching", "method"])
    assert s.loc[("random:0.2", "map"), "reproduced"] == 1.0  # within the gate: its teaching
    first = rows[(rows.teaching == "first:0.5") & (rows.method == "nearest utterance")].iloc[0]
    assert first["n_untaught_place"] == 15 and first["correct_untaught_place"] == 0  # NN can say only kitchen
    # the geodesic gate does not cross the wall: a kitchen teaching next to the wall names its side only
    free = occ == FREE
    p = gate_to_nearest_hearing(np.zeros((G * G, 2)), free, np.array([10 * G + 14]), np.array([[1.0, 0.0]]), 3.0,
                                "geodesic")
    assert p[10 * G + 12, 0] == 1.0 and p[10 * G + 16, 0] == 0.0  # 2 steps on its side; across the wall: far
    p = gate_to_nearest_hearing(np.zeros((G * G, 2)), free, np.array([10 * G + 14]), np.array([[1.0, 0.0]]), 3.0)
    assert p[10 * G + 16, 0] == 1.0  # the straight-line gate does cross it
    with pytest.raises(ValueError, match="metric"):
        gate_to_nearest_hearing(p, free, np.array([0]), np.array([[1.0, 0.0]]), 1.0, "manhattan")


def test_gate_in_metres_becomes_cells_for_the_methods_that_have_one():
    from spcomapgan.sessions.mapping import gate_in_cells

    infer = {"spcomapgan": {"naming": "cell"}, "spcoa": {"n_concepts": 3}}
    out = gate_in_cells(infer, "spcomapgan", 2.0, 0.25)
    assert out["spcomapgan"] == {"naming": "cell", "name_gate": 8.0} and "name_gate" not in infer["spcomapgan"]
    assert gate_in_cells(infer, "spcoa", 2.0, 0.25) is infer  # no naming gate: unchanged
    assert gate_in_cells(infer, "spcomapgan", None, 0.25) is infer


def test_shared_classes_are_checked_against_the_generator_classes(smoke_generator):
    from spcomapgan.concepts.spcomapgan import SpCoMapGAN

    gen, classes = smoke_generator
    m = SpCoMapGAN(gen, class_names=classes, naming="cell", name_shared_classes=["bedroom"])
    assert m._shared == [classes.index("bedroom")]
    for bad, match in ((["garage"], "unknown class 'garage'"), ("bedroom", "expected a list of class names")):
        with pytest.raises(ValueError, match=f"name_shared_classes: {match}"):
            SpCoMapGAN(gen, class_names=classes, naming="cell", name_shared_classes=bad)
    with pytest.raises(ValueError, match="name_gate_metric"):
        SpCoMapGAN(gen, class_names=classes, name_gate_metric="manhattan")
    with pytest.raises(ValueError, match="name_exclusion"):
        SpCoMapGAN(gen, class_names=classes, name_exclusion=0.0)


def test_the_profile_maps_a_teaching_with_the_taught_settings_and_a_tour_with_the_session_ones(home_dir):
    from spcomapgan.sessions.mapping import class_place_words

    words = class_place_words(["kitchen", "bedroom", "living_room"], {"kitchen": ["キッチン", "ダイニング"]})
    teaching = ["キッチン ", "bedroom", "Living", "ダイニング", "キッチン", "bedroom", "living", "bedroom", "キッチン",
                "これは何"]  # 9 of 10 are one place name each
    session = taught_session(read_taught_home(home_dir), np.arange(10))  # an image and a word at each position
    assert session_profile(session, words) == ("taught", "a taught-home folder")
    session.fmt = "csv"  # the same teaching in another format

    def profile(utterances, chosen="auto", share=0.9):
        session.utterances = list(utterances)
        return session_profile(session, words, chosen, share)

    assert teaching_shares(session, words) == (1.0, 1.0)  # its own name, キッチン, at every position
    chosen, why = profile(teaching)
    assert chosen == "taught" and why.startswith("a teaching: 90% of the utterances are one place name, ")
    assert why.endswith("of the images were taken where one was said (>= 90%)")
    assert profile([*teaching[:9], " "])[1].startswith("a teaching: 100% of the utterances")  # " " is no utterance
    assert profile(teaching, share=1.0)[0] == "session"
    tour = ["kitchen", "chair", "bedroom", "bed", "wall", "living", "tv", "bedroom", "living", "sofa"]
    chosen, why = profile(tour)  # kitchen is キッチン here; some positions lie within 0.1 m of another
    assert chosen == "session" and why.startswith("40% of the utterances are one place name, ")
    assert why.endswith("of the images were taken where one was said (a teaching needs >= 90% of both)")
    assert profile(tour, "taught") == ("taught", "session.profile taught")
    assert profile([""] * 10)[0] == "session"
    # place names only, but said now and then along a tour that takes an image at every step
    session.image_xy = np.vstack([session.image_xy, session.image_xy + 50.0])
    session.features = np.vstack([session.features, session.features])
    session.utterances = teaching
    named, spoken_at = teaching_shares(session, [["キッチン"], ["bedroom"], ["living"], ["ダイニング"], ["これは何"]])
    assert named == 1.0 and spoken_at == 0.5
    assert profile(teaching)[0] == "session"
    with pytest.raises(ValueError, match="session.profile: expected one of auto, session, taught"):
        profile(tour, "always")
    with pytest.raises(ValueError, match="session.teaching_share"):
        profile(tour, share=0.0)


def test_the_cli_profile_choices_are_the_profiles():
    from spcomapgan.cli import build_parser
    from spcomapgan.sessions.taught_homes import PROFILES

    action = next(a for a in build_parser()._subparsers._group_actions[0].choices["map-session"]._actions
                  if a.dest == "profile")
    assert tuple(action.choices) == PROFILES


def test_the_ros2_node_takes_the_taught_settings_only_when_told():
    import argparse

    from spcomapgan.cli import _taught_home_config
    from spcomapgan.pipeline.compose import compose
    from spcomapgan.sessions.taught_homes import taught_settings

    cfg = dict(compose(CONF)["session"])
    assert cfg["profile"] == "auto"
    live = argparse.Namespace(taught_home=False)
    assert _taught_home_config(live, cfg) == cfg  # auto: nothing said yet at the start
    assert _taught_home_config(live, {**cfg, "profile": "taught"})["name_gate_m"] == 2.0
    assert _taught_home_config(argparse.Namespace(taught_home=True), cfg) == taught_settings(cfg)


def test_a_finer_grid_runs_the_same_generator_on_more_cells(home_dir, smoke_generator, checkpoint, tmp_path,  # noqa: F811
                                                            capsys):
    from spcomapgan.sessions.mapping import generator_at

    gen, classes = smoke_generator
    step = 2 ** gen.module.depth
    finer = generator_at(gen, 64)
    assert generator_at(gen, gen.grid_size) is gen
    assert finer.grid_size == finer.module.grid_size == 64 and gen.grid_size == gen.module.grid_size == 32
    assert finer.module.downs is gen.module.downs  # the same weights
    x = np.zeros((1, len(classes) + 3, 64, 64), np.float32)
    x[0, len(classes) + 2] = 1.0
    assert finer(x).shape == (1, len(classes), 64, 64)
    with pytest.raises(ValueError, match=f"its side must be a multiple of {step}"):
        generator_at(gen, 64 + step // 2)
    with pytest.raises(ValueError, match="completes 32x32 grids only"):
        generator_at(type("Fixed", (), {"grid_size": 32, "__call__": lambda self, c: c})(), 64)
    # map-session on a taught home at the checkpoint's grid and at twice it (numpy generator)
    aliases = tmp_path / "ja.yaml"
    aliases.write_text(yaml.safe_dump(ALIASES, allow_unicode=True), encoding="utf-8")
    common = [str(home_dir), "--checkpoint", str(checkpoint), "--teach", "random:0.3", "--aliases", str(aliases),
              *SMOKE]
    assert main(["map-session", *common, "--out", str(tmp_path / "own"), "-o",
                 "session.taught_homes.session.grid_scale=1"]) == 0
    assert main(["map-session", *common, "--out", str(tmp_path / "fine"), "-o",
                 "session.taught_homes.session.grid_scale=2"]) == 0
    own, fine = SemanticMap.load(tmp_path / "own"), SemanticMap.load(tmp_path / "fine")
    assert own.meta["grid"]["grid_size"] == 32 and fine.meta["grid"]["grid_size"] == 64
    assert fine.meta["grid"]["cell_m"] == pytest.approx(own.meta["grid"]["cell_m"] / 2, rel=0.1)
    home = read_taught_home(home_dir)
    taught = teach_index(len(home), "random:0.3", 0)
    np.testing.assert_array_equal(fine.place_names_at(home.xy[taught]), np.asarray(home.names)[taught])
    capsys.readouterr()
    assert main(["map-session", *common, "--out", str(tmp_path / "bad"), "-o",
                 f"session.taught_homes.session.grid_scale={(64 + step // 2) / 32}"]) == 2
    assert "session.grid_scale 2.25: 72x72 cells: the generator halves the grid" in capsys.readouterr().err
    assert main(["map-session", *common, "--out", str(tmp_path / "bad"), "-o",
                 "session.taught_homes.session.grid_scale=1.01"]) == 2
    assert "session.grid_scale: expected a number > 0 that makes" in capsys.readouterr().err
    assert main(["map-session", *common, "--out", str(tmp_path / "bad"), "-o",
                 "session.taught_homes.session.clear_obstacles_m2=-1"]) == 2
    # refused when composed, the taught key named in full
    assert "session.taught_homes.session.clear_obstacles_m2: must be >= 0, got -1" in capsys.readouterr().err


def test_the_prior_baseline_answers_the_nearest_teaching_near_it_and_the_largest_class_beyond(home_dir, tmp_path):
    from spcomapgan.sessions.taught_eval import PriorBaseline

    prior = PriorBaseline(2.0, "寝室")
    taught_xy, names = np.array([[0.0, 0.0], [5.0, 0.0]]), np.array(["キッチン", "トイレ"], dtype=object)
    got = prior.answer(taught_xy, names, np.array([[0.5, 0.0], [1.99, 0.0], [2.5, 0.0], [4.0, 0.0], [5.0, 0.0]]))
    assert list(got) == ["キッチン", "キッチン", "寝室", "トイレ", "トイレ"]
    assert prior.label == "nearest taught position within 2 m, else 寝室 (largest training class)"
    home = read_taught_home(home_dir)
    rows = evaluate_home(home, read_map(home.map_yaml), {}, [], {}, {}, ["random:0.2", "first:0.5"], [0],
                         progress=False, prior=prior)
    row = rows[rows["method"] == prior.label].set_index("teaching")
    assert row["dictionary"].all() and (row["reproduced"] == row["n_taught"]).all()
    assert row.loc["first:0.5", "correct_untaught_place"] == 0  # no bedroom among the never-visited places
    # the benchmark picks the largest class of the train split and the taught settings' gate
    prior_baseline = taught_benchmark().prior_baseline
    stats = tmp_path / "stats.json"
    stats.write_text(json.dumps({"splits": {"train": {"class_cell_fraction": {"kitchen": 0.2, "bedroom": 0.5}}}}))
    assert prior_baseline(stats, ["kitchen", "bedroom"], {"aliases": ALIASES, "taught_homes": {
        "session": {"name_gate_m": 1.5}}}) == PriorBaseline(1.5, "寝室")


def test_the_benchmark_gives_another_generator_the_main_rows_settings():
    specs = taught_benchmark().specs
    cfg = {"aliases": ALIASES, "taught_homes": {"session": {"name_gate_m": 1.5}}}
    rows = {r.label: r for r in specs(cfg, ["homes_r2v"])}
    main, other = rows["SpCoMapGAN (taught homes, dictionary)"], rows["SpCoMapGAN (taught homes, dictionary, homes_r2v generator)"]
    assert (other.checkpoint, main.checkpoint) == ("homes_r2v", "gen")
    assert other.session == main.session and other.dictionary and other.method == main.method
    assert len(rows) == len(specs(cfg)) + 1


def test_the_benchmark_table_shows_each_teaching_per_home_with_the_best_in_bold():
    markdown = taught_benchmark().markdown
    runs = pd.DataFrame([
        {"home": h, "teaching": t, "seed": 0, "method": m, "dictionary": m == "map", "seconds": 0.1,
         "n": 10, "correct": c, "n_taught_place": 10, "correct_taught_place": c, "n_untaught_place": 0,
         "correct_untaught_place": 0, "n_taught": 2, "reproduced": 2}
        for h, t, m, c in [("A", "random:0.1", "nearest", 6), ("A", "random:0.1", "map", 8),
                           ("B", "random:0.1", "nearest", 7), ("B", "random:0.1", "map", 5),
                           ("A", "first:0.5", "nearest", 1), ("A", "first:0.5", "map", 4)]])
    md = markdown(summarise_taught(runs), 2, [0], None, summarise_taught(runs, by=("home", "teaching", "method")))
    first, second = md.split("## Teaching `random:0.1`")[1].split("## Teaching `first:0.5`")
    assert "| method | A | B |" in first and "| nearest | 0.600 | **0.700** |" in first
    assert "| map | **0.800** | 0.500 |" in first
    assert "| method | A |" in second and "| map | **0.400** |" in second
    assert "Accuracy per home" not in markdown(summarise_taught(runs), 2, [0])
