"""Writing and loading the dataset file: exact round trip, determinism, validation."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dmpbank import __version__
from dmpbank.dataset import (
    DMP_FIELDS,
    SCHEMA_VERSION,
    PointCloud,
    dataset_info,
    load_dataset,
    verify_dataset,
    write_dataset,
)
from dmpbank.dataset._hdf5 import _encode_records
from dmpbank.dmp import DiscreteDMP, QuaternionDMP, RhythmicDMP, RhythmicQuaternionDMP
from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS

from .conftest import PROVENANCE, assert_same_clouds, assert_same_value, make_clouds

FROM_ARRAYS = {
    "discrete": DiscreteDMP.from_arrays,
    "rhythmic": RhythmicDMP.from_arrays,
    "quaternion": QuaternionDMP.from_arrays,
    "rhythmic-quaternion": RhythmicQuaternionDMP.from_arrays,
}


def test_round_trip_is_exact(clouds: list[PointCloud], good_file: Path) -> None:
    data = load_dataset(good_file)
    assert data.schema_version == SCHEMA_VERSION
    assert data.provenance == {"software_version": __version__, **PROVENANCE}
    assert data.content_sha256 == verify_dataset(good_file).computed_sha256
    assert_same_clouds(clouds, data.clouds)
    # the fixture exercises a field present in some records only (``t`` on a non-uniform grid)
    moving = data.cloud("handling-goods", "moving").dmps["robust"]
    assert "t" not in moving[0] and moving[1]["t"].shape == (moving[1]["n_steps"],)


def test_rollouts_from_loaded_records_are_bit_identical(
    clouds: list[PointCloud], good_file: Path
) -> None:
    data = load_dataset(good_file)
    for cloud in clouds:
        got = data.cloud(cloud.task, cloud.subtask)
        for variant, records in cloud.dmps.items():
            for a, b in zip(records, got.dmps[variant], strict=True):
                original = FROM_ARRAYS[a["kind"]](a)
                loaded = FROM_ARRAYS[b["kind"]](b)
                if a["kind"] == "discrete":
                    goal = np.asarray(a["goal"]) + 0.05
                    out_a, out_b = original.rollout(goal), loaded.rollout(goal)
                elif a["kind"] == "quaternion":
                    out_a, out_b = original.rollout(a["goal"]), loaded.rollout(b["goal"])
                else:  # on the demonstration's time grid
                    out_a, out_b = original.rollout(), loaded.rollout()
                assert np.asarray(out_a).tobytes() == np.asarray(out_b).tobytes()


def test_field_lists_match_the_dmp_classes(clouds: list[PointCloud]) -> None:
    """DMP_FIELDS (the schema) lists exactly what to_arrays() writes, besides optional t."""
    seen: dict[str, set[str]] = {}
    for cloud in clouds:
        for records in cloud.dmps.values():
            for rec in records:
                seen.setdefault(rec["kind"], set()).update(set(rec) - {"t"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = np.arange(40) / 60
        q = np.tile([1.0, 0.0, 0.0, 0.0], (40, 1))
        q[:, 0], q[:, 3] = np.cos(0.3 * t), np.sin(0.3 * t)
        seen["quaternion"] = set(QuaternionDMP(10).fit(t, q).to_arrays())
    for kind, (meta, learned) in DMP_FIELDS.items():
        assert seen[kind] == {"kind", *meta, *learned}, kind


def test_hash_is_deterministic_and_independent_of_order(
    tmp_path: Path, clouds: list[PointCloud], good_file: Path
) -> None:
    stored = load_dataset(good_file).content_sha256
    again = write_dataset(tmp_path / "again.h5", clouds, PROVENANCE)
    shuffled = [clouds[i] for i in np.random.default_rng(3).permutation(len(clouds))]
    reordered = write_dataset(
        tmp_path / "reordered.h5", shuffled, dict(reversed(PROVENANCE.items()))
    )
    assert stored == again == reordered
    # a fresh fit from the same seed gives the same parameters and so the same hash
    assert write_dataset(tmp_path / "fresh.h5", make_clouds(), PROVENANCE) == stored
    # the files are even byte-identical (no timestamps are stored)
    assert (tmp_path / "again.h5").read_bytes() == good_file.read_bytes()
    # and any change of content changes the hash
    changed = write_dataset(tmp_path / "changed.h5", clouds, {**PROVENANCE, "protocol_seed": 1})
    assert changed != stored


def test_layout(good_file: Path) -> None:
    with h5py.File(good_file) as f:
        assert f.attrs["schema_version"] == SCHEMA_VERSION
        assert f.attrs["format"] == b"dmpbank-dataset"
        assert f.attrs["units"] == b"m, s, rad"
        assert b"acromion" in f.attrs["frame"]
        assert json.loads(f.attrs["provenance"])["protocol_seed"] == 0
        g = f["hammering/hammering"]
        assert g.attrs["kind"] == b"rhythmic" and g.attrs["n_records"] == 3
        assert g.attrs["key_kind"].startswith(b"strike")
        weights = g["dmp/position/weights"]
        assert weights.shape == (3, 12, 3) and weights.dtype == np.float64
        assert weights.fletcher32 and weights.chunks is not None
        assert g["dmp/position"].attrs["n_basis"] == 12  # a meta-parameter: an attribute
        assert g["dmp/position"].attrs["learner"] == b"ridge"
        assert g["dmp/position/period_s"].shape == (3,)  # varies: a dataset
        source = g["table/source_file"]
        assert (
            source.dtype.kind == "S" and h5py.check_string_dtype(source.dtype).encoding == "utf-8"
        )
        assert source[0].decode("utf-8").startswith("subject00/trial-é")
        assert g["table/key"].shape == (3, 3)
        assert f["handling-goods/homing/table/key"].shape == (3, 6)
        ragged = f["handling-goods/moving/dmp/robust/t"]
        assert isinstance(ragged, h5py.Group) and ragged.attrs["layout"] == b"ragged"
        assert ragged["present"][()].tolist() == [0, 1]
        for obj in _datasets(f):
            assert obj.fletcher32 and obj.chunks is not None, obj.name


def _datasets(f: h5py.File) -> list[h5py.Dataset]:
    out: list[h5py.Dataset] = []
    f.visititems(lambda _name, obj: out.append(obj) if isinstance(obj, h5py.Dataset) else None)
    return out


def test_empty_cloud_round_trips(tmp_path: Path, clouds: list[PointCloud]) -> None:
    empty = PointCloud(
        "screwing",
        "screwing",
        {name: np.asarray(col)[:0] for name, col in clouds[10].table.items()},
        {variant: [] for variant in clouds[10].dmps},
    )
    assert (empty.task, empty.subtask) == (clouds[10].task, clouds[10].subtask)
    path = tmp_path / "empty.h5"
    write_dataset(path, [*clouds[:10], empty, *clouds[11:]], PROVENANCE)
    assert verify_dataset(path).ok
    got = load_dataset(path).cloud("screwing", "screwing")
    assert got.n_records == 0 and got.dmps == {"orientation": [], "rpy-paper": []}
    assert got.table["key"].shape == (0, 3) and got.table["sex"].dtype.kind == "U"


def test_write_refuses_bad_input_and_leaves_nothing(
    tmp_path: Path, clouds: list[PointCloud]
) -> None:
    target = tmp_path / "x.h5"
    with pytest.raises(InputError, match=r"missing point clouds: .*screwing/homing"):
        write_dataset(target, clouds[:-1], PROVENANCE)
    with pytest.raises(InputError, match="given twice"):
        write_dataset(target, [*clouds, clouds[0]], PROVENANCE)
    with pytest.raises(InputError, match="not a finite number"):
        write_dataset(target, clouds, {"x": float("nan")})
    bad = PointCloud(clouds[0].task, clouds[0].subtask, clouds[0].table, {
        "robust": [{**clouds[0].dmps["robust"][0], "flag": True}],
        "paper": clouds[0].dmps["paper"],
    })  # fmt: skip
    with pytest.raises(InputError, match="flag: unsupported value True"):
        write_dataset(target, [bad, *clouds[1:]], PROVENANCE)
    lacking = {k: v for k, v in clouds[0].dmps["robust"][0].items() if k != "weights"}
    bad = PointCloud(clouds[0].task, clouds[0].subtask, clouds[0].table, {
        "robust": [lacking], "paper": clouds[0].dmps["paper"],
    })  # fmt: skip
    with pytest.raises(InputError, match="lacks weights"):
        write_dataset(target, [bad, *clouds[1:]], PROVENANCE)
    with pytest.raises(InputError, match="does not exist"):
        write_dataset(tmp_path / "no" / "x.h5", clouds, PROVENANCE)
    with pytest.raises(InputError, match="is a directory"):
        write_dataset(tmp_path, clouds, PROVENANCE)
    assert list(tmp_path.iterdir()) == []


def test_error_while_writing_keeps_the_old_file(
    tmp_path: Path, clouds: list[PointCloud], good_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import dmpbank.dataset._hdf5 as hdf5

    target = tmp_path / "d.h5"
    target.write_bytes(good_file.read_bytes())
    calls = []

    def failing(f: h5py.File, cloud: PointCloud) -> None:
        calls.append(cloud.subtask)
        if len(calls) == 5:
            raise RuntimeError("disk on fire")
        original(f, cloud)

    original = hdf5._write_cloud
    monkeypatch.setattr(hdf5, "_write_cloud", failing)
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_dataset(target, clouds, {"other": 1})
    assert [p.name for p in tmp_path.iterdir()] == ["d.h5"]  # no stray temporary file
    assert target.read_bytes() == good_file.read_bytes()


def test_cloud_lookup_lists_valid_ids(good_file: Path) -> None:
    data = load_dataset(good_file)
    assert data.cloud("hammering", "homing").task == "hammering"
    with pytest.raises(InputError, match="valid sub-tasks: reaching, moving, homing"):
        data.cloud("handling-goods", "hammering")
    with pytest.raises(InputError, match="valid tasks"):
        data.cloud("painting", "homing")


def test_info(good_file: Path) -> None:
    info = dataset_info(good_file)
    assert {"path", "schema_version", "subtasks", "meta_parameters", "provenance"} <= set(info)
    assert info["content_sha256"] == load_dataset(good_file).content_sha256
    assert [(s["task"], s["subtask"]) for s in info["subtasks"]] == [
        (t, s) for t, subs in SUBTASKS.items() for s in subs
    ]
    assert info["subtasks"][5] == {
        "task": "hammering",
        "subtask": "hammering",
        "kind": "rhythmic",
        "n_records": 3,
    }
    meta = info["meta_parameters"]
    assert meta["discrete"]["paper"]["learner"] == "lwr"
    assert meta["discrete"]["robust"]["formulation"] == "robust"
    assert meta["screwing"]["orientation"]["kind"] == "rhythmic-quaternion"
    assert "weights" not in meta["discrete"]["robust"] and "tau" not in meta["discrete"]["robust"]
    json.dumps(info, allow_nan=False)


# ------------------------------------------------------------------ the generic record codec
_names = st.sampled_from(["a", "b", "c", "kind", "tau", "w"])
_floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
_text = st.text(st.characters(exclude_characters="\x00", exclude_categories=("Cs",)), max_size=5)


@st.composite
def _field_values(draw: st.DrawFn, n: int) -> list[Any]:
    """n values of one field, of one kind, some possibly missing."""
    kind = draw(st.sampled_from(["int", "float", "str", "farray", "iarray", "sarray"]))
    missing = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    shape = draw(st.sampled_from([(2,), (3, 2), (1,), (0,), (2, 0)]))
    vary_shape = draw(st.booleans())
    values: list[Any] = []
    for i in range(n):
        if missing[i]:
            values.append(None)
        elif kind == "int":
            values.append(draw(st.integers(-(2**62), 2**62)))
        elif kind == "float":
            values.append(draw(_floats))
        elif kind == "str":
            values.append(draw(_text))
        else:
            s = (shape[0] + (i % 2 if vary_shape else 0), *shape[1:])
            size = int(np.prod(s))
            if kind == "farray":
                flat = draw(st.lists(_floats, min_size=size, max_size=size))
                values.append(np.asarray(flat, dtype=np.float64).reshape(s))
            elif kind == "sarray":
                flat = draw(st.lists(_text, min_size=size, max_size=size))
                values.append(np.asarray(flat, dtype=str).reshape(s))
            else:
                flat = draw(st.lists(st.integers(-1000, 1000), min_size=size, max_size=size))
                values.append(np.asarray(flat, dtype=np.int64).reshape(s))
    return values


@st.composite
def _records(draw: st.DrawFn) -> list[dict[str, Any]]:
    n = draw(st.integers(1, 4))
    names = draw(st.sets(_names, min_size=1, max_size=4))
    records: list[dict[str, Any]] = [{} for _ in range(n)]
    for name in sorted(names):
        for rec, value in zip(records, draw(_field_values(n)), strict=True):
            if value is not None:
                rec[name] = value
    return records


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(records=_records())
def test_any_records_round_trip(
    tmp_path_factory: pytest.TempPathFactory, records: list[dict[str, Any]]
) -> None:
    """Constant, stacked and ragged fields of ints, floats, strings and arrays come back."""
    from dmpbank.dataset._hdf5 import _create, _decode_variant, _scalar_attr
    from dmpbank.dataset._verify import read_snapshot

    path = tmp_path_factory.mktemp("codec") / "r.h5"
    encoded = _encode_records(records, "test")
    with h5py.File(path, "w") as f:
        g = f.create_group("v")
        for name, value in encoded.attrs.items():
            g.attrs.create(name, value)
        for name, value in encoded.stacked.items():
            _create(g, name, value)
        for name, parts in encoded.ragged.items():
            r = g.create_group(name)
            r.attrs.create("layout", _scalar_attr("ragged", "layout"))
            for part, value in parts.items():
                _create(r, part, value)
    snap = read_snapshot(path)
    assert not snap.problems
    got = _decode_variant(snap, "/v", len(records))
    for a, b in zip(records, got, strict=True):
        assert set(a) == set(b)
        for key, value in a.items():
            assert_same_value(value, b[key], key)


def test_a_string_that_is_not_unicode_text_is_refused(tmp_path: Path) -> None:
    from dmpbank.dataset._hdf5 import _encode_str

    with pytest.raises(InputError, match="not valid Unicode"):
        _encode_str(np.array(["ok", "\ud800"]), "table/source_file")
