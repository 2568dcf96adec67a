"""The final report: ``reports/index.md`` and the bar-plot data of ``dvc plots``.

The ``report`` stage gathers what the other stages wrote under ``reports/`` into one
page, :func:`build_index`:

1. a title and the **configuration hash**, :func:`config_hash`: the SHA-256 of
   :func:`canonical_json` of the whole parsed ``params.yaml`` (the composed
   configuration, every section, ``report`` included). Canonical JSON is
   ``json.dumps(params, sort_keys=True, separators=(",", ":"), ensure_ascii=False)``
   encoded as UTF-8, so the hash depends on the values only: not on comments, key
   order, quoting or the YAML layout (``spcomapgan compose`` and ``dvc exp run`` write
   the same configuration with the same hash). The "Configuration" section lists
   :func:`section_hashes` too: the same hash of each top-level section
   (``params[name]``), so a reader sees which stage's configuration changed;
2. a table of contents;
3. the pipeline's sections: rasterisation (key figures of ``stats.json``, the preview),
   inference models (``table.md`` with the paper's Table III figures, ``examples.png``),
   training (the last epoch of each ``reports/train/<model>/metrics.csv``; ``dvc plots
   show`` draws the curves), semantic mapping (``table.md`` with the paper's Table II
   figures, ``maps.png``, ``uncertainty.png``);
4. the by-hand sections of ``report.sections``: outputs copied into a folder below
   ``reports/`` by hand (a run on another data set, real-robot sessions). Each lists
   its markdown files and figures, embedded in that order.

Embedded markdown has its headings moved below the section's heading and the relative
targets of its markdown links and images rebased on ``reports/``, where ``index.md``
lives (raw HTML and fenced code are left as they are); every image link is relative to
``reports/``. The output has no timestamps: the same inputs give the same bytes.

:func:`plot_tables` derives the per-method bar data of the top-level ``plots:`` of
``dvc.yaml`` (template ``bar_horizontal``) from the two ``table.csv`` files:
``reports/plots/inference_models_<variant>.csv`` (one row per method at the assignment
rate ``report.bar_rate``) and ``reports/plots/semantic_mapping_<condition>.csv`` (one
row per method, one file per observation condition of
:data:`spcomapgan.evaluation.semantic_mapping.CONDITIONS`: ``all``, ``half``,
``detour_all``, ``detour_half``; a condition the table has no rows for gets a file with the
header only). :func:`write_report` writes the index and these files, atomically.
Methods and trained models are printed by :func:`spcomapgan.evaluation.tables.label`
(the ``labels`` argument: ``report.labels`` of the configuration, see :func:`config_labels`).

A missing input raises ``FileNotFoundError`` naming the file and the stage that writes
it; a malformed one ``ValueError`` naming the file.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import posixpath
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from spcomapgan.core import io
from spcomapgan.core.config import load_params
from spcomapgan.evaluation.comparison import check_comparison, comparison_lines
from spcomapgan.evaluation.report_params import IMAGE_SUFFIXES
from spcomapgan.evaluation.semantic_mapping import CONDITIONS, STATS
from spcomapgan.evaluation.tables import label, table_lines

__all__ = [
    "config_labels",
    "IMAGE_SUFFIXES",
    "INFERENCE_VARIANTS",
    "PIPELINE_INPUTS",
    "SEMANTIC_CONDITIONS",
    "build_index",
    "canonical_json",
    "check_stage_deps",
    "config_hash",
    "plot_files",
    "plot_tables",
    "required_inputs",
    "section_hashes",
    "validate_config",
    "write_report",
]

PIPELINE_INPUTS = {
    "rasterise/stats.json": "rasterise",
    "rasterise/preview.png": "rasterise",
    "rasterise/skipped.csv": "rasterise",
    "inference_models/table.md": "inference_models",
    "inference_models/table.csv": "inference_models",
    "inference_models/examples.png": "inference_models",
    "semantic_mapping/table.md": "semantic_mapping",
    "semantic_mapping/table.csv": "semantic_mapping",
    "semantic_mapping/maps.png": "semantic_mapping",
    "semantic_mapping/uncertainty.png": "semantic_mapping",
    "tune/table.md": "tune",
    "tune/sensitivity.png": "tune",
}
"""The pipeline outputs the index reads (paths below ``reports/``) and the stage writing each;
the training curves ``train/<model>/metrics.csv`` (stage ``train@<model>``) come on top."""

INFERENCE_VARIANTS = ["clean_complete", "clean_missing", "noisy_complete", "noisy_missing"]
"""Condition variants of the inference-model table, one bar-plot file each."""

SEMANTIC_CONDITIONS = list(CONDITIONS)
"""Observation conditions of the semantic-mapping table, one bar-plot file each."""

_INFERENCE_STATS = ["acc", "ari"]

_SPLIT_ORDER = ["train", "val", "test"]


# --------------------------------------------------------------------------- hashing


def canonical_json(obj: Any) -> str:
    """``obj`` as canonical JSON: keys sorted, no whitespace, non-ASCII kept."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def _sha256(obj: Any) -> str:
    return hashlib.sha256(canonical_json(obj).encode("utf-8")).hexdigest()


