"""The criteria on hand-made trajectories, and the grid."""

from __future__ import annotations

import numpy as np

from dmpbank.evaluation import cycle_rotations, judge_discrete, judge_hammering, judge_screwing
from dmpbank.evaluation_grid import P0, WORKSPACE_MAX, WORKSPACE_MIN, grid_targets
from dmpbank.rotations import qexp


def test_grid_has_990_points_within_bounds() -> None:
    g = grid_targets()
    assert g.shape == (990, 3)
    assert len(np.unique(g[:, 0].round(9))) == 6
    assert len(np.unique(g[:, 1].round(9))) == 15
    assert len(np.unique(g[:, 2].round(9))) == 11
    np.testing.assert_allclose(g.min(axis=0), WORKSPACE_MIN, atol=1e-12)
    np.testing.assert_allclose(g.max(axis=0), WORKSPACE_MAX, atol=1e-12)
    assert np.allclose(np.diff(np.unique(g[:, 2].round(9))), 0.05)


def _line(a: np.ndarray, b: np.ndarray, n: int = 50) -> np.ndarray:
    s = np.linspace(0, 1, n)[:, None]
    return a + s * (b - a)


def test_discrete_criteria_on_hand_made_trajectories() -> None:
    goal = np.array([-0.6, 0.0, 0.5])  # on the top face
    inside = _line(P0, goal)
    touching = inside.copy()
    touching[20, 1] = WORKSPACE_MAX[1]  # touches the y face
    out_1mm = inside.copy()
    out_1mm[25, 2] = WORKSPACE_MAX[2] + 1e-3
    miss_149 = _line(P0, goal - [0, 0.0149, 0])
    miss_151 = _line(P0, goal - [0, 0.0151, 0])
    paths = np.stack([inside, touching, out_1mm, miss_149, miss_151])
    ins, reached = judge_discrete(paths, np.tile(goal, (5, 1)))
    assert ins.tolist() == [True, True, False, True, True]
    assert reached.tolist() == [True, True, True, True, False]


def test_hammering_criteria() -> None:
    nail = np.array([-0.6, 0.0, 0.2])
    t = np.arange(240) / 60
    w = 2 * np.pi / 0.5
    lift = 0.05 * (1 - np.cos(w * t))
    good = nail + np.stack([0 * t, 0 * t, lift], axis=1)
    off = good.copy()
    off[:, 0] += 0.0151  # every strike 15.1 mm away
    near = good.copy()
    near[:, 0] += 0.0149
    high = good.copy()
    high[:, 2] += 0.3  # leaves the box at the top (0.2 + 0.3 + lift)
    ins, ok = judge_hammering(np.stack([good, off, near, high]), np.tile(nail, (4, 1)), 60.0, 0.5)
    assert ins.tolist() == [True, True, True, False]
    assert ok.tolist() == [True, False, True, False]


def test_screwing_criteria() -> None:
    screw = np.array([-0.6, 0.0, 0.2])
    t = np.arange(300) / 60
    period = 0.75
    full = qexp((0.5 * np.sin(2 * np.pi * t / period))[:, None] * [1.0, 0, 0])
    weak = qexp((0.4 * np.sin(2 * np.pi * t / period))[:, None] * [1.0, 0, 0])  # 80 %
    other_axis = qexp((0.5 * np.sin(2 * np.pi * t / period))[:, None] * [0, 1.0, 0])
    quat = np.stack([full, weak, other_axis])
    pos = np.broadcast_to(screw, (3, len(t), 3)).copy()
    rot = cycle_rotations(quat, 60.0, period)
    assert np.allclose(rot[0], 1.0, atol=0.01)
    held, turned = judge_screwing(pos, quat, np.tile(screw, (3, 1)), 60.0, period, 1.0)
    assert held.all() and turned.tolist() == [True, False, False]
    drift = pos.copy()
    drift[0, 100:, 0] += 0.02
    held, _ = judge_screwing(drift, quat, np.tile(screw, (3, 1)), 60.0, period, 1.0)
    assert held.tolist() == [False, True, True]


def test_hammering_strikes_judged_as_brute_force() -> None:
    """Every strike's lowest point measured one by one vs the judge's gathered measurement."""
    from dmpbank.evaluation import strike_points
    from dmpbank.evaluation._criteria import GOAL_TOLERANCE_M

    rng = np.random.default_rng(7)
    t = np.arange(200) / 60
    nails = rng.uniform(WORKSPACE_MIN + 0.05, WORKSPACE_MAX - 0.1, (60, 3))
    lift = 0.04 * (1 - np.cos(2 * np.pi * t / 0.5))
    pos = nails[:, None, :] + np.stack([0 * t, 0 * t, lift], 1)[None]
    pos[:, :, :2] += rng.normal(0, 0.008, (60, 1, 2))  # some miss by more than 15 mm
    pos[::7] += 0.3  # a few leave the box
    inside, ok = judge_hammering(pos, nails, 60.0, 0.5)
    strikes = strike_points(pos, 60.0, 0.5)
    expected = [
        len(s) > 0 and bool(np.all(np.linalg.norm(s - n, axis=1) < GOAL_TOLERANCE_M))
        for s, n in zip(strikes, nails, strict=True)
    ]
    assert ok.tolist() == expected and 0 < sum(expected) < 60
    assert inside.tolist() == [
        bool(np.all((p >= WORKSPACE_MIN) & (p <= WORKSPACE_MAX))) for p in pos
    ]
