//! What each exportable design is as an FMU: its variables (names, units,
//! causalities) and the C that maps them onto the exported header's step
//! functions ([`super::wrapper`] calls `lpvev_fmu_outputs` and
//! `lpvev_fmu_advance`).
//!
//! | design | inputs | outputs | step |
//! |---|---|---|---|
//! | observer (chapters 1, 3) | `yaw_rate`, `speed`, `steering`, `yaw_moment`, (`lateral_acceleration`) | `sideslip_hat`, `yaw_rate_hat` | exact ZOH over `h` ([`super::exact_c`]), as `lpvev replay` |
//! | state feedback (chapter 1) | `speed`, `sideslip`, `yaw_rate` | `yaw_moment`, `saturated` | `lpvev_feedback_step` |
//! | `sliding_mode_observer` (chapter 2, the yaw rate measured) | `yaw_rate`, `speed`, `steering`, `yaw_moment` | `sideslip_hat`, `yaw_rate_hat` | `SlidingModeObserver::step_exact_with_known_input` in C ([`super::exact_c`]), as `lpvev replay` |
//! | `fault_detector` (chapter 4) | `steering` (commanded), `yaw_rate`, `speed`; parameters `threshold`, `warmup` | `residual`, `J`, `alarm` (the sample at the step's start, given at its end) | the `lpvev-rt` detector behind the actuator model, exact ZOH over `h` ([`super::exact_c`]) |
//! | `output_feedback` (chapter 5) | `speed`, `yaw_rate_error` | `yaw_moment` | `lpvev_controller_at`, state by exact ZOH over `h` (`DynamicOutputFeedback::step`) |
//! | `delayed_feedback` (chapter 6) | `lateral_error`, `heading_error`, `sideslip`, `yaw_rate` | `steering`, `saturated` | `lpvev_feedback_step` |
//! | `input_constrained` (chapter 7) | `speed`, `sideslip`, `yaw_rate`, `yaw_rate_reference` | `yaw_moment`, `saturated` | `lpvev_yaw_moment` |

use std::fmt::Write as _;
use std::path::Path;

use lpvev_lpv::model::Measurement;

use super::exact_c;
use super::variables::{Causality, Type, Variables};
use crate::error::CliError;
use crate::recipe::design_file::{AnyDesign, BicycleDesign, DetailedDesign, OnlineKind};

/// The FMU of one design.
#[derive(Debug)]
pub struct Block {
    /// `modelName`.
    pub name: String,
    /// `description`.
    pub description: String,
    /// The variables.
    pub variables: Variables,
    /// Whether the outputs depend on the inputs of the same instant.
    pub feedthrough: bool,
    /// The block's C part of `fmu.c`.
    pub c: String,
}

/// The block of a design file, or why it has none.
pub fn of(any: &AnyDesign, design: &Path) -> Result<Block, CliError> {
    match any {
        AnyDesign::Bicycle(d) => match d.data.kind {
            OnlineKind::Observer => observer(d, design),
            OnlineKind::StateFeedback => Ok(state_feedback(d)),
        },
        AnyDesign::Detailed(d) => match d.recipe.as_str() {
            "delayed_feedback" => Ok(delayed_feedback(d)),
            "input_constrained" => Ok(input_constrained(d)),
            "output_feedback" => Ok(output_feedback(d)),
            "fault_detector" => fault_detector(d),
            "sliding_mode_observer" => sliding_mode_observer(d, design),
            other => Err(unsupported(design, other)),
        },
    }
}

fn unsupported(design: &Path, recipe: &str) -> CliError {
    CliError::Input {
        path: design.to_path_buf(),
        message: format!(
            "a `{recipe}` design has no FMU export yet (export --c and --rust do; \
             crates/cli/SPECS.md, \"FMU export\", lists the blocks an FMU covers)"
        ),
    }
}

/// The C name of a variable's value reference.
fn vr_name(ty: Type, name: &str) -> String {
    let t = match ty {
        Type::Real => 'R',
        Type::Boolean => 'B',
    };
    format!("LPVEV_FMU_{t}_{}", name.to_ascii_uppercase())
}

