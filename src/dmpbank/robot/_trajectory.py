"""IK along a Cartesian path, warm-started, with joint position and velocity limits checked."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError
from dmpbank.robot._ik import ORIENTATIONS, _as_q, _matrix_to_quat, _solve_base, _Solver
from dmpbank.robot._model import Robot, quat_to_matrix

__all__ = [
    "FeasibilityReport",
    "JointTrajectory",
    "ik_trajectory",
    "robot_feasibility",
    "tool_orientations",
]

FloatArray = NDArray[np.float64]


@dataclass
class JointTrajectory:
    """Joint-space trajectory of the arm for a Cartesian path.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Seconds.
    q, qd, qdd : ndarray, shape (n, n_joints)
        Joint angles (rad), velocities (rad/s) and accelerations (rad/s^2) by finite
        differences (``numpy.gradient`` on ``t``). When IK failed at ``failed_index`` the rows
        from there on are NaN: never use them.
    joint_names : list of str
        The arm joints.
    success : bool
        Every waypoint solved within the tolerances, every joint within its position and
        velocity limits.
    max_position_error_m : float
        Largest flange position error over the solved waypoints, metres.
    max_orientation_error_rad : float or None
        Largest orientation error over the solved waypoints; None without orientation targets.
    failed_index : int or None
        First waypoint that failed (IK or a limit), None on success.
    reason : str or None
        What failed there: ``out of reach``, ``joint limit``, ``no convergence`` or ``velocity
        limit`` with the joint and the value.
    iterations : int
        Jacobian evaluations over the whole path (a measure of the IK cost).
    max_velocity_ratio : float
        Largest ``|qd| / velocity_limit`` over the solved waypoints: above 1 the path is too
        fast, and stretching its time by this factor would bring it within the limits.
    position_error_m : ndarray, shape (n,)
        Flange position error per waypoint (NaN where not solved).
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    joint_names: list[str]
    success: bool
    max_position_error_m: float
    max_orientation_error_rad: float | None
    failed_index: int | None
    reason: str | None
    iterations: int = 0
    max_velocity_ratio: float = 0.0
    position_error_m: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)


def _times(n: int, dt_s: float | None, t: Any) -> FloatArray:
    if t is not None:
        ta = np.asarray(t, dtype=float)
        if ta.shape != (n,) or not np.all(np.isfinite(ta)):
            raise InputError(f"t must have shape ({n},) and be finite, got {ta.shape}")
        if n > 1 and np.any(np.diff(ta) <= 0):
            raise InputError("t must be strictly increasing")
        return ta
    if dt_s is None or not np.isfinite(dt_s) or dt_s <= 0:
        raise InputError("give the waypoint times t or a positive time step dt_s")
    return np.arange(n, dtype=np.float64) * np.float64(dt_s)


def _derivative(y: FloatArray, t: FloatArray) -> FloatArray:
    if len(t) < 2:
        return np.zeros_like(y)
    out: FloatArray = np.asarray(np.gradient(y, t, axis=0, edge_order=1), dtype=np.float64)
    return out


def tool_orientations(robot: Robot, quats: Any) -> FloatArray:
    """Map a demonstrated hand orientation to the robot tool, keeping its rotation.

    The robot tool starts at ``robot.tool_quat`` and turns as the hand does:
    ``R_tool(t) = R(t) R(0)^T R_default`` (the hand's rotation since the first sample, applied
    in the planning frame). Useful for rhythmic sub-tasks (the screwing twist) whose absolute
    hand orientation means nothing for a robot flange.

    Parameters
    ----------
    robot : Robot
    quats : array_like, shape (n, 4)
        (w, x, y, z), planning frame.

    Returns
    -------
    ndarray, shape (n, 4)
        (w, x, y, z), continuous in sign.
    """
    qa = np.asarray(quats, dtype=float)
    if qa.ndim != 2 or qa.shape[1] != 4:
        raise InputError(f"quaternions must have shape (n, 4), got {qa.shape}")
    r = quat_to_matrix(qa)
    rel = r @ r[0].T
    out_r = rel @ quat_to_matrix(robot.tool_quat)
    out = _matrix_to_quat(out_r)
    signs = np.sign(np.einsum("ij,ij->i", out[1:], out[:-1]))
    signs[signs == 0] = 1.0
    out[1:] *= np.cumprod(signs)[:, None]
    return out


