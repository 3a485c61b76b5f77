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
//!
//! The angles of all candidates come from one batched `atan2` (20 angles). The check is
//! [`UrGeometry::fk`]'s closed form evaluated at the returned, wrapped angles: their sines and
//! cosines come from one batched `sin_cos` of the distinct returned values (28: each shoulder's
//! q₁ and q₅, each wrist's q₆, each arm's q₃, each slot's q₂ and q₄; −q₅ and −q₃ take the
//! negated sine, exactly what `sin_cos` gives for them), the chain is evaluated for all eight
//! slots side by side, and x₆, y₆, z₆ and the flange origin are compared with the goal rotated
//! into frame 1 by the candidate's own q₁ (the Frobenius and Euclidean distances do not depend
//! on the frame). Nothing of the solver's algebra but the returned angles enters the check, and
//! every entry of the rotation and of the position is compared.

use nalgebra::Vector3;

use crate::robot::JointLimit;
use crate::se3::validate_pose;
use crate::{Error, Joints, Pose, Result, Robot, UrGeometry, check_joints, trig, wrap_angle};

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

impl IkSolution {
    /// What the unused entries of [`IkSolutions`] hold.
    const PLACEHOLDER: Self = Self {
        q: Joints::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        branch: Branch {
            shoulder: Shoulder::Left,
            elbow: Elbow::Up,
            wrist: Wrist::Up,
        },
    };
}

impl IkSolutions {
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
    ///
    /// On an x86-64 CPU with AVX2 the same arithmetic runs compiled for AVX2 (four lanes where
    /// SSE2 has two); the answer is bit for bit the same, as no operation is fused or reordered.
    pub fn ik(&self, pose: &Pose, q6_preferred: f64) -> Result<IkSolutions> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `ik_avx2` needs only AVX2, which the CPU has: detected just above.
            #[allow(unsafe_code)]
            return unsafe { self.ik_avx2(pose, q6_preferred) };
        }
        self.ik_portable(pose, q6_preferred)
    }

    /// [`Robot::ik`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn ik_avx2(&self, pose: &Pose, q6_preferred: f64) -> Result<IkSolutions> {
        self.ik_portable(pose, q6_preferred)
    }

    /// [`Robot::ik`] for any CPU, inlined into [`Robot::ik_avx2`] to be compiled for AVX2 there.
    #[inline(always)]
    fn ik_portable(&self, pose: &Pose, q6_preferred: f64) -> Result<IkSolutions> {
        let ur = self.ur.as_ref().ok_or_else(|| Error::IkUnavailable {
            model: self.name.clone(),
        })?;
        // Solve for the nearest rigid pose, so that a rotation off SO(3) by rounding still verifies.
        let rigid = validate_pose(pose, "pose")?;
        // Unless its rotation was projected, the caller's own pose is read from here on: the
        // solver's loads then need not wait for the copy's stores.
        let pose = if rigid.rotation.matrix() == pose.rotation.matrix() {
            pose
        } else {
            &rigid
        };
        if !q6_preferred.is_finite() {
            return Err(Error::NonFiniteJoint {
                what: "q6_preferred",
                joint: 6,
                value: q6_preferred,
            });
        }
        let mut unreachable = None;
        let candidates = ur.ik_candidates(pose, q6_preferred, &mut unreachable);
        let squared = ur.verify(&candidates, pose);
        let distinct = candidates.distinct();
        let radius = pose.translation.vector.xy().norm();
        // The common case, tested without branches: all eight slots present, clearly within
        // the tolerance and distinct, so all are returned in order.
        let all = (0..8).fold(distinct, |all, k| {
            let (so3, r3) = squared[k];
            all & candidates.present[k]
                & (so3 <= CLEARLY_WITHIN_SQUARED)
                & (r3 <= CLEARLY_WITHIN_SQUARED)
        });
        if all {
            return Ok(IkSolutions {
                solutions: std::array::from_fn(|k| candidates.solution(k)),
                len: 8,
                unreachable,
                radius,
            });
        }
        // The slots returned, in order: verified, and not the same as one taken before.
        let (mut taken, mut len) = ([0; 8], 0);
        for (k, &(so3, r3)) in squared.iter().enumerate() {
            if !candidates.present[k] {
                continue;
            }
            if within_verify_tol(so3) && within_verify_tol(r3) {
                if distinct || !taken[..len].iter().any(|&t| candidates.same(t, k)) {
                    taken[len] = k;
                    len += 1;
                }
            } else {
                unreachable.get_or_insert(Unreachable::Inaccurate {
                    d_so3: so3.sqrt(),
                    d_r3: r3.sqrt(),
                });
            }
        }
        Ok(IkSolutions {
            solutions: std::array::from_fn(|n| {
                if n < len {
                    candidates.solution(taken[n])
                } else {
                    IkSolution::PLACEHOLDER
                }
            }),
            len,
            unreachable,
            radius,
        })
    }

    /// The solution nearest to `current` within the joint limits (see [`IkSolutions::nearest`]),
    /// with q₆ at a wrist singularity kept at its current value.
    pub fn ik_nearest(&self, pose: &Pose, current: &Joints) -> Result<Option<IkSolution>> {
        check_joints(current, "current")?;
        Ok(self.ik(pose, current[5])?.nearest(current, &self.limits))
    }
}

