"""The semantic-mapping table (paper Table II, SPEC sections 8-10).

Each run -- one method x condition x home x seed -- gives a semantic map of one test
home: predicted labels (class indices for the SpCoMapGAN variants, concept ids for
SpCoMapping / SpCoA) and the predicted place name of every cell. This module scores
the runs, summarises them over homes and seeds and writes the table:

1. :func:`score_run` scores one map over ``E`` (free cells with a ground-truth label,
   :func:`spcomapgan.core.metrics.evaluation_mask`): word accuracy, class accuracy and F1
   (one-vs-rest per place name, macro average), ARI (SPEC section 9).
2. :func:`score_runs` does so for every run record: one row per run
   (:data:`PER_RUN_COLUMNS`).
3. :func:`summarise` gives mean, sample standard deviation and count per
   (method, condition), :func:`flat_metrics` the flat numbers for ``dvc metrics diff``,
   :func:`markdown_table` the table laid out like the paper's Table II,
   :func:`figure_maps` a picture like the paper's Fig. 5, :func:`figure_uncertainty`
   the entropy maps, and :func:`write_reports` writes all of them.

Run records
-----------
A run is a mapping with

- ``method``: a method id (non-empty string without ``/``); the usual ones are
  :data:`METHODS`, printed as :data:`METHOD_LABELS` (others as they are);
- ``condition``: a key of :data:`CONDITIONS` (``"all"`` or ``"half"``);
- ``home`` and ``seed``: integers; ``plan_id`` (optional, default ``""``): a string;
- ``occupancy``: ``(G, G)`` int cell states; ``labels``: ``(G, G)`` int ground-truth
  class indices (``-1``: none);
- ``pred_labels``: ``(G, G)`` int predicted labels (class indices or concept ids;
  ``-1`` on non-free cells), used for the ARI only;
- ``pred_names``: ``(G, G)`` predicted place-name strings (``""`` or ``None``: no name);
- ``true_names``: the place-name word of each class (length ``L``), so a cell's true
  name is ``true_names[labels]``;
- ``entropy`` (optional): ``(G, G)`` float per-cell posterior entropy in nats; ``None``
  or an all-NaN map (methods without a posterior) means none.

Scores
------
- **word accuracy**: fraction of cells of ``E`` whose predicted name equals the true
  name (:func:`spcomapgan.core.metrics.word_accuracy`); a cell without a name is wrong.
- **class accuracy / class F1**: :func:`spcomapgan.core.metrics.class_scores` over the
  place names of the data set's classes (``true_names``, duplicates merged) that occur
  in the truth or in the prediction of the home: a name predicted but absent from the
  home scores F1 0; cells with no name or a name outside ``true_names`` are misses of
  their true name, not a name of their own.
- **ARI**: :func:`spcomapgan.core.metrics.ari` of ``pred_labels`` (independent of the
  numbering; ``-1`` on a cell of ``E`` is one more cluster).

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
    the :func:`figure_maps` and :func:`figure_uncertainty` images (each only when given).

In both CSV files rows are sorted by method (``methods_order`` first, then the others
of :data:`METHODS` in that order, then the rest by name), condition (``all``, ``half``),
home and seed; floats are written with ``%.6f``, ``nan`` for NaN (the writers of
:mod:`spcomapgan.evaluation.inference_models`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from spcomapgan.core import io, metrics, render
from spcomapgan.core.grid import NO_LABEL, OCCUPIED, UNKNOWN
from spcomapgan.evaluation.inference_models import (
    _check_columns,
    _csv_rows,
    _fmt,
    _method_rank,
    _methods,
    _round,
)

__all__ = [
    "CONDITIONS",
    "METHODS",
    "METHOD_LABELS",
    "PAPER",
    "PER_RUN_COLUMNS",
    "STATS",
    "SUMMARY_COLUMNS",
    "figure_maps",
    "figure_uncertainty",
    "flat_metrics",
    "markdown_table",
    "score_run",
    "score_runs",
    "summarise",
    "write_reports",
]

METHODS = ["spcomapgan", "spcomapgan_noise", "spcomapgan_path", "spcomapgan_mrf", "spcomapping", "spcoa"]
"""The usual method ids, in table order."""

METHOD_LABELS = {
    "spcomapgan": "SpCoMapGAN",
    "spcomapgan_noise": "SpCoMapGAN (noise)",
    "spcomapgan_path": "SpCoMapGAN (path-trained)",
    "spcomapgan_mrf": "SpCoMapGAN + MRF",
    "spcomapping": "SpCoMapping",
    "spcoa": "SpCoA",
}
"""Printed names of :data:`METHODS`."""

CONDITIONS = {"all": "all observations", "half": "observations up to T/2"}
"""Observation conditions (SPEC section 5), in table order."""

_GROUP_TITLES = {"all": "all observations", "half": "up to T/2"}

STATS = ["word_acc", "class_acc", "class_f1", "ari"]
"""The scores of a run, in table order."""

_STAT_TITLES = {"word_acc": "word acc.", "class_acc": "class acc.", "class_f1": "class F1", "ari": "ARI"}

PER_RUN_COLUMNS = ["method", "condition", "home", "plan_id", "seed", *STATS]
SUMMARY_COLUMNS = ["method", "condition",
                   *(f"{s}_{x}" for s in STATS for x in ("mean", "std")),
                   "n", "n_homes", "n_seeds"]

PAPER = {
    "condition": "half",
    "methods": {
        "spcomapgan": {"word_acc": 0.444, "ari": 0.405},
        "spcomapping": {"word_acc": 0.284, "ari": 0.117},
        "spcoa": {"word_acc": 0.248, "ari": 0.150},
    },
}
"""The paper's Table II figures quoted in SPEC section 10: the missing-observation
condition (observations up to ``T/2``), word accuracy and ARI only. No other figures
are included."""


# --------------------------------------------------------------------------- checks


def _grid(name: str, a, shape: tuple | None = None, integer: bool = True) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim != 2:
        raise ValueError(f"{name}: expected a (G, G) array, got shape {a.shape}")
    if shape is not None and a.shape != shape:
        raise ValueError(f"{name}: shape {a.shape} does not match occupancy shape {shape}")
    if integer and not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name}: expected an integer array, got dtype {a.dtype}")
    return a


def _name_grid(pred_names, shape: tuple) -> np.ndarray:
    a = np.asarray(pred_names)
    if a.ndim != 2:
        raise ValueError(f"pred_names: expected a (G, G) array of strings, got shape {a.shape}")
    if a.shape != shape:
        raise ValueError(f"pred_names: shape {a.shape} does not match occupancy shape {shape}")
    if a.dtype.kind == "U":
        return a.astype(object)
    if a.dtype.kind != "O":
        raise ValueError(f"pred_names: expected place-name strings, got dtype {a.dtype}")
    out = a.copy()
    for idx, v in np.ndenumerate(a):
        if v is None:
            out[idx] = ""
        elif not isinstance(v, str):
            raise ValueError(f"pred_names: expected strings (or None), got {type(v).__name__} at {idx}")
    return out


def _true_names(true_names) -> list[str]:
    if isinstance(true_names, str) or not isinstance(true_names, (Sequence, np.ndarray)):
        raise ValueError(f"true_names: expected a list of place names, one per class, got {true_names!r}")
    names = list(true_names)
    if not names or any(not isinstance(n, str) or not n for n in names):
        raise ValueError(f"true_names: expected non-empty place-name strings, one per class, got {names!r}")
    return names


def _checked(occupancy, labels, pred_labels, pred_names, true_names):
    occ = _grid("occupancy", occupancy)
    lab = _grid("labels", labels, occ.shape)
    pl = _grid("pred_labels", pred_labels, occ.shape)
    pn = _name_grid(pred_names, occ.shape)
    names = _true_names(true_names)
    if lab.size and int(lab.max()) >= len(names):
        raise ValueError(f"true_names: {len(names)} names, but class index {int(lab.max())} occurs in labels")
    return occ, lab, pl, pn, names


def _word_scores(occ, lab, pn, names) -> tuple[np.ndarray, np.ndarray]:
    """Predicted and true place names of the cells of ``E``."""
    m = metrics.evaluation_mask(occ, lab)
    return pn[m], metrics.names_of(lab[m], names)


# --------------------------------------------------------------------------- scores


def score_run(occupancy, labels, pred_labels, pred_names, true_names) -> dict[str, float]:
    """SPEC section 9 scores of one semantic map over ``E`` (free cells with a ground-truth label).

    ``word_acc``: fraction of cells whose predicted name equals the true name
    ``true_names[labels]``; ``class_acc`` / ``class_f1``: one-vs-rest accuracy and F1 per
    place name of ``true_names`` that occurs in the truth or the prediction, macro average
    (:func:`spcomapgan.core.metrics.class_scores`); ``ari``: adjusted Rand index of
    ``pred_labels`` (:func:`spcomapgan.core.metrics.ari`). All NaN for an empty ``E``.
    ``ValueError`` for mismatched shapes, non-integer label grids, non-string names or a
    class index without a name.
    """
    occ, lab, pl, pn, names = _checked(occupancy, labels, pred_labels, pred_names, true_names)
    p, t = _word_scores(occ, lab, pn, names)
    cs = metrics.class_scores(p, t, names=names)
    return {
        "word_acc": metrics.word_accuracy(p, t),
        "class_acc": cs["accuracy"],
        "class_f1": cs["f1"],
        "ari": metrics.ari(pl, lab, occ),
    }


def _check_int(name: str, v) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {v!r}")
    return int(v)


def _check_record(rec, i: int) -> dict[str, Any]:
    """The validated fields of run record ``i`` (grids checked, ``entropy`` None or float)."""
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
        home = _check_int("home", rec["home"])
        seed = _check_int("seed", rec["seed"])
        occ, lab, pl, pn, names = _checked(rec["occupancy"], rec["labels"], rec["pred_labels"],
                                           rec["pred_names"], rec["true_names"])
        ent = rec.get("entropy")
        if ent is not None:
            ent = _grid("entropy", ent, occ.shape, integer=False).astype(np.float64)
            if np.isnan(ent).all():
                ent = None  # the infer stage's "no posterior"
    except ValueError as e:
        raise ValueError(f"{where} ({method}, {cond}): {e}") from None
    return {"method": method, "condition": cond, "home": home, "plan_id": plan_id, "seed": seed,
            "occupancy": occ, "labels": lab, "pred_labels": pl, "pred_names": pn, "true_names": names,
            "entropy": ent}


def score_runs(records: Iterable[Mapping]) -> pd.DataFrame:
    """Scores of every run record (see the module docstring), one row per run.

    Returns :data:`PER_RUN_COLUMNS` in input order. ``ValueError`` for an invalid record
    (naming it) or two records of the same (method, condition, home, seed).
    """
    rows = []
    seen: set = set()
    for i, rec in enumerate(records):
        r = _check_record(rec, i)
        key = (r["method"], r["condition"], r["home"], r["seed"])
        if key in seen:
            raise ValueError(f"records[{i}]: duplicate run (method, condition, home, seed) = {key}")
        seen.add(key)
        s = score_run(r["occupancy"], r["labels"], r["pred_labels"], r["pred_names"], r["true_names"])
        rows.append({k: r[k] for k in PER_RUN_COLUMNS[:5]} | s)
    df = pd.DataFrame(rows, columns=PER_RUN_COLUMNS)
    return df.astype({"method": object, "condition": object, "home": np.int64, "plan_id": object,
                      "seed": np.int64, **{s: float for s in STATS}})


# --------------------------------------------------------------------------- summary


def _rank(methods_order: Sequence[str] | None):
    listed = list(dict.fromkeys(methods_order or []))
    return _method_rank(listed + [m for m in METHODS if m not in listed])


def _cond_rank(c: str) -> int:
    return list(CONDITIONS).index(c) if c in CONDITIONS else len(CONDITIONS)


def _sorted(df: pd.DataFrame, methods_order: Sequence[str] | None, extra: Sequence[str] = ()) -> pd.DataFrame:
    rank = _rank(methods_order)
    mrank = {m: i for i, m in enumerate(sorted(df["method"].unique(), key=rank))}
    keyed = df.assign(_m=df["method"].map(mrank), _c=df["condition"].map(_cond_rank))
    keyed = keyed.sort_values(["_m", "_c", *extra], kind="mergesort")
    return keyed.drop(columns=["_m", "_c"]).reset_index(drop=True)


def summarise(per_run: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread over homes x seeds per (method, condition).

    :func:`spcomapgan.core.metrics.summarise` per group and score (NaN runs ignored; ``std``
    is the sample standard deviation, 0 for one run). Returns :data:`SUMMARY_COLUMNS`:
    ``<stat>_mean``, ``<stat>_std`` for each of :data:`STATS`, ``n`` (runs with a score),
    ``n_homes`` and ``n_seeds`` (distinct homes and seeds among them); rows sorted by
    method (:data:`METHODS` first, in that order) and condition.
    """
    _check_columns("per_run", per_run, PER_RUN_COLUMNS)
    unknown = sorted(set(per_run["condition"]) - set(CONDITIONS))
    if unknown:
        raise ValueError(f"per_run: unknown conditions {unknown}; expected {list(CONDITIONS)}")
    rows = []
    for (method, cond), g in per_run.groupby(["method", "condition"], sort=True):
        row: dict[str, Any] = {"method": method, "condition": cond}
        for s in STATS:
            v = metrics.summarise(g[s])
            row[f"{s}_mean"], row[f"{s}_std"] = v["mean"], v["std"]
        scored = g[g["word_acc"].astype(float).notna()]
        row["n"] = len(scored)
        row["n_homes"] = scored["home"].nunique()
        row["n_seeds"] = scored["seed"].nunique()
        rows.append(row)
    df = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    df = df.astype({"method": object, "condition": object, "n": np.int64, "n_homes": np.int64,
                    "n_seeds": np.int64, **{c: float for c in SUMMARY_COLUMNS[2:-3]}})
    return _sorted(df, None)


