"""Pseudo-observations of a robot in a test home (docs/method.md#pseudo-observations).

A simulated robot tours a rasterised home; at every step ``t = 1..T`` it stands on a free
cell ``x_t``, records an image feature ``f_t`` (a probability vector over ``K`` scene
classes) and sometimes hears an utterance ``s_t``. :func:`synthesise` produces these
:class:`Observations`; :mod:`spcomapgan.observe.counts` turns them into the per-cell count
matrices ``F`` (``G*G x K``) and ``S`` (``G*G x V``) that the spatial-concept models
(docs/method.md#spatial-concepts) consume.

The path is :func:`spcomapgan.observe.tour.robot_path` (the tour policy: ``tour``); the
features come from a features model (:mod:`spcomapgan.observe.features`); the words from a
:class:`~spcomapgan.observe.words.WordModel`.

**What a step sees.** The *view class* of a step is the label of its cell; a free cell
without a label (a door, an unlabelled corner) sees the room that is geodesically nearest
(:func:`spcomapgan.core.geodesic.geodesic_seeds` over room instances; ties to the lowest room
index), i.e. the robot looks into a room. Features and utterances describe the view class;
``true_class`` keeps the cell's own label (``-1`` on unlabelled cells) for checks.

Randomness: :func:`synthesise` splits ``rng`` into three independent streams (path,
features, words; ``Generator.spawn``), so changing the word model leaves the path and the
features of a seed unchanged. Everything is deterministic given the seed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from spcomapgan.core.checks import as_rng, check_features, float_param, int_param
from spcomapgan.core.geodesic import geodesic_seeds
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.observe.checks import class_list, square_grid
from spcomapgan.observe.tour import robot_path
from spcomapgan.observe.words import WordModel

__all__ = ["Observations", "synthesise"]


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
        G = int_param("grid_size", self.grid_size, 1)
        self.grid_size = G
        cells = np.asarray(self.cells)
        if cells.ndim != 1 or not (np.issubdtype(cells.dtype, np.integer) or cells.size == 0):
            raise ValueError(f"cells: expected a 1-D integer array, got shape {cells.shape} dtype {cells.dtype}")
        cells = cells.astype(np.int64)
        if cells.size and (cells.min() < 0 or cells.max() >= G * G):
            raise ValueError(f"cells: flat indices must lie in [0, {G * G}) for grid_size {G}")
        T = cells.size
        self.cells = cells
        self.features = check_features("features", self.features, n_rows=T)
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

    @property
    def observed_mask(self) -> np.ndarray:
        """``(G, G)`` bool: the cells with at least one step (the ``observed`` of the counts)."""
        mask = np.zeros(self.grid_size * self.grid_size, dtype=bool)
        mask[self.cells] = True
        return mask.reshape(self.grid_size, self.grid_size)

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
        fraction = float_param("fraction", fraction, 0.0, maximum=1.0)
        n = int(math.floor(fraction * len(self) + 1e-9))
        return self.select(slice(0, n))

    def check_cells(self, occupancy) -> None:
        """Raise ``ValueError`` unless every step lies on a ``FREE`` cell of ``occupancy``."""
        occupancy = square_grid("occupancy", occupancy)
        if occupancy.shape[0] != self.grid_size:
            raise ValueError(f"occupancy: grid size {occupancy.shape[0]} differs from grid_size {self.grid_size}")
        bad = occupancy.reshape(-1)[self.cells] != FREE
        if bad.any():
            t = int(np.flatnonzero(bad)[0])
            r, c = divmod(int(self.cells[t]), self.grid_size)
            raise ValueError(f"cells: {int(bad.sum())} steps lie on non-free cells (first: step {t} at ({r}, {c}))")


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
               word_model: WordModel | None = None, tour: Mapping[str, Any] | None = None) -> Observations:
    """Pseudo-observations of one home: path, image features, words (module docstring).

    ``features_model``: any object with ``sample(classes, rng) -> (T, K)`` (and, if it has
    ``class_names``, the same class list); ``word_model``: a :class:`WordModel` or ``None``
    (nobody speaks; the home still gets its features). ``occupancy``, ``labels``, ``rooms``:
    ``(G, G)`` integer grids; ``n_steps``: ``T``; ``tour``: the tour policy of
    :func:`spcomapgan.observe.tour.robot_path` (``None``: greedy).
    """
    class_names = class_list(class_names)
    L = len(class_names)
    occupancy = square_grid("occupancy", occupancy)
    labels = square_grid("labels", labels, occupancy.shape)
    rooms = square_grid("rooms", rooms, occupancy.shape)
    if labels.size and labels.max() >= L:
        raise ValueError(f"labels: class index {int(labels.max())} out of range for {L} class names")
    if labels.size and labels.min() < NO_LABEL:
        raise ValueError(f"labels: values must be >= {NO_LABEL}")
    _check_model_classes("features_model", features_model, class_names)
    if word_model is not None:
        _check_model_classes("word_model", word_model, class_names)
    rng = as_rng(rng, "rng")
    path_rng, feat_rng, word_rng = rng.spawn(3)

    cells = robot_path(occupancy, labels, rooms, path_rng, n_steps, tour)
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
    feats = check_features("features", feats, n_rows=cells.size,
                           n_cols=getattr(features_model, "n_scene_classes", None))
    if word_model is None:
        words, word_class, owners = [""] * cells.size, np.full(cells.size, -1, np.int64), {}
    else:
        home_classes = np.unique(labels[labels >= 0])
        words, word_class, owners = word_model.sample(view_class, step_room, word_rng, home_classes=home_classes)
    return Observations(cells, feats, words, true_class, G, view_class=view_class,
                        word_class=word_class, local_names=owners)
