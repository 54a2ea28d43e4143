//! Tests of the online roll-gravity correction of the kinematic blend
//! (docs/theory/kinematic_blend.md#roll-online): the spec keys' errors, the
//! design-file record, and a drive whose accelerometer reads the gravity of
//! a known roll, against the hand-made truth `a_y` and against the same
//! observer fed the reading corrected outside it by `lpvev_rt`'s filter.

use lpvev_rt::roll_gravity::RollGravity;

use super::*;
use crate::recipe::measurements::measurement_set;
use crate::recipe::{bicycle_design, DesignSpec};

const CH1: &str = include_str!("../../../../examples/ch1_observer.toml");
const TWO: &str =
    "measurements = [\"yaw_rate\", \"lateral_acceleration\"]\nkinematic_crossover = 2.0\n";
const ROLL: &str = "roll_crossover = 0.5\nroll_gradient = 0.007\n";

fn spec(extra: &str) -> Result<DesignSpec, String> {
    let text = CH1.replacen("[recipe]\n", &format!("[recipe]\n{extra}"), 1);
    let spec: DesignSpec = toml::from_str(&text).map_err(|e| e.to_string())?;
    spec.validate().map_err(|e| e.to_string())?;
    Ok(spec)
}

#[test]
fn the_roll_keys_come_in_pairs_with_the_blend_and_finite_values() {
    spec(&format!("{TWO}{ROLL}")).expect("a valid spec");
    let refused = |extra: &str, field: &str, shown: &str| {
        let e = spec(extra).unwrap_err();
        assert!(e.contains(field) && e.contains(shown), "{extra}: {e}");
    };
    refused(
        &format!("{TWO}roll_crossover = 0.5\n"),
        "recipe.roll_crossover",
        "roll_gradient",
    );
    refused(
        &format!("{TWO}roll_gradient = 0.007\n"),
        "recipe.roll_gradient",
        "roll_crossover",
    );
    refused(
        &format!("measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n{ROLL}"),
        "recipe.roll_crossover",
        "kinematic_crossover",
    );
    refused(
        &format!("{TWO}roll_crossover = 0.0\nroll_gradient = 0.007\n"),
        "recipe.roll_crossover",
        "0",
    );
    refused(
        &format!("{TWO}roll_crossover = -1.0\nroll_gradient = 0.007\n"),
        "recipe.roll_crossover",
        "-1",
    );
    refused(
        &format!("{TWO}roll_crossover = nan\nroll_gradient = 0.007\n"),
        "recipe.roll_crossover",
        "NaN",
    );
    refused(
        &format!("{TWO}roll_crossover = 0.5\nroll_gradient = inf\n"),
        "recipe.roll_gradient",
        "inf",
    );
    // The record in the design file, read back checked.
    let d = bicycle_design(&spec(&format!("{TWO}{ROLL}")).unwrap()).expect("design");
    let r = d
        .data
        .kinematic_blend
        .and_then(|b| b.roll_gravity)
        .expect("a roll record");
    assert_eq!((r.crossover_radps, r.gradient_rad_per_mps2), (0.5, 0.007));
    let set = measurement_set(
        Some(&["yaw_rate".to_string(), "lateral_acceleration".to_string()]),
        None,
        0.0,
    )
    .unwrap();
    let mut bad = d.data.kinematic_blend.unwrap();
    bad.roll_gravity = Some(RollJson {
        crossover_radps: 0.0,
        gradient_rad_per_mps2: 0.007,
    });
    let e = bad
        .check(&set.outputs().iter().map(|o| o.quantity).collect::<Vec<_>>())
        .unwrap_err();
    assert!(
        e.contains("kinematic_blend.roll_gravity.crossover_radps"),
        "{e}"
    );
}

