"""``spcomapgan map-session`` and ``spcomapgan query`` through :func:`spcomapgan.cli.main` (in-process)
and once through the installed console script.

The real-data tests map the SIGVerse home room1dk5 (skipped without the data set); the
bad-input, alias and console-script tests use the synthetic two-room home of
``test_session_mapping.py`` written to disk (a ROS map_server pair and a session in the own
CSV format). Every run uses the smoke checkpoint and ``-o experiment=smoke``.
"""

from __future__ import annotations

import csv
import io
import json
import shutil
import subprocess
import types

import numpy as np
import pytest
from conftest import ROOT, shared_dataset
from test_session_mapping import (
    CLASSES,
    smoke_cfg,
    smoke_checkpoint_path,
    two_room_map,
    two_room_session,
)

from spcomapgan.cli import main
from spcomapgan.concepts.registry import SAMPLERS
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.commands import map_session as map_session_command
from spcomapgan.sessions import mapping
from spcomapgan.sessions.files import file_sha256
from spcomapgan.ros.mapserver import (
    occupancy_image,
    read_map,
    read_map_values,
    write_map,
)
from spcomapgan.sessions.query import ask_positions
from spcomapgan.sessions.semantic_map import NPZ_NAME, SemanticMap
from spcomapgan.sessions.session import read_session, write_csv_session

CONF = str(ROOT / "conf")
SMOKE = ["--conf", CONF, "-o", "experiment=smoke", "-q"]
OUTPUT_FILES = ("semantic_map.png", "semantic_map.npz", "regions.md", "regions.csv", "uncertainty.png",
                "semantic_map.yaml", "session.json")

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


@pytest.fixture(scope="session")
def checkpoint(tmp_path_factory):
    return smoke_checkpoint_path(tmp_path_factory)


def map_session(session_dir, map_yaml, ckpt, out, *extra) -> int:
    return main(["map-session", str(session_dir), "--map", str(map_yaml), "--checkpoint", str(ckpt),
                 "--out", str(out), *SMOKE, *map(str, extra)])


def npz_arrays(path):
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("spcomapgan ")]
    assert len(lines) == 1, err
    return lines[0]


# =========================================================================== real home, every method


@pytest.fixture(scope="module")
def sigverse():
    root = shared_dataset("spcomapping_sigverse")
    return root / "room1dk5", root / "map" / "room1dk5.yaml"


@pytest.fixture(scope="module")
def outputs(sigverse, checkpoint, tmp_path_factory):
    """map-session of room1dk5 with each method (seed 0) -> {method: OUT_DIR}."""
    session_dir, map_yaml = sigverse
    base = tmp_path_factory.mktemp("room1dk5")
    out = {}
    for method in SAMPLERS:
        out[method] = base / method
        assert map_session(session_dir, map_yaml, checkpoint, out[method], "--method", method) == 0
    return out