def flat_metrics(summary: pd.DataFrame) -> dict[str, float | None]:
    """Flat numbers for ``dvc metrics diff``, rounded to 4 decimals (``None`` for NaN).

    Keys ``<method>/<condition>/<stat>``, ``stat`` one of ``word_acc``, ``class_acc``,
    ``class_f1``, ``ari`` (means over runs) and the same with ``_std``; e.g.
    ``"spcomapgan/half/word_acc"``. Sorted by key.
    """
    _check_columns("summary", summary, SUMMARY_COLUMNS)
    out: dict[str, float | None] = {}
    for row in summary.itertuples(index=False):
        for s in STATS:
            out[f"{row.method}/{row.condition}/{s}"] = _round(getattr(row, f"{s}_mean"))
            out[f"{row.method}/{row.condition}/{s}_std"] = _round(getattr(row, f"{s}_std"))
    return dict(sorted(out.items()))


# --------------------------------------------------------------------------- markdown


def _label(method: str) -> str:
    return METHOD_LABELS.get(method, method)


def _range(values) -> str:
    vs = sorted({int(v) for v in values})
    return "–" if not vs else (str(vs[0]) if len(vs) == 1 else f"{vs[0]}–{vs[-1]}")


def _table_methods(summary: pd.DataFrame, methods_order: Sequence[str] | None) -> list[str]:
    if methods_order is None:
        present = set(summary["method"])
        methods_order = [m for m in METHODS if m in present]
    return _methods(summary, methods_order)


