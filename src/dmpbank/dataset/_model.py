"""The dataset in memory: one point cloud of records per (task, sub-task).

A *record* is one demonstrated segment. Its descriptive columns live in
:attr:`PointCloud.table` (one array per column, first axis = record); its learned DMPs live in
:attr:`PointCloud.dmps`, one list of ``to_arrays()`` dicts per *variant* (a variant is one way of
learning the same segment, e.g. the paper's preset and dmpbank's default), in record order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS, subtask_kind

__all__ = ["KEY_KINDS", "TABLE_COLUMNS", "VARIANTS", "PointCloud"]

#: Per-record columns of every point cloud: name -> (dtype kind, shape after n_records, meaning).
TABLE_COLUMNS: dict[str, tuple[str, str, str]] = {
    "subject": ("str", "", "subject id, as in the manifest"),
    "sex": ("str", "", "M or F"),
    "repetition": ("int", "", "repetition number, 1-based"),
    "target_id": ("int", "", "shelf target, 0-8"),
    "target": ("float", "(3,)", "shelf target position, shoulder frame, m"),
    "source_file": ("str", "", "C3D file, relative to the demos folder"),
    "source_sha256": ("str", "", "sha256 of the C3D file, hex"),
    "segment_start_s": ("float", "", "segment start, s from the trial's first frame"),
    "segment_end_s": ("float", "", "segment end, s from the trial's first frame"),
    "segment_source": ("str", "", "events or speed: how the segment was found"),
    "start": ("float", "(3,)", "wrist position at the segment's start, shoulder frame, m"),
    "goal": ("float", "(3,)", "wrist position at the segment's end, shoulder frame, m"),
    "key": ("float", "(k,)", "lookup key (see KEY_KINDS), shoulder frame, m"),
    "amplitude": (
        "float",
        "",
        "size of the demonstrated motion: |goal - start| (m) for discrete sub-tasks; the "
        "median over complete cycles of the peak-to-peak wrist height (m) for hammering and "
        "of the peak-to-peak rotation about the tool axis (rad) for screwing",
    ),
}

#: Lookup key per kind of sub-task.
KEY_KINDS: dict[str, str] = {
    "discrete": "start+goal: (start_x, start_y, start_z, goal_x, goal_y, goal_z)",
    "hammering": "strike: the lowest wrist point of the strikes (the nail), (x, y, z)",
    "screwing": "screw: the mean wrist position while screwing, (x, y, z)",
}

#: Variants learned per kind of sub-task: name -> what it is.
VARIANTS: dict[str, dict[str, str]] = {
    "discrete": {
        "robust": "DiscreteDMP position, default settings (robust formulation, ridge)",
        "paper": "DiscreteDMP position, preset='paper' (classic formulation, LWR)",
    },
    "hammering": {
        "position": "RhythmicDMP of the wrist position, default settings (ridge)",
        "position-paper": "RhythmicDMP of the wrist position, preset='paper' (LWR)",
        "orientation": "RhythmicQuaternionDMP of the tool orientation (ridge)",
        "rpy-paper": "RhythmicDMP of the unwrapped tool roll-pitch-yaw, preset='paper'",
    },
    "screwing": {
        "orientation": "RhythmicQuaternionDMP of the tool orientation (ridge)",
        "rpy-paper": "RhythmicDMP of the unwrapped tool roll-pitch-yaw, preset='paper'",
    },
}


@lru_cache(maxsize=64)
def variant_family(task: str, subtask: str) -> str:
    """``"discrete"``, ``"hammering"`` or ``"screwing"``: the key and variants a cloud uses."""
    if subtask_kind(task, subtask) == "discrete":
        return "discrete"
    return subtask


@dataclass
class PointCloud:
    """The records of one sub-task.

    Attributes
    ----------
    task, subtask : str
        Ids (``dmpbank.tasks``).
    table : dict of str to ndarray
        Per-record columns (:data:`TABLE_COLUMNS`), each with first axis ``n_records``.
    dmps : dict of str to list of dict
        Variant name -> per-record ``to_arrays()`` dicts (:data:`VARIANTS`).
    """

    task: str
    subtask: str
    table: dict[str, NDArray[Any]] = field(default_factory=dict)
    dmps: dict[str, list[dict[str, Any]]] = field(default_factory=dict)

    @property
    def kind(self) -> str:
        """``"discrete"`` or ``"rhythmic"``."""
        return subtask_kind(self.task, self.subtask)

    @property
    def family(self) -> str:
        """Key and variant family (see :func:`variant_family`)."""
        return variant_family(self.task, self.subtask)

    @property
    def n_records(self) -> int:
        """Number of records."""
        return 0 if "subject" not in self.table else len(self.table["subject"])

    def validate(self) -> None:
        """Raise :class:`InputError` if columns or variants are missing or of unequal length."""
        where = f"{self.task}/{self.subtask}"
        if self.task not in SUBTASKS or self.subtask not in SUBTASKS[self.task]:
            raise InputError(f"unknown point cloud {where}")
        n = self.n_records
        for name in TABLE_COLUMNS:
            if name not in self.table:
                raise InputError(f"point cloud {where}: missing column {name!r}")
            if len(self.table[name]) != n:
                raise InputError(
                    f"point cloud {where}: column {name!r} has {len(self.table[name])} rows, "
                    f"expected {n}"
                )
        expected = VARIANTS[self.family]
        for name in expected:
            if name not in self.dmps:
                raise InputError(f"point cloud {where}: missing DMP variant {name!r}")
            if len(self.dmps[name]) != n:
                raise InputError(
                    f"point cloud {where}: variant {name!r} has {len(self.dmps[name])} records, "
                    f"expected {n}"
                )

    def keys(self) -> NDArray[np.float64]:
        """Lookup keys, shape (n_records, key_dims)."""
        return np.asarray(self.table["key"], dtype=float)
