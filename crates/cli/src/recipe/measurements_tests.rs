//! Tests of the observer recipes with the lateral acceleration as a
//! second output: the written output map against the hand-derived one,
//! and replays of logs made by an independent integration of the design
//! model.

use std::path::Path;

use crate::recipe::bicycle::online::{OnlineObserver, Weights};
use crate::recipe::design_file::BicycleDesign;
use crate::recipe::sample_rate::RangeMode;
use crate::recipe::{bicycle_design, DesignSpec};
use crate::spec::columns::ColumnMap;

const TWO: &str = "measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n";

/// An example spec with `extra` added to its `[recipe]` table.
fn spec(example: &str, extra: &str) -> DesignSpec {
    let text = example.replacen("[recipe]\n", &format!("[recipe]\n{extra}"), 1);
    toml::from_str(&text).expect("spec")
}

fn ch1(extra: &str) -> BicycleDesign {
    bicycle_design(&spec(
        include_str!("../../../../examples/ch1_observer.toml"),
        extra,
    ))
    .expect("design")
}

fn ch3(extra: &str) -> BicycleDesign {
    bicycle_design(&spec(
        include_str!("../../../../examples/ch3_finite_frequency_observer.toml"),
        extra,
    ))
    .expect("design")
}

#[test]
fn the_written_output_map_blends_to_the_hand_derived_lateral_acceleration() {
    // Independent truth: a_y = (F_yf + F_yr)/m of the linear bicycle model,
    // −(C_f + C_r)/m β + (C_r l_r − C_f l_f)/(m vx) r + C_f/m δ
    // (docs/theory/ch1.md#measurements), from the design file's own
    // vehicle numbers, against the runtime blend of the written vertices.
    for d in [ch1(TWO), ch3(TWO)] {
        assert_eq!(d.data.outputs, ["r_meas_radps", "ay_meas_mps2"]);
        let v = &d.data.vehicle;
        let w = Weights::new(&d.scheduling).unwrap();
        let (lo, hi) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
        for k in 0..=40 {
            let vx = lo + (hi - lo) * k as f64 / 40.0;
            let eta = w.eta(vx).unwrap();
            let blend =
                |f: &dyn Fn(usize) -> f64| -> f64 { (0..d.nv()).map(|j| eta[j] * f(j)).sum() };
            let c = |i: usize, j: usize| blend(&|n| d.data.vertices[n].c[i][j]);
            let dd = |i: usize, j: usize| blend(&|n| d.data.vertices[n].d.as_ref().unwrap()[i][j]);
            let want = [
                -(v.cf + v.cr) / v.m,
                (v.cr * v.lr - v.cf * v.lf) / (v.m * vx),
                v.cf / v.m,
            ];
            let got = [c(1, 0), c(1, 1), dd(1, 1)];
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-9 * w.abs(),
                    "{} vx {vx}: {got:?} vs {want:?}",
                    d.recipe
                );
            }
            // The yaw rate row: r, no feedthrough; the yaw moment never feeds through.
            let yaw = [c(0, 0), c(0, 1) - 1.0, dd(0, 0), dd(0, 1), dd(1, 0)];
            assert!(yaw.iter().all(|x| x.abs() < 1e-12), "{yaw:?}");
        }
    }
}

/// A log of the design model itself: `ẋ = A(vx) x + B(vx) δ` integrated
/// with RK4 on 0.1-ms substeps (an integrator independent of the
/// observer's exact hold), sampled every 1 ms, from `x(0) = [0.02, 0]`,
/// with `a_y = C x + D δ` written with the gravity `g sin φ` of a roll
/// angle `φ(t)` added, as a rolled accelerometer reads it.
fn model_log(d: &BicycleDesign) -> String {
    let v = &d.data.vehicle;
    let (m, iz, lf, lr, cf, cr) = (v.m, v.iz, v.lf, v.lr, v.cf, v.cr);
    let vx = |t: f64| 6.0 + 3.0 * (0.3 * t).sin();
    let delta = |t: f64| 0.03 * (1.3 * t).sin() + 0.02 * (0.45 * t).cos();
    let phi = |t: f64| 0.02 * (0.9 * t).sin();
    let f = |t: f64, x: [f64; 2]| -> [f64; 2] {
        let u = vx(t);
        [
            -(cf + cr) / (m * u) * x[0]
                + ((cr * lr - cf * lf) / (m * u * u) - 1.0) * x[1]
                + cf / (m * u) * delta(t),
            (cr * lr - cf * lf) / iz * x[0] - (cf * lf * lf + cr * lr * lr) / (iz * u) * x[1]
                + cf * lf / iz * delta(t),
        ]
    };
    let mut s = String::from("t,vx,delta,r,ay,phi,beta\n");
    let mut x = [0.02, 0.0];
    let h = 1e-4;
    for k in 0..=10_000 {
        let t = 1e-3 * k as f64;
        let u = vx(t);
        let ay = -(cf + cr) / m * x[0] + (cr * lr - cf * lf) / (m * u) * x[1] + cf / m * delta(t);
        let reading = ay + crate::lateral_acceleration::G * phi(t).sin();
        s.push_str(&format!(
            "{t},{u},{},{},{reading},{},{}\n",
            delta(t),
            x[1],
            phi(t),
            x[0]
        ));
        for n in 0..10 {
            x = rk4(&f, t + h * n as f64, x, h);
        }
    }
    s
}

