//! `lpvev export design.json --c header.h | --rust module.rs`: the vertex
//! matrices, gains and scheduling constants of a design for an embedded
//! target.
//!
//! * `--c`: a self-contained C99 header (`<math.h>` only, no allocation)
//!   with the constants and `static` functions `lpvev_weights` (η from the
//!   measured speed, out-of-range speeds clipped) and
//!   `lpvev_observer_step` (observer designs) or `lpvev_feedback_step`
//!   (state-feedback designs).  They perform the same floating-point
//!   operations in the same order as `lpvev-rt` (`weights`,
//!   `observer::Observer::step` with `Form::Euler`, `controller::Feedback::step`),
//!   so a C build without FMA contraction reproduces the Rust step.
//! * `--rust`: a module with the same constants as Rust arrays and
//!   constructors of the `lpvev-rt` blocks (`eta`, `observer` or `feedback`).
//!
//! A `fault_detector` design exports its vertex data, gains and scheduling
//! constants ([`crate::export_detector`]), an `output_feedback` design its
//! controller matrices ([`crate::export_output_feedback`]), a
//! `delayed_feedback` design its gain, steering limit and step
//! `δ_f = sat(K x)` ([`crate::export_delayed`]), an `input_constrained`
//! design its vertex gains, weights and yaw-moment law
//! `M_z = sat(Σᵢ ηᵢ(ρ) Kᵢ ξ)` ([`crate::export_constrained`]), a
//! `sliding_mode_observer` design its vertex data, switching constants
//! and the whole observer step ([`crate::export_smo`]).
//!
//! Numbers are written in the shortest form that reads back to the same
//! f64 (`{:?}` of Rust, which C's `strtod` parses exactly).

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use crate::design_file::{not_applicable, AnyDesign, BlockKind, DesignFile, NU, NX, NY};
use crate::error::CliError;
use crate::output_dir::{FileKind, Guard};
use crate::spec::design::Polytope;

pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

fn c_matrix(m: &[Vec<f64>]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|r| {
            format!(
                "{{{}}}",
                r.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
            )
        })
        .collect();
    format!("{{{}}}", rows.join(", "))
}

pub(crate) fn c_array(ms: &[&[Vec<f64>]]) -> String {
    format!(
        "{{\n    {}\n}}",
        ms.iter()
            .map(|m| c_matrix(m))
            .collect::<Vec<_>>()
            .join(",\n    ")
    )
}

/// `[Aⱼ], [Bⱼ], [Cⱼ], [gainⱼ]` of a design.
fn matrices(d: &DesignFile) -> [Vec<&[Vec<f64>]>; 4] {
    [
        d.vertices.iter().map(|v| v.a.as_slice()).collect(),
        d.vertices.iter().map(|v| v.b.as_slice()).collect(),
        d.vertices.iter().map(|v| v.c.as_slice()).collect(),
        d.gains.iter().map(|m| m.as_slice()).collect(),
    ]
}

