//! The text every recipe's export is built from: numbers in their
//! shortest round-trip form, C and Rust arrays of matrices, and the
//! scheduling weights `lpvev_weights` of each polytope in C.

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

/// `lpvev_clip` in C.
const C_CLIP: &str = "static inline double lpvev_clip(double x, double lo, double hi) {\n    \
     if (x > hi) return hi;\n    if (x >= lo) return x;\n    return lo;\n}\n\n";

/// The head of `lpvev_weights` in C (the non-finite speed refused).
const C_WEIGHTS_HEAD: &str =
    "/* Scheduling weights eta(vx) (sum 1, >= 0); vx is clipped to the range.\n   \
     Returns 0, or -1 (eta untouched) when vx is not finite. */\n\
     static inline int lpvev_weights(double vx, double eta[LPVEV_NV]) {\n    \
     if (!isfinite(vx)) return -1;\n";

/// The clipped chord coordinate `s` of the inverse speed in C (the
/// polytopes in `1/vx` and the chord of `(1/vx, 1/vx²)`).
const C_CHORD_COORDINATE: &str =
    "    {\n        const double a = 1.0 / LPVEV_V_MAX, b = 1.0 / LPVEV_V_MIN;\n        \
     const double inv_ba = 1.0 / (b - a);\n        \
     const double v = lpvev_clip(vx, LPVEV_V_MIN, LPVEV_V_MAX);\n        \
     const double s = lpvev_clip((1.0 / v - a) * inv_ba, 0.0, 1.0);\n";

/// The body of `lpvev_weights` of the rectangle in `(1/vx, 1/vx²)` in C:
/// the operations of `lpvev_rt::weights::BoxWeights` for two parameters,
/// its loop over the parameters written out (the products are the same:
/// after the first parameter η = (w₀₀, w₁₀), since 1·w is exact), so that
/// the constants `lo`, `hi` and the reciprocal widths fold at compile time.
const C_RECTANGLE_WEIGHTS: &str =
    "    {\n        const double a = 1.0 / LPVEV_V_MAX, b = 1.0 / LPVEV_V_MIN;\n        \
     const double lo0 = a, lo1 = a * a, hi0 = b, hi1 = b * b;\n        \
     const double iw0 = 1.0 / (hi0 - lo0), iw1 = 1.0 / (hi1 - lo1);\n        \
     const double v = vx < LPVEV_V_MIN ? LPVEV_V_MIN : (vx > LPVEV_V_MAX ? LPVEV_V_MAX : vx);\n        \
     const double t0 = lpvev_clip(1.0 / v, lo0, hi0), t1 = lpvev_clip(1.0 / (v * v), lo1, hi1);\n        \
     const double w10 = lpvev_clip((t0 - lo0) * iw0, 0.0, 1.0), w00 = 1.0 - w10;\n        \
     const double w11 = lpvev_clip((t1 - lo1) * iw1, 0.0, 1.0), w01 = 1.0 - w11;\n        \
     eta[0] = w00 * w01;\n        eta[1] = w10 * w01;\n        \
     eta[2] = w00 * w11;\n        eta[3] = w10 * w11;\n    \
     }\n    return 0;\n}\n\n";

/// `lpvev_clip` and `lpvev_weights` (η from the measured speed, out-of-range
/// speeds clipped; the same operations as `lpvev-rt`'s weights) for a
/// polytope, in C; needs `LPVEV_V_MIN`, `LPVEV_V_MAX`, `LPVEV_NV`.
pub(crate) fn c_weights(polytope: Polytope) -> String {
    let mut h = String::new();
    h.push_str(C_CLIP);
    h.push_str(C_WEIGHTS_HEAD);
    match polytope {
        Polytope::Chord | Polytope::TwoVertex | Polytope::Taylor => {
            h.push_str(C_CHORD_COORDINATE);
            h.push_str(match polytope {
                Polytope::Chord => {
                    "        const double r = 1.0 - s;\n        eta[0] = r * r;\n        eta[1] = (s + s) * r;\n        eta[2] = s * s;\n"
                }
                Polytope::TwoVertex => "        eta[0] = 1.0 - s;\n        eta[1] = s;\n",
                _ => "        eta[0] = s;\n        eta[1] = 1.0 - s;\n",
            });
            h.push_str("    }\n    return 0;\n}\n\n");
        }
        Polytope::Rectangle => h.push_str(C_RECTANGLE_WEIGHTS),
    }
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

/// How an exported block steps: for the output (`--json` `step`, the text
/// summary).
#[derive(Clone, Debug)]
pub struct ExportStep {
    /// The `step` object of `--json`.
    pub json: serde_json::Value,
    /// One line for the text output.
    pub summary: String,
    /// Warnings (also on stderr).
    pub warnings: Vec<String>,
}
