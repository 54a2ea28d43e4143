//! The roll/pitch plant with `cr_vehicle3` against the CommonRoad
//! multi-body model's logs of parameter set 3 (VW Vanagon) in
//! `tests/data/commonroad/vehicle3/` (docs/theory/simulator.md#rp-commonroad).
//!
//! Each log's road-wheel angle (linearly interpolated) drives lpvev's
//! plant, and a proportional-integral rear-wheel torque holds lpvev's speed
//! on the logged one. Over the steering part of each log (t ≥ 2 s) the yaw
//! rate, sideslip (of the sprung-mass CG, as logged) and roll angle are
//! compared as normalised RMS errors: `RMS(lpvev − CommonRoad)/max|CommonRoad|`
//! for r and φ; for β relative to `max|l_r r/v_x|`, the kinematic term of
//! which β is the small difference with the rear slip angle (at 20 m/s the
//! Vanagon's β nearly vanishes, and relative to itself the error is
//! meaningless). The steps are compared on their steady values (last 1.5 s)
//! as well.

use lpvev_vehicle::plant::idx;
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleParams, VehicleState};

const H: f64 = 1e-3;
const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/commonroad/vehicle3"
);

/// One reference log: time, steer, speed, yaw rate, sideslip, roll.
struct Log {
    name: String,
    t: Vec<f64>,
    delta: Vec<f64>,
    vx: Vec<f64>,
    r: Vec<f64>,
    beta: Vec<f64>,
    roll: Vec<f64>,
    vy: Vec<f64>,
    ay: Vec<f64>,
    roll_rate: Vec<f64>,
}

fn read_log(name: &str) -> Log {
    let path = format!("{DATA}/{name}.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |c: &str| {
        header
            .iter()
            .position(|h| *h == c)
            .unwrap_or_else(|| panic!("{path}: no column {c}"))
    };
    let cols = [
        "t_s",
        "delta_rad",
        "vx_mps",
        "r_radps",
        "beta_rad",
        "roll_rad",
        "vy_mps",
        "ay_mps2",
        "roll_rate_radps",
    ]
    .map(col);
    let mut v: [Vec<f64>; 9] = Default::default();
    for (row, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        for (k, &c) in cols.iter().enumerate() {
            let x: f64 = f[c]
                .parse()
                .unwrap_or_else(|e| panic!("{path} row {}: {e}", row + 2));
            v[k].push(x);
        }
    }
    let [t, delta, vx, r, beta, roll, vy, ay, roll_rate] = v;
    Log {
        name: name.into(),
        t,
        delta,
        vx,
        r,
        beta,
        roll,
        vy,
        ay,
        roll_rate,
    }
}

/// Linear interpolation of the samples `y` at the times `t` (uniform 0.01 s).
fn interp(t: &[f64], y: &[f64], at: f64) -> f64 {
    let dt = t[1] - t[0];
    let k = ((at - t[0]) / dt).floor().clamp(0.0, (t.len() - 2) as f64) as usize;
    let w = ((at - t[k]) / dt).clamp(0.0, 1.0);
    y[k] + w * (y[k + 1] - y[k])
}

/// The first sample of the comparison, t = 2 s: the steer begins there.
fn start(log: &Log) -> usize {
    log.t
        .iter()
        .position(|&t| t >= 2.0 - 1e-9)
        .expect("log reaches 2 s")
}

/// lpvev's yaw rate, sideslip and roll at the log's sample times from t = 2 s
/// on (earlier samples 0), started at t = 2 s from the logged state: speeds,
/// yaw rate, roll angle and rate, and the lateral acceleration in the
/// load-transfer filter (CommonRoad's suspension is still swaying there, see
/// the data README; starting both models from the same state compares their
/// responses to the steer, not that sway's phase).
fn simulate(p: &VehicleParams, log: &Log) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    simulate_with_step(p, log, H)
}

