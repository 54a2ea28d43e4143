//! Vehicle parameters: one struct read by the nonlinear plant *and* by the
//! linear design models, so a design and its validation never disagree on a
//! number.  Units are SI throughout (kg, m, N, rad, s).
//!
//! [`VehicleParams::validate`] checks every field and names the offending one;
//! the book presets live in [`presets`].

pub mod derived;
pub mod presets;
pub mod suspension;

pub use derived::DerivedQuantities;
pub use suspension::{AxleSuspension, SuspensionParams};

use crate::error::{check_nonneg, check_positive, check_range, VehicleError};
use crate::tyre::TyreParams;

/// Gravitational acceleration [m/s²] used by all presets (the book's value).
pub const G: f64 = 9.81;

/// In-wheel motor (or unified torque actuator) parameters, identical on all four wheels.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Maximum (drive) torque `T_m,max` [N·m].
    pub t_max: f64,
    /// Minimum torque [N·m] (≤ 0; regeneration, or the braking end of a unified actuator).
    pub t_min: f64,
    /// Peak power per motor `P_max` `[W]`; `f64::INFINITY` disables the power limit.
    pub p_max: f64,
    /// First-order lag time constant `τ_m` `[s]`.
    pub tau: f64,
    /// Motor gain `k` of chapter 7, `T = k·u` [N·m per unit command].
    pub gain: f64,
    /// Battery power limit `Σ|T_m,i ω_i| ≤ P_batt` `[W]` (`f64::INFINITY`: none).
    pub battery_power: f64,
}

/// Friction brakes (torque magnitude per wheel).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeParams {
    /// Maximum brake torque of each front wheel [N·m].
    pub t_max_front: f64,
    /// Maximum brake torque of each rear wheel [N·m].
    pub t_max_rear: f64,
    /// First-order lag `τ_b` `[s]`.
    pub tau: f64,
}

/// Which steering model drives the front road-wheel angle δ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SteeringMode {
    /// Mode K: δ = δ_cmd (ideal), limited to `delta_max`.
    Kinematic,
    /// Mode A: position-controlled actuator, `δ̇ = clamp((δ_cmd − δ)/τ_s, ±δ̇_max)` (ch. 4 AFS).
    Actuator,
    /// Mode D: rigid rack on the kingpins, `J_eff δ̈ + b_eff δ̇ = r_σ(F_x2 − F_x1) + ΣM_al + τ_act − …` (ch. 5).
    Kingpin,
}

/// Steering-system parameters (docs/theory/simulator.md#steering).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringParams {
    /// Steering model.
    pub mode: SteeringMode,
    /// Road-wheel angle limit `δ_max` `[rad]` (0.6).
    pub delta_max: f64,
    /// Mode A time constant `τ_s` `[s]` (AS-11: 0.05).
    pub tau_actuator: f64,
    /// Mode A rate limit `δ̇_max` at the road wheel [rad/s] (AS-11: 6.38/i_s).
    pub rate_max: f64,
    /// Mode D effective inertia `J_eff` [kg·m²].
    pub j_eff: f64,
    /// Mode D effective damping `b_eff` [N·m·s/rad].
    pub b_eff: f64,
    /// Scrub radius `r_σ` `[m]`.
    pub r_sigma: f64,
    /// Mechanical (caster) trail `t_m` `[m]` (AS-12: 0).
    pub mech_trail: f64,
    /// Coulomb friction torque `τ_f` [N·m].
    pub tau_friction: f64,
    /// End-stop stiffness `k_stop` [N·m/rad].
    pub k_stop: f64,
    /// End-stop damping `c_stop` [N·m·s/rad].
    pub c_stop: f64,
    /// Mode K: optional second-order filter of δ_cmd with this natural
    /// frequency `[Hz]` and damping 0.7 (docs/theory/simulator.md#steering: 10 Hz); `None` is the
    /// ideal angle.
    pub kinematic_filter_hz: Option<f64>,
}