@pytest.mark.parametrize("method", list(SAMPLERS))
def test_map_session_outputs(outputs, sigverse, checkpoint, method):
    import cv2

    session_dir, map_yaml = sigverse
    out = outputs[method]
    for name in OUTPUT_FILES:
        assert (out / name).is_file(), name
    for png in ("semantic_map.png", "uncertainty.png"):
        img = cv2.imread(str(out / png))
        assert img is not None and img.ndim == 3 and min(img.shape[:2]) > 100

    occ_map = read_map(map_yaml)
    a = npz_arrays(out / NPZ_NAME)
    labels = a["labels"]
    assert labels.shape == occ_map.shape
    assert np.array_equal(a["occupancy"], occ_map.occupancy)
    assert (occ_map.occupancy[labels >= 0] == FREE).all()  # labels only on free pixels of the map
    assert labels.max() < len(CLASSES) and labels.min() >= -1 and (labels >= 0).sum() > 1000
    assert a["class_names"].tolist() == CLASSES

    # the npz round-trips
    smap = SemanticMap.load(out)
    assert np.array_equal(smap.labels, labels) and np.array_equal(smap.source, a["source"])
    assert np.array_equal(smap.to_arrays()["region"], a["region"])
    for k, v in smap.to_arrays().items():
        if k != "entropy":
            assert np.array_equal(v, a[k]), k
    assert np.array_equal(np.isnan(smap.entropy), np.isnan(a["entropy"]))
    rr, cc = np.nonzero(labels >= 0)
    pick = np.linspace(0, rr.size - 1, 25).astype(int)
    xy = occ_map.pixel_to_world(rr[pick], cc[pick])
    top = min(5, len(smap.vocabulary))
    again = SemanticMap.load(out)
    assert again.words_at(xy, top) == smap.words_at(xy, top)
    # the pixel's words, but within session.name_gate_m of a place name said there (that name's share)
    pixel = a["word_probs"][a["source"][rr[pick], cc[pick]]]
    gated, _ = smap.gated_shares(xy)
    assert smap.name_gate_m == 0.6 and gated.sum() < len(xy)
    assert np.array_equal(smap.word_probs_at(xy)[~gated], pixel[~gated])
    np.testing.assert_allclose(smap.word_probs_at(xy).sum(axis=1), pixel.sum(axis=1), rtol=1e-5)

    # the ROS map_server semantic layer
    values, doc = read_map_values(out / "semantic_map.yaml")
    assert (out / doc["image"]).is_file() and doc["mode"] == "raw"
    assert doc["resolution"] == occ_map.resolution and tuple(doc["origin"]) == occ_map.origin
    assert {int(k): v for k, v in doc["semantic_classes"].items()} == dict(enumerate(CLASSES))
    assert np.array_equal(values[labels >= 0], labels[labels >= 0])
    assert (values[occ_map.occupancy == OCCUPIED] == 100).all()
    assert (values[(labels < 0) & (occ_map.occupancy != OCCUPIED)] == 255).all()
    # ... read as an occupancy grid it is free where labelled, occupied at walls, unknown elsewhere
    layer = read_map(out / "semantic_map.yaml").occupancy
    assert np.array_equal(layer == FREE, labels >= 0)
    assert np.array_equal(layer == OCCUPIED, occ_map.occupancy == OCCUPIED)

    # regions.csv / regions.md
    with open(out / "regions.csv", newline="") as f:
        rows = list(csv.reader(f))
    k = min(5, len(smap.vocabulary))
    assert rows[0] == ["region", "class", "place_name", "area_m2", "centroid_x", "centroid_y"] + sum(
        ([f"word_{i}", f"p_{i}"] for i in range(1, k + 1)), [])
    assert all(float(r[3]) >= 0.25 for r in rows[1:])
    md = (out / "regions.md").read_text()
    assert md.startswith("# Regions: room1dk5") and method in md

    # session.json: what was run
    meta = json.loads((out / "session.json").read_text())
    s = read_session(session_dir)
    assert meta["method"] == method and meta["seed"] == 0 and meta["trials"] == [0, 1, 2]
    assert meta["images"]["total"] == len(s.image_xy) and meta["utterances"]["total"] == len(s.word_xy)
    assert meta["vocabulary_size"] == len(smap.vocabulary)
    assert meta["checkpoint"]["sha256"] == file_sha256(checkpoint)
    infer, scfg = smoke_cfg()  # -o experiment=smoke composed, the session's settings merged over it
    assert meta["hyperparameters"] == {**infer[method], **dict(scfg["method_overrides"].get(method, {}))}
    if method in ("spcomapgan", "spcomapgan_mrf"):
        assert meta["hyperparameters"]["burn_in"] == 10 and meta["hyperparameters"]["n_cycles"] == 2
    assert meta["grid"]["grid_size"] == 32


def test_map_session_trials_subset(sigverse, checkpoint, tmp_path):
    session_dir, map_yaml = sigverse
    assert map_session(session_dir, map_yaml, checkpoint, tmp_path, "--method", "spcoa", "--trials", "0", "1") == 0
    meta = json.loads((tmp_path / "session.json").read_text())
    sub = read_session(session_dir, [0, 1])
    full = read_session(session_dir)
    assert meta["trials"] == [0, 1]
    assert meta["images"]["total"] == len(sub.image_xy) < len(full.image_xy)
    assert meta["utterances"]["total"] == len(sub.word_xy) < len(full.word_xy)
    # the vocabulary is that of those trials' utterances
    smap = SemanticMap.load(tmp_path)
    words = {w.lower() for w in sub.utterances}
    assert set(smap.vocabulary) <= words


def test_map_session_unknown_trial_is_a_user_error(sigverse, checkpoint, tmp_path, capsys):
    session_dir, map_yaml = sigverse
    assert map_session(session_dir, map_yaml, checkpoint, tmp_path, "--trials", "7") == 2
    line = one_error_line(capsys.readouterr().err)
    assert "[7]" in line and "available trials: [0, 1, 2]" in line
    assert not (tmp_path / NPZ_NAME).exists()


# --------------------------------------------------------------------------- determinism


class _FakeClock:
    """``time`` stand-in for session_mapping whose perf_counter advances ``step`` s per call."""

    def __init__(self, step):
        self.t, self.step = 0.0, step

    def perf_counter(self):
        self.t += self.step
        return self.t


@pytest.mark.parametrize("method", ["spcomapgan", "spcomapping"])
def test_map_session_same_seed_same_map(sigverse, checkpoint, tmp_path, outputs, method):
    session_dir, map_yaml = sigverse
    assert map_session(session_dir, map_yaml, checkpoint, tmp_path / "again", "--method", method) == 0
    a, b = npz_arrays(outputs[method] / NPZ_NAME), npz_arrays(tmp_path / "again" / NPZ_NAME)
    assert a.keys() == b.keys()
    for k in a:
        if k != "meta":
            assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f"), k
    ma, mb = json.loads(str(a["meta"])), json.loads(str(b["meta"]))
    assert "fit_seconds" not in ma  # timings live in session.json only
    assert ma == mb
    for name in ("semantic_map.png", "uncertainty.png", "regions.csv", "regions.md", "semantic_map.yaml",
                 "semantic_map_layer.png", "semantic_map.html", "semantic_regions.yaml"):
        assert (outputs[method] / name).read_bytes() == (tmp_path / "again" / name).read_bytes(), name


