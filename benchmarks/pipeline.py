"""Time the motion-capture pipeline (read + fill gaps + filter + pose) over a demos folder.

Usage::

    python benchmarks/pipeline.py DEMOS_DIR [--jobs N] [--repeat R]
    python benchmarks/pipeline.py            # synthesizes the default protocol into a temp folder

Prints one JSON document: trial counts, rejected trials, wall time (best of ``--repeat``) and the
time per trial. Without DEMOS_DIR, ``dmpbank.protocol.synthesize`` (when it exists) writes the
default protocol (8 subjects x 2 repetitions = 432 trials, seed 0) into a temporary folder first;
that synthesis is not timed. If ``dmpbank.segmentation.segment`` exists it is timed too, from the
events or, with ``--no-events``, from the speed profile (the issue's target: 432 trials read,
posed, filtered and segmented in < 15 s on 2 cores).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from dmpbank.errors import InputError
from dmpbank.mocap import load_trial, read_manifest


def _segmenter() -> Callable[..., Any] | None:
    try:
        module = importlib.import_module("dmpbank.segmentation")
    except ImportError:
        return None
    fn = getattr(module, "segment", None)
    return fn if callable(fn) else None


def _one(item: tuple[str, str, bool]) -> tuple[str, str | None, bool]:
    path, task, use_events = item
    try:
        pose = load_trial(path, task)
        segment = _segmenter()
        segmented = False
        if segment is not None:
            events = pose.events if use_events else None
            segment(pose.t, pose.position_m, task, events, quat_wxyz=pose.quat_wxyz)
            segmented = True
        return path, None, segmented
    except InputError as exc:
        return path, str(exc), False


def run(demos_dir: Path, jobs: int, use_events: bool = True) -> dict[str, Any]:
    rows = read_manifest(demos_dir)
    items = [(str(r.path), r.task, use_events) for r in rows]
    start = time.perf_counter()
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            results = list(pool.map(_one, items, chunksize=max(1, len(items) // (4 * jobs))))
    else:
        results = [_one(item) for item in items]
    elapsed = time.perf_counter() - start
    rejected = [{"file": p, "reason": r} for p, r, _ in results if r is not None]
    return {
        "n_trials": len(items),
        "n_rejected": len(rejected),
        "segmented": any(s for _, _, s in results),
        "seconds": elapsed,
        "ms_per_trial": 1e3 * elapsed / max(len(items), 1),
        "rejected": rejected,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "demos_dir", nargs="?", help="folder with manifest.csv (default: synthesize)"
    )
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--repeat", type=int, default=1, help="runs; the best is reported")
    parser.add_argument(
        "--no-events", action="store_true", help="segment from the speed profile, ignoring events"
    )
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="dmpbank-bench-") as tmp:
        if args.demos_dir:
            demos = Path(args.demos_dir)
            synthesized = False
        else:
            try:
                protocol = importlib.import_module("dmpbank.protocol")
                synthesize = protocol.synthesize
            except (ImportError, AttributeError):
                print(
                    "no DEMOS_DIR given and dmpbank.protocol.synthesize is missing", file=sys.stderr
                )
                return 2
            demos = Path(tmp) / "demos"
            synthesize(demos, n_subjects=8, n_repetitions=2, seed=0)
            synthesized = True
        best: dict[str, Any] | None = None
        for _ in range(max(1, args.repeat)):
            result = run(demos, args.jobs, use_events=not args.no_events)
            if best is None or result["seconds"] < best["seconds"]:
                best = result
    assert best is not None
    best.update(
        {
            "benchmark": "mocap pipeline: read + fill gaps + filter + pose (+ segment)",
            "demos_dir": None if synthesized else str(demos),
            "jobs": args.jobs,
            "segmented_from": "speed profile" if args.no_events else "events",
            "cpu_count": os.cpu_count(),
            "python": platform.python_version(),
        }
    )
    print(json.dumps(best, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
