"""The semantic-mapping table (paper Table II, docs/method.md#semantic-mapping-table).

Each run -- one method x observation condition x home x seed -- gives a semantic map of one
test home: predicted labels (class indices for the SpCoMapGAN variants, concept ids for
SpCoMapping / SpCoA) and the predicted place name of every cell. This module scores
the runs, summarises them over homes and seeds and writes the table:

1. :func:`score_run` scores one map over ``E`` (free cells with a ground-truth label,
   :func:`spcomapgan.core.metrics.evaluation_mask`): word accuracy, class F1 and class
   accuracy (one-vs-rest per place name, macro average), ARI, and word accuracy and ARI over
   the cells of ``E`` far from every observed cell (docs/method.md#metrics,
   docs/method.md#unobserved-cells).
2. :func:`score_runs` does so for every run record: one row per run
   (:data:`PER_RUN_COLUMNS`).
3. :func:`summarise` gives mean, sample standard deviation and count per
   (method, condition), :func:`flat_metrics` the flat numbers for ``dvc metrics diff``,
   :func:`markdown_table` the table (one sub-table per observation condition), and
   :func:`write_reports` writes them with a picture like the paper's Fig. 5 and the
   entropy maps (:func:`spcomapgan.evaluation.semantic_figures.figure_maps`,
   :func:`~spcomapgan.evaluation.semantic_figures.figure_uncertainty`).

Run records
-----------
A run is a mapping with

- ``method``: a method id (non-empty string without ``/``; the stage's are the keys of
  ``semantic_mapping.methods``), printed through :func:`spcomapgan.evaluation.tables.label`
  with the ``labels`` argument (``semantic_mapping.methods``; others as they are);
- ``condition``: a key of :data:`CONDITIONS` (``all``, ``half``: the greedy tour;
  ``detour_all``, ``detour_half``: the detour tour);
- ``home`` and ``seed``: integers >= 0; ``plan_id`` (optional, default ``""``): a string;
- ``occupancy``: ``(G, G)`` int cell states; ``labels``: ``(G, G)`` int ground-truth
  class indices (``-1``: none);
- ``pred_labels``: ``(G, G)`` int predicted labels (class indices or concept ids;
  ``-1`` on non-free cells), used for the ARI only;
- ``pred_names``: ``(G, G)`` predicted place-name strings (``""`` or ``None``: no name);
- ``true_names``: the place-name word of each class (length ``L``), so a cell's true
  name is ``true_names[labels]``;
- ``entropy`` (optional): ``(G, G)`` float per-cell posterior entropy in nats; ``None``
  or an all-NaN map (methods without a posterior) means none;
- ``observed`` (optional): ``(G, G)`` bool, the cells with at least one observation in the
  run's condition, with ``metres_per_cell`` (a float > 0, the home's cell size); without
  ``observed`` (or ``None``) the far-cell scores are NaN.

Scores
------
- **word accuracy**: fraction of cells of ``E`` whose predicted name equals the true
  name (:func:`spcomapgan.core.metrics.word_accuracy`); a cell without a name is wrong.
- **class F1 / class accuracy**: :func:`spcomapgan.core.metrics.class_scores` over the
  place names of the data set's classes (``true_names``, duplicates merged) that occur
  in the truth or in the prediction of the home: a name predicted but absent from the
  home scores F1 0; cells with no name or a name outside ``true_names`` are misses of
  their true name, not a name of their own. Class accuracy, one-vs-rest, is dominated by
  true negatives; the table prints it last.
- **ARI**: :func:`spcomapgan.core.metrics.ari` of ``pred_labels`` (independent of the
  numbering; ``-1`` on a cell of ``E`` is one more cluster).
- **far word accuracy / far ARI** (``word_acc_far``, ``ari_far``): the same over the cells
  of ``E`` farther than ``far_radius_m`` metres from every observed cell
  (:func:`spcomapgan.core.metrics.far_cells`): what the map says where the robot never
  looked. NaN when no cell of ``E`` is far. ``far_frac`` (per run, not a score): the
  fraction of ``E`` that is far.

Every score is NaN for a home with an empty ``E``.

Files written by :func:`write_reports` (all atomic, byte-deterministic)
-------------------------------------------------------------------------
``metrics.json``
    :func:`flat_metrics`, keys ``<method>/<condition>/<stat>`` sorted, values rounded
    to 4 decimals (``null`` for NaN).
``table.csv``
    :data:`SUMMARY_COLUMNS`, one row per (method, condition).
``per_run.csv``
    :data:`PER_RUN_COLUMNS`, one row per run.
``table.md``
    :func:`markdown_table`.
``maps.png``, ``uncertainty.png``
    the :func:`~spcomapgan.evaluation.semantic_figures.figure_maps` and
    :func:`~spcomapgan.evaluation.semantic_figures.figure_uncertainty` images (each only when given).

In both CSV files rows are sorted by method (``methods_order`` first, then the rest by
name), condition (:data:`CONDITIONS` order), home and seed; floats are written with
``%.6f``, ``nan`` for NaN (:func:`spcomapgan.evaluation.tables.csv_rows`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from spcomapgan.core import metrics
from spcomapgan.core.checks import float_param, int_array, int_param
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
    sort_rows,
    table_lines,
    write_table_files,
)
from spcomapgan.evaluation.semantic_stats import CONDITIONS, FAR_RADIUS_M, STATS

__all__ = [
    "CONDITIONS",
    "FAR_RADIUS_M",
    "PAPER",
    "PER_RUN_COLUMNS",
    "STATS",
    "SUMMARY_COLUMNS",
    "check_record",
    "check_true_names",
    "condition_rank",
    "evaluated_names",
    "flat_metrics",
    "markdown_table",
    "score_run",
    "score_runs",
    "summarise",
    "write_reports",
]

_STAT_TITLES = {"word_acc": "word acc.", "class_f1": "class F1", "ari": "ARI", "word_acc_far": "far word acc.",
                "ari_far": "far ARI", "class_acc": "class acc."}

PER_RUN_COLUMNS = ["method", "condition", "home", "plan_id", "seed", *STATS, "far_frac"]
SUMMARY_COLUMNS = ["method", "condition",
                   *(f"{s}_{x}" for s in STATS for x in ("mean", "std")), "far_frac_mean",
                   "n", "n_far", "n_homes", "n_seeds"]
_COUNTS = ["n", "n_far", "n_homes", "n_seeds"]

PAPER = {
    "condition": "half",
    "methods": {
        "spcomapgan": {"word_acc": 0.444, "ari": 0.405},
        "spcomapping": {"word_acc": 0.284, "ari": 0.117},
        "spcoa": {"word_acc": 0.248, "ari": 0.150},
    },
}
"""The paper's Table II figures (docs/method.md#paper-figures): the missing-observation
condition (observations up to ``T/2``), word accuracy and ARI only. No other figures
are included."""


# --------------------------------------------------------------------------- checks


def _same_shape(name: str, a: np.ndarray, shape: tuple) -> np.ndarray:
    if a.shape != shape:
        raise ValueError(f"{name}: shape {a.shape} does not match occupancy shape {shape}")
    return a


def _int_grid(name: str, a, shape: tuple) -> np.ndarray:
    """``a`` as an integer array of the occupancy's ``(G, G)`` ``shape``."""
    return _same_shape(name, int_array(name, a, 2), shape)


