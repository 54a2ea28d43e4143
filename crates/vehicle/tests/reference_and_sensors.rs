//! Checks against outside numbers and of the remaining models: the
//! CommonRoad vehicle-2 preset against the CommonRoad multi-body model's
//! published step-steer response (V-20, docs/theory/simulator.md#validation), hard braking through
//! the
//! speed profile down to a stop, the motor-gain model, the sensor models
//! (GPS rate and latency, encoder quantisation, accelerometer bias, gyro
//! noise, wheel-speed v_x and the chapter-2 uniform factor), and an
//! open-loop path test with the preview driver.

use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::{Manoeuvre, OptimalPreview, PreviewDriver, SpeedProfile};
use lpvev_vehicle::params::G;
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleState};

const H: f64 = 1e-3;

/// V-20 step steer: steer rate 0.2 rad/s for 0.1 s (δ = 0.02 rad), no
/// torque, 20 m/s; at t = 3 s the CommonRoad multi-body model (3.0.2,
/// symmetric variant: r = 0.15151 rad/s, v_x = 19.884 m/s, X = 58.115 m,
/// Y = 11.981 m; default variant r = 0.15704) within the tolerances of V-20:
/// r within 5 %, v_x within 0.5 %, position within 2 % of the distance.
#[test]
fn commonroad_vehicle2_step_steer_matches_the_multibody_reference() {
    let p = presets::cr_vehicle2();
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(20.0, p.re)).unwrap();
    let mut u = PlantInput::coast(1.0);
    for _ in 0..3000 {
        u.delta_cmd = (0.2 * plant.time()).min(0.02);
        plant.step(&u).unwrap();
    }
    let s = plant.state();
    let (r, vx, x, y) = (s.r(), s.vx(), s.x(), s.y());
    println!(
        "cr_vehicle2 step steer at 3 s: r {r:.5} rad/s, vx {vx:.3} m/s, X {x:.3} m, Y {y:.3} m"
    );
    assert!((r / 0.15151 - 1.0).abs() < 0.05 && (r / 0.15704 - 1.0).abs() < 0.05);
    assert!((vx / 19.884 - 1.0).abs() < 0.005);
    let dist = 58.115f64.hypot(11.981);
    assert!((x - 58.115).hypot(y - 11.981) < 0.02 * dist);
}

/// Hard braking through `SpeedProfile::Brake` from 25 m/s on the chapter-5
/// car: below the friction limit (600 N·m per wheel) the deceleration is
/// `(Σ T_b / R_e + f_r m g + ½ ρ C_dA v²)/(m + 4 I_w/R_e²)` within 2 %; at
/// the brakes' limits (2000/1000 N·m) on μ = 0.8 the wheels lock and the
/// deceleration stays below μ g (+2 %) above v_low and above 0.6 μ g (sliding
/// friction of the Magic Formula at κ = −1); both runs stop without NaN
/// and stay stopped.
#[test]
fn hard_braking_decelerates_as_predicted_and_stops() {
    let p = presets::car_ch5();
    for (torque, mu) in [(600.0, 1.0), (5000.0, 0.8)] {
        let mut m = Manoeuvre::step_steer(25.0, 0.0, 1.0, mu, 10.0);
        m.speed = SpeedProfile::Brake { t0: 1.0, torque };
        let mut sim = Simulation::new(p.clone(), m, H).unwrap();
        sim.run().unwrap();
        let tr = sim.trace();
        let (t, vx, ax) = (
            tr.column("t_s").unwrap(),
            tr.column("vx_mps").unwrap(),
            tr.column("ax_mps2").unwrap(),
        );
        assert!(vx.iter().chain(&ax).all(|v| v.is_finite()));
        assert!(
            sim.plant().is_stopped(),
            "not stopped: {}",
            vx.last().unwrap()
        );
        assert!(vx.iter().all(|&v| v > -1e-3));
        // A window after the brake lag with the car still fast.
        let k = (0..t.len()).find(|&k| t[k] >= 1.5).unwrap();
        let v = vx[k];
        let tb: f64 = (0..4).map(|i| torque.min(p.brake_max(i))).sum();
        // The brakes also decelerate the four wheels: m_eff = m + 4 I_w/R_e².
        let m_eff = p.m + 4.0 * p.iw / (p.re * p.re);
        let predicted = (tb / p.re + p.fr * p.m * G + 0.5 * p.rho_air * p.cd_a * v * v) / m_eff;
        let decel = -ax[k];
        println!("brake {torque} N·m on μ {mu}: deceleration {decel:.3} m/s², predicted {predicted:.3}, μg {:.3}", mu * G);
        if predicted < 0.8 * mu * G {
            assert!((decel / predicted - 1.0).abs() < 0.02);
        } else {
            // Above v_low only: below it the R-09 slip damping (not
            // friction-limited, as specified) adds a short spike at the stop.
            let v_low = p.low_speed.v_low;
            assert!((0..t.len()).all(|k| vx[k] < v_low || -ax[k] <= 1.02 * mu * G));
            assert!(decel > 0.6 * mu * G);
        }
    }
}