def test_map_session_same_seed_identical_npz_bytes(sigverse, checkpoint, tmp_path, monkeypatch):
    session_dir, map_yaml = sigverse
    # the fit taking 0.5 s once and 1.5 s the next time must not change the map file
    for name, step in (("a", 0.5), ("b", 1.5)):
        clock = types.SimpleNamespace(perf_counter=_FakeClock(step).perf_counter)
        for module in (mapping, map_session_command):
            monkeypatch.setattr(module, "time", clock)
        assert map_session(session_dir, map_yaml, checkpoint, tmp_path / name, "--method", "spcoa") == 0
    assert (tmp_path / "a" / NPZ_NAME).read_bytes() == (tmp_path / "b" / NPZ_NAME).read_bytes()


def test_map_session_other_seed(sigverse, checkpoint, tmp_path, outputs):
    session_dir, map_yaml = sigverse
    assert map_session(session_dir, map_yaml, checkpoint, tmp_path, "--method", "spcomapping", "--seed", "1") == 0
    a, b = npz_arrays(outputs["spcomapping"] / NPZ_NAME), npz_arrays(tmp_path / NPZ_NAME)
    assert json.loads(str(b["meta"]))["seed"] == 1
    assert np.array_equal(a["source"], b["source"])  # the geometry does not depend on the seed
    assert not np.array_equal(a["word_probs"], b["word_probs"])  # the sampler does


# =========================================================================== 3. query --positions


