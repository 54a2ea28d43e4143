//! Gain-scheduled H∞ state feedback with an input constraint and
//! norm-bounded uncertainty — **Theorem 7.2** with **Lemma 7.3**,
//! (7.17)–(7.39); docs/theory/ch7.md#thm-7-2.
//!
//! Plant (7.15), (7.17), affine in the premises `ρ`, with the uncertainty
//! written as `A = A† + Ã N₁`, `B₁ = B₁† + B̃₁ N₂`, `B₂ = B₂† + B̃₂ N₃`,
//! `‖Nₖ‖ ≤ 1`:
//!
//! ```text
//!   ξ̇ = A(ρ) ξ + B₁ u + B₂(ρ) w + d,    z = C ξ,    u = K(ρ) ξ,
//! ```
//!
//! two indices: `‖z‖₂ < γ₁‖d‖₂` (prescribed) and `‖z‖₂ < γ₂‖w‖₂`
//! (minimised), and the pointwise bound `|u| ≤ u_max` on the invariant
//! ellipsoid `ξᵀ Q⁻¹ ξ ≤ ζ` (Lemma 7.3, docs/theory/ch7.md#lemma-7-3, corrected P-form).
//!
//! With `Ξᵢⱼ = He(A†ⱼ Q + B₁† Hᵢ)` the vertex LMIs are, block for block
//! as in docs/theory/ch7.md#thm-7-2 (Lemma 7.2 eliminates each uncertain term
//! `L N E` with one `ε`):
//!
//! ```text
//!   Π₁ᵢ  = ⎡ −u_max² I   Hᵢ      ⎤ ⪯ 0                                   (7.27)
//!          ⎣    ∗      −ζ⁻¹ Q    ⎦
//!
//!   Π₂ᵢⱼ = ⎡ Ξᵢⱼ  I   QCᵀ  ε₁ᵢB̃₁  Hᵢᵀ   ε₂ᵢÃⱼ   Q   ⎤                      (7.28)
//!          ⎢  ∗  −γ₁²I  0    0     0     0      0   ⎥
//!          ⎢  ∗   ∗   −I     0     0     0      0   ⎥
//!          ⎢  ∗   ∗    ∗   −ε₁ᵢI   0     0      0   ⎥
//!          ⎢  ∗   ∗    ∗     ∗   −ε₁ᵢI   0      0   ⎥
//!          ⎢  ∗   ∗    ∗     ∗     ∗   −ε₂ᵢI    0   ⎥
//!          ⎣  ∗   ∗    ∗     ∗     ∗     ∗   −ε₂ᵢI  ⎦
//!
//!   Π₃ᵢⱼ = the same with I → B₂†ⱼ, γ₁ → γ₂ (ε₃, ε₄), and the pair
//!          (ε₅ᵢ B̃₂ⱼ in block row 1, I in block row 2) for B̃₂ N₃       (7.29)
//! ```
//!
//! imposed as `Π₁ᵢ ⪯ 0`, `Πₖᵢᵢ ≺ 0`, `Πₖᵢⱼ + Πₖⱼᵢ ≺ 0` (`i < j`) — the
//! corrected (7.37), which keeps the diagonal terms the extraction lost.
//! `H(ρ) = Σ θᵢ Hᵢ`, `εₖ(ρ) = Σ θᵢ εₖᵢ`, so every entry of `Π(ρ)` is the
//! double sum `Σᵢⱼ θᵢθⱼ Πᵢⱼ` exactly.  Gain recovery (7.38)–(7.39):
//! `Kᵢ = Hᵢ Q⁻¹`, `K(ρ) = Σ θᵢ Kᵢ`.
//!
//! Design procedure (docs/theory/ch7.md#design-procedure): [`gamma1_min`] is step 0 (`min γ₁` under
//! Π₁ and Π₂ only); [`input_constrained`] is step 2 (`min γ₂` under all
//! LMIs with `γ₁` prescribed).
//!
//! **Scaling.** The input is solved in units of `u_max` (`u = u_max ũ`,
//! `B₁ → u_max B₁`, so `−u_max²` becomes `−1`): with a yaw moment of
//! kN·m and `1/I_z ≈ 7·10⁻⁴` the unscaled data span eleven decades and the
//! strict margins drown; the gains are scaled back on recovery.
//!
//! **Certificate.** The LMI margins at the solver's point, and the grid
//! verification of the frozen closed loops for both channels
//! (`(A_c, I, C, 0)` against `γ₁`, `(A_c, B₂, C, 0)` against `γ₂`, H∞
//! norms by the Hamiltonian method of [`crate::lti`]) for every corner
//! `N₁ = n₁I`, `N₂ = n₂I`, `N₃ = n₃I`, `nₖ ∈ {−1, 0, 1}` (27 uncertain
//! plants), and the input bound `√(ζ K(ρ) Q K(ρ)ᵀ) ≤ u_max` on the grid.
//! A design whose certificate fails is an `Err`.
//!
//! **Tightness** (docs/theory/ch7.md#tightness): [`fixed_gain_gammas`]
//! solves Π₂ and Π₃ with the gains fixed for the least `γ₁`, `γ₂` they
//! earn; [`corner_tightness`] sweeps the frozen corner loops over the whole
//! premise rectangle against a `γ`.
//!
//! Deviation from the book: Lemma 7.1 is stated there as "if and only
//! if"; with a common `Q` these conditions are only sufficient (docs/theory/ch7.md#lemma-7-1).

