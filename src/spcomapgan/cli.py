"""The ``spcomapgan`` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _cmd_compose(args: argparse.Namespace) -> int:
    from .config import compose, dump, load_params, write_params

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
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