def ik_trajectory(
    robot: Robot,
    positions: Any,
    quats: Any = None,
    dt_s: float | None = None,
    t: Any = None,
    q0: Any = None,
    *,
    tol_m: float = 1e-4,
    tol_rad: float = 1e-3,
    max_iter: int = 30,
    restarts: int = 8,
    orientation: str = "default",
    velocity_scale: float = 1.0,
    seed: int = 0,
) -> JointTrajectory:
    """Joint trajectory that follows a Cartesian flange path, within the limits.

    The first waypoint is solved from ``q0`` (``robot.home`` by default) with restarts; each
    next one is warm-started from the previous solution extrapolated linearly. When that fails,
    seeded restarts are tried (a restart that lands on another configuration shows as a joint
    velocity above the limit) and, if nothing converges, the waypoint is diagnosed without the
    joint limits (``out of reach`` or ``joint limit``). The path stops at the first failure.

    Parameters
    ----------
    robot : Robot
    positions : array_like, shape (n, 3)
        Flange positions, planning frame, metres.
    quats : array_like, shape (n, 4), optional
        Flange orientations (w, x, y, z), planning frame; None for position only (see
        ``orientation`` in :func:`dmpbank.robot.solve_ik`).
    dt_s : float, optional
        Time step, seconds (when ``t`` is not given).
    t : array_like, shape (n,), optional
        Waypoint times, seconds, strictly increasing.
    q0 : array_like, shape (n_joints,), optional
        Configuration to start the first solve from.
    tol_m, tol_rad : float
        IK tolerances.
    max_iter, restarts : int
        Iterations per attempt and restarts per waypoint.
    orientation : {"default", "free"}
        Orientation handling without ``quats``.
    velocity_scale : float
        Fraction of the joint velocity limits that is allowed (1.0 = the maker's limits).
    seed : int

    Returns
    -------
    JointTrajectory
        ``success`` False with ``failed_index`` and ``reason`` when a waypoint is unreachable,
        reachable only outside the joint limits, or the joint velocities exceed the limits.
    """
    if orientation not in ORIENTATIONS:
        raise InputError(f"orientation must be one of {', '.join(ORIENTATIONS)}")
    pos = np.asarray(positions, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) == 0 or not np.all(np.isfinite(pos)):
        raise InputError(f"positions must be a finite (n, 3) array, got shape {pos.shape}")
    n = len(pos)
    times = _times(n, dt_s, t)
    inv = robot.base_inverse
    p_base = pos @ inv[:3, :3].T + inv[:3, 3]
    r_base: FloatArray | None = None
    if quats is not None:
        qa = np.asarray(quats, dtype=float)
        if qa.shape != (n, 4) or not np.all(np.isfinite(qa)):
            raise InputError(f"quats must be a finite ({n}, 4) array, got shape {qa.shape}")
        r_base = inv[:3, :3] @ quat_to_matrix(qa)
    mode = "pose" if r_base is not None else ("free" if orientation == "free" else "secondary")
    r_default = inv[:3, :3] @ quat_to_matrix(robot.tool_quat)
    eye = np.eye(3)

    nj = robot.n_joints
    q = np.full((n, nj), np.nan)
    e_pos = np.full(n, np.nan)
    e_rot = np.full(n, np.nan)
    solver = _Solver(robot)
    total = 0
    failed: int | None = None
    reason: str | None = None
    start = robot.home if q0 is None else _as_q(robot, q0)
    lower, upper = robot.lower, robot.upper
    for i in range(n):
        r_t = r_base[i] if r_base is not None else (eye if mode == "free" else r_default)
        if i > 0:
            qi, ok, ep, er, it = solver.run(
                q[i - 1], p_base[i], r_t, mode, tol_m, tol_rad, max_iter, reuse=True
            )
            total += it
        else:
            ok = False
        if not ok:
            res = _solve_base(
                robot,
                p_base[i],
                r_base[i] if r_base is not None else None,
                start if i == 0 else q[i - 1],
                orientation=orientation,
                tol_m=tol_m,
                tol_rad=tol_rad,
                max_iter=max(max_iter, 100),
                restarts=restarts,
                seed=seed + i,
                solver=solver,
            )
            total += res.iterations
            if not res.success:
                failed, reason = i, f"waypoint {i} (t = {times[i]:.3f} s): {res.reason}"
                break
            qi, ep, er = res.q, res.position_error_m, res.orientation_error_rad
        q[i], e_pos[i], e_rot[i] = qi, ep, er

    n_ok = n if failed is None else failed
    qd = np.full_like(q, np.nan)
    qdd = np.full_like(q, np.nan)
    qd[:n_ok] = _derivative(q[:n_ok], times[:n_ok])
    qdd[:n_ok] = _derivative(qd[:n_ok], times[:n_ok])
    if n_ok:
        bad_pos = (q[:n_ok] < lower - 1e-9) | (q[:n_ok] > upper + 1e-9)
        if bad_pos.any():  # cannot happen (steps are clamped); checked all the same
            i, j = np.argwhere(bad_pos)[0]
            failed, reason = (
                int(i),
                (f"waypoint {i}: joint limit: {robot.joint_names[j]} = {q[i, j]:.4f} rad"),
            )
        limit = robot.velocity_limit * velocity_scale
        ratio = np.abs(qd[:n_ok]) / limit
        vel_ratio = float(ratio.max(initial=0.0)) * velocity_scale
        if ratio.max(initial=0.0) > 1.0 and (failed is None or np.argmax(ratio.max(1)) < failed):
            i = int(np.argmax((ratio > 1.0).any(axis=1)))
            j = int(np.argmax(ratio[i]))
            failed = i
            reason = (
                f"waypoint {i} (t = {times[i]:.3f} s): velocity limit exceeded: "
                f"{robot.joint_names[j]} at {abs(qd[i, j]):.3f} rad/s > {limit[j]:.4f} rad/s"
            )
    else:
        vel_ratio = 0.0
    solved = e_pos[:n_ok]
    return JointTrajectory(
        t=times,
        q=q,
        qd=qd,
        qdd=qdd,
        joint_names=list(robot.joint_names),
        success=failed is None,
        max_position_error_m=float(solved.max()) if n_ok else float("nan"),
        max_orientation_error_rad=(
            float(e_rot[:n_ok].max()) if n_ok and r_base is not None else None
        ),
        failed_index=failed,
        reason=reason,
        iterations=total,
        max_velocity_ratio=vel_ratio,
        position_error_m=e_pos,
    )