use faer::Mat;
use lpvev_lmi::{block, Certificate, Expr, Problem, Star, Zero};

use super::{right_divide, DesignOptions};
use crate::analysis::{verify_on_grid, GridReport, BOUND_REL_TOL};
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::{blend, PolytopicSystem, SchedulingMap, VertexSystem};

mod analysis;
pub use analysis::{
    corner_tightness, fixed_gain_gammas, normalised_tightness, rectangle_weights, FixedGainGammas,
};

const RECIPE: &str = "input-constrained gain-scheduled H∞ state feedback (Thm 7.2)";
const RECIPE_STEP0: &str = "input-constrained design, step 0: min γ₁ (Thm 7.2)";

/// The plant data at one vertex `ρ⁽ʲ⁾` of the scheduling polytope.
#[derive(Clone, Debug, PartialEq)]
pub struct UncertainVertex {
    /// `A†(ρ⁽ʲ⁾)`, nx × nx.
    pub a_nom: Mat<f64>,
    /// `Ã(ρ⁽ʲ⁾)`, nx × nx (the term `Ã N₁`, `N₁` nx × nx).
    pub a_unc: Mat<f64>,
    /// `B₂†(ρ⁽ʲ⁾)`, nx × nw.
    pub b2_nom: Mat<f64>,
    /// `B̃₂(ρ⁽ʲ⁾)`, nx × nw (the term `B̃₂ N₃`, `N₃` nw × nw).
    pub b2_unc: Mat<f64>,
}

/// The uncertain polytopic plant (7.15)–(7.17) of Theorem 7.2.
#[derive(Clone, Debug, PartialEq)]
pub struct UncertainPlant {
    /// Scheduling map (its vertex order is the order of `vertices`).
    pub map: SchedulingMap,
    /// Vertex data, one per vertex of `map`.
    pub vertices: Vec<UncertainVertex>,
    /// `B₁†`, nx × nu (constant).
    pub b1_nom: Mat<f64>,
    /// `B̃₁`, nx × nu (the term `B̃₁ N₂`, `N₂` nu × nu).
    pub b1_unc: Mat<f64>,
    /// Controlled output `z = C ξ`, nz × nx.
    pub c: Mat<f64>,
}

