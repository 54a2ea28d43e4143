//! Chapter 3: model identification and the finite-frequency H∞ sideslip
//! observer (Theorem 3.2, Corollary 3.1, Table 3.2, Figs 3.4–3.14).
//!
//! Pipeline (spec §F.4), on the chapter-2–4 electric ground vehicle of the
//! simulator (`presets::egv_ch2`, Pacejka tyres):
//!
//! 1. **Identification** (§3.3, [`identification`]): two simulated logs with
//!    band-limited random steering (to 1.5 Hz, 0.02 rad RMS, linear tyre
//!    regime) and a random speed profile, measured by the simulated GPS/INS
//!    and gyro; `(c_f, c_r, I_z)` minimise the cost (3.3) on the first log
//!    (Nelder–Mead on `log θ`, two starts) and are validated on the second.
//!    The model output includes the simulator's known tyre relaxation length
//!    and pneumatic trail, the GPS sideslip path (10 Hz hold, latency) and a
//!    gyro bias as a fourth parameter; the book's model alone is run on the
//!    same log as the baseline (`identification.book_model.*`: −20.8 %,
//!    −30.2 %, −16.5 % against +1.26 %, +3.10 %, +4.22 % with the
//!    additions).  The logs and the identification are shared with chapter
//!    2, which designs on the identified values ([`crate::egv`]).  Reference
//!    ("true") values, independent of the identification: the small-slip
//!    axle stiffness `2·B·C·D` of the simulator's Magic Formula at the
//!    static axle load (`B·C·D = ∂F_y/∂α` at `α = 0`, also checked by a
//!    finite difference of the formula; the force is linear in the load, so
//!    lateral load transfer leaves it unchanged) and the simulator's `I_z`.
//! 2. **Uncertain model** (Part D): the identified stiffnesses are the
//!    maxima; `c = (1+κ)/2·c_max`, `Δc = (1−κ)/2·c_max`, `κ = 2/3`.
//! 3. **Design** (Corollary 3.1): `vx ∈ [1, 10]` m/s, disk `𝒟(−500, 500)`,
//!    `γ*` for the bands `[0, 0.1]`, `[0, 1]`, `[0, 0.8π]`, `[0, 10]` rad/s
//!    with the as-printed Theorem 3.2, the same bands and `[0, 100]` with the
//!    decoupled multiplier, and the entire range (bounded-real lemma with the
//!    same structured Lyapunov matrix, spec §3.11).  The `[0, 0.8π]`
//!    as-printed design is the observer used online (the book's).
//! 4. **Independent checks**: dense sweep of `σ̄` of the frozen error system
//!    `δ → β − β̂` over the band on a grid of speeds and uncertainty values
//!    `N ∈ [−1, 1]`, against `γ*`; poles of `Āᵢ − LᵢC` at the vertices
//!    against the open-loop poles and the disk.
//! 5. **Estimation** on the nonlinear simulator: band-limited random
//!    steering (0.4 Hz) with a random speed profile in `[2, 10]` m/s, and a
//!    slalom (0.4 Hz sine at 7 m/s); the observer is replayed through the
//!    measured log and compared with the simulator's true sideslip, and
//!    with the nominal model run open loop (`L = 0`) as the baseline.
//!
//! Deviations (evidence in the markdown and summary): the book's "entire
//! frequency" γ* (2.9719) is larger than its finite-band values; the
//! bounded-real lemma recommended by the spec (§3.11) certifies a *smaller*
//! entire-range bound with this model, because the Finsler slack of
//! Theorem 3.2 is tied to `Q₁` — so the "non-decreasing" ordering of
//! Table 3.2 is checked over the finite bands (as printed and decoupled),
//! and the entire-range value is reported separately.
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `truth.cf`, `truth.cr`, `truth.iz` | simulator reference values (2·B·C·D at static load; I_z) | N/rad, kg·m² |
//! | `truth.cf_finite_difference`, `truth.cr_finite_difference` | the same from a finite difference of the Magic Formula | N/rad |
//! | `identification.cf`, `.cr`, `.iz` | identified values | N/rad, kg·m² |
//! | `identification.cf_error_pct`, `.cr_error_pct`, `.iz_error_pct` | (identified − truth)/truth | % |
//! | `identification.cost`, `.evaluations`, `.lambda` | cost (3.3) at the optimum, its evaluations, weight λ | rad·s, –, s |
//! | `identification.fit_beta`, `.fit_r` | fit 1 − ‖e‖/‖y − ȳ‖ on the identification log | – |
//! | `identification.book_model.*` | the book's model (3.2) and cost as printed on the same log (baseline) | as above |
//! | `identification.gyro_bias_radps` | identified gyro bias | rad/s |
//! | `identification.noise_free.*` | the same identification on noise-free measurements of the same manoeuvre | as above |
//! | `identification.cost_at_truth` | cost (3.3) at the reference values (above the optimum: model mismatch) | rad·s |
//! | `validation.cost`, `.fit_beta`, `.fit_r`, `.rms_beta_rad`, `.rms_r_radps` | the same on the second log, RMS errors | rad·s, –, rad, rad/s |
//! | `validation.fit_beta_true` | fit of the model's β to the simulator's true β on the second log | – |
//! | `model.cf`, `.cr`, `.dcf`, `.dcr`, `.iz` | nominal and deviation stiffnesses of the design model | N/rad, kg·m² |
//! | `gamma.as_printed.w0_1`, `.w1`, `.w0_8pi`, `.w10` | γ* of Theorem 3.2 for the bands [0, ϖ] (`null` if infeasible) | – |
//! | `gamma.decoupled.w0_1` … `.w100` | γ* with the decoupled multiplier | – |
//! | `gamma.entire_brl` | γ* for the entire range (bounded-real variant) | – |
//! | `gamma.book.*` | Table 3.2 of the book | – |
//! | `design.gains` | L₁, L₂, L₃ (vertex 1 = 10 m/s) as `[[l1, l2], …]` | 1/s |
//! | `design.vertex_poles`, `design.open_loop_vertex_poles` | `[re, im]` of Āᵢ − LᵢC and Āᵢ | 1/s |
//! | `design.lmi_margin` | tightest strict-LMI margin | – |
//! | `design.sweep_peak`, `design.sweep_points`, `design.sweep_frequencies` | largest σ̄ over the band on the frozen grid, number of frozen systems, frequencies per system | – |
//! | `design.worst_disk_excess` | max over the grid of |λ + k| − r (< 0 inside) | 1/s |
//! | `estimation.<test>.observer.rms_rad`, `.max_rad`, `.norm2_rad` | β − β̂ against the true β | rad |
//! | `estimation.<test>.open_loop.*` | the same for the nominal model with L = 0 | rad |
//! | `estimation.<test>.observer.rms_r_radps` | ω − ω̂ against the true yaw rate | rad/s |
//! | `estimation.<test>.beta_rms_rad` | RMS of the true β | rad |
//! | `timing_s` | wall time of the run | s |
//!
//! `<test>` is `random_steer` or `slalom`.

