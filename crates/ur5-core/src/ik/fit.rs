//! Inverse kinematics of a chain that is a UR arm, exactly or nearly: a calibrated arm or a
//! URDF of one.
//!
//! The chain's joint axes at q = 0 are fitted by a [`UrGeometry`] placed in the chain's base
//! ([`UrFit`], built with the robot); the fit is then measured against the chain at
//! [`FIT_CONFIGURATIONS`]. A pose is solved by the analytic inverse of the fitted arm, and,
//! unless the fit is exact (within [`FIT_EXACT_TOL`]), each solution is refined by Newton steps
//! on the chain itself: Δq = J⁻¹ e with J the hybrid Jacobian (the tip origin's velocity and the
//! angular velocity, both in the base) and e = (p_goal − p, ω), ω = vee(R_e − R_eᵀ)/2 the axis
//! times sin θ of R_e = R_goal Rᵀ, damped where a step gets no nearer, until both pose distances
//! are at most [`REFINE_TOL`]. The seeds are the fitted arm's solutions and, for the branches
//! it lacks, its candidates a little past its reach boundaries (the chain's boundaries lie
//! elsewhere). The seeds are refined eight side by side (`ik::refine_lanes`). A refined
//! solution is labelled by where its joints are ([`UrGeometry::branch_at`]); a seed's branch
//! that no solution carries (its steps stopped short, or reached a solution already found or
//! one read as another branch), beside its other elbow's solution, is sought again from that
//! solution's mirror ([`UrGeometry::elbow_mirror`]); one still missing is reported in
//! [`IkSolutions::unconverged`], never dropped. Near singularities and reach boundaries the
//! chain may have no solution beside the fitted arm's there: in the tests
//! (`tests/calibration.rs`, 2,000 random configurations) 3 configurations of a real-sized
//! calibration and 12 of one with large cancelling offsets are not found again, each reported
//! by its branch.

use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use super::refine_lanes::{self, LANES};
use super::{Branch, DUPLICATE_TOL, IkSolution, IkSolutions, Unreachable, scalar};
use crate::chain::JointChain;
use crate::lu::Lu6;
use crate::metrics::pose_distance;
use crate::{Jacobian, Joints, Pose, Twist, UrGeometry, wrap_angle};

/// Largest deviation (d_SO3, and d_R3 in metres) of a chain from its fitted UR arm for which
/// the analytic solution alone is the answer.
pub const FIT_EXACT_TOL: f64 = 1e-9;

/// Largest deviation (d_SO3, and d_R3 in metres) of a chain from its fitted UR arm for which
/// it gets inverse kinematics: ten times the largest a factory calibration is reported to make
/// (millimetres and a few milliradians).
pub const FIT_MAX_DEVIATION: f64 = 0.05;

/// Both pose distances a refined solution reaches: 1e-12.
pub const REFINE_TOL: f64 = 1e-12;

/// How clear of its boundary (m, or the dimensionless |sin q₃| and |cos q₂₃₄|) a label read
/// off a refined solution must be to be trusted over its seed's: 0.02, ten times the largest
/// deviation of a calibrated arm from its fit seen in the tests.
pub const LABEL_CLEARANCE: f64 = 0.02;

/// The least |sin q₃| (and |cos α| between the shoulders) of a seed: at a reach boundary the
/// two elbows' (or shoulders') seeds start this far apart, off the singularity.
pub const SEED_MIN_SINE: f64 = 1e-3;

/// The smallest damping λ of a damped step (in the units of JᵀJ); below it the steps are
/// Newton's.
pub const MIN_DAMPING: f64 = 1e-9;

/// Evaluations of the chain (Newton steps and damped steps) before a solution is reported as
/// not converged (a refinement stops sooner at [`MAX_DAMPING`]).
pub const MAX_NEWTON_EVALUATIONS: usize = 100;

