//! Robot models from URDF (with urdf-rs): any chain of six revolute joints between two links.
//!
//! The chain runs between any two links of the tree: up from the base link to the nearest link
//! that both descend from, then down to the tip link. Fixed joints are folded into the
//! neighbouring transforms. A joint of origin O and axis a moves its child by
//! g_parent_child(θ) = O · e^(â θ) (URDF's rpy is Rz(yaw)·Ry(pitch)·Rx(roll)); walked down, it
//! is that, walked up it is the inverse e^(−â θ) · O⁻¹. With g the product of the transforms
//! walked before joint i at q = 0, joint i's screw is ξᵢ = (−ωᵢ × oᵢ, ωᵢ) through oᵢ = p_g with
//! ωᵢ = R_g · a walked down and ωᵢ = −R_g · a walked up (after O when down, before O⁻¹ when up),
//! so qᵢ stays the URDF joint value, its limits unchanged. Joint i's link frame at q = 0 is the
//! frame of the link it leads to (g after O, or after O⁻¹), and g_st(0) is the product up to
//! the tip.
//!
//! A document is checked against [`MAX_URDF_BYTES`] and [`MAX_URDF_DEPTH`] before it reaches the
//! XML parser, which recurses once per nesting level: a deep document would overflow the stack.

use std::io::Read;
use std::path::Path;

use nalgebra::{Rotation3, Translation3, Vector3};

use crate::ik::fit::UrFit;
use crate::robot::JointLimit;
use crate::{Error, Pose, Result, Robot, Twist};

/// The project's UR5 URDF (ROS `base_link` convention), written from the published DH values.
pub const UR5_URDF: &str = include_str!("../urdf/ur5.urdf");

/// The largest URDF document accepted (bytes): 8 MiB, hundreds of times a robot description
/// with inline geometry. A file is read no further than this.
pub const MAX_URDF_BYTES: usize = 8 << 20;

/// The deepest nesting of XML elements accepted in a URDF document: 64 levels. URDF itself nests
/// about five deep (`robot` > `link` > `visual` > `geometry` > `mesh`); the limit keeps the
/// parser's recursion far from the end of any thread's stack.
pub const MAX_URDF_DEPTH: usize = 64;

impl Robot {
    /// Loads the chain from `base_link` to `tip_link` of the URDF file at `path`: any two links
    /// of one tree (see the [module docs](self) for joints walked upward).
    ///
    /// The file is read up to [`MAX_URDF_BYTES`]; one that is larger, not UTF-8 or unreadable is
    /// refused, as is anything [`Robot::from_urdf_str`] refuses.
    pub fn from_urdf(path: impl AsRef<Path>, base_link: &str, tip_link: &str) -> Result<Self> {
        let path = path.as_ref();
        let cannot_read = |e: &dyn std::fmt::Display| Error::UrdfParse {
            message: format!("cannot read {}: {e}", path.display()),
        };
        let mut bytes = Vec::new();
        // One byte beyond the cap, so that a huge file (or /dev/zero) is refused, not read whole.
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_URDF_BYTES as u64 + 1).read_to_end(&mut bytes))
            .map_err(|e| cannot_read(&e))?;
        check_size(bytes.len())?;
        let text = String::from_utf8(bytes).map_err(|e| cannot_read(&e))?;
        Self::from_urdf_str(&text, base_link, tip_link)
    }

    /// Loads the chain from `base_link` to `tip_link` of a URDF document: any two links of one
    /// tree, e.g. `base` to `tool0` of [`UR5_URDF`] (up the fixed joint to `base_link`, then down).
    ///
    /// A document over [`MAX_URDF_BYTES`] or nesting elements deeper than [`MAX_URDF_DEPTH`] is
    /// refused before it is parsed ([`Error::UrdfTooLarge`], [`Error::UrdfTooDeep`]).
    pub fn from_urdf_str(xml: &str, base_link: &str, tip_link: &str) -> Result<Self> {
        check_size(xml.len())?;
        check_depth(xml)?;
        let urdf = urdf_rs::read_from_string(xml).map_err(|e| Error::UrdfParse {
            message: e.to_string(),
        })?;
        let chain = chain(&urdf, base_link, tip_link)?;
        let mut g = Pose::identity();
        let mut screws = Vec::with_capacity(6);
        let mut link_home = Vec::with_capacity(6);
        let mut limits = Vec::with_capacity(6);
        let mut max_speeds = Vec::with_capacity(6);
        let mut names = Vec::with_capacity(6);
        for (joint, upward) in chain {
            let origin = origin(joint)?;
            if !upward {
                g *= origin;
            }
            let limit = match joint.joint_type {
                urdf_rs::JointType::Fixed => {
                    if upward {
                        g *= origin.inverse();
                    }
                    continue;
                }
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
            let sign = if upward { -1.0 } else { 1.0 };
            screws.push(Twist::revolute(
                g.rotation * (axis * (sign / norm)),
                g.translation.vector,
            ));
            if upward {
                g *= origin.inverse();
            }
            link_home.push(g);
            limits.push(limit);
            // A velocity limit of 0 (the URDF default) or a bad one means none is given.
            let speed = joint.limit.velocity;
            max_speeds.push(if speed.is_finite() && speed > 0.0 {
                speed
            } else {
                f64::INFINITY
            });
            names.push(joint.name.clone());
        }
        let count = screws.len();
        let wrong_count = || Error::JointCount {
            base: base_link.into(),
            tip: tip_link.into(),
            count,
        };
        let screws: [Twist; 6] = screws.try_into().map_err(|_| wrong_count())?;
        Ok(Self {
            name: urdf.name.clone(),
            base_frame: base_link.to_owned(),
            fit: UrFit::of(&screws, &g),
            screws,
            link_home: link_home.try_into().map_err(|_| wrong_count())?,
            tool_home: g,
            limits: limits.try_into().map_err(|_| wrong_count())?,
            max_speeds: max_speeds.try_into().map_err(|_| wrong_count())?,
            joint_names: names.try_into().map_err(|_| wrong_count())?,
            ur: None,
            model: None,
            calibration: None,
            tool: crate::frames::gripper_in_tool0(),
        })
    }
}

