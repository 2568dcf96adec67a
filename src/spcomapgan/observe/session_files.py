"""Reading recorded-session files: errors that name file, row and field; the SpCoMapping layout.

The one reader of the SpCoMapping data set's folders (Katsumata et al.; the SIGVerse sessions),
used by the feature bank (:class:`spcomapgan.observe.features.BankFeatures`) and by the session
reader (:func:`spcomapgan.sessions.session.read_spcomapping`), so both see the same rows.

Layout of one folder (:func:`read_spcomapping_files`):

* ``Ft.csv``: one line per image, K comma-separated numbers (205 Places205 probabilities; a
  trailing comma is allowed); finite and ``>= 0``.
* ``Xtx.csv`` / ``Xty.csv``: one number per line, the position (metres, map frame) of each
  ``Ft`` row.
* ``St.csv``: ONE line of M comma-separated words (trailing comma allowed; an empty word is an
  error).
* ``StXtx.csv`` / ``StXty.csv``: one number per line, where each word was said.
* optional ``pose_<k>.csv`` / ``word_<k>.csv`` (both kinds or neither): their line counts split
  the ``Ft`` and ``St`` rows into trials k (concatenated in increasing k); without them
  everything is trial 0. Where ``word_<k>.csv`` differs from its ``St`` slice, or the x, y of
  ``pose_<k>.csv`` from its ``Xt`` slice by more than a micrometre, a :class:`SessionWarning`
  says where.

A line count ignores trailing blank lines (an editor's extra newline); a blank line inside a
file is an error. Bad input raises :class:`SessionError` naming the file (``"room1dk5/Ft.csv"``:
folder and file name), the 1-based row and the field. The parsing helpers (:func:`read_text`,
:func:`split_values`, :func:`to_float`, ...) are shared with the own CSV session format of
:mod:`spcomapgan.sessions.session`.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "SPCOMAPPING_FILES",
    "SessionError",
    "SessionWarning",
    "SpcomappingFiles",
    "check_nonnegative",
    "display_name",
    "length_mismatch",
    "read_matrix",
    "read_spcomapping_files",
    "read_text",
    "split_values",
    "text_lines",
    "to_float",
    "value_fields",
]

SPCOMAPPING_FILES = ("Ft.csv", "Xtx.csv", "Xty.csv", "St.csv", "StXtx.csv", "StXty.csv")
# pose files are written with ~12 significant digits, Xtx/Xty with 19: agreement to a micrometre
# means the trial split lines up; anything worse means rows are shifted.
POSE_TOLERANCE_M = 1e-6


class SessionError(ValueError):
    """A session that cannot be read. ``source`` names the file, ``row`` its 1-based line."""

    def __init__(self, source, reason, row=None, field=None):
        self.source = str(source)
        self.reason = str(reason)
        self.row = None if row is None else int(row)
        self.field = None if field is None else str(field)
        where = self.source
        if self.row is not None:
            where += f" row {self.row}"
        if self.field is not None:
            where += f", field '{self.field}'"
        super().__init__(f"{where}: {self.reason}")


class SessionWarning(UserWarning):
    """A session that can be read but whose files disagree with each other somewhere."""


# ---------------------------------------------------------------------------------------------
# parsing helpers (each raises SessionError with file, row, field)


def display_name(root: Path, name: str) -> str:
    """``"room1dk5/Ft.csv"``: the folder name plus the file name, how messages name a file."""
    # what a user recognises, without the noise of an absolute path
    return f"{root.name}/{name}" if root.name else name


def read_text(path: Path, display: str) -> str:
    """The UTF-8 text of ``path`` (a leading byte-order mark dropped)."""
    if not path.is_file():
        raise SessionError(display, "required file is missing")
    try:
        # utf-8-sig: spreadsheet programs put a byte-order mark in front of the header
        return path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SessionError(display, f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def text_lines(text: str) -> list[str]:
    """Lines of a file, without trailing blank lines (an editor's extra newline at the end)."""
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    return lines


def split_values(line: str) -> list[str]:
    """Comma-separated fields of one line; the SpCoMapping writer ends lines with a comma."""
    fields = line.split(",")
    if fields[-1].strip() == "":
        fields.pop()
    return fields


def to_float(tokens: np.ndarray, display: str, rows: np.ndarray, fields: Sequence[str]) -> np.ndarray:
    """(n, k) strings -> (n, k) float64, finite; ``rows`` (n,) 1-based lines, ``fields`` (k,) names."""
    try:
        values = tokens.astype(np.float64)
    except ValueError:
        # slow path only to find the offending cell for the message
        for (r, c), tok in np.ndenumerate(tokens):
            try:
                float(tok)
            except ValueError:
                raise SessionError(display, f"not a number: {str(tok).strip()!r}", row=rows[r], field=fields[c]) from None
        raise
    bad = ~np.isfinite(values)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise SessionError(display, f"{values[r, c]} is not a finite number", row=rows[r], field=fields[c])
    return values


def value_fields(k: int) -> list[str]:
    """Field names ``"value 1" .. "value k"`` of a row of k numbers."""
    return [f"value {j + 1}" for j in range(k)]


def read_matrix(path: Path, display: str, ncols: int | None, fields: Sequence[str] | None = None) -> np.ndarray:
    """A headerless numeric CSV with the same number of values on every line -> (n, k) float64.

    ``ncols`` None: k is taken from the first line. Blank lines inside the file are errors.
    """
    rows = [split_values(line) for line in text_lines(read_text(path, display))]
    if not rows:
        return np.zeros((0, ncols or 0), dtype=np.float64)
    counts = np.fromiter((len(r) for r in rows), dtype=np.int64, count=len(rows))
    k = int(counts[0]) if ncols is None else ncols
    if k == 0:
        raise SessionError(display, "empty line", row=1)
    bad = np.flatnonzero(counts != k)
    if bad.size:
        r = int(bad[0])
        what = "empty line" if counts[r] == 0 else f"{counts[r]} values"
        ref = "" if ncols is not None else " (as on row 1)"
        raise SessionError(display, f"{what}, expected {k}{ref}", row=r + 1)
    lines = np.arange(1, len(rows) + 1)
    return to_float(np.array(rows, dtype=str), display, lines, fields or value_fields(k))


def check_nonnegative(features: np.ndarray, display: str, rows: np.ndarray) -> None:
    """Raise at the first negative entry of ``features`` (n, k); ``rows`` (n,) its 1-based lines."""
    neg = features < 0
    if neg.any():
        r, c = np.argwhere(neg)[0]
        raise SessionError(display, f"negative feature {features[r, c]} (features must be >= 0)",
                           row=rows[r], field=f"value {c + 1}")


def length_mismatch(display: str, name: str, n: int, ref: str, n_ref: int) -> SessionError:
    """The error for file ``name`` with ``n`` rows where ``ref`` has ``n_ref`` (line by line)."""
    row = min(n, n_ref) + 1
    what = "extra row" if n > n_ref else "missing"
    return SessionError(display, f"{what} ({name} has {n} rows, {ref} has {n_ref}; they must match line by line)",
                        row=row)


# ---------------------------------------------------------------------------------------------
# SpCoMapping layout


@dataclass(frozen=True, eq=False)
class SpcomappingFiles:
    """The rows of one SpCoMapping folder, in file order (arrays float64 metres / int64)."""

    root: Path  # the folder
    features: np.ndarray  # (N, K) float64 >= 0: the Ft.csv rows
    image_xy: np.ndarray  # (N, 2) float64 metres, map frame: Xtx.csv, Xty.csv
    image_trial: np.ndarray  # (N,) int64 trial of each Ft row
    words: list[str]  # (M,) the St.csv words
    word_xy: np.ndarray  # (M, 2) float64 metres, map frame: StXtx.csv, StXty.csv
    word_trial: np.ndarray  # (M,) int64 trial of each word
    display: dict[str, str]  # file name -> how messages name it ("room1dk5/Ft.csv")


def _trial_files(root: Path, prefix: str) -> dict[int, Path]:
    """``{k: path}`` of the ``<prefix>_<k>.csv`` files in ``root``, by increasing k."""
    pattern = re.compile(rf"{prefix}_(\d+)\.csv")
    found: dict[int, Path] = {}
    for path in sorted(root.iterdir()):
        m = pattern.fullmatch(path.name)
        if m and path.is_file():
            k = int(m.group(1))
            if k in found:
                raise SessionError(display_name(root, path.name), f"same trial {k} as {found[k].name}")
            found[k] = path
    return dict(sorted(found.items()))


def _split_trials(root: Path, files: dict[int, Path], total: int, total_file: str) -> np.ndarray:
    """(total,) int64 trial of each row: trial k owns the next ``lines(prefix_k.csv)`` rows."""
    ks = np.array(list(files), dtype=np.int64)
    counts = np.array([len(text_lines(read_text(p, display_name(root, p.name)))) for p in files.values()],
                      dtype=np.int64)
    if counts.sum() != total:
        names = " + ".join(p.name for p in files.values())
        nums = " + ".join(str(c) for c in counts)
        raise SessionError(display_name(root, total_file),
                           f"{total} rows, but {names} have {nums} = {counts.sum()} lines (trials must add up)")
    return np.repeat(ks, counts)


def _read_words(path: Path, display: str) -> list[str]:
    """The words of St.csv: one line, comma-separated, none empty."""
    lines = text_lines(read_text(path, display))
    if not lines:
        return []
    if len(lines) > 1:
        raise SessionError(display, "St.csv must be ONE line of comma-separated words", row=2)
    words = [w.strip() for w in split_values(lines[0])]
    empty = [j for j, w in enumerate(words) if not w]
    if empty:
        raise SessionError(display, "empty word", row=1, field=f"word {empty[0] + 1}")
    return words


def _read_positions(root: Path, display: dict[str, str], names: tuple[str, str], of: str, n: int) -> np.ndarray:
    """``(n, 2)`` x, y from two one-number-per-line files, whose lengths must equal ``n`` rows of ``of``."""
    xy = np.zeros((n, 2))
    for c, name in enumerate(names):
        col = read_matrix(root / name, display[name], 1, ["xy"[c]])[:, 0]
        if len(col) != n:
            raise length_mismatch(display[name], name, len(col), of, n)
        xy[:, c] = col
    return xy


def _cross_check_words(path: Path, display: str, words: list[str], rows: np.ndarray) -> None:
    """Warn at the first line of ``word_<k>.csv`` that differs from its St.csv word (``rows``: 0-based)."""
    got = [w.strip() for w in text_lines(read_text(path, display))]
    for j, (a, r) in enumerate(zip(got, rows)):
        if a != words[r]:
            warnings.warn(f"{display} line {j + 1}: {a!r}, but St.csv word {r + 1} (the same utterance) is "
                          f"{words[r]!r}", SessionWarning, stacklevel=3)
            return


def _cross_check_poses(k: int, path: Path, display: str, image_xy: np.ndarray, rows: np.ndarray) -> None:
    """Warn at the first line of ``pose_<k>.csv`` whose x, y differ from its Xtx/Xty row (``rows``: 0-based)."""
    try:
        pose = read_matrix(path, display, None)
    except SessionError as exc:
        warnings.warn(f"cannot cross-check trial {k} positions: {exc}", SessionWarning, stacklevel=3)
        return
    if pose.shape[1] < 2:
        warnings.warn(f"{display}: fewer than 2 columns, cannot cross-check positions", SessionWarning, stacklevel=3)
        return
    off = np.abs(pose[:, :2] - image_xy[rows]).max(axis=1) > POSE_TOLERANCE_M
    if off.any():
        j = int(np.argmax(off))
        warnings.warn(f"{display} line {j + 1}: position {pose[j, :2].tolist()} differs from Xtx/Xty row "
                      f"{rows[j] + 1} {image_xy[rows[j]].tolist()}", SessionWarning, stacklevel=3)


def read_spcomapping_files(root) -> SpcomappingFiles:
    """Every row of a SpCoMapping folder (layout in the module docstring), with its trial.

    Image rows = ``Ft`` rows (N, K=205 for the published data) at (``Xtx``, ``Xty``); word rows
    = ``St`` words at (``StXtx``, ``StXty``). Raises :class:`SessionError` for a missing folder
    or file and for malformed rows; an empty folder's files give N = M = 0 (the caller decides
    whether that is an error).
    """
    root = Path(root)
    if not root.is_dir():
        raise SessionError(str(root), "session folder not found")
    display = {name: display_name(root, name) for name in SPCOMAPPING_FILES}
    features = read_matrix(root / "Ft.csv", display["Ft.csv"], None)
    n = features.shape[0]
    check_nonnegative(features, display["Ft.csv"], np.arange(1, n + 1))
    image_xy = _read_positions(root, display, ("Xtx.csv", "Xty.csv"), "Ft.csv", n)

    words = _read_words(root / "St.csv", display["St.csv"])
    m = len(words)
    word_xy = _read_positions(root, display, ("StXtx.csv", "StXty.csv"), "St.csv (words)", m)

    pose_files, word_files = _trial_files(root, "pose"), _trial_files(root, "word")
    if bool(pose_files) != bool(word_files):
        have, lack = ("pose", "word") if pose_files else ("word", "pose")
        raise SessionError(str(root), f"found {have}_<k>.csv but no {lack}_<k>.csv: cannot split both kinds into trials")
    if pose_files:
        image_trial = _split_trials(root, pose_files, n, "Ft.csv")
        word_trial = _split_trials(root, word_files, m, "St.csv")
        for k, path in word_files.items():
            _cross_check_words(path, display_name(root, path.name), words, np.flatnonzero(word_trial == k))
        for k, path in pose_files.items():
            _cross_check_poses(k, path, display_name(root, path.name), image_xy, np.flatnonzero(image_trial == k))
    else:
        image_trial = np.zeros(n, dtype=np.int64)
        word_trial = np.zeros(m, dtype=np.int64)
    return SpcomappingFiles(root=root, features=features, image_xy=image_xy, image_trial=image_trial, words=words,
                            word_xy=word_xy, word_trial=word_trial, display=display)
