"""Pseudo-observations of a robot in a test home (SPEC section 5).

A simulated robot tours a rasterised home; at every step ``t = 1..T`` it stands on a free
cell ``x_t``, records an image feature ``f_t`` (a probability vector over ``K`` scene
classes) and sometimes hears an utterance ``s_t``. :func:`synthesise` produces these
:class:`Observations`; :func:`bag_of_words`, :func:`to_counts` and :func:`aggregate` turn
them into the per-cell count matrices ``F`` (``G*G x K``) and ``S`` (``G*G x V``) that the
spatial-concept models of SPEC sections 6-8 consume.

**Path** (:func:`robot_path`). The tour is the one of
:func:`spcomapgan.completion.conditions.path_condition_labels` asked to visit every room: start at a
random labelled cell of a random room, then repeatedly go to the geodesically nearest
remaining room's target cell (a random labelled cell of it) along a shortest 4-connected
path through free cells (doors open). Rooms in a free-space component the start cannot
reach are skipped. The cell sequence (length ``P``) is resampled to exactly ``n_steps``
positions at evenly spaced path indices ``round(i * (P - 1) / (T - 1))``; when ``P < T``
that repeats cells (the robot dwells). When ``P > T`` and a room lost every sample, the
sample nearest to the middle of that room's stretch of path (among samples whose room
keeps another one) is moved there, so every visited room keeps at least one step;
``n_steps`` smaller than the number of rooms raises ``ValueError``.

**What a step sees.** The *view class* of a step is the label of its cell; a free cell
without a label (a door, an unlabelled corner) sees the room that is geodesically nearest
(:func:`spcomapgan.core.geodesic.geodesic_seeds` over room instances; ties to the lowest room
index), i.e. the robot looks into a room. Features and utterances describe the view class;
``true_class`` keeps the cell's own label (``-1`` on unlabelled cells) for checks.

**Image features** come from a *features model* with ``class_names`` and
``sample(classes, rng) -> (T, K)``:

* :class:`PlaceModelFeatures` (``observe/features=place_model``, the embedded default):
  a documented stand-in for a Places CNN's softmax output.
* :class:`BankFeatures` (``observe/features=bank``): real recorded CNN outputs with their
  place names, e.g. SIGVerse ``Ft.csv`` rows where a place name was said.
* :class:`CnnFeatures` (``observe/features=cnn``): a scene CNN
  (:mod:`spcomapgan.observe.scene_cnn`) applied to images of the category from a labelled folder.

**Words** come from :class:`WordModel`: with probability ``p_speak`` per step a short
template sentence about the view class (place name or synonym, typical objects, local
names such as "John's room" for a bedroom). A fraction ``word_noise`` of the utterances
describe a wrong class. A home in which nobody speaks still gets its features: the words are
all ``""`` and :func:`bag_of_words` gives a ``(T, 0)`` matrix.

**Bag of words.** Tokens are runs of letters/digits optionally joined by apostrophes
(``TOKEN_PATTERN``: ``"john's"`` is one token, distinct from ``"john"``), lower-cased,
curly apostrophes normalised. By default the filler words of the sentence templates
(``TEMPLATE_STOP_WORDS``: "this", "is", "the", "here"...) are dropped when a vocabulary is
fitted, so the vocabulary is the place names, objects and local names.

**Counts.** :func:`to_counts` is SpCoMapping's convention ``floor(100 * p)`` (a ``1e-9``
tolerance keeps ``0.29 * 100`` at 29). :func:`aggregate` sums counts per cell.

Randomness: :func:`synthesise` splits ``rng`` into three independent streams (path,
features, words; ``Generator.spawn``), so changing the word model leaves the path and the
features of a seed unchanged. Everything is deterministic given the seed.
"""

from __future__ import annotations

import math
import re
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from scipy import sparse

from spcomapgan.completion.conditions import path_condition_labels
from spcomapgan.core.checks import as_rng, round_half_up
from spcomapgan.core.geodesic import geodesic_seeds
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.core.vocabulary import GENERIC_TOKENS, name_tokens, norm_key

__all__ = [
    "DEFAULT_BANK_PLACES",
    "DEFAULT_CLASS_TO_PLACE",
    "DEFAULT_PERSON_NAMES",
    "DEFAULT_SHARED",
    "DEFAULT_VOCAB",
    "TEMPLATE_STOP_WORDS",
    "TEMPLATE_WEIGHTS",
    "TOKEN_PATTERN",
    "WORD_TEMPLATES",
    "BankFeatures",
    "CnnFeatures",
    "Observations",
    "PlaceModelFeatures",
    "Utterances",
    "WordModel",
    "aggregate",
    "aggregate_observations",
    "bag_of_words",
    "features_model_from_config",
    "robot_path",
    "synthesise",
    "to_counts",
    "word_model_from_config",
]


# --------------------------------------------------------------------------- helpers


def _pos_int(name: str, v, minimum: int = 1) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {v!r}")
    return int(v)


def _number(name: str, v, lo: float | None = None, hi: float | None = None,
            lo_open: bool = False, hi_open: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {v!r}")
    v = float(v)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ValueError(f"{name}: must be {'>' if lo_open else '>='} {lo}, got {v}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ValueError(f"{name}: must be {'<' if hi_open else '<='} {hi}, got {v}")
    return v


def _grid(name: str, a, shape=None) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"{name}: expected a square (G, G) array, got shape {a.shape}")
    if not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name}: expected an integer array, got dtype {a.dtype}")
    if shape is not None and a.shape != shape:
        raise ValueError(f"{name}: shape {a.shape} does not match occupancy shape {shape}")
    return a


def _check_features(name: str, f, n_rows: int | None = None, n_cols: int | None = None) -> np.ndarray:
    f = np.asarray(f)
    if f.ndim != 2:
        raise ValueError(f"{name}: expected a (T, K) array, got shape {f.shape}")
    if not (np.issubdtype(f.dtype, np.floating) or np.issubdtype(f.dtype, np.integer)):
        raise ValueError(f"{name}: expected a numeric array, got dtype {f.dtype}")
    if n_rows is not None and f.shape[0] != n_rows:
        raise ValueError(f"{name}: {f.shape[0]} rows, expected {n_rows} (one per step)")
    if n_cols is not None and f.shape[1] != n_cols:
        raise ValueError(f"{name}: feature length {f.shape[1]}, expected {n_cols}")
    if f.size:
        if np.issubdtype(f.dtype, np.floating) and not np.isfinite(f).all():
            raise ValueError(f"{name}: contains NaN or infinite values")
        if (f < 0).any():
            raise ValueError(f"{name}: contains negative values")
    return f


def _stable_rng(seed: int, key: str) -> np.random.Generator:
    return np.random.default_rng([int(seed), zlib.crc32(key.encode("utf-8"))])


# --------------------------------------------------------------------------- observations


