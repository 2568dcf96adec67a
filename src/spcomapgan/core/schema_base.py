"""The parts of :mod:`spcomapgan.core.schema` every section uses: the choices, scalar types, the
:class:`Params` base model, :func:`check` / :func:`dispatch` and the one-line error messages.

The choices mirror registries in later layers, which ``core`` may not import (each line names
its source); ``tests/test_params_schema.py`` fails when one of them drifts.
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from collections.abc import Iterator, Mapping
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, Strict, StringConstraints, \
    TypeAdapter, ValidationError

MAX_SHOWN = 5
"""At most this many problems in one message (then ``... and N more``)."""

Loc = tuple
Problem = tuple[Loc, str]  # (key path, message)


class ParamsError(ValueError):
    """Bad parameters, as one line naming each full key; ``problems``: ``[(key, message), ...]``."""

    def __init__(self, message: str, problems: list[tuple[str, str]] | None = None):
        super().__init__(message)
        self.problems = problems or []


# --------------------------------------------------------------------------- choices (registries elsewhere)

PLAN_SOURCES = ("procedural", "houseexpo", "homes_r2v")  # plans.sources.SOURCES
PLAN_ROLES = ("living_room", "kitchen", "bedroom", "bathroom", "toilet", "washroom", "closet", "balcony",
              "corridor", "entrance")  # plans.procedural.config.ROLES
OUTLINE_KINDS = ("rect", "L", "T", "U")  # plans.procedural.config.OUTLINE_KINDS
TRAIN_MODES = ("sngan", "unet")  # completion.training.MODES
NORMS = ("batch", "instance", "none")  # completion.networks._NORMS
BASELINES = ("nn", "nn_wall")  # completion.baselines.METHODS
TOUR_PARAMS = {"greedy": (), "detour": ("p_detour", "p_revisit")}  # observe.tour.TOUR_POLICIES
DEFAULT_TOUR = "greedy"  # pipeline.observe.DEFAULT_TOUR
SCENE_ARCHS = ("resnet18", "alexnet")  # observe.scene_cnn.ARCHS
SAMPLERS = ("spcomapgan", "spcomapgan_mrf", "spcomapping", "spcoa")  # concepts.registry.SAMPLERS
INITS = ("kmeans++", "random")  # concepts.base.INITS
SEMANTIC_STATS = ("word_acc", "class_f1", "ari", "word_acc_far", "ari_far", "class_acc")  # evaluation.semantic_mapping
PARTS = ("all", "half")  # pipeline.observe.PARTS: every step of a run, or the first half
SEMANTIC_CONDITIONS = ("all", "half", "detour_all", "detour_half")  # evaluation.semantic_mapping.CONDITIONS
INFERENCE_STATS = ("acc", "acc_std", "ari", "ari_std")  # evaluation.inference_models.flat_metrics
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".svg", ".webp")  # evaluation.report.IMAGE_SUFFIXES
MAX_LABELS = 32767  # concepts.base.MAX_LABELS (int16 label grids)

# --------------------------------------------------------------------------- scalar types


def _power_of_two(v: int) -> int:
    if v < 16 or v & (v - 1):
        raise ValueError("expected a power of two >= 16")
    return v


def _whole(v: Any) -> Any:
    return int(v) if isinstance(v, float) and v.is_integer() else v  # the generator takes 3.0 rooms


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _devices(v: Any) -> Any:
    ok = ((isinstance(v, str) and v.strip() != "")
          or (isinstance(v, int) and not isinstance(v, bool) and (v >= 1 or v == -1))
          or (isinstance(v, list) and v and all(isinstance(d, int) and not isinstance(d, bool) and d >= 0 for d in v)))
    if not ok:
        raise ValueError("expected 'auto', a device count >= 1 (-1: all), a list of device indices or a string")
    return v


def _deterministic(v: Any) -> Any:
    if not isinstance(v, bool) and v != "warn":
        raise ValueError("expected true, false or 'warn'")
    return v


def _concentration(v: Any) -> Any:
    if not ((_number(v) and v > 0) or (isinstance(v, list) and v and all(_number(x) and x > 0 for x in v))):
        raise ValueError("expected a number > 0 or a non-empty list of them (one per label)")
    return v


def _psi0(v: Any) -> Any:
    matrix = (isinstance(v, list) and len(v) == 2
              and all(isinstance(r, list) and len(r) == 2 and all(_number(x) for x in r) for r in v))
    if not ((_number(v) and v > 0) or matrix):
        raise ValueError("expected a number > 0 or a 2 x 2 matrix")
    return v


def _stop_words(v: Any) -> Any:
    if not (v is None or v in ("english", "templates") or (isinstance(v, list) and all(isinstance(w, str) for w in v))):
        raise ValueError("expected 'english', 'templates', a list of words or null")
    return v


def _one_or_more(v: Any) -> Any:
    return [v] if isinstance(v, str) else v  # a single word for a list of one


PATTERNS = {
    r"^[^/\s]+$": "expected a name without '/' or spaces",
    r"^[a-z][a-z0-9]*$": "expected a tour name of lower-case letters and digits",
    r"^r\d+(\.\d+)?$": "expected a rate token such as 'r10' (100 x a rate of conditions.rates)",
    r"^r\d+(\.\d+)?_(clean|noisy)_(complete|missing)$":
        "expected a condition key 'r<percent>_<clean|noisy>_<complete|missing>', e.g. 'r10_clean_missing'",
}


def Pattern(pattern: str):  # noqa: N802 - a type
    assert pattern in PATTERNS, pattern
    return Annotated[str, Strict(), StringConstraints(pattern=pattern)]


Int = Annotated[int, Strict()]
Float = Annotated[float, Strict()]  # an integer is a number too
Bool = Annotated[bool, Strict()]
Str = Annotated[str, Strict(), StringConstraints(min_length=1)]
Name = Pattern(r"^[^/\s]+$")
Seed = Annotated[Int, Field(ge=0)]
PosInt = Annotated[Int, Field(ge=1)]
NonNegInt = Annotated[Int, Field(ge=0)]
PosFloat = Annotated[Float, Field(gt=0)]
NonNegFloat = Annotated[Float, Field(ge=0)]
Prob = Annotated[Float, Field(ge=0, le=1)]
Rate = Annotated[Float, Field(gt=0, le=1)]
Noise = Annotated[Float, Field(ge=0, lt=1)]
PowerOfTwo = Annotated[Int, AfterValidator(_power_of_two)]
RoomCount = Annotated[Int, BeforeValidator(_whole), Field(ge=2, le=16)]
Labels = Annotated[Int, Field(ge=1, le=MAX_LABELS)]
Names = list[Str]
Words = Annotated[Names, BeforeValidator(_one_or_more)]
Zones = list[list[Str]]
NameMap = dict[Name, Str]  # {id: printed name}
Devices = Annotated[Any, AfterValidator(_devices)]
Deterministic = Annotated[Any, AfterValidator(_deterministic)]
Concentration = Annotated[Any, AfterValidator(_concentration)]
PsiValue = Annotated[Any, AfterValidator(_psi0)]
StopWords = Annotated[Any, AfterValidator(_stop_words)]


def listed(values) -> str:
    return ", ".join(repr(v) for v in values)


def zone_problems(zones, loc: Loc) -> Iterator[Problem]:
    """A class in two zones of ``zones`` (completion.open_plan.zone_of_class)."""
    seen: dict[str, int] = {}
    for z, group in enumerate(zones or []):
        for name in group:
            if seen.get(name, z) != z:
                yield loc + (z,), f"class '{name}' is in two zones"
            seen[name] = z


# --------------------------------------------------------------------------- base model and checking


class Params(BaseModel):
    """A section (or part of one): unknown keys refused, then :meth:`checks` across its fields."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    def checks(self) -> Iterator[Problem]:
        """``(key below this model, message)`` for what the field types cannot check alone."""
        return iter(())

    def problems(self) -> Iterator[Problem]:
        for name in type(self).model_fields:
            yield from _nested(getattr(self, name), (name,))
        yield from self.checks()


