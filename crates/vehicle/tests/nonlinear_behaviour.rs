//! Saturation, consistency and low-speed behaviour of the nonlinear plant,
//! each checked against an independent truth (closed-form ODE solutions,
//! Newton's law with the wheel inertia, the friction limit).

use lpvev_vehicle::manoeuvre::{Manoeuvre, ManoeuvreDriver, SpeedProfile};
use lpvev_vehicle::params::G;
use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleParams, VehicleState};

const H: f64 = 1e-3;

/// Runs a manoeuvre and calls `each` after every step.
fn run(p: &VehicleParams, m: Manoeuvre, mut each: impl FnMut(f64, &Plant)) -> Plant {
    let duration = m.duration;
    let mut driver = ManoeuvreDriver::new(m);
    let mut plant = Plant::new(p.clone(), H, driver.initial_state(p)).unwrap();
    for k in 0..(duration / H).round() as usize {
        let t = k as f64 * H;
        let u = driver.input(p, t, plant.state(), H);
        plant.step(&u).unwrap();
        each(plant.time(), &plant);
    }
    plant
}

/// μ = 0.2, step steer at 20 m/s, uncontrolled: the (book-matched, rear-first
/// saturating) chapter-7 car spins — |β| passes 0.5 rad and keeps growing —
/// while the same input on μ = 1 leaves β small. Throughout, |a_y| ≤ μ g
/// (+2 %) and every tyre stays inside its friction ellipse (+6.5 %, the MF
/// combined-slip overshoot of the coefficient set).
#[test]
fn low_mu_step_steer_spins_within_the_friction_limit() {
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let mut beta = Vec::new();
    let (mut ay_max, mut ellipse_max): (f64, f64) = (0.0, 0.0);
    run(
        &p,
        Manoeuvre::step_steer(20.0, 0.1, 0.5, 0.2, 6.0),
        |t, pl| {
            let o = pl.outputs();
            beta.push((t, o.beta));
            ay_max = ay_max.max(o.ay.abs());
            for w in &o.wheels {
                if w.fz > 100.0 {
                    ellipse_max = ellipse_max.max(w.fx.hypot(w.fy) / (0.2 * w.fz));
                }
            }
        },
    );
    let at = |t: f64| beta.iter().find(|b| b.0 >= t).map(|b| b.1.abs()).unwrap();
    println!("mu=0.2: |beta| at 4 s {:.3}, at 6 s {:.3}; max a_y/(mu g) {:.4}; max tyre |F|/(mu Fz) {:.4}", at(4.0), at(5.99), ay_max / (0.2 * G), ellipse_max);
    assert!(at(5.99) > 0.5 && at(5.99) > at(4.0), "no spin");
    assert!(ay_max <= 1.02 * 0.2 * G, "a_y {ay_max}");
    assert!(ellipse_max <= 1.065, "ellipse {ellipse_max}");

    let mut beta_dry: f64 = 0.0;
    run(
        &p,
        Manoeuvre::step_steer(20.0, 0.01, 0.5, 1.0, 6.0),
        |_, pl| {
            beta_dry = beta_dry.max(pl.outputs().beta.abs());
        },
    );
    assert!(beta_dry < 0.05, "{beta_dry}");
}

/// V-05 coast-down: zero torques from 30 m/s. Truth: `m_eff v̇ = −(f_r m g + ½ρC_dA v²)`
/// with `m_eff = m + 4 I_w/R_e²` (the wheels decelerate too), solved in closed
/// form `v(t) = √(a/b) tan(atan(v0 √(b/a)) − √(ab) t)`. Within 0.5 % over 20 s.
#[test]
fn coast_down_matches_drag_and_rolling_resistance() {
    let p = presets::car_ch6();
    let m_eff = p.m + 4.0 * p.iw / (p.re * p.re);
    let a = p.fr * p.m * G / m_eff;
    let b = 0.5 * p.rho_air * p.cd_a / m_eff;
    let v0 = 30.0;
    let truth = |t: f64| (a / b).sqrt() * ((v0 * (b / a).sqrt()).atan() - (a * b).sqrt() * t).tan();
    let mut m = Manoeuvre::step_steer(v0, 0.0, 1.0, 1.0, 20.0);
    m.speed = SpeedProfile::Coast;
    let mut worst: f64 = 0.0;
    run(&p, m, |t, pl| {
        if t > 1.0 {
            worst = worst.max((pl.state().vx() / truth(t) - 1.0).abs());
        }
    });
    println!(
        "coast-down: worst relative speed error {:.3e} (v(20 s) = {:.3} m/s)",
        worst,
        truth(20.0)
    );
    assert!(worst < 0.005, "{worst}");
    // Without the wheel inertia the truth would be off by ~3 %: the test can tell.
    assert!(4.0 * p.iw / (p.re * p.re) / p.m > 0.02);
}

