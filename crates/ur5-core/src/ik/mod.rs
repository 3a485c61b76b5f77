//! Analytic inverse kinematics of a UR arm: every solution, labelled by branch.
//!
//! With p₅ = p − d₆z₆ the wrist centre (wrist 3, DH frame 5's origin) of the tool pose (R, p),
//! the UR geometry (see [`crate::ur`]) gives, in order:
//!
//! 1. q₁ from p₅·z₁ = d₄: q₁ = ψ + asin(d₄/ρ) or ψ + π − asin(d₄/ρ), ψ = atan2(p₅y, p₅x),
//!    ρ = ‖(p₅x, p₅y)‖ (no solution when ρ < |d₄|: the wrist centre is too near the base axis);
//! 2. q₅ from z₆·z₁ = cos q₅ and ‖z₆ × z₁‖ = |sin q₅|, both signs;
//! 3. q₆ from z₁·x₆ = sin q₅ cos q₆ and z₁·y₆ = −sin q₅ sin q₆ (the caller's preferred value
//!    when |sin q₅| < [`WRIST_SINGULAR_TOL`]: only q₂₃₄ + cos q₅·q₆ is then fixed; the flipped
//!    wrist branch (−q₅, q₆ + π, q₂₃₄ + π) then has the preferred value + π);
//! 4. q₂₃₄ from x₄ = cos q₅ x₅ − sin q₅ z₅ with x₅ = cos q₆ x₆ − sin q₆ y₆;
//! 5. q₃ and q₂ from the planar 2R arm reaching wrist 1 (p₄ = p₅ − d₅z₄ projected on the
//!    arm plane) (law of cosines, both elbows; no solution beyond reach), and
//!    q₄ = q₂₃₄ − q₂ − q₃;
//! 6. near the wrist singularity (|sin q₅| < [`WRIST_NEAR_SINGULAR_TOL`]), where wrist 1 of a
//!    wrist branch is out of reach: the rotation fixes q₆ only loosely there (not at all at the
//!    singularity, to about 1e-16/|sin q₅| near it), so q₂₃₄ moves by the least Δ that brings
//!    wrist 1 [`REACH_MARGIN`] inside the reach and q₆ by −Δ·sign(cos q₅), provided
//!    |sin q₅|·|Δ| ≤ [`IK_VERIFY_TOL`]/2 (the rotation then still passes the check), and
//!    step 5 is taken again.
//!
//! That is up to 2 × 2 × 2 = 8 solutions. Each is wrapped into [−π, π], checked by forward
//! kinematics (both metrics within [`IK_VERIFY_TOL`]) and labelled by where the arm's joints
//! physically are (see [`Shoulder`], [`Elbow`], [`Wrist`]).
//!
//! Two solvers take these steps and give the same answers: [`scalar::solve`], one shoulder,
//! wrist and elbow at a time, written to be read against this list (the test oracle), and the
//! lane-by-lane form that [`Robot::ik`] runs.

use crate::robot::JointLimit;
use crate::se3::validate_pose;
use crate::{Error, Joints, Pose, Result, Robot, UrGeometry, check_joints};

pub mod fit;
mod lanes;
mod refine_lanes;
pub mod scalar;

#[cfg(test)]
mod tests;

/// Largest d_SO3 and d_R3 (m) between a solution's forward kinematics and the goal.
pub const IK_VERIFY_TOL: f64 = 1e-9;

/// Below this |sin q₅| the wrist is singular and q₆ takes the caller's preferred value.
pub const WRIST_SINGULAR_TOL: f64 = 1e-10;

/// Below this |sin q₅| the rounding of q₆ (about 1e-16/|sin q₅| rad) can carry wrist 1 past a
/// reach boundary by more than [`REACH_TOL`], so q₆ may be moved to bring it back (step 6).
pub const WRIST_NEAR_SINGULAR_TOL: f64 = 1e-4;

/// How far inside the reach (in cos q₃) step 6 puts wrist 1, where the reach is that wide:
/// enough that q₃ (about √(2·margin) from 0 or π there) is well conditioned.
pub const REACH_MARGIN: f64 = 1e-6;

