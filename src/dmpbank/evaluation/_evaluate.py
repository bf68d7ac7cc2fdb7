"""Table I: every sub-task on the paper's 990-target grid, by both criteria, for each method."""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.evaluation._criteria import (
    GOAL_TOLERANCE_M,
    goal_reached,
    screw_distance,
    strikes_hit,
    strikes_hit_rigid,
    turned_enough,
)
from dmpbank.evaluation_grid import P0, extremes, grid_targets, inside_box
from dmpbank.planning import METHODS, Planner
from dmpbank.tasks import SUBTASKS

__all__ = [
    "PAPER_TABLE",
    "Evaluation",
    "SubtaskResult",
    "evaluate",
    "evaluate_robot",
    "evaluate_subtask",
]

FloatArray = NDArray[np.float64]

#: The paper's Table I, success rate in percent (None: not computed in the paper).
PAPER_TABLE: dict[tuple[str, str], float | None] = {
    ("handling-goods", "reaching"): 81.81,
    ("handling-goods", "moving"): 82.42,
    ("handling-goods", "homing"): 90.90,
    ("hammering", "reaching-hammer"): 78.79,
    ("hammering", "reaching-nail"): 62.37,
    ("hammering", "hammering"): 55.86,
    ("hammering", "releasing-hammer"): 75.75,
    ("hammering", "homing"): 62.22,
    ("screwing", "reaching-screwdriver"): 56.24,
    ("screwing", "reaching-screw"): 65.35,
    ("screwing", "screwing"): None,
    ("screwing", "releasing-screwdriver"): 63.33,
    ("screwing", "homing"): 58.78,
}


@dataclass
class SubtaskResult:
    """One row of Table I for one method (the JSON ``results`` entries of INTERFACES).

    Beyond INTERFACES' keys: ``paper_success_rate`` (the paper's published value),
    ``n_constrained`` (method dmpbank, discrete: targets whose plan had to be flattened to stay
    inside) and ``shape_deviation_p90_mm`` (90th percentile of the deviation).
    """

    method: str
    task: str
    subtask: str
    n_targets: int
    n_success: int
    success_rate: float
    n_outside_workspace: int
    n_goal_missed: int
    n_refused: int
    shape_deviation_mm: float | None
    paper_success_rate: float | None
    n_constrained: int | None = None
    shape_deviation_p90_mm: float | None = None
    refusals: list[dict[str, Any]] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        """The INTERFACES keys (refusals go to the report folder, not the JSON)."""
        out = asdict(self)
        out.pop("refusals")
        return out


@dataclass
class Evaluation:
    """All rows, and the wall time per method (plan and judge, after loading)."""

    results: list[SubtaskResult]
    seconds: dict[str, float]
    n_targets: int


def evaluate_subtask(
    planner: Planner, task: str, subtask: str, method: str, targets: FloatArray
) -> SubtaskResult:
    """Plan and judge one sub-task on ``targets`` (robot frame) with one method."""
    idx = planner.index(task, subtask)
    family = idx.cloud.family
    starts = P0 if family == "discrete" else targets
    batch = planner.batch(task, subtask, targets, starts, method, derivatives=False)
    n = len(targets)
    second = np.zeros(n, dtype=bool)
    emitted = np.zeros(n, dtype=bool)
    deviation = np.full(n, np.nan)
    # Per plan: its extremes along time (the workspace test is made on them for all plans at
    # once), and what the second criterion needs.
    lo, hi = np.full((n, 3), np.nan), np.full((n, 3), np.nan)
    end = np.full((n, 3), np.nan)
    far = np.full(n, np.nan)
    if family == "screwing":
        turned = _screwing_turns(idx, batch.groups)
    for i_group, g in enumerate(batch.groups):
        sel = g.indices
        emitted[sel] = True
        rigid = g.rigid
        if rigid is not None:  # one shape moved rigidly: its extremes move with it
            shape, offsets = rigid
            lo[sel], hi[sel] = shape.min(axis=0) + offsets, shape.max(axis=0) + offsets
        else:
            lo[sel], hi[sel] = extremes(g.position)
        if family == "discrete":
            end[sel] = g.position[:, -1]
        elif family == "hammering":
            period = idx.dmp(g.variant, g.record).period_s_
            rate = 1.0 / float(g.t[1] - g.t[0])
            if rigid is not None:
                second[sel] = strikes_hit_rigid(shape, offsets, targets[sel], rate, period)
            else:
                second[sel] = strikes_hit(g.position, targets[sel], rate, period)
        else:
            far[sel] = screw_distance(g.position, targets[sel])
            second[sel] = turned[i_group]
        if g.shape_deviation is not None:
            deviation[sel] = g.shape_deviation
    inside = inside_box(lo, hi) & emitted
    if family == "discrete":
        second = goal_reached(end, targets) & emitted
    elif family == "screwing":
        inside &= far < GOAL_TOLERANCE_M
    success = inside & second & emitted
    dev = dev_p90 = None
    n_constrained = None
    if method == "dmpbank" and family == "discrete":
        dev = float(np.nanmedian(deviation) * 1e3)
        dev_p90 = float(np.nanpercentile(deviation, 90) * 1e3)
        n_constrained = int(np.sum(deviation > 0))
    refusals = [
        {"target": targets[i].tolist(), "reason": reason}
        for i, reason in sorted(batch.refused.items())
    ]
    return SubtaskResult(
        method=method,
        task=task,
        subtask=subtask,
        n_targets=n,
        n_success=int(success.sum()),
        success_rate=float(100.0 * success.sum() / n),
        n_outside_workspace=int((emitted & ~inside).sum()),
        n_goal_missed=int((emitted & ~second).sum()),
        n_refused=len(batch.refused),
        shape_deviation_mm=dev,
        paper_success_rate=PAPER_TABLE[(task, subtask)],
        n_constrained=n_constrained,
        shape_deviation_p90_mm=dev_p90,
        refusals=refusals,
    )


