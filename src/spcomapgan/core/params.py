"""What every section of ``params.yaml`` is checked with: scalar types, the :class:`Params` base
model, :func:`check` / :func:`dispatch`, one section's validation and the one-line errors.

Each section's model lives with the code that reads the section (``plans/params.py``,
``raster/params.py``, ``completion/train_params.py``, ``concepts/params.py``, ...; the list is
:data:`spcomapgan.pipeline.params.SECTIONS`), so a stage depends on its own section's model and
on this module only: editing one section's schema reruns only that section's stages. The types
refuse what YAML would silently turn into something else (``true`` for an integer, ``'64'`` for
a number); ``extra="forbid"`` names a misspelt key; a model's ``checks()`` says what one field
cannot say alone. Errors are one :class:`ParamsError` (a ``ValueError``) on one line, naming every
full key (at most five)::

    params.yaml: rasterise.grid_size: expected a power of two >= 16, got 48

A choice is the ``Literal`` of the names its owner registers (``Literal[tuple(SOURCES)]``), and a
default is the one the owner's code states: :func:`defaults_from` fills a model's defaults from
the owner's defaults dict or from :func:`signature_defaults` of the constructor the section
configures, and a field no check reads may default to ``None``, meaning "absent: the code's
default" (an explicit ``null`` is still refused unless its type allows it). The models add types
and checks, not copies.
"""

from __future__ import annotations

import difflib
import inspect
import math
import types
import typing
from collections.abc import Iterator, Mapping
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, Strict, StringConstraints, \
    TypeAdapter, ValidationError, create_model

MAX_SHOWN = 5
"""At most this many problems in one message (then ``... and N more``)."""

Loc = tuple
Problem = tuple[Loc, str]  # (key path, message)


class ParamsError(ValueError):
    """Bad parameters, as one line naming each full key; ``problems``: ``[(key, message), ...]``."""

    def __init__(self, message: str, problems: list[tuple[str, str]] | None = None):
        super().__init__(message)
        self.problems = problems or []


# --------------------------------------------------------------------------- scalar types


def _power_of_two(v: int) -> int:
    if v < 16 or v & (v - 1):
        raise ValueError("expected a power of two >= 16")
    return v


def _one_or_more(v: Any) -> Any:
    return [v] if isinstance(v, str) else v  # a single word for a list of one


