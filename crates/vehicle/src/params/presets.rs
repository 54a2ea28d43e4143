//! The book vehicles as parameter sets (docs/theory/simulator.md#presets).
//!
//! Values the book prints are marked **B**; the others are
//! assumptions (**AS**, docs/theory/simulator.md#presets), repeated in each function's doc.  All
//! presets
//! use the book-matched tyre calibration AS-10: the PC-ADAMS Magic Formula
//! shape with `pDx1 = pDy1 = μref = 1` and `cKy = C/(2 F_z0)`, so the small-slip
//! axle stiffness equals the book's `C_f`, `C_r`.

use super::{
    AxleSuspension, BrakeParams, LowSpeedParams, MotorParams, SteeringMode, SteeringParams,
    SuspensionParams, VehicleParams,
};
use crate::tyre::{KyLoadSensitivity, TyreParams};

fn steering(mode: SteeringMode, steering_ratio: f64) -> SteeringParams {
    SteeringParams {
        mode,
        delta_max: 0.6,
        tau_actuator: 0.05,
        // AS-11: 3350 rpm through 55:1 gives 6.38 rad/s at the column.
        rate_max: 6.38 / steering_ratio,
        j_eff: 1.5,
        b_eff: 100.0,
        r_sigma: 0.04,
        mech_trail: 0.0,
        tau_friction: 2.0,
        k_stop: 1.0e4,
        c_stop: 100.0,
        kinematic_filter_hz: None,
    }
}

fn low_speed() -> LowSpeedParams {
    LowSpeedParams {
        v_eps: 0.5,
        v_low: 1.0,
        zeta_low: 0.5,
    }
}

/// Chapters 2–4: the Ohio State electric ground vehicle (EGV), 880 kg.
///
/// **B**: m = 880 kg, l_f/l_r = 1.082/0.808 m, 4 × 7.5 kW in-wheel motors.
/// **AS**: I_z = 769 kg·m² (≈ m l_f l_r); track 1.372 m (the book's "l_s", read
/// as the full track, which is uncertain); h_CG = 0.50 m; R_e = 0.29 m;
/// I_w = 1.0 kg·m²; T_max = 150 N·m; battery 40 kW peak (**B**); brakes 600 N·m; C_dA = 0.8 m²; f_r = 0.015;
/// C_f = 55 400 and C_r = 80 000 N/rad (the identified stiffnesses are not
/// printed; these are the placeholders of docs/theory/ch3.md#defaults, chosen so that the
/// poles of A(v_x) over 1–10 m/s resemble the book's Fig. 3.9).
///
/// The first assumption, cKy = 15 /rad on both axles, gives
/// C_r ≈ 74 100 N/rad and with it `l_r C_r = l_f C_f` to 0.05 %: an exactly
/// neutral-steer car, for which the yaw rate carries no information about the
/// sideslip (`A₂₁ = 0`, Assumption A1 of chapter 2 fails). The rear tyres are
/// therefore 8 % stiffer per unit load (cKy 15.01 / 16.19 /rad), which makes
/// the car understeer with `A₂₁ = (l_r C_r − l_f C_f)/I_z ≈ 6.1 s⁻²` and a
/// stability factor of about 2.6·10⁻⁴ s²/m². Steering mode K (chapter 4 uses A, see [`egv_ch4`]).
pub fn egv_ch2() -> VehicleParams {
    VehicleParams {
        name: "egv_ch2".into(),
        m: 880.0,
        iz: 769.0,
        lf: 1.082,
        lr: 0.808,
        tf: 1.372,
        tr: 1.372,
        width: 1.6,
        h_cg: 0.50,
        re: 0.29,
        iw: 1.0,
        steering_ratio: 18.0,
        cd_a: 0.8,
        rho_air: 1.2,
        fr: 0.015,
        grade: 0.0,
        tau_load_transfer: 0.05,
        aligning_moment_in_yaw: true,
        tyre_front: TyreParams::pc_adams_book(15.0),
        tyre_rear: TyreParams::pc_adams_book(15.0),
        motor: MotorParams {
            t_max: 150.0,
            t_min: -150.0,
            p_max: 7.5e3,
            tau: 0.010,
            gain: 1.0,
            // B: 72 V pack, 40 kW peak.
            battery_power: 40.0e3,
        },
        brake: BrakeParams {
            t_max_front: 600.0,
            t_max_rear: 600.0,
            tau: 0.050,
        },
        steering: steering(SteeringMode::Kinematic, 18.0),
        low_speed: low_speed(),
        cornering_uncertainty: 0.0,
        suspension: None,
    }
    .with_axle_stiffness(55_400.0, 80_000.0)
}

