"""Plan writers: CSV, JSON and YAML (ROS message layouts), as INTERFACES' Plan outputs.

YAML: top-level ``path`` in the nav_msgs/Path layout (``header.frame_id``, ``poses[]`` of
geometry_msgs/PoseStamped with ``header.stamp`` and ``pose.position`` / ``pose.orientation``)
and, when the plan carries joints, ``joint_trajectory`` in the trajectory_msgs/JointTrajectory
layout (``header.frame_id``, ``joint_names`` (arm joints only), ``points[]`` with
``positions``, ``velocities``, ``accelerations``, ``time_from_start: {sec, nanosec}``). A
plan without orientation (discrete sub-tasks) carries the identity quaternion in ``path``.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from dmpbank.errors import InputError
from dmpbank.planning import Plan

__all__ = ["DEFAULT_FRAME_ID", "plan_columns", "plan_to_dict", "plan_to_ros", "write_plan"]

#: ``header.frame_id`` of the exports: the planning frame (the paper's robot frame).
DEFAULT_FRAME_ID = "world"


def plan_columns(plan: Plan) -> tuple[list[str], np.ndarray]:
    """CSV header and rows: t, x, y, z, vx, vy, vz, ax, ay, az [, qw..yaw] [, joints, _vel].

    Returns
    -------
    header : list of str
    rows : ndarray, shape (n_steps, n_columns)
    """
    header = ["t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"]
    cols = [plan.t[:, None], plan.position, plan.velocity, plan.acceleration]
    if plan.quaternion is not None and plan.rpy is not None:
        header += ["qw", "qx", "qy", "qz", "roll", "pitch", "yaw"]
        cols += [plan.quaternion, plan.rpy]
    if plan.joints is not None and plan.joint_names is not None:
        header += list(plan.joint_names) + [f"{n}_vel" for n in plan.joint_names]
        vel = np.gradient(plan.joints, plan.t, axis=0)
        cols += [plan.joints, vel]
    return header, np.concatenate(cols, axis=1)


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The plan as JSON-ready lists, with task, subtask, method and record."""
    out: dict[str, Any] = {
        "task": plan.task,
        "subtask": plan.subtask,
        "method": plan.method,
        "record": plan.record,
        "distance": plan.distance,
        "t": plan.t.tolist(),
        "position": plan.position.tolist(),
        "velocity": plan.velocity.tolist(),
        "acceleration": plan.acceleration.tolist(),
        "quaternion": None if plan.quaternion is None else plan.quaternion.tolist(),
        "rpy": None if plan.rpy is None else plan.rpy.tolist(),
    }
    if plan.joints is not None:
        out["joints"] = plan.joints.tolist()
        out["joint_names"] = plan.joint_names
    return out


def _stamp(t: float) -> dict[str, int]:
    sec = int(np.floor(t))
    nanosec = round((t - sec) * 1e9)
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return {"sec": sec, "nanosec": nanosec}


def plan_to_ros(plan: Plan, frame_id: str = DEFAULT_FRAME_ID) -> dict[str, Any]:
    """The plan as nav_msgs/Path (and trajectory_msgs/JointTrajectory) dicts, plain Python."""
    quat = (
        plan.quaternion
        if plan.quaternion is not None
        else np.tile([1.0, 0, 0, 0], (len(plan.t), 1))
    )
    poses = []
    for t, p, q in zip(plan.t.tolist(), plan.position.tolist(), quat.tolist(), strict=True):
        poses.append(
            {
                "header": {"stamp": _stamp(t), "frame_id": frame_id},
                "pose": {
                    "position": {"x": p[0], "y": p[1], "z": p[2]},
                    "orientation": {"x": q[1], "y": q[2], "z": q[3], "w": q[0]},
                },
            }
        )
    out: dict[str, Any] = {"path": {"header": {"frame_id": frame_id}, "poses": poses}}
    if plan.joints is not None and plan.joint_names is not None:
        vel = np.gradient(plan.joints, plan.t, axis=0)
        acc = np.gradient(vel, plan.t, axis=0)
        points = [
            {
                "positions": q.tolist(),
                "velocities": v.tolist(),
                "accelerations": a.tolist(),
                "time_from_start": _stamp(float(t)),
            }
            for t, q, v, a in zip(plan.t, plan.joints, vel, acc, strict=True)
        ]
        out["joint_trajectory"] = {
            "header": {"frame_id": frame_id},
            "joint_names": list(plan.joint_names),
            "points": points,
        }
    return out


def write_plan(plan: Plan, path: str | os.PathLike[str]) -> Path:
    """Write a plan as CSV, JSON or YAML, chosen by the file's extension."""
    out = Path(path)
    suffix = out.suffix.lower()
    try:
        if suffix == ".csv":
            header, rows = plan_columns(plan)
            with out.open("w", newline="", encoding="utf-8") as fh:
                writer = csv.writer(fh)
                writer.writerow(header)
                writer.writerows([[repr(float(v)) for v in row] for row in rows])
        elif suffix == ".json":
            out.write_text(json.dumps(plan_to_dict(plan)) + "\n", encoding="utf-8")
        elif suffix == ".bag":
            from dmpbank.export._rosbag import write_rosbag

            return write_rosbag(plan, out)
        elif suffix in (".yaml", ".yml"):
            import yaml

            with out.open("w", encoding="utf-8") as fh:
                yaml.safe_dump(plan_to_ros(plan), fh, sort_keys=False, default_flow_style=None)
        else:
            raise InputError(
                f"{out}: unknown output format {suffix!r}; use .csv, .json, .yaml or .bag "
                "(a ROS 2 bag folder)"
            )
    except OSError as exc:
        raise InputError(f"{out}: cannot write: {exc.strerror}") from None
    return out
