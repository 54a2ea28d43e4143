//! Why the tracking comparison of chapter 6 comes out as it does
//! (docs/theory/ch6.md#tracking): the lateral-offset response of the
//! linear design model to the road curvature with each controller, and the
//! dependence of Controller 2 on the `γ₁` of its least-gain rule.
//!
//! * [`curvature_response`]: `|e/ρ|(jω)` of (6.10) with `u = K x(t − τ)`
//!   and the curvature entering as `ψ̇ = r − ρ v_x`:
//!   `e(jω) = e₁ᵀ (jωI − A − B K e^{−jωτ})⁻¹ b_ρ ρ(jω)`, `b_ρ = [0, −v_x, 0, 0]ᵀ`.
//! * [`gamma1_sweep`]: Controller 2 re-designed at `γ₁ = f γ₁,min` for a
//!   few factors `f`, with its Nyquist delay margin and the simulated RMS
//!   lateral offset and residual steering amplitude at `τ = 0` and 40 ms.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use lpvev_lpv::synthesis::delayed_feedback::{
    delay_free_least_gain, delay_margin, omega_grid, DelayOptions, UncertainPlant,
};
use lpvev_lpv::synthesis::DesignOptions;
use lpvev_vehicle::VehicleParams;
use serde::Serialize;

use super::design::{gain_array, Designs, DESIGN_SPEED, GAMMA1_FACTOR};
use super::scenario::{simulate, Link, Road};
use crate::error::AppError;
use crate::output::ChapterOutput;

/// `|e/ρ|(jω)` `[m per 1/m]` of the design model at `λ` with gain `k`
/// and a constant delay `τ` `[s]`, at `ω` `[rad/s]` (module docs).
/// Meaningful when the delayed loop is stable.
pub fn curvature_response(
    plant: &UncertainPlant,
    lambda: f64,
    k: [f64; 4],
    tau: f64,
    w: f64,
) -> f64 {
    let (a, b) = (plant.a(lambda), plant.b(lambda));
    let n = a.nrows();
    let phase = c64::new((w * tau).cos(), -(w * tau).sin());
    let m = Mat::from_fn(n, n, |i, j| {
        let diag = if i == j {
            c64::new(0.0, w)
        } else {
            c64::new(0.0, 0.0)
        };
        diag - c64::new(a[(i, j)], 0.0) - phase * (b[(i, 0)] * k[j])
    });
    let rhs = Mat::from_fn(n, 1, |i, _| {
        c64::new(if i == 1 { -DESIGN_SPEED } else { 0.0 }, 0.0)
    });
    let x = m.partial_piv_lu().solve(rhs);
    let v = x[(0, 0)].norm();
    if v.is_finite() {
        v
    } else {
        f64::INFINITY
    }
}

/// The frequency of the single lane change's curvature at 25 m/s:
/// `ρ ∝ sin(2π(σ − 50)/150)`, `σ = v t` `[rad/s]`.
pub fn slc_frequency() -> f64 {
    2.0 * std::f64::consts::PI * DESIGN_SPEED / 150.0
}

/// One road's runs of a Controller-2 variant.
#[derive(Clone, Debug, Serialize)]
pub struct VariantRuns {
    /// RMS lateral offset without delay `[m]`.
    pub e_rms_tau0_m: f64,
    /// RMS lateral offset with the constant 40 ms delay `[m]`.
    pub e_rms_tau40_m: f64,
    /// Residual peak `|δ_f|` over the last settling window at 40 ms `[rad]`.
    pub residual_delta_tau40_rad: f64,
    /// The run at 40 ms diverged.
    pub diverged_tau40: bool,
}

/// Controller 2 at one `γ₁`.
#[derive(Clone, Debug, Serialize)]
pub struct Gamma1Point {
    /// `γ₁/γ₁,min`.
    pub factor: f64,
    /// `γ₁`.
    pub gamma1: f64,
    /// `K = [k_e, k_ψ, k_β, k_r]`.
    pub gain: [f64; 4],
    /// Least Nyquist delay margin over `λ ∈ {−1, 0, 1}` `[s]`.
    pub delay_margin_s: f64,
    /// Single and double lane change.
    pub slc: VariantRuns,
    /// Double lane change.
    pub dlc: VariantRuns,
}

