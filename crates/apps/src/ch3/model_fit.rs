//! Step 1, identify: the simulator's reference values, the identification
//! of `(c_f, c_r, I_z)` by the cost (3.3) on the shared log
//! ([`crate::ch3::egv::identify_egv`]), its validation on the second log and the
//! same identification on noise-free measurements (model-structure error
//! without the sensor noise).  See `docs/theory/ch3.md`.

use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;

use super::estimation::Run;
use super::identification::{self, fit, identify, Identified, Measurement};
use crate::ch3::egv::{self, random_run, LAMBDA};
use crate::error::AppError;
use crate::metrics::rms;
use crate::ChapterOutput;

/// The simulator's reference values, independent of the identification.
pub(super) struct Truth {
    /// Front axle stiffness `2·B·C·D` at the static load [N/rad].
    pub cf: f64,
    /// Rear axle stiffness [N/rad].
    pub cr: f64,
    /// Yaw inertia [kg·m²].
    pub iz: f64,
    /// The front stiffness from a finite difference of the Magic Formula.
    pub cf_fd: f64,
    /// The rear stiffness from a finite difference.
    pub cr_fd: f64,
}

/// Everything the identification step finds.
pub(super) struct ModelFit {
    /// Reference values.
    pub truth: Truth,
    /// The identification log.
    pub ident: Run,
    /// The validation log.
    pub valid: Run,
    /// Identified with the known simulator effects (default sensors).
    pub id: Identified,
    /// The book's model alone on the same log.
    pub id_book: Identified,
    /// Identified on noise-free measurements.
    pub clean: Identified,
    /// Model output `(β, ω)` on the identification log.
    pub on_ident: (Vec<f64>, Vec<f64>),
    /// Model output `(β, ω)` on the validation log.
    pub on_valid: (Vec<f64>, Vec<f64>),
    /// Cost (3.3) of the identified values on the validation log.
    pub val_cost: f64,
    /// Cost (3.3) at the reference values on the identification log.
    pub cost_at_truth: f64,
    /// Fit of the model's β to the true β on the validation log.
    pub fit_val_true_beta: f64,
    /// Fits `(β, ω)` on the identification log.
    pub fit_id: (f64, f64),
    /// Fits `(β, ω)` on the validation log.
    pub fit_val: (f64, f64),
    /// RMS errors `(β, ω)` on the validation log.
    pub val_rms: (f64, f64),
}

/// `100 (got − want)/want`.
pub(super) fn err_pct(got: f64, want: f64) -> f64 {
    100.0 * (got - want) / want
}

impl ModelFit {
    /// The errors of `(c_f, c_r, I_z)` of `id` against the reference [%].
    pub fn errors(&self, id: &Identified) -> (f64, f64, f64) {
        (
            err_pct(id.cf, self.truth.cf),
            err_pct(id.cr, self.truth.cr),
            err_pct(id.iz, self.truth.iz),
        )
    }
}

/// `a − b` element by element.
pub(super) fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>()
}

/// Runs the identification step on the vehicle `p`.
pub(super) fn identify_model(p: &VehicleParams) -> Result<ModelFit, AppError> {
    // --- Reference values from the simulator's tyres -----------------------
    let (cf_true, cf_fd) = egv::axle_stiffness(&p.tyre_front, p.fz_static_front());
    let (cr_true, cr_fd) = egv::axle_stiffness(&p.tyre_rear, p.fz_static_rear());
    let iz_true = p.iz;

    // --- Identification (Steps 1–3), shared with chapter 2 -----------------
    let egv::EgvIdentification {
        ident,
        valid,
        known_sim,
        meas,
        id,
        id_book,
        ..
    } = egv::identify_egv(p)?;
    let (excitation, starts) = (egv::EXCITATION, egv::STARTS);
    let theta = [id.cf, id.cr, id.iz];
    let sim_b = |th: [f64; 3], log: &identification::Log| {
        identification::simulate_from(th, &known_sim, log, id.gyro_bias)
    };
    let (b_id, r_id) = sim_b(theta, &ident.log);
    let (b_val, r_val) = sim_b(theta, &valid.log);
    // The log's gyro bias is re-used on the second log (same sensor type,
    // its own bias draw; the ω fit shows any difference).
    let r_id_meas: Vec<f64> = ident.log.r.iter().map(|r| r - id.gyro_bias).collect();
    let r_val_meas: Vec<f64> = valid.log.r.iter().map(|r| r - id.gyro_bias).collect();
    let cost_of = |th: [f64; 3], log: &identification::Log| {
        identification::cost_with(
            th,
            id.gyro_bias,
            &known_sim,
            log,
            LAMBDA,
            &meas,
            &identification::beta_instants(log, &meas),
        )
    };
    let val_cost = cost_of(theta, &valid.log);
    let cost_at_truth = cost_of([cf_true, cr_true, iz_true], &ident.log);
    let fit_val_true_beta = fit(&valid.beta_true, &b_val);
    let fit_id = (fit(&ident.log.beta, &b_id), fit(&r_id_meas, &r_id));
    let fit_val = (fit(&valid.log.beta, &b_val), fit(&r_val_meas, &r_val));
    let val_rms = (
        rms(&diff(&valid.log.beta, &b_val)),
        rms(&diff(&r_val_meas, &r_val)),
    );
    // The same identification on noise-free measurements of the same
    // manoeuvre isolates the model-structure error from the sensor noise.
    let ident_clean = random_run(
        p,
        "identification (noise-free sensors)",
        11,
        120.0,
        excitation,
        (4.0, 10.0),
        SensorConfig::ideal(),
    )?;
    let meas_clean = Measurement {
        beta_latency: SensorConfig::ideal().gps.latency,
        beta_held: true,
        gyro_bias: false,
    };
    let clean = identify(&known_sim, &ident_clean.log, LAMBDA, &starts, &meas_clean);
    Ok(ModelFit {
        truth: Truth {
            cf: cf_true,
            cr: cr_true,
            iz: iz_true,
            cf_fd,
            cr_fd,
        },
        ident,
        valid,
        id,
        id_book,
        clean,
        on_ident: (b_id, r_id),
        on_valid: (b_val, r_val),
        val_cost,
        cost_at_truth,
        fit_val_true_beta,
        fit_id,
        fit_val,
        val_rms,
    })
}

