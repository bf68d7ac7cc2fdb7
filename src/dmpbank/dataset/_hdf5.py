"""The dataset file: write, load and describe the 13 point clouds in one checksummed HDF5 file.

The layout, every field and the content hash are documented in ``docs/format.md``; the
reader/checker is in ``_verify.py``. In short::

    /                         format, schema_version, units, frame, quaternion, rpy,
                              provenance (JSON), content_sha256
    /<task>/<subtask>/        task, subtask, kind, family, key_kind, n_records
        table/<column>        (n_records, ...) one dataset per TABLE_COLUMNS entry
        dmp/                  one attribute per variant: its description
        dmp/<variant>/        attributes: fields equal for every record (meta-parameters)
            <field>           (n_records, ...) a field stacked over the records
            <field>/          a ragged field: data (n_records, *max_shape), present
                              (n_records,), shape (n_records, ndim) for arrays

Writing is atomic: a temporary file in the target's directory, then :func:`os.replace`.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import NDArray

from dmpbank import __version__
from dmpbank.dataset._model import KEY_KINDS, TABLE_COLUMNS, VARIANTS, PointCloud
from dmpbank.dataset._verify import (
    DMP_FIELDS,
    FORMAT_NAME,
    HASH_ATTRIBUTE,
    KEY_DIMS,
    OPTIONAL_DMP_FIELDS,
    RAGGED_LAYOUT,
    SCHEMA_VERSION,
    Node,
    Snapshot,
    check_file,
    check_snapshot,
    content_hash,
    python_value,
    read_snapshot,
    snapshot_file,
)
from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS, check_ids

__all__ = [
    "SCHEMA_VERSION",
    "Dataset",
    "dataset_info",
    "default_dataset_path",
    "load_dataset",
    "write_dataset",
]

#: Root attributes that describe the numbers (part of the hash).
ROOT_DESCRIPTION: dict[str, str] = {
    "units": "m, s, rad",
    "frame": "human shoulder frame: origin at the right acromion, x forward, y to the left, z up",
    "quaternion": "unit quaternions as (w, x, y, z)",
    "rpy": "roll-pitch-yaw in rad, fixed axes x-y-z (as ROS), unwrapped over time",
}
#: The file-format version of the HDF5 library features used (1.8: checksummed metadata).
_LIBVER = ("v108", "v108")
#: gzip level of the arrays (with the shuffle filter; both standard in every HDF5 reader).
_GZIP_LEVEL = 4
#: Target chunk size in bytes.
_CHUNK_BYTES = 1 << 16
_MISSING = object()


def default_dataset_path() -> Path:
    """The bundled dataset, ``src/dmpbank/data/default.h5`` (it may not exist yet)."""
    return Path(str(files("dmpbank") / "data" / "default.h5"))


def dataset_path(given: str | os.PathLike[str] | None) -> Path:
    """``given``, or the bundled dataset; an :class:`InputError` if there is no such file."""
    path = default_dataset_path() if given is None else Path(given)
    if not path.is_file():
        raise InputError(f"no dataset at {path}; build one with `dmpbank build` or `make dataset`")
    return path


# ---------------------------------------------------------------------------------------- values
def _encode_str(values: NDArray[Any], where: str) -> NDArray[np.bytes_]:
    """str array -> fixed-length UTF-8 bytes (at least one byte wide)."""
    flat = [str(v) for v in values.reshape(-1)]
    if any("\x00" in v for v in flat):
        raise InputError(f"{where}: strings may not contain NUL characters")
    try:
        encoded = [v.encode("utf-8") for v in flat]
    except UnicodeEncodeError as exc:
        raise InputError(f"{where}: a string is not valid Unicode text ({exc.reason})") from None
    width = max([1, *(len(b) for b in encoded)])
    return np.array(encoded, dtype=h5py.string_dtype("utf-8", width)).reshape(values.shape)


def _decode_str(values: NDArray[Any]) -> NDArray[np.str_]:
    decoded = np.char.decode(values, "utf-8") if values.size else values.astype(str)
    return np.asarray(decoded, dtype=str)


def _scalar_attr(value: Any, where: str) -> NDArray[Any]:
    """A str/int/float as the 0-d array stored in an attribute."""
    if isinstance(value, str):
        return _encode_str(np.array(value), where)
    if isinstance(value, int):
        return np.array(value, dtype=np.int64)
    return np.array(value, dtype=np.float64)


def _as_field_value(value: Any, where: str) -> tuple[str, Any]:
    """One value of a DMP record: ("scalar", str|int|float) or ("array", ndarray)."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or value is None:
        raise InputError(f"{where}: unsupported value {value!r} (use int, float, str or arrays)")
    if isinstance(value, (str, np.str_)):
        return "scalar", str(value)
    if isinstance(value, (int, np.integer)):
        return "scalar", int(value)
    if isinstance(value, (float, np.floating)):
        return "scalar", float(value)
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "iu":
            return "array", value.astype(np.int64)
        if value.dtype.kind == "f":
            return "array", value.astype(np.float64)
        if value.dtype.kind == "U":
            return "array", value
        raise InputError(f"{where}: unsupported array dtype {value.dtype}")
    raise InputError(f"{where}: unsupported value of type {type(value).__name__}")


