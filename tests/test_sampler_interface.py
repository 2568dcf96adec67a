"""The sampler interface (spcomapgan.concepts.base) on every registered sampler, the registry, and
the callers without per-method branches.

Each sampler of :data:`~spcomapgan.concepts.registry.SAMPLERS` is built through
:func:`~spcomapgan.concepts.registry.build_sampler` (as the ``infer`` stage and ``map-session``
build it) and fitted on the two-room home of ``test_concepts.py`` with a tiny, randomly
initialised ``UNetGenerator`` (in an ``ArrayGenerator``); then the contract of the module docstring of
:mod:`spcomapgan.concepts.base` is checked.
"""

from __future__ import annotations

import ast
import math

import numpy as np
import pytest
from conftest import ROOT
from test_concepts import CLASS_WORDS, VOCAB, observe, small_unet, sparse_cells, two_rooms

from spcomapgan.completion.networks import ArrayGenerator
from spcomapgan.concepts.base import ConceptSampler, entropy
from spcomapgan.concepts.registry import SAMPLERS, build_sampler, sampler_class
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.pipeline.infer import method_outputs

# small hyperparameters per registered sampler, to keep the tests fast; a sampler without a line
# here runs with its constructor's defaults
SMALL = {
    "spcomapgan": dict(burn_in=5, n_cycles=2, n_concepts=4),
    "spcomapgan_mrf": dict(burn_in=5, n_cycles=2, n_concepts=4, n_mrf_sweeps=4, mrf_burn_in=1),
    "spcomapping": dict(n_concepts=5, n_sweeps=5, init_unobserved="nearest"),
    "spcoa": dict(n_concepts=3, n_positions=3, n_sweeps=5),
}
CLASS_NAMES = ["kitchen", "bedroom", "toilet"]
CALLERS = ("src/spcomapgan/pipeline/infer.py", "src/spcomapgan/sessions/mapping.py",
           "src/spcomapgan/sessions/semantic_map.py", "src/spcomapgan/sessions/realspace.py")


@pytest.fixture(scope="module")
def home():
    occ, room = two_rooms()
    rng = np.random.default_rng(3)
    cells = sparse_cells(occ, room, rng)
    F, S, observed = observe(occ, room, cells, rng)
    return occ, F, S, observed


@pytest.fixture(scope="module", params=list(SAMPLERS))
def fitted(request, home):
    name = request.param
    cfg = {name: {"sampler": name, "generator": "tiny", **SMALL.get(name, {})}}
    model = build_sampler(name, cfg, {"tiny": ArrayGenerator(small_unet())}, CLASS_NAMES, CLASS_WORDS, seed=5)
    assert isinstance(model, ConceptSampler) and type(model) is SAMPLERS[name]
    occ, F, S, observed = home
    assert model.fit(occ, F, S, observed, vocabulary=VOCAB) is model
    return name, model, occ


def test_labels_and_fitted_attributes(fitted):
    _, model, occ = fitted
    free = occ == FREE
    L = model.cell_posterior().shape[-1]
    assert model.labels_.shape == occ.shape and np.issubdtype(model.labels_.dtype, np.integer)
    assert (model.labels_[~free] == NO_LABEL).all()
    assert ((model.labels_[free] >= 0) & (model.labels_[free] < L)).all()
    np.testing.assert_array_equal(model.predict(), model.labels_)
    assert model.vocabulary_ == VOCAB
    assert model.word_counts_.ndim == 2 and model.word_counts_.shape[1] == len(VOCAB)
    assert model.beta > 0


def test_cell_posterior_is_a_distribution_on_free_cells(fitted):
    _, model, occ = fitted
    free = occ == FREE
    post = model.cell_posterior()
    assert post.ndim == 3 and post.shape[:2] == occ.shape and post.dtype == np.float64
    assert (post >= 0).all()
    np.testing.assert_allclose(post[free].sum(axis=1), 1.0, rtol=1e-5)  # SpCoMapGAN's class_probs_ are float32
    assert (post[~free] == 0).all()


def test_entropy_is_that_of_the_posterior(fitted):
    _, model, occ = fitted
    free = occ == FREE
    ent = model.cell_entropy()
    post = model.cell_posterior()
    assert ent.shape == occ.shape and ent.dtype == np.float64
    assert (ent[~free] == 0).all()
    assert (ent >= 0).all() and (ent <= math.log(post.shape[-1]) + 1e-6).all()
    np.testing.assert_allclose(ent[free], entropy(post[free], axis=1), atol=1e-5)
    if model.has_entropy:
        assert model.entropy_.shape == occ.shape
        np.testing.assert_array_equal(model.entropy_, ent)
    else:
        assert not hasattr(model, "entropy_")


def test_names_classes_and_words(fitted):
    _, model, occ = fitted
    free = occ == FREE
    names = model.predicted_place_names(CLASS_WORDS)
    assert names.shape == occ.shape
    assert (names[~free] == "").all()
    known = {w for words in CLASS_WORDS for w in words} | {""}
    assert set(names[free].tolist()) <= known
    classes = model.class_labels(CLASS_WORDS)
    assert classes.shape == occ.shape and classes.dtype == np.int16
    assert (classes[~free] == NO_LABEL).all() and (classes < len(CLASS_WORDS)).all()
    wp = model.word_probs()
    assert wp.shape == (occ.size, len(VOCAB)) and (wp >= 0).all()
    np.testing.assert_allclose(wp[free.reshape(-1)].sum(axis=1), 1.0, rtol=1e-12)
    assert (wp[~free.reshape(-1)] == 0).all()


def test_infer_outputs_follow_has_entropy(fitted):
    _, model, occ = fitted
    labels, names, ent = method_outputs(model, CLASS_WORDS)
    assert labels.dtype == np.int16 and names.dtype.kind == "U" and ent.dtype == np.float32
    assert labels.shape == names.shape == ent.shape == occ.shape
    assert np.isnan(ent).all() != model.has_entropy


def test_needs_generator_matches_the_constructor():
    for name, cls in SAMPLERS.items():
        cfg = {name: {"sampler": name, **SMALL[name]}}
        if cls.needs_generator:
            with pytest.raises(KeyError):  # the section names no generator that was loaded
                build_sampler(name, cfg, {}, CLASS_NAMES, CLASS_WORDS, seed=0)
        else:
            assert isinstance(build_sampler(name, cfg, {}, CLASS_NAMES, CLASS_WORDS, seed=0), cls)


def test_unknown_sampler_is_refused():
    with pytest.raises(ValueError, match=r"infer\.mine\.sampler: unknown sampler 'kmeans'"):
        build_sampler("mine", {"mine": {"sampler": "kmeans"}}, {}, CLASS_NAMES, CLASS_WORDS, seed=0)
    with pytest.raises(ValueError, match="sampler"):
        sampler_class("nope")


def _code_strings(path) -> list[str]:
    """The string literals of a module, without docstrings and argument defaults."""
    tree = ast.parse((ROOT / path).read_text())
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                skip.add(id(body[0].value))
            # a class's attribute docstrings (a string statement after an assignment)
            skip.update(id(s.value) for s in body[1:] if isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            skip.update(id(d) for d in node.args.defaults + node.args.kw_defaults if d is not None)
    return [n.value for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in skip]


@pytest.mark.parametrize("path", CALLERS)
def test_callers_have_no_per_method_branch(path):
    # a per-method branch compares with, looks up or lists a method's name: an exact string literal
    found = [s for s in _code_strings(path) if s.strip().lower() in SAMPLERS]
    assert not found, f"{path}: method names in code {found}: use the sampler interface and the registry"
