"""Output folders the session commands own: checked before any work, swapped in whole.

``map-session``, ``complete``, ``evaluate`` and ``import-bag`` write a whole folder ``OUT``. They build it in a
temporary sibling and swap it into place with one rename (:func:`spcomapgan.core.io.replace_dir`),
so a crash or a kill leaves the previous result or the new one, never a mix; ``query --where``
and ``export`` add files to an existing result, each file atomically.

``OUT`` is ours to replace only when it is absent, an empty folder, or an earlier output of
these commands: such a folder carries :data:`MARKER`. Anything else is refused before the work
starts, so a user's folder is never emptied by a mistyped ``--out``.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Callable, Iterator, Sequence

from spcomapgan.core import io

MARKER = ".spcomapgan-output.json"
# the commands whose folders hold a semantic map (query, export read either)
MAP_COMMANDS = ("map-session", "complete")


def _marker_command(out: Path) -> str | None:
    try:
        record = json.loads((out / MARKER).read_text())
    except (OSError, ValueError):
        return None
    return record.get("command") if isinstance(record, dict) else None


def _nearest_existing(out: Path) -> Path:
    return next(p for p in (out, *out.parents) if p.exists() or p.is_symlink())


def check_out_dir(out_dir: str | Path, commands: Sequence[str] = MAP_COMMANDS, legacy: Sequence[str] = (),
                  flag: str = "--out", owned_by: Callable[[Path], bool] | None = None) -> None:
    """Refuse, before any work, an ``OUT`` whose files are not ours to replace, or that cannot be written.

    ``OUT`` may be absent (its nearest existing parent must be a writable folder), an empty
    folder, or an earlier output of one of ``commands`` (its :data:`MARKER` says which; a folder
    holding every file of ``legacy`` counts too: outputs written before the marker existed).
    The folder and its parent must be writable (the swap renames in the parent and empties the old
    folder; ``owned_by(out)``, when given, recognises such outputs in a command's own way).
    Raises ``ValueError`` naming the folder.
    """
    out = Path(out_dir)
    existing = _nearest_existing(out)
    if not existing.is_dir():
        raise ValueError(f"{flag} {out}: {existing} exists and is not a folder")
    if existing == out:
        owned = (_marker_command(out) in commands or (legacy and all((out / n).is_file() for n in legacy))
                 or (owned_by is not None and owned_by(out)))
        if not owned and any(out.iterdir()):
            raise ValueError(f"{flag} {out}: the folder exists, is not empty and is not an earlier output of "
                             f"{' or '.join(commands)} (no {MARKER}); choose a new folder or empty it")
        for folder in (out, out.resolve().parent):
            if not os.access(folder, os.W_OK | os.X_OK):
                raise ValueError(f"{flag} {out}: {folder} is not writable")
    elif not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {out}: {existing} is not writable")


def check_writable_result(out_dir: str | Path, flag: str = "OUT_DIR") -> Path:
    """An existing result folder that files can be added to (``query --where``, ``export``), checked before work."""
    out = Path(out_dir)
    if not out.is_dir():
        raise FileNotFoundError(f"{flag} {out}: no such folder")
    if not os.access(out, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {out}: the folder is not writable, so nothing can be added to it")
    return out


@contextlib.contextmanager
def owned_dir(out_dir: str | Path, command: str) -> Iterator[Path]:
    """Yield a temporary folder, marked as ``command``'s output, that replaces ``out_dir`` in one rename on success."""
    with io.atomic_dir(out_dir) as tmp:
        io.write_json(tmp / MARKER, {"command": command, "written_by": "spcomapgan",
                                     "note": "this folder is replaced as a whole by the next run with the same --out"})
        yield tmp
