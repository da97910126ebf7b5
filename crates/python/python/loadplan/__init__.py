"""loadplan: plans and proves the motions of industrial loading arms.

Robots from URDF (or xacro) files, forward and inverse kinematics, dynamics, certified
clearance checks and plans, from the same Rust crates as the ``loadplan`` command line.

Conventions: metres, radians, seconds. A pose is a 4x4 homogeneous matrix ``T_a_b``
(frame ``b`` in frame ``a``) or seven numbers ``[x, y, z, qx, qy, qz, qw]`` (a unit
quaternion, scalar last). Joint vectors are in the robot's active-joint order
(``Robot.joint_names``).
"""

from ._loadplan import (
    InputError,
    Plan,
    PlanningFailed,
    Robot,
    Scene,
    Task,
    Trajectory,
    check,
    clearance,
    plan,
)

__all__ = [
    "InputError",
    "Plan",
    "PlanningFailed",
    "Robot",
    "Scene",
    "Task",
    "Trajectory",
    "check",
    "clearance",
    "plan",
]
