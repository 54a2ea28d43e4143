//! `lpvev export` of a `sliding_mode_observer` design of two outputs, the
//! yaw rate and the lateral acceleration (docs/theory/ch2.md#measurements):
//! the step of [`super::export`] with the scheduled output map
//! `C(α̂) = Σ α̂ⱼ Cⱼ`, `W(α̂) = P⁻¹C(α̂)ᵀ` and `CW(α̂) = C(α̂)W(α̂)` per step,
//! the steering feedthrough `D(α̂)δ` removed from `y` first, and the
//! implicit injection solved as the 2 × 2 system `(I + hκ CW) z = y − C r`.
//!
//! * `--c`: `LPVEV_CV` (`Cⱼ`, 2 × 2), `LPVEV_D` (`Dⱼ`, 2 × 1) next to the
//!   one-output header's vertex data; `lpvev_smo_step(xhat, eta, delta, y,
//!   h, ey, &kappa)` with `y`, `ey` arrays of two, the operations of
//!   `lpvev_rt::feedthrough::remove_feedthrough` then
//!   `lpvev_rt::sliding_mode::SlidingModeObserver::step_scheduled_output`
//!   in the same order (bit for bit without FMA contraction);
//!   `lpvev_smo_update`, `lpvev_weights` and `lpvev_smo_known_moment` as in
//!   the one-output header.
//! * `--rust`: the same constants, `data(h)`, `observer(h)` (the
//!   `SlidingModeObserver<f64, 2, 1, 2, 4>`), `eta(vx)` and `step(observer,
//!   eta, delta, y)`.

use std::fmt::Write as _;

use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeObserver};

use super::export_common::{
    c_preamble, list, matrix, rows, rust_shared, slices, switching_name, C_KAPPA_BOUNDARY_LAYER,
    C_KAPPA_DEAD_ZONE, C_KAPPA_OFF, C_KNOWN_MOMENT, C_SOLVE, C_WEIGHTS,
};
use super::online::{smo_data, SmoFileData};
use super::SwitchingForm;
use crate::error::CliError;
use crate::recipe::codegen::{c_array, num, rs_array};
use crate::recipe::design_file::DetailedDesign;

/// The checked data of a two-output design and its scheduled `Cⱼ`, `Dⱼ`.
struct Two {
    x: SmoFileData<2>,
    cv: [[[f64; 2]; 2]; 4],
    dv: [[[f64; 1]; 2]; 4],
}

fn data(d: &DetailedDesign) -> Result<Two, CliError> {
    let x = smo_data::<2>(d).map_err(CliError::Usage)?;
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
    SlidingModeObserver::new(x.rt_data(1.0), [0.0; 2]).map_err(|e| {
        CliError::Usage(format!(
            "fields `p`, `c`: the observer cannot be built ({e})"
        ))
    })?;
    let Some((cv, dv)) = x.scheduled else {
        return Err(CliError::Usage(
            "field `output_vertices`: missing for a design with the lateral acceleration".into(),
        ));
    };
    Ok(Two { x, cv, dv })
}

/// The step: feedthrough, scheduled `C`, `W`, `CW`, then the one-output
/// step's operations with vectors of two; `{KAPPA}` and `{STOP}` are the
/// switching form's parts.
const C_STEP2: &str = "\
/* One observer step with the weights eta, the steering angle delta [rad], the measured yaw rate
   and lateral acceleration y_in = {r [rad/s], a_y [m/s^2]} and the step h > 0 [s]. Writes
   e_y = y - D(eta) delta - C(eta) xhat (before the step) to ey_out and the switching gain to
   *kappa_out. Returns 0, or LPVEV_ERR_NONFINITE (eta, delta, y_in or h not finite, h <= 0),
   LPVEV_ERR_SINGULAR (P or F(eta) singular) or LPVEV_ERR_OVERFLOW (a non-finite intermediate or
   result); on an error xhat, ey_out and *kappa_out are unchanged. */
