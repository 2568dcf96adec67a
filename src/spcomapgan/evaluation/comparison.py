"""Where SpCoMapGAN wins and where it does not: margins against every baseline row, per condition.

The report's reading of the semantic-mapping table (docs/method.md#semantic-mapping-table), so
that the text beside the numbers cannot drift from them: for each of our methods and each
observation condition and score, our mean, the best baseline row with its reference
(authors' / default) hyperparameters, the best with hyperparameters tuned on the validation
homes, and the margins; then the paper's target ratios against the best row of one baseline
(``report.comparison.target``). Margins are differences of means over runs (homes x seeds).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from spcomapgan.evaluation.semantic_mapping import CONDITIONS
from spcomapgan.evaluation.tables import label, table_lines

__all__ = ["check_comparison", "comparison_lines"]

_STAT_NAMES = {"word_acc": "word acc.", "class_f1": "class F1", "ari": "ARI", "word_acc_far": "word acc., far cells",
               "ari_far": "ARI, far cells", "class_acc": "class acc."}


def check_comparison(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """``report.comparison`` checked: ``ours`` (methods), ``baselines`` (``{name: {reference:
    method, tuned: method}}``), ``stats`` and ``target`` (``{condition, baseline, <stat>: ratio}``)."""
    where = "report.comparison"
    if not isinstance(cfg, Mapping):
        raise ValueError(f"{where}: expected a mapping with ours, baselines, stats and target, got {cfg!r}")
    for key in ("ours", "baselines", "stats", "target"):
        if key not in cfg:
            raise ValueError(f"{where}.{key} is missing (see conf/report/default.yaml)")
    ours, stats = list(cfg["ours"]), list(cfg["stats"])
    unknown = [s for s in stats if s not in _STAT_NAMES]
    if not ours or not stats or unknown:
        raise ValueError(f"{where}: ours and stats must be non-empty lists; unknown stats {unknown}")
    baselines = {}
    for name, rows in dict(cfg["baselines"]).items():
        if not isinstance(rows, Mapping) or set(rows) != {"reference", "tuned"}:
            raise ValueError(f"{where}.baselines.{name}: expected {{reference: <method>, tuned: <method>}}")
        baselines[str(name)] = {"reference": str(rows["reference"]), "tuned": str(rows["tuned"])}
    target = dict(cfg["target"])
    if target.get("condition") not in CONDITIONS or target.get("baseline") not in baselines:
        raise ValueError(f"{where}.target: condition must be one of {list(CONDITIONS)} and baseline one of "
                         f"{list(baselines)}, got {target}")
    ratios = {k: float(v) for k, v in target.items() if k not in ("condition", "baseline")}
    if not ratios or any(k not in _STAT_NAMES for k in ratios):
        raise ValueError(f"{where}.target: give at least one <stat>: <ratio> (stats {list(_STAT_NAMES)})")
    return {"ours": ours, "baselines": baselines, "stats": stats,
            "target": {"condition": target["condition"], "baseline": target["baseline"], "ratios": ratios}}


def _means(table: pd.DataFrame) -> dict[tuple[str, str, str], float]:
    out = {}
    for row in table.to_dict("records"):
        for col, value in row.items():
            if col.endswith("_mean"):
                out[(row["method"], row["condition"], col[: -len("_mean")])] = float(value)
    return out


def _best(means, methods: Sequence[str], condition: str, stat: str) -> tuple[str | None, float]:
    """The method with the largest finite mean among ``methods`` (first on ties)."""
    best, value = None, math.nan
    for m in methods:
        v = means.get((m, condition, stat), math.nan)
        if math.isfinite(v) and (best is None or v > value):
            best, value = m, v
    return best, value


def _num(x: float, signed: bool = False) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    return f"{x:+.3f}" if signed else f"{x:.3f}"


def comparison_lines(table_csv: str | Path, cfg: Mapping[str, Any], labels: Mapping[str, str] | None) -> list[str]:
    """Markdown: one table per method of ``cfg["ours"]`` present in ``table_csv`` (the
    semantic-mapping ``table.csv``), then the target ratios. ``cfg``: :func:`check_comparison`'s."""
    table = pd.read_csv(table_csv)
    means = _means(table)
    present = set(table["method"])
    conditions = [c for c in CONDITIONS if c in set(table["condition"])]
    kinds = ("reference", "tuned")
    out = ["Each score is a mean over the test runs; a margin is ours minus the best baseline row of "
           "that kind (SpCoMapping and SpCoA, each with its reference hyperparameters, or tuned on the "
           "validation homes). *Far cells*: cells farther than `semantic_mapping.far_radius_m` from every "
           "observation, where the map has to be completed. A negative margin is where we lose.", ""]
    for ours in (m for m in cfg["ours"] if m in present):
        rows = []
        for condition in conditions:
            for stat in cfg["stats"]:
                v = means.get((ours, condition, stat), math.nan)
                cells = [CONDITIONS[condition], _STAT_NAMES[stat], _num(v)]
                for kind in kinds:
                    best, bv = _best(means, [b[kind] for b in cfg["baselines"].values()], condition, stat)
                    cells += [f"{_num(bv)} ({label(best, labels)})" if best else "–", _num(v - bv, signed=True)]
                rows.append(cells)
        out += [f"**{label(ours, labels)}** (`{ours}`):", "",
                *table_lines(["condition", "score", "ours", "best baseline, reference", "margin",
                              "best baseline, tuned", "margin"], rows), ""]
    tgt = cfg["target"]
    rows_b = cfg["baselines"][tgt["baseline"]]
    for ours in (m for m in cfg["ours"] if m in present):
        parts = []
        for stat, ratio in tgt["ratios"].items():
            best, bv = _best(means, [rows_b["reference"], rows_b["tuned"]], tgt["condition"], stat)
            v = means.get((ours, tgt["condition"], stat), math.nan)
            if best is None or not math.isfinite(v) or bv <= 0:
                parts.append(f"{_STAT_NAMES[stat]}: no ratio (baseline {_num(bv)})")
                continue
            got = v / bv
            verdict = "met" if got >= ratio else "not met"
            parts.append(f"{_STAT_NAMES[stat]} {_num(v)} vs {_num(bv)} ({label(best, labels)}): "
                         f"×{got:.2f}, target ×{ratio:g}: **{verdict}**")
        out.append(f"- {label(ours, labels)}, {CONDITIONS[tgt['condition']]}, against the best "
                   f"{tgt['baseline']} row: " + "; ".join(parts) + ".")
    return out
