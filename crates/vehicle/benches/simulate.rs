//! Real-time factor of the full nonlinear model at 1 kHz.
//!
//! `cargo bench -p lpvev-vehicle --bench simulate -- --warm-up-time 1
//! --measurement-time 3`. Each iteration simulates one second (1000 RK4
//! steps of the two-track plant, whose planar body integrates 30 states, four combined-slip tyres evaluated
//! four times per step, plus once for the outputs in the closed loop); the
//! real-time factor is 1 s divided by the time per iteration. On a shared
//! machine the wall clock includes waiting for the CPU; `examples/rtf` under
//! `perf stat` gives the CPU time as well.
//! `plant_1s` is the plant alone under a sinusoidal steer; `closed_loop_1s`
//! adds the driver, all sensors, the chapter-6 channel and 100 Hz logging.

use std::time::Instant;

use criterion::Criterion;
use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::network::ChannelConfig;
use lpvev_vehicle::{presets, Plant, PlantInput, VehicleState};

const H: f64 = 1e-3;

fn plant_one_second(plant: &mut Plant) {
    let mut u = PlantInput::coast(0.8);
    u.t_cmd = [20.0; 4];
    for _ in 0..1000 {
        u.delta_cmd = 0.03 * (2.0 * std::f64::consts::PI * 0.5 * plant.time()).sin();
        if plant.step(&u).is_err() {
            break;
        }
    }
}

fn bench(c: &mut Criterion) {
    let p = presets::fwia_ch7().with_mass_scaled(1.2);
    let mut g = c.benchmark_group("simulate");
    g.bench_function("plant_1s", |b| {
        b.iter_batched(
            || Plant::new(p.clone(), H, VehicleState::straight(20.0, p.re)).expect("preset"),
            |mut plant| plant_one_second(&mut plant),
            criterion::BatchSize::SmallInput,
        )
    });
    g.bench_function("closed_loop_1s", |b| {
        b.iter_batched(
            || {
                let m =
                    Manoeuvre::single_lane_change_open_loop(&p, 20f64.to_radians(), 3.0, 20.0, 0.6);
                Simulation::new(p.clone(), m, H)
                    .expect("preset")
                    .with_sensor_channel(ChannelConfig::default())
                    .expect("default channel")
            },
            |mut sim| {
                for _ in 0..1000 {
                    sim.step().expect("no failure in a lane change");
                }
            },
            criterion::BatchSize::SmallInput,
        )
    });
    g.finish();

    // A direct measurement for the record: 20 simulated seconds.
    let mut plant = Plant::new(p.clone(), H, VehicleState::straight(20.0, p.re)).expect("preset");
    let start = Instant::now();
    for _ in 0..20 {
        plant_one_second(&mut plant);
    }
    let wall = start.elapsed().as_secs_f64();
    println!("plant real-time factor at 1 kHz: {:.0}x", 20.0 / wall);
}

/// The criterion group of this file (a private module, so that the
/// function the macro generates is not part of an API).
mod group {
    criterion::criterion_group!(benches, super::bench);
}

fn main() {
    group::benches();
    Criterion::default().configure_from_args().final_summary();
}
