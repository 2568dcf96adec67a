"""Rasteriser invariants on hand-made plans and on the real samples."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import yaml
from conftest import ROOT, shared_dataset

from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.plans import Plan, PlanError, Room, segments
from spcomapgan.plans.homes_r2v import list_homes_r2v, read_homes_r2v
from spcomapgan.plans.houseexpo import list_houseexpo, read_houseexpo
from spcomapgan.raster.rasterise import rasterise_plan

CLASSES = ["living_room", "kitchen", "bedroom"]


def rect(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def box_walls(x0, y0, x1, y1):
    return [[[x0, y0], [x1, y0]], [[x1, y0], [x1, y1]], [[x1, y1], [x0, y1]], [[x0, y1], [x0, y0]]]


def two_room_plan(door=True, seeds=False) -> Plan:
    """A 10 m x 5 m home split by a wall at x = 5 with a door in it; an entrance door on the left."""
    walls = box_walls(0, 0, 10, 5) + [[[5, 0], [5, 5]]]
    doors = [[[5, 2], [5, 3]], [[0, 2], [0, 3]]] if door else []
    if seeds:
        rooms = [Room("living_room", seed=np.array([1.0, 1.0])), Room("bedroom", seed=np.array([8.0, 4.0]))]
    else:
        rooms = [Room("living_room", polygon=rect(0, 0, 5, 5)), Room("bedroom", polygon=rect(5, 0, 10, 5))]
    return Plan("two_rooms", "test", outline=None if seeds else rect(0, 0, 10, 5), walls=segments(walls),
                doors=segments(doors), rooms=rooms, wall_thickness=0.1)


def components(mask: np.ndarray) -> int:
    return cv2.connectedComponents(mask.astype(np.uint8), connectivity=4)[0] - 1


def unknown_only_outside(occ: np.ndarray) -> bool:
    """Every unknown cell is 4-connected to the grid border through unknown cells."""
    n, comp = cv2.connectedComponents((occ == UNKNOWN).astype(np.uint8), connectivity=4)
    border = set(np.unique(np.concatenate([comp[0], comp[-1], comp[:, 0], comp[:, -1]]))) - {0}
    return set(np.unique(comp[occ == UNKNOWN])) <= border


@pytest.mark.parametrize("seeds", [False, True])
def test_two_rooms_invariants(seeds):
    r = rasterise_plan(two_room_plan(seeds=seeds), CLASSES, grid_size=32, margin_cells=2)
    occ, lab = r.occupancy, r.labels
    assert occ.shape == lab.shape == (32, 32) and occ.dtype == np.int8 and lab.dtype == np.int8
    assert np.all(occ[lab >= 0] == FREE), "labelled cells must be free"
    assert np.all(lab[occ != FREE] == NO_LABEL)
    assert components(occ == FREE) == 1, "free space is connected through the open door"
    assert unknown_only_outside(occ)
    # margin is outside the home; the wall columns are occupied except at doors
    assert np.all(occ[:2] == UNKNOWN) and np.all(occ[:, :2] == UNKNOWN)
    col = np.nonzero((occ == OCCUPIED).sum(axis=0) > 8)[0]
    assert len(col) >= 3  # left, middle and right walls
    opening = (occ[:, 16] == FREE).sum()
    assert 2 <= opening <= 4, "a 1 m door is about 2.8 cells wide"
    # two rooms, one label each, split at the wall
    assert set(np.unique(lab)) == {-1, 0, 2}
    left = lab[:, : 16][lab[:, :16] >= 0]
    right = lab[:, 17:][lab[:, 17:] >= 0]
    assert np.all(left == 0) and np.all(right == 2)
    assert r.metres_per_cell == pytest.approx(10 / 28)
    assert sorted(r.room_categories) == ["bedroom", "living_room"]


def test_doors_closed_for_partition_open_for_occupancy():
    r = rasterise_plan(two_room_plan(door=True, seeds=True), CLASSES, grid_size=32)
    door_cells = (r.occupancy == FREE) & (r.labels == NO_LABEL)
    assert door_cells.any(), "door cells are free but carry no room label"
    closed = rasterise_plan(two_room_plan(door=False, seeds=True), CLASSES, grid_size=32)
    assert components(closed.occupancy == FREE) == 2


def test_region_with_two_labels_split_by_nearest():
    plan = two_room_plan(seeds=True)
    plan.walls = segments(box_walls(0, 0, 10, 5))  # no middle wall: one region, two seeds
    plan.doors = segments([])
    r = rasterise_plan(plan, CLASSES, grid_size=32)
    lab = r.labels
    assert set(np.unique(lab[lab >= 0])) == {0, 2}
    assert lab[11, 5] == 0 and lab[21, 27] == 2


def test_aspect_kept_and_scale():
    plan = two_room_plan()
    r = rasterise_plan(plan, CLASSES, grid_size=64, margin_cells=4)
    rows = np.nonzero((r.occupancy != UNKNOWN).any(axis=1))[0]
    cols = np.nonzero((r.occupancy != UNKNOWN).any(axis=0))[0]
    width, height = np.ptp(cols) + 1, np.ptp(rows) + 1
    assert width == pytest.approx(56, abs=2)
    assert width / height == pytest.approx(2.0, rel=0.1)


def test_no_free_space_and_no_room_are_errors():
    plan = two_room_plan()
    plan.rooms = [Room("kitchen", polygon=rect(20, 20, 21, 21))]
    plan.walls = segments(box_walls(0, 0, 10, 5) + box_walls(20, 20, 21, 21))
    with pytest.raises(PlanError, match="no room label"):
        rasterise_plan(plan, CLASSES, grid_size=32)


def test_overlapping_boxes_smaller_wins():
    plan = Plan("overlap", "test", outline=rect(0, 0, 10, 10), walls=segments([]), doors=segments([]),
                rooms=[Room("living_room", polygon=rect(0, 0, 10, 10)), Room("kitchen", polygon=rect(2, 2, 4, 4))],
                outline_is_wall=True)
    r = rasterise_plan(plan, CLASSES, grid_size=32)
    assert (r.labels == 1).sum() > 0
    centre = r.labels[int(32 * 0.3), int(32 * 0.3)]
    assert centre == 1, "the smaller kitchen box wins where boxes overlap"


def test_deterministic():
    a = rasterise_plan(two_room_plan(seeds=True), CLASSES, 64)
    b = rasterise_plan(two_room_plan(seeds=True), CLASSES, 64)
    assert np.array_equal(a.occupancy, b.occupancy) and np.array_equal(a.labels, b.labels)


def _check_real(raster, require_connected: bool) -> None:
    occ, lab = raster.occupancy, raster.labels
    assert np.all(occ[lab >= 0] == FREE)
    assert unknown_only_outside(occ)
    assert (lab >= 0).any()
    if require_connected:
        assert components(occ == FREE) == 1


def test_homes_r2v_rasterises():
    root = shared_dataset("homes_r2v")
    cfg = yaml.safe_load((ROOT / "conf/plans/homes_r2v.yaml").read_text())
    files = list_homes_r2v(root)[::10]
    labelled, n, bad = 0.0, 0, 0
    for f in files:
        try:
            plan = read_homes_r2v(f, root, cfg["category_map"], cfg["icons"], cfg["door_width_m"])
            r = rasterise_plan(plan, cfg["classes"], 64)
        except PlanError:
            bad += 1
            continue
        _check_real(r, require_connected=False)
        labelled += (r.labels >= 0).sum() / (r.occupancy == FREE).sum()
        n += 1
    assert bad <= 0.05 * len(files), f"{bad} of {len(files)} real plans rejected"
    assert labelled / n > 0.8, "most free cells of HOME'S plans lie in a labelled room"


def test_houseexpo_rasterises():
    root = shared_dataset("houseexpo_samples")
    cfg = yaml.safe_load((ROOT / "conf/plans/houseexpo.yaml").read_text())
    for f in list_houseexpo(root):
        plan = read_houseexpo(f, root, cfg["category_map"])
        r = rasterise_plan(plan, cfg["classes"], 64)
        _check_real(r, require_connected=False)
        assert (r.occupancy == OCCUPIED).any()
