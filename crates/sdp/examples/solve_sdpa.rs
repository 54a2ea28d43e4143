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
                if verbose {
                    // Independent feasibility check of the returned point.
                    for (b, kind) in p.blocks().iter().enumerate() {
                        let n = kind.size();
                        let mut f = faer::Mat::<f64>::zeros(n, n);
                        let mut add = |bs: &lpvev_sdp::BlockSparse, a: f64| {
                            if let Some(sp) = bs.block(b) {
                                for &(i, j, v) in &sp.entries {
                                    f[(i, j)] += a * v;
                                    if i != j {
                                        f[(j, i)] += a * v;
                                    }
                                }
                            }
                        };
                        add(p.f0(), -1.0);
                        for (i, xi) in s.x.iter().enumerate() {
                            add(p.f(i), *xi);
                        }
                        let ev = f
                            .self_adjoint_eigenvalues(faer::Side::Lower)
                            .unwrap_or_default();
                        let y = match &s.y[b] {
                            lpvev_sdp::BlockValue::Psd(m) => m.clone(),
                            lpvev_sdp::BlockValue::Diagonal(d) => {
                                faer::Mat::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 })
                            }
                        };
                        let evy = y
                            .self_adjoint_eigenvalues(faer::Side::Lower)
                            .unwrap_or_default();
                        eprintln!(
                            "block {b}: eig F(x) [{:.3e}, {:.3e}]  eig Y [{:.3e}, {:.3e}]",
                            ev[0],
                            ev[n - 1],
                            evy[0],
                            evy[n - 1]
                        );
                    }
                }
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
