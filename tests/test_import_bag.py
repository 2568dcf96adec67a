"""``spcomapgan import-bag`` (spcomapgan.ros.bags, .bag_tracks) through :func:`spcomapgan.cli.main`.

Bags are written here with rosbags' writers (ROS 1, ROS 2 sqlite3 and MCAP). The SIGVerse tests
(skipped without the shared data) publish the recorded session of room1dk5 as a robot would:
at each recorded step the robot stands still for 2 s (a pose at the start and at the end of the
stop), its feature row (and for the first steps its real camera JPEG) comes 0.5 s into the stop,
a word said there 1 s into it; so interpolation must give back the recorded positions exactly.
The synthetic tests (no shared data) drive a robot along a line at 0.2 m/s for the image path,
thinning, stamps, the tf chain and every bad input.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, shared_dataset
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from test_session_mapping import smoke_checkpoint_path

from spcomapgan.cli import main
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.observe.scene_cnn import AlexNet, classify
from spcomapgan.ros.bag_tracks import Track, thin_rows
from spcomapgan.ros.mapserver import (
    OccupancyMap,
    occupancy_image,
    read_map,
    write_map,
)
from spcomapgan.sessions.session import (
    read_csv_session,
    read_spcomapping,
    write_csv_session,
)

NS = 1_000_000_000
KINDS = ("ros1", "sqlite3", "mcap")
CONF = str(ROOT / "conf")
SMOKE = ["--conf", CONF, "-o", "experiment=smoke", "-q"]
IMAGE_TOPIC = "/camera/rgb/image_raw/compressed"
N_IMAGES = 3  # real JPEGs per SIGVerse trial (the first steps), to keep the test fast

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


# =========================================================================== writing bags


class Msgs:
    """Message builders for one bag kind (ROS 1 headers carry a seq)."""

    def __init__(self, kind: str):
        self.kind = kind
        self.ts = get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)
        if "tf2_msgs/msg/TFMessage" not in self.ts.types:  # the ROS 1 store lacks it
            self.ts.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"))
        self.T = self.ts.types

    def serialize(self, msg, msgtype):
        return self.ts.serialize_ros1(msg, msgtype) if self.kind == "ros1" else self.ts.serialize_cdr(msg, msgtype)

    def time(self, ns):
        return self.T["builtin_interfaces/msg/Time"](sec=ns // NS, nanosec=ns % NS)

    def header(self, ns, frame="map"):
        extra = {"seq": 0} if self.kind == "ros1" else {}
        return self.T["std_msgs/msg/Header"](stamp=self.time(ns), frame_id=frame, **extra)

    def pose(self, x, y, yaw=0.0):
        T = self.T
        return T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
                                           orientation=self.quat(yaw))

    def quat(self, yaw):
        return self.T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=float(np.sin(yaw / 2)), w=float(np.cos(yaw / 2)))

    def pose_cov(self, ns, x, y):
        T = self.T
        return T["geometry_msgs/msg/PoseWithCovarianceStamped"](
            header=self.header(ns), pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=self.pose(x, y),
                                                                                   covariance=np.zeros(36)))

    def string(self, text):
        return self.T["std_msgs/msg/String"](data=text)

    def array(self, row, msgtype="std_msgs/msg/Float32MultiArray"):
        dtype = np.float32 if "Float32" in msgtype else np.float64
        layout = self.T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        return self.T[msgtype](layout=layout, data=np.asarray(row, dtype=dtype))

    def compressed(self, ns, data: bytes):
        return self.T["sensor_msgs/msg/CompressedImage"](header=self.header(ns, "camera"), format="jpeg",
                                                         data=np.frombuffer(data, dtype=np.uint8))

    def image(self, ns, pixels, encoding):
        h, w = pixels.shape[:2]
        step = w * (1 if pixels.ndim == 2 else pixels.shape[2])
        return self.T["sensor_msgs/msg/Image"](header=self.header(ns, "camera"), height=h, width=w, encoding=encoding,
                                               is_bigendian=0, step=step, data=pixels.reshape(-1).copy())

    def grid(self, occ_map):
        values = np.full(occ_map.shape, -1, dtype=np.int8)
        values[occ_map.occupancy == FREE] = 0
        values[occ_map.occupancy == OCCUPIED] = 100
        h, w = occ_map.shape
        info = self.T["nav_msgs/msg/MapMetaData"](map_load_time=self.time(0), resolution=occ_map.resolution, width=w,
                                                  height=h, origin=self.pose(*occ_map.origin))
        return self.T["nav_msgs/msg/OccupancyGrid"](header=self.header(1), info=info, data=values[::-1].reshape(-1))

    def tf(self, ns, parent, child, xyz, yaw):
        T = self.T
        tr = T["geometry_msgs/msg/Transform"](translation=T["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
                                              rotation=self.quat(yaw))
        st = T["geometry_msgs/msg/TransformStamped"](header=self.header(ns, parent), child_frame_id=child, transform=tr)
        return T["tf2_msgs/msg/TFMessage"](transforms=[st])


def write_bag(base, kind, topics):
    """``topics``: {topic: (msgtype, [(receive time ns, message), ...])} -> the bag's path."""
    m = Msgs(kind)
    path = base.parent / (base.name + ".bag") if kind == "ros1" else base
    writer = (Writer1(path) if kind == "ros1" else
              Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3))
    with writer:
        conns = {t: writer.add_connection(t, mt, typestore=m.ts) for t, (mt, _) in topics.items()}
        events = sorted(((t_ns, i, topic) for topic, (_, msgs) in topics.items() for i, (t_ns, _) in enumerate(msgs)))
        for t_ns, i, topic in events:
            msgtype, msgs = topics[topic]
            writer.write(conns[topic], t_ns, m.serialize(msgs[i][1], msgtype))
    return path