/// One classical Runge–Kutta step of `ẋ = f(t, x)` over `h` (the test
/// logs' integrator, shared with the kinematic-blend tests).
pub(crate) fn rk4(f: &impl Fn(f64, [f64; 2]) -> [f64; 2], t: f64, x: [f64; 2], h: f64) -> [f64; 2] {
    let k1 = f(t, x);
    let k2 = f(
        t + h / 2.0,
        [x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]],
    );
    let k3 = f(
        t + h / 2.0,
        [x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]],
    );
    let k4 = f(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

fn columns(with_ay: bool, roll: bool) -> crate::spec::columns::Columns {
    let mut t = String::from(
        "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"vx\"\n\
         [steering]\ncolumn = \"delta\"\n[reference]\nsideslip = { column = \"beta\" }\n",
    );
    if with_ay {
        t.push_str("[lateral_acceleration]\ncolumn = \"ay\"\nunit = \"m/s^2\"\n");
    }
    if roll {
        t.push_str("[roll_angle]\ncolumn = \"phi\"\nunit = \"rad\"\n");
    }
    let map: ColumnMap = toml::from_str(&t).expect("map");
    map.resolve().expect("columns")
}

fn beta_errors(d: &BicycleDesign, log: &str, roll: bool) -> Vec<f64> {
    let rp = crate::recipe::bicycle::replay(
        Path::new("model.csv"),
        log,
        &columns(true, roll),
        d,
        RangeMode::Include,
    )
    .expect("replay");
    let k = rp
        .columns
        .iter()
        .position(|c| c == "beta_error_rad")
        .unwrap();
    rp.rows.iter().map(|r| r[k]).collect()
}

#[test]
fn a_replay_with_the_lateral_acceleration_converges_on_a_log_of_the_design_model() {
    // On an exact log of the model (roll gravity removed by the map's
    // roll column) every stable observer's error decays; with the second
    // output the sideslip error must be gone well within the 10 s.
    for d in [ch1(TWO), ch3(TWO)] {
        let log = model_log(&d);
        let e = beta_errors(&d, &log, true);
        // After 5 s only the error of holding δ and vx over each 1-ms row
        // is left (of order h·δ̇ ≈ 1e-5 of the 0.02 initial error).
        let late = e[5000..].iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(late < 2e-3 * 0.02, "{}: late β error {late}", d.recipe);
        // Without the roll correction the accelerometer's g sin φ is read
        // as lateral acceleration: the error stays.
        let biased = beta_errors(&d, &log, false);
        let late_biased = biased[5000..].iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            late_biased > 10.0 * late,
            "{}: {late_biased} vs {late}",
            d.recipe
        );
    }
}

#[test]
fn a_design_with_the_lateral_acceleration_needs_its_column() {
    let d = ch1(TWO);
    let log = model_log(&d);
    let e = crate::recipe::bicycle::replay(
        Path::new("model.csv"),
        &log,
        &columns(false, false),
        &d,
        RangeMode::Include,
    )
    .err()
    .expect("no a_y column")
    .to_string();
    assert!(e.contains("[lateral_acceleration]"), "{e}");
    // The online block refuses a step without it.
    let mut o = OnlineObserver::new(&d).unwrap();
    use crate::recipe::sideslip::SideslipObserver;
    let y = crate::recipe::measurements::Sensed {
        r: 0.0,
        ay: None,
        p: None,
        gnss: None,
    };
    assert!(o.advance(10.0, 0.0, 0.0, &y, 1e-3).is_err());
}