/// Low-speed handling of the tyre slips (docs/theory/simulator.md#transient-slip, #low-speed).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowSpeedParams {
    /// Speed floor `v_ε` of the reported slips and sideslip [m/s] (0.5).
    pub v_eps: f64,
    /// Speed below which the tyre springs get extra damping `v_low` [m/s] (AS-06: 1.0).
    pub v_low: f64,
    /// Damping ratio `ζ_low` of that damping (AS-06: 0.5).
    pub zeta_low: f64,
}

/// Complete parameter set of one vehicle.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Preset name (written to log headers).
    pub name: String,
    /// Total mass `m` `[kg]`.
    pub m: f64,
    /// Yaw inertia `I_z` [kg·m²] (roll/pitch body: about the sprung-mass CG).
    pub iz: f64,
    /// CG to front axle `l_f` `[m]` (roll/pitch body: from the sprung-mass CG).
    pub lf: f64,
    /// CG to rear axle `l_r` `[m]` (roll/pitch body: from the sprung-mass CG).
    pub lr: f64,
    /// Front track `t_f` (full width between tyre centres) `[m]`.
    pub tf: f64,
    /// Rear track `t_r` `[m]`.
    pub tr: f64,
    /// Body width `W` `[m]` (ISO 3888-2 lane widths).
    pub width: f64,
    /// CG height `h_CG` `[m]`.
    pub h_cg: f64,
    /// Effective rolling radius `R_e` `[m]`.
    pub re: f64,
    /// Wheel spin inertia `I_w` (wheel + motor rotor) [kg·m²].
    pub iw: f64,
    /// Steering ratio `i_s = δ_sw/δ`.
    pub steering_ratio: f64,
    /// Drag area `C_d A` `[m²]`.
    pub cd_a: f64,
    /// Air density `ρ_air` [kg/m³].
    pub rho_air: f64,
    /// Rolling-resistance coefficient `f_r`.
    pub fr: f64,
    /// Road grade `θ` `[rad]`, positive uphill.
    pub grade: f64,
    /// Time constant `τ_LT` of the load-transfer filter `[s]` (AS-03: 0.05).
    pub tau_load_transfer: f64,
    /// Whether the tyre aligning moments act on the body's yaw balance (AS-02: yes).
    pub aligning_moment_in_yaw: bool,
    /// Front tyres.
    pub tyre_front: TyreParams,
    /// Rear tyres.
    pub tyre_rear: TyreParams,
    /// In-wheel motors.
    pub motor: MotorParams,
    /// Friction brakes.
    pub brake: BrakeParams,
    /// Steering system.
    pub steering: SteeringParams,
    /// Low-speed slip handling.
    pub low_speed: LowSpeedParams,
    /// Relative cornering-stiffness uncertainty the designs assume (e.g. 0.4 for ±40 %).
    pub cornering_uncertainty: f64,
    /// The roll/pitch sprung-mass body (docs/theory/simulator.md#roll-pitch); absent
    /// (the default) is the planar body with filtered load transfer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub suspension: Option<SuspensionParams>,
}

