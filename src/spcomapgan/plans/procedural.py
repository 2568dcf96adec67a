"""Procedural apartments: the project's embedded default data set (metres, no download).

Every plan is a tiling of axis-aligned rectangular rooms laid out by a few zoning
rules that real (mostly Japanese) apartments follow, so that a GAN can learn room
arrangements from them. A plan is built in a canonical frame (entrance in the front
wall, living zone at the back) on a 1 cm integer lattice, so that shared walls match
exactly; the finished plan is turned by a random one of the eight rotations and
reflections of the square and shifted so that its bounding box starts at ``(0, 0)``.
Coordinates are wall centre lines; ``wall_thickness`` is passed on to the rasteriser
and keeps doors clear of wall corners.

Room program
    The room count ``n`` is drawn uniformly from ``[min_rooms, max_rooms]`` and the
    plan has exactly ``n`` rooms (entrance, corridor and balcony count as rooms).
    Every plan has one ``entrance`` and at least one ``living_room`` or ``bedroom``.

    * *Studio* (1R/1K/1DK; every ``n <= 7`` and half of ``n = 8``): entrance and one
      main room (a bedroom, or a living room in 40 % of plans; a bedroom when
      ``n = 8``), a bathroom when ``n >= 3``, a kitchen when ``n >= 4``, and ``n - 4``
      of {balcony, toilet, washroom, closet (only with a bedroom)}.
    * *Corridor* (1LDK-4LDK; every ``n >= 9`` and half of ``n = 8``): entrance,
      corridor, living room, kitchen, bathroom, washroom, toilet and a bedroom, then
      ``n - 8`` more drawn one at a time from {balcony (weight 3, at most one),
      bedroom (1.6, at most 4), closet (1.3, at most one per bedroom)}.

Zoning (canonical frame; lengths in metres)
    * Corridor plans: a spine of entrance (1.2-1.7 deep) and corridor (1.1-1.5 wide)
      runs from the front wall to the living zone. On one or both sides of it lie
      stacks 2.7-3.6 deep, cut across into units that each meet the spine: a bedroom
      (2.6-4.5 along the spine) with an optional closet strip (0.7-0.95) between it
      and the next unit; the wet cluster, at most 2.9 along the spine (next to the
      spine an inner column 1.3-1.9 wide of toilet (0.98-1.15 x column width) and
      washroom (1.5-1.9), the bathroom (1.3-2.0 wide, at most 5 m^2) behind both);
      and possibly the kitchen (2.0-3.6) as the stack's last unit, facing the
      living room. The living zone (3.3-4.3 deep) spans the back: the living room
      (3.3-8.0 wide), then the kitchen (2.2-3.0 wide) if it is not in a stack, and
      possibly a bedroom (2.6-3.6 wide, its closet strip in front) on the living
      room's other side. Where the kitchen goes and whether the zone has a bedroom
      are drawn among the choices that keep the living room within its widths and
      give two-sided plans 2 or at least 4 stack units, or 3 where one bedroom with
      a closet faces the wet cluster (the kitchen then ends the wet cluster's stack:
      the short wet cluster alone cannot match the bedroom and its closet); units
      are then split between the stacks (most balanced splits) and stretched within
      their ranges so both stacks end flush, the bedrooms, closets and kitchen
      taking the slack. One-sided plans (corridor along an outer wall) occur only
      with one bedroom.
    * Studio plans: a front band of a service column (1.6-2.1 wide, at most 1.9
      with a toilet: toilet, washroom and bathroom slices in a row, the washroom
      next to the bathroom, an optional closet slice at the back), a hall column
      (1.2-1.6 wide: the entrance, then a hall kitchen) and optionally a
      side-kitchen column (1.6-2.0 wide); or instead a dining-kitchen band (2.0-2.7
      deep) across the width behind the front band; then the main room band
      (3.0-4.2 deep) with an optional closet column (0.75-0.95). The band is as
      deep as the service column's rooms want (the bathroom 1.6-2.0, the washroom
      1.5-1.9, each slice within its room's size cap); the entrance and the hall or
      side kitchen take up the difference. An entrance alone in the hall column
      is at most 2.8 deep, so a longer service column gets a hall kitchen beside it;
      the entrance | hall kitchen boundary is put where every service room keeps a
      door to one of them.
    * A balcony (1.0-1.6 deep) runs along the whole back edge of the living zone or
      main band, outside it; the outline includes it.

Outlines (drawn by ``outline_weights``; ``outline_kind`` classifies an outline)
    * rect: all zones flush.
    * L: one stack starts 1.5-3.0 behind the front wall, the living zone reaches
      1.2-3.0 past one side, or it stops short of one stack (back corner notch);
      studios: the main band is 0.9-2.0 wider on one side.
    * T: the living zone reaches 1.2-2.2 past both sides, or is narrower than the
      stacks by at least 1.2 on both sides; studios: the main band is wider on both
      sides.
    * U: a recessed entrance (0.8-1.4 deep notch in the front wall between the two
      stacks, each starting with a bedroom, so only with two or more stack
      bedrooms; or between a studio's service and side-kitchen columns, deep enough
      for the entrance to reach the end of the service column), or a 1.2-2.4 gap
      between two units of a stack (a side notch that bares the corridor wall).
      Where one bedroom faces the wet cluster, an L or U gap goes beside the wet
      cluster, at most as long as the bedroom can outgrow it (or, with the kitchen
      behind the wet cluster, beside the bedroom).
    * A kind the program cannot realise (U for studios without a kitchen) or whose
      geometry fails ten times is replaced by another (by weight) or by rect.

Room sizes
    Wet rooms, entrance and closets stay near real sizes (a unit bath is about
    1.6 x 2.0, a toilet 0.8-1.0 x 1.2-1.8, a washroom 1.6-2.0 square, a genkan
    1-4 m^2) in every layout: bathroom at most 5 m^2 and 2.9 long, toilet 2.5 m^2
    and 1.9 long, washroom 4.5 m^2, entrance 4 m^2, closet 3.6 m^2. The zoning
    rules keep to these caps; a layout that would break one is drawn again.

Doors (a spanning tree rooted outside: ``n`` doors, every room reachable)
    * The entrance has the one door in the outer wall, in its front edge.
    * Corridor plans: entrance-corridor (an opening in 60 % of plans); each stack
      bedroom, washroom and toilet off the corridor, or off the entrance where that
      is the part of the spine it meets; bathroom off the washroom; closet off its
      bedroom; corridor end to the living room or kitchen (whichever it meets, the
      living room in 70 % when both); living room-kitchen (an opening in 70 %);
      zone bedroom off the living room (off the corridor when it meets it);
      balcony off the living room (or in 30 % off a zone bedroom).
    * Studios: entrance-kitchen (hall, side or dining kitchen; an opening in 50 %);
      toilet and washroom off the hall column, bathroom off the washroom (or the
      hall column); main room off the hall/dining kitchen, else off the entrance;
      closet and balcony off the main room.
    * A door is a segment of ``door_width`` on the wall shared by exactly the two
      rooms it joins (the outer wall for the entrance), at least
      ``max(5 cm, wall_thickness / 2 + 2 cm)`` from both ends of that shared wall;
      an opening (open plan) is a wider segment, up to the whole clear wall.

Output
    Rooms are rectangles (``Room.polygon``, four vertices) that tile the outline
    without overlaps or gaps. ``walls`` holds every room boundary once as maximal
    collinear runs (outer boundary included); ``outline`` is the boundary of the
    rooms' union (balcony included), counter-clockwise with ``x`` right and ``y``
    up; ``outline_is_wall`` is ``False`` and ``metres_per_unit`` 1. With the default
    config plans cover 13-130 m^2 (median 41; studios 13-49, corridor plans 40-130)
    and span at most 17 m.

Plan ``i`` of a split is drawn from
``np.random.default_rng(np.random.SeedSequence([seed, SPLIT_CODES[split], i]))``, so
plans do not depend on how many are generated or on each other. Any change to this
module changes the data set (the ``plans`` stage depends on this file).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from typing import Any, NamedTuple

import numpy as np

from spcomapgan.plans.model import Plan, Room

SPLIT_CODES = {"train": 0, "val": 1, "test": 2}

ROLES = ("living_room", "kitchen", "bedroom", "bathroom", "toilet", "washroom",
         "closet", "balcony", "corridor", "entrance")
OUTLINE_KINDS = ("rect", "L", "T", "U")
DEFAULT_GENERATOR: dict[str, Any] = {
    "min_rooms": 3,
    "max_rooms": 12,
    "outline_weights": {"rect": 0.4, "L": 0.25, "T": 0.15, "U": 0.2},
    "wall_thickness": 0.12,
    "door_width": 0.8,
}
#: smallest and largest room counts the room programs can realise
MIN_ROOMS_SUPPORTED = 2
MAX_ROOMS_SUPPORTED = 16

# minimum widths (cm) in the living zone
_LIVING_MIN = 330
_LIVING_MAX = 800
_KITCHEN_MIN = 220
_ZONE_BED_MIN = 260
_ATTEMPTS = 16
_FALLBACK_AFTER = 10

# size caps (cm^2) of the rooms that real plans keep small: a unit bath is about
# 1.6 x 2.0 m, a toilet 0.8-1.0 x 1.2-1.8, a washroom 1.6-2.0 square, a genkan 1-4 m^2
_AREA_CAP = {"bathroom": 50000, "toilet": 25000, "washroom": 45000, "entrance": 40000,
             "closet": 36000}
_BATH_LONG = 290      # longest bathroom side
_WET_LEN = 290        # corridor wet unit (toilet + washroom, bathroom behind) along the spine
_TOILET_LONG = 190    # longest toilet side (the width of the column it is cut from)
_ENT_DEPTH = 280      # deepest studio entrance


class _Params(NamedTuple):
    min_rooms: int
    max_rooms: int
    kinds: tuple[str, ...]
    cum_weights: tuple[float, ...]
    wall: float
    door: int      # door width, cm
    clear: int     # distance of a door from either end of its wall, cm
    ld: int        # shortest shared wall that holds a door, cm
    toilet: int    # smallest toilet width, cm


class _Retry(Exception):
    """This attempt's geometry does not work out; draw new parameters."""