/// The unverified candidates: eight slots in the solver's order, slot k = 4i + 2w + e for
/// shoulder i (q₁ = ψ + α first), wrist w (as solved, then flipped) and elbow e (+q₃ first).
///
/// Each distinct wrapped angle is stored once; slot k's joints are
/// (q₁[i], q₂[k], ±q₃[2i + w], q₄[k], ±q₅[i], q₆[2i + w]), the minus signs on the flipped wrist
/// (q₅) and on the second elbow (q₃). q₅ and q₃ lie in [0, π], so their negations need no
/// wrapping. Absent slots hold finite placeholders.
#[derive(Clone, Copy)]
struct Candidates {
    q1: [f64; 2],
    q5: [f64; 2],
    q6: [f64; 4],
    q3: [f64; 4],
    q2: [f64; 8],
    q4: [f64; 8],
    branch: [Branch; 8],
    present: [bool; 8],
}

impl Candidates {
    fn none() -> Self {
        Self {
            q1: [0.0; 2],
            q5: [0.0; 2],
            q6: [0.0; 4],
            q3: [0.0; 4],
            q2: [0.0; 8],
            q4: [0.0; 8],
            branch: [Branch {
                shoulder: Shoulder::Left,
                elbow: Elbow::Up,
                wrist: Wrist::Up,
            }; 8],
            present: [false; 8],
        }
    }

    /// The signs (+1 or −1) that slot k applies to q₅ and to q₃.
    fn signs(k: usize) -> (f64, f64) {
        let sign = |negated: bool| if negated { -1.0 } else { 1.0 };
        (sign(k & 2 != 0), sign(k & 1 != 0))
    }

    /// The joints of slot k.
    #[inline(always)]
    fn joints(&self, k: usize) -> Joints {
        let (i, j) = (k / 4, k / 2);
        let (sign5, sign3) = Self::signs(k);
        Joints::new(
            self.q1[i],
            self.q2[k],
            sign3 * self.q3[j],
            self.q4[k],
            sign5 * self.q5[i],
            self.q6[j],
        )
    }

    /// Whether no two slots can be the same solution. Two slots of different shoulders differ
    /// in joint 1 unless q₁[0] and q₁[1] are the same angle; of one shoulder and different
    /// wrists, in joint 6 unless q₆ and its flip are; of one arm and different elbows, in
    /// joint 3 unless q₃ and −q₃ are (the arm stretched or folded). When none of these holds
    /// every pair differs in some joint and no comparison of whole solutions is needed.
    fn distinct(&self) -> bool {
        !same_angle(self.q1[0], self.q1[1])
            && (0..2).all(|i| !same_angle(self.q6[2 * i], self.q6[2 * i + 1]))
            && self.q3.iter().all(|&q3| !same_angle(q3, -q3))
    }

    /// Whether slots k and l are the same solution: within [`DUPLICATE_TOL`] in every joint.
    fn same(&self, k: usize, l: usize) -> bool {
        let (a, b) = (self.joints(k), self.joints(l));
        (0..6).all(|i| same_angle(a[i], b[i]))
    }

