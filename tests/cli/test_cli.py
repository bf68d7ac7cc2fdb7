"""The command line: outputs, and every error path (exit 2, one line, no traceback)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dmpbank.cli import main


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_writes_csv_and_json(small_dataset: Path, tmp_path: Path, capsys) -> None:
    out_csv = tmp_path / "plan.csv"
    code, _, err = _run(
        capsys,
        "plan",
        "handling-goods",
        "moving",
        "--target",
        "-0.6",
        "0.1",
        "0.3",
        "--dataset",
        str(small_dataset),
        "-o",
        str(out_csv),
    )
    assert code == 0, err
    rows = list(csv.reader(out_csv.open()))
    assert rows[0] == ["t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"]
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_allclose(data[0, 1:4], [-0.5, 0.2, 0.15], atol=1e-9)
    assert np.linalg.norm(data[-1, 1:4] - [-0.6, 0.1, 0.3]) < 0.015
    out_json = tmp_path / "hammer.json"
    code, _, err = _run(
        capsys,
        "plan",
        "hammering",
        "hammering",
        "--target",
        "-0.6",
        "0",
        "0.2",
        "--start",
        "-0.6",
        "0",
        "0.2",
        "--dataset",
        str(small_dataset),
        "--method",
        "paper",
        "-o",
        str(out_json),
    )
    assert code == 0, err
    doc = json.loads(out_json.read_text())
    assert doc["task"] == "hammering" and doc["method"] == "paper"
    assert len(doc["quaternion"]) == len(doc["t"]) and "source_file" in doc["record"]
    code, out, _ = _run(
        capsys,
        "plan",
        "screwing",
        "screwing",
        "--target",
        "-0.6",
        "0",
        "0.2",
        "--dataset",
        str(small_dataset),
    )
    assert code == 0 and "screwing/screwing" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["plan", "juggling", "x", "--target", "0", "0", "0"], "valid tasks: handling-goods"),
        (["plan", "hammering", "moving", "--target", "0", "0", "0"], "valid sub-tasks:"),
        (["plan", "hammering", "hammering", "--target", "nan", "0", "0"], "finite"),
        (["plan", "hammering", "hammering", "--target", "a", "0", "0"], "three numbers"),
        (["plan", "handling-goods", "moving", "--target", "0", "0", "0.2"], "only inside"),
        (
            ["plan", "handling-goods", "moving", "--target", "-0.6", "0", "0.2", "--method", "x"],
            "valid methods",
        ),
        (
            ["plan", "handling-goods", "moving", "--target", "-0.6", "0", "0.2", "-o", "a.txt"],
            "unknown output format",
        ),
    ],
)
def test_plan_errors_exit_2_with_one_line(small_dataset: Path, capsys, args, message) -> None:
    code, _, err = _run(capsys, *args, "--dataset", str(small_dataset))
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_dataset_and_demos(tmp_path: Path, capsys) -> None:
    code, _, err = _run(
        capsys,
        "plan",
        "handling-goods",
        "moving",
        "--target",
        "-0.6",
        "0",
        "0.2",
        "--dataset",
        str(tmp_path / "none.h5"),
    )
    assert code == 2 and "no dataset at" in err
    code, _, err = _run(capsys, "build", str(tmp_path / "nowhere"), "-o", str(tmp_path / "x.h5"))
    assert code == 2 and "not a folder" in err
    code, _, err = _run(capsys, "evaluate", "--dataset", str(tmp_path / "none.h5"))
    assert code == 2 and "no dataset at" in err


def test_no_traceback_in_a_real_process(tmp_path: Path) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "dmpbank.cli",
            "plan",
            "handling-goods",
            "moving",
            "--target",
            "inf",
            "0",
            "0",
            "--dataset",
            str(tmp_path / "missing.h5"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.startswith("dmpbank: error:")


def test_evaluate_json_and_report(small_dataset: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "report"
    code, stdout, err = _run(
        capsys,
        "evaluate",
        "--dataset",
        str(small_dataset),
        "--json",
        "--out",
        str(out),
        "--loo",
        "--quiet",
    )
    assert code == 0, err
    doc = json.loads(stdout)  # exactly one JSON document on stdout
    assert set(doc) == {"results", "seconds", "loo"}
    assert len(doc["results"]) == 26 and set(doc["seconds"]) == {"paper", "dmpbank"}
    keys = {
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
    }
    for r in doc["results"]:
        assert keys <= set(r) and r["n_targets"] == 990
        assert 0 <= r["success_rate"] <= 100
        if r["method"] == "dmpbank":
            assert r["n_outside_workspace"] == 0  # never leaves the workspace
    assert "Table I" in err
    for name in (
        "table1.md",
        "table1.csv",
        "index.html",
        "refusals.csv",
        "fig3_handling_goods.png",
        "fig4_workspace.png",
        "fig5.png",
        "fig5a.pdf",
        "fig5e.png",
        "success_rates.png",
    ):
        assert (out / name).is_file() and (out / name).stat().st_size > 1000, name
    import matplotlib.image as mpimg

    for png in out.glob("*.png"):
        img = mpimg.imread(png)
        assert img.std() > 0.01, f"{png.name} looks blank"
    assert "data:image/png;base64," in (out / "index.html").read_text()


def test_plan_with_a_robot_exports_joints(small_dataset: Path, tmp_path: Path, capsys) -> None:
    import yaml

    out = tmp_path / "p.yaml"
    code, _, err = _run(
        capsys,
        "plan",
        "handling-goods",
        "moving",
        "--target",
        "-0.6",
        "0.1",
        "0.3",
        "--dataset",
        str(small_dataset),
        "--robot",
        "ur5e",
        "-o",
        str(out),
    )
    assert code == 0, err
    doc = yaml.safe_load(out.read_text())
    jt = doc["joint_trajectory"]
    assert jt["joint_names"][0] == "shoulder_pan_joint" and len(jt["joint_names"]) == 6
    assert len(jt["points"]) == len(doc["path"]["poses"])
    out_csv = tmp_path / "p.csv"
    code, _, err = _run(
        capsys,
        "plan",
        "handling-goods",
        "moving",
        "--target",
        "-0.6",
        "0.1",
        "0.3",
        "--dataset",
        str(small_dataset),
        "--robot",
        "panda",
        "-o",
        str(out_csv),
    )
    assert code == 0, err
    header = out_csv.read_text().splitlines()[0].split(",")
    assert "panda_joint7" in header and "panda_joint7_vel" in header


def test_robot_that_cannot_follow_is_a_clear_error(small_dataset: Path, capsys) -> None:
    # human-speed screwing turns the wrist faster than the Panda's joints allow
    code, _, err = _run(
        capsys,
        "plan",
        "screwing",
        "screwing",
        "--target",
        "-0.6",
        "0.1",
        "0.3",
        "--dataset",
        str(small_dataset),
        "--robot",
        "panda",
    )
    assert code == 2 and "cannot follow" in err and "waypoint" in err


def test_evaluate_robot_on_a_few_targets(small_dataset: Path) -> None:
    from dmpbank.dataset import load_dataset
    from dmpbank.evaluation import evaluate_robot
    from dmpbank.planning import Planner

    targets = np.array([[-0.6, 0.0, 0.25], [-0.55, -0.2, 0.1], [-0.65, 0.3, 0.45]])
    rows = evaluate_robot(
        Planner(load_dataset(small_dataset)), "iiwa14", targets=targets, progress=False
    )
    assert len(rows) == 13
    for r in rows:
        assert r["n_targets"] == 3 and 0 <= r["n_feasible"] <= 3
        assert r["n_feasible"] == 3 or r["reasons"]