/// Sensor models against their settings: GPS at 10 Hz (the value changes
/// only on its grid) and 50 ms late; hand-wheel encoder multiples of 0.1°;
/// accelerometer mean error = bias 0.02 m/s², noise σ 0.05; gyro σ 0.003.
#[test]
fn sensors_follow_their_settings() {
    let p = presets::egv_ch2();
    let m = Manoeuvre::step_steer(8.0, 0.05, 0.05, 1.0, 20.0);
    let cfg = SensorConfig::default();
    let mut sim = Simulation::new(p.clone(), m, H)
        .unwrap()
        .with_sensors(cfg.clone())
        .with_log_rate(None);
    sim.run().unwrap();
    let tr = sim.trace();
    let c = |n: &str| tr.column(n).unwrap();
    let (t, vx, vx_gps, delta, dsw_m, ax, ax_m, r, r_m) = (
        c("t_s"),
        c("vx_mps"),
        c("vx_gps_mps"),
        c("delta_rad"),
        c("delta_sw_meas_rad"),
        c("ax_mps2"),
        c("ax_meas_mps2"),
        c("r_radps"),
        c("r_meas_radps"),
    );
    // GPS: changes at most once per 0.1 s.
    let changes: Vec<f64> = (1..t.len())
        .filter(|&k| vx_gps[k] != vx_gps[k - 1])
        .map(|k| t[k])
        .collect();
    assert!(changes.len() > 150);
    assert!(changes.windows(2).all(|w| w[1] - w[0] > 0.1 - 1.5 * H));
    // Latency: the GPS speed matches the truth 50 ms earlier better than now
    // while the car accelerates (speed controller ramp-up after the steer).
    let lag_err = |lag: usize| {
        (1000..t.len())
            .map(|k| (vx_gps[k] - vx[k - lag]).powi(2))
            .sum::<f64>()
    };
    assert!(lag_err(50) < lag_err(0) || (lag_err(0) - lag_err(50)).abs() < 1e-9);
    // Encoder: multiples of the quantum, within half a quantum of i_s δ at
    // the sampling instant (the start of the step, i.e. the previous row).
    let q = cfg.encoder_quantum;
    for k in 1..t.len() {
        let n = dsw_m[k] / q;
        assert!((n - n.round()).abs() < 1e-6);
        let truth = p.steering_ratio * delta[k - 1];
        assert!(
            (dsw_m[k] - truth).abs() <= 0.5 * q + 1e-9,
            "{k}: {} vs {truth}",
            dsw_m[k]
        );
    }
    // Accelerometer bias and noise.
    let e: Vec<f64> = (0..t.len()).map(|k| ax_m[k] - ax[k]).collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    let sd = (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / e.len() as f64).sqrt();
    assert!((mean - cfg.accel_bias).abs() < 0.005, "{mean}");
    assert!((sd / cfg.accel_sigma - 1.0).abs() < 0.05, "{sd}");
    // Gyro: noise about the slowly walking bias (differences remove the bias).
    let d: Vec<f64> = (1..t.len())
        .map(|k| (r_m[k] - r[k]) - (r_m[k - 1] - r[k - 1]))
        .collect();
    let sd_d = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
    assert!(
        (sd_d / (2f64.sqrt() * cfg.gyro.sigma) - 1.0).abs() < 0.05,
        "{sd_d}"
    );
}

