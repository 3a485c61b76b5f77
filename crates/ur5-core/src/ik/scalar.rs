//! The plain inverse-kinematics solver: the steps of the [module docs](super) one at a time,
//! one shoulder, wrist branch and elbow after another.
//!
//! It gives the answers of [`Robot::ik`] (the lane-by-lane form of the same steps; the tests
//! hold the two together to 1e-12), more slowly: read it to follow the algorithm, or use it to
//! check another solver.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::{
    Branch, Elbow, IK_VERIFY_TOL, IkSolution, IkSolutions, LABEL_TOL, REACH_MARGIN, REACH_TOL,
    Shoulder, Unreachable, WRIST_NEAR_SINGULAR_TOL, WRIST_SINGULAR_TOL, Wrist,
};
use crate::metrics::pose_distance;
use crate::{Error, Joints, Pose, Result, Robot, UrGeometry, wrap_angle};

/// [`Robot::ik`] by the plain solver: every solution of q with fk(q) = `pose`, at most 8,
/// verified, distinct and labelled, in the same order and with the same reason for what is
/// missing. Errors for the same invalid input.
pub fn solve(robot: &Robot, pose: &Pose, q6_preferred: f64) -> Result<IkSolutions> {
    let rigid = robot.ik_input(pose, q6_preferred)?;
    let ur = robot.ur_geometry().ok_or_else(|| Error::IkUnavailable {
        model: robot.name().to_owned(),
        reason: "the plain solver takes a UR geometry of its own".into(),
    })?;
    let pose = &rigid;
    let mut unreachable = None;
    let candidates = candidates(ur, pose, q6_preferred, &Reach::EXACT, &mut unreachable);
    // Keep each candidate whose forward kinematics reproduces the pose, unless it is one kept
    // already.
    let mut solutions = [IkSolution::PLACEHOLDER; 8];
    let mut len = 0;
    for candidate in candidates.into_iter().flatten() {
        let (d_so3, d_r3) = pose_distance(&ur.fk(&candidate.q), pose);
        if d_so3 > IK_VERIFY_TOL || d_r3 > IK_VERIFY_TOL {
            unreachable.get_or_insert(Unreachable::Inaccurate { d_so3, d_r3 });
        } else if !solutions[..len].iter().any(|s| same(&s.q, &candidate.q)) {
            solutions[len] = candidate;
            len += 1;
        }
    }
    Ok(IkSolutions {
        solutions,
        len,
        unreachable,
        radius: pose.translation.vector.xy().norm(),
        unconverged: 0,
    })
}

/// How far past a reach boundary a pose may lie and still get candidates, and how near to it
/// they are placed.
pub(super) struct Reach {
    /// Slack of ρ ≥ |d₄| (m).
    pub(super) rho: f64,
    /// Slack of |cos q₃| ≤ 1.
    pub(super) cos3: f64,
    /// The least |sin q₃| and |cos α| (α = asin(d₄/ρ), between the shoulders) of a candidate,
    /// so that the two elbows and the two shoulders stay apart at a boundary.
    pub(super) min_sine: f64,
}

impl Reach {
    /// The exact solver's: [`REACH_TOL`], candidates on the boundary where it is met.
    pub(super) const EXACT: Self = Self {
        rho: REACH_TOL,
        cos3: REACH_TOL,
        min_sine: 0.0,
    };
}

