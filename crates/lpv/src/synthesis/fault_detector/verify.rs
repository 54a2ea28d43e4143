//! A-posteriori verification of a detector design on frozen points of the
//! model set (docs/theory/ch4.md#checks, T4.2 and T4.5): pole disks, the Lyapunov
//! function of Theorem 4.1, and a dense frequency sweep of the fault and
//! disturbance channels of the residual system.

use faer::Mat;

use super::model::{augmented, c_r, DetectorModel, FrozenPoint};
use super::DetectorDesign;
use crate::error::LpvError;
use crate::lti::StateSpace;

/// How densely the certificate is checked.
#[derive(Clone, Debug, PartialEq)]
pub struct VerificationOptions {
    /// Measured speeds `v̂x` on a uniform grid of `[v̲, v̄]`. Default 11.
    pub speeds: usize,
    /// Values of `N₁` and of `m₁` on a uniform grid of `[−1, 1]` (each). Default 3.
    pub uncertainty_levels: usize,
    /// Frequencies of the sweep on `[0, ϖ]` (uniform, band edges
    /// included). Default 801.
    pub sweep_points: usize,
}

impl Default for VerificationOptions {
    fn default() -> Self {
        VerificationOptions {
            speeds: 11,
            uncertainty_levels: 3,
            sweep_points: 801,
        }
    }
}

/// The verdict at one frozen point.
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenCheck {
    /// Where.
    pub point: FrozenPoint,
    /// `min_{|ω|≤ϖ} |G_f(jω)|` (fault → residual).
    pub min_gain_fault: f64,
    /// `max_{|ω|≤ϖ} |G_d(jω)|` (`δ_d` → residual).
    pub max_gain_disturbance: f64,
    /// Largest `|λ + ς₁| / r₁` over the plant poles (≤ 1: inside disk 1).
    pub plant_disk: f64,
    /// Largest `|λ + ς₂| / r₂` over the error poles (≤ 1: inside disk 2).
    pub error_disk: f64,
    /// `λmax(A_augᵀY + Y A_aug)` with `Y = diag(r₁/ς₁ P₁, r₂/ς₂ P₂)` (< 0).
    pub lyapunov: f64,
}

/// The verification of a design over a grid of frozen points.
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    /// One entry per frozen point.
    pub points: Vec<FrozenCheck>,
    /// Smallest `min |G_f|` over the points.
    pub worst_fault_gain: f64,
    /// Largest `max |G_d|` over the points.
    pub worst_disturbance_gain: f64,
    /// Largest disk ratios (plant, error).
    pub worst_disks: (f64, f64),
    /// Largest Lyapunov derivative eigenvalue.
    pub worst_lyapunov: f64,
}

impl Verification {
    /// `None` if `worst_fault_gain ≥ β`, `worst_disturbance_gain ≤ γ`, the
    /// poles are in their disks and the Lyapunov function decreases;
    /// otherwise the first violation (relative slack 1e-6 for the solver).
    pub fn failure(&self, beta: f64, gamma: f64) -> Option<String> {
        let tol = 1e-6;
        if self.worst_fault_gain < beta * (1.0 - tol) {
            return Some(format!(
                "min |G_f| = {:.6e} below the certified β = {beta:.6e}",
                self.worst_fault_gain
            ));
        }
        if self.worst_disturbance_gain > gamma * (1.0 + tol) {
            return Some(format!(
                "max |G_d| = {:.6e} above γ = {gamma:.6e}",
                self.worst_disturbance_gain
            ));
        }
        if self.worst_disks.0 > 1.0 + tol || self.worst_disks.1 > 1.0 + tol {
            return Some(format!(
                "poles outside their disks: ratios {:?}",
                self.worst_disks
            ));
        }
        if self.worst_lyapunov.is_nan() || self.worst_lyapunov >= 0.0 {
            return Some(format!(
                "Lyapunov function of Thm 4.1 not decreasing: λmax = {:.3e}",
                self.worst_lyapunov
            ));
        }
        None
    }
}

