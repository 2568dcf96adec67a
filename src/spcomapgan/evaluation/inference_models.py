"""The inference-model table (paper Table III, SPEC sections 3, 4, 9, 10).

Every inference model -- the learned generators and the rule-based baselines -- is
given the same condition maps ``C_tmp`` of the test plans and scored per plan:

1. :func:`spcomapgan.completion.test_conditions.make_test_conditions` draws the fixed
   conditions (conditions stage): one per plan, rate and clean/noisy x complete/missing variant.
2. :func:`evaluate` runs each predictor (a callable ``(occupancy, cond) -> pred`` on
   ``(n, G, G)`` batches) on every condition and records per plan the per-cell
   accuracy and the ARI over ``E`` (free cells with a ground-truth label; see
   :mod:`spcomapgan.core.metrics`): one row per (method, condition, plan).
3. :func:`summarise_table` gives mean and sample standard deviation over plans,
   :func:`flat_metrics` the flat numbers for ``dvc metrics diff``,
   :func:`markdown_table` the table laid out like the paper's Table III,
   :func:`figure_examples` a picture like the paper's Fig. 8, and
   :func:`write_reports` writes all of them.

Condition keys
--------------
See :mod:`spcomapgan.completion.test_conditions` (``r10_noisy_missing``). The flat metric keys
use the same parts: ``<method>/r<percent>/<clean|noisy>_<complete|missing>/<stat>``
with ``stat`` in ``acc``, ``acc_std``, ``ari``, ``ari_std``.

Method names
------------
Predictors are named by the keys of the mapping passed to :func:`evaluate`
(non-empty strings without ``/``). The usual ones are ``sngan``, ``sngan_noise``,
``unet``, ``unet_noise``, ``nn`` and ``nn_wall``; :data:`METHOD_LABELS` gives their
names as printed in the tables (others are printed as they are).

Files written by :func:`write_reports` (all atomic, byte-deterministic)
-------------------------------------------------------------------------
``metrics.json``
    :func:`flat_metrics`, keys sorted, values rounded to 4 decimals (``null`` for NaN).
``table.csv``
    :data:`SUMMARY_COLUMNS`, one row per (method, rate, variant).
``per_plan.csv``
    :data:`PER_PLAN_COLUMNS`, one row per (method, condition, plan).
``table.md``
    :func:`markdown_table`.
``examples.png``
    the :func:`figure_examples` image (only when a figure is given).

In both CSV files rows are sorted by method (``methods_order`` first, the others by
name), rate, noisy, missing (and plan); floats are written with ``%.6f`` (rates with
``%g``), ``nan`` for NaN, booleans as ``true`` / ``false``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.completion.baselines import predict_batch
from spcomapgan.completion.conditions import encode_batch
from spcomapgan.completion.test_conditions import (
    VARIANTS,
    check_split_arrays,
    condition_key,
    parse_condition_key,
    rate_token,
    variant_name,
)
from spcomapgan.core import io, render
from spcomapgan.core.grid import NO_LABEL
from spcomapgan.core.metrics import ari as _ari
from spcomapgan.core.metrics import cell_accuracy, summarise

__all__ = [
    "METHOD_LABELS",
    "PAPER",
    "PER_PLAN_COLUMNS",
    "SUMMARY_COLUMNS",
    "baseline_predictors",
    "evaluate",
    "figure_examples",
    "flat_metrics",
    "markdown_table",
    "model_predictor",
    "paper_entry",
    "run_predictors",
    "summarise_table",
    "write_reports",
]


METHOD_LABELS = {
    "sngan": "SNGAN",
    "sngan_noise": "SNGAN (noise)",
    "unet": "U-net",
    "unet_noise": "U-net (noise)",
    "sngan_paper": "SNGAN (paper protocol)",
    "nn": "NN",
    "nn_wall": "NN (wall-aware)",
}
"""Printed names of the usual method ids (SPEC section 4)."""

PER_PLAN_COLUMNS = ["method", "condition", "rate", "noisy", "missing", "plan", "plan_id", "acc", "ari"]
SUMMARY_COLUMNS = ["method", "condition", "rate", "noisy", "missing",
                   "acc_mean", "acc_std", "ari_mean", "ari_std", "n"]

PAPER = {
    "houseexpo": {
        "dataset": "HouseExpo",
        "rate": 0.10,
        "variant": None,
        "methods": {
            "sngan": {"acc": 0.578, "ari": 0.481},
            "nn": {"acc": 0.552, "ari": 0.343},
        },
    },
    "homes": {
        "dataset": "HOME'S (R2V)",
        "rate": 0.10,
        "variant": None,
        "methods": {
            "unet_noise": {"acc": 0.741, "ari": 0.576},
            "nn": {"acc": 0.494, "ari": 0.305},
        },
    },
}
"""The paper's Table III figures quoted in SPEC section 10, per data set.

