//! The kinematic blend around an observer's FMU (`kinematic_blend` in
//! the design file, docs/theory/kinematic_blend.md#filter and
//! #roll-online), as `lpvev replay` runs it
//! (`crate::recipe::kinematic::Kinematic`): each `fmi2DoStep(t, h)`
//!
//! 1. with the roll-gravity correction, the reading `a_m` becomes
//!    `(a_m − g sin φ̂)/cos φ̂` at the roll estimate reached so far
//!    (`RollGravity::corrected`) and the roll filter takes its step with
//!    `a_m` and the `roll_rate` input held over `h` (`RollGravity::step`);
//! 2. the blend takes its step (`KinematicBlend::step`) with the
//!    observer's `β̂ₐ(t)`, the (corrected) reading, the yaw rate and the
//!    speed held, started at the first step from `β̂ₐ` at the first speed
//!    (`lpvev_blend_init` of the header); with a GNSS anchor
//!    (`kinematic_blend.gnss`) the fusion replaces it, started likewise
//!    (`lpvev_gnss_init`): at the first step and at each step whose
//!    `gnss_lateral_velocity` input differs from its value at the
//!    previous step, a sample of that value and of age `gnss_latency` is
//!    fused first (`GnssFusion::fuse`, the header's `lpvev_gnss_fuse`),
//!    as `lpvev replay` takes a `[gnss]` column, then the fusion takes
//!    its step (`GnssFusion::step`);
//! 3. the inner observer takes its step with the (corrected) reading
//!    (`lpvev_fmu_inner_step` of the observer's block).
//!
//! The header's `lpvev_blend_step`, `lpvev_gnss_step`,
//! `lpvev_roll_corrected` and `lpvev_roll_step` take `exp`, `sin` and
//! `cos` from the C library; the
//! FMU's copies of them here take `lpvev-rt`'s
//! ([`crate::fmu::libm_c`]), the same operations otherwise, with the
//! header's constants.
//!
//! A step that fails anywhere leaves every state unchanged.  The outputs
//! are the blended `β̂ = v_y / max(v_x, v_min)` at the speed of the last
//! step (the observer's `β̂ₐ` before the first), the observer's `r̂` and
//! its `β̂ₐ` (`sideslip_observer`, replay's `beta_observer_rad`).

use std::fmt::Write as _;

use super::Variables;
use crate::fmu::libm_c;
use crate::recipe::kinematic::{c_gnss_step, BlendJson};

/// The block state: `x̂[2]` of the observer, then `v_y`, the blended
/// `β̂`, whether the blend has started (0 or 1), the roll filter's
/// `{φ̂, b̂}` and the `gnss_lateral_velocity` input of the last step; with
/// a GNSS anchor the fusion's state is the data's `gnss` ([`member`]).
pub(super) const STATE: usize = 8;

/// The member of the block data beside `state`: the header's
/// `lpvev_gnss_state` of a design with a GNSS anchor.
pub(super) fn member(b: &BlendJson) -> &'static str {
    if b.gnss.is_some() {
        "    lpvev_gnss_state gnss;\n"
    } else {
        ""
    }
}

/// The `roll_rate` input of a design with the roll-gravity correction,
/// `gnss_lateral_velocity` and `gnss_latency` of one with a GNSS anchor.
pub(super) fn inputs(v: &mut Variables, b: &BlendJson) {
    if b.roll_gravity.is_some() {
        v.input(
            "roll_rate",
            "rad/s",
            "measured roll rate p_m (roll-rate gyro) of the roll-gravity correction of the lateral acceleration",
        );
    }
    if b.gnss.is_some() {
        v.input(
            "gnss_lateral_velocity",
            "m/s",
            "the GNSS receiver's lateral velocity in the body axes, held between samples: the first step and each step at which it changes carry a new sample",
        );
        v.input(
            "gnss_latency",
            "s",
            "the age of a new GNSS sample's measurement at the step it arrives at (>= 0)",
        );
    }
}

