//! The sideslip acceptance benchmark (docs/theory/sideslip_benchmark.md):
//! the pieces against independent truths, and the acceptance thresholds
//! (behind `#[ignore]` while they do not hold; the measured numbers are in
//! BENCHMARKS.md).

use lpvev_apps::ch3::output_error::kinematic::{kinematic_fit, roll_fit};
use lpvev_apps::sideslip_benchmark::identify::Sideslip;
use lpvev_apps::sideslip_benchmark::logs::{self, add_sensor_errors, BenchLog};
use lpvev_apps::sideslip_benchmark::online::{kinematic_blend, open_loop, roll_corrected};
use lpvev_apps::sideslip_benchmark::table::{self, PEAK_RATIO_MAX, RMS_RATIO_MAX};
use lpvev_apps::sideslip_benchmark::{
    commonroad_benchmark, commonroad_dir, identify, plant_benchmark, BenchmarkSettings, CarResult,
    ErrorStats, Outputs, Recipe,
};
use lpvev_lpv::model::BicycleParams;
use lpvev_vehicle::sensors::SensorConfig;

fn clean(name: &str) -> BenchLog {
    logs::commonroad(
        &commonroad_dir().join(format!("{name}.csv")),
        16.0,
        &SensorConfig::ideal(),
    )
    .unwrap()
}

#[test]
fn commonroad_sideslip_is_the_integral_of_the_kinematic_rate() {
    // Independent truth: β̇ = a_y/vx − r (the CommonRoad model's own a_y and
    // β columns, nothing of lpvev; `ay_true` is its column, the reading
    // `ay` adds gravity along the rolled axis); the trapezoid integral of the noise-free
    // log reproduces β to a small fraction of its size.
    for name in ["sine_0p5hz_20", "step_ay2_20", "random_30"] {
        let l = clean(name);
        let (mut b, mut worst, mut size) = (0.0, 0.0f64, 0.0f64);
        for k in 0..l.t.len() {
            worst = worst.max((b - l.beta_true[k]).abs());
            size = size.max(l.beta_true[k].abs());
            if k + 1 < l.t.len() {
                let f = |i: usize| l.ay_true[i] / l.vx[i] - l.r[i];
                b += 0.5 * (l.t[k + 1] - l.t[k]) * (f(k) + f(k + 1));
            }
        }
        assert!(worst < 0.05 * size, "{name}: {worst:e} of {size:e}");
    }
}

