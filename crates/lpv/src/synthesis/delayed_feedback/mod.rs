//! Robust H∞ state feedback under network delay and packet dropout —
//! chapter 6: **Theorem 6.1** (delay-dependent, "Controller 1"),
//! **Corollary 6.1** (delay-free, "Controller 2"), and the rigorous
//! **Theorem 6.1-J** of docs/theory/ch6.md#thm-6-1-j; docs/theory/ch6.md.
//!
//! Plant (6.14), (6.21) with the norm-bounded cornering-stiffness
//! uncertainty (6.13) and the networked delay (6.17)–(6.20):
//!
//! ```text
//!   ẋ = (A₀ + H Λ E₁) x + (B₀ + H Λ E₂) u + w,   z = C x,   Λ = λ I, |λ| ≤ 1,
//!   u(t) = K x(t − τ(t)),   0 ≤ τ(t) ≤ τ̄   (ZOH saw-tooth allowed, no bound on τ̇).
//! ```
//!
//! | function | what | theory |
//! |---|---|---|
//! | [`delayed_state_feedback`] | Thm 6.1, variant [`Thm61::Book`] (6.26) or [`Thm61::Jensen`] (Ω of Thm 6.1-J), min γ | ch6.md#thm-6-1, #thm-6-1-j |
//! | [`delay_analysis`] | analysis LMI of Thm 6.1-J for a given `K`: the certified `γ_cert` at `τ̄` | ch6.md#thm-6-1-j, T6.3(d) |
//! | [`delay_free_state_feedback`] | Cor. 6.1 (6.32), min γ₁ | ch6.md#cor-6-1 |
//! | [`delay_free_least_gain`] | Cor. 6.1 at a prescribed γ₁ with the least-gain objective (default Controller 2) | ch6.md#controller-2 |
//! | [`delay_margin`], [`delayed_hinf`], [`sampled_delay_radius`] | the independent delay tests T6.3(a)–(c) | ch6.md#delay-tests |
//! | [`delay_free_analysis`] | Cor. 6.1 with `K` fixed: the least `γ₁` of a given gain | ch6.md#tightness |
//! | [`delayed_tightness`] | `γ` against the constant-delay frozen peak over `λ` and `τ` | ch6.md#tightness |
//!
//! # Soundness of the book's Theorem 6.1
//!
//! The book-literal LMI (6.26) is assembled exactly as printed (with the
//! `(1,2)`-block fix of Cor. 6.1, docs/theory/ch6.md#cor-6-1), but its proof is not valid
//! (docs/theory/ch6.md#book-proof, items 1–5: the cross term is bounded with the wrong matrix,
//! the `x(t−τ)` block does not follow from the stated `V̇`, and the Schur
//! step merges two different vectors).  Its `γ` is therefore **not** a proven
//! bound.  A design from it is accepted only through the rigorous analysis
//! LMI of Thm 6.1-J (Jensen bound on the same Lyapunov–Krasovskii functional),
//! which is feasible at `τ̄` and returns `γ_cert`, the certified `L₂` gain for
//! every delay `τ(t) ∈ [0, τ̄]`.  [`DelayedDesign::gamma_certified`] is that
//! number; [`DelayedDesign::gamma_lmi`] is the synthesis LMI's own `γ`.
//! For [`Thm61::Jensen`] the synthesis LMI itself is sound and
//! `γ_cert ≤ γ_lmi` is required.
//!
//! # Certificate of a delayed design
//!
//! Besides the LMI certificate and the delay-free grid verification
//! (frozen `λ ∈ [−1, 1]`, `τ = 0`) every [`DelayedDesign`] carries a
//! [`DelayCertificate`], computed with tools independent of the LMIs, for
//! every `λ` of [`DelayOptions::lambdas`] and every checked bound
//! (`τ̄` and, by default, the strict bound 42.5 ms of docs/theory/ch6.md#network-model):
//!
//! * (a) the constant-delay margin `τ_dm` of `L(s) = −K (sI − A)⁻¹ B`
//!   (Nyquist crossings) exceeds the bound — `det(sI − A − B K e^{−sτ})`
//!   has no root in the closed right half plane for any constant
//!   `τ ∈ [0, bound]`;
//! * (b) the lifted ZOH sampled-data loop `x_{k+1} = Φ x_k + Γ₀ K x_{k−D}`
//!   has spectral radius < 1 for `D = 0 … ⌈bound/h⌉`;
//! * (c) the constant-delay H∞ norm `sup_ω σ̄(C (jωI − A − B K e^{−jωτ})⁻¹)`
//!   at `τ ∈ {0, bound/2, bound}` does not exceed `γ_cert` (a constant
//!   delay is one admissible `τ(t)`, so this checks the analysis LMI);
//! * (d) the analysis LMI is feasible at the bound.
//!
//! A failing item is an `Err`.

