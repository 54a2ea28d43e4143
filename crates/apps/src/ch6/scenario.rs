//! Scenarios, the networked closed loop on the nonlinear simulator, the
//! run metrics and the stability rule.
//!
//! **Roads** (assumed, docs/theory/ch6.md#simulation; functions of the arc length σ, speed held at
//! 25 m/s by the simulator's speed controller):
//! * single lane change, μ = 0.2: `ρ = ρ_s sin(2π(σ − 50)/150)` on
//!   `[50, 200)` m, `ρ_s = 2π·3.5/150²`; straight afterwards;
//! * double lane change, μ = 0.6: `±ρ_d` steps, `ρ_d = 3.5/25²`, on
//!   50–75–100 m (out) and 125–150–175 m (back); a cone at 135 m.
//!
//! Both roads continue straight for 150 m after the last curvature so that
//! the stability rule has a settling phase.
//!
//! **Loop**: the two-track simulator (`car_ch6`, Pacejka tyres scaled to
//! the road's μ, lateral relaxation 0.3 m, kinematic steering: the
//! road-wheel angle follows the command within a step, clipped at
//! ±0.6 rad — the simulator applies no rate limit in this mode) at 0.5 ms; the
//! state `x = [e, ψ, β, r]` is sampled every 2.5 ms (noise-free, as the book
//! assumes full state measurement), sent through the networked channel of
//! `lpvev_vehicle::network` and the held packet drives `δ_f = sat(K x̂)`
//! (`lpvev_rt::controller::Feedback`, saturated at the steering limit),
//! which replaces the driver's command.  [`Link::Ideal`] bypasses the
//! channel and updates at every plant step (`τ = 0`).
//!
//! **Stability rule** (used for the verdict of every run and by the
//! bisection): a run is *unstable* if it diverges — `|e| > 5 m`,
//! `|ψ| > 0.6 rad` or `|β| > 0.3 rad`, where it is stopped — or if, in the
//! straight settling phase, the envelope of the steering angle or of the
//! lateral offset does not decay: with `A₁`, `A₂` the peaks of `|δ_f|`
//! (resp. `|e|`) over the second-to-last and the last 2 s of the run,
//! stable requires `A₂ < 0.9 A₁` or `A₂` below a floor (0.05° for `δ_f`,
//! 0.02 m for `e`).  A sustained or growing oscillation (a limit cycle
//! bounded by the ±0.6 rad steering limit included) fails.

use lpvev_rt::controller::Feedback;
use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::manoeuvre::{Manoeuvre, Path, SpeedProfile, Steering};
use lpvev_vehicle::network::{ChannelConfig, DelayModel, DropoutModel};
use lpvev_vehicle::sensors::Measurement;
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// Plant step `[s]` (divides the 2.5 ms sampling and every bisection delay grid).
pub const PLANT_STEP: f64 = 5e-4;
/// Sampling period of the network `[s]`.
pub const SAMPLE_PERIOD: f64 = 2.5e-3;
/// Lane width `[m]`; the CG stays in the lane while `|e| < LANE_WIDTH/2`.
pub const LANE_WIDTH: f64 = 3.5;
/// Divergence limits `|e|` `[m]`, `|ψ|` `[rad]`, `|β|` `[rad]`.
pub const DIVERGENCE: (f64, f64, f64) = (5.0, 0.6, 0.3);
/// Window of the settling test `[s]`.
pub const SETTLE_WINDOW: f64 = 2.0;
/// Required envelope decay per window.
pub const DECAY_RATIO: f64 = 0.9;
/// Floors of the settling test: `δ_f` `[rad]`, `e` `[m]`.
pub const FLOORS: (f64, f64) = (0.05 * std::f64::consts::PI / 180.0, 0.02);
/// Speed [m/s].
pub const SPEED: f64 = 25.0;

