//! `lpvev export … --sample-period T`: the chapter-1/3 observer
//! discretised exactly per vertex at the ECU's period, its stability
//! certificate and its accuracy (`crates/cli/SPECS.md`, "ECU sample
//! period (`lpvev export --sample-period`)").
//!
//! * Discretisation: the ZOH of each vertex observer `(Aⱼ − LⱼCⱼ, [Bⱼ Lⱼ])`
//!   at `T`, blended: `x̂⁺ = Σ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ y)`.  With one output
//!   matrix `C` (the yaw rate alone) it runs in innovation form
//!   ([`lpvev_rt::discretise::observer_data`]),
//!   `x̂⁺ = A_d(η) x̂ + B_d(η) u + L_d(η)(y − C x̂)` with
//!   `A_dⱼ = Φⱼ + Γyⱼ C`, `B_dⱼ = Γuⱼ`, `L_dⱼ = Γyⱼ`.  When the `Cⱼ` differ
//!   (the lateral acceleration, whose row carries `1/vx`) the innovation
//!   form would add the cross terms `Γyⱼ Cₖ`, so the blend runs as it is
//!   ([`lpvev_rt::discretise::blend_data`], `A_dⱼ = Φⱼ`, the gains on the
//!   measurement less its feedthrough), docs/theory/ch1.md#measurements-export.
//! * Certificate: a common `P ≻ 0` with `MⱼᵀPMⱼ − P ≺ 0` for the vertex
//!   maps `Mⱼ` of `x̂` the exported step runs (`A_dⱼ − L_dⱼ C`, or `A_dⱼ`
//!   in the blend form; `= Φⱼ` up to rounding).  `X ↦ XᵀPX` is convex, so `M(η)ᵀPM(η) ⪯ Σ ηⱼ MⱼᵀPMⱼ ≺ P`
//!   for every convex blend, and `V = eᵀPe` decreases at every step under
//!   any (even time-varying) weights.  Solved with `lpvev-lmi` as
//!   `min t` s.t. `I ⪯ P ⪯ tI`, `MⱼᵀPMⱼ − P ⪯ −I` (the strict LMI scaled),
//!   then re-checked here with closed-form 2 × 2 eigenvalues.
//! * Accuracy: the largest `‖Σ ηⱼ Mⱼ − e^{(A(η) − L(η)C(η)) T}‖₂` over a
//!   grid of speeds, against the frozen observer that `simulate` and
//!   `replay` integrate (`L(η)C(η)` the product of the blends, the double
//!   sum Thm 1.5 certifies), and of the input matrices likewise (the
//!   exponential from `lpvev_lpv::lti::expm`, a Padé approximant,
//!   independent of the runtime's Taylor series).
//!
//! Without `--sample-period` the observer export stays explicit Euler;
//! [`euler_step_max`] gives the largest stable Euler step of the design's
//! poles, and export warns when it is below [`ASSUMED_EULER_STEP`].

// Index loops read like the matrix formulas they implement.
#![allow(clippy::needless_range_loop)]

use faer::Mat;
use lpvev_lmi::{Expr, Problem, Settings};
use lpvev_rt::discretise::{blend_data, observer_data};
use lpvev_rt::observer::ObserverData;

use crate::error::CliError;
use crate::recipe::codegen::ExportStep;
use crate::recipe::design_file::{BicycleDesign, NU, NX};
use crate::spec::quantity::{positive, Dim, Quantity};

/// The Euler step the observer export assumes without `--sample-period`
/// (the 1 ms step of `lpvev simulate` and `lpvev replay`), in s.
pub const ASSUMED_EULER_STEP: f64 = 1e-3;

/// Frozen speeds of the accuracy sweep.
pub const GRID_POINTS: usize = 1001;

/// The default of `--max-blend-error`: the largest accepted
/// `‖Σ ηⱼ Mⱼ − e^{(A(η) − L(η)C)T}‖₂` over the speed grid.
pub const DEFAULT_MAX_BLEND_ERROR: f64 = 0.1;

/// Halvings of the period tried to suggest one that certifies.
const SUGGEST_HALVINGS: usize = 10;

/// 2 × 2 matrix.
pub type M2 = [[f64; 2]; 2];

