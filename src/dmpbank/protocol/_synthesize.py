"""The synthetic recorder: the whole protocol as C3D files, a manifest and a ground truth."""

from __future__ import annotations

import csv
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from dmpbank.errors import InputError
from dmpbank.manifest import MANIFEST_COLUMNS, MANIFEST_NAME
from dmpbank.markers import BODY_ROLES, TOOL_ROLES
from dmpbank.protocol._c3d import write_c3d
from dmpbank.protocol._kinematics import Trial, simulate_trial
from dmpbank.protocol._protocol import Protocol, default_protocol

__all__ = [
    "MANIFEST_COLUMNS",
    "MANIFEST_NAME",
    "TRUTH_NAME",
    "TRUTH_VERSION",
    "SynthesisResult",
    "synthesize",
    "trial_filename",
    "uses_integer_storage",
]

#: Ground-truth sidecar (docs/protocol.md describes its layout).
TRUTH_NAME = "truth.json"
TRUTH_VERSION = 1


@dataclass(frozen=True)
class SynthesisResult:
    """What :func:`synthesize` wrote.

    Attributes
    ----------
    out_dir, manifest_path, truth_path : Path
    n_files : int
        C3D files written.
    n_integer : int
        Files in scaled-integer storage (the others are floats).
    n_without_rests : int
        Trials whose sub-tasks follow each other without rests.
    n_expected_rejects : int
        Trials with a gap longer than 0.2 s in a marker the pose needs.
    seconds : float
        Wall time.
    """

    out_dir: Path
    manifest_path: Path
    truth_path: Path
    n_files: int
    n_integer: int
    n_without_rests: int
    n_expected_rejects: int
    seconds: float


def trial_filename(subject_id: str, task: str, target_id: int, repetition: int) -> str:
    """Relative path of a trial's C3D file, with forward slashes."""
    return f"{subject_id}/{subject_id}_{task}_t{target_id}_r{repetition}.c3d"


def uses_integer_storage(subject_index: int, repetition: int) -> bool:
    """Storage format of a trial: alternating with subject and repetition, as two systems would."""
    return (subject_index + repetition - 1) % 2 == 1


def _truth_entry(trial: Trial, protocol: Protocol, integer: bool) -> dict[str, Any]:
    rate = trial.rate_hz
    return {
        "subject": protocol.subjects[trial.subject_index].id,
        "task": trial.task,
        "target_id": trial.target_id,
        "repetition": trial.repetition,
        "target_m": [float(v) for v in trial.target_m],
        "n_frames": trial.n_frames,
        "storage": "integer" if integer else "float",
        "has_rests": trial.has_rests,
        "segments": [
            {
                "subtask": name,
                "start_index": s,
                "end_index": e,
                "start_s": s / rate,
                "end_s": e / rate,
            }
            for name, s, e in trial.segments
        ],
        "gaps": [{"label": lab, "start_index": s, "n_frames": n} for lab, s, n in trial.gaps],
        "reject_reason": trial.reject_reason,
        "lab_rotation": trial.lab_rotation.tolist(),
        "lab_translation_m": trial.lab_translation_m.tolist(),
        "details": trial.details,
    }


