"""Building blocks of a procedural layout, all on the 1 cm integer lattice.

:class:`Draw` (block-buffered uniform draws), :func:`fit_lengths` (lengths within ranges
summing to a total), :class:`Layout` (rooms as ``(x0, y0, x1, y1)`` cm rectangles plus the
door tree), interval helpers, the room size-cap check and :func:`union_outline` (the
boundary of the rooms' union). Any of them raises :class:`Retry` when the attempt's
geometry does not work out.
"""

from __future__ import annotations

import numpy as np

from spcomapgan.plans.procedural.config import AREA_CAP, BATH_LONG


class Retry(Exception):
    """This attempt's geometry does not work out; draw new parameters."""


class Draw:
    """Uniform draws from ``rng`` in blocks (scalar Generator calls are slow)."""

    __slots__ = ("_rng", "_buf", "_i")

    def __init__(self, rng: np.random.Generator):
        self._rng = rng
        self._buf: list[float] = []
        self._i = 0

    def u(self) -> float:
        i = self._i
        if i >= len(self._buf):
            self._buf = self._rng.random(48).tolist()
            i = 0
        self._i = i + 1
        return self._buf[i]

    def cm(self, lo: int, hi: int, step: int = 5) -> int:
        """A length in ``[lo, hi]`` on a ``step`` cm lattice above ``lo``."""
        if hi <= lo:
            return int(lo)
        n = (hi - lo) // step
        return int(lo + step * min(n, int(self.u() * (n + 1))))

    def chance(self, p: float) -> bool:
        return self.u() < p

    def index(self, n: int) -> int:
        return min(n - 1, int(self.u() * n))

    def pick(self, items: list, weights: list[float]):
        total = sum(weights)
        r = self.u() * total
        for item, w in zip(items, weights):
            r -= w
            if r < 0:
                return item
        return items[-1]

    def shuffle(self, items: list) -> list:
        for i in range(len(items) - 1, 0, -1):
            j = self.index(i + 1)
            items[i], items[j] = items[j], items[i]
        return items


