"""Mapping a recorded robot session with a trained model (``spcomapgan map-session``).

A session (:mod:`spcomapgan.sessions.session`: positions in metres with image features and words)
lives on a ROS map (:mod:`spcomapgan.ros.mapserver`: ``(H, W)`` pixels of ``resolution``
metres). The models work on a ``G x G`` grid, so the map is

1. **cropped** (:func:`~spcomapgan.sessions.grid_frame.fit_frame`) to the free space of the home (the 4-connected free
   components that hold an observation; the largest one when none does) plus a margin,
   as a square of ``G * block`` pixels centred on it (pixels beyond the map are
   unknown), with ``block = ceil(side / G)`` map pixels per grid cell;
2. **resampled** (:meth:`~spcomapgan.sessions.grid_frame.GridFrame.resample`): a grid cell is ``OCCUPIED`` when *any* of
   its pixels is (max-pooling: a wall of one pixel, straight or diagonal, still separates
   the 4-connected free cells on its two sides, so walls survive), else ``FREE`` when at
   least as many of its pixels are free as unknown, else ``UNKNOWN``;
3. observations are **placed** on grid cells
   (:func:`~spcomapgan.sessions.grid_frame.place_observations`): a position off
   the map is an error naming the session file and row; one on a cell that is not free
   after resampling moves to the nearest free cell within ``snap_radius_m``, farther ones
   (or ones outside the crop) are dropped with a warning and a count;
4. the chosen method runs (:func:`fit_method`): a sampler of
   :data:`~spcomapgan.concepts.registry.SAMPLERS` with the hyperparameters of its namesake
   section ``infer.<method>``. ``map-session`` runs the generator in numpy
   (:class:`~spcomapgan.completion.numpy_unet.NumpyUNet`, read by
   :func:`~spcomapgan.completion.checkpoint_reader.load_session_generator`), so it imports
   neither torch nor scikit-learn; the real-space benchmarks pass the torch generator in an
   :class:`~spcomapgan.completion.networks.ArrayGenerator` (the same protocol,
   :class:`~spcomapgan.concepts.base.Generator`);
5. the grid result is **mapped back** to the full map
   (:func:`~spcomapgan.sessions.grid_frame.full_resolution_source`):
   every free map pixel of the crop takes the grid cell it lies in when that cell is free,
   else the cell of the nearest such pixel through free pixels (a 4-connected flood, so a
   pixel next to a wall takes its own side's room), isolated pixels the Euclidean-nearest.

The result, a :class:`~spcomapgan.sessions.semantic_map.SemanticMap`, holds per free grid
cell the class, the posterior entropy and the word distribution ``p(word | cell)`` over the
whole session vocabulary, plus ``source`` ``(H, W)``: the grid cell behind every map pixel.
:func:`write_outputs` writes it (figures, region tables, the ROS semantic layer, the npz) to
``OUT_DIR``; ``query`` loads it back (``SemanticMap.load``, ``SemanticMap.words_at``,
:func:`~spcomapgan.sessions.query.where_word`: a light module, no torch or scikit-learn).

**Word distributions and entropy** come from the sampler interface
(:mod:`spcomapgan.concepts.base`: ``word_probs()``, ``cell_entropy()``). SpCoMapGAN (and +
MRF): ``p(word | cell) = sum_k p(k | cell) wbar_{c(k)}(word)`` with ``p(k | cell)`` the
cycle-averaged class posterior and ``wbar_c`` the posterior mean of concept ``c``'s word
distribution (``(beta + counts) / sum``). SpCoMapping: the exact conditional of the cell's
concept given its neighbours under the final state. SpCoA: ``p(c | x)`` from its position
Gaussians. Entropy is that of the class (SpCoMapGAN) or concept (baselines) posterior, in
nats.

**Regions** are the 4-connected components of free grid cells with one class; ids from 1
by decreasing area; per region its class, predicted place name, area in m², centroid (m)
and the ``top_words`` most probable words (``p(word | region)``: the mean over the
region's pixels).
"""

