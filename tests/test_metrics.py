import math

import numpy as np
import pytest
from sklearn.metrics import accuracy_score, adjusted_rand_score, f1_score

from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.core.metrics import (
    adjusted_rand,
    ari,
    cell_accuracy,
    class_scores,
    evaluation_mask,
    far_cells,
    names_of,
    summarise,
    word_accuracy,
)


def tiny():
    """3x3: four evaluated cells (free and labelled), the rest excluded."""
    occ = np.array(
        [[FREE, FREE, OCCUPIED],
         [FREE, FREE, UNKNOWN],
         [FREE, OCCUPIED, FREE]], np.int8)
    labels = np.array(
        [[0, 0, -1],
         [1, 1, -1],
         [-1, 2, 2]], np.int8)   # (2,0) free but unlabelled; (2,1) labelled but a wall
    pred = np.array(
        [[0, 0, 1],
         [1, 0, 1],
         [2, 0, 1]], np.int8)
    return occ, labels, pred


def test_evaluation_mask():
    occ, labels, _ = tiny()
    m = evaluation_mask(occ, labels)
    expect = np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool)
    np.testing.assert_array_equal(m, expect)


def test_cell_accuracy_three_quarters():
    occ, labels, pred = tiny()
    # evaluated cells: (0,0) 0/0, (0,1) 0/0, (1,0) 1/1, (1,1) 1/0, (2,2) 2/1 -> 3 of 5
    assert cell_accuracy(pred, labels, occ) == pytest.approx(3 / 5)
    pred2 = pred.copy()
    pred2[2, 2] = 2
    pred2[1, 1] = NO_LABEL  # an unlabelled prediction counts as wrong
    assert cell_accuracy(pred2, labels, occ) == pytest.approx(4 / 5)
    occ4 = occ.copy()
    occ4[2, 2] = OCCUPIED  # four cells left, three right
    assert cell_accuracy(pred, labels, occ4) == pytest.approx(3 / 4)


def test_ari_hand_values():
    occ = np.zeros((2, 2), np.int8)
    labels = np.array([[0, 0], [1, 1]], np.int8)
    # a relabelling of the same partition
    assert ari(np.array([[5, 5], [3, 3]], np.int8), labels, occ) == pytest.approx(1.0)
    # contingency {2,1,1}: index 1, expected 2*3/6 = 1, max 2.5 -> ARI 0
    assert ari(np.array([[0, 0], [0, 1]], np.int8), labels, occ) == pytest.approx(0.0)
    occ3, labels3, pred3 = tiny()
    m = evaluation_mask(occ3, labels3)
    assert ari(pred3, labels3, occ3) == pytest.approx(adjusted_rand_score(labels3[m], pred3[m]))


def test_empty_mask_gives_nan():
    occ = np.full((3, 3), OCCUPIED, np.int8)
    labels = np.zeros((3, 3), np.int8)
    assert math.isnan(cell_accuracy(labels, labels, occ))
    assert math.isnan(ari(labels, labels, occ))


def test_shape_mismatch_raises():
    occ, labels, pred = tiny()
    with pytest.raises(ValueError, match="pred"):
        cell_accuracy(pred[:2], labels, occ)
    with pytest.raises(ValueError, match="labels"):
        evaluation_mask(occ, labels[:, :2])


def test_batches_are_pooled():
    occ, labels, pred = tiny()
    acc = cell_accuracy(np.stack([pred, labels]), np.stack([labels, labels]), np.stack([occ, occ]))
    assert acc == pytest.approx(8 / 10)


def test_class_scores_by_hand():
    true = ["a", "a", "b", "c"]
    pred = ["a", "b", "b", "b"]
    s = class_scores(pred, true, ["a", "b", "c", "d"])  # "d" is absent from both: skipped
    # a: acc 3/4, F1 2/3; b: acc 2/4, F1 1/2; c: acc 3/4, F1 0
    assert s["n_names"] == 3
    assert s["per_name"]["a"] == pytest.approx({"accuracy": 0.75, "f1": 2 / 3})
    assert s["per_name"]["b"] == pytest.approx({"accuracy": 0.5, "f1": 0.5})
    assert s["per_name"]["c"] == pytest.approx({"accuracy": 0.75, "f1": 0.0})
    assert s["accuracy"] == pytest.approx(2 / 3)
    assert s["f1"] == pytest.approx(7 / 18)
    assert class_scores(pred, true)["f1"] == pytest.approx(7 / 18)  # names from the data
    perfect = class_scores(true, true, ["a", "b", "c"])
    assert perfect["accuracy"] == 1.0 and perfect["f1"] == 1.0
    empty = class_scores([], [], ["a"])
    assert math.isnan(empty["accuracy"]) and math.isnan(empty["f1"])


@pytest.mark.parametrize("seed", range(30))
def test_adjusted_rand_is_scikit_learns_float(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 500))
    t = rng.integers(-1, int(rng.integers(1, 12)), n)
    p = t.copy() if seed % 5 == 0 else rng.integers(-1, int(rng.integers(1, 12)), n)
    if seed % 7 == 1:
        p = np.where(rng.random(n) < 0.9, t, p) * 3 + 100  # mostly agreeing, other codes
    assert adjusted_rand(t, p) == adjusted_rand_score(t, p)
    assert adjusted_rand(np.zeros(n, int), p) == adjusted_rand_score(np.zeros(n, int), p)