/// [`simulate`] with the plant step `h` `[s]` (a divisor of the 0.01 s sampling).
fn simulate_with_step(p: &VehicleParams, log: &Log, h: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let k0 = start(log);
    let h_roll = p
        .suspension
        .as_ref()
        .map_or(0.0, |s| s.sprung_cg_height - s.front.roll_centre_height);
    let mut x = VehicleState::straight(log.vx[k0], p.re);
    // The logged v_y is the sprung CG's; the plant's is the roll axis's.
    x.0[idx::VY] = log.vy[k0] + h_roll * log.roll_rate[k0];
    x.0[idx::R] = log.r[k0];
    x.0[idx::AYF] = log.ay[k0];
    x.0[idx::PHI] = log.roll[k0];
    x.0[idx::PHI_DOT] = log.roll_rate[k0];
    x.0[idx::DELTA] = log.delta[k0];
    let mut plant = Plant::new(p.clone(), h, x).unwrap();
    let mut u = PlantInput::coast(1.0);
    let mut integral = 0.0;
    let n = log.t.len();
    let (mut r, mut beta, mut roll) = (vec![0.0; k0], vec![0.0; k0], vec![0.0; k0]);
    let steps_per_sample = (0.01 / h).round() as usize;
    for k in k0..n {
        let s = plant.state();
        r.push(s.r());
        // Sideslip of the sprung-mass CG, as logged: v_y,s = v_y − h' φ̇.
        beta.push(((s.vy() - h_roll * s.roll_rate()) / s.vx()).atan());
        roll.push(s.roll());
        if k + 1 == log.t.len() {
            break;
        }
        for _ in 0..steps_per_sample {
            let t = log.t[k0] + plant.time();
            u.delta_cmd = interp(&log.t, &log.delta, t);
            let err = interp(&log.t, &log.vx, t) - plant.state().vx();
            integral += err * h;
            let torque = p.m * p.re * (2.0 * err + 1.0 * integral) * 0.5;
            u.t_cmd = [0.0, 0.0, torque, torque];
            plant.step(&u).unwrap();
        }
    }
    (r, beta, roll)
}

/// `RMS(a − b)/max|scale|` over the samples from t = 2 s.
fn nrmse(t: &[f64], a: &[f64], b: &[f64], scale: &[f64]) -> f64 {
    let idx: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= 2.0).collect();
    let rms = (idx.iter().map(|&k| (a[k] - b[k]).powi(2)).sum::<f64>() / idx.len() as f64).sqrt();
    let peak = idx.iter().map(|&k| scale[k].abs()).fold(0.0, f64::max);
    rms / peak
}

