"""The cache cannot lie: every file a stage imports is one of its deps, and imports point one way.

``stage_imports.py`` walks each stage script's imports (AST, transitively, function-local ones
included); run it directly to see what each stage reaches.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml
from stage_imports import ROOT, SRC, _imported_modules, _module_file, reached_files, stage_scripts, uncovered

from spcomapgan.core.config import load_params

STAGES = stage_scripts()
PACKAGE = SRC / "spcomapgan"
# a module may import only from its own subpackage and the ones before it
LAYERS = ["core", "plans", "raster", "completion", "observe", "concepts", "evaluation", "sessions", "viewer", "ros",
          "pipeline", "commands", "cli"]
MAX_MODULE_LINES = 650


def _subpackage(path: Path) -> str:
    return path.relative_to(PACKAGE).parts[0].removesuffix(".py")


def test_every_stage_runs_a_script():
    assert {"plans", "rasterise", "conditions", "train", "inference_models", "observe", "infer",
            "semantic_mapping", "report"} <= set(STAGES)


@pytest.mark.parametrize("stage", sorted(STAGES))
def test_deps_cover_every_imported_module(stage):
    script, deps = STAGES[stage]
    missing = uncovered(script, deps)
    assert not missing, (f"dvc.yaml: stage '{stage}' imports {missing} but does not list them as deps, so editing "
                         "them would not rerun it (`python tests/stage_imports.py` lists what each stage reaches)")


def test_the_check_fails_when_a_dep_is_removed():
    script, deps = STAGES["infer"]
    reached = sorted(str(f.relative_to(ROOT)) for f in reached_files(script))
    assert "src/spcomapgan/concepts/registry.py" in reached or any("concepts/" in f for f in reached)
    for dropped in (reached[0], "src/spcomapgan/core/geodesic.py"):
        assert dropped in uncovered(script, [d for d in deps if d != dropped])
    # a folder dep covers everything below it
    assert not uncovered(script, ["src", "stages"])


def test_function_local_imports_are_seen():
    # stage_imports must follow imports inside functions too, or a lazy import could hide a dep
    tree_src = "def f():\n    from spcomapgan.core import geodesic\n"
    tmp = ROOT / "tests" / "_tmp_local_import.py"
    tmp.write_text(tree_src)
    try:
        assert "spcomapgan.core.geodesic" in _imported_modules(tmp)
    finally:
        tmp.unlink()


def _package_modules():
    return sorted(p for p in PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", _package_modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_point_one_way(path):
    if path.parent == PACKAGE and path.name == "__init__.py":
        return
    own = LAYERS.index(_subpackage(path))
    bad = []
    for dotted in sorted(_imported_modules(path)):
        target = _module_file(dotted)
        if target is None or target.parent == PACKAGE and target.name == "__init__.py":
            continue
        if LAYERS.index(_subpackage(target)) > own:
            bad.append(dotted)
    assert not bad, f"{path.relative_to(ROOT)} ({LAYERS[own]}) imports from a later layer: {bad}; order: {LAYERS}"


@pytest.mark.parametrize("path", _package_modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_at_module_level(path):
    """Every import sits at the top of its module, where a reader (and stage_imports) sees it.

    The one exception is a deliberate lazy import of a slow optional dependency, marked with a
    ``# lazy`` comment on its line (Hydra in ``core/config.py``: only ``compose`` needs it)."""
    text = path.read_text()
    lines = text.splitlines()
    local = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for inner in ast.walk(node):
                if isinstance(inner, (ast.Import, ast.ImportFrom)) and "# lazy" not in lines[inner.lineno - 1]:
                    local.append(f"line {inner.lineno}")
    assert not local, f"{path.relative_to(ROOT)}: imports inside functions at {local}"


@pytest.mark.parametrize("path", _package_modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_modules_stay_small(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_MODULE_LINES, f"{path.relative_to(ROOT)}: {n} lines; split it (limit {MAX_MODULE_LINES})"


def test_model_and_method_names_come_from_the_config():
    params = load_params(ROOT / "params.yaml")
    dvc = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    stages = dvc["stages"]
    assert stages["train"]["foreach"] == "${train}", "the train foreach must run every key of params.yaml's `train`"
    assert params["report"]["train_models"] == list(params["train"])
    # every generator a semantic-mapping method uses is a dep of infer
    infer = params["infer"]
    generators = {infer[m]["generator"] for m in infer["methods"] if infer[m].get("generator")}
    missing = sorted(g for g in generators if f"data/models/{g}" not in stages["infer"]["deps"])
    assert not missing, f"dvc.yaml: stage infer uses generators {missing}: list data/models/<name> in its deps"
    # every row of the inference-model table is a trained model or a baseline
    rows = set(params["inference_models"]["methods"])
    assert rows <= set(params["train"]) | {"nn", "nn_wall"}
    # every model's curve is a plot of its own train@<model> stage; the combined plot may pick some
    assert stages["train"]["do"]["plots"] == [{"reports/train/${key}/metrics.csv": {"cache": False}}]
    curves = next(p for p in dvc["plots"] if "training curves (validation accuracy and ARI per epoch)" in p)
    shown = set(next(iter(curves.values()))["y"])
    trained = {f"reports/train/{m}/metrics.csv" for m in params["train"]}
    assert shown <= trained, f"dvc.yaml plots: the training-curve plot shows models that are not trained: {shown - trained}"
