"""Spatial concept models and semantic-mapping samplers (the spcomapgan.concepts subpackage).

Homes are tiny hand-made grids. The SpCoMapGAN quality tests replace the trained GAN
by ``oracle_generator``, a **test double for the GAN** (each wall-enclosed region takes
the majority class of its seeds): what they test is the sampler logic around the
generator (concepts, alignment, conditions, cycles). The API tests use a real, small,
randomly initialised ``UNetGenerator``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch
from scipy import ndimage, sparse
from scipy.special import logsumexp
from sklearn.metrics import adjusted_rand_score

from spcomapgan.completion.networks import ArrayGenerator, UNetGenerator
from spcomapgan.concepts.alignment import align_concepts, concept_place_names, place_word_class
from spcomapgan.concepts.base import _logsumexp, log_dirichlet, suff_stats
from spcomapgan.concepts.potts import PottsSampler
from spcomapgan.concepts.simple import SimpleConceptModel
from spcomapgan.concepts.spcoa import SpCoA
from spcomapgan.concepts.spcomapgan import SpCoMapGAN, SpCoMapGANMRF
from spcomapgan.concepts.spcomapping import SpCoMapping
from spcomapgan.core.grid import FREE, NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.core.vocabulary import default_place_words

CLASS_WORDS = [["kitchen"], ["bedroom"], ["toilet", "restroom"]]
VOCAB = ["kitchen", "bedroom", "restroom", "table", "bed", "the"]
K = 8


# ------------------------------------------------------------------ homes and observations


def two_rooms(G: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Outer wall, a closed wall in column 8: room A (0) = columns 1-7, room B (1) = 9-14."""
    occ = np.full((G, G), OCCUPIED, np.int8)
    occ[1:-1, 1:-1] = FREE
    occ[:, 8] = OCCUPIED
    occ[0, :] = UNKNOWN  # a strip of outside, never observable
    room = np.full((G, G), -1)
    room[1:-1, 1:8] = 0
    room[1:-1, 9:-1] = 1
    room[occ != FREE] = -1
    return occ, room


PROTOS = np.array(
    [
        [0.40, 0.25, 0.15, 0.08, 0.05, 0.04, 0.02, 0.01],  # room A (kitchen)
        [0.01, 0.02, 0.04, 0.05, 0.08, 0.15, 0.25, 0.40],  # room B (bedroom)
    ]
)


def observe(occ, room, cells, rng, rooms_words=(0, 1), informative=True, p_word=1.0, n_words=2, concentration=60):
    """Counts for the given flat cells.

    Features: a place-classifier output drawn around the room's prototype (Dirichlet with
    ``concentration``), x100 and floored -- overdispersed like real CNN outputs; with
    ``concentration=None`` exact multinomial counts (100) of the prototype instead. All
    rooms alike unless ``informative``. Words: with probability ``p_word`` the room's
    place name heard ``n_words`` times, and the filler "the"."""
    n = occ.size
    F = np.zeros((n, K), np.int64)
    S = np.zeros((n, len(VOCAB)), np.int64)
    observed = np.zeros(n, bool)
    for i in cells:
        r = room.reshape(-1)[i]
        proto = PROTOS[r] if informative else PROTOS.mean(axis=0)
        if concentration is None:
            F[i] = rng.multinomial(100, proto)
        else:
            F[i] = np.floor(rng.dirichlet(proto * concentration) * 100)
        if rng.random() < p_word:
            S[i, rooms_words[r]] += n_words
        S[i, VOCAB.index("the")] += 1
        observed[i] = True
    return F, S, observed


def sparse_cells(occ, room, rng, per_room=(14, 10), cols=None):
    """Random observed cells per room (optionally only in the given columns)."""
    out = []
    for r, n in enumerate(per_room):
        m = room == r
        if cols is not None and cols[r] is not None:
            keep = np.zeros_like(m)
            keep[:, cols[r]] = True
            m &= keep
        cand = np.flatnonzero(m)
        out.extend(rng.choice(cand, size=min(n, cand.size), replace=False).tolist())
    return np.asarray(sorted(out))


def oracle_generator(x: np.ndarray) -> np.ndarray:
    """TEST DOUBLE FOR THE GAN (a concepts.base.Generator): each 4-connected free region takes its
    seeds' majority class (one-hot); a region without seeds gets the uniform distribution."""
    a = np.asarray(x)
    N, C, H, W = a.shape
    L = C - 3
    out = np.zeros((N, L, H, W))
    for n in range(N):
        free = a[n, L] + a[n, L + 1] < 0.5
        regions, count = ndimage.label(free)
        seeded = a[n, :L].max(axis=0) > 0
        cls = a[n, :L].argmax(axis=0)
        for r in range(1, count + 1):
            m = regions == r
            votes = np.bincount(cls[m & seeded], minlength=L)
            p = np.eye(L)[votes.argmax()] if votes.sum() else np.full(L, 1.0 / L)
            out[n][:, m] = p[:, None]
    return out


