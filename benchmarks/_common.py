"""Small helpers shared by build.py, plan.py and table1.py (rollout.py keeps its own copies).

Import with ``from _common import ...``: running ``python benchmarks/NAME.py`` puts this folder
on ``sys.path``.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def log(message: str) -> None:
    """Progress goes to stderr; stdout carries only the JSON document."""
    print(message, file=sys.stderr, flush=True)


def version_of(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def ratio(num: float | None, den: float | None) -> float | None:
    if num is None or den is None or den == 0:
        return None
    return float(num / den)


def ms_stats(seconds: Any) -> dict[str, float | int]:
    """p50/p90/p99/mean/min/max of a sample of durations, in milliseconds."""
    ms = 1e3 * np.asarray(seconds, dtype=float)
    p50, p90, p99 = np.percentile(ms, [50, 90, 99])
    return {
        "n": len(ms),
        "p50_ms": float(p50),
        "p90_ms": float(p90),
        "p99_ms": float(p99),
        "mean_ms": float(ms.mean()),
        "min_ms": float(ms.min()),
        "max_ms": float(ms.max()),
    }


def environment() -> dict[str, Any]:
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "dmpbank": version_of("dmpbank"),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "load_average_1_5_15": list(os.getloadavg()),
        "thread_env": {k: os.environ.get(k) for k in THREAD_VARS},
        **_source(),
    }


def _source() -> dict[str, Any]:
    """Where dmpbank was imported from, and that tree's git commit and state when it has one."""
    try:
        import dmpbank
    except ImportError:
        return {"dmpbank_source": None}
    src = Path(dmpbank.__file__).resolve().parent
    out: dict[str, Any] = {"dmpbank_source": str(src)}

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(
                ["git", *args], cwd=src, capture_output=True, text=True, timeout=10, check=True
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip()

    commit = git("rev-parse", "HEAD")
    if commit:
        status = git("status", "--porcelain", "--", ".")
        out["dmpbank_git_commit"] = commit
        out["dmpbank_tree_modified"] = bool(status) if status is not None else None
    return out


def emit(report: dict[str, Any]) -> None:
    """Write the one JSON document to stdout."""
    json.dump(report, sys.stdout, indent=2)
    sys.stdout.write("\n")
