"""The judges that work on many plans or records at once, against one-at-a-time references."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dmpbank._cycles import cycle_ptp, cycle_ptp_flat
from dmpbank.evaluation import evaluate_subtask, judge_discrete, judge_hammering, judge_screwing
from dmpbank.evaluation._criteria import cycle_rotations, cycle_rotations_flat, turned_enough
from dmpbank.evaluation_grid import P0, WORKSPACE_MAX, WORKSPACE_MIN
from dmpbank.planning import Planner
from dmpbank.rotations import qexp, qmean, twist_angle
from tests.planning.conftest import MemoryDataset, make_clouds


def _ptp_loop(signal: np.ndarray, per: int) -> np.ndarray:
    n_cycles = len(signal) // per
    return np.ptp(signal[: n_cycles * per].reshape(n_cycles, per), axis=1)


@settings(max_examples=200, deadline=None)
@given(
    lengths=st.lists(st.integers(0, 40), min_size=1, max_size=6),
    pers=st.lists(st.integers(2, 12), min_size=6, max_size=6),
    seed=st.integers(0, 2**16),
)
def test_cycle_ptp_flat_is_the_loop(lengths: list[int], pers: list[int], seed: int) -> None:
    rng = np.random.default_rng(seed)
    per = np.array(pers[: len(lengths)])
    signal = rng.normal(size=sum(lengths))
    if signal.size > 3:
        signal[rng.integers(signal.size)] = np.nan  # a NaN spoils its own cycle only
    ptp, owner = cycle_ptp_flat(signal, np.array(lengths), per)
    pieces = np.split(signal, np.cumsum(lengths)[:-1])
    for i, (piece, p) in enumerate(zip(pieces, per, strict=True)):
        np.testing.assert_array_equal(ptp[owner == i], _ptp_loop(piece, int(p)))


def test_cycle_ptp_of_no_signals() -> None:
    assert cycle_ptp(np.empty((0, 30)), 60.0, 0.5) == []
    assert cycle_rotations(np.empty((0, 30, 4)), 60.0, 0.5) == []


def _rotations_loop(q: np.ndarray, rate: float, period: float) -> np.ndarray:
    per = max(2, round(period * rate))
    return _ptp_loop(twist_angle(q, qmean(q)), per)


def test_cycle_rotations_flat_is_the_loop() -> None:
    rng = np.random.default_rng(4)
    quats, rates, periods = [], [], []
    for i in range(40):
        n = int(rng.integers(5, 200))
        t = np.arange(n) / 60.0
        period = float(rng.uniform(0.3, 1.2))
        axis = rng.normal(size=3) * [1.0, 0.3, 0.3]
        angle = rng.uniform(0.1, 1.2) * np.sin(2 * np.pi * t / period)
        q = qexp(angle[:, None] * axis / np.linalg.norm(axis))
        q *= rng.uniform(0.5, 2.0)  # not unit
        q[rng.random(n) < 0.3] *= -1  # sign flips
        quats.append(q)
        rates.append(60.0)
        periods.append(period if i % 7 else 10.0)  # some hold no complete cycle
    rotation, owner = cycle_rotations_flat(quats, np.array(rates), np.array(periods))
    for i, q in enumerate(quats):
        np.testing.assert_allclose(
            rotation[owner == i], _rotations_loop(q, rates[i], periods[i]), rtol=0, atol=1e-12
        )


def test_turn_criterion_counts_nan_as_not_turned() -> None:
    t = np.arange(150) / 60
    q = qexp((0.8 * np.sin(2 * np.pi * t / 0.8))[:, None] * np.array([1.0, 0.0, 0.0]))
    ok = turned_enough(
        [q, q, q[:20]], np.full(3, 60.0), np.full(3, 0.8), np.array([1.0, np.nan, 1.0])
    )
    assert ok.tolist() == [True, False, False]  # the last holds no complete cycle
    pos = np.broadcast_to(np.array([-0.6, 0.0, 0.2]), (1, 150, 3)).copy()
    assert not judge_screwing(pos, q, pos[:, 0], 60.0, 0.8, float("nan"))[1][0]


DATASET = MemoryDataset(make_clouds(n_per_cloud=6))


@pytest.mark.parametrize("method", ["paper", "dmpbank"])
@pytest.mark.parametrize(
    "task,sub", [("handling-goods", "moving"), ("hammering", "hammering"), ("screwing", "screwing")]
)
def test_evaluate_subtask_is_the_judges_group_by_group(method: str, task: str, sub: str) -> None:
    """The whole-sub-task judging against each group judged on its own by the public judges."""
    rng = np.random.default_rng(9)
    targets = np.concatenate(
        [
            rng.uniform(WORKSPACE_MIN, WORKSPACE_MAX, (80, 3)),
            rng.uniform(WORKSPACE_MIN - 0.05, WORKSPACE_MAX + 0.05, (10, 3)),
        ]
    )
    targets = targets[(targets >= WORKSPACE_MIN).all(1) & (targets <= WORKSPACE_MAX).all(1)]
    planner = Planner(DATASET)
    result = evaluate_subtask(planner, task, sub, method, targets)
    idx = planner.index(task, sub)
    family = idx.cloud.family
    starts = P0 if family == "discrete" else targets
    batch = planner.batch(task, sub, targets, starts, method, derivatives=False)
    success = np.zeros(len(targets), dtype=bool)
    for g in batch.groups:
        sel = g.indices
        rate = 1.0 / float(g.t[1] - g.t[0])
        if family == "discrete":
            ins, ok = judge_discrete(np.asarray(g.position), targets[sel])
        elif family == "hammering":
            period = idx.dmp(g.variant, g.record).period_s_
            ins, ok = judge_hammering(np.asarray(g.position), targets[sel], rate, period)
        else:
            period = idx.dmp(g.variant, g.record).period_s_
            demo = float(idx.cloud.table["amplitude"][g.record])
            ins, ok = judge_screwing(
                np.ascontiguousarray(g.position),
                np.array(g.quaternion),
                targets[sel],
                rate,
                period,
                demo,
            )
        success[sel] = ins & ok
    assert result.n_success == int(success.sum())
    assert result.n_targets == len(targets)