/// The outputs of a blended observer.
pub(super) fn outputs(v: &mut Variables) {
    v.output(
        "sideslip_hat",
        Some("rad"),
        "blended sideslip angle beta_hat = v_y / max(v_x, v_min) (the observer's before the first step)",
    );
    v.output("yaw_rate_hat", Some("rad/s"), "estimated yaw rate r_hat");
    v.output(
        "sideslip_observer",
        Some("rad"),
        "the observer's own sideslip estimate beta_a, the blend's anchor",
    );
}

/// `lpvev_fmu_outputs` and `lpvev_fmu_advance` of a blended observer,
/// after the observer's `lpvev_fmu_inner_step`.
pub(super) fn c(b: &BlendJson) -> String {
    let (roll_first, roll_commit) = if b.roll_gravity.is_some() {
        (
            "    roll[0] = d->state[5];\n    roll[1] = d->state[6];\n    \
             if (lpvev_fmu_roll_corrected(roll, ay_m, &ay)) return -1;\n    \
             if (lpvev_fmu_roll_step(roll, ay_m, d->r[LPVEV_FMU_R_ROLL_RATE], h)) return -1;\n",
            "    d->state[5] = roll[0];\n    d->state[6] = roll[1];\n",
        )
    } else {
        ("    ay = ay_m;\n    (void)roll;\n", "")
    };
    let mut s = String::from(libm_c::LIBM);
    let (anchor_step, gnss_commit) = if b.gnss.is_some() {
        s.push_str("\n/* GnssFusion::step (the header's lpvev_gnss_step with lpvev_fmu_exp). */\n");
        s.push_str(&c_gnss_step(
            "static int lpvev_fmu_gnss_step",
            "lpvev_fmu_exp",
        ));
        (GNSS_ADVANCE, "    d->gnss = g;\n    d->state[7] = vg;\n")
    } else {
        s.push_str(BLEND_STEP);
        (BLEND_ADVANCE, "")
    };
    if b.roll_gravity.is_some() {
        s.push_str(ROLL_STEP);
    }
    s.push_str(BLEND_OUTPUTS);
    let _ = write!(
        s,
        "/* One interval: the roll correction, the blend with the observer's beta_a(t), the observer\n   \
         (crate::recipe::kinematic::Kinematic::advance). */\n\
         static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {{\n    \
         const double ay_m = d->r[LPVEV_FMU_R_LATERAL_ACCELERATION];\n    \
         const double vx = d->r[LPVEV_FMU_R_SPEED];\n    \
         double x[2], roll[2] = {{0.0, 0.0}}, ay, vy = d->state[2], beta, anchor;\n    \
         if (!isfinite(ay_m)) return -1;\n\
         {roll_first}    \
         x[0] = d->state[0];\n    x[1] = d->state[1];\n    anchor = x[0];\n\
         {anchor_step}    \
         if (lpvev_fmu_inner_step(d, x, ay, h)) return -1;\n    \
         d->state[0] = x[0];\n    d->state[1] = x[1];\n    \
         d->state[2] = vy;\n    d->state[3] = beta;\n    d->state[4] = 1.0;\n\
         {roll_commit}{gnss_commit}    return 0;\n}}\n"
    );
    s
}

/// The blend's step in `lpvev_fmu_advance`: `vy` and `beta` from the
/// observer's `anchor` (`KinematicBlend::{new, step, sideslip}`).
const BLEND_ADVANCE: &str = "    \
    if (d->state[4] == 0.0 && lpvev_blend_init(&vy, anchor, vx)) return -1;
    if (lpvev_fmu_blend_step(&vy, anchor, ay, d->r[LPVEV_FMU_R_YAW_RATE], vx, h)) return -1;
    if (lpvev_blend_sideslip(vy, vx, &beta)) return -1;
";

