"""Task + target (+ start) -> Cartesian reference: the paper's planner (method ``paper``).

The paper's "DMP parameters selection + DMP computation" (its Fig. 2): the record whose lookup
key is nearest (a KD-tree per point cloud, in the robot frame) is integrated towards the new
target from the new start with the paper's learned parameters (classic formulation, LWR).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist

from dmpbank.dataset import PointCloud
from dmpbank.dmp import DiscreteDMP, RhythmicDMP, RhythmicQuaternionDMP
from dmpbank.dmp._discrete import classic_coefficients
from dmpbank.dmp._rhythmic import prefetch_responses, rhythmic_coefficients
from dmpbank.dmp._system import assemble, fold_transform
from dmpbank.errors import InputError
from dmpbank.evaluation_grid import P0, inside_workspace
from dmpbank.planning._frame import FrameMap, default_frame_map
from dmpbank.rotations import qmul_matrix, quat_to_rpy, rpy_to_quat
from dmpbank.tasks import check_ids

__all__ = ["METHODS", "Batch", "BatchResult", "Plan", "Planner", "attach_joints", "plan"]

FloatArray = NDArray[np.float64]

#: Planning methods: ``dmpbank`` (robust and workspace-safe, the default) and ``paper``.
METHODS: tuple[str, ...] = ("dmpbank", "paper")


class OutsideWorkspaceWarning(UserWarning):
    """The paper's method was asked for a target outside the evaluation workspace."""


@dataclass
class Plan:
    """A Cartesian reference in the robot base frame.

    Attributes
    ----------
    task, subtask, method : str
    t : ndarray, shape (n_steps,)
        Seconds from the start of the sub-task.
    position, velocity, acceleration : ndarray, shape (n_steps, 3)
        Metres, m/s, m/s^2 (the wrist, or the tool held at the wrist).
    quaternion : ndarray, shape (n_steps, 4) or None
        Orientation (w, x, y, z) of the tool or hand, robot frame; None for position-only
        sub-tasks.
    rpy : ndarray, shape (n_steps, 3) or None
        The same orientation as roll-pitch-yaw (fixed x-y-z), unwrapped.
    record : dict
        The dataset record used (its table row, index and variant).
    distance : float
        Distance between the query and the record's lookup key, metres.
    joints : ndarray, shape (n_steps, n_joints) or None
    joint_names : list of str or None
    """

    task: str
    subtask: str
    method: str
    t: FloatArray
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    quaternion: FloatArray | None
    rpy: FloatArray | None
    record: dict[str, Any]
    distance: float
    joints: FloatArray | None = None
    joint_names: list[str] | None = field(default=None)


def _point(value: Any, name: str) -> FloatArray:
    arr = np.asarray(value, dtype=float) if value is not None else None
    if arr is None or arr.shape != (3,):
        raise InputError(f"{name} must be three numbers (x, y, z) in metres, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {arr.tolist()}")
    return arr


#: Clouds of at most this many records find a batch's nearest keys by computing every
#: distance; larger ones ask the KD-tree.
BRUTE_FORCE_KEYS = 2000
#: Distances computed at once (queries per block = this / records).
BRUTE_FORCE_ENTRIES = 1 << 20


