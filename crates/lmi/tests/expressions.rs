//! Expression algebra against dense linear algebra on the variables' values.

mod common;

use common::{max_diff, random};
use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Star, Zero};
use rand::{rngs::StdRng, Rng, SeedableRng};

fn random_x(rng: &mut StdRng, p: &Problem) -> Vec<f64> {
    (0..p.num_scalars())
        .map(|_| rng.gen_range(-2.0..2.0))
        .collect()
}

#[test]
fn symmetric_variable_is_symmetric_with_triangle_parametrisation() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 4);
    assert_eq!(p.num_scalars(), 10);
    let xs: Vec<f64> = (0..10).map(|k| k as f64 + 1.0).collect();
    let v = x.evaluate(&xs).unwrap();
    // Upper triangle row by row: (0,0)=1, (0,1)=2, (0,2)=3, (0,3)=4, (1,1)=5, …
    assert_eq!(v[(0, 1)], 2.0);
    assert_eq!(v[(1, 0)], 2.0);
    assert_eq!(v[(1, 1)], 5.0);
    assert_eq!(v[(3, 3)], 10.0);
    assert_eq!(max_diff(&v, &v.transpose().to_owned()), 0.0);
}

#[test]
fn products_transposes_and_he_match_dense_algebra() {
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..20 {
        let mut p = Problem::new();
        let x = p.symmetric("X", 3);
        let y = p.full("Y", 3, 2);
        let g = p.scalar("γ");
        let a = random(&mut rng, 4, 3);
        let b = random(&mut rng, 3, 5);
        let c = random(&mut rng, 2, 4);
        let xs = random_x(&mut rng, &p);
        let xv = x.evaluate(&xs).unwrap();
        let yv = y.evaluate(&xs).unwrap();
        let gv = g.evaluate(&xs).unwrap()[(0, 0)];

        let axb = x.sandwich(&a, &b).evaluate(&xs).unwrap();
        assert!(max_diff(&axb, &(&a * &xv * &b)) < 1e-13);

        let op = (&a * &x) * &b;
        assert!(max_diff(&op.evaluate(&xs).unwrap(), &(&a * &xv * &b)) < 1e-13);

        let s = random(&mut rng, 3, 3);
        let he = (&x * &s.transpose().to_owned()).transpose().he();
        let ax = &s * &xv;
        assert!(max_diff(&he.evaluate(&xs).unwrap(), &(&ax + ax.transpose())) < 1e-13);

        // γ·M − 2.5·Y·C: scalar variable times constant, scaling, subtraction.
        let m34 = random(&mut rng, 3, 4);
        let e = g.times(&m34) - 2.5 * (&y * &c);
        let expect = faer::Scale(gv) * &m34 - faer::Scale(2.5) * (&yv * &c);
        assert!(max_diff(&e.evaluate(&xs).unwrap(), &expect) < 1e-13);

        // MATLAB rule: 1×1 expression times a matrix is a scalar multiple.
        let e2 = &g * &c;
        assert!(max_diff(&e2.evaluate(&xs).unwrap(), &(faer::Scale(gv) * &c)) < 1e-14);

        // Congruence and trace.
        let cong = x.congruence(&b).evaluate(&xs).unwrap();
        assert!(max_diff(&cong, &(b.transpose() * &xv * &b)) < 1e-13);
        let tr = x.trace().evaluate(&xs).unwrap()[(0, 0)];
        assert!((tr - (xv[(0, 0)] + xv[(1, 1)] + xv[(2, 2)])).abs() < 1e-14);

        // Product with a constant expression on either side.
        let ce = Expr::constant(&a);
        let prod = ce.mul(&x).evaluate(&xs).unwrap();
        assert!(max_diff(&prod, &(&a * &xv)) < 1e-13);
    }
}

#[test]
fn kronecker_products_match_definition() {
    let mut rng = StdRng::seed_from_u64(5);
    let mut p = Problem::new();
    let x = p.full("X", 2, 3);
    let xs = random_x(&mut rng, &p);
    let xv = x.evaluate(&xs).unwrap();
    let a = random(&mut rng, 3, 2);
    let left = x.kron_left(&a).evaluate(&xs).unwrap();
    let right = x.kron_right(&a).evaluate(&xs).unwrap();
    assert_eq!((left.nrows(), left.ncols()), (6, 6));
    for i in 0..6 {
        for j in 0..6 {
            let l = a[(i / 2, j / 3)] * xv[(i % 2, j % 3)];
            let r = xv[(i / 3, j / 2)] * a[(i % 3, j % 2)];
            assert!((left[(i, j)] - l).abs() < 1e-14);
            assert!((right[(i, j)] - r).abs() < 1e-14);
        }
    }
}

