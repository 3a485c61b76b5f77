//! Safety checks on a configuration before it is executed: manipulability (distance from a
//! singularity), the floor, the joint limits, finite values, and the joint-speed bound.
//!
//! A controller proposes the next configuration, asks [`SafetyLimits::check`] about it, and
//! only yields the step if the answer is `Ok`; the [`Violation`] says what would have gone wrong.

use crate::control::MotionQuantity;
use crate::jacobian::FactoredJacobian;
use crate::{Joints, Manipulability, Pose, Robot};

/// The thresholds of the checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SafetyLimits {
    /// Smallest allowed value of the smallest manipulability measure
    /// ([`Manipulability::smallest`]). Default 0.003.
    pub singularity_threshold: f64,
    /// Height above the floor z = 0 (m) that every point from the elbow outwards must keep.
    /// Default 0.01 m.
    pub floor_margin: f64,
    /// Largest joint speed (rad/s) commanded. Default 1 rad/s (the UR5's hardware limit is
    /// π rad/s).
    pub max_joint_speed: f64,
    /// Largest joint acceleration (rad/s²) commanded, as the finite difference of the commanded
    /// speeds; infinite for none. Default [`REAL_ARM_ACCELERATION`].
    pub max_joint_acceleration: f64,
    /// Largest joint jerk (rad/s³) commanded, as the finite difference of the commanded
    /// accelerations; infinite for none. Default [`REAL_ARM_JERK`].
    pub max_joint_jerk: f64,
}

/// A joint acceleration limit for a real UR arm: 5 rad/s², the limit of Universal Robots' ROS 2
/// driver's MoveIt configuration (`ur_moveit_config/config/joint_limits.yaml`). UR publishes
/// torque limits, no acceleration limits.
pub const REAL_ARM_ACCELERATION: f64 = 5.0;

/// A joint jerk limit for a real UR arm: 50 rad/s³, [`REAL_ARM_ACCELERATION`] reached in 0.1 s
/// (UR publishes no jerk limit).
pub const REAL_ARM_JERK: f64 = 50.0;

/// How far inside the speed, acceleration and jerk limits the shaped commands and the
/// time-optimal joint moves aim: a relative 1e-6, so that the finite differences a user computes
/// from the rounded joints keep the limits (to a relative 1e-9) even at a 2 ms tick, where
/// rounding the joints to 1e-16 rad moves a third difference by about 1e-6 rad/s³.
pub const LIMIT_MARGIN: f64 = 1e-6;

impl Default for SafetyLimits {
    fn default() -> Self {
        Self {
            singularity_threshold: 0.003,
            floor_margin: 0.01,
            max_joint_speed: 1.0,
            max_joint_acceleration: REAL_ARM_ACCELERATION,
            max_joint_jerk: REAL_ARM_JERK,
        }
    }
}

/// A point of the arm whose height is checked against the floor: the joint centres from the
/// elbow outwards, the flange and the gripper point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ArmPoint {
    /// The elbow, joint 3 (DH frame 2's origin).
    Elbow,
    /// Wrist 1, joint 4 (DH frame 3's origin).
    Wrist1,
    /// Wrist 2, joint 5 (DH frame 4's origin).
    Wrist2,
    /// Wrist 3, joint 6 (DH frame 5's origin), the wrist centre.
    Wrist3,
    /// The flange, tool0.
    Tool0,
    /// The tool centre point of the robot's tool ([`crate::Robot::tool`]; "gripper" in messages,
    /// the course gripper by default).
    Gripper,
}

impl ArmPoint {
    /// Its name in messages and logs.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Elbow => "elbow",
            Self::Wrist1 => "wrist 1",
            Self::Wrist2 => "wrist 2",
            Self::Wrist3 => "wrist 3",
            Self::Tool0 => "tool0",
            Self::Gripper => "gripper",
        }
    }
}

