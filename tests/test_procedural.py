"""Tests of the procedural apartment generator (the package spcomapgan.plans.procedural)."""

from __future__ import annotations

import collections
import itertools
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from scipy import ndimage

from spcomapgan.core.grid import FREE
from spcomapgan.plans.model import Plan, Room, polygon_area
from spcomapgan.plans.procedural.config import DEFAULT_GENERATOR, OUTLINE_KINDS, ROLES, resolve_generator_config
from spcomapgan.plans.procedural.doors import room_graph
from spcomapgan.plans.procedural.generator import SPLIT_CODES, generate_plan, generate_split, outline_kind
from spcomapgan.raster.rasterise import rasterise_plan

CONF = yaml.safe_load((Path(__file__).resolve().parents[1] / "conf/plans/procedural.yaml").read_text())
GEN = CONF["generator"]
CMAP = CONF["category_map"]
CLASSES = CONF["classes"]
N_PLANS = 300
EPS = 1e-6


@pytest.fixture(scope="module")
def plans() -> list[Plan]:
    return list(generate_split(0, "train", N_PLANS, GEN, CMAP))


# ------------------------------------------------------------- helpers ----

def rect(room: Room) -> tuple[float, float, float, float]:
    p = room.polygon
    return float(p[:, 0].min()), float(p[:, 1].min()), float(p[:, 0].max()), float(p[:, 1].max())


def on_segment(pt: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float = EPS) -> bool:
    d = b - a
    length = float(np.hypot(*d))
    r = pt - a
    cross = abs(d[0] * r[1] - d[1] * r[0]) / length
    t = float(np.dot(r, d)) / length
    return cross <= tol and -tol <= t <= length + tol


def segment_on_polyline(seg: np.ndarray, poly: np.ndarray) -> bool:
    """Both ends of ``seg`` on one edge of the closed polygon ``poly``."""
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        if on_segment(seg[0], a, b) and on_segment(seg[1], a, b):
            return True
    return False


def shared_wall(ra, rb):
    """(orient, c, s0, s1) of the wall two rectangles share, or None."""
    ax0, ay0, ax1, ay1 = ra
    bx0, by0, bx1, by1 = rb
    for c in (ax0, ax1):
        if abs(c - bx0) < EPS or abs(c - bx1) < EPS:
            s0, s1 = max(ay0, by0), min(ay1, by1)
            if s1 - s0 > EPS:
                return 1, c, s0, s1
    for c in (ay0, ay1):
        if abs(c - by0) < EPS or abs(c - by1) < EPS:
            s0, s1 = max(ax0, bx0), min(ax1, bx1)
            if s1 - s0 > EPS:
                return 0, c, s0, s1
    return None


def door_partners(plan: Plan) -> list[tuple[int, ...]]:
    """For each door, the indices of the rooms whose boundary holds it."""
    out = []
    for door in plan.doors:
        out.append(tuple(i for i, r in enumerate(plan.rooms) if segment_on_polyline(door, r.polygon)))
    return out


def reachable(graph: dict[int, set[int]], start: int) -> set[int]:
    seen, todo = {start}, [start]
    while todo:
        for j in graph[todo.pop()]:
            if j not in seen:
                seen.add(j)
                todo.append(j)
    return seen


def rooms_of(plan: Plan, category: str) -> list[int]:
    return [i for i, r in enumerate(plan.rooms) if r.category == category]


def area(room: Room) -> float:
    return abs(polygon_area(room.polygon))


# ------------------------------------------------------ API and config ----

def test_determinism():
    a = [p.to_dict() for p in generate_split(3, "val", 25, GEN, CMAP)]
    b = [p.to_dict() for p in generate_split(3, "val", 25, GEN, CMAP)]
    assert a == b
    c = generate_plan(np.random.default_rng(np.random.SeedSequence([3, SPLIT_CODES["val"], 7])),
                      "val_00007", GEN, CMAP)
    assert c.to_dict() == a[7]
    assert [p["plan_id"] for p in a] == [f"val_{i:05d}" for i in range(25)]


def test_plans_independent_of_n_and_split():
    short = [p.to_dict() for p in generate_split(0, "test", 5, GEN, CMAP)]
    long = [p.to_dict() for p in generate_split(0, "test", 40, GEN, CMAP)]
    assert short == long[:5]
    other = [p.to_dict() for p in generate_split(0, "train", 5, GEN, CMAP)]
    assert all(x["walls"] != y["walls"] for x, y in zip(short, other))
    reseeded = [p.to_dict() for p in generate_split(1, "test", 5, GEN, CMAP)]
    assert all(x["walls"] != y["walls"] for x, y in zip(short, reseeded))
    assert len({str(p["walls"]) for p in long}) == 40


