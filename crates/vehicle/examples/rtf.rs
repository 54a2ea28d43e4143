//! Real-time factors at 1 kHz, wall clock: 60 s of the chapter-7 car under a
//! sinusoidal steer (plant alone), then 60 s of the closed loop of the
//! benchmark (open-loop single lane change repeated, all sensors, the
//! chapter-6 channel, 100 Hz logging). Run under `perf stat` or `time` to
//! read the CPU time as well. `rtf plant` or `rtf closed` runs one of them.

use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::network::ChannelConfig;
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleState};

fn main() -> Result<(), lpvev_vehicle::VehicleError> {
    let which = std::env::args().nth(1).unwrap_or_default();
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let seconds = 60.0;
    if which != "closed" {
        let mut plant = Plant::new(p.clone(), 1e-3, VehicleState::straight(20.0, p.re))?;
        let mut u = PlantInput::coast(0.8);
        u.t_cmd = [20.0; 4];
        let start = std::time::Instant::now();
        for _ in 0..(seconds * 1000.0) as usize {
            u.delta_cmd = 0.03 * (2.0 * std::f64::consts::PI * 0.5 * plant.time()).sin();
            plant.step(&u)?;
        }
        let wall = start.elapsed().as_secs_f64();
        println!(
            "plant: simulated {seconds} s in {wall:.3} s wall: real-time factor {:.0}x (final vx {:.2} m/s)",
            seconds / wall,
            plant.state().vx()
        );
    }
    if which != "plant" {
        let start = std::time::Instant::now();
        let mut done = 0.0;
        while done < seconds {
            let m = Manoeuvre::single_lane_change_open_loop(&p, 20f64.to_radians(), 3.0, 20.0, 0.6);
            let mut sim = Simulation::new(p.clone(), m, 1e-3)?
                .with_sensor_channel(ChannelConfig::default())?;
            sim.run()?;
            done += sim.plant().time();
        }
        let wall = start.elapsed().as_secs_f64();
        println!(
            "closed loop: simulated {done:.1} s in {wall:.3} s wall: real-time factor {:.0}x",
            done / wall
        );
    }
    Ok(())
}
