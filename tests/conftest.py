"""Session fixtures shared across the suite: one small synthetic protocol and its dataset."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def small_demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One subject, one repetition: 27 C3D trials with a manifest (two of them unusable)."""
    from dmpbank.protocol import synthesize

    out = tmp_path_factory.mktemp("demos")
    synthesize(out, n_subjects=1, n_repetitions=1, seed=0, progress=False)
    return out


@pytest.fixture(scope="session")
def small_dataset(small_demos: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The dataset built from :func:`small_demos`."""
    from dmpbank.dataset import build_dataset

    path = tmp_path_factory.mktemp("dataset") / "small.h5"
    build_dataset(small_demos, path, progress=False)
    return path