from __future__ import annotations

import copy
import inspect
import logging
import time
import warnings
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import sparse

from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.concepts.base import ConceptSampler
from spcomapgan.concepts.naming import name_columns
from spcomapgan.concepts.registry import SAMPLERS, build_sampler
from spcomapgan.core.checks import single_thread_blas
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.core.vocabulary import default_place_words, normalise_place_words
from spcomapgan.observe.counting import aggregate, count_words, to_counts
from spcomapgan.sessions.occupancy import clear_small_obstacles
from spcomapgan.sessions.grid_frame import fit_frame, full_resolution_source, place_observations
from spcomapgan.sessions.semantic_map import SemanticMap

log = logging.getLogger(__name__)

def session_counts(image_cells, features, word_cells, utterances, grid_size: int, count_scale: float = 100,
                   stop_words="english", vocabulary: Sequence[str] | None = None):
    """``(F, S, observed, vocabulary)`` of a session's placed observations.

    ``image_cells`` ``(N,)`` / ``features`` ``(N, K)`` and ``word_cells`` ``(M,)`` /
    ``utterances`` (``M`` strings); rows with cell ``-1`` (dropped) and all-zero feature
    rows (no image) are left out. Features are probabilities turned into counts
    (:func:`~spcomapgan.observe.counting.to_counts`); words are a bag of words fitted on these
    utterances unless ``vocabulary`` is given (:func:`~spcomapgan.observe.counting.count_words`:
    ``bag_of_words``'s counts without scikit-learn).
    """
    image_cells = np.asarray(image_cells, dtype=np.int64)
    word_cells = np.asarray(word_cells, dtype=np.int64)
    features = np.asarray(features, dtype=np.float64)
    keep_i = (image_cells >= 0) & (features.sum(axis=1) > 0) if features.size else image_cells >= 0
    keep_w = word_cells >= 0
    said = [utterances[i] for i in np.flatnonzero(keep_w)]
    if not said:
        raise ValueError("the session has no utterance on the map: a semantic map needs words")
    wc, vocab = count_words(said, vocabulary=vocabulary, stop_words=stop_words)
    if not vocab:
        raise ValueError("the session's utterances hold no word (after stop words): a semantic map needs words")
    fc = to_counts(features[keep_i], count_scale) if keep_i.any() else np.zeros((0, features.shape[1]), np.int64)
    K, V = features.shape[1], len(vocab)
    cells = np.concatenate([image_cells[keep_i], word_cells[keep_w]])
    F_rows = np.vstack([fc, np.zeros((len(said), K), dtype=fc.dtype)])
    S_rows = sparse.vstack([sparse.csr_matrix((fc.shape[0], V), dtype=wc.dtype), wc]).tocsr()
    F, S, observed = aggregate(cells, F_rows, S_rows, grid_size)
    return F, S.toarray(), observed, vocab


# =========================================================================== methods


def class_place_words(class_names: Sequence[str], aliases: Mapping[str, Sequence[str]] | None) -> list[list[str]]:
    """The place-name words of each class: its aliases (lower case) when listed, else its
    name's tokens (:func:`~spcomapgan.core.vocabulary.default_place_words`)."""

    aliases = dict(aliases or {})
    for name, words in aliases.items():
        words = [words] if isinstance(words, str) else words
        if words is not None and (not isinstance(words, (list, tuple)) or not words
                                  or not all(isinstance(w, str) and w.strip() for w in words)):
            raise ValueError(f"aliases: class '{name}' needs a list of one or more non-empty words, got {words!r}")
    full = {name: (default if aliases.get(name) is None else aliases[name])
            for name, default in zip(class_names, default_place_words(class_names))}
    out, _ = normalise_place_words(full, list(class_names))
    unknown = sorted(set(aliases) - set(class_names))
    if unknown:
        log.info("aliases for classes the checkpoint does not have (ignored): %s", unknown)
    return out


