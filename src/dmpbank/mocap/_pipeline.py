"""The whole per-trial pipeline (read -> fill gaps -> filter -> pose) and the demos manifest."""

from __future__ import annotations

import csv
import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dmpbank.errors import InputError
from dmpbank.manifest import MANIFEST_COLUMNS, MANIFEST_NAME
from dmpbank.mocap._filter import lowpass
from dmpbank.mocap._gaps import Gap, TrialRejected, fill_gaps
from dmpbank.mocap._markermap import resolve_labels
from dmpbank.mocap._pose import WristPose, pose_roles, wrist_pose
from dmpbank.mocap._recording import Recording, read_c3d
from dmpbank.tasks import check_ids

__all__ = ["MANIFEST_COLUMNS", "ManifestRow", "load_trial", "prepare_recording", "read_manifest"]


@dataclass(frozen=True)
class ManifestRow:
    """One trial of a demos folder's ``manifest.csv``.

    Attributes
    ----------
    path : Path
        The C3D file (the ``file`` column resolved against the folder).
    subject : str
    sex : str
    task : str
    target_id : int
        0-8.
    target_m : tuple of float
        (x, y, z) in the shoulder frame, metres.
    repetition : int
    """

    path: Path
    subject: str
    sex: str
    task: str
    target_id: int
    target_m: tuple[float, float, float]
    repetition: int


def read_manifest(demos_dir: str | os.PathLike[str]) -> list[ManifestRow]:
    """Read ``DEMOS_DIR/manifest.csv`` (columns of :data:`MANIFEST_COLUMNS`).

    Raises
    ------
    InputError
        If the folder or manifest is missing, a column is absent, or a row has a bad value (the
        message names the line).
    """
    demos = Path(demos_dir)
    manifest = demos / MANIFEST_NAME
    if not demos.is_dir():
        raise InputError(f"{demos}: no such demos folder")
    if not manifest.is_file():
        raise InputError(f"{manifest}: missing (a demos folder needs a manifest.csv)")
    rows: list[ManifestRow] = []
    try:
        with manifest.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            missing = [c for c in MANIFEST_COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise InputError(f"{manifest}: missing column(s) {', '.join(missing)}")
            for line, rec in enumerate(reader, start=2):
                try:
                    target = tuple(float(rec[k]) for k in ("target_x", "target_y", "target_z"))
                    if not all(math.isfinite(v) for v in target):
                        raise ValueError("non-finite target")
                    row = ManifestRow(
                        path=demos / rec["file"],
                        subject=rec["subject"],
                        sex=rec["sex"],
                        task=rec["task"],
                        target_id=int(rec["target_id"]),
                        target_m=(target[0], target[1], target[2]),
                        repetition=int(rec["repetition"]),
                    )
                except (TypeError, ValueError) as exc:
                    raise InputError(f"{manifest}:{line}: bad value ({exc})") from None
                try:
                    check_ids(row.task)
                except InputError as exc:
                    raise InputError(f"{manifest}:{line}: {exc}") from None
                rows.append(row)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{manifest}: cannot read: {exc}") from None
    return rows


def prepare_recording(
    recording: Recording,
    task: str | None,
    marker_map: Mapping[str, str] | None = None,
    *,
    max_gap_s: float = 0.2,
) -> tuple[Recording, list[Gap]]:
    """Fill the gaps of the markers the pose of ``task`` needs.

    The shoulder and hand markers must be fillable (else :class:`TrialRejected`); the tool markers
    are filled when they can be and otherwise left with their gaps, so the pose falls back to the
    hand's orientation (:func:`wrist_pose` reports ``orientation_source``).

    Returns
    -------
    recording : Recording
        With the needed markers complete.
    gaps : list of Gap
        The gaps filled.
    """
    required, tool_roles = pose_roles(task)
    columns = resolve_labels(recording.labels, required, marker_map, source=recording.path)
    assert columns is not None
    needed = sorted({recording.labels[i] for i in columns.values()})
    filled, gaps = fill_gaps(recording, needed, max_gap_s=max_gap_s)
    if tool_roles:
        tool_cols = resolve_labels(
            recording.labels, tool_roles, marker_map, source=recording.path, required=False
        )
        if tool_cols is not None:
            tool_labels = sorted({recording.labels[i] for i in tool_cols.values()})
            try:
                filled, tool_gaps = fill_gaps(filled, tool_labels, max_gap_s=max_gap_s)
                gaps += tool_gaps
            except TrialRejected:
                pass  # the tool frame is then incomplete and the pose uses the hand
    return filled, gaps


def load_trial(
    path: str | os.PathLike[str],
    task: str | None,
    marker_map: Mapping[str, str] | None = None,
    cutoff_hz: float | None = 3.0,
    *,
    max_gap_s: float = 0.2,
    order: int = 4,
) -> WristPose:
    """Read a trial and return its filtered wrist pose in the shoulder frame.

    Steps: :func:`read_c3d`; fill short gaps of the markers the pose needs (a long gap raises
    :class:`TrialRejected`); low-pass the marker trajectories (:func:`lowpass`, zero lag, -3 dB at
    ``cutoff_hz``); :func:`wrist_pose`. The markers are filtered before the pose is computed (the
    paper filters the "tracked raw data"): the filter is linear, so the wrist position is the same
    as filtering it afterwards up to the (slow) rotation of the trunk, and the orientation stays
    a proper rotation with no filtering of angles across wrap-arounds.

    Parameters
    ----------
    path : str or PathLike
    task : str or None
        Selects the tool frame for hammering and screwing.
    marker_map : mapping, optional
        role -> label; default :data:`dmpbank.markers.DEFAULT_MARKER_MAP`.
    cutoff_hz : float or None
        None skips the filter (the raw pose, for residual analysis).
    max_gap_s : float
        Longest gap filled.
    order : int
        Combined filter order.

    Returns
    -------
    WristPose
        With ``gaps`` listing the gaps filled.

    Raises
    ------
    InputError
        A malformed file, a missing marker; :class:`TrialRejected` for a long gap.
    """
    recording = read_c3d(path)
    filled, gaps = prepare_recording(recording, task, marker_map, max_gap_s=max_gap_s)
    if cutoff_hz is not None:
        points = filled.points.copy()
        complete = np.isfinite(points).all(axis=(0, 2))
        if complete.any():
            try:
                points[:, complete, :] = lowpass(
                    points[:, complete, :], filled.rate_hz, cutoff_hz, order=order, axis=0
                )
            except InputError as exc:
                raise InputError(f"{recording.path}: {exc}") from None
        filled = dataclasses.replace(filled, points=points)
    pose = wrist_pose(filled, task, marker_map)
    return dataclasses.replace(pose, gaps=gaps)
