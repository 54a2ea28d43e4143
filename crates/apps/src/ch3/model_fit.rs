//! Step 1, identify: the simulator's reference values, the identification
//! of `(c_f, c_r, I_z)` with the book's model (3.2) and cost (3.3) on the
//! shared log ([`crate::ch3::egv::identify_egv`]), its validation on the
//! second log and the same identification on noise-free measurements
//! (model-structure error without the sensor noise).  See
//! `docs/theory/ch3.md#identification`.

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
    /// Front axle stiffness `2 K_y(F_z0)` at the static load [N/rad].
    pub cf: f64,
    /// Rear axle stiffness [N/rad].
    pub cr: f64,
    /// Yaw inertia [kg·m²].
    pub iz: f64,
    /// The front stiffness from a finite difference of the tyre force.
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
    /// Identified with the book's model (default sensors): the design model.
    pub id: Identified,
    /// The diagnostic with the simulator's internals in the model output.
    pub id_internals: Identified,
    /// The book's model on noise-free measurements.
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
        known_book,
        id,
        id_internals,
        ..
    } = egv::identify_egv(p)?;
    let meas = Measurement::direct();
    let (excitation, starts) = (egv::EXCITATION, egv::STARTS);
    let theta = [id.cf, id.cr, id.iz];
    let sim_b = |th: [f64; 3], log: &identification::Log| {
        identification::simulate_from(th, &known_book, log, id.gyro_bias)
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
            &known_book,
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
    let clean = identify(&known_book, &ident_clean.log, LAMBDA, &starts, &meas);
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
        id_internals,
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
    /// The identification checks: the optimum of (3.3) is at least as good
    /// as the reference values (the optimiser's job; the errors against the
    /// reference are the book model's structural error, reported), the
    /// identified model satisfies Assumption A1 of chapter 2 (observable
    /// from the yaw rate, Hurwitz up to `V_MAX`), the reference stiffness
    /// against its finite difference; and the claim of the fit on the
    /// validation log.
    pub fn check(&self, out: &mut ChapterOutput, p: &VehicleParams) {
        let (id, idc, idi) = (&self.id, &self.clean, &self.id_internals);
        let (cf_true, cr_true, iz_true) = (self.truth.cf, self.truth.cr, self.truth.iz);
        let (cf_fd, cr_fd) = (self.truth.cf_fd, self.truth.cr_fd);
        let (cf_e, cr_e, iz_e) = self.errors(id);
        let (cfi_e, cri_e, izi_e) = self.errors(idi);
        let (cfc_e, crc_e, izc_e) = self.errors(idc);
        let (fit_val, fit_val_true_beta, val_rms) =
            (self.fit_val, self.fit_val_true_beta, self.val_rms);
        out.check(
            "identification_minimises_cost_3_3",
            id.cost <= self.cost_at_truth,
            format!(
                "book model (3.2), default sensors: cost {:.4} ≤ {:.4} rad·s at the reference values; \
                 c_f {:.0} vs {cf_true:.0} ({cf_e:+.2} %), c_r {:.0} vs {cr_true:.0} ({cr_e:+.2} %), \
                 I_z {:.1} vs {iz_true:.1} ({iz_e:+.2} %); noise-free {cfc_e:+.2} / {crc_e:+.2} / {izc_e:+.2} %; \
                 diagnostic with the simulator's internals {cfi_e:+.2} / {cri_e:+.2} / {izi_e:+.2} %",
                id.cost, self.cost_at_truth, id.cf, id.cr, id.iz
            ),
        );
        let a21 = |cf: f64, cr: f64, iz: f64| (p.lr * cr - p.lf * cf) / iz;
        let (a_id, a_true) = (a21(id.cf, id.cr, id.iz), a21(cf_true, cr_true, iz_true));
        // Hurwitz over the design range: 1 + K v² > 0 at the top speed, with
        // the stability factor K = m (l_r c_r − l_f c_f)/(L² c_f c_r).
        let l = p.lf + p.lr;
        let k = p.m * (p.lr * id.cr - p.lf * id.cf) / (l * l * id.cf * id.cr);
        let hurwitz = 1.0 + k * super::V_MAX * super::V_MAX > 0.0;
        out.check(
            "identified_model_satisfies_a1",
            a_id.abs() > 1e-3 * a_true.abs() && hurwitz,
            format!(
                "A₂₁ = (l_r c_r − l_f c_f)/I_z = {a_id:.2} s⁻² identified ({}), {a_true:.2} s⁻² reference: (A, [0 1]) observable; \
                 stability factor {k:.3e} s²/m², 1 + K v² = {:.3} at {} m/s (> 0: Hurwitz over the design range)",
                if a_id > 0.0 { "understeer" } else { "oversteer" },
                1.0 + k * super::V_MAX * super::V_MAX,
                super::V_MAX
            ),
        );
        out.check(
            "reference_stiffness_finite_difference",
            (cf_fd / cf_true - 1.0).abs() < 1e-6 && (cr_fd / cr_true - 1.0).abs() < 1e-6,
            format!(
                "2 K_y(F_z0) = {cf_true:.1}, {cr_true:.1}; finite difference {cf_fd:.1}, {cr_fd:.1} N/rad"
            ),
        );
        out.claim(
            "validation_fit",
            "the book's model (3.2), identified on one log, predicts a second log: yaw-rate fit above 0.9 and sideslip fit above 0.8",
            format!(
                "second log: fit ω {:.3} (> 0.9), fit to the true β {:.3} (> 0.8); fit to the GPS β {:.3} (noisy reference); \
                 RMS errors {:.4} rad, {:.4} rad/s",
                fit_val.1, fit_val_true_beta, fit_val.0, val_rms.0, val_rms.1
            ),
            fit_val.1 > 0.9 && fit_val_true_beta > 0.8,
        );
    }
}