/// The largest damping λ of a damped step (in the units of JᵀJ): a step that gets no nearer
/// even damped this much (about Jᵀe/λ, a short step down the squared error) began where the
/// distance is (nearly) stationary, taken as no solution, and the refinement stops there. A
/// million times the largest damping that a refinement which converged took over the 2,000
/// poses of the `ik_calibrated/spread` bench (1e-3; BENCHMARKS.md).
pub const MAX_DAMPING: f64 = 1e3;

/// The configurations (rad) at which a fit is compared with its chain: q = 0 and spread
/// values of every joint.
pub const FIT_CONFIGURATIONS: [[f64; 6]; 4] = [
    [0.0; 6],
    [0.7, -1.1, 1.9, -2.3, 1.3, 2.9],
    [-2.6, 2.2, -0.6, 0.9, -2.9, -1.4],
    [1.6, -0.3, -2.8, 2.6, 0.4, -0.7],
];

/// A UR arm fitted to a chain: g(q) ≈ B · fk_G(S q) · T for the geometry G, the pose B of its
/// DH frame 0 in the chain's base, the tip T in its DH frame 6 and the signs S of the joints.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct UrFit {
    geometry: UrGeometry,
    base: Pose,
    tip: Pose,
    signs: [f64; 6],
    deviation: (f64, f64),
    chain: JointChain,
}

