"""Recorded robot sessions: where images were taken (with their features) and where words were heard.

A :class:`Session` holds two sets of observations in the map frame (metres):

* image rows: ``image_xy`` (N, 2) with ``features`` (N, K) (non-negative, e.g. scene-classifier
  probabilities; a row of zeros means "no image") and ``image_trial`` (N,);
* word rows: ``word_xy`` (M, 2) with ``utterances`` (M strings: a word or a sentence, any
  vocabulary) and ``word_trial`` (M,).

Every row remembers the file and 1-based line its position came from, so that later checks that
need the map (off-map positions, occupied cells) can say ``session.where("image", i)`` ->
``"room1dk5/Xtx.csv row 12"``. Bad input raises :class:`~spcomapgan.observe.session_files.SessionError`
naming the file, the row (1-based line number in that file) and the field.

Two on-disk formats are read; :func:`read_session` tells them apart.

SpCoMapping data set (``fmt="spcomapping"``; Katsumata et al.)
    ``Ft.csv`` one line per image, K comma-separated numbers (205 Places205 probabilities; a
    trailing comma is allowed), ``Xtx.csv`` / ``Xty.csv`` one number per line (the position of
    each ``Ft`` row), ``St.csv`` one line of M comma-separated words (trailing comma allowed),
    ``StXtx.csv`` / ``StXty.csv`` one number per line (where each word was said). Optional
    ``pose_<k>.csv`` / ``word_<k>.csv``: their line counts split the ``Ft`` and ``St`` rows into
    trials k (concatenated in increasing k); without them everything is trial 0. The files are
    parsed by :func:`spcomapgan.observe.session_files.read_spcomapping_files`, the reader the
    feature bank uses too.

Own format (``fmt="csv"``), for sessions recorded with other robots
    A folder with two files, one record per time step of the robot:

    ``observations.csv``
        UTF-8 CSV with a header line. Required columns ``x``, ``y``, ``words``; optional column
        ``trial``; other columns are ignored; column order is free. ``x``, ``y``: the robot's
        position in metres in the map frame (the frame of the occupancy map the session is
        mapped onto). ``words``: what was said at that step, a word or a sentence, may be empty;
        fields containing commas, quotes or line breaks must be quoted the usual CSV way
        (``"in the kitchen, by the sink"``, a quote inside written ``""``). ``trial``: an integer
        (a recording run); without the column every row is trial 0. Blank lines are skipped.
    ``features.npy`` or ``features.csv`` (exactly one of them)
        The image feature of each ``observations.csv`` record, in the same order (record i <->
        feature row i). ``features.npy``: a 2-D float array of shape (N, K), N = number of
        records. ``features.csv``: no header, exactly N lines, each K comma-separated numbers
        (a trailing comma is allowed) or EMPTY (no image at that step, read as zeros; an empty
        last line means the file ends with a blank line). Features must be finite, >= 0 and at
        most :data:`MAX_FEATURE`; positions within :data:`MAX_POSITION_M` of the map frame's origin.

    A record whose features are not all zero is an image row (at its ``x``, ``y``); a record with
    non-empty ``words`` is a word row; a record can be both, or neither (ignored).

    Example ``observations.csv``::

        x,y,words,trial
        0.50,-1.25,kitchen,0
        0.82,-1.10,"this is the kitchen, next to the fridge",0
        1.40,-0.75,,1

    :func:`write_csv_session` writes this format (``features.npy``, float64) from any session.
"""

from __future__ import annotations

import csv
import io as _stdio
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from spcomapgan.core import io
from spcomapgan.observe.session_files import (
    SPCOMAPPING_FILES,
    SessionError,
    check_nonnegative,
    display_name,
    length_mismatch,
    read_spcomapping_files,
    read_text,
    split_values,
    to_float,
    value_fields,
)

FORMATS = ("spcomapping", "csv", "spcotmhp")  # spcotmhp: a taught home (sessions.taught_homes)
KINDS = ("image", "word")
OBSERVATIONS = "observations.csv"
FEATURES_NPY = "features.npy"
FEATURES_CSV = "features.csv"
# Sane values, checked when a session is read (naming the file and row) so that nothing overflows later:
# features are probabilities or scores, counted as floor(count_scale x value) per image (an int64), and
# positions are metres in the map frame (the Earth is 1.3e7 m across).
MAX_FEATURE = 1e6
MAX_POSITION_M = 1e9


