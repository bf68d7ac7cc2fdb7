"""A corpus of malformed C3D files: each read must end in a Recording or an InputError.

The files are derived from valid ones (written by the test writer and by ezc3d) and read in a
child process under an address-space limit, so a segfault, a hang or an allocation of what a
corrupted header claims fails the test instead of the test run.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path
from typing import Any

import ezc3d
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dmpbank.errors import InputError
from dmpbank.mocap import read_c3d

from .mocap_c3d_writer import C3DSpec, Param, float_param, int_param, write_c3d

DRIVER = Path(__file__).with_name("mocap_read_driver.py")
MEMORY_LIMIT = 3 * 1024**3  # far below what the absurd counts claim
TIMEOUT_S = 90


def _valid_spec(**changes: Any) -> C3DSpec:
    rng = np.random.default_rng(7)
    pts = rng.uniform(-500, 500, size=(90, 6, 3))
    pts[5:9, 1] = np.nan
    base = C3DSpec(
        points_mm=pts,
        labels=["C7", "IJ", "RSHO", "LSHO", "RWRR", "RWRU"],
        events=[("reaching-start", "Right", 0.2), ("reaching-end", "Right", 1.1)],
        n_analog=2,
        analog_per_frame=3,
    )
    return dataclasses.replace(base, **changes)


def _ezc3d_valid(path: Path) -> Path:
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = np.array([60.0])
    c["parameters"]["POINT"]["LABELS"]["value"] = ["A", "B"]
    data = np.ones((4, 2, 50))
    data[:3] = np.random.default_rng(3).normal(size=(3, 2, 50))
    c["data"]["points"] = data
    c.add_event([0, 0.5], "Right", "x")
    c.write(str(path))
    return path


def _build_corpus(root: Path) -> list[Path]:
    files: list[Path] = []

    def emit(name: str, data: bytes) -> None:
        path = root / f"{len(files):04d}_{name}.c3d"
        path.write_bytes(data)
        files.append(path)

    rng = np.random.default_rng(2024)
    sources = {
        "float": write_c3d(root / "src_float.c3d", _valid_spec()).read_bytes(),
        "int": write_c3d(root / "src_int.c3d", _valid_spec(integer=True)).read_bytes(),
        "dec": write_c3d(root / "src_dec.c3d", _valid_spec(processor="dec")).read_bytes(),
        "mips": write_c3d(root / "src_mips.c3d", _valid_spec(processor="mips")).read_bytes(),
        "ezc3d": _ezc3d_valid(root / "src_ezc3d.c3d").read_bytes(),
    }
    for name, data in sources.items():
        files.append(root / f"src_{name}.c3d")
        # Truncated at many offsets, including inside the header and the parameter section.
        cuts = {0, 1, 2, 4, 100, 511, 512, 513, 516, 600, 1023, 1024, 1025, len(data) - 1}
        cuts |= {int(c) for c in np.linspace(0, len(data) - 1, 25)}
        for cut in sorted(cuts):
            emit(f"{name}_trunc{cut}", data[:cut])
        # Flipped header bytes: every byte of the 12-word header record and of the event area.
        for pos in [*range(24), *range(296, 310), *range(396, 404)]:
            mutated = bytearray(data)
            mutated[pos] ^= 0xFF
            emit(f"{name}_hdrflip{pos}", bytes(mutated))
        # Flipped parameter bytes: every byte of the first parameter block (xor and random).
        for pos in range(512, 1024):
            mutated = bytearray(data)
            mutated[pos] ^= 0xFF if pos % 2 else int(rng.integers(1, 256))
            emit(f"{name}_parflip{pos}", bytes(mutated))
        # Random garbage in the data section and random multi-byte damage anywhere.
        for k in range(10):
            mutated = bytearray(data)
            for pos in rng.integers(0, len(data), size=8):
                mutated[int(pos)] = int(rng.integers(0, 256))
            emit(f"{name}_random{k}", bytes(mutated))

    pr = "intel"
    # Empty groups, or a parameter section without the POINT group.
    empty = _valid_spec()
    empty.overrides = {}
    emit("no_point_group", _replace_groups(empty, root, {"EMPTY": [], "ANALOG": []}))
    emit("only_empty_groups", _replace_groups(empty, root, {"A": [], "B": [], "C": []}))
    # Zero frames, zero points.
    zero = _valid_spec(points_mm=np.zeros((0, 6, 3)))
    emit("zero_frames", write_c3d(root / "tmp.c3d", zero).read_bytes())
    nopts = _valid_spec(points_mm=np.zeros((10, 0, 3)), labels=[])
    emit("zero_points", write_c3d(root / "tmp.c3d", nopts).read_bytes())
    # Absurd counts in parameters and in the header.
    absurd: dict[str, dict[str, list[Param]]] = {
        "used_huge": {"POINT": [int_param("USED", -1, pr)]},
        "frames_huge": {"POINT": [int_param("FRAMES", 32767, pr)]},
        "frames_float_huge": {"POINT": [float_param("FRAMES", 4.0e9, pr)]},
        "frames_nan": {"POINT": [float_param("FRAMES", float("nan"), pr)]},
        "frames_negative": {"POINT": [float_param("FRAMES", -5.0, pr)]},
        "long_frames_huge": {
            "POINT": [int_param("FRAMES", -1, pr), float_param("LONG_FRAMES", 1.0e12, pr)]
        },
        "data_start_huge": {"POINT": [int_param("DATA_START", -1, pr)]},
        "data_start_zero": {"POINT": [int_param("DATA_START", 1, pr)]},
        "rate_zero": {"POINT": [float_param("RATE", 0.0, pr)]},
        "rate_inf": {"POINT": [float_param("RATE", float("inf"), pr)]},
        "scale_zero": {"POINT": [float_param("SCALE", 0.0, pr)]},
        "scale_sign": {"POINT": [float_param("SCALE", 0.1, pr)]},
        "analog_used_huge": {"ANALOG": [int_param("USED", -1, pr)]},
        "analog_scale_empty": {"ANALOG": [Param("SCALE", 4, (0,), b"")]},
        "analog_offset_short": {"ANALOG": [int_param("OFFSET", [0], pr)]},
        "analog_rate_odd": {"ANALOG": [float_param("RATE", 61.0, pr)]},
        "event_times_odd": {"EVENT": [float_param("TIMES", [0.0, 1.0, 2.0], pr)]},
        "trial_huge": {
            "POINT": [int_param("FRAMES", -1, pr)],
            "TRIAL": [
                int_param("ACTUAL_START_FIELD", [1, 0], pr),
                int_param("ACTUAL_END_FIELD", [-1, -1], pr),
            ],
        },
    }
    for name, overrides in absurd.items():
        emit(name, write_c3d(root / "tmp.c3d", _valid_spec(overrides=overrides)).read_bytes())
    emit(
        "empty_analog_scale_writer",
        write_c3d(root / "tmp.c3d", _valid_spec(analog_scale=[])).read_bytes(),
    )
    for word, value in {2: 65535, 3: 65535, 5: 65535, 9: 65535, 9 + 100: 0, 1: 0x50FF}.items():
        spec = _valid_spec(header_words={word: value})
        emit(f"header_word{word}", write_c3d(root / "tmp.c3d", spec).read_bytes())
    # Parameter dimensions claiming far more than the section holds.
    big = _valid_spec(extra_groups={"X": [Param("BIG", 4, (255, 255, 255, 255), b"\x00" * 16)]})
    emit("param_dims_huge", write_c3d(root / "tmp.c3d", big).read_bytes())
    # A char parameter of zero-width strings, as many as the dims can claim (255**6): no data.
    strings = _valid_spec(overrides={"POINT": [Param("LABELS", -1, (0,) + (255,) * 6, b"")]})
    emit("char_dims_zero_width", write_c3d(root / "tmp.c3d", strings).read_bytes())
    strings = _valid_spec(overrides={"POINT": [Param("UNITS", -1, (0, 255, 255, 255), b"")]})
    emit("units_zero_width", write_c3d(root / "tmp.c3d", strings).read_bytes())
    # Parameter block count larger than the file.
    for name, count in (("param_blocks_huge", 255), ("param_blocks_zero", 0)):
        mutated = bytearray(sources["float"])
        mutated[514] = count
        emit(name, bytes(mutated))
    # Not C3D at all.
    emit("empty", b"")
    emit("text", b"This is not a C3D file.\n" * 100)
    emit("zeros", b"\x00" * 4096)
    emit("random", rng.integers(0, 256, size=5000, dtype=np.uint8).tobytes())
    emit("ones", b"\xff" * 4096)
    return files


def _replace_groups(spec: C3DSpec, root: Path, groups: dict[str, list[Param]]) -> bytes:
    """A valid file whose parameter section is replaced by ``groups`` (same block count)."""
    from .mocap_c3d_writer import build_parameter_section

    data = bytearray(write_c3d(root / "tmp.c3d", spec).read_bytes())
    section = build_parameter_section(groups, "intel") if groups else b""
    n_blocks = data[514]
    block = bytearray(n_blocks * 512)
    block[0:4] = data[512:516]
    block[4 : 4 + len(section)] = section
    data[512 : 512 + n_blocks * 512] = block
    return bytes(data)


def test_malformed_corpus_never_crashes(tmp_path):
    files = _build_corpus(tmp_path)
    assert len(files) > 2000
    listing = tmp_path / "files.txt"
    listing.write_text("\n".join(str(p) for p in files) + "\n", encoding="utf-8")
    try:
        proc = subprocess.run(
            [sys.executable, str(DRIVER), str(listing), str(MEMORY_LIMIT)],
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
        )
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else exc.stdout or ""
        last = [ln for ln in out.splitlines() if ln.startswith("START")][-1:]
        pytest.fail(f"reading the corpus hung (timeout {TIMEOUT_S} s); last: {last}")
    lines = proc.stdout.splitlines()
    if proc.returncode != 0:
        started = [ln for ln in lines if ln.startswith("START")]
        pytest.fail(
            f"the reader process died with code {proc.returncode} on "
            f"{started[-1] if started else '?'}; stderr: {proc.stderr[-2000:]}"
        )
    results = {ln.split("\t")[1]: ln.split("\t") for ln in lines if not ln.startswith("START")}
    assert len(results) == len(files), "some files produced no result"
    others = [r for r in results.values() if r[0] not in ("OK", "INPUTERROR")]
    assert not others, f"{len(others)} reads ended otherwise, e.g. {others[:5]}"
    for r in results.values():
        if r[0] == "INPUTERROR":
            assert Path(r[1]).name in r[2], f"message does not name the file: {r}"
    outcome = {Path(k).name: v[0] for k, v in results.items()}
    # The sources are valid; the files with a clear defect must be refused.
    for name in ("src_float", "src_int", "src_dec", "src_mips", "src_ezc3d"):
        assert outcome[f"{name}.c3d"] == "OK"
    must_fail = [
        "empty",
        "text",
        "zeros",
        "ones",
        "zero_frames",
        "zero_points",
        "no_point_group",
        "only_empty_groups",
        "analog_scale_empty",
        "empty_analog_scale_writer",
        "frames_huge",
        "frames_float_huge",
        "long_frames_huge",
        "trial_huge",
        "used_huge",
        "data_start_huge",
        "param_dims_huge",
        "param_blocks_huge",
        "param_blocks_zero",
        "rate_zero",
        "scale_zero",
        "scale_sign",
        "analog_used_huge",
        "float_trunc600",
        "int_trunc1024",
    ]
    by_suffix = {name.split("_", 1)[1].removesuffix(".c3d"): v for name, v in outcome.items()}
    for name in must_fail:
        assert by_suffix[name] == "INPUTERROR", f"{name} was not refused"
    n_ok = sum(v == "OK" for v in outcome.values())
    n_err = sum(v == "INPUTERROR" for v in outcome.values())
    assert n_ok + n_err == len(files)


@pytest.fixture(scope="module")
def valid_bytes(tmp_path_factory) -> bytes:
    root = tmp_path_factory.mktemp("valid")
    return write_c3d(root / "v.c3d", _valid_spec(processor="dec", integer=True)).read_bytes()


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    edits=st.lists(st.tuples(st.integers(0, 4095), st.integers(0, 255)), min_size=1, max_size=6),
    cut=st.one_of(st.none(), st.integers(0, 6000)),
)
def test_random_damage_is_refused_or_read(tmp_path, valid_bytes, edits, cut):
    """Property: any damage to the header or parameters ends in a Recording or an InputError."""
    data = bytearray(valid_bytes)
    for pos, value in edits:
        if pos < len(data):
            data[pos] = value
    path = tmp_path / "damaged.c3d"
    path.write_bytes(bytes(data[:cut]) if cut is not None else bytes(data))
    try:
        rec = read_c3d(path)
    except InputError as exc:
        assert "damaged.c3d" in str(exc)
    else:
        assert rec.points.ndim == 3 and rec.points.shape[2] == 3