    /// Slot k as a solution.
    #[inline(always)]
    fn solution(&self, k: usize) -> IkSolution {
        IkSolution {
            q: self.joints(k),
            branch: self.branch[k],
        }
    }

    /// The present candidates with their slots.
    #[cfg(test)]
    fn iter(&self) -> impl Iterator<Item = (usize, IkSolution)> + '_ {
        (0..8)
            .filter(|&k| self.present[k])
            .map(|k| (k, self.solution(k)))
    }
}

/// What the two shoulders fix, side by side (shoulder i in lane i): joint 1, the wrist as
/// solved (the other wrist branch is its flip (q₅, q₆, q₂₃₄) → (−q₅, q₆ + π, q₂₃₄ + π)), and
/// the shoulder label.
struct Shoulders {
    c1: [f64; 2],
    s1: [f64; 2],
    label: [Shoulder; 2],
    c5: [f64; 2],
    s5: [f64; 2],
    c6: [f64; 2],
    s6: [f64; 2],
    /// sin q₅ ≈ 0: q₆ is the preferred value.
    singular: [bool; 2],
    c234: [f64; 2],
    s234: [f64; 2],
}

/// The planar 2R arms of the four shoulder and wrist branches side by side (arm j = 2i + w
/// in lane j), arm j reaching wrist 1 at (x[j], y[j]).
struct Arms {
    x: [f64; 4],
    y: [f64; 4],
    c3: [f64; 4],
    s3: [f64; 4],
    reachable: [bool; 4],
    wrist: [Wrist; 4],
}

/// The batched `atan2`: q₁, q₅, q₆, q₂₃₄ of each shoulder, then φ, β, q₃ of each arm.
const SHOULDER_ANGLES: usize = 4;
/// Angles per arm.
const ARM_ANGLES: usize = 3;
/// Angles in the batch.
const ANGLES: usize = 2 * SHOULDER_ANGLES + 4 * ARM_ANGLES;

/// Where shoulder i's angle n (q₁, q₅, q₆, q₂₃₄) sits in the batch: 2n + i.
const fn shoulder_angle(n: usize, i: usize) -> usize {
    2 * n + i
}

/// Where arm j's angle n (φ, β, q₃) sits in the batch: after the shoulders', 4n + j.
const fn arm_angle(n: usize, j: usize) -> usize {
    2 * SHOULDER_ANGLES + 4 * n + j
}

/// `[f(0), …, f(N − 1)]`: one value a lane.
#[inline(always)]
fn lanes<const N: usize>(f: impl FnMut(usize) -> f64) -> [f64; N] {
    std::array::from_fn(f)
}

/// +1 for arm j's wrist as solved, −1 for its flip.
fn flip(j: usize) -> f64 {
    if j & 1 == 0 { 1.0 } else { -1.0 }
}

