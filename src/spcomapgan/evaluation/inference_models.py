"""The inference-model table (paper Table III, docs/method.md#inference-model-table).

Every inference model -- the learned generators and the rule-based baselines -- is
given the same condition maps ``C_tmp`` of the test plans and scored per plan:

1. :func:`spcomapgan.completion.heldout_conditions.make_test_conditions` draws the fixed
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
See :mod:`spcomapgan.completion.heldout_conditions` (``r10_noisy_missing``). The flat metric keys
use the same parts: ``<method>/r<percent>/<clean|noisy>_<complete|missing>/<stat>``
with ``stat`` in ``acc``, ``acc_std``, ``ari``, ``ari_std``.

Method names
------------
Predictors are named by the keys of the mapping passed to :func:`evaluate`
(non-empty strings without ``/``). The usual ones are ``sngan``, ``sngan_noise``,
``unet``, ``unet_noise``, ``nn`` and ``nn_wall``; the tables print them through
:func:`spcomapgan.evaluation.tables.label` with the ``labels`` argument (the stage passes
``inference_models.methods``: ``{id: printed name}``; others are printed as they are).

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
``%g``), ``nan`` for NaN, booleans as ``true`` / ``false``
(:func:`spcomapgan.evaluation.tables.csv_rows`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from spcomapgan.completion.baselines import predict_batch
from spcomapgan.completion.conditions import encode_batch
from spcomapgan.completion.heldout_conditions import (
    VARIANTS,
    check_split_arrays,
    condition_key,
    parse_condition_key,
    rate_token,
    variant_name,
)
from spcomapgan.core import render
from spcomapgan.core.checks import int_param
from spcomapgan.core.grid import NO_LABEL
from spcomapgan.core.metrics import ari as _ari
from spcomapgan.core.metrics import cell_accuracy, summarise
from spcomapgan.evaluation.inference_params import STATS
from spcomapgan.evaluation.tables import (
    best_mean,
    check_columns,
    check_image,
    count_range,
    format_mean_std,
    label,
    mean_std_cell,
    ordered_methods,
    round_metric,
    score_caption,
    sort_rows,
    table_lines,
    write_table_files,
)

__all__ = [
    "PAPER",
    "PER_PLAN_COLUMNS",
    "SUMMARY_COLUMNS",
    "baseline_predictors",
    "check_conditions",
    "check_prediction",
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
"""The paper's Table III figures (docs/method.md#paper-figures), per data set.

