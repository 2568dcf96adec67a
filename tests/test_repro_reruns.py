"""What `dvc repro` reruns when a parameter changes, on a copy of :mod:`test_e2e`'s smoke build.

The reruns are a minute of subprocesses, so the background queue (tests/background.py) runs them
after the smoke build, on a copy of its folder, while the tests before this module run; the
tests here read what each command printed and wrote. The commands, in order: ``dvc status`` of
the fresh build; ``train.sngan_paper.max_epochs=1`` composed, ``dvc status``, ``dvc repro``; then
``infer.spcomapgan_mrf.n_mrf_sweeps=4`` composed over it, ``dvc repro``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from conftest import background_build
from projects import dvc, printed
from test_e2e import compose

pytestmark = pytest.mark.skipif(shutil.which("dvc") is None, reason="dvc is not installed")

# sngan_paper: no other model starts from it (the U-nets start the other SNGANs)
TRAIN_CHANGE = ("experiment=smoke", "train.sngan_paper.max_epochs=1")
INFER_CHANGE = (*TRAIN_CHANGE, "infer.spcomapgan_mrf.n_mrf_sweeps=4")


def rerun_a_copy(dest: Path, smoke: Path) -> None:
    """Copy the smoke build ``smoke`` to ``dest/repo`` and run the commands of the module
    docstring there, each one's output in ``dest/<step>.log``."""
    if not (smoke / "dvc.lock").is_file():
        raise AssertionError(f"the smoke build these reruns start from did not finish: {smoke}")
    repo = dest / "repo"
    shutil.copytree(smoke, repo, symlinks=True)
    (dest / "status.log").write_text(printed(dvc(repo, "status")))
    compose(repo, *TRAIN_CHANGE)
    (dest / "train_status.log").write_text(printed(dvc(repo, "status")))
    (dest / "train_repro.log").write_text(printed(dvc(repo, "repro")))
    compose(repo, *INFER_CHANGE)
    (dest / "infer_repro.log").write_text(printed(dvc(repo, "repro")))


@pytest.fixture(scope="module")
def reruns(request) -> Path:
    return background_build(request, "test_repro_reruns.py")


def ran_stages(log: str) -> set[str]:
    return {line.split("'")[1] for line in log.splitlines() if line.startswith("Running stage")}


def test_second_repro_does_nothing_and_a_param_reruns_only_its_stages(reruns):
    assert "up to date" in (reruns / "status.log").read_text()
    status = (reruns / "train_status.log").read_text()
    assert "train@sngan_paper:" in status and "train@sngan:" not in status and "rasterise:" not in status, status
    out = (reruns / "train_repro.log").read_text()
    # the semantic stages use other generators; check_params reruns on any change of params.yaml,
    # but its output is constant, so nothing else reruns because of it
    assert ran_stages(out) == {"check_params", "train@sngan_paper", "inference_models", "report"}, out
    curve = (reruns / "repo/reports/train/sngan_paper/metrics.csv").read_text().strip().splitlines()
    # below the header: the warm start's validation (epoch -1: unet_paper's generator), then the one epoch
    assert [row.split(",", 1)[0] for row in curve[1:]] == ["-1", "0"], curve


def test_changing_infer_reruns_only_inference_and_table(reruns):
    out = (reruns / "infer_repro.log").read_text()
    assert ran_stages(out) == {"check_params", "infer", "semantic_mapping", "report"}, out
