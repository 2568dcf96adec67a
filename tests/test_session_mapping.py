"""Mapping a recorded session onto a ROS map (spcomapgan.sessions.mapping, .semantic_map) and the real-space
leave-one-trial-out helpers (spcomapgan.sessions.realspace).

Synthetic maps use 0.05 m pixels like the SIGVerse maps. The generator checkpoint is a real,
tiny model trained here in a few seconds on procedural homes (see :func:`smoke_checkpoint_path`,
shared with ``test_cli_session.py``); the method hyperparameters are those of the smoke
experiment (``experiment=smoke``: a few sweeps each).
"""

from __future__ import annotations

import functools
import logging
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, shared_dataset
from scipy import ndimage

from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.concepts.registry import SAMPLERS
from spcomapgan.commands.map_session import write_outputs
from spcomapgan.sessions.mapping import build_semantic_map, class_place_words, session_counts
from spcomapgan.sessions.query import where_word
from spcomapgan.sessions.occupancy import OccupancyMap
from spcomapgan.sessions.grid_frame import GridFrame, fit_frame, full_resolution_source, place_observations
from spcomapgan.sessions.semantic_map import SemanticMap
from spcomapgan.sessions.session import Origin, Session

CONF = ROOT / "conf"
RES = 0.05
# the procedural classes (the checkpoint's classes)
CLASSES = ["living_room", "kitchen", "bedroom", "bathroom", "toilet", "washroom", "closet", "balcony",
           "corridor", "entrance"]

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


# =========================================================================== shared helpers

_SMOKE: dict[str, Path] = {}


def _train_smoke_checkpoint(out_dir: Path) -> Path:
    """A real generator: 8 procedural homes rasterised at G = 32, one epoch of SNGAN with tiny channels."""
    from spcomapgan.completion.training import train_model
    from spcomapgan.plans.procedural.config import DEFAULT_GENERATOR, ROLES
    from spcomapgan.plans.procedural.generator import generate_plan
    from spcomapgan.raster.rasterise import rasterise_plan

    assert list(ROLES) == CLASSES
    cmap = {c: c for c in CLASSES}
    plans = [rasterise_plan(generate_plan(np.random.default_rng(s), f"smoke{s}", DEFAULT_GENERATOR, cmap), CLASSES, 32)
             for s in range(8)]
    arrays = {k: np.stack([getattr(p, k) for p in plans]) for k in ("occupancy", "labels", "rooms")}
    cfg = dict(mode="sngan", base_channels=4, max_channels=16, d_base_channels=4, d_max_channels=16, batch_size=8,
               max_epochs=1, progress_bar=False, accelerator="cpu", devices=1, seed=0, num_threads=1)
    for name in ("lightning.pytorch", "lightning", "lightning.fabric"):
        logging.getLogger(name).setLevel(logging.ERROR)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return train_model(arrays, None, CLASSES, cfg, out_dir)


def smoke_checkpoint_path(tmp_path_factory) -> Path:
    """The smoke checkpoint, trained once per test session (both test modules share it)."""
    if "path" not in _SMOKE:
        _SMOKE["path"] = _train_smoke_checkpoint(tmp_path_factory.mktemp("smoke_checkpoint"))
    return _SMOKE["path"]


@pytest.fixture(scope="session")
def smoke_checkpoint(tmp_path_factory) -> Path:
    return smoke_checkpoint_path(tmp_path_factory)


@pytest.fixture(scope="session")
def smoke_generator(smoke_checkpoint):
    from spcomapgan.completion.checkpoint import load_generator
    from spcomapgan.completion.networks import ArrayGenerator

    gen, meta = load_generator(smoke_checkpoint)
    gen = ArrayGenerator(gen)
    assert meta["class_names"] == CLASSES and meta["grid_size"] == 32
    return gen, meta["class_names"]


@functools.lru_cache(maxsize=None)
def _smoke_cfg_cached() -> tuple:
    from spcomapgan.pipeline.compose import compose

    cfg = compose(CONF, ["experiment=smoke"])
    return cfg["infer"], cfg["session"]


def smoke_cfg() -> tuple[dict, dict]:
    """``(infer, session)`` sections of the composed smoke configuration (fresh copies)."""
    import copy

    infer, session = _smoke_cfg_cached()
    return copy.deepcopy(infer), copy.deepcopy(session)


def two_room_occupancy(door: tuple[int, int] | None = (60, 72), H: int = 80, W: int = 120,
                       wall_col: int = 60) -> np.ndarray:
    """Two rooms side by side inside a 1-px outer wall, split by a 1-px wall at ``wall_col`` with a
    door over rows ``door``; unknown around the home (rows/cols 0-4). Left room: cols 6..59,
    right room: cols 61..113, rows 6..73."""
    occ = np.full((H, W), UNKNOWN, np.int8)
    occ[5:75, 5:115] = OCCUPIED
    occ[6:74, 6:114] = FREE
    occ[6:74, wall_col] = OCCUPIED
    if door is not None:
        occ[door[0]:door[1], wall_col] = FREE
    return occ


def two_room_map(door=(60, 72), source="two_rooms.yaml") -> OccupancyMap:
    # a non-zero origin so that metres and pixels cannot be confused
    return OccupancyMap(two_room_occupancy(door), RES, (-1.0, -2.0, 0.0), source)


def xy_of(occ_map: OccupancyMap, rows, cols) -> np.ndarray:
    return occ_map.pixel_to_world(np.asarray(rows), np.asarray(cols))


