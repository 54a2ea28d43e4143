//! The CommonRoad multi-body reference logs of parameter set 3 (VW Vanagon) in
//! `tests/data/commonroad/vehicle3/` and of its left/right-symmetric tyre variant in
//! `vehicle3_symmetric/` (written by `bench/commonroad/make_reference.py`, see the folders'
//! READMEs). The data's integrity and physical consistency are checked against kinematic
//! identities that hold for any vehicle model; two models built from the parameter file alone
//! are checked against the logs: lpvev's linear bicycle (set 3's mass, yaw inertia, axle
//! distances and tyre-derived cornering stiffnesses; steady-state yaw-rate and sideslip gains,
//! yaw-rate response at 0.5 Hz) and the quasi-static roll stiffness of the suspension and tyres
//! (docs/theory/simulator.md#commonroad-vehicle3).

use std::path::PathBuf;

use lpvev_vehicle::linear::bicycle_steady_state;
use lpvev_vehicle::presets;

/// The columns of every log, in order.
const COLUMNS: [&str; 10] = [
    "t_s",
    "delta_rad",
    "vx_mps",
    "vy_mps",
    "r_radps",
    "beta_rad",
    "ay_mps2",
    "roll_rad",
    "roll_rate_radps",
    "pitch_rad",
];

/// Sample interval of the logs `[s]`.
const DT: f64 = 0.01;

/// Relative rounding of the logged values (six significant digits).
const ROUND: f64 = 5e-6;

/// The published parameter set and its left/right-symmetric variant (tyre shifts zeroed).
const PUBLISHED: &str = "vehicle3";
const SYMMETRIC: &str = "vehicle3_symmetric";

/// Every log of `folder`: file stem and its length `[s]`.
fn expected_logs(folder: &str) -> Vec<(String, f64)> {
    let mut v = vec![("step_ay5_20".to_string(), 10.0)];
    for vx in [10, 20, 30] {
        v.push((format!("step_ay2_{vx}"), 10.0));
        if folder == PUBLISHED {
            v.push((format!("sine_0p5hz_{vx}"), 10.0));
            v.push((format!("sine_1p5hz_{vx}"), 10.0));
            v.push((format!("random_{vx}"), 14.0));
        }
    }
    if folder == PUBLISHED {
        v.push(("straight_20".into(), 8.0));
    }
    v
}

/// Every (folder, stem, length).
fn all_logs() -> Vec<(&'static str, String, f64)> {
    [PUBLISHED, SYMMETRIC]
        .into_iter()
        .flat_map(|f| expected_logs(f).into_iter().map(move |(s, l)| (f, s, l)))
        .collect()
}

fn data_dir(folder: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/commonroad")
        .join(folder)
}

/// One log, column-major.
struct Log {
    cols: Vec<Vec<f64>>,
}

