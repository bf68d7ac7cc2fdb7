"""Unit quaternions (w, x, y, z) and roll-pitch-yaw angles, vectorised over leading axes.

Conventions (INTERFACES): quaternions are (..., 4) in (w, x, y, z) order; Euler angles are RPY in
radians about fixed axes x, then y, then z (as ROS), unwrapped over time. ``log`` returns the
rotation vector (axis times angle), so ``exp(log(q)) == q`` up to sign and ``log(q)`` is the
angular displacement in radians, without the factor 1/2 some texts keep.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

__all__ = [
    "continuous",
    "qconj",
    "qexp",
    "qlog",
    "qmean",
    "qmul",
    "qnormalize",
    "quat_to_rpy",
    "rpy_to_quat",
    "twist_angle",
]

FloatArray = NDArray[np.float64]


def qnormalize(q: Any) -> FloatArray:
    """Unit quaternions, shape (..., 4)."""
    q = np.asarray(q, dtype=float)
    out: FloatArray = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return out


def qmul(a: Any, b: Any) -> FloatArray:
    """Hamilton product ``a * b``, shapes (..., 4) broadcast."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = aw * bw - ax * bx - ay * by - az * bz
    out[..., 1] = aw * bx + ax * bw + ay * bz - az * by
    out[..., 2] = aw * by - ax * bz + ay * bw + az * bx
    out[..., 3] = aw * bz + ax * by - ay * bx + az * bw
    return out


def qconj(q: Any) -> FloatArray:
    """Conjugate (the inverse of a unit quaternion), shape (..., 4)."""
    out: FloatArray = np.asarray(q, dtype=float) * np.array([1.0, -1.0, -1.0, -1.0])
    return out


def qlog(q: Any) -> FloatArray:
    """Rotation vector (axis * angle, radians) of unit quaternions, (..., 4) -> (..., 3).

    The shorter of the two rotations is returned (``q`` and ``-q`` give the same vector).
    """
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., :1] < 0, -q, q)
    v = q[..., 1:]
    sin_half = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(sin_half, np.clip(q[..., :1], -1.0, 1.0))
    small = sin_half < 1e-12
    factor = np.where(small, 2.0, angle / np.where(small, 1.0, sin_half))
    out: FloatArray = v * factor
    return out


def qexp(r: Any) -> FloatArray:
    """Unit quaternion of rotation vectors, (..., 3) -> (..., 4)."""
    r = np.asarray(r, dtype=float)
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    half = 0.5 * angle
    small = angle < 1e-12
    sinc = np.where(small, 0.5 - angle**2 / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([np.cos(half), r * sinc], axis=-1)


def continuous(q: Any) -> FloatArray:
    """Flip signs along axis 0 (time) so consecutive quaternions are in the same hemisphere.

    Parameters
    ----------
    q : array_like, shape (n_steps, ..., 4)
    """
    q = np.array(q, dtype=float)
    dots = np.sum(q[1:] * q[:-1], axis=-1)
    flips = np.cumprod(np.where(dots < 0, -1.0, 1.0), axis=0)
    q[1:] *= flips[..., None]
    return q


def qmean(q: Any) -> FloatArray:
    """Average orientation (Markley's eigenvector method) of (n, 4) quaternions -> (4,)."""
    q = qnormalize(q).reshape(-1, 4)
    m = q.T @ q
    _, vecs = np.linalg.eigh(m)
    mean: FloatArray = vecs[:, -1]
    return mean if mean[0] >= 0 else -mean


def quat_to_rpy(q: Any, *, unwrap: bool = True) -> FloatArray:
    """Roll-pitch-yaw (fixed x-y-z, radians) of wxyz quaternions, unwrapped in time.

    Parameters
    ----------
    q : array_like, shape (..., n_steps, 4)
        Time is the second-to-last axis.
    unwrap : bool
        Remove the 2 pi jumps along time.

    Returns
    -------
    rpy : ndarray, shape (..., n_steps, 3)
    """
    q = np.asarray(q, dtype=float)
    flat = q.reshape(-1, 4)
    rpy = Rotation.from_quat(flat[:, [1, 2, 3, 0]]).as_euler("xyz").reshape(*q.shape[:-1], 3)
    out: FloatArray = np.unwrap(rpy, axis=-2) if unwrap and rpy.ndim > 1 else rpy
    return out


def rpy_to_quat(rpy: Any) -> FloatArray:
    """Unit wxyz quaternions of roll-pitch-yaw angles (fixed x-y-z), (..., 3) -> (..., 4)."""
    rpy = np.asarray(rpy, dtype=float)
    xyzw = Rotation.from_euler("xyz", rpy.reshape(-1, 3)).as_quat()
    out: FloatArray = xyzw[:, [3, 0, 1, 2]].reshape(*rpy.shape[:-1], 4)
    return out


def twist_angle(q: Any, reference: Any, axis: Any = (1.0, 0.0, 0.0)) -> FloatArray:
    """Rotation about a body axis relative to a reference orientation, radians.

    The component along ``axis`` (body frame) of the rotation vector of
    ``conj(reference) * q``; independent of the frame ``q`` is expressed in.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    reference : array_like, shape (4,) or broadcastable
    axis : array_like, shape (3,)
        Unit axis in the body frame (the tool axis is x for dmpbank's tool frames).

    Returns
    -------
    angle : ndarray, shape (...)
    """
    rel = qlog(qmul(qconj(reference), q))
    out: FloatArray = rel @ (np.asarray(axis, dtype=float) / np.linalg.norm(axis))
    return out
