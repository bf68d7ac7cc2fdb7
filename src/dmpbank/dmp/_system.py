"""The transformation system: a critically damped spring-damper driven by a forcing term.

In the time scaled by ``tau`` (``s = (t - t0) / tau``) every DMP of this package, discrete or
rhythmic, shares the linear system (Ijspeert et al. 2013, Eq. 1 of the paper)

.. math::

    \\frac{de}{ds} = v, \\qquad \\frac{dv}{ds} = -\\alpha_z \\beta_z e - \\alpha_z v + f(s),

with ``e = y - g`` (position relative to the goal or anchor), ``v = tau * dy/dt`` and ``f`` the
forcing term. It is linear with constant coefficients, so it is discretised *exactly* for a forcing
that is linear between two samples (first-order hold): with the augmented state
``(e, v, f, df/ds)`` the step is one matrix exponential. A zero-order hold would lag the forcing by
half a step (about 1 mm on a 0.4 m reach at 60 Hz); the first-order hold has no such lag.

Because the system is linear, a rollout for many goals is a superposition of a handful of
responses computed once per time grid: the free response to a unit initial error and the forced
response to each column of the forcing profile (see :class:`GridResponse`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import make_interp_spline
from scipy.signal import lfilter

__all__ = [
    "GridPlan",
    "GridResponse",
    "PeriodicResponse",
    "assemble",
    "cycle_state_at_zero",
    "demo_derivatives",
    "faded_periodic_response",
    "foh_step",
    "fold_transform",
    "free_response",
    "free_response_position",
    "grid_plan",
    "grid_response",
    "harmonics",
    "is_uniform",
    "real_part_of_sum",
    "refine",
    "simulate",
    "superposition_rows",
    "terms_needed",
    "terms_needed_each",
]

FloatArray = NDArray[np.float64]


def is_uniform(s: FloatArray, rtol: float = 1e-9) -> bool:
    """Whether the steps of ``s`` (n_steps,) are equal to ``rtol`` of the first one."""
    if len(s) < 2:
        return False
    steps = np.diff(s)
    return bool(steps.max() - steps.min() <= rtol * abs(steps[0]))


@lru_cache(maxsize=256)
def foh_step(alpha_z: float, beta_z: float, h: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Exact first-order-hold step of the transformation system.

    With ``A`` the system matrix, ``b = (0, 1)`` and ``Phi = expm(A h)`` (closed form, see
    :func:`free_response`), the forcing ``f(sigma) = f_k + (f_{k+1} - f_k) sigma / h`` gives
    ``J0 = int_0^h e^{A(h - sigma)} b dsigma = A^-1 (Phi - I) b`` and
    ``J1 = int_0^h e^{A(h - sigma)} b sigma dsigma = h J0 - A^-1 (h Phi - A^-1 (Phi - I)) b``,
    so ``g1 = J1 / h`` and ``g0 = J0 - g1``.

    Parameters
    ----------
    alpha_z, beta_z : float
        Gains of the spring-damper.
    h : float
        Step in scaled time, ``dt / tau``.

    Returns
    -------
    phi : ndarray, shape (2, 2)
        State transition: ``x[k+1] = phi @ x[k] + g0 * f[k] + g1 * f[k+1]`` with ``x = (e, v)``.
        Read-only (the steps are cached per ``(alpha_z, beta_z, h)``).
    g0, g1 : ndarray, shape (2,)
        Input gains of the forcing at the start and at the end of the step.
    """
    phi = free_response(alpha_z, beta_z, np.array([0.0, h]))[1]
    # A^-1 in closed form: A = [[0, 1], [-alpha_z beta_z, -alpha_z]], det A = alpha_z beta_z
    a_inv = np.array([[-1.0 / beta_z, -1.0 / (alpha_z * beta_z)], [1.0, 0.0]])
    step = a_inv @ (phi - np.eye(2))  # A^-1 (Phi - I)
    j0 = step[:, 1]  # times b = (0, 1)
    j1 = h * j0 - (a_inv @ (h * phi - step))[:, 1]
    g1 = j1 / h
    g0 = j0 - g1
    for arr in (phi, g0, g1):  # cached: shared by every grid with this step
        arr.flags.writeable = False
    return phi, g0, g1


def _system_matrix(alpha_z: float, beta_z: float) -> FloatArray:
    return np.array([[0.0, 1.0], [-alpha_z * beta_z, -alpha_z]])