impl UrGeometry {
    /// The unverified candidates (see the module docs); the first obstacle met goes to
    /// `unreachable` unless one is there.
    ///
    /// Sines and cosines are carried algebraically from the pose; the 20 distinct angles (q₁,
    /// q₅, q₆ and q₂₃₄ of each shoulder, φ, β and q₃ of each arm) come from one batched
    /// [`trig::atan2`].
    #[inline(always)]
    fn ik_candidates(
        &self,
        pose: &Pose,
        q6_preferred: f64,
        unreachable: &mut Option<Unreachable>,
    ) -> Candidates {
        use std::f64::consts::PI;
        let r = pose.rotation.matrix();
        let z6: Vector3<f64> = r.column(2).into();
        let p5 = pose.translation.vector - z6 * self.d6;
        let rho = (p5.x * p5.x + p5.y * p5.y).sqrt();
        // Rounding can put ρ a hair below |d₄| on the shoulder singularity itself.
        if rho < self.d4.abs() - REACH_TOL || rho == 0.0 {
            unreachable.get_or_insert(Unreachable::WristNearBaseAxis {
                distance: rho,
                min: self.d4.abs(),
            });
            return Candidates::none();
        }
        let sh = self.shoulders(pose, &p5, rho, q6_preferred);
        let arms = self.arms(&p5, &sh, unreachable);
        // Each kind of angle for both shoulders (or all four arms) side by side, so that the
        // arguments are computed and stored in pairs.
        let (mut ys, mut xs) = ([0.0; ANGLES], [0.0; ANGLES]);
        for (n, (y, x)) in [
            (sh.s1, sh.c1),
            (sh.s5, sh.c5),
            (sh.s6, sh.c6),
            (sh.s234, sh.c234),
        ]
        .into_iter()
        .enumerate()
        {
            ys[shoulder_angle(n, 0)..][..2].copy_from_slice(&y);
            xs[shoulder_angle(n, 0)..][..2].copy_from_slice(&x);
        }
        let beta_y: [f64; 4] = std::array::from_fn(|j| self.a3 * arms.s3[j]);
        let beta_x: [f64; 4] = std::array::from_fn(|j| self.a2 + self.a3 * arms.c3[j]);
        for (n, (y, x)) in [(arms.y, arms.x), (beta_y, beta_x), (arms.s3, arms.c3)]
            .into_iter()
            .enumerate()
        {
            ys[arm_angle(n, 0)..][..4].copy_from_slice(&y);
            xs[arm_angle(n, 0)..][..4].copy_from_slice(&x);
        }
        let angles = trig::atan2(&ys, &xs);
        let q6: [f64; 2] = std::array::from_fn(|i| {
            if sh.singular[i] {
                q6_preferred
            } else {
                angles[shoulder_angle(2, i)]
            }
        });
        // Slot k = 2j + e: q₂ = φ − β; the other elbow negates q₃ and β.
        let q2 = lanes::<8>(|k| {
            let (j, (_, sign)) = (k / 2, Candidates::signs(k));
            angles[arm_angle(0, j)] - sign * angles[arm_angle(1, j)]
        });
        // Every kind of angle is wrapped as whole rows, so that it is stored as vectors: the
        // check loads them as such.
        Candidates {
            q1: wrap_all([angles[shoulder_angle(0, 0)], angles[shoulder_angle(0, 1)]]),
            q5: [angles[shoulder_angle(1, 0)], angles[shoulder_angle(1, 1)]],
            q6: wrap_all([q6[0], q6[0] + PI, q6[1], q6[1] + PI]),
            q3: lanes::<4>(|j| angles[arm_angle(2, j)]),
            q2: wrap_all(q2),
            q4: wrap_all(lanes::<8>(|k| {
                let (j, (_, sign)) = (k / 2, Candidates::signs(k));
                let q234 = angles[shoulder_angle(3, j / 2)] + if j % 2 == 1 { PI } else { 0.0 };
                q234 - q2[k] - sign * angles[arm_angle(2, j)]
            })),
            branch: std::array::from_fn(|k| {
                let (j, (_, sign)) = (k / 2, Candidates::signs(k));
                let outward = if arms.x[j] >= 0.0 { 1.0 } else { -1.0 };
                let elbow = if -outward * self.a2 * self.a3 * sign * arms.s3[j] > 0.0 {
                    Elbow::Up
                } else {
                    Elbow::Down
                };
                Branch {
                    shoulder: sh.label[j / 2],
                    elbow,
                    wrist: arms.wrist[j],
                }
            }),
            present: std::array::from_fn(|k| arms.reachable[k / 2]),
        }
    }

