"""Sub-task boundaries of a trial, from C3D events or from the wrist's speed profile.

Contents
--------
segment
    ``segment(t, position_m, task, events=None, *, quat_wxyz=None) -> list[Segment]``.
Segment
    One sub-task: ``task``, ``subtask``, ``start_index``, ``end_index`` (frames, inclusive),
    ``start_s``, ``end_s``, ``source`` (``"events"`` or ``"speed"``).
segments_from_events
    Boundaries from ``<subtask>-start`` / ``<subtask>-end`` events only.
activity
    The signal the speed-based segmenter reads: wrist speed, or ``radius_m`` times the hand's
    angular speed where that is larger (m/s).

Notation: ``t`` (n_frames,) seconds; ``position_m`` (n_frames, 3) low-passed wrist position in
the shoulder frame, metres; ``quat_wxyz`` (n_frames, 4). The arrays are plain numpy, so the
module does not depend on :mod:`dmpbank.mocap`'s types.
"""

from dmpbank.segmentation._segment import (
    EventLike,
    Segment,
    activity,
    segment,
    segments_from_events,
)

__all__ = ["EventLike", "Segment", "activity", "segment", "segments_from_events"]
