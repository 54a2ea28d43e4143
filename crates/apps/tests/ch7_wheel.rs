//! Tyre-force observer (7.53) and sliding-mode law (7.61): the observer's
//! ramp error (T7-11) and the gain conditions (7.62) in quarter-car
//! simulations (T7-12), including the chattering the boundary layer removes.

use lpvev_apps::ch7::controller::LowerLevel;
use lpvev_apps::ch7::wheel;
use lpvev_rt::wheel_force::ForceObserver;
use lpvev_vehicle::presets;

#[test]
fn observer_lags_a_force_ramp_by_rate_over_theta() {
    // e = F̂ − F → −Ḟ/ϑ for a ramp F = F₀ + Ḟ t (continuous-time limit;
    // the 1 ms ZOH adds O(ϑT) relative).
    let (iw, rt, theta, h) = (1.1, 0.3, 100.0, 1e-3);
    let mut obs = ForceObserver::new(iw, rt, 1.0, theta, h).unwrap();
    let (f0, fdot, u) = (200.0, 5000.0, 150.0);
    let mut omega = 60.0;
    obs.reset(omega);
    let mut e = 0.0;
    for k in 0..200 {
        let t = k as f64 * h;
        e = obs.estimate(omega) - (f0 + fdot * t);
        obs.propagate(omega, u).unwrap();
        // exact ω over the step for the linear-in-time force
        omega += (u * h - rt * (f0 * h + fdot * (t * h + 0.5 * h * h))) / iw;
    }
    let want = -fdot / theta;
    assert!(
        (e - want).abs() < 0.06 * want.abs(),
        "e = {e}, −Ḟ/ϑ = {want}"
    );
}

#[test]
fn gain_conditions_decide_whether_sigma_stays_in_the_layer() {
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let lower = LowerLevel::default();
    for (mu, v0) in [(1.0, 10.0), (0.6, 25.0)] {
        let ok = wheel::run(&p, &lower, mu, v0, 3000.0).unwrap();
        assert!(ok.design_margin_n_per_s > 0.0);
        assert!(
            ok.posterior_margin_n_per_s > 0.0,
            "{}",
            ok.max_omega_dot_in_layer
        );
        let reach = ok.reach_s.expect("reaches the layer");
        assert!(
            reach <= ok.predicted_reach_s + 2e-3,
            "{reach} > {}",
            ok.predicted_reach_s
        );
        assert!(
            ok.max_sigma_after_reach_n <= 1.05 * lower.phi,
            "{}",
            ok.max_sigma_after_reach_n
        );
        let bad = wheel::run(&p, &lower, mu, v0, 80_000.0).unwrap();
        assert!(bad.design_margin_n_per_s < 0.0);
        assert!(
            bad.max_sigma_after_reach_n > 2.0 * lower.phi,
            "{}",
            bad.max_sigma_after_reach_n
        );
    }
}

#[test]
fn the_boundary_layer_removes_chattering() {
    // Count reversals of the torque increments in the tracking phase: with
    // Φ → 0 (the sign law) the command switches at the control rate.
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let reversals = |phi: f64| {
        let run = wheel::run(
            &p,
            &LowerLevel {
                phi,
                ..LowerLevel::default()
            },
            1.0,
            15.0,
            3000.0,
        )
        .unwrap();
        let u: Vec<f64> = run
            .samples
            .iter()
            .filter(|s| s[0] > 0.1 && s[0] < 0.3)
            .map(|s| s[4])
            .collect();
        u.windows(3)
            .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0 && (w[1] - w[0]).abs() > 1.0)
            .count()
    };
    let layer = reversals(100.0);
    let sign = reversals(1e-3);
    assert!(
        sign > 100 && layer < 5,
        "reversals: sign law {sign}, boundary layer {layer}"
    );
}