/// Refuses a document of `bytes` bytes when over [`MAX_URDF_BYTES`].
fn check_size(bytes: usize) -> Result<()> {
    if bytes > MAX_URDF_BYTES {
        return Err(Error::UrdfTooLarge {
            limit: MAX_URDF_BYTES,
        });
    }
    Ok(())
}

/// Refuses a document whose elements nest deeper than [`MAX_URDF_DEPTH`], naming the line of
/// the first element too deep. A plain scan without recursion: tags (with `>` inside quoted
/// attribute values), empty-element tags, comments, CDATA sections, processing instructions and
/// declarations. Malformed text is left for the parser to refuse.
fn check_depth(xml: &str) -> Result<()> {
    let bytes = xml.as_bytes();
    let find = |from: usize, what: &str| {
        xml.get(from..)
            .and_then(|rest| rest.find(what))
            .map_or(bytes.len(), |i| from + i + what.len())
    };
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(offset) = bytes[i..].iter().position(|&b| b == b'<') {
        let start = i + offset;
        let rest = &bytes[start..];
        i = if rest.starts_with(b"<!--") {
            find(start + 4, "-->")
        } else if rest.starts_with(b"<![CDATA[") {
            find(start + 9, "]]>")
        } else if rest.starts_with(b"<?") {
            find(start + 2, "?>")
        } else if rest.starts_with(b"<!") {
            // A declaration, `[…]` holding the internal subset of a DOCTYPE.
            let mut brackets = 0usize;
            let end = rest.iter().enumerate().skip(2).find(|&(_, &b)| {
                match b {
                    b'[' => brackets += 1,
                    b']' => brackets = brackets.saturating_sub(1),
                    b'>' => return brackets == 0,
                    _ => {}
                }
                false
            });
            end.map_or(bytes.len(), |(j, _)| start + j + 1)
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            find(start + 2, ">")
        } else {
            let mut quote = None;
            let end = rest.iter().enumerate().skip(1).find(|&(_, &b)| {
                match (quote, b) {
                    (None, b'"' | b'\'') => quote = Some(b),
                    (Some(q), _) if q == b => quote = None,
                    (None, b'>') => return true,
                    _ => {}
                }
                false
            });
            let Some((j, _)) = end else { break };
            if rest[j - 1] != b'/' {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    return Err(Error::UrdfTooDeep {
                        line: xml[..start].matches('\n').count() + 1,
                        limit: MAX_URDF_DEPTH,
                    });
                }
            }
            start + j + 1
        };
    }
    Ok(())
}

/// The joints from `base` to `tip`, in that order, each with whether it is walked upward (from
/// its child to its parent): those from `base` up to the nearest link both descend from, then
/// those from there down to `tip`.
fn chain<'a>(
    urdf: &'a urdf_rs::Robot,
    base: &str,
    tip: &str,
) -> Result<Vec<(&'a urdf_rs::Joint, bool)>> {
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
    // The joints from a link up to the root of its tree, nearest first.
    let to_root = |start: &str| -> Result<Vec<&'a urdf_rs::Joint>> {
        let mut joints = Vec::new();
        let mut next = parent_joint.get(start).copied();
        while let Some(joint) = next {
            if joints.len() == urdf.joints.len() {
                return Err(Error::NotSerial {
                    link: joint.child.link.clone(),
                    problem: "lies on a loop of joints",
                });
            }
            joints.push(joint);
            next = parent_joint.get(joint.parent.link.as_str()).copied();
        }
        Ok(joints)
    };
    let (up, down) = (to_root(base)?, to_root(tip)?);
    let base_root = up.last().map_or(base, |j| j.parent.link.as_str());
    let tip_root = down.last().map_or(tip, |j| j.parent.link.as_str());
    if base_root != tip_root {
        return Err(Error::NoChain {
            base: base.into(),
            tip: tip.into(),
        });
    }
    // Both lists end in the same joints, from the common ancestor up to the root: drop those.
    let shared = up
        .iter()
        .rev()
        .zip(down.iter().rev())
        .take_while(|(a, b)| std::ptr::eq(**a, **b))
        .count();
    let up = &up[..up.len() - shared];
    let down = &down[..down.len() - shared];
    Ok(up
        .iter()
        .map(|&j| (j, true))
        .chain(down.iter().rev().map(|&j| (j, false)))
        .collect())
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
