"""Rhythmic DMP (paper Eq. 1, 4-5): a periodic forcing on the same transformation system."""

from __future__ import annotations

from typing import Any, Literal, overload

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from dmpbank.dmp._base import RHYTHMIC_META, Primitive
from dmpbank.dmp._basis import VonMisesBasis, check_conditioning
from dmpbank.dmp._learn import fit_weights
from dmpbank.dmp._system import (
    PeriodicResponse,
    Response,
    _frequency_response,
    assemble,
    cycle_state_at_zero,
    demo_derivatives,
    faded_periodic_response,
    grid_response,
    terms_needed_each,
)
from dmpbank.dmp._validate import (
    as_demos,
    as_points,
    as_time,
    as_transform,
    check_fitted,
    check_positive,
    uniform_grid,
)
from dmpbank.errors import InputError

__all__ = ["RhythmicDMP", "estimate_period"]

FloatArray = NDArray[np.float64]
Derivatives = tuple[FloatArray, FloatArray, FloatArray]


def estimate_period(t: Any, y: Any, *, min_periods: float = 1.5, n_harmonics: int = 8) -> float:
    """Fundamental period of a (multi-dimensional) oscillation, in seconds.

    The linear trend of each dimension is removed, the autocorrelations are summed over the
    dimensions (so a dimension that barely moves does not dominate), and the period is the lag
    of the first autocorrelation peak after its first zero crossing that is nearly as high as
    the highest one. That coarse estimate is then refined by fitting a harmonic series
    (``n_harmonics`` harmonics plus a linear trend) by least squares and minimising its residual
    over the fundamental frequency, which uses every period of the signal.

    Parameters
    ----------
    t : array_like, shape (n_steps,)
        Uniformly spaced times in seconds.
    y : array_like, shape (n_steps, n_dims) or (n_steps,)
    min_periods : float
        The signal must hold at least this many periods.
    n_harmonics : int
        Harmonics of the refining fit (capped below the Nyquist frequency).

    Returns
    -------
    period_s : float

    Raises
    ------
    InputError
        If the grid is not uniform or no periodicity is found.
    """
    t = as_time(t)
    y = as_demos(y, len(t))[0]
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6):
        raise InputError("period estimation needs uniformly spaced samples")
    n = len(t)
    basis = np.stack([np.ones(n), t - t.mean()], axis=1)
    resid = y - basis @ np.linalg.lstsq(basis, y, rcond=None)[0]
    resid = resid / np.maximum(resid.std(axis=0), 1e-300)
    size = int(2 ** np.ceil(np.log2(2 * n)))
    spec = np.fft.rfft(resid, size, axis=0)
    ac = np.fft.irfft(np.abs(spec) ** 2, size, axis=0)[:n].sum(axis=1)
    ac = ac / (ac[0] * (n - np.arange(n)) / n)  # unbiased, normalised
    max_lag = int(n / min_periods)
    crossing = np.flatnonzero(ac[:max_lag] < 0)
    if crossing.size == 0:
        raise InputError(
            f"no periodicity found in {n} samples (needs >= {min_periods} periods); "
            "give period_s explicitly"
        )
    first = int(crossing[0])
    seg = ac[first:max_lag]
    peaks = np.flatnonzero((seg[1:-1] > seg[:-2]) & (seg[1:-1] >= seg[2:])) + 1
    if peaks.size == 0:
        raise InputError("no autocorrelation peak found; give period_s explicitly")
    best = seg[peaks].max()
    # The first peak that is nearly as high as the best one is the fundamental (not a multiple).
    k = first + int(peaks[np.flatnonzero(seg[peaks] >= 0.8 * best)[0]])
    coarse = k * float(dt[0])
    tc = t - t.mean()

    def residual(period: float) -> float:
        n_h = max(1, min(n_harmonics, int(period / (2.5 * dt[0]))))
        w = 2.0 * np.pi * np.arange(1, n_h + 1) / period
        cols = [np.ones(n), tc, *np.cos(np.outer(tc, w)).T, *np.sin(np.outer(tc, w)).T]
        a = np.stack(cols, axis=1)
        coef = np.linalg.lstsq(a, y, rcond=None)[0]
        return float(np.sum((y - a @ coef) ** 2))

    res = minimize_scalar(
        residual,
        bounds=(coarse - dt[0], coarse + dt[0]),
        method="bounded",
        options={"xatol": 1e-7 * coarse},
    )
    return float(res.x)


