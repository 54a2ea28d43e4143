//! The chapter-3 recipe `finite_frequency_observer` of `lpvev design`:
//! Theorem 3.2 / Corollary 3.1 (`lpvev_lpv::synthesis::finite_frequency_observer`)
//! for the `[vehicle]` bicycle model, written as an observer design file
//! (the same online block `x̂̇ = Ā(η)x̂ + B̄(η)δ + L(η)(r − C x̂)` as the
//! chapter-1 observer, so `simulate`, `replay`, `export` and `campaign`
//! run it unchanged).
//!
//! * Model: `m, I_z, l_f, l_r` and the nominal axle stiffnesses `c_f, c_r`
//!   of `[vehicle]`, deviations `Δc = stiffness_deviation · c` (default
//!   20 %, the book's `c_min = ⅔ c_max`), speed range of `[scheduling]` on
//!   the chord (triangle) polytope in `(1/vx, 1/vx²)`.
//! * The written vertices are `Āⱼ = 𝒜(c_f, c_r; ρⱼ)` and
//!   `B = [0, 𝔟(c_f; ρ₁ⱼ)]` (columns `[M_z, δ]`; the chapter-3 model has
//!   no yaw-moment input) at the premises `ρⱼ` of the triangle's vertices,
//!   `C = [0 1]`: the triangle is exact, so the blend is the model (3.2)
//!   at the measured speed.
//! * Certificate: the LMI margins of the solver's point, the library's
//!   frozen verification (band peak ≤ γ*, augmented poles in the disk,
//!   on the `(vx, N)` grid) and, recomputed here, the spectral abscissa of
//!   every frozen augmented system.

use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, FfObserverOptions, GkypCoupling, UncertainBicycle,
};
use lpvev_lpv::SchedulingMap;

use crate::design::book::margin;
use crate::design_file::{
    rows_of, BlockKind, CertificateJson, DesignFile, SchedulingJson, VehicleJson, VertexJson,
    FORMAT,
};
use crate::error::CliError;
use crate::spec::design::{band_omega, Coupling, DesignSpec, RecipeSpec};
use crate::spec::quantity::Dim;
use crate::spec::vehicle::bicycle_of;

/// Default band edge `ω̄` [rad/s] (0.4 Hz, §3.7).
pub const BAND: f64 = 0.8 * std::f64::consts::PI;
/// Default disk `𝒟(−500, 500)` [1/s].
pub const DISK: (f64, f64) = (-500.0, 500.0);
/// Default relative stiffness deviation.
pub const DEVIATION: f64 = 0.2;

fn failed<E: std::fmt::Display>(e: E) -> CliError {
    CliError::DesignFailed(e.to_string())
}

/// The uncertain model of a spec (nominal `[vehicle]` stiffnesses).
pub fn model(spec: &DesignSpec) -> Result<UncertainBicycle, CliError> {
    let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
    let RecipeSpec::FiniteFrequencyObserver {
        stiffness_deviation,
        ..
    } = &spec.recipe
    else {
        return Err(CliError::DesignFailed(format!(
            "{} is not finite_frequency_observer",
            spec.recipe.name()
        )));
    };
    let dev = match stiffness_deviation {
        Some(q) => q
            .si("recipe.stiffness_deviation", Dim::Ratio)
            .map_err(bad)?,
        None => DEVIATION,
    };
    let b = bicycle_of(&spec.vehicle.resolve().map_err(bad)?);
    Ok(UncertainBicycle {
        m: b.m,
        lf: b.lf,
        lr: b.lr,
        iz: b.iz,
        cf: b.cf,
        cr: b.cr,
        dcf: dev * b.cf,
        dcr: dev * b.cr,
    })
}

