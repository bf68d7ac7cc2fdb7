"""Robot kinematics with Pinocchio: bundled mesh-free URDFs, FK, IK within the joint limits.

``load_robot(name)`` builds the Franka Emika Panda (``panda``), the KUKA LBR iiwa 14 R820
(``iiwa14``) or the Universal Robots UR5e (``ur5e``) from the URDFs in ``dmpbank/robot/urdf``
(written from the makers' published kinematic parameters and limits), on a mount (planning frame
<- robot base) whose default makes the paper's whole evaluation workspace reachable with the
flange pointing down. ``solve_ik`` and ``ik_trajectory`` solve damped least squares on the
flange's frame Jacobian; a target that cannot be reached within the limits is reported with the
reason (and the waypoint), never returned as a solution. See ``docs/robot.md``.
"""

from dmpbank.robot._ik import ORIENTATIONS, IKResult, fk, fk_batch, solve_ik
from dmpbank.robot._model import (
    ROBOTS,
    Robot,
    default_mount,
    default_tool_quat,
    load_robot,
    pose_matrix,
    urdf_path,
)
from dmpbank.robot._reach import ReachabilityReport, check_reachability
from dmpbank.robot._trajectory import (
    FeasibilityReport,
    JointTrajectory,
    ik_trajectory,
    robot_feasibility,
    tool_orientations,
)

__all__ = [
    "ORIENTATIONS",
    "ROBOTS",
    "FeasibilityReport",
    "IKResult",
    "JointTrajectory",
    "ReachabilityReport",
    "Robot",
    "check_reachability",
    "default_mount",
    "default_tool_quat",
    "fk",
    "fk_batch",
    "ik_trajectory",
    "load_robot",
    "pose_matrix",
    "robot_feasibility",
    "solve_ik",
    "tool_orientations",
    "urdf_path",
]
