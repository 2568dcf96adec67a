"""Taught homes: homes where a person named the room at many positions (the SpCoTMHP 3LDK layout).

A taught home gives a ground truth at every position, so it measures map completion directly:
teach the robot at a few positions (:func:`teach_index`), map the home from those alone, ask the
room name at all the others and compare with the trivial answer, the name taught at the nearest
taught position (docs/method.md#taught-homes).

Layout of one home folder (``3LDK_01`` ... of the SpCoTMHP data set)::

    position/3LDK_<n>_position.csv   index,theta,x,y,sin,cos: the robot's pose, metres (map frame)
                                     and degrees, one row per position (its row count is the
                                     number of positions; position/<i>.txt repeat it)
    name/per_100/word<i>.txt         the room name taught at position i: one word, UTF-8
    googlenet_prob/<i>.csv           the image feature at position i: non-negative numbers (an
                                     ImageNet classifier's output scaled to counts), one per line
                                     or comma-separated; normalised to sum 1 here; a missing file
                                     is "no image"
    map/<name>.yaml + image          the home's ROS map_server map

Positions ``i`` come in the data set's visiting order, :data:`PLACE_SIZE` (15) per place, so
position ``i`` belongs to place ``i // 15``. Some whole places are misregistered in the source
(positions on walls or outside the map): the reader keeps every position; mapping snaps an
observation on a non-free cell to free space within ``session.snap_radius_m`` and skips farther
ones with a count (:func:`spcomapgan.sessions.grid_frame.place_observations`), and
:func:`answerable` tells the benchmark which questions can be asked at all.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from spcomapgan.core.grid import FREE
from spcomapgan.observe.session_files import SessionError
from spcomapgan.sessions.session import Origin, Session

__all__ = ["PLACE_SIZE", "PROFILES", "TEACH_MODES", "TaughtHome", "answerable", "is_taught_home", "read_taught_home",
           "session_profile", "taught_session", "taught_settings", "teach_index", "teaching_shares"]

PLACE_SIZE = 15
"""Positions per place in the data set's order (position ``i`` is in place ``i // PLACE_SIZE``)."""

TEACH_MODES = ("all", "random", "first")
"""How the taught positions are chosen (:func:`teach_index`)."""

_POSITION_COLUMNS = ("x", "y")

PROFILES = ("auto", "session", "taught")
"""``session.profile``: which settings map a session (:func:`session_profile`)."""


@dataclass(eq=False)
class TaughtHome:
    """One taught home. Arrays hold one row per position, in the data set's order."""

    root: Path  # the home folder
    name: str  # the folder's name, e.g. 3LDK_01
    xy: np.ndarray  # (N, 2) float64 metres, map frame
    names: list[str]  # (N,) the room name taught at each position
    features: np.ndarray  # (N, K) float64, rows summing to 1 (zeros: no image)
    map_yaml: Path  # the map_server yaml of the home
    position_file: str  # display name of the positions CSV (for messages)

    @property
    def places(self) -> np.ndarray:
        """``(N,)`` int64: the place of each position (``i // PLACE_SIZE``)."""
        return np.arange(len(self.xy), dtype=np.int64) // PLACE_SIZE

    def __len__(self) -> int:
        return len(self.xy)


def _position_csv(root: Path) -> Path | None:
    found = sorted(p for p in (root / "position").glob("*_position.csv") if p.is_file())
    return found[0] if found else None


def is_taught_home(root) -> bool:
    """Whether ``root`` is a taught-home folder (``position/*_position.csv`` and ``name/per_100/``)."""
    root = Path(root)
    return _position_csv(root) is not None and (root / "name" / "per_100").is_dir()


def _display(root: Path, path: Path) -> str:
    return f"{root.name}/{path.relative_to(root).as_posix()}"