def markdown_table(summary: pd.DataFrame, dataset_name: str, methods_order: Sequence[str] | None = None,
                   caption: str | None = None) -> str:
    """The semantic-mapping table as GitHub markdown, laid out like the paper's Table II.

    Methods as rows; two column groups, ``all observations`` and ``up to T/2``
    (:data:`CONDITIONS`; a group without results gets ``–`` cells), each with word acc.,
    class acc., class F1 and ARI as ``mean±std`` over runs (mean to 3 decimals, std to
    2); the best mean of each column in bold. Methods in ``methods_order`` come first (a
    listed method with no results gets ``–`` cells), the others follow (those of
    :data:`METHODS` in that order, then by name). ``methods_order=None``: the methods of
    ``summary``.

    A closing block quotes the paper's figures (:data:`PAPER`: word acc. and ARI,
    observations up to ``T/2``) beside ours, with a note that the paper's homes and
    observations differ.
    """
    _check_columns("summary", summary, SUMMARY_COLUMNS)
    methods = _table_methods(summary, methods_order)
    look = {(r.method, r.condition): r for r in summary.itertuples(index=False)}
    cols = [(c, s) for c in CONDITIONS for s in STATS]

    lines = [f"## Semantic mapping: {dataset_name}", ""]
    if caption:
        lines += [str(caption), ""]
    lines += [
        "Word accuracy, class accuracy and class F1 (one-vs-rest per place name, macro average) "
        "and ARI over the free labelled cells of each test home (SPEC §9); mean±std over "
        f"{_range(summary['n'])} runs ({_range(summary['n_homes'])} homes × "
        f"{_range(summary['n_seeds'])} seeds); best mean per column in bold. "
        "*all observations*: the whole tour; *up to T/2*: only the observations with "
        "t ≤ T/2 (missing observation, SPEC §5).",
        "",
        "| method | " + " | ".join(f"{_GROUP_TITLES[c]}: {_STAT_TITLES[s]}" for c, s in cols) + " |",
        "|---|" + "---|" * len(cols),
    ]
    best = {}
    for c, s in cols:
        vals = [float(getattr(look[(m, c)], f"{s}_mean")) for m in methods if (m, c) in look]
        vals = [round(v, 3) for v in vals if not math.isnan(v)]
        best[(c, s)] = max(vals) if vals else None
    for m in methods:
        cells = []
        for c, s in cols:
            r = look.get((m, c))
            if r is None:
                cells.append("–")
                continue
            mean = float(getattr(r, f"{s}_mean"))
            text = _fmt(mean, getattr(r, f"{s}_std"))
            if not math.isnan(mean) and best[(c, s)] is not None and round(mean, 3) == best[(c, s)]:
                head, _, tail = text.partition("±")
                text = f"**{head}**" + (f"±{tail}" if tail else "")
            cells.append(text)
        lines.append(f"| {_label(m)} | " + " | ".join(cells) + " |")
    lines.append("")
    lines += _paper_block(look)
    return "\n".join(lines).rstrip() + "\n"


