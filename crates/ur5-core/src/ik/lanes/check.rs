//! The forward-kinematics check of the lane-by-lane candidates: [`UrGeometry::fk`]'s closed
//! form at the returned, wrapped angles, compared with the goal in frame 1 (the distances do
//! not depend on the frame). Nothing of the solver's algebra but the returned angles enters it,
//! and every entry of the rotation and of the position is compared.

use nalgebra::Vector3;

use super::Candidates;
use crate::ik::IK_VERIFY_TOL;
use crate::{Pose, UrGeometry, trig};

impl UrGeometry {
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
    pub(super) fn verify(&self, candidates: &Candidates, goal: &Pose) -> [(f64, f64); 8] {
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
pub(super) const CLEARLY_WITHIN_SQUARED: f64 = 0.99 * IK_VERIFY_TOL * IK_VERIFY_TOL;

/// Whether a squared distance d² has d ≤ [`IK_VERIFY_TOL`]: at most
/// [`CLEARLY_WITHIN_SQUARED`] without the square root, otherwise d is taken.
pub(super) fn within_verify_tol(squared: f64) -> bool {
    squared <= CLEARLY_WITHIN_SQUARED || squared.sqrt() <= IK_VERIFY_TOL
}

#[cfg(test)]
mod tests {
    use super::super::Candidates;
    use super::*;
    use crate::Joints;
    use crate::ik::tests::configurations;
    use crate::metrics::pose_distance;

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
