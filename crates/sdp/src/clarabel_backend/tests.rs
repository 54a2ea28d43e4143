//! Unit tests of the parent module.

use super::*;

#[test]
#[allow(clippy::needless_range_loop)] // indices as in the formulas
fn svec_inner_product_is_trace() {
    // svec(X)ᵀ svec(Y) = tr(XY) for the layout used to build A and b.
    let layout = Layout::new(&[Block::Diagonal(2), Block::Psd(3)]);
    let x = [[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]];
    let y = [[7.0, -1.0, 0.5], [-1.0, 2.0, 1.5], [0.5, 1.5, -3.0]];
    let svec = |m: &[[f64; 3]; 3]| {
        let mut v = vec![0.0; layout.len];
        for col in 0..3 {
            for row in 0..=col {
                let (r, s) = layout.index(1, row, col);
                v[r] = s * m[row][col];
            }
        }
        v
    };
    let trace: f64 = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| x[i][j] * y[j][i])
        .sum();
    assert!((dot(&svec(&x), &svec(&y)) - trace).abs() < 1e-12);
    let back = layout.unpack(&svec(&x));
    for i in 0..3 {
        for j in 0..3 {
            assert!((back[1].get(i, j) - x[i][j]).abs() < 1e-12);
        }
    }
}

#[test]
fn tiny_lp_and_sdp() {
    // min x₁ + x₂  s.t.  [x₁ 1; 1 x₂] ⪰ 0, x₁ ≥ 0: optimum 2 at x = (1, 1).
    let mut p = Problem::new(vec![Block::Psd(2), Block::Diagonal(1)], vec![1.0, 1.0]).unwrap();
    p.add_entry(0, 0, 0, 1, -1.0).unwrap();
    p.add_entry(1, 0, 0, 0, 1.0).unwrap();
    p.add_entry(2, 0, 1, 1, 1.0).unwrap();
    p.add_entry(1, 1, 0, 0, 1.0).unwrap();
    let p = p.finish();
    let sol = solve(&p, &Settings::default());
    assert_eq!(sol.status, Status::Optimal);
    assert!((sol.primal_objective - 2.0).abs() < 1e-6);
    assert!((sol.dual_objective - 2.0).abs() < 1e-6);
    assert!((sol.x[0] - 1.0).abs() < 1e-5 && (sol.x[1] - 1.0).abs() < 1e-5);
    assert!(sol.info.primal_residual < 1e-7 && sol.info.dual_residual < 1e-7);
}