    /// Both shoulders (q₁ = ψ + α and ψ + π − α, with (cos ψ, sin ψ) = p₅xy/ρ and
    /// sin α = d₄/ρ) and the wrist each fixes (steps 1 to 4 of the module docs), computed
    /// lane by lane.
    #[inline(always)]
    fn shoulders(&self, pose: &Pose, p5: &Vector3<f64>, rho: f64, q6_preferred: f64) -> Shoulders {
        let r = pose.rotation.matrix();
        let (x6, y6, z6): (Vector3<f64>, Vector3<f64>, Vector3<f64>) =
            (r.column(0).into(), r.column(1).into(), r.column(2).into());
        let inv_rho = 1.0 / rho;
        let (c_psi, s_psi) = (p5.x * inv_rho, p5.y * inv_rho);
        let s_alpha = (self.d4 * inv_rho).clamp(-1.0, 1.0);
        let c_alpha = (1.0 - s_alpha * s_alpha).sqrt();
        let c1 = [
            c_psi * c_alpha - s_psi * s_alpha,
            -(c_psi * c_alpha + s_psi * s_alpha),
        ];
        let s1 = [
            s_psi * c_alpha + c_psi * s_alpha,
            -(s_psi * c_alpha - c_psi * s_alpha),
        ];
        let x1 = |i: usize| Vector3::new(c1[i], s1[i], 0.0);
        let z1 = |i: usize| Vector3::new(s1[i], -c1[i], 0.0);
        let c5 = lanes::<2>(|i| z6.dot(&z1(i)));
        let s5 = lanes::<2>(|i| {
            let (a, b) = (z6.dot(&x1(i)), z6.z);
            (a * a + b * b).sqrt()
        });
        let singular = [0, 1].map(|i| s5[i] < WRIST_SINGULAR_TOL);
        let (s, c) = (
            lanes::<2>(|i| -z1(i).dot(&y6)),
            lanes::<2>(|i| z1(i).dot(&x6)),
        );
        let h = lanes::<2>(|i| (s[i] * s[i] + c[i] * c[i]).sqrt());
        let (mut s6, mut c6) = (lanes::<2>(|i| s[i] / h[i]), lanes::<2>(|i| c[i] / h[i]));
        if singular[0] || singular[1] {
            let (s, c) = libm::sincos(q6_preferred);
            for i in (0..2).filter(|&i| singular[i]) {
                (s6[i], c6[i]) = (s, c);
            }
        }
        let x4 = |i: usize| (x6 * c6[i] - y6 * s6[i]) * c5[i] - z6 * s5[i];
        Shoulders {
            c1,
            s1,
            label: std::array::from_fn(|i| {
                if self.d4 * p5.dot(&x1(i)) < 0.0 {
                    Shoulder::Left
                } else {
                    Shoulder::Right
                }
            }),
            c5,
            s5,
            c6,
            s6,
            singular,
            c234: lanes::<2>(|i| x4(i).dot(&x1(i))),
            s234: lanes::<2>(|i| x4(i).z),
        }
    }

    /// The planar 2R arms of both shoulders and wrist branches, lane by lane: wrist 1 at
    /// p₄ = p₅ − d₅z₄ with z₄ = (s₂₃₄, −c₂₃₄, 0) in frame 1, q₃ by the law of cosines (both
    /// elbows; none beyond reach, recorded in `unreachable`), and the wrist label.
    #[inline(always)]
    fn arms(
        &self,
        p5: &Vector3<f64>,
        sh: &Shoulders,
        unreachable: &mut Option<Unreachable>,
    ) -> Arms {
        let c234 = lanes::<4>(|j| flip(j) * sh.c234[j / 2]);
        let s234 = lanes::<4>(|j| flip(j) * sh.s234[j / 2]);
        let x = lanes::<4>(|j| p5.x * sh.c1[j / 2] + p5.y * sh.s1[j / 2] - self.d5 * s234[j]);
        let y = lanes::<4>(|j| p5.z - self.d1 + self.d5 * c234[j]);
        let c3 = lanes::<4>(|j| {
            (x[j] * x[j] + y[j] * y[j] - self.a2 * self.a2 - self.a3 * self.a3)
                / (2.0 * self.a2 * self.a3)
        });
        let reachable = c3.map(|c3| c3.abs() <= 1.0 + REACH_TOL);
        if let Some(j) = (0..4).find(|&j| !reachable[j]) {
            let reach = (self.a2.abs() - self.a3.abs()).abs();
            unreachable.get_or_insert(Unreachable::ElbowOutOfReach {
                distance: (x[j] * x[j] + y[j] * y[j]).sqrt(),
                min: reach,
                max: self.a2.abs() + self.a3.abs(),
            });
        }
        let c3 = c3.map(|c3| c3.clamp(-1.0, 1.0));
        Arms {
            x,
            y,
            c3,
            s3: c3.map(|c3| (1.0 - c3 * c3).sqrt()),
            reachable,
            wrist: std::array::from_fn(|j| {
                let outward = if x[j] >= 0.0 { 1.0 } else { -1.0 };
                let level = c234[j].abs() <= LABEL_TOL;
                if -c234[j] > LABEL_TOL || (level && outward * s234[j] > 0.0) {
                    Wrist::Up
                } else {
                    Wrist::Down
                }
            }),
        }
    }

