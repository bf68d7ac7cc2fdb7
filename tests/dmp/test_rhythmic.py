"""RhythmicDMP and period estimation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dmpbank.dmp import RhythmicDMP, estimate_period
from dmpbank.dmp._system import grid_response
from dmpbank.errors import InputError

ANCHOR = np.array([-0.55, 0.0, 0.25])


def hammer_like(period_s: float = 0.45, n_periods: float = 5.3, rate_hz: float = 60.0):
    """Three harmonics, condensed along z: (t (n,), y (n, 3))."""
    t = np.arange(int(n_periods * period_s * rate_hz)) / rate_hz
    w = 2 * np.pi / period_s
    y = ANCHOR + np.stack(
        [
            0.010 * np.sin(w * t) + 0.004 * np.sin(2 * w * t + 0.3),
            0.006 * np.cos(w * t),
            0.050 * np.sin(w * t) + 0.020 * np.cos(2 * w * t) + 0.008 * np.sin(3 * w * t + 1),
        ],
        axis=1,
    )
    return t, y


@pytest.mark.parametrize("period_s", [0.35, 0.45, 0.66, 1.2])
def test_period_and_signal_recovered(period_s: float) -> None:
    t, y = hammer_like(period_s)
    assert abs(estimate_period(t, y) - period_s) < 1e-5 * period_s
    dmp = RhythmicDMP(50).fit(t, y)
    assert abs(dmp.period_s_ - period_s) < 1e-5 * period_s
    assert dmp.fit_error_ < 2e-4  # < 0.2 mm RMS on the limit cycle
    np.testing.assert_allclose(dmp.anchor_, ANCHOR, atol=2e-3)


def test_paper_preset_reports_its_fit_error() -> None:
    t, y = hammer_like()
    dmp = RhythmicDMP(50, preset="paper").fit(t, y)
    assert dmp.learner == "lwr" and dmp.sigma == 0.0128
    assert np.isclose(dmp.basis.h, 1 / (2 * (2 * np.pi * 0.0128) ** 2))
    assert 0 < dmp.fit_error_ < 0.01


def test_rollout_from_a_start_converges_to_the_limit_cycle() -> None:
    t, y = hammer_like()
    dmp = RhythmicDMP(50).fit(t, y)
    long_t = np.arange(600) / 60.0  # 10 s, ~22 periods
    start = ANCHOR + np.array([0.05, -0.03, 0.1])
    from_start = dmp.rollout(long_t, start=start)
    steady = dmp.rollout(long_t)
    np.testing.assert_allclose(from_start[0], start)
    n_period = int(np.ceil(dmp.period_s_ * 60))
    np.testing.assert_allclose(from_start[3 * n_period :], steady[3 * n_period :], atol=1e-9)
    # The limit cycle is periodic
    grid = np.arange(0, 6 * dmp.period_s_, dmp.period_s_ / 40)
    cycle = dmp.rollout(grid)
    np.testing.assert_allclose(cycle[:40], cycle[40:80], atol=1e-9)


def test_rollout_matches_solve_ivp() -> None:
    t, y = hammer_like()
    dmp = RhythmicDMP(30).fit(t, y)
    start = ANCHOR + 0.02
    out = dmp.rollout(t, start=start)
    tau = dmp.tau_

    def rhs(tt: float, z: np.ndarray) -> np.ndarray:
        f = (dmp.basis.features(np.array([(tt - t[0]) / tau])) @ dmp.weights_)[0]
        return np.concatenate([z[3:] / tau, (20 * (5 * (ANCHOR - z[:3]) - z[3:]) + f) / tau])

    ref = solve_ivp(
        rhs,
        (t[0], t[-1]),
        np.concatenate([start, np.zeros(3)]),
        t_eval=t,
        rtol=1e-11,
        atol=1e-13,
        method="DOP853",
    )
    # The fitted anchor is within 2 mm of ANCHOR; roll out about the true one for the oracle.
    out = dmp.rollout(t, anchor=ANCHOR, start=start)
    # The closed form (Fourier series of the forcing through the frequency response) is exact:
    # what is left is the oracle's own tolerance.
    assert np.abs(ref.y[:3].T - out).max() < 1e-9
    # The integrated path (first-order hold, used for a fade-in or when the kernels have no
    # short Fourier series) stays within 0.02 mm, from rest into a fast rhythm.
    integrated = grid_response(
        dmp.alpha_z,
        dmp.beta_z,
        (t - t[0]) / tau,
        lambda phi: dmp.basis.features(phi) @ dmp.weights_,
        substeps=dmp.substeps,
    )
    e = integrated.free[:, 0, :1] * (start - ANCHOR) + integrated.forced[:, 0, :]
    assert np.abs(ref.y[:3].T - (ANCHOR + e)).max() < 2e-5


def test_anchor_amplitude_and_batch() -> None:
    t, y = hammer_like()
    dmp = RhythmicDMP(40).fit(t, y)
    base = dmp.rollout(t)
    shifted = dmp.rollout(t, anchor=dmp.anchor_ + np.array([0.1, 0.0, -0.1]))
    np.testing.assert_allclose(
        shifted - base, np.broadcast_to([0.1, 0.0, -0.1], base.shape), atol=1e-12
    )
    double = dmp.rollout(t, amplitude=2.0)
    np.testing.assert_allclose(double - dmp.anchor_, 2 * (base - dmp.anchor_), atol=1e-12)
    anchors = dmp.anchor_ + np.random.default_rng(0).uniform(-0.2, 0.2, (5, 3))
    batch, vel, acc = dmp.rollout(t, anchor=anchors, derivatives=True)
    assert batch.shape == vel.shape == acc.shape == (5, len(t), 3)
    for j in range(5):
        np.testing.assert_allclose(batch[j], dmp.rollout(t, anchor=anchors[j]), atol=1e-14)
    fine_t = np.linspace(t[0], t[-1], 16 * (len(t) - 1) + 1)
    fine = dmp.rollout(fine_t, anchor=anchors[0])
    ref_vel = np.gradient(fine, fine_t, axis=0)[::16]
    np.testing.assert_allclose(vel[0][1:-1], ref_vel[1:-1], atol=2e-3)


def test_arrays_round_trip_and_errors() -> None:
    t, y = hammer_like()
    dmp = RhythmicDMP(30).fit(t, y)
    back = RhythmicDMP.from_arrays(dmp.to_arrays())
    np.testing.assert_allclose(back.rollout(t), dmp.rollout(t), atol=1e-12)
    with pytest.raises(InputError, match=r"periodicity|peak"):
        estimate_period(t, np.linspace(0, 1, len(t))[:, None] ** 2)
    with pytest.raises(InputError, match="period_s"):
        RhythmicDMP().fit(t, y, period_s=-1.0)
    with pytest.raises(InputError, match="amplitude"):
        dmp.rollout(t, amplitude=float("nan"))
    with pytest.raises(InputError, match="anchor"):
        dmp.rollout(t, anchor=np.zeros(2))


def test_onset_fades_in_from_rest_and_matches_solve_ivp() -> None:
    """The fade-in is the DMP with a moving attractor and an enveloped forcing (oracle)."""
    t, y = hammer_like()
    dmp = RhythmicDMP(30).fit(t, y)
    start = ANCHOR + np.array([0.01, -0.01, -0.04])
    onset = dmp.period_s_
    pos, vel, acc = dmp.rollout(t, anchor=ANCHOR, start=start, onset_s=onset, derivatives=True)
    tau = dmp.tau_

    def envelope(tt: float) -> float:
        x = min(max(tt / onset, 0.0), 1.0)
        return x**3 * (10 - 15 * x + 6 * x**2)

    def rhs(tt: float, z: np.ndarray) -> np.ndarray:
        m = envelope(tt - t[0])
        f = m * (dmp.basis.features(np.array([(tt - t[0]) / tau])) @ dmp.weights_)[0]
        goal = start + m * (ANCHOR - start)
        return np.concatenate([z[3:] / tau, (20 * (5 * (goal - z[:3]) - z[3:]) + f) / tau])

    ref = solve_ivp(
        rhs,
        (t[0], t[-1]),
        np.concatenate([start, np.zeros(3)]),
        t_eval=t,
        rtol=1e-11,
        atol=1e-13,
        method="DOP853",
    )
    assert np.abs(ref.y[:3].T - pos).max() < 2e-5
    np.testing.assert_allclose(vel[0], 0.0, atol=1e-12)
    # the acceleration starts at zero too (no jump) and the end is on the limit cycle
    assert np.linalg.norm(acc[0]) < 1e-6
    steady = dmp.rollout(t, anchor=ANCHOR)
    n = int(4 * onset * 60)
    # only the faded part is integrated: its error dies out with the spring
    np.testing.assert_allclose(pos[n:], steady[n:], atol=1e-12)
    with pytest.raises(InputError, match="needs a start"):
        dmp.rollout(t, onset_s=0.5)
