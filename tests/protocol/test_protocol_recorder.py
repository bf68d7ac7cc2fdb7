"""The synthetic recorder: C3D files, manifest, ground truth, determinism, storage formats."""

from __future__ import annotations

import csv
import hashlib
import json
import struct
from pathlib import Path

import ezc3d
import numpy as np
import pytest

from dmpbank.errors import InputError
from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.protocol import (
    INTEGER_SCALE,
    MANIFEST_COLUMNS,
    SynthesisResult,
    default_protocol,
    simulate_trial,
    synthesize,
    uses_integer_storage,
    write_c3d,
)
from dmpbank.tasks import SUBTASKS


def _manifest(result: SynthesisResult) -> list[dict[str, str]]:
    with result.manifest_path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_manifest_columns_and_rows(small_run: SynthesisResult) -> None:
    with small_run.manifest_path.open(newline="") as fh:
        header = next(csv.reader(fh))
    assert tuple(header) == MANIFEST_COLUMNS
    rows = _manifest(small_run)
    assert len(rows) == small_run.n_files == 2 * 3 * 9 * 1
    assert {r["subject"] for r in rows} == {"S01", "S02"}
    assert {r["task"] for r in rows} == set(SUBTASKS)
    assert {int(r["target_id"]) for r in rows} == set(range(9))
    assert {r["sex"] for r in rows} <= {"M", "F"}
    for r in rows:
        assert (small_run.out_dir / r["file"]).is_file()
        assert not Path(r["file"]).is_absolute()
        xyz = np.array([float(r[c]) for c in ("target_x", "target_y", "target_z")])
        nominal = default_protocol().targets[int(r["target_id"])].position_m
        assert np.linalg.norm(xyz - nominal) < 0.1  # shoulder frame, metres
        assert int(r["repetition"]) == 1


def test_c3d_round_trip(small_run: SynthesisResult) -> None:
    protocol = default_protocol(n_subjects=2, n_repetitions=1)
    scales = set()
    for r in _manifest(small_run)[::4]:
        c3d = ezc3d.c3d(str(small_run.out_dir / r["file"]))
        point = c3d["parameters"]["POINT"]
        assert list(point["LABELS"]["value"]) == list(DEFAULT_MARKER_MAP.values())
        assert point["UNITS"]["value"] == ["mm"]
        assert point["RATE"]["value"][0] == 60.0
        scale = float(point["SCALE"]["value"][0])
        si = int(r["subject"][1:]) - 1
        assert (scale > 0) == uses_integer_storage(si, int(r["repetition"]))
        scales.add(np.sign(scale))
        trial = simulate_trial(protocol, si, r["task"], int(r["target_id"]), 1)
        points = c3d["data"]["points"][:3].transpose(2, 1, 0)
        assert points.shape == trial.points_mm.shape
        np.testing.assert_array_equal(np.isnan(points), np.isnan(trial.points_mm))
        tol = INTEGER_SCALE / 2 + 1e-3 if scale > 0 else 1e-3
        np.testing.assert_allclose(points, trial.points_mm, atol=tol)
        event = c3d["parameters"]["EVENT"]
        labels = list(event["LABELS"]["value"])
        assert labels == [label for label, _ in trial.events]
        assert set(event["CONTEXTS"]["value"]) == {"Right"}
        times = np.asarray(event["TIMES"]["value"])
        assert times.shape == (2, len(labels))
        seconds = times[0] * 60 + times[1]
        np.testing.assert_allclose(seconds, [time for _, time in trial.events], atol=1e-5)
        assert int(event["USED"]["value"][0]) == len(labels)
        residuals = c3d["data"]["meta_points"]["residuals"][0].T
        assert np.all(residuals[np.isnan(points[..., 0])] < 0)
        assert np.all(residuals[~np.isnan(points[..., 0])] >= 0)
    assert scales == {-1.0, 1.0}  # both storage formats across the files