/// Chapters 2 and 3 on the roll/pitch plant: [`egv_ch2`] with a sprung
/// mass, its suspension and load-sensitive tyres
/// (docs/theory/simulator.md#rp-egv, every value an assumption with its
/// derivation there).
///
/// Unsprung 50 kg per axle (wheels, hubs and the in-wheel motors) at `R_e`;
/// the sprung CG at the book's `l_f/l_r = 1.082/0.808` m (the plant's
/// lateral and yaw equations refer to it, so its linear bicycle model is the
/// book's) and at the height that keeps the total `h_CG = 0.50` m; the same
/// `C_f = 55 400`, `C_r = 80 000` N/rad at the static loads;
/// `K_y(F_z)` with `p_Ky2 = 1.8`, `F_z0 = 2200` N; wheel rates 10.9/20.2
/// kN/m (ride 1.3/1.5 Hz), dampers 0.8/1.3 kN·s/m, bars 20/3 kN·m/rad,
/// roll centres 0.05/0.10 m, tyres 150 kN/m; no camber, roll or compliance steer.
pub fn egv_ch2_rp() -> VehicleParams {
    let planar = egv_ch2();
    let (mu_f, mu_r) = (50.0, 50.0);
    let ms = planar.m - mu_f - mu_r;
    // Total CG at the book's h_CG.
    let h_s = (planar.m * planar.h_cg - (mu_f + mu_r) * planar.re) / ms;
    let fz0 = 2200.0;
    let ky_load = KyLoadSensitivity {
        pky1: 15.0,
        pky2: 1.8,
        fz0,
    };
    let tyre = TyreParams {
        ky_load: Some(ky_load),
        ..planar.tyre_front.clone()
    };
    let axle = |mu: f64, k_s: f64, c_s: f64, arb: f64, h_rc: f64| AxleSuspension {
        unsprung_mass: mu,
        unsprung_height: planar.re,
        spring_rate: k_s,
        damper_rate: c_s,
        anti_roll_bar: arb,
        roll_centre_height: h_rc,
        camber_per_roll: 0.0,
        camber_stiffness: 0.0,
        roll_steer: 0.0,
        compliance_steer: 0.0,
        camber_offset: 0.0,
    };
    VehicleParams {
        name: "egv_ch2_rp".into(),
        tyre_front: tyre.clone(),
        tyre_rear: tyre,
        suspension: Some(SuspensionParams {
            front: axle(mu_f, 10_900.0, 800.0, 20_000.0, 0.05),
            rear: axle(mu_r, 20_200.0, 1_300.0, 3_000.0, 0.10),
            sprung_cg_height: h_s,
            ixx_sprung: 125.0,
            iyy_sprung: 560.0,
            pitch_centre_height: 0.0,
            tyre_vertical_stiffness: 150_000.0,
            slip_from_sprung_velocity: false,
        }),
        ..planar
    }
    .with_axle_stiffness(55_400.0, 80_000.0)
}

/// Chapter 4: the EGV with the position-controlled AFS actuator (steering mode A).
pub fn egv_ch4() -> VehicleParams {
    let mut p = egv_ch2();
    p.name = "egv_ch4".into();
    p.steering.mode = SteeringMode::Actuator;
    p
}

