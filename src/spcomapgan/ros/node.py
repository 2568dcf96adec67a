"""``spcomapgan ros2``: a ROS 2 node that maps while the robot drives (docs/robots.md#the-ros-2-node).

Needs rclpy and the message packages (``pip install -e ".[ros2]"``: wheels, no ROS distribution).

Subscriptions (names are options; the message type of the pose, feature and image topics is taken
from the ROS graph once a publisher appears, unless given):

* map: ``nav_msgs/OccupancyGrid`` (reliable, transient-local, as map_server and SLAM publish it);
  the newest map is used, a map of another size replaces the old one;
* pose: ``PoseWithCovarianceStamped`` / ``PoseStamped`` / ``Odometry``, stamp = header;
* words: ``std_msgs/String``, stamp = receive time (as in ``import-bag``: when the middleware took the
  message, or the node's clock with ``use_sim_time``);
* features: ``Float32MultiArray`` / ``Float64MultiArray``, one row per message, stamp = receive time;
  or images: ``Image`` / ``CompressedImage``, stamp = header, through the scene CNN in a worker.

Every observation gets its position from the pose track
(:class:`spcomapgan.ros.live.LiveSession`). When new words have been placed (or the map changed) a
worker thread refits the semantic map (:class:`spcomapgan.ros.live.LiveMapper`: ``map-session``'s
mapping, in ``--refit-workers`` processes so that new words need not wait for the refit still
running; refits coalesce, so a flood of words costs one refit per worker at a time) and publishes
(reliable, transient-local, so a late RViz gets the last one):

* ``/semantic_map`` ``nav_msgs/OccupancyGrid``: class ``k`` -> ``k``, 100 occupied, -1 unknown or no
  label (``semantic_map_layer.png``'s values), in the map's frame; the legend is the node parameter
  ``semantic_classes`` and the JSON on ``/semantic_map/legend`` (``std_msgs/String``);
* ``/semantic_map/info`` ``std_msgs/String``: JSON per update (words, images, regions, fit seconds, received counts);
* ``/semantic_regions`` ``visualization_msgs/MarkerArray``: region outlines and name labels;
* ``/semantic_zones`` (zone mask) and, with ``--keepout``, ``/keepout_mask`` ``OccupancyGrid``: the
  Nav2 filter masks ``map-session`` writes.

``/where`` (``std_msgs/String``) -> ``/goal_pose`` (``geometry_msgs/PoseStamped``, what RViz and
Nav2's bt_navigator take) at a reachable point of the most probable region for the word, and a JSON
reply on ``/where/reply``; a word never heard gets a reply saying so and no goal. The service
``~/save_session`` (``std_srvs/Trigger``) and shutdown write ``--session-out`` in our session format
(:meth:`spcomapgan.ros.live.LiveSession.save`); ``spcomapgan ros2 --out`` also writes the ``map-session``
outputs of the last map on shutdown (:mod:`spcomapgan.commands.ros2`). Bad input (words before the first pose, NaN poses, a map that changes size, feature
rows of another length, a CNN failure, a flood) is a one-line log message with a count; the node
keeps running.
"""

from __future__ import annotations

import array
import importlib
import json
import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from spcomapgan.ros.bag_messages import FEATURE_TYPES, IMAGE_TYPES, POSE_TYPES, decode_image, frame_name, grid_states
from spcomapgan.ros.bag_tracks import NS
from spcomapgan.ros.live import (
    REASONS,
    LiveMapper,
    LiveSession,
    RefitPool,
    check_pose_tolerance,
    check_refit_workers,
)
from spcomapgan.ros.semantic_topics import (
    LABEL_HEIGHT_M,
    OUTLINE_WIDTH_M,
    keepout_grid,
    region_markers,
    semantic_grid,
    where_goal,
    zone_grid,
)
from spcomapgan.sessions.occupancy import OccupancyMap

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     history=HistoryPolicy.KEEP_LAST)
STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
LOG_EVERY_S = 1.0
IMAGE_REFIT_S = 1.0  # image rows without words: refit once this long has passed without new observations  # a repeated problem is logged at most once a second, with its running count


