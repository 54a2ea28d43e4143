//! Pacejka Magic Formula tyre with combined slip, road-friction scaling and the
//! brush-model aligning moment (docs/theory/simulator.md#tyre).
//!
//! Pure slip (docs/theory/simulator.md#magic-formula), with `MF(x; B, C, D, E) = D sin(C atan(Bx −
//! E(Bx − atan Bx)))`:
//!
//! * `Fx0 = MF(κ; Bx, Cx, Dx, Ex)`, `Dx = λμ pDx1 Fz`, `Kx = λK pKx1 Fz`, `Bx = Kx/(Cx Dx)`;
//! * `Fy0 = MF(α; By, Cy, Dy, Ey)`, `Dy = λμ pDy1 Fz`, `Ky = λK cKy Fz`, `By = Ky/(Cy Dy)`.
//!
//! The slope at the origin is `B·C·D = K`, linear in the load, so lateral load
//! transfer leaves the axle cornering stiffness unchanged and the linear regime
//! equals the bicycle model with `C = 2 cKy Fz0` per axle.
//!
//! Combined slip (docs/theory/simulator.md#combined-slip) uses the MF 5.2 weighting functions
//! `Gxα = cos(Cxα atan(Bxα α − Exα(Bxα α − atan Bxα α)))`, `Bxα = rBx1 cos(atan(rBx2 κ))`
//! and the same for `Gyκ`.  Deviation from plain MF 5.2, on purpose: under the
//! stiffness-preserving μ scaling the weights are evaluated at the slips
//! divided by `λμ/λK`, so the combined map at μ is the μref map compressed in
//! slip (otherwise the resultant leaves the friction ellipse by 32 % at
//! μ = 0.2). At μ = μref this is exactly MF 5.2. The option [`CombinedSlip::FrictionEllipse`] instead
//! scales both pure-slip forces back onto the ellipse `(Fx/Dx)² + (Fy/Dy)² = 1`.
//!
//! Road friction (docs/theory/simulator.md#road-friction): `λμ = μ/μref` scales the peak only; `λK
//! = λμ^q`
//! with `q = 0` (standard MF convention, stiffness unchanged) by default.
//!
//! Coefficients: the PC-ADAMS passenger-car set as published in the CommonRoad
//! vehicle-models package (docs/theory/simulator.md#tyre-coefficients), symmetric variant (no
//! camber or shifts).

use crate::error::{check_nonneg, check_positive, check_range, VehicleError};
use crate::fastmath;

/// How the longitudinal and lateral forces share the friction budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum CombinedSlip {
    /// MF 5.2 cosine weighting functions `Gxα`, `Gyκ` (default, R-10).
    MagicFormula,
    /// Pure-slip forces scaled back onto the friction ellipse when outside it.
    FrictionEllipse,
}

/// Magic Formula coefficients of one tyre (dimensionless unless stated).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreParams {
    /// Longitudinal shape factor `pCx1`.
    pub pcx1: f64,
    /// Longitudinal peak factor `pDx1` (friction coefficient at `μ = μref`).
    pub pdx1: f64,
    /// Longitudinal curvature factor `pEx1` (≤ 1).
    pub pex1: f64,
    /// Longitudinal slip stiffness per unit load `pKx1` [1/unit slip].
    pub pkx1: f64,
    /// Lateral shape factor `pCy1`.
    pub pcy1: f64,
    /// Lateral peak factor `pDy1`.
    pub pdy1: f64,
    /// Lateral curvature factor `pEy1` (≤ 1).
    pub pey1: f64,
    /// Cornering stiffness per unit load `cKy = |pKy1|` [1/rad].
    pub cky: f64,
    /// Combined-slip coefficients `rBx1, rBx2, rCx1, rEx1`.
    pub rbx1: f64,
    /// See [`TyreParams::rbx1`].
    pub rbx2: f64,
    /// See [`TyreParams::rbx1`].
    pub rcx1: f64,
    /// See [`TyreParams::rbx1`].
    pub rex1: f64,
    /// Combined-slip coefficients `rBy1, rBy2, rCy1, rEy1`.
    pub rby1: f64,
    /// See [`TyreParams::rby1`].
    pub rby2: f64,
    /// See [`TyreParams::rby1`].
    pub rcy1: f64,
    /// See [`TyreParams::rby1`].
    pub rey1: f64,
    /// Reference friction `μref` of the coefficient set.
    pub mu_ref: f64,
    /// Exponent `q` of the stiffness scaling `λK = λμ^q` (0 or 1).
    pub stiffness_mu_exponent: f64,
    /// Longitudinal relaxation length `σκ` `[m]` (AS-05: 0.10).
    pub sigma_kappa: f64,
    /// Lateral relaxation length `σα` `[m]` (AS-05: 0.30).
    pub sigma_alpha: f64,
    /// Half contact length `a` of the brush aligning-moment model `[m]` (AS-08: 0.07).
    pub half_contact_length: f64,
    /// Combined-slip model.
    pub combined: CombinedSlip,
    /// Load-sensitive cornering stiffness (MF 5.2 form, docs/theory/simulator.md#ky-load);
    /// absent (the default): `Ky = cKy Fz`, linear in the load.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ky_load: Option<KyLoadSensitivity>,
}

