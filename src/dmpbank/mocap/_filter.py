"""Zero-lag Butterworth low-pass filtering and Winter's residual analysis."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.signal import butter, sosfiltfilt

from dmpbank.errors import InputError

__all__ = ["ResidualAnalysis", "design_cutoff_hz", "lowpass", "lowpass_sos", "residual_analysis"]


def design_cutoff_hz(cutoff_hz: float, rate_hz: float, order: int = 4) -> float:
    """Cutoff of each pass so that the forward-backward filter is -3 dB at ``cutoff_hz``.

    A Butterworth of order ``N`` run twice has amplitude ``(1 + r**(2N))**-1`` with
    ``r = tan(pi f / rate) / tan(pi f_d / rate)`` (the bilinear transform's warped frequency).
    Setting it to ``1/sqrt(2)`` at ``f = cutoff_hz`` gives Winter's correction
    ``C = (2**(1/2) - 1)**(1/(2N))`` applied to the pre-warped frequency:
    ``f_d = rate/pi * arctan(tan(pi cutoff / rate) / C)`` (Winter, *Biomechanics and Motor Control
    of Human Movement*, 4th ed., 2009, sec. 3.4.4.3).

    Parameters
    ----------
    cutoff_hz : float
        Wanted -3 dB frequency of the combined (zero-lag) filter.
    rate_hz : float
        Sampling rate.
    order : int
        Order of the combined filter (even); each pass has ``order // 2``.

    Returns
    -------
    float
        The design cutoff of each pass, Hz.
    """
    _check_filter_args(cutoff_hz, rate_hz, order)
    n_pass = order // 2
    correction = (2.0**0.5 - 1.0) ** (1.0 / (2 * n_pass))
    warped = np.tan(np.pi * cutoff_hz / rate_hz) / correction
    return float(rate_hz / np.pi * np.arctan(warped))


def _check_filter_args(cutoff_hz: float, rate_hz: float, order: int) -> None:
    if not (np.isfinite(rate_hz) and rate_hz > 0):
        raise InputError(f"rate_hz must be positive, got {rate_hz!r}")
    if not (np.isfinite(cutoff_hz) and 0 < cutoff_hz < rate_hz / 2):
        raise InputError(
            f"cutoff_hz must lie in (0, {rate_hz / 2:g}) Hz (the Nyquist frequency), "
            f"got {cutoff_hz!r}"
        )
    if order < 2 or order % 2:
        raise InputError(f"order must be even and >= 2 (forward + backward), got {order!r}")


@lru_cache(maxsize=512)
def _cached_sos(cutoff_hz: float, rate_hz: float, order: int) -> tuple[tuple[float, ...], ...]:
    """A memo of the (pure, deterministic) design, immutable: scipy's ``butter`` costs ~0.5 ms a
    call, more than filtering a trial, and a residual analysis designs 30 filters per trial."""
    f_design = design_cutoff_hz(cutoff_hz, rate_hz, order)
    sos = np.asarray(butter(order // 2, f_design, btype="low", output="sos", fs=rate_hz))
    return tuple(tuple(float(v) for v in row) for row in sos)


def lowpass_sos(cutoff_hz: float, rate_hz: float, order: int = 4) -> np.ndarray:
    """Second-order sections of one pass of :func:`lowpass`, shape (n_sections, 6)."""
    _check_filter_args(cutoff_hz, rate_hz, order)
    return np.array(_cached_sos(float(cutoff_hz), float(rate_hz), int(order)))


def lowpass(
    x: np.ndarray, rate_hz: float, cutoff_hz: float = 3.0, order: int = 4, axis: int = 0
) -> np.ndarray:
    """Zero-lag low-pass Butterworth filter, in the biomechanics sense of "order".

    A Butterworth of order ``order // 2`` (second-order sections) run forward and backward
    (:func:`scipy.signal.sosfiltfilt`, odd extension at the ends), its cutoff corrected for the
    double pass (:func:`design_cutoff_hz`), so the combined filter has order ``order``, zero phase
    and -3 dB at exactly ``cutoff_hz``.

    Parameters
    ----------
    x : numpy.ndarray, shape (n_steps, ...)
        Signal, sampled along ``axis``; must be finite.
    rate_hz : float
    cutoff_hz : float
        -3 dB frequency of the combined filter (the paper: 3 Hz).
    order : int
        Combined order (the paper: 4).
    axis : int
        Time axis.

    Returns
    -------
    numpy.ndarray
        Same shape as ``x``.

    Raises
    ------
    InputError
        On non-finite samples, a cutoff outside (0, Nyquist) or a signal too short to pad.
    """
    x = np.asarray(x, dtype=np.float64)
    _check_filter_args(cutoff_hz, rate_hz, order)
    sos = np.array(_cached_sos(float(cutoff_hz), float(rate_hz), int(order)))
    n_steps = x.shape[axis] if x.ndim else 0
    # scipy's default pad length for sosfiltfilt: 3 * (2 * n_sections + 1 - zeros at z = 0).
    zeros = min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    padlen = 3 * (2 * len(sos) + 1 - zeros)
    if n_steps <= padlen:
        raise InputError(
            f"signal of {n_steps} samples is too short to filter: the zero-lag filter needs more "
            f"than {padlen}"
        )
    if not np.all(np.isfinite(x)):
        raise InputError("cannot filter a signal with NaN or infinite samples (fill gaps first)")
    return np.asarray(sosfiltfilt(sos, x, axis=axis, padlen=padlen))


@dataclass(frozen=True)
class ResidualAnalysis:
    """Winter's residual analysis of one signal.

    Attributes
    ----------
    cutoffs_hz : numpy.ndarray, shape (n_cutoffs,)
    residual_rms : numpy.ndarray, shape (n_cutoffs,)
        RMS of ``signal - lowpass(signal, cutoff)`` over samples and dimensions, signal units.
    fit_from_hz : float
        The line is fitted to the residuals at cutoffs >= this (the noise-dominated tail).
    slope, intercept : float
        The tail line ``residual = intercept + slope * cutoff``; the intercept estimates the
        noise RMS.
    chosen_cutoff_hz : float
        The lowest cutoff at which the residual curve falls to the intercept (linear
        interpolation between cutoffs); NaN if it never does.
    """

    cutoffs_hz: np.ndarray
    residual_rms: np.ndarray
    fit_from_hz: float
    slope: float
    intercept: float
    chosen_cutoff_hz: float

    def residual_at(self, cutoff_hz: float) -> float:
        """Residual RMS at one cutoff (linear interpolation between the analysed cutoffs)."""
        return float(np.interp(cutoff_hz, self.cutoffs_hz, self.residual_rms))


def residual_analysis(
    signal: np.ndarray,
    rate_hz: float,
    cutoffs_hz: Sequence[float] | np.ndarray | None = None,
    *,
    fit_from_hz: float | None = None,
    order: int = 4,
) -> ResidualAnalysis:
    """Winter's residual analysis: residual RMS per cutoff and the cutoff it would choose.

    For each cutoff the signal is filtered with :func:`lowpass`; the residual is the RMS of the
    difference. At high cutoffs the residual is dominated by noise and falls on a line whose
    intercept at 0 Hz estimates the noise RMS; the chosen cutoff is where the residual curve
    meets that level, which balances signal distortion against noise passed (Winter 2009,
    sec. 3.4.4.3).

    Parameters
    ----------
    signal : numpy.ndarray, shape (n_steps,) or (n_steps, n_dims)
    rate_hz : float
    cutoffs_hz : array_like, shape (n_cutoffs,), optional
        Increasing. Default: 0.5 Hz steps from 0.5 Hz to a quarter of the rate.
    fit_from_hz : float, optional
        Lowest cutoff of the fitted tail. Default: half the highest cutoff.
    order : int
        Combined filter order.

    Returns
    -------
    ResidualAnalysis
    """
    x = np.asarray(signal, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise InputError(f"signal must be (n_steps,) or (n_steps, n_dims), got shape {x.shape}")
    if cutoffs_hz is None:
        cutoffs = np.arange(0.5, rate_hz / 4 + 1e-9, 0.5)
    else:
        cutoffs = np.asarray(cutoffs_hz, dtype=np.float64).ravel()
    if cutoffs.size < 3 or np.any(np.diff(cutoffs) <= 0):
        raise InputError("cutoffs_hz must hold at least 3 increasing frequencies")
    fit_from = float(cutoffs[-1] / 2) if fit_from_hz is None else float(fit_from_hz)
    tail = cutoffs >= fit_from
    if tail.sum() < 2:
        raise InputError(f"fewer than 2 cutoffs >= fit_from_hz={fit_from:g} Hz to fit the tail")
    residual = np.empty(cutoffs.size)
    for k, fc in enumerate(cutoffs):
        filtered = lowpass(x, rate_hz, float(fc), order=order, axis=0)
        residual[k] = np.sqrt(np.mean((x - filtered) ** 2))
    slope, intercept = np.polyfit(cutoffs[tail], residual[tail], 1)
    chosen = float("nan")
    below = np.flatnonzero(residual <= intercept)
    if below.size:
        k = int(below[0])
        if k == 0:
            chosen = float(cutoffs[0])
        else:
            r0, r1 = residual[k - 1], residual[k]
            frac = (r0 - intercept) / (r0 - r1) if r0 != r1 else 1.0
            chosen = float(cutoffs[k - 1] + frac * (cutoffs[k] - cutoffs[k - 1]))
    return ResidualAnalysis(
        cutoffs_hz=cutoffs,
        residual_rms=residual,
        fit_from_hz=fit_from,
        slope=float(slope),
        intercept=float(intercept),
        chosen_cutoff_hz=chosen,
    )
