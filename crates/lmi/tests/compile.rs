//! The SDPA data produced by `compile` reproduce the constraint expressions:
//! at a random SDP point `y`, every slack block `Σ yᵢFᵢ − F₀` equals
//! `σ F(x) − εI` (or `σ F(x) + tI` in feasibility mode) evaluated directly at
//! `x = x₀ + N z`, and `x` satisfies the equalities.

mod common;

use common::{max_diff, random, slack_block};
use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Relation, Settings, Star};
use rand::{rngs::StdRng, Rng, SeedableRng};

/// An LMI problem exercising every expression form (shapes like docs/theory/ch3.md#thm-3-2).
fn rich_problem(
    rng: &mut StdRng,
    with_objective: bool,
    with_equalities: bool,
) -> (Problem, Vec<Expr>) {
    let n = 4;
    let a = random(rng, n, n);
    let b = random(rng, n, 2);
    let e = random(rng, 2, n);
    let mut p = Problem::new();
    let (q, qs) = p.block_diagonal("Q", &[2, 2]);
    let pm = p.symmetric("P", n);
    let d1 = p.full("D1", 2, 2);
    let d2 = p.full("D2", 2, 2);
    let d = block![[&qs[0], &d1], [&qs[0], &d2]];
    let l = p.full("L̂", 2, 1);
    let phi = p.scalar("φ");
    let g2 = p.scalar("γ²");
    let t = p.symmetric_pattern("T", 3, |i, j| i == j || j == i + 1);
    let i2 = Mat::<f64>::identity(2, 2);
    let theta = block![
        [-&q, &pm - d.transpose(), Expr::zeros(n, 2)],
        [
            Star,
            (&d * &a).he() + 0.3 * &q,
            &d * &b + phi.times(&e.transpose().to_owned())
        ],
        [
            Star,
            Star,
            -g2.times(&i2) + Expr::constant(&Mat::from_fn(2, 2, |_, _| 0.1))
        ],
    ];
    p.negative_definite("Θ", &theta).unwrap();
    p.positive_definite("Q ≻ 0", &q).unwrap();
    p.negative_semidefinite("T ⪯ 0", &(&t - Expr::identity(3)))
        .unwrap();
    p.positive_semidefinite("kron", &t.kron_left(&i2)).unwrap();
    p.constrain("φ > 0", &phi, Relation::PositiveDefinite)
        .unwrap();
    p.greater_equal(
        "L̂ ≥ −1",
        &l,
        &Expr::constant(&Mat::from_fn(2, 1, |_, _| -1.0)),
    )
    .unwrap();
    p.negative_definite("L̂ in LMI", &block![[-Expr::identity(2), &l], [Star, -&phi]])
        .unwrap();
    if with_equalities {
        // Structural equality C·P = M·C with a free M, and a scalar relation.
        let c = random(rng, 1, n);
        let m = p.scalar("M");
        p.equal("C P = M C", &(&c * &pm), &m.times(&c)).unwrap();
        p.equal("φ = 2 γ² − 1", &phi, &(2.0 * &g2 - Expr::scalar(1.0)))
            .unwrap();
        p.positive_definite("M ≻ 0", &m).unwrap();
    }
    if with_objective {
        p.minimise(&(&g2 + 0.5 * pm.trace())).unwrap();
    }
    let exprs = vec![theta];
    (p, exprs)
}