def _name_grid(pred_names, shape: tuple) -> np.ndarray:
    """``pred_names`` as a ``shape`` object array of strings (``None`` -> ``""``)."""
    a = _same_shape("pred_names", np.asarray(pred_names), shape)
    if a.dtype.kind == "U":
        return a.astype(object)
    if a.dtype.kind != "O":
        raise ValueError(f"pred_names: expected place-name strings, got dtype {a.dtype}")
    flat = a.ravel()
    none = np.equal(flat, None)
    bad = ~(none | _IS_STR(flat).astype(bool))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        idx = tuple(int(k) for k in np.unravel_index(i, a.shape))
        raise ValueError(f"pred_names: expected strings (or None), got {type(flat[i]).__name__} at {idx}")
    out = a.copy()
    out[none.reshape(a.shape)] = ""
    return out


_IS_STR = np.frompyfunc(lambda v: isinstance(v, str), 1, 1)
"""Elementwise ``isinstance(v, str)`` over an object array (a C loop; ``np.ndenumerate`` is ~20x slower)."""


def check_true_names(true_names) -> list[str]:
    """The place-name word of each class (length ``L``) as a list of non-empty strings."""
    if isinstance(true_names, str) or not isinstance(true_names, (Sequence, np.ndarray)):
        raise ValueError(f"true_names: expected a list of place names, one per class, got {true_names!r}")
    names = list(true_names)
    if not names or any(not isinstance(n, str) or not n for n in names):
        raise ValueError(f"true_names: expected non-empty place-name strings, one per class, got {names!r}")
    return names