/// Controller 2 (Cor. 6.1, least gain) at `γ₁ = f γ₁,min` for each `f`
/// of `factors`, with its margin and runs (module docs).
pub fn gamma1_sweep(
    p: &VehicleParams,
    plant: &UncertainPlant,
    gamma1_min: f64,
    options: &DesignOptions,
    factors: &[f64],
) -> Result<Vec<Gamma1Point>, AppError> {
    let omegas = omega_grid(4000);
    let mut out = Vec::new();
    for &f in factors {
        let d = delay_free_least_gain(plant, f * gamma1_min, options)
            .map_err(AppError::design("chapter 6, Controller 2 γ₁ sweep"))?;
        let mut margin = f64::INFINITY;
        for lambda in [-1.0, 0.0, 1.0] {
            let m = delay_margin(&plant.a(lambda), &plant.b(lambda), &d.gains[0], &omegas)
                .map_err(AppError::design("chapter 6, γ₁ sweep delay margin"))?;
            margin = margin.min(m);
        }
        let k = gain_array(&d.gains[0]);
        let runs = |road: Road| -> Result<VariantRuns, AppError> {
            let r0 = simulate(p, road, k, &Link::Ideal, false)?.metrics;
            let r40 = simulate(p, road, k, &Link::Constant(0.040), false)?.metrics;
            Ok(VariantRuns {
                e_rms_tau0_m: r0.e_rms_m,
                e_rms_tau40_m: r40.e_rms_m,
                residual_delta_tau40_rad: r40.delta_settle_peaks_rad[1],
                diverged_tau40: r40.diverged,
            })
        };
        out.push(Gamma1Point {
            factor: f,
            gamma1: d.gamma,
            gain: k,
            delay_margin_s: margin,
            slc: runs(Road::SingleLaneChange)?,
            dlc: runs(Road::DoubleLaneChange)?,
        });
    }
    Ok(out)
}

/// The factors `γ₁/γ₁,min` of the Controller-2 sweep (the chapter's
/// Controller 2 is the first).
pub const GAMMA1_FACTORS: [f64; 5] = [GAMMA1_FACTOR, 1.1, 1.25, 1.5, 2.0];

/// The linear curvature response of one controller.
#[derive(Clone, Debug, Serialize)]
pub struct Response {
    /// Which controller and delay.
    pub run: &'static str,
    /// The constant delay `[s]`.
    pub tau_s: f64,
    /// `|e/ρ|(0)`, the steady offset per unit curvature `[m²]`.
    pub dc_m2: f64,
    /// `|e/ρ|(jω)` at the single lane change's frequency `[m²]`.
    pub slc_m2: f64,
    /// Predicted single-lane-change offset amplitude `|e/ρ|(jω) ρ_s` `[m]`.
    pub slc_amplitude_m: f64,
    /// Predicted steady offset on the double lane change's curvature
    /// `|e/ρ|(0) ρ_d` `[m]`.
    pub dlc_steady_m: f64,
}

/// Everything the diagnosis reports.
#[derive(Clone, Debug, Serialize)]
pub struct Diagnosis {
    /// Controller 1 at 40 ms and at `τ = 0`, Controller 2 at `τ = 0`, `λ = 0`.
    pub responses: Vec<Response>,
    /// Controller 2 over [`GAMMA1_FACTORS`].
    pub gamma1_sweep: Vec<Gamma1Point>,
}

/// Runs the diagnosis of docs/theory/ch6.md#tracking.
pub fn diagnose(p: &VehicleParams, d: &Designs) -> Result<Diagnosis, AppError> {
    let (k1, k2) = (gain_array(d.c1.gain()), gain_array(&d.c2.gains[0]));
    let rho_s = Road::SingleLaneChange.curvature(50.0 + 150.0 / 4.0);
    let rho_d = Road::DoubleLaneChange.curvature(60.0);
    let responses = [
        ("Controller 1, τ = 40 ms", k1, 0.040),
        ("Controller 1, τ = 0", k1, 0.0),
        ("Controller 2, τ = 0", k2, 0.0),
    ]
    .into_iter()
    .map(|(run, k, tau)| {
        let dc = curvature_response(&d.plant, 0.0, k, tau, 0.0);
        let slc = curvature_response(&d.plant, 0.0, k, tau, slc_frequency());
        Response {
            run,
            tau_s: tau,
            dc_m2: dc,
            slc_m2: slc,
            slc_amplitude_m: slc * rho_s,
            dlc_steady_m: dc * rho_d,
        }
    })
    .collect();
    let gamma1_sweep = gamma1_sweep(
        p,
        &d.plant,
        d.c2_min.gamma,
        &DelayOptions::default().design,
        &GAMMA1_FACTORS,
    )?;
    Ok(Diagnosis {
        responses,
        gamma1_sweep,
    })
}