/// Two solutions closer than this in every (wrapped) joint are one solution.
pub const DUPLICATE_TOL: f64 = 1e-9;

/// Slack (m, or the dimensionless cos q₃) by which a pose may miss a reach boundary through
/// rounding and still be solved; the fk check then decides.
pub const REACH_TOL: f64 = 1e-12;

/// Tolerance of the geometric tests that decide a label (m, or a dimensionless component).
pub const LABEL_TOL: f64 = 1e-9;

/// Horizontal distance from the base axis (m) at which the course selection policy switches
/// from "drop wrist in" to "drop wrist out".
pub const COURSE_WRIST_RADIUS: f64 = 0.3;

/// Which side of the reach the shoulder offset lies on, as with a human arm.
///
/// The arm's links lie in a vertical plane offset by d₄ from the base axis. Seen from above,
/// facing from the base axis towards the wrist centre, that offset points to the **left**
/// (a left arm) or to the **right** (a right arm). At q = 0 the UR5 is a left arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Elbow {
    /// Elbow above the shoulder–wrist line.
    Up,
    /// Elbow below it.
    Down,
}

/// Where the wrist centre is relative to wrist 2 (the course project calls this wrist out/in).
///
/// **Up** means wrist 3 (joint 6, the wrist centre) lies above wrist 2 (joint 5) along the
/// joint-5 axis. When the two are level within [`LABEL_TOL`], as for every pose with the tool
/// pointing straight down, **up** means wrist 3 lies farther out along the arm's reach than
/// wrist 2 ("wrist out").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Wrist {
    /// Wrist 3 above (or, level, outside) wrist 2.
    Up,
    /// Wrist 3 below (or, level, inside) wrist 2.
    Down,
}

/// The branch of an inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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

impl Branch {
    /// Every branch, in the order of [`Branch::index`].
    pub const ALL: [Branch; 8] = {
        let mut all = [Branch {
            shoulder: Shoulder::Left,
            elbow: Elbow::Up,
            wrist: Wrist::Up,
        }; 8];
        let mut k = 0;
        while k < 8 {
            all[k] = Branch {
                shoulder: if k & 4 == 0 {
                    Shoulder::Left
                } else {
                    Shoulder::Right
                },
                elbow: if k & 2 == 0 { Elbow::Up } else { Elbow::Down },
                wrist: if k & 1 == 0 { Wrist::Up } else { Wrist::Down },
            };
            k += 1;
        }
        all
    };

    /// The branch's place in [`Branch::ALL`]: 4 for a right shoulder, 2 for a lower elbow, 1 for
    /// a lower wrist, summed.
    pub fn index(&self) -> usize {
        usize::from(self.shoulder == Shoulder::Right) * 4
            + usize::from(self.elbow == Elbow::Down) * 2
            + usize::from(self.wrist == Wrist::Down)
    }
}

impl Elbow {
    /// The elbow on the other side.
    pub fn other(self) -> Self {
        match self {
            Self::Up => Self::Down,
            Self::Down => Self::Up,
        }
    }
}

impl UrGeometry {
    /// The branch of the configuration q, by the definitions the solver labels with (see
    /// [`Shoulder`], [`Elbow`], [`Wrist`]), from wrist 1 at x = a₂ cos q₂ + a₃ cos q₂₃ along x₁
    /// and the wrist centre at x + d₅ sin q₂₃₄: the shoulder is left when d₄ (x + d₅ sin q₂₃₄) < 0;
    /// with o = sign(x) the outward sense, the elbow is up when −o a₂a₃ sin q₃ > 0; the wrist is
    /// up when −cos q₂₃₄ > [`LABEL_TOL`] or, level, when o sin q₂₃₄ > 0.
    pub fn branch_at(&self, q: &Joints) -> Branch {
        self.branch_and_clearance(q).0
    }

    /// [`UrGeometry::branch_at`] and how far each label is from changing: the wrist centre's
    /// distance x + d₅ sin q₂₃₄ (m) for the shoulder, the least of |x| (m) and |sin q₃| for the
    /// elbow, and |cos q₂₃₄| for the wrist.
    pub(crate) fn branch_and_clearance(&self, q: &Joints) -> (Branch, [f64; 3]) {
        self.branches_and_clearances(&std::array::from_fn(|i| [q[i]]))[0]
    }

