"""The ``plans`` section of params.yaml (conf/plans/<source>.yaml): its model, checked by the plans
stage (and by ``check_params`` with every other section, :mod:`spcomapgan.pipeline.params`).

The sources are :data:`spcomapgan.plans.sources.SOURCES`, the roles and outline kinds and the
generator's defaults :mod:`spcomapgan.plans.procedural.config`'s.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field

from spcomapgan.core.params import Float, Int, Names, NonNegFloat, Params, PosFloat, Seed, Str, defaults_from
from spcomapgan.plans.procedural.config import DEFAULT_GENERATOR, OUTLINE_KINDS, ROLES
from spcomapgan.plans.sources import SOURCES

__all__ = ["GeneratorParams", "PlanSplits", "PlansParams"]


def _whole(v: Any) -> Any:
    return int(v) if isinstance(v, float) and v.is_integer() else v  # the generator takes 3.0 rooms


RoomCount = Annotated[Int, BeforeValidator(_whole), Field(ge=2, le=16)]


@defaults_from(DEFAULT_GENERATOR)
class GeneratorParams(Params):
    """``plans.generator`` (conf/plans/procedural.yaml): plans.procedural.config.resolve_generator_config;
    defaults its DEFAULT_GENERATOR."""

    min_rooms: RoomCount
    max_rooms: RoomCount
    outline_weights: Annotated[dict[Literal[OUTLINE_KINDS], NonNegFloat], Field(min_length=1)]
    wall_thickness: Annotated[Float, Field(gt=0, le=0.25)]
    door_width: Annotated[Float, Field(ge=0.4, le=1.0)]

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

    source: Literal[tuple(SOURCES)]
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
        missing = [r for r in ROLES if r not in self.category_map]
        unknown = [r for r in self.category_map if r not in ROLES]
        if missing or unknown:
            yield ("category_map",), (f"the procedural source maps exactly the roles {', '.join(ROLES)} "
                                      f"(missing {missing}, unknown {unknown})")
        for role, value in self.category_map.items():
            if value is None:
                yield ("category_map", role), "the procedural source needs a class for every role, got null"
