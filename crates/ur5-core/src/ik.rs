//! Analytic inverse kinematics of a UR arm: every solution, labelled by branch.
//!
//! With p₅ = p − d₆z₆ the wrist centre (wrist 3, DH frame 5's origin) of the tool pose (R, p),
//! the UR geometry
//! (see [`crate::ur`]) gives, in order:
//!
//! 1. q₁ from p₅·z₁ = d₄: q₁ = ψ + asin(d₄/ρ) or ψ + π − asin(d₄/ρ), ψ = atan2(p₅y, p₅x),
//!    ρ = ‖(p₅x, p₅y)‖ (no solution when ρ < |d₄|: the wrist centre is too near the base axis);
//! 2. q₅ from z₆·z₁ = cos q₅ and ‖z₆ × z₁‖ = |sin q₅|, both signs;
//! 3. q₆ from z₁·x₆ = sin q₅ cos q₆ and z₁·y₆ = −sin q₅ sin q₆ (the caller's preferred value
//!    when |sin q₅| < [`WRIST_SINGULAR_TOL`]: only q₂₃₄ ± q₆ is then fixed; the flipped wrist
//!    branch then has the preferred value + π);
//! 4. q₂₃₄ from x₄ = cos q₅ x₅ − sin q₅ z₅ with x₅ = cos q₆ x₆ − sin q₆ y₆;
//! 5. q₃ and q₂ from the planar 2R arm reaching wrist 1 (p₄ = p₅ − d₅z₄ projected on the
//!    arm plane) (law of cosines, both elbows;
//!    no solution beyond reach), and q₄ = q₂₃₄ − q₂ − q₃.
//!
//! That is up to 2 × 2 × 2 = 8 solutions. Each is wrapped into [−π, π], checked by forward
//! kinematics (both metrics within [`IK_VERIFY_TOL`]) and labelled by where the arm's joints
//! physically are (see [`Shoulder`], [`Elbow`], [`Wrist`]).

use nalgebra::Vector3;

use crate::metrics::pose_distance;
use crate::robot::JointLimit;
use crate::se3::validate_pose;
use crate::{Error, Joints, Pose, Result, Robot, UrGeometry, check_joints, wrap_angle};

/// Largest d_SO3 and d_R3 (m) between a solution's forward kinematics and the goal.
pub const IK_VERIFY_TOL: f64 = 1e-9;

/// Below this |sin q₅| the wrist is singular and q₆ takes the caller's preferred value.
pub const WRIST_SINGULAR_TOL: f64 = 1e-10;

/// Two solutions closer than this in every (wrapped) joint are one solution.
pub const DUPLICATE_TOL: f64 = 1e-9;

/// Slack (m, or the dimensionless cos q₃) by which a pose may miss a reach boundary through
/// rounding and still be solved; the fk check then decides.
pub const REACH_TOL: f64 = 1e-12;

/// Tolerance of the geometric tests that decide a label (m, or a dimensionless component).
pub const LABEL_TOL: f64 = 1e-9;

/// Horizontal distance from the base axis (m) at which the reference selection policy switches
/// from "drop wrist in" to "drop wrist out".
pub const REFERENCE_WRIST_RADIUS: f64 = 0.3;

/// Which side of the reach the shoulder offset lies on, as with a human arm.
///
/// The arm's links lie in a vertical plane offset by d₄ from the base axis. Seen from above,
/// facing from the base axis towards the wrist centre, that offset points to the **left**
/// (a left arm) or to the **right** (a right arm). At q = 0 the UR5 is a left arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shoulder {
    /// Offset to the left of the reach.
    Left,
    /// Offset to the right of the reach.
    Right,
}

/// Where the elbow is relative to the shoulder–wrist line.
///
/// In the arm's plane, with the horizontal axis pointing from the shoulder towards the wrist
/// side, **up** means the elbow (joint 3) lies above the line from the shoulder (joint 2) to
/// wrist 1 (joint 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// Elbow above the shoulder–wrist line.
    Up,
    /// Elbow below it.
    Down,
}

