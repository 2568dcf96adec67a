"""What a user sees on the terminal besides results: warnings as one line each.

Python prints a warning as ``path:line: Category: message`` followed by the source line that
issued it (``smap = build_semantic_map(...``), which tells a user nothing. Our warnings already
name the file and the count (``room1dk5: 3 of 196 image observations lie more than 0.5 m from
the home's free space ... and were skipped``), so the commands and the stages print just that:
``<program>: warning: <message>``, on one line, to stderr.
"""

from __future__ import annotations

import sys
import warnings

__all__ = ["one_line_warnings", "warning_line"]


def warning_line(program: str, message: Warning | str) -> str:
    """``"<program>: warning: <message>"`` with the message's line breaks and runs of spaces joined."""
    return f"{program}: warning: {' '.join(str(message).split())}"


def one_line_warnings(program: str) -> None:
    """Print every warning shown from now on as :func:`warning_line` on stderr (no source echo)."""

    def show(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ARG001 - warnings' API
        print(warning_line(program, message), file=file if file is not None else sys.stderr)

    warnings.showwarning = show