def free_response(alpha_z: float, beta_z: float, s: FloatArray) -> FloatArray:
    """State transition matrices ``expm(A (s_k - s_0))``, shape (n_steps, 2, 2), in closed form.

    ``A = [[0, 1], [-alpha_z beta_z, -alpha_z]]`` has the eigenvalues
    ``(-alpha_z +- sqrt(alpha_z^2 - 4 alpha_z beta_z)) / 2``. For a double eigenvalue ``lam``
    (critical damping, ``beta_z = alpha_z / 4``) ``expm(A t) = e^(lam t) (I + (A - lam I) t)``;
    otherwise Sylvester's formula
    ``(e^(l1 t) (A - l2 I) - e^(l2 t) (A - l1 I)) / (l1 - l2)`` (complex when under-damped).
    """
    a = _system_matrix(alpha_z, beta_z)
    tt = (s - s[0])[:, None, None]
    disc = alpha_z**2 - 4.0 * alpha_z * beta_z
    eye = np.eye(2)
    if abs(disc) <= 1e-12 * alpha_z**2:
        lam = -alpha_z / 2.0
        out: FloatArray = np.exp(lam * tt) * (eye + (a - lam * eye) * tt)
        return out
    root = np.sqrt(complex(disc))
    l1, l2 = (-alpha_z + root) / 2.0, (-alpha_z - root) / 2.0
    m = (np.exp(l1 * tt) * (a - l2 * eye) - np.exp(l2 * tt) * (a - l1 * eye)) / (l1 - l2)
    return np.ascontiguousarray(m.real)


def free_response_position(alpha_z: float, beta_z: float, s: FloatArray) -> FloatArray:
    """The first row of :func:`free_response` (how the position responds to a unit initial
    position and velocity), shape (n_steps, 2): the same numbers, without the velocity row."""
    tt = (s - s[0])[:, None]
    disc = alpha_z**2 - 4.0 * alpha_z * beta_z
    if abs(disc) <= 1e-12 * alpha_z**2:
        lam = -alpha_z / 2.0
        a_row = np.array([0.0, 1.0])  # the first row of A
        out: FloatArray = np.exp(lam * tt) * (
            np.array([1.0, 0.0]) + (a_row - lam * np.array([1.0, 0.0])) * tt
        )
        return out
    return np.ascontiguousarray(free_response(alpha_z, beta_z, s)[:, 0, :])


def simulate(
    alpha_z: float,
    beta_z: float,
    s: FloatArray,
    forcing: FloatArray,
    x0: FloatArray | None = None,
) -> FloatArray:
    """Integrate the transformation system exactly on a scaled-time grid.

    On a uniform grid the first-order-hold recursion runs as an IIR filter
    (``scipy.signal.lfilter``, in C); on any other grid it steps in Python.

    Parameters
    ----------
    alpha_z, beta_z : float
        Gains.
    s : ndarray, shape (n_steps,)
        Strictly increasing scaled time.
    forcing : ndarray, shape (n_steps, n_cols)
        Forcing samples, held linearly between samples.
    x0 : ndarray, shape (2, n_cols), optional
        Initial ``(e, v)`` per column; zero by default.

    Returns
    -------
    x : ndarray, shape (n_steps, 2, n_cols)
        ``(e, v)`` at every sample.
    """
    n_steps, n_cols = forcing.shape
    steps = np.diff(s)
    uniform = is_uniform(s)
    powers = free_response(alpha_z, beta_z, s) if (uniform or x0 is not None) else None
    if uniform:
        assert powers is not None
        phi, g0, g1 = foh_step(alpha_z, beta_z, float(steps[0]))
        x = _forced_lfilter(phi, g0, g1, forcing, powers)
    else:
        x = np.empty((n_steps, 2, n_cols))
        x[0] = 0.0
        for k in range(n_steps - 1):
            phi, g0, g1 = foh_step(alpha_z, beta_z, float(steps[k]))
            x[k + 1] = phi @ x[k] + np.outer(g0, forcing[k]) + np.outer(g1, forcing[k + 1])
    if x0 is not None:
        assert powers is not None
        x += powers @ x0
    return x


def _hold_filters(
    phi: FloatArray, g0: FloatArray, g1: FloatArray
) -> tuple[list[FloatArray], FloatArray]:
    """Numerators (one per state component) and denominator of the hold's IIR filters."""
    (p00, p01), (p10, p11) = phi.tolist()
    den = np.array([1.0, -(p00 + p11), p00 * p11 - p01 * p10])  # det(zI - phi)
    # adj(zI - phi) = I z + [[-p11, p01], [p10, -p00]]
    adj_1 = ((-p11, p01), (p10, -p00))
    (a0, a1), (b0, b1) = g0.tolist(), g1.tolist()
    nums = [
        np.array([b, a + row[0] * b0 + row[1] * b1, row[0] * a0 + row[1] * a1])
        for a, b, row in ((a0, b0, adj_1[0]), (a1, b1, adj_1[1]))
    ]
    return nums, den


