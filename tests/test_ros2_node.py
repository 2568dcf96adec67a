"""``spcomapgan ros2``: the node over real ROS 2 topics (rclpy and Fast DDS from the [ros2] extra, no mocks).

A player node (:class:`spcomapgan.ros.replay.SessionPlayer`) replays the SIGVerse room1dk5 recording,
and the ROS bags the import-bag tests write, into the node; the published grid must equal
``map-session``'s on the same observations, and every kind of bad input must be a counted log line
while the node keeps running.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT, shared_dataset
from test_session_mapping import smoke_cfg, smoke_checkpoint_path

rclpy = pytest.importorskip("rclpy", reason="the ROS 2 wheels are not installed: pip install -e '.[ros2]'")
# a domain of this test run only: other ROS 2 processes on the machine (a benchmark, a robot) stay out
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from geometry_msgs.msg import PoseStamped  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from std_msgs.msg import Float64MultiArray, String  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from spcomapgan.commands.map_session import map_session  # noqa: E402
from spcomapgan.core.grid import UNKNOWN  # noqa: E402
from spcomapgan.ros.live import LiveMapper, LiveSession  # noqa: E402
from spcomapgan.ros.mapserver import read_map  # noqa: E402
from spcomapgan.ros.node import NodeOptions, SemanticMapNode  # noqa: E402
from spcomapgan.ros.replay import SessionPlayer, observation_order, spin_until  # noqa: E402
from spcomapgan.ros.semantic_topics import grid_data, semantic_grid, where_goal, zone_grid  # noqa: E402
from spcomapgan.sessions.occupancy import OccupancyMap  # noqa: E402
from spcomapgan.sessions.session import read_session  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")
NS = 1_000_000_000
TAKEN = {"pose": "poses", "image": "feature_rows", "word": "words"}


@pytest.fixture(scope="module")
def room1dk5():
    root = shared_dataset("spcomapping_sigverse")
    return root / "room1dk5", root / "map" / "room1dk5.yaml"


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return smoke_checkpoint_path(tmp_path_factory)


@pytest.fixture(scope="module")
def mapper(checkpoint):
    infer, session = smoke_cfg()
    return LiveMapper(checkpoint, "spcomapgan", infer, session, 0)


class Ros:
    """One rclpy context with the node under test and a player, spun by one executor in this thread."""

    def __init__(self, mapper, tmp_path, use_sim_time=False, player=None, **options):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        kw = {"context": self.context}
        if use_sim_time:
            kw["parameter_overrides"] = [Parameter("use_sim_time", value=True)]
        opts = dict(checkpoint=mapper.checkpoint, session_out=tmp_path / "session",
                    pose_type="geometry_msgs/msg/PoseStamped", features_topic="/place_features",
                    features_type="std_msgs/msg/Float64MultiArray", refit_workers=1)  # one process: fast to start
        self.node = SemanticMapNode(NodeOptions(**{**opts, **options}), mapper, **kw)
        self.player = SessionPlayer(context=self.context, **(player or {}))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.player)
        self.grids, self.replies, self.goals, self.markers = [], [], [], []
        self.player.create_subscription(OccupancyGrid, "/semantic_map", self.grids.append, 10)
        self.player.create_subscription(String, "/where/reply", lambda m: self.replies.append(json.loads(m.data)), 10)
        self.player.create_subscription(PoseStamped, "/goal_pose", self.goals.append, 10)
        self.player.create_subscription(MarkerArray, "/semantic_regions", self.markers.append, 10)

    def spin(self, seconds=0.0, until=None, timeout=30.0):
        if until is not None:
            assert spin_until(self.executor, until, timeout), "timed out"
        t0 = time.monotonic()
        while time.monotonic() - t0 < seconds:
            self.executor.spin_once(timeout_sec=0.01)

    def taken(self, kind, n):
        return self.node.live.counts[TAKEN[kind]] >= n

    def play(self, session, order=None):
        return self.player.play(session, order, acknowledged=self.taken,
                                spin=lambda: self.executor.spin_once(timeout_sec=0.001))

    def settle(self, timeout=30.0):
        """Spin until the node's last refit covers every placed observation."""
        live = self.node.live
        self.spin(until=lambda: self.node.smap is not None and self.node._fitted_version == live.version,
                  timeout=timeout)
        self.spin(0.2)

    def close(self):
        self.node.stop()
        self.executor.shutdown()
        self.node.destroy_node()
        self.player.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def ros(mapper, tmp_path):
    made = []

    def make(**kw):
        made.append(Ros(mapper, tmp_path, **kw))
        return made[-1]

    yield make
    for r in made:
        r.close()


