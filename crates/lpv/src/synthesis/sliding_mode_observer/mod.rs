//! Gain-scheduled sliding-mode H∞ observer with uncertain scheduling
//! measurements — **Theorems 2.1–2.4** and **Corollary 2.1**, (2.8)–(2.33);
//! docs/theory/ch2.md.
//!
//! Plant (2.1)–(2.3), in this module's [`PolytopicSystem`] convention
//! (chapter 2 roles, docs/theory/ch2.md#system):
//!
//! ```text
//!   ẋ = Σᵢ αᵢ (Aᵢ x + B₁ᵢ u + B₂ᵢ ω),   y = C x + D v,
//!   vertex fields:  a = Aᵢ,  b = B₁ᵢ (known input u),  e = B₂ᵢ (unknown ω),
//!                   c = C,   f = D (noise v),  d = 0   (C, D constant).
//! ```
//!
//! With a measured lateral acceleration ([`egv_polytope_with`]) `c = Cᵢ` and
//! the known-input feedthrough `d = D_δᵢ` depend on the vertex: the blocks
//! then carry `L̂ᵢCⱼ` and the innovation is `y − C(α̂)x̂ − D_δ(α̂)u`, with
//! exact weights only (docs/theory/ch2.md#measurements).
//!
//! The weights are measured with a multiplicative error `αᵢ = kᵢ α̂ᵢ`,
//! `kᵢ ∈ [k̲ᵢ, k̄ᵢ]` (2.4) ([`WeightError`]): `δ₃ᵢ = max|kᵢ − 1|`,
//! `ζᵢ = δ₃ᵢ‖Aᵢ‖`, `δ₂ = δ₁ max k̄ᵢ` (2.6)–(2.7).  Observer (2.8):
//!
//! ```text
//!   x̂̇ = A(α̂) x̂ + B₁(α̂) u + L(α̂)(y − C x̂) + φ₁(α̂) + φ₂(α̂),
//!   L(α̂) = F(α̂)⁻¹ L̂(α̂)  (2.30),   F = Σ α̂ᵢ Fᵢ,  L̂ = Σ α̂ᵢ L̂ᵢ,
//! ```
//!
//! with the discontinuous terms (2.16) and the dead zone of Remark 2.3 in
//! [`online`].  The design is **Theorem 2.4** with the fixes of docs/theory/ch2.md#thm-2-4: for
//! `1 ≤ i ≤ j ≤ N`, `Ψᵢⱼ + Ψⱼᵢ ≺ 0` ([`crate::synthesis::Relaxation`]) with
//!
//! ```text
//!         ⎡ Λ₂ᵢⱼ  Λ₃ᵢⱼ          [0  −L̂ᵢD]   Gᵀ   P      δ₃ⱼFᵢ    0        ⎤
//!         ⎢  ∗   −λ(Fᵢ+Fᵢᵀ)     [0 −λL̂ᵢD]   0    0     λδ₃ⱼFᵢ    0        ⎥
//!         ⎢  ∗     ∗            −μ I        0    0      0      ψ₅ᵢB̃₁ⱼᵀ    ⎥
//!   Ψᵢⱼ = ⎢  ∗     ∗             ∗         −I    0      0        0        ⎥
//!         ⎢  ∗     ∗             ∗          ∗  −ψ₁I     0        0        ⎥
//!         ⎢  ∗     ∗             ∗          ∗    ∗    −ψ₅ᵢI      0        ⎥
//!         ⎣  ∗     ∗             ∗          ∗    ∗      ∗     −ψ₅ᵢI       ⎦
//!   Λ₂ᵢⱼ = He(FᵢAⱼ − L̂ᵢC) + ψ₂ζᵢ²I + ψ₃I (+ 2α_d P),
//!   Λ₃ᵢⱼ = P − Fᵢ + λ(AⱼᵀFᵢᵀ − CᵀL̂ᵢᵀ),      B̃₁ⱼ = [B₁ⱼ  0],
//! ```
//!
//! `P ≻ 0`, `ψ₁, ψ₃, ψ₅ᵢ > 0`, `ψ₂ > ψ₁`; Corollary 2.1: `γ* = √μ*`.
//!
//! # Deviations from the printed theorem (docs/theory/ch2.md#thm-2-4, #corrections)
//!
//! * One common `λ` (docs/theory/ch2.md#thm-2-4): with vertex-dependent `λᵢ` the vertex blocks
//!   are not the expansion of Thm 2.3's `Ψ(α̂)`.  `λ` multiplies decision
//!   variables, so it is fixed per LMI solve and tuned outside: a grid
//!   (default `{1, 0.3, 0.1, 0.03, 0.01, 0.003}`), then a Nelder–Mead
//!   search on `log₁₀ λ` ([`nelder_mead()`]) — the book's `fminsearch`.
//! * `λ AⱼᵀFᵢᵀ` with the transpose (docs/theory/ch2.md#thm-2-4).
//! * `ψ₂ > ψ₁` (docs/theory/ch2.md#thm-2-4), needed for `ψ₄ = ψ₁/(ψ₂ − ψ₁) > 0` in `φ₂`.  Left
//!   free the solver drives `ψ₂ ↓ ψ₁` (`ψ₄ → ∞`, a huge `φ₂`), so by default
//!   `ψ₄` is fixed (1) and `ψ₂ = (1 + 1/ψ₄) ψ₁` imposed ([`SmoOptions::psi4`]).
//! * `ψ₃ ≥ ψ₃,min` (default 1e-3): `c₁ ∝ 1/ψ₃`, and the LMI alone would push
//!   `ψ₃ → 0`.
//! * Optional decay rate `α_d` (`+2α_d P` in block (1,1), `V̇ ≤ −2α_d V`).
//!   With `kᵢ = 1` (Observer 2) the only channel to `z` is `v → −L D v`,
//!   so the optimum is `L → 0` (an open-loop model copy, `γ* ≈ 0`,
//!   docs/theory/ch2.md#practical-settings); the decay rate gives both observers of the chapter the
//!   same non-trivial convergence requirement.
//! * Reduced forms: block 5 (`ψ₁`) and the `ψ₂` term are dropped when every
//!   `ζᵢ = 0`, blocks 6–7 when every `δ₃ⱼ = 0`.
//! * The single `Δ` of (2.7) in `ΔB₁ = Δ₃ΔB₁(α̂)` exists when the `B₁ᵢ`
//!   lie in one closed orthant and the `δ₃ᵢ` are equal (docs/theory/ch2.md#uncertain-weights caveat
//!   2);
//!   the design checks this and errors otherwise.
//!
//! # Certificate
//!
//! The LMI eigenvalues at the solver's point (every `Ψᵢⱼ + Ψⱼᵢ`, `P`, the
//! scalar bounds), and a grid verification that does not use the LMI: for
//! every corner `k ∈ {k̲ᵢ, k̄ᵢ}ᴺ` (and `k = 1`) and every speed of a dense
//! grid plus the vertices, the frozen error system
//!
//! ```text
//!   ė = (Σ α̂ᵢ kᵢ Aᵢ − L(α̂) C) e + [Σ α̂ᵢ (kᵢ − 1) B₁ᵢ,  −L(α̂) D] ν,   z = G e
//! ```
//!
//! must be stable with `‖·‖∞ ≤ γ*` (Bruinsma–Steinbuch).  This is what
//! the LMI implies for frozen `α̂` and `k` (the `x̂`-part of `ΔA x` and `ω`
//! are the switching terms' job, so they are not part of it).

