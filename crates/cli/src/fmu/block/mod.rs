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
use crate::recipe::design_file::{AnyDesign, BicycleDesign, OnlineKind};

mod controllers;
mod detector;
mod sliding_mode;

use controllers::state_feedback;
pub(crate) use controllers::{delayed_feedback, input_constrained, output_feedback};
pub(crate) use detector::fault_detector;
pub(crate) use sliding_mode::sliding_mode_observer;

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
        AnyDesign::Detailed(_) => any.recipe().fmu_block(any, design),
    }
}

/// The refusal of a design that has no FMU.
pub(crate) fn unsupported(design: &Path, recipe: &str) -> CliError {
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