/// The eight unverified candidates, slot 4i + 2w + e for shoulder i, wrist branch w (as solved,
/// then flipped) and elbow e (+q₃ first); `None` where wrist 1 is out of reach by more than
/// `reach` allows. The first obstacle met goes to `unreachable`.
pub(super) fn candidates(
    ur: &UrGeometry,
    pose: &Pose,
    q6_preferred: f64,
    reach: &Reach,
    unreachable: &mut Option<Unreachable>,
) -> [Option<IkSolution>; 8] {
    let r = pose.rotation.matrix();
    let tool = Tool {
        x6: r.column(0).into(),
        y6: r.column(1).into(),
        z6: r.column(2).into(),
    };
    let p5 = pose.translation.vector - tool.z6 * ur.d6;
    let Some(shoulders) = shoulders(ur, &p5, reach) else {
        unreachable.get_or_insert(Unreachable::WristNearBaseAxis {
            distance: (p5.x * p5.x + p5.y * p5.y).sqrt(),
            min: ur.d4.abs(),
        });
        return [None; 8];
    };
    let mut arms = Vec::with_capacity(4);
    for frame in shoulders {
        let solved = wrist(&frame, &tool, q6_preferred);
        for wrist in [solved, solved.flipped()] {
            let mut arm = planar_arm(ur, &frame, &p5, &wrist, reach);
            if !arm.reachable
                && let Some(moved) = reach_near_singularity(ur, &frame, &tool, &p5, &wrist)
            {
                arm = planar_arm(ur, &frame, &p5, &moved, reach);
            }
            arms.push(arm);
        }
    }
    if let Some(arm) = arms.iter().find(|arm| !arm.reachable) {
        unreachable.get_or_insert(Unreachable::elbow_out_of_reach(ur, arm.x, arm.y));
    }
    std::array::from_fn(|k| {
        let arm = &arms[k / 2];
        let elbow = if k % 2 == 0 { 1.0 } else { -1.0 };
        arm.reachable.then(|| arm.solution(ur, elbow))
    })
}

/// The goal's axes x₆, y₆, z₆ in `base`.
struct Tool {
    x6: Vector3<f64>,
    y6: Vector3<f64>,
    z6: Vector3<f64>,
}

/// Joint 1 and frame 1's axes x₁ = (c₁, s₁, 0) and z₁ = (s₁, −c₁, 0) in `base` (y₁ is base z).
struct FrameOne {
    q1: f64,
    x1: Vector3<f64>,
    z1: Vector3<f64>,
}

impl FrameOne {
    /// Frame 1 of q₁ = atan2(s₁, c₁), wrapped.
    fn new(c1: f64, s1: f64) -> Self {
        Self {
            q1: wrap_angle(s1.atan2(c1)),
            x1: Vector3::new(c1, s1, 0.0),
            z1: Vector3::new(s1, -c1, 0.0),
        }
    }
}

/// Step 1: q₁ = ψ + α and ψ + π − α, α = asin(d₄/ρ), ψ = atan2(p₅y, p₅x), ρ = ‖(p₅x, p₅y)‖,
/// as frame 1 of each: cos q₁ and sin q₁ by the angle sums (cos(ψ + α) = cos ψ cos α −
/// sin ψ sin α, sin(ψ + α) = sin ψ cos α + cos ψ sin α; cos(ψ + π − α) = −cos(ψ − α), …), so
/// that frame 1's axes carry no more rounding than p₅ (q₅ and q₆ near the wrist singularity
/// depend on them to about 1e-16/|sin q₅|). `None` when ρ < |d₄| (beyond `reach`'s slack: for
/// the exact solver [`REACH_TOL`], which rounding on the shoulder singularity ρ = |d₄| can
/// take) or ρ = 0.
fn shoulders(ur: &UrGeometry, p5: &Vector3<f64>, reach: &Reach) -> Option<[FrameOne; 2]> {
    let rho = (p5.x * p5.x + p5.y * p5.y).sqrt();
    if rho < ur.d4.abs() - reach.rho || rho == 0.0 {
        return None;
    }
    let inv_rho = 1.0 / rho;
    let (c_psi, s_psi) = (p5.x * inv_rho, p5.y * inv_rho);
    let mut s_alpha = (ur.d4 * inv_rho).clamp(-1.0, 1.0);
    let mut c_alpha = (1.0 - s_alpha * s_alpha).sqrt();
    if c_alpha < reach.min_sine {
        c_alpha = reach.min_sine;
        s_alpha = s_alpha.signum() * (1.0 - c_alpha * c_alpha).sqrt();
    }
    Some([
        FrameOne::new(
            c_psi * c_alpha - s_psi * s_alpha,
            s_psi * c_alpha + c_psi * s_alpha,
        ),
        FrameOne::new(
            -(c_psi * c_alpha + s_psi * s_alpha),
            -(s_psi * c_alpha - c_psi * s_alpha),
        ),
    ])
}

