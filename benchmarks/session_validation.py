"""Choose the session settings on procedural validation homes (not run by CI).

    python benchmarks/session_validation.py [--checkpoint sngan_path=data/models/sngan_path/generator.pt]
        [--checkpoint sngan_open=data/models/sngan_open/generator.pt] [--methods spcomapgan spcoa]
        [--homes 10] [--out reports/sigverse] [-o session.validation.view=along ...]

Session-like observations (``session.validation``: real Places205 features from the shared
SIGVerse bank, one-word utterances) on the first validation homes of ``data/raster``; per
method a one-parameter-at-a-time search of ``session.validation.search.<method>`` scored by
leave-one-trial-out place-name accuracy (see :mod:`spcomapgan.sessions.validation`). Writes
``<out>/validation.md`` (the sensitivity table: every point tried), ``validation.csv`` and
``validation_best.json`` (the chosen ``session.method_overrides``: copy it into
``conf/session/default.yaml``; a test checks they agree). The methods that complete maps with a
generator are searched with every ``--checkpoint``; the checkpoint whose best SpCoMapGAN point
scores highest is the one ``map-session`` should use (``checkpoint`` in the JSON, and the
command in docs/robots.md). The recorded homes are not read except for the feature bank's rows. Skips
with a message when the bank is absent. ``-o`` overrides the configuration (Hydra syntax), e.g.
``session.validation.view`` or ``+session.validation.conventions.<class>=[...]``; give such a run
its own ``--out``, since the committed reports are the default validation's.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from collections.abc import Mapping
from pathlib import Path

import pandas as pd
import torch

from spcomapgan.concepts.registry import sampler_class
from spcomapgan.core import io
from spcomapgan.pipeline.compose import compose
from spcomapgan.raster.shards import load_classes
from spcomapgan.sessions.files import file_sha256
from spcomapgan.sessions.mapping import class_place_words
from spcomapgan.sessions.realspace import named_checkpoints
from spcomapgan.sessions.validation import (
    coordinate_search,
    evaluate_point,
    sampler_runner,
    summary,
    synthesise_homes,
)

ROOT = Path(__file__).resolve().parents[1]


def _fmt(v) -> str:
    if isinstance(v, Mapping):
        return ", ".join(f"{k}: {x}" for k, x in v.items())
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def default_checkpoints(models: Path) -> list[str]:
    """``NAME=PATH`` of ``sngan_path`` and, when it was trained (the default run does not), ``sngan_open``."""
    found = ["sngan_path"]
    if (models / "sngan_open" / "generator.pt").is_file():
        found.append("sngan_open")
    else:
        print("sngan_open not trained (dvc exp run -S train=open_plan train@sngan_open): searching sngan_path only")
    return [f"{m}={models / m / 'generator.pt'}" for m in found]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", action="append", metavar="NAME=PATH",
                   help="generator checkpoint (repeatable); default sngan_path of data/models, and sngan_open where "
                        "it was trained (dvc exp run -S train=open_plan train@sngan_open)")
    p.add_argument("--raster", type=Path, default=ROOT / "data/raster")
    p.add_argument("--methods", nargs="+", default=None,
                   help="default: every method of session.validation.search; a subset keeps the others' earlier choice")
    p.add_argument("--homes", type=int, default=None, help="override session.validation.homes")
    p.add_argument("--out", type=Path, default=ROOT / "reports" / "sigverse")
    p.add_argument("--conf", type=Path, default=ROOT / "conf")
    p.add_argument("-o", "--override", action="append", default=[], metavar="KEY=VALUE",
                   help="a configuration override (Hydra syntax), e.g. session.validation.view=along")
    args = p.parse_args(argv)

    cfg = compose(args.conf, args.override)
    infer_cfg, session_cfg = cfg["infer"], cfg["session"]
    vcfg = dict(session_cfg["validation"])
    bank = (ROOT / vcfg["features"]["root"]).resolve()
    if not bank.is_dir():
        print(f"skipped: the SIGVerse feature bank is not at {bank} (session.validation.features.root)")
        return 0
    if args.homes is not None:
        vcfg["homes"] = args.homes
    torch.set_num_threads(1)
    try:
        ckpts = named_checkpoints(args.checkpoint or default_checkpoints(ROOT / "data/models"))
    except ValueError as e:
        p.error(str(e))
    for _, classes, path in ckpts.values():
        if classes != load_classes(args.raster):
            raise SystemExit(f"{path}: classes {classes} differ from {args.raster}'s")
    place_words = class_place_words(classes, session_cfg.get("aliases"))
    t0 = time.perf_counter()
    homes = synthesise_homes(args.raster, vcfg, classes, base_dir=ROOT)
    place_names = list(session_cfg["eval_place_names"])
    scale, far_m = float(session_cfg["count_scale"]), float(vcfg["far_m"])

    base_rows = evaluate_point(homes, None, place_names, scale, far_m)
    nearest = summary(base_rows)
    print(f"nearest utterance: {nearest}")
    search = dict(vcfg["search"])
    methods = args.methods or list(search)
    first = next(iter(ckpts))
    best, tables, scores = {}, [], {}
    for method in methods:
        spec = dict(search[method])
        base = {**dict(infer_cfg[method]), **dict(spec.get("base") or {})}
        uses_gen = sampler_class(base["sampler"]).needs_generator
        for ck in (ckpts if uses_gen else [first]):
            generator = ckpts[ck][0]  # (generator, class names, path)

            def evaluate(point, method=method, generator=generator):
                run = sampler_runner(method, point, generator, classes, place_words)
                return summary(evaluate_point(homes, run, place_names, scale, far_m))

            chosen, table = coordinate_search(evaluate, base, dict(spec["grid"]), passes=int(vcfg.get("passes", 1)))
            table.insert(0, "checkpoint", ck if uses_gen else "")
            table.insert(0, "method", method)
            tables.append(table)
            top = evaluate(chosen)
            print(f"{method} [{ck}]: {top}")
            if method not in scores or top["score"] > scores[method]["score"] + 1e-12:
                # every searched parameter (and the base's own settings), stated explicitly
                keys = [*dict(spec.get("base") or {})]
                for k, values in dict(spec["grid"]).items():
                    keys += [kk for v in values for kk in dict(v)] if isinstance(values[0], Mapping) else [k]
                best[method] = {k: chosen[k] for k in dict.fromkeys(keys)}
                scores[method] = {**top, "checkpoint": ck if uses_gen else None}
    seconds = time.perf_counter() - t0
    gan = [m for m in methods if scores[m]["checkpoint"]]
    checkpoint = scores[gan[0]]["checkpoint"] if gan else None

    per_point = pd.concat(tables, ignore_index=True)
    previous = args.out / "validation_best.json"
    if args.methods and previous.is_file() and (args.out / "validation.csv").is_file():
        # a run of some methods keeps the others' earlier choice and rows
        old = json.loads(previous.read_text())
        kept = [m for m in old.get("meta", {}).get("methods", old["method_overrides"]) if m not in methods]
        best = {**{m: old["method_overrides"][m] for m in kept}, **best}
        scores = {**{m: old["scores"][m] for m in kept}, **scores}
        rows = pd.read_csv(args.out / "validation.csv", keep_default_na=False)
        per_point = pd.concat([rows[rows["method"].isin(kept)], per_point], ignore_index=True)
        methods = kept + methods
        if checkpoint is None:
            checkpoint = old.get("checkpoint")
    meta = {"homes": len(homes), "seconds": round(seconds), "machine": platform.processor() or platform.machine(),
            "checkpoints": {n: file_sha256(c[2])[:12] for n, c in ckpts.items()}, "methods": methods}
    args.out.mkdir(parents=True, exist_ok=True)
    io.write_csv(args.out / "validation.csv", list(per_point.columns), per_point.values.tolist())
    io.write_json(args.out / "validation_best.json", {"method_overrides": best, "checkpoint": checkpoint,
                                                      "scores": scores, "nearest_utterance": nearest, "meta": meta})
    text = render(vcfg, per_point, json.loads((args.out / "validation_best.json").read_text()))
    io.write_text(args.out / "validation.md", text)
    print(text)
    return 0


def render(vcfg, per_point: pd.DataFrame, best_json) -> str:
    """``validation.md`` from the search's rows and ``validation_best.json``."""
    best, scores, nearest = best_json["method_overrides"], best_json["scores"], best_json["nearest_utterance"]
    meta, checkpoint = best_json.get("meta", {}), best_json["checkpoint"]
    methods = meta.get("methods") or list(best)
    far_m = float(vcfg["far_m"])
    lines = [
        "# Session settings chosen on procedural validation homes",
        "",
        f"{meta.get('homes', vcfg['homes'])} validation homes x {len(vcfg['trials'])} tours of {vcfg['n_steps']} steps "
        f"(tour `{vcfg['tour'].get('policy', 'greedy')}`), real Places205 features from the SIGVerse bank, one-word "
        "utterances (`session.validation`); leave one tour out, place-name accuracy at the held-out tour's "
        f"place-name utterances (overall, and at >= {far_m} m from every training utterance); score = their mean. "
        f"{vcfg.get('p_open', 0):.0%} of the homes without the walls inside a zone, {vcfg.get('p_open_all', 0):.0%} "
        "without any interior wall. Generator checkpoints: "
        + ", ".join(f"{n} (sha256 {h})" for n, h in meta.get("checkpoints", {}).items())
        + f". One parameter at a time, in the order listed, {vcfg.get('passes', 1)} passes (a parameter's current "
        "value competes and keeps its place on a tie when the section sets it; a constructor default does not "
        "compete); each row is one point (the others at their choice so "
        "far); methods with a generator are searched with every checkpoint"
        + (f"; {meta['seconds']} s on {meta['machine']}." if "seconds" in meta else "."),
        "",
        "| method | checkpoint | score | accuracy | far accuracy |",
        "|---|---|---:|---:|---:|",
        f"| nearest utterance | — | {nearest['score']:.3f} | {nearest['accuracy']:.3f} | {nearest['accuracy_far']:.3f} |",
        *[f"| {m} (chosen) | {scores[m]['checkpoint'] or '—'} | {scores[m]['score']:.3f} | {scores[m]['accuracy']:.3f} | "
          f"{scores[m]['accuracy_far']:.3f} |" for m in methods],
        "",
        f"Utterances scored: {nearest['utterances']} ({nearest['utterances_far']} far). `map-session`'s checkpoint: "
        f"**{checkpoint}** (its SpCoMapGAN scores best; ties go to the first listed).",
        "",
    ]
    for method in methods:
        t = per_point[per_point["method"] == method]
        lines += [f"## {method}", "", f"Chosen (over `infer.{method}`): `{json.dumps(best[method], sort_keys=True)}`", "",
                  "| checkpoint | pass | parameter | value | score | accuracy | far accuracy |",
                  "|---|---:|---|---|---:|---:|---:|"]
        for r in t.to_dict("records"):
            ck = r["checkpoint"] if isinstance(r["checkpoint"], str) and r["checkpoint"] else "—"
            param = r["param"] if isinstance(r["param"], str) and r["param"] else "(start)"
            value = "" if param == "(start)" else _fmt(r["value"])
            lines.append(f"| {ck} | {r['pass']} | {param} | {value} | {r['score']:.3f} | {r['accuracy']:.3f} | "
                         f"{r['accuracy_far']:.3f} |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