#[test]
fn star_completion_fills_transposes_of_mirrored_blocks() {
    let mut rng = StdRng::seed_from_u64(3);
    let mut p = Problem::new();
    let x = p.symmetric("X", 2);
    let y = p.full("Y", 2, 3);
    let z = p.symmetric("Z", 3);
    let w = p.full("W", 2, 1);
    let m = block![
        [&x, &y, &w],
        [Star, &z, Zero],
        [Star, Star, -Expr::identity(1)]
    ];
    assert_eq!(m.shape().unwrap(), (6, 6));
    let xs = random_x(&mut rng, &p);
    let v = m.evaluate(&xs).unwrap();
    assert_eq!(max_diff(&v, &v.transpose().to_owned()), 0.0);
    let yv = y.evaluate(&xs).unwrap();
    let wv = w.evaluate(&xs).unwrap();
    for i in 0..2 {
        for j in 0..3 {
            assert_eq!(v[(2 + j, i)], yv[(i, j)]);
            assert_eq!(v[(i, 2 + j)], yv[(i, j)]);
        }
        assert_eq!(v[(5, i)], wv[(i, 0)]);
    }
    for j in 0..3 {
        assert_eq!(v[(2 + j, 5)], 0.0);
    }
    assert_eq!(v[(5, 5)], -1.0);
}

#[test]
fn structured_variables_share_their_blocks() {
    // Q = diag(Q₁, Q₂), Dᵢ = [Q₁ D₁ᵢ; Q₁ D₂ᵢ] (docs/theory/ch3.md#thm-3-2).
    let mut p = Problem::new();
    let (q, qs) = p.block_diagonal("Q", &[2, 2]);
    let d1 = p.full("D1", 2, 2);
    let d2 = p.full("D2", 2, 2);
    let d = block![[&qs[0], &d1], [&qs[0], &d2]];
    assert_eq!(p.num_scalars(), 3 + 3 + 4 + 4);
    let xs: Vec<f64> = (0..p.num_scalars()).map(|k| (k + 1) as f64).collect();
    let qv = q.evaluate(&xs).unwrap();
    let dv = d.evaluate(&xs).unwrap();
    let q1 = qs[0].evaluate(&xs).unwrap();
    let q2 = qs[1].evaluate(&xs).unwrap();
    for i in 0..2 {
        for j in 0..2 {
            assert_eq!(qv[(i, j)], q1[(i, j)]);
            assert_eq!(qv[(2 + i, 2 + j)], q2[(i, j)]);
            assert_eq!(qv[(i, 2 + j)], 0.0);
            assert_eq!(dv[(i, j)], q1[(i, j)]);
            assert_eq!(dv[(2 + i, j)], q1[(i, j)]);
        }
    }
    // The same decision scalars (not copies): Q₁'s (0,1) entry is scalar 2.
    assert_eq!(dv[(2, 1)], 2.0);
    assert_eq!(qv[(0, 1)], 2.0);
}

#[test]
fn zero_patterns_and_diagonal_variables() {
    let mut p = Problem::new();
    let t = p.symmetric_pattern("T", 3, |i, j| j <= i + 1); // tridiagonal
    let l = p.full_pattern("L", 2, 3, |i, j| j <= i); // lower trapezoid
    let d = p.diagonal("Δ", 3);
    assert_eq!(p.num_scalars(), 5 + 3 + 3);
    let xs = vec![1.0; p.num_scalars()];
    let tv = t.evaluate(&xs).unwrap();
    assert_eq!(tv[(0, 2)], 0.0);
    assert_eq!(tv[(2, 0)], 0.0);
    assert_eq!(tv[(1, 2)], 1.0);
    let lv = l.evaluate(&xs).unwrap();
    assert_eq!(lv[(0, 1)], 0.0);
    assert_eq!(lv[(1, 1)], 1.0);
    let dv = d.evaluate(&xs).unwrap();
    assert_eq!(dv[(0, 1)], 0.0);
    assert_eq!(dv[(2, 2)], 1.0);
}

#[test]
fn coefficient_matrices_stay_sparse() {
    // A X Aᵀ with a sparse A: each Eᵢⱼ yields aᵢaⱼᵀ + aⱼaᵢᵀ, nothing dense.
    let n = 30;
    let mut p = Problem::new();
    let x = p.symmetric("X", n);
    let a = Mat::from_fn(n, n, |i, j| {
        if i == j {
            2.0
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let e = x.sandwich(&a, &a.transpose().to_owned());
    // Each basis element touches at most (2·2)·2 entries.
    assert!(e.nnz() <= 8 * n * (n + 1) / 2, "nnz = {}", e.nnz());
    assert!(e.nnz() >= n * (n + 1) / 2);
}

#[test]
fn block_rows_can_hold_constants_and_zeros_of_inferred_size() {
    let mut p = Problem::new();
    let x = p.symmetric("X", 3);
    let c = Mat::from_fn(3, 2, |i, j| (i + j) as f64);
    let m = block![[&x, &c], [Star, Zero]];
    let v = m.evaluate(&vec![0.0; p.num_scalars()]).unwrap();
    assert_eq!((v.nrows(), v.ncols()), (5, 5));
    assert_eq!(v[(4, 2)], c[(2, 1)]);
    assert_eq!(v[(4, 4)], 0.0);
}

#[test]
fn vstack_hstack_block_diag() {
    let mut p = Problem::new();
    let a = p.full("A", 1, 2);
    let b = p.full("B", 2, 2);
    let v = Expr::vstack(&[&a, &b]);
    let h = Expr::hstack(&[&b, &b]);
    let d = Expr::block_diag(&[&a, &b]);
    assert_eq!(v.shape().unwrap(), (3, 2));
    assert_eq!(h.shape().unwrap(), (2, 4));
    assert_eq!(d.shape().unwrap(), (3, 4));
}