def _grid(msg):
    return np.frombuffer(bytes(msg.data), dtype=np.int8)


def _map_session(session_dir, map_yaml, checkpoint, out):
    infer, session = smoke_cfg()
    return map_session(session_dir, map_yaml, checkpoint, out, infer_cfg=infer, session_cfg=session,
                       show_progress=False)


# =========================================================================== the recorded session


def test_replayed_session_gives_map_sessions_map_and_goals(ros, room1dk5, checkpoint, tmp_path):
    session_dir, map_yaml = room1dk5
    rec, occ = read_session(session_dir), read_map(map_yaml)
    r = ros(refit_workers=2)  # the default: refits in two worker processes
    r.player.publish_map(occ)
    r.spin(until=lambda: r.node.live.occ_map is not None)
    assert r.play(rec) == len(rec.image_xy) + len(rec.word_xy)
    r.settle()
    ref = _map_session(session_dir, map_yaml, checkpoint, tmp_path / "ref")
    want, legend = semantic_grid(ref)
    got = _grid(r.grids[-1])
    assert np.array_equal(got, want)  # the published grid is map-session's, cell for cell
    assert (got >= 0).sum() > 1000 and len(set(got[(got >= 0) & (got < 100)])) > 1
    g = r.grids[-1].info
    assert (g.width, g.height) == occ.shape[::-1] and abs(g.resolution - occ.resolution) < 1e-6
    assert r.grids[-1].header.frame_id == "map"
    assert r.node.get_parameter("semantic_classes").value == list(ref.class_names)
    assert len(r.grids) < len(rec.word_xy)  # refits coalesce: fewer maps than words
    # the regions as RViz markers: a DELETEALL, outlines (closed rings) and one label per listed region
    markers = r.markers[-1].markers
    outlines = [m for m in markers if m.ns == "semantic_outline"]
    labels = [m for m in markers if m.ns == "semantic_label"]
    assert markers[0].action == 3 and outlines and labels
    assert all(len(m.points) >= 4 and m.points[0] == m.points[-1] for m in outlines)
    listed = [row for row in ref.regions()[1] if row["area_m2"] >= ref.region_settings[0]]
    assert len(labels) == len(listed)
    # the saved session reproduces the node's last map
    meta = r.node.save()
    assert meta["counts"] == {"images": len(rec.image_xy), "utterances": len(rec.word_xy)} and meta["unused"] == {}
    saved = read_session(tmp_path / "session")
    assert np.array_equal(saved.word_xy, rec.word_xy) and saved.utterances == rec.utterances
    assert np.array_equal(saved.features, rec.features)
    again = _map_session(tmp_path / "session", tmp_path / "session" / "map.yaml", checkpoint, tmp_path / "again")
    assert np.array_equal(semantic_grid(again)[0], got)
    assert np.array_equal(zone_grid(again)[0], zone_grid(ref)[0])

    # where is the kitchen: a goal inside the region where p(kitchen) is highest, and a reply naming it
    ask = r.player.create_publisher(String, "/where", 10)
    r.spin(0.3)
    ask.publish(String(data="Kitchen"))
    r.spin(until=lambda: r.replies and r.goals)
    answer, goal = r.replies[-1], r.goals[-1]
    assert answer["goal"] and answer["word"] == "kitchen" and goal.header.frame_id == "map"
    assert answer["place_name"] == "kitchen"  # a kitchen region
    region, rows = ref.regions()
    best = max((row for row in rows if row["area_m2"] >= ref.region_settings[0]),
               key=lambda row: dict(row["words"])["kitchen"])
    assert answer["region"] == best["region"] and answer["p"] == pytest.approx(dict(best["words"])["kitchen"], abs=1e-6)
    pr, pc = ref.map_geometry().world_to_pixel(np.array([[goal.pose.position.x, goal.pose.position.y]]))
    assert region[int(pr[0]), int(pc[0])] == answer["region"]  # inside the region, on a free pixel
    assert ref.occupancy[int(pr[0]), int(pc[0])] == 0
    said = np.asarray(ref.hearing_xy)[np.asarray(ref.hearing_names)[:, ref.asked_columns(["kitchen"])[1][0]] > 0]
    nearest = np.sqrt(((said - [goal.pose.position.x, goal.pose.position.y]) ** 2).sum(axis=1)).min()
    assert answer["heard_m"] == pytest.approx(nearest, abs=1e-3)  # how far from where "kitchen" was said
    # a word that is no place name: no distance to a hearing
    n_goals = len(r.goals)
    ask.publish(String(data="tv"))
    r.spin(until=lambda: r.replies[-1]["word"] == "tv" and len(r.goals) > n_goals)
    assert r.replies[-1]["goal"] and r.replies[-1]["heard_m"] is None
    # a word never heard: a reply saying so, no goal
    n_goals = len(r.goals)
    ask.publish(String(data="garage"))
    r.spin(until=lambda: r.replies[-1]["word"] == "garage")
    assert not r.replies[-1]["goal"] and "never been heard" in r.replies[-1]["reason"]
    r.spin(0.2)
    assert len(r.goals) == n_goals


