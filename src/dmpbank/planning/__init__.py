"""Planning: task + target (+ start) -> Cartesian reference in the robot frame."""

from dmpbank.planning._frame import FrameMap, default_frame_map
from dmpbank.planning._plan import (
    METHODS,
    Batch,
    BatchResult,
    Plan,
    Planner,
    attach_joints,
    plan,
)

__all__ = [
    "METHODS",
    "Batch",
    "BatchResult",
    "FrameMap",
    "Plan",
    "Planner",
    "attach_joints",
    "default_frame_map",
    "plan",
]
