"""Message payloads for ``import-bag``: the supported types, stamps, positions, images, maps.

Shapes and units: stamps are int64 nanoseconds; positions metres; images come back as OpenCV
arrays (``(H, W, 3)`` BGR or ``(H, W)`` grey uint8); an ``OccupancyGrid`` becomes a map_server
trinary image ``(H, W)`` uint8 (row 0 the top) as ``map_saver`` writes it: cell values 0..25 free,
65..100 occupied, the rest (and -1) unknown. Errors are :class:`~spcomapgan.ros.bag_tracks.BagError`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import Stores, get_typestore

from spcomapgan.core import io
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.ros.bag_tracks import NS, BagError
from spcomapgan.ros.mapserver import occupancy_image
from spcomapgan.sessions.occupancy import MapError, check_origin, check_resolution

POSE_TYPES = ("geometry_msgs/msg/PoseWithCovarianceStamped", "geometry_msgs/msg/PoseStamped", "nav_msgs/msg/Odometry")
IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
FEATURE_TYPES = ("std_msgs/msg/Float32MultiArray", "std_msgs/msg/Float64MultiArray")
WORD_TYPES = ("std_msgs/msg/String",)
MAP_TYPES = ("nav_msgs/msg/OccupancyGrid",)
TF_TYPES = ("tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")
TF_TOPIC, TF_STATIC_TOPIC = "/tf", "/tf_static"
# OccupancyGrid -> trinary image as map_saver does: 0..25 free, 65..100 occupied, the rest unknown
GRID_FREE_MAX, GRID_OCCUPIED_MIN = 25, 65
# 8-bit raw image encodings -> (channels, OpenCV conversion to BGR or None)
RAW_ENCODINGS = {"bgr8": (3, None), "rgb8": (3, cv2.COLOR_RGB2BGR), "bgra8": (4, cv2.COLOR_BGRA2BGR),
                 "rgba8": (4, cv2.COLOR_RGBA2BGR), "mono8": (1, None), "8uc1": (1, None), "8uc3": (3, None),
                 "8uc4": (4, cv2.COLOR_BGRA2BGR)}


def topic_name(name: str) -> str:
    """Topic names compare with one leading slash (``map`` and ``/map`` are the same topic)."""
    return "/" + str(name).strip().lstrip("/")


def frame_name(name: str) -> str:
    return str(name).strip().lstrip("/")  # ROS 1 frames may carry a leading slash


def stamp_of(msg, logtime: int, use_header: bool) -> int | None:
    """header.stamp in ns where the message has a header (and use_header), else the receive time."""
    header = getattr(msg, "header", None)
    if not use_header or header is None:
        return int(logtime)
    return int(header.stamp.sec) * NS + int(header.stamp.nanosec)


def position_of(msg) -> tuple[float, float]:
    pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    return float(pose.position.x), float(pose.position.y)


def unit_quaternion(q, bag, topic, stamp, start) -> list[float]:
    v = np.array([q.x, q.y, q.z, q.w], dtype=np.float64)
    norm = float(np.linalg.norm(v))
    if not np.isfinite(norm) or norm < 1e-9:
        raise BagError(bag, f"rotation {v.tolist()} is not a valid quaternion", topic, stamp, start)
    return (v / norm).tolist()


def decode_image(msg, msgtype: str, bag: Path, topic: str, stamp: int, start: int) -> np.ndarray:
    """A sensor_msgs image -> an (H, W, 3) BGR or (H, W) grey uint8 array."""
    if msgtype.endswith("CompressedImage"):
        img = cv2.imdecode(np.asarray(msg.data, dtype=np.uint8).reshape(-1), cv2.IMREAD_COLOR)
        if img is None:
            raise BagError(bag, f"cannot decode the compressed image (format {msg.format!r})", topic, stamp, start)
        return img
    enc = str(msg.encoding).lower()
    if enc not in RAW_ENCODINGS:
        raise BagError(bag, f"image encoding {msg.encoding!r} is not supported (8-bit only: "
                            f"{', '.join(RAW_ENCODINGS)})", topic, stamp, start)
    channels, conversion = RAW_ENCODINGS[enc]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = np.asarray(msg.data, dtype=np.uint8).reshape(-1)
    if h < 1 or w < 1 or step < w * channels or data.size < h * step:
        raise BagError(bag, f"image of {h}x{w} {msg.encoding} with step {step} holds {data.size} bytes", topic,
                       stamp, start)
    img = data[: h * step].reshape(h, step)[:, : w * channels].reshape(h, w, channels)
    if channels == 1:
        return img[:, :, 0]
    return cv2.cvtColor(img, conversion) if conversion is not None else img


def grid_image(msg, bag: Path, topic: str, stamp: int):
    """OccupancyGrid -> (trinary image (H, W) uint8, resolution m/px, origin (x, y, yaw))."""
    states, resolution, origin = grid_states(msg, bag, topic, stamp)
    return occupancy_image(states), resolution, origin


def grid_states(msg, bag, topic: str, stamp: int | None):
    """OccupancyGrid -> (FREE / OCCUPIED / UNKNOWN ``(H, W)`` int8, row 0 the top; resolution m/px;
    origin (x, y, yaw)): :func:`grid_image` before the image is drawn (``spcomapgan ros2`` keeps these)."""
    info = msg.info
    h, w = int(info.height), int(info.width)
    data = np.asarray(msg.data, dtype=np.int8).reshape(-1)
    if h < 1 or w < 1 or data.size != h * w:
        raise BagError(bag, f"map of {w}x{h} cells holds {data.size} values", topic, stamp)
    grid = data.reshape(h, w)[::-1]  # grid row 0 is the bottom; image row 0 the top
    states = np.full(grid.shape, UNKNOWN, dtype=np.int8)
    states[(grid >= 0) & (grid <= GRID_FREE_MAX)] = FREE
    states[grid >= GRID_OCCUPIED_MIN] = OCCUPIED
    if not (states == FREE).any():
        raise BagError(bag, "the map has no free cell", topic, stamp)
    q = info.origin.orientation
    yaw = float(np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)))
    origin = (float(info.origin.position.x), float(info.origin.position.y), yaw)
    # resolution is a float32 in the message: 0.05 arrives as 0.0500000007; keep the decimal it was meant as
    resolution = float(str(np.float32(info.resolution)))
    try:  # map_server's bounds, checked here so the message names the bag, not a temporary map.yaml
        resolution = check_resolution("map", resolution)
        origin = check_origin("map", origin)
    except MapError as exc:
        raise BagError(bag, f"{exc.field}: {exc.reason}", topic, stamp) from None
    return states, resolution, origin


def copy_map(map_yaml: Path, folder: Path) -> dict[str, Any]:
    """Copy a map_server pair into ``folder`` as ``map.yaml`` + ``map<image suffix>``."""
    doc = yaml.safe_load(map_yaml.read_text(encoding="utf-8"))
    image = Path(doc["image"]) if Path(doc["image"]).is_absolute() else map_yaml.parent / doc["image"]
    name = f"map{image.suffix.lower() or '.pgm'}"
    io.write_bytes(folder / name, image.read_bytes())
    io.write_text(folder / "map.yaml", yaml.safe_dump(dict(doc, image=name), sort_keys=False, default_flow_style=None))
    return {"source": "file", "path": str(map_yaml), "image": name}


def open_bag(path: Path) -> AnyReader:
    """An open ``AnyReader`` of one bag (ROS 1 typestore Noetic, ROS 2 Humble for bags without definitions)."""
    if not path.exists():
        raise FileNotFoundError(f"{path}: bag not found (a ROS 1 .bag file, or a ROS 2 bag folder, .db3 or .mcap file)")
    store = Stores.ROS1_NOETIC if path.suffix == ".bag" else Stores.ROS2_HUMBLE
    try:
        reader = AnyReader([path], default_typestore=get_typestore(store))
        reader.open()
    except (AnyReaderError, FileNotFoundError) as exc:
        raise BagError(path, f"not a readable bag ({exc})") from None
    return reader