def two_room_session(occ_map: OccupancyMap, left_word="restroom", right_word="lounge", n_img=30, n_words=8,
                     seed=0, source="two_rooms") -> tuple[Session, np.ndarray, np.ndarray]:
    """Images and utterances in both rooms of :func:`two_room_map`, distinct features per room
    (K = 6); ``left_word`` said in the left room, ``right_word`` in the right one. Two trials
    (alternating rows). Returns ``(session, left utterance xy, right utterance xy)``."""
    rng = np.random.default_rng(seed)

    def pts(c0, c1, n, r0=10, r1=56):
        return xy_of(occ_map, rng.integers(r0, r1, n), rng.integers(c0, c1, n))

    ia, ib = pts(10, 56, n_img), pts(65, 110, n_img)
    wa, wb = pts(15, 50, n_words), pts(70, 105, n_words)
    fa = np.tile([0.7, 0.2, 0.1, 0.0, 0.0, 0.0], (n_img, 1))
    fb = np.tile([0.0, 0.0, 0.0, 0.1, 0.2, 0.7], (n_img, 1))
    n, m = 2 * n_img, 2 * n_words
    session = Session(
        image_xy=np.vstack([ia, ib]), features=np.vstack([fa, fb]), image_trial=np.arange(n) % 2,
        word_xy=np.vstack([wa, wb]), utterances=[left_word] * n_words + [right_word] * n_words,
        word_trial=np.arange(m) % 2, image_origin=Origin(f"{source}/observations.csv", np.arange(2, n + 2)),
        word_origin=Origin(f"{source}/observations.csv", np.arange(n + 2, n + m + 2)), source=source, fmt="csv")
    return session, wa, wb


def free_components(grid: np.ndarray) -> tuple[np.ndarray, int]:
    """4-connected components of the FREE cells (scipy's default structure is 4-connectivity)."""
    return ndimage.label(grid == FREE)


def cell_pixel_labels(frame: GridFrame, pixel_labels: np.ndarray) -> list[set[int]]:
    """Per flat grid cell: the set of non-zero pixel component labels of its pixels."""
    cells = frame.pixel_cells().ravel()
    lab = pixel_labels.ravel()
    keep = (cells >= 0) & (lab > 0)
    out: list[set[int]] = [set() for _ in range(frame.grid_size ** 2)]
    for c, label in np.unique(np.stack([cells[keep], lab[keep]], axis=1), axis=0):
        out[int(c)].add(int(label))
    return out


def assert_walls_survive(occ: np.ndarray, frame: GridFrame, grid: np.ndarray) -> dict[int, set[int]]:
    """Every 4-connected component of free grid cells covers free pixels of ONE 4-connected
    component of free map pixels. Returns grid component -> pixel components."""
    pix, _ = ndimage.label(occ == FREE)
    per_cell = cell_pixel_labels(frame, pix)
    comp, n = free_components(grid)
    flat = comp.ravel()
    out = {}
    for k in range(1, n + 1):
        labels = set().union(*(per_cell[c] for c in np.flatnonzero(flat == k)))
        assert len(labels) == 1, f"grid component {k} joins map rooms {sorted(labels)} through a wall"
        out[k] = labels
    return out


# =========================================================================== 1. crop and resample