mod analysis;
mod corollary61;
mod frequency;
mod theorem61;
mod tightness;

pub use analysis::{delay_analysis, DelayAnalysis};
pub use corollary61::{delay_free_analysis, delay_free_least_gain, delay_free_state_feedback};
pub use frequency::{delay_margin, delayed_hinf, omega_grid, sampled_delay_radius};
pub use theorem61::delayed_state_feedback;
pub use tightness::{delayed_tightness, DelaySweep, SWEEP_AGREEMENT};

use faer::Mat;

use super::{Design, DesignOptions};
use crate::error::LpvError;
use crate::polytope::{PolytopicSystem, SchedulingMap, VertexSystem};

/// The uncertain plant `ẋ = (A₀ + λ H E₁) x + (B₀ + λ H E₂) u + w`,
/// `z = C x`, `|λ| ≤ 1` — (6.13)–(6.14) with `Λ₁ = λ I` (the book's
/// `λ_f = λ_r`).  Dimensions: `A₀` n×n, `B₀` n×m, `H` n×q, `E₁` q×n,
/// `E₂` q×m, `C` p×n; the disturbance enters through `I_n`.
#[derive(Clone, Debug, PartialEq)]
pub struct UncertainPlant {
    /// Nominal state matrix `A₀`.
    pub a0: Mat<f64>,
    /// Nominal input matrix `B₀`.
    pub b0: Mat<f64>,
    /// Uncertainty input matrix `H` (docs/theory/ch6.md#uncertainty).
    pub h: Mat<f64>,
    /// Uncertainty state map `E₁`.
    pub e1: Mat<f64>,
    /// Uncertainty input map `E₂`.
    pub e2: Mat<f64>,
    /// Performance output `C` (the book: `I₄`).
    pub c: Mat<f64>,
}

