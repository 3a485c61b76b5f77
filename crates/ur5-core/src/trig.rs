//! Batched, branch-free `sin_cos` and `atan2` for the angles of inverse kinematics.
//!
//! Both use the polynomial kernels of fdlibm (as in the `libm` crate) but pick the quadrant or
//! octant by arithmetic selects instead of branches, so that a loop over an array of angles
//! compiles to straight-line (and, where the compiler sees fit, vectorised) code.
//!
//! * [`sin_cos`]: x = nπ/2 + r with n = round(2x/π) and r = (x − n·P₁) − n·P₁ₜ (Cody–Waite,
//!   P₁ + P₁ₜ = π/2 to 86 bits), then fdlibm's `__sin` and `__cos` on |r| ≤ π/4 and the
//!   quadrant n mod 4 to swap and negate them. Valid for |x| ≤ [`SIN_COS_MAX`]; the inverse
//!   kinematics only passes angles wrapped into [−π, π].
//! * [`atan2`]: t = min(|x|, |y|) / max(|x|, |y|) ∈ [0, 1]; atan t by fdlibm's polynomial,
//!   directly for t ≤ 7/16, else as π/4 + atan((t − 1)/(t + 1)); then π/2 − a when |y| > |x|,
//!   π − a when x is negative (the multiples of π/4 added in two parts, as fdlibm does), and
//!   the sign of y. atan2(±0, ±0) is ±0 or ±π as in C.
//!
//! The unit tests hold `atan2` to two units in the last place of `libm`'s and `sin_cos` to
//! 4e-16 absolute error from it.

use std::f64::consts::FRAC_PI_4;

/// Largest |x| for which [`sin_cos`] reduces exactly enough (n·P₁ exact for |n| < 2²⁰).
pub const SIN_COS_MAX: f64 = 1e5;

/// 2/π.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// The first 33 bits of π/2.
const PIO2_1: f64 = 1.5707963267341256;
/// π/2 − [`PIO2_1`].
const PIO2_1T: f64 = 6.077100506506192e-11;
/// 1.5 · 2⁵²: adding it rounds a double below 2⁵¹ in magnitude to an integer.
const TO_INT: f64 = 6755399441055744.0;

/// fdlibm `__sin` coefficients.
const S: [f64; 6] = [
    -0.16666666666666632,
    0.00833333333332249,
    -0.0001984126982985795,
    2.7557313707070068e-06,
    -2.5050760253406863e-08,
    1.58969099521155e-10,
];

/// fdlibm `__cos` coefficients.
const C: [f64; 6] = [
    0.0416666666666666,
    -0.001388888888887411,
    2.480158728947673e-05,
    -2.7557314351390663e-07,
    2.087572321298175e-09,
    -1.1359647557788195e-11,
];

/// fdlibm `atan` coefficients.
const AT: [f64; 11] = [
    0.3333333333333293,
    -0.19999999999876483,
    0.14285714272503466,
    -0.11111110405462356,
    0.09090887133436507,
    -0.0769187620504483,
    0.06661073137387531,
    -0.058335701337905735,
    0.049768779946159324,
    -0.036531572744216916,
    0.016285820115365782,
];

/// π/4 − [`FRAC_PI_4`].
const PIO4_LO: f64 = 3.061616997868383e-17;

/// (sin xᵢ, cos xᵢ) of every element, for |xᵢ| ≤ [`SIN_COS_MAX`]; a NaN (the lane of a branch
/// already found unreachable) gives NaN.
#[inline(always)]
pub fn sin_cos<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    debug_assert!(
        x.iter().all(|v| v.is_nan() || v.abs() <= SIN_COS_MAX),
        "{x:?}"
    );
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for i in 0..N {
        (s[i], c[i]) = sin_cos_one(x[i]);
    }
    (s, c)
}

