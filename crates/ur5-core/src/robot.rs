//! The immutable robot model: joint screws, home poses, limits and names.

use crate::calibration::Calibration;
use crate::ik::fit::UrFit;
use crate::{Choice, Error, Pose, Result, Twist, UrGeometry, UrModel};

/// Lower and upper bound of a joint, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointLimit {
    /// Smallest allowed angle.
    pub lower: f64,
    /// Largest allowed angle.
    pub upper: f64,
}

impl JointLimit {
    /// Whether `x` lies within the limit (bounds included).
    pub fn contains(&self, x: f64) -> bool {
        self.lower <= x && x <= self.upper
    }
}

/// A six-joint serial arm of revolute joints, built once and never changed.
///
/// Forward kinematics is the product of exponentials (Murray, Li & Sastry eq. 3.3)
/// g_st(q) = e^(ξ̂₁q₁) ··· e^(ξ̂₆q₆) g_st(0), with the space screws ξᵢ = (−ωᵢ × oᵢ, ωᵢ) of the joint
/// axes at q = 0. A model built by [`Robot::ur`] (or [`Robot::from_ur_geometry`]) also carries
/// its [`UrGeometry`], which enables the closed-form kinematics and the analytic inverse.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) base_frame: String,
    pub(crate) screws: [Twist; 6],
    pub(crate) link_home: [Pose; 6],
    pub(crate) tool_home: Pose,
    pub(crate) limits: [JointLimit; 6],
    pub(crate) max_speeds: [f64; 6],
    pub(crate) joint_names: [String; 6],
    pub(crate) ur: Option<UrGeometry>,
    pub(crate) model: Option<UrModel>,
    /// The UR arm fitted to the chain, or why none is near it.
    pub(crate) fit: std::result::Result<UrFit, String>,
    pub(crate) calibration: Option<Calibration>,
    /// The tool centre point in `tool0`.
    pub(crate) tool: Pose,
}

/// The joint names of every UR arm, as in its URDF.
pub const UR5_JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

impl Robot {
    /// The UR5 from Universal Robots' published DH table ([`UrGeometry::UR5`]), in `base`:
    /// `Robot::ur(UrModel::Ur5)`.
    pub fn ur5() -> Self {
        Self::ur(UrModel::Ur5)
    }

    /// A Universal Robots arm by model, in `base`: its DH lengths, joint limits and maximum
    /// joint speeds ([`UrModel`]).
    ///
    /// ```
    /// use ur5_core::{Robot, UrModel};
    ///
    /// let robot = Robot::ur(UrModel::Ur10e);
    /// assert_eq!(robot.name(), "ur10e");
    /// assert_eq!(robot.model(), Some(UrModel::Ur10e));
    /// let q = [0.3, -1.2, 1.4, -1.8, -1.5, 0.2].into();
    /// let solutions = robot.ik(&robot.fk(&q), 0.2).unwrap();
    /// assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-9));
    /// ```
    pub fn ur(model: UrModel) -> Self {
        let mut robot = Self::from_ur_geometry(model.name(), model.geometry());
        robot.limits = model.limits();
        robot.max_speeds = model.max_speeds();
        robot.model = Some(model);
        robot
    }

