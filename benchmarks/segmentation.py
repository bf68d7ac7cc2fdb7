"""Segmentation benchmark: sub-task boundaries from the wrist speed profile vs the ground truth.

Synthesizes the default protocol (or reads ``--demos DIR``), reads every C3D file with ezc3d,
computes the wrist pose in the shoulder frame from the markers (a small stand-alone pipeline:
short gaps interpolated, 4th-order zero-lag Butterworth at 3 Hz), drops the events and segments
from the speed profile, then compares every boundary with the ground truth in ``truth.json``.
Prints one JSON document::

    python benchmarks/segmentation.py [--demos DIR] [--subjects 8] [--repetitions 2] [--seed 0]
                                      [--pipeline self|mocap]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import ezc3d
import numpy as np
from numpy.typing import NDArray
from scipy.signal import butter, sosfiltfilt
from scipy.spatial.transform import Rotation

from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.protocol import synthesize
from dmpbank.segmentation import segment

FloatArray = NDArray[np.float64]
MAX_GAP_S = 0.2


def read_points(path: Path) -> tuple[float, list[str], FloatArray]:
    """Rate (Hz), labels and points (n_frames, n_markers, 3) in metres, NaN where invalid."""
    c3d = ezc3d.c3d(str(path))
    rate = float(c3d["parameters"]["POINT"]["RATE"]["value"][0])
    labels = list(c3d["parameters"]["POINT"]["LABELS"]["value"])
    units = c3d["parameters"]["POINT"]["UNITS"]["value"][0].strip().lower()
    scale = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}[units]
    points = np.asarray(c3d["data"]["points"][:3].transpose(2, 1, 0), dtype=float) * scale
    return rate, labels, points


def fill_gaps(x: FloatArray, max_frames: int) -> FloatArray | None:
    """Linear interpolation over NaN runs of at most ``max_frames``; None if a longer run."""
    x = x.copy()
    for j in range(x.shape[1]):
        bad = np.isnan(x[:, j, 0])
        if not bad.any():
            continue
        edges = np.flatnonzero(np.diff(np.r_[0, bad.astype(int), 0]))
        for s, e in zip(edges[::2], edges[1::2], strict=True):
            if e - s > max_frames or s == 0 or e == len(x):
                return None
        good = np.flatnonzero(~bad)
        for k in range(3):
            x[bad, j, k] = np.interp(np.flatnonzero(bad), good, x[good, j, k])
    return x


def wrist_pose(labels: list[str], points: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Wrist centre (n, 3) and hand quaternion wxyz (n, 4) in the shoulder frame."""
    m = {role: points[:, labels.index(label)] for role, label in DEFAULT_MARKER_MAP.items()}
    origin = m["acromion_r"]
    y = m["acromion_l"] - origin
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    fwd = m["jugular"] - m["c7"]
    x = fwd - np.sum(fwd * y, axis=1, keepdims=True) * y
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    z = np.cross(x, y)
    frame = np.stack([x, y, z], axis=2)  # columns: shoulder axes in the lab

    def to_shoulder(p: FloatArray) -> FloatArray:
        return np.einsum("nji,nj->ni", frame, p - origin)

    roles = ("radial_styloid_r", "ulnar_styloid_r", "hand_r")
    radial, ulnar, hand = (to_shoulder(m[r]) for r in roles)
    wrist = 0.5 * (radial + ulnar)
    e2 = radial - ulnar
    e2 /= np.linalg.norm(e2, axis=1, keepdims=True)
    e1 = hand - wrist
    e1 -= np.sum(e1 * e2, axis=1, keepdims=True) * e2
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e3 = np.cross(e1, e2)
    quat = np.roll(Rotation.from_matrix(np.stack([e1, e2, e3], axis=2)).as_quat(), 1, axis=1)
    # one hemisphere along the trial, so that the quaternion can be low-passed
    flips = np.cumprod(np.where(np.sum(quat[1:] * quat[:-1], axis=1) < 0, -1.0, 1.0))
    quat[1:] *= flips[:, None]
    return wrist, quat


