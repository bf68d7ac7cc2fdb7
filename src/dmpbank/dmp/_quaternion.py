"""Unit-quaternion DMPs (discrete and rhythmic) for orientations.

The transformation system acts on the orientation ``q`` (unit quaternion, w-x-y-z) and the scaled
angular velocity ``eta = tau * omega`` (Ude et al. 2014, with the rotation vector as logarithm)::

    tau * d(eta)/dt = alpha_z * (beta_z * log(g * conj(q)) - eta) + f
    tau * dq/dt     = 1/2 * [0, eta] * q

``log`` is the rotation vector of :func:`dmpbank.rotations.qlog`, so the error never wraps at
+-pi and there is no gimbal lock, unlike the per-axis Euler angles the paper uses (those are
available as plain :class:`~dmpbank.dmp.DiscreteDMP` / :class:`~dmpbank.dmp.RhythmicDMP` on
unwrapped roll-pitch-yaw). The system is not linear, so it is integrated step by step with a
fourth-order Runge-Kutta scheme (forcing held linearly between samples, renormalised every step),
vectorised over goals or anchors.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import make_interp_spline

from dmpbank.dmp._base import RHYTHMIC_META, Primitive
from dmpbank.dmp._base import check_count as _check_count
from dmpbank.dmp._basis import GaussianBasis, VonMisesBasis, check_conditioning
from dmpbank.dmp._learn import fit_weights
from dmpbank.dmp._scaling import classic_factors, robust_maps
from dmpbank.dmp._system import refine
from dmpbank.dmp._validate import as_time, check_fitted, check_positive
from dmpbank.errors import InputError
from dmpbank.rotations import continuous, qconj, qlog, qmean, qmul, qmul_matrix

__all__ = ["QuaternionDMP", "RhythmicQuaternionDMP", "limit_cycles"]

FloatArray = NDArray[np.float64]
QuatDerivatives = tuple[FloatArray, FloatArray, FloatArray]


def _as_quats(q: Any, name: str, n_steps: int | None = None) -> FloatArray:
    """Quaternions as (n_demos, n_steps, 4) (or (n, 4) when n_steps is None), unit, finite."""
    arr = np.asarray(q, dtype=float)
    if arr.shape[-1:] != (4,):
        raise InputError(f"{name} must have a last axis of 4 (w, x, y, z), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinite values")
    norm = np.linalg.norm(arr, axis=-1, keepdims=True)
    if np.any(norm < 1e-9):
        raise InputError(f"{name} contains a zero quaternion")
    arr = arr / norm
    if n_steps is None:
        if arr.ndim not in (1, 2):
            raise InputError(f"{name} must have shape (4,) or (n, 4), got {arr.shape}")
        return arr
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1] != n_steps:
        raise InputError(
            f"{name} must be (n_steps, 4) or (n_demos, n_steps, 4) with n_steps={n_steps}, "
            f"got {np.shape(q)}"
        )
    return np.stack([continuous(d) for d in arr])


def _angular_targets(
    t: FloatArray, q: FloatArray, oversample: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Orientation, angular velocity and acceleration (world frame) on a refined grid.

    ``omega = 2 vec(dq/dt * conj(q))`` and its derivative, from a quintic spline through the
    (sign-continuous) quaternion components.
    """
    spline = make_interp_spline(t, q, k=min(5, len(t) - 1), axis=0)
    fine = refine(t, oversample)
    qf, dq, ddq = spline(fine), spline(fine, 1), spline(fine, 2)
    norm = np.linalg.norm(qf, axis=1, keepdims=True)
    qf = qf / norm
    omega = 2.0 * qmul(dq, qconj(qf))[:, 1:] / norm
    domega = 2.0 * (qmul(ddq, qconj(qf)) + qmul(dq, qconj(dq)))[:, 1:] / norm
    return fine, qf, omega, domega


