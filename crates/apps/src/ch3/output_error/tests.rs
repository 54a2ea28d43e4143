//! Tests of the output-error identification against independent truths:
//! logs synthesised from the exact discretised model with known
//! parameters (recovery, and the coverage of the 95 % intervals over
//! seeded noise), and a log of the nonlinear simulator in its linear
//! regime (the axle stiffness `2 B C D` of its Magic Formula at the static
//! load, its `I_z` and its relaxation length).

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::model::{responses, Physical, Responses};
use super::*;

fn truth() -> Physical {
    Physical {
        m: 880.0,
        lf: 1.082,
        lr: 0.808,
        cf: 55_400.0,
        cr: 80_000.0,
        iz: 769.0,
        sigma: 0.0,
    }
}

fn normal(rng: &mut StdRng) -> f64 {
    let (u, v): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// A log of the exact model: multisine steering with random phases to
/// ≈ 2 Hz, speed 4–10 m/s, white noise of std `(n_r, n_a, n_β)` on the
/// outputs and the offsets `(b_r, b_a)` added.
fn synthetic(
    p: &Physical,
    seed: u64,
    seconds: f64,
    noise: (f64, f64, f64),
    off: (f64, f64),
) -> Record {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = (seconds * 100.0) as usize;
    let t: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
    let freqs = [0.2, 0.45, 0.7, 1.1, 1.6, 2.1];
    let phases: Vec<f64> = freqs
        .iter()
        .map(|_| std::f64::consts::TAU * rng.gen::<f64>())
        .collect();
    let delta: Vec<f64> = t
        .iter()
        .map(|&t| {
            freqs
                .iter()
                .zip(&phases)
                .map(|(f, ph)| 0.01 * (std::f64::consts::TAU * f * t + ph).sin())
                .sum()
        })
        .collect();
    let vx: Vec<f64> = t
        .iter()
        .map(|&t| 7.0 + 3.0 * (0.05 * t + seed as f64).sin())
        .collect();
    let Responses {
        r, ay, beta, cols, ..
    } = responses(p, &t, &vx, &delta, 0..n, false).unwrap();
    // The sideslip is drawn last so that the other channels do not depend
    // on whether it is used.
    let beta: Vec<f64> = (0..n).map(|k| beta[k * cols]).collect();
    let r = (0..n)
        .map(|k| r[k * cols] + off.0 + noise.0 * normal(&mut rng))
        .collect();
    let ay = (0..n)
        .map(|k| ay[k * cols] + off.1 + noise.1 * normal(&mut rng))
        .collect();
    let beta = beta
        .iter()
        .map(|b| b + noise.2 * normal(&mut rng))
        .collect();
    Record {
        t,
        vx,
        delta,
        r,
        ay: Some(ay),
        beta: Some(beta),
    }
}

/// `rec` without its sideslip (the logs of a car without a navigation
/// system).
fn without_sideslip(mut rec: Record) -> Record {
    rec.beta = None;
    rec
}

fn known(p: &Physical) -> Known {
    Known {
        m: p.m,
        lf: p.lf,
        lr: p.lr,
        iz: None,
    }
}

fn get<'a>(id: &'a Identification, name: &str) -> &'a Estimate {
    id.estimates.iter().find(|e| e.name == name).unwrap()
}

#[test]
fn noise_free_logs_of_the_exact_model_give_back_its_parameters() {
    for sigma in [0.0, 0.3] {
        let p = Physical { sigma, ..truth() };
        let rec = without_sideslip(synthetic(&p, 1, 30.0, (0.0, 0.0, 0.0), (0.0, 0.0)));
        let set = Settings {
            relaxation: if sigma > 0.0 {
                Relaxation::Fit
            } else {
                Relaxation::None
            },
            ..Settings::default()
        };
        let id = identify(&rec, &known(&p), &set).unwrap();
        let q = id.physical;
        for (got, want) in [(q.cf, p.cf), (q.cr, p.cr), (q.iz, p.iz), (q.sigma, p.sigma)] {
            assert!(
                (got - want).abs() <= 1e-5 * want.abs(),
                "σ = {sigma}: {got} vs {want}"
            );
        }
        assert!(id.prediction.r_fit > 0.999_99);
    }
}

/// The default settings with the yaw-rate and lateral-acceleration
/// offsets as parameters.
fn with_offsets() -> Settings {
    Settings {
        offsets: Offsets {
            yaw_rate: true,
            lateral_acceleration: true,
            steering: false,
        },
        ..Settings::default()
    }
}