/// `lpvev_clip` and `lpvev_weights` (η from the measured speed, out-of-range
/// speeds clipped; the same operations as `lpvev-rt`'s weights) for a
/// polytope, in C; needs `LPVEV_V_MIN`, `LPVEV_V_MAX`, `LPVEV_NV`.
pub(crate) fn c_weights(polytope: Polytope) -> String {
    let mut h = String::new();
    h.push_str(
        "static inline double lpvev_clip(double x, double lo, double hi) {\n    \
         if (x > hi) return hi;\n    if (x >= lo) return x;\n    return lo;\n}\n\n",
    );
    h.push_str(
        "/* Scheduling weights eta(vx) (sum 1, >= 0); vx is clipped to the range.\n   \
         Returns 0, or -1 (eta untouched) when vx is not finite. */\n\
         static inline int lpvev_weights(double vx, double eta[LPVEV_NV]) {\n    \
         if (!isfinite(vx)) return -1;\n",
    );
    match polytope {
        Polytope::Chord | Polytope::TwoVertex | Polytope::Taylor => {
            h.push_str(
                "    {\n        const double a = 1.0 / LPVEV_V_MAX, b = 1.0 / LPVEV_V_MIN;\n        \
                 const double inv_ba = 1.0 / (b - a);\n        \
                 const double v = lpvev_clip(vx, LPVEV_V_MIN, LPVEV_V_MAX);\n        \
                 const double s = lpvev_clip((1.0 / v - a) * inv_ba, 0.0, 1.0);\n",
            );
            h.push_str(match polytope {
                Polytope::Chord => {
                    "        const double r = 1.0 - s;\n        eta[0] = r * r;\n        eta[1] = (s + s) * r;\n        eta[2] = s * s;\n"
                }
                Polytope::TwoVertex => "        eta[0] = 1.0 - s;\n        eta[1] = s;\n",
                _ => "        eta[0] = s;\n        eta[1] = 1.0 - s;\n",
            });
            h.push_str("    }\n    return 0;\n}\n\n");
        }
        Polytope::Rectangle => {
            h.push_str(
                "    {\n        const double a = 1.0 / LPVEV_V_MAX, b = 1.0 / LPVEV_V_MIN;\n        \
                 const double lo[2] = {a, a * a}, hi[2] = {b, b * b};\n        \
                 double v = vx < LPVEV_V_MIN ? LPVEV_V_MIN : (vx > LPVEV_V_MAX ? LPVEV_V_MAX : vx);\n        \
                 const double theta[2] = {1.0 / v, 1.0 / (v * v)};\n        \
                 int j, i, len = 1;\n        eta[0] = 1.0;\n        \
                 for (j = 0; j < 2; ++j) {\n            \
                 const double t = lpvev_clip(theta[j], lo[j], hi[j]);\n            \
                 const double w1 = lpvev_clip((t - lo[j]) * (1.0 / (hi[j] - lo[j])), 0.0, 1.0);\n            \
                 const double w0 = 1.0 - w1;\n            \
                 for (i = 0; i < len; ++i) {\n                const double e = eta[i];\n                \
                 eta[i] = e * w0;\n                eta[i + len] = e * w1;\n            }\n            len <<= 1;\n        }\n    \
                 }\n    return 0;\n}\n\n",
            );
        }
    }
    h
}

/// The description of a design at the top of both exported files, its
/// lines joined by `sep` (the comment continuation of the language).
fn about(d: &DesignFile, sep: &str) -> String {
    [
        format!(
            "Generated by lpvev {} from a design file: {}.",
            env!("CARGO_PKG_VERSION"),
            d.theorem
        ),
        format!(
            "gamma* = {:?}; vehicle {}; scheduled on vx in [{}, {}] m/s, {:?} polytope, {} vertices.",
            d.gamma,
            d.vehicle.preset,
            num(d.scheduling.v_min_mps),
            num(d.scheduling.v_max_mps),
            d.scheduling.polytope,
            d.nv()
        ),
        format!(
            "States {:?}, inputs {:?}, outputs {:?}.",
            d.states, d.inputs, d.outputs
        ),
    ]
    .join(sep)
}

