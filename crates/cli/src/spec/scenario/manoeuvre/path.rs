//! The path-following manoeuvres: the ISO 3888-1 double lane change, the
//! single lane change path, the constant-radius circle and a path given by
//! its curvature, followed by the simulator's driver.

use lpvev_vehicle::manoeuvre::speed::interpolate;
use lpvev_vehicle::manoeuvre::{
    Manoeuvre, OptimalPreview, Path, PreviewDriver, SpeedProfile, Steering,
};

use super::super::super::quantity::{nonneg, positive, Dim, Quantity};
use super::super::super::SpecError;
use super::super::{check_speed, duration, opt, path_err, speed};
use super::{Ctx, ManoeuvreSpec};

impl Ctx<'_> {
    /// The manoeuvre and driver of a path-following kind
    /// (`ManoeuvreSpec::resolve` sends only those here).
    pub(super) fn path_following(
        &self,
        m: &ManoeuvreSpec,
    ) -> Result<(Manoeuvre, Option<PreviewDriver>), SpecError> {
        match m {
            ManoeuvreSpec::IsoDoubleLaneChange {
                speed: v,
                planned,
                margin,
            } => self.iso_double_lane_change(v, planned, margin),
            ManoeuvreSpec::SingleLaneChangePath {
                speed: v,
                offset,
                length,
                start: s0,
            } => Ok((self.single_lane_change_path(v, offset, length, s0)?, None)),
            ManoeuvreSpec::ConstantRadius {
                radius,
                speed: v,
                final_speed,
                accel,
            } => Ok((self.constant_radius(radius, v, final_speed, accel)?, None)),
            ManoeuvreSpec::Path {
                speed: v,
                s,
                kappa,
                length,
                duration: d,
            } => Ok((self.path(v, s, kappa, length, d)?, None)),
            _ => unreachable!("not a path-following manoeuvre kind"),
        }
    }

    /// The ISO 3888-1 double lane change, with the optimal-preview driver when `planned`.
    fn iso_double_lane_change(
        &self,
        v: &Quantity,
        planned: &Option<bool>,
        margin: &Option<Quantity>,
    ) -> Result<(Manoeuvre, Option<PreviewDriver>), SpecError> {
        let Ctx { p, mu, o } = *self;
        let mut driver = None;
        let v = speed(v, o)?;
        let m = if planned.unwrap_or(false) {
            let margin = match margin {
                Some(q) => nonneg(q, "manoeuvre.margin", Dim::Length)?,
                None => 0.05,
            };
            driver = Some(PreviewDriver::optimal_preview(OptimalPreview::default()));
            Manoeuvre::iso_double_lane_change_planned(p, v, mu, margin).map_err(path_err)?
        } else {
            if margin.is_some() {
                return Err(SpecError::field(
                    "manoeuvre.margin",
                    "(given)",
                    "only with planned = true",
                ));
            }
            Manoeuvre::iso_double_lane_change(p, v, mu).map_err(path_err)?
        };
        Ok((m, driver))
    }

    /// The single lane change as a path to follow.
    fn single_lane_change_path(
        &self,
        v: &Quantity,
        offset: &Option<Quantity>,
        length: &Option<Quantity>,
        s0: &Option<Quantity>,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let offset = match offset {
            Some(q) => q.si("manoeuvre.offset", Dim::Length)?,
            None => 3.5,
        };
        Manoeuvre::single_lane_change_path(
            offset,
            opt(length, "manoeuvre.length", Dim::Length, 100.0)?,
            match s0 {
                Some(q) => nonneg(q, "manoeuvre.start", Dim::Length)?,
                None => 50.0,
            },
            speed(v, o)?,
            mu,
        )
        .map_err(path_err)
    }

    /// The constant-radius circle at increasing speed.
    fn constant_radius(
        &self,
        radius: &Quantity,
        v: &Quantity,
        final_speed: &Quantity,
        accel: &Quantity,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let v0 = speed(v, o)?;
        let v1 = positive(final_speed, "manoeuvre.final_speed", Dim::Speed)?;
        check_speed(v1, "manoeuvre.final_speed", final_speed.as_written())?;
        if v1 <= v0 {
            return Err(SpecError::field(
                "manoeuvre.final_speed",
                final_speed.as_written(),
                format!("must exceed the initial speed {v0} m/s"),
            ));
        }
        Manoeuvre::constant_radius(
            positive(radius, "manoeuvre.radius", Dim::Length)?,
            v0,
            v1,
            positive(accel, "manoeuvre.accel", Dim::Acceleration)?,
            mu,
        )
        .map_err(path_err)
    }

    /// A path given by its curvature at arc-length breakpoints.
    fn path(
        &self,
        v: &Quantity,
        s: &[Quantity],
        kappa: &[f64],
        length: &Option<Quantity>,
        d: &Option<Quantity>,
    ) -> Result<Manoeuvre, SpecError> {
        let Ctx { mu, o, .. } = *self;
        let v = speed(v, o)?;
        if s.is_empty() || s.len() != kappa.len() {
            return Err(SpecError::field(
                "manoeuvre.kappa",
                format!("{} values", kappa.len()),
                format!(
                    "needs one value per breakpoint of `s` ({}), at least one",
                    s.len()
                ),
            ));
        }
        let mut points: Vec<(f64, f64)> = Vec::with_capacity(s.len());
        for (i, (q, &k)) in s.iter().zip(kappa).enumerate() {
            let si = nonneg(q, &format!("manoeuvre.s[{i}]"), Dim::Length)?;
            if i > 0 && si <= points[i - 1].0 {
                return Err(SpecError::field(
                    &format!("manoeuvre.s[{i}]"),
                    q.as_written(),
                    "arc lengths must increase strictly",
                ));
            }
            if !(k.is_finite() && k.abs() <= 1.0) {
                return Err(SpecError::field(
                    &format!("manoeuvre.kappa[{i}]"),
                    format!("{k}"),
                    "curvature must lie in [-1, 1] 1/m",
                ));
            }
            points.push((si, k));
        }
        let last = points[points.len() - 1].0;
        let length = match length {
            Some(q) => positive(q, "manoeuvre.length", Dim::Length)?,
            None => last + 50.0,
        };
        if !(length > 25.0 && length <= 1e5) {
            return Err(SpecError::field(
                "manoeuvre.length",
                format!("{length} m"),
                "must lie in (25, 100000] m",
            ));
        }
        let path =
            Path::from_curvature(|x| interpolate(&points, x), length, 0.05).map_err(path_err)?;
        Ok(Manoeuvre {
            name: "path".into(),
            steering: Steering::FollowPath(path),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration: match d {
                Some(q) => duration(q)?,
                None => (length - 20.0) / v,
            },
        })
    }
}
