"""The typed schema of ``params.yaml``: every parameter checked before a stage touches its outputs.

One pydantic model per section (:data:`SECTIONS`; each docstring names its ``conf/`` file), with
scalar types that refuse what YAML would silently turn into something else (``true`` for an
integer, ``'64'`` for a number), ``extra="forbid"`` so that a misspelt key is named, and a
``checks()`` method per model for what one field cannot say alone (``rho_min <= rho``, a headline
method that is a row of its table). :func:`validate_params` adds the checks across sections
(:func:`cross_problems`: ``infer.<m>.generator`` is a key of ``train``, ``tune.tour`` is a tour of
``observe.tours``, ...). Errors are one :class:`ParamsError` (a ``ValueError``) on one line, naming
every full key (at most five)::

    params.yaml: rasterise.grid_size: expected a power of two >= 16, got 48

:func:`spcomapgan.core.config.compose` validates what it composes and
:func:`spcomapgan.core.config.section` the section a stage reads; ``stages/check_params.py``
validates the whole file. The shared types, the base model and the messages are
:mod:`spcomapgan.core.schema_base`, the method sections (``infer``, ``tune``)
:mod:`spcomapgan.core.schema_methods`, the checks across sections :mod:`spcomapgan.core.schema_cross`.
A new parameter is one field of its section's model (and a new choice one entry of its ``Literal``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, ConfigDict, Field

from spcomapgan.core.schema_base import (
    DEFAULT_TOUR, IMAGE_SUFFIXES, INFERENCE_STATS, NORMS, OUTLINE_KINDS, PARTS, PLAN_ROLES, PLAN_SOURCES, SCENE_ARCHS,
    SEMANTIC_CONDITIONS, SEMANTIC_STATS, TRAIN_MODES, Bool, Deterministic, Devices, Float, Int, Name, NameMap, Names,
    NonNegFloat, NonNegInt, Noise, Params, ParamsError, Pattern, PosFloat, PosInt, PowerOfTwo, Prob, Problem, Rate,
    RoomCount, Seed, StopWords, Str, Words, Zones, check, dispatch, listed, missing_values, raise_problems, show,
    zone_problems,
)
from spcomapgan.core.schema_cross import cross_problems, rate_token
from spcomapgan.core.schema_methods import InferParams, TuneParams

__all__ = ["ParamsError", "SECTIONS", "cross_problems", "validate_params", "validate_section"]

# --------------------------------------------------------------------------- plans, rasterise, conditions


class GeneratorParams(Params):
    """``plans.generator`` (conf/plans/procedural.yaml): plans.procedural.config.resolve_generator_config."""

    min_rooms: RoomCount = 3
    max_rooms: RoomCount = 12
    outline_weights: Annotated[dict[Literal[OUTLINE_KINDS], NonNegFloat], Field(min_length=1)] = {
        "rect": 0.4, "L": 0.25, "T": 0.15, "U": 0.2}
    wall_thickness: Annotated[Float, Field(gt=0, le=0.25)] = 0.12
    door_width: Annotated[Float, Field(ge=0.4, le=1.0)] = 0.8

    def checks(self):
        if self.min_rooms > self.max_rooms:
            yield ("min_rooms",), f"must be <= max_rooms ({self.max_rooms}), got {self.min_rooms}"
        if not any(w > 0 for w in self.outline_weights.values()):
            yield ("outline_weights",), "at least one weight must be > 0"


class PlanSplits(Params):
    train: Annotated[Int, Field(ge=-1)] = 0  # -1: every remaining plan (file sources)
    val: Annotated[Int, Field(ge=-1)] = 0
    test: Annotated[Int, Field(ge=-1)] = 0


class PlansParams(Params):
    """``plans`` (conf/plans/<source>.yaml): where the floor plans come from, the classes, the splits."""

    source: Literal[PLAN_SOURCES]
    root: Str | None = None
    dep: Str
    seed: Seed = 0
    splits: PlanSplits
    classes: Annotated[Names, Field(min_length=1, max_length=127)]  # int8 label grids
    category_map: dict[Str, Str | None]
    generator: GeneratorParams | None = None  # procedural only
    icons: Names | None = None  # homes_r2v only
    door_width_m: PosFloat | None = None  # homes_r2v only

    def checks(self):
        if len(set(self.classes)) != len(self.classes):
            yield ("classes",), f"classes repeat in {self.classes}"
        for key, value in self.category_map.items():
            if value is not None and value not in self.classes:
                yield ("category_map", key), f"'{value}' is not one of plans.classes"
        for key, source in (("generator", "procedural"), ("icons", "homes_r2v"), ("door_width_m", "homes_r2v")):
            if getattr(self, key) is not None and self.source != source:
                yield (key,), f"only for plans.source {source} (source is {self.source})"
        if self.source != "procedural":
            if self.root is None:
                yield ("root",), f"the {self.source} source needs the folder of its plans"
            return
        for split, n in self.splits:
            if n < 0:
                yield ("splits", split), f"must be a count >= 0 for the procedural source, got {n}"
        missing = [r for r in PLAN_ROLES if r not in self.category_map]
        unknown = [r for r in self.category_map if r not in PLAN_ROLES]
        if missing or unknown:
            yield ("category_map",), (f"the procedural source maps exactly the roles {', '.join(PLAN_ROLES)} "
                                      f"(missing {missing}, unknown {unknown})")
        for role, value in self.category_map.items():
            if value is None:
                yield ("category_map", role), "the procedural source needs a class for every role, got null"


class PreviewParams(Params):
    plans: PosInt = 16
    columns: PosInt = 8
    cell_px: PosInt = 4


class RasteriseParams(Params):
    """``rasterise`` (conf/rasterise/default.yaml): plans to G x G grids (raster.rasterise)."""

    grid_size: PowerOfTwo  # the U-Net halves it down to bottleneck_size (completion.networks)
    margin_cells: NonNegInt
    min_wall_cells: PosInt
    shard_size: PosInt
    strict: Bool = False
    n_jobs: Int | None = None  # -1: every core, -2: all but one, ... (raster.rasterise.resolve_n_jobs)
    preview: PreviewParams = PreviewParams()

    def checks(self):
        if self.n_jobs == 0:
            yield ("n_jobs",), "expected a count >= 1, or -1 for every core (-2 all but one, ...), got 0"
        if 2 * self.margin_cells >= self.grid_size:
            yield ("margin_cells",), f"2 * margin_cells must be < grid_size ({self.grid_size}), got {self.margin_cells}"


class ConditionsParams(Params):
    """``conditions`` (conf/conditions/default.yaml): the test conditions C_tmp (completion.heldout_conditions)."""

    rates: Annotated[list[Rate], Field(min_length=1)]
    noise: Noise
    seed: Seed
    splits: Annotated[list[Literal["train", "val", "test"]], Field(min_length=1)]

    def checks(self):
        if len({rate_token(r) for r in self.rates}) != len(self.rates):
            yield ("rates",), f"rates repeat in {self.rates}"
        if "test" not in self.splits:
            yield ("splits",), "must hold 'test' (the inference_models stage reads data/conditions/test.npz)"


# --------------------------------------------------------------------------- train, inference_models


class ModelSettings(Params):
    """``train.<model>`` (conf/train/model/<model>.yaml over base.yaml): one inference model;
    defaults as completion.training.DEFAULTS."""

    seed: Seed = 0
    mode: Literal[TRAIN_MODES] = "sngan"
    max_epochs: PosInt | None = 30
    max_steps: PosInt | None = None
    check_val_every_n_epoch: PosInt = 1
    accelerator: Str = "auto"
    devices: Devices = "auto"
    strategy: Str = "auto"
    num_nodes: PosInt = 1
    resume: Bool = True
    deterministic: Deterministic = True
    progress_bar: Bool = True
    log_every_n_steps: PosInt = 10
    num_threads: PosInt | None = None
    precision: Literal["auto", "32-true", "bf16-mixed"] = "32-true"
    compile: Literal["auto"] | Bool = False
    compile_min_batches: NonNegInt = 0  # compile: auto compiles only runs of at least this many batches
    checkpoint_name: Name = "generator.pt"
    lr: PosFloat = 2e-4
    lr_d: PosFloat | None = None
    betas: Annotated[list[Noise], Field(min_length=2, max_length=2)] = [0.5, 0.999]
    lr_schedule: Literal["constant", "cosine"] = "constant"
    warm_start: Name | None = None  # another train key: its generator starts this one
    warm_start_dep: Str = "data/params_checked.txt"  # dvc.yaml's dep: data/models/<warm_start>
    lambda_rec: NonNegFloat = 10.0
    lambda_adv: NonNegFloat = 1.0
    base_channels: PosInt = 24
    max_channels: PosInt = 128
    bottleneck_size: PosInt = 2
    norm: Literal[NORMS] = "batch"
    dropout: Noise = 0.0
    seed_propagation: Bool = False
    spectral_norm: Bool = True
    channels_last: Bool = True
    d_base_channels: PosInt = 16
    d_max_channels: PosInt = 128
    d_n_layers: PosInt = 3
    batch_size: PosInt = 32
    val_batch_size: PosInt | None = None
    num_workers: NonNegInt = 0
    # operational: the seed propagation in the data pipeline (false: in the generator's forward, the
    # pre-#14 placement kept for benchmarks/train_throughput.py); the weights are the same
    seeds_in_loader: Bool = True
    drop_last: Bool = False
    rho: Rate = 0.10
    rho_min: Rate | None = None
    noise: Noise = 0.0
    p_missing: Prob = 0.5
    p_path: Prob = 0.0
    path_steps: PosInt | None = None
    path_radius: NonNegInt = 0
    augment: Bool = True
    p_open: Prob = 0.0
    p_open_all: Prob = 0.0
    open_zones: Zones | None = None  # null: completion.open_plan.DEFAULT_ZONES
    val_rho: Rate | None = None
    val_noise: Noise | None = None
    val_missing: Bool = False
    val_plans: PosInt | None = None  # pipeline.train: null = every validation plan
    grid_size: PowerOfTwo | None = None  # when given, it must be rasterise.grid_size

    def checks(self):
        if self.max_epochs is None and self.max_steps is None:
            yield ("max_epochs",), "max_epochs and max_steps are both null: give one"
        if self.bottleneck_size & (self.bottleneck_size - 1):
            yield ("bottleneck_size",), f"expected a power of two, got {self.bottleneck_size}"
        for lo, hi in (("base_channels", "max_channels"), ("d_base_channels", "d_max_channels")):
            if getattr(self, hi) < getattr(self, lo):
                yield (hi,), f"must be >= {lo} ({getattr(self, lo)}), got {getattr(self, hi)}"
        if self.rho_min is not None and self.rho_min > self.rho:
            yield ("rho_min",), f"must lie in (0, rho = {self.rho:g}], got {self.rho_min:g}"
        if self.p_open + self.p_open_all > 1:
            yield ("p_open",), f"p_open + p_open_all must be <= 1, got {self.p_open:g} + {self.p_open_all:g}"
        yield from zone_problems(self.open_zones, ("open_zones",))


TrainModels = Annotated[dict[Name, ModelSettings], Field(min_length=1)]
"""``train`` (conf/train/default.yaml): model name -> :class:`ModelSettings`."""


class InferenceHeadline(Params):
    rate: Pattern(r"^r\d+(\.\d+)?$")
    baseline: Name
    stats: Annotated[list[Literal[INFERENCE_STATS]], Field(min_length=1)]


class InferenceModelsParams(Params):
    """``inference_models`` (conf/inference_models/default.yaml): the rows of Table III."""

    methods: Annotated[NameMap, Field(min_length=1)]
    batch_size: PosInt
    figure_plans: list[NonNegInt]
    figure_condition: Pattern(r"^r\d+(\.\d+)?_(clean|noisy)_(complete|missing)$")
    dataset: Str = "procedural"
    headline: InferenceHeadline

    def checks(self):
        if self.headline.baseline not in self.methods:
            yield ("headline", "baseline"), f"'{self.headline.baseline}' is not a row of inference_models.methods"


# --------------------------------------------------------------------------- observe


class TourGreedy(Params):
    policy: Literal["greedy"]


class TourDetour(Params):
    policy: Literal["detour"]
    p_detour: Prob = 0.3
    p_revisit: Prob = 0.3


TOURS = {"greedy": TourGreedy, "detour": TourDetour}  # observe.tour.TOUR_POLICIES


class FeaturesBase(Params):
    """What every features model has: the files dvc.yaml's observe stage depends on
    (observe.features.DEP_KEYS; required in ``observe.features``)."""

    dep: Str | None = None
    weights_dep: Str | None = None


class PlaceModelFeatures(FeaturesBase):
    """``observe.features`` with ``name: place_model`` (conf/observe/features/place_model.yaml)."""

    name: Literal["place_model"] = "place_model"
    n_scene_classes: Annotated[Int, Field(ge=2)] = 205
    concentration: PosFloat = 20.0
    shared: Zones | None = None
    seed: Seed = 0
    floor: PosFloat = 0.04
    shared_weight: Prob = 0.25
    common_weight: Prob = 0.3
    n_own: PosInt = 4
    n_shared: PosInt = 2
    n_common: NonNegInt = 4
    confusion: Prob = 0.1

    def checks(self):
        if self.shared_weight + self.common_weight >= 1:
            yield ("common_weight",), "shared_weight + common_weight must be < 1 (classes need mass of their own)"


class BankFeatures(FeaturesBase):
    """``name: bank`` (conf/observe/features/bank.yaml): Places205 outputs recorded in the SIGVerse homes."""

    name: Literal["bank"]
    root: Str
    homes: Names | None = None
    place_names: Names | None = None
    class_to_place: dict[Str, Str | None] | None = None
    max_distance: NonNegFloat = 0.5


class CnnFeatures(FeaturesBase):
    """``name: cnn`` (conf/observe/features/cnn.yaml): a local scene CNN on a labelled image folder."""

    name: Literal["cnn"]
    image_root: Str
    weights: Str
    arch: Literal[SCENE_ARCHS] = "resnet18"
    class_to_folder: dict[Str, Str] | None = None
    n_classes: PosInt | None = None
    batch_size: PosInt = 16
    extensions: Names = [".jpg", ".jpeg", ".png"]


FEATURES = {"place_model": PlaceModelFeatures, "bank": BankFeatures, "cnn": CnnFeatures}  # observe.features


class VocabEntry(Params):
    names: Words | None = None
    objects: Words | None = None
    local: Words | None = None

    def checks(self):
        if any("{person}" not in t for t in self.local or []):
            yield ("local",), "every local-name template needs '{person}'"


def _vocab_entry(v: Any) -> Any:
    return {"names": v} if isinstance(v, (str, list)) else v  # a list is the names alone


class WordsParams(Params):
    """``observe.words``, ``session.validation.words``: the utterance model (observe.words.WordModel)."""

    p_speak: Prob = 0.3
    word_noise: Noise = 0.0
    vocab: dict[Str, Annotated[VocabEntry, BeforeValidator(_vocab_entry)]] | None = None
    person_names: Names | None = None
    templates: dict[Str, Words] | None = None
    template_weights: dict[Str, NonNegFloat] | None = None
    p_primary: Prob = 0.6
    noise_classes: Literal["home", "all"] = "home"

    def checks(self):
        for kind in self.template_weights or {}:
            if self.templates is not None and kind not in self.templates:
                yield ("template_weights", kind), f"no templates of kind '{kind}' (kinds: {', '.join(self.templates)})"
        if self.template_weights is not None and not any(w > 0 for w in self.template_weights.values()):
            yield ("template_weights",), "at least one kind needs a positive weight"


class ObserveSplits(Params):
    val: PosInt  # homes of the tune stage
    test: PosInt  # homes of the infer stage


TourName = Pattern(r"^[a-z][a-z0-9]*$")


class ObserveParams(Params):
    """``observe`` (conf/observe/default.yaml): pseudo-observations of the val and test homes."""

    features: dict[str, Any]
    splits: ObserveSplits
    seeds: Annotated[list[Seed], Field(min_length=1)]
    n_steps: PosInt
    tours: Annotated[dict[TourName, Any], Field(min_length=1)]
    missing_fraction: Rate
    words: WordsParams | None = None

    def checks(self):
        yield from dispatch(FEATURES, "name", self.features, ("features",), default="place_model")
        for key in ("dep", "weights_dep"):
            if self.features.get(key) is None:
                yield ("features", key), "missing: the file or folder the observe stage depends on (dvc.yaml)"
        for name, spec in self.tours.items():
            yield from dispatch(TOURS, "policy", spec, ("tours", name))

    def conditions(self) -> list[str]:
        """The observation conditions of the tours (pipeline.observe.observation_conditions)."""
        tours = sorted(self.tours, key=lambda t: t != DEFAULT_TOUR)
        return [p if t == DEFAULT_TOUR else f"{t}_{p}" for t in tours for p in PARTS]


# --------------------------------------------------------------------------- semantic_mapping, session


class SemanticHeadline(Params):
    conditions: Annotated[list[Str], Field(min_length=1)]
    stats: Annotated[list[Literal[SEMANTIC_STATS]], Field(min_length=1)]
    methods: Annotated[list[Name], Field(min_length=1)]


class SemanticMappingParams(Params):
    """``semantic_mapping`` (conf/semantic_mapping/default.yaml): the rows of Table II and its figures."""

    methods: Annotated[NameMap, Field(min_length=1)]
    figure_homes: list[NonNegInt]
    figure_conditions: list[Str]
    far_radius_m: NonNegFloat
    dataset: Str = "procedural"
    headline: SemanticHeadline

    def checks(self):
        for i, m in enumerate(self.headline.methods):
            if m not in self.methods:
                yield ("headline", "methods", i), f"'{m}' is not a row of semantic_mapping.methods"


class SearchSpec(Params):
    base: dict[Str, Any] = {}
    grid: Annotated[dict[Str, Annotated[list[Any], Field(min_length=1)]], Field(min_length=1)]


class SessionValidation(Params):
    """``session.validation``: session-like observations of validation homes (benchmarks/session_validation.py)."""

    homes: PosInt
    trials: Annotated[list[Seed], Field(min_length=1)]
    n_steps: PosInt
    tour: dict[str, Any] | None = None
    p_open: Prob = 0.0
    p_open_all: Prob = 0.0
    open_zones: Zones | None = None
    far_m: NonNegFloat
    features: dict[str, Any]
    words: WordsParams
    passes: PosInt = 1
    search: dict[Name, SearchSpec] = {}

    def checks(self):
        if self.tour is not None:
            yield from dispatch(TOURS, "policy", self.tour, ("tour",))
        if self.p_open + self.p_open_all > 1:
            yield ("p_open",), f"p_open + p_open_all must be <= 1, got {self.p_open:g} + {self.p_open_all:g}"
        yield from zone_problems(self.open_zones, ("open_zones",))
        yield from dispatch(FEATURES, "name", self.features, ("features",), default="place_model")


class SessionParams(Params):
    """``session`` (conf/session/default.yaml): map-session, complete and the real-space benchmarks."""

    aliases: dict[Str, Words] = {}
    # metres around the visited home / snapping distance: a few metres at most (the map is
    # allocated at its resolution, so an absurd margin would be an absurd allocation)
    margin_m: Annotated[Float, Field(ge=0, le=10)] = 0.3
    snap_radius_m: Annotated[Float, Field(ge=0, le=10)] = 0.5
    count_scale: PosFloat = 100
    stop_words: StopWords = "english"
    min_region_m2: NonNegFloat = 0.25
    top_words: PosInt = 5
    eval_place_names: Names = []
    method_overrides: dict[Name, dict[Str, Any]] = {}
    generator: Name | None = None  # a key of `train`
    validation: SessionValidation | None = None


# --------------------------------------------------------------------------- report


class EmbedItem(Params):
    file: Str
    caption: Str | None = None

    def checks(self):
        if not (self.file.endswith(".md") or self.file.lower().endswith(IMAGE_SUFFIXES)):
            yield ("file",), f"'{self.file}' is neither markdown (.md) nor a figure ({', '.join(IMAGE_SUFFIXES)})"


def _embed_item(v: Any) -> Any:
    return {"file": v} if isinstance(v, str) else v


class ReportSection(Params):
    """``report.sections[i]``: a by-hand folder below reports/ (evaluation.report.validate_config)."""

    title: Str
    folder: Str
    text: Annotated[str, Field(strict=True)] | None = None
    embed: Annotated[list[Annotated[EmbedItem, BeforeValidator(_embed_item)]], Field(min_length=1)]

    def checks(self):
        norm = self.folder.strip().replace("\\", "/")
        if norm.startswith("/") or norm in (".", "..") or norm.startswith("../"):
            yield ("folder",), f"'{self.folder}' must be a path inside reports/"


class ComparisonRows(Params):
    reference: Name
    tuned: Name


class ComparisonTarget(Params):
    """``report.comparison.target``: ``condition``, ``baseline`` and ``<stat>: ratio`` entries."""

    model_config = ConfigDict(extra="allow")
    condition: Literal[SEMANTIC_CONDITIONS]
    baseline: Str

    def checks(self):
        ratios = dict(self.model_extra or {})
        if not ratios:
            yield (), f"give at least one <stat>: <ratio> (stats {', '.join(SEMANTIC_STATS)})"
        for stat, ratio in ratios.items():
            if stat not in SEMANTIC_STATS:
                yield (stat,), f"not a stat (stats {', '.join(SEMANTIC_STATS)})"
            elif isinstance(ratio, bool) or not isinstance(ratio, (int, float)) or not math.isfinite(ratio):
                yield (stat,), f"expected a ratio, got {show(ratio)}"


class Comparison(Params):
    """``report.comparison`` (evaluation.comparison.check_comparison)."""

    ours: Annotated[list[Name], Field(min_length=1)]
    baselines: dict[Str, ComparisonRows]
    stats: Annotated[list[Literal[SEMANTIC_STATS]], Field(min_length=1)]
    target: ComparisonTarget

    def checks(self):
        if self.target.baseline not in self.baselines:
            yield ("target", "baseline"), f"expected one of {listed(self.baselines)}, got {show(self.target.baseline)}"


class ReportParams(Params):
    """``report`` (conf/report/default.yaml): reports/index.md and the bar-plot data."""

    title: Str
    bar_rate: Rate
    train_models: Annotated[list[Name], Field(min_length=1)]
    labels: dict[Str, NameMap] = {}
    comparison: Comparison
    sections: list[ReportSection] = []

    def checks(self):
        folders = [s.folder for s in self.sections]
        if len(set(folders)) != len(folders):
            yield ("sections",), f"a folder is listed twice ({folders})"
        printed: dict[str, tuple[str, str]] = {}
        for group, names in self.labels.items():
            for method, name in names.items():
                other, printed_as = printed.get(method, (group, name))
                if printed_as != name:
                    yield ("labels", group, method), f"'{name}', but report.labels.{other} prints '{printed_as}'"
                printed.setdefault(method, (group, name))


# --------------------------------------------------------------------------- the file

SECTIONS: dict[str, Any] = {
    "plans": PlansParams, "rasterise": RasteriseParams, "conditions": ConditionsParams, "train": TrainModels,
    "inference_models": InferenceModelsParams, "observe": ObserveParams, "infer": InferParams, "tune": TuneParams,
    "semantic_mapping": SemanticMappingParams, "session": SessionParams, "report": ReportParams, "seed": Seed,
}
"""Every top-level key of params.yaml -> its type."""


def _section_problems(name: str, value: Any) -> tuple[Any, list]:
    unset = missing_values(value, (name,))
    out, problems = check(SECTIONS[name], value, (name,))
    shadowed = {loc for loc, _ in unset}
    return out, unset + [p for p in problems if p[0] not in shadowed]


def validate_section(name: str, value: Any, where: str = "params.yaml") -> None:
    """Raise :class:`ParamsError` unless ``value`` is a valid section ``name`` of params.yaml."""
    if name not in SECTIONS:
        raise ParamsError(f"{where}: unknown section '{name}' (sections: {', '.join(SECTIONS)})")
    raise_problems(where, _section_problems(name, value)[1])


def validate_params(params: Any, where: str = "params.yaml") -> None:
    """Raise :class:`ParamsError` unless ``params`` (the whole file) is valid, sections and across."""
    if not isinstance(params, Mapping):
        raise ParamsError(f"{where}: expected a mapping of sections, got {show(params)}")
    problems: list[Problem] = [((k,), f"unknown section (sections: {', '.join(SECTIONS)})")
                               for k in params if k not in SECTIONS]
    valid = {}
    for name in SECTIONS:
        if name not in params:
            problems.append(((name,), "missing section (is params.yaml composed from conf/?)"))
            continue
        out, found = _section_problems(name, params[name])
        problems += found
        if not found:
            valid[name] = out
    problems += list(cross_problems(valid))
    raise_problems(where, problems)

