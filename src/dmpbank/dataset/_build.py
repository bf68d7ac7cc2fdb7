"""``dmpbank build``: demos folder -> pipeline -> segments -> DMPs -> one HDF5 dataset.

The paper's "off-line dataset building" (its Fig. 2). Every trial of the manifest is read, posed,
filtered and segmented; each segment is learned by every variant of its family
(:data:`~dmpbank.dataset.VARIANTS`). A trial or segment that cannot be used is skipped with the
reason, and the report lists every one: nothing is dropped silently.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank._cycles import cycle_ptp, strike_mask
from dmpbank.dataset._model import VARIANTS, PointCloud, variant_family
from dmpbank.dmp import DiscreteDMP, RhythmicDMP, RhythmicQuaternionDMP
from dmpbank.errors import InputError
from dmpbank.rotations import qmean, twist_angle
from dmpbank.tasks import SUBTASKS

__all__ = ["BuildReport", "Skip", "build_dataset", "learn_segment"]

FloatArray = NDArray[np.float64]

#: Fewest frames a segment must have to be learned.
MIN_SEGMENT_FRAMES = 10


@dataclass(frozen=True)
class Skip:
    """A trial (``subtask is None``) or a segment that was not learned, and why."""

    file: str
    subtask: str | None
    reason: str


@dataclass
class BuildReport:
    """What a build did.

    Attributes
    ----------
    path : Path
        The dataset written.
    n_trials : int
        Trials in the manifest.
    n_records : dict
        ``(task, subtask) -> records``.
    skipped : list of Skip
    notes : list of str
        Warnings raised while learning (e.g. ill-conditioned kernels), with the trial.
    content_sha256 : str
    seconds : float
    """

    path: Path
    n_trials: int
    n_records: dict[tuple[str, str], int]
    skipped: list[Skip] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    content_sha256: str = ""
    seconds: float = 0.0

    def format(self) -> str:
        """A human-readable summary: records per sub-task, then every skip."""
        lines = [f"dataset: {self.path}", f"trials in the manifest: {self.n_trials}"]
        lines.append("records per sub-task:")
        for task, subtasks in SUBTASKS.items():
            for sub in subtasks:
                lines.append(f"  {task:15s} {sub:22s} {self.n_records.get((task, sub), 0):5d}")
        trials = [s for s in self.skipped if s.subtask is None]
        segments = [s for s in self.skipped if s.subtask is not None]
        lines.append(f"skipped trials: {len(trials)}")
        lines += [f"  {s.file}: {s.reason}" for s in trials]
        lines.append(f"skipped segments: {len(segments)}")
        lines += [f"  {s.file} [{s.subtask}]: {s.reason}" for s in segments]
        if self.notes:
            lines.append(f"notes: {len(self.notes)}")
            lines += [f"  {n}" for n in self.notes]
        lines.append(f"content sha256: {self.content_sha256}")
        lines.append(f"built in {self.seconds:.1f} s")
        return "\n".join(lines)


def strike_point(y: FloatArray, rate_hz: float, period_s: float) -> FloatArray:
    """Mean wrist position at the lowest point of each strike (the nail), shape (3,).

    Strikes as the evaluation finds them (:func:`dmpbank._cycles.strike_mask`); the lowest
    sample if none qualifies.

    Parameters
    ----------
    y : ndarray, shape (n_steps, 3)
        Hammering segment, shoulder frame (z up).
    rate_hz, period_s : float
    """
    mask = strike_mask(y[None], rate_hz, period_s)[0]
    if not mask.any():
        mask[int(np.argmin(y[:, 2]))] = True
    out: FloatArray = y[mask].mean(axis=0)
    return out


def cycle_amplitude(signal: FloatArray, rate_hz: float, period_s: float) -> float:
    """Median peak-to-peak value of a signal over its complete cycles (:func:`cycle_ptp`).

    Parameters
    ----------
    signal : ndarray, shape (n_steps,)
        Height of the wrist (hammering) or rotation about the tool axis (screwing).
    rate_hz, period_s : float

    Returns
    -------
    float
        Over the whole signal if it holds less than one complete cycle.
    """
    cycles = cycle_ptp(signal[None], rate_hz, period_s)[0]
    return float(np.median(cycles)) if len(cycles) else float(np.ptp(signal))


def _fit(make: Callable[[], Any], notes: list[str], where: str) -> Any:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = make()
    notes.extend(f"{where}: {w.message}" for w in caught)
    return out


def learn_segment(
    task: str,
    subtask: str,
    t: FloatArray,
    position_m: FloatArray,
    quat_wxyz: FloatArray,
    rpy: FloatArray,
    rate_hz: float,
    notes: list[str] | None = None,
    where: str = "",
) -> tuple[FloatArray, float, dict[str, dict[str, Any]]]:
    """Learn every variant of one segment.

    Parameters
    ----------
    task, subtask : str
    t : ndarray, shape (n_steps,)
        Seconds from the segment's start.
    position_m : ndarray, shape (n_steps, 3)
    quat_wxyz : ndarray, shape (n_steps, 4)
    rpy : ndarray, shape (n_steps, 3)
    rate_hz : float
    notes : list of str, optional
        Receives the warnings raised while learning.
    where : str
        Prefix of those notes.

    Returns
    -------
    key : ndarray, shape (k,)
        The lookup key (:data:`~dmpbank.dataset.KEY_KINDS`).
    amplitude : float
        The size of the motion (``TABLE_COLUMNS["amplitude"]``).
    variants : dict
        Variant name -> ``to_arrays()`` dict.

    Raises
    ------
    InputError
        If the segment cannot be learned (too short, no periodicity...).
    """
    notes = [] if notes is None else notes
    family = variant_family(task, subtask)
    if len(t) < MIN_SEGMENT_FRAMES:
        raise InputError(f"segment has {len(t)} frames; at least {MIN_SEGMENT_FRAMES} are needed")
    out: dict[str, dict[str, Any]] = {}
    if family == "discrete":
        out["robust"] = _fit(lambda: DiscreteDMP().fit(t, position_m), notes, where).to_arrays()
        out["paper"] = _fit(
            lambda: DiscreteDMP(preset="paper").fit(t, position_m), notes, where
        ).to_arrays()
        key = np.concatenate([position_m[0], position_m[-1]])
        amplitude = float(np.linalg.norm(position_m[-1] - position_m[0]))
    elif family == "hammering":
        pos = _fit(lambda: RhythmicDMP().fit(t, position_m), notes, where)
        period = pos.period_s_
        out["position"] = pos.to_arrays()
        out["position-paper"] = _fit(
            lambda: RhythmicDMP(preset="paper").fit(t, position_m, period_s=period), notes, where
        ).to_arrays()
        out["orientation"] = _fit(
            lambda: RhythmicQuaternionDMP().fit(t, quat_wxyz, period_s=period), notes, where
        ).to_arrays()
        out["rpy-paper"] = _fit(
            lambda: RhythmicDMP(preset="paper").fit(t, rpy, period_s=period), notes, where
        ).to_arrays()
        key = strike_point(position_m, rate_hz, period)
        amplitude = cycle_amplitude(position_m[:, 2], rate_hz, period)
    else:
        ori = _fit(lambda: RhythmicQuaternionDMP().fit(t, quat_wxyz), notes, where)
        period = ori.period_s_
        out["orientation"] = ori.to_arrays()
        out["rpy-paper"] = _fit(
            lambda: RhythmicDMP(preset="paper").fit(t, rpy, period_s=period), notes, where
        ).to_arrays()
        key = position_m.mean(axis=0)
        amplitude = cycle_amplitude(twist_angle(quat_wxyz, qmean(quat_wxyz)), rate_hz, period)
    missing = set(VARIANTS[family]) - set(out)
    assert not missing, missing
    return key, amplitude, out


@dataclass
class _TrialResult:
    records: list[tuple[str, str, dict[str, Any], dict[str, dict[str, Any]]]]
    skipped: list[Skip]
    notes: list[str]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _process_trial(job: tuple[Any, str, Mapping[str, str] | None]) -> _TrialResult:
    from dmpbank.mocap import load_trial
    from dmpbank.segmentation import segment

    row, rel, marker_map = job
    result = _TrialResult([], [], [])
    try:
        pose = load_trial(row.path, row.task, marker_map)
        segments = segment(pose.t, pose.position_m, row.task, pose.events, quat_wxyz=pose.quat_wxyz)
        digest = _sha256(Path(row.path))
    except InputError as exc:
        result.skipped.append(Skip(rel, None, str(exc).removeprefix(f"{row.path}: ")))
        return result
    for seg in segments:
        sl = slice(seg.start_index, seg.end_index + 1)
        t = pose.t[sl] - pose.t[seg.start_index]
        where = f"{rel} [{seg.subtask}]"
        try:
            key, amplitude, variants = learn_segment(
                row.task,
                seg.subtask,
                t,
                pose.position_m[sl],
                pose.quat_wxyz[sl],
                pose.rpy[sl],
                pose.rate_hz,
                result.notes,
                where,
            )
        except InputError as exc:
            result.skipped.append(Skip(rel, seg.subtask, str(exc)))
            continue
        table_row = {
            "subject": str(row.subject),
            "sex": str(row.sex),
            "repetition": int(row.repetition),
            "target_id": int(row.target_id),
            "target": np.asarray(row.target_m, dtype=float),
            "source_file": rel,
            "source_sha256": digest,
            "segment_start_s": float(seg.start_s),
            "segment_end_s": float(seg.end_s),
            "segment_source": seg.source,
            "start": pose.position_m[seg.start_index].copy(),
            "goal": pose.position_m[seg.end_index].copy(),
            "key": key,
            "amplitude": amplitude,
        }
        result.records.append((row.task, seg.subtask, table_row, variants))
    return result


def _column(values: Sequence[Any]) -> NDArray[Any]:
    if isinstance(values[0], str):
        return np.array(values, dtype=str)
    return np.asarray(values)


def _protocol_seed(demos_dir: Path) -> int | None:
    truth = demos_dir / "truth.json"
    if not truth.is_file():
        return None
    try:
        seed = json.loads(truth.read_text(encoding="utf-8")).get("seed")
    except (OSError, ValueError, AttributeError):
        return None
    return int(seed) if isinstance(seed, int) else None


def build_dataset(
    demos_dir: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    marker_map: Mapping[str, str] | None = None,
    jobs: int = 1,
    progress: bool = True,
    command: str = "",
) -> BuildReport:
    """Build the dataset of a demos folder and write it atomically.

    Parameters
    ----------
    demos_dir : path
        C3D files and ``manifest.csv`` (INTERFACES, Recordings on disk).
    out_path : path
        HDF5 file to write (replaced atomically).
    marker_map : mapping, optional
        role -> label of the lab's files.
    jobs : int
        Worker processes (trials are independent).
    progress : bool
        Show a tqdm bar on stderr (only when it is a terminal).
    command : str
        Recorded in the provenance.

    Returns
    -------
    BuildReport
    """
    from tqdm import tqdm

    from dmpbank import __version__
    from dmpbank.dataset import write_dataset
    from dmpbank.mocap import read_manifest

    started = time.perf_counter()
    demos = Path(demos_dir)
    rows = read_manifest(demos)
    if not rows:
        raise InputError(f"{demos / 'manifest.csv'} lists no trials")
    if int(jobs) != jobs or jobs < 1:
        raise InputError(f"--jobs must be a positive integer, got {jobs!r}")
    jobs_list = [
        (row, os.path.relpath(row.path, demos), dict(marker_map) if marker_map else None)
        for row in rows
    ]
    import sys

    bar = tqdm(
        total=len(jobs_list),
        desc="build",
        unit="trial",
        disable=not (progress and sys.stderr.isatty()),
    )
    results: list[_TrialResult] = []
    if jobs == 1:
        for job in jobs_list:
            results.append(_process_trial(job))
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=int(jobs)) as pool:
            for res in pool.map(_process_trial, jobs_list, chunksize=4):
                results.append(res)
                bar.update()
    bar.close()

    grouped: dict[tuple[str, str], list[tuple[dict[str, Any], dict[str, dict[str, Any]]]]] = {
        (task, sub): [] for task, subs in SUBTASKS.items() for sub in subs
    }
    skipped: list[Skip] = []
    notes: list[str] = []
    for res in results:
        skipped += res.skipped
        notes += res.notes
        for task, sub, table_row, variants in res.records:
            grouped[(task, sub)].append((table_row, variants))
    clouds = []
    for (task, sub), records in grouped.items():
        cloud = PointCloud(task, sub)
        if records:
            for name in records[0][0]:
                cloud.table[name] = _column([r[0][name] for r in records])
            for variant in records[0][1]:
                cloud.dmps[variant] = [r[1][variant] for r in records]
        else:
            skipped.append(Skip("-", f"{task}/{sub}", "no segment of this sub-task was learned"))
        clouds.append(cloud)
    empty = [f"{c.task}/{c.subtask}" for c in clouds if c.n_records == 0]
    if empty:
        raise InputError(
            f"no records for {', '.join(empty)}; every sub-task needs at least one "
            "(see the skipped trials above)"
        )
    provenance = {
        "software": "dmpbank",
        "software_version": __version__,
        "protocol_seed": _protocol_seed(demos),
        "demos_dir": demos.name,
        "n_trials": len(rows),
        "n_skipped_trials": sum(1 for s in skipped if s.subtask is None),
        "n_skipped_segments": sum(1 for s in skipped if s.subtask is not None),
        "command": command,
    }
    digest = write_dataset(out_path, clouds, provenance)
    return BuildReport(
        path=Path(out_path),
        n_trials=len(rows),
        n_records={k: len(v) for k, v in grouped.items()},
        skipped=skipped,
        notes=notes,
        content_sha256=digest,
        seconds=time.perf_counter() - started,
    )
