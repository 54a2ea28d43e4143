//! Chapter 3: model identification and the finite-frequency H∞ sideslip
//! observer (Theorem 3.2, Corollary 3.1, Table 3.2, Figs 3.4–3.14).
//!
//! Pipeline (docs/theory/ch3.md#pipeline), on the chapter-2/3 electric ground vehicle of the
//! simulator on the roll/pitch plant (`presets::egv_ch2_rp`, Pacejka tyres with
//! load-sensitive cornering stiffness; the planar `presets::egv_ch2` is
//! identified alongside for comparison):
//!
//! 1. **Identification** (docs/theory/ch3.md#identification, [`identification`]): two simulated
//!    logs with
//!    band-limited random steering (to 1.5 Hz, 0.02 rad RMS, linear tyre
//!    regime) and a random speed profile, measured by the simulated GPS/INS
//!    and gyro; `(c_f, c_r, I_z)` minimise the cost (3.3) on the first log
//!    (Nelder–Mead on `log θ`, two starts) with the book's model (3.2)
//!    alone and are validated on the second.  The same cost with the
//!    simulator's tyre relaxation, pneumatic trail, GPS sideslip path and a
//!    gyro bias in the model output is a diagnostic
//!    (`identification.with_simulator_internals.*`), not designed on.  The logs
//!    and the identification are shared with chapter 2, which designs on
//!    the identified values ([`crate::ch3::egv`]).  Reference ("true") values,
//!    independent of the identification: the small-slip axle stiffness
//!    `2 K_y(F_z0)` of the simulator's tyre at the static axle load (the
//!    slope of the lateral force at zero slip, also checked by a finite
//!    difference of the force) and the simulator's `I_z`.
//! 2. **Uncertain model** (Part D): the identified stiffnesses are the
//!    maxima; `c = (1+κ)/2·c_max`, `Δc = (1−κ)/2·c_max`, `κ = 2/3`.
//! 3. **Design** (Corollary 3.1): `vx ∈ [1, 10]` m/s, disk `𝒟(−500, 500)`,
//!    `γ*` for the bands `[0, 0.1]`, `[0, 1]`, `[0, 0.8π]`, `[0, 10]` rad/s
//!    with the as-printed Theorem 3.2 (whose entire row is not defined: the
//!    largest feasible ϖ is bisected), the same bands, `[0, 100]` and the
//!    entire range (the family's ϖ → ∞ member) with the decoupled
//!    multiplier, and the bounded-real, block-diagonal bound for reference
//!    (docs/theory/ch3.md#entire-limit).  The `[0, 0.8π]` as-printed design is
//!    the observer used online (the book's).
//!    The tight synthesis (docs/theory/ch3.md#tight, not in the book) starts
//!    from the main design's gains.
//! 4. **Independent checks**: dense sweep of `σ̄` of the frozen error system
//!    `δ → β − β̂` over the band on a grid of speeds and uncertainty values
//!    `N ∈ [−1, 1]`, against the true band peak (Bruinsma–Steinbuch and the
//!    exact GKYP LMI); `γ / true peak` of the main and the tight design
//!    (docs/theory/ch3.md#tightness); poles of `Āᵢ − LᵢC` at the vertices
//!    against the open-loop poles and the disk.
//! 5. **Estimation** on the nonlinear simulator: band-limited random
//!    steering (0.4 Hz) with a random speed profile in `[2, 10]` m/s, and a
//!    slalom (0.4 Hz sine at 7 m/s); the observer is replayed through the
//!    measured log (scheduled by the GPS speed, the wheel-speed `v̂x` and
//!    the chapter-2 random-factor `v̂x`) and compared with the simulator's
//!    true sideslip, and with the nominal model run open loop (`L = 0`) on
//!    the same log as the baseline the observer must beat (a claim).
//!
//! The ordering of Table 3.2 (non-decreasing in the band, every band below
//! the entire row) is checked for each family where it is defined
//! (docs/theory/ch3.md#bands-checks).
//!
//! # Steps
//!
//! [`run`] is the sequence of the steps above, each in its own file, with
//! the intermediate results carried between them in one struct:
//! identify (`model_fit`: step 1), design (`bands`: steps 2–3), verify
//! (`verify`: step 4), simulate (`trials`: step 5), plot (`figures`: the
//! CSV traces and figures) and tabulate (`report`: the markdown and
//! `summary.json`).
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `truth.cf`, `truth.cr`, `truth.iz` | simulator reference values (2 K_y(F_z0) at static load; I_z) | N/rad, kg·m² |
//! | `truth.cf_finite_difference`, `truth.cr_finite_difference` | the same from a finite difference of the tyre force | N/rad |
//! | `identification.cf`, `.cr`, `.iz` | identified values (book model (3.2), the design model) | N/rad, kg·m² |
//! | `identification.cf_error_pct`, `.cr_error_pct`, `.iz_error_pct` | (identified − truth)/truth | % |
//! | `identification.cost`, `.evaluations`, `.lambda` | cost (3.3) at the optimum, its evaluations, weight λ | rad·s, –, s |
//! | `identification.fit_beta`, `.fit_r` | fit 1 − ‖e‖/‖y − ȳ‖ on the identification log | – |
//! | `identification.with_simulator_internals.*` | diagnostic: the cost with relaxation, trail, GPS path and gyro bias in the model | as above |
//! | `identification.noise_free.*` | the book model on noise-free measurements of the same manoeuvre | as above |
//! | `planar.truth.*`, `planar.identification.*` | the same on the planar `egv_ch2` | as above |
//! | `identification.cost_at_truth` | cost (3.3) at the reference values (above the optimum: model mismatch) | rad·s |
//! | `validation.cost`, `.fit_beta`, `.fit_r`, `.rms_beta_rad`, `.rms_r_radps` | the same on the second log, RMS errors | rad·s, –, rad, rad/s |
//! | `validation.fit_beta_true` | fit of the model's β to the simulator's true β on the second log | – |
//! | `model.cf`, `.cr`, `.dcf`, `.dcr`, `.iz` | nominal and deviation stiffnesses of the design model | N/rad, kg·m² |
//! | `gamma.as_printed.w0_1`, `.w1`, `.w0_8pi`, `.w10` | γ* of Theorem 3.2 for the bands [0, ϖ] (`null` if infeasible) | – |
//! | `gamma.decoupled.w0_1` … `.w100`, `.entire` | γ* with the decoupled multiplier; `entire` is the family's ϖ → ∞ member | – |
//! | `gamma.as_printed_omega_max.feasible`, `.infeasible` | bracket of the largest ϖ at which the as-printed family is feasible (`null` if ϖ = 10 is not) | rad/s |
//! | `gamma.entire_brl` | γ* of the bounded-real, block-diagonal LMI (no family; reference) | – |
//! | `gamma.book.*` | Table 3.2 of the book | – |
//! | `design.gains` | L₁, L₂, L₃ (vertex 1 = 10 m/s) as `[[l1, l2], …]` | 1/s |
//! | `design.vertex_poles`, `design.open_loop_vertex_poles` | `[re, im]` of Āᵢ − LᵢC and Āᵢ | 1/s |
//! | `design.lmi_margin` | tightest strict-LMI margin | – |
//! | `design.sweep_peak`, `design.sweep_points`, `design.sweep_frequencies` | largest σ̄ over the band on the frozen grid, number of frozen systems, frequencies per system | – |
//! | `design.worst_disk_excess` | max over the grid of |λ + k| − r (< 0 inside) | 1/s |
//! | `design.tightness` | the main design's γ* against the true worst case: `certified`, `true_peak` (band peak of the frozen error systems on 91 speeds × 9 values of N), `ratio`, `how` (docs/theory/ch3.md#tightness) | – |
//! | `design.gamma_over_true_peak` | γ* / true band peak of the main design | – |
//! | `tight.gamma`, `tight.gains`, `tight.history`, `tight.lmi_margin` | the tight synthesis (docs/theory/ch3.md#tight): certified γ, L₁..L₃, γ after each analysis, LMI margin | –, 1/s, –, – |
//! | `tight.tightness`, `tight.gamma_over_true_peak` | as `design.tightness` for the tight design | – |
//! | `estimation.<test>.observer.rms_rad`, `.max_rad`, `.norm2_rad` | β − β̂ against the true β | rad |
//! | `estimation.<test>.open_loop.*` | the same for the nominal model with L = 0 | rad |
//! | `estimation.<test>.observer_tight.*` | the tight design's errors | rad, rad/s |
//! | `estimation.<test>.open_loop_wheel_speeds.*` | the nominal model with L = 0 scheduled by the wheel-speed `v̂x` | rad, rad/s |
//! | `estimation.<test>.observer_wheel_speeds.*`, `.observer_random_factor.*` | the observer scheduled by the wheel-speed / random-factor `v̂x` | rad, rad/s |
//! | `estimation.<test>.observer.rms_r_radps` | ω − ω̂ against the true yaw rate | rad/s |
//! | `estimation.<test>.beta_rms_rad` | RMS of the true β | rad |
//! | `timing_s` | wall time of the run | s |
//!
//! `<test>` is `random_steer` or `slalom`.