pub mod estimation;
pub mod identification;

use std::f64::consts::PI;
use std::time::Instant;

use faer::Mat;
use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, FfObserverDesign, FfObserverOptions, GkypCoupling, UncertainBicycle,
};
use lpvev_vehicle::manoeuvre::{SpeedProfile, SteerProfile, Steering};
use lpvev_vehicle::presets;
use lpvev_vehicle::sensors::SensorConfig;
use serde_json::{json, Value};

use crate::egv::{self, random_run, sensors, LAMBDA};
use crate::error::AppError;
use crate::metrics::{norm2, norm_inf, rms};
use crate::plot::{Figure, Panel, Series};
use crate::{ChapterOutput, RunOptions};
use estimation::{replay, simulate};
use identification::{fit, identify, Measurement};

/// Speed range of the design [m/s] (spec Part D).
pub const V_MIN: f64 = 1.0;
/// See [`V_MIN`].
pub const V_MAX: f64 = 10.0;
/// `c_min = κ c_max` (spec Part D).
pub const KAPPA: f64 = 2.0 / 3.0;
/// Disk `𝒟(−k, r)` (spec Part D).
pub const DISK: f64 = 500.0;

/// Table 3.2 of the book: (ϖ [rad/s] or ∞, γ*).
pub const BOOK_TABLE_3_2: [(f64, f64); 5] = [
    (0.1, 1.6056),
    (1.0, 1.6974),
    (0.8 * PI, 1.7261),
    (10.0, 2.1532),
    (f64::INFINITY, 2.9719),
];

fn poles_of(a: &Mat<f64>) -> Result<Vec<(f64, f64)>, AppError> {
    let sys = lpvev_lpv::StateSpace::new(
        a.clone(),
        Mat::zeros(a.nrows(), 1),
        Mat::zeros(1, a.nrows()),
        Mat::zeros(1, 1),
    )
    .map_err(|e| AppError::Other(format!("poles: {e}")))?;
    Ok(sys
        .poles()
        .map_err(|e| AppError::Other(format!("poles: {e}")))?
        .into_iter()
        .map(|z| (z.re, z.im))
        .collect())
}

fn key(omega: f64) -> String {
    if (omega - 0.8 * PI).abs() < 1e-12 {
        "w0_8pi".into()
    } else if omega == 0.1 {
        "w0_1".into()
    } else {
        format!("w{}", omega)
    }
}

fn fmt_gamma(g: Option<f64>) -> String {
    g.map_or("infeasible".into(), |g| format!("{g:.4}"))
}

