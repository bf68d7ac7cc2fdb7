"""Dataset build benchmark: the default protocol -> one HDF5 dataset, 1 and 2 jobs (issue 4).

Synthesizes the default protocol (8 subjects x 2 repetitions x 3 tasks x 9 targets = 432 trials,
seed 0; not timed) into a temporary ``demos`` folder, then times
``dmpbank.dataset.build_dataset(demos, out, jobs=J, progress=False)`` for J = 1 and J = 2 (the
whole build: read, pose, filter, segment, learn every variant, write and hash the file). Both
builds must give the same content hash (the build is deterministic, whatever the job count).

With the full protocol the build is given the provenance ``command`` string that ``make dataset``
records, so its content hash can also be compared with the bundled ``default.h5``.

    python benchmarks/build.py            # 432 trials
    python benchmarks/build.py --quick    # 2 subjects (108 trials)

Stdout is exactly one JSON document; progress goes to stderr. The issue's target (all 432 trials
in < 30 s on 2 cores) is reported as an informational ``target`` block.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _common import emit, environment, log, ratio

TARGET_S = 30.0
TARGET_TRIALS = 432
TARGET_JOBS = 2
#: The ``command`` that ``make dataset`` records in the bundled file's provenance.
BUNDLED_COMMAND = "dmpbank build build/demos -o src/dmpbank/data/default.h5 --jobs 2 --quiet"


def time_build(demos: Path, out: Path, jobs: int, command: str) -> dict[str, Any]:
    import dmpbank.dataset as dataset_module

    # Time the serial tail (write + read back + hash) by wrapping write_dataset, which
    # build_dataset imports from dmpbank.dataset when it runs.
    original = dataset_module.write_dataset
    write_s: list[float] = []

    def timed_write(*a: Any, **k: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return original(*a, **k)
        finally:
            write_s.append(time.perf_counter() - t0)

    log(f"build: jobs={jobs}")
    self0 = resource.getrusage(resource.RUSAGE_SELF)
    kids0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    dataset_module.write_dataset = timed_write  # type: ignore[assignment]
    try:
        t0 = time.perf_counter()
        report = dataset_module.build_dataset(
            demos, out, jobs=jobs, progress=False, command=command
        )
        wall = time.perf_counter() - t0
    finally:
        dataset_module.write_dataset = original  # type: ignore[assignment]
    self1 = resource.getrusage(resource.RUSAGE_SELF)
    kids1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_self = (self1.ru_utime + self1.ru_stime) - (self0.ru_utime + self0.ru_stime)
    cpu_kids = (kids1.ru_utime + kids1.ru_stime) - (kids0.ru_utime + kids0.ru_stime)
    n_records = sum(report.n_records.values())
    skipped_trials = [s for s in report.skipped if s.subtask is None]
    skipped_segments = [s for s in report.skipped if s.subtask is not None]
    log(f"build: jobs={jobs}: {wall:.2f} s, {n_records} records")
    return {
        "jobs": jobs,
        "wall_s": wall,
        "report_seconds": report.seconds,
        "write_dataset_s": write_s[0] if write_s else None,
        "cpu_s_main_process": cpu_self,
        "cpu_s_worker_processes": cpu_kids,
        "cpu_over_wall": (cpu_self + cpu_kids) / wall,
        "n_trials": report.n_trials,
        "trials_per_s": report.n_trials / wall,
        "ms_per_trial": 1e3 * wall / report.n_trials,
        "n_records": n_records,
        "n_records_per_subtask": {f"{t}/{s}": n for (t, s), n in report.n_records.items()},
        "n_skipped_trials": len(skipped_trials),
        "n_skipped_segments": len(skipped_segments),
        "skipped": [
            {"file": s.file, "subtask": s.subtask, "reason": s.reason} for s in report.skipped
        ],
        "n_notes": len(report.notes),
        "content_sha256": report.content_sha256,
        "file_bytes": out.stat().st_size,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 subjects (108 trials)")
    parser.add_argument("--seed", type=int, default=0, help="protocol seed (default 0)")
    args = parser.parse_args(argv)
    env = environment()  # at the start: the load average before the run

    from dmpbank.dataset import default_dataset_path, load_dataset, verify_dataset
    from dmpbank.protocol import synthesize

    n_subjects = 2 if args.quick else 8
    n_repetitions = 2
    default_protocol = n_subjects == 8 and n_repetitions == 2 and args.seed == 0
    command = BUNDLED_COMMAND if default_protocol else ""

    with tempfile.TemporaryDirectory(prefix="dmpbank-bench-build-") as tmp:
        demos = Path(tmp) / "demos"  # the folder name goes into the provenance, as in make
        log(f"synthesize: {n_subjects} subjects x {n_repetitions} repetitions, seed {args.seed}")
        t0 = time.perf_counter()
        synthesize(
            demos,
            n_subjects=n_subjects,
            n_repetitions=n_repetitions,
            seed=args.seed,
            progress=False,
        )
        synth_s = time.perf_counter() - t0
        runs = []
        for jobs in (1, 2):
            out = Path(tmp) / f"dataset-j{jobs}.h5"
            run = time_build(demos, out, jobs, command)
            verify = verify_dataset(out)
            run["verifies"] = bool(verify.ok)
            runs.append(run)

    j1, j2 = runs
    same_hash = j1["content_sha256"] == j2["content_sha256"]
    bundled = None
    if default_protocol:
        bundled_hash = load_dataset(default_dataset_path()).content_sha256
        bundled = {
            "content_sha256": bundled_hash,
            "equal_to_this_build": j2["content_sha256"] == bundled_hash,
            "note": (
                "built with make dataset's provenance command string and a folder named "
                "'demos', so equal hashes mean this build reproduces the bundled file"
            ),
        }
    met = None
    if j2["n_trials"] >= TARGET_TRIALS:
        met = bool(j2["wall_s"] < TARGET_S)

    report = {
        "benchmark": "dataset build: build_dataset(demos, out, jobs=J, progress=False)",
        "config": {
            "n_subjects": n_subjects,
            "n_repetitions": n_repetitions,
            "seed": args.seed,
            "quick": bool(args.quick),
            "provenance_command": command,
            "timing": (
                "time.perf_counter around one build_dataset call per job count (synthesis not "
                "timed); jobs=1 first, then jobs=2, on the same synthesized folder; "
                "write_dataset_s is the serial write + read-back + hash inside it; cpu_s from "
                "getrusage (self and joined worker processes)"
            ),
            **env,
            "load_average_at_end": list(os.getloadavg()),
        },
        "synthesize_s": synth_s,
        "runs": {"jobs_1": j1, "jobs_2": j2},
        "deterministic": {
            "content_sha256_equal": same_hash,
            "records_equal": j1["n_records_per_subtask"] == j2["n_records_per_subtask"],
        },
        "bundled_dataset": bundled,
        "ratios": {
            "speedup_jobs_2_over_jobs_1": ratio(j1["wall_s"], j2["wall_s"]),
            "parallel_efficiency_jobs_2": (ratio(j1["wall_s"], j2["wall_s"]) or 0.0) / 2,
        },
        "target": {
            "trials": TARGET_TRIALS,
            "jobs": TARGET_JOBS,
            "wall_s_under": TARGET_S,
            "wall_s": j2["wall_s"],
            "met": met,
            "note": None if met is not None else "not judged: --quick builds fewer trials",
        },
    }
    emit(report)
    return 0 if same_hash else 1


if __name__ == "__main__":
    sys.exit(main())
