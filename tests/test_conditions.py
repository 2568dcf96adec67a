import math

import numpy as np
import pytest

from spcomapgan.completion.conditions import (
    decode_condition,
    encode_batch,
    encode_condition,
    encode_soft_condition,
    n_channels,
    path_condition_labels,
    sample_condition_labels,
)
from spcomapgan.core.geodesic import geodesic_distance, greedy_room_tour, walk_back
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN

L = 5


def make_home(G=64):
    """A home-like grid: unknown margin, outer wall, 3x3 rooms with 1-cell walls and doors.

    Rooms 0 and 8 share class 1 ("two bedrooms"); door cells are free but unlabelled.
    """
    occ = np.full((G, G), UNKNOWN, np.int8)
    m = 2
    occ[m : G - m, m : G - m] = OCCUPIED
    occ[m + 1 : G - m - 1, m + 1 : G - m - 1] = FREE
    cuts = np.linspace(m, G - m - 1, 4).astype(int)
    for c in cuts[1:-1]:
        occ[m : G - m, c] = OCCUPIED
        occ[c, m : G - m] = OCCUPIED
    doors = []
    for i in range(3):
        for j, c in enumerate(cuts[1:-1]):
            mid = (cuts[i] + cuts[i + 1]) // 2
            occ[mid : mid + 2, c] = FREE  # door through a vertical wall
            doors += [(mid, c), (mid + 1, c)]
            occ[c, mid : mid + 2] = FREE  # door through a horizontal wall
            doors += [(c, mid), (c, mid + 1)]
    labels = np.full((G, G), NO_LABEL, np.int8)
    rooms = np.full((G, G), -1, np.int16)
    classes = [1, 0, 2, 3, 4, 0, 2, 3, 1]
    k = 0
    for i in range(3):
        for j in range(3):
            r0, r1 = cuts[i] + 1, cuts[i + 1]
            c0, c1 = cuts[j] + 1, cuts[j + 1]
            blk = occ[r0:r1, c0:c1] == FREE
            labels[r0:r1, c0:c1][blk] = classes[k]
            rooms[r0:r1, c0:c1][blk] = k
            k += 1
    for r, c in doors:
        labels[r, c] = NO_LABEL
        rooms[r, c] = -1
    return occ, labels, rooms


@pytest.fixture(scope="module")
def home():
    return make_home()


def _expected_k(rho, n):
    return max(1, int(math.floor(rho * n + 0.5)))


# ------------------------------------------------------------------ sampling


@pytest.mark.parametrize("rho", [0.025, 0.05, 0.1, 0.5, 1.0])
def test_kept_fraction_equals_rho(home, rho):
    occ, labels, rooms = home
    n = int((labels >= 0).sum())
    cond = sample_condition_labels(labels, rooms, rho, np.random.default_rng(0))
    assert cond.dtype == np.int8 and cond.shape == labels.shape
    kept = cond >= 0
    assert kept.sum() == _expected_k(rho, n)
    assert abs(kept.sum() / n - rho) <= 0.5 / n + 1e-12
    # kept labels are the true ones, only on labelled cells
    assert np.all(labels[kept] >= 0)
    np.testing.assert_array_equal(cond[kept], labels[kept])


def test_at_least_one_seed_and_empty_grid():
    labels = np.full((8, 8), NO_LABEL, np.int8)
    labels[3, 3] = 2
    cond = sample_condition_labels(labels, None, 0.01, np.random.default_rng(1))
    assert (cond >= 0).sum() == 1 and cond[3, 3] == 2
    empty = np.full((8, 8), NO_LABEL, np.int8)
    assert np.all(sample_condition_labels(empty, None, 0.5, 0) == NO_LABEL)


def test_selection_is_uniform(home):
    occ, labels, rooms = home
    rng = np.random.default_rng(3)
    hits = np.zeros(labels.shape)
    for _ in range(200):
        hits += sample_condition_labels(labels, rooms, 0.1, rng) >= 0
    per_cell = hits[labels >= 0] / 200
    assert abs(per_cell.mean() - 0.1) < 0.01
    assert hits[labels < 0].sum() == 0


