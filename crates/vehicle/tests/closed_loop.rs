//! Closed-loop runs through [`Simulation`]: reproducibility, the networked
//! channel in the loop, a yaw controller through the `Controller` trait,
//! the ISO 3888-2 lane change with the preview driver, the constant-radius
//! understeer test, random steering, and the CSV output.

use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::linear::bicycle_steady_state;
use lpvev_vehicle::manoeuvre::{IsoDoubleLaneChange, Manoeuvre, RandomSteerConfig, Steering};
use lpvev_vehicle::network::{ChannelConfig, DelayModel, DropoutModel};
use lpvev_vehicle::params::G;
use lpvev_vehicle::sensors::{Measurement, SensorConfig};
use lpvev_vehicle::{presets, VehicleParams};

const H: f64 = 1e-3;

/// Same seeds, same trace; another sensor seed changes the measurements but
/// not the truth (open loop), so noise streams never leak into the plant.
#[test]
fn seeded_runs_are_reproducible() {
    let p = presets::egv_ch2();
    let cfg = RandomSteerConfig {
        duration: 20.0,
        seed: 3,
        ..Default::default()
    };
    let run = |seed: u64| {
        let m = Manoeuvre::random_steer(&cfg, 8.0, 1.0).unwrap();
        let mut sim = Simulation::new(p.clone(), m, H)
            .unwrap()
            .with_sensors(SensorConfig {
                seed,
                ..Default::default()
            })
            .with_sensor_channel(ChannelConfig::default())
            .unwrap();
        sim.run().unwrap();
        sim.trace().clone()
    };
    let (a, b, c) = (run(1), run(1), run(2));
    assert_eq!(a, b);
    assert_eq!(a.column("r_radps"), c.column("r_radps"));
    assert_ne!(a.column("r_meas_radps"), c.column("r_meas_radps"));
}

/// Yaw-rate tracking by differential wheel torque: `M_z = K (r_ref − r_m)`,
/// `r_ref` the bicycle gain times δ limited to μg/v_x, split as
/// `T = M_z R_e/(4 l_s)` (+ on the right wheels). It records the data age it saw.
struct YawController {
    p: VehicleParams,
    mu: f64,
    gain: f64,
    max_age: f64,
}

impl Controller for YawController {
    fn period(&self) -> f64 {
        2.5e-3
    }
    fn update(&mut self, _t: f64, y: &Measurement, age: f64) -> ControlOutput {
        self.max_age = self.max_age.max(age);
        let vx = y.truth.vx.max(1.0);
        let ss = bicycle_steady_state(&self.p, vx, self.p.cf(), self.p.cr());
        let limit = self.mu * G / vx;
        let r_ref = (ss.yaw_rate_gain * y.truth.delta).clamp(-limit, limit);
        let mz = self.gain * (r_ref - y.r);
        let t = mz * self.p.re / (4.0 * 0.5 * self.p.tf);
        ControlOutput {
            motor: [-t, t, -t, t],
            ..Default::default()
        }
    }
    fn log_columns(&self) -> Vec<String> {
        vec!["max_age_s".into()]
    }
    fn log_values(&self, out: &mut Vec<f64>) {
        out.push(self.max_age);
    }
}

