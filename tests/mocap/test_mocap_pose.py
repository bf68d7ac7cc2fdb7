"""The shoulder frame and the wrist pose against markers placed by known transforms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dmpbank.errors import InputError
from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.mocap import Recording, hand_frame, shoulder_frame, tool_frame, wrist_pose

from .mocap_synth import make_truth


def _recording(truth, drop: tuple[str, ...] = ()) -> Recording:
    labels = [k for k in truth.markers_m if k not in drop]
    points = np.stack([truth.markers_m[k] for k in labels], axis=1)
    return Recording(path=Path("synthetic.c3d"), labels=labels, rate_hz=60.0, points=points)


def _quat_close(q_wxyz: np.ndarray, rot: Rotation, atol: float = 1e-9) -> None:
    expected = rot.as_quat(scalar_first=True)
    # q and -q are the same rotation; compare |<q, q_expected>| = 1.
    dots = np.abs(np.sum(q_wxyz * expected, axis=1))
    np.testing.assert_allclose(dots, 1.0, atol=atol)


def test_shoulder_frame_axes_static():
    acr_r = np.array([[0.1, 0.2, 1.4]])
    acr_l = np.array([[0.1, 0.6, 1.4]])  # to the left: +y lab
    c7 = np.array([[0.0, 0.4, 1.5]])
    jug = np.array([[0.2, 0.4, 1.3]])  # forward and down from C7
    origin, rot = shoulder_frame(c7, jug, acr_r, acr_l)
    np.testing.assert_allclose(origin, acr_r)
    np.testing.assert_allclose(rot[0, :, 1], [0, 1, 0])  # y
    np.testing.assert_allclose(rot[0, :, 0], np.array([1, 0, -1]) / np.sqrt(2))  # x ⟂ y
    np.testing.assert_allclose(rot[0, :, 2], np.array([1, 0, 1]) / np.sqrt(2))  # z = x × y
    np.testing.assert_allclose(rot[0].T @ rot[0], np.eye(3), atol=1e-15)
    assert np.linalg.det(rot[0]) == pytest.approx(1.0)


def test_hand_and_tool_frames_are_right_handed():
    rs, us, h = (
        np.array([[0.0, 0.03, 0.0]]),
        np.array([[0.0, -0.03, 0.0]]),
        np.array([[0.08, 0, 0]]),
    )
    np.testing.assert_allclose(hand_frame(rs, us, h)[0], np.eye(3), atol=1e-15)
    grip, head, flag = np.zeros((1, 3)), np.array([[0, 0, 0.3]]), np.array([[0.05, 0, 0.05]])
    frame = tool_frame(grip, head, flag)[0]
    np.testing.assert_allclose(frame[:, 0], [0, 0, 1])
    np.testing.assert_allclose(frame[:, 1], [1, 0, 0])
    np.testing.assert_allclose(frame[:, 2], [0, 1, 0])


def test_wrist_pose_recovers_known_position_and_hand_orientation():
    truth = make_truth(n=400, moving=True)
    pose = wrist_pose(_recording(truth))
    assert pose.orientation_source == "hand"
    np.testing.assert_allclose(pose.position_m, truth.position_m, atol=1e-12)
    _quat_close(pose.quat_wxyz, truth.hand)
    np.testing.assert_allclose(pose.rpy, truth.hand.as_euler("xyz"), atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(pose.quat_wxyz, axis=1), 1.0, atol=1e-12)
    assert pose.quat_wxyz[0, 0] >= 0
    assert np.all(np.sum(pose.quat_wxyz[1:] * pose.quat_wxyz[:-1], axis=1) > 0)
    np.testing.assert_allclose(pose.t, np.arange(400) / 60.0)


@pytest.mark.parametrize("task", ["hammering", "screwing"])
def test_tool_tasks_use_the_tool_frame(task):
    truth = make_truth(n=300, seed=3)
    pose = wrist_pose(_recording(truth), task=task)
    assert pose.orientation_source == "tool"
    _quat_close(pose.quat_wxyz, truth.tool)
    np.testing.assert_allclose(pose.position_m, truth.position_m, atol=1e-12)


def test_tool_missing_or_incomplete_falls_back_to_hand():
    truth = make_truth(n=200)
    hammer = tuple(DEFAULT_MARKER_MAP[r] for r in ("hammer_head",))
    pose = wrist_pose(_recording(truth, drop=hammer), task="hammering")
    assert pose.orientation_source == "hand"
    _quat_close(pose.quat_wxyz, truth.hand)
    rec = _recording(truth)
    rec.points[50:55, rec.labels.index(DEFAULT_MARKER_MAP["hammer_flag"])] = np.nan
    assert wrist_pose(rec, task="hammering").orientation_source == "hand"
    assert wrist_pose(rec, task="handling-goods").orientation_source == "hand"


def test_rpy_is_unwrapped_over_a_full_turn():
    yaw = np.linspace(0, 2.5 * np.pi, 361)
    hand = Rotation.from_euler("z", yaw[:, None])
    # Put the shoulder frame on the lab axes and spin the hand about z.
    n = 361
    base = {
        "RSHO": np.zeros((n, 3)),
        "LSHO": np.tile([0, 0.35, 0], (n, 1)),
        "C7": np.tile([-0.1, 0.17, 0], (n, 1)),
        "IJ": np.tile([0.1, 0.17, 0], (n, 1)),
    }
    w = np.tile([0.3, -0.1, -0.2], (n, 1))
    base["RWRR"] = w + hand.apply([0, 0.03, 0])
    base["RWRU"] = w - hand.apply([0, 0.03, 0])
    base["RHAN"] = w + hand.apply([0.08, 0, 0])
    labels = list(base)
    rec = Recording(Path("spin.c3d"), labels, 60.0, np.stack([base[k] for k in labels], axis=1))
    pose = wrist_pose(rec)
    np.testing.assert_allclose(pose.rpy[:, 2], yaw, atol=1e-9)
    np.testing.assert_allclose(pose.rpy[:, :2], 0.0, atol=1e-9)
    np.testing.assert_allclose(pose.position_m, w, atol=1e-12)


def test_missing_marker_names_the_file_and_lists_labels():
    truth = make_truth(n=50)
    with pytest.raises(InputError, match=r"synthetic.c3d.*'RWRU'.*the file has: .*RSHO"):
        wrist_pose(_recording(truth, drop=("RWRU",)))


def test_custom_marker_map_and_subject_prefix():
    truth = make_truth(n=50)
    rec = _recording(truth)
    renamed = Recording(rec.path, [f"Sub01:{k}" for k in rec.labels], rec.rate_hz, rec.points)
    pose = wrist_pose(renamed)  # "Sub01:RSHO" matches "RSHO"
    np.testing.assert_allclose(pose.position_m, truth.position_m, atol=1e-12)
    lab = {role: f"X_{label}" for role, label in DEFAULT_MARKER_MAP.items()}
    relabelled = Recording(rec.path, [f"X_{k}" for k in rec.labels], rec.rate_hz, rec.points)
    np.testing.assert_allclose(
        wrist_pose(relabelled, marker_map=lab).position_m, truth.position_m, atol=1e-12
    )


def test_degenerate_frame_is_input_error():
    truth = make_truth(n=20)
    rec = _recording(truth)
    rec.points[5, rec.labels.index("LSHO")] = rec.points[5, rec.labels.index("RSHO")]
    with pytest.raises(InputError, match="degenerate"):
        wrist_pose(rec)


def test_nan_samples_give_nan_pose_only_there():
    truth = make_truth(n=100)
    rec = _recording(truth)
    rec.points[10:13, rec.labels.index("RWRR")] = np.nan
    pose = wrist_pose(rec)
    assert np.isnan(pose.position_m[10:13]).all() and np.isnan(pose.quat_wxyz[10:13]).all()
    assert np.isfinite(pose.position_m[:10]).all() and np.isfinite(pose.rpy[13:]).all()