    /// [`UrGeometry::branch_and_clearance`] of N configurations side by side, `q[i][k]` joint
    /// i + 1 of configuration k (the sines and cosines of all of them at once).
    #[inline(always)]
    pub(crate) fn branches_and_clearances<const N: usize>(
        &self,
        q: &[[f64; N]; 6],
    ) -> [(Branch, [f64; 3]); N] {
        let q23: [f64; N] = std::array::from_fn(|k| q[1][k] + q[2][k]);
        let q234: [f64; N] = std::array::from_fn(|k| q23[k] + q[3][k]);
        let (_, c2) = crate::trig::sin_cos_any(&q[1]);
        let (_, c23) = crate::trig::sin_cos_any(&q23);
        let (s234, c234) = crate::trig::sin_cos_any(&q234);
        let (s3, _) = crate::trig::sin_cos_any(&q[2]);
        std::array::from_fn(|k| {
            let x = self.a2 * c2[k] + self.a3 * c23[k];
            let (s234, c234, s3) = (s234[k], c234[k], s3[k]);
            let outward = if x >= 0.0 { 1.0 } else { -1.0 };
            let level = c234.abs() <= LABEL_TOL;
            let along = x + self.d5 * s234;
            let branch = Branch {
                shoulder: if self.d4 * along < 0.0 {
                    Shoulder::Left
                } else {
                    Shoulder::Right
                },
                elbow: if -outward * self.a2 * self.a3 * s3 > 0.0 {
                    Elbow::Up
                } else {
                    Elbow::Down
                },
                wrist: if -c234 > LABEL_TOL || (level && outward * s234 > 0.0) {
                    Wrist::Up
                } else {
                    Wrist::Down
                },
            };
            (branch, [along.abs(), x.abs().min(s3.abs()), c234.abs()])
        })
    }

    /// The other elbow's configuration for the same wrist 1 and wrist: q₃ → −q₃,
    /// q₂ → q₂ + 2β with β = atan2(a₃ sin q₃, a₂ + a₃ cos q₃) (the planar 2R arm's two
    /// solutions), q₄ so that q₂₃₄ is kept.
    pub fn elbow_mirror(&self, q: &Joints) -> Joints {
        let beta = (self.a3 * q[2].sin()).atan2(self.a2 + self.a3 * q[2].cos());
        let mut m = *q;
        m[1] = q[1] + 2.0 * beta;
        m[2] = -q[2];
        m[3] = q[3] - 2.0 * beta + 2.0 * q[2];
        m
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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    /// The Newton steps of a chain near a UR arm ([`fit`]) reached no solution of their own
    /// from some analytic solutions of the fitted arm ([`IkSolutions::unconverged`] names the
    /// branches): they stopped short of the pose, or reached a solution already found or one
    /// read as another branch (the distances are then 0).
    NotConverged {
        /// The largest d_SO3 to the goal where the steps of those branches stopped.
        d_so3: f64,
        /// The largest d_R3 to the goal where the steps of those branches stopped (m).
        d_r3: f64,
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
            // Beyond what f64 can measure (a pose at 1e308 m): nothing to show but the reach.
            Self::ElbowOutOfReach { distance, min, max } if !distance.is_finite() => write!(
                f,
                "wrist 1 is too far from the shoulder to measure, the arm reaches {min:.4} to {max:.4} m"
            ),
            Self::ElbowOutOfReach { distance, min, max } => write!(
                f,
                "wrist 1 is {distance:.4} m from the shoulder, the arm reaches {min:.4} to {max:.4} m"
            ),
            Self::NotConverged { d_so3, d_r3 } => write!(
                f,
                "the refinement on the chain reached no solution of its own for some branches \
                 (stopped at d_SO3 = {d_so3:.2e}, d_R3 = {d_r3:.2e} m at the farthest)"
            ),
            Self::Inaccurate { d_so3, d_r3 } => write!(
                f,
                "a candidate missed the pose by d_SO3 = {d_so3:.2e}, d_R3 = {d_r3:.2e} m"
            ),
        }
    }
}