/// The μ = 0.2 step steer that spins the uncontrolled car is held below
/// 0.15 rad of sideslip by a yaw controller stepped through the chapter-6
/// channel (30 ms delay, 10 % dropouts, N_max = 4); the data age it sees
/// never exceeds τ_hi + (N_max + 1) h_s (+ one plant step of sampling phase).
#[test]
fn yaw_controller_through_the_channel_prevents_the_spin() {
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let m = Manoeuvre::step_steer(20.0, 0.1, 0.5, 0.2, 6.0);
    let mut open = Simulation::new(p.clone(), m.clone(), H).unwrap();
    let uncontrolled = open.run().unwrap();
    let ch = ChannelConfig::default();
    let bound = ch.age_bound() + H;
    let mut sim = Simulation::new(p.clone(), m, H)
        .unwrap()
        .with_sensor_channel(ch)
        .unwrap()
        .with_controller(Box::new(YawController {
            p: p.clone(),
            mu: 0.2,
            gain: 4000.0,
            max_age: 0.0,
        }));
    let controlled = sim.run().unwrap();
    let ages = sim.trace().column("net_age_s").unwrap();
    let max_age = ages.iter().cloned().fold(0.0, f64::max);
    let stats = sim.sensor_channel().unwrap().stats().clone();
    println!(
        "max |beta|: uncontrolled {:.3} rad, controlled {:.3} rad; max data age {:.4} s (bound {:.4}); dropout rate {:.3}, max consecutive {}",
        uncontrolled.max_abs_beta, controlled.max_abs_beta, max_age, bound, stats.dropout_rate(), stats.max_consecutive_drops
    );
    assert!(uncontrolled.max_abs_beta > 0.5);
    assert!(controlled.max_abs_beta < 0.15);
    assert!(max_age <= bound + 1e-9 && max_age >= 0.030);
    assert!(stats.max_consecutive_drops <= 4);
}

/// ISO 3888-2 at 50 km/h on a dry road: the pure-pursuit driver of
/// docs/theory/simulator.md#manoeuvres on
/// the lane-centre path keeps every body corner of the EGV inside the cone
/// lanes (checked from the logged poses at 100 Hz). It fails from about
/// 60 km/h; the planned path with the optimal preview driver (next test)
/// passes 60 km/h, and 80 km/h is beyond μ = 1 for any driver (see the
/// `iso3888` module docs).
#[test]
fn iso_double_lane_change_is_passed() {
    let p = presets::egv_ch2();
    let v = 50.0 / 3.6;
    let m = Manoeuvre::iso_double_lane_change(&p, v, 1.0).unwrap();
    let mut sim = Simulation::new(p.clone(), m, H).unwrap();
    let s = sim.run().unwrap();
    let layout = IsoDoubleLaneChange {
        width: p.width,
        x0: 30.0,
    };
    let tr = sim.trace();
    let (x, y, psi) = (
        tr.column("x_m").unwrap(),
        tr.column("y_m").unwrap(),
        tr.column("psi_rad").unwrap(),
    );
    let length = p.wheelbase() + 1.6;
    let ok = (0..x.len()).all(|k| layout.inside_lanes(length, (x[k], y[k], psi[k])));
    println!(
        "ISO 3888-2 at {v:.1} m/s: max |e| {:.3} m, max |a_y| {:.2} m/s², exit speed {:.2} m/s",
        s.max_abs_lateral_error, s.max_abs_ay, s.final_vx
    );
    assert!(ok, "a corner crossed a cone line");
    assert!(s.max_abs_ay > 3.0, "the lane change must actually happen");
}