@dataclass(eq=False)
class Origin:
    """Where a kind's rows came from: one file (display name) and a 1-based line per row.

    ``origin[i]`` -> ``("room1dk5/Xtx.csv", 12)``; ``len(origin)`` = number of rows.
    """

    file: str
    rows: np.ndarray  # (n,) int64, 1-based line numbers in ``file``

    def __post_init__(self) -> None:
        self.rows = np.asarray(self.rows, dtype=np.int64).reshape(-1)

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, i: int) -> tuple[str, int]:
        return self.file, int(self.rows[i])

    def take(self, index: np.ndarray) -> "Origin":
        return Origin(self.file, self.rows[index])


def _points(xy, name: str) -> np.ndarray:
    arr = np.asarray(xy, dtype=np.float64)
    if arr.size == 0:
        return arr.reshape(0, 2)  # [] and np.zeros((0, 2)) alike
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"Session.{name} must have shape (n, 2), got {arr.shape}")
    return arr


@dataclass(eq=False)
class Session:
    """One recorded session (see the module docstring). Arrays are float64 metres / int64."""

    image_xy: np.ndarray  # (N, 2) float64 metres, map frame: where each image was taken
    features: np.ndarray  # (N, K) float64 >= 0; a row of zeros = no image
    image_trial: np.ndarray  # (N,) int64
    word_xy: np.ndarray  # (M, 2) float64 metres, map frame: where each utterance was heard
    utterances: list[str]  # (M,) a word or a sentence each
    word_trial: np.ndarray  # (M,) int64
    image_origin: Origin  # (N,) file + 1-based line of each image row's position
    word_origin: Origin  # (M,) file + 1-based line of each word row's position
    source: str  # the session folder
    fmt: str  # "spcomapping" or "csv"

    def __post_init__(self) -> None:
        # A Session built by hand (tests, other robots' converters) gets the same guarantees as
        # a read one, so that downstream code can rely on shapes and dtypes.
        self.image_xy = _points(self.image_xy, "image_xy")
        self.word_xy = _points(self.word_xy, "word_xy")
        self.features = np.asarray(self.features, dtype=np.float64)
        if self.features.ndim != 2:
            raise ValueError(f"Session.features must be 2-D (N, K), got shape {self.features.shape}")
        self.image_trial = np.asarray(self.image_trial, dtype=np.int64).reshape(-1)
        self.word_trial = np.asarray(self.word_trial, dtype=np.int64).reshape(-1)
        self.utterances = [str(u) for u in self.utterances]
        n, m = len(self.image_xy), len(self.word_xy)
        for name, length, want in (("features", len(self.features), n), ("image_trial", len(self.image_trial), n),
                                   ("image_origin", len(self.image_origin), n), ("utterances", len(self.utterances), m),
                                   ("word_trial", len(self.word_trial), m), ("word_origin", len(self.word_origin), m)):
            if length != want:
                raise ValueError(f"Session.{name} has {length} rows, expected {want}")
        if self.fmt not in FORMATS:
            raise ValueError(f"Session.fmt must be one of {FORMATS}, got {self.fmt!r}")

    @property
    def trials(self) -> list[int]:
        """Sorted trial ids that have at least one image or word row."""
        return np.union1d(self.image_trial, self.word_trial).astype(np.int64).tolist()

    @property
    def n_features(self) -> int:
        """K, the length of a feature vector."""
        return int(self.features.shape[1])

    def select_trials(self, trials: Iterable[int] | int) -> "Session":
        """The rows of the given trials (any order; row order kept). Unknown trial -> SessionError."""
        wanted = _as_trial_list(trials, self.source)
        available = self.trials
        unknown = sorted(set(wanted) - set(available))
        if unknown:
            raise SessionError(self.source, f"trial(s) {unknown} not in the session; available trials: {available}",
                               field="trial")
        if not wanted:
            raise SessionError(self.source, f"no trials selected; available trials: {available}", field="trial")
        keep_i = np.flatnonzero(np.isin(self.image_trial, wanted))
        keep_w = np.flatnonzero(np.isin(self.word_trial, wanted))
        return Session(
            image_xy=self.image_xy[keep_i], features=self.features[keep_i], image_trial=self.image_trial[keep_i],
            word_xy=self.word_xy[keep_w], utterances=[self.utterances[j] for j in keep_w],
            word_trial=self.word_trial[keep_w], image_origin=self.image_origin.take(keep_i),
            word_origin=self.word_origin.take(keep_w), source=self.source, fmt=self.fmt)

    def where(self, kind: str, i: int) -> str:
        """``"room1dk5/Xtx.csv row 12"``: the file and line of row ``i`` of ``kind`` ("image"/"word")."""
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
        file, row = (self.image_origin if kind == "image" else self.word_origin)[i]
        return f"{file} row {row}"


