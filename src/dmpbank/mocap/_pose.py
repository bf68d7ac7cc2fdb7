"""The shoulder frame and the wrist pose (position and hand or tool orientation) in it."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from dmpbank.errors import InputError
from dmpbank.mocap._gaps import Gap
from dmpbank.mocap._markermap import resolve_labels
from dmpbank.mocap._recording import Event, Recording
from dmpbank.rotations import continuous, quat_to_rpy
from dmpbank.tasks import check_ids

__all__ = [
    "HAND_ROLES",
    "SHOULDER_ROLES",
    "TOOL_ROLES_BY_TASK",
    "WristPose",
    "hand_frame",
    "pose_roles",
    "shoulder_frame",
    "tool_frame",
    "wrist_pose",
]

#: Roles defining the shoulder frame.
SHOULDER_ROLES: tuple[str, ...] = ("c7", "jugular", "acromion_r", "acromion_l")
#: Roles defining the wrist position and the hand frame.
HAND_ROLES: tuple[str, ...] = ("radial_styloid_r", "ulnar_styloid_r", "hand_r")
#: task -> (axis start, axis end, flag) roles of the tool it uses.
TOOL_ROLES_BY_TASK: dict[str, tuple[str, str, str]] = {
    "hammering": ("hammer_grip", "hammer_head", "hammer_flag"),
    "screwing": ("screwdriver_grip", "screwdriver_tip", "screwdriver_flag"),
}
#: Shortest axis accepted when building a frame, metres (coincident markers are an error).
_MIN_AXIS_M = 1e-6


@dataclass(frozen=True, eq=False)
class WristPose:
    """Wrist position and hand (or tool) orientation in the shoulder frame.

    Attributes
    ----------
    t : numpy.ndarray, shape (n_steps,)
        Seconds from the first frame.
    position_m : numpy.ndarray, shape (n_steps, 3)
        Midpoint of the radial and ulnar styloids in the shoulder frame, metres.
    quat_wxyz : numpy.ndarray, shape (n_steps, 4)
        Orientation of the hand (or tool) frame relative to the shoulder frame, unit quaternion
        (w, x, y, z), sign chosen continuous over time with w >= 0 at the first sample.
    rpy : numpy.ndarray, shape (n_steps, 3)
        The same as roll, pitch, yaw (fixed axes x-y-z, as ROS), radians, unwrapped over time.
    orientation_source : {"hand", "tool"}
        Which frame ``quat_wxyz`` describes.
    rate_hz : float
    path : Path or None
        The trial's file.
    task : str or None
    events : list of Event
        The recording's events (for segmentation).
    gaps : list of Gap
        Gaps filled on the way (empty when the pose came straight from a recording).
    """

    t: np.ndarray
    position_m: np.ndarray
    quat_wxyz: np.ndarray
    rpy: np.ndarray
    orientation_source: Literal["hand", "tool"]
    rate_hz: float
    path: Path | None = None
    task: str | None = None
    events: list[Event] = field(default_factory=list)
    gaps: list[Gap] = field(default_factory=list)

    @property
    def n_steps(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    """Normalise rows of ``v`` (n, 3); NaN rows stay NaN; a zero-length finite row is an error."""
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    finite = np.isfinite(norm)
    if np.any(finite & (norm < _MIN_AXIS_M)):
        k = int(np.flatnonzero((finite & (norm < _MIN_AXIS_M)).ravel())[0])
        raise InputError(f"degenerate frame: {what} has zero length at sample {k}")
    safe = np.where(finite, norm, 1.0)
    return np.where(finite, v / safe, np.nan)


def _frame(primary: np.ndarray, secondary: np.ndarray, primary_is_x: bool, what: str) -> np.ndarray:
    """Right-handed rotation matrices (n, 3, 3), columns = frame axes in lab coordinates.

    ``primary`` gives one axis exactly (x or y), ``secondary`` the other after removing its
    component along the primary (Gram-Schmidt); the third axis completes ``z = x cross y``.
    """
    a = _unit(primary, f"the {what} primary axis")
    b = _unit(secondary - np.sum(secondary * a, axis=-1, keepdims=True) * a, f"the {what} plane")
    x, y = (a, b) if primary_is_x else (b, a)
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=-1)


def shoulder_frame(
    c7: np.ndarray, jugular: np.ndarray, acromion_r: np.ndarray, acromion_l: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The shoulder frame, per frame.

    Origin at the right acromion; ``y = unit(acromion_l - acromion_r)`` (to the left); ``x`` the
    unit component of ``jugular - c7`` orthogonal to ``y`` (forward); ``z = x cross y`` (up).

    Parameters
    ----------
    c7, jugular, acromion_r, acromion_l : numpy.ndarray, shape (n_steps, 3)
        Marker positions in the lab frame, metres.

    Returns
    -------
    origin : numpy.ndarray, shape (n_steps, 3)
    rotation : numpy.ndarray, shape (n_steps, 3, 3)
        Columns are the frame's x, y, z axes in lab coordinates, so a lab point ``p`` has shoulder
        coordinates ``rotation.T @ (p - origin)``.
    """
    rotation = _frame(acromion_l - acromion_r, jugular - c7, primary_is_x=False, what="shoulder")
    return np.asarray(acromion_r, dtype=np.float64), rotation


