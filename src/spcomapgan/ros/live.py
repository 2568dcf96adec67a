"""A session that grows while the robot drives: the ROS-free half of ``spcomapgan ros2``.

:class:`LiveSession` takes what the node's subscriptions receive, in any order and from several
threads (every method holds one lock): robot poses, utterances, rows of image features and the
occupancy map. Each utterance or feature row waits until the pose track covers its stamp and then
gets its position from :meth:`spcomapgan.ros.bag_tracks.Track.locate`, the interpolation
``import-bag`` uses, with the same ``pose_tolerance`` at the ends of the track
(docs/robots.md#the-ros-2-node). Nothing received is thrown away: what cannot be used (a pose
with NaN, a word stamped before the first pose, a feature row of the wrong length, an image the
scene CNN failed on, an observation off the current map) is counted, logged by the node as one
line with the count, and written to ``unused.jsonl`` when the session is saved.

:class:`LiveMapper` maps a snapshot exactly as ``map-session`` does
(:func:`spcomapgan.sessions.mapping.build_semantic_map` with the same configuration and seed), so
``map-session`` on the folder :meth:`LiveSession.save` writes gives the node's last map. What it
keeps warm between refits is everything that does not depend on the observations: the generator
and its class names. :class:`RefitPool` runs refits in worker processes, so a refit for new words
need not wait for the one still running. The Gibbs chain itself restarts from the seed at every refit; a chain
continued from the previous state would make the map depend on when the words arrived.

Stamps are int64 nanoseconds (ROS time), positions metres in the map frame.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import threading
import time
import warnings
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from spcomapgan.completion.checkpoint_reader import load_session_generator
from spcomapgan.concepts.registry import SAMPLERS
from spcomapgan.core import io
from spcomapgan.ros.bag_tracks import NS, Track
from spcomapgan.ros.mapserver import occupancy_image, write_map
from spcomapgan.sessions.mapping import build_semantic_map
from spcomapgan.sessions.occupancy import OccupancyMap
from spcomapgan.sessions.outdir import check_out_dir, owned_dir
from spcomapgan.sessions.session import Origin, Session, write_csv_session

MARKER = "spcomapgan ros2"  # session.json "created_by"; the folder is replaced whole by the next save
UNUSED_NAME = "unused.jsonl"
POSES_NAME = "poses.csv"
# the reasons an observation or a pose is not part of the mapped session (unused.jsonl "reason")
REASONS = {
    "pose_not_finite": "a pose with a NaN or infinite position",
    "pose_stamp_zero": "a pose stamped 0 (publisher leaves header.stamp unset): its receive time was used",
    "before_first_pose": "stamped before the first pose (beyond --pose-tolerance)",
    "empty_words": "an empty utterance",
    "feature_length": "a feature row whose length differs from the first row's",
    "feature_values": "a feature row with a negative, NaN or infinite value",
    "feature_zero": "a feature row of zeros (no image)",
    "image_failed": "an image the scene CNN could not classify",
    "off_map": "positioned off the current map",
    "waiting_for_pose": "still waiting for a pose newer than its stamp when the session was saved",
}


def check_pose_tolerance(value) -> float:
    """``--pose-tolerance`` (seconds): a finite number >= 0, or ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
        raise ValueError(f"--pose-tolerance: expected a finite number >= 0, got {value!r}")
    return float(value)


