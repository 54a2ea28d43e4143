//! The roll/pitch sprung mass (docs/theory/simulator.md#roll-pitch): roll and
//! pitch about the roll axis and the pitch centre, load transfer through the
//! suspension, and the wheel kinematics of roll (roll steer, camber) and of
//! the lateral force (compliance steer).
//!
//! Linearised in the body angles φ (roll, positive right side down) and θ
//! (pitch, positive nose down); with `M_φ = m_s h'`, `I_φ = I_xs + m_s h'²`
//! and `K_φ = K_φf + K_φr` (docs/theory/simulator.md#rp-equations):
//!
//! * `m a_y0 − M_φ φ̈ = Σ F_Y`, `I_φ φ̈ = M_φ a_y0 + m_s g h' φ − K_φ φ − C_φ φ̇`;
//! * `m a_x0 + M_θ θ̈ = Σ F_X`, `I_θ θ̈ = −M_θ a_x0 + m_s g h_p θ − K_θ θ − C_θ θ̇`,
//!
//! solved for the accelerations of the non-rolling frame `a_x0`, `a_y0` and
//! `φ̈`, `θ̈` in closed form. Loads (docs/theory/simulator.md#rp-loads), per axle:
//! `ΔF_z,lat = (K_φ,a φ + C_φ,a φ̇ + (m_s χ_a h_rc,a + m_u,a h_u,a) a_y,f)/t_a` and
//! `ΔF_z,front = (K_θ θ + C_θ θ̇ − (m_s h_pc + m_uf h_uf + m_ur h_ur) a_x,f)/L`.

use super::state::idx;
use crate::params::{SuspensionParams, VehicleParams, G};

/// Constants of the roll/pitch body, derived once from the parameters.
#[derive(Clone, Debug)]
pub(crate) struct RollPitch {
    /// Static load of one front and one rear tyre on level ground `[N]`.
    fz0: (f64, f64),
    inv_track: (f64, f64),
    inv_l: f64,
    k_roll: (f64, f64),
    c_roll: (f64, f64),
    k_pitch: f64,
    c_pitch: f64,
    /// Geometric + unsprung lateral transfer moment per unit a_y, per axle [kg·m].
    geo_lat: (f64, f64),
    /// Geometric + unsprung longitudinal transfer moment per unit a_x [kg·m].
    geo_long: f64,
    /// `m_s g h' − K_φ`, `m_s g h_p − K_θ` [N·m/rad].
    roll_spring: f64,
    pitch_spring: f64,
    c_roll_sum: f64,
    /// `M_φ/m`, `M_θ/m` `[m]`.
    m_roll_per_m: f64,
    m_pitch_per_m: f64,
    m_roll: f64,
    m_pitch: f64,
    /// `1/(I − M²/m)`.
    inv_i_roll: f64,
    inv_i_pitch: f64,
    inv_m: f64,
    /// Per axle: camber per roll `k_γ`, camber stiffness per load over cKy, roll steer, compliance steer × axle mass.
    camber_gain: (f64, f64),
    camber_per_cky: (f64, f64),
    roll_steer: (f64, f64),
    compliance_per_ay: (f64, f64),
    camber_offset_per_cky: (f64, f64),
    /// Per axle, the roll-rate lever of the tyres' lateral velocity when they
    /// see the sprung-mass CG's, `h'` (else 0).
    pub(crate) slip_h: (f64, f64),
    /// Whether any of the roll steer, compliance steer or camber is non-zero.
    pub(crate) kinematics: bool,
}

impl RollPitch {
    /// The constants of the suspension `s` of vehicle `p`.
    pub(crate) fn new(p: &VehicleParams, s: &SuspensionParams) -> Self {
        let b = p.body_constants(s);
        let l = p.wheelbase();
        let (chi_f, chi_r) = (p.lr / l, p.lf / l);
        let m_roll = b.ms * b.h_roll;
        let m_pitch = b.ms * b.h_pitch;
        let (f, r) = (&s.front, &s.rear);
        let camber_per_cky = (
            f.camber_stiffness / p.tyre_front.cky,
            r.camber_stiffness / p.tyre_rear.cky,
        );
        let kinematics = [
            f.camber_per_roll * f.camber_stiffness,
            r.camber_per_roll * r.camber_stiffness,
            f.roll_steer,
            r.roll_steer,
            f.compliance_steer,
            r.compliance_steer,
            f.camber_offset,
            r.camber_offset,
            if s.slip_from_sprung_velocity {
                1.0
            } else {
                0.0
            },
        ]
        .iter()
        .any(|&v| v != 0.0);
        Self {
            fz0: (p.fz_static_front(), p.fz_static_rear()),
            inv_track: (1.0 / p.tf, 1.0 / p.tr),
            inv_l: 1.0 / l,
            k_roll: b.k_roll,
            c_roll: b.c_roll,
            k_pitch: b.k_pitch,
            c_pitch: b.c_pitch,
            geo_lat: (
                b.ms * chi_f * f.roll_centre_height + f.unsprung_mass * f.unsprung_height,
                b.ms * chi_r * r.roll_centre_height + r.unsprung_mass * r.unsprung_height,
            ),
            geo_long: b.ms * s.pitch_centre_height
                + f.unsprung_mass * f.unsprung_height
                + r.unsprung_mass * r.unsprung_height,
            roll_spring: b.ms * G * b.h_roll - (b.k_roll.0 + b.k_roll.1),
            pitch_spring: b.ms * G * b.h_pitch - b.k_pitch,
            c_roll_sum: b.c_roll.0 + b.c_roll.1,
            m_roll_per_m: m_roll / p.m,
            m_pitch_per_m: m_pitch / p.m,
            m_roll,
            m_pitch,
            inv_i_roll: 1.0 / (b.i_roll - m_roll * m_roll / p.m),
            inv_i_pitch: 1.0 / (b.i_pitch - m_pitch * m_pitch / p.m),
            inv_m: 1.0 / p.m,
            camber_gain: (f.camber_per_roll, r.camber_per_roll),
            camber_per_cky,
            roll_steer: (f.roll_steer, r.roll_steer),
            compliance_per_ay: (
                f.compliance_steer * p.m * chi_f,
                r.compliance_steer * p.m * chi_r,
            ),
            camber_offset_per_cky: (
                f.camber_offset / p.tyre_front.cky,
                r.camber_offset / p.tyre_rear.cky,
            ),
            slip_h: if s.slip_from_sprung_velocity {
                (b.h_roll, b.h_roll)
            } else {
                (0.0, 0.0)
            },
            kinematics,
        }
    }

