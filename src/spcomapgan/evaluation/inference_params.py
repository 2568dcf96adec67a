"""The ``inference_models`` section of params.yaml (conf/inference_models/default.yaml): its model,
checked by the inference_models stage, and :data:`STATS`, the numbers of a row of its table
(:func:`spcomapgan.evaluation.inference_models.flat_metrics` writes them)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from spcomapgan.core.params import Name, NameMap, NonNegInt, Params, Pattern, PosInt, Str

__all__ = ["STATS", "InferenceHeadline", "InferenceModelsParams"]

STATS = ("acc", "acc_std", "ari", "ari_std")
"""A row's numbers per condition: mean and standard deviation over the test plans of accuracy and ARI."""

RateToken = Pattern(r"^r\d+(\.\d+)?$", "expected a rate token such as 'r10' (100 x a rate of conditions.rates)")
ConditionKey = Pattern(r"^r\d+(\.\d+)?_(clean|noisy)_(complete|missing)$",
                       "expected a condition key 'r<percent>_<clean|noisy>_<complete|missing>', e.g. 'r10_clean_missing'")


class InferenceHeadline(Params):
    rate: RateToken
    baseline: Name
    stats: Annotated[list[Literal[STATS]], Field(min_length=1)]


class InferenceModelsParams(Params):
    """``inference_models`` (conf/inference_models/default.yaml): the rows of Table III."""

    methods: Annotated[NameMap, Field(min_length=1)]
    batch_size: PosInt
    figure_plans: list[NonNegInt]
    figure_condition: ConditionKey
    dataset: Str = "procedural"
    headline: InferenceHeadline

    def checks(self):
        if self.headline.baseline not in self.methods:
            yield ("headline", "baseline"), f"'{self.headline.baseline}' is not a row of inference_models.methods"
