"""``spcomapgan ros2``: run the ROS 2 node (:mod:`spcomapgan.ros.node`) until Ctrl-C, then save.

Everything a user can get wrong is checked before the node starts: the options, the checkpoint
(loaded once, :class:`~spcomapgan.ros.live.LiveMapper`), the ``--keepout`` classes, and that
``--session-out`` and ``--out`` may be written. On shutdown the node saves the session folder; with
``--out`` the last map is also written there as ``map-session`` writes it (figures, regions, the
ROS and Nav2 layers, the page, the npz ``query`` reads), in one rename.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

from spcomapgan.ros.live import LiveMapper
from spcomapgan.ros.nav2 import keepout_indices, write_keepout
from spcomapgan.sessions.outdir import check_out_dir, owned_dir
from spcomapgan.sessions.semantic_map import NPZ_NAME

ROS2_EXTRA = 'pip install -e ".[ros2]"'


def load_node_module():
    """:mod:`spcomapgan.ros.node`, or a one-line error saying how to install rclpy."""
    try:
        from spcomapgan.ros import node  # lazy: rclpy
    except ImportError as exc:
        raise ValueError(f"the ROS 2 node needs rclpy and the message packages ({exc}): {ROS2_EXTRA}") from None
    return node


def run_ros2(options, infer_cfg: Mapping[str, Any], session_cfg: Mapping[str, Any] | None = None,
             out: Path | None = None, ros_args: Sequence[str] | None = None) -> tuple[dict[str, Any], Any]:
    """Check, run the node (``options``: :class:`spcomapgan.ros.node.NodeOptions`) and write ``out``.

    Returns ``(session.json's content, the last SemanticMap or None)``.
    """
    node = load_node_module()
    options.check()
    check_out_dir(options.session_out, commands=("ros2",), flag="--session-out")
    if out is not None:
        check_out_dir(out, legacy=(NPZ_NAME, "session.json"))
    mapper = LiveMapper(options.checkpoint, options.method, infer_cfg, session_cfg, options.seed)
    if options.keepout is not None:
        keepout_indices(options.keepout, mapper.class_names)
    meta, smap = node.run_node(options, mapper, ros_args)
    if out is not None and smap is not None:
        from spcomapgan.commands.map_session import write_outputs  # lazy: the page and figures

        with owned_dir(out, "map-session") as tmp:
            write_outputs(tmp, smap, f"{options.node_name} (ROS 2), {options.method}, seed {options.seed}")
            if options.keepout is not None:
                write_keepout(tmp, smap, options.keepout)
    return meta, smap
