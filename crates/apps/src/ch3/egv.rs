//! The electric ground vehicle of chapters 2 and 3 (`presets::egv_ch2_rp`
//! on the roll/pitch plant, `presets::egv_ch2` on the planar one), shared
//! by both chapters: the simulator's linearised reference values and the
//! chapter-3 model identification (Steps 1–3, cost (3.3)) whose result both
//! chapters design on — the book designs its chapter-2 observers on the
//! values identified in chapter 3.
//!
//! * [`axle_stiffness`], [`linear_model`]: the small-slip axle stiffness
//!   `2 K_y(F_z0)` of the simulator's tyre at the static axle load and
//!   reference friction (with the load-sensitive `K_y` where the tyre has
//!   one), with `m, I_z, l_f, l_r` of the preset — the reference ("true")
//!   values the identification is judged against, computed without it.
//! * [`identify_egv`]: the two simulated logs (band-limited random steering
//!   to 1.5 Hz, 0.02 rad RMS, random speed; default noisy sensors) and the
//!   identification of `(c_f, c_r, I_z)` on the first with the book's model
//!   (3.2) and cost (3.3) only (Nelder–Mead on `log θ`, two starts): the
//!   design model.  The same cost with the simulator's tyre relaxation,
//!   pneumatic trail, GPS sideslip path and a gyro bias in the model output
//!   ([`crate::ch3::identification`]) is run on the same log as a
//!   diagnostic of where the book model's error comes from; nothing designs
//!   on it (docs/theory/ch3.md#identification).  The second log is for validation.

use lpvev_lpv::model::BicycleParams;
use lpvev_vehicle::manoeuvre::{
    random_speed_profile, RandomSteer, RandomSteerConfig, SpeedProfile, SteerProfile, Steering,
};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::tyre::TyreParams;
use lpvev_vehicle::VehicleParams;

use crate::ch3::estimation::{simulate, Run};
use crate::ch3::identification::{identify, Identified, KnownConstants, Measurement};
use crate::error::AppError;

/// Weight λ of the cost (3.3) `[s]` (the default of docs/theory/ch3.md#defaults).
pub const LAMBDA: f64 = 1.0;

/// The simulator's small-slip axle stiffness `2 K_y(F_z0)` (`= 2·B·C·D`
/// of its Magic Formula) of an axle with static tyre load `fz`, and the same
/// by a central finite difference of the tyre's pure lateral force
/// (μ = μref): `(analytic, finite difference)` [N/rad].
pub fn axle_stiffness(t: &TyreParams, fz: f64) -> (f64, f64) {
    let h = 1e-6;
    let fd = (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / (2.0 * h);
    (2.0 * t.ky(fz, t.mu_ref), 2.0 * fd)
}

/// The tyre vertical stiffness of `p` for the wheel-speed v̂_x errors [N/m]:
/// the suspension's, or 150 kN/m (that of `egv_ch2_rp`) for the planar body.
pub fn tyre_vertical_stiffness(p: &VehicleParams) -> f64 {
    p.suspension
        .as_ref()
        .map(|s| s.tyre_vertical_stiffness)
        .filter(|k| k.is_finite())
        .unwrap_or(150_000.0)
}

/// The bicycle model of the simulated vehicle `p` in its linear regime
/// ([`crate::design_model::bicycle`]; for the EGV its stiffnesses equal
/// [`axle_stiffness`], checked in the tests).
pub fn linear_model(p: &VehicleParams) -> BicycleParams {
    crate::design_model::bicycle(p)
}

/// Default (noisy, seeded) sensors with the wheel-speed v̂_x errors of the
/// book's car for the tyre vertical stiffness `k_tyre` [N/m]
/// (`SensorConfig::with_wheel_speed_errors`); `filtered` low-pass filters
/// the gyro at 5 Hz as the book does for the chapter-3 observer (Part D).
/// Identification uses the unfiltered gyro: the filter's 32 ms lag is read
/// as yaw inertia (with it, I_z came out ≈ 50 % too large in a trial run).
pub fn sensors(seed: u64, filtered: bool, k_tyre: f64) -> SensorConfig {
    let mut s = SensorConfig {
        seed,
        ..SensorConfig::default()
    }
    .with_wheel_speed_errors(k_tyre);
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
    /// The same with the simulator's tyre relaxation and trail (diagnostic).
    pub known_sim: KnownConstants,
    /// The simulator's sideslip path and the gyro-bias parameter (diagnostic).
    pub meas: Measurement,
    /// The identified values: the book's model (3.2) and cost (3.3) as
    /// printed, measurements taken as they come (the design model).
    pub id: Identified,
    /// The same cost with the simulator's internals in the model output
    /// (`known_sim`, `meas`): a diagnostic, not designed on.
    pub id_internals: Identified,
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
/// identification log with the book's model (3.2) (see the module
/// documentation).  The logs do not depend on a quick/full mode, so both
/// chapters get the same values.
pub fn identify_egv(p: &VehicleParams) -> Result<EgvIdentification, AppError> {
    let kt = tyre_vertical_stiffness(p);
    let noisy = sensors(11, false, kt);
    // 300 s: the GPS sideslip noise (σ_v = 0.03 m/s, i.e. 3–8 mrad of β
    // against a β of ≈ 10 mrad RMS) sets the spread of the estimates; the
    // book model's structural error is larger (docs/theory/ch3.md#identification).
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
        sensors(12, false, kt),
    )?;
    let known_book = KnownConstants::book(p.m, p.lf, p.lr);
    // Diagnostic only: the simulator's internals put into the model output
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
    let id = identify(
        &known_book,
        &ident.log,
        LAMBDA,
        &STARTS,
        &Measurement::direct(),
    );
    let id_internals = identify(&known_sim, &ident.log, LAMBDA, &STARTS[..1], &meas);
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
        id_internals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_model_stiffness_is_the_simulator_tyre_slope() {
        for p in [
            lpvev_vehicle::presets::egv_ch2(),
            lpvev_vehicle::presets::egv_ch2_rp(),
        ] {
            linear_model_matches_the_tyre_slope(&p);
        }
    }

    fn linear_model_matches_the_tyre_slope(p: &VehicleParams) {
        // Independent of `axle_stiffness`: the slope of the simulator's
        // lateral tyre force at small slip (central difference, static load,
        // reference friction), times two tyres per axle.
        let model = linear_model(p);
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
        // The same as 2 K_y(F_z0) and the preset's stated values.
        let (cf_k, _) = axle_stiffness(&p.tyre_front, p.fz_static_front());
        let (cr_k, _) = axle_stiffness(&p.tyre_rear, p.fz_static_rear());
        assert!((model.cf - cf_k).abs() < 1e-9 * cf_k);
        assert!((model.cr - cr_k).abs() < 1e-9 * cr_k);
        assert!((model.cf - 55_400.0).abs() < 1e-6 && (model.cr - 80_000.0).abs() < 1e-6);
        // Understeer: the yaw rate observes the sideslip (A₂₁ ≠ 0, Assumption A1).
        let a21 = (model.lr * model.cr - model.lf * model.cf) / model.iz;
        assert!((a21 - (p.lr * 80_000.0 - p.lf * 55_400.0) / 769.0).abs() < 1e-9);
        assert!(a21 > 5.0, "A21 = {a21}");
    }
}
