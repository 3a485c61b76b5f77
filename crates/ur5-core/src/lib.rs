//! # ur5-core
//!
//! Kinematics of a Universal Robots UR5 arm: SE(3) twists, product-of-exponentials forward
//! kinematics, body and space Jacobians, manipulability, and analytic inverse kinematics with
//! all eight solutions labelled by branch.
//!
//! Conventions (shared by every part of the project):
//!
//! - units are metres, radians and seconds;
//! - twists are ξ = (v, ω), **linear first** (Murray, Li & Sastry);
//! - poses are [`Pose`]s (a rotation matrix and a translation) of one frame in another; the
//!   robot's base frame is `base` (UR's DH frame 0, z up, the floor is z = 0), the flange is
//!   `tool0` (DH frame 6); the `base_link` frame of ROS URDFs is `base` turned by π about z
//!   ([`frames::base_in_base_link`]);
//! - the gripper sits at [`frames::gripper_in_tool0`] in `tool0`.
//!
//! ```
//! use ur5_core::{Joints, Robot};
//!
//! let robot = Robot::ur5();
//! let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.5707963, 0.3);
//! let pose = robot.fk(&q);
//! let solutions = robot.ik(&pose, q[5]).unwrap();
//! assert_eq!(solutions.len(), 8);
//! assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-9));
//! ```
#![deny(missing_docs)]

pub use nalgebra;

pub mod calibration;
mod chain;
mod choice;
pub mod control;
pub mod error;
pub mod frames;
pub mod ik;
pub mod jacobian;
pub mod kinematics;
pub mod lu;
pub mod metrics;
pub mod model;
pub mod robot;
pub mod safety;
pub mod se3;
pub mod sweep;
pub mod task;
mod trig;
pub mod ur;
pub mod urdf;

pub use choice::Choice;
pub use error::{Error, Result};
pub use frames::Frame;
pub use ik::{Branch, Elbow, IkSolution, IkSolutions, Shoulder, Unreachable, Wrist};
pub use jacobian::FactoredJacobian;
pub use metrics::{Manipulability, ManipulabilityTracker, d_r3, d_so3};
pub use model::UrModel;
pub use robot::{JointLimit, Robot};
pub use safety::{
    ArmPoint, LIMIT_MARGIN, REAL_ARM_ACCELERATION, REAL_ARM_JERK, SafetyLimits, Violation,
};
pub use se3::Twist;
pub use ur::UrGeometry;

/// Joint angles q = (q1, …, q6) in radians.
pub type Joints = nalgebra::Vector6<f64>;

/// A rigid transform of one frame in another: rotation matrix and translation (metres).
pub type Pose = nalgebra::IsometryMatrix3<f64>;

/// A 6×6 Jacobian whose columns are twists (v, ω), linear part in rows 0..3.
pub type Jacobian = nalgebra::Matrix6<f64>;

/// Checks that every joint value is finite; `what` names the argument in the error.
pub fn check_joints(q: &Joints, what: &'static str) -> Result<()> {
    match q.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::NonFiniteJoint {
            what,
            joint: i + 1,
            value: q[i],
        }),
        None => Ok(()),
    }
}

/// Wraps an angle into [−π, π] (x − 2πk for the integer k that brings it there).
pub fn wrap_angle(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..=PI).contains(&x) {
        return x;
    }
    (x - TAU * (x / TAU).round()).clamp(-PI, PI)
}
