"""Doors: placing the door tree's segments on shared walls (:func:`place_doors`) and
reading room adjacency back from a finished plan's doors (:func:`room_graph`).

Which rooms a door joins (the spanning tree rooted outside) is decided by the corridor
and studio rules, which add the tree's links to the :class:`Layout`.
"""

from __future__ import annotations

import numpy as np

from spcomapgan.plans.model import Plan
from spcomapgan.plans.procedural.config import GeneratorParams
from spcomapgan.plans.procedural.layout import Draw, Layout, Retry


def place_doors(D: Draw, lay: Layout, P: GeneratorParams) -> list[tuple[int, int, int, int]]:
    """One door per link of ``lay`` (the entrance's outer door first) as ``(orient, c, p0, p1)``
    in cm on the wall line of :meth:`Layout.shared`: ``P.door`` wide (an opening wider), at
    least ``P.clear`` from both ends of the shared wall."""
    out = []
    for parent, child, kind in [(-1, 0, "door")] + lay.links:
        line = lay.exit if parent < 0 else lay.shared(parent, child)
        if line is None:
            raise Retry
        o, c, s0, s1 = line
        avail = s1 - s0 - 2 * P.clear
        width = P.door
        if kind == "open":
            width = max(P.door, int(avail * (0.55 + 0.45 * D.u())))
        if avail < width:
            raise Retry
        p = s0 + P.clear + D.index(avail - width + 1)
        out.append((o, c, p, p + width))
    return out


def room_graph(plan: Plan) -> dict[int, set[int]]:
    """Room adjacency through doors: ``{room index: set of neighbour indices}``.

    A door joins the rooms whose polygon boundary contains the whole door segment;
    a door on the boundary of exactly one room joins it to ``-1`` (outside), which
    then appears as a key too. Every room index is a key; rooms without a polygon
    have no neighbours."""
    graph: dict[int, set[int]] = {i: set() for i in range(len(plan.rooms))}
    if len(plan.doors) == 0:
        return graph
    try:
        xmin, ymin, xmax, ymax = plan.bounds()
        scale = max(xmax - xmin, ymax - ymin, 1.0)
    except Exception:
        scale = 1.0
    tol = 1e-6 * scale
    edges = []
    for i, room in enumerate(plan.rooms):
        if room.polygon is None or len(room.polygon) < 2:
            continue
        p = np.asarray(room.polygon, dtype=np.float64)
        q = np.roll(p, -1, axis=0)
        d = q - p
        length2 = np.einsum("ij,ij->i", d, d)
        keep = length2 > 0
        edges.append((i, p[keep], d[keep], length2[keep]))
    for door in np.asarray(plan.doors, dtype=np.float64):
        a, b = door[0], door[1]
        touching = []
        for i, p, d, length2 in edges:
            length = np.sqrt(length2)
            on = np.ones(len(p), dtype=bool)
            for pt in (a, b):
                r = pt - p
                cross = np.abs(d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]) / length
                t = np.einsum("ij,ij->i", r, d) / length
                on &= (cross <= tol) & (t >= -tol) & (t <= length + tol)
            if on.any():
                touching.append(i)
        if len(touching) == 1:
            graph[touching[0]].add(-1)
            graph.setdefault(-1, set()).add(touching[0])
        else:
            for i in touching:
                for j in touching:
                    if i != j:
                        graph[i].add(j)
    return graph
