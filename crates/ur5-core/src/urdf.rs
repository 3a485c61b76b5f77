//! Robot models from URDF (with urdf-rs): any serial chain of six revolute joints.
//!
//! The chain is walked from the tip link up to the base link through each link's parent joint;
//! fixed joints are folded into the neighbouring transforms. With g the product of the joint
//! origins up to joint i at q = 0 (URDF's rpy is Rz(yaw)·Ry(pitch)·Rx(roll)), joint i's screw
//! is ξᵢ = (−ωᵢ × oᵢ, ωᵢ) with ωᵢ = R_g · axis and oᵢ = p_g, its link frame at q = 0 is g, and
//! g_st(0) is the product up to the tip.

use std::path::Path;

use nalgebra::{Rotation3, Translation3, Vector3};

use crate::robot::JointLimit;
use crate::{Error, Pose, Result, Robot, Twist};

/// The project's UR5 URDF (ROS `base_link` convention), written from the published DH values.
pub const UR5_URDF: &str = include_str!("../urdf/ur5.urdf");

impl Robot {
    /// Loads the chain from `base_link` to `tip_link` of the URDF file at `path`.
    pub fn from_urdf(path: impl AsRef<Path>, base_link: &str, tip_link: &str) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::UrdfParse {
            message: format!("cannot read {}: {e}", path.display()),
        })?;
        Self::from_urdf_str(&text, base_link, tip_link)
    }

    /// Loads the chain from `base_link` to `tip_link` of a URDF document.
    pub fn from_urdf_str(xml: &str, base_link: &str, tip_link: &str) -> Result<Self> {
        let urdf = urdf_rs::read_from_string(xml).map_err(|e| Error::UrdfParse {
            message: e.to_string(),
        })?;
        let chain = chain(&urdf, base_link, tip_link)?;
        let mut g = Pose::identity();
        let mut screws = Vec::with_capacity(6);
        let mut link_home = Vec::with_capacity(6);
        let mut limits = Vec::with_capacity(6);
        let mut names = Vec::with_capacity(6);
        for joint in chain {
            g *= origin(joint)?;
            let limit = match joint.joint_type {
                urdf_rs::JointType::Fixed => continue,
                urdf_rs::JointType::Revolute => revolute_limit(joint)?,
                urdf_rs::JointType::Continuous => JointLimit {
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                },
                ref other => {
                    return Err(Error::UnsupportedJoint {
                        joint: joint.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    });
                }
            };
            let axis = Vector3::from(joint.axis.xyz.0);
            let norm = axis.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(invalid(
                    joint,
                    format!("axis {:?}, it must be finite and non-zero", axis.as_slice()),
                ));
            }
            screws.push(Twist::revolute(
                g.rotation * (axis / norm),
                g.translation.vector,
            ));
            link_home.push(g);
            limits.push(limit);
            names.push(joint.name.clone());
        }
        let count = screws.len();
        let wrong_count = || Error::JointCount {
            base: base_link.into(),
            tip: tip_link.into(),
            count,
        };
        Ok(Self {
            name: urdf.name.clone(),
            screws: screws.try_into().map_err(|_| wrong_count())?,
            link_home: link_home.try_into().map_err(|_| wrong_count())?,
            tool_home: g,
            limits: limits.try_into().map_err(|_| wrong_count())?,
            joint_names: names.try_into().map_err(|_| wrong_count())?,
            ur: None,
        })
    }
}

/// The joints from `base` to `tip`, in that order.
fn chain<'a>(urdf: &'a urdf_rs::Robot, base: &str, tip: &str) -> Result<Vec<&'a urdf_rs::Joint>> {
    for link in [base, tip] {
        let known = urdf.links.iter().any(|l| l.name == link)
            || urdf
                .joints
                .iter()
                .any(|j| j.child.link == link || j.parent.link == link);
        if !known {
            return Err(Error::UnknownLink { link: link.into() });
        }
    }
    let mut parent_joint = std::collections::HashMap::new();
    for joint in &urdf.joints {
        if parent_joint
            .insert(joint.child.link.as_str(), joint)
            .is_some()
        {
            return Err(Error::NotSerial {
                link: joint.child.link.clone(),
                problem: "has several parent joints",
            });
        }
    }
    let mut joints = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(joint) = parent_joint.get(link) else {
            return Err(Error::NoChain {
                base: base.into(),
                tip: tip.into(),
            });
        };
        if joints.len() > urdf.joints.len() {
            return Err(Error::NotSerial {
                link: link.into(),
                problem: "lies on a loop of joints",
            });
        }
        joints.push(*joint);
        link = joint.parent.link.as_str();
    }
    joints.reverse();
    Ok(joints)
}

/// A joint's origin transform, refused when not finite.
fn origin(joint: &urdf_rs::Joint) -> Result<Pose> {
    let (xyz, rpy) = (joint.origin.xyz.0, joint.origin.rpy.0);
    if xyz.iter().chain(rpy.iter()).any(|x| !x.is_finite()) {
        return Err(invalid(
            joint,
            format!("origin xyz {xyz:?} rpy {rpy:?}, it must be finite"),
        ));
    }
    Ok(Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

/// A revolute joint's limits, refused when NaN or inverted.
fn revolute_limit(joint: &urdf_rs::Joint) -> Result<JointLimit> {
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    if lower.is_nan() || upper.is_nan() || lower > upper {
        return Err(invalid(joint, format!("limits [{lower}, {upper}]")));
    }
    Ok(JointLimit { lower, upper })
}

fn invalid(joint: &urdf_rs::Joint, problem: String) -> Error {
    Error::InvalidJoint {
        joint: joint.name.clone(),
        problem,
    }
}