/// (sin xᵢ, cos xᵢ) of values of any size: [`sin_cos`] when every |xᵢ| ≤ [`SIN_COS_MAX`], `libm`
/// one by one beyond (its range reduction is exact for any argument).
#[inline(always)]
pub fn sin_cos_any<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    if x.iter().all(|v| v.abs() <= SIN_COS_MAX) {
        return sin_cos(x);
    }
    let pairs = x.map(libm::sincos);
    (pairs.map(|p| p.0), pairs.map(|p| p.1))
}

/// atan2(yᵢ, xᵢ) of every pair, in [−π, π], for finite arguments.
#[inline(always)]
pub fn atan2<const N: usize>(y: &[f64; N], x: &[f64; N]) -> [f64; N] {
    let mut a = [0.0; N];
    for i in 0..N {
        a[i] = atan2_one(y[i], x[i]);
    }
    a
}

/// `x` with its sign flipped where bit 1 of `quadrant` is set.
#[inline(always)]
fn negate_if_bit1(x: f64, quadrant: u64) -> f64 {
    f64::from_bits(x.to_bits() ^ ((quadrant & 2) << 62))
}

#[inline(always)]
fn sin_cos_one(x: f64) -> (f64, f64) {
    // n = round(2x/π); the low bits of t are n mod 2⁵¹.
    let t = x * INV_PIO2 + TO_INT;
    let n = t - TO_INT;
    let quadrant = t.to_bits();
    let r = (x - n * PIO2_1) - n * PIO2_1T;
    // The kernels' polynomials in z = r², evaluated in pairs (Estrin) for a short dependency chain.
    let z = r * r;
    let w = z * z;
    let w2 = w * w;
    let ps = (S[0] + z * S[1]) + w * (S[2] + z * S[3]) + w2 * (S[4] + z * S[5]);
    let sin_r = r + (z * r) * ps;
    let pc = (C[0] + z * C[1]) + w * (C[2] + z * C[3]) + w2 * (C[4] + z * C[5]);
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    let cos_r = one_minus_hz + (((1.0 - one_minus_hz) - hz) + w * pc);
    // Quadrant 0: (sin r, cos r); 1: (cos r, −sin r); 2: (−sin r, −cos r); 3: (−cos r, sin r).
    let (s, c) = if quadrant & 1 == 0 {
        (sin_r, cos_r)
    } else {
        (cos_r, sin_r)
    };
    (
        negate_if_bit1(s, quadrant),
        negate_if_bit1(c, quadrant.wrapping_add(1)),
    )
}

