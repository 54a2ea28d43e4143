//! The kinematic blend, its roll-gravity correction and its GNSS anchor
//! in an exported observer's C header and Rust module: the operations of
//! `lpvev_rt::kinematic::KinematicBlend`,
//! `lpvev_rt::roll_gravity::RollGravity` and `lpvev_rt::gnss::GnssFusion`
//! in the same order (docs/theory/kinematic_blend.md#filter,
//! #roll-online, #gnss).

use super::{BlendJson, RollJson};
use crate::lateral_acceleration::G;
use crate::recipe::codegen::num;
use crate::recipe::gnss::{GnssJson, HISTORY};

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
        + &b.gnss.map(|g| c_gnss(&g)).unwrap_or_default()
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
        + &b.gnss.map(|g| rs_gnss(&g)).unwrap_or_default()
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

/// The GNSS anchor in C (appended after the blend and the roll
/// correction): the constants `LPVEV_GNSS_OMEGA`, `LPVEV_GNSS_TIMEOUT`,
/// `LPVEV_GNSS_HISTORY`, the state `lpvev_gnss_state` and the functions
/// `lpvev_gnss_init`, `lpvev_gnss_step`, `lpvev_gnss_fuse` and
/// `lpvev_gnss_sideslip`, the operations of
/// `lpvev_rt::gnss::GnssFusion::{new, step, fuse, sideslip}` in the same
/// order, with the blend's crossover, speed floor and scale.
fn c_gnss(g: &GnssJson) -> String {
    format!(
        "/* GNSS anchor of the kinematic blend (docs/theory/kinematic_blend.md#gnss): a receiver's\n   \
         body-axis lateral velocity vg anchors the kinematics while it is fresh,\n   \
         vy' = ay/s - v r - c, and the observer while it is silent, vy' = ay/s - v r - c + k (v beta_a - vy)\n   \
         (the blend's step), with c the estimated offset of the kinematic rate. A sample vg measured\n   \
         age s ago is compared with vy at its measurement time (a history of the last\n   \
         LPVEV_GNSS_HISTORY steps) and corrects vy, c and the newer history with k1 = 2 w D, k2 = w^2 D,\n   \
         D the time since the previous sample's measurement (at most 1/(2 w)); the first sample after a\n   \
         silence only starts the receiver's clock. Per step, first lpvev_gnss_fuse(&g, vg, age) when a\n   \
         sample arrives, then lpvev_gnss_step with xhat[0] before lpvev_observer_step (held over h like\n   \
         y), then the observer step; the estimate is lpvev_gnss_sideslip(&g, vx, &beta), r from xhat[1].\n   \
         This replaces lpvev_blend_step: the blend's state is g.vy. */\n\
         #define LPVEV_HAS_GNSS 1\n\
         static const double LPVEV_GNSS_OMEGA = {w};\n\
         static const double LPVEV_GNSS_TIMEOUT = {t};\n\
         #define LPVEV_GNSS_HISTORY {HISTORY}\n\n\
         typedef struct {{\n    \
         double vy;        /* lateral velocity v_y [m/s] */\n    \
         double c;         /* offset of the kinematic rate [m/s^2] */\n    \
         double since;     /* time since the last fused sample's measurement [s], if has_since */\n    \
         int has_since;    /* 0 before the first sample */\n    \
         double hist_vy[LPVEV_GNSS_HISTORY]; /* v_y at a step's start, ring */\n    \
         double hist_h[LPVEV_GNSS_HISTORY];  /* that step's length h [s] */\n    \
         int len, head;    /* entries kept, next entry written */\n\
         }} lpvev_gnss_state;\n\n\
         /* The fusion silent, offset 0, from the sideslip beta0 at the speed vx0 (e.g. xhat[0] at the\n   \
         first speed). Returns 0, or -1 (g untouched) on non-finite inputs or result. */\n\
         static inline int lpvev_gnss_init(lpvev_gnss_state *g, double beta0, double vx0) {{\n    \
         double v;\n    int i;\n    \
         if (!isfinite(beta0) || !isfinite(vx0)) return -1;\n    \
         v = beta0 * lpvev_blend_speed(vx0);\n    \
         if (!isfinite(v)) return -1;\n    \
         g->vy = v;\n    g->c = 0.0;\n    g->since = 0.0;\n    g->has_since = 0;\n    \
         for (i = 0; i < LPVEV_GNSS_HISTORY; ++i) {{\n        g->hist_vy[i] = 0.0;\n        g->hist_h[i] = 0.0;\n    }}\n    \
         g->len = 0;\n    g->head = 0;\n    return 0;\n}}\n\n\
         /* Whether the receiver is fresh: a sample was fused measured at most LPVEV_GNSS_TIMEOUT ago. */\n\
         static inline int lpvev_gnss_is_fresh(const lpvev_gnss_state *g) {{\n    \
         return g->has_since && g->since <= LPVEV_GNSS_TIMEOUT;\n}}\n\n\
         /* One step over h > 0 with the observer's sideslip beta_a (used while the receiver is silent),\n   \
         ay [m/s^2], r [rad/s] and vx [m/s] held: fresh vy += h rate, silent the blend's exact step with\n   \
         rate = ay / s - v r - c. Returns 0, or -1 (g untouched) on non-finite inputs, h <= 0 or a\n   \
         non-finite result. */\n\
         {step}\n\
         /* The index of the j-th newest history entry (j < len). */\n\
         static inline int lpvev_gnss_entry(const lpvev_gnss_state *g, int j) {{\n    \
         return (g->head + LPVEV_GNSS_HISTORY - 1 - j) % LPVEV_GNSS_HISTORY;\n}}\n\n\
         /* vy at age before now, interpolated in the history. Returns 0, or -1 for a full history that\n   \
         does not reach back. */\n\
         static inline int lpvev_gnss_past(const lpvev_gnss_state *g, double age, double *past) {{\n    \
         double elapsed = 0.0, end = g->vy;\n    int j;\n    \
         if (age <= 0.0) {{\n        *past = end;\n        return 0;\n    }}\n    \
         for (j = 0; j < g->len; ++j) {{\n        \
         const int i = lpvev_gnss_entry(g, j);\n        \
         const double v0 = g->hist_vy[i], h = g->hist_h[i];\n        \
         if (elapsed + h >= age) {{\n            \
         const double back = (age - elapsed) / h;\n            \
         *past = end + (v0 - end) * back;\n            return 0;\n        }}\n        \
         elapsed += h;\n        end = v0;\n    }}\n    \
         if (g->len < LPVEV_GNSS_HISTORY) {{\n        *past = end;\n        return 0;\n    }}\n    \
         return -1;\n}}\n\n\
         /* Fuses the receiver's lateral velocity vg [m/s] measured age [s] ago (0 <= age within the\n   \
         history, or before the first step). The first sample after a silence corrects nothing and\n   \
         starts the receiver's clock. Returns 0, or -1 (g untouched) on non-finite inputs, a negative\n   \
         age, a sample older than the history or not newer than the last one fused, or a non-finite\n   \
         result. */\n\
         static inline int lpvev_gnss_fuse(lpvev_gnss_state *g, double vg, double age) {{\n    \
         double past, interval, longest, e, k1, k2, vy, c, start = 0.0;\n    int j;\n    \
         if (!isfinite(vg) || !isfinite(age) || !(age >= 0.0)) return -1;\n    \
         if (lpvev_gnss_past(g, age, &past)) return -1;\n    \
         if (!lpvev_gnss_is_fresh(g)) {{\n        \
         g->since = age;\n        g->has_since = 1;\n        return 0;\n    }}\n    \
         interval = g->since - age;\n    \
         if (interval <= 0.0) return -1;\n    \
         longest = 1.0 / (2.0 * LPVEV_GNSS_OMEGA);\n    \
         interval = interval < longest ? interval : longest;\n    \
         e = vg - past;\n    \
         k1 = 2.0 * LPVEV_GNSS_OMEGA * interval;\n    \
         k2 = LPVEV_GNSS_OMEGA * LPVEV_GNSS_OMEGA * interval;\n    \
         vy = g->vy + k1 * e + k2 * e * age;\n    \
         c = g->c - k2 * e;\n    \
         if (!isfinite(vy) || !isfinite(c)) return -1;\n    \
         /* The history's entries measured after the sample get the same correction. */\n    \
         for (j = 0; j < g->len; ++j) {{\n        \
         const int i = lpvev_gnss_entry(g, j);\n        \
         start += g->hist_h[i];\n        \
         if (start > age) break;\n        \
         g->hist_vy[i] += k1 * e + k2 * e * (age - start);\n    }}\n    \
         g->vy = vy;\n    g->c = c;\n    g->since = age;\n    return 0;\n}}\n\n\
         /* The sideslip vy / max(vx, v_min). Returns 0, or -1 (beta untouched) on a non-finite vx or\n   \
         result. */\n\
         static inline int lpvev_gnss_sideslip(const lpvev_gnss_state *g, double vx, double *beta) {{\n    \
         double b;\n    \
         if (!isfinite(vx)) return -1;\n    \
         b = g->vy / lpvev_blend_speed(vx);\n    \
         if (!isfinite(b)) return -1;\n    *beta = b;\n    return 0;\n}}\n\n",
        w = num(g.crossover_radps),
        t = num(g.timeout_s),
        step = c_gnss_step("static inline int lpvev_gnss_step", "exp"),
    )
}

