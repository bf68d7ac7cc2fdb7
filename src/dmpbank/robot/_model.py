"""Robot models: the bundled mesh-free URDFs, joint limits, end-effector frame and mount."""

from __future__ import annotations

import dataclasses
import importlib.resources
import itertools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from dmpbank.errors import InputError

__all__ = [
    "ROBOTS",
    "Robot",
    "default_mount",
    "default_tool_quat",
    "load_robot",
    "pose_matrix",
    "quat_to_matrix",
    "urdf_path",
]

FloatArray = NDArray[np.float64]

#: Names accepted by :func:`load_robot`, in the order of the documentation.
ROBOTS: tuple[str, ...] = ("panda", "iiwa14", "ur5e")


@dataclass(frozen=True)
class _Spec:
    urdf: str
    ee_frame: str
    #: Mount translation (planning frame, metres) and yaw about the planning z axis (rad).
    mount_xyz: tuple[float, float, float]
    mount_yaw: float
    #: Default tool orientation in the planning frame, (w, x, y, z).
    tool_quat: tuple[float, float, float, float]
    #: A comfortable configuration near the workspace centre, first warm start.
    home: tuple[float, ...]


# Default mounts (see docs/robot.md): every base stands upright at the height of the bottom of
# the workspace, on the centre line y = 0, facing the workspace (its +x axis along the planning
# frame's -x), so that every point of the 990-target grid is reachable with the flange pointing
# straight down (tool z = planning -z, tool x = planning -x) and a margin to the joint limits.
# The distances were chosen by solving IK on the full grid (benchmarks/ik.py --mounts).
_DOWN = (0.0, 0.0, 1.0, 0.0)  # rotation by pi about y: tool z -> -z, tool x -> -x
_DOWN_X = (0.0, 1.0, 0.0, 0.0)  # rotation by pi about x: tool z -> -z, tool x -> +x
_SPECS: dict[str, _Spec] = {
    "panda": _Spec(
        "panda.urdf",
        "panda_link8",
        (-0.125, 0.0, 0.0),
        np.pi,
        _DOWN,
        (-0.06, 0.04, 0.06, -2.57, 0.0, 2.61, 0.0),
    ),
    "iiwa14": _Spec(
        "iiwa14.urdf",
        "iiwa_link_ee",
        (-0.025, 0.0, 0.0),
        np.pi,
        _DOWN_X,
        (0.0, 0.73, 0.0, -1.69, 0.0, 0.73, 0.0),
    ),
    "ur5e": _Spec(
        "ur5e.urdf",
        "tool0",
        (-0.15, 0.0, 0.1),
        np.pi,
        _DOWN,
        (2.82, -1.36, 2.35, -2.56, -1.57, -1.89),
    ),
}


def urdf_path(name: str) -> Any:
    """The bundled URDF of robot ``name`` (an ``importlib.resources`` traversable)."""
    _check_name(name)
    return importlib.resources.files("dmpbank") / "robot" / "urdf" / _SPECS[name].urdf


def _check_name(name: str) -> None:
    if name not in _SPECS:
        raise InputError(f"unknown robot {name!r}; valid robots: {', '.join(ROBOTS)}")


def pose_matrix(
    position: Any = (0.0, 0.0, 0.0), quat_wxyz: Any = (1.0, 0.0, 0.0, 0.0)
) -> FloatArray:
    """A 4x4 homogeneous transform from a position and a (w, x, y, z) quaternion.

    Parameters
    ----------
    position : array_like, shape (3,)
    quat_wxyz : array_like, shape (4,)

    Returns
    -------
    ndarray, shape (4, 4)
    """
    out = np.eye(4)
    out[:3, :3] = quat_to_matrix(np.asarray(quat_wxyz, dtype=float))
    out[:3, 3] = np.asarray(position, dtype=float)
    return out