def test_plan_fields(plans):
    for p in plans:
        assert p.source == "procedural"
        assert p.wall_thickness == GEN["wall_thickness"]
        assert p.outline_is_wall is False
        assert p.metres_per_unit == 1.0
        assert p.outline.ndim == 2 and p.outline.shape[1] == 2
        assert p.walls.ndim == 3 and p.walls.shape[1:] == (2, 2)
        assert p.doors.ndim == 3 and p.doors.shape[1:] == (2, 2)
        assert all(r.seed is None and r.polygon.shape == (4, 2) for r in p.rooms)
        assert Plan.from_dict(p.to_dict()).to_dict() == p.to_dict()


def test_validate_passes(plans):
    for p in plans:
        p.validate(CLASSES)


def test_missing_keys_take_defaults():
    full = generate_plan(np.random.default_rng(5), "x", DEFAULT_GENERATOR, CMAP)
    empty = generate_plan(np.random.default_rng(5), "x", {}, CMAP)
    assert full.to_dict() == empty.to_dict()


@pytest.mark.parametrize("cfg, match", [
    ({"min_rooms": 8, "max_rooms": 5}, "min_rooms"),
    ({"min_rooms": 1}, "min_rooms"),
    ({"max_rooms": 40}, "max_rooms"),
    ({"min_rooms": 2.5}, "min_rooms"),
    ({"outline_weights": {"rect": 1, "O": 1}}, "unknown outline"),
    ({"outline_weights": {"rect": -1, "L": 1}}, "outline_weights.rect"),
    ({"outline_weights": {"rect": 0, "L": 0}}, "at least one weight"),
    ({"outline_weights": []}, "outline_weights"),
    ({"wall_thickness": 0}, "wall_thickness"),
    ({"wall_thickness": float("nan")}, "wall_thickness"),
    ({"door_width": 1.2}, "door_width"),
    ({"door_width": 0.3}, "door_width"),
    ({"wall_thickness": 0.3}, "wall_thickness"),
    ({"door_width": "wide"}, "door_width"),
    ({"min_room": 3}, "unknown generator key"),
])
def test_bad_config_raises(cfg, match):
    with pytest.raises(ValueError, match=match):
        resolve_generator_config(cfg)
    with pytest.raises(ValueError, match=match):
        next(generate_split(0, "train", 1, cfg, CMAP))


def test_bad_category_map_and_split_raise():
    cmap = dict(CMAP)
    del cmap["toilet"]
    with pytest.raises(ValueError, match="toilet"):
        generate_plan(np.random.default_rng(0), "x", GEN, cmap)
    with pytest.raises(ValueError, match="unknown role"):
        generate_plan(np.random.default_rng(0), "x", GEN, {**CMAP, "garage": "garage"})
    with pytest.raises(ValueError, match="split"):
        generate_split(0, "dev", 3, GEN, CMAP)


def test_category_map_is_applied():
    cmap = {r: r for r in ROLES}
    cmap.update(toilet="bathroom", washroom="bathroom", corridor="hall", entrance="hall")
    got = set()
    for p in generate_split(0, "train", 60, GEN, cmap):
        got.update(r.category for r in p.rooms)
    assert got <= set(cmap.values())
    assert "hall" in got and "toilet" not in got and "corridor" not in got


def test_speed():
    t = time.perf_counter()
    for _ in generate_split(11, "train", 300, GEN, CMAP):
        pass
    per_plan = (time.perf_counter() - t) / 300
    assert per_plan < 3e-3, f"{per_plan * 1e3:.2f} ms per plan"


# ------------------------------------------------------- room program ----

def test_room_count_distribution(plans):
    counts = collections.Counter(len(p.rooms) for p in plans)
    assert min(counts) >= GEN["min_rooms"] and max(counts) <= GEN["max_rooms"]
    assert len(counts) >= 8  # it varies over the whole range
    assert counts[GEN["min_rooms"]] > 0 and counts[GEN["max_rooms"]] > 0