/// The data part of the block's C: the value references, the instance
/// data (the variables' arrays and `state` doubles of block state), the
/// start values and causalities.
fn data_c(vars: &Variables, state: usize) -> String {
    let nr = vars.count(Type::Real);
    let nb = vars.count(Type::Boolean);
    let mut s = format!(
        "/* The block: value references (the index into r[] or b[]), data, start values. */\n\
         #define LPVEV_FMU_NR {nr}\n#define LPVEV_FMU_NB {nb}\n"
    );
    for v in vars.list() {
        let _ = writeln!(s, "#define {} {}", vr_name(v.ty, v.name), v.vr);
    }
    let _ = write!(
        s,
        "\ntypedef struct {{\n    double r[LPVEV_FMU_NR];\n    int b[LPVEV_FMU_NB + 1];\n    \
         double state[{}];\n    double time, start;\n}} lpvev_fmu_data;\n\n",
        state.max(1)
    );
    let reals: Vec<_> = vars.list().iter().filter(|v| v.ty == Type::Real).collect();
    let start: Vec<String> = reals
        .iter()
        .map(|v| crate::recipe::codegen::num(v.start))
        .collect();
    let causality: Vec<&str> = reals
        .iter()
        .map(|v| match v.causality {
            Causality::Input => "'i'",
            Causality::Output => "'o'",
            Causality::Parameter => "'p'",
        })
        .collect();
    let bools: Vec<String> = vars
        .list()
        .iter()
        .filter(|v| v.ty == Type::Boolean)
        .map(|v| if v.start != 0.0 { "1" } else { "0" }.to_string())
        .chain(std::iter::once("0".to_string()))
        .collect();
    let _ = write!(
        s,
        "static const double lpvev_fmu_start_r[LPVEV_FMU_NR] = {{{}}};\n\
         static const int lpvev_fmu_start_b[LPVEV_FMU_NB + 1] = {{{}}};\n\
         static const char lpvev_fmu_causality_r[LPVEV_FMU_NR] = {{{}}};\n\n",
        start.join(", "),
        bools.join(", "),
        causality.join(", ")
    );
    s
}

/// `lpvev_fmu_check` of a block without parameter limits.
const NO_CHECK: &str =
    "static int lpvev_fmu_check(const lpvev_fmu_data *d) {\n    (void)d;\n    return 0;\n}\n\n";

/// `lpvev_fmu_advance` of a static block: nothing to advance.
const STATIC_ADVANCE: &str = "static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {\n    \
     (void)d;\n    (void)h;\n    return 0;\n}\n";

/// The observer inputs and outputs (chapters 1 to 3).
fn observer_variables(v: &mut Variables) {
    v.input(
        "yaw_rate",
        "rad/s",
        "measured yaw rate r (gyroscope), held over the step",
    );
    v.input(
        "speed",
        "m/s",
        "measured longitudinal speed vx, the scheduling parameter (clipped to the design range)",
    );
    v.input("steering", "rad", "road-wheel steering angle delta");
    v.input(
        "yaw_moment",
        "N.m",
        "applied yaw moment M_z (0 when none is applied)",
    );
}

fn observer_outputs(v: &mut Variables) {
    v.output(
        "sideslip_hat",
        Some("rad"),
        "estimated sideslip angle beta_hat",
    );
    v.output("yaw_rate_hat", Some("rad/s"), "estimated yaw rate r_hat");
}

/// `lpvev_fmu_outputs` of an observer: `x̂(t) = [β̂, r̂]`.
const OBSERVER_OUTPUTS: &str =
    "\n/* The outputs are the estimate x_hat(t) = [beta_hat, r_hat]. */\n\
     static int lpvev_fmu_outputs(lpvev_fmu_data *d) {\n    \
     d->r[LPVEV_FMU_R_SIDESLIP_HAT] = d->state[0];\n    \
     d->r[LPVEV_FMU_R_YAW_RATE_HAT] = d->state[1];\n    return 0;\n}\n\n";

