"""Robot kinematics (Pinocchio): bundled URDFs, FK, IK within limits, trajectory IK."""
