"""The checks of params.yaml across sections (:func:`spcomapgan.pipeline.params.validate_params`): a
name or a value one section gives that another section must know (a generator that is a key of
``train``, a table's rate that is one of ``conditions.rates``, a tour of ``observe.tours``, ...).

:func:`cross_problems` takes the *validated* sections (the models of :data:`~spcomapgan.pipeline.params.SECTIONS`);
each check runs only when the sections it reads are valid, so a broken section is reported once.
Only ``check_params`` (and the compositions of the commands) run them: a stage checks its own section.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from typing import Any

from spcomapgan.completion.baselines import METHODS as BASELINES
from spcomapgan.completion.heldout_conditions import rate_token
from spcomapgan.concepts.params import InferParams, method_problems
from spcomapgan.core.params import Loc, Problem, listed, show

__all__ = ["CROSS_CHECKS", "cross_problems"]


def _train_problems(v: Mapping[str, Any]) -> Iterator[Problem]:
    """Names of trained models (the keys of ``train``) elsewhere, and the grid they train on."""
    train = v["train"]
    models = ", ".join(train)
    if v.get("inference_models"):
        for m in v["inference_models"].methods:
            if m not in train and m not in BASELINES:
                yield (("inference_models", "methods", m),
                       f"neither a key of train ({models}) nor a baseline ({', '.join(BASELINES)})")
    named = [(("infer", m, "generator"), s.get("generator")) for m, s in (v["infer"].sections() if v.get("infer") else {}).items()
             if isinstance(s, Mapping)]
    named += [(("session", "generator"), v["session"].generator)] if v.get("session") else []
    named += [(("report", "train_models", i), m) for i, m in enumerate(v["report"].train_models)] if v.get("report") else []
    for loc, name in named:
        if name is not None and name not in train:
            yield loc, f"'{name}' is not a key of train ({models})"
    yield from _warm_start_problems(train)
    grid = v["rasterise"].grid_size if v.get("rasterise") else None
    for name, s in train.items() if grid else ():
        if grid < 2 * s.bottleneck_size:
            yield ("train", name, "bottleneck_size"), f"needs rasterise.grid_size >= {2 * s.bottleneck_size}, got {grid}"
        if s.grid_size is not None and s.grid_size != grid:
            yield ("train", name, "grid_size"), f"must equal rasterise.grid_size ({grid}), got {s.grid_size}"


def _warm_start_problems(train: Mapping[str, Any]) -> Iterator[Problem]:
    """``warm_start``: another key of ``train`` with the same generator, no cycle, and the matching DVC dep."""
    models = ", ".join(train)
    net = ("base_channels", "max_channels", "bottleneck_size", "norm", "dropout", "seed_propagation", "spectral_norm")
    for name, s in train.items():
        loc = ("train", name, "warm_start")
        want = "data/params_checked.txt" if s.warm_start is None else f"data/models/{s.warm_start}"
        if s.warm_start_dep != want:
            yield (("train", name, "warm_start_dep"),
                   f"must be {want} (the folder dvc.yaml watches for warm_start), got {s.warm_start_dep}")
        if s.warm_start is None:
            continue
        if s.warm_start not in train:
            yield loc, f"'{s.warm_start}' is not a key of train ({models})"
            continue
        other = train[s.warm_start]
        diff = [k for k in net if getattr(other, k) != getattr(s, k)]
        if diff:
            pairs = ", ".join(f"{k}: {getattr(other, k)} vs {getattr(s, k)}" for k in diff)
            yield loc, f"'{s.warm_start}' has another generator ({pairs})"
        seen, cur = [name], s.warm_start
        while cur is not None and cur in train and cur not in seen:
            seen.append(cur)
            cur = train[cur].warm_start
        if cur in seen:
            yield loc, f"warm starts form a cycle: {' -> '.join(seen + [cur])}"


def _rate_problems(v: Mapping[str, Any]) -> Iterator[Problem]:
    """Rates of the tables that must be rates of ``conditions.rates``."""
    rates = v["conditions"].rates
    tokens = [rate_token(r) for r in rates]
    im = v.get("inference_models")
    if im and im.figure_condition.split("_")[0] not in tokens:
        yield ("inference_models", "figure_condition"), f"its rate is none of conditions.rates ({', '.join(tokens)})"
    if im and im.headline.rate not in tokens:
        yield ("inference_models", "headline", "rate"), f"expected one of {listed(tokens)}, got {show(im.headline.rate)}"
    report = v.get("report")
    if report and not any(math.isclose(report.bar_rate, r, rel_tol=1e-9) for r in rates):
        listed_rates = ", ".join(f"{r:g}" for r in rates)
        yield ("report", "bar_rate"), f"expected one of conditions.rates ({listed_rates}), got {report.bar_rate:g}"


def _observe_problems(v: Mapping[str, Any]) -> Iterator[Problem]:
    """Observation conditions and tours named by the tables and the tune stage."""
    observe, sm, tune = v["observe"], v.get("semantic_mapping"), v.get("tune")
    conditions = observe.conditions()
    named = [(("figure_conditions",), sm.figure_conditions), (("headline", "conditions"), sm.headline.conditions)] if sm else []
    for key, values in named:
        for i, c in enumerate(values):
            if c not in conditions:
                yield (("semantic_mapping", *key, i),
                       f"'{c}' is not an observation condition of observe.tours ({', '.join(conditions)})")
    if tune and tune.tour not in observe.tours:
        yield ("tune", "tour"), f"'{tune.tour}' is not a tour of observe.tours ({', '.join(observe.tours)})"


def _override_problems(infer: InferParams, overrides: Mapping[str, Mapping], loc: Loc,
                       under: Mapping[str, Mapping] | None = None) -> Iterator[Problem]:
    """``{method: settings}`` merged over ``infer.<method>`` (session.method_overrides, a search base),
    and over ``under``'s settings of that method where given (the taught homes' over the session's)."""
    sections = infer.sections()
    for method, extra in overrides.items():
        if method not in sections:
            yield loc + (method,), f"no such section infer.{method}"
            continue
        for sub, msg in method_problems({**sections[method], **(under or {}).get(method, {}), **extra}, ()):
            if sub[:1] and sub[0] in extra:
                yield loc + (method,) + sub, msg


