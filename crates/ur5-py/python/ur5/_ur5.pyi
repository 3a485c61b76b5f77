"""Type stubs of the extension module ur5._ur5 (the Rust binding of ur5-core).

Conventions: metres and radians; poses are 4x4 homogeneous matrices; twists and Jacobian
columns are (v, w), linear part first. Array arguments accept anything NumPy converts to
float64 (lists, other dtypes, strided views); array results are fresh float64 arrays.
"""

import os
from typing import ClassVar, Final, Literal, Optional, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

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

__version__: Final[str]
UR5_URDF: Final[str]
"""The project's UR5 URDF (ROS base_link convention), written from the published DH values."""
GRIPPER_LENGTH: Final[float]
"""Distance from the flange to the gripper's tool centre point along tool0's z axis, metres."""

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

@final
class Robot:
    """A six-joint serial arm of revolute joints (immutable).

    Forward kinematics is the product of exponentials
    g_st(q) = exp(xi_1^ q1) ... exp(xi_6^ q6) g_st(0).
    """

    @staticmethod
    def ur5() -> Robot:
        """The UR5 from its DH table, in base (UR's DH frame 0), with analytic IK."""
    @staticmethod
    def from_urdf(
        path: Union[str, os.PathLike[str]],
        base_link: str = "base_link",
        tip_link: str = "tool0",
    ) -> Robot:
        """The chain from base_link to tip_link of the URDF file at path."""
    @staticmethod
    def from_urdf_str(
        xml: str,
        base_link: str = "base_link",
        tip_link: str = "tool0",
    ) -> Robot:
        """The chain from base_link to tip_link of a URDF document."""
    @property
    def name(self) -> str:
        """The model's name."""
    @property
    def joint_names(self) -> list[str]:
        """The joint names, base to tip."""
    @property
    def limits(self) -> NDArray[np.float64]:
        """Joint limits (6, 2): rows (lower, upper), radians."""
    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """Pose of tool0 in the base frame: q (6,) -> (4, 4); q (N, 6) -> (N, 4, 4)."""
    def body_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Body Jacobian, columns (v, w): q (6,) -> (6, 6); q (N, 6) -> (N, 6, 6)."""
    def space_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Space Jacobian, columns (v, w): q (6,) -> (6, 6); q (N, 6) -> (N, 6, 6)."""
    def frames(self, q: ArrayLike) -> NDArray[np.float64]:
        """Link frames in the base frame: q (6,) -> (6, 4, 4); q (N, 6) -> (N, 6, 4, 4)."""
    def manipulability(self, q: ArrayLike) -> dict[str, float]:
        """{"sigma_min", "inverse_condition", "det"} of the body Jacobian at q (6,)."""
    def ik(self, pose: ArrayLike, *, q6_preferred: float = 0.0) -> list[IkSolution]:
        """Every solution of fk(q) = pose (at most 8); [] when unreachable."""
    def ik_reason(self, pose: ArrayLike, *, q6_preferred: float = 0.0) -> Optional[str]:
        """Why ik(pose) lacks some or all branches, or None."""
    def ik_nearest(self, pose: ArrayLike, current: ArrayLike) -> Optional[IkSolution]:
        """The solution nearest to current within the joint limits, or None."""
    def ik_reference(
        self, pose: ArrayLike, *, q6_preferred: float = 0.0
    ) -> Optional[IkSolution]:
        """The reference project's selection among the solutions, or None."""
    def ik_batch(
        self, poses: ArrayLike, *, q6_preferred: float = 0.0
    ) -> list[list[IkSolution]]:
        """ik of each pose of (N, 4, 4), computed without the GIL."""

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

def base_in_base_link() -> NDArray[np.float64]:
    """g_base_link_base (4, 4): the rotation Rz(pi)."""

def to_base_link(pose: ArrayLike) -> NDArray[np.float64]:
    """A pose in base expressed in base_link: base_in_base_link() @ pose."""

def from_base_link(pose: ArrayLike) -> NDArray[np.float64]:
    """A pose in base_link expressed in base: inv(base_in_base_link()) @ pose."""
