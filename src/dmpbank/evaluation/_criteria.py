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

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dmpbank._cycles import cycle_ptp_flat, cycle_samples, strike_mask
from dmpbank.evaluation_grid import held_samples, inside_workspace
from dmpbank.rotations import qconj, qmul_matrix, qnormalize

__all__ = [
    "GOAL_TOLERANCE_M",
    "ROTATION_FRACTION",
    "cycle_rotations",
    "cycle_rotations_flat",
    "goal_reached",
    "judge_discrete",
    "judge_hammering",
    "judge_screwing",
    "screw_distance",
    "screwing_held",
    "strike_mask",
    "strike_points",
    "strikes_hit",
    "strikes_hit_rigid",
    "turned_enough",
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
    return inside_workspace(position), goal_reached(position[:, -1], goals)


def goal_reached(end: FloatArray, goals: FloatArray) -> BoolArray:
    """The paper's second criterion, ``|p(t_f) - g| < 15 mm``, for (n, 3) end points."""
    out: BoolArray = np.linalg.norm(end - goals, axis=1) < GOAL_TOLERANCE_M
    return out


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
    return inside_workspace(position), strikes_hit(position, nails, rate_hz, period_s)


def strikes_hit(
    position: FloatArray, nails: FloatArray, rate_hz: float, period_s: float
) -> BoolArray:
    """The second hammering criterion: at least one strike, and every strike's lowest point
    within 15 mm of the nail (:func:`strike_mask`), shape (n,)."""
    mask = strike_mask(position, rate_hz, period_s)
    plan, sample = np.nonzero(mask)  # only the strikes' lowest points are measured
    miss = np.linalg.norm(position[plan, sample] - nails[plan], axis=1) >= GOAL_TOLERANCE_M
    out: BoolArray = mask.any(axis=1) & (np.bincount(plan[miss], minlength=len(position)) == 0)
    return out


def strikes_hit_rigid(
    shape: FloatArray, offsets: FloatArray, nails: FloatArray, rate_hz: float, period_s: float
) -> BoolArray:
    """:func:`strikes_hit` of plans that are one shape moved rigidly, ``shape + offsets[j]``.

    A translation moves the strikes with the plan (the strike test compares heights with
    each other and with the plan's own height range), so they are found once, on the shape;
    each plan's strike points are then measured against its nail.

    Parameters
    ----------
    shape : ndarray, shape (n_steps, 3)
    offsets, nails : ndarray, shape (m, 3)
    rate_hz, period_s : float

    Returns
    -------
    strikes_ok : ndarray of bool, shape (m,)
    """
    mask = strike_mask(shape[None], rate_hz, period_s)[0]
    points = shape[mask]  # (n_strikes, 3)
    if len(points) == 0:
        return np.zeros(len(offsets), dtype=bool)
    at = points[None, :, :] + offsets[:, None, :]  # as the positions are formed
    miss = np.linalg.norm(at - nails[:, None, :], axis=2) >= GOAL_TOLERANCE_M
    out: BoolArray = ~miss.any(axis=1)
    return out


def cycle_rotations(quat: FloatArray, rate_hz: float, period_s: float) -> list[FloatArray]:
    """Peak-to-peak rotation about the tool axis (body x) in every complete cycle, radians.

    The twist of each sample about the tool axis is measured from the plan's mean orientation
    (Markley's average, :func:`dmpbank.rotations.qmean`).

    Parameters
    ----------
    quat : ndarray, shape (n, n_steps, 4)
    rate_hz, period_s : float

    Returns
    -------
    list of ndarray, each of shape (n_cycles,)
    """
    n = len(quat)
    if n == 0:
        return []
    ptp, owner = cycle_rotations_flat(
        list(quat), np.full(n, float(rate_hz)), np.full(n, float(period_s))
    )
    return np.split(ptp, np.searchsorted(owner, np.arange(1, n)))


def cycle_rotations_flat(
    quats: Sequence[FloatArray], rate_hz: FloatArray, period_s: FloatArray
) -> tuple[FloatArray, NDArray[np.intp]]:
    """:func:`cycle_rotations` of many orientations of different lengths and periods at once.

    Parameters
    ----------
    quats : sequence of ndarray, each of shape (n_steps_i, 4)
    rate_hz, period_s : ndarray, shape (n_quats,)

    Returns
    -------
    rotation : ndarray, shape (n_cycles_total,)
        Every complete cycle's rotation, orientation by orientation.
    owner : ndarray of int, shape (n_cycles_total,)
        The orientation each cycle belongs to (non-decreasing).
    """
    if len(quats) == 0:
        return np.empty(0), np.empty(0, dtype=np.intp)
    lengths = np.array([len(q) for q in quats], dtype=np.intp)
    # Markley's mean of each orientation: the top eigenvector of its scatter matrix
    units = np.split(qnormalize(np.concatenate(quats)), np.cumsum(lengths)[:-1])
    scatter = np.stack([u.T @ u for u in units])
    mean = np.linalg.eigh(scatter)[1][:, :, -1]
    mean *= np.where(mean[:, :1] < 0, -1.0, 1.0)
    # conj(mean) * q, one small product per orientation, then the rotation vector of all
    left = qmul_matrix(qconj(mean))  # (n_quats, 4, 4)
    rel = np.concatenate(
        [np.asarray(q, dtype=float) @ m.T for q, m in zip(quats, left, strict=True)]
    )
    twist = _rotation_vector_x(rel)  # about the body x axis
    per = [cycle_samples(r, p) for r, p in zip(rate_hz, period_s, strict=True)]
    return cycle_ptp_flat(twist, lengths, np.array(per, dtype=np.intp))


def _rotation_vector_x(q: FloatArray) -> FloatArray:
    """``qlog(q)[:, 0]`` (the same numbers) without the other two components, shape (n,)."""
    w = q[:, 0]
    flip = w < 0  # the shorter rotation
    sin_half = np.linalg.norm(q[:, 1:], axis=1)
    angle = 2.0 * np.arctan2(sin_half, np.clip(np.where(flip, -w, w), -1.0, 1.0))
    small = sin_half < 1e-12
    factor = np.where(small, 2.0, angle / np.where(small, 1.0, sin_half))
    out: FloatArray = np.where(flip, -q[:, 1], q[:, 1]) * factor
    return out


def turned_enough(
    quats: Sequence[FloatArray],
    rate_hz: FloatArray,
    period_s: FloatArray,
    demonstrated_rad: FloatArray,
) -> BoolArray:
    """The screwing turn criterion for many orientations at once.

    Parameters
    ----------
    quats : sequence of ndarray, each of shape (n_steps_i, 4)
    rate_hz, period_s, demonstrated_rad : ndarray, shape (n_quats,)

    Returns
    -------
    turned : ndarray of bool, shape (n_quats,)
        At least one complete cycle, and every one turning by at least
        :data:`ROTATION_FRACTION` of ``demonstrated_rad``.
    """
    rotation, owner = cycle_rotations_flat(quats, rate_hz, period_s)
    n = len(quats)
    # not (>=): a NaN rotation or demonstration does not count as turned
    short = ~(rotation >= ROTATION_FRACTION * np.asarray(demonstrated_rad, dtype=float)[owner])
    has_cycle = np.bincount(owner, minlength=n) > 0
    return np.asarray(has_cycle & (np.bincount(owner[short], minlength=n) == 0), dtype=bool)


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
    one = np.ones(1)
    if quat.ndim == 2:  # one orientation shared by every plan: judged once
        turned = np.full(
            len(position),
            turned_enough([quat], rate_hz * one, period_s * one, demonstrated_rad * one)[0],
        )
    else:
        n = len(quat)
        turned = turned_enough(
            list(quat), np.full(n, rate_hz), np.full(n, period_s), np.full(n, demonstrated_rad)
        )
    return screwing_held(position, screws), turned


def screwing_held(position: FloatArray, screws: FloatArray) -> BoolArray:
    """The first screwing criterion: inside the workspace and within 15 mm of the screw
    throughout.

    Parameters
    ----------
    position : ndarray, shape (n, n_steps, 3)
        A pose held in place may be a broadcast view (judged on its one sample).
    screws : ndarray, shape (n, 3)

    Returns
    -------
    held : ndarray of bool, shape (n,)
    """
    return inside_workspace(position) & (screw_distance(position, screws) < GOAL_TOLERANCE_M)


def screw_distance(position: FloatArray, screws: FloatArray) -> FloatArray:
    """Largest distance of each plan's tool position from its screw, metres, shape (n,)."""
    held = held_samples(position)
    out: FloatArray = np.linalg.norm(held - screws[:, None, :], axis=2).max(axis=1)
    return out
