//! The step of the chapter-2 sliding-mode observer of the yaw rate and
//! the lateral acceleration in the FMU (docs/theory/ch2.md#measurements):
//! `OnlineSmo`'s two-output step as `lpvev replay` runs it, the
//! operations of `lpvev_rt::feedthrough::remove_feedthrough` then
//! `lpvev_rt::sliding_mode::SlidingModeObserver::step_exact_scheduled_output_with_known_input`
//! in the same order: the scheduled `C(α̂)`, `W(α̂) = P⁻¹C(α̂)ᵀ` and
//! `CW(α̂)`, the exact hold of `A(α̂) − L(α̂)C(α̂)` with the known yaw
//! moment through `B₂(α̂)`, the injection implicit over `h` as the 2 × 2
//! system `(I + hκ CW) z = y − C r`, the dead-zone stop.  The exported
//! header's own `lpvev_smo_step` is the Euler form and is not used.

use crate::fmu::exact_c;
use crate::recipe::sliding_mode_observer::online::SmoFileData;
use crate::recipe::sliding_mode_observer::SwitchingForm;

/// `lpvev_fmu_inner_step` of the two-output observer of `x` (its
/// switching form).
pub(super) fn inner_step(x: &SmoFileData<2>) -> String {
    let mut c = String::from(exact_c::ZOH);
    c.push('\n');
    c.push_str(exact_c::SOLVE);
    let gain = match x.switching {
        SwitchingForm::DeadZone => {
            "    kappa = sqrt(n2) > LPVEV_EPS_Y ? c / ((1.0 + 1.0) * n2) : 0.0;\n"
        }
        SwitchingForm::BoundaryLayer => {
            "    kappa = c / ((1.0 + 1.0) * (n2 > LPVEV_EPS_Y * LPVEV_EPS_Y ? n2 : LPVEV_EPS_Y * LPVEV_EPS_Y));\n"
        }
        SwitchingForm::Off => "    kappa = 0.0;\n    (void)c;\n",
    };
    c.push_str(HEAD);
    c.push_str(gain);
    c.push_str(INJECT);
    if x.switching == SwitchingForm::DeadZone {
        c.push_str(DEAD_ZONE);
    }
    c.push_str(TAIL);
    c
}

/// Up to the switching gain `kappa` (`OnlineSmo::step`, `Block::step`,
/// `held_known_input`, `scheduled` and `step_inner` with `zoh_free`).
const HEAD: &str = r#"/* x_hat(t + h) from x_hat(t) = x with the lateral acceleration ay: the two-output
   SlidingModeObserver::step_exact_scheduled_output_with_known_input of lpvev-rt. */
static int lpvev_fmu_inner_step(lpvev_fmu_data *d, double x[2], double ay, double h) {
    const double vx = d->r[LPVEV_FMU_R_SPEED], delta = d->r[LPVEV_FMU_R_STEERING];
    const double mz = d->r[LPVEV_FMU_R_YAW_MOMENT];
    double alpha[LPVEV_NV], y[2], a[2][2], b1[2][1], b2[2][1], f[2][2], lh[2][2], l[2][2];
    double cb[2][2], ct[2][2], w[2][2], cw[2][2], m[2][2], phi[2][2], psi[2][2];
    double bw[2], bu[2], ly[2], g[2], px[2], pg[2], rhs[2], next[2], ey[2];
    double n2, c1 = 0.0, c2 = 0.0, xx, c, kappa;
    int i, j, k;
    if (!isfinite(mz)) return -1;
    if (lpvev_weights(vx, alpha)) return -1;
    y[0] = d->r[LPVEV_FMU_R_YAW_RATE];
    y[1] = ay;
    if (!isfinite(delta) || !lpvev_fmu_all_finite(2, y)) return -1;
    /* y - D(alpha) delta (feedthrough::remove_feedthrough). */
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) {
            double s = 0.0;
            s += LPVEV_D[j][i][0] * delta;
            y[i] -= alpha[j] * s;
        }
    if (!lpvev_fmu_all_finite(2, y)) return -1;
    if (!(isfinite(h) && h > 0.0)) return -1;
    /* B2(alpha) M_z, held over the step. */
    memset(b2, 0, sizeof b2);
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) b2[i][0] += alpha[j] * LPVEV_B2[j][i][0];
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        s += b2[i][0] * mz;
        bw[i] = s;
    }
    if (!lpvev_fmu_all_finite(2, bw)) return -1;
    /* C(alpha), W = P^-1 C(alpha)^T, CW = C(alpha) W. */
    memset(cb, 0, sizeof cb);
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) cb[i][k] += alpha[j] * LPVEV_CV[j][i][k];
    for (i = 0; i < 2; ++i)
        for (j = 0; j < 2; ++j) ct[i][j] = cb[j][i];
    if (lpvev_fmu_solve(2, 2, &LPVEV_P[0][0], &ct[0][0], &w[0][0])) return -1;
    for (i = 0; i < 2; ++i)
        for (j = 0; j < 2; ++j) {
            double s = 0.0;
            for (k = 0; k < 2; ++k) s += w[k][j] * cb[i][k];
            cw[i][j] = s;
        }
    if (!lpvev_fmu_all_finite(4, &cw[0][0])) return -1;
    /* A(alpha), B1(alpha), L(alpha) = F(alpha)^-1 Lhat(alpha). */
    memset(a, 0, sizeof a);
    memset(b1, 0, sizeof b1);
    memset(f, 0, sizeof f);
    memset(lh, 0, sizeof lh);
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) a[i][k] += alpha[j] * LPVEV_A[j][i][k];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) b1[i][0] += alpha[j] * LPVEV_B1[j][i][0];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) f[i][k] += alpha[j] * LPVEV_F[j][i][k];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) lh[i][k] += alpha[j] * LPVEV_L_HAT[j][i][k];
    if (lpvev_fmu_solve(2, 2, &f[0][0], &lh[0][0], &l[0][0])) return -1;
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        for (k = 0; k < 2; ++k) s += cb[i][k] * x[k];
        ey[i] = y[i] - s;
    }
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        s += b1[i][0] * delta;
        bu[i] = s;
    }
    /* The free step r = Phi x + Psi (B1 delta + L y + B2 M_z), M = A - L C. */
    for (i = 0; i < 2; ++i)
        for (j = 0; j < 2; ++j) {
            double s = 0.0;
            for (k = 0; k < 2; ++k) s += l[i][k] * cb[k][j];
            m[i][j] = a[i][j] - s;
        }
    lpvev_fmu_zoh(2, &m[0][0], h, &phi[0][0], &psi[0][0]);
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        for (k = 0; k < 2; ++k) s += l[i][k] * y[k];
        ly[i] = s;
    }
    for (i = 0; i < 2; ++i) g[i] = bu[i] + ly[i] + bw[i];
    for (i = 0; i < 2; ++i) {
        double s = 0.0, t = 0.0;
        for (j = 0; j < 2; ++j) s += phi[i][j] * x[j];
        for (j = 0; j < 2; ++j) t += psi[i][j] * g[j];
        px[i] = s;
        pg[i] = t;
    }
    for (i = 0; i < 2; ++i) rhs[i] = px[i] + pg[i];
    /* kappa = (c1(alpha) + c2(alpha) x'x) / (2 e_y'e_y). */
    n2 = 0.0;
    for (i = 0; i < 2; ++i) n2 += ey[i] * ey[i];
    for (j = 0; j < LPVEV_NV; ++j) {
        c1 += alpha[j] * LPVEV_C1[j];
        c2 += alpha[j] * LPVEV_C2[j];
    }
    xx = 0.0;
    for (i = 0; i < 2; ++i) xx += x[i] * x[i];
    c = c1 + c2 * xx;