def _nested(value: Any, loc: Loc) -> Iterator[Problem]:
    if isinstance(value, Params):
        for sub, msg in value.problems():
            yield loc + sub, msg
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _nested(v, loc + (k,))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            yield from _nested(v, loc + (i,))


_ADAPTERS: dict[str, TypeAdapter] = {}


def check(tp: Any, value: Any, loc: Loc = ()) -> tuple[Any, list[Problem]]:
    """``(validated value or None, problems)`` of ``value`` as type ``tp``, keys below ``loc``."""
    key = repr(tp)
    if key not in _ADAPTERS:
        _ADAPTERS[key] = TypeAdapter(tp)
    try:
        out = _ADAPTERS[key].validate_python(value)
    except ValidationError as exc:
        return None, [_pydantic_problem(err, tp, loc) for err in exc.errors(include_url=False)]
    return out, [(loc + sub, msg) for sub, msg in _nested(out, ())]


def dispatch(models: Mapping[str, type], tag: str, value: Any, loc: Loc, default: str | None = None) -> list[Problem]:
    """``value`` checked by ``models[value[tag]]``: a section whose kind names its model."""
    if not isinstance(value, Mapping):
        return [(loc, f"expected a mapping, got {show(value)}")]
    kind = value.get(tag, default)
    if kind not in models:
        got = "missing" if tag not in value else f"got {show(kind)}"
        return [(loc + (tag,), f"expected one of {listed(models)}, {got}")]
    return check(models[kind], dict(value), loc)[1]


