"""Choosing the session settings on procedural validation homes (docs/method.md#session-validation).

The settings ``map-session`` and the real-space benchmark use (``session.method_overrides``)
are chosen here, never on the recorded homes that are scored: the first ``homes`` plans of
the validation split are toured ``len(trials)`` times each (one tour per seed, like a
session's trials), with image features from ``features`` (the real Places205 bank,
``observe/features=bank``) and utterances from ``words``, a word model as sparse as the
recordings (one-word place names, one-word object names, ``wall``). Then, as in
:mod:`spcomapgan.sessions.realspace`, leave one trial out: a method learns from the other
trials and predicts the place name at the cells where the held-out trial's person said one;
the score is the fraction right, overall and at cells at least ``far_m`` from every
training utterance (``far_m`` metres).

:func:`coordinate_search` walks a method's ``grid`` one parameter at a time (each in turn
takes the value that scores best with the others at their current choice, ties to the
earlier value), so every tried point is also a row of the sensitivity table.

Two options make the tours less tidy than the observe stage's (both off by default): ``view``
draws each image for the class the camera looks at along the way instead of the robot's own
cell (:func:`camera_classes`), and ``conventions`` gives each tour's person a word of their own
for some classes (:func:`person_vocab`), as two people naming one place differently.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.completion.open_plan import open_interior_walls, zone_of_class
from spcomapgan.core.grid import FREE
from spcomapgan.observe.counts import aggregate_observations
from spcomapgan.observe.features import features_model_from_config
from spcomapgan.observe.observations import Observations, synthesise
from spcomapgan.observe.words import word_model_from_config
from spcomapgan.raster.shards import load_split
from spcomapgan.sessions.mapping import fit_method
from spcomapgan.sessions.realspace import far_from, nearest_utterance

__all__ = ["VIEWS", "TrialFold", "ValidationHome", "camera_classes", "coordinate_search", "evaluate_point",
           "nearest_utterance_cells", "person_vocab", "sampler_runner", "summary", "synthesise_homes", "trial_folds"]

VIEWS = ("cell", "along", "far")


@dataclass
class ValidationHome:
    """One validation plan: ``occupancy`` ``(G, G)``, ``labels`` (class per cell), ``plan_id``,
    ``metres_per_cell`` and its ``trials`` (one :class:`~spcomapgan.observe.observations.Observations`
    per tour)."""

    plan_id: str
    occupancy: np.ndarray
    labels: np.ndarray
    metres_per_cell: float
    trials: list[Observations]


def synthesise_homes(raster_dir, cfg: Mapping[str, Any], classes: Sequence[str], base_dir=None) -> list[ValidationHome]:
    """The validation homes of ``cfg`` (``homes``, ``trials`` seeds, ``n_steps``, ``tour``,
    ``features``, ``words``, ``view``, ``conventions``), toured once per trial seed; with
    probability ``p_open_all`` a home loses every interior wall, else with ``p_open`` the walls
    inside a zone (``open_zones``; :func:`~spcomapgan.completion.open_plan.open_interior_walls`,
    one draw per home). ``view`` other than ``"cell"``: each tour's images are drawn again for
    :func:`camera_classes`; ``conventions``: each tour's words come from :func:`person_vocab`."""
    features = features_model_from_config(dict(cfg["features"]), list(classes), base_dir=base_dir)
    words = word_model_from_config(dict(cfg["words"]), list(classes))
    view, conventions = str(cfg.get("view") or "cell"), dict(cfg.get("conventions") or {})
    if view not in VIEWS:
        raise ValueError(f"session.validation.view: expected one of {list(VIEWS)}, got {view!r}")
    unknown = sorted(set(conventions) - set(classes))
    if unknown:
        raise ValueError(f"session.validation.conventions: unknown classes {unknown} (the generator's: {list(classes)})")
    split = load_split(raster_dir, "val", limit=int(cfg["homes"]))
    p_open, p_open_all = float(cfg.get("p_open", 0.0)), float(cfg.get("p_open_all", 0.0))
    zone = zone_of_class(list(classes), cfg.get("open_zones"))
    homes = []
    for h, pid in enumerate(split["plan_ids"]):
        occ, lab, rooms = split["occupancy"][h], split["labels"][h], split["rooms"][h]
        u = np.random.default_rng(np.random.SeedSequence([h, 13])).random()
        if u < p_open_all:
            occ, lab, rooms = open_interior_walls(occ, lab, rooms)
        elif u < p_open_all + p_open:
            occ, lab, rooms = open_interior_walls(occ, lab, rooms, zone)
        trials = []
        for seed in cfg["trials"]:
            rng = np.random.default_rng(np.random.SeedSequence([int(seed), h, 7]))
            person = words
            if conventions:
                vocab = person_vocab(cfg["words"].get("vocab"), conventions,
                                     np.random.default_rng(np.random.SeedSequence([int(seed), h, 17])))
                person = word_model_from_config({**dict(cfg["words"]), "vocab": vocab}, list(classes))
            obs = synthesise(occ, lab, rooms, list(classes), rng, int(cfg["n_steps"]), features, person,
                             tour=dict(cfg.get("tour") or {}))
            if view != "cell":
                view_rng = np.random.default_rng(np.random.SeedSequence([int(seed), h, 11]))
                seen = camera_classes(occ, lab, obs.cells, view, view_rng)
                seen = np.where(seen >= 0, seen, obs.view_class)
                obs = replace(obs, features=np.asarray(features.sample(seen, view_rng)))
            trials.append(obs)
        homes.append(ValidationHome(str(pid), occ, lab, float(split["metres_per_cell"][h]), trials))
    return homes


