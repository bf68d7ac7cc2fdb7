"""Reading, checking and hashing a dataset file (the part of the schema that ``verify`` enforces).

Everything a reader needs to trust a file lives here: the schema constants, a defensive reader
that turns a file into an in-memory :class:`Snapshot` (every object, every attribute, every
dataset read in full so that HDF5 checks each chunk's fletcher32 checksum), the content hash and
the structural checks. :func:`verify_dataset` reports problems; ``load_dataset`` (in
``_hdf5.py``) refuses a file with any.

The content hash (``docs/format.md``, "Content hash") is a sha256 over the logical content:
for every object in the file, in the order of the UTF-8 bytes of its absolute path, its kind and
path, then (datasets) dtype, shape and C-order little-endian bytes, then each attribute in the
order of the UTF-8 bytes of its name with its dtype, shape and bytes. The root attribute
``content_sha256`` itself is left out. Each piece is length-prefixed, so no two different
contents feed the same byte stream.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import NDArray

from dmpbank.dataset._model import KEY_KINDS, TABLE_COLUMNS, VARIANTS, variant_family
from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS, subtask_kind

__all__ = [
    "DMP_FIELDS",
    "FORMAT_NAME",
    "KEY_DIMS",
    "SCHEMA_VERSION",
    "Snapshot",
    "VerifyReport",
    "verify_dataset",
]

#: Version of the layout described in ``docs/format.md``; readers accept exactly this one.
SCHEMA_VERSION = 1
#: Value of the root attribute ``format``.
FORMAT_NAME = "dmpbank-dataset"
#: Width of the lookup key (the ``key`` column) per variant family.
KEY_DIMS: dict[str, int] = {"discrete": 6, "hammering": 3, "screwing": 3}

#: Fields of a DMP record per ``kind``: (meta-parameters, learned values). ``kind`` itself is
#: always present; a discrete DMP on a non-uniform time grid also has ``t`` (see
#: :data:`OPTIONAL_DMP_FIELDS`). These are the keys of the DMP classes' ``to_arrays()``.
DMP_FIELDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "discrete": (
        (
            "n_basis", "formulation", "learner", "alpha_z", "beta_z", "alpha_x", "sigma",
            "centres", "width_domain", "regularization", "vertical_axis", "closed_tol",
            "oversample", "substeps",
        ),
        (
            "weights", "start", "goal", "tau", "t0", "n_steps", "extent", "fit_error",
            "end_error", "condition_number",
        ),
    ),
    "rhythmic": (
        (
            "n_basis", "learner", "alpha_z", "beta_z", "sigma", "width_domain",
            "regularization", "oversample", "substeps",
        ),
        (
            "weights", "anchor", "start", "period_s", "t0", "tau_demo", "n_steps", "fit_error",
            "condition_number",
        ),
    ),
    "quaternion": (
        (
            "n_basis", "formulation", "learner", "alpha_z", "beta_z", "alpha_x", "sigma",
            "regularization", "oversample", "substeps",
        ),
        ("weights", "start", "goal", "tau", "t0", "n_steps", "fit_error", "end_error"),
    ),
    "rhythmic-quaternion": (
        (
            "n_basis", "learner", "alpha_z", "beta_z", "sigma", "width_domain",
            "regularization", "oversample", "substeps",
        ),
        (
            "weights", "anchor", "start", "period_s", "t0", "tau_demo", "n_steps", "fit_error",
        ),
    ),
}  # fmt: skip
#: Fields a record of a given kind may lack.
OPTIONAL_DMP_FIELDS: dict[str, tuple[str, ...]] = {"discrete": ("t",)}

#: The root attribute that holds the hash (and is left out of it).
HASH_ATTRIBUTE = "content_sha256"
#: Dtype kinds a dataset or attribute may have: bool/int/uint/float and fixed-length bytes.
_DTYPE_KINDS = "biufS"
#: A dataset whose logical size exceeds the file size by more than this factor (plus 1 MiB) is
#: taken for damaged metadata rather than allocated.
_MAX_EXPANSION = 256
#: Sub-groups of a ragged field (``docs/format.md``, "Ragged fields").
RAGGED_LAYOUT = "ragged"
_HEX64 = re.compile(r"[0-9a-f]{64}")


@dataclass
class Node:
    """One HDF5 object as read: its attributes (raw numpy values) and, for a dataset, its data."""

    path: str
    is_group: bool
    attrs: dict[str, NDArray[Any]] = field(default_factory=dict)
    data: NDArray[Any] | None = None
    children: list[str] = field(default_factory=list)
    chunked: bool = False
    fletcher32: bool = False


@dataclass
class Snapshot:
    """Everything in a file, read in full; ``problems`` lists what could not be read."""

    path: str
    nodes: dict[str, Node]
    problems: list[str]

    def attr(self, path: str, name: str) -> Any:
        """Attribute ``name`` of ``path`` as a Python value, or None when absent or unreadable."""
        node = self.nodes.get(path)
        if node is None or name not in node.attrs:
            return None
        try:
            return python_value(node.attrs[name])
        except (UnicodeDecodeError, ValueError):
            return None


@dataclass
class VerifyReport:
    """The verdict of :func:`verify_dataset`.

    Attributes
    ----------
    path : str
    ok : bool
        True when there is no problem.
    problems : list of str
        One line per problem found, each naming the object concerned.
    stored_sha256 : str or None
        The root attribute ``content_sha256`` (None when it cannot be read).
    computed_sha256 : str or None
        The content hash recomputed from the file (None when the file cannot be read in full).
    """

    path: str
    ok: bool
    problems: list[str]
    stored_sha256: str | None
    computed_sha256: str | None

    @property
    def content_sha256(self) -> str | None:
        """The verified content hash (None unless ``ok``)."""
        return self.computed_sha256 if self.ok else None


# ---------------------------------------------------------------------------------------- reading
def python_value(raw: NDArray[Any]) -> Any:
    """A 0-d attribute value as ``str``/``int``/``float``; other shapes as numpy arrays."""
    arr = np.asarray(raw)
    if arr.ndim == 0:
        item = arr[()]
        if arr.dtype.kind == "S":
            return bytes(item).decode("utf-8")
        if arr.dtype.kind in "iu":
            return int(item)
        if arr.dtype.kind == "f":
            return float(item)
        if arr.dtype.kind == "b":
            return bool(item)
        raise ValueError(f"unsupported attribute dtype {arr.dtype}")
    if arr.dtype.kind == "S":
        return np.char.decode(arr, "utf-8")
    return arr


def _read_attrs(oid: Any, path: str, problems: list[str]) -> dict[str, NDArray[Any]]:
    """All attributes of an object (low-level h5py: the high-level wrappers cost 3x)."""
    out: dict[str, NDArray[Any]] = {}
    try:
        n_attrs = h5py.h5a.get_num_attrs(oid)
    except Exception as exc:  # damaged metadata raises assorted h5py/HDF5 errors
        problems.append(f"{path}: cannot list the attributes ({_why(exc)})")
        return out
    for index in range(n_attrs):
        name = f"#{index}"
        try:
            aid = h5py.h5a.open(oid, index=index)
            name = aid.name.decode("utf-8")
            dtype = aid.dtype
            if dtype.kind not in _DTYPE_KINDS:
                problems.append(f"{path}: attribute {name!r} has unsupported type {dtype}")
                continue
            value = np.empty(aid.shape, dtype=dtype)
            aid.read(value)
        except Exception as exc:
            problems.append(f"{path}: cannot read attribute {name!r} ({_why(exc)})")
            continue
        out[name] = value
    return out


def _read_dataset(did: Any, node: Node, limit: int, problems: list[str]) -> None:
    path = node.path
    try:
        dtype = did.dtype
        shape = did.shape
        dcpl = did.get_create_plist()
        node.chunked = dcpl.get_layout() == h5py.h5d.CHUNKED
        filters = [dcpl.get_filter(i)[0] for i in range(dcpl.get_nfilters())]
        node.fletcher32 = h5py.h5z.FILTER_FLETCHER32 in filters
    except Exception as exc:
        problems.append(f"{path}: cannot read the dataset header ({_why(exc)})")
        return
    if dtype.kind not in _DTYPE_KINDS:
        problems.append(f"{path}: unsupported dtype {dtype}")
        return
    if shape is None:
        problems.append(f"{path}: dataset has no dataspace")
        return
    n_bytes = int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
    if n_bytes > limit:
        problems.append(f"{path}: implausible size {shape} for this file (damaged metadata)")
        return
    data = np.empty(shape, dtype=dtype)
    try:
        if data.size:
            did.read(h5py.h5s.ALL, h5py.h5s.ALL, data)
    except Exception as exc:
        problems.append(f"{path}: cannot read the data ({_why(exc)}; damaged or truncated)")
        return
    node.data = data


def _walk(gid: Any, path: str, nodes: dict[str, Node], limit: int, problems: list[str]) -> None:
    node = Node(path, True, _read_attrs(gid, path, problems))
    nodes[path] = node
    try:
        names = sorted(name.decode("utf-8") for name in gid)
    except Exception as exc:
        problems.append(f"{path}: cannot list the members ({_why(exc)})")
        return
    node.children = names
    for name in names:
        child = f"{path.rstrip('/')}/{name}"
        raw = name.encode("utf-8")
        try:
            link = gid.links.get_info(raw)
            if link.type != h5py.h5l.TYPE_HARD:
                problems.append(f"{child}: unexpected soft or external link")
                continue
            oid = h5py.h5o.open(gid, raw)
        except Exception as exc:
            problems.append(f"{child}: cannot open ({_why(exc)})")
            continue
        if isinstance(oid, h5py.h5g.GroupID):
            _walk(oid, child, nodes, limit, problems)
        elif isinstance(oid, h5py.h5d.DatasetID):
            leaf = Node(child, False, _read_attrs(oid, child, problems))
            nodes[child] = leaf
            _read_dataset(oid, leaf, limit, problems)
        else:
            problems.append(f"{child}: unexpected object {type(oid).__name__}")


def snapshot_file(f: h5py.File, size_bytes: int) -> Snapshot:
    """Read every object of an open file (see :class:`Snapshot`)."""
    nodes: dict[str, Node] = {}
    problems: list[str] = []
    limit = _MAX_EXPANSION * size_bytes + 2**20
    try:
        root = h5py.h5g.open(f.id, b"/")
    except Exception as exc:
        return Snapshot(str(f.filename), {}, [f"cannot open the root group ({_why(exc)})"])
    _walk(root, "/", nodes, limit, problems)
    return Snapshot(str(f.filename), nodes, problems)


def read_snapshot(path: str | os.PathLike[str]) -> Snapshot:
    """Open ``path`` read-only and read everything; problems are recorded, never raised.

    Raises
    ------
    InputError
        If ``path`` does not exist or is not a regular file.
    """
    path = check_file(path)
    try:
        size = path.stat().st_size
        with h5py.File(path, "r") as f:
            snap = snapshot_file(f, size)
    except Exception as exc:  # OSError for truncated/garbled files, others for odd damage
        return Snapshot(str(path), {}, [f"not a readable HDF5 file ({_why(exc)})"])
    snap.path = str(path)
    return snap


def check_file(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` as a Path; raise :class:`InputError` unless it is an existing file."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"no dataset at {p}")
    if not p.is_file():
        raise InputError(f"{p} is not a file")
    return p


def _why(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


# ---------------------------------------------------------------------------------------- hashing
def _feed(h: Any, data: bytes) -> None:
    h.update(len(data).to_bytes(8, "little"))
    h.update(data)


def _feed_array(h: Any, value: NDArray[Any]) -> None:
    arr = np.asarray(value)
    if arr.dtype.byteorder == ">":
        arr = arr.astype(arr.dtype.newbyteorder("<"))
    arr = np.ascontiguousarray(arr)
    _feed(h, arr.dtype.str.encode("ascii"))
    _feed(h, json.dumps(list(arr.shape)).encode("ascii"))
    _feed(h, arr.tobytes())


def content_hash(nodes: dict[str, Node]) -> str:
    """The content sha256 (hex) of a snapshot's objects (definition in the module docstring)."""
    h = hashlib.sha256()
    _feed(h, FORMAT_NAME.encode("ascii"))
    for path in sorted(nodes, key=lambda p: p.encode("utf-8")):
        node = nodes[path]
        _feed(h, b"group" if node.is_group else b"dataset")
        _feed(h, path.encode("utf-8"))
        if not node.is_group:
            if node.data is None:
                raise ValueError(f"{path}: data not read")
            _feed_array(h, node.data)
        for name in sorted(node.attrs, key=lambda n: n.encode("utf-8")):
            if path == "/" and name == HASH_ATTRIBUTE:
                continue
            _feed(h, b"attribute")
            _feed(h, name.encode("utf-8"))
            _feed_array(h, node.attrs[name])
    return h.hexdigest()


