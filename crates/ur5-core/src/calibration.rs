//! Factory calibration: a UR arm's own kinematics, read from the YAML file that Universal
//! Robots' ROS 2 driver extracts from the controller (`ur_calibration`), of the form of the
//! official description's `config/<model>/default_kinematics.yaml`:
//!
//! ```yaml
//! kinematics:
//!   shoulder:  { x: 0, y: 0, z: 0.1625, roll: 0, pitch: 0, yaw: 0 }
//!   upper_arm: { x: 0, y: 0, z: 0, roll: 1.570796327, pitch: 0, yaw: 0 }
//!   # forearm, wrist_1, wrist_2, wrist_3 alike
//!   hash: calib_12788084448423163542
//! ```
//!
//! Each entry is the origin of one joint in the previous joint's frame (the first in `base`):
//! the joint's frame is the parent's times T(x, y, z) · Rz(yaw) · Ry(pitch) · Rx(roll), and the
//! joint turns about its z axis; `wrist_3`'s frame is `tool0`. From the DH table, entry i is
//! x = aᵢ₋₁, y = −dᵢ sin αᵢ₋₁, z = dᵢ cos αᵢ₋₁, roll = αᵢ₋₁ ([`Calibration::nominal`]); a
//! calibration moves every number a little, and may move the offsets along the parallel axes
//! 2–4 far in opposite directions (the offsets of neighbouring joints then cancel).
//!
//! Without its calibration a real arm's pose is off by millimetres (users report 1–15 mm).
//! The YAML is read with `saphyr` (a maintained YAML 1.2 parser, pure Rust); a file is refused
//! over [`MAX_CALIBRATION_BYTES`] or nesting collections deeper than
//! [`MAX_CALIBRATION_DEPTH`], before it is loaded.

use std::io::Read;
use std::path::Path;

use nalgebra::{Rotation3, Translation3};
use saphyr::{LoadableYamlNode, Yaml};

use crate::ik::fit::UrFit;
use crate::{Error, Pose, Result, Robot, Twist, UrModel};

/// The joints of a calibration file, base to tip.
pub const CALIBRATION_JOINTS: [&str; 6] = [
    "shoulder",
    "upper_arm",
    "forearm",
    "wrist_1",
    "wrist_2",
    "wrist_3",
];

/// The numbers of each joint, in [`JointOrigin::values`] order.
pub const CALIBRATION_KEYS: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// The largest calibration file accepted (bytes): 64 KiB, about a hundred times a real one.
pub const MAX_CALIBRATION_BYTES: usize = 64 << 10;

/// The deepest nesting of YAML collections accepted: 16, where the format needs three.
pub const MAX_CALIBRATION_DEPTH: usize = 16;

/// The origin of one joint in the frame of the joint before it (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointOrigin {
    /// x, y, z, roll, pitch, yaw.
    pub values: [f64; 6],
}

impl JointOrigin {
    /// T(x, y, z) · Rz(yaw) · Ry(pitch) · Rx(roll).
    pub fn pose(&self) -> Pose {
        let [x, y, z, roll, pitch, yaw] = self.values;
        Pose::from_parts(
            Translation3::new(x, y, z),
            Rotation3::from_euler_angles(roll, pitch, yaw),
        )
    }
}

/// A UR arm's kinematics as its calibration file gives them.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Calibration {
    /// The six joint origins, base to tip ([`CALIBRATION_JOINTS`]).
    pub joints: [JointOrigin; 6],
    /// The file's `hash` (the controller's calibration checksum), when it has one.
    pub hash: Option<String>,
}

impl Calibration {
    /// The calibration of a model's published DH table: entry i is x = aᵢ₋₁,
    /// y = −dᵢ sin αᵢ₋₁, z = dᵢ cos αᵢ₋₁, roll = αᵢ₋₁ (a₀ = α₀ = 0).
    pub fn nominal(model: UrModel) -> Self {
        let table = model.geometry().dh_table();
        let joints = std::array::from_fn(|i| {
            let (a, alpha) = match i {
                0 => (0.0, 0.0),
                _ => (table[i - 1].a, table[i - 1].alpha),
            };
            let d = table[i].d;
            JointOrigin {
                values: [a, -d * alpha.sin(), d * alpha.cos(), alpha, 0.0, 0.0],
            }
        });
        Self { joints, hash: None }
    }