# ---------------------------------------------------------------------------------------------
# helpers


def _check_feature_range(features: np.ndarray, display: str, rows: np.ndarray, record_rows=None) -> None:
    """Refuse, naming the file and row, a feature above :data:`MAX_FEATURE` (``1e300`` overflowed the counts).

    ``record_rows``: the observations.csv line of each row, said too where the file has no lines (.npy).
    """
    big = features > MAX_FEATURE
    if big.any():
        r, c = np.argwhere(big)[0]
        record = "" if record_rows is None else f" ({OBSERVATIONS} row {record_rows[r]})"
        raise SessionError(display, f"feature {features[r, c]:g} is too large{record}: at most {MAX_FEATURE:g} "
                                    "(features are probabilities or scores, e.g. a scene classifier's softmax)",
                           row=rows[r], field=f"value {c + 1}")


def _check_position_range(xy: np.ndarray, displays: tuple[str, str], rows: np.ndarray,
                          fields: tuple[str, str] = ("x", "y")) -> None:
    """Refuse, naming the file and row, a position farther than :data:`MAX_POSITION_M` from the map frame's origin."""
    far = np.abs(xy) > MAX_POSITION_M
    if far.any():
        r, c = np.argwhere(far)[0]
        raise SessionError(displays[c], f"{xy[r, c]:g} m is not a position in a home's map frame (more than "
                                        f"{MAX_POSITION_M:g} m from its origin)", row=rows[r], field=fields[c])


def _as_trial_list(trials, source: str) -> list[int]:
    if isinstance(trials, (int, np.integer)):
        trials = [trials]
    out = []
    for t in trials:
        if isinstance(t, (bool, np.bool_)) or not isinstance(t, (int, np.integer)):
            raise SessionError(source, f"trial ids are integers, got {t!r}", field="trial")
        out.append(int(t))
    return out


def _finish(session: Session, trials, display: str, row: int | None) -> Session:
    """Refuse an empty session (``display``/``row``: where rows were expected), then select trials."""
    if len(session.image_xy) == 0 and len(session.word_xy) == 0:
        raise SessionError(display, "empty session: no image rows and no word rows", row=row)
    return session if trials is None else session.select_trials(trials)


# ---------------------------------------------------------------------------------------------
# SpCoMapping data set


def read_spcomapping(root, trials=None) -> Session:
    """Read a SpCoMapping session folder (``Ft.csv``, ``Xtx.csv``, ..., see the module docstring).

    Returns image rows = ``Ft`` rows (N, K=205 for the published data) at (``Xtx``, ``Xty``) and
    word rows = ``St`` words at (``StXtx``, ``StXty``), positions in metres in the map frame.
    ``trials`` None keeps all trials, else the listed ones. Warns
    (:class:`~spcomapgan.observe.session_files.SessionWarning`) where ``word_<k>.csv`` differs from
    its ``St`` slice or ``pose_<k>.csv`` from its ``Xt`` slice.
    """
    root = Path(root)
    files = read_spcomapping_files(root)
    n, m = len(files.features), len(files.words)
    _check_feature_range(files.features, files.display["Ft.csv"], np.arange(1, n + 1))
    _check_position_range(files.image_xy, (files.display["Xtx.csv"], files.display["Xty.csv"]), np.arange(1, n + 1))
    _check_position_range(files.word_xy, (files.display["StXtx.csv"], files.display["StXty.csv"]), np.arange(1, m + 1))
    session = Session(image_xy=files.image_xy, features=files.features, image_trial=files.image_trial,
                      word_xy=files.word_xy, utterances=files.words, word_trial=files.word_trial,
                      image_origin=Origin(files.display["Xtx.csv"], np.arange(1, n + 1)),
                      word_origin=Origin(files.display["StXtx.csv"], np.arange(1, m + 1)),
                      source=str(root), fmt="spcomapping")
    return _finish(session, trials, f"{files.display['Ft.csv']} and St.csv", 1)


# ---------------------------------------------------------------------------------------------
# own CSV format


