//! Quantities derived from the parameters at load time, written to
//! the JSON sidecar of every run.

use super::VehicleParams;

/// Derived quantities of one parameter set (SI units).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DerivedQuantities {
    /// Wheelbase L `[m]`.
    pub wheelbase: f64,
    /// Static load of one front / rear tyre `[N]`.
    pub fz_static: (f64, f64),
    /// Axle cornering stiffness C_f, C_r [N/rad].
    pub axle_cornering_stiffness: (f64, f64),
    /// Stability factor K [s²/m²].
    pub stability_factor: f64,
    /// Understeer gradient K_us = K L [rad/(m/s²)].
    pub understeer_gradient: f64,
    /// Characteristic (K > 0) or critical (K < 0) speed `1/√|K|` [m/s].
    pub characteristic_speed: f64,
    /// Peak longitudinal slip κ of the front tyre at μ = 1, 0.6, 0.2.
    pub peak_slip_x_front: [f64; 3],
    /// Peak slip angle `[rad]` of the front / rear tyre at μ = 1, 0.6, 0.2.
    pub peak_slip_y: ([f64; 3], [f64; 3]),
    /// Fastest mode λ_max [1/s] up to 45 m/s and what sets it.
    pub fastest_mode: (f64, String),
    /// Largest step with h λ_max ≤ 1.5 `[s]`.
    pub max_step: f64,
}

impl VehicleParams {
    /// Computes the [`DerivedQuantities`] (peak slips by numerical search).
    pub fn derived(&self) -> DerivedQuantities {
        let mus = [1.0, 0.6, 0.2];
        let (fzf, fzr) = (self.fz_static_front(), self.fz_static_rear());
        let k = self.stability_factor();
        let (lambda, source) = self.fastest_mode(45.0);
        DerivedQuantities {
            wheelbase: self.wheelbase(),
            fz_static: (fzf, fzr),
            axle_cornering_stiffness: (self.cf(), self.cr()),
            stability_factor: k,
            understeer_gradient: self.understeer_gradient(),
            characteristic_speed: 1.0 / k.abs().sqrt(),
            peak_slip_x_front: mus.map(|m| self.tyre_front.peak_slip_x(fzf, m)),
            peak_slip_y: (
                mus.map(|m| self.tyre_front.peak_slip_y(fzf, m)),
                mus.map(|m| self.tyre_rear.peak_slip_y(fzr, m)),
            ),
            fastest_mode: (lambda, source.to_string()),
            max_step: 1.5 / lambda,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::params::presets;

    /// Chapter 7: characteristic speed 1/√K = 28.5 m/s, peak slip angles of the
    /// book-matched tyres 0.625 / 0.550 rad at μ = 1 (docs/theory/simulator.md#tyre-coefficients),
    /// 1 ms step allowed.
    #[test]
    fn chapter7_derived_quantities() {
        let d = presets::fwia_ch7().derived();
        assert!(
            (d.characteristic_speed - 28.55).abs() < 0.05,
            "{}",
            d.characteristic_speed
        );
        assert!((d.peak_slip_y.0[0] - 0.625).abs() < 0.006);
        assert!((d.peak_slip_y.1[0] - 0.550).abs() < 0.006);
        assert!(d.max_step >= 1e-3);
        let json = serde_json::to_string(&d).unwrap();
        assert!(json.contains("\"stability_factor\""));
    }
}
