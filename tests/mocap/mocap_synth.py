"""Markers placed by known transforms, for pose and pipeline tests.

The trunk's shoulder frame (origin ``o``, rotation ``R``) moves in the lab; the wrist position
``p`` and the hand (and tool) orientation ``R_h`` are given in the shoulder frame. Markers are put
where the frame definitions of ``docs/mocap.md`` must recover exactly those quantities.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from dmpbank.markers import DEFAULT_MARKER_MAP


@dataclass
class Truth:
    t: np.ndarray  # (n,)
    position_m: np.ndarray  # (n, 3) wrist in the shoulder frame
    hand: Rotation  # n rotations, hand frame relative to the shoulder frame
    tool: Rotation  # n rotations, tool frame relative to the shoulder frame
    markers_m: dict[str, np.ndarray]  # label -> (n, 3), lab frame, metres


def make_truth(n: int = 600, rate_hz: float = 60.0, seed: int = 0, moving: bool = True) -> Truth:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    # Trunk: translating and turning slowly about the vertical, leaning a little.
    o = np.stack(
        [0.3 + 0.05 * np.sin(0.5 * t), 1.0 + 0.03 * t / t[-1], 1.45 + 0.01 * np.cos(t)], axis=1
    )
    yaw = (0.3 * np.sin(0.4 * t) if moving else np.zeros(n)) + 0.7
    lean = 0.1 * np.sin(0.3 * t) if moving else np.zeros(n)
    trunk = Rotation.from_euler("zy", np.stack([yaw, lean], axis=1))
    R = trunk.as_matrix()
    # Wrist in the shoulder frame: a smooth reach and back.
    s = 0.5 - 0.5 * np.cos(2 * np.pi * t / t[-1])
    p = np.stack([0.15 + 0.25 * s, -0.1 + 0.2 * s, -0.3 + 0.25 * s**2], axis=1)
    hand = Rotation.from_euler(
        "xyz",
        np.stack([0.4 * np.sin(2 * np.pi * t / t[-1]), 0.3 * s, -0.5 + 0.6 * s], axis=1),
    )
    tool = hand * Rotation.from_euler("z", rng.uniform(0.2, 0.4))

    def lab(local: np.ndarray) -> np.ndarray:
        return o + np.einsum("nij,nj->ni", R, local)

    def lab_hand(offset: np.ndarray, rot: Rotation) -> np.ndarray:
        return lab(p + rot.apply(np.tile(offset, (n, 1))))

    half_width = 0.028
    m = DEFAULT_MARKER_MAP
    markers = {
        m["acromion_r"]: lab(np.zeros((n, 3))),
        m["acromion_l"]: lab(np.tile([0.0, 0.36, 0.0], (n, 1))),
        m["c7"]: lab(np.tile([-0.07, 0.19, 0.06], (n, 1))),
        m["jugular"]: lab(np.tile([0.11, 0.15, 0.06], (n, 1))),  # y offset: orthogonalised away
        m["epicondyle_lat_r"]: lab(p + np.array([-0.25, -0.03, 0.05])),
        m["epicondyle_med_r"]: lab(p + np.array([-0.25, 0.03, 0.05])),
        m["radial_styloid_r"]: lab_hand(np.array([0.0, half_width, 0.0]), hand),
        m["ulnar_styloid_r"]: lab_hand(np.array([0.0, -half_width, 0.0]), hand),
        m["hand_r"]: lab_hand(np.array([0.08, 0.0, 0.0]), hand),
        m["hammer_grip"]: lab_hand(np.array([0.0, 0.0, 0.0]), tool),
        m["hammer_head"]: lab_hand(np.array([0.3, 0.0, 0.0]), tool),
        m["hammer_flag"]: lab_hand(np.array([0.05, 0.05, 0.0]), tool),
        m["screwdriver_grip"]: lab_hand(np.array([0.0, 0.0, 0.0]), tool),
        m["screwdriver_tip"]: lab_hand(np.array([0.2, 0.0, 0.0]), tool),
        m["screwdriver_flag"]: lab_hand(np.array([0.02, 0.03, 0.0]), tool),
    }
    return Truth(t=t, position_m=p, hand=hand, tool=tool, markers_m=markers)


def truth_points_mm(truth: Truth) -> tuple[np.ndarray, list[str]]:
    labels = list(truth.markers_m)
    pts = np.stack([truth.markers_m[k] for k in labels], axis=1) * 1e3
    return pts, labels