def _integrate(
    q0: FloatArray,
    eta0: FloatArray,
    goal: FloatArray,
    forcing: FloatArray,
    s: FloatArray,
    alpha_z: float,
    beta_z: float,
) -> tuple[FloatArray, FloatArray]:
    """RK4 integration of the quaternion transformation system in scaled time.

    Parameters
    ----------
    q0 : ndarray, shape (n, 4)
    eta0 : ndarray, shape (n, 3)
    goal : ndarray, shape (n, 4)
        Goal or anchor per trajectory.
    forcing : ndarray, shape (n_steps, n, 3)
        Forcing at the samples, held linearly in between.
    s : ndarray, shape (n_steps,) or (n_steps, n)
        Scaled time, shared or per trajectory.

    Returns
    -------
    q : ndarray, shape (n_steps, n, 4)
    eta : ndarray, shape (n_steps, n, 3)
    """
    n_steps = len(s)
    steps = np.diff(s, axis=0)
    if steps.ndim == 2:
        steps = steps[:, :, None]
    n = len(q0)
    out = np.empty((n_steps, n, 7))  # the state (q, eta) per sample
    x = np.concatenate([q0, eta0], axis=1)
    out[0] = x
    # goal * conj(q) = L(goal) conj(q) = (L(goal) with its vector columns negated) q
    goal_left = qmul_matrix(goal) * np.array([1.0, -1.0, -1.0, -1.0])  # (n, 4, 4)
    eta4 = np.zeros((n, 4))  # (0, eta), whose left-product matrix gives dq

    def rates(xx: FloatArray, ff: FloatArray) -> FloatArray:
        # Few array operations per call (the loop runs per step): dq = 0.5 (0, eta) * q, and
        # de = alpha_z (beta_z log(g * conj(q)) - eta) + f.
        qq, ee = xx[:, :4, None], xx[:, 4:]
        eta4[:, 1:] = ee
        dx = np.empty_like(xx)
        dx[:, :4] = np.matmul(eta4[:, _LEFT_INDEX] * _LEFT_SIGN, qq)[:, :, 0]
        rel = np.matmul(goal_left, qq)[:, :, 0]  # goal * conj(q)
        vec = rel[:, 1:] * np.where(rel[:, :1] < 0.0, -1.0, 1.0)  # the shorter rotation
        sin_half = np.sqrt(np.sum(vec * vec, axis=1, keepdims=True))
        small = sin_half < 1e-12
        angle = 2.0 * np.arctan2(sin_half, np.minimum(np.abs(rel[:, :1]), 1.0))  # as qlog
        err = vec * np.where(small, 2.0, angle / np.where(small, 1.0, sin_half))  # qlog
        dx[:, 4:] = alpha_z * (beta_z * err - ee) + ff
        return dx

    for k in range(n_steps - 1):
        h = steps[k]
        f0, f1 = forcing[k], forcing[k + 1]
        fm = 0.5 * (f0 + f1)
        k1 = rates(x, f0)
        k2 = rates(x + 0.5 * h * k1, fm)
        k3 = rates(x + 0.5 * h * k2, fm)
        k4 = rates(x + h * k3, f1)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        x[:, :4] /= np.linalg.norm(x[:, :4], axis=1, keepdims=True)
        out[k + 1] = x
    q_out, eta_out = out[:, :, :4], out[:, :, 4:]
    return q_out, eta_out


#: ``(0, e) * q == (e4[_LEFT_INDEX] * _LEFT_SIGN) @ q`` with ``e4 = (0, e)``: the quaternion
#: product by a pure quaternion as a matrix built by one gather.
_LEFT_INDEX = np.array([[0, 1, 2, 3], [1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]])
_LEFT_SIGN = 0.5 * np.array(
    [[0.0, -1.0, -1.0, -1.0], [1.0, 0.0, -1.0, 1.0], [1.0, 1.0, 0.0, -1.0], [1.0, -1.0, 1.0, 0.0]]
)


