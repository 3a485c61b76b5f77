//! The Universal Robots arm models: each one's standard DH lengths, joint position limits and
//! maximum joint speeds, by name.
//!
//! Sources, per model (`R2D` is Universal Robots' ROS 2 description,
//! `UniversalRobots/Universal_Robots_ROS2_Description` at tag 2.4.5, files
//! `config/<model>/default_kinematics.yaml` and `config/<model>/joint_limits.yaml`; `R1` is the ROS 1
//! description by the same maintainers, `ros-industrial/universal_robot`, `ur_description/config/<model>/`,
//! for the models added in 2025):
//!
//! | model | DH lengths | limits |
//! |---|---|---|
//! | UR3, UR5, UR10, UR3e, UR5e, UR10e, UR16e, UR20, UR30 | R2D kinematics; UR3e and UR5e also Universal Robots' article "DH parameters for calculations of kinematics and dynamics" | R2D joint limits |
//! | UR7e | R1 (the same file and calibration hash as the UR5e's) | the UR5e's (R1's `ur7e` configuration was the UR5e's) |
//! | UR12e | the UR10e's (R1's `ur12e` configuration was the UR10e's) | R2D `ur12e` joint limits (the UR10e's) |
//! | UR15 | R1 kinematics | R1 joint limits |
//! | UR8 Long, UR18 | R1 kinematics | not published in either description: the position limits every model has, and joint by joint the smallest speed of any model (120°/s base and shoulder, 150°/s elbow, 180°/s wrists) |
//!
//! Every model has the UR twist angles α = (π/2, 0, 0, π/2, −π/2, 0) ([`UrGeometry::ALPHA`]).
//! Every joint turns ±2π, but the elbow, which the descriptions limit to ±π (past that the
//! forearm meets the upper arm), and wrist 3 of the UR3 and UR3e, which turns without limit.

use std::f64::consts::{PI, TAU};

use crate::choice::{Choice, choice_words};
use crate::robot::JointLimit;
use crate::ur::UrGeometry;

/// A Universal Robots arm model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum UrModel {
    /// UR3 (CB3).
    Ur3,
    /// UR5 (CB3), the default.
    Ur5,
    /// UR10 (CB3).
    Ur10,
    /// UR3e.
    Ur3e,
    /// UR5e.
    Ur5e,
    /// UR7e (the UR5e's geometry).
    Ur7e,
    /// UR8 Long.
    Ur8Long,
    /// UR10e.
    Ur10e,
    /// UR12e (the UR10e's geometry).
    Ur12e,
    /// UR15.
    Ur15,
    /// UR16e.
    Ur16e,
    /// UR18.
    Ur18,
    /// UR20.
    Ur20,
    /// UR30.
    Ur30,
}

impl Choice for UrModel {
    const WHAT: &'static str = "robot";
    const ALL: &'static [Self] = &[
        Self::Ur3,
        Self::Ur5,
        Self::Ur10,
        Self::Ur3e,
        Self::Ur5e,
        Self::Ur7e,
        Self::Ur8Long,
        Self::Ur10e,
        Self::Ur12e,
        Self::Ur15,
        Self::Ur16e,
        Self::Ur18,
        Self::Ur20,
        Self::Ur30,
    ];

    fn name(self) -> &'static str {
        match self {
            Self::Ur3 => "ur3",
            Self::Ur5 => "ur5",
            Self::Ur10 => "ur10",
            Self::Ur3e => "ur3e",
            Self::Ur5e => "ur5e",
            Self::Ur7e => "ur7e",
            Self::Ur8Long => "ur8long",
            Self::Ur10e => "ur10e",
            Self::Ur12e => "ur12e",
            Self::Ur15 => "ur15",
            Self::Ur16e => "ur16e",
            Self::Ur18 => "ur18",
            Self::Ur20 => "ur20",
            Self::Ur30 => "ur30",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Ur3 => "UR3 (CB3)",
            Self::Ur5 => "UR5 (CB3)",
            Self::Ur10 => "UR10 (CB3)",
            Self::Ur3e => "UR3e",
            Self::Ur5e => "UR5e",
            Self::Ur7e => "UR7e (the UR5e's geometry)",
            Self::Ur8Long => "UR8 Long",
            Self::Ur10e => "UR10e",
            Self::Ur12e => "UR12e (the UR10e's geometry)",
            Self::Ur15 => "UR15",
            Self::Ur16e => "UR16e",
            Self::Ur18 => "UR18",
            Self::Ur20 => "UR20",
            Self::Ur30 => "UR30",
        }
    }
}

