//! The built-in solver against Clarabel, asserting only what Clarabel
//! guarantees: its own status, and its own reported accuracy against the
//! built-in solver's result.
//!
//! * Where Clarabel reports `Solved`, its reported gap and residuals meet
//!   its full tolerances and describe the point it returned (recomputed here
//!   from the data), and where the built-in solver is `Optimal` too, the
//!   intervals for p* that the two solvers' own gaps and residuals prove
//!   overlap ([`clarabel_backend::cross_check`]).
//! * Where Clarabel does not claim full accuracy (`AlmostSolved`, a stall),
//!   the result is printed and nothing is asserted of its objective: which
//!   value Clarabel stops at on the degenerate hinf problems, whose optima
//!   sit on the boundary of the cone, depends on the CPU and the BLAS.
//! * Where Clarabel claims infeasibility at full accuracy, its certificate
//!   holds and the built-in solver's verdict is the same.
//!
//! The built-in solver's own checks against the published SDPLIB optima are
//! in `tests/sdplib.rs`.
//!
//! Run with `cargo test --release -p lpvev-sdp --features clarabel`.
#![cfg(feature = "clarabel")]

use std::path::PathBuf;

use faer::{Mat, Side};
use lpvev_sdp::clarabel_backend::{self, ClarabelReport, CrossCheck, SolverStatus};
use lpvev_sdp::reference::{self, Expectation, PointAccuracy, Published};
use lpvev_sdp::sdpa::read_sdpa_file;
use lpvev_sdp::{Block, BlockValue, Problem, Settings, Solution, Status};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// SDPLIB problems small enough for a debug-free test run; arch0 (335 + 174
/// rows), mcp100 and qap5 are left to the benchmarks.
const MODERATE: &[&str] = &[
    "truss1", "truss3", "truss4", "hinf1", "hinf2", "hinf3", "hinf4", "hinf5", "hinf6", "hinf7",
    "hinf8", "hinf9", "control1", "control2", "theta1",
];

const INFEASIBLE: &[&str] = &["infp1", "infp2", "infd1", "infd2"];

fn sdplib_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib")
}

