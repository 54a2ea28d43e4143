//! Closed-form longitudinal-force allocation of a four-wheel-independently
//! actuated vehicle — chapter 7, (7.40)–(7.50); docs/theory/ch7.md#allocation.
//!
//! Wheels are indexed FL, FR, RL, RR (`i = 1..4`, `(−1)ⁱ`: left `−`,
//! right `+`).  Given the driver's total force `F_D` and the yaw moment
//! `M_z` of the higher level, the forces `F_x ∈ ℝ⁴` minimise (7.44)
//!
//! ```text
//!   J = ½ [ F_xᵀ W† F_x + (F_x − c F_D)ᵀ W* (F_x − c F_D) + (B F_x − u†)ᵀ R (B F_x − u†) ],
//!   B = ⎡  1    1    1    1  ⎤ ,   u† = \[F_D, M_z\]ᵀ,   R = diag(r₁, r₂),
//!       ⎣ −l_s  l_s −l_s  l_s ⎦
//! ```
//!
//! whose unique minimiser is (7.48), corrected (docs/theory/ch7.md#minimiser):
//! `F_x⁰ = M⁻¹ (Bᵀ R u† + W* c F_D)`, `M = W† + W* + Bᵀ R B ≻ 0` (because
//! `W† ≻ 0`; `BᵀRB` alone has rank 2, contrary to the book's claim),
//! solved by a 4 × 4 Cholesky factorisation.
//!
//! * [`load_fractions`]: `cᵢ = F_zᵢ/Σ F_z` from (7.42), corrected (rear
//!   rows with `l_f`, lateral transfer `m h a_y lᵣ/(2 l_s l)` per front
//!   wheel), clamped at 0 and renormalised (A7-12).
//! * [`slip_circle_margin`], [`slip_weight`]: (7.49)–(7.50),
//!   `ψᵢ = √(1 − β̄ᵢ²) − |s̄ᵢ|` floored at `ψ_min`, `w†ᵢ = w₀/ψᵢᵏ`
//!   (`κ` a positive integer here, the default 2 of A7-13).
//! * [`Allocator::step`]: the per-step algorithm of docs/theory/ch7.md#slip-circle.
//!
//! **Force bounds (addition, not in the book).** (7.48) must return
//! `Σ F_x ≈ F_D`; when every tyre is near its limit the slip-circle
//! weights have nowhere to move force and the wheels are driven past the
//! peak slip.  [`feasible_demand`] first limits `(F_D, M_z)` to what
//! per-wheel bounds `lo ≤ F_x ≤ hi` can deliver, the yaw moment first
//! (stability before the driver's deceleration), the total force with
//! what is left; [`allocate_bounded`] is then the exact minimiser of
//! (7.44) on the box (strictly convex QP, solved by enumerating the
//! 3⁴ = 81 faces of the box: on each face the minimiser is a 4 × 4
//! Cholesky solve, and the global minimiser is the feasible face
//! minimiser of least cost).  [`Allocator::step_bounded`] chains both.
//! Without active bounds the result equals (7.48).

use crate::error::RtError;
use crate::real::Real;

/// Geometry and weights of the allocation (defaults: A7-13, A7-14 of
/// docs/theory/ch7.md#assumptions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationParams<R: Real> {
    /// Half track `l_s` \[m\].
    pub ls: R,
    /// CG to front axle \[m\].
    pub lf: R,
    /// CG to rear axle \[m\].
    pub lr: R,
    /// CG height \[m\].
    pub h_cg: R,
    /// Gravity \[m/s²\].
    pub g: R,
    /// `r₁` (total-force error weight).
    pub r1: R,
    /// `r₂` (yaw-moment error weight; A7-13: `1/l_s²`).
    pub r2: R,
    /// `wᵢ*` (load-proportionality weight, all wheels).
    pub w_star: R,
    /// `w₀` (base slip-circle weight).
    pub w0: R,
    /// `κ` (shape exponent, a positive integer).
    pub kappa: u32,
    /// `ψ_min` (floor of the slip-circle margin).
    pub psi_min: R,
    /// `sᵢ^peak` per wheel (slip ratio of maximum `F_x`).
    pub s_peak: [R; 4],
    /// `βᵢ^peak` per wheel (slip angle of maximum `F_y`) \[rad\].
    pub beta_peak: [R; 4],
}