# ---------------------------------------------------------------------------------------- checking
def check_format(snap: Snapshot) -> str | None:
    """The problem with the root attributes ``format`` and ``schema_version``, if any.

    A file with such a problem is in another format: the rest of its layout is not judged.
    """
    if "/" not in snap.nodes:
        return "the root group cannot be read"
    fmt = snap.attr("/", "format")
    if fmt != FORMAT_NAME:
        return f"not a dmpbank dataset (root attribute format is {fmt!r}, expected {FORMAT_NAME!r})"
    version = snap.attr("/", "schema_version")
    if not isinstance(version, int) or isinstance(version, bool):
        return f"root attribute schema_version is missing or not an integer ({version!r})"
    if version != SCHEMA_VERSION:
        newer = "a newer" if version > SCHEMA_VERSION else "an older"
        return (
            f"schema_version {version} ({newer} format); this dmpbank reads schema_version "
            f"{SCHEMA_VERSION} only: rebuild the dataset or use a matching dmpbank"
        )
    return None


def check_root(snap: Snapshot) -> list[str]:
    """Problems with the root attributes ``provenance`` and ``content_sha256``."""
    problems = []
    try:
        provenance = json.loads(snap.attr("/", "provenance"))
        if not isinstance(provenance, dict):
            problems.append("root attribute provenance is not a JSON object")
    except (TypeError, ValueError):
        problems.append("root attribute provenance is missing or not valid JSON")
    stored = snap.attr("/", HASH_ATTRIBUTE)
    if not isinstance(stored, str) or not _HEX64.fullmatch(stored):
        problems.append(f"root attribute {HASH_ATTRIBUTE} is missing or not a sha256 hex digest")
    return problems


