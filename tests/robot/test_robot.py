"""dmpbank.robot: URDFs, FK/IK round trips, limits, unreachable targets, trajectory IK."""

from __future__ import annotations

import importlib.resources
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

import dmpbank.robot as R  # noqa: E402
from dmpbank.errors import InputError  # noqa: E402
from dmpbank.evaluation_grid import P0, grid_targets, inside_workspace  # noqa: E402


@pytest.fixture(scope="module", params=R.ROBOTS)
def robot(request: pytest.FixtureRequest) -> R.Robot:
    return R.load_robot(request.param)


def test_urdfs_are_package_resources() -> None:
    for name in ("panda.urdf", "iiwa14.urdf", "ur5e.urdf"):
        res = importlib.resources.files("dmpbank") / "robot" / "urdf" / name
        text = res.read_text()
        root = ET.fromstring(text)
        assert root.tag == "robot"
        assert root.find(".//mesh") is None  # mesh-free
        assert "Source:" in text  # the maker's data is cited


@pytest.mark.parametrize(
    ("name", "n", "lower", "upper", "velocity"),
    [
        # Franka FCI docs: q_min/q_max, dq_max.
        (
            "panda",
            7,
            {3: -3.0718, 5: -0.0175},
            {1: 1.7628, 3: -0.0698, 5: 3.7525},
            {0: 2.175, 6: 2.61},
        ),
        # KUKA data sheet: A2 +-120 deg, A7 +-175 deg; A4 75 deg/s, A6 135 deg/s.
        ("iiwa14", 7, {1: -2.0944}, {6: 3.0543}, {3: 1.3090, 5: 2.3562}),
        # UR5e: +-360 deg (elbow +-180 deg, as UR's ROS description), 180 deg/s.
        ("ur5e", 6, {0: -2 * np.pi, 2: -np.pi}, {5: 2 * np.pi}, {0: np.pi, 5: np.pi}),
    ],
)
def test_published_limits(name: str, n: int, lower: dict, upper: dict, velocity: dict) -> None:
    r = R.load_robot(name)
    assert r.n_joints == n == len(r.joint_names)
    for i, v in lower.items():
        assert r.lower[i] == pytest.approx(v, abs=1e-4)
    for i, v in upper.items():
        assert r.upper[i] == pytest.approx(v, abs=1e-4)
    for i, v in velocity.items():
        assert r.velocity_limit[i] == pytest.approx(v, abs=1e-4)


def test_published_kinematics_at_zero() -> None:
    # Panda zero pose: flange at (0.088, 0, 0.333 + 0.316 + 0.384 - 0.107) in the base frame.
    base = np.eye(4)
    p, _ = R.fk(R.load_robot("panda", base), np.zeros(7))
    np.testing.assert_allclose(p, [0.088, 0.0, 0.926], atol=1e-9)
    # iiwa 14: 0.36 + 0.42 + 0.4 + 0.126 m straight up.
    p, _ = R.fk(R.load_robot("iiwa14", base), np.zeros(7))
    np.testing.assert_allclose(p, [0.0, 0.0, 1.306], atol=1e-9)
    # UR5e DH: (a2 + a3, -(d4 + d6), d1 - d5).
    p, _ = R.fk(R.load_robot("ur5e", base), np.zeros(6))
    np.testing.assert_allclose(p, [-0.8172, -0.2329, 0.0628], atol=1e-9)


def test_unknown_robot_lists_valid_names() -> None:
    with pytest.raises(InputError, match="panda, iiwa14, ur5e"):
        R.load_robot("kr6")
    with pytest.raises(InputError):
        R.load_robot("panda", mount=np.eye(3))


def test_mount_applies(robot: R.Robot) -> None:
    q = robot.home
    p_base, _ = R.fk(robot.with_mount(np.eye(4)), q)
    mount = R.pose_matrix([0.1, -0.2, 0.3], [np.cos(0.3), 0.0, 0.0, np.sin(0.3)])
    p, _ = R.fk(robot.with_mount(mount), q)
    np.testing.assert_allclose(p, mount[:3, :3] @ p_base + mount[:3, 3], atol=1e-12)


