"""The rigid map between the human shoulder frame (the dataset's) and the robot base frame."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError
from dmpbank.evaluation_grid import WORKSPACE_MAX, WORKSPACE_MIN

__all__ = ["FrameMap", "default_frame_map"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FrameMap:
    """``p_robot = rotation @ p_shoulder + translation_m`` (and the inverse).

    Attributes
    ----------
    rotation : ndarray, shape (3, 3)
        Proper rotation, robot <- shoulder.
    translation_m : ndarray, shape (3,)
        Position of the shoulder frame's origin in the robot frame, metres.
    """

    rotation: FloatArray
    translation_m: FloatArray

    def __post_init__(self) -> None:
        r = np.asarray(self.rotation, dtype=float)
        p = np.asarray(self.translation_m, dtype=float)
        if r.shape != (3, 3) or p.shape != (3,) or not np.all(np.isfinite(r)):
            raise InputError("frame map needs a (3, 3) rotation and a (3,) translation")
        if not np.allclose(r @ r.T, np.eye(3), atol=1e-9) or np.linalg.det(r) < 0:
            raise InputError("frame map rotation is not a proper rotation matrix")
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "translation_m", p)

    def to_robot(self, p: Any) -> FloatArray:
        """Points (..., 3) from the shoulder frame to the robot frame."""
        out: FloatArray = np.asarray(p, dtype=float) @ self.rotation.T + self.translation_m
        return out

    def to_shoulder(self, p: Any) -> FloatArray:
        """Points (..., 3) from the robot frame to the shoulder frame."""
        out: FloatArray = (np.asarray(p, dtype=float) - self.translation_m) @ self.rotation
        return out

    def vectors_to_robot(self, v: Any) -> FloatArray:
        """Free vectors (velocities, accelerations) (..., 3) to the robot frame."""
        out: FloatArray = np.asarray(v, dtype=float) @ self.rotation.T
        return out

    def rotation_quat_wxyz(self) -> FloatArray:
        """The rotation as a unit quaternion (w, x, y, z) (computed once)."""
        return self._quat_wxyz.copy()

    @cached_property
    def _quat_wxyz(self) -> FloatArray:
        from scipy.spatial.transform import Rotation

        xyzw = Rotation.from_matrix(self.rotation).as_quat()
        return np.array([xyzw[3], xyzw[0], xyzw[1], xyzw[2]])

    def as_dict(self) -> dict[str, list[float] | list[list[float]]]:
        """Plain lists, for JSON."""
        return {"rotation": self.rotation.tolist(), "translation_m": self.translation_m.tolist()}


def default_frame_map(targets_shoulder_m: Any | None = None) -> FrameMap:
    """The map that puts the demonstrated targets in the middle of the evaluation workspace.

    The human and the robot face each other: the shoulder frame's forward axis (x) points along
    the robot's -x (the robot reaches towards -x into its workspace), so the rotation is pi about
    the vertical; the translation puts the centroid of the shelf targets at the centre of the
    workspace box. With the default protocol's nine targets (centroid (0.262, 0, 0.19) m in the
    shoulder frame) that is ``translation_m = (-0.313, 0, 0.06)``.

    Parameters
    ----------
    targets_shoulder_m : array_like, shape (n_targets, 3), optional
        Demonstrated targets in the shoulder frame; the default protocol's nominal targets if
        omitted.
    """
    if targets_shoulder_m is None:
        from dmpbank.protocol import default_protocol

        targets_shoulder_m = [t.position_m for t in default_protocol(n_subjects=1).targets]
    targets = np.asarray(targets_shoulder_m, dtype=float).reshape(-1, 3)
    rotation = np.diag([-1.0, -1.0, 1.0])
    centre = 0.5 * (WORKSPACE_MIN + WORKSPACE_MAX)
    return FrameMap(rotation, centre - rotation @ targets.mean(axis=0))