def columns_generator(x: np.ndarray) -> np.ndarray:
    """TEST DOUBLE FOR A GAN that ignores walls: columns < 11 soft kitchen, the rest soft bedroom."""
    N, C, H, W = x.shape
    L = C - 3
    out = np.zeros((N, L, H, W))
    out[:, 0, :, :11], out[:, 1, :, :11] = 0.6, 0.3
    out[:, 0, :, 11:], out[:, 1, :, 11:] = 0.3, 0.6
    out[:, 2] = 0.1
    return out


@pytest.fixture
def home():
    occ, room = two_rooms()
    rng = np.random.default_rng(7)
    cells = sparse_cells(occ, room, rng)
    F, S, observed = observe(occ, room, cells, rng)
    return occ, room, F, S, observed


# ------------------------------------------------------------------ numerics


def test_log_dirichlet_is_finite_and_unbiased():
    rng = np.random.default_rng(0)
    conc = np.tile(np.array([0.1, 0.1, 2.0, 5.0]), (20000, 1))
    lg = log_dirichlet(rng, conc)
    assert np.isfinite(lg).all()
    np.testing.assert_allclose(np.exp(lg).sum(axis=1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.exp(lg).mean(axis=0), conc[0] / conc[0].sum(), atol=0.006)
    tiny = log_dirichlet(rng, np.full((5, 50), 1e-3))  # would underflow to 0 as probabilities
    assert np.isfinite(tiny).all()


@pytest.mark.parametrize("shape", [(120, 205), (10, 40), (7,), (3, 1)])
def test_the_samplers_logsumexp_and_suff_stats_are_scipys_floats(shape):
    """The by-hand log-normaliser and per-label sums: the same floats as scipy's logsumexp and a
    sparse one-hot product (what they replace), so the chains do not move."""
    rng = np.random.default_rng(len(shape) * 100 + shape[-1])
    for scale in (1.0, 40.0):
        a = rng.normal(scale=scale, size=shape)
        a[..., 0] = a.max(axis=-1)  # tied maxima
        assert np.array_equal(_logsumexp(a), logsumexp(a, axis=-1, keepdims=True))
    empty = np.zeros((*shape[:-1], 0))  # no words at all
    assert np.array_equal(_logsumexp(empty), logsumexp(empty, axis=-1, keepdims=True))
    X = rng.poisson(3.0, size=(shape[0] * 3, 11)).astype(np.float64) * rng.random((shape[0] * 3, 11))
    z = rng.integers(-1, 9, shape[0] * 3)
    keep = z >= 0
    onehot = sparse.csr_matrix((np.ones(keep.sum()), (z[keep], np.arange(keep.sum()))), shape=(9, keep.sum()))
    assert np.array_equal(suff_stats(z, X, 9), np.asarray(onehot @ X[keep]))


def test_default_place_words():
    assert default_place_words(["living_room", "Dining Room", "room", "toilet"]) == [
        ["living"], ["dining"], ["room"], ["toilet"]
    ]


# ------------------------------------------------------------------ simple model


def planted(rng, n_per=80, n_concepts=3, counts=60):
    thetas = rng.dirichlet(np.full(K, 0.5), size=n_concepts)
    ws = rng.dirichlet(np.full(len(VOCAB), 0.5), size=n_concepts)
    truth = np.repeat(np.arange(n_concepts), n_per)
    F = np.stack([rng.multinomial(counts, thetas[c]) for c in truth])
    S = np.stack([rng.multinomial(2, ws[c]) for c in truth])
    return truth, F, S


def test_simple_model_recovers_planted_concepts():
    rng = np.random.default_rng(1)
    truth, F, S = planted(rng)
    n = truth.size  # one "cell" per observation on a 16 x 15 strip
    occ = np.zeros((16, 15), np.int8)
    model = SimpleConceptModel(n_concepts=3, n_sweeps=30, random_state=3).fit(occ, F, S, np.ones(n, bool))
    assert adjusted_rand_score(truth, model.assignments_) > 0.99
    assert model.theta_.shape == (3, K) and model.w_.shape == (3, len(VOCAB))
    np.testing.assert_allclose(model.theta_.sum(axis=1), 1.0)
    np.testing.assert_allclose(model.pi_.sum(), 1.0)
    np.testing.assert_array_equal(model.n_cells_, np.bincount(model.assignments_, minlength=3))
    np.testing.assert_allclose(model.feature_counts_.sum(), F.sum())
    post = model.posterior(F, S)
    np.testing.assert_allclose(post.sum(axis=1), 1.0)
    assert (post.argmax(axis=1) == model.assignments_).mean() > 0.99
    uniform = model.posterior(F[:5], S[:5], pi=np.ones(3))
    assert uniform.shape == (5, 3)
    grid = model.predict()
    assert grid.shape == occ.shape and (grid.reshape(-1)[:n] == model.assignments_).all()


def test_simple_model_words_alone_identify_the_rooms():
    occ, room = two_rooms()
    rng = np.random.default_rng(2)
    cells = sparse_cells(occ, room, rng, per_room=(30, 30))
    F, S, observed = observe(occ, room, cells, rng, informative=False)
    model = SimpleConceptModel(n_concepts=2, n_sweeps=40, random_state=0).fit(occ, F, S, observed, VOCAB)
    truth = room.reshape(-1)[model.observed_cells_]
    assert adjusted_rand_score(truth, model.assignments_) > 0.99
    names = model.place_names(CLASS_WORDS)
    assert sorted(names) == ["bedroom", "kitchen"]
    pred = model.predict()
    assert (pred[occ != FREE] == NO_LABEL).all()
    assert (pred.reshape(-1)[~observed] == NO_LABEL).all()


def test_simple_model_accepts_sparse_and_grid_shaped_inputs(home):
    occ, _, F, S, observed = home
    a = SimpleConceptModel(3, n_sweeps=5, random_state=4).fit(occ, F, S, observed)
    b = SimpleConceptModel(3, n_sweeps=5, random_state=4).fit(
        occ, sparse.csr_matrix(F), sparse.csr_matrix(S), observed.reshape(occ.shape)
    )
    c = SimpleConceptModel(3, n_sweeps=5, random_state=4).fit(occ, F.reshape(16, 16, K), S, observed)
    np.testing.assert_array_equal(a.assignments_, b.assignments_)
    np.testing.assert_array_equal(a.log_theta_, c.log_theta_)
    # no words at all (V = 0): features alone
    d = SimpleConceptModel(2, n_sweeps=5, random_state=4).fit(occ, F, np.zeros((occ.size, 0)), observed, [])
    assert d.w_.shape == (2, 0) and np.isfinite(d.log_theta_).all()
    m = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=3, n_cycles=2, random_state=0)
    m.fit(occ, F, np.zeros((occ.size, 0)), observed, [])
    assert (m.class_of_concept_ == -1).all() and (m.condition_ == NO_LABEL).all()