def _forced_lfilter(
    phi: FloatArray, g0: FloatArray, g1: FloatArray, forcing: FloatArray, powers: FloatArray
) -> FloatArray:
    """Zero-state response of ``x[k+1] = phi x[k] + g0 u[k] + g1 u[k+1]``, (n_steps, 2, n_cols).

    In the z domain ``X = adj(zI - phi) (g0 + g1 z) / det(zI - phi) U``: each state component is
    a second-order IIR filter of the forcing. Such a filter starts from ``x[0] = g1 u[0]`` (the
    input before sample 0 being zero), so the free response of that state, ``powers[k] @ g1
    u[0]`` with ``powers[k] = phi^k``, is subtracted.
    """
    nums, den = _hold_filters(phi, g0, g1)
    out = np.empty((forcing.shape[1], 2, forcing.shape[0]))  # time last: lfilter runs along
    by_column = np.ascontiguousarray(forcing.T)  # contiguous rows, several times faster
    for i in range(2):
        out[:, i, :] = lfilter(nums[i], den, by_column, axis=-1)
    result = out.transpose(2, 1, 0)
    result -= (powers @ g1)[:, :, None] * forcing[0][None, None, :]
    return result


@dataclass(frozen=True)
class GridResponse:
    """Responses of the transformation system on one scaled-time grid.

    Attributes
    ----------
    s : ndarray, shape (n_steps,)
        The scaled-time grid.
    free : ndarray, shape (n_steps, 2, 2)
        ``free[k, :, j]`` is the state ``(e, v)`` at sample ``k`` for the unit initial state
        ``j`` (``j = 0``: ``e = 1``; ``j = 1``: ``v = 1``) and no forcing.
    forced : ndarray, shape (n_steps, 2, n_cols)
        State at every sample from rest under each forcing column.
    forcing : ndarray, shape (n_steps, n_cols)
        The forcing columns themselves (needed for the acceleration).
    free_input : ndarray, shape (n_steps,) or None
        An input proportional to the initial error ``e0`` that ``free`` already includes (a
        fade-in, see :func:`grid_response`); None when there is none.
    """

    s: FloatArray
    free: FloatArray
    forced: FloatArray
    forcing: FloatArray
    free_input: FloatArray | None = None

    @classmethod
    def compute(
        cls, alpha_z: float, beta_z: float, s: FloatArray, forcing: FloatArray
    ) -> GridResponse:
        """Integrate the free and forced responses once (see :func:`simulate`)."""
        return cls(
            s=s,
            free=free_response(alpha_z, beta_z, s),
            forced=simulate(alpha_z, beta_z, s, forcing),
            forcing=forcing,
        )

    @cached_property
    def position_rows(self) -> FloatArray:
        """``B(k) = [1, free_e(k), forced_e(k, :)]``, shape (n_steps, 2 + n_cols) (see
        :func:`assemble`); computed once per response."""
        rows = np.empty((len(self.s), 2 + self.forced.shape[2]))
        rows[:, 0] = 1.0
        rows[:, 1] = self.free[:, 0, 0]
        rows[:, 2:] = self.forced[:, 0, :]
        rows.flags.writeable = False  # shared by every rollout on this grid
        return rows

    def every(self, step: int, first: int = 0) -> GridResponse:
        """The responses at samples ``first, first + step, ...`` (after a refined integration)."""
        sl = slice(first, None, step)
        extra = None if self.free_input is None else self.free_input[sl]
        return GridResponse(self.s[sl], self.free[sl], self.forced[sl], self.forcing[sl], extra)


def refine(s: FloatArray, factor: int) -> FloatArray:
    """Insert ``factor - 1`` equally spaced points into every interval of ``s``.

    Parameters
    ----------
    s : ndarray, shape (n_steps,)
    factor : int
        ``1`` returns ``s`` unchanged.

    Returns
    -------
    fine : ndarray, shape ((n_steps - 1) * factor + 1,)
        ``fine[::factor] == s``.
    """
    if factor == 1:
        return s
    frac = np.arange(factor) / factor
    fine = (s[:-1, None] + np.diff(s)[:, None] * frac[None, :]).ravel()
    return np.append(fine, s[-1])