/// Motor torque T on each wheel, resistances off: `a = 4T/R_e / (m + 4 I_w/R_e²)`
/// (Newton with the wheel inertia), within 1 %.
#[test]
fn motor_torque_gives_the_expected_acceleration() {
    let p = presets::car_ch6().without_resistances();
    let torque = 100.0;
    let expected = 4.0 * torque / p.re / (p.m + 4.0 * p.iw / (p.re * p.re));
    let mut m = Manoeuvre::step_steer(10.0, 0.0, 1.0, 1.0, 3.0);
    m.speed = SpeedProfile::Torque(4.0 * torque);
    let mut v = Vec::new();
    run(&p, m, |t, pl| v.push((t, pl.state().vx())));
    let at = |t: f64| v.iter().find(|s| s.0 >= t).unwrap().1;
    let measured = (at(2.5) - at(0.5)) / 2.0;
    println!("acceleration {measured:.5} m/s² vs {expected:.5}");
    assert!((measured / expected - 1.0).abs() < 0.01);
}

/// Start from standstill, drive, brake to a stop and stay there: no NaN, no
/// reversing, the stopped state is reached and held (R-23, V-02).
#[test]
fn standstill_start_and_stop() {
    let p = presets::egv_ch2();
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(0.0, p.re)).unwrap();
    // At rest with zero torque: no drift at all.
    for _ in 0..(10.0 / H) as usize {
        plant.step(&PlantInput::coast(1.0)).unwrap();
    }
    assert!(
        plant.state().x().abs() < 1e-6,
        "drift {}",
        plant.state().x()
    );
    // Slow drive-away at 100 N·m per wheel: speed rises monotonically (no chatter).
    let mut drive = PlantInput::coast(1.0);
    drive.t_cmd = [100.0; 4];
    let mut last = 0.0;
    for k in 0..(3.0 / H) as usize {
        plant.step(&drive).unwrap();
        let v = plant.state().vx();
        assert!(v >= last - 1e-4, "chatter at step {k}: {v} < {last}");
        last = v;
    }
    assert!(last > 1.0, "{last}");
    // Brake with 200 N·m per wheel until stopped; then it stays stopped.
    let mut brake = PlantInput::coast(1.0);
    brake.t_brk_cmd = [200.0; 4];
    let mut stop_time = None;
    for _ in 0..(10.0 / H) as usize {
        plant.step(&brake).unwrap();
        assert!(plant.state().first_non_finite().is_none());
        if plant.is_stopped() && stop_time.is_none() {
            stop_time = Some(plant.time());
        }
        if let Some(ts) = stop_time {
            if plant.time() > ts + 2.0 {
                assert!(plant.state().vx().abs() < 1e-3);
            }
        }
    }
    assert!(
        stop_time.is_some(),
        "never stopped: vx = {}",
        plant.state().vx()
    );
    assert!(plant.state().vx().abs() < 1e-3);
}

/// V-02: released at 0.5 m/s with 200 N·m of brake per wheel, the car stops
/// and stays stopped (speed below 1 mm/s after 2 s).
#[test]
fn low_speed_brake_release_stops() {
    let p = presets::car_ch5();
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(0.5, p.re)).unwrap();
    let mut brake = PlantInput::coast(1.0);
    brake.t_brk_cmd = [200.0; 4];
    for k in 0..(5.0 / H) as usize {
        plant.step(&brake).unwrap();
        if k as f64 * H > 2.0 {
            assert!(plant.state().vx().abs() < 1e-3, "{}", plant.state().vx());
        }
    }
}

/// V-04: mirrored steering gives mirrored y, r and β (symmetric tyre set).
#[test]
fn mirror_symmetry() {
    let p = presets::car_ch6();
    let trace = |sign: f64| {
        let mut out = Vec::new();
        run(
            &p,
            Manoeuvre::step_steer(20.0, sign * 0.03, 0.3, 0.6, 3.0),
            |_, pl| out.push((pl.state().y(), pl.state().r(), pl.outputs().beta)),
        );
        out
    };
    let (a, b) = (trace(1.0), trace(-1.0));
    for (x, y) in a.iter().zip(&b) {
        assert!((x.0 + y.0).abs() < 1e-9 && (x.1 + y.1).abs() < 1e-9 && (x.2 + y.2).abs() < 1e-9);
    }
}