class _CloudIndex:
    """KD-tree over one point cloud's keys (robot frame) and lazily built DMPs."""

    def __init__(self, cloud: PointCloud, frame: FrameMap) -> None:
        self.cloud = cloud
        keys = cloud.keys()
        if len(keys) == 0:
            raise InputError(f"the dataset has no records for {cloud.task}/{cloud.subtask}")
        robot = frame.to_robot(keys.reshape(len(keys), -1, 3)).reshape(len(keys), -1)
        self.tree = cKDTree(robot)
        self._dmps: dict[tuple[str, int], Any] = {}
        #: Per-record derived objects (zero-forcing DMPs, limit cycles), keyed by (what, record).
        self.cache: dict[tuple[str, int], Any] = {}

    def nearest(self, query: FloatArray) -> tuple[int, float]:
        distance, index = self.tree.query(query)
        return int(index), float(distance)

    def nearest_many(self, query: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
        """The nearest key of each query (n, key_dims): distances (n,) and indices (n,).

        The same as ``tree.query(query)``. For a cloud of at most :data:`BRUTE_FORCE_KEYS`
        records every distance is computed (``scipy.spatial.distance.cdist``, each a sum of
        squares in coordinate order, as the tree's), in blocks of queries: faster than the
        tree there. Of equidistant keys the lowest index is taken.
        """
        keys = self.tree.data
        if len(keys) > BRUTE_FORCE_KEYS:
            distance, index = self.tree.query(query)
            return np.asarray(distance, dtype=float), np.asarray(index, dtype=np.intp)
        index = np.empty(len(query), dtype=np.intp)
        distance = np.empty(len(query))
        block = max(1, BRUTE_FORCE_ENTRIES // len(keys))
        for start in range(0, len(query), block):
            part = slice(start, start + block)
            d2 = cdist(query[part], keys, "sqeuclidean")
            index[part] = d2.argmin(axis=1)
            distance[part] = np.sqrt(d2[np.arange(len(d2)), index[part]])
        return distance, index

    def dmp(self, variant: str, index: int) -> Any:
        key = (variant, index)
        if key not in self._dmps:
            arrays = self.cloud.dmps[variant][index]
            kind = str(arrays["kind"])
            if kind == "discrete":
                self._dmps[key] = DiscreteDMP.from_arrays(arrays)
            elif kind == "rhythmic":
                self._dmps[key] = RhythmicDMP.from_arrays(arrays)
            elif kind == "rhythmic-quaternion":
                self._dmps[key] = RhythmicQuaternionDMP.from_arrays(arrays)
            else:
                raise InputError(f"record kind {kind!r} cannot be planned")
        return self._dmps[key]

    def row(self, index: int, variant: str) -> dict[str, Any]:
        out: dict[str, Any] = {"index": index, "variant": variant}
        for name, column in self.cloud.table.items():
            value = column[index]
            out[name] = value.tolist() if isinstance(value, np.ndarray) else _plain(value)
        return out


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode("utf-8")
    return value


class Planner:
    """Plans any sub-task of a dataset; keeps KD-trees and DMPs warm between calls.

    Parameters
    ----------
    dataset : Dataset
        A loaded dataset (:func:`dmpbank.dataset.load_dataset`).
    frame : FrameMap, optional
        Robot <- shoulder map; :func:`default_frame_map` by default.
    """

    def __init__(self, dataset: Any, frame: FrameMap | None = None) -> None:
        self.dataset = dataset
        self.frame = frame if frame is not None else default_frame_map()
        self._indices: dict[tuple[str, str], _CloudIndex] = {}

    def index(self, task: str, subtask: str) -> _CloudIndex:
        """The KD-tree and DMP cache of one point cloud."""
        check_ids(task, subtask)
        key = (task, subtask)
        if key not in self._indices:
            self._indices[key] = _CloudIndex(self.dataset.cloud(task, subtask), self.frame)
        return self._indices[key]

    def plan(
        self,
        task: str,
        subtask: str,
        target: Any,
        start: Any = None,
        method: str = "dmpbank",
    ) -> Plan:
        """Plan ``task/subtask`` to ``target`` from ``start`` (robot frame, metres).

        Parameters
        ----------
        task, subtask : str
        target : array_like, shape (3,)
            Goal (discrete), nail (hammering) or screw (screwing), robot frame.
        start : array_like, shape (3,), optional
            Initial position; the paper's p0 by default.
        method : {"dmpbank", "paper"}
            ``dmpbank`` refuses a target outside the evaluation workspace; ``paper`` warns.

        Returns
        -------
        Plan
        """
        check_ids(task, subtask)
        if method not in METHODS:
            raise InputError(f"unknown method {method!r}; valid methods: {', '.join(METHODS)}")
        target_r = _point(target, "target")
        start_r = P0.copy() if start is None else _point(start, "start")
        outside = [
            f"{name} {p.tolist()}"
            for name, p in (("target", target_r), ("start", start_r))
            if not inside_workspace(p[None, None])[0]
        ]
        if outside and method == "dmpbank":
            raise InputError(
                f"method dmpbank plans only inside the workspace x [-0.7, -0.45], "
                f"y [-0.35, 0.35], z [0, 0.5] m; {' and '.join(outside)} lie outside"
            )
        if not inside_workspace(target_r[None, None])[0]:
            warnings.warn(
                f"target {target_r.tolist()} lies outside the evaluation workspace",
                OutsideWorkspaceWarning,
                stacklevel=2,
            )
        result = self.batch(task, subtask, target_r[None], start_r[None], method)
        if result.refused:
            raise InputError(f"{task}/{subtask} to {target_r.tolist()}: {result.refused[0]}")
        g = result.groups[0]
        idx = self.index(task, subtask)
        assert g.velocity is not None and g.acceleration is not None
        return Plan(
            task,
            subtask,
            method,
            g.t,
            np.array(g.position[0]),
            np.array(g.velocity[0]),
            np.array(g.acceleration[0]),
            None if g.quaternion is None else np.array(g.quaternion[0]),
            None if g.rpy is None else np.array(g.rpy[0]),
            idx.row(g.record, g.variant),
            float(g.distance[0]),
        )

    def batch(
        self,
        task: str,
        subtask: str,
        targets: Any,
        starts: Any,
        method: str = "dmpbank",
        *,
        derivatives: bool = True,
    ) -> BatchResult:
        """Plan many targets at once, grouped by the record each one selects.

        Parameters
        ----------
        task, subtask : str
        targets : array_like, shape (n_targets, 3)
            Robot frame, metres.
        starts : array_like, shape (n_targets, 3) or (3,)
        method : str
            One of :data:`METHODS`.
        derivatives : bool
            Also compute velocities and accelerations (False leaves them None, for callers
            that judge positions only, such as :func:`evaluate
            <dmpbank.evaluation.evaluate>`).

        Returns
        -------
        BatchResult
            No groups for no targets.

        Raises
        ------
        InputError
            For an unknown method, targets that are not (n, 3), starts that do not broadcast
            to them, or a non-finite target or start (naming its row).
        """
        check_ids(task, subtask)
        if method not in METHODS:
            raise InputError(f"unknown method {method!r}; valid methods: {', '.join(METHODS)}")
        targets_r = np.atleast_2d(np.asarray(targets, dtype=float))
        if targets_r.ndim != 2 or targets_r.shape[1] != 3:
            raise InputError(
                f"targets must be (n, 3) points in metres, got shape {targets_r.shape}"
            )
        try:
            starts_r = np.broadcast_to(np.asarray(starts, dtype=float), targets_r.shape)
        except ValueError:
            raise InputError(
                f"starts must be one point or one per target {targets_r.shape}, got shape "
                f"{np.shape(starts)}"
            ) from None
        for name, arr in (("targets", targets_r), ("starts", starts_r)):
            bad = ~np.isfinite(arr).all(axis=1)
            if bad.any():
                i = int(np.argmax(bad))
                raise InputError(f"{name}[{i}] must be finite, got {arr[i].tolist()}")
        if len(targets_r) == 0:
            return BatchResult([], {})
        idx = self.index(task, subtask)
        if idx.cloud.family == "discrete":
            query = np.concatenate([starts_r, targets_r], axis=1)
        else:
            query = targets_r
        if method == "dmpbank":
            from dmpbank.planning._improved import improved_batch

            return improved_batch(self, idx, targets_r, starts_r, query, derivatives)
        distance, nearest = idx.nearest_many(query)
        records = np.unique(nearest)
        which = np.searchsorted(records, nearest)  # each target's record, as a position
        order = np.argsort(which, kind="stable")  # targets grouped by record, in query order
        bounds = np.searchsorted(which[order], np.arange(len(records) + 1))
        coef = self._paper_coefficients(idx, records, which, targets_r, starts_r)
        cycles = None if idx.cloud.family == "discrete" else _OrientationCycles(self, idx, records)
        groups = [
            self._rollout(
                idx,
                int(record),
                order[bounds[i] : bounds[i + 1]],
                targets_r,
                distance,
                derivatives,
                coef,
                cycles,
            )
            for i, record in enumerate(records)
        ]
        return BatchResult(groups, {})

    def _paper_coefficients(
        self,
        idx: _CloudIndex,
        records: NDArray[np.intp],
        which: NDArray[np.intp],
        targets: FloatArray,
        starts: FloatArray,
    ) -> FloatArray | None:
        """The superposition coefficients of every target's paper plan (robot frame out).

        For all targets at once (each with its record's demonstrated displacement or anchor
        offset), with the frame map folded in (:func:`~dmpbank.dmp._system.fold_transform`);
        a record's plans are then one matrix product of its response rows. None for screwing
        (the tool is held at the screw: nothing to superpose).
        """
        f = self.frame
        family = idx.cloud.family
        if family == "discrete":
            dmps: list[DiscreteDMP] = [idx.dmp("paper", int(r)) for r in records]
            goals, origins = f.to_shoulder(targets), f.to_shoulder(starts)
            if all(d.formulation == "classic" for d in dmps):
                d_demo = np.stack([d.goal_ - d.start_ for d in dmps])[which]
                coef = classic_coefficients(d_demo, goals, origins)
            else:
                coef = np.empty((len(targets), 5, 3))
                for i, d in enumerate(dmps):
                    sel = which == i
                    coef[sel] = d._coefficients(goals[sel], origins[sel])
        elif family == "hammering":
            pdmps: list[RhythmicDMP] = [idx.dmp("position-paper", int(r)) for r in records]
            prefetch_responses(pdmps, steady=False)  # what each rollout will superpose
            # the anchor lies above the nail as in the record, so the strikes reach it
            offset = (np.stack([d.anchor_ for d in pdmps]) - idx.cloud.keys()[records])[which]
            nails = f.to_shoulder(targets)
            coef = rhythmic_coefficients(nails + offset, None)
            # the initial error start - anchor as (start - nail) - offset: the same for every
            # target of a record when each starts at its nail (then its plans are one shape)
            coef[:, 1] = (f.to_shoulder(starts) - nails) - offset
        else:
            return None
        return fold_transform(coef, (f.rotation, f.translation_m))

    def _rollout(
        self,
        idx: _CloudIndex,
        record: int,
        sel: NDArray[np.intp],
        targets: FloatArray,
        distance: FloatArray,
        derivatives: bool,
        coef: FloatArray | None,
        cycles: _OrientationCycles | None,
    ) -> Batch:
        """The paper's plans of the targets ``sel`` that selected ``record`` (robot frame)."""
        family = idx.cloud.family
        vel = acc = None
        out: FloatArray | tuple[FloatArray, FloatArray, FloatArray]
        if family == "discrete":
            assert coef is not None
            dmp: DiscreteDMP = idx.dmp("paper", record)
            tau = float(dmp.t_[-1] - dmp.t_[0])
            out = assemble(dmp.response(), coef[sel], dmp.alpha_z, dmp.beta_z, tau, derivatives)
            pos, vel, acc = out if isinstance(out, tuple) else (out, None, None)
            return Batch(sel, record, "paper", distance[sel], dmp.t_ - dmp.t_[0], pos, vel, acc)
        n = len(sel)
        if family == "hammering":
            assert coef is not None
            variant = "position-paper"
            pdmp: RhythmicDMP = idx.dmp(variant, record)
            grid = pdmp.t_
            resp = pdmp.response(steady=False)
            mine = coef[sel]
            if not derivatives and np.array_equal(
                mine[:, 1:], np.broadcast_to(mine[0, 1:], mine[:, 1:].shape)
            ):
                # the same start relative to the anchor for every target: one shape, moved
                # rigidly by each target's anchor (the rows' first column is 1)
                shape = resp.position_rows[:, 1:] @ mine[0, 1:]
                return Batch(
                    sel,
                    record,
                    variant,
                    distance[sel],
                    grid - grid[0],
                    None,
                    None,
                    None,
                    orientation=self._orientation_of(cycles, idx, record),
                    rigid=(shape, mine[:, 0]),
                )
            out = assemble(resp, mine, pdmp.alpha_z, pdmp.beta_z, pdmp.tau_, derivatives)
            pos, vel, acc = out if isinstance(out, tuple) else (out, None, None)
        else:
            variant = "rpy-paper"
            grid = idx.dmp(variant, record).t_
            # The tool stays at the screw: one position per target, repeated in time.
            pos = np.broadcast_to(targets[sel][:, None, :], (n, len(grid), 3))
            if derivatives:
                pos = pos.copy()
                vel, acc = np.zeros_like(pos), np.zeros_like(pos)
        return Batch(
            sel,
            record,
            variant,
            distance[sel],
            grid - grid[0],
            pos,
            vel,
            acc,
            orientation=self._orientation_of(cycles, idx, record),
        )

    def _orientation_of(
        self, cycles: _OrientationCycles | None, idx: _CloudIndex, record: int
    ) -> Callable[[], FloatArray]:
        bank = cycles if cycles is not None else _OrientationCycles(self, idx, [record])

        def orientation() -> FloatArray:
            return bank(record)

        return orientation


class _OrientationCycles:
    """The paper method's orientation of each record of a screwing batch (robot frame).

    One per record, whatever the target: the record's ``rpy-paper`` DMP on its limit cycle,
    as quaternions. Computed for every record of the batch together when the first one is
    read (one conversion over all of them), and kept in the index's cache.
    """

    def __init__(self, planner: Planner, idx: _CloudIndex, records: Any) -> None:
        self.planner = planner
        self.idx = idx
        self.records = [int(r) for r in records]

    def __call__(self, record: int) -> FloatArray:
        cache = self.idx.cache
        if ("rpy-cycle", record) not in cache:
            todo = [r for r in self.records if ("rpy-cycle", r) not in cache]
            if record not in todo:
                todo.append(record)
            dmps = [self.idx.dmp("rpy-paper", r) for r in todo]
            prefetch_responses(dmps, steady=True)
            # each record's rollout on its limit cycle: the anchor plus the cycle's rows
            rpy = np.concatenate(
                [d.anchor_ + d.response(steady=True).position_rows[:, 2:] for d in dmps]
            )
            # the frame's rotation, left-multiplied: one small matrix product for all samples
            frame = qmul_matrix(self.planner.frame.rotation_quat_wxyz())
            quat = rpy_to_quat(rpy) @ frame.T
            quat.flags.writeable = False
            ends = np.cumsum([len(d.t_) for d in dmps])
            for r, part in zip(todo, np.split(quat, ends[:-1]), strict=True):
                cache[("rpy-cycle", r)] = part
        out: FloatArray = cache[("rpy-cycle", record)]
        return out


class Batch:
    """Plans of several targets that selected the same record.

    Attributes
    ----------
    indices : ndarray of int, shape (m,)
        Positions of these targets in the query.
    record : int
        Index of the record in its point cloud.
    variant : str
        The record's DMP variant used.
    distance : ndarray, shape (m,)
        Key distances, metres.
    t : ndarray, shape (n_steps,)
    position : ndarray, shape (m, n_steps, 3)
        May be a read-only view (a broadcast, or a transposed time-major array).
    velocity, acceleration : ndarray, shape (m, n_steps, 3) or None
        None when the batch was asked for without derivatives.
    quaternion : ndarray, shape (m, n_steps, 4) or None
    rpy : ndarray, shape (m, n_steps, 3) or None
        Given, or computed on first access from ``orientation`` (then read-only broadcasts of
        one orientation shared by the group).
    shape_deviation : ndarray, shape (m,) or None
        Method ``dmpbank``, discrete: RMS distance (m) from the record's unconstrained robust
        plan.
    scale : ndarray, shape (m, 3) or (m,) or None
        Method ``dmpbank``: the forcing gain per robot axis (discrete) or the amplitude
        (hammering) that kept the plan inside the workspace (1 = unchanged).
    orientation : callable, optional
        Returns the group's one orientation, a quaternion array (n_steps, 4); called only if
        ``quaternion`` or ``rpy`` is read (the paper's hammering criteria read neither, its
        screwing criteria only the quaternion).
    rigid : (ndarray (n_steps, 3), ndarray (m, 3)) or None
        Where every plan of the group is one shape moved rigidly, ``position[j] = shape +
        offsets[j]`` (the paper's hammering from the nail itself: the same start relative to
        the anchor for every target); the positions are then formed on first access, and
        judges may use the shape directly.
    """

    def __init__(
        self,
        indices: NDArray[np.intp],
        record: int,
        variant: str,
        distance: FloatArray,
        t: FloatArray,
        position: FloatArray | None,
        velocity: FloatArray | None,
        acceleration: FloatArray | None,
        quaternion: FloatArray | None = None,
        rpy: FloatArray | None = None,
        shape_deviation: FloatArray | None = None,
        scale: FloatArray | None = None,
        *,
        orientation: Callable[[], FloatArray] | None = None,
        rigid: tuple[FloatArray, FloatArray] | None = None,
    ) -> None:
        if position is None and rigid is None:
            raise ValueError("a Batch needs its positions or their rigid form")
        self.indices = indices
        self.record = record
        self.variant = variant
        self.distance = distance
        self.t = t
        self._position = position
        self.rigid = rigid
        self.velocity = velocity
        self.acceleration = acceleration
        self._quaternion = quaternion
        self._rpy = rpy
        self.shape_deviation = shape_deviation
        self.scale = scale
        self._orientation = orientation

    def __repr__(self) -> str:
        return (
            f"Batch(record={self.record}, variant={self.variant!r}, n_plans={len(self.indices)}, "
            f"n_steps={len(self.t)})"
        )

    @property
    def position(self) -> FloatArray:
        """Positions, robot frame, shape (m, n_steps, 3) (see the class docstring)."""
        if self._position is None:
            assert self.rigid is not None
            shape, offsets = self.rigid
            self._position = shape[None, :, :] + offsets[:, None, :]
        return self._position

    @property
    def quaternion(self) -> FloatArray | None:
        """Orientations (w, x, y, z), robot frame, shape (m, n_steps, 4), or None."""
        if self._quaternion is None and self._orientation is not None:
            quat = self._orientation()
            self._quaternion = np.broadcast_to(quat, (len(self.indices), *quat.shape))
        return self._quaternion

    @property
    def rpy(self) -> FloatArray | None:
        """The same as roll-pitch-yaw, shape (m, n_steps, 3), or None."""
        if self._rpy is None and self._orientation is not None:
            quat = self.quaternion
            assert quat is not None
            rpy = quat_to_rpy(quat[0])  # one orientation for the whole group
            self._rpy = np.broadcast_to(rpy, (len(self.indices), *rpy.shape))
        return self._rpy


@dataclass
class BatchResult:
    """Groups of plans, and the targets a method refused (index -> reason)."""

    groups: list[Batch]
    refused: dict[int, str]


@lru_cache(maxsize=4)
def _cached_planner(path: str, mtime_ns: int) -> Planner:
    from dmpbank.dataset import load_dataset

    return Planner(load_dataset(path))


def attach_joints(result: Plan, robot: Any, time_scale: float = 1.0) -> Plan:
    """Add the joint trajectory of ``robot`` (a name or a ``dmpbank.robot.Robot``) to a plan.

    IK along the whole plan, warm-started from waypoint to waypoint; the orientation, where the
    plan has one, turns the robot's default tool orientation as the hand turns
    (``dmpbank.robot.tool_orientations``). A plan the robot cannot follow within its joint
    position and velocity limits raises :class:`InputError` naming the waypoint and the reason
    (and, for a velocity limit, the slow-down that would make it feasible).

    Parameters
    ----------
    result : Plan
    robot : str or Robot
    time_scale : float
        Stretch the plan's time by this factor first (same path; velocities divided by it,
        accelerations by its square): human gestures are often faster than a robot's joints.
    """
    from dmpbank.robot import ik_trajectory, load_robot, tool_orientations

    k = float(time_scale)
    if not (np.isfinite(k) and k > 0):
        raise InputError(f"time scale must be a positive number, got {time_scale!r}")
    if k != 1.0:
        result.t = result.t * k
        result.velocity = result.velocity / k
        result.acceleration = result.acceleration / k**2
    rob = load_robot(robot) if isinstance(robot, str) else robot
    quats = None if result.quaternion is None else tool_orientations(rob, result.quaternion)
    traj = ik_trajectory(rob, result.position, quats, t=result.t)
    if not traj.success:
        hint = ""
        if traj.reason and "velocity limit" in traj.reason and traj.max_velocity_ratio > 1:
            hint = (
                f"; a time scale of {k * traj.max_velocity_ratio:.2f} (--time-scale) keeps "
                "every joint within its velocity limit"
            )
        raise InputError(
            f"{result.task}/{result.subtask}: the {robot if isinstance(robot, str) else 'robot'} "
            f"cannot follow this plan: {traj.reason}{hint}"
        )
    result.joints = traj.q
    result.joint_names = list(traj.joint_names)
    return result


def plan(
    task: str,
    subtask: str,
    target: Any,
    start: Any = None,
    dataset: Any = None,
    method: str = "dmpbank",
    *,
    robot: Any = None,
    time_scale: float = 1.0,
) -> Plan:
    """Plan a sub-task to a target with a dataset (the bundled one by default).

    Parameters
    ----------
    task, subtask : str
        Ids, e.g. ``"handling-goods", "moving"``.
    target : array_like, shape (3,)
        Robot frame, metres.
    start : array_like, shape (3,), optional
        Robot frame; the paper's p0 = (-0.5, 0.2, 0.15) m by default.
    dataset : str, Path, Dataset or Planner, optional
        The bundled ``default.h5`` by default. A path is loaded once and kept warm (the planner
        for the last few paths is cached, keyed by path and modification time).
    method : {"dmpbank", "paper"}
        ``dmpbank`` (default): robust formulation, never leaves the workspace (see
        ``docs/method.md``); ``paper``: the paper's planner.
    robot : {"panda", "iiwa14", "ur5e"} or Robot, optional
        Add the joint trajectory (:func:`attach_joints`).
    time_scale : float
        With ``robot``: stretch the plan's time first (:func:`attach_joints`).

    Returns
    -------
    Plan
    """
    if isinstance(dataset, Planner):
        planner = dataset
    elif dataset is None or isinstance(dataset, (str, Path)):
        from dmpbank.dataset import dataset_path

        path = dataset_path(dataset)
        planner = _cached_planner(str(path.resolve()), path.stat().st_mtime_ns)
    else:
        planner = Planner(dataset)
    result = planner.plan(task, subtask, target, start=start, method=method)
    return result if robot is None else attach_joints(result, robot, time_scale)
