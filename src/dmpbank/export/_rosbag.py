"""ROS 2 bag export through ``rosbags`` (the optional ``ros`` extra; no ROS installation needed).

One bag (a folder, rosbag2 format with SQLite storage) with the topic ``/dmpbank/path``
(nav_msgs/msg/Path, one message: the whole plan) and, when the plan carries joints,
``/dmpbank/joint_trajectory`` (trajectory_msgs/msg/JointTrajectory, one message). The fields are
those of the YAML export (:func:`dmpbank.export.plan_to_ros`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from dmpbank.errors import InputError
from dmpbank.planning import Plan

__all__ = ["write_rosbag"]


def write_rosbag(plan: Plan, path: str | os.PathLike[str], frame_id: str = "world") -> Path:
    """Write ``plan`` as a ROS 2 bag folder at ``path`` (which must not exist yet)."""
    try:
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise InputError(
            "ROS 2 bag export needs the optional 'ros' extra: pip install 'dmpbank[ros]'"
        ) from None
    from dmpbank.export._writers import plan_to_ros

    out = Path(path)
    if out.exists():
        raise InputError(f"{out}: exists; a ROS 2 bag is written to a new folder")
    ts = get_typestore(Stores.ROS2_HUMBLE)
    t = ts.types
    doc = plan_to_ros(plan, frame_id)

    def header(stamp: dict[str, int]) -> Any:
        return t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](**stamp), frame_id=frame_id
        )

    poses = []
    for p in doc["path"]["poses"]:
        pose = p["pose"]
        poses.append(
            t["geometry_msgs/msg/PoseStamped"](
                header=header(p["header"]["stamp"]),
                pose=t["geometry_msgs/msg/Pose"](
                    position=t["geometry_msgs/msg/Point"](**pose["position"]),
                    orientation=t["geometry_msgs/msg/Quaternion"](**pose["orientation"]),
                ),
            )
        )
    path_msg = t["nav_msgs/msg/Path"](header=header({"sec": 0, "nanosec": 0}), poses=poses)
    with Writer(out, version=8) as writer:
        conn = writer.add_connection("/dmpbank/path", path_msg.__msgtype__, typestore=ts)
        writer.write(conn, 0, ts.serialize_cdr(path_msg, path_msg.__msgtype__))
        if "joint_trajectory" in doc:
            jt = doc["joint_trajectory"]
            points = [
                t["trajectory_msgs/msg/JointTrajectoryPoint"](
                    positions=np.asarray(p["positions"], dtype=float),
                    velocities=np.asarray(p["velocities"], dtype=float),
                    accelerations=np.asarray(p["accelerations"], dtype=float),
                    effort=np.zeros(0),
                    time_from_start=t["builtin_interfaces/msg/Duration"](**p["time_from_start"]),
                )
                for p in jt["points"]
            ]
            msg = t["trajectory_msgs/msg/JointTrajectory"](
                header=header({"sec": 0, "nanosec": 0}),
                joint_names=jt["joint_names"],
                points=points,
            )
            conn = writer.add_connection("/dmpbank/joint_trajectory", msg.__msgtype__, typestore=ts)
            writer.write(conn, 0, ts.serialize_cdr(msg, msg.__msgtype__))
    return out