def dictionary_vocabulary(utterances: Sequence[str], place_words: list[list[str]], stop_words="english") -> list[str]:
    """The session's words plus every place-name word of the classes (the room-type dictionary,
    docs/method.md#room-type-dictionary), sorted: a word of the dictionary nobody said is a column of
    the counts too, so a map can name (and ``query`` rank) a room of that class where nothing was heard."""
    _, heard = count_words(list(utterances), stop_words=stop_words)
    return sorted(set(heard) | {w for words in place_words for w in words})


def check_method(method: str, infer_cfg: Mapping[str, Any]) -> None:
    """Raise unless ``method`` names a registered sampler with a section in ``infer_cfg``."""
    if method not in SAMPLERS:
        raise ValueError(f"method: expected one of {list(SAMPLERS)}, got {method!r}")
    if method not in infer_cfg:
        raise ValueError(f"infer.{method}: no such section in the configuration")


def build_session_sampler(method: str, infer_cfg: Mapping[str, Any], generator, class_names: list[str],
                          place_words: list[list[str]], seed: int) -> ConceptSampler:
    """An unfitted sampler for ``method`` from ``infer_cfg[method]``
    (:func:`spcomapgan.concepts.registry.build_sampler`), ``generator`` (a
    :class:`~spcomapgan.concepts.base.Generator`) completing its maps whatever model its section names."""
    spec = dict(infer_cfg[method])
    return build_sampler(method, {method: spec}, {spec.get("generator"): generator}, class_names, place_words,
                         int(seed))


def fit_method(method: str, infer_cfg: Mapping[str, Any], generator, class_names: list[str],
               place_words: list[list[str]], occupancy, F, S, observed, vocabulary, seed: int) -> ConceptSampler:
    """Build (:func:`build_session_sampler`) and fit ``method`` with the hyperparameters of ``infer_cfg[method]``.

    ``generator`` completes the maps of a sampler that ``needs_generator`` (whatever model its
    section names), a :class:`~spcomapgan.concepts.base.Generator`; the others ignore it.
    """
    check_method(method, infer_cfg)
    model = build_session_sampler(method, infer_cfg, generator, class_names, place_words, seed)
    with single_thread_blas():
        model.fit(occupancy, F, S, observed, vocabulary=vocabulary)
    return model


def cell_posteriors(model: ConceptSampler, occupancy: np.ndarray, place_words: list[list[str]]) -> dict[str, np.ndarray]:
    """Per free grid cell of a fitted sampler: ``labels`` (G, G) int16 class, ``names`` (G, G)
    place name, ``entropy`` (G, G) nats and ``word_probs`` (G*G, V) (zeros off free cells)."""
    free = occupancy == FREE
    labels = model.class_labels(place_words)
    names = np.asarray(model.predicted_place_names(place_words), dtype=object)
    entropy = model.cell_entropy()
    word_probs = model.word_probs()
    names = np.where(free, names, "")
    return {"labels": np.where(free, labels, NO_LABEL).astype(np.int16), "names": names.astype(str),
            "entropy": np.where(free, entropy, 0.0), "word_probs": word_probs}


# =========================================================================== the pipeline


def _session_defaults(session_cfg: Mapping[str, Any] | None) -> dict[str, Any]:
    cfg = {"margin_m": 0.3, "snap_radius_m": 0.5, "count_scale": 100, "stop_words": "english",
           "min_region_m2": 0.25, "top_words": 5, "aliases": {}, "method_overrides": {}, "dictionary": False,
           "place_as_read": False, "name_gate_m": None, "grid_scale": 1.0,
           "clear_obstacles_m2": 0.0, "arrangement": {}}
    cfg.update(dict(session_cfg or {}))
    return cfg


def session_infer_config(infer_cfg: Mapping[str, Any], session_cfg: Mapping[str, Any] | None) -> dict[str, Any]:
    """``infer_cfg`` with ``session.method_overrides[<method>]`` merged over each ``infer.<method>``
    section (the settings chosen for sessions on validation homes, docs/method.md#session-validation)."""
    out = dict(infer_cfg)
    overrides = dict((session_cfg or {}).get("method_overrides") or {})
    for method, extra in overrides.items():
        if method not in out:
            raise ValueError(f"session.method_overrides.{method}: no such section infer.{method}")
        if not isinstance(extra, Mapping):
            raise ValueError(f"session.method_overrides.{method}: expected a mapping of hyperparameters, got {extra!r}")
        out[method] = {**dict(out[method]), **dict(extra)}
    return out