@pytest.mark.parametrize("noise", [0.1, 0.33, 0.9])
def test_noise_changes_expected_number_to_wrong_classes(home, noise):
    occ, labels, rooms = home
    clean = sample_condition_labels(labels, rooms, 0.1, np.random.default_rng(7))
    noisy = sample_condition_labels(labels, rooms, 0.1, np.random.default_rng(7), noise=noise, n_classes=L)
    # same rng seed -> same kept cells, noise drawn afterwards
    np.testing.assert_array_equal(clean >= 0, noisy >= 0)
    k = int((noisy >= 0).sum())
    changed = (noisy != labels) & (noisy >= 0)
    assert changed.sum() == max(1, int(math.floor(noise * k + 0.5)))
    assert np.all(noisy[changed] != labels[changed])
    assert np.all((noisy[noisy >= 0] >= 0) & (noisy[noisy >= 0] < L))


def test_noise_wrong_class_is_uniform():
    labels = np.zeros((40, 50), np.int8)  # every cell class 0
    counts = np.zeros(4)
    rng = np.random.default_rng(0)
    for _ in range(20):
        cond = sample_condition_labels(labels, None, 1.0, rng, noise=0.5, n_classes=4)
        counts += np.bincount(cond.ravel(), minlength=4)
    wrong = counts[1:] / counts[1:].sum()
    assert counts[0] == 20 * 1000  # exactly half stays
    assert np.all(np.abs(wrong - 1 / 3) < 0.02)


def test_missing_deletes_whole_rooms(home):
    occ, labels, rooms = home
    R = 9
    rng = np.random.default_rng(11)
    zero_rooms = []
    for _ in range(20):
        seed = int(rng.integers(1 << 30))
        ref = sample_condition_labels(labels, rooms, 0.2, np.random.default_rng(seed))
        miss = sample_condition_labels(labels, rooms, 0.2, np.random.default_rng(seed), missing=True)
        n_zero = 0
        for r in range(R):
            in_r = rooms == r
            before = (ref >= 0) & in_r
            after = (miss >= 0) & in_r
            assert before.sum() > 0  # 20 % of a room always seeds it
            if after.sum() == 0:
                n_zero += 1
            else:  # survivors keep all of their seeds, with the true labels
                np.testing.assert_array_equal(after, before)
                np.testing.assert_array_equal(miss[after], labels[after])
        assert n_zero == R // 2
        zero_rooms.append(n_zero)
    assert set(zero_rooms) == {4}


def test_missing_deletion_is_uniform_over_rooms(home):
    occ, labels, rooms = home
    rng = np.random.default_rng(5)
    deleted = np.zeros(9)
    for _ in range(300):
        miss = sample_condition_labels(labels, rooms, 0.2, rng, missing=True)
        for r in range(9):
            deleted[r] += not (miss[rooms == r] >= 0).any()
    frac = deleted / 300
    assert np.all(np.abs(frac - 4 / 9) < 0.1)


def test_missing_single_room_kept():
    labels = np.full((10, 10), 3, np.int8)
    rooms = np.zeros((10, 10), np.int16)
    cond = sample_condition_labels(labels, rooms, 0.1, np.random.default_rng(0), missing=True)
    assert (cond >= 0).sum() == 10


def test_missing_never_empties_a_seeded_map(home):
    occ, labels, rooms = home
    for s in range(50):  # one seed only: its room may be drawn for deletion
        cond = sample_condition_labels(labels, rooms, 1e-4, np.random.default_rng(s), missing=True)
        assert (cond >= 0).sum() == 1


def test_missing_and_noise_combined(home):
    occ, labels, rooms = home
    cond = sample_condition_labels(labels, rooms, 0.1, np.random.default_rng(2), noise=0.1, missing=True, n_classes=L)
    k = int((cond >= 0).sum())
    assert ((cond != labels) & (cond >= 0)).sum() == max(1, int(math.floor(0.1 * k + 0.5)))
    seeded = {int(r) for r in np.unique(rooms[cond >= 0])}
    assert len(seeded) == 9 - 4


def test_determinism(home):
    occ, labels, rooms = home
    kw = dict(noise=0.2, missing=True, n_classes=L)
    a = sample_condition_labels(labels, rooms, 0.05, np.random.default_rng(42), **kw)
    b = sample_condition_labels(labels, rooms, 0.05, np.random.default_rng(42), **kw)
    c = sample_condition_labels(labels, rooms, 0.05, np.random.default_rng(43), **kw)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    np.testing.assert_array_equal(a, sample_condition_labels(labels, rooms, 0.05, 42, **kw))


