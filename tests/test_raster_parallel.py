"""Parallel rasterisation (``rasterise.n_jobs``): outputs byte-identical to the serial run's, skips and stops kept."""

from __future__ import annotations

import csv

import pytest
from conftest import ROOT

from spcomapgan.core import io
from spcomapgan.pipeline.compose import compose
from spcomapgan.pipeline.plans import run_plans
from spcomapgan.pipeline.rasterise import run_rasterise
from spcomapgan.plans import PlanError
from spcomapgan.raster import rasterise
from spcomapgan.raster.rasterise import BadPlanWarning, resolve_n_jobs

SPLITS = {"train": 30, "val": 6, "test": 6}
BAD_IDS = ["train_bad_record", "train_zero_extent"]


@pytest.fixture(scope="module")
def plans_dir(tmp_path_factory):
    """Procedural plans, with two bad ones among the train plans: an error record of the plans stage
    (a file that could not be read) and a plan whose rasterisation fails (zero extent)."""
    tmp = tmp_path_factory.mktemp("parallel")
    cfg = compose(ROOT / "conf", [f"plans.splits.{s}={n}" for s, n in SPLITS.items()])
    run_plans(cfg["plans"], tmp / "generated")
    out = tmp / "plans"
    out.mkdir()
    for name in ("classes.json", "val.jsonl.gz", "test.jsonl.gz"):
        (out / name).write_bytes((tmp / "generated" / name).read_bytes())
    records = list(io.read_jsonl_gz(tmp / "generated" / "train.jsonl.gz"))
    zero = dict(records[0], plan_id=BAD_IDS[1], source="zero.json", outline=[[1.0, 1.0]] * 3, walls=[], doors=[])
    records.insert(19, zero)
    records.insert(7, {"plan_id": BAD_IDS[0], "source": "bad.json", "error": {"field": "file", "reason": "truncated"}})
    with io.JsonlGzWriter(out / "train.jsonl.gz") as w:
        for rec in records:
            w.write(rec)
    return out


def _cfg(n_jobs: int, strict: bool = False) -> dict:
    # four plans a shard: the shards cut across the chunks, and the skipped plans shift them
    cfg = compose(ROOT / "conf", ["rasterise.grid_size=32", "rasterise.shard_size=4", "rasterise.preview.plans=8",
                                  f"rasterise.strict={strict}"])["rasterise"]
    return dict(cfg, n_jobs=n_jobs)


def _run(plans_dir, out, n_jobs):
    with pytest.warns(BadPlanWarning, match="skipped 2 bad plan") as caught:
        stats = run_rasterise(_cfg(n_jobs), plans_dir, out / "raster", out / "reports")
    assert len([w for w in caught if issubclass(w.category, BadPlanWarning)]) == 1
    return stats


def _files(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_parallel_outputs_are_byte_identical_to_serial(plans_dir, tmp_path, monkeypatch, capsys):
    serial = _run(plans_dir, tmp_path / "serial", 1)  # chunks of CHUNK_PLANS (128): one per split
    monkeypatch.setattr(rasterise, "CHUNK_PLANS", 5)  # several chunks per split, not aligned with the shards
    parallel = _run(plans_dir, tmp_path / "parallel", 2)
    serial_small_chunks = _run(plans_dir, tmp_path / "serial_5", 1)
    assert "rasterise train: 32plan" in capsys.readouterr().err  # progress, bad plans counted

    assert parallel == serial == serial_small_chunks
    a, b, c = (_files(tmp_path / d) for d in ("serial", "parallel", "serial_5"))
    assert sorted(a) == sorted(b) == sorted(c)
    assert {"raster/train/shard_00007.npz", "raster/train/index.csv", "raster/skipped.csv", "reports/stats.json",
            "reports/skipped.csv", "reports/preview.png"} <= set(a)
    different = [f for f in a if not a[f] == b[f] == c[f]]
    assert not different, f"n_jobs=2 wrote other bytes than n_jobs=1: {different}"

    assert serial["skipped"] == 2 and serial["splits"]["train"]["plans"] == SPLITS["train"]
    assert serial["splits"]["test"]["plans"] == SPLITS["test"]
    with open(tmp_path / "parallel" / "reports" / "skipped.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["plan_id"] for r in rows] == BAD_IDS
    assert [r["reason"] for r in rows] == ["truncated", "plan has zero extent"]
    index = (tmp_path / "parallel" / "raster" / "train" / "index.csv").read_text().splitlines()
    assert len(index) == 1 + SPLITS["train"] and not any(bad in "".join(index) for bad in BAD_IDS)


def test_strict_stops_at_the_first_bad_plan_for_any_n_jobs(plans_dir, tmp_path, monkeypatch):
    monkeypatch.setattr(rasterise, "CHUNK_PLANS", 3)
    messages = []
    for n_jobs in (1, 2):
        out = tmp_path / str(n_jobs)
        with pytest.raises(PlanError) as err:
            run_rasterise(_cfg(n_jobs, strict=True), plans_dir, out / "raster", out / "reports")
        messages.append(str(err.value))
        assert not (out / "raster").exists()
    assert messages[0] == messages[1] == "bad.json: field 'file': truncated"


def test_n_jobs_values():
    assert resolve_n_jobs(1) == 1 and resolve_n_jobs(3) == 3 and resolve_n_jobs(None) == 1
    assert resolve_n_jobs(-1) >= 1 and resolve_n_jobs(-1) - resolve_n_jobs(-2) in (0, 1)
    assert resolve_n_jobs(-1000) == 1
    for bad in (0, True, 1.5, "2"):
        with pytest.raises(ValueError, match="rasterise.n_jobs"):
            resolve_n_jobs(bad)
    assert resolve_n_jobs(compose(ROOT / "conf")["rasterise"]["n_jobs"]) >= 1