fn car_1500(name: &str, iz: f64, c: f64, mode: SteeringMode, uncertainty: f64) -> VehicleParams {
    VehicleParams {
        name: name.into(),
        m: 1500.0,
        iz,
        lf: 1.3,
        lr: 1.4,
        tf: 2.0,
        tr: 2.0,
        width: 2.2,
        h_cg: 0.55,
        re: 0.31,
        iw: 1.2,
        steering_ratio: 16.0,
        cd_a: 0.66,
        rho_air: 1.2,
        fr: 0.012,
        grade: 0.0,
        tau_load_transfer: 0.05,
        aligning_moment_in_yaw: true,
        tyre_front: TyreParams::pc_adams_book(1.0),
        tyre_rear: TyreParams::pc_adams_book(1.0),
        motor: MotorParams {
            t_max: 500.0,
            t_min: -500.0,
            p_max: 30.0e3,
            tau: 0.010,
            gain: 1.0,
            battery_power: f64::INFINITY,
        },
        brake: BrakeParams {
            t_max_front: 2000.0,
            t_max_rear: 1000.0,
            tau: 0.050,
        },
        steering: steering(mode, 16.0),
        low_speed: low_speed(),
        cornering_uncertainty: uncertainty,
        suspension: None,
    }
    .with_axle_stiffness(c, c)
}

/// Chapter 5: 1500 kg car with differential steering (steering mode D).
///
/// **B**: m = 1500 kg, I_z = 2000 kg·m², l_f/l_r = 1.3/1.4 m, C_f = C_r = 80 000 N/rad
/// (±40 %), b_eff = 100 N·m·s/rad (printed as "N·s/(m·rad)").
/// **AS**: track 2.0 m (the chapter-6 l_s = 1 m reused: the book gives none),
/// J_eff = 1.5 kg·m², r_σ = 0.04 m, τ_f = 2 N·m, a = 0.07 m, h_CG = 0.55 m,
/// R_e = 0.31 m, I_w = 1.2 kg·m², motors 4 × 30 kW / 500 N·m, brakes 2000/1000 N·m.
///
/// Uncertain: the chapter-5 prototype (docs/theory/ch5.md#checks) assumes different steering
/// defaults
/// for its own prototype — half contact length 0.10 m, r_σ = 0.05 m,
/// l_s = 0.80 m, J_eff = 0.5 kg·m², τ_f = 5 N·m (κ2 = 0.0625). This preset
/// follows docs/theory/simulator.md#presets; set those fields to reproduce the chapter's
/// reference matrices (as the `linear::differential_steering` test does).
pub fn car_ch5() -> VehicleParams {
    car_1500("car_ch5", 2000.0, 80_000.0, SteeringMode::Kingpin, 0.4)
}

/// Chapter 6: 1500 kg car for networked path following (steering mode K, AFS command).
///
/// **B**: m = 1500 kg, I_z = 2500 kg·m², l_f/l_r = 1.3/1.4 m, C_f = C_r = 40 000 N/rad
/// (±20 %), l_s = 1 m (track 2 m, unusually wide for this mass, as printed).
/// **AS**: as [`car_ch5`] otherwise.
pub fn car_ch6() -> VehicleParams {
    car_1500("car_ch6", 2500.0, 40_000.0, SteeringMode::Kinematic, 0.2)
}