def check_refit_workers(value) -> int:
    """``--refit-workers``: an integer >= 1, or ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"--refit-workers: expected an integer >= 1, got {value!r}")
    return value


def _payload(kind: str, value) -> dict[str, Any]:
    """An observation's payload as unused.jsonl keeps it: the text, or the feature row's values
    written exactly (Python's shortest round-trip repr)."""
    if kind == "word":
        return {"text": value}
    return {"values": [repr(float(v)) for v in value]}


@dataclass(eq=False)
class _Pending:
    kind: str  # "word" or "image"
    stamp: int
    payload: Any  # str or (K,) float64
    topic: str


@dataclass(eq=False)
class _Placed:
    stamps: list[int] = field(default_factory=list)
    xy: list[tuple[float, float]] = field(default_factory=list)
    values: list[Any] = field(default_factory=list)


class LiveSession:
    """Poses, utterances, feature rows and the map as they arrive (thread-safe).

    ``pose_tolerance`` (seconds): an observation stamped at most this long before the first or
    after the last pose takes that end pose (``import-bag --pose-tolerance``); one later than the
    last pose by more waits for the next pose.
    """

    def __init__(self, pose_tolerance: float = 0.05, source: str = "ros2"):
        self.pose_tolerance = check_pose_tolerance(pose_tolerance)
        self.source = str(source)
        self._lock = threading.RLock()
        self._pose_t: list[int] = []
        self._pose_xy: list[tuple[float, float]] = []
        self._track: Track | None = None
        self._pending: list[_Pending] = []
        self._words = _Placed()
        self._images = _Placed()
        self._unused: list[dict[str, Any]] = []
        self.counts: dict[str, int] = {"poses": 0, "words": 0, "feature_rows": 0, "images": 0, "maps": 0,
                                       "map_changes": 0}
        self.rejected: dict[str, int] = {k: 0 for k in REASONS}
        self.feature_length: int | None = None
        self.occ_map: OccupancyMap | None = None
        self.map_frame = "map"
        self.version = 0  # bumped whenever the mapped observations or the map change
        self.word_version = 0  # bumped when utterances are placed (what makes the node refit at once)
        self.changed_at = time.monotonic()  # when version last moved

    # ------------------------------------------------------------------ intake
    def _reject(self, reason: str, record: dict[str, Any]) -> int:
        self.rejected[reason] += 1
        self._unused.append({"reason": reason, **record})
        return self.rejected[reason]

    def add_pose(self, stamp: int, x: float, y: float, topic: str = "pose", receive_stamp: int | None = None
                 ) -> str | None:
        """A robot position; returns the reason it was not used, else ``None``."""
        with self._lock:
            self.counts["poses"] += 1
            if not (np.isfinite(x) and np.isfinite(y)):
                self._reject("pose_not_finite", {"topic": topic, "stamp_ns": int(stamp), "x": repr(float(x)),
                                                 "y": repr(float(y))})
                return "pose_not_finite"
            note = None
            if int(stamp) == 0 and receive_stamp is not None:
                self.rejected["pose_stamp_zero"] += 1  # used, at its receive time: counted, not unused
                stamp, note = int(receive_stamp), "pose_stamp_zero"
            self._pose_t.append(int(stamp))
            self._pose_xy.append((float(x), float(y)))
            self._track = None
            return note

    def add_words(self, stamp: int, text: str, topic: str = "words") -> str | None:
        with self._lock:
            self.counts["words"] += 1
            words = " ".join(str(text).split())
            if not words:
                self._reject("empty_words", {"topic": topic, "stamp_ns": int(stamp), "text": str(text)})
                return "empty_words"
            self._pending.append(_Pending("word", int(stamp), words, topic))
            return None

    def add_features(self, stamp: int, values: Sequence[float], topic: str = "features",
                     counted: str = "feature_rows") -> str | None:
        """One row of image features (``counted``: ``images`` for a row the scene CNN made)."""
        with self._lock:
            self.counts[counted] += 1
            row = np.asarray(values, dtype=np.float64).reshape(-1)
            record = {"topic": topic, "stamp_ns": int(stamp), **_payload("image", row)}
            if self.feature_length is not None and row.size != self.feature_length:
                self._reject("feature_length", {**record, "expected": self.feature_length})
                return "feature_length"
            if row.size == 0 or not np.all(np.isfinite(row)) or np.any(row < 0):
                self._reject("feature_values", record)
                return "feature_values"
            if not row.any():
                self._reject("feature_zero", record)
                return "feature_zero"
            if self.feature_length is None:
                self.feature_length = int(row.size)
            self._pending.append(_Pending("image", int(stamp), row, topic))
            return None

    def add_failed_image(self, stamp: int, topic: str, error: str, data_file: str | None = None) -> int:
        with self._lock:
            self.counts["images"] += 1
            return self._reject("image_failed", {"topic": topic, "stamp_ns": int(stamp), "error": str(error),
                                                 "data_file": data_file})

    def set_map(self, occ_map: OccupancyMap, frame_id: str = "map") -> bool:
        """The newest map (replaces the last); returns whether its size, resolution or origin changed."""
        with self._lock:
            self.counts["maps"] += 1
            old = self.occ_map
            changed = old is not None and (old.shape != occ_map.shape or old.resolution != occ_map.resolution
                                           or old.origin != occ_map.origin)
            self.counts["map_changes"] += int(changed)
            if old is None or not np.array_equal(old.occupancy, occ_map.occupancy) or changed:
                self.version += 1
                self.word_version += 1  # a new map is worth a refit at once too
                self.changed_at = time.monotonic()
            self.occ_map, self.map_frame = occ_map, str(frame_id or "map")
            return changed

    # ------------------------------------------------------------------ positions
    def track(self) -> Track | None:
        with self._lock:
            if self._track is None and self._pose_t:
                t = np.asarray(self._pose_t, np.int64)
                order = np.argsort(t, kind="stable")  # poses a little out of order (latency jitter)
                self._track = Track(t[order], np.asarray(self._pose_xy)[order], "live")
            return self._track

    def place_pending(self) -> tuple[int, int]:
        """Position every waiting observation the track now covers; returns ``(words, rows)`` placed."""
        with self._lock:
            track = self.track()
            if track is None or not self._pending:
                return 0, 0
            stamps = np.asarray([p.stamp for p in self._pending], np.int64)
            xy, before, after = track.locate(stamps, round(self.pose_tolerance * NS))
            placed = {"word": 0, "image": 0}
            waiting = []
            for i, p in enumerate(self._pending):
                if after[i]:
                    waiting.append(p)
                    continue
                if before[i]:
                    self._reject("before_first_pose", self._record(p))
                    continue
                target = self._words if p.kind == "word" else self._images
                target.stamps.append(p.stamp)
                target.xy.append((float(xy[i, 0]), float(xy[i, 1])))
                target.values.append(p.payload)
                placed[p.kind] += 1
            self._pending = waiting
            if placed["word"] or placed["image"]:
                self.version += 1
                self.changed_at = time.monotonic()
            if placed["word"]:
                self.word_version += 1
            return placed["word"], placed["image"]

    @staticmethod
    def _record(p: _Pending) -> dict[str, Any]:
        return {"topic": p.topic, "stamp_ns": p.stamp, "kind": p.kind, **_payload(p.kind, p.payload)}

    @property
    def n_pending(self) -> int:
        with self._lock:
            return len(self._pending)

    @property
    def n_words(self) -> int:
        with self._lock:
            return len(self._words.stamps)

    @property
    def n_images(self) -> int:
        with self._lock:
            return len(self._images.stamps)

    # ------------------------------------------------------------------ the mapped session
    def snapshot(self) -> tuple[Session | None, OccupancyMap | None, int, dict[str, np.ndarray]]:
        """``(session, map, version, off_map)``: the placed observations on the current map, in arrival
        order (images, then words), and the indices of those off it (``{"image": ..., "word": ...}``)."""
        with self._lock:
            occ = self.occ_map
            off: dict[str, np.ndarray] = {}
            parts = {}
            for kind, placed in (("image", self._images), ("word", self._words)):
                xy = np.asarray(placed.xy, np.float64).reshape(-1, 2)
                inside = occ.contains(xy) if occ is not None and len(xy) else np.ones(len(xy), bool)
                off[kind] = np.flatnonzero(~inside)
                keep = np.flatnonzero(inside)
                parts[kind] = (xy[keep], [placed.values[i] for i in keep], keep)
            k = self.feature_length or 1
            ixy, ivals, ikeep = parts["image"]
            wxy, wvals, wkeep = parts["word"]
            if occ is None or (len(ixy) + len(wxy)) == 0:
                return None, occ, self.version, off
            n = len(ixy)
            session = Session(
                image_xy=ixy, features=np.asarray(ivals, np.float64).reshape(-1, k) if ivals else np.zeros((0, k)),
                image_trial=np.zeros(n, np.int64), word_xy=wxy, utterances=list(wvals),
                word_trial=np.zeros(len(wxy), np.int64),
                image_origin=Origin(f"{self.source} image", ikeep + 1),
                word_origin=Origin(f"{self.source} word", wkeep + 1), source=self.source, fmt="csv")
            return session, occ, self.version, off

    def save(self, folder: str | Path, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Write the session folder (replaced as a whole): ``observations.csv`` + ``features.npy`` (the
        format ``map-session`` reads; only observations on the current map), ``map.yaml`` + ``map.pgm``,
        ``poses.csv`` (every pose received), ``unused.jsonl`` (every message not in the session, with its
        reason) and ``session.json`` (counts, options). Returns session.json's content."""
        out = Path(folder)
        check_out_dir(out, commands=("ros2",), flag="--session-out")
        with self._lock:
            session, occ, _, off = self.snapshot()
            unused = list(self._unused)
            for p in self._pending:
                unused.append({"reason": "waiting_for_pose", **self._record(p)})
            for kind, placed in (("image", self._images), ("word", self._words)):
                for i in off.get(kind, ()):
                    unused.append({"reason": "off_map", "kind": kind, "stamp_ns": placed.stamps[i],
                                   "x": placed.xy[i][0], "y": placed.xy[i][1], **_payload(kind, placed.values[i])})
            poses = list(zip(self._pose_t, self._pose_xy))
            reasons: dict[str, int] = {}
            for u in unused:
                reasons[u["reason"]] = reasons.get(u["reason"], 0) + 1
            meta: dict[str, Any] = {
                "created_by": MARKER, "format_version": 1,
                "received": dict(self.counts),
                "counts": {"images": 0 if session is None else len(session.image_xy),
                           "utterances": 0 if session is None else len(session.word_xy)},
                "unused": dict(sorted(reasons.items())),
                "pose_stamp_zero": self.rejected["pose_stamp_zero"],
                "feature_length": self.feature_length,
                "pose_tolerance_s": self.pose_tolerance,
                "map_frame": self.map_frame,
                **dict(extra or {}),
            }
        with owned_dir(out, "ros2") as tmp:
            if session is not None:
                write_csv_session(tmp, session)
            if occ is not None:
                write_map(tmp / "map.yaml", occupancy_image(occ.occupancy), occ.resolution, occ.origin,
                          image_name="map.pgm")
                meta["map"] = {"width": int(occ.shape[1]), "height": int(occ.shape[0]),
                               "resolution": occ.resolution, "origin": list(occ.origin), "image": "map.pgm"}
            io.write_csv(tmp / POSES_NAME, ["stamp_ns", "x", "y"], ([t, x, y] for t, (x, y) in poses))
            io.write_text(tmp / UNUSED_NAME, "".join(json.dumps(u, ensure_ascii=False) + "\n" for u in unused))
            io.write_json(tmp / "session.json", meta)
        return meta


class LiveMapper:
    """``map-session``'s mapping of a :class:`LiveSession` snapshot, with the generator loaded once.

    ``method``, ``infer_cfg``, ``session_cfg`` and ``seed`` as for
    :func:`spcomapgan.commands.map_session.map_session`.
    """

    def __init__(self, checkpoint: str | Path, method: str, infer_cfg: Mapping[str, Any],
                 session_cfg: Mapping[str, Any] | None = None, seed: int = 0):
        self.args = (str(checkpoint), method, dict(infer_cfg), dict(session_cfg or {}), int(seed))
        if method not in SAMPLERS:
            raise ValueError(f"--method: expected one of {', '.join(SAMPLERS)}, got {method!r}")
        self.checkpoint, self.method, self.seed = Path(checkpoint), method, int(seed)
        self.infer_cfg, self.session_cfg = dict(infer_cfg), dict(session_cfg or {})
        self.generator, self.meta = load_session_generator(checkpoint, int(self.infer_cfg.get("torch_threads", 1)))
        self.class_names = list(self.meta["class_names"])

    def fit(self, session: Session, occ_map: OccupancyMap):
        """``(SemanticMap, warnings)``: the map of ``session`` on ``occ_map`` and the warning lines
        ``map-session`` would print (observations dropped far from the free space)."""
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            smap = build_semantic_map(session, occ_map, self.generator, self.class_names, self.method,
                                      self.infer_cfg, self.session_cfg, self.seed)
        smap.meta["total_seconds"] = round(time.perf_counter() - t0, 3)
        return smap, [" ".join(str(w.message).split()) for w in caught]


_WORKER_MAPPER: LiveMapper | None = None  # one per refit process, made by its initializer


def _start_worker(args: tuple) -> None:
    global _WORKER_MAPPER
    _WORKER_MAPPER = LiveMapper(*args)


def _fit_in_worker(session: Session, occ_map: OccupancyMap):
    return _WORKER_MAPPER.fit(session, occ_map)


class RefitPool:
    """Where refits run: ``workers`` processes, each with its own :class:`LiveMapper` (the same
    arguments as ``mapper``), so that a refit for new words can start while the previous one is
    still running (the sampler holds the GIL, threads would take turns); ``workers`` 1 runs them
    in one thread of this process with ``mapper`` itself. :meth:`submit` returns a future of
    :meth:`LiveMapper.fit`'s result."""

    def __init__(self, mapper: LiveMapper, workers: int = 2):
        self.mapper, self.workers = mapper, check_refit_workers(workers)
        if workers == 1:
            self._pool = ThreadPoolExecutor(1, thread_name_prefix="refit")
        else:
            # forkserver: the workers never fork a process whose DDS threads hold locks
            context = multiprocessing.get_context("forkserver")
            context.set_forkserver_preload(["spcomapgan.ros.live"])
            self._pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_start_worker,
                                             initargs=(mapper.args,))
            self._pool.submit(int, 0).result()  # start the workers now, not at the first word

    def submit(self, session: Session, occ_map: OccupancyMap) -> Future:
        if self.workers == 1:
            return self._pool.submit(self.mapper.fit, session, occ_map)
        return self._pool.submit(_fit_in_worker, session, occ_map)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)
