//! Loading scenarios from files: every piece of scenario data is a serde type.
//!
//! Vehicle parameter sets ([`VehicleParams`](crate::VehicleParams) and its
//! parts, the tyre set [`TyreParams`](crate::tyre::TyreParams)), manoeuvres
//! ([`Manoeuvre`], with its steering profile, path and speed profile, the
//! random-steering settings and the ISO 3888-2 layout), sensor settings
//! ([`SensorConfig`]), the networked channel ([`ChannelConfig`]), steering
//! faults ([`ScheduledFault`]) and the preview driver's settings
//! ([`OptimalPreview`]) derive `Serialize`/`Deserialize` with
//! `deny_unknown_fields`, so a misspelt key is an error. Units are those of
//! the field docs (SI: m, s, rad, N, kg). This crate does not parse files
//! itself; a front end deserialises (e.g. with `toml::from_str`) and then
//! **must** call `validate()`, which rejects non-finite and out-of-range
//! values with an error naming the field (dotted path) and the value.
//!
//! Representation: structs are tables; enums are externally tagged with the
//! variant name (`steering = { OpenLoop = { SineWithDwell = { t0 = 1.0, … } } }`,
//! `speed = { Constant = 22.2 }`, `speed = "Coast"`); an unbounded dropout
//! count is written by omitting `max_consecutive`.

use crate::error::{check_nonneg, check_positive, check_range, VehicleError};
use crate::manoeuvre::{
    IsoDoubleLaneChange, Manoeuvre, OptimalPreview, Path, RandomSteerConfig, SpeedProfile,
    SteerProfile, Steering,
};
use crate::network::ChannelConfig;
use crate::plant::{ScheduledFault, SteeringFault};
use crate::sensors::SensorConfig;

fn finite(field: &str, v: f64) -> Result<f64, VehicleError> {
    check_range(field, v, f64::MIN, f64::MAX, "must be finite")
}

/// Checks `(t, value)` breakpoints: finite, t strictly increasing, at least one.
fn breakpoints(field: &str, points: &[(f64, f64)]) -> Result<(), VehicleError> {
    if points.is_empty() {
        return Err(VehicleError::InvalidParameter {
            field: field.to_string(),
            value: 0.0,
            reason: "needs at least one breakpoint",
        });
    }
    for (k, &(t, v)) in points.iter().enumerate() {
        finite(&format!("{field}[{k}].t"), t)?;
        finite(&format!("{field}[{k}].value"), v)?;
        if k > 0 && t <= points[k - 1].0 {
            return Err(VehicleError::InvalidParameter {
                field: format!("{field}[{k}].t"),
                value: t,
                reason: "breakpoint times must increase strictly",
            });
        }
    }
    Ok(())
}

impl Manoeuvre {
    /// Checks every field (after loading from a file); the error names the
    /// field as `manoeuvre.…` and its value.
    pub fn validate(&self) -> Result<(), VehicleError> {
        check_range(
            "manoeuvre.mu",
            self.mu,
            0.0,
            2.0,
            "road friction must be in [0, 2]",
        )?;
        check_range(
            "manoeuvre.initial_speed",
            self.initial_speed,
            0.0,
            100.0,
            "must be in [0, 100] m/s",
        )?;
        check_range(
            "manoeuvre.duration",
            self.duration,
            f64::MIN_POSITIVE,
            1e6,
            "must be in (0, 1e6] s",
        )?;
        match &self.steering {
            Steering::OpenLoop(p) => p.validate("manoeuvre.steering")?,
            Steering::FollowPath(p) => p.validate("manoeuvre.steering.path")?,
        }
        self.speed.validate("manoeuvre.speed")
    }
}

