"""The procedural generator's entry points: :func:`generate_plan`, :func:`generate_split`
and :func:`outline_kind`; the room program, the outline kind and the final transform of a
layout into a :class:`~spcomapgan.plans.model.Plan` (metres).

The rules are described in the package docstring (:mod:`spcomapgan.plans.procedural`).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

import numpy as np

from spcomapgan.core.checks import int_param
from spcomapgan.plans.model import Plan, Room
from spcomapgan.plans.procedural.config import GeneratorParams, check_category_map, resolve_generator_config
from spcomapgan.plans.procedural.corridor import corridor_plan
from spcomapgan.plans.procedural.doors import place_doors
from spcomapgan.plans.procedural.layout import Draw, Layout, Retry, check_caps, merge_intervals, union_outline
from spcomapgan.plans.procedural.studio import studio_plan

SPLIT_CODES = {"train": 0, "val": 1, "test": 2}

_ATTEMPTS = 16
_FALLBACK_AFTER = 10


def _program(D: Draw, n: int) -> tuple[str, dict]:
    """Which rooms a plan of ``n`` rooms has: ``("corridor", {beds, closets, balcony})`` or
    ``("studio", {main, bathroom, kitchen, toilet, washroom, closet, balcony})``."""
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


def _pick_kind(D: Draw, P: GeneratorParams, exclude: str | None = None) -> str:
    """An outline kind drawn by ``P``'s weights (renormalised without ``exclude``)."""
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


def _finish(D: Draw, lay: Layout, doors: list, plan_id: str, P: GeneratorParams,
            cmap: Mapping[str, str]) -> Plan:
    """The layout turned by a random one of the square's eight symmetries, shifted to start at
    ``(0, 0)`` and converted from cm to metres, with its walls and outline."""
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
        walls.extend(((a, y), (b, y)) for a, b in merge_intervals(hor[y]))
    for x in sorted(ver):
        walls.extend(((x, a), (x, b)) for a, b in merge_intervals(ver[x]))
    outline = union_outline(rects)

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


def _generate(rng: np.random.Generator, plan_id: str, P: GeneratorParams, cmap: Mapping[str, str]) -> Plan:
    """One plan from ``rng``: program, outline kind, then up to ``_ATTEMPTS`` layouts
    (rect after ``_FALLBACK_AFTER`` failures)."""
    D = Draw(rng)
    n = P.min_rooms + D.index(P.max_rooms - P.min_rooms + 1)
    family, prog = _program(D, n)
    kind = _pick_kind(D, P)
    if family == "studio" and kind == "U" and not prog["kitchen"]:
        kind = _pick_kind(D, P, exclude="U")
    for attempt in range(_ATTEMPTS):
        k = kind if attempt < _FALLBACK_AFTER else "rect"
        try:
            if family == "corridor":
                lay = corridor_plan(D, prog, D.pick(*_VARIANTS[k]), P)
            else:
                lay = studio_plan(D, prog, k, P)
            check_caps(lay)
            doors = place_doors(D, lay, P)
            return _finish(D, lay, doors, plan_id, P, cmap)
        except Retry:
            continue
    raise RuntimeError(f"procedural generator: no layout for plan {plan_id} "
                       f"({n} rooms, {family}) after {_ATTEMPTS} attempts")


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
                     check_category_map(category_map))


def generate_split(seed: int, split: str, n: int, generator_cfg: Mapping,
                   category_map: Mapping[str, str]) -> Iterator[Plan]:
    """Plans ``0 .. n-1`` of ``split``; plan ``i`` uses
    ``np.random.default_rng(np.random.SeedSequence([seed, SPLIT_CODES[split], i]))``
    and ``plan_id = f"{split}_{i:05d}"``, so plans are independent of ``n`` and of
    each other. The config is checked before the first plan."""
    if split not in SPLIT_CODES:
        raise ValueError(f"unknown split '{split}', expected one of {list(SPLIT_CODES)}")
    int_param("seed", seed, 0)
    int_param("n", n, 0)
    P = resolve_generator_config(generator_cfg)
    cmap = check_category_map(category_map)
    code = SPLIT_CODES[split]
    return (_generate(np.random.default_rng(np.random.SeedSequence([int(seed), code, i])),
                      f"{split}_{i:05d}", P, cmap) for i in range(int(n)))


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