impl UncertainPlant {
    /// Checks shapes and finiteness, naming the matrix.
    pub fn new(
        a0: Mat<f64>,
        b0: Mat<f64>,
        h: Mat<f64>,
        e1: Mat<f64>,
        e2: Mat<f64>,
        c: Mat<f64>,
    ) -> Result<Self, LpvError> {
        let n = a0.nrows();
        let (m, q, p) = (b0.ncols(), h.ncols(), c.nrows());
        let shapes: [(&'static str, &Mat<f64>, usize, usize); 6] = [
            ("A0", &a0, n, n),
            ("B0", &b0, n, m),
            ("H", &h, n, q),
            ("E1", &e1, q, n),
            ("E2", &e2, q, m),
            ("C", &c, p, n),
        ];
        for (field, mat, rows, cols) in shapes {
            if mat.nrows() != rows || mat.ncols() != cols || rows == 0 || cols == 0 {
                return Err(LpvError::Shape {
                    vertex: 0,
                    field,
                    rows: mat.nrows(),
                    cols: mat.ncols(),
                    expected: format!("{rows}×{cols} (non-empty)"),
                });
            }
            for j in 0..cols {
                for i in 0..rows {
                    if !mat[(i, j)].is_finite() {
                        return Err(LpvError::NonFinite {
                            vertex: 0,
                            field,
                            row: i,
                            col: j,
                            value: mat[(i, j)],
                        });
                    }
                }
            }
        }
        Ok(UncertainPlant {
            a0,
            b0,
            h,
            e1,
            e2,
            c,
        })
    }

    /// `(n, m, q, p)`: states, inputs, uncertainty channels, outputs.
    pub fn dims(&self) -> (usize, usize, usize, usize) {
        (
            self.a0.nrows(),
            self.b0.ncols(),
            self.h.ncols(),
            self.c.nrows(),
        )
    }

    /// `A(λ) = A₀ + λ H E₁`.
    pub fn a(&self, lambda: f64) -> Mat<f64> {
        &self.a0 + faer::Scale(lambda) * (&self.h * &self.e1)
    }

    /// `B(λ) = B₀ + λ H E₂`.
    pub fn b(&self, lambda: f64) -> Mat<f64> {
        &self.b0 + faer::Scale(lambda) * (&self.h * &self.e2)
    }

    /// The two-vertex polytope in `λ ∈ [−1, 1]` (exact: the plant is affine
    /// in `λ`); vertex 1 at `λ = −1`.  Performance output `z = C x`.
    pub fn polytope(&self) -> Result<PolytopicSystem, LpvError> {
        let (n, m, _, p) = self.dims();
        let vertex = |lambda: f64| VertexSystem {
            a: self.a(lambda),
            b: self.b(lambda),
            e: Mat::identity(n, n),
            c: self.c.clone(),
            d: Mat::zeros(p, m),
            f: Mat::zeros(p, n),
        };
        PolytopicSystem::new(
            vec![vertex(-1.0), vertex(1.0)],
            SchedulingMap::Box {
                lower: vec![-1.0],
                upper: vec![1.0],
            },
        )
    }
}

impl crate::model::PathFollowingParams {
    /// The uncertain plant (6.14) at the speed `vx`: the factorisation of
    /// [`crate::model::PathFollowingParams::factors`] with `C = I₄`.
    pub fn design_plant(&self, vx: f64) -> Result<UncertainPlant, LpvError> {
        let f = self.factors(vx);
        UncertainPlant::new(f.a0, f.b0, f.h, f.e1, f.e2, Mat::identity(4, 4))
    }
}

/// Which form of Theorem 6.1 is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Thm61 {
    /// (6.26) as printed; its `γ` is not a proven bound (module docs).
    Book,
    /// Ω of docs/theory/ch6.md#thm-6-1-j (Jensen bound): a sound synthesis LMI.
    Jensen,
}

impl Thm61 {
    /// Name used in reports.
    pub fn as_str(&self) -> &'static str {
        match self {
            Thm61::Book => "book",
            Thm61::Jensen => "jensen",
        }
    }
}

/// Settings of the delayed designs and their delay certificate.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayOptions {
    /// Design bound `τ̄` `[s]`. Default 0.040 (the book: 30 ms + 4 × 2.5 ms).
    pub tau_max: f64,
    /// A second bound every delay check is repeated at `[s]`; default
    /// `Some(0.0425)`, the rigorous `τ̄_net + (d̄ + 1) h` of docs/theory/ch6.md#network-model.
    pub tau_strict: Option<f64>,
    /// Sampling period of the lifted check (b) `[s]`. Default 2.5e-3.
    pub sample_period: f64,
    /// Frozen `λ` of the delay checks. Default `{−1, −0.5, 0, 0.5, 1}`.
    pub lambdas: Vec<f64>,
    /// Frequencies of the log grid (`10⁻³ … 10⁴` rad/s, plus `ω = 0`) of
    /// the delay margin and delayed H∞ norm. Default 3000.
    pub omega_points: usize,
    /// Shared design settings (grid of the delay-free verification, LMI layer).
    pub design: DesignOptions,
}