``rate`` is the assignment rate they were reported at (10 %). ``variant`` is the
``(noisy, missing)`` condition; ``None`` because SPEC does not say which variant the
figures belong to. No other figures are included.
"""

_PAPER_ALIASES = {"houseexpo": ("houseexpo",), "homes": ("homes", "r2v")}


# --------------------------------------------------------------------------- keys


# --------------------------------------------------------------------------- checks


def _check_conditions(conditions: Mapping[str, Any], shape: tuple[int, ...]) -> dict[str, tuple]:
    """``{key: (cond array, rate, noisy, missing)}`` after checking every entry."""
    if not isinstance(conditions, Mapping) or not conditions:
        raise ValueError("conditions: expected a non-empty mapping {condition key: (N, G, G) labels}")
    out = {}
    for key, cond in conditions.items():
        rate, noisy, missing = parse_condition_key(key)
        c = np.asarray(cond)
        if c.shape != shape:
            raise ValueError(f"conditions['{key}']: shape {c.shape} does not match occupancy shape {shape}")
        if not np.issubdtype(c.dtype, np.integer):
            raise ValueError(f"conditions['{key}']: expected an integer array, got dtype {c.dtype}")
        if c.size and (int(c.min()) < NO_LABEL or int(c.max()) > 127):
            raise ValueError(f"conditions['{key}']: values must lie in [{NO_LABEL}, 127]")
        out[key] = (c, rate, noisy, missing)
    return out


def _check_predictors(predictors: Mapping[str, Any]) -> dict[str, Callable]:
    if not isinstance(predictors, Mapping) or not predictors:
        raise ValueError("predictors: expected a non-empty mapping {method name: callable}")
    for name, fn in predictors.items():
        if not isinstance(name, str) or not name or "/" in name or name != name.strip():
            raise ValueError(f"predictors: method name {name!r} must be a non-empty string without '/'")
        if not callable(fn):
            raise ValueError(f"predictors['{name}']: expected a callable (occupancy, cond) -> pred, "
                             f"got {type(fn).__name__}")
    return dict(predictors)


def _check_batch_size(batch_size) -> int:
    if isinstance(batch_size, bool) or not isinstance(batch_size, (int, np.integer)) or batch_size < 1:
        raise ValueError(f"batch_size: expected a positive integer, got {batch_size!r}")
    return int(batch_size)


def _check_prediction(method: str, pred, shape: tuple[int, ...]) -> np.ndarray:
    if hasattr(pred, "detach") and hasattr(pred, "cpu"):  # a torch tensor
        pred = pred.detach().cpu().numpy()
    p = np.asarray(pred)
    if p.shape != shape:
        raise ValueError(f"method '{method}': predictor returned shape {p.shape}, expected {shape}")
    if not np.issubdtype(p.dtype, np.integer) or p.dtype == np.bool_:
        raise ValueError(f"method '{method}': predictor returned dtype {p.dtype}, expected integer labels")
    if p.size and (int(p.min()) < NO_LABEL or int(p.max()) > 127):
        raise ValueError(f"method '{method}': predicted labels must lie in [{NO_LABEL}, 127], "
                         f"got [{int(p.min())}, {int(p.max())}]")
    return p.astype(np.int8, copy=False)


# --------------------------------------------------------------------------- conditions


# --------------------------------------------------------------------------- predictors


def baseline_predictors(methods: Sequence[str] = ("nn", "nn_wall")) -> dict[str, Callable]:
    """The rule-based models of :mod:`spcomapgan.completion.baselines` as predictors, by method id."""
    out = {}
    for m in methods:
        if m not in ("nn", "nn_wall"):
            raise ValueError(f"methods: unknown baseline {m!r} (expected 'nn' or 'nn_wall')")
        out[m] = (lambda method: lambda occ, cond: predict_batch(method, occ, cond))(m)
    return out


def model_predictor(predict_labels: Callable, model, n_classes: int, device=None) -> Callable:
    """Wrap a generator as a predictor.

    ``predict_labels(model, inputs)`` takes the ``(n, L+3, G, G)`` float32 input tensor
    (:func:`spcomapgan.completion.conditions.encode_batch`, moved to ``device``) and returns
    ``(n, G, G)`` labels (tensor or array); it runs under ``torch.no_grad()``.
    """
    if not callable(predict_labels):
        raise ValueError("predict_labels: expected a callable (model, inputs) -> labels")

    def predict(occupancy, cond):
        import torch

        x = torch.from_numpy(encode_batch(occupancy, cond, n_classes))
        if device is not None:
            x = x.to(device)
        with torch.no_grad():
            y = predict_labels(model, x)
        if isinstance(y, torch.Tensor):
            y = y.detach().cpu().numpy()
        return np.asarray(y)

    return predict


def _predict(method: str, fn: Callable, occ: np.ndarray, cond: np.ndarray, batch_size: int,
             bar=None) -> np.ndarray:
    out = np.empty(occ.shape, dtype=np.int8)
    for s in range(0, occ.shape[0], batch_size):
        o, c = occ[s:s + batch_size], cond[s:s + batch_size]
        out[s:s + o.shape[0]] = _check_prediction(method, fn(o, c), o.shape)
        if bar is not None:
            bar.update(o.shape[0])
    return out


def run_predictors(arrays, cond_labels, predictors: Mapping[str, Callable], batch_size: int = 64,
                   progress: bool = False) -> dict[str, np.ndarray]:
    """Every predictor's ``(N, G, G)`` int8 output for one ``(N, G, G)`` condition map stack."""
    a = check_split_arrays(arrays)
    predictors = _check_predictors(predictors)
    batch_size = _check_batch_size(batch_size)
    cond = np.asarray(cond_labels)
    if cond.shape != a["occupancy"].shape or not np.issubdtype(cond.dtype, np.integer):
        raise ValueError(f"cond_labels: expected an integer array of shape {a['occupancy'].shape}, "
                         f"got {cond.dtype} {cond.shape}")
    n = cond.shape[0]
    with tqdm(total=n * len(predictors), desc="predict", unit="plan", disable=not progress,
              mininterval=1.0) as bar:
        return {m: _predict(m, fn, a["occupancy"], cond, batch_size, bar) for m, fn in predictors.items()}


