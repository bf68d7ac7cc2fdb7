"""``dmpbank demo``: the DMP core at work on a synthetic human reach (the main job for now).

A minimum-jerk reach with a lift is learned with the default (robust, ridge) and the paper's
(classic, LWR) settings and rolled out from p0 to the paper's 990 workspace targets; the end
errors, timings and a figure are reported.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.dmp import DiscreteDMP
from dmpbank.evaluation_grid import P0, grid_targets, inside_workspace


def demo_reach(
    rate_hz: float = 60.0, n_steps: int = 300
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A 0.4 m minimum-jerk reach from p0 with a 4 cm lift, (t (n_steps,), y (n_steps, 3))."""
    t = np.arange(n_steps) / rate_hz
    s = t / t[-1]
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    goal = P0 + np.array([-0.15, -0.3, 0.2])
    y = P0 + mj[:, None] * (goal - P0)
    y[:, 2] += 0.04 * np.sin(np.pi * s) ** 2
    return t, y


def run(out_dir: Path) -> dict[str, Any]:
    """Fit, roll out to the 990 grid targets, write the figure; return the summary."""
    t, y = demo_reach()
    targets = grid_targets()
    summary: dict[str, Any] = {"n_targets": len(targets), "methods": {}}
    rollouts = {}
    for name, preset in (("robust+ridge (default)", None), ("paper preset", "paper")):
        t0 = time.perf_counter()
        dmp = DiscreteDMP(50, preset=preset).fit(t, y)  # type: ignore[arg-type]
        fit_s = time.perf_counter() - t0
        dmp.rollout(targets, start=P0)  # warm the per-grid response
        t0 = time.perf_counter()
        traj = dmp.rollout(targets, start=P0)
        roll_s = time.perf_counter() - t0
        end = np.linalg.norm(traj[:, -1] - targets, axis=1)
        rollouts[name] = traj
        summary["methods"][name] = {
            "fit_rmse_mm": dmp.fit_error_ * 1e3,
            "fit_seconds": fit_s,
            "rollout_990_seconds": roll_s,
            "end_error_max_mm": float(end.max() * 1e3),
            "end_error_median_mm": float(np.median(end) * 1e3),
            "inside_workspace_percent": float(inside_workspace(traj).mean() * 100),
        }
    out_dir.mkdir(parents=True, exist_ok=True)
    summary["figure"] = str(_figure(t, y, targets, rollouts, out_dir / "dmp_demo.png"))
    return summary


def _figure(
    t: NDArray[np.float64],
    y: NDArray[np.float64],
    targets: NDArray[np.float64],
    rollouts: dict[str, NDArray[np.float64]],
    path: Path,
) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(11, 4.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    pick = np.random.default_rng(0).choice(len(targets), 25, replace=False)
    traj = rollouts["robust+ridge (default)"]
    for j in pick:
        ax3.plot(*traj[j].T, lw=0.8, color="tab:blue", alpha=0.7)
    ax3.plot(*y.T, lw=2.5, color="k", label="demonstration")
    ax3.scatter(*targets[pick].T, s=6, color="tab:red", label="goals")
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("robust DMP: 25 of the 990 grid goals from p0")
    ax3.legend(loc="upper left", fontsize=8)
    ax = fig.add_subplot(1, 2, 2)
    ends = {n: np.linalg.norm(tr[:, -1] - targets, axis=1) * 1e3 for n, tr in rollouts.items()}
    positive = np.concatenate([e[e > 0] for e in ends.values()])
    bins = np.geomspace(positive.min(), positive.max(), 50)
    for name, end in ends.items():
        ax.hist(np.maximum(end, bins[0]), bins=bins.tolist(), alpha=0.6, label=name)
    ax.set_xscale("log")
    ax.set_xlabel("end error |y(T) - g| at the last sample [mm]")
    ax.set_ylabel("goals")
    ax.set_title("end error over the 990 grid goals")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _handler(args: argparse.Namespace) -> int:
    summary = run(Path(args.out))
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(
        f"DMP demonstration: a 0.4 m reach with a lift, rolled out from p0 to "
        f"{summary['n_targets']} workspace targets"
    )
    for name, m in summary["methods"].items():
        print(
            f"  {name:24s} fit RMSE {m['fit_rmse_mm']:.4f} mm | end error max "
            f"{m['end_error_max_mm']:.4f} mm, median {m['end_error_median_mm']:.4f} mm | "
            f"990 rollouts in {m['rollout_990_seconds'] * 1e3:.2f} ms | inside workspace "
            f"{m['inside_workspace_percent']:.1f}%"
        )
    print(f"figure: {summary['figure']}", file=sys.stdout)
    return 0


def register(sub: Any) -> None:
    """Add the ``demo`` sub-command."""
    p = sub.add_parser("demo", help="demonstrate the DMP core and write a figure")
    p.add_argument("--out", default="report", help="output folder (default: report)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(handler=_handler)
