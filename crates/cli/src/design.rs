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
use crate::output_dir::write_file_atomically;
use crate::spec::design::{DesignSpec, ObserverOutput, RecipeSpec, SteeringInput, Uncertainty};
use crate::spec::vehicle::bicycle_of;
use crate::spec::{in_file, read_toml};

/// Default weight `ρ_u` of `M_z` in the state-feedback performance output.
const INPUT_WEIGHT: f64 = 1e-3;

/// Grid speeds of the robustness check.
const ROBUST_GRID: usize = 41;

/// Runs the subcommand.
pub fn run(spec_path: &Path, out: &Path, json: bool, quiet: bool) -> Result<ExitCode, CliError> {
    let spec: DesignSpec = read_toml(spec_path)?;
    spec.validate().map_err(in_file(spec_path))?;
    let progress = crate::progress::spinner(quiet, "designing (LMIs + certificate)");
    if spec.recipe.is_book() {
        let file = book::design(&spec)?;
        progress.finish_and_clear();
        let text = serde_json::to_string_pretty(&file)?;
        write_file_atomically(out, text.as_bytes())?;
        if json {
            println!(
                "{}",
                serde_json::json!({
                    "design": out.display().to_string(),
                    "recipe": file.recipe,
                    "gamma": file.gamma,
                    "beta": file.beta,
                    "lmi_margin": file.certificate.lmi_margin,
                    "certified": file.certificate.holds,
                })
            );
        } else if !quiet {
            println!(
                "{}: γ* = {:.6}{}, LMI margin {:.3e}, {} — certified; written to {}",
                file.theorem,
                file.gamma,
                file.beta
                    .map(|b| format!(", β* = {b:.6}"))
                    .unwrap_or_default(),
                file.certificate.lmi_margin,
                file.certificate.grid_summary,
                out.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let file = design(&spec)?;
    progress.finish_and_clear();
    let text = serde_json::to_string_pretty(&file)?;
    write_file_atomically(out, text.as_bytes())?;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "design": out.display().to_string(),
                "recipe": file.recipe,
                "gamma": file.gamma,
                "lmi_margin": file.certificate.lmi_margin,
                "grid_worst_hinf": file.certificate.grid_worst_hinf,
                "certified": file.certificate.holds,
            })
        );
    } else if !quiet {
        println!(
            "{}: γ* = {:.6}, LMI margin {:.3e}, worst frozen H∞ {:.6} on {} loops — certified; written to {}",
            file.theorem,
            file.gamma,
            file.certificate.lmi_margin,
            file.certificate.grid_worst_hinf,
            file.certificate.grid_points,
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn failed(e: LpvError) -> CliError {
    CliError::DesignFailed(e.to_string())
}

/// Builds the model, runs the recipe and assembles the design file.
pub fn design(spec: &DesignSpec) -> Result<DesignFile, CliError> {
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
    Ok(DesignFile {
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
        },
    })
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

/// The recipes of chapters 2–7 (`[recipe] kind` of
/// [`RecipeSpec::is_book`]), each run with the chapter application's
/// design model and the book's settings unless the spec overrides them:
///
/// | recipe | theorem | model | speed range |
/// |---|---|---|---|
/// | `sliding_mode_observer` | Thm 2.1 (Observer 1, `kᵢ ∈ [k_min, k_max]`) | `ch2::design::design_model` of `[vehicle]` | `[scheduling]` |
/// | `fault_detector` | Cor 4.1 | `ch4::design_model` (egv_ch4, ±20 % stiffness) | `[scheduling]` |
/// | `delayed_feedback` | Thm 6.1 | `ch6::design::plant` of `[vehicle]` at 25 m/s | fixed speed (not scheduled) |
/// | `input_constrained` | Thm 7.2, `γ₁ = factor · γ₁*` | `ch7::model::DesignData` (Table 7.1) | the data's own range |
mod book {
    use lpvev_apps::{ch2, ch4, ch6, ch7};
    use lpvev_lmi::Certificate;
    use lpvev_lpv::synthesis::delayed_feedback::{delayed_state_feedback, DelayOptions, Thm61};
    use lpvev_lpv::synthesis::fault_detector::{fault_detector, DetectorSettings};
    use lpvev_lpv::synthesis::input_constrained::{gamma1_min, input_constrained, InputConstraint};
    use lpvev_lpv::synthesis::sliding_mode_observer::sliding_mode_observer;
    use lpvev_lpv::synthesis::DesignOptions;
    use serde_json::json;

    use super::{rows_of, CliError, DesignSpec, RecipeSpec};
    use crate::design_file::{BookCertificateJson, BookDesignFile, BookSchedulingJson, FORMAT};
    use crate::spec::design::DelayVariant;
    use crate::spec::quantity::Dim;

    fn failed<E: std::fmt::Display>(e: E) -> CliError {
        CliError::DesignFailed(e.to_string())
    }

    /// Tightest strict-LMI margin of a certificate (as `Design::lmi_margin`).
    fn margin(c: &Certificate) -> f64 {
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

    /// Runs a chapter 2–7 recipe and assembles its design file.
    pub fn design(spec: &DesignSpec) -> Result<BookDesignFile, CliError> {
        let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
        let params = spec.vehicle.resolve().map_err(bad)?;
        let sched = spec.scheduling.resolve().map_err(bad)?;
        let options = spec.options.resolve().map_err(bad)?;
        let (v_min, v_max) = sched.map.speed_range().unwrap_or((0.0, 0.0));
        let p = match &spec.recipe {
            RecipeSpec::SlidingModeObserver { k_min, k_max } => {
                let mut cfg = ch2::design::DesignConfig::for_vehicle(&params);
                cfg.v_range = (v_min, v_max);
                cfg.k_range = (k_min.unwrap_or(0.9), k_max.unwrap_or(1.1));
                let problem = ch2::design::problem(&cfg, true).map_err(failed)?;
                let d = sliding_mode_observer(&problem, &cfg.options).map_err(failed)?;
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
            RecipeSpec::DelayedFeedback { tau_max, variant } => {
                let (plant, _) = ch6::design::plant(&params).map_err(failed)?;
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
                Parts {
                    theorem: format!("Theorem 6.1 ({thm:?}), τ ≤ {} s", d.tau_max),
                    map: format!("{:?}", d.design.map),
                    range: (ch6::design::DESIGN_SPEED, ch6::design::DESIGN_SPEED),
                    gains_meaning: "K (1 × 4, [e_y, ė_y, e_ψ, ė_ψ])",
                    gains: d.design.gains.iter().map(rows_of).collect(),
                    gamma: d.design.gamma,
                    beta: None,
                    details: json!({
                        "tau_max_s": d.tau_max,
                        "gamma_lmi": d.gamma_lmi,
                        "worst_delay_margin_s": worst_margin,
                        "lambdas": checks.iter().map(|c| c.lambda).collect::<Vec<_>>(),
                    }),
                    grid_holds: d.design.grid.holds() && worst_margin > d.tau_max,
                    grid_points: d.design.grid.points.len() + checks.len(),
                    grid_summary: format!(
                        "frozen loops: worst spectral abscissa {:e} 1/s; Nyquist delay margin {} s > τ_max at every λ",
                        d.design.grid.worst_abscissa, worst_margin
                    ),
                    lmi: d.design.lmi,
                }
            }
            RecipeSpec::InputConstrained {
                u_max,
                gamma1_factor,
            } => {
                let mut data = ch7::model::DesignData::default();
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
        Ok(BookDesignFile {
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
        })
    }
}
