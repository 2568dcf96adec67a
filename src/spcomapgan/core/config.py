"""Hydra composition of ``conf/`` into ``params.yaml``, done the way ``dvc exp run`` does it.

DVC (with ``hydra.enabled``) calls ``hydra.compose(config_name="config", overrides)``
from ``conf/``, resolves interpolations and dumps the result to ``params.yaml``. Plain
``dvc repro`` does not compose, so the committed ``params.yaml`` must be kept in sync:
``spcomapgan compose`` rewrites it and a test fails when it is stale.

Hydra's own errors (an override of a key that does not exist, a config group option that does
not exist) become one-line ``ValueError``s naming the override. What a composition is checked
with is the caller's ``check`` (``core`` does not know the sections: their models live with the
code that reads them): :mod:`spcomapgan.pipeline.compose` composes and checks the whole file
(:func:`spcomapgan.pipeline.params.validate_params`), and :func:`section` checks the one section
a stage reads with the model it passes (:func:`spcomapgan.core.params.validate_section`).
"""

from __future__ import annotations

import difflib
import hashlib
import importlib.util
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, Sequence

import yaml

from spcomapgan.core import io

Check = Callable[[dict[str, Any], str], None]
"""``check(params, where)``: raise (a ``ParamsError``, naming the key) unless a composition is valid."""

HEADER = "# Composed from conf/ by `spcomapgan compose` (or `dvc exp run`). Edit conf/, not this file.\n"


def compose(conf_dir: str | Path = "conf", overrides: Sequence[str] = (), config_name: str = "config", *,
            check: Check | None) -> dict[str, Any]:
    """The resolved config as plain Python containers, checked by ``check(params, where)``
    (``None``: unchecked, for tests of a stage's own checks).

    ``ValueError`` for a composition Hydra refuses, naming the override
    (``override 'foo.bar=1': no such parameter``); ``check``'s ``ParamsError`` (a ``ValueError``)
    for bad parameters.
    """
    # lazy: only `compose` needs Hydra (~0.2 s to import), not every stage's start-up
    from hydra.errors import HydraException  # lazy
    from omegaconf.errors import OmegaConfBaseException  # lazy

    overrides = list(overrides)
    try:
        params = _hydra_compose(conf_dir, overrides, config_name)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        raise ValueError(_composition_error(exc, overrides, conf_dir, config_name)) from None
    if check is not None:
        check(params, "composed parameters" + (f" (overrides {' '.join(overrides)})" if overrides else ""))
    return params


#: where :func:`compose_cached` keeps composed configurations (one small YAML file per key)
CACHE_ENV = "SPCOMAPGAN_CACHE_DIR"


