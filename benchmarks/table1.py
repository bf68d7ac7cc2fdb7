"""Table I benchmark: the paper method's 12,870 rollouts, planned and judged, against
movement_primitives' rk4-cython rollouts of the same trajectories, in the same run (issue 5).

dmpbank: ``dmpbank.evaluation.evaluate(Planner(ds), methods=("paper",), progress=False)`` on the
bundled dataset (13 sub-tasks x 990 grid targets = 12,870 rollouts, each judged by the paper's
criteria), in three states (the machine is shared: a median of several short runs is steadier
than one; the minimum is reported too). The cold and DMPs-built states are timed 7 times before
the movement_primitives phase and once more after each of its 13 sub-task loops, so that both
sides are timed over the same stretch of time; the ratios use the median of all 20 runs
(16 with ``--quick``):

* cold: ``dmpbank.dmp.clear_caches()`` and a fresh ``Planner`` (KD-trees are built by
  ``evaluate`` before its clock starts; DMP objects are built from the file lazily, inside it);
* DMPs built: the same, but every record's DMP objects of the paper method are built from the file
  before the clock, as movement_primitives' DMP objects are built and fitted before its clock;
  every integration (each record's responses, every rollout) and all judging is inside it. This
  is the like-for-like timing the target is judged on;
* warm: the last planner again (every record's responses already computed), before and again
  after the movement_primitives phase (the warm ratio uses the mean of the two, which bracket it).

Planning alone: ``Planner.batch(task, subtask, grid, starts, "paper", derivatives=False)`` (as
``evaluate`` asks for it) for the 13 sub-tasks on a warm planner (median of repeats);
per sub-task plan and plan + judge (``evaluate_subtask``) timed just before and after each
sub-task's movement_primitives loop, for the per-sub-task ratios.

movement_primitives: for each sub-task, every record the paper method selected
(``Planner.batch(...).groups``: ``.record``, ``.t``, ``.indices``) gets a movement_primitives
``DMP`` with 50 weights per dimension fitted (not timed) to that record's own reproduced
trajectory in the shoulder frame, on the record's own time grid (same number of samples, same dt).
Then its ``open_loop(step_function="rk4-cython")`` rollouts are timed, one call per target, to the
same goals from the same starts as the paper method, on a seeded subset of the targets of each
sub-task (``--mp-rollouts`` per sub-task; ``--all`` for all 990), configure + rollout, after one
warm-up rollout per record:

* discrete sub-tasks: the record's ``paper`` DiscreteDMP rolled out to its own goal from its own
  start; MP configured with ``start_y`` = p0 and ``goal_y`` = the target (shoulder frame);
* hammering: the record's ``position-paper`` RhythmicDMP on its limit cycle (its reproduction);
  MP rolled out from the nail to the paper method's anchor for that nail;
* screwing: the record's ``rpy-paper`` RhythmicDMP on its limit cycle (its reproduction, roll,
  pitch, yaw); MP rolled out from its start to its end, once per target.

movement_primitives has no rhythmic DMP of this form (a periodic forcing term on a phase
oscillator with a moving anchor), so for the two rhythmic sub-tasks its discrete DMP on the same
number of samples and dimensions is a stand-in for the cost of integrating one trajectory; it is
timing only (the JSON says so per sub-task). dmpbank's paper method computes the orientation of
hammering and screwing once per record (it does not depend on the target) and broadcasts it,
when it is first read: the hammering criteria never read it, and the MP side does not roll it out
for hammering either; for screwing the MP side spends one rollout per target (as a per-target
planner would).

Per-rollout speedup = MP seconds per rollout / dmpbank seconds per rollout, where the MP figure for
the whole table is the sum over sub-tasks of (mean per-rollout time x 990) / 12,870 and dmpbank's
is Table I's time / 12,870 (planning and judging) in each state, also given for planning alone.

    python benchmarks/table1.py            # MP on 200 seeded targets per sub-task (2,600)
    python benchmarks/table1.py --quick    # MP on 100 per sub-task, fewer repeats
    python benchmarks/table1.py --all      # MP on all 12,870 (~1-2 minutes)

Stdout is exactly one JSON document; progress goes to stderr. The issue's target (>= 400x per
rollout) is reported as an informational ``target`` block, for the DMPs-built timing and for the
cold one.
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import sys
import time
from typing import Any

import numpy as np

from _common import emit, environment, log, ratio, version_of

N_BASIS = 50
TARGET_SPEEDUP = 400.0
BENCH_HINT = 'install the benchmark extra: pip install -e ".[bench]"'


# --------------------------------------------------------------------------- dmpbank


def cold_and_built(ds: Any) -> tuple[float, float]:
    """One cold and one DMPs-built Table I of the paper method (see the module docstring)."""
    from dmpbank.dmp import clear_caches
    from dmpbank.evaluation import evaluate
    from dmpbank.planning import Planner

    clear_caches()
    planner = Planner(ds)
    gc.collect()
    cold = evaluate(planner, methods=("paper",), progress=False).seconds["paper"]
    clear_caches()
    built = Planner(ds)
    build_paper_dmps(built)
    gc.collect()
    return cold, evaluate(built, methods=("paper",), progress=False).seconds["paper"]


def bench_dmpbank(ds: Any, n_fresh: int, n_batch: int) -> dict[str, Any]:
    from dmpbank.evaluation import evaluate, evaluate_subtask
    from dmpbank.evaluation_grid import P0, grid_targets
    from dmpbank.planning import Planner
    from dmpbank.tasks import SUBTASKS

    pairs = [(task, sub) for task, subs in SUBTASKS.items() for sub in subs]
    grid = grid_targets()
    n_rollouts = len(pairs) * len(grid)

    from dmpbank.dmp import clear_caches

    fresh_eval, fresh_wall = [], []
    built_eval = []
    planner = None
    ev = None
    for k in range(n_fresh):
        log(f"dmpbank: Table I, paper method, cold: fresh Planner, caches cleared ({k + 1})")
        clear_caches()
        planner = Planner(ds)
        gc.collect()
        t0 = time.perf_counter()
        ev = evaluate(planner, methods=("paper",), progress=False)
        fresh_wall.append(time.perf_counter() - t0)
        fresh_eval.append(ev.seconds["paper"])
        log(f"dmpbank: Table I, paper method, DMP objects built, nothing integrated ({k + 1})")
        clear_caches()
        built = Planner(ds)
        n_objects = build_paper_dmps(built)
        gc.collect()
        built_eval.append(evaluate(built, methods=("paper",), progress=False).seconds["paper"])
    assert planner is not None and ev is not None
    log("dmpbank: Table I, paper method, warm Planner (3 runs)")
    warm_evals, warm_walls = [], []
    for _ in range(3):
        gc.collect()
        t0 = time.perf_counter()
        ev_warm = evaluate(planner, methods=("paper",), progress=False)
        warm_walls.append(time.perf_counter() - t0)
        warm_evals.append(ev_warm.seconds["paper"])
    warm_eval = statistics.median(warm_evals)
    warm_wall = statistics.median(warm_walls)
    same_table = [r.as_json() for r in ev.results] == [r.as_json() for r in ev_warm.results]

    # Planning alone (warm), all 13 sub-tasks per repeat, and per sub-task plan (+ judge).
    log(f"dmpbank: Planner.batch alone, 13 sub-tasks x {n_batch} repeats")
    plan_only: dict[str, list[float]] = {f"{t}/{s}": [] for t, s in pairs}
    judged: dict[str, list[float]] = {f"{t}/{s}": [] for t, s in pairs}
    totals = []
    for _ in range(n_batch):
        gc.collect()
        total = 0.0
        for task, sub in pairs:
            family = planner.index(task, sub).cloud.family
            starts = P0 if family == "discrete" else grid
            t0 = time.perf_counter()
            planner.batch(task, sub, grid, starts, "paper", derivatives=False)
            dt = time.perf_counter() - t0
            plan_only[f"{task}/{sub}"].append(dt)
            total += dt
        totals.append(total)
        for task, sub in pairs:
            t0 = time.perf_counter()
            evaluate_subtask(planner, task, sub, "paper", grid)
            judged[f"{task}/{sub}"].append(time.perf_counter() - t0)

    table_s = statistics.median(fresh_eval)
    built_s = statistics.median(built_eval)
    plan_s = statistics.median(totals)
    return {
        "version": version_of("dmpbank"),
        "call": 'evaluate(Planner(ds), methods=("paper",), progress=False)',
        "n_rollouts": n_rollouts,
        "n_targets_per_subtask": len(grid),
        "table1_fresh_planner": {
            "runs": n_fresh,
            "evaluate_seconds": fresh_eval,
            "wall_seconds": fresh_wall,
            "median_evaluate_s": table_s,
            "min_evaluate_s": min(fresh_eval),
            "median_wall_s": statistics.median(fresh_wall),
            "s_per_rollout": table_s / n_rollouts,
            "note": (
                "cold start: dmpbank.dmp.clear_caches(), a fresh Planner; evaluate_seconds is "
                "Evaluation.seconds['paper'] (after the KD-trees are built; DMP objects built "
                "from the file, and everything computed, inside it); wall_seconds also includes "
                "the KD-trees"
            ),
        },
        "table1_dmps_built": {
            "runs": n_fresh,
            "evaluate_seconds": built_eval,
            "median_evaluate_s": built_s,
            "min_evaluate_s": min(built_eval),
            "s_per_rollout": built_s / n_rollouts,
            "n_dmp_objects_built_before_the_clock": n_objects,
            "note": (
                "like movement_primitives' side: every record's DMP object is built from the "
                "file before the clock (MP's DMP objects are built and fitted before its clock); "
                "every integration (each record's responses, every rollout) and all judging is "
                "inside it; caches cleared first"
            ),
        },
        "table1_warm_planner": {
            "evaluate_seconds": warm_evals,
            "evaluate_s": warm_eval,
            "wall_s": warm_wall,
            "s_per_rollout": warm_eval / n_rollouts,
            "same_table_as_fresh": same_table,
        },
        "planning_only": {
            "call": (
                'Planner.batch(task, subtask, grid, starts, "paper", derivatives=False) per '
                "sub-task, warm (as evaluate asks for it)"
            ),
            "repeats": n_batch,
            "median_total_s": plan_s,
            "s_per_rollout": plan_s / n_rollouts,
            "share_of_table1_warm": ratio(plan_s, warm_eval),
        },
        "per_subtask_warm_ms": {
            key: {
                "plan_ms": 1e3 * statistics.median(plan_only[key]),
                "plan_and_judge_ms": 1e3 * statistics.median(judged[key]),
            }
            for key in plan_only
        },
        "success_rate": {f"{r.task}/{r.subtask}": r.success_rate for r in ev.results},
        "_planner": planner,
    }


def build_paper_dmps(planner: Any) -> int:
    """Build every record's DMP objects that the paper method can use (nothing integrated)."""
    from dmpbank.tasks import SUBTASKS

    n = 0
    for task, subs in SUBTASKS.items():
        for sub in subs:
            idx = planner.index(task, sub)
            family = idx.cloud.family
            variants = ("paper",) if family == "discrete" else ("position-paper", "rpy-paper")
            for variant in variants:
                if family == "screwing" and variant == "position-paper":
                    continue
                for record in range(len(idx.cloud.keys())):
                    idx.dmp(variant, record)
                    n += 1
    return n