/// `lpvev_rt::gnss::GnssFusion::step` in C as the function `signature`
/// (`static inline int lpvev_gnss_step` in the header) with the
/// exponential `exp` (the FMU's takes `lpvev-rt`'s).
pub(crate) fn c_gnss_step(signature: &str, exp: &str) -> String {
    format!(
        "{signature}(lpvev_gnss_state *g, double beta_a, double ay, double r, double vx,\n    \
         double h) {{\n    \
         double v, rate, phi, next, since = 0.0;\n    \
         if (!isfinite(beta_a) || !isfinite(ay) || !isfinite(r) || !isfinite(vx) || !isfinite(h) || !(h > 0.0))\n        \
         return -1;\n    \
         v = lpvev_blend_speed(vx);\n    \
         rate = ay / LPVEV_BLEND_SCALE - v * r - g->c;\n    \
         if (lpvev_gnss_is_fresh(g)) {{\n        \
         next = g->vy + h * rate;\n    }} else {{\n        \
         phi = {exp}(-(LPVEV_BLEND_K * h));\n        \
         next = phi * g->vy + (1.0 - phi) * (v * beta_a + rate / LPVEV_BLEND_K);\n    }}\n    \
         if (g->has_since) since = g->since + h;\n    \
         if (!isfinite(next) || (g->has_since && !isfinite(since))) return -1;\n    \
         g->hist_vy[g->head] = g->vy;\n    g->hist_h[g->head] = h;\n    \
         g->head = (g->head + 1) % LPVEV_GNSS_HISTORY;\n    \
         if (g->len < LPVEV_GNSS_HISTORY) ++g->len;\n    \
         g->vy = next;\n    g->since = since;\n    return 0;\n}}\n"
    )
}

