"""Human kinematics of the simulated trials against published ranges, measured from the markers.

References for the ranges: bell-shaped, single-peaked speed with the peak near mid-movement and
slightly curved paths (Morasso 1981; Flash & Hogan 1985; the paper's Fig. 5A), reach durations
and speeds (0.6-1.5 s, 0.5-1.5 m/s), hammering at 1.5-3 Hz, screwing as a rotation in place.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import find_peaks
from scipy.spatial.transform import Rotation

from dmpbank.markers import TOOL_ROLES
from dmpbank.protocol import Trial, default_protocol, simulate_trial
from dmpbank.tasks import SUBTASKS

from .conftest import Measured

DISCRETE = {
    ("handling-goods", "reaching"),
    ("handling-goods", "homing"),
    ("hammering", "reaching-hammer"),
    ("hammering", "reaching-nail"),
    ("hammering", "releasing-hammer"),
    ("hammering", "homing"),
    ("screwing", "reaching-screwdriver"),
    ("screwing", "reaching-screw"),
    ("screwing", "releasing-screwdriver"),
    ("screwing", "homing"),
}


def _segments(measured: list[Measured], task: str, subtask: str):  # type: ignore[no-untyped-def]
    for m in measured:
        if m.trial.task != task:
            continue
        for name, s, e in m.trial.segments:
            if name == subtask:
                yield m, s, e


def test_reaching_and_homing_are_bell_shaped(measured: list[Measured]) -> None:
    n = 0
    for task, subtask in sorted(DISCRETE):
        for m, s, e in _segments(measured, task, subtask):
            v = m.speed()[s : e + 1]
            duration = (e - s) / m.trial.rate_hz
            assert 0.6 <= duration <= 1.5, (task, subtask, duration)
            assert 0.5 <= v.max() <= 1.5, (task, subtask, v.max())
            peak_at = np.argmax(v) / (e - s)
            assert 0.4 <= peak_at <= 0.6, (task, subtask, peak_at)
            peaks, _ = find_peaks(v, prominence=0.1 * v.max())
            assert len(peaks) == 1, (task, subtask)
            if m.trial.has_rests:  # bell: slow at both ends (the filter blurs a junction)
                assert v[0] < 0.1 * v.max() and v[-1] < 0.1 * v.max()
            n += 1
    assert n > 0.95 * 8 * 9 * 2 * 10


def test_paths_are_slightly_curved(measured: list[Measured]) -> None:
    ratios = []
    for task, subtask in sorted(DISCRETE):
        for m, s, e in _segments(measured, task, subtask):
            p = m.wrist_m[s : e + 1]
            chord = p[-1] - p[0]
            length = np.linalg.norm(chord)
            off = p - p[0]
            perp = off - np.outer(off @ chord / length**2, chord)
            ratios.append(np.linalg.norm(perp, axis=1).max() / length)
    ratios_arr = np.asarray(ratios)
    assert np.all(ratios_arr < 0.15)
    assert np.median(ratios_arr) > 0.02  # curved, not straight lines


def test_moving_lifts_the_load_before_the_goal(measured: list[Measured]) -> None:
    for m, s, e in _segments(measured, "handling-goods", "moving"):
        z = m.wrist_m[s : e + 1, 2]
        goal = m.trial.wrist_m[e, 2]
        top = int(np.argmax(z))
        assert z[top] - goal > 0.025
        assert top < 0.9 * (e - s)
        assert abs(z[-1] - goal) < 0.01
        # the load is lowered onto the goal from above
        assert np.all(z[top:] >= goal - 0.004)


def test_hammering_strikes(measured: list[Measured]) -> None:
    for m, s, e in _segments(measured, "hammering", "hammering"):
        p = m.wrist_m[s : e + 1]
        z = p[:, 2]
        depth = z.max() - z.min()
        lows, _ = find_peaks(-z, prominence=0.4 * depth)
        tops, _ = find_peaks(z, prominence=0.4 * depth)
        n_strikes = len(lows)
        assert 3 <= n_strikes <= 6
        assert n_strikes == m.trial.details["n_strikes"]
        period = np.median(np.diff(lows)) / m.trial.rate_hz if len(lows) > 1 else np.nan
        frequency = 1.0 / period if len(lows) > 1 else n_strikes / ((e - s) / m.trial.rate_hz)
        assert 1.5 <= frequency <= 3.0
        assert len(tops) in (n_strikes - 1, n_strikes, n_strikes + 1)
        ranges = np.ptp(p, axis=0)
        assert ranges[2] > 2 * ranges[0] and ranges[2] > 4 * ranges[1]  # condensed along z
        assert ranges[0] > 0.005  # with smaller oscillations in x
        # the strike's lowest points sit on the nail
        # the strikes' lowest points sit on the nail (the 3 Hz filter lifts them a few mm)
        nail = np.asarray(m.trial.details["nail_m"])
        assert np.all(np.abs(z[lows] - nail[2]) < 0.01)
        raw = m.trial.wrist_m[s : e + 1, 2]
        assert np.all(np.abs(raw[m.trial.details["impact_offsets"]] - nail[2]) < 0.006)
        # the main rotation is about y: from a top to the next impact
        rel = (m.hand[s + lows[0]] * m.hand[s].inv()).as_rotvec()
        assert abs(rel[1]) > 0.8 * np.linalg.norm(rel)
        assert np.linalg.norm(rel) > np.radians(15)


def test_screwing_is_a_rotation_in_place_about_the_tool_axis(measured: list[Measured]) -> None:
    for m, s, e in _segments(measured, "screwing", "screwing"):
        p = m.wrist_m[s : e + 1]
        assert np.linalg.norm(p - p.mean(axis=0), axis=1).max() < 0.005
        hand = m.marker("hand_r")[s : e + 1]
        assert np.ptp(hand, axis=0).max() > 0.01  # the hand marker turns about the axis
        rel = (m.hand[s : e + 1] * m.hand[s].inv()).as_rotvec()
        angle = np.linalg.norm(rel, axis=1)
        assert angle.max() > np.radians(45)
        axis = np.asarray(m.trial.details["tool_axis"])
        turned = angle > np.radians(20)
        cosines = np.abs(rel[turned] @ axis) / angle[turned]
        assert np.all(cosines > 0.97)
        # back and forth: the angle returns near zero between turns
        peaks, _ = find_peaks(angle, prominence=np.radians(30))
        assert len(peaks) == m.trial.details["n_cycles"]


def test_the_wrist_does_not_rotate_while_handling_goods(measured: list[Measured]) -> None:
    for m in measured:
        if m.trial.task != "handling-goods":
            continue
        rel = (m.hand * m.hand[0].inv()).magnitude()
        assert np.median(rel) < np.radians(3)
        assert rel.max() < np.radians(10)


def test_rests_in_most_trials_and_none_in_some(all_trials: list[Trial]) -> None:
    no_rest = [t for t in all_trials if not t.has_rests]
    assert 0.08 <= len(no_rest) / len(all_trials) <= 0.25
    for trial in all_trials:
        seg = trial.segments
        pauses = [seg[k + 1][1] - seg[k][2] for k in range(len(seg) - 1)]
        if trial.has_rests:
            assert min(pauses) >= 0.3 * trial.rate_hz
        else:
            assert max(pauses) == 0
        # still before the first and after the last sub-task
        assert seg[0][1] >= 0.5 * trial.rate_hz
        assert trial.n_frames - 1 - seg[-1][2] >= 0.5 * trial.rate_hz


def test_rests_are_still(measured: list[Measured]) -> None:
    for m in measured[:60]:
        seg = m.trial.segments
        for k in range(len(seg) - 1):
            s, e = seg[k][2] + 6, seg[k + 1][1] - 6
            if e > s:
                assert m.speed()[s:e].max() < 0.05


def test_events_are_the_segments_in_order(all_trials: list[Trial]) -> None:
    for trial in all_trials:
        labels = [label for label, _ in trial.events]
        expected = [f"{name}-{edge}" for name, _, _ in trial.segments for edge in ("start", "end")]
        assert labels == expected
        times = np.array([time for _, time in trial.events])
        assert np.all(np.diff(times) >= 0)
        frames = np.array([[s, e] for _, s, e in trial.segments]).ravel()
        np.testing.assert_allclose(times * trial.rate_hz, frames, atol=1e-9)


def test_measurement_noise_is_half_a_millimetre(all_trials: list[Trial]) -> None:
    stds = []
    for trial in all_trials[:40]:
        acromion = trial.points_mm[:, trial.labels.index("RSHO")]
        ok = ~np.isnan(acromion[:, 0])
        stds.append(np.std(acromion[ok], axis=0))  # the trunk is still
    assert np.mean(stds) == pytest.approx(0.5, abs=0.08)


def test_gaps_short_and_rarely_long(all_trials: list[Trial]) -> None:
    short = [g for t in all_trials for g in t.gaps if g[2] <= 12]
    long = [t for t in all_trials if any(g[2] > 12 for g in t.gaps)]
    assert len(short) > 100
    assert 1 <= len(long) <= 0.08 * len(all_trials)
    for trial in all_trials:
        has_long = any(g[2] > 12 for g in trial.gaps)
        assert (trial.reject_reason is not None) == has_long
        missing = np.isnan(trial.points_mm[..., 0])
        assert missing.sum() == sum(n for _, _, n in trial.gaps) - _overlaps(trial)


def _overlaps(trial: Trial) -> int:
    mask = np.zeros(trial.points_mm.shape[:2], dtype=int)
    for label, s, n in trial.gaps:
        mask[s : s + n, trial.labels.index(label)] += 1
    return int(np.sum(np.maximum(mask - 1, 0)))


def test_hand_is_rigid_and_tools_rigid_in_the_hand(measured: list[Measured]) -> None:
    for m in measured[: 8 * 27 : 5]:
        pairs = [("radial_styloid_r", "ulnar_styloid_r"), ("radial_styloid_r", "hand_r")]
        for a, b in pairs:
            d = np.linalg.norm(m.marker(a) - m.marker(b), axis=1)
            assert np.percentile(np.abs(d - np.median(d)), 90) < 0.0015
        tool = {"hammering": "hammer", "screwing": "screwdriver"}.get(m.trial.task)
        if tool is None:
            continue
        names = [s[0] for s in m.trial.segments]
        g0 = m.trial.segments[0][2]
        g1 = m.trial.segments[names.index(names[3])][2]
        for role in (r for r in TOOL_ROLES if r.startswith(tool)):
            marker = m.marker(role)
            d = np.linalg.norm(marker[g0 : g1 + 1] - m.marker("hand_r")[g0 : g1 + 1], axis=1)
            assert np.percentile(np.abs(d - np.median(d)), 90) < 0.0015
            # lying still on the table before the grasp and after the release
            assert np.ptp(marker[: g0 - 2], axis=0).max() < 0.005
            assert np.ptp(marker[g1 + 2 :], axis=0).max() < 0.005


def test_unused_tool_stays_on_the_table(measured: list[Measured]) -> None:
    for m in measured[:27]:
        if m.trial.task == "hammering":
            continue
        marker = m.marker("hammer_head")
        assert np.ptp(marker, axis=0).max() < 0.005
        assert marker[:, 2].mean() < -0.2  # on the table, below the shoulder


def test_trials_vary_per_repetition(all_trials: list[Trial]) -> None:
    a, b = all_trials[0], all_trials[1]
    assert (a.task, a.target_id, a.repetition, b.repetition) == ("handling-goods", 0, 1, 2)
    assert a.n_frames != b.n_frames or not np.allclose(a.wrist_m, b.wrist_m)


def test_rotation_helper_sanity() -> None:
    r = Rotation.from_euler("y", 0.3)
    assert abs(r.as_rotvec()[1]) == pytest.approx(0.3)


@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    subject=st.integers(0, 7),
    task=st.sampled_from(sorted(SUBTASKS)),
    target=st.integers(0, 8),
    repetition=st.integers(1, 2),
)
def test_any_seed_gives_a_well_formed_trial(
    seed: int, subject: int, task: str, target: int, repetition: int
) -> None:
    trial = simulate_trial(default_protocol(seed=seed), subject, task, target, repetition)
    names = [name for name, _, _ in trial.segments]
    assert names == list(SUBTASKS[task])
    bounds = np.array([[s, e] for _, s, e in trial.segments])
    assert np.all(np.diff(bounds.ravel()) >= 0) and np.all(bounds[:, 1] > bounds[:, 0])
    assert bounds.max() < trial.n_frames
    speed = np.linalg.norm(np.gradient(trial.wrist_m, axis=0), axis=1) * trial.rate_hz
    for name, s, e in trial.segments:
        if (task, name) in DISCRETE:
            assert 0.6 <= (e - s) / trial.rate_hz <= 1.5
            assert 0.5 <= speed[s : e + 1].max() <= 1.5
    if task == "hammering":
        assert 3 <= trial.details["n_strikes"] <= 6
        assert 1.5 <= trial.details["strike_frequency_hz"] <= 3.0
    missing = np.isnan(trial.points_mm)
    assert np.all(missing.any(axis=2) == missing.all(axis=2))  # a point is missing as a whole
    assert missing.mean() < 0.05
