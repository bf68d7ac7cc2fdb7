"""Small, real point clouds for the dataset-file tests: DMPs fitted on synthetic signals."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dmpbank.dataset import KEY_KINDS, TABLE_COLUMNS, VARIANTS, PointCloud, variant_family
from dmpbank.dmp import DiscreteDMP, RhythmicDMP, RhythmicQuaternionDMP
from dmpbank.rotations import qexp, quat_to_rpy
from dmpbank.tasks import SUBTASKS

N_BASIS = 12
RATE_HZ = 60.0
PROVENANCE = {"protocol_seed": 0, "command": "pytest", "n_subjects": 2}


def min_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def _reach(rng: np.random.Generator, uniform: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A minimum-jerk reach with a lift: t (n_steps,), y (n_steps, 3)."""
    n_steps = int(rng.integers(40, 70))
    if uniform:
        t = np.arange(n_steps) / RATE_HZ
    else:  # a non-uniform grid: the DMP then stores its t
        t = np.cumsum(np.r_[0.0, rng.uniform(0.8, 1.2, n_steps - 1)]) / RATE_HZ
    s = t / t[-1]
    start = np.array([0.2, -0.1, -0.3]) + rng.normal(0, 0.02, 3)
    displacement = np.array([0.25, 0.1, 0.2]) + rng.normal(0, 0.05, 3)
    y = start + min_jerk(s)[:, None] * displacement
    y[:, 2] += 0.03 * np.sin(np.pi * s) ** 2
    return t, y