impl SteerProfile {
    /// Checks the profile; `prefix` names it in errors.
    pub fn validate(&self, prefix: &str) -> Result<(), VehicleError> {
        let f = |n: &str| format!("{prefix}.{n}");
        let angle = |n: &str, v: f64| {
            check_range(
                &f(n),
                v,
                -std::f64::consts::PI,
                std::f64::consts::PI,
                "must be a finite angle in [-π, π] rad",
            )
        };
        match *self {
            SteerProfile::Straight => {}
            SteerProfile::Step {
                t0,
                amplitude,
                rate,
            } => {
                finite(&f("t0"), t0)?;
                angle("amplitude", amplitude)?;
                // An ideal step is rate = +∞.
                if rate.is_nan() || rate <= 0.0 {
                    return Err(VehicleError::InvalidParameter {
                        field: f("rate"),
                        value: rate,
                        reason: "must be > 0 (inf for an ideal step)",
                    });
                }
            }
            SteerProfile::SineOnce {
                t0,
                amplitude,
                period,
            } => {
                finite(&f("t0"), t0)?;
                angle("amplitude", amplitude)?;
                check_positive(&f("period"), period)?;
            }
            SteerProfile::Sine {
                t0,
                amplitude,
                period,
                cycles,
            } => {
                finite(&f("t0"), t0)?;
                angle("amplitude", amplitude)?;
                check_positive(&f("period"), period)?;
                check_positive(&f("cycles"), cycles)?;
            }
            SteerProfile::SineWithDwell {
                t0,
                amplitude,
                frequency,
                dwell,
            } => {
                finite(&f("t0"), t0)?;
                angle("amplitude", amplitude)?;
                check_positive(&f("frequency"), frequency)?;
                check_nonneg(&f("dwell"), dwell)?;
            }
            SteerProfile::Random(ref r) => {
                if r.samples.is_empty() {
                    return Err(VehicleError::InvalidParameter {
                        field: f("samples"),
                        value: 0.0,
                        reason: "needs at least one sample",
                    });
                }
                for (k, &v) in r.samples.iter().enumerate() {
                    angle(&format!("samples[{k}]"), v)?;
                }
            }
        }
        Ok(())
    }
}

impl Path {
    /// Checks a loaded path: five columns of equal length ≥ 2, finite,
    /// arc length strictly increasing; `prefix` names it in errors.
    pub fn validate(&self, prefix: &str) -> Result<(), VehicleError> {
        let n = self.s.len();
        for (name, col) in [
            ("x", &self.x),
            ("y", &self.y),
            ("psi", &self.psi),
            ("kappa", &self.kappa),
        ] {
            if col.len() != n {
                return Err(VehicleError::InvalidParameter {
                    field: format!("{prefix}.{name}"),
                    value: col.len() as f64,
                    reason: "must have as many samples as `s`",
                });
            }
        }
        if n < 2 {
            return Err(VehicleError::InvalidParameter {
                field: format!("{prefix}.s"),
                value: n as f64,
                reason: "needs at least two samples",
            });
        }
        for k in 0..n {
            for (name, col) in [
                ("s", &self.s),
                ("x", &self.x),
                ("y", &self.y),
                ("psi", &self.psi),
                ("kappa", &self.kappa),
            ] {
                finite(&format!("{prefix}.{name}[{k}]"), col[k])?;
            }
            if k > 0 && self.s[k] <= self.s[k - 1] {
                return Err(VehicleError::InvalidParameter {
                    field: format!("{prefix}.s[{k}]"),
                    value: self.s[k],
                    reason: "arc length must increase strictly",
                });
            }
        }
        Ok(())
    }
}

impl SpeedProfile {
    /// Checks the profile; `prefix` names it in errors.
    pub fn validate(&self, prefix: &str) -> Result<(), VehicleError> {
        let f = |n: &str| format!("{prefix}.{n}");
        let speed = |n: &str, v: f64| check_range(&f(n), v, 0.0, 100.0, "must be in [0, 100] m/s");
        match *self {
            SpeedProfile::Constant(v) => {
                speed("Constant", v)?;
            }
            SpeedProfile::Ramp {
                v0,
                v1,
                t0,
                duration,
            } => {
                speed("v0", v0)?;
                speed("v1", v1)?;
                finite(&f("t0"), t0)?;
                check_nonneg(&f("duration"), duration)?;
            }
            SpeedProfile::Table(ref points) => {
                breakpoints(&f("Table"), points)?;
                for (k, &(_, v)) in points.iter().enumerate() {
                    speed(&format!("Table[{k}].value"), v)?;
                }
            }
            SpeedProfile::Coast => {}
            SpeedProfile::Torque(t) => {
                finite(&f("Torque"), t)?;
            }
            SpeedProfile::Force {
                ref points,
                cutoff_speed,
            } => {
                breakpoints(&f("points"), points)?;
                speed("cutoff_speed", cutoff_speed)?;
            }
            SpeedProfile::Brake { t0, torque } => {
                finite(&f("t0"), t0)?;
                check_nonneg(&f("torque"), torque)?;
            }
        }
        Ok(())
    }
}

impl RandomSteerConfig {
    /// Checks the settings with the limits of [`crate::manoeuvre::RandomSteer::generate`].
    pub fn validate(&self) -> Result<(), VehicleError> {
        check_range(
            "random_steer.cutoff_hz",
            self.cutoff_hz,
            f64::MIN_POSITIVE,
            0.5 * crate::manoeuvre::random_steer::RATE_HZ,
            "must be in (0, 50) Hz",
        )?;
        check_positive("random_steer.rms", self.rms)?;
        check_positive("random_steer.clip", self.clip)?;
        check_range(
            "random_steer.duration",
            self.duration,
            f64::MIN_POSITIVE,
            1e6,
            "must be in (0, 1e6] s",
        )?;
        Ok(())
    }
}