pub mod egv;
pub mod estimation;
pub mod identification;
pub mod output_error;

mod bands;
mod figures;
mod model_fit;
mod report;
mod trials;
mod verify;

use std::f64::consts::PI;
use std::time::Instant;

use lpvev_vehicle::presets;

use crate::error::AppError;
use crate::{ChapterOutput, RunOptions};

/// Speed range of the design [m/s] (docs/theory/ch3.md#defaults).
pub const V_MIN: f64 = 1.0;
/// See [`V_MIN`].
pub const V_MAX: f64 = 10.0;
/// `c_min = κ c_max` (docs/theory/ch3.md#defaults).
pub const KAPPA: f64 = 2.0 / 3.0;
/// Disk `𝒟(−k, r)` (docs/theory/ch3.md#defaults).
pub const DISK: f64 = 500.0;

/// Table 3.2 of the book: (ϖ [rad/s] or ∞, γ*).
pub const BOOK_TABLE_3_2: [(f64, f64); 5] = [
    (0.1, 1.6056),
    (1.0, 1.6974),
    (0.8 * PI, 1.7261),
    (10.0, 2.1532),
    (f64::INFINITY, 2.9719),
];

/// The intermediate results carried from one step to the next.
struct Results {
    /// Identify: reference values, identification and validation.
    fit: model_fit::ModelFit,
    /// The same identification on the planar plant, for comparison.
    planar: model_fit::ModelFit,
    /// Design: the uncertain model and the designs over the bands.
    bands: bands::BandDesigns,
    /// Verify: the band sweep of the main design.
    sweep: verify::Sweep,
    /// Verify: `γ / true peak` of the main and the tight design.
    tightness: verify::Tightnesses,
    /// Verify: the vertex poles of the main design.
    poles: verify::VertexPoles,
    /// Simulate: the estimation tests.
    trials: Vec<trials::Trial>,
}

