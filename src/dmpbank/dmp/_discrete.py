"""Discrete DMP (paper Eq. 1-3, Ijspeert et al. 2013), learned from one or more demonstrations."""

from __future__ import annotations

import warnings
from typing import Any, Literal, overload

import numpy as np
from numpy.typing import NDArray

from dmpbank.dmp._base import Primitive
from dmpbank.dmp._basis import GaussianBasis, check_conditioning
from dmpbank.dmp._learn import fit_weights
from dmpbank.dmp._scaling import classic_factors, robust_maps
from dmpbank.dmp._system import (
    GridResponse,
    assemble,
    demo_derivatives,
    grid_plan,
    grid_response,
    is_uniform,
)
from dmpbank.dmp._validate import (
    as_demos,
    as_points,
    as_time,
    as_transform,
    check_fitted,
    uniform_grid,
)
from dmpbank.errors import InputError

__all__ = ["DegenerateDemoWarning", "DiscreteDMP"]

FloatArray = NDArray[np.float64]
Derivatives = tuple[FloatArray, FloatArray, FloatArray]


class DegenerateDemoWarning(UserWarning):
    """A demonstration cannot be represented as the chosen formulation asks (e.g. g = y0)."""


def _coefficients(goals: FloatArray, d_new: FloatArray, maps_t: FloatArray) -> FloatArray:
    n, n_dims = d_new.shape
    # C_j = [g_j; -(g_j - y0_j); M_j^T] (see assemble)
    coef = np.empty((n, 2 + n_dims, n_dims))
    coef[:, 0] = goals
    coef[:, 1] = -d_new
    coef[:, 2:] = maps_t
    return coef


def classic_coefficients(d_demo: FloatArray, goals: FloatArray, starts: FloatArray) -> FloatArray:
    """Superposition coefficients of classic rollouts (paper Eq. 2), many at once.

    Parameters
    ----------
    d_demo : ndarray, shape (n_dims,) or (n, n_dims)
        Demonstrated ``g - y0``: of one DMP, or of each rollout's DMP.
    goals, starts : ndarray, shape (n, n_dims) (or (1, n_dims), broadcast)

    Returns
    -------
    coef : ndarray, shape (n, 2 + n_dims, n_dims)
        ``C_j = [g_j; -(g_j - y0_j); diag(classic_factors)]`` of
        :func:`~dmpbank.dmp._system.assemble`.
    """
    n = max(len(starts), len(goals))
    n_dims = goals.shape[1]
    d_new = np.broadcast_to(goals - starts, (n, n_dims))
    k = classic_factors(d_demo, d_new)  # (n, d)
    return _coefficients(goals, d_new, k[:, :, None] * np.eye(n_dims)[None])


