//! LU factorisation of a 6×6 matrix with partial pivoting, P·A = L·U, written out for the
//! six-joint Jacobian: the solves with A and with Aᵀ and the determinant that a control tick
//! needs, from one factorisation.
//!
//! nalgebra's generic `LU` gives the same factors; this one is unrolled for the fixed size and
//! also solves with Aᵀ, which the manipulability tracker needs for (JᵀJ)⁻¹ (see
//! [`crate::FactoredJacobian`], whose general form it is).

use nalgebra::{Matrix6, Vector6};

/// The factors of P·A = L·U: L unit lower triangular (below the diagonal of `rows`), U upper
/// triangular (on and above it), P the row permutation `perm` (row i of P·A is row `perm[i]`
/// of A). Stored by rows, so that the row swaps and the eliminations run over contiguous
/// memory.
#[derive(Debug, Clone, Copy)]
pub struct Lu6 {
    rows: [[f64; 6]; 6],
    /// 1/Uᵢᵢ, so that the solves multiply instead of divide.
    inv_diagonal: [f64; 6],
    perm: [usize; 6],
    /// det P = ±1.
    sign: f64,
    /// A pivot was zero (or not a number): A is singular and the solves are refused.
    singular: bool,
}

impl Lu6 {
    /// Factorises `a`, choosing in each column the pivot of largest magnitude.
    pub fn new(a: &Matrix6<f64>) -> Self {
        let mut lu = Self {
            // nalgebra stores by columns: the columns of Aᵀ are the rows of A.
            rows: a.transpose().data.0,
            inv_diagonal: [0.0; 6],
            perm: [0, 1, 2, 3, 4, 5],
            sign: 1.0,
            singular: false,
        };
        // One call per column with the column as a constant, so that every loop has a fixed
        // length and unrolls.
        lu.eliminate::<0>();
        lu.eliminate::<1>();
        lu.eliminate::<2>();
        lu.eliminate::<3>();
        lu.eliminate::<4>();
        lu.eliminate::<5>();
        lu
    }

    /// Step `K` of the elimination: pivot on column `K`, then clear it below the diagonal.
    #[inline(always)]
    fn eliminate<const K: usize>(&mut self) {
        let mut p = K;
        for i in K + 1..6 {
            if self.rows[i][K].abs() > self.rows[p][K].abs() {
                p = i;
            }
        }
        let pivot = self.rows[p][K];
        if pivot == 0.0 || !pivot.is_finite() {
            self.singular = true;
            return;
        }
        if p != K {
            self.rows.swap(p, K);
            self.perm.swap(p, K);
            self.sign = -self.sign;
        }
        let inv_pivot = 1.0 / pivot;
        self.inv_diagonal[K] = inv_pivot;
        let pivot_row = self.rows[K];
        for row in self.rows.iter_mut().skip(K + 1) {
            let l = row[K] * inv_pivot;
            row[K] = l;
            for j in K + 1..6 {
                row[j] -= l * pivot_row[j];
            }
        }
    }

    /// det A = det P · ∏ Uᵢᵢ (0 when a pivot was zero).
    pub fn determinant(&self) -> f64 {
        if self.singular {
            return 0.0;
        }
        (0..6).fold(self.sign, |det, i| det * self.rows[i][i])
    }

    /// x with A x = b: L y = P b forwards, then U x = y backwards; `None` if A is singular.
    pub fn solve(&self, b: &Vector6<f64>) -> Option<Vector6<f64>> {
        if self.singular {
            return None;
        }
        let mut x = [0.0; 6];
        for i in 0..6 {
            let row = &self.rows[i];
            x[i] = (0..i).fold(b[self.perm[i]], |acc, k| acc - row[k] * x[k]);
        }
        for i in (0..6).rev() {
            let row = &self.rows[i];
            x[i] = (i + 1..6).fold(x[i], |acc, k| acc - row[k] * x[k]) * self.inv_diagonal[i];
        }
        Some(Vector6::from(x))
    }

    /// x with Aᵀ x = b: Aᵀ = Uᵀ Lᵀ P, so Uᵀ z = b forwards, Lᵀ w = z backwards, x = Pᵀ w;
    /// `None` if A is singular.
    pub fn solve_transpose(&self, b: &Vector6<f64>) -> Option<Vector6<f64>> {
        if self.singular {
            return None;
        }
        let mut w = [0.0; 6];
        for i in 0..6 {
            w[i] = (0..i).fold(b[i], |acc, k| acc - self.rows[k][i] * w[k]) * self.inv_diagonal[i];
        }
        for i in (0..6).rev() {
            w[i] = (i + 1..6).fold(w[i], |acc, k| acc - self.rows[k][i] * w[k]);
        }
        let mut x = Vector6::zeros();
        for (i, &p) in self.perm.iter().enumerate() {
            x[p] = w[i];
        }
        Some(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(seed: u64) -> Matrix6<f64> {
        // A small linear congruential generator: reproducible entries in [−1, 1].
        let mut s = seed;
        Matrix6::from_fn(|_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
    }

    #[test]
    fn solves_and_determinant_match_nalgebra() {
        for seed in 0..200 {
            let a = sample(seed);
            let b = sample(seed + 1000).column(0).into_owned();
            let lu = Lu6::new(&a);
            let reference = a.lu();
            let det = reference.determinant();
            assert!((lu.determinant() - det).abs() <= 1e-12 * det.abs().max(1.0));
            let x = lu.solve(&b).expect("regular");
            assert!((a * x - b).amax() < 1e-10, "seed {seed}");
            let y = lu.solve_transpose(&b).expect("regular");
            assert!((a.transpose() * y - b).amax() < 1e-10, "seed {seed}");
        }
    }

    #[test]
    fn singular_matrices_are_refused() {
        let mut a = sample(7);
        let c = a.column(1) * 2.0;
        a.set_column(4, &c);
        a.set_column(2, &Vector6::zeros());
        let lu = Lu6::new(&a);
        assert_eq!(lu.determinant(), 0.0);
        assert!(lu.solve(&Vector6::repeat(1.0)).is_none());
        assert!(lu.solve_transpose(&Vector6::repeat(1.0)).is_none());
    }
}