def _read_observations(root: Path) -> tuple[dict[str, list[str]], np.ndarray, str]:
    """observations.csv -> (column -> (R,) strings, (R,) 1-based first line of each record, display)."""
    display = display_name(root, OBSERVATIONS)
    text = read_text(root / OBSERVATIONS, display)
    reader = csv.reader(_stdio.StringIO(text, newline=""))
    try:
        header = next(reader, None)
        if header is None:
            raise SessionError(display, "empty file: a header line x,y,words[,trial] is required", row=1)
        names = [h.strip().lower() for h in header]
        missing = [c for c in ("x", "y", "words") if c not in names]
        if missing:
            raise SessionError(display, f"missing column(s) {', '.join(missing)} in the header (found: "
                                        f"{', '.join(header)}); required: x,y,words, optional: trial", row=1)
        dup = sorted({c for c in names if names.count(c) > 1 and c in ("x", "y", "words", "trial")})
        if dup:
            raise SessionError(display, f"column(s) {', '.join(dup)} appear more than once", row=1)
        wanted = [c for c in ("x", "y", "words", "trial") if c in names]
        index = [names.index(c) for c in wanted]
        columns: dict[str, list[str]] = {c: [] for c in wanted}
        starts: list[int] = []
        prev = reader.line_num
        for record in reader:
            start, prev = prev + 1, reader.line_num  # a quoted field may span several lines
            if not record or (len(record) == 1 and not record[0].strip()):
                continue
            if len(record) != len(header):
                raise SessionError(display, f"{len(record)} fields, the header has {len(header)} (quote fields "
                                            f"that contain commas)", row=start)
            for c, i in zip(wanted, index):
                columns[c].append(record[i])
            starts.append(start)
    except csv.Error as exc:
        raise SessionError(display, f"malformed CSV: {exc}", row=reader.line_num) from None
    return columns, np.array(starts, dtype=np.int64), display