impl crate::model::yaw_moment::DesignData {
    /// The uncertain polytopic plant of Theorem 7.2.
    pub fn plant(&self) -> UncertainPlant {
        let map = self.map();
        let vertices = map
            .vertex_premises()
            .iter()
            .map(|rho| {
                let [a_nom, a_unc, b2_nom, b2_unc] = self.decomposition(rho[0], rho[1]);
                UncertainVertex {
                    a_nom,
                    a_unc,
                    b2_nom,
                    b2_unc,
                }
            })
            .collect();
        let (b1_nom, b1_unc) = self.b1();
        let c = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => self.c_out.0,
            (1, 1) => self.c_out.1,
            _ => 0.0,
        });
        UncertainPlant {
            map,
            vertices,
            b1_nom,
            b1_unc,
            c,
        }
    }
}

/// The input constraint of Lemma 7.3: `|u| ≤ u_max` on `ξᵀ Q⁻¹ ξ ≤ ζ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputConstraint {
    /// Pointwise bound on each input (> 0), in the units of `u`.
    pub u_max: f64,
    /// Level `ζ > 0` of the invariant ellipsoid (A7-04 of docs/theory/ch7.md#assumptions: 1).
    pub zeta: f64,
}

/// A certified design of Theorem 7.2.
#[derive(Clone, Debug)]
pub struct InputConstrainedDesign {
    /// Vertex gains `Kᵢ = Hᵢ Q⁻¹` (nu × nx, units of `u` per unit of `ξ`).
    pub gains: Vec<Mat<f64>>,
    /// The scheduling map the gains are blended with.
    pub map: SchedulingMap,
    /// The prescribed `γ₁` (channel `d → z`).
    pub gamma1: f64,
    /// The minimised `γ₂` (channel `w → z`).
    pub gamma2: f64,
    /// `Q = P⁻¹` (the ellipsoid is `ξᵀ Q⁻¹ ξ ≤ ζ`).
    pub q: Mat<f64>,
    /// The input constraint designed for.
    pub constraint: InputConstraint,
    /// The LMI certificate at the returned point.
    pub lmi: Certificate,
    /// Frozen loops `d → z` of the 27 corner plants, held to `γ₁`.
    pub grid_d: GridReport,
    /// Frozen loops `w → z` of the 27 corner plants, held to `γ₂`.
    pub grid_w: GridReport,
    /// `max √(ζ K Q Kᵀ)` over the grid and the vertices (≤ `u_max`).
    pub input_peak: f64,
}

impl InputConstrainedDesign {
    /// The blended gain `K(ρ) = Σ θᵢ(ρ) Kᵢ` at the measured parameters.
    pub fn gain(&self, theta: &[f64]) -> Result<Mat<f64>, LpvError> {
        Ok(blend(&self.gains, &self.map.weights(theta)?))
    }

    /// `P = Q⁻¹`, the Lyapunov matrix of `V = ξᵀ P ξ`.
    pub fn p(&self) -> Result<Mat<f64>, LpvError> {
        right_divide(
            RECIPE,
            &Mat::identity(self.q.nrows(), self.q.nrows()),
            &self.q,
        )
    }

    /// The tightest strict-LMI margin (positive when certified).
    pub fn lmi_margin(&self) -> f64 {
        self.lmi.strict_margin()
    }
}

impl UncertainPlant {
    /// Validates shapes, finiteness and the vertex count.
    pub fn validate(&self) -> Result<(usize, usize, usize, usize), LpvError> {
        self.map.validate()?;
        if self.vertices.len() != self.map.nvertices() {
            return Err(LpvError::Count {
                what: "uncertain vertices for the scheduling map",
                got: self.vertices.len(),
                expected: self.map.nvertices(),
            });
        }
        let nx = self.b1_nom.nrows();
        let nu = self.b1_nom.ncols();
        let nz = self.c.nrows();
        let nw = self.vertices[0].b2_nom.ncols();
        let check = crate::polytope::check_matrix;
        check(0, "B1†", &self.b1_nom, nx, nu)?;
        check(0, "B̃1", &self.b1_unc, nx, nu)?;
        check(0, "C", &self.c, nz, nx)?;
        for (j, v) in self.vertices.iter().enumerate() {
            check(j + 1, "A†", &v.a_nom, nx, nx)?;
            check(j + 1, "Ã", &v.a_unc, nx, nx)?;
            check(j + 1, "B2†", &v.b2_nom, nx, nw)?;
            check(j + 1, "B̃2", &v.b2_unc, nx, nw)?;
        }
        Ok((nx, nu, nw, nz))
    }

