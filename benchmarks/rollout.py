"""Rollout benchmark: dmpbank against movement_primitives and pydmps (issue 2, "Benchmark").

One demonstration (300 samples at 60 Hz, 3 dims: a minimum-jerk reach of ~0.41 m from the paper's
p0 with a 5 cm lift in z), 50 kernels, rolled out from p0 to each of the paper's 990 grid goals
(the 0.05 m lattice of the workspace box, see ../shared/INTERFACES.md, Evaluation conventions).

For every library it measures the fit time, the time per rollout (dmpbank: one batched call for
all goals, median of several repeats, divided by the number of goals; the others: a Python loop
over the goals, configure + rollout, mean per goal), the end error ``||y(T) - g||`` (Euclidean, in
mm) at the last sample of the demo's time grid (t = T = 299/60 s) over the goals, and the RMSE of
reproducing the demonstration itself. Stdout is exactly one JSON document; progress goes to stderr.

    python benchmarks/rollout.py            # all 990 goals for every library
    python benchmarks/rollout.py --quick    # competitors on a seeded subset of 100 goals

The competitors come with the ``bench`` extra: ``pip install -e ".[bench]"``. A missing library is
reported in the JSON (``"available": false``) instead of failing the run.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from importlib import metadata
from typing import Any

import numpy as np

RATE_HZ = 60.0
N_SAMPLES = 300
N_DIMS = 3
N_BASIS = 50
P0 = np.array([-0.5, 0.2, 0.15])
DEMO_GOAL = np.array([-0.65, -0.15, 0.30])  # 0.409 m from P0
LIFT_M = 0.05
WORKSPACE = {"x": (-0.7, -0.45), "y": (-0.35, 0.35), "z": (0.0, 0.5)}
LATTICE_M = 0.05
TARGET_SPEEDUP = 400.0
END_ERROR_BOUND_MM = 0.04  # the issue's bound for dmpbank ("movement_primitives' accuracy")
BENCH_HINT = 'install the benchmark extra: pip install -e ".[bench]"'


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def version_of(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


# --------------------------------------------------------------------------- inputs


def make_demo() -> tuple[np.ndarray, np.ndarray]:
    """The demonstration: t (300,) = arange(300) / 60 s, y (300, 3) in metres.

    A minimum-jerk reach from P0 to DEMO_GOAL plus a lift of LIFT_M in z (sin^2 bump, zero
    velocity at both ends), so the demo starts and ends at rest.
    """
    t = np.arange(N_SAMPLES) / RATE_HZ
    s = t / t[-1]
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    y = P0 + np.outer(mj, DEMO_GOAL - P0)
    y[:, 2] += LIFT_M * np.sin(np.pi * s) ** 2
    return t, y


def paper_grid() -> np.ndarray:
    """The paper's 990 goals: the 0.05 m lattice of the workspace box, (990, 3), x slowest."""
    axes = []
    for lo, hi in WORKSPACE.values():
        n = round((hi - lo) / LATTICE_M) + 1
        axes.append(np.round(np.linspace(lo, hi, n), 12))
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def end_errors_mm(ends: np.ndarray, goals: np.ndarray) -> np.ndarray:
    return 1e3 * np.linalg.norm(ends - goals, axis=-1)


def error_stats(err_mm: np.ndarray) -> dict[str, Any]:
    return {
        "max": float(err_mm.max()),
        "median": float(np.median(err_mm)),
        "mean": float(err_mm.mean()),
        "p95": float(np.percentile(err_mm, 95)),
        "n_over_bound": int(np.sum(err_mm > END_ERROR_BOUND_MM)),
    }


def rmse_mm(y: np.ndarray, y_ref: np.ndarray) -> float:
    return float(1e3 * np.sqrt(np.mean(np.sum((y - y_ref) ** 2, axis=-1))))


def unavailable(name: str, exc: BaseException) -> dict[str, Any]:
    log(f"{name} is not available ({exc.__class__.__name__}: {exc}); {BENCH_HINT}")
    return {"available": False, "error": f"{exc.__class__.__name__}: {exc}", "hint": BENCH_HINT}


# --------------------------------------------------------------------------- dmpbank