def _scalar_kind(values: list[Any], where: str) -> str:
    kinds = {"s" if isinstance(v, str) else "i" if isinstance(v, int) else "f" for v in values}
    if kinds == {"i", "f"}:
        return "f"  # promoted: documented
    if len(kinds) > 1:
        raise InputError(f"{where}: mixes strings and numbers across records")
    return kinds.pop()


def _scalar_array(values: list[Any], kind: str, where: str) -> NDArray[Any]:
    if kind == "s":
        return _encode_str(np.array(values, dtype=str), where)
    return np.array(values, dtype=np.int64 if kind == "i" else np.float64)


def _array_kind(arrays: list[NDArray[Any]], where: str) -> str:
    kinds = {"s" if a.dtype.kind == "U" else "i" if a.dtype.kind == "i" else "f" for a in arrays}
    if kinds == {"i", "f"}:
        return "f"
    if len(kinds) > 1:
        raise InputError(f"{where}: mixes string and numeric arrays across records")
    return kinds.pop()


def _same(values: list[Any]) -> bool:
    first = values[0]
    if isinstance(first, float):
        return all(
            isinstance(v, float) and np.float64(v).tobytes() == np.float64(first).tobytes()
            for v in values
        )
    return all(type(v) is type(first) and v == first for v in values)


@dataclass
class _Encoded:
    """One variant's records as HDF5 objects."""

    attrs: dict[str, NDArray[Any]]
    stacked: dict[str, NDArray[Any]]
    ragged: dict[str, dict[str, NDArray[Any]]]


def _encode_records(records: Sequence[Mapping[str, Any]], where: str) -> _Encoded:
    """Split per-record dicts into constant attributes, stacked and ragged datasets."""
    out = _Encoded({}, {}, {})
    names = sorted({name for rec in records for name in rec})
    for name in names:
        if not isinstance(name, str) or not name or "/" in name or name == ".":
            raise InputError(f"{where}: invalid field name {name!r}")
        here = f"{where}/{name}"
        raw = [rec.get(name, _MISSING) for rec in records]
        given = [_as_field_value(v, here) for v in raw if v is not _MISSING]
        shapes = {tag for tag, _ in given}
        if len(shapes) > 1:
            raise InputError(f"{here}: a scalar in some records and an array in others")
        values = [v for _, v in given]
        complete = len(values) == len(records)
        if shapes == {"scalar"}:
            kind = _scalar_kind(values, here)
            cast = [float(v) if kind == "f" else v for v in values]
            if complete and _same(cast):
                out.attrs[name] = _scalar_attr(cast[0], here)
            elif complete:
                out.stacked[name] = _scalar_array(cast, kind, here)
            else:
                present = np.array([v is not _MISSING for v in raw], dtype=np.int8)
                fill: Any = "" if kind == "s" else 0 if kind == "i" else np.nan
                it_cast = iter(cast)
                full = [fill if v is _MISSING else next(it_cast) for v in raw]
                out.ragged[name] = {"present": present, "data": _scalar_array(full, kind, here)}
            continue
        kind = _array_kind(values, here)
        if complete and len({a.shape for a in values}) == 1:
            stacked = np.stack(values) if kind != "f" else np.stack(values).astype(np.float64)
            out.stacked[name] = _encode_str(stacked, here) if kind == "s" else stacked
            continue
        ndims = {a.ndim for a in values}
        if len(ndims) > 1:
            raise InputError(f"{here}: arrays of different ndim across records")
        ndim = ndims.pop()
        max_shape = tuple(int(max(a.shape[d] for a in values)) for d in range(ndim))
        n = len(records)
        dtype: Any = (
            np.result_type(*values) if kind == "s" else np.int64 if kind == "i" else np.float64
        )
        data = np.full((n, *max_shape), "" if kind == "s" else 0 if kind == "i" else np.nan, dtype)
        shape = np.zeros((n, ndim), dtype=np.int64)
        present = np.zeros(n, dtype=np.int8)
        it = iter(values)
        for i, v in enumerate(raw):
            if v is _MISSING:
                continue
            arr = next(it)
            index: tuple[Any, ...] = (i, *(slice(0, s) for s in arr.shape))
            data[index] = arr
            shape[i] = arr.shape
            present[i] = 1
        out.ragged[name] = {
            "present": present,
            "shape": shape,
            "data": _encode_str(data, here) if kind == "s" else data,
        }
    return out


