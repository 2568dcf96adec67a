"""The ``infer`` section of params.yaml (conf/infer/default.yaml): its model, checked by the infer
stage: the method list and one section per method, checked by the model of its ``sampler``
(:data:`SAMPLER_SECTIONS`, one per sampler of :data:`spcomapgan.concepts.registry.SAMPLERS`).

A sampler's constructor is the one place its defaults are stated: a section model gives the
types and checks of its hyperparameters and takes every default from the signature
(:func:`~spcomapgan.core.params.signature_defaults`, :func:`~spcomapgan.core.params.defaults_from`;
``tests/test_params_schema.py`` names a parameter a model does not type), so a hyperparameter left out of a
section is the sampler's default in the checks as in the run. ``tune`` reuses these models
(:mod:`spcomapgan.evaluation.tune_params`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

from pydantic import AfterValidator, ConfigDict, Field

from spcomapgan.concepts.base import INITS, MAX_LABELS
from spcomapgan.concepts.registry import SAMPLERS
from spcomapgan.concepts.naming import GATE_METRICS, NAME_METRICS, NAME_POOLINGS
from spcomapgan.concepts.spcomapgan import CONDITIONS, NAMINGS
from spcomapgan.core.params import (Bool, Float, Int, Loc, Name, NameMap, NonNegFloat, NonNegInt, Params, PosFloat,
                                    PosInt, Problem, check, defaults_from, dispatch, finite_number, n_jobs_problems,
                                    signature_defaults)

__all__ = ["GAN_SAMPLERS", "SAMPLER_SECTIONS", "InferParams", "SamplerSection", "SpCoASection", "SpCoMapGANMRFSection",
           "SpCoMapGANSection", "SpCoMappingSection", "TunedSection", "method_problems"]

GAN_SAMPLERS = tuple(name for name, cls in SAMPLERS.items() if cls.needs_generator)
"""Samplers that complete maps with a trained generator (``needs_generator``): their sections name it."""

# given by the caller, not by a section (name_arrangement: map-session's session.arrangement)
_SKIP = ("class_place_words", "class_names", "random_state", "name_arrangement")
_GAN = signature_defaults(SAMPLERS["spcomapgan"], skip=_SKIP)
_MRF = signature_defaults(SAMPLERS["spcomapgan_mrf"], skip=_SKIP)
_SPCOMAPPING = signature_defaults(SAMPLERS["spcomapping"], skip=_SKIP)
_SPCOA = signature_defaults(SAMPLERS["spcoa"], skip=_SKIP)


def _concentration(v: Any) -> Any:
    if not ((finite_number(v) and v > 0) or (isinstance(v, list) and v and all(finite_number(x) and x > 0 for x in v))):
        raise ValueError("expected a number > 0 or a non-empty list of them (one per label)")
    return v


def _psi0(v: Any) -> Any:
    matrix = (isinstance(v, list) and len(v) == 2
              and all(isinstance(r, list) and len(r) == 2 and all(finite_number(x) for x in r) for r in v))
    if not ((finite_number(v) and v > 0) or matrix):
        raise ValueError("expected a number > 0 or a 2 x 2 matrix")
    return v


Labels = Annotated[Int, Field(ge=1, le=MAX_LABELS)]  # int16 label grids
Concentration = Annotated[Any, AfterValidator(_concentration)]
PsiValue = Annotated[Any, AfterValidator(_psi0)]
Gamma = Annotated[Float, Field(ge=0, le=150)]


class SamplerSection(Params):
    """What every ``infer.<method>`` sampler section shares (concepts.registry.build_sampler)."""

    sampler: Literal[tuple(SAMPLERS)]
    tuned: Literal[False] = False
    init: Literal[INITS]
    chi: PosFloat
    beta: PosFloat
    word_weight: PosFloat
    feature_weight: PosFloat


@defaults_from(_GAN)
class SpCoMapGANSection(SamplerSection):
    """``sampler: spcomapgan`` (concepts.spcomapgan.SpCoMapGAN; conf/infer/default.yaml)."""

    sampler: Literal["spcomapgan"]
    generator: Name | None = None  # a key of `train`; required in infer (method_problems)
    n_concepts: Labels | None
    alpha: PosFloat
    burn_in: NonNegInt
    n_cycles: PosInt
    align_min_count: NonNegFloat
    soft_condition: Bool
    output: Literal["final", "mean"]
    name_fallback: Bool
    condition: Literal[CONDITIONS]
    image_weight: NonNegFloat
    completion: Literal["argmax", "sample"]
    local_rho: Annotated[Float, Field(ge=0, le=0.999)]
    local_scale: PosFloat
    naming: Literal[NAMINGS]
    alignment: Literal["one_to_one", "best"]
    name_rho: Annotated[Float, Field(ge=0, le=0.999)]
    name_scale: PosFloat
    name_prior: NonNegFloat
    name_metric: Literal[NAME_METRICS]
    name_pooling: Literal[NAME_POOLINGS]
    name_gate: NonNegFloat
    name_share: NonNegFloat
    name_exclusion: Annotated[Float, Field(gt=0, le=1)]
    name_shared_classes: list[Name]
    name_gate_metric: Literal[GATE_METRICS]
    name_arrangement_weight: NonNegFloat
    name_gate_same: Annotated[Float, Field(ge=0, le=1)]
    name_prior_reach: NonNegFloat

    def checks(self):
        if self.condition == "words" and self.soft_condition:
            yield ("soft_condition",), "only with condition: concepts (word-anchored seeds are counts)"


@defaults_from(_MRF)
class SpCoMapGANMRFSection(SpCoMapGANSection):
    """``sampler: spcomapgan_mrf`` (concepts.spcomapgan.SpCoMapGANMRF; the rest as SpCoMapGAN)."""

    sampler: Literal["spcomapgan_mrf"]
    gamma: Gamma
    n_mrf_sweeps: PosInt
    mrf_burn_in: NonNegInt
    gan_weight: NonNegFloat
    obs_weight: NonNegFloat
    prob_floor: Annotated[Float, Field(gt=0, le=1)]

    def checks(self):
        yield from super().checks()
        if self.mrf_burn_in >= self.n_mrf_sweeps:
            yield ("mrf_burn_in",), f"must be < n_mrf_sweeps ({self.n_mrf_sweeps}), got {self.mrf_burn_in}"


@defaults_from(_SPCOMAPPING)
class SpCoMappingSection(SamplerSection):
    """``sampler: spcomapping`` (concepts.spcomapping.SpCoMapping)."""

    sampler: Literal["spcomapping"]
    n_concepts: Labels
    alpha: Concentration
    gamma: Gamma
    n_sweeps: NonNegInt
    init_unobserved: Literal["random", "nearest"]

    def checks(self):
        if isinstance(self.alpha, list) and len(self.alpha) != self.n_concepts:
            yield ("alpha",), f"a vector needs one entry per concept ({self.n_concepts}), got {len(self.alpha)}"


@defaults_from(_SPCOA)
class SpCoASection(SamplerSection):
    """``sampler: spcoa`` (concepts.spcoa.SpCoA)."""

    sampler: Literal["spcoa"]
    n_concepts: Labels
    n_positions: Labels
    alpha: Concentration
    gamma_pos: Concentration
    m0: Annotated[list[Float], Field(min_length=2, max_length=2)] | None
    kappa0: PosFloat
    nu0: Annotated[Float, Field(gt=1)] | None
    Psi0: PsiValue | None
    n_sweeps: NonNegInt
    cell_size: PosFloat

    def checks(self):
        for key, n in (("alpha", self.n_concepts), ("gamma_pos", self.n_positions)):
            value = getattr(self, key)
            if isinstance(value, list) and len(value) != n:
                yield (key,), f"a vector needs one entry per label ({n}), got {len(value)}"


class TunedSection(Params):
    """``tuned: true``: the section the tune stage chose (data/tuned/best.json, pipeline.infer.resolve_tuned)."""

    tuned: Literal[True]


SAMPLER_SECTIONS = {"spcomapgan": SpCoMapGANSection, "spcomapgan_mrf": SpCoMapGANMRFSection,
                    "spcomapping": SpCoMappingSection, "spcoa": SpCoASection}
"""Sampler name (a key of concepts.registry.SAMPLERS) -> the model of its sections."""


def method_problems(section: Any, loc: Loc, need_generator: bool = True) -> list[Problem]:
    """One ``infer.<method>`` section: ``tuned: true``, or a sampler and its hyperparameters."""
    if isinstance(section, Mapping) and section.get("tuned") is True:
        return check(TunedSection, dict(section), loc)[1]
    problems = dispatch(SAMPLER_SECTIONS, "sampler", section, loc)
    if (not problems and need_generator and section["sampler"] in GAN_SAMPLERS
            and section.get("generator") is None):
        problems.append((loc + ("generator",), "missing: the trained model (a key of `train`) it completes maps with"))
    return problems


class InferParams(Params):
    """``infer`` (conf/infer/default.yaml): the semantic-mapping methods; every other key is a method
    section (:func:`method_problems`)."""

    model_config = ConfigDict(extra="allow")
    every_method_has_a_section: ClassVar[bool] = True
    methods: Annotated[NameMap, Field(min_length=1)]
    count_scale: PosFloat = 100
    tfidf: Bool = False
    torch_threads: PosInt = 1
    n_jobs: Int | None = None  # worker processes: -1 every core, -2 all but one, ... (core.parallel.resolve_n_jobs)

    def sections(self) -> dict[str, Any]:
        return dict(self.model_extra or {})

    def checks(self):
        yield from n_jobs_problems(self.n_jobs)
        for name, section in self.sections().items():
            yield from method_problems(section, (name,))
        for name in self.methods if self.every_method_has_a_section else ():
            if name not in self.sections():
                yield ("methods", name), f"no section infer.{name} for this method"

