"""The ``spcomapgan`` command line: ``compose``, ``map-session``, ``query``.

The session commands import :mod:`spcomapgan.sessions.mapping` (and so torch, about 1.7 s)
when they run, marked ``# lazy``, so that ``compose`` starts in a fraction of that.
"""

from __future__ import annotations

import argparse
import csv
import logging
import sys
import warnings
from pathlib import Path

import numpy as np
import yaml

from spcomapgan.core.config import compose, dump, load_params, write_params

# errors a user can fix: printed as one line, exit status 2
_USER_ERRORS = (ValueError, FileNotFoundError, KeyError)


def _cmd_compose(args: argparse.Namespace) -> int:
    if args.check:
        fresh = compose(args.conf, args.overrides)
        current = load_params(args.out)
        if fresh != current:
            print(f"{args.out} is stale: run `spcomapgan compose` and commit it", file=sys.stderr)
            return 1
        print(f"{args.out} is up to date")
        return 0
    if args.print:
        sys.stdout.write(dump(compose(args.conf, args.overrides)))
        return 0
    write_params(args.out, args.conf, args.overrides)
    print(f"wrote {args.out}")
    return 0


def _conf_dir(given: Path | None) -> Path:
    """``--conf``, else ``./conf``, else the repository's ``conf/`` next to the package."""
    if given is not None:
        if not given.is_dir():
            raise FileNotFoundError(f"--conf {given}: no such config directory")
        return given
    for cand in (Path("conf"), Path(__file__).resolve().parents[2] / "conf"):
        if (cand / "config.yaml").is_file():
            return cand
    raise FileNotFoundError("no conf/ directory found: run from the project root or pass --conf")


def _session_config(args: argparse.Namespace) -> tuple[dict, dict]:
    cfg = compose(_conf_dir(args.conf), args.override or [])
    session_cfg = dict(cfg["session"])
    if args.aliases is not None:
        try:
            aliases = yaml.safe_load(Path(args.aliases).read_text())
        except FileNotFoundError:
            raise FileNotFoundError(f"--aliases {args.aliases}: file not found") from None
        except yaml.YAMLError as exc:
            raise ValueError(f"--aliases {args.aliases}: not valid YAML: {exc}") from None
        if not isinstance(aliases, dict):
            raise ValueError(f"--aliases {args.aliases}: expected a mapping class -> [words]")
        session_cfg["aliases"] = aliases
    return dict(cfg["infer"]), session_cfg


def _cmd_map_session(args: argparse.Namespace) -> int:
    from spcomapgan.sessions.mapping import map_session  # lazy

    if args.seed < 0:
        raise ValueError(f"--seed: expected an integer >= 0, got {args.seed}")
    infer_cfg, session_cfg = _session_config(args)
    smap = map_session(args.session_dir, args.map, args.checkpoint, args.out, method=args.method,
                       trials=args.trials, seed=args.seed, infer_cfg=infer_cfg, session_cfg=session_cfg,
                       show_progress=not args.quiet)
    m = smap.meta
    print(f"mapped {m['session']} on {m['map']} with {m['method']} (trials {m['trials']}, seed {m['seed']}): "
          f"{m['images']['total'] - m['images']['dropped']} images, "
          f"{m['utterances']['total'] - m['utterances']['dropped']} utterances, {m['vocabulary_size']} words; "
          f"grid {m['grid']['grid_size']}x{m['grid']['grid_size']} at {m['grid']['cell_m']:.3f} m per cell; "
          f"{m['total_seconds']:.1f} s -> {args.out}")
    return 0


def _read_positions(path: Path):
    """``(N, 2)`` positions of a CSV with columns x, y (others ignored); errors name the file's line."""
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise FileNotFoundError(f"--positions {path}: file not found") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a UTF-8 text file ({exc})") from None
    reader = csv.reader(text.splitlines())
    header, cols, xy = None, None, []
    for fields in reader:
        line = reader.line_num
        if not any(f.strip() for f in fields):
            continue  # blank line
        if header is None:
            header = [f.strip().lower() for f in fields]
            missing = [c for c in ("x", "y") if c not in header]
            if missing:
                raise ValueError(f"{path} row {line}: missing column(s) {missing} (the header must name x and y, in metres)")
            cols = [header.index("x"), header.index("y")]
            continue
        if len(fields) != len(header):
            raise ValueError(f"{path} row {line}: {len(fields)} fields, but the header has {len(header)}")
        row = []
        for name, k in zip(("x", "y"), cols):
            try:
                v = float(fields[k])
            except ValueError:
                v = float("nan")
            if not np.isfinite(v):
                raise ValueError(f"{path} row {line}, field '{name}': expected a finite number, got {fields[k]!r}")
            row.append(v)
        xy.append((line, row))
    if header is None:
        raise ValueError(f"{path}: empty file (expected a header x,y and one row per position)")
    lines = [ln for ln, _ in xy]
    return np.asarray([r for _, r in xy], dtype=np.float64).reshape(-1, 2), lines


