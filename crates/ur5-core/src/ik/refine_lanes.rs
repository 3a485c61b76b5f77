//! The Newton steps of [`super::fit`] for eight seeds side by side, lane by lane so that they
//! vectorise (see BENCHMARKS.md `ik_calibrated`). The plain form, one seed at a time and damped
//! where a step gets no nearer, is `UrFit::refine`; a lane that has not converged here goes to
//! it from its seed.
//!
//! Each step is the same as the plain one but solved by the normal equations: Δq = (JᵀJ)⁻¹ Jᵀ e
//! by a Cholesky factorisation, which needs no pivoting and so runs the same in every lane.

use super::fit::REFINE_TOL;
use crate::chain::JointChain;
use crate::{Joints, Pose};

/// The lanes: as many as a pose has seeds at most (the lanes past a pose's seeds repeat its last
/// one).
pub(crate) const LANES: usize = 8;

/// Newton steps taken side by side before the lanes still short go to the damped plain form.
pub(crate) const LANE_STEPS: usize = 5;

/// `[component][lane]`.
type V3 = [[f64; LANES]; 3];
/// `[row][column][lane]`.
type M3 = [[[f64; LANES]; 3]; 3];

/// The seeds' joints after at most [`LANE_STEPS`] Newton steps towards `goal`, and which lanes
/// reached both pose distances within [`REFINE_TOL`]. `q[i][k]` is joint i of seed k; lanes
/// past the seeds' count may hold anything finite.
#[inline(always)]
pub(crate) fn refine(
    chain: &JointChain,
    mut q: [[f64; LANES]; 6],
    goal: &Pose,
) -> ([[f64; LANES]; 6], [bool; LANES]) {
    let g = goal.rotation.matrix();
    let pg = goal.translation.vector;
    let mut done = [false; LANES];
    for step in 0..=LANE_STEPS {
        let (r, p, axes) = chain_lanes(chain, &q);
        // Squared distances, and the error e = (p_goal − p, ω).
        let (mut so3, mut r3) = ([0.0; LANES], [0.0; LANES]);
        let mut e = [[0.0; LANES]; 6];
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
        // R_e = R_goal Rᵀ: entry (a, b) = Σ_c G[a][c] R[b][c]; ω = vee(R_e − R_eᵀ)/2.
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
        for k in 0..LANES {
            done[k] = so3[k] <= tol && r3[k] <= tol;
        }
        if step == LANE_STEPS || done.iter().all(|&d| d) {
            break;
        }
        let j = hybrid_jacobian(&axes, &p);
        let dq = solve_normal(&j, &e);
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

/// The tip's rotation and position, and each joint's axis ωᵢ and origin oᵢ, of every lane: the
/// product O₁ Rz(q₁) ··· O₆ Rz(q₆) T of [`JointChain`], lane by lane.
#[inline(always)]
fn chain_lanes(chain: &JointChain, q: &[[f64; LANES]; 6]) -> (M3, V3, [(V3, V3); 6]) {
    let mut r: M3 = [[[0.0; LANES]; 3]; 3];
    for (a, row) in r.iter_mut().enumerate() {
        row[a] = [1.0; LANES];
    }
    let mut p: V3 = [[0.0; LANES]; 3];
    let mut axes = [([[0.0; LANES]; 3], [[0.0; LANES]; 3]); 6];
    let (origins, tip) = chain.parts();
    for i in 0..6 {
        times(&mut r, &mut p, &origins[i]);
        axes[i] = ([r[0][2], r[1][2], r[2][2]], p);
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
    times(&mut r, &mut p, tip);
    (r, p, axes)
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

/// The hybrid Jacobian of every lane, `[row][column][lane]`: column i = (ωᵢ × (p − oᵢ), ωᵢ).
#[inline(always)]
fn hybrid_jacobian(axes: &[(V3, V3); 6], p: &V3) -> [[[f64; LANES]; 6]; 6] {
    let mut j = [[[0.0; LANES]; 6]; 6];
    for (i, (w, o)) in axes.iter().enumerate() {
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
    j
}

/// x = (JᵀJ)⁻¹ Jᵀ e in every lane, by the Cholesky factorisation JᵀJ = L Lᵀ and two triangular
/// solves; a lane whose JᵀJ is not positive definite gets no finite step.
// Indices as in the formulas: entry (r, c) of a matrix, m summed over.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn solve_normal(j: &[[[f64; LANES]; 6]; 6], e: &[[f64; LANES]; 6]) -> [[f64; LANES]; 6] {
    // A = JᵀJ (lower triangle) and b = Jᵀe.
    let mut a = [[[0.0; LANES]; 6]; 6];
    let mut b = [[0.0; LANES]; 6];
    for r in 0..6 {
        for c in 0..=r {
            for m in 0..6 {
                for k in 0..LANES {
                    a[r][c][k] += j[m][r][k] * j[m][c][k];
                }
            }
        }
        for m in 0..6 {
            for k in 0..LANES {
                b[r][k] += j[m][r][k] * e[m][k];
            }
        }
    }
    // A = L Lᵀ in place (lower triangle), L's diagonal kept as its inverse; the lane index
    // innermost throughout, so that every loop runs over the lanes at once.
    for c in 0..6 {
        let mut d = a[c][c];
        for m in 0..c {
            for k in 0..LANES {
                d[k] -= a[c][m][k] * a[c][m][k];
            }
        }
        // Not finite unless positive: the lane's solve then gives no finite step.
        let inv = d.map(|x| 1.0 / x.sqrt());
        a[c][c] = inv;
        for r in c + 1..6 {
            let mut s = a[r][c];
            for m in 0..c {
                for k in 0..LANES {
                    s[k] -= a[r][m][k] * a[c][m][k];
                }
            }
            for k in 0..LANES {
                a[r][c][k] = s[k] * inv[k];
            }
        }
    }
    // L y = b, then Lᵀ x = y.
    for r in 0..6 {
        let mut s = b[r];
        for m in 0..r {
            for k in 0..LANES {
                s[k] -= a[r][m][k] * b[m][k];
            }
        }
        for k in 0..LANES {
            b[r][k] = s[k] * a[r][r][k];
        }
    }
    for r in (0..6).rev() {
        let mut s = b[r];
        for m in r + 1..6 {
            for k in 0..LANES {
                s[k] -= a[m][r][k] * b[m][k];
            }
        }
        for k in 0..LANES {
            b[r][k] = s[k] * a[r][r][k];
        }
    }
    b
}

/// Joints of lane `k`.
pub(crate) fn lane(q: &[[f64; LANES]; 6], k: usize) -> Joints {
    Joints::from_fn(|i, _| q[i][k])
}
