//! The Newton steps of [`super::fit`] for eight seeds side by side, lane by lane so that they
//! vectorise (see BENCHMARKS.md `ik_calibrated`). The plain form, one seed at a time and damped
//! where a step gets no nearer, is `UrFit::refine`; a lane that has not converged here goes to
//! it from its seed.
//!
//! Each step is the plain one solved by the normal equations: Δq = (JᵀJ)⁻¹ Jᵀ e by the
//! factorisation JᵀJ = L D Lᵀ, which needs no pivoting and so runs the same in every lane. Once
//! every lane is within [`CHORD_BELOW`], and was within [`CHORD_FACTORED_BELOW`] where the last
//! factorisation was made, that factorisation is used again (the chord method): a step then
//! misses Newton's by about ‖ΔJ‖·‖Δq‖, the change of J since it was factored (of the order of
//! the error there) times the step, 1e-4 · 1e-6 at most.
//!
//! The workspaces are filled in place, not returned, so that no step copies them (see
//! BENCHMARKS.md).

use super::fit::REFINE_TOL;
use crate::chain::JointChain;
use crate::{Joints, Pose};

/// The lanes: as many as a pose has seeds at most (the lanes past a pose's seeds repeat its last
/// one).
pub(crate) const LANES: usize = 8;

/// Newton steps taken side by side before the lanes still short go to the damped plain form.
pub(crate) const LANE_STEPS: usize = 5;

/// The pose distance (d_SO3, and d_R3 in metres) within which, in every lane, a step reuses the
/// last factorisation instead of a fresh Jacobian's: 1e-6 (if that factorisation was made
/// within [`CHORD_FACTORED_BELOW`]).
pub(crate) const CHORD_BELOW: f64 = 1e-6;

/// The pose distance within which, in every lane, a factorisation must have been made to be
/// used again: 1e-4.
pub(crate) const CHORD_FACTORED_BELOW: f64 = 1e-4;

/// One value per lane.
type L = [f64; LANES];
/// `[component][lane]`.
type V3 = [L; 3];
/// `[row][column][lane]`.
type M3 = [[L; 3]; 3];
/// `[row][column][lane]`.
type M6 = [[L; 6]; 6];

/// The chain at the lanes' joints, in base axes: the tip's rotation `r` and position `p`, each
/// joint's axis ωᵢ (`w[i]`) and origin oᵢ (`o[i]`).
struct Frames {
    r: M3,
    p: V3,
    w: [V3; 6],
    o: [V3; 6],
}

/// The normal equations' factorisation JᵀJ = L D Lᵀ of every lane and the Jacobian J it is
/// of: `l` holds L below its unit diagonal, `inv_d` the inverse of D's diagonal (NaN where
/// JᵀJ is not positive definite, so that the lane gets no finite step).
struct Normal {
    j: M6,
    l: M6,
    inv_d: [L; 6],
}

/// The seeds' joints after at most [`LANE_STEPS`] Newton steps towards `goal`, and which lanes
/// reached both pose distances within [`REFINE_TOL`]. `q[i][k]` is joint i of seed k; lanes
/// past the seeds' count may hold anything finite.
#[inline(always)]
pub(crate) fn refine(chain: &JointChain, mut q: [L; 6], goal: &Pose) -> ([L; 6], [bool; LANES]) {
    let mut frames = Frames {
        r: [[[0.0; LANES]; 3]; 3],
        p: [[0.0; LANES]; 3],
        w: [[[0.0; LANES]; 3]; 6],
        o: [[[0.0; LANES]; 3]; 6],
    };
    let mut normal = Normal {
        j: [[[0.0; LANES]; 6]; 6],
        l: [[[0.0; LANES]; 6]; 6],
        inv_d: [[0.0; LANES]; 6],
    };
    let mut e = [[0.0; LANES]; 6];
    let mut done = [false; LANES];
    // Whether the last factorisation was made within CHORD_FACTORED_BELOW.
    let mut factored_near = false;
    for step in 0..=LANE_STEPS {
        chain_lanes(chain, &q, &mut frames);
        let farthest = error(&frames, goal, &mut e, &mut done);
        let within = |d: f64| farthest <= d * d;
        let (near, factorable) = (within(CHORD_BELOW), within(CHORD_FACTORED_BELOW));
        if step == LANE_STEPS || done.iter().all(|&d| d) {
            break;
        }
        if !(near && factored_near) {
            hybrid_jacobian(&frames, &mut normal.j);
            normal.factor();
            factored_near = factorable;
        }
        let dq = normal.solve(&e);
        // A lane moves only with a finite step in every joint (else it stops short and goes to
        // the plain form).
        let finite: [bool; LANES] = std::array::from_fn(|k| (0..6).all(|i| dq[i][k].is_finite()));
        for i in 0..6 {
            for k in 0..LANES {
                if !done[k] && finite[k] {
                    q[i][k] += dq[i][k];
                }
            }
        }
    }
    (q, done)
}