fn observer(d: &BicycleDesign, design: &Path) -> Result<Block, CliError> {
    if d.data.kinematic_blend.is_some() {
        return Err(CliError::Input {
            path: design.to_path_buf(),
            message: "an observer with a kinematic blend has no FMU export yet (its blend runs \
                      alongside the observer; export --c and --rust do)"
                .into(),
        });
    }
    let outputs =
        crate::recipe::measurements::of_outputs(&d.data.outputs).map_err(|m| CliError::Input {
            path: design.to_path_buf(),
            message: m,
        })?;
    let mut v = Variables::default();
    observer_variables(&mut v);
    if outputs.contains(&Measurement::LateralAcceleration) {
        v.input(
            "lateral_acceleration",
            "m/s2",
            "measured lateral acceleration a_y at the centre of gravity",
        );
    }
    v.output(
        "sideslip_hat",
        Some("rad"),
        "estimated sideslip angle beta_hat",
    );
    v.output("yaw_rate_hat", Some("rad/s"), "estimated yaw rate r_hat");
    let ys: Vec<&str> = outputs
        .iter()
        .map(|m| match m {
            Measurement::YawRate => "d->r[LPVEV_FMU_R_YAW_RATE]",
            Measurement::LateralAcceleration => "d->r[LPVEV_FMU_R_LATERAL_ACCELERATION]",
        })
        .collect();
    let feedthrough = crate::recipe::bicycle::export::feedthrough(d).is_some();
    let mut c = data_c(&v, 2);
    c.push_str(NO_CHECK);
    c.push_str(exact_c::ZOH);
    c.push('\n');
    c.push_str(&exact_c::observer_step(feedthrough));
    c.push_str(OBSERVER_OUTPUTS);
    let _ = write!(
        c,
        "/* x_hat(t + h) from x_hat(t) with the inputs of t held and eta frozen at the speed of t. */\n\
         static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {{\n    \
         const double u[LPVEV_NU] = {{d->r[LPVEV_FMU_R_YAW_MOMENT], d->r[LPVEV_FMU_R_STEERING]}};\n    \
         const double y[LPVEV_NY] = {{{}}};\n    \
         return lpvev_fmu_observer_exact(d->state, d->r[LPVEV_FMU_R_SPEED], u, y, h);\n}}\n",
        ys.join(", ")
    );
    Ok(Block {
        name: format!("lpvev observer ({})", d.recipe),
        description: format!(
            "Gain-scheduled sideslip observer: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: false,
        c,
    })
}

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

fn state_feedback(d: &BicycleDesign) -> Block {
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

fn delayed_feedback(d: &DetailedDesign) -> Block {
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

fn input_constrained(d: &DetailedDesign) -> Block {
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

fn output_feedback(d: &DetailedDesign) -> Block {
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

/// The chapter-4 detector: `lpvev_rt::fault_detector::FaultDetector` behind
/// the design vehicle's nominal actuator model, as `lpvev replay` runs it.
/// `fmi2DoStep(t, h)` evaluates the sample of `t` (the residual of the
/// yaw rate against `r̂(t)`, `J` = the mean of the squared residuals so
/// far, the alarm once `t + h` is past the warm-up) and outputs it at
/// `t + h`, then propagates `x̂` and the actuator over `h`.
fn fault_detector(d: &DetailedDesign) -> Result<Block, CliError> {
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

/// The chapter-2 sliding-mode observer of the yaw rate, as `lpvev replay`
/// runs it (`OnlineSmo`): `α̂` from the speed, the exact hold of the
/// Luenberger part with the known yaw moment through `B₂`, the switching
/// injection taken implicitly over `h` with the dead-zone stop.
fn sliding_mode_observer(d: &DetailedDesign, design: &Path) -> Result<Block, CliError> {
    use crate::recipe::sliding_mode_observer::online::{smo_data, smo_outputs};
    use crate::recipe::sliding_mode_observer::SwitchingForm;
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    if smo_outputs(d).map_err(input)?.len() != 1 {
        return Err(input(
            "a sliding-mode observer of the yaw rate and the lateral acceleration has no FMU \
             export yet (export --c and --rust do)"
                .into(),
        ));
    }
    let x = smo_data::<1>(d).map_err(input)?;
    let mut v = Variables::default();
    observer_variables(&mut v);
    observer_outputs(&mut v);
    let mut c = data_c(&v, 2);
    c.push_str(NO_CHECK);
    c.push_str(exact_c::ZOH);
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
    let dead_zone = if x.switching == SwitchingForm::DeadZone {
        SMO_DEAD_ZONE
    } else {
        ""
    };
    c.push_str(OBSERVER_OUTPUTS);
    c.push_str(SMO_HEAD);
    c.push_str(gain);
    c.push_str(SMO_INJECT);
    c.push_str(dead_zone);
    c.push_str(SMO_TAIL);
    Ok(Block {
        name: "lpvev sliding-mode observer (sliding_mode_observer)".into(),
        description: format!(
            "Gain-scheduled sliding-mode sideslip observer: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables: v,
        feedthrough: false,
        c,
    })
}

/// The sliding-mode step in C up to the switching gain `kappa`
/// (`SlidingModeObserver::step_inner` with `zoh_free`).
const SMO_HEAD: &str = r#"/* x_hat(t + h): SlidingModeObserver::step_exact_with_known_input of lpvev-rt. */
static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {
    const double vx = d->r[LPVEV_FMU_R_SPEED], delta = d->r[LPVEV_FMU_R_STEERING];
    const double y = d->r[LPVEV_FMU_R_YAW_RATE], mz = d->r[LPVEV_FMU_R_YAW_MOMENT];
    double alpha[LPVEV_NV], a[2][2], b1[2][1], b2[2][1], f[2][2], lh[2][1], l[2][1], ct[2][1];
    double w[2][1], cw, m[2][2], phi[2][2], psi[2][2], bw[2], bu[2], ly[2], g[2], px[2], pg[2];
    double rhs[2], next[2], cx, ey, n2, c1 = 0.0, c2 = 0.0, xx, c, kappa;
    int i, j, k;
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
    for (k = 0; k < 2; ++k) cx += LPVEV_C[0][k] * d->state[k];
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
        for (j = 0; j < 2; ++j) s += phi[i][j] * d->state[j];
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
    for (i = 0; i < 2; ++i) xx += d->state[i] * d->state[i];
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
    d->state[0] = next[0];
    d->state[1] = next[1];
    return 0;
}
"#;