def hand_frame(
    radial_styloid: np.ndarray, ulnar_styloid: np.ndarray, hand: np.ndarray
) -> np.ndarray:
    """The hand frame's axes, per frame, shape (n_steps, 3, 3) (columns x, y, z in the lab).

    ``x = unit(hand - wrist)`` (distal, along the third metacarpal; ``wrist`` is the styloid
    midpoint), ``y`` the unit component of ``radial - ulnar`` orthogonal to ``x`` (towards the
    thumb), ``z = x cross y`` (out of the back of a right hand). A right hand reaching forward palm
    down has the shoulder frame's orientation (zero roll, pitch and yaw).
    """
    wrist = 0.5 * (radial_styloid + ulnar_styloid)
    return _frame(hand - wrist, radial_styloid - ulnar_styloid, primary_is_x=True, what="hand")


def tool_frame(grip: np.ndarray, end: np.ndarray, flag: np.ndarray) -> np.ndarray:
    """A tool frame's axes, per frame, shape (n_steps, 3, 3) (columns x, y, z in the lab).

    ``x = unit(end - grip)`` (the tool axis, grip to head or tip), ``y`` the unit component of
    ``flag - grip`` orthogonal to ``x``, ``z = x cross y``.
    """
    return _frame(end - grip, flag - grip, primary_is_x=True, what="tool")


def pose_roles(task: str | None) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(required roles, optional tool roles) of the pose for a task."""
    if task is not None:
        check_ids(task)
    tool = TOOL_ROLES_BY_TASK.get(task, ()) if task is not None else ()
    return SHOULDER_ROLES + HAND_ROLES, tuple(tool)


def _orientation(rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotations (n, 3, 3) -> continuous quaternions (n, 4) wxyz and unwrapped RPY (n, 3).

    Frames with NaN (missing markers) give NaN; continuity and unwrapping run over the others.
    """
    n = rotation.shape[0]
    quat = np.full((n, 4), np.nan)
    rpy = np.full((n, 3), np.nan)
    ok = np.isfinite(rotation).all(axis=(1, 2))
    if not ok.any():
        return quat, rpy
    q = Rotation.from_matrix(rotation[ok]).as_quat(scalar_first=True)
    if q[0, 0] < 0:
        q = -q
    q = continuous(q)  # consecutive samples in the same hemisphere
    quat[ok] = q
    rpy[ok] = quat_to_rpy(q, unwrap=True)
    return quat, rpy


def wrist_pose(
    recording: Recording,
    task: str | None = None,
    marker_map: Mapping[str, str] | None = None,
) -> WristPose:
    """Wrist position and hand or tool orientation in the shoulder frame, per frame.

    Parameters
    ----------
    recording : Recording
        Missing samples (NaN) give NaN poses at those frames; fill gaps first
        (:func:`~dmpbank.mocap.fill_gaps`) for a complete pose.
    task : str, optional
        For ``"hammering"`` and ``"screwing"`` the orientation is the tool's when the map names
        its three markers, the recording has them and they are complete (no NaN); otherwise, and
        for other tasks, it is the hand's.
    marker_map : mapping, optional
        role -> label; default :data:`dmpbank.markers.DEFAULT_MARKER_MAP`.

    Returns
    -------
    WristPose

    Raises
    ------
    InputError
        If a shoulder or hand marker is missing (listing the labels the file has), or a frame is
        degenerate (coincident markers).
    """
    required, tool_roles = pose_roles(task)
    columns = resolve_labels(recording.labels, required, marker_map, source=recording.path)
    assert columns is not None

    def marker(role: str) -> np.ndarray:
        return recording.points[:, columns[role], :]

    try:
        origin, shoulder = shoulder_frame(
            marker("c7"), marker("jugular"), marker("acromion_r"), marker("acromion_l")
        )
        rs, us = marker("radial_styloid_r"), marker("ulnar_styloid_r")
        wrist = 0.5 * (rs + us)
        source: Literal["hand", "tool"] = "hand"
        orient = None
        if tool_roles:
            tool_cols = resolve_labels(
                recording.labels, tool_roles, marker_map, source=recording.path, required=False
            )
            if tool_cols is not None:
                grip, end, flag = (recording.points[:, tool_cols[r], :] for r in tool_roles)
                if np.isfinite(grip).all() and np.isfinite(end).all() and np.isfinite(flag).all():
                    orient = tool_frame(grip, end, flag)
                    source = "tool"
        if orient is None:
            orient = hand_frame(rs, us, marker("hand_r"))
    except InputError as exc:
        raise InputError(f"{recording.path}: {exc}") from None
    position = np.einsum("nji,nj->ni", shoulder, wrist - origin)
    relative = np.einsum("nji,njk->nik", shoulder, orient)
    quat, rpy = _orientation(relative)
    return WristPose(
        t=recording.t,
        position_m=position,
        quat_wxyz=quat,
        rpy=rpy,
        orientation_source=source,
        rate_hz=recording.rate_hz,
        path=recording.path,
        task=task,
        events=list(recording.events),
    )