/// Mean over the last 1.5 s.
fn tail_mean(t: &[f64], y: &[f64]) -> f64 {
    let end = t[t.len() - 1];
    let v: Vec<f64> = (0..t.len())
        .filter(|&k| t[k] > end - 1.5)
        .map(|k| y[k])
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// The errors `[r, β, φ]` of one log.
fn log_errors(p: &VehicleParams, log: &Log) -> [f64; 3] {
    let (r, beta, roll) = simulate(p, log);
    let kin: Vec<f64> = (0..log.t.len())
        .map(|k| p.lr * log.r[k] / log.vx[k])
        .collect();
    [
        nrmse(&log.t, &r, &log.r, &log.r),
        nrmse(&log.t, &beta, &log.beta, &kin),
        nrmse(&log.t, &roll, &log.roll, &log.roll),
    ]
}

/// The steering logs: steps, sines at 0.5 and 1.5 Hz, random steer, at 10, 20, 30 m/s.
fn steering_logs() -> Vec<Log> {
    let mut logs = Vec::new();
    for kind in ["step_ay2", "sine_0p5hz", "sine_1p5hz", "random"] {
        for v in [10, 20, 30] {
            logs.push(read_log(&format!("{kind}_{v}")));
        }
    }
    logs.push(read_log("step_ay5_20"));
    logs
}

/// Amplitude and phase `[rad]` of `y` at `f` `[Hz]` over t ≥ `t0` (least squares on sin, cos).
fn harmonic(t: &[f64], y: &[f64], f: f64, t0: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * f;
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in (0..t.len()).filter(|&k| t[k] >= t0) {
        let (s, c) = (w * (t[k] - 2.0)).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y[k] * s;
        yc += y[k] * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

/// With CommonRoad's two non-physical tyre kinematics switched on
/// (`cr_vehicle3_mb`: slip from the sprung-CG velocity, sign-switched camber
/// offset) lpvev reproduces the multi-body model on every steering log:
/// NRMSE of r ≤ 3 %, of β ≤ 8 % (of `max|l_r r/v|`), of φ ≤ 5 %. What lpvev
/// still leaves out — the unsprung masses' own roll and lateral motion (and
/// with the unsprung roll the contact-patch term of CommonRoad's slip
/// velocity), the compliant joints, the dampers in series with the tyres
/// taken quasi-statically, the 0.05 m relaxation length — changes the 1.5 Hz
/// responses by a few per cent (docs/theory/simulator.md#rp-commonroad gives
/// the measured share of each); the tolerances allow that and no more. The
/// steady steps agree within 0.5 % on r, 3 % on φ and 0.0003 rad on β.
#[test]
fn commonroad_multibody_model_is_reproduced_with_its_tyre_kinematics() {
    let p = presets::cr_vehicle3_mb();
    let mut worst = [0.0f64; 3];
    for log in steering_logs() {
        let e = log_errors(&p, &log);
        println!(
            "cr_vehicle3_mb {:<14} NRMSE r {:.4}  beta {:.4}  roll {:.4}",
            log.name, e[0], e[1], e[2]
        );
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
        if log.name.starts_with("step") {
            let (r, beta, roll) = simulate(&p, &log);
            let (r, beta, roll) = (
                tail_mean(&log.t, &r),
                tail_mean(&log.t, &beta),
                tail_mean(&log.t, &roll),
            );
            let (r0, beta0, roll0) = (
                tail_mean(&log.t, &log.r),
                tail_mean(&log.t, &log.beta),
                tail_mean(&log.t, &log.roll),
            );
            println!(
                "  steady r {r:.5} (CommonRoad {r0:.5}), beta {beta:.5} ({beta0:.5}), roll {roll:.5} ({roll0:.5})"
            );
            assert!((r / r0 - 1.0).abs() < 5e-3 && (roll / roll0 - 1.0).abs() < 0.03);
            assert!((beta - beta0).abs() < 3e-4);
        }
    }
    println!(
        "worst NRMSE r {:.4}, beta {:.4}, roll {:.4}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst[0] < 0.03 && worst[1] < 0.08 && worst[2] < 0.05,
        "{worst:?}"
    );
}

/// The physical mapping `cr_vehicle3` (tyres at the axle velocity, no camber
/// offset): the yaw rate still agrees (NRMSE ≤ 3 % on every log) and so does
/// the steady roll (3 %); the steady sideslip differs by the constant the
/// camber offset predicts — CommonRoad's rear axle carries `c_γ0 F_z,r` at
/// zero slip, so its rear slip angle, and with it β, is smaller by
/// `c_γ0 F_z,r/C_r` (`F_z,r`, `C_r` of the rear axle) — within 10 % on the
/// 2 m/s² steps (the linear range of that prediction). The roll
/// and sideslip dynamics differ (the roll-rate slip term damps CommonRoad's
/// roll mode); the numbers are printed and reported in the theory page.
#[test]
fn physical_mapping_agrees_on_yaw_and_steady_roll_and_differs_in_sideslip_as_predicted() {
    let p = presets::cr_vehicle3();
    let fz_rear = 2.0 * p.fz_static_rear();
    let c_rear = 2.0 * p.tyre_rear.ky(p.fz_static_rear(), 1.0);
    let offset = (21.92 * 0.0026747 - 0.037318) * fz_rear / c_rear;
    for log in steering_logs() {
        let e = log_errors(&p, &log);
        println!(
            "cr_vehicle3 {:<14} NRMSE r {:.4}  beta {:.4}  roll {:.4}",
            log.name, e[0], e[1], e[2]
        );
        assert!(e[0] < 0.03, "{}: r {}", log.name, e[0]);
        if log.name.starts_with("step") {
            let (_, beta, roll) = simulate(&p, &log);
            let (beta, roll) = (tail_mean(&log.t, &beta), tail_mean(&log.t, &roll));
            let (beta0, roll0) = (tail_mean(&log.t, &log.beta), tail_mean(&log.t, &log.roll));
            println!(
                "  steady beta {beta:.5} (CommonRoad {beta0:.5}, difference {:.5}, predicted {offset:.5}), roll {roll:.5} ({roll0:.5})",
                beta0 - beta
            );
            assert!((roll / roll0 - 1.0).abs() < 0.03);
            if log.name.starts_with("step_ay2") {
                assert!(((beta0 - beta) / offset - 1.0).abs() < 0.1);
            }
        }
    }
}

/// Gains and phases against the steer at the sine frequencies, printed for
/// the theory page (both mappings).
#[test]
fn sine_gains_and_phases() {
    for p in [presets::cr_vehicle3(), presets::cr_vehicle3_mb()] {
        for (kind, f) in [("sine_0p5hz", 0.5), ("sine_1p5hz", 1.5)] {
            for v in [10, 20, 30] {
                let log = read_log(&format!("{kind}_{v}"));
                let (r, beta, roll) = simulate(&p, &log);
                let t0 = 2.0 + 2.0 / f;
                let d = harmonic(&log.t, &log.delta, f, t0);
                for (what, ours, cr) in [
                    ("r", &r, &log.r),
                    ("beta", &beta, &log.beta),
                    ("roll", &roll, &log.roll),
                ] {
                    let a = harmonic(&log.t, ours, f, t0);
                    let b = harmonic(&log.t, cr, f, t0);
                    println!(
                        "{} {kind}_{v} {what}: gain {:.4} (CommonRoad {:.4}, {:+.1} %), phase {:.1}° ({:.1}°)",
                        p.name,
                        a.0 / d.0,
                        b.0 / d.0,
                        100.0 * (a.0 / b.0 - 1.0),
                        (a.1 - d.1).to_degrees(),
                        (b.1 - d.1).to_degrees()
                    );
                }
            }
        }
    }
}