impl<R: Real> AllocationParams<R> {
    /// The defaults of A7-13/A7-14 for the given geometry and peak slips.
    pub fn new(ls: R, lf: R, lr: R, h_cg: R, s_peak: [R; 4], beta_peak: [R; 4]) -> Self {
        AllocationParams {
            ls,
            lf,
            lr,
            h_cg,
            g: R::from_f64(9.81),
            r1: R::ONE,
            r2: R::ONE / (ls * ls),
            w_star: R::from_f64(0.1),
            w0: R::from_f64(0.01),
            kappa: 2,
            psi_min: R::from_f64(0.05),
            s_peak,
            beta_peak,
        }
    }

    /// Checks positivity and finiteness of every field.
    pub fn validate(&self) -> Result<(), RtError> {
        let pos = [
            self.ls,
            self.lf,
            self.lr,
            self.g,
            self.r1,
            self.r2,
            self.w0,
            self.psi_min,
        ];
        let nonneg = [self.h_cg, self.w_star];
        let ok_pos = pos.iter().all(|&x| x.is_finite() && x > R::ZERO);
        let ok_nonneg = nonneg.iter().all(|&x| x.is_finite() && x >= R::ZERO);
        let ok_peaks = self
            .s_peak
            .iter()
            .chain(self.beta_peak.iter())
            .all(|&x| x.is_finite() && x > R::ZERO);
        if ok_pos && ok_nonneg && ok_peaks && self.kappa > 0 && self.psi_min <= R::ONE {
            Ok(())
        } else {
            Err(RtError::InvalidData)
        }
    }
}

/// `cᵢ = F_zᵢ/Σ F_z` (7.42)–(7.43), corrected, from the body
/// accelerations `a_x`, `a_y` \[m/s²\]; independent of the mass.  Negative
/// fractions (a lifted wheel) are clamped at 0 and the rest renormalised.
pub fn load_fractions<R: Real>(p: &AllocationParams<R>, ax: R, ay: R) -> Result<[R; 4], RtError> {
    if !(ax.is_finite() && ay.is_finite()) {
        return Err(RtError::NonFinite);
    }
    let two = R::from_f64(2.0);
    let l = p.lf + p.lr;
    let long = p.h_cg * ax / (two * l * p.g);
    let lat_f = p.h_cg * ay * p.lr / (two * p.ls * l * p.g);
    let lat_r = p.h_cg * ay * p.lf / (two * p.ls * l * p.g);
    let sf = p.lr / (two * l);
    let sr = p.lf / (two * l);
    let mut c = [
        sf - long - lat_f,
        sf - long + lat_f,
        sr + long - lat_r,
        sr + long + lat_r,
    ];
    let mut sum = R::ZERO;
    for ci in c.iter_mut() {
        if *ci < R::ZERO {
            *ci = R::ZERO;
        }
        sum += *ci;
    }
    // `sum` is NaN-free here (finite inputs), so `<=` is the negation of `>`.
    if sum <= R::ZERO {
        return Err(RtError::Overflow);
    }
    for ci in c.iter_mut() {
        *ci = *ci / sum;
    }
    Ok(c)
}

/// `ψ = √max(0, 1 − (β/β^peak)²) − |s/s^peak|`, floored at `psi_min`
/// (7.50): the distance of the normalised slip ratio to the slip circle
/// at the current slip angle.
pub fn slip_circle_margin<R: Real>(s: R, beta: R, s_peak: R, beta_peak: R, psi_min: R) -> R {
    let sb = s / s_peak;
    let bb = beta / beta_peak;
    let rad = R::ONE - bb * bb;
    let root = if rad > R::ZERO { rad.sqrt() } else { R::ZERO };
    let psi = root - sb.abs();
    if psi > psi_min {
        psi
    } else {
        psi_min
    }
}

