"""``spcomapgan ros2`` on a running "robot": map-update latency, memory over an hour, messages per second.

Run by hand (never by CI), on an idle machine::

    python benchmarks/ros2_latency.py --checkpoint data/models/sngan_path/generator.pt [--hour-s 3600] [--speed 10]

The node runs as a user runs it, ``spcomapgan ros2`` in its own process; this script is the robot
(:class:`spcomapgan.ros.replay.SessionPlayer`): it publishes the map, and per observation a pose,
the feature row or utterance and the pose again, one observation every ``--step-s`` seconds of
robot time (default 2 s), ``--speed`` times faster than real time. Recorded sessions have no clock
of their own, so this pace is the assumption behind "real time".

1. **latency**: from an utterance's publication to the receipt of the ``/semantic_map/info`` of the
   first map that contains it (p50 / p95 / max), on room1dk5 (all trials) and on the taught home
   3LDK_01 (all 150 taught positions, ``--taught-home`` settings), with the node's refits in one
   thread and in two worker processes (``--refit-workers``); plus whether the last published grid
   equals ``map-session``'s on the same observations;
2. **memory**: the node's resident memory (``/proc/<pid>/status`` VmRSS) every ``--sample-s`` while
   room1dk5 is replayed in a loop for ``--hour-s`` seconds of robot time;
3. **throughput**: bursts of feature rows (with a pose each) at rising rates for ``--burst-s`` wall
   seconds each; a rate is kept up with when every row arrives (the node's ``received`` counts).

Prints the figures and writes them as JSON to ``--out`` (default ``reports/ros2/latency.json``);
with the figures it draws ``rviz_view.png`` there: the last published grid and region markers as
RViz would show them, rendered from the received messages.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import yaml

os.environ.setdefault("ROS_DOMAIN_ID", str(11 + os.getpid() % 80))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import rclpy  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from spcomapgan.core import io  # noqa: E402
from spcomapgan.core.config import load_params  # noqa: E402
from spcomapgan.core.render import class_colours  # noqa: E402
from spcomapgan.ros.mapserver import read_map  # noqa: E402
from spcomapgan.ros.replay import SessionPlayer, observation_order, spin_until  # noqa: E402
from spcomapgan.sessions.session import read_session  # noqa: E402
from spcomapgan.sessions.taught_homes import read_taught_home, taught_session, teach_index  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
JA_ALIASES = ROOT / "conf" / "session" / "aliases" / "ja.yaml"


class Robot:
    """The player and its subscriptions to what the node publishes."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.player = SessionPlayer(context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.player)
        self.infos, self.grids, self.markers = [], [], []
        self.player.create_subscription(String, "/semantic_map/info",
                                        lambda m: self.infos.append((time.perf_counter(), json.loads(m.data))), 100)
        self.player.create_subscription(OccupancyGrid, "/semantic_map", self.grids.append, 10)
        self.player.create_subscription(MarkerArray, "/semantic_regions", self.markers.append, 10)

    def spin(self, seconds: float) -> None:
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            self.executor.spin_once(timeout_sec=0.002)

    def wait(self, condition, timeout: float) -> bool:
        return spin_until(self.executor, condition, timeout)

    def close(self):
        self.executor.shutdown()
        self.player.destroy_node()
        rclpy.shutdown(context=self.context)


def matched(robot: "Robot") -> bool:
    """Every publisher of the player is matched to the node's subscription."""
    p = robot.player
    return all(pub.get_subscription_count() > 0 for pub in (p.pub_pose, p.pub_words, p.pub_features, p.pub_map))


def start_node(checkpoint: Path, out: Path, extra: list[str]) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "spcomapgan.cli", "ros2", "--checkpoint", str(checkpoint), "--session-out",
           str(out), "--features-topic", "/place_features", "--pose-type", "geometry_msgs/msg/PoseStamped",
           "--features-type", "std_msgs/msg/Float64MultiArray", *extra]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))