    /// The polytope of the plant with `N₁ = n₁I`, `N₂ = n₂I`, `N₃ = n₃I`
    /// and the exogenous input of `channel` (`E = I` for `d`, `E = B₂`
    /// for `w`); performance output `z = Cξ`.
    pub fn corner(&self, n: [f64; 3], channel: Channel) -> Result<PolytopicSystem, LpvError> {
        let (nx, _, _, nz) = self.validate()?;
        let nu = self.b1_nom.ncols();
        let b = &self.b1_nom + faer::Scale(n[1]) * &self.b1_unc;
        let vertices = self
            .vertices
            .iter()
            .map(|v| {
                let e = match channel {
                    Channel::D => Mat::identity(nx, nx),
                    Channel::W => &v.b2_nom + faer::Scale(n[2]) * &v.b2_unc,
                };
                let ne = e.ncols();
                VertexSystem {
                    a: &v.a_nom + faer::Scale(n[0]) * &v.a_unc,
                    b: b.clone(),
                    e,
                    c: self.c.clone(),
                    d: Mat::zeros(nz, nu),
                    f: Mat::zeros(nz, ne),
                }
            })
            .collect();
        PolytopicSystem::new(vertices, self.map.clone())
    }
}

/// Which exogenous channel of (7.21).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// `d → z` (reference-derivative disturbance, `γ₁`).
    D,
    /// `w → z` (driver steer input, `γ₂`).
    W,
}

/// Step 0 of docs/theory/ch7.md#design-procedure: `γ₁* = min γ₁` subject to `Q ≻ 0`, `Π₁ᵢ ⪯ 0` and
/// the Π₂ conditions.
pub fn gamma1_min(
    plant: &UncertainPlant,
    constraint: &InputConstraint,
    options: &DesignOptions,
) -> Result<f64, LpvError> {
    let mut f = Formulation::new(plant, constraint)?;
    let g1 = f.lmi.scalar("γ₁²");
    f.impose_pi1()?;
    f.impose_pi2(&g1)?;
    let wrap = |e| LpvError::from_lmi(RECIPE_STEP0, e);
    f.lmi.minimise(&g1).map_err(wrap)?;
    let sol = f.lmi.solve(&options.settings).map_err(wrap)?;
    let cert = sol.certificate();
    if !cert.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE_STEP0,
            reason: format!("LMI {:?}", cert.first_failure().map(|e| &e.name)),
        });
    }
    Ok(sol.scalar(&g1).map_err(wrap)?.sqrt())
}