@pytest.mark.parametrize("shut_down", [True, False])
def test_a_ctrl_c_that_races_the_executor_saves_and_returns(mapper, tmp_path, monkeypatch, shut_down):
    """rclpy's signal handler can shut the context down while the executor builds its wait set,
    which then raises RCLError, a RuntimeError: run_node treats that as the Ctrl-C it is and saves.
    The same error while the context is still valid is a failure and propagates (after the save)."""
    from spcomapgan.ros import node as node_module

    class RacingExecutor(SingleThreadedExecutor):
        def spin(self):
            if shut_down:
                rclpy.shutdown()
            raise RuntimeError("failed to initialize wait set: the given context is not valid, either rcl_init() "
                               "was not called or rcl_shutdown() was called.")

    monkeypatch.setattr(node_module, "SingleThreadedExecutor", RacingExecutor)
    options = NodeOptions(checkpoint=mapper.checkpoint, session_out=tmp_path / "session", refit_workers=1,
                          pose_type="geometry_msgs/msg/PoseStamped", features_topic="/place_features",
                          features_type="std_msgs/msg/Float64MultiArray")
    try:
        if shut_down:
            meta, smap = node_module.run_node(options, mapper, [])
            assert smap is None and meta["counts"] == {"images": 0, "utterances": 0}
        else:
            with pytest.raises(RuntimeError, match="wait set"):
                node_module.run_node(options, mapper, [])
        assert (tmp_path / "session" / "session.json").is_file() and not rclpy.ok()
    finally:
        if rclpy.ok():  # the default context run_node initialised, whatever failed
            rclpy.shutdown()


def test_where_before_any_map_and_goal_rules(mapper, room1dk5, checkpoint, tmp_path):
    assert not where_goal(None, None, None, "kitchen")["goal"]
    assert "no semantic map yet" in where_goal(None, None, None, "kitchen")["reason"]
    assert "empty question" in where_goal(None, None, None, "  ")["reason"]
    # grid_data: image row 0 (the top) becomes the last grid row; 255 (unknown) becomes -1
    img = np.array([[1, 2], [255, 100]], np.uint8)
    assert grid_data(img).tolist() == [-1, 100, 1, 2]


# =========================================================================== bad input


