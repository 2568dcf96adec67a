"""End to end: `dvc repro` with the smoke configuration in a temporary copy of the repository (what
reruns when a parameter changes: tests/test_repro_reruns.py, on a copy of this build)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, background_build
from projects import dvc, git

from spcomapgan.cli import main
from spcomapgan.core import io
from spcomapgan.core.config import load_params
from spcomapgan.pipeline.infer import run_infer

# the smoke pipeline's metrics, pinned: any change to a number of any table is a deliberate edit
# of this file (rewrite it with SPCOMAPGAN_UPDATE_PINNED=1 python -m pytest tests/test_e2e.py)
PINNED = ROOT / "tests" / "pinned" / "smoke_metrics.json"
PINNED_TABLES = ("inference_models", "semantic_mapping", "tune")
PINNED_TOLERANCE = 1e-4  # the metrics files round to 4 decimals

pytestmark = pytest.mark.skipif(shutil.which("dvc") is None, reason="dvc is not installed")


def compose(repo, *overrides: str) -> None:
    """``spcomapgan compose <overrides>`` run in ``repo``, in this process (its start-up in a fresh
    interpreter is tests/test_cli_startup.py's; the copy's code is the installed code)."""
    assert main(["compose", "--conf", str(repo / "conf"), "--out", str(repo / "params.yaml"), *overrides]) == 0


def build_smoke_repo(dest: Path) -> None:
    """A copy of the tracked (and untracked, not ignored) files in ``dest``, with the smoke params
    composed and ``dvc repro`` run."""
    # the report stage embeds the by-hand sections (reports/<folder>/, committed): copy those
    by_hand = tuple(f"reports/{s['folder']}/" for s in load_params(ROOT / "params.yaml")["report"]["sections"])
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split("\0")
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file() and (not rel.startswith(("data/", "reports/")) or rel.startswith(by_hand)):
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    (dest / "dvc.lock").unlink(missing_ok=True)
    git(dest, "init", "-q")
    compose(dest, "experiment=smoke")
    dvc(dest, "repro")


@pytest.fixture(scope="module")
def smoke_repo(request):
    """:func:`build_smoke_repo`'s folder: the build starts with the test session, in the background
    (conftest.BACKGROUND_BUILDS), and the tests wait here for it."""
    return background_build(request, "test_e2e.py")


def test_smoke_repro_builds_outputs(smoke_repo):
    stats = json.loads((smoke_repo / "reports/rasterise/stats.json").read_text())
    assert stats["grid_size"] == 32
    assert stats["splits"]["train"]["plans"] + stats["skipped"] >= 24
    assert (smoke_repo / "reports/rasterise/preview.png").stat().st_size > 1000
    with np.load(smoke_repo / "data/raster/train/shard_00000.npz") as z:
        assert z["occupancy"].shape[1:] == (32, 32)
        assert z["labels"].dtype == np.int8
    assert (smoke_repo / "data/raster/classes.json").exists()
    index = (smoke_repo / "reports/index.md").read_text()
    assert "Configuration hash" in index or "configuration hash" in index.lower()


def test_smoke_metrics_equal_the_pinned_values(smoke_repo):
    got = {t: json.loads((smoke_repo / f"reports/{t}/metrics.json").read_text()) for t in PINNED_TABLES}
    if os.environ.get("SPCOMAPGAN_UPDATE_PINNED") == "1":
        io.write_text(PINNED, json.dumps(got, indent=1, sort_keys=True) + "\n")
    pinned = json.loads(PINNED.read_text())
    assert sorted(pinned) == sorted(got)
    for table, values in pinned.items():
        assert sorted(got[table]) == sorted(values), f"{table}: other metric keys than pinned"
        off = {k: (got[table][k], v) for k, v in values.items()
               if (v is None) != (got[table][k] is None)
               or (v is not None and abs(got[table][k] - v) > PINNED_TOLERANCE)}
        assert not off, f"{table}: metrics moved from their pinned values (got, pinned): {off}"


def test_no_method_sees_the_ground_truth(smoke_repo, tmp_path):
    """Inference with the test homes' labels and rooms scrambled writes the same maps, byte for byte."""
    shutil.copytree(smoke_repo / "data/raster", tmp_path / "raster")
    rng = np.random.default_rng(0)
    for shard in sorted((tmp_path / "raster" / "test").glob("shard_*.npz")):
        with np.load(shard, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        n_classes = int(arrays["labels"].max()) + 1
        random_labels = rng.integers(0, n_classes, arrays["labels"].shape)
        arrays["labels"] = np.where(arrays["labels"] >= 0, random_labels, -1).astype(np.int8)
        arrays["rooms"] = np.where(arrays["rooms"] >= 0, rng.integers(0, 3, arrays["rooms"].shape), -1).astype(np.int16)
        io.write_npz(shard, arrays)
    cfg = load_params(smoke_repo / "params.yaml")["infer"]
    run_infer(cfg, obs_dir=smoke_repo / "data/observations", raster_dir=tmp_path / "raster",
              models_dir=smoke_repo / "data/models", out_dir=tmp_path / "maps",
              tuned_path=smoke_repo / "data/tuned/best.json")
    written = sorted(p.name for p in (smoke_repo / "data/semantic_maps").glob("*.npz"))
    assert written and written == sorted(p.name for p in (tmp_path / "maps").glob("*.npz"))
    for name in written:
        assert (tmp_path / "maps" / name).read_bytes() == (smoke_repo / "data/semantic_maps" / name).read_bytes(), name


def test_inference_table_written(smoke_repo):
    metrics = json.loads((smoke_repo / "reports/inference_models/metrics.json").read_text())
    for method in ("sngan", "unet", "nn", "nn_wall"):
        for cond in ("clean_complete", "noisy_missing"):
            value = metrics[f"{method}/r10/{cond}/acc"]
            assert value is None or 0.0 <= value <= 1.0
    table = (smoke_repo / "reports/inference_models/table.md").read_text()
    assert "SNGAN" in table and "NN" in table
    assert (smoke_repo / "reports/inference_models/examples.png").stat().st_size > 1000


def test_semantic_mapping_table_written(smoke_repo):
    metrics = json.loads((smoke_repo / "reports/semantic_mapping/metrics.json").read_text())
    for method in ("spcomapgan", "spcomapgan_noise", "spcomapgan_mrf", "spcomapping", "spcoa"):
        for cond in ("all", "half"):
            for stat in ("word_acc", "ari"):
                value = metrics[f"{method}/{cond}/{stat}"]
                assert value is None or -1.0 <= value <= 1.0
    assert "SpCoMapGAN" in (smoke_repo / "reports/semantic_mapping/table.md").read_text()
    assert (smoke_repo / "reports/semantic_mapping/maps.png").stat().st_size > 1000
    assert (smoke_repo / "reports/semantic_mapping/uncertainty.png").stat().st_size > 1000


def test_headline_metrics_are_the_dvc_metrics(smoke_repo):
    """`dvc metrics show` lists the headline files (a screenful), not the full tables."""
    im = json.loads((smoke_repo / "reports/inference_models/headline.json").read_text())
    full = json.loads((smoke_repo / "reports/inference_models/metrics.json").read_text())
    conds = ("clean_complete", "clean_missing", "noisy_complete", "noisy_missing")
    assert set(im) == {f"r10/{c}/{g}/{s}" for c in conds for g in ("best_learned", "nn_wall") for s in ("acc", "ari")} \
        | {f"r10/{c}/best_learned/method" for c in conds}
    for c in conds:
        best = im[f"r10/{c}/best_learned/method"]
        assert best in ("sngan", "sngan_noise", "unet", "unet_noise", "sngan_paper")
        assert im[f"r10/{c}/best_learned/acc"] == full[f"{best}/r10/{c}/acc"]
        assert im[f"r10/{c}/nn_wall/ari"] == full[f"nn_wall/r10/{c}/ari"]
    sm = json.loads((smoke_repo / "reports/semantic_mapping/headline.json").read_text())
    assert len(sm) == 16 and sm["half/spcomapgan_words/word_acc"] == \
        json.loads((smoke_repo / "reports/semantic_mapping/metrics.json").read_text())["spcomapgan_words/half/word_acc"]
    shown = dvc(smoke_repo, "metrics", "show", "--json").stdout
    assert "headline.json" in shown and "reports/inference_models/metrics.json" not in shown