/// Step 2 of docs/theory/ch7.md#design-procedure: with `γ₁` prescribed, the gains `Kᵢ` minimising
/// `γ₂` under all conditions of Theorem 7.2, certified (module docs).
pub fn input_constrained(
    plant: &UncertainPlant,
    constraint: &InputConstraint,
    gamma1: f64,
    options: &DesignOptions,
) -> Result<InputConstrainedDesign, LpvError> {
    if !(gamma1.is_finite() && gamma1 > 0.0) {
        return Err(LpvError::Parameter {
            field: "gamma1",
            value: gamma1,
            reason: "must be finite and > 0",
        });
    }
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let mut f = Formulation::new(plant, constraint)?;
    let g2 = f.lmi.scalar("γ₂²");
    f.impose_pi1()?;
    f.impose_pi2(&Expr::from(gamma1 * gamma1))?;
    f.impose_pi3(&g2)?;
    f.lmi.minimise(&g2).map_err(wrap)?;
    let sol = f.lmi.solve(&options.settings).map_err(wrap)?;

    let q = sol.value(&f.q).map_err(wrap)?;
    let u_max = constraint.u_max;
    let gains =
        f.h.iter()
            .map(|hi| {
                let k = right_divide(RECIPE, &sol.value(hi).map_err(wrap)?, &q)?;
                Ok(faer::Scale(u_max) * &k)
            })
            .collect::<Result<Vec<_>, LpvError>>()?;
    let gamma2 = sol.scalar(&g2).map_err(wrap)?.sqrt();
    let lmi = sol.certificate().clone();
    if !lmi.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("LMI {:?}", lmi.first_failure().map(|e| &e.name)),
        });
    }

    let grid_d = verify_corners(plant, Channel::D, &gains, gamma1, options.grid_points)?;
    let grid_w = verify_corners(plant, Channel::W, &gains, gamma2, options.grid_points)?;
    for (grid, what) in [(&grid_d, "d → z"), (&grid_w, "w → z")] {
        if let Some(why) = grid.failure() {
            return Err(LpvError::CertificateFailed {
                recipe: RECIPE,
                reason: format!("channel {what}: {why}"),
            });
        }
    }
    let input_peak = input_peak(plant, &gains, &q, constraint.zeta, options.grid_points)?;
    if input_peak > u_max * (1.0 + BOUND_REL_TOL) {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("input bound √(ζ K Q Kᵀ) = {input_peak} exceeds u_max = {u_max}"),
        });
    }
    Ok(InputConstrainedDesign {
        gains,
        map: plant.map.clone(),
        gamma1,
        gamma2,
        q,
        constraint: *constraint,
        lmi,
        grid_d,
        grid_w,
        input_peak,
    })
}

/// The LMI variables and data shared by the two steps.
struct Formulation<'a> {
    plant: &'a UncertainPlant,
    dims: (usize, usize, usize, usize),
    lmi: Problem,
    q: Expr,
    h: Vec<Expr>,
    /// `εₖᵢ`, `k = 1..5`, one scalar per vertex.
    eps: Vec<[Expr; 5]>,
    /// `u_max B₁†`, `u_max B̃₁`.
    b1: (Mat<f64>, Mat<f64>),
    zeta: f64,
}

impl<'a> Formulation<'a> {
    fn new(plant: &'a UncertainPlant, constraint: &InputConstraint) -> Result<Self, LpvError> {
        Formulation::build(plant, constraint, None)
    }

