//! Parameters of the roll/pitch sprung-mass body (docs/theory/simulator.md#roll-pitch).
//!
//! Present (`VehicleParams::suspension = Some(..)`) the plant carries the roll
//! and pitch of the sprung mass as states and transfers load through the
//! suspension; absent, the planar body of docs/theory/simulator.md#loads is used.
//! With the roll/pitch body, `l_f`, `l_r` and `I_z` of [`super::VehicleParams`]
//! refer to the sprung-mass centre of gravity (the body reference point) and
//! the unsprung masses sit on the axles (docs/theory/simulator.md#rp-layout).

use crate::error::{check_nonneg, check_positive, check_range, VehicleError};

/// One axle's suspension, steering and camber kinematics.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxleSuspension {
    /// Unsprung mass of the axle (both wheels) `m_u` `[kg]`.
    pub unsprung_mass: f64,
    /// Height of the unsprung mass centre `h_u` `[m]`.
    pub unsprung_height: f64,
    /// Suspension spring rate per wheel, at the wheel `k_s` `[N/m]`.
    pub spring_rate: f64,
    /// Damping rate per wheel, at the wheel `c_s` `[N·s/m]`.
    pub damper_rate: f64,
    /// Anti-roll bar roll stiffness of the axle `K_arb` `[N·m/rad]`.
    pub anti_roll_bar: f64,
    /// Roll-centre height `h_rc` `[m]`.
    pub roll_centre_height: f64,
    /// Camber change per unit body roll `k_γ` (rad/rad, relative to the road):
    /// both wheels lean by `γ = −k_γ φ` (positive γ: wheel top to the left).
    pub camber_per_roll: f64,
    /// Camber stiffness per unit load `c_γ` `[1/rad]`: camber thrust `F_y,γ = c_γ F_z γ`.
    pub camber_stiffness: f64,
    /// Roll steer `ε` (rad of road-wheel angle per rad of roll, positive to the left).
    pub roll_steer: f64,
    /// Compliance steer `c_δ` (rad of road-wheel angle per N of axle lateral force).
    pub compliance_steer: f64,
    /// Camber thrust offset per unit load `c_γ0` that switches with the sign
    /// of the camber, `F_y += c_γ0 F_z sgn γ` (0: none, the default). Only for
    /// reproducing CommonRoad's tyre set (docs/theory/simulator.md#rp-commonroad).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub camber_offset: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_false(x: &bool) -> bool {
    !*x
}

/// The roll/pitch sprung-mass body.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionParams {
    /// Front axle.
    pub front: AxleSuspension,
    /// Rear axle.
    pub rear: AxleSuspension,
    /// Height of the sprung-mass centre of gravity `h_s` `[m]`.
    pub sprung_cg_height: f64,
    /// Roll inertia of the sprung mass about its centre of gravity `I_xs` `[kg·m²]`.
    pub ixx_sprung: f64,
    /// Pitch inertia of the sprung mass about its centre of gravity `I_ys` `[kg·m²]`.
    pub iyy_sprung: f64,
    /// Height of the pitch centre `h_pc` `[m]` (0: pitch about the ground line).
    pub pitch_centre_height: f64,
    /// Vertical stiffness of one tyre `k_t` `[N/m]`, in series with the suspension
    /// (`f64::INFINITY`: rigid tyres).
    pub tyre_vertical_stiffness: f64,
    /// Whether the tyres see the lateral velocity of the sprung-mass CG,
    /// `v_y − h' φ̇`, instead of that of the axles (false, the default), as
    /// CommonRoad's multi-body model has it. Only for reproducing that model
    /// (docs/theory/simulator.md#rp-commonroad).
    #[serde(default, skip_serializing_if = "is_false")]
    pub slip_from_sprung_velocity: bool,
}

