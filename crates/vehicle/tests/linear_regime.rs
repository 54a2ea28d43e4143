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
