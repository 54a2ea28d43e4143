//! `lpvev design SPEC -o design.json`: builds the bicycle LPV model from the
//! spec's vehicle and scheduling, runs the recipe, checks the certificate
//! (and the `[uncertainty]` robustness check), and writes the design file.
//!
//! | recipe (`[recipe] kind`) | theorem | plant |
//! |---|---|---|
//! | `observer` | Thm 1.5 / Cor 1.1 | `BicycleParams::observer_polytope`: `y = r`, `w = δ` |
//! | `state_feedback_quadratic` | Thm 1.3 | `BicycleParams::state_feedback_polytope`: `u = M_z`, `w = δ`, `z = [β, r, ρ_u M_z]` |
//! | `state_feedback_poly_quadratic` | Thm 1.4 | the same with `|v̇x| ≤ rate_max` |
//!
//! A recipe error or a failing certificate is exit code 1 and no file.
//! The file written is sealed with its SHA-256 digest
//! ([`crate::integrity::sealed_text`]).

use std::path::Path;
use std::process::ExitCode;

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::{
    observer, state_feedback_poly_quadratic, state_feedback_quadratic, Design,
};
use lpvev_lpv::{LpvError, PolytopicSystem, SchedulingMap, StateSpace};

use crate::design_file::{
    rows_of, BlockKind, CertificateJson, DesignFile, RobustnessJson, SchedulingJson, VehicleJson,
    VertexJson, FORMAT,
};
use crate::error::CliError;
use crate::output_dir::{FileKind, Guard};
use crate::spec::design::{DesignSpec, ObserverOutput, RecipeSpec, SteeringInput, Uncertainty};
use crate::spec::vehicle::bicycle_of;
use crate::spec::{in_file, read_toml};

/// Default weight `ρ_u` of `M_z` in the state-feedback performance output.
const INPUT_WEIGHT: f64 = 1e-3;

/// Grid speeds of the robustness check.
const ROBUST_GRID: usize = 41;

