//! Small problems with hand-derived answers, including degenerate shapes the
//! solver must handle without panicking.

use lpvev_sdp::{solve, Block, Problem, Settings, Status};

fn problem(
    blocks: Vec<Block>,
    c: Vec<f64>,
    entries: &[(usize, usize, usize, usize, f64)],
) -> Problem {
    let mut p = Problem::new(blocks, c).expect("valid");
    for &(m, b, i, j, v) in entries {
        p.add_entry(m, b, i, j, v).expect("valid entry");
    }
    p.finish()
}

#[test]
fn no_variables_feasible_constant() {
    // F(x) = −F₀ = I ⪰ 0: optimal with objective 0.
    let p = problem(
        vec![Block::Psd(2)],
        vec![],
        &[(0, 0, 0, 0, -1.0), (0, 0, 1, 1, -1.0)],
    );
    let s = solve(&p, &Settings::default());
    assert_eq!(s.status, Status::Optimal);
    assert!(s.primal_objective.abs() < 1e-8);
}

#[test]
fn no_variables_infeasible_constant() {
    // F(x) = −F₀ = −I: (P) infeasible.
    let p = problem(
        vec![Block::Diagonal(2)],
        vec![],
        &[(0, 0, 0, 0, 1.0), (0, 0, 1, 1, 1.0)],
    );
    let s = solve(&p, &Settings::default());
    assert_eq!(s.status, Status::PrimalInfeasible);
}

#[test]
fn linear_program_hand_case() {
    // min x₁ + 2x₂ s.t. x₁ ≥ 1, x₂ ≥ 2, x₁ + x₂ ≥ 4: optimum 1·2 + 2·2 = 6 at (2, 2).
    let p = problem(
        vec![Block::Diagonal(3)],
        vec![1.0, 2.0],
        &[
            (1, 0, 0, 0, 1.0),
            (2, 0, 1, 1, 1.0),
            (1, 0, 2, 2, 1.0),
            (2, 0, 2, 2, 1.0),
            (0, 0, 0, 0, 1.0),
            (0, 0, 1, 1, 2.0),
            (0, 0, 2, 2, 4.0),
        ],
    );
    let s = solve(&p, &Settings::default());
    assert_eq!(s.status, Status::Optimal);
    assert!(
        (s.primal_objective - 6.0).abs() < 1e-7,
        "{}",
        s.primal_objective
    );
    assert!((s.x[0] - 2.0).abs() < 1e-5 && (s.x[1] - 2.0).abs() < 1e-5);
}

#[test]
fn unbounded_below_is_dual_infeasible() {
    // min −x s.t. x ≥ 0: unbounded.
    let p = problem(vec![Block::Diagonal(1)], vec![-1.0], &[(1, 0, 0, 0, 1.0)]);
    let s = solve(&p, &Settings::default());
    assert_eq!(s.status, Status::DualInfeasible);
    assert!(
        (s.x[0] - 1.0).abs() < 1e-9,
        "certificate normalised to cᵀx = −1"
    );
}

#[test]
fn maximal_eigenvalue_of_a_symmetric_matrix() {
    // min t s.t. tI − A ⪰ 0: t* = λ_max(A) = 3 for A = [[2, 1], [1, 2]].
    let p = problem(
        vec![Block::Psd(2)],
        vec![1.0],
        &[
            (1, 0, 0, 0, 1.0),
            (1, 0, 1, 1, 1.0),
            (0, 0, 0, 0, 2.0),
            (0, 0, 1, 1, 2.0),
            (0, 0, 0, 1, 1.0),
        ],
    );
    let s = solve(&p, &Settings::default());
    assert_eq!(s.status, Status::Optimal);
    assert!((s.primal_objective - 3.0).abs() < 1e-7);
    // The dual optimum is the projector on the top eigenvector (1, 1)/√2.
    assert!((s.y[0].get(0, 1) - 0.5).abs() < 1e-5);
}

#[test]
fn variable_absent_from_every_block_with_zero_cost() {
    // x₂ appears nowhere and costs nothing: the problem is still well posed.
    let p = problem(
        vec![Block::Diagonal(1)],
        vec![1.0, 0.0],
        &[(1, 0, 0, 0, 1.0), (0, 0, 0, 0, 1.0)],
    );
    let s = solve(&p, &Settings::default());
    assert!(matches!(s.status, Status::Optimal), "{:?}", s.status);
    assert!((s.primal_objective - 1.0).abs() < 1e-7);
}

#[test]
fn costed_variable_absent_from_every_block_is_unbounded() {
    // min x₁ + x₂ with x₂ free and unconstrained: (D) needs tr(F₂Y) = 1 with F₂ = 0.
    let p = problem(
        vec![Block::Diagonal(1)],
        vec![1.0, 1.0],
        &[(1, 0, 0, 0, 1.0), (0, 0, 0, 0, 1.0)],
    );
    let s = solve(&p, &Settings::default());
    assert_eq!(s.status, Status::DualInfeasible, "{:?}", s.info);
}
