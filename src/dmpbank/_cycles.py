"""Cycle measurements shared by the dataset build and the evaluation (one definition each).

* :func:`strike_mask`: the lowest point of each strike of a hammering motion;
* :func:`cycle_ptp`: the peak-to-peak value of a signal in each complete cycle.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import maximum_filter1d

__all__ = ["STRIKE_PROMINENCE", "cycle_ptp", "strike_mask"]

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
    per = max(2, round(period_s * rate_hz))
    out = []
    for s in np.atleast_2d(signal):
        n_cycles = len(s) // per
        out.append(np.ptp(s[: n_cycles * per].reshape(n_cycles, per), axis=1))
    return out