/// Where the wrist centre is relative to wrist 2 (the reference project calls this wrist out/in).
///
/// **Up** means wrist 3 (joint 6, the wrist centre) lies above wrist 2 (joint 5) along the
/// joint-5 axis. When the two are level within [`LABEL_TOL`], as for every pose with the tool
/// pointing straight down, **up** means wrist 3 lies farther out along the arm's reach than
/// wrist 2 ("wrist out").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrist {
    /// Wrist 3 above (or, level, outside) wrist 2.
    Up,
    /// Wrist 3 below (or, level, inside) wrist 2.
    Down,
}

/// The branch of an inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Branch {
    /// Shoulder left or right.
    pub shoulder: Shoulder,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist up or down.
    pub wrist: Wrist,
}

impl Shoulder {
    /// `"left"` or `"right"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

impl Elbow {
    /// `"up"` or `"down"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Up => "up",
            Self::Down => "down",
        }
    }
}

impl Wrist {
    /// `"up"` or `"down"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Up => "up",
            Self::Down => "down",
        }
    }
}

impl std::fmt::Display for Branch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "shoulder {}, elbow {}, wrist {}",
            self.shoulder.as_str(),
            self.elbow.as_str(),
            self.wrist.as_str()
        )
    }
}

/// One solution: joint angles in [−π, π] and the branch they lie on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint angles, radians.
    pub q: Joints,
    /// The branch.
    pub branch: Branch,
}

/// Why some or all solutions are missing.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Unreachable {
    /// The wrist centre is closer to the base axis than the shoulder offset d₄ allows.
    WristNearBaseAxis {
        /// Horizontal distance of the wrist centre from the base axis (m).
        distance: f64,
        /// The smallest possible, |d₄| (m).
        min: f64,
    },
    /// Wrist 1 is out of the upper arm and forearm's reach.
    ElbowOutOfReach {
        /// Distance from the shoulder to wrist 1 (m).
        distance: f64,
        /// Shortest reach ||a₂| − |a₃|| (m).
        min: f64,
        /// Longest reach |a₂| + |a₃| (m).
        max: f64,
    },
    /// A candidate failed the forward-kinematics check (numerically too close to a boundary).
    Inaccurate {
        /// Its d_SO3 to the goal.
        d_so3: f64,
        /// Its d_R3 to the goal (m).
        d_r3: f64,
    },
}

impl std::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::WristNearBaseAxis { distance, min } => write!(
                f,
                "the wrist centre is {distance:.4} m from the base axis, at least {min:.4} m is needed"
            ),
            Self::ElbowOutOfReach { distance, min, max } => write!(
                f,
                "wrist 1 is {distance:.4} m from the shoulder, the arm reaches {min:.4} to {max:.4} m"
            ),
            Self::Inaccurate { d_so3, d_r3 } => write!(
                f,
                "a candidate missed the pose by d_SO3 = {d_so3:.2e}, d_R3 = {d_r3:.2e} m"
            ),
        }
    }
}

/// The solutions of one pose: at most 8, each verified, no two the same.
///
/// An empty set is a normal answer for an unreachable pose; [`IkSolutions::unreachable`] says why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolutions {
    solutions: [IkSolution; 8],
    len: usize,
    unreachable: Option<Unreachable>,
    radius: f64,
}

impl IkSolutions {
    fn empty(radius: f64) -> Self {
        let none = IkSolution {
            q: Joints::zeros(),
            branch: Branch {
                shoulder: Shoulder::Left,
                elbow: Elbow::Up,
                wrist: Wrist::Up,
            },
        };
        Self {
            solutions: [none; 8],
            len: 0,
            unreachable: None,
            radius,
        }
    }