# ---------------------------------------------------------------- config ----

def _number(cfg: Mapping, key: str) -> float:
    value = cfg.get(key, DEFAULT_GENERATOR[key])
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"generator.{key} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"generator.{key} must be finite, got {value!r}")
    return value


def _integer(cfg: Mapping, key: str) -> int:
    value = cfg.get(key, DEFAULT_GENERATOR[key])
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ValueError(f"generator.{key} must be an integer, got {value!r}")
    return int(value)


def resolve_generator_config(generator_cfg: Mapping | None) -> _Params:
    """Check ``generator_cfg`` (missing keys take :data:`DEFAULT_GENERATOR`) and
    return the resolved parameters; raise ``ValueError`` naming the bad key."""
    cfg = {} if generator_cfg is None else generator_cfg
    if not isinstance(cfg, Mapping):
        raise ValueError(f"generator config must be a mapping, got {type(cfg).__name__}")
    unknown = sorted(set(map(str, cfg)) - set(DEFAULT_GENERATOR))
    if unknown:
        raise ValueError(f"unknown generator key(s) {unknown}; known: {sorted(DEFAULT_GENERATOR)}")
    lo, hi = _integer(cfg, "min_rooms"), _integer(cfg, "max_rooms")
    if lo < MIN_ROOMS_SUPPORTED:
        raise ValueError(f"generator.min_rooms must be >= {MIN_ROOMS_SUPPORTED} "
                         f"(entrance and a main room), got {lo}")
    if hi > MAX_ROOMS_SUPPORTED:
        raise ValueError(f"generator.max_rooms must be <= {MAX_ROOMS_SUPPORTED}, got {hi}")
    if lo > hi:
        raise ValueError(f"generator.min_rooms ({lo}) > generator.max_rooms ({hi})")
    weights = cfg.get("outline_weights", DEFAULT_GENERATOR["outline_weights"])
    if not isinstance(weights, Mapping) or not weights:
        raise ValueError(f"generator.outline_weights must be a non-empty mapping of "
                         f"{list(OUTLINE_KINDS)} to weights, got {weights!r}")
    kinds, cum, total = [], [], 0.0
    for kind, w in weights.items():
        if kind not in OUTLINE_KINDS:
            raise ValueError(f"generator.outline_weights: unknown outline '{kind}', "
                             f"expected one of {list(OUTLINE_KINDS)}")
        if isinstance(w, bool) or not isinstance(w, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(w)) or float(w) < 0:
            raise ValueError(f"generator.outline_weights.{kind} must be a finite number >= 0, got {w!r}")
        if float(w) > 0:
            total += float(w)
            kinds.append(str(kind))
            cum.append(total)
    if total <= 0:
        raise ValueError("generator.outline_weights: at least one weight must be > 0")
    wall = _number(cfg, "wall_thickness")
    if not 0 < wall <= 0.25:
        raise ValueError(f"generator.wall_thickness must be in (0, 0.25] metres, got {wall}")
    door = _number(cfg, "door_width")
    if not 0.4 <= door <= 1.0:
        raise ValueError(f"generator.door_width must be in [0.4, 1.0] metres, got {door}")
    door_cm = int(round(door * 100))
    clear = max(5, int(math.ceil(wall * 50)) + 2)
    ld = door_cm + 2 * clear
    return _Params(lo, hi, tuple(kinds), tuple(c / total for c in cum), wall,
                   door_cm, clear, ld, max(98, ld + 2))


