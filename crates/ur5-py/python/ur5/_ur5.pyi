"""Type stubs of the extension module ur5._ur5 (the Rust binding of ur5-core).

Conventions: metres and radians; poses are 4x4 homogeneous matrices; twists and Jacobian
columns are (v, w), linear part first. Array arguments accept real numbers in anything NumPy
reads as an array (lists, boolean, integer and float dtypes, strided views); complex, datetime,
timedelta, object, string, bytes and structured arrays raise Ur5Error naming the argument.
Array results are fresh float64 arrays.
"""

import os
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, Final, Literal, Optional, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "from_ur_pose",
    "to_ur_pose",
    "se3_adjoint",
    "se3_exp",
    "se3_hat",
    "se3_inv",
    "se3_log",
    "se3_vee",
    "_sweep_chunk",
    "_sweep_job",
    "_sweep_merge",
    "write_mcap",
    "plot",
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
]

__version__: Final[str]
UR5_URDF: Final[str]
"""The project's UR5 URDF (ROS base_link convention), written from the published DH values."""
GRIPPER_LENGTH: Final[float]
"""Distance from the flange to the gripper's tool centre point along tool0's z axis, metres."""
MOVE_PLACE_SEGMENTS: Final[tuple[str, ...]]
"""The seven segment names of the move-and-place task, in order ("home -> above start", ...)."""
TRACE_SEGMENTS: Final[tuple[str, ...]]
"""The five segment names of the trace task, in order ("home -> approach", ..., "outline", ...)."""

class Ur5Error(ValueError):
    """Invalid input; the message starts with the name of the offending argument."""

@final
class IkSolution:
    """One inverse-kinematics solution: joint angles and the branch they lie on."""

    @property
    def q(self) -> NDArray[np.float64]:
        """The joint angles, radians, shape (6,) (a fresh copy)."""
    @property
    def shoulder(self) -> Literal["left", "right"]:
        """The side of the reach the shoulder offset lies on, seen from above."""
    @property
    def elbow(self) -> Literal["up", "down"]:
        """The elbow above or below the shoulder-wrist line."""
    @property
    def wrist(self) -> Literal["up", "down"]:
        """Wrist 3 (the wrist centre) above or below wrist 2 (level: "up" means farther out along the reach)."""
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]

_Model = Literal[
    "ur3", "ur5", "ur10", "ur3e", "ur5e", "ur7e", "ur8long", "ur10e", "ur12e", "ur15", "ur16e",
    "ur18", "ur20", "ur30",
]

