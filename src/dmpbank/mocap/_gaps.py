"""Marker gaps: short ones filled by a cubic spline, long ones reject the trial."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from dmpbank.errors import InputError
from dmpbank.mocap._recording import Recording

__all__ = ["Gap", "TrialRejected", "fill_gaps", "find_gaps"]


class TrialRejected(InputError):
    """A trial the pipeline cannot use, with the reason.

    Attributes
    ----------
    path : str
        The file.
    label : str
        The marker at fault.
    start_s : float
        Start of the offending gap, seconds from the first frame.
    duration_s : float
        Its duration (missing samples / rate).
    """

    def __init__(self, path: str, label: str, start_s: float, duration_s: float, reason: str):
        self.path = path
        self.label = label
        self.start_s = start_s
        self.duration_s = duration_s
        self.reason = reason
        super().__init__(f"{path}: trial rejected: {reason}")


@dataclass(frozen=True)
class Gap:
    """A run of missing samples of one marker.

    Attributes
    ----------
    label : str
    start_frame, n_frames : int
        First missing frame (0-based) and number of missing frames.
    start_s, duration_s : float
        The same in seconds (``duration_s = n_frames / rate_hz``).
    edge : bool
        True if the gap touches the first or the last frame (nothing to interpolate from on
        one side).
    filled : bool
        True if it was filled.
    """

    label: str
    start_frame: int
    n_frames: int
    start_s: float
    duration_s: float
    edge: bool
    filled: bool


def _runs(missing: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True in a 1-D bool array."""
    padded = np.concatenate(([False], missing, [False]))
    change = np.flatnonzero(padded[1:] != padded[:-1])
    return [(int(a), int(b - a)) for a, b in zip(change[::2], change[1::2], strict=True)]


def find_gaps(recording: Recording, labels: Sequence[str] | None = None) -> list[Gap]:
    """List the gaps of some markers (all by default), none filled."""
    chosen = recording.labels if labels is None else list(labels)
    gaps: list[Gap] = []
    n = recording.n_frames
    for label in chosen:
        missing = ~np.isfinite(recording.marker(label)).all(axis=1)
        for start, length in _runs(missing):
            gaps.append(
                Gap(
                    label=label,
                    start_frame=start,
                    n_frames=length,
                    start_s=start / recording.rate_hz,
                    duration_s=length / recording.rate_hz,
                    edge=start == 0 or start + length == n,
                    filled=False,
                )
            )
    return gaps


def fill_gaps(
    recording: Recording,
    labels: Sequence[str],
    *,
    max_gap_s: float = 0.2,
) -> tuple[Recording, list[Gap]]:
    """Fill the short gaps of the markers a computation needs; reject the trial on a long one.

    Interior gaps no longer than ``max_gap_s`` are filled, per marker and coordinate, by the
    not-a-knot cubic spline through all the marker's valid samples. Gaps at the start or the end
    of the trial (no sample on one side) no longer than ``max_gap_s`` are filled by holding the
    nearest valid sample (a cubic extrapolation diverges); longer ones reject the trial like
    interior ones. Markers not in ``labels`` are left as they are.

    Parameters
    ----------
    recording : Recording
    labels : sequence of str
        The markers that must be complete.
    max_gap_s : float
        Longest gap filled, seconds. A gap lasts ``n_missing / rate_hz``.

    Returns
    -------
    filled : Recording
        A copy with the gaps of ``labels`` filled.
    gaps : list of Gap
        Every gap found in ``labels`` (all with ``filled=True``).

    Raises
    ------
    TrialRejected
        On the first gap longer than ``max_gap_s`` (or a marker that is never seen), naming the
        file, marker, start and duration.
    """
    if not max_gap_s >= 0:
        raise InputError(f"max_gap_s must be >= 0, got {max_gap_s!r}")
    path = str(recording.path)
    points = recording.points.copy()
    gaps = find_gaps(recording, labels)
    for gap in gaps:
        if gap.n_frames == recording.n_frames:
            raise TrialRejected(
                path, gap.label, 0.0, gap.duration_s, f"marker {gap.label!r} is never visible"
            )
        # A tolerance of a tenth of a sample keeps 0.2 s = 12 frames at 60 Hz fillable.
        if gap.duration_s > max_gap_s + 0.1 / recording.rate_hz:
            where = "at the start" if gap.start_frame == 0 else "at the end" if gap.edge else ""
            raise TrialRejected(
                path,
                gap.label,
                gap.start_s,
                gap.duration_s,
                f"marker {gap.label!r} is missing for {gap.duration_s:.3f} s from "
                f"t = {gap.start_s:.3f} s{' (' + where + ')' if where else ''}, longer than "
                f"the {max_gap_s:g} s that may be filled",
            )
    t = recording.t
    by_label: dict[str, list[Gap]] = {}
    for gap in gaps:
        by_label.setdefault(gap.label, []).append(gap)
    for label, marker_gaps in by_label.items():
        column = recording.labels.index(label)
        xyz = points[:, column, :]
        valid = np.isfinite(xyz).all(axis=1)
        interior = [g for g in marker_gaps if not g.edge]
        if interior:
            if valid.sum() >= 2:
                spline = CubicSpline(t[valid], xyz[valid], axis=0)
                for g in interior:
                    rows = slice(g.start_frame, g.start_frame + g.n_frames)
                    xyz[rows] = spline(t[rows])
        for g in marker_gaps:
            if g.edge:
                rows = slice(g.start_frame, g.start_frame + g.n_frames)
                nearest = g.start_frame + g.n_frames if g.start_frame == 0 else g.start_frame - 1
                xyz[rows] = xyz[nearest]
    filled = dataclasses.replace(recording, points=points)
    return filled, [dataclasses.replace(g, filled=True) for g in gaps]
