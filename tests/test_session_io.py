"""Recorded robot sessions: the SpCoMapping reader, the own CSV format (read/write), bad input."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import shared_dataset

from spcomapgan.observe.session_files import SessionError, SessionWarning
from spcomapgan.sessions.session import (
    Origin,
    Session,
    read_csv_session,
    read_session,
    read_spcomapping,
    write_csv_session,
)

# documented counts of the published data set (data/README.md, "spcomapping_sigverse")
HOMES = {
    "room1dk5": {"images": [65, 67, 64], "words": [20, 19, 18],
                 "places": {"kitchen", "living", "bedroom", "entrance", "toilet", "washroom", "shower"}},
    # this home has no toilet utterance; it has a corridor and a closet instead
    "room1ldk4": {"images": [46, 51, 45], "words": [15, 16, 14],
                  "places": {"kitchen", "living", "bedroom", "entrance", "washroom", "shower", "corridor", "closet"}},
}


def _home(name: str) -> Path:
    root = shared_dataset("spcomapping_sigverse") / name
    if not root.is_dir():
        pytest.skip(f"home '{name}' not in the shared spcomapping_sigverse data set")
    return root


def assert_same(a: Session, b: Session) -> None:
    np.testing.assert_array_equal(a.image_xy, b.image_xy)
    np.testing.assert_array_equal(a.features, b.features)
    np.testing.assert_array_equal(a.image_trial, b.image_trial)
    np.testing.assert_array_equal(a.word_xy, b.word_xy)
    assert a.utterances == b.utterances
    np.testing.assert_array_equal(a.word_trial, b.word_trial)
    assert a.trials == b.trials


def raises(fn, *fragments: str) -> SessionError:
    """``fn()`` raises SessionError whose message contains every fragment."""
    with pytest.raises(SessionError) as info:
        fn()
    for f in fragments:
        assert f in str(info.value), (f, str(info.value))
    return info.value


# ---------------------------------------------------------------------------------------------
# real data


@pytest.mark.parametrize("home", sorted(HOMES))
def test_real_counts_words_positions_features(home):
    root, want = _home(home), HOMES[home]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the published files agree with each other
        s = read_session(root)
    assert s.fmt == "spcomapping" and s.trials == [0, 1, 2] and s.n_features == 205
    assert np.bincount(s.image_trial).tolist() == want["images"]
    assert np.bincount(s.word_trial).tolist() == want["words"]
    assert len(s.utterances) == sum(want["words"]) and want["places"] <= set(s.utterances)
    assert s.image_xy.shape == (sum(want["images"]), 2) and s.word_xy.shape == (sum(want["words"]), 2)
    assert np.isfinite(s.image_xy).all() and np.isfinite(s.word_xy).all()
    assert s.features.min() >= 0
    np.testing.assert_allclose(s.features.sum(axis=1), 1.0, atol=1e-5)
    assert s.where("image", 11) == f"{home}/Xtx.csv row 12"
    assert s.where("word", 0) == f"{home}/StXtx.csv row 1"


@pytest.mark.parametrize("home", sorted(HOMES))
def test_real_trial_selection(home):
    root, want = _home(home), HOMES[home]
    full = read_spcomapping(root)
    s = read_spcomapping(root, trials=[2, 0])
    assert s.trials == [0, 2]
    assert len(s.image_xy) == want["images"][0] + want["images"][2]
    assert len(s.utterances) == want["words"][0] + want["words"][2]
    # trial 2 rows keep their place in the concatenated files
    n0, n1 = want["images"][:2]
    assert s.where("image", n0) == f"{home}/Xtx.csv row {n0 + n1 + 1}"
    np.testing.assert_array_equal(s.image_xy[n0:], full.image_xy[n0 + n1:])
    one = full.select_trials([1])
    assert len(one.features) == want["images"][1] and one.trials == [1]
    raises(lambda: full.select_trials([0, 5]), "[5]", "available trials: [0, 1, 2]")


def test_real_round_trip_through_own_format(tmp_path):
    s = read_spcomapping(_home("room1dk5"))
    write_csv_session(tmp_path / "out", s)
    back = read_csv_session(tmp_path / "out")
    assert back.fmt == "csv" and read_session(tmp_path / "out").fmt == "csv"
    assert_same(s, back)
    # select after the round trip = select before
    assert_same(s.select_trials([1]), read_csv_session(tmp_path / "out", trials=[1]))


# ---------------------------------------------------------------------------------------------
# synthetic SpCoMapping folders

K = 4


def make_spco(root: Path, images=(3, 2), words=(2, 1), trial_files=True, trailing_comma=True) -> Path:
    """A small SpCoMapping-style folder: ``images[k]`` Ft rows and ``words[k]`` St words of trial k."""
    root.mkdir(parents=True, exist_ok=True)
    n, m = sum(images), sum(words)
    rng = np.random.default_rng(0)
    ft = rng.dirichlet(np.ones(K), size=n)
    end = "," if trailing_comma else ""
    (root / "Ft.csv").write_text("".join(",".join(f"{v:.18e}" for v in row) + end + "\n" for row in ft))
    xy = np.round(rng.uniform(-3, 3, size=(n, 2)), 6)
    (root / "Xtx.csv").write_text("".join(f"{v:.18e}\n" for v in xy[:, 0]))
    (root / "Xty.csv").write_text("".join(f"{v:.18e}\n" for v in xy[:, 1]))
    vocab = ["kitchen", "bedroom", "TV", "toilet", "living"]
    st = [vocab[j % len(vocab)] for j in range(m)]
    (root / "St.csv").write_text(",".join(st) + end)  # one line, no newline, as published
    (root / "StXtx.csv").write_text("".join(f"{v:.18e}\n" for v in xy[:m, 0]))
    (root / "StXty.csv").write_text("".join(f"{v:.18e}\n" for v in xy[:m, 1]))
    if trial_files:
        i0 = w0 = 0
        for k, (ni, nw) in enumerate(zip(images, words)):
            pose = np.c_[xy[i0:i0 + ni], np.zeros(ni), np.ones(ni)]
            (root / f"pose_{k}.csv").write_text("".join(",".join(f"{v:.12g}" for v in r) + "\n" for r in pose))
            (root / f"word_{k}.csv").write_text("".join(w + "\n" for w in st[w0:w0 + nw]))
            i0, w0 = i0 + ni, w0 + nw
    return root


def test_synthetic_spcomapping_trials_and_trailing_commas(tmp_path):
    for comma in (True, False):
        s = read_spcomapping(make_spco(tmp_path / f"c{comma}", trailing_comma=comma))
        assert s.features.shape == (5, K) and s.image_trial.tolist() == [0, 0, 0, 1, 1]
        assert s.utterances == ["kitchen", "bedroom", "TV"] and s.word_trial.tolist() == [0, 0, 1]
    s = read_session(make_spco(tmp_path / "flat", trial_files=False))
    assert s.trials == [0] and s.image_trial.tolist() == [0] * 5 and s.word_trial.tolist() == [0] * 3
    assert read_spcomapping(tmp_path / "cTrue", trials=1).utterances == ["TV"]


def test_spcomapping_trial_counts_must_add_up(tmp_path):
    root = make_spco(tmp_path / "s")
    (root / "pose_1.csv").write_text("0,0,0,1\n")  # 3 + 1 != 5
    raises(lambda: read_spcomapping(root), "s/Ft.csv", "5 rows", "pose_0.csv + pose_1.csv", "3 + 1 = 4")
    root = make_spco(tmp_path / "w")
    (root / "word_0.csv").write_text("kitchen\n")
    raises(lambda: read_spcomapping(root), "w/St.csv", "3 rows", "word_0.csv + word_1.csv", "1 + 1 = 2")
    root = make_spco(tmp_path / "p")
    for k in (0, 1):
        (root / f"word_{k}.csv").unlink()
    raises(lambda: read_spcomapping(root), "no word_<k>.csv")


def test_spcomapping_cross_checks_warn(tmp_path):
    root = make_spco(tmp_path / "s")
    (root / "word_0.csv").write_text("kitchen\nbathroom\n")
    with pytest.warns(SessionWarning, match=r"s/word_0.csv line 2: 'bathroom'.*St.csv word 2 .*'bedroom'"):
        read_spcomapping(root)
    root = make_spco(tmp_path / "p")
    (root / "pose_1.csv").write_text("0,0,0,1\n9,9,0,1\n")
    with pytest.warns(SessionWarning, match=r"p/pose_1.csv line 1: .*Xtx/Xty row 4"):
        read_spcomapping(root)


def _edit(path: Path, line: int, new: str) -> None:
    lines = path.read_text().splitlines()
    lines[line - 1] = new
    path.write_text("\n".join(lines) + "\n")


SPCO_BAD = {
    # case: (edit of a fresh folder, message fragments)
    "missing Ft": (lambda r: (r / "Ft.csv").unlink(), ["s/Ft.csv", "missing"]),
    "missing StXty": (lambda r: (r / "StXty.csv").unlink(), ["s/StXty.csv", "missing"]),
    "Ft short row": (lambda r: _edit(r / "Ft.csv", 3, "0.1,0.2,0.7,"), ["s/Ft.csv row 3", "3 values, expected 4"]),
    "Ft long row": (lambda r: _edit(r / "Ft.csv", 2, "0.1,0.2,0.3,0.2,0.2"), ["s/Ft.csv row 2", "5 values"]),
    "Ft blank row": (lambda r: _edit(r / "Ft.csv", 4, ""), ["s/Ft.csv row 4", "empty line"]),
    "Ft not a number": (lambda r: _edit(r / "Ft.csv", 2, "0.1,abc,0.3,0.6"),
                        ["s/Ft.csv row 2", "'value 2'", "not a number: 'abc'"]),
    "Ft nan": (lambda r: _edit(r / "Ft.csv", 5, "0.1,0.2,nan,0.7"), ["s/Ft.csv row 5", "'value 3'", "finite"]),
    "Ft negative": (lambda r: _edit(r / "Ft.csv", 1, "0.1,-0.2,0.3,0.8"), ["s/Ft.csv row 1", "'value 2'", "negative"]),
    "Xtx inf": (lambda r: _edit(r / "Xtx.csv", 4, "inf"), ["s/Xtx.csv row 4", "'x'", "finite"]),
    "Xty not a number": (lambda r: _edit(r / "Xty.csv", 2, "1.0.0"), ["s/Xty.csv row 2", "'y'", "not a number"]),
    "Xtx short": (lambda r: (r / "Xtx.csv").write_text("1\n2\n3\n4\n"), ["s/Xtx.csv row 5", "missing", "Ft.csv has 5"]),
    "Xty long": (lambda r: (r / "Xty.csv").write_text("1\n" * 6), ["s/Xty.csv row 6", "extra row", "Ft.csv has 5"]),
    "StXtx short": (lambda r: (r / "StXtx.csv").write_text("1\n2\n"), ["s/StXtx.csv row 3", "missing", "St.csv"]),
    "StXty nan": (lambda r: _edit(r / "StXty.csv", 3, "nan"), ["s/StXty.csv row 3", "'y'", "finite"]),
    "St empty word": (lambda r: (r / "St.csv").write_text("kitchen,,TV,"), ["s/St.csv row 1", "'word 2'", "empty word"]),
    "St two lines": (lambda r: (r / "St.csv").write_text("kitchen,\nbedroom,TV,"), ["s/St.csv row 2", "ONE line"]),
}


@pytest.mark.parametrize("case", sorted(SPCO_BAD))
def test_spcomapping_bad_input(tmp_path, case):
    edit, fragments = SPCO_BAD[case]
    root = make_spco(tmp_path / "s", trial_files=False)
    edit(root)
    raises(lambda: read_spcomapping(root), *fragments)


def test_spcomapping_empty_session(tmp_path):
    root = make_spco(tmp_path / "s", trial_files=False)
    for name in ("Ft.csv", "Xtx.csv", "Xty.csv", "St.csv", "StXtx.csv", "StXty.csv"):
        (root / name).write_text("")
    raises(lambda: read_spcomapping(root), "s/Ft.csv and St.csv row 1", "empty session")


# ---------------------------------------------------------------------------------------------
# own CSV format

OBS = '''x,y,words,trial
0.5,-1.25,kitchen,0
0.75,-1.0,"this is the kitchen, next to the ""big"" fridge",0
1.0,-0.5,,0

2.0,0.5,"a sentence
over two lines",1
2.5,0.25,,1
3.0,1.0,   ,1
'''
# one line per record (6); empty = no image
FEATS = "0.2,0.8,0\n0.1,0.1,0.8,\n\n\n0,0.5,0.5\n   \n"


def make_own(root: Path, obs: str = OBS, feats: str | np.ndarray | None = FEATS) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    (root / "observations.csv").write_text(obs)
    if isinstance(feats, str):
        (root / "features.csv").write_text(feats)
    elif feats is not None:
        np.save(root / "features.npy", feats)
    return root


def test_own_format_sentences_empty_words_empty_features_trials(tmp_path):
    s = read_session(make_own(tmp_path / "own"))
    assert s.fmt == "csv" and s.n_features == 3 and s.trials == [0, 1]
    # records 1, 2, 5 have features; 1, 2, 4 have words (record 3 and 6 have neither)
    np.testing.assert_array_equal(s.image_xy, [[0.5, -1.25], [0.75, -1.0], [2.5, 0.25]])
    np.testing.assert_array_equal(s.features, [[0.2, 0.8, 0], [0.1, 0.1, 0.8], [0, 0.5, 0.5]])
    assert s.image_trial.tolist() == [0, 0, 1]
    assert s.utterances == ["kitchen", 'this is the kitchen, next to the "big" fridge', "a sentence\nover two lines"]
    np.testing.assert_array_equal(s.word_xy, [[0.5, -1.25], [0.75, -1.0], [2.0, 0.5]])
    assert s.word_trial.tolist() == [0, 0, 1]
    # line numbers count the blank line and the quoted line break
    assert [s.where("image", i) for i in range(3)] == [f"own/observations.csv row {r}" for r in (2, 3, 8)]
    assert s.where("word", 2) == "own/observations.csv row 6"
    assert s.image_origin[2] == ("own/observations.csv", 8)
    assert read_csv_session(tmp_path / "own", trials=[1]).utterances == ["a sentence\nover two lines"]


def test_own_format_npy_no_trial_column_any_column_order(tmp_path):
    obs = "words,y,x,speed\nhello world,1,2,0.3\n,3,4,0.1\n"
    s = read_csv_session(make_own(tmp_path / "o", obs, np.array([[0.0, 0.0], [0.3, 0.7]])))
    assert s.trials == [0] and s.utterances == ["hello world"]
    np.testing.assert_array_equal(s.word_xy, [[2, 1]])
    np.testing.assert_array_equal(s.image_xy, [[4, 3]])


def test_write_is_deterministic_and_round_trips(tmp_path):
    s = read_csv_session(make_own(tmp_path / "own"))
    write_csv_session(tmp_path / "a", s)
    write_csv_session(tmp_path / "b", s)
    for name in ("observations.csv", "features.npy"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert_same(s, read_session(tmp_path / "a"))
    # exact floats survive the CSV text
    odd = Session(image_xy=[[0.1 + 0.2, 1 / 3]], features=[[np.pi, 0.0]], image_trial=[7], word_xy=np.zeros((0, 2)),
                  utterances=[], word_trial=[], image_origin=Origin("x", [1]), word_origin=Origin("x", []),
                  source="mem", fmt="csv")
    write_csv_session(tmp_path / "c", odd)
    assert_same(odd, read_csv_session(tmp_path / "c"))


def test_write_refuses_empty_session_and_foreign_features_csv(tmp_path):
    s = read_csv_session(make_own(tmp_path / "own"))
    empty = Session(np.zeros((0, 2)), np.zeros((0, 3)), [], np.zeros((0, 2)), [], [], Origin("f", []),
                    Origin("f", []), "mem", "csv")
    raises(lambda: write_csv_session(tmp_path / "e", empty), "empty session")
    raises(lambda: write_csv_session(tmp_path / "own", s), "own/features.csv", "exists")


OWN_BAD = {
    "missing observations": (lambda r: (r / "observations.csv").unlink(), ["o/observations.csv", "missing"]),
    "missing features": (lambda r: (r / "features.csv").unlink(), ["o/features.npy", "missing", "features.csv"]),
    "both features": (lambda r: np.save(r / "features.npy", np.zeros((6, 3))), ["features.npy and features.csv"]),
    "missing column": (lambda r: _edit(r / "observations.csv", 1, "x,y,trial"),
                       ["o/observations.csv row 1", "missing column(s) words"]),
    "no header": (lambda r: _edit(r / "observations.csv", 1, "0,1,kitchen,0"),
                  ["o/observations.csv row 1", "missing column(s) x, y, words"]),
    "non-integer trial": (lambda r: _edit(r / "observations.csv", 4, "1.0,-0.5,,1.5"),
                          ["o/observations.csv row 4", "'trial'", "'1.5'"]),
    "empty trial": (lambda r: _edit(r / "observations.csv", 2, "0.5,-1.25,kitchen,"),
                    ["o/observations.csv row 2", "'trial'", "integer"]),
    "x not a number": (lambda r: _edit(r / "observations.csv", 8, "three,1.0,,1"),
                       ["o/observations.csv row 8", "'x'", "'three'"]),
    "y nan": (lambda r: _edit(r / "observations.csv", 4, "1.0,nan,,0"), ["o/observations.csv row 4", "'y'", "finite"]),
    "unquoted comma": (lambda r: _edit(r / "observations.csv", 2, "0.5,-1.25,kitchen, sink,0"),
                       ["o/observations.csv row 2", "5 fields", "quote"]),
    "features.csv wrong count": (lambda r: (r / "features.csv").write_text(FEATS.replace("0,0.5,0.5", "0.5,0.5")),
                                 ["o/features.csv row 5", "2 values, expected 3"]),
    "features.csv inf": (lambda r: (r / "features.csv").write_text(FEATS.replace("0,0.5,0.5", "0,inf,0.5")),
                         ["o/features.csv row 5", "'value 2'", "finite"]),
    "features.csv negative": (lambda r: (r / "features.csv").write_text(FEATS.replace("0,0.5,0.5", "0,0.5,-0.5")),
                              ["o/features.csv row 5", "'value 3'", "negative"]),
    "features.csv not a number": (lambda r: (r / "features.csv").write_text(FEATS.replace("0.2,", "x,")),
                                  ["o/features.csv row 1", "'value 1'", "not a number"]),
    "features.csv too few lines": (lambda r: (r / "features.csv").write_text("0.2,0.8,0\n"),
                                   ["o/features.csv row 2", "missing", "has 1 rows", "has 6"]),
}


@pytest.mark.parametrize("case", sorted(OWN_BAD))
def test_own_format_bad_input(tmp_path, case):
    edit, fragments = OWN_BAD[case]
    root = make_own(tmp_path / "o")
    edit(root)
    raises(lambda: read_csv_session(root), *fragments)


@pytest.mark.parametrize("feats, fragments", [
    (np.zeros(6), ["o/features.npy", "must be 2-D"]),
    (np.zeros((5, 3)), ["o/features.npy row 6", "missing", "has 5 rows"]),
    (np.zeros((7, 3)), ["o/features.npy row 7", "extra row"]),
    (np.array([[0, 0, 1]] * 5 + [[0, -1, 1]], dtype=float), ["o/features.npy row 6", "'value 2'", "negative"]),
    (np.array([[0, 0, 1]] * 2 + [[np.nan, 0, 1]] + [[0, 0, 0]] * 3), ["o/features.npy row 3", "finite",
                                                                       "observations.csv row 4"]),
    (np.array([["a"]] * 6), ["o/features.npy", "dtype"]),
])
def test_own_format_bad_npy(tmp_path, feats, fragments):
    root = make_own(tmp_path / "o", feats=feats)
    raises(lambda: read_csv_session(root), *fragments)


def test_own_format_empty_session(tmp_path):
    root = make_own(tmp_path / "o", "x,y,words\n", "")
    raises(lambda: read_csv_session(root), "o/observations.csv row 2", "empty session")
    root = make_own(tmp_path / "n", "x,y,words\n1,2,\n", "\n")  # a row with neither image nor words
    raises(lambda: read_csv_session(root), "n/observations.csv", "empty session")


def test_read_session_detects_format_or_lists_what_it_looked_for(tmp_path):
    assert read_session(make_spco(tmp_path / "spco")).fmt == "spcomapping"
    assert read_session(make_own(tmp_path / "own")).fmt == "csv"
    (tmp_path / "none").mkdir()
    raises(lambda: read_session(tmp_path / "none"), "none", "observations.csv", "Ft.csv")
    raises(lambda: read_session(tmp_path / "absent"), "absent", "not found")


def test_session_checks_shapes_and_where_kind():
    with pytest.raises(ValueError, match="features has 2 rows, expected 1"):
        Session([[0, 0]], np.ones((2, 3)), [0], np.zeros((0, 2)), [], [], Origin("f", [1]), Origin("f", []),
                "mem", "csv")
    s = Session([[0, 0]], np.ones((1, 3)), [0], [[1, 1]], ["hi"], [3], Origin("f", [2]), Origin("g", [5]), "mem", "csv")
    assert s.trials == [0, 3] and s.where("word", 0) == "g row 5"
    with pytest.raises(ValueError, match=r"image_xy must have shape \(n, 2\)"):
        Session(np.zeros((3, 3)), np.ones((3, 1)), [0] * 3, [], [], [], Origin("f", [1, 2, 3]), Origin("f", []),
                "mem", "csv")
    with pytest.raises(ValueError, match="kind"):
        s.where("sound", 0)
