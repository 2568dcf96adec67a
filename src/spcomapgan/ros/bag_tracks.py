"""The robot's track in a bag: clock checks, the tf chain, position interpolation, row thinning.

The numerical half of ``spcomapgan import-bag`` (:mod:`spcomapgan.ros.bags` reads the
messages). Time stamps are ``int64`` nanoseconds throughout (ROS time: ``sec * 1e9 + nanosec``),
so that no precision is lost at 1.7e18 ns; only differences of stamps become floats.

* :func:`check_clock`: stamps of one topic (or one tf edge) in arrival order; a stamp more than
  a tolerance older than the newest before it is a clock jump (a restarted simulation, a reset
  robot clock) and an error; smaller disorder (latency jitter) is sorted out.
* :class:`Track`: positions ``(n, 2)`` metres at sorted stamps ``(n,)``; :meth:`Track.locate`
  interpolates linearly in x and y between the two poses around a stamp (exactly the recorded
  position at a pose's own stamp), gives a stamp at most a tolerance before the first / after the
  last pose that end pose (a classifier's row lags its image), and says which stamps lie further out.
* :func:`tf_track`: the pose of a robot frame in a map frame composed along the tf tree
  (``tf2_msgs/msg/TFMessage`` on ``/tf`` and ``/tf_static``): each moving edge is interpolated
  at the union of the moving edges' stamps (translation linearly, rotation by slerp) within the
  span where every moving edge of the chain has data, static edges are constant.
* :func:`thin_rows`: the rate limits ``--image-every`` / ``--min-move`` (greedy: a row is kept
  when it is at least that long after and that far from the last kept row).

Errors are :class:`BagError` (a ``ValueError``), one line naming the bag, the topic and the stamp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NS = 1_000_000_000


def format_stamp(ns: int) -> str:
    """``1700000012.500000000``: nanoseconds as seconds with all nine decimals (exact)."""
    ns = int(ns)
    sign, ns = ("-", -ns) if ns < 0 else ("", ns)
    return f"{sign}{ns // NS}.{ns % NS:09d}"


class BagError(ValueError):
    """Bad bag input: ``"<bag>: topic /x at stamp 1700000012.500000000 s: <reason>"``.

    ``topic`` and ``stamp`` (int ns) are optional; ``start`` (int ns, the bag's first receive
    time) adds the stamp's offset from the start of the bag.
    """

    def __init__(self, bag, reason: str, topic: str | None = None, stamp: int | None = None,
                 start: int | None = None):
        self.bag, self.topic, self.stamp, self.reason = str(bag), topic, stamp, str(reason)
        where = self.bag
        if topic is not None:
            where += f": topic {topic}"
        if stamp is not None:
            where += f" at stamp {format_stamp(stamp)} s"
            if start is not None:
                where += f" ({(int(stamp) - int(start)) / NS:+.3f} s from the bag's start)"
        super().__init__(f"{where}: {self.reason}")


def check_clock(stamps, tolerance_ns: int, bag, topic: str, start: int | None = None) -> np.ndarray:
    """Stamps ``(n,)`` int64 in arrival order -> the stable order ``(n,)`` that sorts them.

    Raises :class:`BagError` at the first stamp more than ``tolerance_ns`` older than the newest
    stamp before it (a clock jump backwards), naming that stamp.
    """
    t = np.asarray(stamps, dtype=np.int64).reshape(-1)
    if t.size > 1:
        newest = np.maximum.accumulate(t)[:-1]
        behind = newest - t[1:]
        bad = np.flatnonzero(behind > int(tolerance_ns))
        if bad.size:
            i = int(bad[0]) + 1
            raise BagError(bag, f"time stamps go backwards by {behind[bad[0]] / NS:.3f} s (the newest stamp before "
                                f"was {format_stamp(newest[bad[0]])} s): a clock jump? (--clock-tolerance is "
                                f"{tolerance_ns / NS:g} s)", topic, int(t[i]), start)
    return np.argsort(t, kind="stable")


@dataclass(eq=False)
class Track:
    """The robot's positions: ``times`` ``(n,)`` int64 ns sorted, ``xy`` ``(n, 2)`` float64 metres (map frame).

    ``source`` names where the positions came from (``/amcl_pose`` or ``tf map -> base_link``).
    """

    times: np.ndarray
    xy: np.ndarray
    source: str

    def __post_init__(self) -> None:
        self.times = np.asarray(self.times, dtype=np.int64).reshape(-1)
        self.xy = np.asarray(self.xy, dtype=np.float64).reshape(-1, 2)
        if len(self.times) != len(self.xy) or len(self.times) == 0:
            raise ValueError(f"Track: {len(self.times)} stamps and {len(self.xy)} positions (need >= 1, equal)")
        if np.any(np.diff(self.times) < 0):
            raise ValueError("Track: stamps must be sorted")

    def locate(self, stamps, tolerance_ns: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions at ``stamps`` ``(m,)`` int64 ns -> ``(xy (m, 2) metres, before (m,), after (m,))``.

        Linear in x and y between the last pose at or before a stamp and the next one; a stamp
        equal to a pose's stamp gets that pose's position exactly. A stamp at most ``tolerance_ns``
        (int ns >= 0) before the first pose gets the first pose's position exactly, one at most
        ``tolerance_ns`` after the last pose the last pose's, and neither is flagged. ``before`` /
        ``after`` mark the stamps more than ``tolerance_ns`` earlier than the first / later than
        the last pose (their position is the first / last pose's and must not be used). With the
        default 0 every stamp outside the track's span is flagged.
        """
        try:
            tol = None if isinstance(tolerance_ns, (bool, np.bool_)) else int(tolerance_ns)
        except (TypeError, ValueError, OverflowError):  # nan, inf, not a number
            tol = None
        if tol is None or tol != tolerance_ns or tol < 0:
            raise ValueError(f"Track.locate: tolerance_ns must be an integer >= 0 (ns), got {tolerance_ns!r}")
        tol = min(tol, int(np.iinfo(np.int64).max))
        t = np.asarray(stamps, dtype=np.int64).reshape(-1)
        n = len(self.times)
        i0 = np.searchsorted(self.times, t, side="right") - 1
        before, after = (self.times[0] - t) > tol, (t - self.times[-1]) > tol  # within tol: the end pose (below)
        i0 = np.clip(i0, 0, n - 1)
        i1 = np.minimum(i0 + 1, n - 1)
        span = (self.times[i1] - self.times[i0]).astype(np.float64)
        offset = (t - self.times[i0]).astype(np.float64)
        w = np.divide(offset, span, out=np.zeros(len(t)), where=span > 0)
        w = np.clip(w, 0.0, 1.0)[:, None]
        x0, x1 = self.xy[i0], self.xy[i1]
        return x0 + w * (x1 - x0), before, after