#[test]
fn the_95_percent_intervals_cover_the_truth_in_about_95_percent_of_seeded_runs() {
    // White noise of the gyro (0.005 rad/s) and accelerometer (0.05 m/s²)
    // and constant offsets, identified with the offsets as parameters.
    let p = truth();
    let set = with_offsets();
    let runs = 40;
    let mut covered = [0usize; 5];
    let mut width = [0.0f64; 3];
    for seed in 0..runs {
        let rec = without_sideslip(synthetic(
            &p,
            100 + seed,
            20.0,
            (0.005, 0.05, 0.0),
            (0.003, -0.1),
        ));
        let id = identify(&rec, &known(&p), &set).unwrap();
        let want = [p.cf, p.cr, p.iz, 0.003, -0.1];
        let names = [
            "cf",
            "cr",
            "iz",
            "yaw_rate_offset",
            "lateral_acceleration_offset",
        ];
        for (i, (name, w)) in names.iter().zip(want).enumerate() {
            let e = get(&id, name);
            if e.ci95.0 <= w && w <= e.ci95.1 {
                covered[i] += 1;
            }
            if i < 3 {
                width[i] += (e.ci95.1 - e.ci95.0) / (2.0 * w) / runs as f64;
            }
        }
        // The weights are the noise: s² ≈ 1.
        assert!((id.s2 - 1.0).abs() < 0.1, "seed {seed}: s² = {}", id.s2);
    }
    eprintln!("coverage {covered:?} of {runs}, mean relative half-widths {width:?}");
    for (i, c) in covered.iter().enumerate() {
        let share = *c as f64 / runs as f64;
        assert!(
            share >= 0.875,
            "parameter {i}: covered in {c} of {runs} runs"
        );
    }
    // Informative intervals: half-widths of a few per cent at most.
    assert!(width.iter().all(|w| *w < 0.05 && *w > 0.0), "{width:?}");
}

#[test]
fn the_yaw_rate_and_the_sideslip_alone_give_back_the_parameters() {
    // The book's Step 2 fits the navigation system's sideslip and the yaw
    // rate, without a lateral acceleration.  Noise-free log of the exact
    // model: the parameters come back to the solver's tolerance.
    let p = truth();
    let mut rec = synthetic(&p, 3, 30.0, (0.0, 0.0, 0.0), (0.0, 0.0));
    rec.ay = None;
    let id = identify(&rec, &known(&p), &Settings::default()).unwrap();
    let q = id.physical;
    for (got, want) in [(q.cf, p.cf), (q.cr, p.cr), (q.iz, p.iz)] {
        assert!((got - want).abs() <= 1e-5 * want, "{got} vs {want}");
    }
    let pr = &id.prediction;
    assert!(
        pr.ay_fit.is_none() && pr.beta_fit.unwrap() > 0.999_99,
        "{pr:?}"
    );
    assert_eq!(pr.beta_meas.as_ref().unwrap().len(), pr.t.len());
}

#[test]
fn a_measured_sideslip_narrows_the_intervals_and_they_still_cover_the_truth() {
    // Seeded noise on all three channels (the sideslip 0.002 rad, a
    // navigation system's ≈ 0.1°): the intervals cover the truth in about
    // 95 % of the runs, and are narrower than those of the same logs
    // without the sideslip (more information, Fisher's sum).
    let p = truth();
    let set = with_offsets();
    let runs = 30;
    let mut covered = [0usize; 3];
    let mut narrower = [0usize; 3];
    for seed in 0..runs {
        let rec = synthetic(&p, 300 + seed, 20.0, (0.005, 0.05, 0.002), (0.003, -0.1));
        let with = identify(&rec, &known(&p), &set).unwrap();
        let without = identify(&without_sideslip(rec), &known(&p), &set).unwrap();
        for (i, (name, w)) in [("cf", p.cf), ("cr", p.cr), ("iz", p.iz)]
            .iter()
            .enumerate()
        {
            let (a, b) = (get(&with, name), get(&without, name));
            if a.ci95.0 <= *w && *w <= a.ci95.1 {
                covered[i] += 1;
            }
            if a.ci95.1 - a.ci95.0 < b.ci95.1 - b.ci95.0 {
                narrower[i] += 1;
            }
        }
        assert!((with.s2 - 1.0).abs() < 0.1, "seed {seed}: s² = {}", with.s2);
        assert!(with.beta_noise_std.is_some() && without.beta_noise_std.is_none());
    }
    eprintln!("with the sideslip: coverage {covered:?}, narrower {narrower:?} of {runs}");
    for i in 0..3 {
        assert!(covered[i] as f64 >= 0.85 * runs as f64, "{covered:?}");
        assert_eq!(narrower[i], runs as usize, "{narrower:?}");
    }
}

#[test]
fn bad_logs_are_refused_with_the_numbers() {
    let p = truth();
    let mut rec = without_sideslip(synthetic(&p, 2, 30.0, (0.001, 0.01, 0.0), (0.0, 0.0)));
    // Constant steering: too little excitation.
    let mut flat = rec.clone();
    flat.delta = vec![0.02; flat.t.len()];
    let e = identify(&flat, &known(&p), &Settings::default()).unwrap_err();
    assert!(matches!(e, IdentError::TooLittleExcitation(_)), "{e}");
    assert!(e.to_string().contains("rad RMS"), "{e}");
    // Slow: 2 m/s everywhere.
    rec.vx = vec![2.0; rec.t.len()];
    let e = identify(&rec, &known(&p), &Settings::default()).unwrap_err();
    assert!(
        matches!(e, IdentError::SpeedTooLow { v_max, .. } if v_max == 2.0),
        "{e}"
    );
    assert!(e.to_string().contains("vx ≥ 3 m/s"), "{e}");
}