def _screwing_turns(idx: Any, groups: Sequence[Any]) -> list[Any]:
    """The turn criterion of every group's plans (one pass over all of them).

    A group whose plans share one orientation (a broadcast view, as both methods give) is
    judged once; otherwise every plan is.

    Returns
    -------
    list
        Per group, a bool (shared orientation) or an ndarray of bool, shape (m,).
    """
    quats, rates, periods, demos, owner = [], [], [], [], []
    for i, g in enumerate(groups):
        quat = g.quaternion
        assert quat is not None
        rows = [quat[0]] if quat.strides[0] == 0 else list(quat)
        quats.extend(rows)
        rates.extend([1.0 / float(g.t[1] - g.t[0])] * len(rows))
        periods.extend([float(idx.dmp(g.variant, g.record).period_s_)] * len(rows))
        demos.extend([float(idx.cloud.table["amplitude"][g.record])] * len(rows))
        owner.extend([i] * len(rows))
    if not quats:
        return []
    ok = turned_enough(quats, np.array(rates), np.array(periods), np.array(demos))
    bounds = np.searchsorted(np.asarray(owner), np.arange(len(groups) + 1))
    out: list[Any] = []
    for i, g in enumerate(groups):
        mine = ok[bounds[i] : bounds[i + 1]]
        out.append(bool(mine[0]) if g.quaternion.strides[0] == 0 else mine)
    return out


def evaluate(
    planner: Planner,
    methods: Sequence[str] = ("paper", "dmpbank"),
    *,
    targets: FloatArray | None = None,
    progress: bool = True,
) -> Evaluation:
    """Table I for every sub-task and method.

    Parameters
    ----------
    planner : Planner
    methods : sequence of str
    targets : ndarray, shape (n_targets, 3), optional
        The paper's 990-point grid by default.
    progress : bool
        A tqdm bar on stderr when it is a terminal.
    """
    from tqdm import tqdm

    grid = grid_targets() if targets is None else np.asarray(targets, dtype=float)
    pairs = [(task, sub) for task, subs in SUBTASKS.items() for sub in subs]
    for task, sub in pairs:  # start-up: KD-trees, not timed
        planner.index(task, sub)
    results: list[SubtaskResult] = []
    seconds: dict[str, float] = {}
    bar = tqdm(
        total=len(pairs) * len(methods),
        desc="evaluate",
        unit="sub-task",
        disable=not (progress and sys.stderr.isatty()),
    )
    for method in methods:
        if method not in METHODS:
            from dmpbank.errors import InputError

            raise InputError(f"unknown method {method!r}; valid methods: {', '.join(METHODS)}")
        started = time.perf_counter()
        for task, sub in pairs:
            results.append(evaluate_subtask(planner, task, sub, method, grid))
            bar.update()
        seconds[method] = time.perf_counter() - started
    bar.close()
    return Evaluation(results, seconds, len(grid))


def evaluate_robot(
    planner: Planner,
    robot_name: str,
    method: str = "dmpbank",
    *,
    targets: FloatArray | None = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Per sub-task, the share of targets whose plan the robot can follow.

    Feasible = IK along the whole plan within the joint position and velocity limits with
    flange error <= 1 mm at every waypoint (``dmpbank.robot.robot_feasibility``; orientations,
    where a sub-task has them, turn the robot's default tool orientation as the hand turns).
    Refused targets count as infeasible.

    Returns
    -------
    list of dict
        ``{robot, method, task, subtask, n_targets, n_feasible, feasible_rate, reasons}`` with
        ``reasons`` the five most common failure kinds and their counts.
    """
    from collections import Counter

    from tqdm import tqdm

    from dmpbank.robot import load_robot, robot_feasibility

    robot = load_robot(robot_name)
    grid = grid_targets() if targets is None else np.asarray(targets, dtype=float)
    pairs = [(task, sub) for task, subs in SUBTASKS.items() for sub in subs]
    bar = tqdm(
        total=len(pairs) * len(grid),
        desc=f"robot {robot_name}",
        unit="plan",
        disable=not (progress and sys.stderr.isatty()),
    )
    out = []
    for task, sub in pairs:
        family = planner.index(task, sub).cloud.family
        starts = P0 if family == "discrete" else grid
        batch = planner.batch(task, sub, grid, starts, method, derivatives=False)
        plans = []
        for g in batch.groups:
            for i in range(len(g.indices)):
                quat = None if g.quaternion is None else g.quaternion[i]
                plans.append((g.position[i], quat, g.t))
        report = robot_feasibility(robot, plans, tool_relative=True, progress=bar.update)
        bar.update(len(batch.refused))
        kinds: Counter[str] = Counter()
        for reason in report.reasons:
            if reason is not None:
                kinds[reason.split(": ", 1)[-1].split(":")[0]] += 1
        kinds.update({"refused by the planner": len(batch.refused)} if batch.refused else {})
        out.append(
            {
                "robot": robot_name,
                "method": method,
                "task": task,
                "subtask": sub,
                "n_targets": len(grid),
                "n_feasible": report.n_feasible,
                "feasible_rate": 100.0 * report.n_feasible / len(grid),
                "reasons": dict(kinds.most_common(5)),
            }
        )
    bar.close()
    return out
