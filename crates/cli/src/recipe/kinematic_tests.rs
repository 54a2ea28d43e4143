//! Tests of the kinematic blend of the observer recipes: the spec key's
//! errors, the design-file record, and replays of a log of the
//! single-track model integrated here in `(v_y, r)`, where
//! `a_y = v̇_y + v_x r` holds exactly, against the hand-derived error
//! equation `ė = −k e + k v_x eₐ + n` of docs/theory/kinematic_blend.md#filter.

use std::path::Path;

use lpvev_lpv::model::{Measurement, MeasurementSet};
use lpvev_rt::RtError;
use proptest::prelude::*;

use super::*;
use crate::recipe::design_file::{AnyDesign, BicycleDesign, VehicleJson};
use crate::recipe::log_replay::{replay_with, Limits, Replay};
use crate::recipe::measurements::measurement_set;
use crate::recipe::sample_rate::RangeMode;
use crate::recipe::{bicycle_design, DesignSpec};
use crate::spec::columns::{ColumnMap, Columns};

const TWO: &str = "measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n";
const BLEND: &str = "kinematic_crossover = 2.0\n";

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn set(v: &[&str]) -> MeasurementSet {
    measurement_set(Some(&names(v)), None, 0.0).unwrap()
}

#[test]
fn the_crossover_is_optional_finite_positive_and_needs_the_lateral_acceleration() {
    let two = set(&["yaw_rate", "lateral_acceleration"]);
    assert_eq!(crossover(None, &set(&["yaw_rate"])).unwrap(), None);
    assert_eq!(crossover(Some(2.5), &two).unwrap(), Some(2.5));
    let e = crossover(Some(2.0), &set(&["yaw_rate"]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("recipe.kinematic_crossover") && e.contains("lateral_acceleration"),
        "{e}"
    );
    for (bad, shown) in [
        (0.0, "0"),
        (-1.5, "-1.5"),
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
    ] {
        let e = crossover(Some(bad), &two).unwrap_err().to_string();
        assert!(
            e.contains("recipe.kinematic_crossover") && e.contains(shown),
            "{bad}: {e}"
        );
    }
}

#[test]
fn the_scale_is_optional_finite_positive_and_needs_the_crossover() {
    let two = set(&["yaw_rate", "lateral_acceleration"]);
    let b = |k, s| {
        let keys = BlendKeys {
            crossover: k,
            scale: s,
            ..BlendKeys::default()
        };
        settings(keys, &two)
    };
    assert_eq!(b(None, None).unwrap(), None);
    let d = b(Some(2.0), None).unwrap().unwrap();
    assert_eq!((d.crossover, d.scale), (2.0, 1.0));
    let d = b(Some(2.0), Some(1.08)).unwrap().unwrap();
    assert_eq!((d.crossover, d.scale), (2.0, 1.08));
    let e = b(None, Some(1.08)).unwrap_err().to_string();
    assert!(
        e.contains("recipe.kinematic_scale") && e.contains("kinematic_crossover"),
        "{e}"
    );
    for (bad, shown) in [(0.0, "0"), (-1.0, "-1"), (f64::NAN, "NaN")] {
        let e = b(Some(2.0), Some(bad)).unwrap_err().to_string();
        assert!(
            e.contains("recipe.kinematic_scale") && e.contains(shown),
            "{bad}: {e}"
        );
    }
    // The record keeps the scale only when it is not 1 (files without it read as 1).
    let rec = BlendJson::of(b(Some(2.0), Some(1.08)).unwrap(), 5.0).unwrap();
    let text = serde_json::to_string(&rec).unwrap();
    assert!(text.contains("\"accelerometer_scale\":1.08"), "{text}");
    let plain = BlendJson::of(b(Some(2.0), None).unwrap(), 5.0).unwrap();
    let text = serde_json::to_string(&plain).unwrap();
    assert!(!text.contains("accelerometer_scale"), "{text}");
    let back: BlendJson = serde_json::from_str(&text).unwrap();
    assert_eq!(back.accelerometer_scale, 1.0);
}

#[test]
fn a_spec_with_the_key_is_checked_by_every_observer_recipe() {
    // The three recipes' specs refuse the key without the lateral
    // acceleration and a bad value, naming the field (what `lpvev design`
    // reports with exit 2).
    let ch2: String = include_str!("../../../../examples/ch2_sliding_mode_observer.toml")
        .lines()
        .filter(|l| !l.starts_with("k_min") && !l.starts_with("k_max"))
        .map(|l| format!("{l}\n"))
        .collect();
    for example in [
        include_str!("../../../../examples/ch1_observer.toml").to_string(),
        ch2,
        include_str!("../../../../examples/ch3_finite_frequency_observer.toml").to_string(),
    ] {
        let check = |extra: &str| -> Result<(), String> {
            let text = example.replacen("[recipe]\n", &format!("[recipe]\n{extra}"), 1);
            let spec: DesignSpec = toml::from_str(&text).map_err(|e| e.to_string())?;
            spec.validate().map_err(|e| e.to_string())
        };
        check(&format!("{TWO}{BLEND}")).expect("a valid blended spec");
        let e = check(BLEND).unwrap_err();
        assert!(
            e.contains("recipe.kinematic_crossover") && e.contains("lateral_acceleration"),
            "{e}"
        );
        let e = check(&format!("{TWO}kinematic_crossover = -3.0\n")).unwrap_err();
        assert!(
            e.contains("recipe.kinematic_crossover") && e.contains("-3"),
            "{e}"
        );
    }
}

proptest! {
    #[test]
    fn any_crossover_and_measurements_never_panic_and_only_valid_ones_pass(
        k in proptest::option::of(proptest::num::f64::ANY),
        picked in proptest::collection::vec(0usize..3, 0..3),
    ) {
        let all = ["yaw_rate", "lateral_acceleration", "gps"];
        let chosen = picked.iter().map(|&i| all[i].to_string()).collect::<Vec<_>>();
        if let Ok(s) = measurement_set(Some(&chosen), None, 0.0) {
            let has_ay = chosen.iter().any(|c| c == "lateral_acceleration");
            match (crossover(k, &s), k) {
                (Ok(None), None) => {}
                (Ok(Some(x)), Some(y)) => {
                    prop_assert!(x == y && y.is_finite() && y > 0.0 && has_ay);
                }
                (Err(e), Some(y)) => {
                    prop_assert!(!(y.is_finite() && y > 0.0 && has_ay));
                    prop_assert!(e.to_string().contains("recipe.kinematic_crossover"));
                }
                other => prop_assert!(false, "{other:?}"),
            }
        }
    }

    #[test]
    fn any_record_is_checked_without_panic(
        crossover_radps in proptest::num::f64::ANY,
        v_min_mps in proptest::num::f64::ANY,
        accelerometer_scale in proptest::num::f64::ANY,
        with_ay in any::<bool>(),
    ) {
        let b = BlendJson { crossover_radps, v_min_mps, accelerometer_scale, roll_gravity: None, gnss: None };
        let outputs: &[Measurement] = if with_ay {
            &[Measurement::YawRate, Measurement::LateralAcceleration]
        } else {
            &[Measurement::YawRate]
        };
        let ok = |x: f64| x.is_finite() && x > 0.0;
        let valid = ok(crossover_radps) && ok(v_min_mps) && ok(accelerometer_scale) && with_ay;
        prop_assert_eq!(b.check(outputs).is_ok(), valid);
    }
}

/// A log of the single-track model in `(v_y, r)` with the tyre forces
/// `F_f = c_f (δ − (v_y + l_f r)/v_x)`, `F_r = −c_r (v_y − l_r r)/v_x`:
/// `v̇_y = (F_f + F_r)/m − v_x r`, `İ_z ṙ = l_f F_f − l_r F_r`, integrated
/// with RK4 on substeps of `h/10` and written every `h` for `seconds` with
/// `a_y = (F_f + F_r)/m` (so `a_y = v̇_y + v_x r` exactly) and
/// `β = v_y / v_x`, from `v_y = 0.02 v_x(0)`, `r = 0`.
fn single_track_log(v: &VehicleJson, h: f64, seconds: f64) -> String {
    let vx = |t: f64| 6.0 + 3.0 * (0.3 * t).sin();
    let delta = |t: f64| 0.03 * (1.3 * t).sin() + 0.02 * (0.45 * t).cos();
    let forces = |t: f64, x: [f64; 2]| {
        let u = vx(t);
        (
            v.cf * (delta(t) - (x[0] + v.lf * x[1]) / u),
            -v.cr * (x[0] - v.lr * x[1]) / u,
        )
    };
    let f = |t: f64, x: [f64; 2]| -> [f64; 2] {
        let (ff, fr) = forces(t, x);
        [
            (ff + fr) / v.m - vx(t) * x[1],
            (v.lf * ff - v.lr * fr) / v.iz,
        ]
    };
    let mut s = String::from("t,vx,delta,r,ay,beta\n");
    let mut x = [0.02 * vx(0.0), 0.0];
    let n = (seconds / h).round() as usize;
    let sub = h / 10.0;
    for k in 0..=n {
        let t = h * k as f64;
        let (ff, fr) = forces(t, x);
        s.push_str(&format!(
            "{t},{},{},{},{},{}\n",
            vx(t),
            delta(t),
            x[1],
            (ff + fr) / v.m,
            x[0] / vx(t)
        ));
        for m in 0..10 {
            x = crate::recipe::measurements_tests::rk4(&f, t + sub * m as f64, x, sub);
        }
    }
    s
}

fn columns(with_ay: bool) -> Columns {
    let mut t = String::from(
        "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"vx\"\n\
         [steering]\ncolumn = \"delta\"\n[reference]\nsideslip = { column = \"beta\" }\n",
    );
    if with_ay {
        t.push_str("[lateral_acceleration]\ncolumn = \"ay\"\nunit = \"m/s^2\"\n");
    }
    let map: ColumnMap = toml::from_str(&t).expect("map");
    map.resolve().expect("columns")
}

/// The column `name` of a replay.
fn column(rp: &Replay, name: &str) -> Vec<f64> {
    let k = rp.columns.iter().position(|c| c == name).expect(name);
    rp.rows.iter().map(|r| r[k]).collect()
}

/// The log's column `name`.
fn log_column(log: &str, name: &str) -> Vec<f64> {
    let mut lines = log.lines();
    let k = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == name)
        .unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

fn replay_of(obs: &mut dyn SideslipObserver, log: &str, range: (f64, f64)) -> Replay {
    let limits = Limits {
        range,
        pole_rate: None,
        mode: RangeMode::Include,
    };
    replay_with(
        Path::new("log.csv"),
        log,
        &columns(true),
        obs,
        true,
        false,
        limits,
    )
    .expect("replay")
}

/// `|u_{i+1} − u_i|` per row interval of the blend's driving term
/// `u = k v_x β + a_y − v_x r` of the log's truth: what holding it over
/// the interval changes (doubled: the variation inside an interval may
/// exceed the change between its ends).
fn hold_changes(log: &str, k: f64) -> Vec<f64> {
    let (vx, beta, ay, r) = (
        log_column(log, "vx"),
        log_column(log, "beta"),
        log_column(log, "ay"),
        log_column(log, "r"),
    );
    let u: Vec<f64> = (0..vx.len())
        .map(|i| k * vx[i] * beta[i] + ay[i] - vx[i] * r[i])
        .collect();
    u.windows(2).map(|w| 2.0 * (w[1] - w[0]).abs()).collect()
}

/// An observer that knows the log's sideslip: its estimate is the true
/// `β` of the row it has stepped to, `offset` added on the first row.
struct Exact {
    beta: Vec<f64>,
    row: usize,
    offset: f64,
}

impl SideslipObserver for Exact {
    fn estimate(&self) -> [f64; NX] {
        let e = if self.row == 0 { self.offset } else { 0.0 };
        [self.beta[self.row] + e, 0.0]
    }
    fn outputs(&self) -> &[Measurement] {
        &[Measurement::YawRate, Measurement::LateralAcceleration]
    }
    fn predicted(&self, _: f64, _: f64, _: f64) -> Result<[f64; MAX_OUTPUTS], RtError> {
        Ok([0.0; MAX_OUTPUTS])
    }
    fn advance(
        &mut self,
        _: f64,
        _: f64,
        _: f64,
        _: &Sensed,
        _: f64,
    ) -> Result<([f64; MAX_OUTPUTS], f64), RtError> {
        self.row += 1;
        Ok(([0.0; MAX_OUTPUTS], 0.0))
    }
}

fn vehicle() -> VehicleJson {
    VehicleJson {
        preset: "hand".into(),
        m: 1500.0,
        iz: 2500.0,
        lf: 1.2,
        lr: 1.5,
        cf: 80_000.0,
        cr: 90_000.0,
    }
}

#[test]
fn on_an_exact_anchor_the_blend_forgets_its_initial_error_like_exp_minus_kt() {
    // Hand-derived (docs/theory/kinematic_blend.md#filter): with eₐ = 0
    // after the first row and exact kinematics, e = v̂_y − v_y obeys
    // ė = −k e + n, n the hold error of the driving term over a row
    // (|n| ≤ N = max |Δu|).  The first interval's anchor carries the
    // initial error Δ, which the exact step keeps: e(t₁) = v_x(0) Δ; from
    // there e(t) = e^{−k (t − t₁)} v_x(0) Δ within N/k.
    let (k, h, offset) = (2.0, 1e-4, 0.05);
    let log = single_track_log(&vehicle(), h, 3.0);
    let beta = log_column(&log, "beta");
    let inner = Exact {
        beta: beta.clone(),
        row: 0,
        offset,
    };
    let record = BlendJson {
        crossover_radps: k,
        v_min_mps: 1.0,
        accelerometer_scale: 1.0,
        roll_gravity: None,
        gnss: None,
    };
    let mut obs = Kinematic::new(inner, Some(record));
    let rp = replay_of(&mut obs, &log, (1.0, 20.0));
    let (t, vx, bh) = (
        column(&rp, "t_s"),
        column(&rp, "vx_mps"),
        column(&rp, "beta_hat_rad"),
    );
    // The anchor column is the inner observer's own estimate.
    assert_eq!(column(&rp, "beta_observer_rad")[1..], beta[1..]);
    // The bound of the hold error, by the error equation over each
    // interval: r⁺ = φ r + (1 − φ) N_i / k, φ = e^{−kh}.
    let phi = (-k * h).exp();
    let n = hold_changes(&log, k);
    let e0 = vx[0] * offset;
    let (mut bound, mut worst) = (0.0f64, 0.0f64);
    for i in 1..t.len() {
        bound = phi * bound + (1.0 - phi) * n[i - 1] / k;
        // v̂_y = β̂ · v_x of the interval it was stepped with (row i − 1).
        let e = bh[i] * vx[i - 1] - beta[i] * vx[i];
        let want = e0 * (-k * (t[i] - t[1])).exp();
        assert!(
            (e - want).abs() <= bound + 1e-12 * e0,
            "t {}: {e} vs {want} ± {bound}",
            t[i]
        );
        worst = worst.max(bound);
    }
    assert!(worst < 1e-2 * e0, "the hold bound {worst} vs {e0}");
    // Three time constants later the error is e^{-6} of the initial one.
    let last = bh.len() - 1;
    let e_end = bh[last] * vx[last - 1] - beta[last] * vx[last];
    assert!(
        (e_end / e0 - (-k * (t[last] - t[1])).exp()).abs() < 0.01,
        "{e_end} vs {e0}"
    );
}

fn spec(example: &str, extra: &str) -> DesignSpec {
    toml::from_str(&example.replacen("[recipe]\n", &format!("[recipe]\n{extra}"), 1)).unwrap()
}

const CH1: &str = include_str!("../../../../examples/ch1_observer.toml");
const CH3: &str = include_str!("../../../../examples/ch3_finite_frequency_observer.toml");

fn designs(example: &str) -> (BicycleDesign, BicycleDesign) {
    let plain = bicycle_design(&spec(example, TWO)).expect("design");
    let blended = bicycle_design(&spec(example, &format!("{TWO}{BLEND}"))).expect("design");
    (plain, blended)
}

#[test]
fn a_blended_replay_converges_from_a_wrong_estimate_within_the_filter_bound() {
    // A chapter-1 and a chapter-3 design of the yaw rate and the lateral
    // acceleration, with and without the blend, replayed from β̂ = 0 on a
    // log that starts at β = 0.02.  Independent truths: the log's β; the
    // unblended design's own replay (the blend must not touch its inner
    // observer); and the bound of the error equation (docs/theory/kinematic_blend.md#filter),
    // |e(t)| ≤ e^{−k (t − t₁)} |e(t₁)| + max v_x |eₐ| + N/k in v_y.
    let k = 2.0;
    for example in [CH1, CH3] {
        let (plain, blended) = designs(example);
        assert_eq!(blended.data.gains, plain.data.gains);
        let log = single_track_log(&blended.data.vehicle, 1e-3, 10.0);
        let range = (blended.scheduling.v_min_mps, blended.scheduling.v_max_mps);
        let alone = replay_of(
            &mut crate::recipe::bicycle::blended(&plain).unwrap(),
            &log,
            range,
        );
        let rp = replay_of(
            &mut crate::recipe::bicycle::blended(&blended).unwrap(),
            &log,
            range,
        );
        assert!(!alone.columns.iter().any(|c| c == "beta_observer_rad"));
        assert_eq!(
            column(&rp, "beta_observer_rad"),
            column(&alone, "beta_hat_rad")
        );
        let (t, vx, bh, beta) = (
            column(&rp, "t_s"),
            column(&rp, "vx_mps"),
            column(&rp, "beta_hat_rad"),
            column(&rp, "beta_ref_rad"),
        );
        let ea = column(&rp, "beta_observer_error_rad");
        // The bound by the error equation over each interval (φ = e^{−kh}):
        // b⁺ = φ b + (1 − φ)(v_x |eₐ| + N_i/k) from b = |e(t₁)|.
        let phi = (-k * (t[1] - t[0])).exp();
        let n = hold_changes(&log, k);
        let mut b = (bh[1] * vx[0] - beta[1] * vx[1]).abs();
        for i in 1..t.len() {
            if i > 1 {
                let j = i - 1;
                b = phi * b + (1.0 - phi) * (vx[j] * ea[j].abs() + n[j] / k);
            }
            let e = (bh[i] * vx[i - 1] - beta[i] * vx[i]).abs();
            assert!(e <= b + 1e-12, "{} t {}: {e} > {b}", blended.recipe, t[i]);
        }
        // Converged: after 5 s the blend's sideslip error is a small part
        // of the initial 0.02 rad.
        let late = column(&rp, "beta_error_rad")[5000..]
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            late < 0.05 * 0.02,
            "{}: late β error {late}",
            blended.recipe
        );
        assert!(rp.metrics.contains_key("beta_observer_error_rms_rad"));
    }
}