def test_integer_files_hold_int16_records(small_run: SynthesisResult, tmp_path: Path) -> None:
    rows = _manifest(small_run)
    ints = [r for r in rows if uses_integer_storage(int(r["subject"][1:]) - 1, 1)]
    floats = [r for r in rows if r not in ints]
    assert ints and floats
    raw_int = (small_run.out_dir / ints[0]["file"]).read_bytes()
    raw_float = (small_run.out_dir / floats[0]["file"]).read_bytes()
    assert struct.unpack_from("<f", raw_int, 12)[0] == pytest.approx(INTEGER_SCALE)
    assert struct.unpack_from("<f", raw_float, 12)[0] < 0
    (n_points,) = struct.unpack_from("<H", raw_int, 2)
    first, last = struct.unpack_from("<HH", raw_int, 6)
    start = (struct.unpack_from("<H", raw_int, 16)[0] - 1) * 512
    n_frames = last - first + 1
    assert len(raw_int) - start == -(-(n_frames * n_points * 8) // 512) * 512


def test_out_of_range_points_are_invalid_in_integer_storage(tmp_path: Path) -> None:
    points = np.zeros((5, 2, 3)) + 100.0
    points[2, 1] = [4000.0, 0.0, 0.0]  # beyond +-3276.7 mm
    points[3, 0] = np.nan
    path = tmp_path / "range.c3d"
    write_c3d(path, ["A", "B"], points, 60.0, [("x-start", 0.0)], integer=True)
    back = ezc3d.c3d(str(path))["data"]["points"][:3].transpose(2, 1, 0)
    assert np.isnan(back[2, 1]).all() and np.isnan(back[3, 0]).all()
    np.testing.assert_allclose(back[0], 100.0, atol=0.05)


def test_truth_matches_events_and_manifest(small_run: SynthesisResult) -> None:
    truth = json.loads(small_run.truth_path.read_text())
    assert truth["format"] == "dmpbank-synthetic-truth" and truth["version"] == 1
    rows = {r["file"]: r for r in _manifest(small_run)}
    assert set(truth["trials"]) == set(rows)
    for name, entry in truth["trials"].items():
        assert [s["subtask"] for s in entry["segments"]] == list(SUBTASKS[entry["task"]])
        for s in entry["segments"]:
            assert s["start_index"] < s["end_index"] < entry["n_frames"]
        assert entry["storage"] in ("float", "integer")
        assert float(rows[name]["target_x"]) == pytest.approx(entry["target_m"][0], abs=1e-6)


def _digest(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_same_seed_same_bytes(tmp_path: Path) -> None:
    a = synthesize(tmp_path / "a", n_subjects=1, n_repetitions=1, seed=5, progress=False)
    b = synthesize(tmp_path / "b", n_subjects=1, n_repetitions=1, seed=5, progress=False)
    c = synthesize(tmp_path / "c", n_subjects=1, n_repetitions=1, seed=6, progress=False)
    assert a.n_files == 27
    da, db, dc = _digest(a.out_dir), _digest(b.out_dir), _digest(c.out_dir)
    assert da == db
    assert set(da) == set(dc)
    assert all(da[k] != dc[k] for k in da if k.endswith(".c3d"))


def test_small_run_is_a_prefix_of_the_full_protocol(small_run: SynthesisResult) -> None:
    """A trial depends on (seed, subject, task, target, repetition) only."""
    full = default_protocol()
    small = default_protocol(n_subjects=2, n_repetitions=1)
    a = simulate_trial(full, 1, "screwing", 4, 1)
    b = simulate_trial(small, 1, "screwing", 4, 1)
    np.testing.assert_array_equal(a.points_mm, b.points_mm)


def test_bad_arguments(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError):
        synthesize(tmp_path / "file", n_subjects=1, n_repetitions=1, progress=False)
    with pytest.raises(InputError):
        synthesize(tmp_path / "x", n_subjects=0, progress=False)
    with pytest.raises(InputError):
        simulate_trial(default_protocol(), 0, "juggling", 0, 1)
    with pytest.raises(InputError):
        simulate_trial(default_protocol(), 0, "hammering", 9, 1)
    with pytest.raises(InputError):
        write_c3d(tmp_path / "bad.c3d", ["A"], np.zeros((3, 2, 3)), 60.0, [])