def run(*argv) -> int:
    return main(["import-bag", *map(str, argv), "-q"])


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("spcomapgan import-bag: error: "), err
    return lines[0]


# =========================================================================== SIGVerse recordings as bags


@pytest.fixture(scope="module")
def sigverse():
    root = shared_dataset("spcomapping_sigverse")
    return root / "room1dk5", root / "map" / "room1dk5.yaml"


def _word_rows(rec, k):
    """The within-trial step at which each word of trial k was said (its position equals that step's)."""
    xy = rec.image_xy[rec.image_trial == k]
    rows, prev = [], 0
    for p in rec.word_xy[rec.word_trial == k]:
        match = np.flatnonzero((xy == p).all(axis=1) & (np.arange(len(xy)) >= prev))
        assert match.size, f"a word of trial {k} was said away from every recorded step"
        rows.append(int(match[0]))
        prev = rows[-1]
    return rows


def sigverse_bags(tmp, kind, feature_type, session_dir, map_yaml):
    """Trials 0, 1, 2 of the recorded session as three bags of ``kind``; returns their paths."""
    rec = read_spcomapping(session_dir)
    m = Msgs(kind)
    grid = m.grid(read_map(map_yaml))
    paths = []
    for k in rec.trials:
        xy, feats = rec.image_xy[rec.image_trial == k], rec.features[rec.image_trial == k]
        start = (1_700_000_000 + 10_000 * k) * NS
        stop = [start + i * 4 * NS for i in range(len(xy))]
        poses = [(s + dt, m.pose_cov(s + dt, *p)) for s, p in zip(stop, xy) for dt in (0, 2 * NS)]
        features = [(s + NS // 2, m.array(f, feature_type)) for s, f in zip(stop, feats)]
        images = [(stop[i] + 7 * NS // 10, m.compressed(stop[i] + NS // 2,
                                                        (session_dir / f"img_{k}" / f"{i + 1:05d}.jpg").read_bytes()))
                  for i in range(N_IMAGES)]
        words = [(stop[r] + NS + j * 1000, m.string(w))
                 for j, (r, w) in enumerate(zip(_word_rows(rec, k), np.array(rec.utterances)[rec.word_trial == k]))]
        paths.append(write_bag(tmp / f"trial{k}_{kind}", kind, {
            "/map": ("nav_msgs/msg/OccupancyGrid", [(start, grid)]),
            "/amcl_pose": ("geometry_msgs/msg/PoseWithCovarianceStamped", poses),
            "/features": (feature_type, features),
            IMAGE_TOPIC: ("sensor_msgs/msg/CompressedImage", images),
            "/words": ("std_msgs/msg/String", words)}))
    return rec, paths


FEATURE_TYPE = {"ros1": "std_msgs/msg/Float32MultiArray", "sqlite3": "std_msgs/msg/Float64MultiArray",
                "mcap": "std_msgs/msg/Float32MultiArray"}


@pytest.fixture(scope="module")
def imported(sigverse, tmp_path_factory):
    """{kind: (recorded session, bag paths, SESSION_DIR)} after import-bag of each kind's bags."""
    session_dir, map_yaml = sigverse
    out = {}
    for kind in KINDS:
        tmp = tmp_path_factory.mktemp(f"bags_{kind}")
        rec, paths = sigverse_bags(tmp, kind, FEATURE_TYPE[kind], session_dir, map_yaml)
        assert run(*paths, "--out", tmp / "session", "--features-topic", "/features") == 0
        out[kind] = (rec, paths, tmp / "session")
    return out


def _expected(rec, kind):
    """The recorded session as the bags carry it (Float32 rows round the features)."""
    if FEATURE_TYPE[kind].endswith("Float32MultiArray"):
        rec = type(rec)(**{**rec.__dict__, "features": rec.features.astype(np.float32).astype(np.float64)})
    return rec


@pytest.mark.parametrize("kind", KINDS)
def test_sigverse_bags_give_back_the_recorded_rows(imported, sigverse, kind):
    rec, paths, out = imported[kind]
    want = _expected(rec, kind)
    got = read_csv_session(out)
    assert np.array_equal(got.image_xy, want.image_xy)  # exactly: stamps inside stops of equal poses
    assert np.array_equal(got.features, want.features)
    assert np.array_equal(got.image_trial, want.image_trial)
    assert np.array_equal(got.word_xy, want.word_xy)
    assert got.utterances == want.utterances and np.array_equal(got.word_trial, want.word_trial)
    # the map: written as map.yaml + map.pgm, the same grid as the recorded map
    want_map, got_map = read_map(sigverse[1]), read_map(out / "map.yaml")
    assert (out / "map.pgm").read_bytes().startswith(b"P5")
    assert np.array_equal(got_map.occupancy, want_map.occupancy)
    assert got_map.resolution == want_map.resolution and got_map.origin == want_map.origin
    meta = json.loads((out / "session.json").read_text())
    assert meta["created_by"] == "spcomapgan import-bag" and meta["features"]["length"] == 205
    for t, path in zip(meta["trials"], paths):
        k = t["trial"]
        assert t["bag"] == str(path) and t["storage"] == {"ros1": "rosbag1"}.get(kind, kind)
        assert t["images"]["kept"] == t["images"]["messages"] == (rec.image_trial == k).sum()
        assert t["utterances"]["kept"] == (rec.word_trial == k).sum()
        assert t["poses"]["samples"] == 2 * (rec.image_trial == k).sum()
        assert t["topics"]["features"] == {"topic": "/features", "type": FEATURE_TYPE[kind]}
        assert IMAGE_TOPIC not in t["messages"]  # not read: the features come from the features topic
    assert meta["counts"]["images"] == len(rec.image_xy) and meta["map"]["topic"] == "/map"


def test_storage_kinds_give_the_same_bytes(imported):
    a, b = imported["ros1"][2], imported["mcap"][2]  # both carry Float32 rows
    for name in ("observations.csv", "features.npy", "map.yaml", "map.pgm"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def _npz(path):
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _map_session(session_dir, map_yaml, ckpt, out):
    assert main(["map-session", str(session_dir), "--map", str(map_yaml), "--checkpoint", str(ckpt),
                 "--out", str(out), *SMOKE]) == 0
    return _npz(out / "semantic_map.npz")


def test_map_session_of_imported_bags_equals_the_recorded_session(imported, sigverse, tmp_path_factory):
    ckpt = smoke_checkpoint_path(tmp_path_factory)
    tmp = tmp_path_factory.mktemp("maps")
    session_dir, map_yaml = sigverse
    # Float64 rows (sqlite3): the SpCoMapping layout itself, whose rows the bags reproduce exactly
    out64 = imported["sqlite3"][2]
    ref = _map_session(session_dir, map_yaml, ckpt, tmp / "ref64")
    got = _map_session(out64, out64 / "map.yaml", ckpt, tmp / "got64")
    # Float32 rows (MCAP): the CSV session of the recording with float32-rounded features
    write_csv_session(tmp / "csv32", _expected(imported["mcap"][0], "mcap"))
    ref32 = _map_session(tmp / "csv32", map_yaml, ckpt, tmp / "ref32")
    out32 = imported["mcap"][2]
    got32 = _map_session(out32, out32 / "map.yaml", ckpt, tmp / "got32")
    for want, have in ((ref, got), (ref32, got32)):
        assert sorted(want) == sorted(have)
        for key in want:
            if key != "meta":  # meta names the session folder and map file
                assert np.array_equal(want[key], have[key], equal_nan=want[key].dtype.kind == "f"), key
        assert (want["labels"] >= 0).sum() > 1000
    assert not np.array_equal(ref["word_probs"], np.zeros_like(ref["word_probs"]))


def _alexnet_weights(path, n_classes=5):
    torch.manual_seed(0)
    model = AlexNet(n_classes, hidden=64).eval()
    torch.save({"arch": "alexnet", "state_dict": {"module." + k: v for k, v in model.state_dict().items()}}, path)
    return model


def test_sigverse_images_through_the_scene_cnn(imported, sigverse, tmp_path):
    rec, paths, _ = imported["mcap"]
    model = _alexnet_weights(tmp_path / "alexnet_places.pth.tar")
    out = tmp_path / "session"
    assert run(*paths, "--out", out, "--image-topic", IMAGE_TOPIC, "--scene-cnn", tmp_path / "alexnet_places.pth.tar") == 0
    got = read_csv_session(out)
    assert got.features.shape == (3 * N_IMAGES, 5)
    np.testing.assert_allclose(got.features.sum(1), 1.0, atol=1e-9)
    files, xy = [], []
    for k in rec.trials:
        files += [sigverse[0] / f"img_{k}" / f"{i + 1:05d}.jpg" for i in range(N_IMAGES)]
        xy.append(rec.image_xy[rec.image_trial == k][:N_IMAGES])
    assert np.array_equal(got.image_xy, np.concatenate(xy))
    np.testing.assert_allclose(got.features, classify(model, files), atol=1e-12)
    meta = json.loads((out / "session.json").read_text())
    assert meta["features"]["source"] == "scene_cnn" and meta["features"]["arch"] == "alexnet"


# =========================================================================== synthetic bags

SPEED = 0.2  # m/s along x
T0 = 1_700_000_000 * NS


def _small_map():
    occ = np.full((40, 60), FREE, np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = OCCUPIED
    occ[:3, :3] = UNKNOWN
    return OccupancyMap(occ, 0.1, (-1.0, -2.0, 0.0))


def line_bag(tmp, kind="sqlite3", name="line", *, n_poses=21, images=None, feature_times=(1.0, 5.0, 9.0),
             word_times=(2.0, 6.5), pose_times=None, pose_received=None, topics=None, image_delay=0.3):
    """A robot at x = 0.2 m/s * t (t in s from T0), poses every 0.5 s unless ``pose_times`` (s),
    received at their stamps unless ``pose_received`` (s).

    ``images``: list of (header stamp s, BGR pixels, encoding) on /camera/image_raw, received
    ``image_delay`` s after their stamp; feature rows (K = 3) and words are received at their times.
    """
    m = Msgs(kind)
    pose_times = np.arange(n_poses) * 0.5 if pose_times is None else np.asarray(pose_times, float)
    at = [T0 + round(t * NS) for t in pose_times]
    received = at if pose_received is None else [T0 + round(t * NS) for t in pose_received]
    spec = {
        "/map": ("nav_msgs/msg/OccupancyGrid", [(T0, m.grid(_small_map()))]),
        "/amcl_pose": ("geometry_msgs/msg/PoseWithCovarianceStamped",
                       [(r, m.pose_cov(a, SPEED * t, 0.5)) for r, a, t in zip(received, at, pose_times)]),
        "/features": ("std_msgs/msg/Float32MultiArray",
                      [(T0 + round(t * NS), m.array([0.5, 0.25, 0.25])) for t in feature_times]),
        "/words": ("std_msgs/msg/String", [(T0 + round(t * NS), m.string(f"kitchen {i}")) for i, t in
                                           enumerate(word_times)])}
    if images is not None:
        spec["/camera/image_raw"] = ("sensor_msgs/msg/Image", [
            (T0 + round((t + image_delay) * NS), m.image(T0 + round(t * NS), px, enc)) for t, px, enc in images])
    spec.update(topics or {})
    return write_bag(tmp / name, kind, spec)


def test_features_topic_positions_and_map(tmp_path):
    bag = line_bag(tmp_path, "ros1")
    out = tmp_path / "s"
    assert run(bag, "--out", out, "--features-topic", "features") == 0  # a topic name without its slash
    s = read_csv_session(out)
    np.testing.assert_allclose(s.image_xy, [[SPEED * t, 0.5] for t in (1.0, 5.0, 9.0)], atol=1e-12)
    np.testing.assert_allclose(s.word_xy, [[SPEED * 2.0, 0.5], [SPEED * 6.5, 0.5]], atol=1e-12)
    assert s.utterances == ["kitchen 0", "kitchen 1"]
    assert np.array_equal(read_map(out / "map.yaml").occupancy, _small_map().occupancy)
    again = tmp_path / "again"  # the same bytes on a second import (no timestamps, no folder names)
    assert run(bag, "--out", again, "--features-topic", "features") == 0
    assert sorted(p.name for p in again.iterdir()) == [".spcomapgan-output.json", "features.npy", "map.pgm", "map.yaml",
                                                      "observations.csv", "session.json"]
    assert all((again / p.name).read_bytes() == p.read_bytes() for p in out.iterdir())
    # --map instead of the topic: copied as given; a rerun replaces an earlier import-bag output whole
    (out / "stale.txt").write_text("x")
    write_map(tmp_path / "m" / "home.yaml", occupancy_image(_small_map().occupancy), 0.1, (-1.0, -2.0))
    assert run(bag, "--out", out, "--features-topic", "/features", "--map", tmp_path / "m" / "home.yaml") == 0
    assert not (out / "stale.txt").exists() and (out / "map.png").is_file()
    assert np.array_equal(read_map(out / "map.yaml").occupancy, _small_map().occupancy)
    assert json.loads((out / "session.json").read_text())["map"]["source"] == "file"


def test_image_path_thinning_and_stamps(tmp_path):
    rng = np.random.default_rng(0)
    times = np.arange(20) * 0.5
    pixels = [rng.integers(0, 256, (24, 32, 3), dtype=np.uint8) for _ in times]
    encs = ["bgr8", "rgb8", "mono8", "bgra8"]
    msgs = []
    for i, (t, px) in enumerate(zip(times, pixels)):
        enc = encs[i % 4]
        data = {"bgr8": px, "rgb8": px[:, :, ::-1], "mono8": px[:, :, 0],
                "bgra8": np.dstack([px, np.full(px.shape[:2], 255, np.uint8)])}[enc]
        msgs.append((t, np.ascontiguousarray(data), enc))
    bag = line_bag(tmp_path, "mcap", images=msgs)
    model = _alexnet_weights(tmp_path / "w.pth", 4)
    decoded = [px if e != "mono8" else px[:, :, 0] for (_, _, e), px in zip(msgs, pixels)]

    def imported(*extra):
        out = tmp_path / f"s{len(list(tmp_path.iterdir()))}"
        assert run(bag, "--out", out, "--image-topic", "/camera/image_raw", "--scene-cnn", tmp_path / "w.pth",
                   *extra) == 0
        return read_csv_session(out), json.loads((out / "session.json").read_text())

    s, meta = imported()
    assert s.features.shape == (20, 4)
    np.testing.assert_allclose(s.features, classify(model, decoded), atol=1e-12)  # every encoding decoded right
    np.testing.assert_allclose(s.image_xy[:, 0], SPEED * times, atol=1e-12)  # header stamps, not receive times
    s_recv, _ = imported("--clock", "receive")
    np.testing.assert_allclose(s_recv.image_xy[:, 0], SPEED * (times + 0.3), atol=1e-12)
    np.testing.assert_allclose(s_recv.word_xy, s.word_xy)  # words: always the receive time
    for extra, step in ((("--image-every", "1.2"), 3), (("--min-move", "0.35"), 4),
                        (("--image-every", "1.2", "--min-move", "0.35"), 4),
                        (("--image-every", "2.2", "--min-move", "0.35"), 5)):
        thin, meta = imported(*extra)
        keep = np.arange(0, 20, step)
        np.testing.assert_allclose(thin.image_xy[:, 0], SPEED * times[keep], atol=1e-12, err_msg=str(extra))
        np.testing.assert_allclose(thin.features, s.features[keep], atol=1e-12)
        assert meta["trials"][0]["images"]["thinned"] == 20 - len(keep)
        assert len(thin.word_xy) == 2  # utterances are never thinned


def test_features_path_does_not_load_torch():
    from spcomapgan.observe.scene_cnn import ARCHS
    from spcomapgan.ros.bags import SCENE_CNN_ARCHS

    assert SCENE_CNN_ARCHS == ARCHS
    code = "import sys, spcomapgan.ros.bags; assert 'torch' not in sys.modules"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_track_helpers():
    tr = Track(np.array([0, 10, 10, 20]) * NS, [[0, 0], [1, 2], [3, 3], [5, 3]], "t")
    xy, before, after = tr.locate(np.array([-1, 0, 5, 10, 15, 20, 21]) * NS)
    np.testing.assert_allclose(xy[1:6], [[0, 0], [0.5, 1], [3, 3], [4, 3], [5, 3]])
    assert before.tolist() == [True] + [False] * 6 and after.tolist() == [False] * 6 + [True]
    keep = thin_rows(np.arange(6) * NS, np.c_[np.arange(6) * 0.1, np.zeros(6)], 2 * NS, 0.0)
    assert keep.tolist() == [True, False, True, False, True, False]


def test_track_locate_tolerance():
    """Within ``tolerance_ns`` of an end: that end pose exactly, unflagged; beyond it: flagged as before."""
    tr = Track(np.array([10, 15, 20]) * NS, [[0.1, 0.2], [0.3, 0.4], [0.7, 0.9]], "t")
    stamps = np.array([10 * NS - 6, 10 * NS - 5, 10 * NS, 15 * NS, 20 * NS, 20 * NS + 5, 20 * NS + 6])
    xy, before, after = tr.locate(stamps, tolerance_ns=5)
    assert before.tolist() == [True] + [False] * 6 and after.tolist() == [False] * 6 + [True]
    assert np.array_equal(xy[:3], [[0.1, 0.2]] * 3) and np.array_equal(xy[3], [0.3, 0.4])  # exactly the end pose
    assert np.array_equal(xy[4:], [[0.7, 0.9]] * 3)
    for args in ((), (0,), (np.int64(0),)):  # 0 (the default): every stamp outside the span is flagged
        _, b0, a0 = tr.locate(stamps, *args)
        assert b0.tolist() == [True, True] + [False] * 5 and a0.tolist() == [False] * 5 + [True, True]
    one = Track([7 * NS], [[1.5, -2.0]], "one")  # a single pose: both ends at once
    xy, before, after = one.locate(np.array([7 * NS - 1, 7 * NS + 1, 7 * NS + 2]), 1)
    assert np.array_equal(xy, [[1.5, -2.0]] * 3) and before.tolist() == [False] * 3
    assert after.tolist() == [False, False, True]
    _, before, after = tr.locate(np.array([0, 2**62]), 10**30)  # a huge tolerance flags nothing (no overflow)
    assert not before.any() and not after.any()
    for bad in (-1, 1.5, float("nan"), float("inf"), True, "5"):
        with pytest.raises(ValueError, match="tolerance_ns must be an integer >= 0"):
            tr.locate(stamps, bad)


def test_tf_chain(tmp_path):
    """map -> odom (moving slowly, rotated 90 deg) -> base_footprint (odometry) -> base_link (static)."""
    m = Msgs("ros1")
    ts = np.arange(0, 10.01, 0.1)
    tf = [(T0 + round(t * NS), m.tf(T0 + round(t * NS), "odom", "base_footprint", (0.1 * t, 0.0, 0.0), 0.0))
          for t in ts]
    tf += [(T0 + round(t * NS) + 1, m.tf(T0 + round(t * NS), "/map", "odom", (1.0 + 0.01 * t, 2.0, 0.0), np.pi / 2))
           for t in np.arange(0, 11.0, 1.0)]
    static = [(T0, m.tf(T0, "base_footprint", "base_link", (0.05, 0.0, 0.3), 0.0))]
    words = [(T0 + round(t * NS), m.string("bed")) for t in (0.55, 3.25, 7.0)]
    feats = [(T0 + round(t * NS), m.array([1.0, 0.0])) for t in (1.5, 9.95)]
    bag = write_bag(tmp_path / "tf", "ros1", {
        "/tf": ("tf2_msgs/msg/TFMessage", tf), "/tf_static": ("tf2_msgs/msg/TFMessage", static),
        "/words": ("std_msgs/msg/String", words), "/features": ("std_msgs/msg/Float32MultiArray", feats),
        "/map": ("nav_msgs/msg/OccupancyGrid", [(T0, m.grid(_small_map()))])})
    out = tmp_path / "s"
    assert run(bag, "--out", out, "--pose-topic", "tf", "--features-topic", "/features") == 0
    s = read_csv_session(out)

    def expected(t):  # map <- odom: rotate 90 deg, then translate
        return [1.0 + 0.01 * t - 0.0, 2.0 + 0.1 * t + 0.05]

    np.testing.assert_allclose(s.word_xy, [expected(t) for t in (0.55, 3.25, 7.0)], atol=1e-9)
    np.testing.assert_allclose(s.image_xy, [expected(t) for t in (1.5, 9.95)], atol=1e-9)
    meta = json.loads((out / "session.json").read_text())
    assert meta["trials"][0]["poses"]["source"] == "tf map -> base_link"
    # a robot frame the tree does not hold
    assert run(bag, "--out", tmp_path / "t", "--pose-topic", "tf", "--features-topic", "/features",
               "--frames", "map", "base_laser") == 2


# --------------------------------------------------------------------------- bad input


def _fails(capsys, out, *argv) -> str:
    assert run(*argv, "--out", out) == 2
    assert not out.exists()
    return one_error_line(capsys.readouterr().err)


def test_missing_topic_and_unsupported_type(tmp_path, capsys):
    bag = line_bag(tmp_path, "sqlite3")
    out = tmp_path / "s"
    line = _fails(capsys, out, bag, "--features-topic", "/features", "--words-topic", "/speech")
    assert str(bag) in line and "/speech" in line and "not in the bag" in line
    assert "/amcl_pose (geometry_msgs/msg/PoseWithCovarianceStamped, 21 msgs)" in line and "/words" in line
    line = _fails(capsys, out, bag, "--features-topic", "/features", "--pose-topic", "/words")
    assert "topic /words" in line and "std_msgs/msg/String is not supported for --pose-topic" in line
    line = _fails(capsys, out, bag, "--features-topic", "/amcl_pose")
    assert "not supported for --features-topic" in line
    line = _fails(capsys, out, bag)
    assert "--features-topic" in line and "--image-topic" in line


def test_rows_outside_the_poses(tmp_path, capsys):
    out = tmp_path / "s"
    early = line_bag(tmp_path, "sqlite3", "early", pose_times=np.arange(4, 21) * 0.5)
    line = _fails(capsys, out, early, "--features-topic", "/features")
    assert str(early) in line and "topic /features" in line and "1 message(s) before the first pose" in line
    assert "at stamp 1700000001.000000000 s" in line and "1.000 s later" in line
    assert "beyond --pose-tolerance (now 0.05 s): raise it, or --drop-unposed drops them" in line
    late = line_bag(tmp_path, "ros1", "late", n_poses=9)  # poses end at 4 s, rows at 5 and 9 s
    line = _fails(capsys, out, late, "--features-topic", "/features")
    assert "2 message(s) after the last pose" in line and "at stamp 1700000005.000000000 s" in line
    assert "--pose-tolerance (now 0.05 s)" in line
    # --drop-unposed: dropped and counted (the word at 6.5 s too)
    assert run(late, "--out", out, "--features-topic", "/features", "--drop-unposed") == 0
    t = json.loads((out / "session.json").read_text())["trials"][0]
    assert t["images"]["dropped_after_last_pose"] == 2 and t["images"]["kept"] == 1
    assert t["utterances"]["dropped_after_last_pose"] == 1 and t["utterances"]["kept"] == 1


def test_rows_within_the_pose_tolerance(tmp_path, capsys):
    """A classifier's rows lag their images: a row 20 ms before the first / 30 ms after the last
    pose takes that end pose exactly under the default --pose-tolerance 0.05 s; beyond it, the error."""
    out = tmp_path / "s"
    bag = line_bag(tmp_path, "mcap", "ends", pose_times=np.arange(4, 9) * 0.5,  # poses 2.0 .. 4.0 s
                   feature_times=(1.98, 3.0, 4.03), word_times=(2.5, 4.04))
    assert run(bag, "--out", out, "--features-topic", "/features") == 0
    s = read_csv_session(out)
    assert np.array_equal(s.image_xy, [[SPEED * 2.0, 0.5], [SPEED * 3.0, 0.5], [SPEED * 4.0, 0.5]])  # exactly
    assert np.array_equal(s.word_xy[1], [SPEED * 4.0, 0.5])
    meta = json.loads((out / "session.json").read_text())
    t = meta["trials"][0]
    assert t["images"]["end_pose_within_tolerance"] == 2 and t["images"]["kept"] == 3
    assert t["images"]["dropped_before_first_pose"] == t["images"]["dropped_after_last_pose"] == 0
    assert t["utterances"]["end_pose_within_tolerance"] == 1 and t["utterances"]["kept"] == 2
    assert meta["options"]["pose_tolerance"] == 0.05
    # --pose-tolerance 0: the rows outside the poses are the error again, naming the topic, stamp and option
    line = _fails(capsys, tmp_path / "t", bag, "--features-topic", "/features", "--pose-tolerance", "0")
    assert str(bag) in line and "topic /features at stamp 1700000001.980000000 s" in line
    assert "1 message(s) before the first pose (/amcl_pose starts 0.020 s later" in line
    assert "beyond --pose-tolerance (now 0 s): raise it, or --drop-unposed drops them" in line
    # 25 ms: the row 20 ms early takes the first pose, the one 30 ms late is beyond it
    line = _fails(capsys, tmp_path / "t", bag, "--features-topic", "/features", "--pose-tolerance", "0.025")
    assert "topic /features at stamp 1700000004.030000000 s" in line and "1 message(s) after the last pose" in line
    assert "(/amcl_pose ends 0.030 s earlier" in line and "--pose-tolerance (now 0.025 s)" in line
    assert run(bag, "--out", out, "--features-topic", "/features", "--pose-tolerance", "0.025", "--drop-unposed") == 0
    t = json.loads((out / "session.json").read_text())["trials"][0]
    assert t["images"]["end_pose_within_tolerance"] == 1 and t["images"]["dropped_after_last_pose"] == 1
    assert t["utterances"]["end_pose_within_tolerance"] == 0 and t["utterances"]["dropped_after_last_pose"] == 1
    assert np.array_equal(read_csv_session(out).image_xy, [[SPEED * 2.0, 0.5], [SPEED * 3.0, 0.5]])
    # a bad --pose-tolerance: one line, exit 2, before any bag is read
    for bad in ("-1", "nan", "inf"):
        line = _fails(capsys, tmp_path / "t", bag, "--features-topic", "/features", "--pose-tolerance", bad)
        assert "--pose-tolerance: expected a finite number >= 0, got" in line, bad


def test_clock_jump(tmp_path, capsys):
    times = np.r_[np.arange(10) * 0.5, np.arange(10) * 0.5 + 2.0]  # back by 2.5 s after 4.5 s
    bag = line_bag(tmp_path, "mcap", "jump", pose_times=times, pose_received=np.arange(20) * 0.5)
    line = _fails(capsys, tmp_path / "s", bag, "--features-topic", "/features")
    assert "topic /amcl_pose at stamp 1700000002.000000000 s" in line and "backwards by 2.500 s" in line
    # a small disorder (0.2 s < tolerance) is sorted out
    times = np.r_[0.0, 0.5, 0.3, np.arange(2, 21) * 0.5]
    ok = line_bag(tmp_path, "mcap", "jitter", pose_times=times, pose_received=np.arange(21) * 0.5)
    assert run(ok, "--out", tmp_path / "s", "--features-topic", "/features") == 0


def test_empty_bag_missing_path_and_occupied_out(tmp_path, capsys):
    empty = write_bag(tmp_path / "empty", "sqlite3", {"/amcl_pose": ("geometry_msgs/msg/PoseStamped", [])})
    line = _fails(capsys, tmp_path / "s", empty, "--features-topic", "/features")
    assert str(empty) in line and "empty bag" in line
    line = _fails(capsys, tmp_path / "s", tmp_path / "nope.bag", "--features-topic", "/features")
    assert "nope.bag" in line and "not found" in line
    bag = line_bag(tmp_path, "sqlite3")
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    assert run(bag, "--out", busy, "--features-topic", "/features") == 2
    assert "not an earlier output of import-bag" in one_error_line(capsys.readouterr().err)
    assert (busy / "notes.txt").read_text() == "mine" and len(list(busy.iterdir())) == 1
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary folder left


def test_map_message_with_an_absurd_resolution_names_the_bag():
    """map_server's bounds, checked on the message (not later, on a temporary map.yaml)."""
    from pathlib import Path
    from types import SimpleNamespace

    from spcomapgan.ros.bag_messages import grid_image
    from spcomapgan.ros.bag_tracks import BagError

    pose = SimpleNamespace(position=SimpleNamespace(x=0.0, y=0.0), orientation=SimpleNamespace(x=0.0, y=0.0, z=0.0, w=1.0))
    msg = SimpleNamespace(info=SimpleNamespace(height=2, width=2, resolution=1e-9, origin=pose), data=[0, 0, 100, -1])
    with pytest.raises(BagError, match=r"home\.bag.*/map.*resolution: 1e-09 m per pixel is out of range"):
        grid_image(msg, Path("home.bag"), "/map", 5)