@pytest.mark.parametrize("seed", range(20))
def test_name_scores_equal_scikit_learns(seed):
    """class_scores / word_accuracy count from one confusion matrix: the same numbers as
    sklearn's accuracy_score and f1_score called name by name."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 300))
    true = rng.choice(["kitchen", "bedroom", "bath", "hall"], n).astype(object)
    pred = rng.choice(["kitchen", "bedroom", "bath", "", "toilet"], n).astype(object)
    names = ["kitchen", "bedroom", "bath", "hall", "toilet", "absent"] if seed % 2 else None
    got = class_scores(pred, true, names)
    expected = {}
    for name in dict.fromkeys(names or [*true, *pred]):
        yt, yp = true == name, pred == name
        if yt.any() or yp.any():
            expected[name] = {"accuracy": accuracy_score(yt, yp), "f1": f1_score(yt, yp, zero_division=0.0)}
    assert list(got["per_name"]) == list(expected)
    for name, scores in expected.items():
        assert got["per_name"][name] == pytest.approx(scores, abs=1e-12)
    if n:
        assert word_accuracy(pred, true) == accuracy_score(true.astype(str), pred.astype(str))


def test_word_accuracy():
    assert word_accuracy(["a", "b", "b", "b"], ["a", "a", "b", "c"]) == pytest.approx(0.5)
    assert word_accuracy(np.array(["x", ""]), np.array(["x", "y"])) == pytest.approx(0.5)
    assert math.isnan(word_accuracy([], []))
    with pytest.raises(ValueError, match="pred_names"):
        word_accuracy(["a"], ["a", "b"])


def test_names_of():
    names = ["kitchen", "bedroom"]
    out = names_of(np.array([[0, 1], [-1, 1]]), names)
    assert out.tolist() == [["kitchen", "bedroom"], ["", "bedroom"]]
    with pytest.raises(ValueError, match="indices"):
        names_of(np.array([2]), names)


def test_summarise():
    s = summarise([1.0, 2.0, 3.0, float("nan")])
    assert s == pytest.approx({"mean": 2.0, "std": 1.0, "n": 3})
    assert summarise([1.0, 3.0], ddof=0)["std"] == pytest.approx(1.0)
    assert summarise(iter([4.0])) == {"mean": 4.0, "std": 0.0, "n": 1}
    e = summarise([float("nan")])
    assert e["n"] == 0 and math.isnan(e["mean"]) and math.isnan(e["std"])



def test_far_cells_by_hand():
    # 5 x 5: a wall column at x = 2 (rows 0..3), outside at (4, 4); observed: (0, 0) and (1, 0)
    occ = np.full((5, 5), FREE, np.int8)
    occ[0:4, 2] = OCCUPIED
    occ[4, 4] = UNKNOWN
    observed = np.zeros((5, 5), bool)
    observed[0:2, 0] = True
    # 0.5 m cells, radius 1 m: far = free cells more than 2 cells (Euclidean) from both observed cells
    far = far_cells(observed, occ, 0.5, 1.0)
    expect = np.array([[0, 0, 0, 1, 1],
                       [0, 0, 0, 1, 1],
                       [0, 0, 0, 1, 1],   # (2, 1): 1.41 cells from (1, 0)
                       [0, 1, 0, 1, 1],   # (3, 0): exactly 2 cells = 1 m, not far; (3, 1): 2.24 cells
                       [1, 1, 1, 1, 0]], bool)  # walls and the outside cell (4, 4) are never far
    np.testing.assert_array_equal(far, expect)
    assert far.dtype == bool
    assert far_cells(observed, occ, 0.5, 0.99)[3, 0]  # just inside the radius's boundary
    # Euclidean, walls not in the way: (0, 3) is 3 cells from (0, 0) straight through the wall
    assert not far_cells(observed, occ, 0.5, 1.5)[0, 3] and far_cells(observed, occ, 0.5, 1.49)[0, 3]
    # the cell size scales the distances: 1 m cells, radius 2 m is the same as 0.5 m cells, radius 1 m
    np.testing.assert_array_equal(far_cells(observed, occ, 1.0, 2.0), far)
    # nothing observed: every free cell is far; every cell observed: none
    np.testing.assert_array_equal(far_cells(np.zeros((5, 5), bool), occ, 0.5, 1.0), occ == FREE)
    assert not far_cells(np.ones((5, 5), bool), occ, 0.5, 0.0).any()


def test_far_cells_validates():
    occ = np.zeros((3, 3), np.int8)
    seen = np.zeros((3, 3), bool)
    with pytest.raises(ValueError, match="observed.*boolean"):
        far_cells(seen.astype(int), occ, 0.5, 1.0)
    with pytest.raises(ValueError, match="observed.*shape"):
        far_cells(seen[:2], occ, 0.5, 1.0)
    with pytest.raises(ValueError, match="metres_per_cell"):
        far_cells(seen, occ, 0.0, 1.0)
    with pytest.raises(ValueError, match="radius_m"):
        far_cells(seen, occ, 0.5, float("nan"))