impl Default for DelayOptions {
    fn default() -> Self {
        DelayOptions {
            tau_max: 0.040,
            tau_strict: Some(0.0425),
            sample_period: 2.5e-3,
            lambdas: vec![-1.0, -0.5, 0.0, 0.5, 1.0],
            omega_points: 3000,
            design: DesignOptions::default(),
        }
    }
}

impl DelayOptions {
    pub(crate) fn validate(&self) -> Result<(), LpvError> {
        use crate::model::positive;
        positive("tau_max", self.tau_max)?;
        positive("sample_period", self.sample_period)?;
        if let Some(t) = self.tau_strict {
            positive("tau_strict", t)?;
        }
        for &l in &self.lambdas {
            if !(-1.0..=1.0).contains(&l) {
                return Err(LpvError::Parameter {
                    field: "lambdas",
                    value: l,
                    reason: "must lie in [−1, 1]",
                });
            }
        }
        if self.omega_points < 10 {
            return Err(LpvError::Parameter {
                field: "omega_points",
                value: self.omega_points as f64,
                reason: "need at least 10 frequencies",
            });
        }
        Ok(())
    }

    /// The bounds every delay check is run at: `τ̄`, then the strict one.
    pub fn bounds(&self) -> Vec<f64> {
        let mut b = vec![self.tau_max];
        if let Some(t) = self.tau_strict {
            b.push(t);
        }
        b
    }
}

/// The independent delay tests of one frozen `λ` at one bound.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayCheck {
    /// Frozen uncertainty `λ`.
    pub lambda: f64,
    /// The delay bound checked `[s]`.
    pub bound: f64,
    /// Constant-delay margin `τ_dm` `[s]` (`+∞`: no crossover).
    pub delay_margin: f64,
    /// `(τ, ‖T_τ‖∞)` for `τ ∈ {0, bound/2, bound}`.
    pub hinf: Vec<(f64, f64)>,
    /// Largest spectral radius of the lifted sampled loop over `D = 0 … ⌈bound/h⌉`.
    pub sampled_radius: f64,
}

/// The delay certificate of a design (module docs, items (a)–(d)).
#[derive(Clone, Debug, PartialEq)]
pub struct DelayCertificate {
    /// One analysis LMI per bound, in the order of [`DelayOptions::bounds`].
    pub analyses: Vec<DelayAnalysis>,
    /// Every `(λ, bound)` pair.
    pub checks: Vec<DelayCheck>,
}

impl DelayCertificate {
    /// Runs the tests (a)–(d) for gain `k`; the analysis LMI being
    /// infeasible at a bound is an `Err` (the certificate cannot hold).
    pub fn compute(
        plant: &UncertainPlant,
        k: &Mat<f64>,
        options: &DelayOptions,
    ) -> Result<DelayCertificate, LpvError> {
        options.validate()?;
        let mut analyses = Vec::new();
        for bound in options.bounds() {
            analyses.push(delay_analysis(plant, k, bound, &options.design.settings)?);
        }
        let mut checks = Vec::new();
        for bound in options.bounds() {
            for &lambda in &options.lambdas {
                checks.push(delay_check(plant, k, lambda, bound, options)?);
            }
        }
        Ok(DelayCertificate { analyses, checks })
    }

    /// The smallest delay margin over the checked `λ` `[s]`.
    pub fn worst_delay_margin(&self) -> f64 {
        self.checks
            .iter()
            .map(|c| c.delay_margin)
            .fold(f64::INFINITY, f64::min)
    }

    /// The largest constant-delay H∞ norm over the checks at `bound`.
    pub fn worst_delayed_hinf(&self, bound: f64) -> f64 {
        self.checks
            .iter()
            .filter(|c| c.bound == bound)
            .flat_map(|c| c.hinf.iter().map(|&(_, g)| g))
            .fold(0.0, f64::max)
    }

    /// The largest lifted spectral radius over all checks.
    pub fn worst_sampled_radius(&self) -> f64 {
        self.checks
            .iter()
            .map(|c| c.sampled_radius)
            .fold(0.0, f64::max)
    }

