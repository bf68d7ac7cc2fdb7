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
