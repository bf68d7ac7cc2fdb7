"""Table I as text, Markdown and CSV, with the paper's published value beside each of ours."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence

from dmpbank.evaluation._evaluate import Evaluation, SubtaskResult

__all__ = ["table_csv", "table_markdown", "table_text"]


def _rows(ev: Evaluation) -> list[tuple[str, str, dict[str, SubtaskResult]]]:
    by_key: dict[tuple[str, str], dict[str, SubtaskResult]] = {}
    for r in ev.results:
        by_key.setdefault((r.task, r.subtask), {})[r.method] = r
    return [(task, sub, methods) for (task, sub), methods in by_key.items()]


def _methods(ev: Evaluation) -> list[str]:
    seen: list[str] = []
    for r in ev.results:
        if r.method not in seen:
            seen.append(r.method)
    return seen


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def table_text(ev: Evaluation) -> str:
    """Fixed-width Table I for a terminal."""
    methods = _methods(ev)
    head = f"{'task':15s} {'sub-task':22s} {'paper (pub.)':>12s}"
    for m in methods:
        head += f" {m:>9s} {'out':>4s} {'miss':>4s} {'ref':>4s}"
    if "dmpbank" in methods:
        head += f" {'dev mm':>7s} {'p90':>6s} {'flat':>4s}"
    lines = [f"Table I: success rate (%) on {ev.n_targets} targets", head, "-" * len(head)]
    for task, sub, by in _rows(ev):
        first = next(iter(by.values()))
        line = f"{task:15s} {sub:22s} {_pct(first.paper_success_rate):>12s}"
        for m in methods:
            r = by[m]
            line += (
                f" {r.success_rate:9.2f} {r.n_outside_workspace:4d} {r.n_goal_missed:4d}"
                f" {r.n_refused:4d}"
            )
        if "dmpbank" in methods:
            r = by["dmpbank"]
            dev, p90, flat = r.shape_deviation_mm, r.shape_deviation_p90_mm, r.n_constrained
            line += f" {'-' if dev is None else f'{dev:.2f}':>7s}"
            line += f" {'-' if p90 is None else f'{p90:.2f}':>6s}"
            line += f" {'-' if flat is None else str(flat):>4s}"
        lines.append(line)
    lines.append(
        "out: trajectories leaving the workspace; miss: second criterion failed; ref: refused; "
        "dev, p90: median and 90th percentile RMS deviation from the chosen record's "
        "unconstrained robust plan; flat: plans flattened to stay inside"
    )
    lines.append(
        "time to plan and judge: " + ", ".join(f"{m} {s:.2f} s" for m, s in ev.seconds.items())
    )
    return "\n".join(lines)


def table_markdown(ev: Evaluation) -> str:
    """Table I as a Markdown table."""
    methods = _methods(ev)
    cols = ["task", "sub-task", "paper (published)"]
    for m in methods:
        cols += [f"{m} %", f"{m} outside", f"{m} missed", f"{m} refused"]
    if "dmpbank" in methods:
        cols += ["dmpbank shape dev. median (mm)", "p90 (mm)", "flattened"]
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for task, sub, by in _rows(ev):
        first = next(iter(by.values()))
        cells = [task, sub, _pct(first.paper_success_rate)]
        for m in methods:
            r = by[m]
            cells += [
                f"{r.success_rate:.2f}",
                str(r.n_outside_workspace),
                str(r.n_goal_missed),
                str(r.n_refused),
            ]
        if "dmpbank" in methods:
            r = by["dmpbank"]
            for value in (r.shape_deviation_mm, r.shape_deviation_p90_mm):
                cells.append("-" if value is None else f"{value:.2f}")
            cells.append("-" if r.n_constrained is None else str(r.n_constrained))
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    out.append(
        f"{ev.n_targets} targets per sub-task. Time to plan and judge all sub-tasks: "
        + ", ".join(f"{m} {s:.2f} s" for m, s in ev.seconds.items())
        + "."
    )
    return "\n".join(out) + "\n"


def table_csv(ev: Evaluation, methods: Sequence[str] | None = None) -> str:
    """One row per method and sub-task, with the INTERFACES JSON fields as columns."""
    buf = io.StringIO()
    fields = [
        "method",
        "task",
        "subtask",
        "n_targets",
        "n_success",
        "success_rate",
        "n_outside_workspace",
        "n_goal_missed",
        "n_refused",
        "shape_deviation_mm",
        "paper_success_rate",
    ]
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for r in ev.results:
        if methods is None or r.method in methods:
            row = r.as_json()
            writer.writerow({k: ("" if row[k] is None else row[k]) for k in fields})
    return buf.getvalue()
