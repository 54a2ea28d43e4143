//! The controllers' FMUs: the exported header's step at the inputs set
//! (chapters 1, 6, 7), and the chapter-5 dynamic output feedback with its
//! state held exactly over each step.

use super::{data_c, Block, NO_CHECK, STATIC_ADVANCE};
use crate::fmu::exact_c;
use crate::fmu::variables::{Causality, Type, Variables};
use crate::recipe::design_file::{BicycleDesign, DetailedDesign};

fn saturated_output(v: &mut Variables) {
    v.add(
        "saturated",
        Type::Boolean,
        Causality::Output,
        None,
        0.0,
        "true when the command is at its limit",
    );
}

pub(super) fn state_feedback(d: &BicycleDesign) -> Block {
    let mut v = Variables::default();
    v.input(
        "speed",
        "m/s",
        "measured longitudinal speed vx, the scheduling parameter",
    );
    v.input("sideslip", "rad", "sideslip angle beta fed back");
    v.input("yaw_rate", "rad/s", "yaw rate r fed back");
    v.add(
        "yaw_moment_limit",
        Type::Real,
        Causality::Parameter,
        Some("N.m"),
        1.0e6,
        "bound on |M_z| (the actuators' yaw-moment capacity; finite, > 0)",
    );
    v.output(
        "yaw_moment",
        Some("N.m"),
        "yaw-moment command M_z = sat(K(eta) [beta, r])",
    );
    saturated_output(&mut v);
    let mut c = data_c(&v, 0);
    c.push_str(
        "static int lpvev_fmu_check(const lpvev_fmu_data *d) {\n    \
         const double lim = d->r[LPVEV_FMU_R_YAW_MOMENT_LIMIT];\n    \
         return isfinite(lim) && lim > 0.0 ? 0 : -1;\n}\n\n\
         static int lpvev_fmu_outputs(lpvev_fmu_data *d) {\n    \
         const double lim = d->r[LPVEV_FMU_R_YAW_MOMENT_LIMIT];\n    \
         const double z[LPVEV_NX] = {d->r[LPVEV_FMU_R_SIDESLIP], d->r[LPVEV_FMU_R_YAW_RATE]};\n    \
         double eta[LPVEV_NV], mz;\n    int saturated;\n    \
         if (lpvev_weights(d->r[LPVEV_FMU_R_SPEED], eta)) return -1;\n    \
         if (lpvev_feedback_step(eta, z, -lim, lim, &mz, &saturated)) return -1;\n    \
         d->r[LPVEV_FMU_R_YAW_MOMENT] = mz;\n    d->b[LPVEV_FMU_B_SATURATED] = saturated;\n    \
         return 0;\n}\n\n",
    );
    c.push_str(STATIC_ADVANCE);
    Block {
        name: format!("lpvev state feedback ({})", d.recipe),
        description: format!(
            "Gain-scheduled yaw-moment state feedback: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: true,
        c,
    }
}

pub(crate) fn delayed_feedback(d: &DetailedDesign) -> Block {
    let mut v = Variables::default();
    v.input("lateral_error", "m", "lateral path error e");
    v.input("heading_error", "rad", "heading error e_psi");
    v.input("sideslip", "rad", "sideslip angle beta");
    v.input("yaw_rate", "rad/s", "yaw rate r");
    v.output(
        "steering",
        Some("rad"),
        "road-wheel steering command delta_f = sat(K [e, e_psi, beta, r])",
    );
    saturated_output(&mut v);
    let mut c = data_c(&v, 0);
    c.push_str(NO_CHECK);
    c.push_str(
        "static int lpvev_fmu_outputs(lpvev_fmu_data *d) {\n    \
         const double x[LPVEV_NX] = {d->r[LPVEV_FMU_R_LATERAL_ERROR], d->r[LPVEV_FMU_R_HEADING_ERROR],\n                                \
         d->r[LPVEV_FMU_R_SIDESLIP], d->r[LPVEV_FMU_R_YAW_RATE]};\n    \
         double delta;\n    int saturated;\n    \
         if (lpvev_feedback_step(x, &delta, &saturated)) return -1;\n    \
         d->r[LPVEV_FMU_R_STEERING] = delta;\n    d->b[LPVEV_FMU_B_SATURATED] = saturated;\n    \
         return 0;\n}\n\n",
    );
    c.push_str(STATIC_ADVANCE);
    Block {
        name: "lpvev delayed feedback (delayed_feedback)".into(),
        description: format!(
            "Path-following steering state feedback: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: true,
        c,
    }
}

pub(crate) fn input_constrained(d: &DetailedDesign) -> Block {
    let mut v = Variables::default();
    v.input(
        "speed",
        "m/s",
        "measured longitudinal speed vx, the scheduling parameter",
    );
    v.input("sideslip", "rad", "sideslip angle beta");
    v.input("yaw_rate", "rad/s", "yaw rate r");
    v.input(
        "yaw_rate_reference",
        "rad/s",
        "desired yaw rate r_ref (e.g. lpvev_yaw_reference of the header)",
    );
    v.output(
        "yaw_moment",
        Some("N.m"),
        "yaw-moment command M_z = fade(vx) sat(K(eta) [beta, r - r_ref])",
    );
    saturated_output(&mut v);
    let mut c = data_c(&v, 0);
    c.push_str(NO_CHECK);
    c.push_str(
        "static int lpvev_fmu_outputs(lpvev_fmu_data *d) {\n    \
         const double xi[LPVEV_NX] = {d->r[LPVEV_FMU_R_SIDESLIP],\n                                 \
         d->r[LPVEV_FMU_R_YAW_RATE] - d->r[LPVEV_FMU_R_YAW_RATE_REFERENCE]};\n    \
         double mz;\n    int saturated;\n    \
         if (lpvev_yaw_moment(d->r[LPVEV_FMU_R_SPEED], xi, &mz, &saturated)) return -1;\n    \
         d->r[LPVEV_FMU_R_YAW_MOMENT] = mz;\n    d->b[LPVEV_FMU_B_SATURATED] = saturated;\n    \
         return 0;\n}\n\n",
    );
    c.push_str(STATIC_ADVANCE);
    Block {
        name: "lpvev input-constrained feedback (input_constrained)".into(),
        description: format!(
            "Yaw-moment feedback with input saturation: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: true,
        c,
    }
}

pub(crate) fn output_feedback(d: &DetailedDesign) -> Block {
    let mut v = Variables::default();
    v.input(
        "speed",
        "m/s",
        "measured longitudinal speed vx, the scheduling parameter",
    );
    v.input(
        "yaw_rate_error",
        "rad/s",
        "measured yaw-rate error y = r - r_ref",
    );
    v.output(
        "yaw_moment",
        Some("N.m"),
        "controller output u = C_K(eta) x_K + D_K y",
    );
    let mut c = data_c(&v, 2);
    c.push_str(NO_CHECK);
    c.push_str(exact_c::ZOH);
    c.push_str(
        "\n/* u = C_K(eta) x_K + D_K y at the inputs of now (DynamicOutputFeedback::step). */\n\
         static int lpvev_fmu_controller(const lpvev_fmu_data *d, double ak[2][2], double bk[2][1],\n                                \
         double *u) {\n    \
         double eta[LPVEV_NV], ck[1][2], cx = 0.0, dy = 0.0;\n    \
         const double y = d->r[LPVEV_FMU_R_YAW_RATE_ERROR];\n    \
         if (lpvev_weights(d->r[LPVEV_FMU_R_SPEED], eta) || !isfinite(y)) return -1;\n    \
         if (lpvev_controller_at(eta, ak, bk, ck)) return -1;\n    \
         cx += ck[0][0] * d->state[0];\n    cx += ck[0][1] * d->state[1];\n    \
         dy += LPVEV_DK[0][0] * y;\n    *u = cx + dy;\n    \
         return isfinite(*u) ? 0 : -1;\n}\n\n\
         static int lpvev_fmu_outputs(lpvev_fmu_data *d) {\n    \
         double ak[2][2], bk[2][1], u;\n    \
         if (lpvev_fmu_controller(d, ak, bk, &u)) return -1;\n    \
         d->r[LPVEV_FMU_R_YAW_MOMENT] = u;\n    return 0;\n}\n\n\
         /* x_K(t + h) = Phi x_K + Psi B_K y: the exact hold of the frozen controller over h. */\n\
         static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {\n    \
         double ak[2][2], bk[2][1], u, phi[2][2], psi[2][2], gamma[2][1], next[2];\n    \
         const double y = d->r[LPVEV_FMU_R_YAW_RATE_ERROR];\n    int i, j;\n    \
         if (!(isfinite(h) && h > 0.0)) return -1;\n    \
         if (lpvev_fmu_controller(d, ak, bk, &u)) return -1;\n    \
         lpvev_fmu_zoh(2, &ak[0][0], h, &phi[0][0], &psi[0][0]);\n    \
         lpvev_fmu_matmul(2, 2, 1, &psi[0][0], &bk[0][0], &gamma[0][0]);\n    \
         for (i = 0; i < 2; ++i) {\n        double px = 0.0, gy = 0.0;\n        \
         for (j = 0; j < 2; ++j) px += phi[i][j] * d->state[j];\n        \
         gy += gamma[i][0] * y;\n        next[i] = px + gy;\n    }\n    \
         if (!lpvev_fmu_all_finite(2, next)) return -1;\n    \
         d->state[0] = next[0];\n    d->state[1] = next[1];\n    return 0;\n}\n",
    );
    Block {
        name: "lpvev dynamic output feedback (output_feedback)".into(),
        description: format!(
            "Gain-scheduled dynamic output-feedback yaw controller: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: true,
        c,
    }
}
