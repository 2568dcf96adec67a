"""The semantic-mapping method sections of :mod:`spcomapgan.core.schema`: one model per sampler of
``concepts.registry.SAMPLERS`` (defaults as its constructor's), ``infer`` and ``tune``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

from pydantic import ConfigDict, Field

from spcomapgan.core.schema_base import (
    DEFAULT_TOUR, INITS, SAMPLERS, SEMANTIC_STATS, Bool, Concentration, Float, Int, Labels, Loc, Name, NameMap,
    NonNegFloat, NonNegInt, Params, PosFloat, PosInt, Problem, PsiValue, Str, check, dispatch,
)

GAN_SAMPLERS = ("spcomapgan", "spcomapgan_mrf")
"""Samplers that complete maps with a trained generator (``needs_generator``)."""


class SamplerSection(Params):
    """What every ``infer.<method>`` sampler section shares (concepts.registry.build_sampler)."""

    sampler: Literal[SAMPLERS]
    tuned: Literal[False] = False
    init: Literal[INITS] = "kmeans++"
    chi: PosFloat = 1.0
    beta: PosFloat = 0.1
    word_weight: PosFloat = 1.0
    feature_weight: PosFloat = 1.0


class SpCoMapGANSection(SamplerSection):
    """``sampler: spcomapgan`` (concepts.spcomapgan.SpCoMapGAN; conf/infer/default.yaml)."""

    sampler: Literal["spcomapgan"]
    generator: Name | None = None  # a key of `train`; required in infer (method_problems)
    n_concepts: Labels | None = None
    alpha: PosFloat = 1.0
    burn_in: NonNegInt = 100
    n_cycles: PosInt = 10
    align_min_count: NonNegFloat = 0.5
    soft_condition: Bool = False
    output: Literal["final", "mean"] = "final"
    name_fallback: Bool = True
    condition: Literal["concepts", "words"] = "concepts"
    image_weight: NonNegFloat = 0.0
    completion: Literal["argmax", "sample"] = "argmax"
    local_rho: Annotated[Float, Field(ge=0, le=0.999)] = 0.0
    local_scale: PosFloat = 3.0
    naming: Literal["concept", "region"] = "concept"
    alignment: Literal["one_to_one", "best"] = "one_to_one"

    def checks(self):
        if self.condition == "words" and self.soft_condition:
            yield ("soft_condition",), "only with condition: concepts (word-anchored seeds are counts)"


class SpCoMapGANMRFSection(SpCoMapGANSection):
    """``sampler: spcomapgan_mrf`` (concepts.spcomapgan.SpCoMapGANMRF)."""

    sampler: Literal["spcomapgan_mrf"]
    gamma: Annotated[Float, Field(ge=0, le=150)] = 2.1
    n_mrf_sweeps: PosInt = 50
    mrf_burn_in: NonNegInt = 15
    gan_weight: NonNegFloat = 1.0
    obs_weight: NonNegFloat = 1.0
    prob_floor: Annotated[Float, Field(gt=0, le=1)] = 0.01

    def checks(self):
        yield from super().checks()
        if self.mrf_burn_in >= self.n_mrf_sweeps:
            yield ("mrf_burn_in",), f"must be < n_mrf_sweeps ({self.n_mrf_sweeps}), got {self.mrf_burn_in}"


class SpCoMappingSection(SamplerSection):
    """``sampler: spcomapping`` (concepts.spcomapping.SpCoMapping)."""

    sampler: Literal["spcomapping"]
    n_concepts: Labels = 120
    alpha: Concentration = 1e5
    gamma: Annotated[Float, Field(ge=0, le=150)] = 2.1
    n_sweeps: NonNegInt = 100
    init_unobserved: Literal["random", "nearest"] = "random"

    def checks(self):
        if isinstance(self.alpha, list) and len(self.alpha) != self.n_concepts:
            yield ("alpha",), f"a vector needs one entry per concept ({self.n_concepts}), got {len(self.alpha)}"


class SpCoASection(SamplerSection):
    """``sampler: spcoa`` (concepts.spcoa.SpCoA)."""

    sampler: Literal["spcoa"]
    n_concepts: Labels = 10
    n_positions: Labels = 10
    alpha: Concentration = 1.0
    gamma_pos: Concentration = 1.0
    m0: Annotated[list[Float], Field(min_length=2, max_length=2)] | None = None
    kappa0: PosFloat = 0.01
    nu0: Annotated[Float, Field(gt=1)] | None = None
    Psi0: PsiValue | None = None
    n_sweeps: NonNegInt = 100
    cell_size: PosFloat = 1.0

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


def method_problems(section: Any, loc: Loc, need_generator: bool = True) -> list[Problem]:
    """One ``infer.<method>`` section: ``tuned: true``, or a sampler and its hyperparameters."""
    if isinstance(section, Mapping) and section.get("tuned") is True:
        return check(TunedSection, dict(section), loc)[1]
    problems = dispatch(SAMPLER_SECTIONS, "sampler", section, loc)
    if (not problems and need_generator and section["sampler"] in GAN_SAMPLERS
            and section.get("generator") is None):
        problems.append((loc + ("generator",), "missing: the trained model (a key of `train`) it completes maps with"))
    return problems


def n_jobs_problems(n_jobs: int | None):
    """A section's ``n_jobs`` (as ``rasterise.n_jobs``): a count >= 1 or a negative count of cores."""
    if n_jobs == 0:
        yield ("n_jobs",), "expected a count >= 1, or -1 for every core (-2 all but one, ...), got 0"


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