#: Largest |lambda h| of an RK4 step (lambda = -sqrt(alpha_z beta_z), the spring's rate):
#: inside RK4's stability limit (2.78); on the bundled hammering and screwing limit cycles the
#: result is within 4e-4 rad of one integrated with steps ten times smaller.
MAX_STEP_RATE = 1.0


def _substeps(requested: int, grid: FloatArray, tau: float, alpha_z: float, beta_z: float) -> int:
    """At least ``requested`` RK4 steps per output step, and enough for stability."""
    h = float(np.max(np.diff(grid))) / tau
    needed = int(np.ceil(h * np.sqrt(alpha_z * beta_z) / MAX_STEP_RATE))
    return max(int(requested), needed)


def _finish(
    q: FloatArray,
    eta: FloatArray,
    goal: FloatArray,
    forcing: FloatArray,
    substeps: int,
    first: int,
    tau: float,
    alpha_z: float,
    beta_z: float,
    derivatives: bool,
    squeeze: bool,
) -> FloatArray | QuatDerivatives:
    """Pick the output samples, put goals first, and derive omega and its rate if asked."""
    sl = slice(first, None, substeps)
    q_o = np.moveaxis(q[sl], 0, 1)
    if not derivatives:
        return q_o[0] if squeeze else q_o
    eta_o = eta[sl]
    err = qlog(qmul(goal[None], qconj(q[sl])))
    deta = alpha_z * (beta_z * err - eta_o) + forcing[sl]
    omega = np.moveaxis(eta_o / tau, 0, 1)
    domega = np.moveaxis(deta / tau**2, 0, 1)
    if squeeze:
        return q_o[0], omega[0], domega[0]
    return q_o, omega, domega