def _paper_block(look: dict) -> list[str]:
    c = PAPER["condition"]
    lines = [
        "### The paper's figures (Table II)",
        "",
        f"Missing observation ({CONDITIONS[c]}): paper vs ours (word acc. / ARI, our means over runs).",
        "",
        "| method | paper word acc. | paper ARI | ours word acc. | ours ARI |",
        "|---|---|---|---|---|",
    ]
    for m, v in PAPER["methods"].items():
        r = look.get((m, c))
        ours = ["–", "–"] if r is None else [_fmt(r.word_acc_mean, None), _fmt(r.ari_mean, None)]
        lines.append(f"| {_label(m)} | {v['word_acc']:.3f} | {v['ari']:.3f} | " + " | ".join(ours) + " |")
    lines += [
        "",
        "The paper's test homes and observations differ from ours (its own simulated homes, "
        "observation data and trained models), so these figures are for orientation, not a "
        "reproduction check. SPEC quotes no class accuracy / F1 and no all-observation figures.",
        "",
    ]
    return lines


# --------------------------------------------------------------------------- figures


def _check_cell_px(cell_px) -> int:
    if isinstance(cell_px, bool) or not isinstance(cell_px, (int, np.integer)) or cell_px < 1:
        raise ValueError(f"cell_px: expected a positive integer, got {cell_px!r}")
    return int(cell_px)


