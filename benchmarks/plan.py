"""Plan-call latency: one ``Planner.plan`` call (lookup + rollout) on the bundled dataset (issue 4).

For each method (``paper``, ``dmpbank``) and five sub-tasks (handling-goods reaching, moving and
homing; hammering/hammering; screwing/screwing) it times single ``planner.plan(task, subtask,
target, start=..., method=m)`` calls on seeded random targets of the paper's 990-point grid
(``dmpbank.evaluation_grid.grid_targets``): first a warm-up pass over the same targets, then the
timed pass, one ``time.perf_counter`` pair per call; p50/p90/p99 in ms. Discrete sub-tasks start
at the paper's p0; hammering and screwing start at the target (as in the evaluation). A target
that method ``dmpbank`` refuses (hammering on the top face) raises ``InputError``; those calls are
counted and timed apart, not mixed into the plan latencies.

The cold first call (a fresh ``Planner``: KD-tree and DMP objects built on demand) is timed
separately, per sub-task and method (median, min and max over 5 fresh planners), as is loading
the dataset. The module-level ``dmpbank.planning.plan`` (bundled dataset, cached ``Planner``) is
timed warm too.

    python benchmarks/plan.py            # 1000 calls per sub-task and method
    python benchmarks/plan.py --quick    # 500 calls

Stdout is exactly one JSON document; progress goes to stderr. The issue's target (warm plan p50
< 0.5 ms) is reported as an informational ``target`` block, judged on the discrete sub-tasks.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from typing import Any

import numpy as np

from _common import emit, environment, log, ms_stats, ratio

SUBTASKS: tuple[tuple[str, str], ...] = (
    ("handling-goods", "reaching"),
    ("handling-goods", "moving"),
    ("handling-goods", "homing"),
    ("hammering", "hammering"),
    ("screwing", "screwing"),
)
DISCRETE = {"reaching", "moving", "homing"}
METHODS = ("paper", "dmpbank")
TARGET_P50_MS = 0.5
MODULE_SUBTASK = ("handling-goods", "moving")
N_COLD = 5


def starts_for(subtask: str, targets: np.ndarray, p0: np.ndarray) -> np.ndarray:
    if subtask in DISCRETE:
        return np.broadcast_to(p0, targets.shape)
    return targets  # hammering and screwing: start at the nail / screw, as the evaluation does


def timed_pass(call: Any, targets: np.ndarray, starts: np.ndarray) -> tuple[list[float], ...]:
    """Time ``call(target, start)`` per target; (plan seconds, refused seconds)."""
    from dmpbank.errors import InputError

    ok: list[float] = []
    refused: list[float] = []
    clock = time.perf_counter
    for target, start in zip(targets, starts, strict=True):
        t0 = clock()
        try:
            call(target, start)
        except InputError:
            refused.append(clock() - t0)
            continue
        ok.append(clock() - t0)
    return ok, refused


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="500 calls per sub-task and method")
    parser.add_argument("--seed", type=int, default=0, help="seed of the target draw")
    parser.add_argument("--calls", type=int, default=None, help="calls per sub-task and method")
    args = parser.parse_args(argv)
    env = environment()  # at the start: the load average before the run
    n_calls = args.calls or (500 if args.quick else 1000)

    import dmpbank.planning as planning
    from dmpbank.dataset import default_dataset_path, load_dataset
    from dmpbank.evaluation_grid import P0, grid_targets

    path = default_dataset_path()
    log(f"load: {path}")
    t0 = time.perf_counter()
    ds = load_dataset(path)
    load_s = time.perf_counter() - t0

    grid = grid_targets()
    rng = np.random.default_rng(args.seed)
    picks = rng.integers(0, len(grid), size=n_calls)  # with replacement when n_calls > 990
    targets = grid[picks]

    # Cold: the first call of a fresh Planner, per sub-task and method (median of N_COLD fresh
    # planners: a single first call is at the mercy of a garbage collection).
    cold: dict[str, dict[str, dict[str, float]]] = {}
    for method in METHODS:
        cold[method] = {}
        for task, sub in SUBTASKS:
            start = starts_for(sub, targets[:1], P0)[0]
            samples = []
            for _ in range(N_COLD):
                fresh = planning.Planner(ds)
                t0 = time.perf_counter()
                fresh.plan(task, sub, targets[0], start=start, method=method)
                samples.append(1e3 * (time.perf_counter() - t0))
            cold[method][f"{task}/{sub}"] = {
                "median_ms": float(np.median(samples)),
                "min_ms": min(samples),
                "max_ms": max(samples),
            }
    t0 = time.perf_counter()
    fresh = planning.Planner(ds)
    planner_init_s = time.perf_counter() - t0

    planner = planning.Planner(ds)
    warm: dict[str, dict[str, Any]] = {}
    for method in METHODS:
        warm[method] = {}
        for task, sub in SUBTASKS:
            starts = starts_for(sub, targets, P0)

            def call(
                target: Any, start: Any, task: str = task, sub: str = sub, method: str = method
            ) -> Any:
                return planner.plan(task, sub, target, start=start, method=method)

            log(f"plan: {method} {task}/{sub}: warm-up + {n_calls} timed calls")
            timed_pass(call, targets, starts)  # warm-up over the same targets
            gc.collect()
            ok, refused = timed_pass(call, targets, starts)
            entry: dict[str, Any] = {
                "kind": "discrete" if sub in DISCRETE else "rhythmic",
                "start": "p0" if sub in DISCRETE else "the target",
                **ms_stats(ok),
                "n_refused": len(refused),
            }
            if refused:
                entry["refused_call"] = ms_stats(refused)
            plan = planner.plan(task, sub, targets[0], start=starts[0], method=method)
            entry["n_steps"] = len(plan.t)
            warm[method][f"{task}/{sub}"] = entry

    # The module-level function: bundled dataset, Planner cached by path and mtime.
    task, sub = MODULE_SUBTASK
    module: dict[str, Any] = {"subtask": f"{task}/{sub}"}
    for method in METHODS:
        t0 = time.perf_counter()
        planning.plan(task, sub, targets[0], start=P0, method=method)
        first_ms = 1e3 * (time.perf_counter() - t0)

        def mcall(target: Any, start: Any, method: str = method) -> Any:
            return planning.plan(task, sub, target, start=start, method=method)

        starts = starts_for(sub, targets, P0)
        timed_pass(mcall, targets, starts)
        gc.collect()
        ok, _ = timed_pass(mcall, targets, starts)
        stats = ms_stats(ok)
        planner_p50 = warm[method][f"{task}/{sub}"]["p50_ms"]
        module[method] = {
            "first_call_ms": first_ms,
            **stats,
            "p50_overhead_over_planner_plan_ms": stats["p50_ms"] - planner_p50,
            "p50_ratio_to_planner_plan": ratio(stats["p50_ms"], planner_p50),
        }

    discrete_p50 = {
        m: {k: v["p50_ms"] for k, v in warm[m].items() if v["kind"] == "discrete"} for m in METHODS
    }
    worst = {m: max(v.values()) for m, v in discrete_p50.items()}
    report = {
        "benchmark": "one warm Planner.plan call (lookup + rollout), bundled dataset",
        "config": {
            "dataset": str(path),
            "content_sha256": ds.content_sha256,
            "n_calls": n_calls,
            "targets": (
                f"{n_calls} grid points drawn with replacement by numpy default_rng({args.seed})"
                ".integers over the 990-point grid; the same targets for every sub-task/method"
            ),
            "timing": (
                "time.perf_counter around each call; a warm-up pass over the same targets first; "
                "gc.collect() before the timed pass, gc left enabled"
            ),
            "seed": args.seed,
            "quick": bool(args.quick),
            **env,
            "load_average_at_end": list(os.getloadavg()),
        },
        "load_dataset_s": load_s,
        "planner_init_ms": 1e3 * planner_init_s,
        "cold_first_call_ms": cold,
        "warm": warm,
        "module_level_plan": module,
        "ratios": {
            "dmpbank_over_paper_p50": {
                key: ratio(warm["dmpbank"][key]["p50_ms"], warm["paper"][key]["p50_ms"])
                for key in warm["paper"]
            },
        },
        "target": {
            "warm_p50_ms_under": TARGET_P50_MS,
            "judged_on": "discrete sub-tasks (reaching, moving, homing), each method",
            "note": (
                "issue 4 sets the target in its Planner section, i.e. for method paper; method "
                "dmpbank (issue 5, several candidate records per target) is judged the same way "
                "for information"
            ),
            "worst_discrete_p50_ms": worst,
            "met": {m: bool(worst[m] < TARGET_P50_MS) for m in METHODS},
            "rhythmic_p50_ms": {
                m: {k: v["p50_ms"] for k, v in warm[m].items() if v["kind"] == "rhythmic"}
                for m in METHODS
            },
        },
    }
    emit(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
