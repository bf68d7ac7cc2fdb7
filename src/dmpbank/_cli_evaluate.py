"""``dmpbank evaluate``: Table I, leave-one-subject-out, figures and an offline report."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Any

from dmpbank.errors import InputError


def _load(path: str | None) -> Any:
    from dmpbank.dataset import dataset_path, load_dataset

    return load_dataset(dataset_path(path))


def _loo_text(rows: list[dict[str, Any]]) -> str:
    lines = [
        "Leave one subject out: RMSE to the held-out demonstration after time normalisation (mm)",
        f"{'task':15s} {'sub-task':22s} {'method':8s} {'n':>4s} {'median':>8s} {'p90':>8s}",
    ]
    for r in rows:
        med = "-" if r["median_mm"] is None else f"{r['median_mm']:.1f}"
        p90 = "-" if r["p90_mm"] is None else f"{r['p90_mm']:.1f}"
        lines.append(
            f"{r['task']:15s} {r['subtask']:22s} {r['method']:8s} {r['n_demos']:4d} "
            f"{med:>8s} {p90:>8s}"
        )
    return "\n".join(lines)


def _robot_text(rows: list[dict[str, Any]]) -> str:
    lines = [
        f"Robot {rows[0]['robot']} (method {rows[0]['method']}): plans IK-feasible within the "
        "joint position and velocity limits, flange error <= 1 mm along the whole path",
        f"{'task':15s} {'sub-task':22s} {'feasible %':>10s}  main failures",
    ]
    for r in rows:
        why = ", ".join(f"{k} ({v})" for k, v in r["reasons"].items()) or "-"
        lines.append(f"{r['task']:15s} {r['subtask']:22s} {r['feasible_rate']:10.2f}  {why}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Evaluate, print, write; return the exit code."""
    from dmpbank.evaluation import evaluate
    from dmpbank.evaluation._loo import leave_one_subject_out
    from dmpbank.evaluation._table import table_csv, table_markdown, table_text
    from dmpbank.planning import METHODS, Planner

    methods = ["paper", "dmpbank"] if args.method == "all" else [args.method]
    for m in methods:
        if m not in METHODS:
            raise InputError(f"unknown method {m!r}; valid: {', '.join(METHODS)}, all")
    out = Path(args.out) if args.out else None
    if out is not None and out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    dataset = _load(args.dataset)
    planner = Planner(dataset)
    progress = not args.quiet
    ev = evaluate(planner, methods, progress=progress)
    loo = leave_one_subject_out(dataset, methods, progress=progress) if args.loo else None
    robot = None
    if args.robot:
        from dmpbank.evaluation import evaluate_robot

        robot_method = "dmpbank" if "dmpbank" in methods else methods[0]
        robot = evaluate_robot(planner, args.robot, robot_method, progress=progress)
    text = table_text(ev)
    report: dict[str, Any] = {
        "results": [r.as_json() for r in ev.results],
        "seconds": ev.seconds,
    }
    if loo is not None:
        report["loo"] = loo
        text += "\n\n" + _loo_text(loo)
    if robot is not None:
        report["robot"] = robot
        text += "\n\n" + _robot_text(robot)
    print(text, file=sys.stderr if args.json else sys.stdout)
    if out is not None:
        from dmpbank.plotting import write_figures, write_report

        out.mkdir(parents=True, exist_ok=True)
        md = table_markdown(ev)
        (out / "table1.md").write_text(md, encoding="utf-8")
        (out / "table1.csv").write_text(table_csv(ev), encoding="utf-8")
        (out / "evaluation.json").write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
        with (out / "refusals.csv").open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(["method", "task", "subtask", "x", "y", "z", "reason"])
            for r in ev.results:
                for ref in r.refusals:
                    writer.writerow([r.method, r.task, r.subtask, *ref["target"], ref["reason"]])
        figures = write_figures(planner, ev, out)
        extra = [("Leave one subject out", _loo_text(loo))] if loo is not None else []
        if robot is not None:
            extra.append((f"Robot feasibility ({args.robot})", _robot_text(robot)))
        n_ref = sum(r.n_refused for r in ev.results)
        if n_ref:
            reasons = sorted(
                {f"{r.task}/{r.subtask}: {ref['reason']}" for r in ev.results for ref in r.refusals}
            )
            extra.append((f"Refusals ({n_ref}; every target in refusals.csv)", "\n".join(reasons)))
        index = write_report(out, md, figures, extra)
        print(
            f"report: {index} (table1.md, table1.csv, evaluation.json, refusals.csv, "
            f"{len(figures)} figure files)",
            file=sys.stderr,
        )
    if args.json:
        print(json.dumps(report))
    return 0


def register(sub: Any) -> None:
    """Add the ``evaluate`` sub-command."""
    p = sub.add_parser("evaluate", help="Table I on the paper's 990-target grid, and the report")
    p.add_argument("--dataset", metavar="P", help="default: the bundled dataset")
    p.add_argument("--method", default="all", help="paper, dmpbank or all (default)")
    p.add_argument("--json", action="store_true", help="one JSON document on stdout")
    p.add_argument("--out", metavar="DIR", help="write table1.md/.csv, figures and index.html")
    p.add_argument("--loo", action="store_true", help="also leave one subject out")
    p.add_argument(
        "--robot",
        choices=("panda", "iiwa14", "ur5e"),
        help="also check every plan with the robot's IK and limits (slow: minutes)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(handler=run)
