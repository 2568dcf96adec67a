"""The taught-homes protocols on procedural validation homes (docs/method.md#taught-homes).

The shared taught homes are four; the settings of ``session.taught_homes`` are also checked on
homes of another kind that nothing here is scored on: the first ``homes`` plans of the
validation split (``data/raster``, the homes of ``session.validation``), each made a **taught
grid home** (:func:`taught_grid_homes`):

- every room of the plan is a place, in the plan's room order (the visiting order of a
  ``first:<f>`` protocol); up to ``positions_per_place`` of its free cells, drawn at random, are
  its positions;
- the name taught at a position is its class's usual word (the first of the aliases file's list),
  so every bedroom of a home is called the same, as in the 3LDK homes;
- the image at a position is a row of the feature bank for its class (``session.validation.features``).

:func:`evaluate_taught_grid` then runs the protocols of :func:`~spcomapgan.sessions.taught_homes.teach_index`
as :func:`~spcomapgan.sessions.taught_eval.evaluate_home` does: the taught positions alone are
counted and fitted (:func:`~spcomapgan.sessions.mapping.fit_method`, the method's section as
map-session merges it), and every other position is asked its cell's name. Positions are cell
centres here, so the gate at positions and the gate at cells coincide (``name_gate_m`` becomes
``name_gate`` cells with each home's cell size). The baseline is the name taught at the nearest
taught position (Euclidean, metres). The counts are those of
:data:`~spcomapgan.sessions.taught_eval.COUNTS`.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.core.grid import FREE
from spcomapgan.observe.features import features_model_from_config
from spcomapgan.raster.shards import load_split
from spcomapgan.sessions.mapping import dictionary_vocabulary, fit_method, gate_in_cells, session_counts
from spcomapgan.sessions.realspace import BASELINE_EUCLIDEAN, nearest_utterance
from spcomapgan.sessions.taught_eval import score_answers
from spcomapgan.sessions.taught_homes import teach_index

__all__ = ["TaughtGridHome", "evaluate_taught_grid", "taught_grid_home", "taught_grid_homes"]


@dataclass
class TaughtGridHome:
    """One taught grid home: ``occupancy`` ``(G, G)``, ``metres_per_cell``, and per position
    ``cells`` ``(P,)`` (flat grid indices), ``names`` ``(P,)`` object, ``places`` ``(P,)`` int (the
    room) and ``features`` ``(P, K)``, positions in visiting order."""

    plan_id: str
    occupancy: np.ndarray
    metres_per_cell: float
    cells: np.ndarray
    names: np.ndarray
    places: np.ndarray
    features: np.ndarray

    def __len__(self) -> int:
        return int(self.cells.size)

    @property
    def xy(self) -> np.ndarray:
        """``(P, 2)`` metres of the positions' cell centres (row, column)."""
        G = self.occupancy.shape[1]
        return np.stack(np.divmod(self.cells, G), axis=1).astype(np.float64) * self.metres_per_cell


def taught_grid_home(plan_id: str, occupancy: np.ndarray, labels: np.ndarray, rooms: np.ndarray,
                     metres_per_cell: float, place_words: Sequence[Sequence[str]], features, rng,
                     positions_per_place: int = 15) -> TaughtGridHome | None:
    """One plan as a taught grid home (module docstring): ``occupancy``, ``labels`` (class per cell,
    ``-1`` none) and ``rooms`` (room id per cell, ``<= 0`` none) ``(G, G)``; ``features`` a features
    model (``sample(classes, rng)``); ``None`` for a plan without a room on free cells."""
    free = (np.asarray(occupancy) == FREE).reshape(-1)
    lab, room_of = np.asarray(labels).reshape(-1), np.asarray(rooms).reshape(-1)
    cells, names, places = [], [], []
    for room in np.unique(room_of[room_of > 0]):
        at = np.flatnonzero((room_of == room) & free & (lab >= 0))
        if at.size == 0:
            continue
        k = np.bincount(lab[at]).argmax()  # the room's class
        pick = np.sort(rng.choice(at, size=min(int(positions_per_place), at.size), replace=False))
        cells.append(pick)
        names += [place_words[k][0]] * pick.size
        places.append(np.full(pick.size, int(room)))
    if not cells:
        return None
    cells = np.concatenate(cells)
    return TaughtGridHome(str(plan_id), np.asarray(occupancy), float(metres_per_cell), cells,
                          np.asarray(names, dtype=object), np.concatenate(places), features.sample(lab[cells], rng))