fn published() -> Vec<Published> {
    let path = sdplib_dir().join("optima.csv");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    reference::parse_optima(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn expectation(name: &str) -> Expectation {
    published()
        .into_iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("{name} missing from optima.csv"))
        .expect
}

/// The status a table expectation asks for.
fn expected_status(expect: &Expectation) -> Status {
    match expect {
        Expectation::Optimal { .. } => Status::Optimal,
        Expectation::PrimalInfeasible => Status::PrimalInfeasible,
        Expectation::DualInfeasible => Status::DualInfeasible,
    }
}

fn load(name: &str) -> Problem {
    let path = sdplib_dir().join(format!("{name}.dat-s"));
    read_sdpa_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// tr(G Y) for a block-sparse G.
fn inner(g: &lpvev_sdp::BlockSparse, y: &[BlockValue]) -> f64 {
    g.parts
        .iter()
        .map(|(k, s)| s.inner_with(|i, j| y[*k].get(i, j)))
        .sum()
}

/// Smallest eigenvalue over all blocks.
fn min_eigenvalue(v: &[BlockValue]) -> f64 {
    v.iter()
        .map(|b| match b {
            BlockValue::Psd(m) => m
                .self_adjoint_eigenvalues(Side::Lower)
                .expect("eigenvalues")
                .into_iter()
                .fold(f64::INFINITY, f64::min),
            BlockValue::Diagonal(d) => d.iter().copied().fold(f64::INFINITY, f64::min),
        })
        .fold(f64::INFINITY, f64::min)
}

/// Largest |entry| over all blocks (a scale for eigenvalue tolerances).
fn max_abs(v: &[BlockValue]) -> f64 {
    v.iter()
        .map(|b| match b {
            BlockValue::Psd(m) => {
                let mut a = 0f64;
                for j in 0..m.ncols() {
                    for i in 0..m.nrows() {
                        a = a.max(m[(i, j)].abs());
                    }
                }
                a
            }
            BlockValue::Diagonal(d) => d.iter().fold(0f64, |a, x| a.max(x.abs())),
        })
        .fold(0f64, f64::max)
}

/// Checks the certificate documented in `solution.rs` for `status`.
fn assert_certificate(name: &str, backend: &str, problem: &Problem, sol: &Solution) {
    match sol.status {
        Status::PrimalInfeasible => {
            let scale = 1.0 + max_abs(&sol.y);
            assert!(
                (inner(problem.f0(), &sol.y) - 1.0).abs() < 1e-6,
                "{name} ({backend}): tr(F0 Y) = {} ≠ 1",
                inner(problem.f0(), &sol.y)
            );
            for (i, fi) in problem.constraints().iter().enumerate() {
                let t = inner(fi, &sol.y);
                assert!(
                    t.abs() < 1e-6 * scale,
                    "{name} ({backend}): tr(F{} Y) = {t}",
                    i + 1
                );
            }
            assert!(
                min_eigenvalue(&sol.y) > -1e-6 * scale,
                "{name} ({backend}): Y not PSD"
            );
        }
        Status::DualInfeasible => {
            let cx: f64 = problem.c().iter().zip(&sol.x).map(|(c, x)| c * x).sum();
            assert!(
                (cx + 1.0).abs() < 1e-6,
                "{name} ({backend}): cᵀx = {cx} ≠ −1"
            );
            let scale = 1.0 + max_abs(&sol.s);
            assert!(
                min_eigenvalue(&sol.s) > -1e-6 * scale,
                "{name} ({backend}): Σ xᵢFᵢ not PSD"
            );
        }
        _ => {}
    }
}

/// ‖b‖∞ of Clarabel's form: the largest |entry| of F₀, off-diagonal entries
/// scaled by √2 as svec does (module documentation of `clarabel_backend`).
fn svec_inf_norm_f0(problem: &Problem) -> f64 {
    problem
        .f0()
        .parts
        .iter()
        .flat_map(|(_, part)| part.entries.iter())
        .map(|&(i, j, v)| {
            if i == j {
                v.abs()
            } else {
                v.abs() * std::f64::consts::SQRT_2
            }
        })
        .fold(0f64, f64::max)
}

/// What Clarabel's `Solved` promises about the point it returned, checked
/// against that point and the data: the reported measures meet the full
/// tolerances; the reported costs are cᵀx and tr(F₀Y) of the point (to
/// 1e-9 relative); and the residuals, recomputed densely here and
/// normalised as Clarabel does, are below its `tol_feas` (allowing a factor
/// 10 between Clarabel's equilibrated arithmetic and the dense
/// recomputation).  Returns what fails.
fn solved_claim_failures(
    name: &str,
    problem: &Problem,
    sol: &Solution,
    report: &ClarabelReport,
) -> Vec<String> {
    let mut failures = Vec::new();
    if sol.status != Status::Optimal || sol.info.reduced_accuracy {
        failures.push(format!(
            "{name}: Solved mapped to {:?} (reduced accuracy {})",
            sol.status, sol.info.reduced_accuracy
        ));
    }
    if !report.meets_full_tolerances() {
        failures.push(format!("{name}: Solved with {report:?}"));
    }
    let Some(measured) = PointAccuracy::of(problem, &sol.x, &sol.y, &sol.s) else {
        failures.push(format!(
            "{name}: the returned point does not fit the blocks"
        ));
        return failures;
    };
    for (what, reported, recomputed) in [
        ("primal cost", report.cost_primal, measured.primal_objective),
        ("dual cost", report.cost_dual, measured.dual_objective),
    ] {
        if (reported - recomputed).abs() > 1e-9 * reported.abs().max(1.0) {
            failures.push(format!(
                "{name}: reported {what} {reported} but the point gives {recomputed}"
            ));
        }
    }
    let norm_c_inf = problem.c().iter().fold(0f64, |a, c| a.max(c.abs()));
    let primal = measured.primal_residual
        / 1f64.max(svec_inf_norm_f0(problem) + measured.x_norm + s_norm(sol));
    let dual = measured.dual_residual / 1f64.max(norm_c_inf + measured.x_norm + measured.y_norm);
    for (what, value) in [("primal", primal), ("dual", dual)] {
        if value.is_nan() || value > 10.0 * report.tol_feas {
            failures.push(format!(
                "{name}: Solved, but the returned point's {what} residual is {value:.2e} \
                 (tol_feas {:.0e})",
                report.tol_feas
            ));
        }
    }
    failures
}

/// ‖S‖ (Frobenius) of a returned point.
fn s_norm(sol: &Solution) -> f64 {
    sol.s
        .iter()
        .map(|b| match b {
            BlockValue::Psd(m) => m.norm_l2().powi(2),
            BlockValue::Diagonal(d) => d.iter().map(|v| v * v).sum(),
        })
        .sum::<f64>()
        .sqrt()
}

/// One line describing Clarabel's result.
fn describe(report: &ClarabelReport) -> String {
    format!(
        "clarabel {:?} {:.9} / {:.9}, gap {:.1e} abs {:.1e} rel, res {:.1e} / {:.1e}, {} it",
        report.status,
        report.cost_primal,
        report.cost_dual,
        report.gap_abs,
        report.gap_rel,
        report.res_primal,
        report.res_dual,
        report.iterations
    )
}

#[test]
fn clarabel_solved_claims_hold_on_sdplib() {
    let settings = Settings::default();
    let mut failures = Vec::new();
    let mut solved = 0;
    for name in MODERATE {
        let expect = expectation(name);
        let problem = load(name);
        let (sol, report) = clarabel_backend::solve_reported(&problem, &settings)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "{name:>9}: {} ({expect:?}), min eig F(x) {:.1e}",
            describe(&report),
            reference::relative_feasibility(&problem, &sol.x),
        );
        match report.status {
            SolverStatus::Solved => {
                solved += 1;
                failures.extend(solved_claim_failures(name, &problem, &sol, &report));
            }
            SolverStatus::AlmostSolved => {
                if sol.status != Status::Optimal || !sol.info.reduced_accuracy {
                    failures.push(format!(
                        "{name}: AlmostSolved mapped to {:?} (reduced accuracy {})",
                        sol.status, sol.info.reduced_accuracy
                    ));
                }
                println!("{name:>9}: reduced accuracy only, objective not asserted");
            }
            _ => println!("{name:>9}: no accuracy claimed, objective not asserted"),
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(solved > 0, "Clarabel reports Solved on no SDPLIB problem");
}

#[test]
fn backends_agree_where_clarabel_reports_solved_on_sdplib() {
    let settings = Settings::default();
    let mut compared = 0;
    let mut failures = Vec::new();
    for name in MODERATE {
        let problem = load(name);
        let ours = lpvev_sdp::solve(&problem, &settings);
        let (theirs, report) = clarabel_backend::solve_reported(&problem, &settings)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let verdict = clarabel_backend::cross_check(&problem, &ours, &theirs, &report);
        println!(
            "{name:>9}: builtin {:?} {:.9} ({} it) | {} | {verdict:?}",
            ours.status,
            ours.primal_objective,
            ours.info.iterations,
            describe(&report),
        );
        match verdict {
            CrossCheck::Agree { .. } => compared += 1,
            CrossCheck::Disagree { builtin, clarabel } => failures.push(format!(
                "{name}: builtin {} proves p* in {builtin:?}, clarabel {} in {clarabel:?}",
                ours.primal_objective, report.cost_primal
            )),
            CrossCheck::NotComparable(reason) => println!("{name:>9}: not compared: {reason}"),
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(
        compared > 0,
        "no SDPLIB problem where Clarabel reports Solved and the built-in solver Optimal"
    );
}

/// The cross-check can fail: a built-in result whose objectives are moved
/// just past Clarabel's interval (either way) is reported as a
/// disagreement, and on a well-posed problem (truss1) the tolerance the two
/// solvers' claims justify is tighter than 1e-6 relative.
#[test]
fn cross_check_rejects_a_result_outside_the_justified_tolerance() {
    let settings = Settings::default();
    let problem = load("truss1");
    let ours = lpvev_sdp::solve(&problem, &settings);
    let (theirs, report) = clarabel_backend::solve_reported(&problem, &settings).expect("setup");
    let CrossCheck::Agree { builtin, clarabel } =
        clarabel_backend::cross_check(&problem, &ours, &theirs, &report)
    else {
        panic!(
            "truss1: not comparable or disagreeing: builtin {:?}, {}",
            ours.status,
            describe(&report)
        );
    };
    let scale = ours.primal_objective.abs().max(1.0);
    println!("truss1: builtin proves {builtin:?}, clarabel {clarabel:?}");
    assert!(
        clarabel.1 - clarabel.0 <= 1e-6 * scale && builtin.1 - builtin.0 <= 1e-6 * scale,
        "truss1: intervals wider than 1e-6 relative: {builtin:?}, {clarabel:?}"
    );
    for shift in [
        clarabel.1 - builtin.0 + 1e-7 * scale,
        clarabel.0 - builtin.1 - 1e-7 * scale,
    ] {
        let mut moved = ours.clone();
        moved.primal_objective += shift;
        moved.dual_objective += shift;
        let verdict = clarabel_backend::cross_check(&problem, &moved, &theirs, &report);
        assert!(
            matches!(verdict, CrossCheck::Disagree { .. }),
            "truss1: objectives moved by {shift:e} still {verdict:?}"
        );
    }
    // A Clarabel result that does not claim full accuracy is not compared.
    let mut almost = report.clone();
    almost.status = SolverStatus::AlmostSolved;
    assert!(matches!(
        clarabel_backend::cross_check(&problem, &ours, &theirs, &almost),
        CrossCheck::NotComparable(_)
    ));
}

#[test]
fn backends_agree_on_sdplib_infeasibility() {
    let settings = Settings::default();
    for name in INFEASIBLE {
        let problem = load(name);
        let expected = expected_status(&expectation(name));
        let ours = lpvev_sdp::solve(&problem, &settings);
        let (theirs, report) = clarabel_backend::solve_reported(&problem, &settings)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "{name:>9}: builtin {:?} | clarabel {:?}",
            ours.status, report.status
        );
        // The built-in solver's own verdict, against the published one.
        assert_eq!(ours.status, expected, "{name}");
        assert_certificate(name, "builtin", &problem, &ours);
        // Clarabel's, where it claims one at full accuracy.
        match report.status {
            SolverStatus::PrimalInfeasible | SolverStatus::DualInfeasible => {
                assert_eq!(theirs.status, ours.status, "{name}");
                assert_certificate(name, "clarabel", &problem, &theirs);
            }
            SolverStatus::Solved => panic!(
                "{name}: clarabel reports Solved where the built-in solver's certificate \
                 proves {:?}",
                ours.status
            ),
            other => println!("{name:>9}: clarabel {other:?}, not asserted"),
        }
    }
}

/// A random SDP with strictly feasible (P) and (D), so that both attain the
/// optimum: random symmetric Fᵢ, a random x₀ and S₀ ≻ 0 with
/// F₀ = Σ x₀ᵢ Fᵢ − S₀, and c = (tr(Fᵢ Y₀))ᵢ for a random Y₀ ≻ 0.
fn random_feasible_sdp(rng: &mut StdRng, blocks: &[Block], m: usize) -> Problem {
    let random_pd = |rng: &mut StdRng, b: Block| -> BlockValue {
        match b {
            Block::Psd(n) => {
                let g = Mat::<f64>::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
                let mut s = &g * g.transpose();
                for i in 0..n {
                    s[(i, i)] += 0.5;
                }
                BlockValue::Psd(s)
            }
            Block::Diagonal(n) => {
                BlockValue::Diagonal((0..n).map(|_| rng.gen_range(0.5..2.0)).collect())
            }
        }
    };
    let s0: Vec<BlockValue> = blocks.iter().map(|&b| random_pd(rng, b)).collect();
    let y0: Vec<BlockValue> = blocks.iter().map(|&b| random_pd(rng, b)).collect();
    let x0: Vec<f64> = (0..m).map(|_| rng.gen_range(-1.0..1.0)).collect();

    // Fᵢ as dense upper triangles, then c and F₀ from them.
    let mut f: Vec<Vec<Vec<(usize, usize, f64)>>> = vec![Vec::new(); m];
    for fi in &mut f {
        for &b in blocks {
            let n = b.size();
            let mut entries = Vec::new();
            for j in 0..n {
                for i in 0..=j {
                    if matches!(b, Block::Diagonal(_)) && i != j {
                        continue;
                    }
                    // About half the entries nonzero, as in LMI data.
                    if rng.gen_bool(0.5) {
                        entries.push((i, j, rng.gen_range(-1.0..1.0)));
                    }
                }
            }
            fi.push(entries);
        }
    }
    let trace_with = |entries: &[(usize, usize, f64)], y: &BlockValue| -> f64 {
        entries
            .iter()
            .map(|&(i, j, v)| {
                if i == j {
                    v * y.get(i, i)
                } else {
                    2.0 * v * y.get(i, j)
                }
            })
            .sum()
    };
    let c: Vec<f64> = f
        .iter()
        .map(|fi| fi.iter().zip(&y0).map(|(e, y)| trace_with(e, y)).sum())
        .collect();
    let mut p = Problem::new(blocks.to_vec(), c).expect("valid blocks");
    for (k, &b) in blocks.iter().enumerate() {
        let n = b.size();
        for j in 0..n {
            for i in 0..=j {
                if matches!(b, Block::Diagonal(_)) && i != j {
                    continue;
                }
                p.add_entry(0, k, i, j, -s0[k].get(i, j)).expect("in range");
            }
        }
    }
    for (idx, fi) in f.iter().enumerate() {
        for (k, entries) in fi.iter().enumerate() {
            for &(i, j, v) in entries {
                p.add_entry(idx + 1, k, i, j, v).expect("in range");
                p.add_entry(0, k, i, j, x0[idx] * v).expect("in range");
            }
        }
    }
    p.finish()
}

#[test]
fn backends_agree_on_random_feasible_sdps() {
    let mut rng = StdRng::seed_from_u64(20240611);
    let shapes: &[(&[Block], usize)] = &[
        (&[Block::Psd(4)], 3),
        (&[Block::Psd(6), Block::Diagonal(3)], 8),
        (&[Block::Psd(5), Block::Psd(3), Block::Diagonal(4)], 10),
        (&[Block::Psd(10), Block::Psd(10)], 20),
        (&[Block::Diagonal(12), Block::Psd(8)], 15),
    ];
    let settings = Settings::default();
    let mut compared = 0;
    for (case, &(blocks, m)) in shapes.iter().enumerate() {
        let problem = random_feasible_sdp(&mut rng, blocks, m);
        let (theirs, report) =
            clarabel_backend::solve_reported(&problem, &settings).expect("setup");
        let ours = lpvev_sdp::solve(&problem, &settings);
        let verdict = clarabel_backend::cross_check(&problem, &ours, &theirs, &report);
        println!(
            "case {case}: builtin {:?} {:.10} | {} | {verdict:?}",
            ours.status,
            ours.primal_objective,
            describe(&report)
        );
        // Both (P) and (D) are strictly feasible: the built-in solver must
        // reach the optimum.
        assert_eq!(ours.status, Status::Optimal, "case {case} (builtin)");
        if report.status == SolverStatus::Solved {
            let failures =
                solved_claim_failures(&format!("case {case}"), &problem, &theirs, &report);
            assert!(failures.is_empty(), "{failures:#?}");
        }
        match verdict {
            CrossCheck::Agree { .. } => compared += 1,
            CrossCheck::Disagree { builtin, clarabel } => {
                panic!("case {case}: builtin proves p* in {builtin:?}, clarabel in {clarabel:?}")
            }
            CrossCheck::NotComparable(reason) => println!("case {case}: not compared: {reason}"),
        }
    }
    assert!(
        compared > 0,
        "no random case where Clarabel reports Solved and the built-in solver Optimal"
    );
}
