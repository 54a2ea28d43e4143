//! V-10 / V-11: in the linear regime the nonlinear two-track plant reproduces
//! the analytic 2-DOF bicycle steady state with the matching cornering
//! stiffness, and its understeer gradient has the designed sign and size.

use lpvev_vehicle::linear::{bicycle_steady_state, bicycle_steady_state_with_trail};
use lpvev_vehicle::manoeuvre::{Manoeuvre, ManoeuvreDriver};
use lpvev_vehicle::{presets, Plant, VehicleParams};

const H: f64 = 1e-3;

/// Runs a 0.005 rad step steer at constant speed `v` and returns the time
/// averages of (r, β, a_y, δ) over the last second.
fn steady_step(p: &VehicleParams, v: f64) -> (f64, f64, f64, f64) {
    let m = Manoeuvre::step_steer(v, 0.005, 0.05, 1.0, 9.0);
    let mut driver = ManoeuvreDriver::new(m);
    let mut plant = Plant::new(p.clone(), H, driver.initial_state(p)).unwrap();
    let n = (9.0 / H) as usize;
    let mut acc = [0.0; 4];
    let mut count = 0.0;
    for k in 0..n {
        let t = k as f64 * H;
        let u = driver.input(p, t, plant.state(), H);
        plant.step(&u).unwrap();
        if t >= 8.0 {
            let s = plant.state();
            acc[0] += s.r();
            acc[1] += plant.outputs().beta;
            acc[2] += plant.outputs().ay;
            acc[3] += s.delta();
            count += 1.0;
        }
    }
    (
        acc[0] / count,
        acc[1] / count,
        acc[2] / count,
        acc[3] / count,
    )
}

fn check(p: &VehicleParams, v: f64, trail: f64) -> (f64, f64) {
    let (r, beta, _, delta) = steady_step(p, v);
    let ss = if trail == 0.0 {
        bicycle_steady_state(p, v, p.cf(), p.cr())
    } else {
        bicycle_steady_state_with_trail(p, v, p.cf(), p.cr(), trail)
    };
    let er = (r / delta) / ss.yaw_rate_gain - 1.0;
    let eb = (beta / delta) / ss.sideslip_gain - 1.0;
    println!(
        "{} v={v}: r/δ {:.4} vs {:.4} ({:+.2} %), β/δ {:.4} vs {:.4} ({:+.2} %)",
        p.name,
        r / delta,
        ss.yaw_rate_gain,
        100.0 * er,
        beta / delta,
        ss.sideslip_gain,
        100.0 * eb
    );
    (er, eb)
}

/// Aligning moments off the body, resistances off: the plant against the
/// closed-form bicycle gains within 2 % (V-10; measured worst 1.5 %, at 30 m/s).
#[test]
fn steady_state_gains_match_bicycle_model() {
    for mut p in [presets::fwia_ch7(), presets::car_ch6(), presets::egv_ch2()] {
        p = p.without_resistances();
        p.aligning_moment_in_yaw = false;
        for v in [10.0, 20.0, 30.0] {
            let (er, eb) = check(&p, v, 0.0);
            assert!(
                er.abs() < 0.02,
                "{} v={v}: yaw-rate gain off by {er}",
                p.name
            );
            assert!(
                eb.abs() < 0.02,
                "{} v={v}: sideslip gain off by {eb}",
                p.name
            );
        }
    }
}

/// With the aligning moments acting on the body (the default plant), the
/// steady state matches the bicycle model whose lateral forces act at the
/// pneumatic trail t_p = a/3 behind each axle.
#[test]
fn aligning_moment_acts_as_pneumatic_trail() {
    let p = presets::fwia_ch7().without_resistances();
    let trail = p.tyre_front.half_contact_length / 3.0;
    for v in [10.0, 20.0] {
        let (er, eb) = check(&p, v, trail);
        assert!(er.abs() < 0.03 && eb.abs() < 0.03, "v={v}: {er} {eb}");
    }
}

/// V-11: `K_us = (δ − L r/v)/a_y` from the simulated steady states (the
/// definition δ = L/R + K_us a_y with 1/R = r/v) equals the designed K·L
/// within 5 %, with the right sign, for an understeering and a nearly
/// neutral vehicle.
#[test]
fn understeer_gradient_sign_and_magnitude() {
    for mut p in [presets::fwia_ch7(), presets::car_ch6()] {
        p = p.without_resistances();
        p.aligning_moment_in_yaw = false;
        let designed = p.understeer_gradient();
        let mut estimates = Vec::new();
        for v in [15.0, 25.0] {
            let (r, _, ay, delta) = steady_step(&p, v);
            assert!(ay.abs() < 0.2 * 9.81);
            estimates.push((delta - p.wheelbase() * r / v) / ay);
        }
        let k = estimates.iter().sum::<f64>() / estimates.len() as f64;
        println!(
            "{}: K_us simulated {k:.4e} rad/(m/s²), designed {designed:.4e}",
            p.name
        );
        assert!(k > 0.0);
        assert!(
            (k / designed - 1.0).abs() < 0.05,
            "{}: {k} vs {designed}",
            p.name
        );
    }
}

/// Complex numbers, just enough for 2×2 transfer functions.
#[derive(Clone, Copy)]
struct C(f64, f64);
impl std::ops::Add for C {
    type Output = C;
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
}
impl std::ops::Sub for C {
    type Output = C;
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
}
impl std::ops::Mul for C {
    type Output = C;
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
}
impl std::ops::Div for C {
    type Output = C;
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
}
fn re(x: f64) -> C {
    C(x, 0.0)
}