/// The GNSS fusion's step in `lpvev_fmu_advance`, on a copy `g` of the
/// data's: started from the observer's `anchor` at the first step, the
/// sample fused at the first step and when `gnss_lateral_velocity`
/// changes, the step, `vy` and `beta` (`GnssFusion::{new, fuse, step,
/// sideslip}`, `Runtime::advance` of `crate::recipe::kinematic`).
const GNSS_ADVANCE: &str = "    \
    lpvev_gnss_state g = d->gnss;
    const double vg = d->r[LPVEV_FMU_R_GNSS_LATERAL_VELOCITY];
    if (d->state[4] == 0.0 && lpvev_gnss_init(&g, anchor, vx)) return -1;
    if ((d->state[4] == 0.0 || vg != d->state[7]) && lpvev_gnss_fuse(&g, vg, d->r[LPVEV_FMU_R_GNSS_LATENCY]))
        return -1;
    if (lpvev_fmu_gnss_step(&g, anchor, ay, d->r[LPVEV_FMU_R_YAW_RATE], vx, h)) return -1;
    if (lpvev_gnss_sideslip(&g, vx, &beta)) return -1;
    vy = g.vy;
";

const BLEND_OUTPUTS: &str = r#"
/* The outputs: the blended beta_hat (the observer's before the first step), r_hat, beta_a. */
static int lpvev_fmu_outputs(lpvev_fmu_data *d) {
    d->r[LPVEV_FMU_R_SIDESLIP_HAT] = d->state[4] != 0.0 ? d->state[3] : d->state[0];
    d->r[LPVEV_FMU_R_YAW_RATE_HAT] = d->state[1];
    d->r[LPVEV_FMU_R_SIDESLIP_OBSERVER] = d->state[0];
    return 0;
}

"#;

/// `lpvev_rt::kinematic::KinematicBlend::step` (the header's
/// `lpvev_blend_step` with `lpvev_fmu_exp`).
const BLEND_STEP: &str = r#"
/* KinematicBlend::step: vy = phi vy + (1 - phi) (v beta_a + (ay / s - v r) / k), phi = exp(-k h). */
static int lpvev_fmu_blend_step(double *vy, double beta_a, double ay, double r, double vx, double h) {
    double v, phi, target, next;
    if (!isfinite(beta_a) || !isfinite(ay) || !isfinite(r) || !isfinite(vx) || !isfinite(h) || !(h > 0.0))
        return -1;
    v = lpvev_blend_speed(vx);
    phi = lpvev_fmu_exp(-(LPVEV_BLEND_K * h));
    target = v * beta_a + (ay / LPVEV_BLEND_SCALE - v * r) / LPVEV_BLEND_K;
    next = phi * *vy + (1.0 - phi) * target;
    if (!isfinite(next)) return -1;
    *vy = next;
    return 0;
}
"#;

/// `lpvev_rt::roll_gravity::RollGravity::{corrected, step}` (the
/// header's `lpvev_roll_corrected`, `lpvev_roll_step` with
/// `lpvev_fmu_sin`, `lpvev_fmu_cos`, `lpvev_fmu_exp`).
const ROLL_STEP: &str = r#"
/* RollGravity::corrected: (ay_m - g sin phi) / cos phi. */
static int lpvev_fmu_roll_corrected(const double roll[2], double ay_m, double *ay) {
    if (!isfinite(ay_m)) return -1;
    *ay = (ay_m - LPVEV_ROLL_G * lpvev_fmu_sin(roll[0])) / lpvev_fmu_cos(roll[0]);
    return 0;
}

/* RollGravity::step: the exact hold of {phi_hat, b_hat} with ay_m and p_m held over h. */
static int lpvev_fmu_roll_step(double roll[2], double ay_m, double p_m, double h) {
    double w = LPVEV_ROLL_W, roll_eq, bias_eq, d_roll, d_bias, e, phi, b;
    if (!isfinite(ay_m) || !isfinite(p_m) || !isfinite(h) || !(h > 0.0)) return -1;
    roll_eq = LPVEV_ROLL_K * ay_m;
    bias_eq = p_m;
    d_roll = roll[0] - roll_eq;
    d_bias = roll[1] - bias_eq;
    e = lpvev_fmu_exp(-(w * h));
    phi = roll_eq + e * ((1.0 - w * h) * d_roll - h * d_bias);
    b = bias_eq + e * (w * w * h * d_roll + (1.0 + w * h) * d_bias);
    if (!isfinite(phi) || !isfinite(b)) return -1;
    roll[0] = phi;
    roll[1] = b;
    return 0;
}
"#;
