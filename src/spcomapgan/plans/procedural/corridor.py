"""Corridor plans (1LDK-4LDK): an entrance + corridor spine, stacks of units beside it
(bedrooms with closets, the wet cluster, possibly the kitchen) and the living zone behind.

The zoning and door rules are described in the package docstring
(:mod:`spcomapgan.plans.procedural`, "Zoning" and "Doors"). Lengths in cm.
"""

from __future__ import annotations

from spcomapgan.plans.procedural.config import AREA_CAP, TOILET_LONG, WET_LEN, GeneratorParams
from spcomapgan.plans.procedural.layout import Draw, Layout, Retry, fit_lengths, overlap

# widths (cm) in the living zone: the living room's range, the least kitchen and zone bedroom
_LIVING_MIN = 330
_LIVING_MAX = 800
_KITCHEN_MIN = 220
_ZONE_BED_MIN = 260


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
        if max(overlap(*pos["L"], *spine), overlap(*pos["K"], *spine) if "K" in pos else 0) < ld:
            continue
        if kit_range is not None and overlap(*pos["L"], *kit_range) < ld:
            continue
        valid.append(pos)
    return valid


def corridor_plan(D: Draw, prog: dict, variant: str, P: GeneratorParams) -> Layout:
    """Entrance + corridor spine, stacks of units beside it, living zone behind.

    ``prog`` is the corridor program (``beds``, ``closets``, ``balcony``); ``variant`` one
    of ``rect L1 L2 L3 T1 T2 U1 U2`` (the outline kinds' variants). Returns the layout in
    the canonical frame (cm); raises :class:`Retry` when the drawn geometry does not fit."""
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
            raise Retry
        bx1 = width - D.cm(120, amax)
    elif variant == "T1":
        wing = max(120, min(220, (1150 - width) // 2))
        bx0, bx1 = -D.cm(120, wing), width + D.cm(120, wing)
    elif variant == "T2":
        budget = width - need
        kit0 = kit_stack == 0 and not kb_fixed
        amax = min(swl - (ld + 10 if kit0 else 0), budget - 120)
        if amax < 120:
            raise Retry
        a = D.cm(120, amax)
        bmax = min(swr - (ld + 10 if not kit0 and not kb_fixed else 0), budget - a)
        if bmax < 120:
            raise Retry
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
        raise Retry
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
        raise Retry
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
    if t + wmin > WET_LEN:
        raise Retry
    units.append({"t": "wet", "spec": (t + wmin, min(WET_LEN, t + max(wmin, D.cm(155, 190))), WET_LEN),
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
        raise Retry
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

    lay = Layout()
    ent = lay.add("entrance", cx, e0, cx + cw, e0 + de)
    cor = lay.add("corridor", cx, e0 + de, cx + cw, y_end)
    lay.exit = (0, e0, cx, cx + cw)
    lay.link(ent, cor, "open" if D.chance(0.6) else "door")
    spine = [cor, ent]
    kitchen = None
    for s, st in enumerate(stacks):
        depths = fit_lengths([u["spec"] for u in st], y_end - gaps[s])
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
                wi_lo = max(130, sw - min(200, AREA_CAP["bathroom"] // d))
                wi_hi = min(TOILET_LONG, sw - 130, AREA_CAP["toilet"] // t,
                            AREA_CAP["washroom"] // (d - t))
                if wi_lo > wi_hi:
                    raise Retry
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
            raise Retry

    # living zone
    yb0, yb1 = y_end, y_end + D.cm(330, 430)
    liv = lay.add("living_room", pos["L"][0], yb0, pos["L"][1], yb1)
    if "K" in pos:
        kitchen = lay.add("kitchen", pos["K"][0], yb0, pos["K"][1], yb1)
    ends = [r for r in (liv, kitchen) if lay.shared_len(cor, r) >= ld]
    if not ends:
        raise Retry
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
