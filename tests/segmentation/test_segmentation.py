"""Segmentation from events and from the speed profile, against the recorder's ground truth."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dmpbank.errors import InputError
from dmpbank.protocol import Trial, default_protocol, simulate_trial
from dmpbank.segmentation import Segment, activity, segment, segments_from_events
from dmpbank.tasks import SUBTASKS
from tests.protocol.conftest import measure

RATE_HZ = 60.0


@dataclass
class Event:
    label: str
    time_s: float


def _events(trial: Trial) -> list[Event]:
    return [Event(label, time) for label, time in trial.events]


def _errors(found: list[Segment], trial: Trial) -> list[int]:
    out = []
    for seg, (name, s, e) in zip(found, trial.segments, strict=True):
        assert seg.subtask == name
        out += [abs(seg.start_index - s), abs(seg.end_index - e)]
    return out


@pytest.fixture(scope="module")
def trials() -> list[Trial]:
    """A spread of trials: every task, low and high targets, with and without rests."""
    protocol = default_protocol()
    picked: list[Trial] = []
    for si in (0, 3, 6):
        for task in protocol.tasks:
            for target in (0, 4, 8):
                picked.append(simulate_trial(protocol, si, task, target, 1 + (si + target) % 2))
    no_rest = [
        simulate_trial(protocol, si, task, tid, rep)
        for si in range(8)
        for task in protocol.tasks
        for tid in range(9)
        for rep in (1, 2)
        if (si * 7 + tid) % 5 == 0
    ]
    picked += [t for t in no_rest if not t.has_rests][:9]
    return [t for t in picked if t.reject_reason is None]


def test_from_events_is_the_ground_truth(trials: list[Trial]) -> None:
    for trial in trials:
        m = measure(trial)
        found = segment(m.t, m.wrist_m, trial.task, _events(trial))
        assert [s.source for s in found] == ["events"] * len(found)
        assert _errors(found, trial) == [0] * (2 * len(found))
        assert found[0].start_s == pytest.approx(trial.segments[0][1] / RATE_HZ)


def test_other_event_labels_are_ignored(trials: list[Trial]) -> None:
    trial = trials[0]
    events = [Event("Foot Strike", 0.1), *_events(trial), Event("reaching-start", 99.0)]
    found = segments_from_events(trial.t, trial.task, events)
    assert found is not None and _errors(found, trial) == [0] * 6


def test_incomplete_events_fall_back_to_speed(trials: list[Trial]) -> None:
    trial = trials[1]
    m = measure(trial)
    events = _events(trial)[:-1]  # no homing-end
    assert segments_from_events(m.t, trial.task, events) is None
    found = segment(m.t, m.wrist_m, trial.task, events, quat_wxyz=_quat(m))
    assert {s.source for s in found} == {"speed"}


def _quat(m):  # type: ignore[no-untyped-def]
    return np.roll(m.hand.as_quat(), 1, axis=1)


def test_from_speed_matches_the_ground_truth(trials: list[Trial]) -> None:
    errors: list[int] = []
    no_rest: list[int] = []
    for trial in trials:
        m = measure(trial)
        found = segment(m.t, m.wrist_m, trial.task, quat_wxyz=_quat(m))
        assert [s.subtask for s in found] == list(SUBTASKS[trial.task])
        assert {s.source for s in found} == {"speed"}
        e = _errors(found, trial)
        errors += e
        if not trial.has_rests:
            no_rest += e
    assert len(no_rest) >= 20
    assert np.median(errors) <= 2
    assert np.percentile(errors, 95) <= 6
    assert max(errors) <= 12
    assert np.median(no_rest) <= 2


def test_segments_are_ordered_and_in_range(trials: list[Trial]) -> None:
    for trial in trials[:12]:
        m = measure(trial)
        found = segment(m.t, m.wrist_m, trial.task, quat_wxyz=_quat(m))
        for seg in found:
            assert 0 <= seg.start_index < seg.end_index < trial.n_frames
            assert seg.n_frames == seg.end_index - seg.start_index + 1
            assert seg.start_s == m.t[seg.start_index]
        for a, b in pairwise(found):
            assert a.end_index <= b.start_index


def _min_jerk(p0: np.ndarray, p1: np.ndarray, n: int) -> np.ndarray:
    tau = np.arange(n + 1) / n
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    return p0 + np.outer(s, p1 - p0)


def _sequence(
    goals: list[np.ndarray], durations: list[int], rests: list[int]
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Wrist path of min-jerk movements through ``goals`` with ``rests`` frames between."""
    path = [goals[0][None].repeat(rests[0], axis=0)]
    bounds = []
    frame = rests[0] - 1
    for k in range(1, len(goals)):
        move = _min_jerk(goals[k - 1], goals[k], durations[k - 1])
        path.append(move[1:])
        bounds.append((frame, frame + durations[k - 1]))
        frame += durations[k - 1]
        path.append(goals[k][None].repeat(rests[k], axis=0))
        frame += rests[k]
    return np.concatenate(path), bounds


