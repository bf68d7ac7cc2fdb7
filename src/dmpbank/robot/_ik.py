"""Forward kinematics and damped-least-squares inverse kinematics on the flange frame."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dmpbank.errors import InputError
from dmpbank.robot._model import Robot, quat_to_matrix

__all__ = ["IKResult", "fk", "fk_batch", "solve_ik"]

FloatArray = NDArray[np.float64]
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Weight of the orientation rows (metres per radian) in the 6-D least-squares problem.
_W_ROT = 0.3
#: Largest joint step of one iteration, rad.
_MAX_STEP = 0.6
#: Gain of the secondary (default-orientation) task, per iteration.
_K_SECONDARY = 0.3
#: Orientation modes when a target has no orientation.
ORIENTATIONS = ("default", "free")


@dataclass
class IKResult:
    """The outcome of one inverse-kinematics solve.

    Attributes
    ----------
    q : ndarray, shape (n_joints,)
        The solution (success) or the best configuration found (failure; never use it as a
        solution). Always within the joint limits.
    success : bool
        Both errors below their tolerances with every joint within its limits.
    position_error_m : float
        Distance between the flange and the target position, metres.
    orientation_error_rad : float
        Angle between the flange and the target orientation (0 when orientation is free; for the
        ``default`` secondary orientation, the angle to the default tool orientation).
    iterations : int
        Jacobian evaluations over all attempts.
    reason : str or None
        Why it failed: ``out of reach ...``, ``joint limit ...`` or ``no convergence ...``.
    """

    q: FloatArray
    success: bool
    position_error_m: float
    orientation_error_rad: float
    iterations: int
    reason: str | None = None


def _as_q(robot: Robot, q: Any) -> FloatArray:
    arr = np.asarray(q, dtype=float)
    if arr.shape[-1:] != (robot.n_joints,):
        raise InputError(
            f"{robot.name}: configuration must have {robot.n_joints} joints, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{robot.name}: configuration contains NaN or inf")
    return arr


def _matrix_to_quat(r: FloatArray) -> FloatArray:
    """(w, x, y, z) with w >= 0 from rotation matrices (..., 3, 3)."""
    xyzw = Rotation.from_matrix(r.reshape(-1, 3, 3)).as_quat()
    out = np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=1)
    out[out[:, 0] < 0] *= -1.0
    return out.reshape(*r.shape[:-2], 4)


def _base_pose(robot: Robot, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    pin.framesForwardKinematics(robot.model, robot.data, q)
    m = robot.data.oMf[robot.ee_frame_id]
    return np.array(m.translation), np.array(m.rotation)


def fk(robot: Robot, q: Any) -> tuple[FloatArray, FloatArray]:
    """Flange pose in the planning frame.

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n_joints,)
        Joint angles, rad.

    Returns
    -------
    position : ndarray, shape (3,)
        Metres, planning frame.
    quat_wxyz : ndarray, shape (4,)
        Orientation (w, x, y, z) with w >= 0, planning frame.
    """
    qa = _as_q(robot, q)
    if qa.ndim != 1:
        raise InputError(f"fk takes one configuration (n_joints,); use fk_batch for {qa.shape}")
    p, r = _base_pose(robot, qa)
    mr = robot.mount[:3, :3]
    return mr @ p + robot.mount[:3, 3], _matrix_to_quat(mr @ r)


def fk_batch(robot: Robot, q: Any) -> tuple[FloatArray, FloatArray]:
    """Flange poses in the planning frame for many configurations.

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n, n_joints)

    Returns
    -------
    positions : ndarray, shape (n, 3)
    quats_wxyz : ndarray, shape (n, 4)
        w >= 0 at every sample (not made continuous).
    """
    qa = np.atleast_2d(_as_q(robot, q))
    pos = np.empty((len(qa), 3))
    rot = np.empty((len(qa), 3, 3))
    for i, qi in enumerate(qa):
        pos[i], rot[i] = _base_pose(robot, qi)
    mr = robot.mount[:3, :3]
    return pos @ mr.T + robot.mount[:3, 3], _matrix_to_quat(mr @ rot)


def _rot_error(r_target: FloatArray, r: FloatArray) -> FloatArray:
    """Rotation vector (world frame) taking ``r`` to ``r_target``."""
    return np.asarray(pin.log3(r_target @ r.T))


class _Solver:
    """Damped least squares with joint-limit clamping and an active set, base frame."""

    def __init__(self, robot: Robot, *, limits: bool = True) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.data
        self.fid = robot.ee_frame_id
        n = robot.n_joints
        if limits:
            self.lower, self.upper = robot.lower, robot.upper
        else:
            self.lower, self.upper = np.full(n, -np.inf), np.full(n, np.inf)
        self.eye3 = np.eye(3)
        self.eye6 = np.eye(6)
        self.eye_n = np.eye(n)
        self.w6 = np.array([1.0, 1.0, 1.0, _W_ROT, _W_ROT, _W_ROT])
        self.last: tuple[FloatArray, FloatArray, FloatArray] | None = None

    def run(
        self,
        q: FloatArray,
        p_t: FloatArray,
        r_t: FloatArray,
        mode: str,
        tol_m: float,
        tol_rad: float,
        max_iter: int,
        reuse: bool = False,
    ) -> tuple[FloatArray, bool, float, float, int]:
        """Iterate from ``q``; mode ``pose`` (6-D), ``secondary`` (3-D + orientation in the
        null space) or ``free`` (3-D). Returns (q, converged, e_pos, e_rot, iterations).

        With ``reuse``, ``q`` must be the configuration of the previous call's result: its
        Jacobian and flange pose (kept from that call's last evaluation) make the first step,
        which saves one evaluation per waypoint along a path (a Newton step towards the next
        waypoint, without the drift in the null space that a linear extrapolation would carry).
        """
        model, data, fid = self.model, self.data, self.fid
        lower, upper = self.lower, self.upper
        q = np.clip(q, lower, upper)
        e_p_norm = e_r_norm = np.inf
        start = 0
        if reuse and self.last is not None:
            jac, trans, rot = self.last
            start = 1
            e_p = p_t - trans
            e_r = None if mode == "free" else _rot_error(r_t, rot)
            q = np.clip(q + self._step(jac, e_p, e_r, mode, q), lower, upper)
        for it in range(start, max_iter + 1):
            jac = pin.computeFrameJacobian(model, data, q, fid, _LWA)
            m = data.oMf[fid]
            trans = m.translation
            rot = m.rotation
            e_p = p_t - trans
            e_p_norm = float(np.sqrt(e_p @ e_p))
            if mode == "free":
                e_r_norm = 0.0
                e_r = None
            else:
                e_r = _rot_error(r_t, rot)
                e_r_norm = float(np.sqrt(e_r @ e_r))
            if e_p_norm < tol_m and (mode != "pose" or e_r_norm < tol_rad):
                self.last = (jac, np.array(trans), np.array(rot))
                return q, True, e_p_norm, e_r_norm, it
            if it == max_iter:
                break
            dq = self._step(jac, e_p, e_r, mode, q)
            q = np.clip(q + dq, lower, upper)
        self.last = None
        return q, False, e_p_norm, e_r_norm, max_iter

    def _solve(self, jac: FloatArray, err: FloatArray, eye: FloatArray) -> FloatArray:
        # Levenberg-Marquardt damping: grows with the squared error, vanishes at the solution.
        lam = 1e-9 + 0.05 * float(err @ err)
        out: FloatArray = jac.T @ np.linalg.solve(jac @ jac.T + lam * eye, err)
        return out

    def _step(
        self, jac: FloatArray, e_p: FloatArray, e_r: FloatArray | None, mode: str, q: FloatArray
    ) -> FloatArray:
        free = np.ones(len(q), dtype=bool)
        dq = np.zeros(len(q))
        for _ in range(3):
            j = jac * free
            if mode == "pose":
                assert e_r is not None
                w = self.w6
                err = np.concatenate([e_p, e_r]) * w
                dq = self._solve(j * w[:, None], err, self.eye6)
            else:
                jp = j[:3]
                lam = 1e-9 + 0.05 * float(e_p @ e_p)
                inv = jp.T @ np.linalg.inv(jp @ jp.T + lam * self.eye3)
                dq = inv @ e_p
                if mode == "secondary":
                    assert e_r is not None
                    null = self.eye_n - inv @ jp
                    jr = j[3:] @ null
                    err_r = _K_SECONDARY * e_r - j[3:] @ dq
                    dq = dq + null @ (jr.T @ np.linalg.solve(jr @ jr.T + 1e-2 * self.eye3, err_r))
            big = np.max(np.abs(dq))
            if big > _MAX_STEP:
                dq *= _MAX_STEP / big
            q_new = q + dq
            blocked = free & (((q_new < self.lower) & (dq < 0)) | ((q_new > self.upper) & (dq > 0)))
            if not blocked.any():
                break
            # Joints that would leave their range are held (at the limit) and the step re-solved.
            free &= ~blocked
            if not free.any():
                break
        return dq


def _targets(robot: Robot, position: Any, quat_wxyz: Any) -> tuple[FloatArray, FloatArray | None]:
    """Planning-frame target -> base-frame position (3,) and rotation (3, 3) or None."""
    p = np.asarray(position, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(f"target position must be 3 finite numbers, got {position!r}")
    inv = robot.base_inverse
    p_b = inv[:3, :3] @ p + inv[:3, 3]
    if quat_wxyz is None:
        return p_b, None
    qa = np.asarray(quat_wxyz, dtype=float)
    if qa.shape != (4,) or not np.all(np.isfinite(qa)) or np.linalg.norm(qa) < 1e-9:
        raise InputError(f"target quaternion must be 4 finite numbers (w, x, y, z), got {qa!r}")
    return p_b, inv[:3, :3] @ quat_to_matrix(qa)


def _limit_report(robot: Robot, q: FloatArray) -> str:
    out = []
    for name, v, lo, hi in zip(robot.joint_names, q, robot.lower, robot.upper, strict=True):
        if v < lo - 1e-9 or v > hi + 1e-9:
            out.append(f"{name} = {v:.3f} rad outside [{lo:.4f}, {hi:.4f}]")
    return "; ".join(out)


def _wrap_into_limits(robot: Robot, q: FloatArray) -> FloatArray:
    """Shift revolute angles by multiples of 2 pi into the limits where that is possible."""
    out = q.copy()
    two_pi = 2 * np.pi
    k = np.ceil((robot.lower - out) / two_pi)
    shifted = out + k * two_pi
    ok = shifted <= robot.upper
    out[ok] = shifted[ok]
    return out


def _seeds(robot: Robot, rng: np.random.Generator, n: int) -> FloatArray:
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    return rng.uniform(lo, hi, size=(n, robot.n_joints))


def _solve_base(
    robot: Robot,
    p_b: FloatArray,
    r_b: FloatArray | None,
    q0: FloatArray,
    *,
    orientation: str,
    tol_m: float,
    tol_rad: float,
    max_iter: int,
    restarts: int,
    seed: int,
    solver: _Solver | None = None,
    diagnose: bool = True,
) -> IKResult:
    """IK in the robot base frame (the mount already applied)."""
    if r_b is not None:
        mode, r_t = "pose", r_b
    elif orientation == "free":
        mode, r_t = "free", np.eye(3)
    else:
        mode = "secondary"
        r_t = robot.base_inverse[:3, :3] @ quat_to_matrix(robot.tool_quat)
    dist = float(np.linalg.norm(p_b - robot.shoulder))
    if dist > robot.reach_m + tol_m:
        return IKResult(
            np.clip(q0, robot.lower, robot.upper),
            False,
            dist - robot.reach_m,
            np.nan,
            0,
            f"out of reach: target {dist:.3f} m from the first joint, reach {robot.reach_m:.3f} m",
        )
    s = _Solver(robot) if solver is None else solver
    total = 0
    best: tuple[float, FloatArray, float, float] | None = None
    rng = np.random.default_rng(seed)
    starts = [q0]
    for attempt in range(restarts + 1):
        if attempt >= len(starts):
            starts.extend(_seeds(robot, rng, restarts))
        q, ok, ep, er, it = s.run(starts[attempt], p_b, r_t, mode, tol_m, tol_rad, max_iter)
        total += it + 1
        if not ok and mode == "secondary":
            # The default orientation is a wish, not a constraint: finish on the position alone.
            q, ok, ep, _, it = s.run(q, p_b, r_t, "free", tol_m, tol_rad, max_iter)
            er = float(np.linalg.norm(_rot_error(r_t, s.data.oMf[s.fid].rotation)))
            total += it + 1
        if ok:
            return IKResult(q, True, ep, er if mode != "free" else 0.0, total, None)
        score = ep + _W_ROT * (er if mode == "pose" else 0.0)
        if best is None or score < best[0]:
            best = (score, q, ep, er)
    assert best is not None
    _, q_best, ep, er = best
    if mode == "secondary":
        mode = "free"
    reason = f"no convergence: best pose found {ep * 1000:.2f} mm"
    if mode == "pose":
        reason += f" / {np.degrees(er):.2f} deg"
    reason += f" from the target after {restarts + 1} attempts"
    if diagnose:
        # Without the joint limits: reachable only by violating them, or out of reach?
        free = _Solver(robot, limits=False)
        rng2 = np.random.default_rng(seed + 1)
        found = False
        for start in [q0, *list(_seeds(robot, rng2, max(restarts, 4)))]:
            q, ok, _, _, it = free.run(start, p_b, r_t, mode, tol_m, tol_rad, max_iter)
            total += it + 1
            if not ok:
                continue
            found = True
            q = _wrap_into_limits(robot, q)
            report = _limit_report(robot, q)
            if report:
                reason = (
                    "joint limit: no solution found within the joint limits; "
                    f"without them, one with {report}"
                )
                break
            # Inside the limits after all (up to 2 pi): a solution the restarts missed.
            q, ok, ep2, er2, it = s.run(q, p_b, r_t, mode, tol_m, tol_rad, max_iter)
            total += it + 1
            if ok:
                return IKResult(q, True, ep2, er2 if mode != "free" else 0.0, total, None)
        if not found:
            reason = (
                f"out of reach: closest pose found {ep * 1000:.2f} mm"
                + (f" / {np.degrees(er):.2f} deg" if mode == "pose" else "")
                + " from the target, also without joint limits"
            )
    return IKResult(q_best, False, ep, er if mode != "free" else 0.0, total, reason)


def solve_ik(
    robot: Robot,
    position: Any,
    quat_wxyz: Any = None,
    q0: Any = None,
    *,
    tol_m: float = 1e-4,
    tol_rad: float = 1e-3,
    max_iter: int = 100,
    restarts: int = 20,
    orientation: str = "default",
    seed: int = 0,
) -> IKResult:
    """Inverse kinematics of the flange, within the joint limits.

    Damped least squares (Levenberg-Marquardt damping ``1e-9 + 0.05 |e|^2``) on Pinocchio's
    frame Jacobian, position error in metres and orientation error (``log3``) in radians
    weighted by 0.3 m/rad. Each step is clamped to the joint limits; joints that would leave
    their range are held at the limit and the step re-solved without them (an active set).
    When the warm start fails, up to ``restarts`` seeded random configurations are tried.

    Parameters
    ----------
    robot : Robot
    position : array_like, shape (3,)
        Target flange position, planning frame, metres.
    quat_wxyz : array_like, shape (4,), optional
        Target orientation (w, x, y, z), planning frame. When None the position is the task
        and ``orientation`` says what happens to the orientation.
    q0 : array_like, shape (n_joints,), optional
        Warm start (``robot.home`` by default).
    tol_m, tol_rad : float
        Convergence tolerances on the position (metres) and orientation (rad) errors.
    max_iter : int
        Iterations per attempt.
    restarts : int
        Random restarts after the warm start fails (seeded by ``seed``).
    orientation : {"default", "free"}
        Without ``quat_wxyz``: ``default`` pulls the flange towards ``robot.tool_quat`` as a
        secondary task in the null space of the position task (not guaranteed, not checked);
        ``free`` leaves it to the minimum-norm steps.
    seed : int

    Returns
    -------
    IKResult
        ``success`` False with ``reason`` when no solution within the limits was found; the
        reason says ``out of reach`` (also without joint limits), ``joint limit`` (reachable
        only outside the limits; which joint and value) or ``no convergence``.
    """
    if orientation not in ORIENTATIONS:
        raise InputError(f"orientation must be one of {', '.join(ORIENTATIONS)}")
    p_b, r_b = _targets(robot, position, quat_wxyz)
    start = robot.home if q0 is None else _as_q(robot, q0)
    return _solve_base(
        robot,
        p_b,
        r_b,
        start,
        orientation=orientation,
        tol_m=tol_m,
        tol_rad=tol_rad,
        max_iter=max_iter,
        restarts=restarts,
        seed=seed,
    )
