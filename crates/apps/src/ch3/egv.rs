//! The electric ground vehicle of chapters 2 and 3 (`presets::egv_ch2`),
//! shared by both chapters: the simulator's linear-regime reference values
//! and the chapter-3 model identification (Steps 1–3, cost (3.3)) whose
//! result both chapters design on — the book designs its chapter-2
//! observers on the values identified in chapter 3.
//!
//! * [`axle_stiffness`], [`linear_model`]: the small-slip axle stiffness
//!   `2·B·C·D = 2 cKy F_z0` of the simulator's Magic Formula at the static
//!   axle load and reference friction, with `m, I_z, l_f, l_r` of the preset
//!   — the reference ("true") values the identification is judged against,
//!   computed without the identification.
//! * [`identify_egv`]: the two simulated logs (band-limited random steering
//!   to 1.5 Hz, 0.02 rad RMS, random speed; default noisy sensors) and the
//!   identification of `(c_f, c_r, I_z)` on the first (Nelder–Mead on
//!   `log θ`, two starts), with the simulator's known tyre relaxation,
//!   pneumatic trail, GPS sideslip path and a gyro bias in the model output
//!   (see [`crate::ch3::identification`]), plus the book's model alone on the
//!   same log as the baseline.  The second log is for validation.

use lpvev_lpv::model::BicycleParams;
use lpvev_vehicle::manoeuvre::{
    random_speed_profile, RandomSteer, RandomSteerConfig, SpeedProfile, SteerProfile, Steering,
};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::tyre::{magic_formula, TyreParams};
use lpvev_vehicle::VehicleParams;

use crate::ch3::estimation::{simulate, Run};
use crate::ch3::identification::{identify, Identified, KnownConstants, Measurement};
use crate::error::AppError;

/// Weight λ of the cost (3.3) `[s]` (the default of docs/theory/ch3.md#defaults).
pub const LAMBDA: f64 = 1.0;

/// The simulator's small-slip axle stiffness `2·B·C·D` of an axle with
/// static tyre load `fz`, and the same by a central finite difference of
/// the Magic Formula (μ = μref): `(analytic, finite difference)` [N/rad].
pub fn axle_stiffness(t: &TyreParams, fz: f64) -> (f64, f64) {
    let d = t.pdy1 * fz;
    let c = t.pcy1;
    let b = t.cky * fz / (c * d);
    let e = t.pey1.min(1.0);
    let h = 1e-6;
    let fd = (magic_formula(h, b, c, d, e) - magic_formula(-h, b, c, d, e)) / (2.0 * h);
    (2.0 * b * c * d, 2.0 * fd)
}

/// The bicycle model of the simulated vehicle `p` in its linear regime
/// ([`crate::design_model::bicycle`]; for the EGV its stiffnesses equal
/// [`axle_stiffness`], checked in the tests).
pub fn linear_model(p: &VehicleParams) -> BicycleParams {
    crate::design_model::bicycle(p)
}

/// Default (noisy, seeded) sensors; `filtered` low-pass filters the gyro
/// at 5 Hz as the book does for the chapter-3 observer (Part D).
/// Identification uses the unfiltered gyro: the filter's 32 ms lag is read
/// as yaw inertia (with it, I_z came out ≈ 50 % too large in a trial run).
pub fn sensors(seed: u64, filtered: bool) -> SensorConfig {
    let mut s = SensorConfig {
        seed,
        ..SensorConfig::default()
    };
    if filtered {
        s.gyro.lowpass_hz = Some(5.0);
    }
    s
}

/// A run with band-limited random steering (`cutoff_hz`, RMS road-wheel
/// angle `rms_steer` `[rad]`, clipped at 0.28 rad) and a random speed
/// profile in `[v_lo, v_hi]` [m/s].
pub fn random_run(
    p: &VehicleParams,
    name: &str,
    seed: u64,
    duration: f64,
    (cutoff_hz, rms_steer): (f64, f64),
    (v_lo, v_hi): (f64, f64),
    sensors: SensorConfig,
) -> Result<Run, AppError> {
    let steer = RandomSteer::generate(&RandomSteerConfig {
        cutoff_hz,
        rms: rms_steer,
        clip: 0.28,
        duration,
        seed,
    })
    .map_err(AppError::simulation(name))?;
    let speed = random_speed_profile(v_lo, v_hi, 0.02, duration, seed)
        .map_err(AppError::simulation(name))?;
    let v0 = match &speed {
        SpeedProfile::Table(pts) => pts.first().map_or(v_lo, |p| p.1),
        _ => v_lo,
    };
    simulate(
        p,
        name,
        Steering::OpenLoop(SteerProfile::Random(steer)),
        speed,
        v0,
        duration,
        sensors,
    )
}

/// The identification excitation: random steering to 1.5 Hz (the yaw
/// dynamics' poles are at 2–4 Hz: at 0.4 Hz `I_z` is nearly unobservable
/// and absorbs every small model mismatch), 0.02 rad RMS road-wheel angle
/// (|a_y| ≤ 3.5 m/s², slip angles ≤ ≈ 0.02 rad: the tyres stay within
/// ≈ 4 % of linear at the peaks).
pub const EXCITATION: (f64, f64) = (1.5, 0.02);

/// Nelder–Mead starts `(c_f, c_r, I_z)` of the identification.
pub const STARTS: [[f64; 3]; 2] = [[30_000.0, 30_000.0, 400.0], [100_000.0, 120_000.0, 1500.0]];

