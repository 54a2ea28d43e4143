//! Real-time factors at 1 kHz, wall clock, on one thread:
//!
//! * `plant`: 60 s of the chapter-7 car (planar body) under a sinusoidal
//!   steer, the plant alone;
//! * `closed`: 60 s of the closed loop of the benchmark (open-loop single
//!   lane change repeated, all sensors, the chapter-6 channel, 100 Hz
//!   logging), planar body;
//! * `plant_roll`, `closed_roll`: the same with the rolling and pitching
//!   sprung mass (the `cr_vehicle3` preset).
//!
//! `rtf` runs all four, `rtf NAME` one of them. Run under `perf stat` or
//! `time` to read the CPU time as well.

use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::network::ChannelConfig;
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleParams, VehicleState};

const SECONDS: f64 = 60.0;

fn plant(name: &str, p: &VehicleParams) -> Result<(), lpvev_vehicle::VehicleError> {
    let mut plant = Plant::new(p.clone(), 1e-3, VehicleState::straight(20.0, p.re))?;
    let mut u = PlantInput::coast(0.8);
    u.t_cmd = [20.0; 4];
    let start = std::time::Instant::now();
    for _ in 0..(SECONDS * 1000.0) as usize {
        u.delta_cmd = 0.03 * (2.0 * std::f64::consts::PI * 0.5 * plant.time()).sin();
        plant.step(&u)?;
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{name}: simulated {SECONDS} s in {wall:.3} s wall: real-time factor {:.0}x (final vx {:.2} m/s)",
        SECONDS / wall,
        plant.state().vx()
    );
    Ok(())
}

fn closed(name: &str, p: &VehicleParams) -> Result<(), lpvev_vehicle::VehicleError> {
    let start = std::time::Instant::now();
    let mut done = 0.0;
    while done < SECONDS {
        let m = Manoeuvre::single_lane_change_open_loop(p, 20f64.to_radians(), 3.0, 20.0, 0.6);
        let mut sim =
            Simulation::new(p.clone(), m, 1e-3)?.with_sensor_channel(ChannelConfig::default())?;
        sim.run()?;
        done += sim.plant().time();
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{name}: simulated {done:.1} s in {wall:.3} s wall: real-time factor {:.0}x",
        done / wall
    );
    Ok(())
}

fn main() -> Result<(), lpvev_vehicle::VehicleError> {
    let which = std::env::args().nth(1).unwrap_or_default();
    let planar = presets::fwia_ch7().with_mass_scaled(1.2);
    let rolling = presets::cr_vehicle3();
    let run = |name: &str| which.is_empty() || which == name;
    if run("plant") {
        plant("plant", &planar)?;
    }
    if run("closed") {
        closed("closed loop", &planar)?;
    }
    if run("plant_roll") {
        plant("plant, roll/pitch body", &rolling)?;
    }
    if run("closed_roll") {
        closed("closed loop, roll/pitch body", &rolling)?;
    }
    Ok(())
}
