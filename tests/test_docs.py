"""docs/method.md is the method's account that code, config, README and the docs/ pages cite: the citations must resolve."""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
METHOD = ROOT / "docs" / "method.md"
CITE = re.compile(r"docs/method\.md#([a-z0-9\-]+)")


def _anchors(markdown: str) -> set[str]:
    """GitHub's heading slugs: lower case, punctuation dropped, spaces to hyphens."""
    out = set()
    for heading in re.findall(r"^#{1,6}\s+(.+?)\s*$", markdown, flags=re.M):
        out.add(re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-"))
    return out


def _cited_files():
    return ([*sorted((ROOT / "src").rglob("*.py")), *sorted((ROOT / "conf").rglob("*.yaml")),
             ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").glob("*.md"))])


def test_every_cited_anchor_exists():
    anchors = _anchors(METHOD.read_text())
    bad = [f"{p.relative_to(ROOT)}: #{a}" for p in _cited_files() if p.is_file()
           for a in CITE.findall(p.read_text()) if a not in anchors]
    assert not bad, f"citations of docs/method.md without such a heading: {bad}"


def test_internal_links_of_method_md_resolve():
    text = METHOD.read_text()
    anchors = _anchors(text)
    bad = [a for a in re.findall(r"\]\(#([^)]+)\)", text) if a not in anchors]
    assert not bad, f"docs/method.md links to missing headings: {bad}"


@pytest.mark.parametrize("path", sorted((ROOT / "src").rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_docstrings_and_comments_cite_the_repository_not_spec(path):
    """A user's clone has docs/method.md, not the background document the authors worked from."""
    source = path.read_text()
    texts = [ast.get_docstring(n) or "" for n in ast.walk(ast.parse(source))
             if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))]
    texts += [t.string for t in tokenize.generate_tokens(io.StringIO(source).readline) if t.type == tokenize.COMMENT]
    bad = [t.strip().splitlines()[0] for t in texts if re.search(r"\bSPEC\b", t)]
    assert not bad, f"{path.relative_to(ROOT)} cites SPEC (cite docs/method.md#<section> instead): {bad}"


def test_readme_quotes_the_committed_reports():
    """The front page's figures are copied from reports/; when a report moves, so must the README."""
    import pandas as pd

    readme = " ".join(((ROOT / "README.md").read_text()).split())
    taught = pd.read_csv(ROOT / "reports" / "taught_homes" / "summary.csv").query("teaching == 'random:0.1'")
    acc = dict(zip(taught["method"], taught["acc"]))
    arrangement = next(m for m in acc if m.startswith("nearest taught position within") and "arrangement" in m)
    realspace = pd.read_csv(ROOT / "reports" / "sigverse" / "realspace.csv").set_index("method")["accuracy"]
    quoted = [f"({acc['SpCoMapGAN (taught homes, dictionary)']:.3f} against {acc[arrangement]:.3f})",
              f"{realspace['SpCoMapGAN [sngan_path]']:.3f} against {realspace['nearest utterance']:.3f}"]
    missing = [q for q in quoted if q not in readme]
    assert not missing, f"README.md no longer quotes reports/ (update its figures): {missing}"