    /// Reads a calibration file; see [`Calibration::from_yaml_str`]. The file is read up to
    /// [`MAX_CALIBRATION_BYTES`]; one larger, not UTF-8 or unreadable is refused.
    pub fn from_yaml_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let fault = |problem: String| Error::Calibration {
            key: path.display().to_string(),
            problem,
        };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| {
                f.take(MAX_CALIBRATION_BYTES as u64 + 1)
                    .read_to_end(&mut bytes)
            })
            .map_err(|e| fault(format!("cannot read it: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|_| fault("not UTF-8 text".into()))?;
        Self::from_yaml_str(&text)
    }

    /// Parses a calibration document: `kinematics` with the six joints of
    /// [`CALIBRATION_JOINTS`], each with the six finite numbers of [`CALIBRATION_KEYS`], and an
    /// optional `hash`. Other keys are ignored. A missing or malformed entry is refused naming
    /// its key (`kinematics.forearm.pitch`).
    pub fn from_yaml_str(text: &str) -> Result<Self> {
        check_size_and_depth(text)?;
        let fault = |key: &str, problem: &str| Error::Calibration {
            key: key.into(),
            problem: problem.into(),
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let docs = Yaml::load_from_str(text).map_err(|e| fault("YAML", &e.to_string()))?;
        let root = docs.first().ok_or_else(|| fault("kinematics", "missing"))?;
        let kinematics =
            member(root, "kinematics").ok_or_else(|| fault("kinematics", "missing"))?;
        if !kinematics.is_mapping() {
            return Err(fault("kinematics", "not a mapping of joints"));
        }
        let mut joints = [JointOrigin { values: [0.0; 6] }; 6];
        for (joint, name) in joints.iter_mut().zip(CALIBRATION_JOINTS) {
            let key = format!("kinematics.{name}");
            let entry = member(kinematics, name).ok_or_else(|| fault(&key, "missing"))?;
            if !entry.is_mapping() {
                return Err(fault(&key, "not a mapping of x, y, z, roll, pitch, yaw"));
            }
            for (value, number) in joint.values.iter_mut().zip(CALIBRATION_KEYS) {
                let key = format!("{key}.{number}");
                let node = member(entry, number).ok_or_else(|| fault(&key, "missing"))?;
                *value = real(node).ok_or_else(|| fault(&key, "not a number"))?;
                if !value.is_finite() {
                    return Err(fault(&key, "not finite"));
                }
            }
        }
        let hash = match member(kinematics, "hash") {
            None => None,
            Some(node) => {
                Some(scalar_text(node).ok_or_else(|| fault("kinematics.hash", "not text"))?)
            }
        };
        Ok(Self { joints, hash })
    }
}

/// The value of `key` in a mapping node.
fn member<'a>(node: &'a Yaml<'a>, key: &str) -> Option<&'a Yaml<'a>> {
    node.as_mapping_get(key)
}

/// A number node's value: a float or an integer.
fn real(node: &Yaml<'_>) -> Option<f64> {
    node.as_floating_point()
        .or_else(|| node.as_integer().map(|i| i as f64))
}

/// A scalar node as text (a hash is read as written, digits included).
fn scalar_text(node: &Yaml<'_>) -> Option<String> {
    if let Some(s) = node.as_str() {
        return Some(s.to_owned());
    }
    node.as_integer().map(|i| i.to_string())
}

/// Refuses a document over [`MAX_CALIBRATION_BYTES`] or nesting collections (of any style:
/// indented, `- ` items, `[…]`, `{…}`) deeper than [`MAX_CALIBRATION_DEPTH`], whose loading and
/// drop recurse once per level. The depth is counted on the parser's events, which come from a
/// state machine without recursion; a syntax error is left for the loader to report.
fn check_size_and_depth(text: &str) -> Result<()> {
    use saphyr_parser::{Event, Parser};
    let fault = |problem: String| Error::Calibration {
        key: "YAML".into(),
        problem,
    };
    if text.len() > MAX_CALIBRATION_BYTES {
        return Err(fault(format!(
            "larger than {MAX_CALIBRATION_BYTES} bytes, the most accepted"
        )));
    }
    let mut depth = 0usize;
    for event in Parser::new_from_str(text) {
        let Ok((event, span)) = event else { break };
        match event {
            Event::SequenceStart(..) | Event::MappingStart(..) => {
                depth += 1;
                if depth > MAX_CALIBRATION_DEPTH {
                    return Err(fault(format!(
                        "line {}: collections nest deeper than {MAX_CALIBRATION_DEPTH} levels",
                        span.start.line()
                    )));
                }
            }
            Event::SequenceEnd | Event::MappingEnd => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

impl Robot {
    /// A UR arm with its own calibration: the model's limits and speeds, the kinematics of
    /// `calibration` (fk and both Jacobians exact on its chain, in `base`, the tip `tool0`), and
    /// inverse kinematics through the fitted arm ([`crate::ik::fit`]). Errors when the
    /// calibration is too far from any UR arm for inverse kinematics.
    ///
    /// ```
    /// use ur5_core::calibration::Calibration;
    /// use ur5_core::{Robot, UrModel};
    ///
    /// let mut calibration = Calibration::nominal(UrModel::Ur5e);
    /// calibration.joints[2].values[4] += 0.003; // the forearm's pitch, 3 mrad off
    /// let robot = Robot::ur_calibrated(UrModel::Ur5e, &calibration).unwrap();
    /// let q = [0.3, -1.2, 1.4, -1.8, -1.5, 0.2].into();
    /// let solutions = robot.ik(&robot.fk(&q), 0.2).unwrap();
    /// assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-9));
    /// ```
    pub fn ur_calibrated(model: UrModel, calibration: &Calibration) -> Result<Self> {
        let mut g = Pose::identity();
        let mut screws = [Twist::new(Default::default(), Default::default()); 6];
        let mut link_home = [Pose::identity(); 6];
        for (i, joint) in calibration.joints.iter().enumerate() {
            g *= joint.pose();
            screws[i] = Twist::revolute(
                g.rotation.matrix().column(2).into_owned(),
                g.translation.vector,
            );
            link_home[i] = g;
        }
        let fit = UrFit::of(&screws, &g);
        if let Err(reason) = &fit {
            return Err(Error::Calibration {
                key: "kinematics".into(),
                problem: format!("no UR arm: {reason}"),
            });
        }
        let mut robot = Self::ur(model);
        robot.screws = screws;
        robot.link_home = link_home;
        robot.tool_home = g;
        robot.ur = None;
        robot.fit = fit;
        robot.calibration = Some(calibration.clone());
        Ok(robot)
    }
}
