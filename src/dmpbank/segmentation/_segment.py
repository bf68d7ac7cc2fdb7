"""Sub-task boundaries from C3D events or from the wrist's speed profile."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import butter, sosfiltfilt

from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS, TASKS, is_rhythmic

__all__ = ["EventLike", "Segment", "activity", "segment", "segments_from_events"]

FloatArray = NDArray[np.float64]


class EventLike(Protocol):
    """Anything with a label and a time in seconds from the first frame."""

    @property
    def label(self) -> str: ...

    @property
    def time_s(self) -> float: ...


@dataclass(frozen=True)
class Segment:
    """One sub-task of a trial.

    ``start_index`` and ``end_index`` are frame indices (inclusive); consecutive sub-tasks
    without a rest share a frame (``end_index`` of one is ``start_index`` of the next).
    """

    task: str
    subtask: str
    start_index: int
    end_index: int
    start_s: float
    end_s: float
    source: Literal["events", "speed"]

    @property
    def n_frames(self) -> int:
        """Number of frames, both ends included."""
        return self.end_index - self.start_index + 1


def _check_inputs(t: ArrayLike, position_m: ArrayLike, task: str) -> tuple[FloatArray, FloatArray]:
    if task not in SUBTASKS:
        raise InputError(f"unknown task {task!r}; valid tasks: {', '.join(TASKS)}")
    t_arr = np.asarray(t, dtype=float)
    pos = np.asarray(position_m, dtype=float)
    if t_arr.ndim != 1 or pos.shape != (t_arr.size, 3):
        raise InputError(
            f"t must have shape (n_frames,) and position_m (n_frames, 3); got {t_arr.shape} "
            f"and {pos.shape}"
        )
    if t_arr.size < 10:
        raise InputError(f"a trial of {t_arr.size} frames is too short to segment")
    if not (np.all(np.isfinite(t_arr)) and np.all(np.isfinite(pos))):
        raise InputError("t and position_m must be finite (fill or reject gaps before segmenting)")
    if np.any(np.diff(t_arr) <= 0):
        raise InputError("t must be strictly increasing")
    return t_arr, pos


def segments_from_events(
    t: ArrayLike, task: str, events: Iterable[EventLike]
) -> list[Segment] | None:
    """Segments from ``<subtask>-start`` / ``<subtask>-end`` events.

    Parameters
    ----------
    t : array_like, shape (n_frames,)
        Frame times, seconds.
    task : str
    events : iterable of objects with ``label`` and ``time_s`` (seconds from the first frame)
        Labels of other kinds are ignored.

    Returns
    -------
    list of Segment, or None
        None when some sub-task of the task lacks its start or end event.
    """
    t_arr = np.asarray(t, dtype=float)
    starts: dict[str, float] = {}
    ends: dict[str, list[float]] = {}
    for event in events:
        label = str(event.label).strip()
        for suffix, table in (("-start", None), ("-end", ends)):
            if label.endswith(suffix):
                name = label[: -len(suffix)]
                if table is None:
                    starts.setdefault(name, float(event.time_s))
                else:
                    table.setdefault(name, []).append(float(event.time_s))
    out = []
    for subtask in SUBTASKS[task]:
        if subtask not in starts or subtask not in ends:
            return None
        start = starts[subtask]
        later = [e for e in ends[subtask] if e >= start]
        if not later:
            return None
        i0 = int(np.argmin(np.abs(t_arr - t_arr[0] - start)))
        i1 = int(np.argmin(np.abs(t_arr - t_arr[0] - min(later))))
        out.append(Segment(task, subtask, i0, i1, float(t_arr[i0]), float(t_arr[i1]), "events"))
    return out


def activity(
    t: ArrayLike,
    position_m: ArrayLike,
    quat_wxyz: ArrayLike | None = None,
    *,
    radius_m: float = 0.1,
    smooth_hz: float = 3.0,
) -> FloatArray:
    """Movement activity: wrist speed, or the tangential speed of a rotation if larger.

    Parameters
    ----------
    t : array_like, shape (n_frames,)
    position_m : array_like, shape (n_frames, 3)
        Low-passed wrist position.
    quat_wxyz : array_like, shape (n_frames, 4), optional
        Hand or tool orientation; its angular velocity is low-passed at ``smooth_hz``
        (zero lag) and scaled by ``radius_m``, so that a rotation in place (screwing) is
        activity too.
    radius_m : float
        Lever arm that turns angular speed (rad/s) into a speed (m/s).
    smooth_hz : float
        Cutoff of the low-pass applied to the angular velocity.

    Returns
    -------
    ndarray, shape (n_frames,)
        m/s.
    """
    t_arr = np.asarray(t, dtype=float)
    pos = np.asarray(position_m, dtype=float)
    speed = np.linalg.norm(np.gradient(pos, t_arr, axis=0), axis=1)
    if quat_wxyz is None:
        return np.asarray(speed, dtype=float)
    q = np.asarray(quat_wxyz, dtype=float)
    if q.shape != (t_arr.size, 4) or not np.all(np.isfinite(q)):
        raise InputError(f"quat_wxyz must be finite with shape ({t_arr.size}, 4); got {q.shape}")
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    # hemisphere continuity, then body angular velocity 2 * conj(q) * dq/dt (vector part)
    flips = np.cumprod(np.where(np.sum(q[1:] * q[:-1], axis=1) < 0, -1.0, 1.0))
    q[1:] *= flips[:, None]
    dq = np.gradient(q, t_arr, axis=0)
    w, v = q[:, :1], q[:, 1:]
    dw, dv = dq[:, :1], dq[:, 1:]
    omega = 2 * (w * dv - dw * v - np.cross(v, dv))
    rate_hz = 1.0 / float(np.median(np.diff(t_arr)))
    if smooth_hz < 0.5 * rate_hz and t_arr.size > 15:
        sos = butter(2, smooth_hz, fs=rate_hz, output="sos")
        omega = sosfiltfilt(sos, omega, axis=0)
    return np.asarray(np.maximum(speed, radius_m * np.linalg.norm(omega, axis=1)), dtype=float)


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Inclusive (first, last) index pairs of the True runs of ``mask``."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    return [(int(s), int(e) - 1) for s, e in zip(edges[::2], edges[1::2], strict=True)]


def _movements(a: FloatArray, rate_hz: float, detect: float) -> list[tuple[int, int]]:
    """Movement units: runs above the detection threshold, rid of small bumps."""
    runs = _runs(a > detect)
    peak = float(a.max())
    return [
        (s, e)
        for s, e in runs
        if a[s : e + 1].max() >= 0.15 * peak and (e - s + 1) >= 0.08 * rate_hz
    ]


def _walk(a: FloatArray, i: int, step: int, low: float, stop: int, extrapolate: bool = True) -> int:
    """Edge of a movement unit: from its detection edge ``i``, step outwards by ``step``.

    The walk goes on while the activity stays above ``low`` and either keeps falling or stays
    well above ``low`` (a slow phase of the movement, not noise), and never passes ``stop``.
    It returns the first frame at or below ``low``, moved further out by the linear
    extrapolation of the activity's edge slope down to zero (the activity rises from zero).
    """
    while i != stop and a[i + step] > low and (a[i + step] <= a[i] or a[i + step] > 3 * low):
        i += step
    if i == stop:
        return i
    edge = i + step
    if not extrapolate:
        return edge
    inner = min(max(i - 2 * step, 0), len(a) - 1)
    slope = (a[inner] - a[edge]) / abs(inner - edge)
    if slope > 0:
        extra = round(min(a[edge] / slope, 6.0))
        edge = int(np.clip(edge + step * extra, min(stop, edge), max(stop, edge)))
    return edge


def segment(
    t: ArrayLike,
    position_m: ArrayLike,
    task: str,
    events: Iterable[EventLike] | None = None,
    *,
    quat_wxyz: ArrayLike | None = None,
    detect_fraction: float = 0.08,
    edge_fraction: float = 0.02,
    rhythm_edge_fraction: float = 0.2,
    noise_factor: float = 3.0,
    radius_m: float = 0.1,
) -> list[Segment]:
    """Split a trial into its sub-tasks.

    With complete events (``<subtask>-start`` and ``<subtask>-end`` for every sub-task of the
    task) the boundaries are the events. Otherwise they come from the movement activity
    (:func:`activity`):

    1. movement units are the runs where the activity exceeds ``detect_fraction`` of the
       trial's peak (bumps below 15% of the peak or shorter than 0.08 s are dropped);
    2. a unit's edges are walked outwards to where the activity falls to ``edge_fraction`` of
       the unit's peak (``rhythm_edge_fraction`` for the units of a rhythmic sub-task, whose
       speed ramps up abruptly), but not below ``noise_factor`` times the activity's median
       at rest; the edge of a bell is then extrapolated linearly to zero activity;
    3. units whose edges meet (no rest between them) share their frame of lowest activity;
    4. a discrete sub-task is one unit; the rhythmic one (hammering, screwing) is the run of
       units between the discrete sub-tasks before and after it, so trials with and without
       rests segment alike. Handling goods with more units than sub-tasks merges the
       neighbours with the shallowest, shortest separation first.

    Parameters
    ----------
    t : array_like, shape (n_frames,)
        Frame times, seconds.
    position_m : array_like, shape (n_frames, 3)
        Low-passed wrist position in the shoulder frame, metres.
    task : str
        One of :data:`dmpbank.tasks.TASKS`.
    events : iterable of objects with ``label`` and ``time_s``, optional
    quat_wxyz : array_like, shape (n_frames, 4), optional
        Hand or tool orientation; needed to find screwing, a rotation in place.
    detect_fraction, edge_fraction, rhythm_edge_fraction : float
        Thresholds relative to the peak activity of the trial and of a unit.
    noise_factor : float
        Edges never go below this multiple of the activity's median at rest.
    radius_m : float
        Lever arm of the rotation's contribution to the activity.

    Returns
    -------
    list of Segment
        One per sub-task of ``task``, in order.

    Raises
    ------
    InputError
        On bad shapes or non-finite values, or when the speed profile does not hold as many
        movements as the task has discrete sub-tasks.
    """
    t_arr, pos = _check_inputs(t, position_m, task)
    if events is not None:
        from_events = segments_from_events(t_arr, task, events)
        if from_events is not None:
            return from_events
    subtasks = SUBTASKS[task]
    a = activity(t_arr, pos, quat_wxyz, radius_m=radius_m)
    rate_hz = 1.0 / float(np.median(np.diff(t_arr)))
    units = _movements(a, rate_hz, detect_fraction * float(a.max()))
    rhythmic = [k for k, name in enumerate(subtasks) if is_rhythmic(task, name)]
    n_before = rhythmic[0] if rhythmic else len(subtasks)
    n_after = len(subtasks) - n_before - 1 if rhythmic else 0
    needed = len(subtasks) if not rhythmic else n_before + n_after + 1
    if len(units) < needed:
        raise InputError(
            f"found {len(units)} movements in the speed profile of a {task} trial, "
            f"expected at least {needed}"
        )
    if not rhythmic and len(units) > len(subtasks):
        units = _merge_closest(a, units, len(subtasks))

    # which units belong to the rhythmic sub-task
    in_rhythm = np.zeros(len(units), dtype=bool)
    if rhythmic:
        in_rhythm[n_before : len(units) - n_after] = True

    # edges: walk out to the edge level; units that meet share their frame of lowest activity
    n = len(a)
    quiet = np.ones(n, dtype=bool)
    for s, e in units:
        quiet[max(s - 5, 0) : e + 6] = False
    floor = float(np.median(a[quiet])) if quiet.any() else 0.0
    starts, ends = [], []
    for k, (s, e) in enumerate(units):
        fraction = rhythm_edge_fraction if in_rhythm[k] else edge_fraction
        low = max(fraction * float(a[s : e + 1].max()), noise_factor * floor)
        prev_end = units[k - 1][1] if k > 0 else 0
        next_start = units[k + 1][0] if k + 1 < len(units) else n - 1
        starts.append(_walk(a, s, -1, low, prev_end, not in_rhythm[k]))
        ends.append(_walk(a, e, +1, low, next_start, not in_rhythm[k]))
    for k in range(len(units) - 1):
        if ends[k] >= starts[k + 1]:
            lo, hi = units[k][1], units[k + 1][0]
            shared = lo + int(np.argmin(a[lo : hi + 1]))
            ends[k] = starts[k + 1] = shared

    if rhythmic:
        groups = [(k, k) for k in range(n_before)]
        groups.append((n_before, len(units) - n_after - 1))
        groups += [(k, k) for k in range(len(units) - n_after, len(units))]
    else:
        groups = [(k, k) for k in range(len(units))]
    out = []
    for name, (g0, g1) in zip(subtasks, groups, strict=True):
        i0, i1 = starts[g0], ends[g1]
        out.append(Segment(task, name, i0, i1, float(t_arr[i0]), float(t_arr[i1]), "speed"))
    return out


def _merge_closest(
    a: FloatArray, units: list[tuple[int, int]], n_wanted: int
) -> list[tuple[int, int]]:
    """Merge neighbouring units, the shallowest separation first, until ``n_wanted`` remain."""
    units = list(units)
    while len(units) > n_wanted:
        depth = [
            float(a[units[k][1] : units[k + 1][0] + 1].min()) - 0.0 for k in range(len(units) - 1)
        ]
        gaps = [units[k + 1][0] - units[k][1] for k in range(len(units) - 1)]
        score = [d / (1.0 + g) for d, g in zip(depth, gaps, strict=True)]
        k = int(np.argmax(score))
        units[k : k + 2] = [(units[k][0], units[k + 1][1])]
    return units