#[test]
fn a_blended_design_is_refused_without_the_lateral_acceleration() {
    let d = bicycle_design(&spec(CH1, &format!("{TWO}{BLEND}"))).expect("design");
    let log = single_track_log(&d.data.vehicle, 1e-3, 1.0);
    let e = crate::recipe::bicycle::replay(
        Path::new("log.csv"),
        &log,
        &columns(false),
        &d,
        RangeMode::Include,
    )
    .err()
    .expect("no a_y column")
    .to_string();
    assert!(e.contains("[lateral_acceleration]"), "{e}");
    // A step without it is refused and leaves both the blend and the
    // observer as they were.
    let mut o = crate::recipe::bicycle::blended(&d).unwrap();
    let y = Sensed {
        r: 0.1,
        ay: Some(1.0),
        p: None,
        gnss: None,
    };
    o.advance(5.0, 0.0, 0.01, &y, 1e-3).unwrap();
    let (x, a) = (o.estimate(), o.anchor());
    let missing = Sensed {
        r: 0.1,
        ay: None,
        p: None,
        gnss: None,
    };
    assert_eq!(
        o.advance(5.0, 0.0, 0.01, &missing, 1e-3),
        Err(RtError::NonFinite)
    );
    assert_eq!((o.estimate(), o.anchor()), (x, a));
    assert!(o.advance(5.0, 0.0, f64::NAN, &y, 1e-3).is_err());
    assert_eq!((o.estimate(), o.anchor()), (x, a));
}