static inline int lpvev_smo_step(double xhat[LPVEV_NX], const double eta[LPVEV_NV], double delta,
                                 const double y_in[LPVEV_NY], double h, double ey_out[LPVEV_NY],
                                 double *kappa_out) {
    double a[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, b1[2] = {0.0, 0.0};
    double f[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, lh[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, l[2][2];
    double cb[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, w[2][2], cw[2][2], col[2], sol[2];
    double y[2], ey[2], rhs[2], next[2], n2, c1 = 0.0, c2 = 0.0, xx = 0.0, c, kappa;
    int i, j, k, st;
    for (j = 0; j < LPVEV_NV; ++j) if (!isfinite(eta[j])) return LPVEV_ERR_NONFINITE;
    if (!isfinite(delta) || !isfinite(y_in[0]) || !isfinite(y_in[1])) return LPVEV_ERR_NONFINITE;
    if (!isfinite(h) || !(h > 0.0)) return LPVEV_ERR_NONFINITE;
    /* y = y_in - D(eta) delta (lpvev-rt feedthrough::remove_feedthrough) */
    y[0] = y_in[0];
    y[1] = y_in[1];
    for (j = 0; j < LPVEV_NV; ++j) {
        for (i = 0; i < 2; ++i) {
            double s = 0.0;
            s += LPVEV_D[j][i][0] * delta;
            y[i] -= eta[j] * s;
        }
    }
    if (!isfinite(y[0]) || !isfinite(y[1])) return LPVEV_ERR_OVERFLOW;
    /* C(eta) = sum_j eta_j C_j, W = P^-1 C(eta)' (column by column), CW = C(eta) W */
    for (j = 0; j < LPVEV_NV; ++j) {
        for (i = 0; i < 2; ++i) {
            for (k = 0; k < 2; ++k) cb[i][k] += eta[j] * LPVEV_CV[j][i][k];
        }
    }
    for (j = 0; j < 2; ++j) {
        col[0] = cb[j][0];
        col[1] = cb[j][1];
        st = lpvev_smo_solve2(LPVEV_P, col, sol);
        if (st) return st;
        w[0][j] = sol[0];
        w[1][j] = sol[1];
    }
    for (i = 0; i < 2; ++i) {
        for (j = 0; j < 2; ++j) {
            double s = 0.0;
            for (k = 0; k < 2; ++k) s += w[k][j] * cb[i][k];
            cw[i][j] = s;
            if (!isfinite(s)) return LPVEV_ERR_OVERFLOW;
        }
    }
    /* A(eta), B1(eta), F(eta), Lhat(eta) */
    for (j = 0; j < LPVEV_NV; ++j) {
        const double e = eta[j];
        for (i = 0; i < 2; ++i) {
            for (k = 0; k < 2; ++k) {
                a[i][k] += e * LPVEV_A[j][i][k];
                f[i][k] += e * LPVEV_F[j][i][k];
                lh[i][k] += e * LPVEV_L_HAT[j][i][k];
            }
            b1[i] += e * LPVEV_B1[j][i][0];
        }
    }
    /* L(eta) = F(eta)^-1 Lhat(eta) (2.30), column by column */
    for (j = 0; j < 2; ++j) {
        col[0] = lh[0][j];
        col[1] = lh[1][j];
        st = lpvev_smo_solve2((const double (*)[2])f, col, sol);
        if (st) return st;
        l[0][j] = sol[0];
        l[1][j] = sol[1];
    }
    for (i = 0; i < 2; ++i) {
        double cx = 0.0;
        for (k = 0; k < 2; ++k) cx += cb[i][k] * xhat[k];
        ey[i] = y[i] - cx;
    }
    /* r = xhat + h (A xhat + B1 delta + L e_y) */
    for (i = 0; i < 2; ++i) {
        double ax = 0.0, bu = 0.0, le = 0.0;
        for (k = 0; k < 2; ++k) ax += a[i][k] * xhat[k];
        bu += b1[i] * delta;
        for (k = 0; k < 2; ++k) le += l[i][k] * ey[k];
        rhs[i] = xhat[i] + h * (ax + bu + le);
    }
    /* kappa = (c1(eta) + c2(eta) xhat'xhat) / (2 e_y'e_y)  (2.16) */
    n2 = 0.0;
    for (i = 0; i < 2; ++i) n2 += ey[i] * ey[i];
    for (j = 0; j < LPVEV_NV; ++j) {
        c1 += eta[j] * LPVEV_C1[j];
        c2 += eta[j] * LPVEV_C2[j];
    }
    for (k = 0; k < 2; ++k) xx += xhat[k] * xhat[k];
    c = c1 + c2 * xx;
{KAPPA}    if (!isfinite(kappa)) return LPVEV_ERR_OVERFLOW;
    if (kappa > 0.0) {
        /* xhat+ = r + h kappa W z, (I + h kappa CW) z = y - C r */
        const double hk = h * kappa;
        double m[2][2], res[2], z[2], implicit[2];
        for (i = 0; i < 2; ++i) {
            double cr = 0.0;
            for (k = 0; k < 2; ++k) cr += cb[i][k] * rhs[k];
            for (j = 0; j < 2; ++j) m[i][j] = hk * cw[i][j];
            m[i][i] += 1.0;
            res[i] = y[i] - cr;
        }
        st = lpvev_smo_solve2((const double (*)[2])m, res, z);
        if (st) return st == LPVEV_ERR_NONFINITE ? LPVEV_ERR_OVERFLOW : st;
        z[0] = hk * z[0];
        z[1] = hk * z[1];
        for (i = 0; i < 2; ++i) {
            double wz = 0.0;
            for (k = 0; k < 2; ++k) wz += w[i][k] * z[k];
            implicit[i] = rhs[i] + wz;
        }
{STOP}    } else {
        next[0] = rhs[0];
        next[1] = rhs[1];
    }
    if (!isfinite(next[0]) || !isfinite(next[1]) || !isfinite(ey[0]) || !isfinite(ey[1]))
        return LPVEV_ERR_OVERFLOW;
    xhat[0] = next[0];
    xhat[1] = next[1];
    ey_out[0] = ey[0];
    ey_out[1] = ey[1];
    *kappa_out = kappa;
    return 0;
}

/* Weights from the measured speed vx [m/s], then lpvev_smo_step; same status codes. */
static inline int lpvev_smo_update(double xhat[LPVEV_NX], double vx, double delta,
                                   const double y[LPVEV_NY], double h, double ey_out[LPVEV_NY],
                                   double *kappa_out) {
    double eta[LPVEV_NV];
    if (lpvev_weights(vx, eta)) return LPVEV_ERR_NONFINITE;
    return lpvev_smo_step(xhat, eta, delta, y, h, ey_out, kappa_out);
}

";

/// The dead zone's stop on the boundary `‖y − C(α̂)x‖ = ε_y` with vectors
/// of two (`stop_at_dead_zone` of `lpvev-rt`).
const C_STOP2: &str = "\
        {
            const double eps2 = LPVEV_EPS_Y * LPVEV_EPS_Y;
            double e0[2], e1[2], dd[2], n0 = 0.0, n1 = 0.0;
            for (i = 0; i < 2; ++i) {
                double cf = 0.0, ci = 0.0;
                for (k = 0; k < 2; ++k) {
                    cf += cb[i][k] * rhs[k];
                    ci += cb[i][k] * implicit[k];
                }
                e0[i] = y[i] - cf;
                e1[i] = y[i] - ci;
            }
            for (i = 0; i < 2; ++i) n0 += e0[i] * e0[i];
            for (i = 0; i < 2; ++i) n1 += e1[i] * e1[i];
            if (n0 <= eps2) {
                next[0] = rhs[0];
                next[1] = rhs[1];
            } else if (n1 >= eps2) {
                next[0] = implicit[0];
                next[1] = implicit[1];
            } else {
                double qa = 0.0, qb = 0.0, q0 = 0.0, disc, theta;
                for (i = 0; i < 2; ++i) dd[i] = e1[i] - e0[i];
                for (i = 0; i < 2; ++i) qa += dd[i] * dd[i];
                for (i = 0; i < 2; ++i) qb += e0[i] * dd[i];
                for (i = 0; i < 2; ++i) q0 += e0[i] * e0[i];
                q0 = q0 - eps2;
                disc = qb * qb - qa * q0;
                disc = disc > 0.0 ? disc : 0.0;
                theta = qa > 0.0 ? lpvev_clip((-qb - sqrt(disc)) / qa, 0.0, 1.0) : 1.0;
                for (i = 0; i < 2; ++i) next[i] = rhs[i] + theta * (implicit[i] - rhs[i]);
            }
        }
";

const C_NO_STOP2: &str = "\
        next[0] = implicit[0];
        next[1] = implicit[1];
";

/// The C header of a two-output sliding-mode observer design.
pub fn c_header(d: &DetailedDesign) -> Result<String, CliError> {
    let Two { x, cv, dv } = data(d)?;
    let (form, macro_name, stop) = match x.switching {
        SwitchingForm::DeadZone => (C_KAPPA_DEAD_ZONE, "LPVEV_SWITCHING_DEAD_ZONE", C_STOP2),
        SwitchingForm::BoundaryLayer => (
            C_KAPPA_BOUNDARY_LAYER,
            "LPVEV_SWITCHING_BOUNDARY_LAYER",
            C_NO_STOP2,
        ),
        SwitchingForm::Off => (C_KAPPA_OFF, "LPVEV_SWITCHING_OFF", C_NO_STOP2),
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "/* Generated by lpvev {ver} from a design file: {theorem}.\n \
         * Sideslip observer (2.8) with the discontinuous terms (2.16), {sw} form, eps_y = {eps:?};\n \
         * gamma* = {gamma:?}; scheduled on vx in [{lo}, {hi}] m/s, 4-vertex rectangle in (1/vx, 1/vx^2),\n \
         * vertex order (a, a^2), (b, a^2), (a, b^2), (b, b^2), a = 1/v_max, b = 1/v_min.\n \
         * State xhat = [beta_hat (rad), r_hat (rad/s)], input delta (rad), measurements\n \
         * y = {{yaw rate (rad/s), lateral acceleration (m/s^2)}}: y - D(eta) delta = C(eta) xhat + ...\n \
         *\n \
         * Usage, once per step h (s), from xhat = {{0, 0}}:\n \
         *     double ey[2], kappa, y[2] = {{yaw_rate, lateral_acceleration}};\n \
         *     if (lpvev_smo_update(xhat, vx, delta, y, h, ey, &kappa) == 0) beta_hat = xhat[0];\n \
         *\n \
         * Step: C(eta), D(eta) blended, W = P^-1 C(eta)', then the one-output step with vectors of two\n \
         * and the implicit injection solved as (I + h kappa C W) z = y - C r. Same arithmetic as\n \
         * lpvev-rt (feedthrough::remove_feedthrough, then\n \
         * sliding_mode::SlidingModeObserver::step_scheduled_output); compile without FMA contraction\n \
         * (-ffp-contract=off) to reproduce it bit for bit. */\n\
         {preamble}\
         /* Vertex data: A_j, B1_j (steering), B2_j (yaw moment), slack F_j, Lhat_j (2 x 2),\n\
          * output maps C_j (2 x 2) and steering feedthroughs D_j (2 x 1). */\n\
         static const double LPVEV_A[LPVEV_NV][2][2] = {ca};\n\
         static const double LPVEV_B1[LPVEV_NV][2][1] = {cb};\n\
         static const double LPVEV_B2[LPVEV_NV][2][1] = {cb2};\n\
         static const double LPVEV_F[LPVEV_NV][2][2] = {cf};\n\
         static const double LPVEV_L_HAT[LPVEV_NV][2][2] = {cl};\n\
         static const double LPVEV_CV[LPVEV_NV][2][2] = {ccv};\n\
         static const double LPVEV_D[LPVEV_NV][2][1] = {cd};\n\
         /* Lyapunov matrix P. */\n\
         static const double LPVEV_P[2][2] = {cp};\n\
         /* Switching-gain constants c1_j, c2_j. */\n\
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
        ca = c_array(&slices(&rows(&x.a))),
        cb = c_array(&slices(&rows(&x.b1))),
        cb2 = c_array(&slices(&rows(&x.b2))),
        cf = c_array(&slices(&rows(&x.f))),
        cl = c_array(&slices(&rows(&x.l_hat))),
        ccv = c_array(&slices(&rows(&cv))),
        cd = c_array(&slices(&rows(&dv))),
        cp = matrix(&x.p, "{", "}"),
        c1 = list(&x.c1),
        c2 = list(&x.c2),
    );
    h.push_str(C_WEIGHTS);
    h.push_str(C_SOLVE);
    h.push_str(&C_STEP2.replace("{KAPPA}", form).replace("{STOP}", stop));
    h.push_str(C_KNOWN_MOMENT);
    h.push_str("#endif /* LPVEV_SMO_H */\n");
    Ok(h)
}

/// The Rust module of a two-output sliding-mode observer design.
pub fn rust_module(d: &DetailedDesign) -> Result<String, CliError> {
    let Two { x, cv, dv } = data(d)?;
    let mut s = String::new();
    let _ = write!(
        s,
        "//! Generated by lpvev {ver} from a design file: {theorem}.\n\
         //! The sideslip observer (2.8) with the discontinuous terms (2.16), {sw} form, ε_y = {eps:?};\n\
         //! γ* = {gamma:?}; vx ∈ [{lo}, {hi}] m/s, 4-vertex rectangle in (1/vx, 1/vx²).\n\
         //! State `x̂ = [β̂, r̂]`, input `δ` [rad], measurements `[yaw rate (rad/s), lateral acceleration (m/s²)]`.\n\
         //! Per sample: `step(&mut observer, &eta(vx)?, delta, &[yaw_rate, a_y])`; uses the `lpvev-rt` crate (no_std).\n\n\
         #![allow(clippy::excessive_precision, clippy::unreadable_literal)]\n\n\
         use lpvev_rt::sliding_mode::{{RectangleWeights, SlidingModeData, SlidingModeObserver, SmoStep, Switching}};\n\
         use lpvev_rt::RtError;\n\n\
         {shared}\
         /// `L̂ⱼ` (`L(η) = F(η)⁻¹ L̂(η)`).\npub const L_HAT: [[[f64; 2]; 2]; NV] = {rl};\n\
         /// Output maps `Cⱼ` (yaw rate, lateral acceleration).\npub const CV: [[[f64; 2]; 2]; NV] = {rcv};\n\
         /// Steering feedthroughs `Dⱼ`.\npub const D: [[[f64; 1]; 2]; NV] = {rd};\n\n\
         /// The observer data with the step `h` [s] (`c` is the first vertex's `C`; the step\n\
         /// replaces it by `C(η)`).\n\
         pub fn data(h: f64) -> SlidingModeData<f64, 2, 1, 2, NV> {{\n    \
         SlidingModeData {{\n        a: A,\n        b1: B1,\n        f: F,\n        l_hat: L_HAT,\n        \
         c: CV[0],\n        p: P,\n        c1: C1,\n        c2: C2,\n        h,\n        switching: SWITCHING,\n    }}\n}}\n\n\
         /// The observer (step `h` [s]) from `x̂ = 0`.\n\
         pub fn observer(h: f64) -> Result<SlidingModeObserver<f64, 2, 1, 2, NV>, RtError> {{\n    \
         SlidingModeObserver::new(data(h), [0.0; 2])\n}}\n\n\
         /// One step: `y − D(η)δ`, then the step with `C(η)`.\n\
         pub fn step(\n    observer: &mut SlidingModeObserver<f64, 2, 1, 2, NV>,\n    eta: &[f64; NV],\n    \
         delta: f64,\n    y: &[f64; 2],\n) -> Result<SmoStep<f64, 2>, RtError> {{\n    \
         let y = lpvev_rt::feedthrough::remove_feedthrough(&D, eta, &[delta], y)?;\n    \
         observer.step_scheduled_output(eta, &CV, &[delta], &y)\n}}\n",
        ver = env!("CARGO_PKG_VERSION"),
        theorem = d.theorem,
        sw = switching_name(x.switching),
        eps = x.eps_y,
        gamma = d.gamma,
        lo = num(x.v_min),
        hi = num(x.v_max),
        shared = rust_shared(d, &x),
        rl = rs_array(&slices(&rows(&x.l_hat))),
        rcv = rs_array(&slices(&rows(&cv))),
        rd = rs_array(&slices(&rows(&dv))),
    );
    Ok(s)
}
