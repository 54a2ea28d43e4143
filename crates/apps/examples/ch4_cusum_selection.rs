//! The selection of the chapter-4 loss CUSUM (docs/theory/ch4.md#loss-cusum):
//! on the development seeds only (calibration 1000–1099, fault-free
//! 5000–5049 and 20 000–20 099, the 95 % fault on the manoeuvres
//! 7000–7047), every `θ₁` × threshold factor of the grid, its false alarms
//! and its detections within 3 s.  The chapter itself reports on other
//! seeds.
//!
//! ```sh
//! cargo run --release -p lpvev-apps --example ch4_cusum_selection
//! ```

use lpvev_apps::ch4::{self, RunSpec, BAND_WARMUP, FAULT_TIME};
use lpvev_lpv::synthesis::fault_detector::DetectorDesign;

/// The band-limited residual and loss signature of one run.
struct Run {
    t: Vec<f64>,
    r: Vec<f64>,
    s: Vec<f64>,
}

fn run(d: &DetectorDesign, spec: &RunSpec) -> Run {
    let rec = ch4::simulate(d, spec).expect("simulation");
    Run {
        t: rec.t,
        r: rec.residual_band,
        s: rec.signature_band,
    }
}

/// `g_k = max(0, g_{k−1} + s_k (r_k − θ₁ s_k / 2))`.
fn cusum(run: &Run, theta1: f64) -> Vec<f64> {
    let mut g = 0.0f64;
    run.r
        .iter()
        .zip(&run.s)
        .map(|(r, s)| {
            g = (g + s * (r - 0.5 * theta1 * s)).max(0.0);
            g
        })
        .collect()
}

fn max_after(run: &Run, x: &[f64]) -> f64 {
    run.t
        .iter()
        .zip(x)
        .filter(|(t, _)| **t >= BAND_WARMUP)
        .map(|(_, x)| *x)
        .fold(0.0, f64::max)
}

fn first_above(run: &Run, x: &[f64], th: f64, from: f64) -> Option<f64> {
    run.t
        .iter()
        .zip(x)
        .find(|(t, x)| **t >= from.max(BAND_WARMUP) && **x > th)
        .map(|(t, _)| *t)
}

fn main() {
    let model = ch4::design_model();
    let d = ch4::design(&model, 0.5).expect("design");
    let free = |seed: u64| run(&d, &RunSpec::varied(format!("free_{seed}"), seed, 65.0));
    let cal: Vec<Run> = (1000..1100).map(free).collect();
    let other: Vec<Run> = (5000..5050).chain(20_000..20_100).map(free).collect();
    let gain95 = ch4::faults(FAULT_TIME)[1].1;
    let campaign: Vec<Run> = (7000..7048)
        .map(|seed| {
            let base = RunSpec::varied(format!("campaign_{seed}"), seed, 80.0);
            run(
                &d,
                &RunSpec {
                    fault: Some(gain95),
                    ..base
                },
            )
        })
        .collect();
    println!("| θ₁ | factor | false alarms of {} | largest fault-free max / cal max | within 3 s of {} |", other.len(), campaign.len());
    println!("|---|---|---|---|---|");
    for theta1 in [0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08] {
        let cal_max = cal
            .iter()
            .map(|r| max_after(r, &cusum(r, theta1)))
            .fold(0.0, f64::max);
        let free_max: Vec<f64> = other
            .iter()
            .map(|r| max_after(r, &cusum(r, theta1)))
            .collect();
        let stats: Vec<Vec<f64>> = campaign.iter().map(|r| cusum(r, theta1)).collect();
        for factor in [1.0, 1.25, 1.5, 1.75, 2.0] {
            let th = factor * cal_max;
            let alarms = free_max.iter().filter(|m| **m > th).count();
            let within = campaign
                .iter()
                .zip(&stats)
                .filter(|(r, g)| {
                    first_above(r, g, th, 0.0).is_none_or(|t| t >= FAULT_TIME)
                        && first_above(r, g, th, FAULT_TIME).is_some_and(|t| t - FAULT_TIME <= 3.0)
                })
                .count();
            println!(
                "| {theta1} | {factor} | {alarms} | {:.3} | {within} |",
                free_max.iter().cloned().fold(0.0, f64::max) / cal_max
            );
        }
    }
}
