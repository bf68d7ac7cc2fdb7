"""Time trajectory IK on planned paths and check that the default mounts reach the workspace.

Usage::

    python benchmarks/ik.py [--plans 15] [--waypoints 300] [--no-grid] [--robot NAME ...]

Prints one JSON document with, per robot (``panda``, ``iiwa14``, ``ur5e``):

* ``ik``: the wall time of :func:`dmpbank.robot.ik_trajectory` for one plan of ``--waypoints``
  waypoints (median, min and max over ``--plans`` plans, milliseconds), and Jacobian evaluations
  per waypoint. The plans are ``Planner(default dataset).plan("handling-goods", "moving",
  target, method="dmpbank")`` for random grid targets (seed 0), resampled (linear interpolation
  in time) to ``--waypoints`` samples over the plan's duration. Discrete plans carry no
  orientation, so the flange is asked to keep the robot's default tool orientation
  (``robot.tool_quat``, pointing down) at every waypoint: the full 6-D problem. The first
  waypoint is solved from ``robot.home``; each next one is warm-started from the previous one.
  Also how many plans were feasible (position, velocity limits) and why not.
* ``grid``: IK at the 990 targets of ``dmpbank.evaluation_grid.grid_targets()`` at the default
  tool orientation within the joint limits (count reachable, smallest joint-limit margin in rad),
  and the reach margin: the largest inflation d (m) of the workspace box, out of 0.005, 0.01, 0.02,
  0.04, 0.06, 0.08, 0.1, for which every point of the inflated box's 0.05 m lattice (its faces
  moved out by d) is still reachable.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from typing import Any

import numpy as np

import dmpbank.robot as robot_mod
from dmpbank.dataset import default_dataset_path, load_dataset
from dmpbank.evaluation_grid import WORKSPACE_MAX, WORKSPACE_MIN, grid_targets
from dmpbank.planning import Planner

INFLATIONS_M = (0.005, 0.01, 0.02, 0.04, 0.06, 0.08, 0.1)


def _box(d: float) -> np.ndarray:
    axes = [
        np.linspace(lo - d, hi + d, round((hi - lo + 2 * d) / 0.05) + 1)
        for lo, hi in zip(WORKSPACE_MIN, WORKSPACE_MAX, strict=True)
    ]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def _resample(t: np.ndarray, y: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    tn = np.linspace(t[0], t[-1], n)
    return tn, np.stack([np.interp(tn, t, y[:, k]) for k in range(y.shape[1])], axis=1)


def bench_ik(robot: Any, paths: list[tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    times_ms: list[float] = []
    per_wp: list[float] = []
    reasons: list[str] = []
    feasible = 0
    for t, pos in paths:
        quats = np.tile(robot.tool_quat, (len(t), 1))
        t0 = time.perf_counter()
        traj = robot_mod.ik_trajectory(robot, pos, quats, t=t)
        times_ms.append((time.perf_counter() - t0) * 1e3)
        per_wp.append(traj.iterations / len(t))
        feasible += traj.success
        if traj.reason:
            reasons.append(traj.reason)
    return {
        "ms_per_plan_median": round(statistics.median(times_ms), 2),
        "ms_per_plan_min": round(min(times_ms), 2),
        "ms_per_plan_max": round(max(times_ms), 2),
        "jacobian_evaluations_per_waypoint": round(statistics.median(per_wp), 3),
        "n_plans": len(paths),
        "n_feasible": feasible,
        "failures": reasons,
    }


def bench_grid(robot: Any) -> dict[str, Any]:
    t0 = time.perf_counter()
    rep = robot_mod.check_reachability(robot, grid_targets())
    seconds = time.perf_counter() - t0
    inflation = 0.0
    for d in INFLATIONS_M:
        r = robot_mod.check_reachability(robot, _box(d), restarts=10, diagnose=False)
        if r.n_reachable < r.n_points:
            break
        inflation = d
    return {
        "n_targets": rep.n_points,
        "n_reachable": rep.n_reachable,
        "min_joint_limit_margin_rad": round(rep.min_joint_margin_rad, 4),
        "reach_margin_m": inflation,
        "seconds": round(seconds, 2),
        "failures": rep.reasons[:10],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", type=int, default=15)
    parser.add_argument("--waypoints", type=int, default=300)
    parser.add_argument("--no-grid", action="store_true")
    parser.add_argument("--robot", nargs="*", default=list(robot_mod.ROBOTS))
    args = parser.parse_args(argv)

    planner = Planner(load_dataset(default_dataset_path()))
    grid = grid_targets()
    rng = np.random.default_rng(0)
    paths = []
    for idx in rng.choice(len(grid), size=args.plans, replace=False):
        plan = planner.plan("handling-goods", "moving", grid[idx], method="dmpbank")
        paths.append(_resample(plan.t, plan.position, args.waypoints))

    out: dict[str, Any] = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "waypoints": args.waypoints,
        "robots": {},
    }
    for name in args.robot:
        robot = robot_mod.load_robot(name)
        robot_mod.ik_trajectory(robot, *paths[0][1:], t=paths[0][0])  # warm-up
        entry: dict[str, Any] = {
            "mount": robot.mount.round(4).tolist(),
            "tool_quat_wxyz": robot.tool_quat.tolist(),
            "ik": bench_ik(robot, paths),
        }
        if not args.no_grid:
            entry["grid"] = bench_grid(robot)
        out["robots"][name] = entry
        print(f"{name} done", file=sys.stderr)
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
