"""Phase variables and basis functions.

Discrete movements use the exponential phase ``x(s) = exp(-alpha_x * s)`` of Ijspeert et al. (2013),
with ``s = (t - t0) / tau`` the normalised time in ``[0, 1]``, and Gaussian kernels (paper Eq. 3).
Rhythmic movements use the phase angle ``phi = s`` (``tau = period / 2 pi``) and von Mises kernels
(paper Eq. 5).

Where the kernels live is a choice the paper leaves open (see ``docs/method.md``):

* ``centres="time"`` spaces the centres equally in normalised time ``s``; ``centres="phase"``
  spaces them equally in ``x`` between ``x(1)`` and ``x(0) = 1`` (the paper's wording);
* ``width_domain="time"`` reads ``sigma`` as a standard deviation in normalised time ``s``;
  ``width_domain="phase"`` reads it as one in ``x``.

Normalised activations ``psi_i / sum_j psi_j`` are computed in log space (a soft-max), so they are
finite even where every kernel has underflowed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "GaussianBasis",
    "IllConditionedWarning",
    "VonMisesBasis",
    "check_conditioning",
]

FloatArray = NDArray[np.float64]
Domain = Literal["time", "phase"]

#: Above this condition number of the regression matrix a fit warns (computed from the
#: eigenvalues of its Gram matrix, which resolve condition numbers up to ~1e7 in double precision).
MAX_CONDITION = 1e7


class IllConditionedWarning(UserWarning):
    """Kernel settings that make the regression ill-conditioned or leave the motion uncovered."""


#: Shifted log-activations are clipped here before the exponential: a kernel this far below the
#: strongest one weighs less than 1e-304 of it (invisible in double precision), and ``np.exp``
#: of numbers that underflow takes a slow path (7x slower on 50 kernels).
_LOG_FLOOR = -700.0


def _softmax_rows(log_psi: FloatArray) -> FloatArray:
    shifted = log_psi - log_psi.max(axis=1, keepdims=True)
    e = np.exp(np.maximum(shifted, _LOG_FLOOR, out=shifted))
    out: FloatArray = e / e.sum(axis=1, keepdims=True)
    return out


def _softmax_rows_inplace(log_psi: FloatArray) -> None:
    """:func:`_softmax_rows` in place (the same numbers)."""
    np.subtract(log_psi, log_psi.max(axis=1, keepdims=True), out=log_psi)
    np.maximum(log_psi, _LOG_FLOOR, out=log_psi)
    np.exp(log_psi, out=log_psi)
    np.divide(log_psi, log_psi.sum(axis=1, keepdims=True), out=log_psi)


@lru_cache(maxsize=64)
def _centres_time(basis: GaussianBasis) -> FloatArray:
    """:meth:`GaussianBasis.centres_time`, computed once per kernel set (read-only)."""
    out = basis.centres_time()
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class GaussianBasis:
    """Gaussian kernels over the exponential phase of a discrete DMP.

    Parameters
    ----------
    n_basis : int
        Number of kernels.
    sigma : float
        Kernel standard deviation in ``width_domain``.
    alpha_x : float
        Phase decay, ``tau * dx/dt = -alpha_x * x``.
    centres : {"time", "phase"}
        Domain in which the centres are equally spaced.
    width_domain : {"time", "phase"}
        Domain in which ``sigma`` is measured.
    """

    n_basis: int
    sigma: float
    alpha_x: float
    centres: Domain = "time"
    width_domain: Domain = "time"

    def phase(self, s: FloatArray) -> FloatArray:
        """Phase ``x = exp(-alpha_x * s)``, shape (n_steps,)."""
        out: FloatArray = np.exp(-self.alpha_x * np.asarray(s, dtype=float))
        return out

    def centres_time(self) -> FloatArray:
        """Centres in normalised time, shape (n_basis,)."""
        if self.centres == "time":
            return np.linspace(0.0, 1.0, self.n_basis)
        x_end = np.exp(-self.alpha_x)
        cx = np.linspace(1.0, x_end, self.n_basis)
        out: FloatArray = -np.log(cx) / self.alpha_x
        return out

    def log_activations(self, s: FloatArray) -> FloatArray:
        """Log of the unnormalised activations ``psi_i(s)``, shape (n_steps, n_basis)."""
        s = np.asarray(s, dtype=float)
        c = _centres_time(self)
        if self.width_domain == "time":
            d = s[:, None] - c[None, :]
        else:
            d = self.phase(s)[:, None] - self.phase(c)[None, :]
        out: FloatArray = -0.5 * (d / self.sigma) ** 2
        return out

    def activations(self, s: FloatArray) -> FloatArray:
        """Unnormalised activations ``psi_i(s)``, shape (n_steps, n_basis)."""
        out: FloatArray = np.exp(self.log_activations(s))
        return out

    def features(self, s: FloatArray) -> FloatArray:
        """Regression features ``psi_i / sum(psi) * x``, shape (n_steps, n_basis).

        The same numbers as ``softmax(log_activations(s)) * phase(s)``, computed in one
        buffer (no temporaries the size of the table).
        """
        s = np.asarray(s, dtype=float)
        c = _centres_time(self)
        if self.width_domain == "time":
            out = np.subtract.outer(s, c)
        else:
            out = np.subtract.outer(self.phase(s), self.phase(c))
        np.divide(out, self.sigma, out=out)
        np.square(out, out=out)
        np.multiply(out, -0.5, out=out)  # the log-activations
        _softmax_rows_inplace(out)
        np.multiply(out, self.phase(s)[:, None], out=out)
        result: FloatArray = out
        return result


@dataclass(frozen=True)
class VonMisesBasis:
    """Von Mises kernels over the phase angle of a rhythmic DMP (paper Eq. 5).

    ``psi_i(phi) = exp(h * (cos(phi - c_i) - 1))`` with centres ``c_i = 2 pi i / n_basis`` and
    ``h = 1 / (2 * sigma_rad**2)``. ``width_domain="period"`` (the default) reads ``sigma`` as a
    fraction of the period, ``sigma_rad = 2 pi sigma``; ``width_domain="radians"`` reads it in
    radians, as Eq. 5 does literally (with sigma = 0.0128 that gives h ~ 3052 and, with 50 kernels,
    a staircase forcing).
    """

    n_basis: int
    sigma: float
    width_domain: Literal["period", "radians"] = "period"

    @property
    def h(self) -> float:
        """Concentration ``h`` of the kernels."""
        sigma_rad = self.sigma * (2.0 * np.pi if self.width_domain == "period" else 1.0)
        return 1.0 / (2.0 * sigma_rad**2)

    def centres_rad(self) -> FloatArray:
        """Centres in radians, shape (n_basis,)."""
        return 2.0 * np.pi * np.arange(self.n_basis) / self.n_basis

    def log_activations(self, phi: FloatArray) -> FloatArray:
        """Log of the unnormalised activations, shape (n_steps, n_basis)."""
        phi = np.asarray(phi, dtype=float)
        c = self.centres_rad()
        # cos(phi - c) = cos(phi) cos(c) + sin(phi) sin(c): two trigonometric calls per sample
        trig = np.stack([np.cos(phi), np.sin(phi)], axis=1)
        out: FloatArray = self.h * (trig @ np.stack([np.cos(c), np.sin(c)]) - 1.0)
        return out

    def activations(self, phi: FloatArray) -> FloatArray:
        """Unnormalised activations, shape (n_steps, n_basis)."""
        out: FloatArray = np.exp(self.log_activations(phi))
        return out

    def features(self, phi: FloatArray) -> FloatArray:
        """Regression features ``psi_i / sum(psi)``, shape (n_steps, n_basis)."""
        return _softmax_rows(self.log_activations(phi))

    def fourier(self) -> NDArray[np.complex128] | None:
        """One-sided Fourier series of the features, shape (n_harmonics, n_basis), or None.

        ``features(phi) = Re(sum_k F[k] exp(i k phi))`` for every phase angle ``phi`` (``F[0]``
        real, ``F[k]`` twice the two-sided coefficient for ``k >= 1``), to 1e-14 of the
        largest coefficient: the features are smooth and 2 pi periodic, so their coefficients
        decay faster than exponentially. The series is sampled by an FFT whose size doubles
        until its upper half has decayed below that tolerance, then truncated after the last
        harmonic above it. None when more than :data:`MAX_HARMONICS` harmonics would be needed
        (kernels far narrower than their spacing, such as ``width_domain="radians"`` with the
        paper's sigma). Computed once per kernel set (cached).
        """
        return _fourier_features(self)


#: Largest Fourier series :meth:`VonMisesBasis.fourier` returns.
MAX_HARMONICS = 2048
#: Relative size below which a Fourier coefficient of the features counts as zero.
FOURIER_TOL = 1e-14


@lru_cache(maxsize=64)
def _fourier_features(basis: VonMisesBasis) -> NDArray[np.complex128] | None:
    size = 64
    while size <= 4 * MAX_HARMONICS:  # the upper quarter must have decayed
        phi = 2.0 * np.pi * np.arange(size) / size
        coef = np.fft.rfft(basis.features(phi), axis=0) / size  # two-sided c_k, k = 0..size/2
        mag = np.abs(coef).max(axis=1)
        tol = FOURIER_TOL * mag.max()
        if mag[size // 4 :].max() <= tol:
            n_harmonics = int(np.flatnonzero(mag > tol)[-1]) + 1
            out = 2.0 * coef[:n_harmonics]
            out[0] = coef[0].real
            out.flags.writeable = False
            return out
        size *= 2
    return None


def check_conditioning(
    features: FloatArray, activations: FloatArray, *, what: str = "DMP", warn: bool = True
) -> float:
    """Return the condition number of the regression and warn on bad kernel settings.

    Parameters
    ----------
    features : ndarray, shape (n_steps, n_basis)
        Regression matrix.
    activations : ndarray, shape (n_steps, n_basis)
        Unnormalised kernel activations on the same samples.
    what : str
        Name used in the warning.
    warn : bool
        Emit :class:`IllConditionedWarning` when something is wrong.

    Returns
    -------
    cond : float
        2-norm condition number of ``features``, ``sqrt(max / min)`` eigenvalue of its Gram
        matrix (``inf`` once the smallest is below 1e-14 of the largest).
    """
    eig = np.linalg.eigvalsh(features.T @ features)
    cond = float(np.sqrt(eig[-1] / eig[0])) if eig[0] > 1e-14 * eig[-1] else float("inf")
    problems = []
    if not cond < MAX_CONDITION:
        problems.append(f"condition number {cond:.2g} > {MAX_CONDITION:.0g}")
    uncovered = activations.max(axis=1) < 1e-3
    if uncovered.any():
        problems.append(
            f"{int(uncovered.sum())} of {len(uncovered)} samples lie where every kernel is "
            "below 1e-3 (gaps between kernels)"
        )
    unused = activations.max(axis=0) < 1e-3
    if unused.any():
        problems.append(f"{int(unused.sum())} kernels have no sample near their centre")
    if problems and warn:
        warnings.warn(
            f"{what}: ill-conditioned kernel settings: {'; '.join(problems)}; "
            "adjust n_basis, sigma, centres or width_domain",
            IllConditionedWarning,
            stacklevel=3,
        )
    return cond