/// Runs the subcommand.
pub fn run(spec_path: &Path, out: &Path, json: bool, quiet: bool) -> Result<ExitCode, CliError> {
    let guard = Guard::new(out, &[spec_path])?;
    guard.check_file(FileKind::Design)?;
    let spec: DesignSpec = read_toml(spec_path)?;
    spec.validate().map_err(in_file(spec_path))?;
    let progress = crate::progress::spinner(quiet, "designing (LMIs + certificate)");
    // (file text, --json fields, the text line before "— certified")
    let (text, mut summary, line, rate) = if spec.recipe.is_book() {
        let mut f = book::design(&spec)?;
        let rate = f
            .details
            .get("sample_rate")
            .and_then(|v| serde_json::from_value::<crate::sample_rate::PoleRate>(v.clone()).ok());
        (
            crate::integrity::sealed_text(&mut f)?,
            serde_json::json!({
                "recipe": f.recipe,
                "gamma": f.gamma,
                "beta": f.beta,
                "lmi_margin": f.certificate.lmi_margin,
                "certified": f.certificate.holds,
            }),
            format!(
                "{}: γ* = {:.6}{}, LMI margin {:.3e}, {}",
                f.theorem,
                f.gamma,
                f.beta.map(|b| format!(", β* = {b:.6}")).unwrap_or_default(),
                f.certificate.lmi_margin,
                f.certificate.grid_summary
            ),
            rate,
        )
    } else {
        let mut f = design(&spec)?;
        let rate = f.certificate.sample_rate;
        let text = crate::integrity::sealed_text(&mut f)?;
        let c = &f.certificate;
        let what = if c.band_radps.is_some() {
            "band peak"
        } else {
            "H∞"
        };
        (
            text,
            serde_json::json!({
                "recipe": f.recipe,
                "gamma": f.gamma,
                "lmi_margin": c.lmi_margin,
                "grid_worst_hinf": c.grid_worst_hinf,
                "certified": c.holds,
            }),
            format!(
                "{}: γ* = {:.6}, LMI margin {:.3e}, worst frozen {what} {:.6} on {} loops",
                f.theorem, f.gamma, c.lmi_margin, c.grid_worst_hinf, c.grid_points
            ),
            rate,
        )
    };
    if let Some(p) = &rate {
        summary["fastest_pole_1ps"] = p.fastest_pole_1ps.into();
        summary["max_sample_period_s"] = p.max_sample_period_s.into();
    }
    progress.finish_and_clear();
    guard.write_file(FileKind::Design, text.as_bytes())?;
    if json {
        summary["design"] = out.display().to_string().into();
        println!("{summary}");
    } else if !quiet {
        println!("{line} — certified; written to {}", out.display());
        if let Some(p) = &rate {
            println!("{}", crate::sample_rate::design_line(p));
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn failed(e: LpvError) -> CliError {
    CliError::DesignFailed(e.to_string())
}

/// Builds the model, runs the recipe and assembles the design file.
pub fn design(spec: &DesignSpec) -> Result<DesignFile, CliError> {
    if let RecipeSpec::FiniteFrequencyObserver { .. } = spec.recipe {
        return crate::design_ch3::design(spec);
    }
    let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
    let params = spec.vehicle.resolve().map_err(bad)?;
    let bicycle = bicycle_of(&params);
    let sched = spec.scheduling.resolve().map_err(bad)?;
    let uncertainty = spec.uncertainty.resolve().map_err(bad)?;
    let mut options = spec.options.resolve().map_err(bad)?;
    let map = sched.map.clone();

    let (kind, plant, design, online, hz, steering_known, weight): Parts = match &spec.recipe {
        RecipeSpec::Observer { output, steering } => {
            let plant = bicycle.observer_polytope(map.clone()).map_err(failed)?;
            let hz = match output {
                ObserverOutput::FullState => Mat::identity(2, 2),
                ObserverOutput::Sideslip => {
                    Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 })
                }
            };
            let d = observer(&plant, &hz, &options).map_err(failed)?;
            let known = *steering == SteeringInput::Known;
            let online = plant
                .vertices()
                .iter()
                .map(|v| VertexJson {
                    a: rows_of(&v.a),
                    b: (0..2)
                        .map(|i| vec![v.b[(i, 0)], if known { v.e[(i, 0)] } else { 0.0 }])
                        .collect(),
                    c: rows_of(&v.c),
                })
                .collect();
            (BlockKind::Observer, plant, d, online, hz, known, 0.0)
        }
        RecipeSpec::StateFeedbackQuadratic { input_weight } => {
            let w = input_weight.unwrap_or(INPUT_WEIGHT);
            let plant = bicycle
                .state_feedback_polytope(map.clone(), w)
                .map_err(failed)?;
            let d = state_feedback_quadratic(&plant, &options).map_err(failed)?;
            feedback_parts(plant, d, w)
        }
        RecipeSpec::StateFeedbackPolyQuadratic { input_weight, taus } => {
            let w = input_weight.unwrap_or(INPUT_WEIGHT);
            if let Some(t) = taus {
                options.taus = t.clone();
            }
            let plant = bicycle
                .state_feedback_polytope(map.clone(), w)
                .and_then(|p| p.with_parameter_rates(&[(-sched.rate_max, sched.rate_max)]))
                .map_err(failed)?;
            let d = state_feedback_poly_quadratic(&plant, &options).map_err(failed)?;
            feedback_parts(plant, d, w)
        }
        _ => {
            return Err(CliError::DesignFailed(format!(
                "{}: a chapter 2–7 recipe writes a different design file",
                spec.recipe.name()
            )))
        }
    };
    // The recipes return Err unless the certificate holds; re-check what is written.
    let holds = design.lmi_margin() > 0.0 && design.lmi.holds() && design.grid.holds();
    if !holds {
        return Err(CliError::DesignFailed(format!(
            "{}: certificate does not hold",
            design.recipe
        )));
    }
    let robustness = if uncertainty.is_some() {
        let r = robustness(
            &bicycle,
            &plant,
            &design,
            kind,
            &hz,
            steering_known,
            weight,
            &uncertainty,
        )?;
        if !r.holds {
            return Err(CliError::DesignFailed(format!(
                "robustness check of [uncertainty] failed: a frozen system is unstable (spectral abscissa {:e})",
                r.worst_spectral_abscissa
            )));
        }
        Some(r)
    } else {
        None
    };
    let (v_min, v_max) = map.speed_range().unwrap_or((0.0, 0.0));
    let (states, inputs, outputs) = match kind {
        BlockKind::Observer => (
            vec!["beta_hat_rad".into(), "r_hat_radps".into()],
            vec!["mz_nm".into(), "delta_rad".into()],
            vec!["r_meas_radps".into()],
        ),
        BlockKind::StateFeedback => (
            vec!["beta_rad".into(), "r_radps".into()],
            vec!["mz_nm".into(), "delta_rad".into()],
            vec!["beta_rad".into(), "r_radps".into()],
        ),
    };
    let mut f = DesignFile {
        format: FORMAT.into(),
        software: format!("lpvev {}", env!("CARGO_PKG_VERSION")),
        recipe: spec.recipe.name().into(),
        theorem: design.recipe.into(),
        kind,
        spec: spec.clone(),
        vehicle: VehicleJson {
            preset: params.name.clone(),
            m: bicycle.m,
            iz: bicycle.iz,
            lf: bicycle.lf,
            lr: bicycle.lr,
            cf: bicycle.cf,
            cr: bicycle.cr,
        },
        scheduling: SchedulingJson {
            polytope: spec.scheduling.polytope,
            v_min_mps: v_min,
            v_max_mps: v_max,
            rate_max_mps2: sched.rate_max,
        },
        states,
        inputs,
        outputs,
        vertices: online,
        gains: design.gains.iter().map(rows_of).collect(),
        gamma: design.gamma,
        certificate: CertificateJson {
            holds,
            lmi_margin: design.lmi_margin(),
            lmi_constraints: design.lmi.entries.len(),
            solver_status: design.lmi.status.as_str().to_string(),
            solver_iterations: design.lmi.info.iterations,
            grid_points: design.grid.points.len(),
            grid_worst_hinf: design.grid.worst_hinf,
            grid_worst_spectral_abscissa: design.grid.worst_abscissa,
            tau: design.tau,
            relaxation: format!("{:?}", design.relaxation),
            robustness,
            band_radps: None,
            disk: None,
            worst_disk_excess: None,
            sample_rate: None,
        },
        integrity: None,
    };
    f.certificate.sample_rate = crate::sample_rate::of_block(&f);
    Ok(f)
}

/// What a recipe arm returns: block kind, plant, design, online model,
/// `H_z`, whether the steering is a known input, and `ρ_u`.
type Parts = (
    BlockKind,
    PolytopicSystem,
    Design,
    Vec<VertexJson>,
    Mat<f64>,
    bool,
    f64,
);

/// The parts of a state-feedback design with input weight `w`.
fn feedback_parts(plant: PolytopicSystem, d: Design, w: f64) -> Parts {
    let online = feedback_vertices(&plant);
    (
        BlockKind::StateFeedback,
        plant,
        d,
        online,
        Mat::identity(2, 2),
        true,
        w,
    )
}

/// The online model of a state feedback: `A`, `B = [B₁ E]`, `C = I`-rows
/// (kept for the exported header; the feedback step uses only the gains).
fn feedback_vertices(plant: &PolytopicSystem) -> Vec<VertexJson> {
    plant
        .vertices()
        .iter()
        .map(|v| VertexJson {
            a: rows_of(&v.a),
            b: (0..2).map(|i| vec![v.b[(i, 0)], v.e[(i, 0)]]).collect(),
            c: vec![vec![0.0, 1.0]],
        })
        .collect()
}

/// Frozen-parameter robustness check at every corner of the deviation box
/// and every grid speed (module doc of `spec::design::UncertaintySpec`).
///
/// With `A_p, B_p, E_p` the perturbed plant at `vx` and `A_n, E_n` the
/// nominal polytopic model at `η(vx)`:
/// * state feedback: `ẋ = (A_p + B_p K(η)) x + E_p δ`, `z = (C + D K) x`;
/// * observer (plant + nominal observer, `e = x − x̂`):
///   `d/dt [x; e] = [A_p 0; A_p − A_n  A_n − L C] [x; e] + [E_p; E_p − E_n] δ`
///   (`E_n` dropped when the steering is unknown), `z = H_z e`.
#[allow(clippy::too_many_arguments)]
fn robustness(
    nominal: &BicycleParams,
    plant: &PolytopicSystem,
    design: &Design,
    kind: BlockKind,
    hz: &Mat<f64>,
    steering_known: bool,
    weight: f64,
    u: &Uncertainty,
) -> Result<RobustnessJson, CliError> {
    let corners = |d: f64| {
        if d > 0.0 {
            vec![1.0 - d, 1.0 + d]
        } else {
            vec![1.0]
        }
    };
    let map: &SchedulingMap = plant.map();
    let mut worst_a = f64::NEG_INFINITY;
    let mut worst_h: f64 = 0.0;
    let mut points = 0;
    for &cs in &corners(u.cornering_stiffness) {
        for &ms in &corners(u.mass) {
            let p = BicycleParams {
                cf: nominal.cf * cs,
                cr: nominal.cr * cs,
                m: nominal.m * ms,
                iz: nominal.iz * ms,
                ..*nominal
            };
            for theta in map.grid(ROBUST_GRID) {
                let vx = theta[0];
                let eta = map.weights(&theta).map_err(failed)?;
                let n = plant.at_weights(&eta).map_err(failed)?;
                let pm = p.matrices_at_speed(vx).map_err(failed)?;
                let gain = design.gain(&theta).map_err(failed)?;
                let sys = match kind {
                    BlockKind::StateFeedback => {
                        let c = Mat::from_fn(3, 2, |i, j| if i == j { 1.0 } else { 0.0 });
                        let d = Mat::from_fn(3, 1, |i, _| if i == 2 { weight } else { 0.0 });
                        StateSpace::new(
                            &pm.a + &pm.b1 * &gain,
                            pm.b2.clone(),
                            &c + &d * &gain,
                            Mat::zeros(3, 1),
                        )
                    }
                    BlockKind::Observer => {
                        let ae = &n.a - &gain * &n.c;
                        let a = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
                            (true, true) => pm.a[(i, j)],
                            (true, false) => 0.0,
                            (false, true) => pm.a[(i - 2, j)] - n.a[(i - 2, j)],
                            (false, false) => ae[(i - 2, j - 2)],
                        });
                        let b = Mat::from_fn(4, 1, |i, _| {
                            if i < 2 {
                                pm.b2[(i, 0)]
                            } else if steering_known {
                                pm.b2[(i - 2, 0)] - n.e[(i - 2, 0)]
                            } else {
                                pm.b2[(i - 2, 0)]
                            }
                        });
                        let c =
                            Mat::from_fn(
                                hz.nrows(),
                                4,
                                |i, j| if j < 2 { 0.0 } else { hz[(i, j - 2)] },
                            );
                        StateSpace::new(a, b, c, Mat::zeros(hz.nrows(), 1))
                    }
                }
                .map_err(|e| CliError::DesignFailed(e.to_string()))?;
                let abscissa = sys
                    .spectral_abscissa()
                    .map_err(|e| CliError::DesignFailed(e.to_string()))?;
                worst_a = worst_a.max(abscissa);
                if abscissa < 0.0 {
                    let h = sys
                        .hinf_norm()
                        .map_err(|e| CliError::DesignFailed(e.to_string()))?;
                    worst_h = worst_h.max(h);
                } else {
                    worst_h = f64::INFINITY;
                }
                points += 1;
            }
        }
    }
    Ok(RobustnessJson {
        uncertainty: *u,
        points,
        worst_spectral_abscissa: worst_a,
        worst_hinf: worst_h,
        holds: worst_a < 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> DesignSpec {
        toml::from_str(text).expect("example spec")
    }

    #[test]
    fn the_design_file_round_trips_exactly() {
        let f = design(&spec(include_str!("../../../examples/ch1_observer.toml"))).unwrap();
        let text = serde_json::to_string_pretty(&f).unwrap();
        let back: DesignFile = serde_json::from_str(&text).unwrap();
        assert_eq!(back, f, "every f64 reads back bit for bit");
        assert!(back.check().is_ok());
    }

    #[test]
    fn robustness_check_is_exact_without_deviation_and_grows_with_it() {
        // With no deviation and the exact chord map, plant and observer model
        // coincide and the steering is known: the error is not excited at all.
        let mut s = spec(include_str!("../../../examples/ch1_observer.toml"));
        s.uncertainty = Default::default();
        let f = design(&s).unwrap();
        assert!(f.certificate.robustness.is_none());
        let params = s.vehicle.resolve().unwrap();
        let b = bicycle_of(&params);
        let map = s.scheduling.resolve().unwrap().map;
        let plant = b.observer_polytope(map).unwrap();
        let d = observer(&plant, &Mat::identity(2, 2), &s.options.resolve().unwrap()).unwrap();
        let none = Uncertainty::default();
        let r0 = robustness(
            &b,
            &plant,
            &d,
            BlockKind::Observer,
            &Mat::identity(2, 2),
            true,
            0.0,
            &none,
        )
        .unwrap();
        assert!(r0.holds && r0.worst_hinf < 1e-9, "{r0:?}");
        let some = Uncertainty {
            cornering_stiffness: 0.1,
            mass: 0.0,
        };
        let small = robustness(
            &b,
            &plant,
            &d,
            BlockKind::Observer,
            &Mat::identity(2, 2),
            true,
            0.0,
            &some,
        )
        .unwrap();
        let larger = robustness(
            &b,
            &plant,
            &d,
            BlockKind::Observer,
            &Mat::identity(2, 2),
            true,
            0.0,
            &Uncertainty {
                cornering_stiffness: 0.3,
                ..some
            },
        )
        .unwrap();
        assert!(
            small.worst_hinf > 1e-6 && larger.worst_hinf > small.worst_hinf,
            "{small:?} {larger:?}"
        );
        assert_eq!(small.points, 2 * ROBUST_GRID);
    }

    #[test]
    fn nominal_feedback_robustness_stays_within_the_certified_bound() {
        // Δ = 0: the frozen closed loops are those of the grid verification,
        // so their H∞ norms are bounded by γ*.
        let s = spec(include_str!("../../../examples/ch1_state_feedback.toml"));
        let params = s.vehicle.resolve().unwrap();
        let b = bicycle_of(&params);
        let sched = s.scheduling.resolve().unwrap();
        let plant = b
            .state_feedback_polytope(sched.map, 1e-4)
            .unwrap()
            .with_parameter_rates(&[(-3.0, 3.0)])
            .unwrap();
        let d = state_feedback_quadratic(&plant, &lpvev_lpv::synthesis::DesignOptions::default())
            .unwrap();
        let r = robustness(
            &b,
            &plant,
            &d,
            BlockKind::StateFeedback,
            &Mat::identity(2, 2),
            true,
            1e-4,
            &Uncertainty::default(),
        )
        .unwrap();
        assert!(
            r.holds && r.worst_hinf <= d.gamma * (1.0 + 1e-6),
            "{r:?} vs γ {}",
            d.gamma
        );
        assert!(
            r.worst_hinf > 0.5 * d.grid.worst_hinf,
            "{r:?} vs grid {}",
            d.grid.worst_hinf
        );
    }
}

/// The recipes of chapters 2, 4–7 (`[recipe] kind` of
/// [`RecipeSpec::is_book`]), each run with the chapter application's
/// design model and the book's settings unless the spec overrides them
/// (chapter 3 is [`crate::design_ch3`]):
///
/// | recipe | theorem | model | speed range |
/// |---|---|---|---|
/// | `sliding_mode_observer` | Thm 2.1 (Observer 1, `kᵢ ∈ [k_min, k_max]`) | `ch2::design::design_model` of `[vehicle]` | `[scheduling]` |
/// | `fault_detector` | Cor 4.1 | `ch4::design_model` (egv_ch4, ±20 % stiffness) | `[scheduling]` |
/// | `output_feedback` | Thms 5.1/5.2 | `ch5::model::design_plant_in` of `[vehicle]` | `[scheduling]` (2 vertices in `1/vx`) |
/// | `delayed_feedback` | Thm 6.1 | the chapter-6 plant of `[vehicle]` at the middle speed | one gain, delay margin verified on 11 frozen speeds of `[scheduling]` |
/// | `input_constrained` | Thm 7.2, `γ₁ = factor · γ₁*` | `ch7::model::DesignData` (Table 7.1) | `[scheduling]` (rectangle) |
pub(crate) mod book {
    use faer::Mat;
    use lpvev_apps::{ch2, ch4, ch5, ch7};
    use lpvev_lmi::Certificate;
    use lpvev_lpv::synthesis::delayed_feedback::{
        delay_margin, delayed_state_feedback, omega_grid, DelayOptions, Thm61, UncertainPlant,
    };
    use lpvev_lpv::synthesis::fault_detector::{fault_detector, DetectorSettings};
    use lpvev_lpv::synthesis::input_constrained::{gamma1_min, input_constrained, InputConstraint};
    use lpvev_lpv::synthesis::output_feedback::output_feedback;
    use lpvev_lpv::synthesis::sliding_mode_observer::sliding_mode_observer;
    use lpvev_lpv::synthesis::DesignOptions;
    use lpvev_vehicle::linear::path_following;
    use lpvev_vehicle::VehicleParams;
    use serde_json::json;

    use super::{rows_of, CliError, DesignSpec, RecipeSpec};
    use crate::design_file::{BookCertificateJson, BookDesignFile, BookSchedulingJson, FORMAT};
    use crate::spec::design::{DelayVariant, SwitchingForm, DEFAULT_EPS_Y};
    use crate::spec::quantity::Dim;

    fn failed<E: std::fmt::Display>(e: E) -> CliError {
        CliError::DesignFailed(e.to_string())
    }

    /// Tightest strict-LMI margin of a certificate (as `Design::lmi_margin`).
    pub fn margin(c: &Certificate) -> f64 {
        c.entries
            .iter()
            .filter(|e| e.relation.is_strict())
            .map(|e| match e.measure {
                lpvev_lmi::Measure::MaxEigenvalue => -e.value,
                _ => e.value,
            })
            .fold(f64::INFINITY, f64::min)
    }

    struct Parts {
        theorem: String,
        map: String,
        range: (f64, f64),
        gains_meaning: &'static str,
        gains: Vec<Vec<Vec<f64>>>,
        gamma: f64,
        beta: Option<f64>,
        details: serde_json::Value,
        lmi: Certificate,
        grid_holds: bool,
        grid_points: usize,
        grid_summary: String,
    }

    /// Frozen speeds of the chapter-6 range verification.
    pub const RANGE_SPEEDS: usize = 11;

    fn path_model(p: &VehicleParams, vx: f64, c: f64) -> (Mat<f64>, Mat<f64>) {
        let m = path_following(p, vx, p.cf() * c, p.cr() * c);
        (
            Mat::from_fn(4, 4, |i, j| m.a[i][j]),
            Mat::from_fn(4, 1, |i, _| m.b[i][0]),
        )
    }

    /// The chapter-6 uncertain plant (spec §B.4 factorisation, as
    /// `ch6::design::plant`) of `p` at the speed `vx`.
    pub fn ch6_plant(p: &VehicleParams, vx: f64) -> Result<UncertainPlant, CliError> {
        let u = p.cornering_uncertainty;
        let (a0, b0) = path_model(p, vx, 1.0);
        let (ap, bp) = path_model(p, vx, 1.0 + u);
        let h = Mat::from_fn(4, 2, |i, j| if i == j + 2 { 1.0 } else { 0.0 });
        let e1 = Mat::from_fn(2, 4, |i, j| ap[(i + 2, j)] - a0[(i + 2, j)]);
        let e2 = Mat::from_fn(2, 1, |i, _| bp[(i + 2, 0)] - b0[(i + 2, 0)]);
        UncertainPlant::new(a0, b0, h, e1, e2, Mat::identity(4, 4)).map_err(failed)
    }

    /// `(vx, delay margin, λ)` of the gain `k` on [`RANGE_SPEEDS`] frozen
    /// speeds of `range` × `λ ∈ {−1, 0, 1}` (0 when `A + BK` is not Hurwitz).
    pub fn ch6_range_check(
        p: &VehicleParams,
        range: (f64, f64),
        k: &Mat<f64>,
    ) -> Result<Vec<(f64, f64, f64)>, CliError> {
        let omegas = omega_grid(4000);
        let mut out = Vec::new();
        for i in 0..RANGE_SPEEDS {
            let vx = range.0 + (range.1 - range.0) * i as f64 / (RANGE_SPEEDS - 1) as f64;
            let plant = ch6_plant(p, vx)?;
            for lambda in [-1.0, 0.0, 1.0] {
                let m =
                    delay_margin(&plant.a(lambda), &plant.b(lambda), k, &omegas).map_err(failed)?;
                out.push((vx, m, lambda));
            }
        }
        Ok(out)
    }

    /// Runs a chapter 2–7 recipe and assembles its design file.
    pub fn design(spec: &DesignSpec) -> Result<BookDesignFile, CliError> {
        let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
        let params = spec.vehicle.resolve().map_err(bad)?;
        let sched = spec.scheduling.resolve().map_err(bad)?;
        let options = spec.options.resolve().map_err(bad)?;
        let (v_min, v_max) = sched.map.speed_range().unwrap_or((0.0, 0.0));
        let p = match &spec.recipe {
            RecipeSpec::SlidingModeObserver {
                k_min,
                k_max,
                switching,
                eps_y,
            } => {
                let mut cfg = ch2::design::DesignConfig::for_vehicle(&params);
                cfg.v_range = (v_min, v_max);
                cfg.k_range = (k_min.unwrap_or(0.9), k_max.unwrap_or(1.1));
                let eps_y = match eps_y {
                    Some(q) => q.si("recipe.eps_y", Dim::AngularRate).map_err(bad)?,
                    None => DEFAULT_EPS_Y,
                };
                let switching = switching.unwrap_or(SwitchingForm::DeadZone);
                let problem = ch2::design::problem(&cfg, true).map_err(failed)?;
                let d = sliding_mode_observer(&problem, &cfg.options).map_err(failed)?;
                let verts = d.problem.sys.vertices();
                let unit = |i: usize| -> Vec<f64> {
                    (0..verts.len())
                        .map(|j| f64::from(u8::from(i == j)))
                        .collect()
                };
                Parts {
                    theorem: "Theorem 2.1 (sliding-mode observer, Observer 1)".into(),
                    map: format!("{:?}", d.problem.sys.map()),
                    range: (v_min, v_max),
                    gains_meaning: "L̂ⱼ per vertex of the chapter-2 polytope",
                    gains: d.l_hat.iter().map(rows_of).collect(),
                    gamma: d.gamma,
                    beta: None,
                    details: json!({
                        "k_range": [cfg.k_range.0, cfg.k_range.1],
                        "lambda": d.lambda,
                        "delta1_nm": cfg.delta1,
                        "delta2": d.delta2,
                        "f": d.f.iter().map(rows_of).collect::<Vec<_>>(),
                        "p": rows_of(&d.p),
                        "vertices": verts.iter().map(|v| json!({
                            "a": rows_of(&v.a),
                            "b1": rows_of(&v.b),
                            "b2": rows_of(&v.e),
                        })).collect::<Vec<_>>(),
                        "c": rows_of(&verts[0].c),
                        "psi": [d.psi[0], d.psi[1], d.psi[2]],
                        "psi4": d.psi4,
                        "zeta": d.zeta,
                        "c1": (0..verts.len()).map(|i| d.c1(&unit(i))).collect::<Vec<_>>(),
                        "c2": (0..verts.len()).map(|i| d.c2(&unit(i))).collect::<Vec<_>>(),
                        "switching": switching,
                        "eps_y_radps": eps_y,
                    }),
                    grid_holds: d.grid.holds(),
                    grid_points: d.grid.points.len(),
                    grid_summary: format!(
                        "frozen error dynamics: worst spectral abscissa {:e} 1/s, worst H∞ {}",
                        d.grid.worst_abscissa, d.grid.worst_hinf
                    ),
                    lmi: d.lmi,
                }
            }
            RecipeSpec::FaultDetector { band_hz } => {
                let band_hz = band_hz.unwrap_or(0.5);
                let mut model = ch4::design_model();
                model.v_min = v_min;
                model.v_max = v_max;
                let settings = DetectorSettings {
                    band: 2.0 * std::f64::consts::PI * band_hz,
                    ..DetectorSettings::default()
                };
                let d = fault_detector(&model, &settings).map_err(failed)?;
                let v = &d.verification;
                let ok = v.points.iter().all(|c| {
                    c.min_gain_fault >= d.beta * (1.0 - 1e-6)
                        && c.max_gain_disturbance <= d.gamma * (1.0 + 1e-6)
                });
                Parts {
                    theorem: "Corollary 4.1 (finite-frequency H−/H∞ fault detector)".into(),
                    map: format!("inverse speed 1/vx, vx ∈ [{v_min}, {v_max}] m/s"),
                    range: (v_min, v_max),
                    gains_meaning: "L̃ⱼ per vertex",
                    gains: d.l_tilde.iter().map(rows_of).collect(),
                    gamma: d.gamma,
                    beta: Some(d.beta),
                    details: json!({
                        "band_hz": band_hz,
                        "band_radps": d.band,
                        "vertices": d.model.vertices().iter().map(|v| json!({
                            "a": rows_of(&v.a),
                            "b": rows_of(&v.b),
                        })).collect::<Vec<_>>(),
                        "g2": d.g2.iter().map(rows_of).collect::<Vec<_>>(),
                        "worst_fault_gain": v.worst_fault_gain,
                        "worst_disturbance_gain": v.worst_disturbance_gain,
                    }),
                    grid_holds: ok,
                    grid_points: v.points.len(),
                    grid_summary: format!(
                        "frozen (speed, stiffness) points, dense in-band sweep: min |G_f| {} ≥ β*, max |G_d| {} ≤ γ*",
                        v.worst_fault_gain, v.worst_disturbance_gain
                    ),
                    lmi: d.lmi,
                }
            }
            RecipeSpec::OutputFeedback {
                effort_weight,
                pole_disk,
                epsilons,
            } => {
                let plant = ch5::model::design_plant_in(&params, v_min, v_max).map_err(failed)?;
                let mut o = ch5::design_options(true);
                o.effort_weight = effort_weight.unwrap_or(ch5::EFFORT_WEIGHT);
                if let Some(r) = pole_disk {
                    o.pole_disk = Some(*r);
                }
                if let Some(e) = epsilons {
                    o.epsilons = e.clone();
                }
                o.grid_points = options.grid_points;
                let d = output_feedback(&plant, &o).map_err(failed)?;
                let k = &d.controller;
                let nv = k.bk.len();
                let gains = (0..nv)
                    .map(|j| {
                        let (nk, ny) = (k.bk[j].nrows(), k.bk[j].ncols());
                        let m = k.ck[j].nrows();
                        rows_of(&Mat::from_fn(nk + m, nk + ny, |r, c| {
                            match (r < nk, c < nk) {
                                (true, true) => k.ak[j][j][(r, c)],
                                (true, false) => k.bk[j][(r, c - nk)],
                                (false, true) => k.ck[j][(r - nk, c)],
                                (false, false) => k.dk[(r - nk, c - nk)],
                            }
                        }))
                    })
                    .collect();
                let all = |ms: Vec<&Mat<f64>>| ms.into_iter().map(rows_of).collect::<Vec<_>>();
                Parts {
                    theorem: format!(
                        "Theorems 5.1/5.2 (robust H∞ dynamic output feedback), ε₁ = {}",
                        d.epsilon1
                    ),
                    map: format!("{:?}", plant.map()),
                    range: (v_min, v_max),
                    gains_meaning: "controller vertex j: [A_k,jj B_kj; C_kj D_k] (A_k,ij for i ≠ j in details.ak)",
                    gains,
                    gamma: d.gamma,
                    beta: None,
                    details: json!({
                        "epsilon1": d.epsilon1,
                        "effort_weight_per_knm": o.effort_weight,
                        "effort_weight_si": d.effort_weight_si,
                        "pole_disk_radps": o.pole_disk,
                        "lambdas": o.lambdas,
                        "ak": k.ak.iter().map(|row| all(row.iter().collect())).collect::<Vec<_>>(),
                        "bk": all(k.bk.iter().collect()),
                        "ck": all(k.ck.iter().collect()),
                        "dk": rows_of(&k.dk),
                        "analysis_gamma": d.analysis.gamma,
                        "max_nominal_pole_modulus_radps": d.max_nominal_pole_modulus,
                        "plant": {
                            "a0": all((0..plant.nvertices()).map(|i| plant.a0(i)).collect()),
                            "e1": all((0..plant.nvertices()).map(|i| plant.e1(i)).collect()),
                            "b": rows_of(plant.b()),
                            "b1": rows_of(plant.b1()),
                            "c1": rows_of(plant.c1()),
                            "c2": rows_of(plant.c2()),
                            "h": rows_of(plant.h()),
                        },
                        "sweep": d.sweep.iter().map(|t| json!({"epsilon1": t.epsilon1, "gamma": t.gamma})).collect::<Vec<_>>(),
                    }),
                    grid_holds: d.grid.failure().is_none() && d.grid.worst_hinf <= d.gamma * (1.0 + 1e-6),
                    grid_points: d.grid.points.len(),
                    grid_summary: format!(
                        "frozen (vx, λ) loops: worst spectral abscissa {:e} 1/s, worst H∞ {} ≤ γ*; Theorem 5.1 re-solved for the controller: γ {}",
                        d.grid.worst_abscissa, d.grid.worst_hinf, d.analysis.gamma
                    ),
                    lmi: d.lmi,
                }
            }
            RecipeSpec::DelayedFeedback { tau_max, variant } => {
                let speed = 0.5 * (v_min + v_max);
                let plant = ch6_plant(&params, speed)?;
                let mut opts = DelayOptions::default();
                if let Some(q) = tau_max {
                    let t = q.si("recipe.tau_max", Dim::Time).map_err(bad)?;
                    let ratio = opts.tau_strict.map(|s| s / opts.tau_max);
                    opts.tau_max = t;
                    opts.tau_strict = ratio.map(|r| r * t);
                }
                opts.design = DesignOptions {
                    grid_points: options.grid_points,
                    ..opts.design
                };
                let thm = match variant.unwrap_or(DelayVariant::Book) {
                    DelayVariant::Book => Thm61::Book,
                    DelayVariant::Jensen => Thm61::Jensen,
                };
                let d = delayed_state_feedback(&plant, thm, &opts).map_err(failed)?;
                let checks = &d.delay.checks;
                let worst_margin = checks
                    .iter()
                    .map(|c| c.delay_margin)
                    .fold(f64::INFINITY, f64::min);
                let over_range = ch6_range_check(&params, (v_min, v_max), d.gain())?;
                let range_margin = over_range.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
                if range_margin <= d.tau_max {
                    let (vx, m, lambda) =
                        over_range
                            .iter()
                            .copied()
                            .fold(
                                (0.0, f64::INFINITY, 0.0),
                                |a, c| if c.1 < a.1 { c } else { a },
                            );
                    return Err(CliError::DesignFailed(format!(
                        "scheduling: the gain designed at {speed} m/s (middle of [{v_min}, {v_max}] m/s) has delay margin {m} s ≤ τ_max = {} s at vx = {vx} m/s, λ = {lambda}: narrow scheduling.v_min / scheduling.v_max",
                        d.tau_max
                    )));
                }
                Parts {
                    theorem: format!("Theorem 6.1 ({thm:?}), τ ≤ {} s, designed at {speed} m/s", d.tau_max),
                    map: format!(
                        "one gain, designed at vx = {speed} m/s, delay margin verified at {} frozen speeds of [{v_min}, {v_max}] m/s",
                        RANGE_SPEEDS
                    ),
                    range: (v_min, v_max),
                    gains_meaning: "K (1 × 4, δ_f = K [e, e_ψ, β, r]ᵀ)",
                    gains: d.design.gains.iter().map(rows_of).collect(),
                    gamma: d.design.gamma,
                    beta: None,
                    details: json!({
                        "tau_max_s": d.tau_max,
                        "design_speed_mps": speed,
                        "gamma_lmi": d.gamma_lmi,
                        "worst_delay_margin_s": worst_margin,
                        "range_delay_margins": over_range.iter().map(|c| json!({
                            "vx_mps": c.0, "delay_margin_s": c.1, "lambda": c.2,
                        })).collect::<Vec<_>>(),
                        "worst_range_delay_margin_s": range_margin,
                        "lambdas": checks.iter().map(|c| c.lambda).collect::<Vec<_>>(),
                    }),
                    grid_holds: d.design.grid.holds()
                        && worst_margin > d.tau_max
                        && range_margin > d.tau_max,
                    grid_points: d.design.grid.points.len() + checks.len() + over_range.len(),
                    grid_summary: format!(
                        "frozen loops: worst spectral abscissa {:e} 1/s; Nyquist delay margin {} s > τ_max at every λ; over the speed range {} s > τ_max",
                        d.design.grid.worst_abscissa, worst_margin, range_margin
                    ),
                    lmi: d.design.lmi,
                }
            }
            RecipeSpec::InputConstrained {
                u_max,
                gamma1_factor,
            } => {
                let mut data = ch7::model::DesignData {
                    v_range: (v_min, v_max),
                    ..ch7::model::DesignData::default()
                };
                if let Some(u) = u_max {
                    data.u_max = *u;
                }
                let factor = gamma1_factor.unwrap_or(1.5);
                let plant = data.plant();
                let c = InputConstraint {
                    u_max: data.u_max,
                    zeta: data.zeta,
                };
                let g1 = gamma1_min(&plant, &c, &options).map_err(failed)?;
                let d = input_constrained(&plant, &c, factor * g1, &options).map_err(failed)?;
                let range = d.map.speed_range().unwrap_or((0.0, 0.0));
                Parts {
                    theorem: "Theorem 7.2 (input-constrained gain scheduling)".into(),
                    map: format!("{:?}", d.map),
                    range,
                    gains_meaning: "Kⱼ per vertex ([k_β, k_r])",
                    gains: d.gains.iter().map(rows_of).collect(),
                    gamma: d.gamma2,
                    beta: None,
                    details: json!({
                        "gamma1_star": g1,
                        "gamma1": d.gamma1,
                        "gamma1_factor": factor,
                        "u_max": data.u_max,
                        "input_peak": d.input_peak,
                    }),
                    grid_holds: d.grid_d.holds() && d.grid_w.holds(),
                    grid_points: d.grid_d.points.len() + d.grid_w.points.len(),
                    grid_summary: format!(
                        "frozen loops: worst H∞ from d {} (≤ γ₁), from w {} (≤ γ₂); input peak {} ≤ u_max",
                        d.grid_d.worst_hinf, d.grid_w.worst_hinf, d.input_peak
                    ),
                    lmi: d.lmi,
                }
            }
            _ => {
                return Err(CliError::DesignFailed(format!(
                    "{} is a chapter-1 recipe",
                    spec.recipe.name()
                )))
            }
        };
        let lmi_margin = margin(&p.lmi);
        let holds = lmi_margin > 0.0 && p.lmi.holds() && p.grid_holds && p.gamma.is_finite();
        if !holds {
            return Err(CliError::DesignFailed(format!(
                "{}: certificate does not hold (LMI margin {lmi_margin:e}; {})",
                p.theorem, p.grid_summary
            )));
        }
        let mut f = BookDesignFile {
            format: FORMAT.into(),
            software: format!("lpvev {}", env!("CARGO_PKG_VERSION")),
            recipe: spec.recipe.name().into(),
            theorem: p.theorem,
            spec: spec.clone(),
            scheduling: BookSchedulingJson {
                map: p.map,
                v_min_mps: p.range.0,
                v_max_mps: p.range.1,
            },
            gains_meaning: p.gains_meaning.into(),
            gains: p.gains,
            gamma: p.gamma,
            beta: p.beta,
            details: p.details,
            certificate: BookCertificateJson {
                holds,
                lmi_margin,
                lmi_constraints: p.lmi.entries.len(),
                solver_status: p.lmi.status.as_str().to_string(),
                grid_points: p.grid_points,
                grid_summary: p.grid_summary,
            },
            integrity: None,
        };
        crate::sample_rate::record_book(&mut f);
        Ok(f)
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn the_chapter_6_plant_at_25_mps_is_the_chapter_application_s() {
            let p = lpvev_vehicle::presets::car_ch6();
            let (want, _) = lpvev_apps::ch6::design::plant(&p).unwrap();
            let got = ch6_plant(&p, lpvev_apps::ch6::design::DESIGN_SPEED).unwrap();
            for lambda in [-1.0, 0.0, 0.5, 1.0] {
                let (a, b) = (
                    got.a(lambda) - want.a(lambda),
                    got.b(lambda) - want.b(lambda),
                );
                assert!(a.norm_max() < 1e-12 && b.norm_max() < 1e-12, "λ {lambda}");
            }
            // Another speed gives another plant.
            let other = ch6_plant(&p, 15.0).unwrap();
            assert!((other.a(0.0) - want.a(0.0)).norm_max() > 1e-3);
        }

        #[test]
        fn the_range_check_rejects_a_gain_that_does_not_stabilise() {
            // K = 0: the path-following errors have open-loop integrators,
            // so A + BK is not Hurwitz and the margin is 0 at every speed.
            let p = lpvev_vehicle::presets::car_ch6();
            let checks = ch6_range_check(&p, (20.0, 30.0), &Mat::zeros(1, 4)).unwrap();
            assert_eq!(checks.len(), 3 * RANGE_SPEEDS);
            assert!(checks.iter().all(|c| c.1 == 0.0), "{checks:?}");
        }
    }
}
