"""Choosing the baselines' hyperparameters on the validation homes (docs/method.md#tuning-the-baselines).

The ``tune`` stage (:mod:`spcomapgan.pipeline.tune`) fits every point of a grid of
hyperparameters on the greedy tour's runs of the *validation* homes and keeps, per tuned
method, the point with the best criterion. This module holds everything of that search but
the fitting:

1. :func:`check_tune_config` validates the ``tune`` section (the tuned methods, their base
   ``infer`` sections and grids, the criterion, the figure);
2. :func:`grid_points` expands a grid into its points, :func:`tuned_section` builds the
   ``infer`` section of one point;
3. :func:`run_criterion` gives one fitted run's criterion value, :func:`summarise_grid` the
   scores of every point (mean, sample std over runs, the criterion), :func:`choose_best` the
   chosen point of every method;
4. :func:`markdown_table`, :func:`flat_metrics`, :func:`figure_sensitivity` and
   :func:`write_outputs` write the results.

The criterion
-------------
A fitted run is one grid point on one val run (home x seed) and one part (``all``, ``half``)
of the greedy tour, scored by :func:`spcomapgan.evaluation.semantic_mapping.score_run`. Its
criterion value is the mean of the ``tune.criterion`` stats (default ``word_acc`` and
``ari``), a NaN stat counting as 0 (and counted in ``n_nan``); a point's criterion is the
mean over its fitted runs. The chosen point of a method has the largest criterion; ties (equal
values) go to the first point of :func:`grid_points`' order.

Files written by :func:`write_outputs` (all atomic, byte-deterministic)
-----------------------------------------------------------------------
``<tuned_dir>/best.json``
    ``{tuned method: infer section}``: each method's base section with its chosen point, plain
    JSON types, keys sorted (the ``infer`` stage uses it for the sections with ``tuned: true``).
``<reports_dir>/grid.csv``
    :func:`grid_columns`: one row per (method, point) in grid order: the point's values
    (empty for a param of another method's grid), ``<stat>_mean`` / ``<stat>_std`` of every
    stat of :data:`~spcomapgan.evaluation.semantic_mapping.STATS`, ``criterion``, ``n``
    (fitted runs), ``n_nan`` (NaN criterion stats counted as 0), ``best``.
``<reports_dir>/per_run.csv``
    :data:`FIT_COLUMNS`: one row per fitted run.
``<reports_dir>/table.md``
    :func:`markdown_table`; ``<reports_dir>/metrics.json``: :func:`flat_metrics`;
    ``<reports_dir>/sensitivity.png``: :func:`figure_sensitivity` (when configured).
"""

from __future__ import annotations

import copy
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from spcomapgan.core import io, metrics
from spcomapgan.core.checks import float_param
from spcomapgan.core.render import class_colours
from spcomapgan.evaluation.semantic_mapping import FAR_RADIUS_M, STATS
from spcomapgan.evaluation.tune_params import DEFAULT_CRITERION
from spcomapgan.evaluation.tables import (
    check_columns,
    check_image,
    count_range,
    format_mean_std,
    label,
    round_metric,
    table_lines,
    write_table_files,
)
from spcomapgan.observe.tour import DEFAULT_TOUR

__all__ = [
    "DEFAULT_CRITERION",
    "FIT_COLUMNS",
    "check_tune_config",
    "choose_best",
    "figure_sensitivity",
    "flat_metrics",
    "grid_columns",
    "grid_points",
    "markdown_table",
    "plain",
    "run_criterion",
    "summarise_grid",
    "tuned_section",
    "write_outputs",
]

FIT_COLUMNS = ["method", "point", "condition", "home", "plan_id", "seed", *STATS, "criterion", "n_nan"]
"""Columns of the fitted-run table (one row per method x grid point x val run x part)."""

_SECTION_KEYS = {"base", "grid"}
_FIXED_KEYS = {"sampler", "tuned"}  # the sampler class and the tuned flag are not hyperparameters


# --------------------------------------------------------------------------- configuration