def closed_rooms_map(room_px: int, shift: int, size: int = 200) -> tuple[np.ndarray, dict[str, tuple[int, int]]]:
    """A big free area (1-px outer wall) holding a closed rectangular room with 1-px walls and a
    closed diamond room whose 1-px walls are 8-connected diagonals (both orientations).
    ``shift`` moves both rooms by that many pixels (another phase against the grid blocks).
    Returns the map and a pixel inside each region ("outside", "room", "diamond")."""
    occ = np.full((size + 20, size + 20), UNKNOWN, np.int8)
    occ[10:size + 10, 10:size + 10] = OCCUPIED
    occ[11:size + 9, 11:size + 9] = FREE
    r0 = c0 = 30 + shift
    occ[r0:r0 + room_px + 2, c0:c0 + room_px + 2] = OCCUPIED
    occ[r0 + 1:r0 + room_px + 1, c0 + 1:c0 + room_px + 1] = FREE
    # diamond |dr| + |dc| == R: consecutive wall pixels touch only diagonally (an 8-connected wall)
    R, cr, cc = 36, 140 + shift, 140 + shift
    rr, cc_ = np.mgrid[0:occ.shape[0], 0:occ.shape[1]]
    d = np.abs(rr - cr) + np.abs(cc_ - cc)
    occ[d == R] = OCCUPIED
    where = {"outside": (size, 20), "room": (r0 + 1 + room_px // 2, c0 + 1 + room_px // 2), "diamond": (cr, cc)}
    return occ, where


@pytest.mark.parametrize("G, room_px", [(16, 40), (32, 24), (32, 60), (64, 12), (64, 40)])
@pytest.mark.parametrize("shift", [0, 1, 3])
def test_resample_keeps_one_pixel_walls_closed(G, room_px, shift):
    occ, where = closed_rooms_map(room_px, shift)
    frame = fit_frame(occ, RES, G, margin_m=0.3)
    assert frame.block > 1  # the case where pooling could open walls
    grid = frame.resample(occ)
    assert grid.shape == (G, G) and grid.dtype == np.int8
    assert set(np.unique(grid)) <= {FREE, OCCUPIED, UNKNOWN}
    joined = assert_walls_survive(occ, frame, grid)
    # the test is only meaningful when each region keeps free cells of its own
    pix, _ = ndimage.label(occ == FREE)
    covered = set().union(*joined.values())
    for name, (r, c) in where.items():
        assert occ[r, c] == FREE
        assert pix[r, c] in covered, f"{name}: no free grid cell left (G={G}, block={frame.block})"
    comp_of = {name: {k for k, v in joined.items() if pix[r, c] in v} for name, (r, c) in where.items()}
    assert not (comp_of["room"] & comp_of["outside"]) and not (comp_of["diamond"] & comp_of["outside"])


def test_diagonal_wall_is_only_8_connected():
    # the diamond's wall really is a 1-px diagonal: no two wall pixels share an edge, so only an
    # 8-connected wall keeps the 4-connected free pixels apart
    occ, where = closed_rooms_map(20, 0)
    d = np.zeros_like(occ, dtype=bool)
    rr, cc = np.mgrid[0:occ.shape[0], 0:occ.shape[1]]
    d[np.abs(rr - 140) + np.abs(cc - 140) == 36] = True
    horiz = d[:, 1:] & d[:, :-1]
    vert = d[1:, :] & d[:-1, :]
    assert not horiz.any() and not vert.any()
    pix, _ = ndimage.label(occ == FREE)
    assert pix[where["diamond"]] != pix[where["outside"]]  # closed at the pixel level


@pytest.mark.parametrize("G", [16, 32, 64])
@pytest.mark.parametrize("shift", [0, 2, 5])
def test_doorway_wider_than_two_blocks_stays_open_narrower_than_one_closes(G, shift):
    # two rooms (rows 11..188) split by a 1-px wall at col 120
    occ0 = np.full((200, 240), UNKNOWN, np.int8)
    occ0[10:190, 10:230] = OCCUPIED
    occ0[11:189, 11:229] = FREE
    occ0[11:189, 120] = OCCUPIED
    left, right = (100, 60), (100, 180)
    anchors = np.array([left, right])  # observations in both rooms: both are the home
    frame = fit_frame(occ0, RES, G, 0.3, anchors)
    b = frame.block
    assert b > 1
    for width, open_ in ((2 * b + 1, True), (b - 1, False)):
        occ = occ0.copy()
        if width > 0:
            occ[40 + shift:40 + shift + width, 120] = FREE
        assert fit_frame(occ, RES, G, 0.3, anchors) == frame  # the door does not move the crop
        grid = frame.resample(occ)
        comp, _ = free_components(grid)
        cl = frame.cells_of_pixels([left[0], right[0]], [left[1], right[1]])
        a, c = comp.ravel()[cl]
        assert a > 0 and c > 0
        assert (a == c) == open_, f"door of {width} px with block {b}: expected {'open' if open_ else 'closed'}"
        if open_:
            assert_walls_survive(occ, frame, grid)  # trivially one component, but no spurious one


@pytest.mark.parametrize("G", [32, 64])
def test_real_map_room1dk5_is_one_home_with_walls(G):
    from spcomapgan.ros.mapserver import read_map
    from spcomapgan.sessions.session import read_session

    root = shared_dataset("spcomapping_sigverse")
    m = read_map(root / "map" / "room1dk5.yaml")
    s = read_session(root / "room1dk5")
    xy = np.vstack([s.image_xy, s.word_xy])
    assert m.contains(xy).all()
    anchors = np.stack(m.world_to_pixel(xy), axis=1)
    frame = fit_frame(m.occupancy, m.resolution, G, 0.3, anchors)
    grid = frame.resample(m.occupancy)
    assert (grid == OCCUPIED).sum() > 0
    img = place_observations(s.image_xy, m, frame, grid, 0.5, lambda i: s.where("image", i))
    wrd = place_observations(s.word_xy, m, frame, grid, 0.5, lambda i: s.where("word", i))
    cells = np.concatenate([img.cells, wrd.cells])
    cells = cells[cells >= 0]
    assert cells.size > 0.9 * len(xy)
    comp, _ = free_components(grid)
    on = np.unique(comp.ravel()[cells])
    assert on.size == 1 and on[0] > 0, f"observations lie in {on.size} free components at G={G}"
    # the crop holds every observation and every pixel of the home
    assert (frame.cells_of_pixels(anchors[:, 0], anchors[:, 1]) >= 0).all()
    # walls of the map stay walls: no free grid component covers two sides of a wall
    assert_walls_survive(m.occupancy, frame, grid)


def test_fit_frame_geometry_components_and_anchors():
    occ = np.full((100, 100), UNKNOWN, np.int8)
    occ[10:60, 10:50] = FREE  # big component: rows 10..59, cols 10..49
    occ[80:90, 80:95] = FREE  # small component
    G = 16
    f = fit_frame(occ, RES, G, margin_m=0.2)
    margin = math.ceil(0.2 / RES)
    side = max(50, 40) + 2 * margin
    assert f.block == math.ceil(side / G) and f.grid_size == G and f.map_shape == (100, 100)
    assert f.cell_m == pytest.approx(f.block * RES) and f.side_px == f.block * G
    rows, cols = np.nonzero(occ[:70, :70] == FREE)
    assert (f.cells_of_pixels(rows, cols) >= 0).all()  # the largest component when no anchor
    assert f.cells_of_pixels([85], [90])[0] == -1  # the small component is left out
    # the crop is centred on the home (rows 10..59, cols 10..49)
    assert abs((f.row0 + f.side_px / 2) - 35) <= 1 and abs((f.col0 + f.side_px / 2) - 30) <= 1
    # the margin lies inside the crop
    assert (f.cells_of_pixels([10 - margin, 59 + margin], [10 - margin, 49 + margin]) >= 0).all()
    # an anchor in the small component chooses it
    g = fit_frame(occ, RES, G, margin_m=0.0, anchor_pixels=np.array([[85, 90]]))
    assert g.block == 1 and (g.cells_of_pixels([80, 89], [80, 94]) >= 0).all()
    # an anchor on a wall pixel next to the small component counts for it
    occ2 = occ.copy()
    occ2[79, 80:95] = OCCUPIED
    h = fit_frame(occ2, RES, G, margin_m=0.0, anchor_pixels=np.array([[79, 85]]))
    assert (h.cells_of_pixels([80, 89], [80, 94]) >= 0).all() and h.block == 1
    # anchors off the map are ignored (largest component again)
    assert fit_frame(occ, RES, G, 0.2, np.array([[-5, 500]])) == f


def test_fit_frame_rejects_bad_input():
    occ = np.full((20, 20), FREE, np.int8)
    with pytest.raises(ValueError, match="no free cell"):
        fit_frame(np.full((20, 20), OCCUPIED, np.int8), RES, 16)
    with pytest.raises(ValueError, match="grid_size"):
        fit_frame(occ, RES, 1)
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="margin_m"):
            fit_frame(occ, RES, 16, margin_m=bad)
    with pytest.raises(ValueError, match=r"\(H, W\)"):
        fit_frame(np.zeros((2, 20, 20), np.int8), RES, 16)


def test_crop_beyond_the_map_is_unknown_and_cells_are_consistent():
    occ = np.full((10, 10), FREE, np.int8)
    f = GridFrame(row0=-4, col0=-2, block=3, grid_size=6, map_shape=(10, 10), resolution=RES)
    crop = f.crop(occ, UNKNOWN)
    assert crop.shape == (18, 18)
    assert (crop[:4] == UNKNOWN).all() and (crop[:, :2] == UNKNOWN).all() and (crop[14:] == UNKNOWN).all()
    assert (crop[4:14, 2:12] == FREE).all() and (crop[4:14, 12:] == UNKNOWN).all()
    grid = f.resample(occ)
    # cell (0, 0) covers map rows -4..-2: all unknown; cell (2, 1) covers rows 2..4, cols 1..3: all free
    assert grid[0, 0] == UNKNOWN and grid[2, 1] == FREE
    # mixed cells: FREE when at least as many free as unknown pixels
    # cell (1, 0): rows -1..1, cols -2..0 -> free pixels rows 0..1 x col 0 = 2 of 9 -> unknown
    assert grid[1, 0] == UNKNOWN
    # cell (1, 1): rows -1..1, cols 1..3 -> 6 free of 9 -> free
    assert grid[1, 1] == FREE
    pc = f.pixel_cells()
    assert pc.shape == (10, 10) and pc[0, 0] == 1 * 6 + 0 and pc[9, 9] == ((9 + 4) // 3) * 6 + (9 + 2) // 3


# =========================================================================== observations


def test_place_observations_off_map_snap_and_drop():
    m = two_room_map()
    frame = fit_frame(m.occupancy, m.resolution, 32, 0.3)
    grid = frame.resample(m.occupancy)
    where = lambda i: f"obs.csv row {i + 2}"  # noqa: E731
    xmin, xmax, ymin, ymax = m.bounds()
    with pytest.raises(ValueError) as exc:
        place_observations(np.array([[0.5, 0.5], [xmax + 3.0, 0.0], [xmin - 9, 0]]), m, frame, grid, 0.5, where)
    msg = str(exc.value)
    assert "obs.csv row 3" in msg and "off the map" in msg and "two_rooms.yaml" in msg and "1 more" in msg

    free_xy = xy_of(m, [30], [30])
    wall_xy = xy_of(m, [30], [60])  # on the inner wall: its cell is occupied, free cells 1 block away
    far_xy = xy_of(m, [1], [1])  # unknown corner, > 0.5 m from any free cell
    p = place_observations(np.vstack([free_xy, wall_xy, far_xy]), m, frame, grid, 0.5, where)
    assert p.cells.dtype == np.int64
    r, c = m.world_to_pixel(free_xy)
    assert p.cells[0] == frame.cells_of_pixels(r, c)[0] and not p.snapped[0]
    assert grid.reshape(-1)[p.cells[1]] == FREE and p.snapped[1]
    assert p.cells[2] == -1 and not p.snapped[2] and p.n_dropped == 1
    # with a zero radius the wall observation is dropped too
    q = place_observations(wall_xy, m, frame, grid, 0.0, where)
    assert q.cells[0] == -1
    assert place_observations(np.zeros((0, 2)), m, frame, grid, 0.5, where).cells.size == 0


def test_session_counts_skips_dropped_and_empty_rows():
    feats = np.array([[0.5, 0.5], [0.0, 0.0], [1.0, 0.0], [0.2, 0.8]])
    F, S, observed, vocab = session_counts([0, 1, -1, 3], feats, [3, 2, -1], ["the kitchen", "Sink", "bath"], 2,
                                           count_scale=10)
    assert vocab == ["kitchen", "sink"]  # "the" is a stop word, "bath" was dropped
    assert F.shape == (4, 2) and S.shape == (4, 2)
    assert F[0].tolist() == [5, 5] and F[1].sum() == 0 and F[2].sum() == 0 and F[3].tolist() == [2, 8]
    assert S[3].tolist() == [1, 0] and S[2].tolist() == [0, 1]
    assert observed.tolist() == [True, False, True, True]
    with pytest.raises(ValueError, match="no utterance"):
        session_counts([0], feats[:1], [-1], ["kitchen"], 2)
    with pytest.raises(ValueError, match="no word"):
        session_counts([0], feats[:1], [0], ["the and of"], 2)


# =========================================================================== back to the map


@pytest.mark.parametrize("G", [16, 32, 64])
def test_full_resolution_source_labels_free_pixels_of_their_own_room(G):
    m = two_room_map(door=(60, 72))
    occ = m.occupancy
    frame = fit_frame(occ, RES, G, 0.3)
    grid = frame.resample(occ)
    src = full_resolution_source(frame, occ, grid)
    assert src.shape == occ.shape and src.dtype == np.int32
    # labels only on free pixels; every free pixel of the crop gets one
    assert (occ[src >= 0] == FREE).all()
    in_crop = frame.pixel_cells() >= 0
    assert (src[(occ == FREE) & in_crop] >= 0).all()
    # the source of a pixel is a free grid cell
    assert (grid.reshape(-1)[src[src >= 0]] == FREE).all()
    # ... whose pixels lie in the pixel's own room: with the door closed, left stays left
    closed = two_room_map(door=None).occupancy
    gclosed = frame.resample(closed)
    sc = full_resolution_source(frame, closed, gclosed)
    pix, n = ndimage.label(closed == FREE)
    assert n == 2
    per_cell = cell_pixel_labels(frame, pix)
    rr, cc = np.nonzero(sc >= 0)
    own = pix[rr, cc]
    of_cell = [per_cell[k] for k in sc[rr, cc]]
    bad = [i for i, (o, s) in enumerate(zip(own, of_cell)) if s != {int(o)}]
    assert not bad, f"{len(bad)} pixels take a grid cell of the other room (first at {rr[bad[0]], cc[bad[0]]})"


# =========================================================================== 5. aliases


def test_class_place_words_aliases_and_fallback():
    out = class_place_words(CLASSES, {"toilet": ["Restroom", " WC "], "living_room": "lounge", "garage": ["car"]})
    assert out[CLASSES.index("toilet")] == ["restroom", "wc"]
    assert out[CLASSES.index("living_room")] == ["lounge"]
    assert out[CLASSES.index("kitchen")] == ["kitchen"]  # not listed: its name's tokens
    none = class_place_words(CLASSES, None)
    assert none == class_place_words(CLASSES, {})
    assert none[CLASSES.index("living_room")] == ["living"] and none[CLASSES.index("toilet")] == ["toilet"]
    assert "restroom" not in sum(none, []) and "lounge" not in sum(none, [])
    for bad in ([], [""], ["ok", "  "]):
        with pytest.raises(ValueError, match="non-empty"):
            class_place_words(CLASSES, {"toilet": bad})


@pytest.mark.parametrize("method", ["spcomapping", "spcoa"])
@pytest.mark.parametrize("seed", [0, 1])
def test_aliases_name_the_rooms_with_the_words_said_there(smoke_generator, method, seed):
    gen, classes = smoke_generator
    infer, scfg = smoke_cfg()
    m = two_room_map()
    s, wa, wb = two_room_session(m)
    aliases = {"toilet": ["restroom"], "living_room": ["lounge"]}
    smap = build_semantic_map(s, m, gen, classes, method, infer, dict(scfg, aliases=aliases), seed)
    assert sorted(smap.vocabulary) == ["lounge", "restroom"]
    assert smap.place_words[classes.index("toilet")] == ["restroom"]
    assert set(smap.place_names_at(wa)) == {"restroom"}
    assert set(smap.place_names_at(wb)) == {"lounge"}
    # ... and the classes behind those names are the aliased ones
    rows, cols = m.world_to_pixel(np.vstack([wa, wb]))
    lab = smap.labels[rows, cols]
    assert set(lab[: len(wa)]) == {classes.index("toilet")} and set(lab[len(wa):]) == {classes.index("living_room")}
    # without aliases the words are no class's place words: nothing is named
    plain = build_semantic_map(s, m, gen, classes, method, infer, dict(scfg, aliases={}), seed)
    assert set(plain.place_names_at(np.vstack([wa, wb]))) == {""}
    assert (plain.labels == NO_LABEL).all()
    # word distributions do not depend on the aliases
    assert np.allclose(plain.word_probs, smap.word_probs)


def test_regions_and_outputs_of_a_map_without_labels(smoke_generator, tmp_path):
    gen, classes = smoke_generator
    infer, scfg = smoke_cfg()
    m = two_room_map()
    s, wa, wb = two_room_session(m)
    plain = build_semantic_map(s, m, gen, classes, "spcoa", infer, dict(scfg, aliases={}), 0)
    assert (plain.cell_labels < 0).all()  # nothing said is a place word of a class
    region, rows = plain.regions()
    assert rows == [] and (region == -1).all()
    write_outputs(tmp_path, plain, "no labels")
    assert SemanticMap.load(tmp_path).words_at(wa, top=1)[0][0][0] == "restroom"


# =========================================================================== the result


@pytest.fixture(scope="module")
def two_room_smap(smoke_generator):
    gen, classes = smoke_generator
    infer, scfg = smoke_cfg()
    m = two_room_map()
    s, wa, wb = two_room_session(m)
    smap = build_semantic_map(s, m, gen, classes, "spcomapping", infer,
                              dict(scfg, aliases={"toilet": ["restroom"], "living_room": ["lounge"]}), 0)
    return smap, m, wa, wb


def test_semantic_map_invariants(two_room_smap):
    smap, m, wa, wb = two_room_smap
    G = smap.frame.grid_size
    assert smap.cell_labels.shape == (G * G,) and smap.word_probs.shape == (G * G, len(smap.vocabulary))
    free = smap.grid_occupancy.reshape(-1) == FREE
    assert np.allclose(smap.word_probs[free].sum(axis=1), 1.0, atol=1e-5)
    assert (smap.word_probs[~free] == 0).all() and (smap.cell_labels[~free] == NO_LABEL).all()
    from spcomapgan.sessions.mapping import session_infer_config

    # entropy of the concept posterior, in nats; the session's settings are merged over infer's
    n_concepts = session_infer_config(*smoke_cfg())["spcomapping"]["n_concepts"]
    assert ((smap.cell_entropy >= 0) & (smap.cell_entropy <= math.log(n_concepts) + 1e-6)).all()
    lab = smap.labels
    assert (m.occupancy[lab >= 0] == FREE).all() and lab.max() < len(smap.class_names)
    ent = smap.entropy
    assert np.isnan(ent[smap.source < 0]).all() and np.isfinite(ent[smap.source >= 0]).all()
    # queries
    ans = smap.words_at(np.vstack([wa, wb]), top=2)
    assert [a[0][0] for a in ans] == ["restroom"] * len(wa) + ["lounge"] * len(wb)
    for a in ans:
        assert a[0][1] >= a[1][1] and len({w for w, _ in a}) == 2
    with pytest.raises(ValueError, match="top"):
        smap.words_at(wa, top=3)
    with pytest.raises(ValueError, match="row 1.*off the map"):
        smap.words_at(np.array([[100.0, 0.0]]), top=1, where=lambda i: f"row {i + 1}")
    with pytest.raises(ValueError, match="finite"):
        smap.words_at(np.array([[np.nan, 0.0]]), top=1)
    assert smap.word_index(" LOUNGE ") == smap.vocabulary.index("lounge")
    with pytest.raises(KeyError, match="restroom"):
        smap.word_index("kitchen")


def test_regions_partition_the_labelled_pixels(two_room_smap):
    smap, m, wa, wb = two_room_smap
    region, rows = smap.regions()
    lab = smap.labels
    assert ((region > 0) == (lab >= 0)).all()
    ids = [r["region"] for r in rows]
    assert ids == list(range(1, len(rows) + 1))
    areas = [r["area_m2"] for r in rows]
    assert areas == sorted(areas, reverse=True)
    assert sum(areas) == pytest.approx((lab >= 0).sum() * RES ** 2)
    for r in rows:
        px = region == r["region"]
        assert r["area_m2"] == pytest.approx(px.sum() * RES ** 2)
        assert set(np.unique(lab[px])) == {r["class_index"]}
        rr, cc = np.nonzero(px)
        c = m.pixel_to_world(rr, cc).mean(axis=0)
        assert (r["centroid_x"], r["centroid_y"]) == pytest.approx(tuple(c))
        ps = [p for _, p in r["words"]]
        assert ps == sorted(ps, reverse=True) and sum(ps) == pytest.approx(1.0, abs=1e-5)
        # a region is one 4-connected piece
        assert ndimage.label(px)[1] == 1
    # the two rooms are two regions named after the words said there
    names = {r["place_name"] for r in rows if r["area_m2"] > 1.0}
    assert names == {"restroom", "lounge"}


def test_save_load_round_trip(two_room_smap, tmp_path):
    smap, m, wa, wb = two_room_smap
    paths = write_outputs(tmp_path, smap, "two rooms")
    assert all(p.is_file() for p in paths)
    back = SemanticMap.load(tmp_path)
    for name in ("occupancy", "source", "cell_labels", "cell_entropy", "word_probs", "grid_occupancy"):
        assert np.array_equal(getattr(back, name), getattr(smap, name)), name
    assert back.cell_names.tolist() == smap.cell_names.tolist()
    assert back.frame == smap.frame and back.vocabulary == smap.vocabulary and back.class_names == smap.class_names
    assert back.place_words == smap.place_words and back.origin == smap.origin and back.resolution == smap.resolution
    xy = np.vstack([wa, wb, xy_of(m, [1, 30], [1, 60])])
    assert back.words_at(xy, top=2) == smap.words_at(xy, top=2)
    assert back.place_names_at(xy).tolist() == smap.place_names_at(xy).tolist()
    a, b = back.regions(), smap.regions()
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    # where_word on the saved map
    path, chosen = where_word(tmp_path, "Restroom")
    assert path == tmp_path / "where_restroom.png" and path.is_file()
    assert chosen and chosen[0]["place_name"] == "restroom"
    assert chosen[0]["centroid_x"] < m.pixel_to_world([0], [60])[0, 0]  # the left room
    ps = [r["p"] for r in chosen]
    assert ps == sorted(ps, reverse=True) and all(p >= 0.5 * ps[0] for p in ps)
    with pytest.raises(KeyError, match="lounge"):
        where_word(tmp_path, "kitchen")
    # a folder without a map, and a broken npz
    with pytest.raises(FileNotFoundError, match="semantic_map.npz"):
        SemanticMap.load(tmp_path / "nothing")
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "semantic_map.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a readable semantic map"):
        SemanticMap.load(tmp_path / "broken")


# =========================================================================== 7. realspace


def test_nearest_utterance_euclidean_crosses_walls_geodesic_does_not():
    from spcomapgan.sessions.realspace import (
        nearest_utterance,
        nearest_utterance_geodesic,
    )

    m = two_room_map(door=(60, 72))
    train_xy = xy_of(m, [30, 30], [10, 64])  # kitchen far left in the left room, bedroom just past the wall
    words = np.array(["kitchen", "bedroom"], dtype=object)
    query = xy_of(m, [30, 40, 70], [56, 100, 62])  # left room by the wall; right room; right room by the door
    eu = nearest_utterance(train_xy, words, query)
    geo = nearest_utterance_geodesic(m, train_xy, words, query)
    assert eu.tolist() == ["bedroom", "bedroom", "bedroom"]
    assert geo.tolist() == ["kitchen", "bedroom", "bedroom"]
    # with the door closed the right room is unreachable from the kitchen; the left room too from the bedroom
    closed = two_room_map(door=None)
    assert nearest_utterance_geodesic(closed, train_xy, words, query).tolist() == ["kitchen", "bedroom", "bedroom"]
    # a sealed room without utterances falls back to Euclidean
    only_kitchen = nearest_utterance_geodesic(closed, train_xy[:1], words[:1], query)
    assert only_kitchen.tolist() == ["kitchen"] * 3
    # no training utterance: empty answers
    assert nearest_utterance(np.zeros((0, 2)), np.array([]), query).tolist() == ["", "", ""]
    assert nearest_utterance_geodesic(m, np.zeros((0, 2)), np.array([]), query).tolist() == ["", "", ""]


def test_place_utterances_filters_whole_place_names_and_trials():
    from spcomapgan.sessions.realspace import place_utterances

    m = two_room_map()
    s, _, _ = two_room_session(m, left_word="Kitchen", right_word="the bedroom")
    xy, words = place_utterances(s, ["kitchen", "bedroom"])
    assert words.tolist() == ["kitchen"] * 8  # "the bedroom" is not a whole place name
    xy1, w1 = place_utterances(s, ["kitchen"], trials=[1])
    assert len(w1) == 4 and np.array_equal(xy1, s.word_xy[np.flatnonzero(s.word_trial[:8] == 1)])


@pytest.fixture(scope="module")
def room1ldk4():
    from spcomapgan.ros.mapserver import read_map
    from spcomapgan.sessions.session import read_session

    root = shared_dataset("spcomapping_sigverse")
    return read_session(root / "room1ldk4"), read_map(root / "map" / "room1ldk4.yaml")


def test_leave_one_trial_out_room1ldk4(room1ldk4, smoke_generator):
    from spcomapgan.sessions.realspace import (
        BASELINE_EUCLIDEAN,
        BASELINE_GEODESIC,
        MethodSpec,
        leave_one_trial_out,
        markdown_table,
        summarise,
    )

    session, occ_map = room1ldk4
    gen, classes = smoke_generator
    infer, scfg = smoke_cfg()
    specs = [MethodSpec(m, m, "smoke") for m in SAMPLERS]
    df = leave_one_trial_out(session, occ_map, {"smoke": (gen, classes)}, specs, infer, scfg, [0], home="room1ldk4",
                             progress=False)
    assert session.trials == [0, 1, 2]
    expected = {BASELINE_EUCLIDEAN, BASELINE_GEODESIC, *SAMPLERS}
    names = set(scfg["eval_place_names"])
    for held in session.trials:
        part = df[df["held_out"] == held]
        assert set(part["method"]) == expected and len(part) == len(expected)
        n_true = sum(1 for w, t in zip(session.utterances, session.word_trial) if t == held and w.lower() in names)
        assert (part["n"] == n_true).all() and n_true > 0
    assert ((df["accuracy"] >= 0) & (df["accuracy"] <= 1)).all()
    assert ((df["correct"] >= 0) & (df["correct"] <= df["n"])).all()
    assert np.allclose(df["accuracy"], df["correct"] / df["n"])
    # far utterances: a subset, scored the same way; the baselines' rows agree on it for each fold
    assert ((df["n_far"] >= 0) & (df["n_far"] <= df["n"])).all()
    assert ((df["correct_far"] >= 0) & (df["correct_far"] <= df["n_far"])).all()
    assert df.groupby("held_out")["n_far"].nunique().eq(1).all()
    from spcomapgan.sessions.realspace import far_from_training, place_utterances as pu

    held_xy, _ = pu(session, scfg["eval_place_names"], [0])
    rest = session.select_trials([1, 2])
    far = far_from_training(rest, held_xy, 0.5)
    d = np.sqrt(((held_xy[:, None] - rest.word_xy[None]) ** 2).sum(-1)).min(axis=1)
    np.testing.assert_array_equal(far, d >= 0.5)
    assert int(df[df["held_out"] == 0]["n_far"].iloc[0]) == int(far.sum())
    assert set(df.loc[df["method"].isin([BASELINE_EUCLIDEAN, BASELINE_GEODESIC]), "seed"]) == {-1}
    assert set(df.loc[df["method"].isin(list(SAMPLERS)), "seed"]) == {0}
    # baselines are deterministic: the same rows again (a run without methods)
    again = leave_one_trial_out(session, occ_map, {}, [], infer, scfg, [0], home="room1ldk4", progress=False)
    base = df[df["method"].isin([BASELINE_EUCLIDEAN, BASELINE_GEODESIC])].reset_index(drop=True)
    assert again.equals(base)
    # hits: one character per scored utterance, its count the row's
    assert (df["hits"].str.len() == df["n"]).all() and (df["hits"].str.count("1") == df["correct"]).all()
    summary = summarise(df)
    assert set(summary["method"]) == expected
    base_acc = float(summary.loc[summary["method"] == BASELINE_EUCLIDEAN, "accuracy"].iloc[0])
    for r in summary.itertuples(index=False):
        if r.method == BASELINE_EUCLIDEAN:
            assert np.isnan(r.vs_nearest)
        else:
            assert r.vs_nearest == pytest.approx(r.accuracy - base_acc)
            assert r.vs_nearest_lo <= r.vs_nearest <= r.vs_nearest_hi
    assert "− nearest utterance (95 % interval)" in markdown_table(summary)
    assert ((summary["accuracy"] >= 0) & (summary["accuracy"] <= 1)).all()
    assert "acc_room1ldk4" in summary.columns and "room1ldk4" in markdown_table(summary)
    assert ((summary["accuracy_far"] >= 0) & (summary["accuracy_far"] <= 1)).all()
    assert "far (>= 0.5 m)" in markdown_table(summary)
    with pytest.raises(ValueError, match="2 trials"):
        leave_one_trial_out(session.select_trials([0]), occ_map, {}, [], infer, scfg, [0], progress=False)


def test_paired_difference_resamples_the_same_utterances():
    import pandas as pd

    from spcomapgan.sessions.realspace import BASELINE_EUCLIDEAN, markdown_table, paired_difference, summarise

    def row(method, seed, held, hits):
        return {"home": "h", "held_out": held, "method": method, "seed": seed, "n": len(hits),
                "correct": hits.count("1"), "accuracy": hits.count("1") / len(hits), "n_far": 0, "correct_far": 0,
                "hits": hits}

    # the baseline right on 10 of 20; the method right on the same 10 and 5 more in one seed, 0 more in the other
    base = ["1" * 5 + "0" * 5, "1" * 5 + "0" * 5]
    rows = [row(BASELINE_EUCLIDEAN, -1, h, base[h]) for h in (0, 1)]
    rows += [row("map", 0, 0, "1" * 10), row("map", 0, 1, base[1])]
    rows += [row("map", 1, 0, base[0]), row("map", 1, 1, base[1])]
    per_run = pd.DataFrame(rows)
    diff, lo, hi = paired_difference(per_run, "map")
    assert diff == pytest.approx(2.5 / 20)  # 5 more in one of two seeds, over 20 utterances
    assert 0.0 <= lo < diff < hi <= 0.25  # never below 0: the method never loses an utterance
    assert paired_difference(per_run, "map") == (diff, lo, hi)  # the same resamples
    assert paired_difference(per_run, BASELINE_EUCLIDEAN) == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="no rows of 'mrf'"):
        paired_difference(per_run, "mrf")
    table = markdown_table(summarise(per_run))
    assert f"| {diff:+.3f} [{lo:+.3f}, {hi:+.3f}] |" in table and "| — |" in table
    # rows without hits (an older per-run file): no such column
    assert "vs_nearest" not in summarise(per_run.drop(columns="hits")).columns