@settings(max_examples=25, deadline=None)
@given(
    durations=st.lists(st.integers(40, 85), min_size=3, max_size=3),
    rests=st.lists(st.integers(0, 50), min_size=2, max_size=2),
    seed=st.integers(0, 10_000),
)
def test_min_jerk_sequences(durations: list[int], rests: list[int], seed: int) -> None:
    """An analytic oracle: three minimum-jerk movements with or without rests between them."""
    rng = np.random.default_rng(seed)
    goals = [rng.uniform(-0.3, 0.3, 3) for _ in range(3)]
    goals.append(goals[0] + rng.normal(0, 0.01, 3))
    for k in range(1, 4):  # at least 0.2 m apart
        while np.linalg.norm(goals[k] - goals[k - 1]) < 0.2:
            goals[k] = goals[k - 1] + rng.uniform(-0.4, 0.4, 3)
    path, bounds = _sequence(goals, durations, [40, *rests, 40])
    t = np.arange(len(path)) / RATE_HZ
    found = segment(t, path, "handling-goods")
    for seg, (s, e) in zip(found, bounds, strict=True):
        assert abs(seg.start_index - s) <= 3
        assert abs(seg.end_index - e) <= 3


def test_activity_sees_a_rotation_in_place() -> None:
    t = np.arange(120) / RATE_HZ
    angle = 0.5 * (1 - np.cos(2 * np.pi * t))
    quat = np.stack([np.cos(angle / 2), np.sin(angle / 2), 0 * t, 0 * t], axis=1)
    still = np.zeros((120, 3))
    a = activity(t, still, quat, radius_m=0.1)
    expected = 0.1 * np.abs(np.gradient(angle, t))
    np.testing.assert_allclose(a[10:-10], expected[10:-10], atol=0.02)
    assert np.all(activity(t, still) == 0)


@pytest.mark.parametrize(
    ("t", "pos", "task"),
    [
        (np.arange(50) / 60, np.zeros((50, 2)), "handling-goods"),
        (np.arange(50) / 60, np.zeros((49, 3)), "handling-goods"),
        (np.arange(50) / 60, np.full((50, 3), np.nan), "handling-goods"),
        (np.arange(50) / 60, np.zeros((50, 3)), "juggling"),
        (np.zeros(50), np.zeros((50, 3)), "hammering"),
        (np.arange(5) / 60, np.zeros((5, 3)), "hammering"),
    ],
)
def test_bad_input(t: np.ndarray, pos: np.ndarray, task: str) -> None:
    with pytest.raises(InputError):
        segment(t, pos, task)


def test_a_still_trial_has_no_movements() -> None:
    t = np.arange(300) / RATE_HZ
    pos = np.random.default_rng(0).normal(0, 1e-5, (300, 3))
    with pytest.raises(InputError, match="movements"):
        segment(t, pos, "screwing")


def test_bad_quaternions() -> None:
    t = np.arange(60) / RATE_HZ
    with pytest.raises(InputError):
        segment(t, np.zeros((60, 3)), "screwing", quat_wxyz=np.zeros((60, 3)))