def _panels(rows, methods_order: Sequence[str] | None, need_entropy: bool = False):
    """Validated records grouped as ``{(home, condition): {method: record}}`` (sorted) and the methods.

    Several seeds of one (home, condition, method): the lowest seed is shown.
    """
    if isinstance(rows, Mapping) or not isinstance(rows, Iterable):
        raise ValueError("rows: expected a list of run records")
    recs = [_check_record(r, i) for i, r in enumerate(rows)]
    if need_entropy:
        recs = [r for r in recs if r["entropy"] is not None]
        if not recs:
            raise ValueError("rows: no run gives an entropy map")
    if not recs:
        raise ValueError("rows: expected at least one run record")
    shapes = {r["occupancy"].shape for r in recs}
    if len(shapes) != 1:
        raise ValueError(f"rows: all maps of one figure must have the same shape, got {sorted(shapes)}")
    panels: dict[tuple, dict[str, dict]] = {}
    for r in sorted(recs, key=lambda r: r["seed"]):
        panels.setdefault((r["home"], r["condition"]), {}).setdefault(r["method"], r)
    panels = dict(sorted(panels.items(), key=lambda kv: (kv[0][0], _cond_rank(kv[0][1]))))
    methods = sorted({r["method"] for r in recs}, key=_rank(methods_order))
    return panels, methods