def prefetch_responses(dmps: list[RhythmicDMP], *, steady: bool) -> None:
    """Compute the closed-form responses of many DMPs on their own grids together.

    The same responses as ``d.response(steady=steady)`` for each ``d`` (the same numbers),
    but what does not need the grid is done for all DMPs that share a kernel set and gains at
    once: their forcing's Fourier series (one stacked matrix product), the response's
    coefficients, how many terms each sum needs and, from rest, the limit cycle's state at the
    start. Each DMP keeps its response as :meth:`response` would. DMPs whose kernels have no
    short series, or already hold the response, are left to :meth:`response`.
    """
    groups: dict[tuple[Any, float, float], list[RhythmicDMP]] = {}
    for d in dmps:
        check_fitted(d)
        if (d.t_.tobytes(), steady, 0.0) not in d._cache:
            groups.setdefault((d.basis, d.alpha_z, d.beta_z), []).append(d)
    for (basis, alpha_z, beta_z), members in groups.items():
        series = basis.fourier()
        shapes = {d.weights_.shape for d in members if d.weights_ is not None}
        if series is None or len(shapes) != 1:
            continue
        weights = np.stack([d.weights_ for d in members if d.weights_ is not None])
        forcing = np.matmul(series[None], weights)  # (n_dmps, n_harmonics, n_dims)
        gain = _frequency_response(float(alpha_z), float(beta_z), len(series))
        e_hat = forcing * gain[None, :, None]
        terms = terms_needed_each(e_hat)
        start = None if steady else cycle_state_at_zero(e_hat)  # (n_dmps, 2, n_dims)
        for i, d in enumerate(members):
            grid = d.t_
            resp = PeriodicResponse(
                alpha_z,
                beta_z,
                (grid - grid[0]) / d.tau_,
                forcing[i],
                steady=steady,
                e_hat=e_hat[i],
                e_terms=int(terms[i]),
            )
            if start is not None:
                resp.__dict__["_start_state"] = start[i]
            if len(d._cache) > 8:
                d._cache.clear()
            d._cache[(grid.tobytes(), steady, 0.0)] = resp


def rhythmic_coefficients(
    anchors: FloatArray, starts: FloatArray | None, amplitude: float = 1.0
) -> FloatArray:
    """Superposition coefficients of rhythmic rollouts, many at once.

    Parameters
    ----------
    anchors : ndarray, shape (n, n_dims)
    starts : ndarray, shape (n, n_dims) (or (1, n_dims), broadcast), or None
        Initial positions at rest; None on the limit cycle (no initial error).
    amplitude : float
        ``r`` of Eq. 4.

    Returns
    -------
    coef : ndarray, shape (n, 2 + n_dims, n_dims)
        ``C_j = [a_j; y0_j - a_j; r I]`` of :func:`~dmpbank.dmp._system.assemble`.
    """
    n_dims = anchors.shape[1]
    n = len(anchors) if starts is None else max(len(starts), len(anchors))
    coef = np.empty((n, 2 + n_dims, n_dims))
    coef[:, 0] = anchors
    coef[:, 1] = 0.0 if starts is None else starts - anchors
    coef[:, 2:] = amplitude * np.eye(n_dims)
    return coef