#[inline(always)]
fn atan2_one(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ay > ax { (ax, ay) } else { (ay, ax) };
    // atan(lo/hi) = atan u, or π/4 + atan u with u = (lo − hi)/(lo + hi) = (t − 1)/(t + 1).
    let shifted = lo > 0.4375 * hi;
    let (num, den) = if shifted {
        (lo - hi, lo + hi)
    } else {
        (lo, hi)
    };
    // atan2(|y|, |x|) = kπ/4 ± atan u over the four cases of swap and sign of x:
    // k = j, 2 − j, 4 − j, 2 + j with j = 1 when shifted.
    let (swapped, negative) = (ay > ax, x.is_sign_negative());
    let negate = swapped != negative;
    let j = if shifted { 1.0 } else { 0.0 };
    let k = match (swapped, negative) {
        (false, false) => 0.0,
        (_, true) if !swapped => 4.0,
        _ => 2.0,
    } + if negate { -j } else { j };
    // k·(π/4) is the double nearest kπ/4 for k = 0…4, and k times π/4's low part its remainder.
    let (base_hi, base_lo) = (k * FRAC_PI_4, k * PIO4_LO);
    // atan2(0, 0): 0/1, not 0/0.
    let u = num / if den > 0.0 { den } else { 1.0 };
    let su = if negate { -u } else { u };
    // atan u = u − u·z·P(z) with fdlibm's coefficients, z = u², P evaluated in pairs (Estrin).
    let z = u * u;
    let w = z * z;
    let w2 = w * w;
    let w4 = w2 * w2;
    let p = (AT[0] + z * AT[1])
        + w * (AT[2] + z * AT[3])
        + w2 * ((AT[4] + z * AT[5]) + w * (AT[6] + z * AT[7]))
        + w4 * ((AT[8] + z * AT[9]) + w * AT[10]);
    let a = base_hi - (((su * z) * p - base_lo) - su);
    a.copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| lo + (hi - lo) * i as f64 / n as f64)
    }

    #[test]
    fn sin_cos_matches_libm() {
        let special = [
            0.0,
            -0.0,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            -std::f64::consts::PI,
            1e-300,
            -3.0 * std::f64::consts::FRAC_PI_4,
        ];
        let xs: Vec<f64> = grid(-7.0, 7.0, 200_001).chain(special).collect();
        let mut worst: f64 = 0.0;
        for chunk in xs.chunks_exact(4) {
            let x: [f64; 4] = chunk.try_into().unwrap();
            let (s, c) = sin_cos(&x);
            for i in 0..4 {
                let (ls, lc) = libm::sincos(x[i]);
                worst = worst.max((s[i] - ls).abs()).max((c[i] - lc).abs());
                assert!(s[i] * s[i] + c[i] * c[i] - 1.0 < 1e-15);
            }
        }
        assert!(worst <= 4e-16, "{worst:e}");
        let (s, c) = sin_cos(&[SIN_COS_MAX, -SIN_COS_MAX]);
        let (ls, lc) = libm::sincos(SIN_COS_MAX);
        assert!((s[0] - ls).abs() < 1e-15 && (c[0] - lc).abs() < 1e-15);
        assert!((s[1] + ls).abs() < 1e-15 && (c[1] - lc).abs() < 1e-15);
    }

    #[test]
    fn sin_cos_is_odd_and_even() {
        for x in grid(0.0, 4.0, 10_000) {
            let (s, c) = sin_cos(&[x, -x]);
            assert_eq!(s[0], -s[1]);
            assert_eq!(c[0], c[1]);
        }
    }

    #[test]
    fn atan2_matches_libm() {
        // Within two units in the last place of libm's result.
        let check = |y: f64, x: f64| {
            let a = atan2(&[y], &[x])[0];
            let l = libm::atan2(y, x);
            let ulp = f64::from_bits(l.abs().to_bits() + 1) - l.abs();
            assert!(
                (a - l).abs() <= 2.0 * ulp,
                "atan2({y:e}, {x:e}) = {a:e}, libm {l:e}"
            );
            assert!(a.abs() <= std::f64::consts::PI, "{y} {x} {a}");
        };
        for angle in grid(-3.5, 3.5, 100_000) {
            for r in [1e-12, 0.3, 1.0, 7.0] {
                let (s, c) = libm::sincos(angle);
                check(r * s, r * c);
            }
        }
        for y in grid(-2.0, 2.0, 400) {
            for x in grid(-2.0, 2.0, 400) {
                check(y, x);
            }
        }
    }

    #[test]
    fn atan2_signed_zeros_and_axes() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let cases = [
            (0.0, 1.0, 0.0),
            (-0.0, 1.0, -0.0),
            (0.0, -1.0, PI),
            (-0.0, -1.0, -PI),
            (1.0, 0.0, FRAC_PI_2),
            (-1.0, 0.0, -FRAC_PI_2),
            (0.0, 0.0, 0.0),
            (0.0, -0.0, PI),
            (-0.0, -0.0, -PI),
        ];
        for (y, x, expected) in cases {
            let a = atan2(&[y], &[x])[0];
            assert_eq!(a.to_bits(), expected.to_bits(), "atan2({y}, {x}) = {a}");
            assert_eq!(a.to_bits(), libm::atan2(y, x).to_bits());
        }
    }
}