def _positions(tmp_path, text, name="positions.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _query(out, *args) -> int:
    return main(["query", str(out), *map(str, args)])


@pytest.fixture(scope="module")
def probe_points(sigverse, outputs):
    """World points of room1dk5: 3 labelled free pixels, a wall pixel of the home, an unknown pixel."""
    smap = SemanticMap.load(outputs["spcomapgan"])
    geo = read_map(sigverse[1])
    rr, cc = np.nonzero(smap.labels >= 0)
    idx = np.linspace(0, rr.size - 1, 3).astype(int)
    free = geo.pixel_to_world(rr[idx], cc[idx])
    wr, wc = np.nonzero((geo.occupancy == OCCUPIED) & (smap.frame.pixel_cells() >= 0))
    wall = geo.pixel_to_world(wr[:1], wc[:1])
    unknown = geo.pixel_to_world([2], [2])
    assert geo.occupancy[2, 2] == UNKNOWN
    return np.vstack([free, wall, unknown])


def _parse_answer(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], rows[1:]


def test_provenance_heard_at_a_hearing_and_the_map_far_from_every_one(outputs):
    smap = SemanticMap.load(outputs["spcomapgan"])
    hxy = np.asarray(smap.hearing_xy)
    assert len(hxy) and smap.name_gate_m > 0
    heard, heard_m = smap.provenance_at(hxy)
    assert heard.all() and heard_m == pytest.approx(0.0, abs=1e-9)
    rr, cc = np.nonzero(smap.source >= 0)
    xy = smap.map_geometry().pixel_to_world(rr, cc)
    d = np.sqrt(((xy[:, None] - hxy[None]) ** 2).sum(axis=2)).min(axis=1)
    far = xy[np.argmax(d)][None]
    heard, heard_m = smap.provenance_at(far)
    assert not heard[0] and heard_m[0] == pytest.approx(d.max()) and d.max() > smap.name_gate_m
    other = [w for w in smap.vocabulary if w not in {smap.vocabulary[c] for c in smap.name_columns}][:1]
    assert other, "the session says words that are no place name"
    heard, heard_m = smap.provenance_at(hxy[:1], among=other)  # no place name asked: nothing was heard
    assert not heard[0] and np.isinf(heard_m[0])


def test_ask_positions_most_uncertain_first_spread_from_the_hearings_and_each_other(outputs, capsys):
    smap = SemanticMap.load(outputs["spcomapgan"])
    heard = np.asarray(smap.hearing_xy)[np.asarray(smap.hearing_names).sum(axis=1) > 0]
    assert len(heard)
    rows = ask_positions(smap, 4, spread_m=0.5)
    assert 1 <= len(rows) <= 4 and rows == ask_positions(smap, 4, spread_m=0.5)  # deterministic
    xy = np.array([[r["x"], r["y"]] for r in rows])
    assert (np.sqrt(((xy[:, None] - heard[None]) ** 2).sum(-1)) > 0.5).all()
    pair = np.sqrt(((xy[:, None] - xy[None]) ** 2).sum(-1))
    assert (pair[~np.eye(len(xy), dtype=bool)] > 0.5).all()
    ent = [r["entropy"] for r in rows]
    assert ent == sorted(ent, reverse=True)  # each pick the most uncertain of what is left
    # the first: the most uncertain cell of those beyond the spread from every hearing, at a free position
    cells = smap.cells_at(xy)[0]
    assert np.allclose(ent, smap.cell_entropy.reshape(-1)[cells], atol=1e-6)
    rr, cc = np.nonzero(smap.source >= 0)
    px = smap.map_geometry().pixel_to_world(rr, cc)
    far = np.sqrt(((px[:, None] - heard[None]) ** 2).sum(-1)).min(1) > 0.5
    assert ent[0] == pytest.approx(float(smap.cell_entropy.reshape(-1)[smap.source[rr[far], cc[far]]].max()), abs=1e-6)
    assert [r["place_name"] for r in rows] == list(smap.place_names_at(xy))
    assert [r["heard_m"] for r in rows] == pytest.approx(list(smap.provenance_at(xy)[1]))
    # a spread wider than the home: nothing is that far from every hearing
    assert ask_positions(smap, 3, spread_m=1e3) == []
    # the command prints the same rows
    assert _query(outputs["spcomapgan"], "--ask", 4, "--spread", 0.5) == 0
    header, printed = _parse_answer(capsys.readouterr().out)
    assert header == ["x", "y", "place_name", "entropy", "heard_m"]
    assert np.allclose([[float(r[0]), float(r[1])] for r in printed], xy, atol=1e-4)
    assert [r[2] for r in printed] == [r["place_name"] for r in rows]
    assert _query(outputs["spcomapgan"], "--ask", 3, "--spread", 1e3) == 0
    captured = capsys.readouterr()
    assert _parse_answer(captured.out)[1] == [] and "0 of 3 position(s)" in captured.err


def test_query_positions(outputs, probe_points, tmp_path, capsys):
    out = outputs["spcomapgan"]
    smap = SemanticMap.load(out)
    V = len(smap.vocabulary)
    body = "x,y\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in probe_points)
    path = _positions(tmp_path, body)
    assert _query(out, "--positions", path, "--top", 3) == 0
    captured = capsys.readouterr()
    header, rows = _parse_answer(captured.out)
    assert header == ["x", "y", "place_name", "answer_from", "heard_m",
                      "word_1", "p_1", "word_2", "p_2", "word_3", "p_3"]
    assert len(rows) == len(probe_points)
    expect = smap.words_at(probe_points, 3)
    assert [r[2] for r in rows] == list(smap.place_names_at(probe_points))  # the map's answer
    heard, heard_m = smap.provenance_at(probe_points)
    assert [r[3] for r in rows] == ["heard" if h else "map" for h in heard]
    assert [float(r[4]) for r in rows] == pytest.approx(heard_m, abs=1e-3)
    for row, (x, y), ans in zip(rows, probe_points, expect):
        assert float(row[0]) == pytest.approx(x, abs=1e-4) and float(row[1]) == pytest.approx(y, abs=1e-4)
        words, ps = row[5::2], [float(p) for p in row[6::2]]
        assert len(set(words)) == 3 and set(words) <= set(smap.vocabulary)
        assert ps == sorted(ps, reverse=True) and all(0 <= p <= 1 for p in ps)
        assert words == [w for w, _ in ans] and ps == pytest.approx([p for _, p in ans], abs=1e-6)
    # among some names: the answer is one of them, the words only these, normalised over them
    asked = sorted({r[2] for r in rows if r[2]})[:1] + [w for w in smap.vocabulary if w not in {r[2] for r in rows}][:1]
    assert _query(out, "--positions", path, "--among", ",".join(asked)) == 0
    header, rows = _parse_answer(capsys.readouterr().out)
    assert header == ["x", "y", "place_name", "answer_from", "heard_m", "word_1", "p_1", "word_2", "p_2"]
    assert [r[2] for r in rows] == list(smap.place_names_at(probe_points, among=asked))
    heard, heard_m = smap.provenance_at(probe_points, among=asked)
    assert [r[3] for r in rows] == ["heard" if h else "map" for h in heard]
    assert [float(r[4]) if r[4] else np.inf for r in rows] == pytest.approx(heard_m, abs=1e-3)
    for r in rows:
        assert r[2] in asked and {r[5], r[7]} == set(asked)
        assert float(r[6]) + float(r[8]) == pytest.approx(1.0, abs=1e-5)
    assert _query(out, "--positions", path, "--among", "no_such_word") == 2
    assert "among: none of no_such_word" in one_error_line(capsys.readouterr().err)
    assert _query(out, "--where", asked[0], "--among", *asked) == 2
    assert "--among goes with --positions" in one_error_line(capsys.readouterr().err)
    # the wall and the unknown position were answered from the nearest labelled pixel, and said so
    assert "2 position(s) lie on no labelled pixel" in captured.err

    # default --top: min(5, V); --top = V gives the whole distribution
    assert _query(out, "--positions", path) == 0
    header, _ = _parse_answer(capsys.readouterr().out)
    assert len(header) == 5 + 2 * min(5, V)
    assert _query(out, "--positions", path, "--top", V) == 0
    header, rows = _parse_answer(capsys.readouterr().out)
    assert len(header) == 5 + 2 * V
    for row in rows:
        assert sorted(row[5::2]) == sorted(smap.vocabulary)
        assert sum(float(p) for p in row[6::2]) == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("top", ["V+1", "0"])
def test_query_top_out_of_range(outputs, probe_points, tmp_path, capsys, top):
    out = outputs["spcomapgan"]
    V = len(SemanticMap.load(out).vocabulary)
    path = _positions(tmp_path, "x,y\n%r,%r\n" % tuple(map(float, probe_points[0])))
    k = V + 1 if top == "V+1" else 0
    assert _query(out, "--positions", path, "--top", k) == 2
    captured = capsys.readouterr()
    line = one_error_line(captured.err)
    assert f"top: expected 1..{V}" in line and f"{V} words" in line and f"got {k}" in line
    assert captured.out == ""


def test_query_bad_positions(outputs, probe_points, tmp_path, capsys):
    out = outputs["spcomapgan"]
    (x0, y0), (x1, y1) = probe_points[:2]
    cases = [
        # (csv text, pieces the one error line must hold)
        (f"x,y\n{x0},{y0}\n{x1},{y1}\n1000.0,{y0}\n", ["bad.csv row 4", "off the map", "1000.000"]),
        (f"x,y\n{x0},{y0}\n{x1},nan\n", ["bad.csv row 3", "field 'y'", "finite number"]),
        (f"x,y\n{x0},{y0}\nabc,{y1}\n", ["bad.csv row 3", "field 'x'", "'abc'"]),
        (f"x,y\n{x0},\n", ["bad.csv row 2", "field 'y'"]),
        (f"x,z\n{x0},{y0}\n", ["bad.csv", "missing column", "'y'"]),
        ("", ["bad.csv", "empty file"]),
    ]
    for text, pieces in cases:
        path = _positions(tmp_path, text, "bad.csv")
        assert _query(out, "--positions", path) == 2, text
        captured = capsys.readouterr()
        line = one_error_line(captured.err)
        for piece in pieces:
            assert piece in line, (text, line)
        assert captured.out == ""
    assert _query(out, "--positions", tmp_path / "absent.csv") == 2
    assert "absent.csv: file not found" in one_error_line(capsys.readouterr().err)


def test_query_header_spacing_and_extra_columns(outputs, probe_points, tmp_path, capsys):
    out = outputs["spcomapgan"]
    (x0, y0) = probe_points[0]
    path = _positions(tmp_path, f" X , Y ,note\n{x0}, {y0},hello\n")
    assert _query(out, "--positions", path, "--top", 1) == 0
    header, rows = _parse_answer(capsys.readouterr().out)
    assert header == ["x", "y", "place_name", "answer_from", "heard_m", "word_1", "p_1"] and len(rows) == 1


def test_query_error_row_counts_blank_lines(outputs, probe_points, tmp_path, capsys):
    out = outputs["spcomapgan"]
    (x0, y0) = probe_points[0]
    path = _positions(tmp_path, f"x,y\n{x0},{y0}\n\n{x0},oops\n", "blank.csv")  # 'oops' is on line 4
    assert _query(out, "--positions", path) == 2
    assert "blank.csv row 4" in one_error_line(capsys.readouterr().err)


def test_query_rows_with_extra_fields_are_an_error(outputs, probe_points, tmp_path, capsys):
    out = outputs["spcomapgan"]
    (x0, y0) = probe_points[0]
    path = _positions(tmp_path, f"x,y\n{x0},{y0},5\n", "extra.csv")
    assert _query(out, "--positions", path) == 2
    assert "extra.csv" in one_error_line(capsys.readouterr().err)


# =========================================================================== 4. query --where


def test_query_where(outputs, tmp_path, capsys):
    import cv2

    out = outputs["spcomapgan"]
    smap = SemanticMap.load(out)
    assert "kitchen" in smap.vocabulary
    assert _query(out, "--where", "kitchen") == 0
    lines = capsys.readouterr().out.strip().splitlines()
    png = out / "where_kitchen.png"
    assert lines[-1] == f"wrote {png}"
    img = cv2.imread(str(png))
    assert img is not None and img.ndim == 3
    regions = {r["region"]: r for r in smap.regions()[1]}
    region_lines = lines[:-1]
    assert region_lines
    ps = []
    for line in region_lines:
        assert line.startswith("region ") and "centroid (" in line and " m, area " in line and line.endswith(" m2")
        rid = int(line.split()[1].rstrip(":"))
        r = regions[rid]
        assert f"centroid ({r['centroid_x']:.3f}, {r['centroid_y']:.3f}) m" in line
        assert f"area {r['area_m2']:.2f} m2" in line
        ps.append(float(line.split("p(kitchen)=")[1].split(",")[0]))
    assert ps == sorted(ps, reverse=True)
    # case-insensitive word
    assert _query(out, "--where", "KITCHEN") == 0
    capsys.readouterr()
    # a word not in the vocabulary lists the vocabulary
    assert _query(out, "--where", "garage") == 2
    line = one_error_line(capsys.readouterr().err)
    assert "'garage' is not in the session vocabulary" in line
    assert all(w in line for w in smap.vocabulary)
    assert not (out / "where_garage.png").exists()


def test_query_needs_a_mapped_folder_and_one_question(outputs, tmp_path, capsys):
    assert _query(tmp_path, "--where", "kitchen") == 2
    line = one_error_line(capsys.readouterr().err)
    assert str(tmp_path / NPZ_NAME) in line and "map-session" in line
    pos = _positions(tmp_path, "x,y\n0,0\n")
    assert _query(tmp_path, "--positions", pos) == 2
    assert NPZ_NAME in one_error_line(capsys.readouterr().err)
    for args in ([], ["--where", "kitchen", "--positions", pos]):
        assert _query(outputs["spcoa"], *args) == 2
        assert "exactly one of --positions" in one_error_line(capsys.readouterr().err)


# =========================================================================== synthetic home on disk


@pytest.fixture(scope="module")
def synthetic_home(tmp_path_factory):
    """The two-room home: ``home.yaml`` + ``home.png`` and a session folder in the own CSV format."""
    base = tmp_path_factory.mktemp("synthetic_home")
    m = two_room_map()
    yaml_path = write_map(base / "home.yaml", occupancy_image(m.occupancy), m.resolution, m.origin)
    s, wa, wb = two_room_session(m, source=str(base / "session"))
    write_csv_session(base / "session", s)
    return types.SimpleNamespace(base=base, map=yaml_path, session=base / "session", occ_map=read_map(yaml_path),
                                 wa=wa, wb=wb, n_images=len(s.image_xy), n_words=len(s.word_xy))


def _copy_session(home, tmp_path):
    dst = tmp_path / "session"
    shutil.copytree(home.session, dst)
    return dst


def _edit_observations(folder, row_index, column, value):
    """Set ``column`` of record ``row_index`` (0-based) of observations.csv; returns its line number."""
    path = folder / "observations.csv"
    rows = list(csv.reader(io.StringIO(path.read_text())))
    rows[row_index + 1][rows[0].index(column)] = value
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    path.write_text(buf.getvalue())
    return row_index + 2


def test_synthetic_home_reads_back(synthetic_home):
    s = read_session(synthetic_home.session)
    assert s.fmt == "csv" and len(s.image_xy) == synthetic_home.n_images and s.trials == [0, 1]
    assert np.array_equal(synthetic_home.occ_map.occupancy, two_room_map().occupancy)


# --------------------------------------------------------------------------- 6. bad input


def test_bad_session_position_off_the_map(synthetic_home, checkpoint, tmp_path, capsys):
    folder = _copy_session(synthetic_home, tmp_path)
    k = synthetic_home.n_images + 3  # the fourth utterance
    line_no = _edit_observations(folder, k, "x", "250.0")
    assert map_session(folder, synthetic_home.map, checkpoint, tmp_path / "out", "--method", "spcoa") == 2
    line = one_error_line(capsys.readouterr().err)
    assert f"session/observations.csv row {line_no}" in line and "off the map" in line
    assert "250.000" in line and "home.yaml" in line
    assert not (tmp_path / "out" / NPZ_NAME).exists()


def test_bad_session_features_of_the_wrong_length(synthetic_home, checkpoint, tmp_path, capsys):
    folder = _copy_session(synthetic_home, tmp_path)
    feats = np.load(folder / "features.npy")
    (folder / "features.npy").unlink()
    lines = [",".join(repr(float(v)) for v in row) for row in feats]
    lines[4] = ",".join(lines[4].split(",")[:-1])  # row 5: one value short
    (folder / "features.csv").write_text("\n".join(lines) + "\n")
    assert map_session(folder, synthetic_home.map, checkpoint, tmp_path / "out") == 2
    line = one_error_line(capsys.readouterr().err)
    assert "session/features.csv row 5" in line and "5 values, expected 6" in line


def test_bad_session_nan_in_observations(synthetic_home, checkpoint, tmp_path, capsys):
    folder = _copy_session(synthetic_home, tmp_path)
    line_no = _edit_observations(folder, 7, "y", "nan")
    assert map_session(folder, synthetic_home.map, checkpoint, tmp_path / "out") == 2
    line = one_error_line(capsys.readouterr().err)
    assert f"session/observations.csv row {line_no}, field 'y'" in line and "finite" in line


def test_bad_map_checkpoint_method_and_folder(synthetic_home, checkpoint, tmp_path, capsys):
    s, m = synthetic_home.session, synthetic_home.map
    assert map_session(s, tmp_path / "nope.yaml", checkpoint, tmp_path / "out") == 2
    line = one_error_line(capsys.readouterr().err)
    assert "nope.yaml" in line and "not found" in line
    assert map_session(s, m, tmp_path / "missing.pt", tmp_path / "out") == 2
    line = one_error_line(capsys.readouterr().err)
    assert "missing.pt" in line and "not found" in line
    (tmp_path / "junk.pt").write_bytes(b"junk")
    assert map_session(s, m, tmp_path / "junk.pt", tmp_path / "out") == 2
    assert "junk.pt" in one_error_line(capsys.readouterr().err)
    assert map_session(tmp_path / "no_session", m, checkpoint, tmp_path / "out") == 2
    assert "no_session" in one_error_line(capsys.readouterr().err)
    assert map_session(s, m, checkpoint, tmp_path / "out", "--aliases", tmp_path / "none.yaml") == 2
    assert "none.yaml" in one_error_line(capsys.readouterr().err)
    with pytest.raises(SystemExit) as exc:
        map_session(s, m, checkpoint, tmp_path / "out", "--method", "kmeans")
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--method" in err and "invalid choice" in err and "kmeans" in err
    assert not (tmp_path / "out").exists()


def test_map_session_out_is_a_file(synthetic_home, checkpoint, tmp_path, capsys):
    h = synthetic_home
    target = tmp_path / "taken"
    target.write_text("not a folder")
    assert map_session(h.session, h.map, checkpoint, target, "--method", "spcoa") == 2
    assert "taken" in one_error_line(capsys.readouterr().err)


# --------------------------------------------------------------------------- 5. aliases end to end


@pytest.mark.parametrize("method", ["spcomapping", "spcoa"])
def test_map_session_aliases_file(synthetic_home, checkpoint, tmp_path, method):
    h = synthetic_home
    toilet, living = CLASSES.index("toilet"), CLASSES.index("living_room")

    def classes_at(smap, xy):
        rows, cols = h.occ_map.world_to_pixel(xy)
        return set(smap.labels[rows, cols].tolist())

    # the default config's (SIGVerse) aliases: restroom -> toilet, lounge -> living_room
    assert map_session(h.session, h.map, checkpoint, tmp_path / "default", "--method", method) == 0
    dflt = SemanticMap.load(tmp_path / "default")
    assert set(dflt.place_names_at(h.wa)) == {"restroom"} and set(dflt.place_names_at(h.wb)) == {"lounge"}
    assert classes_at(dflt, h.wa) == {toilet} and classes_at(dflt, h.wb) == {living}
    with open(tmp_path / "default" / "regions.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {(r["class"], r["place_name"]) for r in rows} == {("toilet", "restroom"), ("living_room", "lounge")}
    # an --aliases file replaces them (swapped on purpose, so that its effect shows)
    aliases = tmp_path / "aliases.yaml"
    aliases.write_text("toilet: [lounge]\nliving_room: [Restroom]\n")
    assert map_session(h.session, h.map, checkpoint, tmp_path / "with", "--method", method, "--aliases", aliases) == 0
    smap = SemanticMap.load(tmp_path / "with")
    assert set(smap.place_names_at(h.wa)) == {"restroom"} and set(smap.place_names_at(h.wb)) == {"lounge"}
    assert classes_at(smap, h.wa) == {living} and classes_at(smap, h.wb) == {toilet}


def test_map_session_bad_aliases_file(synthetic_home, checkpoint, tmp_path, capsys):
    h = synthetic_home
    for text, piece in (("- toilet\n", "expected a mapping"), ("toilet: [\n", "not valid YAML"),
                        ("toilet: []\n", "non-empty")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        assert map_session(h.session, h.map, checkpoint, tmp_path / "out", "--aliases", bad) == 2
        assert piece in one_error_line(capsys.readouterr().err)


def test_map_session_without_any_place_word(synthetic_home, checkpoint, tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_text("{}\n")
    h = synthetic_home
    # without aliases restroom/lounge are no class's place words: no cell gets a name or a class
    assert map_session(h.session, h.map, checkpoint, tmp_path / "out", "--method", "spcoa", "--aliases", empty) == 0
    plain = SemanticMap.load(tmp_path / "out")
    assert set(plain.place_names_at(np.vstack([h.wa, h.wb]))) == {""} and (plain.labels < 0).all()
    assert plain.words_at(h.wa, top=1)[0][0][0] == "restroom"  # the words are still there


def test_map_session_removes_stale_where_images(synthetic_home, checkpoint, tmp_path, capsys):
    h = synthetic_home
    assert map_session(h.session, h.map, checkpoint, tmp_path, "--method", "spcoa") == 0
    assert _query(tmp_path, "--where", "lounge") == 0
    assert (tmp_path / "where_lounge.png").is_file()
    assert map_session(h.session, h.map, checkpoint, tmp_path, "--method", "spcoa", "--trials", "1") == 0
    assert not (tmp_path / "where_lounge.png").exists()
    assert json.loads((tmp_path / "session.json").read_text())["trials"] == [1]
    out = capsys.readouterr().out
    assert "mapped" in out and "spcoa" in out


# =========================================================================== the console script


def test_console_script_map_session_and_query(synthetic_home, checkpoint, tmp_path):
    exe = shutil.which("spcomapgan")
    assert exe, "the spcomapgan console script is not installed (pip install -e .)"
    h = synthetic_home
    out = tmp_path / "out"
    # run outside the project: the config is found next to the package
    run = subprocess.run([exe, "map-session", str(h.session), "--map", str(h.map), "--checkpoint", str(checkpoint),
                          "--out", str(out), "--method", "spcoa", "--seed", "3", "-o", "experiment=smoke", "-q"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "mapped" in run.stdout and str(out) in run.stdout
    for name in OUTPUT_FILES:
        assert (out / name).is_file(), name
    meta = json.loads((out / "session.json").read_text())
    assert meta["seed"] == 3 and meta["method"] == "spcoa" and meta["hyperparameters"]["n_sweeps"] == 10
    pos = tmp_path / "pos.csv"
    pos.write_text("x,y\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in np.vstack([h.wa[:2], h.wb[:2]])))
    q = subprocess.run([exe, "query", str(out), "--positions", str(pos), "--top", "2"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert q.returncode == 0, q.stderr
    header, rows = _parse_answer(q.stdout)
    assert header == ["x", "y", "place_name", "answer_from", "heard_m", "word_1", "p_1", "word_2", "p_2"]
    assert [r[2] for r in rows] == [r[5] for r in rows] == ["restroom", "restroom", "lounge", "lounge"]
    assert all(float(r[6]) >= float(r[8]) for r in rows)


def test_map_session_refuses_a_folder_that_is_not_its_output(sigverse, checkpoint, tmp_path, capsys):
    """A user's folder is never written into (nor its where_*.png deleted); a file on the path is named."""
    session_dir, map_yaml = sigverse
    theirs = tmp_path / "photos"
    theirs.mkdir()
    (theirs / "where_we_went.png").write_bytes(b"not ours")
    assert map_session(session_dir, map_yaml, checkpoint, theirs) == 2
    err = capsys.readouterr().err
    assert "is not an earlier output of map-session or complete" in err and str(theirs) in err and "Traceback" not in err
    assert sorted(p.name for p in theirs.iterdir()) == ["where_we_went.png"]
    (tmp_path / "a_file").write_text("x")
    assert map_session(session_dir, map_yaml, checkpoint, tmp_path / "a_file" / "sub") == 2
    assert "a_file exists and is not a folder" in capsys.readouterr().err


def test_query_among_gives_the_leave_one_trial_out_answers(sigverse, checkpoint, tmp_path, capsys):
    """map-session on two trials, then query --among the scored names at the third trial's place
    names: the place_name column is what the real-space benchmark scores for that fold."""
    from spcomapgan.pipeline.compose import compose
    from spcomapgan.completion.checkpoint import load_generator
    from spcomapgan.completion.networks import ArrayGenerator
    from spcomapgan.sessions.realspace import MethodSpec, leave_one_trial_out, place_utterances

    session_dir, map_yaml = sigverse
    names = ["kitchen", "living", "bedroom", "entrance", "toilet", "washroom", "shower"]
    session = read_session(session_dir)
    xy, truth = place_utterances(session, names, [0])
    pos = _positions(tmp_path, "x,y\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in xy))
    out = tmp_path / "m"
    assert map_session(session_dir, map_yaml, checkpoint, out, "--trials", 1, 2, "--seed", 0) == 0
    capsys.readouterr()
    assert _query(out, "--positions", pos, "--among", *names) == 0
    _, rows = _parse_answer(capsys.readouterr().out)
    answers = np.asarray([r[2] for r in rows], dtype=object)
    assert set(answers) <= set(names) and len(answers) == len(truth)
    cfg = compose(ROOT / "conf", ["experiment=smoke"])
    gen, meta = load_generator(checkpoint)
    df = leave_one_trial_out(session, read_map(map_yaml), {"smoke": (ArrayGenerator(gen), list(meta["class_names"]))},
                             [MethodSpec("m", "spcomapgan", "smoke")], cfg["infer"], cfg["session"], [0],
                             progress=False)
    row = df[(df["method"] == "m") & (df["held_out"] == 0)].iloc[0]
    assert int(row["correct"]) == int((answers == truth).sum()) > 0