impl Log {
    fn read(folder: &str, stem: &str) -> Log {
        let path = data_dir(folder).join(format!("{stem}.csv"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        assert_eq!(header, COLUMNS, "{folder}/{stem}.csv: header");
        let mut cols = vec![Vec::new(); COLUMNS.len()];
        for (k, line) in lines.enumerate() {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(
                fields.len(),
                COLUMNS.len(),
                "{folder}/{stem}.csv row {}: field count",
                k + 2
            );
            for (j, f) in fields.iter().enumerate() {
                let v: f64 = f.parse().unwrap_or_else(|_| {
                    panic!(
                        "{folder}/{stem}.csv row {} column {}: {f:?}",
                        k + 2,
                        COLUMNS[j]
                    )
                });
                assert!(
                    v.is_finite(),
                    "{folder}/{stem}.csv row {} column {}: {v}",
                    k + 2,
                    COLUMNS[j]
                );
                cols[j].push(v);
            }
        }
        Log { cols }
    }

    fn col(&self, name: &str) -> &[f64] {
        let j = COLUMNS.iter().position(|c| *c == name).expect("column");
        &self.cols[j]
    }

    /// Means of `names` over the samples with `t >= t_from`.
    fn mean_after(&self, t_from: f64, names: &[&str]) -> Vec<f64> {
        let t = self.col("t_s");
        let pick: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= t_from - 1e-9).collect();
        names
            .iter()
            .map(|n| {
                let c = self.col(n);
                pick.iter().map(|&k| c[k]).sum::<f64>() / pick.len() as f64
            })
            .collect()
    }
}

/// Parameter set 3 (or its variant) as written next to the logs of `folder`.
fn params(folder: &str) -> toml::Table {
    let path = data_dir(folder).join("params.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.parse::<toml::Table>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn value(t: &toml::Table, table: &str, key: &str) -> f64 {
    t[table][key]
        .as_float()
        .unwrap_or_else(|| panic!("params.toml [{table}] {key}: not a float"))
}

/// Every expected log exists with the ten columns, finite values, `t = k·DT` from 0 to its
/// length; the logged speed stays within 1 % of the file's reference speed (the generator's
/// speed controller); `beta = atan(vy/vx)` on every sample to the rounding of six digits.
#[test]
fn logs_have_the_columns_uniform_samples_and_beta_is_atan_vy_over_vx() {
    for (folder, stem, length) in all_logs() {
        let log = Log::read(folder, &stem);
        let stem = format!("{folder}/{stem}");
        let t = log.col("t_s");
        let n = (length / DT).round() as usize + 1;
        assert_eq!(t.len(), n, "{stem}: rows");
        for (k, tk) in t.iter().enumerate() {
            assert!((tk - k as f64 * DT).abs() < 1e-9, "{stem}: t[{k}] = {tk}");
        }
        let vref: f64 = stem.rsplit('_').next().unwrap().parse().unwrap();
        let (vx, vy, beta) = (log.col("vx_mps"), log.col("vy_mps"), log.col("beta_rad"));
        for k in 0..n {
            assert!(
                (vx[k] / vref - 1.0).abs() < 0.01,
                "{stem}: vx[{k}] = {}",
                vx[k]
            );
            let exact = (vy[k] / vx[k]).atan();
            let tol = 2.0 * ROUND * (beta[k].abs() + exact.abs()) + 1e-12;
            assert!(
                (beta[k] - exact).abs() <= tol,
                "{stem}: beta[{k}] = {} but atan(vy/vx) = {exact}",
                beta[k]
            );
        }
    }
}

/// `ay = dvy/dt + r·vx` (the lateral acceleration in the yaw-aligned frame), in integral form:
/// over every 1 s window (starts every 0.25 s), `vy(t+1) − vy(t)` equals the trapezoidal
/// integral of `ay − r·vx`. The bound, 4 mm/s, is the trapezoid rule's error over one jump `J` of
/// the integrand, `h·J/2`, with the largest jump the model makes — its camber-switched tyre
/// offsets flipping together (README), `J ≤ 2·p_vy1·g` = 0.73 m/s² — plus 0.3 mm/s for the
/// smooth part and the six-digit rounding; a mis-scaled or mis-signed column misses it by
/// orders of magnitude.
#[test]
fn lateral_acceleration_integrates_to_the_change_of_vy() {
    let p_vy1 = value(&params(PUBLISHED), "tire", "p_vy1");
    let tol = DT * p_vy1 * lpvev_vehicle::params::G + 3e-4;
    for (folder, stem, _) in all_logs() {
        let log = Log::read(folder, &stem);
        let stem = format!("{folder}/{stem}");
        let (vy, vx, r, ay) = (
            log.col("vy_mps"),
            log.col("vx_mps"),
            log.col("r_radps"),
            log.col("ay_mps2"),
        );
        let g: Vec<f64> = (0..vy.len()).map(|k| ay[k] - r[k] * vx[k]).collect();
        let w = (1.0 / DT).round() as usize;
        let mut worst = 0.0f64;
        for s in (0..vy.len() - w).step_by(w / 4) {
            let integral: f64 = (s..s + w).map(|k| 0.5 * DT * (g[k] + g[k + 1])).sum();
            worst = worst.max((vy[s + w] - vy[s] - integral).abs());
        }
        println!(
            "{stem}: worst |dvy - int(ay - r vx)| over 1 s = {worst:.2e} m/s (bound {tol:.1e})"
        );
        assert!(worst < tol, "{stem}: {worst} m/s");
    }
}

/// In the last 1.5 s of every step the response is steady: yaw rate and lateral acceleration
/// drift by less than 1 % between the two halves of the window, and `ay = vx·r` within 1 %
/// (dvy/dt → 0).
#[test]
fn steps_reach_a_steady_state_with_ay_equal_to_vx_times_r() {
    for (folder, stem, length) in all_logs() {
        if !stem.starts_with("step") {
            continue;
        }
        let log = Log::read(folder, &stem);
        let stem = format!("{folder}/{stem}");
        let names = ["r_radps", "ay_mps2", "vx_mps"];
        let early = log.mean_after(length - 1.5, &names);
        let late = log.mean_after(length - 0.75, &names);
        for i in 0..2 {
            assert!(
                (late[i] / early[i] - 1.0).abs() < 0.01,
                "{stem}: {} drifts {} -> {}",
                names[i],
                early[i],
                late[i]
            );
        }
        let (r, ay, vx) = (early[0], early[1], early[2]);
        println!("{stem}: ay {ay:.4} m/s^2, vx r {:.4} m/s^2", vx * r);
        assert!(
            (ay / (vx * r) - 1.0).abs() < 0.01,
            "{stem}: ay {ay}, vx r {}",
            vx * r
        );
    }
}

/// params.toml is parameter set 3: the masses add up (`m = m_s + m_uf + m_ur` to 1e-6; the
/// set's converted values differ by 0.7 g), every vehicle value has a unit, the values the
/// linear comparison uses are present and positive, and the symmetric variant differs from the
/// published set only in tyre coefficients that it sets to zero.
#[test]
fn params_are_set3_and_complete() {
    let t = params(PUBLISHED);
    let m = value(&t, "vehicle", "m");
    let parts =
        value(&t, "vehicle", "m_s") + value(&t, "vehicle", "m_uf") + value(&t, "vehicle", "m_ur");
    assert!((parts / m - 1.0).abs() < 1e-6, "m {m}, parts {parts}");
    let units = t["units"].as_table().expect("[units]");
    for key in t["vehicle"].as_table().expect("[vehicle]").keys() {
        assert!(units.contains_key(key), "params.toml: no unit for {key}");
    }
    for key in ["m", "I_z", "a", "b", "m_s", "m_uf", "m_ur"] {
        assert!(value(&t, "vehicle", key) > 0.0, "{key}");
    }
    assert!(
        value(&t, "tire", "p_ky1") < 0.0,
        "p_ky1 (CommonRoad's sign)"
    );
    let sym = params(SYMMETRIC);
    for table in ["vehicle", "steering", "longitudinal", "tire"] {
        let (a, b) = (t[table].as_table().unwrap(), sym[table].as_table().unwrap());
        assert_eq!(a.len(), b.len(), "[{table}] sizes");
        for (key, va) in a {
            let vb = &b[key];
            assert!(
                va == vb || (table == "tire" && vb.as_float() == Some(0.0)),
                "[{table}] {key}: {va} vs {vb}"
            );
        }
    }
}

/// The linear bicycle of set 3 at the logged speed: `m`, `I_z`, `l_f = a`, `l_r = b` (the MB
/// model's yaw balance takes the tyre forces about the sprung-mass CG at `a`, `b`), axle
/// stiffnesses `C = |p_ky1|·F_z0` per axle — the Magic Formula's slope `B C D = p_ky1 F_z` at zero
/// slip, summed over the two tyres — with the MB model's static axle loads
/// `F_z0,f = m_s g b/L + m_uf g`, `F_z0,r = m_s g a/L + m_ur g` (its `init_mb`).
fn bicycle_set3() -> (lpvev_vehicle::VehicleParams, f64, f64) {
    let t = params(PUBLISHED);
    let v = |k: &str| value(&t, "vehicle", k);
    let g = lpvev_vehicle::params::G;
    let l = v("a") + v("b");
    let fzf = v("m_s") * g * v("b") / l + v("m_uf") * g;
    let fzr = v("m_s") * g * v("a") / l + v("m_ur") * g;
    let ky = value(&t, "tire", "p_ky1").abs();
    let mut p = presets::cr_vehicle2();
    p.name = "commonroad_vehicle3_bicycle".into();
    p.m = v("m");
    p.iz = v("I_z");
    p.lf = v("a");
    p.lr = v("b");
    (p, ky * fzf, ky * fzr)
}

/// Steady-state gains of a `step_ay2` log (means over its last 1.5 s) and of the bicycle at the
/// logged speed: `(r/δ MB, r/δ bicycle, β/δ MB, β/δ bicycle)`.
fn step_gains(folder: &str, vx_ref: u32) -> [f64; 4] {
    let (p, cf, cr) = bicycle_set3();
    let stem = format!("step_ay2_{vx_ref}");
    let log = Log::read(folder, &stem);
    let m = log.mean_after(8.5, &["r_radps", "delta_rad", "vx_mps", "beta_rad"]);
    let (r, delta, vx, beta) = (m[0], m[1], m[2], m[3]);
    let ss = bicycle_steady_state(&p, vx, cf, cr);
    let k_mb = (vx / (p.wheelbase() * r / delta) - 1.0) / (vx * vx);
    println!(
        "{folder}/{stem}: r/delta MB {:.4} 1/s, bicycle {:.4} 1/s ({:+.2} %); K MB {k_mb:.2e}, \
         bicycle {:.2e} s^2/m^2; beta/delta MB {:.4}, bicycle {:.4} ({:+.1} %); Cf {cf:.0}, \
         Cr {cr:.0} N/rad",
        r / delta,
        ss.yaw_rate_gain,
        100.0 * (ss.yaw_rate_gain * delta / r - 1.0),
        ss.stability_factor,
        beta / delta,
        ss.sideslip_gain,
        100.0 * (ss.sideslip_gain * delta / beta - 1.0),
    );
    [r / delta, ss.yaw_rate_gain, beta / delta, ss.sideslip_gain]
}

/// Steady-state yaw-rate gain `r/δ` of the `step_ay2` logs at 10 and 20 m/s (a_y = 2 m/s², the
/// linear range), published set and symmetric variant, against the bicycle of
/// [`bicycle_set3`]. Set 3 is almost neutral-steer with these stiffnesses (`K v²` = 0.3 % at
/// 10 m/s, 1.2 % at 20 m/s), so the gain is close to `v/L` and the understeer term that the
/// tyre stiffnesses set is only `K v²/(1 + K v²)` of it. The bicycle leaves out the MB model's
/// roll (camber and, in the published set, the camber-switched tyre offsets), the tyre curves'
/// nonlinearity and the combined slip of the rear drive force; the tolerance, 1.5 %, admits an
/// error of the size of the whole understeer term at 20 m/s, and no more: a wrong wheelbase,
/// speed or column would exceed it.
#[test]
fn linear_bicycle_of_set3_predicts_the_steady_yaw_rate_gain() {
    for folder in [PUBLISHED, SYMMETRIC] {
        for vx in [10, 20] {
            let [g_mb, g_lin, _, _] = step_gains(folder, vx);
            assert!(
                (g_lin / g_mb - 1.0).abs() < 0.015,
                "{folder} {vx}: {g_mb} vs {g_lin}"
            );
        }
    }
}

/// Steady-state sideslip gain `β/δ` of the symmetric variant's `step_ay2` logs at 10 and 20 m/s
/// against the bicycle of [`bicycle_set3`]. Unlike `r/δ`, `β/δ = (l_r/L − m l_f v²/(L² C_r))/(1 +
/// K v²)` is a difference of two terms and sensitive to the rear stiffness: a relative error `ε`
/// of `C_r` moves it by `s·ε`, `s = m l_f v²/(L² C_r (1 + K v²))/|β/δ|`. At `a_y` = 2 m/s² the
/// rear tyres run at `α_r ≈ m a_y l_f/(L C_r)`, where the Magic Formula's secant stiffness is
/// below its slope by `ε = 1 − sin(C atan(Bα))/(C B α)` (`B = |p_ky1|/(p_cy1 p_dy1)`, `C =
/// p_cy1`); the tolerance is `1.5·s·ε + 1 %`. (The published set is not asserted: its
/// camber-switched offsets carry part of the lateral force and move `β/δ` by a large factor at
/// 20 m/s, printed by [`step_gains`].)
#[test]
fn linear_bicycle_of_set3_predicts_the_steady_sideslip_gain_of_the_symmetric_model() {
    let (p, cf, cr) = bicycle_set3();
    let t = params(SYMMETRIC);
    let (cy, dy) = (value(&t, "tire", "p_cy1"), value(&t, "tire", "p_dy1"));
    let b = value(&t, "tire", "p_ky1").abs() / (cy * dy);
    let l = p.wheelbase();
    for vx in [10, 20] {
        let [_, _, beta_mb, beta_lin] = step_gains(SYMMETRIC, vx);
        let v = f64::from(vx);
        let k = bicycle_steady_state(&p, v, cf, cr).stability_factor;
        let s = p.m * p.lf * v * v / (l * l * cr * (1.0 + k * v * v)) / beta_lin.abs();
        let alpha = p.m * 2.0 * p.lf / (l * cr);
        let eps = 1.0 - (cy * (b * alpha).atan()).sin() / (cy * b * alpha);
        let tol = 1.5 * s * eps + 0.01;
        println!(
            "symmetric {vx} m/s: sensitivity {s:.2}, secant deficit {eps:.4}, tolerance {tol:.4}"
        );
        assert!(
            (beta_lin / beta_mb - 1.0).abs() < tol,
            "{vx}: MB {beta_mb}, bicycle {beta_lin}"
        );
    }
}

/// Quasi-static roll angle of set 3 per unit lateral acceleration `[rad/(m/s²)]`, from params.toml
/// alone: per axle the suspension roll stiffness `K_s T²/2 − K_ts` (springs at the track width;
/// the auxiliary torsion stiffness enters the model's spring forces as `(φ − φ_u)K_ts/T` per side,
/// restoring because it is negative) in series with the tyres' `K_zt T²/2`; the sprung mass at
/// `h_s` above the roll axis at `h_ra` (0 for set 3), with gravity's overturning moment
/// `m_s g (h_s − h_ra) φ`: `φ/a_y = m_s (h_s − h_ra)/(K_f + K_r − m_s g (h_s − h_ra))`.
fn quasi_static_roll_gradient(t: &toml::Table) -> f64 {
    let v = |k: &str| value(t, "vehicle", k);
    let series = |a: f64, b: f64| a * b / (a + b);
    let axle = |ks: f64, kts: f64, track: f64| {
        series(
            ks * track * track / 2.0 - kts,
            v("K_zt") * track * track / 2.0,
        )
    };
    let kf = axle(v("K_sf"), v("K_tsf"), v("T_f"));
    let kr = axle(v("K_sr"), v("K_tsr"), v("T_r"));
    let arm = v("h_s") - 0.5 * (v("h_raf") + v("h_rar"));
    let g = lpvev_vehicle::params::G;
    v("m_s") * arm / (kf + kr - v("m_s") * g * arm)
}

/// The steady roll angle of every step (mean of its last 1.5 s) against the quasi-static
/// estimate of [`quasi_static_roll_gradient`] times the logged `a_y`: positive in these left
/// turns (right side down, ISO) and within 4 %. The estimate leaves out the shift of the tyre
/// loads by the lateral compliance (`K_lt F_z F_y` in the unsprung roll balance, about 1.2 % of
/// the roll at 2 m/s²) and the unsprung masses' own inertia moment (`m_u a_y R_w`, about 1 %).
#[test]
fn steady_roll_matches_the_quasi_static_roll_stiffness_of_the_parameters() {
    for (folder, stem, length) in all_logs() {
        if !stem.starts_with("step") {
            continue;
        }
        let grad = quasi_static_roll_gradient(&params(folder));
        let log = Log::read(folder, &stem);
        let m = log.mean_after(length - 1.5, &["roll_rad", "ay_mps2"]);
        let (roll, ay) = (m[0], m[1]);
        println!(
            "{folder}/{stem}: roll {roll:.5} rad at ay {ay:.3}; quasi-static {:.5} rad ({:+.2} %)",
            grad * ay,
            100.0 * (grad * ay / roll - 1.0)
        );
        assert!(roll > 0.0, "{folder}/{stem}: roll {roll}");
        assert!((grad * ay / roll - 1.0).abs() < 0.04, "{folder}/{stem}");
    }
}

/// Complex number `(re, im)` helpers for the frequency responses below.
fn cmul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

fn cdiv(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}

/// The phasor `s + j·c` of `y ≈ o + s sin(ω(t − t0)) + c cos(ω(t − t0))`, least squares over
/// `t ≥ t_from` (normal equations of the three-column basis, solved by Cramer's rule).
fn phasor(t: &[f64], y: &[f64], f: f64, t0: f64, t_from: f64) -> (f64, f64) {
    let mut n = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for (tk, yk) in t.iter().zip(y).filter(|(tk, _)| **tk >= t_from - 1e-9) {
        let w = 2.0 * std::f64::consts::PI * f * (tk - t0);
        let b = [1.0, w.sin(), w.cos()];
        for i in 0..3 {
            rhs[i] += b[i] * yk;
            for j in 0..3 {
                n[i][j] += b[i] * b[j];
            }
        }
    }
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let with = |col: usize| {
        let mut m = n;
        for (row, r) in m.iter_mut().zip(rhs) {
            row[col] = r;
        }
        det3(m) / det3(n)
    };
    (with(1), with(2))
}

/// Yaw-rate response `r/δ` of the 0.5 Hz sine logs at 10 and 20 m/s (the components at the steer
/// frequency after the first two periods) against the bicycle's frequency response
/// `[0 1](jωI − A)⁻¹B` with the parameters of [`bicycle_set3`]: within 3 % in gain and 2° in
/// phase. At 0.5 Hz the bicycle itself lies 1.3 % / 4.6 % in gain and 9° / 18° in phase from its
/// steady state, so the bound checks that the logs carry the yaw dynamics, not only the steady
/// gain; the margin covers the sway of the published tyre set and the roll coupling (camber,
/// load transfer) the bicycle lacks. The roll-to-`a_y` responses at 0.5 and 1.5 Hz are printed
/// as a baseline for roll models (no truth here to assert them against).
#[test]
fn linear_bicycle_of_set3_predicts_the_yaw_rate_response_at_half_a_hertz() {
    let (p, cf, cr) = bicycle_set3();
    for (f, stem) in [(0.5, "sine_0p5hz"), (1.5, "sine_1p5hz")] {
        for vx in [10, 20, 30] {
            let log = Log::read(PUBLISHED, &format!("{stem}_{vx}"));
            let t = log.col("t_s");
            let ph = |c: &str| phasor(t, log.col(c), f, 2.0, 2.0 + 2.0 / f);
            let g = cdiv(ph("r_radps"), ph("delta_rad"));
            let roll = cdiv(ph("roll_rad"), ph("ay_mps2"));
            let a = lpvev_vehicle::linear::bicycle(&p, f64::from(vx), cf, cr).a;
            let w = 2.0 * std::f64::consts::PI * f;
            let b = [cf / (p.m * f64::from(vx)), cf * p.lf / p.iz];
            let det = (
                cmul((-a[0][0], w), (-a[1][1], w)).0 - a[0][1] * a[1][0],
                cmul((-a[0][0], w), (-a[1][1], w)).1,
            );
            let gb = cdiv((-a[0][0] * b[1] + a[1][0] * b[0], w * b[1]), det);
            let (mag, mag_b) = (g.0.hypot(g.1), gb.0.hypot(gb.1));
            let (phase, phase_b) = (g.1.atan2(g.0).to_degrees(), gb.1.atan2(gb.0).to_degrees());
            println!(
                "{stem}_{vx}: r/delta MB {mag:.3} 1/s at {phase:.1} deg, bicycle {mag_b:.3} at \
                 {phase_b:.1} deg; roll/ay MB {:.5} rad/(m/s^2) at {:.1} deg",
                roll.0.hypot(roll.1),
                roll.1.atan2(roll.0).to_degrees()
            );
            if f == 0.5 && vx <= 20 {
                assert!(
                    (mag / mag_b - 1.0).abs() < 0.03,
                    "{stem}_{vx}: {mag} vs {mag_b}"
                );
                assert!(
                    (phase - phase_b).abs() < 2.0,
                    "{stem}_{vx}: {phase} vs {phase_b}"
                );
            }
        }
    }
}