/// V-11 by the docs/theory/simulator.md#manoeuvres procedure: 100 m circle, speed ramped at 0.01
/// m/s²,
/// linear fit of `δ − L/R` against a_y gives K_us = K L within 5 %. The
/// driven curvature `1/R = r/v_x` is taken from the motion, because the
/// pure-pursuit driver cuts the circle more as the speed grows.
///
/// The fit is limited to 0.2 ≤ a_y ≤ 0.7 m/s² (V-11 says up to 0.2 g): in a
/// steady turn the body-frame CG acceleration has the longitudinal part
/// `a_x = −r v_y`, whose pitch transfer `m h a_x/L` moves axle stiffness
/// from front to rear (load-linear tyres). The bicycle model lacks this
/// second-order term; for the nearly neutral, soft-tyred chapter-7 car it
/// raises the secant K_us by 5 % at 1.7 m/s² and 22 % at 3.3 m/s²
/// (measured with steady step steers at 15 m/s). The ramp adds pitch
/// transfer of its own: +0.8 % at 0.01 m/s², +3.9 % at 0.05, +58 % at 0.5.
#[test]
fn constant_radius_understeer_gradient() {
    let mut p = presets::fwia_ch7().without_resistances();
    p.aligning_moment_in_yaw = false;
    let m = Manoeuvre::constant_radius(100.0, 4.0, 9.0, 0.01, 1.0).unwrap();
    let mut sim = Simulation::new(p.clone(), m, H).unwrap();
    sim.run().unwrap();
    let tr = sim.trace();
    let col = |n: &str| tr.column(n).unwrap();
    let (t, d, ay, r, vx) = (
        col("t_s"),
        col("delta_rad"),
        col("ay_mps2"),
        col("r_radps"),
        col("vx_mps"),
    );
    let l = p.wheelbase();
    let pts: Vec<(f64, f64)> = (0..t.len())
        .filter(|&k| t[k] > 6.0 && ay[k] > 0.2 && ay[k] < 0.7)
        .map(|k| (ay[k], d[k] - l * r[k] / vx[k]))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let designed = p.understeer_gradient();
    println!("constant radius: K_us fitted {slope:.4e}, designed {designed:.4e} rad/(m/s²) from {} points", pts.len());
    assert!(pts.len() > 200);
    assert!((slope / designed - 1.0).abs() < 0.05);
}

/// Chapters 2–4 plausibility: band-limited random steering on the EGV at
/// 10 m/s keeps |β| < 0.15 rad and the yaw rate under the friction bound
/// `r ≈ a_y/v ≤ μ g/v` (+5 %), with no NaN and a finite CSV.
#[test]
fn random_steering_run_and_csv() {
    let p = presets::egv_ch2();
    let cfg = RandomSteerConfig {
        duration: 60.0,
        ..Default::default()
    };
    let m = Manoeuvre::random_steer(&cfg, 10.0, 1.0).unwrap();
    let mut sim = Simulation::new(p, m, H).unwrap();
    let s = sim.run().unwrap();
    let r = sim.trace().column("r_radps").unwrap();
    let rmax = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    println!(
        "random steer: max |beta| {:.3} rad, max |r| {:.3} rad/s",
        s.max_abs_beta, rmax
    );
    assert!(s.max_abs_beta < 0.15 && rmax < 1.05 * G / 10.0 && rmax > 0.1);
    let dir = std::env::temp_dir().join(format!("lpvev-vehicle-test-{}", std::process::id()));
    sim.write_outputs(&dir, "random_steer").unwrap();
    let text = std::fs::read_to_string(dir.join("random_steer.csv")).unwrap();
    let meta = std::fs::read_to_string(dir.join("random_steer.json")).unwrap();
    assert!(
        meta.contains("\"preset\"") && meta.contains("egv_ch2") && meta.contains("\"derived\"")
    );
    assert!(std::fs::read_to_string(dir.join("random_steer_events.csv"))
        .unwrap()
        .starts_with("t_s,event,detail"));
    std::fs::remove_dir_all(&dir).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,x_m,y_m,psi_rad,vx_mps"));
    assert_eq!(lines.count(), 6000);
}

/// A constant delay and a harsh loss rate reach, but never exceed, the exact
/// age bound τ + (N_max + 1) h_s with h_s a multiple of the plant step.
#[test]
fn channel_age_reaches_the_strict_bound() {
    let p = presets::car_ch6();
    let ch = ChannelConfig {
        period: 2.0e-3,
        delay: DelayModel::Constant(0.030),
        dropout: DropoutModel::Bernoulli {
            p: 0.6,
            max_consecutive: 4,
        },
        seed: 5,
    };
    let bound = ch.age_bound();
    let m = Manoeuvre::step_steer(25.0, 0.0, 1.0, 1.0, 20.0);
    let mut sim = Simulation::new(p, m, H)
        .unwrap()
        .with_sensor_channel(ch)
        .unwrap()
        .with_log_rate(None);
    sim.run().unwrap();
    let ages = sim.trace().column("net_age_s").unwrap();
    let max = ages.iter().cloned().fold(0.0, f64::max);
    println!("max age {max:.4} s, bound {bound:.4} s");
    assert!(max <= bound + 1e-9);
    assert!(max >= bound - H - 1e-9);
}