def _read_positions(root: Path, path: Path) -> np.ndarray:
    display = _display(root, path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SessionError(display, f"not UTF-8 text ({exc.reason})") from None
    reader = csv.reader(line for line in text.splitlines() if line.strip())
    header = [h.strip() for h in next(reader, [])]
    missing = [c for c in _POSITION_COLUMNS if c not in header]
    if missing:
        raise SessionError(display, f"missing column(s) {', '.join(missing)} (header: {','.join(header) or 'none'})",
                           row=1)
    cols = [header.index(c) for c in _POSITION_COLUMNS]
    out = []
    for line, row in enumerate(reader, start=2):
        values = []
        for name, c in zip(_POSITION_COLUMNS, cols):
            if c >= len(row):
                raise SessionError(display, "too few fields", row=line, field=name)
            try:
                v = float(row[c])
            except ValueError:
                raise SessionError(display, f"expected a number, got {row[c]!r}", row=line, field=name) from None
            if not math.isfinite(v):
                raise SessionError(display, f"expected a finite number, got {row[c]!r}", row=line, field=name)
            values.append(v)
        out.append(values)
    if not out:
        raise SessionError(display, "no positions (the file has a header only)", row=1)
    return np.asarray(out, dtype=np.float64)


def _read_name(root: Path, i: int) -> str:
    path = root / "name" / "per_100" / f"word{i}.txt"
    display = _display(root, path)
    if not path.is_file():
        raise SessionError(display, f"missing: the room name taught at position {i}")
    try:
        word = " ".join(path.read_text(encoding="utf-8-sig").split())
    except UnicodeDecodeError as exc:
        raise SessionError(display, f"not UTF-8 text ({exc.reason})") from None
    if not word:
        raise SessionError(display, f"empty: the room name taught at position {i}")
    return word


def _read_feature(root: Path, i: int) -> np.ndarray | None:
    path = root / "googlenet_prob" / f"{i}.csv"
    if not path.is_file():
        return None
    display = _display(root, path)
    fields = [f for f in re.split(r"[,\s]+", path.read_text(encoding="utf-8-sig").strip()) if f]
    try:
        v = np.asarray([float(f) for f in fields], dtype=np.float64)
    except ValueError as exc:
        raise SessionError(display, f"expected numbers ({exc})") from None
    if v.size == 0 or not np.isfinite(v).all() or (v < 0).any():
        raise SessionError(display, "expected one or more finite non-negative numbers")
    return v


def read_taught_home(root) -> TaughtHome:
    """Read a taught-home folder (module docstring); errors name the file, row and field."""
    root = Path(root)
    if not root.is_dir():
        raise SessionError(str(root), "taught-home folder not found")
    pos = _position_csv(root)
    if pos is None:
        raise SessionError(str(root), "not a taught-home folder: no position/<home>_position.csv")
    xy = _read_positions(root, pos)
    names = [_read_name(root, i) for i in range(len(xy))]
    rows = [_read_feature(root, i) for i in range(len(xy))]
    sizes = [r.size for r in rows if r is not None]
    K = max(set(sizes), key=sizes.count) if sizes else 1  # the usual length; the first other one is named
    odd = next((i for i, r in enumerate(rows) if r is not None and r.size != K), None)
    if odd is not None:
        raise SessionError(_display(root, root / "googlenet_prob" / f"{odd}.csv"),
                           f"{rows[odd].size} values, but the other positions' features have {K}")
    features = np.zeros((len(xy), K))
    for i, r in enumerate(rows):
        if r is not None and r.sum() > 0:
            features[i] = r / r.sum()
    maps = sorted((root / "map").glob("*.yaml"))
    if not maps:
        raise SessionError(_display(root, root / "map"), "no map_server yaml (map/<name>.yaml) in the home folder")
    return TaughtHome(root=root, name=root.name, xy=xy, names=names, features=features, map_yaml=maps[0],
                      position_file=_display(root, pos))


def teach_index(n: int, spec: str, seed: int = 0) -> np.ndarray:
    """The taught positions, sorted indices into ``range(n)``, for a teaching ``spec``:

    - ``"all"``: every position;
    - ``"random:<f>"``: a random ``round(f * n)`` of them (at least one), drawn with ``seed``;
    - ``"first:<f>"``: the first ``round(f * n)`` in the data set's visiting order (the places
      after them are never visited).

    ``ValueError`` naming the option for anything else.
    """
    mode, _, value = str(spec).partition(":")
    if mode not in TEACH_MODES:
        raise ValueError(f"--teach {spec}: expected all, random:<fraction> or first:<fraction>")
    if mode == "all":
        if value:
            raise ValueError(f"--teach {spec}: 'all' takes no fraction")
        return np.arange(n, dtype=np.int64)
    try:
        fraction = float(value)
    except ValueError:
        raise ValueError(f"--teach {spec}: expected a fraction in (0, 1] after '{mode}:', got {value!r}") from None
    if not 0 < fraction <= 1:
        raise ValueError(f"--teach {spec}: expected a fraction in (0, 1], got {value}")
    k = max(1, int(round(fraction * n)))
    if mode == "first":
        return np.arange(k, dtype=np.int64)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), n, k]))
    return np.sort(rng.choice(n, size=k, replace=False)).astype(np.int64)


def taught_session(home: TaughtHome, taught: np.ndarray | None = None) -> Session:
    """The session the robot records when taught at ``taught`` (indices; all when ``None``): at each
    taught position an image row (its feature, when it has one) and a word row (the taught name),
    one trial (0). Nothing of the other positions is in it."""
    idx = np.arange(len(home)) if taught is None else np.asarray(taught, dtype=np.int64)
    if idx.size == 0:
        raise SessionError(home.position_file, "no taught position: a semantic map needs at least one")
    if idx.min() < 0 or idx.max() >= len(home):
        raise ValueError(f"taught positions must lie in 0..{len(home) - 1}")
    has_image = home.features[idx].sum(axis=1) > 0
    img = idx[has_image]
    rows = idx + 2  # the CSV's line of each position (line 1 is the header)
    return Session(
        image_xy=home.xy[img], features=home.features[img], image_trial=np.zeros(img.size, np.int64),
        word_xy=home.xy[idx], utterances=[home.names[i] for i in idx], word_trial=np.zeros(idx.size, np.int64),
        image_origin=Origin(home.position_file, img + 2), word_origin=Origin(home.position_file, rows),
        source=str(home.root), fmt="spcotmhp")