class RhythmicDMP(Primitive):
    """A periodic movement primitive (paper Eq. 1, 4, 5).

    ``tau * dz/dt = alpha_z * (beta_z * (g - y) - z) + f(phi)``, ``tau * dy/dt = z``,
    ``phi = (t - t0) / tau`` with ``tau = period / (2 pi)``, and
    ``f(phi) = r * sum_i psi_i(phi) w_i / sum_i psi_i(phi)`` with von Mises kernels (Eq. 5).
    ``g`` is the anchor, the centre of the oscillation; ``r`` the amplitude (1 when learning, so a
    rollout with ``amplitude=r`` scales the oscillation about the anchor by ``r``).

    Parameters
    ----------
    n_basis : int
        Number of von Mises kernels.
    learner : {"ridge", "lwr"}, optional
        ``"ridge"`` by default, ``"lwr"`` with ``preset="paper"``.
    preset : {None, "paper"}
        alpha_z = 20, beta_z = 5, sigma = 0.0128 (as a fraction of the period), LWR.
    alpha_z, beta_z : float, optional
        Gains.
    sigma : float, optional
        Kernel width in ``width_domain``; default 0.0128 * 50 / n_basis of the period (the same
        kernel overlap as the paper's 0.0128 with 50 kernels).
    width_domain : {"period", "radians"}
        How ``sigma`` is read (see :class:`~dmpbank.dmp._basis.VonMisesBasis`).
    regularization : float
        Relative Tikhonov factor of the ridge learner.
    oversample, substeps : int
        As for :class:`~dmpbank.dmp.DiscreteDMP` (8 substeps by default: a rhythm carries more
        of its energy in fast harmonics than a reach).

    Attributes
    ----------
    weights_ : ndarray, shape (n_basis, n_dims)
    period_s_ : float
        Period, estimated from the demonstration or given.
    tau_ : float
        ``period_s_ / (2 pi)``.
    anchor_ : ndarray, shape (n_dims,)
        Mean of the demonstration over its whole periods.
    start_ : ndarray, shape (n_dims,)
        First demonstrated sample.
    t_ : ndarray, shape (n_steps,)
        Demonstrated grid.
    fit_error_ : float
        RMS distance between the demonstration and the rollout on the limit cycle (same phase).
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
        substeps: int = 8,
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
        self._cache: dict[tuple[bytes, bool, float], Response] = {}
        self._series: NDArray[np.complex128] | Literal[False] | None = False

    @property
    def basis(self) -> VonMisesBasis:
        """The kernel set these meta-parameters define."""
        return VonMisesBasis(self.n_basis, self.sigma, self.width_domain)  # type: ignore[arg-type]

    @property
    def n_dims(self) -> int:
        """Number of dimensions of the fitted data."""
        check_fitted(self)
        assert self.weights_ is not None
        return int(self.weights_.shape[1])

    def fit(self, t: Any, y: Any, period_s: float | None = None) -> RhythmicDMP:
        """Learn the weights from one or several periodic demonstrations.

        Parameters
        ----------
        t : array_like, shape (n_steps,)
            Sample times in seconds (uniform when the period is estimated).
        y : array_like, shape (n_steps, n_dims) or (n_demos, n_steps, n_dims)
        period_s : float, optional
            The period; estimated with :func:`estimate_period` (on the first demonstration) if
            not given.

        Returns
        -------
        self : RhythmicDMP
        """
        t = as_time(t)
        demos = as_demos(y, len(t))
        n_demos = demos.shape[0]
        period = (
            estimate_period(t, demos[0])
            if period_s is None
            else check_positive(period_s, "period_s")
        )
        tau = period / (2.0 * np.pi)
        whole = np.searchsorted(t - t[0], period * np.floor((t[-1] - t[0]) / period))
        whole = max(int(whole), 2)
        anchor = demos[:, :whole, :].mean(axis=(0, 1))
        basis = self.basis
        targets = []
        for i in range(n_demos):
            t_fine, y, dy, ddy = demo_derivatives(t, demos[i], self.oversample)
            targets.append(tau**2 * ddy - self.alpha_z * (self.beta_z * (anchor - y) - tau * dy))
        phi_fine = (t_fine - t[0]) / tau
        features = basis.features(phi_fine)
        activations = basis.activations(phi_fine)
        self.weights_ = fit_weights(
            self.learner,
            np.tile(features, (n_demos, 1)),
            np.tile(activations, (n_demos, 1)),
            np.ones(n_demos * len(t_fine)),
            np.concatenate(targets, axis=0),
            self.regularization,
        )
        self.condition_number_ = check_conditioning(features, activations, what=type(self).__name__)
        self.period_s_ = float(period)
        self.tau_ = float(tau)
        self.anchor_ = anchor
        self.start_ = demos[:, 0, :].mean(axis=0)
        self.t_ = t.copy()
        self.n_demos_ = n_demos
        self._cache = {}
        self._series = False
        repro = self.rollout(t)
        self.fit_error_ = float(np.sqrt(np.mean(np.sum((repro[None] - demos) ** 2, axis=2))))
        return self

    def spring_response(self, t: Any = None, onset_s: float = 0.0) -> FloatArray:
        """Free response ``e(t) / e(t0)`` of the spring from rest, shape (n_steps,).

        A rollout from ``start`` about ``anchor`` is ``anchor + spring_response * (start -
        anchor) + forced(t)``; so moving the anchor by ``d`` moves the plan by
        ``(1 - spring_response) * d``. With ``onset_s`` as in :meth:`rollout`.
        """
        check_fitted(self)
        grid = self.t_ if t is None else as_time(t)
        resp = self._response(grid, False, self._onset(onset_s))
        return np.asarray(resp.free[:, 0, 0], dtype=float)

    def _onset(self, onset_s: float) -> float:
        value = float(onset_s)
        if not (np.isfinite(value) and value >= 0):
            raise InputError(f"onset_s must be a finite non-negative number, got {onset_s!r}")
        return value / self.tau_

    def _response(self, t: FloatArray, steady: bool, onset: float = 0.0) -> Response:
        key = (t.tobytes(), steady, onset)
        resp = self._cache.get(key)
        if resp is None:
            assert self.weights_ is not None
            weights = self.weights_
            basis = self.basis
            phase = (t - t[0]) / self.tau_
            if self._series is False:  # looked up once per object (cached per kernel set too)
                self._series = basis.fourier()
            series = self._series
            if series is not None and onset == 0:
                # A periodic forcing: the exact response from its Fourier series.
                resp = PeriodicResponse(
                    self.alpha_z, self.beta_z, phase, series @ weights, steady=steady
                )
            elif series is not None:
                # Faded in: exact, but for the part the fade removes (integrated).
                resp = faded_periodic_response(
                    self.alpha_z,
                    self.beta_z,
                    phase,
                    series @ weights,
                    lambda phi: basis.features(phi) @ weights,
                    substeps=self.substeps,
                    onset=onset,
                )
            else:
                # Kernels too narrow for a short Fourier series: integrate.
                # One period of warm-up from rest puts the state at t[0] on the limit cycle:
                # the transient decays as exp(-sqrt(alpha_z beta_z) phi), ~5e-28 after 2 pi.
                resp = grid_response(
                    self.alpha_z,
                    self.beta_z,
                    phase,
                    lambda phi: basis.features(phi) @ weights,
                    substeps=self.substeps,
                    warmup=2.0 * np.pi if steady else 0.0,
                    onset=onset,
                )
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[key] = resp
        return resp

    @overload
    def rollout(
        self,
        t: Any = ...,
        anchor: Any = ...,
        start: Any = ...,
        *,
        amplitude: float = ...,
        derivatives: Literal[False] = ...,
        onset_s: float = ...,
        transform: Any = ...,
    ) -> FloatArray: ...

    @overload
    def rollout(
        self,
        t: Any = ...,
        anchor: Any = ...,
        start: Any = ...,
        *,
        amplitude: float = ...,
        derivatives: Literal[True],
        onset_s: float = ...,
        transform: Any = ...,
    ) -> Derivatives: ...

    def rollout(
        self,
        t: Any = None,
        anchor: Any = None,
        start: Any = None,
        *,
        amplitude: float = 1.0,
        derivatives: bool = False,
        onset_s: float = 0.0,
        transform: Any = None,
    ) -> FloatArray | Derivatives:
        """Integrate the oscillation for any number of periods.

        Parameters
        ----------
        t : array_like, shape (n_steps,), optional
            Output grid in seconds; the phase is 0 at ``t[0]`` (as at the demonstration's first
            sample). The demonstrated grid by default.
        anchor : array_like, shape (n_dims,) or (n_anchors, n_dims), optional
            Centre(s) of the oscillation; the demonstrated anchor by default.
        start : array_like, shape (n_dims,) or (n_anchors, n_dims), optional
            Initial position(s), at rest; broadcast against the anchors. Without it the rollout
            starts on the limit cycle (no transient).
        amplitude : float
            The amplitude ``r`` of Eq. 4 (1 reproduces the demonstration).
        derivatives : bool
            Also return velocity and acceleration.
        onset_s : float
            With a ``start``: fade the oscillation in over this many seconds (the forcing grows
            smoothly from 0 and the centre moves smoothly from the start to the anchor), so the
            motion leaves the start without a jump in acceleration. 0 (the paper's) starts the
            full forcing at once.
        transform : (array_like (n_dims, n_dims), array_like (n_dims,)), optional
            An affine map ``y -> R y + p`` applied to the output, as for
            :meth:`DiscreteDMP.rollout <dmpbank.dmp.DiscreteDMP.rollout>`.

        Returns
        -------
        position : ndarray, shape (n_steps, n_dims) or (n_anchors, n_steps, n_dims)
            For several goals, a view of a time-major array (made by one matrix product;
            reductions along time are fast): not C-contiguous, ``np.ascontiguousarray`` it
            where a buffer is needed.
        velocity, acceleration : ndarray, same shape (with ``derivatives=True``)
        """
        check_fitted(self)
        n_dims = self.n_dims
        grid = self.t_ if (t is None or t is self.t_) else as_time(t)
        anchors, single_a = (
            (self.anchor_[None], True) if anchor is None else as_points(anchor, n_dims, "anchor")
        )
        steady = start is None
        if steady:
            starts, single_s = anchors, True
        else:
            starts, single_s = as_points(start, n_dims, "start")
        if len(starts) != len(anchors) and 1 not in (len(starts), len(anchors)):
            raise InputError(
                f"start has {len(starts)} rows and anchor has {len(anchors)}; they must broadcast"
            )
        r = float(amplitude)
        if not np.isfinite(r):
            raise InputError(f"amplitude must be finite, got {amplitude!r}")
        onset = self._onset(onset_s)
        if onset > 0 and steady:
            raise InputError(
                "onset_s needs a start (without one the rollout is on the limit cycle)"
            )
        resp = self._response(grid, steady, onset)
        coef = rhythmic_coefficients(anchors, None if steady else starts, r)
        out = assemble(
            resp,
            coef,
            self.alpha_z,
            self.beta_z,
            self.tau_,
            derivatives,
            as_transform(transform, n_dims),
        )
        if not (single_a and single_s):
            return out
        if isinstance(out, tuple):
            return out[0][0], out[1][0], out[2][0]
        return out[0]

    def response(self, t: Any = None, *, steady: bool = False, onset_s: float = 0.0) -> Response:
        """The responses on a time grid that every rollout on it superposes (computed once).

        A rollout about anchors ``a_j`` from starts ``y0_j`` is ``assemble(response, C_j,
        alpha_z, beta_z, tau_, ...)`` (:func:`dmpbank.dmp._system.assemble`) with the
        coefficients of :func:`rhythmic_coefficients`.

        Parameters
        ----------
        t : array_like, shape (n_steps,), optional
            The demonstrated grid by default.
        steady : bool
            On the limit cycle from the first sample (a rollout without ``start``); otherwise
            from rest.
        onset_s : float
            As for :meth:`rollout` (only from rest).
        """
        check_fitted(self)
        grid = self.t_ if (t is None or t is self.t_) else as_time(t)
        onset = self._onset(onset_s)
        if onset > 0 and steady:
            raise InputError(
                "onset_s needs a start (without one the rollout is on the limit cycle)"
            )
        return self._response(grid, steady, onset)

    def to_arrays(self) -> dict[str, Any]:
        """The fitted DMP as plain arrays and scalars.

        Keys: the :meth:`meta_parameters`, ``kind`` (``"rhythmic"``), ``weights``
        (n_basis, n_dims), ``anchor``, ``start`` (n_dims,), ``period_s``, ``t0``, ``dt``,
        ``n_steps``, ``fit_error``, ``condition_number``.
        """
        check_fitted(self)
        assert self.weights_ is not None
        return {
            "kind": "rhythmic",
            **self.meta_parameters(),
            "weights": self.weights_.copy(),
            "anchor": self.anchor_.copy(),
            "start": self.start_.copy(),
            "period_s": self.period_s_,
            "t0": float(self.t_[0]),
            "tau_demo": float(self.t_[-1] - self.t_[0]),
            "n_steps": len(self.t_),
            "fit_error": self.fit_error_,
            "condition_number": self.condition_number_,
        }

    @classmethod
    def from_arrays(cls, arrays: dict[str, Any]) -> RhythmicDMP:
        """Rebuild a fitted DMP from :meth:`to_arrays` output."""
        try:
            if str(arrays.get("kind", "rhythmic")) != "rhythmic":
                raise InputError(f"not a rhythmic DMP record (kind={arrays['kind']!r})")
            dmp = cls(**cls._meta_from_arrays(arrays))
            weights = np.asarray(arrays["weights"], dtype=float)
            if weights.ndim != 2 or weights.shape[0] != dmp.n_basis:
                raise InputError(f"weights have shape {weights.shape}, expected ({dmp.n_basis}, n)")
            n_dims = weights.shape[1]
            anchor, _ = as_points(arrays["anchor"], n_dims, "anchor")
            start, _ = as_points(arrays["start"], n_dims, "start")
            period = check_positive(arrays["period_s"], "period_s")
            t0 = float(arrays["t0"])
            t = uniform_grid(t0, arrays["tau_demo"], arrays["n_steps"])
        except KeyError as exc:
            raise InputError(f"DMP record is missing the field {exc.args[0]!r}") from None
        dmp.weights_ = weights
        dmp.anchor_ = anchor[0]
        dmp.start_ = start[0]
        dmp.period_s_ = period
        dmp.tau_ = period / (2.0 * np.pi)
        dmp.t_ = t
        dmp.fit_error_ = float(arrays.get("fit_error", np.nan))
        dmp.condition_number_ = float(arrays.get("condition_number", np.nan))
        dmp.n_demos_ = int(arrays.get("n_demos", 1))
        return dmp