def _infer_problems(v: Mapping[str, Any]) -> Iterator[Problem]:
    """The methods of ``infer`` as the table, the tune stage and the sessions use them."""
    infer, sm, tune, session = v["infer"], v.get("semantic_mapping"), v.get("tune"), v.get("session")
    for m in sm.methods if sm else ():
        if m not in infer.methods:
            yield ("semantic_mapping", "methods", m), "not a method of infer.methods (the infer stage writes its maps)"
    sections = infer.sections()
    for m in infer.methods if tune else ():
        if isinstance(sections.get(m), Mapping) and sections[m].get("tuned") is True and m not in tune.methods:
            yield ("infer", m, "tuned"), "tuned: true, but tune.methods has no entry for it"
    if session:
        yield from _override_problems(infer, session.method_overrides, ("session", "method_overrides"))
        if session.taught_homes:
            yield from _override_problems(infer, session.taught_homes.method_overrides,
                                          ("session", "taught_homes", "method_overrides"), session.method_overrides)
        search = session.validation.search if session.validation else {}
        yield from _override_problems(infer, {m: s.base for m, s in search.items()}, ("session", "validation", "search"))


def _vocab_problems(v: Mapping[str, Any]) -> Iterator[Problem]:
    """``observe.words.vocab`` keyed by classes of ``plans.classes`` (observe.words.WordModel);
    ``session.validation.words`` is for the procedural homes of the session benchmark only."""
    classes = v["plans"].classes
    words = v["observe"].words if v.get("observe") else None
    for c in (words.vocab or {}) if words else ():
        if c not in classes:
            yield ("observe", "words", "vocab", c), f"not one of plans.classes ({', '.join(classes)})"


CROSS_CHECKS = [("train", _train_problems), ("conditions", _rate_problems), ("observe", _observe_problems),
                ("infer", _infer_problems), ("plans", _vocab_problems)]
"""(section, its checks against the others): run when that section is valid."""


def cross_problems(valid: Mapping[str, Any]) -> Iterator[Problem]:
    """The checks across sections, on the validated sections ``valid`` (a section that failed is absent)."""
    for name, checks in CROSS_CHECKS:
        if valid.get(name) is not None:
            yield from checks(valid)
