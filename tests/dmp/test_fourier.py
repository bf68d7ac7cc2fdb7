"""The closed-form rhythmic response: Fourier series of the kernels, harmonics, truncation,
fade-in, the output transform and the shared caches (oracles: direct evaluation, the
integrated path with many substeps, solve_ivp)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from dmpbank.dmp import DiscreteDMP, RhythmicDMP, clear_caches
from dmpbank.dmp._basis import VonMisesBasis
from dmpbank.dmp._system import (
    SERIES_TOL,
    PeriodicResponse,
    grid_response,
    harmonics,
    is_uniform,
    terms_needed,
)
from dmpbank.dmp._validate import uniform_grid
from dmpbank.errors import InputError

ANCHOR = np.array([-0.55, 0.0, 0.25])


def _rhythm(period_s: float = 0.45, n: int = 150) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) / 60.0
    w = 2 * np.pi / period_s
    y = ANCHOR + np.stack(
        [0.01 * np.sin(w * t), 0.004 * np.cos(2 * w * t), 0.06 * (1 - np.cos(w * t)) ** 2], 1
    )
    return t, y


@settings(max_examples=25, deadline=None)
@given(n_basis=st.integers(5, 80), overlap=st.floats(0.3, 1.5))
def test_fourier_series_reproduces_the_features(n_basis: int, overlap: float) -> None:
    basis = VonMisesBasis(n_basis, overlap / n_basis)
    series = basis.fourier()
    assert series is not None and series.shape[1] == n_basis
    phi = np.random.default_rng(n_basis).uniform(-20, 20, 200)
    k = np.arange(len(series))
    values = (np.exp(1j * np.outer(phi, k)) @ series).real
    np.testing.assert_allclose(values, basis.features(phi), atol=1e-13)


def test_fourier_series_refused_for_staircase_kernels() -> None:
    # Eq. 5 read literally (sigma in radians): kernels ten times narrower than their spacing
    assert VonMisesBasis(50, 0.0128, "radians").fourier() is None


def test_harmonics_match_direct_exponentials() -> None:
    for s in (
        np.linspace(0.3, 25.0, 441),
        np.linspace(0, 1, 3),
        np.sort(np.random.default_rng(0).uniform(0, 5, 40)),
    ):
        ref = np.exp(1j * np.outer(s, np.arange(90)))
        np.testing.assert_allclose(harmonics(s, 90), ref, rtol=0, atol=1e-12)
    assert is_uniform(np.linspace(0, 3, 10)) and not is_uniform(np.array([0.0, 1.0, 3.0]))


def test_terms_needed_bounds_the_truncation_error() -> None:
    rng = np.random.default_rng(1)
    coef = (rng.normal(size=(200, 3)) + 1j * rng.normal(size=(200, 3))) * np.exp(
        -0.3 * np.arange(200)
    )[:, None]
    n = terms_needed(coef)
    assert 0 < n < 200
    s = rng.uniform(0, 50, 300)
    rows = np.exp(1j * np.outer(s, np.arange(200)))
    err = np.abs((rows[:, n:] @ coef[n:]).real).max()
    assert err <= SERIES_TOL * np.abs(coef).max(axis=1).sum()
    assert terms_needed(np.zeros((5, 2), dtype=complex)) == 0


@pytest.mark.parametrize("steady", [True, False])
def test_closed_form_agrees_with_the_integrated_response(steady: bool) -> None:
    """Two formulations that must agree: the closed form, and the first-order hold with many
    substeps (plus a warm-up of several periods for the limit cycle)."""
    t, y = _rhythm()
    dmp = RhythmicDMP(40).fit(t, y)
    s = (np.arange(211) / 60.0) / dmp.tau_ * 1.013  # a grid that is not commensurate
    series = dmp.basis.fourier()
    assert series is not None
    exact = PeriodicResponse(dmp.alpha_z, dmp.beta_z, s, series @ dmp.weights_, steady=steady)

    def integrated(substeps: int):  # type: ignore[no-untyped-def]
        return grid_response(
            dmp.alpha_z,
            dmp.beta_z,
            s,
            lambda phi: dmp.basis.features(phi) @ dmp.weights_,
            substeps=substeps,
            warmup=6 * np.pi if steady else 0.0,
        )

    coarse, fine = integrated(16), integrated(64)
    scale = np.abs(fine.forced).max(axis=(0, 2))  # per state component (e, v)
    err = [np.abs(r.forced - exact.forced).max(axis=(0, 2)) / scale for r in (coarse, fine)]
    # The hold converges to the closed form at second order: 4x the substeps, 16x closer.
    assert np.all(err[1] < 1e-5) and np.all(err[1] < err[0] / 10)
    np.testing.assert_allclose(exact.forcing, fine.forcing, atol=1e-12)
    if not steady:  # (with a warm-up the integrated free response starts before s[0])
        np.testing.assert_allclose(exact.free, fine.free, atol=1e-13)
    np.testing.assert_allclose(exact.position_rows[:, 2:], exact.forced[:, 0], atol=1e-15)


def test_rhythmic_derivatives_match_solve_ivp() -> None:
    t, y = _rhythm()
    dmp = RhythmicDMP(30).fit(t, y)
    start = ANCHOR + np.array([0.02, -0.01, 0.03])
    pos, vel, acc = dmp.rollout(t, anchor=ANCHOR, start=start, derivatives=True)
    tau = dmp.tau_

    def rhs(tt: float, z: np.ndarray) -> np.ndarray:
        f = (dmp.basis.features(np.array([tt / tau])) @ dmp.weights_)[0]
        return np.concatenate([z[3:] / tau, (20 * (5 * (ANCHOR - z[:3]) - z[3:]) + f) / tau])

    ref = solve_ivp(
        rhs, (0, t[-1]), np.r_[start, 0, 0, 0], t_eval=t, rtol=1e-12, atol=1e-14, method="DOP853"
    )
    np.testing.assert_allclose(pos, ref.y[:3].T, atol=1e-10)
    np.testing.assert_allclose(vel, ref.y[3:].T / tau, atol=1e-8)
    expected_acc = np.array([rhs(tt, z)[3:] / tau for tt, z in zip(t, ref.y.T, strict=True)])
    np.testing.assert_allclose(acc, expected_acc, atol=1e-6)


@pytest.mark.parametrize("kind", ["discrete", "rhythmic"])
def test_output_transform_is_the_affine_map_of_the_output(kind: str) -> None:
    rng = np.random.default_rng(3)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    shift = rng.normal(size=3)
    if kind == "discrete":
        t = np.linspace(0, 1, 60)
        y = np.stack([t, np.sin(np.pi * t) * 0.2, t**2], 1)
        dmp = DiscreteDMP(20).fit(t, y)
        goals = rng.normal(size=(7, 3))

        def run(**kw):  # type: ignore[no-untyped-def]
            return dmp.rollout(goals, start=np.zeros(3), derivatives=True, **kw)
    else:
        t, y = _rhythm()
        rdmp = RhythmicDMP(30).fit(t, y)
        anchors = ANCHOR + rng.normal(scale=0.05, size=(7, 3))

        def run(**kw):  # type: ignore[no-untyped-def]
            return rdmp.rollout(t, anchor=anchors, start=ANCHOR, derivatives=True, **kw)

    plain = run()
    mapped = run(transform=(rot, shift))
    np.testing.assert_allclose(mapped[0], plain[0] @ rot.T + shift, atol=1e-12)
    for a, b in zip(mapped[1:], plain[1:], strict=True):
        np.testing.assert_allclose(a, b @ rot.T, atol=1e-9)
    with pytest.raises(InputError, match="transform"):
        run(transform=(np.eye(2), shift))
    with pytest.raises(InputError, match="transform"):
        run(transform=(rot, [np.nan, 0, 0]))
    with pytest.raises(InputError, match="pair"):
        run(transform=rot)


def test_results_do_not_depend_on_the_shared_caches() -> None:
    t, y = _rhythm()
    rdmp = RhythmicDMP(30).fit(t, y)
    tt = np.linspace(0, 1, 80)
    ddmp = DiscreteDMP(25).fit(tt, np.stack([tt, tt**2, np.sin(tt)], 1))
    before = rdmp.rollout(t, start=ANCHOR), ddmp.rollout(np.ones(3))
    clear_caches()
    rdmp._cache.clear()
    ddmp._cache.clear()
    after = rdmp.rollout(t, start=ANCHOR), ddmp.rollout(np.ones(3))
    for a, b in zip(before, after, strict=True):
        np.testing.assert_array_equal(a, b)


def test_cached_meta_parameters_are_still_validated() -> None:
    DiscreteDMP(10, alpha_z=25.0)  # valid, now known
    with pytest.raises(InputError, match="alpha_z"):
        DiscreteDMP(10, alpha_z=-1.0)
    with pytest.raises(InputError, match="alpha_z"):
        DiscreteDMP(10, alpha_z=-1.0)  # twice: a failure is never remembered as valid
    a, b = DiscreteDMP(10, alpha_z=25.0), DiscreteDMP(10, alpha_z=25.0)
    assert a.meta_parameters() == b.meta_parameters() and a.alpha_z == 25.0


def test_uniform_grid_checks_its_numbers() -> None:
    np.testing.assert_allclose(uniform_grid(1.0, 2.0, 5), np.linspace(1, 3, 5))
    for bad in [(np.nan, 1.0, 10), (0.0, 0.0, 10), (0.0, -1.0, 10), (0.0, 1.0, 3), (0, 1, 7.5)]:
        with pytest.raises(InputError):
            uniform_grid(*bad)


def test_fade_in_is_integrated_during_the_onset_and_exact_after() -> None:
    """During the onset the faded forcing is integrated as a whole (an early, tiny motion keeps
    its relative accuracy); after it the response decays onto the closed-form cycle."""
    from dmpbank.dmp._system import faded_periodic_response

    t, y = _rhythm()
    dmp = RhythmicDMP(40).fit(t, y)
    s = (np.arange(200) / 60.0) / dmp.tau_
    series = dmp.basis.fourier()
    assert series is not None
    coef = series @ dmp.weights_

    def profile(phi: np.ndarray) -> np.ndarray:
        return dmp.basis.features(phi) @ dmp.weights_

    onset = 2 * np.pi
    faded = faded_periodic_response(
        dmp.alpha_z, dmp.beta_z, s, coef, profile, substeps=8, onset=onset
    )
    integrated = grid_response(dmp.alpha_z, dmp.beta_z, s, profile, substeps=8, onset=onset)
    fine = grid_response(dmp.alpha_z, dmp.beta_z, s, profile, substeps=256, onset=onset)
    during = s <= onset
    np.testing.assert_allclose(faded.forced[during], integrated.forced[during], atol=1e-15)
    np.testing.assert_allclose(faded.free, integrated.free, atol=1e-15)
    early = slice(1, 4)  # the motion is ~1e-6 of its final size: relative accuracy matters
    rel = np.abs(faded.forced[early] - fine.forced[early]) / np.abs(fine.forced[early]).max()
    assert rel.max() < 0.05
    cycle = PeriodicResponse(dmp.alpha_z, dmp.beta_z, s, coef, steady=True)
    late = s > 4 * onset
    np.testing.assert_allclose(faded.forced[late], cycle.forced[late], atol=1e-12)
    np.testing.assert_allclose(faded.forcing[late], cycle.forcing[late], atol=1e-12)
    # an onset longer than the motion: integrated throughout, as grid_response
    whole = faded_periodic_response(
        dmp.alpha_z, dmp.beta_z, s, coef, profile, substeps=8, onset=10 * s[-1]
    )
    long = grid_response(dmp.alpha_z, dmp.beta_z, s, profile, substeps=8, onset=10 * s[-1])
    np.testing.assert_allclose(whole.forced, long.forced, atol=1e-15)


def test_quat_to_rpy_refuses_a_zero_quaternion() -> None:
    from dmpbank.rotations import quat_to_rpy

    with pytest.raises(InputError, match="zero norm"):
        quat_to_rpy(np.zeros((3, 4)))
