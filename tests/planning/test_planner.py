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


@settings(max_examples=40, deadline=None)
@given(
    layout=st.sampled_from(["c", "time-major", "broadcast"]),
    seed=st.integers(0, 2**16),
    margin=st.floats(-0.01, 0.01),
)
def test_inside_workspace_is_the_same_in_every_memory_layout(layout, seed, margin) -> None:
    """Brute force (every sample against the box) vs the fast path of each layout."""
    rng = np.random.default_rng(seed)
    lo, hi = WORKSPACE_MIN - margin, WORKSPACE_MAX + margin
    if layout == "broadcast":  # a pose held in place (screwing), stride 0 along time
        pos = np.broadcast_to(rng.uniform(lo, hi, (30, 1, 3)), (30, 50, 3))
    else:
        pos = rng.uniform(lo, hi, (50, 30, 3)).transpose(1, 0, 2)  # time-major memory
        if layout == "c":
            pos = np.ascontiguousarray(pos)
    brute = np.array(
        [
            all(
                np.all(p >= WORKSPACE_MIN - 1e-9) and np.all(p <= WORKSPACE_MAX + 1e-9)
                for p in traj
            )
            for traj in pos
        ]
    )
    np.testing.assert_array_equal(inside_workspace(pos), brute)


@pytest.mark.parametrize(
    ("task", "sub"), [("handling-goods", "moving"), ("hammering", "hammering")]
)
def test_batch_without_derivatives_gives_the_same_positions(memory_dataset, task, sub) -> None:
    planner = Planner(memory_dataset)
    rng = np.random.default_rng(0)
    targets = rng.uniform(WORKSPACE_MIN, WORKSPACE_MAX, (40, 3))
    starts = P0 if sub == "moving" else targets
    full = planner.batch(task, sub, targets, starts, "paper")
    light = planner.batch(task, sub, targets, starts, "paper", derivatives=False)
    for a, b in zip(full.groups, light.groups, strict=True):
        np.testing.assert_array_equal(a.indices, b.indices)
        np.testing.assert_allclose(a.position, b.position, atol=1e-15)
        assert a.velocity is not None and b.velocity is None and b.acceleration is None
        # Positions come out in the robot frame straight from the superposition: they are the
        # shoulder-frame rollout mapped afterwards.
        idx = planner.index(task, sub)
        f = planner.frame
        if sub == "moving":
            dmp = idx.dmp("paper", a.record)
            ref = f.to_robot(
                dmp.rollout(f.to_shoulder(targets[a.indices]), start=f.to_shoulder(P0))
            )
        else:
            dmp = idx.dmp("position-paper", a.record)
            anchors = f.to_shoulder(targets[a.indices]) + dmp.anchor_ - idx.cloud.keys()[a.record]
            ref = f.to_robot(
                dmp.rollout(dmp.t_, anchor=anchors, start=f.to_shoulder(targets[a.indices]))
            )
        np.testing.assert_allclose(b.position, ref, atol=1e-12)


def test_rhythmic_orientation_is_computed_on_demand(memory_dataset) -> None:
    from dmpbank.rotations import qmul, quat_to_rpy, rpy_to_quat

    planner = Planner(memory_dataset)
    idx = planner.index("screwing", "screwing")
    screws = np.array([[-0.55, -0.2, 0.1], [-0.6, 0.1, 0.3]])
    batch = planner.batch("screwing", "screwing", screws, screws, "paper", derivatives=False)
    g = batch.groups[0]
    assert ("rpy-cycle", g.record) not in idx.cache  # nothing computed yet
    dmp = idx.dmp("rpy-paper", g.record)
    expected = qmul(planner.frame.rotation_quat_wxyz(), rpy_to_quat(dmp.rollout(dmp.t_)))
    assert g.quaternion is not None and g.rpy is not None
    np.testing.assert_allclose(g.quaternion, np.broadcast_to(expected, g.quaternion.shape))
    np.testing.assert_allclose(g.rpy[0], quat_to_rpy(expected))
    assert ("rpy-cycle", g.record) in idx.cache