/// Uniform grid of `n ≥ 2` points on `[lo, hi]` (a single midpoint for `n = 1`).
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![0.5 * (lo + hi)],
        _ => (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// The fault (`G_f`) and disturbance (`G_d`) channels of the frozen
/// residual system at `point`, with the design's online gain `L(α̂)`.
pub fn residual_channels(
    model: &DetectorModel,
    design: &DetectorDesign,
    point: &FrozenPoint,
) -> Result<(StateSpace, StateSpace), LpvError> {
    channels_with_gain(model, &design.gain(point.vx_hat)?, point)
}

/// [`residual_channels`] from a design's data alone: the vertex matrices
/// `G₂ⱼ` and `L̃ⱼ` of the online gain `L(α̂) = G₂(α̂)⁻¹ L̃(α̂)` (4.32).
pub fn residual_channels_of(
    model: &DetectorModel,
    g2: &[Mat<f64>],
    l_tilde: &[Mat<f64>],
    point: &FrozenPoint,
) -> Result<(StateSpace, StateSpace), LpvError> {
    let alpha = model.weights(point.vx_hat)?;
    if g2.len() != alpha.len() || l_tilde.len() != alpha.len() {
        return Err(LpvError::Count {
            what: "vertex matrices G₂ and L̃ of the detector",
            got: g2.len().min(l_tilde.len()),
            expected: alpha.len(),
        });
    }
    let g = crate::polytope::blend(g2, &alpha);
    let l = crate::polytope::blend(l_tilde, &alpha);
    let l = crate::synthesis::left_divide(super::RECIPE, &g, &l)?;
    channels_with_gain(model, &l, point)
}

fn channels_with_gain(
    model: &DetectorModel,
    l: &Mat<f64>,
    point: &FrozenPoint,
) -> Result<(StateSpace, StateSpace), LpvError> {
    let (ap, bp) = model.uncertain_plant(point)?;
    let (an, bn) = model.nominal(point.vx_hat)?;
    let (a, bd, bf) = augmented(&ap, &bp, &an, &bn, l);
    let d = Mat::zeros(1, 1);
    Ok((
        StateSpace::new(a.clone(), bf, c_r(), d.clone())?,
        StateSpace::new(a, bd, c_r(), d)?,
    ))
}

/// `min` and `max` of `|G(jω)|` over the uniform grid of `[0, ϖ]`.
pub fn band_extremes(g: &StateSpace, band: f64, points: usize) -> Result<(f64, f64), LpvError> {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for w in linspace(0.0, band, points.max(2)) {
        let s = g.sigma(w)?;
        let v = s.first().copied().unwrap_or(0.0);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    Ok((lo, hi))
}

fn disk_ratio(a: &Mat<f64>, centre: f64, radius: f64) -> Result<f64, LpvError> {
    let ev = a.eigenvalues().map_err(|_| {
        LpvError::Lti(crate::lti::LtiError::NoConvergence {
            what: "eigenvalues of a frozen detector matrix",
        })
    })?;
    Ok(ev
        .iter()
        .map(|l| ((l.re + centre).powi(2) + l.im * l.im).sqrt() / radius)
        .fold(0.0, f64::max))
}

/// Checks the design at one frozen point.
pub fn check_point(
    model: &DetectorModel,
    design: &DetectorDesign,
    point: &FrozenPoint,
    sweep_points: usize,
) -> Result<FrozenCheck, LpvError> {
    let (gf, gd) = residual_channels(model, design, point)?;
    let (min_f, _) = band_extremes(&gf, design.band, sweep_points)?;
    let (_, max_d) = band_extremes(&gd, design.band, sweep_points)?;
    let (ap, _) = model.uncertain_plant(point)?;
    let (an, _) = model.nominal(point.vx_hat)?;
    let l = design.gain(point.vx_hat)?;
    let ae = &an - &l * super::model::c_y();
    let [s1, r1, s2, r2] = design.disks;
    let plant_disk = disk_ratio(&ap, s1, r1)?;
    let error_disk = disk_ratio(&ae, s2, r2)?;
    let a = gf.a();
    let mut y = Mat::<f64>::zeros(4, 4);
    for i in 0..2 {
        for j in 0..2 {
            y[(i, j)] = r1 / s1 * design.p1[(i, j)];
            y[(i + 2, j + 2)] = r2 / s2 * design.p2[(i, j)];
        }
    }
    let lyap = a.transpose() * &y + &y * a;
    let lyapunov = lyap
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map_err(|_| {
            LpvError::Lti(crate::lti::LtiError::NoConvergence {
                what: "eigenvalues of the Lyapunov derivative",
            })
        })?
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(FrozenCheck {
        point: *point,
        min_gain_fault: min_f,
        max_gain_disturbance: max_d,
        plant_disk,
        error_disk,
        lyapunov,
    })
}

/// Checks the design on the grid of `options`.
pub fn verify(
    model: &DetectorModel,
    design: &DetectorDesign,
    options: &VerificationOptions,
) -> Result<Verification, LpvError> {
    let mut points = Vec::new();
    for vx_hat in linspace(model.v_min, model.v_max, options.speeds) {
        for n1 in linspace(-1.0, 1.0, options.uncertainty_levels) {
            for m1 in linspace(-1.0, 1.0, options.uncertainty_levels) {
                let p = FrozenPoint { vx_hat, n1, m1 };
                points.push(check_point(model, design, &p, options.sweep_points)?);
            }
        }
    }
    let fold = |f: fn(&FrozenCheck) -> f64, init: f64, op: fn(f64, f64) -> f64| {
        points.iter().map(f).fold(init, op)
    };
    Ok(Verification {
        worst_fault_gain: fold(|c| c.min_gain_fault, f64::INFINITY, f64::min),
        worst_disturbance_gain: fold(|c| c.max_gain_disturbance, 0.0, f64::max),
        worst_disks: (
            fold(|c| c.plant_disk, 0.0, f64::max),
            fold(|c| c.error_disk, 0.0, f64::max),
        ),
        worst_lyapunov: fold(|c| c.lyapunov, f64::NEG_INFINITY, f64::max),
        points,
    })
}
