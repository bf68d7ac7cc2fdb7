"""Shared demonstrations for the DMP tests."""

from __future__ import annotations

import numpy as np
import pytest

P0 = np.array([-0.5, 0.2, 0.15])


def min_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def reach_with_lift(
    start: np.ndarray = P0,
    displacement: tuple[float, float, float] = (-0.15, -0.3, 0.2),
    lift_m: float = 0.04,
    n_steps: int = 300,
    rate_hz: float = 60.0,
) -> tuple[np.ndarray, np.ndarray]:
    """A minimum-jerk reach (0.39 m by default) with a vertical bump, at 60 Hz."""
    t = np.arange(n_steps) / rate_hz
    s = t / t[-1]
    y = start + min_jerk(s)[:, None] * np.asarray(displacement)
    y[:, 2] += lift_m * np.sin(np.pi * s) ** 2
    return t, y


@pytest.fixture
def reach() -> tuple[np.ndarray, np.ndarray]:
    return reach_with_lift()


@pytest.fixture
def grid_goals() -> np.ndarray:
    from dmpbank.evaluation_grid import grid_targets

    return grid_targets()