/// How the discretised gains enter the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeriodForm {
    /// One output matrix `C`: `x̂⁺ = A_d(η) x̂ + B_d(η) u + L_d(η)(y − C x̂)`,
    /// `A_dⱼ = Φⱼ + Γyⱼ C` (`lpvev_rt::observer::Form::Discrete`).
    Innovation,
    /// Output matrices that differ per vertex:
    /// `x̂⁺ = A_d(η) x̂ + B_d(η) u + L_d(η) y`, `A_dⱼ = Φⱼ`
    /// (`lpvev_rt::observer::Form::DiscreteBlend`).
    Blend,
}

impl PeriodForm {
    /// The name in `lpvev export --json` (`step.form`).
    pub fn name(self) -> &'static str {
        match self {
            PeriodForm::Innovation => "zoh_per_vertex",
            PeriodForm::Blend => "zoh_per_vertex_blend",
        }
    }
}

/// The observer discretised at one period, certified.
#[derive(Clone, Debug)]
pub struct ObserverAtPeriod {
    /// The period `T`, in s.
    pub period: f64,
    /// How the gains enter the step.
    pub form: PeriodForm,
    /// `A_dⱼ`: `Φⱼ + Γyⱼ C`, or `Φⱼ` in the blend form.
    pub ad: Vec<M2>,
    /// `B_dⱼ = Γuⱼ`.
    pub bd: Vec<[[f64; NU]; NX]>,
    /// `L_dⱼ = Γyⱼ`, `NX` rows of one entry per output.
    pub ld: Vec<Vec<Vec<f64>>>,
    /// The stability certificate and the accuracy.
    pub certificate: PeriodCertificate,
}

/// The certificate of the discretised observer at one period.
#[derive(Clone, Debug)]
pub struct PeriodCertificate {
    /// The common Lyapunov matrix `P`.
    pub p: M2,
    /// `minⱼ −λmax(MⱼᵀPMⱼ − P) / λmax(P)` (> 0: the certificate holds).
    pub lmi_margin: f64,
    /// `maxⱼ √λmax(P⁻¹MⱼᵀPMⱼ)` (< 1): `‖e‖_P` shrinks at least by this
    /// factor at every step, under any weights.
    pub contraction: f64,
    /// Largest spectral radius of a vertex map `Mⱼ`.
    pub vertex_spectral_radius: f64,
    /// The largest `‖Σ ηⱼ Mⱼ − e^{(A(η) − L(η)C(η)) T}‖₂` over the grid.
    pub blend_error: f64,
    /// The speed of that largest error, in m/s.
    pub blend_error_speed_mps: f64,
    /// The largest `‖Σ ηⱼ [Γuⱼ Γyⱼ] − [Γ̄u Γ̄y](η)‖₂` over the grid, against
    /// the exact ZOH input matrices of the frozen blended observer.
    pub input_blend_error: f64,
    /// Speeds of the grid.
    pub grid_points: usize,
}

impl PeriodCertificate {
    /// The certificate as JSON (for `--json` and the header comment).
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "lyapunov_p": self.p,
            "lmi_margin": self.lmi_margin,
            "contraction_per_step": self.contraction,
            "vertex_spectral_radius": self.vertex_spectral_radius,
            "blend_error": self.blend_error,
            "blend_error_speed_mps": self.blend_error_speed_mps,
            "input_blend_error": self.input_blend_error,
            "grid_points": self.grid_points,
        })
    }
}

/// `--sample-period` as written (`"10ms"`, `"0.01 s"`, `0.01`) in s, > 0.
pub fn parse_sample_period(text: &str) -> Result<f64, CliError> {
    let q = match text.trim().parse::<f64>() {
        Ok(x) => Quantity::Si(x),
        Err(_) => Quantity::Text(text.to_string()),
    };
    positive(&q, "--sample-period", Dim::Time).map_err(|e| CliError::Usage(e.to_string()))
}

/// A period for messages: `10 ms`, `2.5 ms`, `1.5 s`.
pub fn show_period(t: f64) -> String {
    if t < 1.0 {
        format!(
            "{} ms",
            crate::recipe::codegen::num(t * 1e3).trim_end_matches(".0")
        )
    } else {
        format!(
            "{} s",
            crate::recipe::codegen::num(t).trim_end_matches(".0")
        )
    }
}

