"""The paper's planner: frame map, nearest lookup, rollouts per family."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import find_peaks

from dmpbank.errors import InputError
from dmpbank.evaluation_grid import P0, WORKSPACE_MAX, WORKSPACE_MIN, inside_workspace
from dmpbank.planning import FrameMap, Planner, default_frame_map, plan


def test_default_frame_map_puts_the_protocol_targets_in_the_workspace() -> None:
    from dmpbank.protocol import default_protocol

    frame = default_frame_map()
    targets = np.array([t.position_m for t in default_protocol(n_subjects=1).targets])
    robot = frame.to_robot(targets)
    assert np.all(robot >= WORKSPACE_MIN) and np.all(robot <= WORKSPACE_MAX)
    np.testing.assert_allclose(robot.mean(axis=0), (WORKSPACE_MIN + WORKSPACE_MAX) / 2, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(
    angle=st.floats(-np.pi, np.pi),
    axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: np.linalg.norm(a) > 0.1),
    shift=st.tuples(*[st.floats(-2, 2)] * 3),
)
def test_frame_map_round_trip(angle, axis, shift) -> None:
    from scipy.spatial.transform import Rotation

    rot = Rotation.from_rotvec(angle * np.asarray(axis) / np.linalg.norm(axis)).as_matrix()
    frame = FrameMap(rot, np.asarray(shift))
    p = np.random.default_rng(0).normal(size=(20, 3))
    np.testing.assert_allclose(frame.to_shoulder(frame.to_robot(p)), p, atol=1e-12)
    np.testing.assert_allclose(
        np.linalg.norm(frame.vectors_to_robot(p), axis=1), np.linalg.norm(p, axis=1), atol=1e-12
    )


def test_frame_map_rejects_bad_rotations() -> None:
    with pytest.raises(InputError, match="proper rotation"):
        FrameMap(np.diag([1.0, 1.0, -1.0]), np.zeros(3))
    with pytest.raises(InputError, match=r"\(3, 3\)"):
        FrameMap(np.eye(2), np.zeros(3))


def test_nearest_lookup_matches_brute_force(memory_dataset) -> None:
    planner = Planner(memory_dataset)
    idx = planner.index("handling-goods", "moving")
    keys = planner.frame.to_robot(idx.cloud.keys().reshape(-1, 2, 3)).reshape(-1, 6)
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = np.concatenate([P0, rng.uniform(WORKSPACE_MIN, WORKSPACE_MAX)])
        i, d = idx.nearest(q)
        brute = np.linalg.norm(keys - q, axis=1)
        assert i == int(np.argmin(brute)) and np.isclose(d, brute.min())


def test_discrete_plan_starts_at_start_and_reaches_the_target(memory_dataset) -> None:
    target = np.array([-0.6, -0.1, 0.3])
    result = plan(
        "handling-goods", "moving", target, dataset=Planner(memory_dataset), method="paper"
    )
    assert result.method == "paper" and result.quaternion is None
    np.testing.assert_allclose(result.position[0], P0, atol=1e-12)
    np.testing.assert_allclose(result.velocity[0], 0.0, atol=1e-12)
    assert np.linalg.norm(result.position[-1] - target) < 2e-3  # LWR end error, ~0.1-1 mm
    assert result.t[0] == 0.0 and result.position.shape == (len(result.t), 3)
    assert result.record["variant"] == "paper" and "source_sha256" in result.record
    np.testing.assert_allclose(
        np.gradient(result.position, result.t, axis=0)[1:-1], result.velocity[1:-1], atol=0.02
    )


def test_hammering_plan_strikes_the_nail(memory_dataset) -> None:
    nail = np.array([-0.6, 0.05, 0.2])
    result = plan(
        "hammering", "hammering", nail, start=nail, dataset=Planner(memory_dataset), method="paper"
    )
    z = result.position[:, 2]
    lows, _ = find_peaks(-z[30:], prominence=0.02)
    assert len(lows) >= 2
    err = np.linalg.norm(result.position[30:][lows] - nail, axis=1)
    assert err.max() < 0.015, err
    assert result.quaternion is not None and result.rpy is not None
    np.testing.assert_allclose(np.linalg.norm(result.quaternion, axis=1), 1.0, atol=1e-12)


def test_screwing_plan_holds_the_screw_and_rotates(memory_dataset) -> None:
    screw = np.array([-0.55, -0.2, 0.1])
    result = plan("screwing", "screwing", screw, dataset=Planner(memory_dataset))
    np.testing.assert_allclose(result.position, np.broadcast_to(screw, result.position.shape))
    assert result.rpy is not None and np.ptp(result.rpy, axis=0).max() > 1.0


def test_plan_errors(memory_dataset) -> None:
    planner = Planner(memory_dataset)
    with pytest.raises(InputError, match="valid tasks"):
        plan("juggling", "reaching", [0, 0, 0], dataset=planner)
    with pytest.raises(InputError, match="valid sub-tasks: reaching, moving, homing"):
        plan("handling-goods", "hammering", [0, 0, 0], dataset=planner)
    with pytest.raises(InputError, match="finite"):
        plan("handling-goods", "moving", [0, np.nan, 0], dataset=planner)
    with pytest.raises(InputError, match="three numbers"):
        plan("handling-goods", "moving", [0, 0], dataset=planner)
    with pytest.raises(InputError, match="valid methods"):
        plan("handling-goods", "moving", [-0.6, 0, 0.2], dataset=planner, method="magic")
    with pytest.raises(InputError, match="no dataset at"):
        plan("handling-goods", "moving", [-0.6, 0, 0.2], dataset="/nonexistent/x.h5")
    with pytest.warns(UserWarning, match="outside the evaluation workspace"):
        plan("handling-goods", "moving", [0.5, 0, 0.2], dataset=planner, method="paper")


def test_inside_workspace_is_closed_with_tolerance() -> None:
    box = np.array([[WORKSPACE_MIN, WORKSPACE_MAX]])
    assert inside_workspace(box)[0]
    assert not inside_workspace(box + np.array([0, 0, 1e-6]))[0]
    assert inside_workspace(box + np.array([0, 0, 5e-10]))[0]