/// Chapter-7 scenarios, uncontrolled baseline (docs/theory/ch7.md#scenarios): in S1 the
/// equal brake split overloads the unloaded rear tyres and the car spins
/// (|β| > 1 rad before 4 s; prototype ≈ 3.1 s); in S2 it understeers (β small).
#[test]
fn ch7_uncontrolled_scenarios() {
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let mut s1 = Simulation::new(p.clone(), Manoeuvre::ch7_s1(&p, 20f64.to_radians()), H)
        .unwrap()
        .stop_on_spin(true);
    let r1 = s1.run().unwrap();
    let mut s2 = Simulation::new(p.clone(), Manoeuvre::ch7_s2(&p, 90f64.to_radians()), H).unwrap();
    let r2 = s2.run().unwrap();
    println!(
        "S1: spun out {} at t = {:.2} s; S2: max |beta| {:.3} rad, final vx {:.2} m/s",
        r1.spun_out, r1.t_end, r2.max_abs_beta, r2.final_vx
    );
    assert!(r1.spun_out && r1.t_end < 4.0);
    assert!(r2.max_abs_beta < 0.1);
}

/// Sine with dwell (FMVSS 126), smoke test: the slowly increasing steer and
/// δ_sw,0.3g fit run, and the sine with dwell at 5 × δ_0.3g gives finite
/// yaw-rate ratios (printed; the book-matched car is not expected to pass).
///
/// Open: the a_y/δ_sw slope of the slow ramp in 0.5–1.5 m/s² is 7.49 m/s²/rad
/// against the bicycle steady-state 9.61 (−22 %) and δ_sw,0.3g is 28.6°
/// against a linear 17.6°, while steady step steers match the bicycle within
/// 1 %. Candidates: the slow yaw response of the soft book tyres at 22 m/s
/// (ramp lag ≈ 0.6 s) not settled in the fit window, and the second-order
/// pitch transfer `m h (−r v_y)/L` near the characteristic speed (28.5 m/s).
#[test]
fn sine_with_dwell_calibration_and_run() {
    use lpvev_vehicle::manoeuvre::delta_sw_at_ay;
    let mut p = presets::fwia_ch7();
    p.aligning_moment_in_yaw = false;
    let m = Manoeuvre::slowly_increasing_steer(&p, 13.5f64.to_radians(), 1.0, 8.0);
    let mut sim = Simulation::new(p.clone(), m, H).unwrap();
    sim.run().unwrap();
    let tr = sim.trace();
    let (dsw, ay) = (
        tr.column("delta_sw_rad").unwrap(),
        tr.column("ay_mps2").unwrap(),
    );
    let (_, slope) = delta_sw_at_ay(&dsw, &ay, (0.5, 1.5), 1.0).unwrap();
    let v = 80.0 / 3.6;
    let predicted = 1.0 / (p.steering_ratio * (p.wheelbase() / (v * v) + p.understeer_gradient()));
    let (d03, _) = delta_sw_at_ay(&dsw, &ay, (0.0, 0.3 * G), 0.3 * G).unwrap();
    println!(
        "a_y/δ_sw slope {slope:.3} (bicycle {predicted:.3}) m/s²/rad; delta_sw(0.3 g) = {:.2}° (linear steady state {:.2}°)",
        d03.to_degrees(),
        (0.3 * G / predicted).to_degrees()
    );
    assert!(slope > 0.0 && d03 > 0.0);

    let swd = Manoeuvre::sine_with_dwell(&p, 5.0 * d03, 1.0);
    let mut sim = Simulation::new(p.clone(), swd, H)
        .unwrap()
        .with_log_rate(None);
    sim.run().unwrap();
    let tr = sim.trace();
    let (t, r) = (tr.column("t_s").unwrap(), tr.column("r_radps").unwrap());
    let cos_t = 1.0 + 0.75 / 0.7 + 0.5 + 0.25 / 0.7;
    let at = |tq: f64| r[t.iter().position(|&x| x >= tq).unwrap()];
    let peak = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let (r1, r175) = (at(cos_t + 1.0).abs() / peak, at(cos_t + 1.75).abs() / peak);
    println!(
        "sine with dwell: yaw ratio 1.0 s after COS {:.3}, 1.75 s after {:.3}",
        r1, r175
    );
    assert!(r1.is_finite() && r175.is_finite() && peak > 0.1);
}