def test_clear_small_obstacles_frees_blobs_below_the_area_and_keeps_walls():
    from spcomapgan.sessions.occupancy import clear_small_obstacles

    occ = two_room_occupancy()
    occ[20:22, 20:22] = OCCUPIED  # a 2x2 speck
    occ[30, 30] = occ[31, 31] = occ[32, 32] = OCCUPIED  # a diagonal chain: one blob of 3 (8-connected)
    occ[40:46, 80:86] = OCCUPIED  # a 6x6 table
    res = 0.1
    got = clear_small_obstacles(occ, res, 0.05)  # below 5 pixels of 0.01 m²
    assert (got[20:22, 20:22] == FREE).all() and (got[30:33, 30:33].diagonal() == FREE).all()
    assert (got[40:46, 80:86] == OCCUPIED).all()
    assert np.array_equal(got[5:75, 60], occ[5:75, 60]) and (got == OCCUPIED).sum() > 300  # walls kept
    bigger = clear_small_obstacles(occ, res, 0.5)
    assert (bigger[40:46, 80:86] == FREE).all() and (bigger[5, 5:115] == OCCUPIED).all()
    assert np.array_equal(clear_small_obstacles(occ, res, 0.0), occ)
    assert got is not occ and (occ[20:22, 20:22] == OCCUPIED).all()  # a copy
    assert np.array_equal(got == UNKNOWN, occ == UNKNOWN)  # unknown stays unknown
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="max_area_m2"):
            clear_small_obstacles(occ, res, bad)


def test_map_session_clears_small_obstacles_only_in_the_generators_grid(smoke_generator):
    gen, classes = smoke_generator
    infer, scfg = smoke_cfg()
    occ = two_room_occupancy()
    occ[20:26, 20:26] = OCCUPIED  # furniture in the left room
    m = OccupancyMap(occ, RES, (-1.0, -2.0, 0.0), "furnished.yaml")
    s, _, _ = two_room_session(m)
    plain = build_semantic_map(s, m, gen, classes, "spcoa", infer, scfg, 0)
    cleared = build_semantic_map(s, m, gen, classes, "spcoa", infer, dict(scfg, clear_obstacles_m2=0.5), 0)
    assert np.array_equal(plain.occupancy, cleared.occupancy)  # the map's own pixels are kept
    cells = cleared.frame.cells_of_pixels(np.arange(20, 26).repeat(6), np.tile(np.arange(20, 26), 6))
    assert (plain.grid_occupancy.reshape(-1)[cells] == OCCUPIED).any()
    assert (cleared.grid_occupancy.reshape(-1)[cells] == FREE).all()
    assert (cleared.grid_occupancy == OCCUPIED).sum() < (plain.grid_occupancy == OCCUPIED).sum()
