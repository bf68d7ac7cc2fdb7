"""The paper's evaluation workspace, its 990-target grid and the start p0 (INTERFACES)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "P0",
    "WORKSPACE_MAX",
    "WORKSPACE_MIN",
    "extremes",
    "grid_targets",
    "held_samples",
    "inside_box",
    "inside_workspace",
]

#: Lower and upper corners of the workspace box, metres, robot base frame.
WORKSPACE_MIN = np.array([-0.7, -0.35, 0.0])
WORKSPACE_MAX = np.array([-0.45, 0.35, 0.5])
#: The paper's initial position p0, metres.
P0 = np.array([-0.5, 0.2, 0.15])
#: Tolerance of the inside test, metres.
TOLERANCE_M = 1e-9


def grid_targets(spacing_m: float = 0.05) -> NDArray[np.float64]:
    """The workspace lattice (6 x 15 x 11 = 990 points at 0.05 m), shape (n_targets, 3).

    Ordered with x slowest and z fastest.
    """
    axes = [
        np.linspace(lo, hi, round((hi - lo) / spacing_m) + 1)
        for lo, hi in zip(WORKSPACE_MIN, WORKSPACE_MAX, strict=True)
    ]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack(mesh, axis=-1).reshape(-1, 3)


def held_samples(position: NDArray[np.float64]) -> NDArray[np.float64]:
    """``position`` (..., n_steps, 3), or its first sample (..., 1, 3) if it is a view that
    repeats one sample along time (a pose held in place, broadcast with stride 0): tests of
    every sample then look at the one sample there is."""
    if position.ndim >= 2 and position.shape[-2] > 1 and position.strides[-2] == 0:
        return position[..., :1, :]
    return position


def extremes(position: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest and highest coordinate of each trajectory along time.

    Parameters
    ----------
    position : ndarray, shape (..., n_steps, 3)
        A rollout's time-major view reduces over contiguous rows; a held pose (see
        :func:`held_samples`) over its one sample.

    Returns
    -------
    lo, hi : ndarray, shape (..., 3)
        NaN where a coordinate is NaN at some sample.
    """
    position = held_samples(np.asarray(position, dtype=float))
    return position.min(axis=-2), position.max(axis=-2)


def inside_box(
    lo: NDArray[np.float64], hi: NDArray[np.float64], tolerance: float = TOLERANCE_M
) -> NDArray[np.bool_]:
    """Whether trajectories with these :func:`extremes` (..., 3) stay in the closed box
    (``tolerance`` m, 1e-9 by default); False where an extreme is NaN. Shape (...)."""
    ok = (lo >= WORKSPACE_MIN - tolerance) & (hi <= WORKSPACE_MAX + tolerance)
    return np.asarray(ok.all(axis=-1), dtype=bool)


def inside_workspace(position: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether every sample of each trajectory lies in the closed box (1e-9 m tolerance).

    Parameters
    ----------
    position : ndarray, shape (..., n_steps, 3)

    Returns
    -------
    inside : ndarray of bool, shape (...)
        Computed from the :func:`extremes` along time (:func:`inside_box`).
    """
    return inside_box(*extremes(position))
