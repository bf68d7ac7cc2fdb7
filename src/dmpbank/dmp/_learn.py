"""Learners: pure functions from (settings, data) to weights.

Both fit the model ``f(s) = sum_i phi_i(s) w_i`` column by column, where ``phi`` are the
regression features of a basis (normalised activations times the phase for discrete DMPs, times the
amplitude for rhythmic ones).

* :func:`ridge` is global least squares with a small Tikhonov term (the default learner).
* :func:`lwr` is Schaal's locally weighted regression, the paper's learner: each weight is an
  independent weighted least-squares fit of the target by the phase, weighted by its kernel
  (Ijspeert et al. 2013, Eq. 2.14 there).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["fit_weights", "lwr", "ridge"]

FloatArray = NDArray[np.float64]


def ridge(features: FloatArray, targets: FloatArray, regularization: float = 1e-10) -> FloatArray:
    """Ridge regression of ``targets`` on ``features``.

    Parameters
    ----------
    features : ndarray, shape (n_samples, n_basis)
        Regression matrix.
    targets : ndarray, shape (n_samples, n_dims)
        Forcing targets.
    regularization : float
        Tikhonov factor relative to the mean eigenvalue of ``features.T @ features``.

    Returns
    -------
    weights : ndarray, shape (n_basis, n_dims)
    """
    gram = features.T @ features
    lam = regularization * np.trace(gram) / gram.shape[0]
    gram[np.diag_indices_from(gram)] += lam
    out: FloatArray = np.asarray(np.linalg.solve(gram, features.T @ targets), dtype=float)
    return out


def lwr(activations: FloatArray, regressor: FloatArray, targets: FloatArray) -> FloatArray:
    """Locally weighted regression, one independent fit per kernel.

    ``w_i = sum_k psi_ik s_k f_k / sum_k psi_ik s_k**2``.

    Parameters
    ----------
    activations : ndarray, shape (n_samples, n_basis)
        Unnormalised kernel activations ``psi``.
    regressor : ndarray, shape (n_samples,)
        The per-sample regressor ``s`` (the phase ``x`` for discrete DMPs, the amplitude ``r`` for
        rhythmic ones).
    targets : ndarray, shape (n_samples, n_dims)
        Forcing targets.

    Returns
    -------
    weights : ndarray, shape (n_basis, n_dims)
        A kernel that sees no data (denominator below 1e-300) gets a zero weight.
    """
    num = activations.T @ (regressor[:, None] * targets)
    den = activations.T @ (regressor**2)
    safe = den > 1e-300
    out: FloatArray = np.zeros_like(num, dtype=float)
    out[safe] = num[safe] / den[safe, None]
    return out


def fit_weights(
    learner: str,
    features: FloatArray,
    activations: FloatArray,
    regressor: FloatArray,
    targets: FloatArray,
    regularization: float,
) -> FloatArray:
    """Dispatch to :func:`ridge` or :func:`lwr` (shapes as there)."""
    if learner == "ridge":
        return ridge(features, targets, regularization)
    return lwr(activations, regressor, targets)