@dataclass(frozen=True)
class NodeOptions:
    """``spcomapgan ros2``'s options (see the module docstring and ``spcomapgan ros2 --help``)."""

    checkpoint: Path
    session_out: Path = Path("ros2_session")
    map_topic: str = "/map"
    pose_topic: str = "/amcl_pose"
    pose_type: str = "auto"
    words_topic: str = "/words"
    features_topic: str | None = None
    features_type: str = "auto"
    image_topic: str | None = None
    image_type: str = "auto"
    scene_cnn: Path | None = None
    scene_cnn_arch: str = "auto"
    semantic_map_topic: str = "/semantic_map"
    regions_topic: str = "/semantic_regions"
    zones_topic: str = "/semantic_zones"
    keepout_topic: str = "/keepout_mask"
    where_topic: str = "/where"
    goal_topic: str = "/goal_pose"
    reply_topic: str = "/where/reply"
    keepout: tuple[str, ...] | None = None
    method: str = "spcomapgan"
    seed: int = 0
    pose_tolerance: float = 0.05
    refit_workers: int = 2
    node_name: str = "spcomapgan"

    def check(self) -> None:
        if (self.features_topic is None) == (self.image_topic is None):
            raise ValueError("give exactly one source of image features: --features-topic TOPIC, or "
                             "--image-topic TOPIC with --scene-cnn WEIGHTS")
        if self.image_topic is not None and self.scene_cnn is None:
            raise ValueError(f"--image-topic {self.image_topic}: needs --scene-cnn WEIGHTS")
        for name, value, types in (("--pose-type", self.pose_type, POSE_TYPES),
                                   ("--features-type", self.features_type, FEATURE_TYPES),
                                   ("--image-type", self.image_type, IMAGE_TYPES)):
            if value != "auto" and value not in types:
                raise ValueError(f"{name}: expected auto or one of {', '.join(types)}, got {value!r}")
        check_pose_tolerance(self.pose_tolerance)
        check_refit_workers(self.refit_workers)
        if self.seed < 0:
            raise ValueError(f"--seed: expected an integer >= 0, got {self.seed}")


def message_class(type_name: str):
    """``geometry_msgs/msg/PoseStamped`` -> the rclpy message class."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def stamp_ns(stamp) -> int:
    return int(stamp.sec) * NS + int(stamp.nanosec)


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


class _Throttle:
    """One log line per problem and second at most, each with the problem's running count."""

    def __init__(self, logger):
        self.logger, self.last = logger, {}

    def __call__(self, key: str, count: int, text: str, level: str = "warning") -> None:
        now = time.monotonic()
        if count <= 1 or now - self.last.get(key, -math.inf) >= LOG_EVERY_S:
            self.last[key] = now
            getattr(self.logger, level)(f"{text} ({count} so far)")


