"""load_trial, the manifest, and the ``dmpbank residuals`` command on a small demos folder."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
import pytest

from dmpbank import _cli_residuals
from dmpbank.errors import InputError
from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.mocap import TrialRejected, load_trial, read_manifest

from .mocap_c3d_writer import C3DSpec, write_c3d
from .mocap_synth import make_truth, truth_points_mm

NOISE_MM = 0.5


def _write_demos(root: Path, n_per_task: int = 2) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(11)
    rows = []
    k = 0
    for task in ("handling-goods", "hammering"):
        for rep in range(n_per_task + (1 if task == "hammering" else 0)):
            truth = make_truth(n=480, seed=k)
            pts, labels = truth_points_mm(truth)
            pts = pts + rng.normal(0, NOISE_MM, pts.shape)
            pts[100:106, labels.index("RWRU")] = np.nan  # a short gap: filled
            if rep == n_per_task:  # an extra trial with a long gap: rejected
                pts[200:260, labels.index("RSHO")] = np.nan
            name = f"trial_{k:02d}.c3d"
            write_c3d(root / name, C3DSpec(pts, labels, integer=bool(k % 2)))
            rows.append([name, "S1", "M", task, rep, 0.2, 0.0, 0.0, rep])
            k += 1
    with (root / "manifest.csv").open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(
            [
                "file",
                "subject",
                "sex",
                "task",
                "target_id",
                "target_x",
                "target_y",
                "target_z",
                "repetition",
            ]
        )
        writer.writerows(rows)
    return root


@pytest.fixture(scope="module")
def demos(tmp_path_factory) -> Path:
    return _write_demos(tmp_path_factory.mktemp("demos"))


def test_read_manifest(demos):
    rows = read_manifest(demos)
    assert len(rows) == 5
    assert rows[0].path == demos / "trial_00.c3d" and rows[0].task == "handling-goods"
    assert rows[0].target_m == (0.2, 0.0, 0.0)


def test_read_manifest_errors(tmp_path):
    with pytest.raises(InputError, match="no such demos folder"):
        read_manifest(tmp_path / "nope")
    with pytest.raises(InputError, match=r"manifest\.csv"):
        read_manifest(tmp_path)
    (tmp_path / "manifest.csv").write_text("file,subject\nx.c3d,S1\n", encoding="utf-8")
    with pytest.raises(InputError, match="missing column"):
        read_manifest(tmp_path)
    header = "file,subject,sex,task,target_id,target_x,target_y,target_z,repetition\n"
    (tmp_path / "manifest.csv").write_text(header + "x.c3d,S1,M,juggling,0,0,0,0,0\n", "utf-8")
    with pytest.raises(InputError, match=r"manifest.csv:2: unknown task"):
        read_manifest(tmp_path)
    (tmp_path / "manifest.csv").write_text(header + "x.c3d,S1,M,hammering,a,0,0,0,0\n", "utf-8")
    with pytest.raises(InputError, match=r"manifest.csv:2: bad value"):
        read_manifest(tmp_path)


def test_load_trial_filters_and_reports_gaps(demos):
    truth = make_truth(n=480, seed=0)
    pose = load_trial(demos / "trial_00.c3d", "handling-goods")
    assert pose.n_steps == 480 and pose.rate_hz == 60.0 and pose.task == "handling-goods"
    assert [(g.label, g.start_frame, g.n_frames) for g in pose.gaps] == [("RWRU", 100, 6)]
    inner = slice(30, -30)
    # 0.5 mm noise on every marker; the trunk markers' noise tilts the shoulder frame, which
    # moves the wrist (0.3-0.5 m away) by ~1 mm RMS before filtering.
    err = np.sqrt(np.mean((pose.position_m[inner] - truth.position_m[inner]) ** 2))
    assert err < 0.5e-3
    raw = load_trial(demos / "trial_00.c3d", "handling-goods", cutoff_hz=None)
    raw_err = np.sqrt(np.mean((raw.position_m[inner] - truth.position_m[inner]) ** 2))
    assert err < raw_err / 2


def test_load_trial_uses_the_tool_frame_for_hammering(demos):
    pose = load_trial(demos / "trial_02.c3d", "hammering")
    assert pose.orientation_source == "tool"
    np.testing.assert_allclose(np.linalg.norm(pose.quat_wxyz, axis=1), 1.0, atol=1e-12)


def test_load_trial_rejects_long_gap(demos):
    with pytest.raises(TrialRejected, match=r"trial_04.c3d.*'RSHO'.*1.000 s"):
        load_trial(demos / "trial_04.c3d", "hammering")


def test_load_trial_with_a_lab_marker_map(tmp_path):
    truth = make_truth(n=120)
    pts, labels = truth_points_mm(truth)
    renamed = {label: f"LAB_{label}" for label in labels}
    path = write_c3d(tmp_path / "lab.c3d", C3DSpec(pts, [renamed[k] for k in labels]))
    mapping = {role: renamed[label] for role, label in DEFAULT_MARKER_MAP.items()}
    pose = load_trial(path, None, mapping, cutoff_hz=None)
    np.testing.assert_allclose(pose.position_m, truth.position_m, atol=1e-4)
    with pytest.raises(InputError, match="LAB_RSHO"):
        load_trial(path, None)


def _run_cli(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="dmpbank")
    sub = parser.add_subparsers(dest="command")
    _cli_residuals.register(sub)
    args = parser.parse_args(argv)
    return int(args.handler(args))


def test_residuals_command(demos, tmp_path, capsys):
    out = tmp_path / "out"
    assert _run_cli(["residuals", str(demos), "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "handling-goods" in text and "hammering" in text
    assert "rejected 1 trial(s)" in text and "RSHO" in text
    assert text.count("trial_04.c3d") == 1  # named once, with its reason
    png = out / "residuals.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    line = next(ln for ln in text.splitlines() if ln.startswith("handling-goods"))
    assert line.split()[1] == "2"  # trials analysed


def test_residuals_values(demos):
    per_task, rejected = _cli_residuals.run_residuals(demos)
    assert [r.task for r in per_task] == ["handling-goods", "hammering"]
    assert len(rejected) == 1
    for res in per_task:
        # 0.5 mm marker noise, amplified by the shoulder frame's tilt: ~1 mm at the wrist.
        assert np.all((res.at_3hz > 0.3e-3) & (res.at_3hz < 3e-3))
        assert np.all((res.intercept > 0.3e-3) & (res.intercept < 3e-3))
        assert np.all((res.chosen_cutoff_hz > 0.5) & (res.chosen_cutoff_hz < 6.0))


def test_residuals_command_bad_input(tmp_path):
    with pytest.raises(InputError, match="no such demos folder"):
        _run_cli(["residuals", str(tmp_path / "missing")])


def test_residuals_command_with_marker_map(demos, tmp_path, capsys):
    mapping = tmp_path / "lab.toml"
    mapping.write_text(
        "\n".join(f'{role} = "{label}"' for role, label in DEFAULT_MARKER_MAP.items()), "utf-8"
    )
    argv = ["residuals", str(demos), "--marker-map", str(mapping), "--out", str(tmp_path)]
    assert _run_cli(argv) == 0
    assert (tmp_path / "residuals.png").is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text('c7 = "C7"\n', encoding="utf-8")
    with pytest.raises(InputError, match="lacks the role"):
        _run_cli(["residuals", str(demos), "--marker-map", str(bad)])
