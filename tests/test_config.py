"""params.yaml is the Hydra composition of conf/, and group swaps / overrides compose."""

from __future__ import annotations

import yaml
from conftest import ROOT

from spcomapgan.core.config import load_params
from spcomapgan.pipeline.compose import compose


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


def test_compose_cached_equals_compose_and_follows_every_input(tmp_path, monkeypatch):
    import shutil

    from spcomapgan.pipeline.compose import compose_cached

    monkeypatch.setenv("SPCOMAPGAN_CACHE_DIR", str(tmp_path / "cache"))
    conf = tmp_path / "conf"
    shutil.copytree(ROOT / "conf", conf)
    fresh = compose(conf, ["infer.spcomapgan.n_cycles=3"])
    assert compose_cached(conf, ["infer.spcomapgan.n_cycles=3"]) == fresh  # miss: composes and stores
    stored = list((tmp_path / "cache" / "compose").glob("*.yaml"))
    assert len(stored) == 1
    assert compose_cached(conf, ["infer.spcomapgan.n_cycles=3"]) == fresh  # hit: the stored file
    assert compose_cached(conf)["infer"]["spcomapgan"]["n_cycles"] != 3  # another override, another key
    # an edit under conf/ is another key, so the edit shows at once
    path = conf / "infer" / "default.yaml"
    path.write_text(path.read_text().replace("count_scale: 100", "count_scale: 7"))
    assert compose_cached(conf)["infer"]["count_scale"] == 7
    assert len(list((tmp_path / "cache" / "compose").glob("*.yaml"))) == 3


def test_compose_cached_checks_stores_only_good_compositions_and_survives_a_bad_cache(tmp_path, monkeypatch):
    import pytest

    from spcomapgan.pipeline.compose import compose_cached

    cache = tmp_path / "cache"
    monkeypatch.setenv("SPCOMAPGAN_CACHE_DIR", str(cache))
    with pytest.raises(ValueError, match="no such parameter"):
        compose_cached(ROOT / "conf", ["infer.no_such_key=1"])
    with pytest.raises(ValueError, match="n_cycles"):
        compose_cached(ROOT / "conf", ["infer.spcomapgan.n_cycles=-1"])  # the schema still checks
    assert not list(cache.rglob("*.yaml"))
    good = compose_cached(ROOT / "conf")
    (stored,) = cache.rglob("*.yaml")
    stored.write_text("{unclosed: [")  # a damaged file: composed again
    assert compose_cached(ROOT / "conf") == good
    monkeypatch.setenv("SPCOMAPGAN_CACHE_DIR", str(tmp_path / "a_file"))
    (tmp_path / "a_file").write_text("not a folder")  # an unusable cache: composed, nothing stored
    assert compose_cached(ROOT / "conf") == good
