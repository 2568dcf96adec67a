"""Hydra composition of ``conf/`` into ``params.yaml``, done the way ``dvc exp run`` does it.

DVC (with ``hydra.enabled``) calls ``hydra.compose(config_name="config", overrides)``
from ``conf/``, resolves interpolations and dumps the result to ``params.yaml``. Plain
``dvc repro`` does not compose, so the committed ``params.yaml`` must be kept in sync:
``spcomapgan compose`` rewrites it and a test fails when it is stale.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import yaml

from spcomapgan.core import io

HEADER = "# Composed from conf/ by `spcomapgan compose` (or `dvc exp run`). Edit conf/, not this file.\n"


def compose(conf_dir: str | Path = "conf", overrides: Sequence[str] = (), config_name: str = "config") -> dict[str, Any]:
    """The resolved config as plain Python containers."""
    # lazy: only `compose` needs Hydra (~0.2 s to import), not every stage's start-up
    from hydra import compose as hydra_compose  # lazy
    from hydra import initialize_config_dir  # lazy
    from omegaconf import OmegaConf  # lazy

    with initialize_config_dir(config_dir=str(Path(conf_dir).resolve()), version_base=None):
        cfg = hydra_compose(config_name=config_name, overrides=list(overrides))
    OmegaConf.resolve(cfg)
    return OmegaConf.to_container(cfg, resolve=True)


def dump(params: dict[str, Any]) -> str:
    return HEADER + yaml.safe_dump(params, sort_keys=False, default_flow_style=None, width=100)


def write_params(path: str | Path = "params.yaml", conf_dir: str | Path = "conf", overrides: Sequence[str] = ()) -> dict[str, Any]:
    params = compose(conf_dir, overrides)
    io.write_text(path, dump(params))
    return params


def load_params(path: str | Path = "params.yaml") -> dict[str, Any]:
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path} not found: run `spcomapgan compose` in the project root")
    return yaml.safe_load(path.read_text()) or {}


def section(name: str, path: str | Path = "params.yaml") -> dict[str, Any]:
    """One stage's section of ``params.yaml`` (each stage reads only its own)."""
    params = load_params(path)
    if name not in params:
        raise KeyError(f"{path}: no '{name}' section (is params.yaml composed from conf/?)")
    return params[name]
