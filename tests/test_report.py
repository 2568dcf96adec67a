"""The report stage: reports/index.md and the bar-plot data, built from the committed reports in a temp copy.

The copy's semantic-mapping table (table.csv, table.md, per_run.csv, metrics.json) is rewritten by the current
spcomapgan.evaluation.semantic_mapping from synthetic runs of every condition, so the report is tested against
the table that code writes, whether or not the committed one has been regenerated since.
"""

from __future__ import annotations

import csv
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import ROOT

from spcomapgan.core.config import dump, load_params
from spcomapgan.evaluation import report
from spcomapgan.evaluation import semantic_mapping as se

IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)")


def write_semantic_table(out_dir, conditions=tuple(se.CONDITIONS)):
    """The semantic-mapping table files of synthetic runs (the stage's methods, 2 homes x 2 seeds per condition)."""
    methods = dict(load_params(ROOT / "params.yaml")["semantic_mapping"]["methods"])
    rng = np.random.default_rng(0)
    rows = [{"method": m, "condition": c, "home": h, "plan_id": f"home_{h:02d}", "seed": seed,
             **{s: float(rng.uniform()) for s in se.STATS}, "far_frac": float(rng.uniform())}
            for m in methods for c in conditions for h in (0, 1) for seed in (0, 1)]
    per_run = pd.DataFrame(rows, columns=se.PER_RUN_COLUMNS)
    se.write_reports(out_dir, per_run, se.summarise(per_run), None, None, "procedural", list(methods),
                     labels=methods)


@pytest.fixture
def site(tmp_path):
    """A copy of the committed reports/ (without the report stage's own outputs, the semantic-mapping table
    rewritten by :func:`write_semantic_table`) and params.yaml."""
    reports = tmp_path / "reports"
    shutil.copytree(ROOT / "reports", reports, ignore=shutil.ignore_patterns("index.md", "plots", "per_*.csv"))
    write_semantic_table(reports / "semantic_mapping")
    shutil.copy2(ROOT / "params.yaml", tmp_path / "params.yaml")
    return reports, tmp_path / "params.yaml"


@pytest.fixture
def cfg():
    return load_params(ROOT / "params.yaml")["report"]


def test_index_embeds_every_table_and_figure(site, cfg):
    reports, params = site
    index = report.build_index(cfg, reports, params)
    tables = ["inference_models/table.md", "semantic_mapping/table.md"]
    tables += [f"{s['folder']}/{e['file']}" for s in report.validate_config(cfg)["sections"]
               for e in s["embed"] if e["file"].endswith(".md")]
    assert any(t.startswith("homes_r2v/") for t in tables)
    for rel in tables:
        text = (reports / rel).read_text()
        rows = [line for line in text.splitlines() if line.startswith("|")]
        assert rows, rel
        for line in rows:  # every table row, the paper's figures included, verbatim
            assert line in index, f"{rel}: {line}"
        if rel.endswith(("inference_models/table.md", "semantic_mapping/table.md")):  # Tables II and III quote the paper
            assert "The paper's figures" in text
    images = IMAGE.findall(index)
    expected = [p for p in report.required_inputs(cfg) if p.endswith(".png")]
    assert sorted(images) == sorted(expected)
    for rel in images + LINK.findall(index):
        if not rel.startswith("#"):
            assert (reports / rel).is_file(), f"broken link {rel}"
    for model in cfg["train_models"]:
        assert f"| `{model}` |" in index
    assert "dvc plots show" in index
    for title in ("## Configuration", "## Rasterisation", "## Inference models", "## Training",
                  "## Semantic mapping", "## HOME'S data set"):
        assert f"\n{title}" in index


def test_table_of_contents_links_resolve(site, cfg):
    index = report.build_index(cfg, *site)
    anchors = set(report._anchors(index).values())
    toc = re.findall(r"^- \[[^\]]+\]\(#([^)]+)\)$", index, flags=re.M)
    assert len(toc) == 7 + len(cfg["sections"])  # the pipeline's 7 sections, then the by-hand ones
    assert set(toc) <= anchors
    # GitHub de-duplicates repeated headings: the by-hand HOME'S tables repeat the procedural ones
    assert "the-papers-figures-table-iii" in anchors and "the-papers-figures-table-iii-1" in anchors


def test_output_is_deterministic_and_written_atomically(site, cfg):
    reports, params = site
    first = {p: p.read_bytes() for p in report.write_report(cfg, reports, params)}
    second = {p: p.read_bytes() for p in report.write_report(cfg, reports, params)}
    assert first == second
    assert sorted(p.relative_to(reports).as_posix() for p in first) == sorted(["index.md", *report.plot_files()])
    assert not list(reports.rglob("*.tmp"))
    text = (reports / "index.md").read_text()
    assert not re.search(r"20\d\d-\d\d-\d\d", text), "no dates in the index"