def person_vocab(vocab: Mapping[str, Any] | None, conventions: Mapping[str, Sequence[str]],
                 rng: np.random.Generator) -> dict[str, Any]:
    """``vocab`` (a word model's, :class:`~spcomapgan.observe.words.WordModel`) with one person's
    words: for each class of ``conventions`` (class -> the names people use for it) the place name
    is one of its names, drawn uniformly (classes in sorted order) and said every time."""
    out = {k: (dict(v) if isinstance(v, Mapping) else {"names": list(v)}) for k, v in dict(vocab or {}).items()}
    for cls in sorted(conventions):
        names = list(conventions[cls])
        out[cls] = {**out.get(cls, {}), "names": [str(names[int(rng.integers(len(names)))])]}
    return out


def camera_classes(occupancy: np.ndarray, labels: np.ndarray, cells: np.ndarray, view: str,
                   rng: np.random.Generator) -> np.ndarray:
    """``(T,)`` the class each step's camera looks at, for a path of flat cells ``cells`` ``(T,)`` on
    ``(G, G)`` grids: on the ray from the step's cell (included) along the direction of travel (to
    the step's next other cell; the last steps keep the way they came) up to the first cell that is
    not free, a uniformly drawn labelled point (``view="along"``) or the last one (``"far"``);
    ``"cell"``: the cell's own label. ``-1`` where the ray meets no labelled cell."""
    G = occupancy.shape[0]
    cells = np.asarray(cells, dtype=np.int64)
    own = labels.reshape(-1)[cells].astype(np.int64)
    if view == "cell" or cells.size == 0:
        return own
    if view not in VIEWS:
        raise ValueError(f"view: expected one of {list(VIEWS)}, got {view!r}")
    rc = np.stack(np.divmod(cells, G), axis=1).astype(np.float64)
    # each step looks at the start of the next run of cells; a run with none after it, the way it came
    start = np.r_[True, cells[1:] != cells[:-1]]
    run = np.cumsum(start) - 1
    firsts = np.flatnonzero(start)
    heading = np.zeros((firsts.size, 2))
    heading[:-1] = rc[firsts[1:]] - rc[firsts[:-1]]
    if firsts.size > 1:
        heading[-1] = heading[-2]
    else:
        heading[-1] = (0.0, 1.0)  # a robot that never moves looks along its row
    heading /= np.linalg.norm(heading, axis=1, keepdims=True)
    d = heading[run]
    free = occupancy == FREE
    seen = np.full(cells.size, -1, np.int64)
    count = np.zeros(cells.size, np.int64)
    alive = np.ones(cells.size, bool)
    for s in np.arange(0, 4 * G + 1) * 0.5:  # the step's own cell, then half-cell steps across the grid
        r, c = np.rint(rc + d * s).astype(np.int64).T
        inside = (r >= 0) & (r < G) & (c >= 0) & (c < G)
        alive &= inside
        alive[alive] &= free[r[alive], c[alive]]
        if not alive.any():
            break
        lab = np.full(cells.size, -1, np.int64)
        lab[alive] = labels[r[alive], c[alive]]
        hit = lab >= 0
        count += hit
        # "along": reservoir sampling, each labelled point kept with probability 1 / (points so far)
        take = hit if view == "far" else hit & (rng.random(cells.size) * count < 1)
        seen[take] = lab[take]
    return seen