mod certify;
mod lmis;
pub mod nelder_mead;
pub mod online;
mod peak;
mod validate;

use faer::Mat;
use lpvev_lmi::{Certificate, Settings};

use super::Relaxation;
use crate::analysis::{verify_on_grid, GridReport};
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::model::BicycleParams;
use crate::polytope::{blend, PolytopicSystem, SchedulingMap, VertexSystem, WeightError};

pub use lpvev_rt::sliding_mode::SwitchingForm;
pub use nelder_mead::{nelder_mead, Minimum};
pub use online::{SlidingModeObserver, Switching};
pub use peak::TRUE_PEAK_SPEEDS;

use certify::{certify, frozen};
use lmis::{solve_fixed_lambda, Solved};
use validate::{check_common_delta, check_weights, validate};

const RECIPE: &str = "sliding-mode H∞ observer, uncertain scheduling (Thm 2.4, Cor 2.1)";

/// How `λ` of Thm 2.4 is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum LambdaSearch {
    /// Exactly this value (the book's "simple" choice is 1).
    Fixed(f64),
    /// The best `γ*` over the grid, then (if `refine`) a Nelder–Mead search
    /// on `log₁₀ λ` from the best grid point with at most `refine`
    /// further LMI solves.
    GridThenNelderMead {
        /// The `λ` values tried first.
        grid: Vec<f64>,
        /// Most Nelder–Mead evaluations after the grid (0: grid only).
        refine: usize,
    },
}

