"""The CLI imports only what a command needs (issue #14 item 6).

Each command runs in a fresh interpreter through :func:`spcomapgan.cli.main`, which then prints the heavy
packages left in ``sys.modules``: ``compose``, ``query`` (both forms), ``export`` and ``map-session`` must
import none of torch, Lightning and scikit-learn (``query`` took about 2.5 s with them, 0.5 s without;
``map-session`` runs the generator in numpy, ``completion/numpy_unet.py``, and counts words without
``CountVectorizer``, ``observe/counting.py``). The map they answer from is a real map-session output: the
synthetic two-room home (``synthetic_home`` of ``test_cli_session.py``) mapped with the smoke checkpoint.
"""

from __future__ import annotations

import ast
import csv
import shutil
import subprocess
import sys

import pytest
from conftest import ROOT
from test_cli_session import synthetic_home  # noqa: F401  (the fixture: the two-room home on disk)
from test_session_mapping import smoke_checkpoint_path, xy_of

CONF = str(ROOT / "conf")
HEAVY = ("torch", "lightning", "lightning_fabric", "pytorch_lightning", "sklearn")
PROBE = ("import sys; from spcomapgan.cli import main; rc = main({argv!r}); "
         "roots = {{m.split('.')[0] for m in sys.modules}}; "
         "print('HEAVY', sorted(roots & set({heavy!r}))); raise SystemExit(rc)")


def heavy_imports(argv: list[str]) -> tuple[list[str], str]:
    """Run ``spcomapgan ARGV`` in a fresh interpreter: the heavy packages it imported, and its stdout."""
    proc = subprocess.run([sys.executable, "-c", PROBE.format(argv=[str(a) for a in argv], heavy=HEAVY)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    marks = [ln for ln in proc.stdout.splitlines() if ln.startswith("HEAVY ")]
    assert len(marks) == 1, proc.stdout
    return ast.literal_eval(marks[0][len("HEAVY "):]), proc.stdout


@pytest.fixture(scope="module")
def mapped(synthetic_home, tmp_path_factory):  # noqa: F811  (the fixture imported above)
    """``(OUT_DIR, positions CSV, heavy imports of the map-session that wrote OUT_DIR)``."""
    home = synthetic_home
    out = tmp_path_factory.mktemp("startup") / "out"
    heavy, _ = heavy_imports(["map-session", home.session, "--map", home.map, "--checkpoint",
                              smoke_checkpoint_path(tmp_path_factory), "--out", out, "--conf", CONF,
                              "-o", "experiment=smoke", "-q"])
    positions = out.parent / "positions.csv"
    with positions.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "y"])
        w.writerows(xy_of(home.occ_map, [30, 30], [30, 90]).tolist())  # one point in each room
    return out, positions, heavy


def test_map_session_imports_no_torch_lightning_sklearn(mapped):
    out, _, heavy = mapped
    assert heavy == [], f"spcomapgan map-session imported {heavy}"
    assert (out / "semantic_map.npz").is_file()  # the command did its work


@pytest.mark.parametrize("command", ["compose", "query --positions", "query --where", "export",
                                     "export --keepout"])
def test_light_commands_import_no_torch_lightning_sklearn(mapped, tmp_path, command):
    src, positions, _ = mapped
    out = tmp_path / "out"
    shutil.copytree(src, out)
    argv, expect = {
        "compose": (["compose", "--print", "--conf", CONF], "infer:"),
        "query --positions": (["query", out, "--positions", positions], "x,y,place_name,answer_from,heard_m,word_1,p_1"),
        "query --where": (["query", out, "--where", "restroom"], f"wrote {out / 'where_restroom.png'}"),
        "export": (["export", out], "semantic_regions.yaml"),
        "export --keepout": (["export", out, "--keepout", "bathroom"], "keepout_mask.yaml"),
    }[command]
    heavy, stdout = heavy_imports(argv)
    assert expect in stdout  # the command did its work
    assert heavy == [], f"spcomapgan {command} imported {heavy}"