/// The chapter-3 identification of the EGV and everything it used.
#[derive(Clone, Debug)]
pub struct EgvIdentification {
    /// The identification log (seed 11, 300 s, 4–10 m/s).
    pub ident: Run,
    /// The validation log (seed 12, 90 s, 3–10 m/s).
    pub valid: Run,
    /// The book's model constants (`m`, `l_f`, `l_r`; no trail, no lag).
    pub known_book: KnownConstants,
    /// The same with the simulator's known tyre relaxation and trail.
    pub known_sim: KnownConstants,
    /// The measurement path of the sideslip and the gyro-bias parameter.
    pub meas: Measurement,
    /// The identified values (with the known simulator effects).
    pub id: Identified,
    /// The book's model and cost as printed on the same log (baseline).
    pub id_book: Identified,
}

impl EgvIdentification {
    /// The identified bicycle model (`m`, `l_f`, `l_r` of `p`).
    pub fn model(&self, p: &VehicleParams) -> BicycleParams {
        BicycleParams {
            m: p.m,
            iz: self.id.iz,
            lf: p.lf,
            lr: p.lr,
            cf: self.id.cf,
            cr: self.id.cr,
        }
    }
}

/// Identifies `(c_f, c_r, I_z)` of the vehicle `p` from its simulated
/// identification log (see the module documentation).  The logs do not
/// depend on a quick/full mode, so both chapters get the same values.
pub fn identify_egv(p: &VehicleParams) -> Result<EgvIdentification, AppError> {
    let noisy = sensors(11, false);
    // 300 s: the GPS sideslip noise (σ_v = 0.03 m/s, i.e. 3–8 mrad of β
    // against a β of ≈ 10 mrad RMS) dominates the spread of the estimates;
    // with the `egv_ch2` preset (C_f 55 400, C_r 80 000 N/rad, I_z 769
    // kg·m²) the errors over seeds 11, 13, 14, 15, 16 of the 300 s log stay
    // within ±4.3 % (largest: I_z +4.22 % on seed 11, the one used; seeds
    // 13–16: c_f −3.5…−0.3 %, c_r −2.3…+0.9 %, I_z −0.3…+2.7 %).
    let ident = random_run(
        p,
        "identification",
        11,
        300.0,
        EXCITATION,
        (4.0, 10.0),
        noisy.clone(),
    )?;
    let valid = random_run(
        p,
        "validation",
        12,
        90.0,
        EXCITATION,
        (3.0, 10.0),
        sensors(12, false),
    )?;
    let known_book = KnownConstants::book(p.m, p.lf, p.lr);
    // The known physical effects of the simulator put into the model output
    // (see `identification`): tyre relaxation, pneumatic trail (brush model
    // a/3), the GPS sideslip path (10 Hz hold, latency) and a gyro bias.
    let known_sim = KnownConstants {
        trail_f: p.tyre_front.half_contact_length / 3.0,
        trail_r: p.tyre_rear.half_contact_length / 3.0,
        sigma_f: p.tyre_front.sigma_alpha,
        sigma_r: p.tyre_rear.sigma_alpha,
        ..known_book
    };
    let meas = Measurement {
        beta_latency: noisy.gps.latency,
        beta_held: true,
        gyro_bias: true,
    };
    let id = identify(&known_sim, &ident.log, LAMBDA, &STARTS, &meas);
    let id_book = identify(
        &known_book,
        &ident.log,
        LAMBDA,
        &STARTS[..1],
        &Measurement::direct(),
    );
    for (field, value) in [("c_f", id.cf), ("c_r", id.cr), ("I_z", id.iz)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(AppError::Other(format!(
                "EGV identification: {field} = {value} is not a positive number"
            )));
        }
    }
    Ok(EgvIdentification {
        ident,
        valid,
        known_book,
        known_sim,
        meas,
        id,
        id_book,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_model_stiffness_is_the_simulator_tyre_slope() {
        // Independent of `axle_stiffness`: the slope of the simulator's
        // lateral tyre force at small slip (central difference, static load,
        // reference friction), times two tyres per axle.
        let p = lpvev_vehicle::presets::egv_ch2();
        let model = linear_model(&p);
        let h = 1e-5;
        let slope = |t: &TyreParams, fz: f64| {
            (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / (2.0 * h)
        };
        let cf_fd = 2.0 * slope(&p.tyre_front, p.fz_static_front());
        let cr_fd = 2.0 * slope(&p.tyre_rear, p.fz_static_rear());
        assert!(
            (model.cf - cf_fd).abs() < 1e-6 * cf_fd,
            "{} vs {cf_fd}",
            model.cf
        );
        assert!(
            (model.cr - cr_fd).abs() < 1e-6 * cr_fd,
            "{} vs {cr_fd}",
            model.cr
        );
        assert_eq!(
            (model.m, model.iz, model.lf, model.lr),
            (p.m, p.iz, p.lf, p.lr)
        );
        // The same as the Magic Formula's 2·B·C·D and the preset's stated values.
        let (cf_bcd, _) = axle_stiffness(&p.tyre_front, p.fz_static_front());
        let (cr_bcd, _) = axle_stiffness(&p.tyre_rear, p.fz_static_rear());
        assert!((model.cf - cf_bcd).abs() < 1e-9 * cf_bcd);
        assert!((model.cr - cr_bcd).abs() < 1e-9 * cr_bcd);
        assert!((model.cf - 55_400.0).abs() < 1e-6 && (model.cr - 80_000.0).abs() < 1e-6);
        // Understeer: the yaw rate observes the sideslip (A₂₁ ≠ 0, Assumption A1).
        let a21 = (model.lr * model.cr - model.lf * model.cf) / model.iz;
        assert!((a21 - (0.808 * 80_000.0 - 1.082 * 55_400.0) / 769.0).abs() < 1e-9);
        assert!(a21 > 5.0, "A21 = {a21}");
    }
}
