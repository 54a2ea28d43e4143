//! Simulates 60 s of the chapter-7 car under a sinusoidal steer and prints the
//! wall-clock real-time factor; run under `time` to read the CPU time as well.

use lpvev_vehicle::{presets, Plant, PlantInput, VehicleState};

fn main() -> Result<(), lpvev_vehicle::VehicleError> {
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let mut plant = Plant::new(p.clone(), 1e-3, VehicleState::straight(20.0, p.re))?;
    let mut u = PlantInput::coast(0.8);
    u.t_cmd = [20.0; 4];
    let start = std::time::Instant::now();
    let seconds = 60.0;
    for _ in 0..(seconds * 1000.0) as usize {
        u.delta_cmd = 0.03 * (2.0 * std::f64::consts::PI * 0.5 * plant.time()).sin();
        plant.step(&u)?;
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "simulated {seconds} s in {wall:.3} s wall: real-time factor {:.0}x (final vx {:.2} m/s)",
        seconds / wall,
        plant.state().vx()
    );
    Ok(())
}
