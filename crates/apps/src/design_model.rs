//! The linear design model of a simulated vehicle: one conversion from the
//! simulator's parameters (`lpvev_vehicle::VehicleParams`) to the bicycle
//! model of `lpvev-lpv`, shared by the chapters and the command line.

use lpvev_lpv::model::BicycleParams;
use lpvev_vehicle::VehicleParams;

/// The bicycle model of the simulated vehicle `p` in its linear regime:
/// `m`, `iz`, `lf`, `lr` of the parameters and, as `cf`/`cr`, its axle
/// cornering stiffnesses `VehicleParams::cf`, `VehicleParams::cr` (twice
/// the small-slip tyre slope at the static load and reference friction).
pub fn bicycle(p: &VehicleParams) -> BicycleParams {
    BicycleParams {
        m: p.m,
        iz: p.iz,
        lf: p.lf,
        lr: p.lr,
        cf: p.cf(),
        cr: p.cr(),
    }
}