/// Tunables of the design, with documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoOptions {
    /// `λ` search. Default grid `{1, 0.3, 0.1, 0.03, 0.01, 0.003}` refined
    /// by 12 Nelder–Mead evaluations.
    pub lambda: LambdaSearch,
    /// `Some(ψ₄)`: impose `ψ₂ = (1 + 1/ψ₄) ψ₁`; `None`: `ψ₂ − ψ₁ ≥ 1e-6`
    /// (free, docs/theory/ch2.md#checks).  Default `Some(1.0)`.
    pub psi4: Option<f64>,
    /// Lower bound of `ψ₃`. Default 1e-3.
    pub psi3_min: f64,
    /// Lower bound of every `ψ₅ᵢ` (strictness). Default 1e-6.
    pub psi5_min: f64,
    /// Decay rate `α_d ≥ 0` [1/s] of `V = eᵀPe`. Default 0 (the book).
    pub decay_rate: f64,
    /// Double-sum relaxation. Default [`Relaxation::Standard`] (the book's (2.33)).
    pub relaxation: Relaxation,
    /// Speeds of the grid verification. Default 101.
    pub grid_points: usize,
    /// LMI layer settings.
    pub settings: Settings,
}

impl Default for SmoOptions {
    fn default() -> Self {
        SmoOptions {
            lambda: LambdaSearch::GridThenNelderMead {
                grid: vec![1.0, 0.3, 0.1, 0.03, 0.01, 0.003],
                refine: 12,
            },
            psi4: Some(1.0),
            psi3_min: 1e-3,
            psi5_min: 1e-6,
            decay_rate: 0.0,
            relaxation: Relaxation::Standard,
            grid_points: 101,
            settings: Settings::default(),
        }
    }
}

/// The data of a chapter-2 design problem.
#[derive(Clone, Debug)]
pub struct SmoProblem {
    /// Vertices in the convention of the module doc.
    pub sys: PolytopicSystem,
    /// Weight-error bounds `kᵢ`; `None` means exact weights (`kᵢ = 1`).
    pub weight_error: Option<WeightError>,
    /// `δ₁ ≥ ‖ω‖` (for `φ₁`).
    pub delta1: f64,
    /// Performance output `z = G e` (nz × n).
    pub g: Mat<f64>,
}

/// A certified Theorem 2.4 design: everything the online observer needs.
#[derive(Clone, Debug)]
pub struct SlidingModeDesign {
    /// The design problem it solves.
    pub problem: SmoProblem,
    /// `P ≻ 0`.
    pub p: Mat<f64>,
    /// Slack matrices `Fᵢ`.
    pub f: Vec<Mat<f64>>,
    /// `L̂ᵢ = Fᵢ Lᵢ`-type vertex data; `L(α̂) = F(α̂)⁻¹ L̂(α̂)`.
    pub l_hat: Vec<Mat<f64>>,
    /// `ψ₁`, `ψ₂`, `ψ₃` (`ψ₁ = ψ₂ = 0` in the reduced form without `ζ`).
    pub psi: [f64; 3],
    /// `ψ₄ = ψ₁/(ψ₂ − ψ₁)` (0 in the reduced form).
    pub psi4: f64,
    /// `ψ₅ᵢ` (empty in the reduced form without `δ₃`).
    pub psi5: Vec<f64>,
    /// The `λ` of the returned solve.
    pub lambda: f64,
    /// `γ* = √μ*`.
    pub gamma: f64,
    /// `ζᵢ = δ₃ᵢ‖Aᵢ‖`.
    pub zeta: Vec<f64>,
    /// `δ₃ᵢ`.
    pub delta3: Vec<f64>,
    /// `δ₂ = δ₁ max k̄ᵢ`.
    pub delta2: f64,
    /// Every `(λ, γ*)` tried (`γ* = ∞`: infeasible), in order.
    pub lambda_trials: Vec<(f64, f64)>,
    /// LMI certificate at the returned point.
    pub lmi: Certificate,
    /// Grid verification, all `k` corners merged.
    pub grid: GridReport,
    /// Number of `k` corners verified.
    pub k_corners: usize,
    /// Decay rate imposed.
    pub decay_rate: f64,
}

