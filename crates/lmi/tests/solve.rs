//! End-to-end: LMI problems whose answers are known independently
//! (eigenvalues, hand derivations, H∞ norms of first-order systems).

mod common;

use common::{mat, random, spectral_abscissa};
use faer::Mat;
use lpvev_lmi::{block, Expr, LmiError, Problem, Settings, Star};
use rand::{rngs::StdRng, Rng, SeedableRng};

/// Lyapunov: ∃P ≻ 0 with AᵀP + PA ≺ 0 iff A is Hurwitz.
fn lyapunov(a: &Mat<f64>) -> Result<lpvev_lmi::Solution, LmiError> {
    let mut p = Problem::new();
    let pm = p.symmetric("P", a.nrows());
    p.negative_definite("AᵀP + PA ≺ 0", &(&pm * a).he())?;
    p.positive_definite("P ≻ 0", &pm)?;
    p.solve(&Settings::default())
}

#[test]
fn lyapunov_feasibility_agrees_with_eigenvalues() {
    let mut rng = StdRng::seed_from_u64(2024);
    let (mut stable, mut unstable) = (0, 0);
    while stable + unstable < 40 {
        let n = rng.gen_range(2..=5);
        let shift = rng.gen_range(-1.5..0.7);
        let a = &random(&mut rng, n, n) + faer::Scale(shift) * Mat::<f64>::identity(n, n);
        let alpha = spectral_abscissa(&a);
        if alpha.abs() < 0.05 {
            continue; // too close to the boundary for a sign test
        }
        let result = lyapunov(&a);
        if alpha < 0.0 {
            stable += 1;
            let sol = result.unwrap_or_else(|e| panic!("stable A (α = {alpha}) rejected: {e}"));
            assert!(sol.certificate().holds());
            assert!(sol.certificate().margin.unwrap() < 0.0);
        } else {
            unstable += 1;
            match result {
                Err(LmiError::Infeasible(_)) => {}
                other => panic!("unstable A (α = {alpha}) accepted: {other:?}"),
            }
        }
    }
    assert!(
        stable >= 10 && unstable >= 10,
        "stable {stable}, unstable {unstable}"
    );
}

#[test]
fn hand_case_min_gamma_two_by_two() {
    // [[−γ, 1], [1, −γ]] ≺ 0 ⇔ −γ ± 1 < 0 ⇔ γ > 1, so γ* = 1 (+ ε).
    let mut p = Problem::new();
    let g = p.scalar("γ");
    let m = block![[-&g, 1.0], [Star, -&g]];
    p.negative_definite("[[−γ, 1], [1, −γ]] ≺ 0", &m).unwrap();
    p.minimise(&g).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    let gamma = sol.scalar(&g).unwrap();
    assert!((gamma - 1.0).abs() < 1e-6, "γ* = {gamma}");
    assert!((sol.objective().unwrap() - gamma).abs() < 1e-15);
    let e = sol.certificate().get("[[−γ, 1], [1, −γ]] ≺ 0").unwrap();
    assert!(e.value < 0.0 && e.holds);
}

#[test]
fn hand_case_min_trace_above_a_constant() {
    // min tr P s.t. P ⪰ M: P = M, tr M.
    let m = mat(&[&[2.0, 1.0, 0.0], &[1.0, 3.0, -1.0], &[0.0, -1.0, 1.5]]);
    let mut p = Problem::new();
    let pm = p.symmetric("P", 3);
    p.positive_semidefinite("P ⪰ M", &(&pm - Expr::constant(&m)))
        .unwrap();
    p.minimise(&pm.trace()).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert!((sol.objective().unwrap() - 6.5).abs() < 1e-6);
    let pv = sol.value(&pm).unwrap();
    assert!((&pv - &m).norm_max() < 1e-4);
}

#[test]
fn hand_case_equality_elimination() {
    // min x s.t. [[x, 1], [1, y]] ⪰ 0, y = 4  ⇒  x y ≥ 1, x* = 1/4.
    let mut p = Problem::new();
    let x = p.scalar("x");
    let y = p.scalar("y");
    p.positive_semidefinite("[[x, 1], [1, y]] ⪰ 0", &block![[&x, 1.0], [Star, &y]])
        .unwrap();
    p.equal("y = 4", &y, &Expr::scalar(4.0)).unwrap();
    p.minimise(&x).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert!((sol.scalar(&x).unwrap() - 0.25).abs() < 1e-6);
    assert!((sol.scalar(&y).unwrap() - 4.0).abs() < 1e-12);
}