/// `P · Q`.
fn mul2(p: &M2, q: &M2) -> M2 {
    core::array::from_fn(|i| core::array::from_fn(|j| p[i][0] * q[0][j] + p[i][1] * q[1][j]))
}

fn transpose2(p: &M2) -> M2 {
    [[p[0][0], p[1][0]], [p[0][1], p[1][1]]]
}

/// Eigenvalues `(λmin, λmax)` of a symmetric 2 × 2 matrix (closed form).
pub fn sym_eig2(s: &M2) -> (f64, f64) {
    let m = 0.5 * (s[0][0] + s[1][1]);
    let h = 0.5 * (s[0][0] - s[1][1]);
    let o = 0.5 * (s[0][1] + s[1][0]);
    let r = h.hypot(o);
    (m - r, m + r)
}

/// Eigenvalues `(re, im)` (`im ≥ 0` for the pair) of a real 2 × 2 matrix.
pub fn eig2(a: &M2) -> [(f64, f64); 2] {
    let m = 0.5 * (a[0][0] + a[1][1]);
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = m * m - det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        [(m - r, 0.0), (m + r, 0.0)]
    } else {
        let r = (-disc).sqrt();
        [(m, r), (m, -r)]
    }
}

/// `‖D‖₂` of a 2 × 2 matrix.
fn norm2(d: &M2) -> f64 {
    sym_eig2(&mul2(&transpose2(d), d)).1.max(0.0).sqrt()
}

/// `Aⱼ − LⱼCⱼ` of every vertex (the continuous-time error dynamics), for
/// any number of measured outputs (the rows of `Cⱼ`, the columns of `Lⱼ`).
pub fn error_dynamics(d: &BicycleDesign) -> Vec<M2> {
    d.data
        .vertices
        .iter()
        .zip(&d.data.gains)
        .map(|(v, l)| {
            let a = crate::matrix::checked::<NX, NX>(&v.a);
            core::array::from_fn(|i| {
                core::array::from_fn(|k| {
                    let lc: f64 = v.c.iter().zip(&l[i]).map(|(c, li)| li * c[k]).sum();
                    a[i][k] - lc
                })
            })
        })
        .collect()
}

/// `A(η) − L(η) C(η)` of the frozen observer at the weights `eta`: the
/// product of the blends (the double sum `Σᵢⱼ ηᵢηⱼ (Aᵢ − LⱼCᵢ)` that
/// Thm 1.5 certifies), which for one output matrix is the blend of
/// [`error_dynamics`].
pub fn frozen_dynamics(d: &BicycleDesign, eta: &[f64]) -> M2 {
    let ny = d.data.outputs.len();
    let mut a = [[0.0; NX]; NX];
    let mut l = vec![vec![0.0; ny]; NX];
    let mut c = vec![vec![0.0; NX]; ny];
    for ((v, g), &e) in d.data.vertices.iter().zip(&d.data.gains).zip(eta) {
        for i in 0..NX {
            for k in 0..NX {
                a[i][k] += e * v.a[i][k];
            }
            for q in 0..ny {
                l[i][q] += e * g[i][q];
            }
        }
        for q in 0..ny {
            for k in 0..NX {
                c[q][k] += e * v.c[q][k];
            }
        }
    }
    core::array::from_fn(|i| {
        core::array::from_fn(|k| a[i][k] - (0..ny).map(|q| l[i][q] * c[q][k]).sum::<f64>())
    })
}

/// The frozen `Σ ηⱼ Xⱼ` at `GRID_POINTS` speeds of the design's range,
/// with the weights of `lpvev_lpv`'s scheduling map: `(vx, η)` pairs.
fn grid(d: &BicycleDesign) -> Vec<(f64, Vec<f64>)> {
    let s = &d.scheduling;
    let map = d.polytope().map(s.v_min_mps, s.v_max_mps);
    (0..GRID_POINTS)
        .filter_map(|k| {
            let v = s.v_min_mps + (s.v_max_mps - s.v_min_mps) * k as f64 / (GRID_POINTS - 1) as f64;
            map.weights(&[v]).ok().map(|eta| (v, eta))
        })
        .collect()
}