/// Steps 2 to 4 for one shoulder: the wrist as solved, and what it fixes.
#[derive(Clone, Copy)]
struct WristAngles {
    /// cos q₅ and sin q₅ (sin q₅ ≥ 0 as solved).
    c5: f64,
    s5: f64,
    q5: f64,
    q6: f64,
    /// q₂₃₄ and the components (x₄·x₁, x₄·y₁) it is the angle of.
    q234: f64,
    c234: f64,
    s234: f64,
}

/// Steps 2 to 4: cos q₅ = z₆·z₁ and sin q₅ = ‖z₆ × z₁‖ = √((z₆·x₁)² + (z₆·y₁)²) (as solved;
/// the flipped branch negates it); (cos q₆, sin q₆) = (z₁·x₆, −z₁·y₆)/h, h the norm of that
/// pair, or those of the preferred value when |sin q₅| < [`WRIST_SINGULAR_TOL`]; x₄ from them
/// ([`wrist_one_axis`]); each angle as the `atan2` of its sine and cosine.
fn wrist(frame: &FrameOne, tool: &Tool, q6_preferred: f64) -> WristAngles {
    let c5 = tool.z6.dot(&frame.z1);
    let (along_x1, along_y1) = (tool.z6.dot(&frame.x1), tool.z6.z);
    let s5 = (along_x1 * along_x1 + along_y1 * along_y1).sqrt();
    let (s, c) = (-frame.z1.dot(&tool.y6), frame.z1.dot(&tool.x6));
    let h = (s * s + c * c).sqrt();
    let (q6, c6, s6) = if s5 < WRIST_SINGULAR_TOL {
        let (s6, c6) = libm::sincos(q6_preferred);
        (q6_preferred, c6, s6)
    } else {
        (s.atan2(c), c / h, s / h)
    };
    let (c234, s234) = wrist_one_axis(frame, tool, c5, s5, c6, s6);
    WristAngles {
        c5,
        s5,
        q5: s5.atan2(c5),
        q6,
        q234: s234.atan2(c234),
        c234,
        s234,
    }
}

/// Step 4: (x₄·x₁, x₄·y₁) for x₄ = cos q₅ x₅ − sin q₅ z₅, x₅ = cos q₆ x₆ − sin q₆ y₆, z₅ = z₆.
fn wrist_one_axis(frame: &FrameOne, tool: &Tool, c5: f64, s5: f64, c6: f64, s6: f64) -> (f64, f64) {
    let x4 = (tool.x6 * c6 - tool.y6 * s6) * c5 - tool.z6 * s5;
    (x4.dot(&frame.x1), x4.z)
}

impl WristAngles {
    /// The other wrist branch: (−q₅, q₆ + π, q₂₃₄ + π), which turns x₄ about.
    fn flipped(&self) -> Self {
        Self {
            c5: self.c5,
            s5: -self.s5,
            q5: -self.q5,
            q6: self.q6 + PI,
            q234: self.q234 + PI,
            c234: -self.c234,
            s234: -self.s234,
        }
    }
}

/// Step 5 for one wrist branch: wrist 1 at (x, y) in the arm plane and the law of cosines.
struct PlanarArm {
    q1: f64,
    /// p₅·x₁, whose sign decides the shoulder label.
    along_x1: f64,
    wrist: WristAngles,
    x: f64,
    y: f64,
    c3: f64,
    s3: f64,
    reachable: bool,
}