# --------------------------------------------------------------------------- movement_primitives


def time_dmpbank_subtask(
    planner: Any, task: str, sub: str, grid: np.ndarray, starts: Any, repeats: int
) -> dict[str, float]:
    """Warm dmpbank timings of one sub-task, for ratios taken next to the MP timing."""
    from dmpbank.evaluation import evaluate_subtask

    plan, judged = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        planner.batch(task, sub, grid, starts, "paper", derivatives=False)
        plan.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        evaluate_subtask(planner, task, sub, "paper", grid)
        judged.append(time.perf_counter() - t0)
    return {
        "plan_ms": 1e3 * statistics.median(plan),
        "plan_and_judge_ms": 1e3 * statistics.median(judged),
    }


def reproduction(idx: Any, family: str, record: int) -> tuple[np.ndarray, str]:
    """The record's own reproduced trajectory (shoulder frame) and what it is."""
    if family == "discrete":
        dmp = idx.dmp("paper", record)
        return np.asarray(dmp.rollout(dmp.goal_, start=dmp.start_)), "paper DiscreteDMP"
    if family == "hammering":
        pdmp = idx.dmp("position-paper", record)
        return np.asarray(pdmp.rollout(pdmp.t_)), "position-paper RhythmicDMP (limit cycle)"
    rdmp = idx.dmp("rpy-paper", record)
    return np.asarray(rdmp.rollout(rdmp.t_)), "rpy-paper RhythmicDMP (limit cycle), rad"