def bench_dmpbank(
    t: np.ndarray, y: np.ndarray, goals: np.ndarray, repeats: int, fit_repeats: int
) -> dict[str, Any]:
    try:
        from dmpbank.dmp import DiscreteDMP
    except ImportError as exc:  # the core is not there (yet)
        log(f"dmpbank.dmp.DiscreteDMP is not importable ({exc}); is dmpbank installed?")
        return {"available": False, "error": f"{exc.__class__.__name__}: {exc}"}

    log("dmpbank: fit")
    fit_times = []
    dmp = None
    for _ in range(fit_repeats):
        t0 = time.perf_counter()
        dmp = DiscreteDMP(n_basis=N_BASIS).fit(t, y)
        fit_times.append(time.perf_counter() - t0)
    assert dmp is not None

    start = y[0]
    out = np.asarray(dmp.rollout(goals, start=start))  # warm-up, and the result we judge
    expected = (len(goals), len(t), y.shape[1])
    if out.shape != expected:
        raise RuntimeError(f"dmpbank rollout returned shape {out.shape}, expected {expected}")

    log(f"dmpbank: {repeats} batched rollouts of {len(goals)} goals")
    batch_times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        dmp.rollout(goals, start=start)
        batch_times.append(time.perf_counter() - t0)
    batch_s = statistics.median(batch_times)

    single_times = []
    for g in goals[: min(50, len(goals))]:
        t0 = time.perf_counter()
        dmp.rollout(g, start=start)
        single_times.append(time.perf_counter() - t0)

    err = end_errors_mm(out[:, -1, :], goals)
    demo = np.asarray(dmp.rollout(y[-1], start=start))
    return {
        "available": True,
        "version": version_of("dmpbank"),
        "settings": {
            "call": "DiscreteDMP(n_basis=50).fit(t, y); rollout(goals, start=p0)",
            "formulation": getattr(dmp, "formulation", "robust (default)"),
            "learner": getattr(dmp, "learner", "ridge (default)"),
        },
        "fit_s": statistics.median(fit_times),
        "batch_rollout_s": batch_s,
        "batch_rollout_s_min": min(batch_times),
        "batch_repeats": repeats,
        "rollout_s_per_goal": batch_s / len(goals),
        "single_goal_call_s": statistics.median(single_times),
        "n_goals": len(goals),
        "output_shape": list(out.shape),
        "finite": bool(np.isfinite(out).all()),
        "end_time_s": float(t[-1]),
        "end_error_mm": error_stats(err),
        "_err_mm": err,
        "demo_rmse_mm": rmse_mm(demo, y),
        "demo_end_error_mm": float(end_errors_mm(demo[-1], y[-1])),
    }


# --------------------------------------------------------------------------- movement_primitives