def gate_in_cells(infer_cfg: Mapping[str, Any], method: str, gate_m: float | None, cell_m: float) -> Mapping[str, Any]:
    """``infer_cfg`` with ``infer.<method>.name_gate`` set to ``gate_m`` metres in cells of ``cell_m``
    metres, for a method that has a naming gate (``session.name_gate_m``: the homes' grids differ,
    the distance a teaching names around it does not); unchanged for ``gate_m`` ``None`` or a
    method without one or without cell naming (the gate at positions is the map's, for every method:
    :func:`hearings_of`)."""
    if gate_m is None or "name_gate" not in inspect.signature(SAMPLERS[method]).parameters:
        return infer_cfg
    if dict(infer_cfg[method]).get("naming") != "cell":
        return infer_cfg
    return {**dict(infer_cfg), method: {**dict(infer_cfg[method]), "name_gate": float(gate_m) / float(cell_m)}}


def arrangement_in_cells(infer_cfg: Mapping[str, Any], method: str, arrangement: Mapping[str, Any] | None,
                         cell_m: float) -> Mapping[str, Any]:
    """``infer_cfg`` with ``infer.<method>.name_arrangement`` the arrangement prior of
    ``session.arrangement`` (:meth:`~spcomapgan.concepts.arrangement.ArrangementPrior.from_dict`)
    with its bins in cells of ``cell_m`` metres, for a method that takes one; unchanged for an empty
    ``arrangement``, a method without one, or a weight of 0 (``name_arrangement_weight``)."""
    if not arrangement or "name_arrangement" not in inspect.signature(SAMPLERS[method]).parameters:
        return infer_cfg
    if not float(dict(infer_cfg[method]).get("name_arrangement_weight", 0.0) or 0.0) > 0:
        return infer_cfg
    prior = ArrangementPrior.from_dict(arrangement, "session.arrangement").in_cells(cell_m)
    return {**dict(infer_cfg), method: {**dict(infer_cfg[method]), "name_arrangement": prior}}


def hearings_of(model, session, word_cells: np.ndarray, vocabulary: Sequence[str], place_words, stop_words,
                gate_m: float | None, cell_m: float) -> dict[str, Any]:
    """The :class:`~spcomapgan.sessions.semantic_map.SemanticMap` fields of the naming gate at
    positions: where the session's place names were heard (the utterances placed on the map, at
    their recorded positions; a ``naming="cell"`` model's name columns, else the vocabulary's words
    of ``place_words``), their names' shares and the gate in metres (``gate_m``,
    ``session.name_gate_m``, else the model's ``name_gate`` cells times ``cell_m``) and per name (a
    cell-naming model's ``name_gates_`` in metres, at most that); ``{}`` without a gate and for a
    geodesic one (the cells' own)."""
    cols = getattr(model, "name_columns_", None)
    if cols is None:  # the gate at positions only: the map's cells are the method's own
        cols = name_columns(vocabulary, place_words)[0]
    gate = float(gate_m) if gate_m is not None else float(getattr(model, "name_gate", 0.0)) * float(cell_m)
    if cols.size == 0 or gate <= 0 or getattr(model, "name_gate_metric", "euclidean") != "euclidean":
        return {}  # a geodesic gate is the cells' own (a position reads its cell)
    per_name = getattr(model, "name_gates_", None)
    placed = np.flatnonzero(np.asarray(word_cells) >= 0)
    counts, _ = count_words([session.utterances[i] for i in placed], vocabulary=list(vocabulary),
                            stop_words=stop_words)
    E = counts.toarray()[:, cols].astype(np.float64)
    heard = E.sum(axis=1) > 0
    return {"hearing_xy": np.asarray(session.word_xy, dtype=np.float64)[placed][heard],
            "hearing_names": (E[heard] / E[heard].sum(axis=1, keepdims=True)).astype(np.float32),
            "name_columns": np.asarray(cols, dtype=np.int64), "name_gate_m": gate,
            "name_gates_m": (np.full(cols.size, gate) if per_name is None
                             else np.minimum(per_name * float(cell_m), gate))}