/// Step 5: wrist 1 at p₄ = p₅ − d₅z₄ with z₄ = (s₂₃₄, −c₂₃₄, 0) in frame 1, that is at
/// (x, y) = (p₅·x₁ − d₅s₂₃₄, p₅·y₁ − d₁ + d₅c₂₃₄) from the shoulder in the arm plane;
/// cos q₃ = (x² + y² − a₂² − a₃²)/(2a₂a₃) (law of cosines), in reach when |cos q₃| ≤ 1 (beyond
/// `reach`'s slack, [`REACH_TOL`] for the exact solver).
fn planar_arm(
    ur: &UrGeometry,
    frame: &FrameOne,
    p5: &Vector3<f64>,
    wrist: &WristAngles,
    reach: &Reach,
) -> PlanarArm {
    let along_x1 = p5.x * frame.x1.x + p5.y * frame.x1.y;
    let x = along_x1 - ur.d5 * wrist.s234;
    let y = p5.z - ur.d1 + ur.d5 * wrist.c234;
    let c3 = (x * x + y * y - ur.a2 * ur.a2 - ur.a3 * ur.a3) / (2.0 * ur.a2 * ur.a3);
    let reachable = c3.abs() <= 1.0 + reach.cos3;
    let largest = (1.0 - reach.min_sine * reach.min_sine).sqrt();
    let c3 = c3.clamp(-largest, largest);
    PlanarArm {
        q1: frame.q1,
        along_x1,
        wrist: *wrist,
        x,
        y,
        c3,
        s3: (1.0 - c3 * c3).sqrt(),
        reachable,
    }
}

impl PlanarArm {
    /// Step 5 for one elbow (`elbow` = +1 or −1): q₃ = ±atan2(√(1 − c₃²), c₃),
    /// q₂ = atan2(y, x) ∓ atan2(a₃ sin|q₃|, a₂ + a₃c₃), q₄ = q₂₃₄ − q₂ − q₃; wrapped and labelled.
    fn solution(&self, ur: &UrGeometry, elbow: f64) -> IkSolution {
        let w = &self.wrist;
        let q3 = elbow * self.s3.atan2(self.c3);
        let q2 = self.y.atan2(self.x) - elbow * (ur.a3 * self.s3).atan2(ur.a2 + ur.a3 * self.c3);
        let q4 = w.q234 - q2 - q3;
        let q = Joints::new(
            self.q1,
            wrap_angle(q2),
            q3,
            wrap_angle(q4),
            w.q5,
            wrap_angle(w.q6),
        );
        IkSolution {
            q,
            branch: self.branch(ur, elbow),
        }
    }

    /// The labels, from where the joints are (see [`Shoulder`], [`Elbow`], [`Wrist`]):
    /// - shoulder: the offset d₄ along z₁ points left of the reach when d₄·(p₅·x₁) < 0;
    /// - elbow: up when the elbow lies above the shoulder–wrist line, measured outwards
    ///   (towards the side of wrist 1, sign of x): −sign(x)·a₂a₃ sin q₃ > 0;
    /// - wrist: wrist 3 = wrist 2 + d₅z₄ lies −d₅c₂₃₄ above wrist 2 and d₅s₂₃₄ along x₁, so up
    ///   when −c₂₃₄ > [`LABEL_TOL`] or, level, when sign(x)·s₂₃₄ > 0 (wrist 3 outwards).
    fn branch(&self, ur: &UrGeometry, elbow: f64) -> Branch {
        let w = &self.wrist;
        let outward = if self.x >= 0.0 { 1.0 } else { -1.0 };
        let level = w.c234.abs() <= LABEL_TOL;
        Branch {
            shoulder: if ur.d4 * self.along_x1 < 0.0 {
                Shoulder::Left
            } else {
                Shoulder::Right
            },
            elbow: if -outward * ur.a2 * ur.a3 * elbow * self.s3 > 0.0 {
                Elbow::Up
            } else {
                Elbow::Down
            },
            wrist: if -w.c234 > LABEL_TOL || (level && outward * w.s234 > 0.0) {
                Wrist::Up
            } else {
                Wrist::Down
            },
        }
    }
}

