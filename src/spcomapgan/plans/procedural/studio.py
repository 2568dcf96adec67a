"""Studio plans (1R/1K/1DK): a front band (service column, hall column, side kitchen), an
optional dining-kitchen band, the main room band and a balcony.

The zoning and door rules are described in the package docstring
(:mod:`spcomapgan.plans.procedural`, "Zoning" and "Doors"). Lengths in cm.
"""

from __future__ import annotations

from spcomapgan.plans.procedural.config import AREA_CAP, ENT_DEPTH, TOILET_LONG, GeneratorParams
from spcomapgan.plans.procedural.layout import Draw, Layout, Retry, fit_lengths, overlap


def studio_plan(D: Draw, prog: dict, kind: str, P: GeneratorParams) -> Layout:
    """Front band (service column, hall column, side kitchen), optional
    dining-kitchen band, main room band, balcony.

    ``prog`` is the studio program (``main`` role and which optional rooms it has);
    ``kind`` the outline kind (``rect L T U``). Returns the layout in the canonical frame
    (cm); raises :class:`Retry` when the drawn geometry does not fit."""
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
    wa = D.cm(160, min(TOILET_LONG, AREA_CAP["toilet"] // t) if t else 210)

    def spec(role: str, lo: int, nat: int, hi: int) -> tuple[str, tuple[int, int, int]]:
        hi = min(hi, AREA_CAP[role] // wa)
        if hi < lo:
            raise Retry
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
        hw = min(hw, AREA_CAP["entrance"] // (svc_lo - 140))
        if hw < hw_lo:
            raise Retry

    def ent_max() -> int:
        """Deepest entrance (alone in the hall column) within its area cap."""
        return min(ENT_DEPTH, AREA_CAP["entrance"] // hw)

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
            raise Retry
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
        raise Retry
    # the band is as deep as the service column (the hall column if there is none)
    # wants; the entrance and the kitchen take up the difference
    df = min(max(lo, sum(s[1] for s in columns[0]) + offsets[0]), hi)

    lay = Layout()
    depths = fit_lengths(columns[0], df) if slices else []
    hl = fit_lengths(hall, df - e0)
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
            if all(max(overlap(a, b, 0, e), overlap(a, b, e, df)) >= ld for a, b in spans):
                hl = [e, df - e]
                break
        else:
            raise Retry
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
        cl = D.cm(75, max(75, min(95, AREA_CAP["closet"] // (ym1 - ym))))
        sides = [ext_side] if ext_side is not None else D.shuffle([0, 1])
        for side in sides:
            m = (mx0 + cl, mx1) if side == 0 else (mx0, mx1 - cl)
            if m[1] - m[0] >= 250 and overlap(*m, hx0, hx1) >= ld:
                main_x = m
                col_x = (mx0, mx0 + cl) if side == 0 else (mx1 - cl, mx1)
                break
        else:
            raise Retry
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