def _read_feature_rows(root: Path, n: int, obs_rows: np.ndarray) -> tuple[np.ndarray, str, np.ndarray]:
    """The (n, K) float64 feature matrix, its display name and its (n,) 1-based rows for messages."""
    npy, fcsv = root / FEATURES_NPY, root / FEATURES_CSV
    if npy.exists() and fcsv.exists():
        raise SessionError(str(root), f"both {FEATURES_NPY} and {FEATURES_CSV} exist; keep exactly one")
    if not npy.exists() and not fcsv.exists():
        raise SessionError(display_name(root, FEATURES_NPY), f"required file is missing (or {FEATURES_CSV})")
    if npy.exists():
        display = display_name(root, FEATURES_NPY)
        try:
            arr = np.load(npy, allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise SessionError(display, f"not a readable .npy array ({exc})") from None
        if arr.ndim != 2:
            raise SessionError(display, f"shape {arr.shape}: must be 2-D (rows of {OBSERVATIONS}, K)")
        if arr.shape[0] != n:
            raise length_mismatch(display, FEATURES_NPY, arr.shape[0], f"{OBSERVATIONS} (records)", n)
        if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
            raise SessionError(display, f"dtype {arr.dtype}: must be a float (or integer) array")
        features = arr.astype(np.float64)
        rows = np.arange(1, n + 1)  # 1-based row index: a .npy has no lines
        bad = ~np.isfinite(features)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise SessionError(display, f"{features[r, c]} is not a finite number ({OBSERVATIONS} row {obs_rows[r]})",
                               row=rows[r], field=f"value {c + 1}")
        return features, display, rows

    display = display_name(root, FEATURES_CSV)
    # no trailing-blank stripping here: an empty last line is a step without an image
    lines = read_text(fcsv, display).splitlines()
    if len(lines) != n:
        raise length_mismatch(display, FEATURES_CSV, len(lines), f"{OBSERVATIONS} (records)", n)
    rows = np.arange(1, n + 1)
    filled = np.array([bool(line.strip()) for line in lines], dtype=bool)
    values = [split_values(line) for line, f in zip(lines, filled) if f]
    k = len(values[0]) if values else 0
    counts = np.fromiter((len(v) for v in values), dtype=np.int64, count=len(values))
    bad = np.flatnonzero(counts != k)
    filled_rows = rows[filled]
    if bad.size:
        first = int(filled_rows[0])
        raise SessionError(display, f"{counts[bad[0]]} values, expected {k} (as on row {first})",
                           row=filled_rows[bad[0]])
    features = np.zeros((n, k), dtype=np.float64)
    if values:
        features[filled] = to_float(np.array(values, dtype=str), display, filled_rows, value_fields(k))
    return features, display, rows


def read_csv_session(root, trials=None) -> Session:
    """Read the own format (``observations.csv`` + ``features.npy|csv``, see the module docstring)."""
    root = Path(root)
    if not root.is_dir():
        raise SessionError(str(root), "session folder not found")
    columns, obs_rows, display = _read_observations(root)
    n = len(obs_rows)
    xy = np.zeros((n, 2))
    if n:
        xy = to_float(np.array([columns["x"], columns["y"]], dtype=str).T, display, obs_rows, ["x", "y"])
        _check_position_range(xy, (display, display), obs_rows)
    if "trial" in columns:
        tok = np.array(columns["trial"], dtype=str)
        try:
            trial = tok.astype(np.int64)
        except ValueError:
            for r, t in enumerate(tok):
                try:
                    int(t)
                except ValueError:
                    raise SessionError(display, f"trial must be an integer, got {t.strip()!r}", row=obs_rows[r],
                                       field="trial") from None
            raise
    else:
        trial = np.zeros(n, dtype=np.int64)
    words = [w.strip() for w in columns["words"]]

    features, feat_display, feat_rows = _read_feature_rows(root, n, obs_rows)
    check_nonnegative(features, feat_display, feat_rows)
    _check_feature_range(features, feat_display, feat_rows, obs_rows if feat_display.endswith(".npy") else None)
    is_image = np.flatnonzero(features.any(axis=1))
    is_word = np.flatnonzero(np.array([bool(w) for w in words], dtype=bool))
    session = Session(image_xy=xy[is_image], features=features[is_image], image_trial=trial[is_image],
                      word_xy=xy[is_word], utterances=[words[j] for j in is_word], word_trial=trial[is_word],
                      image_origin=Origin(display, obs_rows[is_image]), word_origin=Origin(display, obs_rows[is_word]),
                      source=str(root), fmt="csv")
    # no records at all: point at the line where the first one was expected
    return _finish(session, trials, display, 2 if n == 0 else None)


def write_csv_session(root, session: Session) -> None:
    """Write ``session`` in the own format into folder ``root`` (created if needed).

    ``observations.csv`` gets one record per image row (empty ``words``) followed by one per word
    row (zero features), each with its trial; ``features.npy`` is (N + M, K) float64. Positions are
    written with Python's shortest round-trip repr, so reading back gives the same numbers. Image
    rows whose features are all zero mean "no image" and are not read back as image rows.
    """
    root = Path(root)
    n, m, k = len(session.image_xy), len(session.word_xy), session.n_features
    if n + m == 0:
        raise SessionError(str(root), "empty session: nothing to write")
    if (root / FEATURES_CSV).exists():
        # never delete a user's file; a folder with both feature files would be unreadable
        raise SessionError(display_name(root, FEATURES_CSV), f"exists; it would conflict with the {FEATURES_NPY} "
                                                         "written here (remove it or choose another folder)")
    xy = np.concatenate([session.image_xy, session.word_xy]).tolist()  # Python floats -> exact repr
    trial = np.concatenate([session.image_trial, session.word_trial]).tolist()
    words = [""] * n + list(session.utterances)
    io.write_csv(root / OBSERVATIONS, ["x", "y", "words", "trial"],
                 ([p[0], p[1], w, t] for p, w, t in zip(xy, words, trial)))
    features = np.zeros((n + m, k), dtype=np.float64)
    features[:n] = session.features
    buf = _stdio.BytesIO()
    np.save(buf, features, allow_pickle=False)  # the .npy header has no timestamp: deterministic
    io.write_bytes(root / FEATURES_NPY, buf.getvalue())


def read_session(root, trials=None) -> Session:
    """Read a session folder in either format: ``observations.csv`` -> own format, ``Ft.csv`` -> SpCoMapping."""
    root = Path(root)
    if not root.is_dir():
        raise SessionError(str(root), "session folder not found")
    if (root / OBSERVATIONS).is_file():
        return read_csv_session(root, trials)
    if (root / "Ft.csv").is_file():
        return read_spcomapping(root, trials)
    raise SessionError(str(root), f"not a session folder: looked for {OBSERVATIONS} (own format: with "
                                  f"{FEATURES_NPY} or {FEATURES_CSV}) and Ft.csv (SpCoMapping: with "
                                  f"{', '.join(SPCOMAPPING_FILES[1:])})")
