//! Unit tests of the parent module.

use super::*;

/// A design-like observer whose frozen Luenberger part satisfies
/// `P M + Mᵀ P = −2Q ≺ 0` by construction: `M = −P⁻¹Q` with a fast
/// mode (`Q` up to 4·10⁴), `C = [0 1]`, `F = I`, `L̂ = L`, `A = M + L C`.
fn data(switching: Switching<f64>, c1: f64) -> (SlidingModeData<f64, 2, 1, 1, 4>, [[f64; 2]; 2]) {
    let p = [[2.0, 0.3], [0.3, 1.0]];
    let q = [[40.0, 5.0], [5.0, 40_000.0]];
    let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let pinv = [
        [p[1][1] / det, -p[0][1] / det],
        [-p[1][0] / det, p[0][0] / det],
    ];
    let m: [[f64; 2]; 2] = core::array::from_fn(|i| {
        core::array::from_fn(|j| -(pinv[i][0] * q[0][j] + pinv[i][1] * q[1][j]))
    });
    let l = [[-500.0], [2000.0]];
    let c = [[0.0, 1.0]];
    let a: [[f64; 2]; 2] =
        core::array::from_fn(|i| core::array::from_fn(|j| m[i][j] + l[i][0] * c[0][j]));
    (
        SlidingModeData {
            a: [a; 4],
            b1: [[[3.0], [7.0]]; 4],
            f: [[[1.0, 0.0], [0.0, 1.0]]; 4],
            l_hat: [l; 4],
            c,
            p,
            c1: [c1; 4],
            c2: [0.0; 4],
            h: 1e-3,
            switching,
        },
        p,
    )
}

fn p_norm(p: &[[f64; 2]; 2], e: [f64; 2]) -> f64 {
    (e[0] * (p[0][0] * e[0] + p[0][1] * e[1]) + e[1] * (p[1][0] * e[0] + p[1][1] * e[1])).sqrt()
}

#[test]
fn the_exact_step_contracts_the_p_norm_for_every_gain_and_interval() {
    // Truth derived in the module doc: with y = C x_eq, u held and
    // x_eq the model's equilibrium (A x_eq + B₁ u = 0), x_eq is a fixed
    // point and e = x̂ − x_eq obeys e⁺ = (I + hκWC)⁻¹ Φ e, so ‖e‖_P
    // never grows, for any κ ≥ 0 and h > 0.  Euler grows it at 10 ms.
    let alpha = [0.25; 4];
    let u = [0.02];
    for c1 in [0.0, 1e2, 1e6, 1e10] {
        let (d, p) = data(Switching::BoundaryLayer { eps_y: 1e-3 }, c1);
        let a = d.a[0];
        let bu = [d.b1[0][0][0] * u[0], d.b1[0][1][0] * u[0]];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let xe = [
            -(a[1][1] * bu[0] - a[0][1] * bu[1]) / det,
            -(-a[1][0] * bu[0] + a[0][0] * bu[1]) / det,
        ];
        let y = [xe[1]];
        for h in [1e-5, 1e-3, 1e-2, 0.1, 1.0] {
            let mut o = SlidingModeObserver::new(d, [xe[0] + 0.3, xe[1] - 0.2]).unwrap();
            let mut prev = p_norm(&p, [0.3, -0.2]);
            for _ in 0..200 {
                o.step_exact(&alpha, &u, &y, h).unwrap();
                let x = o.state();
                let now = p_norm(&p, [x[0] - xe[0], x[1] - xe[1]]);
                assert!(
                    now <= prev * (1.0 + 1e-12) + 1e-15,
                    "c1 {c1} h {h}: {now} > {prev}"
                );
                prev = now;
            }
        }
        let mut euler =
            SlidingModeObserver::new(SlidingModeData { h: 1e-2, ..d }, [xe[0] + 0.3, xe[1] - 0.2])
                .unwrap();
        let grew = (0..50).any(|_| {
            euler.step(&alpha, &u, &y).is_err() || {
                let x = euler.state();
                p_norm(&p, [x[0] - xe[0], x[1] - xe[1]]) > 1.0
            }
        });
        assert!(
            grew || c1 >= 1e6,
            "Euler at 10 ms should not contract without a large κ (c1 {c1})"
        );
    }
}

#[test]
fn without_switching_the_exact_step_is_the_zoh_luenberger_observer() {
    // Independent truth: the ZOH Luenberger step of crate::observer
    // with the same A, B₁, C and L = F⁻¹L̂ (= L̂ here), and B₂ w
    // entering like a column of B: the same held-input solution.
    let (d, _) = data(Switching::Off, 0.0);
    let b2 = [[[0.5], [-4.0]]; 4];
    let od = crate::observer::ObserverData {
        a: d.a,
        b: core::array::from_fn(|j| [[d.b1[j][0][0], b2[j][0][0]], [d.b1[j][1][0], b2[j][1][0]]]),
        c: [d.c; 4],
        l: d.l_hat,
        form: crate::observer::Form::Euler { h: 1e-3 },
    };
    let mut lo = crate::observer::Observer::new(od, [0.1, 0.2]).unwrap();
    let mut so = SlidingModeObserver::new(d, [0.1, 0.2]).unwrap();
    let alpha = [0.1, 0.2, 0.3, 0.4];
    for (k, h) in [1e-3, 1e-2, 3e-5, 0.02].into_iter().enumerate() {
        let (u, w, y) = (0.01 * k as f64, 2.0 - k as f64, 0.05 * k as f64);
        lo.step_exact(&alpha, &[u, w], &[y], h).unwrap();
        so.step_exact_with_known_input(&alpha, &[u], &[y], h, &b2, &[w])
            .unwrap();
        for i in 0..2 {
            assert!((lo.state()[i] - so.state()[i]).abs() <= 1e-12 * (1.0 + lo.state()[i].abs()));
        }
    }
}

#[test]
fn for_short_intervals_the_exact_step_tends_to_the_euler_form() {
    // Φ = I + hM + O(h²), Ψ = hI + O(h²): the two steps differ by O(h²)
    // (ratio ≈ 4 when h halves), in the dead zone and outside it.
    let (d, _) = data(Switching::DeadZone { eps_y: 1e-4 }, 1e3);
    let alpha = [0.25; 4];
    let mut prev = f64::NAN;
    for h in [1e-6, 5e-7, 2.5e-7] {
        let mut e = SlidingModeObserver::new(SlidingModeData { h, ..d }, [0.1, 0.3]).unwrap();
        let mut x = SlidingModeObserver::new(d, [0.1, 0.3]).unwrap();
        e.step(&alpha, &[0.01], &[0.2]).unwrap();
        x.step_exact(&alpha, &[0.01], &[0.2], h).unwrap();
        let diff = (e.state()[0] - x.state()[0]).abs() + (e.state()[1] - x.state()[1]).abs();
        if prev.is_finite() {
            let ratio = prev / diff;
            assert!((3.0..5.0).contains(&ratio), "h {h}: ratio {ratio}");
        }
        prev = diff;
    }
    let mut x = SlidingModeObserver::new(d, [0.1, 0.3]).unwrap();
    assert_eq!(
        x.step_exact(&alpha, &[0.0], &[0.0], 0.0),
        Err(RtError::InvalidData)
    );
    assert_eq!(*x.state(), [0.1, 0.3]);
}