def _first_axis(snap: Snapshot, path: str, n: int, problems: list[str]) -> None:
    node = snap.nodes[path]
    if node.data is None:
        return
    if node.data.ndim == 0 or node.data.shape[0] != n:
        problems.append(f"{path}: shape {node.data.shape}, expected first axis n_records = {n}")
    if not (node.chunked and node.fletcher32):
        problems.append(f"{path}: not a chunked dataset with a fletcher32 checksum")


def _check_table(snap: Snapshot, where: str, family: str, n: int, problems: list[str]) -> None:
    table = f"{where}/table"
    if table not in snap.nodes or not snap.nodes[table].is_group:
        problems.append(f"{table}: missing group")
        return
    for name, (kind, shape, _meaning) in TABLE_COLUMNS.items():
        path = f"{table}/{name}"
        node = snap.nodes.get(path)
        if node is None or node.is_group:
            problems.append(f"{path}: missing column {name!r}")
            continue
        _first_axis(snap, path, n, problems)
        if node.data is None:
            continue
        expect_kind = {"int": "iu", "float": "f", "str": "S"}[kind]
        if node.data.dtype.kind not in expect_kind:
            problems.append(f"{path}: dtype {node.data.dtype}, expected {kind}")
        trailing = {"": (), "(3,)": (3,), "(k,)": (KEY_DIMS[family],)}[shape]
        if node.data.shape[1:] != trailing:
            problems.append(f"{path}: shape {node.data.shape}, expected (n_records, *{trailing})")
    for name in snap.nodes[table].children:
        if name not in TABLE_COLUMNS:
            path = f"{table}/{name}"
            if snap.nodes.get(path, Node(path, True)).is_group:
                problems.append(f"{path}: unexpected group in a table")
            else:
                _first_axis(snap, path, n, problems)


