//! Branch-free `atan`, `sin` and `cos` for the batched Magic Formula curves.
//!
//! The tyre model needs 36 arc tangents and 16 sines per right-hand side
//! (four tyres × four curves `S(C atan(Bx − E(Bx − atan Bx)))`, plus
//! `α_eff = atan α'`); through libm they were 56 % of the simulation time.
//! libm's scalar calls branch on the argument range and cannot be vectorised.
//! The functions here compute the same quantities with selects instead of
//! branches, so that a loop over an array of arguments compiles to SIMD code,
//! at full double precision (they are drop-in replacements, not a lower-accuracy
//! model):
//!
//! * [`atan`]: the Cephes `atan` (S. L. Moshier, *Methods and Programs for
//!   Mathematical Functions*, 1989; Cephes Math Library `atan.c`): reduction
//!   to `|t| ≤ 0.66` through `atan x = π/2 + atan(−1/x)` (`x > tan 3π/8`) or
//!   `π/4 + atan((x−1)/(x+1))` (`x > 0.66`), then the rational minimax
//!   approximation `t + t³ P(t²)/Q(t²)` (degrees 4/5). Published peak error
//!   2.6e−16 relative on ±10; measured here (test below, 2·10⁶ points over
//!   ±10⁶ plus ±∞) at most 2 ulp against `f64::atan`.
//! * [`sin`], [`cos`], [`sin_quarter_shifted`]: reduction `x = k π/2 + r`,
//!   `|r| ≤ π/4`, with a three-part Cody–Waite constant (fdlibm's `pio2_1..3`,
//!   exact products for `|k| < 2²⁰`), then the Cephes minimax polynomials for
//!   `sin r` (degree 13) and `cos r` (degree 14), the quadrant `k mod 4`
//!   selecting the coefficients and the sign. Valid for
//!   `|x| ≤ 10⁶` (the tyre arguments stay below 5); measured at most 2 ulp
//!   (relative to max(|sin x|, 2⁻¹⁰⁰⁰)) against `f64::sin` away from the zeros,
//!   and an absolute error below 2.3e−16 everywhere on the grid.
//!
//! Rounding to the nearest integer uses the `1.5·2⁵²` trick so that no libm
//! `round` call (SSE4.1 only) breaks vectorisation on baseline x86-64.
//! No fused multiply-adds are used, so results are bit-identical on every
//! target.

// The coefficients are quoted to the digits their sources publish.
#![allow(clippy::excessive_precision)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

const T3P8: f64 = 2.414_213_562_373_095_048_80;
const MOREBITS: f64 = 6.123_233_995_736_765_886_130e-17;
const P: [f64; 5] = [
    -8.750_608_600_031_904_122_785e-1,
    -1.615_753_718_733_365_076_637e1,
    -7.500_855_792_314_704_667_340e1,
    -1.228_866_684_490_136_173_410e2,
    -6.485_021_904_942_025_371_773e1,
];
const Q: [f64; 5] = [
    2.485_846_490_142_306_297_962e1,
    1.650_270_098_316_988_542_046e2,
    4.328_810_604_912_902_668_951e2,
    4.853_903_996_359_136_964_868e2,
    1.945_506_571_482_613_964_425e2,
];

/// Arc tangent, branch-free (Cephes rational approximation, ≤ 2 ulp).
///
/// With the reduced argument `t = n/d`, the Cephes form
/// `y₀ + t + t z P(z)/Q(z)`, `z = t²`, is evaluated as one fraction
/// `y₀ + n (Q̃ + n² P̃)/(d Q̃)` of the homogeneous polynomials
/// `P̃ = d⁸ P(n²/d²)`, `Q̃ = d¹⁰ Q(n²/d²)`, which needs one division instead of
/// two. `d` is capped at 10²⁰ (beyond it `atan x` rounds to `±π/2`) so that
/// `d¹¹` cannot overflow.
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    let big = a > T3P8;
    let mid = a > 0.66;
    // Written as selects so that a loop over this function vectorises.
    let n = if big {
        -1.0
    } else if mid {
        a - 1.0
    } else {
        a
    };
    let d = if big {
        a.min(1e20)
    } else if mid {
        a + 1.0
    } else {
        1.0
    };
    let y0 = if big {
        FRAC_PI_2
    } else if mid {
        FRAC_PI_4
    } else {
        0.0
    };
    let more = if big {
        MOREBITS
    } else if mid {
        0.5 * MOREBITS
    } else {
        0.0
    };
    let nn = n * n;
    let d1 = d * d;
    let d2 = d1 * d1;
    let d3 = d2 * d1;
    let d4 = d2 * d2;
    let d5 = d4 * d1;
    let ph = (((P[0] * nn + P[1] * d1) * nn + P[2] * d2) * nn + P[3] * d3) * nn + P[4] * d4;
    let qh =
        ((((nn + Q[0] * d1) * nn + Q[1] * d2) * nn + Q[2] * d3) * nn + Q[3] * d4) * nn + Q[4] * d5;
    let r = y0 + (n * (qh + nn * ph) / (d * qh) + more);
    r.copysign(x)
}