def _column(cloud: PointCloud, name: str, where: str) -> NDArray[Any]:
    """One table column, typed and shaped as TABLE_COLUMNS says."""
    n = cloud.n_records
    values = np.asarray(cloud.table[name])
    kind, shape, _ = TABLE_COLUMNS.get(name, ("", "", ""))
    if kind == "" and values.size:  # an extra column: its own dtype decides
        kind = {"U": "str", "i": "int", "u": "int", "f": "float"}.get(values.dtype.kind, "?")
    if kind == "str":
        if values.dtype.kind not in "UO" and values.size:
            raise InputError(f"{where}: expected strings, got dtype {values.dtype}")
        out = _encode_str(np.asarray(values, dtype=str), where)
    elif kind == "int":
        if values.dtype.kind not in "iu" and values.size:
            raise InputError(f"{where}: expected integers, got dtype {values.dtype}")
        out = values.astype(np.int64)
    elif kind == "float":
        if values.dtype.kind not in "iuf" and values.size:
            raise InputError(f"{where}: expected numbers, got dtype {values.dtype}")
        out = values.astype(np.float64)
    else:
        raise InputError(f"{where}: unsupported column dtype {values.dtype}")
    trailing = {"": (), "(3,)": (3,), "(k,)": (KEY_DIMS[cloud.family],)}.get(shape)
    if trailing is not None:
        if n == 0:
            out = out.reshape((0, *trailing))
        if out.shape != (n, *trailing):
            raise InputError(f"{where}: shape {out.shape}, expected {(n, *trailing)}")
    elif out.ndim == 0 or out.shape[0] != n:
        raise InputError(f"{where}: shape {out.shape}, expected first axis {n}")
    return out


def _check_records(cloud: PointCloud, variant: str, records: list[dict[str, Any]]) -> None:
    where = f"{cloud.task}/{cloud.subtask}/dmp/{variant}"
    kinds = {str(rec.get("kind")) for rec in records}
    if len(kinds) > 1:
        raise InputError(f"{where}: records of several DMP kinds {sorted(kinds)}")
    for i, rec in enumerate(records):
        kind = rec.get("kind")
        if kind not in DMP_FIELDS:
            raise InputError(f"{where}[{i}]: unknown DMP kind {kind!r}")
        meta, learned = DMP_FIELDS[str(kind)]
        missing = [name for name in (*meta, *learned) if name not in rec]
        if missing:
            raise InputError(f"{where}[{i}]: a {kind} DMP record lacks {', '.join(missing)}")