def missing_values(value: Any, loc: Loc = ()) -> list[Problem]:
    """Hydra's mandatory ``???`` values left unset (e.g. ``observe/features=cnn`` without ``image_root``)."""
    if isinstance(value, str) and value == "???":
        return [(loc, f"missing value (??? in conf/): give it, e.g. `-o {key_name(loc)}=...`")]
    if isinstance(value, Mapping):
        return [p for k, v in value.items() for p in missing_values(v, loc + (k,))]
    if isinstance(value, list):
        return [p for i, v in enumerate(value) for p in missing_values(v, loc + (i,))]
    return []


# --------------------------------------------------------------------------- messages

_TYPE_TEXT = {
    "int_type": "expected an integer", "int_parsing": "expected an integer", "int_from_float": "expected an integer",
    "float_type": "expected a number", "float_parsing": "expected a number", "finite_number": "expected a finite number",
    "bool_type": "expected true or false", "bool_parsing": "expected true or false", "string_type": "expected a string",
    "string_too_short": "expected a non-empty string", "dict_type": "expected a mapping", "model_type": "expected a mapping",
    "model_attributes_type": "expected a mapping", "list_type": "expected a list", "tuple_type": "expected a list",
}
_CTX_TEXT = {"greater_than": "must be > {gt}", "greater_than_equal": "must be >= {ge}", "less_than": "must be < {lt}",
             "less_than_equal": "must be <= {le}", "too_short": "expected at least {min_length} item(s)",
             "too_long": "expected at most {max_length} item(s)", "literal_error": "expected {expected}"}


def show(value: Any) -> str:
    """``value`` as written in YAML, shortened."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif value is None:
        text = "null"
    elif isinstance(value, float):
        text = f"{value:g}"
    else:
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _unwrap(tp: Any) -> Any:
    while True:
        if typing.get_origin(tp) is Annotated:
            tp = typing.get_args(tp)[0]
        elif typing.get_origin(tp) in (typing.Union, types.UnionType):
            tp = next(a for a in typing.get_args(tp) if a is not type(None))
        else:
            return tp


def _fields_at(tp: Any, path: Loc) -> list[str]:
    """The keys of the model at ``path`` below type ``tp`` (for 'did you mean')."""
    for part in (*path, None):
        tp = _unwrap(tp)
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            if part is None:
                return list(tp.model_fields)
            if part not in tp.model_fields:
                return []
            tp = tp.model_fields[part].annotation
        elif typing.get_origin(tp) in (dict, list, tuple) and part is not None:
            args = typing.get_args(tp)
            tp = args[-1] if typing.get_origin(tp) is dict else args[0]
        else:
            return []
    return []


def _pydantic_problem(err: Mapping[str, Any], tp: Any, loc: Loc) -> Problem:
    kind, ctx, sub = err["type"], err.get("ctx") or {}, tuple(err["loc"])
    if sub and sub[-1] == "[key]":  # a bad key of a mapping: the key is the input
        sub = sub[:-1]
    if kind == "missing":
        return loc + sub, "missing (required)"
    if kind == "extra_forbidden":
        known = _fields_at(tp, sub[:-1])
        close = difflib.get_close_matches(str(sub[-1]), known, n=1, cutoff=0.6)
        hint = f" (did you mean '{close[0]}'?)" if close else (f" (known: {', '.join(known)})" if known else "")
        return loc + sub, "unknown parameter" + hint
    if kind == "string_pattern_mismatch":
        text = PATTERNS.get(ctx.get("pattern"), f"does not match {ctx.get('pattern')}")
    elif kind in _CTX_TEXT:
        text = _CTX_TEXT[kind].format(**{k: f"{v:g}" if isinstance(v, float) else v for k, v in ctx.items()})
    elif kind in _TYPE_TEXT:
        text = _TYPE_TEXT[kind]
    else:
        text = str(err["msg"]).removeprefix("Value error, ").removeprefix("Assertion failed, ")
    return loc + sub, f"{text}, got {show(err.get('input'))}"


def key_name(loc: Loc) -> str:
    """``("conditions", "rates", 0) -> "conditions.rates[0]"``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def raise_problems(where: str, problems: list[Problem]) -> None:
    """:class:`ParamsError` of ``problems`` (one line, at most :data:`MAX_SHOWN`), if any."""
    pairs = list(dict.fromkeys((key_name(loc), " ".join(msg.split())) for loc, msg in problems))
    if not pairs:
        return
    text = "; ".join(f"{k}: {m}" if k else m for k, m in pairs[:MAX_SHOWN])
    more = f"; ... and {len(pairs) - MAX_SHOWN} more" if len(pairs) > MAX_SHOWN else ""
    raise ParamsError(f"{where}: {text}{more}", pairs)