def finite_number(v: Any) -> bool:
    """``v`` is an int or float (not a bool), and finite."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


PATTERNS: dict[str, str] = {}
"""Regular expression of a :func:`Pattern` -> its error message (registered by :func:`Pattern`)."""


def Pattern(pattern: str, message: str):  # noqa: N802 - a type
    """A string matching ``pattern``; a mismatch reads ``<message>, got '<value>'``."""
    if PATTERNS.setdefault(pattern, message) != message:
        raise ValueError(f"pattern {pattern!r} registered twice with different messages")
    return Annotated[str, Strict(), StringConstraints(pattern=pattern)]


Int = Annotated[int, Strict()]
Float = Annotated[float, Strict()]  # an integer is a number too
Bool = Annotated[bool, Strict()]
Str = Annotated[str, Strict(), StringConstraints(min_length=1)]
Name = Pattern(r"^[^/\s]+$", "expected a name without '/' or spaces")
Seed = Annotated[Int, Field(ge=0)]
PosInt = Annotated[Int, Field(ge=1)]
NonNegInt = Annotated[Int, Field(ge=0)]
PosFloat = Annotated[Float, Field(gt=0)]
NonNegFloat = Annotated[Float, Field(ge=0)]
Prob = Annotated[Float, Field(ge=0, le=1)]
Rate = Annotated[Float, Field(gt=0, le=1)]
Noise = Annotated[Float, Field(ge=0, lt=1)]
PowerOfTwo = Annotated[Int, AfterValidator(_power_of_two)]
Names = list[Str]
Words = Annotated[Names, BeforeValidator(_one_or_more)]
Zones = list[list[Str]]
NameMap = dict[Name, Str]  # {id: printed name}


def listed(values) -> str:
    return ", ".join(repr(v) for v in values)


def n_jobs_problems(n_jobs: int | None) -> Iterator[Problem]:
    """A section's ``n_jobs`` (``rasterise``, ``infer``, ``tune``): a count >= 1 or a negative count of cores
    (core.parallel.resolve_n_jobs)."""
    if n_jobs == 0:
        yield ("n_jobs",), "expected a count >= 1, or -1 for every core (-2 all but one, ...), got 0"


def signature_defaults(cls: type | Any, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """The keyword defaults of ``cls``'s constructor (or of a function), the one place a model's
    defaults are stated: a section model's field reads ``alpha: PosFloat = DEFAULTS["alpha"]``.

    A constructor taking ``**kwargs`` passes them on to its base class's, so the bases' defaults
    follow (the class's own first). Parameters without a default, ``self`` and ``skip`` are left out.
    """
    fns = [c.__dict__["__init__"] for c in cls.__mro__ if "__init__" in c.__dict__] if isinstance(cls, type) else [cls]
    out: dict[str, Any] = {}
    for fn in fns:
        params = inspect.signature(fn).parameters.values()
        for p in params:
            if p.name != "self" and p.name not in skip and p.default is not p.empty:
                out.setdefault(p.name, p.default)
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    return out


def defaults_from(defaults: Mapping[str, Any]):
    """Class decorator of a :class:`Params` model: each of its fields named in ``defaults`` (the
    owner's, e.g. :func:`signature_defaults` of the class the section configures) defaults to that value.

    The class body gives those fields a type and no default (``alpha: PosFloat``), so the value is
    stated once, in the code that uses it; a field the body gives a default of its own as well is a
    ``TypeError`` at import. The model keeps ``defaults`` as ``owner_defaults``: a name there that
    is not a field (a new constructor parameter the model does not type yet) is refused in
    params.yaml as an unknown parameter, and ``tests/test_params_schema.py`` names it.
    """

    def apply(model: type[BaseModel]) -> type[BaseModel]:
        fields = model.model_fields
        own = vars(model).get("__annotations__", {})
        twice = sorted(k for k in defaults if k in own and not fields[k].is_required())
        if twice:
            raise TypeError(f"{model.__name__}: {twice} have a default of their own and the owner's")
        typed = {k: (Annotated[(fields[k].annotation, *fields[k].metadata)] if fields[k].metadata
                     else fields[k].annotation, v) for k, v in defaults.items() if k in fields}
        out = create_model(model.__name__, __base__=model, __module__=model.__module__, __doc__=model.__doc__,
                           **typed)
        out.owner_defaults = dict(defaults)
        return out

    return apply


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


_ADAPTERS: dict[int, tuple[Any, TypeAdapter]] = {}  # id(type) -> (the type, kept alive; its adapter)


def check(tp: Any, value: Any, loc: Loc = ()) -> tuple[Any, list[Problem]]:
    """``(validated value or None, problems)`` of ``value`` as type ``tp``, keys below ``loc``."""
    if id(tp) not in _ADAPTERS:
        _ADAPTERS[id(tp)] = (tp, TypeAdapter(tp))
    try:
        out = _ADAPTERS[id(tp)][1].validate_python(value)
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


def section_problems(name: str, model: Any, value: Any) -> tuple[Any, list[Problem]]:
    """``(validated section or None, problems)`` of section ``name`` of params.yaml as type ``model``;
    a ``???`` left unset is named once (not again as a bad value)."""
    unset = missing_values(value, (name,))
    out, problems = check(model, value, (name,))
    shadowed = {loc for loc, _ in unset}
    return out, unset + [p for p in problems if p[0] not in shadowed]


def validate_section(name: str, value: Any, model: Any, where: str = "params.yaml") -> None:
    """Raise :class:`ParamsError` unless ``value`` is a valid section ``name`` (type ``model``, from
    the section's owner) of params.yaml."""
    raise_problems(where, section_problems(name, model, value)[1])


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