def _blank(occ: np.ndarray, cell_px: int, text: str) -> np.ndarray:
    empty = np.full(occ.shape, NO_LABEL, np.int16)
    return render.caption(render.colour_map(occ, empty, 1, cell_px), text)


def figure_maps(rows: Sequence[Mapping], class_names: Sequence[str], true_names: Sequence[str],
                cell_px: int = 4, methods_order: Sequence[str] | None = None) -> np.ndarray:
    """Semantic maps like the paper's Fig. 5, as a BGR uint8 image.

    One row per (home, condition) of the run records ``rows`` (sorted by home, then
    ``all`` before ``half``): the ground truth coloured by class (captioned
    ``h<home> <condition> GT``), then each method's map coloured by the class of its
    predicted place name (``pred_names`` -> the first class of ``true_names`` with that
    name; ``""`` or an unknown name: white), captioned with the word accuracy and the
    method's label. Methods in ``methods_order`` / :data:`METHODS` order, one column each
    (a missing run: an empty map captioned ``n/a``); of several seeds the lowest is shown.
    A legend of ``class_names`` closes the sheet (pad 4).
    """
    cell_px = _check_cell_px(cell_px)
    names = _true_names(true_names)
    if isinstance(class_names, str) or len(list(class_names)) != len(names):
        raise ValueError(f"class_names: expected {len(names)} class names (one per true name), got {class_names!r}")
    class_names = [str(c) for c in class_names]
    panels, methods = _panels(rows, methods_order)
    L = len(names)
    to_class: dict[str, int] = {}
    for k, n in enumerate(names):
        to_class.setdefault(n, k)
    tiles = []
    for (home, cond), runs in panels.items():
        first = next(iter(runs.values()))
        occ, lab = first["occupancy"], first["labels"]
        if lab.size and int(lab.max()) >= L:
            raise ValueError(f"true_names: {L} names, but class index {int(lab.max())} occurs in labels")
        tiles.append(render.caption(render.colour_map(occ, lab, L, cell_px), f"h{home} {cond} GT"))
        for m in methods:
            r = runs.get(m)
            if r is None:
                tiles.append(_blank(occ, cell_px, f"n/a {_label(m)}"))
                continue
            pn = r["pred_names"]
            pred = np.array([to_class.get(x, NO_LABEL) for x in pn.ravel()], np.int16).reshape(pn.shape)
            p, t = _word_scores(r["occupancy"], r["labels"], pn, names)
            acc = metrics.word_accuracy(p, t)
            acc_text = "-" if math.isnan(acc) else f"{acc:.2f}"  # first: long names get cut
            tiles.append(render.caption(render.colour_map(r["occupancy"], pred, L, cell_px),
                                        f"{acc_text} {_label(m)}"))
    sheet = render.contact_sheet(tiles, columns=1 + len(methods))
    return render.with_legend(sheet, class_names)


_COLORMAP = cv2.COLORMAP_VIRIDIS


def _heat(occ: np.ndarray, entropy: np.ndarray, vmax: float, cell_px: int) -> np.ndarray:
    v = np.nan_to_num(entropy, nan=0.0, posinf=vmax, neginf=0.0)
    v = np.clip(v / vmax, 0.0, 1.0)
    img = cv2.applyColorMap(np.round(v * 255.0).astype(np.uint8), _COLORMAP)
    img[occ == UNKNOWN] = render.UNKNOWN_BGR
    img[occ == OCCUPIED] = render.WALL_BGR
    return cv2.resize(img, None, fx=cell_px, fy=cell_px, interpolation=cv2.INTER_NEAREST)



