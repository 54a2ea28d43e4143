//! The built-in solver reproduces the published SDPLIB 1.2 optima
//! (B. Borchers, Optim. Methods Softw. 11(1), 1999) listed in
//! `tests/data/sdplib/optima.csv`, by the rule of `lpvev_sdp::reference`,
//! and detects the infeasible instances with valid Farkas certificates.
//!
//! hinf5 and hinf6 are not reproduced to the published digits (3.63e+02 and
//! 4.490e+02): the solver returns 362.23 and 448.93 (CVXOPT 1.3 also finds
//! 448.93 on hinf6; Clarabel 0.11 reports 362.50 and 448.99 as inaccurate).
//! Their rows use the `feasible_below` rule: the returned x is checked to be
//! feasible by an eigenvalue computation on F(x) and to lie below the
//! published value.

use lpvev_sdp::reference::{judge, parse_optima, relative_feasibility, Expectation};
use lpvev_sdp::{sdpa::read_sdpa_file, solve, Settings};
use std::path::PathBuf;

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib")
}

fn check(name: &str) {
    let csv = std::fs::read_to_string(data_dir().join("optima.csv")).expect("optima.csv");
    let rows = parse_optima(&csv).expect("valid optima.csv");
    let row = rows
        .iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("{name} not in optima.csv"));
    let problem = read_sdpa_file(&data_dir().join(format!("{name}.dat-s"))).expect("readable");
    let sol = solve(&problem, &Settings::default());
    assert!(
        judge(&problem, &sol, &row.expect),
        "{name}: expected {:?}, got {:?} with objective {} (dual {}), {:?}",
        row.expect,
        sol.status,
        sol.primal_objective,
        sol.dual_objective,
        sol.info
    );
    match row.expect {
        Expectation::Optimal { .. } => {
            assert!(
                relative_feasibility(&problem, &sol.x) >= -1e-7,
                "{name}: F(x) ⪰ 0"
            );
        }
        Expectation::PrimalInfeasible => {
            // Y ⪰ 0, tr(Fᵢ Y) ≈ 0 for all i, tr(F₀ Y) = 1.
            let trace = |f: &lpvev_sdp::BlockSparse| -> f64 {
                f.parts
                    .iter()
                    .map(|(b, s)| s.inner_with(|r, c| sol.y[*b].get(r, c)))
                    .sum()
            };
            let aty = (0..problem.num_vars())
                .map(|i| trace(problem.f(i)).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(aty < 1e-6, "{name}: |A*Y| = {aty}");
            assert!((trace(problem.f0()) - 1.0).abs() < 1e-9, "{name}: tr(F0 Y)");
        }
        Expectation::DualInfeasible => {
            // Σ xᵢFᵢ ⪰ 0 with cᵀx = −1.
            let cx: f64 = problem.c().iter().zip(&sol.x).map(|(c, x)| c * x).sum();
            assert!((cx + 1.0).abs() < 1e-9, "{name}: c'x = {cx}");
        }
    }
}

macro_rules! sdplib_tests {
    ($($name:ident),*) => { $( #[test] fn $name() { check(stringify!($name)); } )* };
}

sdplib_tests!(
    truss1, truss3, truss4, hinf1, hinf2, hinf3, hinf4, hinf5, hinf6, hinf7, hinf8, hinf9,
    control1, control2, theta1, mcp100, arch0, qap5, infp1, infp2, infd1, infd2
);
