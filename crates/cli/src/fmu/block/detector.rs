//! The chapter-4 fault detector's FMU.

use std::fmt::Write as _;

use super::{data_c, Block};
use crate::error::CliError;
use crate::fmu::exact_c;
use crate::fmu::variables::{Causality, Type, Variables};
use crate::recipe::design_file::DetailedDesign;

/// The chapter-4 detector: `lpvev_rt::fault_detector::FaultDetector` behind
/// the design vehicle's nominal actuator model, as `lpvev replay` runs it.
/// `fmi2DoStep(t, h)` evaluates the sample of `t` (the residual of the
/// yaw rate against `r̂(t)`, `J` = the mean of the squared residuals so
/// far, the alarm once `t + h` is past the warm-up) and outputs it at
/// `t + h`, then propagates `x̂` and the actuator over `h`.
pub(crate) fn fault_detector(d: &DetailedDesign) -> Result<Block, CliError> {
    let actuator = crate::recipe::fault_detector::online::actuator_of(d)?;
    let mut v = Variables::default();
    v.input(
        "steering",
        "rad",
        "commanded road-wheel steering angle delta_d (through the nominal actuator model)",
    );
    v.input("yaw_rate", "rad/s", "measured yaw rate y = r");
    v.input(
        "speed",
        "m/s",
        "measured longitudinal speed vx, the scheduling parameter (clipped to the design range)",
    );
    v.add(
        "threshold",
        Type::Real,
        Causality::Parameter,
        Some("rad2/s2"),
        1.0e300,
        "alarm threshold J_th of J (finite, >= 0; the default never alarms)",
    );
    v.add(
        "warmup",
        Type::Real,
        Causality::Parameter,
        Some("s"),
        1.0,
        "time after the start before an alarm may be raised (finite, >= 0)",
    );
    v.output(
        "residual",
        Some("rad/s"),
        "residual R_e = y - r_hat of the sample at the step's start",
    );
    v.output(
        "J",
        Some("rad2/s2"),
        "residual evaluation J = mean of R_e^2 over the samples so far",
    );
    v.add(
        "alarm",
        Type::Boolean,
        Causality::Output,
        None,
        0.0,
        "alarm of (4.20): J > threshold after the warm-up",
    );
    // state: x_hat[2], actuator delta, sum of R_e^2, sample count.
    let mut c = data_c(&v, 5);
    let _ = write!(
        c,
        "/* The design vehicle's nominal steering actuator: lag tau [s], rate limit [rad/s]. */\n\
         static const double LPVEV_FMU_ACTUATOR_TAU = {tau};\n\
         static const double LPVEV_FMU_ACTUATOR_RATE_MAX = {rate};\n\n",
        tau = crate::recipe::codegen::num(actuator.tau),
        rate = crate::recipe::codegen::num(actuator.rate_max),
    );
    c.push_str(
        "static int lpvev_fmu_check(const lpvev_fmu_data *d) {\n    \
         const double th = d->r[LPVEV_FMU_R_THRESHOLD], w = d->r[LPVEV_FMU_R_WARMUP];\n    \
         return isfinite(th) && th >= 0.0 && isfinite(w) && w >= 0.0 ? 0 : -1;\n}\n\n",
    );
    c.push_str(exact_c::ZOH);
    c.push('\n');
    c.push_str(exact_c::SOLVE);
    c.push_str(DETECTOR_STEP);
    Ok(Block {
        name: "lpvev fault detector (fault_detector)".into(),
        description: format!(
            "Gain-scheduled actuator fault detector: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: false,
        c,
    })
}

/// The detector's outputs and step in C (`FaultDetector::step`,
/// `Detector::update` with `V = 1`, `ActuatorModel::step`).
const DETECTOR_STEP: &str = r#"
/* The outputs were set by the last step (zero before the first). */
static int lpvev_fmu_outputs(lpvev_fmu_data *d) {
    (void)d;
    return 0;
}

static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {
    const double dd = d->r[LPVEV_FMU_R_STEERING], y = d->r[LPVEV_FMU_R_YAW_RATE];
    const double vx = d->r[LPVEV_FMU_R_SPEED], delta = d->state[2];
    double eta[LPVEV_NV], g[2][2], lt[2][1], l[2][1], a[2][2], b[2][1], phi[2][2], psi[2][2];
    double f[2], next[2], r_hat, res, q, sum, count, j_mean, target, lim, step;
    int i, j, k;
    if (!(isfinite(dd) && isfinite(y) && isfinite(vx) && isfinite(h) && h > 0.0)) return -1;
    if (lpvev_weights(vx, eta)) return -1;
    memset(g, 0, sizeof g);
    memset(lt, 0, sizeof lt);
    memset(a, 0, sizeof a);
    memset(b, 0, sizeof b);
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) g[i][k] += eta[j] * LPVEV_G2[j][i][k];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) lt[i][0] += eta[j] * LPVEV_LT[j][i][0];
    if (lpvev_fmu_solve(2, 1, &g[0][0], &lt[0][0], &l[0][0])) return -1;
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i)
            for (k = 0; k < 2; ++k) a[i][k] += eta[j] * LPVEV_A[j][i][k];
    for (j = 0; j < LPVEV_NV; ++j)
        for (i = 0; i < 2; ++i) b[i][0] += eta[j] * LPVEV_B[j][i][0];
    /* Evaluation of the sample: R_e = y - r_hat, J = mean R_e^2. */
    r_hat = d->state[1];
    res = 0.0;
    res += 1.0 * (y - r_hat);
    q = 0.0;
    q += res * res;
    if (!isfinite(q)) return -1;
    sum = d->state[3] + q;
    if (!isfinite(sum)) return -1;
    count = d->state[4] + 1.0;
    if (sum < 0.0) sum = 0.0;
    j_mean = sum / count;
    /* x_hat over h: the exact hold of (A - L C) with C = [0 1]. */
    a[0][1] -= l[0][0];
    a[1][1] -= l[1][0];
    lpvev_fmu_zoh(2, &a[0][0], h, &phi[0][0], &psi[0][0]);
    f[0] = b[0][0] * delta + l[0][0] * y;
    f[1] = b[1][0] * delta + l[1][0] * y;
    for (i = 0; i < 2; ++i)
        next[i] = phi[i][0] * d->state[0] + phi[i][1] * d->state[1] + psi[i][0] * f[0] +
                  psi[i][1] * f[1];
    if (!lpvev_fmu_all_finite(2, next)) return -1;
    /* The actuator: first-order lag towards the command, rate-limited. */
    target = dd + (delta - dd) * exp(-h / LPVEV_FMU_ACTUATOR_TAU);
    lim = LPVEV_FMU_ACTUATOR_RATE_MAX * h;
    step = target - delta;
    if (step < -lim) step = -lim;
    else if (step > lim) step = lim;
    d->r[LPVEV_FMU_R_RESIDUAL] = res;
    d->r[LPVEV_FMU_R_J] = j_mean;
    /* The sample may alarm once the next one is past the warm-up (lpvev replay
       counts the warm-up rows t < t0 + warmup). */
    d->b[LPVEV_FMU_B_ALARM] =
        !(d->time + h < d->start + d->r[LPVEV_FMU_R_WARMUP]) && j_mean > d->r[LPVEV_FMU_R_THRESHOLD];
    d->state[0] = next[0];
    d->state[1] = next[1];
    d->state[2] = delta + step;
    d->state[3] = sum;
    d->state[4] = count;
    return 0;
}
"#;