    fn push(&mut self, s: IkSolution) {
        let same =
            |o: &IkSolution| (0..6).all(|i| wrap_angle(o.q[i] - s.q[i]).abs() < DUPLICATE_TOL);
        if !self.as_slice().iter().any(same) {
            self.solutions[self.len] = s;
            self.len += 1;
        }
    }

    fn miss(&mut self, reason: Unreachable) {
        self.unreachable.get_or_insert(reason);
    }

    /// The solutions as a slice.
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.solutions[..self.len]
    }

    /// Iterates over the solutions.
    pub fn iter(&self) -> std::slice::Iter<'_, IkSolution> {
        self.as_slice().iter()
    }

    /// The number of solutions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Why branches are missing: the first obstacle met, or `None` when none was.
    pub fn unreachable(&self) -> Option<Unreachable> {
        self.unreachable
    }

    /// The solution nearest to `current` (Euclidean joint distance), each joint taken as
    /// whichever of qᵢ, qᵢ − 2π, qᵢ + 2π within `limits` is closest to the current value.
    /// `None` when no solution fits the limits.
    pub fn nearest(&self, current: &Joints, limits: &[JointLimit; 6]) -> Option<IkSolution> {
        use std::f64::consts::TAU;
        let unwrap = |s: &IkSolution| -> Option<IkSolution> {
            let mut q = s.q;
            for i in 0..6 {
                q[i] = [s.q[i], s.q[i] - TAU, s.q[i] + TAU]
                    .into_iter()
                    .filter(|&x| limits[i].contains(x))
                    .min_by(|a, b| (a - current[i]).abs().total_cmp(&(b - current[i]).abs()))?;
            }
            Some(IkSolution {
                q,
                branch: s.branch,
            })
        };
        self.iter()
            .filter_map(unwrap)
            .min_by(|a, b| (a.q - current).norm().total_cmp(&(b.q - current).norm()))
    }

    /// The reference project's selection: drop elbow down; within [`REFERENCE_WRIST_RADIUS`]
    /// of the base axis drop wrist down (in), beyond it wrist up (out); drop shoulder left.
    /// The distance is the goal's horizontal distance from the base axis.
    pub fn reference(&self) -> Option<IkSolution> {
        let dropped_wrist = if self.radius < REFERENCE_WRIST_RADIUS {
            Wrist::Down
        } else {
            Wrist::Up
        };
        self.iter().copied().find(|s| {
            s.branch.elbow == Elbow::Up
                && s.branch.shoulder == Shoulder::Right
                && s.branch.wrist != dropped_wrist
        })
    }
}

impl<'a> IntoIterator for &'a IkSolutions {
    type Item = &'a IkSolution;
    type IntoIter = std::slice::Iter<'a, IkSolution>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl Robot {
    /// Every solution of q with fk(q) = `pose` (tool0 in base), at most 8, with their branches.
    ///
    /// `q6_preferred` is the value joint 6 takes where the wrist is singular (sin q₅ ≈ 0) on one
    /// wrist branch (the flipped branch has it + π); pass the current q₆. A rotation off SO(3)
    /// within [`ORTHONORMAL_TOL`](crate::se3::ORTHONORMAL_TOL) is solved for its projection. Errors only for invalid input: a non-finite or non-rigid pose, a
    /// non-finite `q6_preferred`, a model without UR geometry.
    pub fn ik(&self, pose: &Pose, q6_preferred: f64) -> Result<IkSolutions> {
        let ur = self.ur.as_ref().ok_or_else(|| Error::IkUnavailable {
            model: self.name.clone(),
        })?;
        // Solve for the nearest rigid pose, so that a rotation off SO(3) by rounding still verifies.
        let pose = &validate_pose(pose, "pose")?;
        if !q6_preferred.is_finite() {
            return Err(Error::NonFiniteJoint {
                what: "q6_preferred",
                joint: 6,
                value: q6_preferred,
            });
        }
        let mut out = IkSolutions::empty(pose.translation.vector.xy().norm());
        for candidate in ur.ik_candidates(pose, q6_preferred, &mut out) {
            let (d_so3, d_r3) = pose_distance(&self.fk(&candidate.q), pose);
            if d_so3 <= IK_VERIFY_TOL && d_r3 <= IK_VERIFY_TOL {
                out.push(candidate);
            } else {
                out.miss(Unreachable::Inaccurate { d_so3, d_r3 });
            }
        }
        Ok(out)
    }