``rate`` is the assignment rate they were reported at (10 %). ``variant`` is the
``(noisy, missing)`` condition; ``None`` because the paper does not say which variant the
figures belong to. No other figures are included.
"""

_PAPER_ALIASES = {"houseexpo": ("houseexpo",), "homes": ("homes", "r2v")}


# --------------------------------------------------------------------------- checks


def check_conditions(conditions: Mapping[str, Any], shape: tuple[int, ...]) -> dict[str, tuple]:
    """``{key: (cond array, rate, noisy, missing)}`` after checking every entry.

    Each value must be an integer array of ``shape`` (``(N, G, G)``, the occupancy's) with
    labels in ``[-1, 127]``; each key a condition key
    (:func:`spcomapgan.completion.heldout_conditions.parse_condition_key`).
    """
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


def check_prediction(method: str, pred, shape: tuple[int, ...]) -> np.ndarray:
    """A predictor's output (array or torch tensor) as ``shape`` int8 labels in ``[-1, 127]``.

    ``ValueError`` naming ``method`` for another shape, a non-integer dtype or labels out of range.
    """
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
        import torch  # lazy: ~2 s to import, only a generator's predictor needs it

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
        out[s:s + o.shape[0]] = check_prediction(method, fn(o, c), o.shape)
        if bar is not None:
            bar.update(o.shape[0])
    return out


def run_predictors(arrays, cond_labels, predictors: Mapping[str, Callable], batch_size: int = 64,
                   progress: bool = False) -> dict[str, np.ndarray]:
    """Every predictor's ``(N, G, G)`` int8 output for one ``(N, G, G)`` condition map stack."""
    a = check_split_arrays(arrays)
    predictors = _check_predictors(predictors)
    batch_size = int_param("batch_size", batch_size, 1)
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
    conds = check_conditions(conditions, occ.shape)
    predictors = _check_predictors(predictors)
    batch_size = int_param("batch_size", batch_size, 1)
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


def summarise_table(per_plan: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread over plans per (method, rate, noisy, missing).

    :func:`spcomapgan.core.metrics.summarise` per group (NaN plans ignored; ``std`` is the
    sample standard deviation, 0 for one plan). Returns :data:`SUMMARY_COLUMNS`
    (``n``: plans with a score), sorted by method name, rate, noisy, missing.
    """
    check_columns("per_plan", per_plan, PER_PLAN_COLUMNS)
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


def flat_metrics(summary: pd.DataFrame) -> dict[str, float | None]:
    """Flat numbers for ``dvc metrics diff``, rounded to 4 decimals (``None`` for NaN).

    Keys ``<method>/r<percent>/<clean|noisy>_<complete|missing>/<stat>``, ``stat`` one of
    :data:`~spcomapgan.evaluation.inference_params.STATS`: ``acc``, ``acc_std``, ``ari``, ``ari_std``
    (means and standard deviations over plans);
    e.g. ``"sngan/r10/clean_complete/acc"``. Sorted by key.
    """
    check_columns("summary", summary, SUMMARY_COLUMNS)
    out: dict[str, float | None] = {}
    for row in summary.itertuples(index=False):
        base = f"{row.method}/{rate_token(row.rate)}/{variant_name(row.noisy, row.missing)}"
        values = (row.acc_mean, row.acc_std, row.ari_mean, row.ari_std)
        out.update({f"{base}/{stat}": round_metric(v) for stat, v in zip(STATS, values, strict=True)})
    return dict(sorted(out.items()))


# --------------------------------------------------------------------------- markdown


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


def markdown_table(summary: pd.DataFrame, dataset_name: str, methods_order: Sequence[str] | None = None,
                   caption: str | None = None, labels: Mapping[str, str] | None = None) -> str:
    """The inference-model table as GitHub markdown, laid out like the paper's Table III.

    One sub-table per condition variant (clean/noisy x complete/missing), methods as
    rows, assignment rates as columns, each cell ``acc / ari`` as ``mean±std`` over
    plans (mean to 3 decimals, std to 2); the best mean accuracy and the best mean ARI
    of each column are in bold. Methods in ``methods_order`` come first (a listed
    method with no results gets ``–`` cells), the others follow by name; each is printed
    as :func:`spcomapgan.evaluation.tables.label` with ``labels``.

    A closing block quotes the paper's figures (:data:`PAPER`) beside ours for the
    same method at the same rate (in all four variants, since the paper does not name the
    paper's); for a data set the paper did not report, all its figures are quoted
    for orientation only.
    """
    check_columns("summary", summary, SUMMARY_COLUMNS)
    methods = ordered_methods(summary["method"], methods_order)
    look = _lookup(summary)
    rates = sorted({float(r) for r in summary["rate"]})
    tokens = [rate_token(r) for r in rates]
    present = {(bool(r.noisy), bool(r.missing)) for r in summary.itertuples(index=False)}

    lines = [f"## Inference models: {dataset_name}", ""]
    if caption:
        lines += [str(caption), ""]
    lines += [
        f"Per-cell accuracy / ARI over the free labelled cells of each test plan, mean±std over "
        f"{count_range(summary['n'])} plans; best mean per column in bold. Conditions: uniformly drawn "
        "seeds at the given assignment rate; *noisy*: a fraction of the seeds relabelled with a wrong "
        "class; *missing*: every seed of half the rooms deleted (docs/method.md#test-conditions).",
        "",
    ]
    stats = (("acc_mean", "acc_std"), ("ari_mean", "ari_std"))
    for noisy, missing in VARIANTS:
        if (noisy, missing) not in present:
            continue
        title = f"{'Noisy' if noisy else 'Clean'}, {'missing' if missing else 'complete'}"
        lines += [f"### {title} (`{variant_name(noisy, missing)}`)", ""]
        best = {(t, stat): best_mean(getattr(look[(m, t, noisy, missing)], stat) for m in methods
                                     if (m, t, noisy, missing) in look)
                for t in tokens for stat, _ in stats}
        rows = []
        for m in methods:
            cells = []
            for t in tokens:
                r = look.get((m, t, noisy, missing))
                cells.append("–" if r is None else " / ".join(
                    mean_std_cell(getattr(r, stat), getattr(r, std), best[(t, stat)]) for stat, std in stats))
            rows.append([label(m, labels), *cells])
        lines += table_lines(["method", *(f"{r * 100:g} % (Acc / ARI)" for r in rates)], rows)
        lines.append("")
    lines += _paper_block(look, dataset_name, labels)
    return "\n".join(lines).rstrip() + "\n"


def _paper_block(look: dict, dataset_name: str, labels: Mapping[str, str] | None) -> list[str]:
    entry = paper_entry(dataset_name)
    note = ("The paper's protocol differs (its own data split and grid, a fixed set of "
            "conditions, its trained models), so these figures are for orientation, not a "
            "reproduction check. They are quoted at 10 % assignment without naming the "
            "noise / missing variant, so ours are given for every variant.")
    lines = ["### The paper's figures (Table III)", ""]
    if entry is None:
        lines += [f"The paper reports no figures for {dataset_name}; those it reports (docs/method.md#paper-figures), for "
                  "orientation only:", ""]
        lines += table_lines(["data set", "rate", "method", "paper Acc / ARI"], [
            [e["dataset"], f"{e['rate'] * 100:g} %", label(m, labels), f"{v['acc']:.3f} / {v['ari']:.3f}"]
            for e in PAPER.values() for m, v in e["methods"].items()])
        return lines + ["", note, ""]
    t = rate_token(entry["rate"])
    lines += [f"{entry['dataset']}, {entry['rate'] * 100:g} % assignment: paper vs ours "
              "(Acc / ARI, our means over plans).", ""]
    heads = [variant_name(n, mi).replace("_", ", ") for n, mi in VARIANTS]
    rows = []
    for m, v in entry["methods"].items():
        ours = []
        for noisy, missing in VARIANTS:
            r = look.get((m, t, noisy, missing))
            ours.append("–" if r is None else
                        f"{format_mean_std(r.acc_mean, None)} / {format_mean_std(r.ari_mean, None)}")
        rows.append([label(m, labels), f"{v['acc']:.3f} / {v['ari']:.3f}", *ours])
    lines += table_lines(["method", "paper", *(f"ours: {h}" for h in heads)], rows)
    return lines + ["", note, ""]


# --------------------------------------------------------------------------- figure


def figure_examples(arrays, conditions: Mapping[str, np.ndarray], predictions: Mapping[str, np.ndarray],
                    class_names: Sequence[str], plan_indices: Sequence[int], condition_key: str,
                    cell_px: int = 4, labels: Mapping[str, str] | None = None) -> np.ndarray:
    """Example completions like the paper's Fig. 8, as a BGR uint8 image.

    One row per plan in ``plan_indices``: the ground truth (captioned with the plan id),
    the condition ``conditions[condition_key]`` (seeded cells coloured, free unlabelled
    cells white, walls dark, outside grey), then each method's output of
    ``predictions`` (``{method: (N, G, G)}`` aligned with ``arrays``, e.g. from
    :func:`run_predictors`) captioned with the plan's accuracy and the method's name
    (:func:`spcomapgan.evaluation.tables.label` with ``labels``). A legend of ``class_names``
    closes the sheet (:func:`spcomapgan.core.render.contact_sheet`, pad 4). Tiles are
    ``G * cell_px`` pixels square.
    """
    a = check_split_arrays(arrays)
    occ, truth, ids = a["occupancy"], a["labels"], a["plan_ids"]
    n = occ.shape[0]
    if not isinstance(conditions, Mapping) or condition_key not in conditions:
        raise ValueError(f"condition_key: {condition_key!r} not among the conditions "
                         f"{sorted(conditions) if isinstance(conditions, Mapping) else conditions!r}")
    conds = check_conditions({condition_key: conditions[condition_key]}, occ.shape)
    cond = conds[condition_key][0]
    if not isinstance(predictions, Mapping) or not predictions:
        raise ValueError("predictions: expected a non-empty mapping {method: (N, G, G) labels}")
    preds = {m: check_prediction(m, p, occ.shape) for m, p in predictions.items()}
    idx = [int(i) for i in np.asarray(plan_indices).ravel()]
    if not idx:
        raise ValueError("plan_indices: expected at least one plan")
    if any(not 0 <= i < n for i in idx):
        raise ValueError(f"plan_indices: must lie in [0, {n}), got {idx}")
    L = len(class_names)
    if L < 1:
        raise ValueError("class_names: expected at least one class name")
    top = max(int(truth[idx].max()), int(cond[idx].max()), *(int(p[idx].max()) for p in preds.values()))
    if top >= L:
        raise ValueError(f"class_names: {L} names, but class index {top} occurs")
    cell_px = int_param("cell_px", cell_px, 1)

    rate, noisy, missing = conds[condition_key][1:]
    cond_text = f"cond {rate * 100:g}% {'noisy' if noisy else 'clean'} {'missing' if missing else 'complete'}"
    tiles = []
    for i in idx:
        tiles.append(render.caption(render.colour_map(occ[i], truth[i], L, cell_px), f"GT {ids[i]}"))
        tiles.append(render.caption(render.colour_map(occ[i], cond[i], L, cell_px), cond_text))
        for m, p in preds.items():
            acc = cell_accuracy(p[i], truth[i], occ[i])
            tiles.append(render.caption(render.colour_map(occ[i], p[i], L, cell_px), score_caption(acc, m, labels)))
    sheet = render.contact_sheet(tiles, columns=2 + len(preds))
    return render.with_legend(sheet, list(class_names))


# --------------------------------------------------------------------------- files


def write_reports(out_dir, per_plan: pd.DataFrame, summary: pd.DataFrame, figure: np.ndarray | None,
                  dataset_name: str, methods_order: Sequence[str] | None = None,
                  caption: str | None = None, labels: Mapping[str, str] | None = None) -> None:
    """Write ``metrics.json``, ``table.csv``, ``per_plan.csv``, ``table.md`` and ``examples.png``.

    Through :func:`spcomapgan.evaluation.tables.write_table_files`; the same inputs give the
    same bytes (see the module docstring for the formats). ``figure=None`` writes no
    ``examples.png``. ``caption`` goes under the markdown table's heading; ``labels``: the
    printed method names (:func:`spcomapgan.evaluation.tables.label`).
    """
    check_columns("per_plan", per_plan, PER_PLAN_COLUMNS)
    check_columns("summary", summary, SUMMARY_COLUMNS)
    figures = {"examples.png": None if figure is None else check_image("figure", figure)}
    per_plan = sort_rows(per_plan, methods_order, ["rate", "noisy", "missing", "plan"])
    summary = sort_rows(summary, methods_order, ["rate", "noisy", "missing"])
    write_table_files(out_dir, flat_metrics(summary),
                      {"table.csv": (SUMMARY_COLUMNS, summary), "per_plan.csv": (PER_PLAN_COLUMNS, per_plan)},
                      markdown_table(summary, dataset_name, methods_order, caption, labels), figures)