@final
class Robot:
    """A six-joint serial arm of revolute joints (immutable; equal when built alike; pickles).

    Forward kinematics is the product of exponentials
    g_st(q) = exp(xi_1^ q1) ... exp(xi_6^ q6) g_st(0).
    """

    @staticmethod
    def ur5() -> Robot:
        """The UR5 from its DH table, in base (UR's DH frame 0), with analytic IK."""
    @staticmethod
    def ur(
        model: _Model,
        kinematics: Union[str, os.PathLike[str], None] = None,
        tool: Optional[ArrayLike] = None,
    ) -> Robot:
        """A Universal Robots arm by model name: its DH table, limits and speeds, analytic IK;
        with kinematics (a calibration YAML file), the arm's own calibrated chain; with tool
        (4×4, in tool0), that tool instead of the course gripper."""
    def with_tool(self, tool: ArrayLike) -> Robot:
        """The same robot carrying the tool whose centre point in tool0 is the 4×4 tool."""
    @property
    def tool(self) -> NDArray[np.float64]:
        """The tool centre point in tool0 (4×4), the course gripper by default."""
    def tool_pose(self, tool0_pose: ArrayLike) -> NDArray[np.float64]:
        """The tool's pose of a flange pose: tool0_pose @ tool."""
    def tool0_goal(self, tool_goal: ArrayLike) -> NDArray[np.float64]:
        """The flange goal that puts the tool at tool_goal: tool_goal @ inv(tool)."""
    @property
    def base_frame(self) -> str:
        """The frame every pose is in: "base" for Robot.ur, the first link for a URDF."""
    @property
    def calibration_hash(self) -> Optional[str]:
        """The calibration file's hash ("" without one), None without a calibration."""
    @staticmethod
    def from_urdf(
        path: Union[str, os.PathLike[str]],
        base_link: str = "base_link",
        tip_link: str = "tool0",
    ) -> Robot:
        """The chain from base_link to tip_link (any two links of one tree) of the URDF file at
        path."""
    @staticmethod
    def from_urdf_str(
        xml: str,
        base_link: str = "base_link",
        tip_link: str = "tool0",
    ) -> Robot:
        """The chain from base_link to tip_link (any two links of one tree) of a URDF
        document."""
    @property
    def name(self) -> str:
        """The model's name."""
    @property
    def joint_names(self) -> list[str]:
        """The joint names, base to tip."""
    @property
    def limits(self) -> NDArray[np.float64]:
        """Joint limits (6, 2): rows (lower, upper), radians."""
    @property
    def model(self) -> Optional[str]:
        """The Universal Robots model name, None for a URDF chain."""
    @property
    def max_speeds(self) -> NDArray[np.float64]:
        """The maximum joint speeds (6,), rad/s."""
    def with_max_speeds(self, speeds: ArrayLike) -> Robot:
        """This robot with other maximum joint speeds (6,), rad/s."""
    def fk(self, q: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.float64]:
        """Pose of tool0 in the base frame: q (6,) -> (4, 4); q (N, 6) -> (N, 4, 4).

        threads: None uses every core for large batches, 1 the calling thread only, k a pool
        of k threads."""
    def body_jacobian(self, q: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.float64]:
        """Body Jacobian, columns (v, w): q (6,) -> (6, 6); q (N, 6) -> (N, 6, 6).

        threads: None uses every core for large batches, 1 the calling thread only, k a pool
        of k threads."""
    def space_jacobian(self, q: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.float64]:
        """Space Jacobian, columns (v, w): q (6,) -> (6, 6); q (N, 6) -> (N, 6, 6).

        threads: None uses every core for large batches, 1 the calling thread only, k a pool
        of k threads."""
    def frames(self, q: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.float64]:
        """Link frames in the base frame: q (6,) -> (6, 4, 4); q (N, 6) -> (N, 6, 4, 4).

        threads: None uses every core for large batches, 1 the calling thread only, k a pool
        of k threads."""
    def manipulability(self, q: ArrayLike, *, threads: Optional[int] = None) -> dict[str, Any]:
        """{"sigma_min", "inverse_condition", "det"} of the body Jacobian: floats for q (6,),
        arrays (N,) for q (N, 6); threads as fk."""
    def check(
        self,
        q: ArrayLike,
        *,
        floor_margin: Optional[float] = None,
        singularity_threshold: Optional[float] = None,
        threads: Optional[int] = None,
    ) -> dict[str, Any]:
        """The controllers' safety checks at q (6,) or each row of q (N, 6).

        Keys: floor_points (the six point names), floor_heights ((6,) or (N, 6), m),
        joint_limit_margins ((6,) or (N, 6), rad, negative beyond a limit), sigma_min,
        inverse_condition, det (floats or (N,)), ok (bool or a bool array (N,)), violation (why
        not, as an abort says it, or None; a list for a batch). floor_margin (default 0.01 m)
        and singularity_threshold (default 0.003) as the controllers'; threads as fk."""
    def ik(self, pose: ArrayLike, *, q6_preferred: float = 0.0) -> list[IkSolution]:
        """Every solution of fk(q) = pose (at most 8); [] when unreachable."""
    def ik_reason(self, pose: ArrayLike, *, q6_preferred: float = 0.0) -> Optional[str]:
        """Why ik(pose) lacks some or all branches, or None."""
    def ik_unconverged(
        self, pose: ArrayLike, *, q6_preferred: float = 0.0
    ) -> list[tuple[str, str, str]]:
        """The (shoulder, elbow, wrist) branches whose refinement reached no solution of its own."""
    def ik_nearest(self, pose: ArrayLike, current: ArrayLike) -> Optional[IkSolution]:
        """The solution nearest to current within the joint limits, or None."""
    def ik_course(
        self, pose: ArrayLike, *, q6_preferred: float = 0.0
    ) -> Optional[IkSolution]:
        """The course project's selection among the solutions, or None."""
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def ik_batch(
        self, poses: ArrayLike, *, q6_preferred: float = 0.0, threads: Optional[int] = None
    ) -> list[list[IkSolution]]:
        """ik of each pose of (N, 4, 4), computed without the GIL; threads as fk."""
    def ik_array(
        self, poses: ArrayLike, *, q6_preferred: float = 0.0, threads: Optional[int] = None
    ) -> dict[str, NDArray[Any]]:
        """ik of each pose of (N, 4, 4) as arrays: q (N, 8, 6) (solution k of pose i at
        [i, k], in the order of ik; NaN where there is none), valid (N, 8) bool, and the labels
        shoulder, elbow, wrist as string arrays (N, 8) ("" where there is none); threads as fk."""

def d_so3(R: ArrayLike, Rd: ArrayLike) -> float:
    """Rotation distance ||R - Rd||_F of two rotation matrices (3, 3)."""

def d_r3(r: ArrayLike, rd: ArrayLike) -> float:
    """Position distance ||r - rd|| of two points (3,)."""

def gripper_in_tool0() -> NDArray[np.float64]:
    """g_tool0_gripper (4, 4): Rz(-pi/2) and the translation (0, 0, GRIPPER_LENGTH)."""

def tool0_goal(gripper_goal: ArrayLike) -> NDArray[np.float64]:
    """The tool0 pose putting the gripper at gripper_goal: gripper_goal @ inv(g_tool0_gripper)."""

def gripper_pose(tool0_pose: ArrayLike) -> NDArray[np.float64]:
    """The gripper pose of a tool0 pose: tool0_pose @ g_tool0_gripper."""

def from_ur_pose(p: ArrayLike) -> NDArray[np.float64]:
    """The pose (4, 4) of the pendant's p[x, y, z, rx, ry, rz] (6,)."""

def to_ur_pose(pose: ArrayLike) -> NDArray[np.float64]:
    """A pose (4, 4) as the pendant shows it, p[x, y, z, rx, ry, rz] (6,)."""

def se3_exp(xi: ArrayLike) -> NDArray[np.float64]:
    """e^(xi^) of twists (v, w): (6,) -> (4, 4), (N, 6) -> (N, 4, 4) (ur5.se3.exp)."""

def se3_log(g: ArrayLike) -> NDArray[np.float64]:
    """The twist (v, w) with e^(xi^) = g and |w| in [0, pi]: (4, 4) -> (6,), batched (ur5.se3.log)."""

def se3_adjoint(g: ArrayLike) -> NDArray[np.float64]:
    """Ad_g = [[R, p^ R], [0, R]]: (4, 4) -> (6, 6), batched (ur5.se3.adjoint)."""

def se3_inv(g: ArrayLike) -> NDArray[np.float64]:
    """The inverse rigid transform: (4, 4) -> (4, 4), batched (ur5.se3.inv)."""

def se3_hat(x: ArrayLike) -> NDArray[np.float64]:
    """(6,) -> the se(3) matrix (4, 4); (3,) -> the skew matrix (3, 3); batched (ur5.se3.hat)."""