@pytest.mark.parametrize("lo, hi", [(2, 2), (2, 5), (8, 8), (12, 16), (16, 16)])
def test_room_count_bounds_are_honoured(lo, hi):
    cfg = {**GEN, "min_rooms": lo, "max_rooms": hi}
    for p in generate_split(0, "val", 40, cfg, CMAP):
        assert lo <= len(p.rooms) <= hi
        cats = [r.category for r in p.rooms]
        assert cats.count("entrance") == 1
        assert "living_room" in cats or "bedroom" in cats
        assert reachable(room_graph(p), -1) >= set(range(len(p.rooms)))
        p.validate(CLASSES)


def test_every_plan_has_entrance_and_main_room(plans):
    for p in plans:
        cats = collections.Counter(r.category for r in p.rooms)
        assert cats["entrance"] == 1
        assert cats["living_room"] + cats["bedroom"] >= 1
        assert cats["corridor"] <= 1 and cats["balcony"] <= 1 and cats["kitchen"] <= 1
        if cats["corridor"]:  # corridor plans are LDKs with the full wet cluster
            assert cats["living_room"] == cats["kitchen"] == 1
            assert cats["bathroom"] == cats["washroom"] == cats["toilet"] == 1
            assert cats["bedroom"] >= 1


# ------------------------------------------------------------ outlines ----

def test_every_outline_kind_occurs(plans):
    kinds = collections.Counter(outline_kind(p.outline) for p in plans)
    assert set(kinds) == set(OUTLINE_KINDS)
    w = GEN["outline_weights"]
    total = sum(w.values())
    for k in OUTLINE_KINDS:
        assert abs(kinds[k] / len(plans) - w[k] / total) < 0.1, kinds


def test_outline_weights_are_honoured():
    cfg = {**GEN, "min_rooms": 4, "outline_weights": {"L": 1.0}}
    kinds = collections.Counter(outline_kind(p.outline) for p in generate_split(0, "val", 100, cfg, CMAP))
    assert kinds["L"] >= 95, kinds
    cfg = {**GEN, "outline_weights": {"rect": 1.0, "U": 0.0}}
    kinds = collections.Counter(outline_kind(p.outline) for p in generate_split(0, "val", 50, cfg, CMAP))
    assert kinds == {"rect": 50}


def test_outline_kind_classifier():
    assert outline_kind(np.array([[0, 0], [4, 0], [4, 3], [0, 3]])) == "rect"
    assert outline_kind(np.array([[0, 0], [4, 0], [4, 3], [2, 3], [2, 5], [0, 5]])) == "L"
    t = np.array([[0, 0], [6, 0], [6, 2], [4, 2], [4, 5], [2, 5], [2, 2], [0, 2]])
    u = np.array([[0, 0], [2, 0], [2, 2], [4, 2], [4, 0], [6, 0], [6, 5], [0, 5]])
    assert outline_kind(t) == "T" and outline_kind(t[::-1]) == "T"
    assert outline_kind(u) == "U" and outline_kind(u[::-1]) == "U"


def test_rooms_tile_the_outline(plans):
    for p in plans:
        rects = [rect(r) for r in p.rooms]
        for r, room in zip(rects, p.rooms):  # axis-aligned rectangles
            assert len({(round(x, 6), round(y, 6)) for x, y in room.polygon}) == 4
            assert r[2] - r[0] > 0.5 and r[3] - r[1] > 0.5
        for a, b in itertools.combinations(rects, 2):  # no overlap
            ox = min(a[2], b[2]) - max(a[0], b[0])
            oy = min(a[3], b[3]) - max(a[1], b[1])
            assert ox <= EPS or oy <= EPS
        total = sum(area(r) for r in p.rooms)
        assert abs(total - abs(polygon_area(p.outline))) < 1e-6
        # union of the rooms == the outline polygon, on a 5 cm raster
        s = 20.0
        xmax, ymax = p.outline.max(0)
        shape = (int(ymax * s) + 3, int(xmax * s) + 3)
        out = np.zeros(shape, np.uint8)
        cv2.fillPoly(out, [np.round(p.outline * s).astype(np.int32)], 1)
        union = np.zeros(shape, np.uint8)
        for x0, y0, x1, y1 in rects:
            union[int(round(y0 * s)):int(round(y1 * s)), int(round(x0 * s)):int(round(x1 * s))] = 1
        inner = cv2.erode(out, np.ones((3, 3), np.uint8))
        assert np.all(union[inner > 0] == 1)
        assert not np.any((union > 0) & (cv2.dilate(out, np.ones((3, 3), np.uint8)) == 0))


