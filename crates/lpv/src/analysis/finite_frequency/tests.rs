//! Unit tests of the parent module.

use super::*;
use crate::lti::ss;
use lpvev_lmi::Settings;

#[test]
fn first_order_lag_on_a_low_band_is_its_value_at_the_edge() {
    // |1/(jω + 1)| is decreasing: the peak over |ω| ≤ 1 is at ω = 0, 1.
    // For 1/(s² + 0.2s + 1) the resonance lies above ϖ = 0.5.
    let g = ss(&[[-1.0]], &[[1.0]], &[[1.0]], &[[0.0]]).unwrap();
    let r = finite_frequency_gain(&g, &Band::Low { omega: 1.0 }, &Settings::default()).unwrap();
    assert!((r.value - 1.0).abs() < 1e-5, "{}", r.value);
    let g2 = ss(
        &[[0.0, 1.0], [-1.0, -0.2]],
        &[[0.0], [1.0]],
        &[[1.0, 0.0]],
        &[[0.0]],
    )
    .unwrap();
    let w: f64 = 0.5;
    let exact = 1.0 / ((1.0 - w * w).powi(2) + (0.2 * w).powi(2)).sqrt();
    let r = finite_frequency_gain(&g2, &Band::Low { omega: w }, &Settings::default()).unwrap();
    assert!(
        (r.value - exact).abs() < 1e-5 * exact,
        "{} vs {exact}",
        r.value
    );
    // Entire range: the resonance peak 1/(2ζ√(1−ζ²)), ζ = 0.1.
    let r = finite_frequency_gain(&g2, &Band::Entire, &Settings::default()).unwrap();
    let peak = 1.0 / (0.2 * (1.0f64 - 0.01).sqrt());
    assert!(
        (r.value - peak).abs() < 1e-5 * peak,
        "{} vs {peak}",
        r.value
    );
}

#[test]
fn bands_validate_and_contain() {
    assert!(Band::Low { omega: -1.0 }.validate().is_err());
    assert!(Band::Middle {
        omega1: 2.0,
        omega2: 1.0
    }
    .validate()
    .is_err());
    assert!(Band::High { omega: f64::NAN }.validate().is_err());
    assert!(Band::Middle {
        omega1: 1.0,
        omega2: 2.0
    }
    .contains(-1.5));
    assert!(!Band::Low { omega: 1.0 }.contains(1.1));
    assert!(Band::High { omega: 1.0 }.contains(7.0));
    assert!(Band::Middle {
        omega1: 1.0,
        omega2: 2.0
    }
    .is_complex());
    assert!(!Band::Low { omega: 1.0 }.is_complex());
}
