"""Plan writers: CSV and JSON in the layouts of INTERFACES (Plan outputs)."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from dmpbank.errors import InputError
from dmpbank.planning import Plan

__all__ = ["plan_columns", "plan_to_dict", "write_plan"]


def plan_columns(plan: Plan) -> tuple[list[str], np.ndarray]:
    """CSV header and rows: t, x, y, z, vx, vy, vz, ax, ay, az [, qw..yaw] [, joints, _vel].

    Returns
    -------
    header : list of str
    rows : ndarray, shape (n_steps, n_columns)
    """
    header = ["t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"]
    cols = [plan.t[:, None], plan.position, plan.velocity, plan.acceleration]
    if plan.quaternion is not None and plan.rpy is not None:
        header += ["qw", "qx", "qy", "qz", "roll", "pitch", "yaw"]
        cols += [plan.quaternion, plan.rpy]
    if plan.joints is not None and plan.joint_names is not None:
        header += list(plan.joint_names) + [f"{n}_vel" for n in plan.joint_names]
        vel = np.gradient(plan.joints, plan.t, axis=0)
        cols += [plan.joints, vel]
    return header, np.concatenate(cols, axis=1)


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The plan as JSON-ready lists, with task, subtask, method and record."""
    out: dict[str, Any] = {
        "task": plan.task,
        "subtask": plan.subtask,
        "method": plan.method,
        "record": plan.record,
        "distance": plan.distance,
        "t": plan.t.tolist(),
        "position": plan.position.tolist(),
        "velocity": plan.velocity.tolist(),
        "acceleration": plan.acceleration.tolist(),
        "quaternion": None if plan.quaternion is None else plan.quaternion.tolist(),
        "rpy": None if plan.rpy is None else plan.rpy.tolist(),
    }
    if plan.joints is not None:
        out["joints"] = plan.joints.tolist()
        out["joint_names"] = plan.joint_names
    return out


def write_plan(plan: Plan, path: str | os.PathLike[str]) -> Path:
    """Write a plan as CSV or JSON, chosen by the file's extension."""
    out = Path(path)
    suffix = out.suffix.lower()
    try:
        if suffix == ".csv":
            header, rows = plan_columns(plan)
            with out.open("w", newline="", encoding="utf-8") as fh:
                writer = csv.writer(fh)
                writer.writerow(header)
                writer.writerows([[repr(float(v)) for v in row] for row in rows])
        elif suffix == ".json":
            out.write_text(json.dumps(plan_to_dict(plan)) + "\n", encoding="utf-8")
        else:
            raise InputError(f"{out}: unknown output format {suffix!r}; use .csv or .json")
    except OSError as exc:
        raise InputError(f"{out}: cannot write: {exc.strerror}") from None
    return out