# ---------------------------------------------------------------------------------------- writing
def _create(group: h5py.Group, name: str, data: NDArray[Any]) -> h5py.Dataset:
    """A chunked, shuffled, gzip-compressed dataset with a fletcher32 checksum."""
    row = max(1, int(np.prod(data.shape[1:], dtype=np.int64)) * data.dtype.itemsize)
    rows = max(1, min(data.shape[0], _CHUNK_BYTES // row)) if data.ndim else 1
    chunks = (rows, *(max(1, s) for s in data.shape[1:]))
    return group.create_dataset(
        name,
        data=data,
        chunks=chunks,
        maxshape=(None,) * data.ndim,
        fletcher32=True,
        shuffle=True,
        compression="gzip",
        compression_opts=_GZIP_LEVEL,
    )


def _set_attr(obj: h5py.HLObject, name: str, value: Any) -> None:
    obj.attrs.create(name, _scalar_attr(value, f"{obj.name} attribute {name}"))


def _write_cloud(f: h5py.File, cloud: PointCloud) -> None:
    """Write one point cloud's group (layout: module docstring)."""
    where = f"/{cloud.task}/{cloud.subtask}"
    group = f.create_group(where)
    for name, value in (
        ("task", cloud.task),
        ("subtask", cloud.subtask),
        ("kind", cloud.kind),
        ("family", cloud.family),
        ("key_kind", KEY_KINDS[cloud.family]),
        ("n_records", cloud.n_records),
    ):
        _set_attr(group, name, value)
    table = group.create_group("table")
    for name in sorted(cloud.table):
        ds = _create(table, name, _column(cloud, name, f"{where}/table/{name}"))
        if name in TABLE_COLUMNS:
            _set_attr(ds, "description", TABLE_COLUMNS[name][2])
    dmp = group.create_group("dmp")
    descriptions = VARIANTS[cloud.family]
    for variant in sorted(cloud.dmps):
        records = list(cloud.dmps[variant])
        _check_records(cloud, variant, records)
        encoded = _encode_records(records, f"{where}/dmp/{variant}")
        _set_attr(dmp, variant, descriptions.get(variant, "(not a standard variant)"))
        vgroup = dmp.create_group(variant)
        for field, constant in encoded.attrs.items():
            vgroup.attrs.create(field, constant)
        for field, stacked in encoded.stacked.items():
            _create(vgroup, field, stacked)
        for field, parts in encoded.ragged.items():
            rgroup = vgroup.create_group(field)
            _set_attr(rgroup, "layout", RAGGED_LAYOUT)
            for part, array in parts.items():
                _create(rgroup, part, array)


def _jsonable(value: Any, where: str) -> Any:
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise InputError(f"provenance: key {k!r} of {where or 'the mapping'} is not a str")
            out[k] = _jsonable(v, f"{where}.{k}" if where else k)
        return out
    if isinstance(value, (list, tuple)):
        return [_jsonable(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist(), where)
    if isinstance(value, np.generic):
        return _jsonable(value.item(), where)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if value is None or isinstance(value, (str, bool, int)):
        return value
    if isinstance(value, float):
        if not np.isfinite(value):
            raise InputError(f"provenance: {where} is {value}, not a finite number")
        return value
    raise InputError(f"provenance: {where} has unsupported type {type(value).__name__}")


def _check_clouds(clouds: Sequence[PointCloud]) -> list[PointCloud]:
    """The clouds in SUBTASKS order; InputError unless each of the 13 is there once and valid."""
    by_id: dict[tuple[str, str], PointCloud] = {}
    for cloud in clouds:
        cloud.validate()
        ident = (cloud.task, cloud.subtask)
        if ident in by_id:
            raise InputError(f"point cloud {cloud.task}/{cloud.subtask} given twice")
        by_id[ident] = cloud
    missing = [f"{t}/{s}" for t, subs in SUBTASKS.items() for s in subs if (t, s) not in by_id]
    if missing:
        raise InputError(f"missing point clouds: {', '.join(missing)} (all 13 are required)")
    return [by_id[(t, s)] for t, subs in SUBTASKS.items() for s in subs]


def write_dataset(
    path: str | os.PathLike[str], clouds: Sequence[PointCloud], provenance: Mapping[str, Any]
) -> str:
    """Write the 13 point clouds to one HDF5 file, atomically; return the content hash.

    Parameters
    ----------
    path : str or PathLike
        Target file; replaced only once the new file is complete (temporary file in the same
        directory, then :func:`os.replace`). After an error nothing is left behind but the
        previous file, untouched.
    clouds : sequence of PointCloud
        One per (task, sub-task) of :data:`dmpbank.tasks.SUBTASKS`, in any order; each passes
        :meth:`PointCloud.validate`. A cloud may have no records.
    provenance : mapping
        JSON-serialisable description of how the data was made (protocol seed, command, ...);
        stored as the root attribute ``provenance`` (a JSON string), with ``software_version``
        set to ``dmpbank.__version__`` unless given. Nothing time-dependent should go in: the
        content hash covers it.

    Returns
    -------
    str
        The content sha256 (hex), also stored as the root attribute ``content_sha256``.

    Raises
    ------
    InputError
        Missing, duplicated or invalid clouds, unsupported values, a target that is a
        directory or whose directory does not exist.
    """
    target = Path(path)
    ordered = _check_clouds(clouds)
    meta = _jsonable({"software_version": __version__, **provenance}, "")
    provenance_json = json.dumps(meta, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write {target}: directory {parent} does not exist")
    if target.is_dir():
        raise InputError(f"cannot write {target}: it is a directory")
    mode = (target.stat().st_mode & 0o7777) if target.exists() else 0o644
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        with h5py.File(tmp, "w", libver=_LIBVER) as f:
            _set_attr(f, "format", FORMAT_NAME)
            _set_attr(f, "schema_version", SCHEMA_VERSION)
            for name, text in ROOT_DESCRIPTION.items():
                _set_attr(f, name, text)
            _set_attr(f, "provenance", provenance_json)
            for cloud in ordered:
                _write_cloud(f, cloud)
            f.flush()
            snap = snapshot_file(f, 1 << 40)
            if snap.problems:
                raise OSError(f"cannot read back {tmp}: {snap.problems[0]}")
            digest = content_hash(snap.nodes)
            _set_attr(f, HASH_ATTRIBUTE, digest)
        os.chmod(tmp, mode)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
        _fsync_dir(parent)
    finally:
        tmp.unlink(missing_ok=True)
    return digest


def _fsync_dir(directory: Path) -> None:
    """Make the rename durable where the platform allows it."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# ---------------------------------------------------------------------------------------- loading
@dataclass(frozen=True)
class Dataset:
    """A loaded, verified dataset file.

    Attributes
    ----------
    path : str
    schema_version : int
    content_sha256 : str
        The verified content hash.
    provenance : dict
        The root attribute ``provenance`` (includes ``software_version``).
    clouds : dict of (task, subtask) to PointCloud
        The 13 point clouds, in :data:`dmpbank.tasks.SUBTASKS` order.
    """

    path: str
    schema_version: int
    content_sha256: str
    provenance: dict[str, Any]
    clouds: dict[tuple[str, str], PointCloud]

    def cloud(self, task: str, subtask: str) -> PointCloud:
        """The point cloud of ``task/subtask``; :class:`InputError` listing valid ids if unknown."""
        check_ids(task, subtask)
        try:
            return self.clouds[(task, subtask)]
        except KeyError:
            raise InputError(f"{self.path}: no point cloud {task}/{subtask}") from None

    @property
    def software_version(self) -> str:
        """The dmpbank version that wrote the file."""
        return str(self.provenance.get("software_version", "unknown"))


def _values(node: Node) -> NDArray[Any]:
    assert node.data is not None
    return _decode_str(node.data) if node.data.dtype.kind == "S" else node.data


def _per_record(arr: NDArray[Any], i: int) -> Any:
    """Record ``i`` of a stacked field: a Python scalar for 1-d fields, else an array copy."""
    if arr.ndim == 1:
        item = arr[i]
        return str(item) if arr.dtype.kind == "U" else item.item()
    return arr[i].copy()


def _decode_variant(snap: Snapshot, path: str, n: int) -> list[dict[str, Any]]:
    node = snap.nodes[path]
    records: list[dict[str, Any]] = [{} for _ in range(n)]
    kind = str(snap.attr(path, "kind"))
    meta, learned = DMP_FIELDS.get(kind, ((), ()))
    order = {name: i for i, name in enumerate(("kind", *meta, *learned))}
    order.update({name: len(order) for name in OPTIONAL_DMP_FIELDS.get(kind, ())})
    # the to_arrays() order for known fields, then any other field by name
    names = sorted({*node.attrs, *node.children}, key=lambda k: (order.get(k, len(order)), k))
    for name in names:
        if name in node.attrs:
            value = python_value(node.attrs[name])
            for rec in records:
                rec[name] = value
            continue
        child = snap.nodes[f"{path}/{name}"]
        if not child.is_group:
            arr = _values(child)
            for i, rec in enumerate(records):
                rec[name] = _per_record(arr, i)
            continue
        present = _values(snap.nodes[f"{path}/{name}/present"])
        data = _values(snap.nodes[f"{path}/{name}/data"])
        shape_node = snap.nodes.get(f"{path}/{name}/shape")
        shapes = None if shape_node is None else _values(shape_node)
        for i, rec in enumerate(records):
            if not present[i]:
                continue
            if shapes is None:
                rec[name] = _per_record(data, i)
            else:
                index: tuple[Any, ...] = (i, *(slice(0, int(s)) for s in shapes[i]))
                rec[name] = data[index].copy()
    return records


def _decode(snap: Snapshot, computed: str) -> Dataset:
    clouds: dict[tuple[str, str], PointCloud] = {}
    for task, subtasks in SUBTASKS.items():
        for subtask in subtasks:
            where = f"/{task}/{subtask}"
            n = int(snap.attr(where, "n_records"))
            table = {
                name: _values(snap.nodes[f"{where}/table/{name}"]).copy()
                for name in snap.nodes[f"{where}/table"].children
            }
            dmps = {
                variant: _decode_variant(snap, f"{where}/dmp/{variant}", n)
                for variant in snap.nodes[f"{where}/dmp"].children
            }
            clouds[(task, subtask)] = PointCloud(task, subtask, table, dmps)
    return Dataset(
        path=snap.path,
        schema_version=int(snap.attr("/", "schema_version")),
        content_sha256=computed,
        provenance=json.loads(snap.attr("/", "provenance")),
        clouds=clouds,
    )


def _verified_snapshot(path: str | os.PathLike[str]) -> tuple[Snapshot, str]:
    snap = read_snapshot(path)
    problems, computed = check_snapshot(snap)
    if problems or computed is None:
        first = problems[0] if problems else "content hash not computable"
        more = f" (and {len(problems) - 1} more; see `dmpbank verify`)" if len(problems) > 1 else ""
        raise InputError(f"{snap.path}: damaged or invalid dataset: {first}{more}")
    return snap, computed


def load_dataset(path: str | os.PathLike[str]) -> Dataset:
    """Read and verify a dataset file.

    The file is read in full and checked as :func:`verify_dataset` does (HDF5 structure,
    format and schema version, all groups, columns, variants and fields, shapes, fletcher32
    checksums, the content hash) before anything is returned.

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    Dataset
        Tables come back as numpy arrays (ints as int64, floats as float64, strings as str
        arrays); DMP records as the ``to_arrays()`` dicts that were written (arrays as
        float64/int64/str arrays, scalars as int/float/str), ready for ``from_arrays``.

    Raises
    ------
    InputError
        A missing file or a file that is damaged, truncated, of another schema version or
        lacking a group, column, variant or field; the message names the file and the problem.
    """
    snap, computed = _verified_snapshot(path)
    try:
        return _decode(snap, computed)
    except (KeyError, ValueError, TypeError, IndexError) as exc:  # a verified file should not
        raise InputError(f"{snap.path}: cannot decode the dataset ({exc})") from None


def _jsonable_info(value: Any) -> Any:
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def dataset_info(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A JSON-ready summary of a (verified) dataset file.

    Returns
    -------
    dict
        ``path``, ``schema_version``, ``content_sha256``, ``software_version``, ``subtasks``
        (``{task, subtask, kind, n_records}`` in SUBTASKS order), ``meta_parameters``
        (family -> variant -> meta-parameter -> value, with the DMP ``kind``; a
        meta-parameter that differs between records lists its distinct values) and
        ``provenance``.

    Raises
    ------
    InputError
        As :func:`load_dataset`.
    """
    check_file(path)
    data = load_dataset(path)
    subtasks = [
        {"task": c.task, "subtask": c.subtask, "kind": c.kind, "n_records": c.n_records}
        for c in data.clouds.values()
    ]
    meta: dict[str, dict[str, dict[str, Any]]] = {}
    for family, variants in VARIANTS.items():
        meta[family] = {}
        for variant in variants:
            seen: dict[str, set[Any]] = {}
            for cloud in data.clouds.values():
                if cloud.family != family:
                    continue
                for rec in cloud.dmps.get(variant, []):
                    kind = str(rec.get("kind"))
                    for name in ("kind", *DMP_FIELDS.get(kind, ((), ()))[0]):
                        if name in rec:
                            seen.setdefault(name, set()).add(rec[name])
            meta[family][variant] = {
                name: _jsonable_info(next(iter(vals)))
                if len(vals) == 1
                else [_jsonable_info(v) for v in sorted(vals, key=repr)]
                for name, vals in seen.items()
            }
    return {
        "path": data.path,
        "schema_version": data.schema_version,
        "content_sha256": data.content_sha256,
        "software_version": data.software_version,
        "subtasks": subtasks,
        "meta_parameters": meta,
        "provenance": data.provenance,
    }
