//! The chapter-2 sliding-mode observer's FMU: the yaw rate measured
//! (here), or the yaw rate and the lateral acceleration
//! ([`super::sliding_mode_two`]), either inside its kinematic blend
//! ([`super::blend`]) when the design has one.

use std::path::Path;

use super::{observer_block, Block};
use crate::error::CliError;
use crate::fmu::exact_c;
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::sliding_mode_observer::SwitchingForm;

/// The chapter-2 sliding-mode observer as `lpvev replay` runs it
/// (`OnlineSmo`, blended by `Kinematic`): `α̂` from the speed, the exact
/// hold of the Luenberger part with the known yaw moment through `B₂`,
/// the switching injection taken implicitly over `h` with the dead-zone
/// stop.
pub(crate) fn sliding_mode_observer(d: &DetailedDesign, design: &Path) -> Result<Block, CliError> {
    use crate::recipe::sliding_mode_observer::online::{smo_data, smo_outputs};
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    let two = smo_outputs(d).map_err(input)?.len() == 2;
    let kinematic = crate::recipe::sliding_mode_observer::kinematic_blend(d);
    if kinematic.is_some() && !two {
        return Err(crate::recipe::kinematic::refuse_export(design));
    }
    let inner = if two {
        super::sliding_mode_two::inner_step(&smo_data::<2>(d).map_err(input)?)
    } else {
        inner_step(smo_data::<1>(d).map_err(input)?.switching)
    };
    let (variables, c) = observer_block(two, kinematic.as_ref(), &inner);
    let blended = if kinematic.is_some() {
        ", blended with the kinematics"
    } else {
        ""
    };
    Ok(Block {
        name: "lpvev sliding-mode observer (sliding_mode_observer)".into(),
        description: format!(
            "Gain-scheduled sliding-mode sideslip observer{blended}: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables,
        feedthrough: false,
        c,
    })
}

/// `lpvev_fmu_inner_step` of the one-output observer with the switching
/// form `switching`.
fn inner_step(switching: SwitchingForm) -> String {
    let mut c = String::from(exact_c::ZOH);
    c.push('\n');
    c.push_str(exact_c::SOLVE);
    let gain = match switching {
        SwitchingForm::DeadZone => {
            "    kappa = sqrt(n2) > LPVEV_EPS_Y ? c / ((1.0 + 1.0) * n2) : 0.0;\n"
        }
        SwitchingForm::BoundaryLayer => {
            "    kappa = c / ((1.0 + 1.0) * (n2 > LPVEV_EPS_Y * LPVEV_EPS_Y ? n2 : LPVEV_EPS_Y * LPVEV_EPS_Y));\n"
        }
        SwitchingForm::Off => "    kappa = 0.0;\n    (void)c;\n",
    };
    c.push_str(SMO_HEAD);
    c.push_str(gain);
    c.push_str(SMO_INJECT);
    if switching == SwitchingForm::DeadZone {
        c.push_str(SMO_DEAD_ZONE);
    }
    c.push_str(SMO_TAIL);
    c
}

/// The sliding-mode step in C up to the switching gain `kappa`
/// (`SlidingModeObserver::step_inner` with `zoh_free`).
const SMO_HEAD: &str = r#"/* x_hat(t + h) from x_hat(t) = x: SlidingModeObserver::step_exact_with_known_input of lpvev-rt. */
static int lpvev_fmu_inner_step(lpvev_fmu_data *d, double x[2], double ay, double h) {
    const double vx = d->r[LPVEV_FMU_R_SPEED], delta = d->r[LPVEV_FMU_R_STEERING];
    const double y = d->r[LPVEV_FMU_R_YAW_RATE], mz = d->r[LPVEV_FMU_R_YAW_MOMENT];
    double alpha[LPVEV_NV], a[2][2], b1[2][1], b2[2][1], f[2][2], lh[2][1], l[2][1], ct[2][1];
    double w[2][1], cw, m[2][2], phi[2][2], psi[2][2], bw[2], bu[2], ly[2], g[2], px[2], pg[2];
    double rhs[2], next[2], cx, ey, n2, c1 = 0.0, c2 = 0.0, xx, c, kappa;
    int i, j, k;
    (void)ay;
    if (!isfinite(mz)) return -1;
    if (lpvev_weights(vx, alpha)) return -1;
    if (!(isfinite(h) && h > 0.0) || !isfinite(delta) || !isfinite(y)) return -1;
    memset(a, 0, sizeof a);
    memset(b1, 0, sizeof b1);
    memset(b2, 0, sizeof b2);
    memset(f, 0, sizeof f);
    memset(lh, 0, sizeof lh);
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) b2[i][0] += alpha[j] * LPVEV_B2[j][i][0];
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        s += b2[i][0] * mz;
        bw[i] = s;
    }
    if (!lpvev_fmu_all_finite(2, bw)) return -1;
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) a[i][k] += alpha[j] * LPVEV_A[j][i][k];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) b1[i][0] += alpha[j] * LPVEV_B1[j][i][0];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) f[i][k] += alpha[j] * LPVEV_F[j][i][k];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) lh[i][0] += alpha[j] * LPVEV_L_HAT[j][i][0];
    if (lpvev_fmu_solve(2, 1, &f[0][0], &lh[0][0], &l[0][0])) return -1;
    /* W = P^-1 C^T and C W, as SlidingModeObserver::new computes them. */
    ct[0][0] = LPVEV_C[0][0];
    ct[1][0] = LPVEV_C[0][1];
    if (lpvev_fmu_solve(2, 1, &LPVEV_P[0][0], &ct[0][0], &w[0][0])) return -1;
    cw = 0.0;
    for (k = 0; k < 2; ++k) cw += LPVEV_C[0][k] * w[k][0];
    cx = 0.0;
    for (k = 0; k < 2; ++k) cx += LPVEV_C[0][k] * x[k];
    ey = y - cx;
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        s += b1[i][0] * delta;
        bu[i] = s;
    }
    for (i = 0; i < 2; ++i)
        for (j = 0; j < 2; ++j) {
            double s = 0.0;
            s += l[i][0] * LPVEV_C[0][j];
            m[i][j] = a[i][j] - s;
        }
    lpvev_fmu_zoh(2, &m[0][0], h, &phi[0][0], &psi[0][0]);
    for (i = 0; i < 2; ++i) {
        double s = 0.0;
        s += l[i][0] * y;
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
    n2 = 0.0;
    n2 += ey * ey;
    for (j = 0; j < LPVEV_NV; ++j) {
        c1 += alpha[j] * LPVEV_C1[j];
        c2 += alpha[j] * LPVEV_C2[j];
    }
    xx = 0.0;
    for (i = 0; i < 2; ++i) xx += x[i] * x[i];
    c = c1 + c2 * xx;
"#;

/// The implicit injection over `h` (`inject`), up to the dead-zone stop.
const SMO_INJECT: &str = r#"    if (!isfinite(kappa)) return -1;
    next[0] = rhs[0];
    next[1] = rhs[1];
    if (kappa > 0.0) {
        const double hk = h * kappa;
        double cr = 0.0, mm, rr, z, zv, implicit[2];
        for (k = 0; k < 2; ++k) cr += LPVEV_C[0][k] * rhs[k];
        mm = hk * cw;
        mm += 1.0;
        rr = y - cr;
        if (lpvev_fmu_solve(1, 1, &mm, &rr, &z)) return -1;
        zv = hk * z;
        for (i = 0; i < 2; ++i) {
            double s = 0.0;
            s += w[i][0] * zv;
            implicit[i] = rhs[i] + s;
        }
        next[0] = implicit[0];
        next[1] = implicit[1];
"#;

/// The dead-zone stop (`stop_at_dead_zone`): the implicit step is cut
/// where `|e_y|` reaches `ε_y`.
const SMO_DEAD_ZONE: &str = r#"        {
            double cf = 0.0, ci = 0.0, e0, e1, dd, qa, qb, q0, disc, theta, eps2, d00, d11;
            for (k = 0; k < 2; ++k) cf += LPVEV_C[0][k] * rhs[k];
            for (k = 0; k < 2; ++k) ci += LPVEV_C[0][k] * implicit[k];
            e0 = y - cf;
            e1 = y - ci;
            eps2 = LPVEV_EPS_Y * LPVEV_EPS_Y;
            d00 = 0.0;
            d00 += e0 * e0;
            d11 = 0.0;
            d11 += e1 * e1;
            if (d00 <= eps2) {
                next[0] = rhs[0];
                next[1] = rhs[1];
            } else if (!(d11 >= eps2)) {
                dd = e1 - e0;
                qa = 0.0;
                qa += dd * dd;
                qb = 0.0;
                qb += e0 * dd;
                q0 = 0.0;
                q0 += e0 * e0;
                q0 -= eps2;
                disc = qb * qb - qa * q0;
                if (!(disc > 0.0)) disc = 0.0;
                theta = qa > 0.0 ? lpvev_clip((-qb - sqrt(disc)) / qa, 0.0, 1.0) : 1.0;
                for (i = 0; i < 2; ++i) next[i] = rhs[i] + theta * (implicit[i] - rhs[i]);
            }
        }
"#;

const SMO_TAIL: &str = r#"    }
    if (!(lpvev_fmu_all_finite(2, next) && isfinite(ey))) return -1;
    x[0] = next[0];
    x[1] = next[1];
    return 0;
}
"#;
