//! The frozen loops of the recipes beyond chapter 1 against the exact
//! norms of the returned systems and the designs' own tightness sweeps.

use lpvev_lpv::StateSpace;

use super::*;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// The band `[0, ω̄]` peak of `sys` by a dense sweep of `σ̄(G(jω))`
/// (a lower bound of the true band peak, within a relative 1e-6 of it
/// on this grid for the smooth responses here).
fn band_peak(sys: &StateSpace, omega: f64) -> f64 {
    let grid: Vec<f64> = (0..=4000).map(|k| omega * k as f64 / 4000.0).collect();
    sys.sigma_sweep(&grid)
        .unwrap()
        .into_iter()
        .fold(0.0, f64::max)
}

/// Designs the example `spec`, takes the frozen loop at `speeds` equally
/// spaced speeds of its range (ends included) and checks each is stable
/// with its norm (`band`: the dense band peak, else the exact H∞ norm)
/// ≤ γ*; returns γ* over the largest norm and the design's own
/// `gamma_over_true_peak`.
fn measured(spec: &str, speeds: usize, band: Option<f64>) -> (f64, f64) {
    let d = Design::from_spec_file(&example(spec)).unwrap();
    let s = d.scheduling();
    let (lo, hi) = (
        s["v_min_mps"].as_f64().unwrap(),
        s["v_max_mps"].as_f64().unwrap(),
    );
    let design_ratio = d.summary()["gamma_over_true_peak"].as_f64().unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..speeds {
        let vx = lo + (hi - lo) * k as f64 / (speeds - 1) as f64;
        let f = d.frozen_loop(vx).unwrap();
        assert_eq!(f.vx, vx);
        assert_eq!(f.gamma, d.gamma());
        assert_eq!(f.states.len(), f.system.a().nrows(), "{spec}");
        assert_eq!(f.inputs.len(), f.system.b().ncols(), "{spec}");
        assert_eq!(f.outputs.len(), f.system.c().nrows(), "{spec}");
        let abscissa = f.system.spectral_abscissa().unwrap();
        assert!(abscissa < 0.0, "{spec} at vx {vx}: abscissa {abscissa}");
        let n = match band {
            Some(w) => band_peak(&f.system, w),
            None => f.system.hinf_norm().unwrap(),
        };
        assert!(
            n <= d.gamma() * (1.0 + 1e-6),
            "{spec} at vx {vx}: {n} > γ* {}",
            d.gamma()
        );
        worst = worst.max(n);
    }
    let e = d.frozen_loop(hi + 1.0).unwrap_err();
    assert!(
        e.message.contains("outside") && e.message.contains(&format!("{}", hi + 1.0)),
        "{}",
        e.message
    );
    (d.gamma() / worst, design_ratio)
}

/// `measured` on 21 speeds against the design's own ratio: a coarser
/// grid than the design's sweep sees at most its peak (ratio ≥ the
/// design's), and the loop being the swept one at the worst of the same
/// uncertainty values, whose worst lies at or near the range ends the
/// grid includes, the ratio is not more than 1 % larger.
fn check(spec: &str, band: Option<f64>) {
    let (r, design) = measured(spec, 21, band);
    eprintln!("{spec}: γ*/max {r}, design's gamma_over_true_peak {design}");
    assert!(
        r >= design * (1.0 - 1e-6),
        "{spec}: {r} < design's {design}"
    );
    assert!(r <= design * 1.01, "{spec}: {r} vs design's {design}");
}

#[test]
fn the_finite_frequency_observer_loop_has_its_band_peak_below_gamma() {
    // The example's band is 0.4 Hz = 0.8π rad/s.
    check(
        "ch3_finite_frequency_observer.toml",
        Some(0.8 * std::f64::consts::PI),
    );
}

#[test]
fn the_sliding_mode_observer_loop_is_bounded_by_gamma() {
    check("ch2_sliding_mode_observer.toml", None);
}

#[test]
fn the_output_feedback_loop_is_bounded_by_gamma() {
    check("ch5_output_feedback.toml", None);
}

#[test]
fn the_input_constrained_loop_is_bounded_by_gamma_2() {
    check("ch7_input_constrained.toml", None);
}

#[test]
fn the_fault_detector_disturbance_channel_has_its_band_peak_below_gamma() {
    // The example's band is 0.5 Hz = π rad/s.
    check("ch4_fault_detector.toml", Some(std::f64::consts::PI));
}

#[test]
fn the_delayed_feedback_loop_is_the_delay_free_one_at_the_design_speed() {
    // γ* covers every constant delay τ ≤ τ_max, τ = 0 among them: the
    // delay-free loop's exact norm is below it, and at most the delayed
    // sweep's peak (ratio ≥ the design's).  Every other speed of the
    // range is refused, naming the design speed.
    let d = Design::from_spec_file(&example("ch6_delayed_feedback.toml")).unwrap();
    let s = d.scheduling();
    let (lo, hi) = (
        s["v_min_mps"].as_f64().unwrap(),
        s["v_max_mps"].as_f64().unwrap(),
    );
    let mid = 0.5 * (lo + hi);
    let f = d.frozen_loop(mid).unwrap();
    assert!(f.system.spectral_abscissa().unwrap() < 0.0);
    let n = f.system.hinf_norm().unwrap();
    assert!(n <= d.gamma() * (1.0 + 1e-6), "{n} > γ* {}", d.gamma());
    let design = d.summary()["gamma_over_true_peak"].as_f64().unwrap();
    eprintln!(
        "delayed_feedback: γ*/delay-free peak {}, design's {design}",
        d.gamma() / n
    );
    assert!(d.gamma() / n >= design * (1.0 - 1e-6));
    // The sweep's worst loop of this design is a delay-free one (its peak
    // falls with the delay), so the returned loop is it: not 1 % off.
    assert!(d.gamma() / n <= design * 1.01);
    let e = d.frozen_loop(lo).unwrap_err();
    assert!(e.message.contains(&format!("{mid}")), "{}", e.message);
    let e = d.frozen_loop(hi + 1.0).unwrap_err();
    assert!(e.message.contains("outside"), "{}", e.message);
}