/// The C header of a design.
pub fn c_header(d: &DesignFile) -> String {
    let nv = d.nv();
    let [a, b, c, g] = matrices(d);
    let mut h = String::new();
    let _ = write!(
        h,
        "/* {about}\n * Same arithmetic as lpvev-rt; compile without FMA contraction to reproduce it bit for bit. */\n\
         #ifndef LPVEV_DESIGN_H\n#define LPVEV_DESIGN_H\n\n#include <math.h>\n\n\
         #define LPVEV_NX {NX}\n#define LPVEV_NU {NU}\n#define LPVEV_NY {NY}\n#define LPVEV_NV {nv}\n\n\
         static const double LPVEV_V_MIN = {lo};\nstatic const double LPVEV_V_MAX = {hi};\n\
         static const double LPVEV_GAMMA = {gammac};\n\n",
        about = about(d, "\n * "),
        lo = num(d.scheduling.v_min_mps),
        hi = num(d.scheduling.v_max_mps),
        gammac = num(d.gamma),
    );
    let _ = write!(
        h,
        "/* Online model per vertex: A (NX x NX), B (NX x NU), C (NY x NX). */\n\
         static const double LPVEV_A[LPVEV_NV][LPVEV_NX][LPVEV_NX] = {};\n\
         static const double LPVEV_B[LPVEV_NV][LPVEV_NX][LPVEV_NU] = {};\n\
         static const double LPVEV_C[LPVEV_NV][LPVEV_NY][LPVEV_NX] = {};\n\n",
        c_array(&a),
        c_array(&b),
        c_array(&c)
    );
    match d.kind {
        BlockKind::Observer => {
            let _ = write!(
                h,
                "/* Observer gains L_j (NX x NY). */\nstatic const double LPVEV_L[LPVEV_NV][LPVEV_NX][LPVEV_NY] = {};\n\n",
                c_array(&g)
            );
        }
        BlockKind::StateFeedback => {
            let _ = write!(
                h,
                "/* State-feedback gains K_j (1 x NX): M_z = K(eta) [beta, r]. */\n\
                 static const double LPVEV_K[LPVEV_NV][1][LPVEV_NX] = {};\n\n",
                c_array(&g)
            );
        }
    }
    h.push_str(&c_weights(d.scheduling.polytope));
    match d.kind {
        BlockKind::Observer => h.push_str(
            "/* One explicit-Euler observer step, e = x - xhat convention:\n   \
             nu = y - C(eta) xhat;  xhat += h (A(eta) xhat + B(eta) u + L(eta) nu).\n   \
             Writes the innovation to nu_out. Returns 0, or -1 (xhat untouched) on\n   \
             non-finite inputs or result. */\n\
             static inline int lpvev_observer_step(double xhat[LPVEV_NX], const double eta[LPVEV_NV],\n                               \
             const double u[LPVEV_NU], const double y[LPVEV_NY], double h,\n                               \
             double nu_out[LPVEV_NY]) {\n    \
             double yh[LPVEV_NY] = {0}, nu[LPVEV_NY], f[LPVEV_NX] = {0}, next[LPVEV_NX];\n    \
             int i, j, k;\n    \
             for (j = 0; j < LPVEV_NV; ++j) if (!isfinite(eta[j])) return -1;\n    \
             for (k = 0; k < LPVEV_NU; ++k) if (!isfinite(u[k])) return -1;\n    \
             for (k = 0; k < LPVEV_NY; ++k) if (!isfinite(y[k])) return -1;\n    \
             for (j = 0; j < LPVEV_NV; ++j)\n        for (i = 0; i < LPVEV_NY; ++i) {\n            \
             double s = 0.0;\n            for (k = 0; k < LPVEV_NX; ++k) s += LPVEV_C[j][i][k] * xhat[k];\n            \
             yh[i] += eta[j] * s;\n        }\n    \
             for (i = 0; i < LPVEV_NY; ++i) nu[i] = y[i] - yh[i];\n    \
             for (j = 0; j < LPVEV_NV; ++j) {\n        const double e = eta[j];\n        \
             for (i = 0; i < LPVEV_NX; ++i) {\n            double s = 0.0;\n            \
             for (k = 0; k < LPVEV_NX; ++k) s += LPVEV_A[j][i][k] * xhat[k];\n            f[i] += e * s;\n        }\n        \
             for (i = 0; i < LPVEV_NX; ++i) {\n            double s = 0.0;\n            \
             for (k = 0; k < LPVEV_NU; ++k) s += LPVEV_B[j][i][k] * u[k];\n            f[i] += e * s;\n        }\n        \
             for (i = 0; i < LPVEV_NX; ++i) {\n            double s = 0.0;\n            \
             for (k = 0; k < LPVEV_NY; ++k) s += LPVEV_L[j][i][k] * nu[k];\n            f[i] += e * s;\n        }\n    }\n    \
             for (i = 0; i < LPVEV_NX; ++i) {\n        next[i] = xhat[i] + h * f[i];\n        \
             if (!isfinite(next[i])) return -1;\n    }\n    \
             for (i = 0; i < LPVEV_NY; ++i) if (!isfinite(nu[i])) return -1;\n    \
             for (i = 0; i < LPVEV_NX; ++i) xhat[i] = next[i];\n    \
             for (i = 0; i < LPVEV_NY; ++i) nu_out[i] = nu[i];\n    return 0;\n}\n\n",
        ),
        BlockKind::StateFeedback => h.push_str(
            "/* Yaw-moment feedback M_z = sat(K(eta) z), z = [beta, r]; sets *saturated.\n   \
             Returns 0, or -1 on non-finite inputs or result. */\n\
             static inline int lpvev_feedback_step(const double eta[LPVEV_NV], const double z[LPVEV_NX],\n                               \
             double lower, double upper, double *mz, int *saturated) {\n    \
             double v = 0.0;\n    int j, k;\n    \
             for (j = 0; j < LPVEV_NV; ++j) if (!isfinite(eta[j])) return -1;\n    \
             for (k = 0; k < LPVEV_NX; ++k) if (!isfinite(z[k])) return -1;\n    \
             for (j = 0; j < LPVEV_NV; ++j) {\n        double s = 0.0;\n        \
             for (k = 0; k < LPVEV_NX; ++k) s += LPVEV_K[j][0][k] * z[k];\n        v += eta[j] * s;\n    }\n    \
             if (!isfinite(v)) return -1;\n    *mz = lpvev_clip(v, lower, upper);\n    \
             *saturated = *mz != v;\n    return 0;\n}\n\n",
        ),
    }
    h.push_str("#endif /* LPVEV_DESIGN_H */\n");
    h
}

