//! Adaptive cruise control (book ch. 1, (1.1)–(1.5)): gain-scheduled state
//! feedback on the speed `Vx ∈ [5, 30]` m/s, quadratic (Thm 1.3) and
//! poly-quadratic with the acceleration bounds `V̇x ∈ [−3.5, 2.5]` m/s²
//! (Thm 1.4), each printed with its certificate.
//!
//! The performance output `y = [Vx, ρᵤ u]` is the assumption of
//! docs/theory/ch1.md#acc-model (the book defines none).  Holding a slope needs the force
//! `u = M_v g w`, so `γ* ≈ ρᵤ M_v g` (≈ 14.7 with ρᵤ = 1e-3) and it is
//! approached only as the speed gain grows: the printed gains are large,
//! as in the "cheap" optimum of docs/theory/ch1.md#checks.  The third design adds a pole
//! region (decay rate ≥ 0.2 s⁻¹, poles within 10 s⁻¹ of the origin) that
//! keeps the gains moderate at a small cost in γ*.
//!
//! ```text
//! cargo run --release -p lpvev-lpv --example acc_state_feedback
//! ```

use lpvev_lpv::analysis::PoleRegion;
use lpvev_lpv::model::AccParams;
use lpvev_lpv::synthesis::{
    state_feedback_poly_quadratic, state_feedback_quadratic, DesignOptions,
};
use lpvev_lpv::LpvError;

fn main() -> Result<(), LpvError> {
    let params = AccParams::default();
    let plant = params.polytope()?;
    let options = DesignOptions::default();

    let quadratic = state_feedback_quadratic(&plant, &options)?;
    println!("{quadratic}\n");
    let poly = state_feedback_poly_quadratic(&plant, &options)?;
    println!("{poly}\n");

    let placed_options = DesignOptions {
        pole_region: Some(PoleRegion::Intersection(vec![
            PoleRegion::HalfPlane { alpha: 0.2 },
            PoleRegion::Disk {
                center: 0.0,
                radius: 10.0,
            },
        ])),
        ..DesignOptions::default()
    };
    let placed = state_feedback_quadratic(&plant, &placed_options)?;
    println!("{placed}\n");

    for vx in [5.0, 15.0, 30.0] {
        let k = placed.gain(&[vx])?;
        println!("K({vx:>4} m/s) = [{:+.4e}, {:+.4e}]", k[(0, 0)], k[(0, 1)]);
    }
    Ok(())
}
