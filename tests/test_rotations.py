"""Closed-form roll-pitch-yaw conversions against scipy's Rotation (the oracle)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from dmpbank.rotations import qlog, qmul, qnormalize, quat_to_rpy, rpy_to_quat, twist_angle

angles = st.tuples(
    st.floats(-np.pi, np.pi), st.floats(-np.pi / 2, np.pi / 2), st.floats(-np.pi, np.pi)
)


@settings(max_examples=200, deadline=None)
@given(rpy=angles)
def test_rpy_to_quat_matches_scipy(rpy: tuple[float, float, float]) -> None:
    ours = rpy_to_quat(np.array(rpy))
    xyzw = Rotation.from_euler("xyz", rpy).as_quat()
    np.testing.assert_allclose(ours, xyzw[[3, 0, 1, 2]], atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(q=st.tuples(*[st.floats(-1, 1)] * 4).filter(lambda v: np.linalg.norm(v) > 1e-3))
def test_quat_to_rpy_is_the_same_rotation_as_scipy(q: tuple[float, ...]) -> None:
    quat = np.asarray(q)
    rpy = quat_to_rpy(quat, unwrap=False)
    ours = Rotation.from_euler("xyz", rpy).as_matrix()
    ref = Rotation.from_quat(quat[[1, 2, 3, 0]]).as_matrix()
    # roll and yaw are ill-conditioned near pitch = +-90 deg (exactly there, handled apart)
    cos_pitch = max(np.cos(rpy[1]), 1e-4)
    np.testing.assert_allclose(ours, ref, atol=1e-13 / cos_pitch)
    assert -np.pi / 2 <= rpy[1] <= np.pi / 2


def test_gimbal_lock_gives_the_same_rotation() -> None:
    for quat in ([0.0, 1.0, 0.0, 1.0], [1.0, 0.0, 1.0, 0.0], [0.5, 0.5, 0.5, 0.5]):
        q = qnormalize(np.array(quat))
        rpy = quat_to_rpy(q, unwrap=False)
        ref = Rotation.from_quat(q[[1, 2, 3, 0]]).as_matrix()
        np.testing.assert_allclose(Rotation.from_euler("xyz", rpy).as_matrix(), ref, atol=1e-12)


def test_pitch_keeps_its_precision_near_90_degrees() -> None:
    pitch = np.pi / 2 - np.array([1e-3, 1e-6, 1e-9])
    rpy = np.stack([0.3 + 0 * pitch, pitch, -0.2 + 0 * pitch], 1)
    back = quat_to_rpy(rpy_to_quat(rpy), unwrap=False)
    np.testing.assert_allclose(back[:, 1], pitch, rtol=0, atol=1e-15)


def test_unwrap_matches_numpy() -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        rpy = np.cumsum(rng.normal(0, 0.5, (80, 3)), axis=0)
        rpy[:, 1] = np.clip(rpy[:, 1], -1.5, 1.5)
        wrapped = quat_to_rpy(rpy_to_quat(rpy), unwrap=False)
        np.testing.assert_allclose(
            quat_to_rpy(rpy_to_quat(rpy)), np.unwrap(wrapped, axis=-2), atol=1e-12
        )
    stacked = rpy_to_quat(np.cumsum(rng.normal(0, 0.5, (2, 5, 80, 3)), axis=2))
    np.testing.assert_allclose(
        quat_to_rpy(stacked), np.unwrap(quat_to_rpy(stacked, unwrap=False), axis=-2), atol=1e-12
    )


def test_twist_angle_fast_path_matches_the_general_one() -> None:
    rng = np.random.default_rng(2)
    q = qnormalize(rng.normal(size=(300, 4)))
    ref = qnormalize(rng.normal(size=4))
    general = qlog(qmul(ref * np.array([1.0, -1, -1, -1]), q)) @ np.array([0.0, 0.6, 0.8])
    np.testing.assert_allclose(twist_angle(q, ref, (0.0, 3.0, 4.0)), general, atol=1e-14)
    np.testing.assert_allclose(
        twist_angle(q, np.broadcast_to(ref, q.shape)), twist_angle(q, ref), atol=1e-14
    )


def test_qmul_matrix_is_the_left_product() -> None:
    from dmpbank.rotations import qmul_matrix

    rng = np.random.default_rng(6)
    a, b = rng.normal(size=(2, 7, 4))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", qmul_matrix(a), b), qmul(a, b), atol=1e-14)