class TuneInferParams(InferParams):
    """``tune.infer``: the parts of ``infer`` the search reads (the printed names, the count
    settings and the base sections), so not every method has its section here."""

    every_method_has_a_section: ClassVar[bool] = False


class TunedMethod(Params):
    """``tune.methods.<name>``: a base infer section and the values tried per hyperparameter."""

    base: Name
    grid: Annotated[dict[Str, Annotated[list[Any], Field(min_length=1)]], Field(min_length=1)]


class Sensitivity(Params):
    method: Name
    x: Str
    lines: Str


class TuneParams(Params):
    """``tune`` (conf/tune/default.yaml): the baselines' grid search on the validation homes
    (evaluation.tuning.check_tune_config)."""

    infer: TuneInferParams
    criterion: Annotated[list[Literal[SEMANTIC_STATS]], Field(min_length=1)] = ["word_acc", "ari"]
    tour: Name = DEFAULT_TOUR
    far_radius_m: NonNegFloat = 1.0
    methods: Annotated[dict[Name, TunedMethod], Field(min_length=1)]
    sensitivity: Sensitivity | None = None
    n_jobs: Int | None = None  # worker processes, as infer.n_jobs

    def checks(self):
        yield from n_jobs_problems(self.n_jobs)
        if len(set(self.criterion)) != len(self.criterion):
            yield ("criterion",), f"stats repeat in {self.criterion}"
        bases = self.infer.sections()
        for name, spec in self.methods.items():
            loc = ("methods", name)
            base = bases.get(spec.base)
            if not isinstance(base, Mapping) or "sampler" not in base:
                yield loc + ("base",), f"'{spec.base}' is not a sampler section of tune.infer ({', '.join(bases)})"
                continue
            for key, values in spec.grid.items():
                if key in ("sampler", "tuned") or key not in base:
                    yield loc + ("grid", key), f"infer.{spec.base} has no hyperparameter '{key}'"
                    continue
                if len({repr(v) for v in values}) != len(values):
                    yield loc + ("grid", key), f"values repeat in {values}"
                for i, v in enumerate(values):  # every grid point is a valid section
                    for sub, msg in method_problems({**base, key: v}, ()):
                        if sub[:1] == (key,):
                            yield loc + ("grid", key, i), msg
        yield from self._sensitivity_problems()

    def _sensitivity_problems(self):
        s = self.sensitivity
        if s is None:
            return
        if s.method not in self.methods:
            yield ("sensitivity", "method"), f"'{s.method}' is not a key of tune.methods"
            return
        grid = self.methods[s.method].grid
        for key in ("x", "lines"):
            if getattr(s, key) not in grid:
                yield ("sensitivity", key), f"'{getattr(s, key)}' is not a param of tune.methods.{s.method}.grid"
        if s.x == s.lines:
            yield ("sensitivity",), "x and lines must be different params"
        elif s.x in grid and not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in grid[s.x]):
            yield ("sensitivity", "x"), f"the values of {s.x} must be numbers"
