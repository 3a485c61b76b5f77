//! The immutable robot model: joint screws, home poses, limits and names.

use crate::{Pose, Twist, UrGeometry};

/// Lower and upper bound of a joint, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Smallest allowed angle.
    pub lower: f64,
    /// Largest allowed angle.
    pub upper: f64,
}

impl JointLimit {
    /// The UR5's range, ±2π on every joint.
    pub const UR5: Self = Self {
        lower: -std::f64::consts::TAU,
        upper: std::f64::consts::TAU,
    };

    /// Whether `x` lies within the limit (bounds included).
    pub fn contains(&self, x: f64) -> bool {
        self.lower <= x && x <= self.upper
    }
}

/// A six-joint serial arm of revolute joints, built once and never changed.
///
/// Forward kinematics is the product of exponentials (Murray, Li & Sastry eq. 3.3)
/// g_st(q) = e^(ξ̂₁q₁) ··· e^(ξ̂₆q₆) g_st(0), with the space screws ξᵢ = (−ωᵢ × oᵢ, ωᵢ) of the joint
/// axes at q = 0. A model built by [`Robot::ur5`] (or [`Robot::from_ur_geometry`]) also carries
/// its [`UrGeometry`], which enables the closed-form kinematics and the analytic inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) screws: [Twist; 6],
    pub(crate) link_home: [Pose; 6],
    pub(crate) tool_home: Pose,
    pub(crate) limits: [JointLimit; 6],
    pub(crate) joint_names: [String; 6],
    pub(crate) ur: Option<UrGeometry>,
}

/// The UR5's joint names, as in its URDF.
pub const UR5_JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

impl Robot {
    /// The UR5 from Universal Robots' published DH table ([`UrGeometry::UR5`]), in `base`.
    pub fn ur5() -> Self {
        Self::from_ur_geometry("ur5", UrGeometry::UR5)
    }

    /// A UR arm from its DH lengths. The screws are the axes of DH frames 0…5 at q = 0
    /// (ωᵢ = zᵢ₋₁ through the origin of frame i − 1); the home poses are the DH products.
    pub fn from_ur_geometry(name: &str, geometry: UrGeometry) -> Self {
        let table = geometry.dh_table();
        let mut frame = Pose::identity();
        let mut screws = [Twist::new(Default::default(), Default::default()); 6];
        let mut link_home = [Pose::identity(); 6];
        for (i, row) in table.iter().enumerate() {
            let axis = frame.rotation.matrix().column(2).into_owned();
            screws[i] = Twist::revolute(axis, frame.translation.vector);
            frame *= row.transform(0.0);
            link_home[i] = frame;
        }
        Self {
            name: name.to_owned(),
            screws,
            link_home,
            tool_home: frame,
            limits: [JointLimit::UR5; 6],
            joint_names: UR5_JOINT_NAMES.map(str::to_owned),
            ur: Some(geometry),
        }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The space screws ξ₁…ξ₆ at q = 0, in `base`, (v, ω) order.
    pub fn screws(&self) -> &[Twist; 6] {
        &self.screws
    }

    /// g_st(0): the tool in the base frame at q = 0.
    pub fn tool_home(&self) -> &Pose {
        &self.tool_home
    }

    /// The pose at q = 0 of each joint's link frame (for a UR arm, DH frames 1…6).
    pub fn link_home(&self) -> &[Pose; 6] {
        &self.link_home
    }

    /// The joint limits.
    pub fn limits(&self) -> &[JointLimit; 6] {
        &self.limits
    }

    /// The joint names, base to tip.
    pub fn joint_names(&self) -> &[String; 6] {
        &self.joint_names
    }

    /// The UR geometry, when the model has one.
    pub fn ur_geometry(&self) -> Option<&UrGeometry> {
        self.ur.as_ref()
    }
}