# --------------------------------------------------------------------------- evaluation


def evaluate(arrays, conditions: Mapping[str, np.ndarray], predictors: Mapping[str, Callable],
             batch_size: int = 64, progress: bool = True) -> pd.DataFrame:
    """Per-plan scores of every predictor on every condition (long table).

    Each predictor is called on batches of at most ``batch_size`` plans,
    ``pred = fn(occupancy (n, G, G), cond (n, G, G))``, and must return ``(n, G, G)``
    integer labels (``-1`` allowed; a torch tensor is accepted) -- otherwise a
    ``ValueError`` names the method. Accuracy and ARI are computed per plan over its
    free labelled cells (:func:`spcomapgan.core.metrics.cell_accuracy`, :func:`~spcomapgan.core.metrics.ari`;
    NaN for a plan without any).

    Returns a DataFrame with :data:`PER_PLAN_COLUMNS`: ``method``, ``condition`` (the key),
    ``rate``, ``noisy``, ``missing``, ``plan`` (row in ``arrays``), ``plan_id``, ``acc``,
    ``ari``; rows in (condition, method, plan) order of the inputs.
    """
    a = check_split_arrays(arrays)
    occ, labels, ids = a["occupancy"], a["labels"], a["plan_ids"]
    conds = _check_conditions(conditions, occ.shape)
    predictors = _check_predictors(predictors)
    batch_size = _check_batch_size(batch_size)
    n = occ.shape[0]
    cols: dict[str, list] = {c: [] for c in PER_PLAN_COLUMNS}
    with tqdm(total=n * len(conds) * len(predictors), desc="evaluate", unit="plan",
              disable=not progress, mininterval=1.0) as bar:
        for key, (cond, rate, noisy, missing) in conds.items():
            for method, fn in predictors.items():
                pred = _predict(method, fn, occ, cond, batch_size, bar)
                for i in range(n):
                    cols["method"].append(method)
                    cols["condition"].append(key)
                    cols["rate"].append(rate)
                    cols["noisy"].append(noisy)
                    cols["missing"].append(missing)
                    cols["plan"].append(i)
                    cols["plan_id"].append(ids[i])
                    cols["acc"].append(cell_accuracy(pred[i], labels[i], occ[i]))
                    cols["ari"].append(_ari(pred[i], labels[i], occ[i]))
    df = pd.DataFrame(cols, columns=PER_PLAN_COLUMNS)
    return df.astype({"method": object, "condition": object, "rate": float, "noisy": bool,
                      "missing": bool, "plan": np.int64, "plan_id": object, "acc": float, "ari": float})


