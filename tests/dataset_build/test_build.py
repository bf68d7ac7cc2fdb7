"""dmpbank build: pipeline -> records, skips reported, determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dmpbank.dataset import build_dataset, load_dataset, verify_dataset
from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS


def test_build_reports_records_and_every_skip(small_demos: Path, tmp_path: Path) -> None:
    report = build_dataset(small_demos, tmp_path / "a.h5", progress=False)
    assert report.n_trials == 27
    trials = [s for s in report.skipped if s.subtask is None]
    # the recorder made exactly these trials unusable (a long gap in a pose marker)
    assert sorted(s.file for s in trials) == [
        "S01/S01_hammering_t5_r1.c3d",
        "S01/S01_screwing_t1_r1.c3d",
    ]
    assert all("longer than the 0.2 s" in s.reason for s in trials)
    text = report.format()
    for s in trials:
        assert s.file in text
    expected = {"handling-goods": 9, "hammering": 8, "screwing": 8}
    for task, subs in SUBTASKS.items():
        for sub in subs:
            assert report.n_records[(task, sub)] == expected[task], (task, sub)
    assert verify_dataset(tmp_path / "a.h5").ok


def test_rebuild_gives_identical_parameters(
    small_demos: Path, small_dataset: Path, tmp_path: Path
) -> None:
    again = build_dataset(small_demos, tmp_path / "b.h5", progress=False, jobs=2)
    first, second = load_dataset(small_dataset), load_dataset(tmp_path / "b.h5")
    assert again.content_sha256 == first.content_sha256 == second.content_sha256
    for key, cloud in first.clouds.items():
        other = second.clouds[key]
        for variant, records in cloud.dmps.items():
            for a, b in zip(records, other.dmps[variant], strict=True):
                np.testing.assert_array_equal(a["weights"], b["weights"])


def test_records_hold_what_the_planner_needs(small_dataset: Path) -> None:
    ds = load_dataset(small_dataset)
    reach = ds.cloud("handling-goods", "reaching")
    assert reach.keys().shape == (reach.n_records, 6)
    np.testing.assert_allclose(reach.keys()[:, :3], reach.table["start"])
    assert np.all(np.asarray(reach.table["amplitude"]) > 0.1)  # reaches are tens of cm
    ham = ds.cloud("hammering", "hammering")
    # the strike point lies near the trial's target (the nail), below the anchor
    err = np.linalg.norm(ham.keys() - np.asarray(ham.table["target"], dtype=float), axis=1)
    assert np.median(err) < 0.02
    anchors = np.array([d["anchor"] for d in ham.dmps["position"]])
    assert np.all(anchors[:, 2] > ham.keys()[:, 2])
    assert set(str(s) for s in reach.table["segment_source"]) == {"events"}
    assert all(len(str(h)) == 64 for h in reach.table["source_sha256"])


def test_bad_demos_folders(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="manifest"):
        build_dataset(tmp_path, tmp_path / "x.h5", progress=False)
    assert not (tmp_path / "x.h5").exists()


def test_bundled_dataset_matches_a_fresh_build_of_its_first_subject(tmp_path: Path) -> None:
    """The bundled file is what the current code builds (a stale one fails here), to rounding."""
    from dmpbank.dataset import default_dataset_path
    from dmpbank.protocol import synthesize

    demos = tmp_path / "demos"
    synthesize(demos, n_subjects=1, n_repetitions=2, seed=0, progress=False)
    build_dataset(demos, tmp_path / "s01.h5", progress=False)
    fresh, bundled = load_dataset(tmp_path / "s01.h5"), load_dataset(default_dataset_path())
    for key, cloud in fresh.clouds.items():
        other = bundled.clouds[key]
        by_hash = {h: i for i, h in enumerate(other.table["source_sha256"])}
        for i, digest in enumerate(cloud.table["source_sha256"]):
            j = by_hash[digest]  # the same C3D file (the recorder is deterministic)
            for variant, records in cloud.dmps.items():
                theirs = other.dmps[variant][j]
                assert records[i].keys() == theirs.keys(), (key, variant)
                for field_name, value in records[i].items():  # weights and fit errors alike
                    what = f"{key} {variant} {field_name}"
                    if np.asarray(value).dtype.kind == "f":
                        # to rounding: another CPU's BLAS kernels may order sums differently
                        np.testing.assert_allclose(
                            value, theirs[field_name], rtol=1e-9, atol=1e-15, err_msg=what
                        )
                    else:
                        np.testing.assert_array_equal(value, theirs[field_name], err_msg=what)
