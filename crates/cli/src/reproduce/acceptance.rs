//! The rule by which a computed optimum is held to a published one.

/// Relative error |x − p| / |p| of `computed` against `published`
/// (the absolute error when `published` is 0).
pub fn relative_error(computed: f64, published: f64) -> f64 {
    let error = (computed - published).abs();
    if published == 0.0 {
        error
    } else {
        error / published.abs()
    }
}

/// Whether `computed` agrees with `published`, a value printed with
/// `digits` significant digits.
///
/// With 6 or more digits the relative error must be ≤ 1e-6.  With fewer,
/// `computed` must agree to the digits given: |x − p| ≤ ½·10^(e−d+1), where
/// e = ⌊log₁₀|p|⌋ is the decimal exponent of `p` and d = `digits` (half a
/// unit in the last printed place).  A non-finite `computed` never agrees.
pub fn agrees_with_published(computed: f64, published: f64, digits: u32) -> bool {
    if !computed.is_finite() || !published.is_finite() {
        return false;
    }
    if digits >= 6 {
        return relative_error(computed, published) <= 1e-6;
    }
    if published == 0.0 {
        return computed == 0.0;
    }
    let e = decimal_exponent(published);
    let tolerance = 0.5 * 10f64.powi(e - digits as i32 + 1);
    (computed - published).abs() <= tolerance
}

/// ⌊log₁₀|v|⌋ for finite nonzero `v`, corrected for rounding of `log10`
/// near powers of ten.
fn decimal_exponent(v: f64) -> i32 {
    let a = v.abs();
    let mut e = a.log10().floor() as i32;
    if 10f64.powi(e) > a {
        e -= 1;
    } else if 10f64.powi(e + 1) <= a {
        e += 1;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_digits_means_half_a_unit_in_the_third_digit() {
        // hinf3: 5.69e+01, three digits, tolerance 0.05.
        assert!(agrees_with_published(56.94, 56.9, 3));
        assert!(agrees_with_published(56.86, 56.9, 3));
        assert!(!agrees_with_published(57.0, 56.9, 3));
        assert!(!agrees_with_published(56.84, 56.9, 3));
    }

    #[test]
    fn four_and_five_digits() {
        // hinf6: 4.490e+02, tolerance 0.05; qap5: -4.360e+02.
        assert!(agrees_with_published(449.04, 449.0, 4));
        assert!(!agrees_with_published(449.06, 449.0, 4));
        assert!(agrees_with_published(-436.04, -436.0, 4));
        assert!(!agrees_with_published(-436.1, -436.0, 4));
        // hinf1: 2.0326e+00, tolerance 5e-5.
        assert!(agrees_with_published(2.03264, 2.0326, 5));
        assert!(!agrees_with_published(2.0327, 2.0326, 5));
    }

    #[test]
    fn six_or_more_digits_means_relative_error_1e_6() {
        // control1: 1.778463e+01.
        assert!(agrees_with_published(17.78463 * (1.0 + 9e-7), 17.78463, 7));
        assert!(!agrees_with_published(
            17.78463 * (1.0 + 1.1e-6),
            17.78463,
            7
        ));
        // arch0: 5.66517e-01, six digits.
        assert!(agrees_with_published(0.5665174, 0.566517, 6));
        assert!(!agrees_with_published(0.566518, 0.566517, 6));
        // truss1: negative optimum.
        assert!(agrees_with_published(-8.999996 - 5e-6, -8.999996, 7));
        assert!(!agrees_with_published(-9.000006, -8.999996, 7));
    }

    #[test]
    fn non_finite_values_never_agree() {
        assert!(!agrees_with_published(f64::NAN, 1.0, 3));
        assert!(!agrees_with_published(f64::INFINITY, 1.0, 7));
    }

    #[test]
    fn exponent_is_exact_at_powers_of_ten() {
        assert_eq!(decimal_exponent(100.0), 2);
        assert_eq!(decimal_exponent(99.99), 1);
        assert_eq!(decimal_exponent(1000.0), 3);
        assert_eq!(decimal_exponent(0.001), -3);
        assert_eq!(decimal_exponent(-363.0), 2);
        assert_eq!(decimal_exponent(0.566517), -1);
    }

    #[test]
    fn relative_error_of_zero_is_absolute() {
        assert_eq!(relative_error(0.5, 0.0), 0.5);
        assert_eq!(relative_error(11.0, 10.0), 0.1);
    }
}