impl Diagnosis {
    /// The report's section.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "## Diagnosis of the tracking comparison (docs/theory/ch6.md#tracking)\n\n\
             Linear design model (6.10), λ = 0: lateral-offset response to the curvature ρ \
             (|e/ρ| at DC and at the single lane change's 1.047 rad/s) and the offsets it predicts.\n\n\
             | run | \\|e/ρ\\|(0) [m²] | \\|e/ρ\\|(j1.047) [m²] | SLC amplitude [m] | DLC steady offset [m] |\n|---|---|---|---|---|\n",
        );
        for r in &self.responses {
            s.push_str(&format!(
                "| {} | {:.1} | {:.1} | {:.3} | {:.3} |\n",
                r.run, r.dc_m2, r.slc_m2, r.slc_amplitude_m, r.dlc_steady_m
            ));
        }
        s.push_str(
            "\nController 2 by the least-gain rule at other γ₁ (the chapter's Controller 2 is the first row): \
             Nyquist delay margin (least over λ = −1, 0, 1), simulated RMS lateral offset at τ = 0 and 40 ms, \
             residual steering amplitude on the final straight at 40 ms (oscillating above 1°).\n\n\
             | γ₁/γ₁,min | γ₁ | K = [k_e, k_ψ, k_β, k_r] | delay margin [ms] | SLC RMS e τ = 0 / 40 ms [m] | SLC residual δ_f [deg] | DLC RMS e τ = 0 / 40 ms [m] | DLC residual δ_f [deg] |\n|---|---|---|---|---|---|---|---|\n",
        );
        let cell = |v: &VariantRuns| {
            if v.diverged_tau40 {
                "diverged".to_string()
            } else {
                format!("{:.3}", v.residual_delta_tau40_rad.to_degrees())
            }
        };
        for g in &self.gamma1_sweep {
            s.push_str(&format!(
                "| {:.2} | {:.3} | [{:.3}, {:.2}, {:.2}, {:.3}] | {:.1} | {:.3} / {:.3} | {} | {:.3} / {:.3} | {} |\n",
                g.factor,
                g.gamma1,
                g.gain[0],
                g.gain[1],
                g.gain[2],
                g.gain[3],
                1e3 * g.delay_margin_s,
                g.slc.e_rms_tau0_m,
                g.slc.e_rms_tau40_m,
                cell(&g.slc),
                g.dlc.e_rms_tau0_m,
                g.dlc.e_rms_tau40_m,
                cell(&g.dlc),
            ));
        }
        s.push('\n');
        s
    }
}

/// Relative agreement required between the linear prediction of the
/// single lane change's offset amplitude and the simulated peak `|e|`.
pub const PREDICTION_TOLERANCE: f64 = 0.1;

impl Diagnosis {
    /// The check that the linear curvature response predicts the simulated
    /// single-lane-change offset of Controller 1 at 40 ms and Controller 2
    /// at `τ = 0` (`peaks`: their simulated peak `|e|` `[m]`, in that order).
    pub fn check(&self, out: &mut ChapterOutput, peaks: [f64; 2]) {
        let pred = [
            self.responses[0].slc_amplitude_m,
            self.responses[2].slc_amplitude_m,
        ];
        let ok = pred
            .iter()
            .zip(peaks)
            .all(|(p, s)| (p - s).abs() <= PREDICTION_TOLERANCE * s);
        out.check(
            "slc_offset_matches_linear_curvature_response",
            ok,
            format!(
                "single lane change, peak |e|: Controller 1 (40 ms) simulated {:.3} m vs linear |e/ρ|(jω) ρ_s {:.3} m; Controller 2 (τ = 0) {:.3} vs {:.3} m (tolerance {:.0} %)",
                peaks[0],
                pred[0],
                peaks[1],
                pred[1],
                100.0 * PREDICTION_TOLERANCE
            ),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ch6::design;
    use lpvev_vehicle::presets;

    /// The closed-form response equals the steady amplitude of the lateral
    /// offset in a time simulation of the delayed linear loop driven by a
    /// sinusoidal curvature (RK4 with a delay buffer, an independent
    /// integration of the same model).
    #[test]
    fn curvature_response_matches_a_time_simulation() {
        let p = presets::car_ch6();
        let (plant, _) = design::plant(&p).unwrap();
        let d = design::designs(&p).unwrap();
        let k = gain_array(d.c1.gain());
        let (a, b) = (plant.a(0.0), plant.b(0.0));
        let (tau, w, h): (f64, f64, f64) = (0.040, slc_frequency(), 1e-3);
        let lag = (tau / h).round() as usize;
        let steps = (60.0 / h) as usize;
        let mut x = [0.0f64; 4];
        let mut hist: Vec<[f64; 4]> = vec![[0.0; 4]; lag + 1];
        let mut peak = 0.0f64;
        let f = |x: &[f64; 4], xd: &[f64; 4], t: f64| -> [f64; 4] {
            let u: f64 = (0..4).map(|j| k[j] * xd[j]).sum();
            let rho = (w * t).sin();
            std::array::from_fn(|i| {
                (0..4).map(|j| a[(i, j)] * x[j]).sum::<f64>()
                    + b[(i, 0)] * u
                    + if i == 1 { -DESIGN_SPEED * rho } else { 0.0 }
            })
        };
        for n in 0..steps {
            let t = n as f64 * h;
            // x(t − τ) held over the step (h divides τ): the slot written
            // `lag` steps ago.
            hist[n % (lag + 1)] = x;
            let xd = hist[(n + 1) % (lag + 1)];
            let k1 = f(&x, &xd, t);
            let x2: [f64; 4] = std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]);
            let k2 = f(&x2, &xd, t + 0.5 * h);
            let x3: [f64; 4] = std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]);
            let k3 = f(&x3, &xd, t + 0.5 * h);
            let x4: [f64; 4] = std::array::from_fn(|i| x[i] + h * k3[i]);
            let k4 = f(&x4, &xd, t + h);
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            if t > 40.0 {
                peak = peak.max(x[0].abs());
            }
        }
        let want = curvature_response(&plant, 0.0, k, tau, w);
        assert!(
            (peak / want - 1.0).abs() < 0.02,
            "simulated amplitude {peak} vs |e/ρ| {want}"
        );
    }
}
