"""The pipeline on the synthetic recorder's files: recorder -> C3D -> reader -> pose round trip."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.mocap import TrialRejected, load_trial, read_c3d, read_manifest
from dmpbank.mocap._c3dformat import parse_c3d
from dmpbank.protocol import default_protocol, simulate_trial, synthesize


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    out = tmp_path_factory.mktemp("recorded")
    synthesize(out, n_subjects=1, n_repetitions=2, seed=0, progress=False)
    return out


def test_recorder_files_read_and_pose(demos):
    rows = read_manifest(demos)
    assert len(rows) == 54
    storages = set()
    rejected = set()
    for row in rows:
        rec = read_c3d(row.path)
        assert rec.rate_hz == 60.0 and rec.units == "mm"
        assert set(DEFAULT_MARKER_MAP.values()) <= set(rec.labels) | set(rec.excluded_labels)
        labels = {e.label for e in rec.events}
        assert any(label.endswith("-start") for label in labels)
        assert all(0 <= e.time_s <= rec.n_frames / rec.rate_hz for e in rec.events)
        storages.add(parse_c3d(row.path).is_float)
        try:
            pose = load_trial(row.path, row.task)
        except TrialRejected:
            rejected.add(row.path.relative_to(demos).as_posix())
            continue
        assert np.isfinite(pose.position_m).all() and np.isfinite(pose.quat_wxyz).all()
        # The wrist stays within arm's reach of the right acromion.
        assert np.linalg.norm(pose.position_m, axis=1).max() < 1.0
    assert storages == {True, False}  # both float and scaled-integer files
    truth_path = demos / "truth.json"
    if truth_path.is_file():  # the recorder's ground truth names the trials it made unusable
        trials = json.loads(truth_path.read_text(encoding="utf-8")).get("trials", {})
        expected = {name for name, info in trials.items() if info.get("reject_reason")}
        assert rejected == expected


@pytest.mark.parametrize(
    ("task", "target_id", "repetition"),
    [("handling-goods", 4, 1), ("hammering", 7, 2), ("screwing", 0, 1)],
)
def test_pose_and_events_match_the_ground_truth(demos, task, target_id, repetition):
    """The reader recovers the recorder's events exactly and its wrist to about a millimetre."""
    trial = simulate_trial(default_protocol(n_subjects=1, seed=0), 0, task, target_id, repetition)
    row = next(
        r
        for r in read_manifest(demos)
        if r.task == task and r.target_id == target_id and r.repetition == repetition
    )
    rec = read_c3d(row.path)
    assert [e.label for e in rec.events] == [label for label, _ in trial.events]
    # C3D stores event times as float32: ~1e-6 s at 10 s.
    np.testing.assert_allclose(
        [e.time_s for e in rec.events], [t for _, t in trial.events], atol=1e-5
    )
    np.testing.assert_allclose(rec.points, trial.points_mm / 1000.0, atol=1e-4, equal_nan=True)
    pose = load_trial(row.path, task)
    inner = slice(30, -30)  # away from the filter's edges
    err = np.linalg.norm(pose.position_m[inner] - trial.wrist_m[inner], axis=1)
    assert np.sqrt(np.mean(err**2)) < 2e-3, f"wrist RMSE {np.sqrt(np.mean(err**2)) * 1e3:.2f} mm"