/// V-06: positive torque on the front-right wheel alone gives F_x2 > 0 and a
/// positive (counter-clockwise) yaw acceleration.
#[test]
fn front_right_torque_yaws_left() {
    let p = presets::fwia_ch7();
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(10.0, p.re)).unwrap();
    let mut u = PlantInput::coast(1.0);
    u.t_cmd[1] = 300.0;
    for _ in 0..200 {
        plant.step(&u).unwrap();
    }
    assert!(plant.outputs().wheels[1].fx > 0.0);
    assert!(plant.state().r() > 0.0);
}

/// V-07: halving the step changes a step-steer response by < 0.5 % RMS.
#[test]
fn step_halving() {
    let p = presets::fwia_ch7();
    let sample = |h: f64| {
        let m = Manoeuvre::step_steer(20.0, 0.03, 0.3, 0.6, 4.0);
        let mut d = ManoeuvreDriver::new(m);
        let mut plant = Plant::new(p.clone(), h, d.initial_state(&p)).unwrap();
        let mut r = Vec::new();
        let per_ms = (1e-3 / h).round() as usize;
        for k in 0..(4.0 / h).round() as usize {
            let u = d.input(&p, k as f64 * h, plant.state(), h);
            plant.step(&u).unwrap();
            if (k + 1) % per_ms == 0 {
                r.push(plant.state().r());
            }
        }
        r
    };
    let (a, b) = (sample(1e-3), sample(5e-4));
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let diff: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
    println!(
        "step halving: rms diff / rms = {:.2e}",
        rms(&diff) / rms(&b)
    );
    assert!(rms(&diff) < 0.005 * rms(&b));
}

/// V-03: in a steady turn Σ F_z = m g and the lateral transfer of each axle is
/// χ m h a_y / t (docs/theory/simulator.md#loads), within 0.5 %.
#[test]
fn load_transfer_in_a_steady_turn() {
    let p = presets::car_ch5();
    let mut p = p;
    p.steering.mode = lpvev_vehicle::params::SteeringMode::Kinematic;
    let plant = run(
        &p,
        Manoeuvre::step_steer(20.0, 0.02, 0.1, 1.0, 6.0),
        |_, _| {},
    );
    let o = plant.outputs();
    let sum: f64 = o.wheels.iter().map(|w| w.fz).sum();
    assert!((sum / (p.m * G) - 1.0).abs() < 1e-12);
    let l = p.wheelbase();
    let front = (o.wheels[1].fz - o.wheels[0].fz) / 2.0;
    let rear = (o.wheels[3].fz - o.wheels[2].fz) / 2.0;
    let ay = o.ay;
    assert!(ay > 1.0);
    assert!((front / (p.lr / l * p.m * p.h_cg * ay / p.tf) - 1.0).abs() < 0.005);
    assert!((rear / (p.lf / l * p.m * p.h_cg * ay / p.tr) - 1.0).abs() < 0.005);
}

/// V-09: `stuck` holds δ exactly; `gain_loss(0.95)` in mode A gives δ/δ_cmd → 0.95;
/// `bias` offsets the angle.
#[test]
fn steering_faults() {
    let p = presets::egv_ch4();
    let mk = |fault| {
        Plant::new(p.clone(), H, VehicleState::straight(8.0, p.re))
            .unwrap()
            .with_faults(vec![ScheduledFault { at: 1.0, fault }])
    };
    let mut u = PlantInput::coast(1.0);
    let mut plant = mk(SteeringFault::Stuck);
    let mut held = None;
    for k in 0..3000 {
        u.delta_cmd = 0.05 * (k as f64 * H * 3.0).sin();
        plant.step(&u).unwrap();
        if plant.time() > 1.0 + 1.5 * H {
            let d = *held.get_or_insert(plant.state().delta());
            assert_eq!(plant.state().delta(), d);
        }
    }
    let mut plant = mk(SteeringFault::GainLoss(0.95));
    u.delta_cmd = 0.04;
    for _ in 0..3000 {
        plant.step(&u).unwrap();
    }
    assert!((plant.state().delta() / 0.04 - 0.95).abs() < 1e-6);
    let mut plant = mk(SteeringFault::Bias(0.01));
    for _ in 0..3000 {
        plant.step(&u).unwrap();
    }
    assert!((plant.state().delta() - 0.05).abs() < 1e-6);
}