def fit_lengths(specs: list[tuple[int, int, int]], target: int) -> list[int]:
    """Lengths within each ``(min, natural, max)`` summing to ``target``."""
    lo = sum(s[0] for s in specs)
    hi = sum(s[2] for s in specs)
    if not lo <= target <= hi:
        raise Retry
    nat = [s[1] for s in specs]
    d = target - sum(nat)
    if d == 0:
        return nat
    room = [(s[2] - s[1]) if d > 0 else (s[1] - s[0]) for s in specs]
    total = sum(room)
    step = 1 if d > 0 else -1
    out = [n + step * (abs(d) * r // total) for n, r in zip(nat, room)]
    rest = target - sum(out)
    i = 0
    while rest != 0:
        s = specs[i % len(specs)]
        v = out[i % len(specs)]
        if s[0] <= v + step <= s[2]:
            out[i % len(specs)] = v + step
            rest -= step
        i += 1
    return out


class Layout:
    """Rooms as integer-cm rectangles ``(x0, y0, x1, y1)`` plus the door tree."""

    __slots__ = ("rects", "roles", "links", "exit")

    def __init__(self):
        self.rects: list[tuple[int, int, int, int]] = []
        self.roles: list[str] = []
        self.links: list[tuple[int, int, str]] = []
        self.exit: tuple[int, int, int, int] | None = None  # (orient, c, s0, s1)

    def add(self, role: str, x0: int, y0: int, x1: int, y1: int) -> int:
        if x1 <= x0 or y1 <= y0:
            raise Retry
        self.rects.append((x0, y0, x1, y1))
        self.roles.append(role)
        return len(self.rects) - 1

    def link(self, parent: int, child: int, kind: str = "door") -> None:
        self.links.append((parent, child, kind))

    def shared(self, a: int, b: int) -> tuple[int, int, int, int] | None:
        """The wall two rooms share: ``(orient, c, s0, s1)``; orient 0 is the
        horizontal line ``y = c``, 1 the vertical line ``x = c``."""
        ax0, ay0, ax1, ay1 = self.rects[a]
        bx0, by0, bx1, by1 = self.rects[b]
        if ax1 == bx0 or ax0 == bx1:
            s0, s1 = max(ay0, by0), min(ay1, by1)
            if s1 > s0:
                return (1, ax1 if ax1 == bx0 else ax0, s0, s1)
        if ay1 == by0 or ay0 == by1:
            s0, s1 = max(ax0, bx0), min(ax1, bx1)
            if s1 > s0:
                return (0, ay1 if ay1 == by0 else ay0, s0, s1)
        return None

    def shared_len(self, a: int, b: int) -> int:
        s = self.shared(a, b)
        return 0 if s is None else s[3] - s[2]

    def hub(self, child: int, candidates: list[int], ld: int) -> int:
        """The first candidate that shares a wall long enough for a door."""
        for c in candidates:
            if self.shared_len(child, c) >= ld:
                return c
        raise Retry


def overlap(a0: int, a1: int, b0: int, b1: int) -> int:
    """Length (cm) shared by the intervals ``[a0, a1]`` and ``[b0, b1]``, 0 when they are apart."""
    return max(0, min(a1, b1) - max(a0, b0))


def check_caps(lay: Layout) -> None:
    """Safety net behind the zoning rules: no room over its size cap."""
    for role, (x0, y0, x1, y1) in zip(lay.roles, lay.rects):
        cap = AREA_CAP.get(role)
        if cap is not None and (x1 - x0) * (y1 - y0) > cap:
            raise Retry
        if role == "bathroom" and max(x1 - x0, y1 - y0) > BATH_LONG:
            raise Retry


def merge_intervals(intervals: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """The union of ``intervals`` (sorted in place) as sorted disjoint maximal intervals."""
    intervals.sort()
    out = [list(intervals[0])]
    for a, b in intervals[1:]:
        if a <= out[-1][1]:
            if b > out[-1][1]:
                out[-1][1] = b
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def _covered(ivs: list[tuple[int, int]], p: int, q: int) -> bool:
    """Whether one of the intervals ``ivs`` contains ``[p, q]``."""
    for a, b in ivs:
        if a <= p and q <= b:
            return True
    return False


def union_outline(rects: list[tuple[int, int, int, int]]) -> list[tuple[int, int]]:
    """Boundary of the union of non-overlapping rectangles, counter-clockwise
    (x right, y up), collinear vertices removed."""
    hor: dict[int, tuple[list, list]] = {}
    ver: dict[int, tuple[list, list]] = {}
    for x0, y0, x1, y1 in rects:
        hor.setdefault(y0, ([], []))[0].append((x0, x1))  # room above the line
        hor.setdefault(y1, ([], []))[1].append((x0, x1))  # room below
        ver.setdefault(x0, ([], []))[0].append((y0, y1))  # room right of the line
        ver.setdefault(x1, ([], []))[1].append((y0, y1))  # room left
    nxt: dict[tuple[int, int], tuple[int, int]] = {}

    def add(a, b):
        if a in nxt:
            raise Retry  # two loops touch in a point
        nxt[a] = b

    for lines, horizontal in ((hor, True), (ver, False)):
        for c, (pos, neg) in lines.items():
            pts = sorted({v for iv in pos + neg for v in iv})
            for p, q in zip(pts, pts[1:]):
                up, dn = _covered(pos, p, q), _covered(neg, p, q)
                if up == dn:
                    continue
                if horizontal:
                    add(*(((p, c), (q, c)) if up else ((q, c), (p, c))))
                else:
                    add(*(((c, q), (c, p)) if up else ((c, p), (c, q))))
    start = min(nxt)
    loop = [start]
    cur = nxt[start]
    while cur != start:
        loop.append(cur)
        cur = nxt[cur]
        if len(loop) > len(nxt):
            raise Retry
    if len(loop) != len(nxt):
        raise Retry  # a hole or a second component
    out = []
    n = len(loop)
    for i, v in enumerate(loop):
        a, b = loop[i - 1], loop[(i + 1) % n]
        if (v[0] - a[0]) * (b[1] - v[1]) - (v[1] - a[1]) * (b[0] - v[0]) != 0:
            out.append(v)
    return out