/// MF 5.2 load dependence of the cornering stiffness,
/// `Ky = pKy1 Fz0 sin(2 atan(Fz/(pKy2 Fz0)))`: maximal, `pKy1 Fz0`, at
/// `Fz = pKy2 Fz0`, and saturating in between (docs/theory/simulator.md#ky-load).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KyLoadSensitivity {
    /// `|pKy1|`: peak cornering stiffness per unit nominal load `[1/rad]`.
    pub pky1: f64,
    /// `pKy2`: load of the peak stiffness in units of `Fz0`.
    pub pky2: f64,
    /// Nominal load `Fz0` `[N]`.
    pub fz0: f64,
}

impl KyLoadSensitivity {
    /// `Ky(Fz)` [N/rad] at `λK = 1`.
    #[inline]
    pub fn ky(&self, fz: f64) -> f64 {
        self.pky1 * self.fz0 * (2.0 * (fz / (self.pky2 * self.fz0)).atan()).sin()
    }
}

/// Normal load below which a wheel is considered lifted `[N]`.
pub const FZ_MIN: f64 = 10.0;

/// Forces and moment of one tyre in the wheel frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TyreForces {
    /// Longitudinal force `[N]`, positive driving.
    pub fx: f64,
    /// Lateral force `[N]`, positive to the left.
    pub fy: f64,
    /// Aligning moment about the wheel's vertical axis [N·m] (restoring).
    pub mal: f64,
    /// Peak longitudinal force `Dx` `[N]`.
    pub dx: f64,
    /// Peak lateral force `Dy` `[N]`.
    pub dy: f64,
}

