"""Session fixtures shared across the suite: one small synthetic protocol and its dataset."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (CI must not depend on luck); a session
# that wants fresh examples runs pytest with --hypothesis-profile=explore.
settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("ci")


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