@pytest.mark.parametrize(
    "kwargs, arg",
    [
        (dict(rho=0.0), "rho"),
        (dict(rho=1.5), "rho"),
        (dict(rho=-0.1), "rho"),
        (dict(rho="a"), "rho"),
        (dict(rho=0.1, noise=1.0, n_classes=L), "noise"),
        (dict(rho=0.1, noise=-0.1, n_classes=L), "noise"),
        (dict(rho=0.1, noise=0.1), "n_classes"),
        (dict(rho=0.1, noise=0.1, n_classes=1), "n_classes"),
        (dict(rho=0.1, n_classes=3), "labels"),  # labels reach class 4
        (dict(rho=0.1, rng="x"), "rng"),
    ],
)
def test_bad_arguments_raise(home, kwargs, arg):
    occ, labels, rooms = home
    kwargs = dict(kwargs)
    rng = kwargs.pop("rng", np.random.default_rng(0))
    with pytest.raises(ValueError, match=arg):
        sample_condition_labels(labels, rooms, rng=rng, **kwargs)


def test_bad_shapes_raise(home):
    occ, labels, rooms = home
    with pytest.raises(ValueError, match="labels"):
        sample_condition_labels(labels[None], rooms, 0.1, 0)
    with pytest.raises(ValueError, match="rooms"):
        sample_condition_labels(labels, rooms[:10], 0.1, 0, missing=True)
    with pytest.raises(ValueError, match="rooms"):
        sample_condition_labels(labels, None, 0.1, 0, missing=True)
    with pytest.raises(ValueError, match="labels"):
        sample_condition_labels(labels.astype(float), rooms, 0.1, 0)
    bad_rooms = rooms.copy()
    bad_rooms[labels >= 0] = -1
    with pytest.raises(ValueError, match="rooms"):
        sample_condition_labels(labels, bad_rooms, 0.1, 0, missing=True)


# ------------------------------------------------------------------ encoding


def test_encode_one_hot_and_round_trip(home):
    occ, labels, rooms = home
    cond = sample_condition_labels(labels, rooms, 0.1, np.random.default_rng(0))
    x = encode_condition(occ, cond, L)
    assert x.shape == (n_channels(L), 64, 64) and x.dtype == np.float32
    assert set(np.unique(x)) <= {0.0, 1.0}
    np.testing.assert_array_equal(x.sum(axis=0), 1.0)
    np.testing.assert_array_equal(x[L] == 1, occ == OCCUPIED)
    np.testing.assert_array_equal(x[L + 1] == 1, occ == UNKNOWN)
    np.testing.assert_array_equal(x[L + 2] == 1, (occ == FREE) & (cond < 0))
    np.testing.assert_array_equal(x[:L].sum(axis=0) == 1, cond >= 0)
    occ2, cond2 = decode_condition(x, L)
    np.testing.assert_array_equal(occ2, occ)
    np.testing.assert_array_equal(cond2, cond)
    # a full label map round-trips too
    _, lab2 = decode_condition(encode_condition(occ, labels, L), L)
    np.testing.assert_array_equal(lab2, labels)


def test_encode_occupancy_wins_over_seed():
    occ = np.array([[FREE, OCCUPIED], [UNKNOWN, FREE]], np.int8)
    cond = np.array([[0, 1], [1, -1]], np.int8)
    x = encode_condition(occ, cond, 2)
    expect = np.zeros((5, 2, 2), np.float32)
    expect[0, 0, 0] = 1
    expect[2, 0, 1] = 1
    expect[3, 1, 0] = 1
    expect[4, 1, 1] = 1
    np.testing.assert_array_equal(x, expect)


def test_encode_batch_matches_single(home):
    occ, labels, rooms = home
    rng = np.random.default_rng(1)
    conds = np.stack([sample_condition_labels(labels, rooms, 0.05, rng) for _ in range(4)])
    occs = np.stack([occ] * 4)
    xb = encode_batch(occs, conds, L)
    assert xb.shape == (4, L + 3, 64, 64)
    for i in range(4):
        np.testing.assert_array_equal(xb[i], encode_condition(occs[i], conds[i], L))
    o2, c2 = decode_condition(xb, L)
    np.testing.assert_array_equal(c2, conds)
    np.testing.assert_array_equal(o2, occs)