#[test]
fn structural_equality_c_p_equals_m_c() {
    // P ≻ 0, AᵀP + PA ≺ 0 and C P = M C: with A diagonal and C = e₁ᵀ a
    // diagonal P satisfies it, so the problem is feasible; the returned P
    // must satisfy C P = M C to rounding.
    let a = mat(&[&[-1.0, 0.5, 0.0], &[0.0, -2.0, 0.3], &[0.0, 0.0, -0.5]]);
    let c = mat(&[&[1.0, 0.0, 0.0]]);
    let mut p = Problem::new();
    let pm = p.symmetric("P", 3);
    let m = p.scalar("M");
    p.negative_definite("AᵀP + PA ≺ 0", &(&pm * &a).he())
        .unwrap();
    p.positive_definite("P ≻ 0", &pm).unwrap();
    p.equal("C P = M C", &(&c * &pm), &m.times(&c)).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    let pv = sol.value(&pm).unwrap();
    let mv = sol.scalar(&m).unwrap();
    let residual = &c * &pv - faer::Scale(mv) * &c;
    assert!(
        residual.norm_max() < 1e-9 * (1.0 + pv.norm_max()),
        "{residual:?}"
    );
    assert!(sol.certificate().holds());
}

#[test]
fn inconsistent_equalities_are_infeasible() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    p.positive_definite("X ≻ 0", &x).unwrap();
    p.equal("X = I", &x, &Expr::identity(2)).unwrap();
    p.equal("tr X = 3", &x.trace(), &Expr::scalar(3.0)).unwrap();
    assert!(matches!(
        p.solve(&Settings::default()),
        Err(LmiError::InconsistentEqualities { .. })
    ));
}

/// ‖c b / (s + a)‖∞ = |c b| / a for a > 0, and ‖D + Σ cᵢbᵢ/(s + aᵢ)‖∞ at ω = 0
/// when all residues share a sign.
#[test]
fn bounded_real_lemma_first_order_systems() {
    let mut rng = StdRng::seed_from_u64(99);
    for _ in 0..8 {
        let a1: f64 = rng.gen_range(0.2..5.0);
        let b1: f64 = rng.gen_range(0.2..3.0);
        let c1: f64 = rng.gen_range(0.2..3.0);
        let d1: f64 = rng.gen_range(0.0..0.5);
        let a = Mat::from_fn(1, 1, |_, _| -a1);
        let b = Mat::from_fn(1, 1, |_, _| b1);
        let c = Mat::from_fn(1, 1, |_, _| c1);
        let d = Mat::from_fn(1, 1, |_, _| d1);
        let truth = d1 + c1 * b1 / a1; // |G(0)| is the peak: G(jω) = d + cb/(jω + a)
        let gamma = brl(&a, &b, &c, &d).unwrap();
        assert!(
            (gamma - truth).abs() < 1e-6 * truth,
            "γ* = {gamma}, ‖G‖∞ = {truth}"
        );
    }
    // Diagonal two-state, two-channel system: ‖G‖∞ = max cᵢbᵢ/aᵢ.
    let a = mat(&[&[-1.0, 0.0], &[0.0, -3.0]]);
    let b = mat(&[&[1.0, 0.0], &[0.0, 2.0]]);
    let c = mat(&[&[0.5, 0.0], &[0.0, 3.0]]);
    let d = Mat::zeros(2, 2);
    let gamma = brl(&a, &b, &c, &d).unwrap();
    assert!((gamma - 2.0).abs() < 2e-6, "γ* = {gamma}");
}

