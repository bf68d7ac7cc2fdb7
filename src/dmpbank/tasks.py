"""The protocol's tasks and sub-tasks, in order, as the ids of ``INTERFACES.md``."""

from __future__ import annotations

from typing import Literal

from dmpbank.errors import InputError

__all__ = ["RHYTHMIC_SUBTASKS", "SUBTASKS", "TASKS", "check_ids", "is_rhythmic", "subtask_kind"]

#: task -> its sub-tasks in execution order.
SUBTASKS: dict[str, tuple[str, ...]] = {
    "handling-goods": ("reaching", "moving", "homing"),
    "hammering": ("reaching-hammer", "reaching-nail", "hammering", "releasing-hammer", "homing"),
    "screwing": (
        "reaching-screwdriver",
        "reaching-screw",
        "screwing",
        "releasing-screwdriver",
        "homing",
    ),
}
TASKS: tuple[str, ...] = tuple(SUBTASKS)
#: (task, subtask) pairs learned by rhythmic DMPs; every other pair is discrete.
RHYTHMIC_SUBTASKS: frozenset[tuple[str, str]] = frozenset(
    {("hammering", "hammering"), ("screwing", "screwing")}
)


def is_rhythmic(task: str, subtask: str) -> bool:
    """Return True if ``task/subtask`` is a rhythmic sub-task."""
    return (task, subtask) in RHYTHMIC_SUBTASKS


def subtask_kind(task: str, subtask: str) -> Literal["discrete", "rhythmic"]:
    """Return ``"rhythmic"`` or ``"discrete"`` for a validated ``task/subtask``."""
    check_ids(task, subtask)
    return "rhythmic" if is_rhythmic(task, subtask) else "discrete"


def check_ids(task: str, subtask: str | None = None) -> None:
    """Raise :class:`InputError` listing the valid choices if an id is unknown."""
    if task not in SUBTASKS:
        raise InputError(f"unknown task {task!r}; valid tasks: {', '.join(TASKS)}")
    if subtask is not None and subtask not in SUBTASKS[task]:
        raise InputError(
            f"unknown sub-task {subtask!r} of task {task!r}; "
            f"valid sub-tasks: {', '.join(SUBTASKS[task])}"
        )
