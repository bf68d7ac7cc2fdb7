"""The paper's two criteria, and their readings for hammering and screwing (INTERFACES).

* Discrete sub-tasks: success = the whole trajectory inside the workspace (every sample, 1e-9 m
  tolerance) AND ``|p(t_f) - g| < 15 mm`` (the paper's Sec. II, criteria 1 and 2).
* Hammering: each grid point is both the start and the nail; success = inside AND every strike's
  lowest point within 15 mm of the nail. A strike is a local minimum of the height ``z`` that is at
  least :data:`STRIKE_PROMINENCE` of the plan's height range deep and at least 0.6 periods from
  the next.
* Screwing: each grid point is the screw; success = the tool position stays inside and within
  15 mm of the screw AND every complete cycle turns the tool about its axis by at least 90 % of
  the demonstrated peak-to-peak rotation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks

from dmpbank.evaluation_grid import inside_workspace
from dmpbank.rotations import qmean, twist_angle

__all__ = [
    "GOAL_TOLERANCE_M",
    "ROTATION_FRACTION",
    "cycle_rotations",
    "judge_discrete",
    "judge_hammering",
    "judge_screwing",
    "strike_points",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: The paper's second criterion, metres.
GOAL_TOLERANCE_M = 0.015
#: Screwing: share of the demonstrated rotation every cycle must reach.
ROTATION_FRACTION = 0.9
#: Hammering: depth of a strike relative to the plan's height range.
STRIKE_PROMINENCE = 0.3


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
    """The lowest point of every strike of each hammering plan.

    Parameters
    ----------
    position : ndarray, shape (n, n_steps, 3)
    rate_hz, period_s : float

    Returns
    -------
    list of ndarray, each of shape (n_strikes, 3)
    """
    out = []
    distance = max(1, int(0.6 * period_s * rate_hz))
    for p in position:
        z = p[:, 2]
        span = float(np.ptp(z))
        if span <= 0:
            out.append(np.zeros((0, 3)))
            continue
        peaks, _ = find_peaks(-z, distance=distance, prominence=STRIKE_PROMINENCE * span)
        out.append(p[peaks])
    return out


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
    strikes = strike_points(position, rate_hz, period_s)
    ok = np.array(
        [
            len(s) > 0 and bool(np.all(np.linalg.norm(s - nail, axis=1) < GOAL_TOLERANCE_M))
            for s, nail in zip(strikes, nails, strict=True)
        ],
        dtype=bool,
    )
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
    per = max(2, round(period_s * rate_hz))
    out = []
    for q in quat:
        twist = twist_angle(q, qmean(q))
        n_cycles = len(twist) // per
        cycles = twist[: n_cycles * per].reshape(n_cycles, per)
        out.append(np.ptp(cycles, axis=1) if n_cycles else np.zeros(0))
    return out


def judge_screwing(
    position: FloatArray,
    quat: FloatArray,
    screws: FloatArray,
    rate_hz: float,
    period_s: float,
    demonstrated_rad: float,
) -> tuple[BoolArray, BoolArray]:
    """Criteria of screwing.

    Returns
    -------
    held : ndarray of bool, shape (n,)
        Inside the workspace and within 15 mm of the screw throughout.
    turned : ndarray of bool, shape (n,)
        At least one complete cycle, each >= 90 % of ``demonstrated_rad``.
    """
    near = np.linalg.norm(position - screws[:, None, :], axis=2).max(axis=1) < GOAL_TOLERANCE_M
    cycles = cycle_rotations(quat, rate_hz, period_s)
    turned = np.array(
        [len(c) > 0 and bool(np.all(c >= ROTATION_FRACTION * demonstrated_rad)) for c in cycles],
        dtype=bool,
    )
    return inside_workspace(position) & near, turned