choice_words!(UrModel);

/// The DH lengths (d₁, a₂, a₃, d₄, d₅, d₆) of a model, metres.
const fn geometry(d1: f64, a2: f64, a3: f64, d4: f64, d5: f64, d6: f64) -> UrGeometry {
    UrGeometry {
        d1,
        a2,
        a3,
        d4,
        d5,
        d6,
    }
}

/// ±2π.
const FULL_TURN: JointLimit = JointLimit {
    lower: -TAU,
    upper: TAU,
};

/// ±π, the elbow's range in the descriptions.
const HALF_TURN: JointLimit = JointLimit {
    lower: -PI,
    upper: PI,
};

/// No limit (a joint that turns freely).
const UNLIMITED: JointLimit = JointLimit {
    lower: f64::NEG_INFINITY,
    upper: f64::INFINITY,
};

/// Degrees per second in rad/s.
const fn deg_per_s(x: f64) -> f64 {
    x * PI / 180.0
}

impl UrModel {
    /// The model's DH lengths (its published kinematics; sources in the [module](self) docs).
    pub const fn geometry(self) -> UrGeometry {
        match self {
            Self::Ur3 => geometry(0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
            Self::Ur5 => UrGeometry::UR5,
            Self::Ur10 => geometry(0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
            Self::Ur3e => geometry(0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921),
            Self::Ur5e | Self::Ur7e => geometry(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
            Self::Ur8Long => geometry(0.2186, -0.8989, -0.7149, 0.1824, 0.1361, 0.1434),
            Self::Ur10e | Self::Ur12e => {
                geometry(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655)
            }
            Self::Ur15 => geometry(0.2186, -0.6475, -0.5164, 0.1824, 0.1361, 0.1434),
            Self::Ur16e => geometry(0.1807, -0.4784, -0.36, 0.17415, 0.11985, 0.11655),
            Self::Ur18 => geometry(0.2186, -0.475, -0.3389, 0.1824, 0.1361, 0.1434),
            Self::Ur20 => geometry(0.2363, -0.862, -0.7287, 0.201, 0.1593, 0.1543),
            Self::Ur30 => geometry(0.2363, -0.637, -0.5037, 0.201, 0.1593, 0.1543),
        }
    }

    /// The period (s) of the arm's controller, at which a `servoj` stream is commanded: 0.008 s
    /// (125 Hz) on the CB3 arms (UR3, UR5, UR10), 0.002 s (500 Hz) on the e-Series and later
    /// (Universal Robots' URScript manuals of the two generations).
    pub const fn controller_period(self) -> f64 {
        match self {
            Self::Ur3 | Self::Ur5 | Self::Ur10 => 0.008,
            _ => 0.002,
        }
    }

    /// The joint position limits, base to tip.
    pub const fn limits(self) -> [JointLimit; 6] {
        let wrist_3 = match self {
            Self::Ur3 | Self::Ur3e => UNLIMITED,
            _ => FULL_TURN,
        };
        [
            FULL_TURN, FULL_TURN, HALF_TURN, FULL_TURN, FULL_TURN, wrist_3,
        ]
    }

    /// The maximum joint speeds (rad/s), base to tip.
    pub const fn max_speeds(self) -> [f64; 6] {
        let [a, b, c, d] = match self {
            Self::Ur3 | Self::Ur3e => [180.0, 180.0, 360.0, 360.0],
            Self::Ur5 | Self::Ur5e | Self::Ur7e => [180.0, 180.0, 180.0, 180.0],
            Self::Ur10 | Self::Ur10e | Self::Ur12e | Self::Ur16e => [120.0, 180.0, 180.0, 180.0],
            Self::Ur15 => [180.0, 240.0, 300.0, 300.0],
            Self::Ur20 | Self::Ur30 => [120.0, 150.0, 210.0, 210.0],
            Self::Ur8Long | Self::Ur18 => [120.0, 150.0, 180.0, 180.0],
        };
        // Base and shoulder share a joint size, as do the three wrists.
        [
            deg_per_s(a),
            deg_per_s(a),
            deg_per_s(b),
            deg_per_s(c),
            deg_per_s(d),
            deg_per_s(d),
        ]
    }
}