def test_hash_changes_with_a_param_and_not_with_the_layout(site, cfg):
    reports, params_path = site
    params = load_params(params_path)
    h = report.config_hash(params)
    assert re.fullmatch(r"[0-9a-f]{64}", h)
    index = report.build_index(cfg, reports, params_path)
    assert f"`{h}`" in index
    # same values, other layout and key order, comments: same hashes
    reordered = dict(reversed(list(params.items())))
    params_path.write_text("# a comment\n" + yaml.safe_dump(reordered, sort_keys=True, default_flow_style=False))
    assert report.config_hash(load_params(params_path)) == h
    assert report.section_hashes(load_params(params_path)) == report.section_hashes(params)
    assert f"`{h}`" in report.build_index(cfg, reports, params_path)  # (sections listed in file order)
    # one nested value changed: another hash, and only that section's hash changes
    changed = load_params(ROOT / "params.yaml")
    changed["train"]["unet"]["max_epochs"] += 1
    params_path.write_text(dump(changed))
    assert report.config_hash(changed) != h
    before, after = report.section_hashes(params), report.section_hashes(changed)
    assert [k for k in before if before[k] != after[k]] == ["train"]
    new_index = report.build_index(cfg, reports, params_path)
    assert f"`{h}`" not in new_index and f"`{report.config_hash(changed)}`" in new_index
    assert f"`{after['train'][:12]}`" in new_index


def test_plot_csvs_have_one_row_per_method(site, cfg):
    reports, params = site
    report.write_report(cfg, reports, params)
    with (reports / "inference_models/table.csv").open() as f:
        inference = list(csv.DictReader(f))
    with (reports / "semantic_mapping/table.csv").open() as f:
        semantic = list(csv.DictReader(f))
    for rel in report.plot_files():
        with (reports / rel).open() as f:
            rows = list(csv.DictReader(f))
        name = Path(rel).stem
        if name.startswith("inference_models_"):
            variant = name.removeprefix("inference_models_")
            expected = [r for r in inference if r["condition"] == f"r10_{variant}"]
            assert [r["acc"] for r in rows] == [r["acc_mean"] for r in expected]
            assert {r["rate"] for r in rows} == {"0.1"}
        else:
            condition = name.removeprefix("semantic_mapping_")
            expected = [r for r in semantic if r["condition"] == condition]
            for stat in se.STATS:
                assert [r[stat] for r in rows] == [r[f"{stat}_mean"] for r in expected]
                assert [r[f"{stat}_std"] for r in rows] == [r[f"{stat}_std"] for r in expected]
            assert [r["n_far"] for r in rows] == [r["n_far"] for r in expected]
        assert [r["id"] for r in rows] == [r["method"] for r in expected]
        assert len({r["method"] for r in rows}) == len(rows) > 0


def test_semantic_plot_files_cover_every_condition(site, cfg):
    reports, params = site
    assert report.SEMANTIC_CONDITIONS == ["all", "half", "detour_all", "detour_half"]
    semantic = [p for p in report.plot_files() if p.startswith("plots/semantic_mapping_")]
    assert semantic == [f"plots/semantic_mapping_{c}.csv" for c in ("all", "half", "detour_all", "detour_half")]
    header = ["method", "id", *(c for s in se.STATS for c in (s, f"{s}_std")), "n", "n_far"]
    # a table without the detour tour: its files hold the header only, the others their rows
    write_semantic_table(reports / "semantic_mapping", conditions=("all", "half"))
    tables = report.plot_tables(cfg, reports)
    for c in report.SEMANTIC_CONDITIONS:
        head, rows = tables[f"plots/semantic_mapping_{c}.csv"]
        assert head == header
        assert (len(rows) > 0) == (c in ("all", "half")), c
    # the pipeline's own sections (the by-hand HOME'S copy after them has its own detour rows)
    pipeline = report.build_index(cfg, reports, params).split("\n## HOME'S data set")[0]
    assert "Detour tour" not in pipeline and "(`half`)" in pipeline


def test_semantic_plot_rejects_an_unknown_condition(site, cfg):
    reports, _ = site
    path = reports / "semantic_mapping/table.csv"
    lines = path.read_text().splitlines()
    lines[1] = lines[1].replace(",all,", ",quarter,", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"unknown condition.*quarter"):
        report.plot_tables(cfg, reports)


