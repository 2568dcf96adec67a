"""A mapped session: the :class:`SemanticMap` result at the ROS map's full resolution.

:class:`SemanticMap` holds what :mod:`spcomapgan.sessions.mapping` made of a session on its grid
frame (:mod:`spcomapgan.sessions.grid_frame`), mapped back to every free map pixel, and answers
queries (words and place names at positions, regions); it saves to and loads from
``OUT_DIR/semantic_map.npz``.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy import ndimage

from spcomapgan.core.grid import NO_LABEL
from spcomapgan.sessions.grid_frame import GridFrame, check_on_map, read_cells
from spcomapgan.sessions.occupancy import OccupancyMap

# hearings this close to a position's nearest one are pooled with it (metres): the same pose
POOL_M = 1e-6

__all__ = ["NPZ_NAME", "TIMING_KEYS", "SemanticMap", "most_probable_regions"]

NPZ_NAME = "semantic_map.npz"
TIMING_KEYS = ("fit_seconds", "total_seconds")


@dataclass
class SemanticMap:
    """A mapped session at the map's full resolution (see the module docstring).

    Per map pixel (``(H, W)``): ``occupancy`` (int8), ``source`` (int32 grid cell, ``-1``
    = no label). Per grid cell (``G*G`` rows): ``cell_labels`` (int16 class), ``cell_names``
    (place name), ``cell_entropy`` (nats), ``word_probs`` (``(G*G, V)`` float32).

    The **naming gate at positions** (cell naming with a gate, docs/method.md#cell-naming):
    ``hearing_xy`` ``(K, 2)`` metres where place names were heard, ``hearing_names`` ``(K, N)``
    their names' shares over the vocabulary columns ``name_columns`` ``(N,)``, and
    ``name_gate_m``: a position within ``name_gate_m`` (straight line) of its nearest hearing is
    answered with that hearing's names (pooled with the hearings equally near: one pose, two
    trials), as the cells within the gate are, but measured from the
    position itself rather than from its grid cell (a cell is 0.2-0.3 m wide on a home's 64 x 64
    grid, and the snapping would hand a position near a room's edge the neighbour's teaching).
    ``name_gates_m`` ``(N,)`` the gate of each name (``session.name_gate_m`` or less, with
    ``name_gate_same``): a position is gated by its nearest hearing as far as that hearing's most
    heard name reaches (empty: ``name_gate_m`` for all). Empty (``name_gate_m`` 0) for every other
    naming.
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
    hearing_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    hearing_names: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), np.float32))
    name_columns: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    name_gate_m: float = 0.0
    name_gates_m: np.ndarray = field(default_factory=lambda: np.zeros(0))

    # ------------------------------------------------------------- per pixel
    @property
    def region_settings(self) -> tuple[float, int]:
        """``(min_region_m2, top_words)`` of the session configuration the map was made with
        (defaults 0.25 m², 5; ``top_words`` clipped to ``[1, vocabulary size]``): which regions the
        tables, the page and ``query --where`` list, and how many words they show."""
        cfg = self.meta.get("session_config", {})
        top = max(1, min(int(cfg.get("top_words", 5)), len(self.vocabulary)))
        return float(cfg.get("min_region_m2", 0.25)), top

    @property
    def window(self) -> tuple[slice, slice]:
        """The crop's pixels that lie on the map ``(rows, cols)``: what the figures and the page show."""
        f, (H, W) = self.frame, self.occupancy.shape
        return (slice(max(0, f.row0), min(H, f.row0 + f.side_px)), slice(max(0, f.col0), min(W, f.col0 + f.side_px)))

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

    def map_geometry(self) -> OccupancyMap:
        """The map's geometry (pixel <-> metre conversions) as an :class:`OccupancyMap`."""
        return OccupancyMap(self.occupancy, self.resolution, tuple(self.origin), self.meta.get("map", ""))

    # ------------------------------------------------------------- queries
    def cells_at(self, xy: np.ndarray, where=lambda i: f"position {i + 1}") -> tuple[np.ndarray, int]:
        """``(cells (N,), n_nearest)``: the grid cell answering each position ``xy`` (N, 2), as an
        observation at that position is placed: the cell behind its pixel (:attr:`source`); for a
        pixel without one (a wall or unknown pixel), its own grid cell when that is free; else the
        cell of the nearest labelled pixel (``n_nearest`` of them)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        geo = self.map_geometry()
        bad = ~np.isfinite(xy).all(axis=1)
        if bad.any():
            raise ValueError(f"{where(int(np.flatnonzero(bad)[0]))}: position is not a finite number")
        check_on_map(geo, xy, where)
        rows, cols = geo.world_to_pixel(xy)
        cells, nearest = read_cells(self.source, self.frame, self.grid_occupancy, rows, cols)
        if (cells < 0).any():
            raise ValueError("the semantic map has no labelled pixel")
        return cells, int(nearest.sum())

    @property
    def name_gate_radii(self) -> np.ndarray:
        """``(n,)`` the naming gate of each of :attr:`name_columns`, metres: ``name_gates_m``, or
        ``name_gate_m`` for every name where the map has no per-name gates."""
        if len(self.name_gates_m):
            return np.asarray(self.name_gates_m, dtype=np.float64)
        return np.full(len(self.name_columns), float(self.name_gate_m))

    def place_name_hearings(self, cols: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(shares (M, n), xy (M, 2))``: the hearings of the place names ``cols`` (indices into
        :attr:`name_columns`; default all), only those that heard one of them, each row the shares
        of its names (summing to 1), and where they were heard (metres)."""
        cols = np.arange(len(self.name_columns)) if cols is None else np.asarray(cols, dtype=np.intp)
        if len(self.hearing_xy) == 0:
            return np.zeros((0, cols.size)), np.zeros((0, 2))
        H = np.asarray(self.hearing_names, dtype=np.float64)[:, cols]
        heard = H.sum(axis=1) > 0
        return H[heard] / H[heard].sum(axis=1, keepdims=True), np.asarray(self.hearing_xy, dtype=np.float64)[heard]

    def gated_shares(self, xy, names: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(inside (N,) bool, shares (N, n))``: the names' shares heard at the nearest hearing of
        each position ``xy`` ``(N, 2)`` (metres), pooled over the hearings equally near (two trials
        recorded at one pose that heard two names there count both), for the positions within the
        gate of the pooled hearing's most heard name. ``names``: indices into :attr:`name_columns`
        (default all), and only hearings of those names count (a question among some names)."""
        return self._gate(xy, names)[:2]

    def _gate(self, xy, names: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`gated_shares` and ``(N,)`` the metres to the nearest hearing (``inf``: none), from
        one pass over the hearings."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        cols = np.arange(len(self.name_columns)) if names is None else np.asarray(names, dtype=np.intp)
        H, hxy = self.place_name_hearings(cols)
        d = np.sqrt(((xy[:, None, :] - hxy[None, :, :]) ** 2).sum(axis=2))
        dmin = d.min(axis=1) if len(H) else np.full(len(xy), np.inf)
        if self.name_gate_m <= 0 or len(H) == 0:
            return np.zeros(len(xy), dtype=bool), np.zeros((len(xy), cols.size)), dmin
        shares = (d <= dmin[:, None] + POOL_M).astype(np.float64) @ H
        shares /= shares.sum(axis=1, keepdims=True)
        gates = self.name_gate_radii[cols]
        reach = np.where(shares >= shares.max(axis=1, keepdims=True) - 1e-9, gates[None, :], 0.0).max(axis=1)
        return dmin <= reach, shares, dmin

    def provenance_at(self, xy, among: Sequence[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(heard (N,) bool, heard_m (N,))``: where each answer of :meth:`place_names_at` comes
        from, for a robot deciding whether to trust it or ask. ``heard``: the position lies within
        the naming gate of a hearing, so the answer is a name said there; else it is the map's
        (its completion, for a place nobody named nearby). ``heard_m``: metres from the position to
        the nearest hearing of a place name (of ``among``'s, with ``among``), ``inf`` where none was
        heard (``query --positions`` prints both: docs/robots.md)."""
        inside, _, heard_m = self._gate(xy, self.asked_columns(among)[1])
        return inside, heard_m

    def asked_columns(self, among: Sequence[str] | None) -> tuple[np.ndarray, np.ndarray]:
        """``(words, names)``: the vocabulary columns of the names ``among`` (case-insensitive; those
        the vocabulary lacks cannot be answered; ``None``: every word) and the indices into
        :attr:`name_columns` of those that are place names (``None``: all)."""
        ncols = np.asarray(self.name_columns, dtype=np.intp)
        if among is None:
            return np.arange(len(self.vocabulary)), np.arange(ncols.size)
        low = np.asarray([str(v).strip().lower() for v in self.vocabulary], dtype=object)
        want = np.flatnonzero(np.isin(low, [str(a).strip().lower() for a in among]))
        return want, np.flatnonzero(np.isin(ncols, want))

    def _gated(self, xy, among, where):
        """What :meth:`word_probs_at` and :meth:`place_names_at` both read, once: the positions'
        cells, :meth:`asked_columns` of ``among`` and :meth:`gated_shares` of the asked names."""
        cells = self.cells_at(xy, where)[0]
        want, asked = self.asked_columns(among)
        return (cells, want, asked, *self.gated_shares(xy, asked))

    def _probs(self, cells, asked, inside, shares) -> np.ndarray:
        p = self.word_probs[cells].astype(np.float64)
        if inside.any():
            cols = np.asarray(self.name_columns, dtype=np.intp)[asked]
            rows = p[inside]
            rows[:, cols] = rows[:, cols].sum(axis=1, keepdims=True) * shares[inside]
            p[inside] = rows
        return p

    def _names(self, cells, want, asked, inside, shares, among) -> np.ndarray:
        names = np.asarray(self.cell_names, dtype=object).reshape(-1)[cells]
        vocab = np.asarray(self.vocabulary, dtype=object)
        ncols = np.asarray(self.name_columns, dtype=np.intp)
        if among is not None:
            if want.size == 0:
                return np.full(len(cells), "", dtype=object)
            post = self.word_probs[cells][:, want]
            names = np.where(np.isin(names, vocab[want]), names, vocab[want][np.argmax(post, axis=1)])
        if inside.any():
            top = shares[inside] >= shares[inside].max(axis=1, keepdims=True) - 1e-9
            # among the names heard equally: the cell's most probable, then a coin flip of the map's seed
            prob = np.round(self.word_probs[cells[inside]][:, ncols[asked]].astype(np.float64), 6)
            coin = np.random.default_rng(int(self.meta.get("seed", 0))).random(len(vocab))[ncols[asked]]
            names[inside] = vocab[ncols[asked]][np.argmax(np.where(top, 1.0 + prob + 1e-8 * coin, 0.0), axis=1)]
        return names

    def word_probs_at(self, xy, where=lambda i: f"position {i + 1}", among: Sequence[str] | None = None) -> np.ndarray:
        """``(N, V)`` ``p(word | position)``: the cell's words, its place names those of the nearest
        hearing where the position lies within the naming gate (class docstring); with ``among``
        (:meth:`place_names_at`), only hearings of those names gate, and they share the cell's mass
        of those names."""
        cells, _, asked, inside, shares = self._gated(xy, among, where)
        return self._probs(cells, asked, inside, shares)

    def answers_at(self, xy, top: int = 5, where=lambda i: f"position {i + 1}",
                   among: Sequence[str] | None = None) -> tuple[np.ndarray, list[list[tuple[str, float]]]]:
        """``(place names (N,), words)``: :meth:`place_names_at` and :meth:`words_at` of the same
        positions, from one reading of their cells and the gate (what ``query --positions`` prints)."""
        cells, want, asked, inside, shares = self._gated(xy, among, where)
        if among is not None and want.size == 0:
            raise ValueError(f"among: none of {', '.join(map(str, among))} is in the session vocabulary: "
                             f"{', '.join(self.vocabulary)}")
        p = self._probs(cells, asked, inside, shares)[:, want]
        if among is not None:
            p = p / np.maximum(p.sum(axis=1, keepdims=True), 1e-300)
        names = self._names(cells, want, asked, inside, shares, among)
        return names, self.top_words(p, top, first=names, columns=want)

    def words_at(self, xy, top: int = 5, where=lambda i: f"position {i + 1}",
                 among: Sequence[str] | None = None) -> list[list[tuple[str, float]]]:
        """The ``top`` most probable words (and probabilities) at each position, most probable first;
        among equally probable words, the map's answer (:meth:`place_names_at`) first, so the first
        place name listed is the answer. ``among``: only those names, their probabilities
        normalised over them (``ValueError`` when the vocabulary holds none of them)."""
        return self.answers_at(xy, top, where, among)[1]

    def top_words(self, p: np.ndarray, top: int, first: np.ndarray | None = None,
                  columns: np.ndarray | None = None) -> list[list[tuple[str, float]]]:
        """The ``top`` most probable words of each row of ``p`` ``(N, V')``, most probable first: the
        vocabulary's columns ``columns`` (default all); ``first`` ``(N,)`` a word per row that goes
        first among equally probable ones."""
        vocab = np.asarray(self.vocabulary, dtype=object)[np.arange(len(self.vocabulary)) if columns is None
                                                          else np.asarray(columns, dtype=np.intp)]
        V = len(vocab)
        if not 1 <= int(top) <= V:
            raise ValueError(f"top: expected 1..{V} (the session vocabulary has {V} words), got {top}")
        rank = -np.round(np.asarray(p, dtype=np.float64), 9)
        later = (np.zeros(rank.shape, dtype=bool) if first is None
                 else vocab[None, :] != np.asarray(first, dtype=object)[:, None])
        order = np.lexsort((later, rank), axis=-1)[:, : int(top)]
        return [[(str(vocab[j]), float(p[i, j])) for j in order[i]] for i in range(p.shape[0])]

    def place_names_at(self, xy, among: Sequence[str] | None = None,
                       where=lambda i: f"position {i + 1}") -> np.ndarray:
        """``(N,)`` the predicted place name at each position (the map's answer): its cell's, or
        within the naming gate the nearest hearing's most heard name (class docstring). Where the
        nearest hearings heard two names equally (:meth:`gated_shares`), the cell's ``p(word)``
        decides between them, and where that ties too (one cell heard both), a coin flip seeded by
        the map's seed (``meta["seed"]``): the same map always gives the same answer.

        ``among``: answer which of these names (case-insensitive; those the vocabulary lacks
        cannot be answered): the cell's name where it is one of them, else its most probable one
        of them, and the gate counts only hearings of them. ``""`` everywhere when the
        vocabulary holds none of them."""
        return self._names(*self._gated(xy, among, where), among)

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
            "hearing_xy": np.asarray(self.hearing_xy, dtype=np.float64).reshape(-1, 2),
            "hearing_names": np.asarray(self.hearing_names, dtype=np.float32),
            "name_columns": np.asarray(self.name_columns, dtype=np.int64),
            "name_gate_m": np.float64(self.name_gate_m),
            "name_gates_m": np.asarray(self.name_gates_m, dtype=np.float64),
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
        if not zipfile.is_zipfile(path):
            raise ValueError(f"{path} is not a readable semantic map: not an npz (zip) archive")
        try:
            with np.load(path, allow_pickle=False) as z:
                a = {k: z[k] for k in z.files}
        except ValueError as exc:
            # numpy's own text advises allow_pickle=True: never for a file a user was handed
            reason = "it holds pickled objects" if "pickle" in str(exc) else str(exc)
            raise ValueError(f"{path} is not a readable semantic map: {reason}") from None
        except Exception as exc:  # noqa: BLE001 - named
            raise ValueError(f"{path} is not a readable semantic map: {' '.join(str(exc).split())}") from None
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
            **({"hearing_xy": a["hearing_xy"], "hearing_names": a["hearing_names"], "name_columns": a["name_columns"],
                "name_gate_m": float(a["name_gate_m"])} if "name_gate_m" in a else {}),  # maps of older versions: none
            **({"name_gates_m": a["name_gates_m"]} if "name_gates_m" in a else {}),
        )


def most_probable_regions(rows: list[dict[str, Any]], words: Sequence[str],
                          min_area: float) -> list[list[tuple[dict[str, Any], float]]]:
    """Per word of ``words``: ``[(region row, p(word | region)), ...]``, where it is most probable.

    ``query --where``'s rule: among the listed regions (area at least ``min_area`` m², or all
    regions when none is), those whose ``p(word | region)`` is at least half the best one's, best
    first (ties in region order). ``rows``: :meth:`SemanticMap.regions`' rows.
    """
    listed = [r for r in rows if r["area_m2"] >= min_area] or rows
    out = []
    for word in words:
        p = [dict(r["words"])[word] for r in listed]
        best = max(p, default=0.0)
        out.append(sorted([(r, q) for r, q in zip(listed, p) if q >= 0.5 * best], key=lambda rq: -rq[1]))
    return out
