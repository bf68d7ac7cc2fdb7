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

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import make_interp_spline
from scipy.signal import lfilter

__all__ = [
    "GridResponse",
    "assemble",
    "demo_derivatives",
    "foh_step",
    "free_response",
    "grid_response",
    "refine",
    "simulate",
]

FloatArray = NDArray[np.float64]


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
    g0, g1 : ndarray, shape (2,)
        Input gains of the forcing at the start and at the end of the step.
    """
    a = _system_matrix(alpha_z, beta_z)
    phi = free_response(alpha_z, beta_z, np.array([0.0, h]))[1]
    b = np.array([0.0, 1.0])
    eye = np.eye(2)
    j0 = np.linalg.solve(a, (phi - eye) @ b)
    inner = np.linalg.solve(a, h * phi - np.linalg.solve(a, phi - eye))
    j1 = h * j0 - inner @ b
    g1 = j1 / h
    return phi, j0 - g1, g1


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
    uniform = n_steps > 1 and np.allclose(steps, steps[0], rtol=1e-9, atol=0.0)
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


def _forced_lfilter(
    phi: FloatArray, g0: FloatArray, g1: FloatArray, forcing: FloatArray, powers: FloatArray
) -> FloatArray:
    """Zero-state response of ``x[k+1] = phi x[k] + g0 u[k] + g1 u[k+1]``, (n_steps, 2, n_cols).

    In the z domain ``X = adj(zI - phi) (g0 + g1 z) / det(zI - phi) U``: each state component is
    a second-order IIR filter of the forcing. Such a filter starts from ``x[0] = g1 u[0]`` (the
    input before sample 0 being zero), so the free response of that state, ``powers[k] @ g1
    u[0]`` with ``powers[k] = phi^k``, is subtracted.
    """
    den = np.array([1.0, -np.trace(phi), np.linalg.det(phi)])
    # adj(zI - phi) = I z + [[-p11, p01], [p10, -p00]]
    adj_1 = np.array([[-phi[1, 1], phi[0, 1]], [phi[1, 0], -phi[0, 0]]])
    out = np.empty((forcing.shape[0], 2, forcing.shape[1]))
    for i in range(2):
        num = np.array([g1[i], g0[i] + adj_1[i] @ g1, adj_1[i] @ g0])
        out[:, i, :] = lfilter(num, den, forcing, axis=0)
    out -= (powers @ g1)[:, :, None] * forcing[0][None, None, :]
    return out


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
    x = np.clip((fine - fine[0]) / onset, 0.0, 1.0)
    envelope = x**3 * (10.0 - 15.0 * x + 6.0 * x**2)
    forcing = forcing * envelope[:, None]
    pull = alpha_z * beta_z * (1.0 - envelope)
    free = free_response(alpha_z, beta_z, fine)
    free[:, :, 0] += simulate(alpha_z, beta_z, fine, pull[:, None])[:, :, 0]
    full = GridResponse(fine, free, simulate(alpha_z, beta_z, fine, forcing), forcing, pull)
    return full.every(substeps, first=n_warm)


def assemble(
    resp: GridResponse,
    coef: FloatArray,
    alpha_z: float,
    beta_z: float,
    tau: float,
    derivatives: bool,
) -> FloatArray | tuple[FloatArray, FloatArray, FloatArray]:
    """Superpose the responses for many goals or anchors at once.

    Every output is linear in the goal ``g``, the initial error ``e0 = y0 - g`` and the map ``M``
    applied to the forcing profile: with the per-grid rows ``B(k) = [1, free_e(k), forced_e(k)]``
    and the per-goal coefficients ``C_j = [g_j; e0_j; M_j^T]``, positions are the batched
    product ``B @ C_j`` (and likewise for velocity and acceleration).

    Parameters
    ----------
    resp : GridResponse
        Responses on the output grid, ``n_cols == n_dims``.
    coef : ndarray, shape (n, 2 + n_dims, n_dims)
        ``C_j`` stacked.
    alpha_z, beta_z, tau : float
        Gains and the temporal scale of the output grid.
    derivatives : bool
        Also return velocity and acceleration.

    Returns
    -------
    position : ndarray, shape (n, n_steps, n_dims)
    velocity, acceleration : ndarray, same shape (with ``derivatives``)
    """
    zeros = np.zeros((len(resp.s), 1))
    b_e = np.concatenate([zeros, resp.free[:, 0, :1], resp.forced[:, 0, :]], axis=1)
    b_y = b_e.copy()
    b_y[:, 0] = 1.0
    position: FloatArray = np.matmul(b_y, coef)
    if not derivatives:
        return position
    b_v = np.concatenate([zeros, resp.free[:, 1, :1], resp.forced[:, 1, :]], axis=1)
    pull = zeros if resp.free_input is None else resp.free_input[:, None]
    b_u = np.concatenate([zeros, pull, resp.forcing], axis=1)
    b_a = (-alpha_z * beta_z * b_e - alpha_z * b_v + b_u) / tau**2
    return position, np.matmul(b_v / tau, coef), np.matmul(b_a, coef)
