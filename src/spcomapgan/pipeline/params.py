"""The whole of ``params.yaml``: every top-level key and its model (:data:`SECTIONS`), and
:func:`validate_params`, the sections and the checks across them (:mod:`spcomapgan.pipeline.params_cross`).

Each model lives with the code that reads its section, so that a stage depends on its own
section's model only (``stages/<stage>.py`` passes it to ``stages/_common.main_section``) and
editing one section's schema reruns only that section's stages. This module brings them
together for what reads the whole file: the ``check_params`` stage (its output is constant, so
passing the check reruns nothing) and every composition of the commands
(:func:`spcomapgan.pipeline.compose.compose`). A new section is one model in its owner's
``params.py`` and one entry here; a new parameter one field of its section's model.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from spcomapgan.completion.conditions_params import ConditionsParams
from spcomapgan.completion.train_params import TrainModels
from spcomapgan.concepts.params import InferParams
from spcomapgan.core.params import ParamsError, Problem, Seed, raise_problems, section_problems, show
from spcomapgan.core.params import validate_section as validate_section_as
from spcomapgan.evaluation.inference_params import InferenceModelsParams
from spcomapgan.evaluation.report_params import ReportParams
from spcomapgan.evaluation.semantic_params import SemanticMappingParams
from spcomapgan.evaluation.tune_params import TuneParams
from spcomapgan.observe.params import ObserveParams
from spcomapgan.pipeline.params_cross import cross_problems
from spcomapgan.plans.params import PlansParams
from spcomapgan.raster.params import RasteriseParams
from spcomapgan.sessions.params import SessionParams

__all__ = ["SECTIONS", "ParamsError", "cross_problems", "validate_params", "validate_section"]

SECTIONS: dict[str, Any] = {
    "plans": PlansParams, "rasterise": RasteriseParams, "conditions": ConditionsParams, "train": TrainModels,
    "inference_models": InferenceModelsParams, "observe": ObserveParams, "infer": InferParams, "tune": TuneParams,
    "semantic_mapping": SemanticMappingParams, "session": SessionParams, "report": ReportParams, "seed": Seed,
}
"""Every top-level key of params.yaml -> its type (the model of its owner's params module)."""


def validate_section(name: str, value: Any, where: str = "params.yaml") -> None:
    """Raise :class:`ParamsError` unless ``value`` is a valid section ``name`` of params.yaml."""
    if name not in SECTIONS:
        raise ParamsError(f"{where}: unknown section '{name}' (sections: {', '.join(SECTIONS)})")
    validate_section_as(name, value, SECTIONS[name], where)


def validate_params(params: Any, where: str = "params.yaml") -> None:
    """Raise :class:`ParamsError` unless ``params`` (the whole file) is valid, sections and across."""
    if not isinstance(params, Mapping):
        raise ParamsError(f"{where}: expected a mapping of sections, got {show(params)}")
    problems: list[Problem] = [((k,), f"unknown section (sections: {', '.join(SECTIONS)})")
                               for k in params if k not in SECTIONS]
    valid = {}
    for name, model in SECTIONS.items():
        if name not in params:
            problems.append(((name,), "missing section (is params.yaml composed from conf/?)"))
            continue
        out, found = section_problems(name, model, params[name])
        problems += found
        if not found:
            valid[name] = out
    problems += list(cross_problems(valid))
    raise_problems(where, problems)
