"""Naming each cell of a completed map from the names heard in the home (docs/method.md#cell-naming).

A class is not a name: the kitchen class holds the kitchen and the dining area, and a home has
three bedrooms called the same. :func:`cell_name_posterior` gives every free cell a distribution
over the *place names* (the classes' place-name words present in the vocabulary), as the
posterior of two pieces of evidence:

- the **prior** of the completed map, ``sum_k p(k | cell) q_k(name)``: the cell's class
  probabilities times what class ``k`` is called, ``q_k``, the place names of class ``k`` heard
  in the cells the map gives class ``k`` (all of them, anywhere in the home), smoothed with
  ``beta`` over the class's names in the vocabulary, the ``j``-th word of the class's list weighted
  ``2**-j`` (a list gives its usual word first). A name of the room-type dictionary that was never
  heard (the vocabulary holds it only when the dictionary is on) keeps that share, so a class
  nobody named is still called by its dictionary words, the first one most;
- the **local evidence** of each heard name (:class:`~spcomapgan.concepts.anchoring.LocalEvidence`
  on names instead of classes): a name heard at cell ``j`` names cell ``x`` with probability
  ``rho0 exp(-d / scale)``, ``d`` the wall-aware path length, and says nothing otherwise; the
  likelihood ratios multiply, so 15 teachings of a place outweigh one stray word, and next to
  its teaching a position takes the taught name.

Two more factors name the rooms nobody named (both off by default):

- the **home's class shares** (``share`` > 0): the names' prior is multiplied by
  ``(sum_k pi_k m_k(name))**share``, ``pi_k`` the share of the home's free cells the completed map
  gives class ``k`` (the mean of ``p(k | cell)``) and ``m_k`` the class's dictionary weights
  normalised. Far from every teaching the map's class per cell is poorly placed (the generator
  sees nothing there), while how much of a home is bedroom is what it learned from floor plans;
  a small ``prior_weight`` with ``share`` = 1 keeps that and tempers the placement;
- **exclusion** (``exclusion`` < 1): a name heard somewhere in the home is multiplied by
  ``exclusion`` everywhere (the local evidence near its hearings outweighs it), but for the names
  of the ``shared`` classes, whose rooms share one name (a home has several bedrooms, all
  寝室): a home has one kitchen, so a room far from where キッチン was taught is more likely
  the ダイニング nobody named.

With an **arrangement prior** (``arrangement``, weight ``arrangement_weight`` > 0) the names'
log posterior also gets ``arrangement_weight`` times the log factor of
:meth:`~spcomapgan.concepts.arrangement.ArrangementPrior.log_factor`: how far from each hearing a
room of each name lies in labelled homes (the straight-line distance between cell centres).

With a **gate** (``gate`` > 0 cells) a cell whose nearest hearing (the straight-line distance
between cell centres) lies within ``gate`` takes that hearing's names outright, as the nearest
taught position would answer; only the cells farther from every hearing, the rooms nobody named,
keep the posterior above (its prior names them: docs/method.md#cell-naming).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import ndimage
from scipy.spatial.distance import cdist

from spcomapgan.concepts.alignment import word_index
from spcomapgan.concepts.anchoring import METRICS as NAME_METRICS
from spcomapgan.concepts.anchoring import POOLINGS as NAME_POOLINGS
from spcomapgan.concepts.anchoring import LocalEvidence
from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.core.geodesic import bfs

__all__ = ["GATE_METRICS", "NAME_METRICS", "NAME_POOLINGS", "arrangement_factor", "cell_name_posterior", "gate_radii",
           "gate_to_nearest_hearing", "hearings_per_cell", "home_name_factor", "name_columns", "shared_class_indices"]


def name_columns(vocabulary: Sequence[str], class_place_words) -> tuple[np.ndarray, np.ndarray]:
    """``(columns (N,) intp, rank (L, N) float)``: the vocabulary columns of the place names (the
    classes' place-name words present in ``vocabulary``, in vocabulary order) and, per class, the
    weight ``2**-j`` of each name that is the ``j``-th word of its list (0: not listed; a name may
    belong to several classes)."""
    index = word_index(vocabulary)
    listed = {index[w] for words in class_place_words for w in words if w in index}
    cols = np.asarray(sorted(listed), dtype=np.intp)
    where = {c: i for i, c in enumerate(cols.tolist())}
    member = np.zeros((len(class_place_words), cols.size))
    for k, words in enumerate(class_place_words):
        for j, w in enumerate(dict.fromkeys(words)):
            if w in index and member[k, where[index[w]]] == 0:
                member[k, where[index[w]]] = 2.0 ** -j
    return cols, member


PRIOR_FLOOR = 0.01
"""The share of the uniform distribution in the map's prior over the names: however sure the
completed map is, a name taught at a cell can still win there."""


def cell_name_posterior(class_probs: np.ndarray, labels: np.ndarray, free: np.ndarray, cells: np.ndarray,
                        S: np.ndarray, vocabulary: Sequence[str], class_place_words, rho0: float, scale: float,
                        beta: float, prior_weight: float = 1.0, metric: str = "geodesic",
                        pooling: str = "sum", gate: float = 0.0, share: float = 0.0, exclusion: float = 1.0,
                        shared: Sequence[int] = (), gate_metric: str = "euclidean",
                        arrangement: ArrangementPrior | None = None,
                        arrangement_weight: float = 0.0, prior_reach: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``(columns (N,), probs (H*W, N))``: per cell the posterior over the place names (module docstring).

    ``class_probs`` ``(L, H, W)`` the map's class probabilities; ``labels`` ``(H, W)`` its class per
    free cell (``-1`` elsewhere), which decides where each class's names were heard; ``free``
    ``(H, W)`` bool; ``cells`` ``(M,)`` flat indices of the observed cells and ``S`` ``(M, V)`` their
    word counts; ``class_place_words`` one list of place-name words per class; ``rho0`` in
    ``[0, 1)`` and ``scale`` (cells) the local evidence; ``beta`` > 0 the smoothing of ``q_k``;
    ``prior_weight`` >= 0 the power of the prior (a tempered prior: 1 trusts the completed map as
    it is, 0 leaves only the local evidence, the nearest teachings' vote); ``gate`` >= 0 (cells;
    0: none) the distance within which a cell takes the names heard at its nearest hearing
    (:func:`gate_to_nearest_hearing`; ``(N,)``: one per name, :func:`gate_radii`); ``share`` >= 0 the
    power of the home's class shares, ``exclusion`` in ``(0, 1]`` the factor of a name heard in the
    home, but for the names of the classes ``shared`` (indices; module docstring); ``arrangement`` (bins in cells) and
    ``arrangement_weight`` >= 0 the arrangement prior (0 or ``None``: none); ``prior_reach`` >= 0
    (cells; 0: none): the prior's power grows from 0 at a hearing to ``prior_weight`` at this
    distance from the nearest one (near the teachings, the teachings and the arrangement name a
    cell; far from them, where only the map knows, its prior does).
    ``columns`` are the names' vocabulary columns; rows of non-free cells are zero. The prior is
    mixed with :data:`PRIOR_FLOOR` of the uniform distribution (a cell whose classes have no name
    at all gets the uniform prior).
    """
    L = class_probs.shape[0]
    cols, member = name_columns(vocabulary, class_place_words)
    n_cells = int(np.prod(free.shape))
    N = cols.size
    probs = np.zeros((n_cells, N))
    if N == 0:
        return cols, probs
    fr = np.asarray(free, dtype=bool).reshape(-1)
    cells = np.asarray(cells, dtype=np.intp)
    E = np.asarray(S, dtype=np.float64)[:, cols]  # (M, N) names heard per observed cell
    lab = np.asarray(labels).reshape(-1)[cells]
    heard = np.zeros((L, N))
    for k in range(L):
        heard[k] = E[lab == k].sum(axis=0)
    q = np.where(member > 0, heard + float(beta) * member, 0.0)
    totals = q.sum(axis=1, keepdims=True)
    q = np.divide(q, totals, out=np.zeros_like(q), where=totals > 0)  # (L, N): what class k is called
    prior = class_probs.reshape(L, -1).T.astype(np.float64)[fr] @ q  # (n_free, N)
    mass = prior.sum(axis=1, keepdims=True)
    prior = np.divide(prior, mass, out=np.full_like(prior, 1.0 / N), where=mass > 0)
    prior = (1.0 - PRIOR_FLOOR) * prior + PRIOR_FLOOR / N
    on_free = fr[cells]
    log_factor = LocalEvidence(free, cells[on_free], E[on_free], rho0, scale, metric, pooling).log_factor[:, fr].T
    weight = float(prior_weight)
    if float(prior_reach) > 0 and (E[on_free].sum(axis=1) > 0).any():
        dist, _ = hearing_distances(free, cells[on_free], E[on_free])
        weight = weight * np.clip(dist.min(axis=1) / float(prior_reach), 0.0, 1.0)[:, None]
    logp = weight * np.log(prior) + log_factor + home_name_factor(
        class_probs.reshape(L, -1)[:, fr], member, E.sum(axis=0) > 0, share, exclusion, shared)
    if arrangement is not None and float(arrangement_weight) > 0:
        names = [str(vocabulary[c]) for c in cols]
        logp += float(arrangement_weight) * arrangement_factor(arrangement, free, cells, E, names)
    logp -= logp.max(axis=1, keepdims=True)
    p = np.exp(logp)
    probs[fr] = p / p.sum(axis=1, keepdims=True)
    if np.max(gate) > 0:
        gate_to_nearest_hearing(probs, free, cells[on_free], E[on_free], gate, gate_metric)
    return cols, probs


def hearings_per_cell(cells: np.ndarray, E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(cells (U,), counts (U, N))``: the distinct flat cells among ``cells`` ``(M,)`` where a name
    was heard and the counts ``E`` ``(M, N)`` heard there, summed per cell."""
    heard = E.sum(axis=1) > 0
    uniq, inv = np.unique(np.asarray(cells, dtype=np.intp)[heard], return_inverse=True)
    counts = np.zeros((uniq.size, E.shape[1]))
    np.add.at(counts, inv, E[heard])
    return uniq, counts


def hearing_distances(free: np.ndarray, cells: np.ndarray, E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(distances (n_free, U), counts (U, N))``: from every free cell of ``free`` ``(H, W)`` to each
    distinct flat cell among ``cells`` ``(M,)`` where a name was heard (:func:`hearings_per_cell`),
    between cell centres, in cells; and the counts ``E`` ``(M, N)`` heard there."""
    free = np.asarray(free, dtype=bool)
    uniq, counts = hearings_per_cell(cells, E)
    rc = np.stack(np.nonzero(free), axis=1).astype(np.float64)
    hrc = np.stack(np.unravel_index(uniq, free.shape), axis=1).astype(np.float64)
    return cdist(rc, hrc), counts


def arrangement_factor(arrangement: ArrangementPrior, free: np.ndarray, cells: np.ndarray, E: np.ndarray,
                       names: Sequence[str]) -> np.ndarray:
    """``(n_free, N)`` the arrangement prior's log factor of the names ``names`` ``(N,)`` at the free
    cells of ``free`` ``(H, W)``, from the counts ``E`` ``(M, N)`` of those names heard at the
    flat cells ``cells`` ``(M,)`` (summed per cell; distances between cell centres, in cells)."""
    dist, counts = hearing_distances(free, cells, E)
    return arrangement.log_factor(dist, counts, names, names)


def shared_class_indices(field: str, shared, class_names) -> list[int]:
    """The indices in ``class_names`` of the classes ``shared`` (a list of class names; the
    exclusion's exempt classes); ``ValueError`` naming ``field`` for anything else."""
    if isinstance(shared, str) or not all(isinstance(c, str) for c in shared):
        raise ValueError(f"{field}: expected a list of class names, got {shared!r}")
    known = list(class_names or [])
    unknown = [c for c in shared if c not in known]
    if unknown:
        raise ValueError(f"{field}: unknown class {unknown[0]!r}; the classes are {known} (class_names gives them)")
    return [known.index(c) for c in shared]


def home_name_factor(class_probs_free: np.ndarray, member: np.ndarray, heard: np.ndarray, share: float,
                     exclusion: float, shared: Sequence[int] = ()) -> np.ndarray:
    """``(N,)`` log factor of each name for the whole home (module docstring): ``share`` times the log
    of the home's class shares (``class_probs_free`` ``(L, n_free)``) through the class weights
    ``member`` ``(L, N)`` normalised per class, plus ``log(exclusion)`` for the names ``heard``
    ``(N,)`` bool that no class of ``shared`` lists."""
    if not float(share) >= 0:
        raise ValueError(f"share: expected a number >= 0, got {share}")
    if not 0 < float(exclusion) <= 1:
        raise ValueError(f"exclusion: expected a number in (0, 1], got {exclusion}")
    out = np.zeros(member.shape[1])
    if share > 0 and class_probs_free.shape[1]:
        pi = class_probs_free.mean(axis=1)  # (L,): how much of the home each class covers
        rows = member.sum(axis=1, keepdims=True)
        weights = np.divide(member, rows, out=np.zeros_like(member), where=rows > 0)
        out += float(share) * np.log(np.maximum(pi @ weights, 1e-12))
    if exclusion < 1:
        exempt = member[np.asarray(list(shared), dtype=np.intp)].sum(axis=0) > 0
        out += np.where(np.asarray(heard, dtype=bool) & ~exempt, np.log(float(exclusion)), 0.0)
    return out


GATE_METRICS = ("euclidean", "geodesic")


def gate_radii(gate: float, vocabulary: Sequence[str], class_place_words, arrangement: ArrangementPrior | None = None,
               same: float = 0.0) -> np.ndarray:
    """``(N,)`` the naming gate of each place name (the columns of :func:`name_columns`; the units of
    ``gate`` and of the ``arrangement``'s bins): ``gate`` for every name, or with ``same`` > 0 and an ``arrangement``,
    for the names it holds, the smaller of ``gate`` and how far a teaching of the name names the
    space around it in the arrangement's homes (``same_name_radius(same)`` of
    :class:`~spcomapgan.concepts.arrangement.ArrangementPrior`): a bath is small, so a teaching
    of 風呂 gates less of its neighbourhood, where the washroom nobody named may lie, than a
    teaching of 寝室 does."""
    names = np.asarray(vocabulary, dtype=object)[name_columns(vocabulary, class_place_words)[0]]
    out = np.full(len(names), float(gate))
    if arrangement is None or not float(same) > 0 or not float(gate) > 0:
        return out
    radius = dict(zip(arrangement.names, arrangement.same_name_radius(same)))
    known = np.array([n in radius for n in names], dtype=bool)
    out[known] = np.minimum(out[known], [radius[n] for n in names[known]])
    return out


def gate_to_nearest_hearing(probs: np.ndarray, free: np.ndarray, cells: np.ndarray, E: np.ndarray,
                            gate, metric: str = "euclidean") -> np.ndarray:
    """Overwrite, in place, the rows of ``probs`` ``(H*W, N)`` of the free cells within ``gate``
    cells of their nearest hearing with that hearing's names: the counts ``E`` ``(M, N)`` heard at
    ``cells`` ``(M,)`` (summed per cell), normalised. ``gate``: a number, or ``(N,)`` one per name
    (a hearing gates as far as its most heard name's, :func:`gate_radii`). ``metric``:
    ``"euclidean"`` (straight-line, between cell centres) or ``"geodesic"`` (4-connected path length
    through free cells: a teaching does not name the room behind a wall). Cells where no name was
    heard are no hearing; with none at all nothing changes. Returns ``probs``."""
    radii = np.broadcast_to(np.asarray(gate, dtype=np.float64), (E.shape[1],))
    if not np.all(radii >= 0):
        raise ValueError(f"gate: expected numbers >= 0, got {gate}")
    if metric not in GATE_METRICS:
        raise ValueError(f"gate metric: expected one of {GATE_METRICS}, got {metric!r}")
    free = np.asarray(free, dtype=bool)
    uniq, counts = hearings_per_cell(cells, E)
    if not uniq.size or radii.max() == 0:
        return probs
    reach = radii[np.argmax(counts, axis=1)]  # (U,) each hearing's gate
    if metric == "geodesic":
        seeds = np.zeros(free.size, dtype=bool)
        seeds[uniq] = True
        labels = np.zeros(free.size, dtype=np.int32)
        labels[uniq] = np.arange(uniq.size)
        dist, lab = bfs(free, seeds.reshape(free.shape), labels.reshape(free.shape),
                        max_steps=int(np.floor(reach.max())))
        dist, near = dist.reshape(-1), lab.reshape(-1).astype(np.intp)
        inside = free.reshape(-1) & (dist >= 0)
    else:
        not_heard = np.ones(free.size, dtype=bool)
        not_heard[uniq] = False
        dist, (ir, ic) = ndimage.distance_transform_edt(not_heard.reshape(free.shape), return_indices=True)
        dist = dist.reshape(-1)
        row = np.full(free.size, -1, dtype=np.intp)
        row[uniq] = np.arange(uniq.size)
        near = row[(ir * free.shape[1] + ic).reshape(-1)]
        inside = free.reshape(-1).copy()
    near = near[inside]
    within = dist[inside] <= reach[near]
    inside[np.flatnonzero(inside)[~within]] = False
    near = near[within]
    probs[inside] = counts[near] / counts[near].sum(axis=1, keepdims=True)
    return probs