class QuaternionDMP(Primitive):
    """Discrete DMP of a unit-quaternion orientation (world-frame angular quantities).

    Parameters are those of :class:`~dmpbank.dmp.DiscreteDMP` (without ``vertical_axis``). The
    ``classic`` formulation scales the forcing per axis by ``log(g * conj(q0))`` (Ude et al.
    2014); ``robust`` maps it by the similarity taking the demonstrated rotation vector
    ``log(g * conj(q0))`` to the new one.

    Attributes
    ----------
    weights_ : ndarray, shape (n_basis, 3)
    start_, goal_ : ndarray, shape (4,)
    tau_ : float
    t_ : ndarray, shape (n_steps,)
    fit_error_ : float
        RMS angle (radians) between the demonstration and its reproduction.
    end_error_ : float
        Angle (radians) between the reproduction's last sample and the goal.
    """

    META = (
        "n_basis",
        "formulation",
        "learner",
        "alpha_z",
        "beta_z",
        "alpha_x",
        "sigma",
        "regularization",
        "oversample",
        "substeps",
    )
    formulation: str
    learner: str
    alpha_z: float
    beta_z: float
    alpha_x: float
    regularization: float
    oversample: int
    substeps: int

    def __init__(
        self,
        n_basis: int = 50,
        *,
        formulation: Literal["robust", "classic"] | None = None,
        learner: Literal["ridge", "lwr"] | None = None,
        preset: Literal["paper"] | None = None,
        alpha_z: float | None = None,
        beta_z: float | None = None,
        alpha_x: float | None = None,
        sigma: float | None = None,
        regularization: float = 1e-10,
        oversample: int = 4,
        substeps: int = 2,
    ) -> None:
        self._setup(
            n_basis,
            preset,
            formulation=formulation,
            learner=learner,
            alpha_z=alpha_z,
            beta_z=beta_z,
            alpha_x=alpha_x,
            sigma=sigma,
            regularization=regularization,
            oversample=oversample,
            substeps=substeps,
        )
        self.weights_: FloatArray | None = None

    @property
    def basis(self) -> GaussianBasis:
        """Kernels, centred and sized in normalised time."""
        return GaussianBasis(self.n_basis, self.sigma, self.alpha_x)

    def fit(self, t: Any, q: Any) -> QuaternionDMP:
        """Learn from one or several orientation demonstrations.

        Parameters
        ----------
        t : array_like, shape (n_steps,)
        q : array_like, shape (n_steps, 4) or (n_demos, n_steps, 4)
            Unit quaternions (w, x, y, z); signs are made continuous in time.

        Returns
        -------
        self : QuaternionDMP
        """
        t = as_time(t)
        demos = _as_quats(q, "q", len(t))
        tau = float(t[-1] - t[0])
        starts, goals = demos[:, 0], demos[:, -1]
        d_demos = qlog(qmul(goals, qconj(starts)))  # (n_demos, 3)
        d_ref = d_demos.mean(axis=0)
        targets = []
        for i in range(len(demos)):
            t_fine, qf, omega, domega = _angular_targets(t, demos[i], self.oversample)
            err = qlog(qmul(goals[i][None], qconj(qf)))
            f = tau**2 * domega - self.alpha_z * (self.beta_z * err - tau * omega)
            if self.formulation == "classic":
                f = f / np.where(d_demos[i] == 0.0, 1.0, d_demos[i])
            elif len(demos) > 1:
                f = f @ robust_maps(d_demos[i], d_ref[None], vertical_axis=None)[0].T
            targets.append(f)
        s_fine = (t_fine - t[0]) / tau
        basis = self.basis
        features = basis.features(s_fine)
        activations = basis.activations(s_fine)
        self.weights_ = fit_weights(
            self.learner,
            np.tile(features, (len(demos), 1)),
            np.tile(activations, (len(demos), 1)),
            np.tile(basis.phase(s_fine), len(demos)),
            np.concatenate(targets, axis=0),
            self.regularization,
        )
        self.condition_number_ = check_conditioning(features, activations, what="QuaternionDMP")
        self.start_ = qmean(starts)
        self.goal_ = qmean(goals)
        self.tau_ = tau
        self.t_ = t.copy()
        self.n_demos_ = len(demos)
        repro = self.rollout(goals, start=starts)
        ang = np.linalg.norm(qlog(qmul(repro, qconj(demos))), axis=-1)
        self.fit_error_ = float(np.sqrt(np.mean(ang**2)))
        self.end_error_ = float(ang[:, -1].max())
        return self

    def rollout(
        self, goal: Any, start: Any = None, t: Any = None, *, derivatives: bool = False
    ) -> FloatArray | QuatDerivatives:
        """Integrate to one or many goal orientations.

        Parameters
        ----------
        goal : array_like, shape (4,) or (n_goals, 4)
        start : array_like, shape (4,) or (n_goals, 4), optional
            The demonstrated start by default; broadcast against the goals.
        t : array_like, shape (n_steps,), optional
            Output grid (its span is the new tau); the demonstrated one by default.
        derivatives : bool
            Also return the angular velocity and acceleration (rad/s, rad/s^2, world frame).

        Returns
        -------
        q : ndarray, shape (n_steps, 4) or (n_goals, n_steps, 4)
        omega, domega : ndarray, shape (..., n_steps, 3) (with ``derivatives``)
        """
        check_fitted(self)
        assert self.weights_ is not None
        goals = _as_quats(goal, "goal")
        starts = self.start_ if start is None else _as_quats(start, "start")
        squeeze = goals.ndim == 1 and starts.ndim == 1
        goals, starts = np.atleast_2d(goals), np.atleast_2d(starts)
        if len(goals) != len(starts) and 1 not in (len(goals), len(starts)):
            raise InputError(
                f"start has {len(starts)} rows and goal has {len(goals)}; they must broadcast"
            )
        n = max(len(goals), len(starts))
        goals = np.broadcast_to(goals, (n, 4)).copy()
        starts = np.broadcast_to(starts, (n, 4)).copy()
        grid = self.t_ if t is None else as_time(t)
        tau = float(grid[-1] - grid[0])
        steps = _substeps(self.substeps, grid, tau, self.alpha_z, self.beta_z)
        s = refine((grid - grid[0]) / tau, steps)
        profile = self.basis.features(s) @ self.weights_  # (n_fine, 3)
        d_ref = qlog(qmul(self.goal_, qconj(self.start_)))
        d_new = qlog(qmul(goals, qconj(starts)))
        if self.formulation == "classic":
            forcing = profile[:, None, :] * classic_factors(d_ref, d_new)[None]
        else:
            forcing = np.einsum(
                "jab,kb->kja", robust_maps(d_ref, d_new, vertical_axis=None), profile
            )
        q, eta = _integrate(starts, np.zeros((n, 3)), goals, forcing, s, self.alpha_z, self.beta_z)
        return _finish(
            q,
            eta,
            goals,
            forcing,
            steps,
            0,
            tau,
            self.alpha_z,
            self.beta_z,
            derivatives,
            squeeze,
        )

    def to_arrays(self) -> dict[str, Any]:
        """Plain arrays and scalars: meta-parameters, ``kind`` ("quaternion"), ``weights``,
        ``start``, ``goal`` (4,), ``tau``, ``t0``, ``n_steps``, ``fit_error``, ``end_error``."""
        check_fitted(self)
        assert self.weights_ is not None
        return {
            "kind": "quaternion",
            **self.meta_parameters(),
            "weights": self.weights_.copy(),
            "start": self.start_.copy(),
            "goal": self.goal_.copy(),
            "tau": self.tau_,
            "t0": float(self.t_[0]),
            "n_steps": len(self.t_),
            "fit_error": self.fit_error_,
            "end_error": self.end_error_,
        }

    @classmethod
    def from_arrays(cls, arrays: dict[str, Any]) -> QuaternionDMP:
        """Rebuild from :meth:`to_arrays` output."""
        try:
            dmp = cls(**cls._meta_from_arrays(arrays))
            dmp.weights_ = np.asarray(arrays["weights"], dtype=float).reshape(dmp.n_basis, 3)
            dmp.start_ = _as_quats(arrays["start"], "start").reshape(4)
            dmp.goal_ = _as_quats(arrays["goal"], "goal").reshape(4)
            t0, tau = float(arrays["t0"]), check_positive(arrays["tau"], "tau")
            dmp.t_ = as_time(np.linspace(t0, t0 + tau, int(arrays["n_steps"])))
        except KeyError as exc:
            raise InputError(f"DMP record is missing the field {exc.args[0]!r}") from None
        except ValueError as exc:
            raise InputError(f"bad quaternion DMP record: {exc}") from None
        dmp.tau_ = tau
        dmp.fit_error_ = float(arrays.get("fit_error", np.nan))
        dmp.end_error_ = float(arrays.get("end_error", np.nan))
        return dmp


