"""Reachability of a set of target positions at a fixed tool orientation."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError
from dmpbank.robot._ik import _solve_base, _Solver, _targets
from dmpbank.robot._model import Robot

__all__ = ["ReachabilityReport", "check_reachability"]

FloatArray = NDArray[np.float64]


@dataclass
class ReachabilityReport:
    """Which targets the flange reaches within the joint limits.

    Attributes
    ----------
    n_points, n_reachable : int
    failed : list of int
        Indices of the unreachable targets.
    reasons : list of str
        Why, per failed target.
    min_joint_margin_rad : float
        Smallest distance of any joint to its limits over all the solutions, rad.
    q : ndarray, shape (n_points, n_joints)
        The solutions (NaN rows where unreachable).
    """

    n_points: int
    n_reachable: int
    failed: list[int]
    reasons: list[str]
    min_joint_margin_rad: float
    q: FloatArray


def check_reachability(
    robot: Robot,
    points: Any,
    quat_wxyz: Any = None,
    *,
    restarts: int = 10,
    diagnose: bool = True,
) -> ReachabilityReport:
    """Solve IK at every target (warm-started from the previous solution, in order).

    Parameters
    ----------
    robot : Robot
    points : array_like, shape (n, 3)
        Target flange positions, planning frame, metres (for example
        ``dmpbank.evaluation_grid.grid_targets()``).
    quat_wxyz : array_like, shape (4,), optional
        The tool orientation required at every target; ``robot.tool_quat`` by default.
    restarts : int
        Random restarts per target after the warm start fails.
    diagnose : bool
        Classify failures (``out of reach`` / ``joint limit``); slower.

    Returns
    -------
    ReachabilityReport
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3), got {pts.shape}")
    quat = robot.tool_quat if quat_wxyz is None else quat_wxyz
    q_all = np.full((len(pts), robot.n_joints), np.nan)
    failed: list[int] = []
    reasons: list[str] = []
    solver = _Solver(robot)
    q = robot.home
    margin = np.inf
    for i, p in enumerate(pts):
        p_b, r_b = _targets(robot, p, quat)
        res = _solve_base(
            robot,
            p_b,
            r_b,
            q,
            orientation="default",
            tol_m=1e-4,
            tol_rad=1e-3,
            max_iter=100,
            restarts=restarts,
            seed=i,
            solver=solver,
            diagnose=diagnose,
        )
        if not res.success:
            failed.append(i)
            reasons.append(f"target {i} {p.tolist()}: {res.reason}")
            continue
        q = res.q
        q_all[i] = q
        margin = min(margin, float(np.min(np.minimum(q - robot.lower, robot.upper - q))))
    return ReachabilityReport(
        len(pts), len(pts) - len(failed), failed, reasons, float(margin), q_all
    )