    /// The forward-kinematics check of every present candidate: d_SO3 and d_R3 between the goal
    /// and [`UrGeometry::fk`]'s closed form at the candidate's returned angles.
    ///
    /// The sines and cosines of the distinct returned angles come from one batched
    /// [`trig::sin_cos`]; a negated angle (−q₅, −q₃) takes the negated sine and the same
    /// cosine, which is exactly what `sin_cos` returns for it. The chain is compared in frame 1
    /// (the goal rotated by the candidate's own joint 1 once per shoulder; the distances do not
    /// depend on the frame). Nothing from the solver's algebra enters but the returned angles.
    /// Returns (d_SO3², d_R3²); absent slots get (∞, ∞).
    #[inline(always)]
    fn verify(&self, candidates: &Candidates, goal: &Pose) -> [(f64, f64); 8] {
        let c = candidates;
        let angles: [f64; 28] = std::array::from_fn(|m| match m {
            0..2 => c.q1[m],
            2..4 => c.q5[m - 2],
            4..8 => c.q6[m - 4],
            8..12 => c.q3[m - 8],
            12..20 => c.q2[m - 12],
            _ => c.q4[m - 20],
        });
        let (sin, cos) = trig::sin_cos(&angles);
        // Joints 2 to 6 of every slot, built joint by joint (whole rows, so that they are
        // written as vectors).
        let slot_angle = |n: usize, k: usize| {
            let (sign5, sign3) = Candidates::signs(k);
            match n {
                0 => (12 + k, 1.0),
                1 => (8 + k / 2, sign3),
                2 => (20 + k, 1.0),
                3 => (2 + k / 4, sign5),
                _ => (4 + k / 2, 1.0),
            }
        };
        let s: [[f64; 8]; 5] = std::array::from_fn(|n| {
            std::array::from_fn(|k| {
                let (at, sign) = slot_angle(n, k);
                sign * sin[at]
            })
        });
        let co: [[f64; 8]; 5] =
            std::array::from_fn(|n| std::array::from_fn(|k| cos[slot_angle(n, k).0]));
        let tool = self.tool_in_frame_one(&s, &co);
        // Each shoulder's four slots side by side (so that the sums vectorise), each summed
        // over n, then v; the absent slots are masked afterwards.
        let (mut rotation, mut position) = ([0.0; 8], [0.0; 8]);
        for i in 0..2 {
            let g = FrameOneGoal::new(goal, self.d1, cos[i], sin[i]).0;
            let slots = 4 * i..4 * i + 4;
            for n in 0..3 {
                for v in 0..3 {
                    for (sum, t) in rotation[slots.clone()]
                        .iter_mut()
                        .zip(&tool[v][n][slots.clone()])
                    {
                        let d = t - g[v][n];
                        *sum += d * d;
                    }
                }
                for (sum, t) in position[slots.clone()]
                    .iter_mut()
                    .zip(&tool[3][n][slots.clone()])
                {
                    let d = t - g[3][n];
                    *sum += d * d;
                }
            }
        }
        std::array::from_fn(|k| {
            if c.present[k] {
                (rotation[k], position[k])
            } else {
                (f64::INFINITY, f64::INFINITY)
            }
        })
    }
}

/// The goal in frame 1 of one shoulder: x₆, y₆, z₆ and p − p₁, components along
/// x₁ = (c₁, s₁, 0), y₁ = (0, 0, 1), z₁ = (s₁, −c₁, 0).
struct FrameOneGoal([[f64; 3]; 4]);

impl FrameOneGoal {
    #[inline(always)]
    fn new(goal: &Pose, d1: f64, c1: f64, s1: f64) -> Self {
        let to_frame_one = |u: Vector3<f64>| [u.x * c1 + u.y * s1, u.z, u.x * s1 - u.y * c1];
        let r = goal.rotation.matrix();
        let origin = goal.translation.vector - Vector3::new(0.0, 0.0, d1);
        Self([
            to_frame_one(r.column(0).into()),
            to_frame_one(r.column(1).into()),
            to_frame_one(r.column(2).into()),
            to_frame_one(origin),
        ])
    }
}

