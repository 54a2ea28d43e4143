//! The "Solving an SDP from Rust" example of README.md, kept in step with it.

use lpvev_sdp::{solve, Block, Problem, Settings, Status};

#[test]
fn readme_example_solves_to_its_analytic_optimum() -> Result<(), lpvev_sdp::ProblemError> {
    let mut p = Problem::new(vec![Block::Psd(2)], vec![1.0, 1.0])?;
    // add_entry(matrix, block, row, col, value), 0-based; matrix 0 is F₀.
    p.add_entry(0, 0, 0, 1, -1.0)?;
    p.add_entry(1, 0, 0, 0, 1.0)?;
    p.add_entry(2, 0, 1, 1, 1.0)?;
    let solution = solve(&p.finish(), &Settings::default());
    assert_eq!(solution.status, Status::Optimal);
    assert!((solution.primal_objective - 2.0).abs() < 1e-7);
    // Independent check: x₁ = x₂ = 1 is the optimum of min x₁ + x₂ s.t. x₁x₂ ≥ 1.
    assert!((solution.x[0] - 1.0).abs() < 1e-4 && (solution.x[1] - 1.0).abs() < 1e-4);
    Ok(())
}