@dataclass
class FeasibilityReport:
    """Robot feasibility of a set of plans.

    Attributes
    ----------
    n_plans, n_feasible : int
    feasible : list of bool
        Per plan.
    reasons : list of str or None
        Per plan: None when feasible, else the failing waypoint and why.
    max_position_error_m : list of float
        Per plan, over the solved waypoints.
    max_velocity_ratio : list of float
        Per plan, largest ``|qd| / velocity_limit`` (above 1: too fast by that factor).
    """

    n_plans: int
    n_feasible: int
    feasible: list[bool]
    reasons: list[str | None]
    max_position_error_m: list[float]
    max_velocity_ratio: list[float]

    @property
    def rate(self) -> float:
        """Share of feasible plans, percent (0 for no plans)."""
        return 100.0 * self.n_feasible / self.n_plans if self.n_plans else 0.0


def _unpack(item: Any) -> tuple[Any, Any, Any]:
    if hasattr(item, "position") and hasattr(item, "t"):
        return item.position, getattr(item, "quaternion", None), item.t
    positions, quats, t = item
    return positions, quats, t


def robot_feasibility(
    robot: Robot,
    plans: Iterable[Any],
    *,
    max_error_m: float = 1e-3,
    orientation: str = "default",
    tool_relative: bool = False,
    progress: Any = None,
) -> FeasibilityReport:
    """Which plans the robot can follow: IK-feasible within the joint position and velocity
    limits with flange error <= ``max_error_m`` at every waypoint.

    Parameters
    ----------
    robot : Robot
    plans : iterable
        Each a ``dmpbank.planning.Plan`` (its ``position``, ``quaternion``, ``t``) or a tuple
        ``(positions (n, 3), quats (n, 4) or None, t (n,))``, planning frame.
    max_error_m : float
        Largest flange position error allowed, metres (the issue's 1 mm).
    orientation : {"default", "free"}
        Orientation handling for plans without orientation.
    tool_relative : bool
        Map plan orientations with :func:`tool_orientations` (the robot's default tool
        orientation turned as the hand turns) instead of using them as flange orientations.
    progress : callable, optional
        Called with no argument after each plan (for a progress bar).

    Returns
    -------
    FeasibilityReport
    """
    feasible: list[bool] = []
    reasons: list[str | None] = []
    errors: list[float] = []
    ratios: list[float] = []
    q_start: FloatArray | None = None
    for item in plans:
        positions, quats, t = _unpack(item)
        if quats is not None and tool_relative:
            quats = tool_orientations(robot, quats)
        traj = ik_trajectory(
            robot,
            positions,
            quats,
            t=t,
            q0=q_start,
            tol_m=min(1e-4, max_error_m),
            orientation=orientation,
        )
        ok = traj.success and traj.max_position_error_m <= max_error_m
        why = traj.reason
        if traj.success and not ok:
            why = f"flange error {traj.max_position_error_m * 1e3:.3f} mm > {max_error_m * 1e3} mm"
        if traj.success and q_start is None:
            q_start = traj.q[0]
        feasible.append(bool(ok))
        reasons.append(None if ok else why)
        errors.append(traj.max_position_error_m)
        ratios.append(traj.max_velocity_ratio)
        if progress is not None:
            progress()
    return FeasibilityReport(len(feasible), int(sum(feasible)), feasible, reasons, errors, ratios)