def stop_node(proc: subprocess.Popen) -> str:
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
    return err


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def replay(robot: Robot, session, occ, period_s: float, sample=None, loops: int = 1, t_end: float | None = None):
    """Publish ``session`` at one observation per ``period_s`` wall seconds; returns each utterance's
    publication time (perf_counter) in order. ``sample()`` is called about once a second."""
    p = robot.player
    p.publish_map(occ)
    robot.spin(0.5)
    said = []
    order = observation_order(session)
    next_t, last_sample = time.perf_counter(), 0.0
    for _ in range(loops):
        for kind, i in order:
            if t_end is not None and time.perf_counter() >= t_end:
                return said
            x, y = (session.image_xy if kind == "image" else session.word_xy)[i]
            p.publish_pose(x, y)
            if kind == "image":
                p.publish_features(session.features[i])
            else:
                p.publish_words(session.utterances[i])
                said.append(time.perf_counter())
            p.publish_pose(x, y)
            next_t += period_s
            while time.perf_counter() < next_t:
                robot.executor.spin_once(timeout_sec=max(0.0, min(0.01, next_t - time.perf_counter())))
            if sample is not None and time.perf_counter() - last_sample >= 1.0:
                last_sample = time.perf_counter()
                sample()
    return said


def latencies(said: list[float], infos: list[tuple[float, dict]]) -> np.ndarray:
    """Seconds from the k-th utterance's publication to the first info whose map holds >= k utterances."""
    out = []
    for k, t in enumerate(said, start=1):
        got = next((tr for tr, info in infos if info["words"] >= k and tr >= t), None)
        out.append(np.nan if got is None else got - t)
    return np.asarray(out)


def map_session_grid(session_dir: Path, map_yaml: Path, checkpoint: Path, taught: bool) -> np.ndarray:
    from spcomapgan.commands.map_session import map_session
    from spcomapgan.ros.semantic_topics import semantic_grid
    from spcomapgan.sessions.taught_homes import taught_settings

    params = load_params(ROOT / "params.yaml")
    session_cfg = dict(params["session"])
    if taught:
        session_cfg = taught_settings(dict(session_cfg, aliases=yaml.safe_load(JA_ALIASES.read_text())))
    with tempfile.TemporaryDirectory() as tmp:
        smap = map_session(session_dir, map_yaml, checkpoint, Path(tmp) / "out", infer_cfg=params["infer"],
                           session_cfg=session_cfg, show_progress=False)
    return semantic_grid(smap)[0]