def se3_vee(m: ArrayLike) -> NDArray[np.float64]:
    """The inverse of hat: (4, 4) -> (6,), (3, 3) -> (3,); batched (ur5.se3.vee)."""

def base_in_base_link() -> NDArray[np.float64]:
    """g_base_link_base (4, 4): the rotation Rz(pi)."""

def to_base_link(pose: ArrayLike) -> NDArray[np.float64]:
    """A pose in base expressed in base_link: base_in_base_link() @ pose."""

def from_base_link(pose: ArrayLike) -> NDArray[np.float64]:
    """A pose in base_link expressed in base: inv(base_in_base_link()) @ pose."""

# ----------------------------------------------------------------------------------------------
# Control

@final
class Step:
    """One control tick: the configuration reached at time t and how far it is from the goal.

    Arrays are fresh float64 copies.
    """

    @property
    def t(self) -> float:
        """Time since the controller started (s)."""
    @property
    def q(self) -> NDArray[np.float64]:
        """Joint angles (rad), shape (6,)."""
    @property
    def qd(self) -> NDArray[np.float64]:
        """Joint velocity over the tick (rad/s), shape (6,)."""
    @property
    def qdd(self) -> NDArray[np.float64]:
        """Joint acceleration over the tick, (qd - qd_prev)/dt (rad/s²), shape (6,)."""
    @property
    def pose(self) -> NDArray[np.float64]:
        """tool0 in base, shape (4, 4)."""
    @property
    def xi(self) -> NDArray[np.float64]:
        """Error twist (log(g_d^-1 g))^v from the goal at t to the tool, (v, w), shape (6,)."""
    @property
    def d_so3(self) -> float:
        """d_SO3 to the goal at t."""
    @property
    def d_r3(self) -> float:
        """d_R3 to the goal at t (m)."""
    @property
    def sigma_min(self) -> float:
        """Smallest singular value of the body Jacobian at q."""
    @property
    def inverse_condition(self) -> float:
        """Inverse condition number sigma_min / sigma_max of the body Jacobian at q."""
    @property
    def det(self) -> float:
        """|det J_b| at q."""
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]

_AbortReason = Literal[
    "singular", "floor", "joint_limit", "branch_jump", "motion_limit", "unreachable",
    "non_finite", "other",
]

@final
class Outcome:
    """How a controller (or a segment of the task) ended.

    kind is "converged", "aborted" or "step_budget"; for "aborted", reason names the cause and
    details holds its numbers:

    - "singular": {"measure": "sigma_min" | "inverse_condition" | "det", "value"}
    - "floor": {"point": "elbow" | "wrist 1" | ... | "gripper", "z"}
    - "joint_limit": {"joint" (1-based), "value"}
    - "branch_jump": {"joint" (1-based), "delta"}
    - "motion_limit": {"joint" (1-based), "quantity" ("acceleration" | "jerk"), "value"}
    - "unreachable": {"t"}
    - "non_finite": {}
    - "other": a cause this binding does not name yet ({}; message describes it)
    """

    @property
    def kind(self) -> Literal["converged", "aborted", "step_budget"]:
        """How the run ended."""
    @property
    def reason(self) -> Optional[_AbortReason]:
        """Why the run aborted, or None when it did not abort."""
    @property
    def details(self) -> dict[str, Union[float, int, str]]:
        """The numbers of the abort reason ({} when the run did not abort)."""
    @property
    def message(self) -> str:
        """The outcome in words: "converged", "step budget spent" or "aborted: <reason>"."""
    @property
    def converged(self) -> bool:
        """Whether the run converged."""
    @property
    def steps(self) -> int:
        """Steps yielded."""
    @property
    def d_so3(self) -> float:
        """d_SO3 to the goal at the last configuration."""
    @property
    def d_r3(self) -> float:
        """d_R3 to the goal at the last configuration (m)."""
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]

@final
class Trajectory:
    """Sampled tool0 poses (N, 4, 4) at times (N,) (s, at least 0, strictly increasing) for a
    controller to follow (the gripper's for the tasks' reference and transfer); between samples the SE(3) geodesic g_k exp(s log(g_k^-1 g_k+1)), the
    first pose held before the first time and the last from the last time (its end) on."""

    def __new__(cls, times: ArrayLike, poses: ArrayLike) -> Trajectory: ...
    @staticmethod
    def read_csv(path: Union[str, bytes, os.PathLike[str]]) -> Trajectory:
        """The trajectory in the CSV file at path, the form `ur5 trace --reference` reads: one
        timed gripper pose per line, t,x,y,z,rx,ry,rz (seconds from the start, then the pose in
        base as the teach pendant shows it; `t, p[x, y, z, rx, ry, rz]` reads the same). OSError
        for a file that cannot be read, Ur5Error naming the line for bad content."""
    @property
    def times(self) -> NDArray[np.float64]:
        """The sample times (s), shape (N,)."""
    @property
    def poses(self) -> NDArray[np.float64]:
        """The sampled poses, shape (N, 4, 4)."""
    @property
    def duration(self) -> float:
        """The last time (s)."""
    def pose(self, t: float) -> NDArray[np.float64]:
        """The pose (4, 4) at time t (s)."""

@final
class Waypoints:
    """A Cartesian tool0 path through points (N, 3) at speed (m/s), with the fixed rotation
    (3, 3; default pointing down, tool0's z along -z of base); the gripper's for the tasks'
    reference and transfer. Within acceleration or jerk limits (the default) it is run stopping
    at each corner over the limits' ramps, longer than duration."""

    def __new__(
        cls, points: ArrayLike, speed: float, rotation: Optional[ArrayLike] = None
    ) -> Waypoints: ...
    @property
    def points(self) -> NDArray[np.float64]:
        """The points, shape (N, 3)."""
    @property
    def duration(self) -> float:
        """The time the path takes (s)."""
    def pose(self, t: float) -> NDArray[np.float64]:
        """The pose (4, 4) at time t (s)."""