# ------------------------------------------------------------------ alignment


def test_align_concepts_hungarian_beats_greedy():
    vocab = ["Kitchen", "bedroom", "toilet", "restroom", "the"]
    w = np.array(
        [
            [0.6, 0.4, 0.0, 0.0, 0.0],  # greedy would give it kitchen ...
            [0.7, 0.1, 0.0, 0.0, 0.2],  # ... but this one needs kitchen more
            [0.0, 0.0, 0.0, 0.0, 1.0],  # no place name: no class
            [0.0, 0.0, 0.3, 0.3, 0.4],  # toilet's two words add up
            [0.0, 0.0, 0.0, 1e-5, 1.0],  # near-zero mass: no class
        ]
    )
    classes = [["kitchen"], ["bedroom"], ["toilet", "restroom"], ["balcony"]]
    mapping, scores = align_concepts(w, vocab, classes, return_scores=True)
    np.testing.assert_array_equal(mapping, [1, 0, -1, 2, -1])
    np.testing.assert_allclose(scores[3], [0, 0, 0.6, 0])
    assert (scores[:, 3] == 0).all()  # "balcony" is not in the vocabulary
    # more classes than concepts, and counts instead of probabilities
    counts = np.array([[0, 5, 0, 0, 1], [3, 0, 0, 0, 0]])
    np.testing.assert_array_equal(align_concepts(counts, vocab, classes, min_mass=0.5), [1, 0])
    with pytest.raises(ValueError, match="vocabulary"):
        align_concepts(w, vocab[:3], classes)


def test_place_name_helpers():
    counts = np.array([[0, 2, 1, 0], [0, 0, 0, 3], [4, 0, 0, 0]])
    vocab = ["kitchen", "toilet", "restroom", "the"]
    assert concept_place_names(counts, vocab, [["kitchen"], ["toilet", "restroom"]]) == ["toilet", "", "kitchen"]
    cls = place_word_class(np.array([["restroom", ""], ["kitchen", "nothing"]], dtype=object), CLASS_WORDS)
    np.testing.assert_array_equal(cls, [[2, -1], [0, -1]])


# ------------------------------------------------------------------ Potts sampler