fn rs_matrix(m: &[Vec<f64>]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|r| {
            format!(
                "[{}]",
                r.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
            )
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

pub(crate) fn rs_array(ms: &[&[Vec<f64>]]) -> String {
    format!(
        "[\n    {},\n]",
        ms.iter()
            .map(|m| rs_matrix(m))
            .collect::<Vec<_>>()
            .join(",\n    ")
    )
}

/// The Rust module of a design.
pub fn rust_module(d: &DesignFile) -> String {
    let nv = d.nv();
    let [a, b, c, g] = matrices(d);
    let mut s = String::new();
    let _ = write!(
        s,
        "//! {about}\n\
         //! Uses the `lpvev-rt` crate (no_std).\n\n\
         #![allow(clippy::excessive_precision, clippy::unreadable_literal)]\n\n\
         use lpvev_rt::RtError;\n\n\
         /// Number of vertices.\npub const NV: usize = {nv};\n\
         /// Lowest scheduling speed [m/s].\npub const V_MIN: f64 = {lo};\n\
         /// Highest scheduling speed [m/s].\npub const V_MAX: f64 = {hi};\n\
         /// Certified γ*.\npub const GAMMA: f64 = {gammac};\n\n\
         /// `Aⱼ`.\npub const A: [[[f64; {NX}]; {NX}]; NV] = {arr_a};\n\
         /// `Bⱼ`.\npub const B: [[[f64; {NU}]; {NX}]; NV] = {arr_b};\n\
         /// `Cⱼ`.\npub const C: [[[f64; {NX}]; {NY}]; NV] = {arr_c};\n",
        about = about(d, "\n//! "),
        lo = num(d.scheduling.v_min_mps),
        hi = num(d.scheduling.v_max_mps),
        gammac = num(d.gamma),
        arr_a = rs_array(&a),
        arr_b = rs_array(&b),
        arr_c = rs_array(&c),
    );
    let eta = match d.scheduling.polytope {
        Polytope::Chord => "lpvev_rt::weights::ChordWeights::new(V_MIN, V_MAX)?.weights(vx)".to_string(),
        Polytope::TwoVertex => "lpvev_rt::weights::InverseSpeedWeights::new(V_MIN, V_MAX)?.weights(vx)".to_string(),
        Polytope::Taylor => {
            "lpvev_rt::weights::InverseSpeedWeights::new(V_MIN, V_MAX)?\n        .weights(vx)\n        .map(|e| [e[1], e[0]])".to_string()
        }
        Polytope::Rectangle => "{\n        if !vx.is_finite() {\n            return Err(RtError::NonFinite);\n        }\n        \
            let (a, b) = (1.0 / V_MAX, 1.0 / V_MIN);\n        let v = vx.clamp(V_MIN, V_MAX);\n        \
            lpvev_rt::weights::BoxWeights::<f64, 2, 4>::new([a, a * a], [b, b * b])?.weights(&[1.0 / v, 1.0 / (v * v)])\n    }"
            .to_string(),
    };
    let _ = write!(
        s,
        "\n/// Scheduling weights `η(vx)` (the speed is clipped to the range).\n\
         pub fn eta(vx: f64) -> Result<[f64; NV], RtError> {{\n    {eta}\n}}\n"
    );
    match d.kind {
        BlockKind::Observer => {
            let _ = write!(
                s,
                "\n/// `Lⱼ`.\npub const L: [[[f64; {NY}]; {NX}]; NV] = {};\n\n\
                 /// The observer (explicit Euler, step `h` [s]) from `x̂ = 0`.\n\
                 pub fn observer(h: f64) -> Result<lpvev_rt::observer::Observer<f64, {NX}, {NU}, {NY}, NV>, RtError> {{\n    \
                 lpvev_rt::observer::Observer::new(\n        lpvev_rt::observer::ObserverData {{\n            \
                 a: A,\n            b: B,\n            c: C,\n            l: L,\n            \
                 form: lpvev_rt::observer::Form::Euler {{ h }},\n        }},\n        [0.0; {NX}],\n    )\n}}\n",
                rs_array(&g)
            );
        }
        BlockKind::StateFeedback => {
            let _ = write!(
                s,
                "\n/// `Kⱼ`.\npub const K: [[[f64; {NX}]; 1]; NV] = {};\n\n\
                 /// The feedback `M_z = sat(K(η) [β, r]ᵀ)` with `|M_z| ≤ limit` [N·m].\n\
                 pub fn feedback(limit: f64) -> Result<lpvev_rt::controller::Feedback<f64, 1, {NX}, NV>, RtError> {{\n    \
                 lpvev_rt::controller::Feedback::new(K, [-limit], [limit])\n}}\n",
                rs_array(&g)
            );
        }
    }
    s
}

/// Runs the subcommand.
pub fn run(
    design: &Path,
    c: Option<&Path>,
    rust: Option<&Path>,
    json: bool,
    quiet: bool,
) -> Result<ExitCode, CliError> {
    if c.is_none() && rust.is_none() {
        return Err(CliError::Usage(
            "export needs --c FILE and/or --rust FILE".into(),
        ));
    }
    let guards = [c, rust].map(|p| p.map(|p| Guard::new(p, &[design])).transpose());
    let [gc, gr] = guards;
    let (gc, gr) = (gc?, gr?);
    if let (Some(a), Some(b)) = (&gc, &gr) {
        a.distinct_from(b)?;
    }
    for g in [&gc, &gr].into_iter().flatten() {
        g.check_file(FileKind::Code)?;
    }
    let (header, module) = match AnyDesign::read(design)? {
        AnyDesign::Block(d) => (c_header(&d), rust_module(&d)),
        AnyDesign::Book(d) if d.recipe == "fault_detector" => (
            crate::export_detector::c_header(&d)?,
            crate::export_detector::rust_module(&d)?,
        ),
        AnyDesign::Book(d) if d.recipe == "output_feedback" => (
            crate::export_output_feedback::c_header(&d)?,
            crate::export_output_feedback::rust_module(&d)?,
        ),
        AnyDesign::Book(d) if d.recipe == "delayed_feedback" => (
            crate::export_delayed::c_header(&d)?,
            crate::export_delayed::rust_module(&d)?,
        ),
        AnyDesign::Book(d) if d.recipe == "input_constrained" => (
            crate::export_constrained::c_header(&d)?,
            crate::export_constrained::rust_module(&d)?,
        ),
        AnyDesign::Book(d) if d.recipe == "sliding_mode_observer" => (
            crate::export_smo::c_header(&d)?,
            crate::export_smo::rust_module(&d)?,
        ),
        AnyDesign::Book(d) => return Err(not_applicable(design, &d.recipe)),
    };
    let mut written = Vec::new();
    for (g, text) in [(gc, header), (gr, module)] {
        if let Some(g) = g {
            g.write_file(FileKind::Code, text.as_bytes())?;
            written.push(g.path().display().to_string());
        }
    }
    if json {
        println!("{}", serde_json::json!({ "written": written }));
    } else if !quiet {
        println!("written {}", written.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}
