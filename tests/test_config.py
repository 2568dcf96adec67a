"""params.yaml is the Hydra composition of conf/, and group swaps / overrides compose."""

from __future__ import annotations

import yaml
from conftest import ROOT

from spcomapgan.core.config import compose, load_params


def test_committed_params_yaml_is_fresh():
    fresh = compose(ROOT / "conf")
    committed = load_params(ROOT / "params.yaml")
    assert committed == fresh, "params.yaml is stale: run `spcomapgan compose` and commit it"


def test_overrides_and_group_swaps_compose():
    cfg = compose(ROOT / "conf", ["rasterise.grid_size=128", "plans=homes_r2v"])
    assert cfg["rasterise"]["grid_size"] == 128
    assert cfg["plans"]["source"] == "homes_r2v"
    # interpolations are resolved, as dvc exp run writes them
    assert cfg["plans"]["dep"] == cfg["plans"]["root"]
    assert compose(ROOT / "conf", ["plans=houseexpo"])["plans"]["source"] == "houseexpo"


def test_smoke_experiment_is_small():
    cfg = compose(ROOT / "conf", ["experiment=smoke"])
    assert sum(cfg["plans"]["splits"].values()) <= 50
    assert cfg["rasterise"]["grid_size"] <= 32


def test_every_stage_param_exists_in_params():
    """Each `params:` key that dvc.yaml declares is present, so a typo cannot silently untrack a param."""
    dvc = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    params = load_params(ROOT / "params.yaml")

    def lookup(key: str):
        node = params
        for part in key.split("."):
            assert isinstance(node, dict) and part in node, f"dvc.yaml declares unknown param '{key}'"
            node = node[part]

    stages = dvc["stages"]
    for name, stage in stages.items():
        for entry in stage.get("params", []):
            for key in ([entry] if isinstance(entry, str) else [k for d in [entry] for v in d.values() for k in v]):
                if "${" not in key:
                    lookup(key)