def latency_run(name, session, occ, checkpoint, args, extra, reference: np.ndarray) -> dict:
    """``reference``: map-session's semantic grid of the same observations."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = start_node(checkpoint, Path(tmp) / "session", extra)
        robot = Robot()
        try:
            assert robot.wait(lambda: matched(robot), 60), "the node did not start"
            said = replay(robot, session, occ, args.step_s / args.speed)
            robot.wait(lambda: robot.infos and robot.infos[-1][1]["words"] >= len(said), 60)
            robot.spin(1.0)
            lat = latencies(said, robot.infos)
            final = np.frombuffer(bytes(robot.grids[-1].data), np.int8)
            equal = bool(np.array_equal(final, reference))
            fits = [info["fit_seconds"] for _, info in robot.infos]
        finally:
            robot_state = (robot.grids[-1] if robot.grids else None, robot.markers[-1] if robot.markers else None)
            robot.close()
            err = stop_node(proc)
        saved_ok = (Path(tmp) / "session" / "observations.csv").is_file()
        if name == "room1dk5" and robot_state[0] is not None:
            draw_rviz_view(robot_state[0], robot_state[1], args.out / "rviz_view.png")
    row = {"home": name, "utterances": len(said), "observations": len(session.image_xy) + len(session.word_xy),
           "updates": len(fits), "p50_s": round(float(np.nanpercentile(lat, 50)), 3),
           "p95_s": round(float(np.nanpercentile(lat, 95)), 3), "max_s": round(float(np.nanmax(lat)), 3),
           "missed": int(np.isnan(lat).sum()), "fit_s_mean": round(float(np.mean(fits)), 3),
           "final_map_equals_map_session": equal, "session_saved": saved_ok,
           "node_log_lines": len([ln for ln in err.splitlines() if ln.strip()])}
    print(json.dumps(row))
    return row


def memory_run(session, occ, checkpoint, args) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        proc = start_node(checkpoint, Path(tmp) / "session", [])
        robot = Robot()
        samples = []
        try:
            assert robot.wait(lambda: matched(robot), 60)
            wall = args.hour_s / args.speed
            t0 = time.perf_counter()

            def sample():
                samples.append((time.perf_counter() - t0, rss_mib(proc.pid)))

            said = replay(robot, session, occ, args.step_s / args.speed, sample, loops=10 ** 6, t_end=t0 + wall)
            robot.wait(lambda: robot.infos and robot.infos[-1][1]["words"] >= len(said), 60)
            sample()
            received = robot.infos[-1][1]["received"]
        finally:
            robot.close()
            stop_node(proc)
    t = np.array([s[0] for s in samples])
    m = np.array([s[1] for s in samples])
    first = m[t <= max(60.0, t[-1] * 0.1)]
    last = m[t >= t[-1] - max(60.0, t[-1] * 0.1)]
    row = {"robot_time_s": args.hour_s, "wall_s": round(float(t[-1]), 1), "utterances": len(said),
           "received": received, "rss_first_mib": round(float(first.mean()), 1),
           "rss_last_mib": round(float(last.mean()), 1), "rss_min_mib": round(float(m.min()), 1),
           "rss_max_mib": round(float(m.max()), 1),
           "growth_last_vs_first": round(float(last.mean() / first.mean() - 1.0), 4)}
    print(json.dumps(row))
    return row


def throughput_run(session, occ, checkpoint, args) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        proc = start_node(checkpoint, Path(tmp) / "session", [])
        robot = Robot()
        try:
            assert robot.wait(lambda: matched(robot), 60)
            p = robot.player
            p.publish_map(occ)
            robot.spin(0.5)
            sent_rows = sent_poses = 0
            for rate in args.rates:
                n = int(rate * args.burst_s)
                t0 = time.perf_counter()
                for j in range(n):
                    i = j % len(session.image_xy)
                    p.publish_pose(*session.image_xy[i])
                    p.publish_features(session.features[i])
                    sent_rows, sent_poses = sent_rows + 1, sent_poses + 1
                    target = t0 + (j + 1) / rate
                    while time.perf_counter() < target:
                        robot.executor.spin_once(timeout_sec=0.0)
                took = time.perf_counter() - t0
                p.publish_pose(*session.word_xy[0])
                p.publish_words(session.utterances[0])
                p.publish_pose(*session.word_xy[0])
                sent_poses += 2
                ok = robot.wait(lambda: robot.infos and robot.infos[-1][1]["received"]["feature_rows"] >= sent_rows,
                                30)
                got = robot.infos[-1][1]["received"] if robot.infos else {}
                row = {"rate_msgs_s": rate * 2, "feature_rows_s": rate, "sent_rows": sent_rows,
                       "received_rows": got.get("feature_rows"), "sent_poses": sent_poses,
                       "received_poses": got.get("poses"), "kept_up": bool(ok), "publish_s": round(took, 2)}
                print(json.dumps(row))
                rows.append(row)
                if not ok:
                    break
        finally:
            robot.close()
            stop_node(proc)
    return rows


def draw_rviz_view(grid: OccupancyGrid, markers: MarkerArray | None, path: Path, px_per_cell: int = 3) -> None:
    """The published grid (class colours, walls dark, unknown grey) and the region markers (outlines,
    labels), drawn from the messages: what RViz shows with a Map display and a MarkerArray display."""
    W, H, res = grid.info.width, grid.info.height, grid.info.resolution
    ox, oy = grid.info.origin.position.x, grid.info.origin.position.y
    data = np.frombuffer(bytes(grid.data), np.int8).reshape(H, W)[::-1]
    n = int(data[(data >= 0) & (data < 100)].max(initial=0)) + 1
    colours = class_colours(max(n, 1))
    img = np.full((H, W, 3), 205, np.uint8)
    img[data == 100] = (40, 40, 40)
    for k in range(n):
        img[data == k] = colours[k]
    s = px_per_cell
    img = cv2.resize(img, None, fx=s, fy=s, interpolation=cv2.INTER_NEAREST)

    def px(x, y):
        return int(round((x - ox) / res * s)), int(round((H - (y - oy) / res) * s))

    if markers is not None:
        for m in markers.markers:
            if m.ns == "semantic_outline":
                pts = np.array([px(p.x, p.y) for p in m.points], np.int32)
                cv2.polylines(img, [pts], False, (0, 0, 0), 1, cv2.LINE_AA)
        for m in markers.markers:
            if m.ns == "semantic_label":
                x, y = px(m.pose.position.x, m.pose.position.y)
                cv2.putText(img, m.text, (x - 30, y), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0), 1, cv2.LINE_AA)
    rows, cols = np.nonzero(np.asarray(data != -1))
    if rows.size:
        r0, r1, c0, c1 = rows.min() * s, (rows.max() + 1) * s, cols.min() * s, (cols.max() + 1) * s
        img = img[max(0, r0 - 20): r1 + 20, max(0, c0 - 20): c1 + 20]
    io.write_png(path, img)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", type=Path, default=ROOT / "data/models/sngan_path/generator.pt")
    ap.add_argument("--speed", type=float, default=10.0, help="times faster than real time (default 10)")
    ap.add_argument("--step-s", type=float, default=2.0, help="robot seconds per observation (default 2)")
    ap.add_argument("--hour-s", type=float, default=3600.0, help="robot seconds of the memory replay (default 3600)")
    ap.add_argument("--burst-s", type=float, default=5.0, help="wall seconds per throughput rate (default 5)")
    ap.add_argument("--rates", type=int, nargs="+", default=[100, 250, 500, 1000, 2000],
                    help="feature rows per second (each with a pose) (default 100 250 500 1000 2000)")
    ap.add_argument("--refit-workers", type=int, nargs="+", default=[1, 2],
                    help="the node's --refit-workers values the latency runs compare (default 1 2)")
    ap.add_argument("--skip", nargs="*", default=[], choices=("latency", "memory", "throughput"))
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "ros2")
    args = ap.parse_args(argv)
    if not SHARED.is_dir():
        print(f"skipped: {SHARED} (the shared data) is absent")
        return 0
    sig = SHARED / "spcomapping_sigverse"
    room, room_map = read_session(sig / "room1dk5"), sig / "map" / "room1dk5.yaml"
    occ = read_map(room_map)
    result = {"date": time.strftime("%Y-%m-%d"), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
              "load": os.getloadavg(), "speed": args.speed, "step_s": args.step_s, "checkpoint": str(args.checkpoint)}
    args.out.mkdir(parents=True, exist_ok=True)
    if "latency" not in args.skip:
        home_dir = SHARED / "spcotmhp_3ldk" / "3LDK_01"
        home = read_taught_home(home_dir)
        taught = taught_session(home, teach_index(len(home), "all", 0))
        want_room = map_session_grid(sig / "room1dk5", room_map, args.checkpoint, False)
        want_home = map_session_grid(home_dir, None, args.checkpoint, True)
        result["latency"] = []
        for workers in args.refit_workers:  # interleaved, so a drift of the machine hits both alike
            w = ["--refit-workers", str(workers)]
            result["latency"].append(dict(latency_run("room1dk5", room, occ, args.checkpoint, args, w,
                                                      want_room), refit_workers=workers))
            result["latency"].append(dict(latency_run(
                "3LDK_01 (taught, all)", taught, read_map(home.map_yaml), args.checkpoint, args,
                ["--taught-home", "--aliases", str(JA_ALIASES), *w], want_home), refit_workers=workers))
    if "memory" not in args.skip:
        result["memory"] = memory_run(room, occ, args.checkpoint, args)
    if "throughput" not in args.skip:
        result["throughput"] = throughput_run(room, occ, args.checkpoint, args)
    io.write_json(args.out / "latency.json", result)
    print(f"wrote {args.out / 'latency.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
