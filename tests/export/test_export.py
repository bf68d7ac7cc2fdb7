"""Plan exports read back with a YAML parser, against the ROS message field names."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from dmpbank.export import plan_to_ros, write_plan
from dmpbank.planning import Plan


def _plan(with_joints: bool, with_orientation: bool) -> Plan:
    t = np.arange(5) / 60.0
    pos = np.stack([t, 2 * t, 3 * t], axis=1)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (5, 1)) if with_orientation else None
    plan = Plan(
        "hammering",
        "hammering",
        "dmpbank",
        t,
        pos,
        pos * 0,
        pos * 0,
        quat,
        None if quat is None else np.zeros((5, 3)),
        {"index": 0},
        0.0,
    )
    if with_joints:
        plan.joints = np.stack([np.sin(t), np.cos(t)], axis=1)
        plan.joint_names = ["j1", "j2"]
    return plan


def test_yaml_has_the_ros_layouts(tmp_path: Path) -> None:
    out = write_plan(_plan(True, True), tmp_path / "p.yaml")
    doc = yaml.safe_load(out.read_text())
    assert set(doc) == {"path", "joint_trajectory"}
    path = doc["path"]
    assert path["header"]["frame_id"] == "world" and len(path["poses"]) == 5
    pose = path["poses"][3]
    assert set(pose) == {"header", "pose"} and set(pose["header"]) == {"stamp", "frame_id"}
    assert set(pose["pose"]) == {"position", "orientation"}
    assert set(pose["pose"]["orientation"]) == {"x", "y", "z", "w"}
    assert pose["pose"]["orientation"]["z"] == 1.0  # (w, x, y, z) = (0, 0, 0, 1) in wxyz order
    np.testing.assert_allclose([pose["pose"]["position"][k] for k in "xyz"], [0.05, 0.1, 0.15])
    jt = doc["joint_trajectory"]
    assert jt["joint_names"] == ["j1", "j2"]
    point = jt["points"][4]
    assert set(point) == {"positions", "velocities", "accelerations", "time_from_start"}
    assert point["time_from_start"] == {"sec": 0, "nanosec": 66666667}
    assert len(point["positions"]) == len(point["velocities"]) == 2


def test_position_only_plan_has_identity_orientation_and_no_joint_trajectory() -> None:
    doc = plan_to_ros(_plan(False, False))
    assert "joint_trajectory" not in doc
    assert doc["path"]["poses"][0]["pose"]["orientation"] == {
        "x": 0.0,
        "y": 0.0,
        "z": 0.0,
        "w": 1.0,
    }


def test_csv_with_joints_has_velocity_columns(tmp_path: Path) -> None:
    out = write_plan(_plan(True, True), tmp_path / "p.csv")
    header = out.read_text().splitlines()[0].split(",")
    assert header[-4:] == ["j1", "j2", "j1_vel", "j2_vel"]
    assert header[10:17] == ["qw", "qx", "qy", "qz", "roll", "pitch", "yaw"]


def test_ros2_bag_round_trip(tmp_path: Path) -> None:
    import pytest

    rosbag2 = pytest.importorskip("rosbags.rosbag2", reason="the optional 'ros' extra")
    from rosbags.typesys import Stores, get_typestore

    out = write_plan(_plan(True, True), tmp_path / "p.bag")
    ts = get_typestore(Stores.ROS2_HUMBLE)
    with rosbag2.Reader(out) as reader:
        msgs = {c.topic: ts.deserialize_cdr(raw, c.msgtype) for c, _, raw in reader.messages()}
    assert set(msgs) == {"/dmpbank/path", "/dmpbank/joint_trajectory"}
    path = msgs["/dmpbank/path"]
    assert len(path.poses) == 5 and path.header.frame_id == "world"
    assert abs(path.poses[4].pose.position.z - 4 * 3 / 60.0) < 1e-12
    jt = msgs["/dmpbank/joint_trajectory"]
    assert list(jt.joint_names) == ["j1", "j2"] and len(jt.points) == 5
    assert jt.points[1].time_from_start.nanosec == 16666667
