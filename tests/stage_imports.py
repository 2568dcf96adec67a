"""Which files of this repository each DVC stage's script imports, transitively (an AST walk).

``python tests/stage_imports.py`` prints, per stage of dvc.yaml, the files its command reaches and
the ones its ``deps`` do not cover; ``tests/test_stage_deps.py`` fails on any such gap, so editing
a module always reruns every stage whose results it can change. ``python tests/stage_imports.py
--write`` adds to each stage's code deps in dvc.yaml (its ``src/`` and ``stages/`` ``.py`` lines) the
files it reaches and drops the listed files that no longer exist, keeping every other dep and comment.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = "spcomapgan"


def _module_file(dotted: str) -> Path | None:
    """The file of a ``spcomapgan.*`` module or package, or None when it is not ours."""
    if dotted != PACKAGE and not dotted.startswith(PACKAGE + "."):
        return None
    base = SRC.joinpath(*dotted.split("."))
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def _has_code(init: Path) -> bool:
    """An ``__init__.py`` holding more than a docstring and ``__version__`` runs code on import."""
    for node in ast.parse(init.read_text()).body:
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue
        if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] == ["__version__"]:
            continue
        return True
    return False


def _imported_modules(path: Path) -> set[str]:
    """Dotted names every import statement of ``path`` (at any depth) may load."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = None
    if SRC in path.parents:
        parts = path.relative_to(SRC).with_suffix("").parts
        package = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                out.update(".".join(parts[: i + 1]) for i in range(len(parts)))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if package is None:
                    continue
                base = list(package[: len(package) - node.level + 1])
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            parts = mod.split(".")
            out.update(".".join(parts[: i + 1]) for i in range(len(parts)))
            out.update(f"{mod}.{alias.name}" for alias in node.names)
    return out


def reached_files(script: Path) -> set[Path]:
    """Every repository file that running ``script`` imports: our modules, the packages on their
    path whose ``__init__`` runs code, and sibling modules of the script (``stages/_common.py``)."""
    seen: set[Path] = set()
    todo = [script]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for dotted in _imported_modules(path):
            target = _module_file(dotted)
            if target is None and SRC not in path.parents:
                local = path.parent / f"{dotted}.py"
                target = local if local.is_file() else None
            if target is None:
                continue
            if target.name == "__init__.py" and not _has_code(target):
                continue
            todo.append(target)
    return seen


def stage_scripts(dvc_yaml: Path = ROOT / "dvc.yaml") -> dict[str, tuple[Path, list[str]]]:
    """``{stage: (script, deps)}`` for every stage whose command runs ``python <script>``."""
    stages = yaml.safe_load(dvc_yaml.read_text())["stages"]
    out = {}
    for name, stage in stages.items():
        body = stage.get("do", stage)
        m = re.search(r"python\s+(\S+\.py)", body.get("cmd", ""))
        if m:
            deps = [d if isinstance(d, str) else next(iter(d)) for d in body.get("deps", [])]
            out[name] = (ROOT / m.group(1), deps)
    return out


def uncovered(script: Path, deps: list[str]) -> list[str]:
    """Files ``script`` reaches that no dep (a file or a folder above it) covers."""
    dep_paths = [(ROOT / d).resolve() for d in deps if "${" not in d]
    missing = []
    for f in sorted(reached_files(script)):
        f = f.resolve()
        if not any(f == d or d in f.parents for d in dep_paths):
            missing.append(str(f.relative_to(ROOT)))
    return missing


def write_code_deps(dvc_yaml: Path = ROOT / "dvc.yaml") -> list[str]:
    """Rewrite the ``.py`` deps under ``src/`` and ``stages/`` of every stage of ``dvc_yaml``: the files
    its script reaches plus the listed ones that still exist (sorted, where the first such line stood);
    returns the stages whose block was rewritten."""
    scripts = stage_scripts(dvc_yaml)
    lines = dvc_yaml.read_text().splitlines(keepends=True)
    out: list[str] = []
    stage, in_deps, code_line, changed = None, False, re.compile(r"^(\s+)- (src|stages)/\S+\.py\s*$"), []
    for line in lines:
        top = re.match(r"^  ([A-Za-z_][\w-]*):\s*$", line)
        if top:
            stage, in_deps = top.group(1), False
        elif re.match(r"^\s+deps:\s*$", line):
            in_deps, written = True, False
        elif in_deps and not re.match(r"^\s+(- |#)", line):
            in_deps = False
        m = code_line.match(line) if in_deps and stage in scripts else None
        if m is None:
            out.append(line)
            continue
        if not written:
            listed = {d for d in scripts[stage][1] if code_line.match(f"  - {d}") and (ROOT / d).is_file()}
            files = sorted(listed | {str(f.relative_to(ROOT)) for f in reached_files(scripts[stage][0])})
            out.extend(f"{m.group(1)}- {f}\n" for f in files)
            written = True
            changed.append(stage)
    text = "".join(out)
    if text != dvc_yaml.read_text():
        dvc_yaml.write_text(text)
    return sorted(set(changed))


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        write_code_deps()
    problems = 0
    for name, (script, deps) in stage_scripts().items():
        files = sorted(str(f.relative_to(ROOT)) for f in reached_files(script))
        gaps = uncovered(script, deps)
        problems += len(gaps)
        print(f"{name}:")
        for f in files:
            print(f"  {'MISSING ' if f in gaps else ''}{f}")
    sys.exit(1 if problems else 0)