def test_apartment_sizes(plans):
    areas = np.array([abs(polygon_area(p.outline)) for p in plans])
    assert areas.min() > 12 and areas.max() < 150
    assert 25 <= np.median(areas) <= 80
    big = [a for a, p in zip(areas, plans) if len(p.rooms) >= 10]
    small = [a for a, p in zip(areas, plans) if len(p.rooms) <= 5]
    assert np.median(small) < 40 < np.median(big) < 120
    for p in plans:
        xmin, ymin, xmax, ymax = p.bounds()
        assert xmin == pytest.approx(0) and ymin == pytest.approx(0)
        assert max(xmax, ymax) < 18


# --------------------------------------------------------------- walls ----

def test_walls_cover_every_room_boundary_once(plans):
    for p in plans:
        walls = p.walls
        # each room edge lies on one wall segment
        for room in p.rooms:
            for a, b in zip(room.polygon, np.roll(room.polygon, -1, axis=0)):
                seg = np.array([a, b])
                assert any(on_segment(seg[0], w[0], w[1]) and on_segment(seg[1], w[0], w[1]) for w in walls)
        # collinear walls do not overlap or touch (maximal runs, drawn once)
        lines = collections.defaultdict(list)
        for (x0, y0), (x1, y1) in walls:
            assert (x0 == x1) != (y0 == y1)  # axis-aligned, non-degenerate
            if y0 == y1:
                lines[("h", round(y0, 6))].append((min(x0, x1), max(x0, x1)))
            else:
                lines[("v", round(x0, 6))].append((min(y0, y1), max(y0, y1)))
        for ivs in lines.values():
            ivs.sort()
            for (a0, a1), (b0, b1) in zip(ivs, ivs[1:]):
                assert b0 > a1 + EPS
        # the outer boundary is walled
        for a, b in zip(p.outline, np.roll(p.outline, -1, axis=0)):
            assert any(on_segment(a, w[0], w[1]) and on_segment(b, w[0], w[1]) for w in walls)


# --------------------------------------------------------------- doors ----

def test_doors_lie_on_walls_between_the_rooms_they_join(plans):
    for p in plans:
        rects = [rect(r) for r in p.rooms]
        clear = GEN["wall_thickness"] / 2
        for door, partners in zip(p.doors, door_partners(p)):
            length = float(np.hypot(*(door[1] - door[0])))
            assert length >= GEN["door_width"] - EPS
            assert any(on_segment(door[0], w[0], w[1]) and on_segment(door[1], w[0], w[1]) for w in p.walls)
            assert len(partners) in (1, 2)
            if len(partners) == 1:  # the entrance door, on the outer wall
                assert p.rooms[partners[0]].category == "entrance"
                assert segment_on_polyline(door, p.outline)
                continue
            wall = shared_wall(rects[partners[0]], rects[partners[1]])
            assert wall is not None
            o, c, s0, s1 = wall
            along = door[:, 1] if o == 1 else door[:, 0]
            assert along.min() >= s0 + clear - EPS and along.max() <= s1 - clear + EPS


def test_door_graph_is_a_tree_rooted_outside(plans):
    for p in plans:
        g = room_graph(p)
        assert set(g) == set(range(len(p.rooms))) | {-1}
        assert len(p.doors) == len(p.rooms)  # rooms + outside, connected: a tree
        assert reachable(g, -1) == set(g)
        ent = rooms_of(p, "entrance")
        assert g[-1] == set(ent)


def test_room_graph_on_a_handmade_plan():
    sq = lambda x0, y0, x1, y1: np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
    plan = Plan(plan_id="h", source="h", outline=sq(0, 0, 4, 2),
                walls=np.zeros((0, 2, 2)), rooms=[Room("a", sq(0, 0, 2, 2)), Room("b", sq(2, 0, 4, 2)),
                                                   Room("c", seed=np.array([1.0, 1.0]))],
                doors=np.array([[[2, 0.5], [2, 1.3]], [[0.5, 0], [1.3, 0]]], float))
    assert room_graph(plan) == {0: {1, -1}, 1: {0}, 2: set(), -1: {0}}


# ---------------------------------------------------- arrangement rules ----