def quat_to_matrix(q: FloatArray) -> FloatArray:
    """Rotation matrices of unit quaternions (w, x, y, z), shape (..., 4) -> (..., 3, 3)."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty((*q.shape[:-1], 3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - w * z)
    out[..., 0, 2] = 2 * (x * z + w * y)
    out[..., 1, 0] = 2 * (x * y + w * z)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - w * x)
    out[..., 2, 0] = 2 * (x * z - w * y)
    out[..., 2, 1] = 2 * (y * z + w * x)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def default_mount(name: str) -> FloatArray:
    """The documented default mount of robot ``name``: planning frame <- robot base, (4, 4)."""
    _check_name(name)
    spec = _SPECS[name]
    c, s = np.cos(spec.mount_yaw), np.sin(spec.mount_yaw)
    out = np.eye(4)
    out[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    out[:3, 3] = spec.mount_xyz
    return out


def default_tool_quat(name: str) -> FloatArray:
    """The default tool orientation of robot ``name`` in the planning frame, (w, x, y, z)."""
    _check_name(name)
    return np.array(_SPECS[name].tool_quat, dtype=float)


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial arm: its Pinocchio model, limits, end-effector frame and mount.

    Attributes
    ----------
    name : str
        ``"panda"``, ``"iiwa14"`` or ``"ur5e"``.
    model, data : pinocchio.Model, pinocchio.Data
        Kinematic model built from the bundled URDF (robot base frame) and its workspace.
    joint_names : list of str
        The arm joints, in configuration order (n_joints,).
    lower, upper : ndarray, shape (n_joints,)
        Joint position limits, rad.
    velocity_limit : ndarray, shape (n_joints,)
        Joint velocity limits, rad/s.
    ee_frame : str
        End-effector frame (the flange: ``panda_link8``, ``iiwa_link_ee``, ``tool0``).
    ee_frame_id : int
        Its Pinocchio frame index.
    mount : ndarray, shape (4, 4)
        Homogeneous transform planning frame <- robot base.
    tool_quat : ndarray, shape (4,)
        Default tool orientation in the planning frame (w, x, y, z): used when a target has no
        orientation, and by the default mount's reachability check.
    home : ndarray, shape (n_joints,)
        Configuration used as the first warm start when none is given.
    reach_m : float
        Upper bound of the distance from the first joint's origin to the flange, metres.
    """

    name: str
    model: Any
    data: Any
    joint_names: list[str]
    lower: FloatArray
    upper: FloatArray
    velocity_limit: FloatArray
    ee_frame: str
    ee_frame_id: int
    mount: FloatArray
    tool_quat: FloatArray
    home: FloatArray
    reach_m: float
    base_inverse: FloatArray = field(repr=False)
    shoulder: FloatArray = field(repr=False)

    @property
    def n_joints(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    def with_mount(self, mount: Any) -> Robot:
        """A copy of this robot on another mount (planning frame <- base, (4, 4))."""
        m = _check_mount(mount)
        inv = np.asarray(np.linalg.inv(m), dtype=float)
        return dataclasses.replace(self, data=self.model.createData(), mount=m, base_inverse=inv)

    def with_limits(self, lower: Any = None, upper: Any = None) -> Robot:
        """A copy with other joint position limits (rad), for example tighter safety limits."""
        lo = self.lower if lower is None else np.asarray(lower, dtype=float).copy()
        hi = self.upper if upper is None else np.asarray(upper, dtype=float).copy()
        if lo.shape != self.lower.shape or hi.shape != self.upper.shape or np.any(lo > hi):
            raise InputError(f"joint limits must be ({self.n_joints},) arrays with lower <= upper")
        home = np.clip(self.home, lo, hi)
        return dataclasses.replace(
            self, data=self.model.createData(), lower=lo, upper=hi, home=home
        )


def _check_mount(mount: Any) -> FloatArray:
    m = np.asarray(mount, dtype=float)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise InputError(f"mount must be a finite 4x4 homogeneous transform, got shape {m.shape}")
    r = m[:3, :3]
    if (
        not np.allclose(r @ r.T, np.eye(3), atol=1e-6)
        or np.linalg.det(r) < 0
        or not np.allclose(m[3], [0, 0, 0, 1])
    ):
        raise InputError("mount must be a rigid transform (proper rotation, last row 0 0 0 1)")
    return m.copy()


def load_robot(name: str, mount: Any = None, *, ee_frame: str | None = None) -> Robot:
    """Load a bundled robot model.

    Parameters
    ----------
    name : {"panda", "iiwa14", "ur5e"}
    mount : array_like, shape (4, 4), optional
        Planning frame <- robot base; the robot's documented default (:func:`default_mount`)
        when None.
    ee_frame : str, optional
        End-effector frame; the flange by default. Any frame of the URDF (for example
        ``panda_hand_tcp``); the default mount is verified for the flange only.

    Returns
    -------
    Robot

    Raises
    ------
    dmpbank.errors.InputError
        Unknown robot name or frame, or a mount that is not a rigid transform.
    """
    _check_name(name)
    spec = _SPECS[name]
    with importlib.resources.as_file(urdf_path(name)) as path:
        model = pin.buildModelFromUrdf(str(path))
    frame = spec.ee_frame if ee_frame is None else ee_frame
    if not model.existFrame(frame):
        names = [f.name for f in model.frames]
        raise InputError(f"robot {name} has no frame {frame!r}; frames: {', '.join(names)}")
    m = default_mount(name) if mount is None else _check_mount(mount)
    joint_names = [str(n) for n in list(model.names)[1:]]
    shoulder = np.array(model.jointPlacements[1].translation, dtype=float)
    # Reach bound: sum of the joint-to-joint distances after joint 1, plus the flange offset.
    data = model.createData()
    q0 = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q0)
    fid = int(model.getFrameId(frame))
    points = [np.asarray(data.oMi[j].translation) for j in range(1, model.njoints)]
    points.append(np.asarray(data.oMf[fid].translation))
    reach = float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(points)))
    return Robot(
        name=name,
        model=model,
        data=model.createData(),
        joint_names=joint_names,
        lower=np.array(model.lowerPositionLimit, dtype=float),
        upper=np.array(model.upperPositionLimit, dtype=float),
        velocity_limit=np.array(model.velocityLimit, dtype=float),
        ee_frame=frame,
        ee_frame_id=fid,
        mount=m,
        tool_quat=np.array(spec.tool_quat, dtype=float),
        home=np.array(spec.home, dtype=float),
        reach_m=reach,
        base_inverse=np.asarray(np.linalg.inv(m), dtype=float),
        shoulder=shoulder,
    )