#[test]
fn the_sliding_mode_observer_with_the_lateral_acceleration_takes_exact_weights() {
    let text = include_str!("../../../../examples/ch2_sliding_mode_observer.toml");
    let e =
        toml::from_str::<DesignSpec>(&text.replacen("[recipe]\n", &format!("[recipe]\n{TWO}"), 1))
            .map_err(|e| e.to_string())
            .and_then(|s| s.validate().map_err(|e| e.to_string()));
    // The example sets k_min/k_max: refused with the reason.
    let e = e.expect_err("k range with a_y");
    assert!(e.contains("k_min") && e.contains("exact weights"), "{e}");
}

#[test]
fn the_sliding_mode_observer_with_the_lateral_acceleration_converges_on_a_log_of_its_model() {
    use crate::recipe::log_replay::{replay_with, Limits};
    use crate::recipe::sliding_mode_observer::online::OnlineSmo;
    let text: String = include_str!("../../../../examples/ch2_sliding_mode_observer.toml")
        .lines()
        .filter(|l| !l.starts_with("k_min") && !l.starts_with("k_max"))
        .map(|l| format!("{l}\n"))
        .collect();
    let spec: DesignSpec =
        toml::from_str(&text.replacen("[recipe]\n", &format!("[recipe]\n{TWO}"), 1)).unwrap();
    let d = crate::recipe::detailed_design(&spec).expect("design");
    // The log of the chapter-1 observer's model: the same vehicle
    // (egv_ch2) and bicycle equations, on 3–9 m/s inside [1, 10] m/s.
    let log = model_log(&ch1(TWO));
    let mut obs = OnlineSmo::new(&d).unwrap();
    let limits = Limits {
        range: obs.range(),
        pole_rate: None,
        mode: RangeMode::Include,
    };
    let rp = replay_with(
        Path::new("model.csv"),
        &log,
        &columns(true, true),
        &mut obs,
        true,
        true,
        limits,
    )
    .expect("replay");
    let k = rp
        .columns
        .iter()
        .position(|c| c == "beta_error_rad")
        .unwrap();
    assert!(rp.columns.iter().any(|c| c == "innovation_ay_mps2"));
    let late = rp.rows[5000..]
        .iter()
        .fold(0.0f64, |a, r| a.max(r[k].abs()));
    assert!(late < 2e-3 * 0.02, "late β error {late}");
}

#[test]
fn the_observer_recipe_with_the_benchmark_settings_designs_the_benchmark_observer() {
    // The acceptance benchmark (docs/theory/sideslip_benchmark.md) designs
    // with lpvev-apps' ObserverSettings; a spec with the same keys must
    // give the same gains, so its numbers are the recipe's.
    use lpvev_apps::sideslip_benchmark::{design, Designed, ObserverSettings, Outputs, Recipe};
    let s = ObserverSettings::default();
    let text = format!(
        "[vehicle]\npreset = \"cr_vehicle3\"\n[scheduling]\nv_min = {}\nv_max = {}\npolytope = \"chord\"\n\
         [recipe]\nkind = \"observer\"\noutput = \"sideslip\"\n{TWO}noise_weights = [{}, {}]\n\
         disturbance = {{ steering = {}, axle_force = {} }}\n",
        s.v_range.0,
        s.v_range.1,
        s.noise_yaw_rate,
        s.noise_lateral_acceleration,
        s.disturbance.steering,
        s.disturbance.axle_force
    );
    let spec: DesignSpec = toml::from_str(&text).unwrap();
    spec.validate().unwrap();
    let d = bicycle_design(&spec).unwrap();
    let v = &d.data.vehicle;
    let model = lpvev_lpv::model::BicycleParams {
        m: v.m,
        iz: v.iz,
        lf: v.lf,
        lr: v.lr,
        cf: v.cf,
        cr: v.cr,
    };
    let Designed::Luenberger { gains, .. } = design(
        Recipe::Observer,
        Outputs::YawRateAndLateralAcceleration,
        &model,
        &s,
    )
    .unwrap() else {
        panic!("a Luenberger design");
    };
    assert_eq!(gains.len(), d.nv());
    for (j, l) in gains.iter().enumerate() {
        for r in 0..2 {
            for c in 0..2 {
                let (a, b) = (l[(r, c)], d.data.gains[j][r][c]);
                assert!(
                    (a - b).abs() <= 1e-6 * a.abs().max(1e-9),
                    "L{j}[{r}][{c}]: {a} vs {b}"
                );
            }
        }
    }
}