/// Chapter-7 motor-gain model `T = k u` with the first-order lag: with
/// k = 2.5 a command u = 40 settles at T = 100 N·m, reaching 1 − e⁻¹ of it
/// after one time constant τ_m.
#[test]
fn motor_gain_and_lag() {
    let mut p = presets::fwia_ch7().without_resistances();
    p.motor.gain = 2.5;
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(10.0, p.re)).unwrap();
    let mut u = PlantInput::coast(1.0);
    u.t_cmd = [40.0; 4];
    let n_tau = (p.motor.tau / H).round() as usize;
    for _ in 0..n_tau {
        plant.step(&u).unwrap();
    }
    let at_tau = plant.state().tm(0);
    for _ in 0..20 * n_tau {
        plant.step(&u).unwrap();
    }
    let settled = plant.state().tm(0);
    println!("motor torque after τ {at_tau:.3} N·m, settled {settled:.4} N·m");
    assert!((settled - 100.0).abs() < 1e-3);
    assert!((at_tau / 100.0 - (1.0 - (-1.0f64).exp())).abs() < 2e-3);
}

/// Speed sensors: v̂_x from the wheel speeds over-reads while driving hard and
/// under-reads while braking (the slip-induced error of chapters 2–4), and
/// the chapter-2 uniform factor `v̂_x = v_x(1 + u)` stays within ±5 %, is
/// held for 0.1 s, and has the moments of U[−0.05, 0.05].
#[test]
fn speed_sensors_slip_error_and_uniform_factor() {
    let p = presets::egv_ch2();
    let mut ideal = SensorConfig::ideal();
    ideal.vx_factor_half_width = 0.05;
    let run = |speed: SpeedProfile| {
        let mut m = Manoeuvre::step_steer(8.0, 0.0, 1.0, 1.0, 6.0);
        m.speed = speed;
        let mut sim = Simulation::new(p.clone(), m, H)
            .unwrap()
            .with_sensors(ideal.clone())
            .with_log_rate(None);
        sim.run().unwrap();
        let tr = sim.trace();
        (
            tr.column("t_s").unwrap(),
            tr.column("vx_mps").unwrap(),
            tr.column("vx_wheel_mps").unwrap(),
            tr.column("vx_factor_mps").unwrap(),
        )
    };
    let (t, vx, vw, _) = run(SpeedProfile::Torque(4.0 * 140.0));
    let k = t.iter().position(|&x| x >= 3.0).unwrap();
    assert!(vw[k] > vx[k] * 1.001, "driving: {} vs {}", vw[k], vx[k]);
    let (t, vx, vw, vf) = run(SpeedProfile::Brake {
        t0: 1.0,
        torque: 300.0,
    });
    let k = t.iter().position(|&x| x >= 2.0).unwrap();
    assert!(vw[k] < vx[k] * 0.999, "braking: {} vs {}", vw[k], vx[k]);
    // The sensors sample at the start of a step, i.e. the truth of the
    // previous logged row.
    let u: Vec<f64> = (1..t.len())
        .filter(|&k| vx[k - 1] > 0.5)
        .map(|k| vf[k] / vx[k - 1] - 1.0)
        .collect();
    assert!(u.len() > 1000);
    assert!(u.iter().all(|x| x.abs() <= 0.05 + 1e-9));
    let (t2, vx2, _, vf2) = run(SpeedProfile::Constant(8.0));
    let t2 = &t2[1..];
    let u2: Vec<f64> = (1..vx2.len()).map(|k| vf2[k] / vx2[k - 1] - 1.0).collect();
    // Held: at most one change per 0.1 s.
    let changes: Vec<f64> = (1..u2.len())
        .filter(|&k| (u2[k] - u2[k - 1]).abs() > 1e-9)
        .map(|k| t2[k])
        .collect();
    assert!(changes.windows(2).all(|w| w[1] - w[0] > 0.1 - 1.5 * H));
    let draws: Vec<f64> = changes
        .iter()
        .map(|&tc| u2[t2.iter().position(|&x| x >= tc).unwrap()])
        .collect();
    let n = draws.len() as f64;
    let mean = draws.iter().sum::<f64>() / n;
    let var = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    println!(
        "uniform factor: {n} draws, mean {mean:.4}, var {var:.3e} (U: 0, {:.3e})",
        0.1f64.powi(2) / 12.0
    );
    assert!(n >= 50.0 && mean.abs() < 0.012);
    assert!((var / (0.1f64.powi(2) / 12.0) - 1.0).abs() < 0.35);
}