/// A simulator log (egv_ch2, ideal sensors, random steering to 1.5 Hz,
/// 0.02 rad RMS, 4–10 m/s) with the lateral acceleration.
fn simulator_log(seed: u64, seconds: f64) -> (Record, lpvev_vehicle::VehicleParams) {
    use lpvev_vehicle::closed_loop::Simulation;
    use lpvev_vehicle::manoeuvre::{
        random_speed_profile, Manoeuvre, RandomSteer, RandomSteerConfig, SteerProfile, Steering,
    };
    let p = lpvev_vehicle::presets::egv_ch2();
    let steer = RandomSteer::generate(&RandomSteerConfig {
        cutoff_hz: 1.5,
        rms: 0.02,
        clip: 0.28,
        duration: seconds,
        seed,
    })
    .unwrap();
    let speed = random_speed_profile(4.0, 10.0, 0.02, seconds, seed).unwrap();
    let m = Manoeuvre {
        name: "identification".into(),
        steering: Steering::OpenLoop(SteerProfile::Random(steer)),
        speed,
        mu: 1.0,
        initial_speed: 7.0,
        duration: seconds,
    };
    let mut sim = Simulation::new(p.clone(), m, 1e-3)
        .unwrap()
        .with_sensors(lpvev_vehicle::sensors::SensorConfig::ideal());
    sim.run().unwrap();
    let tr = sim.trace();
    let col = |c: &str| tr.column(c).unwrap();
    let rec = Record {
        t: col("t_s"),
        vx: col("vx_mps"),
        delta: col("delta_sw_meas_rad")
            .iter()
            .map(|d| d / p.steering_ratio)
            .collect(),
        r: col("r_meas_radps"),
        ay: Some(col("ay_meas_mps2")),
        beta: None,
    };
    (rec, p)
}

#[test]
fn a_simulator_log_in_the_linear_regime_gives_its_axle_stiffness_and_inertia() {
    // Independent truth: the simulator's axle stiffness 2·B·C·D at the
    // static load (egv::axle_stiffness), its I_z and relaxation length.
    let (rec, p) = simulator_log(21, 60.0);
    let (cf, _) = crate::ch3::egv::axle_stiffness(&p.tyre_front, p.fz_static_front());
    let (cr, _) = crate::ch3::egv::axle_stiffness(&p.tyre_rear, p.fz_static_rear());
    let k = Known {
        m: p.m,
        lf: p.lf,
        lr: p.lr,
        iz: None,
    };
    let set = Settings {
        relaxation: Relaxation::Fit,
        ..Settings::default()
    };
    let id = identify(&rec, &k, &set).unwrap();
    let q = id.physical;
    let err = |a: f64, b: f64| 100.0 * (a / b - 1.0);
    let (ef, er, ei) = (err(q.cf, cf), err(q.cr, cr), err(q.iz, p.iz));
    eprintln!(
        "simulator: cf {:.0} ({ef:+.2} %), cr {:.0} ({er:+.2} %), iz {:.1} ({ei:+.2} %), σ {:.3} m (sim {:.3}), fit r {:.4}, ay {:?}",
        q.cf, q.cr, q.iz, q.sigma, p.tyre_front.sigma_alpha, id.prediction.r_fit, id.prediction.ay_fit
    );
    assert!(ef.abs() < 5.0 && er.abs() < 5.0 && ei.abs() < 5.0);
    assert!(id.prediction.r_fit > 0.95);
}

#[test]
fn a_fixed_sideslip_noise_is_the_sideslips_weight() {
    // The stated accuracy replaces the data's estimate (no re-weighting of
    // the sideslip), the parameters of the exact model still come back,
    // and a noise that is not a positive number is refused.
    let p = truth();
    let rec = synthetic(&p, 4, 30.0, (0.0, 0.0, 0.0), (0.0, 0.0));
    let id = identify(&rec, &known(&p), &set_with(0.002)).unwrap();
    assert_eq!(id.beta_noise_std, Some(0.002));
    let q = id.physical;
    for (got, want) in [(q.cf, p.cf), (q.cr, p.cr), (q.iz, p.iz)] {
        assert!((got - want).abs() <= 1e-5 * want, "{got} vs {want}");
    }
    for bad in [0.0, -1.0, f64::NAN] {
        let e = identify(&rec, &known(&p), &set_with(bad)).unwrap_err();
        assert!(e.to_string().contains("noise standard deviation"), "{e}");
    }
    // Without a sideslip in the log the setting has nothing to weigh.
    let id = identify(&without_sideslip(rec), &known(&p), &set_with(0.002)).unwrap();
    assert!(id.beta_noise_std.is_none());
}

/// The default settings with the sideslip's noise fixed.
fn set_with(sideslip_noise: f64) -> Settings {
    Settings {
        sideslip_noise: Some(sideslip_noise),
        ..Settings::default()
    }
}