impl UrFit {
    /// The fit of the chain of space screws `screws` (at q = 0) with its tip at `tool_home`,
    /// or why there is none: from the axes ωᵢ through oᵢ, DH frame 0 has z₀ = ω₁ through the
    /// base's origin, y₀ = −ω₂ (made orthogonal to z₀); with p₁ the point of axis 1 nearest
    /// axis 2 and frame 1's axes (x₁, y₁, z₁) = (x₀, z₀, −y₀) at q = 0 (see [`crate::ur`]),
    /// d₁ = (p₁ − o₁)·z₀, a₂ = (o₃ − p₁)·x₁, a₃ = (o₄ − o₃)·x₁, d₄ = (o₅ − p₁)·z₁,
    /// d₅ = −(o₆ − p₁)·y₁, and d₆ the tip's distance along axis 6 from wrist 3. A joint whose
    /// axis points against the UR arm's gets the sign −1.
    pub(crate) fn of(screws: &[Twist; 6], tool_home: &Pose) -> Result<Self, String> {
        let w = screws.map(|s| s.w);
        let o = screws.map(|s| s.w.cross(&s.v));
        let z0 = w[0];
        let across = w[1] - z0 * z0.dot(&w[1]);
        if across.norm() < 0.5 {
            return Err("joint 2's axis is not across joint 1's".into());
        }
        let y0 = -across.normalize();
        let x0 = y0.cross(&z0);
        let (x1, y1, z1) = (x0, z0, -y0);
        let sign = |v: f64| if v < 0.0 { -1.0 } else { 1.0 };
        let signs = [
            1.0,
            1.0,
            sign(w[2].dot(&z1)),
            sign(w[3].dot(&z1)),
            sign(-w[4].dot(&z0)),
            sign(w[5].dot(&z1)),
        ];
        let p1 =
            nearest_point(&o[0], &z0, &o[1], &w[1]).ok_or("joints 1 and 2 have parallel axes")?;
        let o5_p1 = o[4] - p1;
        let o6_p1 = o[5] - p1;
        let d4 = o5_p1.dot(&z1);
        let p5 = p1 + x1 * o5_p1.dot(&x1) + y1 * o6_p1.dot(&y1) + z1 * d4;
        let geometry = UrGeometry {
            d1: (p1 - o[0]).dot(&z0),
            a2: (o[2] - p1).dot(&x1),
            a3: (o[3] - o[2]).dot(&x1),
            d4,
            d5: -o6_p1.dot(&y1),
            d6: (tool_home.translation.vector - p5).dot(&z1),
        };
        let base = Pose::from_parts(
            o[0].into(),
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x0, y0, z0])),
        );
        let tip = (base * geometry.fk(&Joints::zeros())).inverse() * tool_home;
        let mut fit = Self {
            geometry,
            base,
            tip,
            signs,
            deviation: (0.0, 0.0),
            chain: JointChain::from_screws(screws, tool_home),
        };
        for q in FIT_CONFIGURATIONS {
            let q = Joints::from(q);
            let (g, _) = fit.chain.fk_and_hybrid_jacobian(&q);
            let (so3, r3) = pose_distance(&g, &fit.fk(&q));
            fit.deviation = (fit.deviation.0.max(so3), fit.deviation.1.max(r3));
        }
        let (so3, r3) = fit.deviation;
        if !(so3 <= FIT_MAX_DEVIATION && r3 <= FIT_MAX_DEVIATION) {
            return Err(format!(
                "the nearest UR arm is d_SO3 = {}, d_R3 = {} m from the chain, at most {} \
                 is a UR arm",
                crate::error::short(so3),
                crate::error::short(r3),
                FIT_MAX_DEVIATION
            ));
        }
        Ok(fit)
    }

    /// The fitted UR geometry.
    pub fn geometry(&self) -> &UrGeometry {
        &self.geometry
    }

    /// The largest pose distances (d_SO3, d_R3 in metres) between the chain and the fitted arm
    /// at [`FIT_CONFIGURATIONS`].
    pub fn deviation(&self) -> (f64, f64) {
        self.deviation
    }

    /// Whether the chain is the fitted arm within [`FIT_EXACT_TOL`]: its solutions are then
    /// the analytic ones, not refined.
    pub fn is_exact(&self) -> bool {
        self.deviation.0 <= FIT_EXACT_TOL && self.deviation.1 <= FIT_EXACT_TOL
    }

    /// The fitted arm's tip at the chain's joints q: B · fk_G(S q) · T.
    fn fk(&self, q: &Joints) -> Pose {
        self.base * self.geometry.fk(&self.ur_joints(q)) * self.tip
    }

    /// The fitted arm's joints S q of the chain's joints q (S is its own inverse).
    fn ur_joints(&self, q: &Joints) -> Joints {
        Joints::from_fn(|i, _| self.signs[i] * q[i])
    }

    /// Every solution of the chain at `pose` (a rigid pose in its base): the fitted arm's
    /// analytic ones, each refined unless the fit is exact, a refinement that reaches no
    /// solution of its own reported by its branch ([`IkSolutions::unconverged`]).
    // Inlined into `Robot::ik`, so that its AVX2 build covers the lanes too.
    #[inline(always)]
    pub(crate) fn ik(&self, pose: &Pose, q6_preferred: f64) -> IkSolutions {
        let goal = self.base.inverse() * pose * self.tip.inverse();
        let q6 = self.signs[5] * q6_preferred;
        if self.is_exact() {
            let mut out = self
                .geometry
                .ik_lanes(&goal, q6)
                .expect("a rigid pose and a finite q6 are valid input");
            for s in &mut out.solutions[..out.len] {
                s.q = self.ur_joints(&s.q);
            }
            return out;
        }
        // The seeds: the fitted arm's solutions, and for the branches it lacks, its candidates
        // a little past its reach boundaries (the chain's boundaries lie elsewhere).
        let exact = self.geometry.ik_seeds(&goal, q6);
        let mut seeds = exact.solutions;
        let mut count = exact.len;
        let mut unreachable = exact.unreachable;
        if count < 8 {
            let mut reason = None;
            let near =
                scalar::candidates(&self.geometry, &goal, q6, &self.reach_slack(), &mut reason);
            for c in near.iter().flatten() {
                if count < 8 && !seeds[..count].iter().any(|s| s.branch == c.branch) {
                    seeds[count] = *c;
                    count += 1;
                }
            }
            unreachable = unreachable.or(reason);
        }
        let mut out = IkSolutions {
            solutions: [IkSolution::PLACEHOLDER; 8],
            len: 0,
            unreachable,
            radius: goal.translation.vector.xy().norm(),
            unconverged: 0,
        };
        if count == 0 {
            return out;
        }
        // Where each branch's steps stopped short of the pose (d_SO3, d_R3), the farthest.
        let mut short = [None::<(f64, f64)>; 8];
        let mut stopped = |b: Branch, d: (f64, f64)| {
            let w = short[b.index()].get_or_insert(d);
            *w = (w.0.max(d.0), w.1.max(d.1));
        };
        // Newton steps for every seed side by side (the lanes past the seeds repeat the last
        // one); a lane still short goes to the damped plain form from its seed.
        let starts: [Joints; LANES] =
            std::array::from_fn(|k| self.ur_joints(&seeds[k.min(count - 1)].q));
        let lanes = std::array::from_fn(|i| std::array::from_fn(|k| starts[k][i]));
        let (refined, done) = refine_lanes::refine(&self.chain, lanes, pose);
        let labels = (self.geometry).branches_and_clearances(&std::array::from_fn(|i| {
            refined[i].map(|x| self.signs[i] * x)
        }));
        for (k, s) in seeds[..count].iter().enumerate() {
            let result = if done[k] {
                Ok((refine_lanes::lane(&refined, k), labels[k]))
            } else {
                self.refine(starts[k], pose).map(|q| (q, self.label(&q)))
            };
            match result {
                Ok((q, label)) => self.add(&mut out, q, label, s.branch),
                Err(d) => stopped(s.branch, d),
            }
        }
        // A seed's branch that no solution carries (its steps stopped short, reached a solution
        // already found, or one read as another branch), beside its other elbow's solution:
        // start again, once, from that solution's mirror (the same wrist 1, the elbow on the
        // other side). Still missing at the end, it is reported.
        let carried = |out: &IkSolutions, b: Branch| out.iter().any(|t| t.branch == b);
        let mut retried = 0u8;
        for s in &seeds[..count] {
            let b = s.branch;
            if carried(&out, b) || retried & (1 << b.index()) != 0 {
                continue;
            }
            retried |= 1 << b.index();
            let other = Branch {
                elbow: b.elbow.other(),
                ..b
            };
            let partner = out.iter().find(|t| t.branch == other).map(|t| t.q);
            if let Some(partner) = partner {
                let mirror = self.ur_joints(&self.geometry.elbow_mirror(&self.ur_joints(&partner)));
                match self.refine(mirror, pose) {
                    Ok(q) => self.add(&mut out, q, self.label(&q), b),
                    Err(d) => stopped(b, d),
                }
            }
        }
        let mut worst = (0.0_f64, 0.0_f64);
        for s in &seeds[..count] {
            if !carried(&out, s.branch) {
                out.unconverged |= 1 << s.branch.index();
                let d = short[s.branch.index()].unwrap_or((0.0, 0.0));
                worst = (worst.0.max(d.0), worst.1.max(d.1));
            }
        }
        if out.unconverged != 0 && out.unreachable.is_none() {
            out.unreachable = Some(Unreachable::NotConverged {
                d_so3: worst.0,
                d_r3: worst.1,
            });
        }
        out
    }

    /// The branch of the chain's joints q read on the fitted arm, with each label's clearance
    /// ([`UrGeometry::branch_and_clearance`]).
    fn label(&self, q: &Joints) -> (Branch, [f64; 3]) {
        self.geometry.branch_and_clearance(&self.ur_joints(q))
    }

    /// Adds the refined solution q (wrapped) to `out` unless `out` has it already. Its branch is
    /// the one read off its joints on the fitted arm (`label`, see [`UrFit::label`]) where each
    /// label is clear of its boundary by [`LABEL_CLEARANCE`] and no solution in `out` has that
    /// branch, and is `seed` (the branch it was sought for) otherwise: near a
    /// boundary the fitted arm's reading may differ from the chain's (a tool pointing straight
    /// down is level only to the calibration). Where even the analytic solver gives two
    /// solutions one label (a level wrist, wrist 1 near the base axis), both are kept.
    fn add(&self, out: &mut IkSolutions, q: Joints, label: (Branch, [f64; 3]), seed: Branch) {
        let q = q.map(wrap_angle);
        let same = |t: &IkSolution| {
            (t.q - q)
                .iter()
                .all(|d| wrap_angle(*d).abs() < DUPLICATE_TOL)
        };
        if out.len == out.solutions.len() || out.iter().any(same) {
            return;
        }
        let (read, clearance) = label;
        let clear = clearance.map(|c| c >= LABEL_CLEARANCE);
        let read = Branch {
            shoulder: if clear[0] {
                read.shoulder
            } else {
                seed.shoulder
            },
            elbow: if clear[1] { read.elbow } else { seed.elbow },
            wrist: if clear[2] { read.wrist } else { seed.wrist },
        };
        let branch = if out.iter().any(|t| t.branch == read) {
            seed
        } else {
            read
        };
        out.solutions[out.len] = IkSolution { q, branch };
        out.len += 1;
    }

    /// How far past the fitted arm's reach boundaries seeds are still taken: ten times the
    /// fit's deviation (in metres for ρ, and as cos q₃ through the arm's lengths), with seeds
    /// kept [`SEED_MIN_SINE`] inside the boundary.
    fn reach_slack(&self) -> scalar::Reach {
        let slack = 10.0
            * self
                .deviation
                .1
                .max(self.deviation.0 * self.geometry.reach());
        let g = &self.geometry;
        scalar::Reach {
            rho: slack,
            cos3: slack * g.reach() / (g.a2 * g.a3).abs(),
            min_sine: SEED_MIN_SINE,
        }
    }

    /// Newton steps from `q` towards `goal` on the chain: the joints once both pose distances
    /// are within [`REFINE_TOL`], or the distances where it stopped. Where a step leaves the
    /// pose no nearer (d_SO3 + d_R3), as near a singularity, it is taken again from where it
    /// began damped (Levenberg–Marquardt: Δq = (JᵀJ + λI)⁻¹ Jᵀ e, λ ten times larger each
    /// time, a tenth after a step that gets nearer, back to Newton's below [`MIN_DAMPING`]),
    /// up to [`MAX_DAMPING`].
    fn refine(&self, mut q: Joints, goal: &Pose) -> Result<Joints, (f64, f64)> {
        let mut from: Option<StepStart> = None;
        let mut damping = 0.0;
        for _ in 0..MAX_NEWTON_EVALUATIONS {
            let (g, j) = self.chain.fk_and_hybrid_jacobian(&q);
            let distance = pose_distance(&g, goal);
            if distance.0 <= REFINE_TOL && distance.1 <= REFINE_TOL {
                return Ok(q);
            }
            let total = distance.0 + distance.1;
            if let Some(start) = &from {
                let before = start.distance;
                if total.partial_cmp(&(before.0 + before.1)) != Some(std::cmp::Ordering::Less) {
                    damping = f64::max(damping * 10.0, MIN_DAMPING * 10.0);
                    if damping > MAX_DAMPING {
                        return Err(before);
                    }
                    q = start.q + damped_step(&start.j, &start.e, damping).ok_or(before)?;
                    continue;
                }
                damping = if damping < MIN_DAMPING * 10.0 {
                    0.0
                } else {
                    damping / 10.0
                };
            }
            let e = pose_error(&g, goal);
            let step = if damping == 0.0 {
                Lu6::new(&j)
                    .solve(&e)
                    .filter(|s| s.iter().all(|x| x.is_finite()))
            } else {
                damped_step(&j, &e, damping)
            };
            from = Some(StepStart { q, distance, j, e });
            q += step.ok_or(distance)?;
        }
        let (g, _) = self.chain.fk_and_hybrid_jacobian(&q);
        Err(pose_distance(&g, goal))
    }
}

