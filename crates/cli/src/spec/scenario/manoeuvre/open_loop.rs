//! The open-loop steering manoeuvres: a steering profile (step, sine,
//! single lane change, sine with dwell) or a random steering input, at the
//! manoeuvre's speed.

use lpvev_vehicle::manoeuvre::{
    Manoeuvre, RandomSteerConfig, SpeedProfile, SteerProfile, Steering,
};

use super::super::super::quantity::{positive, Dim, Quantity};
use super::super::super::SpecError;
use super::super::{check_speed, duration, opt, opt_nonneg, path_err, speed, vehicle_error};
use super::{Ctx, ManoeuvreSpec};

/// A manoeuvre held at speed `v` with an open-loop steering profile.
fn open_loop(name: &str, profile: SteerProfile, v: f64, mu: f64, duration: f64) -> Manoeuvre {
    Manoeuvre {
        name: name.into(),
        steering: Steering::OpenLoop(profile),
        speed: SpeedProfile::Constant(v),
        mu,
        initial_speed: v,
        duration,
    }
}

/// The two fields every open-loop steering manoeuvre shares: when the
/// steering starts and whether its angles are hand-wheel angles.
#[derive(Clone, Copy)]
struct Steer<'a> {
    start: &'a Option<Quantity>,
    hand_wheel: &'a Option<bool>,
}

