"""Method ``dmpbank``: the robust formulation, kept inside the workspace, shape kept.

Discrete sub-tasks
    The ``k`` nearest records' *robust* DMPs (no per-dimension division, lifts stay lifts) are
    rolled out; those that fit the workspace unchanged are blended (equal weights, in normalised
    time on the nearest one's clock: a convex combination of plans inside the box is inside it
    and reaches the goal), and where none fits, the one needing the least flattening is used.
    Blending five neighbours generalises better to an unseen person than the nearest one alone
    (leave-one-subject-out, ``evaluation._loo``). A plan is
    ``p = p_spring + F`` with ``p_spring`` the zero-forcing response (each axis moves
    monotonically from start to goal, so it lies in the box whenever they do) and ``F`` the
    forced part, both linear in the weights. Where ``p`` leaves the box, the forced part of
    that robot axis alone is scaled by the largest gain ``alpha_d`` in [0, 1] that keeps every
    sample inside (a closed form: the constraints are linear in ``alpha_d``). This is the
    nearest plan inside the box within the family that scales each axis's forcing, it always
    exists (``alpha = 0``), is computed only for the plans that leave the box, and is
    vectorised over all targets; a general quadratic program over all weights would flatten
    less but needs one solve per target. A blend of unchanged plans has deviation 0.
Hammering
    Among the ``k`` nearest records, each turned about the vertical to a few headings (as
    demonstrated first: a person hammers the same way facing another side), the first whose
    strikes fit: the nail stays the strike point and the oscillation is scaled about it by the
    largest amplitude ``r`` <= 1, and shifted by at most 5 mm per axis, that keep the plan
    inside (the plan is linear in both; :func:`fit_amplitude_and_shift`), provided ``r`` times
    the record's strike height is not below the smallest strike height demonstrated. Otherwise
    the target is refused, with the reason.
Screwing
    The tool is held at the screw and turned by the record's quaternion DMP on its limit cycle,
    its amplitude calibrated to the demonstrated rotation per cycle.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from dmpbank.dmp import DiscreteDMP, RhythmicDMP, RhythmicQuaternionDMP
from dmpbank.dmp._quaternion import LimitCycles
from dmpbank.dmp._system import _superpose, fold_transform, superposition_rows
from dmpbank.evaluation_grid import TOLERANCE_M, WORKSPACE_MAX, WORKSPACE_MIN, inside_box
from dmpbank.rotations import qmul, quat_to_rpy

if TYPE_CHECKING:
    from dmpbank.planning._frame import FrameMap
    from dmpbank.planning._plan import BatchResult, Planner, _CloudIndex

__all__ = ["fit_amplitude_and_shift", "improved_batch", "max_gain"]

FloatArray = NDArray[np.float64]

#: Candidates tried per target (nearest records by key).
N_CANDIDATES = 5
#: Headings about the vertical tried for each candidate, as demonstrated first.
HEADINGS_RAD: tuple[float, ...] = tuple(
    np.deg2rad([0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0, 180.0]).tolist()
)


def max_gain(base: FloatArray, delta: FloatArray, axis: tuple[int, ...]) -> FloatArray:
    """Largest ``a`` in [0, 1] with ``base + a * delta`` inside the workspace box.

    Parameters
    ----------
    base, delta : ndarray, shape (n, n_steps, 3)
        ``base`` must be inside (up to the tolerance).
    axis : tuple of int
        Axes reduced over: ``(1,)`` for one gain per robot axis, ``(1, 2)`` for one per plan.

    Returns
    -------
    gain : ndarray
        Shape (n, 3) or (n,).
    """
    lo = WORKSPACE_MIN - TOLERANCE_M / 2
    hi = WORKSPACE_MAX + TOLERANCE_M / 2
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        up = np.where(delta > 0, (hi - base) / delta, np.inf)
        down = np.where(delta < 0, (lo - base) / delta, np.inf)
    bound = np.minimum(up, down).min(axis=axis)
    out: FloatArray = np.clip(bound, 0.0, 1.0)
    return out


def _record_plans(
    planner: Planner,
    idx: _CloudIndex,
    record: int,
    goals: FloatArray,
    starts: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """A record's robust plans (robot frame) as rows and coefficients, and how far each must
    be flattened.

    Returns
    -------
    coef : ndarray, shape (m, 5, 3)
        Superposition coefficients (frame map folded in) of the plans to ``goals`` from
        ``starts`` (shoulder frame): ``rows @ coef[j]`` is plan ``j``.
    gain : ndarray, shape (m, 3)
        Per robot axis the gain of the forced part that keeps the plan inside (1: unchanged;
        :func:`max_gain`).
    need : ndarray, shape (m,)
        RMS distance (m) between the plan and the flattened one (0 where unchanged).
    """
    f = planner.frame
    dmp: DiscreteDMP = idx.dmp("robust", record)
    coef = fold_transform(dmp._coefficients(goals, starts), (f.rotation, f.translation_m))
    rows = dmp.response().position_rows
    plan = _superpose(rows, coef)  # (m, n, 3), a view of a time-major array
    gain = np.ones((len(coef), 3))
    need = np.zeros(len(coef))
    # inside with half the tolerance: where max_gain gives 1 for every axis (unchanged)
    bad = np.flatnonzero(~inside_box(plan.min(axis=1), plan.max(axis=1), TOLERANCE_M / 2))
    if bad.size:
        spring = _superpose(rows[:, :2], coef[bad, :2])
        forced = _superpose(rows[:, 2:], coef[bad, 2:])
        gain[bad] = max_gain(spring, forced, axis=(1,))
        need[bad] = np.sqrt(
            np.mean(np.sum(((1.0 - gain[bad, None, :]) * forced) ** 2, axis=2), axis=1)
        )
    return coef, gain, need


def _discrete(
    planner: Planner,
    idx: _CloudIndex,
    targets: FloatArray,
    starts: FloatArray,
    query: FloatArray,
    derivatives: bool,
) -> BatchResult:
    from dmpbank.planning._plan import Batch, BatchResult

    f = planner.frame
    n_targets = len(query)
    k = min(N_CANDIDATES, idx.cloud.n_records)
    distance, cand = idx.tree.query(query, k=k)
    distance, cand = distance.reshape(n_targets, k), cand.reshape(n_targets, k)
    goals_h, starts_h = f.to_shoulder(targets), f.to_shoulder(starts)
    # Every (target, candidate): how much it would have to be flattened (one product of the
    # record's rows per record; the gains only where a plan leaves the box).
    dev = np.empty((n_targets, k))
    gain = np.empty((n_targets, k, 3))
    coef = np.empty((n_targets, k, 5, 3))
    flat = cand.ravel()
    order = np.argsort(flat, kind="stable")
    records, first = np.unique(flat[order], return_index=True)
    for record, pairs in zip(records, np.split(order, first[1:]), strict=True):
        rows, cols = np.divmod(pairs, k)
        c, g, need = _record_plans(planner, idx, int(record), goals_h[rows], starts_h[rows])
        coef[rows, cols], gain[rows, cols], dev[rows, cols] = c, g, need
    # Blend (equal weights) the candidates that fit unchanged; where none does, take the one
    # that needs the least flattening (the nearer one on ties).
    fits = dev <= 1e-12
    weights = fits / np.maximum(fits.sum(axis=1, keepdims=True), 1)
    none = ~fits.any(axis=1)
    best = np.argmin(dev + 1e-6 * np.arange(k)[None, :], axis=1)
    weights[none] = 0.0
    weights[none, best[none]] = 1.0
    use = np.argmax(weights > 0, axis=1)
    owner = cand[np.arange(n_targets), use]  # the blend's clock
    # A blend of unchanged plans is not flattened; a flattened plan is used alone.
    deviation_all = np.where(none, dev[np.arange(n_targets), best], 0.0)
    # The forced part of each robot axis scaled by its gain (linear in the coefficients).
    coef[:, :, 2:, :] *= gain[:, :, None, :]
    n_out = 3 if derivatives else 1
    groups = []
    for record in np.unique(owner):
        sel = np.flatnonzero(owner == record)
        dmp: DiscreteDMP = idx.dmp("robust", int(record))
        n0, tau0 = len(dmp.t_), dmp.tau_
        total = np.zeros((n_out, n0, len(sel), 3))  # time-major, as every rollout
        use_rows, use_cols = np.nonzero(weights[sel] > 0)
        others = cand[sel[use_rows], use_cols]
        for other in np.unique(others):
            # every (target, candidate) of this group that blends this record: a target has a
            # record at most once among its candidates, so the rows are distinct
            pick = others == other
            rows, cols = use_rows[pick], use_cols[pick]
            sub = sel[rows]
            odmp: DiscreteDMP = idx.dmp("robust", int(other))
            tau = float(odmp.t_[-1] - odmp.t_[0])
            parts = superposition_rows(odmp.response(), odmp.alpha_z, odmp.beta_z, tau, derivatives)
            ratio = odmp.tau_ / tau0
            c = coef[sub, cols] * weights[sub, cols][:, None, None]
            flat_c = c.transpose(1, 0, 2).reshape(5, -1)
            for d, part in enumerate(parts):
                # resampled to the blend's clock: derivatives scale by the ratio of durations
                resampled = _resample_rows(part, n0) * ratio**d
                total[d, :, rows] += (resampled @ flat_c).reshape(n0, len(rows), 3).swapaxes(0, 1)
        weighted_gain = np.einsum("mk,mkd->md", weights[sel], gain[sel])
        out = total.transpose(0, 2, 1, 3)  # (n_out, m, n0, 3) views
        groups.append(
            Batch(
                sel,
                int(record),
                "robust",
                distance[sel, 0],
                dmp.t_ - dmp.t_[0],
                out[0],
                out[1] if derivatives else None,
                out[2] if derivatives else None,
                None,
                None,
                deviation_all[sel],
                weighted_gain,
            )
        )
    return BatchResult(groups, {})


def _resample_rows(rows: FloatArray, n: int) -> FloatArray:
    """(n_old, n_cols) -> (n, n_cols), linear in normalised time (both ends kept exactly)."""
    n_old = len(rows)
    if n_old == n:
        return rows
    i0, frac = _resampling(n_old, n)
    w = frac[0]
    out: FloatArray = rows[i0] * (1.0 - w) + rows[i0 + 1] * w
    return out


@lru_cache(maxsize=1024)
def _resampling(n_old: int, n: int) -> tuple[NDArray[np.intp], FloatArray]:
    """Left neighbours and weights of :func:`_resample_rows` (a handful of sizes recur)."""
    x = np.linspace(0.0, n_old - 1, n)
    i0 = np.minimum(np.floor(x).astype(np.intp), n_old - 2)
    frac = (x - i0)[None, :, None]
    i0.flags.writeable = False
    frac.flags.writeable = False
    return i0, frac


def _prefetch_cycles(planner: Planner, idx: _CloudIndex, records: list[int]) -> None:
    """The records' orientation limit cycles, integrated together (see ``limit_cycles``).

    For screwing the forcing amplitude is calibrated so that the cycle turns the tool about its
    axis by the demonstrated median rotation per cycle (the fitted average cycle of a human
    demonstration, whose cycles vary in period and size, turns by 0.88-1.06 of it): a second
    batched pass at amplitude ``demonstrated / obtained``.
    """
    todo = sorted({r for r in records if ("orientation-cycle", r) not in idx.cache})
    if not todo:
        return
    dmps: list[RhythmicQuaternionDMP] = [idx.dmp("orientation", r) for r in todo]
    problem = LimitCycles(dmps)
    cycles = problem.solve()
    if idx.cloud.family == "screwing":
        from dmpbank.evaluation._criteria import cycle_rotations_flat

        rates = np.array([1.0 / float(d.t_[1] - d.t_[0]) for d in dmps])
        periods = np.array([d.period_s_ for d in dmps])
        rotation, owner = cycle_rotations_flat(cycles, rates, periods)
        bounds = np.searchsorted(owner, np.arange(len(dmps) + 1))
        gains = []
        for i, r in enumerate(todo):
            mine = rotation[bounds[i] : bounds[i + 1]]
            obtained = float(np.median(mine)) if len(mine) else float("nan")
            demonstrated = float(idx.cloud.table["amplitude"][r])
            gains.append(demonstrated / obtained if obtained > 1e-9 else 1.0)
        cycles = problem.solve(gains)
    rot = planner.frame.rotation_quat_wxyz()
    for r, cycle in zip(todo, cycles, strict=True):
        quat = qmul(rot, cycle)
        idx.cache[("orientation-cycle", r)] = (quat, quat_to_rpy(quat))


def _orientation(
    planner: Planner, idx: _CloudIndex, record: int, grid: FloatArray, n: int
) -> tuple[FloatArray, FloatArray]:
    """The record's quaternion DMP on its limit cycle, in the robot frame, for ``n`` plans.

    The swing of the tool is kept as demonstrated even when the hammering amplitude is scaled
    (the wrist's rotation does not move the tool position here).
    """
    key = ("orientation-cycle", record)
    if key not in idx.cache:
        odmp: RhythmicQuaternionDMP = idx.dmp("orientation", record)
        quat = qmul(planner.frame.rotation_quat_wxyz(), odmp.rollout(grid))
        idx.cache[key] = (quat, quat_to_rpy(quat))
    quat, rpy = idx.cache[key]
    return np.broadcast_to(quat, (n, *quat.shape)), np.broadcast_to(rpy, (n, *rpy.shape))


def fit_amplitude_and_shift(
    a: FloatArray, q: FloatArray, w: FloatArray, max_shift_m: float, iterations: int = 60
) -> tuple[FloatArray, FloatArray]:
    """Largest amplitude ``r`` in [0, 1], and the smallest shift ``d``, that keep a plan inside.

    The plan is ``p(t) = a(t) + r q(t) + w(t) d`` (robot frame, every term linear): ``a`` the plan
    without oscillation, ``q`` the oscillation at full amplitude, ``w = 1 - spring`` the effect of
    moving the anchor by ``d`` (``|d_i| <= max_shift_m`` per axis). Where ``w = 0`` each sample
    bounds ``r`` from below or above (a closed form). Elsewhere, for a given ``r`` each axis
    allows the shifts ``[max_t L_t(r), min_t U_t(r)]`` with ``L_t``, ``U_t`` linear in ``r``; they
    are non-empty and meet ``[-max_shift_m, max_shift_m]`` exactly when three convex
    piecewise-linear functions of ``r`` are <= 0. The feasible ``r`` therefore form an interval
    (usually ``[0, r*]``: at ``r = 0`` the plan is at rest at the nail), and its right end is the
    root of their maximum ``G``, found by Newton's method from the right: on a convex
    piecewise-linear function the iterates decrease monotonically to the root and land on it
    after a few steps; a slope <= 0 where ``G > 0`` means no ``r`` fits. Vectorised over targets.

    Parameters
    ----------
    a, q : ndarray, shape (m, n_steps, 3)
    w : ndarray, shape (n_steps,)
    max_shift_m : float
    iterations : int
        At most this many Newton steps (it needs a handful).

    Returns
    -------
    r : ndarray, shape (m,)
        0 where no amplitude fits.
    shift : ndarray, shape (m, 3)
        The feasible shift closest to zero at ``r`` (0 where none fits).
    """
    lo_box = WORKSPACE_MIN - TOLERANCE_M / 2
    hi_box = WORKSPACE_MAX + TOLERANCE_M / 2
    free = w > 1e-9
    m = len(a)
    # Samples the shift cannot move: lo <= a + r q <= hi bounds r directly.
    fixed_a, fixed_q = a[:, ~free], q[:, ~free]
    with np.errstate(divide="ignore", invalid="ignore"):
        to_hi, to_lo = (hi_box - fixed_a) / fixed_q, (lo_box - fixed_a) / fixed_q
    rising, falling = fixed_q > 0, fixed_q < 0
    r_top = np.minimum(np.where(rising, to_hi, np.inf), np.where(falling, to_lo, np.inf)).min(
        axis=(1, 2), initial=1.0
    )
    r_bottom = np.maximum(np.where(rising, to_lo, -np.inf), np.where(falling, to_hi, -np.inf)).max(
        axis=(1, 2), initial=0.0
    )
    still = ~(rising | falling)
    fixed_ok = np.all(~still | ((fixed_a >= lo_box) & (fixed_a <= hi_box)), axis=(1, 2))
    # In shift units: L_t(r) = l0 - r k, U_t(r) = u0 - r k, with k = q / w.
    inv = 1.0 / w[free][None, :, None]
    l0 = (lo_box - a[:, free]) * inv
    u0 = (hi_box - a[:, free]) * inv
    k = q[:, free] * inv

    def bounds(r: FloatArray, rows: NDArray[np.intp]) -> tuple[FloatArray, ...]:
        """max L, min U (m', 3) and their slopes in r, at r (m',) for the given targets."""
        if not free.any():  # nothing to shift: no bound from it
            inf = np.full((len(rows), 3), np.inf)
            flat = np.zeros((len(rows), 3))
            return -inf, inf, flat, flat
        kk = k[rows]
        lower = l0[rows] - r[:, None, None] * kk
        upper = u0[rows] - r[:, None, None] * kk
        i_lo, i_up = lower.argmax(axis=1), upper.argmin(axis=1)  # (m', 3)
        at = np.arange(len(rows))[:, None], np.arange(3)[None, :]
        return (
            lower[at[0], i_lo, at[1]],
            upper[at[0], i_up, at[1]],
            -kk[at[0], i_lo, at[1]],
            -kk[at[0], i_up, at[1]],
        )

    def excess(r: FloatArray, rows: NDArray[np.intp]) -> tuple[FloatArray, FloatArray]:
        """The largest constraint value (<= 0: feasible) and its slope in r."""
        lower, upper, d_lower, d_upper = bounds(r, rows)
        g = np.concatenate([lower - upper, lower - max_shift_m, -max_shift_m - upper], axis=1)
        dg = np.concatenate([d_lower - d_upper, d_lower, -d_upper], axis=1)
        j = g.argmax(axis=1)
        at = np.arange(len(g))
        return g[at, j], dg[at, j]

    r = np.clip(r_top, 0.0, 1.0)
    possible = fixed_ok & (r_bottom <= r)
    active = np.flatnonzero(possible)
    for _ in range(iterations):
        if active.size == 0:
            break
        g, dg = excess(r[active], active)
        over = g > 0.0
        rows = active[over]
        hopeless = dg[over] <= 0.0  # G > 0 and not rising: its minimum is above 0
        possible[rows[hopeless]] = False
        rows, g, dg = rows[~hopeless], g[over][~hopeless], dg[over][~hopeless]
        # the step lands on the active piece's root, which is >= the right end (convexity)
        new = r[rows] - g / dg
        stalled = new >= r[rows]  # rounding: step the last ulps down
        new[stalled] = np.nextafter(r[rows][stalled], -np.inf)
        beyond = new < r_bottom[rows]  # the right end is below the fixed samples' bound
        possible[rows[beyond]] = False
        r[rows] = new
        active = rows[~beyond]
    lower, upper, _, _ = bounds(r, np.arange(m))
    lower = np.maximum(lower, -max_shift_m)
    upper = np.minimum(upper, max_shift_m)
    ok = possible & np.all(lower <= upper, axis=1) & (r >= 0.0)
    shift = np.where(ok[:, None], np.clip(0.0, lower, upper), 0.0)
    return np.where(ok, r, 0.0), shift


#: Hammering fades in over this many periods from the start at rest (no jump in acceleration,
#: which a robot could not follow; the paper's planner starts the full forcing at once).
ONSET_PERIODS = 1.0

#: Largest shift of the oscillation per robot axis (the strikes then land within ~9 mm of the
#: nail, inside the 15 mm criterion), metres.
MAX_SHIFT_M = 0.005


def _hammering(
    planner: Planner,
    idx: _CloudIndex,
    targets: FloatArray,
    starts: FloatArray,
    query: FloatArray,
    derivatives: bool,
) -> BatchResult:
    from dmpbank.planning._plan import Batch, BatchResult

    f = planner.frame
    amplitudes = np.asarray(idx.cloud.table["amplitude"], dtype=float)
    smallest = float(amplitudes.min())
    k = min(N_CANDIDATES, idx.cloud.n_records)
    distance, cand = idx.tree.query(query, k=k)
    distance, cand = distance.reshape(len(query), k), cand.reshape(len(query), k)
    pending = np.arange(len(targets))
    # target -> (record, key distance, amplitude r, shift (3,), heading)
    chosen: dict[int, tuple[int, float, float, FloatArray, float]] = {}
    needed: dict[int, float] = {}
    for j in range(k):
        if len(pending) == 0:
            break
        rec_j = cand[pending, j]
        still: list[int] = []
        for record in np.unique(rec_j):
            # this record's terms once, then its headings in turn for the targets left
            sel = pending[rec_j == record]
            a, q, w = _hammer_terms(f, idx, int(record), targets[sel], starts[sel])
            r_min = smallest / float(amplitudes[int(record)])
            left = np.arange(len(sel))
            # The first heading fits most targets; the others are tried together for the rest,
            # and each target takes the first one (in HEADINGS_RAD order) that fits.
            for headings in (HEADINGS_RAD[:1], HEADINGS_RAD[1:]):
                if len(left) == 0:
                    break
                n_h = len(headings)
                turned = np.concatenate([q[left] @ _rz(h).T for h in headings])
                r, shift = fit_amplitude_and_shift(
                    np.tile(a[left], (n_h, 1, 1)), turned, w, MAX_SHIFT_M
                )
                r = r.reshape(n_h, len(left))
                shift = shift.reshape(n_h, len(left), 3)
                fits = r >= r_min - 1e-12
                first = fits.argmax(axis=0)
                found = fits.any(axis=0)
                for col in np.flatnonzero(found):
                    t_i, h_i = int(sel[left[col]]), int(first[col])
                    chosen[t_i] = (
                        int(record),
                        float(distance[t_i, j]),
                        float(r[h_i, col]),
                        shift[h_i, col],
                        headings[h_i],
                    )
                for col in np.flatnonzero(~found):
                    t_i = int(sel[left[col]])
                    low = float(r[:, col].min() * amplitudes[int(record)])
                    needed[t_i] = min(needed.get(t_i, np.inf), low)
                left = left[~found]
            still.extend(int(t) for t in sel[left])
        pending = np.array(sorted(still), dtype=int)
    refused = {
        int(t_i): (
            f"no demonstrated hammering fits inside the workspace: the strikes could be at most "
            f"{needed[int(t_i)] * 1e3:.0f} mm high there, the smallest demonstrated is "
            f"{smallest * 1e3:.0f} mm (the {k} nearest records tried, each turned to "
            f"{len(HEADINGS_RAD)} headings about the vertical and shifted by up to "
            f"{MAX_SHIFT_M * 1e3:.0f} mm per axis)"
        )
        for t_i in pending
    }
    groups = []
    by_key: dict[tuple[int, float], list[int]] = {}
    for t_i, (record, _, _, _, heading) in chosen.items():
        by_key.setdefault((record, heading), []).append(t_i)
    records = sorted({rec for rec, _ in by_key})

    def orientation(record: int, heading: float) -> Callable[[], FloatArray]:
        def turned() -> FloatArray:
            # On first use (the hammering criteria never read it), all the batch's cycles at once.
            _prefetch_cycles(planner, idx, records)
            quat: FloatArray = qmul(_qz(heading), idx.cache[("orientation-cycle", record)][0])
            return quat

        return turned

    for (record, heading), members in sorted(by_key.items()):
        sel = np.array(sorted(members), dtype=np.intp)
        r = np.array([chosen[int(t)][2] for t in sel])
        shift = np.stack([chosen[int(t)][3] for t in sel])
        rot = _rz(heading)
        pdmp: RhythmicDMP = idx.dmp("position", record)
        offset = pdmp.anchor_ - idx.cloud.keys()[record]
        nails_h, starts_h = f.to_shoulder(targets[sel]), f.to_shoulder(starts[sel])
        grid = pdmp.t_
        onset = ONSET_PERIODS * pdmp.period_s_

        rest = _rolled(pdmp, nails_h, starts_h, 0.0, onset, derivatives)
        full = _rolled(pdmp, nails_h + offset, starts_h, 1.0, onset, derivatives)
        w = 1.0 - pdmp.spring_response(grid, onset_s=onset)
        ws = [w]
        if derivatives:
            ws.append(np.gradient(w, grid))
            ws.append(np.gradient(ws[1], grid))
        rr = r[:, None, None]
        terms = []
        for a0, a1, wk in zip(rest, full, ws, strict=True):
            osc = f.vectors_to_robot(a1 - a0) @ rot.T
            terms.append(rr * osc + wk[None, :, None] * shift[:, None, :])
        position = f.to_robot(rest[0]) + terms[0]
        velocity = f.vectors_to_robot(rest[1]) + terms[1] if derivatives else None
        acceleration = f.vectors_to_robot(rest[2]) + terms[2] if derivatives else None
        groups.append(
            Batch(
                sel,
                record,
                "position",
                np.array([chosen[int(t)][1] for t in sel]),
                grid - grid[0],
                position,
                velocity,
                acceleration,
                scale=r,
                orientation=orientation(record, heading),
            )
        )
    return BatchResult(groups, refused)


def _rolled(
    pdmp: RhythmicDMP,
    anchors: FloatArray,
    starts: FloatArray,
    amplitude: float,
    onset_s: float,
    derivatives: bool,
) -> tuple[FloatArray, ...]:
    """Faded-in rollouts on the record's grid: ``(position,)`` or with velocity and
    acceleration."""
    if derivatives:
        return pdmp.rollout(
            pdmp.t_, anchors, starts, amplitude=amplitude, derivatives=True, onset_s=onset_s
        )
    return (pdmp.rollout(pdmp.t_, anchors, starts, amplitude=amplitude, onset_s=onset_s),)


@lru_cache(maxsize=64)
def _rz(angle: float) -> FloatArray:
    """Rotation about the vertical, (3, 3), read-only (asked for per fit: a few headings)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    out.flags.writeable = False
    return out


def _qz(angle: float) -> FloatArray:
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])