def config_hash(params: Mapping[str, Any]) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of the whole parsed ``params.yaml``."""
    return _sha256(params)


def section_hashes(params: Mapping[str, Any]) -> dict[str, str]:
    """The same hash of each top-level section of ``params.yaml``, in file order."""
    return {name: _sha256(value) for name, value in params.items()}


# --------------------------------------------------------------------------- config


def validate_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The ``report`` section checked, by-hand section entries normalised to ``{file, caption}``."""
    if not isinstance(cfg, Mapping):
        raise ValueError(f"report: expected a mapping, got {type(cfg).__name__}")
    for key in ("title", "bar_rate", "train_models"):
        if key not in cfg:
            raise ValueError(f"report.{key} is missing (see conf/report/default.yaml)")
    title = cfg["title"]
    if not isinstance(title, str) or not title.strip():
        raise ValueError(f"report.title: expected a non-empty string, got {title!r}")
    rate = cfg["bar_rate"]
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 < rate <= 1:
        raise ValueError(f"report.bar_rate: expected an assignment rate in (0, 1], got {rate!r}")
    models = cfg["train_models"]
    if not isinstance(models, Sequence) or isinstance(models, str) or not models \
            or not all(isinstance(m, str) and m and "/" not in m for m in models):
        raise ValueError(f"report.train_models: expected a non-empty list of model names, got {models!r}")
    sections = []
    for i, sec in enumerate(cfg.get("sections") or []):
        where = f"report.sections[{i}]"
        if not isinstance(sec, Mapping):
            raise ValueError(f"{where}: expected a mapping with title, folder and embed, got {sec!r}")
        for key in ("title", "folder", "embed"):
            if key not in sec:
                raise ValueError(f"{where}: '{key}' is missing")
        if not isinstance(sec["title"], str) or not sec["title"].strip():
            raise ValueError(f"{where}.title: expected a non-empty string, got {sec['title']!r}")
        folder = _relative(sec["folder"], f"{where}.folder")
        text = sec.get("text") or ""
        if not isinstance(text, str):
            raise ValueError(f"{where}.text: expected a string, got {text!r}")
        if not isinstance(sec["embed"], Sequence) or isinstance(sec["embed"], str) or not sec["embed"]:
            raise ValueError(f"{where}.embed: expected a non-empty list of files, got {sec['embed']!r}")
        embed = []
        for j, item in enumerate(sec["embed"]):
            if isinstance(item, str):
                item = {"file": item}
            if not isinstance(item, Mapping) or "file" not in item:
                raise ValueError(f"{where}.embed[{j}]: expected a file name or {{file, caption}}, got {item!r}")
            file = _relative(item["file"], f"{where}.embed[{j}]")
            if not (file.endswith(".md") or file.lower().endswith(IMAGE_SUFFIXES)):
                raise ValueError(f"{where}.embed[{j}]: {file!r} is neither markdown (.md) nor a figure "
                                 f"({', '.join(IMAGE_SUFFIXES)})")
            caption = item.get("caption") or f"{folder}/{file}"
            embed.append({"file": file, "caption": str(caption)})
        sections.append({"title": sec["title"].strip(), "folder": folder, "text": text.strip(), "embed": embed})
    folders = [s["folder"] for s in sections]
    if len(set(folders)) != len(folders):
        raise ValueError(f"report.sections: a folder is listed twice ({folders})")
    return {"title": title.strip(), "bar_rate": float(rate), "train_models": list(models), "sections": sections,
            "comparison": check_comparison(cfg.get("comparison"))}