/// The two roads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Road {
    /// Single lane change on μ = 0.2.
    SingleLaneChange,
    /// Double lane change with curvature steps on μ = 0.6.
    DoubleLaneChange,
}

impl Road {
    /// Short name used in file names and keys.
    pub fn key(&self) -> &'static str {
        match self {
            Road::SingleLaneChange => "slc",
            Road::DoubleLaneChange => "dlc",
        }
    }
    /// Title.
    pub fn title(&self) -> &'static str {
        match self {
            Road::SingleLaneChange => "single lane change, μ = 0.2, 25 m/s",
            Road::DoubleLaneChange => "double lane change (curvature steps), μ = 0.6, 25 m/s",
        }
    }
    /// Road friction.
    pub fn mu(&self) -> f64 {
        match self {
            Road::SingleLaneChange => 0.2,
            Road::DoubleLaneChange => 0.6,
        }
    }
    /// Curvature ρ(σ) [1/m].
    pub fn curvature(&self, s: f64) -> f64 {
        use std::f64::consts::PI;
        match self {
            Road::SingleLaneChange => {
                let rho_s = 2.0 * PI * 3.5 / (150.0 * 150.0);
                if (50.0..200.0).contains(&s) {
                    rho_s * (2.0 * PI * (s - 50.0) / 150.0).sin()
                } else {
                    0.0
                }
            }
            Road::DoubleLaneChange => {
                let rho_d = 3.5 / (25.0 * 25.0);
                match s {
                    s if (50.0..75.0).contains(&s) => rho_d,
                    s if (75.0..100.0).contains(&s) => -rho_d,
                    s if (125.0..150.0).contains(&s) => -rho_d,
                    s if (150.0..175.0).contains(&s) => rho_d,
                    _ => 0.0,
                }
            }
        }
    }
    /// Arc length where the curvature returns to zero for good `[m]`.
    pub fn curvature_end(&self) -> f64 {
        match self {
            Road::SingleLaneChange => 200.0,
            Road::DoubleLaneChange => 175.0,
        }
    }
    /// Cone positions `(σ, lateral offset from the path)` `[m]`: the book's
    /// cone at 135 m, placed `[A]` on the left lane edge of the return
    /// section (the side a lagging vehicle drifts to).
    pub fn cones(&self) -> Vec<(f64, f64)> {
        match self {
            Road::SingleLaneChange => vec![],
            Road::DoubleLaneChange => vec![(135.0, 0.5 * LANE_WIDTH)],
        }
    }
    /// The manoeuvre: path, constant speed, μ, duration.
    pub fn manoeuvre(&self) -> Result<Manoeuvre, AppError> {
        let length = self.curvature_end() + 170.0;
        let road = *self;
        let path = Path::from_curvature(move |s| road.curvature(s), length, 0.05)
            .map_err(AppError::simulation("chapter 6 path"))?;
        Ok(Manoeuvre {
            name: format!("ch6_{}", self.key()),
            steering: Steering::FollowPath(path),
            speed: SpeedProfile::Constant(SPEED),
            mu: self.mu(),
            initial_speed: SPEED,
            duration: (length - 20.0) / SPEED,
        })
    }
}

/// How the measurement reaches the controller.
#[derive(Clone, Debug, PartialEq)]
pub enum Link {
    /// No network: fresh state at every plant step (`τ = 0`).
    Ideal,
    /// Constant delay τ `[s]`, no dropouts, 2.5 ms sampling (age τ … τ + 2.5 ms).
    Constant(f64),
    /// A channel configuration (random delay and dropouts).
    Network(ChannelConfig),
}

impl Link {
    /// The random network of docs/theory/ch6.md#simulation: `τ_k ~ U[0, 30 ms]`, drop
    /// probability 0.3, at most 4 consecutive drops, 2.5 ms sampling.
    pub fn book_network(seed: u64) -> Link {
        Link::Network(ChannelConfig {
            period: SAMPLE_PERIOD,
            delay: DelayModel::Uniform { lo: 0.0, hi: 0.030 },
            dropout: DropoutModel::Bernoulli {
                p: 0.3,
                max_consecutive: 4,
            },
            seed,
        })
    }
}