/// Runs the chapter (see the module documentation): identify, design,
/// verify, simulate, plot, tabulate.
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let started = Instant::now();
    let mut out = ChapterOutput::new("ch3", "Chapter 3: finite-frequency H∞ sideslip observer");
    let p = presets::egv_ch2_rp();

    let fit = model_fit::identify_model(&p)?;
    fit.check(&mut out, &p);
    let planar = model_fit::identify_model(&presets::egv_ch2())?;
    let bands = bands::design_bands(&p, &fit, opts)?;
    bands.check(&mut out);
    let sweep = verify::sweep(&bands.main, opts)?;
    let tightness = verify::tightness(&bands)?;
    verify::check_tightness(&mut out, &sweep, &tightness, &bands);
    let poles = verify::vertex_poles(&bands.model, &bands.main)?;
    verify::check_poles(&mut out, &poles);
    let trials = trials::simulate_trials(&p, &bands, opts)?;
    trials::check_trials(&mut out, &trials);
    figures::plot(&mut out, &fit, &bands, &poles, &tightness, &trials)?;

    let results = Results {
        fit,
        planar,
        bands,
        sweep,
        tightness,
        poles,
        trials,
    };
    let mut md = report::markdown(&results);
    md.push_str(&out.markdown.clone());
    out.summary = report::summary(&results, started.elapsed().as_secs_f64());
    out.markdown = md;
    Ok(out)
}