/// A squared distance at most this is within [`IK_VERIFY_TOL`] without the square root (√ is
/// monotone and correctly rounded, and 0.99 leaves a wide margin for the rounding of tol²).
const CLEARLY_WITHIN_SQUARED: f64 = 0.99 * IK_VERIFY_TOL * IK_VERIFY_TOL;

/// Whether a squared distance d² has d ≤ [`IK_VERIFY_TOL`]: at most
/// [`CLEARLY_WITHIN_SQUARED`] without the square root, otherwise d is taken.
fn within_verify_tol(squared: f64) -> bool {
    squared <= CLEARLY_WITHIN_SQUARED || squared.sqrt() <= IK_VERIFY_TOL
}

/// Whether two angles in [−π, π] are within [`DUPLICATE_TOL`] modulo 2π: |wrap(a − b)| is the
/// smaller of d = |a − b| and |2π − d|.
fn same_angle(a: f64, b: f64) -> bool {
    let d = (a - b).abs();
    d < DUPLICATE_TOL || (std::f64::consts::TAU - d).abs() < DUPLICATE_TOL
}

/// [`wrap_angle`], with one subtraction of 2π where that suffices (the solver's sums lie within
/// a few π of zero).
fn wrap(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let y = if x > PI {
        x - TAU
    } else if x < -PI {
        x + TAU
    } else {
        x
    };
    if (-PI..=PI).contains(&y) {
        y
    } else {
        wrap_angle(x)
    }
}

