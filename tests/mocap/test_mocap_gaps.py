"""Gap filling by cubic spline, and rejection of long gaps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dmpbank.mocap import Recording, TrialRejected, fill_gaps, find_gaps


def _smooth_recording(n: int = 600, rate_hz: float = 60.0) -> tuple[Recording, np.ndarray]:
    t = np.arange(n) / rate_hz
    a = np.stack([0.3 * np.sin(2 * np.pi * 0.5 * t), 0.1 * t, 0.2 * np.cos(2 * np.pi * 0.8 * t)], 1)
    b = a + 0.1
    points = np.stack([a, b], axis=1)
    return Recording(Path("gaps.c3d"), ["A", "B"], rate_hz, points.copy()), points


def test_short_interior_gap_is_filled_accurately():
    rec, truth = _smooth_recording()
    rec.points[200:212, 0] = np.nan  # 12 frames = 0.2 s at 60 Hz: the longest fillable
    filled, gaps = fill_gaps(rec, ["A"])
    assert len(gaps) == 1 and gaps[0].filled and gaps[0].n_frames == 12
    assert gaps[0].start_s == pytest.approx(200 / 60) and gaps[0].duration_s == pytest.approx(0.2)
    err = np.abs(filled.points[200:212, 0] - truth[200:212, 0]).max()
    # Cubic interpolation error ~ h**4 * max|d4x/dt4| / 384 ~ 0.5 mm for h = 0.2 s here;
    # far below a straight line across the gap.
    assert err < 0.3e-3
    t = rec.t
    linear = np.stack(
        [np.interp(t[200:212], t[[199, 212]], truth[[199, 212], 0, k]) for k in range(3)], 1
    )
    assert err < np.abs(linear - truth[200:212, 0]).max() / 10
    np.testing.assert_array_equal(filled.points[:200], truth[:200])  # valid samples untouched
    assert np.isnan(rec.points[200, 0]).all()  # the input is not modified


def test_long_gap_rejects_with_reason():
    rec, _ = _smooth_recording()
    rec.points[300:314, 1] = np.nan  # 14 frames = 0.233 s
    with pytest.raises(TrialRejected) as info:
        fill_gaps(rec, ["A", "B"])
    err = info.value
    assert err.label == "B" and err.start_s == pytest.approx(5.0)
    assert err.duration_s == pytest.approx(14 / 60)
    assert "gaps.c3d" in str(err) and "'B'" in str(err) and "t = 5.000 s" in str(err)
    # A marker that is not needed may keep its gap.
    filled, gaps = fill_gaps(rec, ["A"])
    assert gaps == [] and np.isnan(filled.points[300:314, 1]).all()
    # A longer limit accepts it.
    fill_gaps(rec, ["B"], max_gap_s=0.3)


def test_edge_gaps_hold_the_nearest_sample_or_reject():
    rec, truth = _smooth_recording()
    rec.points[:5, 0] = np.nan
    rec.points[-3:, 0] = np.nan
    filled, gaps = fill_gaps(rec, ["A"])
    assert [g.edge for g in gaps] == [True, True]
    np.testing.assert_array_equal(filled.points[:5, 0], np.tile(truth[5, 0], (5, 1)))
    np.testing.assert_array_equal(filled.points[-3:, 0], np.tile(truth[-4, 0], (3, 1)))
    rec.points[:30, 1] = np.nan
    with pytest.raises(TrialRejected, match="at the start"):
        fill_gaps(rec, ["B"])


def test_marker_never_visible_rejects():
    rec, _ = _smooth_recording(n=50)
    rec.points[:, 0] = np.nan
    with pytest.raises(TrialRejected, match="never visible"):
        fill_gaps(rec, ["A"])


def test_find_gaps_lists_runs():
    rec, _ = _smooth_recording(n=100)
    rec.points[[3, 4, 50], 1, 0] = np.nan
    gaps = find_gaps(rec)
    assert [(g.label, g.start_frame, g.n_frames) for g in gaps] == [("B", 3, 2), ("B", 50, 1)]
