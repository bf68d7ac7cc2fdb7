"""Writers of plans in the layouts robotics users know (CSV, JSON)."""

from dmpbank.export._writers import plan_columns, plan_to_dict, write_plan

__all__ = ["plan_columns", "plan_to_dict", "write_plan"]