def thin_rows(times, xy, every_ns: int, min_move_m: float) -> np.ndarray:
    """Rows at sorted ``times`` ``(n,)`` int64 ns and ``xy`` ``(n, 2)`` metres -> kept ``(n,)`` bool.

    The first row is kept; a later row is kept when it is at least ``every_ns`` after AND at
    least ``min_move_m`` metres (Euclidean, x-y) from the last kept row. Both 0 keep every row.
    Greedy and sequential by nature (a loop over rows, not cells).
    """
    t = np.asarray(times, dtype=np.int64).reshape(-1)
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    keep = np.ones(len(t), dtype=bool)
    if len(t) == 0 or (every_ns <= 0 and min_move_m <= 0):
        return keep
    last = 0
    for i in range(1, len(t)):
        ok = t[i] - t[last] >= every_ns and float(np.hypot(*(p[i] - p[last]))) >= min_move_m
        keep[i] = ok
        if ok:
            last = i
    return keep


# --------------------------------------------------------------------------- tf


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of quaternions ``(n, 4)`` in ROS order (x, y, z, w)."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=1)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` ``(n, 3)`` rotated by unit quaternions ``q`` ``(n, 4)`` (x, y, z, w)."""
    u, w = q[:, :3], q[:, 3:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _compose(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Transform ``a`` then ``b`` (parent<-mid, mid<-child -> parent<-child), each (translation (n, 3), quat (n, 4))."""
    return a[0] + _rotate(a[1], b[0]), _quat_mul(a[1], b[1])


def _invert(a: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    conj = a[1] * np.array([-1.0, -1.0, -1.0, 1.0])
    return -_rotate(conj, a[0]), conj


def _slerp(q0: np.ndarray, q1: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Spherical interpolation of unit quaternions ``(n, 4)`` at weights ``w`` ``(n,)`` in [0, 1]."""
    dot = np.sum(q0 * q1, axis=1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)  # the shorter way round
    dot = np.clip(np.abs(dot), 0.0, 1.0)
    theta = np.arccos(dot)
    s = np.sin(theta)
    near = s < 1e-9
    safe = np.where(near, 1.0, s)
    a = np.where(near, 1.0 - w, np.sin((1.0 - w) * theta) / safe)
    b = np.where(near, w, np.sin(w * theta) / safe)
    q = a[:, None] * q0 + b[:, None] * q1
    return q / np.linalg.norm(q, axis=1, keepdims=True)


@dataclass(eq=False)
class TfEdge:
    """One parent -> child transform over time: ``times`` ``(n,)`` int64 ns sorted, ``translation``
    ``(n, 3)`` metres and ``rotation`` ``(n, 4)`` unit quaternions (x, y, z, w) of the child frame
    in the parent frame; ``static`` edges (``/tf_static``) hold one value for all times."""

    parent: str
    child: str
    times: np.ndarray
    translation: np.ndarray
    rotation: np.ndarray
    static: bool

    def at(self, stamps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The transform at ``stamps`` ``(m,)`` (inside the edge's span for a moving edge)."""
        m = len(stamps)
        if self.static:
            return np.repeat(self.translation[-1:], m, axis=0), np.repeat(self.rotation[-1:], m, axis=0)
        n = len(self.times)
        i0 = np.clip(np.searchsorted(self.times, stamps, side="right") - 1, 0, n - 1)
        i1 = np.minimum(i0 + 1, n - 1)
        span = (self.times[i1] - self.times[i0]).astype(np.float64)
        w = np.divide((stamps - self.times[i0]).astype(np.float64), span, out=np.zeros(m), where=span > 0)
        w = np.clip(w, 0.0, 1.0)
        t0, t1 = self.translation[i0], self.translation[i1]
        return t0 + w[:, None] * (t1 - t0), _slerp(self.rotation[i0], self.rotation[i1], w)

    def label(self) -> str:
        return f"{self.parent} -> {self.child}" + (" (static)" if self.static else "")


def _path_up(frame: str, parent_of: dict[str, str]) -> list[str]:
    """``[frame, parent, grandparent, ..., root]``."""
    path, seen = [frame], {frame}
    while path[-1] in parent_of:
        nxt = parent_of[path[-1]]
        if nxt in seen:
            break  # a cycle: stop; the caller finds no common root
        path.append(nxt)
        seen.add(nxt)
    return path


def tf_track(edges: dict[tuple[str, str], TfEdge], map_frame: str, robot_frame: str, bag, topic: str) -> Track:
    """The robot frame's x, y in the map frame over time, composed along the tf tree.

    ``edges``: ``(parent, child) -> TfEdge`` (a frame has one parent). Stamps: the union of the
    moving edges' stamps where every moving edge of the chain has data. Raises :class:`BagError`
    when the chain does not exist, never moves, or its moving edges never overlap in time.
    """
    parent_of: dict[str, str] = {}
    for parent, child in sorted(edges):
        if child in parent_of and parent_of[child] != parent:
            raise BagError(bag, f"frame {child!r} has two parents, {parent_of[child]!r} and {parent!r} (tf is a tree)",
                           topic)
        parent_of[child] = parent
    up_map, up_robot = _path_up(map_frame, parent_of), _path_up(robot_frame, parent_of)
    common = next((f for f in up_robot if f in set(up_map)), None)
    if common is None:
        seen = ", ".join(e.label() for _, e in sorted(edges.items())) or "none"
        raise BagError(bag, f"no tf chain from {map_frame!r} to {robot_frame!r} (--frames); transforms seen: {seen}",
                       topic)
    down_map = [edges[(parent_of[f], f)] for f in up_map[:up_map.index(common)]][::-1]  # common -> map
    down_robot = [edges[(parent_of[f], f)] for f in up_robot[:up_robot.index(common)]][::-1]  # common -> robot
    moving = [e for e in down_map + down_robot if not e.static]
    chain = " ; ".join(e.label() for e in down_map[::-1]) + " | " + " ; ".join(e.label() for e in down_robot)
    if not moving:
        raise BagError(bag, f"the tf chain {map_frame} -> {robot_frame} has only static transforms ({chain}): "
                            "the robot never moves", topic)
    lo, hi = max(int(e.times[0]) for e in moving), min(int(e.times[-1]) for e in moving)
    if lo > hi:
        spans = ", ".join(f"{e.label()} {format_stamp(e.times[0])}..{format_stamp(e.times[-1])} s" for e in moving)
        raise BagError(bag, f"the moving transforms of the chain {map_frame} -> {robot_frame} never overlap in time: "
                            f"{spans}", topic)
    times = np.unique(np.concatenate([e.times for e in moving]))
    times = times[(times >= lo) & (times <= hi)]

    def along(chain_edges: list[TfEdge]) -> tuple[np.ndarray, np.ndarray]:
        acc = (np.zeros((len(times), 3)), np.tile([0.0, 0.0, 0.0, 1.0], (len(times), 1)))
        for e in chain_edges:
            acc = _compose(acc, e.at(times))
        return acc

    pose = _compose(_invert(along(down_map)), along(down_robot))  # map <- common <- robot
    return Track(times, pose[0][:, :2], f"tf {map_frame} -> {robot_frame}")
