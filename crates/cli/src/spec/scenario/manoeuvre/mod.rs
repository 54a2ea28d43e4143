//! The `[manoeuvre]` table: the named manoeuvre kinds with quantities in
//! units, resolved into the simulator's [`Manoeuvre`] (and, for the planned
//! ISO double lane change, its optimal-preview driver).  The open-loop
//! steering kinds are resolved in [`open_loop`], the path-following kinds
//! in [`path`].

mod open_loop;
mod path;

use lpvev_vehicle::manoeuvre::{Manoeuvre, PreviewDriver, SpeedProfile};
use lpvev_vehicle::VehicleParams;
use serde::{Deserialize, Serialize};

use super::super::quantity::{Dim, Quantity};
use super::super::SpecError;
use super::{check_speed, opt_nonneg, Overrides};

/// `[manoeuvre]`: `kind` selects the variant.  Angles are road-wheel
/// angles unless `hand_wheel = true` (then hand-wheel angles, divided by the
/// vehicle's steering ratio `i_s`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ManoeuvreSpec {
    /// J-turn / step steer: ramp to `amplitude` at `rate` from `start`, then held; speed held.
    #[serde(alias = "j_turn")]
    StepSteer {
        /// Speed [m/s].
        speed: Quantity,
        /// Final road-wheel angle `[rad]`.
        amplitude: Quantity,
        /// Ramp rate [rad/s].
        rate: Quantity,
        /// Start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]`.
        duration: Quantity,
    },
    /// `cycles` periods of `amplitude · sin(2π(t − start)/period)`; speed held.
    Sine {
        /// Speed [m/s].
        speed: Quantity,
        /// Road-wheel amplitude `[rad]`.
        amplitude: Quantity,
        /// Period `[s]`.
        period: Quantity,
        /// Number of periods (default 1).
        cycles: Option<f64>,
        /// Start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]`.
        duration: Quantity,
    },
    /// Open-loop single lane change: one sine period from `start`; speed held.
    SingleLaneChange {
        /// Speed [m/s].
        speed: Quantity,
        /// Amplitude `[rad]`.
        amplitude: Quantity,
        /// Period `[s]`.
        period: Quantity,
        /// Start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]` (default start + period + 3 s).
        duration: Option<Quantity>,
    },
    /// Sine with dwell (FMVSS 126), coasting from `speed` unless a `[speed_profile]` is given.
    SineWithDwell {
        /// Entry speed [m/s] (default 80 km/h).
        speed: Option<Quantity>,
        /// Amplitude `[rad]` (sign: initial direction).
        amplitude: Quantity,
        /// Frequency `[Hz]` (default 0.7 Hz).
        frequency: Option<Quantity>,
        /// Dwell at the second peak `[s]` (default 0.5 s).
        dwell: Option<Quantity>,
        /// Beginning of steer `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]` (default 6 s).
        duration: Option<Quantity>,
    },
    /// ISO 3888-2 double lane change with a path-following driver, coasting from `speed`.
    IsoDoubleLaneChange {
        /// Entry speed [m/s].
        speed: Quantity,
        /// Follow the path of smallest peak curvature through the lanes
        /// (with the optimal preview driver) instead of the lane centre line
        /// (pure pursuit); default false.
        planned: Option<bool>,
        /// Planned path: clearance of the body corners to the lane edges `[m]` (default 0.05 m).
        margin: Option<Quantity>,
    },
    /// Path-based single lane change (chapter 6): lateral offset over a length.
    SingleLaneChangePath {
        /// Speed [m/s].
        speed: Quantity,
        /// Lateral offset `[m]` (default 3.5 m).
        offset: Option<Quantity>,
        /// Length of the manoeuvre `[m]` (default 100 m).
        length: Option<Quantity>,
        /// Arc length where it starts `[m]` (default 50 m).
        start: Option<Quantity>,
    },
    /// Constant-radius circle with the speed ramped from `speed` to `final_speed`.
    ConstantRadius {
        /// Radius `[m]`.
        radius: Quantity,
        /// Initial speed [m/s].
        speed: Quantity,
        /// Final speed [m/s].
        final_speed: Quantity,
        /// Acceleration of the ramp [m/s²].
        accel: Quantity,
    },
    /// A path given by its curvature κ(s) (piecewise linear through the
    /// breakpoints, held outside), followed by the preview driver at a held speed.
    Path {
        /// Speed [m/s].
        speed: Quantity,
        /// Arc-length breakpoints `[m]`, strictly increasing.
        s: Vec<Quantity>,
        /// Curvature at each breakpoint [1/m], positive for left turns.
        kappa: Vec<f64>,
        /// Path length `[m]` (default last breakpoint + 50 m).
        length: Option<Quantity>,
        /// Duration `[s]` (default (length − 20 m)/speed).
        duration: Option<Quantity>,
    },
    /// Band-limited random steering (chapters 2–4) at constant speed.
    RandomSteer {
        /// Speed [m/s].
        speed: Quantity,
        /// RMS road-wheel angle before clipping `[rad]` (default 0.06 rad).
        rms: Option<Quantity>,
        /// Soft-clip level `[rad]` (default 0.28 rad).
        clip: Option<Quantity>,
        /// Cut-off frequency `[Hz]` (default 0.4 Hz).
        cutoff: Option<Quantity>,
        /// Seed of the steering sequence (default 1).
        seed: Option<u64>,
        /// Duration `[s]`.
        duration: Quantity,
    },
    /// Any manoeuvre of the simulator in its own representation (SI units;
    /// `name`, `steering`, `speed`, `mu`, `initial_speed`, `duration`); the
    /// `[road]` friction replaces its `mu`.
    Custom(Box<Manoeuvre>),
}

