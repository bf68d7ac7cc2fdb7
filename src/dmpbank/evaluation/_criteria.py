"""The paper's two criteria, and their readings for hammering and screwing (INTERFACES).

* Discrete sub-tasks: success = the whole trajectory inside the workspace (every sample, 1e-9 m
  tolerance) AND ``|p(t_f) - g| < 15 mm`` (the paper's Sec. II, criteria 1 and 2).
* Hammering: each grid point is both the start and the nail; success = inside AND every strike's
  lowest point within 15 mm of the nail. A strike's lowest point is a local minimum of the
  height ``z`` at least :data:`STRIKE_PROMINENCE` of the plan's height range below the highest
  point within half a period on either side.
* Screwing: each grid point is the screw; success = the tool position stays inside and within
  15 mm of the screw AND every complete cycle turns the tool about its axis by at least 90 % of
  the demonstrated peak-to-peak rotation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dmpbank._cycles import cycle_ptp, strike_mask
from dmpbank.evaluation_grid import held_samples, inside_workspace
from dmpbank.rotations import qmean, twist_angle

__all__ = [
    "GOAL_TOLERANCE_M",
    "ROTATION_FRACTION",
    "cycle_rotations",
    "judge_discrete",
    "judge_hammering",
    "judge_screwing",
    "strike_mask",
    "strike_points",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: The paper's second criterion, metres.
GOAL_TOLERANCE_M = 0.015
#: Screwing: share of the demonstrated rotation every cycle must reach.
ROTATION_FRACTION = 0.9


def judge_discrete(position: FloatArray, goals: FloatArray) -> tuple[BoolArray, BoolArray]:
    """Criteria of a discrete sub-task.

    Parameters
    ----------
    position : ndarray, shape (n, n_steps, 3)
    goals : ndarray, shape (n, 3)

    Returns
    -------
    inside : ndarray of bool, shape (n,)
    goal_reached : ndarray of bool, shape (n,)
        ``|p(t_f) - g| < 15 mm``.
    """
    end = np.linalg.norm(position[:, -1] - goals, axis=1)
    return inside_workspace(position), end < GOAL_TOLERANCE_M


def strike_points(position: FloatArray, rate_hz: float, period_s: float) -> list[FloatArray]:
    """The lowest point of every strike of each hammering plan (see :func:`strike_mask`).

    Returns
    -------
    list of ndarray, each of shape (n_strikes, 3)
    """
    mask = strike_mask(position, rate_hz, period_s)
    return [p[m] for p, m in zip(position, mask, strict=True)]


def judge_hammering(
    position: FloatArray, nails: FloatArray, rate_hz: float, period_s: float
) -> tuple[BoolArray, BoolArray]:
    """Criteria of hammering.

    Returns
    -------
    inside : ndarray of bool, shape (n,)
    strikes_ok : ndarray of bool, shape (n,)
        At least one strike, and every strike's lowest point within 15 mm of the nail.
    """
    mask = strike_mask(position, rate_hz, period_s)
    plan, sample = np.nonzero(mask)  # only the strikes' lowest points are measured
    miss = np.linalg.norm(position[plan, sample] - nails[plan], axis=1) >= GOAL_TOLERANCE_M
    ok = mask.any(axis=1) & (np.bincount(plan[miss], minlength=len(position)) == 0)
    return inside_workspace(position), ok


def cycle_rotations(quat: FloatArray, rate_hz: float, period_s: float) -> list[FloatArray]:
    """Peak-to-peak rotation about the tool axis (body x) in every complete cycle, radians.

    Parameters
    ----------
    quat : ndarray, shape (n, n_steps, 4)
    rate_hz, period_s : float

    Returns
    -------
    list of ndarray, each of shape (n_cycles,)
    """
    twists = np.stack([twist_angle(q, qmean(q)) for q in quat])
    return cycle_ptp(twists, rate_hz, period_s)


def judge_screwing(
    position: FloatArray,
    quat: FloatArray,
    screws: FloatArray,
    rate_hz: float,
    period_s: float,
    demonstrated_rad: float,
) -> tuple[BoolArray, BoolArray]:
    """Criteria of screwing.

    Parameters
    ----------
    position : ndarray, shape (n, n_steps, 3)
    quat : ndarray, shape (n, n_steps, 4) or (n_steps, 4)
        One orientation per plan, or one shared by all of them (judged once).
    screws : ndarray, shape (n, 3)
    rate_hz, period_s, demonstrated_rad : float

    Returns
    -------
    held : ndarray of bool, shape (n,)
        Inside the workspace and within 15 mm of the screw throughout.
    turned : ndarray of bool, shape (n,)
        At least one complete cycle, each >= 90 % of ``demonstrated_rad``.
    """
    held = held_samples(position)
    near = np.linalg.norm(held - screws[:, None, :], axis=2).max(axis=1) < GOAL_TOLERANCE_M
    shared = quat.ndim == 2
    cycles = cycle_rotations(quat[None] if shared else quat, rate_hz, period_s)
    turned = np.array(
        [len(c) > 0 and bool(np.all(c >= ROTATION_FRACTION * demonstrated_rad)) for c in cycles],
        dtype=bool,
    )
    if shared:
        turned = np.full(len(position), bool(turned[0]))
    return inside_workspace(position) & near, turned