fn check_compiled(p: &Problem, settings: &Settings, rng: &mut StdRng) {
    let compiled = p.compile(settings).unwrap();
    let sdp = compiled.sdp();
    for _ in 0..5 {
        let y: Vec<f64> = (0..sdp.num_vars())
            .map(|_| rng.gen_range(-1.0..1.0))
            .collect();
        let x = compiled.decision_vector(&y);
        let t = compiled.margin_index().map(|k| y[k]);
        for (ci, (name, rel)) in p.constraint_names().enumerate() {
            let f = p_constraint_value(p, ci, &x);
            match compiled.placement(ci) {
                None => {
                    assert_eq!(rel, Relation::Zero);
                    assert!(
                        f.norm_max() < 1e-10,
                        "equality '{name}' violated: {}",
                        f.norm_max()
                    );
                }
                Some(pl) => {
                    let size = sdp.blocks()[pl.block].size();
                    let s = slack_block(sdp, &y, pl.block, size);
                    let sigma = if matches!(
                        rel,
                        Relation::NegativeDefinite | Relation::NegativeSemidefinite
                    ) {
                        -1.0
                    } else {
                        1.0
                    };
                    let eps = compiled.shift(ci);
                    let shift = match (t, rel.is_strict()) {
                        (Some(t), true) => t,
                        _ => -eps,
                    };
                    if rel.is_lmi() && f.nrows() > 1 {
                        let expect = faer::Scale(sigma) * &f
                            + faer::Scale(shift) * Mat::<f64>::identity(f.nrows(), f.nrows());
                        assert!(max_diff(&s, &expect) < 1e-12, "constraint '{name}'");
                    } else {
                        for i in 0..f.nrows() {
                            for j in 0..f.ncols() {
                                let d = pl.offset + i * f.ncols() + j;
                                let expect =
                                    sigma * f[(i, j)] + if rel.is_lmi() { shift } else { 0.0 };
                                assert!(
                                    (s[(d, d)] - expect).abs() < 1e-12,
                                    "constraint '{name}' entry ({i}, {j})"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Direct evaluation of the stored constraint expression (no SDP data involved).
fn p_constraint_value(p: &Problem, ci: usize, x: &[f64]) -> Mat<f64> {
    p.constraint_value(ci, x).unwrap()
}

#[test]
fn assembled_slack_equals_direct_evaluation_with_objective() {
    let mut rng = StdRng::seed_from_u64(1);
    let (p, _) = rich_problem(&mut rng, true, false);
    check_compiled(&p, &Settings::default(), &mut rng);
}

#[test]
fn assembled_slack_equals_direct_evaluation_in_feasibility_mode() {
    let mut rng = StdRng::seed_from_u64(2);
    let (p, _) = rich_problem(&mut rng, false, false);
    let compiled = p.compile(&Settings::default()).unwrap();
    assert!(compiled.margin_index().is_some());
    check_compiled(&p, &Settings::default(), &mut rng);
}

#[test]
fn assembled_slack_equals_direct_evaluation_after_equality_elimination() {
    let mut rng = StdRng::seed_from_u64(3);
    let (p, _) = rich_problem(&mut rng, true, true);
    let compiled = p.compile(&Settings::default()).unwrap();
    // C P = M C removes 4 − 1 = 3 directions (4 equations, M free adds one
    // back: rank 4 over the 10 + 1 scalars of P, M), φ = 2γ² − 1 one more.
    assert_eq!(compiled.sdp().num_vars(), p.num_scalars() - 4 - 1);
    check_compiled(&p, &Settings::default(), &mut rng);
}

#[test]
fn margin_is_applied_to_strict_constraints_only() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    let g = p.scalar("γ");
    p.negative_definite("strict", &(&x - g.times(&Mat::identity(2, 2))))
        .unwrap();
    p.positive_semidefinite("nonstrict", &x).unwrap();
    p.minimise(&g).unwrap();
    let s = Settings {
        strict_margin: 1e-3,
        ..Settings::default()
    };
    let c = p.compile(&s).unwrap();
    assert_eq!(c.shift(0), 1e-3);
    assert_eq!(c.shift(1), 0.0);
    // F₀ of the strict block is +εI (F = X − γI, σ = −1, C = 0).
    let f0 = c.sdp().f0().block(c.placement(0).unwrap().block).unwrap();
    assert_eq!(f0.entries, vec![(0, 0, 1e-3), (1, 1, 1e-3)]);
    // Objective: minimise γ.
    assert_eq!(c.sdp().c().iter().filter(|v| **v != 0.0).count(), 1);
}

#[test]
fn one_by_one_and_entrywise_inequalities_share_a_diagonal_block() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 3);
    let a = p.scalar("a");
    let v = p.full("v", 2, 2);
    p.positive_definite("X", &x).unwrap();
    p.positive_definite("a > 0", &a).unwrap();
    p.greater_equal("v ≥ 0", &v, &Expr::zeros(2, 2)).unwrap();
    let c = p.compile(&Settings::default()).unwrap();
    let blocks = c.sdp().blocks();
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0], lpvev_sdp::Block::Psd(3));
    // a, v (4 entries), and the feasibility floor on t.
    assert_eq!(blocks[1], lpvev_sdp::Block::Diagonal(1 + 4 + 1));
}