def bench_movement_primitives(
    t: np.ndarray, y: np.ndarray, goals: np.ndarray, fit_repeats: int
) -> dict[str, Any]:
    try:
        from movement_primitives.dmp import DMP
        from movement_primitives.dmp._dmp import DMP_STEP_FUNCTIONS
    except ImportError as exc:
        return unavailable("movement_primitives", exc)
    step_function = "rk4-cython"
    if step_function not in DMP_STEP_FUNCTIONS:
        return unavailable(
            "movement_primitives' rk4-cython step", ImportError("dmp_fast extension not built")
        )

    dt = 1.0 / RATE_HZ
    T = float(t[-1] - t[0])

    def make() -> Any:
        # int_dt only matters for the Euler steps; rk4 takes exactly one RK4 step per dt.
        d = DMP(
            n_dims=y.shape[1],
            execution_time=T,
            dt=dt,
            n_weights_per_dim=N_BASIS,
            int_dt=dt,
            smooth_scaling=False,
        )
        d.imitate(t, y)
        return d

    log("movement_primitives: fit")
    fit_times = []
    dmp = None
    for _ in range(fit_repeats):
        t0 = time.perf_counter()
        dmp = make()
        fit_times.append(time.perf_counter() - t0)
    assert dmp is not None

    start = y[0]
    dmp.configure(start_y=start, goal_y=y[-1])
    t_out, demo = dmp.open_loop(run_t=T, step_function=step_function)  # also the warm-up
    # open_loop's grid is arange(0, run_t + dt, dt): check it is the demo's grid.
    if len(t_out) != len(t) or not np.allclose(t_out, t - t[0], rtol=0, atol=1e-9):
        raise RuntimeError(
            f"movement_primitives' output grid ({len(t_out)} samples, last at {t_out[-1]!r} s) "
            f"is not the demo's grid ({len(t)} samples, last at {T!r} s)"
        )
    k_end = len(t_out) - 1

    log(f"movement_primitives: {len(goals)} rollouts ({step_function}), one at a time")
    ends = np.empty_like(goals)
    t0 = time.perf_counter()
    for i, g in enumerate(goals):
        dmp.configure(goal_y=g)
        _, yy = dmp.open_loop(run_t=T, step_function=step_function)
        ends[i] = yy[k_end]
    loop_s = time.perf_counter() - t0

    err = end_errors_mm(ends, goals)
    return {
        "available": True,
        "version": version_of("movement-primitives"),
        "settings": {
            "call": (
                "DMP(n_dims=3, execution_time=T, dt=1/60, n_weights_per_dim=50, int_dt=1/60, "
                "smooth_scaling=False); imitate(t, y); configure(start_y=p0, goal_y=g); "
                "open_loop(run_t=T, step_function='rk4-cython')"
            ),
            "alpha_y": float(dmp.alpha_y[0]),
            "beta_y": float(dmp.beta_y[0]),
            "alpha_z": float(dmp.forcing_term.alpha_z),
            "regularization_coefficient": 0.0,
        },
        "fit_s": statistics.median(fit_times),
        "loop_s": loop_s,
        "rollout_s_per_goal": loop_s / len(goals),
        "n_goals": len(goals),
        "end_time_s": float(t_out[k_end]),
        "end_sample_index": k_end,
        "end_error_mm": error_stats(err),
        "_err_mm": err,
        "demo_rmse_mm": rmse_mm(demo, y),
        "demo_end_error_mm": float(end_errors_mm(demo[k_end], y[-1])),
        "notes": [
            "open_loop returns arange(0, run_t + dt, dt): 300 samples, the last at t = T, so the "
            "end error is read at the last output sample, as for the others.",
            "int_dt is ignored by 'rk4' and 'rk4-cython' (one RK4 step per output step dt); it "
            "only sets the sub-step of the Euler step functions.",
            "dmp_step_rk4 evaluates the forcing term at [t, t + dt/2, t + dt] for the step from "
            "t - dt to t, i.e. one output step ahead of time. Its rollout matches the continuous "
            "DMP driven by f(t + dt) to ~1e-6 mm, which is why the demo RMSE is ~1.7 mm (the "
            "continuous DMP with f(t) reproduces the demo to ~0.02 mm).",
            "The forcing term is not scaled by (g - y0): a new goal only moves the spring-damper "
            "attractor; the forcing term is down to phase z(T) = 0.01 at t = T, and the end "
            "error is the attractor's residual plus the demo's own end error.",
        ],
    }


# --------------------------------------------------------------------------- pydmps


