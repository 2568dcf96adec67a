"""The taught-homes evaluation (docs/method.md#taught-homes): teach a few positions, ask the rest.

For every teaching protocol (:func:`~spcomapgan.sessions.taught_homes.teach_index`: ``random:<f>``,
``first:<f>``) and seed, the map of a method is built from the taught positions alone
(:func:`~spcomapgan.sessions.taught_homes.taught_session`) and asked the room name at

- every other answerable position (the questions; accuracy ``acc``), split into positions whose
  place had a taught position (``acc_taught_place``) and positions of places never taught
  (``acc_untaught_place``: only a prior can name them);
- the taught positions themselves (``reproduced``: the map must give its teaching back).

The baselines answer with the name taught at the nearest taught position, Euclidean and
wall-aware (:func:`~spcomapgan.sessions.realspace.nearest_utterance`,
:func:`~spcomapgan.sessions.realspace.nearest_utterance_geodesic`). A method row may use the
room-type dictionary (the aliases file's words in the home's language, ``dictionary``); those two
baselines cannot use one. A third baseline, :class:`PriorBaseline`, uses the dictionary and the
training plans but no map: the nearest taught position's name within the gate, else the word of
the class the training plans cover most (what a map that only knows class shares would say).
Nothing of the untaught positions reaches a fit: only their positions and names reach the
scoring.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist
from tqdm import tqdm

from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.concepts.naming import gate_radii
from spcomapgan.sessions.mapping import build_semantic_map
from spcomapgan.sessions.realspace import BASELINE_EUCLIDEAN, BASELINE_GEODESIC, nearest_utterance, \
    nearest_utterance_geodesic
from spcomapgan.sessions.taught_homes import TaughtHome, answerable, taught_session, teach_index

__all__ = ["COUNTS", "PriorBaseline", "TaughtSpec", "evaluate_home", "score_answers", "summarise_taught"]

QUESTION_RADIUS_M = 0.5
"""Questions are asked at the positions within this distance of the map's free space, whatever a
method's settings (the rest lie on walls or outside the map: the misregistered places)."""

COUNTS = ("n", "correct", "n_taught_place", "correct_taught_place", "n_untaught_place", "correct_untaught_place",
          "n_taught", "reproduced")


@dataclass(frozen=True)
class TaughtSpec:
    """One method row: ``label`` printed, ``method`` a sampler of the registry run as map-session runs
    it, with the generator named ``checkpoint`` and ``session`` settings merged over the session
    configuration (e.g. ``{"aliases": {}}`` for a row without the dictionary)."""

    label: str
    method: str
    checkpoint: str
    session: Mapping[str, Any] | None = None
    dictionary: bool = True