/// Runs the recipe and assembles the observer design file.
pub fn design(spec: &DesignSpec) -> Result<DesignFile, CliError> {
    let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
    let RecipeSpec::FiniteFrequencyObserver {
        band,
        disk_center,
        disk_radius,
        coupling,
        ..
    } = &spec.recipe
    else {
        return Err(CliError::DesignFailed(format!(
            "{} is not finite_frequency_observer",
            spec.recipe.name()
        )));
    };
    let params = spec.vehicle.resolve().map_err(bad)?;
    let sched = spec.scheduling.resolve().map_err(bad)?;
    let options = spec.options.resolve().map_err(bad)?;
    let (v_min, v_max) = sched.map.speed_range().unwrap_or((0.0, 0.0));
    let model = model(spec)?;
    let omega = match band {
        Some(q) => band_omega(q).map_err(bad)?,
        None => Some(BAND),
    };
    let (center, radius) = (disk_center.unwrap_or(DISK.0), disk_radius.unwrap_or(DISK.1));
    let opts = FfObserverOptions {
        band: omega.map_or(Band::Entire, |omega| Band::Low { omega }),
        k: -center,
        r: radius,
        coupling: match coupling.unwrap_or(Coupling::AsPrinted) {
            Coupling::AsPrinted => GkypCoupling::AsPrinted,
            Coupling::Decoupled => GkypCoupling::Decoupled,
        },
        grid_speeds: options.grid_points.clamp(2, 201),
        ..FfObserverOptions::default()
    };
    let d = finite_frequency_observer(&model, v_min, v_max, &opts).map_err(failed)?;

    // Spectral abscissa of every frozen augmented system of the verification.
    let mut worst_abscissa = f64::NEG_INFINITY;
    for f in &d.frozen {
        let a = d
            .augmented_system(f.vx, f.n)
            .and_then(|s| Ok(s.spectral_abscissa()?))
            .map_err(failed)?;
        worst_abscissa = worst_abscissa.max(a);
    }
    let lmi_margin = margin(&d.certificate);
    let worst_band = d.worst_band_gain();
    let worst_excess = d.worst_disk_excess();
    let holds = lmi_margin > 0.0
        && d.certificate.holds()
        && d.gamma.is_finite()
        && worst_band <= d.gamma * (1.0 + 1e-6)
        && worst_excess < 0.0
        && worst_abscissa < 0.0;
    if !holds {
        return Err(CliError::DesignFailed(format!(
            "Theorem 3.2: certificate does not hold (LMI margin {lmi_margin:e}, worst band peak {worst_band} vs γ* {}, disk excess {worst_excess:e}, spectral abscissa {worst_abscissa:e})",
            d.gamma
        )));
    }

    let map = SchedulingMap::InverseSpeedTriangle { v_min, v_max };
    let vertices = map
        .vertex_premises()
        .iter()
        .map(|rho| {
            let a = model.a_block(model.cf, model.cr, rho[0], rho[1], 1.0);
            let b = model.b_block(model.cf, rho[0]);
            VertexJson {
                a: rows_of(&a),
                b: vec![vec![0.0, b[(0, 0)]], vec![0.0, b[(1, 0)]]],
                c: vec![vec![0.0, 1.0]],
            }
        })
        .collect::<Vec<_>>();
    let band_text = match omega {
        Some(w) => format!("band [0, {w}] rad/s"),
        None => "entire frequency range".into(),
    };
    let mut f = DesignFile {
        format: FORMAT.into(),
        software: format!("lpvev {}", env!("CARGO_PKG_VERSION")),
        recipe: spec.recipe.name().into(),
        theorem: format!(
            "Theorem 3.2 / Corollary 3.1 (finite-frequency H∞ observer, {band_text}, pole disk 𝒟({center}, {radius}), {:?} multiplier)",
            opts.coupling
        ),
        kind: BlockKind::Observer,
        spec: spec.clone(),
        vehicle: VehicleJson {
            preset: params.name.clone(),
            m: model.m,
            iz: model.iz,
            lf: model.lf,
            lr: model.lr,
            cf: model.cf,
            cr: model.cr,
        },
        scheduling: SchedulingJson {
            polytope: spec.scheduling.polytope,
            v_min_mps: v_min,
            v_max_mps: v_max,
            rate_max_mps2: sched.rate_max,
        },
        states: vec!["beta_hat_rad".into(), "r_hat_radps".into()],
        inputs: vec!["mz_nm".into(), "delta_rad".into()],
        outputs: vec!["r_meas_radps".into()],
        vertices,
        gains: d.gains.iter().map(rows_of).collect(),
        gamma: d.gamma,
        certificate: CertificateJson {
            holds,
            lmi_margin,
            lmi_constraints: d.certificate.entries.len(),
            solver_status: d.certificate.status.as_str().to_string(),
            solver_iterations: d.certificate.info.iterations,
            grid_points: d.frozen.len(),
            grid_worst_hinf: worst_band,
            grid_worst_spectral_abscissa: worst_abscissa,
            tau: None,
            relaxation: "vertex conditions Θᵢⱼ + Θⱼᵢ ≺ 0 (i ≤ j), (3.23)–(3.24)".into(),
            robustness: None,
            band_radps: omega,
            disk: Some([center, radius]),
            worst_disk_excess: Some(worst_excess),
            sample_rate: None,
        },
        integrity: None,
    };
    f.certificate.sample_rate = crate::sample_rate::of_block(&f);
    Ok(f)
}