fn blend2(m: &[M2], eta: &[f64]) -> M2 {
    let mut out = [[0.0; 2]; 2];
    for (mj, &e) in m.iter().zip(eta) {
        for i in 0..2 {
            for k in 0..2 {
                out[i][k] += e * mj[i][k];
            }
        }
    }
    out
}

/// The largest explicit-Euler step `h` with `|1 + hλ| < 1` for every pole
/// `λ` of `Aⱼ − LⱼCⱼ` at the vertices and of `A(η) − L(η)C(η)` on the grid
/// (`h < −2 Re λ / |λ|²`), in s; 0 when a pole has `Re λ ≥ 0`.  With the
/// fastest pole `λ` (the one that fixes it).
pub fn euler_step_max(d: &BicycleDesign) -> (f64, (f64, f64)) {
    let m = error_dynamics(d);
    let mut mats = m.clone();
    mats.extend(grid(d).iter().map(|(_, eta)| frozen_dynamics(d, eta)));
    let mut best = (f64::INFINITY, (0.0, 0.0));
    for a in &mats {
        for (re, im) in eig2(a) {
            let h = if re < 0.0 {
                -2.0 * re / (re * re + im * im)
            } else {
                0.0
            };
            if h < best.0 {
                best = (h, (re, im));
            }
        }
    }
    best
}

/// The form of the exported step: the innovation form for one output
/// matrix, the blend form when the `Cⱼ` differ.
pub fn period_form(d: &BicycleDesign) -> PeriodForm {
    let vs = &d.data.vertices;
    if vs.iter().all(|v| v.c == vs[0].c) {
        PeriodForm::Innovation
    } else {
        PeriodForm::Blend
    }
}

fn vertex_data<const NV: usize, const NY: usize>(
    d: &BicycleDesign,
    t: f64,
    form: PeriodForm,
) -> Result<Vertices, lpvev_rt::RtError> {
    let a = core::array::from_fn(|j| crate::matrix::checked::<NX, NX>(&d.data.vertices[j].a));
    let b = core::array::from_fn(|j| crate::matrix::checked::<NX, NU>(&d.data.vertices[j].b));
    let c = core::array::from_fn(|j| crate::matrix::checked::<NY, NX>(&d.data.vertices[j].c));
    let l = core::array::from_fn(|j| crate::matrix::checked::<NX, NY>(&d.data.gains[j]));
    let o: ObserverData<f64, NX, NU, NY, NV> = match form {
        PeriodForm::Innovation => observer_data(&a, &b, &c, &l, t)?,
        PeriodForm::Blend => blend_data(&a, &b, &c, &l, t)?,
    };
    Ok((
        o.a.to_vec(),
        o.b.to_vec(),
        o.l.iter()
            .map(|m| m.iter().map(|r| r.to_vec()).collect())
            .collect(),
    ))
}

type Vertices = (Vec<M2>, Vec<[[f64; NU]; NX]>, Vec<Vec<Vec<f64>>>);

/// The per-vertex ZOH data of the runtime at the period `t`.
fn discretise(d: &BicycleDesign, t: f64, form: PeriodForm) -> Result<Vertices, String> {
    let r = match (d.nv(), d.data.outputs.len()) {
        (2, 1) => vertex_data::<2, 1>(d, t, form),
        (3, 1) => vertex_data::<3, 1>(d, t, form),
        (4, 1) => vertex_data::<4, 1>(d, t, form),
        (2, 2) => vertex_data::<2, 2>(d, t, form),
        (3, 2) => vertex_data::<3, 2>(d, t, form),
        (4, 2) => vertex_data::<4, 2>(d, t, form),
        (n, p) => {
            return Err(format!(
                "{n} vertices and {p} outputs (expected 2–4 and 1–2)"
            ))
        }
    };
    r.map_err(|e| format!("the exact discretisation failed ({e})"))
}