/// Runs the chapter (see the module documentation).
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let started = Instant::now();
    let mut out = ChapterOutput::new("ch3", "Chapter 3: finite-frequency H∞ sideslip observer");
    let p = presets::egv_ch2();

    // --- Reference values from the simulator's tyres -----------------------
    let (cf_true, cf_fd) = egv::axle_stiffness(&p.tyre_front, p.fz_static_front());
    let (cr_true, cr_fd) = egv::axle_stiffness(&p.tyre_rear, p.fz_static_rear());
    let iz_true = p.iz;

    // --- Identification (Steps 1–3), shared with chapter 2 -----------------
    // The identification logs are the same in quick mode (the checks must not change).
    let t_test = if opts.quick { 60.0 } else { 200.0 };
    let egv::EgvIdentification {
        ident,
        valid,
        known_sim,
        meas,
        id,
        id_book,
        ..
    } = egv::identify_egv(&p)?;
    let (excitation, starts) = (egv::EXCITATION, egv::STARTS);
    let theta = [id.cf, id.cr, id.iz];
    let err_pct = |got: f64, want: f64| 100.0 * (got - want) / want;
    let (cf_e, cr_e, iz_e) = (
        err_pct(id.cf, cf_true),
        err_pct(id.cr, cr_true),
        err_pct(id.iz, iz_true),
    );
    let (cfb_e, crb_e, izb_e) = (
        err_pct(id_book.cf, cf_true),
        err_pct(id_book.cr, cr_true),
        err_pct(id_book.iz, iz_true),
    );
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
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>();
    let val_rms = (
        rms(&diff(&valid.log.beta, &b_val)),
        rms(&diff(&r_val_meas, &r_val)),
    );
    // The same identification on noise-free measurements of the same
    // manoeuvre isolates the model-structure error from the sensor noise.
    let ident_clean = random_run(
        &p,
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
    let idc = identify(&known_sim, &ident_clean.log, LAMBDA, &starts, &meas_clean);
    let (cfc_e, crc_e, izc_e) = (
        err_pct(idc.cf, cf_true),
        err_pct(idc.cr, cr_true),
        err_pct(idc.iz, iz_true),
    );
    out.check(
        "identification_within_5_percent_noisy_sensors",
        cf_e.abs() < 5.0 && cr_e.abs() < 5.0 && iz_e.abs() < 5.0,
        format!(
            "default sensors (GPS 10 Hz, 50 ms latency; gyro noise and bias): c_f {:.0} vs {cf_true:.0} ({cf_e:+.2} %), \
             c_r {:.0} vs {cr_true:.0} ({cr_e:+.2} %), I_z {:.1} vs {iz_true:.1} ({iz_e:+.2} %); gyro bias {:.2} mrad/s; \
             cost {:.4} ≤ at the reference values {:.4} rad·s (book model alone: {cfb_e:+.2} %, {crb_e:+.2} %, {izb_e:+.2} %)",
            id.cf, id.cr, id.iz, 1e3 * id.gyro_bias, id.cost, cost_at_truth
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

    // --- Design model and Corollary 3.1 ------------------------------------
    let model = UncertainBicycle::from_max_stiffness(p.m, p.lf, p.lr, id.iz, id.cf, id.cr, KAPPA);
    let grid = if opts.quick { (12, 3) } else { (41, 5) };
    let opt = |band: Band, coupling: GkypCoupling| FfObserverOptions {
        band,
        coupling,
        k: DISK,
        r: DISK,
        grid_speeds: grid.0,
        grid_uncertainty: grid.1,
        ..FfObserverOptions::default()
    };
    let design = |band: Band, coupling: GkypCoupling| {
        finite_frequency_observer(&model, V_MIN, V_MAX, &opt(band, coupling))
    };
    let printed_bands = [0.1, 1.0, 0.8 * PI, 10.0];
    let decoupled_bands = [0.1, 1.0, 0.8 * PI, 10.0, 100.0];
    let mut printed: Vec<Option<f64>> = Vec::new();
    let mut main: Option<FfObserverDesign> = None;
    let mut infeasible_notes = Vec::new();
    for &w in &printed_bands {
        match design(Band::Low { omega: w }, GkypCoupling::AsPrinted) {
            Ok(d) => {
                printed.push(Some(d.gamma));
                if (w - 0.8 * PI).abs() < 1e-12 {
                    main = Some(d);
                }
            }
            Err(e) if e.is_infeasible() => {
                infeasible_notes.push(format!("as printed, ϖ = {w}: {e}"));
                printed.push(None);
            }
            Err(e) => return Err(AppError::design(format!("Theorem 3.2, ϖ = {w}"))(e)),
        }
    }
    let main = main.ok_or_else(|| AppError::Other("the ϖ = 0.8π design is infeasible".into()))?;
    let mut decoupled: Vec<Option<f64>> = Vec::new();
    for &w in &decoupled_bands {
        match design(Band::Low { omega: w }, GkypCoupling::Decoupled) {
            Ok(d) => decoupled.push(Some(d.gamma)),
            Err(e) if e.is_infeasible() => {
                infeasible_notes.push(format!("decoupled, ϖ = {w}: {e}"));
                decoupled.push(None);
            }
            Err(e) => {
                return Err(AppError::design(format!("Theorem 3.2 decoupled, ϖ = {w}"))(
                    e,
                ))
            }
        }
    }
    let entire = design(Band::Entire, GkypCoupling::AsPrinted)
        .map_err(AppError::design("entire range (bounded-real lemma)"))?;
    let monotone = |v: &[Option<f64>]| {
        let f: Vec<f64> = v.iter().flatten().copied().collect();
        f.len() == v.len() && f.windows(2).all(|w| w[1] >= w[0] * (1.0 - 1e-6))
    };
    // ϖ = 10 as printed may be infeasible (spec §3.11: the decay −ϖ²/2 is forced);
    // monotonicity is then checked over the feasible prefix.
    let printed_feasible: Vec<Option<f64>> = printed
        .iter()
        .take_while(|g| g.is_some())
        .copied()
        .collect();
    out.check(
        "gamma_non_decreasing_with_band_as_printed",
        printed_feasible.len() >= 3 && monotone(&printed_feasible),
        format!(
            "ϖ = 0.1, 1, 0.8π, 10: {}",
            printed
                .iter()
                .map(|g| fmt_gamma(*g))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    out.check(
        "gamma_non_decreasing_with_band_decoupled",
        monotone(&decoupled),
        format!(
            "ϖ = 0.1, 1, 0.8π, 10, 100: {}",
            decoupled
                .iter()
                .map(|g| fmt_gamma(*g))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    out.check(
        "decoupled_never_above_as_printed",
        printed.iter().zip(&decoupled).all(|(p, d)| match (p, d) {
            (Some(p), Some(d)) => *d <= p * (1.0 + 1e-5),
            (None, _) => true,
            (Some(_), None) => false,
        }),
        "the as-printed coupling is the special case Q_f = Q of the decoupled LMI".to_string(),
    );
    out.check(
        "certificate_main_design",
        main.certificate.holds() && main.worst_band_gain() <= main.gamma && main.worst_disk_excess() < 0.0,
        format!(
            "LMI certificate holds; frozen band peak {:.4} ≤ γ* {:.4} on {} points; disk excess {:.3e}",
            main.worst_band_gain(),
            main.gamma,
            main.frozen.len(),
            main.worst_disk_excess()
        ),
    );
    out.check(
        "certificate_entire_range",
        entire.certificate.holds() && entire.worst_band_gain() <= entire.gamma,
        format!(
            "frozen H∞ peak {:.4} ≤ γ* {:.4}",
            entire.worst_band_gain(),
            entire.gamma
        ),
    );

    // --- Independent sweep of the main design ------------------------------
    let omega_b = 0.8 * PI;
    let nf = if opts.quick { 400 } else { 2000 };
    let freqs: Vec<f64> = (0..=nf).map(|k| omega_b * k as f64 / nf as f64).collect();
    let speeds: Vec<f64> = (0..if opts.quick { 10 } else { 37 })
        .map(|k| V_MIN + (V_MAX - V_MIN) * k as f64 / if opts.quick { 9.0 } else { 36.0 })
        .collect();
    let ns = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let mut sweep_peak: f64 = 0.0;
    let mut sweep_count = 0;
    for &v in &speeds {
        for &nn in &ns {
            let sys = main
                .augmented_system(v, nn)
                .map_err(AppError::design("frozen error system"))?;
            let s = sys
                .sigma_sweep(&freqs)
                .map_err(|e| AppError::Other(format!("sweep: {e}")))?;
            sweep_peak = sweep_peak.max(s.into_iter().fold(0.0, f64::max));
            sweep_count += 1;
        }
    }
    out.check(
        "sweep_below_gamma",
        sweep_peak <= main.gamma,
        format!(
            "max σ̄ over |ω| ≤ 0.8π ({} frequencies) on {sweep_count} frozen (vx, N): {sweep_peak:.4} ≤ γ* = {:.4}",
            freqs.len(),
            main.gamma
        ),
    );

    // --- Vertex poles -------------------------------------------------------
    let (a_v, b_v) = (1.0 / V_MAX, 1.0 / V_MIN);
    let rho = [
        (a_v, a_v * a_v),
        (0.5 * (a_v + b_v), a_v * b_v),
        (b_v, b_v * b_v),
    ];
    let mut vertex_poles = Vec::new();
    let mut open_vertex = Vec::new();
    let mut in_disk = true;
    let mut faster_count = 0;
    for (l, (r1, r2)) in rho.iter().enumerate() {
        let abar = model.a_block(model.cf, model.cr, *r1, *r2, 1.0);
        let lg = &main.gains[l];
        let ae = Mat::from_fn(2, 2, |i, j| {
            abar[(i, j)] - if j == 1 { lg[(i, 0)] } else { 0.0 }
        });
        let pe = poles_of(&ae)?;
        let po = poles_of(&abar)?;
        let max_e = pe.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max);
        let max_o = po.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max);
        in_disk &= pe.iter().all(|z| (z.0 + DISK).hypot(z.1) < DISK);
        faster_count += usize::from(max_e < max_o);
        vertex_poles.push(pe);
        open_vertex.push(po);
    }
    out.check(
        "observer_vertex_poles_in_disk",
        in_disk,
        format!(
            "slowest error pole per vertex {:?} vs plant {:?} (1/s); faster than the plant at {faster_count} of 3 vertices",
            vertex_poles.iter().map(|p| p.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max)).map(|x| (x * 10.0).round() / 10.0).collect::<Vec<_>>(),
            open_vertex.iter().map(|p| p.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max)).map(|x| (x * 10.0).round() / 10.0).collect::<Vec<_>>()
        ),
    );

    // --- Estimation on the nonlinear simulator -----------------------------
    let test_random = random_run(
        &p,
        "random_steer",
        21,
        t_test,
        (0.4, 0.04),
        (2.0, 10.0),
        sensors(21, true),
    )?;
    let slalom_len = if opts.quick { 30.0 } else { 40.0 };
    let test_slalom = simulate(
        &p,
        "slalom",
        Steering::OpenLoop(SteerProfile::Sine {
            t0: 2.0,
            amplitude: 0.06,
            period: 2.5,
            cycles: ((slalom_len - 4.0) / 2.5f64).floor(),
        }),
        SpeedProfile::Constant(7.0),
        7.0,
        slalom_len,
        sensors(22, true),
    )?;
    let mut est_summary = serde_json::Map::new();
    let mut est_md = String::from("| test | estimator | RMS β error [rad] | max β error [rad] | ‖e‖₂ [rad] | RMS ω error [rad/s] |\n|---|---|---|---|---|---|\n");
    for (name, run) in [("random_steer", &test_random), ("slalom", &test_slalom)] {
        let (bh, rh) = replay(&main, &run.log, false)?;
        let (bo, ro) = replay(&main, &run.log, true)?;
        let eo = diff(&run.beta_true, &bh);
        let el = diff(&run.beta_true, &bo);
        let stats = |e: &[f64], er: &[f64]| json!({"rms_rad": rms(e), "max_rad": norm_inf(e), "norm2_rad": norm2(e), "rms_r_radps": rms(er)});
        let (so, sl) = (
            stats(&eo, &diff(&run.r_true, &rh)),
            stats(&el, &diff(&run.r_true, &ro)),
        );
        for (label, s) in [
            ("observer (Thm 3.2, ϖ = 0.8π)", &so),
            ("nominal model, L = 0", &sl),
        ] {
            est_md.push_str(&format!(
                "| {name} | {label} | {:.5} | {:.5} | {:.4} | {:.5} |\n",
                s["rms_rad"].as_f64().unwrap_or(f64::NAN),
                s["max_rad"].as_f64().unwrap_or(f64::NAN),
                s["norm2_rad"].as_f64().unwrap_or(f64::NAN),
                s["rms_r_radps"].as_f64().unwrap_or(f64::NAN)
            ));
        }
        let beta_rms = rms(&run.beta_true);
        out.check(
            format!("observer_tracks_sideslip_{name}"),
            rms(&eo) < 0.5 * beta_rms,
            format!(
                "RMS β error {:.5} rad < half the RMS of β ({:.5} rad)",
                rms(&eo),
                beta_rms
            ),
        );
        est_summary.insert(
            name.into(),
            json!({"observer": so, "open_loop": sl, "beta_rms_rad": beta_rms}),
        );
        let t = &run.log.t;
        out.add_csv(
            format!("{name}.csv"),
            &[
                ("t_s", t),
                ("vx_meas_mps", &run.log.vx),
                ("delta_rad", &run.log.delta),
                ("beta_true_rad", &run.beta_true),
                ("beta_meas_rad", &run.log.beta),
                ("beta_hat_rad", &bh),
                ("beta_open_loop_rad", &bo),
                ("r_true_radps", &run.r_true),
                ("r_meas_radps", &run.log.r),
                ("r_hat_radps", &rh),
            ],
        )?;
        let fig = Figure::new(format!("Chapter 3 estimation, {name} (cf. Figs 3.11–3.14)"))
            .panel(
                Panel::new("t [s]", "sideslip β [rad]")
                    .series(Series::trace("measured v_y/v_x (GPS)", t, &run.log.beta).colour(1))
                    .series(Series::trace("true (simulator)", t, &run.beta_true).colour(0))
                    .series(Series::trace("estimated β̂ (observer)", t, &bh).colour(2))
                    .series(Series::dashed(
                        "nominal model, L = 0",
                        t.iter().copied().zip(bo.iter().copied()),
                    )),
            )
            .panel(
                Panel::new("t [s]", "yaw rate ω [rad/s]")
                    .series(Series::trace("measured (filtered gyro)", t, &run.log.r))
                    .series(Series::trace("estimated ω̂", t, &rh)),
            )
            .panel(Panel::new("t [s]", "β − β̂ [rad]").series(Series::trace(
                "observer error",
                t,
                &eo,
            )))
            .panel(Panel::new("t [s]", "v_x [m/s]").series(Series::trace(
                "measured speed",
                t,
                &run.log.vx,
            )));
        out.add_figure(&format!("fig_estimation_{name}"), &fig)?;
    }

    // --- Figures: identification, poles, singular values ------------------
    for (name, run, b, r) in [
        ("identification", &ident, &b_id, &r_id),
        ("validation", &valid, &b_val, &r_val),
    ] {
        let t = &run.log.t;
        out.add_csv(
            format!("{name}.csv"),
            &[
                ("t_s", t),
                ("vx_meas_mps", &run.log.vx),
                ("delta_rad", &run.log.delta),
                ("beta_meas_rad", &run.log.beta),
                ("beta_model_rad", b),
                ("r_meas_radps", &run.log.r),
                ("r_model_radps", r),
            ],
        )?;
        let fig = Figure::new(format!(
            "Identified model on the {name} log (cf. Figs 3.4–3.7)"
        ))
        .panel(
            Panel::new("t [s]", "sideslip β [rad]")
                .series(Series::trace("measured v_y/v_x", t, &run.log.beta))
                .series(Series::trace("identified model", t, b)),
        )
        .panel(
            Panel::new("t [s]", "yaw rate ω [rad/s]")
                .series(Series::trace("measured", t, &run.log.r))
                .series(Series::trace("identified model", t, r)),
        )
        .panel(Panel::new("t [s]", "v_x [m/s]").series(Series::trace(
            "measured speed",
            t,
            &run.log.vx,
        )));
        out.add_figure(&format!("fig_{name}"), &fig)?;
    }
    let mut open_pts = Vec::new();
    for k in 0..=45 {
        let v = V_MIN + (V_MAX - V_MIN) * k as f64 / 45.0;
        let (a, _) = model.matrices(v, 0.0);
        open_pts.extend(poles_of(&a)?);
    }
    let mut pole_panel = Panel::new("Re λ [1/s]", "Im λ [1/s]")
        .series(Series::crosses(
            "open loop A(vx), vx ∈ [1, 10] m/s",
            open_pts.clone(),
        ))
        .circle(-DISK, 0.0, DISK, "disk D(−500, 500)")
        .equal_aspect();
    for (l, pe) in vertex_poles.iter().enumerate() {
        pole_panel = pole_panel.series(Series::points(
            format!("Ā{} − L{}C (vertex {})", l + 1, l + 1, l + 1),
            pe.clone(),
        ));
    }
    let fig = Figure::new(
        "Poles: plant A(vx) and observer error Āᵢ − LᵢC at the vertices (cf. Figs 3.9, 3.10)",
    )
    .panel(pole_panel)
    .size(900, 700);
    out.add_figure("fig_poles", &fig)?;
    let wgrid = lpvev_lpv::lti::logspace(-2.0, 2.0, 400);
    let mut sig_panel = Panel::new("ω [rad/s]", "σ̄ of δ → β − β̂")
        .log_x()
        .band(1e-2, omega_b, "design band |ω| ≤ 0.8π")
        .hline(main.gamma, format!("γ* = {:.3}", main.gamma));
    let mut sigma_cols: Vec<(String, Vec<f64>)> = vec![("omega_radps".into(), wgrid.clone())];
    for (ci, (v, nn)) in [
        (1.0, 1.0),
        (3.0, 1.0),
        (10.0, 1.0),
        (3.0, -1.0),
        (10.0, -1.0),
    ]
    .iter()
    .enumerate()
    {
        let sys = main
            .augmented_system(*v, *nn)
            .map_err(AppError::design("frozen error system"))?;
        let s = sys
            .sigma_sweep(&wgrid)
            .map_err(|e| AppError::Other(format!("sweep: {e}")))?;
        sig_panel = sig_panel.series(
            Series::line(
                format!("vx = {v} m/s, N = {nn}"),
                wgrid.iter().copied().zip(s.iter().copied()),
            )
            .colour(ci),
        );
        sigma_cols.push((format!("sigma_vx{v}_n{nn}"), s));
    }
    let cols: Vec<(&str, &[f64])> = sigma_cols
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    out.add_csv("singular_values.csv", &cols)?;
    out.add_figure(
        "fig_singular_values",
        &Figure::new("Frozen error systems: σ̄ over frequency, certified γ* and the design band")
            .panel(sig_panel),
    )?;
    // The as-printed ϖ = 10 value (hundreds) is listed in the table, not drawn.
    let mut gam_panel = Panel::new("band upper bound ϖ [rad/s]", "γ*")
        .log_x()
        .y_range(0.0, 3.5);
    gam_panel = gam_panel
        .series(Series::points(
            "Theorem 3.2 as printed (ϖ = 10 off scale, see table)",
            printed_bands
                .iter()
                .zip(&printed)
                .filter_map(|(w, g)| g.filter(|g| *g < 3.5).map(|g| (*w, g))),
        ))
        .series(Series::points(
            "decoupled multiplier",
            decoupled_bands
                .iter()
                .zip(&decoupled)
                .filter_map(|(w, g)| g.map(|g| (*w, g))),
        ))
        .series(Series::crosses(
            "book Table 3.2",
            BOOK_TABLE_3_2.iter().take(4).copied(),
        ))
        .hline(
            entire.gamma,
            format!("entire range (BRL) {:.3}", entire.gamma),
        );
    out.add_figure(
        "fig_gamma_vs_band",
        &Figure::new("γ* against the band (cf. Table 3.2)").panel(gam_panel),
    )?;

    // --- Markdown and summary ---------------------------------------------
    let mut md = String::new();
    md.push_str("## Chapter 3 — finite-frequency H∞ sideslip observer\n\n");
    md.push_str("### Identification (cost (3.3), Nelder–Mead on log θ)\n\n| parameter | reference (simulator) | book model (3.2), default sensors | error | with known simulator effects, default sensors | error | same, noise-free sensors | error |\n|---|---|---|---|---|---|---|---|\n");
    for (name, truth, b, be, n, ne, c, ce) in [
        (
            "c_f [N/rad]",
            cf_true,
            id_book.cf,
            cfb_e,
            id.cf,
            cf_e,
            idc.cf,
            cfc_e,
        ),
        (
            "c_r [N/rad]",
            cr_true,
            id_book.cr,
            crb_e,
            id.cr,
            cr_e,
            idc.cr,
            crc_e,
        ),
        (
            "I_z [kg·m²]",
            iz_true,
            id_book.iz,
            izb_e,
            id.iz,
            iz_e,
            idc.iz,
            izc_e,
        ),
    ] {
        md.push_str(&format!(
            "| {name} | {truth:.1} | {b:.1} | {be:+.2} % | {n:.1} | {ne:+.2} % | {c:.1} | {ce:+.2} % |\n"
        ));
    }
    md.push_str(&format!(
        "\nReference stiffness = 2·B·C·D of the simulator's Magic Formula at the static axle load (independent of the identification; \
         the tyre force is linear in the load at every slip, so lateral load transfer does not change the axle stiffness). \
         Excitation: random steering to 1.5 Hz, 0.02 rad RMS, 4–10 m/s, 300 s (noise-free: 120 s) (I_z is nearly unobservable below 0.5 Hz). \
         The book's model alone is biased on this simulator (column 3): its output lacks the tyre relaxation (σ_α = 0.3 m, \
         lag σ/v = 30–75 ms), the aligning moments (pneumatic trail a/3 = 23 mm) and the GPS sideslip path (10 Hz hold, 50 ms latency). \
         With these known constants in the simulated model output and a gyro bias as a fourth parameter (identified {:.2} mrad/s; \
         the cost (3.3) and its outputs β, ω are unchanged) the errors are those of columns 5–8. \
         With the default sensors the GPS sideslip noise (σ_v = 0.03 m/s) sets the spread: on other seeds of the 300 s log the \
         errors stayed within ±4.3 % (seeds 13–16; the largest is this seed's I_z); noise-free, within ±2 % at 120 s. \
         Fit on the identification log: β {:.3}, ω {:.3}; on the second (validation) log: β {:.3}, ω {:.3}, true β {:.3}; \
         cost (3.3) {:.4} / {:.4} rad·s.\n\n",
        1e3 * id.gyro_bias, fit_id.0, fit_id.1, fit_val.0, fit_val.1, fit_val_true_beta, id.cost, val_cost
    ));
    md.push_str("### Table 3.2 — γ* against the band\n\n| band [rad/s] | [0, 0.1] | [0, 1] | [0, 0.8π] | [0, 10] | [0, 100] | entire |\n|---|---|---|---|---|---|---|\n");
    md.push_str(&format!(
        "| Theorem 3.2 as printed | {} | {} | {} | {} | — | — |\n",
        fmt_gamma(printed[0]),
        fmt_gamma(printed[1]),
        fmt_gamma(printed[2]),
        fmt_gamma(printed[3])
    ));
    md.push_str(&format!(
        "| decoupled multiplier | {} | {} | {} | {} | {} | — |\n",
        fmt_gamma(decoupled[0]),
        fmt_gamma(decoupled[1]),
        fmt_gamma(decoupled[2]),
        fmt_gamma(decoupled[3]),
        fmt_gamma(decoupled[4])
    ));
    md.push_str(&format!(
        "| bounded-real lemma (same Q structure) | — | — | — | — | — | {:.4} |\n",
        entire.gamma
    ));
    md.push_str("| book | 1.6056 | 1.6974 | 1.7261 | 2.1532 | — | 2.9719 |\n\n");
    md.push_str(
        "γ* is non-decreasing with the band for the finite bands in both formulations. The entire-range bound of the bounded-real \
         lemma is smaller than the finite-band bounds: the Finsler slack Dᵢ of Theorem 3.2 is tied to Q₁, a structural conservatism \
         the bounded-real lemma does not have (spec §3.11), so the book's ordering of the 'entire' column is not reproduced by it; \
         the decoupled variant's widest band ([0, 100] rad/s) plays the role of the book's entire-range value.\n\n",
    );
    if !infeasible_notes.is_empty() {
        md.push_str(&format!(
            "Infeasible designs: {}.\n\n",
            infeasible_notes.join("; ")
        ));
    }
    md.push_str("### Vertex gains (ϖ = 0.8π, vertex 1 = 10 m/s)\n\n| vertex | L (β row) | L (ω row) | error poles [1/s] | plant poles [1/s] |\n|---|---|---|---|---|\n");
    for l in 0..3 {
        let fmtp = |p: &[(f64, f64)]| {
            p.iter()
                .map(|z| format!("{:.1}{:+.1}j", z.0, z.1))
                .collect::<Vec<_>>()
                .join(", ")
        };
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} | {} | {} |\n",
            l + 1,
            main.gains[l][(0, 0)],
            main.gains[l][(1, 0)],
            fmtp(&vertex_poles[l]),
            fmtp(&open_vertex[l])
        ));
    }
    md.push_str(&format!(
        "\nBook gains: L₁ = [4.76; 202.91], L₂ = [8.34; 356.09], L₃ = [17.10; 383.57] (other vehicle parameters).\n\n\
         Independent finite-frequency check: the largest σ̄ of the frozen error system over |ω| ≤ 0.8π on {sweep_count} frozen (vx, N) \
         is {sweep_peak:.4} ≤ γ* = {:.4}.\n\n### Estimation on the nonlinear simulator\n\n",
        main.gamma
    ));
    md.push_str(&est_md);
    md.push_str(
        "\nThe observer follows the true sideslip within a small fraction of its RMS on both tests. It does not beat the nominal \
         model run open loop (L = 0) on the β error here: with the simulator's small-slip tyres the nominal model (5/6 of the \
         identified maximum stiffness) is already close, and the observer feeds the measured yaw rate — gyro noise, bias and the \
         32 ms lag of the 5 Hz low-pass filter the book applies — into β̂ (without the filter the observer's errors drop by about \
         5 %, still not below the open-loop model's). The book makes no such comparison.\n",
    );
    md.push_str(&out.markdown.clone());
    let mut gam_printed = serde_json::Map::new();
    for (w, g) in printed_bands.iter().zip(&printed) {
        gam_printed.insert(key(*w), g.map_or(Value::Null, |g| json!(g)));
    }
    let mut gam_dec = serde_json::Map::new();
    for (w, g) in decoupled_bands.iter().zip(&decoupled) {
        gam_dec.insert(key(*w), g.map_or(Value::Null, |g| json!(g)));
    }
    let pts = |p: &[Vec<(f64, f64)>]| {
        p.iter()
            .map(|v| v.iter().map(|z| vec![z.0, z.1]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    out.summary = json!({
        "truth": {"cf": cf_true, "cr": cr_true, "iz": iz_true, "cf_finite_difference": cf_fd, "cr_finite_difference": cr_fd},
        "identification": {
            "cf": id.cf, "cr": id.cr, "iz": id.iz,
            "cf_error_pct": cf_e, "cr_error_pct": cr_e, "iz_error_pct": iz_e,
            "noise_free": {"cf": idc.cf, "cr": idc.cr, "iz": idc.iz, "cf_error_pct": cfc_e, "cr_error_pct": crc_e, "iz_error_pct": izc_e, "cost": idc.cost},
            "book_model": {"cf": id_book.cf, "cr": id_book.cr, "iz": id_book.iz, "cf_error_pct": cfb_e, "cr_error_pct": crb_e, "iz_error_pct": izb_e, "cost": id_book.cost},
            "gyro_bias_radps": id.gyro_bias,
            "cost": id.cost, "cost_at_truth": cost_at_truth, "evaluations": id.evaluations, "lambda": LAMBDA,
            "fit_beta": fit_id.0, "fit_r": fit_id.1,
        },
        "validation": {"fit_beta_true": fit_val_true_beta, "cost": val_cost, "fit_beta": fit_val.0, "fit_r": fit_val.1, "rms_beta_rad": val_rms.0, "rms_r_radps": val_rms.1},
        "model": {"cf": model.cf, "cr": model.cr, "dcf": model.dcf, "dcr": model.dcr, "iz": model.iz},
        "gamma": {
            "as_printed": Value::Object(gam_printed),
            "decoupled": Value::Object(gam_dec),
            "entire_brl": entire.gamma,
            "book": {"w0_1": 1.6056, "w1": 1.6974, "w0_8pi": 1.7261, "w10": 2.1532, "entire": 2.9719},
        },
        "design": {
            "gains": main.gains.iter().map(|g| vec![g[(0, 0)], g[(1, 0)]]).collect::<Vec<_>>(),
            "vertex_poles": pts(&vertex_poles),
            "open_loop_vertex_poles": pts(&open_vertex),
            "lmi_margin": main.certificate.entries.iter().filter(|e| e.relation.is_strict()).map(|e| match e.measure {
                lpvev_lmi::Measure::MaxEigenvalue => -e.value,
                _ => e.value,
            }).fold(f64::INFINITY, f64::min),
            "sweep_peak": sweep_peak,
            "sweep_points": sweep_count,
            "sweep_frequencies": freqs.len(),
            "worst_disk_excess": main.worst_disk_excess(),
        },
        "estimation": Value::Object(est_summary),
        "timing_s": started.elapsed().as_secs_f64(),
    });
    md.push_str("\n### Checks\n\n");
    md.push_str(&out.checks_markdown());
    out.markdown = md;
    Ok(out)
}