/// Which manipulability measure fell below the threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Measure {
    /// The smallest singular value σ_min of J_b.
    SigmaMin,
    /// The inverse condition number σ_min / σ_max.
    InverseCondition,
    /// |det J_b|.
    Determinant,
}

impl Measure {
    /// Its name in messages and logs.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::SigmaMin => "sigma_min",
            Self::InverseCondition => "inverse_condition",
            Self::Determinant => "det",
        }
    }
}

/// Why a configuration may not be executed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Violation {
    /// A joint value is NaN or infinite.
    NonFinite {
        /// Joint index, 1-based.
        joint: usize,
    },
    /// A joint is outside its limits.
    JointLimit {
        /// Joint index, 1-based.
        joint: usize,
        /// Its value (rad).
        value: f64,
    },
    /// A point of the arm is below the floor margin.
    Floor {
        /// The lowest offending point.
        point: ArmPoint,
        /// Its height (m).
        z: f64,
    },
    /// The configuration is too close to a singularity.
    Singular {
        /// The smallest measure.
        measure: Measure,
        /// Its value.
        value: f64,
    },
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFinite { joint } => write!(f, "joint {joint} is not finite"),
            Self::JointLimit { joint, value } => {
                write!(f, "joint {joint} at {value:.4} rad is outside its limits")
            }
            Self::Floor { point, z } => {
                write!(
                    f,
                    "the {} would be at z = {z:.4} m, below the floor margin",
                    point.as_str()
                )
            }
            Self::Singular { measure, value } => {
                write!(f, "near a singularity: {} = {value:.3e}", measure.as_str())
            }
        }
    }
}

impl Robot {
    /// The heights (m) of the points checked against the floor, from the elbow outwards.
    ///
    /// The joint centres are the origins of the frames on joints 3…6: DH frames 2…5 for UR
    /// models, the child links of joints 3…6 for URDF models.
    pub fn floor_heights(&self, q: &Joints) -> [(ArmPoint, f64); 6] {
        match &self.ur {
            Some(ur) => ur.floor_heights(q, &self.tool.translation.vector),
            None => self.floor_heights_from_frames(q),
        }
    }

    /// [`floor_heights`](Self::floor_heights) from the joint frames (URDF models): the child
    /// links of joints 3…6, then tool0 and the tool point ([`Robot::tool`]).
    pub fn floor_heights_from_frames(&self, q: &Joints) -> [(ArmPoint, f64); 6] {
        let frames = self.frames(q);
        let tool0 = self.fk(q);
        let z = |g: &Pose| g.translation.vector.z;
        [
            (ArmPoint::Elbow, z(&frames[2])),
            (ArmPoint::Wrist1, z(&frames[3])),
            (ArmPoint::Wrist2, z(&frames[4])),
            (ArmPoint::Wrist3, z(&frames[5])),
            (ArmPoint::Tool0, z(&tool0)),
            (ArmPoint::Gripper, z(&self.tool_pose(&tool0))),
        ]
    }

    /// `tool0`'s pose, the body Jacobian (factored) and the [floor heights](Self::floor_heights)
    /// at `q`; for UR models from one pass over the chain.
    #[inline(always)]
    pub fn fk_jacobian_and_floor_heights(
        &self,
        q: &Joints,
    ) -> (Pose, FactoredJacobian, [(ArmPoint, f64); 6]) {
        match &self.ur {
            Some(ur) => ur.fk_jacobian_and_floor_heights(q, &self.tool.translation.vector),
            None => {
                let (pose, jacobian) = self.fk_and_body_jacobian_poe(q);
                (
                    pose,
                    FactoredJacobian::general(&jacobian),
                    self.floor_heights_from_frames(q),
                )
            }
        }
    }
}