def plain(value: Any) -> Any:
    """``value`` as a plain JSON scalar (numpy scalars unwrapped): bool, int, float or str."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (bool, int, float, str)):
        return value
    raise ValueError(f"expected a number, a string or a bool, got {value!r} ({type(value).__name__})")


def _check_grid(name: str, grid, base_name: str, base: Mapping[str, Any]) -> dict[str, list]:
    where = f"tune.methods.{name}.grid"
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(f"{where}: expected a non-empty mapping {{param: [values]}}, got {grid!r}")
    out: dict[str, list] = {}
    for key, values in grid.items():
        if not isinstance(key, str) or key in _FIXED_KEYS:
            raise ValueError(f"{where}.{key}: not a hyperparameter that can be tuned")
        if key not in base:
            raise ValueError(f"{where}.{key}: infer.{base_name} has no key '{key}' "
                             f"(its keys: {', '.join(sorted(base))})")
        if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Sequence):
            raise ValueError(f"{where}.{key}: expected a list of values, got {values!r}")
        if not values:
            raise ValueError(f"{where}.{key}: the list of values is empty")
        try:
            vals = [plain(v) for v in values]
        except ValueError as e:
            raise ValueError(f"{where}.{key}: {e}") from None
        if len({json.dumps(v) for v in vals}) != len(vals):
            raise ValueError(f"{where}.{key}: values repeat in {vals}")
        out[key] = vals
    return out


def check_tune_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The validated ``tune`` section.

    ``cfg`` holds ``methods`` (``{tuned method: {base: <infer method>, grid: {param: [values]}}}``),
    ``infer`` (a copy of the ``infer`` section; the base sections are read there), optionally
    ``criterion`` (stats of :data:`~spcomapgan.evaluation.semantic_mapping.STATS`, default
    :data:`DEFAULT_CRITERION`), ``tour`` (default ``greedy``), ``far_radius_m`` (the far-cell
    radius of ``word_acc_far`` / ``ari_far``, default
    :data:`~spcomapgan.evaluation.semantic_mapping.FAR_RADIUS_M`) and ``sensitivity``
    (``{method, x, lines}``: the tuned method, the grid param on the x axis and the one with a
    line per value; ``null`` for no figure). Returns ``{"methods": {name: {"base", "grid"}},
    "criterion": [...], "tour": str, "far_radius_m": float, "sensitivity": dict | None}``;
    ``ValueError`` naming the setting (unknown base method, a base that is itself tuned, an empty grid, values not in a
    list, a grid key the base section lacks, an unknown criterion stat).
    """
    if not isinstance(cfg, Mapping):
        raise ValueError(f"tune: expected a mapping, got {type(cfg).__name__}")
    infer = cfg.get("infer")
    if not isinstance(infer, Mapping):
        raise ValueError("tune.infer: expected a copy of the infer section (`infer: ${infer}`)")
    sections = sorted(k for k, v in infer.items() if isinstance(v, Mapping) and "sampler" in v)
    methods = cfg.get("methods")
    if not isinstance(methods, Mapping) or not methods:
        raise ValueError(f"tune.methods: expected a non-empty mapping of tuned methods, got {methods!r}")
    out: dict[str, dict] = {}
    for name, spec in methods.items():
        if not isinstance(name, str) or not name or "/" in name:
            raise ValueError(f"tune.methods: a tuned method's name must be a non-empty string without '/', "
                             f"got {name!r}")
        if not isinstance(spec, Mapping):
            raise ValueError(f"tune.methods.{name}: expected {{base: <method>, grid: {{...}}}}, got {spec!r}")
        extra = sorted(set(spec) - _SECTION_KEYS)
        if extra:
            raise ValueError(f"tune.methods.{name}: unknown keys {extra} (expected {sorted(_SECTION_KEYS)})")
        base_name = spec.get("base")
        if base_name not in sections:
            raise ValueError(f"tune.methods.{name}.base: unknown method {base_name!r}; expected one of the "
                             f"infer sections {sections}")
        base = infer[base_name]
        if base.get("tuned"):
            raise ValueError(f"tune.methods.{name}.base: infer.{base_name} is itself tuned (tuned: true); "
                             "name the section whose values are fixed")
        out[name] = {"base": base_name, "grid": _check_grid(name, spec.get("grid"), base_name, base)}
    criterion = cfg.get("criterion", DEFAULT_CRITERION)
    if isinstance(criterion, str) or not isinstance(criterion, Sequence) or not criterion:
        raise ValueError(f"tune.criterion: expected a non-empty list of stats of {STATS}, got {criterion!r}")
    unknown = [s for s in criterion if s not in STATS]
    if unknown or len(set(criterion)) != len(criterion):
        raise ValueError(f"tune.criterion: unknown or repeated stats {unknown or list(criterion)}; "
                         f"expected distinct stats of {STATS}")
    tour = cfg.get("tour", DEFAULT_TOUR)
    if not isinstance(tour, str) or not tour:
        raise ValueError(f"tune.tour: expected a tour name, got {tour!r}")
    try:
        radius = float_param("far_radius_m", cfg.get("far_radius_m", FAR_RADIUS_M), strict=False)
    except ValueError as e:
        raise ValueError(f"tune.{e}") from None
    return {"methods": out, "criterion": list(criterion), "tour": tour, "far_radius_m": radius,
            "sensitivity": _check_sensitivity(cfg.get("sensitivity"), out)}