impl VehicleParams {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<(), VehicleError> {
        for (name, v) in [
            ("m", self.m),
            ("iz", self.iz),
            ("lf", self.lf),
            ("lr", self.lr),
            ("tf", self.tf),
            ("tr", self.tr),
            ("width", self.width),
            ("re", self.re),
            ("iw", self.iw),
            ("steering_ratio", self.steering_ratio),
            ("rho_air", self.rho_air),
            ("tau_load_transfer", self.tau_load_transfer),
            ("motor.tau", self.motor.tau),
            ("motor.gain", self.motor.gain),
            ("motor.p_max", self.motor.p_max),
            ("motor.battery_power", self.motor.battery_power),
            ("brake.tau", self.brake.tau),
            ("steering.delta_max", self.steering.delta_max),
            ("steering.tau_actuator", self.steering.tau_actuator),
            ("steering.rate_max", self.steering.rate_max),
            ("steering.j_eff", self.steering.j_eff),
            ("steering.b_eff", self.steering.b_eff),
            ("low_speed.v_eps", self.low_speed.v_eps),
            ("low_speed.v_low", self.low_speed.v_low),
        ] {
            // p_max and battery_power may be +∞ (no limit).
            if (name == "motor.p_max" || name == "motor.battery_power") && v == f64::INFINITY {
                continue;
            }
            check_positive(name, v)?;
        }
        for (name, v) in [
            ("h_cg", self.h_cg),
            ("cd_a", self.cd_a),
            ("fr", self.fr),
            ("motor.t_max", self.motor.t_max),
            ("brake.t_max_front", self.brake.t_max_front),
            ("brake.t_max_rear", self.brake.t_max_rear),
            ("steering.r_sigma", self.steering.r_sigma),
            ("steering.mech_trail", self.steering.mech_trail),
            ("steering.tau_friction", self.steering.tau_friction),
            ("steering.k_stop", self.steering.k_stop),
            ("steering.c_stop", self.steering.c_stop),
            ("low_speed.zeta_low", self.low_speed.zeta_low),
            ("cornering_uncertainty", self.cornering_uncertainty),
        ] {
            check_nonneg(name, v)?;
        }
        check_range(
            "motor.t_min",
            self.motor.t_min,
            f64::MIN,
            0.0,
            "must be finite and <= 0",
        )?;
        check_range("grade", self.grade, -0.5, 0.5, "must be within ±0.5 rad")?;
        check_range(
            "fr",
            self.fr,
            0.0,
            0.1,
            "rolling-resistance coefficient must be in [0, 0.1]",
        )?;
        check_range(
            "steering.delta_max",
            self.steering.delta_max,
            0.0,
            1.2,
            "road-wheel angle limit must be in (0, 1.2] rad",
        )?;
        if let Some(f) = self.steering.kinematic_filter_hz {
            check_positive("steering.kinematic_filter_hz", f)?;
        }
        self.tyre_front.validate("tyre_front")?;
        self.tyre_rear.validate("tyre_rear")?;
        if let Some(s) = &self.suspension {
            self.validate_suspension(s)?;
        }
        // A CG so high that a 1 g manoeuvre lifts a whole axle is a typo, not a car.
        check_range(
            "h_cg",
            self.h_cg,
            0.0,
            self.lf.min(self.lr) + self.lf.max(self.lr),
            "must be below the wheelbase",
        )?;
        Ok(())
    }

    /// Wheelbase `L = l_f + l_r` `[m]`.
    #[inline]
    pub fn wheelbase(&self) -> f64 {
        self.lf + self.lr
    }

    /// Static normal load of one front tyre `m g l_r/(2L)` `[N]`; with the
    /// roll/pitch body `(m_s g l_r/L + m_uf g)/2` (docs/theory/simulator.md#rp-layout).
    pub fn fz_static_front(&self) -> f64 {
        match &self.suspension {
            None => self.m * G * self.lr / (2.0 * self.wheelbase()),
            Some(s) => {
                0.5 * G
                    * (s.sprung_mass(self.m) * self.lr / self.wheelbase() + s.front.unsprung_mass)
            }
        }
    }

    /// Static normal load of one rear tyre `m g l_f/(2L)` `[N]`; with the
    /// roll/pitch body `(m_s g l_f/L + m_ur g)/2`.
    pub fn fz_static_rear(&self) -> f64 {
        match &self.suspension {
            None => self.m * G * self.lf / (2.0 * self.wheelbase()),
            Some(s) => {
                0.5 * G
                    * (s.sprung_mass(self.m) * self.lf / self.wheelbase() + s.rear.unsprung_mass)
            }
        }
    }

    /// Front axle cornering stiffness `C_f = 2 cKy,f F_z,f0` [N/rad] (small-slip, at μref).
    pub fn cf(&self) -> f64 {
        2.0 * self
            .tyre_front
            .ky(self.fz_static_front(), self.tyre_front.mu_ref)
    }