/// Yaw-rate response r/δ(jω) of the bicycle model whose axle slips lag by
/// the relaxation time τ = σ_α/v (`F_i = C_i α_i/(1 + jωτ)`; τ = 0 is the plain
/// 2-DOF model). Solves `m v (jω β + r) = F_f + F_r`, `I_z jω r = l_f F_f − l_r F_r`.
fn bicycle_yaw_response(p: &VehicleParams, v: f64, w: f64, tau: f64) -> C {
    let s = C(0.0, w);
    let lag = re(1.0) / (re(1.0) + s * re(tau));
    let (cf, cr) = (re(p.cf()) * lag, re(p.cr()) * lag);
    let (m, iz, lf, lr) = (re(p.m), re(p.iz), re(p.lf), re(p.lr));
    let vv = re(v);
    // Unknowns (β, r) for δ = 1:
    // (m v s + cf + cr) β + (m v + (cf lf − cr lr)/v) r = cf
    // (cf lf − cr lr) β + (iz s + (cf lf² + cr lr²)/v) r = cf lf
    let a11 = m * vv * s + cf + cr;
    let a12 = m * vv + (cf * lf - cr * lr) / vv;
    let a21 = cf * lf - cr * lr;
    let a22 = iz * s + (cf * lf * lf + cr * lr * lr) / vv;
    let (b1, b2) = (cf, cf * lf);
    (a11 * b2 - a21 * b1) / (a11 * a22 - a12 * a21)
}

/// V-12: sinusoidal steering of 0.005 rad at 20 m/s. Gain against the plain
/// bicycle transfer function within 5 % and phase within 5° up to 0.5 Hz
/// (1 Hz fails by 0.8°: the relaxation lag ω σ_α/v is 5.4° there);
/// against the bicycle with the relaxation lag the phase agrees within 1°
/// at every frequency, so the residual is explained.
#[test]
fn frequency_response_matches_bicycle_transfer_function() {
    use lpvev_vehicle::linear::bicycle;
    let mut p = presets::fwia_ch7().without_resistances();
    p.aligning_moment_in_yaw = false;
    let v = 20.0;
    let a = bicycle(&p, v, p.cf(), p.cr());
    let tau = p.tyre_front.sigma_alpha / v;
    for f in [0.2, 0.5, 1.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        // Plain bicycle from its matrices: r/δ = (a21 b1 + (jω − a11) b2)/det(jωI − A).
        let (a11, a12, a21, a22) = (a.a[0][0], a.a[0][1], a.a[1][0], a.a[1][1]);
        let (b1, b2) = (a.b[0][0], a.b[1][0]);
        let g = C(a21 * b1 - a11 * b2, w * b2) / C(a11 * a22 - w * w - a12 * a21, -w * (a11 + a22));
        let (gain, phase) = (g.0.hypot(g.1), g.1.atan2(g.0));
        let plain = bicycle_yaw_response(&p, v, w, 0.0);
        assert!((plain.0 - g.0).abs() < 1e-9 && (plain.1 - g.1).abs() < 1e-9);
        let lagged = bicycle_yaw_response(&p, v, w, tau);
        let phase_lagged = lagged.1.atan2(lagged.0);

        let settle = 4.0;
        let duration = settle + (4.0 * f).ceil().max(2.0) / f;
        let mut driver = ManoeuvreDriver::new(Manoeuvre::step_steer(v, 0.0, 1.0, 1.0, duration));
        let mut plant = Plant::new(p.clone(), H, driver.initial_state(&p)).unwrap();
        let (mut ss, mut sc, mut cc, mut rs, mut rc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 0..(duration / H).round() as usize {
            let t = k as f64 * H;
            let mut u = driver.input(&p, t, plant.state(), H);
            u.delta_cmd = 0.005 * (w * t).sin();
            plant.step(&u).unwrap();
            let t1 = plant.time();
            if t1 > settle {
                // δ is applied at the step start, so it leads the logged r by h.
                let (s, c) = (w * t).sin_cos();
                let r = plant.state().r();
                ss += s * s;
                sc += s * c;
                cc += c * c;
                rs += r * s;
                rc += r * c;
            }
        }
        // Least squares r ≈ α sin + β cos over whole periods.
        let det = ss * cc - sc * sc;
        let alpha = (rs * cc - rc * sc) / det;
        let beta = (rc * ss - rs * sc) / det;
        let sim_gain = alpha.hypot(beta) / 0.005;
        let sim_phase = beta.atan2(alpha);
        let dphase = (sim_phase - phase).to_degrees();
        let dphase_lag = (sim_phase - phase_lagged).to_degrees();
        println!(
            "f = {f} Hz: |r/δ| {sim_gain:.4} vs {gain:.4} ({:+.2} %), phase {:.2}° vs {:.2}° ({dphase:+.2}°), vs relaxed bicycle {dphase_lag:+.2}°",
            100.0 * (sim_gain / gain - 1.0),
            sim_phase.to_degrees(),
            phase.to_degrees()
        );
        assert!((sim_gain / gain - 1.0).abs() < 0.05);
        if f <= 0.5 {
            assert!(dphase.abs() < 5.0);
        }
        assert!(dphase_lag.abs() < 1.0);
    }
}