/// `MF(x; B, C, D, E) = D sin(C atan(Bx − E(Bx − atan Bx)))`.
#[inline]
pub fn magic_formula(x: f64, b: f64, c: f64, d: f64, e: f64) -> f64 {
    let bx = b * x;
    d * (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

impl TyreParams {
    /// The PC-ADAMS passenger-car set, symmetric variant, with `pDx1 = pDy1 = μref = 1`
    /// (book presets, docs/theory/simulator.md#tyre-coefficients) and the given cornering stiffness
    /// per unit load `cky` [1/rad].
    pub fn pc_adams_book(cky: f64) -> Self {
        Self {
            pcx1: 1.6411,
            pdx1: 1.0,
            pex1: 0.46403,
            pkx1: 22.303,
            pcy1: 1.3507,
            pdy1: 1.0,
            pey1: -0.0074722,
            cky,
            rbx1: 13.276,
            rbx2: -13.778,
            rcx1: 1.2568,
            rex1: 0.65225,
            rby1: 7.1433,
            rby2: 9.1916,
            rcy1: 1.0719,
            rey1: -0.27572,
            mu_ref: 1.0,
            stiffness_mu_exponent: 0.0,
            sigma_kappa: 0.10,
            sigma_alpha: 0.30,
            half_contact_length: 0.07,
            combined: CombinedSlip::MagicFormula,
            ky_load: None,
        }
    }

    /// The unmodified PC-ADAMS set (`pDx1 = 1.1739`, `pDy1 = 1.0489`, `cKy = 21.92`),
    /// as used by the CommonRoad-compatibility preset.
    pub fn pc_adams() -> Self {
        Self {
            pdx1: 1.1739,
            pdy1: 1.0489,
            ..Self::pc_adams_book(21.92)
        }
    }

    /// Checks every coefficient; `prefix` names the tyre in the error (e.g. `tyre_front`).
    pub fn validate(&self, prefix: &str) -> Result<(), VehicleError> {
        let f = |name: &str| format!("{prefix}.{name}");
        for (name, v) in [
            ("pcx1", self.pcx1),
            ("pdx1", self.pdx1),
            ("pkx1", self.pkx1),
            ("pcy1", self.pcy1),
            ("pdy1", self.pdy1),
            ("cky", self.cky),
            ("mu_ref", self.mu_ref),
            ("sigma_kappa", self.sigma_kappa),
            ("sigma_alpha", self.sigma_alpha),
            ("half_contact_length", self.half_contact_length),
        ] {
            check_positive(&f(name), v)?;
        }
        for (name, v) in [("pex1", self.pex1), ("pey1", self.pey1)] {
            check_range(
                &f(name),
                v,
                f64::MIN,
                1.0,
                "curvature factor E must be <= 1",
            )?;
        }
        for (name, v) in [
            ("rbx1", self.rbx1),
            ("rbx2", self.rbx2),
            ("rcx1", self.rcx1),
            ("rex1", self.rex1),
            ("rby1", self.rby1),
            ("rby2", self.rby2),
            ("rcy1", self.rcy1),
            ("rey1", self.rey1),
        ] {
            check_range(&f(name), v, f64::MIN, f64::MAX, "must be finite")?;
        }
        check_nonneg(&f("stiffness_mu_exponent"), self.stiffness_mu_exponent)?;
        if let Some(k) = &self.ky_load {
            check_positive(&f("ky_load.pky1"), k.pky1)?;
            check_positive(&f("ky_load.pky2"), k.pky2)?;
            check_positive(&f("ky_load.fz0"), k.fz0)?;
        }
        Ok(())
    }

    /// Longitudinal slip stiffness `Kx = λK pKx1 Fz` [N per unit slip].
    #[inline(always)]
    pub fn kx(&self, fz: f64, mu: f64) -> f64 {
        self.lambda_k(mu) * self.pkx1 * fz
    }

    /// Cornering stiffness `Ky = λK cKy Fz` [N/rad], or `λK pKy1 Fz0 sin(2
    /// atan(Fz/(pKy2 Fz0)))` with [`TyreParams::ky_load`].
    #[inline(always)]
    pub fn ky(&self, fz: f64, mu: f64) -> f64 {
        self.lambda_k(mu) * self.cky * fz * self.ky_scale(fz)
    }

    /// `Ky(Fz)/(cKy Fz)`: 1 without load sensitivity (or below `FZ_MIN`).
    #[inline(always)]
    pub fn ky_scale(&self, fz: f64) -> f64 {
        match &self.ky_load {
            Some(k) if fz >= FZ_MIN => k.ky(fz) / (self.cky * fz),
            _ => 1.0,
        }
    }

    #[inline(always)]
    fn lambda_k(&self, mu: f64) -> f64 {
        if self.stiffness_mu_exponent == 0.0 {
            1.0
        } else {
            (mu / self.mu_ref).powf(self.stiffness_mu_exponent)
        }
    }

    /// Pure longitudinal force `Fx0(κ)` `[N]` at load `fz` `[N]` and road friction `mu`.
    pub fn fx_pure(&self, kappa: f64, fz: f64, mu: f64) -> f64 {
        let dx = mu / self.mu_ref * self.pdx1 * fz;
        if fz < FZ_MIN || dx <= 0.0 {
            return 0.0;
        }
        let bx = self.kx(fz, mu) / (self.pcx1 * dx);
        magic_formula(kappa, bx, self.pcx1, dx, self.pex1.min(1.0))
    }

    /// Pure lateral force `Fy0(α)` `[N]` for the effective slip angle `alpha` `[rad]`.
    pub fn fy_pure(&self, alpha: f64, fz: f64, mu: f64) -> f64 {
        let dy = mu / self.mu_ref * self.pdy1 * fz;
        if fz < FZ_MIN || dy <= 0.0 {
            return 0.0;
        }
        let by = self.ky(fz, mu) / (self.pcy1 * dy);
        magic_formula(alpha, by, self.pcy1, dy, self.pey1.min(1.0))
    }

    /// Combined-slip forces and aligning moment for slip `kappa`, effective slip
    /// angle `alpha` `[rad]`, load `fz` `[N]` and road friction `mu`.
    ///
    /// The aligning moment is the brush-model expression of (5.7) with
    /// `θy = Ky/(3 Dy)`, `σ = tan α`:
    /// `τa = Dy a θy σ (1 − 3|θyσ| + 3(θyσ)² − |θyσ|³)` for `|θyσ| < 1`, else 0,
    /// and `Mal = −Gyκ τa` (restoring). For small slip `Mal ≈ −(a/3) Ky α`.
    pub fn forces(&self, kappa: f64, alpha: f64, fz: f64, mu: f64) -> TyreForces {
        self.forces_with_tan(kappa, alpha, alpha.tan(), fz, mu)
    }

    /// [`TyreParams::forces`] for the transient slip state `α'` of the plant
    /// (`α_eff = atan α'`, and `tan α_eff = α'` needs no evaluation).
    #[inline]
    pub fn forces_transient(&self, kappa: f64, alpha_t: f64, fz: f64, mu: f64) -> TyreForces {
        self.forces_with_tan(kappa, fastmath::atan(alpha_t), alpha_t, fz, mu)
    }

    fn forces_with_tan(
        &self,
        kappa: f64,
        alpha: f64,
        tan_alpha: f64,
        fz: f64,
        mu: f64,
    ) -> TyreForces {
        forces_batch([self], [kappa], [alpha], [tan_alpha], [fz], [mu])[0]
    }

    /// Slip κ at the peak of the pure longitudinal curve (golden-section search on (0, 1]).
    pub fn peak_slip_x(&self, fz: f64, mu: f64) -> f64 {
        argmax(|k| self.fx_pure(k, fz, mu), 1e-4, 1.0)
    }

    /// Slip angle α `[rad]` at the peak of the pure lateral curve (search on (0, π/2)).
    pub fn peak_slip_y(&self, fz: f64, mu: f64) -> f64 {
        argmax(|a| self.fy_pure(a, fz, mu), 1e-4, 1.5)
    }
}

/// Combined-slip forces of `N` tyres at once (the plant passes its four wheels).
///
/// Each tyre needs four curves of the form `S(C atan(Bx − E(Bx − atan Bx)))`
/// (pure Fx0, pure Fy0, and the weights Gxα, Gyκ, with `S = sin`, and
/// `cos(y) = sin(y + π/2)` for the weights). They are evaluated stage by stage
/// over all 4N curves, so the independent transcendental calls overlap in the
/// CPU instead of forming one long dependency chain per tyre; this halves the
/// cost of a right-hand side. Arguments as in [`TyreParams::forces`], plus
/// `tan_alpha = tan α`.
pub fn forces_batch<const N: usize>(
    tyres: [&TyreParams; N],
    kappa: [f64; N],
    alpha: [f64; N],
    tan_alpha: [f64; N],
    fz: [f64; N],
    mu: [f64; N],
) -> [TyreForces; N] {
    forces_batch_inline(tyres, kappa, alpha, tan_alpha, fz, mu)
}

/// [`forces_batch`], always inlined (the plant's integrator loop is compiled
/// as a whole for the widest available vector unit).
#[inline(always)]
pub(crate) fn forces_batch_inline<const N: usize>(
    tyres: [&TyreParams; N],
    kappa: [f64; N],
    alpha: [f64; N],
    tan_alpha: [f64; N],
    fz: [f64; N],
    mu: [f64; N],
) -> [TyreForces; N] {
    let coeffs: [CurveCoeffs; N] = std::array::from_fn(|k| CurveCoeffs::new(tyres[k], mu[k]));
    let scale = std::array::from_fn(|k| tyres[k].ky_scale(fz[k]));
    forces_with_coeffs(
        &CurveBatch::new(&coeffs),
        kappa,
        alpha,
        tan_alpha,
        fz,
        scale,
    )
}

/// The load- and slip-independent part of one tyre's curves at one road
/// friction μ. Every Magic Formula factor except the peak is independent of
/// the load (`B = K/(C D) = λK pK/(C λμ pD)`, and `θy = Ky/(3 Dy)`), so the
/// plant computes these once per step and wheel instead of in every
/// right-hand side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CurveCoeffs {
    /// The road friction these coefficients belong to.
    pub(crate) mu: f64,
    dx_per_fz: f64,
    dy_per_fz: f64,
    // [Fx0, Fy0, Gxα, Gyκ]: stiffness factors (B of the weights: r·1, the
    // slip-dependent factor is applied per call), shape C, curvature E.
    b: [f64; 2],
    c: [f64; 4],
    e: [f64; 4],
    rbx2: f64,
    rby2: f64,
    rbx1: f64,
    rby1: f64,
    // 1/s, with s = λμ/λK the slip compression of the combined weights.
    inv_s: f64,
    theta_y: f64,
    half_contact_length: f64,
    combined: CombinedSlip,
}

impl CurveCoeffs {
    /// Coefficients of tyre `t` at road friction `mu`.
    pub(crate) fn new(t: &TyreParams, mu: f64) -> Self {
        let lambda_mu = mu / t.mu_ref;
        let lambda_k = t.lambda_k(mu);
        let magic = t.combined == CombinedSlip::MagicFormula;
        Self {
            mu,
            dx_per_fz: lambda_mu * t.pdx1,
            dy_per_fz: lambda_mu * t.pdy1,
            b: [
                lambda_k * t.pkx1 / (t.pcx1 * lambda_mu * t.pdx1),
                lambda_k * t.cky / (t.pcy1 * lambda_mu * t.pdy1),
            ],
            c: [t.pcx1, t.pcy1, t.rcx1, t.rcy1],
            e: [
                t.pex1.min(1.0),
                t.pey1.min(1.0),
                t.rex1.min(1.0),
                t.rey1.min(1.0),
            ],
            rbx1: if magic { t.rbx1 } else { 0.0 },
            rby1: if magic { t.rby1 } else { 0.0 },
            rbx2: t.rbx2,
            rby2: t.rby2,
            inv_s: lambda_k / lambda_mu,
            theta_y: lambda_k * t.cky / (3.0 * lambda_mu * t.pdy1),
            half_contact_length: t.half_contact_length,
            combined: t.combined,
        }
    }
}

/// The coefficients of `N` tyres laid out curve by curve (`[curve][tyre]`,
/// curves Fx0, Fy0, Gxα, Gyκ), ready for the vectorised evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CurveBatch<const N: usize> {
    b01: [[f64; N]; 2],
    c: [[f64; N]; 4],
    e: [[f64; N]; 4],
    rb1: [[f64; N]; 2],
    rb2: [[f64; N]; 2],
    inv_s: [f64; N],
    dx_per_fz: [f64; N],
    dy_per_fz: [f64; N],
    theta_y: [f64; N],
    half_contact_length: [f64; N],
    combined: [CombinedSlip; N],
}

