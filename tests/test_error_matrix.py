"""Every bad input a user can give the command line, in one table: one line, exit status 2, no traceback.

The contract (docs/pipeline.md, "When something is wrong with the input"): a mistake in a file, a row, a
field or an option ends the command with exit status 2 and ONE line on stderr,
``spcomapgan <command>: error: <what is wrong, naming the file / row / field / option>``, without
a traceback, without OpenCV's or torch's own messages, and before the long computation.

:data:`CASES` is the table, one row per case: its id, how the bad input is made (a *maker*, below
the table's helpers), the command line (``{bad}`` is what the maker made; ``{session}``, ``{map}``,
``{ckpt}``, ``{out}``, ``{mapped}``, ``{conf}`` are good inputs: the synthetic two-room home of
``test_session_mapping.py``, the smoke checkpoint, a fresh output folder, an earlier map-session
output of the home, ``conf/``) and a fragment the error line must hold. Each runs
:func:`spcomapgan.cli.main` in-process; stderr is captured at the file descriptor, so C-level
output (OpenCV's ``[ERROR:0@...]`` lines) counts too, and so do Python warnings.

Some cases are also tested elsewhere for more than the message (nothing written, the user's folder
left alone, every piece of a long message): ``test_cli_session.py`` (map-session, query),
``test_evaluate_complete.py`` (evaluate, complete), ``test_nav2_export.py`` (export, --keepout),
``test_import_bag.py`` (import-bag; its bags are built there), ``test_outputs_atomic.py`` (OUT
ownership and writability), ``test_mapserver.py`` (every map yaml field), ``test_config.py``.
"""

from __future__ import annotations

import csv
import io
import shutil
import types
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import ROOT, refuse_writes_to
from test_session_mapping import smoke_checkpoint_path, two_room_map, two_room_session

from spcomapgan.cli import main
from spcomapgan.ros.mapserver import occupancy_image, write_map
from spcomapgan.sessions.session import write_csv_session

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

# ----------------------------------------------------------------------------- command lines


def ms(session="{session}", map="{map}", ckpt="{ckpt}", out="{out}", extra=""):
    """map-session with the smoke settings; name the argument that is bad."""
    return (f"map-session {session} --map {map} --checkpoint {ckpt} --out {out} "
            f"--conf {{conf}} -o experiment=smoke -q --method spcoa {extra}")


def cp(labels="{bad}", map="{map}", ckpt="{ckpt}", extra=""):
    """complete on the two-room map."""
    return f"complete --checkpoint {ckpt} --map {map} --labels {labels} --out {{out}} --conf {{conf}} {extra}"


def ev(plans="{empty}", source="homes_r2v", extra=""):
    """evaluate the smoke checkpoint (HOME'S classes) on a folder of plans."""
    return f"evaluate --checkpoint {{ckpt}} --plans {plans} --source {source} --conf {{conf}} -q {extra}"


# ----------------------------------------------------------------------------- makers: (ctx) -> the bad input


def good(ctx):
    return ""


def absent(name):
    return lambda ctx: ctx.tmp / name


def text_file(name, text):
    def make(ctx):
        path = ctx.tmp / name
        path.write_text(text)
        return path
    return make


def map_with(old, new):
    """The home's map yaml with one line changed (its image copied beside it)."""
    def make(ctx):
        src = ctx.w.map
        shutil.copy(src.parent / "home.png", ctx.tmp / "home.png")
        text = src.read_text()
        assert old in text
        path = ctx.tmp / "home.yaml"
        path.write_text(text.replace(old, new))
        return path
    return make


def map_image(kind):
    """The home's map yaml pointing at a bad image: a truncated PGM or PNG, or a file that is no image."""
    def make(ctx):
        import cv2

        grey = occupancy_image(ctx.w.occ.occupancy)
        name, data = {
            "truncated-pgm": ("home.pgm", cv2.imencode(".pgm", grey)[1].tobytes()[:-4000]),
            "truncated-png": ("home.png", cv2.imencode(".png", grey)[1].tobytes()[:200]),
            "not-an-image": ("home.pgm", b"this is a shopping list, not an image\n"),
        }[kind]
        (ctx.tmp / name).write_bytes(data)
        path = ctx.tmp / "home.yaml"
        path.write_text(ctx.w.map.read_text().replace("image: home.png", f"image: {name}"))
        return path
    return make