def test_encode_bad_arguments(home):
    occ, labels, rooms = home
    with pytest.raises(ValueError, match="cond_labels"):
        encode_condition(occ, labels[:5], L)
    with pytest.raises(ValueError, match="cond_labels"):
        encode_condition(occ, labels, 3)  # class 4 out of range
    with pytest.raises(ValueError, match="n_classes"):
        encode_condition(occ, labels, None)
    with pytest.raises(ValueError, match="occupancy"):
        encode_condition(np.full_like(occ, 5), labels, L)
    with pytest.raises(ValueError, match="occupancy"):
        encode_batch(occ, labels, L)  # needs (N, G, G)


def test_encode_soft_condition(home):
    occ, labels, rooms = home
    rng = np.random.default_rng(0)
    mask = (labels >= 0) & (rng.random(labels.shape) < 0.1)
    mask[0, 0] = True  # an unknown cell: ignored
    w = rng.random((L, 64, 64))
    x = encode_soft_condition(occ, w, mask)
    assert x.shape == (L + 3, 64, 64) and x.dtype == np.float32
    np.testing.assert_allclose(x.sum(axis=0), 1.0, atol=1e-6)
    lab = mask & (occ == FREE)
    np.testing.assert_allclose(x[:L][:, lab], (w / w.sum(axis=0))[:, lab], rtol=1e-6)
    np.testing.assert_array_equal(x[L] == 1, occ == OCCUPIED)
    np.testing.assert_array_equal(x[L + 1] == 1, occ == UNKNOWN)
    np.testing.assert_array_equal(x[L + 2] == 1, (occ == FREE) & ~lab)
    # channels-last input gives the same tensor; one-hot probs equal the hard encoding
    np.testing.assert_array_equal(encode_soft_condition(occ, np.moveaxis(w, 0, -1), mask, channels_last=True), x)
    cond = np.where(lab, labels, -1).astype(np.int8)
    onehot = np.moveaxis(np.eye(L)[np.clip(labels, 0, None)], -1, 0)
    np.testing.assert_array_equal(encode_soft_condition(occ, onehot, lab), encode_condition(occ, cond, L))
    # batched
    xb = encode_soft_condition(occ[None], w[None], mask[None])
    np.testing.assert_array_equal(xb[0], x)
    with pytest.raises(ValueError, match="probs"):
        encode_soft_condition(occ, -w, mask)
    with pytest.raises(ValueError, match="probs"):
        encode_soft_condition(occ, w[:, :10], mask)
    with pytest.raises(ValueError, match="labelled_mask"):
        encode_soft_condition(occ, w, mask.astype(int))


# ------------------------------------------------------------------ path seeds


def test_path_conditions_follow_a_connected_path(home):
    occ, labels, rooms = home
    cond, path = path_condition_labels(occ, labels, rooms, np.random.default_rng(0), n_steps=None, n_rooms=4, return_path=True)
    assert cond.dtype == np.int8 and cond.shape == occ.shape
    assert np.all(occ[path[:, 0], path[:, 1]] == FREE)
    steps = np.abs(np.diff(path, axis=0)).sum(axis=1)
    assert np.all(steps == 1)  # 4-connected, no jumps, no waiting
    on = np.zeros(occ.shape, bool)
    on[path[:, 0], path[:, 1]] = True
    # exactly the labelled path cells keep their (true) label
    np.testing.assert_array_equal(cond >= 0, on & (labels >= 0))
    np.testing.assert_array_equal(cond[cond >= 0], labels[cond >= 0])
    visited = np.unique(rooms[cond >= 0])
    assert 4 <= visited.size < 9  # passes through at least the 4 chosen rooms, not all