def _hammer_terms(
    f: FrameMap, idx: _CloudIndex, record: int, nails: FloatArray, starts: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``a`` (no oscillation), ``q`` (the oscillation) and ``w`` of :func:`fit_amplitude_and_shift`.

    The anchor is ``nail + r offset`` (the strikes' lowest points stay at the nail) and the
    forcing is scaled by ``r``, so the plan is ``a + r q``; ``q`` is a free vector (robot
    frame) that may be turned about the vertical.
    """
    pdmp: RhythmicDMP = idx.dmp("position", record)
    offset = pdmp.anchor_ - idx.cloud.keys()[record]
    nails_h, starts_h = f.to_shoulder(nails), f.to_shoulder(starts)
    onset = ONSET_PERIODS * pdmp.period_s_
    p0 = pdmp.rollout(pdmp.t_, anchor=nails_h, start=starts_h, amplitude=0.0, onset_s=onset)
    p1 = pdmp.rollout(
        pdmp.t_, anchor=nails_h + offset, start=starts_h, amplitude=1.0, onset_s=onset
    )
    w = 1.0 - pdmp.spring_response(onset_s=onset)
    return f.to_robot(p0), f.vectors_to_robot(p1 - p0), w


def _screwing(
    planner: Planner,
    idx: _CloudIndex,
    targets: FloatArray,
    starts: FloatArray,
    query: FloatArray,
    derivatives: bool,
) -> BatchResult:
    from dmpbank.planning._plan import Batch, BatchResult

    distance, nearest = idx.nearest_many(query)
    groups = []
    _prefetch_cycles(planner, idx, [int(r) for r in np.unique(nearest)])
    for record in np.unique(nearest):
        sel = np.flatnonzero(nearest == record)
        odmp: RhythmicQuaternionDMP = idx.dmp("orientation", int(record))
        grid = odmp.t_
        n = len(sel)
        # The tool is held at the screw: one position per target, repeated in time.
        position = np.broadcast_to(targets[sel][:, None, :], (n, len(grid), 3))
        velocity = acceleration = None
        if derivatives:
            position = position.copy()
            velocity, acceleration = np.zeros_like(position), np.zeros_like(position)
        quat, rpy = _orientation(planner, idx, int(record), grid, n)
        groups.append(
            Batch(
                sel,
                int(record),
                "orientation",
                distance[sel],
                grid - grid[0],
                position,
                velocity,
                acceleration,
                quat,
                rpy,
            )
        )
    return BatchResult(groups, {})


def improved_batch(
    planner: Planner,
    idx: _CloudIndex,
    targets: FloatArray,
    starts: FloatArray,
    query: FloatArray,
    derivatives: bool = True,
) -> BatchResult:
    """Method ``dmpbank`` for one point cloud (see the module docstring).

    Without ``derivatives`` the plans have no velocities and accelerations (None), as for
    method ``paper``.
    """
    family = idx.cloud.family
    if family == "discrete":
        return _discrete(planner, idx, targets, starts, query, derivatives)
    if family == "hammering":
        return _hammering(planner, idx, targets, starts, query, derivatives)
    return _screwing(planner, idx, targets, starts, query, derivatives)