/// Chapter 7: the four-wheel-independently-actuated (FWIA) EV, nominal 900 kg.
///
/// **B** (Table 7.1): m = 900 kg, I_z = 1200 kg·m², l_f = l_r = 1.0 m, l_s = 0.8 m,
/// C_f/C_r = 22 000/25 000 N/rad, R_e = 0.30 m, I_w = 1.1 kg·m²; motor gain k = 1.
/// **AS**: unified torque actuator per wheel in [−1500, +500] N·m with a 10 ms lag
/// and no power limit (the friction brakes are folded into it, so `brake` is 0);
/// h_CG = 0.50 m; C_dA = 0.60 m²; f_r = 0.010; ±30 % stiffness uncertainty.
/// The chapter's scenarios use 1.2 × the mass: `fwia_ch7().with_mass_scaled(1.2)`.
pub fn fwia_ch7() -> VehicleParams {
    VehicleParams {
        name: "fwia_ch7".into(),
        m: 900.0,
        iz: 1200.0,
        lf: 1.0,
        lr: 1.0,
        tf: 1.6,
        tr: 1.6,
        width: 1.75,
        h_cg: 0.50,
        re: 0.30,
        iw: 1.1,
        steering_ratio: 16.0,
        cd_a: 0.60,
        rho_air: 1.2,
        fr: 0.010,
        grade: 0.0,
        tau_load_transfer: 0.05,
        aligning_moment_in_yaw: true,
        tyre_front: TyreParams::pc_adams_book(1.0),
        tyre_rear: TyreParams::pc_adams_book(1.0),
        motor: MotorParams {
            t_max: 500.0,
            t_min: -1500.0,
            p_max: f64::INFINITY,
            tau: 0.010,
            gain: 1.0,
            battery_power: f64::INFINITY,
        },
        brake: BrakeParams {
            t_max_front: 0.0,
            t_max_rear: 0.0,
            tau: 0.050,
        },
        steering: steering(SteeringMode::Kinematic, 16.0),
        low_speed: low_speed(),
        cornering_uncertainty: 0.3,
        suspension: None,
    }
    .with_axle_stiffness(22_000.0, 25_000.0)
}

/// CommonRoad `parameters_vehicle2` compatibility preset (V-20 only): unmodified
/// PC-ADAMS tyres, no aerodynamics and no rolling resistance.
pub fn cr_vehicle2() -> VehicleParams {
    VehicleParams {
        name: "cr_vehicle2".into(),
        m: 1093.295,
        iz: 1791.6,
        lf: 1.15620,
        lr: 1.42272,
        tf: 1.38684,
        tr: 1.36398,
        width: 1.61,
        h_cg: 0.57487,
        re: 0.344,
        iw: 1.7,
        steering_ratio: 16.0,
        cd_a: 0.0,
        fr: 0.0,
        tyre_front: TyreParams::pc_adams(),
        tyre_rear: TyreParams::pc_adams(),
        cornering_uncertainty: 0.0,
        ..car_ch6()
    }
}

