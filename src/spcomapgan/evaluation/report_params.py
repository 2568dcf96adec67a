"""The ``report`` section of params.yaml (conf/report/default.yaml): its model, checked by the report
stage, and :data:`IMAGE_SUFFIXES`, the files a by-hand section embeds as figures
(:mod:`spcomapgan.evaluation.report` reads them from here). The comparison's stats and
conditions are :mod:`spcomapgan.evaluation.semantic_stats`'s."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, ConfigDict, Field

from spcomapgan.core.params import Name, NameMap, Params, Rate, Str, finite_number, listed, show
from spcomapgan.evaluation.semantic_stats import CONDITIONS, STATS

__all__ = ["IMAGE_SUFFIXES", "Comparison", "ComparisonRows", "ComparisonTarget", "EmbedItem", "ReportParams",
           "ReportSection"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".svg", ".webp")
"""Files of a by-hand section embedded as figures; ``.md`` files are embedded as text."""


class EmbedItem(Params):
    file: Str
    caption: Str | None = None

    def checks(self):
        if not (self.file.endswith(".md") or self.file.lower().endswith(IMAGE_SUFFIXES)):
            yield ("file",), f"'{self.file}' is neither markdown (.md) nor a figure ({', '.join(IMAGE_SUFFIXES)})"


def _embed_item(v: Any) -> Any:
    return {"file": v} if isinstance(v, str) else v


class ReportSection(Params):
    """``report.sections[i]``: a by-hand folder below reports/ (evaluation.report.validate_config)."""

    title: Str
    folder: Str
    text: Annotated[str, Field(strict=True)] | None = None
    embed: Annotated[list[Annotated[EmbedItem, BeforeValidator(_embed_item)]], Field(min_length=1)]

    def checks(self):
        norm = self.folder.strip().replace("\\", "/")
        if norm.startswith("/") or norm in (".", "..") or norm.startswith("../"):
            yield ("folder",), f"'{self.folder}' must be a path inside reports/"


class ComparisonRows(Params):
    reference: Name
    tuned: Name


class ComparisonTarget(Params):
    """``report.comparison.target``: ``condition``, ``baseline`` and ``<stat>: ratio`` entries."""

    model_config = ConfigDict(extra="allow")
    condition: Literal[tuple(CONDITIONS)]
    baseline: Str

    def checks(self):
        ratios = dict(self.model_extra or {})
        if not ratios:
            yield (), f"give at least one <stat>: <ratio> (stats {', '.join(STATS)})"
        for stat, ratio in ratios.items():
            if stat not in STATS:
                yield (stat,), f"not a stat (stats {', '.join(STATS)})"
            elif not finite_number(ratio):
                yield (stat,), f"expected a ratio, got {show(ratio)}"


class Comparison(Params):
    """``report.comparison`` (evaluation.comparison.check_comparison)."""

    ours: Annotated[list[Name], Field(min_length=1)]
    baselines: dict[Str, ComparisonRows]
    stats: Annotated[list[Literal[tuple(STATS)]], Field(min_length=1)]
    target: ComparisonTarget

    def checks(self):
        if self.target.baseline not in self.baselines:
            yield ("target", "baseline"), f"expected one of {listed(self.baselines)}, got {show(self.target.baseline)}"


class ReportParams(Params):
    """``report`` (conf/report/default.yaml): reports/index.md and the bar-plot data."""

    title: Str
    bar_rate: Rate
    train_models: Annotated[list[Name], Field(min_length=1)]
    labels: dict[Str, NameMap] = {}
    comparison: Comparison
    sections: list[ReportSection] = []

    def checks(self):
        folders = [s.folder for s in self.sections]
        if len(set(folders)) != len(folders):
            yield ("sections",), f"a folder is listed twice ({folders})"
        printed: dict[str, tuple[str, str]] = {}
        for group, names in self.labels.items():
            for method, name in names.items():
                other, printed_as = printed.get(method, (group, name))
                if printed_as != name:
                    yield ("labels", group, method), f"'{name}', but report.labels.{other} prints '{printed_as}'"
                printed.setdefault(method, (group, name))
