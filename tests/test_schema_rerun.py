"""A section's parameters live with their owner: editing one section's schema reruns only that
section's stages (and ``check_params``, whose constant output reruns nothing else).

In a temporary copy of the project (``src/``, ``stages/``, ``conf/``, ``dvc.yaml``, ``params.yaml``
and the by-hand report folders) DVC records every stage as done without running the pipeline:
``check_params`` runs for real, every other stage's outputs are placeholders and ``dvc commit``
writes ``dvc.lock`` (a few seconds instead of the smoke pipeline's minutes; what is checked is
dvc.yaml's deps, which ``tests/stage_imports.py`` keeps equal to what each stage script imports).
Then each section's params module gets a new parameter and ``dvc status`` names the stages whose
deps changed: ``check_params`` (all of them) and each section's stages, each with its own file. For an
upstream section (``rasterise``) the downstream stages are not among them: they would rerun only
if rasterise's outputs changed. Rerunning ``check_params`` writes its constant text again, so
afterwards only the section's own stages are out of date.

The commands are half a minute of subprocesses, so the background queue (tests/background.py)
runs them (:func:`build_recorded`, each edit on a copy of the recorded project) while the other
tests run; the tests here read what they recorded.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest
from conftest import ROOT, background_build
from projects import dvc, run

TRAIN = {f"train@{m}" for m in ("sngan", "sngan_noise", "unet", "unet_noise", "unet_paper", "sngan_paper", "sngan_path")}

# (params module below src/spcomapgan, the model that gets a new field, the stages that read that section)
EDITS = {
    "report": ("evaluation/report_params.py", "ReportParams", {"report"}),
    "rasterise": ("raster/params.py", "RasteriseParams", {"rasterise"}),
    "train": ("completion/train_params.py", "ModelSettings", TRAIN),
    # tune's base sections are infer sections, checked with the infer stage's models
    "infer": ("concepts/params.py", "InferParams", {"infer", "tune"}),
}

pytest.importorskip("dvc", reason="dvc is not installed")


def _status(project: Path) -> dict[str, set[str]]:
    """``{stage: the deps ``dvc status`` names as changed}`` of every stage that is not up to date."""
    out: dict[str, set[str]] = {}
    for stage, entries in json.loads(dvc(project, "status", "--json").stdout).items():
        changed = set()
        for entry in entries:
            assert isinstance(entry, dict) and set(entry) <= {"changed deps"}, (stage, entries)
            changed |= set(entry.get("changed deps", {}))
        out[stage] = changed
    return out


def _placeholders(project: Path) -> None:
    """A stand-in file (or folder holding one) for every output of every stage but check_params."""
    code = ("from pathlib import Path\n"
            "from dvc.repo import Repo\n"
            "for stage in Repo('.').index.stages:\n"
            "    for out in stage.outs:\n"
            "        p = Path(out.def_path)\n"
            "        if p.exists():\n"
            "            continue\n"
            "        target = p if p.suffix else p / 'placeholder'\n"
            "        target.parent.mkdir(parents=True, exist_ok=True)\n"
            "        target.write_text(f'placeholder of {p}\\n')\n")
    run([sys.executable, "-c", code], project)


def _new_field(project: Path, module: str, model: str) -> str:
    """A harmless new optional parameter of ``model`` in its params module; returns the dep's path."""
    path = project / "src" / "spcomapgan" / module
    text = path.read_text()
    head = f"class {model}(Params):\n"
    assert text.count(head) == 1, (module, model)
    body = text.index('"""\n', text.index(head) + len(head) + 4) + 4  # after the class docstring
    path.write_text(text[:body] + "\n    note: str | None = None  # a new parameter (tests/test_schema_rerun.py)\n"
                    + text[body:])
    return f"src/spcomapgan/{module}"


def _record(project: Path) -> None:
    """The project copy in ``project`` with every stage recorded in dvc.lock and ``dvc status`` clean."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for name in ("src", "stages", "conf"):
        shutil.copytree(ROOT / name, project / name, ignore=ignore)
    for name in ("dvc.yaml", "params.yaml", ".dvcignore"):
        shutil.copy(ROOT / name, project / name)
    for name in ("homes_r2v", "sigverse"):  # the report's by-hand sections, deps of the report stage
        shutil.copytree(ROOT / "reports" / name, project / "reports" / name)
    dvc(project, "init", "-q", "--no-scm")
    run([sys.executable, "stages/check_params.py"], project)
    _placeholders(project)
    dvc(project, "commit", "-f", "-q")
    assert _status(project) == {}


def _as_lists(status: dict[str, set[str]]) -> dict[str, list[str]]:
    return {stage: sorted(deps) for stage, deps in status.items()}


def build_recorded(dest: Path) -> None:
    """The recorded project (``dest/recorded``), then on copies of it the two edits the tests
    read: every section of :data:`EDITS` edited at once (``all_sections.json``: the deps of each
    section and ``dvc status``), and the report section's edit with ``dvc repro check_params``
    (``check_params.json``: its output, whether ``data/params_checked.txt`` kept its bytes and the
    ``dvc status`` after)."""
    recorded = dest / "recorded"
    _record(recorded)

    project = dest / "all_sections"
    shutil.copytree(recorded, project, symlinks=True)
    deps = {section: _new_field(project, module, model) for section, (module, model, _) in EDITS.items()}
    (dest / "all_sections.json").write_text(json.dumps({"deps": deps, "status": _as_lists(_status(project))}))

    project = dest / "check_params"
    shutil.copytree(recorded, project, symlinks=True)
    checked = project / "data" / "params_checked.txt"
    before = checked.read_bytes()
    dep = _new_field(project, *EDITS["report"][:2])
    out = dvc(project, "repro", "check_params").stdout
    (dest / "check_params.json").write_text(json.dumps({
        "dep": dep, "output": out, "constant": checked.read_bytes() == before,
        "status": _as_lists(_status(project))}))


@pytest.fixture(scope="module")
def recorded(request) -> Path:
    """:func:`build_recorded`'s folder, built in the background from the session's start
    (conftest.BACKGROUND_BUILDS)."""
    return background_build(request, "test_schema_rerun.py")


def test_a_section_schema_edit_changes_only_its_stages(recorded):
    # every section of EDITS edited at once, one `dvc status`: each stage names exactly its own
    # section's schema as changed (one that depended on another section's would name that file too),
    # check_params names them all, every other stage is up to date
    got = json.loads((recorded / "all_sections.json").read_text())
    deps = got["deps"]
    want = {stage: [deps[section]] for section, (_, _, stages) in EDITS.items() for stage in stages}
    want["check_params"] = sorted(deps.values())
    assert got["status"] == want


def test_check_params_output_is_constant_so_only_the_sections_stages_rerun(recorded):
    got = json.loads((recorded / "check_params.json").read_text())
    assert "Running stage 'check_params'" in got["output"], got["output"]
    assert got["constant"]
    assert got["status"] == {"report": [got["dep"]]}  # no stage depends on the edit through data/params_checked.txt
