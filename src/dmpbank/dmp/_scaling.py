"""How a learned forcing profile is adapted to a new start and goal.

A discrete DMP learns a forcing profile ``phi(s)`` (shape (n_steps, n_dims)) for a demonstration
that went from ``y0`` to ``g``; a rollout to a new ``(y0', g')`` applies a linear map to it.

``classic`` (the paper's Eq. 2): the per-dimension factor ``(g' - y0') / (g - y0)``. It mirrors a
dimension whose displacement changes sign, erases it when the new displacement is zero, and cannot
be learned at all in a dimension where the demonstration had ``g = y0``.

``robust`` (the default): a matrix ``M`` that takes the demonstrated displacement
``d = g - y0`` exactly to the new one ``d' = g' - y0'`` and otherwise moves the shape rigidly:

* with a vertical axis (3-D positions, ``vertical_axis=2``): a rotation about the vertical axis
  that aligns the horizontal parts of ``d`` and ``d'``, a uniform scale ``|d'| / |d|``, and the
  smallest rank-one correction that makes ``M d = d'`` exactly (zero when ``d`` and ``d'`` have the
  same elevation). A lift perpendicular to ``d`` stays a lift; a reach to the other side is turned
  round, not mirrored; nothing is divided per dimension.
* without one: the scale times the rotation in the plane of ``d`` and ``d'`` that takes one
  direction to the other (a similarity).

Mapping ``d`` exactly onto ``d'`` matters for the end error: the spring-damper has not fully
converged at ``s = 1`` (its free response there is ``11 e^-10 ~ 5e-4`` of the initial error), and
the forcing compensates exactly only for the initial error it was learned with.
If the demonstration is (almost) closed, ``|d|`` below ``closed_tol`` times its extent, there is no
direction to map: the shape is kept as demonstrated (``M = I``). A new start equal to the new goal
gives ``M = 0``: the rollout stays still at the goal.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["classic_factors", "robust_maps"]

FloatArray = NDArray[np.float64]


def classic_factors(d_demo: FloatArray, d_new: FloatArray) -> FloatArray:
    """Per-dimension factors ``(g' - y0')`` of the classic formulation (paper Eq. 2).

    The classic weights are learned on the forcing divided by the demonstrated ``g - y0``, so a
    rollout multiplies the learned profile by the new ``g' - y0'``.

    Parameters
    ----------
    d_demo : ndarray, shape (n_dims,)
        Demonstrated ``g - y0``. A dimension with ``d_demo == 0`` cannot be scaled by Eq. 2; it
        was learned unscaled (with a warning, see :class:`~dmpbank.dmp.DiscreteDMP`) and keeps
        the factor 1, so its shape is replayed as demonstrated whatever the new goal.
    d_new : ndarray, shape (n_goals, n_dims)

    Returns
    -------
    factors : ndarray, shape (n_goals, n_dims)
    """
    out: FloatArray = np.where(d_demo == 0.0, 1.0, d_new)
    return out


def _plane_rotations(a: FloatArray, b: FloatArray) -> FloatArray:
    """Rotations taking unit vector ``a`` (n_dims,) to unit vectors ``b`` (n, n_dims)."""
    n, dim = b.shape
    eye = np.eye(dim)
    if dim == 1:
        return np.where((a[0] * b[:, 0] >= 0)[:, None, None], eye, -eye)
    c = b @ a  # (n,)
    out = np.empty((n, dim, dim))
    opposite = c < -1.0 + 1e-12
    k = ~opposite
    if k.any():
        bk = b[k]
        skew = bk[:, :, None] * a[None, None, :] - a[None, :, None] * bk[:, None, :]
        out[k] = eye + skew + (skew @ skew) / (1.0 + c[k])[:, None, None]
    if opposite.any():
        # Turn by pi in the plane of a and the coordinate axis most orthogonal to it.
        e = np.zeros(dim)
        e[int(np.argmin(np.abs(a)))] = 1.0
        p = e - (e @ a) * a
        p /= np.linalg.norm(p)
        out[opposite] = eye - 2.0 * np.outer(a, a) - 2.0 * np.outer(p, p)
    return out


def robust_maps(
    d_demo: FloatArray,
    d_new: FloatArray,
    *,
    vertical_axis: int | None = 2,
    extent: float = 0.0,
    closed_tol: float = 1e-3,
) -> FloatArray:
    """Maps of the robust formulation, one per new displacement.

    Parameters
    ----------
    d_demo : ndarray, shape (n_dims,)
        Demonstrated displacement ``g - y0``.
    d_new : ndarray, shape (n_goals, n_dims)
        New displacements ``g' - y0'``.
    vertical_axis : int or None
        Index of the vertical axis for 3-D data; ``None`` for the plain similarity.
    extent : float
        Size of the demonstrated motion (largest distance from its start), used with
        ``closed_tol`` to decide that a demonstration is closed.
    closed_tol : float
        Relative threshold below which ``|d_demo|`` counts as zero.

    Returns
    -------
    maps : ndarray, shape (n_goals, n_dims, n_dims)
        ``maps[j] @ d_demo == d_new[j]`` unless the demonstration is closed.
    """
    n, dim = d_new.shape
    norm_demo = float(np.linalg.norm(d_demo))
    if norm_demo <= closed_tol * max(extent, norm_demo, 1e-300) or norm_demo == 0.0:
        same = np.broadcast_to(np.eye(dim), (n, dim, dim)).copy()
        same[np.linalg.norm(d_new, axis=1) == 0.0] = 0.0
        return same
    scale = np.linalg.norm(d_new, axis=1) / norm_demo  # (n,)
    if vertical_axis is not None and dim == 3:
        horiz = [i for i in range(3) if i != vertical_axis]
        hd = d_demo[horiz]
        hn = d_new[:, horiz]
        tol = 1e-9 * norm_demo
        theta = np.arctan2(hn[:, 1], hn[:, 0]) - np.arctan2(hd[1], hd[0])
        ok = (np.linalg.norm(hn, axis=1) > tol) & (np.linalg.norm(hd) > tol)
        theta = np.where(ok, theta, 0.0)
        rot = np.zeros((n, 3, 3))
        ct, st = np.cos(theta), np.sin(theta)
        i, j = horiz
        rot[:, i, i] = ct
        rot[:, i, j] = -st
        rot[:, j, i] = st
        rot[:, j, j] = ct
        rot[:, vertical_axis, vertical_axis] = 1.0
        base = scale[:, None, None] * rot
    else:
        a = d_demo / norm_demo
        nn = np.linalg.norm(d_new, axis=1, keepdims=True)
        b = np.where(nn > 0, d_new / np.where(nn > 0, nn, 1.0), a[None, :])
        base = scale[:, None, None] * _plane_rotations(a, b)
    residual = d_new - base @ d_demo  # (n, dim)
    maps: FloatArray = base + residual[:, :, None] * (d_demo / norm_demo**2)[None, None, :]
    return maps
