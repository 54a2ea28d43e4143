//! `lpvev export design.json --c header.h | --rust module.rs` for a
//! `sliding_mode_observer` design (Theorem 2.1): the chapter-2 sideslip
//! observer (2.8) with the discontinuous terms (2.16) and the slack gain
//! `L(α̂) = F(α̂)⁻¹ L̂(α̂)` (2.30), scheduled on the 4-vertex rectangle in
//! `(1/vx, 1/vx²)` (vertex order `(a, a²), (b, a²), (a, b²), (b, b²)`,
//! `a = 1/v_max`, `b = 1/v_min`), state `x̂ = [β̂, r̂]`, known input the
//! steering angle `δ`, measurement the yaw rate `y = r`.
//!
//! The data come from [`crate::recipe::sliding_mode_observer::online::smo_data`] (the checks of
//! `simulate` and `replay`); in addition `P` must be positive definite
//! (`p`), since the step divides by `1 + hκ C P⁻¹Cᵀ`.
//!
//! * `--c`: a C99 header (`<math.h>` only, no allocation, every function
//!   `static inline`) with `LPVEV_A`, `LPVEV_B1`, `LPVEV_F`, `LPVEV_L_HAT`
//!   (`Aⱼ`, `B₁ⱼ`, `Fⱼ`, `L̂ⱼ`), `LPVEV_C`, `LPVEV_P`, the injection
//!   direction `LPVEV_W = P⁻¹Cᵀ` and `LPVEV_CW = C P⁻¹Cᵀ` (computed here
//!   with `lpvev_rt::blend::solve`, exactly as
//!   `lpvev_rt::sliding_mode::SlidingModeObserver::new` does),
//!   `LPVEV_C1`, `LPVEV_C2` (`c₁ⱼ`, `c₂ⱼ`), the speed range, `ε_y`, `γ*`,
//!   a macro naming the switching form, and the functions
//!   `lpvev_weights` (the operations of
//!   `lpvev_rt::sliding_mode::RectangleWeights::weights`),
//!   `lpvev_smo_solve2` (`lpvev_rt::blend::solve` for 2 × 2),
//!   `lpvev_smo_step` (the whole step of
//!   `lpvev_rt::sliding_mode::SlidingModeObserver::step`: blends, slack
//!   gain, switching gain `κ`, the linearly implicit step solved as the
//!   1 × 1 system `(1 + hκ CW) z = y − C r`, and in the dead-zone form the
//!   stop on the dead-zone boundary), `lpvev_smo_update` (weights +
//!   step) and `lpvev_smo_known_moment` (a known applied yaw moment through
//!   `B₂`, `add_known_input` of the runtime; `LPVEV_B2`).  Same floating-point operations in the same order as the Rust
//!   block, so a C build without FMA contraction reproduces it bit for
//!   bit.  Status codes: 0, `LPVEV_ERR_NONFINITE` (-1, also `h` not
//!   positive), `LPVEV_ERR_SINGULAR` (-2, singular `F(α̂)`),
//!   `LPVEV_ERR_OVERFLOW` (-3); on an error `x̂` is unchanged.
//! * `--rust`: the same constants as Rust arrays, `SWITCHING`,
//!   `data(h)` (the `SlidingModeData`), `observer(h)` (the
//!   `lpvev_rt::sliding_mode::SlidingModeObserver<f64, 2, 1, 1, 4>` from
//!   `x̂ = 0`) and `eta(vx)` (`RectangleWeights`).

use std::fmt::Write as _;

use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeObserver};

use crate::error::CliError;
use crate::recipe::codegen::{c_array, num, rs_array};
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::sliding_mode_observer::online::{smo_data, SmoFileData};
use crate::recipe::sliding_mode_observer::SwitchingForm;

use super::export_common::{
    c_preamble, list, matrix, rows, rust_shared, slices, switching_name, C_KAPPA_BOUNDARY_LAYER,
    C_KAPPA_DEAD_ZONE, C_KAPPA_OFF, C_KNOWN_MOMENT, C_SOLVE, C_WEIGHTS,
};

/// The checked data, `W = P⁻¹Cᵀ` and `CW = C W` as the runtime computes
/// them.
struct Data {
    x: SmoFileData,
    w: [[f64; 1]; 2],
    cw: f64,
}

