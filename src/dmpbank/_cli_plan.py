"""``dmpbank plan`` and ``dmpbank build``."""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import warnings
from pathlib import Path
from typing import Any

from dmpbank.errors import InputError
from dmpbank.tasks import check_ids


def _xyz(values: list[str] | None, name: str) -> list[float] | None:
    if values is None:
        return None
    out = []
    for v in values:
        try:
            f = float(v)
        except ValueError:
            raise InputError(
                f"{name} must be three numbers in metres, got {' '.join(values)!r}"
            ) from None
        if not math.isfinite(f):
            raise InputError(f"{name} must be finite, got {' '.join(values)!r}")
        out.append(f)
    return out


def _plan(args: argparse.Namespace) -> int:
    from dmpbank.export import write_plan
    from dmpbank.planning import METHODS, plan

    check_ids(args.task, args.subtask)
    if args.method not in METHODS:
        raise InputError(f"unknown method {args.method!r}; valid methods: {', '.join(METHODS)}")
    target = _xyz(args.target, "--target")
    start = _xyz(args.start, "--start")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = plan(
            args.task,
            args.subtask,
            target,
            start=start,
            dataset=args.dataset,
            method=args.method,
            robot=args.robot,
            time_scale=args.time_scale,
        )
    for w in caught:
        print(f"dmpbank: warning: {w.message}", file=sys.stderr)
    if args.output:
        out = write_plan(result, args.output)
        print(f"wrote {out} ({len(result.t)} samples)", file=sys.stderr)
        return 0
    end_error = float(((result.position[-1] - (target or [0, 0, 0])) ** 2).sum() ** 0.5)
    rec = result.record
    print(
        f"{result.task}/{result.subtask} by method {result.method}: {len(result.t)} samples over "
        f"{result.t[-1]:.2f} s"
    )
    print(
        f"  record #{rec['index']} ({rec['source_file']}, subject {rec['subject']}, "
        f"target {rec['target_id']}), key distance {result.distance * 1e3:.1f} mm"
    )
    print(
        f"  start {result.position[0].round(4).tolist()} m, "
        f"end {result.position[-1].round(4).tolist()} m, end error {end_error * 1e3:.2f} mm"
    )
    print(
        f"  position range x [{result.position[:, 0].min():.3f}, {result.position[:, 0].max():.3f}]"
        f" y [{result.position[:, 1].min():.3f}, {result.position[:, 1].max():.3f}]"
        f" z [{result.position[:, 2].min():.3f}, {result.position[:, 2].max():.3f}] m"
    )
    return 0


def _build(args: argparse.Namespace) -> int:
    from dmpbank.dataset import build_dataset
    from dmpbank.mocap import load_marker_map

    demos = Path(args.demos_dir)
    if not demos.is_dir():
        raise InputError(f"{demos}: not a folder")
    marker_map = load_marker_map(args.marker_map) if args.marker_map else None
    report = build_dataset(
        demos,
        args.output,
        marker_map=marker_map,
        jobs=args.jobs,
        progress=not args.quiet,
        command="dmpbank " + " ".join(shlex.quote(a) for a in sys.argv[1:]),
    )
    print(report.format(), file=sys.stderr)
    return 0


def register(sub: Any) -> None:
    """Add the ``build`` and ``plan`` sub-commands."""
    b = sub.add_parser("build", help="learn the DMP dataset of a demos folder")
    b.add_argument("demos_dir", metavar="DEMOS_DIR")
    b.add_argument("-o", "--output", required=True, metavar="DATASET.h5")
    b.add_argument("--marker-map", metavar="FILE", help="JSON or TOML role -> label map")
    b.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.set_defaults(handler=_build)

    p = sub.add_parser("plan", help="plan a sub-task to a target (robot frame, metres)")
    p.add_argument("task", metavar="TASK")
    p.add_argument("subtask", metavar="SUBTASK")
    p.add_argument("--target", nargs=3, required=True, metavar=("X", "Y", "Z"))
    p.add_argument(
        "--start", nargs=3, metavar=("X", "Y", "Z"), help="default: the paper's p0 = -0.5 0.2 0.15"
    )
    p.add_argument("--dataset", metavar="P", help="default: the bundled dataset")
    p.add_argument("--method", default="dmpbank", help="dmpbank (default) or paper")
    p.add_argument(
        "--robot",
        choices=("panda", "iiwa14", "ur5e"),
        help="add the joint trajectory (Pinocchio IK within the joint limits)",
    )
    p.add_argument(
        "--time-scale",
        type=float,
        default=1.0,
        metavar="K",
        help="with --robot: stretch the plan's time by K first (human speed is often too fast)",
    )
    p.add_argument(
        "-o", "--output", metavar="FILE", help=".csv, .json or .yaml; a summary if omitted"
    )
    p.set_defaults(handler=_plan)