#[test]
fn the_design_file_carries_the_blend_only_when_set_and_reads_it_back_checked() {
    let (plain, blended) = designs(CH1);
    let path = Path::new("design.json");
    // The record: the spec's crossover and its lowest speed, 10 km/h.
    let b = blended.data.kinematic_blend.expect("a blend record");
    assert_eq!(b.crossover_radps, 2.0);
    assert!((b.v_min_mps - 10.0 / 3.6).abs() < 1e-12);
    assert!(plain.data.kinematic_blend.is_none());
    let plain_text = serde_json::to_string_pretty(&plain).unwrap();
    assert!(!plain_text.contains("kinematic"));
    let text = serde_json::to_string_pretty(&blended).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(value["kinematic_blend"]["crossover_radps"], 2.0);
    assert_eq!(value["spec"]["recipe"]["kinematic_crossover"], 2.0);
    let AnyDesign::Bicycle(back) = AnyDesign::from_text(path, &text).unwrap() else {
        panic!("a bicycle design");
    };
    assert_eq!(back.data.kinematic_blend, Some(b));
    for (from, to, field) in [
        (
            "\"crossover_radps\": 2.0",
            "\"crossover_radps\": -2.0",
            "kinematic_blend.crossover_radps",
        ),
        (
            "\"crossover_radps\": 2.0",
            "\"crossover_radps\": 2.0, \"x\": 1",
            "x",
        ),
    ] {
        let bad = text.replacen(from, to, 1);
        assert_ne!(bad, text);
        let e = AnyDesign::from_text(path, &bad).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let e = e.to_string();
        assert!(e.contains(field) && e.contains("design.json"), "{e}");
    }
    // The record on a design of the yaw rate alone is refused by name.
    let yaw_only = bicycle_design(&spec(CH1, "")).expect("design");
    let mut v = serde_json::to_value(&yaw_only).unwrap();
    v["kinematic_blend"] = serde_json::json!({"crossover_radps": 2.0, "v_min_mps": 3.0});
    let e = AnyDesign::from_text(path, &v.to_string())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("kinematic_blend") && e.contains("lateral acceleration"),
        "{e}"
    );
}

