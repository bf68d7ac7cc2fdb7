"""``dmpbank residuals DEMOS_DIR``: Winter's residual analysis of the wrist trajectories, per task.

For every trial of the manifest: read, fill short gaps, compute the raw (unfiltered) wrist position
in the shoulder frame, and run :func:`dmpbank.mocap.residual_analysis` on its three coordinates.
Prints, per task, the residual RMS at 3 Hz (mean +- sd over trials, metres) and the cutoff the
analysis would choose, lists the rejected trials with their reasons, and writes
``residuals.png`` to ``--out`` (default: DEMOS_DIR).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dmpbank.errors import InputError

__all__ = ["TaskResiduals", "register", "run_residuals"]

#: The paper's cutoff, at which the residual RMS is reported.
PAPER_CUTOFF_HZ = 3.0


@dataclass(frozen=True)
class TaskResiduals:
    """Residual analysis of one task over its trials.

    Attributes
    ----------
    task : str
    cutoffs_hz : numpy.ndarray, shape (n_cutoffs,)
    residual_rms : numpy.ndarray, shape (n_trials, n_cutoffs)
        Metres.
    at_3hz : numpy.ndarray, shape (n_trials,)
        Residual RMS at 3 Hz, metres.
    chosen_cutoff_hz : numpy.ndarray, shape (n_trials,)
        Winter's choice per trial (NaN where the curve never meets the noise line).
    intercept : numpy.ndarray, shape (n_trials,)
        Noise RMS estimate per trial, metres.
    """

    task: str
    cutoffs_hz: np.ndarray
    residual_rms: np.ndarray
    at_3hz: np.ndarray
    chosen_cutoff_hz: np.ndarray
    intercept: np.ndarray


def _mean_sd(values: np.ndarray) -> tuple[float, float, int]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return float("nan"), float("nan"), 0
    sd = float(np.std(finite, ddof=1)) if finite.size > 1 else 0.0
    return float(np.mean(finite)), sd, int(finite.size)


def run_residuals(
    demos_dir: str | Path,
    marker_map: Mapping[str, str] | None = None,
    *,
    cutoffs_hz: np.ndarray | None = None,
    progress: bool = False,
) -> tuple[list[TaskResiduals], list[tuple[Path, str]]]:
    """Residual analysis of every trial of a demos folder, grouped by task.

    Parameters
    ----------
    demos_dir : str or Path
        Folder with ``manifest.csv`` and C3D files.
    marker_map : mapping, optional
        role -> label.
    cutoffs_hz : numpy.ndarray, shape (n_cutoffs,), optional
        Default: 0.5 to 15 Hz in 0.5 Hz steps.
    progress : bool
        Show a tqdm bar on stderr.

    Returns
    -------
    per_task : list of TaskResiduals
        In the order of :data:`dmpbank.tasks.TASKS`, tasks without usable trials left out.
    rejected : list of (Path, str)
        Trials that could not be analysed, with the reason.
    """
    from tqdm import tqdm

    from dmpbank.mocap import prepare_recording, read_c3d, read_manifest, residual_analysis
    from dmpbank.mocap import wrist_pose as pose_of
    from dmpbank.tasks import TASKS

    rows = read_manifest(demos_dir)
    if not rows:
        raise InputError(f"{Path(demos_dir) / 'manifest.csv'}: lists no trials")
    cutoffs = np.arange(0.5, 15.0 + 1e-9, 0.5) if cutoffs_hz is None else np.asarray(cutoffs_hz)
    results: dict[str, list[tuple[np.ndarray, float, float, float]]] = {}
    rejected: list[tuple[Path, str]] = []
    for row in tqdm(rows, desc="residuals", unit="trial", disable=not progress):
        try:
            recording = read_c3d(row.path)
            filled, _ = prepare_recording(recording, row.task, marker_map)
            pose = pose_of(filled, row.task, marker_map)
            usable = cutoffs[cutoffs < recording.rate_hz / 2]
            analysis = residual_analysis(pose.position_m, recording.rate_hz, usable)
        except InputError as exc:
            rejected.append((row.path, str(exc)))
            continue
        curve = np.interp(cutoffs, analysis.cutoffs_hz, analysis.residual_rms)
        results.setdefault(row.task, []).append(
            (
                curve,
                analysis.residual_at(PAPER_CUTOFF_HZ),
                analysis.chosen_cutoff_hz,
                analysis.intercept,
            )
        )
    per_task = []
    for task in TASKS:
        if task not in results:
            continue
        trials = results[task]
        per_task.append(
            TaskResiduals(
                task=task,
                cutoffs_hz=cutoffs,
                residual_rms=np.array([r[0] for r in trials]),
                at_3hz=np.array([r[1] for r in trials]),
                chosen_cutoff_hz=np.array([r[2] for r in trials]),
                intercept=np.array([r[3] for r in trials]),
            )
        )
    return per_task, rejected


def format_table(per_task: list[TaskResiduals]) -> str:
    """The per-task table printed by the command."""
    lines = [
        f"{'task':<16} {'trials':>6}  {'residual RMS at 3 Hz (m)':<26} "
        f"{'chosen cutoff (Hz)':<18} {'noise RMS (m)':<13}"
    ]
    for res in per_task:
        m, s, n = _mean_sd(res.at_3hz)
        cm, cs, _ = _mean_sd(res.chosen_cutoff_hz)
        nm, _, _ = _mean_sd(res.intercept)
        lines.append(
            f"{res.task:<16} {n:>6}  {f'({m:.2e} +- {s:.1e})':<26} "
            f"{f'{cm:.2f} +- {cs:.2f}':<18} {nm:<13.2e}"
        )
    return "\n".join(lines)


def plot_residuals(per_task: list[TaskResiduals], path: Path) -> Path:
    """Mean residual curve per task (+- sd band), the 3 Hz line; PNG at ``path``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.5), dpi=120)
    ax = fig.add_subplot()
    for res in per_task:
        mean = np.mean(res.residual_rms, axis=0)
        sd = np.std(res.residual_rms, axis=0)
        (line,) = ax.plot(res.cutoffs_hz, mean * 1e3, label=res.task)
        ax.fill_between(
            res.cutoffs_hz, (mean - sd) * 1e3, (mean + sd) * 1e3, color=line.get_color(), alpha=0.2
        )
        ax.axhline(np.mean(res.intercept) * 1e3, color=line.get_color(), ls=":", lw=1)
    ax.axvline(PAPER_CUTOFF_HZ, color="k", ls="--", lw=1, label="3 Hz")
    ax.set_xlabel("cutoff frequency (Hz)")
    ax.set_ylabel("residual RMS (mm)")
    ax.set_title("Residual analysis of the wrist position (dotted: noise level)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png")
    return path