/// Step 6 for one wrist branch whose wrist 1 is out of reach: the wrist with q₂₃₄ moved by the
/// least Δ that brings wrist 1 [`REACH_MARGIN`] inside the reach ([`reach_correction`]) and q₆
/// by −Δ·sign(cos q₅), x₄ recomputed from them (step 4); `None` unless
/// |sin q₅| < [`WRIST_NEAR_SINGULAR_TOL`] and |sin q₅|·|Δ| ≤ [`IK_VERIFY_TOL`]/2.
fn reach_near_singularity(
    ur: &UrGeometry,
    frame: &FrameOne,
    tool: &Tool,
    p5: &Vector3<f64>,
    wrist: &WristAngles,
) -> Option<WristAngles> {
    if wrist.s5.abs() >= WRIST_NEAR_SINGULAR_TOL {
        return None;
    }
    let centre = (p5.x * frame.x1.x + p5.y * frame.x1.y, p5.z - ur.d1);
    let delta = reach_correction(ur, centre, wrist.q234)?;
    if wrist.s5.abs() * delta.abs() > IK_VERIFY_TOL / 2.0 {
        return None;
    }
    let q6 = wrist.q6 - delta * wrist.c5.signum();
    let (s6, c6) = q6.sin_cos();
    let (c234, s234) = wrist_one_axis(frame, tool, wrist.c5, wrist.s5, c6, s6);
    Some(WristAngles {
        q6,
        q234: s234.atan2(c234),
        c234,
        s234,
        ..*wrist
    })
}

/// Step 6's Δ: the least change of q₂₃₄ that puts wrist 1 within the reach with
/// |cos q₃| ≤ 1 − [`REACH_MARGIN`] (or, where the reach is too narrow for that margin, in the
/// middle of the reach); `None` when no q₂₃₄ puts it within the reach.
///
/// Wrist 1 lies at W = C + d₅(−sin q₂₃₄, cos q₂₃₄) in the arm plane, C = `centre` the wrist
/// centre's place there (x, y of [`planar_arm`] without the d₅ terms), so on a circle about C:
/// |W|² = |C|² + d₅² + 2d₅|C| cos(q₂₃₄ − γ), γ = atan2(−C_x, C_y). The reach with margin m,
/// a₂² + a₃² − 2|a₂a₃|(1 − m) ≤ |W|² ≤ a₂² + a₃² + 2|a₂a₃|(1 − m) (law of cosines), bounds
/// cos(q₂₃₄ − γ) to an interval, so |q₂₃₄ − γ| to [θ_a, θ_b]; Δ moves q₂₃₄ − γ to the nearer
/// end of that.
pub(super) fn reach_correction(ur: &UrGeometry, centre: (f64, f64), q234: f64) -> Option<f64> {
    let (cx, cy) = centre;
    let c = (cx * cx + cy * cy).sqrt();
    let scale = 2.0 * ur.d5 * c;
    if scale == 0.0 {
        return None;
    }
    // [θ_a, θ_b] for margin m, if not empty.
    let arc = |m: f64| {
        let (arms, span) = (
            ur.a2 * ur.a2 + ur.a3 * ur.a3,
            2.0 * (ur.a2 * ur.a3).abs() * (1.0 - m),
        );
        let cos_at = |w2: f64| (w2 - c * c - ur.d5 * ur.d5) / scale;
        let (k1, k2) = (cos_at(arms - span), cos_at(arms + span));
        let (lo, hi) = (k1.min(k2).max(-1.0), k1.max(k2).min(1.0));
        (lo <= hi).then(|| (hi.acos(), lo.acos()))
    };
    let (theta_a, theta_b) = arc(REACH_MARGIN).or_else(|| {
        let (a, b) = arc(0.0)?;
        Some((0.5 * (a + b), 0.5 * (a + b)))
    })?;
    let theta = wrap_angle(q234 - (-cx).atan2(cy));
    let side = if theta < 0.0 { -1.0 } else { 1.0 };
    let target = theta.abs().clamp(theta_a, theta_b);
    Some(side * (target - theta.abs()))
}

/// Whether two solutions are one: within [`DUPLICATE_TOL`](super::DUPLICATE_TOL) in every
/// joint, modulo 2π.
fn same(a: &Joints, b: &Joints) -> bool {
    (0..6).all(|i| wrap_angle(a[i] - b[i]).abs() < super::DUPLICATE_TOL)
}
