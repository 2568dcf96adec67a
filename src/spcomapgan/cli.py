"""The ``spcomapgan`` command line: ``compose``, ``map-session``, ``fit-arrangement``, ``query``, ``evaluate``,
``complete``, ``export``, ``import-bag``, ``ros2``.

Each command imports what it needs when it runs (marked ``# lazy``): ``compose``, ``query``, ``export`` and
``map-session`` import none of torch, Lightning and scikit-learn (``tests/test_cli_startup.py`` checks; ``map-session``
runs the generator in numpy, ``completion/numpy_unet.py``, and falls back to torch only for a checkpoint its reader
does not accept); ``evaluate`` and ``complete`` import torch (about 1-2.5 s) for the generator.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import errno
import logging
import math
import sys
import time
import warnings
from pathlib import Path

import yaml

from spcomapgan.core.config import dump, load_params
from spcomapgan.core.console import one_line_warnings
from spcomapgan.pipeline.compose import compose, compose_cached, write_params
from spcomapgan.sessions.files import read_point_rows

# errors a user can fix: printed as one line, exit status 2. The commands raise ValueError /
# FileNotFoundError / KeyError naming the file, row, field or option; the other OSErrors (and those of
# _USER_ERRNOS) are a safety net for a file or folder a command did not check itself: permissions, a
# file where a folder should be, a full or read-only disk.
_USER_ERRORS = (ValueError, FileNotFoundError, KeyError, PermissionError, NotADirectoryError, IsADirectoryError,
                FileExistsError)
_USER_ERRNOS = frozenset({errno.EROFS, errno.ENOSPC, errno.EDQUOT, errno.ENAMETOOLONG, errno.ELOOP})


def _cmd_compose(args: argparse.Namespace) -> int:
    if not (args.conf / "config.yaml").is_file():
        raise FileNotFoundError(f"--conf {args.conf}: no config directory (config.yaml not found there)")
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


def _yaml_mapping(flag: str, path: Path, what: str) -> dict:
    """The mapping in the YAML file ``path`` given as ``flag``; errors name the flag and the file."""
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{flag} {path}: file not found") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        why = getattr(exc, "problem", None) or str(exc)
        raise ValueError(f"{flag} {path}: not valid YAML{where}: {why}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{flag} {path}: expected {what}")
    return data


def _session_config(args: argparse.Namespace) -> tuple[dict, dict]:
    cfg = compose_cached(_conf_dir(args.conf), args.override or [])
    session_cfg = dict(cfg["session"])
    if args.aliases is not None:
        session_cfg["aliases"] = _yaml_mapping("--aliases", args.aliases, "a mapping class -> [words]")
    if getattr(args, "arrangement", None) is not None:
        from spcomapgan.concepts.arrangement import ArrangementPrior  # lazy

        data = _yaml_mapping("--arrangement", args.arrangement, "an arrangement prior (spcomapgan fit-arrangement)")
        ArrangementPrior.from_dict(data, f"--arrangement {args.arrangement}")
        session_cfg["arrangement"] = data
    return dict(cfg["infer"]), session_cfg


def _cmd_fit_arrangement(args: argparse.Namespace) -> int:
    from spcomapgan.commands.fit_arrangement import fit_arrangement, write_arrangement  # lazy
    from spcomapgan.sessions.taught_homes import is_taught_home  # lazy

    homes = [Path(h) for h in args.homes]
    for h in homes:
        if not is_taught_home(h):
            raise FileNotFoundError(f"{h}: not a taught-home folder (no position/<name>_position.csv)")
    prior = fit_arrangement(homes, args.bin_m, args.bins, args.smoothing_per_home)
    write_arrangement(prior, args.out)
    print(f"wrote {args.out}: {len(prior.names)} names, {int(prior.counts.sum())} position pairs of "
          f"{len(homes)} homes")
    return 0


def _cmd_map_session(args: argparse.Namespace) -> int:
    from spcomapgan.commands.map_session import map_session  # lazy

    if args.seed < 0:
        raise ValueError(f"--seed: expected an integer >= 0, got {args.seed}")
    infer_cfg, session_cfg = _session_config(args)
    if args.taught_home and args.profile not in (None, "taught"):
        raise ValueError(f"--taught-home is --profile taught: it contradicts --profile {args.profile}")
    if args.taught_home or args.profile is not None:
        session_cfg["profile"] = "taught" if args.taught_home else args.profile
    keepout = _keepout_classes(args.keepout, args.checkpoint)  # checked before the run
    smap = map_session(args.session_dir, args.map, args.checkpoint, args.out, method=args.method,
                       trials=args.trials, seed=args.seed, infer_cfg=infer_cfg, session_cfg=session_cfg,
                       show_progress=not args.quiet, keepout=keepout, teach=args.teach)
    m = smap.meta
    print(f"mapped {m['session']} on {m['map']} with {m['method']} (trials {m['trials']}, seed {m['seed']}): "
          f"{m['images']['total'] - m['images']['dropped']} images, "
          f"{m['utterances']['total'] - m['utterances']['dropped']} utterances, {m['vocabulary_size']} words; "
          f"grid {m['grid']['grid_size']}x{m['grid']['grid_size']} at {m['grid']['cell_m']:.3f} m per cell; "
          f"{m['profile']['profile']} settings ({m['profile']['why']}); {m['total_seconds']:.1f} s -> {args.out}")
    if keepout is not None:
        _report_keepout(args.out, smap, keepout)
    return 0


def _taught_home_config(args: argparse.Namespace, session_cfg):
    """The node's settings: with ``--taught-home`` or ``session.profile: taught`` the session settings
    with ``session.taught_homes`` over them (as map-session uses them on a taught-home folder:
    docs/robots.md#which-settings-map-a-session); else, ``auto`` included (a live session has no
    utterances to judge at the start), the session settings."""
    if not (args.taught_home or session_cfg.get("profile") == "taught"):
        return session_cfg
    from spcomapgan.sessions.taught_homes import taught_settings  # lazy

    return taught_settings(session_cfg)


def _keepout_classes(text: str | None, checkpoint: Path) -> list[str] | None:
    """``--keepout`` of map-session: the class names, checked against the checkpoint's classes."""
    if text is None:
        return None
    from spcomapgan.completion.checkpoint_reader import load_session_generator  # lazy
    from spcomapgan.ros.nav2 import keepout_indices, parse_classes  # lazy

    names = parse_classes(text)
    keepout_indices(names, load_session_generator(checkpoint)[1]["class_names"])
    return names