class DiscreteDMP(Primitive):
    """A point-to-point movement primitive.

    Transformation system (paper Eq. 1, Ijspeert et al. 2013 form), in time ``t`` with
    ``tau = t[-1] - t[0]``::

        tau * dz/dt = alpha_z * (beta_z * (g - y) - z) + f(x)
        tau * dy/dt = z
        tau * dx/dt = -alpha_x * x,   x(t0) = 1

    with the forcing ``f(x) = sum_i psi_i(x) w_i / sum_i psi_i(x) * x`` (paper Eq. 2 without the
    ``(g - y0)`` factor) adapted to a new start and goal by ``formulation``: ``"classic"``
    multiplies it by ``(g - y0)`` per dimension (Eq. 2), ``"robust"`` by the map of
    :func:`~dmpbank.dmp._scaling.robust_maps`. Integration is exact for a forcing linear between
    samples (:mod:`dmpbank.dmp._system`), batched over goals.

    Parameters
    ----------
    n_basis : int
        Number of Gaussian kernels.
    formulation : {"robust", "classic"}, optional
        Goal adaptation; ``"robust"`` by default, ``"classic"`` with ``preset="paper"``.
    learner : {"ridge", "lwr"}, optional
        ``"ridge"`` by default, ``"lwr"`` (the paper's) with ``preset="paper"``.
    preset : {None, "paper"}
        ``"paper"``: alpha_z = 20, beta_z = 5, alpha_x = 20/3, sigma = 0.0128 in normalised time,
        LWR, classic. Explicit keywords override the preset.
    alpha_z, beta_z, alpha_x : float, optional
        Gains (20, 5, 20/3 by default).
    sigma : float, optional
        Kernel width in ``width_domain``. Default: the paper's 0.0128 for 50 kernels, scaled by
        ``49 / (n_basis - 1)`` so the overlap of neighbouring kernels is the same for any count.
    centres : {"time", "phase"}, optional
        Domain in which the kernel centres are equally spaced (``"time"``).
    width_domain : {"time", "phase"}, optional
        Domain of ``sigma`` (``"time"``).
    regularization : float
        Relative Tikhonov factor of the ridge learner.
    vertical_axis : int or None
        Vertical axis of 3-D positions for the robust formulation (2, z up); ``None`` for any
        other kind of data (it then uses a plain similarity).
    closed_tol : float
        A demonstration whose ``|g - y0|`` is below this fraction of its extent counts as closed
        (robust formulation: its shape is then kept unscaled).
    oversample : int
        The forcing target is computed from a quintic spline through the samples on a grid this
        many times finer than the demonstration's (see ``demo_derivatives``).
    substeps : int
        Integration steps per output sample (costs once per time grid, not per goal).

    Attributes
    ----------
    weights_ : ndarray, shape (n_basis, n_dims)
        Learned weights.
    start_, goal_ : ndarray, shape (n_dims,)
        Demonstrated start and goal (means over the demonstrations).
    tau_ : float
        Demonstrated duration ``t[-1] - t[0]`` in seconds.
    t_ : ndarray, shape (n_steps,)
        Demonstrated time grid (rollouts default to it).
    fit_error_ : float
        RMS distance between each demonstration and its reproduction (same start and goal), in
        the units of ``y``.
    end_error_ : float
        Largest ``|y(T) - g|`` of those reproductions at the last sample of the grid.
    condition_number_ : float
        Condition number of the regression matrix.
    """

    META = (
        "n_basis",
        "formulation",
        "learner",
        "alpha_z",
        "beta_z",
        "alpha_x",
        "sigma",
        "centres",
        "width_domain",
        "regularization",
        "vertical_axis",
        "closed_tol",
        "oversample",
        "substeps",
    )
    formulation: str
    learner: str
    alpha_z: float
    beta_z: float
    alpha_x: float
    centres: str
    width_domain: str
    regularization: float
    vertical_axis: int | None
    closed_tol: float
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
        centres: Literal["time", "phase"] | None = None,
        width_domain: Literal["time", "phase"] | None = None,
        regularization: float = 1e-10,
        vertical_axis: int | None = 2,
        closed_tol: float = 1e-3,
        oversample: int = 4,
        substeps: int = 4,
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
            centres=centres,
            width_domain=width_domain,
            regularization=regularization,
            vertical_axis=vertical_axis,
            closed_tol=closed_tol,
            oversample=oversample,
            substeps=substeps,
        )
        self.weights_: FloatArray | None = None
        self._cache: dict[bytes, GridResponse] = {}

    # ------------------------------------------------------------------ properties
    @property
    def basis(self) -> GaussianBasis:
        """The kernel set these meta-parameters define."""
        return GaussianBasis(
            self.n_basis,
            self.sigma,
            self.alpha_x,
            centres=self.centres,  # type: ignore[arg-type]
            width_domain=self.width_domain,  # type: ignore[arg-type]
        )

    @property
    def phase_end(self) -> float:
        """Phase at the end of the movement, ``x(T) = exp(-alpha_x)``."""
        return float(np.exp(-self.alpha_x))

    @property
    def n_dims(self) -> int:
        """Number of dimensions of the fitted data."""
        check_fitted(self)
        assert self.weights_ is not None
        return int(self.weights_.shape[1])

    # ------------------------------------------------------------------ learning
    def fit(self, t: Any, y: Any) -> DiscreteDMP:
        """Learn the weights from one or several demonstrations.

        Parameters
        ----------
        t : array_like, shape (n_steps,)
            Strictly increasing sample times in seconds; ``tau = t[-1] - t[0]``.
        y : array_like, shape (n_steps, n_dims) or (n_demos, n_steps, n_dims)
            Demonstrations on the grid ``t``; each starts at its first sample and ends at its
            last (its goal).

        Returns
        -------
        self : DiscreteDMP
        """
        t = as_time(t)
        demos = as_demos(y, len(t))
        n_demos, _, n_dims = demos.shape
        tau = float(t[-1] - t[0])
        starts = demos[:, 0, :]
        goals = demos[:, -1, :]
        start = starts.mean(axis=0)
        goal = goals.mean(axis=0)
        d_ref = goal - start
        extent = float(np.max(np.linalg.norm(demos - starts[:, None, :], axis=2)))
        if self.formulation == "classic" and np.any(d_ref == 0.0):
            warnings.warn(
                f"classic formulation: dimensions {np.flatnonzero(d_ref == 0.0).tolist()} have "
                "g == y0 in the demonstration; their forcing is learned unscaled and will not "
                "follow the goal (use formulation='robust')",
                DegenerateDemoWarning,
                stacklevel=2,
            )

        basis = self.basis
        targets = []
        for i in range(n_demos):
            t_fine, y, dy, ddy = demo_derivatives(t, demos[i], self.oversample)
            f = tau**2 * ddy - self.alpha_z * (self.beta_z * (goals[i] - y) - tau * dy)
            d_i = goals[i] - starts[i]
            if self.formulation == "classic":
                f = f / np.where(d_i == 0.0, 1.0, d_i)
            elif n_demos > 1:
                m = robust_maps(
                    d_i,
                    d_ref[None],
                    vertical_axis=self._vertical(n_dims),
                    extent=extent,
                    closed_tol=self.closed_tol,
                )[0]
                f = f @ m.T
            targets.append(f)
        s_fine = (t_fine - t[0]) / tau
        features = basis.features(s_fine)
        activations = basis.activations(s_fine)
        weights = fit_weights(
            self.learner,
            np.tile(features, (n_demos, 1)),
            np.tile(activations, (n_demos, 1)),
            np.tile(basis.phase(s_fine), n_demos),
            np.concatenate(targets, axis=0),
            self.regularization,
        )
        self.condition_number_ = check_conditioning(features, activations, what=type(self).__name__)
        self.weights_ = weights
        self.start_ = start
        self.goal_ = goal
        self.tau_ = tau
        self.t_ = t.copy()
        self.extent_ = extent
        self.n_demos_ = n_demos
        self._cache = {}
        repro = self.rollout(goals, start=starts)
        err = np.linalg.norm(repro - demos, axis=2)
        self.fit_error_ = float(np.sqrt(np.mean(err**2)))
        self.end_error_ = float(err[:, -1].max())
        return self

    def _vertical(self, n_dims: int) -> int | None:
        return self.vertical_axis if n_dims == 3 else None

    # ------------------------------------------------------------------ rollout
    def _response(self, t: FloatArray) -> GridResponse:
        key = t.tobytes()
        resp = self._cache.get(key)
        if resp is None:
            assert self.weights_ is not None
            s = (t - t[0]) / (t[-1] - t[0])
            if is_uniform(s):  # the usual case: the grid's plan is shared by many records
                plan = grid_plan(self.basis, self.alpha_z, self.beta_z, s.tobytes(), self.substeps)
                resp = plan.response(self.weights_)
            else:
                weights = self.weights_
                basis = self.basis
                resp = grid_response(
                    self.alpha_z,
                    self.beta_z,
                    s,
                    lambda fine: basis.features(fine) @ weights,
                    substeps=self.substeps,
                )
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[key] = resp
        return resp

    @overload
    def rollout(
        self,
        goal: Any,
        start: Any = ...,
        t: Any = ...,
        *,
        derivatives: Literal[False] = ...,
        transform: Any = ...,
    ) -> FloatArray: ...

    @overload
    def rollout(
        self,
        goal: Any,
        start: Any = ...,
        t: Any = ...,
        *,
        derivatives: Literal[True],
        transform: Any = ...,
    ) -> Derivatives: ...

    def rollout(
        self,
        goal: Any,
        start: Any = None,
        t: Any = None,
        *,
        derivatives: bool = False,
        transform: Any = None,
    ) -> FloatArray | Derivatives:
        """Integrate the DMP to one or many goals.

        Parameters
        ----------
        goal : array_like, shape (n_dims,) or (n_goals, n_dims)
            New goal(s).
        start : array_like, shape (n_dims,) or (n_goals, n_dims), optional
            New start(s), broadcast against the goals; the demonstrated start by default.
        t : array_like, shape (n_steps,), optional
            Output time grid; its span is the new ``tau``. The demonstrated grid by default.
        derivatives : bool
            Also return velocity and acceleration.
        transform : (array_like (n_dims, n_dims), array_like (n_dims,)), optional
            An affine map ``y -> R y + p`` applied to the output (e.g. into a robot's frame;
            velocities and accelerations map by ``R``). Goals and starts stay in the DMP's
            frame. Folded into the superposition, so it costs nothing per sample.

        Returns
        -------
        position : ndarray, shape (n_steps, n_dims) or (n_goals, n_steps, n_dims)
            The first sample is the start; the movement starts at rest.
            For several goals, a view of a time-major array (made by one matrix product;
            reductions along time are fast): not C-contiguous, ``np.ascontiguousarray`` it
            where a buffer is needed.
        velocity, acceleration : ndarray, same shape
            Only with ``derivatives=True``.
        """
        resp, coef, tau, single = self._superposition(goal, start, t)
        out = assemble(
            resp,
            coef,
            self.alpha_z,
            self.beta_z,
            tau,
            derivatives,
            as_transform(transform, self.n_dims),
        )
        if not single:
            return out
        if isinstance(out, tuple):
            return out[0][0], out[1][0], out[2][0]
        return out[0]

    def rollout_parts(
        self,
        goal: Any,
        start: Any = None,
        t: Any = None,
        *,
        derivatives: bool = False,
        transform: Any = None,
    ) -> tuple[list[FloatArray], list[FloatArray]]:
        """A rollout split into its spring part and its forced part (their sum is the rollout).

        The spring part is the zero-forcing DMP (the critically damped spring from the start to
        the goal: each dimension moves monotonically); the forced part is what the learned
        forcing adds. Both are linear in the weights; a planner can scale the forced part and
        keep the result between the start and the goal wherever the spring part is.

        Parameters
        ----------
        goal, start, t, transform
            As for :meth:`rollout` (the forced part is a free vector: ``transform`` only turns
            it).
        derivatives : bool
            Also return the parts' velocities and accelerations.

        Returns
        -------
        spring, forced : list of ndarray, each of shape (n_goals, n_steps, n_dims)
            ``[position]``, or ``[position, velocity, acceleration]`` with ``derivatives``.
        """
        resp, coef, tau, _ = self._superposition(goal, start, t)
        n_dims = self.n_dims
        mapped = as_transform(transform, n_dims)
        spring_coef = coef.copy()
        spring_coef[:, 2:] = 0.0
        coef[:, :2] = 0.0
        rot = None if mapped is None else (mapped[0], np.zeros(n_dims))
        parts = []
        for c, tr in ((spring_coef, mapped), (coef, rot)):
            out = assemble(resp, c, self.alpha_z, self.beta_z, tau, derivatives, tr)
            parts.append(list(out) if isinstance(out, tuple) else [out])
        return parts[0], parts[1]

    def _superposition(
        self, goal: Any, start: Any, t: Any
    ) -> tuple[GridResponse, FloatArray, float, bool]:
        """The response on the grid, the coefficients ``C_j`` (see ``assemble``), ``tau``, and
        whether one goal and one start were given."""
        check_fitted(self)
        n_dims = self.n_dims
        goals, single_goal = as_points(goal, n_dims, "goal")
        if start is None:
            starts, single_start = self.start_[None], True
        else:
            starts, single_start = as_points(start, n_dims, "start")
        if len(starts) != len(goals) and 1 not in (len(starts), len(goals)):
            raise InputError(
                f"start has {len(starts)} rows and goal has {len(goals)}; they must broadcast"
            )
        grid = self.t_ if (t is None or t is self.t_) else as_time(t)
        tau = float(grid[-1] - grid[0])
        resp = self._response(grid)
        return resp, self._coefficients(goals, starts), tau, single_goal and single_start

    def _coefficients(self, goals: FloatArray, starts: FloatArray) -> FloatArray:
        """``C_j`` of :func:`~dmpbank.dmp._system.assemble` for validated goals and starts."""
        n_dims = self.n_dims
        d_ref = self.goal_ - self.start_
        if self.formulation == "classic":
            return classic_coefficients(d_ref, goals, starts)
        n = max(len(starts), len(goals))
        d_new = np.broadcast_to(goals - starts, (n, n_dims))
        maps_t = robust_maps(
            d_ref,
            d_new,
            vertical_axis=self._vertical(n_dims),
            extent=self.extent_,
            closed_tol=self.closed_tol,
        ).transpose(0, 2, 1)
        return _coefficients(goals, d_new, maps_t)

    def response(self, t: Any = None) -> GridResponse:
        """The responses on a time grid that every rollout on it superposes (computed once).

        A rollout to goals ``g_j`` from starts ``y0_j`` is ``assemble(response, C_j, ...)``
        (:func:`dmpbank.dmp._system.assemble`) with the coefficients of
        :func:`classic_coefficients` (classic formulation); the tau of that grid is its span.

        Parameters
        ----------
        t : array_like, shape (n_steps,), optional
            The demonstrated grid by default.
        """
        check_fitted(self)
        grid = self.t_ if (t is None or t is self.t_) else as_time(t)
        return self._response(grid)

    # ------------------------------------------------------------------ persistence
    def to_arrays(self) -> dict[str, Any]:
        """The fitted DMP as plain numpy arrays and scalars (for the dataset file).

        Keys: the :meth:`meta_parameters`, ``kind`` (``"discrete"``), ``weights``
        (n_basis, n_dims), ``start``, ``goal`` (n_dims,), ``tau``, ``t0``, ``n_steps``,
        ``t`` (only when the grid is not uniform), ``extent``, ``fit_error``, ``end_error``,
        ``condition_number``.
        """
        check_fitted(self)
        assert self.weights_ is not None
        out: dict[str, Any] = {"kind": "discrete", **self.meta_parameters()}
        steps = np.diff(self.t_)
        out.update(
            weights=self.weights_.copy(),
            start=self.start_.copy(),
            goal=self.goal_.copy(),
            tau=self.tau_,
            t0=float(self.t_[0]),
            n_steps=len(self.t_),
            extent=self.extent_,
            fit_error=self.fit_error_,
            end_error=self.end_error_,
            condition_number=self.condition_number_,
        )
        if not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
            out["t"] = self.t_.copy()
        return out

    @classmethod
    def from_arrays(cls, arrays: dict[str, Any]) -> DiscreteDMP:
        """Rebuild a fitted DMP from :meth:`to_arrays` output."""
        try:
            if str(arrays.get("kind", "discrete")) != "discrete":
                raise InputError(f"not a discrete DMP record (kind={arrays['kind']!r})")
            dmp = cls(**cls._meta_from_arrays(arrays))
            weights = np.asarray(arrays["weights"], dtype=float)
            if weights.ndim != 2 or weights.shape[0] != dmp.n_basis:
                raise InputError(f"weights have shape {weights.shape}, expected ({dmp.n_basis}, n)")
            n_dims = weights.shape[1]
            start, _ = as_points(arrays["start"], n_dims, "start")
            goal, _ = as_points(arrays["goal"], n_dims, "goal")
            if "t" in arrays:
                t = as_time(arrays["t"])
            else:
                t = uniform_grid(arrays["t0"], arrays["tau"], arrays["n_steps"])
        except KeyError as exc:
            raise InputError(f"DMP record is missing the field {exc.args[0]!r}") from None
        dmp.weights_ = weights
        dmp.start_ = start[0]
        dmp.goal_ = goal[0]
        dmp.t_ = t
        dmp.tau_ = float(t[-1] - t[0])
        dmp.extent_ = float(arrays.get("extent", 0.0))
        dmp.fit_error_ = float(arrays.get("fit_error", np.nan))
        dmp.end_error_ = float(arrays.get("end_error", np.nan))
        dmp.condition_number_ = float(arrays.get("condition_number", np.nan))
        dmp.n_demos_ = int(arrays.get("n_demos", 1))
        return dmp
