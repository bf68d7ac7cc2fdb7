"""A checked, pure-Python/numpy reader of the C3D container (header, parameters, point data).

Every count a file claims is compared with the bytes the file actually holds *before* anything is
allocated, every record of the parameter chain must move strictly forward inside the section (so
a corrupted chain cannot loop), and every problem is an :class:`~dmpbank.errors.InputError` naming
the file. The point data is decoded here too (one ``np.frombuffer``), not by ezc3d: ezc3d 1.7
segfaults on some malformed files, stops at 65535 frames, refuses a float POINT:FRAMES and MIPS
files (docs/mocap.md); the tests use it as an oracle. Layout facts follow the C3D user guide
(c3d.org):

* the file is a sequence of 512-byte blocks; block 1 is the header, whose byte 1 is the first block
  of the parameter section and byte 2 the key ``0x50``;
* the parameter section starts with 4 bytes: reserved, key, number of parameter blocks, processor
  type (84 Intel: little-endian IEEE; 85 DEC: little-endian integers, VAX F floats; 86 MIPS:
  big-endian IEEE);
* then group and parameter records, each ``[name length (int8, negative = locked), id (int8,
  negative = group), name, offset to the next record (int16, from the offset word), ...]``; a
  parameter continues ``[type (-1 char, 1 byte, 2 int16, 4 float), n_dims, dims (uint8 each), data,
  description length, description]``;
* the data section starts at block ``POINT:DATA_START`` and holds, per frame, ``4 * n_points`` point
  words ``(x, y, z, residual)`` followed by the frame's analog samples, as int16 scaled by
  ``POINT:SCALE`` (scale > 0) or float32 (scale < 0);
* the frame count is ``POINT:FRAMES`` (int16 read as unsigned, or float); when it is 65535 the
  count comes from ``POINT:LONG_FRAMES`` or ``TRIAL:ACTUAL_START_FIELD``/``ACTUAL_END_FIELD``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dmpbank.errors import InputError

__all__ = ["C3DLayout", "Parameter", "decode_points", "parse_c3d"]

BLOCK = 512
_KEY = 0x50
_PROCESSORS = {84: "intel", 85: "dec", 86: "mips"}
_TYPE_SIZES = {-1: 1, 1: 1, 2: 2, 4: 4}
#: Largest parameter section we accept (255 blocks is the most the 8-bit count can express).
_MAX_PARAM_BLOCKS = 255


@dataclass(frozen=True)
class Parameter:
    """One decoded C3D parameter.

    Attributes
    ----------
    type_code : int
        -1 char, 1 byte, 2 int16, 4 float.
    dims : tuple of int
        Dimensions as stored (first dimension varies fastest).
    value : numpy.ndarray or list of str
        Numbers as a flat array (Fortran order of ``dims``) or, for char parameters, the strings
        (trailing blanks and NULs removed).
    """

    type_code: int
    dims: tuple[int, ...]
    value: np.ndarray | list[str]


@dataclass(frozen=True)
class C3DLayout:
    """Where the point data lives in a checked file and how it is encoded.

    Attributes
    ----------
    path : Path
    processor : str
        ``"intel"``, ``"dec"`` or ``"mips"``.
    parameters : dict
        ``{GROUP: {NAME: Parameter}}``, names upper-case.
    n_points : int
        3D points per frame.
    n_analog_words : int
        Analog samples stored per frame (channels times samples per frame).
    n_frames : int
    first_frame : int
        Number of the first stored frame (1-based, as C3D counts).
    rate_hz : float
    scale : float
        POINT:SCALE; negative means float storage.
    data_offset : int
        Byte offset of the first frame.
    """

    path: Path
    processor: str
    parameters: dict[str, dict[str, Parameter]]
    n_points: int
    n_analog_words: int
    n_frames: int
    first_frame: int
    rate_hz: float
    scale: float
    data_offset: int
    header_events: list[tuple[str, float]] = field(default_factory=list)

    @property
    def is_float(self) -> bool:
        """True when the data section stores float32 values."""
        return self.scale < 0

    @property
    def frame_bytes(self) -> int:
        """Bytes per frame in the data section."""
        return (4 * self.n_points + self.n_analog_words) * (4 if self.is_float else 2)

    def get(self, group: str, name: str) -> Parameter | None:
        """Return a parameter or None."""
        return self.parameters.get(group, {}).get(name)

    def strings(self, group: str, name: str) -> list[str] | None:
        """Return a char parameter as a list of strings, or None if absent or not char."""
        param = self.get(group, name)
        if param is None or param.type_code != -1:
            return None
        assert isinstance(param.value, list)
        return list(param.value)

    def numbers(self, group: str, name: str) -> np.ndarray | None:
        """Return a numeric parameter as a flat float64 array, or None if absent or char."""
        param = self.get(group, name)
        if param is None or param.type_code == -1:
            return None
        assert isinstance(param.value, np.ndarray)
        return np.asarray(param.value, dtype=np.float64)


def _s8(byte: int) -> int:
    """A byte read as a signed 8-bit integer."""
    return byte - 256 if byte > 127 else byte


def _fail(path: Path, problem: str) -> InputError:
    return InputError(f"{path}: not a readable C3D file: {problem}")


def _int_dtype(processor: str, unsigned: bool = False) -> np.dtype:
    kind = "u2" if unsigned else "i2"
    return np.dtype((">" if processor == "mips" else "<") + kind)


def decode_floats(raw: bytes | np.ndarray, processor: str) -> np.ndarray:
    """Decode 32-bit floats stored by a given processor type.

    Parameters
    ----------
    raw : bytes or numpy.ndarray of uint8, shape (4 * n,)
    processor : {"intel", "dec", "mips"}

    Returns
    -------
    numpy.ndarray of float64, shape (n,)

    Notes
    -----
    A VAX F float is two little-endian 16-bit words, the first holding sign, 8-bit exponent (bias
    128) and the top 7 fraction bits, with the hidden bit read as 0.1f. Swapping the two words gives
    the IEEE bit pattern of 4 times the value; exponent 0 is zero.
    """
    buf = np.frombuffer(raw, dtype=np.uint8)
    if processor == "mips":
        return buf.view(">f4").astype(np.float64)
    if processor == "intel":
        return buf.view("<f4").astype(np.float64)
    words = buf.view("<u2").reshape(-1, 2)[:, ::-1]
    bits = np.ascontiguousarray(words).view("<u4").ravel()
    values = bits.view("<f4").astype(np.float64) / 4.0
    values[(bits & 0x7F800000) == 0] = 0.0
    return values


def _decode_value(
    data: bytes, type_code: int, dims: tuple[int, ...], processor: str
) -> np.ndarray | list[str]:
    if type_code == -1:
        text = data.decode("latin-1")
        if len(dims) <= 1:
            return [text.rstrip(" \x00")]
        width = dims[0]
        if width == 0 or not data:
            return []  # no characters: no strings, however many the other dims claim
        count = len(data) // width  # == prod(dims[1:]), bounded by the record's size
        return [text[i * width : (i + 1) * width].rstrip(" \x00") for i in range(count)]
    if type_code == 1:
        return np.frombuffer(data, dtype=np.uint8).astype(np.int64)
    if type_code == 2:
        return np.frombuffer(data, dtype=_int_dtype(processor)).astype(np.int64)
    return decode_floats(data, processor)


def _parse_records(path: Path, section: bytes, processor: str) -> dict[str, dict[str, Parameter]]:
    """Walk the group/parameter record chain of a parameter section."""
    i16 = _int_dtype(processor)
    end = len(section)
    pos = 4
    group_names: dict[int, str] = {}
    raw_params: list[tuple[int, str, Parameter]] = []
    while pos + 2 <= end:
        name_len = abs(_s8(section[pos]))
        gid = _s8(section[pos + 1])
        if name_len == 0 or gid == 0:
            break  # end of the chain (a zero record or the zero padding that follows it)
        name_end = pos + 2 + name_len
        if name_end + 2 > end:
            raise _fail(path, f"parameter record at byte {pos} runs past the parameter section")
        try:
            name = section[pos + 2 : name_end].decode("ascii").strip().upper()
        except UnicodeDecodeError:
            raise _fail(path, f"parameter record at byte {pos} has a non-ASCII name") from None
        if not name or not all(c.isprintable() for c in name):
            raise _fail(path, f"parameter record at byte {pos} has an unprintable name")
        offset = int(np.frombuffer(section, dtype=i16, count=1, offset=name_end)[0])
        nxt = name_end + offset if offset != 0 else end
        if offset != 0 and (nxt <= name_end + 1 or nxt > end):
            raise _fail(
                path, f"record {name!r} at byte {pos} points to byte {nxt}, outside the section"
            )
        body = name_end + 2
        if gid < 0:
            group_names.setdefault(-gid, name)
        else:
            if body + 2 > nxt:
                raise _fail(path, f"parameter {name!r} record is truncated")
            type_code = _s8(section[body])
            if type_code not in _TYPE_SIZES:
                raise _fail(path, f"parameter {name!r} has unknown data type {type_code}")
            n_dims = section[body + 1]
            if n_dims > 7:
                raise _fail(path, f"parameter {name!r} claims {n_dims} dimensions (at most 7)")
            dims_end = body + 2 + n_dims
            if dims_end > nxt:
                raise _fail(path, f"parameter {name!r} record is truncated")
            dims = tuple(int(d) for d in section[body + 2 : dims_end])
            n_bytes = _TYPE_SIZES[type_code] * math.prod(dims)  # prod(()) == 1: a scalar
            if dims_end + n_bytes > nxt:
                raise _fail(
                    path,
                    f"parameter {name!r} claims {n_bytes} bytes of data but its record holds "
                    f"{nxt - dims_end}",
                )
            value = _decode_value(
                bytes(section[dims_end : dims_end + n_bytes]), type_code, dims, processor
            )
            raw_params.append((gid, name, Parameter(type_code, dims, value)))
        if offset == 0:
            break
        pos = nxt
    params: dict[str, dict[str, Parameter]] = {name: {} for name in group_names.values()}
    for gid, name, param in raw_params:
        group = group_names.get(gid, f"GROUP{gid}")
        params.setdefault(group, {}).setdefault(name, param)
    return params


def _scalar(layout_params: dict[str, dict[str, Parameter]], group: str, name: str) -> float | None:
    param = layout_params.get(group, {}).get(name)
    if param is None or param.type_code == -1 or not isinstance(param.value, np.ndarray):
        return None
    if param.value.size == 0:
        return None
    return float(param.value[0])


def _unsigned16(value: float | None) -> int | None:
    """An int16 parameter that C3D means as unsigned (counts, block numbers)."""
    if value is None or not math.isfinite(value):
        return None
    return int(value) & 0xFFFF if value < 0 and value == int(value) else int(value)


def _field32(params: dict[str, dict[str, Parameter]], name: str) -> int | None:
    """TRIAL:ACTUAL_*_FIELD: two 16-bit words, low word first, read as one unsigned 32-bit."""
    param = params.get("TRIAL", {}).get(name)
    if param is None or not isinstance(param.value, np.ndarray) or param.value.size != 2:
        return None
    if not np.all(np.isfinite(param.value)):
        return None
    low, high = (int(v) & 0xFFFF for v in param.value)
    return (high << 16) | low


def _frame_count(
    path: Path, params: dict[str, dict[str, Parameter]], header_first: int, header_last: int
) -> tuple[int, int]:
    """Return (n_frames, first_frame) by the c3d.org rules; see the module docstring."""
    first = header_first
    start = _field32(params, "ACTUAL_START_FIELD")
    end = _field32(params, "ACTUAL_END_FIELD")
    frames_param = params.get("POINT", {}).get("FRAMES")
    frames: int | None = None
    if frames_param is not None and isinstance(frames_param.value, np.ndarray):
        if frames_param.value.size >= 1:
            raw = float(frames_param.value[0])
            if not math.isfinite(raw) or raw < -32768 or raw != int(raw):
                raise _fail(path, f"POINT:FRAMES is {raw!r}, not a frame count")
            frames = _unsigned16(raw) if frames_param.type_code == 2 else int(raw)
    if frames is None or frames == 65535:
        long_frames = _scalar(params, "POINT", "LONG_FRAMES")
        if long_frames is not None and math.isfinite(long_frames) and long_frames >= 0:
            frames = int(long_frames)
        elif start is not None and end is not None and end >= start:
            frames = end - start + 1
        elif frames is None:
            frames = header_last - header_first + 1
    if start is not None and header_first == 65535:
        first = start
    if frames < 0:
        raise _fail(path, f"negative frame count {frames}")
    return frames, max(first, 1)  # a few writers number the first frame 0


def parse_c3d(path: str | os.PathLike[str]) -> C3DLayout:
    """Check a C3D file's header and parameter section and return where its point data lives.

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    C3DLayout

    Raises
    ------
    InputError
        If the file is missing, is not a C3D file, or any count it claims does not fit the bytes
        it holds.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"{path}: cannot read C3D file: {exc.strerror or exc}") from None
    if not path.is_file():
        raise InputError(f"{path}: not a regular file")
    if size < 2 * BLOCK:
        raise _fail(path, f"{size} bytes is shorter than a header and one parameter block")
    try:
        with path.open("rb") as fh:
            header = fh.read(BLOCK)
            param_block = header[0]
            if header[1] != _KEY:
                raise _fail(path, f"header key byte is {header[1]:#04x}, expected 0x50")
            if param_block < 2 or param_block * BLOCK > size:
                raise _fail(path, f"parameter section at block {param_block} is outside the file")
            fh.seek((param_block - 1) * BLOCK)
            first = fh.read(BLOCK)
            processor_code = first[3]
            if processor_code not in _PROCESSORS:
                raise _fail(
                    path, f"unknown processor type {processor_code} (expected 84, 85 or 86)"
                )
            n_blocks = first[2]
            if n_blocks == 0 or n_blocks > _MAX_PARAM_BLOCKS:
                raise _fail(path, f"parameter section claims {n_blocks} blocks")
            if (param_block - 1 + n_blocks) * BLOCK > size:
                raise _fail(
                    path,
                    f"parameter section claims {n_blocks} blocks but the file ends after "
                    f"{size // BLOCK - param_block + 1}",
                )
            section = first + fh.read((n_blocks - 1) * BLOCK)
    except OSError as exc:
        raise InputError(f"{path}: cannot read C3D file: {exc.strerror or exc}") from None
    processor = _PROCESSORS[processor_code]
    u16 = _int_dtype(processor, unsigned=True)
    words = np.frombuffer(header, dtype=u16)  # word k of the guide is words[k - 1]
    header_points = int(words[1])
    header_analog_words = int(words[2])
    header_first, header_last = int(words[3]), int(words[4])
    header_scale = float(decode_floats(header[12:16], processor)[0])
    header_data_start = int(words[8])
    header_rate = float(decode_floats(header[20:24], processor)[0])
    params = _parse_records(path, section, processor)

    if "POINT" not in params:
        raise _fail(path, "the parameter section has no POINT group")
    # The guide requires the header's copies (words 2 and 9) to equal the parameters: a mismatch
    # leaves the frame layout or the data's place unknown, so it is refused.
    n_points = _unsigned16(_scalar(params, "POINT", "USED"))
    if n_points is None:
        n_points = header_points
    elif n_points != header_points:
        raise _fail(
            path, f"POINT:USED is {n_points} but the header (word 2) says {header_points} points"
        )
    scale = _scalar(params, "POINT", "SCALE")
    if scale is None:
        scale = header_scale
    if not math.isfinite(scale) or scale == 0.0:
        raise _fail(path, f"POINT:SCALE is {scale!r}")
    if math.isfinite(header_scale) and header_scale != 0 and (header_scale < 0) != (scale < 0):
        raise _fail(
            path,
            f"header scale {header_scale:g} and POINT:SCALE {scale:g} disagree on the storage "
            "format (integer or float)",
        )
    data_start = _unsigned16(_scalar(params, "POINT", "DATA_START"))
    if data_start is None:
        data_start = header_data_start
    elif data_start != header_data_start:
        raise _fail(
            path,
            f"POINT:DATA_START is block {data_start} but the header (word 9) says "
            f"{header_data_start}",
        )
    if data_start < param_block + n_blocks:
        raise _fail(
            path,
            f"data section at block {data_start} overlaps the parameter section "
            f"(blocks {param_block}-{param_block + n_blocks - 1})",
        )
    rate = _scalar(params, "POINT", "RATE")
    if rate is None:
        rate = header_rate
    if not math.isfinite(rate) or rate <= 0 or rate > 1e6:
        raise _fail(path, f"point rate is {rate!r} Hz")
    n_frames, first_frame = _frame_count(path, params, header_first, header_last)

    # Analog layout: only its size per frame matters for the points, but a file whose analog
    # parameters contradict each other is corrupt (and crashes other readers), so check them.
    n_analog_words = header_analog_words
    n_channels = _unsigned16(_scalar(params, "ANALOG", "USED"))
    if n_channels:
        analog_rate = _scalar(params, "ANALOG", "RATE")
        if analog_rate is not None and math.isfinite(analog_rate) and analog_rate > 0:
            per_frame = analog_rate / rate
            if abs(per_frame - round(per_frame)) > 1e-6 or round(per_frame) < 1:
                raise _fail(path, f"analog rate {analog_rate:g} Hz is not a multiple of {rate:g}")
            expected = n_channels * round(per_frame)
            if n_points or n_frames:
                if header_analog_words != expected:
                    raise _fail(
                        path,
                        f"header stores {header_analog_words} analog samples per frame but "
                        f"ANALOG:USED x rate ratio gives {expected}",
                    )
        for name in ("SCALE", "OFFSET"):
            param = params.get("ANALOG", {}).get(name)
            count = 0 if param is None or param.type_code == -1 else len(param.value)
            if count < n_channels:
                raise _fail(path, f"ANALOG:{name} has {count} values for {n_channels} channels")
    elif header_analog_words and n_channels == 0 and "ANALOG" in params:
        raise _fail(
            path, f"header stores {header_analog_words} analog samples per frame but ANALOG:USED=0"
        )

    data_offset = (data_start - 1) * BLOCK
    bytes_per_value = 4 if scale < 0 else 2
    frame_bytes = (4 * n_points + n_analog_words) * bytes_per_value
    needed = n_frames * frame_bytes
    available = size - data_offset
    if needed > available:
        raise _fail(
            path,
            f"it claims {n_frames} frames of {n_points} points and {n_analog_words} analog "
            f"samples ({needed} bytes from block {data_start}) but holds {max(available, 0)}",
        )

    header_events: list[tuple[str, float]] = []
    if int(words[149]) == 12345 or int(words[150]) > 0:
        n_events = min(int(words[150]), 18)
        times = decode_floats(header[152 * 2 : 152 * 2 + 18 * 4], processor)  # words 153-188
        for k in range(n_events):
            at = 198 * 2 + 4 * k  # labels: words 199-234, 4 characters each
            label = header[at : at + 4].decode("latin-1").strip(" \x00")
            if math.isfinite(times[k]):
                header_events.append((label, float(times[k])))

    return C3DLayout(
        path=path,
        processor=processor,
        parameters=params,
        n_points=n_points,
        n_analog_words=n_analog_words,
        n_frames=n_frames,
        first_frame=first_frame,
        rate_hz=rate,
        scale=scale,
        data_offset=data_offset,
        header_events=header_events,
    )


