//! What the sliding-mode observer exports of one and of two outputs
//! share ([`super::export`], [`super::export_two`]): the array writers, the
//! C solve, weights, switching gains, known moment and preamble, and the
//! Rust module's shared items.

use crate::recipe::codegen::{num, rs_array};
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::sliding_mode_observer::online::SmoFileData;
use crate::recipe::sliding_mode_observer::SwitchingForm;

pub(super) type Mats = Vec<Vec<Vec<f64>>>;

pub(super) fn rows<const R: usize, const C: usize>(m: &[[[f64; C]; R]]) -> Mats {
    m.iter()
        .map(|v| v.iter().map(|r| r.to_vec()).collect())
        .collect()
}

pub(super) fn slices(m: &Mats) -> Vec<&[Vec<f64>]> {
    m.iter().map(Vec::as_slice).collect()
}

pub(super) fn list(v: &[f64]) -> String {
    v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
}

/// A matrix as nested C (`{…}`) or Rust (`[…]`) rows.
pub(super) fn matrix<const R: usize, const C: usize>(
    m: &[[f64; C]; R],
    open: &str,
    close: &str,
) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|r| format!("{open}{}{close}", list(r)))
        .collect();
    format!("{open}{}{close}", rows.join(", "))
}

pub(super) fn switching_name(s: SwitchingForm) -> &'static str {
    s.label()
}

pub(super) const C_SOLVE: &str = "\
/* x = F^-1 y for a 2 x 2 F: Gaussian elimination with partial (row) pivoting, the operations of
   lpvev-rt blend::solve. Returns 0, LPVEV_ERR_NONFINITE (an entry of F or y not finite),
   LPVEV_ERR_SINGULAR (a pivot |u_kk| <= 2 eps max|F_ij|) or LPVEV_ERR_OVERFLOW (x not finite);
   x is written only on success. */
static inline int lpvev_smo_solve2(const double f[2][2], const double y[2], double x[2]) {
    double a[2][2], t[2], scale = 0.0, tol;
    int i, j, k, p;
    for (i = 0; i < 2; ++i) {
        if (!isfinite(y[i])) return LPVEV_ERR_NONFINITE;
        for (j = 0; j < 2; ++j) if (!isfinite(f[i][j])) return LPVEV_ERR_NONFINITE;
    }
    for (i = 0; i < 2; ++i) {
        t[i] = y[i];
        for (j = 0; j < 2; ++j) {
            a[i][j] = f[i][j];
            if (fabs(a[i][j]) > scale) scale = fabs(a[i][j]);
        }
    }
    tol = 2.0 * LPVEV_EPSILON * scale;
    if (scale <= 0.0) return LPVEV_ERR_SINGULAR;
    for (k = 0; k < 2; ++k) {
        p = k;
        for (i = k + 1; i < 2; ++i) if (fabs(a[i][k]) > fabs(a[p][k])) p = i;
        if (fabs(a[p][k]) <= tol) return LPVEV_ERR_SINGULAR;
        if (p != k) {
            double s;
            for (j = 0; j < 2; ++j) {
                s = a[k][j];
                a[k][j] = a[p][j];
                a[p][j] = s;
            }
            s = t[k];
            t[k] = t[p];
            t[p] = s;
        }
        {
            const double inv = 1.0 / a[k][k];
            for (i = k + 1; i < 2; ++i) {
                const double m = a[i][k] * inv;
                for (j = k; j < 2; ++j) a[i][j] -= m * a[k][j];
                t[i] -= m * t[k];
            }
        }
    }
    for (k = 1; k >= 0; --k) {
        const double inv = 1.0 / a[k][k];
        double s = t[k];
        for (i = k + 1; i < 2; ++i) s -= a[k][i] * t[i];
        t[k] = s * inv;
    }
    if (!isfinite(t[0]) || !isfinite(t[1])) return LPVEV_ERR_OVERFLOW;
    x[0] = t[0];
    x[1] = t[1];
    return 0;
}

";

pub(super) const C_WEIGHTS: &str = "\
static inline double lpvev_clip(double x, double lo, double hi) {
    if (x > hi) return hi;
    if (x >= lo) return x;
    return lo;
}