def bench_pydmps(
    t: np.ndarray, y: np.ndarray, goals: np.ndarray, fit_repeats: int
) -> dict[str, Any]:
    try:
        from pydmps import DMPs_discrete
    except ImportError as exc:
        return unavailable("pydmps", exc)

    n_steps = len(t)
    # pydmps runs on its own canonical time 0..1 (cs.run_time = 1, tau = 1) with step dt. With
    # dt = 1 / (n_steps - 1) one canonical unit is the demo's duration T and one step is 1/60 s:
    # imitate_path resamples the demo at k * dt, k = 0..n_steps - 2, which are exactly the demo's
    # samples (the last one enters only as the goal), and rollout(timesteps=n_steps - 1) returns
    # the states after each step, at k * dt for k = 1..n_steps - 1: with y0 in front that is the
    # demo's grid, the last sample at canonical time 1 = T. (rollout(timesteps=300) would end one
    # step late, at 300/299 T.)
    dt_c = 1.0 / (n_steps - 1)

    def make() -> Any:
        d = DMPs_discrete(
            n_dmps=y.shape[1], n_bfs=N_BASIS, dt=dt_c, y0=y[0].copy(), goal=y[-1].copy()
        )
        d.imitate_path(y_des=y.T.copy())
        return d

    log("pydmps: fit")
    fit_times = []
    dmp = None
    for _ in range(fit_repeats):
        t0 = time.perf_counter()
        dmp = make()
        fit_times.append(time.perf_counter() - t0)
    assert dmp is not None
    if dmp.timesteps != n_steps - 1:
        raise RuntimeError(f"pydmps uses {dmp.timesteps} steps, expected {n_steps - 1}")

    start = y[0]

    def run(goal: np.ndarray) -> np.ndarray:
        dmp.y0 = start.copy()
        dmp.goal = np.array(goal, dtype=float)
        y_track, _, _ = dmp.rollout(timesteps=n_steps - 1)
        return np.vstack([start, y_track])

    demo = run(y[-1])  # also the warm-up
    if demo.shape != y.shape:
        raise RuntimeError(f"pydmps rollout gave {demo.shape}, expected {y.shape}")

    log(f"pydmps: {len(goals)} rollouts, one at a time")
    ends = np.empty_like(goals)
    t0 = time.perf_counter()
    for i, g in enumerate(goals):
        dmp.y0 = start.copy()
        dmp.goal = np.array(g, dtype=float)
        y_track, _, _ = dmp.rollout(timesteps=n_steps - 1)
        ends[i] = y_track[-1]
    loop_s = time.perf_counter() - t0

    err = end_errors_mm(ends, goals)
    return {
        "available": True,
        "version": version_of("pydmps"),
        "settings": {
            "call": (
                "DMPs_discrete(n_dmps=3, n_bfs=50, dt=1/299, y0=p0, goal=demo end); "
                "imitate_path(y_des=y.T); set y0, goal; rollout(timesteps=299), y0 prepended"
            ),
            "canonical_dt": dt_c,
            "ay": float(dmp.ay[0]),
            "by": float(dmp.by[0]),
            "ax": float(dmp.cs.ax),
        },
        "fit_s": statistics.median(fit_times),
        "loop_s": loop_s,
        "rollout_s_per_goal": loop_s / len(goals),
        "n_goals": len(goals),
        "end_time_s": float(t[-1]),
        "end_error_mm": error_stats(err),
        "_err_mm": err,
        "demo_rmse_mm": rmse_mm(demo, y),
        "demo_end_error_mm": float(end_errors_mm(demo[-1], y[-1])),
        "notes": [
            "Canonical time 0..1 is mapped onto the demo's 0..T with dt = 1/299; rollout's first "
            "returned sample is after one step, so y0 is prepended to get the demo's 300 samples.",
            "The canonical system has ax = 1, so the phase is still x(T) = (1 - 1/299)^299 = 0.37 "
            "at t = T: the forcing term is far from off, and the goal is reached only as well as "
            "the forcing term is fitted there (LWR on backward-difference targets, semi-implicit "
            "Euler): ~1 mm, for the demo's own goal too.",
            "Classic x * (g - y0) scaling: each dimension of the demo is stretched by "
            "(g - y0) / (g_demo - y0_demo), so the end error scales with the reach, is exactly 0 "
            "where g = y0, and the lift in z is mirrored into a dip for goals below p0.",
        ],
    }


# --------------------------------------------------------------------------- main