@final
class PoseFunction:
    """A reference given by function(t) -> tool0 pose (4, 4), for t from 0 to duration (s);
    the gripper's pose for the tasks' reference and transfer."""

    def __new__(cls, function: Callable[[float], ArrayLike], duration: float) -> PoseFunction: ...
    @property
    def duration(self) -> float:
        """The time the reference moves (s)."""
    def pose(self, t: float) -> NDArray[np.float64]:
        """The checked pose function(min(t, duration))."""

_Goal = Union[ArrayLike, Trajectory, Waypoints, PoseFunction]
"""A fixed tool0 pose (4, 4) or a moving reference."""

@final
class ResolvedRate:
    """Resolved-rate control towards a fixed tool0 goal: q <- q - K dt J_b^-1 xi per tick.

    Options left None take the preset's value: "precise" (K = 2 /s, 0.1 mm, 0.01 deg,
    20000 steps) or "course" (K = 0.2 /s, 2 cm, 1 deg, 200000 steps); dt 0.008 s,
    max_joint_speed 1 rad/s, max_joint_acceleration 5 rad/s² (the UR ROS 2 driver's MoveIt
    limit) and max_joint_jerk 50 rad/s³ (math.inf for none), singularity_threshold 0.003,
    floor_margin 0.01 m.
    rotation_tolerance is in radians.
    """

    def __new__(
        cls,
        robot: Robot,
        q0: ArrayLike,
        goal: _Goal,
        *,
        preset: Literal["precise", "course"] = "precise",
        gain: Optional[float] = None,
        dt: Optional[float] = None,
        position_tolerance: Optional[float] = None,
        rotation_tolerance: Optional[float] = None,
        max_steps: Optional[int] = None,
        max_joint_speed: Optional[float] = None,
        max_joint_acceleration: Optional[float] = None,
        max_joint_jerk: Optional[float] = None,
        singularity_threshold: Optional[float] = None,
        floor_margin: Optional[float] = None,
    ) -> ResolvedRate: ...
    def __iter__(self) -> ResolvedRate: ...
    def __next__(self) -> Step: ...
    @property
    def outcome(self) -> Optional[Outcome]:
        """How the run ended, or None while it has steps left."""
    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint angles (rad), shape (6,): q0 before the first step."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use, by keyword name (rotation_tolerance in radians)."""

@final
class TransposeJacobian:
    """Transpose-Jacobian control towards a fixed tool0 goal: q <- q - alpha J_b^T xi per tick.

    step="fixed": alpha = K dt; step="adaptive": Buss's alpha = <xi, J J^T xi> / |J J^T xi|^2.
    Presets: "precise" (K = 40 /s, 1 mm, 0.1 deg) or "course" (K = 0.4 /s, 5 cm, 5 deg);
    the other options as ResolvedRate.
    """

    def __new__(
        cls,
        robot: Robot,
        q0: ArrayLike,
        goal: _Goal,
        *,
        step: Literal["fixed", "adaptive"] = "fixed",
        preset: Literal["precise", "course"] = "precise",
        gain: Optional[float] = None,
        dt: Optional[float] = None,
        position_tolerance: Optional[float] = None,
        rotation_tolerance: Optional[float] = None,
        max_steps: Optional[int] = None,
        max_joint_speed: Optional[float] = None,
        max_joint_acceleration: Optional[float] = None,
        max_joint_jerk: Optional[float] = None,
        singularity_threshold: Optional[float] = None,
        floor_margin: Optional[float] = None,
    ) -> TransposeJacobian: ...
    def __iter__(self) -> TransposeJacobian: ...
    def __next__(self) -> Step: ...
    @property
    def outcome(self) -> Optional[Outcome]:
        """How the run ended, or None while it has steps left."""
    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint angles (rad), shape (6,): q0 before the first step."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use, by keyword name (rotation_tolerance in radians)."""

@final
class DampedLeastSquares:
    """Damped least squares towards a fixed tool0 goal: q <- q - K dt J^T (J J^T + l^2 I)^-1 xi.

    l^2 = damping_max^2 (1 - (sigma_min / damping_band)^2) inside the band, 0 outside: the arm
    slows down near a singularity instead of aborting. Presets and options as ResolvedRate,
    without singularity_threshold.
    """

    def __new__(
        cls,
        robot: Robot,
        q0: ArrayLike,
        goal: _Goal,
        *,
        preset: Literal["precise", "course"] = "precise",
        gain: Optional[float] = None,
        dt: Optional[float] = None,
        position_tolerance: Optional[float] = None,
        rotation_tolerance: Optional[float] = None,
        max_steps: Optional[int] = None,
        max_joint_speed: Optional[float] = None,
        max_joint_acceleration: Optional[float] = None,
        max_joint_jerk: Optional[float] = None,
        floor_margin: Optional[float] = None,
        damping_band: float = 0.05,
        damping_max: float = 0.05,
    ) -> DampedLeastSquares: ...
    def __iter__(self) -> DampedLeastSquares: ...
    def __next__(self) -> Step: ...
    @property
    def outcome(self) -> Optional[Outcome]:
        """How the run ended, or None while it has steps left."""
    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint angles (rad), shape (6,): q0 before the first step."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use, by keyword name (rotation_tolerance in radians)."""

