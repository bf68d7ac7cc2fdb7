"""Cycle measurements shared by the dataset build and the evaluation (one definition each).

* :func:`strike_mask`: the lowest point of each strike of a hammering motion;
* :func:`cycle_ptp`: the peak-to-peak value of a signal in each complete cycle (and
  :func:`cycle_ptp_flat`, the same for many signals of different lengths in one pass).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import maximum_filter1d

__all__ = ["STRIKE_PROMINENCE", "cycle_ptp", "cycle_ptp_flat", "cycle_samples", "strike_mask"]

FloatArray = NDArray[np.float64]

#: Depth of a strike relative to the motion's height range.
STRIKE_PROMINENCE = 0.3


def strike_mask(position: FloatArray, rate_hz: float, period_s: float) -> NDArray[np.bool_]:
    """Which samples are the lowest points of strikes, for many hammering motions at once.

    A strike's lowest point is a local minimum of the height ``z`` that lies at least
    :data:`STRIKE_PROMINENCE` of the motion's height range below the highest point within half
    a period on either side (a prominence measured over one period).

    Parameters
    ----------
    position : ndarray, shape (n, n_steps, 3)
    rate_hz, period_s : float

    Returns
    -------
    mask : ndarray of bool, shape (n, n_steps)
    """
    z = position[..., 2]
    n, n_steps = z.shape
    half = max(1, round(0.5 * period_s * rate_hz))
    span = np.ptp(z, axis=1, keepdims=True)
    lows = np.zeros((n, n_steps), dtype=bool)
    lows[:, 1:-1] = (z[:, 1:-1] < z[:, :-2]) & (z[:, 1:-1] <= z[:, 2:])
    around = maximum_filter1d(z, size=2 * half + 1, axis=1, mode="nearest")
    return lows & (around - z >= STRIKE_PROMINENCE * span) & (span > 0)


def cycle_ptp(signal: FloatArray, rate_hz: float, period_s: float) -> list[FloatArray]:
    """Peak-to-peak value of each complete cycle (one period of samples from the start).

    Parameters
    ----------
    signal : ndarray, shape (n, n_steps)
    rate_hz, period_s : float

    Returns
    -------
    list of ndarray, each of shape (n_cycles,) (empty when less than one cycle)
    """
    rows = np.atleast_2d(signal)
    n, n_steps = rows.shape
    if n == 0:
        return []
    per = cycle_samples(rate_hz, period_s)
    ptp, owner = cycle_ptp_flat(rows.ravel(), np.full(n, n_steps), np.full(n, per))
    return np.split(ptp, np.searchsorted(owner, np.arange(1, n)))


def cycle_samples(rate_hz: float, period_s: float) -> int:
    """Samples per cycle of :func:`cycle_ptp`: the period rounded, at least 2."""
    return max(2, round(period_s * rate_hz))


def cycle_ptp_flat(
    signal: FloatArray, lengths: NDArray[np.intp], per: NDArray[np.intp]
) -> tuple[FloatArray, NDArray[np.intp]]:
    """:func:`cycle_ptp` of many signals of different lengths and periods, in one pass.

    Parameters
    ----------
    signal : ndarray, shape (sum(lengths),)
        The signals one after the other.
    lengths : ndarray of int, shape (n_signals,)
    per : ndarray of int, shape (n_signals,)
        Samples per cycle of each signal (:func:`cycle_samples`).

    Returns
    -------
    ptp : ndarray, shape (n_cycles_total,)
        Peak-to-peak value of every complete cycle, signal by signal, in time order.
    owner : ndarray of int, shape (n_cycles_total,)
        The signal each cycle belongs to (non-decreasing).
    """
    lengths = np.asarray(lengths, dtype=np.intp)
    per = np.asarray(per, dtype=np.intp)
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    n_cycles = lengths // per
    owner = np.repeat(np.arange(len(lengths)), n_cycles)
    if owner.size == 0:
        return np.empty(0), owner
    first = np.concatenate([[0], np.cumsum(n_cycles)[:-1]])
    within = np.arange(owner.size) - first[owner]  # cycle number inside its signal
    starts = offsets[owner] + within * per[owner]
    # Each cycle ends where the next one starts, except the last complete cycle of a signal:
    # the samples after it (the incomplete remainder) get a segment of their own, discarded.
    ends = starts + per[owner]
    bounds = np.union1d(starts, ends[ends < signal.size])
    seg = np.searchsorted(bounds, starts)  # the segment that is each cycle
    hi = np.maximum.reduceat(signal, bounds)[seg]
    lo = np.minimum.reduceat(signal, bounds)[seg]
    return hi - lo, owner
