"""Nothing lost, nothing mixed: output folders swapped in whole, owned, and as readable as the umask says.

- ``map-session`` SIGKILLed in its write phase leaves the previous result byte for byte (and
  ``query`` answers from it), the killed run's temporary is cleaned by the next run;
- ``OUT`` is replaced only when it is ours (the marker, or an output written before the marker);
- ``query --where`` / ``export`` on a folder that cannot be written: a one-line error before work;
- :func:`spcomapgan.core.io.replace_dir` in one rename, and without the kernel's exchange;
- written files and folders get the mode the umask gives a new file (not mkstemp's 0600).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest
from conftest import ROOT, refuse_writes_to
from test_cli_session import SMOKE, map_session, one_error_line, synthetic_home  # noqa: F401  (fixture)
from test_session_mapping import smoke_checkpoint_path

from spcomapgan.cli import main
from spcomapgan.core import io
from spcomapgan.sessions import outdir

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return smoke_checkpoint_path(tmp_path_factory)


def _files(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _temporaries(out):
    return sorted(p.name for p in out.parent.glob(f".{out.name}.*.tmp"))


KILL_IN_WRITE = textwrap.dedent("""
    import os, signal, sys
    from spcomapgan.core import io
    written = io.write_npz
    def write_then_die(path, arrays):  # the npz is written last: every other new file exists by now
        written(path, arrays)
        os.kill(os.getpid(), signal.SIGKILL)
    io.write_npz = write_then_die
    from spcomapgan.cli import main
    main(sys.argv[1:])
""")


def test_map_session_killed_while_writing_leaves_the_previous_result(synthetic_home, checkpoint, tmp_path):  # noqa: F811
    out = tmp_path / "out"
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, out, "--seed", "0") == 0
    before = _files(out)
    assert outdir.MARKER in before
    args = ["map-session", str(synthetic_home.session), "--map", str(synthetic_home.map), "--checkpoint",
            str(checkpoint), "--out", str(out), *SMOKE, "--seed", "1"]
    proc = subprocess.run([sys.executable, "-c", KILL_IN_WRITE, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    assert _files(out) == before  # whole, and the old one: not a mix of seed 0 and seed 1 files
    assert len(_temporaries(out)) == 1  # the killed run's half-built folder, beside it
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, out, "--seed", "1") == 0
    assert _temporaries(out) == []  # a dead writer's temporary is removed by the next run
    assert _files(out)["semantic_map.npz"] != before["semantic_map.npz"]


def test_out_is_replaced_only_when_ours(synthetic_home, checkpoint, tmp_path, capsys):  # noqa: F811
    legacy = tmp_path / "legacy"  # written before the marker existed: the npz and session.json
    legacy.mkdir()
    (legacy / "semantic_map.npz").write_bytes(b"old")
    (legacy / "session.json").write_text("{}")
    (legacy / "where_kitchen.png").write_bytes(b"old answer")
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, legacy) == 0
    assert not (legacy / "where_kitchen.png").exists() and (legacy / outdir.MARKER).is_file()
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "session.json").write_text("{}")  # one of our names is not enough
    capsys.readouterr()
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, theirs) == 2
    assert "is not an earlier output of map-session or complete" in one_error_line(capsys.readouterr().err)
    assert sorted(p.name for p in theirs.iterdir()) == ["session.json"]


def test_unwritable_out_is_named_before_any_work(synthetic_home, checkpoint, tmp_path, capsys, monkeypatch):  # noqa: F811
    out = tmp_path / "out"
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, out) == 0
    before = _files(out)
    refuse_writes_to(monkeypatch, out)  # as a read-only folder looks to a user who is not root
    capsys.readouterr()
    cases = [
        (["query", str(out), "--where", "kitchen"], "the folder is not writable"),
        (["export", str(out)], "the folder is not writable"),
    ]
    for argv, fragment in cases:
        assert main(argv) == 2
        line = one_error_line(capsys.readouterr().err)
        assert fragment in line and str(out) in line
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, out) == 2
    assert "is not writable" in one_error_line(capsys.readouterr().err)
    assert _files(out) == before
    parent = tmp_path / "locked"
    parent.mkdir()
    refuse_writes_to(monkeypatch, parent)
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, parent / "new") == 2
    assert f"{parent} is not writable" in one_error_line(capsys.readouterr().err)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders; the check is tested above with access")
def test_read_only_out_for_real(synthetic_home, checkpoint, tmp_path, capsys):  # noqa: F811
    out = tmp_path / "out"
    assert map_session(synthetic_home.session, synthetic_home.map, checkpoint, out) == 0
    out.chmod(0o555)
    try:
        capsys.readouterr()
        assert main(["query", str(out), "--where", "kitchen"]) == 2
        assert "not writable" in one_error_line(capsys.readouterr().err)
    finally:
        out.chmod(0o755)


@pytest.mark.parametrize("exchange", [True, False], ids=["one-rename-exchange", "rename-aside"])
def test_replace_dir(tmp_path, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr(io, "_exchange", lambda a, b: False)
    dst = tmp_path / "result"
    for generation in range(3):
        with io.atomic_dir(dst) as tmp:
            (tmp / f"file{generation}").write_text(str(generation))
        assert sorted(p.name for p in dst.iterdir()) == [f"file{generation}"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]  # nothing left beside it
    with pytest.raises(RuntimeError):
        with io.atomic_dir(dst) as tmp:
            (tmp / "half").write_text("x")
            raise RuntimeError("the writer fails")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"] and (dst / "file2").is_file()


def test_stale_temporaries_of_live_writers_are_kept(tmp_path):
    dst = tmp_path / "result"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_tmp = tmp_path / f".result.{int(dead.stdout)}.abc.tmp"
    live_tmp = tmp_path / f".result.{os.getpid()}.def.tmp"
    dead_tmp.mkdir()
    live_tmp.mkdir()
    other = tmp_path / ".result2.1.x.tmp"  # another path's temporary
    other.write_text("x")
    assert io.remove_stale_temporaries(dst) == [dead_tmp]
    assert live_tmp.exists() and other.exists()


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_written_files_follow_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        io.write_text(tmp_path / "a.txt", "x")
        with io.atomic_dir(tmp_path / "folder") as tmp:
            io.write_json(tmp / "b.json", {})
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o666 & ~umask
    assert (tmp_path / "folder").stat().st_mode & 0o777 == 0o777 & ~umask
    assert (tmp_path / "folder" / "b.json").stat().st_mode & 0o777 == 0o666 & ~umask