    /// Rear axle cornering stiffness `C_r = 2 cKy,r F_z,r0` [N/rad].
    pub fn cr(&self) -> f64 {
        2.0 * self
            .tyre_rear
            .ky(self.fz_static_rear(), self.tyre_rear.mu_ref)
    }

    /// Stability factor `K = m(l_r C_r − l_f C_f)/(L² C_f C_r)` [s²/m²] (> 0: understeer).
    pub fn stability_factor(&self) -> f64 {
        let l = self.wheelbase();
        self.m * (self.lr * self.cr() - self.lf * self.cf()) / (l * l * self.cf() * self.cr())
    }

    /// Understeer gradient `K_us = K L` [rad/(m/s²)].
    pub fn understeer_gradient(&self) -> f64 {
        self.stability_factor() * self.wheelbase()
    }

    /// Wheel positions `(x_i, y_i)` in the body frame, order fl, fr, rl, rr
    /// (docs/theory/simulator.md#conventions).
    pub fn wheel_positions(&self) -> [(f64, f64); 4] {
        [
            (self.lf, 0.5 * self.tf),
            (self.lf, -0.5 * self.tf),
            (-self.lr, 0.5 * self.tr),
            (-self.lr, -0.5 * self.tr),
        ]
    }

    /// Tyre parameters of wheel `i` (0 = fl … 3 = rr).
    #[inline]
    pub fn tyre(&self, i: usize) -> &TyreParams {
        if i < 2 {
            &self.tyre_front
        } else {
            &self.tyre_rear
        }
    }

    /// Brake torque limit of wheel `i` [N·m].
    #[inline]
    pub fn brake_max(&self, i: usize) -> f64 {
        if i < 2 {
            self.brake.t_max_front
        } else {
            self.brake.t_max_rear
        }
    }

    /// The same vehicle with drag and rolling resistance switched off (V-10 mode).
    pub fn without_resistances(mut self) -> Self {
        self.cd_a = 0.0;
        self.fr = 0.0;
        self
    }

    /// The same vehicle with mass and yaw inertia scaled by `factor`
    /// (chapter 7 runs its scenarios at 1.2× the nominal mass). Static
    /// loads scale with the mass, so the tyre `cKy` is kept and the axle
    /// stiffness grows in proportion.
    pub fn with_mass_scaled(mut self, factor: f64) -> Self {
        self.m *= factor;
        self.iz *= factor;
        self
    }

    /// Sets the front and rear cornering stiffness per unit load so that the
    /// small-slip axle stiffnesses equal `cf`, `cr` [N/rad] at the static
    /// loads (AS-10 book-matched calibration: `cKy = C/(2 F_z0)`).
    ///
    /// A load-sensitive tyre (`ky_load`) has its `pKy1` scaled so that its
    /// stiffness at the static load is the same `C/2`.
    pub fn with_axle_stiffness(mut self, cf: f64, cr: f64) -> Self {
        let (fzf, fzr) = (self.fz_static_front(), self.fz_static_rear());
        for (t, c, fz) in [
            (&mut self.tyre_front, cf, fzf),
            (&mut self.tyre_rear, cr, fzr),
        ] {
            t.cky = c / (2.0 * fz);
            if let Some(k) = &mut t.ky_load {
                k.pky1 *= 0.5 * c / k.ky(fz);
            }
        }
        self
    }

    /// Low-speed damping gains `(k_x,low0, k_y,low0)` of wheel `i` [N·s/m]:
    /// `k = 2 ζ_low √((K0/σ) m/4)` with `K0` the slip stiffness at static load (AS-06).
    pub fn low_speed_damping(&self, i: usize) -> (f64, f64) {
        let t = self.tyre(i);
        let fz0 = if i < 2 {
            self.fz_static_front()
        } else {
            self.fz_static_rear()
        };
        let quarter = 0.25 * self.m;
        let kx0 = t.kx(fz0, t.mu_ref);
        let ky0 = t.ky(fz0, t.mu_ref);
        (
            2.0 * self.low_speed.zeta_low * (kx0 / t.sigma_kappa * quarter).sqrt(),
            2.0 * self.low_speed.zeta_low * (ky0 / t.sigma_alpha * quarter).sqrt(),
        )
    }

