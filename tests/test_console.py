"""Warnings a user sees are one line each, naming the file and the count, without Python's source echo."""

from __future__ import annotations

import subprocess
import sys

from test_cli_session import checkpoint, map_session, sigverse  # noqa: F401  (fixtures)

from spcomapgan.core.console import warning_line


def test_warning_line_joins_lines_and_spaces():
    assert warning_line("stage rasterise", "skipped 2 bad plan(s);\n  see skipped.csv") == \
        "stage rasterise: warning: skipped 2 bad plan(s); see skipped.csv"


def test_a_warning_in_a_fresh_process_is_one_line_without_its_source():
    code = ("import warnings\nfrom spcomapgan.core.console import one_line_warnings\n"
            "one_line_warnings('spcomapgan map-session')\n"
            "warnings.warn('home: 3 of 196 image observations lie more than 0.5 m away\\nand were skipped')\n")
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stderr
    assert err == "spcomapgan map-session: warning: home: 3 of 196 image observations lie more than 0.5 m away " \
                  "and were skipped\n"


def test_map_session_prints_a_skipped_observation_as_one_line(sigverse, checkpoint, tmp_path, capsys):
    session_dir, map_yaml = sigverse
    assert map_session(session_dir, map_yaml, checkpoint, tmp_path / "out", "--method", "spcoa") == 0
    err = capsys.readouterr().err.splitlines()
    warned = [ln for ln in err if ": warning: " in ln]
    assert warned, err  # room1dk5 on the smoke model's 32 x 32 grid drops a few image observations
    for line in warned:
        assert line.startswith("spcomapgan map-session: warning: ") and "observations" in line and "room1dk5" in line
    assert not any("UserWarning" in ln or "build_semantic_map(" in ln for ln in err), err