def _concat(trials: Sequence[Observations]) -> Observations:
    first = trials[0]
    return replace(
        first,
        cells=np.concatenate([t.cells for t in trials]),
        features=np.vstack([t.features for t in trials]),
        words=[w for t in trials for w in t.words],
        true_class=np.concatenate([t.true_class for t in trials]),
        view_class=None, word_class=None, local_names={},
    )


def _said(obs: Observations, place_names: set[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(cells, words)`` of the steps with an utterance (only whole-utterance place names when given)."""
    words = np.asarray([w.strip().lower() for w in obs.words], dtype=object)
    keep = words != ""
    if place_names is not None:
        keep &= np.isin(words, list(place_names))
    return obs.cells[keep], words[keep]


def _xy(cells: np.ndarray, G: int) -> np.ndarray:
    return np.stack([cells // G, cells % G], axis=1).astype(np.float64)


def nearest_utterance_cells(train_cells, train_words, cells, G: int) -> np.ndarray:
    """The word of the Euclidean-nearest training utterance (grid cells) for each target cell
    (:func:`~spcomapgan.sessions.realspace.nearest_utterance` on cell coordinates)."""
    return nearest_utterance(_xy(np.asarray(train_cells), G), train_words, _xy(np.asarray(cells), G))


MethodRunner = Callable[[ValidationHome, tuple, int], np.ndarray]
"""``(home, counts, seed) -> (G, G)`` predicted place-name grid."""


@dataclass(frozen=True)
class TrialFold:
    """One leave-one-trial-out fold of a validation home: the ``index``-th of the homes with tour
    ``held_out`` held out, the other tours ``train``, and the flat ``cells`` ``(n,)`` where the
    held-out tour said a scored place name, those names ``truth`` ``(n,)`` (lower case) and which are
    ``far`` ``(n,)`` bool from every training utterance."""

    index: int
    held_out: int
    home: ValidationHome
    train: Observations
    cells: np.ndarray
    truth: np.ndarray
    far: np.ndarray

    def predicted(self, predict: MethodRunner, count_scale: float) -> np.ndarray:
        """``(n,)`` the place names (lower case) of ``predict``'s grid at :attr:`cells`, fitted on the
        training tours' counts with this fold's seed."""
        counts = aggregate_observations(self.train, scale=count_scale, stop_words="english")
        seed = int(np.random.SeedSequence([self.index, self.held_out, 11]).generate_state(1)[0])
        grid = predict(self.home, counts, seed)
        return np.asarray([str(x).lower() for x in np.asarray(grid).reshape(-1)[self.cells]], dtype=object)


def trial_folds(homes: Sequence[ValidationHome], place_names: Sequence[str], far_m: float, label: str = "",
                progress: bool = False) -> Iterator[TrialFold]:
    """Every :class:`TrialFold` of ``homes`` whose held-out tour said one of ``place_names``."""
    names = {str(p).lower() for p in place_names}
    for h, home in enumerate(tqdm(homes, desc=label or "validation", unit="home", disable=not progress)):
        G, m = home.occupancy.shape[0], home.metres_per_cell
        for held, test in enumerate(home.trials):
            train = _concat([t for i, t in enumerate(home.trials) if i != held])
            cells, truth = _said(test, names)
            if cells.size == 0:
                continue
            any_cells, _ = _said(train)
            far = far_from(_xy(any_cells, G) * m, _xy(cells, G) * m, far_m)
            yield TrialFold(h, held, home, train, cells, truth, far)


def evaluate_point(homes: Sequence[ValidationHome], predict: MethodRunner | None, place_names: Sequence[str],
                   count_scale: float, far_m: float, label: str = "", progress: bool = False) -> pd.DataFrame:
    """Leave-one-trial-out rows (home, held_out, n, correct, n_far, correct_far) of one method;
    ``predict=None`` is the nearest-utterance baseline."""
    names = {str(p).lower() for p in place_names}
    rows = []
    for fold in trial_folds(homes, place_names, far_m, label, progress):
        if predict is None:
            tc, tw = _said(fold.train, names)
            pred = nearest_utterance_cells(tc, tw, fold.cells, fold.home.occupancy.shape[0])
        else:
            pred = fold.predicted(predict, count_scale)
        ok = pred == fold.truth
        rows.append({"home": fold.index, "held_out": fold.held_out, "n": int(fold.cells.size),
                     "correct": int(ok.sum()), "n_far": int(fold.far.sum()), "correct_far": int(ok[fold.far].sum())})
    return pd.DataFrame(rows)


def summary(rows: pd.DataFrame) -> dict[str, float]:
    """Utterance-weighted ``accuracy`` and ``accuracy_far`` of :func:`evaluate_point` rows, and
    ``score``, their mean (the search criterion: the map must win overall and where completion
    matters)."""
    n, nf = rows["n"].sum(), rows["n_far"].sum()
    acc = float(rows["correct"].sum() / n) if n else float("nan")
    far = float(rows["correct_far"].sum() / nf) if nf else float("nan")
    return {"score": (acc + far) / 2, "accuracy": acc, "accuracy_far": far, "utterances": int(n),
            "utterances_far": int(nf)}


def sampler_runner(method: str, section: Mapping[str, Any], generator, classes: list[str],
                   place_words: list[list[str]]) -> MethodRunner:
    """A :data:`MethodRunner` fitting ``method`` with the hyperparameters ``section``."""

    def run(home: ValidationHome, counts: tuple, seed: int) -> np.ndarray:
        F, S, observed, vocab = counts
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = fit_method(method, {method: dict(section)}, generator, classes, place_words, home.occupancy,
                               F, S, observed, vocab, seed)
        return model.predicted_place_names(place_words)

    return run


def coordinate_search(evaluate: Callable[[dict], dict[str, float]], base: Mapping[str, Any],
                      grid: Mapping[str, Sequence[Any]], criterion: str = "score", passes: int = 1,
                      progress: bool = True) -> tuple[dict[str, Any], pd.DataFrame]:
    """``passes`` passes over ``grid`` (``{param: values}``, in order) from ``base``: each parameter
    takes the value whose point scores best on ``criterion`` with the others at their current
    choice; its current value, when ``base`` (or an earlier step) sets it, competes too and keeps
    its place on a tie, other ties go to the earlier value. A parameter that ``base`` leaves to
    the constructor's default starts unset and that default does not compete, so such a step
    can lower the score: put a parameter in ``base`` to make its default a candidate.

    A *bundle* parameter has mappings as values (``{posterior: [{completion: argmax, output:
    final}, {completion: sample, output: mean}]}``): each value sets several parameters at once
    (the first bundle wins ties). ``evaluate``: point (the full section) -> scores; each distinct
    point is evaluated once.
    Returns the chosen section and one row per tried point (``pass``, ``param``, ``value`` and
    the scores; the base point has ``param`` ``""``).
    """
    current = dict(base)
    cache: dict[str, dict[str, float]] = {}

    def score(point):
        key = repr(sorted(point.items()))
        if key not in cache:
            cache[key] = evaluate(point)
        return cache[key]

    rows = [{"pass": 0, "param": "", "value": "", **score(current)}]
    steps = passes * sum(len(v) for v in grid.values())
    with tqdm(total=steps, desc="coordinate search", unit="point", disable=not progress) as bar:
        for n in range(1, int(passes) + 1):
            for param, values in grid.items():
                bundle = all(isinstance(v, Mapping) for v in values)
                best_value = None if bundle else current.get(param)
                best = score(current)[criterion] if (param in current and not bundle) else None
                for v in values:
                    point = {**current, **dict(v)} if bundle else {**current, param: v}
                    s = score(point)
                    rows.append({"pass": n, "param": param, "value": v, **s})
                    if best is None or s[criterion] > best + 1e-12:
                        best_value, best = v, s[criterion]
                    bar.update(1)
                if bundle:
                    current.update(dict(best_value))
                else:
                    current[param] = best_value
    return current, pd.DataFrame(rows)
