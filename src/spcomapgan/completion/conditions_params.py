"""The ``conditions`` section of params.yaml (conf/conditions/default.yaml): its model, checked by
the conditions stage. A rate's name is :func:`spcomapgan.completion.heldout_conditions.rate_token`'s."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from spcomapgan.completion.heldout_conditions import rate_token
from spcomapgan.core.params import Noise, Params, Rate, Seed

__all__ = ["ConditionsParams"]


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
