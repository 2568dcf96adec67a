from collections import deque

import numpy as np
import pytest

from spcomapgan.completion.baselines import (
    nearest_neighbour,
    predict_batch,
    wall_aware_nearest,
)
from spcomapgan.core.geodesic import geodesic_distance, geodesic_fields
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN

# ------------------------------------------------------------------ references (slow, obvious)


def ref_geodesic(free, sources):
    """Plain-Python BFS, 4-connected."""
    G0, G1 = free.shape
    dist = np.full(free.shape, -1, int)
    q = deque()
    for r, c in zip(*np.nonzero(sources & free)):
        dist[r, c] = 0
        q.append((r, c))
    while q:
        r, c = q.popleft()
        for a, b in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= a < G0 and 0 <= b < G1 and free[a, b] and dist[a, b] < 0:
                dist[a, b] = dist[r, c] + 1
                q.append((a, b))
    return dist


def ref_wall_aware(occ, cond):
    """Per-seed BFS; nearest seed, ties to the lowest label; unreachable -> Euclidean distance."""
    free = occ == FREE
    seeds = list(zip(*np.nonzero(free & (cond >= 0))))
    out = np.full(occ.shape, NO_LABEL, int)
    if not seeds:
        return out
    dists = np.stack([ref_geodesic(free, np.eye(1, occ.size, r * occ.shape[1] + c, dtype=bool).reshape(occ.shape)) for r, c in seeds])
    labs = np.array([cond[r, c] for r, c in seeds])
    for r, c in zip(*np.nonzero(free)):
        d = dists[:, r, c]
        ok = d >= 0
        if ok.any():
            best = d[ok].min()
            out[r, c] = labs[ok & (d == best)].min()
    return out


# ------------------------------------------------------------------ hand-made grids


def wall_grid():
    """10x10 free grid, wall in column 5 for rows 0..8, door at (9, 5).

    Seed class 0 at (0, 4) (left, close to the wall), seed class 1 at (0, 9) (right).
    """
    occ = np.full((10, 10), FREE, np.int8)
    occ[0:9, 5] = OCCUPIED
    cond = np.full((10, 10), NO_LABEL, np.int8)
    cond[0, 4] = 0
    cond[0, 9] = 1
    return occ, cond


def test_euclidean_crosses_the_wall():
    occ, cond = wall_grid()
    nn = nearest_neighbour(occ, cond)
    assert nn.dtype == np.int8
    assert nn[0, 6] == 0  # Euclidean: 2 to (0,4), 3 to (0,9)
    assert nn[1, 6] == 0
    assert nn[0, 8] == 1
    assert np.all(nn[:, :5] == 0)
    assert nn[0, 5] == NO_LABEL  # wall


def test_wall_aware_stays_on_its_side():
    occ, cond = wall_grid()
    wa = wall_aware_nearest(occ, cond)
    assert wa.dtype == np.int8
    assert wa[0, 6] == 1 and wa[1, 6] == 1  # the wall blocks the near seed
    assert np.all(wa[:, :5] == 0)  # left side: only reachable from 0 first
    assert np.all(wa[0:9, 5] == NO_LABEL)
    # right side cell (r, c): d_1 = r + 9 - c, d_0 = 10 + (9 - r) + (c - 5) -> 1 iff r - c < 2.5
    for r in range(10):
        for c in range(6, 10):
            assert wa[r, c] == (1 if r - c < 2.5 else 0), (r, c)
    assert wa[9, 5] == 0  # door: 10 vs 13
    np.testing.assert_array_equal(wa, ref_wall_aware(occ, cond))


def test_ties_go_to_lowest_label():
    occ = np.full((1, 5), FREE, np.int8)
    cond = np.array([[3, -1, -1, -1, 1]], np.int8)
    np.testing.assert_array_equal(wall_aware_nearest(occ, cond), [[3, 3, 1, 1, 1]])
    cond = np.array([[1, -1, -1, -1, 3]], np.int8)
    np.testing.assert_array_equal(wall_aware_nearest(occ, cond), [[1, 1, 1, 3, 3]])
    # a tie that only appears two steps on: both paths around a block are equally long
    occ = np.full((3, 3), FREE, np.int8)
    occ[1, 1] = OCCUPIED
    cond = np.full((3, 3), NO_LABEL, np.int8)
    cond[0, 1] = 2
    cond[1, 0] = 4
    cond[1, 2] = 0
    wa = wall_aware_nearest(occ, cond)
    assert wa[0, 0] == 2 and wa[0, 2] == 0 and wa[2, 0] == 4 and wa[2, 2] == 0
    assert wa[2, 1] == 0  # 2 steps from both 4 and 0
    np.testing.assert_array_equal(wa, ref_wall_aware(occ, cond))


def test_unreachable_region_falls_back_to_euclidean():
    occ = np.full((8, 8), FREE, np.int8)
    occ[:, 4] = OCCUPIED  # no door at all
    occ[0, 0] = UNKNOWN
    cond = np.full((8, 8), NO_LABEL, np.int8)
    cond[2, 1] = 0
    cond[6, 2] = 1
    wa = wall_aware_nearest(occ, cond)
    nn = nearest_neighbour(occ, cond)
    right = occ == FREE
    right[:, :4] = False
    np.testing.assert_array_equal(wa[right], nn[right])
    assert wa[0, 7] == 0 and wa[7, 5] == 1  # (0,7): 6.3 vs 7.8; (7,5): 6.4 vs 3.2
    assert wa[0, 0] == NO_LABEL and wa[0, 4] == NO_LABEL
    # left side is geodesic
    left = ref_wall_aware(occ, cond)
    np.testing.assert_array_equal(wa[:, :4], left[:, :4])