fn brl(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Result<f64, LmiError> {
    common::brl_gamma(a, b, c, d, &Settings::default())
}

#[test]
fn unstable_system_bounded_real_is_infeasible_or_unbounded_free() {
    // With an unstable A there is no P ≻ 0 with AᵀP + PA ≺ 0 block: infeasible.
    let a = mat(&[&[0.5]]);
    let b = mat(&[&[1.0]]);
    let c = mat(&[&[1.0]]);
    let d = mat(&[&[0.0]]);
    match brl(&a, &b, &c, &d) {
        Err(LmiError::Infeasible(msg)) => {
            assert!(msg.contains("Farkas") || msg.contains("margin"), "{msg}")
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn maximise_is_minimise_of_the_negative() {
    // max t s.t. [[1, t], [t, 1]] ⪰ 0 ⇒ |t| ≤ 1, t* = 1.
    let mut p = Problem::new();
    let t = p.scalar("t");
    p.positive_semidefinite("[[1, t], [t, 1]] ⪰ 0", &block![[1.0, &t], [Star, 1.0]])
        .unwrap();
    p.maximise(&t).unwrap();
    let sol = p.solve(&Settings::default()).unwrap();
    assert!((sol.scalar(&t).unwrap() - 1.0).abs() < 1e-6);
}

#[test]
fn unbounded_objective_is_reported() {
    // min −x s.t. x ≥ 0 (entrywise): unbounded.
    let mut p = Problem::new();
    let x = p.scalar("x");
    p.greater_equal("x ≥ 0", &x, &Expr::scalar(0.0)).unwrap();
    p.minimise(&-&x).unwrap();
    assert!(matches!(
        p.solve(&Settings::default()),
        Err(LmiError::Unbounded(_))
    ));
}

#[test]
fn infeasible_lmis_name_the_constraints_of_the_certificate() {
    // X ⪰ I and X ⪯ 0 cannot both hold.
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    p.positive_semidefinite("X ⪰ I", &(&x - Expr::identity(2)))
        .unwrap();
    p.negative_semidefinite("X ⪯ 0", &x).unwrap();
    p.minimise(&x.trace()).unwrap();
    match p.solve(&Settings::default()) {
        Err(LmiError::Infeasible(msg)) => {
            assert!(msg.contains("X ⪰ I") && msg.contains("X ⪯ 0"), "{msg}")
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn polytopic_quadratic_stability_hand_case() {
    // docs/theory/ch1.md#checks: A₁ = [[−1, a], [0, −1]], A₂ = [[−1, 0], [a, −1]] have a
    // common quadratic Lyapunov function iff |a| < 2.
    for (a, feasible) in [(1.0, true), (1.9, true), (2.2, false), (3.0, false)] {
        let a1 = mat(&[&[-1.0, a], &[0.0, -1.0]]);
        let a2 = mat(&[&[-1.0, 0.0], &[a, -1.0]]);
        let mut p = Problem::new();
        let pm = p.symmetric("P", 2);
        p.negative_definite("vertex 1", &(&pm * &a1).he()).unwrap();
        p.negative_definite("vertex 2", &(&pm * &a2).he()).unwrap();
        p.positive_definite("P ≻ 0", &pm).unwrap();
        let r = p.solve(&Settings::default());
        assert_eq!(r.is_ok(), feasible, "a = {a}: {r:?}");
    }
}

#[test]
fn check_reports_eigenvalues_of_hand_points() {
    // At P = diag(1, 2), A = diag(−1, 1): AᵀP + PA = diag(−2, 4), λmax = 4 (fails);
    // P ≻ 0 holds with λmin = 1.
    let a = mat(&[&[-1.0, 0.0], &[0.0, 1.0]]);
    let mut p = Problem::new();
    let pm = p.symmetric("P", 2);
    p.negative_definite("Lyapunov", &(&pm * &a).he()).unwrap();
    p.positive_definite("P ≻ 0", &pm).unwrap();
    let x = [1.0, 0.0, 2.0]; // P₁₁, P₁₂, P₂₂
    let cert = p.check(&x, 1e-7).unwrap();
    assert_eq!(cert[0].name, "Lyapunov");
    assert!((cert[0].value - 4.0).abs() < 1e-14 && !cert[0].holds);
    assert!((cert[1].value - 1.0).abs() < 1e-14 && cert[1].holds);
    assert_eq!(cert[0].requirement(), "λmax < 0");
    assert!(p.check(&x[..2], 1e-7).is_err());
}

#[test]
fn polytopic_bounded_real_at_book_size_is_certified_and_bounds_dc_gains() {
    // Four stable vertices, n = 8: a common-P bound γ* must exceed every
    // vertex's DC gain σmax(D − C A⁻¹ B) (a lower bound of its H∞ norm).
    use faer::linalg::solvers::Solve;
    let mut rng = StdRng::seed_from_u64(8);
    let (n, m, q) = (8, 2, 2);
    let mut lmi = Problem::new();
    let pm = lmi.symmetric("P", n);
    let gamma = lmi.scalar("γ");
    let mut dc_gain: f64 = 0.0;
    for v in 0..4 {
        let a = &random(&mut rng, n, n) - faer::Scale(3.5) * Mat::<f64>::identity(n, n);
        assert!(spectral_abscissa(&a) < 0.0);
        let b = random(&mut rng, n, m);
        let c = random(&mut rng, q, n);
        let d = faer::Scale(0.1) * random(&mut rng, q, m);
        let g0 = &d - &c * a.partial_piv_lu().solve(&b);
        dc_gain = dc_gain.max(g0.singular_values().unwrap()[0]);
        let brl = block![
            [(&pm * &a).he(), &pm * &b, c.transpose().to_owned()],
            [
                Star,
                -gamma.times(&Mat::identity(m, m)),
                d.transpose().to_owned()
            ],
            [Star, Star, -gamma.times(&Mat::identity(q, q))],
        ];
        lmi.negative_definite(&format!("vertex {} bounded-real", v + 1), &brl)
            .unwrap();
    }
    lmi.positive_definite("P ≻ 0", &pm).unwrap();
    lmi.minimise(&gamma).unwrap();
    let sol = lmi.solve(&Settings::default()).unwrap();
    let g = sol.scalar(&gamma).unwrap();
    assert!(sol.certificate().holds());
    assert!(
        g >= dc_gain * (1.0 - 1e-9),
        "γ* = {g} below the DC gain {dc_gain}"
    );
    assert_eq!(sol.certificate().entries.len(), 5);
}