    /// The solution nearest to `current` within the joint limits (see [`IkSolutions::nearest`]),
    /// with q₆ at a wrist singularity kept at its current value.
    pub fn ik_nearest(&self, pose: &Pose, current: &Joints) -> Result<Option<IkSolution>> {
        check_joints(current, "current")?;
        Ok(self.ik(pose, current[5])?.nearest(current, &self.limits))
    }
}

impl UrGeometry {
    /// The unverified candidates (see the module docs); obstacles are recorded in `out`.
    ///
    /// Sines and cosines are carried algebraically from the pose; each angle costs one `atan2`.
    /// The wrist flip (q₅, q₆, q₂₃₄) → (−q₅, q₆ + π, q₂₃₄ + π) gives the second wrist branch.
    fn ik_candidates(
        &self,
        pose: &Pose,
        q6_preferred: f64,
        out: &mut IkSolutions,
    ) -> impl Iterator<Item = IkSolution> + use<> {
        let r = pose.rotation.matrix();
        let (x6, y6, z6): (Vector3<f64>, Vector3<f64>, Vector3<f64>) =
            (r.column(0).into(), r.column(1).into(), r.column(2).into());
        let p5 = pose.translation.vector - z6 * self.d6;
        let rho = (p5.x * p5.x + p5.y * p5.y).sqrt();
        let mut found = [None; 8];
        // Rounding can put ρ a hair below |d₄| on the shoulder singularity itself.
        if rho < self.d4.abs() - REACH_TOL || rho == 0.0 {
            out.miss(Unreachable::WristNearBaseAxis {
                distance: rho,
                min: self.d4.abs(),
            });
            return found.into_iter().flatten();
        }
        // q₁ = ψ + α or ψ + π − α, with (cos ψ, sin ψ) = p₅xy/ρ and sin α = d₄/ρ.
        let (c_psi, s_psi) = (p5.x / rho, p5.y / rho);
        let s_alpha = (self.d4 / rho).clamp(-1.0, 1.0);
        let c_alpha = (1.0 - s_alpha * s_alpha).sqrt();
        let shoulders = [
            (
                c_psi * c_alpha - s_psi * s_alpha,
                s_psi * c_alpha + c_psi * s_alpha,
            ),
            (
                -(c_psi * c_alpha + s_psi * s_alpha),
                -(s_psi * c_alpha - c_psi * s_alpha),
            ),
        ];
        let reach = (
            (self.a2.abs() - self.a3.abs()).abs(),
            self.a2.abs() + self.a3.abs(),
        );
        let mut k = 0;
        for (c1, s1) in shoulders {
            let q1 = libm::atan2(s1, c1);
            let x1 = Vector3::new(c1, s1, 0.0);
            let z1 = Vector3::new(s1, -c1, 0.0);
            let shoulder = if self.d4 * p5.dot(&x1) < 0.0 {
                Shoulder::Left
            } else {
                Shoulder::Right
            };
            let c5 = z6.dot(&z1);
            let (a, b) = (z6.dot(&x1), z6.z);
            let s5 = (a * a + b * b).sqrt();
            let singular = s5 < WRIST_SINGULAR_TOL;
            let (s6, c6, q6) = if singular {
                let (s, c) = libm::sincos(q6_preferred);
                (s, c, q6_preferred)
            } else {
                let (s, c) = (-z1.dot(&y6), z1.dot(&x6));
                let h = (s * s + c * c).sqrt();
                (s / h, c / h, libm::atan2(s, c))
            };
            let x4 = (x6 * c6 - y6 * s6) * c5 - z6 * s5;
            let (c234, s234) = (x4.dot(&x1), x4.z);
            let wrist = WristAngles {
                q5: libm::atan2(s5, c5),
                q6,
                q234: libm::atan2(s234, c234),
                c234,
                s234,
            };
            for w in [wrist, wrist.flipped()] {
                for s in self.arm_candidates(&p5, &x1, &w, q1, shoulder, reach, out) {
                    found[k] = Some(s);
                    k += 1;
                }
            }
        }
        found.into_iter().flatten()
    }

