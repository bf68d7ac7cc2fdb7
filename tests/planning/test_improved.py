"""Method dmpbank: never leaves the workspace, keeps the shape, refuses with a reason."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dmpbank.errors import InputError
from dmpbank.evaluation_grid import WORKSPACE_MAX, WORKSPACE_MIN, inside_workspace
from dmpbank.planning import Planner, plan
from dmpbank.planning._improved import max_gain

from .conftest import MemoryDataset, make_clouds

PLANNER = Planner(MemoryDataset(make_clouds()))
point = st.tuples(
    *[st.floats(float(lo), float(hi)) for lo, hi in zip(WORKSPACE_MIN, WORKSPACE_MAX, strict=True)]
)


@settings(max_examples=60, deadline=None)
@given(target=point, start=point, sub=st.sampled_from(["reaching", "moving", "homing"]))
def test_discrete_plans_never_leave_the_workspace(target, start, sub) -> None:
    result = PLANNER.plan("handling-goods", sub, target, start=start, method="dmpbank")
    assert inside_workspace(result.position[None])[0]
    assert np.linalg.norm(result.position[-1] - np.array(target)) < 0.015
    np.testing.assert_allclose(result.position[0], start, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(nail=point)
def test_hammering_plans_never_leave_the_workspace(nail) -> None:
    res = PLANNER.batch("hammering", "hammering", np.array([nail]), np.array([nail]), "dmpbank")
    for g in res.groups:
        assert inside_workspace(g.position).all()
    assert len(res.groups) + len(res.refused) == 1
    for reason in res.refused.values():
        assert "smallest demonstrated" in reason


def test_shape_is_kept_when_the_unconstrained_plan_fits() -> None:
    target = np.array([-0.6, 0.0, 0.25])
    res = PLANNER.batch(
        "handling-goods", "moving", target[None], np.array([-0.5, 0.2, 0.15]), "dmpbank"
    )
    g = res.groups[0]
    assert g.scale is not None and g.shape_deviation is not None
    assert np.all(g.scale == 1.0) and g.shape_deviation[0] == 0.0


def test_lift_flattened_only_on_the_axis_that_needs_it() -> None:
    target = np.array([-0.6, 0.0, 0.5])  # on the top face: the lift must go
    res = PLANNER.batch(
        "handling-goods", "moving", target[None], np.array([-0.5, 0.2, 0.45]), "dmpbank"
    )
    g = res.groups[0]
    assert g.scale is not None and g.scale[0, 2] < 1.0
    assert inside_workspace(g.position).all()


def test_max_gain_closed_form() -> None:
    base = np.zeros((1, 3, 3)) + (WORKSPACE_MIN + WORKSPACE_MAX) / 2
    delta = np.zeros((1, 3, 3))
    delta[0, 1, 2] = 0.5  # centre z 0.25 + a * 0.5 <= 0.5 -> a <= 0.5
    gain = max_gain(base, delta, axis=(1,))
    np.testing.assert_allclose(gain, [[1.0, 1.0, 0.5]], atol=1e-8)


def test_dmpbank_method_refuses_targets_outside_the_workspace() -> None:
    with pytest.raises(InputError, match="only inside the workspace"):
        plan("handling-goods", "moving", [0.0, 0.0, 0.2], dataset=PLANNER)
    with pytest.raises(InputError, match="start"):
        plan("handling-goods", "moving", [-0.6, 0.0, 0.2], start=[0, 0, 0], dataset=PLANNER)


def _feasible(a, q, w, r, max_shift):  # type: ignore[no-untyped-def]
    """Brute force: is there a shift |d_i| <= max_shift keeping a + r q + w d in the box?"""
    lo, hi = WORKSPACE_MIN - 5e-10, WORKSPACE_MAX + 5e-10
    p = a + r * q
    fixed = w <= 1e-9
    if not np.all((p[fixed] >= lo) & (p[fixed] <= hi)):
        return False
    ww = w[~fixed][:, None]
    lower = np.maximum(((lo - p[~fixed]) / ww).max(axis=0), -max_shift)
    upper = np.minimum(((hi - p[~fixed]) / ww).min(axis=0), max_shift)
    return bool(np.all(lower <= upper))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**16), height=st.floats(0.02, 0.6), lateral=st.floats(0.0, 0.3))
def test_amplitude_and_shift_is_the_largest_feasible_one(seed, height, lateral) -> None:
    """Newton's root vs brute force on an amplitude grid (and the shift it returns works)."""
    from dmpbank.planning._improved import fit_amplitude_and_shift

    rng = np.random.default_rng(seed)
    n, m = 120, 6
    t = np.linspace(0, 1, n)
    w = 1 - (1 + 10 * t) * np.exp(-10 * t)  # 0 at the start, like 1 - spring
    nails = rng.uniform(WORKSPACE_MIN + 0.01, WORKSPACE_MAX - 0.01, (m, 3))
    a = nails[:, None, :] + 0 * t[None, :, None]
    phase = 2 * np.pi * 4 * t
    q = np.stack(
        [lateral * np.sin(phase), 0.5 * lateral * np.cos(phase), height * (1 - np.cos(phase))], 1
    )
    q = np.broadcast_to(q, (m, n, 3)) * rng.uniform(0.5, 1.5, (m, 1, 1))
    r, shift = fit_amplitude_and_shift(a, q, w, 0.005)
    for j in range(m):
        if r[j] > 0:
            p = a[j] + r[j] * q[j] + w[:, None] * shift[j]
            assert inside_workspace(p[None])[0]
            assert np.all(np.abs(shift[j]) <= 0.005 + 1e-15)
        grid = np.linspace(0, 1, 401)
        ok = np.array([_feasible(a[j], q[j], w, g, 0.005) for g in grid])
        best = grid[ok].max() if ok.any() else 0.0
        assert best - 1e-9 <= r[j] < best + 1 / 400 + 1e-9, (r[j], best)