def test_no_seeds_and_non_free_cells():
    occ, _ = wall_grid()
    none = np.full(occ.shape, NO_LABEL, np.int8)
    assert np.all(nearest_neighbour(occ, none) == NO_LABEL)
    assert np.all(wall_aware_nearest(occ, none) == NO_LABEL)
    # a seed on a wall cell is ignored
    on_wall = none.copy()
    on_wall[3, 5] = 2
    assert np.all(nearest_neighbour(occ, on_wall) == NO_LABEL)
    assert np.all(wall_aware_nearest(occ, on_wall) == NO_LABEL)
    occ2 = occ.copy()
    occ2[0, :3] = UNKNOWN
    _, cond = wall_grid()
    for f in (nearest_neighbour, wall_aware_nearest):
        out = f(occ2, cond)
        np.testing.assert_array_equal(out < 0, occ2 != FREE)


def random_maps(n, G, seed, wall_p=0.3, seed_p=0.03, n_classes=6):
    rng = np.random.default_rng(seed)
    occ = np.where(rng.random((n, G, G)) < wall_p, OCCUPIED, FREE).astype(np.int8)
    occ[:, :, :2] = UNKNOWN
    cond = np.where(rng.random((n, G, G)) < seed_p, rng.integers(0, n_classes, (n, G, G)), NO_LABEL).astype(np.int8)
    cond[0] = NO_LABEL  # one map without seeds
    return occ, cond


def test_wall_aware_matches_reference_on_random_grids():
    occ, cond = random_maps(6, 14, seed=0)
    n_fallback = 0
    for i in range(6):
        ref = ref_wall_aware(occ[i], cond[i])
        free = occ[i] == FREE
        unreached = free & (ref < 0)
        if i > 0:
            n_fallback += unreached.sum()
        expect = np.where(unreached, nearest_neighbour(occ[i], cond[i]), ref)
        np.testing.assert_array_equal(wall_aware_nearest(occ[i], cond[i]), expect)
    assert n_fallback > 0  # the random grids do exercise the fallback


def test_euclidean_is_nearest_on_random_grids():
    occ, cond = random_maps(4, 16, seed=1)
    for i in range(1, 4):
        nn = nearest_neighbour(occ[i], cond[i])
        seeds = np.argwhere((occ[i] == FREE) & (cond[i] >= 0))
        for r, c in np.argwhere(occ[i] == FREE):
            d = ((seeds - (r, c)) ** 2).sum(axis=1)
            assert nn[r, c] in cond[i][tuple(seeds[d == d.min()].T)]


def test_geodesic_distance_matches_reference():
    occ, _ = random_maps(3, 20, seed=2, wall_p=0.25)
    free = occ == FREE
    rng = np.random.default_rng(0)
    src = free & (rng.random(free.shape) < 0.01)
    d = geodesic_distance(free, src)
    assert d.dtype == np.int32
    for i in range(3):
        np.testing.assert_array_equal(d[i], ref_geodesic(free[i], src[i]))
    capped = geodesic_distance(free, src, max_steps=3)
    np.testing.assert_array_equal(capped, np.where(d <= 3, d, -1))


def test_geodesic_fields_are_single_source_searches():
    # the tour's compiled searches: each row is the BFS from that source alone, walls and other
    # components (-1) included; a source off free space reaches nothing, as in geodesic_distance
    occ, _ = random_maps(3, 20, seed=4, wall_p=0.25)
    rng = np.random.default_rng(1)
    for i in range(3):
        free = occ[i] == FREE
        sources = list(rng.choice(np.flatnonzero(free), 5, replace=False)) + [int(np.flatnonzero(~free)[0])]
        fields = geodesic_fields(free, sources)
        assert fields.shape == (6, free.size) and fields.dtype == np.int32
        for row, s in zip(fields, sources):
            one = np.zeros(free.shape, bool)
            one.flat[s] = True
            np.testing.assert_array_equal(row.reshape(free.shape), geodesic_distance(free, one))
        assert (fields[-1] == -1).all() and (fields[:-1] == -1).any()  # the random walls cut components off
    with pytest.raises(ValueError, match="free"):
        geodesic_fields(np.ones((2, 3, 3), bool), [0])


@pytest.mark.parametrize("method, single", [("nn", nearest_neighbour), ("nn_wall", wall_aware_nearest)])
def test_batch_equals_per_map(method, single):
    occ, cond = random_maps(8, 24, seed=3)
    out = predict_batch(method, occ, cond)
    assert out.shape == occ.shape and out.dtype == np.int8
    for i in range(8):
        np.testing.assert_array_equal(out[i], single(occ[i], cond[i]))
    assert np.all(out[0] == NO_LABEL)


def test_bad_arguments():
    occ, cond = wall_grid()
    with pytest.raises(ValueError, match="method"):
        predict_batch("knn", occ[None], cond[None])
    with pytest.raises(ValueError, match="occupancy"):
        predict_batch("nn", occ, cond)
    with pytest.raises(ValueError, match="cond_labels"):
        nearest_neighbour(occ, cond[:5])
    with pytest.raises(ValueError, match="occupancy"):
        wall_aware_nearest(np.full_like(occ, 7), cond)
    with pytest.raises(ValueError, match="cond_labels"):
        wall_aware_nearest(occ, cond.astype(float))