/// Where a step of [`UrFit::refine`] began: the joints, their pose distances (d_SO3, d_R3),
/// the Jacobian and the error there.
struct StepStart {
    q: Joints,
    distance: (f64, f64),
    j: Jacobian,
    e: Vector6<f64>,
}

/// The error e = (p_goal − p, ω) of the pose `g` from `goal`, ω = vee(R_e − R_eᵀ)/2 for
/// R_e = R_goal Rᵀ (the axis of R_e times the sine of its angle), both in base axes.
fn pose_error(g: &Pose, goal: &Pose) -> Vector6<f64> {
    let re = goal.rotation.matrix() * g.rotation.matrix().transpose();
    let w = Vector3::new(re.m32 - re.m23, re.m13 - re.m31, re.m21 - re.m12) * 0.5;
    let p = goal.translation.vector - g.translation.vector;
    Vector6::new(p.x, p.y, p.z, w.x, w.y, w.z)
}

/// The damped step (JᵀJ + λI)⁻¹ Jᵀ e, `None` where it is not finite.
fn damped_step(j: &Jacobian, e: &Vector6<f64>, damping: f64) -> Option<Joints> {
    let normal = j.transpose() * j + Jacobian::identity() * damping;
    Lu6::new(&normal)
        .solve(&(j.transpose() * e))
        .filter(|s| s.iter().all(|x| x.is_finite()))
}

