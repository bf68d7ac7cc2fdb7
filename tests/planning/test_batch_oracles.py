"""The batched planners against straightforward references (one rollout per record)."""

from __future__ import annotations

import numpy as np
import pytest

from dmpbank.evaluation_grid import P0, WORKSPACE_MAX, WORKSPACE_MIN, grid_targets
from dmpbank.planning import Planner
from dmpbank.planning._improved import N_CANDIDATES, _resampling, max_gain
from dmpbank.rotations import qmul, rpy_to_quat

from .conftest import MemoryDataset, make_clouds

DATASET = MemoryDataset(make_clouds(n_per_cloud=6))
RNG = np.random.default_rng(11)
# inside the box, and a few outside it (the paper's method plans those too)
TARGETS = np.concatenate(
    [
        RNG.uniform(WORKSPACE_MIN, WORKSPACE_MAX, (60, 3)),
        RNG.uniform(WORKSPACE_MIN - 0.1, WORKSPACE_MAX + 0.1, (10, 3)),
    ]
)
STARTS = RNG.uniform(WORKSPACE_MIN, WORKSPACE_MAX, TARGETS.shape)


@pytest.mark.parametrize("method", ["paper", "dmpbank"])
@pytest.mark.parametrize(
    "task,sub", [("handling-goods", "moving"), ("hammering", "hammering"), ("screwing", "screwing")]
)
def test_no_targets_give_no_groups(method: str, task: str, sub: str) -> None:
    result = Planner(DATASET).batch(task, sub, np.empty((0, 3)), P0, method)
    assert result.groups == [] and result.refused == {}


@pytest.mark.parametrize("sub", ["reaching", "moving"])
def test_paper_discrete_batch_is_each_records_rollout(sub: str) -> None:
    planner = Planner(DATASET)
    f = planner.frame
    idx = planner.index("handling-goods", sub)
    result = planner.batch("handling-goods", sub, TARGETS, STARTS, "paper")
    assert len(result.groups) > 1
    assert sorted(np.concatenate([g.indices for g in result.groups])) == list(range(len(TARGETS)))
    for g in result.groups:
        dmp = idx.dmp("paper", g.record)
        want = dmp.rollout(
            f.to_shoulder(TARGETS[g.indices]),
            start=f.to_shoulder(STARTS[g.indices]),
            derivatives=True,
            transform=(f.rotation, f.translation_m),
        )
        for got, ref in zip((g.position, g.velocity, g.acceleration), want, strict=True):
            np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-10)
        assert not dmp.response().position_rows.flags.writeable  # shared by every rollout


def test_paper_hammering_batch_is_each_records_rollout() -> None:
    planner = Planner(DATASET)
    f = planner.frame
    idx = planner.index("hammering", "hammering")
    result = planner.batch("hammering", "hammering", TARGETS, STARTS, "paper")
    assert len(result.groups) > 1
    for g in result.groups:
        pdmp = idx.dmp("position-paper", g.record)
        anchors = f.to_shoulder(TARGETS[g.indices]) + pdmp.anchor_ - idx.cloud.keys()[g.record]
        want = pdmp.rollout(
            pdmp.t_,
            anchor=anchors,
            start=f.to_shoulder(STARTS[g.indices]),
            derivatives=True,
            transform=(f.rotation, f.translation_m),
        )
        for got, ref in zip((g.position, g.velocity, g.acceleration), want, strict=True):
            np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-10)


def test_paper_screwing_orientation_of_every_record() -> None:
    planner = Planner(DATASET)
    idx = planner.index("screwing", "screwing")
    result = planner.batch("screwing", "screwing", TARGETS, TARGETS, "paper", derivatives=False)
    assert len(result.groups) > 2
    for g in result.groups:
        rpy_dmp = idx.dmp("rpy-paper", g.record)
        want = qmul(planner.frame.rotation_quat_wxyz(), rpy_to_quat(rpy_dmp.rollout(rpy_dmp.t_)))
        np.testing.assert_allclose(g.quaternion[0], want, rtol=0, atol=1e-14)
        assert not idx.cache[("rpy-cycle", g.record)].flags.writeable
        np.testing.assert_array_equal(g.position[:, 0], TARGETS[g.indices])


def _reference_discrete(planner: Planner, task: str, sub: str, targets, starts):
    """Method dmpbank's discrete plans as first written: every candidate's spring and forced
    parts rolled out, its gains by max_gain, whole plans resampled and blended."""
    f = planner.frame
    idx = planner.index(task, sub)
    k = min(N_CANDIDATES, idx.cloud.n_records)
    query = np.concatenate([starts, targets], axis=1)
    _, cand = idx.tree.query(query, k=k)
    parts = {}
    dev = np.empty((len(targets), k))
    for j in range(len(targets)):
        for c in range(k):
            dmp = idx.dmp("robust", int(cand[j, c]))
            spring, forced = dmp.rollout_parts(
                f.to_shoulder(targets[j]),
                start=f.to_shoulder(starts[j]),
                derivatives=True,
                transform=(f.rotation, f.translation_m),
            )
            spring, forced = [x[0] for x in spring], [x[0] for x in forced]  # one goal
            gain = max_gain(spring[0][None], forced[0][None], axis=(1,))[0]
            parts[j, c] = (spring, forced, gain)
            dev[j, c] = np.sqrt(np.mean(np.sum(((1 - gain) * forced[0]) ** 2, axis=1)))
    fits = dev <= 1e-12
    out = []
    for j in range(len(targets)):
        use = list(np.flatnonzero(fits[j])) or [int(np.argmin(dev[j] + 1e-6 * np.arange(k)))]
        owner = idx.dmp("robust", int(cand[j, use[0]]))
        n0 = len(owner.t_)
        total = [np.zeros((n0, 3)) for _ in range(3)]
        for c in use:
            spring, forced, gain = parts[j, c]
            other = idx.dmp("robust", int(cand[j, c]))
            ratio = other.tau_ / owner.tau_
            for d in range(3):
                plan = spring[d] + gain * forced[d]
                if len(plan) != n0:
                    i0, frac = _resampling(len(plan), n0)
                    plan = plan[i0] * (1 - frac[0]) + plan[i0 + 1] * frac[0]
                total[d] += plan * ratio**d / len(use)
        out.append((int(cand[j, use[0]]), total, dev[j, use[0]] if not fits[j].any() else 0.0))
    return out