def _cmd_query(args: argparse.Namespace) -> int:
    from spcomapgan.sessions.mapping import SemanticMap, where_word  # lazy

    if (args.positions is None) == (args.where is None):
        raise ValueError("query: give exactly one of --positions POSITIONS_CSV or --where WORD")
    if args.where is not None:
        path, rows = where_word(args.out_dir, args.where)
        for r in rows:
            print(f"region {r['region']}: class {r['class'] or '-'}, place name {r['place_name'] or '-'}, "
                  f"p({args.where})={r['p']:.3f}, centroid ({r['centroid_x']:.3f}, {r['centroid_y']:.3f}) m, "
                  f"area {r['area_m2']:.2f} m2")
        print(f"wrote {path}")
        return 0
    smap = SemanticMap.load(args.out_dir)
    xy, lines = _read_positions(args.positions)
    top = min(5, len(smap.vocabulary)) if args.top is None else args.top
    rows, cols, n_snapped = smap.pixels_of(xy, where=lambda i: f"{args.positions} row {lines[i]}")
    answers = smap.top_words(smap.word_probs[smap.source[rows, cols]].astype(float), top)
    if n_snapped:
        print(f"note: {n_snapped} position(s) lie on no labelled pixel (wall, unknown or outside the home) "
              "and were answered from the nearest labelled pixel", file=sys.stderr)
    w = csv.writer(sys.stdout, lineterminator="\n")
    header = ["x", "y"]
    for i in range(1, top + 1):
        header += [f"word_{i}", f"p_{i}"]
    w.writerow(header)
    for (x, y), ans in zip(xy, answers):
        row = [f"{x:.6g}", f"{y:.6g}"]
        for word, p in ans:
            row += [word, f"{p:.6f}"]
        w.writerow(row)
    return 0


def _sampler_name(value: str) -> str:
    """``--method``: a sampler of the registry (checked only when map-session runs)."""
    from spcomapgan.concepts.registry import SAMPLERS  # lazy

    if value not in SAMPLERS:
        raise argparse.ArgumentTypeError(f"invalid choice: {value!r} (choose from {', '.join(map(repr, SAMPLERS))})")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="spcomapgan", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("compose", help="compose conf/ with Hydra into params.yaml (as `dvc exp run` does)")
    p.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. plans=homes_r2v rasterise.grid_size=128")
    p.add_argument("--conf", default="conf", type=Path, help="config directory (default: conf)")
    p.add_argument("--out", default="params.yaml", type=Path, help="output file (default: params.yaml)")
    p.add_argument("--check", action="store_true", help="exit 1 if the output file differs from a fresh composition")
    p.add_argument("--print", action="store_true", help="print the composition instead of writing it")
    p.set_defaults(func=_cmd_compose)

    p = sub.add_parser("map-session", help="map a recorded robot session with a trained generator",
                       description="Crop and resample the map to the checkpoint's grid, run the method on the "
                                   "session's observations, write the semantic map to OUT_DIR.")
    p.add_argument("session_dir", type=Path, help="session folder (SpCoMapping layout or observations.csv)")
    p.add_argument("--map", required=True, type=Path, help="ROS map_server yaml of the home")
    p.add_argument("--trials", type=int, nargs="+", default=None, help="trials to use (default: all)")
    p.add_argument("--checkpoint", required=True, type=Path, help="generator checkpoint (data/models/<m>/generator.pt)")
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--method", default="spcomapgan", type=_sampler_name,
                   help="inference method: a sampler, with the hyperparameters of infer.<method> (default: spcomapgan)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    p.add_argument("--aliases", type=Path, default=None,
                   help="YAML class -> [words] (default: session.aliases of the config, the SIGVerse file)")
    p.add_argument("--conf", type=Path, default=None, help="config directory (default: ./conf or the project's)")
    p.add_argument("-o", "--override", action="append", metavar="KEY=VALUE",
                   help="Hydra override, e.g. -o infer.spcomapgan.n_cycles=20 (repeatable)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_map_session)

    p = sub.add_parser("query", help="ask a mapped session: words at positions, or where a word is")
    p.add_argument("out_dir", type=Path, help="an OUT_DIR written by map-session")
    p.add_argument("--positions", type=Path, default=None, help="CSV with columns x,y (metres, map frame)")
    p.add_argument("--top", type=int, default=None, help="words per position (default 5, at most the vocabulary)")
    p.add_argument("--where", default=None, metavar="WORD", help="write OUT_DIR/where_<WORD>.png and print its regions")
    p.set_defaults(func=_cmd_query)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    warnings.simplefilter("default")
    try:
        return int(args.func(args) or 0)
    except _USER_ERRORS as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"spcomapgan {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