impl AxleSuspension {
    fn validate(&self, prefix: &str) -> Result<(), VehicleError> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_positive(&f("spring_rate"), self.spring_rate)?;
        for (name, v) in [
            ("unsprung_mass", self.unsprung_mass),
            ("unsprung_height", self.unsprung_height),
            ("damper_rate", self.damper_rate),
            ("anti_roll_bar", self.anti_roll_bar),
            ("camber_stiffness", self.camber_stiffness),
        ] {
            check_nonneg(&f(name), v)?;
        }
        for (name, v) in [
            ("roll_centre_height", self.roll_centre_height),
            ("camber_per_roll", self.camber_per_roll),
            ("roll_steer", self.roll_steer),
            ("compliance_steer", self.compliance_steer),
        ] {
            check_range(&f(name), v, f64::MIN, f64::MAX, "must be finite")?;
        }
        check_range(
            &f("camber_offset"),
            self.camber_offset,
            -0.2,
            0.2,
            "camber thrust offset must be within ±0.2 per unit load",
        )?;
        check_range(
            &f("roll_steer"),
            self.roll_steer,
            -1.0,
            1.0,
            "roll steer must be within ±1 rad/rad",
        )?;
        check_range(
            &f("compliance_steer"),
            self.compliance_steer,
            -1e-4,
            1e-4,
            "compliance steer must be within ±1e-4 rad/N",
        )?;
        Ok(())
    }

    /// The axle's roll stiffness at the sprung mass `K_φ` `[N·m/rad]`: springs
    /// `k_s t²/2` plus the anti-roll bar, in series with the tyres `k_t t²/2`
    /// (docs/theory/simulator.md#rp-stiffness).
    pub fn roll_stiffness(&self, track: f64, k_tyre: f64) -> f64 {
        let k_susp = 0.5 * self.spring_rate * track * track + self.anti_roll_bar;
        series(k_susp, 0.5 * k_tyre * track * track)
    }

    /// The axle's roll damping at the sprung mass `C_φ` `[N·m·s/rad]`:
    /// `c_s t²/2`, reduced by the tyre in series as `(K_t/(K_s + K_t))²`.
    pub fn roll_damping(&self, track: f64, k_tyre: f64) -> f64 {
        let k_susp = 0.5 * self.spring_rate * track * track + self.anti_roll_bar;
        let k_t = 0.5 * k_tyre * track * track;
        0.5 * self.damper_rate * track * track * series_share(k_susp, k_t)
    }

    /// Vertical rate of one wheel at the sprung mass: spring in series with the tyre `[N/m]`.
    pub fn ride_rate(&self, k_tyre: f64) -> f64 {
        series(self.spring_rate, k_tyre)
    }

    /// Vertical damping of one wheel at the sprung mass `[N·s/m]`.
    pub fn ride_damping(&self, k_tyre: f64) -> f64 {
        self.damper_rate * series_share(self.spring_rate, k_tyre)
    }
}

/// Two springs in series (`b = ∞` gives `a`).
fn series(a: f64, b: f64) -> f64 {
    if b.is_infinite() {
        a
    } else {
        a * b / (a + b)
    }
}

/// `(b/(a + b))²`, the share of a damper parallel to `a` that remains with `b` in series.
fn series_share(a: f64, b: f64) -> f64 {
    if b.is_infinite() {
        1.0
    } else {
        let s = b / (a + b);
        s * s
    }
}

impl SuspensionParams {
    /// Checks every field; the error names it (prefix `suspension.`).
    pub fn validate(&self, total_mass: f64) -> Result<(), VehicleError> {
        self.front.validate("suspension.front")?;
        self.rear.validate("suspension.rear")?;
        for (name, v) in [
            ("suspension.sprung_cg_height", self.sprung_cg_height),
            ("suspension.ixx_sprung", self.ixx_sprung),
            ("suspension.iyy_sprung", self.iyy_sprung),
            (
                "suspension.tyre_vertical_stiffness",
                self.tyre_vertical_stiffness,
            ),
        ] {
            if name.ends_with("tyre_vertical_stiffness") && v == f64::INFINITY {
                continue;
            }
            check_positive(name, v)?;
        }
        check_range(
            "suspension.pitch_centre_height",
            self.pitch_centre_height,
            f64::MIN,
            self.sprung_cg_height,
            "must be finite and below the sprung centre of gravity",
        )?;
        let unsprung = self.front.unsprung_mass + self.rear.unsprung_mass;
        check_range(
            "suspension.unsprung_mass (front + rear)",
            unsprung,
            0.0,
            0.5 * total_mass,
            "must be less than half the total mass",
        )?;
        Ok(())
    }

    /// Sprung mass `m_s = m − m_uf − m_ur` `[kg]` for the total mass `m`.
    pub fn sprung_mass(&self, total_mass: f64) -> f64 {
        total_mass - self.front.unsprung_mass - self.rear.unsprung_mass
    }

    /// The axle `i` (0 front, 1 rear).
    pub fn axle(&self, i: usize) -> &AxleSuspension {
        if i == 0 {
            &self.front
        } else {
            &self.rear
        }
    }
}

