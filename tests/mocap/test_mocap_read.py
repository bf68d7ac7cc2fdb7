"""read_c3d: round trips through files written by ezc3d and by an independent test writer."""

from __future__ import annotations

from pathlib import Path

import ezc3d
import numpy as np
import pytest

from dmpbank.errors import InputError
from dmpbank.mocap import Event, read_c3d
from dmpbank.mocap._c3dformat import decode_floats, parse_c3d

from .mocap_c3d_writer import C3DSpec, write_c3d


def _ezc3d_file(
    path: Path,
    points_mm: np.ndarray,
    labels: list[str],
    *,
    rate_hz: float = 60.0,
    units: str = "mm",
    events: list[tuple[str, str, float]] = (),  # type: ignore[assignment]
) -> Path:
    """Write a float-storage C3D with ezc3d (the only storage ezc3d writes)."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = np.array([rate_hz])
    c["parameters"]["POINT"]["LABELS"]["value"] = list(labels)
    n_frames, n_points, _ = points_mm.shape
    data = np.ones((4, n_points, n_frames))
    data[:3] = points_mm.transpose(2, 1, 0)
    c["data"]["points"] = data
    c.add_parameter("POINT", "UNITS", [units])
    for label, context, time_s in events:
        minutes = int(time_s // 60)
        c.add_event([minutes, time_s - 60 * minutes], context, label)
    c.write(str(path))
    return path


@pytest.fixture
def points_mm() -> np.ndarray:
    rng = np.random.default_rng(1)
    return rng.uniform(-2000.0, 2000.0, size=(120, 5, 3))


LABELS = ["C7", "IJ", "RSHO", "LSHO", "RWRR"]


@pytest.mark.parametrize(("units", "factor"), [("mm", 1e-3), ("m", 1.0), ("cm", 1e-2)])
def test_ezc3d_round_trip_units(tmp_path, points_mm, units, factor):
    events = [("reaching-start", "Right", 0.5), ("reaching-end", "Right", 1.25), ("x", "", 61.5)]
    path = _ezc3d_file(tmp_path / "a.c3d", points_mm, LABELS, units=units, events=events)
    rec = read_c3d(path)
    assert rec.labels == LABELS
    assert rec.rate_hz == 60.0
    assert rec.units == units
    assert rec.points.shape == (120, 5, 3)
    np.testing.assert_allclose(rec.points, points_mm * factor, rtol=1e-6)
    assert [e.label for e in rec.events] == ["reaching-start", "reaching-end", "x"]
    assert rec.events[0] == Event("reaching-start", "Right", pytest.approx(0.5))  # type: ignore[arg-type]
    assert rec.events[2].time_s == pytest.approx(61.5, abs=1e-5)
    assert rec.excluded_labels == []


@pytest.mark.parametrize("processor", ["intel", "dec", "mips"])
@pytest.mark.parametrize("integer", [False, True])
def test_writer_round_trip_processors_and_storage(tmp_path, points_mm, processor, integer):
    pts = points_mm.copy()
    pts[10:14, 2] = np.nan  # invalid samples: residual -1
    spec = C3DSpec(
        points_mm=pts,
        labels=LABELS,
        processor=processor,
        integer=integer,
        scale=0.1,
        events=[("hammering-start", "Right", 0.75)],
        n_analog=3,
        analog_per_frame=4,
        first_frame=31,
    )
    path = write_c3d(tmp_path / "w.c3d", spec)
    rec = read_c3d(path)
    # Integer: half a step of 0.1 mm, plus the float32 rounding of the scale itself.
    tolerance = 0.051e-3 if integer else 1e-7
    valid = np.isfinite(pts)
    assert np.array_equal(np.isfinite(rec.points), valid)
    np.testing.assert_allclose(rec.points[valid], pts[valid] * 1e-3, atol=tolerance, rtol=0)
    # Events are relative to the first stored frame (frame 31 here).
    assert rec.first_frame == 31
    assert rec.events[0].time_s == pytest.approx(0.75, abs=1e-5)
    if processor != "mips":  # ezc3d 1.7 refuses MIPS files; compare the rest with it
        ref = ezc3d.c3d(str(path))["data"]["points"][:3].transpose(2, 1, 0) * 1e-3
        np.testing.assert_allclose(rec.points, ref, atol=1e-9, equal_nan=True)


def test_integer_storage_applies_scale(tmp_path):
    pts = np.full((20, 1, 3), 1234.5)
    path = write_c3d(tmp_path / "i.c3d", C3DSpec(pts, ["A"], integer=True, scale=0.5))
    layout = parse_c3d(path)
    assert not layout.is_float and layout.scale == 0.5
    np.testing.assert_allclose(read_c3d(path).points, 1.2345, atol=0.25e-3)


def test_dec_float_conversion_known_values():
    # VAX F: 1.0 is 0x4080 0x0000 (two little-endian words), -2.5 is 0xC120 0x0000.
    raw = bytes([0x80, 0x40, 0x00, 0x00, 0x20, 0xC1, 0x00, 0x00, 0, 0, 0, 0])
    np.testing.assert_array_equal(decode_floats(raw, "dec"), [1.0, -2.5, 0.0])


@pytest.mark.parametrize("how", ["float_frames", "trial_fields"])
def test_more_than_65535_frames(tmp_path, how):
    n = 70_001
    pts = np.zeros((n, 2, 3))
    pts[:, 0, 0] = np.arange(n) * 0.01
    pts[:, 1, 2] = 5.0
    spec = C3DSpec(
        pts,
        ["A", "B"],
        rate_hz=200.0,
        frames_as_float=how == "float_frames",
        trial_fields=how == "trial_fields",
    )
    rec = read_c3d(write_c3d(tmp_path / "long.c3d", spec))
    assert rec.n_frames == n
    assert rec.points[-1, 0, 0] == pytest.approx((n - 1) * 0.01e-3, rel=1e-6)


def test_labels_continued_in_labels2(tmp_path):
    labels = [f"M{i:03d}" for i in range(300)]
    pts = np.tile(np.arange(300, dtype=float)[None, :, None], (5, 1, 3))
    rec = read_c3d(write_c3d(tmp_path / "many.c3d", C3DSpec(pts, labels, labels_chunk=255)))
    assert rec.labels == labels
    np.testing.assert_allclose(rec.points[0, 299], 0.299)


def test_vendor_model_outputs_are_excluded(tmp_path):
    labels = ["RSHO", "LSHO", "RElbowAngles", "RShoulderForce", "RHipMoment", "RKneePower"]
    pts = np.ones((10, len(labels), 3))
    spec = C3DSpec(
        pts,
        labels,
        vendor={
            "ANGLES": ["RElbowAngles"],
            "FORCES": ["RShoulderForce"],
            "MOMENTS": ["RHipMoment"],
            "POWERS": ["RKneePower"],
        },
    )
    rec = read_c3d(write_c3d(tmp_path / "vicon.c3d", spec))
    assert rec.labels == ["RSHO", "LSHO"]
    assert rec.excluded_labels == ["RElbowAngles", "RShoulderForce", "RHipMoment", "RKneePower"]
    assert rec.points.shape == (10, 2, 3)


def test_missing_units_means_mm_and_unknown_units_fail(tmp_path):
    pts = np.full((5, 1, 3), 100.0)
    rec = read_c3d(write_c3d(tmp_path / "nounits.c3d", C3DSpec(pts, ["A"], units=None)))
    np.testing.assert_allclose(rec.points, 0.1)
    with pytest.raises(InputError, match="POINT:UNITS"):
        read_c3d(write_c3d(tmp_path / "furlong.c3d", C3DSpec(pts, ["A"], units="furlong")))


def test_marker_lookup_lists_labels(tmp_path, points_mm):
    rec = read_c3d(_ezc3d_file(tmp_path / "a.c3d", points_mm, LABELS))
    np.testing.assert_allclose(rec.marker("IJ"), points_mm[:, 1] * 1e-3, rtol=1e-6)
    with pytest.raises(InputError, match="C7, IJ, RSHO"):
        rec.marker("RHAN")
    np.testing.assert_allclose(rec.t[:3], [0.0, 1 / 60, 2 / 60])


def test_missing_file_is_input_error(tmp_path):
    with pytest.raises(InputError, match=r"nope\.c3d"):
        read_c3d(tmp_path / "nope.c3d")


def test_header_events_when_there_is_no_event_group(tmp_path):
    pts = np.zeros((100, 1, 3))
    data = bytearray(write_c3d(tmp_path / "h.c3d", C3DSpec(pts, ["A"], first_frame=7)).read_bytes())
    data[300:302] = (2).to_bytes(2, "little")  # word 151: two events
    data[304:312] = np.array([0.5, 1.0], dtype="<f4").tobytes()  # words 153-156: times, s
    data[396:404] = b"HEELTOE "  # words 199-202: 4-character labels
    path = tmp_path / "h.c3d"
    path.write_bytes(bytes(data))
    rec = read_c3d(path)
    # Header times count from frame 1; the file starts at frame 7 (0.1 s at 60 Hz).
    assert [(e.label, e.context) for e in rec.events] == [("HEEL", ""), ("TOE", "")]
    np.testing.assert_allclose([e.time_s for e in rec.events], [0.4, 0.9], atol=1e-6)