impl SlidingModeDesign {
    /// `L(α̂) = F(α̂)⁻¹ L̂(α̂)` (2.30) at the weights `alpha_hat`.
    pub fn gain(&self, alpha_hat: &[f64]) -> Result<Mat<f64>, LpvError> {
        check_weights(alpha_hat, self.f.len())?;
        super::left_divide(
            RECIPE,
            &blend(&self.f, alpha_hat),
            &blend(&self.l_hat, alpha_hat),
        )
    }

    /// The tightest strict-LMI margin (positive when certified).
    pub fn lmi_margin(&self) -> f64 {
        self.lmi.strict_margin()
    }

    /// `c₁(α̂) = δ₂²/ψ₃ Σ α̂ᵢ ‖P B₂ᵢ‖²` (2.16).
    pub fn c1(&self, alpha_hat: &[f64]) -> f64 {
        let v = self.problem.sys.vertices();
        let s: f64 = alpha_hat
            .iter()
            .zip(v)
            .map(|(&a, vi)| a * spectral_norm(&(&self.p * &vi.e)).powi(2))
            .sum();
        self.delta2 * self.delta2 / self.psi[2] * s
    }

    /// `c₂(α̂) = ψ₁(1 + ψ₄) Σ α̂ᵢ ζᵢ²` (2.16).
    pub fn c2(&self, alpha_hat: &[f64]) -> f64 {
        let s: f64 = alpha_hat
            .iter()
            .zip(&self.zeta)
            .map(|(&a, z)| a * z * z)
            .sum();
        self.psi[0] * (1.0 + self.psi4) * s
    }

    /// The frozen error system of the module doc at weights `α̂` and weight
    /// errors `k`.
    pub fn frozen_error_system(
        &self,
        alpha_hat: &[f64],
        k: &[f64],
    ) -> Result<StateSpace, LpvError> {
        frozen(&self.problem, &self.f, &self.l_hat, alpha_hat, k)
    }
}

impl std::fmt::Display for SlidingModeDesign {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{RECIPE}")?;
        writeln!(f, "  γ* = {:.6} at λ = {:.4e}", self.gamma, self.lambda)?;
        writeln!(
            f,
            "  ψ₁ = {:.4e}, ψ₂ = {:.4e}, ψ₃ = {:.4e}, ψ₄ = {:.4e}, ψ₅ = {:?}",
            self.psi[0], self.psi[1], self.psi[2], self.psi4, self.psi5
        )?;
        writeln!(
            f,
            "  LMI: {} constraints, tightest strict margin {:.3e}",
            self.lmi.entries.len(),
            self.lmi_margin()
        )?;
        write!(
            f,
            "  grid: {} frozen error systems over {} k-corners, worst abscissa {:.4e}, worst H∞ {:.6} (≤ γ*: {})",
            self.grid.points.len(),
            self.k_corners,
            self.grid.worst_abscissa,
            self.grid.worst_hinf,
            self.grid.holds()
        )
    }
}

/// [`SlidingModeDesign::frozen_error_system`] from a design's data alone:
/// the problem, the slack matrices `Fᵢ` and the vertex data `L̂ᵢ`.
pub fn frozen_error_system_of(
    problem: &SmoProblem,
    f: &[Mat<f64>],
    l_hat: &[Mat<f64>],
    alpha_hat: &[f64],
    k: &[f64],
) -> Result<StateSpace, LpvError> {
    if f.len() != l_hat.len() {
        return Err(LpvError::Count {
            what: "slack matrices F",
            got: f.len(),
            expected: l_hat.len(),
        });
    }
    certify::frozen(problem, f, l_hat, alpha_hat, k)
}

/// [`SlidingModeDesign::weight_error_corners`] of a problem.
pub fn weight_error_corners_of(problem: &SmoProblem) -> Vec<Vec<f64>> {
    certify::k_corners(problem)
}

/// The chapter-2 EGV polytope (2.35) on the rectangle in `(1/vx, 1/vx²)`
/// ([`SchedulingMap::InverseSpeedRectangle`], canonical vertex order; the
/// book's vertex `i` is canonical `5 − i`): `u = δ` (`B₁ = [c_f/(m vx), l_f c_f/I_z]ᵀ`),
/// `ω = M_z` (`B₂ = [0, 1/I_z]ᵀ`), `y = r + v` (`C = [0 1]`, `D = 1`).
pub fn egv_polytope(
    params: &BicycleParams,
    v_min: f64,
    v_max: f64,
) -> Result<PolytopicSystem, LpvError> {
    let map = SchedulingMap::InverseSpeedRectangle { v_min, v_max };
    PolytopicSystem::from_premises(map, |rho| {
        let m = params.matrices(rho)?;
        Ok(VertexSystem {
            a: m.a,
            b: m.b2,
            e: m.b1,
            c: Mat::from_fn(1, 2, |_, j| j as f64),
            d: Mat::zeros(1, 1),
            f: Mat::from_fn(1, 1, |_, _| 1.0),
        })
    })
}

