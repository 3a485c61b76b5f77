//! The inverse-kinematics steps of the [module docs](super) for both shoulders and all four
//! arms side by side, as [`Robot::ik`](crate::Robot::ik) runs them: shaped for 2- and 4-wide
//! lanes, one batched `atan2` and one batched `sin_cos`; see BENCHMARKS.md `ik_all`. The plain
//! form of the same steps is [`super::scalar`]; the candidates' check is in [`check`].

use nalgebra::Vector3;

use super::{
    Branch, DUPLICATE_TOL, Elbow, IK_VERIFY_TOL, IkSolution, IkSolutions, LABEL_TOL, REACH_TOL,
    Shoulder, Unreachable, WRIST_NEAR_SINGULAR_TOL, WRIST_SINGULAR_TOL, Wrist, scalar,
};
use crate::{Joints, Pose, Result, UrGeometry, trig, wrap_angle};

mod check;

use check::{CLEARLY_WITHIN_SQUARED, within_verify_tol};

impl UrGeometry {
    /// Every solution of a validated `pose` (see [`Robot::ik`](crate::Robot::ik)).
    #[inline(always)]
    pub(super) fn ik_lanes(&self, pose: &Pose, q6_preferred: f64) -> Result<IkSolutions> {
        let mut unreachable = None;
        let candidates = self.ik_candidates(pose, q6_preferred, &mut unreachable);
        let squared = self.verify(&candidates, pose);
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
                unconverged: 0,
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
            solutions: candidates.solutions(&taken[..len]),
            len,
            unreachable,
            radius,
            unconverged: 0,
        })
    }
}