def bench_movement_primitives(planner: Any, per_subtask: int | None, seed: int) -> dict[str, Any]:
    try:
        from movement_primitives.dmp import DMP
        from movement_primitives.dmp._dmp import DMP_STEP_FUNCTIONS
    except ImportError as exc:
        log(f"movement_primitives is not available ({exc}); {BENCH_HINT}")
        return {"available": False, "error": f"{exc.__class__.__name__}: {exc}", "hint": BENCH_HINT}
    step_function = "rk4-cython"
    if step_function not in DMP_STEP_FUNCTIONS:
        return {"available": False, "error": "rk4-cython step (dmp_fast) not built"}

    from dmpbank.evaluation_grid import P0, grid_targets
    from dmpbank.tasks import SUBTASKS

    frame = planner.frame
    grid = grid_targets()
    rng = np.random.default_rng(seed)
    out: dict[str, Any] = {}
    interleaved: dict[str, list[float]] = {"cold": [], "built": []}
    total_est_s = 0.0
    n_timed = 0
    for task, subs in SUBTASKS.items():
        for sub in subs:
            key = f"{task}/{sub}"
            idx = planner.index(task, sub)
            family = idx.cloud.family
            starts = P0 if family == "discrete" else grid
            batch = planner.batch(task, sub, grid, starts, "paper")
            before = time_dmpbank_subtask(planner, task, sub, grid, starts, 7)
            if per_subtask is None or per_subtask >= len(grid):
                chosen = np.arange(len(grid))
            else:
                chosen = np.sort(rng.choice(len(grid), size=per_subtask, replace=False))
            mask = np.zeros(len(grid), dtype=bool)
            mask[chosen] = True

            loop_s = 0.0
            n_here = 0
            fit_s = 0.0
            rms_vs_dmpbank: list[float] = []
            demo_rmse: list[float] = []
            what = ""
            n_samples: list[int] = []
            for g in batch.groups:
                sel_local = np.flatnonzero(mask[g.indices])
                if len(sel_local) == 0:
                    continue
                y, what = reproduction(idx, family, g.record)
                n = len(g.t)
                if len(y) != n:
                    raise RuntimeError(f"{key} record {g.record}: {len(y)} samples, plan has {n}")
                dt = float(g.t[1] - g.t[0])
                t = np.asarray(g.t, dtype=float) - float(g.t[0])
                exec_t = float(t[-1])
                # open_loop's grid is arange(0, run_t + dt, dt); half a step short of the end
                # keeps it at the record's n samples despite rounding (run_t = T gives n + 1
                # for some T), with the DMP's own execution time T unchanged.
                run_t = exec_t - 0.5 * dt
                t0 = time.perf_counter()
                mp = DMP(
                    n_dims=y.shape[1],
                    execution_time=exec_t,
                    dt=dt,
                    n_weights_per_dim=N_BASIS,
                    int_dt=dt,
                    smooth_scaling=False,
                )
                mp.imitate(t, y)
                fit_s += time.perf_counter() - t0
                mp.configure(start_y=y[0], goal_y=y[-1])
                t_out, repro = mp.open_loop(run_t=run_t, step_function=step_function)  # warm-up
                if len(t_out) != n or not np.allclose(t_out, t, rtol=0, atol=1e-9):
                    raise RuntimeError(
                        f"{key} record {g.record}: movement_primitives' grid has {len(t_out)} "
                        f"samples, the record's {n}"
                    )
                demo_rmse.append(float(1e3 * np.sqrt(np.mean(np.sum((repro - y) ** 2, -1)))))

                targets = grid[g.indices[sel_local]]
                if family == "discrete":
                    mp_starts = np.broadcast_to(frame.to_shoulder(P0), targets.shape)
                    mp_goals = frame.to_shoulder(targets)
                elif family == "hammering":
                    pdmp = idx.dmp("position-paper", g.record)
                    mp_starts = frame.to_shoulder(targets)
                    mp_goals = mp_starts + (pdmp.anchor_ - idx.cloud.keys()[g.record])
                else:
                    mp_starts = np.broadcast_to(y[0], targets.shape)
                    mp_goals = np.broadcast_to(y[-1], targets.shape)

                results = []
                clock = time.perf_counter
                t0 = clock()
                for s, goal in zip(mp_starts, mp_goals, strict=True):
                    mp.configure(start_y=s, goal_y=goal)
                    _, yy = mp.open_loop(run_t=run_t, step_function=step_function)
                    results.append(yy)
                loop_s += clock() - t0
                n_here += len(targets)
                n_samples.append(n)
                if family == "discrete":  # same frame, same quantity: compare with dmpbank
                    ours = frame.to_shoulder(g.position[sel_local])
                    for yy, mine in zip(results, ours, strict=True):
                        rms = np.sqrt(np.mean(np.sum((yy - mine) ** 2, -1)))
                        rms_vs_dmpbank.append(float(1e3 * rms))
            after = time_dmpbank_subtask(planner, task, sub, grid, starts, 7)
            cold, built = cold_and_built(planner.dataset)  # in the same stretch of time as MP
            interleaved["cold"].append(cold)
            interleaved["built"].append(built)
            per = loop_s / n_here
            total_est_s += per * len(grid)
            n_timed += n_here
            entry: dict[str, Any] = {
                "family": family,
                "n_timed": n_here,
                "n_records": int(sum(1 for g in batch.groups if mask[g.indices].any())),
                "n_samples_min_max": [min(n_samples), max(n_samples)],
                "n_dims": 3,
                "fitted_to": what,
                "loop_s": loop_s,
                "s_per_rollout": per,
                "fit_s_total": fit_s,
                "dmpbank_adjacent_ms": {
                    "before": before,
                    "after": after,
                    "plan_ms": (before["plan_ms"] + after["plan_ms"]) / 2,
                    "plan_and_judge_ms": (before["plan_and_judge_ms"] + after["plan_and_judge_ms"])
                    / 2,
                },
                "reproduction_rmse_mm_median": (
                    float(np.median(demo_rmse)) if demo_rmse and family != "screwing" else None
                ),
            }
            if family == "screwing":
                entry["reproduction_rmse_mrad_median"] = (
                    float(np.median(demo_rmse)) if demo_rmse else None
                )
            if family == "discrete":
                entry["rms_vs_dmpbank_paper_plan_mm_median"] = (
                    float(np.median(rms_vs_dmpbank)) if rms_vs_dmpbank else None
                )
            else:
                entry["stand_in"] = (
                    "timing only: movement_primitives has no rhythmic DMP of this form, so its "
                    "discrete DMP on the same number of samples and dims stands in"
                )
            out[key] = entry
            log(f"movement_primitives: {key}: {n_here} rollouts, {1e3 * per:.2f} ms each")
    n_total = 13 * len(grid)
    return {
        "available": True,
        "version": version_of("movement-primitives"),
        "call": (
            "DMP(n_dims=3, execution_time=T_record, dt=dt_record, n_weights_per_dim=50, "
            "int_dt=dt_record, smooth_scaling=False); imitate(t, y_record); per target: "
            "configure(start_y=..., goal_y=...); open_loop(run_t=T_record - dt_record / 2, "
            "step_function='rk4-cython')"
        ),
        "n_timed": n_timed,
        "subset": (
            "all targets"
            if per_subtask is None
            else f"{per_subtask} targets per sub-task, numpy default_rng({seed}).choice"
        ),
        "output_grid": (
            "open_loop(run_t=T - dt/2) returns exactly the record's grid arange(n) * dt (checked "
            "per record); execution_time = T"
        ),
        "estimated_table1_s": total_est_s,
        "s_per_rollout": total_est_s / n_total,
        "per_subtask": out,
        "_interleaved": interleaved,
    }


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="MP on 100 targets per sub-task")
    parser.add_argument("--all", action="store_true", help="MP on all 990 targets per sub-task")
    parser.add_argument("--mp-rollouts", type=int, default=None, help="MP targets per sub-task")
    parser.add_argument("--seed", type=int, default=0, help="seed of the MP target subset")
    args = parser.parse_args(argv)
    env = environment()  # at the start: the load average before the run
    per_subtask: int | None
    if args.all:
        per_subtask = None
    else:
        per_subtask = args.mp_rollouts or (100 if args.quick else 200)
    n_batch = 3 if args.quick else 5

    from dmpbank.dataset import default_dataset_path, load_dataset

    path = default_dataset_path()
    t0 = time.perf_counter()
    ds = load_dataset(path)
    load_s = time.perf_counter() - t0

    dmpbank_res = bench_dmpbank(ds, n_fresh=3 if args.quick else 7, n_batch=n_batch)
    planner = dmpbank_res.pop("_planner")
    mp_res = bench_movement_primitives(planner, per_subtask, args.seed)

    # The same warm Table I after the MP phase: how much the machine drifted meanwhile.
    from dmpbank.evaluation import evaluate

    log("dmpbank: Table I, paper method, warm Planner, after movement_primitives")
    after = []
    for _ in range(3):
        gc.collect()
        after.append(evaluate(planner, methods=("paper",), progress=False).seconds["paper"])
    before_s = dmpbank_res["table1_warm_planner"]["evaluate_s"]
    dmpbank_res["table1_warm_planner_after_mp"] = {
        "evaluate_seconds": after,
        "median_evaluate_s": statistics.median(after),
        "ratio_to_before": ratio(statistics.median(after), before_s),
    }

    mp_per = mp_res["s_per_rollout"] if mp_res.get("available") else None
    # Cold and DMPs-built: every run, the block before the MP phase and one run after each of
    # its sub-task loops (so that both sides are timed over the same stretch of time).
    interleaved = mp_res.pop("_interleaved", {"cold": [], "built": []})
    all_cold = dmpbank_res["table1_fresh_planner"]["evaluate_seconds"] + interleaved["cold"]
    all_built = dmpbank_res["table1_dmps_built"]["evaluate_seconds"] + interleaved["built"]
    dmpbank_res["table1_all_runs"] = {
        "cold_seconds": all_cold,
        "built_seconds": all_built,
        "median_cold_s": statistics.median(all_cold),
        "median_built_s": statistics.median(all_built),
        "min_cold_s": min(all_cold),
        "min_built_s": min(all_built),
        "note": (
            "the runs before the movement_primitives phase and one cold and one DMPs-built run "
            "after each of its 13 sub-task loops; the target is judged on these medians"
        ),
    }
    ours = statistics.median(all_cold) / dmpbank_res["n_rollouts"]
    # Warm: the mean of the medians before and after the MP phase (it brackets MP's timing).
    n_rollouts = dmpbank_res["n_rollouts"]
    ours_warm = (
        (before_s + dmpbank_res["table1_warm_planner_after_mp"]["median_evaluate_s"]) / 2
    ) / n_rollouts
    ours_plan = dmpbank_res["planning_only"]["s_per_rollout"]
    per_subtask_ratio = {}
    if mp_res.get("available"):
        for key, entry in mp_res["per_subtask"].items():
            mine = entry["dmpbank_adjacent_ms"]  # timed just before and after this MP loop
            n = dmpbank_res["n_targets_per_subtask"]
            per_subtask_ratio[key] = {
                "vs_plan_and_judge": ratio(
                    entry["s_per_rollout"], mine["plan_and_judge_ms"] / 1e3 / n
                ),
                "vs_plan_only": ratio(entry["s_per_rollout"], mine["plan_ms"] / 1e3 / n),
            }
    speedup = ratio(mp_per, ours)
    ours_built = statistics.median(all_built) / dmpbank_res["n_rollouts"]
    speedup_built = ratio(mp_per, ours_built)
    discrete = [k for k, v in mp_res.get("per_subtask", {}).items() if v["family"] == "discrete"]
    report = {
        "benchmark": (
            "Table I, paper method (12,870 rollouts planned and judged) vs movement_primitives "
            "rk4-cython rollouts of the same trajectories"
        ),
        "config": {
            "dataset": str(path),
            "content_sha256": ds.content_sha256,
            "load_dataset_s": load_s,
            "n_basis": N_BASIS,
            "mp_targets_per_subtask": per_subtask or 990,
            "seed": args.seed,
            "quick": bool(args.quick),
            "timing": (
                "time.perf_counter; dmpbank: median of 7 cold and 7 DMPs-built Table I runs "
                "(3 with --quick), 3 warm ones; "
                "planning alone and per sub-task: median of repeats, warm; movement_primitives: "
                "one Python loop per record over its timed targets (configure + open_loop), "
                "after one warm-up rollout per record, fit not timed"
            ),
            **env,
            "load_average_at_end": list(os.getloadavg()),
        },
        "dmpbank": dmpbank_res,
        "movement_primitives": mp_res,
        "ratios": {
            "per_rollout_speedup": speedup,
            "per_rollout_speedup_dmps_built": speedup_built,
            "per_rollout_speedup_warm_planner": ratio(mp_per, ours_warm),
            "warm_planner_s_per_rollout_used": ours_warm,
            "per_rollout_speedup_planning_only": ratio(mp_per, ours_plan),
            "per_rollout_speedup_discrete_only_vs_plan_and_judge": ratio(
                sum(mp_res["per_subtask"][k]["s_per_rollout"] for k in discrete),
                sum(
                    mp_res["per_subtask"][k]["dmpbank_adjacent_ms"]["plan_and_judge_ms"]
                    for k in discrete
                )
                / 1e3
                / dmpbank_res["n_targets_per_subtask"],
            )
            if discrete
            else None,
            "per_subtask": per_subtask_ratio,
            "definition": (
                "MP seconds per rollout / dmpbank seconds per rollout; dmpbank's includes judging "
                "unless 'planning_only'. per_rollout_speedup: dmpbank cold (caches cleared, DMP "
                "objects built from the file inside the clock); _dmps_built: DMP objects built "
                "before the clock as MP's are, every integration inside; per_subtask and "
                "discrete_only use the warm dmpbank timings of each sub-task taken just before "
                "and after its MP loop (mean of the two medians of 7), so that load changes on "
                "the machine hit both sides alike"
            ),
        },
        "target": {
            "per_rollout_speedup_min": TARGET_SPEEDUP,
            "judged_on": (
                "dmps_built: the like-for-like timing (object construction outside both clocks, "
                "every integration and dmpbank's judging inside), median of all runs "
                "(dmpbank.table1_all_runs); cold reported beside it"
            ),
            "per_rollout_speedup_dmps_built": speedup_built,
            "met": bool(speedup_built is not None and speedup_built >= TARGET_SPEEDUP),
            "per_rollout_speedup_cold": speedup,
            "met_cold": bool(speedup is not None and speedup >= TARGET_SPEEDUP),
        },
    }
    emit(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