/// Solves and re-checks the common-`P` LMI for the vertex maps `m`.
fn certify(m: &[M2]) -> Result<(M2, f64, f64), String> {
    let to_mat = |a: &M2| Mat::from_fn(2, 2, |i, k| a[i][k]);
    let solve = || -> Result<M2, lpvev_lmi::LmiError> {
        let mut lmi = Problem::new();
        let p = lmi.symmetric("P", 2);
        let t = lmi.scalar("t");
        lmi.positive_semidefinite("P ⪰ I", &p.sub(&Expr::identity(2)))?;
        lmi.positive_semidefinite("t I ⪰ P", &t.times(&Mat::identity(2, 2)).sub(&p))?;
        for (j, mj) in m.iter().enumerate() {
            let f = p.congruence(&to_mat(mj)).sub(&p).add(&Expr::identity(2));
            lmi.negative_semidefinite(&format!("M{j}ᵀ P M{j} − P ⪯ −I"), &f)?;
        }
        lmi.minimise(&t)?;
        let sol = lmi.solve(&Settings::default())?;
        let pv = sol.value(&p)?;
        Ok(core::array::from_fn(|i| {
            core::array::from_fn(|k| pv[(i, k)])
        }))
    };
    let p = solve().map_err(|e| format!("the LMI solver found no P ({e})"))?;
    let p = [
        [p[0][0], 0.5 * (p[0][1] + p[1][0])],
        [0.5 * (p[0][1] + p[1][0]), p[1][1]],
    ];
    // A posteriori, independent of the solver: closed-form eigenvalues.
    let (pmin, pmax) = sym_eig2(&p);
    if !(pmin > 0.0 && pmin.is_finite() && pmax.is_finite()) {
        return Err(format!(
            "the returned P is not positive definite (λmin = {pmin:e})"
        ));
    }
    let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let mut margin = f64::INFINITY;
    let mut contraction: f64 = 0.0;
    for (j, mj) in m.iter().enumerate() {
        let s = mul2(&transpose2(mj), &mul2(&p, mj));
        let diff = [
            [s[0][0] - p[0][0], s[0][1] - p[0][1]],
            [s[1][0] - p[1][0], s[1][1] - p[1][1]],
        ];
        let lmax = sym_eig2(&diff).1;
        if lmax.is_nan() || lmax >= 0.0 {
            return Err(format!(
                "the check of vertex {j} fails: λmax(MᵀPM − P) = {lmax:e} is not < 0"
            ));
        }
        margin = margin.min(-lmax / pmax);
        // Largest root μ of det(S − μP) = 0.
        let bq = s[0][0] * p[1][1] + s[1][1] * p[0][0] - 2.0 * s[0][1] * p[0][1];
        let cq = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let disc = (bq * bq - 4.0 * det * cq).max(0.0);
        let mu = (bq + disc.sqrt()) / (2.0 * det);
        contraction = contraction.max(mu.max(0.0).sqrt());
    }
    Ok((p, margin, contraction))
}

/// The largest spectral radius of the vertex maps (each must be < 1).
fn vertex_radius(m: &[M2]) -> Result<f64, String> {
    let mut radius: f64 = 0.0;
    for (j, mj) in m.iter().enumerate() {
        let r = eig2(mj)
            .iter()
            .map(|&(re, im)| re.hypot(im))
            .fold(0.0, f64::max);
        if r.is_nan() || r >= 1.0 {
            return Err(format!(
                "vertex {j}'s discretised map has spectral radius {r:.6} ≥ 1 (unstable even when frozen)"
            ));
        }
        radius = radius.max(r);
    }
    Ok(radius)
}