/// Open-loop path test (chapter 6): MacAdam's optimal preview driver follows
/// the curvature-defined single lane change `κ(s) = 2πY/L² sin(2π(s − s0)/L)`
/// (Y = 3.5 m, L = 100 m) at 25 m/s on μ = 0.2: the car ends 3.5 m to the
/// left (the path's closed-form offset) with a tracking error below 5 cm
/// (measured 2.3 cm). The default pure-pursuit driver overshoots here
/// (max |e| 5.6 m: on μ = 0.2 its look-ahead geometry saturates the tyres).
#[test]
fn path_following_single_lane_change() {
    let p = presets::car_ch6();
    let m = Manoeuvre::single_lane_change_path(3.5, 100.0, 50.0, 25.0, 0.2).unwrap();
    let mut sim = Simulation::new(p, m, H).unwrap();
    sim.driver_mut().preview = PreviewDriver::optimal_preview(OptimalPreview::default());
    let s = sim.run().unwrap();
    let tr = sim.trace();
    let (x, y) = (tr.column("x_m").unwrap(), tr.column("y_m").unwrap());
    let k = x.iter().position(|&v| v >= 180.0).unwrap();
    println!(
        "path SLC: max |e| {:.3} m, y at x = 180 m {:.3} m, max |a_y| {:.2}",
        s.max_abs_lateral_error, y[k], s.max_abs_ay
    );
    assert!(s.max_abs_lateral_error < 0.05);
    assert!((y[k] - 3.5).abs() < 0.05);
    assert!(s.max_abs_ay < 0.2 * G);
}

/// Wheel-speed v̂_x of the book's car (docs/theory/simulator.md#wheel-speed-vx)
/// in a steady left turn on the roll/pitch EGV: a real tyre whose rolling
/// radius falls with the load, `R_i = R_e − (F_z,i − F_z0,i)/(3 k_t)`, turns
/// at `ω_i R_e/R_i`, and the conversion radius is 2 % large. Expected from
/// the logged wheel speeds and loads of the plant; the load term must be
/// material (the outer wheels carry ≈ 0.3 kN more) and the total error
/// persistent (no zero-mean noise: ideal sensors otherwise).
#[test]
fn wheel_speed_vx_has_the_radius_errors_of_a_loaded_tyre() {
    let p = presets::egv_ch2_rp();
    let kt = p.suspension.as_ref().unwrap().tyre_vertical_stiffness;
    let sensors = SensorConfig::ideal().with_wheel_speed_errors(kt);
    assert!((sensors.wheel_radius_per_load + 1.0 / (3.0 * 150e3)).abs() < 1e-15);
    let m = Manoeuvre::step_steer(8.0, 0.06, 1.0, 0.5, 6.0);
    let mut sim = Simulation::new(p.clone(), m, H)
        .unwrap()
        .with_sensors(sensors)
        .with_log_rate(None);
    sim.run().unwrap();
    let tr = sim.trace();
    let col = |c: &str| tr.column(c).unwrap();
    let (t, vx, vw) = (col("t_s"), col("vx_mps"), col("vx_wheel_mps"));
    let wheels = ["fl", "fr", "rl", "rr"];
    let omega: Vec<Vec<f64>> = wheels
        .iter()
        .map(|w| col(&format!("omega_{w}_radps")))
        .collect();
    let fz: Vec<Vec<f64>> = wheels.iter().map(|w| col(&format!("fz_{w}_n"))).collect();
    let fz0 = [p.fz_static_front(), p.fz_static_rear()];
    let k = t.iter().position(|&x| x >= 5.5).unwrap();
    // The sensor samples the state at the start of the step: the previous row.
    let (mut with_load, mut without) = (0.0, 0.0);
    for i in 0..4 {
        let radius = p.re - (fz[i][k - 1] - fz0[i / 2]) / (3.0 * kt);
        with_load += 0.25 * 1.02 * omega[i][k - 1] * p.re * p.re / radius;
        without += 0.25 * 1.02 * omega[i][k - 1] * p.re;
    }
    println!(
        "turn: vx {:.4}, v̂x {:.4}, expected {with_load:.4} (without the load term {without:.4}); right-left front load {:.0} N",
        vx[k - 1], vw[k], fz[1][k - 1] - fz[0][k - 1]
    );
    assert!((vw[k] - with_load).abs() < 1e-9 * with_load);
    assert!(
        fz[1][k - 1] - fz[0][k - 1] > 200.0,
        "a left turn loads the right wheels"
    );
    assert!((with_load - without).abs() > 1e-5 * without);
    // Persistent over-reading by about the radius error.
    assert!(vw[k] / vx[k - 1] - 1.0 > 0.015);
}