impl Unreachable {
    /// [`Unreachable::ElbowOutOfReach`] for wrist 1 at (x, y) in the arm plane of `ur`.
    fn elbow_out_of_reach(ur: &UrGeometry, x: f64, y: f64) -> Self {
        Self::ElbowOutOfReach {
            distance: x.hypot(y),
            min: (ur.a2.abs() - ur.a3.abs()).abs(),
            max: ur.a2.abs() + ur.a3.abs(),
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
    /// Bit [`Branch::index`] set: that branch's refinement reached no solution of its own.
    unconverged: u8,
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

    /// The branches whose analytic solution of the fitted arm did not refine to a solution of
    /// the chain carrying that branch (robots near a UR arm, [`fit`]); none for a UR arm
    /// itself. Every branch of the fitted arm's distinct solutions is either among the
    /// solutions or here (where two of its solutions are one, as at a stretched elbow, the
    /// branch of the second is neither).
    pub fn unconverged(&self) -> impl Iterator<Item = Branch> + '_ {
        Branch::ALL
            .into_iter()
            .filter(|b| self.unconverged & (1 << b.index()) != 0)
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

    /// The course project's selection: drop elbow down; within [`COURSE_WRIST_RADIUS`] of the
    /// base axis drop wrist down (in), beyond it wrist up (out); drop shoulder left.
    /// The distance is the goal's horizontal distance from the base axis.
    pub fn course(&self) -> Option<IkSolution> {
        let dropped_wrist = if self.radius < COURSE_WRIST_RADIUS {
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
    /// wrist branch (the flipped branch has it + π), unless wrist 1 is then out of reach (step 6
    /// of the [module docs](self)); pass the current q₆. A rotation off SO(3) within
    /// [`ORTHONORMAL_TOL`](crate::se3::ORTHONORMAL_TOL) is solved for its projection. Errors only
    /// for invalid input: a non-finite or non-rigid pose, a non-finite `q6_preferred`, a chain
    /// that is no UR arm.
    ///
    /// A robot without a [`UrGeometry`] of its own but near one (a calibrated arm, a URDF of a UR
    /// arm) is solved through the fitted arm of [`fit`]: refined to [`fit::REFINE_TOL`] unless
    /// it is exact, with the branches whose refinement reached no solution of its own in
    /// [`IkSolutions::unconverged`].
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
        let rigid = self.ik_input(pose, q6_preferred)?;
        let Some(ur) = &self.ur else {
            return Ok(self.fitted()?.ik(&rigid, q6_preferred));
        };
        // Unless its rotation was projected, the caller's own pose is read from here on: the
        // solver's loads then need not wait for the copy's stores.
        let pose = if rigid.rotation.matrix() == pose.rotation.matrix() {
            pose
        } else {
            &rigid
        };
        ur.ik_lanes(pose, q6_preferred)
    }

    /// The checks of [`Robot::ik`]'s input: the pose with its rotation projected onto SO(3)
    /// (the same pose where it is orthonormal to rounding) and a finite `q6_preferred`.
    #[inline(always)]
    fn ik_input(&self, pose: &Pose, q6_preferred: f64) -> Result<Pose> {
        // Solve for the nearest rigid pose, so that a rotation off SO(3) by rounding still verifies.
        let rigid = validate_pose(pose, "pose")?;
        if !q6_preferred.is_finite() {
            return Err(Error::NonFiniteJoint {
                what: "q6_preferred",
                joint: 6,
                value: q6_preferred,
            });
        }
        Ok(rigid)
    }

    /// The UR arm fitted to the chain, or the error that there is no inverse kinematics.
    fn fitted(&self) -> Result<&fit::UrFit> {
        self.fit.as_ref().map_err(|reason| Error::IkUnavailable {
            model: self.name.clone(),
            reason: reason.clone(),
        })
    }

    /// The solution nearest to `current` within the joint limits (see [`IkSolutions::nearest`]),
    /// with q₆ at a wrist singularity kept at its current value.
    pub fn ik_nearest(&self, pose: &Pose, current: &Joints) -> Result<Option<IkSolution>> {
        check_joints(current, "current")?;
        Ok(self.ik(pose, current[5])?.nearest(current, &self.limits))
    }
}