/// `δ_f = sat(K x)` on the received state (`lpvev-rt`).
struct PathFollowingController {
    feedback: Feedback<f64, 1, 4, 1>,
    period: f64,
}

impl Controller for PathFollowingController {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let pe = y.truth.path.unwrap_or_default();
        let x = [pe.e, pe.e_psi, y.truth.beta, y.truth.r];
        let delta = self.feedback.step(&[1.0], &x).map_or(0.0, |c| c.u[0]);
        ControlOutput {
            delta,
            replace_steer: true,
            ..Default::default()
        }
    }
}

/// Logged signals of a run (every 2 ms).
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Time `[s]`.
    pub t: Vec<f64>,
    /// Lateral offset e `[m]`.
    pub e: Vec<f64>,
    /// Heading error ψ `[rad]`.
    pub psi: Vec<f64>,
    /// Sideslip β `[rad]`.
    pub beta: Vec<f64>,
    /// Yaw rate r [rad/s].
    pub r: Vec<f64>,
    /// Road-wheel angle δ_f `[rad]`.
    pub delta: Vec<f64>,
    /// Steering rate [rad/s].
    pub delta_dot: Vec<f64>,
    /// Path curvature at the projection [1/m].
    pub kappa: Vec<f64>,
    /// Arc length of the projection `[m]`.
    pub s: Vec<f64>,
    /// Global X, Y `[m]`.
    pub x: Vec<f64>,
    /// Global Y `[m]`.
    pub y: Vec<f64>,
    /// Speed v_x [m/s].
    pub vx: Vec<f64>,
    /// Lateral acceleration [m/s²].
    pub ay: Vec<f64>,
}

/// Metrics and verdict of a run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RunMetrics {
    /// RMS of e `[m]`.
    pub e_rms_m: f64,
    /// Peak |e| `[m]`.
    pub e_peak_m: f64,
    /// RMS of ψ `[rad]`.
    pub psi_rms_rad: f64,
    /// Peak |ψ| `[rad]`.
    pub psi_peak_rad: f64,
    /// Peak |δ_f| `[rad]`.
    pub delta_peak_rad: f64,
    /// Total variation Σ|Δδ_f| `[rad]`.
    pub steer_total_variation_rad: f64,
    /// RMS steering rate [rad/s].
    pub steer_rate_rms_radps: f64,
    /// Largest age of the data in use `[s]`.
    pub max_age_s: f64,
    /// Peak |a_y| [m/s²].
    pub ay_peak_mps2: f64,
    /// Peak |v_x − 25| [m/s].
    pub vx_deviation_mps: f64,
    /// Least lateral clearance between the body edge and the cone while
    /// passing it (DLC only, `NaN` otherwise; negative: the cone is hit) `[m]`.
    pub cone_clearance_m: f64,
    /// Divergence limit hit (run stopped).
    pub diverged: bool,
    /// Time of divergence (`NaN` if none) `[s]`.
    pub t_diverged_s: f64,
    /// Settling-phase envelope ratio of δ_f, `A₂/A₁`.
    pub delta_decay_ratio: f64,
    /// Settling-phase envelope ratio of e.
    pub e_decay_ratio: f64,
    /// Peaks `[A₁, A₂]` of `|δ_f|` over the second-to-last and the last
    /// settling window on the final straight `[rad]`.
    pub delta_settle_peaks_rad: [f64; 2],
    /// The verdict of the stability rule.
    pub stable: bool,
    /// `|e| < LANE_WIDTH/2` throughout.
    pub in_lane: bool,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    /// Trace.
    pub trace: Trace,
    /// Metrics.
    pub metrics: RunMetrics,
}