def test_dvc_yaml_declares_the_stage_and_the_plots(cfg):
    dvc = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    stage = dvc["stages"]["report"]
    deps = set(stage["deps"])
    for rel in report.PIPELINE_INPUTS:
        assert f"reports/{rel}" in deps, rel
    assert dvc["stages"]["train"]["foreach"] == "${train}"  # one stage per key of `train`
    assert cfg["train_models"] == list(load_params(ROOT / "params.yaml")["train"])
    assert "reports/train" in deps  # every model's training curve
    report.check_stage_deps(cfg, ROOT / "dvc.yaml")
    assert {"params.yaml": []} in stage["params"], "the index hashes the whole params.yaml"
    outs = {k: v for o in stage["outs"] for k, v in o.items()}
    assert set(outs) == {"reports/index.md", *(f"reports/{p}" for p in report.plot_files())}
    assert all(v == {"cache": False} for v in outs.values())
    bars = [(pid, p) for d in dvc["plots"] for pid, p in d.items() if p.get("template") == "bar_horizontal"]
    files = {f for _, p in bars for f in p["y"]}
    assert files == {f"reports/{p}" for p in report.plot_files()}
    for pid, p in bars:
        for file, field in p["y"].items():
            header = (ROOT / file).read_text().splitlines()[0].split(",")
            assert field == "method" and p["x"] in header, pid


def test_check_stage_deps_wants_every_section_folder(tmp_path, cfg):
    dvc = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    dvc["stages"]["report"]["deps"].remove("reports/homes_r2v")
    (tmp_path / "dvc.yaml").write_text(yaml.safe_dump(dvc))
    with pytest.raises(ValueError, match=r"reports/homes_r2v"):
        report.check_stage_deps(cfg, tmp_path / "dvc.yaml")


@pytest.mark.parametrize("rel, words", [
    ("inference_models/table.md", "dvc repro inference_models"),
    ("rasterise/stats.json", "dvc repro rasterise"),
    ("semantic_mapping/uncertainty.png", "dvc repro semantic_mapping"),
    ("train/unet/metrics.csv", "train@unet"),
    ("homes_r2v/semantic_mapping/table.md", "report.sections"),
])
def test_a_missing_input_names_the_file(site, cfg, rel, words):
    reports, params = site
    (reports / rel).unlink()
    with pytest.raises(FileNotFoundError, match=re.escape(str(reports / rel))) as err:
        report.write_report(cfg, reports, params)
    assert words in str(err.value)
    assert not (reports / "index.md").exists()


def test_a_missing_section_folder_is_an_error(site, cfg):
    reports, params = site
    cfg = {**cfg, "sections": [{"title": "Real space", "folder": "elsewhere", "embed": ["realspace.md"]}]}
    with pytest.raises(FileNotFoundError, match=r"elsewhere.*list only folders that exist"):
        report.build_index(cfg, reports, params)


def test_a_by_hand_section_rebases_links_and_headings(site, cfg):
    reports, params = site
    (reports / "robot/pics").mkdir(parents=True)
    shutil.copy2(reports / "rasterise/preview.png", reports / "robot/pics/room.png")
    (reports / "robot/realspace.md").write_text(
        "# Real space\n\nSee ![the room](pics/room.png) and [the paper](https://example.org/p.pdf).\n\n"
        "## Trials\n\n```\n# a comment, not a heading\n```\n")
    cfg = {**cfg, "sections": [*cfg["sections"], {
        "title": "Real robot sessions", "folder": "robot",
        "embed": ["realspace.md", {"file": "pics/room.png", "caption": "The room"}]}]}
    index = report.build_index(cfg, reports, params)
    assert "## Real robot sessions" in index
    assert "\n### Real space\n" in index and "\n#### Trials\n" in index
    assert "![the room](robot/pics/room.png)" in index and "![The room](robot/pics/room.png)" in index
    assert "(https://example.org/p.pdf)" in index
    assert "\n# a comment, not a heading\n" in index
    assert "- [Real robot sessions](#real-robot-sessions)" in index


@pytest.mark.parametrize("change, match", [
    ({"bar_rate": 0}, "bar_rate"),
    ({"train_models": []}, "train_models"),
    ({"sections": [{"title": "x", "folder": "../etc", "embed": ["a.md"]}]}, "inside reports"),
    ({"sections": [{"title": "x", "folder": "homes_r2v", "embed": ["table.csv"]}]}, "neither markdown"),
    ({"sections": [{"title": "x", "folder": "homes_r2v"}]}, "'embed' is missing"),
])
def test_bad_config_is_rejected(cfg, change, match):
    with pytest.raises(ValueError, match=match):
        report.validate_config({**cfg, **change})


def test_bar_rate_must_be_in_the_table(site, cfg):
    reports, _ = site
    with pytest.raises(ValueError, match=r"no rows at report.bar_rate = 0.2"):
        report.plot_tables({**cfg, "bar_rate": 0.2}, reports)
