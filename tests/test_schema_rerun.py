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
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, background_build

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


def _env(project: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["PYTHONPATH"] = str(project / "src")  # the stages import the copy's code, the code DVC hashes
    env["DVC_NO_ANALYTICS"] = "1"
    return env


def _run(project: Path, *args: str) -> str:
    proc = subprocess.run(list(args), cwd=project, env=_env(project), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def _dvc(project: Path, *args: str) -> str:
    return _run(project, sys.executable, "-m", "dvc", *args)


def _status(project: Path) -> dict[str, set[str]]:
    """``{stage: the deps ``dvc status`` names as changed}`` of every stage that is not up to date."""
    out: dict[str, set[str]] = {}
    for stage, entries in json.loads(_dvc(project, "status", "--json")).items():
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
    _run(project, sys.executable, "-c", code)


def build_recorded(project: Path) -> None:
    """The project copy in ``project`` with every stage recorded in dvc.lock and ``dvc status`` clean."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for name in ("src", "stages", "conf"):
        shutil.copytree(ROOT / name, project / name, ignore=ignore)
    for name in ("dvc.yaml", "params.yaml", ".dvcignore"):
        shutil.copy(ROOT / name, project / name)
    for name in ("homes_r2v", "sigverse"):  # the report's by-hand sections, deps of the report stage
        shutil.copytree(ROOT / "reports" / name, project / "reports" / name)
    _dvc(project, "init", "-q", "--no-scm")
    _run(project, sys.executable, "stages/check_params.py")
    _placeholders(project)
    _dvc(project, "commit", "-f", "-q")
    assert _status(project) == {}


@pytest.fixture(scope="module")
def recorded(request) -> Path:
    """:func:`build_recorded`'s folder, built in the background from the session's start
    (conftest.BACKGROUND_BUILDS)."""
    return background_build(request, "test_schema_rerun.py")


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


@pytest.fixture
def project(recorded, tmp_path) -> Path:
    """A copy of :func:`recorded` for one test to edit."""
    dest = tmp_path / "project"
    shutil.copytree(recorded, dest, symlinks=True)
    return dest


def test_a_section_schema_edit_changes_only_its_stages(project):
    # every section of EDITS edited at once, one `dvc status`: each stage names exactly its own
    # section's schema as changed (one that depended on another section's would name that file too),
    # check_params names them all, every other stage is up to date
    deps = {section: _new_field(project, module, model) for section, (module, model, _) in EDITS.items()}
    want = {stage: {deps[section]} for section, (_, _, stages) in EDITS.items() for stage in stages}
    want["check_params"] = set(deps.values())
    assert _status(project) == want


def test_check_params_output_is_constant_so_only_the_sections_stages_rerun(project):
    checked = project / "data" / "params_checked.txt"
    before = checked.read_bytes()
    dep = _new_field(project, *EDITS["report"][:2])
    out = _dvc(project, "repro", "check_params")
    assert "Running stage 'check_params'" in out, out
    assert checked.read_bytes() == before
    assert _status(project) == {"report": {dep}}  # no stage depends on the edit through data/params_checked.txt
