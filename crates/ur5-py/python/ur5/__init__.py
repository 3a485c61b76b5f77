"""UR5 kinematics, a binding of the Rust crate ur5-core.

Conventions: metres and radians; poses are 4x4 homogeneous matrices (float64 NumPy arrays);
twists and Jacobian columns are (v, w), linear part first (Murray, Li & Sastry). Every invalid
input raises :class:`Ur5Error`, a :class:`ValueError` whose message names the argument.

>>> import numpy as np, ur5
>>> robot = ur5.Robot.ur5()
>>> q = np.array([0.1, -1.2, 1.4, -1.8, -1.5707963, 0.3])
>>> len(robot.ik(robot.fk(q)))
8
"""

from ._ur5 import (
    GRIPPER_LENGTH,
    UR5_URDF,
    IkSolution,
    Robot,
    Ur5Error,
    __version__,
    base_in_base_link,
    d_r3,
    d_so3,
    from_base_link,
    gripper_in_tool0,
    gripper_pose,
    to_base_link,
    tool0_goal,
)

__all__ = [
    "GRIPPER_LENGTH",
    "UR5_URDF",
    "IkSolution",
    "Robot",
    "Ur5Error",
    "__version__",
    "base_in_base_link",
    "d_r3",
    "d_so3",
    "from_base_link",
    "gripper_in_tool0",
    "gripper_pose",
    "to_base_link",
    "tool0_goal",
]