impl ModelFit {
    /// The identification checks: within 5 % with default and noise-free
    /// sensors, the reference stiffness against its finite difference, and
    /// the fit on the validation log.
    pub fn check(&self, out: &mut ChapterOutput) {
        let (id, idc) = (&self.id, &self.clean);
        let (cf_true, cr_true, iz_true) = (self.truth.cf, self.truth.cr, self.truth.iz);
        let (cf_fd, cr_fd) = (self.truth.cf_fd, self.truth.cr_fd);
        let (cf_e, cr_e, iz_e) = self.errors(id);
        let (cfb_e, crb_e, izb_e) = self.errors(&self.id_book);
        let (cfc_e, crc_e, izc_e) = self.errors(idc);
        let (fit_val, fit_val_true_beta, val_rms) =
            (self.fit_val, self.fit_val_true_beta, self.val_rms);
        out.check(
            "identification_within_5_percent_noisy_sensors",
            cf_e.abs() < 5.0 && cr_e.abs() < 5.0 && iz_e.abs() < 5.0,
            format!(
                "default sensors (GPS 10 Hz, 50 ms latency; gyro noise and bias): c_f {:.0} vs {cf_true:.0} ({cf_e:+.2} %), \
                 c_r {:.0} vs {cr_true:.0} ({cr_e:+.2} %), I_z {:.1} vs {iz_true:.1} ({iz_e:+.2} %); gyro bias {:.2} mrad/s; \
                 cost {:.4} ≤ at the reference values {:.4} rad·s (book model alone: {cfb_e:+.2} %, {crb_e:+.2} %, {izb_e:+.2} %)",
                id.cf, id.cr, id.iz, 1e3 * id.gyro_bias, id.cost, self.cost_at_truth
            ),
        );
        out.check(
            "identification_within_5_percent_noise_free",
            cfc_e.abs() < 5.0 && crc_e.abs() < 5.0 && izc_e.abs() < 5.0,
            format!(
                "noise-free sensors: c_f {:.0} ({cfc_e:+.2} %), c_r {:.0} ({crc_e:+.2} %), I_z {:.1} ({izc_e:+.2} %)",
                idc.cf, idc.cr, idc.iz
            ),
        );
        out.check(
            "reference_stiffness_finite_difference",
            (cf_fd / cf_true - 1.0).abs() < 1e-6 && (cr_fd / cr_true - 1.0).abs() < 1e-6,
            format!(
                "2BCD = {cf_true:.1}, {cr_true:.1}; finite difference {cf_fd:.1}, {cr_fd:.1} N/rad"
            ),
        );
        out.check(
            "validation_fit",
            fit_val.1 > 0.9 && fit_val_true_beta > 0.8,
            format!(
                "second log: fit ω {:.3} (> 0.9), fit to the true β {:.3} (> 0.8); fit to the GPS β {:.3} (noisy reference); \
                 RMS errors {:.4} rad, {:.4} rad/s",
                fit_val.1, fit_val_true_beta, fit_val.0, val_rms.0, val_rms.1
            ),
        );
    }
}
