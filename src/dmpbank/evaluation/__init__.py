"""Evaluation: the paper's Table I on the 990-target grid, leave-one-subject-out, figures."""

from dmpbank.evaluation._criteria import (
    GOAL_TOLERANCE_M,
    ROTATION_FRACTION,
    cycle_rotations,
    judge_discrete,
    judge_hammering,
    judge_screwing,
    strike_points,
)
from dmpbank.evaluation._evaluate import (
    PAPER_TABLE,
    Evaluation,
    SubtaskResult,
    evaluate,
    evaluate_robot,
    evaluate_subtask,
)

__all__ = [
    "GOAL_TOLERANCE_M",
    "PAPER_TABLE",
    "ROTATION_FRACTION",
    "Evaluation",
    "SubtaskResult",
    "cycle_rotations",
    "evaluate",
    "evaluate_robot",
    "evaluate_subtask",
    "judge_discrete",
    "judge_hammering",
    "judge_screwing",
    "strike_points",
]