def edges_of(sampler: PottsSampler) -> list[tuple[int, int]]:
    return [(i, int(j)) for i in range(sampler.N) for j in sampler.neighbours[i] if i < j < sampler.N]


def exact_statistics(sampler: PottsSampler) -> tuple[np.ndarray, np.ndarray]:
    """Brute force over every state: marginals ``(N, L)`` and, per neighbour pair, ``P(z_i = z_j)``."""
    N, L = sampler.N, sampler.n_labels
    states = np.array(list(itertools.product(range(L), repeat=N)))  # (L^N, N)
    unary = np.broadcast_to(sampler.log_prior, (N, L)).copy()
    d = sampler.dense_row >= 0
    unary[d] += sampler.unary[sampler.dense_row[d]]
    energy = unary[np.arange(N), states].sum(axis=1)
    edges = edges_of(sampler)
    for i, j in edges:
        energy += sampler.gamma * (states[:, i] == states[:, j])
    p = np.exp(energy - energy.max())
    p /= p.sum()
    marg = np.stack([np.bincount(states[:, i], weights=p, minlength=L) for i in range(N)])
    pair = np.array([(p * (states[:, i] == states[:, j])).sum() for i, j in edges])
    return marg, pair


def chain_statistics(sampler: PottsSampler, step, n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Marginals and neighbour agreement rates along a chain of ``n`` sweeps."""
    edges = np.array(edges_of(sampler))
    z = rng.integers(sampler.n_labels, size=sampler.N)
    marg = np.zeros((sampler.N, sampler.n_labels))
    pair = np.zeros(len(edges))
    for _ in range(n):
        z = step(z)
        marg[np.arange(sampler.N), z] += 1
        pair += z[edges[:, 0]] == z[edges[:, 1]]
    return marg / n, pair / n


def tiny_sampler() -> PottsSampler:
    """3 x 4 grid with one wall cell; two cells with their own unary, the others prior-only."""
    occ = np.zeros((3, 4), np.int8)
    occ[1, 2] = OCCUPIED
    s = PottsSampler(occ, 3, 1.3, dense_cells=np.array([0, 11]))
    s.set_potentials(np.log([0.5, 0.3, 0.2]), np.array([[1.5, 0.0, -1.0], [-2.0, 0.5, 1.0]]))
    return s


def test_potts_neighbours_respect_walls():
    occ, _ = two_rooms()
    s = PottsSampler(occ, 3, 1.0)
    r, c = np.divmod(s.cells, occ.shape[1])
    for i in range(s.N):
        for j in s.neighbours[i]:
            if j < s.N:
                assert abs(r[i] - r[j]) + abs(c[i] - c[j]) == 1
                assert (c[i] < 8) == (c[j] < 8)  # never across the wall
    assert ((r + c) % 2)[s.colours[0]].max() == 0 and ((r + c) % 2)[s.colours[1]].min() == 1
    z = np.random.default_rng(0).integers(3, size=s.N)
    grid = s.to_grid(z)
    naive = np.zeros((s.N, 3))
    for i, (a, b) in enumerate(zip(r, c)):
        for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if occ[a + da, b + db] == FREE:
                naive[i, grid[a + da, b + db]] += 1
    np.testing.assert_array_equal(s.neighbour_counts(z), naive)
    np.testing.assert_array_equal(s.from_grid(grid), z)


def test_checkerboard_sweep_matches_per_cell_sweep_in_distribution():
    """Vectorised checkerboard sweeps, the per-cell loop (raster order and checkerboard
    order) and brute-force enumeration agree on marginals and neighbour agreement rates."""
    s = tiny_sampler()
    marg, pair = exact_statistics(s)
    rng = np.random.default_rng(11)
    vec = chain_statistics(s, lambda z: s.sweep(z, rng), 6000, rng)
    loop = chain_statistics(s, lambda z: s.sweep_loop(z, rng, order="raster"), 2500, rng)
    cb = chain_statistics(s, lambda z: s.sweep_loop(z, rng, order="checkerboard"), 1500, rng)
    for (m, p), tol in ((vec, 0.03), (loop, 0.045), (cb, 0.055)):
        assert np.abs(m - marg).max() < tol
        assert np.abs(p - pair).max() < tol
    assert np.abs(vec[0] - loop[0]).max() < 0.05
    np.testing.assert_allclose(s.conditional(np.zeros(s.N, int)).sum(axis=1), 1.0)


def test_distribution_check_has_power():
    """A synchronous (Jacobi) update of all cells from the old state is not exact Gibbs;
    its neighbour agreement rates miss the brute-force ones by far more than the tolerance."""
    s = tiny_sampler()
    _, pair = exact_statistics(s)
    rng = np.random.default_rng(0)

    def jacobi(z):
        c = np.cumsum(s.conditional(z), axis=1)
        return np.minimum((c <= rng.random(s.N)[:, None]).sum(axis=1), 2)

    _, p = chain_statistics(s, jacobi, 3000, rng)
    assert np.abs(p - pair).max() > 0.12


# ------------------------------------------------------------------ SpCoMapping


@pytest.mark.parametrize("init_unobserved, n_sweeps", [("nearest", 60), ("random", 300)])
def test_spcomapping_does_not_leak_across_the_wall(init_unobserved, n_sweeps):
    """Room A is observed everywhere, room B only in its right half: the unobserved cells
    of room B next to the wall take room B's concept, never room A's."""
    occ, room = two_rooms()
    rng = np.random.default_rng(5)
    cells = sparse_cells(occ, room, rng, per_room=(16, 10), cols=(None, slice(12, 15)))
    F, S, observed = observe(occ, room, cells, rng)
    model = SpCoMapping(n_concepts=5, n_sweeps=n_sweeps, init_unobserved=init_unobserved, random_state=0)
    lab = model.fit(occ, F, S, observed, VOCAB).predict()
    obs = observed.reshape(occ.shape)
    a = np.bincount(lab[(room == 0) & obs]).argmax()
    b = np.bincount(lab[(room == 1) & obs]).argmax()
    assert a != b
    assert (lab[(room == 1) & ~obs] == b).mean() > 0.9
    assert (lab[(room == 0) & ~obs] == a).mean() > 0.95
    # over further sweeps, room A's concept is no more frequent in room B than any other
    # stray label that the prior lets flicker up (a leak would feed it through the wall)
    s = model.sampler_
    z, rng2, counts = s.from_grid(lab), np.random.default_rng(0), np.zeros((s.N, 5))
    for _ in range(200):
        z = s.sweep(z, rng2)
        counts[np.arange(s.N), z] += 1
    freq = np.zeros((5,) + occ.shape)
    freq[:, occ == FREE] = (counts / 200).T
    in_b, wall_col = freq[:, room == 1].mean(axis=1), freq[:, 1:-1, 9].mean(axis=1)
    stray = [l for l in range(5) if l not in (a, b)]
    assert in_b[a] < 0.01 and wall_col[a] < 0.02
    assert wall_col[b] > 0.9  # the column along the wall, never observed, is room B's
    assert in_b[a] <= 2 * np.median(in_b[stray]) + 0.003
    assert (lab[occ != FREE] == NO_LABEL).all()
    names = model.predicted_place_names(CLASS_WORDS)
    assert names[5, 10] == "bedroom" and names[5, 3] == "kitchen" and names[0, 0] == ""
    # the fitted sampler's sweeps keep the grid shape
    again = model.sweep(random_state=1)
    loop = model.sweep_loop(random_state=1)
    assert again.shape == loop.shape == occ.shape
    assert (again[occ != FREE] == NO_LABEL).all() and (loop[occ != FREE] == NO_LABEL).all()


def test_spcomapping_words_alone_identify_the_rooms():
    occ, room = two_rooms()
    rng = np.random.default_rng(6)
    cells = sparse_cells(occ, room, rng, per_room=(20, 20))
    F, S, observed = observe(occ, room, cells, rng, informative=False)
    model = SpCoMapping(n_concepts=2, n_sweeps=60, init_unobserved="nearest", random_state=2)
    model.fit(occ, F, S, observed, VOCAB)
    lab = model.predict()
    free = occ == FREE
    assert adjusted_rand_score(room[free], lab[free]) > 0.9


# ------------------------------------------------------------------ SpCoA


def test_spcoa_recovers_two_gaussian_clusters():
    H, W = 20, 30
    occ = np.zeros((H, W), np.int8)
    room = np.zeros((H, W), int)
    rng = np.random.default_rng(8)
    centres = np.array([[6.0, 7.0], [13.0, 22.0]])
    cells, truth = [], []
    for k, m in enumerate(centres):
        pts = np.round(rng.normal(m, 2.0, size=(60, 2))).astype(int)
        pts = np.clip(pts, 0, [H - 1, W - 1])
        for r, c in {tuple(p) for p in pts}:
            cells.append(r * W + c)
            truth.append(k)
            room[r, c] = k
    order = np.argsort(cells)
    cells, truth = np.asarray(cells)[order], np.asarray(truth)[order]
    F, S, observed = observe(occ, room, cells, rng, concentration=None)
    model = SpCoA(n_concepts=3, n_positions=3, n_sweeps=60, random_state=0).fit(occ, F, S, observed, VOCAB)
    np.testing.assert_array_equal(model.observed_cells_, cells)
    assert adjusted_rand_score(truth, model.concepts_) > 0.95
    assert (np.bincount(model.concepts_, minlength=3) == 0).sum() == 1  # the surplus concept empties
    used = np.unique(model.components_)
    for m in centres:  # a used position component sits on each cluster
        assert np.linalg.norm(model.mu_[used] - (m + 0.5), axis=1).min() < 1.0
    lab = model.predict()
    c0, c1 = lab[6, 7], lab[13, 22]
    assert c0 != c1
    assert c0 == np.bincount(model.concepts_[truth == 0]).argmax()
    # the region around each centre belongs to its cluster (Gaussians over all free cells)
    assert (lab[3:10, 3:11] == c0).mean() > 0.95 and (lab[10:17, 18:26] == c1).mean() > 0.95
    assert model.mu_.shape == (3, 2) and model.Sigma_.shape == (3, 2, 2)
    np.testing.assert_allclose(model.phi_.sum(axis=1), 1.0)
    names = model.predicted_place_names(CLASS_WORDS)
    assert names[6, 7] == "kitchen" and names[13, 22] == "bedroom"


# ------------------------------------------------------------------ SpCoMapGAN


def test_spcomapgan_with_oracle_labels_both_rooms(home):
    occ, room, F, S, observed = home
    model = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=30, n_cycles=4, random_state=0)
    model.fit(occ, F, S, observed, VOCAB)
    free = occ == FREE
    truth = np.where(free, room, NO_LABEL)  # class 0 kitchen = room A, class 1 bedroom = room B
    np.testing.assert_array_equal(model.labels_, truth)  # unobserved cells included
    assert model.labels_.dtype == np.int8
    assert model.entropy_[free].max() < 0.05
    np.testing.assert_allclose(model.class_probs_[:, free].sum(axis=0), 1.0, rtol=1e-5)
    assert (model.class_probs_[:, ~free] == 0).all()
    assert model.place_word_of_class_[:2] == ["kitchen", "bedroom"]
    assert model.place_word_of_class_[2] == "toilet"  # never heard: the class's own name
    names = model.predicted_place_names()
    assert (names[room == 0] == "kitchen").all() and (names[room == 1] == "bedroom").all()
    assert (names[~free] == "").all()
    np.testing.assert_array_equal(place_word_class(names, CLASS_WORDS), truth)
    c = model.concept_of_class_
    assert c.shape == (3,) and len(set(c.tolist())) == 3
    assert model.class_of_concept_[c[0]] == 0 and model.class_of_concept_[c[1]] == 1
    assert model.cycle_labels_.shape == (4,) + occ.shape
    cond = model.condition_
    assert (cond[observed.reshape(occ.shape) & (room == 0)] == 0).all()
    assert (cond[~observed.reshape(occ.shape)] == NO_LABEL).all()


def test_spcomapgan_missing_room_stays_uncertain():
    occ, room = two_rooms()
    rng = np.random.default_rng(9)
    cells = sparse_cells(occ, room, rng, per_room=(14, 0))
    F, S, observed = observe(occ, room, cells, rng)
    model = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=20, n_cycles=3, output="mean", random_state=0)
    model.fit(occ, F, S, observed, VOCAB)
    assert (model.labels_[room == 0] == 0).all()
    np.testing.assert_allclose(model.entropy_[room == 1], np.log(3), rtol=1e-6)  # the double knows nothing
    assert model.entropy_[room == 0].max() < 0.05


def small_unet(L=3, G=16):
    torch.manual_seed(0)
    return UNetGenerator(L + 3, L, G, base_channels=8, max_channels=16)


def test_spcomapgan_with_real_unet_api_and_determinism(home):
    occ, room, F, S, observed = home
    gen = small_unet()
    gen.train()
    kw = dict(burn_in=10, n_cycles=3, n_concepts=4, random_state=123)
    a = SpCoMapGAN(ArrayGenerator(gen), CLASS_WORDS, **kw).fit(occ, F, S, observed, VOCAB)
    assert gen.training  # mode restored
    b = SpCoMapGAN(ArrayGenerator(gen), CLASS_WORDS, **kw).fit(occ, F, S, observed, VOCAB)
    np.testing.assert_array_equal(a.labels_, b.labels_)
    np.testing.assert_array_equal(a.class_probs_, b.class_probs_)
    np.testing.assert_array_equal(a.theta_, b.theta_)
    free = occ == FREE
    assert a.labels_.shape == occ.shape and (a.labels_[~free] == NO_LABEL).all()
    assert ((a.labels_[free] >= 0) & (a.labels_[free] < 3)).all()
    assert a.class_probs_.shape == (3,) + occ.shape
    np.testing.assert_allclose(a.class_probs_[:, free].sum(axis=0), 1.0, rtol=1e-5)
    assert (a.entropy_ >= 0).all() and (a.entropy_ <= np.log(3) + 1e-6).all()
    assert a.theta_.shape == (4, K) and a.w_.shape == (4, len(VOCAB))
    assert a.class_of_concept_.shape == (4,)
    assert len(a.place_word_of_class_) == 3
    # soft conditions run as well; a Generator as random_state works
    SpCoMapGAN(ArrayGenerator(gen), CLASS_WORDS, burn_in=5, n_cycles=2, soft_condition=True,
               random_state=np.random.default_rng(0)).fit(occ, F, S, observed, VOCAB)


def test_spcomapgan_on_a_checkpoint_and_without_observations(home, tmp_path):
    from spcomapgan.completion.checkpoint import load_generator, save_checkpoint

    occ, room, F, S, observed = home
    path = save_checkpoint(tmp_path / "g.pt", small_unet(), {"class_names": ["kitchen", "bedroom", "toilet"]})
    words = {"toilet": ["toilet", "restroom"], "bedroom": "bedroom", "kitchen": "kitchen"}
    generator, meta = load_generator(path, expected_grid_size=16)
    m = SpCoMapGAN(ArrayGenerator(generator), words, class_names=list(meta["class_names"]), burn_in=5, n_cycles=2,
                   random_state=0)
    assert m.resolved_place_words == CLASS_WORDS and m.n_concepts == 3
    m.fit(occ, F, S, observed, VOCAB)
    assert m.class_names_ == ["kitchen", "bedroom", "toilet"]
    with pytest.raises(ValueError, match="32x32"):
        load_generator(path, expected_grid_size=32)
    # no observation at all: the generator completes the bare occupancy
    none = np.zeros(occ.size, bool)
    e = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=3, n_cycles=2, random_state=0)
    e.fit(occ, F, S, none, VOCAB)
    assert (e.condition_ == NO_LABEL).all()
    np.testing.assert_allclose(e.entropy_[occ == FREE], np.log(3), rtol=1e-6)
    assert SimpleConceptModel(3, n_sweeps=2).fit(occ, F, S, none).assignments_.size == 0


def test_spcomapgan_checks_classes_grid_and_inputs(home):
    occ, room, F, S, observed = home
    gen = small_unet(L=4)
    with pytest.raises(ValueError, match="4 classes but class_place_words gives 3"):
        SpCoMapGAN(ArrayGenerator(gen), CLASS_WORDS)
    with pytest.raises(ValueError, match="built for 32x32"):
        SpCoMapGAN(ArrayGenerator(small_unet(L=3, G=32)), CLASS_WORDS, burn_in=1, n_cycles=1).fit(
            occ, F, S, observed, VOCAB)
    with pytest.raises(ValueError, match="output has shape"):
        SpCoMapGAN(lambda x: np.zeros((1, 2, 16, 16)), CLASS_WORDS, burn_in=1, n_cycles=1).fit(
            occ, F, S, observed, VOCAB
        )
    m = SpCoMapGAN(oracle_generator, CLASS_WORDS, burn_in=1, n_cycles=1)
    with pytest.raises(ValueError, match="vocabulary"):
        m.fit(occ, F, S, observed, None)
    with pytest.raises(ValueError, match="vocabulary"):
        m.fit(occ, F, S, observed, VOCAB[:-1])
    with pytest.raises(RuntimeError, match="not fitted"):
        m.predict()
    # class_place_words as a dict ordered by class_names, or defaults from class_names
    d = SpCoMapGAN(oracle_generator, {"bedroom": "bedroom", "kitchen": ["kitchen"], "toilet": ["toilet"]},
                   class_names=["kitchen", "bedroom", "toilet"])
    assert d.resolved_place_words == [["kitchen"], ["bedroom"], ["toilet"]]
    e = SpCoMapGAN(oracle_generator, class_names=["kitchen", "bedroom", "living_room"])
    assert e.resolved_place_words == [["kitchen"], ["bedroom"], ["living"]]
    with pytest.raises(ValueError, match="no entry"):
        SpCoMapGAN(oracle_generator, {"kitchen": "kitchen"}, class_names=["kitchen", "bedroom"])
    with pytest.raises(ValueError, match="class_place_words"):
        SpCoMapGAN(oracle_generator)


def test_spcomapgan_mrf_moves_region_boundaries_to_walls():
    occ, room = two_rooms()
    rng = np.random.default_rng(10)
    cells = sparse_cells(occ, room, rng, per_room=(14, 14))
    F, S, observed = observe(occ, room, cells, rng)
    plain = SpCoMapGAN(columns_generator, CLASS_WORDS, burn_in=20, n_cycles=3, random_state=0)
    plain.fit(occ, F, S, observed, VOCAB)
    assert (plain.labels_[room == 1] == 0).any()  # the double lets "kitchen" straddle the wall
    model = SpCoMapGANMRF(columns_generator, CLASS_WORDS, burn_in=20, n_cycles=3, random_state=0)
    model.fit(occ, F, S, observed, VOCAB)
    np.testing.assert_array_equal(model.gan_labels_, plain.labels_)
    free = occ == FREE
    np.testing.assert_array_equal(model.labels_, np.where(free, room, NO_LABEL))
    np.testing.assert_allclose(model.class_probs_[:, free].sum(axis=0), 1.0, rtol=1e-6)
    again = SpCoMapGANMRF(columns_generator, CLASS_WORDS, burn_in=20, n_cycles=3, random_state=0)
    np.testing.assert_array_equal(again.fit(occ, F, S, observed, VOCAB).class_probs_, model.class_probs_)
    # an oracle map that already respects the walls is left alone
    kept = SpCoMapGANMRF(oracle_generator, CLASS_WORDS, burn_in=20, n_cycles=2, random_state=1)
    np.testing.assert_array_equal(kept.fit(occ, F, S, observed, VOCAB).labels_, np.where(free, room, NO_LABEL))


# ------------------------------------------------------------------ determinism and checks


@pytest.mark.parametrize(
    "make",
    [
        lambda s: SimpleConceptModel(3, n_sweeps=10, random_state=s),
        lambda s: SpCoMapping(n_concepts=5, n_sweeps=10, random_state=s),
        lambda s: SpCoA(3, 3, n_sweeps=10, random_state=s),
    ],
)
def test_samplers_are_deterministic(home, make):
    occ, room, F, S, observed = home
    a = make(11).fit(occ, F, S, observed, VOCAB)
    b = make(11).fit(occ, F, S, observed, VOCAB)
    c = make(None).fit(occ, F, S, observed, VOCAB, random_state=11)  # seed given to fit
    np.testing.assert_array_equal(a.predict(), b.predict())
    np.testing.assert_array_equal(a.predict(), c.predict())
    np.testing.assert_array_equal(a.theta_, b.theta_)
    model = make(np.random.default_rng(0))
    first = model.fit(occ, F, S, observed).theta_.copy()
    assert not np.array_equal(first, model.fit(occ, F, S, observed).theta_)  # the Generator advanced


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: SimpleConceptModel(0), "n_concepts"),
        (lambda: SimpleConceptModel(3, alpha=-1.0), "alpha"),
        (lambda: SimpleConceptModel(3, alpha=[1.0, 2.0]), "alpha"),
        (lambda: SimpleConceptModel(3, beta=0.0), "beta"),
        (lambda: SimpleConceptModel(3, n_sweeps=1.5), "n_sweeps"),
        (lambda: SimpleConceptModel(3, init="kmeans"), "init"),
        (lambda: SimpleConceptModel(3, random_state="x"), "random_state"),
        (lambda: SpCoMapping(gamma=-0.1), "gamma"),
        (lambda: SpCoMapping(chi=float("nan")), "chi"),
        (lambda: SpCoA(3, 0), "n_positions"),
        (lambda: SpCoA(3, 3, Psi0=[[1.0, 2.0], [2.0, 1.0]]), "Psi0"),
        (lambda: SpCoA(3, 3, m0=[1.0]), "m0"),
        (lambda: SpCoMapGAN(oracle_generator, CLASS_WORDS, n_cycles=0), "n_cycles"),
        (lambda: SpCoMapGAN(oracle_generator, CLASS_WORDS, output="mode"), "output"),
        (lambda: SpCoMapGAN(42, CLASS_WORDS), "generator"),
        (lambda: SpCoMapGANMRF(oracle_generator, CLASS_WORDS, n_mrf_sweeps=3, mrf_burn_in=3), "mrf_burn_in"),
    ],
)
def test_hyperparameter_validation(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_input_validation(home):
    occ, room, F, S, observed = home
    m = SpCoMapping(n_concepts=3, n_sweeps=1)
    with pytest.raises(ValueError, match="F: expected shape"):
        m.fit(occ, F[:-1], S, observed)
    with pytest.raises(ValueError, match="observed: expected a boolean"):
        m.fit(occ, F, S, observed.astype(int))
    with pytest.raises(ValueError, match="non-negative"):
        m.fit(occ, -F, S, observed)
    with pytest.raises(ValueError, match="occupancy"):
        m.fit(np.full_like(occ, 7), F, S, observed)
    with pytest.raises(ValueError, match="vocabulary"):
        m.fit(occ, F, S, observed, ["a"])
    with pytest.raises(RuntimeError, match="not fitted"):
        SpCoMapping().predict()
