//! Tests of the export at an ECU sample period.

use super::*;

#[test]
fn sample_period_units() {
    assert_eq!(parse_sample_period("10ms").unwrap(), 0.01);
    assert_eq!(parse_sample_period("10 ms").unwrap(), 0.01);
    assert_eq!(parse_sample_period("0.02").unwrap(), 0.02);
    assert_eq!(parse_sample_period("0.5 s").unwrap(), 0.5);
    for bad in ["0", "-1ms", "10 Hz", "fast", "inf", "NaN ms"] {
        let e = parse_sample_period(bad).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("--sample-period"), "{e}");
    }
}

#[test]
fn closed_form_eigenvalues() {
    // diag(1, 3) rotated by 30°: eigenvalues 1 and 3.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let q = [[c, -s], [s, c]];
    let d = [[1.0, 0.0], [0.0, 3.0]];
    let a = mul2(&mul2(&q, &d), &transpose2(&q));
    let (lo, hi) = sym_eig2(&a);
    assert!((lo - 1.0).abs() < 1e-14 && (hi - 3.0).abs() < 1e-14);
    // [[0, −2], [2, 0]] has ±2i; a Jordan-free real pair −1, −4.
    assert_eq!(eig2(&[[0.0, -2.0], [2.0, 0.0]]), [(0.0, 2.0), (0.0, -2.0)]);
    let e = eig2(&[[-1.0, 5.0], [0.0, -4.0]]);
    assert!((e[0].0 + 4.0).abs() < 1e-15 && (e[1].0 + 1.0).abs() < 1e-15);
}

#[test]
fn the_lmi_certifies_a_common_p_and_refuses_when_none_exists() {
    // Two stable maps with a common P = I (both contractions): holds.
    let m = [[[0.5, 0.3], [-0.3, 0.5]], [[0.2, 0.0], [0.1, 0.6]]];
    let (p, margin, rho) = certify(&m).unwrap();
    assert!(margin > 0.0 && rho < 1.0, "{margin} {rho}");
    for mj in &m {
        let s = mul2(&transpose2(mj), &mul2(&p, mj));
        let diff = [
            [s[0][0] - p[0][0], s[0][1] - p[0][1]],
            [s[1][0] - p[1][0], s[1][1] - p[1][1]],
        ];
        assert!(sym_eig2(&diff).1 < 0.0);
    }
    // Each map is nilpotent (spectral radius 0), but M₁M₂ = [[4, 0],
    // [0, 0]] has radius 4 > 1: switching between them diverges, so no
    // common P can exist.
    let m = [[[0.0, 2.0], [0.0, 0.0]], [[0.0, 0.0], [2.0, 0.0]]];
    assert!(certify(&m).is_err());
}
