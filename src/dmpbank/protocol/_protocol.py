"""The paper's recording protocol as plain data: subjects, anthropometry, shelf, targets, tasks."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError
from dmpbank.tasks import SUBTASKS

__all__ = [
    "Anthropometry",
    "Protocol",
    "Shelf",
    "Subject",
    "Target",
    "anthropometry_from_stature",
    "default_protocol",
    "elbow_flexion_deg",
]

#: Segment lengths as fractions of stature (Drillis & Contini 1966, as tabulated by Winter,
#: *Biomechanics and Motor Control of Human Movement*, 4th ed., Fig. 4.1), and breadths from
#: the same figure or from anthropometric surveys (biacromial ~ 0.23 H, wrist ~ 0.033 H).
STATURE_RATIOS: dict[str, float] = {
    "upper_arm": 0.186,  # glenohumeral centre -> elbow centre
    "forearm": 0.146,  # elbow centre -> wrist centre
    "hand_marker": 0.048,  # wrist centre -> head of the 3rd metacarpal
    "biacromial": 0.226,  # right acromion -> left acromion
    "acromion_height": 0.818,  # floor -> acromion
    "wrist_width": 0.033,  # radial -> ulnar styloid
    "elbow_width": 0.040,  # lateral -> medial epicondyle
}

#: The glenohumeral joint centre below the acromion marker (Rab et al. 2002 use a comparable
#: fixed offset), metres, in the shoulder frame.
GLENOHUMERAL_OFFSET_M: tuple[float, float, float] = (0.0, 0.0, -0.04)


@dataclass(frozen=True)
class Anthropometry:
    """Segment lengths and breadths of one simulated subject, metres.

    Attributes
    ----------
    stature_m : float
        Standing height.
    upper_arm_m, forearm_m : float
        Glenohumeral centre to elbow centre, elbow centre to wrist centre.
    hand_marker_m : float
        Wrist centre (midpoint of the styloids) to the hand marker (3rd metacarpal head).
    biacromial_m, acromion_height_m : float
        Right to left acromion; floor to acromion.
    wrist_width_m, elbow_width_m : float
        Radial to ulnar styloid; lateral to medial epicondyle.
    """

    stature_m: float
    upper_arm_m: float
    forearm_m: float
    hand_marker_m: float
    biacromial_m: float
    acromion_height_m: float
    wrist_width_m: float
    elbow_width_m: float

    @property
    def arm_m(self) -> float:
        """Glenohumeral centre to wrist centre with the elbow straight, metres."""
        return self.upper_arm_m + self.forearm_m


def anthropometry_from_stature(
    stature_m: float, rng: np.random.Generator | None = None, spread: float = 0.03
) -> Anthropometry:
    """Segment lengths from stature ratios, with an optional individual spread.

    Parameters
    ----------
    stature_m : float
        Standing height, metres.
    rng : numpy.random.Generator, optional
        If given, every ratio is multiplied by ``1 + N(0, spread)`` clipped to +-2 spread.
    spread : float
        Relative standard deviation of the individual variation.

    Returns
    -------
    Anthropometry
    """
    if not np.isfinite(stature_m) or not 1.0 < stature_m < 2.5:
        raise InputError(f"stature {stature_m!r} m is not a plausible adult stature")
    values: dict[str, float] = {}
    for name, ratio in STATURE_RATIOS.items():
        factor = 1.0
        if rng is not None:
            factor += float(np.clip(rng.normal(0.0, spread), -2 * spread, 2 * spread))
        values[f"{name}_m"] = ratio * stature_m * factor
    return Anthropometry(stature_m=float(stature_m), **values)


@dataclass(frozen=True)
class Subject:
    """One simulated demonstrator (right-handed, right arm recorded)."""

    id: str
    sex: Literal["M", "F"]
    age_years: int
    anthropometry: Anthropometry


@dataclass(frozen=True)
class Shelf:
    """The shelf unit: a circular sector with levels above shoulder height.

    Reading of the paper (docs/protocol.md): the sector's apex lies ``apex_forward_m`` in front of
    the right acromion (at the front of the chest), the targets lie on its arc, ``radius_m``
    from the apex, straight ahead and at +-``sector_rad / 2``.
    """

    level_heights_m: tuple[float, ...] = (0.0, 0.19, 0.38)
    sector_rad: float = float(np.pi / 3)
    radius_m: float = 0.20
    apex_forward_m: float = 0.08


@dataclass(frozen=True)
class Target:
    """A nominal target: the wrist position where the task acts (shoulder frame, metres).

    ``id = 3 * level + k`` with ``k = 0`` straight ahead, ``1`` at +pi/6 (to the left, towards
    the body's midline), ``2`` at -pi/6 (to the right).
    """

    id: int
    level: int
    azimuth_rad: float
    position_m: tuple[float, float, float]


def _targets(shelf: Shelf) -> tuple[Target, ...]:
    half = shelf.sector_rad / 2
    out = []
    for level, height in enumerate(shelf.level_heights_m):
        for k, azimuth in enumerate((0.0, half, -half)):
            x = shelf.apex_forward_m + shelf.radius_m * np.cos(azimuth)
            y = shelf.radius_m * np.sin(azimuth)
            out.append(Target(3 * level + k, level, azimuth, (float(x), float(y), float(height))))
    return tuple(out)


@dataclass(frozen=True)
class Protocol:
    """The whole recording protocol.

    Attributes
    ----------
    subjects : tuple of Subject
    shelf : Shelf
    targets : tuple of Target
        Nominal targets, ``targets[i].id == i``.
    tasks : dict
        task -> sub-tasks in order (:data:`dmpbank.tasks.SUBTASKS`).
    n_repetitions : int
    rate_hz : float
    seed : int
        The seed the subjects were drawn with; trials derive their own streams from it.
    """

    subjects: tuple[Subject, ...]
    shelf: Shelf
    targets: tuple[Target, ...]
    tasks: dict[str, tuple[str, ...]] = field(default_factory=lambda: dict(SUBTASKS))
    n_repetitions: int = 2
    rate_hz: float = 60.0
    seed: int = 0

    @property
    def n_trials(self) -> int:
        """Number of C3D trials: subjects x tasks x targets x repetitions."""
        return len(self.subjects) * len(self.tasks) * len(self.targets) * self.n_repetitions


#: Ages of the paper's eight subjects: mean 27, standard deviation 4 years.
_AGES = (21, 23, 25, 27, 27, 29, 31, 33)
#: The one female subject of the paper is, arbitrarily, the fourth.
_FEMALE_INDEX = 3


def default_protocol(n_subjects: int = 8, n_repetitions: int = 2, seed: int = 0) -> Protocol:
    """The paper's protocol with seeded simulated subjects.

    Parameters
    ----------
    n_subjects : int
        Number of subjects; the first eight follow the paper (7 M, 1 F, age 27 +- 4), further
        ones are drawn with the same proportions.
    n_repetitions : int
        Repetitions of each task and target.
    seed : int
        Seed of the anthropometric model; subject ``i`` depends only on ``(seed, i)``.

    Returns
    -------
    Protocol
    """
    if isinstance(n_subjects, bool) or not isinstance(n_subjects, int) or n_subjects < 1:
        raise InputError(f"number of subjects must be a positive integer, got {n_subjects!r}")
    if isinstance(n_repetitions, bool) or not isinstance(n_repetitions, int) or n_repetitions < 1:
        raise InputError(f"number of repetitions must be a positive integer, got {n_repetitions!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    subjects = []
    for i in range(n_subjects):
        rng = np.random.default_rng(np.random.SeedSequence([seed, 1, i]))
        if i < len(_AGES):
            sex: Literal["M", "F"] = "F" if i == _FEMALE_INDEX else "M"
            age = _AGES[i]
        else:
            sex = "F" if rng.random() < 1 / 8 else "M"
            age = int(np.clip(np.round(rng.normal(27, 4)), 19, 45))
        if sex == "M":
            stature = float(np.clip(rng.normal(1.77, 0.06), 1.68, 1.90))
        else:
            stature = float(np.clip(rng.normal(1.65, 0.05), 1.60, 1.72))
        anthropometry = anthropometry_from_stature(stature, rng)
        subjects.append(Subject(f"S{i + 1:02d}", sex, age, anthropometry))
    shelf = Shelf()
    return Protocol(
        subjects=tuple(subjects),
        shelf=shelf,
        targets=_targets(shelf),
        n_repetitions=n_repetitions,
        seed=seed,
    )


def elbow_flexion_deg(
    anthropometry: Anthropometry, wrist_m: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Elbow flexion needed to put the wrist centre at ``wrist_m`` (shoulder frame).

    Parameters
    ----------
    anthropometry : Anthropometry
    wrist_m : ndarray, shape (..., 3)

    Returns
    -------
    ndarray, shape (...)
        0 deg is a straight arm; NaN where the point is out of reach.
    """
    gh = np.asarray(GLENOHUMERAL_OFFSET_M)
    d = np.linalg.norm(np.asarray(wrist_m, dtype=float) - gh, axis=-1)
    u, f = anthropometry.upper_arm_m, anthropometry.forearm_m
    cos_inner = (u**2 + f**2 - d**2) / (2 * u * f)
    with np.errstate(invalid="ignore"):
        inner = np.degrees(np.arccos(np.where(np.abs(cos_inner) <= 1, cos_inner, np.nan)))
    return np.asarray(180.0 - inner, dtype=float)