/// The roll and pitch constants of the sprung mass (docs/theory/simulator.md#rp-equations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyConstants {
    /// Sprung mass `m_s` `[kg]`.
    pub ms: f64,
    /// Sprung CG above the roll axis `h'_s = h_s − (h_rc,f l_r + h_rc,r l_f)/L` `[m]`.
    pub h_roll: f64,
    /// Sprung CG above the pitch centre `h_p = h_s − h_pc` `[m]`.
    pub h_pitch: f64,
    /// Roll stiffness per axle `(K_φf, K_φr)` `[N·m/rad]`.
    pub k_roll: (f64, f64),
    /// Roll damping per axle `(C_φf, C_φr)` `[N·m·s/rad]`.
    pub c_roll: (f64, f64),
    /// Pitch stiffness `K_θ = 2 k_f l_f² + 2 k_r l_r²` `[N·m/rad]`.
    pub k_pitch: f64,
    /// Pitch damping `C_θ = 2 c_f l_f² + 2 c_r l_r²` `[N·m·s/rad]`.
    pub c_pitch: f64,
    /// Roll inertia about the roll axis `I_xs + m_s h'²` `[kg·m²]`.
    pub i_roll: f64,
    /// Pitch inertia about the pitch centre `I_ys + m_s h_p²` `[kg·m²]`.
    pub i_pitch: f64,
}

impl super::VehicleParams {
    /// The roll/pitch constants of `s` for this vehicle.
    pub fn body_constants(&self, s: &SuspensionParams) -> BodyConstants {
        let l = self.wheelbase();
        let ms = s.sprung_mass(self.m);
        let h_axis =
            (s.front.roll_centre_height * self.lr + s.rear.roll_centre_height * self.lf) / l;
        let h_roll = s.sprung_cg_height - h_axis;
        let h_pitch = s.sprung_cg_height - s.pitch_centre_height;
        let kt = s.tyre_vertical_stiffness;
        let (lf2, lr2) = (self.lf * self.lf, self.lr * self.lr);
        BodyConstants {
            ms,
            h_roll,
            h_pitch,
            k_roll: (
                s.front.roll_stiffness(self.tf, kt),
                s.rear.roll_stiffness(self.tr, kt),
            ),
            c_roll: (
                s.front.roll_damping(self.tf, kt),
                s.rear.roll_damping(self.tr, kt),
            ),
            k_pitch: 2.0 * (s.front.ride_rate(kt) * lf2 + s.rear.ride_rate(kt) * lr2),
            c_pitch: 2.0 * (s.front.ride_damping(kt) * lf2 + s.rear.ride_damping(kt) * lr2),
            i_roll: s.ixx_sprung + ms * h_roll * h_roll,
            i_pitch: s.iyy_sprung + ms * h_pitch * h_pitch,
        }
    }

    /// Fastest rates `[1/s]` of the roll and of the pitch mode:
    /// `max(√(K_eff/I), C/I)` with `K_eff = K − m_s g h`.
    pub fn body_modes(&self, s: &SuspensionParams) -> (f64, f64) {
        let b = self.body_constants(s);
        let rate = |k: f64, c: f64, h: f64, i: f64| {
            let k_eff = (k - b.ms * super::G * h).max(0.0);
            (k_eff / i).sqrt().max(c / i)
        };
        (
            rate(
                b.k_roll.0 + b.k_roll.1,
                b.c_roll.0 + b.c_roll.1,
                b.h_roll,
                b.i_roll,
            ),
            rate(b.k_pitch, b.c_pitch, b.h_pitch, b.i_pitch),
        )
    }

    /// Checks the suspension and that the body is statically stable in roll
    /// and pitch (`K > m_s g h`).
    pub(crate) fn validate_suspension(&self, s: &SuspensionParams) -> Result<(), VehicleError> {
        s.validate(self.m)?;
        let b = self.body_constants(s);
        let k_roll = b.k_roll.0 + b.k_roll.1;
        let margin = k_roll - b.ms * super::G * b.h_roll;
        if margin.is_nan() || margin <= 0.0 {
            return Err(VehicleError::InvalidParameter {
                field: "suspension (roll stiffness K_phi,f + K_phi,r)".into(),
                value: k_roll,
                reason: "must exceed m_s g h' (the body would fall over in roll)",
            });
        }
        let pitch_margin = b.k_pitch - b.ms * super::G * b.h_pitch;
        if pitch_margin.is_nan() || pitch_margin <= 0.0 {
            return Err(VehicleError::InvalidParameter {
                field: "suspension (pitch stiffness)".into(),
                value: b.k_pitch,
                reason: "must exceed m_s g h_p (the body would fall over in pitch)",
            });
        }
        Ok(())
    }
}