def decode_points(layout: C3DLayout) -> tuple[np.ndarray, np.ndarray]:
    """Read the point data of a checked file.

    Parameters
    ----------
    layout : C3DLayout
        From :func:`parse_c3d` (which guarantees the bytes exist).

    Returns
    -------
    xyz : numpy.ndarray, shape (n_frames, n_points, 3)
        Coordinates in the file's units (``POINT:SCALE`` applied for integer storage).
    valid : numpy.ndarray of bool, shape (n_frames, n_points)
        False where the residual word is negative (the C3D mark of an invalid sample) or a
        coordinate is not finite.
    """
    n_frames, n_points = layout.n_frames, layout.n_points
    words_per_frame = 4 * n_points + layout.n_analog_words
    count = n_frames * words_per_frame
    if count == 0:
        return np.zeros((n_frames, n_points, 3)), np.zeros((n_frames, n_points), dtype=bool)
    bytes_per_value = 4 if layout.is_float else 2
    with layout.path.open("rb") as fh:
        fh.seek(layout.data_offset)
        raw = fh.read(count * bytes_per_value)
    if len(raw) != count * bytes_per_value:
        raise _fail(layout.path, "the data section is shorter than its header claims")
    if layout.is_float:
        values = decode_floats(raw, layout.processor)
    else:
        values = np.frombuffer(raw, dtype=_int_dtype(layout.processor)).astype(np.float64)
    frames = values.reshape(n_frames, words_per_frame)[:, : 4 * n_points]
    frames = frames.reshape(n_frames, n_points, 4)
    xyz = frames[:, :, :3]
    residual = frames[:, :, 3]
    if not layout.is_float:
        xyz = xyz * layout.scale
    else:
        xyz = xyz.copy()
    with np.errstate(invalid="ignore"):
        valid = (residual >= 0) & np.isfinite(xyz).all(axis=2) & np.isfinite(residual)
    return xyz, valid