def _method_rank(methods_order: Sequence[str] | None) -> Callable[[str], tuple]:
    order = {m: i for i, m in enumerate(methods_order or [])}
    return lambda m: (order.get(m, len(order)), m)


def _sorted(df: pd.DataFrame, methods_order: Sequence[str] | None, extra: Sequence[str] = ()) -> pd.DataFrame:
    rank = _method_rank(methods_order)
    ranks = {m: i for i, m in enumerate(sorted(df["method"].unique(), key=rank))}
    keys = df.assign(_m=df["method"].map(ranks))
    keys = keys.sort_values(["_m", "rate", "noisy", "missing", *extra], kind="mergesort")
    return keys.drop(columns="_m").reset_index(drop=True)


def summarise_table(per_plan: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread over plans per (method, rate, noisy, missing).

    :func:`spcomapgan.core.metrics.summarise` per group (NaN plans ignored; ``std`` is the
    sample standard deviation, 0 for one plan). Returns :data:`SUMMARY_COLUMNS`
    (``n``: plans with a score), sorted by method name, rate, noisy, missing.
    """
    _check_columns("per_plan", per_plan, PER_PLAN_COLUMNS)
    rows = []
    for (method, rate, noisy, missing), g in per_plan.groupby(
            ["method", "rate", "noisy", "missing"], sort=True):
        acc, ri = summarise(g["acc"]), summarise(g["ari"])
        rows.append({
            "method": method, "condition": condition_key(rate, noisy, missing), "rate": float(rate),
            "noisy": bool(noisy), "missing": bool(missing),
            "acc_mean": acc["mean"], "acc_std": acc["std"],
            "ari_mean": ri["mean"], "ari_std": ri["std"], "n": acc["n"],
        })
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS).astype({"n": np.int64})


def _check_columns(name: str, df, columns: Sequence[str]) -> None:
    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"{name}: expected a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"{name}: missing columns {missing}")


def _round(x, digits: int = 4):
    x = float(x)
    return None if math.isnan(x) else round(x, digits) + 0.0  # + 0.0: no "-0.0"


def flat_metrics(summary: pd.DataFrame) -> dict[str, float | None]:
    """Flat numbers for ``dvc metrics diff``, rounded to 4 decimals (``None`` for NaN).

    Keys ``<method>/r<percent>/<clean|noisy>_<complete|missing>/<stat>``, ``stat`` one of
    ``acc``, ``acc_std``, ``ari``, ``ari_std`` (means and standard deviations over plans);
    e.g. ``"sngan/r10/clean_complete/acc"``. Sorted by key.
    """
    _check_columns("summary", summary, SUMMARY_COLUMNS)
    out: dict[str, float | None] = {}
    for row in summary.itertuples(index=False):
        base = f"{row.method}/{rate_token(row.rate)}/{variant_name(row.noisy, row.missing)}"
        out[f"{base}/acc"] = _round(row.acc_mean)
        out[f"{base}/acc_std"] = _round(row.acc_std)
        out[f"{base}/ari"] = _round(row.ari_mean)
        out[f"{base}/ari_std"] = _round(row.ari_std)
    return dict(sorted(out.items()))


# --------------------------------------------------------------------------- markdown


def _label(method: str) -> str:
    return METHOD_LABELS.get(method, method)


def _fmt(mean, std) -> str:
    if mean is None or math.isnan(float(mean)):
        return "–"
    s = "" if std is None or math.isnan(float(std)) else f"±{float(std):.2f}"
    return f"{float(mean):.3f}{s}"


def paper_entry(dataset_name: str) -> dict | None:
    """The :data:`PAPER` entry for a data set name (``"HouseExpo"``, ``"homes_r2v"``, ...), or None."""
    norm = "".join(ch for ch in str(dataset_name).lower() if ch.isalnum())
    for key, aliases in _PAPER_ALIASES.items():
        if any(norm.startswith(a) or a in norm for a in aliases):
            return PAPER[key]
    return None


def _lookup(summary: pd.DataFrame) -> dict[tuple, Any]:
    return {(r.method, rate_token(r.rate), bool(r.noisy), bool(r.missing)): r
            for r in summary.itertuples(index=False)}


def _methods(summary: pd.DataFrame, methods_order: Sequence[str] | None) -> list[str]:
    listed = list(dict.fromkeys(methods_order or []))
    rest = sorted(set(summary["method"]) - set(listed))
    return listed + rest


def markdown_table(summary: pd.DataFrame, dataset_name: str, methods_order: Sequence[str] | None = None,
                   caption: str | None = None) -> str:
    """The inference-model table as GitHub markdown, laid out like the paper's Table III.

    One sub-table per condition variant (clean/noisy x complete/missing), methods as
    rows, assignment rates as columns, each cell ``acc / ari`` as ``mean±std`` over
    plans (mean to 3 decimals, std to 2); the best mean accuracy and the best mean ARI
    of each column are in bold. Methods in ``methods_order`` come first (a listed
    method with no results gets ``–`` cells), the others follow by name.

    A closing block quotes the paper's figures (:data:`PAPER`) beside ours for the
    same method at the same rate (in all four variants, since SPEC does not name the
    paper's); for a data set the paper did not report, all its figures are quoted
    for orientation only.
    """
    _check_columns("summary", summary, SUMMARY_COLUMNS)
    methods = _methods(summary, methods_order)
    look = _lookup(summary)
    rates = sorted({float(r) for r in summary["rate"]})
    tokens = [rate_token(r) for r in rates]
    present = {(bool(r.noisy), bool(r.missing)) for r in summary.itertuples(index=False)}
    ns = sorted({int(n) for n in summary["n"]})
    n_text = "–" if not ns else (str(ns[0]) if len(ns) == 1 else f"{ns[0]}–{ns[-1]}")

    lines = [f"## Inference models: {dataset_name}", ""]
    if caption:
        lines += [str(caption), ""]
    lines += [
        f"Per-cell accuracy / ARI over the free labelled cells of each test plan, mean±std over "
        f"{n_text} plans; best mean per column in bold. Conditions: uniformly drawn seeds at the "
        "given assignment rate; *noisy*: a fraction of the seeds relabelled with a wrong class; "
        "*missing*: every seed of half the rooms deleted (SPEC §3).",
        "",
    ]
    for noisy, missing in VARIANTS:
        if (noisy, missing) not in present:
            continue
        title = f"{'Noisy' if noisy else 'Clean'}, {'missing' if missing else 'complete'}"
        lines += [f"### {title} (`{variant_name(noisy, missing)}`)", ""]
        lines.append("| method | " + " | ".join(f"{r * 100:g} % (Acc / ARI)" for r in rates) + " |")
        lines.append("|---|" + "---|" * len(rates))
        best = {}
        for t in tokens:
            for stat in ("acc_mean", "ari_mean"):
                vals = [getattr(look[(m, t, noisy, missing)], stat) for m in methods
                        if (m, t, noisy, missing) in look]
                vals = [round(float(v), 3) for v in vals if not math.isnan(float(v))]
                best[(t, stat)] = max(vals) if vals else None
        for m in methods:
            cells = []
            for t in tokens:
                r = look.get((m, t, noisy, missing))
                if r is None:
                    cells.append("–")
                    continue
                parts = []
                for stat, std in (("acc_mean", "acc_std"), ("ari_mean", "ari_std")):
                    mean = float(getattr(r, stat))
                    text = _fmt(mean, getattr(r, std))
                    if not math.isnan(mean) and best[(t, stat)] is not None and round(mean, 3) == best[(t, stat)]:
                        head, _, tail = text.partition("±")
                        text = f"**{head}**" + (f"±{tail}" if tail else "")
                    parts.append(text)
                cells.append(" / ".join(parts))
            lines.append(f"| {_label(m)} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _paper_block(look, dataset_name)
    return "\n".join(lines).rstrip() + "\n"


def _paper_block(look: dict, dataset_name: str) -> list[str]:
    entry = paper_entry(dataset_name)
    note = ("The paper's protocol differs (its own data split and grid, a fixed set of "
            "conditions, its trained models), so these figures are for orientation, not a "
            "reproduction check. SPEC quotes them at 10 % assignment without naming the "
            "noise / missing variant, so ours are given for every variant.")
    lines = ["### The paper's figures (Table III)", ""]
    if entry is None:
        lines += [f"The paper reports no figures for {dataset_name}; those SPEC §10 quotes, for "
                  "orientation only:", "",
                  "| data set | rate | method | paper Acc / ARI |", "|---|---|---|---|"]
        for e in PAPER.values():
            for m, v in e["methods"].items():
                lines.append(f"| {e['dataset']} | {e['rate'] * 100:g} % | {_label(m)} | "
                             f"{v['acc']:.3f} / {v['ari']:.3f} |")
        return lines + ["", note, ""]
    t = rate_token(entry["rate"])
    lines += [f"{entry['dataset']}, {entry['rate'] * 100:g} % assignment: paper vs ours "
              "(Acc / ARI, our means over plans).", ""]
    heads = [variant_name(n, mi).replace("_", ", ") for n, mi in VARIANTS]
    lines.append("| method | paper | " + " | ".join(f"ours: {h}" for h in heads) + " |")
    lines.append("|---|---|" + "---|" * len(heads))
    for m, v in entry["methods"].items():
        ours = []
        for noisy, missing in VARIANTS:
            r = look.get((m, t, noisy, missing))
            ours.append("–" if r is None else f"{_fmt(r.acc_mean, None)} / {_fmt(r.ari_mean, None)}")
        lines.append(f"| {_label(m)} | {v['acc']:.3f} / {v['ari']:.3f} | " + " | ".join(ours) + " |")
    return lines + ["", note, ""]


# --------------------------------------------------------------------------- figure


def figure_examples(arrays, conditions: Mapping[str, np.ndarray], predictions: Mapping[str, np.ndarray],
                    class_names: Sequence[str], plan_indices: Sequence[int], condition_key: str,
                    cell_px: int = 4) -> np.ndarray:
    """Example completions like the paper's Fig. 8, as a BGR uint8 image.

    One row per plan in ``plan_indices``: the ground truth (captioned with the plan id),
    the condition ``conditions[condition_key]`` (seeded cells coloured, free unlabelled
    cells white, walls dark, outside grey), then each method's output of
    ``predictions`` (``{method: (N, G, G)}`` aligned with ``arrays``, e.g. from
    :func:`run_predictors`) captioned with the plan's accuracy and the method's name. A legend
    of ``class_names`` closes the sheet (:func:`spcomapgan.core.render.contact_sheet`, pad 4).
    """
    a = check_split_arrays(arrays)
    occ, labels, ids = a["occupancy"], a["labels"], a["plan_ids"]
    n = occ.shape[0]
    if not isinstance(conditions, Mapping) or condition_key not in conditions:
        raise ValueError(f"condition_key: {condition_key!r} not among the conditions "
                         f"{sorted(conditions) if isinstance(conditions, Mapping) else conditions!r}")
    conds = _check_conditions({condition_key: conditions[condition_key]}, occ.shape)
    cond = conds[condition_key][0]
    if not isinstance(predictions, Mapping) or not predictions:
        raise ValueError("predictions: expected a non-empty mapping {method: (N, G, G) labels}")
    preds = {m: _check_prediction(m, p, occ.shape) for m, p in predictions.items()}
    idx = [int(i) for i in np.asarray(plan_indices).ravel()]
    if not idx:
        raise ValueError("plan_indices: expected at least one plan")
    if any(not 0 <= i < n for i in idx):
        raise ValueError(f"plan_indices: must lie in [0, {n}), got {idx}")
    L = len(class_names)
    if L < 1:
        raise ValueError("class_names: expected at least one class name")
    top = max(int(labels[idx].max()), int(cond[idx].max()), *(int(p[idx].max()) for p in preds.values()))
    if top >= L:
        raise ValueError(f"class_names: {L} names, but class index {top} occurs")
    if isinstance(cell_px, bool) or not isinstance(cell_px, (int, np.integer)) or cell_px < 1:
        raise ValueError(f"cell_px: expected a positive integer, got {cell_px!r}")

    rate, noisy, missing = conds[condition_key][1:]
    cond_text = f"cond {rate * 100:g}% {'noisy' if noisy else 'clean'} {'missing' if missing else 'complete'}"
    tiles = []
    for i in idx:
        tiles.append(render.caption(render.colour_map(occ[i], labels[i], L, cell_px), f"GT {ids[i]}"))
        tiles.append(render.caption(render.colour_map(occ[i], cond[i], L, cell_px), cond_text))
        for m, p in preds.items():
            acc = cell_accuracy(p[i], labels[i], occ[i])
            acc_text = "-" if math.isnan(acc) else f"{acc:.2f}"  # first: long names get cut
            tiles.append(render.caption(render.colour_map(occ[i], p[i], L, cell_px), f"{acc_text} {_label(m)}"))
    sheet = render.contact_sheet(tiles, columns=2 + len(preds))
    return render.with_legend(sheet, list(class_names))


# --------------------------------------------------------------------------- files


def _csv_value(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "nan" if math.isnan(float(v)) else f"{float(v) + 0.0:.6f}".replace("-0.000000", "0.000000")
    return str(v)


def _csv_rows(df: pd.DataFrame, columns: Sequence[str]) -> list[list[str]]:
    rows = []
    for rec in df[list(columns)].itertuples(index=False):
        row = []
        for c, v in zip(columns, rec):
            row.append(f"{float(v):g}" if c == "rate" else _csv_value(v))
        rows.append(row)
    return rows


def write_reports(out_dir, per_plan: pd.DataFrame, summary: pd.DataFrame, figure: np.ndarray | None,
                  dataset_name: str, methods_order: Sequence[str] | None = None,
                  caption: str | None = None) -> None:
    """Write ``metrics.json``, ``table.csv``, ``per_plan.csv``, ``table.md`` and ``examples.png``.

    All through the atomic writers of :mod:`spcomapgan.core.io`; the same inputs give the same
    bytes (see the module docstring for the formats). ``figure=None`` writes no
    ``examples.png``. ``caption`` goes under the markdown table's heading.
    """
    _check_columns("per_plan", per_plan, PER_PLAN_COLUMNS)
    _check_columns("summary", summary, SUMMARY_COLUMNS)
    out = Path(out_dir)
    per_plan = _sorted(per_plan, methods_order, extra=["plan"])
    summary = _sorted(summary, methods_order)
    io.write_json(out / "metrics.json", flat_metrics(summary))
    io.write_csv(out / "table.csv", SUMMARY_COLUMNS, _csv_rows(summary, SUMMARY_COLUMNS))
    io.write_csv(out / "per_plan.csv", PER_PLAN_COLUMNS, _csv_rows(per_plan, PER_PLAN_COLUMNS))
    io.write_text(out / "table.md", markdown_table(summary, dataset_name, methods_order, caption))
    if figure is not None:
        img = np.asarray(figure)
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
            raise ValueError(f"figure: expected an (H, W, 3) uint8 BGR image, got {img.dtype} {img.shape}")
        io.write_png(out / "examples.png", img)
