"""Replaying a recorded session into ``spcomapgan ros2`` over real ROS 2 topics (tests, benchmarks, demos).

:class:`SessionPlayer` is a node that publishes a map (``nav_msgs/OccupancyGrid``, transient-local),
and for each observation of a :class:`~spcomapgan.sessions.session.Session` a pose
(``geometry_msgs/PoseStamped``) at its position, the observation (a ``Float64MultiArray`` feature
row, float64 so the features arrive unrounded, or a ``std_msgs/String`` utterance) and the same pose again: the robot stands still while it
looks or listens, so the node's interpolation gives exactly the recorded position whenever the
observation arrives between the two poses. :meth:`SessionPlayer.play` can wait for the receiving
node to have taken each message (``acknowledged``), which makes the replay exact however loaded the
machine is; without it the replay runs at the pace ``rate`` sets, like a robot.

Needs rclpy (the ``[ros2]`` extra).
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, String

from spcomapgan.core.grid import FREE, OCCUPIED
from spcomapgan.ros.node import LATCHED, STREAM, yaw_quaternion
from spcomapgan.sessions.occupancy import OccupancyMap
from spcomapgan.sessions.session import Session


def occupancy_grid(occ_map: OccupancyMap, frame_id: str = "map", stamp=None) -> OccupancyGrid:
    """An ``OccupancyGrid`` as map_server publishes ``occ_map``: free 0, occupied 100, unknown -1."""
    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    H, W = occ_map.shape
    msg.info.resolution = float(occ_map.resolution)
    msg.info.width, msg.info.height = int(W), int(H)
    x, y, yaw = occ_map.origin
    msg.info.origin.position.x, msg.info.origin.position.y = float(x), float(y)
    o = msg.info.origin.orientation
    o.x, o.y, o.z, o.w = yaw_quaternion(float(yaw))
    values = np.full(occ_map.shape, -1, np.int8)
    values[occ_map.occupancy == FREE] = 0
    values[occ_map.occupancy == OCCUPIED] = 100
    msg.data = values[::-1].reshape(-1).tolist()
    return msg


def observation_order(session: Session) -> list[tuple[str, int]]:
    """``[("image" | "word", row), ...]``: per trial the image rows, then its utterances, each in file order."""
    order = []
    for t in session.trials:
        order += [("image", int(i)) for i in np.flatnonzero(session.image_trial == t)]
        order += [("word", int(i)) for i in np.flatnonzero(session.word_trial == t)]
    return order


class SessionPlayer(Node):
    """Publishes a session the way a robot would (see the module docstring)."""

    def __init__(self, map_topic: str = "/map", pose_topic: str = "/amcl_pose", words_topic: str = "/words",
                 features_topic: str = "/place_features", name: str = "spcomapgan_player", **node_kwargs):
        super().__init__(name, **node_kwargs)
        self.pub_map = self.create_publisher(OccupancyGrid, map_topic, LATCHED)
        self.pub_pose = self.create_publisher(PoseStamped, pose_topic, STREAM)
        self.pub_words = self.create_publisher(String, words_topic, STREAM)
        self.pub_features = self.create_publisher(Float64MultiArray, features_topic, STREAM)

    def publish_map(self, occ_map: OccupancyMap) -> None:
        self.pub_map.publish(occupancy_grid(occ_map, stamp=self.get_clock().now().to_msg()))

    def publish_pose(self, x: float, y: float) -> None:
        msg = PoseStamped()
        msg.header.frame_id = "map"
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.pose.position.x, msg.pose.position.y = float(x), float(y)
        msg.pose.orientation.w = 1.0
        self.pub_pose.publish(msg)

    def publish_words(self, text: str) -> None:
        self.pub_words.publish(String(data=str(text)))

    def publish_features(self, row) -> None:
        self.pub_features.publish(Float64MultiArray(data=[float(v) for v in row]))

    def play(self, session: Session, order: list[tuple[str, int]] | None = None,
             acknowledged: Callable[[str, int], bool] | None = None, rate: float | None = None,
             timeout_s: float = 10.0, spin: Callable[[], None] | None = None) -> int:
        """Publish the observations of ``session`` (``order``: :func:`observation_order` by default).

        ``acknowledged(kind, n)``: True once the receiver has taken ``n`` messages of ``kind``
        (``"pose"``, ``"image"``, ``"word"``); the player waits for it after each message (at most
        ``timeout_s``). ``rate``: observations per second when not acknowledged. ``spin``: called
        while waiting (an executor's ``spin_once`` when the receiver lives in this process).
        Returns the number of observations sent.
        """
        sent = {"pose": 0, "image": 0, "word": 0}

        def wait(kind: str) -> None:
            if acknowledged is None:
                return
            t0 = time.monotonic()
            while not acknowledged(kind, sent[kind]):
                if time.monotonic() - t0 > timeout_s:
                    raise TimeoutError(f"the node did not take {kind} message {sent[kind]} within {timeout_s} s")
                if spin is not None:
                    spin()
                else:
                    time.sleep(0.0005)

        period = None if not rate else 1.0 / float(rate)
        for kind, i in order if order is not None else observation_order(session):
            start = time.monotonic()
            x, y = (session.image_xy if kind == "image" else session.word_xy)[i]
            self.publish_pose(x, y)
            sent["pose"] += 1
            wait("pose")
            if kind == "image":
                self.publish_features(session.features[i])
            else:
                self.publish_words(session.utterances[i])
            sent[kind] += 1
            wait(kind)
            self.publish_pose(x, y)
            sent["pose"] += 1
            wait("pose")
            if period is not None:
                time.sleep(max(0.0, period - (time.monotonic() - start)))
        return sum(v for k, v in sent.items() if k != "pose")


def spin_until(executor, condition: Callable[[], bool], timeout_s: float) -> bool:
    """Spin ``executor`` until ``condition()`` holds (True) or ``timeout_s`` passes (False)."""
    t0 = time.monotonic()
    while not condition():
        if time.monotonic() - t0 > timeout_s:
            return False
        executor.spin_once(timeout_sec=0.01)
    return True

