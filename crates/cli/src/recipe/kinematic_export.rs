//! The kinematic blend and its roll-gravity correction in an exported
//! observer's C header and Rust module: the operations of
//! `lpvev_rt::kinematic::KinematicBlend` and
//! `lpvev_rt::roll_gravity::RollGravity` in the same order
//! (docs/theory/kinematic_blend.md#filter, #roll-online).

use super::{BlendJson, RollJson};
use crate::lateral_acceleration::G;
use crate::recipe::codegen::num;

/// The kinematic blend in C (appended to an observer's header): the
/// constants `LPVEV_BLEND_K`, `LPVEV_BLEND_V_MIN` and the functions
/// `lpvev_blend_init`, `lpvev_blend_step` and `lpvev_blend_sideslip`, the
/// operations of `lpvev_rt::kinematic::KinematicBlend::{new, step,
/// sideslip}` in the same order.
pub fn c_blend(b: &BlendJson) -> String {
    format!(
        "/* Kinematic blend of the observer's sideslip (docs/theory/kinematic_blend.md#filter):\n   \
         vy' = ay - vx r + k (vx beta_a - vy), beta = vy / max(vx, LPVEV_BLEND_V_MIN), the observer's\n   \
         beta_a below the crossover k and the kinematics above it. Per step, first\n   \
         lpvev_blend_step with xhat[0] before lpvev_observer_step (held over h like y), then the\n   \
         observer step; the estimate is lpvev_blend_sideslip(vy, vx), r from xhat[1]. */\n\
         #define LPVEV_HAS_BLEND 1\n\
         static const double LPVEV_BLEND_K = {k};\n\
         static const double LPVEV_BLEND_V_MIN = {v};\n\
         /* The accelerometer's kinematic scale s: the step integrates ay / s. */\n\
         static const double LPVEV_BLEND_SCALE = {s};\n\n\
         static inline double lpvev_blend_speed(double vx) {{\n    \
         return vx > LPVEV_BLEND_V_MIN ? vx : LPVEV_BLEND_V_MIN;\n}}\n\n\
         /* The blend's state vy from the sideslip beta0 at the speed vx0 (e.g. xhat[0] at the first\n   \
         speed). Returns 0, or -1 (vy untouched) on non-finite inputs or result. */\n\
         static inline int lpvev_blend_init(double *vy, double beta0, double vx0) {{\n    \
         double v;\n    \
         if (!isfinite(beta0) || !isfinite(vx0)) return -1;\n    \
         v = beta0 * lpvev_blend_speed(vx0);\n    \
         if (!isfinite(v)) return -1;\n    *vy = v;\n    return 0;\n}}\n\n\
         /* One exact zero-order-hold step over h > 0 with the observer's sideslip beta_a, the measured\n   \
         lateral acceleration ay [m/s^2], yaw rate r [rad/s] and speed vx [m/s] held:\n   \
         phi = exp(-k h), vy = phi vy + (1 - phi) (v beta_a + (ay / s - v r) / k), v = max(vx, v_min).\n   \
         Returns 0, or -1 (vy untouched) on non-finite inputs, h <= 0 or a non-finite result. */\n\
         static inline int lpvev_blend_step(double *vy, double beta_a, double ay, double r, double vx,\n                                   \
         double h) {{\n    \
         double v, phi, target, next;\n    \
         if (!isfinite(beta_a) || !isfinite(ay) || !isfinite(r) || !isfinite(vx) || !isfinite(h) || !(h > 0.0))\n        \
         return -1;\n    \
         v = lpvev_blend_speed(vx);\n    \
         phi = exp(-(LPVEV_BLEND_K * h));\n    \
         target = v * beta_a + (ay / LPVEV_BLEND_SCALE - v * r) / LPVEV_BLEND_K;\n    \
         next = phi * *vy + (1.0 - phi) * target;\n    \
         if (!isfinite(next)) return -1;\n    *vy = next;\n    return 0;\n}}\n\n\
         /* The blended sideslip vy / max(vx, v_min). Returns 0, or -1 (beta untouched) on a non-finite\n   \
         vx or result. */\n\
         static inline int lpvev_blend_sideslip(double vy, double vx, double *beta) {{\n    \
         double b;\n    \
         if (!isfinite(vx)) return -1;\n    \
         b = vy / lpvev_blend_speed(vx);\n    \
         if (!isfinite(b)) return -1;\n    *beta = b;\n    return 0;\n}}\n\n",
        k = num(b.crossover_radps),
        v = num(b.v_min_mps),
        s = num(b.accelerometer_scale),
    ) + &b.roll_gravity.map(|r| c_roll(&r)).unwrap_or_default()
}