/// The error e = (p_goal − p, ω) of every lane, ω = vee(R_e − R_eᵀ)/2 for R_e = R_goal Rᵀ,
/// into `e`; which lanes have both pose distances within [`REFINE_TOL`] into `done`; the
/// largest squared pose distance of a lane not done (0 if every lane is, infinite for a NaN).
#[inline(always)]
fn error(frames: &Frames, goal: &Pose, e: &mut [L; 6], done: &mut [bool; LANES]) -> f64 {
    let (r, p) = (&frames.r, &frames.p);
    let g = goal.rotation.matrix();
    let pg = goal.translation.vector;
    // Squared distances.
    let (mut so3, mut r3) = ([0.0; LANES], [0.0; LANES]);
    for a in 0..3 {
        for b in 0..3 {
            let gab = g[(a, b)];
            for k in 0..LANES {
                let d = r[a][b][k] - gab;
                so3[k] += d * d;
            }
        }
        let pa = pg[a];
        for k in 0..LANES {
            let d = pa - p[a][k];
            r3[k] += d * d;
            e[a][k] = d;
        }
    }
    // R_e = R_goal Rᵀ: entry (a, b) = Σ_c G[a][c] R[b][c].
    let re = |a: usize, b: usize| {
        let mut out = [0.0; LANES];
        for c in 0..3 {
            let gac = g[(a, c)];
            for k in 0..LANES {
                out[k] += gac * r[b][c][k];
            }
        }
        out
    };
    let pairs = [((2, 1), (1, 2)), ((0, 2), (2, 0)), ((1, 0), (0, 1))];
    for (n, ((a, b), (c, d))) in pairs.into_iter().enumerate() {
        let (x, y) = (re(a, b), re(c, d));
        for k in 0..LANES {
            e[3 + n][k] = 0.5 * (x[k] - y[k]);
        }
    }
    let tol = REFINE_TOL * REFINE_TOL;
    let mut farthest = 0.0_f64;
    for k in 0..LANES {
        done[k] = so3[k] <= tol && r3[k] <= tol;
        if !done[k] {
            let d = if so3[k].is_nan() || r3[k].is_nan() {
                f64::INFINITY
            } else {
                so3[k].max(r3[k])
            };
            farthest = farthest.max(d);
        }
    }
    farthest
}

/// The tip's rotation and position, and each joint's axis ωᵢ and origin oᵢ, of every lane: the
/// product O₁ Rz(q₁) ··· O₆ Rz(q₆) T of [`JointChain`], lane by lane, into `frames`.
#[inline(always)]
fn chain_lanes(chain: &JointChain, q: &[L; 6], frames: &mut Frames) {
    let (origins, tip) = chain.parts();
    let (r, p) = (&mut frames.r, &mut frames.p);
    // (R, p) = O₁, then every joint and origin in turn.
    let (r1, t1) = (origins[0].rotation.matrix(), origins[0].translation.vector);
    for a in 0..3 {
        for b in 0..3 {
            r[a][b] = [r1[(a, b)]; LANES];
        }
        p[a] = [t1[a]; LANES];
    }
    for i in 0..6 {
        if i > 0 {
            times(r, p, &origins[i]);
        }
        frames.w[i] = [r[0][2], r[1][2], r[2][2]];
        frames.o[i] = *p;
        let (s, c) = crate::trig::sin_cos_any(&q[i]);
        // R ← R · Rz(qᵢ): x' = c x + s y, y' = −s x + c y (columns).
        for row in r.iter_mut() {
            for k in 0..LANES {
                let (x, y) = (row[0][k], row[1][k]);
                row[0][k] = c[k] * x + s[k] * y;
                row[1][k] = c[k] * y - s[k] * x;
            }
        }
    }
    times(r, p, tip);
}

/// (R, p) ← (R, p) · o in every lane: p ← p + R t, R ← R R_o.
#[inline(always)]
fn times(r: &mut M3, p: &mut V3, o: &Pose) {
    let (ro, t) = (o.rotation.matrix(), o.translation.vector);
    for a in 0..3 {
        let (t0, t1, t2) = (t[0], t[1], t[2]);
        for k in 0..LANES {
            p[a][k] += r[a][0][k] * t0 + r[a][1][k] * t1 + r[a][2][k] * t2;
        }
        let row = r[a];
        for b in 0..3 {
            for k in 0..LANES {
                r[a][b][k] =
                    row[0][k] * ro[(0, b)] + row[1][k] * ro[(1, b)] + row[2][k] * ro[(2, b)];
            }
        }
    }
}

