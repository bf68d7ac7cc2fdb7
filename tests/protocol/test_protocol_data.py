"""The protocol as data: subjects, shelf, targets, tasks, reach."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dmpbank.errors import InputError
from dmpbank.protocol import (
    Protocol,
    Trial,
    anthropometry_from_stature,
    default_protocol,
    elbow_flexion_deg,
)
from dmpbank.tasks import SUBTASKS


def test_subjects_follow_the_paper(protocol: Protocol) -> None:
    subjects = protocol.subjects
    assert len(subjects) == 8
    assert [s.sex for s in subjects].count("F") == 1
    ages = np.array([s.age_years for s in subjects], dtype=float)
    assert ages.mean() == pytest.approx(27, abs=0.5)
    assert ages.std(ddof=1) == pytest.approx(4, abs=0.5)
    assert len({s.id for s in subjects}) == 8
    statures = [s.anthropometry.stature_m for s in subjects]
    assert len(set(statures)) == 8  # the anthropometric model varies per subject


def test_protocol_sizes(protocol: Protocol) -> None:
    assert protocol.rate_hz == 60.0
    assert protocol.n_repetitions == 2
    assert protocol.tasks == dict(SUBTASKS)
    assert sum(len(v) for v in protocol.tasks.values()) == 13
    assert protocol.n_trials == 432


def test_targets_on_the_shelf_sector(protocol: Protocol) -> None:
    shelf = protocol.shelf
    assert shelf.level_heights_m == (0.0, 0.19, 0.38)
    assert shelf.sector_rad == pytest.approx(np.pi / 3)
    assert len(protocol.targets) == 9
    for i, target in enumerate(protocol.targets):
        assert target.id == i
        assert target.level == i // 3
        assert target.azimuth_rad == pytest.approx([0.0, np.pi / 6, -np.pi / 6][i % 3])
        x, y, z = target.position_m
        assert z == shelf.level_heights_m[target.level]
        assert np.hypot(x - shelf.apex_forward_m, y) == pytest.approx(shelf.radius_m)
    # +pi/6 is to the left (towards the midline), -pi/6 to the right
    assert protocol.targets[1].position_m[1] > 0 > protocol.targets[2].position_m[1]


def test_anthropometry_ratios() -> None:
    a = anthropometry_from_stature(1.80)
    assert a.upper_arm_m == pytest.approx(0.186 * 1.80)
    assert a.forearm_m == pytest.approx(0.146 * 1.80)
    assert a.arm_m == pytest.approx(0.332 * 1.80)
    varied = anthropometry_from_stature(1.80, np.random.default_rng(3))
    assert varied.upper_arm_m != a.upper_arm_m
    assert varied.upper_arm_m == pytest.approx(a.upper_arm_m, rel=0.07)


@pytest.mark.parametrize("stature", [0.5, 3.0, float("nan")])
def test_implausible_stature_is_an_input_error(stature: float) -> None:
    with pytest.raises(InputError):
        anthropometry_from_stature(stature)


@pytest.mark.parametrize(
    "kwargs", [{"n_subjects": 0}, {"n_repetitions": 0}, {"seed": -1}, {"n_subjects": 1.5}]
)
def test_bad_protocol_sizes(kwargs: dict[str, float]) -> None:
    with pytest.raises(InputError):
        default_protocol(**kwargs)  # type: ignore[arg-type]


def test_subjects_do_not_depend_on_the_protocol_size() -> None:
    assert default_protocol(n_subjects=2).subjects == default_protocol().subjects[:2]
    assert default_protocol(seed=1).subjects != default_protocol().subjects


def test_more_subjects_than_the_paper() -> None:
    p = default_protocol(n_subjects=12)
    assert len(p.subjects) == 12
    assert all(18 <= s.age_years <= 45 for s in p.subjects)


def test_every_target_is_within_comfortable_reach(
    protocol: Protocol, all_trials: list[Trial]
) -> None:
    """Elbow flexed 25-140 deg at every trial's target (never locked, never cramped)."""
    for trial in all_trials:
        anth = protocol.subjects[trial.subject_index].anthropometry
        flexion = float(elbow_flexion_deg(anth, trial.target_m))
        assert 25.0 <= flexion <= 140.0, (trial.subject_index, trial.task, trial.target_id)
        nominal = np.asarray(protocol.targets[trial.target_id].position_m)
        # the subject's stance (and a step closer for high work) moves the target a little
        assert np.linalg.norm(trial.target_m - nominal) < 0.1


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    stature=st.floats(1.60, 1.90),
    target=st.integers(0, 8),
)
def test_nominal_targets_reachable_for_any_subject(seed: int, stature: float, target: int) -> None:
    p = default_protocol(n_subjects=1, seed=seed)
    anth = anthropometry_from_stature(stature, np.random.default_rng(seed))
    flexion = float(elbow_flexion_deg(anth, np.asarray(p.targets[target].position_m)))
    assert 10.0 <= flexion <= 145.0
