"""The ``tune`` section of params.yaml (conf/tune/default.yaml): its model, checked by the tune stage
(evaluation.tuning.check_tune_config checks it again as the search reads it).

Its base sections are ``infer`` sections, checked by the infer stage's models
(:mod:`spcomapgan.concepts.params`); the criterion's stats and the far-cell radius's default are
:mod:`spcomapgan.evaluation.semantic_stats`'s, the default tour the observe stage's
(:data:`spcomapgan.observe.tour.DEFAULT_TOUR`); :data:`DEFAULT_CRITERION` is the search's own.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field

from spcomapgan.concepts.params import InferParams, method_problems
from spcomapgan.core.params import Int, Name, NonNegFloat, Params, Str, n_jobs_problems
from spcomapgan.evaluation.semantic_stats import FAR_RADIUS_M, STATS
from spcomapgan.observe.tour import DEFAULT_TOUR

__all__ = ["DEFAULT_CRITERION", "Sensitivity", "TuneInferParams", "TuneParams", "TunedMethod"]

DEFAULT_CRITERION = ["word_acc", "ari"]
"""The criterion stats when ``tune.criterion`` is not given (evaluation.tuning.check_tune_config)."""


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
    criterion: Annotated[list[Literal[tuple(STATS)]], Field(min_length=1)] = DEFAULT_CRITERION
    tour: Name = DEFAULT_TOUR
    far_radius_m: NonNegFloat = FAR_RADIUS_M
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