/// [`wrap`] of every lane, the lanes side by side: the one subtraction or addition of 2π
/// taken by selects, and [`wrap`] lane by lane where that does not suffice.
#[inline(always)]
fn wrap_all<const N: usize>(x: [f64; N]) -> [f64; N] {
    use std::f64::consts::{PI, TAU};
    let y = lanes::<N>(|i| {
        if x[i] > PI {
            x[i] - TAU
        } else if x[i] < -PI {
            x[i] + TAU
        } else {
            x[i]
        }
    });
    if y.iter().fold(true, |ok, y| ok & (-PI..=PI).contains(y)) {
        y
    } else {
        x.map(wrap)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::pose_distance;

    /// Configurations spread over the joint space, with 8 solutions for most.
    fn configurations() -> impl Iterator<Item = Joints> {
        (0..500).map(|n| {
            let x = n as f64;
            Joints::from_fn(|i, _| wrap_angle(x * (0.7 + 0.37 * i as f64) + 0.3 * i as f64) * 0.999)
        })
    }

    /// The distances [`UrGeometry::verify`] reports for each present slot against a full
    /// [`UrGeometry::fk`] of the slot's joints and [`pose_distance`].
    fn assert_verify_is_fk(ur: &UrGeometry, c: &Candidates, goal: &Pose) {
        let errors = ur.verify(c, goal).map(|(r, p)| (r.sqrt(), p.sqrt()));
        for (k, s) in c.iter() {
            let (d_so3, d_r3) = pose_distance(&ur.fk(&s.q), goal);
            assert!(
                (errors[k].0 - d_so3).abs() < 1e-14,
                "{k}: {errors:?} {d_so3:e}"
            );
            assert!(
                (errors[k].1 - d_r3).abs() < 1e-14,
                "{k}: {errors:?} {d_r3:e}"
            );
        }
    }

    /// Poses of every kind [`Robot::ik`] meets: generic, wrist-singular (q₅ = 0, π), stretched
    /// and folded arms (q₃ = 0, π), the shoulder singularity, and random poses (mostly
    /// unreachable), each also 1e-10 off SO(3).
    fn poses_of_every_kind() -> Vec<Pose> {
        use rand::{RngExt, SeedableRng};
        let ur = UrGeometry::UR5;
        let mut configurations: Vec<Joints> = configurations().collect();
        for (n, q) in configurations.clone().into_iter().take(100).enumerate() {
            let mut q = q;
            q[4] = if n % 2 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            };
            q[2] = match n % 3 {
                0 => 0.0,
                1 => std::f64::consts::PI,
                _ => q[2],
            };
            configurations.push(q);
        }
        configurations.push(Joints::new(0.3, -2.1480205381021324, 1.0, 0.3, 0.8, 0.2));
        let mut poses: Vec<Pose> = configurations.iter().map(|q| ur.fk(q)).collect();
        let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(2);
        for _ in 0..500 {
            let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
            let at = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
            poses.push(Pose::from_parts(
                at.into(),
                nalgebra::Rotation3::from_scaled_axis(axis * 3.0),
            ));
        }
        let off_so3: Vec<Pose> = poses
            .iter()
            .map(|p| {
                let mut m = p.rotation.into_inner();
                m[(0, 1)] += 1e-10;
                Pose::from_parts(p.translation, nalgebra::Rotation3::from_matrix_unchecked(m))
            })
            .collect();
        poses.extend(off_so3);
        poses
    }

    /// [`Robot::ik`] as dispatched (compiled for AVX2 where the CPU has it) answers bit for bit
    /// as the portable build of the same code.
    #[test]
    fn dispatched_ik_is_the_portable_ik_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: Robot::ik is the portable build, compared with itself");
        }
        let robot = Robot::ur5();
        let (mut eight, mut empty) = (0, 0);
        for pose in poses_of_every_kind() {
            for q6 in [0.0, 1.3] {
                let a = robot.ik(&pose, q6).unwrap();
                let b = robot.ik_portable(&pose, q6).unwrap();
                assert_eq!(a.len(), b.len(), "{pose:?}");
                assert_eq!(
                    format!("{:?}", a.unreachable()),
                    format!("{:?}", b.unreachable())
                );
                assert_eq!(a.radius.to_bits(), b.radius.to_bits());
                for (x, y) in a.iter().zip(&b) {
                    assert_eq!(x.branch, y.branch);
                    assert_eq!(x.q.map(f64::to_bits), y.q.map(f64::to_bits), "{pose:?}");
                }
                eight += usize::from(a.len() == 8);
                empty += usize::from(a.is_empty());
            }
        }
        assert!(eight > 500 && empty > 500, "{eight} {empty}");
    }

    #[test]
    fn verify_is_the_forward_kinematics_of_the_returned_angles() {
        let ur = UrGeometry::UR5;
        for q in configurations() {
            let goal = ur.fk(&q);
            let c = ur.ik_candidates(&goal, q[5], &mut None);
            assert_verify_is_fk(&ur, &c, &goal);
        }
    }

    #[test]
    fn verify_rejects_a_wrong_angle_in_any_joint() {
        let ur = UrGeometry::UR5;
        let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.4, 0.3);
        let goal = ur.fk(&q);
        let exact = ur.ik_candidates(&goal, q[5], &mut None);
        let within = |(r, p): (f64, f64)| within_verify_tol(r) && within_verify_tol(p);
        assert!(ur.verify(&exact, &goal).into_iter().all(within));
        type Corrupt = fn(&mut Candidates);
        let corruptions: [(Corrupt, [bool; 8]); 6] = [
            (
                |c| c.q1[1] += 1e-7,
                [false, false, false, false, true, true, true, true],
            ),
            (
                |c| c.q2[3] += 1e-7,
                [false, false, false, true, false, false, false, false],
            ),
            (
                |c| c.q3[0] += 1e-7,
                [true, true, false, false, false, false, false, false],
            ),
            (
                |c| c.q4[6] -= 1e-7,
                [false, false, false, false, false, false, true, false],
            ),
            (
                |c| c.q5[0] += 1e-7,
                [true, true, true, true, false, false, false, false],
            ),
            (
                |c| c.q6[2] += 1e-7,
                [false, false, false, false, true, true, false, false],
            ),
        ];
        for (corrupt, wrong) in corruptions {
            let mut c = exact;
            corrupt(&mut c);
            let errors = ur.verify(&c, &goal);
            for k in 0..8 {
                let rejected = !within(errors[k]);
                assert_eq!(rejected, wrong[k], "slot {k}: {errors:?}");
            }
            assert_verify_is_fk(&ur, &c, &goal);
        }
    }
}