/// What resolving a manoeuvre needs besides its table: the vehicle (its
/// steering ratio and its track), the road friction and a campaign's
/// overrides.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    p: &'a VehicleParams,
    mu: f64,
    o: &'a Overrides,
}

impl ManoeuvreSpec {
    /// The simulator's manoeuvre and, when the kind brings one, its driver.
    pub(super) fn resolve(
        &self,
        p: &VehicleParams,
        mu: f64,
        o: &Overrides,
    ) -> Result<(Manoeuvre, Option<PreviewDriver>), SpecError> {
        let c = Ctx { p, mu, o };
        match self {
            ManoeuvreSpec::StepSteer { .. }
            | ManoeuvreSpec::Sine { .. }
            | ManoeuvreSpec::SingleLaneChange { .. }
            | ManoeuvreSpec::SineWithDwell { .. }
            | ManoeuvreSpec::RandomSteer { .. } => Ok((c.open_loop(self)?, None)),
            ManoeuvreSpec::IsoDoubleLaneChange { .. }
            | ManoeuvreSpec::SingleLaneChangePath { .. }
            | ManoeuvreSpec::ConstantRadius { .. }
            | ManoeuvreSpec::Path { .. } => c.path_following(self),
            ManoeuvreSpec::Custom(m) => Ok((c.custom(m)?, None)),
        }
    }
}

impl Ctx<'_> {
    /// Road-wheel angle `[rad]` of a written angle (hand-wheel angles ÷ i_s).
    fn angle(&self, q: &Quantity, name: &str, hw: &Option<bool>) -> Result<f64, SpecError> {
        let field = format!("manoeuvre.{name}");
        let mut a = q.si(&field, Dim::Angle)?;
        if hw.unwrap_or(false) {
            a /= self.p.steering_ratio;
        }
        if a.abs() > 0.6 {
            return Err(SpecError::field(
                &field,
                q.as_written(),
                "road-wheel angle must be within ±0.6 rad (34°)",
            ));
        }
        Ok(a)
    }

    /// The start time of an open-loop steering profile (default 1 s).
    fn start(&self, q: &Option<Quantity>) -> Result<f64, SpecError> {
        opt_nonneg(q, "manoeuvre.start", 1.0)
    }

    /// The simulator's own manoeuvre, with the road friction and the
    /// campaign's speed applied.
    fn custom(&self, m: &Manoeuvre) -> Result<Manoeuvre, SpecError> {
        let mut m = m.clone();
        m.mu = self.mu;
        if let Some(v) = self.o.speed {
            check_speed(v, "manoeuvre.initial_speed", format!("{v} m/s"))?;
            m.initial_speed = v;
            if let SpeedProfile::Constant(_) = m.speed {
                m.speed = SpeedProfile::Constant(v);
            }
        }
        Ok(m)
    }
}
