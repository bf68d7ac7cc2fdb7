"""Writers of plans in the layouts robotics users know (CSV, JSON, YAML in ROS layouts)."""

from dmpbank.export._writers import (
    DEFAULT_FRAME_ID,
    plan_columns,
    plan_to_dict,
    plan_to_ros,
    write_plan,
)

__all__ = ["DEFAULT_FRAME_ID", "plan_columns", "plan_to_dict", "plan_to_ros", "write_plan"]