def scaled_grid_size(generator, grid_scale: float) -> int:
    """``G``: ``grid_scale`` times the generator's grid side (``session.grid_scale``; 1: its own),
    which must come to a whole number of cells."""
    own = int(getattr(generator, "grid_size"))
    scale = float(grid_scale)
    if not scale > 0 or abs(own * scale - round(own * scale)) > 1e-9:
        raise ValueError(f"session.grid_scale: expected a number > 0 that makes the checkpoint's {own} cells a whole "
                         f"number, got {grid_scale!r}")
    return int(round(own * scale))


def generator_at(generator, grid_size: int):
    """``generator`` run on ``grid_size`` x ``grid_size`` grids: itself at its own size; else a copy
    whose U-Net (a :class:`~spcomapgan.completion.numpy_unet.NumpyUNet`, or the torch module of an
    :class:`~spcomapgan.completion.networks.ArrayGenerator`) takes that size, with the same
    weights. The U-Net is fully convolutional, so it completes any grid that its ``depth``
    halvings divide evenly (``session.grid_scale``). The map's cells stay a whole number of map
    pixels (:func:`~spcomapgan.sessions.grid_frame.fit_frame`), so a larger grid gives finer
    cells only where the home needs that many; else the home covers less of the grid
    (docs/method.md#taught-homes). ``ValueError`` otherwise."""
    own = getattr(generator, "grid_size", None)
    G = int(grid_size)
    if own is None or int(own) == G:
        return generator
    net = getattr(generator, "module", generator)
    depth = getattr(net, "depth", None)
    if not isinstance(depth, (int, np.integer)):
        raise ValueError(f"{G}x{G} cells: this generator completes {own}x{own} grids only")
    step = 2 ** int(depth)
    if G < step or G % step:
        raise ValueError(f"{G}x{G} cells: the generator halves the grid {int(depth)} times, so its side must be a "
                         f"multiple of {step}")
    resized = copy.copy(net)
    resized.grid_size = G
    if net is generator:
        return resized
    out = copy.copy(generator)
    out.module, out.grid_size = resized, G
    return out


