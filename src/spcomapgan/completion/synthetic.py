"""Rectangular homes for training without a data set: the tests' tiny homes and the throughput
benchmarks' (benchmarks/train_throughput.py, benchmarks/profile_epoch.py)."""

from __future__ import annotations

import numpy as np

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

LABELS = ("random", "by_size")


def box_homes(n: int, grid: int, n_classes: int, seed: int = 0, labels: str = "random") -> dict[str, np.ndarray]:
    """``n`` homes on a ``grid x grid`` grid: an outer wall around 2-5 rectangular rooms split by
    one-cell walls, about a twelfth of the inner wall cells opened as door gaps.

    ``labels``: ``"random"``, each room a class drawn uniformly from ``n_classes``; ``"by_size"``,
    the k-th largest room class ``min(k, n_classes - 1)``, so that the class can be learned from
    the layout. Returns the arrays of a rasterised split: ``occupancy`` ``(n, grid, grid)`` int8
    (FREE / OCCUPIED / UNKNOWN), ``labels`` int8 (room class, -1 off the rooms) and ``rooms``
    int16 (room index, -1 off the rooms). Deterministic in ``seed``."""
    if labels not in LABELS:
        raise ValueError(f"labels: expected one of {LABELS}, got {labels!r}")
    rng = np.random.default_rng(seed)
    occ = np.full((n, grid, grid), UNKNOWN, np.int8)
    lab = np.full((n, grid, grid), -1, np.int8)
    rooms = np.full((n, grid, grid), -1, np.int16)
    for i in range(n):  # homes, not cells: each home's rooms are a handful of slices
        m = int(rng.integers(1, max(2, grid // 8)))
        r0, c0, r1, c1 = m, m, grid - m, grid - m
        occ[i, r0:r1, c0:c1] = OCCUPIED
        boxes = [(r0 + 1, c0 + 1, r1 - 1, c1 - 1)]
        for _ in range(int(rng.integers(1, 5))):
            j = int(np.argmax([(b[2] - b[0]) * (b[3] - b[1]) for b in boxes]))
            a, b, c, d = boxes.pop(j)
            horiz = (c - a) > (d - b)
            lo, hi = (a, c) if horiz else (b, d)
            if hi - lo < 8:
                boxes.append((a, b, c, d))
                break
            s = int(rng.integers(lo + 3, hi - 3))
            boxes += [(a, b, s, d), (s + 1, b, c, d)] if horiz else [(a, b, c, s), (a, s + 1, c, d)]
        if labels == "by_size":
            rank = np.argsort(np.argsort([(c - a) * (d - b) for a, b, c, d in boxes])[::-1])
        for k, (a, b, c, d) in enumerate(boxes):
            occ[i, a:c, b:d] = FREE
            rooms[i, a:c, b:d] = k
            lab[i, a:c, b:d] = min(int(rank[k]), n_classes - 1) if labels == "by_size" else int(rng.integers(n_classes))
        wall = np.argwhere(occ[i, r0 + 1 : r1 - 1, c0 + 1 : c1 - 1] == OCCUPIED)
        for r, c in wall[rng.permutation(len(wall))[: max(1, len(wall) // 12)]]:
            occ[i, r0 + 1 + r, c0 + 1 + c] = FREE
    return {"occupancy": occ, "labels": lab, "rooms": rooms}