/// A drive at 20 m/s: `a_y = 4 sin(0.6 t) + 2 sin(2.1 t)` m/s², the body
/// rolled by `φ = K₀ a_y` (`K₀` = 0.007 rad per m/s²), the accelerometer
/// reading `a_m = a_y cos φ + g sin φ` and the gyro `p = φ̇ + 0.01` rad/s.
/// Rows `(t, a_y, a_m, p)` every millisecond for 40 s.
fn rolled_drive() -> Vec<[f64; 4]> {
    let k0 = 0.007;
    (0..40_000)
        .map(|i| {
            let t = 1e-3 * i as f64;
            let ay = 4.0 * (0.6 * t).sin() + 2.0 * (2.1 * t).sin();
            let ay_dot = 2.4 * (0.6 * t).cos() + 4.2 * (2.1 * t).cos();
            let phi = k0 * ay;
            let am = ay * phi.cos() + crate::lateral_acceleration::G * phi.sin();
            [t, ay, am, k0 * ay_dot + 0.01]
        })
        .collect()
}

#[test]
fn the_online_correction_removes_the_roll_gravity_and_feeds_blend_and_observer() {
    let d = bicycle_design(&spec(&format!("{TWO}{ROLL}")).unwrap()).expect("design");
    let mut plain_record = d.clone();
    if let Some(b) = plain_record.data.kinematic_blend.as_mut() {
        b.roll_gravity = None;
    }
    let mut rolled = crate::recipe::bicycle::blended(&d).unwrap();
    let mut outside = crate::recipe::bicycle::blended(&plain_record).unwrap();
    assert!(rolled.needs_roll_rate() && !outside.needs_roll_rate());
    // The reference: the reading corrected outside the observer by the
    // runtime filter with the static gradient of the reading,
    // K = K₀ / (1 + g K₀) to first order.
    let k0 = 0.007;
    let k = k0 / (1.0 + crate::lateral_acceleration::G * k0);
    let mut f = RollGravity::new(0.5, 0.007, crate::lateral_acceleration::G, 0.0).unwrap();
    let drive = rolled_drive();
    let (mut raw, mut corrected) = (Vec::new(), Vec::new());
    for (i, &[t, ay, am, p]) in drive.iter().enumerate() {
        let h = 1e-3;
        let c = rolled.corrected_ay(am).expect("a correction");
        let want = f.corrected(am).unwrap();
        assert_eq!(c, want, "row {i}: the correction the next step uses");
        let r = ay / 20.0;
        let with_p = Sensed {
            r,
            ay: Some(am),
            p: Some(p),
            gnss: None,
        };
        rolled.advance(20.0, 0.0, 0.0, &with_p, h).unwrap();
        let fed = Sensed {
            r,
            ay: Some(want),
            p: None,
            gnss: None,
        };
        outside.advance(20.0, 0.0, 0.0, &fed, h).unwrap();
        f.step(am, p, h).unwrap();
        // The same estimate: the blend and the observer both took the
        // corrected reading.
        assert_eq!(rolled.estimate(), outside.estimate(), "row {i}");
        assert_eq!(rolled.anchor(), outside.anchor(), "row {i}");
        if t >= 10.0 {
            raw.push(am - ay);
            corrected.push(c - ay);
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let (e_raw, e_cor) = (rms(&raw), rms(&corrected));
    eprintln!("a_y error after 10 s: raw reading {e_raw:.4e}, corrected {e_cor:.4e} m/s² (gradient {k:.5})");
    // The reading carries g K₀ a_y ≈ 6.9 % of a_y; the correction (gradient
    // 0.007 against the reading's 0.00658, a gyro bias of 0.01 rad/s) keeps
    // less than a tenth of it.
    assert!(e_raw > 0.2, "{e_raw}");
    assert!(e_cor < 0.1 * e_raw, "{e_cor} vs {e_raw}");
    // Without the roll rate the step is refused and leaves every state as it was.
    let before = (rolled.estimate(), rolled.anchor(), rolled.corrected_ay(1.0));
    let missing = Sensed {
        r: 0.0,
        ay: Some(1.0),
        p: None,
        gnss: None,
    };
    assert_eq!(
        rolled.advance(20.0, 0.0, 0.0, &missing, 1e-3).unwrap_err(),
        RtError::NonFinite
    );
    assert_eq!(
        (rolled.estimate(), rolled.anchor(), rolled.corrected_ay(1.0)),
        before
    );
}