@dataclass
class Observations:
    """The robot's observations in one home, one row per step ``t = 1..T``.

    ``cells``: ``(T,)`` flat cell index ``r * G + c``; ``features``: ``(T, K)`` image
    features; ``words``: ``T`` utterances (``""`` when nobody spoke); ``true_class``:
    ``(T,)`` label of the cell (``-1`` on unlabelled free cells); ``grid_size``: ``G``.
    ``view_class``: the class the step's observations describe (see the module
    docstring); ``word_class``: the class the utterance describes (``-1`` when silent;
    differs from ``view_class`` for wrong-place utterances); ``local_names``: room
    instance -> person name used for its local name ("John's room").
    """

    cells: np.ndarray
    features: np.ndarray
    words: list[str]
    true_class: np.ndarray
    grid_size: int
    view_class: np.ndarray | None = None
    word_class: np.ndarray | None = None
    local_names: dict[int, str] = field(default_factory=dict)

    def __post_init__(self):
        G = _pos_int("grid_size", self.grid_size)
        self.grid_size = G
        cells = np.asarray(self.cells)
        if cells.ndim != 1 or not (np.issubdtype(cells.dtype, np.integer) or cells.size == 0):
            raise ValueError(f"cells: expected a 1-D integer array, got shape {cells.shape} dtype {cells.dtype}")
        cells = cells.astype(np.int64)
        if cells.size and (cells.min() < 0 or cells.max() >= G * G):
            raise ValueError(f"cells: flat indices must lie in [0, {G * G}) for grid_size {G}")
        T = cells.size
        self.cells = cells
        self.features = _check_features("features", self.features, n_rows=T)
        if isinstance(self.words, str) or len(self.words) != T:
            raise ValueError(f"words: expected a list of {T} strings, got {type(self.words).__name__} "
                             f"of length {len(self.words)}")
        if not all(isinstance(w, str) for w in self.words):
            raise ValueError("words: every entry must be a string ('' when nothing was said)")
        self.words = list(self.words)
        for name in ("true_class", "view_class", "word_class"):
            v = getattr(self, name)
            if v is None and name != "true_class":
                continue
            v = np.asarray(v)
            if v.shape != (T,) or not (np.issubdtype(v.dtype, np.integer) or T == 0):
                raise ValueError(f"{name}: expected a ({T},) integer array, got shape {v.shape} dtype {v.dtype}")
            setattr(self, name, v.astype(np.int64))
        self.local_names = dict(self.local_names)

    def __len__(self) -> int:
        return int(self.cells.size)

    @property
    def n_features(self) -> int:
        return int(self.features.shape[1])

    @property
    def positions(self) -> np.ndarray:
        """``(T, 2)`` ``(row, col)`` of every step."""
        return np.stack([self.cells // self.grid_size, self.cells % self.grid_size], axis=1)

    def select(self, index) -> "Observations":
        """The observations at ``index`` (a slice, integer array or boolean mask), in that order."""
        idx = np.arange(len(self))[index]
        return replace(
            self,
            cells=self.cells[idx],
            features=self.features[idx],
            words=[self.words[i] for i in idx],
            true_class=self.true_class[idx],
            view_class=None if self.view_class is None else self.view_class[idx],
            word_class=None if self.word_class is None else self.word_class[idx],
        )

    def truncate(self, fraction: float = 0.5) -> "Observations":
        """The *missing observation* condition: steps ``t <= fraction * T`` (``t = 1..T``),
        i.e. the first ``floor(fraction * T)`` steps."""
        fraction = _number("fraction", fraction, 0.0, 1.0, lo_open=True)
        n = int(math.floor(fraction * len(self) + 1e-9))
        return self.select(slice(0, n))

    def check_cells(self, occupancy) -> None:
        """Raise ``ValueError`` unless every step lies on a ``FREE`` cell of ``occupancy``."""
        occupancy = _grid("occupancy", occupancy)
        if occupancy.shape[0] != self.grid_size:
            raise ValueError(f"occupancy: grid size {occupancy.shape[0]} differs from grid_size {self.grid_size}")
        bad = occupancy.reshape(-1)[self.cells] != FREE
        if bad.any():
            t = int(np.flatnonzero(bad)[0])
            r, c = divmod(int(self.cells[t]), self.grid_size)
            raise ValueError(f"cells: {int(bad.sum())} steps lie on non-free cells (first: step {t} at ({r}, {c}))")


# --------------------------------------------------------------------------- path


def _resample_path(path: np.ndarray, room_of_step: np.ndarray, n_steps: int) -> np.ndarray:
    P = path.size
    idx = np.floor(np.linspace(0, P - 1, n_steps) + 0.5).astype(np.int64)
    if P <= n_steps:
        return path[idx]
    rooms_seen, first = np.unique(room_of_step[room_of_step >= 0], return_index=True)
    want = rooms_seen[np.argsort(first)]  # in order of first visit
    if want.size > n_steps:
        raise ValueError(f"n_steps: {n_steps} steps cannot visit all {want.size} rooms of the path")
    protected: set[int] = set()
    for r in want:
        cur = room_of_step[idx]
        if (cur == r).any():
            continue
        occ = np.flatnonzero(room_of_step == r)
        k = int(occ[occ.size // 2])
        counts = {int(a): int(b) for a, b in zip(*np.unique(cur[cur >= 0], return_counts=True))}
        ok = np.array([(int(v) not in protected) and (c < 0 or counts[int(c)] > 1) for v, c in zip(idx, cur)])
        if not ok.any():
            raise ValueError(f"n_steps: {n_steps} steps cannot visit all {want.size} rooms of the path")
        cand = np.flatnonzero(ok)
        j = int(cand[np.argmin(np.abs(idx[cand] - k))])
        idx[j] = k
        protected.add(k)
        idx.sort()
    return path[idx]


def robot_path(occupancy, labels, rooms, rng, n_steps: int) -> np.ndarray:
    """``(n_steps,)`` flat cell indices of a tour that visits every reachable room.

    See the module docstring: the greedy nearest-room tour of
    :func:`~spcomapgan.completion.conditions.path_condition_labels` (every room, no step limit),
    resampled to ``n_steps`` evenly spaced positions with every visited room kept.
    Deterministic given ``rng``. Raises ``ValueError`` for a home without labelled free
    cells.
    """
    n_steps = _pos_int("n_steps", n_steps)
    occupancy = _grid("occupancy", occupancy)
    labels = _grid("labels", labels, occupancy.shape)
    rooms = _grid("rooms", rooms, occupancy.shape)
    rng = as_rng(rng, "rng")
    G = occupancy.shape[1]
    _, path_rc = path_condition_labels(
        occupancy, labels, rooms, rng, n_steps=None, n_rooms=int(occupancy.size), return_path=True
    )
    if path_rc.shape[0] == 0:
        raise ValueError("labels: the home has no labelled free cell, so there is no room to visit")
    path = path_rc[:, 0].astype(np.int64) * G + path_rc[:, 1]
    room_of_step = rooms.reshape(-1)[path].astype(np.int64)
    room_of_step[labels.reshape(-1)[path] < 0] = -1
    return _resample_path(path, room_of_step, n_steps)


# --------------------------------------------------------------------------- place model

# Groups of confusable categories. An entry matches a class whose name, split into tokens
# and passed through _TOKEN_ALIASES, contains it ("living" matches "living_room").
DEFAULT_SHARED: tuple[tuple[str, ...], ...] = (
    ("living", "dining"),
    ("kitchen", "dining"),
    ("living", "kitchen"),
    ("bathroom", "washroom"),
    ("toilet", "washroom"),
    ("corridor", "entrance"),
    ("bedroom", "closet"),
)

_TOKEN_ALIASES = {
    "restroom": "toilet", "wc": "toilet", "lavatory": "toilet",
    "washing": "washroom", "laundry": "washroom", "powder": "washroom",
    "shower": "bathroom", "bath": "bathroom",
    "hallway": "corridor", "hall": "corridor", "passage": "corridor",
    "foyer": "entrance", "entryway": "entrance", "lobby": "entrance", "genkan": "entrance",
    "lounge": "living", "storage": "closet", "wardrobe": "closet", "storeroom": "closet",
}


def _canon_tokens(name: str) -> set[str]:
    return {_TOKEN_ALIASES.get(t, t) for t in name_tokens(name)}


class PlaceModelFeatures:
    """Embedded stand-in for a scene CNN's softmax output (``observe/features=place_model``).

    Each class ``c`` has a prototype distribution ``p_c`` over ``K`` scene classes:

    * ``n_own`` scene classes of its own, weights proportional to ``1, 1/2, 1/4, ...``;
    * for every *active* confusable group it belongs to (``shared``: groups of names, an
      entry matching a class whose name tokens contain it, aliases such as restroom ->
      toilet applied; a group is active when it matches at least two classes), ``n_shared``
      scene classes common to all the group's members, which together get mass
      ``shared_weight`` (split evenly over the class's groups);
    * ``n_common`` generic indoor scene classes common to every class, mass
      ``common_weight``.

    The scene classes of each class / group / the common set are drawn without collisions
    from a permutation seeded by ``(seed, crc32(key))`` in sorted key order, so a class's
    prototype depends on ``seed`` and names only (not on the order of ``class_names``).
    A feature is ``f ~ Dirichlet(concentration * p_c' + floor)`` (every scene class gets
    ``floor``), where ``c' = c`` except for a fraction ``confusion`` of the steps (the CNN's
    mistakes: a view of a doorway, a wall), whose ``c'`` is drawn uniformly among the classes
    sharing a group with ``c`` (any other class when it has none).

    Calibration against the SIGVerse Places205 rows (``Ft.csv``: mean top-1 mass 0.27,
    top-3 0.48, top-10 0.71, 16 classes above 0.01): the defaults give about 0.21, 0.45,
    0.81 and 17 (nearest-prototype accuracy 0.90). The real rows are far more confusable
    (one generic scene class dominates every room; nearest-centroid accuracy by place name
    about 0.44); raise ``common_weight`` / ``confusion`` or lower ``concentration`` for harder features.
    """

    def __init__(
        self,
        class_names: Sequence[str],
        n_scene_classes: int = 205,
        concentration: float = 20.0,
        shared: Sequence[Sequence[str]] | None = None,
        seed: int = 0,
        floor: float = 0.04,
        shared_weight: float = 0.25,
        common_weight: float = 0.3,
        n_own: int = 4,
        n_shared: int = 2,
        n_common: int = 4,
        confusion: float = 0.1,
    ):
        self.class_names = _class_list(class_names)
        K = self.n_scene_classes = _pos_int("n_scene_classes", n_scene_classes, 2)
        self.concentration = _number("concentration", concentration, 0.0, lo_open=True)
        self.floor = _number("floor", floor, 0.0, lo_open=True)
        self.shared_weight = _number("shared_weight", shared_weight, 0.0, 1.0)
        self.common_weight = _number("common_weight", common_weight, 0.0, 1.0)
        self.confusion = _number("confusion", confusion, 0.0, 1.0)
        if self.shared_weight + self.common_weight >= 1.0:
            raise ValueError("shared_weight + common_weight: must be < 1 (classes need mass of their own)")
        n_own = _pos_int("n_own", n_own)
        n_shared = _pos_int("n_shared", n_shared)
        n_common = _pos_int("n_common", n_common, 0)
        self.seed = _pos_int("seed", seed, 0)
        groups_in = DEFAULT_SHARED if shared is None else shared
        if isinstance(groups_in, (str, Mapping)):
            raise ValueError(f"shared: expected a list of groups of class names, got {groups_in!r}")

        toks = [_canon_tokens(c) for c in self.class_names]
        groups: dict[str, list[int]] = {}
        for g in groups_in:
            if isinstance(g, str) or not all(isinstance(m, str) for m in g):
                raise ValueError(f"shared: each group must be a list of names, got {g!r}")
            want = [_TOKEN_ALIASES.get(norm_key(m), norm_key(m)) for m in g]
            members = sorted({i for i, t in enumerate(toks) for m in want
                              if m in t or m == norm_key(self.class_names[i])})
            if len(members) >= 2:
                groups["group:" + "+".join(sorted(self.class_names[i] for i in members))] = members
        self.groups = {k[len("group:"):]: [self.class_names[i] for i in v] for k, v in groups.items()}

        need = {f"class:{c}": n_own for c in self.class_names}
        need.update({k: n_shared for k in groups})
        if n_common and self.common_weight > 0:
            need["common"] = n_common
        if sum(need.values()) > K:
            raise ValueError(f"n_scene_classes: {K} scene classes cannot hold {sum(need.values())} "
                             f"distinct prototype classes for {len(self.class_names)} classes")
        taken = np.zeros(K, bool)
        slots: dict[str, np.ndarray] = {}
        for key in sorted(need):
            pref = _stable_rng(self.seed, key).permutation(K)
            pick = pref[~taken[pref]][: need[key]]
            taken[pick] = True
            slots[key] = pick

        L = len(self.class_names)
        proto = np.zeros((L, K))
        own_w = 0.5 ** np.arange(n_own, dtype=np.float64)
        own_w /= own_w.sum()
        for i, c in enumerate(self.class_names):
            mine = [k for k, v in groups.items() if i in v]
            cw = self.common_weight if "common" in slots else 0.0
            sw = self.shared_weight if mine else 0.0
            proto[i, slots[f"class:{c}"]] += (1.0 - sw - cw) * own_w
            for k in mine:
                proto[i, slots[k]] += sw / len(mine) / slots[k].size
            if cw:
                proto[i, slots["common"]] += cw / slots["common"].size
        self.prototypes = proto
        self.scene_slots = {k: v.copy() for k, v in slots.items()}
        partners = []
        for i in range(L):
            mates = sorted({j for v in groups.values() if i in v for j in v} - {i})
            partners.append(np.asarray(mates or [j for j in range(L) if j != i], dtype=np.int64))
        self.partners = partners

    def sample(self, classes, rng) -> np.ndarray:
        """``(T, K)`` float64 features for class indices ``classes`` (rows sum to 1)."""
        classes = _class_indices("classes", classes, len(self.class_names))
        rng = as_rng(rng, "rng")
        seen = classes.copy()
        if self.confusion > 0 and len(self.class_names) > 1 and classes.size:
            flip = np.flatnonzero(rng.random(classes.size) < self.confusion)
            for t in flip:
                mates = self.partners[classes[t]]
                seen[t] = mates[int(rng.integers(mates.size))]
        alpha = self.concentration * self.prototypes[seen] + self.floor
        g = rng.standard_gamma(alpha)
        s = g.sum(axis=1, keepdims=True)
        bad = s[:, 0] <= 0
        if bad.any():  # every gamma draw underflowed: use the prototype
            g[bad] = alpha[bad]
            s[bad] = alpha[bad].sum(axis=1, keepdims=True)
        return g / s


def _class_list(class_names) -> list[str]:
    if isinstance(class_names, str) or not isinstance(class_names, Sequence) or not class_names:
        raise ValueError(f"class_names: expected a non-empty list of names, got {class_names!r}")
    names = [str(c) for c in class_names]
    if len(set(names)) != len(names) or not all(names):
        raise ValueError(f"class_names: names must be unique and non-empty, got {names}")
    return names


def _class_indices(name: str, classes, n_classes: int) -> np.ndarray:
    c = np.asarray(classes)
    if c.ndim != 1 or not (np.issubdtype(c.dtype, np.integer) or c.size == 0):
        raise ValueError(f"{name}: expected a 1-D integer array of class indices, got shape {c.shape} dtype {c.dtype}")
    c = c.astype(np.int64)
    if c.size and (c.min() < 0 or c.max() >= n_classes):
        raise ValueError(f"{name}: class indices must lie in [0, {n_classes}), got range [{c.min()}, {c.max()}]")
    return c


# --------------------------------------------------------------------------- feature bank

DEFAULT_BANK_PLACES = ("kitchen", "living", "bedroom", "entrance", "toilet", "washroom", "shower",
                       "corridor", "closet")
"""Words of the SIGVerse sessions that name a place (``corridor``/``closet`` occur in room1ldk4)."""

DEFAULT_CLASS_TO_PLACE: dict[str, str | None] = {
    "living_room": "living",
    "kitchen": "kitchen",
    "bedroom": "bedroom",
    "bathroom": "shower",
    "toilet": "toilet",
    "washroom": "washroom",
    "entrance": "entrance",
    "corridor": "corridor",
    "closet": "closet",
    "balcony": None,
}
"""Dataset class -> bank place name. ``None``: no recording of that place exists, draw from the
whole bank (any place); a class absent from the map raises an error when sampled."""


def _read_column(path: Path) -> np.ndarray:
    if not path.is_file():
        raise FileNotFoundError(f"{path.name}: missing at {path}")
    try:
        v = np.loadtxt(path, delimiter=",", ndmin=1, dtype=np.float64)
    except ValueError as exc:
        raise ValueError(f"{path.name}: cannot parse numbers in {path}: {exc}") from exc
    return v.reshape(-1)


def _count_lines(path: Path) -> int:
    return sum(1 for line in path.read_text().splitlines() if line.strip())


class BankFeatures:
    """Real feature vectors with their place names (``observe/features=bank``).

    ``features``: ``(N, K)`` rows; ``places``: their ``N`` place names. A step of class
    ``c`` gets a uniformly drawn row of place ``class_to_place[c]``; a class mapped to
    ``None`` draws from every row (documented fallback for a place no recording shows);
    a class missing from the map, or mapped to a place without rows, raises ``ValueError``
    naming the class. ``class_names`` binds integer class indices to names.
    """

    def __init__(self, features, places: Sequence[str], class_names: Sequence[str] | None = None,
                 class_to_place: Mapping[str, str | None] | None = None,
                 sources: Sequence[str] | None = None):
        self.features = _check_features("features", features).astype(np.float64)
        if isinstance(places, str) or len(places) != self.features.shape[0]:
            raise ValueError(f"places: expected {self.features.shape[0]} names (one per row), got {len(places)}")
        if self.features.shape[0] == 0:
            raise ValueError("features: the bank is empty (no row matched a place name)")
        self.places = [str(p) for p in places]
        self.sources = list(sources) if sources is not None else [""] * len(self.places)
        self.class_names = None if class_names is None else _class_list(class_names)
        self.class_to_place = dict(DEFAULT_CLASS_TO_PLACE if class_to_place is None else class_to_place)
        self._rows: dict[str, np.ndarray] = {}
        for i, p in enumerate(self.places):
            self._rows.setdefault(p, []).append(i)
        self._rows = {p: np.asarray(v, dtype=np.int64) for p, v in self._rows.items()}

    @property
    def n_scene_classes(self) -> int:
        return int(self.features.shape[1])

    def counts(self) -> dict[str, int]:
        """Rows per place name."""
        return {p: int(v.size) for p, v in sorted(self._rows.items())}

    def with_classes(self, class_names: Sequence[str],
                     class_to_place: Mapping[str, str | None] | None = None) -> "BankFeatures":
        """The same bank bound to ``class_names`` (and optionally a new ``class_to_place``)."""
        return BankFeatures(self.features, self.places, class_names,
                            self.class_to_place if class_to_place is None else class_to_place, self.sources)

    @classmethod
    def from_sigverse(cls, root: str | Path, homes: Sequence[str] | None = None,
                      place_names: Sequence[str] = DEFAULT_BANK_PLACES,
                      class_names: Sequence[str] | None = None,
                      class_to_place: Mapping[str, str | None] | None = None,
                      max_distance: float = 0.5) -> "BankFeatures":
        """Bank of ``Ft.csv`` rows at the positions where a place name was said.

        For every home (``homes``: sub-folders of ``root``; default every one holding
        ``Ft.csv``) and every word of ``St.csv`` in ``place_names`` (case-insensitive),
        the ``Ft`` row of the same trial whose position ``(Xtx, Xty)`` is nearest to the
        word's ``(StXtx, StXty)`` is taken, if within ``max_distance`` metres. Trials are
        delimited by the row counts of ``pose_<k>.csv`` (``Ft``) and ``word_<k>.csv``
        (``St``); without those files the home is one trial. A row named twice with the
        same place counts once.
        """
        root = Path(root)
        if not root.is_dir():
            raise FileNotFoundError(f"root: no SIGVerse data folder at {root}")
        if homes is None:
            homes = sorted(p.name for p in root.iterdir() if (p / "Ft.csv").is_file())
            if not homes:
                raise FileNotFoundError(f"root: no home folder with Ft.csv under {root}")
        wanted = {str(p).lower() for p in place_names}
        max_distance = _number("max_distance", max_distance, 0.0)
        feats, names, srcs = [], [], []
        K = None
        for home in homes:
            d = root / home
            if not (d / "Ft.csv").is_file():
                raise FileNotFoundError(f"homes: {home!r} has no Ft.csv under {root}")
            try:
                F = np.loadtxt(d / "Ft.csv", delimiter=",", ndmin=2, dtype=np.float64)
            except ValueError as exc:
                raise ValueError(f"Ft.csv: cannot parse {d / 'Ft.csv'} (ragged or non-numeric rows?): {exc}") from exc
            _check_features(f"Ft.csv of {home}", F)
            if K is None:
                K = F.shape[1]
            elif F.shape[1] != K:
                raise ValueError(f"Ft.csv: {home} has feature length {F.shape[1]}, other homes {K}")
            x, y = _read_column(d / "Xtx.csv"), _read_column(d / "Xty.csv")
            if not (x.size == y.size == F.shape[0]):
                raise ValueError(f"Xtx.csv/Xty.csv: {home} has {x.size}/{y.size} positions for {F.shape[0]} Ft rows")
            words = [w.strip() for w in (d / "St.csv").read_text().replace("\n", ",").split(",") if w.strip()]
            sx, sy = _read_column(d / "StXtx.csv"), _read_column(d / "StXty.csv")
            if not (sx.size == sy.size == len(words)):
                raise ValueError(f"StXtx.csv/StXty.csv: {home} has {sx.size}/{sy.size} positions "
                                 f"for {len(words)} words")
            ft_trial = np.zeros(F.shape[0], np.int64)
            st_trial = np.zeros(len(words), np.int64)
            k_max = 0
            while (d / f"pose_{k_max}.csv").is_file() and (d / f"word_{k_max}.csv").is_file():
                k_max += 1
            if k_max:
                nf = [_count_lines(d / f"pose_{k}.csv") for k in range(k_max)]
                nw = [_count_lines(d / f"word_{k}.csv") for k in range(k_max)]
                if sum(nf) != F.shape[0] or sum(nw) != len(words):
                    raise ValueError(f"pose_<k>.csv/word_<k>.csv: {home} trial sizes {nf}/{nw} do not add up to "
                                     f"{F.shape[0]} Ft rows / {len(words)} words")
                ft_trial = np.repeat(np.arange(k_max), nf)
                st_trial = np.repeat(np.arange(k_max), nw)
            seen = set()
            for j, w in enumerate(words):
                name = w.lower()
                if name not in wanted:
                    continue
                rows = np.flatnonzero(ft_trial == st_trial[j])
                if rows.size == 0:
                    continue
                dist = np.hypot(x[rows] - sx[j], y[rows] - sy[j])
                b = int(np.argmin(dist))
                if dist[b] > max_distance or (int(rows[b]), name) in seen:
                    continue
                seen.add((int(rows[b]), name))
                feats.append(F[rows[b]])
                names.append(name)
                srcs.append(f"{home}/trial{int(st_trial[j])}/row{int(rows[b])}")
        if not feats:
            raise ValueError(f"place_names: no word of {sorted(wanted)} found in {list(homes)}")
        return cls(np.stack(feats), names, class_names, class_to_place, srcs)

    def sample(self, classes, rng, class_to_place: Mapping[str, str | None] | None = None) -> np.ndarray:
        """``(T, K)`` bank rows for ``classes`` (integer indices into ``class_names``, or names)."""
        rng = as_rng(rng, "rng")
        cmap = self.class_to_place if class_to_place is None else dict(class_to_place)
        c = np.asarray(classes)
        if c.ndim != 1:
            raise ValueError(f"classes: expected a 1-D array, got shape {c.shape}")
        if c.size and not np.issubdtype(c.dtype, np.integer):
            names = [str(v) for v in c]
        else:
            if self.class_names is None:
                raise ValueError("class_names: BankFeatures has no class names bound; construct it with "
                                 "class_names= or call with_classes()")
            c = _class_indices("classes", c, len(self.class_names))
            names = [self.class_names[i] for i in c]
        out = np.empty((len(names), self.n_scene_classes))
        uniq = sorted(set(names))
        for cname in uniq:
            if cname not in cmap:
                raise ValueError(f"class_to_place: class {cname!r} has no bank place (map it to one of "
                                 f"{sorted(self._rows)}, or to null to draw from the whole bank)")
            place = cmap[cname]
            if place is None:
                rows = np.arange(self.features.shape[0])
            elif place not in self._rows:
                raise ValueError(f"class_to_place: class {cname!r} maps to place {place!r}, which has no bank "
                                 f"rows (places: {sorted(self._rows)})")
            else:
                rows = self._rows[place]
            at = [i for i, n in enumerate(names) if n == cname]
            out[at] = self.features[rows[rng.integers(0, rows.size, size=len(at))]]
        return out


# --------------------------------------------------------------------------- CNN features


class CnnFeatures:
    """Scene-CNN softmax of category images (``observe/features=cnn``).

    ``image_root/<folder>/*`` holds the images of each class, ``folder =
    class_to_folder.get(class, class)``; each step draws one image of its class uniformly
    and uses the CNN's softmax for it (computed once per image and cached). The network is
    :func:`spcomapgan.observe.scene_cnn.load_scene_cnn` ``(arch, weights)`` unless ``model`` is given.
    A class without images raises ``ValueError`` when sampled.
    """

    def __init__(self, image_root: str | Path, class_names: Sequence[str], weights: str | Path | None = None,
                 arch: str = "resnet18", class_to_folder: Mapping[str, str] | None = None,
                 n_classes: int | None = None, batch_size: int = 16,
                 extensions: Sequence[str] = (".jpg", ".jpeg", ".png"), model=None):
        from spcomapgan.observe import scene_cnn

        self.class_names = _class_list(class_names)
        self.image_root = Path(image_root)
        if not self.image_root.is_dir():
            raise FileNotFoundError(f"image_root: no image folder at {self.image_root}")
        self.batch_size = _pos_int("batch_size", batch_size)
        if model is None:
            if weights is None:
                raise ValueError("weights: a local weights file is required (nothing is downloaded)")
            model = scene_cnn.load_scene_cnn(arch, weights, n_classes)
        self.model = model
        self._classify = scene_cnn.classify
        cmap = dict(class_to_folder or {})
        exts = {e.lower() for e in extensions}
        self.images: dict[str, list[Path]] = {}
        for c in self.class_names:
            folder = self.image_root / cmap.get(c, c)
            files = sorted(p for p in folder.iterdir() if p.suffix.lower() in exts) if folder.is_dir() else []
            self.images[c] = files
        self.cache: dict[Path, np.ndarray] = {}

    def features_of(self, paths: Sequence[Path]) -> np.ndarray:
        todo = [p for p in dict.fromkeys(paths) if p not in self.cache]
        if todo:
            for p, v in zip(todo, self._classify(self.model, todo, batch_size=self.batch_size)):
                self.cache[p] = v
        return np.stack([self.cache[p] for p in paths]) if paths else np.zeros((0, 0))

    def sample(self, classes, rng) -> np.ndarray:
        classes = _class_indices("classes", classes, len(self.class_names))
        rng = as_rng(rng, "rng")
        paths = []
        for c in classes:
            files = self.images[self.class_names[c]]
            if not files:
                raise ValueError(f"image_root: class {self.class_names[c]!r} has no images under {self.image_root}")
            paths.append(files[int(rng.integers(len(files)))])
        return self.features_of(paths)


# --------------------------------------------------------------------------- words

WORD_TEMPLATES: dict[str, tuple[str, ...]] = {
    "place": ("this is the {place}", "here is the {place}", "we are in the {place}", "{place}"),
    "place_object": ("the {object} is in the {place}", "this {place} has a {object}"),
    "object": ("there is a {object} here", "look at the {object}", "the {object}"),
    "local": ("this is {local}", "we are in {local}", "{local}"),
}
"""Sentence templates by kind; ``{place}`` a place name or synonym, ``{object}`` a typical
object, ``{local}`` a local name ("John's room")."""

TEMPLATE_WEIGHTS: dict[str, float] = {"place": 0.55, "place_object": 0.2, "object": 0.15, "local": 0.1}
"""Probability of each template kind; kinds a class cannot fill are dropped and the rest renormalised."""

DEFAULT_PERSON_NAMES = ("John", "Mary", "Ken", "Yuki", "Emma", "Taro", "Hanako", "Alex", "Sara", "Tom",
                        "Aiko", "Lucas")

_BEDROOM_LOCAL = ("{person}'s room", "{person}'s bedroom")

DEFAULT_VOCAB: dict[str, dict[str, tuple[str, ...]]] = {
    "living_room": {"names": ("living room", "living", "lounge"),
                    "objects": ("sofa", "tv", "television", "coffee table", "armchair")},
    "kitchen": {"names": ("kitchen", "kitchenette"),
                "objects": ("refrigerator", "fridge", "stove", "sink", "microwave", "kettle")},
    "dining_room": {"names": ("dining room", "dining"), "objects": ("dining table", "chair", "plates")},
    "bedroom": {"names": ("bedroom", "sleeping room"), "objects": ("bed", "pillow", "wardrobe", "nightstand"),
                "local": _BEDROOM_LOCAL},
    "bathroom": {"names": ("bathroom", "bath", "shower room"), "objects": ("bathtub", "shower", "shampoo")},
    "toilet": {"names": ("toilet", "restroom", "lavatory"), "objects": ("toilet paper", "flush")},
    "washroom": {"names": ("washroom", "washing room", "laundry room"),
                 "objects": ("washing machine", "washbasin", "mirror", "towel", "toothbrush")},
    "closet": {"names": ("closet", "storeroom"), "objects": ("clothes", "hanger", "shelf", "boxes")},
    "storage": {"names": ("storage", "storeroom", "closet"), "objects": ("boxes", "shelf", "vacuum cleaner")},
    "balcony": {"names": ("balcony", "veranda", "terrace"), "objects": ("plants", "clothesline", "railing")},
    "corridor": {"names": ("corridor", "hallway", "hall"), "objects": ("picture", "light switch")},
    "entrance": {"names": ("entrance", "entryway", "front door"), "objects": ("shoes", "shoe rack", "umbrella")},
    "office": {"names": ("office", "study"), "objects": ("desk", "computer", "bookshelf"),
               "local": ("{person}'s office", "{person}'s study")},
    "garage": {"names": ("garage",), "objects": ("car", "bicycle", "tools")},
}
"""Default words per class: ``names`` (first = the primary place name), ``objects``, ``local``
(templates with ``{person}``). Keys are matched to class names after lower-casing and mapping
non-alphanumerics to ``_``; a few aliases apply (restroom -> toilet, washing_room -> washroom,
hallway/hall -> corridor, entryway/lobby -> entrance, study -> office, wardrobe -> storage)."""

_VOCAB_ALIASES = {
    "living": "living_room", "lounge": "living_room", "restroom": "toilet", "wc": "toilet",
    "lavatory": "toilet", "washing_room": "washroom", "laundry_room": "washroom", "laundry": "washroom",
    "hallway": "corridor", "hall": "corridor", "entryway": "entrance", "lobby": "entrance",
    "foyer": "entrance", "genkan": "entrance", "study": "office", "wardrobe": "storage",
    "dining": "dining_room", "bath": "bathroom", "shower": "bathroom", "shower_room": "bathroom",
}


TOKEN_PATTERN = r"(?u)\b\w+(?:'\w+)*\b"
"""Bag-of-words tokens: word characters, optionally joined by apostrophes ("john's")."""

_TOKEN_RE = re.compile(TOKEN_PATTERN)


def _preprocess_text(s: str) -> str:
    return s.lower().replace("\u2019", "'").replace("\u2018", "'")


def _template_stop_words(templates: Mapping[str, Sequence[str]]) -> frozenset[str]:
    words = set()
    for ts in templates.values():
        for t in ts:
            words.update(_TOKEN_RE.findall(_preprocess_text(re.sub(r"\{\w+\}", " ", t))))
    return frozenset(words | {"a", "an"})


TEMPLATE_STOP_WORDS = _template_stop_words(WORD_TEMPLATES)
"""Filler words of :data:`WORD_TEMPLATES`, dropped by :func:`bag_of_words` by default."""


class Utterances(NamedTuple):
    words: list[str]
    word_class: np.ndarray
    local_names: dict[int, str]


def _str_tuple(name: str, v) -> tuple[str, ...]:
    if isinstance(v, str):
        v = (v,)
    if not isinstance(v, Sequence) or not v or not all(isinstance(s, str) and s.strip() for s in v):
        raise ValueError(f"{name}: expected a non-empty list of non-empty strings, got {v!r}")
    return tuple(s.strip() for s in v)


class WordModel:
    """Utterances about the places a robot visits.

    Per step, with probability ``p_speak``, one sentence from :data:`WORD_TEMPLATES` (kind
    drawn by ``template_weights``) about the step's class: ``{place}`` is the primary place
    name with probability ``p_primary``, else a uniform synonym; ``{object}`` a uniform
    typical object; ``{local}`` the local name of the step's room ("John's room"), where the
    class has ``local`` templates: each such room instance of a home gets a distinct person
    from ``person_names`` (drawn per home; reused only when rooms outnumber names).

    ``vocab`` overrides :data:`DEFAULT_VOCAB` per class name: ``{class: {"names": [...],
    "objects": [...], "local": [...]}}`` (given keys replace the defaults; a plain list means
    ``names``). A class with no default entry uses its name's tokens as its only place name
    ("Dining_Room" -> "dining room") and no objects or local names.

    ``word_noise``: exactly ``round(word_noise * n)`` (at least one when ``> 0``) of the
    ``n`` utterances of a home describe a wrong class, drawn uniformly among the other
    classes present in the home (``noise_classes="home"``; all classes when the home has
    one class) or among all other classes (``"all"``); such utterances use no local name.
    """

    def __init__(
        self,
        class_names: Sequence[str],
        p_speak: float = 0.3,
        word_noise: float = 0.0,
        vocab: Mapping[str, Any] | None = None,
        person_names: Sequence[str] | None = None,
        templates: Mapping[str, Sequence[str]] | None = None,
        template_weights: Mapping[str, float] | None = None,
        p_primary: float = 0.6,
        noise_classes: str = "home",
    ):
        self.class_names = _class_list(class_names)
        self.p_speak = _number("p_speak", p_speak, 0.0, 1.0)
        self.word_noise = _number("word_noise", word_noise, 0.0, 1.0, hi_open=True)
        if self.word_noise > 0 and len(self.class_names) < 2:
            raise ValueError("word_noise: needs at least two classes")
        self.p_primary = _number("p_primary", p_primary, 0.0, 1.0)
        if noise_classes not in ("home", "all"):
            raise ValueError(f"noise_classes: expected 'home' or 'all', got {noise_classes!r}")
        self.noise_classes = noise_classes
        self.person_names = _str_tuple("person_names", DEFAULT_PERSON_NAMES if person_names is None else person_names)
        tmpl = dict(WORD_TEMPLATES if templates is None else templates)
        self.templates = {k: _str_tuple(f"templates[{k!r}]", v) for k, v in tmpl.items()}
        w = dict(TEMPLATE_WEIGHTS if template_weights is None else template_weights)
        for k, v in w.items():
            if k not in self.templates:
                raise ValueError(f"template_weights: kind {k!r} has no templates (kinds: {sorted(self.templates)})")
            _number(f"template_weights[{k!r}]", v, 0.0)
        if not any(v > 0 for v in w.values()):
            raise ValueError("template_weights: at least one kind needs a positive weight")
        self.template_weights = {k: float(v) for k, v in w.items()}

        vocab = {} if vocab is None else vocab
        if not isinstance(vocab, Mapping):
            raise ValueError(f"vocab: expected a mapping class -> words, got {type(vocab).__name__}")
        unknown = sorted(set(vocab) - set(self.class_names))
        if unknown:
            raise ValueError(f"vocab: classes {unknown} are not in class_names {self.class_names}")
        self.entries: list[dict[str, tuple[str, ...]]] = []
        for c in self.class_names:
            key = norm_key(c)
            key = key if key in DEFAULT_VOCAB else _VOCAB_ALIASES.get(key, key)
            base = dict(DEFAULT_VOCAB.get(key, {"names": (" ".join(name_tokens(c)) or c,)}))
            over = vocab.get(c, {})
            if isinstance(over, (str, Sequence)) and not isinstance(over, Mapping):
                over = {"names": over}
            if not isinstance(over, Mapping):
                raise ValueError(f"vocab[{c!r}]: expected a mapping or a list of names, got {over!r}")
            bad = sorted(set(over) - {"names", "objects", "local"})
            if bad:
                raise ValueError(f"vocab[{c!r}]: unknown keys {bad} (expected names, objects, local)")
            base.update(over)
            entry = {"names": _str_tuple(f"vocab[{c!r}].names", base["names"])}
            for k in ("objects", "local"):
                v = base.get(k, ())
                entry[k] = () if v is None or (isinstance(v, Sequence) and not isinstance(v, str) and len(v) == 0) \
                    else _str_tuple(f"vocab[{c!r}].{k}", v)
            if any("{person}" not in t for t in entry["local"]):
                raise ValueError(f"vocab[{c!r}].local: every local-name template needs '{{person}}'")
            self.entries.append(entry)

    def place_word(self, cls: int | str) -> str:
        """The single word that names class ``cls``: the first token of its primary place
        name that is not generic ("room", "area", "space"); e.g. living_room -> "living"."""
        i = self.class_names.index(cls) if isinstance(cls, str) else int(cls)
        toks = _TOKEN_RE.findall(_preprocess_text(self.entries[i]["names"][0]))
        good = [t for t in toks if t not in GENERIC_TOKENS]
        return (good or toks or [self.class_names[i].lower()])[0]

    @property
    def place_words(self) -> list[str]:
        return [self.place_word(i) for i in range(len(self.class_names))]

    def _sentence(self, k: int, local: str | None, rng: np.random.Generator) -> str:
        e = self.entries[k]
        kinds, weights = [], []
        for kind, w in self.template_weights.items():
            if w <= 0:
                continue
            ts = self.templates[kind]
            need_obj = any("{object}" in t for t in ts)
            need_loc = any("{local}" in t for t in ts)
            if (need_obj and not e["objects"]) or (need_loc and local is None):
                continue
            kinds.append(kind)
            weights.append(w)
        if not kinds:
            kinds, weights = ["__place__"], [1.0]
        p = np.asarray(weights) / np.sum(weights)
        kind = kinds[int(rng.choice(len(kinds), p=p))]
        t = "{place}" if kind == "__place__" else self.templates[kind][int(rng.integers(len(self.templates[kind])))]
        names = e["names"]
        if len(names) == 1 or rng.random() < self.p_primary:
            place = names[0]
        else:
            place = names[1 + int(rng.integers(len(names) - 1))]
        obj = e["objects"][int(rng.integers(len(e["objects"])))] if e["objects"] else place
        text = t.format(place=place, object=obj, local=local or place)
        return re.sub(r"\b([Aa]) (?=[aeiouAEIOU])", r"\1n ", text)  # "a armchair" -> "an armchair"

    def sample(self, classes, rooms, rng, home_classes=None) -> Utterances:
        """Utterances for steps of class ``classes`` in room instances ``rooms`` (``(T,)``, ``-1``
        when unknown). ``home_classes``: the classes present in the home (for ``word_noise``;
        default the classes of ``classes``)."""
        L = len(self.class_names)
        classes = _class_indices("classes", classes, L)
        rooms = np.asarray(rooms)
        if rooms.shape != classes.shape or not (np.issubdtype(rooms.dtype, np.integer) or rooms.size == 0):
            raise ValueError(f"rooms: expected a ({classes.size},) integer array, got shape {rooms.shape}")
        rng = as_rng(rng, "rng")
        T = classes.size
        if home_classes is None:
            home = np.unique(classes)
        else:
            home = np.unique(_class_indices("home_classes", np.asarray(home_classes).reshape(-1), L))

        # local names: one person per room instance of a class with local templates
        local_rooms = sorted({int(r) for r, c in zip(rooms, classes) if r >= 0 and self.entries[c]["local"]})
        order = rng.permutation(len(self.person_names))
        owners: dict[int, str] = {}
        for j, r in enumerate(local_rooms):
            i = order[j] if j < order.size else int(rng.integers(len(self.person_names)))
            owners[r] = self.person_names[int(i)]
        room_class = {int(r): int(c) for r, c in zip(rooms, classes) if r >= 0}
        local_text: dict[int, str] = {}
        for r, person in owners.items():
            ts = self.entries[room_class[r]]["local"]
            local_text[r] = ts[int(rng.integers(len(ts)))].format(person=person)

        speak = np.flatnonzero(rng.random(T) < self.p_speak)
        word_class = np.full(T, -1, np.int64)
        word_class[speak] = classes[speak]
        noisy = np.zeros(T, bool)
        if self.word_noise > 0 and speak.size:
            m = min(speak.size, max(1, round_half_up(self.word_noise * speak.size)))
            pick = speak[rng.choice(speak.size, size=m, replace=False)]
            pool_home = home if (self.noise_classes == "home" and home.size >= 2) else np.arange(L)
            for t in pick:
                pool = pool_home[pool_home != classes[t]]
                if pool.size == 0:
                    pool = np.setdiff1d(np.arange(L), [classes[t]])
                word_class[t] = int(pool[int(rng.integers(pool.size))])
            noisy[pick] = True

        words = [""] * T
        for t in speak:
            k = int(word_class[t])
            local = None if noisy[t] else local_text.get(int(rooms[t]))
            words[t] = self._sentence(k, local, rng)
        return Utterances(words, word_class, owners)


# --------------------------------------------------------------------------- synthesis


def _room_classes(labels: np.ndarray, rooms: np.ndarray, n_classes: int) -> np.ndarray:
    """Class of every room instance (majority label of its labelled cells), -1 if none."""
    m = (rooms >= 0) & (labels >= 0)
    if not m.any():
        return np.zeros(0, np.int64)
    R = int(rooms[m].max()) + 1
    votes = np.zeros((R, n_classes), np.int64)
    np.add.at(votes, (rooms[m].astype(np.int64), labels[m].astype(np.int64)), 1)
    return np.where(votes.sum(1) > 0, votes.argmax(1), -1)


def _check_model_classes(name: str, model, class_names: list[str]) -> None:
    own = getattr(model, "class_names", None)
    if own is not None and list(own) != class_names:
        raise ValueError(f"{name}: built for classes {list(own)}, but the home uses {class_names}")


def synthesise(occupancy, labels, rooms, class_names, rng, n_steps: int, features_model,
               word_model: WordModel | None = None) -> Observations:
    """Pseudo-observations of one home: path, image features, words (module docstring).

    ``features_model``: any object with ``sample(classes, rng) -> (T, K)`` (and, if it has
    ``class_names``, the same class list); ``word_model``: a :class:`WordModel` or ``None``
    (nobody speaks; the home still gets its features).
    """
    class_names = _class_list(class_names)
    L = len(class_names)
    occupancy = _grid("occupancy", occupancy)
    labels = _grid("labels", labels, occupancy.shape)
    rooms = _grid("rooms", rooms, occupancy.shape)
    if labels.size and labels.max() >= L:
        raise ValueError(f"labels: class index {int(labels.max())} out of range for {L} class names")
    if labels.size and labels.min() < NO_LABEL:
        raise ValueError(f"labels: values must be >= {NO_LABEL}")
    _check_model_classes("features_model", features_model, class_names)
    if word_model is not None:
        _check_model_classes("word_model", word_model, class_names)
    rng = as_rng(rng, "rng")
    path_rng, feat_rng, word_rng = rng.spawn(3)

    cells = robot_path(occupancy, labels, rooms, path_rng, n_steps)
    G = occupancy.shape[0]
    free = occupancy == FREE
    lab_flat = labels.reshape(-1)
    true_class = lab_flat[cells].astype(np.int64)

    room_cls = _room_classes(labels, rooms, L)
    _, vroom = geodesic_seeds(free, np.where(free & (labels >= 0), rooms, -1))
    view_room = vroom.reshape(-1)[cells].astype(np.int64)
    view_class = true_class.copy()
    fill = (view_class < 0) & (view_room >= 0)
    view_class[fill] = room_cls[view_room[fill]]
    if (view_class < 0).any():  # no room instance near: nearest label instead
        _, vlab = geodesic_seeds(free, labels)
        rest = view_class < 0
        view_class[rest] = vlab.reshape(-1)[cells[rest]]
    if (view_class < 0).any():
        raise ValueError("labels: some path cells see no labelled cell")
    own_room = rooms.reshape(-1)[cells].astype(np.int64)
    step_room = np.where((true_class >= 0) & (own_room >= 0), own_room, view_room)

    feats = np.asarray(features_model.sample(view_class, feat_rng))
    feats = _check_features("features", feats, n_rows=cells.size,
                            n_cols=getattr(features_model, "n_scene_classes", None))
    if word_model is None:
        words, word_class, owners = [""] * cells.size, np.full(cells.size, -1, np.int64), {}
    else:
        home_classes = np.unique(labels[labels >= 0])
        words, word_class, owners = word_model.sample(view_class, step_room, word_rng, home_classes=home_classes)
    return Observations(cells, feats, words, true_class, G, view_class=view_class,
                        word_class=word_class, local_names=owners)


# --------------------------------------------------------------------------- counts


def _words_of(obs_or_words) -> list[str]:
    if isinstance(obs_or_words, Observations):
        return list(obs_or_words.words)
    if isinstance(obs_or_words, str):
        raise ValueError("words: expected a list of utterances, got a single string")
    items = list(obs_or_words)
    if items and all(isinstance(o, Observations) for o in items):
        return [w for o in items for w in o.words]
    if not all(isinstance(w, str) for w in items):
        raise ValueError("words: expected Observations, a list of Observations, or a list of strings")
    return items


def bag_of_words(obs_or_words, vocabulary: Sequence[str] | None = None, tfidf: bool = False,
                 stop_words: str | Sequence[str] | None = "templates", sparse_output: bool = False):
    """Bag of words ``(counts (T, V), vocabulary)`` of utterances (scikit-learn ``CountVectorizer``).

    ``obs_or_words``: an :class:`Observations`, a list of them (rows concatenated in order)
    or a list of strings. Tokens follow :data:`TOKEN_PATTERN` (``"john's"`` kept whole),
    lower-cased. ``vocabulary``: fixed column words (others ignored); ``None`` fits the
    sorted vocabulary of these utterances, dropping ``stop_words`` (``"templates"``:
    :data:`TEMPLATE_STOP_WORDS`; ``"english"``: scikit-learn's list; a list; or ``None``).
    Utterances without any token (everyone silent) give a ``(T, 0)`` matrix and an empty
    vocabulary, not an error. ``tfidf``: apply ``TfidfTransformer`` (float result).
    Returns a dense array (int64 counts, float64 tf-idf) unless ``sparse_output``.
    """
    from sklearn.feature_extraction.text import CountVectorizer, TfidfTransformer

    words = _words_of(obs_or_words)
    if len(words) == 0:
        raise ValueError("words: empty list of utterances (no observation steps)")
    if vocabulary is not None:
        vocabulary = list(_str_tuple("vocabulary", vocabulary)) if len(vocabulary) else []
        vocabulary = [_preprocess_text(v) for v in vocabulary]
        if len(set(vocabulary)) != len(vocabulary):
            raise ValueError("vocabulary: entries must be unique (after lower-casing)")
        stops = None
    elif stop_words == "templates":
        stops = sorted(TEMPLATE_STOP_WORDS)
    elif stop_words is None or stop_words == "english":
        stops = stop_words
    elif isinstance(stop_words, str):
        raise ValueError(f"stop_words: expected 'templates', 'english', a list or None, got {stop_words!r}")
    else:
        stops = sorted(_preprocess_text(s) for s in _str_tuple("stop_words", stop_words)) if len(stop_words) else None
    T = len(words)
    if vocabulary is not None and not vocabulary:
        X = sparse.csr_matrix((T, 0), dtype=np.int64)
        vocab: list[str] = []
    else:
        cv = CountVectorizer(token_pattern=TOKEN_PATTERN, preprocessor=_preprocess_text,
                             stop_words=stops, vocabulary=vocabulary, dtype=np.int64)
        try:
            X = cv.fit_transform(words)
            vocab = list(cv.get_feature_names_out())
        except ValueError as exc:
            if "empty vocabulary" not in str(exc):
                raise
            X = sparse.csr_matrix((T, 0), dtype=np.int64)
            vocab = []
    X = sparse.csr_matrix(X)
    if tfidf and X.shape[1]:
        X = sparse.csr_matrix(TfidfTransformer().fit_transform(X))
    elif tfidf:
        X = X.astype(np.float64)
    return (X if sparse_output else X.toarray()), vocab


def to_counts(prob_vectors, scale: float = 100) -> np.ndarray:
    """SpCoMapping's feature counts ``floor(p * scale)`` as int64 (``1e-9`` tolerance)."""
    p = _check_features("prob_vectors", prob_vectors)
    scale = _number("scale", scale, 0.0, lo_open=True)
    return np.floor(p.astype(np.float64) * scale + 1e-9).astype(np.int64)


def aggregate(cells, feature_counts, word_counts, grid_size: int, occupancy=None):
    """Per-cell sums ``(F (G*G, K), S (G*G, V), observed (G*G,) bool)`` of per-step counts.

    ``cells``: ``(T,)`` flat indices; ``feature_counts``: ``(T, K)``; ``word_counts``:
    ``(T, V)`` dense or scipy-sparse (sparse in, sparse CSR out) or ``None`` (``V = 0``).
    With ``occupancy`` every cell must be ``FREE``. One sparse indicator product, no loop.
    """
    G = _pos_int("grid_size", grid_size)
    cells = np.asarray(cells)
    if cells.ndim != 1 or not (np.issubdtype(cells.dtype, np.integer) or cells.size == 0):
        raise ValueError(f"cells: expected a 1-D integer array, got shape {cells.shape} dtype {cells.dtype}")
    cells = cells.astype(np.int64)
    T = cells.size
    if T and (cells.min() < 0 or cells.max() >= G * G):
        raise ValueError(f"cells: flat indices must lie in [0, {G * G}) for grid_size {G}")
    if occupancy is not None:
        occupancy = _grid("occupancy", occupancy)
        if occupancy.shape[0] != G:
            raise ValueError(f"occupancy: grid size {occupancy.shape[0]} differs from grid_size {G}")
        bad = occupancy.reshape(-1)[cells] != FREE
        if bad.any():
            raise ValueError(f"cells: {int(bad.sum())} steps lie on non-free cells")
    fc = _check_features("feature_counts", feature_counts, n_rows=T)
    M = sparse.csr_matrix((np.ones(T, dtype=fc.dtype if fc.dtype.kind in "iu" else np.float64),
                           (cells, np.arange(T))), shape=(G * G, T))
    F = np.asarray(M @ fc)
    if word_counts is None:
        S = np.zeros((G * G, 0), dtype=np.int64)
    elif sparse.issparse(word_counts):
        wc = sparse.csr_matrix(word_counts)
        if wc.shape[0] != T:
            raise ValueError(f"word_counts: {wc.shape[0]} rows, expected {T} (one per step)")
        if wc.nnz and (not np.isfinite(wc.data).all() or (wc.data < 0).any()):
            raise ValueError("word_counts: contains NaN, infinite or negative values")
        S = sparse.csr_matrix(M.astype(wc.dtype) @ wc)
    else:
        wc = _check_features("word_counts", word_counts, n_rows=T)
        S = np.asarray(M.astype(wc.dtype) @ wc)
    observed = np.bincount(cells, minlength=G * G) > 0
    return F, S, observed


def aggregate_observations(obs: Observations, vocabulary: Sequence[str] | None = None, scale: float = 100,
                           tfidf: bool = False, stop_words="templates"):
    """``(F, S, observed, vocabulary)`` of one home: :func:`to_counts` of the features,
    :func:`bag_of_words` of the words, :func:`aggregate` per cell."""
    if len(obs) == 0:
        raise ValueError("obs: no observation steps")
    wc, vocab = bag_of_words(obs, vocabulary=vocabulary, tfidf=tfidf, stop_words=stop_words)
    F, S, observed = aggregate(obs.cells, to_counts(obs.features, scale), wc, obs.grid_size)
    return F, S, observed, vocab


# --------------------------------------------------------------------------- config

_PLACE_KEYS = {"n_scene_classes", "concentration", "shared", "seed", "floor", "shared_weight",
               "common_weight", "n_own", "n_shared", "n_common", "confusion"}
_BANK_KEYS = {"root", "homes", "place_names", "class_to_place", "max_distance"}
_CNN_KEYS = {"image_root", "weights", "arch", "class_to_folder", "n_classes", "batch_size", "extensions"}
_WORD_KEYS = {"p_speak", "word_noise", "vocab", "person_names", "templates", "template_weights",
              "p_primary", "noise_classes"}


def _plain(v):
    """OmegaConf containers / tuples -> plain dicts and lists."""
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)) or (isinstance(v, Sequence) and not isinstance(v, str)):
        return [_plain(x) for x in v]
    return v


def _resolve(path, base_dir) -> Path:
    p = Path(path)
    return p if p.is_absolute() or base_dir is None else Path(base_dir) / p


def features_model_from_config(cfg: Mapping[str, Any], class_names: Sequence[str], base_dir=None):
    """A features model from an ``observe.features`` section: ``name`` (``place_model``,
    ``bank`` or ``cnn``) plus that model's keyword arguments (relative paths resolved
    against ``base_dir``). Unknown keys raise ``ValueError``."""
    cfg = _plain(dict(cfg))
    name = cfg.pop("name", "place_model")
    allowed = {"place_model": _PLACE_KEYS, "bank": _BANK_KEYS, "cnn": _CNN_KEYS}
    if name not in allowed:
        raise ValueError(f"features.name: expected one of {sorted(allowed)}, got {name!r}")
    extra = sorted(set(cfg) - allowed[name])
    if extra:
        raise ValueError(f"features: unknown keys {extra} for {name} (allowed: {sorted(allowed[name])})")
    if name == "place_model":
        return PlaceModelFeatures(class_names, **cfg)
    if name == "bank":
        if cfg.get("root") is None:
            raise ValueError("features.root: the bank needs the SIGVerse data folder")
        root = _resolve(cfg.pop("root"), base_dir)
        if "place_names" in cfg and cfg["place_names"] is None:
            cfg.pop("place_names")
        return BankFeatures.from_sigverse(root, class_names=class_names, **cfg)
    for key in ("image_root", "weights"):
        if cfg.get(key) is None:
            raise ValueError(f"features.{key}: required for the cnn features")
        cfg[key] = _resolve(cfg[key], base_dir)
    return CnnFeatures(class_names=class_names, **cfg)


def word_model_from_config(cfg: Mapping[str, Any] | None, class_names: Sequence[str]) -> WordModel:
    """A :class:`WordModel` from an ``observe.words`` section (its keyword arguments)."""
    cfg = _plain(dict(cfg or {}))
    extra = sorted(set(cfg) - _WORD_KEYS)
    if extra:
        raise ValueError(f"words: unknown keys {extra} (allowed: {sorted(_WORD_KEYS)})")
    return WordModel(class_names, **cfg)

