"""The ``manifest.csv`` of a demos folder (INTERFACES, "Recordings on disk").

Written by the synthetic recorder (:mod:`dmpbank.protocol`) or by a lab for its real files, read
by the pipeline (:func:`dmpbank.mocap.read_manifest`). One row per C3D trial; targets in the
shoulder frame, metres.
"""

from __future__ import annotations

__all__ = ["MANIFEST_COLUMNS", "MANIFEST_NAME"]

#: File name inside a demos folder.
MANIFEST_NAME = "manifest.csv"

#: Columns, in order.
MANIFEST_COLUMNS: tuple[str, ...] = (
    "file",
    "subject",
    "sex",
    "task",
    "target_id",
    "target_x",
    "target_y",
    "target_z",
    "repetition",
)