class SemanticMapNode(Node):
    """The node (see the module docstring). ``mapper``: a :class:`LiveMapper`, loaded before the node
    starts so that a bad checkpoint is an error before anything subscribes."""

    def __init__(self, options: NodeOptions, mapper: LiveMapper, **node_kwargs):
        options.check()
        super().__init__(options.node_name, **node_kwargs)
        self.options, self.mapper = options, mapper
        self.live = LiveSession(options.pose_tolerance, source=str(options.session_out))
        self.throttle = _Throttle(self.get_logger())
        self.smap = None
        self.region, self.rows = None, None
        self.updates = 0
        self._fitted_version = -1  # the LiveSession.version the last published map was fitted on
        self._wake = threading.Condition()
        self._stop = False
        self._image_queue: list[tuple[int, Any, str]] = []
        self._scene = None
        self._typed: dict[str, Any] = {}

        classes = [str(c) for c in mapper.class_names]
        self.declare_parameter("semantic_classes", classes)
        self.pub_map = self.create_publisher(OccupancyGrid, options.semantic_map_topic, LATCHED)
        self.pub_legend = self.create_publisher(String, options.semantic_map_topic.rstrip("/") + "/legend", LATCHED)
        self.pub_info = self.create_publisher(String, options.semantic_map_topic.rstrip("/") + "/info", LATCHED)
        self.pub_regions = self.create_publisher(MarkerArray, options.regions_topic, LATCHED)
        self.pub_zones = self.create_publisher(OccupancyGrid, options.zones_topic, LATCHED)
        self.pub_keepout = (None if options.keepout is None else
                            self.create_publisher(OccupancyGrid, options.keepout_topic, LATCHED))
        self.pub_goal = self.create_publisher(PoseStamped, options.goal_topic, 10)
        self.pub_reply = self.create_publisher(String, options.reply_topic, 10)

        self.create_subscription(OccupancyGrid, options.map_topic, self._on_map, LATCHED)
        self.create_subscription(String, options.words_topic, lambda m, info: self._on_words(m, info), STREAM)
        self.create_subscription(String, options.where_topic, self._on_where, 10)
        self.create_service(Trigger, "~/save_session", self._on_save)
        self._subscribe_typed(options.pose_topic, options.pose_type, POSE_TYPES, self._on_pose, STREAM)
        if options.features_topic is not None:
            self._subscribe_typed(options.features_topic, options.features_type, FEATURE_TYPES, self._on_features,
                                  STREAM)
        else:
            from spcomapgan.ros import bag_images  # lazy: torch

            _, self._scene, _ = bag_images.scene_cnn(options.scene_cnn, options.scene_cnn_arch)
            self._subscribe_typed(options.image_topic, options.image_type, IMAGE_TYPES, self._on_image,
                                  QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
            self._image_worker = threading.Thread(target=self._classify_loop, name="scene-cnn", daemon=True)
            self._image_worker.start()
        self.pool = RefitPool(mapper, options.refit_workers)
        self._in_flight = 0
        self._publish_lock = threading.Lock()
        self._worker = threading.Thread(target=self._refit_loop, name="refit", daemon=True)
        self._worker.start()
        self.get_logger().info(f"mapping with {options.method} ({Path(options.checkpoint).name}, "
                               f"{len(classes)} classes); words on {options.words_topic}, poses on "
                               f"{options.pose_topic}, map on {options.map_topic}; answers {options.where_topic}")

    # ------------------------------------------------------------------ subscriptions
    def _subscribe_typed(self, topic: str, given: str, allowed: Sequence[str], callback: Callable, qos) -> None:
        """Subscribe with ``given``'s type, or (``auto``) the type of the topic's first publisher."""
        if given != "auto":
            self._typed[topic] = given
            self.create_subscription(message_class(given), topic, lambda m, info, t=given: callback(m, t, info), qos)
            return

        def look():
            if topic in self._typed:
                timer.cancel()
                return
            types = dict(self.get_topic_names_and_types()).get(self.resolve_topic_name(topic), [])
            ok = [t for t in types if t in allowed]
            if types and not ok:
                self.throttle(f"type:{topic}", 1, f"{topic} carries {', '.join(types)}, not one of "
                                                  f"{', '.join(allowed)}: not subscribed", "error")
            if ok:
                self._typed[topic] = ok[0]
                self.create_subscription(message_class(ok[0]), topic, lambda m, info, t=ok[0]: callback(m, t, info),
                                         qos)
                self.get_logger().info(f"subscribed to {topic} ({ok[0]})")

        timer = self.create_timer(0.2, look)
        look()

    def _now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _receive_ns(self, info) -> int:
        """A message's receive time: when the middleware took it off the wire (not when its callback
        ran, which a busy node delays), or the node's clock on simulated time (``use_sim_time``)."""
        if not self.get_parameter("use_sim_time").value:
            stamp = int((info or {}).get("received_timestamp") or 0)
            if stamp > 0:
                return stamp
        return self._now_ns()

    def _on_map(self, msg) -> None:
        stamp = stamp_ns(msg.header.stamp)
        try:
            states, resolution, origin = grid_states(msg, self.options.map_topic, self.options.map_topic, stamp)
            occ = OccupancyMap(states, resolution, origin, source=self.options.map_topic)
        except ValueError as exc:
            self.live.counts["maps"] += 1
            self.throttle("bad_map", self.live.counts["maps"], f"map ignored: {exc}", "error")
            return
        old = self.live.occ_map
        if self.live.set_map(occ, frame_name(msg.header.frame_id) or "map"):
            self.throttle("map_change", self.live.counts["map_changes"],
                          f"the map changed from {old.shape[1]}x{old.shape[0]} to {occ.shape[1]}x{occ.shape[0]} "
                          f"cells at {occ.resolution:g} m: refitting on the new one")
        self._kick()

    def _on_pose(self, msg, msgtype: str, info=None) -> None:
        pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
        reason = self.live.add_pose(stamp_ns(msg.header.stamp), float(pose.position.x), float(pose.position.y),
                                    self.options.pose_topic, self._receive_ns(info))
        if reason is not None:
            self.throttle(reason, self.live.rejected[reason], f"{self.options.pose_topic}: {REASONS[reason]}")
        self._place()

    def _on_words(self, msg, info=None) -> None:
        reason = self.live.add_words(self._receive_ns(info), msg.data, self.options.words_topic)
        if reason is not None:
            self.throttle(reason, self.live.rejected[reason], f"{self.options.words_topic}: {REASONS[reason]}")
            return
        if self.live.track() is None:
            self.throttle("no_pose", self.live.n_pending, f"{self.options.words_topic}: a word before the first pose "
                                                          "(held until poses arrive)")
        self._place()

    def _on_features(self, msg, msgtype: str, info=None) -> None:
        reason = self.live.add_features(self._receive_ns(info), msg.data, self.options.features_topic)
        if reason is not None:
            extra = f" (the first row had {self.live.feature_length})" if reason == "feature_length" else ""
            self.throttle(reason, self.live.rejected[reason], f"{self.options.features_topic}: {REASONS[reason]}{extra}")
        self._place()

    def _on_image(self, msg, msgtype: str, info=None) -> None:
        with self._wake:
            self._image_queue.append((stamp_ns(msg.header.stamp) or self._receive_ns(info), msg, msgtype))
            self._wake.notify_all()

    def _place(self) -> None:
        late_before = self.live.rejected["before_first_pose"]
        words, rows = self.live.place_pending()
        late = self.live.rejected["before_first_pose"]
        if late > late_before:
            self.throttle("before_first_pose", late,
                          f"an observation {REASONS['before_first_pose']}: kept in unused.jsonl, not mapped")
        if words or (rows and self.smap is None and self.live.n_words):
            self._kick()

    def _kick(self) -> None:
        with self._wake:
            self._wake.notify_all()

    # ------------------------------------------------------------------ workers
    def _classify_loop(self) -> None:
        from spcomapgan.observe.scene_cnn import classify  # lazy: torch

        while True:
            with self._wake:
                while not self._image_queue and not self._stop:
                    self._wake.wait()
                if self._stop and not self._image_queue:
                    return
                batch, self._image_queue = self._image_queue, []
            for stamp, msg, msgtype in batch:
                topic = self.options.image_topic
                try:
                    img = decode_image(msg, msgtype, Path(topic), topic, stamp, 0)
                    row = classify(self._scene, [img], batch_size=1)[0]
                except Exception as exc:  # noqa: BLE001 - one bad image must not stop the node
                    n = self.live.add_failed_image(stamp, topic, " ".join(str(exc).split()) or type(exc).__name__)
                    self.throttle("image_failed", n, f"{topic}: the scene CNN failed on an image ({exc})")
                    continue
                self.live.add_features(stamp, row, topic, counted="images")
            self._place()

    def _due(self, done_version: int, done_words: int) -> bool:
        """A refit is due at once for new words or a new map, and for image rows alone once none
        has arrived for ``IMAGE_REFIT_S`` (so the map ends up holding every observation without
        refitting for each image while the robot drives)."""
        live = self.live
        if live.n_words == 0 or live.occ_map is None or live.version == done_version:
            return False
        return live.word_version != done_words or time.monotonic() - live.changed_at >= IMAGE_REFIT_S

    def _refit_loop(self) -> None:
        """Submit a refit whenever one is due and a worker is free; publish each result unless a
        newer one has been published already."""
        done_version, done_words = -1, -1
        while True:
            with self._wake:
                while not self._stop and not (self._in_flight < self.pool.workers
                                              and self._due(done_version, done_words)):
                    self._wake.wait(timeout=0.1)
                if self._stop:
                    return
                done_words = self.live.word_version
                session, occ, version, off = self.live.snapshot()
                done_version = version
                if session is None or not len(session.word_xy):
                    continue
                self._in_flight += 1
            future = self.pool.submit(session, occ)
            future.add_done_callback(lambda f, v=version, o=off: self._refitted(f, v, o))

    def _refitted(self, future, version: int, off) -> None:
        try:
            if future.cancelled():
                return
            try:
                smap, notes = future.result()
            except ValueError as exc:
                self.throttle("refit_failed", self.updates + 1, f"no map from this session yet: {exc}", "error")
                return
            with self._publish_lock:
                if version <= self._fitted_version:
                    return  # a refit with newer observations finished first
                for line in notes:
                    self.throttle("dropped", self.updates + 1, line)
                n_off = sum(len(v) for v in off.values())
                if n_off:
                    self.throttle("off_map", n_off, "observations off the current map are left out of it")
                self.publish(smap)
                self._fitted_version = version
        finally:
            with self._wake:
                self._in_flight -= 1
                self._wake.notify_all()

    # ------------------------------------------------------------------ publishing
    def _grid(self, data: np.ndarray, smap, stamp) -> OccupancyGrid:
        msg = OccupancyGrid()
        msg.header.frame_id = self.live.map_frame
        msg.header.stamp = stamp
        H, W = smap.occupancy.shape
        msg.info.map_load_time = stamp
        msg.info.resolution = float(smap.resolution)
        msg.info.width, msg.info.height = int(W), int(H)
        x, y, yaw = smap.origin
        msg.info.origin.position.x, msg.info.origin.position.y = float(x), float(y)
        q = yaw_quaternion(float(yaw))
        o = msg.info.origin.orientation
        o.x, o.y, o.z, o.w = q
        msg.data = array.array("b", np.ascontiguousarray(data, dtype=np.int8).tobytes())
        return msg

    def publish(self, smap) -> None:
        """Publish ``smap`` on every output topic (the grid last, so a waiting client sees a whole update)."""
        region, rows = smap.regions()
        stamp = self.get_clock().now().to_msg()
        data, legend = semantic_grid(smap)
        zones, _ = zone_grid(smap)
        self.pub_zones.publish(self._grid(zones, smap, stamp))
        if self.pub_keepout is not None:
            self.pub_keepout.publish(self._grid(keepout_grid(smap, self.options.keepout)[0], smap, stamp))
        self.pub_regions.publish(self._markers(smap, region, rows, stamp))
        self.pub_legend.publish(String(data=json.dumps({"classes": legend["semantic_classes"],
                                                        "encoding": legend["semantic_encoding"]},
                                                       ensure_ascii=False)))
        self.smap, self.region, self.rows = smap, region, rows
        self.updates += 1
        self.pub_map.publish(self._grid(data, smap, stamp))
        self.pub_info.publish(String(data=json.dumps({
            "update": self.updates, "words": smap.meta["utterances"]["total"],
            "images": smap.meta["images"]["total"], "regions": len(rows),
            "fit_seconds": smap.meta.get("total_seconds"), "vocabulary": smap.vocabulary,
            "received": dict(self.live.counts), "pending": self.live.n_pending}, ensure_ascii=False)))

    def _markers(self, smap, region, rows, stamp):
        out = MarkerArray()
        clear = Marker()
        clear.action = Marker.DELETEALL
        out.markers.append(clear)
        for m in region_markers(smap, region, rows):
            mk = Marker()
            mk.header.frame_id, mk.header.stamp = self.live.map_frame, stamp
            mk.ns, mk.id, mk.action = "semantic_" + m["ns"], int(m["id"]), Marker.ADD
            mk.pose.orientation.w = 1.0
            mk.color.r, mk.color.g, mk.color.b, mk.color.a = m["rgba"]
            if m["ns"] == "outline":
                mk.type = Marker.LINE_STRIP
                mk.scale.x = OUTLINE_WIDTH_M
                mk.points = [Point(x=x, y=y, z=0.0) for x, y in m["points"]]
            else:
                mk.type = Marker.TEXT_VIEW_FACING
                mk.scale.z = LABEL_HEIGHT_M
                mk.pose.position.x, mk.pose.position.y, mk.pose.position.z = m["position"][0], m["position"][1], 0.3
                mk.text = m["text"]
            out.markers.append(mk)
        return out

    # ------------------------------------------------------------------ questions and saving
    def _on_where(self, msg) -> None:
        answer = where_goal(self.smap, self.region, self.rows, msg.data)
        if answer["goal"]:
            goal = PoseStamped()
            goal.header.frame_id = self.live.map_frame
            goal.header.stamp = self.get_clock().now().to_msg()
            goal.pose.position.x, goal.pose.position.y = answer["x"], answer["y"]
            goal.pose.orientation.w = 1.0
            self.pub_goal.publish(goal)
            self.get_logger().info(f"where {answer['word']}: region {answer['region']} ({answer['place_name'] or '-'},"
                                   f" p={answer['p']:.3f}); goal ({answer['x']:.2f}, {answer['y']:.2f}) m")
        else:
            self.get_logger().info(f"where {answer['word'] or '?'}: {answer['reason']}")
        self.pub_reply.publish(String(data=json.dumps(answer, ensure_ascii=False)))

    def save(self) -> dict[str, Any]:
        """Write ``--session-out``; returns session.json's content."""
        self.live.place_pending()
        meta = self.live.save(self.options.session_out, {
            "node": {"updates": self.updates, "method": self.options.method, "seed": self.options.seed,
                     "checkpoint": str(self.options.checkpoint),
                     "topics": {"map": self.options.map_topic, "pose": self.options.pose_topic,
                                "words": self.options.words_topic, "features": self.options.features_topic,
                                "image": self.options.image_topic}}})
        return meta

    def _on_save(self, request, response):
        try:
            meta = self.save()
        except (OSError, ValueError) as exc:
            response.success, response.message = False, " ".join(str(exc).split())
            return response
        response.success = True
        response.message = (f"saved {meta['counts']['images']} images and {meta['counts']['utterances']} utterances "
                            f"to {self.options.session_out}")
        return response

    def stop(self) -> None:
        with self._wake:
            self._stop = True
            self._wake.notify_all()
        self._worker.join(timeout=30)
        self.pool.shutdown()


def run_node(options: NodeOptions, mapper: LiveMapper, args: Sequence[str] | None = None):
    """Spin the node until Ctrl-C / SIGTERM, then save; returns ``(session.json's content, the last
    SemanticMap or None)``."""
    rclpy.init(args=list(args) if args is not None else None)
    node = SemanticMapNode(options, mapper)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # rclpy's signal handler shuts the context down from its own thread; a spin caught between
        # its check and its wait set fails with RCLError (a RuntimeError), "the given context is not
        # valid": that is the same Ctrl-C, not a failure (ros2/rclpy#398)
        if rclpy.ok():
            raise
    finally:
        node.stop()
        meta = node.save()  # the command prints where (the context may be shut down: no rosout now)
        executor.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return meta, node.smap