/// The kinematic blend in Rust (appended to an observer's module): the
/// constants and the constructor of `lpvev_rt::kinematic::KinematicBlend`.
pub fn rs_blend(b: &BlendJson) -> String {
    format!(
        "\n/// Crossover `k` of the kinematic blend [rad/s] (docs/theory/kinematic_blend.md#filter).\n\
         pub const BLEND_CROSSOVER: f64 = {k};\n\
         /// Lowest speed of the kinematic blend [m/s].\npub const BLEND_V_MIN: f64 = {v};\n\
         /// The accelerometer's kinematic scale: the blend integrates `a_y / BLEND_SCALE`.\n\
         pub const BLEND_SCALE: f64 = {s};\n\n\
         /// The kinematic blend from the sideslip `beta0` at the speed `vx0` (e.g. the observer's `x̂[0]`\n\
         /// at the first speed). Per step, `step` with the observer's `x̂[0]` before the observer's\n\
         /// step (held over `h` like `y`), then the observer's step; the estimate is `sideslip(vx)`.\n\
         pub fn blend(beta0: f64, vx0: f64) -> Result<lpvev_rt::kinematic::KinematicBlend<f64>, RtError> {{\n    \
         lpvev_rt::kinematic::KinematicBlend::new(BLEND_CROSSOVER, BLEND_V_MIN, beta0, vx0)?\n        \
         .with_scale(BLEND_SCALE)\n}}\n",
        k = num(b.crossover_radps),
        v = num(b.v_min_mps),
        s = num(b.accelerometer_scale),
    ) + &b.roll_gravity.map(|r| rs_roll(&r)).unwrap_or_default()
}

/// The roll-gravity correction in C (appended after the blend): the
/// constants `LPVEV_ROLL_W`, `LPVEV_ROLL_K`, `LPVEV_ROLL_G` and the
/// functions `lpvev_roll_corrected` and `lpvev_roll_step`, the operations
/// of `lpvev_rt::roll_gravity::RollGravity::{corrected, step}`.
fn c_roll(r: &RollJson) -> String {
    format!(
        "/* Roll-gravity correction of the accelerometer (docs/theory/kinematic_blend.md#roll-online):\n   \
         a second-order complementary filter of the roll from a roll-rate gyro, state\n   \
         roll[2] = {{phi_hat (rad), gyro bias (rad/s)}} from {{0, 0}}:\n   \
         phi' = p - b + 2 w (K ay_m - phi), b' = -w^2 (K ay_m - phi). Per step, first\n   \
         lpvev_roll_corrected(roll, ay_m, &ay) and the blend's and the observer's steps with that ay,\n   \
         then lpvev_roll_step(roll, ay_m, p_m, h) with the raw reading ay_m and the roll rate p_m. */\n\
         #define LPVEV_HAS_ROLL 1\n\
         static const double LPVEV_ROLL_W = {w};\n\
         static const double LPVEV_ROLL_K = {k};\n\
         static const double LPVEV_ROLL_G = {g};\n\n\
         /* The reading ay_m corrected at the roll estimate: (ay_m - g sin phi) / cos phi.\n   \
         Returns 0, or -1 (ay untouched) on a non-finite ay_m. */\n\
         static inline int lpvev_roll_corrected(const double roll[2], double ay_m, double *ay) {{\n    \
         if (!isfinite(ay_m)) return -1;\n    \
         *ay = (ay_m - LPVEV_ROLL_G * sin(roll[0])) / cos(roll[0]);\n    return 0;\n}}\n\n\
         /* One exact zero-order-hold step over h > 0 with ay_m and p_m held. Returns 0, or -1 (roll\n   \
         untouched) on non-finite inputs, h <= 0 or a non-finite result. */\n\
         static inline int lpvev_roll_step(double roll[2], double ay_m, double p_m, double h) {{\n    \
         double w = LPVEV_ROLL_W, roll_eq, bias_eq, d_roll, d_bias, e, phi, b;\n    \
         if (!isfinite(ay_m) || !isfinite(p_m) || !isfinite(h) || !(h > 0.0)) return -1;\n    \
         roll_eq = LPVEV_ROLL_K * ay_m;\n    bias_eq = p_m;\n    \
         d_roll = roll[0] - roll_eq;\n    d_bias = roll[1] - bias_eq;\n    \
         e = exp(-(w * h));\n    \
         phi = roll_eq + e * ((1.0 - w * h) * d_roll - h * d_bias);\n    \
         b = bias_eq + e * (w * w * h * d_roll + (1.0 + w * h) * d_bias);\n    \
         if (!isfinite(phi) || !isfinite(b)) return -1;\n    \
         roll[0] = phi;\n    roll[1] = b;\n    return 0;\n}}\n\n",
        w = num(r.crossover_radps),
        k = num(r.gradient_rad_per_mps2),
        g = num(G),
    )
}

/// The roll-gravity correction in Rust (appended after the blend): the
/// constants and the constructor of `lpvev_rt::roll_gravity::RollGravity`.
fn rs_roll(r: &RollJson) -> String {
    format!(
        "\n/// Crossover `ω` of the roll-gravity correction [1/s] (docs/theory/kinematic_blend.md#roll-online).\n\
         pub const ROLL_CROSSOVER: f64 = {w};\n\
         /// Roll gradient `K` [rad per m/s² of the reading].\npub const ROLL_GRADIENT: f64 = {k};\n\
         /// Gravity [m/s²].\npub const ROLL_G: f64 = {g};\n\n\
         /// The roll-gravity filter, level and with bias 0. Per step, `corrected(a_m)` for the blend's\n\
         /// and the observer's steps, then `step(a_m, p_m, h)` with the raw reading and the roll rate.\n\
         pub fn roll() -> Result<lpvev_rt::roll_gravity::RollGravity<f64>, RtError> {{\n    \
         lpvev_rt::roll_gravity::RollGravity::new(ROLL_CROSSOVER, ROLL_GRADIENT, ROLL_G, 0.0)\n}}\n",
        w = num(r.crossover_radps),
        k = num(r.gradient_rad_per_mps2),
        g = num(G),
    )
}