impl UrGeometry {
    /// The candidates of [`UrGeometry::ik_lanes`] unverified, each solution once, in slot
    /// order: the seeds of a chain near this arm ([`super::fit`]), refined on the chain itself,
    /// so that a check on this arm would be work thrown away.
    #[inline(always)]
    pub(super) fn ik_seeds(&self, pose: &Pose, q6_preferred: f64) -> IkSolutions {
        let mut unreachable = None;
        let candidates = self.ik_candidates(pose, q6_preferred, &mut unreachable);
        let distinct = candidates.distinct();
        let (mut taken, mut len) = ([0; 8], 0);
        for k in (0..8).filter(|&k| candidates.present[k]) {
            if distinct || !taken[..len].iter().any(|&t| candidates.same(t, k)) {
                taken[len] = k;
                len += 1;
            }
        }
        IkSolutions {
            solutions: candidates.solutions(&taken[..len]),
            len,
            unreachable,
            radius: pose.translation.vector.xy().norm(),
            unconverged: 0,
        }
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

    /// The solutions of the slots `taken`, in order, placeholders after them.
    #[inline(always)]
    fn solutions(&self, taken: &[usize]) -> [IkSolution; 8] {
        std::array::from_fn(|n| {
            taken
                .get(n)
                .map_or(IkSolution::PLACEHOLDER, |&k| self.solution(k))
        })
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
    /// The arms whose wrist step 6 moved, with their q₆ and q₂₃₄, if any.
    moved: Option<[Option<(f64, f64)>; 4]>,
}

/// Wrist 1 of the four arms side by side, before the arms are solved: x₄'s components
/// (c₂₃₄, s₂₃₄), wrist 1 at (x, y), cos q₃ unclamped, and the arms step 6 moved.
struct Reach {
    c234: [f64; 4],
    s234: [f64; 4],
    x: [f64; 4],
    y: [f64; 4],
    c3: [f64; 4],
    reachable: [bool; 4],
    moved: Option<[Option<(f64, f64)>; 4]>,
}

impl Reach {
    /// The arms solved: cos q₃ clamped, sin q₃ ≥ 0, and the wrist labels.
    #[inline(always)]
    fn arms(self) -> Arms {
        let Self {
            c234,
            s234,
            x,
            y,
            c3,
            reachable,
            moved,
        } = self;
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
            moved,
        }
    }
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

/// The wrapped q₆ (of each arm) and q₄ (of each slot) of the arms whose wrist step 6 moved
/// (`moved[j]` = (q₆, q₂₃₄) of arm j), from q₂ before wrapping and q₃ of each arm.
#[cold]
fn take_moved_wrists(
    moved: &[Option<(f64, f64)>; 4],
    q2: &[f64; 8],
    q3: &[f64; 4],
    q6: &mut [f64; 4],
    q4: &mut [f64; 8],
) {
    for (j, m) in moved.iter().enumerate() {
        if let Some((q6_moved, q234)) = *m {
            q6[j] = wrap_angle(q6_moved);
            for k in [2 * j, 2 * j + 1] {
                let (_, sign) = Candidates::signs(k);
                q4[k] = wrap_angle(q234 - q2[k] - sign * q3[j]);
            }
        }
    }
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
        let arms = self.arms(pose, &p5, &sh, q6_preferred, unreachable);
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
        let q3 = lanes::<4>(|j| angles[arm_angle(2, j)]);
        // Every kind of angle is wrapped as whole rows, so that it is stored as vectors: the
        // check loads them as such.
        let mut q6 = wrap_all([q6[0], q6[0] + PI, q6[1], q6[1] + PI]);
        let mut q4 = wrap_all(lanes::<8>(|k| {
            let (j, (_, sign)) = (k / 2, Candidates::signs(k));
            let q234 = angles[shoulder_angle(3, j / 2)] + if j % 2 == 1 { PI } else { 0.0 };
            q234 - q2[k] - sign * q3[j]
        }));
        if let Some(moved) = &arms.moved {
            take_moved_wrists(moved, &q2, &q3, &mut q6, &mut q4);
        }
        Candidates {
            q1: wrap_all([angles[shoulder_angle(0, 0)], angles[shoulder_angle(0, 1)]]),
            q5: [angles[shoulder_angle(1, 0)], angles[shoulder_angle(1, 1)]],
            q6,
            q3,
            q2: wrap_all(q2),
            q4,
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
        pose: &Pose,
        p5: &Vector3<f64>,
        sh: &Shoulders,
        q6_preferred: f64,
        unreachable: &mut Option<Unreachable>,
    ) -> Arms {
        let c234 = lanes::<4>(|j| flip(j) * sh.c234[j / 2]);
        let s234 = lanes::<4>(|j| flip(j) * sh.s234[j / 2]);
        let x = lanes::<4>(|j| p5.x * sh.c1[j / 2] + p5.y * sh.s1[j / 2] - self.d5 * s234[j]);
        let y = lanes::<4>(|j| p5.z - self.d1 + self.d5 * c234[j]);
        let c3 = lanes::<4>(|j| self.cos_q3(x[j], y[j]));
        let reach = Reach {
            c234,
            s234,
            x,
            y,
            c3,
            reachable: c3.map(|c3| c3.abs() <= 1.0 + REACH_TOL),
            moved: None,
        };
        if reach.reachable.contains(&false) {
            return self.arms_out_of_reach(pose, p5, sh, q6_preferred, reach, unreachable);
        }
        reach.arms()
    }

    /// [`UrGeometry::arms`] where some arm is out of reach: step 6, then the first arm still out
    /// of reach goes to `unreachable`.
    #[cold]
    #[inline(never)]
    fn arms_out_of_reach(
        &self,
        pose: &Pose,
        p5: &Vector3<f64>,
        sh: &Shoulders,
        q6_preferred: f64,
        reach: Reach,
        unreachable: &mut Option<Unreachable>,
    ) -> Arms {
        let reach = self.reach_near_singularity(pose, p5, sh, q6_preferred, reach);
        if let Some(j) = (0..4).find(|&j| !reach.reachable[j]) {
            unreachable.get_or_insert(Unreachable::elbow_out_of_reach(
                self, reach.x[j], reach.y[j],
            ));
        }
        reach.arms()
    }

    /// cos q₃ of the planar arm reaching wrist 1 at (x, y): (x² + y² − a₂² − a₃²)/(2a₂a₃).
    #[inline(always)]
    fn cos_q3(&self, x: f64, y: f64) -> f64 {
        (x * x + y * y - self.a2 * self.a2 - self.a3 * self.a3) / (2.0 * self.a2 * self.a3)
    }

    /// Step 6 of the module docs for each arm out of reach: q₂₃₄ moved by
    /// [`scalar::reach_correction`]'s Δ and q₆ by −Δ·sign(cos q₅), where the wrist is near
    /// singular and |sin q₅|·|Δ| ≤ [`IK_VERIFY_TOL`]/2; the arm is then solved again.
    fn reach_near_singularity(
        &self,
        pose: &Pose,
        p5: &Vector3<f64>,
        sh: &Shoulders,
        q6_preferred: f64,
        mut reach: Reach,
    ) -> Reach {
        use std::f64::consts::PI;
        let r = pose.rotation.matrix();
        let (x6, y6, z6): (Vector3<f64>, Vector3<f64>, Vector3<f64>) =
            (r.column(0).into(), r.column(1).into(), r.column(2).into());
        for j in 0..4 {
            let i = j / 2;
            if reach.reachable[j] || sh.s5[i] >= WRIST_NEAR_SINGULAR_TOL {
                continue;
            }
            let centre = (p5.x * sh.c1[i] + p5.y * sh.s1[i], p5.z - self.d1);
            let q234 = libm::atan2(reach.s234[j], reach.c234[j]);
            let Some(delta) = scalar::reach_correction(self, centre, q234) else {
                continue;
            };
            if sh.s5[i] * delta.abs() > IK_VERIFY_TOL / 2.0 {
                continue;
            }
            let solved = if sh.singular[i] {
                q6_preferred
            } else {
                libm::atan2(sh.s6[i], sh.c6[i])
            };
            let q6 = solved + if j % 2 == 1 { PI } else { 0.0 } - delta * sh.c5[i].signum();
            let (s6, c6) = libm::sincos(q6);
            let x4 = (x6 * c6 - y6 * s6) * sh.c5[i] - z6 * (flip(j) * sh.s5[i]);
            let (c234, s234) = (x4.x * sh.c1[i] + x4.y * sh.s1[i], x4.z);
            let x = centre.0 - self.d5 * s234;
            let y = centre.1 + self.d5 * c234;
            let c3 = self.cos_q3(x, y);
            (
                reach.c234[j],
                reach.s234[j],
                reach.x[j],
                reach.y[j],
                reach.c3[j],
            ) = (c234, s234, x, y, c3);
            reach.reachable[j] = c3.abs() <= 1.0 + REACH_TOL;
            reach.moved.get_or_insert([None; 4])[j] = Some((q6, libm::atan2(s234, c234)));
        }
        reach
    }
}

/// Whether two angles in [−π, π] are within [`DUPLICATE_TOL`] modulo 2π: |wrap(a − b)| is the
/// smaller of d = |a − b| and |2π − d|.
fn same_angle(a: f64, b: f64) -> bool {
    let d = (a - b).abs();
    d < DUPLICATE_TOL || (std::f64::consts::TAU - d).abs() < DUPLICATE_TOL
}

/// [`wrap_angle`] of every lane, the lanes side by side: one subtraction or addition of 2π
/// (what the solver's sums, within a few π of zero, mostly need) taken by selects, and
/// [`wrap_angle`] lane by lane where that does not suffice.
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
        x.map(wrap_angle)
    }
}