def _handler(args: argparse.Namespace) -> int:
    from dmpbank.mocap import load_marker_map

    demos = Path(args.demos_dir)
    marker_map = load_marker_map(args.marker_map) if args.marker_map else None
    out_dir = Path(args.out) if args.out else demos
    progress = not args.quiet and sys.stderr.isatty()
    per_task, rejected = run_residuals(demos, marker_map, progress=progress)
    if per_task:
        print(format_table(per_task))
        print("(the paper reports (5.9 +- 1.6)e-04 m at 3 Hz for hammering, on its own data)")
    if rejected:
        print(f"\nrejected {len(rejected)} trial(s):")
        for path, reason in rejected:
            print(f"  {reason}" if reason.startswith(str(path)) else f"  {path}: {reason}")
    if not per_task:
        raise InputError(f"{demos}: no trial could be analysed ({len(rejected)} rejected)")
    try:
        png = plot_residuals(per_task, out_dir / "residuals.png")
    except OSError as exc:
        raise InputError(f"{out_dir}: cannot write the plot: {exc.strerror or exc}") from None
    print(f"\nplot: {png}")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``residuals`` sub-command."""
    parser = subparsers.add_parser(
        "residuals",
        help="Winter's residual analysis of the wrist trajectories, per task",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "demos_dir", metavar="DEMOS_DIR", help="folder with manifest.csv and C3D files"
    )
    parser.add_argument("--marker-map", metavar="F", help="TOML or JSON file: role -> C3D label")
    parser.add_argument(
        "--out", metavar="DIR", help="where to write residuals.png (default: DEMOS_DIR)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=_handler)