/* Scheduling weights eta(vx) of the rectangle in (1/vx, 1/vx^2) (sum 1, >= 0), the operations of
   lpvev-rt sliding_mode::RectangleWeights: vx clipped to [V_MIN, V_MAX], s = (1/v - a)/(b - a)
   clipped to [0, 1], rho1 = a + s (b - a), rho2 = rho1^2, w1 = (rho1 - a)/(b - a),
   w2 = (rho2 - a^2)/(b^2 - a^2) clipped to [0, 1]. Returns 0, or LPVEV_ERR_NONFINITE (eta
   untouched) when vx is not finite. */
static inline int lpvev_weights(double vx, double eta[LPVEV_NV]) {
    const double a = 1.0 / LPVEV_V_MAX, b = 1.0 / LPVEV_V_MIN;
    double v, s, rho1, rho2, w1, w2;
    if (!isfinite(vx)) return LPVEV_ERR_NONFINITE;
    v = lpvev_clip(vx, LPVEV_V_MIN, LPVEV_V_MAX);
    s = lpvev_clip((1.0 / v - a) / (b - a), 0.0, 1.0);
    rho1 = a + s * (b - a);
    rho2 = rho1 * rho1;
    w1 = (rho1 - a) / (b - a);
    w2 = lpvev_clip((rho2 - a * a) / (b * b - a * a), 0.0, 1.0);
    eta[0] = (1.0 - w1) * (1.0 - w2);
    eta[1] = w1 * (1.0 - w2);
    eta[2] = (1.0 - w1) * w2;
    eta[3] = w1 * w2;
    return 0;
}

";

pub(super) const C_KAPPA_DEAD_ZONE: &str = "\
    /* dead zone: no injection while |e_y| <= EPS_Y */
    kappa = sqrt(n2) > LPVEV_EPS_Y ? c / (2.0 * n2) : 0.0;
";

pub(super) const C_KAPPA_BOUNDARY_LAYER: &str = "\
    /* boundary layer: e_y'e_y -> max(e_y'e_y, EPS_Y^2) */
    {
        const double den = n2 > LPVEV_EPS_Y * LPVEV_EPS_Y ? n2 : LPVEV_EPS_Y * LPVEV_EPS_Y;
        kappa = c / (2.0 * den);
    }
";

pub(super) const C_KAPPA_OFF: &str = "\
    /* switching off: no injection (the Luenberger part alone) */
    (void)c;
    (void)n2;
    (void)LPVEV_EPS_Y;
    kappa = 0.0;
";

/// The known applied yaw moment through `B₂` (both output counts).
pub(super) const C_KNOWN_MOMENT: &str = "\
/* A known applied yaw moment mz [N m] (the known part of the disturbance omega of (2.8)):
   xhat += h B2(eta) mz, after lpvev_smo_step with the same eta and h (add_known_input of
   lpvev-rt). LPVEV_ERR_NONFINITE for a non-finite eta or mz or h not positive,
   LPVEV_ERR_OVERFLOW for a non-finite result; xhat unchanged on an error. */
static inline int lpvev_smo_known_moment(double xhat[LPVEV_NX], const double eta[LPVEV_NV],
                                         double mz, double h) {
    double b[2] = {0.0, 0.0}, next[2];
    int i, j;
    if (!isfinite(mz) || !isfinite(h) || !(h > 0.0)) return LPVEV_ERR_NONFINITE;
    for (j = 0; j < LPVEV_NV; ++j) {
        if (!isfinite(eta[j])) return LPVEV_ERR_NONFINITE;
    }
    for (j = 0; j < LPVEV_NV; ++j) {
        for (i = 0; i < 2; ++i) {
            b[i] += eta[j] * LPVEV_B2[j][i][0];
        }
    }
    for (i = 0; i < 2; ++i) {
        double bw = 0.0;
        bw += b[i] * mz;
        next[i] = xhat[i] + h * bw;
        if (!isfinite(next[i])) return LPVEV_ERR_OVERFLOW;
    }
    xhat[0] = next[0];
    xhat[1] = next[1];
    return 0;
}

";