def _check_sensitivity(spec, methods: Mapping[str, dict]) -> dict[str, str] | None:
    if spec is None:
        return None
    if not isinstance(spec, Mapping) or set(spec) != {"method", "x", "lines"}:
        raise ValueError(f"tune.sensitivity: expected {{method, x, lines}} or null, got {spec!r}")
    method = spec["method"]
    if method not in methods:
        raise ValueError(f"tune.sensitivity.method: {method!r} is not a tuned method ({sorted(methods)})")
    grid = methods[method]["grid"]
    for key in ("x", "lines"):
        if spec[key] not in grid:
            raise ValueError(f"tune.sensitivity.{key}: {spec[key]!r} is not a param of "
                             f"tune.methods.{method}.grid ({list(grid)})")
    if spec["x"] == spec["lines"]:
        raise ValueError("tune.sensitivity: x and lines must be different params")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in grid[spec["x"]]):
        raise ValueError(f"tune.sensitivity.x: the values of {spec['x']} must be numbers")
    return dict(spec)


def grid_points(grid: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """Every point of ``grid`` (``{param: [values]}``) as ``{param: value}``, in a fixed order.

    Params in the mapping's order, values in list order, the last param varying fastest
    (``itertools.product``): ``{a: [1, 2], b: [x, y]}`` gives ``a1 bx, a1 by, a2 bx, a2 by``.
    An empty grid has the one empty point.
    """
    keys = list(grid)
    return [dict(zip(keys, values)) for values in itertools.product(*(list(grid[k]) for k in keys))]


def tuned_section(infer: Mapping[str, Any], name: str, base: str, point: Mapping[str, Any]) -> dict[str, Any]:
    """The ``infer`` section of tuned method ``name`` at ``point``: ``infer[base]`` (a deep copy)
    with the point's values replacing its keys; ``ValueError`` naming
    ``tune.methods.<name>.grid.<key>`` for a key the base section does not have."""
    section = copy.deepcopy(dict(infer[base]))
    for key, value in point.items():
        if key not in section or key in _FIXED_KEYS:
            raise ValueError(f"tune.methods.{name}.grid.{key}: infer.{base} has no hyperparameter '{key}'")
        section[key] = plain(value)
    return section


# --------------------------------------------------------------------------- scores


def run_criterion(scores: Mapping[str, float], criterion: Sequence[str]) -> tuple[float, int]:
    """One fitted run's criterion value: the mean of its ``criterion`` stats (``scores``:
    :func:`~spcomapgan.evaluation.semantic_mapping.score_run`'s dict), a NaN stat counting as 0;
    returns ``(value, number of NaN stats)``."""
    vals = [float(scores[s]) for s in criterion]
    n_nan = sum(math.isnan(v) for v in vals)
    return float(np.mean([0.0 if math.isnan(v) else v for v in vals])), n_nan


def grid_columns(methods: Mapping[str, dict]) -> list[str]:
    """``grid.csv``'s columns: ``method``, ``point``, every grid param (first appearance order),
    ``<stat>_mean`` / ``<stat>_std`` per stat, ``criterion``, ``n``, ``n_nan``, ``best``."""
    params = list(dict.fromkeys(k for spec in methods.values() for k in spec["grid"]))
    return ["method", "point", *params, *(f"{s}_{x}" for s in STATS for x in ("mean", "std")),
            "criterion", "n", "n_nan", "best"]


def summarise_grid(per_fit: pd.DataFrame, methods: Mapping[str, dict]) -> pd.DataFrame:
    """Scores of every grid point (without the ``best`` column; :func:`choose_best` adds it).

    ``per_fit``: :data:`FIT_COLUMNS`, one row per fitted run (``point``: the index into
    :func:`grid_points` of the method's grid). ``methods``: :func:`check_tune_config`'s. One row
    per (method, point), methods in ``methods`` order, points in grid order; each grid param's
    value (``None`` for another method's param), each stat's mean and sample std over the
    point's runs (:func:`spcomapgan.core.metrics.summarise`, NaN ignored), ``criterion`` (the
    mean of the runs' ``criterion``; NaN for a point without runs), ``n`` and ``n_nan``.
    """
    check_columns("per_fit", per_fit, FIT_COLUMNS)
    columns = grid_columns(methods)[:-1]
    params = columns[2:columns.index(f"{STATS[0]}_mean")]
    groups = {k: g for k, g in per_fit.groupby(["method", "point"], sort=False)}
    rows = []
    for name, spec in methods.items():
        for i, point in enumerate(grid_points(spec["grid"])):
            g = groups.get((name, i), per_fit.iloc[:0])
            row: dict[str, Any] = {"method": name, "point": i, **{p: point.get(p) for p in params}}
            for s in STATS:
                v = metrics.summarise(g[s])
                row[f"{s}_mean"], row[f"{s}_std"] = v["mean"], v["std"]
            row["criterion"] = float(g["criterion"].mean()) if len(g) else math.nan
            row["n"], row["n_nan"] = len(g), int(g["n_nan"].sum())
            rows.append(row)
    df = pd.DataFrame(rows, columns=columns)
    for p in params:  # as given: an int param of one method stays an int beside another's None
        df[p] = pd.Series([r[p] for r in rows], index=df.index, dtype=object)
    return df


def choose_best(grid: pd.DataFrame, methods: Mapping[str, dict]) -> tuple[pd.DataFrame, dict[str, dict]]:
    """The chosen point of every tuned method.

    ``grid``: :func:`summarise_grid`'s table. The chosen point has the largest ``criterion``;
    ties go to the first point in grid order. Returns ``grid`` with a bool ``best`` column and
    ``{method: {param: value}}`` (plain JSON types, params sorted). ``ValueError`` for a method
    without a scored point.
    """
    check_columns("grid", grid, ["method", "point", "criterion"])
    grid = grid.assign(best=False)
    best: dict[str, dict] = {}
    for name, spec in methods.items():
        rows = grid[grid["method"] == name].sort_values("point", kind="mergesort")
        crit = rows["criterion"].to_numpy(dtype=float)
        if not len(rows) or np.isnan(crit).all():
            raise ValueError(f"tune.methods.{name}: no grid point was scored (no val runs?)")
        top = np.nanmax(crit)
        first = rows.index[int(np.flatnonzero(crit == top)[0])]
        grid.loc[first, "best"] = True
        point = grid_points(spec["grid"])[int(grid.loc[first, "point"])]
        best[name] = {k: plain(point[k]) for k in sorted(point)}
    return grid, best


# --------------------------------------------------------------------------- tables


def _param_text(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    value = plain(value)
    return json.dumps(value) if not isinstance(value, str) else value


def _grid_csv(grid: pd.DataFrame, methods: Mapping[str, dict]) -> pd.DataFrame:
    """``grid`` with the param columns as text (``2.1``, not ``2.100000``; empty when absent)."""
    columns = grid_columns(methods)
    params = columns[2:columns.index(f"{STATS[0]}_mean")]
    return grid.assign(**{p: grid[p].map(_param_text) for p in params})[columns]


def _defaults(infer: Mapping[str, Any], spec: Mapping[str, Any]) -> dict[str, Any]:
    base = infer.get(spec["base"], {})
    return {k: base.get(k) for k in spec["grid"]}


def markdown_table(grid: pd.DataFrame, cfg: Mapping[str, Any], labels: Mapping[str, str] | None = None) -> str:
    """The grid as GitHub markdown: the selection rule, then one table per tuned method.

    ``grid``: :func:`choose_best`'s table; ``cfg``: :func:`check_tune_config`'s, plus ``infer``
    (to mark the base section's own values). Rows in grid order: the point's values, every
    stat as ``mean±std`` over the fitted runs, the criterion (3 decimals, in bold for the
    chosen point) and a note (``chosen``, ``base values``).
    """
    check_columns("grid", grid, ["method", "point", "criterion", "n", "n_nan", "best"])
    crit = " and ".join(f"`{s}`" for s in cfg["criterion"])
    lines = [
        "## Tuning the baselines on the validation homes", "",
        (f"Every grid point is fitted on each validation run (home × seed) of the `{cfg['tour']}` tour with "
         f"all observations and with those up to T/2; a run's criterion is the mean of {crit} (a NaN "
         "score counts as 0), a point's criterion the mean over its runs (mean±std of each score below). "
         "The chosen point has the largest criterion; ties go to the first point of the grid. "
         f"{count_range(grid['n'])} fitted runs per point; no test home is read."), "",
    ]
    infer = cfg.get("infer", {})
    for name, spec in cfg["methods"].items():
        rows_df = grid[grid["method"] == name].sort_values("point", kind="mergesort")
        params, defaults = list(spec["grid"]), _defaults(infer, spec)
        n_nan = int(rows_df["n_nan"].sum())
        lines += [f"### {label(name, labels)}", "",
                  f"Base section `infer.{spec['base']}`; grid over {', '.join(f'`{p}`' for p in params)}."
                  + (f" {n_nan} NaN scores counted as 0." if n_nan else ""), ""]
        rows = []
        for r in rows_df.to_dict("records"):
            note = ["chosen"] if r["best"] else []
            if all(r[p] == defaults[p] for p in params):
                note.append("base values")
            c = "–" if math.isnan(r["criterion"]) else f"{r['criterion']:.3f}"
            rows.append([r["point"], *(_param_text(r[p]) for p in params),
                         *(format_mean_std(r[f"{s}_mean"], r[f"{s}_std"]) for s in STATS),
                         f"**{c}**" if r["best"] else c, r["n"], ", ".join(note)])
        lines += [*table_lines(["#", *params, *STATS, "criterion", "n", ""], rows), ""]
    return "\n".join(lines).rstrip() + "\n"


def flat_metrics(grid: pd.DataFrame, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """``metrics.json``: per tuned method its chosen values (``<method>/<param>``), its criterion
    (``<method>/criterion``) and its criterion stats' means (``<method>/<stat>``), rounded to 4
    decimals (``None`` for NaN); keys sorted."""
    out: dict[str, Any] = {}
    for r in grid[grid["best"]].to_dict("records"):
        name = r["method"]
        for p in cfg["methods"][name]["grid"]:
            out[f"{name}/{p}"] = plain(r[p])
        out[f"{name}/criterion"] = round_metric(r["criterion"])
        for s in cfg["criterion"]:
            out[f"{name}/{s}"] = round_metric(r[f"{s}_mean"])
    return dict(sorted(out.items()))


# --------------------------------------------------------------------------- figure

_FONT = cv2.FONT_HERSHEY_SIMPLEX
_BLACK, _GREY = (0, 0, 0), (200, 200, 200)


def _ticks(lo: float, hi: float) -> tuple[float, float, np.ndarray]:
    """A y range covering ``[lo, hi]`` (at least 0.1 wide) and its ticks at 0.05, 0.1 or 0.2 steps."""
    lo, hi = math.floor(lo * 10) / 10, math.ceil(hi * 10) / 10
    if hi - lo < 0.1:
        hi = lo + 0.1
    step = next(s for s in (0.05, 0.1, 0.2, 0.5) if (hi - lo) / s <= 6)
    ticks = np.arange(math.floor(lo / step) * step, hi + 1e-9, step)
    return lo, hi, ticks[ticks >= lo - 1e-9]


def _panel(series: Mapping[str, list[tuple[float, float]]], xs: Sequence[float], x_name: str, y_name: str,
           colours: np.ndarray, chosen: tuple[float, float] | None = None, width: int = 360,
           height: int = 280) -> np.ndarray:
    """One plot: a polyline with markers per series (``{legend text: [(x, y), ...]}``), axes with ticks,
    a black ring around the ``chosen`` point."""
    img = np.full((height, width, 3), 255, np.uint8)
    left, right, top, bottom = 52, 14, 28, 44
    ys = [y for pts in series.values() for _, y in pts if not math.isnan(y)]
    lo, hi, yticks = _ticks(min(ys, default=0.0), max(ys, default=1.0))
    x0, x1 = min(xs), max(xs)
    span = (x1 - x0) or 1.0

    def px(x: float, y: float) -> tuple[int, int]:
        u = left + (x - x0) / span * (width - left - right) if x1 > x0 else (left + width - right) / 2
        v = top + (hi - y) / (hi - lo) * (height - top - bottom)
        return int(np.rint(u)), int(np.rint(v))

    for t in yticks:  # horizontal grid lines and y tick labels
        _, v = px(x0, t)
        cv2.line(img, (left, v), (width - right, v), _GREY, 1)
        cv2.putText(img, f"{t:.2f}", (6, v + 4), _FONT, 0.35, _BLACK, 1, cv2.LINE_AA)
    for x in xs:  # x ticks at the grid values
        u, _ = px(x, lo)
        cv2.line(img, (u, height - bottom), (u, height - bottom + 4), _BLACK, 1)
        text = f"{x:g}"
        (tw, _), _ = cv2.getTextSize(text, _FONT, 0.35, 1)
        cv2.putText(img, text, (u - tw // 2, height - bottom + 16), _FONT, 0.35, _BLACK, 1, cv2.LINE_AA)
    cv2.line(img, (left, top), (left, height - bottom), _BLACK, 1)
    cv2.line(img, (left, height - bottom), (width - right, height - bottom), _BLACK, 1)
    (tw, _), _ = cv2.getTextSize(x_name, _FONT, 0.45, 1)
    cv2.putText(img, x_name, ((left + width - right - tw) // 2, height - 8), _FONT, 0.45, _BLACK, 1, cv2.LINE_AA)
    cv2.putText(img, y_name, (left, top - 10), _FONT, 0.45, _BLACK, 1, cv2.LINE_AA)
    for (text, pts), colour in zip(series.items(), colours):
        c = tuple(int(v) for v in colour)
        good = [px(x, y) for x, y in pts if not math.isnan(y)]
        if len(good) > 1:
            cv2.polylines(img, [np.array(good, np.int32)], False, c, 2, cv2.LINE_AA)
        for p in good:
            cv2.circle(img, p, 4, c, -1, cv2.LINE_AA)
    if chosen is not None and not math.isnan(chosen[1]):
        cv2.circle(img, px(*chosen), 8, _BLACK, 1, cv2.LINE_AA)
    return img


def _legend(texts: Sequence[str], colours: np.ndarray, width: int, title: str) -> np.ndarray:
    """A legend strip: the title, then a coloured line and its text per series."""
    img = np.full((22, width, 3), 255, np.uint8)
    cv2.putText(img, title, (8, 15), _FONT, 0.45, _BLACK, 1, cv2.LINE_AA)
    (x, _), _ = cv2.getTextSize(title, _FONT, 0.45, 1)
    x += 24
    for text, colour in zip(texts, colours):
        c = tuple(int(v) for v in colour)
        cv2.line(img, (x, 11), (x + 22, 11), c, 2, cv2.LINE_AA)
        cv2.circle(img, (x + 11, 11), 4, c, -1, cv2.LINE_AA)
        cv2.putText(img, text, (x + 28, 15), _FONT, 0.4, _BLACK, 1, cv2.LINE_AA)
        (tw, _), _ = cv2.getTextSize(text, _FONT, 0.4, 1)
        x += 28 + tw + 18
    return img


def figure_sensitivity(grid: pd.DataFrame, method: str, x: str, lines: str, stats: Sequence[str],
                       labels: Mapping[str, str] | None = None) -> np.ndarray:
    """The criterion stats of tuned ``method`` against param ``x``, one polyline per value of param
    ``lines``, as an ``(H, W, 3)`` BGR uint8 image on white.

    ``grid``: :func:`choose_best`'s table. One panel per stat of ``stats`` (mean over the fitted
    runs), side by side, x ticks at the grid values of ``x``, y ticks at round steps; the other
    params of the grid are held at the chosen point's values, which is ringed. A title (the method's
    :func:`~spcomapgan.evaluation.tables.label`) above and a legend (``<lines> = <value>``) below.
    """
    check_columns("grid", grid, ["method", "point", x, lines, "best", *(f"{s}_mean" for s in stats)])
    rows = grid[grid["method"] == method]
    if rows.empty or not rows["best"].any():
        raise ValueError(f"figure_sensitivity: no chosen point of method {method!r} in grid")
    chosen = rows[rows["best"]].iloc[0]
    others = [c for c in rows.columns[2:rows.columns.get_loc(f"{STATS[0]}_mean")]
              if c not in (x, lines) and rows[c].notna().any()]
    for c in others:
        rows = rows[rows[c] == chosen[c]]
    xs = sorted({float(v) for v in rows[x]})
    values = list(dict.fromkeys(rows[lines]))
    colours = class_colours(len(values))
    panels = []
    for s in stats:
        series = {}
        for v in values:
            r = rows[rows[lines] == v].sort_values(x, kind="mergesort")
            series[f"{lines} = {_param_text(v)}"] = list(zip(r[x].astype(float), r[f"{s}_mean"].astype(float)))
        panels.append(_panel(series, xs, x, s, colours, (float(chosen[x]), float(chosen[f"{s}_mean"]))))
    body = np.hstack(panels)
    title = np.full((26, body.shape[1], 3), 255, np.uint8)
    held = ", ".join(f"{c} = {_param_text(chosen[c])}" for c in others)
    text = f"{label(method, labels)}: validation means" + (f" ({held})" if held else "")
    cv2.putText(title, text, (8, 18), _FONT, 0.5, _BLACK, 1, cv2.LINE_AA)
    legend = _legend(list(series), colours, body.shape[1], "lines (ring: chosen):")
    return np.vstack([title, body, legend])


# --------------------------------------------------------------------------- files


def write_outputs(tuned_dir, reports_dir, per_fit: pd.DataFrame, grid: pd.DataFrame, best: Mapping[str, dict],
                  cfg: Mapping[str, Any], figure: np.ndarray | None = None,
                  labels: Mapping[str, str] | None = None) -> None:
    """Write ``<tuned_dir>/best.json`` (the directory replaced atomically) and ``grid.csv``,
    ``per_run.csv``, ``table.md``, ``metrics.json`` and ``sensitivity.png`` (when ``figure`` is not
    ``None``) under ``reports_dir`` (see the module docstring for the formats)."""
    check_columns("per_fit", per_fit, FIT_COLUMNS)
    figures = {"sensitivity.png": None if figure is None else check_image("figure", figure)}
    with io.atomic_dir(tuned_dir) as tmp:
        io.write_json(Path(tmp) / "best.json", {m: dict(sorted(v.items())) for m, v in best.items()})
    write_table_files(reports_dir, flat_metrics(grid, cfg),
                      {"grid.csv": (grid_columns(cfg["methods"]), _grid_csv(grid, cfg["methods"])),
                       "per_run.csv": (FIT_COLUMNS, per_fit)},
                      markdown_table(grid, cfg, labels), figures)