/// `w† = w₀/ψᵏ` (7.49).
pub fn slip_weight<R: Real>(psi: R, w0: R, kappa: u32) -> R {
    let mut den = R::ONE;
    for _ in 0..kappa {
        den *= psi;
    }
    w0 / den
}

/// `F_x⁰ = M⁻¹ (Bᵀ R u† + W* c F_D)` (7.48) for given load fractions `c`
/// and slip weights `w_dag`; a 4 × 4 Cholesky solve.
pub fn allocate<R: Real>(
    p: &AllocationParams<R>,
    f_d: R,
    m_z: R,
    c: &[R; 4],
    w_dag: &[R; 4],
) -> Result<[R; 4], RtError> {
    let finite = f_d.is_finite()
        && m_z.is_finite()
        && c.iter().all(|x| x.is_finite())
        && w_dag.iter().all(|x| x.is_finite());
    if !finite {
        return Err(RtError::NonFinite);
    }
    let b2 = [-p.ls, p.ls, -p.ls, p.ls];
    let mut m = [[R::ZERO; 4]; 4];
    let mut rhs = [R::ZERO; 4];
    for k in 0..4 {
        for l in 0..4 {
            m[k][l] = p.r1 + p.r2 * b2[k] * b2[l];
        }
        m[k][k] += w_dag[k] + p.w_star;
        rhs[k] = p.r1 * f_d + p.r2 * b2[k] * m_z + p.w_star * c[k] * f_d;
    }
    cholesky_solve(&mut m, &mut rhs)?;
    if rhs.iter().all(|x| x.is_finite()) {
        Ok(rhs)
    } else {
        Err(RtError::Overflow)
    }
}

/// In-place `M x = b` for a symmetric positive definite 4 × 4 `M`
/// (`M = L Lᵀ`, forward and back substitution); `b` becomes `x`.
fn cholesky_solve<R: Real>(m: &mut [[R; 4]; 4], b: &mut [R; 4]) -> Result<(), RtError> {
    let scale =
        m.iter()
            .flat_map(|row| row.iter())
            .fold(R::ZERO, |a, &x| if x.abs() > a { x.abs() } else { a });
    for j in 0..4 {
        let mut d = m[j][j];
        for k in 0..j {
            d -= m[j][k] * m[j][k];
        }
        if d.partial_cmp(&(R::from_f64(16.0) * R::EPSILON * scale))
            != Some(core::cmp::Ordering::Greater)
        {
            return Err(RtError::Singular);
        }
        let ljj = d.sqrt();
        m[j][j] = ljj;
        for i in j + 1..4 {
            let mut s = m[i][j];
            for k in 0..j {
                s -= m[i][k] * m[j][k];
            }
            m[i][j] = s / ljj;
        }
    }
    for i in 0..4 {
        let mut s = b[i];
        for k in 0..i {
            s -= m[i][k] * b[k];
        }
        b[i] = s / m[i][i];
    }
    for i in (0..4).rev() {
        let mut s = b[i];
        for k in i + 1..4 {
            s -= m[k][i] * b[k];
        }
        b[i] = s / m[i][i];
    }
    Ok(())
}

/// `(F_D', M_z')`: the demands limited to what the box `lo ≤ F_x ≤ hi`
/// can deliver exactly (ignoring the weights).  With `d = M_z/l_s`, left
/// and right sums `S_L = F_x1 + F_x3`, `S_R = F_x2 + F_x4`:
/// `d' = clamp(d, lo_R − hi_L, hi_R − lo_L)` first, then
/// `F_D' = clamp(F_D, max(2 lo_R − d', 2 lo_L + d'), min(2 hi_R − d', 2 hi_L + d'))`
/// (the interval is non-empty because `d'` is feasible).  Errors on
/// non-finite data or `lo > hi`.
pub fn feasible_demand<R: Real>(
    p: &AllocationParams<R>,
    f_d: R,
    m_z: R,
    lo: &[R; 4],
    hi: &[R; 4],
) -> Result<(R, R), RtError> {
    check_bounds(lo, hi)?;
    if !(f_d.is_finite() && m_z.is_finite()) {
        return Err(RtError::NonFinite);
    }
    let two = R::from_f64(2.0);
    let (lo_l, hi_l) = (lo[0] + lo[2], hi[0] + hi[2]);
    let (lo_r, hi_r) = (lo[1] + lo[3], hi[1] + hi[3]);
    let d = (m_z / p.ls).clip(lo_r - hi_l, hi_r - lo_l);
    let a = two * lo_r - d;
    let b = two * lo_l + d;
    let f_lo = if a > b { a } else { b };
    let a = two * hi_r - d;
    let b = two * hi_l + d;
    let f_hi = if a < b { a } else { b };
    let f = if f_d < f_lo {
        f_lo
    } else if f_d > f_hi {
        f_hi
    } else {
        f_d
    };
    Ok((f, d * p.ls))
}