def answerable(occ_map, xy: np.ndarray, snap_radius_m: float) -> np.ndarray:
    """``(N,)`` bool: positions within ``snap_radius_m`` of the map's free space (the others lie on
    walls or outside the map, as the misregistered places of the source do, and are not asked)."""
    free = np.asarray(occ_map.occupancy) == FREE
    dist = ndimage.distance_transform_edt(~free) * float(occ_map.resolution)
    rows, cols = occ_map.world_to_pixel(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
    inside = (rows >= 0) & (rows < free.shape[0]) & (cols >= 0) & (cols < free.shape[1])
    out = np.zeros(len(rows), dtype=bool)
    out[inside] = dist[rows[inside], cols[inside]] <= float(snap_radius_m)
    return out


def taught_settings(session_cfg, extra=None) -> dict:
    """The session configuration for a taught home: ``session.taught_homes.session`` (and ``extra``,
    a row's own settings) over ``session_cfg``, their ``method_overrides`` merged per method over
    ``session.method_overrides`` (docs/method.md#taught-homes)."""
    cfg = dict(session_cfg or {})
    taught = dict(cfg.get("taught_homes") or {})
    over = {m: dict(v) for m, v in (cfg.get("method_overrides") or {}).items()}
    for layer in (taught, dict(extra or {})):
        layer = dict(layer)
        for m, v in (layer.pop("method_overrides", None) or {}).items():
            over[m] = {**over.get(m, {}), **dict(v)}
        cfg.update(layer.pop("session", None) or {})
        cfg.update(layer)
    cfg["method_overrides"] = over
    return cfg


TEACHING_RADIUS_M = 0.1
"""An image and an utterance this close (metres) were taken at one taught position (:func:`teaching_shares`)."""


def teaching_shares(session, place_words) -> tuple[float, float]:
    """``(named, spoken_at)``: the share of the non-empty utterances that are one place name of the
    classes as a whole (``place_words``: per class, its lower-case place-name words; case and
    surrounding spaces ignored), and the share of the images with such an utterance within
    :data:`TEACHING_RADIUS_M` (1 for a session without images); ``(0, 0)`` without utterances."""
    names = {w for words in place_words for w in words}
    said = np.array([str(u).strip().lower() for u in session.utterances], dtype=object)
    spoken = np.array([s != "" for s in said], dtype=bool)
    if not spoken.any():
        return 0.0, 0.0
    named = np.array([s in names for s in said], dtype=bool)
    image_xy = np.asarray(session.image_xy, dtype=np.float64).reshape(-1, 2)
    if len(image_xy) == 0:
        return float(named[spoken].mean()), 1.0
    if not named.any():
        return 0.0, 0.0
    d, _ = cKDTree(np.asarray(session.word_xy, dtype=np.float64).reshape(-1, 2)[named]).query(image_xy)
    return float(named[spoken].mean()), float(np.mean(d <= TEACHING_RADIUS_M))


def session_profile(session, place_words, profile: str = "auto", min_share: float = 0.9) -> tuple[str, str]:
    """``(profile, why)``: ``"taught"`` or ``"session"``, the settings that map ``session``
    (docs/robots.md#which-settings-map-a-session).

    ``profile``: ``"taught"`` or ``"session"`` choose; ``"auto"`` takes the taught-homes settings
    for a taught-home folder and for a *teaching*, a session in which a person named the room
    where the robot stood, position after position: at least ``min_share`` of the utterances are
    one place name of the classes each, and at least ``min_share`` of the images were taken where
    one was said (:func:`teaching_shares`); and the session settings for anything else (a tour,
    where images are taken all along the way, a word now and then, and people also name objects,
    as in the recorded sessions). The two were chosen on validation data of those two kinds, and
    each loses on the other kind (docs/method.md#taught-homes)."""
    if profile not in PROFILES:
        raise ValueError(f"session.profile: expected one of {', '.join(PROFILES)}, got {profile!r}")
    if not 0 < float(min_share) <= 1:
        raise ValueError(f"session.teaching_share: expected a number in (0, 1], got {min_share!r}")
    if profile != "auto":
        return profile, f"session.profile {profile}"
    if session.fmt == "spcotmhp":
        return "taught", "a taught-home folder"
    named, spoken_at = teaching_shares(session, place_words)
    shares = (f"{named:.0%} of the utterances are one place name, {spoken_at:.0%} of the images were taken where "
              f"one was said")
    if min(named, spoken_at) >= float(min_share):
        return "taught", f"a teaching: {shares} (>= {float(min_share):.0%})"
    return "session", f"{shares} (a teaching needs >= {float(min_share):.0%} of both)"