    /// Fastest-mode estimate `λmax` [1/s] and its origin for speed up to `v_max`:
    /// `max{v/σκ, v/σα, R_e √(K_x,max/(I_w σκ)), k_x,low0 R_e²/I_w, 1/τ_min}`.
    pub fn fastest_mode(&self, v_max: f64) -> (f64, &'static str) {
        let mut best = (0.0, "none");
        let mut consider = |v: f64, what: &'static str| {
            if v > best.0 {
                best = (v, what);
            }
        };
        for i in [0, 2] {
            let t = self.tyre(i);
            consider(v_max / t.sigma_kappa, "v/sigma_kappa");
            consider(v_max / t.sigma_alpha, "v/sigma_alpha");
            // Peak load under strong longitudinal transfer: twice the static load.
            let fz = 2.0 * self.fz_static_front().max(self.fz_static_rear());
            let kx = t.kx(fz, t.mu_ref);
            consider(
                self.re * (kx / (self.iw * t.sigma_kappa)).sqrt(),
                "wheel-tyre spin mode",
            );
            let (kxl, _) = self.low_speed_damping(i);
            consider(kxl * self.re * self.re / self.iw, "low-speed damping");
        }
        let tau_min = self
            .motor
            .tau
            .min(self.brake.tau)
            .min(self.tau_load_transfer)
            .min(if self.steering.mode == SteeringMode::Actuator {
                self.steering.tau_actuator
            } else {
                f64::INFINITY
            });
        consider(1.0 / tau_min, "shortest actuator lag");
        if let (SteeringMode::Kinematic, Some(f)) =
            (self.steering.mode, self.steering.kinematic_filter_hz)
        {
            consider(2.0 * std::f64::consts::PI * f, "steering filter");
        }
        if self.steering.mode == SteeringMode::Kingpin {
            consider(
                self.steering.b_eff / self.steering.j_eff,
                "steering damping b_eff/J_eff",
            );
        }
        if let Some(s) = &self.suspension {
            let (roll, pitch) = self.body_modes(s);
            consider(roll, "body roll mode");
            consider(pitch, "body pitch mode");
        }
        best
    }

    /// Refuses a step `h` `[s]` with `h λmax > 1.5`.
    pub fn check_step(&self, h: f64, v_max: f64) -> Result<(), VehicleError> {
        check_positive("h", h)?;
        let (lambda_max, source_mode) = self.fastest_mode(v_max);
        let h_lambda = h * lambda_max;
        if h_lambda > 1.5 {
            return Err(VehicleError::StepTooLarge {
                h,
                h_lambda,
                lambda_max,
                source_mode,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::presets;
    use super::*;

    #[test]
    fn all_presets_validate_and_pass_the_step_check() {
        for p in presets::all() {
            p.validate().unwrap();
            p.check_step(1e-3, 40.0).unwrap();
        }
    }

    #[test]
    fn bad_values_name_the_field() {
        let mut p = presets::fwia_ch7();
        p.iz = -3.0;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("`iz`") && e.contains("-3"), "{e}");
        let mut p = presets::fwia_ch7();
        p.lf = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("`lf`"));
        let mut p = presets::fwia_ch7();
        p.tyre_rear.sigma_alpha = 0.0;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("tyre_rear.sigma_alpha"));
    }

    #[test]
    fn too_large_step_is_refused() {
        let p = presets::fwia_ch7();
        assert!(matches!(
            p.check_step(0.01, 35.0),
            Err(VehicleError::StepTooLarge { .. })
        ));
    }
}
