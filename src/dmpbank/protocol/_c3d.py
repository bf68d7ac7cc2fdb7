"""Writing a simulated trial as a C3D file, in float or in scaled-integer storage.

ezc3d (1.5-1.7) always writes point data as 32-bit floats and forces POINT:SCALE negative.
Systems that store scaled integers (POINT:SCALE > 0, each coordinate an int16 multiple of the
scale, the fourth word holding the residual and camera mask bytes, -1 for an invalid point) are
reproduced by writing the file with ezc3d and then re-encoding its data section in place: the
header and parameter section keep their layout, only the scale factor (header words 7-8 and
POINT:SCALE) changes sign and the data records shrink from 16 to 8 bytes per point.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from pathlib import Path

import ezc3d
import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError

__all__ = ["FLOAT_SCALE", "INTEGER_SCALE", "write_c3d"]

#: POINT:SCALE of float files: the sign says "float", the magnitude scales the residuals (mm).
FLOAT_SCALE = -0.1
#: POINT:SCALE of integer files: 0.1 mm per count, +-3.2767 m range.
INTEGER_SCALE = 0.1
_BLOCK = 512


def write_c3d(
    path: Path,
    labels: Sequence[str],
    points_mm: NDArray[np.float64],
    rate_hz: float,
    events: Sequence[tuple[str, float]],
    *,
    integer: bool = False,
    residuals_mm: NDArray[np.float64] | None = None,
    descriptions: Sequence[str] | None = None,
    subject: str = "",
    context: str = "Right",
) -> None:
    """Write marker trajectories and events to a C3D file.

    Parameters
    ----------
    path : Path
        Output file (``.c3d``).
    labels : sequence of str, length n_markers
    points_mm : ndarray, shape (n_frames, n_markers, 3)
        Laboratory-frame positions in millimetres; NaN marks an invalid (missing) point,
        written as residual -1.
    rate_hz : float
    events : sequence of (label, time_s)
        Times in seconds from the first frame, written as EVENT:TIMES ``[minutes, seconds]``.
    integer : bool
        Scaled-integer storage (POINT:SCALE = 0.1 mm) instead of floats.
    residuals_mm : ndarray, shape (n_frames, n_markers), optional
        Residuals of the valid points (default 0.5 mm).
    descriptions : sequence of str, optional
        POINT:DESCRIPTIONS.
    subject : str
        SUBJECTS:NAMES and EVENT:SUBJECTS.
    context : str
        EVENT:CONTEXTS of every event.
    """
    points_mm = np.asarray(points_mm, dtype=float)
    n_frames, n_markers, _ = points_mm.shape
    if len(labels) != n_markers:
        raise InputError(f"{path}: {len(labels)} labels for {n_markers} markers")
    valid = np.all(np.isfinite(points_mm), axis=2)
    if integer:
        counts = np.round(np.where(valid[..., None], points_mm, 0.0) / INTEGER_SCALE)
        valid &= np.all(np.abs(counts) <= 32767, axis=2)
    if residuals_mm is None:
        residuals_mm = np.full((n_frames, n_markers), 0.5)
    residuals = np.where(valid, residuals_mm, -1.0)

    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = np.array([float(rate_hz)])
    c3d["parameters"]["POINT"]["LABELS"]["value"] = list(labels)
    c3d["parameters"]["POINT"]["DESCRIPTIONS"]["value"] = list(descriptions or [""] * n_markers)
    c3d.add_parameter("POINT", "UNITS", "mm")
    c3d.add_parameter("POINT", "SCALE", [FLOAT_SCALE])
    data = np.ones((4, n_markers, n_frames))
    data[:3] = np.where(valid[..., None], points_mm, 0.0).transpose(2, 1, 0)
    c3d["data"]["points"] = data
    c3d["data"]["meta_points"] = {
        "residuals": residuals.T[None].astype(float),
        "camera_masks": np.zeros((7, n_markers, n_frames), dtype=bool),
    }
    if events:
        times = np.array([[t // 60.0 for _, t in events], [t % 60.0 for _, t in events]])
        c3d.add_parameter("EVENT", "USED", len(events))
        c3d.add_parameter("EVENT", "LABELS", [label for label, _ in events])
        c3d.add_parameter("EVENT", "CONTEXTS", [context] * len(events))
        c3d.add_parameter("EVENT", "TIMES", times)
        c3d.add_parameter("EVENT", "DESCRIPTIONS", [""] * len(events))
        c3d.add_parameter("EVENT", "SUBJECTS", [subject] * len(events))
        c3d.add_parameter("EVENT", "ICON_IDS", np.zeros(len(events)))
        c3d.add_parameter("EVENT", "GENERIC_FLAGS", np.zeros(len(events)))
    if subject:
        c3d.add_parameter("SUBJECTS", "USED", 1)
        c3d.add_parameter("SUBJECTS", "NAMES", [subject])
    c3d.add_parameter("MANUFACTURER", "COMPANY", "dmpbank")
    c3d.add_parameter("MANUFACTURER", "SOFTWARE", "dmpbank synthesize")
    path = Path(path)
    c3d.write(str(path))
    if integer:
        _reencode_as_integers(path, counts, valid, residuals)


def _parameter_offset(raw: bytes, group: str, name: str) -> int:
    """Byte offset of the data of parameter ``group:name`` in a C3D file's parameter section."""
    offset = (raw[0] - 1) * _BLOCK + 4
    groups: dict[int, str] = {}
    found: list[tuple[int, str, int]] = []
    while offset + 2 < len(raw):
        n_chars = abs(struct.unpack_from("<b", raw, offset)[0])
        gid = struct.unpack_from("<b", raw, offset + 1)[0]
        if n_chars == 0:
            break
        label = raw[offset + 2 : offset + 2 + n_chars].decode("ascii", "replace").upper()
        pos = offset + 2 + n_chars
        step = struct.unpack_from("<h", raw, pos)[0]
        if gid < 0:
            groups[-gid] = label
        else:
            n_dims = raw[pos + 3]
            found.append((gid, label, pos + 4 + n_dims))
        if step == 0:
            break
        offset = pos + step
    for gid, label, data_offset in found:
        if groups.get(gid) == group and label == name:
            return data_offset
    raise InputError(f"parameter {group}:{name} not found")  # pragma: no cover


def _reencode_as_integers(
    path: Path,
    counts: NDArray[np.float64],
    valid: NDArray[np.bool_],
    residuals: NDArray[np.float64],
) -> None:
    """Rewrite the float data section of ``path`` as scaled int16 records."""
    raw = bytearray(path.read_bytes())
    struct.pack_into("<f", raw, 12, INTEGER_SCALE)
    struct.pack_into("<f", raw, _parameter_offset(bytes(raw), "POINT", "SCALE"), INTEGER_SCALE)
    data_start = (struct.unpack_from("<H", raw, 16)[0] - 1) * _BLOCK
    n_frames, n_markers = valid.shape
    record = np.zeros((n_frames, n_markers, 4), dtype="<i2")
    record[..., :3] = np.where(valid[..., None], counts, 0).astype("<i2")
    # fourth word: high byte the residual in POINT:SCALE units, low byte the camera mask
    residual_byte = np.clip(np.round(residuals / INTEGER_SCALE), 1, 127).astype(np.int16)
    mask_byte = np.int16(0x1F)  # five cameras saw every valid point
    record[..., 3] = np.where(valid, (residual_byte << 8) | mask_byte, -1).astype("<i2")
    body = record.tobytes()
    body += b"\x00" * (-len(body) % _BLOCK)
    path.write_bytes(bytes(raw[:data_start]) + body)
