"""The pipeline on the synthetic recorder's files (skipped until the recorder is exported)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.mocap import TrialRejected, load_trial, read_c3d, read_manifest
from dmpbank.mocap._c3dformat import parse_c3d

protocol = pytest.importorskip("dmpbank.protocol")
synthesize = getattr(protocol, "synthesize", None)
if synthesize is None:  # pragma: no cover - until dmpbank.protocol exports it
    pytest.skip("dmpbank.protocol.synthesize is not available", allow_module_level=True)


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    out = tmp_path_factory.mktemp("recorded")
    assert synthesize is not None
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
