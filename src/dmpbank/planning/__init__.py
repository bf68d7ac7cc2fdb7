"""Planning: task + target (+ start) -> Cartesian reference in the robot frame."""

from dmpbank.planning._frame import FrameMap, default_frame_map
from dmpbank.planning._plan import METHODS, Plan, Planner, default_dataset_path, plan

__all__ = [
    "METHODS",
    "FrameMap",
    "Plan",
    "Planner",
    "default_dataset_path",
    "default_frame_map",
    "plan",
]