    /// A UR arm from its DH lengths, every joint turning ±2π but the elbow (±π), at most π rad/s.
    /// The screws are the axes of DH frames 0…5 at q = 0 (ωᵢ = zᵢ₋₁ through the origin of frame
    /// i − 1); the home poses are the DH products.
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
            base_frame: "base".to_owned(),
            screws,
            link_home,
            tool_home: frame,
            limits: UrModel::Ur5.limits(),
            max_speeds: UrModel::Ur5.max_speeds(),
            joint_names: UR5_JOINT_NAMES.map(str::to_owned),
            ur: Some(geometry),
            model: None,
            // Its own geometry is solved in closed form; no fit is needed.
            fit: Err("the robot has a UR geometry of its own".into()),
            calibration: None,
            tool: crate::frames::gripper_in_tool0(),
        }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The frame every pose of the robot is in: `base` for a UR arm ([`Robot::ur`],
    /// [`Robot::ur_calibrated`]), the chain's first link for a URDF ([`Robot::from_urdf`]).
    pub fn base_frame(&self) -> &str {
        &self.base_frame
    }

    /// The space screws ξ₁…ξ₆ at q = 0, in [`Robot::base_frame`], (v, ω) order.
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

    /// The maximum joint speeds (rad/s), base to tip: the arm's own (an upper bound for the
    /// speed limit of a run, [`crate::SafetyLimits::max_joint_speed`]).
    pub fn max_speeds(&self) -> &[f64; 6] {
        &self.max_speeds
    }

    /// The robot with other maximum joint speeds (rad/s, base to tip), e.g. the reduced speeds of
    /// an arm's safety configuration; `f64::INFINITY` means none. Errors for a speed that is not
    /// positive (NaN included), naming the joint.
    pub fn with_max_speeds(mut self, speeds: [f64; 6]) -> Result<Self> {
        if let Some(i) = (0..6).find(|&i| speeds[i].is_nan() || speeds[i] <= 0.0) {
            return Err(Error::InvalidJointSetting {
                what: "max speeds",
                joint: i + 1,
                value: speeds[i],
                requirement: "positive",
            });
        }
        self.max_speeds = speeds;
        Ok(self)
    }

    /// The Universal Robots model, for a robot built by [`Robot::ur`].
    pub fn model(&self) -> Option<UrModel> {
        self.model
    }

    /// The joint names, base to tip.
    pub fn joint_names(&self) -> &[String; 6] {
        &self.joint_names
    }

    /// The UR geometry, when the model has one: a robot built by [`Robot::ur`] or
    /// [`Robot::from_ur_geometry`], whose kinematics take the closed forms of [`crate::ur`].
    pub fn ur_geometry(&self) -> Option<&UrGeometry> {
        self.ur.as_ref()
    }

    /// The factory calibration of a robot built by [`Robot::ur_calibrated`].
    pub fn calibration(&self) -> Option<&Calibration> {
        self.calibration.as_ref()
    }

    /// g_tool0_tcp: the tool centre point of the robot's tool in the flange frame `tool0`, the
    /// course gripper ([`crate::frames::gripper_in_tool0`]) unless set by [`Robot::with_tool`].
    /// The tasks' goals are its poses, and the floor check covers its point.
    pub fn tool(&self) -> &Pose {
        &self.tool
    }

    /// The robot with another tool: `tool` is g_tool0_tcp, the tool centre point in `tool0`
    /// (the identity for the bare flange). Errors for a pose that is not finite or not rigid.
    ///
    /// ```
    /// use ur5_core::{Joints, Pose, Robot};
    /// use ur5_core::nalgebra::{Translation3, UnitQuaternion, Vector3};
    ///
    /// // A 20 cm spindle along the flange's z axis.
    /// let tool = Pose::from_parts(Translation3::new(0.0, 0.0, 0.2), UnitQuaternion::identity().into());
    /// let robot = Robot::ur5().with_tool(&tool).unwrap();
    /// let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.5, 0.3);
    /// let (flange, tip) = (robot.fk(&q), robot.tool_pose(&robot.fk(&q)));
    /// let along_z = flange.rotation * Vector3::z() * 0.2;
    /// assert!((tip.translation.vector - flange.translation.vector - along_z).norm() < 1e-12);
    /// ```
    pub fn with_tool(mut self, tool: &Pose) -> Result<Self> {
        self.tool = crate::se3::validate_pose(tool, "tool")?;
        Ok(self)
    }

    /// The tool's pose of a flange pose: g_base_tcp = g_base_tool0 · g_tool0_tcp.
    pub fn tool_pose(&self, tool0: &Pose) -> Pose {
        tool0 * self.tool
    }

    /// The flange goal that puts the tool at `tool_goal`: g_base_tool0 = g_base_tcp · g_tool0_tcp⁻¹.
    pub fn tool0_goal(&self, tool_goal: &Pose) -> Pose {
        tool_goal * self.tool.inverse()
    }

    /// The UR arm fitted to the chain, when it is one exactly or nearly (a calibrated arm, a UR
    /// URDF): what its inverse kinematics starts from ([`crate::ik::fit`]). `None` for a robot
    /// with a UR geometry of its own ([`Robot::ur_geometry`]) and for a chain that is no UR arm.
    pub fn ur_fit(&self) -> Option<&UrFit> {
        self.fit.as_ref().ok()
    }

    /// The arm's UR geometry: its own ([`Robot::ur_geometry`]) or else the fitted one
    /// ([`Robot::ur_fit`]); `None` for a chain that is no UR arm.
    pub fn nominal_geometry(&self) -> Option<&UrGeometry> {
        self.ur_geometry().or(self.ur_fit().map(UrFit::geometry))
    }
}
