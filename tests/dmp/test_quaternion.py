"""Unit-quaternion DMPs and the rotation helpers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dmpbank.dmp import QuaternionDMP, RhythmicQuaternionDMP
from dmpbank.errors import InputError
from dmpbank.rotations import (
    continuous,
    qconj,
    qexp,
    qlog,
    qmean,
    qmul,
    quat_to_rpy,
    rpy_to_quat,
)

from .conftest import min_jerk

RNG = np.random.default_rng(7)


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(qlog(qmul(a, qconj(b))), axis=-1)


def _turn(n_steps: int = 120, angle: float = 1.2):
    t = np.arange(n_steps) / 60
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    q0 = qexp(np.array([0.2, -0.1, 0.4]))
    s = t / t[-1]
    wobble = 0.1 * np.sin(np.pi * s)[:, None] ** 2 * np.array([1.0, 0.0, 0.0])
    q = qmul(qexp(min_jerk(s)[:, None] * angle * axis + wobble), q0)
    return t, q


def test_rotation_helpers() -> None:
    r = RNG.normal(size=(50, 3))
    r *= (np.pi * 0.99 / np.maximum(np.linalg.norm(r, axis=1), np.pi))[:, None]
    np.testing.assert_allclose(qlog(qexp(r)), r, atol=1e-12)
    q = qexp(r)
    assert _angle(rpy_to_quat(quat_to_rpy(q, unwrap=False)), q).max() < 1e-12
    yaw = np.linspace(0, 4 * np.pi, 200)
    rpy = quat_to_rpy(rpy_to_quat(np.stack([0 * yaw, 0 * yaw, yaw], 1)))
    np.testing.assert_allclose(rpy[:, 2], yaw, atol=1e-9)  # unwrapped over time
    smooth = qexp(np.linspace(0, 3, 100)[:, None] * np.array([0.0, 0.0, 1.0]))
    flipped = smooth.copy()
    flipped[1::3] *= -1
    np.testing.assert_allclose(continuous(flipped), smooth, atol=1e-15)
    m = qmean(np.stack([qexp([0, 0, 0.1]), -qexp([0, 0, -0.1])]))
    np.testing.assert_allclose(m, [1, 0, 0, 0], atol=1e-12)


def test_discrete_quaternion_reproduces_and_reaches_goals() -> None:
    t, q = _turn()
    dmp = QuaternionDMP(50).fit(t, q)
    assert dmp.fit_error_ < 1e-4 and dmp.end_error_ < 1e-5
    goals = qexp(RNG.normal(scale=1.0, size=(30, 3)))
    out = dmp.rollout(goals)
    assert out.shape == (30, len(t), 4)
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-12)
    # The quaternion system is not linear, so the forcing learned for one rotation does not
    # cancel the spring's residual exactly for another: the end error is small, not ~0.
    assert _angle(out[:, -1], goals).max() < 1e-2
    near = qmul(qexp(RNG.normal(scale=0.1, size=(10, 3))), dmp.goal_)
    assert _angle(dmp.rollout(near)[:, -1], near).max() < 1e-3
    np.testing.assert_allclose(out[3], dmp.rollout(goals[3]), atol=1e-12)
    _, omega, domega = dmp.rollout(goals[0], derivatives=True)
    assert omega.shape == domega.shape == (len(t), 3)
    assert np.allclose(omega[0], 0.0)


def test_classic_quaternion_matches_solve_ivp() -> None:
    t, q = _turn(90)
    dmp = QuaternionDMP(30, formulation="classic").fit(t, q)
    goal = qexp(np.array([0.5, -0.4, 1.0]))
    out = dmp.rollout(goal)
    tau = t[-1] - t[0]
    d_new = qlog(qmul(goal, qconj(dmp.start_)))

    def rhs(tt: float, z: np.ndarray) -> np.ndarray:
        qq, eta = z[:4] / np.linalg.norm(z[:4]), z[4:]
        f = (dmp.basis.features(np.array([tt / tau])) @ dmp.weights_)[0] * d_new
        dq = 0.5 * qmul(np.concatenate([[0.0], eta]), qq)
        de = 20 * (5 * qlog(qmul(goal, qconj(qq))) - eta) + f
        return np.concatenate([dq, de]) / tau

    ref = solve_ivp(
        rhs,
        (0, t[-1]),
        np.concatenate([dmp.start_, np.zeros(3)]),
        t_eval=t,
        rtol=1e-11,
        atol=1e-13,
        method="DOP853",
    )
    ref_q = ref.y[:4].T / np.linalg.norm(ref.y[:4].T, axis=1, keepdims=True)
    assert _angle(out, ref_q).max() < 2e-5  # 0.02 mm at a 1 m lever


def test_rhythmic_quaternion_screwing() -> None:
    """Back-and-forth rotation about a fixed tool axis: period, shape, unit norm."""
    period = 0.8
    t = np.arange(int(4.2 * period * 60)) / 60
    axis = np.array([0.0, 0.6, 0.8])
    base = qexp(np.array([0.1, 0.2, 0.3]))
    q = qmul(qexp((0.7 * np.sin(2 * np.pi * t / period))[:, None] * axis), base)
    dmp = RhythmicQuaternionDMP(40).fit(t, q)
    assert abs(dmp.period_s_ - period) < 1e-4
    assert dmp.fit_error_ < 2e-3  # radians
    out = dmp.rollout(np.arange(600) / 60, start=base)
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-12)
    assert _angle(out[0], base) < 1e-12
    steady = dmp.rollout(np.arange(600) / 60)
    assert _angle(out[200:], steady[200:]).max() < 1e-6
    back = RhythmicQuaternionDMP.from_arrays(dmp.to_arrays())
    assert _angle(back.rollout(t), dmp.rollout(t)).max() < 1e-12
    anchors = qexp(RNG.normal(size=(4, 3)))
    assert dmp.rollout(t, anchor=anchors).shape == (4, len(t), 4)


def test_quaternion_bad_input() -> None:
    t, q = _turn()
    with pytest.raises(InputError, match="last axis of 4"):
        QuaternionDMP().fit(t, q[:, :3])
    with pytest.raises(InputError, match="zero quaternion"):
        QuaternionDMP().fit(t, np.zeros_like(q))
    bad = q.copy()
    bad[5, 1] = np.nan
    with pytest.raises(InputError, match="NaN"):
        QuaternionDMP().fit(t, bad)
