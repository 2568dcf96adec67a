"""README.md is the front page and docs/ the manual: the front page stays short and free of the lab
notebook (commit hashes, machine rates: those are benchmarks/LOG.md's), every relative link of the
pages resolves, every manual page is reachable from the README, and docs/pipeline.md's layout table
names exactly the package's subpackages."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from test_docs import _anchors

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
PIPELINE = DOCS / "pipeline.md"
PACKAGE = ROOT / "src" / "spcomapgan"
MANUAL = ["pipeline", "robots", "experiments", "performance", "method"]
# the pages written as the manual (docs/method.md is the method's account, cited by code, and keeps its own form)
FRONT_AND_MANUAL = [README, *(DOCS / f"{name}.md" for name in MANUAL if name != "method")]
LINKED_PAGES = sorted({README, ROOT / "CONTRIBUTING.md", ROOT / "benchmarks" / "LOG.md", *DOCS.glob("*.md")})

FENCE = re.compile(r"^ {0,3}(```|~~~).*?^ {0,3}\1[^\n]*$", re.M | re.S)
INLINE_CODE = re.compile(r"`[^`\n]*`")
LINK = re.compile(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
COMMIT = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")


def _prose(markdown: str) -> str:
    """The text outside fenced code blocks (whose '#' lines are shell comments, not headings)."""
    return FENCE.sub("", markdown)


def _links(markdown: str) -> list[str]:
    return LINK.findall(INLINE_CODE.sub("", _prose(markdown)))


def _table_rows(markdown: str):
    """(line number, cells) of every markdown table row outside code blocks."""
    in_fence = False
    for number, line in enumerate(markdown.splitlines(), 1):
        if re.match(r" {0,3}(```|~~~)", line):
            in_fence = not in_fence
        elif not in_fence and line.lstrip().startswith("|"):
            yield number, [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def test_readme_is_a_front_page():
    text = README.read_text()
    assert len(text.splitlines()) <= 200, f"README.md has {len(text.splitlines())} lines (at most 200: move text to docs/)"


@pytest.mark.parametrize("page", FRONT_AND_MANUAL, ids=_rel)
def test_no_lab_notebook_in_the_front_page_and_the_manual(page):
    """Commit hashes, machine rates and round-by-round figures belong in benchmarks/LOG.md."""
    text = page.read_text()
    hashes = sorted(set(COMMIT.findall(text)))
    assert not hashes, f"{_rel(page)}: commit hashes {hashes} (dated figures go in benchmarks/LOG.md)"
    assert "gflop" not in text.lower(), f"{_rel(page)}: GFLOP figures go in benchmarks/LOG.md"
    assert "this round" not in text.lower(), f"{_rel(page)}: 'this round' (date the figure in benchmarks/LOG.md)"


def test_readme_quickstart_runs_what_ci_runs():
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines() if "pytest" in line]
    assert ci, ".ci/run runs no pytest command"
    assert ci[-1] in README.read_text(), f"README.md's quickstart lacks .ci/run's test command: {ci[-1]}"
    assert 'pip install -e ".[test]" && dvc repro' in README.read_text()


def test_every_manual_page_is_linked_from_the_readme():
    targets = {link.split("#")[0] for link in _links(README.read_text())}
    missing = [f"docs/{name}.md" for name in MANUAL if f"docs/{name}.md" not in targets]
    assert not missing, f"README.md does not link {missing}"


@pytest.mark.parametrize("page", LINKED_PAGES, ids=_rel)
def test_relative_links_resolve(page):
    """Every relative link names an existing file; a link to `page.md#anchor` names an existing heading."""
    bad = []
    own = _anchors(_prose(page.read_text()))
    for link in _links(page.read_text()):
        if re.match(r"[a-z][a-z0-9+.-]*:", link):  # http:, https:, mailto:
            continue
        path, _, anchor = link.partition("#")
        target = (page.parent / path).resolve() if path else page
        if not target.exists():
            bad.append(f"{link}: no such file")
        elif anchor and target.suffix == ".md":
            anchors = own if target == page else _anchors(_prose(target.read_text()))
            if anchor not in anchors:
                bad.append(f"{link}: no heading #{anchor} in {_rel(target)}")
    assert not bad, f"{_rel(page)}: broken links: {bad}"


@pytest.mark.parametrize("page", [*FRONT_AND_MANUAL, ROOT / "benchmarks" / "LOG.md", ROOT / "CONTRIBUTING.md"], ids=_rel)
def test_table_cells_stay_short(page):
    long = [f"line {n}: {len(c)} characters" for n, cells in _table_rows(page.read_text()) for c in cells if len(c) > 300]
    assert not long, f"{_rel(page)}: table cells over 300 characters (move the text out of the table): {long}"


def _layout_table() -> list[str]:
    text = _prose(PIPELINE.read_text())
    match = re.search(r"^## Layout\s*$(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert match, "docs/pipeline.md has no '## Layout' section"
    rows = list(_table_rows(match.group(1)))
    assert rows, "docs/pipeline.md's Layout section has no table"
    names = [cells[0].strip("`").rstrip("/") for _, cells in rows[1:] if not set(cells[0]) <= set("-: ")]
    return names


def test_layout_table_lists_exactly_the_subpackages():
    names = _layout_table()
    assert len(names) == len(set(names)), f"docs/pipeline.md's layout table repeats a row: {names}"
    packages = {d.name for d in PACKAGE.iterdir() if d.is_dir() and (d / "__init__.py").is_file()}
    if (PACKAGE / "cli.py").is_file():
        packages.add("cli.py")
    assert set(names) == packages, (
        f"docs/pipeline.md's layout table lists {sorted(set(names) - packages)} that src/spcomapgan/ lacks "
        f"and lacks {sorted(packages - set(names))}")
