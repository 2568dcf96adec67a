"""Mapping a recorded robot session with a trained model (``spcomapgan map-session``).

A session (:mod:`spcomapgan.sessions.session`: positions in metres with image features and words)
lives on a ROS map (:mod:`spcomapgan.sessions.mapserver`: ``(H, W)`` pixels of ``resolution``
metres). The models work on a ``G x G`` grid, so the map is

1. **cropped** (:func:`fit_frame`) to the free space of the home (the 4-connected free
   components that hold an observation; the largest one when none does) plus a margin,
   as a square of ``G * block`` pixels centred on it (pixels beyond the map are
   unknown), with ``block = ceil(side / G)`` map pixels per grid cell;
2. **resampled** (:meth:`GridFrame.resample`): a grid cell is ``OCCUPIED`` when *any* of
   its pixels is (max-pooling: a wall of one pixel, straight or diagonal, still separates
   the 4-connected free cells on its two sides, so walls survive), else ``FREE`` when at
   least as many of its pixels are free as unknown, else ``UNKNOWN``;
3. observations are **placed** on grid cells (:func:`place_observations`): a position off
   the map is an error naming the session file and row; one on a cell that is not free
   after resampling moves to the nearest free cell within ``snap_radius_m``, farther ones
   (or ones outside the crop) are dropped with a warning and a count;
4. the chosen method runs (:func:`fit_method`; hyperparameters from ``infer.<method>``);
5. the grid result is **mapped back** to the full map (:func:`full_resolution_source`):
   every free map pixel of the crop takes the grid cell it lies in when that cell is free,
   else the cell of the nearest such pixel through free pixels (a 4-connected flood, so a
   pixel next to a wall takes its own side's room), isolated pixels the Euclidean-nearest.

The result, a :class:`SemanticMap`, holds per free grid cell the class, the posterior
entropy and the word distribution ``p(word | cell)`` over the whole session vocabulary,
plus ``source`` ``(H, W)``: the grid cell behind every map pixel. It saves to and loads
from ``OUT_DIR`` (:meth:`SemanticMap.save`, :meth:`SemanticMap.load`) and answers
``query`` (:meth:`SemanticMap.words_at`, :meth:`SemanticMap.where`).

**Word distributions.** SpCoMapGAN (and + MRF): ``p(word | cell) = sum_k p(k | cell)
wbar_{c(k)}(word)`` with ``p(k | cell)`` the cycle-averaged class posterior and ``wbar_c``
the posterior mean of concept ``c``'s word distribution (``(beta + counts) / sum``).
SpCoMapping: the exact conditional of the cell's concept given its neighbours under the
final state. SpCoA: ``p(c | x)`` from its position Gaussians. Entropy is that of the class
(SpCoMapGAN) or concept (baselines) posterior, in nats.

**Regions** are the 4-connected components of free grid cells with one class; ids from 1
by decreasing area; per region its class, predicted place name, area in m², centroid (m)
and the ``top_words`` most probable words (``p(word | region)``: the mean over the
region's pixels).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import ndimage
from scipy.special import logsumexp

from spcomapgan.core import io
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.core.vocabulary import default_place_words, normalise_place_words

log = logging.getLogger(__name__)

METHODS = ("spcomapgan", "spcomapgan_mrf", "spcomapping", "spcoa")
GAN_METHODS = ("spcomapgan", "spcomapgan_mrf")
NPZ_NAME = "semantic_map.npz"
TIMING_KEYS = ("fit_seconds", "total_seconds")


# =========================================================================== grid frame


@dataclass(frozen=True)
class GridFrame:
    """Where the ``G x G`` model grid lies on a map of ``map_shape`` pixels.

    Grid cell ``(i, j)`` covers map pixels ``row0 + i*block ... + block - 1`` and
    ``col0 + j*block ...`` (``row0``/``col0`` may be negative: the crop may reach past
    the map's edge). ``resolution``: metres per map pixel.
    """

    row0: int
    col0: int
    block: int
    grid_size: int
    map_shape: tuple[int, int]
    resolution: float

    @property
    def cell_m(self) -> float:
        """Metres per grid cell."""
        return self.block * self.resolution

    @property
    def side_px(self) -> int:
        return self.block * self.grid_size

    def crop(self, image: np.ndarray, fill) -> np.ndarray:
        """``(G*block, G*block)`` window of a map-sized ``image``, ``fill`` beyond the map."""
        S, (H, W) = self.side_px, self.map_shape
        out = np.full((S, S) + image.shape[2:], fill, dtype=image.dtype)
        r0, c0 = max(0, self.row0), max(0, self.col0)
        r1, c1 = min(H, self.row0 + S), min(W, self.col0 + S)
        if r1 > r0 and c1 > c0:
            out[r0 - self.row0 : r1 - self.row0, c0 - self.col0 : c1 - self.col0] = image[r0:r1, c0:c1]
        return out

    def resample(self, occupancy: np.ndarray) -> np.ndarray:
        """``(G, G)`` int8 grid of a map's ``(H, W)`` occupancy (rules in the module docstring)."""
        G, b = self.grid_size, self.block
        blocks = self.crop(np.asarray(occupancy, dtype=np.int8), UNKNOWN).reshape(G, b, G, b)
        n_occ = (blocks == OCCUPIED).sum(axis=(1, 3))
        n_free = (blocks == FREE).sum(axis=(1, 3))
        n_unknown = b * b - n_occ - n_free
        return np.where(n_occ > 0, OCCUPIED, np.where(n_free >= n_unknown, FREE, UNKNOWN)).astype(np.int8)

    def cells_of_pixels(self, rows, cols) -> np.ndarray:
        """``(N,)`` flat grid cell of each map pixel, ``-1`` outside the crop."""
        i = np.floor_divide(np.asarray(rows, dtype=np.int64) - self.row0, self.block)
        j = np.floor_divide(np.asarray(cols, dtype=np.int64) - self.col0, self.block)
        G = self.grid_size
        inside = (i >= 0) & (i < G) & (j >= 0) & (j < G)
        return np.where(inside, i * G + j, -1)

    def pixel_cells(self) -> np.ndarray:
        """``(H, W)`` int32: the flat grid cell of every map pixel (``-1`` outside the crop)."""
        H, W = self.map_shape
        rr, cc = np.meshgrid(np.arange(H), np.arange(W), indexing="ij")
        return self.cells_of_pixels(rr, cc).astype(np.int32)

    def to_dict(self) -> dict[str, Any]:
        return {"row0": self.row0, "col0": self.col0, "block": self.block, "grid_size": self.grid_size,
                "map_shape": list(self.map_shape), "resolution": self.resolution, "cell_m": self.cell_m}


def fit_frame(occupancy: np.ndarray, resolution: float, grid_size: int, margin_m: float = 0.3,
              anchor_pixels: np.ndarray | None = None) -> GridFrame:
    """The crop of the home's free space (see the module docstring).

    ``occupancy``: the map's ``(H, W)`` cell states; ``anchor_pixels``: ``(N, 2)`` (row,
    col) of the observations, which choose the free components that form the home.
    """
    occ = np.asarray(occupancy)
    if occ.ndim != 2:
        raise ValueError(f"occupancy: expected a (H, W) map, got shape {occ.shape}")
    if int(grid_size) < 2:
        raise ValueError(f"grid_size: expected >= 2, got {grid_size}")
    if not (math.isfinite(margin_m) and margin_m >= 0):
        raise ValueError(f"margin_m: expected a number >= 0, got {margin_m}")
    free = occ == FREE
    if not free.any():
        raise ValueError("the map has no free cell: nothing to map")
    comp, n = ndimage.label(free)  # 4-connected
    keep = np.zeros(n + 1, dtype=bool)
    if anchor_pixels is not None and len(anchor_pixels):
        a = np.asarray(anchor_pixels, dtype=np.int64).reshape(-1, 2)
        ok = (a[:, 0] >= 0) & (a[:, 0] < occ.shape[0]) & (a[:, 1] >= 0) & (a[:, 1] < occ.shape[1])
        a = a[ok]
        if a.size:
            # an anchor on a wall pixel counts for the free components around it
            near = ndimage.distance_transform_edt(~free, return_distances=False, return_indices=True)
            keep[comp[near[0][a[:, 0], a[:, 1]], near[1][a[:, 0], a[:, 1]]]] = True
    keep[0] = False
    if not keep.any():
        keep[1 + int(np.argmax(np.bincount(comp.ravel(), minlength=n + 1)[1:]))] = True
    rows, cols = np.nonzero(keep[comp])
    margin = int(math.ceil(margin_m / resolution))
    r0, r1 = rows.min() - margin, rows.max() + margin + 1
    c0, c1 = cols.min() - margin, cols.max() + margin + 1
    side = max(r1 - r0, c1 - c0)
    G = int(grid_size)
    block = max(1, int(math.ceil(side / G)))
    S = block * G
    row0 = int((r0 + r1) // 2 - S // 2)
    col0 = int((c0 + c1) // 2 - S // 2)
    return GridFrame(row0, col0, block, G, (int(occ.shape[0]), int(occ.shape[1])), float(resolution))


# =========================================================================== observations


@dataclass
class Placement:
    """Grid cells of one kind of observation: ``cells`` ``(N,)`` (``-1`` = dropped),
    ``snapped`` ``(N,)`` bool (moved to a nearby free cell)."""

    cells: np.ndarray
    snapped: np.ndarray

    @property
    def n_dropped(self) -> int:
        return int((self.cells < 0).sum())


def check_on_map(occ_map, xy: np.ndarray, where) -> None:
    """Raise ``ValueError`` naming ``where(i)`` for the first of positions ``xy`` (N, 2) off the map."""
    inside = occ_map.contains(xy)
    if not inside.all():
        bad = np.flatnonzero(~inside)
        i = int(bad[0])
        xmin, xmax, ymin, ymax = occ_map.bounds()
        more = f" ({bad.size - 1} more)" if bad.size > 1 else ""
        name = f" {occ_map.source}" if occ_map.source else ""
        raise ValueError(
            f"{where(i)}: position ({xy[i, 0]:.3f}, {xy[i, 1]:.3f}) m lies off the map{name} "
            f"(x in [{xmin:.2f}, {xmax:.2f}], y in [{ymin:.2f}, {ymax:.2f}]){more}"
        )


def place_observations(xy: np.ndarray, occ_map, frame: GridFrame, grid_occupancy: np.ndarray,
                       snap_radius_m: float, where) -> Placement:
    """Grid cells of positions ``xy`` ``(N, 2)`` metres (see the module docstring).

    ``where(i)`` names observation ``i`` for the error about a position off the map.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if xy.shape[0] == 0:
        return Placement(np.zeros(0, np.int64), np.zeros(0, bool))
    check_on_map(occ_map, xy, where)
    rows, cols = occ_map.world_to_pixel(xy)
    cells = frame.cells_of_pixels(rows, cols)
    free = grid_occupancy.reshape(-1) == FREE
    on_grid = cells >= 0
    need = on_grid & ~free[np.maximum(cells, 0)]
    snapped = np.zeros(xy.shape[0], dtype=bool)
    if need.any():
        G = frame.grid_size
        dist, (ni, nj) = ndimage.distance_transform_edt(~free.reshape(G, G), return_indices=True)
        c = cells[need]
        ok = dist.reshape(-1)[c] * frame.cell_m <= snap_radius_m
        moved = np.where(ok, ni.reshape(-1)[c] * G + nj.reshape(-1)[c], -1)
        cells = cells.copy()
        cells[need] = moved
        snapped[np.flatnonzero(need)[ok]] = True
    return Placement(cells.astype(np.int64), snapped)


def session_counts(image_cells, features, word_cells, utterances, grid_size: int, count_scale: float = 100,
                   stop_words="english", vocabulary: Sequence[str] | None = None):
    """``(F, S, observed, vocabulary)`` of a session's placed observations.

    ``image_cells`` ``(N,)`` / ``features`` ``(N, K)`` and ``word_cells`` ``(M,)`` /
    ``utterances`` (``M`` strings); rows with cell ``-1`` (dropped) and all-zero feature
    rows (no image) are left out. Features are probabilities turned into counts
    (:func:`~spcomapgan.observe.observations.to_counts`); words are a bag of words fitted on these
    utterances unless ``vocabulary`` is given.
    """
    from scipy import sparse

    from spcomapgan.observe.observations import aggregate, bag_of_words, to_counts

    image_cells = np.asarray(image_cells, dtype=np.int64)
    word_cells = np.asarray(word_cells, dtype=np.int64)
    features = np.asarray(features, dtype=np.float64)
    keep_i = (image_cells >= 0) & (features.sum(axis=1) > 0) if features.size else image_cells >= 0
    keep_w = word_cells >= 0
    said = [utterances[i] for i in np.flatnonzero(keep_w)]
    if not said:
        raise ValueError("the session has no utterance on the map: a semantic map needs words")
    wc, vocab = bag_of_words(said, vocabulary=vocabulary, stop_words=stop_words, sparse_output=True)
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


def fit_method(method: str, infer_cfg: Mapping[str, Any], generator, class_names: list[str],
               place_words: list[list[str]], occupancy, F, S, observed, vocabulary, seed: int):
    """Build and fit ``method`` with the hyperparameters of ``infer_cfg[method]``."""
    from threadpoolctl import threadpool_limits

    from spcomapgan.pipeline.infer import build_sampler

    if method not in METHODS:
        raise ValueError(f"method: expected one of {list(METHODS)}, got {method!r}")
    if method not in infer_cfg:
        raise ValueError(f"infer.{method}: no such section in the configuration")
    spec = dict(infer_cfg[method])
    generators = {spec.get("generator"): generator} if method in GAN_METHODS else {}
    model = build_sampler(method, {method: spec}, generators, class_names, place_words, int(seed))
    with threadpool_limits(limits=1, user_api="blas"):
        model.fit(occupancy, F, S, observed, vocabulary=vocabulary)
    return model


def _word_means(word_counts: np.ndarray, beta: float) -> np.ndarray:
    """``(L, V)`` posterior means of the concepts' word distributions."""
    w = np.asarray(word_counts, dtype=np.float64) + float(beta)
    return w / w.sum(axis=1, keepdims=True)


def _entropy_rows(p: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return -np.where(p > 0, p * np.log(p), 0.0).sum(axis=1)


def cell_posteriors(model, method: str, occupancy: np.ndarray, place_words: list[list[str]]) -> dict[str, np.ndarray]:
    """Per free grid cell: ``labels`` (G, G) class, ``names`` (G, G) place name,
    ``entropy`` (G, G) nats and ``word_probs`` (G*G, V) (zeros off free cells)."""
    from spcomapgan.concepts.samplers import place_word_class

    free = occupancy == FREE
    G0, G1 = occupancy.shape
    V = len(model.vocabulary_)
    word_probs = np.zeros((G0 * G1, V))
    wbar = _word_means(model.word_counts_, model.beta)
    if method in GAN_METHODS:
        L = model.n_classes
        coc = model.concept_of_class_
        per_class = np.where((coc >= 0)[:, None], wbar[np.maximum(coc, 0)], 1.0 / V)  # (L, V)
        probs = model.class_probs_.reshape(L, -1).astype(np.float64)
        word_probs = probs.T @ per_class
        labels = np.asarray(model.labels_, dtype=np.int16)
        names = np.asarray(model.predicted_place_names(), dtype=object)
        entropy = np.asarray(model.entropy_, dtype=np.float64)
    else:
        cells = np.flatnonzero(free.reshape(-1))
        if method == "spcomapping":
            sampler = model.sampler_
            post = sampler.conditional(sampler.from_grid(model.labels_))  # rows in sampler.cells order
            order = np.empty(G0 * G1, dtype=np.intp)
            order[sampler.cells] = np.arange(sampler.N)
            post = post[order[cells]]
        else:  # spcoa
            r, c = np.divmod(cells, G1)
            x = np.stack([(r + 0.5) * model.cell_size, (c + 0.5) * model.cell_size], axis=1)
            lp = model.position_log_scores(x)
            post = np.exp(lp - logsumexp(lp, axis=1, keepdims=True))
        word_probs[cells] = post @ wbar
        entropy = np.zeros(G0 * G1)
        entropy[cells] = _entropy_rows(post)
        entropy = entropy.reshape(G0, G1)
        names = np.asarray(model.predicted_place_names(place_words), dtype=object)
        labels = np.where(free, place_word_class(names, place_words), NO_LABEL).astype(np.int16)
    s = word_probs.sum(axis=1, keepdims=True)
    word_probs = np.where(s > 0, word_probs / np.where(s > 0, s, 1.0), 0.0)
    word_probs[~free.reshape(-1)] = 0.0
    names = np.where(free, names, "")
    return {"labels": np.where(free, labels, NO_LABEL).astype(np.int16), "names": names.astype(str),
            "entropy": np.where(free, entropy, 0.0), "word_probs": word_probs}


# =========================================================================== back to the map


def full_resolution_source(frame: GridFrame, map_occupancy: np.ndarray, grid_occupancy: np.ndarray,
                           max_flood: int | None = None) -> np.ndarray:
    """``(H, W)`` int32: the grid cell behind every free map pixel of the crop (``-1`` elsewhere).

    See step 5 of the module docstring. ``max_flood``: flood steps before the Euclidean
    fallback (default ``4 * block``: pixels farther than that from a free cell's pixels
    are rare: narrow free strips beside walls).
    """
    free_px = np.asarray(map_occupancy) == FREE
    cell = frame.pixel_cells()
    grid_free = grid_occupancy.reshape(-1) == FREE
    in_crop = cell >= 0
    src = np.where(in_crop & free_px & grid_free[np.maximum(cell, 0)], cell, -1).astype(np.int32)
    todo = in_crop & free_px & (src < 0)
    steps = 4 * frame.block if max_flood is None else int(max_flood)
    for _ in range(steps):
        if not todo.any():
            break
        new = src.copy()
        # one 4-neighbour step; the first neighbour in (up, down, left, right) order wins
        for shifted in (np.pad(src, ((1, 0), (0, 0)), constant_values=-1)[:-1],
                        np.pad(src, ((0, 1), (0, 0)), constant_values=-1)[1:],
                        np.pad(src, ((0, 0), (1, 0)), constant_values=-1)[:, :-1],
                        np.pad(src, ((0, 0), (0, 1)), constant_values=-1)[:, 1:]):
            take = todo & (new < 0) & (shifted >= 0)
            new[take] = shifted[take]
        if (new == src).all():
            break
        todo &= new < 0
        src = new
    if todo.any() and (src >= 0).any():
        _, (ni, nj) = ndimage.distance_transform_edt(src < 0, return_indices=True)
        src[todo] = src[ni[todo], nj[todo]]
    return src


# =========================================================================== the result


@dataclass
class SemanticMap:
    """A mapped session at the map's full resolution (see the module docstring).

    Per map pixel (``(H, W)``): ``occupancy`` (int8), ``source`` (int32 grid cell, ``-1``
    = no label). Per grid cell (``G*G`` rows): ``cell_labels`` (int16 class), ``cell_names``
    (place name), ``cell_entropy`` (nats), ``word_probs`` (``(G*G, V)`` float32).
    """

    occupancy: np.ndarray
    source: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    class_names: list[str]
    place_words: list[list[str]]
    vocabulary: list[str]
    cell_labels: np.ndarray
    cell_names: np.ndarray
    cell_entropy: np.ndarray
    word_probs: np.ndarray
    frame: GridFrame
    grid_occupancy: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    # ------------------------------------------------------------- per pixel
    @property
    def labels(self) -> np.ndarray:
        """``(H, W)`` int16 class per pixel (``-1``: not free or no label)."""
        return np.where(self.source >= 0, self.cell_labels.reshape(-1)[np.maximum(self.source, 0)], NO_LABEL)

    @property
    def entropy(self) -> np.ndarray:
        """``(H, W)`` float32 posterior entropy (nats), NaN where no label."""
        e = self.cell_entropy.reshape(-1)[np.maximum(self.source, 0)]
        return np.where(self.source >= 0, e, np.nan).astype(np.float32)

    @property
    def names(self) -> np.ndarray:
        n = self.cell_names.reshape(-1)[np.maximum(self.source, 0)]
        return np.where(self.source >= 0, n, "")

    def map_geometry(self):
        from spcomapgan.sessions.mapserver import OccupancyMap

        return OccupancyMap(self.occupancy, self.resolution, tuple(self.origin), self.meta.get("map", ""))

    # ------------------------------------------------------------- queries
    def pixels_of(self, xy: np.ndarray, where=lambda i: f"position {i + 1}") -> tuple[np.ndarray, np.ndarray, int]:
        """``(rows, cols, n_snapped)`` of the labelled pixels answering positions ``xy`` (N, 2):
        the position's pixel, or the nearest labelled pixel when it has no label."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        geo = self.map_geometry()
        bad = ~np.isfinite(xy).all(axis=1)
        if bad.any():
            raise ValueError(f"{where(int(np.flatnonzero(bad)[0]))}: position is not a finite number")
        check_on_map(geo, xy, where)
        rows, cols = geo.world_to_pixel(xy)
        miss = self.source[rows, cols] < 0
        if miss.any():
            if not (self.source >= 0).any():
                raise ValueError("the semantic map has no labelled pixel")
            _, (ni, nj) = ndimage.distance_transform_edt(self.source < 0, return_indices=True)
            rows, cols = np.where(miss, ni[rows, cols], rows), np.where(miss, nj[rows, cols], cols)
        return rows, cols, int(miss.sum())

    def word_probs_at(self, xy, where=lambda i: f"position {i + 1}") -> np.ndarray:
        """``(N, V)`` ``p(word | position)``."""
        rows, cols, _ = self.pixels_of(xy, where)
        return self.word_probs[self.source[rows, cols]].astype(np.float64)

    def words_at(self, xy, top: int = 5, where=lambda i: f"position {i + 1}") -> list[list[tuple[str, float]]]:
        """The ``top`` most probable words (and probabilities) at each position, most probable first."""
        return self.top_words(self.word_probs_at(xy, where), top)

    def top_words(self, p: np.ndarray, top: int) -> list[list[tuple[str, float]]]:
        """The ``top`` most probable words of each row of ``p`` ``(N, V)``, most probable first."""
        V = len(self.vocabulary)
        if not 1 <= int(top) <= V:
            raise ValueError(f"top: expected 1..{V} (the session vocabulary has {V} words), got {top}")
        order = np.argsort(-p, axis=1, kind="stable")[:, : int(top)]
        return [[(self.vocabulary[j], float(p[i, j])) for j in order[i]] for i in range(p.shape[0])]

    def place_names_at(self, xy) -> np.ndarray:
        """``(N,)`` the predicted place name at each position (the map's answer)."""
        rows, cols, _ = self.pixels_of(xy)
        return self.cell_names.reshape(-1)[self.source[rows, cols]]

    def word_index(self, word: str) -> int:
        low = [v.lower() for v in self.vocabulary]
        w = str(word).strip().lower()
        if w not in low:
            raise KeyError(f"'{word}' is not in the session vocabulary: {', '.join(self.vocabulary)}")
        return low.index(w)

    # ------------------------------------------------------------- regions
    def regions(self) -> tuple[np.ndarray, list[dict[str, Any]]]:
        """``(region (H, W) int32 id or -1, rows)``: one row per region, ids from 1 by decreasing area."""
        G = self.frame.grid_size
        lab = self.cell_labels.reshape(G, G)
        comp = np.full(G * G, -1, dtype=np.int64)
        n_total = 0
        for k in np.unique(lab[lab >= 0]):
            c, n = ndimage.label(lab == k)
            m = c.reshape(-1) > 0
            comp[m] = c.reshape(-1)[m] - 1 + n_total
            n_total += n
        px = comp[np.maximum(self.source, 0)]
        px = np.where(self.source >= 0, px, -1)
        valid = px >= 0
        if n_total == 0 or not valid.any():  # nothing was named: no region
            return np.full(self.source.shape, -1, dtype=np.int32), []
        area = np.bincount(px[valid], minlength=n_total).astype(np.float64) * self.resolution ** 2
        order = np.argsort(-area, kind="stable")
        new_id = np.empty(n_total, dtype=np.int64)
        new_id[order] = np.arange(1, n_total + 1)
        region = np.where(valid, new_id[np.maximum(px, 0)], -1).astype(np.int32)
        rr, cc = np.nonzero(valid)
        ids = region[rr, cc] - 1
        geo = self.map_geometry()
        xy = geo.pixel_to_world(rr, cc)
        n_px = np.bincount(ids, minlength=n_total).astype(np.float64)
        cx = np.bincount(ids, weights=xy[:, 0], minlength=n_total) / np.maximum(n_px, 1)
        cy = np.bincount(ids, weights=xy[:, 1], minlength=n_total) / np.maximum(n_px, 1)
        V = len(self.vocabulary)
        # p(word | region): mean over the region's pixels = cell rows weighted by their pixel counts
        cells = self.source[rr, cc]
        pair = ids.astype(np.int64) * (G * G) + cells
        uniq, cnt = np.unique(pair, return_counts=True)
        reg_of, cell_of = np.divmod(uniq, G * G)
        wp = np.zeros((n_total, V))
        np.add.at(wp, reg_of, cnt[:, None] * self.word_probs[cell_of])
        wp /= np.maximum(n_px, 1)[:, None]
        first_cell = np.zeros(n_total, dtype=np.int64)
        first_cell[reg_of[::-1]] = cell_of[::-1]
        rows = []
        for rid in range(n_total):
            cell = int(first_cell[rid])
            k = int(self.cell_labels.reshape(-1)[cell])
            top = np.argsort(-wp[rid], kind="stable")
            rows.append({
                "region": rid + 1, "class": self.class_names[k] if k >= 0 else "",
                "class_index": k, "place_name": str(self.cell_names.reshape(-1)[cell]),
                "area_m2": float(n_px[rid] * self.resolution ** 2),
                "centroid_x": float(cx[rid]), "centroid_y": float(cy[rid]),
                "words": [(self.vocabulary[j], float(wp[rid, j])) for j in top],
            })
        rows.sort(key=lambda r: r["region"])
        return region, rows

    # ------------------------------------------------------------- save / load
    def to_arrays(self, region: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """The npz arrays; ``region``: :meth:`regions`' id map when already computed."""
        if region is None:
            region, _ = self.regions()
        return {
            "labels": self.labels.astype(np.int16),
            "entropy": self.entropy,
            "region": region,
            "occupancy": self.occupancy.astype(np.int8),
            "source": self.source.astype(np.int32),
            "class_names": np.asarray(self.class_names, dtype=str),
            "vocabulary": np.asarray(self.vocabulary, dtype=str),
            "word_probs": self.word_probs.astype(np.float32),
            "cell_labels": self.cell_labels.astype(np.int16),
            "cell_names": np.asarray(self.cell_names, dtype=str),
            "cell_entropy": self.cell_entropy.astype(np.float32),
            "grid_occupancy": self.grid_occupancy.astype(np.int8),
            "resolution": np.float64(self.resolution),
            "origin": np.asarray(self.origin, dtype=np.float64),
            "frame": np.asarray([self.frame.row0, self.frame.col0, self.frame.block, self.frame.grid_size],
                                dtype=np.int64),
            "place_words": np.asarray(json.dumps(self.place_words)),
            # timings vary run to run: they go to session.json only, so the npz is byte-deterministic
            "meta": np.asarray(json.dumps({k: v for k, v in self.meta.items() if k not in TIMING_KEYS},
                                          sort_keys=True)),
        }

    @classmethod
    def load(cls, out_dir: str | Path) -> "SemanticMap":
        """Read ``OUT_DIR/semantic_map.npz`` written by :func:`write_outputs`."""
        path = Path(out_dir) / NPZ_NAME
        if not path.is_file():
            raise FileNotFoundError(f"{path} not found: run `spcomapgan map-session ... --out {out_dir}` first")
        try:
            with np.load(path, allow_pickle=False) as z:
                a = {k: z[k] for k in z.files}
        except Exception as exc:  # noqa: BLE001 - named
            raise ValueError(f"{path} is not a readable semantic map: {exc}") from exc
        missing = [k for k in ("source", "occupancy", "word_probs", "vocabulary", "cell_labels", "frame") if k not in a]
        if missing:
            raise ValueError(f"{path}: not a semantic map written by map-session (missing {missing})")
        occ = a["occupancy"]
        row0, col0, block, G = (int(v) for v in a["frame"])
        frame = GridFrame(row0, col0, block, G, tuple(occ.shape), float(a["resolution"]))
        return cls(
            occupancy=occ, source=a["source"], resolution=float(a["resolution"]),
            origin=tuple(float(v) for v in a["origin"]), class_names=[str(c) for c in a["class_names"]],
            place_words=json.loads(str(a["place_words"])), vocabulary=[str(v) for v in a["vocabulary"]],
            cell_labels=a["cell_labels"], cell_names=a["cell_names"].astype(object), cell_entropy=a["cell_entropy"],
            word_probs=a["word_probs"], frame=frame, grid_occupancy=a["grid_occupancy"],
            meta=json.loads(str(a["meta"])),
        )


# =========================================================================== the pipeline


def _session_defaults(session_cfg: Mapping[str, Any] | None) -> dict[str, Any]:
    cfg = {"margin_m": 0.3, "snap_radius_m": 0.5, "count_scale": 100, "stop_words": "english",
           "min_region_m2": 0.25, "top_words": 5, "aliases": {}}
    cfg.update(dict(session_cfg or {}))
    return cfg


def build_semantic_map(session, occ_map, generator, class_names: Sequence[str], method: str,
                       infer_cfg: Mapping[str, Any], session_cfg: Mapping[str, Any] | None = None,
                       seed: int = 0, grid_size: int | None = None, vocabulary: Sequence[str] | None = None,
                       progress=None) -> SemanticMap:
    """Map ``session`` on ``occ_map`` with ``method`` (steps 1-5 of the module docstring).

    ``generator``: the checkpoint's generator (its ``grid_size`` sets ``G`` unless
    ``grid_size`` is given; used by the GAN methods). ``vocabulary``: fixed bag-of-words
    columns (default: the session's words). ``progress``: a tqdm bar to advance.
    """
    cfg = _session_defaults(session_cfg)
    class_names = list(class_names)
    G = int(grid_size or getattr(generator, "grid_size"))

    def step(desc):
        if progress is not None:
            progress.set_description(desc)
            progress.update(1)

    place_words = class_place_words(class_names, cfg["aliases"])
    xy_all = np.vstack([session.image_xy, session.word_xy])
    geo_in = occ_map.contains(xy_all) if len(xy_all) else np.zeros(0, bool)
    anchors = np.stack(occ_map.world_to_pixel(xy_all[geo_in]), axis=1) if geo_in.any() else None
    frame = fit_frame(occ_map.occupancy, occ_map.resolution, G, float(cfg["margin_m"]), anchors)
    grid_occ = frame.resample(occ_map.occupancy)
    step("place observations")
    snap = float(cfg["snap_radius_m"])
    img = place_observations(session.image_xy, occ_map, frame, grid_occ, snap, lambda i: session.where("image", i))
    wrd = place_observations(session.word_xy, occ_map, frame, grid_occ, snap, lambda i: session.where("word", i))
    for kind, p in (("image", img), ("word", wrd)):
        if p.n_dropped:
            warnings.warn(f"{session.source}: {p.n_dropped} of {p.cells.size} {kind} observations lie more than "
                          f"{snap} m from the home's free space on the {G}x{G} grid and were skipped", stacklevel=2)
    F, S, observed, vocab = session_counts(img.cells, session.features, wrd.cells, session.utterances, G,
                                           float(cfg["count_scale"]), cfg["stop_words"], vocabulary)
    step(f"fit {method}")
    t0 = time.perf_counter()
    model = fit_method(method, infer_cfg, generator, class_names, place_words, grid_occ, F, S, observed, vocab, seed)
    fit_s = time.perf_counter() - t0
    step("map back")
    post = cell_posteriors(model, method, grid_occ, place_words)
    source = full_resolution_source(frame, occ_map.occupancy, grid_occ)
    meta = {
        "method": method, "seed": int(seed), "map": str(occ_map.source), "session": str(session.source),
        "session_format": session.fmt, "trials": [int(t) for t in session.trials], "grid": frame.to_dict(),
        "images": {"total": int(img.cells.size), "snapped": int(img.snapped.sum()), "dropped": img.n_dropped},
        "utterances": {"total": int(wrd.cells.size), "snapped": int(wrd.snapped.sum()), "dropped": wrd.n_dropped},
        "observed_cells": int(observed.sum()), "vocabulary_size": len(vocab), "fit_seconds": round(fit_s, 3),
        "hyperparameters": dict(infer_cfg[method]),
        "session_config": {k: v for k, v in cfg.items() if k != "aliases"},
    }
    return SemanticMap(
        occupancy=np.asarray(occ_map.occupancy, dtype=np.int8), source=source, resolution=float(occ_map.resolution),
        origin=tuple(float(v) for v in occ_map.origin), class_names=class_names, place_words=place_words,
        vocabulary=list(vocab), cell_labels=post["labels"].reshape(-1), cell_names=post["names"].reshape(-1),
        cell_entropy=post["entropy"].reshape(-1).astype(np.float32), word_probs=post["word_probs"].astype(np.float32),
        frame=frame, grid_occupancy=grid_occ, meta=meta,
    )


def _window(smap: SemanticMap) -> tuple[slice, slice]:
    """The crop's pixels that lie on the map (rows, cols)."""
    f, (H, W) = smap.frame, smap.occupancy.shape
    return (slice(max(0, f.row0), min(H, f.row0 + f.side_px)), slice(max(0, f.col0), min(W, f.col0 + f.side_px)))


def _scale(window: tuple[slice, slice], target_px: int = 640) -> int:
    side = max(window[0].stop - window[0].start, window[1].stop - window[1].start)
    return max(1, int(round(target_px / max(1, side))))


def semantic_map_png(smap: SemanticMap, region: np.ndarray, rows: list[dict[str, Any]], title: str) -> np.ndarray:
    """The colour figure: a colour per class, walls dark, region ids at their centroids, legend."""
    import cv2

    from spcomapgan.core.render import caption, colour_map, with_legend

    win = _window(smap)
    s = _scale(win)
    img = colour_map(smap.occupancy[win], smap.labels[win], len(smap.class_names), cell_px=s)
    geo = smap.map_geometry()
    listed = [r for r in rows if r["area_m2"] >= float(smap.meta.get("session_config", {}).get("min_region_m2", 0))]
    for r in listed:
        pr, pc = geo.world_to_pixel(np.array([[r["centroid_x"], r["centroid_y"]]]))
        y, x = (int(pr[0]) - win[0].start) * s + s // 2, (int(pc[0]) - win[1].start) * s + s // 2
        cv2.putText(img, str(r["region"]), (x - 6, y + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    present = sorted({int(k) for k in np.unique(smap.cell_labels) if k >= 0})
    names = [n if i in present else f"({n})" for i, n in enumerate(smap.class_names)]
    return with_legend(caption(img, title), names)


def heat_png(smap: SemanticMap, values: np.ndarray, title: str, vmax: float | None = None,
             markers: Sequence[tuple[float, float, str]] = ()) -> np.ndarray:
    """A heat map of per-pixel ``values`` (``(H, W)``, NaN = none) over the crop, walls dark, scale bar;
    ``markers``: ``(x, y, text)`` in metres, drawn as a cross with its text."""
    import cv2

    from spcomapgan.core.render import UNKNOWN_BGR, WALL_BGR, caption

    win = _window(smap)
    s = _scale(win)
    v = values[win].astype(np.float64)
    occ = smap.occupancy[win]
    top = float(np.nanmax(v)) if vmax is None and np.isfinite(v).any() else float(vmax or 1.0)
    top = top if top > 0 else 1.0
    u8 = np.clip(np.nan_to_num(v / top, nan=0.0) * 255, 0, 255).astype(np.uint8)
    img = cv2.applyColorMap(u8, cv2.COLORMAP_VIRIDIS)
    img[~np.isfinite(v)] = (255, 255, 255)
    img[occ == UNKNOWN] = UNKNOWN_BGR
    img[occ == OCCUPIED] = WALL_BGR
    img = cv2.resize(img, None, fx=s, fy=s, interpolation=cv2.INTER_NEAREST)
    geo = smap.map_geometry()
    for x, y, text in markers:
        pr, pc = geo.world_to_pixel(np.array([[x, y]]))
        py, px = (int(pr[0]) - win[0].start) * s + s // 2, (int(pc[0]) - win[1].start) * s + s // 2
        cv2.drawMarker(img, (px, py), (0, 0, 255), cv2.MARKER_CROSS, 14, 2)
        cv2.putText(img, text, (px + 8, py - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 255), 1, cv2.LINE_AA)
    bar = np.full((28, img.shape[1], 3), 255, np.uint8)
    ramp = cv2.applyColorMap(np.linspace(0, 255, max(2, img.shape[1] - 120)).astype(np.uint8)[None], cv2.COLORMAP_VIRIDIS)
    bar[4:16, 60 : 60 + ramp.shape[1]] = ramp[0][None]
    cv2.putText(bar, "0", (40, 15), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(bar, f"{top:.3g}", (64 + ramp.shape[1], 15), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([caption(img, title), bar])


def _region_tables(rows: list[dict[str, Any]], min_area: float, top: int, title: str) -> tuple[list, list, str]:
    listed = [r for r in rows if r["area_m2"] >= min_area]
    small = [r for r in rows if r["area_m2"] < min_area]
    header = ["region", "class", "place_name", "area_m2", "centroid_x", "centroid_y"]
    for i in range(1, top + 1):
        header += [f"word_{i}", f"p_{i}"]
    csv_rows = []
    md = [f"# Regions: {title}", "",
          "| region | class | place name | area (m²) | centroid (x, y) m | most probable words |",
          "|---:|---|---|---:|---|---|"]
    for r in listed:
        words = r["words"][:top]
        row = [r["region"], r["class"], r["place_name"], f"{r['area_m2']:.2f}", f"{r['centroid_x']:.3f}",
               f"{r['centroid_y']:.3f}"]
        for w, p in words:
            row += [w, f"{p:.4f}"]
        row += [""] * (len(header) - len(row))
        csv_rows.append(row)
        wtxt = ", ".join(f"{w} {p:.2f}" for w, p in words)
        md.append(f"| {r['region']} | {r['class'] or '—'} | {r['place_name'] or '—'} | {r['area_m2']:.2f} | "
                  f"({r['centroid_x']:.2f}, {r['centroid_y']:.2f}) | {wtxt} |")
    if small:
        md += ["", f"{len(small)} smaller regions ({sum(r['area_m2'] for r in small):.2f} m² in all, each under "
                   f"{min_area:g} m²) are not listed."]
    return header, csv_rows, "\n".join(md) + "\n"


def semantic_layer(smap: SemanticMap) -> tuple[np.ndarray, dict[str, Any]]:
    """The ROS map_server semantic layer: ``(H, W)`` uint8 values and the extra yaml keys.

    ``mode: raw``: value ``k < 100`` = class ``k``; 100 = occupied; 255 (-1) = unknown or
    no label. Read as an occupancy grid it gives free / occupied / unknown.
    """
    if len(smap.class_names) >= 100:
        raise ValueError("the semantic layer encodes at most 99 classes")
    img = np.full(smap.occupancy.shape, 255, np.uint8)
    img[smap.occupancy == OCCUPIED] = 100
    lab = smap.labels
    img[lab >= 0] = lab[lab >= 0].astype(np.uint8)
    extra = {
        "semantic_classes": {int(i): str(n) for i, n in enumerate(smap.class_names)},
        "semantic_encoding": "mode raw: value k < 100 = class k (semantic_classes); 100 = occupied; "
                             "255 = unknown or no label",
    }
    return img, extra


def write_outputs(out_dir: str | Path, smap: SemanticMap, title: str) -> list[Path]:
    """Write every output file of ``map-session`` into ``out_dir`` (each file atomically;
    the npz last, so ``query`` never sees a half-written map). Returns the paths."""
    from spcomapgan.sessions.mapserver import write_map

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = smap.meta.get("session_config", {})
    min_area, top = float(cfg.get("min_region_m2", 0.25)), int(cfg.get("top_words", 5))
    top = max(1, min(top, len(smap.vocabulary)))
    region, rows = smap.regions()
    header, csv_rows, md = _region_tables(rows, min_area, top, title)
    io.write_png(out / "semantic_map.png", semantic_map_png(smap, region, rows, title))
    ent = smap.entropy
    io.write_png(out / "uncertainty.png", heat_png(smap, ent, f"posterior entropy (nats): {title}",
                                                   vmax=math.log(max(2, len(smap.class_names)))))
    io.write_csv(out / "regions.csv", header, csv_rows)
    io.write_text(out / "regions.md", md)
    layer, extra = semantic_layer(smap)
    write_map(out / "semantic_map.yaml", layer, smap.resolution, smap.origin, mode="raw",
              image_name="semantic_map_layer.png", extra=extra)
    meta = dict(smap.meta)
    meta["regions"] = len(rows)
    meta["regions_listed"] = len(csv_rows)
    io.write_json(out / "session.json", meta)
    for stale in out.glob("where_*.png"):  # answers about the previous map
        stale.unlink()
    io.write_npz(out / NPZ_NAME, smap.to_arrays(region))
    return [out / n for n in ("semantic_map.png", "uncertainty.png", "regions.csv", "regions.md",
                              "semantic_map.yaml", "semantic_map_layer.png", "session.json", NPZ_NAME)]


def file_sha256(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def map_session(session_dir, map_yaml, checkpoint, out_dir, method: str = "spcomapgan", trials=None, seed: int = 0,
                infer_cfg: Mapping[str, Any] | None = None, session_cfg: Mapping[str, Any] | None = None,
                show_progress: bool = True) -> SemanticMap:
    """``spcomapgan map-session``: read, map, write ``out_dir``; returns the :class:`SemanticMap`."""
    import torch
    from tqdm import tqdm

    from spcomapgan.completion.checkpoint import load_generator
    from spcomapgan.sessions.mapserver import read_map
    from spcomapgan.sessions.session import read_session

    if method not in METHODS:
        raise ValueError(f"--method: expected one of {', '.join(METHODS)}, got {method!r}")
    if infer_cfg is None:
        raise ValueError("infer_cfg: the method hyperparameters (the `infer` section of the configuration)")
    if Path(out_dir).exists() and not Path(out_dir).is_dir():
        raise ValueError(f"--out {out_dir}: exists and is not a folder")
    t0 = time.perf_counter()
    with tqdm(total=5, desc="read session", unit="step", disable=not show_progress) as bar:
        session = read_session(session_dir, trials)
        occ_map = read_map(map_yaml)
        generator, ck_meta = load_generator(checkpoint)
        torch.set_num_threads(int(infer_cfg.get("torch_threads", 1)))
        bar.update(1)
        smap = build_semantic_map(session, occ_map, generator, ck_meta["class_names"], method, infer_cfg,
                                  session_cfg, seed, progress=bar)
        smap.meta["checkpoint"] = {"path": str(checkpoint), "sha256": file_sha256(checkpoint),
                                   "grid_size": int(ck_meta["grid_size"]), "class_names": list(ck_meta["class_names"])}
        bar.set_description("write outputs")
        home = Path(str(session.source)).name or str(session.source)
        trials_txt = " ".join(str(t) for t in smap.meta["trials"])
        write_outputs(out_dir, smap, f"{home}, {method}, trials {trials_txt}, seed {seed}")
        bar.update(1)
    smap.meta["total_seconds"] = round(time.perf_counter() - t0, 3)
    return smap


def where_word(out_dir: str | Path, word: str) -> tuple[Path, list[dict[str, Any]]]:
    """``spcomapgan query --where WORD``: the heat map ``where_<WORD>.png`` of ``p(WORD | position)``
    and the regions where the word is most probable (``p`` at least half the best region's),
    best first; each row carries ``p`` besides the region fields."""
    import re

    smap = SemanticMap.load(out_dir)
    j = smap.word_index(word)
    cfg = smap.meta.get("session_config", {})
    min_area = float(cfg.get("min_region_m2", 0.25))
    _, rows = smap.regions()
    listed = [r for r in rows if r["area_m2"] >= min_area] or rows
    for r in listed:
        r["p"] = dict(r["words"])[smap.vocabulary[j]]
    best = max((r["p"] for r in listed), default=0.0)
    chosen = sorted([r for r in listed if r["p"] >= 0.5 * best], key=lambda r: -r["p"])
    p_px = np.where(smap.source >= 0, smap.word_probs[np.maximum(smap.source, 0), j], np.nan)
    img = heat_png(smap, p_px, f"p({smap.vocabulary[j]} | position); regions " +
                   ", ".join(str(r["region"]) for r in chosen),
                   markers=[(r["centroid_x"], r["centroid_y"], str(r["region"])) for r in chosen])
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", smap.vocabulary[j]) or "word"
    path = Path(out_dir) / f"where_{safe}.png"
    io.write_png(path, img)
    return path, chosen