def test_typical_sizes(plans):
    areas = collections.defaultdict(list)
    short = collections.defaultdict(list)
    for p in plans:
        for r in p.rooms:
            x0, y0, x1, y1 = rect(r)
            areas[r.category].append(area(r))
            short[r.category].append(min(x1 - x0, y1 - y0))
    med = {c: float(np.median(v)) for c, v in areas.items()}
    assert med["toilet"] < med["washroom"] < med["bedroom"] < med["living_room"]
    assert med["toilet"] < med["bathroom"] < med["bedroom"]
    assert med["closet"] < med["bedroom"] and med["entrance"] < med["kitchen"]
    assert 1.2 < med["toilet"] < 2.5 and 8 < med["bedroom"] < 15 and 13 < med["living_room"] < 30
    assert 0.95 <= min(short["toilet"]) and max(short["toilet"]) <= 1.2
    assert min(short["bedroom"]) >= 2.3 and min(short["living_room"]) >= 2.7
    assert min(short["corridor"]) >= 0.95 and max(short["corridor"]) <= 1.6


# real 1R-4LDK sizes: a unit bath is about 1.6 x 2.0 m, a toilet 0.8-1.0 x 1.2-1.8,
# a washroom 1.6-2.0 square, a genkan 1-4 m^2; no layout may blow them up
SIZE_CAPS = {"bathroom": 6.0, "toilet": 3.0, "washroom": 5.0, "entrance": 5.0, "closet": 4.0}
BATH_LONG = 3.0


def _size_violations(plans_: list[Plan]) -> list[str]:
    bad = []
    for p in plans_:
        for r in p.rooms:
            x0, y0, x1, y1 = rect(r)
            cap = SIZE_CAPS.get(r.category)
            if cap is not None and area(r) > cap + EPS:
                bad.append(f"{p.plan_id} {r.category} {area(r):.2f} m^2")
            if r.category == "bathroom" and max(x1 - x0, y1 - y0) > BATH_LONG + EPS:
                bad.append(f"{p.plan_id} bathroom {x1 - x0:.2f} x {y1 - y0:.2f}")
    return bad


@pytest.fixture(scope="module")
def many_plans() -> list[Plan]:
    return list(generate_split(0, "train", 500, GEN, CMAP))


def test_room_size_caps(many_plans):
    assert _size_violations(many_plans) == []
    top = collections.defaultdict(float)
    for p in many_plans:
        for r in p.rooms:
            top[r.category] = max(top[r.category], area(r))
    for cat, cap in SIZE_CAPS.items():
        assert 0 < top[cat] <= cap, (cat, top[cat])


def test_small_plans_keep_service_rooms_small(many_plans):
    """Studios (front service band): wet rooms and the entrance stay small and well
    below the main room however the band is laid out."""
    studios = [p for p in many_plans if not rooms_of(p, "corridor")]
    assert len(studios) > 150
    areas = collections.defaultdict(list)
    for p in studios:
        main = max(area(p.rooms[i]) for i in rooms_of(p, "living_room") + rooms_of(p, "bedroom"))
        for r in p.rooms:
            areas[r.category].append(area(r))
            if r.category in SIZE_CAPS:
                assert area(r) < 0.6 * main, (p.plan_id, r.category, area(r), main)
    assert 2.5 < np.median(areas["bathroom"]) < 4.5 and max(areas["bathroom"]) <= 5.0 + EPS
    assert 1.2 < np.median(areas["entrance"]) < 3.0 and max(areas["entrance"]) <= 4.0 + EPS
    assert max(areas["toilet"]) <= 2.5 + EPS and max(areas["washroom"]) <= 4.5 + EPS


@pytest.mark.parametrize("extra", [
    {"min_rooms": 2, "max_rooms": 6},
    {"min_rooms": 8, "max_rooms": 16},
    {"min_rooms": 2, "max_rooms": 16, "door_width": 1.0, "wall_thickness": 0.25},
    {"min_rooms": 2, "max_rooms": 16, "door_width": 0.4, "wall_thickness": 0.01},
    {"min_rooms": 3, "max_rooms": 12, "outline_weights": {"U": 1.0}},
    {"min_rooms": 3, "max_rooms": 12, "outline_weights": {"L": 1.0, "T": 1.0}},
])
def test_room_size_caps_in_every_layout(extra):
    plans_ = list(generate_split(2, "val", 200, {**GEN, **extra}, CMAP))
    assert _size_violations(plans_) == []


