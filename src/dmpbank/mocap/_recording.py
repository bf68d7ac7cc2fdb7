"""``read_c3d``: a C3D trial as marker trajectories in metres, with events in seconds."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dmpbank.errors import InputError
from dmpbank.mocap._c3dformat import C3DLayout, decode_points, parse_c3d

__all__ = ["MODEL_OUTPUT_PARAMETERS", "Event", "Recording", "read_c3d"]

#: POINT parameters in which vendors list the labels of model outputs stored as points (Vicon's
#: Plug-in Gait angles, forces, moments, powers, scalars; reactions): not markers.
MODEL_OUTPUT_PARAMETERS: tuple[str, ...] = (
    "ANGLES",
    "FORCES",
    "MOMENTS",
    "POWERS",
    "SCALARS",
    "REACTIONS",
)

#: POINT:UNITS -> metres per unit. A missing or empty POINT:UNITS means millimetres (the C3D
#: default).
_UNITS_M: dict[str, float] = {
    "mm": 1e-3,
    "millimeter": 1e-3,
    "millimeters": 1e-3,
    "millimetre": 1e-3,
    "millimetres": 1e-3,
    "cm": 1e-2,
    "dm": 1e-1,
    "m": 1.0,
    "meter": 1.0,
    "meters": 1.0,
    "metre": 1.0,
    "metres": 1.0,
    "in": 0.0254,
    "inch": 0.0254,
    "inches": 0.0254,
}


@dataclass(frozen=True)
class Event:
    """A labelled instant of a trial.

    Attributes
    ----------
    label : str
        For example ``"reaching-start"``.
    context : str
        ``"Right"``, ``"Left"``, ``"General"`` or empty.
    time_s : float
        Seconds from the first stored frame (the first frame is at 0 s).
    """

    label: str
    context: str
    time_s: float


@dataclass(frozen=True, eq=False)
class Recording:
    """Marker trajectories of one trial.

    Attributes
    ----------
    path : Path
        The file it was read from.
    labels : list of str
        Marker labels, one per column of ``points`` (model outputs left out).
    rate_hz : float
        Frame rate.
    points : numpy.ndarray, shape (n_frames, n_markers, 3)
        Positions in metres in the lab frame; NaN where a marker is missing.
    events : list of Event
        Sorted by time.
    excluded_labels : list of str
        Labels of points that are vendor model outputs (angles, forces, ...), not markers.
    first_frame : int
        The C3D number of the first stored frame (1-based).
    units : str
        POINT:UNITS as written in the file.
    """

    path: Path
    labels: list[str]
    rate_hz: float
    points: np.ndarray
    events: list[Event] = field(default_factory=list)
    excluded_labels: list[str] = field(default_factory=list)
    first_frame: int = 1
    units: str = "mm"

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.points.shape[0])

    @property
    def t(self) -> np.ndarray:
        """Time of each frame in seconds from the first, shape (n_frames,)."""
        return np.arange(self.n_frames) / self.rate_hz

    def marker(self, label: str) -> np.ndarray:
        """Return one marker's trajectory, shape (n_frames, 3), metres.

        Raises
        ------
        InputError
            If the recording has no such label (the message lists the labels it has).
        """
        try:
            index = self.labels.index(label)
        except ValueError:
            raise InputError(
                f"{self.path}: no marker {label!r}; the file has: {', '.join(self.labels)}"
            ) from None
        return self.points[:, index, :]


def _units_to_m(path: Path, units: str) -> float:
    key = units.strip().lower()
    if key == "":
        return 1e-3
    try:
        return _UNITS_M[key]
    except KeyError:
        raise InputError(
            f"{path}: unknown POINT:UNITS {units!r}; known: mm, cm, dm, m, in"
        ) from None


def _point_labels(layout: C3DLayout) -> list[str]:
    """POINT:LABELS continued in LABELS2, LABELS3, ...; unnamed points get ``POINT<n>``."""
    labels: list[str] = []
    chunk = layout.strings("POINT", "LABELS") or []
    k = 2
    while True:
        labels.extend(chunk)
        nxt = layout.strings("POINT", f"LABELS{k}")
        if nxt is None:
            break
        chunk = nxt
        k += 1
    labels = labels[: layout.n_points]
    labels += [f"POINT{i + 1}" for i in range(len(labels), layout.n_points)]
    return labels


def _events(layout: C3DLayout, t0_s: float) -> list[Event]:
    path = layout.path
    events: list[Event] = []
    times = layout.numbers("EVENT", "TIMES")
    if times is not None and times.size:
        if times.size % 2:
            raise InputError(f"{path}: EVENT:TIMES has {times.size} values, not pairs")
        pairs = times.reshape(-1, 2)  # Fortran order of (2, n): rows are (minutes, seconds)
        used = layout.numbers("EVENT", "USED")
        n_events = pairs.shape[0]
        if used is not None and used.size:
            n_events = min(n_events, max(int(used[0]), 0))
        labels = layout.strings("EVENT", "LABELS") or []
        contexts = layout.strings("EVENT", "CONTEXTS") or []
        for k in range(n_events):
            t_abs = float(pairs[k, 0]) * 60.0 + float(pairs[k, 1])
            if not math.isfinite(t_abs):
                raise InputError(f"{path}: event {k + 1} has a non-finite time")
            events.append(
                Event(
                    label=labels[k] if k < len(labels) else "",
                    context=contexts[k] if k < len(contexts) else "",
                    time_s=t_abs - t0_s,
                )
            )
    else:
        events = [Event(label, "", t - t0_s) for label, t in layout.header_events]
    events.sort(key=lambda e: e.time_s)
    return events


def read_c3d(path: str | os.PathLike[str]) -> Recording:
    """Read a C3D trial: marker trajectories in metres, NaN where missing, and events.

    The header and the parameter section are checked first (see :mod:`dmpbank.mocap._c3dformat`),
    so a malformed or truncated file raises :class:`InputError` instead of crashing, hanging or
    allocating what a corrupted count claims.

    Parameters
    ----------
    path : str or PathLike
        A C3D file of any vendor (Intel, DEC or MIPS processor type; integer or float storage; any
        number of markers and frames).

    Returns
    -------
    Recording

    Raises
    ------
    InputError
        Naming the file and the problem.

    Notes
    -----
    Event times: C3D stores EVENT:TIMES as (minutes, seconds) with frame 1 of the capture at 0 s;
    when a trial was cropped its first stored frame is ``first_frame`` (header word 4, or
    TRIAL:ACTUAL_START_FIELD for long files), so ``time_s = 60 * minutes + seconds -
    (first_frame - 1) / rate_hz``: 0 s is the first stored frame.
    """
    layout = parse_c3d(path)
    if layout.n_points == 0:
        raise InputError(f"{layout.path}: holds no 3D point trajectories")
    if layout.n_frames == 0:
        raise InputError(f"{layout.path}: holds no frames")
    units = (layout.strings("POINT", "UNITS") or [""])[0]
    scale_m = _units_to_m(layout.path, units)
    labels = _point_labels(layout)
    excluded: set[str] = set()
    for name in MODEL_OUTPUT_PARAMETERS:
        excluded.update(s for s in (layout.strings("POINT", name) or []) if s)
    xyz, valid = decode_points(layout)
    keep = [i for i, label in enumerate(labels) if label not in excluded]
    points = xyz[:, keep, :] * scale_m
    points[~valid[:, keep]] = np.nan
    t0_s = (layout.first_frame - 1) / layout.rate_hz
    return Recording(
        path=layout.path,
        labels=[labels[i] for i in keep],
        rate_hz=layout.rate_hz,
        points=points,
        events=_events(layout, t0_s),
        excluded_labels=[label for label in labels if label in excluded],
        first_frame=layout.first_frame,
        units=units,
    )
