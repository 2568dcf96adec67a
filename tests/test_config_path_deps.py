"""The files a configuration names are dvc.yaml deps: changing them reruns the stages that read them.

The observe stage depends on ``observe.features.dep`` / ``weights_dep`` (the SIGVerse bank's
folder; a CNN's image folder and weights), the plans stage on ``plans.dep`` (a file source's
plan folder). Checked on dvc.yaml as DVC itself resolves it, for each configuration.
"""

from __future__ import annotations

import shutil

import pytest
from conftest import ROOT

from spcomapgan.pipeline.compose import write_params


_DEPS: dict[tuple[str, ...], dict[str, set[str]]] = {}  # by overrides: the default configuration is read by three tests


def _stage_deps(tmp_path, overrides) -> dict[str, set[str]]:
    if tuple(overrides) not in _DEPS:
        _DEPS[tuple(overrides)] = _resolve_stage_deps(tmp_path, overrides)
    return _DEPS[tuple(overrides)]


def _resolve_stage_deps(tmp_path, overrides) -> dict[str, set[str]]:
    shutil.copy(ROOT / "dvc.yaml", tmp_path / "dvc.yaml")
    write_params(tmp_path / "params.yaml", ROOT / "conf", overrides)
    from dvc.repo import Repo

    Repo.init(str(tmp_path), no_scm=True).close()  # `dvc init --no-scm`, without a second interpreter's start-up
    with Repo(str(tmp_path)) as repo:
        return {stage.name: {str(d.def_path) for d in stage.deps} for stage in repo.index.stages}


@pytest.mark.parametrize("overrides, stage, expected", [
    ([], "observe", {"src/spcomapgan/observe/features.py"}),
    (["observe/features=bank"], "observe", {"../shared/data/spcomapping_sigverse"}),
    (["observe/features=bank", "observe.features.root=/data/bank"], "observe", {"/data/bank"}),
    (["observe/features=cnn", "observe.features.image_root=/data/places", "observe.features.weights=/models/r18.pt"],
     "observe", {"/data/places", "/models/r18.pt"}),
    ([], "plans", {"src/spcomapgan/plans/procedural"}),
    (["plans=homes_r2v", "plans.root=/data/r2v"], "plans", {"/data/r2v"}),
    (["plans=houseexpo", "plans.root=/data/houseexpo"], "plans", {"/data/houseexpo"}),
], ids=["place-model", "bank", "bank-elsewhere", "cnn", "procedural", "homes-r2v", "houseexpo"])
def test_configured_paths_are_stage_deps(tmp_path, overrides, stage, expected):
    deps = _stage_deps(tmp_path, overrides)
    assert expected <= deps[stage], sorted(deps[stage])
    for other, paths in deps.items():  # and only the stage that reads them
        if other != stage:
            assert not ({p for p in expected if not p.startswith("src/")} & paths), other


def test_warm_starts_are_stage_deps(tmp_path):
    """A model that starts from another depends on that model's folder (dvc repro orders them and a
    retrained U-net retrains the SNGANs started from it); a model trained from scratch does not."""
    deps = _stage_deps(tmp_path, [])
    models = {name.split("@", 1)[1]: paths for name, paths in deps.items() if name.startswith("train@")}
    assert "data/models/unet" in models["sngan"] and "data/models/unet_noise" in models["sngan_noise"]
    assert "data/models/unet_paper" in models["sngan_paper"]
    assert not any(p.startswith("data/models/") for p in models["unet"] | models["unet_paper"])