@dataclass(frozen=True)
class PriorBaseline:
    """The name taught at the nearest taught position within ``gate_m`` metres (straight line), else
    ``word``: the dictionary's word for the class the training plans cover most (module docstring).

    With an ``arrangement`` (:class:`~spcomapgan.concepts.arrangement.ArrangementPrior`, metres)
    the answer beyond the gate is instead the name of the arrangement's homes most probable there,
    its share times ``arrangement_weight`` times the arrangement's factor of the taught names: the
    arrangement prior without a map; with ``same`` > 0 too, each name's gate is at most its
    ``same_name_radius(same)``, as cell naming's ``name_gate_same``."""

    gate_m: float
    word: str
    arrangement: ArrangementPrior | None = None
    arrangement_weight: float = 1.0
    same: float = 0.0

    @property
    def label(self) -> str:
        if self.arrangement is not None:
            per_name = f", gate per name at {self.same:g}" if self.same else ""
            return (f"nearest taught position within {self.gate_m:g} m, else the arrangement prior "
                    f"(weight {self.arrangement_weight:g}, smoothing {self.arrangement.smoothing:g}{per_name}, no map)")
        return f"nearest taught position within {self.gate_m:g} m, else {self.word} (largest training class)"

    def answer(self, taught_xy: np.ndarray, taught_names: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """``(N,)`` the answer at each position ``xy`` ``(N, 2)`` metres."""
        taught_xy = np.asarray(taught_xy, dtype=np.float64).reshape(-1, 2)
        xy = np.asarray(xy, np.float64).reshape(-1, 2)
        names = np.asarray(taught_names, dtype=object)
        d, i = cKDTree(taught_xy).query(xy)
        far = np.full(len(xy), self.word, dtype=object)
        gate = np.full(len(xy), float(self.gate_m))
        if self.arrangement is not None:
            heard, inverse = np.unique(names.astype(str), return_inverse=True)
            onehot = np.eye(len(heard))[inverse]  # (M, H)
            dist = cdist(xy, taught_xy)
            score = self.arrangement.log_share[None] + float(self.arrangement_weight) * self.arrangement.log_factor(
                dist, onehot, list(heard), self.arrangement.names)
            far = np.asarray(self.arrangement.names, dtype=object)[score.argmax(axis=1)]
            per_name = gate_radii(self.gate_m, list(heard), [list(heard)], self.arrangement, self.same)
            gate = per_name[inverse[i]]
        return np.where(d <= gate, names[i], far).astype(object)


def score_answers(pred: np.ndarray, truth: np.ndarray, questions: np.ndarray, taught_place: np.ndarray,
                  taught: np.ndarray) -> dict[str, int]:
    ok = np.asarray(pred, dtype=object) == np.asarray(truth, dtype=object)
    q = questions
    return {"n": int(q.sum()), "correct": int(ok[q].sum()),
            "n_taught_place": int((q & taught_place).sum()), "correct_taught_place": int(ok[q & taught_place].sum()),
            "n_untaught_place": int((q & ~taught_place).sum()),
            "correct_untaught_place": int(ok[q & ~taught_place].sum()),
            "n_taught": int(taught.sum()), "reproduced": int(ok[taught].sum())}


def evaluate_home(home: TaughtHome, occ_map, generators: Mapping[str, tuple[Any, list[str]]],
                  specs: Sequence[TaughtSpec], infer_cfg: Mapping[str, Any], session_cfg: Mapping[str, Any],
                  protocols: Sequence[str], seeds: Sequence[int], progress: bool = True,
                  question_radius_m: float = QUESTION_RADIUS_M,
                  prior: PriorBaseline | Sequence[PriorBaseline] | None = None) -> pd.DataFrame:
    """One row per (protocol, seed, method) with the counts of :data:`COUNTS` and ``seconds``.

    ``generators``: checkpoint name -> ``(generator, class names)``. A ``first:<f>`` protocol
    draws nothing: it runs once (seed 0) whatever ``seeds`` says. The map's answer at a
    position is :meth:`~spcomapgan.sessions.semantic_map.SemanticMap.place_names_at`. The
    questions are the positions :func:`~spcomapgan.sessions.taught_homes.answerable` within
    ``question_radius_m``; the baselines and the methods get every taught position. ``prior``: also
    the :class:`PriorBaseline` row (one per baseline, given several).
    """
    truth = np.asarray(home.names, dtype=object)
    ok_pos = answerable(occ_map, home.xy, float(question_radius_m))
    places = home.places
    rows = []
    runs = [(p, s) for p in protocols for s in (seeds if not str(p).startswith("first:") else [0])]
    priors = [] if prior is None else [prior] if isinstance(prior, PriorBaseline) else list(prior)
    n_base = 2 + len(priors)
    with tqdm(total=len(runs) * (n_base + len(specs)), desc=f"taught {home.name}", unit="run",
              disable=not progress) as bar:
        for protocol, seed in runs:
            idx = teach_index(len(home), protocol, int(seed))
            taught = np.zeros(len(home), dtype=bool)
            taught[idx] = True
            questions = ok_pos & ~taught
            taught_place = np.isin(places, places[idx])
            txy, twords = home.xy[idx], truth[idx]

            def add(label, pred, seconds, uses_dictionary):
                rows.append({"home": home.name, "teaching": protocol, "seed": int(seed), "method": label,
                             "dictionary": bool(uses_dictionary), "seconds": round(float(seconds), 3),
                             **score_answers(pred, truth, questions, taught_place, taught & ok_pos)})

            for label, answer in ((BASELINE_EUCLIDEAN, lambda: nearest_utterance(txy, twords, home.xy)),
                                  (BASELINE_GEODESIC, lambda: nearest_utterance_geodesic(occ_map, txy, twords,
                                                                                         home.xy))):
                t0 = time.perf_counter()
                pred = answer()
                add(label, pred, time.perf_counter() - t0, False)
                bar.update(1)
            for baseline in priors:
                t0 = time.perf_counter()
                pred = baseline.answer(txy, twords, home.xy)
                add(baseline.label, pred, time.perf_counter() - t0, True)
                bar.update(1)
            session = taught_session(home, idx)
            for spec in specs:
                gen, classes = generators[spec.checkpoint]
                cfg = {**dict(session_cfg), **dict(spec.session or {})}
                t0 = time.perf_counter()
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # skipped-observation counts are in the map's meta
                    smap = build_semantic_map(session, occ_map, gen, classes, spec.method, infer_cfg, cfg, int(seed))
                add(spec.label, smap.place_names_at(home.xy), time.perf_counter() - t0, spec.dictionary)
                bar.update(1)
    return pd.DataFrame(rows)


def summarise_taught(per_run: pd.DataFrame, by: Sequence[str] = ("teaching", "method")) -> pd.DataFrame:
    """Pooled accuracies per ``by`` group: ``acc`` (the questions), ``acc_taught_place``,
    ``acc_untaught_place``, ``reproduced`` (of the taught positions), the question count and the
    mean seconds per home and run."""
    g = per_run.groupby(list(by), sort=False)
    s = g[list(COUNTS)].sum()
    out = pd.DataFrame({
        "questions": s["n"],
        "acc": s["correct"] / s["n"].where(s["n"] > 0),
        "acc_taught_place": s["correct_taught_place"] / s["n_taught_place"].where(s["n_taught_place"] > 0),
        "acc_untaught_place": s["correct_untaught_place"] / s["n_untaught_place"].where(s["n_untaught_place"] > 0),
        "reproduced": s["reproduced"] / s["n_taught"].where(s["n_taught"] > 0),
        "seconds": g["seconds"].mean(),
        "dictionary": g["dictionary"].max(),
    })
    return out.reset_index()