/// CommonRoad `parameters_vehicle3` (VW Vanagon) with the roll/pitch body,
/// mapped for the comparison with the CommonRoad multi-body model
/// (docs/theory/simulator.md#rp-commonroad).
///
/// Taken as published (CommonRoad vehicle models 3.0.2): m, m_s, m_uf = m_ur,
/// a, b (from the *sprung* CG, so `lf = a`, `lr = b`), I_z, I_Φs, I_ys,
/// T_f, T_r, h_s, R_w, I_y,w, K_sf, K_sr, K_sdf, K_sdr, K_zt, h_raf = h_rar = 0,
/// width 1.844 m. Mapped: anti-roll bars `−K_tsf`, `−K_tsr` (CommonRoad's
/// "auxiliary torsion roll stiffness, normally negative"); unsprung masses at
/// `R_w`; camber per roll `−(1 + D T/2 · K_φ/K_φ,susp)` (CommonRoad's camber
/// `γ = φ + D z_S` with `D = −0.328 rad/m`, and its roll angle has the opposite
/// sign); camber stiffness per load 1.018 /rad (the linear camber terms of its
/// tyre set, `21.92 p_Hy3 − p_Vy3`); no roll or compliance steer, no aligning
/// moment in yaw, no aerodynamics or rolling resistance (CommonRoad has none);
/// lateral relaxation length 0.05 m (CommonRoad has none; 1.7 ms at 30 m/s),
/// longitudinal 0.10 m (the 1 ms step check; the comparison runs at constant speed).
pub fn cr_vehicle3() -> VehicleParams {
    let (m, ms, mu) = (1478.8979637767998, 1316.6086552490374, 81.14428941630796);
    let (tf, tr, kt) = (1.574292, 1.5438120000000002, 212641.56722464017);
    let (ksf, ksr) = (33577.44305875984, 39125.020607598424);
    let (arb_f, arb_r) = (33948.217142834066, 7731.374238208578);
    let d_camber = -0.32808398950131235;
    // Share of the roll that deflects the suspension (the rest is the tyres).
    let susp_share = |k_s: f64, arb: f64, t: f64| {
        let k_susp = 0.5 * k_s * t * t + arb;
        let k_tyre = 0.5 * kt * t * t;
        k_tyre / (k_susp + k_tyre)
    };
    let axle = |k_s: f64, c_s: f64, arb: f64, t: f64| AxleSuspension {
        unsprung_mass: mu,
        unsprung_height: 0.344,
        spring_rate: k_s,
        damper_rate: c_s,
        anti_roll_bar: arb,
        roll_centre_height: 0.0,
        camber_per_roll: -(1.0 + 0.5 * d_camber * t * susp_share(k_s, arb, t)),
        camber_stiffness: 21.92 * 0.031415 + 0.32931,
        roll_steer: 0.0,
        compliance_steer: 0.0,
        camber_offset: 0.0,
    };
    let tyre = TyreParams {
        sigma_alpha: 0.05,
        ..TyreParams::pc_adams()
    };
    VehicleParams {
        name: "cr_vehicle3".into(),
        m,
        iz: 2473.1176915564442,
        lf: 1.1507916024,
        lr: 1.3211363976000001,
        tf,
        tr,
        width: 1.844,
        h_cg: 0.7478167416,
        re: 0.344,
        iw: 1.7,
        steering_ratio: 16.0,
        cd_a: 0.0,
        fr: 0.0,
        aligning_moment_in_yaw: false,
        tyre_front: tyre.clone(),
        tyre_rear: tyre,
        cornering_uncertainty: 0.0,
        suspension: Some(SuspensionParams {
            front: axle(ksf, 2405.564099800005, arb_f, tf),
            rear: axle(ksr, 2769.727219182409, arb_r, tr),
            sprung_cg_height: 0.804490644,
            ixx_sprung: 479.88430581318335,
            iyy_sprung: 2204.322715845899,
            pitch_centre_height: 0.0,
            tyre_vertical_stiffness: kt,
            slip_from_sprung_velocity: false,
        }),
        ..car_ch6()
    }
    .with_sprung_mass(ms)
}

impl VehicleParams {
    /// Debug check of a preset: the sprung mass `m − m_uf − m_ur` equals the published `ms`.
    fn with_sprung_mass(self, ms: f64) -> Self {
        debug_assert!(self
            .suspension
            .as_ref()
            .is_some_and(|s| (s.sprung_mass(self.m) - ms).abs() < 1e-9 * ms));
        self
    }
}

/// [`cr_vehicle3`] with two properties of the CommonRoad multi-body model
/// that a physical model lacks, for the comparison only
/// (docs/theory/simulator.md#rp-commonroad): the tyres see the lateral
/// velocity of the sprung-mass CG (CommonRoad's slip angles use it, so the
/// roll rate enters them), and a camber thrust offset `c_γ0 F_z sgn γ` with
/// `c_γ0 = 21.92 p_Hy1 − p_Vy1 = 0.02131` (its tyre set switches the offsets
/// `p_Hy1`, `p_Vy1` with the sign of the camber).
pub fn cr_vehicle3_mb() -> VehicleParams {
    let mut p = cr_vehicle3();
    p.name = "cr_vehicle3_mb".into();
    let s = p.suspension.as_mut().expect("cr_vehicle3 has a suspension");
    s.slip_from_sprung_velocity = true;
    for a in [&mut s.front, &mut s.rear] {
        a.camber_offset = 21.92 * 0.0026747 - 0.037318;
    }
    p
}