/// The GNSS anchor in Rust (appended after the blend): the constants and
/// the constructor of `lpvev_rt::gnss::GnssFusion` with the blend's
/// crossover, speed floor and scale.
fn rs_gnss(g: &GnssJson) -> String {
    format!(
        "\n/// Crossover `ω` of the GNSS anchor [1/s] (docs/theory/kinematic_blend.md#gnss).\n\
         pub const GNSS_CROSSOVER: f64 = {w};\n\
         /// Longest age of the last fused sample's measurement for the receiver to be fresh [s].\n\
         pub const GNSS_TIMEOUT: f64 = {t};\n\
         /// Steps of history the fusion keeps.\npub const GNSS_HISTORY: usize = {HISTORY};\n\n\
         /// The GNSS-anchored blend, silent, from the sideslip `beta0` at the speed `vx0` (e.g. the\n\
         /// observer's `x̂[0]` at the first speed). Per step, `fuse(v_g, age)` when a sample arrives, then\n\
         /// `step` with the observer's `x̂[0]` before the observer's step (held over `h` like `y`), then\n\
         /// the observer's step; the estimate is `sideslip(vx)`. It replaces `blend`.\n\
         pub fn gnss(\n    beta0: f64,\n    vx0: f64,\n\
         ) -> Result<lpvev_rt::gnss::GnssFusion<f64, GNSS_HISTORY>, RtError> {{\n    \
         lpvev_rt::gnss::GnssFusion::new(\n        \
         lpvev_rt::gnss::GnssSettings {{\n            \
         omega: GNSS_CROSSOVER,\n            crossover: BLEND_CROSSOVER,\n            \
         v_min: BLEND_V_MIN,\n            timeout: GNSS_TIMEOUT,\n        }},\n        \
         beta0,\n        vx0,\n    )?\n    .with_scale(BLEND_SCALE)\n}}\n",
        w = num(g.crossover_radps),
        t = num(g.timeout_s),
    )
}
