"""DiscreteDMP: reproduction, end error, formulations, batching, persistence, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dmpbank.dmp import DegenerateDemoWarning, DiscreteDMP, IllConditionedWarning
from dmpbank.errors import InputError, NotFittedError

from .conftest import P0, min_jerk, reach_with_lift


def test_min_jerk_reach_with_lift_reproduced(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(50).fit(t, y)
    assert dmp.fit_error_ < 1e-3  # RMSE < 1 mm (it is ~0.002 mm)
    np.testing.assert_allclose(dmp.rollout(dmp.goal_), y, atol=1e-4)
    pos, vel, acc = dmp.rollout(dmp.goal_, derivatives=True)
    np.testing.assert_allclose(vel, np.gradient(y, t, axis=0), atol=2e-3)
    assert np.abs(acc).max() < 10.0
    assert np.allclose(pos[0], P0) and np.allclose(vel[0], 0.0)


def test_end_error_on_the_paper_grid(reach, grid_goals) -> None:
    """<= 0.04 mm at the last sample of the demo's grid, for all 990 goals from p0."""
    t, y = reach
    dmp = DiscreteDMP(50).fit(t, y)
    traj = dmp.rollout(grid_goals, start=P0)
    assert traj.shape == (990, len(t), 3)
    end = np.linalg.norm(traj[:, -1] - grid_goals, axis=1)
    assert end.max() <= 4e-5, f"max end error {end.max() * 1e3:.4f} mm"
    assert np.isclose(dmp.phase_end, np.exp(-20 / 3))


@pytest.mark.parametrize("length_m", [0.3, 0.4, 0.5])
def test_end_error_bound_holds_across_reach_lengths(length_m: float, grid_goals) -> None:
    direction = np.array([-0.3, -0.8, 0.5])
    t, y = reach_with_lift(displacement=tuple(length_m * direction / np.linalg.norm(direction)))
    traj = DiscreteDMP(50).fit(t, y).rollout(grid_goals, start=P0)
    assert np.linalg.norm(traj[:, -1] - grid_goals, axis=1).max() <= 4e-5


def test_several_demonstrations() -> None:
    demos = [
        reach_with_lift(lift_m=lift, displacement=(-0.15, -0.3 + dy, 0.2))
        for lift, dy in ((0.03, 0.0), (0.04, 0.02), (0.05, -0.02))
    ]
    t = demos[0][0]
    y = np.stack([d[1] for d in demos])
    dmp = DiscreteDMP(50).fit(t, y)
    assert dmp.n_demos_ == 3
    # The lifts differ by +-1 cm, so each demonstration is ~5 mm RMS from the learned mean shape.
    s = np.linspace(0, 1, len(t))
    spread = np.sqrt(np.mean((0.01 * np.sin(np.pi * s) ** 2) ** 2) * 2 / 3)
    assert 0.8 * spread < dmp.fit_error_ < 1.25 * spread
    np.testing.assert_allclose(dmp.goal_, y[:, -1].mean(axis=0))
    mean_path = dmp.rollout(dmp.goal_, start=dmp.start_)
    np.testing.assert_allclose(mean_path, y.mean(axis=0), atol=1e-3)