/// The header's include guard, sizes, switching macro, status codes,
/// speed range, `γ*`, `ε_y` and machine epsilon (both output counts).
pub(super) fn c_preamble<const NY: usize>(
    macro_name: &str,
    x: &SmoFileData<NY>,
    gamma: f64,
) -> String {
    format!(
        "#ifndef LPVEV_SMO_H\n#define LPVEV_SMO_H\n\n#include <math.h>\n\n\
         #define LPVEV_NX 2\n#define LPVEV_NU 1\n#define LPVEV_NY {NY}\n#define LPVEV_NV 4\n\
         #define {macro_name} 1\n\n\
         /* Status codes (0 = ok). */\n\
         #define LPVEV_ERR_NONFINITE (-1)\n#define LPVEV_ERR_SINGULAR (-2)\n#define LPVEV_ERR_OVERFLOW (-3)\n\n\
         static const double LPVEV_V_MIN = {lo};\nstatic const double LPVEV_V_MAX = {hi};\n\
         static const double LPVEV_GAMMA = {gammac};\n\
         /* Width of the dead zone / boundary layer on the norm of the residual e_y (rad/s for the\n\
          * yaw rate alone). */\n\
         static const double LPVEV_EPS_Y = {epsc};\n\
         /* Machine epsilon of double (the singularity tolerance of the solves). */\n\
         static const double LPVEV_EPSILON = {machine};\n\n",
        lo = num(x.v_min),
        hi = num(x.v_max),
        gammac = num(gamma),
        epsc = num(x.eps_y),
        machine = num(f64::EPSILON),
    )
}

/// The Rust items both output counts share (after the module's `use`
/// lines): `NV`, the speed range, `GAMMA`, `EPS_Y`, `SWITCHING`, `A`,
/// `B1`, `B2`, `F`, `P`, `C1`, `C2` and `eta(vx)`.
pub(super) fn rust_shared<const NY: usize>(d: &DetailedDesign, x: &SmoFileData<NY>) -> String {
    let switching = match x.switching {
        SwitchingForm::DeadZone => "Switching::DeadZone { eps_y: EPS_Y }",
        SwitchingForm::BoundaryLayer => "Switching::BoundaryLayer { eps_y: EPS_Y }",
        SwitchingForm::Off => "Switching::Off",
    };
    format!(
        "/// Number of vertices.\npub const NV: usize = 4;\n\
         /// Lowest scheduling speed [m/s].\npub const V_MIN: f64 = {lo};\n\
         /// Highest scheduling speed [m/s].\npub const V_MAX: f64 = {hi};\n\
         /// Certified γ*.\npub const GAMMA: f64 = {gammac};\n\
         /// Width `ε_y` of the dead zone / boundary layer on `‖e_y‖`.\npub const EPS_Y: f64 = {epsc};\n\
         /// The switching form of the design.\npub const SWITCHING: Switching<f64> = {switching};\n\n\
         /// `Aⱼ`.\npub const A: [[[f64; 2]; 2]; NV] = {ra};\n\
         /// `B₁ⱼ` (steering).\npub const B1: [[[f64; 1]; 2]; NV] = {rb};\n\
         /// `B₂ⱼ` (yaw moment, the design's disturbance; a known applied moment `M_z`\n\
         /// adds `h Σ ηⱼ B₂ⱼ M_z` to x̂ after the step with `add_known_input`, as `lpvev simulate` does).\n\
         pub const B2: [[[f64; 1]; 2]; NV] = {rb2};\n\
         /// Slack matrices `Fⱼ`.\npub const F: [[[f64; 2]; 2]; NV] = {rf};\n\
         /// Lyapunov matrix `P`.\npub const P: [[f64; 2]; 2] = {rp};\n\
         /// `c₁ⱼ = δ₂²/ψ₃ ‖P B₂ⱼ‖²`.\npub const C1: [f64; NV] = [{c1}];\n\
         /// `c₂ⱼ = ψ₁(1 + ψ₄) ζⱼ²`.\npub const C2: [f64; NV] = [{c2}];\n\n\
         /// Scheduling weights `α̂(vx)` (the speed is clipped to the range).\n\
         pub fn eta(vx: f64) -> Result<[f64; NV], RtError> {{\n    \
         RectangleWeights::new(V_MIN, V_MAX)?.weights(vx)\n}}\n\n",
        lo = num(x.v_min),
        hi = num(x.v_max),
        gammac = num(d.gamma),
        epsc = num(x.eps_y),
        ra = rs_array(&slices(&rows(&x.a))),
        rb = rs_array(&slices(&rows(&x.b1))),
        rb2 = rs_array(&slices(&rows(&x.b2))),
        rf = rs_array(&slices(&rows(&x.f))),
        rp = matrix(&x.p, "[", "]"),
        c1 = list(&x.c1),
        c2 = list(&x.c2),
    )
}
