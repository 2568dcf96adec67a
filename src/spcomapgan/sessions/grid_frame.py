"""The grid frame of a mapped session: the models' ``G x G`` grid laid over a ROS map.

A ROS map of ``(H, W)`` pixels gets a square window cut into ``G x G`` blocks of pixels
(:class:`GridFrame`, chosen by :func:`fit_frame`); observations are placed on its cells
(:func:`place_observations`), positions asked are read through it (:func:`read_cells`), and the
grid result is mapped back to every free map pixel (:func:`full_resolution_source`). The rules
are steps 1-3 and 5 of :mod:`spcomapgan.sessions.mapping`; the result they serve is
:class:`spcomapgan.sessions.semantic_map.SemanticMap`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

__all__ = ["GridFrame", "Placement", "check_on_map", "fit_frame", "full_resolution_source", "place_observations",
           "read_cells"]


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
                       snap_radius_m: float, where, source: np.ndarray | None = None) -> Placement:
    """Grid cells of positions ``xy`` ``(N, 2)`` metres (see the module docstring).

    ``where(i)`` names observation ``i`` for the error about a position off the map. ``source``
    (:func:`full_resolution_source`, optional): an observation whose grid cell is not free takes the
    cell ``source`` gives its pixel, or the nearest pixel that has one within ``snap_radius_m``: the
    cell a question at the same position is answered from (:meth:`SemanticMap.cells_at`; a toilet
    too small to keep a free cell on the grid lends its name to the cell its own pixels read, not to
    the nearest free cell behind a wall); the others snap as above.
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
    if source is not None and need.any():
        at = np.flatnonzero(need)
        read, nearest = read_cells(source, frame, grid_occupancy, rows[at], cols[at],
                                   snap_radius_m / float(occ_map.resolution))
        use = read >= 0
        cells = cells.copy()
        cells[at[use]] = read[use]
        snapped[at] = nearest
        need[at[use]] = False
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


def read_cells(source: np.ndarray, frame: GridFrame, grid_occupancy: np.ndarray, rows: np.ndarray, cols: np.ndarray,
               max_px: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
    """``(cells (N,), nearest (N,) bool)``: the grid cell a position at map pixel ``(rows, cols)`` reads:
    the cell behind its pixel (``source``, :func:`full_resolution_source`); for a pixel without one
    (a wall or unknown pixel) its own grid cell when that is free; else the cell of the nearest
    labelled pixel within ``max_px`` pixels (``nearest``); ``-1`` where none is. One rule for where an
    observation is placed (:func:`place_observations`) and where a question reads
    (:meth:`SemanticMap.cells_at`)."""
    cells = source[rows, cols].astype(np.int64)
    own = frame.cells_of_pixels(rows, cols)
    free = grid_occupancy.reshape(-1) == FREE
    cells = np.where((cells < 0) & (own >= 0) & free[np.maximum(own, 0)], own, cells)
    nearest = np.zeros(cells.shape, dtype=bool)
    miss = cells < 0
    if miss.any() and (source >= 0).any():
        dist, (ni, nj) = ndimage.distance_transform_edt(source < 0, return_indices=True)
        nearest = miss & (dist[rows, cols] <= max_px)
        cells[nearest] = source[ni[rows[nearest], cols[nearest]], nj[rows[nearest], cols[nearest]]]
    return cells, nearest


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