impl Ctx<'_> {
    /// The manoeuvre of an open-loop kind (`ManoeuvreSpec::resolve` sends
    /// only those here).
    pub(super) fn open_loop(&self, m: &ManoeuvreSpec) -> Result<Manoeuvre, SpecError> {
        match m {
            ManoeuvreSpec::StepSteer {
                speed: v,
                amplitude,
                rate,
                start: t0,
                hand_wheel,
                duration: d,
            } => self.step_steer(
                v,
                amplitude,
                rate,
                Steer {
                    start: t0,
                    hand_wheel,
                },
                d,
            ),
            ManoeuvreSpec::Sine {
                speed: v,
                amplitude,
                period,
                cycles,
                start: t0,
                hand_wheel,
                duration: d,
            } => self.sine(
                v,
                amplitude,
                period,
                cycles,
                Steer {
                    start: t0,
                    hand_wheel,
                },
                d,
            ),
            ManoeuvreSpec::SingleLaneChange {
                speed: v,
                amplitude,
                period,
                start: t0,
                hand_wheel,
                duration: d,
            } => self.single_lane_change(
                v,
                amplitude,
                period,
                Steer {
                    start: t0,
                    hand_wheel,
                },
                d,
            ),
            ManoeuvreSpec::SineWithDwell {
                speed: v,
                amplitude,
                frequency,
                dwell,
                start: t0,
                hand_wheel,
                duration: d,
            } => self.sine_with_dwell(
                v,
                amplitude,
                frequency,
                dwell,
                Steer {
                    start: t0,
                    hand_wheel,
                },
                d,
            ),
            ManoeuvreSpec::RandomSteer {
                speed: v,
                rms,
                clip,
                cutoff,
                seed,
                duration: d,
            } => self.random_steer(v, rms, clip, cutoff, seed, d),
            _ => unreachable!("not an open-loop manoeuvre kind"),
        }
    }

    /// The step steer (J-turn).
    fn step_steer(
        &self,
        v: &Quantity,
        amplitude: &Quantity,
        rate: &Quantity,
        steer: Steer,
        d: &Quantity,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { p, mu, o } = *self;
        let Steer {
            start: t0,
            hand_wheel,
        } = steer;
        let mut rate = positive(rate, "manoeuvre.rate", Dim::AngularRate)?;
        if hand_wheel.unwrap_or(false) {
            rate /= p.steering_ratio;
        }
        Ok(open_loop(
            "step_steer",
            SteerProfile::Step {
                t0: self.start(t0)?,
                amplitude: self.angle(amplitude, "amplitude", hand_wheel)?,
                rate,
            },
            speed(v, o)?,
            mu,
            duration(d)?,
        ))
    }

    /// The sine steer.
    fn sine(
        &self,
        v: &Quantity,
        amplitude: &Quantity,
        period: &Quantity,
        cycles: &Option<f64>,
        steer: Steer,
        d: &Quantity,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let Steer {
            start: t0,
            hand_wheel,
        } = steer;
        let cycles = cycles.unwrap_or(1.0);
        if !(cycles.is_finite() && cycles > 0.0) {
            return Err(SpecError::field(
                "manoeuvre.cycles",
                format!("{cycles}"),
                "must be > 0",
            ));
        }
        Ok(open_loop(
            "sine",
            SteerProfile::Sine {
                t0: self.start(t0)?,
                amplitude: self.angle(amplitude, "amplitude", hand_wheel)?,
                period: positive(period, "manoeuvre.period", Dim::Time)?,
                cycles,
            },
            speed(v, o)?,
            mu,
            duration(d)?,
        ))
    }

    /// The single lane change (one sine period).
    fn single_lane_change(
        &self,
        v: &Quantity,
        amplitude: &Quantity,
        period: &Quantity,
        steer: Steer,
        d: &Option<Quantity>,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let Steer {
            start: t0,
            hand_wheel,
        } = steer;
        let t0 = self.start(t0)?;
        let period = positive(period, "manoeuvre.period", Dim::Time)?;
        let d = match d {
            Some(q) => duration(q)?,
            None => t0 + period + 3.0,
        };
        Ok(open_loop(
            "single_lane_change",
            SteerProfile::SineOnce {
                t0,
                amplitude: self.angle(amplitude, "amplitude", hand_wheel)?,
                period,
            },
            speed(v, o)?,
            mu,
            d,
        ))
    }

    /// The sine with dwell (coasting).
    fn sine_with_dwell(
        &self,
        v: &Option<Quantity>,
        amplitude: &Quantity,
        frequency: &Option<Quantity>,
        dwell: &Option<Quantity>,
        steer: Steer,
        d: &Option<Quantity>,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let Steer {
            start: t0,
            hand_wheel,
        } = steer;
        let v = match v {
            Some(q) => speed(q, o)?,
            None => match o.speed {
                Some(s) => check_speed(s, "manoeuvre.speed", format!("{s} m/s"))?,
                None => 80.0 / 3.6,
            },
        };
        let mut m = open_loop(
            "sine_with_dwell",
            SteerProfile::SineWithDwell {
                t0: self.start(t0)?,
                amplitude: self.angle(amplitude, "amplitude", hand_wheel)?,
                frequency: opt(frequency, "manoeuvre.frequency", Dim::Frequency, 0.7)?,
                dwell: opt_nonneg(dwell, "manoeuvre.dwell", 0.5)?,
            },
            v,
            mu,
            match d {
                Some(q) => duration(q)?,
                None => 6.0,
            },
        );
        m.speed = SpeedProfile::Coast;
        Ok(m)
    }

    /// The random steering input.
    fn random_steer(
        &self,
        v: &Quantity,
        rms: &Option<Quantity>,
        clip: &Option<Quantity>,
        cutoff: &Option<Quantity>,
        seed: &Option<u64>,
        d: &Quantity,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let mut c = RandomSteerConfig {
            duration: duration(d)?,
            seed: o.seed.or(*seed).unwrap_or(1),
            ..Default::default()
        };
        if let Some(q) = rms {
            c.rms = positive(q, "manoeuvre.rms", Dim::Angle)?;
        }
        if let Some(q) = clip {
            c.clip = positive(q, "manoeuvre.clip", Dim::Angle)?;
        }
        if let Some(q) = cutoff {
            c.cutoff_hz = positive(q, "manoeuvre.cutoff", Dim::Frequency)?;
        }
        c.validate().map_err(|e| vehicle_error("manoeuvre", e))?;
        Manoeuvre::random_steer(&c, speed(v, o)?, mu).map_err(path_err)
    }
}
