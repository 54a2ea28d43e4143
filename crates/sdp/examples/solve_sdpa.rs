//! Solves the SDPA files given on the command line and prints one line each.
//! `cargo run --release -p lpvev-sdp --example solve_sdpa -- FILE... [-v]`
use lpvev_sdp::{sdpa, solve, Settings};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v");
    let settings = Settings {
        verbose,
        ..Settings::default()
    };
    for path in args.iter().filter(|a| *a != "-v") {
        match sdpa::read_sdpa_file(std::path::Path::new(path)) {
            Ok(p) => {
                let s = solve(&p, &settings);
                println!(
                    "{path}: {:?} pobj {:.9e} dobj {:.9e} it {} {:.3}s pres {:.1e} dres {:.1e} gap {:.1e}",
                    s.status, s.primal_objective, s.dual_objective, s.info.iterations,
                    s.info.solve_seconds, s.info.primal_residual, s.info.dual_residual, s.info.relative_gap
                );
            }
            Err(e) => eprintln!("{path}: {e}"),
        }
    }
}
