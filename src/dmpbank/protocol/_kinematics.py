"""Simulated human kinematics of one trial, down to the markers.

Everything is generated in the subject's shoulder frame (origin at the right acromion marker,
x forward, y to the left, z up; metres) and mapped to the laboratory frame at the end. The
hand is one rigid segment carrying both styloids and the hand marker; a held tool is rigid in
the hand; the trunk is still during a trial.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation
from scipy.special import betainc

from dmpbank.errors import InputError
from dmpbank.markers import BODY_ROLES, DEFAULT_MARKER_MAP, TOOL_ROLES
from dmpbank.protocol._protocol import GLENOHUMERAL_OFFSET_M, Anthropometry, Protocol
from dmpbank.tasks import SUBTASKS, TASKS

__all__ = ["Trial", "simulate_trial", "trial_seed"]

FloatArray = NDArray[np.float64]

#: Probability that a trial has no rests between its sub-tasks.
P_NO_REST = 0.15
#: Probability of a long (> 0.2 s) gap in a marker the pose needs.
P_LONG_GAP = 0.03
#: Marker noise, millimetres (standard deviation per coordinate).
NOISE_MM = 0.5
#: Markers a long gap can hit (the pose needs them).
_POSE_ROLES = ("radial_styloid_r", "ulnar_styloid_r", "hand_r", "acromion_r", "acromion_l")

#: Tool markers in the hand frame (columns e1 = wrist -> 3rd metacarpal, e2 = ulnar -> radial
#: styloid, e3 = e1 x e2, dorsal for the right hand), metres from the wrist centre.
_PALM = np.array([0.07, 0.0, -0.03])
_HANDLE = np.array([0.3, 0.95, 0.0]) / np.linalg.norm([0.3, 0.95, 0.0])
_TOOL_IN_HAND: dict[str, FloatArray] = {
    "hammer_grip": _PALM - 0.08 * _HANDLE,
    "hammer_head": _PALM + 0.22 * _HANDLE,
    "hammer_flag": _PALM + 0.22 * _HANDLE + np.array([0.045, 0.0, 0.0]),
    # the screwdriver's axis is the hand's e1 axis through the wrist centre
    "screwdriver_grip": np.array([0.11, 0.0, 0.0]),
    "screwdriver_tip": np.array([0.27, 0.0, 0.0]),
    "screwdriver_flag": np.array([0.14, 0.045, 0.0]),
}


@dataclass
class Trial:
    """One simulated trial: markers, events and the ground truth behind them.

    Attributes
    ----------
    subject_index, task, target_id, repetition
        Which trial (``repetition`` counts from 1).
    rate_hz : float
    labels : tuple of str
        C3D point labels, in the order of :data:`dmpbank.markers.DEFAULT_MARKER_MAP`.
    points_mm : ndarray, shape (n_frames, n_markers, 3)
        Laboratory-frame marker positions, millimetres, NaN in gaps.
    events : list of (str, float)
        ``(label, time_s)`` with ``<subtask>-start`` / ``<subtask>-end``, chronological.
    segments : list of (str, int, int)
        ``(subtask, start_index, end_index)``, the ground truth.
    target_m : ndarray, shape (3,)
        The trial's target in the shoulder frame (the nominal target moved by the stance).
    wrist_m : ndarray, shape (n_frames, 3)
        Noise-free wrist centre in the shoulder frame.
    hand_rotation : ndarray, shape (n_frames, 3, 3)
        Noise-free hand orientation (columns e1, e2, e3) in the shoulder frame.
    lab_rotation : ndarray, shape (3, 3)
        Shoulder frame -> laboratory frame rotation (``p_lab = R p + t``).
    lab_translation_m : ndarray, shape (3,)
    has_rests : bool
    gaps : list of (str, int, int)
        ``(label, start_index, n_frames)`` of every gap written.
    reject_reason : str or None
        Set when a gap longer than 0.2 s hits a marker the pose needs.
    details : dict
        Task-specific ground truth (strike count and frequency, screwing cycles, ...).
    """

    subject_index: int
    task: str
    target_id: int
    repetition: int
    rate_hz: float
    labels: tuple[str, ...]
    points_mm: FloatArray
    events: list[tuple[str, float]]
    segments: list[tuple[str, int, int]]
    target_m: FloatArray
    wrist_m: FloatArray
    hand_rotation: FloatArray
    lab_rotation: FloatArray
    lab_translation_m: FloatArray
    has_rests: bool
    gaps: list[tuple[str, int, int]] = field(default_factory=list)
    reject_reason: str | None = None
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.points_mm.shape[0])

    @property
    def t(self) -> FloatArray:
        """Frame times from the first frame, seconds, shape (n_frames,)."""
        return np.arange(self.n_frames) / self.rate_hz


def trial_seed(
    seed: int, subject_index: int, task: str, target_id: int, repetition: int
) -> np.random.SeedSequence:
    """The random stream of one trial; independent of how many trials a run synthesizes."""
    key = [seed, 2, subject_index, TASKS.index(task), target_id, repetition]
    return np.random.SeedSequence(key)


# --------------------------------------------------------------------------------------------
# small geometry helpers


def _unit(v: FloatArray) -> FloatArray:
    return np.asarray(v / np.linalg.norm(v, axis=-1, keepdims=True), dtype=float)


def _rz(angle_rad: float) -> Rotation:
    return Rotation.from_euler("z", angle_rad)


_NEUTRAL = Rotation.from_euler("x", np.pi / 2)  # thumb up, palm facing the midline


class _Timeline:
    """Accumulates wrist positions and hand orientations (quaternions) frame by frame."""

    def __init__(self, position_m: FloatArray, rotation: Rotation) -> None:
        self.positions: list[FloatArray] = [np.asarray(position_m, dtype=float)[None]]
        self.quats: list[FloatArray] = [rotation.as_quat()[None]]
        self.n = 1
        self.segments: list[tuple[str, int, int]] = []

    @property
    def position(self) -> FloatArray:
        return self.positions[-1][-1]

    @property
    def rotation(self) -> Rotation:
        return Rotation.from_quat(self.quats[-1][-1])

    def hold(self, n_frames: int) -> None:
        if n_frames <= 0:
            return
        self.positions.append(np.repeat(self.positions[-1][-1:], n_frames, axis=0))
        self.quats.append(np.repeat(self.quats[-1][-1:], n_frames, axis=0))
        self.n += n_frames

    def append(self, subtask: str, position_m: FloatArray, rotation: Rotation) -> None:
        """Append a sub-task sampled at frames 0..n; frame 0 repeats the current state."""
        n = len(position_m) - 1
        start = self.n - 1
        self.positions.append(position_m[1:])
        self.quats.append(rotation[1:].as_quat())
        self.n += n
        self.segments.append((subtask, start, start + n))

    def arrays(self) -> tuple[FloatArray, Rotation]:
        return np.concatenate(self.positions), Rotation.from_quat(np.concatenate(self.quats))


# --------------------------------------------------------------------------------------------
# movement models


@dataclass(frozen=True)
class _Shape:
    """Random shape parameters of one discrete movement."""

    a: float  # rate exponent at the start
    b: float  # rate exponent at the end
    bow_angle_rad: float  # direction of the bow around the chord (0 = up)
    bow: float  # bow depth / distance
    lift_m: float  # clearance above the goal for pick and place (0 = none)
    time_factor: float  # individual speed

    @classmethod
    def draw(cls, rng: np.random.Generator, lift_m: float = 0.0) -> _Shape:
        a = rng.uniform(1.9, 2.4)
        peak = rng.uniform(0.43, 0.53)
        return cls(
            a=a,
            b=a * (1 - peak) / peak,
            bow_angle_rad=rng.normal(0.0, 0.6),
            bow=rng.uniform(0.03, 0.07),
            lift_m=lift_m,
            time_factor=float(np.exp(rng.normal(0.0, 0.07))),
        )

    def phase(self, tau: FloatArray) -> FloatArray:
        """A smooth 0 -> 1 phase whose rate ``tau^a (1 - tau)^b`` is a bell.

        The rate peaks at ``a / (a + b)`` (43-53% of the movement); ``a = b = 2`` is the
        minimum-jerk profile. The phase is the regularised incomplete beta function.
        """
        return np.asarray(betainc(self.a + 1, self.b + 1, tau), dtype=float)

    def path(self, p0: FloatArray, p1: FloatArray, tau: FloatArray) -> FloatArray:
        """Slightly curved path from p0 to p1 at normalised times tau, shape (len(tau), 3).

        A bow of 3-7% of the distance (hand paths are gently curved, mostly upwards). For pick
        and place (``lift_m > 0``) the height leads the horizontal progress,
        ``z = z0 + dz (1 - (1 - q)^3) + L q^2 (1 - q) 27/4``, with ``L`` such that the load
        rises ``lift_m`` above the goal before it is lowered onto it from above.
        """
        q = self.phase(tau)
        chord = p1 - p0
        dist = float(np.linalg.norm(chord))
        c = chord / max(dist, 1e-9)
        up = np.array([0.0, 0.0, 1.0]) - c[2] * c
        norm_up = float(np.linalg.norm(up))
        up = up / norm_up if norm_up > 1e-6 else np.array([0.0, 1.0, 0.0])
        side = np.cross(c, up)
        bow_dir = np.cos(self.bow_angle_rad) * up + np.sin(self.bow_angle_rad) * side
        if self.lift_m > 0:
            bow_dir = np.array([bow_dir[0], bow_dir[1], 0.0])
        path = p0 + np.outer(q, chord) + np.outer(self.bow * dist * 4 * q * (1 - q), bow_dir)
        if self.lift_m > 0:
            dz = chord[2]
            lead = dz * (1 - (1 - q) ** 3)
            bump = 6.75 * q**2 * (1 - q)
            lo, hi = 0.0, 2.0
            for _ in range(40):  # the bump height that lifts the load lift_m above the goal
                mid = 0.5 * (lo + hi)
                if np.max(lead + mid * bump) - dz > self.lift_m:
                    hi = mid
                else:
                    lo = mid
            path[:, 2] = p0[2] + lead + hi * bump
        return np.asarray(path, dtype=float)


def _discrete(
    p0: FloatArray,
    p1: FloatArray,
    r0: Rotation,
    r1: Rotation,
    rate_hz: float,
    rng: np.random.Generator,
    lift_m: float = 0.0,
    slowness: float = 1.0,
) -> tuple[FloatArray, Rotation]:
    """A discrete sub-task sampled at frames 0..n: bell-shaped speed, 0.65-1.45 s.

    The duration follows the distance (Fitts-like, ``0.55 + 0.8 d`` s, with an individual
    factor) and is then kept where the peak wrist speed lies in 0.6-1.35 m/s.
    """
    shape = _Shape.draw(rng, lift_m)
    fine = np.linspace(0.0, 1.0, 401)
    peak_unit = float(
        np.max(np.linalg.norm(np.diff(shape.path(p0, p1, fine), axis=0), axis=1)) * (len(fine) - 1)
    )
    dist = float(np.linalg.norm(p1 - p0))
    preferred = (0.55 + 0.8 * dist) * slowness * shape.time_factor
    lo = max(0.65, peak_unit / 1.35)
    hi = min(1.45, peak_unit / 0.6)
    duration = float(np.clip(preferred, lo, max(lo, hi)))
    n = max(round(duration * rate_hz), 2)
    tau = np.arange(n + 1) / n
    path = shape.path(p0, p1, tau)
    rotvec = (r0.inv() * r1).as_rotvec()
    rot = r0 * Rotation.from_rotvec(shape.phase(tau)[:, None] * rotvec[None])
    return path, rot


def _hammering(
    nail_m: FloatArray,
    work_rotation: Rotation,
    amplitude_m: float,
    back_m: float,
    side_m: float,
    pitch_rad: float,
    n_strikes: int,
    rate_hz: float,
    rng: np.random.Generator,
) -> tuple[FloatArray, Rotation, dict[str, Any]]:
    """Rhythmic strikes: a quicker down-swing to the nail, a slower lift, top to top.

    In cycle k the wrist height above the nail is ``A (1 + cos(2 pi phi)) / 2`` with the
    warped phase ``phi = u + eps sin(2 pi u) / (2 pi)`` (u in [0, 1) the cycle's time, eps the
    down-swing's haste) and ``A = A_k`` on the way down, ``A_{k+1}`` on the way up: zero
    velocity at the tops and at the impact, little energy above the strike frequency (the
    paper's 3 Hz filter leaves hammering a residual of only ~0.6 mm). x and y follow the height
    with smaller amplitudes (the swing arcs back and slightly sideways), and the hand pitches
    about the shoulder frame's y axis in phase with the height.
    """
    frequency = rng.uniform(1.5, 2.2)
    n = round(n_strikes / frequency * rate_hz)
    frequency = n_strikes * rate_hz / n
    u = np.arange(n + 1) / n * n_strikes
    k = np.minimum(np.floor(u).astype(int), n_strikes - 1)
    frac = u - k
    haste = rng.uniform(0.15, 0.35)
    phi = frac + haste * np.sin(2 * np.pi * frac) / (2 * np.pi)
    tops = amplitude_m * (1 + rng.uniform(-0.08, 0.08, n_strikes + 1))
    tops[0] = tops[-1] = amplitude_m
    depth = 0.0008 * np.arange(n_strikes)  # the nail goes in a little with every strike
    shape = 0.5 * (1 + np.cos(2 * np.pi * phi))
    w = np.where(phi < 0.5, tops[k], tops[k + 1]) * shape
    rel = w / amplitude_m
    loop = np.sin(2 * np.pi * u) * (1 - np.cos(2 * np.pi * u)) / 2
    pos = np.empty((n + 1, 3))
    pos[:, 0] = nail_m[0] - back_m * rel + 0.1 * amplitude_m * loop
    pos[:, 1] = nail_m[1] + side_m * rel + 0.03 * amplitude_m * loop
    pos[:, 2] = nail_m[2] + w - depth[k] * (1 - shape)
    roll = rng.uniform(-0.04, 0.04)
    angles = np.stack([roll * (1 - rel), pitch_rad * (0.5 - rel), 0.3 * roll * (1 - rel)], axis=1)
    rot = Rotation.from_rotvec(angles) * work_rotation
    impacts = [int(np.argmin(np.where(k == c, w, np.inf))) for c in range(n_strikes)]
    details = {
        "n_strikes": n_strikes,
        "strike_frequency_hz": float(frequency),
        "amplitude_m": float(amplitude_m),
        "impact_offsets": impacts,
    }
    return pos, rot, details


def _screwing(
    screw_m: FloatArray,
    start_rotation: Rotation,
    amplitude_rad: float,
    n_cycles: int,
    rate_hz: float,
    rng: np.random.Generator,
) -> tuple[FloatArray, Rotation, dict[str, Any]]:
    """Back-and-forth rotation about the tool axis (the hand's e1), the wrist centre still."""
    frequency = rng.uniform(0.9, 1.4)
    n = round(n_cycles / frequency * rate_hz)
    frequency = n_cycles * rate_hz / n
    u = np.arange(n + 1) / n * n_cycles
    k = np.minimum(np.floor(u).astype(int), n_cycles - 1)
    amps = amplitude_rad * (1 + rng.uniform(-0.1, 0.1, n_cycles))
    alpha = -amps[k] * (1 - np.cos(2 * np.pi * u)) / 2
    rot = start_rotation * Rotation.from_rotvec(np.outer(alpha, [1.0, 0.0, 0.0]))
    pos = np.repeat(np.asarray(screw_m, dtype=float)[None], n + 1, axis=0)
    details = {
        "n_cycles": n_cycles,
        "cycle_frequency_hz": float(frequency),
        "amplitude_rad": float(amplitude_rad),
    }
    return pos, rot, details


# --------------------------------------------------------------------------------------------
# the arm and the markers


def _elbow(anth: Anthropometry, wrist_m: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Elbow centre (elbow low and slightly out) and flexion axis (lateral), each (n, 3)."""
    s = np.asarray(GLENOHUMERAL_OFFSET_M)
    u_len, f_len = anth.upper_arm_m, anth.forearm_m
    vec = wrist_m - s
    d = np.linalg.norm(vec, axis=1)
    d = np.clip(d, abs(u_len - f_len) + 1e-3, 0.995 * (u_len + f_len))
    axis = vec / np.linalg.norm(vec, axis=1, keepdims=True)
    a = (u_len**2 - f_len**2 + d**2) / (2 * d)
    r = np.sqrt(np.maximum(u_len**2 - a**2, 0.0))
    pref = np.array([0.0, -0.35, -1.0])
    p = pref[None] - (axis @ pref)[:, None] * axis
    p = _unit(p)
    elbow = s + axis * a[:, None] + p * r[:, None]
    wrist = s + axis * d[:, None]
    flex = np.cross(wrist - elbow, s - elbow)
    return elbow, _unit(flex)


def _markers(
    anth: Anthropometry,
    wrist_m: FloatArray,
    hand: Rotation,
    tool_poses: dict[str, tuple[FloatArray, Rotation]],
) -> FloatArray:
    """All markers in the shoulder frame, shape (n_frames, n_markers, 3), metres."""
    n = len(wrist_m)
    b = anth.biacromial_m
    depth = 0.045 * anth.stature_m  # half the thorax depth at the jugular notch (~0.08 m)
    body_static = {
        "c7": np.array([-depth, b / 2, -0.01]),
        "jugular": np.array([depth, b / 2, -0.01]),
        "acromion_r": np.zeros(3),
        "acromion_l": np.array([0.0, b, 0.0]),
    }
    elbow, flex = _elbow(anth, wrist_m)
    mat = hand.as_matrix()
    e1, e2, e3 = mat[:, :, 0], mat[:, :, 1], mat[:, :, 2]
    out = np.empty((n, len(DEFAULT_MARKER_MAP), 3))
    roles = list(DEFAULT_MARKER_MAP)
    for role, pos in body_static.items():
        out[:, roles.index(role)] = pos
    out[:, roles.index("epicondyle_lat_r")] = elbow + 0.5 * anth.elbow_width_m * flex
    out[:, roles.index("epicondyle_med_r")] = elbow - 0.5 * anth.elbow_width_m * flex
    out[:, roles.index("radial_styloid_r")] = wrist_m + 0.5 * anth.wrist_width_m * e2
    out[:, roles.index("ulnar_styloid_r")] = wrist_m - 0.5 * anth.wrist_width_m * e2
    out[:, roles.index("hand_r")] = wrist_m + anth.hand_marker_m * e1 + 0.015 * e3
    for role in TOOL_ROLES:
        origin, rot = tool_poses[role.split("_")[0]]
        out[:, roles.index(role)] = origin + rot.apply(_TOOL_IN_HAND[role])
    return out


def _tool_pose(
    wrist_m: FloatArray,
    hand: Rotation,
    held: tuple[int, int] | None,
    rest: tuple[FloatArray, Rotation],
) -> tuple[FloatArray, Rotation]:
    """Tool pose per frame: lying where the hand grasps it, rigid in the hand over ``held``
    (first and last frame), then lying where the hand put it down."""
    n = len(wrist_m)
    if held is None:
        quat = np.repeat(rest[1].as_quat()[None], n, axis=0)
        return np.repeat(rest[0][None], n, axis=0), Rotation.from_quat(quat)
    g0, g1 = held
    idx = np.clip(np.arange(n), g0, g1)
    return wrist_m[idx], hand[idx]


# --------------------------------------------------------------------------------------------
# the trial


def simulate_trial(
    protocol: Protocol, subject_index: int, task: str, target_id: int, repetition: int
) -> Trial:
    """Simulate one trial of the protocol.

    Parameters
    ----------
    protocol : Protocol
    subject_index : int
        Index into ``protocol.subjects``.
    task : str
        One of :data:`dmpbank.tasks.TASKS`.
    target_id : int
        0-8.
    repetition : int
        1-based repetition number.

    Returns
    -------
    Trial
        Deterministic for a given ``(protocol.seed, subject_index, task, target_id,
        repetition)`` and protocol.
    """
    if not 0 <= subject_index < len(protocol.subjects):
        raise InputError(f"subject index {subject_index} outside 0..{len(protocol.subjects) - 1}")
    if task not in SUBTASKS:
        raise InputError(f"unknown task {task!r}; valid tasks: {', '.join(TASKS)}")
    if not 0 <= target_id < len(protocol.targets):
        raise InputError(f"target id {target_id} outside 0..{len(protocol.targets) - 1}")
    if not 1 <= repetition <= protocol.n_repetitions:
        raise InputError(f"repetition {repetition} outside 1..{protocol.n_repetitions}")
    seq = trial_seed(protocol.seed, subject_index, task, target_id, repetition)
    rng = np.random.default_rng(seq)
    anth = protocol.subjects[subject_index].anthropometry
    rate = protocol.rate_hz
    gh = np.asarray(GLENOHUMERAL_OFFSET_M)
    reach_max = 0.93 * anth.arm_m  # elbow flexed by ~30 deg or more: comfortable

    # stance: the subject stands slightly differently in each trial (lab-fixed shelf and table)
    yaw = float(np.clip(rng.normal(0.0, np.radians(1.5)), -np.radians(3), np.radians(3)))
    shift = np.clip(rng.normal(0.0, [0.008, 0.008, 0.003]), -0.02, 0.02)
    stance = _rz(-yaw)

    def in_stance(p: FloatArray) -> FloatArray:
        return np.asarray(stance.apply(np.asarray(p) - shift), dtype=float)

    # the rest pose: upper arm hanging a little forward, forearm on the table, hand pronated
    upper_dir = _unit(np.array([0.17, -0.08, -0.98]))
    fore_dir = _unit(np.array([0.97, 0.22, 0.0]))
    rest_nominal = gh + anth.upper_arm_m * upper_dir + anth.forearm_m * fore_dir
    rest_rot = _rz(np.radians(15))
    rest0 = rest_nominal + rng.normal(0.0, 0.004, 3)
    rest1 = rest_nominal + rng.normal(0.0, 0.004, 3)
    table = {
        "load": in_stance(rest_nominal + np.array([0.10, 0.23, 0.06])),
        "hammer": in_stance(rest_nominal + np.array([0.0, -0.25, 0.0])),
        "screwdriver": in_stance(rest_nominal + np.array([0.16, -0.16, 0.0])),
    }
    grasp_rot = {"hammer": _rz(np.radians(-20)), "screwdriver": _rz(np.radians(10))}

    target = in_stance(np.asarray(protocol.targets[target_id].position_m))
    target[2] += rng.normal(0.0, 0.002)

    # task parameters drawn up front (the stream order is fixed)
    amplitude = rng.uniform(0.08, 0.13)
    back = amplitude * rng.uniform(0.25, 0.4)
    side = amplitude * rng.uniform(-0.12, 0.12)
    pitch = np.radians(rng.uniform(25, 40))
    n_strikes = int(rng.integers(3, 7))
    screw_amp = np.radians(rng.uniform(60, 100))
    n_cycles = int(rng.integers(4, 8))
    has_rests = bool(rng.random() >= P_NO_REST)

    def farthest(point: FloatArray) -> float:
        return float(np.linalg.norm(point - gh))

    # a smaller swing, then a step closer to the shelf, when the work is out of comfortable reach
    def top(tgt: FloatArray) -> FloatArray:
        return tgt + np.array([-back, side, amplitude])

    if task == "hammering":
        while farthest(top(target)) > 0.95 * anth.arm_m and amplitude > 0.05:
            amplitude *= 0.97
            back *= 0.97
    for _ in range(60):
        too_far = farthest(target) > reach_max
        if task == "hammering":
            too_far = too_far or farthest(top(target)) > 0.95 * anth.arm_m
        if not too_far or target[0] < 0.12:
            break
        target[0] -= 0.005

    wrist_goal = target + rng.normal(0.0, 0.003, 3)
    if task == "hammering":
        wrist_goal = target.copy()  # the strikes' lowest point is the nail

    def rest_frames() -> int:
        return round(rng.uniform(0.35, 1.0) * rate) if has_rests else 0

    tl = _Timeline(rest0, rest_rot)
    tl.hold(round(rng.uniform(0.6, 1.0) * rate))
    details: dict[str, Any] = {}
    held: dict[str, tuple[int, int]] = {}

    def discrete(subtask: str, goal: FloatArray, rot: Rotation, **kw: Any) -> None:
        pos, r = _discrete(tl.position, goal, tl.rotation, rot, rate, rng, **kw)
        tl.append(subtask, pos, r)

    if task == "handling-goods":
        discrete("reaching", table["load"], rest_rot)
        tl.hold(rest_frames())
        discrete("moving", wrist_goal, rest_rot, lift_m=rng.uniform(0.04, 0.07), slowness=1.1)
        tl.hold(rest_frames())
        discrete("homing", rest1, rest_rot)
    else:
        tool = "hammer" if task == "hammering" else "screwdriver"
        reach_sub, work_sub, release_sub = SUBTASKS[task][1], SUBTASKS[task][2], SUBTASKS[task][3]
        azimuth = float(np.arctan2(wrist_goal[1], wrist_goal[0]))
        work_rot = _rz(azimuth) * _NEUTRAL
        discrete(SUBTASKS[task][0], table[tool], grasp_rot[tool])
        grasp_frame = tl.n - 1
        tl.hold(rest_frames())
        if task == "hammering":
            ready_rot = Rotation.from_rotvec([0.0, -pitch / 2, 0.0]) * work_rot
            ready = wrist_goal + np.array([-back, side, amplitude])
            discrete(reach_sub, ready, ready_rot)
            tl.hold(rest_frames())
            pos, rot, details = _hammering(
                wrist_goal, work_rot, amplitude, back, side, pitch, n_strikes, rate, rng
            )
            details["nail_m"] = wrist_goal.tolist()
        else:
            discrete(reach_sub, wrist_goal, work_rot)
            tl.hold(rest_frames())
            pos, rot, details = _screwing(wrist_goal, work_rot, screw_amp, n_cycles, rate, rng)
            details["tool_axis"] = work_rot.apply([1.0, 0.0, 0.0]).tolist()
        tl.append(work_sub, pos, rot)
        tl.hold(rest_frames())
        release = table[tool] + np.array([*rng.normal(0.0, 0.006, 2), 0.0])
        discrete(release_sub, release, grasp_rot[tool])
        held[tool] = (grasp_frame, tl.n - 1)
        tl.hold(rest_frames())
        discrete("homing", rest1, rest_rot)
    tl.hold(round(rng.uniform(0.6, 1.0) * rate))

    wrist, hand = tl.arrays()
    n_frames = len(wrist)
    t = np.arange(n_frames) / rate
    # postural sway: a few slow sinusoids, about a millimetre
    sway = np.zeros((n_frames, 3))
    for _ in range(3):
        f = rng.uniform(0.15, 0.8)
        amplitude_m = rng.normal(0.0, 0.0004, 3)
        sway += amplitude_m * np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi))[:, None]
    wrist = wrist + sway

    tool_poses = {}
    for tool in ("hammer", "screwdriver"):
        rest_pose = (table[tool], grasp_rot[tool])
        tool_poses[tool] = _tool_pose(wrist, hand, held.get(tool), rest_pose)
    markers_sh = _markers(anth, wrist, hand, tool_poses)

    # laboratory frame: the subject faces the lab's +y axis, trunk upright within ~1.5 deg
    lab_rot = Rotation.from_euler("z", np.pi / 2 + yaw) * Rotation.from_euler(
        "xy", rng.normal(0.0, np.radians(1.0), 2)
    )
    lab_t = np.array([0.4 + shift[0], -0.3 + shift[1], anth.acromion_height_m])
    points = (lab_rot.apply(markers_sh.reshape(-1, 3)) + lab_t).reshape(markers_sh.shape) * 1000.0
    points += rng.normal(0.0, NOISE_MM, points.shape)

    labels = tuple(DEFAULT_MARKER_MAP[r] for r in (*BODY_ROLES, *TOOL_ROLES))
    gaps: list[tuple[str, int, int]] = []
    for _ in range(int(rng.poisson(1.2))):
        m = int(rng.integers(len(labels)))
        length = int(rng.integers(2, 9))
        start = int(rng.integers(1, n_frames - length - 1))
        gaps.append((labels[m], start, length))
    reject_reason = None
    if rng.random() < P_LONG_GAP:
        role = _POSE_ROLES[int(rng.integers(len(_POSE_ROLES)))]
        length = int(rng.integers(16, 40))
        seg = tl.segments[int(rng.integers(len(tl.segments)))]
        start = int(np.clip(seg[1] + rng.integers(0, 10), 1, n_frames - length - 1))
        gaps.append((DEFAULT_MARKER_MAP[role], start, length))
        reject_reason = (
            f"marker {DEFAULT_MARKER_MAP[role]} missing for {length} frames "
            f"({length / rate:.2f} s) from frame {start}"
        )
    for label, start, length in gaps:
        points[start : start + length, labels.index(label)] = np.nan

    events: list[tuple[str, float]] = []
    for subtask, s, e in tl.segments:
        events.append((f"{subtask}-start", s / rate))
        events.append((f"{subtask}-end", e / rate))
    return Trial(
        subject_index=subject_index,
        task=task,
        target_id=target_id,
        repetition=repetition,
        rate_hz=rate,
        labels=labels,
        points_mm=points,
        events=events,
        segments=list(tl.segments),
        target_m=target,
        wrist_m=wrist,
        hand_rotation=hand.as_matrix(),
        lab_rotation=lab_rot.as_matrix(),
        lab_translation_m=lab_t,
        has_rests=has_rests,
        gaps=gaps,
        reject_reason=reject_reason,
        details=details,
    )