def test_bad_input_is_counted_logged_and_kept(ros, room1dk5, tmp_path, capfd):
    session_dir, map_yaml = room1dk5
    rec, occ = read_session(session_dir), read_map(map_yaml)
    r = ros()
    p, live = r.player, r.node.live
    # words before the first pose: held; the one within --pose-tolerance takes the first pose, the other is kept
    p.publish_words("early")
    r.spin(until=lambda: live.counts["words"] >= 1)
    r.spin(0.2)  # more than the 0.05 s tolerance
    p.publish_words("kitchen")
    r.spin(until=lambda: live.counts["words"] >= 2)
    x0, y0 = rec.word_xy[0]
    p.publish_pose(x0, y0)
    r.spin(until=lambda: live.counts["poses"] >= 1)
    # NaN poses, feature rows of another length, zero and negative rows, an empty utterance
    for bad in ((float("nan"), 1.0), (1.0, float("inf"))):
        msg = PoseStamped()
        msg.header.stamp = r.player.get_clock().now().to_msg()
        msg.pose.position.x, msg.pose.position.y = bad
        p.pub_pose.publish(msg)
    r.spin(until=lambda: live.counts["poses"] >= 3)
    p.publish_features(rec.features[0])
    p.publish_features(rec.features[0][:10])
    p.publish_features(np.zeros(rec.features.shape[1]))
    p.publish_features(-rec.features[0])
    p.publish_words("   ")
    p.publish_pose(x0, y0)
    r.spin(until=lambda: live.counts["feature_rows"] >= 4 and live.counts["words"] >= 3 and live.counts["poses"] >= 4)
    assert live.rejected["pose_not_finite"] == 2 and live.rejected["feature_length"] == 1
    assert live.rejected["feature_zero"] == 1 and live.rejected["feature_values"] == 1
    assert live.rejected["empty_words"] == 1 and live.rejected["before_first_pose"] == 1
    # no map yet: nothing published, nothing crashed; then the map arrives and the node maps
    assert not r.grids
    p.publish_map(occ)
    r.settle()
    assert r.node.smap.meta["utterances"]["total"] == 1 and len(r.grids) == 1
    # the map changes size mid-run (a SLAM map growing): the node refits on the new one
    grown = OccupancyMap(np.pad(occ.occupancy, ((0, 40), (0, 30)), constant_values=UNKNOWN), occ.resolution,
                         (occ.origin[0], occ.origin[1] - 40 * occ.resolution, occ.origin[2]))
    p.publish_map(grown)
    r.spin(until=lambda: live.counts["map_changes"] == 1)
    r.settle()
    assert len(r.grids) == 2 and (r.grids[-1].info.width, r.grids[-1].info.height) == grown.shape[::-1]
    err = capfd.readouterr().err
    for text in ("a pose with a NaN or infinite position (1 so far)", "whose length differs from the first row's",
                 "a word before the first pose", "stamped before the first pose", "the map changed from",
                 "an empty utterance (1 so far)"):
        assert text in err, text
    meta = r.node.save()
    assert meta["unused"] == {"before_first_pose": 1, "empty_words": 1, "feature_length": 1, "feature_values": 1,
                              "feature_zero": 1, "pose_not_finite": 2}
    unused = [json.loads(line) for line in (tmp_path / "session" / "unused.jsonl").read_text().splitlines()]
    assert [u["text"] for u in unused if u["reason"] == "before_first_pose"] == ["early"]
    assert len([u for u in unused if u["reason"] == "feature_length"][0]["values"]) == 10
    assert read_session(tmp_path / "session").utterances == ["kitchen"]
    assert len((tmp_path / "session" / "poses.csv").read_text().splitlines()) == 1 + 2  # the NaN ones: unused


def test_a_flood_of_words_is_kept_whole(ros, room1dk5, tmp_path):
    session_dir, map_yaml = room1dk5
    rec, occ = read_session(session_dir), read_map(map_yaml)
    r = ros()
    r.player.publish_map(occ)
    r.spin(until=lambda: r.node.live.occ_map is not None)
    words = list(rec.utterances) * 9  # 513 words as fast as the player can send them, at the places they were said
    order = [("word", i % len(rec.word_xy)) for i in range(len(words))]
    t0 = time.monotonic()
    for kind, i in order:
        r.player.publish_pose(*rec.word_xy[i])
        r.player.publish_words(rec.utterances[i])
        r.player.publish_pose(*rec.word_xy[i])
    r.spin(until=lambda: r.node.live.counts["words"] >= len(words), timeout=60)
    r.settle()
    assert r.node.live.counts["words"] == len(words) and r.node.live.n_words + r.node.live.n_pending == len(words)
    assert len(r.grids) < len(words) // 5, "refits coalesce under a flood"
    assert time.monotonic() - t0 < 60


