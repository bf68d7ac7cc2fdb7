"""Motion capture: C3D trials -> wrist pose in the shoulder frame, gap-filled and filtered.

Contents
--------
Reading
    :func:`read_c3d` -> :class:`Recording` (markers in metres, NaN where missing, :class:`Event`
    times in seconds from the first frame). The header and parameter section are checked in pure
    Python before any data is read; a malformed file raises :class:`~dmpbank.errors.InputError`.
Marker maps
    :func:`load_marker_map` (TOML or JSON, role -> label), :func:`resolve_labels`.
Gaps
    :func:`fill_gaps` (cubic spline up to ``max_gap_s``), :func:`find_gaps`, :class:`Gap`,
    :class:`TrialRejected`.
Pose
    :func:`shoulder_frame`, :func:`hand_frame`, :func:`tool_frame`, :func:`wrist_pose` ->
    :class:`WristPose`.
Filtering
    :func:`lowpass` (zero-lag Butterworth, Winter-corrected cutoff), :func:`design_cutoff_hz`,
    :func:`lowpass_sos`, :func:`residual_analysis` -> :class:`ResidualAnalysis`.
Pipeline
    :func:`load_trial` (read -> fill gaps -> filter -> pose), :func:`read_manifest`.

Notation
--------
``n_frames`` (= ``n_steps``) samples at ``rate_hz``; ``n_markers`` markers; positions in metres
(``_m``); quaternions (w, x, y, z); RPY = roll, pitch, yaw about fixed x, y, z axes (as ROS),
radians.
The shoulder frame: origin at the right acromion, y to the left acromion, x forward (from C7
towards the jugular notch, made orthogonal to y), z = x cross y up. See ``docs/mocap.md``.
"""

from __future__ import annotations

from dmpbank.mocap._filter import (
    ResidualAnalysis,
    design_cutoff_hz,
    lowpass,
    lowpass_sos,
    residual_analysis,
)
from dmpbank.mocap._gaps import Gap, TrialRejected, fill_gaps, find_gaps
from dmpbank.mocap._markermap import load_marker_map, resolve_labels
from dmpbank.mocap._pipeline import (
    MANIFEST_COLUMNS,
    ManifestRow,
    load_trial,
    prepare_recording,
    read_manifest,
)
from dmpbank.mocap._pose import (
    HAND_ROLES,
    SHOULDER_ROLES,
    TOOL_ROLES_BY_TASK,
    WristPose,
    hand_frame,
    pose_roles,
    shoulder_frame,
    tool_frame,
    wrist_pose,
)
from dmpbank.mocap._recording import MODEL_OUTPUT_PARAMETERS, Event, Recording, read_c3d

__all__ = [
    "HAND_ROLES",
    "MANIFEST_COLUMNS",
    "MODEL_OUTPUT_PARAMETERS",
    "SHOULDER_ROLES",
    "TOOL_ROLES_BY_TASK",
    "Event",
    "Gap",
    "ManifestRow",
    "Recording",
    "ResidualAnalysis",
    "TrialRejected",
    "WristPose",
    "design_cutoff_hz",
    "fill_gaps",
    "find_gaps",
    "hand_frame",
    "load_marker_map",
    "load_trial",
    "lowpass",
    "lowpass_sos",
    "pose_roles",
    "prepare_recording",
    "read_c3d",
    "read_manifest",
    "residual_analysis",
    "resolve_labels",
    "shoulder_frame",
    "tool_frame",
    "wrist_pose",
]