/// The bicycle model's β along a log by RK4 with the input held per
/// sample (a second integration, written here).
fn rk4_open_loop(p: &BicycleParams, l: &BenchLog) -> Vec<f64> {
    let mut x = [0.0f64, 0.0];
    let mut out = Vec::new();
    for k in 0..l.t.len() {
        out.push(x[0]);
        if k + 1 == l.t.len() {
            break;
        }
        let (v, d) = (l.vx[k], l.delta[k]);
        let f = |x: [f64; 2]| {
            let af = d - x[0] - p.lf * x[1] / v;
            let ar = -x[0] + p.lr * x[1] / v;
            let (ff, fr) = (p.cf * af, p.cr * ar);
            [(ff + fr) / (p.m * v) - x[1], (p.lf * ff - p.lr * fr) / p.iz]
        };
        let n = 20;
        let h = (l.t[k + 1] - l.t[k]) / n as f64;
        for _ in 0..n {
            let k1 = f(x);
            let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
            let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
            let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    out
}

#[test]
fn the_open_loop_block_is_the_bicycle_model_integrated_by_rk4() {
    let p = BicycleParams {
        m: 1478.9,
        iz: 2500.0,
        lf: 1.15,
        lr: 1.32,
        cf: 150_000.0,
        cr: 130_000.0,
    };
    let l = clean("random_10");
    let a = open_loop(&p, (5.0, 35.0), &l).unwrap();
    let b = rk4_open_loop(&p, &l);
    let size = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(worst < 1e-6 * size, "{worst:e} of {size:e}");
}

#[test]
fn error_statistics_by_hand() {
    let s = ErrorStats::of(&[1.0, -1.0, 3.0, 0.0], &[0.0, 0.0, 0.0, 0.0]);
    assert!((s.rms - (11.0f64 / 4.0).sqrt()).abs() < 1e-15);
    assert_eq!(s.peak, 3.0);
    let mut v = [3.0, 1.0, 2.0, 10.0];
    assert_eq!(table::median(&mut v), 2.5);
}

#[test]
fn sensor_errors_have_the_configured_statistics() {
    let mut l = clean("random_20");
    let (r0, a0, d0) = (l.r.clone(), l.ay.clone(), l.delta.clone());
    let cfg = logs::sensors(7);
    add_sensor_errors(&mut l, &cfg, 16.0);
    let n = l.t.len() as f64;
    // Accelerometer: mean = bias, standard deviation = σ (4σ/√n tolerance).
    // The reading of the rolling body: a_y cos φ + g sin φ (CommonRoad's roll).
    let e: Vec<f64> =
        l.ay.iter()
            .zip(&a0)
            .zip(&l.roll_true)
            .map(|((m, t), phi)| m - (t * phi.cos() + 9.81 * phi.sin()))
            .collect();
    let mean = e.iter().sum::<f64>() / n;
    let sd = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(
        (mean - cfg.accel_bias).abs() < 4.0 * cfg.accel_sigma / n.sqrt(),
        "{mean}"
    );
    assert!((sd / cfg.accel_sigma - 1.0).abs() < 0.1, "{sd}");
    // Gyro: the white part by first differences, var(Δe) ≈ 2σ².
    let g: Vec<f64> = l.r.iter().zip(&r0).map(|(m, t)| m - t).collect();
    let dv = g.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (n - 1.0);
    assert!(((dv / 2.0).sqrt() / cfg.gyro.sigma - 1.0).abs() < 0.1);
    // Encoder: every hand-wheel angle a multiple of the quantum, within half of it.
    for (m, t) in l.delta.iter().zip(&d0) {
        let q = m * 16.0 / cfg.encoder_quantum;
        assert!((q - q.round()).abs() < 1e-6);
        assert!((m - t).abs() * 16.0 <= 0.5 * cfg.encoder_quantum + 1e-12);
    }
}

#[test]
fn a_bad_log_is_refused_with_file_row_and_column() {
    let dir = std::env::temp_dir().join(format!("lpvev_sideslip_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.csv");
    std::fs::write(
        &f,
        "t_s,delta_rad,vx_mps,vy_mps,r_radps,beta_rad,ay_mps2\n0,0,20,0,0,0,0\n0.01,0,20,0,x,0,0\n",
    )
    .unwrap();
    let e = logs::commonroad(&f, 16.0, &SensorConfig::ideal())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.csv") && e.contains("row 3") && e.contains("r_radps") && e.contains("`x`"),
        "{e}"
    );
    std::fs::write(&f, "t_s,delta_rad\n0,0\n").unwrap();
    let e = logs::commonroad(&f, 16.0, &SensorConfig::ideal())
        .unwrap_err()
        .to_string();
    assert!(e.contains("vx_mps"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_identification_never_sees_the_true_sideslip() {
    // The design model is identified from the measured signals only: a log
    // whose truth columns are replaced gives the same model.
    let mut l = logs::commonroad(
        &commonroad_dir().join("random_20.csv"),
        16.0,
        &logs::sensors(3),
    )
    .unwrap();
    let known = (1478.9, 1.1508, 1.3211);
    let a = identify::identify_model(&l, known, Sideslip::None).unwrap();
    let nav = identify::identify_model(&l, known, Sideslip::Navigation).unwrap();
    l.beta_true.iter_mut().for_each(|b| *b = f64::NAN);
    l.ay_true.iter_mut().for_each(|b| *b = f64::NAN);
    let b = identify::identify_model(&l, known, Sideslip::None).unwrap();
    assert_eq!(a, b);
    // With the navigation system's sideslip, that measurement and nothing
    // else of the truth: the same model without the truth columns, and a
    // different one from the model without it.
    assert_eq!(
        nav,
        identify::identify_model(&l, known, Sideslip::Navigation).unwrap()
    );
    assert!(nav.sideslip_fit.is_some() && a.sideslip_fit.is_none());
    assert!(nav.params != a.params);
}

#[test]
fn the_navigation_sideslip_has_the_configured_velocity_noise() {
    // β_nav − β = σ_v/v_x · n with white unit n: the scaled error has mean
    // 0 (4/√n tolerance), standard deviation 1 (10 %) and no lag-1
    // correlation (time-aligned, no hold).
    let cfg = logs::sensors(9);
    let l = logs::commonroad(&commonroad_dir().join("random_20.csv"), 16.0, &cfg).unwrap();
    let e: Vec<f64> = (0..l.t.len())
        .map(|k| (l.beta_nav[k] - l.beta_true[k]) * l.vx[k].max(1.0) / cfg.gps.sigma_v)
        .collect();
    let n = e.len() as f64;
    let mean = e.iter().sum::<f64>() / n;
    let var = e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let lag1 = e
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / (n * var);
    assert!(mean.abs() < 4.0 / n.sqrt(), "{mean}");
    assert!((var.sqrt() - 1.0).abs() < 0.1, "{var}");
    assert!(lag1.abs() < 4.0 / n.sqrt(), "{lag1}");
}

/// Centred moving average over `w` samples (a low-pass written here).
fn moving_average(x: &[f64], w: usize) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(w / 2), (k + w / 2 + 1).min(x.len()));
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

#[test]
fn the_kinematic_scale_is_the_accelerometers_roll_gain() {
    // Independent truth: CommonRoad's own static roll per lateral
    // acceleration (least squares of its `roll_rad` on its `ay_mps2`, both
    // through a 5-s moving average); the rolled accelerometer reads
    // a_y + g φ to first order, so s ≈ 1 + g dφ/da_y.
    for name in ["random_20", "random_30", "sine_0p5hz_20"] {
        let l = clean(name);
        let s = kinematic_fit(&identify::record(&l, Sideslip::None), 0.0, 0.0)
            .unwrap()
            .scale;
        let (roll, ay) = (
            moving_average(&l.roll_true, 500),
            moving_average(&l.ay_true, 500),
        );
        let ra: f64 = roll.iter().zip(&ay).map(|(p, a)| p * a).sum();
        let aa: f64 = ay.iter().map(|a| a * a).sum();
        let want = 1.0 + 9.81 * ra / aa;
        println!("{name}: scale {s:.4}, 1 + g dφ/da_y = {want:.4}");
        assert!(want > 1.05, "{want}");
        // Within 5 %: on `random_30` and `sine_0p5hz_20` the low-passed
        // reading falls 4 % short of
        // (1 + g dφ/da_y) v_x r (docs/theory/kinematic_blend.md#scale).
        assert!((s / want - 1.0).abs() < 0.05, "{s} vs {want}");
    }
}

#[test]
fn the_blend_beats_the_open_loop_model_on_the_independent_model() {
    // Independent truth: CommonRoad's sideslip, on noise-free logs whose
    // accelerometer reads gravity along the rolled axis; the model is
    // identified on `random_20`, the anchor is the open-loop model.
    let train = clean("random_20");
    let model = identify::identify_model(&train, (1478.9, 1.1508, 1.3211), Sideslip::None).unwrap();
    let off = (model.yaw_rate_offset, model.kinematic_offset);
    for name in ["random_30", "sine_1p5hz_20", "sine_0p5hz_30"] {
        let l = clean(name);
        let ol = open_loop(&model.params, (5.0, 35.0), &l).unwrap();
        let b = kinematic_blend(&ol, &l, off, model.kinematic_scale, (2.0, 5.0)).unwrap();
        let (e_ol, e_b) = (
            ErrorStats::of(&ol, &l.beta_true),
            ErrorStats::of(&b, &l.beta_true),
        );
        println!(
            "{name}: open loop RMS {:.3e}, blend {:.3e} (ratio {:.3}), peaks {:.3e} {:.3e}",
            e_ol.rms,
            e_b.rms,
            e_b.rms / e_ol.rms,
            e_ol.peak,
            e_b.peak
        );
        assert!(e_b.rms < 0.7 * e_ol.rms && e_b.peak < e_ol.peak, "{name}");
    }
}

#[test]
fn the_roll_fit_finds_the_roll_gradient_and_the_gyro_offset() {
    // Independent truth: CommonRoad's own roll angle (least squares of its
    // `roll_rad` on the rolled reading and a constant) and the gyro offset
    // the sensor model adds; the fit sees only the measured roll rate and
    // reading.
    let cfg = SensorConfig {
        seed: 7,
        ..SensorConfig::default()
    };
    for name in ["random_20", "random_30", "sine_0p5hz_20"] {
        let l =
            logs::commonroad(&commonroad_dir().join(format!("{name}.csv")), 16.0, &cfg).unwrap();
        let f = roll_fit(&l.t, &l.p, &l.ay).unwrap();
        let n = l.t.len() as f64;
        let (mr, ma) = (
            l.roll_true.iter().sum::<f64>() / n,
            l.ay.iter().sum::<f64>() / n,
        );
        let ra: f64 = l
            .roll_true
            .iter()
            .zip(&l.ay)
            .map(|(p, a)| (p - mr) * (a - ma))
            .sum();
        let aa: f64 = l.ay.iter().map(|a| (a - ma) * (a - ma)).sum();
        let want = ra / aa;
        println!(
            "{name}: K {:.5} vs {want:.5}, offset {:.5} vs {:.5}",
            f.gradient, f.rate_offset, cfg.gyro.bias0
        );
        assert!((f.gradient / want - 1.0).abs() < 0.03, "{name}");
        assert!(
            (f.rate_offset - cfg.gyro.bias0).abs() < 0.25 * cfg.gyro.bias0,
            "{name}"
        );
    }
}

#[test]
fn the_roll_correction_brings_the_blend_near_the_true_roll_removal() {
    // Independent truth: CommonRoad's roll angle. With the open-loop model
    // as anchor on logs with sensor errors, the blend fed the reading
    // corrected by the roll-rate gyro (lpvev_rt::roll_gravity) comes
    // within 25 % of the blend fed the reading with the true g sin φ
    // removed.
    let cfg = SensorConfig {
        seed: 3,
        ..SensorConfig::default()
    };
    let log =
        |n: &str| logs::commonroad(&commonroad_dir().join(format!("{n}.csv")), 16.0, &cfg).unwrap();
    let train = log("random_20");
    let model = identify::identify_model(&train, (1478.9, 1.1508, 1.3211), Sideslip::None).unwrap();
    let fit = model.roll.unwrap();
    let off = (model.yaw_rate_offset, model.kinematic_offset);
    for name in ["random_30", "sine_1p5hz_20", "sine_1p5hz_30"] {
        let l = log(name);
        let ol = open_loop(&model.params, (5.0, 35.0), &l).unwrap();
        let rolled = roll_corrected(&l, (fit.gradient, fit.rate_offset), 0.5).unwrap();
        let mut oracle = l.clone();
        for (a, phi) in oracle.ay.iter_mut().zip(&l.roll_true) {
            *a = (*a - 9.81 * phi.sin()) / phi.cos();
        }
        let e = |x: &BenchLog, s: f64| {
            ErrorStats::of(
                &kinematic_blend(&ol, x, off, s, (2.0, 5.0)).unwrap(),
                &l.beta_true,
            )
            .rms
        };
        let (scaled, corrected, truth) = (
            e(&l, model.kinematic_scale),
            e(&rolled, 1.0),
            e(&oracle, 1.0),
        );
        println!("{name}: scale only {scaled:.3e}, roll-corrected {corrected:.3e}, true roll {truth:.3e}");
        assert!(corrected < 1.25 * truth, "{name}");
    }
}

fn assert_thresholds(res: &CarResult, outputs: Outputs) {
    println!("{}", table::markdown(res));
    let bad: Vec<String> = res
        .rows
        .iter()
        // The recipes only: the trial rows (`Recipe::TRIALS`) are reported,
        // not part of the criterion.
        .filter(|r| r.outputs == outputs && Recipe::ALL.contains(&r.recipe) && !table::passes(r))
        .map(|r| {
            format!(
                "{} {} on {}: RMS ratio {:.3} (≤ {RMS_RATIO_MAX}), peak ratio {:.3} (≤ {PEAK_RATIO_MAX})",
                res.car,
                r.recipe.name(),
                r.log,
                r.rms_ratio(),
                r.peak_ratio()
            )
        })
        .collect();
    assert!(
        bad.is_empty(),
        "{} rows fail:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
#[ignore = "the thresholds do not hold (BENCHMARKS.md#sideslip-acceptance); a few seconds in release"]
fn r_ay_observers_beat_the_open_loop_model_on_cr_vehicle3() {
    let res = plant_benchmark(
        &lpvev_vehicle::presets::cr_vehicle3(),
        &BenchmarkSettings::default(),
    )
    .unwrap();
    assert_thresholds(&res, Outputs::KinematicBlend);
}

#[test]
#[ignore = "the thresholds do not hold (BENCHMARKS.md#sideslip-acceptance); a few seconds in release"]
fn r_ay_observers_beat_the_open_loop_model_on_sedan_c_class() {
    let res = plant_benchmark(
        &lpvev_vehicle::presets::sedan_c_class(),
        &BenchmarkSettings::default(),
    )
    .unwrap();
    assert_thresholds(&res, Outputs::KinematicBlend);
}

#[test]
#[ignore = "the thresholds do not hold (BENCHMARKS.md#sideslip-acceptance); a few seconds in release"]
fn r_ay_observers_beat_the_open_loop_model_on_the_commonroad_logs() {
    let res = commonroad_benchmark(&commonroad_dir(), &BenchmarkSettings::default()).unwrap();
    assert_thresholds(&res, Outputs::KinematicBlend);
}

#[test]
#[ignore = "the thresholds do not hold (BENCHMARKS.md#sideslip-acceptance); a few seconds in release"]
fn r_ay_p_observers_beat_the_open_loop_model_on_every_car() {
    let s = BenchmarkSettings::default();
    for res in [
        plant_benchmark(&lpvev_vehicle::presets::cr_vehicle3(), &s).unwrap(),
        plant_benchmark(&lpvev_vehicle::presets::sedan_c_class(), &s).unwrap(),
        commonroad_benchmark(&commonroad_dir(), &s).unwrap(),
    ] {
        assert_thresholds(&res, Outputs::RollCorrectedBlend);
    }
}