/// Simulates `road` with gain `k` over `link`; `log` keeps the trace.
pub fn simulate(
    p: &VehicleParams,
    road: Road,
    k: [f64; 4],
    link: &Link,
    log: bool,
) -> Result<Run, AppError> {
    let what = format!("chapter 6 {} with {link:?}", road.key());
    let (mut sim, duration) = build(p, road, k, link, &what)?;
    let steps = (duration / PLANT_STEP).round() as usize;
    let log_every = 4;
    let mut tr = Trace::default();
    let mut met = RunMetrics {
        t_diverged_s: f64::NAN,
        cone_clearance_m: f64::NAN,
        ..Default::default()
    };
    let cones = road.cones();
    let mut steer_rate_sq = 0.0;
    let mut prev_delta = 0.0;
    let mut e_sq = 0.0;
    let mut psi_sq = 0.0;
    let mut n_samples = 0usize;
    let half_width = 0.5 * p.width;
    for step in 0..steps {
        sim.step().map_err(AppError::simulation(what.clone()))?;
        let t = sim.plant().time();
        let st = sim.plant().state();
        let meas = sim.measurement();
        let pe = meas.truth.path.unwrap_or_default();
        let beta = sim.plant().outputs().beta;
        let ay = sim.plant().outputs().ay;
        let delta = st.delta();
        let age = sim.sensor_channel().map_or(0.0, |c| c.stats().max_age);
        met.max_age_s = age;
        met.e_peak_m = met.e_peak_m.max(pe.e.abs());
        met.psi_peak_rad = met.psi_peak_rad.max(pe.e_psi.abs());
        met.delta_peak_rad = met.delta_peak_rad.max(delta.abs());
        met.ay_peak_mps2 = met.ay_peak_mps2.max(ay.abs());
        met.vx_deviation_mps = met.vx_deviation_mps.max((st.vx() - SPEED).abs());
        met.steer_total_variation_rad += (delta - prev_delta).abs();
        prev_delta = delta;
        steer_rate_sq += st.delta_dot().powi(2);
        e_sq += pe.e * pe.e;
        psi_sq += pe.e_psi * pe.e_psi;
        n_samples += 1;
        for &(sc, off) in &cones {
            if (pe.s - sc).abs() < 1.0 {
                let clear = (pe.e - off).abs() - half_width;
                met.cone_clearance_m = if met.cone_clearance_m.is_nan() {
                    clear
                } else {
                    met.cone_clearance_m.min(clear)
                };
            }
        }
        if step % log_every == 0 || step + 1 == steps {
            tr.t.push(t);
            tr.e.push(pe.e);
            tr.psi.push(pe.e_psi);
            tr.beta.push(beta);
            tr.r.push(st.r());
            tr.delta.push(delta);
            tr.delta_dot.push(st.delta_dot());
            tr.kappa.push(pe.kappa);
            tr.s.push(pe.s);
            tr.x.push(st.x());
            tr.y.push(st.y());
            tr.vx.push(st.vx());
            tr.ay.push(ay);
        }
        let (le, lp, lb) = DIVERGENCE;
        if pe.e.abs() > le || pe.e_psi.abs() > lp || beta.abs() > lb || !pe.e.is_finite() {
            met.diverged = true;
            met.t_diverged_s = t;
            break;
        }
    }
    let n = n_samples.max(1) as f64;
    met.e_rms_m = (e_sq / n).sqrt();
    met.psi_rms_rad = (psi_sq / n).sqrt();
    met.steer_rate_rms_radps = (steer_rate_sq / n).sqrt();
    settle(&tr, duration, &mut met);
    met.in_lane = !met.diverged && met.e_peak_m < 0.5 * LANE_WIDTH;
    if !log {
        tr = Trace::default();
    }
    Ok(Run {
        trace: tr,
        metrics: met,
    })
}

