"""``conf/`` composed into params.yaml's dict and checked as a whole: what ``spcomapgan compose``,
the commands (``map-session``, ``evaluate``, ``complete``), the benchmarks and the tests use.

:mod:`spcomapgan.core.config` composes (Hydra) and caches; the check is
:func:`spcomapgan.pipeline.params.validate_params`, every section's model and the checks
across sections, imported only when a composition is checked (pydantic and the models take
~0.3 s, the samplers' SciPy more), so a cached composition costs neither.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from spcomapgan.core import config

__all__ = ["check", "compose", "compose_cached", "write_params"]


def check(params: dict[str, Any], where: str) -> None:
    """:func:`spcomapgan.pipeline.params.validate_params` (a :data:`spcomapgan.core.config.Check`)."""
    from spcomapgan.pipeline.params import validate_params  # lazy: pydantic and every section's model

    validate_params(params, where=where)


def compose(conf_dir: str | Path = "conf", overrides: Sequence[str] = (), config_name: str = "config",
            validate: bool = True) -> dict[str, Any]:
    """The resolved config (:func:`spcomapgan.core.config.compose`), checked by :func:`check`
    (``validate=False``: unchecked, for tests of a stage's own checks)."""
    return config.compose(conf_dir, overrides, config_name, check=check if validate else None)


def compose_cached(conf_dir: str | Path = "conf", overrides: Sequence[str] = (),
                   config_name: str = "config") -> dict[str, Any]:
    """:func:`compose`, cached (:func:`spcomapgan.core.config.compose_cached`)."""
    return config.compose_cached(conf_dir, overrides, config_name, check=check)


def write_params(path: str | Path = "params.yaml", conf_dir: str | Path = "conf",
                 overrides: Sequence[str] = ()) -> dict[str, Any]:
    """params.yaml (``path``) written from :func:`compose`."""
    return config.write_params(path, conf_dir, overrides, check=check)