/// V-09, chapter 5: mode D with the steering motor failed; a front torque
/// difference steers the car left, and the steady angle balances the kingpin
/// moment r_σ ΔF against the aligning moments (up to the Coulomb friction τ_f).
#[test]
fn differential_steering_kingpin_balance() {
    let p = presets::car_ch5();
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(20.0, p.re))
        .unwrap()
        .with_faults(vec![ScheduledFault {
            at: 0.0,
            fault: SteeringFault::CompleteFailure,
        }]);
    let mut u = PlantInput::coast(1.0);
    u.tau_steer_act = 50.0; // ignored after the failure
    u.t_cmd = [-200.0, 200.0, 0.0, 0.0];
    for _ in 0..(4.0 / H) as usize {
        plant.step(&u).unwrap();
    }
    let o = plant.outputs();
    let delta = plant.state().delta();
    println!(
        "mode D: δ = {:.4} deg, r_σΔF = {:.2} N·m, Στ_a = {:.2} N·m, δ̇ = {:.2e}",
        delta.to_degrees(),
        o.tau_kingpin,
        o.tau_align,
        plant.state().delta_dot()
    );
    assert!(delta > 0.0 && plant.state().r() > 0.0);
    // Quasi-steady: the speed still decays under drag, so δ creeps slowly.
    assert!(plant.state().delta_dot().abs() < 1e-2);
    assert!((o.tau_kingpin + o.tau_align).abs() <= p.steering.tau_friction + 0.05);
}

/// Mode K with the 10 Hz, ζ = 0.7 steering filter: a step command settles to
/// the commanded angle with the second-order overshoot e^(−πζ/√(1−ζ²)) = 4.6 %.
#[test]
fn kinematic_steering_filter() {
    let mut p = presets::car_ch6();
    p.steering.kinematic_filter_hz = Some(10.0);
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(10.0, p.re)).unwrap();
    let mut u = PlantInput::coast(1.0);
    u.delta_cmd = 0.02;
    let mut peak: f64 = 0.0;
    for _ in 0..500 {
        plant.step(&u).unwrap();
        peak = peak.max(plant.state().delta());
    }
    let overshoot = peak / 0.02 - 1.0;
    assert!((plant.state().delta() / 0.02 - 1.0).abs() < 1e-4);
    assert!((overshoot - 0.046).abs() < 0.003, "{overshoot}");
}

/// R-12 power limits on the EGV (7.5 kW per motor, 40 kW battery): at
/// 20 m/s, 150 N·m commanded on every wheel is cut to P_max/ω per motor
/// (7.5 kW ≥ the battery share), and the total motor power never exceeds
/// the battery limit; with a 20 kW battery it is held at 20 kW.
#[test]
fn motor_and_battery_power_limits() {
    for battery in [40.0e3, 20.0e3] {
        let mut p = presets::egv_ch2().without_resistances();
        p.motor.battery_power = battery;
        let mut plant = Plant::new(p.clone(), H, VehicleState::straight(20.0, p.re)).unwrap();
        let mut u = PlantInput::coast(1.0);
        u.t_cmd = [150.0; 4];
        let mut max_power: f64 = 0.0;
        for _ in 0..500 {
            plant.step(&u).unwrap();
            let s = plant.state();
            max_power = max_power.max((0..4).map(|i| (s.tm(i) * s.omega(i)).abs()).sum());
        }
        let expected = battery.min(4.0 * p.motor.p_max);
        println!("battery {battery} W: max motor power {max_power:.0} W");
        assert!(max_power <= expected * 1.001);
        assert!(max_power >= expected * 0.98);
    }
}

/// a high CG in a hard dry turn lifts the inner front wheel; the event
/// is logged, the lifted tyre carries no force, and the run stays finite.
#[test]
fn wheel_lift_is_detected() {
    let mut p = presets::egv_ch2();
    p.h_cg = 1.2;
    let mut lifted_seen = false;
    let plant = run(
        &p,
        Manoeuvre::step_steer(15.0, 0.15, 0.5, 1.0, 4.0),
        |_, pl| {
            let o = pl.outputs();
            for w in &o.wheels {
                if w.lifted {
                    lifted_seen = true;
                    assert_eq!((w.fx, w.fy), (0.0, 0.0));
                }
            }
        },
    );
    assert!(lifted_seen);
    assert!(plant.events().iter().any(|e| matches!(
        e,
        lpvev_vehicle::plant::PlantEvent::WheelLift { wheel: 0, .. }
    )));
    assert!(plant.state().first_non_finite().is_none());
}