/// The point of the line through `a` along unit `u` nearest the line through `b` along unit
/// `v`; `None` when the lines are parallel.
fn nearest_point(
    a: &Vector3<f64>,
    u: &Vector3<f64>,
    b: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    // a + s u − (b + t v) ⟂ u and v: s − t (u·v) = −(a − b)·u, s (u·v) − t = −(a − b)·v.
    let (uv, r) = (u.dot(v), a - b);
    let det = uv * uv - 1.0;
    if det.abs() < 1e-9 {
        return None;
    }
    let s = (r.dot(u) - uv * r.dot(v)) / det;
    Some(a + u * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane-by-lane Newton steps reach what the plain ones do, from the same seeds.
    #[test]
    fn lanes_and_plain_steps_agree() {
        let file = include_str!("../../tests/data/ur5e_calibration.yaml");
        let calibration = crate::calibration::Calibration::from_yaml_str(file).expect("parses");
        let robot = crate::Robot::ur_calibrated(crate::UrModel::Ur5e, &calibration).expect("UR");
        let fit = robot.ur_fit().expect("a fit");
        let mut agreed = 0;
        for n in 0..200 {
            let q = Joints::from_fn(|i, _| ((n * 6 + i) as f64 * 0.618_033_988_7).sin() * 3.0);
            let pose = robot.fk(&q);
            let goal = fit.base.inverse() * pose * fit.tip.inverse();
            let seeds = fit.geometry.ik_lanes(&goal, q[5]).expect("valid input");
            if seeds.len() < LANES {
                continue;
            }
            let starts: [Joints; LANES] =
                std::array::from_fn(|k| fit.ur_joints(&seeds.solutions[k].q));
            let lanes = std::array::from_fn(|i| std::array::from_fn(|k| starts[k][i]));
            let (refined, done) = refine_lanes::refine(&fit.chain, lanes, &pose);
            for k in 0..LANES {
                if let (true, Ok(plain)) = (done[k], fit.refine(starts[k], &pose)) {
                    let lane = refine_lanes::lane(&refined, k);
                    assert!((lane - plain).amax() < 1e-9, "{q:?} lane {k}");
                    agreed += 1;
                }
            }
        }
        assert!(agreed > 800, "{agreed}");
    }
}