def test_unposed_words_wait_for_the_pose_that_covers_them():
    live = LiveSession(pose_tolerance=0.05)
    live.add_pose(10 * NS, 0.0, 0.0)
    live.add_words(10 * NS + NS // 2, "sofa")  # after the last pose: waits
    assert live.place_pending() == (0, 0) and live.n_pending == 1
    live.add_pose(11 * NS, 2.0, 0.0)
    assert live.place_pending() == (1, 0)
    assert live._words.xy == [(1.0, 0.0)]  # interpolated half way, as import-bag does
    live.add_words(11 * NS + NS // 50, "bed")  # 20 ms after the last pose: within the tolerance
    assert live.place_pending() == (1, 0) and live._words.xy[-1] == (2.0, 0.0)
    with pytest.raises(ValueError, match="--pose-tolerance"):
        LiveSession(pose_tolerance=-1)


# =========================================================================== a bag, on simulated time


def test_a_bag_played_on_sim_time_gives_import_bags_session(ros, room1dk5, checkpoint, tmp_path):
    from rclpy.serialization import deserialize_message
    from rosbags.highlevel import AnyReader
    from rosgraph_msgs.msg import Clock
    from test_import_bag import sigverse_bags

    from spcomapgan.cli import main
    from spcomapgan.ros.node import message_class

    session_dir, map_yaml = room1dk5
    _, paths = sigverse_bags(tmp_path, "sqlite3", "std_msgs/msg/Float64MultiArray", session_dir, map_yaml)
    bag = paths[0]
    assert main(["import-bag", str(bag), "--out", str(tmp_path / "imported"), "--features-topic", "/features",
                 "-q"]) == 0
    r = ros(use_sim_time=True, features_topic="/features", pose_type="geometry_msgs/msg/PoseWithCovarianceStamped",
            player={"pose_topic": "/player_pose", "features_topic": "/player_features"})
    node = r.node
    clock = r.player.create_publisher(Clock, "/clock", 10)
    pubs = {"/map": r.player.pub_map, "/features": r.player.create_publisher(Float64MultiArray, "/features", 100),
            "/words": r.player.pub_words,
            "/amcl_pose": r.player.create_publisher(message_class("geometry_msgs/msg/PoseWithCovarianceStamped"),
                                                    "/amcl_pose", 100)}
    counted = {"/amcl_pose": "poses", "/features": "feature_rows", "/words": "words", "/map": "maps"}
    sent = dict.fromkeys(counted, 0)
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in pubs]
        for conn, t, raw in reader.messages(connections=conns):
            clock.publish(Clock(clock=rclpy.time.Time(nanoseconds=t).to_msg()))
            r.spin(until=lambda: node.get_clock().now().nanoseconds >= t, timeout=10)
            pubs[conn.topic].publish(deserialize_message(raw, message_class(conn.msgtype)))
            sent[conn.topic] += 1
            r.spin(until=lambda: node.live.counts[counted[conn.topic]] >= sent[conn.topic], timeout=10)
    r.settle()
    node.save()
    mine, theirs = read_session(tmp_path / "session"), read_session(tmp_path / "imported")
    assert np.array_equal(mine.word_xy, theirs.word_xy) and mine.utterances == theirs.utterances
    assert np.array_equal(mine.image_xy, theirs.image_xy) and np.array_equal(mine.features, theirs.features)
    a = _map_session(tmp_path / "imported", tmp_path / "imported" / "map.yaml", checkpoint, tmp_path / "a")
    assert np.array_equal(semantic_grid(a)[0], _grid(r.grids[-1]))


# =========================================================================== the command


def test_the_command_runs_saves_on_the_service_and_on_ctrl_c(room1dk5, checkpoint, tmp_path):
    from std_srvs.srv import Trigger

    session_dir, map_yaml = room1dk5
    rec, occ = read_session(session_dir), read_map(map_yaml)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "spcomapgan.cli", "ros2", "--checkpoint", str(checkpoint), "--session-out",
           str(tmp_path / "session"), "--out", str(tmp_path / "out"), "--features-topic", "/place_features",
           "--pose-topic", "/amcl_pose", "--conf", str(ROOT / "conf"), "-o", "experiment=smoke",
           "--keepout", "bathroom"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        player = SessionPlayer(context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(player)
        infos, masks = [], []
        player.create_subscription(String, "/semantic_map/info", lambda m: infos.append(json.loads(m.data)), 10)
        player.create_subscription(OccupancyGrid, "/keepout_mask", masks.append, 10)
        # every publisher matched to the node's subscription (the pose type is read from the graph first)
        assert spin_until(executor, lambda: all(pub.get_subscription_count() > 0 for pub in (
            player.pub_pose, player.pub_words, player.pub_features, player.pub_map)), 60), \
            proc.stderr.read() if proc.poll() is not None else "the node's subscriptions did not match"
        player.publish_map(occ)
        order = observation_order(rec)
        player.play(rec, order, rate=400.0)
        n_words = len(rec.word_xy)
        assert spin_until(executor, lambda: infos and infos[-1]["words"] == n_words, 60), infos[-1:]
        client = player.create_client(Trigger, "/spcomapgan/save_session")
        assert client.wait_for_service(timeout_sec=10)
        future = client.call_async(Trigger.Request())
        assert spin_until(executor, future.done, 30)
        assert future.result().success and "57 utterances" in future.result().message
        assert masks and set(np.unique(_grid(masks[-1]))) <= {0, 100}
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        rclpy.shutdown(context=context)
    assert proc.returncode == 0, err
    assert "saved 196 image rows and 57 utterances" in out
    again = _map_session(tmp_path / "session", tmp_path / "session" / "map.yaml", checkpoint, tmp_path / "again")
    with np.load(tmp_path / "out" / "semantic_map.npz") as z:
        assert np.array_equal(z["labels"], again.labels)
    assert (tmp_path / "out" / "keepout_mask.yaml").is_file()


def test_the_command_refuses_bad_options_before_starting(checkpoint, tmp_path, capsys):
    from spcomapgan.cli import main

    base = ["ros2", "--checkpoint", str(checkpoint), "--session-out", str(tmp_path / "s"), "--conf", str(ROOT / "conf")]
    assert main(base) == 2
    assert "give exactly one source of image features" in capsys.readouterr().err
    assert main(base + ["--features-topic", "/f", "--pose-tolerance", "nan"]) == 2
    assert "--pose-tolerance" in capsys.readouterr().err
    assert main(base + ["--features-topic", "/f", "--keepout", "garage"]) == 2
    assert "unknown class" in capsys.readouterr().err
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("a user's file")
    assert main(base[:4] + [str(tmp_path / "mine"), "--features-topic", "/f"]) == 2
    assert "is not an earlier output" in capsys.readouterr().err


def test_images_through_the_scene_cnn_and_one_it_fails_on(ros, room1dk5, tmp_path, capfd):
    from sensor_msgs.msg import CompressedImage
    from test_import_bag import _alexnet_weights

    session_dir, map_yaml = room1dk5
    rec, occ = read_session(session_dir), read_map(map_yaml)
    weights = tmp_path / "alexnet.pth"
    _alexnet_weights(weights, 4)
    r = ros(features_topic=None, features_type="auto", image_topic="/camera/compressed", scene_cnn=weights,
            image_type="sensor_msgs/msg/CompressedImage")
    live, p = r.node.live, r.player
    camera = p.create_publisher(CompressedImage, "/camera/compressed", 10)
    jpeg = (session_dir / "img_0" / "00001.jpg").read_bytes()
    p.publish_map(occ)
    x, y = rec.word_xy[0]
    p.publish_pose(x, y)
    r.spin(until=lambda: live.counts["poses"] >= 1)
    for data in (jpeg, b"not a jpeg", jpeg):
        msg = CompressedImage(format="jpeg", data=list(data))
        msg.header.stamp = p.get_clock().now().to_msg()
        camera.publish(msg)
    p.publish_words(rec.utterances[0])
    p.publish_pose(x, y)
    r.spin(until=lambda: live.counts["images"] >= 3 and live.n_images == 2, timeout=60)
    r.settle()
    assert live.rejected["image_failed"] == 1 and live.feature_length == 4
    assert "the scene CNN failed on an image" in capfd.readouterr().err
    assert r.node.smap.meta["images"]["total"] == 2
    meta = r.node.save()
    assert meta["unused"] == {"image_failed": 1} and meta["counts"]["images"] == 2
