//! The frame vocabulary and the fixed transforms between frames.
//!
//! A pose written `g_a_b` is the pose of frame b in frame a: it maps b-coordinates to
//! a-coordinates, and poses compose as g_a_c = g_a_b · g_b_c.

use nalgebra::{Rotation3, Translation3, Vector3};

use crate::Pose;

/// Frames the project speaks of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Frame {
    /// The UR controller's base frame, DH frame 0: z up along joint 1, origin on the mounting
    /// face. The floor is the plane z = 0. Every pose of the core is given in it.
    Base,
    /// The base frame of ROS URDFs: `base` turned by π about z ([`base_in_base_link`]).
    BaseLink,
    /// The flange, DH frame 6.
    Tool0,
    /// The tool centre point of the robot's tool ([`crate::Robot::tool`]), by default the
    /// course gripper's, [`gripper_in_tool0`] in `tool0`.
    Gripper,
}

impl Frame {
    /// The frames a pose of the arm's end can be asked in: the flange and the gripper.
    pub const TIPS: [Self; 2] = [Self::Tool0, Self::Gripper];
}

impl crate::Choice for Frame {
    const WHAT: &'static str = "frame";
    const ALL: &'static [Self] = &[Self::Base, Self::BaseLink, Self::Tool0, Self::Gripper];

    fn name(self) -> &'static str {
        match self {
            Self::Base => "base",
            Self::BaseLink => "base_link",
            Self::Tool0 => "tool0",
            Self::Gripper => "gripper",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Base => "the UR controller's base frame (DH frame 0, z up)",
            Self::BaseLink => "the base frame of ROS URDFs: base turned by pi about z",
            Self::Tool0 => "the flange (DH frame 6)",
            Self::Gripper => {
                "the tool's centre point (the robot's tool; by default the course gripper, \
                 tool0 * (Rz(-pi/2), 0.1303 m along z))"
            }
        }
    }
}
crate::choice::choice_words!(Frame);

/// Distance from the flange to the gripper's tool centre point along tool0's z axis, metres.
pub const GRIPPER_LENGTH: f64 = 0.1303;

/// g_base_link_base: the pose of `base` in `base_link`, the rotation Rz(π) (its own inverse).
pub fn base_in_base_link() -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    )
}

/// g_tool0_gripper: the gripper in the flange frame, the rotation Rz(−π/2) with the translation
/// (0, 0, [`GRIPPER_LENGTH`]).
pub fn gripper_in_tool0() -> Pose {
    Pose::from_parts(
        Translation3::new(0.0, 0.0, GRIPPER_LENGTH),
        Rotation3::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_2),
    )
}

/// The tool0 goal that puts the gripper at `gripper_goal`, by right-multiplying with the
/// inverse offset: g_base_tool0 = g_base_gripper · g_tool0_gripper⁻¹.
pub fn tool0_goal(gripper_goal: &Pose) -> Pose {
    gripper_goal * gripper_in_tool0().inverse()
}

/// The gripper pose of a tool0 pose: g_base_gripper = g_base_tool0 · g_tool0_gripper.
pub fn gripper_pose(tool0: &Pose) -> Pose {
    tool0 * gripper_in_tool0()
}

/// A pose given in `base` expressed in `base_link`: g_base_link_x = g_base_link_base · g_base_x.
pub fn to_base_link(g_base: &Pose) -> Pose {
    base_in_base_link() * g_base
}

/// A pose given in `base_link` expressed in `base`: g_base_x = g_base_link_base⁻¹ · g_base_link_x.
pub fn from_base_link(g_base_link: &Pose) -> Pose {
    base_in_base_link().inverse() * g_base_link
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn gripper_goal_round_trip() {
        let goal =
            crate::se3::Twist::new(Vector3::new(0.3, -0.4, 0.2), Vector3::new(3.0, 0.1, 0.2)).exp();
        let back = gripper_pose(&tool0_goal(&goal));
        assert_relative_eq!(
            back.to_homogeneous(),
            goal.to_homogeneous(),
            epsilon = 1e-15
        );
    }

    #[test]
    fn base_link_is_base_turned_half_way() {
        let p = to_base_link(&Pose::translation(1.0, 2.0, 3.0))
            .translation
            .vector;
        assert_relative_eq!(p, Vector3::new(-1.0, -2.0, 3.0), epsilon = 1e-15);
        let g = Pose::translation(0.1, 0.2, 0.3);
        assert_relative_eq!(
            from_base_link(&to_base_link(&g)).to_homogeneous(),
            g.to_homogeneous(),
            epsilon = 1e-15
        );
    }
}