const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
const SINCOF: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];
const COSCOF: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// `sin(x + q π/2)` for an integer number of quarter turns `q` (0..=3 used):
/// the shift is applied to the quadrant, so `q = 1` gives `cos x` without
/// the rounding of `x + π/2`. Valid for `|x| ≤ 10⁶`.
#[inline(always)]
pub fn sin_quarter_shifted(x: f64, q: u64) -> f64 {
    // k = round(2x/π) through the 1.5·2⁵² trick; its low bits are k mod 4.
    let kb = x * FRAC_2_PI + ROUND_MAGIC;
    let k = kb - ROUND_MAGIC;
    let quadrant = kb.to_bits().wrapping_add(q);
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    // One polynomial per lane: the quadrant selects the sine or the cosine
    // coefficients, `sin r = r + (r z) P_s(z)`, `cos r = (1 − z/2) + z² P_c(z)`.
    let odd = quadrant & 1 == 1;
    let k = |i: usize| if odd { COSCOF[i] } else { SINCOF[i] };
    let poly = ((((k(0) * z + k(1)) * z + k(2)) * z + k(3)) * z + k(4)) * z + k(5);
    let base = if odd { 1.0 - 0.5 * z } else { r };
    let scale = if odd { z * z } else { r * z };
    let v = base + scale * poly;
    if quadrant & 2 == 0 {
        v
    } else {
        -v
    }
}

/// Sine, branch-free (Cephes polynomials, ≤ 2 ulp), for `|x| ≤ 10⁶`.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sin_quarter_shifted(x, 0)
}

/// Cosine, branch-free (Cephes polynomials, ≤ 2 ulp), for `|x| ≤ 10⁶`.
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    sin_quarter_shifted(x, 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Error in units of the last place of the reference.
    fn ulps(got: f64, want: f64) -> f64 {
        let scale = want.abs().max(f64::MIN_POSITIVE);
        (got - want).abs() / (scale * f64::EPSILON)
    }

    fn next_up(x: f64) -> f64 {
        f64::from_bits(x.to_bits() + 1)
    }

    /// Dense grid plus geometric grid out to ±10⁶, and the special values.
    #[test]
    fn atan_matches_std_to_two_ulp() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let e = ulps(atan(x), x.atan());
            worst = worst.max(e);
            assert!(
                e <= 2.0,
                "atan({x:e}): {} vs {} ({e} ulp)",
                atan(x),
                x.atan()
            );
        };
        let n = 1_000_000;
        for i in -n..=n {
            check(i as f64 * 1e-5); // [−10, 10], step 1e−5
        }
        for i in 0..200_000 {
            let x = 1e-12 * 10f64.powf(18.0 * i as f64 / 200_000.0);
            check(x);
            check(-x);
        }
        for x in [0.66, T3P8, next_up(0.66), next_up(T3P8), 1.0] {
            check(x);
            check(-x);
        }
        assert_eq!(atan(f64::INFINITY), FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -FRAC_PI_2);
        assert_eq!(atan(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(atan(-0.0).to_bits(), (-0.0f64).to_bits());
        assert!(atan(f64::NAN).is_nan());
        println!("atan: worst {worst} ulp");
    }

    #[test]
    fn sin_and_cos_match_std() {
        let (mut worst_rel, mut worst_abs): (f64, f64) = (0.0, 0.0);
        let mut check = |x: f64| {
            for (got, want) in [(sin(x), x.sin()), (cos(x), x.cos())] {
                let abs = (got - want).abs();
                worst_abs = worst_abs.max(abs);
                assert!(abs <= 2.3e-16, "x = {x:e}: {got} vs {want}");
                // Relative accuracy holds away from the zeros.
                if want.abs() > 1e-3 {
                    let e = ulps(got, want);
                    worst_rel = worst_rel.max(e);
                    assert!(e <= 2.0, "x = {x:e}: {got} vs {want} ({e} ulp)");
                }
            }
        };
        for i in -1_000_000..=1_000_000 {
            check(i as f64 * 1e-5); // [−10, 10]
        }
        for i in 0..100_000 {
            let x = 1e-10 * 10f64.powf(16.0 * i as f64 / 100_000.0);
            check(x);
            check(-x);
        }
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        println!("sin/cos: worst {worst_rel} ulp (|f| > 1e-3), worst absolute {worst_abs:e}");
    }

    #[test]
    fn small_sines_are_relatively_accurate() {
        for i in 1..10_000 {
            let x = 1e-300 * 10f64.powf(299.0 * i as f64 / 10_000.0);
            assert!(ulps(sin(x), x.sin()) <= 1.0, "{x:e}");
            assert!(ulps(sin(-x), (-x).sin()) <= 1.0, "{x:e}");
        }
    }

    #[test]
    fn quarter_shifts_are_the_quadrant_identities() {
        for i in -2000..=2000 {
            let x = i as f64 * 3.7e-3;
            let e = |a: f64, b: f64| (a - b).abs() <= 2.3e-16;
            assert!(e(sin_quarter_shifted(x, 1), x.cos()));
            assert!(e(sin_quarter_shifted(x, 2), -x.sin()));
            assert!(e(sin_quarter_shifted(x, 3), -x.cos()));
        }
    }
}