impl IsoDoubleLaneChange {
    /// Checks the layout.
    pub fn validate(&self) -> Result<(), VehicleError> {
        check_range(
            "iso3888.width",
            self.width,
            0.5,
            5.0,
            "vehicle width must be in [0.5, 5] m",
        )?;
        finite("iso3888.x0", self.x0)?;
        Ok(())
    }
}

impl OptimalPreview {
    /// Checks the driver settings.
    pub fn validate(&self) -> Result<(), VehicleError> {
        check_range(
            "driver.preview_time",
            self.preview_time,
            1e-3,
            10.0,
            "must be in [0.001, 10] s",
        )?;
        check_range(
            "driver.points",
            self.points as f64,
            1.0,
            1000.0,
            "must be in 1..=1000",
        )?;
        check_range(
            "driver.stiffness_scale",
            self.stiffness_scale,
            0.05,
            20.0,
            "must be in [0.05, 20]",
        )?;
        Ok(())
    }
}

impl SensorConfig {
    /// Checks every noise level, rate and quantum; the error names the field.
    pub fn validate(&self) -> Result<(), VehicleError> {
        for (name, v) in [
            ("sensors.gyro.sigma", self.gyro.sigma),
            ("sensors.gyro.bias_walk", self.gyro.bias_walk),
            ("sensors.accel_sigma", self.accel_sigma),
            ("sensors.wheel_sigma", self.wheel_sigma),
            ("sensors.gps.latency", self.gps.latency),
            ("sensors.gps.sigma_v", self.gps.sigma_v),
            ("sensors.gps.sigma_pos", self.gps.sigma_pos),
            ("sensors.gps.sigma_psi", self.gps.sigma_psi),
            ("sensors.encoder_quantum", self.encoder_quantum),
        ] {
            check_nonneg(name, v)?;
        }
        finite("sensors.gyro.bias0", self.gyro.bias0)?;
        finite("sensors.accel_bias", self.accel_bias)?;
        if let Some(f) = self.gyro.lowpass_hz {
            check_positive("sensors.gyro.lowpass_hz", f)?;
        }
        check_positive("sensors.gps.rate_hz", self.gps.rate_hz)?;
        check_range(
            "sensors.vx_factor_half_width",
            self.vx_factor_half_width,
            0.0,
            0.999,
            "must be in [0, 1)",
        )?;
        check_positive("sensors.vx_factor_hold", self.vx_factor_hold)?;
        check_range(
            "sensors.wheel_radius_error",
            self.wheel_radius_error,
            -0.5,
            0.5,
            "must be in [-0.5, 0.5]",
        )?;
        check_range(
            "sensors.wheel_radius_per_load",
            self.wheel_radius_per_load,
            -1e-4,
            1e-4,
            "must be in [-1e-4, 1e-4] m/N",
        )?;
        Ok(())
    }
}

impl ScheduledFault {
    /// Checks the start time and the fault's parameter.
    pub fn validate(&self) -> Result<(), VehicleError> {
        check_nonneg("fault.at", self.at)?;
        match self.fault {
            SteeringFault::Stuck | SteeringFault::CompleteFailure => {}
            SteeringFault::GainLoss(k) => {
                check_range(
                    "fault.GainLoss",
                    k,
                    0.0,
                    2.0,
                    "effectiveness must be in [0, 2]",
                )?;
            }
            SteeringFault::Bias(b) => {
                check_range(
                    "fault.Bias",
                    b,
                    -1.2,
                    1.2,
                    "bias must be in [-1.2, 1.2] rad",
                )?;
            }
            SteeringFault::RateLimit(x) => {
                // +∞ is allowed (no limit).
                if x.is_nan() || x < 0.0 {
                    return Err(VehicleError::InvalidParameter {
                        field: "fault.RateLimit".into(),
                        value: x,
                        reason: "must be >= 0 rad/s",
                    });
                }
            }
        }
        Ok(())
    }
}

/// Checks a fault schedule (every entry; the error names its index).
pub fn validate_faults(faults: &[ScheduledFault]) -> Result<(), VehicleError> {
    for (k, f) in faults.iter().enumerate() {
        f.validate().map_err(|e| match e {
            VehicleError::InvalidParameter {
                field,
                value,
                reason,
            } => VehicleError::InvalidParameter {
                field: field.replacen("fault", &format!("faults[{k}]"), 1),
                value,
                reason,
            },
            other => other,
        })?;
    }
    Ok(())
}

/// [`ChannelConfig::validate`] is the channel's check; re-exported here so
/// that every loadable type's check is listed in one module.
pub fn validate_channel(c: &ChannelConfig) -> Result<(), VehicleError> {
    c.validate()
}