def demo_derivatives(
    t: FloatArray, y: FloatArray, oversample: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Positions, velocities and accelerations of a demonstration on a refined grid.

    The derivatives come from the interpolating spline of degree 5 through the samples (degree
    ``n_steps - 1`` if fewer samples), evaluated on :func:`refine` ``(t, oversample)``. Compared
    with finite differences this keeps the forcing target accurate when a period or a movement
    holds few samples (a 0.45 s rhythm at 60 Hz has 27), and it gives the learner the forcing
    between the samples, which the rollout's first-order hold then follows.

    Parameters
    ----------
    t : ndarray, shape (n_steps,)
    y : ndarray, shape (n_steps, n_dims)
    oversample : int

    Returns
    -------
    t_fine : ndarray, shape (n_fine,)
    y, dy, ddy : ndarray, shape (n_fine, n_dims)
    """
    spline = make_interp_spline(t, y, k=min(5, len(t) - 1), axis=0)
    fine = refine(t, oversample)
    return fine, spline(fine), spline(fine, 1), spline(fine, 2)


def grid_response(
    alpha_z: float,
    beta_z: float,
    s: FloatArray,
    profile: Callable[[FloatArray], FloatArray],
    *,
    substeps: int = 1,
    warmup: float = 0.0,
    onset: float = 0.0,
) -> GridResponse:
    """Responses on an output grid, integrated on a finer one.

    Parameters
    ----------
    alpha_z, beta_z : float
        Gains.
    s : ndarray, shape (n_steps,)
        Output grid in scaled time.
    profile : callable
        Maps a scaled-time grid (n,) to the forcing profile (n, n_cols).
    substeps : int
        Integration steps per output step: the first-order hold then follows the forcing between
        output samples. It costs only here, once per grid, not per goal.
    warmup : float
        Scaled time integrated before ``s[0]`` from rest (rhythmic DMPs: the state at ``s[0]``
        is then on the limit cycle).
    onset : float
        Scaled time over which the motion fades in from a start at rest: the forcing is
        multiplied by ``m(s) = smootherstep((s - s[0]) / onset)`` and the attractor moves from
        the start to the goal as ``start + m(s) (goal - start)``. In the error coordinates of the
        final goal that moving attractor is the input ``alpha_z beta_z (1 - m) e0``, proportional
        to the initial error, so it is folded into ``free`` (and kept in ``free_input``).

    Returns
    -------
    GridResponse
        At the output samples only.
    """
    fine = refine(s, substeps)
    n_warm = 0
    if warmup > 0:
        h = float(np.median(np.diff(fine)))
        n_warm = int(np.ceil(warmup / h))
        fine = np.concatenate([fine[0] - h * np.arange(n_warm, 0, -1), fine])
    forcing = profile(fine)
    if onset <= 0:
        return GridResponse.compute(alpha_z, beta_z, fine, forcing).every(substeps, first=n_warm)
    envelope = _fade_in(fine, onset)
    forcing = forcing * envelope[:, None]
    free, pull = _faded_free(alpha_z, beta_z, fine, envelope)
    full = GridResponse(fine, free, simulate(alpha_z, beta_z, fine, forcing), forcing, pull)
    return full.every(substeps, first=n_warm)


def _fade_in(s: FloatArray, onset: float) -> FloatArray:
    """The fade-in envelope ``m(s) = smootherstep((s - s[0]) / onset)``, shape (n_steps,)."""
    x = np.clip((s - s[0]) / onset, 0.0, 1.0)
    out: FloatArray = x**3 * (10.0 - 15.0 * x + 6.0 * x**2)
    return out


def _faded_free(
    alpha_z: float, beta_z: float, s: FloatArray, envelope: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Free response with the moving attractor of a fade-in folded in, and that input."""
    pull = alpha_z * beta_z * (1.0 - envelope)
    free = free_response(alpha_z, beta_z, s)
    free[:, :, 0] += simulate(alpha_z, beta_z, s, pull[:, None])[:, :, 0]
    return free, pull


def faded_periodic_response(
    alpha_z: float,
    beta_z: float,
    s: FloatArray,
    series: NDArray[np.complex128],
    profile: Callable[[FloatArray], FloatArray],
    *,
    substeps: int,
    onset: float,
) -> GridResponse:
    """:func:`grid_response` with ``onset`` for a periodic forcing, exact once faded in.

    During the fade-in the faded forcing ``m f`` is integrated (first-order hold on the refined
    grid, as :func:`grid_response`: the motion is then small and every part of it counts, so it
    is integrated as a whole). From the end of the onset on the forcing is ``f`` itself, so the
    state is the closed-form limit cycle of :class:`PeriodicResponse` plus the free decay of
    the difference between the two at that instant: the hold's error stops growing at the onset
    and dies out with the spring.

    Parameters
    ----------
    alpha_z, beta_z : float
    s : ndarray, shape (n_steps,)
        Output grid, scaled time.
    series : ndarray of complex, shape (n_harmonics, n_cols)
        Fourier series of the forcing (as :class:`PeriodicResponse`).
    profile : callable
        The same forcing, ``(n,) -> (n, n_cols)``.
    substeps : int
    onset : float
        Scaled time of the fade-in, > 0.
    """
    fine = refine(s, substeps)
    envelope = _fade_in(fine, onset)
    free, pull = _faded_free(alpha_z, beta_z, fine, envelope)
    # The window: up to the first refined sample where the fade is complete (or the end).
    last = min(int(np.searchsorted(envelope, 1.0)), len(fine) - 1)
    window = fine[: last + 1]
    faded = envelope[: last + 1, None] * profile(window)
    state = simulate(alpha_z, beta_z, window, faded)  # (last + 1, 2, n_cols), from rest
    n_cols = series.shape[1]
    at = np.arange(len(s)) * substeps  # refined index of every output sample
    during = at <= last
    forced = np.empty((len(s), 2, n_cols))
    forcing = np.empty((len(s), n_cols))
    forced[during] = state[at[during]]
    forcing[during] = faded[at[during]]
    if not during.all():
        cycle = PeriodicResponse(alpha_z, beta_z, s, series, steady=True)
        gap = cycle.state_at(float(window[-1])) - state[-1]  # (2, n_cols), limit cycle - state
        later = np.flatnonzero(~during)
        decay = free_response(alpha_z, beta_z, np.concatenate([window[-1:], s[later]]))[1:]
        forced[later] = cycle.forced[later] - decay @ gap
        forcing[later] = cycle.forcing[later]
    return GridResponse(s, free[::substeps], forced, forcing, pull[::substeps])


class _Basis(Protocol):
    def features(self, s: FloatArray) -> FloatArray: ...


class GridPlan:
    """Everything of a response on one uniform grid that does not depend on the weights.

    The refined grid, the kernels' values on it, the free response at the output samples and
    the two IIR filters of the first-order hold (see :func:`simulate`): computed once and
    shared by every record with the same kernels, gains and normalised grid (for a discrete
    DMP: the same number of samples; :func:`grid_plan` keeps them). A record's response is
    then one matrix product (its forcing) and two filter passes (:meth:`response`), the same
    numbers as :func:`grid_response` with the same profile.

    Parameters
    ----------
    basis : object with ``features(s) -> (n, n_basis)``
    alpha_z, beta_z : float
    s : ndarray, shape (n_steps,)
        Uniform output grid, scaled time.
    substeps : int
    """

    def __init__(
        self, basis: _Basis, alpha_z: float, beta_z: float, s: FloatArray, substeps: int
    ) -> None:
        if not is_uniform(s):
            raise ValueError("GridPlan needs a uniform grid")
        self.s = s
        self.substeps = substeps
        self.fine = refine(s, substeps)
        self.features = basis.features(self.fine)
        # at the output samples only (the refined grid holds them exactly, every substeps-th)
        self.free = free_response(alpha_z, beta_z, s)
        phi, g0, g1 = foh_step(alpha_z, beta_z, float(self.fine[1] - self.fine[0]))
        self.num, self.den = _hold_filters(phi, g0, g1)
        self.start_gain = self.free @ g1  # (n_steps, 2)
        for arr in (self.s, self.fine, self.features, self.free, self.start_gain):
            arr.flags.writeable = False

    def response(self, weights: FloatArray) -> GridResponse:
        """The responses to the forcing ``features @ weights`` (n_basis, n_cols)."""
        forcing = self.features @ weights  # (n_fine, n_cols)
        by_column = np.ascontiguousarray(forcing.T)
        sl = slice(None, None, self.substeps)
        forced = np.empty((len(self.s), 2, forcing.shape[1]))
        for i in range(2):
            forced[:, i, :] = lfilter(self.num[i], self.den, by_column, axis=-1)[:, sl].T
        forced -= self.start_gain[:, :, None] * forcing[0][None, None, :]
        return GridResponse(self.s, self.free, forced, forcing[sl])


@lru_cache(maxsize=128)
def grid_plan(basis: _Basis, alpha_z: float, beta_z: float, grid: bytes, substeps: int) -> GridPlan:
    """The :class:`GridPlan` of a uniform grid given as ``s.tobytes()``, computed once.

    Cached (128 grids; clear with :func:`dmpbank.dmp.clear_caches`).
    """
    s = np.frombuffer(grid, dtype=np.float64).copy()
    return GridPlan(basis, alpha_z, beta_z, s, substeps)


#: Fourier sums stop where the terms left out add up to at most this fraction of the sum of
#: all the terms' magnitudes (a bound on the truncation error of every sample).
SERIES_TOL = 1e-14


def terms_needed(coef: NDArray[np.complex128]) -> int:
    """How many leading terms of a Fourier series keep its truncation error within
    :data:`SERIES_TOL` (relative to the sum of the magnitudes of all its terms).

    Parameters
    ----------
    coef : ndarray of complex, shape (n_harmonics, n_cols)
    """
    return int(terms_needed_each(coef[None])[0])


def terms_needed_each(coef: NDArray[np.complex128]) -> NDArray[np.intp]:
    """:func:`terms_needed` of many series at once, coef (n_series, n_harmonics, n_cols)."""
    mag = np.abs(coef).max(axis=2)
    # rising[:, i] = sum of the magnitudes of the last i + 1 harmonics (non-decreasing): the
    # terms from harmonic k on are within the tolerance for every k >= len - (their count)
    rising = np.cumsum(mag[:, ::-1], axis=1)
    within = rising <= SERIES_TOL * rising[:, -1:]
    out: NDArray[np.intp] = mag.shape[1] - within.sum(axis=1)
    return out


def cycle_state_at_zero(e_hat: NDArray[np.complex128]) -> FloatArray:
    """A limit cycle's ``(e, v)`` at phase 0 from the coefficients of ``e`` (..., n_harmonics,
    n_cols): every ``exp(i k 0)`` is 1, so the real parts' sums; shape (..., 2, n_cols)."""
    k = np.arange(e_hat.shape[-2])
    out: FloatArray = np.stack([e_hat.real.sum(axis=-2), -np.matmul(k, e_hat.imag)], axis=-2)
    return out


def harmonics(s: FloatArray, n_harmonics: int) -> NDArray[np.complex128]:
    """``exp(i k s_j)`` for ``k = 0 .. n_harmonics - 1``, shape (n_steps, n_harmonics).

    On a uniform grid, ``s_j = s_0 + j h``, the rows are built by doubling: rows ``m .. 2m - 1``
    are rows ``0 .. m - 1`` times ``exp(i k m h)`` (itself squared from the previous one), so
    each entry costs one complex multiplication; the phase error stays near ``n_steps`` times
    the rounding of one step (about 1e-13 for a few hundred samples).
    Otherwise each entry is its own exponential.
    """
    k = np.arange(n_harmonics)
    n = len(s)
    if n < 3 or not is_uniform(s, 1e-12):
        out: NDArray[np.complex128] = np.exp(1j * np.outer(s, k))
        return out
    h = (s[-1] - s[0]) / (n - 1)
    rows = np.empty((n, n_harmonics), dtype=complex)
    rows[0] = np.exp(1j * k * s[0])
    step = np.exp(1j * k * h)  # exp(i k filled h), squared as `filled` doubles
    filled = 1
    while filled < n:
        m = min(filled, n - filled)
        np.multiply(rows[:m], step, out=rows[filled : filled + m])
        filled += m
        step *= step
    return rows


def real_part_of_sum(table: NDArray[np.complex128], coef: NDArray[np.complex128]) -> FloatArray:
    """``Re(table @ coef)`` as one real matrix product, shape (n_rows, n_cols).

    ``Re(sum_k t_k c_k) = sum_k (Re t_k Re c_k - Im t_k Im c_k)``: the table's real and
    imaginary parts, interleaved in memory, multiply the interleaved ``(Re c, -Im c)``
    without a copy of the table.

    Parameters
    ----------
    table : ndarray of complex, shape (n_rows, n_terms), C-contiguous
    coef : ndarray of complex, shape (n_terms, n_cols)
    """
    n_terms, n_cols = coef.shape
    paired = np.empty((n_terms, 2, n_cols))
    paired[:, 0] = coef.real
    paired[:, 1] = -coef.imag
    out: FloatArray = table.view(np.float64) @ paired.reshape(2 * n_terms, n_cols)
    return out


@lru_cache(maxsize=64)
def _frequency_response(alpha_z: float, beta_z: float, n_terms: int) -> NDArray[np.complex128]:
    """``H(k) = 1 / (alpha_z beta_z - k^2 + i alpha_z k)``, shape (n_terms,), read-only."""
    k = np.arange(n_terms)
    gain = np.asarray(1.0 / (alpha_z * beta_z - k**2 + 1j * alpha_z * k), dtype=complex)
    gain.flags.writeable = False
    return gain


class PeriodicResponse:
    """Responses to a 2 pi periodic forcing given by its Fourier series, in closed form.

    With ``f(s) = Re(sum_k a_k exp(i k s))`` the limit cycle of the transformation system is
    ``e(s) = Re(sum_k a_k H(k) exp(i k s))``, ``v = de/ds``, with the frequency response
    ``H(k) = 1 / (alpha_z beta_z - k^2 + i alpha_z k)``: exact in continuous time, with no
    integration grid and no hold. From rest at ``s[0]`` the response is the limit cycle minus
    the free response of the limit cycle's state at ``s[0]``.

    It has the attributes of :class:`GridResponse` (``s``, ``free``, ``forced``, ``forcing``,
    ``free_input``, ``position_rows``), each evaluated on first use: positions need only the
    sum for ``e``, so a rollout without derivatives never sums ``v`` or ``f`` over the grid.
    Each sum keeps the leading terms whose neglected rest is within :data:`SERIES_TOL`
    (:func:`terms_needed`; ``e`` converges faster than ``f``, by ``1 / k^2``).

    Parameters
    ----------
    alpha_z, beta_z : float
    s : ndarray, shape (n_steps,)
        Output grid, scaled time (the phase angle in radians).
    series : ndarray of complex, shape (n_harmonics, n_cols)
        One-sided coefficients ``a_k`` (``a_0`` real).
    steady : bool
        True: the state is on the limit cycle at ``s[0]``; False: at rest there.
    """

    free_input = None

    def __init__(
        self,
        alpha_z: float,
        beta_z: float,
        s: FloatArray,
        series: NDArray[np.complex128],
        *,
        steady: bool,
        e_hat: NDArray[np.complex128] | None = None,
        e_terms: int | None = None,
    ) -> None:
        self.alpha_z, self.beta_z = float(alpha_z), float(beta_z)
        self.s = s
        self.steady = bool(steady)
        self.series = series
        if e_hat is None:  # else given as computed for many series at once (the same numbers)
            gain = _frequency_response(self.alpha_z, self.beta_z, len(series))
            e_hat = series * gain[:, None]
        self._e_hat = e_hat
        self._e_terms = e_terms

    @cached_property
    def _v_hat(self) -> NDArray[np.complex128]:
        out: NDArray[np.complex128] = self._e_hat * (1j * np.arange(len(self.series)))[:, None]
        return out

    def _sum(self, coef: NDArray[np.complex128], n: int | None = None) -> FloatArray:
        """``Re(sum_k coef[k] exp(i k s_j))`` at every sample, shape (n_steps, n_cols), from
        the first ``n`` terms (:func:`terms_needed` by default)."""
        if n is None:
            n = terms_needed(coef)
        return real_part_of_sum(harmonics(self.s, n), coef[:n])

    @cached_property
    def free(self) -> FloatArray:
        """``expm(A (s_k - s_0))``, shape (n_steps, 2, 2)."""
        return free_response(self.alpha_z, self.beta_z, self.s)

    def state_at(self, phase: float) -> FloatArray:
        """The limit cycle's ``(e, v)`` at one phase, shape (2, n_cols), from every term."""
        if phase == 0.0:
            return cycle_state_at_zero(self._e_hat)
        rot = np.exp(1j * np.arange(len(self.series)) * phase)
        return np.stack([(rot @ self._e_hat).real, (rot @ self._v_hat).real])

    @cached_property
    def _start_state(self) -> FloatArray:
        """The limit cycle's ``(e, v)`` at ``s[0]``, shape (2, n_cols)."""
        return self.state_at(float(self.s[0]))

    @cached_property
    def _free_e(self) -> FloatArray:
        """``free[:, 0, :]`` (the position row of the free response), shape (n_steps, 2)."""
        if "free" in self.__dict__:
            return np.asarray(self.free[:, 0, :])
        return free_response_position(self.alpha_z, self.beta_z, self.s)

    @cached_property
    def _forced_e(self) -> FloatArray:
        e = self._sum(self._e_hat, self._e_terms)
        if not self.steady:
            e = e - self._free_e @ self._start_state
        return e

    @cached_property
    def forced(self) -> FloatArray:
        """State ``(e, v)`` under the forcing, shape (n_steps, 2, n_cols)."""
        v = self._sum(self._v_hat)
        if not self.steady:
            v = v - self.free[:, 1, :] @ self._start_state
        return np.stack([self._forced_e, v], axis=1)

    @cached_property
    def forcing(self) -> FloatArray:
        """The forcing at the samples, shape (n_steps, n_cols)."""
        return self._sum(self.series)

    @cached_property
    def position_rows(self) -> FloatArray:
        """``[1, free_e, forced_e]`` as :attr:`GridResponse.position_rows`.

        On the limit cycle (``steady``) a rollout has no initial error for ``free_e`` to
        multiply, so that column is left at zero rather than computed.
        """
        e = self._forced_e
        rows = np.zeros((len(self.s), 2 + e.shape[1]))
        rows[:, 0] = 1.0
        if not self.steady:
            rows[:, 1] = self._free_e[:, 0]
        rows[:, 2:] = e
        rows.flags.writeable = False  # shared by every rollout on this grid
        return rows


Response = GridResponse | PeriodicResponse


def _superpose(rows: FloatArray, coef: FloatArray) -> FloatArray:
    """``rows @ coef[j]`` for every ``j`` as one matrix product, shape (n, n_steps, n_dims).

    The result is a view of a time-major array (n_steps, n, n_dims): one BLAS call instead of
    ``n`` small ones, and reductions along time (the workspace test) run over contiguous rows.
    """
    n, n_rows, n_dims = coef.shape
    flat = coef.transpose(1, 0, 2).reshape(n_rows, n * n_dims)
    out: FloatArray = (rows @ flat).reshape(len(rows), n, n_dims).transpose(1, 0, 2)
    return out


def fold_transform(coef: FloatArray, transform: tuple[FloatArray, FloatArray]) -> FloatArray:
    """Coefficients ``C_j`` of :func:`assemble` whose superposition is mapped by ``y -> R y + p``.

    ``C_j R^T`` (one matrix product for all ``j``) with ``p`` added to the goal row: the rows'
    first column is 1 for positions and 0 for velocities and accelerations, so only positions
    move by ``p``.

    Parameters
    ----------
    coef : ndarray, shape (n, 2 + n_dims, n_dims)
    transform : (ndarray (n_dims, n_dims), ndarray (n_dims,))

    Returns
    -------
    ndarray, shape (n, 2 + n_dims, n_dims)
        A new array.
    """
    rot, shift = transform
    out = (coef.reshape(-1, coef.shape[2]) @ rot.T).reshape(coef.shape)
    out[:, 0, :] += shift
    return out


def assemble(
    resp: Response,
    coef: FloatArray,
    alpha_z: float,
    beta_z: float,
    tau: float,
    derivatives: bool,
    transform: tuple[FloatArray, FloatArray] | None = None,
) -> FloatArray | tuple[FloatArray, FloatArray, FloatArray]:
    """Superpose the responses for many goals or anchors at once.

    Every output is linear in the goal ``g``, the initial error ``e0 = y0 - g`` and the map ``M``
    applied to the forcing profile: with the per-grid rows ``B(k) = [1, free_e(k), forced_e(k)]``
    and the per-goal coefficients ``C_j = [g_j; e0_j; M_j^T]``, positions are the products
    ``B @ C_j`` (and likewise for velocity and acceleration), computed as one matrix product.

    Parameters
    ----------
    resp : GridResponse or PeriodicResponse
        Responses on the output grid, ``n_cols == n_dims``.
    coef : ndarray, shape (n, 2 + n_dims, n_dims)
        ``C_j`` stacked.
    alpha_z, beta_z, tau : float
        Gains and the temporal scale of the output grid.
    derivatives : bool
        Also return velocity and acceleration.
    transform : (ndarray (n_dims, n_dims), ndarray (n_dims,)), optional
        An affine map ``y -> R y + p`` of the output (velocities and accelerations map by
        ``R``), folded into the coefficients: ``C_j R^T`` with ``p`` added to the goal row.

    Returns
    -------
    position : ndarray, shape (n, n_steps, n_dims)
        A view of a time-major array (see :func:`_superpose`).
    velocity, acceleration : ndarray, same shape (with ``derivatives``)
    """
    if transform is not None:
        coef = fold_transform(coef, transform)
    rows = superposition_rows(resp, alpha_z, beta_z, tau, derivatives)
    if not derivatives:
        return _superpose(rows[0], coef)
    position, velocity, acceleration = (_superpose(r, coef) for r in rows)
    return position, velocity, acceleration


def superposition_rows(
    resp: Response, alpha_z: float, beta_z: float, tau: float, derivatives: bool
) -> list[FloatArray]:
    """The rows ``B(k)`` that :func:`assemble` multiplies by the coefficients ``C_j``.

    Returns
    -------
    list of ndarray, each of shape (n_steps, 2 + n_cols)
        Position rows, and with ``derivatives`` the velocity and acceleration rows (per second
        of the grid whose temporal scale is ``tau``).
    """
    if not derivatives:
        return [resp.position_rows]
    n_steps = len(resp.s)
    zeros = np.zeros((n_steps, 1))
    b_e = np.concatenate([zeros, resp.free[:, 0, :1], resp.forced[:, 0, :]], axis=1)
    b_v = np.concatenate([zeros, resp.free[:, 1, :1], resp.forced[:, 1, :]], axis=1)
    pull = zeros if resp.free_input is None else resp.free_input[:, None]
    b_u = np.concatenate([zeros, pull, resp.forcing], axis=1)
    b_a = (-alpha_z * beta_z * b_e - alpha_z * b_v + b_u) / tau**2
    return [resp.position_rows, b_v / tau, b_a]