fn check_bounds<R: Real>(lo: &[R; 4], hi: &[R; 4]) -> Result<(), RtError> {
    if !lo.iter().chain(hi.iter()).all(|x| x.is_finite()) {
        return Err(RtError::NonFinite);
    }
    if (0..4).any(|i| lo[i] > hi[i]) {
        return Err(RtError::InvalidData);
    }
    Ok(())
}

/// The minimiser of (7.44) subject to `lo ≤ F_x ≤ hi` (module docs):
/// equals [`allocate`] when that is inside the box.
pub fn allocate_bounded<R: Real>(
    p: &AllocationParams<R>,
    f_d: R,
    m_z: R,
    c: &[R; 4],
    w_dag: &[R; 4],
    lo: &[R; 4],
    hi: &[R; 4],
) -> Result<[R; 4], RtError> {
    check_bounds(lo, hi)?;
    let free = allocate(p, f_d, m_z, c, w_dag)?;
    if (0..4).all(|i| free[i] >= lo[i] && free[i] <= hi[i]) {
        return Ok(free);
    }
    // J(F) = ½ Fᵀ M F − bᵀ F (+ const), the same M, b as (7.48).
    let b2 = [-p.ls, p.ls, -p.ls, p.ls];
    let mut m = [[R::ZERO; 4]; 4];
    let mut b = [R::ZERO; 4];
    for k in 0..4 {
        for l in 0..4 {
            m[k][l] = p.r1 + p.r2 * b2[k] * b2[l];
        }
        m[k][k] += w_dag[k] + p.w_star;
        b[k] = p.r1 * f_d + p.r2 * b2[k] * m_z + p.w_star * c[k] * f_d;
    }
    let cost = |x: &[R; 4]| {
        let mut j = R::ZERO;
        for k in 0..4 {
            let mut mx = R::ZERO;
            for l in 0..4 {
                mx += m[k][l] * x[l];
            }
            j += R::from_f64(0.5) * x[k] * mx - b[k] * x[k];
        }
        j
    };
    let mut best: Option<([R; 4], R)> = None;
    for pattern in 0..81u32 {
        // state of wheel k: 0 free, 1 at lo, 2 at hi
        let mut code = pattern;
        let mut state = [0u32; 4];
        for s in state.iter_mut() {
            *s = code % 3;
            code /= 3;
        }
        let mut fixed = [R::ZERO; 4];
        for k in 0..4 {
            fixed[k] = match state[k] {
                1 => lo[k],
                2 => hi[k],
                _ => R::ZERO,
            };
        }
        // Reduced system with identity rows for the fixed wheels.
        let mut a = [[R::ZERO; 4]; 4];
        let mut rhs = [R::ZERO; 4];
        for k in 0..4 {
            if state[k] == 0 {
                rhs[k] = b[k];
                for l in 0..4 {
                    if state[l] == 0 {
                        a[k][l] = m[k][l];
                    } else {
                        rhs[k] -= m[k][l] * fixed[l];
                    }
                }
            } else {
                a[k][k] = R::ONE;
                rhs[k] = fixed[k];
            }
        }
        cholesky_solve(&mut a, &mut rhs)?;
        let x = rhs;
        let scale = lo
            .iter()
            .chain(hi.iter())
            .fold(R::ONE, |a, &v| if v.abs() > a { v.abs() } else { a });
        let tol = R::from_f64(1e3) * R::EPSILON * scale;
        let inside = (0..4).all(|k| x[k] >= lo[k] - tol && x[k] <= hi[k] + tol);
        if !inside {
            continue;
        }
        let xc: [R; 4] = core::array::from_fn(|k| x[k].clip(lo[k], hi[k]));
        let j = cost(&xc);
        match best {
            Some((_, jb)) if jb <= j => {}
            _ => best = Some((xc, j)),
        }
    }
    match best {
        Some((x, _)) if x.iter().all(|v| v.is_finite()) => Ok(x),
        Some(_) => Err(RtError::Overflow),
        // the all-fixed vertices are always inside the box
        None => Err(RtError::Singular),
    }
}

