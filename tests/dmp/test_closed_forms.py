"""Hand-written closed forms of the system against the general-purpose computations they replace."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from dmpbank.dmp import RhythmicQuaternionDMP, limit_cycles
from dmpbank.dmp._basis import GaussianBasis, _softmax_rows
from dmpbank.dmp._quaternion import LimitCycles
from dmpbank.dmp._system import (
    PeriodicResponse,
    _hold_filters,
    _system_matrix,
    foh_step,
    free_response,
    free_response_position,
)
from dmpbank.rotations import qexp

GAINS = [(25.0, 6.25), (20.0, 5.0), (25.0, 4.0), (10.0, 6.0)]  # critical, over-, under-damped


@pytest.mark.parametrize("alpha_z,beta_z", GAINS)
@pytest.mark.parametrize("h", [1e-3, 0.01, 0.3])
def test_foh_step_is_the_general_formula(alpha_z: float, beta_z: float, h: float) -> None:
    phi, g0, g1 = foh_step.__wrapped__(alpha_z, beta_z, h)
    a = _system_matrix(alpha_z, beta_z)
    b, eye = np.array([0.0, 1.0]), np.eye(2)
    np.testing.assert_allclose(phi, expm(a * h), rtol=1e-13, atol=1e-15)
    j0 = np.linalg.solve(a, (phi - eye) @ b)
    j1 = h * j0 - np.linalg.solve(a, h * phi - np.linalg.solve(a, phi - eye)) @ b
    np.testing.assert_allclose(g1, j1 / h, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(g0, j0 - j1 / h, rtol=1e-12, atol=1e-16)


@pytest.mark.parametrize("alpha_z,beta_z", GAINS)
def test_hold_filters_are_the_characteristic_polynomial(alpha_z: float, beta_z: float) -> None:
    phi, g0, g1 = foh_step.__wrapped__(alpha_z, beta_z, 0.02)
    nums, den = _hold_filters(phi, g0, g1)
    np.testing.assert_allclose(den, [1.0, -np.trace(phi), np.linalg.det(phi)], rtol=1e-14)
    # numerator i of X_i(z) = adj(zI - phi) (g0 + g1 z) / det: check at a few z
    for z in (0.3, -1.7, 2.5):
        want = np.linalg.solve(z * np.eye(2) - phi, g0 + g1 * z) * np.polyval(den, z)
        got = [np.polyval(num, z) for num in nums]
        np.testing.assert_allclose(got, want, rtol=1e-12)


@pytest.mark.parametrize("alpha_z,beta_z", GAINS)
def test_free_response_position_is_the_first_row(alpha_z: float, beta_z: float) -> None:
    s = np.linspace(0.3, 7.0, 157)
    np.testing.assert_array_equal(
        free_response_position(alpha_z, beta_z, s), free_response(alpha_z, beta_z, s)[:, 0, :]
    )


def test_state_at_phase_zero_is_the_general_sum() -> None:
    rng = np.random.default_rng(2)
    series = rng.normal(size=(111, 3)) + 1j * rng.normal(size=(111, 3))
    series[0] = series[0].real
    resp = PeriodicResponse(25.0, 6.25, np.linspace(0, 9, 50), series, steady=False)
    rot = np.exp(1j * np.arange(111) * 0.0)
    want = np.stack([(rot @ resp._e_hat).real, (rot @ resp._v_hat).real])
    np.testing.assert_allclose(resp.state_at(0.0), want, rtol=1e-13, atol=1e-15)
    # and the position rows of a rollout from rest hold no-one else's numbers
    assert not resp.position_rows.flags.writeable


@pytest.mark.parametrize("centres", ["time", "phase"])
@pytest.mark.parametrize("width_domain", ["time", "phase"])
def test_gaussian_features_are_the_softmax(centres: str, width_domain: str) -> None:
    basis = GaussianBasis(30, 0.03, 6.0, centres=centres, width_domain=width_domain)  # type: ignore[arg-type]
    for n in (2, 17, 229, 501):
        s = np.linspace(0.0, 1.0, n)
        want = _softmax_rows(basis.log_activations(s)) * basis.phase(s)[:, None]
        np.testing.assert_array_equal(basis.features(s), want)


def test_limit_cycles_solved_twice_are_two_calls() -> None:
    t = np.arange(200) / 60
    dmps = []
    for period, size in ((0.8, 0.7), (0.55, 0.4), (1.1, 0.9)):
        q = qexp((size * np.sin(2 * np.pi * t / period))[:, None] * np.array([1.0, 0.2, 0.0]))
        dmps.append(RhythmicQuaternionDMP(25).fit(t, q, period_s=period))
    problem = LimitCycles(dmps)
    for amplitudes in (None, [1.3, 0.7, 1.0]):
        for got, want in zip(
            problem.solve(amplitudes), limit_cycles(dmps, amplitudes=amplitudes), strict=True
        ):
            np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("steady", [True, False])
def test_prefetched_responses_are_the_responses(steady: bool) -> None:
    from dmpbank.dmp import RhythmicDMP
    from dmpbank.dmp._rhythmic import prefetch_responses

    rng = np.random.default_rng(5)
    t = np.arange(180) / 60
    dmps, again = [], []
    for i in range(6):
        period = float(rng.uniform(0.4, 0.9))
        y = np.stack([np.sin(2 * np.pi * t / period + k) * (0.02 + 0.01 * k) for k in range(3)], 1)
        kwargs = {"width_domain": "radians"} if i == 5 else {}  # no short series: left alone
        fitted = RhythmicDMP(30, **kwargs).fit(t[: 120 + 10 * i], y[: 120 + 10 * i], period)
        dmps.append(RhythmicDMP.from_arrays(fitted.to_arrays()))  # two copies of one record
        again.append(RhythmicDMP.from_arrays(fitted.to_arrays()))
    prefetch_responses(again, steady=steady)
    for d, e in zip(dmps, again, strict=True):
        a, b = d.response(steady=steady), e.response(steady=steady)
        np.testing.assert_array_equal(a.position_rows, b.position_rows)
        assert not b.position_rows.flags.writeable
    assert len(again[5]._cache) == 1  # computed by response() itself
