"""dmpbank: a dataset of Dynamic Movement Primitives learned from working gestures, and a planner.

Stages (data flows one way): C3D trial -> Recording -> wrist pose -> filtered -> segments ->
DMP parameters -> dataset -> plan -> evaluation.

Subpackages
-----------
dmp           DMP core (discrete, rhythmic, orientation; exact batched rollout)
mocap         C3D reading, marker maps, shoulder frame, gap filling, filtering
protocol      the paper's recording protocol and a synthetic recorder
segmentation  sub-task boundaries from events or from the wrist speed profile

Units are SI (metres, seconds, radians) everywhere; names carry them where they could be doubted
(``rate_hz``, ``position_m``, ``quat_wxyz``).
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