    /// The variables of Theorem 7.2 with `Hᵢ` a variable, or, with
    /// `gains`, fixed by the gains as `Hᵢ = Kᵢ Q / u_max` (linear in `Q`).
    fn build(
        plant: &'a UncertainPlant,
        constraint: &InputConstraint,
        gains: Option<&[Mat<f64>]>,
    ) -> Result<Self, LpvError> {
        let dims = plant.validate()?;
        for (field, v) in [("u_max", constraint.u_max), ("zeta", constraint.zeta)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(LpvError::Parameter {
                    field,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        let (nx, nu, _, _) = dims;
        let n = plant.vertices.len();
        let mut lmi = Problem::new();
        let q = lmi.symmetric("Q", nx);
        let h = match gains {
            Some(g) => g
                .iter()
                .map(|k| &(faer::Scale(1.0 / constraint.u_max) * k) * &q)
                .collect(),
            None => (0..n)
                .map(|i| lmi.full(&format!("H{}", i + 1), nu, nx))
                .collect(),
        };
        let eps = (0..n)
            .map(|i| std::array::from_fn(|k| lmi.scalar(&format!("ε{}{}", k + 1, i + 1))))
            .collect();
        lmi.positive_definite("Q ≻ 0", &q)
            .map_err(|e| LpvError::from_lmi(RECIPE, e))?;
        let s = faer::Scale(constraint.u_max);
        Ok(Formulation {
            plant,
            dims,
            lmi,
            q,
            h,
            eps,
            b1: (s * &plant.b1_nom, s * &plant.b1_unc),
            zeta: constraint.zeta,
        })
    }

    /// `Ξᵢⱼ = He(A†ⱼ Q + B₁† Hᵢ)`.
    fn xi(&self, i: usize, j: usize) -> Expr {
        (&self.plant.vertices[j].a_nom * &self.q + &self.b1.0 * &self.h[i]).he()
    }

    fn impose_pi1(&mut self) -> Result<(), LpvError> {
        let nu = self.dims.1;
        for i in 0..self.h.len() {
            let pi1 = block![
                [-Expr::identity(nu), &self.h[i]],
                [Star, self.q.scale(-1.0 / self.zeta)],
            ];
            self.lmi
                .negative_semidefinite(&format!("Π1 vertex {}", i + 1), &pi1)
                .map_err(|e| LpvError::from_lmi(RECIPE, e))?;
        }
        Ok(())
    }

    fn impose_pi2(&mut self, g1: &Expr) -> Result<(), LpvError> {
        let (nx, nu, _, nz) = self.dims;
        let n = self.h.len();
        let mut lmi = std::mem::replace(&mut self.lmi, Problem::new());
        let ident = Mat::<f64>::identity(nx, nx);
        let qct = &self.q * &self.plant.c.transpose().to_owned();
        let pi2 = |i: usize, j: usize| -> Expr {
            let (e1, e2) = (&self.eps[i][0], &self.eps[i][1]);
            let a_unc = &self.plant.vertices[j].a_unc;
            #[rustfmt::skip]
            let m = block![
                [self.xi(i, j), &ident,                    &qct,                  e1.times(&self.b1.1),            self.h[i].transpose(), e2.times(a_unc),                  &self.q],
                [Star,          -g1.times(&ident),         Zero,                  Zero,                            Zero,                  Zero,                             Zero],
                [Star,          Star,                      -Expr::identity(nz),   Zero,                            Zero,                  Zero,                             Zero],
                [Star,          Star,                      Star,                  -e1.times(&Mat::identity(nu, nu)), Zero,                Zero,                             Zero],
                [Star,          Star,                      Star,                  Star,                            -e1.times(&Mat::identity(nu, nu)), Zero,               Zero],
                [Star,          Star,                      Star,                  Star,                            Star,                  -e2.times(&ident),                Zero],
                [Star,          Star,                      Star,                  Star,                            Star,                  Star,                             -e2.times(&ident)],
            ];
            m
        };
        let r = crate::synthesis::Relaxation::Standard.impose(&mut lmi, "Π2", n, pi2);
        self.lmi = lmi;
        r.map_err(|e| LpvError::from_lmi(RECIPE, e))
    }

    fn impose_pi3(&mut self, g2: &Expr) -> Result<(), LpvError> {
        let (nx, nu, nw, nz) = self.dims;
        let n = self.h.len();
        let mut lmi = std::mem::replace(&mut self.lmi, Problem::new());
        let ident = Mat::<f64>::identity(nx, nx);
        let iw = Mat::<f64>::identity(nw, nw);
        let iu = Mat::<f64>::identity(nu, nu);
        let qct = &self.q * &self.plant.c.transpose().to_owned();
        let pi3 = |i: usize, j: usize| -> Expr {
            let [_, _, e3, e4, e5] = &self.eps[i];
            let v = &self.plant.vertices[j];
            #[rustfmt::skip]
            let m = block![
                [self.xi(i, j), &v.b2_nom,          &qct,                 e3.times(&self.b1.1), self.h[i].transpose(), e4.times(&v.a_unc), &self.q,           e5.times(&v.b2_unc), Zero],
                [Star,          -g2.times(&iw),     Zero,                 Zero,                 Zero,                  Zero,               Zero,              Zero,                &iw],
                [Star,          Star,               -Expr::identity(nz),  Zero,                 Zero,                  Zero,               Zero,              Zero,                Zero],
                [Star,          Star,               Star,                 -e3.times(&iu),       Zero,                  Zero,               Zero,              Zero,                Zero],
                [Star,          Star,               Star,                 Star,                 -e3.times(&iu),        Zero,               Zero,              Zero,                Zero],
                [Star,          Star,               Star,                 Star,                 Star,                  -e4.times(&ident),  Zero,              Zero,                Zero],
                [Star,          Star,               Star,                 Star,                 Star,                  Star,               -e4.times(&ident), Zero,                Zero],
                [Star,          Star,               Star,                 Star,                 Star,                  Star,               Star,              -e5.times(&iw),      Zero],
                [Star,          Star,               Star,                 Star,                 Star,                  Star,               Star,              Star,                -e5.times(&iw)],
            ];
            m
        };
        let r = crate::synthesis::Relaxation::Standard.impose(&mut lmi, "Π3", n, pi3);
        self.lmi = lmi;
        r.map_err(|e| LpvError::from_lmi(RECIPE, e))
    }
}

/// The corner values `nₖ ∈ {−1, 0, 1}` of the uncertainty, 27 triples.
pub fn uncertainty_corners() -> Vec<[f64; 3]> {
    let vals = [-1.0, 0.0, 1.0];
    let mut out = Vec::with_capacity(27);
    for &a in &vals {
        for &b in &vals {
            for &c in &vals {
                out.push([a, b, c]);
            }
        }
    }
    out
}

/// Frozen closed loop `(A + B K(θ), E, C, 0)` of one corner polytope at
/// weights `η`.
pub fn frozen_closed_loop(
    sys: &PolytopicSystem,
    gains: &[Mat<f64>],
    eta: &[f64],
) -> Result<StateSpace, LpvError> {
    let p = sys.at_weights(eta)?;
    let k = blend(gains, eta);
    Ok(StateSpace::new(
        &p.a + &p.b * &k,
        p.e.clone(),
        p.c.clone(),
        p.f.clone(),
    )?)
}

/// The grid verification of one channel over the 27 corner plants, merged.
fn verify_corners(
    plant: &UncertainPlant,
    channel: Channel,
    gains: &[Mat<f64>],
    bound: f64,
    points: usize,
) -> Result<GridReport, LpvError> {
    let mut merged: Option<GridReport> = None;
    for n in uncertainty_corners() {
        let sys = plant.corner(n, channel)?;
        let r = verify_on_grid(&sys, points, Some(bound), None, |eta| {
            frozen_closed_loop(&sys, gains, eta)
        })?;
        merged = Some(match merged {
            None => r,
            Some(mut m) => {
                m.worst_abscissa = m.worst_abscissa.max(r.worst_abscissa);
                m.worst_hinf = m.worst_hinf.max(r.worst_hinf);
                m.points.extend(r.points);
                m
            }
        });
    }
    merged.ok_or(LpvError::Count {
        what: "uncertainty corners",
        got: 0,
        expected: 27,
    })
}

/// `max √(ζ K(η) Q K(η)ᵀ)` (largest eigenvalue for several inputs) over
/// the grid of the map and its vertices.
fn input_peak(
    plant: &UncertainPlant,
    gains: &[Mat<f64>],
    q: &Mat<f64>,
    zeta: f64,
    points: usize,
) -> Result<f64, LpvError> {
    let n = gains.len();
    let mut etas: Vec<Vec<f64>> = plant
        .map
        .grid(points)
        .iter()
        .map(|th| plant.map.weights(th))
        .collect::<Result<_, _>>()?;
    for i in 0..n {
        etas.push((0..n).map(|k| if k == i { 1.0 } else { 0.0 }).collect());
    }
    let mut peak: f64 = 0.0;
    for eta in etas {
        let k = blend(gains, &eta);
        let m = &k * q * k.transpose();
        let lmax = m
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .map_err(|_| LpvError::GainRecovery {
                recipe: RECIPE,
                reason: "eigenvalues of K Q Kᵀ did not converge".into(),
            })?
            .into_iter()
            .fold(0.0, f64::max);
        peak = peak.max((zeta * lmax).sqrt());
    }
    Ok(peak)
}