def _report_keepout(out_dir: Path, smap, names: list[str]) -> None:
    """What map-session wrote for ``--keepout``, and the classes the map does not show."""
    from spcomapgan.ros.nav2 import KEEPOUT_NAME  # lazy

    labels = smap.labels
    for name in names:
        k = [c.lower() for c in smap.class_names].index(name.lower())
        if not (labels == k).any():
            print(f"note: --keepout {name}: the map has no pixel of this class", file=sys.stderr)
    print(f"wrote {out_dir / KEEPOUT_NAME} (keep-out: {', '.join(names)})")


def _cmd_export(args: argparse.Namespace) -> int:
    from spcomapgan.ros.nav2 import export, parse_classes  # lazy

    names = None if args.keepout is None else parse_classes(args.keepout)
    smap, paths = export(args.out_dir, names)
    n_regions = len(smap.regions()[1])
    print(f"wrote {paths[0]} ({n_regions} regions), {paths[1]}" + ("" if names is None else f", {paths[3]} "
          f"(keep-out: {', '.join(names)})"))
    return 0


def _read_positions(path: Path):
    """``(N, 2)`` positions of a CSV with columns x, y (others ignored); errors name the file's line."""
    xy, _, lines = read_point_rows(path, [], "--positions", "the header must name x and y, in metres")
    return xy, lines