def config_labels(cfg: Mapping[str, Any]) -> dict[str, str]:
    """One ``{method id: printed name}`` mapping from ``report.labels`` (a mapping per table:
    ``inference_models``, ``semantic_mapping``, ``train``, each ``{id: name}``); an id in two
    of them must have one name."""
    groups = cfg.get("labels") or {}
    if not isinstance(groups, Mapping):
        raise ValueError(f"report.labels: expected a mapping of tables to {{id: name}}, got {groups!r}")
    out: dict[str, str] = {}
    for group, names in groups.items():
        if not isinstance(names, Mapping):
            raise ValueError(f"report.labels.{group}: expected a mapping {{id: printed name}}, got {names!r}")
        for method, name in names.items():
            if not isinstance(name, str) or not name.strip():
                raise ValueError(f"report.labels.{group}.{method}: expected a non-empty name, got {name!r}")
            if out.get(method, name) != name:
                raise ValueError(f"report.labels.{group}.{method}: '{name}' but another table prints "
                                 f"'{out[method]}'")
            out[str(method)] = name
    return out


def _relative(path: Any, where: str) -> str:
    if not isinstance(path, str) or not path.strip():
        raise ValueError(f"{where}: expected a relative path, got {path!r}")
    norm = posixpath.normpath(path.strip().replace("\\", "/"))
    if norm.startswith("/") or norm == ".." or norm.startswith("../") or norm == ".":
        raise ValueError(f"{where}: {path!r} must be a path inside reports/")
    return norm


def required_inputs(cfg: Mapping[str, Any]) -> list[str]:
    """Every file the index reads, below ``reports/`` (by-hand sections included)."""
    cfg = validate_config(cfg)
    paths = list(PIPELINE_INPUTS)
    paths += [f"train/{m}/metrics.csv" for m in cfg["train_models"]]
    paths += [f"{s['folder']}/{e['file']}" for s in cfg["sections"] for e in s["embed"]]
    return paths


def plot_files() -> list[str]:
    """The bar-plot files :func:`write_report` writes, below ``reports/``."""
    return ([f"plots/inference_models_{v}.csv" for v in INFERENCE_VARIANTS]
            + [f"plots/semantic_mapping_{c}.csv" for c in SEMANTIC_CONDITIONS])


def check_stage_deps(cfg: Mapping[str, Any], dvc_yaml: str | Path = "dvc.yaml",
                     reports_dir: str | Path = "reports") -> None:
    """Each by-hand folder is a dep of the ``report`` stage in ``dvc.yaml``, so editing it reruns the stage."""
    cfg = validate_config(cfg)
    dvc_yaml = Path(dvc_yaml)
    stage = (yaml.safe_load(dvc_yaml.read_text()) or {}).get("stages", {}).get("report")
    if not isinstance(stage, Mapping):
        raise ValueError(f"{dvc_yaml}: no 'report' stage")
    deps = {posixpath.normpath(str(d)) for d in stage.get("deps", []) if isinstance(d, str)}
    base = Path(reports_dir).as_posix()
    for sec in cfg["sections"]:
        dep = posixpath.normpath(f"{base}/{sec['folder']}")
        if dep not in deps:
            raise ValueError(f"{dvc_yaml}: the report stage does not list '{dep}' in its deps, but "
                             f"report.sections has it: add `- {dep}` so the index is rebuilt when it changes")


# --------------------------------------------------------------------------- inputs


def _input(reports_dir: Path, rel: str) -> Path:
    path = reports_dir / rel
    if path.is_file():
        return path
    if rel in PIPELINE_INPUTS:
        stage = PIPELINE_INPUTS[rel]
        hint = f"it is written by the `{stage}` stage: run `dvc repro {stage}`"
    elif rel.startswith("train/") and rel.endswith("/metrics.csv"):
        model = rel.split("/")[1]
        hint = f"it is written by the `train@{model}` stage (report.train_models lists '{model}')"
    else:
        hint = "it is listed in report.sections (conf/report/default.yaml); copy it there or drop the entry"
    raise FileNotFoundError(f"report: input {path} not found; {hint}")


def _read_csv(path: Path, columns: Sequence[str]) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing)} (has {reader.fieldnames})")
        rows = list(reader)
    return rows