def _check_ragged(snap: Snapshot, path: str, n: int, problems: list[str]) -> None:
    node = snap.nodes[path]
    if snap.attr(path, "layout") != RAGGED_LAYOUT:
        problems.append(f"{path}: unexpected group (not a ragged field)")
        return
    for part in ("data", "present"):
        if f"{path}/{part}" not in snap.nodes:
            problems.append(f"{path}: ragged field without its {part!r} dataset")
    for part in node.children:
        sub = snap.nodes.get(f"{path}/{part}")
        if sub is None or sub.is_group or part not in ("data", "present", "shape"):
            problems.append(f"{path}/{part}: unexpected member of a ragged field")
            continue
        _first_axis(snap, sub.path, n, problems)
    shape = snap.nodes.get(f"{path}/shape")
    data = snap.nodes.get(f"{path}/data")
    if shape is not None and data is not None and shape.data is not None and data.data is not None:
        if shape.data.ndim != 2 or shape.data.shape[1] != data.data.ndim - 1:
            problems.append(f"{path}/shape: shape {shape.data.shape} does not match the data")
        elif np.any(shape.data > np.array(data.data.shape[1:])):
            problems.append(f"{path}/shape: a record's shape exceeds the padded data")


def _check_variant(snap: Snapshot, path: str, n: int, problems: list[str]) -> None:
    node = snap.nodes[path]
    fields = set(node.attrs)
    for name in node.children:
        child = f"{path}/{name}"
        if child not in snap.nodes:
            continue
        fields.add(name)
        if snap.nodes[child].is_group:
            _check_ragged(snap, child, n, problems)
        else:
            _first_axis(snap, child, n, problems)
    if n == 0:
        return
    if "kind" not in node.attrs:
        problems.append(f"{path}: missing attribute 'kind' (one DMP kind per variant)")
        return
    kind = snap.attr(path, "kind")
    if kind not in DMP_FIELDS:
        problems.append(f"{path}: unknown DMP kind {kind!r}; known: {', '.join(DMP_FIELDS)}")
        return
    meta, learned = DMP_FIELDS[kind]
    for name in (*meta, *learned):
        if name not in fields:
            problems.append(f"{path}: missing field {name!r} of a {kind} DMP")