def build_semantic_map(session, occ_map, generator, class_names: Sequence[str], method: str,
                       infer_cfg: Mapping[str, Any], session_cfg: Mapping[str, Any] | None = None,
                       seed: int = 0, grid_size: int | None = None, vocabulary: Sequence[str] | None = None,
                       progress=None) -> SemanticMap:
    """Map ``session`` on ``occ_map`` with ``method`` (steps 1-5 of the module docstring).

    ``generator``: the checkpoint's generator (its ``grid_size`` times ``session.grid_scale`` sets
    ``G`` unless ``grid_size`` is given, :func:`generator_at`; used by the GAN methods).
    ``vocabulary``: fixed bag-of-words columns (default: the session's words). ``progress``: a tqdm
    bar to advance.
    """
    cfg = _session_defaults(session_cfg)
    infer_cfg = session_infer_config(infer_cfg, cfg)
    class_names = list(class_names)
    G = int(grid_size) if grid_size else scaled_grid_size(generator, cfg["grid_scale"])
    try:
        generator = generator_at(generator, G)
    except ValueError as exc:
        raise ValueError(f"session.grid_scale {cfg['grid_scale']}: {exc}") from None

    def step(desc):
        if progress is not None:
            progress.set_description(desc)
            progress.update(1)

    place_words = class_place_words(class_names, cfg["aliases"])
    xy_all = np.vstack([session.image_xy, session.word_xy])
    geo_in = occ_map.contains(xy_all) if len(xy_all) else np.zeros(0, bool)
    anchors = np.stack(occ_map.world_to_pixel(xy_all[geo_in]), axis=1) if geo_in.any() else None
    frame = fit_frame(occ_map.occupancy, occ_map.resolution, G, float(cfg["margin_m"]), anchors)
    # the crop is the map's; the walls the generator sees are without small obstacles
    try:
        walls = clear_small_obstacles(occ_map.occupancy, occ_map.resolution, cfg["clear_obstacles_m2"])
    except (TypeError, ValueError) as exc:
        raise ValueError(f"session.clear_obstacles_m2 {cfg['clear_obstacles_m2']!r}: {exc}") from None
    grid_occ = frame.resample(walls)
    infer_cfg = gate_in_cells(infer_cfg, method, cfg["name_gate_m"], frame.cell_m)
    infer_cfg = arrangement_in_cells(infer_cfg, method, cfg["arrangement"], frame.cell_m)
    step("place observations")
    snap = float(cfg["snap_radius_m"])
    source = full_resolution_source(frame, occ_map.occupancy, grid_occ)
    read = source if cfg["place_as_read"] else None
    img = place_observations(session.image_xy, occ_map, frame, grid_occ, snap, lambda i: session.where("image", i),
                             read)
    wrd = place_observations(session.word_xy, occ_map, frame, grid_occ, snap, lambda i: session.where("word", i),
                             read)
    for kind, p in (("image", img), ("word", wrd)):
        if p.n_dropped:
            warnings.warn(f"{session.source}: {p.n_dropped} of {p.cells.size} {kind} observations lie more than "
                          f"{snap} m from the home's free space on the {G}x{G} grid and were skipped", stacklevel=2)
    if vocabulary is None and cfg["dictionary"]:
        vocabulary = dictionary_vocabulary(session.utterances, place_words, cfg["stop_words"])
    F, S, observed, vocab = session_counts(img.cells, session.features, wrd.cells, session.utterances, G,
                                           float(cfg["count_scale"]), cfg["stop_words"], vocabulary)
    step(f"fit {method}")
    t0 = time.perf_counter()
    model = fit_method(method, infer_cfg, generator, class_names, place_words, grid_occ, F, S, observed, vocab, seed)
    fit_s = time.perf_counter() - t0
    step("map back")
    post = cell_posteriors(model, grid_occ, place_words)
    meta = {
        "method": method, "seed": int(seed), "map": str(occ_map.source), "session": str(session.source),
        "session_format": session.fmt, "trials": [int(t) for t in session.trials], "grid": frame.to_dict(),
        "images": {"total": int(img.cells.size), "snapped": int(img.snapped.sum()), "dropped": img.n_dropped},
        "utterances": {"total": int(wrd.cells.size), "snapped": int(wrd.snapped.sum()), "dropped": wrd.n_dropped},
        "observed_cells": int(observed.sum()), "vocabulary_size": len(vocab), "fit_seconds": round(fit_s, 3),
        "hyperparameters": {k: (v.summary() if isinstance(v, ArrangementPrior) else v)
                            for k, v in dict(infer_cfg[method]).items()},
        "session_config": {k: v for k, v in cfg.items()
                           if k not in ("aliases", "method_overrides", "validation", "arrangement")},
    }
    hearings = hearings_of(model, session, wrd.cells, vocab, place_words, cfg["stop_words"], cfg["name_gate_m"],
                           frame.cell_m)
    return SemanticMap(
        occupancy=np.asarray(occ_map.occupancy, dtype=np.int8), source=source, resolution=float(occ_map.resolution),
        origin=tuple(float(v) for v in occ_map.origin), class_names=class_names, place_words=place_words,
        vocabulary=list(vocab), cell_labels=post["labels"].reshape(-1), cell_names=post["names"].reshape(-1),
        cell_entropy=post["entropy"].reshape(-1).astype(np.float32), word_probs=post["word_probs"].astype(np.float32),
        frame=frame, grid_occupancy=grid_occ, meta=meta, **hearings,
    )
