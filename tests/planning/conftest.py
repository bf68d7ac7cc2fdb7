"""A small in-memory dataset learned from synthetic segments (no files, no pipeline)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from dmpbank.dataset import PointCloud
from dmpbank.dataset._build import learn_segment
from dmpbank.rotations import qexp, quat_to_rpy
from dmpbank.tasks import SUBTASKS, is_rhythmic

RATE = 60.0


def _reach(start: np.ndarray, goal: np.ndarray, lift: float, n: int = 60) -> np.ndarray:
    s = np.linspace(0, 1, n)
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    y = start + mj[:, None] * (goal - start)
    y[:, 2] += lift * np.sin(np.pi * s) ** 2
    return y


def _hammer(nail: np.ndarray, n: int = 150, period: float = 0.45) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) / RATE
    w = 2 * np.pi / period
    lift = 0.5 * (1 - np.cos(w * t))  # 0 at the strike, 1 at the top
    y = nail + np.stack([0.004 * np.sin(w * t), 0.002 * np.cos(w * t), 0.08 * lift], axis=1)
    q = qexp((0.6 * lift)[:, None] * np.array([0.0, 1.0, 0.0]))
    return y, q


def _screw(screw: np.ndarray, n: int = 150, period: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) / RATE
    q = qexp((0.8 * np.sin(2 * np.pi * t / period))[:, None] * np.array([1.0, 0.0, 0.0]))
    return np.broadcast_to(screw, (n, 3)).copy(), q


class MemoryDataset:
    """Duck-typed stand-in for a loaded dataset: ``cloud(task, subtask)``."""

    def __init__(self, clouds: dict[tuple[str, str], PointCloud]) -> None:
        self.clouds = clouds

    def cloud(self, task: str, subtask: str) -> PointCloud:
        return self.clouds[(task, subtask)]


def make_clouds(n_per_cloud: int = 4, seed: int = 3) -> dict[tuple[str, str], PointCloud]:
    rng = np.random.default_rng(seed)
    rest = np.array([0.05, -0.05, -0.45])
    clouds = {}
    for task, subtasks in SUBTASKS.items():
        for sub in subtasks:
            rows: list[dict[str, Any]] = []
            variants: list[dict[str, dict[str, Any]]] = []
            for i in range(n_per_cloud):
                target = np.array([0.27, 0.0, 0.19]) + rng.uniform(-0.1, 0.1, 3)
                if is_rhythmic(task, sub):
                    y, q = _hammer(target) if sub == "hammering" else _screw(target)
                else:
                    y = _reach(rest, target, 0.05 if sub == "moving" else 0.0)
                    q = np.tile([1.0, 0.0, 0.0, 0.0], (len(y), 1))
                t = np.arange(len(y)) / RATE
                key, amp, var = learn_segment(task, sub, t, y, q, quat_to_rpy(q), RATE)
                rows.append(
                    {
                        "subject": f"S{i + 1:02d}",
                        "sex": "M",
                        "repetition": 1,
                        "target_id": i,
                        "target": target,
                        "source_file": f"S{i + 1:02d}/{task}.c3d",
                        "source_sha256": "0" * 64,
                        "segment_start_s": 0.0,
                        "segment_end_s": float(t[-1]),
                        "segment_source": "events",
                        "start": y[0],
                        "goal": y[-1],
                        "key": key,
                        "amplitude": amp,
                    }
                )
                variants.append(var)
            cloud = PointCloud(task, sub)
            for name in rows[0]:
                values = [r[name] for r in rows]
                cloud.table[name] = (
                    np.array(values, dtype=str)
                    if isinstance(values[0], str)
                    else np.asarray(values)
                )
            for name in variants[0]:
                cloud.dmps[name] = [v[name] for v in variants]
            cloud.validate()
            clouds[(task, sub)] = cloud
    return clouds


@pytest.fixture(scope="session")
def memory_dataset() -> MemoryDataset:
    return MemoryDataset(make_clouds())