/// Chapter 5, mode D with the steering motor failed: a controller that sees
/// the driver's δ_d (through `Measurement::driver`) steers the car with the
/// front torque difference alone, `ΔF = k_p (δ_d − δ)` on the front motors;
/// δ follows δ_d in the double lane change (RMS error below 45 % of the RMS of
/// δ_d; measured 36 %, the P law leaves the aligning-moment offset) while the
/// speed ramps 25 → 40 m/s. Without the controller δ stays ≈ 0.
#[test]
fn ch5_differential_steering_follows_the_driver() {
    struct SteerByTorque {
        re: f64,
    }
    impl Controller for SteerByTorque {
        fn period(&self) -> f64 {
            1e-3
        }
        fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
            // Kingpin moment r_σ ΔF must beat the aligning moment (≈ (a/3) C_f α).
            let df = 4.0e5 * (y.driver.delta_cmd - y.truth.delta);
            let t = 0.5 * df.clamp(-3000.0, 3000.0) * self.re;
            ControlOutput {
                motor: [-t, t, 0.0, 0.0],
                ..Default::default()
            }
        }
    }
    let p = presets::car_ch5();
    let faults = vec![lpvev_vehicle::plant::ScheduledFault {
        at: 0.0,
        fault: lpvev_vehicle::plant::SteeringFault::CompleteFailure,
    }];
    let run = |controlled: bool| {
        let mut sim = Simulation::new(p.clone(), Manoeuvre::ch5_double_lane_change(1.0), H)
            .unwrap()
            .with_faults(faults.clone());
        if controlled {
            sim = sim.with_controller(Box::new(SteerByTorque { re: p.re }));
        }
        sim.run().unwrap();
        let tr = sim.trace();
        let (d, dc) = (
            tr.column("delta_rad").unwrap(),
            tr.column("delta_cmd_rad").unwrap(),
        );
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let err: Vec<f64> = d.iter().zip(&dc).map(|(a, b)| a - b).collect();
        (
            rms(&err) / rms(&dc),
            rms(&d),
            tr.column("vx_mps").unwrap().last().copied().unwrap(),
        )
    };
    let (e_on, _, v_end) = run(true);
    let (_, d_off, _) = run(false);
    println!("ch5 DLC: relative RMS steer error {e_on:.3} controlled; uncontrolled RMS δ {d_off:.2e} rad; final vx {v_end:.1} m/s");
    assert!(e_on < 0.45);
    assert!(d_off < 1e-3);
    assert!(v_end > 35.0);
}