@pytest.fixture(scope="module")
def bundled_planner() -> Planner:
    from dmpbank.dataset import default_dataset_path, load_dataset

    return Planner(load_dataset(default_dataset_path()))


@pytest.mark.parametrize("sub", ["reaching", "moving", "homing"])
def test_dmpbank_discrete_batch_is_the_plain_blend(sub: str, bundled_planner: Planner) -> None:
    """On the bundled dataset, where plans near the top face must be flattened."""
    planner = bundled_planner
    top = grid_targets()
    top = top[top[:, 2] >= 0.45][::3]
    targets = np.concatenate([TARGETS[:20], top])
    starts = np.broadcast_to(P0, targets.shape)
    ref = _reference_discrete(planner, "handling-goods", sub, targets, starts)
    result = planner.batch("handling-goods", sub, targets, starts, "dmpbank")
    positions_only = planner.batch(
        "handling-goods", sub, targets, starts, "dmpbank", derivatives=False
    )
    seen = 0
    for g, g_pos in zip(result.groups, positions_only.groups, strict=True):
        np.testing.assert_array_equal(g.position, g_pos.position)
        assert g_pos.velocity is None and g_pos.acceleration is None
        for row, j in enumerate(g.indices):
            record, total, deviation = ref[j]
            assert g.record == record
            for got, want in zip((g.position, g.velocity, g.acceleration), total, strict=True):
                np.testing.assert_allclose(got[row], want, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(g.shape_deviation[row], deviation, rtol=1e-9, atol=1e-12)
            seen += 1
    assert seen == len(targets)
    assert sum(int(np.sum(g.shape_deviation > 0)) for g in result.groups) > 0  # some flattened


def test_paper_hammering_from_the_nail_is_one_shape_moved() -> None:
    """Each target starting at its nail: a record's plans are one shape moved rigidly."""
    from dmpbank.evaluation._criteria import strikes_hit, strikes_hit_rigid

    planner = Planner(DATASET)
    f = planner.frame
    idx = planner.index("hammering", "hammering")
    result = planner.batch("hammering", "hammering", TARGETS, TARGETS, "paper", derivatives=False)
    assert all(g.rigid is not None for g in result.groups)
    for g in result.groups:
        pdmp = idx.dmp("position-paper", g.record)
        anchors = f.to_shoulder(TARGETS[g.indices]) + pdmp.anchor_ - idx.cloud.keys()[g.record]
        want = pdmp.rollout(
            pdmp.t_,
            anchor=anchors,
            start=f.to_shoulder(TARGETS[g.indices]),
            transform=(f.rotation, f.translation_m),
        )
        np.testing.assert_allclose(g.position, want, rtol=0, atol=1e-12)
        shape, offsets = g.rigid
        rate, period = 1.0 / float(g.t[1] - g.t[0]), pdmp.period_s_
        np.testing.assert_array_equal(
            strikes_hit_rigid(shape, offsets, TARGETS[g.indices], rate, period),
            strikes_hit(g.position, TARGETS[g.indices], rate, period),
        )
    # another start per target: the general form
    moved = planner.batch("hammering", "hammering", TARGETS, STARTS, "paper", derivatives=False)
    assert all(g.rigid is None for g in moved.groups if len(g.indices) > 1)


@pytest.mark.parametrize("brute_keys,entries", [(2000, 1 << 20), (2000, 7), (0, 1 << 20)])
def test_nearest_many_is_the_trees_nearest(monkeypatch, brute_keys: int, entries: int) -> None:
    from dmpbank.planning import _plan

    monkeypatch.setattr(_plan, "BRUTE_FORCE_KEYS", brute_keys)
    monkeypatch.setattr(_plan, "BRUTE_FORCE_ENTRIES", entries)
    planner = Planner(DATASET)
    for task, sub in (("handling-goods", "moving"), ("screwing", "screwing")):
        idx = planner.index(task, sub)
        dims = idx.tree.data.shape[1]
        query = np.random.default_rng(dims).uniform(-1.0, 1.0, (300, dims))
        distance, index = idx.nearest_many(query)
        want_distance, want_index = idx.tree.query(query)
        np.testing.assert_array_equal(index, want_index)
        np.testing.assert_allclose(distance, want_distance, rtol=1e-15, atol=0)