/// The hybrid Jacobian of every lane into `j`: column i = (ωᵢ × (p − oᵢ), ωᵢ).
// Indices as in the formula: column i of row r.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn hybrid_jacobian(frames: &Frames, j: &mut M6) {
    let p = &frames.p;
    for i in 0..6 {
        let (w, o) = (&frames.w[i], &frames.o[i]);
        for k in 0..LANES {
            let d = [p[0][k] - o[0][k], p[1][k] - o[1][k], p[2][k] - o[2][k]];
            j[0][i][k] = w[1][k] * d[2] - w[2][k] * d[1];
            j[1][i][k] = w[2][k] * d[0] - w[0][k] * d[2];
            j[2][i][k] = w[0][k] * d[1] - w[1][k] * d[0];
            j[3][i][k] = w[0][k];
            j[4][i][k] = w[1][k];
            j[5][i][k] = w[2][k];
        }
    }
}

// Indices as in the formulas: entry (r, c) of a matrix, m summed over; the lane index k
// innermost throughout, so that every loop runs over the lanes at once.
#[allow(clippy::needless_range_loop)]
impl Normal {
    /// JᵀJ = L D Lᵀ of `self.j` in every lane: dᵢ = aᵢᵢ − Σₘ lᵢₘ² dₘ and
    /// lᵣᵢ = (aᵣᵢ − Σₘ lᵣₘ lᵢₘ dₘ) / dᵢ for r > i, m < i, with A = JᵀJ.
    #[inline(always)]
    fn factor(&mut self) {
        let j = &self.j;
        // A = JᵀJ, its lower triangle into l.
        for r in 0..6 {
            for c in 0..=r {
                let mut s = [0.0; LANES];
                for m in 0..6 {
                    for k in 0..LANES {
                        s[k] += j[m][r][k] * j[m][c][k];
                    }
                }
                self.l[r][c] = s;
            }
        }
        // Column by column; u = lᵣₘ dₘ saves a product in the inner sums.
        let mut d = [[0.0; LANES]; 6];
        for c in 0..6 {
            let mut u = [[0.0; LANES]; 6];
            for m in 0..c {
                for k in 0..LANES {
                    u[m][k] = self.l[c][m][k] * d[m][k];
                }
            }
            let mut dc = self.l[c][c];
            for m in 0..c {
                for k in 0..LANES {
                    dc[k] -= u[m][k] * self.l[c][m][k];
                }
            }
            d[c] = dc;
            // NaN unless positive: the lane's solve then gives no finite step.
            let inv = dc.map(|x| if x > 0.0 { 1.0 / x } else { f64::NAN });
            self.inv_d[c] = inv;
            for r in c + 1..6 {
                let mut s = self.l[r][c];
                for m in 0..c {
                    for k in 0..LANES {
                        s[k] -= self.l[r][m][k] * u[m][k];
                    }
                }
                for k in 0..LANES {
                    self.l[r][c][k] = s[k] * inv[k];
                }
            }
        }
    }

    /// x = (JᵀJ)⁻¹ Jᵀ e in every lane: b = Jᵀe, then L y = b, z = D⁻¹ y and Lᵀ x = z.
    #[inline(always)]
    fn solve(&self, e: &[L; 6]) -> [L; 6] {
        let (j, l) = (&self.j, &self.l);
        let mut b = [[0.0; LANES]; 6];
        for r in 0..6 {
            for m in 0..6 {
                for k in 0..LANES {
                    b[r][k] += j[m][r][k] * e[m][k];
                }
            }
        }
        for r in 0..6 {
            for m in 0..r {
                for k in 0..LANES {
                    b[r][k] -= l[r][m][k] * b[m][k];
                }
            }
        }
        for r in 0..6 {
            for k in 0..LANES {
                b[r][k] *= self.inv_d[r][k];
            }
        }
        for r in (0..6).rev() {
            for m in r + 1..6 {
                for k in 0..LANES {
                    b[r][k] -= l[m][r][k] * b[m][k];
                }
            }
        }
        b
    }
}

/// Joints of lane `k`.
pub(crate) fn lane(q: &[L; 6], k: usize) -> Joints {
    Joints::from_fn(|i, _| q[i][k])
}
