"""Figures of the evaluation (matplotlib, Agg): Figs. 3-5 of the paper, success rates, report.

Nothing in the library imports this module; the ``evaluate`` command does.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from dmpbank.evaluation import Evaluation
from dmpbank.evaluation_grid import P0, WORKSPACE_MAX, WORKSPACE_MIN, grid_targets
from dmpbank.planning import Planner

__all__ = ["write_figures", "write_report"]

METHOD_COLOURS = {"paper": "tab:orange", "dmpbank": "tab:blue", "published": "0.6"}


def _save(fig: Figure, out: Path, name: str) -> list[Path]:
    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    fig.savefig(paths[0], dpi=130)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def _box(ax: Any) -> None:
    lo, hi = WORKSPACE_MIN, WORKSPACE_MAX
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(corners[i] != corners[j]) == 1:
                ax.plot(*corners[[i, j]].T, color="0.75", lw=0.7)


def _axes3d(fig: Figure, pos: int | tuple[int, int, int] = 111) -> Any:
    ax = (
        fig.add_subplot(pos, projection="3d")
        if isinstance(pos, int)
        else fig.add_subplot(*pos, projection="3d")
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    return ax


def fig3(planner: Planner, out: Path) -> list[Path]:
    """The handling-goods point clouds (record goals, robot frame) and p0."""
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = _axes3d(fig)
    _box(ax)
    for sub, colour in (("reaching", "tab:blue"), ("moving", "gold"), ("homing", "tab:orange")):
        keys = planner.index("handling-goods", sub).cloud.keys()
        goals = planner.frame.to_robot(keys[:, 3:])
        ax.scatter(*goals.T, s=9, color=colour, label=sub, depthshade=False)
    ax.scatter(*P0, s=60, color="red", label="p0", depthshade=False)
    ax.set_title("Fig. 3: handling-goods dataset (record goals, robot frame)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return _save(fig, out, "fig3_handling_goods")


def fig4(out: Path) -> list[Path]:
    """The 990-target workspace grid and p0."""
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = _axes3d(fig)
    _box(ax)
    g = grid_targets()
    ax.scatter(*g.T, s=3, color="tab:blue", label=f"{len(g)} targets", depthshade=False)
    ax.scatter(*P0, s=60, color="red", label="p0", depthshade=False)
    ax.set_title("Fig. 4: evaluation workspace and p0")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return _save(fig, out, "fig4_workspace")


def _example_plans(planner: Planner, methods: Sequence[str]) -> dict[str, dict[str, Any]]:
    reach = np.array([-0.65, -0.2, 0.35])
    nail = np.array([-0.6, 0.0, 0.2])
    screw = np.array([-0.55, -0.1, 0.25])
    jobs = {
        "A": ("handling-goods", "reaching", reach, None),
        "B": ("handling-goods", "moving", reach, None),
        "C": ("hammering", "hammering", nail, nail),
        "E": ("screwing", "screwing", screw, screw),
    }
    plans: dict[str, dict[str, Any]] = {}
    for panel, (task, sub, target, start) in jobs.items():
        plans[panel] = {m: planner.plan(task, sub, target, start=start, method=m) for m in methods}
    return plans


def fig5(planner: Planner, out: Path, methods: Sequence[str]) -> list[Path]:
    """Fig. 5, one file per panel and combined: A reaching, B pick and place, C hammering
    position, D hammering RPY, E screwing RPY."""
    plans = _example_plans(planner, methods)
    panels = [
        ("A", "reaching: position", "A", "position", ("x", "y", "z"), "m"),
        ("B", "pick and place: position", "B", "position", ("x", "y", "z"), "m"),
        ("C", "hammering: position", "C", "position", ("x", "y", "z"), "m"),
        ("D", "hammering: roll-pitch-yaw", "C", "rpy", ("roll", "pitch", "yaw"), "rad"),
        ("E", "screwing: roll-pitch-yaw", "E", "rpy", ("roll", "pitch", "yaw"), "rad"),
    ]
    paths: list[Path] = []
    styles = {"paper": "--", "dmpbank": "-"}
    colours = ("tab:red", "tab:green", "tab:blue")

    def draw(ax: Any, panel: tuple[str, str, str, str, tuple[str, ...], str]) -> None:
        letter, title, key, field, names, unit = panel
        for m, p in plans[key].items():
            values = getattr(p, field)
            if values is None:
                continue
            for d, (name, colour) in enumerate(zip(names, colours, strict=True)):
                ax.plot(
                    p.t,
                    values[:, d],
                    styles.get(m, "-"),
                    color=colour,
                    lw=1.2,
                    label=f"{name} ({m})",
                )
        ax.set_title(f"{letter}: {title}", fontsize=10)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(unit)
        ax.legend(fontsize=6, ncol=2)

    for panel in panels:
        fig, ax = plt.subplots(figsize=(5.5, 3.4))
        draw(ax, panel)
        fig.tight_layout()
        paths += _save(fig, out, f"fig5{panel[0].lower()}")
    fig, axes = plt.subplots(2, 3, figsize=(15, 7.5))
    for ax, panel in zip(axes.ravel(), panels, strict=False):
        draw(ax, panel)
    axes.ravel()[-1].axis("off")
    fig.suptitle("Fig. 5: planned references (dashed: paper method, solid: dmpbank method)")
    fig.tight_layout()
    paths += _save(fig, out, "fig5")
    return paths


def success_chart(ev: Evaluation, out: Path) -> list[Path]:
    """Success rate per sub-task: the paper's published value, ours for each method."""
    keys: list[tuple[str, str]] = []
    for r in ev.results:
        if (r.task, r.subtask) not in keys:
            keys.append((r.task, r.subtask))
    methods = list(dict.fromkeys(r.method for r in ev.results))
    by = {(r.method, r.task, r.subtask): r for r in ev.results}
    series = [("published", [by[(methods[0], t, s)].paper_success_rate for t, s in keys])]
    series += [(m, [by[(m, t, s)].success_rate for t, s in keys]) for m in methods]
    x = np.arange(len(keys))
    width = 0.8 / len(series)
    fig, ax = plt.subplots(figsize=(13, 4.8))
    for i, (name, values) in enumerate(series):
        heights = [np.nan if v is None else v for v in values]
        label = "paper (published)" if name == "published" else f"{name} (this run)"
        ax.bar(
            x + (i - (len(series) - 1) / 2) * width,
            heights,
            width,
            color=METHOD_COLOURS.get(name, None),
            label=label,
        )
    ax.set_xticks(x, [f"{t}\n{s}" for t, s in keys], rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("success rate [%]")
    ax.set_ylim(0, 118)
    ax.axhline(99, color="0.3", lw=0.6, ls=":")
    ax.set_title(f"Success rate per sub-task on {ev.n_targets} targets")
    ax.legend(fontsize=8, loc="upper center", ncol=len(series))
    fig.tight_layout()
    return _save(fig, out, "success_rates")


def write_figures(planner: Planner, ev: Evaluation, out: Path) -> list[Path]:
    """All figures into ``out`` (PNG and PDF)."""
    out.mkdir(parents=True, exist_ok=True)
    methods = list(dict.fromkeys(r.method for r in ev.results))
    paths = fig3(planner, out) + fig4(out) + fig5(planner, out, methods) + success_chart(ev, out)
    return paths


def write_report(
    out: Path,
    table_md: str,
    figures: Sequence[Path],
    extra_sections: Sequence[tuple[str, str]] = (),
) -> Path:
    """A self-contained ``index.html``: the table and every PNG figure embedded (no network)."""
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>dmpbank evaluation</title>",
        "<style>body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
        "padding:2px 6px;text-align:right}img{max-width:100%}pre{font-size:12px}</style>",
        "</head><body><h1>dmpbank: Table I and figures</h1>",
        _markdown_table_to_html(table_md),
    ]
    for title, body in extra_sections:
        parts.append(f"<h2>{html.escape(title)}</h2><pre>{html.escape(body)}</pre>")
    for fig in figures:
        if fig.suffix != ".png":
            continue
        data = base64.b64encode(fig.read_bytes()).decode("ascii")
        parts.append(
            f"<h2>{html.escape(fig.stem)}</h2><img alt='{html.escape(fig.stem)}' "
            f"src='data:image/png;base64,{data}'>"
        )
    parts.append("</body></html>")
    path = out / "index.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def _markdown_table_to_html(md: str) -> str:
    rows = [line for line in md.splitlines() if line.startswith("|")]
    other = [line for line in md.splitlines() if line and not line.startswith("|")]
    if not rows:
        return f"<pre>{html.escape(md)}</pre>"
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows if not set(r) <= set("|-")]
    head, body = cells[0], cells[1:]
    out = ["<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in head) + "</tr>"]
    for r in body:
        out.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>")
    out.append("</table>")
    out += [f"<p>{html.escape(o)}</p>" for o in other]
    return "\n".join(out)