def _colour_bar(width: int, L: int, vmax: float, height: int = 34) -> np.ndarray:
    img = np.full((height, width, 3), 255, np.uint8)
    x0, x1 = 6, max(7, width - 6)
    ramp = np.round(np.linspace(0.0, 255.0, x1 - x0)).astype(np.uint8)[None, :]
    img[4:16, x0:x1] = cv2.applyColorMap(np.repeat(ramp, 12, axis=0), _COLORMAP)
    font, scale, black = cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0)
    right = f"{vmax:.2f} = log {L}"
    (rw, _), _ = cv2.getTextSize(right, font, scale, 1)
    cv2.putText(img, "0", (x0, height - 6), font, scale, black, 1, cv2.LINE_AA)
    cv2.putText(img, right, (max(x0, x1 - rw), height - 6), font, scale, black, 1, cv2.LINE_AA)
    mid = "entropy [nats]"
    (mw, _), _ = cv2.getTextSize(mid, font, scale, 1)
    if width >= rw + mw + 40:
        cv2.putText(img, mid, ((width - mw) // 2, height - 6), font, scale, black, 1, cv2.LINE_AA)
    return img


def figure_uncertainty(rows: Sequence[Mapping], cell_px: int = 4,
                       methods_order: Sequence[str] | None = None) -> np.ndarray:
    """Entropy maps of the runs that give one, as a BGR uint8 image.

    One row per (home, condition) (sorted like :func:`figure_maps`), one column per
    method with an ``entropy`` map (a missing run: an empty map captioned ``n/a``): the
    per-cell posterior entropy as a heat map (``cv2.COLORMAP_VIRIDIS``, fixed scale
    ``0 .. log L`` nats with ``L = len(true_names)``; values outside are clipped, NaN
    shown as 0),
    walls dark, outside grey; captioned with the method's label (the first of a row
    with ``h<home> <condition>`` before it). A colour bar
    with its scale closes the sheet (pad 4). ``ValueError`` when no run gives an
    entropy map or the runs disagree on ``L``.
    """
    cell_px = _check_cell_px(cell_px)
    panels, methods = _panels(rows, methods_order, need_entropy=True)
    Ls = {len(r["true_names"]) for runs in panels.values() for r in runs.values()}
    if len(Ls) != 1:
        raise ValueError(f"rows: runs disagree on the number of classes L = len(true_names): {sorted(Ls)}")
    L = Ls.pop()
    vmax = math.log(L) if L > 1 else 1.0
    tiles = []
    for (home, cond), runs in panels.items():
        occ = next(iter(runs.values()))["occupancy"]
        for j, m in enumerate(methods):
            r = runs.get(m)
            text = f"h{home} {cond} {_label(m)}" if j == 0 else _label(m)
            if r is None:
                tiles.append(_blank(occ, cell_px, f"n/a {text}"))
            else:
                tiles.append(render.caption(_heat(r["occupancy"], r["entropy"], vmax, cell_px), text))
    sheet = render.contact_sheet(tiles, columns=len(methods))
    return np.vstack([sheet, _colour_bar(sheet.shape[1], L, vmax)])


# --------------------------------------------------------------------------- files


def _check_image(name: str, image) -> np.ndarray:
    img = np.asarray(image)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"{name}: expected an (H, W, 3) uint8 BGR image, got {img.dtype} {img.shape}")
    return img


def write_reports(out_dir, per_run: pd.DataFrame, summary: pd.DataFrame, maps_figure: np.ndarray | None,
                  uncertainty_figure: np.ndarray | None, dataset_name: str,
                  methods_order: Sequence[str] | None = None, caption: str | None = None) -> None:
    """Write ``metrics.json``, ``table.csv``, ``per_run.csv``, ``table.md``, ``maps.png`` and ``uncertainty.png``.

    All through the atomic writers of :mod:`spcomapgan.core.io`; the same inputs give the same
    bytes (see the module docstring for the formats). A figure that is ``None`` is not
    written. ``caption`` goes under the markdown table's heading.
    """
    _check_columns("per_run", per_run, PER_RUN_COLUMNS)
    _check_columns("summary", summary, SUMMARY_COLUMNS)
    maps = None if maps_figure is None else _check_image("maps_figure", maps_figure)
    unc = None if uncertainty_figure is None else _check_image("uncertainty_figure", uncertainty_figure)
    out = Path(out_dir)
    per_run = _sorted(per_run, methods_order, extra=["home", "seed"])
    summary = _sorted(summary, methods_order)
    io.write_json(out / "metrics.json", flat_metrics(summary))
    io.write_csv(out / "table.csv", SUMMARY_COLUMNS, _csv_rows(summary, SUMMARY_COLUMNS))
    io.write_csv(out / "per_run.csv", PER_RUN_COLUMNS, _csv_rows(per_run, PER_RUN_COLUMNS))
    io.write_text(out / "table.md", markdown_table(summary, dataset_name, methods_order, caption))
    if maps is not None:
        io.write_png(out / "maps.png", maps)
    if unc is not None:
        io.write_png(out / "uncertainty.png", unc)
