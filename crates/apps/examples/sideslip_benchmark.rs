//! Prints the sideslip acceptance benchmark as markdown
//! (docs/theory/sideslip_benchmark.md): the roll/pitch simulator with the
//! presets `cr_vehicle3` and `sedan_c_class`, and the CommonRoad vehicle-3
//! logs.  `cargo run --release -p lpvev-apps --example sideslip_benchmark`
//! (optional arguments: which cars, among `cr_vehicle3`, `sedan_c_class`,
//! `commonroad`; `--identify-with-sideslip`: the identification also fits
//! the navigation system's sideslip of its log, as the book's Step 2).

use lpvev_apps::sideslip_benchmark::identify::Sideslip;
use lpvev_apps::sideslip_benchmark::{
    commonroad_benchmark, commonroad_dir, plant_benchmark, table, BenchmarkSettings,
};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let flag = "--identify-with-sideslip";
    let s = BenchmarkSettings {
        identification: if args.iter().any(|a| a == flag) {
            Sideslip::Navigation
        } else {
            Sideslip::None
        },
        ..BenchmarkSettings::default()
    };
    args.retain(|a| a != flag);
    let all = ["cr_vehicle3", "sedan_c_class", "commonroad"];
    let cars: Vec<&str> = if args.is_empty() {
        all.to_vec()
    } else {
        args.iter().map(String::as_str).collect()
    };
    for car in cars {
        let res = match car {
            "commonroad" => commonroad_benchmark(&commonroad_dir(), &s),
            "cr_vehicle3" => plant_benchmark(&lpvev_vehicle::presets::cr_vehicle3(), &s),
            "sedan_c_class" => plant_benchmark(&lpvev_vehicle::presets::sedan_c_class(), &s),
            other => {
                eprintln!("unknown car `{other}` (expected one of {all:?})");
                std::process::exit(2);
            }
        };
        match res {
            Ok(r) => println!("{}", table::markdown(&r)),
            Err(e) => {
                eprintln!("{car}: {e}");
                std::process::exit(1);
            }
        }
    }
}