def test_rollout_parts_add_up_to_the_rollout() -> None:
    from dmpbank.dmp import DiscreteDMP

    t = np.linspace(0, 1, 70)
    y = np.stack([0.3 * t, 0.1 * np.sin(np.pi * t), 0.2 * np.sin(np.pi * t) ** 2], 1)
    dmp = DiscreteDMP(30).fit(t, y)
    rng = np.random.default_rng(0)
    goals, starts = rng.normal(size=(9, 3)), rng.normal(size=(9, 3))
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    rot *= np.linalg.det(rot)
    shift = rng.normal(size=3)
    spring, forced = dmp.rollout_parts(
        goals, start=starts, derivatives=True, transform=(rot, shift)
    )
    full = dmp.rollout(goals, start=starts, derivatives=True, transform=(rot, shift))
    zero = DiscreteDMP.from_arrays({**dmp.to_arrays(), "weights": np.zeros_like(dmp.weights_)})
    alone = zero.rollout(goals, start=starts, derivatives=True, transform=(rot, shift))
    for s, f, a, z in zip(spring, forced, full, alone, strict=True):
        np.testing.assert_allclose(s + f, a, atol=1e-12)
        np.testing.assert_allclose(s, z, atol=1e-12)  # the spring is the zero-forcing DMP


def test_amplitude_when_rest_does_not_fit_or_nothing_can_shift() -> None:
    from dmpbank.planning._improved import fit_amplitude_and_shift

    n = 20
    w = np.linspace(0, 1, n)
    # at rest the plan pokes 1 mm above the top face; the oscillation pulls it back in
    a = np.zeros((1, n, 3)) + np.array([-0.6, 0.0, 0.0])
    a[0, :, 2] = WORKSPACE_MAX[2] - 0.01
    a[0, 6:, 2] = WORKSPACE_MAX[2] + 0.001
    q = np.zeros((1, n, 3))
    q[0, 6:, 2] = -0.02
    r, shift = fit_amplitude_and_shift(a, q, w, 0.0)
    assert r[0] == 1.0 and inside_workspace((a + r[0] * q)[:, :, :])[0]
    # no sample can be shifted (w = 0): only the per-sample bounds on r apply
    centre = (WORKSPACE_MIN + WORKSPACE_MAX) / 2
    a = np.broadcast_to(centre, (2, 4, 3)).copy()
    q = np.zeros((2, 4, 3))
    q[0, :, 2] = 0.1  # fits at full amplitude
    q[1, :, 2] = 0.5  # z = 0.25 + 0.5 r <= 0.5 -> r = 0.5
    r, shift = fit_amplitude_and_shift(a, q, np.zeros(4), 0.005)
    np.testing.assert_allclose(r, [1.0, 0.5], atol=1e-8)
    np.testing.assert_array_equal(shift, 0.0)
    # nothing fits: the rest plan is outside and the oscillation cannot help
    r, shift = fit_amplitude_and_shift(a + np.array([0.0, 0.0, 1.0]), q, np.zeros(4), 0.005)
    np.testing.assert_array_equal(r, 0.0)