def _cmd_query(args: argparse.Namespace) -> int:
    from spcomapgan.sessions.query import ask_positions, where_word  # lazy (no torch / scikit-learn)
    from spcomapgan.sessions.semantic_map import SemanticMap  # lazy

    if sum(q is not None for q in (args.positions, args.where, args.ask)) != 1:
        raise ValueError("query: give exactly one of --positions POSITIONS_CSV, --where WORD or --ask N")
    if args.among is not None and args.positions is None:
        raise ValueError("query: --among goes with --positions (it chooses the answer at each position)")
    if args.spread is not None and args.ask is None:
        raise ValueError("query: --spread goes with --ask (how far apart the positions to ask lie)")
    if args.ask is not None:
        smap = SemanticMap.load(args.out_dir)
        rows = ask_positions(smap, args.ask, *([] if args.spread is None else [args.spread]))
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(["x", "y", "place_name", "entropy", "heard_m"])
        for r in rows:
            w.writerow([f"{r['x']:.6g}", f"{r['y']:.6g}", r["place_name"], f"{r['entropy']:.4f}",
                        f"{r['heard_m']:.3f}" if math.isfinite(r["heard_m"]) else ""])
        if len(rows) < args.ask:
            print(f"note: {len(rows)} of {args.ask} position(s): no other cell lies that far from every hearing "
                  "and earlier position", file=sys.stderr)
        return 0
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
    among = None if args.among is None else [w for item in args.among for w in item.split(",") if w.strip()]
    n_words = len(smap.vocabulary) if among is None else max(1, smap.asked_columns(among)[0].size)
    top = min(5, n_words) if args.top is None else args.top
    where = lambda i: f"{args.positions} row {lines[i]}"  # noqa: E731
    _, n_snapped = smap.cells_at(xy, where=where)
    names, answers = smap.answers_at(xy, top, where=where, among=among)
    heard, heard_m = smap.provenance_at(xy, among=among)
    if n_snapped:
        print(f"note: {n_snapped} position(s) lie on no labelled pixel (wall, unknown or outside the home) "
              "and were answered from the nearest labelled pixel", file=sys.stderr)
    w = csv.writer(sys.stdout, lineterminator="\n")
    header = ["x", "y", "place_name", "answer_from", "heard_m"]
    for i in range(1, top + 1):
        header += [f"word_{i}", f"p_{i}"]
    w.writerow(header)
    for (x, y), name, ans, h, m in zip(xy, names, answers, heard, heard_m):
        row = [f"{x:.6g}", f"{y:.6g}", name, "heard" if h else "map", f"{m:.3f}" if math.isfinite(m) else ""]
        for word, p in ans:
            row += [word, f"{p:.6f}"]
        w.writerow(row)
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from spcomapgan.commands import evaluate  # lazy

    cfg = evaluate.evaluation_config(_conf_dir(args.conf), args.source, args.override or [])
    if args.out is not None:
        evaluate.check_evaluation_out(args.out)  # before the scoring, not after
    result = evaluate.evaluate_checkpoint(args.checkpoint, args.plans, args.source, cfg, split=args.split,
                                          name=args.name, progress=not args.quiet)
    sys.stdout.write(evaluate.markdown(result))
    r = result.record
    where = ""
    if args.out is not None:
        evaluate.write_evaluation(args.out, result)
        where = f" -> {args.out}"
    print(f"scored {r['method']} beside nn, nn_wall on {r['plans_scored']} {r['source']} plans of {r['plans']} "
          f"(split {r['split']}; {r['plans_skipped']} skipped){where}")
    return 0


def _cmd_complete(args: argparse.Namespace) -> int:
    from spcomapgan.commands.complete import describe, run_complete  # lazy

    cfg = compose_cached(_conf_dir(args.conf), args.override or [])
    cmap = run_complete(args.checkpoint, args.map, args.labels, args.out, session_cfg=cfg["session"])
    if cmap.meta["n_snapped"]:
        print(f"note: {cmap.meta['n_snapped']} labelled point(s) lie on no free grid cell (wall or unknown) and were "
              f"moved to the nearest free cell within {cmap.meta['session_config']['snap_radius_m']:g} m",
              file=sys.stderr)
    print(describe(cmap, args.out))
    return 0