    /// The first violated item, as text.
    pub fn failure(&self) -> Option<String> {
        for c in &self.checks {
            if c.delay_margin.is_nan() || c.delay_margin <= c.bound {
                return Some(format!(
                    "λ = {}: delay margin {} s is not above the bound {} s",
                    c.lambda, c.delay_margin, c.bound
                ));
            }
            if c.sampled_radius.is_nan() || c.sampled_radius >= 1.0 {
                return Some(format!(
                    "λ = {}: lifted sampled-data loop has spectral radius {} ≥ 1 at bound {} s",
                    c.lambda, c.sampled_radius, c.bound
                ));
            }
            let gamma = self
                .analyses
                .iter()
                .find(|a| a.tau_max == c.bound)
                .map(|a| a.gamma);
            if let Some(g) = gamma {
                for &(tau, norm) in &c.hinf {
                    if norm > g * (1.0 + crate::analysis::BOUND_REL_TOL) {
                        return Some(format!(
                            "λ = {}, τ = {tau} s: constant-delay H∞ norm {norm} above the certified γ = {g}",
                            c.lambda
                        ));
                    }
                }
            }
        }
        None
    }
}

fn delay_check(
    plant: &UncertainPlant,
    k: &Mat<f64>,
    lambda: f64,
    bound: f64,
    options: &DelayOptions,
) -> Result<DelayCheck, LpvError> {
    let (a, b) = (plant.a(lambda), plant.b(lambda));
    let omegas = frequency::omega_grid(options.omega_points);
    let delay_margin = delay_margin(&a, &b, k, &omegas)?;
    let mut hinf = Vec::new();
    for tau in [0.0, 0.5 * bound, bound] {
        hinf.push((tau, delayed_hinf(&a, &b, k, &plant.c, tau, &omegas)?));
    }
    let d_max = (bound / options.sample_period - 1e-9).ceil() as usize;
    let mut sampled_radius: f64 = 0.0;
    for d in 0..=d_max {
        sampled_radius =
            sampled_radius.max(sampled_delay_radius(&a, &b, k, options.sample_period, d)?);
    }
    Ok(DelayCheck {
        lambda,
        bound,
        delay_margin,
        hinf,
        sampled_radius,
    })
}

/// A certified delay-dependent design (Thm 6.1, either variant).
#[derive(Clone, Debug)]
pub struct DelayedDesign {
    /// The gain (`gains[0] = gains[1] = K`), the synthesis LMI certificate
    /// and the delay-free grid verification against [`Self::gamma_certified`].
    pub design: Design,
    /// Which form of Theorem 6.1 produced `K`.
    pub variant: Thm61,
    /// The design bound `τ̄` `[s]`.
    pub tau_max: f64,
    /// `γ` of the synthesis LMI (for [`Thm61::Book`] not a proven bound).
    pub gamma_lmi: f64,
    /// The delay certificate.
    pub delay: DelayCertificate,
}

impl DelayedDesign {
    /// The gain `K` (1 × n).
    pub fn gain(&self) -> &Mat<f64> {
        &self.design.gains[0]
    }

    /// `γ_cert` of the Thm 6.1-J analysis LMI at `τ̄`: the certified `L₂` gain
    /// from `w` to `z` for every delay `τ(t) ∈ [0, τ̄]` and every `|λ| ≤ 1`.
    pub fn gamma_certified(&self) -> f64 {
        self.delay.analyses[0].gamma
    }
}

/// Errors unless the gain `k` is `m × n` (inputs × states).
fn check_gain(k: &Mat<f64>, m: usize, n: usize) -> Result<(), LpvError> {
    if k.nrows() != m || k.ncols() != n {
        return Err(LpvError::Shape {
            vertex: 0,
            field: "K",
            rows: k.nrows(),
            cols: k.ncols(),
            expected: format!("{m}×{n}"),
        });
    }
    Ok(())
}