fn data(d: &DetailedDesign) -> Result<Data, CliError> {
    let x = smo_data::<1>(d).map_err(CliError::Usage)?;
    let p = x.p;
    let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    if !(p[0][0] > 0.0 && p[1][1] > 0.0 && det > 0.0) {
        return Err(CliError::Usage(format!(
            "field `p` = {p:?}: the Lyapunov matrix P must be positive definite"
        )));
    }
    RectangleWeights::new(x.v_min, x.v_max).map_err(|e| {
        CliError::Usage(format!(
            "field `scheduling`: v_min_mps = {}, v_max_mps = {}: {e}",
            x.v_min, x.v_max
        ))
    })?;
    // The runtime's own construction (h is irrelevant to W).
    let obs = SlidingModeObserver::new(x.rt_data(1.0), [0.0; 2]).map_err(|e| {
        CliError::Usage(format!(
            "fields `p`, `c`: the observer cannot be built ({e})"
        ))
    })?;
    let w = *obs.injection_direction();
    // C W with the operations of `SlidingModeObserver::new`.
    let mut cw = 0.0;
    for (k, wk) in w.iter().enumerate() {
        cw += x.c[0][k] * wk[0];
    }
    if !(cw.is_finite() && cw > 0.0) {
        return Err(CliError::Usage(format!(
            "fields `p`, `c`: C P⁻¹Cᵀ = {cw:?}, expected a finite number > 0"
        )));
    }
    Ok(Data { x, w, cw })
}

/// The opening of the step, up to the switching gain (shared by both forms).
const C_STEP_HEAD: &str = "\
/* One observer step (see the top of the file) with the weights eta (from the measured speed),
   the steering angle delta [rad], the measured yaw rate y [rad/s] and the step h > 0 [s].
   Writes e_y = y - C xhat (before the step) to *ey and the switching gain to *kappa. Returns 0, or
   LPVEV_ERR_NONFINITE (eta, delta, y or h not finite, h <= 0), LPVEV_ERR_SINGULAR (F(eta)
   singular) or LPVEV_ERR_OVERFLOW (kappa, the implicit system or the new xhat not finite); on an
   error xhat, *ey and *kappa are unchanged. */