def _need(mapping: Mapping, key: str, path: Path, where: str = "") -> Any:
    if not isinstance(mapping, Mapping) or key not in mapping:
        raise ValueError(f"{path}: no '{where}{key}'")
    return mapping[key]


def _float(text: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _fmt(x: float, digits: int = 3) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def _order(values: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(values))


# --------------------------------------------------------------------------- plots


def plot_tables(cfg: Mapping[str, Any], reports_dir: str | Path = "reports",
                labels: Mapping[str, str] | None = None) -> dict[str, tuple[list[str], list[list[str]]]]:
    """``{path below reports/: (header, rows)}`` of the bar-plot files, one row per method.

    Inference models (``inference_models/table.csv``): the rows at ``report.bar_rate`` of one
    condition variant; columns ``method`` (the printed name,
    :func:`spcomapgan.evaluation.tables.label` with ``labels``), ``id``, ``rate``, ``acc``,
    ``acc_std``, ``ari``, ``ari_std``, ``n``. Semantic mapping (``semantic_mapping/table.csv``):
    one condition of :data:`SEMANTIC_CONDITIONS` per file; ``method``, ``id``, then mean and
    ``_std`` of each score of :data:`spcomapgan.evaluation.semantic_mapping.STATS`
    (``word_acc``, ``class_f1``, ``ari``, ``word_acc_far``, ``ari_far``, ``class_acc``), ``n``,
    ``n_far``; a condition without rows: the header only. Values are copied from the tables
    as they are.
    """
    cfg = validate_config(cfg)
    reports_dir = Path(reports_dir)
    out: dict[str, tuple[list[str], list[list[str]]]] = {}

    path = _input(reports_dir, "inference_models/table.csv")
    rows = _read_csv(path, ["method", "rate", "noisy", "missing", "n",
                            *(f"{s}_{x}" for s in _INFERENCE_STATS for x in ("mean", "std"))])
    rate = cfg["bar_rate"]
    at_rate = [r for r in rows if math.isclose(_float(r["rate"]), rate, rel_tol=1e-9)]
    if not at_rate:
        rates = ", ".join(_order([r["rate"] for r in rows]))
        raise ValueError(f"{path}: no rows at report.bar_rate = {rate:g} (rates: {rates})")
    header = ["method", "id", "rate", "acc", "acc_std", "ari", "ari_std", "n"]
    for variant in INFERENCE_VARIANTS:
        sel = [r for r in at_rate
               if f"{'noisy' if r['noisy'] == 'true' else 'clean'}_"
                  f"{'missing' if r['missing'] == 'true' else 'complete'}" == variant]
        if not sel:
            raise ValueError(f"{path}: no rows for condition {variant} at rate {rate:g}")
        _unique([r["method"] for r in sel], path, variant)
        out[f"plots/inference_models_{variant}.csv"] = (header, [
            [label(r["method"], labels), r["method"], r["rate"],
             r["acc_mean"], r["acc_std"], r["ari_mean"], r["ari_std"], r["n"]] for r in sel])

    path = _input(reports_dir, "semantic_mapping/table.csv")
    rows = _read_csv(path, ["method", "condition", "n", "n_far",
                            *(f"{s}_{x}" for s in STATS for x in ("mean", "std"))])
    unknown = sorted({r["condition"] for r in rows} - set(SEMANTIC_CONDITIONS))
    if unknown:
        raise ValueError(f"{path}: unknown condition(s) {unknown}; expected {SEMANTIC_CONDITIONS}")
    header = ["method", "id", *(c for s in STATS for c in (s, f"{s}_std")), "n", "n_far"]
    for condition in SEMANTIC_CONDITIONS:
        sel = [r for r in rows if r["condition"] == condition]
        _unique([r["method"] for r in sel], path, condition)
        out[f"plots/semantic_mapping_{condition}.csv"] = (header, [
            [label(r["method"], labels), r["method"],
             *(r[f"{s}_{x}"] for s in STATS for x in ("mean", "std")), r["n"], r["n_far"]] for r in sel])
    return out


def _unique(methods: list[str], path: Path, condition: str) -> None:
    if len(set(methods)) != len(methods):
        raise ValueError(f"{path}: a method appears twice for condition {condition}: {methods}")


# --------------------------------------------------------------------------- markdown


_FENCE = re.compile(r"^\s*(```|~~~)")
_HEADING = re.compile(r"^(#{1,6})(\s+.*)$")
_LINK = re.compile(r"(!?\[[^\]]*\]\()(<[^>]*>|[^)\s]+)")
_SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def _embed_markdown(text: str, folder: str, top_level: int) -> str:
    """``text`` with its headings moved so the highest is ``top_level`` and relative links rebased on ``folder``."""
    lines = text.strip("\n").splitlines()
    fenced = False
    levels = []
    for line in lines:
        if _FENCE.match(line):
            fenced = not fenced
        elif not fenced and (m := _HEADING.match(line)):
            levels.append(len(m.group(1)))
    shift = top_level - min(levels) if levels else 0

    def rebase(m: re.Match) -> str:
        target = m.group(2)
        bracketed = target.startswith("<")
        inner = target[1:-1] if bracketed else target
        if not inner or inner.startswith(("#", "/")) or _SCHEME.match(inner) or folder in ("", "."):
            return m.group(0)
        new = posixpath.normpath(posixpath.join(folder, inner))
        return m.group(1) + (f"<{new}>" if bracketed else new)

    out, fenced = [], False
    for line in lines:
        if _FENCE.match(line):
            fenced = not fenced
            out.append(line)
            continue
        if fenced:
            out.append(line)
            continue
        if (m := _HEADING.match(line)) and shift:
            line = "#" * min(6, max(1, len(m.group(1)) + shift)) + m.group(2)
        out.append(_LINK.sub(rebase, line.rstrip()))
    return "\n".join(out)


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading's text (before de-duplication)."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(markdown: str) -> dict[int, str]:
    """Anchor of each heading line (by line number), de-duplicated as GitHub does (``x``, ``x-1``, ...)."""
    seen: dict[str, int] = {}
    anchors = {}
    fenced = False
    for i, line in enumerate(markdown.splitlines()):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        if fenced or not (m := _HEADING.match(line)):
            continue
        base = anchor = _slug(m.group(2))
        while anchor in seen:  # github-slugger's rule
            seen[base] += 1
            anchor = f"{base}-{seen[base]}"
        seen[anchor] = 0
        anchors[i] = anchor
    return anchors


def _figure(caption: str, rel: str) -> str:
    return f"![{caption}]({rel})"


# --------------------------------------------------------------------------- sections


def _configuration(params: Mapping[str, Any], params_path: Path) -> list[str]:
    lines = [
        "## Configuration", "",
        f"The configuration hash is the SHA-256 of `{params_path.name}` parsed and dumped as canonical "
        "JSON (`json.dumps(params, sort_keys=True, separators=(\",\", \":\"), ensure_ascii=False)`, "
        "UTF-8): it depends on the values only, not on comments, key order or layout. Each "
        "section's hash is the same over `params[section]` (first 12 hex digits below), so a "
        "changed section shows which stage's configuration differs.", "",
    ]
    lines += table_lines(["section", "sha256"],
                         [[f"`{k}`", f"`{v[:12]}`"] for k, v in section_hashes(params).items()])
    return lines


def _rasterisation(reports_dir: Path) -> list[str]:
    path = _input(reports_dir, "rasterise/stats.json")
    try:
        stats = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc
    grid = _need(stats, "grid_size", path)
    skipped = _need(stats, "skipped", path)
    splits = _need(stats, "splits", path)
    _input(reports_dir, "rasterise/skipped.csv")
    _input(reports_dir, "rasterise/preview.png")
    names = [s for s in _SPLIT_ORDER if s in splits] + sorted(s for s in splits if s not in _SPLIT_ORDER)

    def span(key: str, split: str, digits: int) -> str:
        v = _need(splits[split], key, path, f"splits.{split}.")
        return (f"{_fmt(_need(v, 'mean', path, f'splits.{split}.{key}.'), digits)} "
                f"({_fmt(_need(v, 'min', path), digits)}–{_fmt(_need(v, 'max', path), digits)})")

    rows = []
    for s in names:
        d = splits[s]
        rows.append([s, str(_need(d, "plans", path, f"splits.{s}.")), span("rooms_per_plan", s, 1),
                     span("metres_per_cell", s, 3),
                     _fmt(_need(d, "labelled_fraction_of_free", path, f"splits.{s}."), 3),
                     str(_need(d, "dropped_rooms", path, f"splits.{s}."))])
    lines = [
        "## Rasterisation", "",
        f"Grid {grid} × {grid} cells; {skipped} plan(s) skipped (listed in "
        "[rasterise/skipped.csv](rasterise/skipped.csv)). From `rasterise/stats.json`:", "",
        *table_lines(["split", "plans", "rooms per plan, mean (min–max)", "metres per cell, mean (min–max)",
                      "labelled fraction of free cells", "dropped rooms"], rows), "",
    ]
    fractions = {s: splits[s].get("class_cell_fraction") or {} for s in names}
    classes = _order([c for s in names for c in fractions[s]])
    if classes:
        lines += ["Fraction of the labelled cells per class:", "",
                  *table_lines(["class", *names], [[c, *(_fmt(fractions[s].get(c, math.nan), 3) for s in names)]
                                                   for c in classes]), ""]
    lines.append(_figure("First test plans, coloured by class", "rasterise/preview.png"))
    return lines


def _inference_models(reports_dir: Path, cfg: Mapping) -> list[str]:
    table = _input(reports_dir, "inference_models/table.md").read_text(encoding="utf-8")
    _input(reports_dir, "inference_models/examples.png")
    files = ", ".join(f"`{p}`" for p in plot_files() if "inference_models" in p)
    return [
        "## Inference models (paper Table III)", "",
        "The `inference_models` stage's table (`inference_models/table.md`, numbers in "
        f"[inference_models/table.csv](inference_models/table.csv)). `dvc plots show` draws each "
        f"condition's per-method bars at the {cfg['bar_rate'] * 100:g} % assignment rate ({files}).", "",
        _embed_markdown(table, "inference_models", 3), "",
        _figure("Example completions (like the paper's Fig. 8)", "inference_models/examples.png"),
    ]


def _training(reports_dir: Path, cfg: Mapping, labels: Mapping[str, str] | None) -> list[str]:
    rows = []
    for model in cfg["train_models"]:
        path = _input(reports_dir, f"train/{model}/metrics.csv")
        curve = _read_csv(path, ["epoch", "val_acc", "val_ari"])
        if not curve:
            raise ValueError(f"{path}: no epochs")
        last = curve[-1]
        accs = [(_float(r["val_acc"]), r["epoch"]) for r in curve]
        best = max((a for a in accs if math.isfinite(a[0])), default=(math.nan, "–"), key=lambda a: a[0])
        rows.append([f"`{model}`", label(model, labels), str(len(curve)), _fmt(_float(last["val_acc"])),
                     _fmt(_float(last["val_ari"])), f"{_fmt(best[0])} (epoch {best[1]})"])
    return [
        "## Training", "",
        "The last epoch of each model's `train/<model>/metrics.csv` (validation accuracy and ARI "
        "over the validation plans' conditions):", "",
        *table_lines(["model", "printed as", "epochs", "val. acc. (last)", "val. ARI (last)",
                      "best val. acc. (epoch)"], rows), "",
        "`dvc plots show` draws the curves per epoch (validation accuracy and ARI, training losses; "
        "the top-level `plots:` of `dvc.yaml`), `dvc plots diff <rev>` against another revision.",
    ]


def _semantic_mapping(reports_dir: Path) -> list[str]:
    table = _input(reports_dir, "semantic_mapping/table.md").read_text(encoding="utf-8")
    _input(reports_dir, "semantic_mapping/maps.png")
    _input(reports_dir, "semantic_mapping/uncertainty.png")
    files = ", ".join(f"`{p}`" for p in plot_files() if "semantic_mapping" in p)
    return [
        "## Semantic mapping (paper Table II)", "",
        "The `semantic_mapping` stage's table (`semantic_mapping/table.md`, numbers in "
        "[semantic_mapping/table.csv](semantic_mapping/table.csv)). `dvc plots show` draws each "
        f"condition's per-method bars ({files}).", "",
        _embed_markdown(table, "semantic_mapping", 3), "",
        _figure("Semantic maps of the first test homes (like the paper's Fig. 5)", "semantic_mapping/maps.png"), "",
        _figure("Uncertainty (per-cell posterior entropy)", "semantic_mapping/uncertainty.png"),
    ]


def _where_we_win(reports_dir: Path, cfg: Mapping, labels: Mapping[str, str] | None) -> list[str]:
    table = _input(reports_dir, "semantic_mapping/table.csv")
    return ["## Where SpCoMapGAN wins and where it does not", "",
            *comparison_lines(table, cfg["comparison"], labels)]


def _tuning(reports_dir: Path) -> list[str]:
    table = _input(reports_dir, "tune/table.md").read_text(encoding="utf-8")
    _input(reports_dir, "tune/sensitivity.png")
    return [
        "## Tuning the baselines (validation homes)", "",
        "The `tune` stage's grid search (`tune/table.md`, every point in [tune/grid.csv](tune/grid.csv)); "
        "the chosen sections are the `*_tuned` rows of the semantic-mapping table.", "",
        _embed_markdown(table, "tune", 3), "",
        _figure("SpCoMapping on the validation homes: scores against the Potts coupling gamma, one line per "
                "number of concepts L", "tune/sensitivity.png"),
    ]


def _by_hand(reports_dir: Path, sec: Mapping) -> list[str]:
    folder = reports_dir / sec["folder"]
    if not folder.is_dir():
        raise FileNotFoundError(f"report: folder {folder} of report.sections '{sec['title']}' not found; "
                                "list only folders that exist (conf/report/default.yaml)")
    lines = [f"## {sec['title']}", ""]
    if sec["text"]:
        lines += [sec["text"], ""]
    lines += [f"By hand, not rebuilt by `dvc repro`: the files of `{sec['folder']}/`.", ""]
    for item in sec["embed"]:
        rel = f"{sec['folder']}/{item['file']}"
        path = _input(reports_dir, rel)
        if item["file"].endswith(".md"):
            text = path.read_text(encoding="utf-8")
            lines += [_embed_markdown(text, posixpath.dirname(rel), 3), ""]
        else:
            lines += [_figure(item["caption"], rel), ""]
    return lines[:-1]


def build_index(cfg: Mapping[str, Any], reports_dir: str | Path = "reports",
                params_path: str | Path = "params.yaml", labels: Mapping[str, str] | None = None) -> str:
    """The text of ``reports/index.md`` (see the module docstring); links are relative to ``reports_dir``.

    ``labels``: the printed method names (:func:`spcomapgan.evaluation.tables.label`).
    """
    cfg = validate_config(cfg)
    reports_dir = Path(reports_dir)
    params_path = Path(params_path)
    params = load_params(params_path)
    sections = [
        _configuration(params, params_path),
        _rasterisation(reports_dir),
        _inference_models(reports_dir, cfg),
        _training(reports_dir, cfg, labels),
        _semantic_mapping(reports_dir),
        _where_we_win(reports_dir, cfg, labels),
        _tuning(reports_dir),
        *(_by_hand(reports_dir, sec) for sec in cfg["sections"]),
    ]
    head = [f"# {cfg['title']}", "",
            "Written by the `report` stage (`dvc repro report`) from the other stages' outputs "
            "below `reports/`; do not edit.", "",
            f"Configuration hash (SHA-256 of `{params_path.name}`, see [Configuration](#configuration)): "
            f"`{config_hash(params)}`", ""]
    body = "\n\n".join("\n".join(s) for s in sections)
    # the table of contents lists the "##" sections, with the anchors GitHub gives them
    toc_marker = "\0toc\0"
    doc = "\n".join([*head, "## Contents", "", toc_marker, "", body]) + "\n"
    lines = doc.splitlines()
    anchors = _anchors(doc)
    toc = [f"- [{lines[i][3:].strip()}](#{a})" for i, a in sorted(anchors.items())
           if lines[i].startswith("## ") and lines[i] != "## Contents"]
    return doc.replace(toc_marker, "\n".join(toc))


def write_report(cfg: Mapping[str, Any], reports_dir: str | Path = "reports",
                 params_path: str | Path = "params.yaml", labels: Mapping[str, str] | None = None) -> list[Path]:
    """Write ``index.md`` and the :func:`plot_files` below ``reports_dir`` (atomically); return their paths.

    ``labels``: the printed method names (:func:`spcomapgan.evaluation.tables.label`).
    """
    reports_dir = Path(reports_dir)
    index = build_index(cfg, reports_dir, params_path, labels)
    tables = plot_tables(cfg, reports_dir, labels)
    written = []
    for rel, (header, rows) in tables.items():
        io.write_csv(reports_dir / rel, header, rows)
        written.append(reports_dir / rel)
    io.write_text(reports_dir / "index.md", index)
    written.append(reports_dir / "index.md")
    return written