def test_neighbours(plans):
    for p in plans:
        rects = [rect(r) for r in p.rooms]
        cat = [r.category for r in p.rooms]
        links = [x for x in door_partners(p) if len(x) == 2]
        door_nb = collections.defaultdict(set)
        for a, b in links:
            door_nb[a].add(cat[b])
            door_nb[b].add(cat[a])
        adjacent = lambda a, b: shared_wall(rects[a], rects[b]) is not None
        for c in rooms_of(p, "closet"):
            assert door_nb[c] == {"bedroom"}
        for b in rooms_of(p, "balcony"):
            assert door_nb[b] <= {"living_room", "bedroom"} and len(door_nb[b]) == 1
            # on an outer edge: its far side is part of the outline
            x0, y0, x1, y1 = rects[b]
            edges = [np.array([[x0, y0], [x1, y0]]), np.array([[x1, y0], [x1, y1]]),
                     np.array([[x1, y1], [x0, y1]]), np.array([[x0, y1], [x0, y0]])]
            assert sum(segment_on_polyline(e, p.outline) for e in edges) >= 2
        for w in rooms_of(p, "washroom"):
            baths = rooms_of(p, "bathroom")
            assert any(adjacent(w, b) for b in baths)
            assert "bathroom" in door_nb[w]
        for b in rooms_of(p, "bathroom"):
            if rooms_of(p, "washroom"):
                assert "washroom" in door_nb[b]  # the washroom is the antechamber
        wet = rooms_of(p, "bathroom") + rooms_of(p, "washroom")
        for t in rooms_of(p, "toilet"):
            if "corridor" in cat:
                assert any(adjacent(t, w) for w in wet)  # wet cluster
            assert door_nb[t] & {"corridor", "entrance", "kitchen"}
        for k in rooms_of(p, "kitchen"):
            for liv in rooms_of(p, "living_room"):
                assert adjacent(k, liv)
        if "corridor" in cat:
            k, liv = rooms_of(p, "kitchen")[0], rooms_of(p, "living_room")[0]
            assert "kitchen" in door_nb[liv]  # open or joined by a door
            assert door_nb[rooms_of(p, "corridor")[0]] & {"living_room", "kitchen"}
            for b in rooms_of(p, "bedroom"):
                assert door_nb[b] & {"corridor", "entrance", "living_room"}


def test_entrance_door_on_the_outer_boundary(plans):
    for p in plans:
        g = room_graph(p)
        ent = rooms_of(p, "entrance")[0]
        assert -1 in g[ent]
        outside = [d for d, partners in zip(p.doors, door_partners(p)) if partners == (ent,)]
        assert len(outside) == 1 and segment_on_polyline(outside[0], p.outline)


def test_open_connections_are_wider_than_doors(plans):
    widths = [float(np.hypot(*(d[1] - d[0]))) for p in plans for d in p.doors]
    assert min(widths) == pytest.approx(GEN["door_width"])
    assert max(widths) > 1.5 * GEN["door_width"]  # open kitchens / entrance steps


@pytest.mark.parametrize("door, wall", [(0.4, 0.01), (0.6, 0.08), (1.0, 0.25)])
def test_other_door_and_wall_sizes(door, wall):
    cfg = {**GEN, "door_width": door, "wall_thickness": wall}
    for p in generate_split(0, "train", 60, cfg, CMAP):
        p.validate(CLASSES)
        assert p.wall_thickness == wall
        assert reachable(room_graph(p), -1) >= set(range(len(p.rooms)))
        assert all(np.hypot(*(d[1] - d[0])) >= door - EPS for d in p.doors)
        partners = door_partners(p)
        assert all(len(x) in (1, 2) for x in partners)


# ------------------------------------------------------------- raster ----

def test_rasterised_free_space_is_connected(plans):
    for p in plans[:50]:
        r = rasterise_plan(p, classes=CLASSES, grid_size=64, margin_cells=2, min_wall_cells=1)
        free = r.occupancy == FREE
        _, n = ndimage.label(free, structure=[[0, 1, 0], [1, 1, 1], [0, 1, 0]])
        assert n == 1, f"{p.plan_id}: free space in {n} pieces"
        # every room keeps labelled cells (the raster renumbers the rooms that got cells)
        present = set(np.unique(r.rooms[r.labels >= 0]).tolist())
        assert present == set(range(len(p.rooms))), f"{p.plan_id}: rooms without labelled cells"
        assert getattr(r, "dropped_rooms", 0) == 0