/// One bounded allocation step: the limited demands and the allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundedAllocation<R: Real> {
    /// Loads, margins, weights and the forces (on the box).
    pub alloc: Allocation<R>,
    /// `F_D'` actually allocated \[N\].
    pub f_d: R,
    /// `M_z'` actually allocated \[N·m\].
    pub m_z: R,
}

/// Everything one allocation step computed (for logging).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation<R: Real> {
    /// `F_x⁰` \[N\].
    pub fx0: [R; 4],
    /// Load fractions `c`.
    pub c: [R; 4],
    /// Slip-circle margins `ψ`.
    pub psi: [R; 4],
    /// Slip weights `w†`.
    pub w_dag: [R; 4],
}

/// The per-step algorithm of docs/theory/ch7.md#slip-circle (validated parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocator<R: Real> {
    params: AllocationParams<R>,
}

impl<R: Real> Allocator<R> {
    /// Validates the parameters.
    pub fn new(params: AllocationParams<R>) -> Result<Self, RtError> {
        params.validate()?;
        Ok(Allocator { params })
    }

    /// The parameters.
    pub fn params(&self) -> &AllocationParams<R> {
        &self.params
    }

    /// Loads from `(a_x, a_y)`, weights from the slips `(sᵢ, βᵢ)`, then (7.48).
    pub fn step(
        &self,
        f_d: R,
        m_z: R,
        ax: R,
        ay: R,
        slip: &[R; 4],
        beta: &[R; 4],
    ) -> Result<Allocation<R>, RtError> {
        let p = &self.params;
        if !(slip.iter().chain(beta.iter()).all(|x| x.is_finite())) {
            return Err(RtError::NonFinite);
        }
        let c = load_fractions(p, ax, ay)?;
        let mut psi = [R::ZERO; 4];
        let mut w_dag = [R::ZERO; 4];
        for i in 0..4 {
            psi[i] = slip_circle_margin(slip[i], beta[i], p.s_peak[i], p.beta_peak[i], p.psi_min);
            w_dag[i] = slip_weight(psi[i], p.w0, p.kappa);
        }
        let fx0 = allocate(p, f_d, m_z, &c, &w_dag)?;
        Ok(Allocation { fx0, c, psi, w_dag })
    }

    /// [`Allocator::step`] with per-wheel force bounds `lo ≤ F_x ≤ hi`
    /// \[N\]: [`feasible_demand`], then [`allocate_bounded`].
    #[allow(clippy::too_many_arguments)]
    pub fn step_bounded(
        &self,
        f_d: R,
        m_z: R,
        ax: R,
        ay: R,
        slip: &[R; 4],
        beta: &[R; 4],
        lo: &[R; 4],
        hi: &[R; 4],
    ) -> Result<BoundedAllocation<R>, RtError> {
        let p = &self.params;
        let (f_d, m_z) = feasible_demand(p, f_d, m_z, lo, hi)?;
        let a = self.step(f_d, m_z, ax, ay, slip, beta)?;
        let fx0 = allocate_bounded(p, f_d, m_z, &a.c, &a.w_dag, lo, hi)?;
        Ok(BoundedAllocation {
            alloc: Allocation { fx0, ..a },
            f_d,
            m_z,
        })
    }
}

#[cfg(test)]
mod tests;