/// ISO 3888-2 with the planned path and MacAdam's optimal preview driver:
/// every body corner stays inside the lanes at every 1 ms step (the corner
/// check `lane_violation` is independent of the planner's grid) at 60 km/h
/// on μ = 1, where the pure-pursuit driver on the lane-centre path leaves
/// them. The standard's 80 km/h is not passed with μ = 1 tyres (module docs
/// of `iso3888`: about 11 m/s² would be needed).
#[test]
fn iso_double_lane_change_planned_path_and_preview_driver() {
    use lpvev_vehicle::manoeuvre::{OptimalPreview, PreviewDriver};
    let p = presets::egv_ch2();
    let layout = IsoDoubleLaneChange {
        width: p.width,
        x0: 30.0,
    };
    let length = IsoDoubleLaneChange::body_length(&p);
    let worst = |sim: &Simulation| {
        let tr = sim.trace();
        let (x, y, psi) = (
            tr.column("x_m").unwrap(),
            tr.column("y_m").unwrap(),
            tr.column("psi_rad").unwrap(),
        );
        (0..x.len())
            .map(|k| layout.lane_violation(length, p.width, (x[k], y[k], psi[k])))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let v = 60.0 / 3.6;
    let m = Manoeuvre::iso_double_lane_change_planned(&p, v, 1.0, 0.05).unwrap();
    let Steering::FollowPath(path) = &m.steering else {
        panic!("the planned manoeuvre follows a path")
    };
    // The planned path itself keeps the margin (body at the path heading).
    let plan_worst = (0..path.s.len())
        .map(|k| layout.lane_violation(length, p.width, (path.x[k], path.y[k], path.psi[k])))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(plan_worst <= -0.05, "{plan_worst}");
    let mut sim = Simulation::new(p.clone(), m, H)
        .unwrap()
        .with_log_rate(None);
    sim.driver_mut().preview = PreviewDriver::optimal_preview(OptimalPreview::default());
    let s = sim.run().unwrap();
    let preview = worst(&sim);

    let m = Manoeuvre::iso_double_lane_change(&p, v, 1.0).unwrap();
    let mut sim = Simulation::new(p.clone(), m, H)
        .unwrap()
        .with_log_rate(None);
    sim.run().unwrap();
    let pursuit = worst(&sim);

    println!(
        "ISO 3888-2 at 60 km/h: worst corner beyond a lane edge {preview:+.3} m (optimal preview, planned path), \
         {pursuit:+.3} m (pure pursuit, lane centres); max |a_y| {:.2} m/s², exit {:.1} km/h",
        s.max_abs_ay,
        s.final_vx * 3.6,
    );
    assert!(preview <= 0.0, "a corner left the lanes by {preview} m");
    assert!(pursuit > 0.0);
    assert!(s.max_abs_ay > 6.0, "the lane change must actually happen");
}

/// Sine with dwell (FMVSS 126 / UN R140) on the CommonRoad vehicle 2 (the
/// unmodified PC-ADAMS tyres), μ = 1, 80 km/h, pedal released, both initial
/// directions, amplitudes k δ_0.3g with δ_0.3g from the slowly increasing
/// steer of the same car (13.5 °/s, linear fit of a_y against δ_sw):
///
/// * input shape measured from the logged hand-wheel angle (every step):
///   amplitude A, first peak a quarter period (1/(4f) = 0.357 s) after BOS,
///   sign change at 1/(2f), dwell at −A lasting 0.5 s, COS at
///   BOS + 1/f + dwell; the frequency follows as 1/(4 t_peak);
/// * the response as the standard defines it: ψ̇_peak is the first peak of
///   the yaw rate after the steering angle changes sign; the yaw rate 1.0 s
///   and 1.75 s after COS is at most 35 % and 20 % of it for k = 1.5, 3, 4
///   (the yaw motion dies out), and the lateral displacement 1.07 s after BOS
///   exceeds 1.83 m at k = 4;
/// * at k = 5 the uncontrolled car spins (ratio > 0.35 at 1.0 s after COS,
///   |β| > 0.5 rad): without stability control it fails the standard's
///   series, which goes up to 6.5 δ_0.3g — as many cars without ESC did, the
///   reason the standard exists.
#[test]
fn sine_with_dwell_shape_and_stability_criteria() {
    use lpvev_vehicle::manoeuvre::delta_sw_at_ay;
    let p = presets::cr_vehicle2();
    let m = Manoeuvre::slowly_increasing_steer(&p, 13.5f64.to_radians(), 1.0, 6.0);
    let mut sim = Simulation::new(p.clone(), m, H).unwrap();
    sim.run().unwrap();
    let tr = sim.trace();
    let (d03, _) = delta_sw_at_ay(
        &tr.column("delta_sw_rad").unwrap(),
        &tr.column("ay_mps2").unwrap(),
        (0.0, 0.3 * G),
        0.3 * G,
    )
    .unwrap();
    let (f, dwell, bos) = (0.7, 0.5, 1.0);
    for k_amp in [1.5, 3.0, 4.0, 5.0] {
        for sign in [1.0, -1.0] {
            let a = sign * k_amp * d03;
            let mut m = Manoeuvre::sine_with_dwell(&p, a, 1.0);
            m.duration = bos + 1.0 / f + dwell + 2.0;
            let mut sim = Simulation::new(p.clone(), m, H)
                .unwrap()
                .with_log_rate(None);
            let summary = sim.run().unwrap();
            let tr = sim.trace();
            let (t, dsw, r, y) = (
                tr.column("t_s").unwrap(),
                tr.column("delta_sw_rad").unwrap(),
                tr.column("r_radps").unwrap(),
                tr.column("y_m").unwrap(),
            );
            // Input shape.
            let amp = dsw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!((amp / a.abs() - 1.0).abs() < 1e-6, "amplitude {amp} vs {a}");
            let k_peak = (0..t.len())
                .filter(|&k| t[k] < bos + 0.5 / f)
                .max_by(|&i, &j| (dsw[i] * sign).total_cmp(&(dsw[j] * sign)))
                .unwrap();
            let t_peak = t[k_peak] - bos;
            let k_cross = (k_peak..t.len()).find(|&k| dsw[k] * a < 0.0).unwrap();
            let t_cross = t[k_cross] - bos;
            let at_dwell: Vec<f64> = (0..t.len())
                .filter(|&k| (dsw[k] + a).abs() < 1e-9 * a.abs())
                .map(|k| t[k])
                .collect();
            let dwell_measured = at_dwell.last().unwrap() - at_dwell[0];
            let k_cos = (0..t.len()).rev().find(|&k| dsw[k].abs() > 1e-9).unwrap();
            let t_cos = t[k_cos + 1];
            let freq = 0.25 / t_peak;
            assert!((t_peak - 0.25 / f).abs() < 2e-3, "first peak at {t_peak}");
            assert!((t_cross - 0.5 / f).abs() < 2e-3, "sign change at {t_cross}");
            assert!(
                (dwell_measured - dwell).abs() < 2e-3,
                "dwell {dwell_measured}"
            );
            assert!(
                (t_cos - bos - (1.0 / f + dwell)).abs() < 2e-3,
                "COS at {t_cos}"
            );
            assert!((freq / f - 1.0).abs() < 0.01);

            // Response (FMVSS 126 S5.2): ψ̇_peak after the steering sign change.
            let mut k = k_cross;
            while k + 1 < t.len() && (r[k + 1] * -sign) >= (r[k] * -sign) {
                k += 1;
            }
            let r_peak = r[k];
            assert!(r_peak * sign < 0.0 && r_peak.abs() > 0.2, "peak {r_peak}");
            let at = |v: &[f64], tq: f64| v[t.iter().position(|&x| x >= tq).unwrap()];
            let (r1, r175) = (at(&r, t_cos + 1.0) / r_peak, at(&r, t_cos + 1.75) / r_peak);
            let lateral = (at(&y, bos + 1.07) - at(&y, bos)) * sign;
            println!(
                "sine with dwell {k_amp} δ_0.3g = {:+.1}° (δ_0.3g = {:.2}°): ψ̇_peak {r_peak:+.3} rad/s, \
                 ratio 1.0 s after COS {r1:.3}, 1.75 s {r175:.3}, lateral displacement {lateral:.2} m, max |β| {:.3} rad",
                a.to_degrees(),
                d03.to_degrees(),
                summary.max_abs_beta
            );
            if k_amp < 5.0 {
                assert!(r1.abs() <= 0.35 && r175.abs() <= 0.20);
            } else {
                assert!(r1 > 0.35 && summary.max_abs_beta > 0.5);
            }
            if k_amp == 4.0 {
                assert!(lateral >= 1.83);
            }
        }
    }
}
