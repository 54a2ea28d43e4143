//! Chapter 7: LPV lateral control of a four-wheel-independently-actuated
//! EV with an input constraint, control allocation, tyre-force observer
//! and motor control (docs/theory/ch7.md).
//!
//! | part | book | here |
//! |---|---|---|
//! | uncertain LPV model | (7.1)–(7.16) | [`model`] |
//! | higher level, Thm 7.2 + Lemma 7.3 | (7.17)–(7.39) | `lpvev_lpv::synthesis::input_constrained` |
//! | allocation | (7.40)–(7.50) | `lpvev_rt::allocation`, checked by [`allocation_check`] |
//! | observer + sliding mode | (7.51)–(7.63) | `lpvev_rt::wheel_force`, checked by [`wheel`] |
//! | controller stack in the simulator | Section 7.4 | [`controller`] |
//! | scenarios S1, S2 | Sections 7.4–7.5 | [`scenarios`] |
//!
//! [`run`] designs `K(ρ)` (step 0: `γ₁*`; `γ₁ = 1.5 γ₁*` (A7-07); then
//! `min γ₂`), certifies it (LMI margins; frozen loops of the 27 corner
//! plants of the norm-bounded set and of the exact bilinear plant family,
//! both channels' H∞ norms by the Hamiltonian method; the input bound on
//! the ellipsoid and in simulations of the linear closed loop), checks the
//! allocation against an independent minimiser of (7.44), the
//! sliding-mode gain conditions in a quarter-car simulation, and runs S1
//! and S2 controlled vs uncontrolled on the nonlinear simulator.
//!
//! The steps run in this order, each in its own file under `report`:
//! design and verify the higher level (`design`), verify the allocation
//! (`allocation`) and the lower level (`wheel_level`), simulate the
//! scenarios (`runs`, checked in `checks`) and the sensitivity amplitudes
//! (`sensitivity`), tabulate (`tabulate`: `summary.json` and the markdown)
//! and plot (`figures`, CSV traces in `files`).
//!
//! Assumptions are the A7-01…A7-29 defaults of docs/theory/ch7.md#assumptions.  Vertex order: that
//! of `lpvev-lpv`'s `InverseSpeedRectangle` map, `(1/v_max, 1/v_max²)`,
//! `(1/v_min, 1/v_max²)`, `(1/v_max, 1/v_min²)`, `(1/v_min, 1/v_min²)` —
//! the chapter-2 order of docs/theory/ch7.md#thm-7-2 lists the same four vertices in another order.
//!
//! # Deviations from the book
//!
//! The changes to the book's stack (the exact tyre-force-observer
//! discretisation, the per-wheel force bounds of the allocation, the
//! boundary-layer width) and the measurements that justify them are in
//! docs/theory/ch7.md#corrections and docs/theory/ch7.md#results; the run's
//! own numbers are in its `summary.md`.
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.gamma1_star` | step 0: `min γ₁` | – |
//! | `design.gamma1` | prescribed `γ₁ = 1.5 γ₁*` | – |
//! | `design.gamma2` | minimised `γ₂` | – |
//! | `design.gains` | `Kᵢ = [k_β, k_r]` per vertex (lpv vertex order) | N·m/rad, N·m·s/rad |
//! | `design.q` | `Q = P⁻¹` (row-major 2 × 2) | – |
//! | `design.lmi_margin` | tightest strict-LMI margin | – |
//! | `design.worst_hinf_d`, `design.worst_hinf_w` | largest frozen `‖T_dz‖∞`, `‖T_wz‖∞` over the 27 corner plants × grid | – |
//! | `design.exact_worst_abscissa` | largest closed-loop `Re λ` of the exact bilinear plants (v grid × N_c, N_m ∈ {−1, −½, 0, ½, 1}) | 1/s |
//! | `design.exact_worst_hinf_d`, `design.exact_worst_hinf_w` | the same plants' largest H∞ norms | – |
//! | `design.input_peak_nm` | `max √(ζ K Q Kᵀ)` on the grid | N·m |
//! | `design.u_max_nm`, `design.zeta` | input bound and ellipsoid level | N·m, – |
//! | `design.prototype_gamma1_star`, `design.prototype_gamma2` | the prototype values of docs/theory/ch7.md#design-procedure (4.093, 20.38) | – |
//! | `input_bound.disturbance_max_u_ratio` | `max |u|/u_max` over the linear simulations with `2γ₁²‖d‖² + 2γ₂²‖w‖² = ζ` | – |
//! | `input_bound.disturbance_max_v_over_zeta` | `max ξᵀPξ/ζ` in the same runs | – |
//! | `input_bound.boundary_max_u_ratio` | `max |u|/u_max` from initial states on the ellipsoid boundary | – |
//! | `input_bound.boundary_max_v_over_zeta` | `max ξᵀPξ/ζ` in the same runs | – |
//! | `input_bound.runs` | number of linear simulations | – |
//! | `allocation.qp_max_rel_error` | `max ‖F_cf − F_qp‖/max(‖F_qp‖, 1 N)` over random cases | – |
//! | `allocation.cases` | number of random cases | – |
//! | `allocation.t709_sum_fx_n`, `allocation.t709_mz_n` | `Σ F_x` and achieved `M_z` for `F_D` = −4000 N, `M_z` = 1500 N·m, ψ = 1 | N, N·m |
//! | `allocation.t710_fx1_n`, `allocation.t710_fx3_n`, `allocation.t710_sum_fx_n` | at `ψ₃ = 0.2`, `c = [0.27, 0.23, 0.27, 0.23]` | N |
//! | `allocation.t710_sum_fx_psi005_n` | `Σ F_x` at `ψ₃ = 0.05` | N |
//! | `allocation.box_max_rel_error`, `allocation.box_cases` | bounded allocation vs an accelerated projected-gradient minimiser of (7.44) on random boxes: max relative difference, number of cases | –, – |
//! | `wheel.holds.*`, `wheel.violated.*` | quarter-car runs (ramp 5 kN/s and 60 kN/s): `design_margin_n_per_s` (η with Ω = 30 rad/s²), `max_omega_dot_in_layer` (rad/s²), `posterior_margin_n_per_s` (η with the observed max |ω̇|), `min_margin_in_layer_n_per_s`, `predicted_reach_s`, `reach_s`, `max_sigma_after_reach_n`, `max_force_error_after_reach_n`, `phi_n` | N/s, s, N |
//! | `s1.controlled.*`, `s1.uncontrolled.*`, `s2.*` | scenario metrics (`controlled`: lpvev's stack; the book's stack is `variants.book`): `rms_yaw_error_radps`, `max_abs_yaw_error_radps`, `max_abs_beta_rad`, `mean_yaw_deficit_radps` (understeer > 0), `max_abs_slip_angle_rad`, `max_abs_slip_ratio`, `max_slip_circle` (max λ over the wheels, vx > 2 m/s), `max_asum_g`, `spin_time_s` (null: none), `spun_out`, `final_y_m`, `final_vx_mps`, `t_end_s`, `max_abs_mz_nm`, `max_path_deviation_m`, `driver_force_ratio` (`Σ F_D'/Σ F_D` where `\|F_D\|` > 100 N, null uncontrolled) | rad/s, rad, –, g, s, m, m/s, N·m |
//! | `s1.controlled.wheels`, … | per wheel (FL, FR, RL, RR): `max_radius` (max λ), `max_kappa_ratio` (max \|κ\|/κ^peak), `max_alpha_ratio` (max \|α\|/α^peak), `time_outside_s` (time with λ > 1), `t_max_s` (time of max λ), all while vx > 2 m/s | –, s |
//! | `s1.controlled.torque_hf_rms_nm`, `…torque_hf_freq_hz` | high-pass (> ≈ 9 Hz) RMS of the motor torques, worst wheel, and its largest spectral line | N·m, Hz |
//! | `s1.variants.<v>`, `s2.variants.<v>` | controlled runs with other lower levels, `v` ∈ `book` (no bounds, Φ = 100 N), `bounds_only` (Φ = 100 N), `phi_only` (no bounds, Φ = 250 N): `phi_n`, `force_bounds` (η or null), `max_slip_circle`, `rms_yaw_error_radps`, `max_abs_yaw_error_radps`, `mean_yaw_deficit_radps`, `max_path_deviation_m`, `final_vx_mps`, `max_abs_beta_rad`, `torque_hf_rms_nm`, `torque_hf_freq_hz`, `spin_time_s` | N, –, –, rad/s, rad/s, rad/s, m, m/s, rad, N·m, Hz, s |
//! | `s1.peak_slips`, `s2.peak_slips` | `κ^peak` and `α^peak` per wheel used by the weights and the bounds (A7-15, static load) | –, rad |
//! | `sensitivity.s1_30deg`, `sensitivity.s2_60deg` | S1 with a 30° and S2 with a 60° hand-wheel amplitude (docs/theory/ch7.md#scenarios), `controlled` and `uncontrolled`: `max_slip_circle`, `rms_yaw_error_radps`, `max_abs_beta_rad`, `spin_time_s` | –, rad/s, rad, s |
//! | `wheel.layer_loop`, `wheel.layer_loop_spec_phi` | linearised boundary-layer loop over vx ∈ [5, 35] m/s × loads, for Φ = 250 N and Φ = 100 N: `phi_n`, `worst_abscissa` (largest Re λ), `at_speed_mps`, `at_load_n`, `freq_hz` (of that pole), `min_damping` (smallest damping ratio of the oscillatory poles) | N, 1/s, m/s, N, Hz, – |
//!
//! # summary.json keys of the tightness sweeps
//!
//! Next to the γ they measure (docs/theory/tightness.md#rule):
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.gamma_over_true_peak`, `design.tightness` | γ₂ over the worst frozen ‖T_wz‖∞ of the 27 corner plants on an 11 × 11 grid of the premise rectangle: `{certified, true_peak, ratio, how}` (docs/theory/ch7.md#tightness) | – |
//! | `design.gamma1_over_true_peak`, `design.tightness_gamma1` | the same for γ₁ and ‖T_dz‖∞ | – |
//! | `design.tightness_exact.gamma1`, `….gamma2` | γ₁, γ₂ against the exact bilinear plants (31 speeds × N_c, N_m grid) | – |
//! | `design.tightness_fixed_gains.gamma1`, `….gamma2` | the least γ₁, γ₂ of Π₂, Π₃ with the gains fixed, against the corner peak | – |

pub mod allocation_check;
pub mod controller;
pub mod model;
pub mod scenarios;
pub mod wheel;

mod report;

use faer::Mat;
use lpvev_lpv::synthesis::input_constrained::{
    gamma1_min, input_constrained, InputConstrainedDesign, InputConstraint,
};
use lpvev_lpv::synthesis::DesignOptions;
use lpvev_lpv::StateSpace;
use serde_json::json;

use crate::{AppError, ChapterOutput, RunOptions};
use model::DesignData;

/// The prototype values (docs/theory/ch7.md#design-procedure) for the default `C = diag(5, 1)`.
pub const PROTOTYPE_GAMMA1_STAR: f64 = 4.093;
/// See [`PROTOTYPE_GAMMA1_STAR`].
pub const PROTOTYPE_GAMMA2: f64 = 20.38;

/// The certified higher-level design of the chapter (default data).
pub fn design(
    data: &DesignData,
    grid_points: usize,
) -> Result<(f64, InputConstrainedDesign), AppError> {
    let plant = data.plant();
    let c = InputConstraint {
        u_max: data.u_max,
        zeta: data.zeta,
    };
    let opts = DesignOptions {
        grid_points,
        ..DesignOptions::default()
    };
    let g1 = gamma1_min(&plant, &c, &opts).map_err(AppError::design("chapter 7, step 0 (γ₁*)"))?;
    let d = input_constrained(&plant, &c, 1.5 * g1, &opts)
        .map_err(AppError::design("chapter 7, Theorem 7.2"))?;
    Ok((g1, d))
}

/// The vertex gains as `[k_β, k_r]` arrays.
pub fn gain_array(d: &InputConstrainedDesign) -> [[f64; 2]; 4] {
    std::array::from_fn(|i| [d.gains[i][(0, 0)], d.gains[i][(0, 1)]])
}

/// The exact bilinear plant family (A7-02): `C_k = C_k0(1 + 0.3 N_c)`,
/// `1/m = 1/m₀ + N_m/m̃`, `1/I_z = 1/I_z0 + N_m/Ĩ_z` at speed `v`.
pub fn exact_plant(data: &DesignData, v: f64, nc: f64, nm: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let (q0, qt) = model::inverse_midpoint(data.m_range);
    let (j0, jt) = model::inverse_midpoint(data.iz_range);
    let cf = data.cf0 * (1.0 + data.c_rel * nc);
    let cr = data.cr0 * (1.0 + data.c_rel * nc);
    data.bicycle(cf, cr, 1.0 / (q0 + qt * nm), 1.0 / (j0 + jt * nm), v)
}

/// `(worst abscissa, worst ‖T_dz‖∞, worst ‖T_wz‖∞)` of the exact plants
/// in closed loop with `K(ρ(v))` on a speed grid × `N_c, N_m` grid.
pub fn exact_family_check(
    data: &DesignData,
    d: &InputConstrainedDesign,
    speeds: usize,
) -> Result<(f64, f64, f64), AppError> {
    let c = data.plant().c;
    let (v0, v1) = data.v_range;
    let ns = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let (mut absc, mut hd, mut hw) = (f64::NEG_INFINITY, 0.0f64, 0.0f64);
    let lti = |e: lpvev_lpv::LtiError| AppError::Other(format!("exact plant check: {e}"));
    for k in 0..speeds {
        let v = v0 + (v1 - v0) * k as f64 / (speeds - 1).max(1) as f64;
        let kv = d.gain(&[v]).map_err(AppError::design("chapter 7, K(ρ)"))?;
        for &nc in &ns {
            for &nm in &ns {
                let (a, b1, b2) = exact_plant(data, v, nc, nm);
                let acl = &a + &b1 * &kv;
                let td = StateSpace::new(
                    acl.clone(),
                    Mat::identity(2, 2),
                    c.clone(),
                    Mat::zeros(2, 2),
                )
                .map_err(lti)?;
                let tw = StateSpace::new(acl, b2, c.clone(), Mat::zeros(2, 1)).map_err(lti)?;
                absc = absc.max(td.spectral_abscissa().map_err(lti)?);
                hd = hd.max(td.hinf_norm().map_err(lti)?);
                hw = hw.max(tw.hinf_norm().map_err(lti)?);
            }
        }
    }
    Ok((absc, hd, hw))
}

/// Result of the linear closed-loop simulations of the input bound.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct InputBoundSim {
    /// `max |u|/u_max` with disturbances at the energy bound.
    pub disturbance_max_u_ratio: f64,
    /// `max ξᵀPξ/ζ` in those runs.
    pub disturbance_max_v_over_zeta: f64,
    /// `max |u|/u_max` from states on the ellipsoid boundary, no disturbance.
    pub boundary_max_u_ratio: f64,
    /// `max ξᵀPξ/ζ` in those runs.
    pub boundary_max_v_over_zeta: f64,
    /// Number of runs.
    pub runs: usize,
}

/// Simulates `ξ̇ = (A + B₁K(ρ(t)))ξ + B₂w + d` of the exact plant corners
/// (`N_c, N_m = ±1`) with the speed sweeping the range, RK4 at 1 ms.
/// (a) Zero initial state, disturbances scaled so that
/// `2γ₁²‖d‖₂² + 2γ₂²‖w‖₂² = ζ` (the sufficient condition of docs/theory/ch7.md#lemma-7-3):
/// sines of 0.2, 1 and 3 Hz, energy all in `w`, all in `d`, or split.
/// (b) No disturbance, `ξ(0)` on the ellipsoid boundary in the direction
/// maximising `|K(ρ(0))ξ|` (where Lemma 7.3 is tight).
pub fn input_bound_simulation(
    data: &DesignData,
    d: &InputConstrainedDesign,
) -> Result<InputBoundSim, AppError> {
    let p = d.p().map_err(AppError::design("chapter 7, P = Q⁻¹"))?;
    let zeta = data.zeta;
    let (v0, v1) = data.v_range;
    let duration = 10.0;
    let h = 1e-3;
    let n = (duration / h) as usize;
    let speed = |t: f64| 0.5 * (v0 + v1) + 0.5 * (v1 - v0) * (0.4 * t).sin();
    let vpp = |x: &[f64; 2]| {
        x[0] * (p[(0, 0)] * x[0] + p[(0, 1)] * x[1]) + x[1] * (p[(1, 0)] * x[0] + p[(1, 1)] * x[1])
    };
    let gain = |v: f64| -> Result<[f64; 2], AppError> {
        let k = d
            .gain(&[v.clamp(v0, v1)])
            .map_err(AppError::design("chapter 7, K(ρ)"))?;
        Ok([k[(0, 0)], k[(0, 1)]])
    };
    let mut out = InputBoundSim {
        disturbance_max_u_ratio: 0.0,
        disturbance_max_v_over_zeta: 0.0,
        boundary_max_u_ratio: 0.0,
        boundary_max_v_over_zeta: 0.0,
        runs: 0,
    };
    // One run: returns (max |u|/u_max, max V/ζ).
    let simulate = |nc: f64,
                    nm: f64,
                    x0: [f64; 2],
                    dist: &dyn Fn(f64) -> ([f64; 2], f64)|
     -> Result<(f64, f64), AppError> {
        let f = |t: f64, x: [f64; 2]| -> Result<([f64; 2], f64), AppError> {
            let v = speed(t);
            let (a, b1, b2) = exact_plant(data, v, nc, nm);
            let k = gain(v)?;
            let u = k[0] * x[0] + k[1] * x[1];
            let (dd, w) = dist(t);
            let dx = [
                a[(0, 0)] * x[0] + a[(0, 1)] * x[1] + b1[(0, 0)] * u + b2[(0, 0)] * w + dd[0],
                a[(1, 0)] * x[0] + a[(1, 1)] * x[1] + b1[(1, 0)] * u + b2[(1, 0)] * w + dd[1],
            ];
            Ok((dx, u))
        };
        let mut x = x0;
        let (mut umax, mut vmax) = (0.0f64, vpp(&x) / zeta);
        for k in 0..n {
            let t = k as f64 * h;
            let (k1, u) = f(t, x)?;
            umax = umax.max(u.abs() / data.u_max);
            let x2 = [x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]];
            let (k2, _) = f(t + 0.5 * h, x2)?;
            let x3 = [x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]];
            let (k3, _) = f(t + 0.5 * h, x3)?;
            let x4 = [x[0] + h * k3[0], x[1] + h * k3[1]];
            let (k4, _) = f(t + h, x4)?;
            for j in 0..2 {
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            vmax = vmax.max(vpp(&x) / zeta);
        }
        Ok((umax, vmax))
    };
    let (g1, g2) = (d.gamma1, d.gamma2);
    for &(nc, nm) in &[(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        for &freq in &[0.2, 1.0, 3.0] {
            let om = 2.0 * std::f64::consts::PI * freq;
            // ∫₀ᵀ sin² = T/2 − sin(2ωT)/(4ω) on the whole run
            let e1 = 0.5 * duration - (2.0 * om * duration).sin() / (4.0 * om);
            for &share_w in &[0.0, 0.5, 1.0] {
                let aw = ((share_w * zeta) / (2.0 * g2 * g2 * e1)).sqrt();
                let ad = (((1.0 - share_w) * zeta) / (2.0 * g1 * g1 * e1)).sqrt();
                let dist = move |t: f64| ([0.0, ad * (om * t).sin()], aw * (om * t).sin());
                let (u, v) = simulate(nc, nm, [0.0, 0.0], &dist)?;
                out.disturbance_max_u_ratio = out.disturbance_max_u_ratio.max(u);
                out.disturbance_max_v_over_zeta = out.disturbance_max_v_over_zeta.max(v);
                out.runs += 1;
            }
        }
        {
            // ξ* = √ζ Q Kᵀ/√(K Q Kᵀ) maximises |Kξ| on ξᵀPξ = ζ, K = K(ρ(v(0))).
            let k0 = gain(speed(0.0))?;
            let qk = [
                d.q[(0, 0)] * k0[0] + d.q[(0, 1)] * k0[1],
                d.q[(1, 0)] * k0[0] + d.q[(1, 1)] * k0[1],
            ];
            let kqk = k0[0] * qk[0] + k0[1] * qk[1];
            let s = (zeta / kqk).sqrt();
            let zero = |_t: f64| ([0.0, 0.0], 0.0);
            let (u, v) = simulate(nc, nm, [s * qk[0], s * qk[1]], &zero)?;
            out.boundary_max_u_ratio = out.boundary_max_u_ratio.max(u);
            out.boundary_max_v_over_zeta = out.boundary_max_v_over_zeta.max(v);
            out.runs += 1;
        }
    }
    Ok(out)
}

/// Runs the chapter: design and certificates, allocation and wheel-level
/// checks, scenarios S1 and S2; see the module documentation.
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    report::run(opts)
}

/// `[[a, b], [c, d]]` of a 2 × 2 matrix, for the summary.
fn rows2(m: &Mat<f64>) -> serde_json::Value {
    json!([[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]])
}