/// Discretises and certifies at `t`; `Err(reason)` when it cannot run.
fn at_period(d: &BicycleDesign, t: f64, max_blend_error: f64) -> Result<ObserverAtPeriod, String> {
    let form = period_form(d);
    let ny = d.data.outputs.len();
    let (ad, bd, ld) = discretise(d, t, form)?;
    let c = &d.data.vertices[0].c;
    // The maps of x̂ the step runs: A_dⱼ − L_dⱼ C, or A_dⱼ in the blend form.
    let m: Vec<M2> = match form {
        PeriodForm::Innovation => ad
            .iter()
            .zip(&ld)
            .map(|(a, l)| {
                core::array::from_fn(|i| {
                    core::array::from_fn(|k| {
                        a[i][k] - (0..ny).map(|q| l[i][q] * c[q][k]).sum::<f64>()
                    })
                })
            })
            .collect(),
        PeriodForm::Blend => ad.clone(),
    };
    let radius = vertex_radius(&m)?;
    let (p, lmi_margin, contraction) = certify(&m).map_err(|e| {
        format!(
            "no common Lyapunov matrix P ≻ 0 with MⱼᵀPMⱼ − P ≺ 0 for every vertex map Mⱼ, \
             so a time-varying blend of them may diverge: {e}"
        )
    })?;
    // [Bⱼ Lⱼ] (NX × (NU + ny)) and the discretised [Γuⱼ Γyⱼ].
    let inputs = |b: &[[f64; NU]; NX], l: &[Vec<f64>]| -> Vec<Vec<f64>> {
        (0..NX)
            .map(|i| {
                (0..NU + ny)
                    .map(|k| if k < NU { b[i][k] } else { l[i][k - NU] })
                    .collect()
            })
            .collect()
    };
    let bl: Vec<_> = d
        .data
        .vertices
        .iter()
        .zip(&d.data.gains)
        .map(|(v, l)| inputs(&crate::matrix::checked::<NX, NU>(&v.b), l))
        .collect();
    let gamma: Vec<_> = bd.iter().zip(&ld).map(|(b, l)| inputs(b, l)).collect();
    let blend_rows = |ms: &[Vec<Vec<f64>>], eta: &[f64]| -> Vec<Vec<f64>> {
        let mut out = vec![vec![0.0; NU + ny]; NX];
        for (mj, &e) in ms.iter().zip(eta) {
            for i in 0..NX {
                for k in 0..NU + ny {
                    out[i][k] += e * mj[i][k];
                }
            }
        }
        out
    };
    let mut blend_error: f64 = 0.0;
    let mut input_blend_error: f64 = 0.0;
    let mut at = d.scheduling.v_min_mps;
    let grid = grid(d);
    let n = NX + NU + ny;
    for (v, eta) in &grid {
        let f = frozen_dynamics(d, eta);
        // e^{[[F, [B L]], [0, 0]] T} = [[Φ̄, [Γ̄u Γ̄y]], [0, I]] (Van Loan).
        let g = blend_rows(&bl, eta);
        let aug = Mat::from_fn(n, n, |i, k| match (i < NX, k < NX) {
            (true, true) => f[i][k] * t,
            (true, false) => g[i][k - NX] * t,
            _ => 0.0,
        });
        let exact = lpvev_lpv::lti::expm(&aug);
        let b = blend2(&m, eta);
        let diff: M2 = core::array::from_fn(|i| core::array::from_fn(|k| b[i][k] - exact[(i, k)]));
        let e = norm2(&diff);
        let gb = blend_rows(&gamma, eta);
        // ‖D‖₂ of the NX × (NU + ny) difference: √λmax(D Dᵀ).
        let dg: Vec<Vec<f64>> = (0..NX)
            .map(|i| {
                (0..NU + ny)
                    .map(|k| gb[i][k] - exact[(i, NX + k)])
                    .collect()
            })
            .collect();
        let ddt: M2 = core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..NU + ny).map(|k| dg[i][k] * dg[j][k]).sum())
        });
        let eg = sym_eig2(&ddt).1.max(0.0).sqrt();
        if !(e.is_finite() && eg.is_finite()) {
            return Err(format!("the accuracy sweep is not finite at vx = {v} m/s"));
        }
        if e > blend_error {
            blend_error = e;
            at = *v;
        }
        input_blend_error = input_blend_error.max(eg);
    }
    if blend_error.is_nan() || blend_error > max_blend_error {
        return Err(format!(
            "the blend of the vertex ZOHs is too far from the exact ZOH of the frozen observer: \
             ‖Σ ηⱼ Mⱼ − e^{{(A(η) − L(η)C(η))T}}‖₂ = {blend_error:.3e} at vx = {at:.3} m/s exceeds \
             --max-blend-error {max_blend_error}"
        ));
    }
    Ok(ObserverAtPeriod {
        period: t,
        form,
        ad,
        bd,
        ld,
        certificate: PeriodCertificate {
            p,
            lmi_margin,
            contraction,
            vertex_spectral_radius: radius,
            blend_error,
            blend_error_speed_mps: at,
            input_blend_error,
            grid_points: grid.len(),
        },
    })
}

