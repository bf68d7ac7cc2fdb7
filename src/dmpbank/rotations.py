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

from dmpbank.errors import InputError

__all__ = [
    "continuous",
    "qconj",
    "qexp",
    "qlog",
    "qmean",
    "qmul",
    "qmul_matrix",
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


def qmul_matrix(a: Any) -> FloatArray:
    """Left-multiplication matrices: ``qmul(a, b) == qmul_matrix(a) @ b``, (..., 4) -> (..., 4, 4).

    Turns many products by the same quaternion into one matrix product.
    """
    a = np.asarray(a, dtype=float)
    w, x, y, z = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    rows = [(w, -x, -y, -z), (x, w, -z, y), (y, z, w, -x), (z, -y, x, w)]
    out: FloatArray = np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)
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

    In closed form from the rotation matrix ``R = Rz(yaw) Ry(pitch) Rx(roll)``:
    ``roll = atan2(R21, R22)``, ``pitch = atan2(-R20, hypot(R00, R10))``,
    ``yaw = atan2(R10, R00)``, with the entries written homogeneously in ``q`` (no need to be
    normalised). The ``atan2`` / ``hypot`` form keeps full precision near pitch = +-90 deg,
    where an arcsine would lose half the digits; at exactly +-90 deg only roll - yaw (or roll +
    yaw) is defined and the split is arbitrary.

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
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r00 = w * w + x * x - y * y - z * z
    r10 = 2.0 * (x * y + w * z)
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = w * w - x * x - y * y + z * z
    norm2 = w * w + x * x + y * y + z * z
    if not np.all(norm2 > 1e-24):
        raise InputError("quat_to_rpy: a quaternion of (near) zero norm has no orientation")
    cos_pitch = np.hypot(r00, r10)
    rpy = np.stack(
        [np.arctan2(r21, r22), np.arctan2(-r20, cos_pitch), np.arctan2(r10, r00)], axis=-1
    )
    locked = cos_pitch <= 1e-9 * norm2
    if np.any(locked):  # pitch = +-90 deg: yaw = 0 and roll takes the whole turn (as scipy)
        r11 = (w * w - x * x + y * y - z * z)[locked]
        r12 = 2.0 * (y * z - w * x)[locked]
        rpy[locked, 0] = np.arctan2(-r12, r11)
        rpy[locked, 2] = 0.0
    if not (unwrap and rpy.ndim > 1 and rpy.shape[-2] > 1):
        return rpy
    # As np.unwrap along time (each jump larger than pi removed by whole turns), in three
    # array operations.
    turns = np.round(np.diff(rpy, axis=-2) / (2.0 * np.pi))
    rpy[..., 1:, :] -= (2.0 * np.pi) * np.cumsum(turns, axis=-2)
    return rpy


def rpy_to_quat(rpy: Any) -> FloatArray:
    """Unit wxyz quaternions of roll-pitch-yaw angles (fixed x-y-z), (..., 3) -> (..., 4).

    ``q = qz(yaw) * qy(pitch) * qx(roll)`` in closed form.
    """
    half = 0.5 * np.asarray(rpy, dtype=float)
    c, s = np.cos(half), np.sin(half)
    cr, cp, cy = c[..., 0], c[..., 1], c[..., 2]
    sr, sp, sy = s[..., 0], s[..., 1], s[..., 2]
    crcp, srsp, srcp, crsp = cr * cp, sr * sp, sr * cp, cr * sp  # each used twice
    out = np.empty((*half.shape[:-1], 4))
    out[..., 0] = crcp * cy + srsp * sy
    out[..., 1] = srcp * cy - crsp * sy
    out[..., 2] = crsp * cy + srcp * sy
    out[..., 3] = crcp * sy - srsp * cy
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
    ref = np.asarray(reference, dtype=float)
    q = np.asarray(q, dtype=float)
    if ref.shape == (4,):
        rel = qlog(q @ qmul_matrix(qconj(ref)).T)  # conj(ref) * q as one matrix product
    else:
        rel = qlog(qmul(qconj(ref), q))
    out: FloatArray = rel @ (np.asarray(axis, dtype=float) / np.linalg.norm(axis))
    return out