def cache_dir() -> Path:
    """``$SPCOMAPGAN_CACHE_DIR``, else ``$XDG_CACHE_HOME/spcomapgan``, else ``~/.cache/spcomapgan``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "spcomapgan"


def _composition_key(conf_dir: Path, overrides: Sequence[str], config_name: str) -> str:
    """sha256 of everything a composition and its check depend on: every file under ``conf_dir``
    (names and bytes), the overrides and config name, this package's code (every ``.py`` file of
    ``spcomapgan``: every section's params module and the registries and signatures it reads;
    ~5 ms) and the installed Hydra and OmegaConf (their ``__init__.py``, which carries the version)."""
    h = hashlib.sha256(repr((list(overrides), config_name)).encode())
    package = Path(__file__).resolve().parents[1]
    code = [(str(p.relative_to(package)), p) for p in sorted(package.rglob("*.py"))]
    for name in ("hydra", "omegaconf"):
        spec = importlib.util.find_spec(name)
        path = Path(spec.origin) if spec and spec.origin else Path(name)
        code.append((path.name, path))
    named = [(str(p.relative_to(conf_dir)), p) for p in sorted(conf_dir.rglob("*")) if p.is_file()]
    for name, path in named + code:
        h.update(name.encode() + b"\0" + (path.read_bytes() if path.is_file() else b"-") + b"\0")
    return h.hexdigest()


def compose_cached(conf_dir: str | Path = "conf", overrides: Sequence[str] = (), config_name: str = "config", *,
                   check: Check) -> dict[str, Any]:
    """:func:`compose` checked by ``check``, kept in :func:`cache_dir` under a key of everything it
    depends on.

    Composing and checking take ~0.8-1 s (Hydra's defaults list, pydantic's models), most of a
    command such as ``map-session``; a cache hit reads one YAML file instead (~15 ms) and gives
    the same dict (``tests/test_config.py``). Any edit under ``conf_dir``, another override, or
    another version of the package's code, Hydra or OmegaConf is another key. Only successful,
    checked compositions are stored; a cache that cannot be read or written is skipped silently.
    """
    conf_dir = Path(conf_dir)
    overrides = list(overrides)
    try:
        path = cache_dir() / "compose" / f"{_composition_key(conf_dir, overrides, config_name)}.yaml"
    except OSError:  # an unreadable conf/ file: let compose name it
        return compose(conf_dir, overrides, config_name, check=check)
    try:
        cached = yaml.load(path.read_bytes(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
        if isinstance(cached, dict):
            return cached
    except (OSError, yaml.YAMLError):
        pass
    params = compose(conf_dir, overrides, config_name, check=check)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        io.write_text(path, yaml.safe_dump(params, sort_keys=False))
    except OSError:
        pass
    return params


def _hydra_compose(conf_dir: str | Path, overrides: list[str], config_name: str) -> dict[str, Any]:
    from hydra import compose as hydra_compose  # lazy
    from hydra import initialize_config_dir  # lazy
    from omegaconf import OmegaConf  # lazy

    with initialize_config_dir(config_dir=str(Path(conf_dir).resolve()), version_base=None):
        cfg = hydra_compose(config_name=config_name, overrides=overrides)
    OmegaConf.resolve(cfg)
    return OmegaConf.to_container(cfg, resolve=True)


def _override_of(overrides: Sequence[str], key: str) -> str | None:
    """The override (``key=value``, ``+key=value``, ``group@pkg=option``, ...) that sets ``key``."""
    for o in overrides:
        if o.split("=", 1)[0].lstrip("+~").split("@", 1)[0] == key:
            return o
    return None


def _did_you_mean(conf_dir: str | Path, config_name: str, missing_key: str) -> str | None:
    """The key of the plain composition closest to ``missing_key`` (a dotted key), if one is close."""
    parent, _, name = missing_key.rpartition(".")
    try:
        node: Any = _hydra_compose(conf_dir, [], config_name)
        for part in parent.split(".") if parent else ():
            node = node[part]
    except Exception:  # noqa: BLE001 - only a hint
        return None
    close = difflib.get_close_matches(name, [str(k) for k in node], n=1, cutoff=0.6) if isinstance(node, dict) else []
    return f"{parent}.{close[0]}" if close and parent else (close[0] if close else None)


def _composition_error(exc: Exception, overrides: Sequence[str], conf_dir: str | Path, config_name: str) -> str:
    """One line for an error of Hydra or OmegaConf while composing (module docstring)."""
    from hydra.errors import MissingConfigException, OverrideParseException  # lazy

    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    first = lines[0] if lines else type(exc).__name__
    if isinstance(exc, OverrideParseException):
        detail = [ln for ln in lines if not ln.startswith(("Error parsing override", "See "))]
        return f"override {exc.override!r}: cannot parse it ({detail[0] if detail else first}); expected KEY=VALUE"
    if isinstance(exc, MissingConfigException) and exc.missing_cfg_file:
        group, _, option = exc.missing_cfg_file.rpartition("/")
        override = _override_of(overrides, group)
        where = f"override '{override}'" if override else f"{conf_dir}: {first}"
        choices = f" (choices: {', '.join(exc.options)})" if exc.options else ""
        return f"{where}: no config '{option}' in group {group}{choices}"
    match = re.match(r"Could not override '([^']+)'", first)
    if match:
        key = match.group(1)
        override = _override_of(overrides, key) or key
        cause = getattr(exc.__cause__, "full_key", None)
        close = _did_you_mean(conf_dir, config_name, str(cause)) if cause else None
        hint = f"; did you mean '{close}'?" if close else ""
        return f"override '{override}': no such parameter{hint} (a new key needs '+': +{override.lstrip('+')})"
    key = getattr(exc, "full_key", None)
    with_overrides = f" with overrides {' '.join(overrides)}" if overrides else ""
    return f"composing {conf_dir}{with_overrides}: {f'{key}: ' if key else ''}{first}"


def dump(params: dict[str, Any]) -> str:
    return HEADER + yaml.safe_dump(params, sort_keys=False, default_flow_style=None, width=100)


def write_params(path: str | Path = "params.yaml", conf_dir: str | Path = "conf", overrides: Sequence[str] = (), *,
                 check: Check | None) -> dict[str, Any]:
    params = compose(conf_dir, overrides, check=check)
    io.write_text(path, dump(params))
    return params


def load_params(path: str | Path = "params.yaml") -> dict[str, Any]:
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path} not found: run `spcomapgan compose` in the project root")
    try:
        return yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({' '.join(str(exc).split())})") from None


def section(name: str, model: Any, path: str | Path = "params.yaml") -> dict[str, Any]:
    """One stage's section of ``params.yaml`` (each stage reads only its own), checked as ``model``
    (its owner's, e.g. :class:`spcomapgan.raster.params.RasteriseParams`) by
    :func:`~spcomapgan.core.params.validate_section` before it is returned."""
    from spcomapgan.core.params import validate_section  # lazy: pydantic, only where a section is read

    params = load_params(path)
    if name not in params:
        raise KeyError(f"{path}: no '{name}' section (is params.yaml composed from conf/?)")
    validate_section(name, params[name], model, where=str(path))
    return params[name]