    /// Normal loads `[fl, fr, rl, rr]` `[N]` at state `x` (clamped at 0).
    #[inline(always)]
    pub(crate) fn loads(&self, x: &[f64], cos_grade: f64) -> [f64; 4] {
        let (phi, phi_d) = (x[idx::PHI], x[idx::PHI_DOT]);
        let (theta, theta_d) = (x[idx::THETA], x[idx::THETA_DOT]);
        let (axf, ayf) = (x[idx::AXF], x[idx::AYF]);
        let lat_f =
            (self.k_roll.0 * phi + self.c_roll.0 * phi_d + self.geo_lat.0 * ayf) * self.inv_track.0;
        let lat_r =
            (self.k_roll.1 * phi + self.c_roll.1 * phi_d + self.geo_lat.1 * ayf) * self.inv_track.1;
        let long = 0.5
            * (self.k_pitch * theta + self.c_pitch * theta_d - self.geo_long * axf)
            * self.inv_l;
        let front = self.fz0.0 * cos_grade + long;
        let rear = self.fz0.1 * cos_grade - long;
        [
            (front - lat_f).max(0.0),
            (front + lat_f).max(0.0),
            (rear - lat_r).max(0.0),
            (rear + lat_r).max(0.0),
        ]
    }

    /// Road-wheel angles `[rad]` of the four wheels for the front angle `delta`:
    /// `δ_i = δ + ε_f φ + c_δf m χ_f a_y,f` (front), `ε_r φ + c_δr m χ_r a_y,f` (rear).
    #[inline(always)]
    pub(crate) fn steer_angles(&self, x: &[f64], delta: f64) -> [f64; 4] {
        let (phi, ayf) = (x[idx::PHI], x[idx::AYF]);
        let f = delta + self.roll_steer.0 * phi + self.compliance_per_ay.0 * ayf;
        let r = self.roll_steer.1 * phi + self.compliance_per_ay.1 * ayf;
        [f, f, r, r]
    }

    /// Camber as a lateral-slip shift `[rad]` per wheel for the cornering
    /// stiffness factor `ky_scale = Ky/(cKy Fz)`: the thrust `c_γ F_z γ +
    /// c_γ0 F_z sgn γ`, `γ = −k_γ φ` (`sgn 0 = 0`), equals `K_y` times the
    /// shift `(c_γ γ + c_γ0 sgn γ)/(cKy ky_scale)`.
    #[inline(always)]
    pub(crate) fn camber_shift(&self, x: &[f64], ky_scale: &[f64; 4]) -> [f64; 4] {
        let phi = x[idx::PHI];
        let sgn = |g: f64| {
            if g > 0.0 {
                1.0
            } else if g < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        let (gam_f, gam_r) = (-self.camber_gain.0 * phi, -self.camber_gain.1 * phi);
        let gf = gam_f * self.camber_per_cky.0 + sgn(gam_f) * self.camber_offset_per_cky.0;
        let gr = gam_r * self.camber_per_cky.1 + sgn(gam_r) * self.camber_offset_per_cky.1;
        [
            gf / ky_scale[0],
            gf / ky_scale[1],
            gr / ky_scale[2],
            gr / ky_scale[3],
        ]
    }

    /// The coupled body accelerations for the total forces `fx`, `fy` `[N]` on
    /// the vehicle: `(a_x0, a_y0, φ̈, θ̈)`.
    #[inline(always)]
    pub(crate) fn body(&self, x: &[f64], fx: f64, fy: f64) -> (f64, f64, f64, f64) {
        let (phi, phi_d) = (x[idx::PHI], x[idx::PHI_DOT]);
        let (theta, theta_d) = (x[idx::THETA], x[idx::THETA_DOT]);
        let q_roll = self.roll_spring * phi - self.c_roll_sum * phi_d;
        let q_pitch = self.pitch_spring * theta - self.c_pitch * theta_d;
        let phi_dd = (q_roll + self.m_roll_per_m * fy) * self.inv_i_roll;
        let theta_dd = (q_pitch - self.m_pitch_per_m * fx) * self.inv_i_pitch;
        let ay0 = (fy + self.m_roll * phi_dd) * self.inv_m;
        let ax0 = (fx - self.m_pitch * theta_dd) * self.inv_m;
        (ax0, ay0, phi_dd, theta_dd)
    }
}