def _check_category_map(category_map: Mapping[str, str]) -> dict[str, str]:
    if not isinstance(category_map, Mapping):
        raise ValueError(f"category_map must be a mapping role -> category, got {type(category_map).__name__}")
    missing = [r for r in ROLES if r not in category_map]
    if missing:
        raise ValueError(f"category_map lacks role(s) {missing}; it must map all of {list(ROLES)}")
    unknown = sorted(set(map(str, category_map)) - set(ROLES))
    if unknown:
        raise ValueError(f"category_map: unknown role(s) {unknown}; roles are {list(ROLES)}")
    out = {}
    for role in ROLES:
        name = category_map[role]
        if not isinstance(name, str) or not name:
            raise ValueError(f"category_map.{role} must be a non-empty string, got {name!r}")
        out[role] = name
    return out


# ---------------------------------------------------------------- random ----

class _Draw:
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


def _fit(specs: list[tuple[int, int, int]], target: int) -> list[int]:
    """Lengths within each ``(min, natural, max)`` summing to ``target``."""
    lo = sum(s[0] for s in specs)
    hi = sum(s[2] for s in specs)
    if not lo <= target <= hi:
        raise _Retry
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


# ---------------------------------------------------------------- layout ----

class _Layout:
    """Rooms as integer-cm rectangles ``(x0, y0, x1, y1)`` plus the door tree."""

    __slots__ = ("rects", "roles", "links", "exit")

    def __init__(self):
        self.rects: list[tuple[int, int, int, int]] = []
        self.roles: list[str] = []
        self.links: list[tuple[int, int, str]] = []
        self.exit: tuple[int, int, int, int] | None = None  # (orient, c, s0, s1)

    def add(self, role: str, x0: int, y0: int, x1: int, y1: int) -> int:
        if x1 <= x0 or y1 <= y0:
            raise _Retry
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
        raise _Retry


def _overlap(a0: int, a1: int, b0: int, b1: int) -> int:
    return max(0, min(a1, b1) - max(a0, b0))


def _band_columns(bx0: int, cols: dict[str, int], spine: tuple[int, int],
                  kit_range: tuple[int, int] | None, ld: int) -> list[dict]:
    """Left-to-right orders of the living zone's columns (L living, K kitchen, B
    bedroom) in which the corridor end meets L or K and a stack kitchen meets L."""
    if "K" in cols and "B" in cols:
        orders = [("K", "L", "B"), ("B", "L", "K")]
    elif "K" in cols:
        orders = [("K", "L"), ("L", "K")]
    elif "B" in cols:
        orders = [("L", "B"), ("B", "L")]
    else:
        orders = [("L",)]
    valid = []
    for order in orders:
        pos, x = {}, bx0
        for c in order:
            pos[c] = (x, x + cols[c])
            x += cols[c]
        if max(_overlap(*pos["L"], *spine), _overlap(*pos["K"], *spine) if "K" in pos else 0) < ld:
            continue
        if kit_range is not None and _overlap(*pos["L"], *kit_range) < ld:
            continue
        valid.append(pos)
    return valid