def test_path_conditions_limits_radius_noise_determinism(home):
    occ, labels, rooms = home
    _, p = path_condition_labels(occ, labels, rooms, 3, n_steps=25, n_rooms=9, return_path=True)
    assert len(p) == 25
    one = path_condition_labels(occ, labels, rooms, np.random.default_rng(1), n_steps=None, n_rooms=1)
    assert (one >= 0).sum() == 1  # start cell only
    a = path_condition_labels(occ, labels, rooms, np.random.default_rng(4), 80, n_rooms=3)
    b = path_condition_labels(occ, labels, rooms, np.random.default_rng(4), 80, n_rooms=3)
    np.testing.assert_array_equal(a, b)
    wide = path_condition_labels(occ, labels, rooms, np.random.default_rng(4), 80, n_rooms=3, radius=2)
    assert (wide >= 0).sum() > (a >= 0).sum()
    assert np.all(wide[a >= 0] == a[a >= 0])
    noisy = path_condition_labels(occ, labels, rooms, np.random.default_rng(4), 80, n_rooms=3, noise=0.25, n_classes=L)
    k = int((noisy >= 0).sum())
    assert ((noisy != labels) & (noisy >= 0)).sum() == max(1, int(math.floor(0.25 * k + 0.5)))
    # unseeded rooms exist for short tours
    short = path_condition_labels(occ, labels, rooms, np.random.default_rng(5), 30)
    assert np.unique(rooms[short >= 0]).size < 9


def _tour_by_leg_searches(free, cells, cell_room, rng, n_rooms, n_steps):
    """docs/method.md#the-robots-tour as written: one BFS per leg from the current cell, stopped
    once every remaining target is reached (the implementation searches from each target once)."""
    ids = np.unique(cell_room)
    n_rooms = int(rng.integers(1, ids.size + 1)) if n_rooms is None else min(n_rooms, ids.size)
    targets = [int(rng.choice(cells[cell_room == r])) for r in ids[rng.permutation(ids.size)[:n_rooms]]]
    path, cur, remaining = [targets[0]], targets[0], targets[1:]
    while remaining and (n_steps is None or len(path) < n_steps):
        src, tmask = np.zeros(free.shape, bool), np.zeros(free.shape, bool)
        src.flat[cur] = True
        tmask.flat[remaining] = True
        dist = geodesic_distance(free, src, targets=tmask)
        d_t = dist.reshape(-1)[remaining]
        if not (d_t >= 0).any():
            break
        best = int(np.argmin(np.where(d_t >= 0, d_t, np.iinfo(np.int32).max)))
        goal = remaining[best]
        remaining = [t for i, t in enumerate(remaining) if d_t[i] >= 0 and i != best]
        path.extend(walk_back(dist, goal, rng))
        cur = goal
    return path if n_steps is None else path[:n_steps]


def test_the_tour_equals_one_search_per_leg(home):
    occ, labels, rooms = home
    closed = occ.copy()
    closed[(labels < 0) & (occ == FREE)] = OCCUPIED  # some rooms unreachable from others
    for s in range(12):
        grid = closed if s % 3 == 0 else occ
        free = grid == FREE
        cells = np.flatnonzero(free & (labels >= 0))
        n_rooms, n_steps = (None, 9)[s % 2], (None, 40, 1)[s % 3]
        args = (free, cells, rooms.reshape(-1)[cells])
        assert greedy_room_tour(*args, np.random.default_rng(s), n_rooms, n_steps) == \
            _tour_by_leg_searches(*args, np.random.default_rng(s), n_rooms, n_steps)


def test_path_conditions_skip_unreachable_rooms(home):
    occ, labels, rooms = home
    occ = occ.copy()
    occ[labels < 0] = np.where(occ[labels < 0] == FREE, OCCUPIED, occ[labels < 0])  # close all doors
    for s in range(5):
        cond = path_condition_labels(occ, labels, rooms, np.random.default_rng(s), None, n_rooms=9)
        assert np.unique(rooms[cond >= 0]).size == 1


def test_path_conditions_bad_arguments(home):
    occ, labels, rooms = home
    with pytest.raises(ValueError, match="n_steps"):
        path_condition_labels(occ, labels, rooms, 0, n_steps=0)
    with pytest.raises(ValueError, match="radius"):
        path_condition_labels(occ, labels, rooms, 0, n_steps=5, radius=-1)
    with pytest.raises(ValueError, match="n_rooms"):
        path_condition_labels(occ, labels, rooms, 0, n_steps=5, n_rooms=0)
    with pytest.raises(ValueError, match="rooms"):
        path_condition_labels(occ, labels, rooms[:3], 0, n_steps=5)
    with pytest.raises(ValueError, match="n_classes"):
        path_condition_labels(occ, labels, rooms, 0, n_steps=5, noise=0.1)