impl<const N: usize> CurveBatch<N> {
    /// Transposes the per-tyre coefficients.
    pub(crate) fn new(k: &[CurveCoeffs; N]) -> Self {
        Self {
            b01: std::array::from_fn(|j| std::array::from_fn(|l| k[l].b[j])),
            c: std::array::from_fn(|j| std::array::from_fn(|l| k[l].c[j])),
            e: std::array::from_fn(|j| std::array::from_fn(|l| k[l].e[j])),
            rb1: [k.map(|q| q.rbx1), k.map(|q| q.rby1)],
            rb2: [k.map(|q| q.rbx2), k.map(|q| q.rby2)],
            inv_s: k.map(|q| q.inv_s),
            dx_per_fz: k.map(|q| q.dx_per_fz),
            dy_per_fz: k.map(|q| q.dy_per_fz),
            theta_y: k.map(|q| q.theta_y),
            half_contact_length: k.map(|q| q.half_contact_length),
            combined: k.map(|q| q.combined),
        }
    }
}

/// The combined-slip forces of `N` tyres from their per-step coefficients;
/// arguments as in [`forces_batch`], plus the load-sensitivity factor
/// `ky_scale = Ky(Fz)/(cKy Fz)` of each tyre (1 for the linear stiffness).
#[inline(always)]
pub(crate) fn forces_with_coeffs<const N: usize>(
    k: &CurveBatch<N>,
    kappa: [f64; N],
    alpha: [f64; N],
    tan_alpha: [f64; N],
    fz: [f64; N],
    ky_scale: [f64; N],
) -> [TyreForces; N] {
    // Curve inputs: [curve][lane] with curves Fx0, Fy0, Gxα, Gyκ. Every lane
    // is computed (branch-free, so the loops vectorise); lifted tyres and
    // μ = 0 are zeroed at the end.
    let mut b = [[0.0; N]; 4];
    let mut x = [[0.0; N]; 4];
    b[0] = k.b01[0];
    for l in 0..N {
        b[1][l] = k.b01[1][l] * ky_scale[l];
    }
    x[0] = kappa;
    x[1] = alpha;
    for l in 0..N {
        // Stiffness-preserving μ scaling compresses the pure-slip curves in
        // slip by s = λμ/λK: F0(x; μ) = λμ F0(x/s; μref). The weights are
        // evaluated at the same compressed slips, so the whole combined map
        // scales that way and stays inside the friction ellipse as well at
        // μ = 0.2 as at μref (uncompressed weights overshoot it by 32 %).
        let (kw, aw) = (kappa[l] * k.inv_s[l], alpha[l] * k.inv_s[l]);
        x[2][l] = aw;
        x[3][l] = kw;
        // Bxα = rBx1 cos(atan(rBx2 κ)) with cos(atan y) = 1/√(1 + y²); the
        // friction-ellipse option has rB·1 = 0, i.e. unit weights.
        let (yx, yy) = (k.rb2[0][l] * kw, k.rb2[1][l] * aw);
        b[2][l] = k.rb1[0][l] / (1.0 + yx * yx).sqrt();
        b[3][l] = k.rb1[1][l] / (1.0 + yy * yy).sqrt();
    }
    let (c, e) = (&k.c, &k.e);
    // The three transcendental stages run over all 4N curves as flat loops of
    // branch-free code (`fastmath`), which the compiler vectorises.
    let mut y = [[0.0; N]; 4];
    {
        let bf = b.as_flattened();
        let xf = x.as_flattened();
        let ef = e.as_flattened();
        let cf = c.as_flattened();
        let yf = y.as_flattened_mut();
        let mut bx = [[0.0; N]; 4];
        let bxf = bx.as_flattened_mut();
        for i in 0..4 * N {
            bxf[i] = bf[i] * xf[i];
        }
        for i in 0..4 * N {
            yf[i] = fastmath::atan(bxf[i]);
        }
        for i in 0..4 * N {
            yf[i] = fastmath::atan(bxf[i] - ef[i] * (bxf[i] - yf[i]));
        }
        // Curves 0, 1 (Fx0, Fy0) take the sine; 2, 3 (Gxα, Gyκ) the cosine,
        // as a quarter-turn shift of the quadrant.
        for i in 0..4 * N {
            yf[i] = fastmath::sin_quarter_shifted(cf[i] * yf[i], (i >= 2 * N) as u64);
        }
    }
    let mut out = [TyreForces::default(); N];
    for l in 0..N {
        let (dx, dy) = (k.dx_per_fz[l] * fz[l], k.dy_per_fz[l] * fz[l]);
        if !(fz[l] >= FZ_MIN && dx > 0.0 && dy > 0.0) {
            continue;
        }
        let fx0 = dx * y[0][l];
        let fy0 = dy * y[1][l];
        let (fx, fy, gyk) = match k.combined[l] {
            CombinedSlip::MagicFormula => (y[2][l] * fx0, y[3][l] * fy0, y[3][l]),
            CombinedSlip::FrictionEllipse => {
                let n = ((fx0 / dx).powi(2) + (fy0 / dy).powi(2)).sqrt();
                if n > 1.0 {
                    (fx0 / n, fy0 / n, 1.0 / n)
                } else {
                    (fx0, fy0, 1.0)
                }
            }
        };
        let ts = k.theta_y[l] * ky_scale[l] * tan_alpha[l];
        let a_ts = ts.abs();
        let tau_a = if a_ts < 1.0 {
            dy * k.half_contact_length[l] * ts * (1.0 - 3.0 * a_ts + 3.0 * ts * ts - a_ts * ts * ts)
        } else {
            0.0
        };
        out[l] = TyreForces {
            fx,
            fy,
            mal: -gyk * tau_a,
            dx,
            dy,
        };
    }
    out
}

/// Maximiser of a unimodal function on `[lo, hi]`: coarse scan, then golden section.
fn argmax(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let n = 400;
    let mut best = lo;
    let mut fbest = f64::NEG_INFINITY;
    for i in 0..=n {
        let x = lo + (hi - lo) * i as f64 / n as f64;
        let v = f(x);
        if v > fbest {
            fbest = v;
            best = x;
        }
    }
    let step = (hi - lo) / n as f64;
    let (mut a, mut b) = ((best - step).max(lo), (best + step).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests;
