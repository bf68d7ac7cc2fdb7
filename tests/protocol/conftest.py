"""Fixtures: the simulated default protocol, and trials measured back from their markers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.signal import butter, sosfiltfilt
from scipy.spatial.transform import Rotation

from dmpbank.markers import DEFAULT_MARKER_MAP
from dmpbank.protocol import Protocol, SynthesisResult, Trial, default_protocol, simulate_trial
from dmpbank.protocol import synthesize as synthesize_protocol

ROLES = list(DEFAULT_MARKER_MAP)


@dataclass
class Measured:
    """A trial's markers brought back to the shoulder frame with the trial's known transform,
    gaps interpolated linearly and low-passed like the pipeline does (3 Hz, zero lag)."""

    trial: Trial
    t: NDArray[np.float64]
    markers_m: NDArray[np.float64]  # (n, n_markers, 3), shoulder frame
    wrist_m: NDArray[np.float64]  # (n, 3), filtered
    hand: Rotation  # (n,), from styloids and hand marker, filtered

    def speed(self) -> NDArray[np.float64]:
        return np.linalg.norm(np.gradient(self.wrist_m, self.t, axis=0), axis=1)

    def marker(self, role: str) -> NDArray[np.float64]:
        return self.markers_m[:, ROLES.index(role)]


def low_pass(x: NDArray[np.float64], rate_hz: float, cutoff_hz: float = 3.0) -> NDArray[np.float64]:
    sos = butter(2, cutoff_hz / (np.sqrt(2) - 1) ** 0.25, fs=rate_hz, output="sos")
    return np.asarray(sosfiltfilt(sos, x, axis=0))


def measure(trial: Trial) -> Measured:
    rot = Rotation.from_matrix(trial.lab_rotation)
    pts = trial.points_mm.reshape(-1, 3) / 1000.0 - trial.lab_translation_m
    markers = rot.inv().apply(pts).reshape(trial.points_mm.shape)
    idx = np.arange(trial.n_frames)
    for j in range(markers.shape[1]):
        bad = np.isnan(markers[:, j, 0])
        for k in range(3):
            if bad.any():
                markers[bad, j, k] = np.interp(idx[bad], idx[~bad], markers[~bad, j, k])
    m = {r: markers[:, ROLES.index(r)] for r in ROLES}
    wrist = low_pass(0.5 * (m["radial_styloid_r"] + m["ulnar_styloid_r"]), trial.rate_hz)
    e2 = m["radial_styloid_r"] - m["ulnar_styloid_r"]
    e1 = m["hand_r"] - 0.5 * (m["radial_styloid_r"] + m["ulnar_styloid_r"])
    e2 = low_pass(e2, trial.rate_hz)
    e1 = low_pass(e1, trial.rate_hz)
    e2 /= np.linalg.norm(e2, axis=1, keepdims=True)
    e1 -= np.sum(e1 * e2, axis=1, keepdims=True) * e2
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    hand = Rotation.from_matrix(np.stack([e1, e2, np.cross(e1, e2)], axis=2))
    return Measured(trial, trial.t, markers, wrist, hand)


@pytest.fixture(scope="session")
def protocol() -> Protocol:
    return default_protocol()


@pytest.fixture(scope="session")
def all_trials(protocol: Protocol) -> list[Trial]:
    """Every trial of the default protocol (432), simulated in memory."""
    return [
        simulate_trial(protocol, si, task, target.id, rep)
        for si in range(len(protocol.subjects))
        for task in protocol.tasks
        for target in protocol.targets
        for rep in range(1, protocol.n_repetitions + 1)
    ]


@pytest.fixture(scope="session")
def measured(all_trials: list[Trial]) -> list[Measured]:
    """The trials the pipeline keeps (no gap longer than 0.2 s), measured."""
    return [measure(trial) for trial in all_trials if trial.reject_reason is None]


@pytest.fixture(scope="session")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> SynthesisResult:
    """Two subjects, one repetition (54 files): both storage formats."""
    out: Path = tmp_path_factory.mktemp("synth")
    return synthesize_protocol(out, n_subjects=2, n_repetitions=1, seed=0, progress=False)
