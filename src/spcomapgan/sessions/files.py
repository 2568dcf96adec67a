"""Small readers shared by the session commands (no torch): point CSVs and file hashes."""

from __future__ import annotations

import csv
import hashlib
import math
from pathlib import Path
from typing import Sequence

import numpy as np

# a coordinate farther than this from the map frame's origin is a typo (the Earth is 1.3e7 m across)
MAX_POSITION_M = 1e9


def file_sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes, read in 1 MiB chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_point_rows(path: str | Path, columns: Sequence[str], option: str,
                    header_help: str) -> tuple[np.ndarray, list[dict[str, str]], list[int]]:
    """The rows of a CSV whose header names ``x``, ``y`` (metres, map frame) and ``columns``.

    Columns in any order, names case-insensitive, other columns ignored, blank lines skipped.

    Returns:
        ``(N, 2)`` float64 positions, per row ``{column: text}`` for ``columns``, and the file's
        line number of each row (for messages).

    Raises:
        FileNotFoundError: ``option`` (the command-line flag) and the path.
        ValueError: naming the file and row: not UTF-8, empty, a missing column (``header_help``
            says what the header must name), a row of another length, a coordinate that is not a
            finite number.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise FileNotFoundError(f"{option} {path}: file not found") from None
    except IsADirectoryError:
        raise ValueError(f"{option} {path}: a folder, not a CSV file") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a UTF-8 text file ({exc})") from None
    wanted = ["x", "y", *columns]
    reader = csv.reader(text.splitlines())
    header: list[str] | None = None
    cols: list[int] = []
    xy, extra, lines = [], [], []
    for fields in reader:
        line = reader.line_num
        if not any(f.strip() for f in fields):
            continue
        if header is None:
            header = [f.strip().lower() for f in fields]
            missing = [c for c in wanted if c not in header]
            if missing:
                raise ValueError(f"{path} row {line}: missing column(s) {missing} ({header_help})")
            cols = [header.index(c) for c in wanted]
            continue
        if len(fields) != len(header):
            raise ValueError(f"{path} row {line}: {len(fields)} fields, but the header has {len(header)}")
        row = []
        for name, k in zip(("x", "y"), cols[:2]):
            try:
                v = float(fields[k])
            except ValueError:
                v = float("nan")
            if not math.isfinite(v):
                raise ValueError(f"{path} row {line}, field '{name}': expected a finite number, got {fields[k]!r}")
            if abs(v) > MAX_POSITION_M:
                raise ValueError(f"{path} row {line}, field '{name}': {v:g} m is not a position in a home's map "
                                 f"frame (more than {MAX_POSITION_M:g} m from its origin)")
            row.append(v)
        xy.append(row)
        extra.append({c: fields[k] for c, k in zip(columns, cols[2:])})
        lines.append(line)
    if header is None:
        raise ValueError(f"{path}: empty file (expected a header {','.join(wanted)} and one row per position)")
    return np.asarray(xy, dtype=np.float64).reshape(-1, 2), extra, lines