static inline int lpvev_smo_step(double xhat[LPVEV_NX], const double eta[LPVEV_NV], double delta,
                                 double y, double h, double *ey_out, double *kappa_out) {
    double a[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, b1[2] = {0.0, 0.0};
    double f[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, lh[2] = {0.0, 0.0}, l[2];
    double cx = 0.0, ey, rhs[2], next[2], n2, c1 = 0.0, c2 = 0.0, xx = 0.0, c, kappa;
    int i, j, k, st;
    for (j = 0; j < LPVEV_NV; ++j) if (!isfinite(eta[j])) return LPVEV_ERR_NONFINITE;
    if (!isfinite(delta) || !isfinite(y) || !isfinite(h) || !(h > 0.0)) return LPVEV_ERR_NONFINITE;
    /* A(eta), B1(eta), F(eta), Lhat(eta) = sum_j eta_j (.)_j */
    for (j = 0; j < LPVEV_NV; ++j) {
        const double e = eta[j];
        for (i = 0; i < 2; ++i) {
            for (k = 0; k < 2; ++k) {
                a[i][k] += e * LPVEV_A[j][i][k];
                f[i][k] += e * LPVEV_F[j][i][k];
            }
            b1[i] += e * LPVEV_B1[j][i][0];
            lh[i] += e * LPVEV_L_HAT[j][i][0];
        }
    }
    /* L(eta) = F(eta)^-1 Lhat(eta) (2.30) */
    st = lpvev_smo_solve2((const double (*)[2])f, lh, l);
    if (st) return st;
    for (k = 0; k < 2; ++k) cx += LPVEV_C[0][k] * xhat[k];
    ey = y - cx;
    /* r = xhat + h (A xhat + B1 delta + L e_y) */
    for (i = 0; i < 2; ++i) {
        double ax = 0.0, bu = 0.0, le = 0.0;
        for (k = 0; k < 2; ++k) ax += a[i][k] * xhat[k];
        bu += b1[i] * delta;
        le += l[i] * ey;
        rhs[i] = xhat[i] + h * (ax + bu + le);
    }
    /* kappa = (c1(eta) + c2(eta) xhat'xhat) / (2 e_y'e_y)  (2.16) */
    n2 = 0.0;
    n2 += ey * ey;
    for (j = 0; j < LPVEV_NV; ++j) {
        c1 += eta[j] * LPVEV_C1[j];
        c2 += eta[j] * LPVEV_C2[j];
    }
    for (k = 0; k < 2; ++k) xx += xhat[k] * xhat[k];
    c = c1 + c2 * xx;
";

/// After `κ`: the implicit step; `{STOP}` is replaced by the dead-zone
/// stop or nothing.
const C_STEP_TAIL: &str = "\
    if (!isfinite(kappa)) return LPVEV_ERR_OVERFLOW;
    if (kappa > 0.0) {
        /* (I + h kappa W C) xhat+ = r + h kappa W y  <=>  xhat+ = r + h kappa W z,
           (1 + h kappa C W) z = y - C r */
        const double hk = h * kappa;
        double cr = 0.0, m, res, z, zv, implicit[2];
        for (k = 0; k < 2; ++k) cr += LPVEV_C[0][k] * rhs[k];
        m = hk * LPVEV_CW[0][0];
        m += 1.0;
        res = y - cr;
        if (!isfinite(m) || !isfinite(res)) return LPVEV_ERR_OVERFLOW;
        if (!(fabs(m) > 0.0) || fabs(m) <= LPVEV_EPSILON * fabs(m)) return LPVEV_ERR_SINGULAR;
        z = res * (1.0 / m);
        if (!isfinite(z)) return LPVEV_ERR_OVERFLOW;
        zv = hk * z;
        for (i = 0; i < 2; ++i) {
            double wz = 0.0;
            wz += LPVEV_W[i][0] * zv;
            implicit[i] = rhs[i] + wz;
        }
{STOP}    } else {
        next[0] = rhs[0];
        next[1] = rhs[1];
    }
    if (!isfinite(next[0]) || !isfinite(next[1]) || !isfinite(ey)) return LPVEV_ERR_OVERFLOW;
    xhat[0] = next[0];
    xhat[1] = next[1];
    *ey_out = ey;
    *kappa_out = kappa;
    return 0;
}

/* Weights from the measured speed vx [m/s], then lpvev_smo_step; same status codes. */
static inline int lpvev_smo_update(double xhat[LPVEV_NX], double vx, double delta, double y,
                                   double h, double *ey_out, double *kappa_out) {
    double eta[LPVEV_NV];
    if (lpvev_weights(vx, eta)) return LPVEV_ERR_NONFINITE;
    return lpvev_smo_step(xhat, eta, delta, y, h, ey_out, kappa_out);
}

";

const C_STOP: &str = "\
        /* dead zone: stop the injection on the boundary |y - C x| = EPS_Y between r (no
           injection) and the implicit point, smallest root theta in [0, 1] */
        {
            const double eps2 = LPVEV_EPS_Y * LPVEV_EPS_Y;
            double cf = 0.0, ci = 0.0, e0, e1, n0 = 0.0, n1 = 0.0;
            for (k = 0; k < 2; ++k) {
                cf += LPVEV_C[0][k] * rhs[k];
                ci += LPVEV_C[0][k] * implicit[k];
            }
            e0 = y - cf;
            e1 = y - ci;
            n0 += e0 * e0;
            n1 += e1 * e1;
            if (n0 <= eps2) {
                next[0] = rhs[0];
                next[1] = rhs[1];
            } else if (n1 >= eps2) {
                next[0] = implicit[0];
                next[1] = implicit[1];
            } else {
                const double dd = e1 - e0;
                double qa = 0.0, qb = 0.0, q0 = 0.0, disc, theta;
                qa += dd * dd;
                qb += e0 * dd;
                q0 += e0 * e0;
                q0 = q0 - eps2;
                disc = qb * qb - qa * q0;
                disc = disc > 0.0 ? disc : 0.0;
                theta = qa > 0.0 ? lpvev_clip((-qb - sqrt(disc)) / qa, 0.0, 1.0) : 1.0;
                for (i = 0; i < 2; ++i) next[i] = rhs[i] + theta * (implicit[i] - rhs[i]);
            }
        }
";

const C_NO_STOP: &str = "\
        next[0] = implicit[0];
        next[1] = implicit[1];
";

/// The C header of a sliding-mode observer design.
pub fn c_header(d: &DetailedDesign) -> Result<String, CliError> {
    let Data { x, w, cw } = data(d)?;
    let (a, b1, b2, f, lh) = (
        rows(&x.a),
        rows(&x.b1),
        rows(&x.b2),
        rows(&x.f),
        rows(&x.l_hat),
    );
    let (form, macro_name) = match x.switching {
        SwitchingForm::DeadZone => (C_KAPPA_DEAD_ZONE, "LPVEV_SWITCHING_DEAD_ZONE"),
        SwitchingForm::BoundaryLayer => (C_KAPPA_BOUNDARY_LAYER, "LPVEV_SWITCHING_BOUNDARY_LAYER"),
        SwitchingForm::Off => (C_KAPPA_OFF, "LPVEV_SWITCHING_OFF"),
    };
    let stop = match x.switching {
        SwitchingForm::DeadZone => C_STOP,
        SwitchingForm::BoundaryLayer | SwitchingForm::Off => C_NO_STOP,
    };
    let kappa_doc = match x.switching {
        SwitchingForm::DeadZone => {
            "kappa = (c1(eta) + c2(eta) xhat'xhat) / (2 e_y'e_y)                              (2.16)\n \
             *            and kappa = 0 while |e_y| <= EPS_Y (dead zone, Remark 2.3)"
        }
        SwitchingForm::BoundaryLayer => {
            "kappa = (c1(eta) + c2(eta) xhat'xhat) / (2 max(e_y'e_y, EPS_Y^2))                (2.16)\n \
             *            (boundary layer)"
        }
        SwitchingForm::Off => "kappa = 0 (switching off: the Luenberger part alone)",
    };
    let stop_doc = match x.switching {
        SwitchingForm::DeadZone => {
            " *            dead zone: if |y - C r| > EPS_Y but |y - C xhat+| < EPS_Y, xhat+ is the point of\n \
             *            the segment [r, xhat+] on |y - C x| = EPS_Y (the injection stops on the boundary)\n"
        }
        SwitchingForm::BoundaryLayer | SwitchingForm::Off => "",
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "/* Generated by lpvev {ver} from a design file: {theorem}.\n \
         * Sideslip observer (2.8) with the discontinuous terms (2.16), {sw} form, eps_y = {eps:?} rad/s;\n \
         * gamma* = {gamma:?}; scheduled on vx in [{lo}, {hi}] m/s, 4-vertex rectangle in (1/vx, 1/vx^2),\n \
         * vertex order (a, a^2), (b, a^2), (a, b^2), (b, b^2), a = 1/v_max, b = 1/v_min.\n \
         * State xhat = [beta_hat (rad), r_hat (rad/s)], input delta (rad), measurement y = yaw rate (rad/s).\n \
         *\n \
         * Usage, once per sample period h (s), from xhat = {{0, 0}}:\n \
         *     double ey, kappa;\n \
         *     if (lpvev_smo_update(xhat, vx, delta, yaw_rate, h, &ey, &kappa) == 0) beta_hat = xhat[0];\n \
         * or lpvev_weights(vx, eta) then lpvev_smo_step(xhat, eta, delta, yaw_rate, h, &ey, &kappa).\n \
         *\n \
         * Step (eta = weights of the measured speed, M(eta) = sum_j eta_j M_j):\n \
         *   e_y = y - C xhat,  L(eta) = F(eta)^-1 Lhat(eta)                                    (2.30)\n \
         *   r = xhat + h (A(eta) xhat + B1(eta) delta + L(eta) e_y)\n \
         *   {kappa_doc}\n \
         *   kappa > 0: xhat+ = r + h kappa W z with (1 + h kappa C W) z = y - C r, W = P^-1 C'\n \
         *            (the linearly implicit step (I + h kappa W C) xhat+ = r + h kappa W y)\n\
         {stop_doc} \
         *   kappa = 0: xhat+ = r.\n \
         * Same arithmetic as lpvev-rt (sliding_mode::SlidingModeObserver::step); compile without FMA\n \
         * contraction (-ffp-contract=off) to reproduce it bit for bit. */\n\
         {preamble}\
         /* Vertex data: A_j (2 x 2), B1_j (2 x 1, steering), slack F_j (2 x 2), Lhat_j (2 x 1). */\n\
         static const double LPVEV_A[LPVEV_NV][2][2] = {ca};\n\
         static const double LPVEV_B1[LPVEV_NV][2][1] = {cb};\n\
         /* B2_j (2 x 1): the yaw moment, the design's disturbance; a known applied moment Mz\n\
          * enters through lpvev_smo_known_moment after lpvev_smo_step (as lpvev simulate does). */\n\
         static const double LPVEV_B2[LPVEV_NV][2][1] = {cb2};\n\
         static const double LPVEV_F[LPVEV_NV][2][2] = {cf};\n\
         static const double LPVEV_L_HAT[LPVEV_NV][2][1] = {cl};\n\
         /* Output matrix C (yaw rate), Lyapunov matrix P, W = P^-1 C', C W. */\n\
         static const double LPVEV_C[1][2] = {cc};\n\
         static const double LPVEV_P[2][2] = {cp};\n\
         static const double LPVEV_W[2][1] = {cw_};\n\
         static const double LPVEV_CW[1][1] = {{{{{cwc}}}}};\n\
         /* Switching-gain constants c1_j = delta2^2/psi3 |P B2_j|^2, c2_j = psi1 (1 + psi4) zeta_j^2. */\n\
         static const double LPVEV_C1[LPVEV_NV] = {{{c1}}};\n\
         static const double LPVEV_C2[LPVEV_NV] = {{{c2}}};\n\n",
        ver = env!("CARGO_PKG_VERSION"),
        theorem = d.theorem,
        sw = switching_name(x.switching),
        eps = x.eps_y,
        gamma = d.gamma,
        lo = num(x.v_min),
        hi = num(x.v_max),
        preamble = c_preamble(macro_name, &x, d.gamma),
        ca = c_array(&slices(&a)),
        cb = c_array(&slices(&b1)),
        cb2 = c_array(&slices(&b2)),
        cf = c_array(&slices(&f)),
        cl = c_array(&slices(&lh)),
        cc = matrix(&x.c, "{", "}"),
        cp = matrix(&x.p, "{", "}"),
        cw_ = matrix(&w, "{", "}"),
        cwc = num(cw),
        c1 = list(&x.c1),
        c2 = list(&x.c2),
    );
    h.push_str(C_WEIGHTS);
    h.push_str(C_SOLVE);
    h.push_str(C_STEP_HEAD);
    h.push_str(form);
    h.push_str(&C_STEP_TAIL.replace("{STOP}", stop));
    h.push_str(C_KNOWN_MOMENT);
    h.push_str("#endif /* LPVEV_SMO_H */\n");
    Ok(h)
}

/// The Rust module of a sliding-mode observer design.
pub fn rust_module(d: &DetailedDesign) -> Result<String, CliError> {
    let Data { x, .. } = data(d)?;
    let mut s = String::new();
    let _ = write!(
        s,
        "//! Generated by lpvev {ver} from a design file: {theorem}.\n\
         //! The sideslip observer (2.8) with the discontinuous terms (2.16), {sw} form, ε_y = {eps:?} rad/s;\n\
         //! γ* = {gamma:?}; vx ∈ [{lo}, {hi}] m/s, 4-vertex rectangle in (1/vx, 1/vx²).\n\
         //! State `x̂ = [β̂, r̂]`, input `δ` [rad], measurement the yaw rate [rad/s].\n\
         //! Per sample: `observer.step(&eta(vx)?, &[delta], &[yaw_rate])`; uses the `lpvev-rt` crate (no_std).\n\n\
         #![allow(clippy::excessive_precision, clippy::unreadable_literal)]\n\n\
         use lpvev_rt::sliding_mode::{{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching}};\n\
         use lpvev_rt::RtError;\n\n\
         {shared}\
         /// `L̂ⱼ` (`L(η) = F(η)⁻¹ L̂(η)`).\npub const L_HAT: [[[f64; 1]; 2]; NV] = {rl};\n\
         /// Output matrix `C` (yaw rate).\npub const C: [[f64; 2]; 1] = {rc};\n\n\
         /// The observer data with the step `h` [s].\n\
         pub fn data(h: f64) -> SlidingModeData<f64, 2, 1, 1, NV> {{\n    \
         SlidingModeData {{\n        a: A,\n        b1: B1,\n        f: F,\n        l_hat: L_HAT,\n        \
         c: C,\n        p: P,\n        c1: C1,\n        c2: C2,\n        h,\n        switching: SWITCHING,\n    }}\n}}\n\n\
         /// The observer (step `h` [s]) from `x̂ = 0`.\n\
         pub fn observer(h: f64) -> Result<SlidingModeObserver<f64, 2, 1, 1, NV>, RtError> {{\n    \
         SlidingModeObserver::new(data(h), [0.0; 2])\n}}\n",
        ver = env!("CARGO_PKG_VERSION"),
        theorem = d.theorem,
        sw = switching_name(x.switching),
        eps = x.eps_y,
        gamma = d.gamma,
        lo = num(x.v_min),
        hi = num(x.v_max),
        shared = rust_shared(d, &x),
        rl = rs_array(&slices(&rows(&x.l_hat))),
        rc = matrix(&x.c, "[", "]"),
    );
    Ok(s)
}

#[cfg(test)]
#[path = "export_tests.rs"]
mod tests;
