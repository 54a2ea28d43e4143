//! `[options]` `strict_margin` and `solver_tolerance`, and the
//! state-feedback `input_weight = 0`: accepted values reach the LMI
//! settings and the certificate, bad ones are spec errors naming the file,
//! field and value (exit 2).

use std::path::Path;

use crate::error::CliError;
use crate::recipe::design_file::AnyDesign;
use crate::recipe::state_feedback_poly_quadratic as poly;
use crate::recipe::state_feedback_quadratic as quad;
use crate::recipe::{DesignSpec, Recipe};
use crate::spec::{in_file, parse_toml};

const FEEDBACK: &str = include_str!("../../../../examples/ch1_state_feedback.toml");

/// The chapter-1 example as the quadratic recipe (Thm 1.3), with `extra`
/// appended and its input weight replaced by `weight`.
fn quadratic(weight: &str, extra: &str) -> String {
    let body: String = FEEDBACK
        .lines()
        .filter(|l| !l.starts_with("taus") && !l.starts_with("rate_max"))
        .map(|l| {
            if l.starts_with("input_weight") {
                format!("input_weight = {weight}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    body.replace(poly::RECIPE.name(), quad::RECIPE.name()) + extra
}

fn read(text: &str) -> Result<DesignSpec, CliError> {
    let p = Path::new("spec.toml");
    let spec: DesignSpec = parse_toml(p, text)?;
    spec.validate().map_err(in_file(p))?;
    Ok(spec)
}

/// The error must be a spec error of exit code 2 naming file, field and value.
fn assert_names(e: &CliError, field: &str, value: &str) {
    let msg = e.to_string();
    assert_eq!(e.exit_code(), 2, "{msg}");
    assert!(msg.contains("spec.toml"), "{msg}");
    assert!(msg.contains(&format!("`{field}`")), "{msg}");
    assert!(msg.contains(value), "{msg}");
}

#[test]
fn margin_and_tolerance_reach_the_lmi_settings() {
    let spec = read(&quadratic(
        "1e-3",
        "\n[options]\nstrict_margin = 1e-6\nsolver_tolerance = 1e-9\n",
    ))
    .unwrap();
    let o = spec.options.resolve().unwrap();
    assert_eq!(o.settings.strict_margin, 1e-6);
    let s = &o.settings.solver;
    assert_eq!(
        (s.tol_feas, s.tol_gap_rel, s.tol_gap_abs),
        (1e-9, 1e-9, 1e-9)
    );
    // Not given: the library's defaults.
    let d = read(&quadratic("1e-3", ""))
        .unwrap()
        .options
        .resolve()
        .unwrap();
    assert_eq!(d.settings, lpvev_lmi::Settings::default());
}

#[test]
fn bad_margins_and_tolerances_name_field_and_value() {
    let cases = [
        ("strict_margin = 0.0", "options.strict_margin", "0"),
        (
            "strict_margin = -1e-6",
            "options.strict_margin",
            "-0.000001",
        ),
        ("strict_margin = 0.5", "options.strict_margin", "0.5"),
        ("strict_margin = nan", "options.strict_margin", "NaN"),
        (
            "solver_tolerance = 1e-3",
            "options.solver_tolerance",
            "0.001",
        ),
        ("solver_tolerance = inf", "options.solver_tolerance", "inf"),
        // Above the default margin 1e-8: the strict LMIs could not be certified.
        (
            "solver_tolerance = 1e-7",
            "options.solver_tolerance",
            "0.0000001",
        ),
        // Below the default residual tolerance 1e-10.
        (
            "strict_margin = 1e-11",
            "options.strict_margin",
            "0.00000000001",
        ),
        (
            "strict_margin = 1e-6\nsolver_tolerance = 1e-6",
            "options.solver_tolerance",
            "0.000001",
        ),
    ];
    for (keys, field, value) in cases {
        let text = quadratic("1e-3", &format!("\n[options]\n{keys}\n"));
        let e = read(&text).expect_err(keys);
        assert_names(&e, field, value);
    }
    // A tolerance below a raised margin is fine.
    read(&quadratic(
        "1e-3",
        "\n[options]\nstrict_margin = 1e-5\nsolver_tolerance = 1e-7\n",
    ))
    .unwrap();
}

fn certificate_margin(text: &str) -> f64 {
    let spec = read(text).unwrap();
    match spec.recipe.recipe().design(&spec).unwrap() {
        AnyDesign::Bicycle(f) => f.certificate.lmi_margin,
        AnyDesign::Detailed(f) => f.certificate.lmi_margin,
    }
}

#[test]
fn the_strict_margin_reaches_the_certificate() {
    // Strict LMIs are imposed as F ⪯ −εI, and at the optimum the binding
    // one sits on that bound: the recomputed tightest margin is ≈ ε.
    let default = certificate_margin(&quadratic("1e-3", ""));
    let raised = certificate_margin(&quadratic("1e-3", "\n[options]\nstrict_margin = 1e-4\n"));
    assert!(raised >= 1e-4 * (1.0 - 1e-3), "margin {raised}");
    assert!(default < 1e-5, "default margin {default}");
}

#[test]
fn zero_input_weight_needs_a_disk() {
    let disk = "\n[options.pole_region]\ndisk_radius = 200.0\n";
    // Accepted with a disk (also inside an intersection), and designed.
    read(&quadratic(
        "0.0",
        "\n[options.pole_region]\ndecay_rate = 0.5\ndisk_radius = 50.0\n",
    ))
    .unwrap();
    let spec = read(&quadratic("0.0", disk)).unwrap();
    let AnyDesign::Bicycle(f) = spec.recipe.recipe().design(&spec).unwrap() else {
        panic!("a bicycle-layout design");
    };
    assert!(f.certificate.holds && f.gamma.is_finite() && f.gamma > 0.0);
    // Refused without a bounded region, and always by Thm 1.4.
    for text in [
        quadratic("0.0", ""),
        quadratic("0.0", "\n[options.pole_region]\ndecay_rate = 0.5\n"),
        FEEDBACK.replace("input_weight = 1e-4", "input_weight = 0.0"),
    ] {
        let e = read(&text).expect_err("ρ_u = 0 without a disk");
        assert_names(&e, "recipe.input_weight", "0");
    }
    // Negative: refused by the spec reader.
    let e = read(&quadratic("-1e-3", disk)).unwrap_err();
    assert_names(&e, "recipe.input_weight", "-0.001");
}