def test_fk_batch_matches_fk(robot: R.Robot) -> None:
    rng = np.random.default_rng(1)
    qs = rng.uniform(robot.lower, robot.upper, size=(5, robot.n_joints))
    pos, quat = R.fk_batch(robot, qs)
    assert pos.shape == (5, 3) and quat.shape == (5, 4)
    for i in range(5):
        p, qq = R.fk(robot, qs[i])
        np.testing.assert_allclose(pos[i], p, atol=1e-12)
        np.testing.assert_allclose(quat[i], qq, atol=1e-12)


def test_fk_ik_round_trip(robot: R.Robot) -> None:
    rng = np.random.default_rng(0)
    for _ in range(15):
        q_true = rng.uniform(robot.lower, robot.upper)
        p, quat = R.fk(robot, q_true)
        res = R.solve_ik(robot, p, quat, tol_m=1e-7, tol_rad=1e-7)
        assert res.success, res.reason
        assert np.all(res.q >= robot.lower) and np.all(res.q <= robot.upper)
        p2, quat2 = R.fk(robot, res.q)
        assert np.linalg.norm(p2 - p) < 1e-6
        angle = 2 * np.arccos(min(1.0, abs(float(quat2 @ quat))))
        assert angle < 1e-6


def test_position_only_ik(robot: R.Robot) -> None:
    res = R.solve_ik(robot, [-0.6, 0.1, 0.2])
    assert res.success
    p, _ = R.fk(robot, res.q)
    assert np.linalg.norm(p - [-0.6, 0.1, 0.2]) < 1e-4
    res = R.solve_ik(robot, [-0.6, 0.1, 0.2], orientation="free")
    assert res.success


def test_far_target_unreachable(robot: R.Robot) -> None:
    res = R.solve_ik(robot, [3.0, 0.0, 0.5])
    assert not res.success
    assert res.reason is not None and res.reason.startswith("out of reach")
    # Just inside the reach bound (a sum of link lengths, loose): found by the solver itself.
    far = robot.mount[:3, :3] @ (robot.shoulder + np.array([1.0, 0, 0]) * (robot.reach_m * 0.999))
    far = far + robot.mount[:3, 3]
    res = R.solve_ik(robot, far, robot.tool_quat, restarts=2)
    assert not res.success and "out of reach" in (res.reason or "")


def test_joint_limit_only_target_is_reported() -> None:
    r = R.load_robot("ur5e")
    q_target = r.home.copy()
    q_target[0] += 0.6
    p, quat = R.fk(r, q_target)
    tight = r.with_limits(
        lower=np.r_[r.home[0] - 0.1, r.lower[1:]], upper=np.r_[r.home[0] + 0.1, r.upper[1:]]
    )
    res = R.solve_ik(tight, p, quat, q0=tight.home, restarts=3)
    assert not res.success
    assert res.reason is not None and res.reason.startswith("joint limit")
    assert "shoulder_pan_joint" in res.reason
    assert np.all(res.q >= tight.lower) and np.all(res.q <= tight.upper)


def test_solutions_never_violate_limits() -> None:
    r = R.load_robot("panda")
    rng = np.random.default_rng(3)
    for p in grid_targets()[rng.choice(990, size=30, replace=False)]:
        res = R.solve_ik(r, p, r.tool_quat, q0=rng.uniform(r.lower, r.upper), restarts=3)
        assert np.all(res.q >= r.lower) and np.all(res.q <= r.upper)


def test_default_mount_reaches_workspace(robot: R.Robot) -> None:
    # A coarse subset (the 8 corners, the centre, p0 and every 7th grid point); the full grid
    # is checked by benchmarks/ik.py.
    g = grid_targets()
    lo, hi = g.min(0), g.max(0)
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    pts = np.vstack([corners, (lo + hi) / 2, P0, g[::7]])
    rep = R.check_reachability(robot, pts, diagnose=False)
    assert rep.n_reachable == rep.n_points, rep.reasons


def _smooth_path(n: int = 120, duration: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, duration, n)
    s = 0.5 - 0.5 * np.cos(np.pi * t / duration)
    start, goal = P0, np.array([-0.65, -0.25, 0.4])
    return t, start + s[:, None] * (goal - start)