def taught_grid_homes(raster_dir, vcfg: Mapping[str, Any], classes: Sequence[str], place_words: Sequence[Sequence[str]],
                      homes: int, positions_per_place: int = 15, base_dir=None) -> list[TaughtGridHome]:
    """The first ``homes`` validation plans of ``raster_dir`` as taught grid homes
    (:func:`taught_grid_home`, one seeded draw per plan); ``vcfg`` is ``session.validation`` (its
    ``features``), ``place_words`` one word list per class (the first word is the name taught)."""
    features = features_model_from_config(dict(vcfg["features"]), list(classes), base_dir=base_dir)
    split = load_split(raster_dir, "val", limit=int(homes))
    out = []
    for h, pid in enumerate(split["plan_ids"]):
        rng = np.random.default_rng(np.random.SeedSequence([h, 17]))
        home = taught_grid_home(pid, split["occupancy"][h], split["labels"][h], split["rooms"][h],
                                float(split["metres_per_cell"][h]), place_words, features, rng, positions_per_place)
        if home is not None:
            out.append(home)
    return out


def evaluate_taught_grid(homes: Sequence[TaughtGridHome], sections: Mapping[str, Mapping[str, Any]], method: str,
                         generator, classes: Sequence[str], place_words: Sequence[Sequence[str]],
                         protocols: Sequence[str], seeds: Sequence[int], count_scale: float = 100,
                         stop_words="english", dictionary: bool = True, gate_m: float | None = None,
                         progress: bool = True) -> pd.DataFrame:
    """One row per (home, protocol, seed, label) with the counts of ``taught_eval.COUNTS``,
    ``dictionary`` and ``seconds``:
    every ``sections`` label's hyperparameters (``infer.<method>`` with the session's overrides
    merged) and the nearest-taught-position baseline. ``gate_m`` (metres) sets ``name_gate``
    cells per home (:func:`~spcomapgan.sessions.mapping.gate_in_cells`, as map-session does); ``dictionary`` adds every place word to the vocabulary (the room-type
    dictionary)."""
    rows = []
    runs = [(p, s) for p in protocols for s in (seeds if not str(p).startswith("first:") else [0])]
    place_words = [list(w) for w in place_words]
    with tqdm(total=len(homes) * len(runs), desc="taught grid homes", unit="run", disable=not progress) as bar:
        for home in homes:
            G = home.occupancy.shape[0]
            for protocol, seed in runs:
                idx = teach_index(len(home), protocol, int(seed))
                taught = np.zeros(len(home), dtype=bool)
                taught[idx] = True
                questions = ~taught
                taught_place = np.isin(home.places, home.places[idx])

                def add(label, pred, seconds, uses_dictionary):
                    rows.append({"home": home.plan_id, "teaching": protocol, "seed": int(seed), "method": label,
                                 "dictionary": bool(uses_dictionary), "seconds": round(float(seconds), 3),
                                 **score_answers(pred, home.names, questions, taught_place, taught)})

                t0 = time.perf_counter()
                add(BASELINE_EUCLIDEAN, nearest_utterance(home.xy[idx], home.names[idx], home.xy),
                    time.perf_counter() - t0, False)
                said = [str(w) for w in home.names[idx]]
                vocab = dictionary_vocabulary(said, place_words, stop_words) if dictionary else None
                counts = session_counts(home.cells[idx], home.features[idx], home.cells[idx], said, G,
                                        count_scale, stop_words, vocab)
                for label, section in sections.items():
                    infer = gate_in_cells({method: section}, method, gate_m, home.metres_per_cell)
                    t0 = time.perf_counter()
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        model = fit_method(method, infer, generator, list(classes), place_words,
                                           home.occupancy, *counts, int(seed))
                    grid = np.asarray(model.predicted_place_names(place_words), dtype=object).reshape(-1)
                    add(label, grid[home.cells], time.perf_counter() - t0, dictionary)
                bar.update(1)
    return pd.DataFrame(rows)