/// A C-segment saloon with the roll/pitch body and load-sensitive tyres
/// (docs/theory/simulator.md#rp-sedan): the class of vehicle CarSim's stock
/// C-class data sets describe. Every value is an assumption typical of the
/// class (not CarSim's data, which is not public), listed with its reasoning
/// in the theory page.
pub fn sedan_c_class() -> VehicleParams {
    let fz0 = 4000.0;
    let ky_load = KyLoadSensitivity {
        pky1: 18.0,
        pky2: 1.8,
        fz0,
    };
    let tyre = TyreParams {
        cky: ky_load.ky(fz0) / fz0,
        ky_load: Some(ky_load),
        ..TyreParams::pc_adams()
    };
    let axle = |mu: f64, k_s: f64, c_s: f64, arb: f64, h_rc: f64| AxleSuspension {
        unsprung_mass: mu,
        unsprung_height: 0.31,
        spring_rate: k_s,
        damper_rate: c_s,
        anti_roll_bar: arb,
        roll_centre_height: h_rc,
        camber_per_roll: 0.0,
        camber_stiffness: 1.0,
        roll_steer: 0.0,
        compliance_steer: 0.0,
        camber_offset: 0.0,
    };
    let mut front = axle(90.0, 28_000.0, 2_600.0, 25_000.0, 0.05);
    front.camber_per_roll = 0.8;
    front.roll_steer = -0.06;
    front.compliance_steer = -1.2e-6;
    let mut rear = axle(80.0, 24_000.0, 2_300.0, 8_000.0, 0.12);
    rear.camber_per_roll = 0.6;
    rear.roll_steer = 0.03;
    rear.compliance_steer = 0.8e-6;
    VehicleParams {
        name: "sedan_c_class".into(),
        m: 1450.0,
        iz: 2300.0,
        lf: 1.05,
        lr: 1.60,
        tf: 1.55,
        tr: 1.53,
        width: 1.80,
        h_cg: 0.55,
        re: 0.31,
        iw: 1.2,
        steering_ratio: 15.5,
        cd_a: 0.66,
        fr: 0.010,
        tyre_front: tyre.clone(),
        tyre_rear: tyre,
        cornering_uncertainty: 0.2,
        suspension: Some(SuspensionParams {
            front,
            rear,
            sprung_cg_height: 0.58,
            ixx_sprung: 500.0,
            iyy_sprung: 2000.0,
            pitch_centre_height: 0.0,
            tyre_vertical_stiffness: 250_000.0,
            slip_from_sprung_velocity: false,
        }),
        ..car_ch6()
    }
}