def _checked(occupancy, labels, pred_labels, pred_names, true_names):
    occ = int_array("occupancy", occupancy, 2)
    lab = _int_grid("labels", labels, occ.shape)
    pl = _int_grid("pred_labels", pred_labels, occ.shape)
    pn = _name_grid(pred_names, occ.shape)
    names = check_true_names(true_names)
    if lab.size and int(lab.max()) >= len(names):
        raise ValueError(f"true_names: {len(names)} names, but class index {int(lab.max())} occurs in labels")
    return occ, lab, pl, pn, names


def evaluated_names(occupancy: np.ndarray, labels: np.ndarray, pred_names: np.ndarray,
                    true_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Predicted and true place names of the cells of ``E``, as two aligned 1-D arrays.

    ``occupancy``, ``labels`` and ``pred_names``: checked ``(G, G)`` grids (see
    :func:`check_record`); a cell's true name is ``true_names[labels]``.
    """
    e = metrics.evaluation_mask(occupancy, labels)
    return pred_names[e], metrics.names_of(labels[e], true_names)


# --------------------------------------------------------------------------- scores


def score_run(occupancy, labels, pred_labels, pred_names, true_names, *, observed=None,
              metres_per_cell: float | None = None, far_radius_m: float = FAR_RADIUS_M) -> dict[str, float]:
    """The scores (docs/method.md#metrics) of one semantic map over ``E`` (free cells with a ground-truth label).

    ``word_acc``: fraction of cells whose predicted name equals the true name
    ``true_names[labels]``; ``class_f1`` / ``class_acc``: one-vs-rest F1 and accuracy per
    place name of ``true_names`` that occurs in the truth or the prediction, macro average
    (:func:`spcomapgan.core.metrics.class_scores`); ``ari``: adjusted Rand index of
    ``pred_labels`` (:func:`spcomapgan.core.metrics.ari`). All NaN for an empty ``E``.

    ``word_acc_far`` / ``ari_far``: the same over ``E`` ∩ far, the far cells being
    :func:`spcomapgan.core.metrics.far_cells` of ``observed`` (``(G, G)`` bool) with
    ``metres_per_cell`` and ``far_radius_m`` (docs/method.md#unobserved-cells); NaN when
    that set is empty or ``observed`` is ``None``. ``far_frac``: the fraction of ``E``
    that is far (NaN likewise). Keys in :data:`STATS` order, then ``far_frac``.

    ``ValueError`` for mismatched shapes, non-integer label grids, non-string names, a
    class index without a name, or ``observed`` without a valid ``metres_per_cell``.
    """
    occ, lab, pl, pn, names = _checked(occupancy, labels, pred_labels, pred_names, true_names)
    p, t = evaluated_names(occ, lab, pn, names)
    cs = metrics.class_scores(p, t, names=names)
    out = {
        "word_acc": metrics.word_accuracy(p, t),
        "class_f1": cs["f1"],
        "ari": metrics.ari(pl, lab, occ),
        "word_acc_far": np.nan,
        "ari_far": np.nan,
        "class_acc": cs["accuracy"],
        "far_frac": np.nan,
    }
    if observed is None:
        return out
    if metres_per_cell is None:
        raise ValueError("metres_per_cell: needed with observed (the home's cell size in metres)")
    far = metrics.far_cells(observed, occ, metres_per_cell, far_radius_m)
    n_e = int(metrics.evaluation_mask(occ, lab).sum())
    pf, tf = evaluated_names(occ[far], lab[far], pn[far], names)
    out["word_acc_far"] = metrics.word_accuracy(pf, tf)
    out["ari_far"] = metrics.ari(pl[far], lab[far], occ[far])
    out["far_frac"] = tf.size / n_e if n_e else np.nan
    return out


def check_record(rec, i: int) -> dict[str, Any]:
    """The validated fields of run record ``i`` (see the module docstring).

    Grids checked against the ``(G, G)`` occupancy, ``plan_id`` a string, ``pred_names`` an
    object array of strings, ``entropy`` ``None`` or a float64 map in nats, ``observed``
    ``None`` or a bool map with ``metres_per_cell`` a float > 0. ``ValueError`` naming
    ``records[i]``.
    """
    where = f"records[{i}]"
    if not isinstance(rec, Mapping):
        raise ValueError(f"{where}: expected a mapping, got {type(rec).__name__}")
    need = ("method", "condition", "home", "seed", "occupancy", "labels", "pred_labels", "pred_names",
            "true_names")
    missing = [k for k in need if k not in rec]
    if missing:
        raise ValueError(f"{where}: missing {missing} (have {sorted(rec)})")
    method = rec["method"]
    if not isinstance(method, str) or not method or "/" in method:
        raise ValueError(f"{where}: method must be a non-empty string without '/', got {method!r}")
    cond = rec["condition"]
    if not isinstance(cond, str) or cond not in CONDITIONS:
        raise ValueError(f"{where}: unknown condition {cond!r}; expected one of {list(CONDITIONS)}")
    plan_id = rec.get("plan_id")
    plan_id = "" if plan_id is None else str(plan_id)
    try:
        home = int_param("home", rec["home"], 0)
        seed = int_param("seed", rec["seed"], 0)
        occ, lab, pl, pn, names = _checked(rec["occupancy"], rec["labels"], rec["pred_labels"],
                                           rec["pred_names"], rec["true_names"])
        ent = rec.get("entropy")
        if ent is not None:
            ent = _same_shape("entropy", np.asarray(ent), occ.shape).astype(np.float64)
            if np.isnan(ent).all():
                ent = None  # the infer stage's "no posterior"
        observed, step = rec.get("observed"), None
        if observed is not None:
            observed = _same_shape("observed", np.asarray(observed), occ.shape)
            if observed.dtype != bool:
                raise ValueError(f"observed: expected a boolean map, got dtype {observed.dtype}")
            step = float_param("metres_per_cell", rec.get("metres_per_cell"))
    except ValueError as e:
        raise ValueError(f"{where} ({method}, {cond}): {e}") from None
    return {"method": method, "condition": cond, "home": home, "plan_id": plan_id, "seed": seed,
            "occupancy": occ, "labels": lab, "pred_labels": pl, "pred_names": pn, "true_names": names,
            "entropy": ent, "observed": observed, "metres_per_cell": step}


def score_runs(records: Iterable[Mapping], *, far_radius_m: float = FAR_RADIUS_M) -> pd.DataFrame:
    """Scores of every run record (see the module docstring), one row per run.

    Returns :data:`PER_RUN_COLUMNS` in input order; ``far_radius_m`` as in :func:`score_run`.
    ``ValueError`` for an invalid record (naming it), two records of the same (method,
    condition, home, seed) or a negative radius.
    """
    far_radius_m = float_param("far_radius_m", far_radius_m, strict=False)
    rows = []
    seen: set = set()
    for i, rec in enumerate(records):
        r = check_record(rec, i)
        key = (r["method"], r["condition"], r["home"], r["seed"])
        if key in seen:
            raise ValueError(f"records[{i}]: duplicate run (method, condition, home, seed) = {key}")
        seen.add(key)
        s = score_run(r["occupancy"], r["labels"], r["pred_labels"], r["pred_names"], r["true_names"],
                      observed=r["observed"], metres_per_cell=r["metres_per_cell"], far_radius_m=far_radius_m)
        rows.append({k: r[k] for k in PER_RUN_COLUMNS[:5]} | s)
    df = pd.DataFrame(rows, columns=PER_RUN_COLUMNS)
    return df.astype({"method": object, "condition": object, "home": np.int64, "plan_id": object,
                      "seed": np.int64, **{s: float for s in [*STATS, "far_frac"]}})


# --------------------------------------------------------------------------- summary


def condition_rank(condition: str) -> int:
    """Position of ``condition`` in :data:`CONDITIONS` (table order); unknown ones last."""
    return list(CONDITIONS).index(condition) if condition in CONDITIONS else len(CONDITIONS)


def _sort_runs(df: pd.DataFrame, methods_order: Sequence[str] | None, extra: Sequence[str] = ()) -> pd.DataFrame:
    """Rows by method (``methods_order``, then by name), condition, ``extra``."""
    return sort_rows(df, methods_order, ["condition", *extra], column_ranks={"condition": condition_rank})


def summarise(per_run: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread over homes x seeds per (method, condition).

    :func:`spcomapgan.core.metrics.summarise` per group and score (NaN runs ignored; ``std``
    is the sample standard deviation, 0 for one run). Returns :data:`SUMMARY_COLUMNS`:
    ``<stat>_mean``, ``<stat>_std`` for each of :data:`STATS`, ``far_frac_mean`` (mean
    fraction of ``E`` that is far), ``n`` (runs with a score), ``n_far`` (runs with a far
    cell, over which the far scores are averaged), ``n_homes`` and ``n_seeds`` (distinct
    homes and seeds of the ``n`` runs); rows sorted by method (by name; :func:`write_reports`
    puts them in table order) and condition (:data:`CONDITIONS` order).
    """
    check_columns("per_run", per_run, PER_RUN_COLUMNS)
    unknown = sorted(set(per_run["condition"]) - set(CONDITIONS))
    if unknown:
        raise ValueError(f"per_run: unknown conditions {unknown}; expected {list(CONDITIONS)}")
    rows = []
    for (method, cond), g in per_run.groupby(["method", "condition"], sort=True):
        row: dict[str, Any] = {"method": method, "condition": cond}
        for s in STATS:
            v = metrics.summarise(g[s])
            row[f"{s}_mean"], row[f"{s}_std"] = v["mean"], v["std"]
        row["far_frac_mean"] = metrics.summarise(g["far_frac"])["mean"]
        scored = g[g["word_acc"].astype(float).notna()]
        row["n"] = len(scored)
        row["n_far"] = int(g["word_acc_far"].astype(float).notna().sum())
        row["n_homes"] = scored["home"].nunique()
        row["n_seeds"] = scored["seed"].nunique()
        rows.append(row)
    df = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    df = df.astype({"method": object, "condition": object, **{c: np.int64 for c in _COUNTS},
                    **{c: float for c in SUMMARY_COLUMNS[2:-len(_COUNTS)]}})
    return _sort_runs(df, None)


def flat_metrics(summary: pd.DataFrame) -> dict[str, float | None]:
    """Flat numbers for ``dvc metrics diff``, rounded to 4 decimals (``None`` for NaN).

    Keys ``<method>/<condition>/<stat>`` for each ``stat`` of :data:`STATS` (means over runs)
    and the same with ``_std``, plus ``<method>/<condition>/far_frac`` (mean fraction of
    ``E`` that is far); e.g. ``"spcomapgan/half/word_acc"``, ``"spcoa/detour_all/ari_far"``.
    Sorted by key.
    """
    check_columns("summary", summary, SUMMARY_COLUMNS)
    out: dict[str, float | None] = {}
    for row in summary.itertuples(index=False):
        for s in STATS:
            out[f"{row.method}/{row.condition}/{s}"] = round_metric(getattr(row, f"{s}_mean"))
            out[f"{row.method}/{row.condition}/{s}_std"] = round_metric(getattr(row, f"{s}_std"))
        out[f"{row.method}/{row.condition}/far_frac"] = round_metric(row.far_frac_mean)
    return dict(sorted(out.items()))


# --------------------------------------------------------------------------- markdown


def _percent_range(values) -> str:
    """Fractions as ``x.x %`` or ``lo–hi %`` (NaN ignored; ``–`` for none)."""
    vs = sorted({round(100.0 * float(v), 1) for v in values if not np.isnan(float(v))})
    return "–" if not vs else (f"{vs[0]:.1f} %" if len(vs) == 1 else f"{vs[0]:.1f}–{vs[-1]:.1f} %")


def markdown_table(summary: pd.DataFrame, dataset_name: str, methods_order: Sequence[str] | None = None,
                   caption: str | None = None, labels: Mapping[str, str] | None = None, *,
                   far_radius_m: float = FAR_RADIUS_M) -> str:
    """The semantic-mapping table as GitHub markdown, one sub-table per observation condition.

    A sub-table for each condition of :data:`CONDITIONS` with results (in that order; a
    condition without results is left out), methods as rows and :data:`STATS` as columns
    (word acc., class F1, ARI, far word acc., far ARI, class acc.), each cell ``mean±std``
    over runs (mean to 3 decimals, std to 2); the best mean of each column in bold. Each
    sub-table says how much of ``E`` is far (farther than ``far_radius_m`` from every
    observed cell) and over how many runs the far scores are averaged. Methods in
    ``methods_order`` come first (a listed method with no results gets ``–`` cells), the
    others follow by name; ``methods_order=None``: the methods of ``summary`` by name. Each
    is printed as :func:`spcomapgan.evaluation.tables.label` with ``labels``.

    A closing block quotes the paper's figures (:data:`PAPER`: word acc. and ARI,
    observations up to ``T/2``) beside ours, with a note that the paper's homes and
    observations differ.
    """
    check_columns("summary", summary, SUMMARY_COLUMNS)
    radius = float_param("far_radius_m", far_radius_m, strict=False)
    if methods_order is None:
        methods_order = sorted(set(summary["method"]))
    methods = ordered_methods(summary["method"], methods_order)
    look = {(r.method, r.condition): r for r in summary.itertuples(index=False)}

    lines = [f"## Semantic mapping: {dataset_name}", ""]
    if caption:
        lines += [str(caption), ""]
    lines += [
        "Scores over the free labelled cells *E* of each test home (docs/method.md#metrics): word "
        "accuracy, class F1 (one-vs-rest per place name, macro average) and ARI; *far* word accuracy "
        f"and ARI: the same over the cells of *E* farther than {radius:g} m from every observed cell, "
        "where the map is inferred rather than observed (docs/method.md#unobserved-cells); class "
        "accuracy (the paper's metric) last: one-vs-rest, it is dominated by true negatives and high "
        f"for every method. Mean±std over {count_range(summary['n'])} runs "
        f"({count_range(summary['n_homes'])} homes × {count_range(summary['n_seeds'])} seeds); far scores "
        "over the runs with a far cell; best mean per column in bold. *all observations*: the whole "
        "tour; *up to T/2*: only the observations with t ≤ T/2 (missing observation); *detour tour*: "
        "the same homes toured by the detour policy (revisits and detours), a path unlike the "
        "greedy room tour the other conditions use.",
        "",
    ]
    for c, title in CONDITIONS.items():
        group = summary[summary["condition"] == c]
        if group.empty:
            continue
        best = {s: best_mean(getattr(look[(m, c)], f"{s}_mean") for m in methods if (m, c) in look)
                for s in STATS}
        rows = []
        for m in methods:
            r = look.get((m, c))
            rows.append([label(m, labels), *("–" if r is None else
                                             mean_std_cell(getattr(r, f"{s}_mean"), getattr(r, f"{s}_std"), best[s])
                                             for s in STATS)])
        lines += [
            f"### {title[0].upper()}{title[1:]} (`{c}`)", "",
            f"Far cells: {_percent_range(group['far_frac_mean'])} of *E* on average; far scores over "
            f"{count_range(group['n_far'])} runs.", "",
            *table_lines(["method", *(_STAT_TITLES[s] for s in STATS)], rows), "",
        ]
    lines += _paper_block(look, labels)
    return "\n".join(lines).rstrip() + "\n"


def _paper_block(look: dict, labels: Mapping[str, str] | None) -> list[str]:
    c = PAPER["condition"]
    rows = []
    for m, v in PAPER["methods"].items():
        r = look.get((m, c))
        ours = (["–", "–"] if r is None else
                [format_mean_std(r.word_acc_mean, None), format_mean_std(r.ari_mean, None)])
        rows.append([label(m, labels), f"{v['word_acc']:.3f}", f"{v['ari']:.3f}", *ours])
    return [
        "### The paper's figures (Table II)",
        "",
        f"Missing observation ({CONDITIONS[c]}): paper vs ours (word acc. / ARI, our means over runs).",
        "",
        *table_lines(["method", "paper word acc.", "paper ARI", "ours word acc.", "ours ARI"], rows),
        "",
        "The paper's test homes and observations differ from ours (its own simulated homes, "
        "observation data and trained models), so these figures are for orientation, not a "
        "reproduction check. The paper quotes no class accuracy / F1, no far-cell scores and no "
        "all-observation or detour-tour figures.",
        "",
    ]


# --------------------------------------------------------------------------- files


def write_reports(out_dir, per_run: pd.DataFrame, summary: pd.DataFrame, maps_figure: np.ndarray | None,
                  uncertainty_figure: np.ndarray | None, dataset_name: str,
                  methods_order: Sequence[str] | None = None, caption: str | None = None,
                  labels: Mapping[str, str] | None = None, *, far_radius_m: float = FAR_RADIUS_M) -> None:
    """Write ``metrics.json``, ``table.csv``, ``per_run.csv``, ``table.md``, ``maps.png`` and ``uncertainty.png``.

    Through :func:`spcomapgan.evaluation.tables.write_table_files`; the same inputs give the
    same bytes, whatever the order of the rows of ``per_run`` and ``summary`` (see the module
    docstring for the formats). A figure that is ``None`` is not written. ``caption`` goes
    under the markdown table's heading; ``labels``: the printed method names
    (:func:`spcomapgan.evaluation.tables.label`); ``far_radius_m``: the radius the far scores
    were computed with, printed in the table's text.
    """
    check_columns("per_run", per_run, PER_RUN_COLUMNS)
    check_columns("summary", summary, SUMMARY_COLUMNS)
    figures = {
        "maps.png": None if maps_figure is None else check_image("maps_figure", maps_figure),
        "uncertainty.png": (None if uncertainty_figure is None
                            else check_image("uncertainty_figure", uncertainty_figure)),
    }
    per_run = _sort_runs(per_run, methods_order, extra=["home", "seed"])
    summary = _sort_runs(summary, methods_order)
    write_table_files(out_dir, flat_metrics(summary),
                      {"table.csv": (SUMMARY_COLUMNS, summary), "per_run.csv": (PER_RUN_COLUMNS, per_run)},
                      markdown_table(summary, dataset_name, methods_order, caption, labels,
                                     far_radius_m=far_radius_m), figures)
