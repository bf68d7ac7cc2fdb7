"""Leave one subject out: how well does a method reproduce a person it has never seen?

For every subject in turn, the records of the other subjects form the dataset; every held-out
demonstration of a discrete sub-task is planned from its own start to its own goal by the
method's rule (``paper``: the nearest record by (start, goal), integrated with the classic/LWR
parameters; ``dmpbank``: the blend of the five nearest records' robust plans, as the planner
does when they fit the workspace), and compared with the held-out demonstration after time
normalisation (both resampled to 101 points of normalised time; RMSE in mm).

It runs in the human shoulder frame, without the robot workspace: human starts (the rest pose)
lie outside the robot's box, and the question here is human-likeness, not safety. The held-out
demonstration is represented by its own record reproduced from its start to its goal (the
robust record reproduces its demonstration to ~0.002 mm RMS). Rhythmic sub-tasks are left out:
they have no start-to-goal time normalisation (their phase would have to be aligned first).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from dmpbank.dmp import DiscreteDMP
from dmpbank.tasks import SUBTASKS, is_rhythmic

__all__ = ["N_NORMALISED", "leave_one_subject_out"]

FloatArray = NDArray[np.float64]

#: Samples of normalised time the trajectories are compared on.
N_NORMALISED = 101
#: Records method ``dmpbank`` blends (``planning._improved.N_CANDIDATES``).
N_BLEND = 5

_VARIANT = {"paper": "paper", "dmpbank": "robust"}


def _normalised(path: FloatArray) -> FloatArray:
    """(n, n_steps, 3) -> (n, N_NORMALISED, 3) by linear interpolation in normalised time."""
    s_old = np.linspace(0.0, 1.0, path.shape[1])
    s_new = np.linspace(0.0, 1.0, N_NORMALISED)
    out = np.empty((path.shape[0], N_NORMALISED, 3))
    for d in range(3):
        out[:, :, d] = np.array([np.interp(s_new, s_old, p[:, d]) for p in path])
    return out


def leave_one_subject_out(
    dataset: Any, methods: Sequence[str] = ("paper", "dmpbank"), *, progress: bool = True
) -> list[dict[str, Any]]:
    """LOO errors per discrete sub-task and method.

    Parameters
    ----------
    dataset : Dataset
        Anything with ``cloud(task, subtask) -> PointCloud``.
    methods : sequence of {"paper", "dmpbank"}
    progress : bool
        tqdm bar on stderr when it is a terminal.

    Returns
    -------
    list of dict
        ``{method, task, subtask, n_demos, median_mm, p90_mm}`` per method and sub-task.
    """
    from tqdm import tqdm

    pairs = [(t, s) for t, subs in SUBTASKS.items() for s in subs if not is_rhythmic(t, s)]
    errors: dict[tuple[str, str, str], list[float]] = {
        (m, t, s): [] for m in methods for t, s in pairs
    }
    bar = tqdm(
        pairs, desc="leave one out", unit="sub-task", disable=not (progress and sys.stderr.isatty())
    )
    for task, sub in bar:
        cloud = dataset.cloud(task, sub)
        subjects = np.asarray(cloud.table["subject"]).astype(str)
        keys = cloud.keys()
        own = [DiscreteDMP.from_arrays(a) for a in cloud.dmps["robust"]]
        for subject in np.unique(subjects):
            held = np.flatnonzero(subjects == subject)
            others = np.flatnonzero(subjects != subject)
            if len(others) == 0:
                continue
            k = min(N_BLEND, len(others))
            _, near = cKDTree(keys[others]).query(keys[held], k=k)
            near = near.reshape(len(held), k)
            starts = np.asarray(cloud.table["start"], dtype=float)[held]
            goals = np.asarray(cloud.table["goal"], dtype=float)[held]
            reference = [
                _normalised(own[i].rollout(goals[j], start=starts[j])[None])[0]
                for j, i in enumerate(held)
            ]
            for method in methods:
                variant = _VARIANT[method]
                used = 1 if method == "paper" else k
                total = np.zeros((len(held), N_NORMALISED, 3))
                for c in range(used):
                    for record in np.unique(near[:, c]):
                        rows = np.flatnonzero(near[:, c] == record)
                        dmp = DiscreteDMP.from_arrays(cloud.dmps[variant][others[record]])
                        total[rows] += _normalised(dmp.rollout(goals[rows], start=starts[rows]))
                for r, p in enumerate(total / used):
                    rmse = float(np.sqrt(np.mean(np.sum((p - reference[r]) ** 2, axis=1))))
                    errors[(method, task, sub)].append(rmse * 1e3)
    out = []
    for (method, task, sub), values in errors.items():
        arr = np.asarray(values)
        out.append(
            {
                "method": method,
                "task": task,
                "subtask": sub,
                "n_demos": len(arr),
                "median_mm": float(np.median(arr)) if len(arr) else None,
                "p90_mm": float(np.percentile(arr, 90)) if len(arr) else None,
            }
        )
    return out