def _corridor_plan(D: _Draw, prog: dict, variant: str, P: _Params) -> _Layout:
    """Entrance + corridor spine, stacks of units beside it, living zone behind."""
    ld = P.ld
    beds, closets, balcony = prog["beds"], prog["closets"], prog["balcony"]
    cw = D.cm(max(110, ld + 15), max(150, ld + 55))
    de = D.cm(120, 170)
    swl, swr = D.cm(270, 360), D.cm(270, 360)
    if variant == "U1" and beds == 1:
        variant = "U2"  # the short wet unit cannot reach past a recess: a bedroom goes first
    one_sided = variant in ("rect", "L2", "T1") and beds == 1 and D.chance(0.35)
    if one_sided:
        swr = 0
    cx = swl
    width = swl + cw + swr
    nstack = 1 if one_sided else 2
    stack_x = [(0, cx), (cx + cw, width)]

    # living zone extent; for the narrowed variants the kitchen's place comes first
    kb_fixed = None
    kit_stack = D.index(nstack)
    has_closet = set(D.shuffle(list(range(beds)))[:closets])  # bed 0 is the zone bedroom

    def lone_wet(bb: bool) -> bool:
        """Whether one stack bedroom (the last bed) and the wet unit alone can end
        flush: the wet unit is too short for a bedroom with its closet strip, which
        gets the kitchen behind the wet unit instead."""
        return beds - 1 not in has_closet

    if variant in ("L3", "T2"):
        if beds <= 2:  # keep the number of stack units away from 3
            kb_fixed = beds == 1 and lone_wet(False)
        else:
            kb_fixed = not D.chance(0.8 if variant == "T2" else 0.5)
        if variant == "L3":
            kit_stack = 0
    need = _LIVING_MIN + (_KITCHEN_MIN if kb_fixed else 0)
    bx0, bx1 = 0, width
    if variant == "L2":
        bx1 = width + D.cm(120, max(120, min(300, 1150 - width)))
    elif variant == "L3":
        amax = min(swr, width - need)
        if amax < 120:
            raise _Retry
        bx1 = width - D.cm(120, amax)
    elif variant == "T1":
        wing = max(120, min(220, (1150 - width) // 2))
        bx0, bx1 = -D.cm(120, wing), width + D.cm(120, wing)
    elif variant == "T2":
        budget = width - need
        kit0 = kit_stack == 0 and not kb_fixed
        amax = min(swl - (ld + 10 if kit0 else 0), budget - 120)
        if amax < 120:
            raise _Retry
        a = D.cm(120, amax)
        bmax = min(swr - (ld + 10 if not kit0 and not kb_fixed else 0), budget - a)
        if bmax < 120:
            raise _Retry
        bx0, bx1 = a, width - D.cm(120, bmax)
    bw = bx1 - bx0

    # kitchen in the zone (kb) or in a stack, bedroom in the zone (bb): the living
    # room must stay 3.3-8.0 m wide, and two stacks need 2 or >= 4 units to balance
    combos, weights = [], []
    for kb in ((kb_fixed,) if kb_fixed is not None else (True, False)):
        for bb in ((False, True) if beds >= 2 else (False,)):
            units_n = beds - bb + 1 + (not kb)
            if nstack == 2 and beds - bb == 1:
                # one bedroom across the corridor from the wet unit (see lone_wet);
                # a recessed entrance wants a bedroom at the front of both stacks
                if variant == "U1" or lone_wet(bb) == (units_n == 3):
                    continue
            elif nstack == 2 and units_n == 3:
                continue
            lw_lo = bw - kb * 300 - bb * 360
            lw_hi = bw - kb * _KITCHEN_MIN - bb * _ZONE_BED_MIN
            if lw_hi < _LIVING_MIN or lw_lo > _LIVING_MAX:
                continue
            combos.append((kb, bb))
            weights.append((0.65 if kb else 0.35) * (0.35 if bb else 0.65))
    if not combos:
        raise _Retry
    kb, band_bed = D.pick(combos, weights)
    kw = bbw = 0
    if kb:
        kw = D.cm(max(_KITCHEN_MIN, bw - band_bed * 360 - _LIVING_MAX),
                  min(300, bw - band_bed * _ZONE_BED_MIN - _LIVING_MIN))
    if band_bed:
        bbw = D.cm(max(_ZONE_BED_MIN, bw - kw - _LIVING_MAX), min(360, bw - kw - _LIVING_MIN))
    kit_range = None if kb else stack_x[kit_stack]
    cols = {"L": bw - kw - bbw}
    if kw:
        cols["K"] = kw
    if bbw:
        cols["B"] = bbw
    valid = _band_columns(bx0, cols, (cx, cx + cw), kit_range, ld)
    if not valid:
        raise _Retry
    pos = valid[D.index(len(valid))]

    units: list[dict] = []
    for b in range(1 if band_bed else 0, beds):
        cl = D.cm(70, 95) if b in has_closet else 0
        units.append({"t": "bed", "spec": (cl + 260, cl + D.cm(270, 360), cl + 450),
                      "cl": cl, "cl_first": D.chance(0.5)})
    # the bathroom runs the wet unit's whole length, which is kept short (it would
    # otherwise take the slack of the stack); bedrooms, closets and the kitchen take it
    t = D.cm(P.toilet, max(P.toilet, 115))
    wmin = max(150, ld + 5)
    if t + wmin > _WET_LEN:
        raise _Retry
    units.append({"t": "wet", "spec": (t + wmin, min(_WET_LEN, t + max(wmin, D.cm(155, 190))), _WET_LEN),
                  "toilet": t, "t_first": D.chance(0.5)})
    kit = {"t": "kit", "spec": (200, D.cm(220, 300), 360)} if kit_range else None

    gaps = [0] * nstack
    notch = None
    # with one bedroom and the wet unit, the gap goes beside the kitchen's stack, or
    # (kitchen in the zone) it is short enough to follow the wet unit
    lone = nstack == 2 and len(units) == 2
    gmax = units[0]["spec"][2] - units[1]["spec"][0] if lone and kit is None else 300
    if variant == "L1":
        notch = (1 - kit_stack) if lone and kit is not None else D.index(2)
        gaps[notch] = D.cm(150, max(150, min(300, gmax)))
    elif variant == "U2":
        notch = (1 - kit_stack) if kit is not None else D.index(2)
        gaps[notch] = D.cm(120, max(120, min(240, gmax)))
    e0 = D.cm(80, 130) if variant == "U1" else 0
    ymin = e0 + de + 100
    wet = units[-1]

    # every split of the units between the stacks whose lengths can be matched;
    # pick among the most balanced ones
    options = []
    for mask in range(1 << len(units)) if nstack == 2 else (0,):
        st: list[list[dict]] = [[] for _ in range(nstack)]
        for j, u in enumerate(units):
            st[(mask >> j) & 1].append(u)
        if kit is not None:
            st[kit_stack].append(kit)
        if not all(st):
            continue
        if notch is not None and variant == "U2" and not any(u["t"] != "kit" for u in st[notch]):
            continue
        if e0 and any(wet in x and all(u["t"] != "bed" for u in x) for x in st):
            continue  # beside a recessed entrance a bedroom comes first
        sp = [[u["spec"] for u in x] for x in st]
        lo = max([ymin] + [sum(v[0] for v in x) + g for x, g in zip(sp, gaps)])
        hi = min(sum(v[2] for v in x) + g for x, g in zip(sp, gaps))
        if lo > hi:
            continue
        nat = [sum(v[1] for v in x) + g for x, g in zip(sp, gaps)]
        options.append((max(nat) - min(nat), st, lo, hi, max(nat)))
    if not options:
        raise _Retry
    best = min(o[0] for o in options)
    options = [o for o in options if o[0] <= best + 150]
    _, stacks, lo, hi, nat = options[D.index(len(options))]
    y_end = min(max(lo, nat), hi)
    gap_at: list[int | None] = [None] * nstack
    for s in range(nstack):
        rest = D.shuffle([u for u in stacks[s] if u["t"] != "kit"])
        if e0:
            rest.sort(key=lambda u: u["t"] != "bed")
        stacks[s] = rest + [u for u in stacks[s] if u["t"] == "kit"]
    if variant == "L1":
        gap_at[notch] = 0
    elif variant == "U2":
        st = stacks[notch]
        last = len(st) if st[-1]["t"] != "kit" else len(st) - 1
        gap_at[notch] = 1 + D.index(last)

    lay = _Layout()
    ent = lay.add("entrance", cx, e0, cx + cw, e0 + de)
    cor = lay.add("corridor", cx, e0 + de, cx + cw, y_end)
    lay.exit = (0, e0, cx, cx + cw)
    lay.link(ent, cor, "open" if D.chance(0.6) else "door")
    spine = [cor, ent]
    kitchen = None
    for s, st in enumerate(stacks):
        depths = _fit([u["spec"] for u in st], y_end - gaps[s])
        if s == 0:
            x_in, sw, sign = cx, swl, -1
        else:
            x_in, sw, sign = cx + cw, swr, 1

        def xs(a: int, b: int) -> tuple[int, int]:
            """x-range of the part ``a..b`` cm away from the spine."""
            p, q = x_in + sign * a, x_in + sign * b
            return (p, q) if p < q else (q, p)

        y = 0
        for i, (u, d) in enumerate(zip(st, depths)):
            if gap_at[s] == i:
                y += gaps[s]
            x0, x1 = xs(0, sw)
            if u["t"] == "bed":
                cl = u["cl"]
                if cl:
                    if u["cl_first"]:
                        clo = lay.add("closet", x0, y, x1, y + cl)
                        bed = lay.add("bedroom", x0, y + cl, x1, y + d)
                    else:
                        bed = lay.add("bedroom", x0, y, x1, y + d - cl)
                        clo = lay.add("closet", x0, y + d - cl, x1, y + d)
                else:
                    bed = lay.add("bedroom", x0, y, x1, y + d)
                lay.link(lay.hub(bed, spine, ld), bed)
                if cl:
                    lay.link(bed, clo)
            elif u["t"] == "wet":
                # inner column (toilet, washroom) and bathroom widths within their caps
                t = u["toilet"]
                wi_lo = max(130, sw - min(200, _AREA_CAP["bathroom"] // d))
                wi_hi = min(_TOILET_LONG, sw - 130, _AREA_CAP["toilet"] // t,
                            _AREA_CAP["washroom"] // (d - t))
                if wi_lo > wi_hi:
                    raise _Retry
                wi = min(max(D.cm(130, 190), wi_lo), wi_hi)
                i0, i1 = xs(0, wi)
                o0, o1 = xs(wi, sw)
                if u["t_first"]:
                    toi = lay.add("toilet", i0, y, i1, y + t)
                    wash = lay.add("washroom", i0, y + t, i1, y + d)
                else:
                    wash = lay.add("washroom", i0, y, i1, y + d - t)
                    toi = lay.add("toilet", i0, y + d - t, i1, y + d)
                bath = lay.add("bathroom", o0, y, o1, y + d)
                lay.link(lay.hub(wash, spine, ld), wash)
                lay.link(lay.hub(toi, spine, ld), toi)
                lay.link(wash, bath)
            else:
                kitchen = lay.add("kitchen", x0, y, x1, y + d)
            y += d
        if gap_at[s] == len(st):
            y += gaps[s]
        if y != y_end:
            raise _Retry

    # living zone
    yb0, yb1 = y_end, y_end + D.cm(330, 430)
    liv = lay.add("living_room", pos["L"][0], yb0, pos["L"][1], yb1)
    if "K" in pos:
        kitchen = lay.add("kitchen", pos["K"][0], yb0, pos["K"][1], yb1)
    ends = [r for r in (liv, kitchen) if lay.shared_len(cor, r) >= ld]
    if not ends:
        raise _Retry
    lay.link(cor, liv if liv in ends and (len(ends) == 1 or D.chance(0.7)) else ends[-1])
    pair = (kitchen, liv) if lay.links[-1][1] == kitchen else (liv, kitchen)
    lay.link(pair[0], pair[1], "open" if D.chance(0.7) else "door")
    zone_bed = None
    if band_bed:
        x0, x1 = pos["B"]
        if 0 in has_closet:
            cl = D.cm(70, 95)
            clo = lay.add("closet", x0, yb0, x1, yb0 + cl)
            zone_bed = lay.add("bedroom", x0, yb0 + cl, x1, yb1)
            lay.link(liv, zone_bed)
            lay.link(zone_bed, clo)
        else:
            zone_bed = lay.add("bedroom", x0, yb0, x1, yb1)
            lay.link(cor if lay.shared_len(cor, zone_bed) >= ld else liv, zone_bed)
    if balcony:
        bal = lay.add("balcony", bx0, yb1, bx1, yb1 + D.cm(100, 160))
        lay.link(zone_bed if zone_bed is not None and D.chance(0.3) else liv, bal)
    return lay


def _studio_plan(D: _Draw, prog: dict, kind: str, P: _Params) -> _Layout:
    """Front band (service column, hall column, side kitchen), optional
    dining-kitchen band, main room band, balcony."""
    ld = P.ld
    main_role = prog["main"]
    has_k = prog["kitchen"]
    if not has_k:
        kp = None
    elif kind == "U":
        kp = "side"
    else:
        kp = D.pick(["hall", "dk", "side"], [0.45, 0.35, 0.2])

    # service column slices from the front: (role, (min, nat, max)); the column is
    # wa wide, so each slice's length is capped by its room's area cap
    t = D.cm(P.toilet, max(P.toilet, 115)) if prog["toilet"] else 0
    wa = D.cm(160, min(_TOILET_LONG, _AREA_CAP["toilet"] // t) if t else 210)

    def spec(role: str, lo: int, nat: int, hi: int) -> tuple[str, tuple[int, int, int]]:
        hi = min(hi, _AREA_CAP[role] // wa)
        if hi < lo:
            raise _Retry
        return role, (lo, min(max(lo, nat), hi), hi)

    slices: list[tuple[str, tuple[int, int, int]]] = []
    wet = []
    if prog["bathroom"]:
        wet.append(spec("bathroom", 150, D.cm(160, 200), 250))
    if prog["washroom"]:
        wmin = max(140, ld + 5)
        wash = spec("washroom", wmin, D.cm(150, 190), 240)
        if kind == "U" or D.chance(0.5):
            wet = wet + [wash]  # bathroom at the front
        else:
            wet = [wash] + wet
    if t:
        toilet = ("toilet", (t, t, t))
        wet = wet + [toilet] if (kind == "U" or D.chance(0.5)) else [toilet] + wet
    slices.extend(wet)
    if not slices:
        wa = 0
    hw_lo = max(120, ld + 20)
    hw = D.cm(hw_lo, max(160, ld + 40))
    closet_mode = None
    if prog["closet"]:
        if kind in ("L", "T"):
            closet_mode = "col"
        elif slices and kind != "U" and (wa + hw < 350 or D.chance(0.5)):
            closet_mode = "slice"
        else:
            closet_mode = "col"
    if closet_mode == "slice":
        slices.append(spec("closet", 60, D.cm(75, 90), 110))
    svc_lo = sum(s[1][0] for s in slices)
    if kind == "U" and svc_lo > 140:
        # behind a recess of at most 1.4 the entrance reaches the service column's end
        hw = min(hw, _AREA_CAP["entrance"] // (svc_lo - 140))
        if hw < hw_lo:
            raise _Retry

    def ent_max() -> int:
        """Deepest entrance (alone in the hall column) within its area cap."""
        return min(_ENT_DEPTH, _AREA_CAP["entrance"] // hw)

    if kp in ("dk", "side") and kind != "U" and svc_lo > ent_max():
        kp = "hall"  # a long service column needs the hall kitchen beside it
    if kp == "hall" and sum(s[1][2] for s in slices) < 110 + 180:
        kp = "dk"

    wk = D.cm(160, 200) if kp == "side" else 0
    wf = wa + hw + wk
    if wf < 280:
        hw += 280 - wf
        wf = 280

    e0 = 0
    if kind == "U":
        # recessed entrance; the first service slice reaches past the recess far
        # enough for a door from the entrance unless it opens off the washroom
        role, (a, b, c) = slices[0]
        door = role != "bathroom" or not prog["washroom"]
        e0_hi = min(140, c - ld - 10) if door else 140
        e0_lo = max(80, svc_lo - ent_max())
        if e0_lo > e0_hi:
            raise _Retry
        e0 = D.cm(e0_lo, e0_hi)
        if door:
            a = max(a, e0 + ld + 10)
            slices[0] = (role, (a, max(a, b), c))
    em = 200 if kp == "hall" else ent_max()
    ent_spec = (110, min(D.cm(120, 160), em), em)
    hall = [ent_spec] + ([(180, D.cm(200, 280), 420)] if kp == "hall" else [])
    columns = [[s[1] for s in slices]] if slices else []
    columns.append(hall)
    offsets = [0] * len(columns)
    offsets[-1] = e0
    if kp == "side":
        kmin = max(220, e0 + ld + 10)
        columns.append([(kmin, max(kmin, D.cm(240, 320)), 450)])
        offsets.append(0)
    lo = max(sum(s[0] for s in c) + o for c, o in zip(columns, offsets))
    hi = min(sum(s[2] for s in c) + o for c, o in zip(columns, offsets))
    if lo > hi:
        raise _Retry
    # the band is as deep as the service column (the hall column if there is none)
    # wants; the entrance and the kitchen take up the difference
    df = min(max(lo, sum(s[1] for s in columns[0]) + offsets[0]), hi)

    lay = _Layout()
    depths = _fit(columns[0], df) if slices else []
    hl = _fit(hall, df - e0)
    if kp == "hall" and slices:
        # the entrance | hall kitchen boundary, near its natural place, where every
        # service room that opens off the hall column keeps a door to one of them
        spans, y = [], 0
        for (role, _), d in zip(slices, depths):
            if role in ("toilet", "washroom") or (role == "bathroom" and not prog["washroom"]):
                spans.append((y, y + d))
            y += d
        e_lo = max(hall[0][0], df - hall[1][2])
        e_hi = min(hall[0][2], df - hall[1][0])
        for e in [hl[0], *sorted(range(e_lo, e_hi + 1, 5), key=lambda e: abs(e - hl[0]))]:
            if all(max(_overlap(a, b, 0, e), _overlap(a, b, e, df)) >= ld for a, b in spans):
                hl = [e, df - e]
                break
        else:
            raise _Retry
    ent = lay.add("entrance", wa, e0, wa + hw, e0 + hl[0])
    lay.exit = (0, e0, wa, wa + hw)
    hall_rooms = [ent]
    kitchen = None
    if kp == "hall":
        kitchen = lay.add("kitchen", wa, e0 + hl[0], wa + hw, df)
        hall_rooms.append(kitchen)
        lay.link(ent, kitchen, "open" if D.chance(0.5) else "door")
    elif kp == "side":
        kitchen = lay.add("kitchen", wa + hw, 0, wf, df)
        lay.link(ent, kitchen, "open" if D.chance(0.5) else "door")
    closet = None
    if slices:
        y = 0
        rooms = {}
        for (role, _), d in zip(slices, depths):
            rooms[role] = lay.add(role, 0, y, wa, y + d)
            y += d
        if "toilet" in rooms:
            lay.link(lay.hub(rooms["toilet"], hall_rooms, ld), rooms["toilet"])
        if "washroom" in rooms:
            lay.link(lay.hub(rooms["washroom"], hall_rooms, ld), rooms["washroom"])
        if "bathroom" in rooms:
            parent = rooms.get("washroom")
            if parent is None:
                parent = lay.hub(rooms["bathroom"], hall_rooms, ld)
            lay.link(parent, rooms["bathroom"])
        closet = rooms.get("closet")
    ym = df
    if kp == "dk":
        ym = df + D.cm(200, 270)
        kitchen = lay.add("kitchen", 0, df, wf, ym)
        lay.link(ent, kitchen, "open" if D.chance(0.5) else "door")
    if kp in ("hall", "dk"):
        hub = kitchen
    else:
        hub = ent
    # main band
    mx0, mx1 = 0, wf
    ext_side = None
    if kind == "L":
        ext_side = D.index(2)
        ext = D.cm(90, max(90, min(200, 600 - wf)))
        if ext_side:
            mx1 = wf + ext
        else:
            mx0 = -ext
    elif kind == "T":
        ext = max(90, min(180, (620 - wf) // 2))
        mx0, mx1 = -D.cm(90, ext), wf + D.cm(90, ext)
        ext_side = D.index(2)
    ym1 = ym + D.cm(300, 420)
    hx0, hx1 = lay.rects[hub][0], lay.rects[hub][2]
    main_x = (mx0, mx1)
    col_x = None
    if closet_mode == "col":
        cl = D.cm(75, max(75, min(95, _AREA_CAP["closet"] // (ym1 - ym))))
        sides = [ext_side] if ext_side is not None else D.shuffle([0, 1])
        for side in sides:
            m = (mx0 + cl, mx1) if side == 0 else (mx0, mx1 - cl)
            if m[1] - m[0] >= 250 and _overlap(*m, hx0, hx1) >= ld:
                main_x = m
                col_x = (mx0, mx0 + cl) if side == 0 else (mx1 - cl, mx1)
                break
        else:
            raise _Retry
    main = lay.add(main_role, main_x[0], ym, main_x[1], ym1)
    lay.link(hub, main)
    if col_x is not None:
        closet = lay.add("closet", col_x[0], ym, col_x[1], ym1)
    if closet is not None:
        lay.link(main, closet)
    if prog["balcony"]:
        bal = lay.add("balcony", mx0, ym1, mx1, ym1 + D.cm(100, 150))
        lay.link(main, bal)
    return lay


def _program(D: _Draw, n: int) -> tuple[str, dict]:
    """Which rooms a plan of ``n`` rooms has."""
    corridor = n >= 9 or (n == 8 and D.chance(0.5))
    if corridor:
        prog = {"beds": 1, "closets": 0, "balcony": False}
        for _ in range(n - 8):
            items, weights = [], []
            if not prog["balcony"]:
                items.append("balcony"), weights.append(3.0)
            if prog["beds"] < 4:
                items.append("beds"), weights.append(1.6)
            if prog["closets"] < prog["beds"]:
                items.append("closets"), weights.append(1.3)
            k = D.pick(items, weights)
            prog[k] = True if k == "balcony" else prog[k] + 1
        return "corridor", prog
    main = "bedroom" if n == 8 or D.chance(0.6) else "living_room"
    prog = {"main": main, "bathroom": n >= 3, "kitchen": n >= 4, "toilet": False,
            "washroom": False, "closet": False, "balcony": False}
    extras = ["balcony", "toilet", "washroom"] + (["closet"] if main == "bedroom" else [])
    weights = [0.9, 0.8, 0.6, 0.7][:len(extras)]
    for _ in range(max(0, n - 4)):
        i = extras.index(D.pick(extras, weights))
        prog[extras.pop(i)] = True
        weights.pop(i)
    return "studio", prog


def _pick_kind(D: _Draw, P: _Params, exclude: str | None = None) -> str:
    kinds, cum = P.kinds, P.cum_weights
    if exclude is not None:
        pairs = [(k, c - (cum[i - 1] if i else 0.0)) for i, (k, c) in enumerate(zip(kinds, cum))
                 if k != exclude]
        if not pairs:
            return "rect"
        return D.pick([k for k, _ in pairs], [w for _, w in pairs])
    r = D.u()
    for k, c in zip(kinds, cum):
        if r < c:
            return k
    return kinds[-1]


_VARIANTS = {"rect": (["rect"], [1.0]), "L": (["L1", "L2", "L3"], [0.35, 0.35, 0.3]),
             "T": (["T1", "T2"], [0.5, 0.5]), "U": (["U1", "U2"], [0.5, 0.5])}


# ---------------------------------------------------------------- output ----

def _check_caps(lay: _Layout) -> None:
    """Safety net behind the zoning rules: no room over its size cap."""
    for role, (x0, y0, x1, y1) in zip(lay.roles, lay.rects):
        cap = _AREA_CAP.get(role)
        if cap is not None and (x1 - x0) * (y1 - y0) > cap:
            raise _Retry
        if role == "bathroom" and max(x1 - x0, y1 - y0) > _BATH_LONG:
            raise _Retry


def _place_doors(D: _Draw, lay: _Layout, P: _Params) -> list[tuple[int, int, int, int]]:
    out = []
    for parent, child, kind in [(-1, 0, "door")] + lay.links:
        line = lay.exit if parent < 0 else lay.shared(parent, child)
        if line is None:
            raise _Retry
        o, c, s0, s1 = line
        avail = s1 - s0 - 2 * P.clear
        width = P.door
        if kind == "open":
            width = max(P.door, int(avail * (0.55 + 0.45 * D.u())))
        if avail < width:
            raise _Retry
        p = s0 + P.clear + D.index(avail - width + 1)
        out.append((o, c, p, p + width))
    return out


def _merge(intervals: list[tuple[int, int]]) -> list[tuple[int, int]]:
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
    for a, b in ivs:
        if a <= p and q <= b:
            return True
    return False


def _outline(rects: list[tuple[int, int, int, int]]) -> list[tuple[int, int]]:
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
            raise _Retry  # two loops touch in a point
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
            raise _Retry
    if len(loop) != len(nxt):
        raise _Retry  # a hole or a second component
    out = []
    n = len(loop)
    for i, v in enumerate(loop):
        a, b = loop[i - 1], loop[(i + 1) % n]
        if (v[0] - a[0]) * (b[1] - v[1]) - (v[1] - a[1]) * (b[0] - v[0]) != 0:
            out.append(v)
    return out


def _finish(D: _Draw, lay: _Layout, doors: list, plan_id: str, P: _Params,
            cmap: Mapping[str, str]) -> Plan:
    turns, mirror = D.index(4), D.chance(0.5)

    def tf(x: int, y: int) -> tuple[int, int]:
        if mirror:
            x = -x
        for _ in range(turns):
            x, y = -y, x
        return x, y

    rects = []
    for x0, y0, x1, y1 in lay.rects:
        ax, ay = tf(x0, y0)
        bx, by = tf(x1, y1)
        rects.append((min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)))
    ox = min(r[0] for r in rects)
    oy = min(r[1] for r in rects)
    rects = [(x0 - ox, y0 - oy, x1 - ox, y1 - oy) for x0, y0, x1, y1 in rects]
    segs = []
    for o, c, p, q in doors:
        a = (p, c) if o == 0 else (c, p)
        b = (q, c) if o == 0 else (c, q)
        (ax, ay), (bx, by) = tf(*a), tf(*b)
        segs.append(((ax - ox, ay - oy), (bx - ox, by - oy)))

    hor: dict[int, list] = {}
    ver: dict[int, list] = {}
    for x0, y0, x1, y1 in rects:
        hor.setdefault(y0, []).append((x0, x1))
        hor.setdefault(y1, []).append((x0, x1))
        ver.setdefault(x0, []).append((y0, y1))
        ver.setdefault(x1, []).append((y0, y1))
    walls = []
    for y in sorted(hor):
        walls.extend(((a, y), (b, y)) for a, b in _merge(hor[y]))
    for x in sorted(ver):
        walls.extend(((x, a), (x, b)) for a, b in _merge(ver[x]))
    outline = _outline(rects)

    rooms = [Room(category=cmap[role],
                  polygon=np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64) / 100.0)
             for role, (x0, y0, x1, y1) in zip(lay.roles, rects)]
    return Plan(
        plan_id=plan_id,
        source="procedural",
        outline=np.array(outline, dtype=np.float64) / 100.0,
        walls=np.array(walls, dtype=np.float64).reshape(-1, 2, 2) / 100.0,
        doors=np.array(segs, dtype=np.float64).reshape(-1, 2, 2) / 100.0,
        rooms=rooms,
        wall_thickness=P.wall,
        outline_is_wall=False,
        metres_per_unit=1.0,
    )


def _generate(rng: np.random.Generator, plan_id: str, P: _Params, cmap: Mapping[str, str]) -> Plan:
    D = _Draw(rng)
    n = P.min_rooms + D.index(P.max_rooms - P.min_rooms + 1)
    family, prog = _program(D, n)
    kind = _pick_kind(D, P)
    if family == "studio" and kind == "U" and not prog["kitchen"]:
        kind = _pick_kind(D, P, exclude="U")
    for attempt in range(_ATTEMPTS):
        k = kind if attempt < _FALLBACK_AFTER else "rect"
        try:
            if family == "corridor":
                lay = _corridor_plan(D, prog, D.pick(*_VARIANTS[k]), P)
            else:
                lay = _studio_plan(D, prog, k, P)
            _check_caps(lay)
            doors = _place_doors(D, lay, P)
            return _finish(D, lay, doors, plan_id, P, cmap)
        except _Retry:
            continue
    raise RuntimeError(f"procedural generator: no layout for plan {plan_id} "
                       f"({n} rooms, {family}) after {_ATTEMPTS} attempts")


# ------------------------------------------------------------------- API ----

def generate_plan(rng: np.random.Generator, plan_id: str, generator_cfg: Mapping,
                  category_map: Mapping[str, str]) -> Plan:
    """One apartment drawn from ``rng``.

    ``Plan.outline`` is the apartment's outer polygon in metres (balcony included),
    ``walls`` every room boundary once (outer boundary included), ``doors`` the door
    segments, ``rooms`` rectangles with ``category = category_map[role]``;
    ``wall_thickness = generator_cfg['wall_thickness']``, ``outline_is_wall=False``,
    ``metres_per_unit=1.0``, ``source='procedural'``. Raises ``ValueError`` for a bad
    config or category map.
    """
    return _generate(rng, plan_id, resolve_generator_config(generator_cfg),
                     _check_category_map(category_map))


def generate_split(seed: int, split: str, n: int, generator_cfg: Mapping,
                   category_map: Mapping[str, str]) -> Iterator[Plan]:
    """Plans ``0 .. n-1`` of ``split``; plan ``i`` uses
    ``np.random.default_rng(np.random.SeedSequence([seed, SPLIT_CODES[split], i]))``
    and ``plan_id = f"{split}_{i:05d}"``, so plans are independent of ``n`` and of
    each other. The config is checked before the first plan."""
    if split not in SPLIT_CODES:
        raise ValueError(f"unknown split '{split}', expected one of {list(SPLIT_CODES)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    P = resolve_generator_config(generator_cfg)
    cmap = _check_category_map(category_map)
    code = SPLIT_CODES[split]
    return (_generate(np.random.default_rng(np.random.SeedSequence([int(seed), code, i])),
                      f"{split}_{i:05d}", P, cmap) for i in range(int(n)))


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


def outline_kind(outline: np.ndarray) -> str:
    """``rect``, ``L``, ``T``, ``U`` (or ``other``) of a rectilinear outline, from its
    vertex count and where its reflex corners are: 4 vertices rect, 6 L, 8 with two
    consecutive reflex corners U, 8 with separated reflex corners T."""
    pts = np.asarray(outline, dtype=np.float64)
    n = len(pts)
    if n == 4:
        return "rect"
    if n == 6:
        return "L"
    if n != 8:
        return "other"
    a, b = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
    cross = (pts[:, 0] - a[:, 0]) * (b[:, 1] - pts[:, 1]) - (pts[:, 1] - a[:, 1]) * (b[:, 0] - pts[:, 0])
    area2 = float(np.dot(pts[:, 0], b[:, 1]) - np.dot(pts[:, 1], b[:, 0]))
    reflex = np.flatnonzero(cross * np.sign(area2) < 0)
    if len(reflex) != 2:
        return "other"
    i, j = reflex
    return "U" if (j - i) % n in (1, n - 1) else "T"