def low_pass(x: FloatArray, rate_hz: float, cutoff_hz: float = 3.0) -> FloatArray:
    """4th-order zero-lag Butterworth (2nd order forward and backward, Winter's correction)."""
    corrected = cutoff_hz / (np.sqrt(2.0) - 1.0) ** 0.25
    sos = butter(2, corrected, fs=rate_hz, output="sos")
    return np.asarray(sosfiltfilt(sos, x, axis=0), dtype=float)


def pose_self(path: Path) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """This script's own small pipeline; None for a trial with a long gap."""
    rate, labels, points = read_points(path)
    filled = fill_gaps(points, round(MAX_GAP_S * rate))
    if filled is None:
        return None
    wrist, quat = wrist_pose(labels, filled)
    t = np.arange(len(wrist)) / rate
    return t, low_pass(wrist, rate), low_pass(quat, rate)


def pose_mocap(path: Path, task: str) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """dmpbank.mocap's pipeline (read, fill gaps, filter, pose); None for a rejected trial."""
    from dmpbank.mocap import TrialRejected, load_trial

    try:
        pose = load_trial(path, task)
    except TrialRejected:
        return None
    return pose.t, pose.position_m, pose.quat_wxyz


def run(demos: Path, pipeline: str = "self") -> dict[str, Any]:
    truth = json.loads((demos / "truth.json").read_text())
    errors: list[int] = []
    per_task: dict[str, list[int]] = {}
    no_rest_errors: list[int] = []
    n_rejected = n_trials = n_failed = 0
    started = time.perf_counter()
    for name, entry in truth["trials"].items():
        path = demos / name
        posed = pose_self(path) if pipeline == "self" else pose_mocap(path, entry["task"])
        if posed is None:
            n_rejected += 1
            continue
        n_trials += 1
        t, wrist, quat = posed
        try:
            found = segment(t, wrist, entry["task"], quat_wxyz=quat)
        except ValueError:
            n_failed += 1
            continue
        for seg, ref in zip(found, entry["segments"], strict=True):
            for a, b in ((seg.start_index, ref["start_index"]), (seg.end_index, ref["end_index"])):
                err = abs(a - b)
                errors.append(err)
                per_task.setdefault(entry["task"], []).append(err)
                if not entry["has_rests"]:
                    no_rest_errors.append(err)
    seconds = time.perf_counter() - started
    e = np.asarray(errors, dtype=float)

    def stats(v: list[int]) -> dict[str, float]:
        a = np.asarray(v, dtype=float)
        return {
            "n_boundaries": int(a.size),
            "median_frames": float(np.median(a)),
            "p95_frames": float(np.percentile(a, 95)),
            "max_frames": float(a.max()),
        }

    expected = sum(e["reject_reason"] is not None for e in truth["trials"].values())
    return {
        "pipeline": pipeline,
        "n_trials_segmented": n_trials,
        "n_trials_expected_rejects": expected,
        "n_trials_rejected_gaps": n_rejected,
        "n_trials_failed": n_failed,
        "n_boundaries": int(e.size),
        "median_boundary_error_frames": float(np.median(e)),
        "p95_boundary_error_frames": float(np.percentile(e, 95)),
        "max_boundary_error_frames": float(e.max()),
        "within_2_frames_percent": float(np.mean(e <= 2) * 100),
        "per_task": {task: stats(v) for task, v in per_task.items()},
        "trials_without_rests": stats(no_rest_errors) if no_rest_errors else None,
        "seconds_read_pose_filter_segment": seconds,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demos", type=Path, help="a synthesized demos folder (with truth.json)")
    parser.add_argument("--subjects", type=int, default=8)
    parser.add_argument("--repetitions", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--pipeline",
        choices=("self", "mocap"),
        default="self",
        help="wrist pose from this script's small pipeline or from dmpbank.mocap.load_trial",
    )
    args = parser.parse_args(argv)
    if args.demos is not None:
        result = run(args.demos, args.pipeline)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            synth = synthesize(tmp, args.subjects, args.repetitions, args.seed, progress=False)
            result = run(Path(tmp), args.pipeline)
            result["seconds_synthesize"] = synth.seconds
            result["n_files"] = synth.n_files
    json.dump(result, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
