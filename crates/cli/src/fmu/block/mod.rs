//! What each exportable design is as an FMU: its variables (names, units,
//! causalities) and the C that maps them onto the exported header's step
//! functions ([`super::wrapper`] calls `lpvev_fmu_outputs` and
//! `lpvev_fmu_advance`).  An observer's block defines its step as
//! `lpvev_fmu_inner_step(d, x, ay, h)` (`x̂` in `x`, the lateral
//! acceleration `ay` it measures, if it does); the plain observer's
//! advance calls it on the state, a blended observer's around the blend.
//!
//! | design | inputs | outputs | step |
//! |---|---|---|---|
//! | observer (chapters 1, 3) | `yaw_rate`, `speed`, `steering`, `yaw_moment`, (`lateral_acceleration`) | `sideslip_hat`, `yaw_rate_hat` | exact ZOH over `h` ([`super::exact_c`]), as `lpvev replay` |
//! | state feedback (chapter 1) | `speed`, `sideslip`, `yaw_rate` | `yaw_moment`, `saturated` | `lpvev_feedback_step` |
//! | `sliding_mode_observer` (chapter 2) | `yaw_rate`, `speed`, `steering`, `yaw_moment`, (`lateral_acceleration`) | `sideslip_hat`, `yaw_rate_hat` | `SlidingModeObserver::step_exact_with_known_input` in C (`sliding_mode.rs`; with the lateral acceleration `step_exact_scheduled_output_with_known_input`, `sliding_mode_two.rs`), as `lpvev replay` |
//! | an observer above with a kinematic blend (`kinematic_blend`) | the observer's, `lateral_acceleration`, (`roll_rate` with `roll_gravity`; `gnss_lateral_velocity`, `gnss_latency` with `gnss`) | `sideslip_hat` (blended), `yaw_rate_hat`, `sideslip_observer` | the roll correction, `lpvev_blend_step` (with `gnss`: `lpvev_gnss_fuse` at the first step and when `gnss_lateral_velocity` changes, then `lpvev_gnss_step`), then the observer's step (`blend.rs`), as `lpvev replay` |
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
use crate::recipe::kinematic::BlendJson;

mod blend;
mod controllers;
mod detector;
mod sliding_mode;
mod sliding_mode_two;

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
    data_c_with(vars, state, "")
}

/// [`data_c`] with `member`, declarations of more block state (zero at
/// the start), after `state` in the instance data.
fn data_c_with(vars: &Variables, state: usize, member: &str) -> String {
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
         double state[{}];\n{member}    double time, start;\n}} lpvev_fmu_data;\n\n",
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

/// `lpvev_fmu_outputs` and `lpvev_fmu_advance` of an observer without a
/// blend: `x̂` is the state, stepped by the block's `lpvev_fmu_inner_step`
/// with the measured lateral acceleration (`ay`: the design measures it).
fn plain_advance(ay: bool) -> String {
    format!(
        "{OBSERVER_OUTPUTS}static int lpvev_fmu_advance(lpvev_fmu_data *d, double h) {{\n    \
         return lpvev_fmu_inner_step(d, d->state, {}, h);\n}}\n",
        if ay {
            "d->r[LPVEV_FMU_R_LATERAL_ACCELERATION]"
        } else {
            "0.0"
        }
    )
}

/// The lateral-acceleration input of an observer that measures it.
fn lateral_acceleration_input(v: &mut Variables) {
    v.input(
        "lateral_acceleration",
        "m/s2",
        "measured lateral acceleration a_y at the centre of gravity",
    );
}

/// The variables and the C around an observer's `lpvev_fmu_inner_step`
/// (`inner`, after the data part): the plain observer, or the observer
/// inside its kinematic blend ([`blend`]).  `ay`: the design measures
/// the lateral acceleration.
fn observer_block(ay: bool, kinematic: Option<&BlendJson>, inner: &str) -> (Variables, String) {
    let mut v = Variables::default();
    observer_variables(&mut v);
    if ay {
        lateral_acceleration_input(&mut v);
    }
    match kinematic {
        Some(b) => {
            blend::inputs(&mut v, b);
            blend::outputs(&mut v);
        }
        None => observer_outputs(&mut v),
    }
    let mut c = data_c_with(
        &v,
        kinematic.map_or(2, |_| blend::STATE),
        kinematic.map_or("", blend::member),
    );
    c.push_str(NO_CHECK);
    c.push_str(inner);
    match kinematic {
        Some(b) => c.push_str(&blend::c(b)),
        None => c.push_str(&plain_advance(ay)),
    }
    (v, c)
}

fn observer(d: &BicycleDesign, design: &Path) -> Result<Block, CliError> {
    let outputs =
        crate::recipe::measurements::of_outputs(&d.data.outputs).map_err(|m| CliError::Input {
            path: design.to_path_buf(),
            message: m,
        })?;
    let ay = outputs.contains(&Measurement::LateralAcceleration);
    let ys: Vec<&str> = outputs
        .iter()
        .map(|m| match m {
            Measurement::YawRate => "d->r[LPVEV_FMU_R_YAW_RATE]",
            Measurement::LateralAcceleration => "ay",
        })
        .collect();
    let feedthrough = crate::recipe::bicycle::export::feedthrough(d).is_some();
    let mut inner = String::from(exact_c::ZOH);
    inner.push('\n');
    inner.push_str(&exact_c::observer_step(feedthrough));
    let _ = write!(
        inner,
        "\n/* x_hat(t + h) from x_hat(t) = x with the inputs of t held, the lateral acceleration ay, and\n   \
         eta frozen at the speed of t. */\n\
         static int lpvev_fmu_inner_step(lpvev_fmu_data *d, double x[2], double ay, double h) {{\n    \
         const double u[LPVEV_NU] = {{d->r[LPVEV_FMU_R_YAW_MOMENT], d->r[LPVEV_FMU_R_STEERING]}};\n    \
         const double y[LPVEV_NY] = {{{}}};\n    {}\
         return lpvev_fmu_observer_exact(x, d->r[LPVEV_FMU_R_SPEED], u, y, h);\n}}\n",
        ys.join(", "),
        if ay { "" } else { "(void)ay;\n    " }
    );
    let (variables, c) = observer_block(ay, d.data.kinematic_blend.as_ref(), &inner);
    let blended = if d.data.kinematic_blend.is_some() {
        ", blended with the kinematics"
    } else {
        ""
    };
    Ok(Block {
        name: format!("lpvev observer ({})", d.recipe),
        description: format!(
            "Gain-scheduled sideslip observer{blended}: {} (lpvev export --fmu)",
            d.theorem
        ),
        variables,
        feedthrough: false,
        c,
    })
}