class NotWeights:
    """A Python object a checkpoint must not hold (torch.load(weights_only=True) refuses it)."""


def checkpoint(kind):
    """A damaged copy of the smoke checkpoint."""
    def make(ctx):
        path = ctx.tmp / "generator.pt"
        raw = ctx.w.ckpt.read_bytes()
        blob = torch.load(ctx.w.ckpt, weights_only=True)
        meta = dict(blob["meta"])
        if kind == "unknown-generator-key":
            torch.save({**blob, "meta": {**meta, "generator": {**meta["generator"], "wings": 3}}}, path)
        elif kind == "no-grid-size":
            del meta["grid_size"]
            torch.save({**blob, "meta": meta}, path)
        elif kind == "other-weights":
            torch.save({**blob, "meta": {**meta, "generator": {**meta["generator"], "base_channels": 8}}}, path)
        elif kind == "pickled-object":
            torch.save({**blob, "extra": NotWeights()}, path)
        elif kind == "empty":
            path.write_bytes(b"")
        elif kind == "truncated":
            path.write_bytes(raw[: len(raw) // 2])
        elif kind == "text":
            path.write_text("checkpoint: the one from last week\n")
        elif kind == "folder":
            path.mkdir()
        else:
            raise AssertionError(kind)
        return path
    return make


def _session_copy(ctx) -> Path:
    dst = ctx.tmp / "session"
    shutil.copytree(ctx.w.session, dst)
    return dst


def observation(record, column, value):
    """The session with ``column`` of ``record`` (0-based) of observations.csv set to ``value``."""
    def make(ctx):
        folder = _session_copy(ctx)
        path = folder / "observations.csv"
        rows = list(csv.reader(io.StringIO(path.read_text())))
        rows[record + 1][rows[0].index(column)] = value
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(rows)
        path.write_text(buf.getvalue())
        return folder
    return make


def feature(record, column, value, fmt="npy", drop_last=False):
    """The session with feature ``column`` of ``record`` (0-based) set to ``value`` (in features.npy or .csv)."""
    def make(ctx):
        folder = _session_copy(ctx)
        feats = np.load(folder / "features.npy")
        if fmt == "npy":
            feats[record, column] = value
            np.save(folder / "features.npy", feats)
            return folder
        (folder / "features.npy").unlink()
        lines = [[repr(float(v)) for v in row] for row in feats]
        lines[record][column] = str(value)
        if drop_last:
            lines[record] = lines[record][:-1]
        (folder / "features.csv").write_text("\n".join(",".join(line) for line in lines) + "\n")
        return folder
    return make


def _refuse_writes(ctx, folder: Path) -> None:
    """``folder`` read-only: for real (chmod), and as os.access sees it (root writes anywhere)."""
    refuse_writes_to(ctx.monkeypatch, folder)
    folder.chmod(0o555)
    ctx.request.addfinalizer(lambda: folder.chmod(0o755))


def read_only_output(ctx):
    """A copy of the mapped OUT that cannot be written."""
    out = ctx.tmp / "mapped"
    shutil.copytree(ctx.w.mapped, out)
    _refuse_writes(ctx, out)
    return out


def read_only_parent(ctx):
    parent = ctx.tmp / "locked"
    parent.mkdir()
    _refuse_writes(ctx, parent)
    return parent / "new"


def under_a_file(ctx):
    (ctx.tmp / "a_file").write_text("x")
    return ctx.tmp / "a_file" / "sub"


def users_folder(ctx):
    folder = ctx.tmp / "photos"
    folder.mkdir()
    (folder / "where_we_went.png").write_bytes(b"not ours")
    return folder


def fake_npz(ctx):
    folder = ctx.tmp / "not_a_map"
    folder.mkdir()
    (folder / "semantic_map.npz").write_bytes(b"no zip")
    return folder


def pickled_npz(ctx):
    folder = ctx.tmp / "pickled"
    folder.mkdir()
    np.savez(folder / "semantic_map.npz", source=np.array([{"a": 1}], dtype=object))
    return folder


# the two-room map: x in [-1, 5], y in [-2, 2]; a free point of each room
LEFT, RIGHT = "0.5,0.5", "3.5,0.5"

# ----------------------------------------------------------------------------- the table
# (case id, how the bad input is made, command line, fragment of the one error line)

CASES = [
    # --- the map (ROS map_server yaml + image)
    ("map-resolution-1.0e-9", map_with("resolution: 0.05", "resolution: 1.0e-9"), ms(map="{bad}"),
     "home.yaml: field 'resolution': 1e-09 m per pixel is out of range: expected 0.001 to 100"),
    ("map-resolution-1e-9-yaml-string", map_with("resolution: 0.05", "resolution: 1e-9"), ms(map="{bad}"),
     "home.yaml: field 'resolution': 1e-09 m per pixel is out of range"),
    ("map-resolution-1000", map_with("resolution: 0.05", "resolution: 1000"), ms(map="{bad}"),
     "field 'resolution': 1000 m per pixel is out of range"),
    ("map-resolution-negative", map_with("resolution: 0.05", "resolution: -0.05"), ms(map="{bad}"),
     "field 'resolution': expected a finite number > 0"),
    ("map-origin-1e300", map_with("origin: [-1.0, -2.0, 0.0]", "origin: [1.0e+300, 0.0, 0.0]"), ms(map="{bad}"),
     "home.yaml: field 'origin': x, y must lie within 1e+09 m"),
    ("map-key-missing", map_with("negate: 0\n", ""), ms(map="{bad}"), "home.yaml: field 'negate': required key missing"),
    ("map-truncated-pgm", map_image("truncated-pgm"), ms(map="{bad}"),
     "field 'image': image file truncated: its PGM header says 120x80 pixels"),
    ("map-truncated-png", map_image("truncated-png"), ms(map="{bad}"),
     "field 'image': image file unreadable (a PNG that is truncated or corrupt)"),
    ("map-image-not-an-image", map_image("not-an-image"), ms(map="{bad}"), "image file unreadable (not a PGM/PNG image?)"),
    ("map-image-missing", map_with("image: home.png", "image: gone.png"), ms(map="{bad}"),
     "field 'image': image file not found"),
    ("map-yaml-missing", absent("nope.yaml"), ms(map="{bad}"), "nope.yaml: map yaml file not found"),
    ("complete-map-resolution-1e-9", map_with("resolution: 0.05", "resolution: 1e-9"),
     cp(labels="{labels}", map="{bad}"), "field 'resolution': 1e-09 m per pixel is out of range"),
    # --- the checkpoint
    ("ckpt-unknown-generator-key", checkpoint("unknown-generator-key"), ms(ckpt="{bad}"),
     "generator.pt: checkpoint metadata 'generator' has unknown setting(s) ['wings']"),
    ("ckpt-empty-file", checkpoint("empty"), ms(ckpt="{bad}"), "generator.pt: empty file (0 bytes), not a generator"),
    ("ckpt-no-grid-size", checkpoint("no-grid-size"), ms(ckpt="{bad}"), "checkpoint metadata has no 'grid_size'"),
    ("ckpt-pickled-object", checkpoint("pickled-object"), ms(ckpt="{bad}"),
     "generator.pt: not a generator checkpoint: it holds pickled Python objects"),
    ("ckpt-truncated", checkpoint("truncated"), ms(ckpt="{bad}"), "a truncated or corrupt zip archive"),
    ("ckpt-text-file", checkpoint("text"), ms(ckpt="{bad}"), "not a torch.save archive (a zip file)"),
    ("ckpt-a-folder", checkpoint("folder"), ms(ckpt="{bad}"), "generator.pt: a folder, not a generator checkpoint"),
    ("ckpt-weights-do-not-fit", checkpoint("other-weights"), ms(ckpt="{bad}"),
     "the weights do not fit the generator its metadata describes"),
    ("ckpt-missing", absent("missing.pt"), ms(ckpt="{bad}"), "generator checkpoint not found: "),
    ("ckpt-junk-bytes", text_file("junk.pt", "junk"), ms(ckpt="{bad}"), "junk.pt: not a generator checkpoint"),
    ("complete-ckpt-empty", checkpoint("empty"), cp(labels="{labels}", ckpt="{bad}"), "empty file (0 bytes)"),
    ("evaluate-ckpt-no-grid-size", checkpoint("no-grid-size"), ev().replace("{ckpt}", "{bad}"),
     "checkpoint metadata has no 'grid_size'"),
    # --- the session folder
    ("features-1e300-npy", feature(3, 2, 1e300), ms(session="{bad}"),
     "session/features.npy row 4, field 'value 3': feature 1e+300 is too large (observations.csv row 5)"),
    ("features-1e300-csv", feature(3, 0, "1e300", fmt="csv"), ms(session="{bad}"),
     "session/features.csv row 4, field 'value 1': feature 1e+300 is too large"),
    ("features-negative", feature(3, 0, -0.5), ms(session="{bad}"), "features.npy row 4, field 'value 1': negative"),
    ("features-row-too-short", feature(4, 5, 0.0, fmt="csv", drop_last=True), ms(session="{bad}"),
     "session/features.csv row 5: 5 values, expected 6"),
    ("observation-x-1e300", observation(4, "x", "1e300"), ms(session="{bad}"),
     "session/observations.csv row 6, field 'x': 1e+300 m is not a position"),
    ("observation-y-nan", observation(7, "y", "nan"), ms(session="{bad}"),
     "session/observations.csv row 9, field 'y': nan is not a finite number"),
    ("observation-off-the-map", observation(63, "x", "250.0"), ms(session="{bad}"),
     "session/observations.csv row 65: position (250.000"),
    ("observation-trial-not-int", observation(2, "trial", "first"), ms(session="{bad}"),
     "observations.csv row 4, field 'trial': trial must be an integer"),
    ("session-missing", absent("no_session"), ms(session="{bad}"), "no_session: session folder not found"),
    ("session-unknown-trial", good, ms(extra="--trials 7"), "trial(s) [7] not in the session; available trials: [0, 1]"),
    # --- options and configuration of map-session
    ("seed-negative", good, ms(extra="--seed -1"), "--seed: expected an integer >= 0, got -1"),
    ("keepout-unknown-class", good, ms(extra="--keepout toilet,nosuchclass"), "--keepout: unknown class(es) 'nosuchclass'"),
    ("aliases-missing", absent("none.yaml"), ms(extra="--aliases {bad}"), "none.yaml: file not found"),
    ("aliases-not-a-mapping", text_file("aliases.yaml", "- toilet\n"), ms(extra="--aliases {bad}"), "expected a mapping"),
    ("aliases-not-yaml", text_file("aliases.yaml", "toilet: [\n"), ms(extra="--aliases {bad}"), "not valid YAML"),
    ("aliases-empty-list", text_file("aliases.yaml", "toilet: []\n"), ms(extra="--aliases {bad}"), "non-empty"),
    ("conf-missing", absent("nowhere"), ms().replace("--conf {conf}", "--conf {bad}"), "no such config directory"),
    ("override-unknown-key", good, ms(extra="-o foo.bar=1"), "foo.bar"),
    ("override-missing-aliases-file", good, ms(extra="-o session/aliases=nonexistent"), "nonexistent"),
    ("override-margin-1e9", good, ms(extra="-o session.margin_m=1e9"), "session.margin_m: must be <= 10"),
    # --- OUT of map-session
    ("out-read-only", read_only_output, ms(out="{bad}"), "is not writable"),
    ("out-parent-read-only", read_only_parent, ms(out="{bad}"), "locked is not writable"),
    ("out-under-a-file", under_a_file, ms(out="{bad}"), "a_file exists and is not a folder"),
    ("out-is-a-file", text_file("taken", "not a folder"), ms(out="{bad}"), "taken exists and is not a folder"),
    ("out-users-folder", users_folder, ms(out="{bad}"), "is not empty and is not an earlier output"),
    # --- query
    ("query-where-read-only-out", read_only_output, "query {bad} --where restroom", "the folder is not writable"),
    ("query-where-unknown-word", good, "query {mapped} --where garage", "'garage' is not in the session vocabulary"),
    ("query-not-a-mapped-folder", lambda ctx: ctx.tmp, "query {bad} --where restroom", "semantic_map.npz"),
    ("query-no-question", good, "query {mapped}", "give exactly one of --positions POSITIONS_CSV, --where WORD or --ask N"),
    ("query-two-questions", good, "query {mapped} --where restroom --ask 2", "give exactly one of"),
    ("query-ask-0", good, "query {mapped} --ask 0", "ask: expected a number of positions >= 1, got 0"),
    ("query-ask-spread-negative", good, "query {mapped} --ask 2 --spread -1", "spread: expected metres >= 0, got -1.0"),
    ("query-spread-without-ask", good, "query {mapped} --where restroom --spread 2", "--spread goes with --ask"),
    ("query-top-0", text_file("p.csv", f"x,y\n{LEFT}\n"), "query {mapped} --positions {bad} --top 0", "top: expected 1..2"),
    ("positions-off-the-map", text_file("p.csv", f"x,y\n{LEFT}\n1000.0,0.5\n"), "query {mapped} --positions {bad}",
     "p.csv row 3: position (1000.000"),
    ("positions-x-1e300", text_file("p.csv", "x,y\n1e300,0.5\n"), "query {mapped} --positions {bad}",
     "p.csv row 2, field 'x': 1e+300 m is not a position"),
    ("positions-y-nan", text_file("p.csv", f"x,y\n{LEFT}\n0.5,nan\n"), "query {mapped} --positions {bad}",
     "p.csv row 3, field 'y': expected a finite number"),
    ("positions-x-not-a-number", text_file("p.csv", "x,y\nabc,0.5\n"), "query {mapped} --positions {bad}",
     "p.csv row 2, field 'x': expected a finite number, got 'abc'"),
    ("positions-missing-column", text_file("p.csv", f"x,z\n{LEFT}\n"), "query {mapped} --positions {bad}",
     "p.csv row 1: missing column(s) ['y']"),
    ("positions-extra-field", text_file("p.csv", f"x,y\n{LEFT},5\n"), "query {mapped} --positions {bad}",
     "p.csv row 2: 3 fields, but the header has 2"),
    ("positions-empty-file", text_file("p.csv", ""), "query {mapped} --positions {bad}", "p.csv: empty file"),
    ("positions-missing", absent("absent.csv"), "query {mapped} --positions {bad}", "absent.csv: file not found"),
    ("positions-a-folder", lambda ctx: ctx.tmp, "query {mapped} --positions {bad}", "a folder, not a CSV file"),
    # --- export
    ("export-not-a-mapped-folder", absent("nothing"), "export {bad}", "semantic_map.npz not found"),
    ("export-npz-not-a-zip", fake_npz, "export {bad}", "not a readable semantic map: not an npz (zip) archive"),
    ("export-npz-pickled", pickled_npz, "export {bad}", "not a readable semantic map: it holds pickled objects"),
    ("export-keepout-unknown-class", good, "export {mapped} --keepout toilet,nosuchclass", "'nosuchclass'"),
    # --- complete
    ("labels-unknown-class", text_file("labels.csv", f"x,y,class\n{LEFT},bathroom\n{RIGHT},attic\n"), cp(),
     "labels.csv row 3, field 'class': unknown class 'attic'"),
    ("labels-missing-column", text_file("labels.csv", f"x,y,room\n{LEFT},bathroom\n"), cp(),
     "labels.csv row 1: missing column(s) ['class']"),
    ("labels-off-the-map", text_file("labels.csv", f"x,y,class\n{LEFT},bathroom\n\n90,0.5,kitchen\n"), cp(),
     "labels.csv row 4"),
    ("labels-y-nan", text_file("labels.csv", f"x,y,class\n{LEFT},bathroom\n0.5,nan,kitchen\n"), cp(),
     "labels.csv row 3, field 'y'"),
    ("labels-same-grid-cell", text_file("labels.csv", f"x,y,class\n{LEFT},bathroom\n0.51,0.51,kitchen\n"), cp(),
     "rows 2 and 3"),
    ("labels-none", text_file("labels.csv", "x,y,class\n"), cp(), "no labelled point"),
    ("labels-too-far-from-free-space", text_file("labels.csv", f"x,y,class\n{LEFT},bathroom\n1.5,1.85,kitchen\n"),
     cp(extra="-o session.snap_radius_m=0.05"), "more than 0.05 m"),
    # --- evaluate
    ("evaluate-plans-missing", absent("none"), ev(plans="{bad}"), "--plans"),
    ("evaluate-no-usable-plan", good, ev(), "no usable homes_r2v plan"),
    ("evaluate-unknown-source", good, ev(source="procedural"), "--source: expected one of homes_r2v, houseexpo"),
    ("evaluate-other-classes", good, ev(source="houseexpo"), "was trained for the class vocabulary"),
    ("evaluate-name-of-a-baseline", good, ev(extra="--name nn"), "--name: 'nn' is a baseline's row"),
    ("evaluate-override-unknown-key", good, ev(extra="-o plans.nope=1"), "plans.nope"),
    # --- import-bag
    ("import-bag-missing", absent("nope.bag"), "import-bag {bad} --out {out} --features-topic /features",
     "nope.bag: bag not found"),
    # --- compose
    ("compose-conf-missing", absent("nowhere"), "compose --conf {bad} --print", "--conf"),
    ("compose-unknown-key", good, "compose --conf {conf} --print foo.bar=1", "foo.bar"),
]


# ----------------------------------------------------------------------------- the run


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """The good inputs: the two-room home (map + session), the smoke checkpoint, a mapped OUT, an empty folder."""
    base = tmp_path_factory.mktemp("error_matrix")
    occ = two_room_map()
    map_yaml = write_map(base / "home.yaml", occupancy_image(occ.occupancy), occ.resolution, occ.origin)
    session, _, _ = two_room_session(occ, source=str(base / "session"))
    write_csv_session(base / "session", session)
    ckpt = smoke_checkpoint_path(tmp_path_factory)
    mapped = base / "mapped"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["map-session", str(base / "session"), "--map", str(map_yaml), "--checkpoint", str(ckpt),
                     "--out", str(mapped), "--conf", str(ROOT / "conf"), "-o", "experiment=smoke", "-q",
                     "--method", "spcoa"]) == 0
    (base / "empty").mkdir()
    labels = base / "labels.csv"
    labels.write_text(f"x,y,class\n{LEFT},bathroom\n{RIGHT},bedroom\n")
    return types.SimpleNamespace(map=map_yaml, occ=occ, session=base / "session", ckpt=ckpt, mapped=mapped,
                                 empty=base / "empty", labels=labels)


@pytest.mark.parametrize("case_id, make, command, fragment", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line(world, tmp_path, monkeypatch, request, capfd, case_id, make, command, fragment):
    ctx = types.SimpleNamespace(w=world, tmp=tmp_path, monkeypatch=monkeypatch, request=request)
    bad = make(ctx)
    names = {"bad": bad, "session": world.session, "map": world.map, "ckpt": world.ckpt, "out": tmp_path / "out",
             "mapped": world.mapped, "conf": ROOT / "conf", "empty": world.empty, "labels": world.labels}
    argv = [token.format(**{k: str(v) for k, v in names.items()}) for token in command.split()]
    capfd.readouterr()
    with warnings.catch_warnings(record=True) as caught:
        code = main(argv)
    err = capfd.readouterr().err
    shown = [w for w in caught if not issubclass(w.category, (DeprecationWarning, PendingDeprecationWarning))]
    assert code == 2, err
    assert "Traceback" not in err and "[ERROR" not in err and "weights_only" not in err and "allow_pickle" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"spcomapgan {argv[0]}: error: "), lines[0]
    assert fragment in lines[0], lines[0]
    assert not shown, [str(w.message) for w in shown]  # a warning would be a second line on stderr
    assert not (tmp_path / "out").exists(), "the command wrote OUT"


def test_every_case_id_is_unique():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))