"#;

/// The implicit injection (`inject`) up to the dead-zone stop.
const INJECT: &str = r#"    if (!isfinite(kappa)) return -1;
    next[0] = rhs[0];
    next[1] = rhs[1];
    if (kappa > 0.0) {
        const double hk = h * kappa;
        double mm[2][2], rr[2], z[2], zv[2], implicit[2];
        for (i = 0; i < 2; ++i) {
            double cr = 0.0;
            for (k = 0; k < 2; ++k) cr += cb[i][k] * rhs[k];
            for (j = 0; j < 2; ++j) mm[i][j] = hk * cw[i][j];
            mm[i][i] += 1.0;
            rr[i] = y[i] - cr;
        }
        if (lpvev_fmu_solve(2, 1, &mm[0][0], rr, z)) return -1;
        for (i = 0; i < 2; ++i) zv[i] = hk * z[i];
        for (i = 0; i < 2; ++i) {
            double s = 0.0;
            for (k = 0; k < 2; ++k) s += w[i][k] * zv[k];
            implicit[i] = rhs[i] + s;
        }
        next[0] = implicit[0];
        next[1] = implicit[1];
"#;

/// The dead-zone stop (`stop_at_dead_zone`) with vectors of two.
const DEAD_ZONE: &str = r#"        {
            double e0[2], e1[2], dd[2], d00 = 0.0, d11 = 0.0, eps2, qa = 0.0, qb = 0.0, q0 = 0.0;
            double disc, theta;
            for (i = 0; i < 2; ++i) {
                double cf = 0.0, ci = 0.0;
                for (k = 0; k < 2; ++k) cf += cb[i][k] * rhs[k];
                for (k = 0; k < 2; ++k) ci += cb[i][k] * implicit[k];
                e0[i] = y[i] - cf;
                e1[i] = y[i] - ci;
            }
            eps2 = LPVEV_EPS_Y * LPVEV_EPS_Y;
            for (i = 0; i < 2; ++i) d00 += e0[i] * e0[i];
            for (i = 0; i < 2; ++i) d11 += e1[i] * e1[i];
            if (d00 <= eps2) {
                next[0] = rhs[0];
                next[1] = rhs[1];
            } else if (!(d11 >= eps2)) {
                for (i = 0; i < 2; ++i) dd[i] = e1[i] - e0[i];
                for (i = 0; i < 2; ++i) qa += dd[i] * dd[i];
                for (i = 0; i < 2; ++i) qb += e0[i] * dd[i];
                for (i = 0; i < 2; ++i) q0 += e0[i] * e0[i];
                q0 -= eps2;
                disc = qb * qb - qa * q0;
                if (!(disc > 0.0)) disc = 0.0;
                theta = qa > 0.0 ? lpvev_clip((-qb - sqrt(disc)) / qa, 0.0, 1.0) : 1.0;
                for (i = 0; i < 2; ++i) next[i] = rhs[i] + theta * (implicit[i] - rhs[i]);
            }
        }
"#;

const TAIL: &str = r#"    }
    if (!(lpvev_fmu_all_finite(2, next) && lpvev_fmu_all_finite(2, ey))) return -1;
    x[0] = next[0];
    x[1] = next[1];
    return 0;
}
"#;
