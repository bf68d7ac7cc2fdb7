"""A minimal C3D writer for tests: the cases ezc3d does not write.

ezc3d (1.7) always writes float storage on an Intel processor, and stores POINT:FRAMES as a
16-bit integer; real files also come as scaled integers, from DEC and MIPS processors, with labels
continued in LABELS2, with vendor model outputs, analog channels and long frame counts. This writer
produces those from the format description (c3d.org), independently of the reader under test;
its files are also read with ezc3d in the tests, so writer and reader cannot share a mistake.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

PROCESSOR_CODES = {"intel": 84, "dec": 85, "mips": 86}


def float_bytes(values: np.ndarray | list[float], processor: str) -> bytes:
    """Encode float32 values for a processor (DEC: VAX F floats)."""
    arr = np.asarray(values, dtype=np.float64).ravel()
    if processor == "mips":
        return arr.astype(">f4").tobytes()
    if processor == "intel":
        return arr.astype("<f4").tobytes()
    bits = (arr * 4.0).astype("<f4").view("<u4")
    hi = (bits >> 16).astype("<u2")
    lo = (bits & 0xFFFF).astype("<u2")
    return np.stack([hi, lo], axis=1).astype("<u2").tobytes()


def int_bytes(values: np.ndarray | list[int], processor: str) -> bytes:
    arr = np.asarray(values).ravel().astype(np.int64)
    return arr.astype(">i2" if processor == "mips" else "<i2").tobytes()


@dataclass
class Param:
    name: str
    type_code: int  # -1 char, 1 byte, 2 int, 4 float
    dims: tuple[int, ...]
    data: bytes


def char_param(name: str, strings: list[str] | str) -> Param:
    if isinstance(strings, str):
        raw = strings.encode("latin-1")
        return Param(name, -1, (len(raw),), raw)
    width = max([len(s) for s in strings] + [1])
    raw = b"".join(s.encode("latin-1").ljust(width) for s in strings)
    return Param(name, -1, (width, len(strings)), raw)


def int_param(name: str, values: list[int] | int, processor: str) -> Param:
    vals = [values] if isinstance(values, int) else list(values)
    dims = () if isinstance(values, int) else (len(vals),)
    return Param(name, 2, dims, int_bytes(vals, processor))


def float_param(
    name: str, values: list[float] | float, processor: str, dims: tuple[int, ...] | None = None
) -> Param:
    vals = [values] if isinstance(values, float | int) else list(values)
    if dims is None:
        dims = () if isinstance(values, float | int) else (len(vals),)
    return Param(name, 4, dims, float_bytes(vals, processor))


@dataclass
class C3DSpec:
    """What to write. ``points_mm`` is (n_frames, n_points, 3); NaN = invalid sample."""

    points_mm: np.ndarray
    labels: list[str]
    rate_hz: float = 60.0
    processor: str = "intel"
    integer: bool = False
    scale: float = 0.1  # mm per integer step (integer storage)
    units: str | None = "mm"
    events: list[tuple[str, str, float]] = field(default_factory=list)  # label, context, time_s
    first_frame: int = 1
    vendor: dict[str, list[str]] = field(default_factory=dict)  # POINT:ANGLES etc.
    n_analog: int = 0
    analog_per_frame: int = 2
    analog_scale: list[float] | None = None  # None -> one per channel
    frames_as_float: bool = False  # POINT:FRAMES stored as a float (>65535 frames)
    trial_fields: bool = False  # TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD
    labels_chunk: int = 255  # split labels into LABELS, LABELS2, ... of this size
    extra_groups: dict[str, list[Param]] = field(default_factory=dict)
    #: Replace (or add) parameters by name, e.g. {"POINT": [int_param("USED", 9999, "intel")]}.
    overrides: dict[str, list[Param]] = field(default_factory=dict)
    #: Header words (1-based) to overwrite with unsigned 16-bit values after writing.
    header_words: dict[int, int] = field(default_factory=dict)


def _record(name: str, gid: int, body: bytes, last: bool = False) -> bytes:
    raw = name.encode("ascii")
    offset = 0 if last else 2 + len(body)
    return struct.pack("<bb", len(raw), gid) + raw + struct.pack("<h", offset) + body


def _fix_endian(rec: bytes, processor: str) -> bytes:
    if processor != "mips":
        return rec
    n = abs(struct.unpack("b", rec[0:1])[0])
    off = struct.unpack("<h", rec[2 + n : 4 + n])[0]
    return rec[: 2 + n] + struct.pack(">h", off) + rec[4 + n :]


def build_parameter_section(groups: dict[str, list[Param]], processor: str) -> bytes:
    records: list[bytes] = []
    for gid, (gname, params) in enumerate(groups.items(), start=1):
        records.append(_record(gname, -gid, b"\x00"))
        for p in params:
            body = struct.pack("<bB", p.type_code, len(p.dims)) + bytes(p.dims) + p.data + b"\x00"
            records.append(_record(p.name, gid, body))
    # make the last record terminate the chain
    last = records[-1]
    n = abs(struct.unpack("b", last[0:1])[0])
    records[-1] = last[: 2 + n] + struct.pack("<h", 0) + last[4 + n :]
    records = [_fix_endian(r, processor) for r in records]
    return b"".join(records)


def write_c3d(path: str | Path, spec: C3DSpec) -> Path:
    path = Path(path)
    pr = spec.processor
    pts = np.asarray(spec.points_mm, dtype=np.float64)
    n_frames, n_points, _ = pts.shape
    scale = abs(spec.scale) if spec.integer else -abs(spec.scale if spec.scale else 1.0)
    analog_words = spec.n_analog * spec.analog_per_frame

    def params_for(data_start: int) -> dict[str, list[Param]]:
        point: list[Param] = [
            int_param("USED", n_points, pr),
            float_param("SCALE", scale, pr),
            float_param("RATE", spec.rate_hz, pr),
            int_param("DATA_START", data_start, pr),
        ]
        if spec.frames_as_float:
            point.append(float_param("FRAMES", float(n_frames), pr))
        else:
            point.append(int_param("FRAMES", min(n_frames, 65535), pr))
        if spec.units is not None:
            point.append(char_param("UNITS", spec.units))
        chunks = [
            spec.labels[i : i + spec.labels_chunk]
            for i in range(0, len(spec.labels), spec.labels_chunk)
        ] or [[]]
        for k, chunk in enumerate(chunks):
            point.append(char_param("LABELS" if k == 0 else f"LABELS{k + 1}", chunk))
        for name, labels in spec.vendor.items():
            point.append(char_param(name, labels))
        analog: list[Param] = [
            int_param("USED", spec.n_analog, pr),
            float_param("RATE", spec.rate_hz * (spec.analog_per_frame if spec.n_analog else 1), pr),
        ]
        if spec.n_analog:
            sc = spec.analog_scale if spec.analog_scale is not None else [1.0] * spec.n_analog
            analog.append(char_param("LABELS", [f"A{i}" for i in range(spec.n_analog)]))
            if sc:
                analog.append(float_param("SCALE", sc, pr))
            else:
                analog.append(Param("SCALE", 4, (0,), b""))
            analog.append(int_param("OFFSET", [0] * spec.n_analog, pr))
            analog.append(float_param("GEN_SCALE", 1.0, pr))
        groups: dict[str, list[Param]] = {"POINT": point, "ANALOG": analog}
        if spec.trial_fields:
            end = spec.first_frame + n_frames - 1
            groups["TRIAL"] = [
                int_param(
                    "ACTUAL_START_FIELD", [spec.first_frame & 0xFFFF, spec.first_frame >> 16], pr
                ),
                int_param("ACTUAL_END_FIELD", [end & 0xFFFF, end >> 16], pr),
            ]
        if spec.events:
            times = []
            for _, _, t in spec.events:
                t_abs = t + (spec.first_frame - 1) / spec.rate_hz
                times += [math.floor(t_abs / 60.0), t_abs - 60.0 * math.floor(t_abs / 60.0)]
            groups["EVENT"] = [
                int_param("USED", len(spec.events), pr),
                float_param("TIMES", times, pr, dims=(2, len(spec.events))),
                char_param("LABELS", [e[0] for e in spec.events]),
                char_param("CONTEXTS", [e[1] for e in spec.events]),
            ]
        groups.update(spec.extra_groups)
        for gname, params in spec.overrides.items():
            kept = [p for p in groups.get(gname, []) if p.name not in {q.name for q in params}]
            groups[gname] = kept + list(params)
        return groups

    section = build_parameter_section(params_for(0), pr)
    n_blocks = math.ceil((4 + len(section)) / 512)
    data_start = 2 + n_blocks
    section = build_parameter_section(params_for(data_start), pr)
    assert math.ceil((4 + len(section)) / 512) == n_blocks

    u16 = ">u2" if pr == "mips" else "<u2"
    header = bytearray(512)
    header[0] = 2
    header[1] = 0x50
    words = {
        2: n_points,
        3: analog_words,
        4: min(spec.first_frame, 65535),
        5: min(spec.first_frame + n_frames - 1, 65535),
        6: 10,
        9: data_start,
        10: spec.analog_per_frame if spec.n_analog else 0,
    }
    for w, v in words.items():
        header[(w - 1) * 2 : w * 2] = np.array([v], dtype=u16).tobytes()
    header[12:16] = float_bytes([scale], pr)
    header[20:24] = float_bytes([spec.rate_hz], pr)
    header[298:300] = np.array([12345], dtype=u16).tobytes()  # word 150
    for w, v in spec.header_words.items():
        header[(w - 1) * 2 : w * 2] = np.array([v], dtype=u16).tobytes()

    pblock = bytearray(n_blocks * 512)
    pblock[0:4] = bytes([1, 0x50, n_blocks, PROCESSOR_CODES[pr]])
    pblock[4 : 4 + len(section)] = section

    invalid = np.asarray(~np.isfinite(pts).all(axis=2))
    frame = np.zeros((n_frames, n_points, 4))
    frame[:, :, :3] = np.where(invalid[:, :, None], 0.0, pts)
    frame[:, :, 3] = np.where(invalid, -1.0, 0.0)
    analog = np.zeros((n_frames, analog_words))
    if spec.integer:
        frame[:, :, :3] = np.round(frame[:, :, :3] / scale)
        if np.abs(frame).max(initial=0) > 32767:
            raise ValueError("values do not fit integer storage at this scale")
        data = np.concatenate([frame.reshape(n_frames, 4 * n_points), analog], axis=1)
        payload = int_bytes(data, pr)
    else:
        data = np.concatenate([frame.reshape(n_frames, 4 * n_points), analog], axis=1)
        payload = float_bytes(data, pr)
    pad = (-len(payload)) % 512
    path.write_bytes(bytes(header) + bytes(pblock) + payload + b"\x00" * pad)
    return path