def check_clouds(snap: Snapshot) -> list[str]:
    """Problems with the 13 point-cloud groups: attributes, columns, variants and shapes."""
    problems: list[str] = []
    for task, subtasks in SUBTASKS.items():
        for subtask in subtasks:
            where = f"/{task}/{subtask}"
            node = snap.nodes.get(where)
            if node is None or not node.is_group:
                problems.append(f"{where}: missing point-cloud group")
                continue
            family = variant_family(task, subtask)
            expected = {
                "task": task,
                "subtask": subtask,
                "kind": subtask_kind(task, subtask),
                "family": family,
                "key_kind": KEY_KINDS[family],
            }
            for name, value in expected.items():
                if snap.attr(where, name) != value:
                    problems.append(
                        f"{where}: attribute {name!r} is {snap.attr(where, name)!r}, "
                        f"expected {value!r}"
                    )
            n = snap.attr(where, "n_records")
            if not isinstance(n, int) or n < 0:
                problems.append(f"{where}: attribute 'n_records' is missing or invalid ({n!r})")
                continue
            _check_table(snap, where, family, n, problems)
            dmp = f"{where}/dmp"
            if dmp not in snap.nodes or not snap.nodes[dmp].is_group:
                problems.append(f"{dmp}: missing group")
                continue
            for variant in VARIANTS[family]:
                path = f"{dmp}/{variant}"
                if path not in snap.nodes or not snap.nodes[path].is_group:
                    problems.append(f"{path}: missing DMP variant {variant!r}")
            for variant in snap.nodes[dmp].children:
                path = f"{dmp}/{variant}"
                if path in snap.nodes and snap.nodes[path].is_group:
                    _check_variant(snap, path, n, problems)
                elif path in snap.nodes:
                    problems.append(f"{path}: unexpected dataset (variants are groups)")
    return problems


def check_snapshot(snap: Snapshot) -> tuple[list[str], str | None]:
    """All problems of a snapshot and the recomputed content hash (None if not computable)."""
    problems = list(snap.problems)
    if not snap.nodes:
        return problems, None
    fmt = check_format(snap)
    if fmt is not None:
        return [*problems, fmt], None  # another format: its layout is not ours to judge
    problems += check_root(snap)
    problems += check_clouds(snap)
    computed = None
    if not snap.problems:
        computed = content_hash(snap.nodes)
        stored = snap.attr("/", HASH_ATTRIBUTE)
        if isinstance(stored, str) and stored != computed:
            problems.append(
                f"content hash mismatch: stored {stored}, computed {computed} "
                "(the content was changed or damaged)"
            )
    return problems, computed


def verify_dataset(path: str | os.PathLike[str]) -> VerifyReport:
    """Check a dataset file and report every problem found.

    Checks that the file opens as HDF5, its ``format`` and ``schema_version``, that all 13
    point-cloud groups are there with their attributes, table columns and DMP variants, that
    every array has ``n_records`` rows and a fletcher32 checksum, that every chunk reads (HDF5
    verifies each chunk's checksum on reading) and that the recomputed content hash equals the
    stored ``content_sha256``.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    VerifyReport
        ``ok`` is False when any problem was found (damage is reported, not raised).

    Raises
    ------
    InputError
        If ``path`` does not exist or is not a regular file.
    """
    snap = read_snapshot(path)
    problems, computed = check_snapshot(snap)
    stored = snap.attr("/", HASH_ATTRIBUTE) if snap.nodes else None
    return VerifyReport(
        path=snap.path,
        ok=not problems,
        problems=problems,
        stored_sha256=stored if isinstance(stored, str) else None,
        computed_sha256=computed,
    )