    /// Both elbows of one shoulder and wrist: the planar 2R arm reaching wrist 1,
    /// p₄ = p₅ − d₅z₄ with z₄ = (s₂₃₄, −c₂₃₄, 0) in frame 1.
    #[allow(clippy::too_many_arguments)]
    fn arm_candidates(
        &self,
        p5: &Vector3<f64>,
        x1: &Vector3<f64>,
        w: &WristAngles,
        q1: f64,
        shoulder: Shoulder,
        (reach_min, reach_max): (f64, f64),
        out: &mut IkSolutions,
    ) -> impl Iterator<Item = IkSolution> + use<> {
        let x = p5.dot(x1) - self.d5 * w.s234;
        let y = p5.z - self.d1 + self.d5 * w.c234;
        let distance = (x * x + y * y).sqrt();
        let c3 = (distance * distance - self.a2 * self.a2 - self.a3 * self.a3)
            / (2.0 * self.a2 * self.a3);
        let mut found = [None; 2];
        if c3.abs() > 1.0 + REACH_TOL {
            out.miss(Unreachable::ElbowOutOfReach {
                distance,
                min: reach_min,
                max: reach_max,
            });
            return found.into_iter().flatten();
        }
        let c3 = c3.clamp(-1.0, 1.0);
        let s3 = (1.0 - c3 * c3).sqrt();
        let outward = if x >= 0.0 { 1.0 } else { -1.0 };
        let level = w.c234.abs() <= LABEL_TOL;
        let wrist = if -w.c234 > LABEL_TOL || (level && outward * w.s234 > 0.0) {
            Wrist::Up
        } else {
            Wrist::Down
        };
        // q₂ = atan2(y, x) − atan2(a₃ sin q₃, a₂ + a₃ cos q₃); the other elbow negates q₃ and β.
        let phi = libm::atan2(y, x);
        let beta = libm::atan2(self.a3 * s3, self.a2 + self.a3 * c3);
        let q3 = libm::atan2(s3, c3);
        for (slot, sign) in found.iter_mut().zip([1.0, -1.0]) {
            let (q2, q3) = (phi - sign * beta, sign * q3);
            let elbow = if -outward * self.a2 * self.a3 * sign * s3 > 0.0 {
                Elbow::Up
            } else {
                Elbow::Down
            };
            let q = Joints::new(q1, q2, q3, w.q234 - q2 - q3, w.q5, w.q6).map(wrap_angle);
            *slot = Some(IkSolution {
                q,
                branch: Branch {
                    shoulder,
                    elbow,
                    wrist,
                },
            });
        }
        found.into_iter().flatten()
    }
}

/// The wrist angles of one candidate, with cos and sin of q₂₃₄.
#[derive(Clone, Copy)]
struct WristAngles {
    q5: f64,
    q6: f64,
    q234: f64,
    c234: f64,
    s234: f64,
}

impl WristAngles {
    /// The other wrist branch: (q₅, q₆, q₂₃₄) → (−q₅, q₆ + π, q₂₃₄ + π).
    fn flipped(self) -> Self {
        use std::f64::consts::PI;
        Self {
            q5: -self.q5,
            q6: self.q6 + PI,
            q234: self.q234 + PI,
            c234: -self.c234,
            s234: -self.s234,
        }
    }
}