/// [`egv_polytope`] for the measurement set `set`
/// (docs/theory/ch2.md#measurements): `y = C(ρ) x + D_δ(ρ) δ + diag(w) v`
/// with `c = C` (vertex-dependent when the lateral acceleration is
/// measured), `d = D_δ` (the known-input feedthrough, subtracted in the
/// innovation) and `f = diag(w)` (noise).  For the yaw rate with weight 1
/// it is [`egv_polytope`] exactly.
pub fn egv_polytope_with(
    params: &BicycleParams,
    v_min: f64,
    v_max: f64,
    set: &crate::model::MeasurementSet,
) -> Result<PolytopicSystem, LpvError> {
    let map = SchedulingMap::InverseSpeedRectangle { v_min, v_max };
    let noise = set.noise_matrix();
    // The vertex fields `e` (ω) and `f` (noise v) share a column count:
    // `ω = M_z` is padded with zero columns to the `p` noise columns
    // (neither ‖P B₂ᵢ‖ nor the LMI changes).
    let p = set.len();
    PolytopicSystem::from_premises(map, |rho| {
        let m = params.matrices(rho)?;
        let out = params.output_map(rho, set)?;
        Ok(VertexSystem {
            a: m.a,
            b: m.b2,
            e: Mat::from_fn(2, p, |i, j| if j == 0 { m.b1[(i, 0)] } else { 0.0 }),
            c: out.c,
            d: out.d_delta,
            f: noise.clone(),
        })
    })
}

/// Designs the observer: Theorem 2.4 minimising `μ = γ²` (Corollary 2.1)
/// with `λ` chosen as [`SmoOptions::lambda`] says; errors when no `λ` is
/// feasible or the certificate fails.
pub fn sliding_mode_observer(
    problem: &SmoProblem,
    options: &SmoOptions,
) -> Result<SlidingModeDesign, LpvError> {
    validate(problem, options)?;
    let sys = &problem.sys;
    let n = sys.nvertices();
    let (delta3, zeta, delta2) = match &problem.weight_error {
        Some(w) => (w.delta3(), w.zeta(sys)?, w.delta2(problem.delta1)),
        None => (vec![0.0; n], vec![0.0; n], problem.delta1),
    };
    check_common_delta(sys, &delta3)?;

    let mut trials: Vec<(f64, f64)> = Vec::new();
    let mut best: Option<Solved> = None;
    let attempt = |lambda: f64, trials: &mut Vec<(f64, f64)>, best: &mut Option<Solved>| -> f64 {
        match solve_fixed_lambda(problem, options, &delta3, &zeta, lambda) {
            Ok(s) => {
                let g = s.gamma;
                trials.push((lambda, g));
                if best.as_ref().is_none_or(|b| g < b.gamma) {
                    *best = Some(s);
                }
                g
            }
            Err(_) => {
                trials.push((lambda, f64::INFINITY));
                f64::INFINITY
            }
        }
    };
    match &options.lambda {
        LambdaSearch::Fixed(l) => {
            attempt(*l, &mut trials, &mut best);
        }
        LambdaSearch::GridThenNelderMead { grid, refine } => {
            for &l in grid {
                attempt(l, &mut trials, &mut best);
            }
            if *refine > 0 {
                if let Some(start) = best.as_ref().map(|b| b.lambda.log10()) {
                    nelder_mead(
                        |x| attempt(10f64.powf(x[0]), &mut trials, &mut best),
                        &[start],
                        0.25,
                        1e-4,
                        *refine,
                    );
                }
            }
        }
    }
    let Some(s) = best else {
        return Err(LpvError::Unsupported {
            what: RECIPE,
            reason: "the LMIs of Theorem 2.4 are infeasible for every λ tried",
        });
    };
    certify(problem, options, s, delta3, zeta, delta2, trials)
}

/// Largest singular value (0 for an empty matrix).
pub(crate) fn spectral_norm(m: &Mat<f64>) -> f64 {
    m.singular_values()
        .ok()
        .and_then(|s| s.first().copied())
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests;
