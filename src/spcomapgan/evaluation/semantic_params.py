"""The ``semantic_mapping`` section of params.yaml (conf/semantic_mapping/default.yaml): its model,
checked by the semantic_mapping stage. The stats are :data:`spcomapgan.evaluation.semantic_stats.STATS`."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from spcomapgan.core.params import Name, NameMap, NonNegFloat, NonNegInt, Params, Str
from spcomapgan.evaluation.semantic_stats import STATS

__all__ = ["SemanticHeadline", "SemanticMappingParams"]


class SemanticHeadline(Params):
    conditions: Annotated[list[Str], Field(min_length=1)]
    stats: Annotated[list[Literal[tuple(STATS)]], Field(min_length=1)]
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