def synthesize(
    out_dir: str | Path,
    n_subjects: int = 8,
    n_repetitions: int = 2,
    seed: int = 0,
    progress: bool = True,
) -> SynthesisResult:
    """Record the paper's protocol with simulated subjects.

    Writes one C3D file per subject x task x target x repetition (default 8 x 3 x 9 x 2 = 432)
    under ``out_dir/<subject>/``, ``manifest.csv`` and the ground truth ``truth.json``.

    Parameters
    ----------
    out_dir : str or Path
        Created if missing; files of an earlier run with the same names are overwritten.
    n_subjects, n_repetitions : int
        Protocol size (:func:`default_protocol`).
    seed : int
        The same seed gives the same point data, events and files, byte for byte.
    progress : bool
        Show a tqdm progress bar (only when stderr is a terminal).

    Returns
    -------
    SynthesisResult

    Raises
    ------
    InputError
        On bad sizes or seed, or when ``out_dir`` is not a writable directory.
    """
    started = time.perf_counter()
    protocol = default_protocol(n_subjects=n_subjects, n_repetitions=n_repetitions, seed=seed)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out}: cannot create the output directory ({exc.strerror})") from exc

    descriptions = list(BODY_ROLES + TOOL_ROLES)
    rows: list[dict[str, Any]] = []
    trials: dict[str, Any] = {}
    counts = {"integer": 0, "no_rests": 0, "rejects": 0}
    jobs = [
        (si, task, target.id, rep)
        for si in range(len(protocol.subjects))
        for task in protocol.tasks
        for target in protocol.targets
        for rep in range(1, protocol.n_repetitions + 1)
    ]
    bar = tqdm(
        jobs,
        desc="synthesize",
        unit="trial",
        disable=not progress or not sys.stderr.isatty(),
        file=sys.stderr,
    )
    for si, task, target_id, rep in bar:
        subject = protocol.subjects[si]
        trial = simulate_trial(protocol, si, task, target_id, rep)
        integer = uses_integer_storage(si, rep)
        name = trial_filename(subject.id, task, target_id, rep)
        path = out / name
        path.parent.mkdir(parents=True, exist_ok=True)
        rng = np.random.default_rng([seed, 3, si, target_id, rep, len(name)])
        residuals = rng.uniform(0.3, 1.2, trial.points_mm.shape[:2])
        try:
            write_c3d(
                path,
                trial.labels,
                trial.points_mm,
                trial.rate_hz,
                trial.events,
                integer=integer,
                residuals_mm=residuals,
                descriptions=descriptions,
                subject=subject.id,
            )
        except OSError as exc:  # pragma: no cover - disk full, permissions
            raise InputError(f"{path}: cannot write ({exc})") from exc
        rows.append(
            {
                "file": name,
                "subject": subject.id,
                "sex": subject.sex,
                "task": task,
                "target_id": target_id,
                "target_x": f"{trial.target_m[0]:.6f}",
                "target_y": f"{trial.target_m[1]:.6f}",
                "target_z": f"{trial.target_m[2]:.6f}",
                "repetition": rep,
            }
        )
        trials[name] = _truth_entry(trial, protocol, integer)
        counts["integer"] += integer
        counts["no_rests"] += not trial.has_rests
        counts["rejects"] += trial.reject_reason is not None

    manifest = out / MANIFEST_NAME
    with manifest.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(MANIFEST_COLUMNS), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    truth = {
        "format": "dmpbank-synthetic-truth",
        "version": TRUTH_VERSION,
        "seed": seed,
        "rate_hz": protocol.rate_hz,
        "frame": "shoulder frame: origin right acromion, y to the left acromion, x forward "
        "(jugular - C7 orthogonal to y), z = x cross y; metres",
        "subjects": [
            {
                "id": s.id,
                "sex": s.sex,
                "age_years": s.age_years,
                **{k: float(v) for k, v in vars(s.anthropometry).items()},
            }
            for s in protocol.subjects
        ],
        "targets": [
            {"id": t.id, "level": t.level, "azimuth_rad": t.azimuth_rad, "position_m": t.position_m}
            for t in protocol.targets
        ],
        "trials": trials,
    }
    truth_path = out / TRUTH_NAME
    truth_path.write_text(json.dumps(truth, indent=1) + "\n", encoding="utf-8")
    return SynthesisResult(
        out_dir=out,
        manifest_path=manifest,
        truth_path=truth_path,
        n_files=len(rows),
        n_integer=counts["integer"],
        n_without_rests=counts["no_rests"],
        n_expected_rejects=counts["rejects"],
        seconds=time.perf_counter() - started,
    )