#[test]
fn a_blended_sliding_mode_observer_converges_and_keeps_its_observer() {
    // The chapter-2 observer with the lateral acceleration (exact
    // weights), blended: its replay from β̂ = 0 converges on the log, and
    // its inner observer is the unblended design's (the same gains).
    let ch2: String = include_str!("../../../../examples/ch2_sliding_mode_observer.toml")
        .lines()
        .filter(|l| !l.starts_with("k_min") && !l.starts_with("k_max"))
        .map(|l| format!("{l}\n"))
        .collect();
    let d = crate::recipe::detailed_design(&spec(&ch2, &format!("{TWO}{BLEND}"))).expect("design");
    let b = crate::recipe::sliding_mode_observer::kinematic_blend(&d).expect("a blend record");
    assert_eq!((b.crossover_radps, b.v_min_mps), (2.0, 1.0));
    let text = serde_json::to_string_pretty(&d).unwrap();
    let AnyDesign::Detailed(back) = AnyDesign::from_text(Path::new("d.json"), &text).unwrap()
    else {
        panic!("a detailed design");
    };
    assert_eq!(
        crate::recipe::sliding_mode_observer::kinematic_blend(&back),
        Some(b)
    );
    let log = single_track_log(&vehicle_of_ch2(), 1e-3, 10.0);
    let inner = crate::recipe::sliding_mode_observer::online::OnlineSmo::new(&d).unwrap();
    let range = inner.range();
    let mut alone = inner.clone();
    let mut blended = Kinematic::new(inner, Some(b));
    let limits = Limits {
        range,
        pole_rate: None,
        mode: RangeMode::Include,
    };
    let run = |obs: &mut dyn SideslipObserver| {
        replay_with(
            Path::new("log.csv"),
            &log,
            &columns(true),
            obs,
            true,
            true,
            limits,
        )
        .expect("replay")
    };
    let (ra, rb) = (run(&mut alone), run(&mut blended));
    assert_eq!(
        column(&rb, "beta_observer_rad"),
        column(&ra, "beta_hat_rad")
    );
    let late = column(&rb, "beta_error_rad")[5000..]
        .iter()
        .fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(late < 0.05 * 0.02, "late β error {late}");
    // The residual panel of the figure still finds the yaw-rate innovation.
    assert!(rb.columns.iter().any(|c| c == "innovation_radps"));
}

/// The bicycle numbers of the `egv_ch2` preset, as the chapter-1 design
/// of it writes them.
fn vehicle_of_ch2() -> VehicleJson {
    bicycle_design(&spec(CH1, "")).expect("design").data.vehicle
}