/// The observer of `d` discretised at `t`, certified; a design that cannot
/// run at `t` is refused (exit 2) naming the file, the reason and, when
/// one of `t/2, t/4, …` certifies, that period.
pub fn observer_at_period(
    d: &BicycleDesign,
    path: &std::path::Path,
    t: f64,
    max_blend_error: f64,
) -> Result<ObserverAtPeriod, CliError> {
    at_period(d, t, max_blend_error).map_err(|reason| {
        let hint = (1..=SUGGEST_HALVINGS)
            .map(|k| t / f64::powi(2.0, k as i32))
            .find(|&s| at_period(d, s, max_blend_error).is_ok())
            .map(|s| format!("the certificate and the accuracy hold at --sample-period {}; run the ECU task at that period or faster, or redesign with slower error poles", show_period(s)))
            .unwrap_or_else(|| "no period down to 1/1024 of it certifies: redesign the observer (slower error poles)".into());
        CliError::Input {
            path: path.to_path_buf(),
            message: format!(
                "cannot run at --sample-period {}: {reason}; {hint}; nothing written",
                show_period(t)
            ),
        }
    })
}

/// What to do when the explicit-Euler step does not fit the ECU task.
pub const EULER_REMEDY: &str =
    "export with --sample-period PERIOD (the ECU task's period) for an exact, certified step";

/// The step of a bicycle design file (observer or state feedback) at
/// `period` (`--sample-period`) or, without it, the explicit-Euler step,
/// with the observer discretised at the period when it applies.
pub fn block_step(
    d: &BicycleDesign,
    path: &std::path::Path,
    period: Option<f64>,
    max_blend_error: f64,
) -> Result<(ExportStep, Option<ObserverAtPeriod>), CliError> {
    if d.data.kind != crate::recipe::design_file::OnlineKind::Observer {
        return Ok((ExportStep {
            json: serde_json::json!({ "form": "static", "sample_period_s": period }),
            summary: "static state feedback M_z = sat(K(eta) z): nothing integrates, it runs at any sample period".into(),
            warnings: Vec::new(),
        }, None));
    }
    match period {
        Some(t) => {
            let o = observer_at_period(d, path, t, max_blend_error)?;
            let c = &o.certificate;
            Ok((
                ExportStep {
                    json: serde_json::json!({
                        "form": o.form.name(),
                        "sample_period_s": t,
                        "max_blend_error": max_blend_error,
                        "certificate": c.json(),
                    }),
                    summary: format!(
                    "observer step at {}: exact ZOH per vertex, blended; certified for any weights \
                     (common P, margin {:.3e}, contraction {:.4} per step); \
                     largest blend error {:.3e} at vx = {:.3} m/s over {} speeds",
                    show_period(t),
                    c.lmi_margin,
                    c.contraction,
                    c.blend_error,
                    c.blend_error_speed_mps,
                    c.grid_points
                ),
                    warnings: Vec::new(),
                },
                Some(o),
            ))
        }
        None => {
            let (h, (re, im)) = euler_step_max(d);
            let mut warnings = Vec::new();
            if h.is_nan() || h <= ASSUMED_EULER_STEP {
                warnings.push(format!(
                    "the exported explicit-Euler observer step diverges at h = {} (the step lpvev simulate and replay use): \
                     the error pole {re:.1}{}{:.1}i 1/s needs h < {h:.3e} s; {}",
                    show_period(ASSUMED_EULER_STEP),
                    if im < 0.0 { "-" } else { "+" },
                    im.abs(),
                    EULER_REMEDY
                ));
            }
            Ok((ExportStep {
                json: serde_json::json!({
                    "form": "euler",
                    "assumed_step_s": ASSUMED_EULER_STEP,
                    "euler_step_max_s": h,
                    "fastest_pole": [re, im],
                }),
                summary: format!(
                    "observer step: explicit Euler, lpvev_observer_step(…, h, …) with the caller's h \
                     (assumed {} as in lpvev simulate/replay); stable only for h < {h:.3e} s; {}",
                    show_period(ASSUMED_EULER_STEP),
                    EULER_REMEDY
                ),
                warnings,
            }, None))
        }
    }
}

#[cfg(test)]
#[path = "period_tests.rs"]
mod tests;
