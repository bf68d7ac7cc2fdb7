"""Damaged, truncated, foreign and incomplete files; the atomic write under SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest

from dmpbank.dataset import PointCloud, load_dataset, verify_dataset
from dmpbank.dataset._hdf5 import _set_attr
from dmpbank.dataset._verify import content_hash, snapshot_file
from dmpbank.errors import InputError

from .conftest import assert_same_clouds

REPO = Path(__file__).resolve().parents[2]


def reseal(path: Path) -> None:
    """Store the content hash of the file as it now is (to isolate a structural problem)."""
    with h5py.File(path, "r+") as f:
        snap = snapshot_file(f, path.stat().st_size)
        assert not snap.problems
        _set_attr(f, "content_sha256", content_hash(snap.nodes))


def edited(good: Path, tmp_path: Path, edit: Callable[[h5py.File], None], seal: bool) -> Path:
    path = tmp_path / "edited.h5"
    path.write_bytes(good.read_bytes())
    with h5py.File(path, "r+") as f:
        edit(f)
    if seal:
        reseal(path)
    return path


def assert_refused(path: Path, *fragments: str) -> None:
    """verify reports the problem and load raises an InputError naming the file and it."""
    report = verify_dataset(path)
    assert not report.ok
    text = "\n".join(report.problems)
    for fragment in fragments:
        assert fragment in text, text
    with pytest.raises(InputError) as info:
        load_dataset(path)
    message = str(info.value)
    assert str(path) in message and fragments[0] in message, message


def test_good_file_verifies(good_file: Path) -> None:
    report = verify_dataset(good_file)
    assert report.ok and report.problems == []
    assert report.stored_sha256 == report.computed_sha256 == report.content_sha256
    assert len(report.computed_sha256 or "") == 64


def _chunk_offsets(path: Path) -> list[tuple[str, int, int]]:
    """(dataset, byte offset, size) of the first chunk of every dataset."""
    out: list[tuple[str, int, int]] = []

    def visit(name: str, obj: object) -> None:
        if isinstance(obj, h5py.Dataset) and obj.id.get_num_chunks():
            info = obj.id.get_chunk_info(0)
            out.append((name, info.byte_offset, info.size))

    with h5py.File(path) as f:
        f.visititems(visit)
    return out


def _flip(data: bytes, offset: int, mask: int = 0xFF) -> bytes:
    damaged = bytearray(data)
    damaged[offset] ^= mask
    return bytes(damaged)


def test_flipped_chunk_bytes_are_always_caught(
    tmp_path: Path, good_file: Path, clouds: list[PointCloud]
) -> None:
    original = good_file.read_bytes()
    chunks = _chunk_offsets(good_file)
    rng = np.random.default_rng(11)
    picks = rng.choice(len(chunks), size=10, replace=False)
    path = tmp_path / "flipped.h5"
    for k in picks:
        name, offset, size = chunks[k]
        where = offset + int(rng.integers(0, size))
        path.write_bytes(_flip(original, where, int(rng.integers(1, 256))))
        with pytest.raises(InputError, match="damaged"):
            load_dataset(path)
        report = verify_dataset(path)
        assert not report.ok and any(name in p for p in report.problems), (name, report.problems)


def test_flipped_bytes_anywhere_never_give_wrong_numbers(
    tmp_path: Path, good_file: Path, clouds: list[PointCloud]
) -> None:
    """Each flip either fails load/verify with a clear error or changes nothing at all."""
    original = good_file.read_bytes()
    good_sha256 = load_dataset(good_file).content_sha256
    rng = np.random.default_rng(5)
    header = range(0, 4096, 171)  # superblock, root object header and attributes
    anywhere = rng.integers(0, len(original), 24)
    path = tmp_path / "flipped.h5"
    outcomes = {"refused": 0, "harmless": 0}
    for offset in [*header, *anywhere.tolist()]:
        path.write_bytes(_flip(original, int(offset), int(rng.integers(1, 256))))
        try:
            data = load_dataset(path)
        except InputError as exc:
            assert str(path) in str(exc)
            assert not verify_dataset(path).ok, offset
            outcomes["refused"] += 1
            continue
        # loading succeeded, so the file passed every check verify makes
        assert data.content_sha256 == good_sha256
        assert_same_clouds(clouds, data.clouds)
        outcomes["harmless"] += 1
    assert outcomes["refused"] > 10, outcomes  # the header sweep hits live metadata


@pytest.mark.parametrize("fraction", [0.0, 0.001, 0.01, 0.25, 0.5, 0.9, 0.999])
def test_truncated_copies_are_refused(tmp_path: Path, good_file: Path, fraction: float) -> None:
    original = good_file.read_bytes()
    path = tmp_path / "truncated.h5"
    path.write_bytes(original[: int(fraction * len(original))])
    report = verify_dataset(path)
    assert not report.ok and report.computed_sha256 is None
    with pytest.raises(InputError, match="damaged or invalid"):
        load_dataset(path)


def test_last_byte_missing_is_refused(tmp_path: Path, good_file: Path) -> None:
    path = tmp_path / "short.h5"
    path.write_bytes(good_file.read_bytes()[:-1])
    assert_refused(path, "not a readable HDF5 file")


def test_not_hdf5_and_missing_files(tmp_path: Path) -> None:
    text = tmp_path / "notes.h5"
    text.write_text("hello\n")
    assert_refused(text, "not a readable HDF5 file")
    with pytest.raises(InputError, match="no dataset at"):
        verify_dataset(tmp_path / "nothing.h5")
    with pytest.raises(InputError, match="no dataset at"):
        load_dataset(tmp_path / "nothing.h5")
    with pytest.raises(InputError, match="is not a file"):
        verify_dataset(tmp_path)


def test_other_hdf5_file_is_not_a_dataset(tmp_path: Path) -> None:
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["x"] = np.arange(3)
    assert_refused(path, "not a dmpbank dataset")


@pytest.mark.parametrize("seal", [True, False])
@pytest.mark.parametrize("version", [2, 0])
def test_other_schema_version(tmp_path: Path, good_file: Path, version: int, seal: bool) -> None:
    path = edited(
        good_file, tmp_path, lambda f: f.attrs.modify("schema_version", np.int64(version)), seal
    )
    assert_refused(path, f"schema_version {version}", "reads schema_version 1")


EDITS: dict[str, tuple[Callable[[h5py.File], None], str]] = {
    "column": (lambda f: f.__delitem__("hammering/hammering/table/key"), "missing column 'key'"),
    "variant": (
        lambda f: f.__delitem__("hammering/hammering/dmp/position-paper"),
        "missing DMP variant 'position-paper'",
    ),
    "group": (lambda f: f.__delitem__("screwing/homing"), "/screwing/homing: missing point-cloud"),
    "meta attribute": (
        lambda f: f["handling-goods/homing/dmp/paper"].attrs.__delitem__("sigma"),
        "missing field 'sigma'",
    ),
    "field dataset": (
        lambda f: f.__delitem__("screwing/screwing/dmp/orientation/weights"),
        "missing field 'weights'",
    ),
    "cloud attribute": (
        lambda f: f["hammering/homing"].attrs.__delitem__("n_records"),
        "attribute 'n_records' is missing",
    ),
    "provenance": (lambda f: f.attrs.__delitem__("provenance"), "provenance is missing"),
}


@pytest.mark.parametrize("what", sorted(EDITS))
def test_missing_parts_are_refused(tmp_path: Path, good_file: Path, what: str) -> None:
    edit, message = EDITS[what]
    assert_refused(edited(good_file, tmp_path, edit, seal=True), message)
    # unsealed, the hash mismatch is reported as well
    report = verify_dataset(edited(good_file, tmp_path, edit, seal=False))
    assert any("content hash mismatch" in p for p in report.problems)


def test_inconsistent_shapes_are_refused(tmp_path: Path, good_file: Path) -> None:
    def shorten(f: h5py.File) -> None:
        values = f["hammering/hammering/dmp/position/weights"][()]
        del f["hammering/hammering/dmp/position/weights"]
        f.create_dataset(
            "hammering/hammering/dmp/position/weights",
            data=values[:-1],
            chunks=True,
            fletcher32=True,
        )

    assert_refused(edited(good_file, tmp_path, shorten, seal=True), "expected first axis")


def test_rewritten_numbers_with_valid_checksums_are_caught_by_the_hash(
    tmp_path: Path, good_file: Path
) -> None:
    """HDF5 recomputes fletcher32 on an edit; the content hash still tells."""

    def nudge(f: h5py.File) -> None:
        ds = f["handling-goods/reaching/dmp/robust/weights"]
        ds[0, 0, 0] = ds[0, 0, 0] + 1e-12

    path = edited(good_file, tmp_path, nudge, seal=False)
    assert_refused(path, "content hash mismatch")


def test_unchecksummed_dataset_is_refused(tmp_path: Path, good_file: Path) -> None:
    def plain(f: h5py.File) -> None:
        values = f["hammering/hammering/table/target"][()]
        del f["hammering/hammering/table/target"]
        f["hammering/hammering/table/target"] = values

    path = edited(good_file, tmp_path, plain, seal=True)
    assert_refused(path, "not a chunked dataset with a fletcher32 checksum")


_KILLED_WRITER = textwrap.dedent(
    """
    import sys, time
    sys.path.insert(0, {repo!r})
    from tests.dataset.conftest import make_clouds
    import dmpbank.dataset._hdf5 as hdf5

    original = hdf5._write_cloud

    def slow(f, cloud):
        original(f, cloud)
        print("wrote", cloud.task, cloud.subtask, flush=True)
        time.sleep(0.3)

    hdf5._write_cloud = slow
    hdf5.write_dataset({target!r}, make_clouds(seed=1), {{"run": "to be killed"}})
    print("done", flush=True)
    """
)


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_killed_write_leaves_the_old_file_intact(
    tmp_path: Path, good_file: Path, clouds: list[PointCloud]
) -> None:
    target = tmp_path / "dataset.h5"
    target.write_bytes(good_file.read_bytes())
    script = _KILLED_WRITER.format(repo=str(REPO), target=str(target))
    proc = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=REPO
    )
    assert proc.stdout is not None
    written = 0
    for line in proc.stdout:
        written += line.startswith("wrote")
        if written == 4:  # midway through the 13 point clouds
            break
    assert written == 4, "the writer did not start"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    leftovers = [p for p in tmp_path.iterdir() if p != target]
    assert [p.name.startswith(".dataset.h5.") for p in leftovers] == [True]  # killed mid-write
    assert target.read_bytes() == good_file.read_bytes()
    assert verify_dataset(target).ok
    assert_same_clouds(clouds, load_dataset(target).clouds)