class RhythmicQuaternionDMP(Primitive):
    """Periodic DMP of a unit-quaternion orientation (screwing, the wrist's roll in hammering).

    ``tau = period / (2 pi)``, von Mises kernels as :class:`~dmpbank.dmp.RhythmicDMP`; the anchor
    is the mean orientation of the demonstration (Markley's average) and ``amplitude`` scales the
    forcing.

    Attributes
    ----------
    weights_ : ndarray, shape (n_basis, 3)
    period_s_, tau_ : float
    anchor_ : ndarray, shape (4,)
    start_ : ndarray, shape (4,)
    t_ : ndarray, shape (n_steps,)
    fit_error_ : float
        RMS angle (radians) between the demonstration and the rollout on the limit cycle.
    """

    META = RHYTHMIC_META
    MIN_BASIS = 3
    RHYTHMIC = True
    WIDTH_DOMAINS = ("period", "radians")
    learner: str
    alpha_z: float
    beta_z: float
    width_domain: str
    regularization: float
    oversample: int
    substeps: int

    def __init__(
        self,
        n_basis: int = 50,
        *,
        learner: Literal["ridge", "lwr"] | None = None,
        preset: Literal["paper"] | None = None,
        alpha_z: float | None = None,
        beta_z: float | None = None,
        sigma: float | None = None,
        width_domain: Literal["period", "radians"] = "period",
        regularization: float = 1e-10,
        oversample: int = 4,
        substeps: int = 1,
    ) -> None:
        self._setup(
            n_basis,
            preset,
            learner=learner,
            alpha_z=alpha_z,
            beta_z=beta_z,
            sigma=sigma,
            width_domain=width_domain,
            regularization=regularization,
            oversample=oversample,
            substeps=substeps,
        )
        self.weights_: FloatArray | None = None

    @property
    def basis(self) -> VonMisesBasis:
        """The von Mises kernels."""
        return VonMisesBasis(self.n_basis, self.sigma, self.width_domain)  # type: ignore[arg-type]

    def fit(self, t: Any, q: Any, period_s: float | None = None) -> RhythmicQuaternionDMP:
        """Learn from one or several periodic orientation demonstrations.

        Parameters
        ----------
        t : array_like, shape (n_steps,)
        q : array_like, shape (n_steps, 4) or (n_demos, n_steps, 4)
        period_s : float, optional
            Estimated from the rotation vectors about the mean orientation if not given.

        Returns
        -------
        self : RhythmicQuaternionDMP
        """
        from dmpbank.dmp._rhythmic import estimate_period

        t = as_time(t)
        demos = _as_quats(q, "q", len(t))
        anchor = qmean(demos.reshape(-1, 4))
        rotvec = qlog(qmul(demos[0], qconj(anchor)[None]))
        period = (
            estimate_period(t, rotvec) if period_s is None else check_positive(period_s, "period_s")
        )
        tau = period / (2.0 * np.pi)
        targets = []
        for i in range(len(demos)):
            t_fine, qf, omega, domega = _angular_targets(t, demos[i], self.oversample)
            err = qlog(qmul(anchor[None], qconj(qf)))
            targets.append(tau**2 * domega - self.alpha_z * (self.beta_z * err - tau * omega))
        phi = (t_fine - t[0]) / tau
        basis = self.basis
        features = basis.features(phi)
        activations = basis.activations(phi)
        self.weights_ = fit_weights(
            self.learner,
            np.tile(features, (len(demos), 1)),
            np.tile(activations, (len(demos), 1)),
            np.ones(len(demos) * len(phi)),
            np.concatenate(targets, axis=0),
            self.regularization,
        )
        self.condition_number_ = check_conditioning(
            features, activations, what="RhythmicQuaternionDMP"
        )
        self.period_s_ = float(period)
        self.tau_ = float(tau)
        self.anchor_ = anchor
        self.start_ = qmean(demos[:, 0])
        self.t_ = t.copy()
        self.n_demos_ = len(demos)
        repro = self.rollout(t)
        assert isinstance(repro, np.ndarray)
        ang = np.linalg.norm(qlog(qmul(repro[None], qconj(demos))), axis=-1)
        self.fit_error_ = float(np.sqrt(np.mean(ang**2)))
        return self

    def rollout(
        self,
        t: Any = None,
        anchor: Any = None,
        start: Any = None,
        *,
        amplitude: float = 1.0,
        derivatives: bool = False,
        warmup_periods: float = 1.0,
        substeps: int | None = None,
    ) -> FloatArray | QuatDerivatives:
        """Integrate the oscillation for any number of periods.

        Parameters
        ----------
        t : array_like, shape (n_steps,), optional
            Output grid; phase 0 at ``t[0]``.
        anchor : array_like, shape (4,) or (n, 4), optional
        start : array_like, shape (4,) or (n, 4), optional
            At rest; without it the rollout starts on the limit cycle (``warmup_periods``).
        amplitude : float
            Scales the forcing.
        derivatives : bool
            Also return the angular velocity and acceleration.
        warmup_periods : float
            Periods integrated from rest at the anchor before ``t[0]`` when ``start`` is not
            given; one suffices to be on the limit cycle (the transient decays by
            ``exp(-2 pi sqrt(alpha_z beta_z))`` ~ 5e-28 per period).
        substeps : int, optional
            RK4 steps per output sample; the instance's ``substeps`` by default.

        Returns
        -------
        q : ndarray, shape (n_steps, 4) or (n, n_steps, 4)
        omega, domega : ndarray, shape (..., n_steps, 3) (with ``derivatives``)
        """
        check_fitted(self)
        assert self.weights_ is not None
        anchors = self.anchor_ if anchor is None else _as_quats(anchor, "anchor")
        steady = start is None
        starts = anchors if steady else _as_quats(start, "start")
        squeeze = anchors.ndim == 1 and starts.ndim == 1
        anchors, starts = np.atleast_2d(anchors), np.atleast_2d(starts)
        if len(anchors) != len(starts) and 1 not in (len(anchors), len(starts)):
            raise InputError(
                f"start has {len(starts)} rows and anchor has {len(anchors)}; they must broadcast"
            )
        n = max(len(anchors), len(starts))
        anchors = np.broadcast_to(anchors, (n, 4)).copy()
        starts = np.broadcast_to(starts, (n, 4)).copy()
        grid = self.t_ if t is None else as_time(t)
        steps = _substeps(
            self.substeps if substeps is None else _check_count(substeps, "substeps"),
            grid,
            self.tau_,
            self.alpha_z,
            self.beta_z,
        )
        phi = refine((grid - grid[0]) / self.tau_, steps)
        n_warm = 0
        if steady:
            h = float(np.median(np.diff(phi)))
            n_warm = int(np.ceil(2.0 * np.pi * warmup_periods / h))
            phi = np.concatenate([phi[0] - h * np.arange(n_warm, 0, -1), phi])
        profile = float(amplitude) * (self.basis.features(phi) @ self.weights_)
        forcing = np.broadcast_to(profile[:, None, :], (len(phi), n, 3))
        q, eta = _integrate(
            starts, np.zeros((n, 3)), anchors, forcing, phi, self.alpha_z, self.beta_z
        )
        return _finish(
            q,
            eta,
            anchors,
            forcing,
            steps,
            n_warm,
            self.tau_,
            self.alpha_z,
            self.beta_z,
            derivatives,
            squeeze,
        )

    def to_arrays(self) -> dict[str, Any]:
        """Plain arrays and scalars: meta-parameters, ``kind`` ("rhythmic-quaternion"),
        ``weights``, ``anchor``, ``start`` (4,), ``period_s``, ``t0``, ``tau_demo``,
        ``n_steps``, ``fit_error``."""
        check_fitted(self)
        assert self.weights_ is not None
        return {
            "kind": "rhythmic-quaternion",
            **self.meta_parameters(),
            "weights": self.weights_.copy(),
            "anchor": self.anchor_.copy(),
            "start": self.start_.copy(),
            "period_s": self.period_s_,
            "t0": float(self.t_[0]),
            "tau_demo": float(self.t_[-1] - self.t_[0]),
            "n_steps": len(self.t_),
            "fit_error": self.fit_error_,
        }

    @classmethod
    def from_arrays(cls, arrays: dict[str, Any]) -> RhythmicQuaternionDMP:
        """Rebuild from :meth:`to_arrays` output."""
        try:
            dmp = cls(**cls._meta_from_arrays(arrays))
            dmp.weights_ = np.asarray(arrays["weights"], dtype=float).reshape(dmp.n_basis, 3)
            dmp.anchor_ = _as_quats(arrays["anchor"], "anchor").reshape(4)
            dmp.start_ = _as_quats(arrays["start"], "start").reshape(4)
            dmp.period_s_ = check_positive(arrays["period_s"], "period_s")
            t0 = float(arrays["t0"])
            dmp.t_ = as_time(
                np.linspace(t0, t0 + float(arrays["tau_demo"]), int(arrays["n_steps"]))
            )
        except KeyError as exc:
            raise InputError(f"DMP record is missing the field {exc.args[0]!r}") from None
        except ValueError as exc:
            raise InputError(f"bad quaternion DMP record: {exc}") from None
        dmp.tau_ = dmp.period_s_ / (2.0 * np.pi)
        dmp.fit_error_ = float(arrays.get("fit_error", np.nan))
        return dmp