def ratio(num: float | None, den: float | None) -> float | None:
    if num is None or den is None or den == 0:
        return None
    return float(num / den)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="competitors on 100 seeded goals, fewer repeats"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the --quick goal subset")
    parser.add_argument(
        "--repeats", type=int, default=None, help="dmpbank batch repeats (median; default 21)"
    )
    args = parser.parse_args(argv)

    repeats = args.repeats or (5 if args.quick else 21)
    fit_repeats = 3 if args.quick else 7
    rng = np.random.default_rng(args.seed)

    t, y = make_demo()
    goals = paper_grid()
    if args.quick:
        subset = np.sort(rng.choice(len(goals), size=100, replace=False))
    else:
        subset = np.arange(len(goals))
    competitor_goals = goals[subset]

    results: dict[str, dict[str, Any]] = {
        "dmpbank": bench_dmpbank(t, y, goals, repeats, fit_repeats),
        "movement_primitives": bench_movement_primitives(t, y, competitor_goals, fit_repeats),
        "pydmps": bench_pydmps(t, y, competitor_goals, fit_repeats),
    }

    # End errors of dmpbank on the competitors' goals, for a like-for-like comparison.
    dmpbank_res = results["dmpbank"]
    if dmpbank_res.get("available") and len(subset) != len(goals):
        dmpbank_res["end_error_mm_on_competitor_goals"] = error_stats(
            dmpbank_res["_err_mm"][subset]
        )
    for res in results.values():
        res.pop("_err_mm", None)

    def get(name: str, key: str) -> float | None:
        res = results[name]
        return res[key] if res.get("available") else None

    def emax(name: str) -> float | None:
        res = results[name]
        return res["end_error_mm"]["max"] if res.get("available") else None

    per_goal = {name: get(name, "rollout_s_per_goal") for name in results}
    speedup_mp = ratio(per_goal["movement_primitives"], per_goal["dmpbank"])
    speedup_pd = ratio(per_goal["pydmps"], per_goal["dmpbank"])
    err_max = {name: emax(name) for name in results}
    met = bool(
        speedup_mp is not None
        and err_max["dmpbank"] is not None
        and err_max["movement_primitives"] is not None
        and speedup_mp >= TARGET_SPEEDUP
        and err_max["dmpbank"] <= err_max["movement_primitives"]
    )

    report = {
        "config": {
            "n_samples": N_SAMPLES,
            "rate_hz": RATE_HZ,
            "duration_s": float(t[-1] - t[0]),
            "n_dims": N_DIMS,
            "n_basis": N_BASIS,
            "demo": {
                "shape": "minimum-jerk reach plus a sin^2 lift in z, at rest at both ends",
                "start_m": P0.tolist(),
                "end_m": DEMO_GOAL.tolist(),
                "reach_m": float(np.linalg.norm(DEMO_GOAL - P0)),
                "lift_m": LIFT_M,
            },
            "goals": {
                "workspace_m": {k: list(v) for k, v in WORKSPACE.items()},
                "lattice_m": LATTICE_M,
                "n_goals": len(goals),
                "start_m": P0.tolist(),
                "n_goals_competitors": len(competitor_goals),
                "competitor_subset": (
                    f"{len(competitor_goals)} goals drawn with numpy default_rng({args.seed})"
                    if args.quick
                    else "all goals"
                ),
            },
            "end_error": (
                "Euclidean ||y[-1] - g|| in mm at the last output sample, t = T = 299/60 s, the "
                "last sample of the demo's grid, for every library"
            ),
            "demo_rmse": (
                "sqrt(mean over the 300 samples of ||y_k - y_demo,k||^2), rollout from the demo's "
                "start to the demo's end, in mm"
            ),
            "timing": (
                "time.perf_counter; fit = median of constructor + fit over fit_repeats; dmpbank "
                "rollout = median of `repeats` batched calls over all goals / n_goals; "
                "competitors = one Python loop (configure + rollout) over their goals / n_goals, "
                "after a warm-up rollout"
            ),
            "repeats": repeats,
            "fit_repeats": fit_repeats,
            "seed": args.seed,
            "quick": bool(args.quick),
            "end_error_bound_mm": END_ERROR_BOUND_MM,
            "python": platform.python_version(),
            "numpy": np.__version__,
            "machine": platform.machine(),
        },
        **results,
        "ratios": {
            "per_rollout_speedup_vs_movement_primitives": speedup_mp,
            "per_rollout_speedup_vs_pydmps": speedup_pd,
            "fit_speedup_vs_movement_primitives": ratio(
                get("movement_primitives", "fit_s"), get("dmpbank", "fit_s")
            ),
            "fit_speedup_vs_pydmps": ratio(get("pydmps", "fit_s"), get("dmpbank", "fit_s")),
            "end_error_max_mm": {
                **err_max,
                "dmpbank_over_movement_primitives": ratio(
                    err_max["dmpbank"], err_max["movement_primitives"]
                ),
                "dmpbank_over_pydmps": ratio(err_max["dmpbank"], err_max["pydmps"]),
            },
        },
        "target": {
            "speedup_vs_movement_primitives_min": TARGET_SPEEDUP,
            "end_error_max_mm_at_most": err_max["movement_primitives"],
            "met": met,
        },
    }
    json.dump(report, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