def test_batch_equals_single(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(30).fit(t, y)
    rng = np.random.default_rng(1)
    goals = P0 + rng.uniform(-0.4, 0.4, (7, 3))
    starts = P0 + rng.uniform(-0.1, 0.1, (7, 3))
    batch = dmp.rollout(goals, start=starts)
    for j in range(7):
        np.testing.assert_allclose(batch[j], dmp.rollout(goals[j], start=starts[j]), atol=1e-14)
    one_start = dmp.rollout(goals, start=P0)
    np.testing.assert_allclose(one_start[2], dmp.rollout(goals[2], start=P0), atol=1e-14)
    p, v, a = dmp.rollout(goals, start=starts, derivatives=True)
    assert p.shape == v.shape == a.shape == (7, len(t), 3)


def test_new_time_grid_changes_tau(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(50).fit(t, y)
    slow = np.linspace(0, 2 * t[-1], 2 * len(t))
    traj, vel, _ = dmp.rollout(dmp.goal_, t=slow, derivatives=True)
    assert traj.shape == (len(slow), 3)
    np.testing.assert_allclose(traj[-1], dmp.goal_, atol=1e-5)
    # Twice the duration: the same path at half the speed.
    base_vel = dmp.rollout(dmp.goal_, derivatives=True)[1]
    assert np.isclose(np.abs(vel).max(), np.abs(base_vel).max() / 2, rtol=0.02)


# ------------------------------------------------------------------ robust formulation
def _bump(traj: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Deviation of a path from the straight start->goal line, (n_steps, 3)."""
    s = min_jerk(np.linspace(0, 1, len(traj)))
    return traj - (start + s[:, None] * (goal - start))


def test_robust_keeps_shape_when_demo_has_g_equal_y0_in_a_dimension() -> None:
    t = np.arange(240) / 60
    s = t / t[-1]
    y = P0 + min_jerk(s)[:, None] * np.array([-0.2, 0.0, 0.0])  # y: g == y0 ...
    y[:, 1] += 0.05 * np.sin(np.pi * s) ** 2  # ... with a sideways bulge
    dmp = DiscreteDMP(50).fit(t, y)
    goal = P0 + np.array([-0.2, 0.0, 0.1])
    traj = dmp.rollout(goal, start=P0)
    assert np.all(np.isfinite(traj))
    assert np.linalg.norm(traj[-1] - goal) < 4e-5
    assert np.isclose(np.abs(traj[:, 1] - P0[1]).max(), 0.05, rtol=0.2)  # bulge kept
    with pytest.warns(DegenerateDemoWarning):
        classic = DiscreteDMP(50, formulation="classic").fit(t, y)
    assert np.all(np.isfinite(classic.rollout(goal + np.array([0, 0.1, 0]), start=P0)))


def test_robust_turns_the_shape_round_for_an_opposite_goal() -> None:
    t, y = reach_with_lift(displacement=(-0.3, 0.0, 0.0), lift_m=0.05)
    dmp = DiscreteDMP(50).fit(t, y)
    goal = P0 + np.array([0.3, 0.0, 0.0])
    traj = dmp.rollout(goal, start=P0)
    rot = np.diag([-1.0, -1.0, 1.0])  # pi about the vertical axis
    np.testing.assert_allclose(traj, P0 + (y - P0) @ rot.T, atol=1e-5)
    assert traj[:, 2].max() - P0[2] > 0.045  # the lift is still up
    # classic: x * (g - y0) in the vertical dimension mirrors a lift when g_z - y0_z flips sign
    t, y = reach_with_lift(displacement=(-0.3, 0.0, 0.1), lift_m=0.05)
    with pytest.warns(DegenerateDemoWarning, match="dimensions \\[1\\]"):
        classic = DiscreteDMP(50, formulation="classic").fit(t, y)
    robust = DiscreteDMP(50).fit(t, y)
    down = P0 + np.array([-0.3, 0.0, -0.1])
    assert _bump(classic.rollout(down, start=P0), P0, down)[:, 2].min() < -0.03  # mirrored
    assert _bump(robust.rollout(down, start=P0), P0, down)[:, 2].max() > 0.03  # still a lift


def test_robust_lift_stays_vertical_for_other_directions() -> None:
    t, y = reach_with_lift(displacement=(-0.2, -0.3, 0.0), lift_m=0.06)
    dmp = DiscreteDMP(50).fit(t, y)
    for d in ([0.3, 0.1, 0.0], [0.0, 0.35, 0.0], [-0.1, 0.2, 0.15]):
        goal = P0 + np.array(d)
        bump = _bump(dmp.rollout(goal, start=P0), P0, goal)
        assert bump[:, 2].max() > 0.03, d  # the lift is still upwards
        horizontal = np.linalg.norm(bump[:, :2], axis=1).max()
        assert horizontal < bump[:, 2].max(), d  # and it did not tip over


def test_start_equal_goal_is_still_and_finite(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(50).fit(t, y)
    goal = np.array([-0.6, 0.0, 0.2])
    traj, vel, acc = dmp.rollout(goal, start=goal, derivatives=True)
    assert np.all(np.isfinite(traj))
    np.testing.assert_allclose(traj, np.broadcast_to(goal, traj.shape), atol=1e-15)
    assert np.abs(vel).max() == 0.0 and np.abs(acc).max() == 0.0


def test_classic_reproduces_its_demo_and_scales_per_dimension(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(50, formulation="classic").fit(t, y)
    assert dmp.fit_error_ < 1e-3
    goal = P0 + 2.0 * (y[-1] - P0)
    np.testing.assert_allclose(dmp.rollout(goal, start=P0), P0 + 2.0 * (y - P0), atol=1e-5)


def test_paper_preset_uses_lwr_and_reports_its_error(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(50, preset="paper").fit(t, y)
    assert dmp.learner == "lwr" and dmp.formulation == "classic"
    assert (dmp.alpha_z, dmp.beta_z, dmp.alpha_x, dmp.sigma) == (20.0, 5.0, 20 / 3, 0.0128)
    assert 0 < dmp.end_error_ < 1e-3 and 0 < dmp.fit_error_ < 2e-3
    # an explicit keyword overrides the preset
    assert DiscreteDMP(50, preset="paper", learner="ridge").learner == "ridge"


def test_literal_phase_reading_of_sigma_warns(reach) -> None:
    t, y = reach
    with pytest.warns(IllConditionedWarning):
        DiscreteDMP(50, sigma=0.0128, width_domain="phase", centres="time").fit(t, y)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        DiscreteDMP(50).fit(t, y)


def test_arrays_round_trip(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(40, preset="paper").fit(t, y)
    arrays = dmp.to_arrays()
    assert all(isinstance(v, (np.ndarray, float, int, str)) for v in arrays.values())
    back = DiscreteDMP.from_arrays(arrays)
    goal = np.array([-0.6, -0.1, 0.4])
    # The grid is stored as (t0, tau, n_steps): equal to the demo's up to rounding.
    np.testing.assert_allclose(
        back.rollout(goal, start=P0), dmp.rollout(goal, start=P0), rtol=0, atol=1e-12
    )
    with pytest.raises(InputError, match="weights"):
        DiscreteDMP.from_arrays({k: v for k, v in arrays.items() if k != "weights"})


@pytest.mark.parametrize(
    ("t", "y", "match"),
    [
        (np.arange(10.0), np.full((10, 3), np.nan), "NaN"),
        (np.arange(10.0), np.zeros((9, 3)), "samples"),
        (np.arange(3.0), np.zeros((3, 3)), "at least"),
        (np.zeros(10), np.zeros((10, 3)), "increasing"),
        (np.arange(10.0)[:, None], np.zeros((10, 3)), "1-D"),
        (np.arange(10.0), np.zeros((2, 2, 10, 3)), "n_demos"),
    ],
)
def test_bad_input_is_a_clear_error(t, y, match) -> None:
    with pytest.raises(InputError, match=match):
        DiscreteDMP(10).fit(t, y)


def test_bad_use_is_a_clear_error(reach) -> None:
    with pytest.raises(NotFittedError, match="not fitted"):
        DiscreteDMP().rollout(np.zeros(3))
    t, y = reach
    dmp = DiscreteDMP(10).fit(t, y)
    with pytest.raises(InputError, match="goal"):
        dmp.rollout(np.zeros(2))
    with pytest.raises(InputError, match="NaN"):
        dmp.rollout(np.array([0.0, np.nan, 0.0]))
    with pytest.raises(InputError, match="broadcast"):
        dmp.rollout(np.zeros((3, 3)), start=np.zeros((2, 3)))
    with pytest.raises(InputError, match="preset"):
        DiscreteDMP(preset="nope")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="formulation"):
        DiscreteDMP(formulation="fancy")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="n_basis"):
        DiscreteDMP(1)


_DEMO = reach_with_lift()
_DMP = DiscreteDMP(50).fit(*_DEMO)


@settings(max_examples=60, deadline=None)
@given(
    goal=st.tuples(*[st.floats(-0.35, 0.35)] * 3),
    start=st.tuples(*[st.floats(-0.1, 0.1)] * 3),
)
def test_property_end_error_and_finiteness(goal, start) -> None:
    y0 = P0 + np.array(start)
    g = y0 + np.array(goal)
    traj = _DMP.rollout(g, start=y0)
    assert np.all(np.isfinite(traj))
    assert np.linalg.norm(traj[-1] - g) <= 4e-5
    assert np.allclose(traj[0], y0)