def _cmd_import_bag(args: argparse.Namespace) -> int:
    from spcomapgan.ros.bags import ImportOptions, import_bags  # lazy

    t0 = time.perf_counter()
    opts = ImportOptions(map_topic=args.map_topic, map_yaml=args.map, pose_topic=args.pose_topic,
                         frames=tuple(args.frames), image_topic=args.image_topic, scene_cnn=args.scene_cnn,
                         scene_cnn_arch=args.scene_cnn_arch, features_topic=args.features_topic,
                         words_topic=args.words_topic, image_every=args.image_every, min_move=args.min_move,
                         clock=args.clock, clock_tolerance=args.clock_tolerance,
                         pose_tolerance=args.pose_tolerance, drop_unposed=args.drop_unposed)
    meta = import_bags(args.bags, args.out, opts, show_progress=not args.quiet)
    for t in meta["trials"]:
        im, ut = t["images"], t["utterances"]
        dropped = im["dropped_before_first_pose"] + im["dropped_after_last_pose"]
        dropped_w = ut["dropped_before_first_pose"] + ut["dropped_after_last_pose"]
        notes = (f"; dropped unposed: {dropped} image rows, {dropped_w} utterances" if dropped + dropped_w else "")
        print(f"trial {t['trial']} {t['bag']} ({t['storage']}, {t['duration_s']:.1f} s): {im['kept']} image rows "
              f"of {im['messages']} messages ({im['thinned']} thinned), {ut['kept']} utterances, "
              f"{t['poses']['samples']} poses ({t['poses']['source']}){notes}")
    f, m = meta["features"], meta["map"]
    where = (f"{m['width']}x{m['height']} at {m['resolution']:.3f} m from {m['topic']}" if m["source"] == "topic"
             else f"copied from {m['path']}")
    print(f"imported {len(meta['trials'])} bag(s): {meta['counts']['images']} image rows (K={f['length']} features "
          f"from {f['topic']}{' via the scene CNN' if f['source'] == 'scene_cnn' else ''}), "
          f"{meta['counts']['utterances']} utterances; map {where}; {time.perf_counter() - t0:.1f} s -> {args.out}")
    return 0


def _cmd_ros2(args: argparse.Namespace) -> int:
    from spcomapgan.commands.ros2 import load_node_module, run_ros2  # lazy: rclpy

    node = load_node_module()
    infer_cfg, session_cfg = _session_config(args)
    session_cfg = _taught_home_config(args, session_cfg)
    keepout = None
    if args.keepout is not None:
        from spcomapgan.ros.nav2 import parse_classes  # lazy

        keepout = tuple(parse_classes(args.keepout))
    fields = {f.name for f in dataclasses.fields(node.NodeOptions)} - {"keepout"}
    opts = node.NodeOptions(keepout=keepout, **{name: getattr(args, name) for name in fields})
    ros_args = ["--ros-args", *args.ros_args] if args.ros_args else None
    meta, smap = run_ros2(opts, infer_cfg, session_cfg, args.out, ros_args)
    c = meta["counts"]
    unused = sum(meta["unused"].values())
    print(f"saved {c['images']} image rows and {c['utterances']} utterances to {args.session_out}"
          + (f" ({unused} messages not mapped: unused.jsonl)" if unused else "")
          + ("" if args.out is None or smap is None else f"; the last map to {args.out}"))
    return 0


def _sampler_name(value: str) -> str:
    """``--method``: a sampler of the registry (checked only when map-session runs; the registry imports no torch)."""
    from spcomapgan.concepts.registry import SAMPLERS  # lazy

    if value not in SAMPLERS:
        raise argparse.ArgumentTypeError(f"invalid choice: {value!r} (choose from "
                                         f"{', '.join(map(repr, SAMPLERS))})")
    return value


