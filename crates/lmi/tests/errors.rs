//! Clear errors for malformed problems.

use faer::Mat;
use lpvev_lmi::{block, Expr, LmiError, Problem, Settings, Star};

#[test]
fn dimension_mismatch_names_operation_and_shapes() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 3);
    let y = p.full("Y", 2, 2);
    let e = &x + &y;
    match e.error() {
        Some(LmiError::DimensionMismatch { op, left, right }) => {
            assert!(op.contains('+'));
            assert_eq!(*left, (3, 3));
            assert_eq!(*right, (2, 2));
        }
        other => panic!("expected a dimension mismatch, got {other:?}"),
    }
    let a = Mat::<f64>::zeros(4, 4);
    let msg = x.left_mul(&a).error().map(|e| e.to_string()).unwrap();
    assert!(msg.contains("4×4") && msg.contains("3×3"), "{msg}");
    // The poisoned expression reports at the constraint, which is named.
    let err = p
        .negative_definite("vertex 2 bounded-real", &e)
        .unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("vertex 2 bounded-real") && text.contains("dimension mismatch"),
        "{text}"
    );
}

#[test]
fn non_symmetric_lmi_is_rejected_by_name() {
    let mut p = Problem::new();
    let y = p.full("Y", 2, 2);
    let err = p.negative_definite("Lyapunov", &y).unwrap_err();
    match &err {
        LmiError::NotSymmetric { constraint, .. } => assert_eq!(constraint, "Lyapunov"),
        other => panic!("expected NotSymmetric, got {other:?}"),
    }
    assert!(err.to_string().contains("'Lyapunov' is not symmetric"));
    // A constant asymmetry too.
    let c = Mat::from_fn(2, 2, |i, j| if i < j { 1.0 } else { 0.0 });
    let x = p.symmetric("X", 2);
    assert!(matches!(
        p.positive_definite("X + C", &(&x + &Expr::constant(&c))),
        Err(LmiError::NotSymmetric { variable: None, .. })
    ));
    // He(Y) is fine, and a rounding-level asymmetry is accepted.
    assert!(p.negative_definite("He(Y)", &y.he()).is_ok());
    let tiny = Mat::from_fn(2, 2, |i, j| if i < j { 1.0 + 1e-15 } else { 1.0 });
    assert!(p
        .positive_semidefinite("rounding", &(&x + &Expr::constant(&tiny)))
        .is_ok());
    // Non-square.
    let z = p.full("Z", 2, 3);
    assert!(matches!(
        p.negative_definite("rect", &z),
        Err(LmiError::In { .. })
    ));
}

#[test]
fn empty_problems_are_rejected() {
    let p = Problem::new();
    assert!(matches!(
        p.solve(&Settings::default()),
        Err(LmiError::EmptyProblem(_))
    ));
    let mut q = Problem::new();
    let _x = q.symmetric("X", 2);
    assert!(matches!(
        q.compile(&Settings::default()),
        Err(LmiError::EmptyProblem(_))
    ));
}

#[test]
fn mixing_problems_is_an_error() {
    let mut p = Problem::new();
    let mut q = Problem::new();
    let x = p.symmetric("X", 2);
    let y = q.symmetric("Y", 2);
    assert!(matches!(
        (&x + &y).error(),
        Some(LmiError::ForeignVariables { .. })
    ));
    assert!(matches!(
        q.positive_definite("X in q", &x),
        Err(LmiError::ForeignVariables { .. })
    ));
}

#[test]
fn bilinear_products_are_not_affine() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    let y = p.symmetric("Y", 2);
    assert!(matches!(
        (&x * &y).error(),
        Some(LmiError::NotAffine { .. })
    ));
}

#[test]
fn block_structure_errors() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    let y = p.full("Y", 3, 3);
    // Inconsistent heights in block row 1.
    let bad = block![[&x, &y], [Star, &y]];
    assert!(matches!(bad.error(), Some(LmiError::BlockStructure(_))));
    // Star without an expression in the mirror.
    let bad2 = block![[&x, Star], [Star, &x]];
    assert!(matches!(bad2.error(), Some(LmiError::BlockStructure(_))));
    // Ragged rows.
    let bad3 = Expr::blocks(vec![vec![(&x).into()], vec![(&x).into(), (&x).into()]]);
    assert!(matches!(bad3.error(), Some(LmiError::BlockStructure(_))));
}

#[test]
fn non_finite_constants_are_rejected() {
    let c = Mat::from_fn(2, 2, |i, j| if i == 1 && j == 0 { f64::NAN } else { 0.0 });
    assert!(matches!(
        Expr::constant(&c).error(),
        Some(LmiError::NonFinite { row: 1, col: 0, .. })
    ));
}

#[test]
fn objective_must_be_scalar() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    assert!(matches!(p.minimise(&x), Err(LmiError::BadShape { .. })));
    assert!(p.minimise(&x.trace()).is_ok());
}

#[cfg(not(feature = "clarabel"))]
#[test]
fn clarabel_without_feature_is_a_clear_error() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    p.positive_definite("X ≻ 0", &x).unwrap();
    let err = p
        .solve(&Settings::with_backend(lpvev_lmi::Backend::Clarabel))
        .unwrap_err();
    assert!(matches!(err, LmiError::BackendUnavailable("clarabel")));
    assert!(err.to_string().contains("feature `clarabel`"));
}

#[test]
fn objective_in_unconstrained_variable_is_unbounded() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    let g = p.scalar("γ");
    p.positive_definite("X ≻ 0", &x).unwrap();
    p.minimise(&g).unwrap();
    match p.compile(&Settings::default()) {
        Err(LmiError::Unbounded(msg)) => assert!(msg.contains("γ"), "{msg}"),
        other => panic!("expected unbounded, got {other:?}"),
    }
}
