//! Bicycle model (book ch. 1, (1.52)–(1.53)) of the electric ground vehicle,
//! `vx ∈ [1, 10]` m/s scheduled through `(1/vx, 1/vx²)`:
//!
//! * a gain-scheduled H∞ observer of the sideslip from the yaw rate
//!   (Thm 1.5, Cor 1.1) on the chord polytope of chapter 3;
//! * yaw-moment state feedback, quadratic (Thm 1.3) and poly-quadratic for
//!   `|v̇x| ≤ 3` m/s² (Thm 1.4).
//!
//! From vehicle parameters to a certified design in a few lines:
//!
//! ```text
//! cargo run --release -p lpvev-lpv --example bicycle_observer_and_yaw_control
//! ```

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::{
    observer, state_feedback_poly_quadratic, state_feedback_quadratic, DesignOptions,
};
use lpvev_lpv::{LpvError, SchedulingMap};

fn main() -> Result<(), LpvError> {
    let vehicle = BicycleParams::egv();
    let chord = SchedulingMap::chord_polytope(1.0, 10.0)?;
    let options = DesignOptions::default();

    // Observer: measurement r, disturbance δ, z = e (H_z = I).
    let plant = vehicle.observer_polytope(chord.clone())?;
    let obs = observer(&plant, &Mat::identity(2, 2), &options)?;
    println!("{obs}\n");

    // Yaw-moment state feedback, performance y = [β, r, 10⁻³ M_z].
    let plant = vehicle
        .state_feedback_polytope(chord, 1e-3)?
        .with_parameter_rates(&[(-3.0, 3.0)])?;
    let quadratic = state_feedback_quadratic(&plant, &options)?;
    println!("{quadratic}\n");
    let poly = state_feedback_poly_quadratic(&plant, &options)?;
    println!("{poly}\n");
    println!(
        "Remark 1.6: poly-quadratic γ* = {:.6} ≤ quadratic γ* = {:.6}",
        poly.gamma, quadratic.gamma
    );
    Ok(())
}
