"""dmpbank: a dataset of Dynamic Movement Primitives learned from working gestures, and a planner.

Stages (data flows one way): C3D trial -> Recording -> wrist pose -> filtered -> segments ->
DMP parameters -> dataset -> plan -> evaluation.

Subpackages
-----------
dmp           DMP core (discrete, rhythmic, orientation; exact batched rollout)
mocap         C3D reading, marker maps, shoulder frame, gap filling, filtering, residuals
protocol      the paper's recording protocol and a synthetic recorder
segmentation  sub-task boundaries from events or from the wrist speed profile
dataset       the HDF5 dataset: build, load, verify, info
planning      task + target -> Cartesian reference (methods ``paper`` and ``dmpbank``)
evaluation    Table I on the 990-target grid, leave-one-subject-out
export        CSV / JSON / YAML (ROS layouts) writers

Top level: :func:`plan` (``dmpbank.plan(task, subtask, target, start=None, dataset=None,
method="dmpbank")``), imported on first use.

Units are SI (metres, seconds, radians) everywhere; names carry them where they could be doubted
(``rate_hz``, ``position_m``, ``quat_wxyz``). Frames: the dataset lives in the human shoulder
frame (x forward, y left, z up); plans are in the robot's planning frame.
"""

from typing import Any

__version__ = "0.1.0"

__all__ = ["__version__", "plan"]


def __getattr__(name: str) -> Any:
    if name == "plan":
        from dmpbank.planning import plan

        return plan
    raise AttributeError(f"module 'dmpbank' has no attribute {name!r}")
