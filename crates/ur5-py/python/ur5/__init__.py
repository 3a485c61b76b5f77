"""UR5 kinematics and control, a binding of the Rust crate ur5-core.

Controllers (ResolvedRate, TransposeJacobian, DampedLeastSquares, JointMove, CartesianLine, and
JacobianController running a rule written in Python) are iterators of Step with an Outcome at
the end; the Jacobian controllers head for a pose or follow a moving reference (Trajectory,
Waypoints, PoseFunction); move_place runs the move-and-place task, trace
draws an outline with the gripper tip, and sweep runs the task over many random start/target
pairs by each method with the summary of `ur5 sweep --json`.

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
    MOVE_PLACE_SEGMENTS,
    TRACE_SEGMENTS,
    UR5_URDF,
    CartesianLine,
    DampedLeastSquares,
    IkSolution,
    JacobianController,
    JointMove,
    MovePlaceResult,
    Outcome,
    PoseFunction,
    ResolvedRate,
    Robot,
    SegmentReport,
    Step,
    SweepResult,
    TraceResult,
    TraceSegment,
    Trajectory,
    TransposeJacobian,
    Ur5Error,
    Waypoints,
    __version__,
    base_in_base_link,
    d_r3,
    d_so3,
    from_base_link,
    gripper_in_tool0,
    gripper_pose,
    move_place,
    sweep_pair,
    to_base_link,
    tool0_goal,
    trace,
    tree_outline,
    write_mcap,
    plot,
)

from . import se3
from ._sweep import sweep

__all__ = [
    "se3",
    "GRIPPER_LENGTH",
    "MOVE_PLACE_SEGMENTS",
    "TRACE_SEGMENTS",
    "UR5_URDF",
    "CartesianLine",
    "DampedLeastSquares",
    "IkSolution",
    "JacobianController",
    "JointMove",
    "MovePlaceResult",
    "Outcome",
    "PoseFunction",
    "ResolvedRate",
    "Robot",
    "SegmentReport",
    "Step",
    "SweepResult",
    "TraceResult",
    "TraceSegment",
    "Trajectory",
    "TransposeJacobian",
    "Ur5Error",
    "Waypoints",
    "__version__",
    "base_in_base_link",
    "d_r3",
    "d_so3",
    "from_base_link",
    "gripper_in_tool0",
    "gripper_pose",
    "move_place",
    "sweep",
    "sweep_pair",
    "to_base_link",
    "tool0_goal",
    "trace",
    "tree_outline",
    "write_mcap",
    "plot",
]