def test_trajectory_continuous(robot: R.Robot) -> None:
    t, pos = _smooth_path()
    assert inside_workspace(pos[None])[0]
    traj = R.ik_trajectory(robot, pos, np.tile(robot.tool_quat, (len(t), 1)), t=t)
    assert traj.success, traj.reason
    assert traj.q.shape == traj.qd.shape == traj.qdd.shape == (len(t), robot.n_joints)
    assert traj.joint_names == robot.joint_names
    assert traj.max_position_error_m <= 1e-4
    assert traj.max_orientation_error_rad is not None and traj.max_orientation_error_rad <= 1e-3
    # No jumps: consecutive configurations within what the velocity limits allow.
    dq = np.abs(np.diff(traj.q, axis=0))
    assert np.all(dq <= robot.velocity_limit * np.diff(t)[:, None])
    # Velocity by finite differences agrees with the Cartesian speed through the Jacobian.
    i = len(t) // 2
    jac = pin.computeFrameJacobian(
        robot.model,
        robot.data,
        traj.q[i],
        robot.ee_frame_id,
        pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    )
    v_plan = np.gradient(pos, t, axis=0)[i]
    v_robot = robot.mount[:3, :3] @ (jac @ traj.qd[i])[:3]
    np.testing.assert_allclose(v_robot, v_plan, atol=2e-3)
    # Position only, orientation kept near the default as a secondary task.
    traj2 = R.ik_trajectory(robot, pos, None, t=t)
    assert traj2.success and traj2.max_orientation_error_rad is None


def test_too_fast_path_violates_velocity_limit(robot: R.Robot) -> None:
    t, pos = _smooth_path(duration=0.15)
    traj = R.ik_trajectory(robot, pos, np.tile(robot.tool_quat, (len(t), 1)), t=t)
    assert not traj.success
    assert traj.failed_index is not None
    assert traj.reason is not None and "velocity limit exceeded" in traj.reason
    assert traj.max_velocity_ratio > 1.0
    assert not np.isnan(traj.q).any()


def test_unreachable_waypoint_index(robot: R.Robot) -> None:
    t, pos = _smooth_path(n=50)
    pos = pos.copy()
    pos[30:] += [-3.0, 0.0, 0.0]  # a waypoint 3 m away from the workspace
    traj = R.ik_trajectory(robot, pos, None, t=t)
    assert not traj.success
    assert traj.failed_index == 30
    assert traj.reason is not None and "waypoint 30" in traj.reason
    assert "out of reach" in traj.reason
    assert np.isnan(traj.q[30:]).all() and not np.isnan(traj.q[:30]).any()


def test_robot_feasibility() -> None:
    r = R.load_robot("ur5e")
    t, pos = _smooth_path()
    fast_t, fast = _smooth_path(duration=0.15)
    bad = pos + np.array([-3.0, 0.0, 0.0])
    rep = R.robot_feasibility(r, [(pos, None, t), (fast, None, fast_t), (bad, None, t)])
    assert rep.n_plans == 3 and rep.n_feasible == 1
    assert rep.feasible == [True, False, False]
    assert rep.reasons[0] is None and "velocity" in (rep.reasons[1] or "")
    assert "out of reach" in (rep.reasons[2] or "")
    assert rep.rate == pytest.approx(100 / 3)


def test_tool_orientations_keep_rotation() -> None:
    r = R.load_robot("panda")
    ang = np.linspace(0, 0.5, 5)
    hand = np.stack([np.cos(ang / 2), np.zeros(5), np.zeros(5), np.sin(ang / 2)], axis=1)
    tool = R.tool_orientations(r, hand)
    np.testing.assert_allclose(np.abs(tool[0] @ r.tool_quat), 1.0, atol=1e-12)
    rel = 2 * np.arccos(np.clip(np.abs(tool @ tool[0]), 0, 1))
    np.testing.assert_allclose(rel, ang, atol=1e-9)


def test_bad_inputs(robot: R.Robot) -> None:
    with pytest.raises(InputError):
        R.solve_ik(robot, [np.nan, 0, 0])
    with pytest.raises(InputError):
        R.fk(robot, np.zeros(robot.n_joints + 1))
    with pytest.raises(InputError):
        R.ik_trajectory(robot, np.zeros((3, 3)), dt_s=None)
    with pytest.raises(InputError):
        R.solve_ik(robot, [-0.6, 0, 0.2], orientation="sideways")