/// Every preset, for sweeps over all vehicles.
pub fn all() -> Vec<VehicleParams> {
    vec![
        egv_ch2(),
        egv_ch2_rp(),
        egv_ch4(),
        car_ch5(),
        car_ch6(),
        fwia_ch7(),
        fwia_ch7().with_mass_scaled(1.2),
        cr_vehicle2(),
        cr_vehicle3(),
        cr_vehicle3_mb(),
        sedan_c_class(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Static loads, book-matched cKy and stability factors of docs/theory/simulator.md#presets /
    /// V-10.
    #[test]
    fn derived_quantities_match_the_spec_tables() {
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        let p = egv_ch2();
        assert!(rel(p.fz_static_front(), 1845.3) < 1e-4);
        assert!(rel(p.fz_static_rear(), 2471.1) < 1e-4);
        assert!(rel(p.cf(), 55_400.0) < 1e-9 && rel(p.cr(), 80_000.0) < 1e-9);
        // Not neutral-steer: the yaw rate observes the sideslip (A₂₁ ≠ 0).
        let a21 = (p.lr * p.cr() - p.lf * p.cf()) / p.iz;
        assert!(a21 > 5.0, "A21 = {a21}");
        let p = car_ch5();
        assert!(rel(p.fz_static_front(), 3815.0) < 1e-4);
        assert!(rel(p.tyre_front.cky, 10.49) < 1e-3 && rel(p.tyre_rear.cky, 11.29) < 1e-3);
        assert!(rel(p.stability_factor(), 2.572e-4) < 1e-3);
        let p = car_ch6();
        assert!(rel(p.tyre_front.cky, 5.24) < 1e-3 && rel(p.tyre_rear.cky, 5.65) < 1e-3);
        assert!(rel(p.stability_factor(), 5.144e-4) < 1e-3);
        let p = fwia_ch7();
        assert!(rel(p.fz_static_front(), 2207.25) < 1e-6);
        assert!(rel(p.tyre_front.cky, 4.984) < 1e-3 && rel(p.tyre_rear.cky, 5.663) < 1e-3);
        assert!(rel(p.cf(), 22_000.0) < 1e-12 && rel(p.cr(), 25_000.0) < 1e-12);
        assert!(rel(p.stability_factor(), 1.227e-3) < 1e-3);
        assert!(rel(p.understeer_gradient(), 2.455e-3) < 1e-3);
    }

    /// The roll/pitch EGV keeps the planar one's geometry, CG height and
    /// small-slip axle stiffnesses; its static loads are those of a sprung
    /// mass at the CG plus the unsprung masses on the axles; its tyre
    /// stiffness falls with load transfer; its roll gradient is in the
    /// usual range (docs/theory/simulator.md#rp-egv).
    #[test]
    fn roll_pitch_egv_keeps_the_planar_static_values() {
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        let p = egv_ch2_rp();
        let s = p.suspension.clone().expect("suspension");
        p.validate().unwrap();
        let ms = s.sprung_mass(p.m);
        assert!((p.lf, p.lr, ms) == (1.082, 0.808, 780.0));
        let h = (ms * s.sprung_cg_height + 100.0 * 0.29) / p.m;
        assert!(rel(h, 0.50) < 1e-12, "{h}");
        // 780 kg at 0.808/1.89 m to the front plus 50 kg on each axle.
        let g = 9.81;
        assert!(rel(p.fz_static_front(), 0.5 * g * (780.0 * 0.808 / 1.89 + 50.0)) < 1e-12);
        assert!(rel(p.fz_static_rear(), 0.5 * g * (780.0 * 1.082 / 1.89 + 50.0)) < 1e-12);
        // Slope of the lateral force at small slip, by a central difference.
        let slope = |t: &TyreParams, fz: f64| {
            let d = 1e-6;
            (t.fy_pure(d, fz, t.mu_ref) - t.fy_pure(-d, fz, t.mu_ref)) / (2.0 * d)
        };
        assert!(rel(2.0 * slope(&p.tyre_front, p.fz_static_front()), 55_400.0) < 1e-6);
        assert!(rel(2.0 * slope(&p.tyre_rear, p.fz_static_rear()), 80_000.0) < 1e-6);
        // Concave K_y: ±500 N of transfer lowers the axle stiffness.
        let (t, f0) = (&p.tyre_front, p.fz_static_front());
        assert!(slope(t, f0 + 500.0) + slope(t, f0 - 500.0) < 2.0 * slope(t, f0));
        // Roll gradient by hand: springs k t²/2 plus bar, in series with the
        // tyres 150 kN/m · t²/2; roll axis (0.05 l_r + 0.10 l_f)/L.
        let t2 = 0.5 * 1.372f64.powi(2);
        let ser = |a: f64, b: f64| a * b / (a + b);
        let k =
            ser(10_900.0 * t2 + 20_000.0, 150e3 * t2) + ser(20_200.0 * t2 + 3_000.0, 150e3 * t2);
        let h_roll = s.sprung_cg_height - (0.05 * p.lr + 0.10 * p.lf) / p.wheelbase();
        let grad = ms * h_roll / (k - ms * 9.81 * h_roll);
        // 3–6 °/g is the usual range for a passenger car.
        let deg_per_g = grad * 9.81f64.to_degrees();
        assert!((3.0..6.0).contains(&deg_per_g), "{deg_per_g} °/g");
        let b = p.body_constants(&s);
        assert!(rel(b.k_roll.0 + b.k_roll.1, k) < 1e-12);
    }
}