impl SafetyLimits {
    /// The limit of `quantity`: `max_joint_acceleration` (rad/s²) or `max_joint_jerk` (rad/s³).
    pub fn limit_of(&self, quantity: MotionQuantity) -> f64 {
        match quantity {
            MotionQuantity::Acceleration => self.max_joint_acceleration,
            MotionQuantity::Jerk => self.max_joint_jerk,
        }
    }

    /// Whether an acceleration or a jerk limit is set (either finite).
    pub fn limits_acceleration_or_jerk(&self) -> bool {
        self.max_joint_acceleration.is_finite() || self.max_joint_jerk.is_finite()
    }

    /// Whether both an acceleration and a jerk limit are set (both finite).
    pub fn limits_acceleration_and_jerk(&self) -> bool {
        self.max_joint_acceleration.is_finite() && self.max_joint_jerk.is_finite()
    }

    /// Checks a proposed configuration: finite, within the joint limits, every point from the
    /// elbow outwards at least [`floor_margin`](Self::floor_margin) above z = 0, and the
    /// smallest manipulability measure at least the threshold. Returns the measures on success.
    pub fn check(&self, robot: &Robot, q: &Joints) -> Result<Manipulability, Violation> {
        self.check_configuration(robot, q)?;
        let m = robot.manipulability(q);
        self.check_manipulability(&m)?;
        Ok(m)
    }

    /// The checks of [`check`](Self::check) but the manipulability one: finite values, joint
    /// limits, floor.
    pub fn check_configuration(&self, robot: &Robot, q: &Joints) -> Result<(), Violation> {
        self.check_joint_values(robot, q)?;
        self.check_floor(&robot.floor_heights(q))
    }

    /// [`check_configuration`](Self::check_configuration), then tool0's pose and the body
    /// Jacobian at `q`: the checks and the kinematics of a control tick, from one pass over the
    /// chain for UR models.
    #[inline(always)]
    pub fn checked_kinematics(
        &self,
        robot: &Robot,
        q: &Joints,
    ) -> Result<(Pose, FactoredJacobian), Violation> {
        self.check_joint_values(robot, q)?;
        let (pose, jacobian, heights) = robot.fk_jacobian_and_floor_heights(q);
        self.check_floor(&heights)?;
        Ok((pose, jacobian))
    }

    /// Finite values within the joint limits.
    pub fn check_joint_values(&self, robot: &Robot, q: &Joints) -> Result<(), Violation> {
        // The common case first: every joint within its limits (which NaN is not).
        if (0..6).all(|i| robot.limits()[i].contains(q[i])) {
            return Ok(());
        }
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            return Err(Violation::NonFinite { joint: i + 1 });
        }
        match (0..6).find(|&i| !robot.limits()[i].contains(q[i])) {
            Some(i) => Err(Violation::JointLimit {
                joint: i + 1,
                value: q[i],
            }),
            None => Ok(()),
        }
    }

    /// The floor check on [`Robot::floor_heights`]: the lowest point must keep the margin.
    pub fn check_floor(&self, heights: &[(ArmPoint, f64); 6]) -> Result<(), Violation> {
        if heights.iter().all(|&(_, z)| z >= self.floor_margin) {
            return Ok(());
        }
        let lowest = heights
            .iter()
            .copied()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .filter(|&(_, z)| z < self.floor_margin);
        match lowest {
            Some((point, z)) => Err(Violation::Floor { point, z }),
            None => Ok(()),
        }
    }

    /// The manipulability check of [`check`](Self::check): the smallest measure must reach
    /// [`singularity_threshold`](Self::singularity_threshold).
    pub fn check_manipulability(&self, m: &Manipulability) -> Result<(), Violation> {
        let (measure, value) = [
            (Measure::SigmaMin, m.sigma_min),
            (Measure::InverseCondition, m.inverse_condition),
            (Measure::Determinant, m.det),
        ]
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((Measure::SigmaMin, m.sigma_min));
        if value < self.singularity_threshold || value.is_nan() {
            return Err(Violation::Singular { measure, value });
        }
        Ok(())
    }
}