/// The closed loop of `road` with gain `k` over `link`, and its duration `[s]`.
fn build(
    p: &VehicleParams,
    road: Road,
    k: [f64; 4],
    link: &Link,
    what: &str,
) -> Result<(Simulation, f64), AppError> {
    let what = what.to_string();
    let feedback =
        Feedback::new([[k]], [-p.steering.delta_max], [p.steering.delta_max]).map_err(|e| {
            AppError::Runtime {
                what: "chapter 6 state feedback".into(),
                message: format!("{e:?}"),
            }
        })?;
    let period = match link {
        Link::Ideal => PLANT_STEP,
        _ => SAMPLE_PERIOD,
    };
    let controller = PathFollowingController { feedback, period };
    let m = road.manoeuvre()?;
    let duration = m.duration;
    let mut sim = Simulation::new(p.clone(), m, PLANT_STEP)
        .map_err(AppError::simulation(what.clone()))?
        .with_log_rate(Some(1.0));
    match link {
        Link::Ideal => {}
        Link::Constant(tau) => {
            sim = sim
                .with_sensor_channel(ChannelConfig {
                    period: SAMPLE_PERIOD,
                    delay: DelayModel::Constant(*tau),
                    dropout: DropoutModel::None,
                    seed: 0,
                })
                .map_err(AppError::simulation(what.clone()))?;
        }
        Link::Network(cfg) => {
            sim = sim
                .with_sensor_channel(cfg.clone())
                .map_err(AppError::simulation(what.clone()))?;
        }
    }
    Ok((sim.with_controller(Box::new(controller)), duration))
}

/// The settling test on the last two windows: decay ratios of `δ` and `e`
/// and the `stable` flag.
fn settle(tr: &Trace, duration: f64, met: &mut RunMetrics) {
    let t_end = duration;
    let window = |sig: &[f64], lo: f64, hi: f64| -> f64 {
        tr.t.iter()
            .zip(sig)
            .filter(|(t, _)| **t > lo && **t <= hi)
            .map(|(_, v)| v.abs())
            .fold(0.0, f64::max)
    };
    let peaks = |sig: &[f64]| -> [f64; 2] {
        [
            window(sig, t_end - 2.0 * SETTLE_WINDOW, t_end - SETTLE_WINDOW),
            window(sig, t_end - SETTLE_WINDOW, t_end + 1.0),
        ]
    };
    let ratio = |sig: &[f64], floor: f64| -> (f64, bool) {
        let [a1, a2] = peaks(sig);
        let r = if a1 > 0.0 { a2 / a1 } else { 0.0 };
        (r, a2 < DECAY_RATIO * a1 || a2 < floor)
    };
    met.delta_settle_peaks_rad = peaks(&tr.delta);
    let (rd, okd) = ratio(&tr.delta, FLOORS.0);
    let (re, oke) = ratio(&tr.e, FLOORS.1);
    met.delta_decay_ratio = rd;
    met.e_decay_ratio = re;
    met.stable = !met.diverged && okd && oke;
}

/// Largest delay `[s]` in `[0, hi]` for which the run is stable by the
/// module's rule, by bisection on constant-delay links (`iterations`
/// halvings); `hi` itself stable returns `hi`.
pub fn tolerated_delay(
    p: &VehicleParams,
    road: Road,
    k: [f64; 4],
    hi: f64,
    iterations: usize,
) -> Result<(f64, f64), AppError> {
    let stable = |tau: f64| -> Result<bool, AppError> {
        // Delays on the plant grid.
        let tau = (tau / PLANT_STEP).round() * PLANT_STEP;
        Ok(simulate(p, road, k, &Link::Constant(tau), false)?
            .metrics
            .stable)
    };
    if stable(hi)? {
        return Ok((hi, hi));
    }
    let (mut lo, mut up) = (0.0, hi);
    for _ in 0..iterations {
        let mid = 0.5 * (lo + up);
        if stable(mid)? {
            lo = mid;
        } else {
            up = mid;
        }
    }
    Ok((lo, up))
}