def _config_options(p: argparse.ArgumentParser, override_help: str) -> None:
    """``--conf`` and the repeatable ``-o KEY=VALUE`` of the commands that compose ``conf/``."""
    p.add_argument("--conf", type=Path, default=None, help="config directory (default: ./conf or the project's)")
    p.add_argument("-o", "--override", action="append", metavar="KEY=VALUE", help=override_help)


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
    p.add_argument("session_dir", type=Path,
                   help="session folder (SpCoMapping layout, observations.csv, or a taught home: position/, name/)")
    p.add_argument("--map", default=None, type=Path,
                   help="ROS map_server yaml of the home (required but for a taught home, which has its own)")
    p.add_argument("--teach", default=None, metavar="SPEC",
                   help="a taught home's taught positions: all (default), random:<fraction> (drawn with --seed) "
                        "or first:<fraction> (in the data set's visiting order)")
    p.add_argument("--trials", type=int, nargs="+", default=None, help="trials to use (default: all)")
    p.add_argument("--checkpoint", required=True, type=Path, help="generator checkpoint (data/models/<m>/generator.pt)")
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--method", default="spcomapgan", type=_sampler_name,
                   help="inference method: a sampler, with the hyperparameters of infer.<method> (default: spcomapgan)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    p.add_argument("--aliases", type=Path, default=None,
                   help="YAML class -> [words] (default: session.aliases of the config, the SIGVerse file)")
    _config_options(p, "Hydra override, e.g. -o infer.spcomapgan.n_cycles=20 (repeatable)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--keepout", default=None, metavar="CLASSES",
                   help="also write keepout_mask.yaml/.png, a Nav2 keep-out filter mask of these classes "
                        "(comma-separated class names of the checkpoint, e.g. toilet,bathroom)")
    p.add_argument("--profile", default=None, choices=("auto", "session", "taught"),  # taught_homes.PROFILES
                   help="which settings map the session (default: session.profile, auto): session (chosen on "
                        "tours), taught (session.taught_homes, chosen on taught homes), or auto: taught for a "
                        "taught-home folder and for a session whose utterances are place names (a teaching)")
    p.add_argument("--taught-home", action="store_true", help="the same as --profile taught")
    p.add_argument("--arrangement", type=Path, default=None,
                   help="YAML arrangement prior of cell naming, from fit-arrangement (default: session.arrangement "
                        "of the config, fitted on the shared SIGVerse 3LDK homes)")
    p.set_defaults(func=_cmd_map_session)

    p = sub.add_parser("fit-arrangement", help="fit the arrangement prior of cell naming on taught homes",
                       description="Count, over taught-home folders, how far apart positions of each pair of room "
                                   "names lie (docs/method.md#arrangement-prior); write the prior as YAML.")
    p.add_argument("homes", nargs="+", type=Path, help="taught-home folders (position/, name/, map/)")
    p.add_argument("--out", required=True, type=Path, help="output YAML (e.g. conf/session/arrangement/mine.yaml)")
    p.add_argument("--bin-m", type=float, default=0.5, help="distance bin width, metres (default: 0.5)")
    p.add_argument("--bins", type=int, default=24, help="distance bins, the last open-ended (default: 24)")
    p.add_argument("--smoothing-per-home", type=float, default=3.0,
                   help="pseudo-count per bin and home (default: 3, chosen on the shared homes)")
    p.set_defaults(func=_cmd_fit_arrangement)

    p = sub.add_parser("query", help="ask a mapped session: words at positions, or where a word is")
    p.add_argument("out_dir", type=Path, help="an OUT_DIR written by map-session")
    p.add_argument("--positions", type=Path, default=None, help="CSV with columns x,y (metres, map frame)")
    p.add_argument("--top", type=int, default=None, help="words per position (default 5, at most the vocabulary)")
    p.add_argument("--among", nargs="+", default=None, metavar="NAME",
                   help="answer which of these place names (space- or comma-separated): place_name is one of "
                        "them and the words listed are only these, their probabilities normalised over them")
    p.add_argument("--where", default=None, metavar="WORD", help="write OUT_DIR/where_<WORD>.png and print its regions")
    p.add_argument("--ask", type=int, default=None, metavar="N",
                   help="where to ask a person for the place name next: N positions where the map is least sure, "
                        "each far from every place name heard and from each other (CSV x,y,place_name,entropy,heard_m)")
    p.add_argument("--spread", type=float, default=None, metavar="M",
                   help="with --ask: metres between the positions and from every hearing (default 1.5)")
    p.set_defaults(func=_cmd_query)

    p = sub.add_parser(
        "import-bag", help="turn ROS 1 / ROS 2 bags into a session folder for map-session",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Read ROS 1 bags (.bag) and ROS 2 bags (a folder with metadata.yaml, or a .db3 / .mcap\n"
                    "file; sqlite3 or MCAP storage) without a ROS install; bag k is trial k. Writes SESSION_DIR:\n"
                    "observations.csv + features.npy (the format map-session reads), map.yaml + map.pgm,\n"
                    "session.json.",
        epilog="time stamps: a message's header.stamp where it has one (poses, tf, images), else the bag's\n"
               "  receive time (words, feature rows); --clock receive uses the receive time for all.\n"
               "positions: each image / feature row and each utterance gets the robot's x, y interpolated\n"
               "  linearly between the poses around its stamp.\n"
               "unposed rows: a row stamped at most --pose-tolerance before the first or after the last pose\n"
               "  gets that end pose; one further out is an error (exit 2); --drop-unposed drops such rows\n"
               "  instead and counts them in session.json.\n"
               "SESSION_DIR is built in a temporary sibling folder and renamed into place; an existing\n"
               "  non-empty folder is refused unless it is an earlier import-bag output (replaced whole).")
    p.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="bags in trial order (trial k = k-th bag)")
    p.add_argument("--out", required=True, type=Path, metavar="SESSION_DIR", help="session folder to write")
    p.add_argument("--map-topic", default="/map", metavar="TOPIC",
                   help="nav_msgs/msg/OccupancyGrid; the last message of the last bag that has one is written as "
                        "map.yaml + map.pgm (default: /map)")
    p.add_argument("--map", type=Path, default=None, metavar="MAP.yaml",
                   help="use this ROS map_server map instead (copied into SESSION_DIR; --map-topic is not read)")
    p.add_argument("--pose-topic", default="/amcl_pose", metavar="TOPIC",
                   help="robot poses in the map frame: geometry_msgs/msg/PoseWithCovarianceStamped, PoseStamped or "
                        "nav_msgs/msg/Odometry; or 'tf' for the --frames chain of /tf and /tf_static "
                        "(default: /amcl_pose)")
    p.add_argument("--frames", nargs=2, default=["map", "base_link"], metavar=("MAP", "ROBOT"),
                   help="with --pose-topic tf: the map frame and the robot frame (default: map base_link)")
    p.add_argument("--image-topic", default=None, metavar="TOPIC",
                   help="sensor_msgs/msg/Image (8-bit encodings) or CompressedImage, turned into features by "
                        "--scene-cnn")
    p.add_argument("--scene-cnn", type=Path, default=None, metavar="WEIGHTS",
                   help="scene-classification CNN weights (.pth / .pth.tar, e.g. resnet18_places365.pth.tar); "
                        "features = its softmax")
    p.add_argument("--scene-cnn-arch", default="auto", choices=("auto", "resnet18", "alexnet"),
                   help="the CNN's architecture (default auto: from the weights' layer names)")
    p.add_argument("--features-topic", default=None, metavar="TOPIC",
                   help="std_msgs/msg/Float32MultiArray (or Float64MultiArray): precomputed place-classifier outputs, "
                        "one row per message (instead of --image-topic)")
    p.add_argument("--words-topic", default="/words", metavar="TOPIC",
                   help="std_msgs/msg/String, one utterance per message (default: /words)")
    p.add_argument("--image-every", type=float, default=0.0, metavar="SECONDS",
                   help="keep an image / feature row only this long after the last kept one (default 0: all)")
    p.add_argument("--min-move", type=float, default=0.0, metavar="METRES",
                   help="keep an image / feature row only this far from the last kept one (default 0: all)")
    p.add_argument("--clock", default="header", choices=("header", "receive"),
                   help="header: header.stamp where a message has one, else the receive time (default); "
                        "receive: the bag's receive time for every message")
    p.add_argument("--clock-tolerance", type=float, default=0.5, metavar="SECONDS",
                   help="a stamp this much older than the newest before it on its topic is a clock jump, an error "
                        "(default 0.5); smaller disorder is sorted")
    p.add_argument("--pose-tolerance", type=float, default=0.05, metavar="SECONDS",
                   help="a row stamped at most this long before the first / after the last pose takes that end "
                        "pose (a classifier's rows lag their images; counted in session.json); further out is an "
                        "error unless --drop-unposed (default 0.05; 0: none)")
    p.add_argument("--drop-unposed", action="store_true",
                   help="drop rows stamped more than --pose-tolerance before the first / after the last pose "
                        "(counted) instead of failing")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_import_bag)

    p = sub.add_parser(
        "ros2", help="a ROS 2 node that maps while the robot drives and answers where a word is",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Subscribe to the map, the robot's pose, words and image features (or images through the\n"
                    "scene CNN); refit the semantic map when words arrive; publish it on /semantic_map\n"
                    "(OccupancyGrid), /semantic_regions (MarkerArray), /semantic_zones (and /keepout_mask);\n"
                    "answer /where (String) with /goal_pose (PoseStamped) and /where/reply; save the session\n"
                    "on shutdown and on the ~/save_session service (std_srvs/Trigger). Needs the [ros2] extra.",
        epilog="positions: each word / feature row gets the robot's x, y interpolated between the poses\n"
               "  around its stamp (import-bag's rule; --pose-tolerance at the ends of the track).\n"
               "stamps: poses and images header.stamp; words and feature rows their receive time.\n"
               "map-session on --session-out reproduces the node's last map.")
    p.add_argument("--checkpoint", required=True, type=Path, help="generator checkpoint (data/models/<m>/generator.pt)")
    p.add_argument("--session-out", type=Path, default=Path("ros2_session"), metavar="SESSION_DIR",
                   help="session folder written on shutdown and on ~/save_session (default: ros2_session)")
    p.add_argument("--out", type=Path, default=None, metavar="OUT_DIR",
                   help="also write map-session's outputs of the last map here on shutdown")
    p.add_argument("--map-topic", default="/map", metavar="TOPIC", help="nav_msgs/OccupancyGrid (default: /map)")
    p.add_argument("--pose-topic", default="/amcl_pose", metavar="TOPIC",
                   help="PoseWithCovarianceStamped, PoseStamped or Odometry in the map frame (default: /amcl_pose)")
    p.add_argument("--pose-type", default="auto", metavar="TYPE",
                   help="the pose topic's message type (default auto: from its publisher)")
    p.add_argument("--words-topic", default="/words", metavar="TOPIC",
                   help="std_msgs/String, one utterance per message (default: /words)")
    p.add_argument("--features-topic", default=None, metavar="TOPIC",
                   help="Float32MultiArray / Float64MultiArray, one row of place-classifier outputs per message")
    p.add_argument("--features-type", default="auto", metavar="TYPE", help="its message type (default auto)")
    p.add_argument("--image-topic", default=None, metavar="TOPIC",
                   help="sensor_msgs Image or CompressedImage, classified by --scene-cnn (instead of --features-topic)")
    p.add_argument("--image-type", default="auto", metavar="TYPE", help="its message type (default auto)")
    p.add_argument("--scene-cnn", type=Path, default=None, metavar="WEIGHTS", help="scene CNN weights for --image-topic")
    p.add_argument("--scene-cnn-arch", default="auto", choices=("auto", "resnet18", "alexnet"),
                   help="the CNN's architecture (default auto)")
    for flag, default, what in (
            ("--semantic-map-topic", "/semantic_map", "the class map (also <topic>/legend and <topic>/info)"),
            ("--regions-topic", "/semantic_regions", "region outlines and labels"),
            ("--zones-topic", "/semantic_zones", "the Nav2 zone mask"),
            ("--keepout-topic", "/keepout_mask", "the keep-out mask of --keepout"),
            ("--where-topic", "/where", "questions, std_msgs/String"),
            ("--goal-topic", "/goal_pose", "goals, geometry_msgs/PoseStamped (what RViz and Nav2 use)"),
            ("--reply-topic", "/where/reply", "answers as JSON, std_msgs/String")):
        p.add_argument(flag, default=default, metavar="TOPIC", help=f"{what} (default {default})")
    p.add_argument("--keepout", default=None, metavar="CLASSES",
                   help="publish a Nav2 keep-out mask of these classes (comma-separated), on --keepout-topic")
    p.add_argument("--pose-tolerance", type=float, default=0.05, metavar="SECONDS",
                   help="an observation this close before the first / after the last pose takes that pose "
                        "(default 0.05); later ones wait for the next pose")
    p.add_argument("--refit-workers", type=int, default=2, metavar="N",
                   help="processes that refit the map (default 2: a refit for new words starts while the last "
                        "one runs; 1: one thread of the node)")
    p.add_argument("--method", default="spcomapgan", type=_sampler_name, help="inference method (default: spcomapgan)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    p.add_argument("--aliases", type=Path, default=None, help="YAML class -> [words] (as for map-session)")
    p.add_argument("--taught-home", action="store_true",
                   help="map with the taught-homes settings (session.taught_homes), as map-session does for a "
                        "taught-home folder: a home where a person names places as the robot stands in them")
    p.add_argument("--node-name", default="spcomapgan", help="the ROS node name (default: spcomapgan)")
    _config_options(p, "Hydra override, e.g. -o infer.spcomapgan.n_cycles=20 (repeatable)")
    p.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None,
                   help="the rest goes to rclpy (e.g. --ros-args -p use_sim_time:=true)")
    p.set_defaults(func=_cmd_ros2)

    p = sub.add_parser("export", help="write the Nav2 navigation layer of a map-session output folder",
                       description="Write semantic_regions.yaml (region polygons, classes, words) and the zone mask "
                                   "zone_mask.yaml/.png, and with --keepout the keep-out mask keepout_mask.yaml/.png, "
                                   "from OUT_DIR/semantic_map.npz written by map-session (map-session writes the first "
                                   "two itself).")
    p.add_argument("out_dir", type=Path, help="an OUT_DIR written by map-session")
    p.add_argument("--keepout", default=None, metavar="CLASSES",
                   help="comma-separated class names whose pixels the keep-out mask makes lethal, e.g. toilet,bathroom")
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("evaluate", help="score a trained generator beside NN and wall-aware NN on a folder of plans",
                       description="Read, validate and rasterise the plans of a folder as the pipeline does, build "
                                   "the inference-model table's test conditions and print the table (paper Table III) "
                                   "of the checkpoint beside NN and wall-aware NN.")
    p.add_argument("--checkpoint", required=True, type=Path, help="generator checkpoint (data/models/<m>/generator.pt)")
    p.add_argument("--plans", required=True, type=Path, help="folder of plan files (the source's layout)")
    p.add_argument("--source", required=True, metavar="SOURCE",
                   help="plan format: homes_r2v or houseexpo (composes plans=SOURCE: its reader, classes, split)")
    p.add_argument("--split", default="all", choices=("all", "test", "val", "train"),
                   help="all: every plan of the folder (default); test/val/train: the plans stage's hash split "
                        "(--split test on the pipeline's folder reproduces its table)")
    p.add_argument("--out", type=Path, default=None,
                   help="write table.md, table.csv, per_plan.csv, metrics.json, examples.png, skipped.csv, "
                        "evaluate.json here (default: only print the table)")
    p.add_argument("--name", default=None, help="the checkpoint's row id (default: its folder's name, e.g. unet)")
    _config_options(p, "Hydra override after plans=SOURCE, e.g. -o plans.splits.test=100 (repeatable)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("complete", help="complete one occupancy map from a few labelled points",
                       description="Crop and resample the map to the checkpoint's grid as map-session does, label "
                                   "the cells of the points, complete the map with the generator and write the "
                                   "semantic map (figures, npz, ROS map_server layer) to OUT_DIR.")
    p.add_argument("--checkpoint", required=True, type=Path, help="generator checkpoint (data/models/<m>/generator.pt)")
    p.add_argument("--map", required=True, type=Path, help="ROS map_server yaml of the home")
    p.add_argument("--labels", required=True, type=Path,
                   help="CSV with columns x, y (metres, map frame) and class (a class name of the checkpoint)")
    p.add_argument("--out", required=True, type=Path, help="output folder")
    _config_options(p, "Hydra override, e.g. -o session.snap_radius_m=1.0 (repeatable)")
    p.set_defaults(func=_cmd_complete)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    warnings.simplefilter("default")
    one_line_warnings(f"spcomapgan {args.command}")
    try:
        return int(args.func(args) or 0)
    except _USER_ERRORS as exc:
        print(f"spcomapgan {args.command}: error: {_error_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno not in _USER_ERRNOS:
            raise
        print(f"spcomapgan {args.command}: error: {_error_line(exc)}", file=sys.stderr)
        return 2


def _error_line(exc: BaseException) -> str:
    """The one line printed for a user error: its message (an OSError's file and reason), line breaks joined."""
    if isinstance(exc, KeyError) and exc.args:
        text = str(exc.args[0])
    elif isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        where = str(exc.filename) + (f" -> {exc.filename2}" if exc.filename2 is not None else "")
        text = f"{where}: {exc.strerror[:1].lower()}{exc.strerror[1:]}"  # e.g. "out/x: permission denied"
    else:
        text = str(exc)
    return "; ".join(line.strip() for line in text.splitlines() if line.strip()) or type(exc).__name__


if __name__ == "__main__":
    raise SystemExit(main())