def limit_cycles(
    dmps: list[RhythmicQuaternionDMP],
    grids: list[FloatArray] | None = None,
    amplitudes: list[float] | None = None,
) -> list[FloatArray]:
    """The limit cycles of several rhythmic quaternion DMPs, integrated together.

    Equivalent to ``[d.rollout(g) for d, g in zip(dmps, grids)]`` (anchor and amplitude as
    fitted), but one RK4 loop serves all of them: their scaled-time grids are padded to the
    longest, so the Python overhead per step is paid once instead of once per DMP.

    Parameters
    ----------
    dmps : list of RhythmicQuaternionDMP
        Fitted, with equal ``alpha_z`` and ``beta_z``.
    grids : list of ndarray, optional
        Output grid per DMP (its demonstrated grid by default).
    amplitudes : list of float, optional
        Forcing amplitude per DMP (1 by default).

    Returns
    -------
    list of ndarray, shape (n_steps_i, 4)
    """
    if not dmps:
        return []
    return LimitCycles(dmps, grids).solve(amplitudes)


class LimitCycles:
    """The padded grids and forcing of :func:`limit_cycles`, set up once, solved at any
    amplitudes (a calibration solves twice and sets up once).

    Parameters
    ----------
    dmps, grids
        As for :func:`limit_cycles` (at least one DMP).
    """

    def __init__(
        self, dmps: list[RhythmicQuaternionDMP], grids: list[FloatArray] | None = None
    ) -> None:
        grids = [d.t_ for d in dmps] if grids is None else [as_time(g) for g in grids]
        gains = {(d.alpha_z, d.beta_z) for d in dmps}
        if len(gains) != 1:
            raise InputError("limit_cycles needs DMPs with equal alpha_z and beta_z")
        self.alpha_z, self.beta_z = gains.pop()
        phis, warm, subs = [], [], []
        for d, g in zip(dmps, grids, strict=True):
            check_fitted(d)
            n_sub = _substeps(d.substeps, g, d.tau_, self.alpha_z, self.beta_z)
            subs.append(n_sub)
            phi = refine((g - g[0]) / d.tau_, n_sub)
            h = float(np.median(np.diff(phi)))
            n_warm = int(np.ceil(2.0 * np.pi / h))
            phis.append(np.concatenate([phi[0] - h * np.arange(n_warm, 0, -1), phi]))
            warm.append(n_warm)
        length = max(len(p) for p in phis)
        self.s = np.empty((length, len(dmps)))
        self.forcing = np.empty((length, len(dmps), 3))  # at amplitude 1
        for i, (d, p) in enumerate(zip(dmps, phis, strict=True)):
            h = p[-1] - p[-2]
            padded = np.concatenate([p, p[-1] + h * np.arange(1, length - len(p) + 1)])
            self.s[:, i] = padded
            assert d.weights_ is not None
            self.forcing[:, i, :] = d.basis.features(padded) @ d.weights_
        self.anchors = np.stack([d.anchor_ for d in dmps])
        self.grids, self.warm, self.subs = grids, warm, subs

    def solve(self, amplitudes: list[float] | None = None) -> list[FloatArray]:
        """The limit cycles at these forcing amplitudes (1 by default), shape (n_steps_i, 4)."""
        forcing = self.forcing
        if amplitudes is not None:
            gain = np.array([float(a) for a in amplitudes])
            forcing = gain[None, :, None] * forcing
        n = len(self.anchors)
        q, _ = _integrate(
            self.anchors, np.zeros((n, 3)), self.anchors, forcing, self.s, self.alpha_z, self.beta_z
        )
        return [
            q[w : w + (len(g) - 1) * k + 1 : k, i]
            for i, (g, w, k) in enumerate(zip(self.grids, self.warm, self.subs, strict=True))
        ]