@final
class JointMove:
    """A point-to-point move in joint space from q0 to q1, the last step exactly q1: Ruckig's
    time-optimal jerk-limited profile (the quintic without acceleration and jerk limits).

    Checked against the joint limits and the floor, not against singularities; errors are to
    fk(q1). Defaults: dt 0.008 s, max_steps 20000, max_joint_speed 1 rad/s,
    max_joint_acceleration 5 rad/s², max_joint_jerk 50 rad/s³ (math.inf for none), floor_margin
    0.01 m.
    """

    def __new__(
        cls,
        robot: Robot,
        q0: ArrayLike,
        q1: ArrayLike,
        *,
        dt: Optional[float] = None,
        max_steps: Optional[int] = None,
        max_joint_speed: Optional[float] = None,
        max_joint_acceleration: Optional[float] = None,
        max_joint_jerk: Optional[float] = None,
        floor_margin: Optional[float] = None,
    ) -> JointMove: ...
    def __iter__(self) -> JointMove: ...
    def __next__(self) -> Step: ...
    @property
    def outcome(self) -> Optional[Outcome]:
        """How the run ended, or None while it has steps left."""
    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint angles (rad), shape (6,): q0 before the first step."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use, by keyword name (rotation_tolerance in radians)."""
    @property
    def duration(self) -> float:
        """The duration of the whole move (s), a whole number of ticks."""

@final
class CartesianLine:
    """A straight tool path from fk(q0) to goal, solved by analytic IK at every tick.

    Needs Robot.ur5(). angular_speed None means 10 * speed. Aborts with "branch_jump",
    "unreachable", "floor" or "joint_limit"; errors are to the line's pose at each tick.
    Other defaults as JointMove.
    """

    def __new__(
        cls,
        robot: Robot,
        q0: ArrayLike,
        goal: ArrayLike,
        *,
        speed: float = 0.05,
        angular_speed: Optional[float] = None,
        dt: Optional[float] = None,
        max_steps: Optional[int] = None,
        max_joint_speed: Optional[float] = None,
        max_joint_acceleration: Optional[float] = None,
        max_joint_jerk: Optional[float] = None,
        floor_margin: Optional[float] = None,
    ) -> CartesianLine: ...
    def __iter__(self) -> CartesianLine: ...
    def __next__(self) -> Step: ...
    @property
    def outcome(self) -> Optional[Outcome]:
        """How the run ended, or None while it has steps left."""
    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint angles (rad), shape (6,): q0 before the first step."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use, by keyword name (rotation_tolerance in radians)."""
    @property
    def duration(self) -> float:
        """The duration of the whole path (s), a whole number of ticks."""