def _periodic(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A hammer-like periodic motion: t (n_steps,), position (n_steps, 3), quat (n_steps, 4)."""
    period_s = float(rng.uniform(0.4, 0.6))
    t = np.arange(int(3.3 * period_s * RATE_HZ)) / RATE_HZ
    w = 2 * np.pi / period_s
    centre = np.array([0.3, 0.0, -0.1]) + rng.normal(0, 0.02, 3)
    y = centre + np.stack(
        [
            0.01 * np.sin(w * t),
            0.006 * np.cos(w * t),
            0.05 * np.sin(w * t) + 0.02 * np.cos(2 * w * t),
        ],
        axis=1,
    )
    rotvec = np.stack([0.4 * np.sin(w * t), 0.1 * np.cos(w * t), 0.2 + 0.05 * np.sin(2 * w * t)], 1)
    return t, y, qexp(rotvec)


def _records(family: str, rng: np.random.Generator, n: int) -> dict[str, list[dict[str, Any]]]:
    dmps: dict[str, list[dict[str, Any]]] = {name: [] for name in VARIANTS[family]}
    for i in range(n):
        if family == "discrete":
            t, y = _reach(rng, uniform=i != 1)
            dmps["robust"].append(DiscreteDMP(N_BASIS).fit(t, y).to_arrays())
            dmps["paper"].append(DiscreteDMP(N_BASIS, preset="paper").fit(t, y).to_arrays())
            continue
        t, y, q = _periodic(rng)
        if family == "hammering":
            dmps["position"].append(RhythmicDMP(N_BASIS).fit(t, y).to_arrays())
            dmps["position-paper"].append(
                RhythmicDMP(N_BASIS, preset="paper").fit(t, y).to_arrays()
            )
        dmps["orientation"].append(RhythmicQuaternionDMP(N_BASIS).fit(t, q).to_arrays())
        dmps["rpy-paper"].append(
            RhythmicDMP(N_BASIS, preset="paper").fit(t, quat_to_rpy(q)).to_arrays()
        )
    return dmps


def _table(family: str, rng: np.random.Generator, n: int, dmps: dict[str, Any]) -> dict[str, Any]:
    first = next(iter(dmps.values()))
    start = (
        np.array([d["start"][:3] for d in first])
        if family == "discrete"
        else rng.normal(size=(n, 3))
    )
    goal = np.array([d["goal"] for d in first]) if family == "discrete" else rng.normal(size=(n, 3))
    key = np.hstack([start, goal]) if family == "discrete" else rng.normal(0, 0.1, (n, 3))
    table: dict[str, Any] = {
        "subject": np.array([f"S{j + 1:02d}" for j in range(n)]),
        "sex": np.array(["M", "F", "M", "M"][:n]),
        "repetition": rng.integers(1, 3, n),
        "target_id": rng.integers(0, 9, n),
        "target": rng.normal(0, 0.2, (n, 3)),
        "source_file": np.array([f"subject{j:02d}/trial-é{j}.c3d" for j in range(n)]),
        "source_sha256": np.array([f"{j:064x}" for j in range(n)]),
        "segment_start_s": rng.uniform(0, 2, n),
        "segment_end_s": rng.uniform(2, 4, n),
        "segment_source": np.array(["events", "speed", "events", "events"][:n]),
        "start": start,
        "goal": goal,
        "key": key,
    }
    for name, (kind, shape, _) in TABLE_COLUMNS.items():  # columns added to the model later
        if name not in table:
            size = (n, *{"": (), "(3,)": (3,), "(k,)": (key.shape[1],)}[shape])
            if kind == "int":
                table[name] = rng.integers(0, 9, size)
            elif kind == "float":
                table[name] = rng.normal(0, 1, size)
            else:
                table[name] = np.full(size, "x")
    return table


def assert_same_value(a: Any, b: Any, where: str) -> None:
    """Identical values: same Python type for scalars, same dtype kind and bytes for arrays."""
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray), where
        assert a.shape == b.shape, where
        if a.dtype.kind == "U":
            assert b.dtype.kind == "U" and a.tolist() == b.tolist(), where
        else:
            assert a.dtype == b.dtype, where
            assert a.tobytes() == b.tobytes(), where  # bit-identical, NaN included
        return
    assert type(a) is type(b) or (isinstance(a, float) and type(b) is float), where
    if isinstance(a, float):
        assert np.float64(a).tobytes() == np.float64(b).tobytes(), where
    else:
        assert a == b, where


def assert_same_clouds(
    expected: list[PointCloud], loaded: dict[tuple[str, str], PointCloud]
) -> None:
    assert list(loaded) == [(t, s) for t, subs in SUBTASKS.items() for s in subs]
    for cloud in expected:
        got = loaded[(cloud.task, cloud.subtask)]
        where = f"{cloud.task}/{cloud.subtask}"
        assert set(got.table) == set(cloud.table), where
        for name, column in cloud.table.items():
            column = np.asarray(column)
            kind = {"i": "i", "u": "i", "f": "f", "U": "U"}[column.dtype.kind]
            assert got.table[name].dtype.kind == kind, (where, name)
            assert got.table[name].shape == column.shape, (where, name)
            assert got.table[name].tolist() == column.tolist(), (where, name)
        assert set(got.dmps) == set(cloud.dmps), where
        for variant, records in cloud.dmps.items():
            assert len(got.dmps[variant]) == len(records)
            for i, (a, b) in enumerate(zip(records, got.dmps[variant], strict=True)):
                assert set(a) == set(b), (where, variant, i)
                for key in a:
                    value = a[key]
                    if isinstance(value, np.floating):
                        value = float(value)
                    assert_same_value(value, b[key], f"{where}/{variant}[{i}].{key}")


def make_clouds(seed: int = 0, n_records: int = 3) -> list[PointCloud]:
    """One point cloud per (task, sub-task) with 1..n_records real records each."""
    rng = np.random.default_rng(seed)
    clouds = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the paper preset warns about its kernels on purpose
        for task, subtasks in SUBTASKS.items():
            for subtask in subtasks:
                family = variant_family(task, subtask)
                n = 1 + len(clouds) % n_records
                dmps = _records(family, rng, n)
                table = _table(family, rng, n, dmps)
                clouds.append(PointCloud(task, subtask, table, dmps))
    assert KEY_KINDS
    return clouds


@pytest.fixture(scope="session")
def clouds() -> list[PointCloud]:
    return make_clouds()


@pytest.fixture(scope="session")
def good_file(tmp_path_factory: pytest.TempPathFactory, clouds: list[PointCloud]) -> Path:
    """A written dataset; tests must copy it before changing it."""
    from dmpbank.dataset import write_dataset

    path = tmp_path_factory.mktemp("good") / "dataset.h5"
    write_dataset(path, clouds, PROVENANCE)
    return path
