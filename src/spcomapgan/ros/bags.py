"""``spcomapgan import-bag``: ROS 1 and ROS 2 bags -> a recorded session that ``map-session`` reads.

Read with the pure-Python ``rosbags`` library (no ROS install): ROS 1 ``.bag`` files, ROS 2 bags
(a folder with ``metadata.yaml``, or a bare ``.db3`` / ``.mcap`` file) in sqlite3 or MCAP storage.
Bag k of the list is trial k. Per bag, messages of these topics are read (names are options):

* map (``--map-topic``, default ``/map``): ``nav_msgs/msg/OccupancyGrid``; the last message of the
  last bag that has one (or ``--map MAP.yaml`` instead, copied as given);
* poses (``--pose-topic``, default ``/amcl_pose``): ``geometry_msgs/msg/PoseWithCovarianceStamped``,
  ``PoseStamped`` or ``nav_msgs/msg/Odometry``, stamp = header; or ``tf``: the ``--frames MAP ROBOT``
  chain of ``/tf`` + ``/tf_static`` (``tf2_msgs/msg/TFMessage``), stamp = each transform's header;
* images (``--image-topic``): ``sensor_msgs/msg/Image`` (8-bit encodings) or ``CompressedImage``,
  stamp = header, turned into features by the scene CNN of ``--scene-cnn``; or feature rows
  (``--features-topic``): ``std_msgs/msg/Float32MultiArray`` / ``Float64MultiArray``, one row of K
  place-classifier outputs per message (layout ignored), stamp = receive time;
* words (``--words-topic``, default ``/words``): ``std_msgs/msg/String``, one utterance per
  message (white space collapsed; empty ones counted and skipped), stamp = receive time.

Stamps: ``header.stamp`` where the message has a header, else the bag's receive time (the
``--clock receive`` option uses the receive time for every message). Every image / feature row
and every utterance gets the robot position interpolated linearly in x, y at its stamp
(:meth:`spcomapgan.ros.bag_tracks.Track.locate`). A row stamped at most ``--pose-tolerance``
(default 0.05 s) before the first or after the last pose gets that end pose (counted:
``session.json``'s ``end_pose_within_tolerance``); one further out is an **error** naming the bag,
topic and stamp; ``--drop-unposed`` drops such rows instead and counts them (``session.json``:
``dropped_before_first_pose`` / ``dropped_after_last_pose``). ``--image-every`` /
``--min-move`` thin the image / feature rows of each trial
(:func:`~spcomapgan.ros.bag_tracks.thin_rows`); utterances are never thinned.

Output, built in a temporary sibling folder and renamed into place (an existing non-empty
SESSION_DIR is refused unless its ``session.json`` marks it as import-bag output; it is then
replaced whole): ``observations.csv`` + ``features.npy``
(:func:`spcomapgan.sessions.session.write_csv_session`), ``map.yaml`` + ``map.pgm`` (or the
given map's image), ``session.json`` (per trial: bag, storage, time span, message and row counts;
topics, message types, options). Bad input raises :class:`BagError` (``ValueError``) or
``FileNotFoundError`` with one line naming the bag, the topic and the stamp.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rosbags.highlevel import AnyReaderError
from tqdm import tqdm

from spcomapgan.core import io
from spcomapgan.sessions.files import file_sha256
from spcomapgan.ros.bag_messages import (
    FEATURE_TYPES,
    IMAGE_TYPES,
    MAP_TYPES,
    POSE_TYPES,
    TF_STATIC_TOPIC,
    TF_TOPIC,
    TF_TYPES,
    WORD_TYPES,
    copy_map,
    frame_name,
    grid_image,
    open_bag,
    position_of,
    stamp_of,
    topic_name,
    unit_quaternion,
)
from spcomapgan.ros.bag_tracks import (
    NS,
    BagError,
    TfEdge,
    Track,
    check_clock,
    format_stamp,
    tf_track,
    thin_rows,
)
from spcomapgan.ros.mapserver import read_map, write_map
from spcomapgan.sessions.session import Origin, Session, write_csv_session
from spcomapgan.sessions.outdir import check_out_dir, owned_dir

__all__ = ["MARKER", "BagError", "ImportOptions", "import_bags"]

MARKER = "spcomapgan import-bag"  # session.json "created_by": an import-bag output may be replaced
FORMAT_VERSION = 1
SCENE_CNN_ARCHS = ("resnet18", "alexnet")  # spcomapgan.observe.scene_cnn.ARCHS (torch is imported only for images)


@dataclass(frozen=True)
class ImportOptions:
    """What to read (topic names, see the module docstring) and how (seconds, metres)."""

    map_topic: str = "/map"
    map_yaml: Path | None = None  # given: copied into the session, map_topic is not read
    pose_topic: str = "/amcl_pose"  # or "tf": the frames chain of /tf and /tf_static
    frames: tuple[str, str] = ("map", "base_link")
    image_topic: str | None = None
    scene_cnn: Path | None = None  # weights for the image topic (scene_cnn.load_scene_cnn)
    scene_cnn_arch: str = "auto"  # auto: resnet18 if the weights have fc.weight, alexnet if classifier.6.weight
    features_topic: str | None = None
    words_topic: str = "/words"
    image_every: float = 0.0  # s between kept image / feature rows
    min_move: float = 0.0  # m between kept image / feature rows
    clock: str = "header"  # or "receive"
    clock_tolerance: float = 0.5  # s a stamp may lie behind the newest one on its topic
    # s a row may lie before the first / after the last pose and still take that end pose. 0.05:
    # a place classifier's row is stamped when it is published, a frame or a few after its image
    # (33 ms a frame at 30 Hz), so a bag's last rows often follow its last pose by tens of ms;
    # in 0.05 s a robot at 0.5 m/s moves 2.5 cm, well inside a map cell
    pose_tolerance: float = 0.05
    drop_unposed: bool = False
    batch_size: int = 16

    def check(self) -> None:
        for name in ("image_every", "min_move", "clock_tolerance", "pose_tolerance"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
                raise ValueError(f"--{name.replace('_', '-')}: expected a finite number >= 0, got {v!r}")
        if self.clock not in ("header", "receive"):
            raise ValueError(f"--clock: expected header or receive, got {self.clock!r}")
        if (self.features_topic is None) == (self.image_topic is None):
            raise ValueError("give exactly one source of image features: --features-topic TOPIC, or "
                             "--image-topic TOPIC with --scene-cnn WEIGHTS")
        if self.image_topic is not None and self.scene_cnn is None:
            raise ValueError(f"--image-topic {self.image_topic}: needs --scene-cnn WEIGHTS (the scene CNN that turns "
                             "images into features)")
        if self.scene_cnn is not None and self.image_topic is None:
            raise ValueError("--scene-cnn: only used with --image-topic (features come from --features-topic)")
        if self.scene_cnn_arch not in ("auto", *SCENE_CNN_ARCHS):
            raise ValueError(f"--scene-cnn-arch: expected auto or one of {SCENE_CNN_ARCHS}, got "
                             f"{self.scene_cnn_arch!r}")
        if len(self.frames) != 2 or not all(str(f).strip("/") for f in self.frames):
            raise ValueError(f"--frames: expected two frame names MAP ROBOT, got {list(self.frames)}")
        if isinstance(self.batch_size, bool) or not isinstance(self.batch_size, int) or self.batch_size < 1:
            raise ValueError(f"batch_size: expected a positive integer, got {self.batch_size!r}")


# --------------------------------------------------------------------------- reading one bag


@dataclass(eq=False)
class _Rows:
    """Messages of one role in arrival order: their stamps (int ns) and payloads."""

    stamps: list[int] = field(default_factory=list)
    values: list[Any] = field(default_factory=list)


@dataclass(eq=False)
class _Bag:
    """What pass 1 read from one bag (see :func:`_read_bag`)."""

    path: Path
    trial: int
    storage: str
    start: int
    end: int
    topics: dict[str, tuple[str, str]]  # role -> (topic, message type)
    counts: dict[str, int]  # topic -> messages read
    track: Track | None = None
    pose_frames: list[str] = field(default_factory=list)
    rows: _Rows = field(default_factory=_Rows)  # features: (K,) arrays; images: None
    words: _Rows = field(default_factory=_Rows)
    map_msg: Any = None
    map_stamp: int | None = None
    empty_words: int = 0


def _storage(path: Path) -> str:
    if path.suffix == ".bag":
        return "rosbag1"
    if path.is_dir():
        try:
            meta = yaml.safe_load((path / "metadata.yaml").read_text())
            return str(meta["rosbag2_bagfile_information"]["storage_identifier"])
        except (OSError, yaml.YAMLError, KeyError, TypeError):
            return "rosbag2"
    return {".mcap": "mcap", ".db3": "sqlite3"}.get(path.suffix, path.suffix.lstrip("."))


def _listing(topics: dict) -> str:
    return ", ".join(f"{name} ({info.msgtype}, {info.msgcount} msgs)" for name, info in sorted(topics.items())) or "none"


def _read_bag(path: Path, trial: int, opts: ImportOptions, read_map_topic: bool, show_progress: bool) -> _Bag:
    """Pass 1 over one bag: poses / tf, words, feature rows, image stamps, the last map message."""
    reader = open_bag(path)
    try:
        topics = reader.topics
        bag = _Bag(path, trial, _storage(path), 0, 0, {}, {})
        if reader.message_count == 0:
            raise BagError(path, f"empty bag: no messages (topics: {_listing(topics)})")
        bag.start, bag.end = int(reader.start_time), int(reader.end_time) - 1  # rosbags: end = last + 1 ns
        by_name = {topic_name(n): n for n in topics}

        def need(role: str, option: str, name: str, types: tuple[str, ...], required: bool = True):
            found = by_name.get(topic_name(name))
            if found is None:
                if required:
                    raise BagError(path, f"not in the bag ({option}); the bag's topics: {_listing(topics)}", topic_name(name))
                return None
            msgtype = topics[found].msgtype
            if msgtype not in types:
                raise BagError(path, f"message type {msgtype} is not supported for {option} (supported: "
                                     f"{', '.join(types)})", found)
            bag.topics[role] = (found, msgtype)
            return found

        tf_mode = opts.pose_topic.strip().lower() == "tf"
        if tf_mode:
            need("tf", "--pose-topic tf", TF_TOPIC, TF_TYPES)
            need("tf_static", "--pose-topic tf", TF_STATIC_TOPIC, TF_TYPES, required=False)
        else:
            need("pose", "--pose-topic", opts.pose_topic, POSE_TYPES)
        need("words", "--words-topic", opts.words_topic, WORD_TYPES)
        if opts.features_topic is not None:
            need("features", "--features-topic", opts.features_topic, FEATURE_TYPES)
        else:
            need("image", "--image-topic", opts.image_topic, IMAGE_TYPES)
        if read_map_topic:
            need("map", "--map-topic", opts.map_topic, MAP_TYPES, required=False)
        role_of = {name: role for role, (name, _) in bag.topics.items()}
        conns = [c for c in reader.connections if c.topic in role_of]
        total = sum(c.msgcount for c in conns)
        bag.counts = {name: 0 for name in role_of}

        use_header = opts.clock == "header"
        poses, tf = _Rows(), {}
        k_features, last_map = None, None
        with tqdm(total=total, desc=f"trial {trial} {path.name}", unit="msg", disable=not show_progress) as bar:
            for conn, logtime, raw in reader.messages(connections=conns):
                role = role_of[conn.topic]
                bar.update(1)
                bag.counts[conn.topic] += 1
                if role == "image" and not use_header:
                    bag.rows.stamps.append(int(logtime))  # receive time: no need to decode the image now
                    bag.rows.values.append(None)
                    continue
                if role == "map":  # only the last one is used: deserialised after the loop
                    last_map = (conn.msgtype, int(logtime), raw)
                    continue
                try:
                    msg = reader.deserialize(raw, conn.msgtype)
                except AnyReaderError as exc:
                    raise BagError(path, f"cannot deserialize a {conn.msgtype} message ({exc})", conn.topic,
                                   int(logtime), bag.start) from None
                if role in ("tf", "tf_static"):
                    for tr in msg.transforms:
                        stamp = stamp_of(tr, logtime, use_header)
                        if stamp == 0 and role == "tf":
                            raise BagError(path, f"header stamp of {tr.header.frame_id} -> {tr.child_frame_id} is 0 "
                                                 "(the publisher leaves it unset): use --clock receive", conn.topic,
                                           int(logtime), bag.start)
                        key = (frame_name(tr.header.frame_id), frame_name(tr.child_frame_id))
                        t = tr.transform.translation
                        entry = tf.setdefault((role == "tf_static", key), _Rows())
                        entry.stamps.append(stamp)
                        entry.values.append(([float(t.x), float(t.y), float(t.z)],
                                             unit_quaternion(tr.transform.rotation, path, conn.topic, stamp, bag.start)))
                    continue
                stamp = stamp_of(msg, logtime, use_header)
                if stamp == 0:
                    raise BagError(path, "header stamp is 0 (the publisher leaves it unset): use --clock receive",
                                   conn.topic, int(logtime), bag.start)
                if role == "pose":
                    xy = position_of(msg)
                    if not np.all(np.isfinite(xy)):
                        raise BagError(path, f"position {list(xy)} is not finite", conn.topic, stamp, bag.start)
                    poses.stamps.append(stamp)
                    poses.values.append(xy)
                    frame = frame_name(msg.header.frame_id)
                    if frame not in bag.pose_frames:
                        bag.pose_frames.append(frame)
                elif role == "words":
                    text = " ".join(str(msg.data).split())
                    if not text:
                        bag.empty_words += 1
                        continue
                    bag.words.stamps.append(stamp)
                    bag.words.values.append(text)
                elif role == "features":
                    row = np.asarray(msg.data, dtype=np.float64).reshape(-1)
                    if k_features is None:
                        k_features = row.size
                    if row.size != k_features or row.size == 0:
                        raise BagError(path, f"{row.size} values, expected {k_features} (as in the topic's first "
                                             "message; one row of features per message)", conn.topic, stamp, bag.start)
                    if not np.all(np.isfinite(row)) or np.any(row < 0):
                        j = int(np.flatnonzero(~np.isfinite(row) | (row < 0))[0])
                        raise BagError(path, f"value {j + 1} is {row[j]}: features must be finite and >= 0",
                                       conn.topic, stamp, bag.start)
                    bag.rows.stamps.append(stamp)
                    bag.rows.values.append(row)
                else:  # image, header stamp
                    bag.rows.stamps.append(stamp)
                    bag.rows.values.append(None)
        if last_map is not None:
            bag.map_msg, bag.map_stamp = reader.deserialize(last_map[2], last_map[0]), last_map[1]
        bag.track = _pose_track(bag, poses, tf, opts)
        return bag
    finally:
        reader.close()


def _pose_track(bag: _Bag, poses: _Rows, tf: dict, opts: ImportOptions) -> Track:
    """The robot's track of one bag from the pose topic or the tf chain (clock-checked, sorted)."""
    tol = round(opts.clock_tolerance * NS)
    if "pose" in bag.topics:
        topic = bag.topics["pose"][0]
        if not poses.stamps:
            raise BagError(bag.path, "no messages: no robot positions (--pose-topic)", topic)
        order = check_clock(poses.stamps, tol, bag.path, topic, bag.start)
        return Track(np.asarray(poses.stamps, np.int64)[order], np.asarray(poses.values)[order], topic)
    edges: dict[tuple[str, str], TfEdge] = {}
    for (static, key), rows in sorted(tf.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        if static and key in edges:
            continue  # also on /tf: the moving edge wins
        topic = TF_STATIC_TOPIC if static else TF_TOPIC
        stamps = np.asarray(rows.stamps, np.int64)
        order = np.arange(len(stamps)) if static else check_clock(stamps, tol, bag.path, f"{topic} ({key[0]} -> "
                                                                                        f"{key[1]})", bag.start)
        trans = np.asarray([v[0] for v in rows.values])[order]
        rot = np.asarray([v[1] for v in rows.values])[order]
        edges[key] = TfEdge(key[0], key[1], stamps[order], trans, rot, static)
    return tf_track(edges, frame_name(opts.frames[0]), frame_name(opts.frames[1]), bag.path, TF_TOPIC)


# --------------------------------------------------------------------------- placing rows


def _place(bag: _Bag, rows: _Rows, topic: str, opts: ImportOptions) -> dict[str, Any]:
    """Sort ``rows`` by stamp (clock-checked), position them on the track, drop the unposed.

    Rows at most ``--pose-tolerance`` outside the track take its end pose ("end": their count).
    Returns ``{"order": (n,) message indices in stamp order, "stamps": (n,), "xy": (n, 2),
    "keep": (n,) bool, "before": count, "after": count, "end": count}``.
    """
    tol = round(opts.clock_tolerance * NS)
    order = check_clock(rows.stamps, tol, bag.path, topic, bag.start)
    stamps = np.asarray(rows.stamps, np.int64).reshape(-1)[order]
    track = bag.track
    xy, before, after = track.locate(stamps, round(opts.pose_tolerance * NS))
    fix = f"beyond --pose-tolerance (now {opts.pose_tolerance:g} s): raise it, or --drop-unposed drops them"
    if not opts.drop_unposed:
        if before.any():
            s = int(stamps[before][0])
            raise BagError(bag.path, f"{int(before.sum())} message(s) before the first pose ({track.source} starts "
                                     f"{(int(track.times[0]) - s) / NS:.3f} s later, at {format_stamp(track.times[0])} "
                                     f"s); {fix}", topic, s, bag.start)
        if after.any():
            s = int(stamps[after][0])
            raise BagError(bag.path, f"{int(after.sum())} message(s) after the last pose ({track.source} ends "
                                     f"{(s - int(track.times[-1])) / NS:.3f} s earlier, at "
                                     f"{format_stamp(track.times[-1])} s); {fix}", topic, s, bag.start)
    outside = (stamps < track.times[0]) | (stamps > track.times[-1])
    return {"order": order, "stamps": stamps, "xy": xy, "keep": ~(before | after),
            "before": int(before.sum()), "after": int(after.sum()), "end": int((outside & ~(before | after)).sum())}


# --------------------------------------------------------------------------- the import


def _earlier_import(out: Path) -> bool:
    """A folder written by import-bag before the output marker existed: its session.json says so."""
    try:
        return json.loads((out / "session.json").read_text()).get("created_by") == MARKER
    except (OSError, ValueError, AttributeError):
        return False


def _check_out(out: Path) -> None:
    check_out_dir(out, commands=("import-bag",), owned_by=_earlier_import)


def import_bags(bags, out, options: ImportOptions | None = None, show_progress: bool = True) -> dict[str, Any]:
    """Import ``bags`` (trial k = ``bags[k]``) into the session folder ``out``; returns session.json's content.

    Positions are metres in the frame of the pose topic (the map frame for amcl), features
    ``(N, K)`` float64 (a topic's rows, or the scene CNN's softmax), one utterance per String
    message. See the module docstring for stamps, dropping and the output files.
    """
    opts = options or ImportOptions()
    opts.check()
    paths, out = [Path(b) for b in bags], Path(out)
    if not paths:
        raise ValueError("import-bag: give at least one bag")
    _check_out(out)
    for p in paths:
        if not p.exists():
            raise FileNotFoundError(f"{p}: bag not found (a ROS 1 .bag file, or a ROS 2 bag folder, .db3 or .mcap file)")
    if opts.map_yaml is not None:
        read_map(opts.map_yaml)  # validate before any work
    arch, model, n_classes = None, None, None
    if opts.image_topic is not None:
        from spcomapgan.ros import bag_images  # lazy (torch, 2-3 s)

        arch, model, n_classes = bag_images.scene_cnn(opts.scene_cnn, opts.scene_cnn_arch)

    trials, image_parts, word_parts = [], [], []
    map_from: _Bag | None = None
    k_features = n_classes
    for trial, path in enumerate(paths):
        bag = _read_bag(path, trial, opts, opts.map_yaml is None, show_progress)
        if bag.map_msg is not None:
            map_from = bag
        role = "features" if opts.features_topic is not None else "image"
        topic = bag.topics[role][0]
        rows = _place(bag, bag.rows, topic, opts)
        keep_posed = rows["keep"]
        thinned = thin_rows(rows["stamps"][keep_posed], rows["xy"][keep_posed],
                            round(opts.image_every * NS), opts.min_move)
        kept = np.flatnonzero(keep_posed)[thinned]
        if role == "features":
            values = [bag.rows.values[i] for i in rows["order"][kept]]
            if values and k_features is not None and values[0].size != k_features:
                raise BagError(path, f"{values[0].size} values per row, but the earlier bags have {k_features}",
                               topic, int(rows["stamps"][kept[0]]), bag.start)
            k_features = values[0].size if values else k_features
            features = np.asarray(values, dtype=np.float64) if values else np.zeros((0, k_features or 0))
        else:
            features = bag_images.image_features(bag.path, bag.topics["image"], rows["order"][kept], model,
                                                 n_classes, use_header=opts.clock == "header",
                                                 batch_size=opts.batch_size, desc=f"trial {trial} images",
                                                 start=bag.start, show_progress=show_progress)
        image_parts.append((rows["xy"][kept], features, rows["stamps"][kept], trial))
        words = _place(bag, bag.words, bag.topics["words"][0], opts)
        wk = np.flatnonzero(words["keep"])
        word_parts.append((words["xy"][wk], [bag.words.values[i] for i in words["order"][wk]], trial))
        trials.append({
            "trial": trial, "bag": str(path), "storage": bag.storage,
            "start_ns": bag.start, "end_ns": bag.end, "duration_s": round((bag.end - bag.start) / NS, 9),
            "messages": dict(sorted(bag.counts.items())),
            "poses": {"source": bag.track.source, "samples": len(bag.track.times), "frames": bag.pose_frames,
                      "start_ns": int(bag.track.times[0]), "end_ns": int(bag.track.times[-1])},
            "images": {"messages": len(bag.rows.stamps), "dropped_before_first_pose": rows["before"],
                       "dropped_after_last_pose": rows["after"], "end_pose_within_tolerance": rows["end"],
                       "thinned": int((~thinned).sum()), "kept": len(kept)},
            "utterances": {"messages": len(bag.words.stamps) + bag.empty_words, "empty": bag.empty_words,
                           "dropped_before_first_pose": words["before"], "dropped_after_last_pose": words["after"],
                           "end_pose_within_tolerance": words["end"], "kept": len(wk)},
            "topics": {r: {"topic": t, "type": ty} for r, (t, ty) in sorted(bag.topics.items())},
        })

    n_images = sum(len(p[0]) for p in image_parts)
    n_words = sum(len(p[0]) for p in word_parts)
    if n_images == 0:
        raise BagError(paths[0] if len(paths) == 1 else ", ".join(map(str, paths)),
                       "no image / feature rows in any bag (none recorded, or all dropped)",
                       opts.features_topic or opts.image_topic)
    if opts.map_yaml is None and map_from is None:
        raise BagError(paths[0] if len(paths) == 1 else ", ".join(map(str, paths)),
                       "no map message in any bag: pass --map MAP.yaml, or --map-topic with the map's topic",
                       topic_name(opts.map_topic))
    k = int(k_features)
    session = Session(
        image_xy=np.concatenate([p[0] for p in image_parts]).reshape(-1, 2),
        features=np.concatenate([p[1].reshape(-1, k) for p in image_parts]),
        image_trial=np.concatenate([np.full(len(p[0]), p[3]) for p in image_parts]),
        word_xy=np.concatenate([p[0] for p in word_parts]).reshape(-1, 2),
        utterances=[w for p in word_parts for w in p[1]],
        word_trial=np.concatenate([np.full(len(p[0]), p[2]) for p in word_parts]),
        image_origin=Origin(str(out), np.arange(1, n_images + 1)),
        word_origin=Origin(str(out), np.arange(n_images + 1, n_images + n_words + 1)), source=str(out), fmt="csv")

    features_meta: dict[str, Any] = {"length": k}
    if opts.features_topic is not None:
        features_meta.update(source="topic", topic=topic_name(opts.features_topic))
    else:
        features_meta.update(source="scene_cnn", topic=topic_name(opts.image_topic), arch=arch,
                             weights=str(opts.scene_cnn), sha256=file_sha256(Path(opts.scene_cnn)))
    meta: dict[str, Any] = {
        "created_by": MARKER, "format_version": FORMAT_VERSION,
        "trials": trials, "features": features_meta,
        "counts": {"images": n_images, "utterances": n_words,
                   "per_trial": [{"trial": t["trial"], "images": t["images"]["kept"],
                                  "utterances": t["utterances"]["kept"]} for t in trials]},
        "time_span": {"start_ns": min(t["start_ns"] for t in trials), "end_ns": max(t["end_ns"] for t in trials),
                      "recorded_s": round(sum(t["duration_s"] for t in trials), 9)},
        "options": {k_: (str(v) if isinstance(v, Path) else list(v) if isinstance(v, tuple) else v)
                    for k_, v in asdict(opts).items() if k_ != "batch_size"},
    }
    if opts.map_yaml is None:  # converted before anything is written
        topic = map_from.topics["map"][0]
        image, res, origin = grid_image(map_from.map_msg, map_from.path, topic, map_from.map_stamp)
        meta["map"] = {"source": "topic", "topic": topic, "bag": str(map_from.path), "stamp_ns": map_from.map_stamp,
                       "width": int(image.shape[1]), "height": int(image.shape[0]), "resolution": res,
                       "origin": list(origin), "image": "map.pgm"}
    with owned_dir(out, "import-bag") as tmp:  # replaces out in one rename
        write_csv_session(tmp, session)
        if opts.map_yaml is not None:
            meta["map"] = copy_map(Path(opts.map_yaml), tmp)
        else:
            write_map(tmp / "map.yaml", image, res, origin, image_name="map.pgm")
        io.write_json(tmp / "session.json", meta)
    return meta