@final
class JacobianController:
    """A rule written in Python run by the stepper of the built-in controllers: each tick
    rule(q, J, xi, feedforward) -> dq (6,), then shaped into the limits, checked and yielded.

    goal as ResolvedRate's; options as ResolvedRate (its presets). An exception of the rule, or
    a value that is not six finite numbers (Ur5Error "rule: the value returned: ..."), is
    raised from the iteration (or the constructor, which asks for the first step).
    """

    def __new__(
        cls,
        robot: Robot,
        q0: ArrayLike,
        goal: _Goal,
        rule: Callable[
            [NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
            ArrayLike,
        ],
        *,
        preset: Literal["precise", "course"] = "precise",
        gain: Optional[float] = None,
        dt: Optional[float] = None,
        position_tolerance: Optional[float] = None,
        rotation_tolerance: Optional[float] = None,
        max_steps: Optional[int] = None,
        max_joint_speed: Optional[float] = None,
        max_joint_acceleration: Optional[float] = None,
        max_joint_jerk: Optional[float] = None,
        singularity_threshold: Optional[float] = None,
        floor_margin: Optional[float] = None,
        aborts_near_singularity: bool = True,
    ) -> JacobianController: ...
    def __iter__(self) -> JacobianController: ...
    def __next__(self) -> Step: ...
    @property
    def outcome(self) -> Optional[Outcome]:
        """How the run ended, or None while it has steps left."""
    @property
    def q(self) -> NDArray[np.float64]:
        """The current joint angles (rad), shape (6,): q0 before the first step."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use, by keyword name (rotation_tolerance in radians)."""

# ----------------------------------------------------------------------------------------------
# Move and place

@final
class SegmentReport:
    """How one segment of the move-and-place task ended."""

    @property
    def index(self) -> int:
        """The segment's index, 0...6, into MOVE_PLACE_SEGMENTS."""
    @property
    def name(self) -> str:
        """The segment's name, e.g. "above start -> start"."""
    @property
    def outcome(self) -> Outcome:
        """How its controller ended (errors of tool0 to the segment's tool0 goal)."""
    @property
    def steps(self) -> int:
        """Steps of the segment."""
    @property
    def sim_time(self) -> float:
        """Simulated time the segment took (s)."""
    @property
    def gripper_error(self) -> dict[str, float]:
        """{"d_so3", "d_r3"} of the gripper to the segment's gripper goal at its end."""
    @property
    def max_vertical_deviation(self) -> Optional[float]:
        """Vertical segments: largest horizontal distance from the line (m); else None."""
    @property
    def min_manipulability(self) -> float:
        """The smallest manipulability measure over the segment's steps."""

@final
class MovePlaceResult:
    """The result of move_place; repr shows the segments and the gst_1/gst_2 error table."""

    @property
    def t(self) -> NDArray[np.float64]:
        """Time of each tick from the start of the task (s), shape (N,)."""
    @property
    def q(self) -> NDArray[np.float64]:
        """Joint angles of each tick (rad), shape (N, 6)."""
    @property
    def segment(self) -> NDArray[np.int64]:
        """Segment index of each tick into MOVE_PLACE_SEGMENTS, shape (N,)."""
    @property
    def d_so3(self) -> NDArray[np.float64]:
        """d_SO3 of tool0 to the current segment's goal at each tick, shape (N,)."""
    @property
    def d_r3(self) -> NDArray[np.float64]:
        """d_R3 of tool0 to the current segment's goal at each tick (m), shape (N,)."""
    @property
    def errors(self) -> dict[str, Optional[dict[str, float]]]:
        """Gripper errors {"start": {"d_so3", "d_r3"}, "target": ...}; None if not reached."""
    @property
    def segments(self) -> list[SegmentReport]:
        """The reports of the segments that ran, in order."""
    @property
    def converged(self) -> bool:
        """Whether all seven segments converged."""
    @property
    def failure(self) -> Optional[str]:
        """Why the run stopped early, naming the segment; None when it converged."""
    @property
    def method(self) -> Literal["ik", "rr", "tj", "dls"]:
        """The method."""
    @property
    def preset(self) -> Literal["precise", "course"]:
        """The preset the settings started from."""
    @property
    def home_rule(self) -> Literal["average", "upright", "best"]:
        """How home was chosen (the option home)."""
    @property
    def free_motion(self) -> Literal["joint-path", "direct"]:
        """How the Jacobian methods moved between configurations (the option free_motion)."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use by keyword name, with approach_height and line_speed."""
    @property
    def home(self) -> NDArray[np.float64]:
        """The planned home configuration (rad), shape (6,)."""
    @property
    def steps(self) -> int:
        """Total number of ticks N."""
    @property
    def sim_time(self) -> float:
        """Total simulated time (s)."""
    @property
    def max_vertical_deviation(self) -> Optional[float]:
        """Largest horizontal distance from the vertical lines (m), or None."""
    @property
    def min_manipulability(self) -> Optional[float]:
        """Smallest manipulability measure over the run, or None without steps."""
    def __len__(self) -> int: ...
    def to_urscript(
        self,
        path: Union[str, os.PathLike[str]],
        *,
        lookahead_time: float = 0.1,
        gain: float = 300.0,
    ) -> None:
        """Writes a URScript program replaying the run on a UR controller (movej to the start,
        a servoj stream at the controller's period, stopj). Raises Ur5Error for a run that did
        not converge or has no acceleration and jerk limits, OSError for file faults."""
    def to_csv(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes t, q1..q6, qd1..qd6, qdd1..qdd6 per tick as CSV, from the start at rest."""
    def write_mcap(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the MCAP log of `ur5 move-place --out` to path, whole or not at all.

        Topics /tf, /scene/arm, /scene/path, /targets, /ur5/state, /joint_states, /events
        (protobuf messages, their schemas embedded). Runs without the GIL. Raises OSError, the subclass of its errno with
        filename set (FileNotFoundError for a missing directory, PermissionError,
        IsADirectoryError for a path naming no file), leaving path as it was.
        """
    def plot(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the figure of `ur5 move-place --plot` to path, a 1600x900 PNG.

        Whole or not at all, without the GIL; raises OSError as write_mcap.
        """

def move_place(
    start: Optional[ArrayLike] = None,
    target: Optional[ArrayLike] = None,
    method: Literal["ik", "rr", "tj", "dls"] = "tj",
    *,
    preset: Literal["precise", "course"] = "precise",
    gain: Optional[float] = None,
    dt: Optional[float] = None,
    position_tolerance: Optional[float] = None,
    rotation_tolerance: Optional[float] = None,
    max_steps: Optional[int] = None,
    max_task_steps: Optional[int] = None,
    max_joint_speed: Optional[float] = None,
    max_joint_acceleration: Optional[float] = None,
    max_joint_jerk: Optional[float] = None,
    singularity_threshold: Optional[float] = None,
    floor_margin: Optional[float] = None,
    approach_height: float = 0.10,
    line_speed: Optional[float] = None,
    home: Literal["average", "upright", "best"] = "average",
    free_motion: Literal["joint-path", "direct"] = "joint-path",
    robot: Optional[Robot] = None,
    transfer: Union[Trajectory, Waypoints, PoseFunction, None] = None,
) -> MovePlaceResult:
    """Plans and runs the move-and-place task with the CLI's defaults (without the GIL).

    start, target: gripper poses (4, 4) in base or positions (3,) pointing down; None gives
    (0.30, -0.45, 0.05) and (-0.30, -0.45, 0.05) m on the UR5, x and y scaled by the reach of
    another robot (robot: None is the UR5). home: "average" (the course project's
    lifted mean of the above-pose configurations), "upright" (facing the goals) or "best" (the
    safest of five candidates). free_motion: "joint-path" (rr, tj and dls follow the joint
    move's tool path between configurations) or "direct" (straight for the next pose).
    max_task_steps (default 1,000,000) bounds the ticks of the whole task: a task estimated to
    take more raises Ur5Error before any motion, a run that reaches it stops. Planning errors
    raise Ur5Error; a run that stops on the way returns with converged False.

    transfer: your own way from above the start to above the target (gripper poses in base,
    t = 0 at the segment's start, its ends the above-poses within 1e-6 m and rad), followed by
    every method instead of the free motion; Waypoints and a PoseFunction are sampled at every
    tick before any motion. Checked before motion like the trace's outline.
    """

# ----------------------------------------------------------------------------------------------
# Sweep

_Method = Literal["ik", "rr", "tj", "dls"]

@final
class SweepResult:
    """The result of sweep; repr shows each method's success rate and failures."""

    @property
    def summary(self) -> dict[str, Any]:
        """The JSON object of `ur5 sweep --json` as a fresh dict.

        Keys: n, feasible, seed, preset, home, free_motion, methods ({METHOD: {success_rate,
        tasks, aborts, d_r3, d_so3, steps, compute_time, max_vertical_deviation}}), each
        quantile entry {median, p95, max} or None. Only compute_time varies between runs.
        """
    def to_dict(self) -> dict[str, Any]:
        """The summary, as `summary`."""
    @property
    def n(self) -> int:
        """The number of pairs drawn."""
    @property
    def seed(self) -> int:
        """The seed of the pairs."""
    @property
    def feasible(self) -> int:
        """The number of feasible pairs, those the methods ran on."""
    @property
    def infeasible(self) -> list[int]:
        """The indices of the infeasible pairs, in order."""
    @property
    def methods(self) -> list[_Method]:
        """The methods run, in order."""
    @property
    def tasks(self) -> list[dict[str, Any]]:
        """Every task of the feasible pairs, in pair order, as fresh dicts.

        Keys: index, method, outcome ("converged", an abort reason, "step_budget",
        "start_error" or "unplannable"), start_d_so3, start_d_r3, target_d_so3, target_d_r3
        (None where not reached), steps, max_vertical_deviation, compute_time, message (the
        planner's refusal for "unplannable", else None).
        """

def sweep(
    *,
    n: int = 1000,
    seed: int = 1,
    methods: Sequence[_Method] = ("ik", "rr", "tj", "dls"),
    preset: Literal["precise", "course"] = "precise",
    home: Literal["average", "upright", "best"] = "best",
    free_motion: Literal["joint-path", "direct"] = "joint-path",
    max_joint_acceleration: Optional[float] = None,
    max_joint_jerk: Optional[float] = None,
    robot: Optional[Robot] = None,
    threads: Optional[int] = None,
) -> SweepResult:
    """Runs move_place over n random start/target pairs by each method, on all cores.

    The summary equals `ur5 sweep --json` with the same options. Pair i depends only on
    (seed, i). Runs without the GIL (threads: None every core, k a pool of k threads); called
    from the main thread, Ctrl-C stops it within about one pair and raises KeyboardInterrupt.
    Bad input raises Ur5Error naming the argument.
    """

def sweep_pair(
    seed: int, index: int, *, robot: Optional[Robot] = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The gripper's start and target poses (4, 4) in base of pair index of the sweep with seed."""

def _sweep_job(
    *,
    n: int = 1000,
    seed: int = 1,
    methods: Sequence[_Method] = ("ik", "rr", "tj", "dls"),
    preset: Literal["precise", "course"] = "precise",
    home: Literal["average", "upright", "best"] = "best",
    free_motion: Literal["joint-path", "direct"] = "joint-path",
    max_joint_acceleration: Optional[float] = None,
    max_joint_jerk: Optional[float] = None,
    robot: Optional[Robot] = None,
) -> tuple[int, bytes]:
    """The pair count and the job (bytes) of a sweep shared out to an executor."""

def _sweep_chunk(job: bytes, start: int, stop: int, *, threads: Optional[int] = None) -> bytes:
    """The results (bytes) of pairs start..stop of a sweep job."""

def _sweep_merge(job: bytes, chunks: Sequence[bytes]) -> SweepResult:
    """The SweepResult of a job from its chunks' results, covering its pairs once each."""

# ----------------------------------------------------------------------------------------------
# Trace

@final
class TraceSegment:
    """How one segment of the trace task ended."""

    @property
    def index(self) -> int:
        """The segment's index, 0...4, into TRACE_SEGMENTS."""
    @property
    def name(self) -> str:
        """The segment's name, e.g. "outline"."""
    @property
    def outcome(self) -> Outcome:
        """How its controller ended (errors of tool0 to the segment's tool0 goal)."""
    @property
    def steps(self) -> int:
        """Steps of the segment."""
    @property
    def sim_time(self) -> float:
        """Simulated time the segment took (s)."""

@final
class TraceResult:
    """The result of trace; repr shows the segments and the figures of merit."""

    @property
    def t(self) -> NDArray[np.float64]:
        """Time of each tick from the start of the task (s), shape (N,)."""
    @property
    def q(self) -> NDArray[np.float64]:
        """Joint angles of each tick (rad), shape (N, 6)."""
    @property
    def segment(self) -> NDArray[np.int64]:
        """Segment index of each tick into TRACE_SEGMENTS, shape (N,)."""
    @property
    def tip(self) -> NDArray[np.float64]:
        """The gripper tip in base at each tick (m), shape (N, 3)."""
    @property
    def outline(self) -> NDArray[np.float64]:
        """The outline's points placed in base (m), shape (M, 3)."""
    @property
    def segments(self) -> list[TraceSegment]:
        """The reports of the segments that ran, in order."""
    @property
    def converged(self) -> bool:
        """Whether all five segments converged."""
    @property
    def failure(self) -> Optional[str]:
        """Why the run stopped early, naming the segment; None when it converged."""
    @property
    def max_deviation(self) -> float:
        """Largest distance of the tip from the outline over the outline segment (m)."""
    @property
    def rms_deviation(self) -> float:
        """Root-mean-square distance of the tip from the outline over the outline segment (m)."""
    @property
    def max_rot_error(self) -> float:
        """Largest angle of the gripper from its fixed orientation over the outline (rad)."""
    @property
    def method(self) -> Literal["ik", "rr", "tj", "dls"]:
        """The method."""
    @property
    def preset(self) -> Literal["precise", "course"]:
        """The preset the settings started from."""
    @property
    def settings(self) -> dict[str, float]:
        """The settings in use by keyword name, with speed, approach_distance and scale."""
    @property
    def plane(self) -> Literal["xz", "yz", "xy"]:
        """The drawing plane (unused for base-frame points)."""
    @property
    def closed(self) -> bool:
        """Whether the last point was joined back to the first."""
    @property
    def home(self) -> NDArray[np.float64]:
        """The planned home configuration (rad), shape (6,)."""
    @property
    def steps(self) -> int:
        """Total number of ticks N."""
    @property
    def sim_time(self) -> float:
        """Total simulated time (s)."""
    @property
    def points(self) -> int:
        """The number of points of the outline, M."""
    def to_dict(self) -> dict[str, Union[str, bool, int, float]]:
        """The figures of merit under the JSON keys of `ur5 trace`.

        Keys: method, converged, points, steps, sim_time, max_deviation, rms_deviation,
        max_rot_error (metres and radians).
        """
    def __len__(self) -> int: ...
    def to_urscript(
        self,
        path: Union[str, os.PathLike[str]],
        *,
        lookahead_time: float = 0.1,
        gain: float = 300.0,
    ) -> None:
        """Writes a URScript program replaying the run on a UR controller (movej to the start,
        a servoj stream at the controller's period, stopj). Raises Ur5Error for a run that did
        not converge or has no acceleration and jerk limits, OSError for file faults."""
    def to_csv(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes t, q1..q6, qd1..qd6, qdd1..qdd6 per tick as CSV, from the start at rest."""
    def write_mcap(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the MCAP log of `ur5 trace --out` to path, whole or not at all.

        Topics /tf, /scene/arm, /scene/path, /targets, /ur5/state, /joint_states, /events
        (protobuf messages, their schemas embedded), the desired outline in /scene/path. Runs without the GIL. Raises
        OSError, the subclass of its errno with filename set (FileNotFoundError for a missing
        directory, PermissionError, IsADirectoryError for a path naming no file), leaving path
        as it was.
        """
    def plot(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the figure of `ur5 trace --plot` to path, a 1600x900 PNG.

        Whole or not at all, without the GIL; raises OSError as write_mcap.
        """

def trace(
    path: Union[str, os.PathLike[str], None] = None,
    *,
    shape: Optional[Literal["tree"]] = None,
    points: Optional[ArrayLike] = None,
    reference: Union[Trajectory, Waypoints, PoseFunction, None] = None,
    closed: Optional[bool] = None,
    plane: Literal["xz", "yz", "xy"] = "xz",
    origin: Optional[ArrayLike] = None,
    scale: Optional[float] = None,
    method: Literal["ik", "rr", "tj", "dls"] = "rr",
    speed: Optional[float] = None,
    approach_distance: float = 0.05,
    preset: Literal["precise", "course"] = "precise",
    gain: Optional[float] = None,
    dt: Optional[float] = None,
    position_tolerance: Optional[float] = None,
    rotation_tolerance: Optional[float] = None,
    max_steps: Optional[int] = None,
    max_task_steps: Optional[int] = None,
    max_joint_speed: Optional[float] = None,
    max_joint_acceleration: Optional[float] = None,
    max_joint_jerk: Optional[float] = None,
    singularity_threshold: Optional[float] = None,
    floor_margin: Optional[float] = None,
    robot: Optional[Robot] = None,
) -> TraceResult:
    """Traces an outline with the gripper tip, its orientation fixed (without the GIL).

    The outline, at most one of: path (a CSV file of x,y or x,y,z lines, metres), points
    ((N, 2) in the drawing plane or (N, 3) in base), shape "tree" (the default). closed: None
    is True for the tree, False otherwise. A planar outline is placed by plane, origin (None:
    (0, -0.45, 0.15) m on the UR5) and scale (None: 1 on the UR5); on another robot (robot: None
    is the UR5) x, y of the origin and the scale are multiplied by its reach over the UR5's. speed None: 0.05 m/s, 0.005 for "tj". Bad input raises
    Ur5Error (naming the CSV line, or the points out of reach); a file that cannot be read
    raises its OSError (FileNotFoundError). A run that stops returns with converged False.

    reference, instead of an outline: gripper poses in base as a Trajectory or a PoseFunction
    (called at every tick before any motion), traced at its own timing and approached along
    the pen axes of its ends, the figures of merit taken from where the reference is at each
    tick; or Waypoints, traced like base points at their speed and rotation. plane, closed,
    origin and scale do not apply to it.
    """

# ----------------------------------------------------------------------------------------------
# Logs and figures of any trajectory

def write_mcap(
    path: Union[str, os.PathLike[str]],
    t: ArrayLike,
    q: ArrayLike,
    *,
    robot: Optional[Robot] = None,
    goal: Optional[ArrayLike] = None,
    desired: Optional[ArrayLike] = None,
) -> None:
    """Writes the MCAP log of joint configurations q (N, 6) at times t (N,) (increasing, from
    0) of robot (the UR5 by default), as the tasks' logs: velocities and accelerations the
    finite differences from rest at q[0], errors of tool0 to goal (a tool0 pose (4, 4); the
    last pose by default), desired (M, 3) a path of the tool's centre point drawn beside the
    one it ran. Whole or not at all; OSError for file faults."""

def plot(
    path: Union[str, os.PathLike[str]],
    t: ArrayLike,
    q: ArrayLike,
    *,
    robot: Optional[Robot] = None,
    goal: Optional[ArrayLike] = None,
    desired: Optional[ArrayLike] = None,
) -> None:
    """Writes the figure (PNG, 1600x900) of the trajectory of write_mcap's arguments: the arm
    at the start and the end with the tool path in 3-D, and tool0's errors to the goal."""

def tree_outline() -> NDArray[np.float64]:
    """The built-in Christmas tree: 25 corners of a closed polygon (m), shape (25, 2)."""
