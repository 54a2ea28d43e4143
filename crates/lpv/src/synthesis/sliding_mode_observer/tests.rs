use super::*;

fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Scalar hand test of docs/theory/ch2.md#checks: `ė = (−1 − l)e + Δu − l v`, `|Δ| ≤ 1`
/// (δ₃ = 1, B₁ = 1, C = D = G = 1, ζ = 0): worst-case gain
/// `√(1 + l²)/(1 + l)`, minimised at `l* = 1` with `γ* = 1/√2`.
fn scalar_problem() -> SmoProblem {
    let v = VertexSystem {
        a: mat(&[&[-1.0]]),
        b: mat(&[&[1.0]]),
        e: mat(&[&[0.0]]),
        c: mat(&[&[1.0]]),
        d: mat(&[&[0.0]]),
        f: mat(&[&[1.0]]),
    };
    let sys = PolytopicSystem::lti(v).unwrap();
    // k ∈ [0, 2] gives δ₃ = 1; ζ = δ₃‖A‖ = 1 would add ΔA, so the test
    // removes it by the reduced form through a zero A-uncertainty below.
    SmoProblem {
        sys,
        weight_error: Some(WeightError::uniform(1, 0.0, 2.0).unwrap()),
        delta1: 0.0,
        g: mat(&[&[1.0]]),
    }
}

#[test]
fn scalar_hand_case_without_a_uncertainty() {
    // With ζ forced to zero (A-part exact) the reduced LMI is the hand case.
    let p = scalar_problem();
    let n = p.sys.nvertices();
    let delta3 = vec![1.0; n];
    let zeta = vec![0.0; n];
    for lambda in [1.0, 0.1, 0.01] {
        // ψ₃ only adds conservatism; its floor is lowered to reach the hand value.
        let o = SmoOptions {
            psi3_min: 1e-8,
            ..SmoOptions::default()
        };
        let s = solve_fixed_lambda(&p, &o, &delta3, &zeta, lambda).unwrap();
        assert!(
            (s.gamma - 0.5f64.sqrt()).abs() < 2e-4,
            "λ = {lambda}: γ = {}",
            s.gamma
        );
        let l = s.l_hat[0][(0, 0)] / s.f[0][(0, 0)];
        assert!((l - 1.0).abs() < 0.05, "λ = {lambda}: L = {l}");
        // Independent check of the returned gain: the hand formula.
        let worst = (1.0 + l * l).sqrt() / (1.0 + l);
        assert!(worst <= s.gamma * (1.0 + 1e-6));
    }
}

/// The random data of the Theorem 2.3 congruence test (n = 2, nν = 2,
/// nz = 1).
struct Thm23Data {
    a: Mat<f64>,
    p: Mat<f64>,
    f: Mat<f64>,
    /// `E_sᵀ = λ F`.
    es: Mat<f64>,
    b1bar: Mat<f64>,
    b1t: Mat<f64>,
    g: Mat<f64>,
    psi1: f64,
    psi2: f64,
    psi3: f64,
    psi5: f64,
    d3: f64,
    zeta: f64,
    mu: f64,
}

impl Thm23Data {
    fn new() -> Self {
        let f = mat(&[&[1.1, -0.2], &[0.5, 0.9]]);
        let lambda = 0.37;
        let (psi1, psi2, psi3, psi5, d3, zeta, mu) = (0.8, 1.7, 0.01, 0.6, 0.1, 0.9, 0.5);
        Thm23Data {
            a: mat(&[&[-1.3, 0.4], &[0.7, -2.1]]),
            p: mat(&[&[2.0, 0.3], &[0.3, 1.5]]),
            es: (f.transpose().to_owned()) * faer::Scale(lambda),
            f,
            b1bar: mat(&[&[0.0, -0.4], &[0.0, 0.8]]),
            b1t: mat(&[&[0.6, 0.0], &[1.4, 0.0]]),
            g: mat(&[&[1.0, 0.0]]),
            psi1,
            psi2,
            psi3,
            psi5,
            d3,
            zeta,
            mu,
        }
    }
}

fn zeros(r: usize, c: usize) -> Mat<f64> {
    Mat::<f64>::zeros(r, c)
}

fn he(m: &Mat<f64>) -> Mat<f64> {
    m + m.transpose()
}

/// The block matrix with block rows of heights `rows` and block columns of
/// widths `cols`.
fn assemble_blocks(b: &[Vec<Mat<f64>>], rows: &[usize], cols: &[usize]) -> Mat<f64> {
    let offsets = |sz: &[usize]| -> Vec<usize> {
        sz.iter()
            .scan(0, |s, &k| {
                let o = *s;
                *s += k;
                Some(o)
            })
            .collect()
    };
    let (roff, coff) = (offsets(rows), offsets(cols));
    let (nr, nc) = (rows.iter().sum(), cols.iter().sum());
    Mat::from_fn(nr, nc, |r, c| {
        let bi = roff.iter().rposition(|&o| o <= r).unwrap();
        let bj = coff.iter().rposition(|&o| o <= c).unwrap();
        b[bi][bj][(r - roff[bi], c - coff[bj])]
    })
}

/// The blocks of `Ψ` (Theorem 2.3), 7 × 7 with sizes (2, 2, 2, 1, 2, 2, 2).
fn thm23_psi_blocks(d: &Thm23Data) -> Vec<Vec<Mat<f64>>> {
    let Thm23Data {
        a,
        p,
        f,
        es,
        b1bar,
        b1t,
        g,
        psi1,
        psi2,
        psi3,
        psi5,
        d3,
        zeta,
        mu,
    } = d;
    let (psi1, psi2, psi3, psi5, d3, zeta, mu) = (*psi1, *psi2, *psi3, *psi5, *d3, *zeta, *mu);
    let i2 = Mat::<f64>::identity(2, 2);
    let z = zeros;
    let l2 = he(&(f * a)) + faer::Scale(psi2 * zeta * zeta + psi3) * &i2;
    let l3 = p - f + a.transpose() * es;
    vec![
        vec![
            l2.clone(),
            l3.clone(),
            f * b1bar,
            g.transpose().to_owned(),
            p.clone(),
            faer::Scale(d3) * f,
            z(2, 2),
        ],
        vec![
            l3.transpose().to_owned(),
            -he(es),
            es.transpose() * b1bar,
            z(2, 1),
            z(2, 2),
            faer::Scale(d3) * es.transpose(),
            z(2, 2),
        ],
        vec![
            (f * b1bar).transpose().to_owned(),
            (es.transpose() * b1bar).transpose().to_owned(),
            faer::Scale(-mu) * Mat::<f64>::identity(2, 2),
            z(2, 1),
            z(2, 2),
            z(2, 2),
            faer::Scale(psi5) * b1t.transpose(),
        ],
        vec![
            g.clone(),
            z(1, 2),
            z(1, 2),
            faer::Scale(-1.0) * Mat::<f64>::identity(1, 1),
            z(1, 2),
            z(1, 2),
            z(1, 2),
        ],
        vec![
            p.clone(),
            z(2, 2),
            z(2, 2),
            z(2, 1),
            faer::Scale(-psi1) * &i2,
            z(2, 2),
            z(2, 2),
        ],
        vec![
            faer::Scale(d3) * f.transpose(),
            faer::Scale(d3) * es,
            z(2, 2),
            z(2, 1),
            z(2, 2),
            faer::Scale(-psi5) * &i2,
            z(2, 2),
        ],
        vec![
            z(2, 2),
            z(2, 2),
            faer::Scale(psi5) * b1t,
            z(2, 1),
            z(2, 2),
            z(2, 2),
            faer::Scale(-psi5) * &i2,
        ],
    ]
}

/// The blocks of the congruence `Φ`: rows (n, nν, nz, n, n, n), columns as
/// `Ψ` (`L = 0` without loss of generality for the algebra).
fn thm23_phi_blocks(d: &Thm23Data) -> Vec<Vec<Mat<f64>>> {
    let (abar, b1bar, d3) = (&d.a, &d.b1bar, d.d3);
    let i2 = Mat::<f64>::identity(2, 2);
    let z = zeros;
    vec![
        vec![
            i2.clone(),
            abar.transpose().to_owned(),
            z(2, 2),
            z(2, 1),
            z(2, 2),
            z(2, 2),
            z(2, 2),
        ],
        vec![
            z(2, 2),
            b1bar.transpose().to_owned(),
            Mat::identity(2, 2),
            z(2, 1),
            z(2, 2),
            z(2, 2),
            z(2, 2),
        ],
        vec![
            z(1, 2),
            z(1, 2),
            z(1, 2),
            Mat::identity(1, 1),
            z(1, 2),
            z(1, 2),
            z(1, 2),
        ],
        vec![
            z(2, 2),
            z(2, 2),
            z(2, 2),
            z(2, 1),
            i2.clone(),
            z(2, 2),
            z(2, 2),
        ],
        vec![
            z(2, 2),
            faer::Scale(d3) * &i2,
            z(2, 2),
            z(2, 1),
            z(2, 2),
            i2.clone(),
            z(2, 2),
        ],
        vec![
            z(2, 2),
            z(2, 2),
            z(2, 2),
            z(2, 1),
            z(2, 2),
            z(2, 2),
            i2.clone(),
        ],
    ]
}

/// The blocks of (2.25) with `Λ₁ = He(PA) + ψ₂ζ² + ψ₃`, `P B̄₁`, `Gᵀ`, `P`,
/// `PΔ₃`.
fn thm22_blocks(d: &Thm23Data) -> Vec<Vec<Mat<f64>>> {
    let (p, a, b1bar, b1t, g) = (&d.p, &d.a, &d.b1bar, &d.b1t, &d.g);
    let (psi1, psi2, psi3, psi5, d3, zeta, mu) =
        (d.psi1, d.psi2, d.psi3, d.psi5, d.d3, d.zeta, d.mu);
    let i2 = Mat::<f64>::identity(2, 2);
    let z = zeros;
    let l1 = he(&(p * a)) + faer::Scale(psi2 * zeta * zeta + psi3) * &i2;
    vec![
        vec![
            l1,
            p * b1bar,
            g.transpose().to_owned(),
            p.clone(),
            faer::Scale(d3) * p,
            z(2, 2),
        ],
        vec![
            (p * b1bar).transpose().to_owned(),
            faer::Scale(-mu) * Mat::<f64>::identity(2, 2),
            z(2, 1),
            z(2, 2),
            z(2, 2),
            faer::Scale(psi5) * b1t.transpose(),
        ],
        vec![
            g.clone(),
            z(1, 2),
            faer::Scale(-1.0) * Mat::<f64>::identity(1, 1),
            z(1, 2),
            z(1, 2),
            z(1, 2),
        ],
        vec![
            p.clone(),
            z(2, 2),
            z(2, 1),
            faer::Scale(-psi1) * &i2,
            z(2, 2),
            z(2, 2),
        ],
        vec![
            faer::Scale(d3) * p,
            z(2, 2),
            z(2, 1),
            z(2, 2),
            faer::Scale(-psi5) * &i2,
            z(2, 2),
        ],
        vec![
            z(2, 2),
            faer::Scale(psi5) * b1t,
            z(2, 1),
            z(2, 2),
            z(2, 2),
            faer::Scale(-psi5) * &i2,
        ],
    ]
}

#[test]
fn thm23_congruence_reproduces_thm22() {
    // docs/theory/ch2.md#checks: Φ Ψ Φᵀ = (2.25) for random data (pure algebra, n = 2,
    // nν = 2, nz = 1), which pins every block position of Thm 2.3.
    let d = Thm23Data::new();
    let sizes = [2usize, 2, 2, 1, 2, 2, 2];
    let rs = [2usize, 2, 1, 2, 2, 2];
    let psi_m = assemble_blocks(&thm23_psi_blocks(&d), &sizes, &sizes);
    let phi = assemble_blocks(&thm23_phi_blocks(&d), &rs, &sizes);
    let lhs = &phi * &psi_m * phi.transpose();
    let want = assemble_blocks(&thm22_blocks(&d), &rs, &rs);
    assert!(
        (&lhs - &want).norm_max() < 1e-12,
        "{}",
        (&lhs - &want).norm_max()
    );
}

#[test]
fn switching_terms_cancel_as_in_the_proof() {
    // docs/theory/ch2.md#switching, identities with v = 0 (e_y = C e): −2φ₁ᵀPe = −c₁ and
    // −2φ₂ᵀPe = −c₂ x̂ᵀx̂, checked on a real design.
    let params = BicycleParams::egv();
    let sys = egv_polytope(&params, 1.0, 10.0).unwrap();
    let problem = SmoProblem {
        sys,
        weight_error: Some(WeightError::uniform(4, 0.9, 1.1).unwrap()),
        delta1: 5922.0,
        g: mat(&[&[1.0, 0.0]]),
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.03),
        grid_points: 11,
        ..SmoOptions::default()
    };
    let d = sliding_mode_observer(&problem, &options).unwrap();
    let alpha = [0.1, 0.2, 0.3, 0.4];
    let xh = [0.03, -0.2];
    let obs = SlidingModeObserver::new(&d, Switching::Off, &xh).unwrap();
    let e = [0.011, -0.004];
    let ey = [e[1]]; // C = [0 1]
    let (phi1, phi2) = obs.switching_terms(&alpha, &ey).unwrap();
    let pe = [
        d.p[(0, 0)] * e[0] + d.p[(0, 1)] * e[1],
        d.p[(1, 0)] * e[0] + d.p[(1, 1)] * e[1],
    ];
    let dot = |a: &[f64]| a[0] * pe[0] + a[1] * pe[1];
    let c1 = d.c1(&alpha);
    let c2 = d.c2(&alpha) * (xh[0] * xh[0] + xh[1] * xh[1]);
    assert!(
        (-2.0 * dot(&phi1) + c1).abs() < 1e-9 * c1,
        "{} vs {c1}",
        2.0 * dot(&phi1)
    );
    assert!((-2.0 * dot(&phi2) + c2).abs() < 1e-9 * c2.max(1e-300));
    assert!(obs
        .switching_terms(&alpha, &[0.0])
        .unwrap()
        .0
        .iter()
        .all(|&v| v == 0.0));
}

#[test]
fn implicit_step_is_euler_without_switching() {
    // With κ = 0 the step is x̂ + h(A x̂ + B₁u + L e_y), computed by hand.
    let params = BicycleParams::egv();
    let sys = egv_polytope(&params, 1.0, 10.0).unwrap();
    let problem = SmoProblem {
        sys,
        weight_error: None,
        delta1: 0.0,
        g: mat(&[&[1.0, 0.0]]),
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.1),
        decay_rate: 1.0,
        grid_points: 11,
        ..SmoOptions::default()
    };
    let d = sliding_mode_observer(&problem, &options).unwrap();
    let alpha = [0.25, 0.25, 0.25, 0.25];
    let x0 = [0.02, 0.1];
    let mut obs = SlidingModeObserver::new(&d, Switching::Off, &x0).unwrap();
    let (h, u, y) = (1e-3, 0.05, 0.13);
    obs.step(h, &alpha, &[u], &[y]).unwrap();
    let sysv = d.problem.sys.at_weights(&alpha).unwrap();
    let l = d.gain(&alpha).unwrap();
    let ey = y - x0[1];
    for i in 0..2 {
        let fi =
            sysv.a[(i, 0)] * x0[0] + sysv.a[(i, 1)] * x0[1] + sysv.b[(i, 0)] * u + l[(i, 0)] * ey;
        assert!((obs.state()[i] - (x0[i] + h * fi)).abs() < 1e-14);
    }
    // Bad data is an error and leaves the state alone.
    let before = obs.state();
    assert!(obs.step(h, &alpha, &[f64::NAN], &[y]).is_err());
    assert!(obs.step(h, &[0.5, 0.5], &[u], &[y]).is_err());
    assert_eq!(obs.state(), before);
}

#[test]
fn bad_inputs_are_named() {
    let mut p = scalar_problem();
    p.delta1 = -1.0;
    let err = sliding_mode_observer(&p, &SmoOptions::default()).unwrap_err();
    assert!(err.to_string().contains("delta1"), "{err}");
    let p = scalar_problem();
    let o = SmoOptions {
        lambda: LambdaSearch::Fixed(-0.1),
        ..SmoOptions::default()
    };
    let err = sliding_mode_observer(&p, &o).unwrap_err();
    assert!(err.to_string().contains("lambda"), "{err}");
}

#[test]
fn dead_zone_step_stops_on_the_boundary() {
    // With hκ ≫ 1 the implicit step alone would put e_y⁺ ≈ 0; the dead zone
    // switches the injection off at ‖e_y‖ = ε_y, so the step must end on
    // the boundary, on the same side, with x̂ moved along P⁻¹Cᵀ only.
    let params = BicycleParams::egv();
    let sys = egv_polytope(&params, 1.0, 10.0).unwrap();
    let problem = SmoProblem {
        sys,
        weight_error: Some(WeightError::uniform(4, 0.9, 1.1).unwrap()),
        delta1: 5922.0,
        g: mat(&[&[1.0, 0.0]]),
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.03),
        grid_points: 11,
        ..SmoOptions::default()
    };
    let d = sliding_mode_observer(&problem, &options).unwrap();
    let alpha = [0.1, 0.2, 0.3, 0.4];
    let x0 = [0.03, -0.2];
    let (h, u, eps) = (1e-3, 0.02, 0.01);
    let mut free = SlidingModeObserver::new(&d, Switching::Off, &x0).unwrap();
    let mut dz = SlidingModeObserver::new(&d, Switching::DeadZone { eps_y: eps }, &x0).unwrap();
    let mut bl =
        SlidingModeObserver::new(&d, Switching::BoundaryLayer { eps_y: eps }, &x0).unwrap();
    for y in [-0.2 + 0.05, -0.2 - 0.08] {
        let xf = {
            let mut o = free.clone();
            o.step(h, &alpha, &[u], &[y]).unwrap();
            o.state()
        };
        let mut o = dz.clone();
        let info = o.step(h, &alpha, &[u], &[y]).unwrap();
        assert!(info.kappa * h > 100.0, "hκ = {}", info.kappa * h);
        let e_free = y - xf[1];
        let e = y - o.state()[1];
        assert!((e.abs() - eps).abs() < 1e-12, "e_y⁺ = {e}");
        assert_eq!(e.signum(), e_free.signum());
        // The move from the free step is along W = P⁻¹Cᵀ.
        let w = [
            -d.p[(0, 1)] / (d.p[(0, 0)] * d.p[(1, 1)] - d.p[(0, 1)] * d.p[(1, 0)]),
            d.p[(0, 0)] / (d.p[(0, 0)] * d.p[(1, 1)] - d.p[(0, 1)] * d.p[(1, 0)]),
        ];
        let dx = [o.state()[0] - xf[0], o.state()[1] - xf[1]];
        assert!((dx[0] * w[1] - dx[1] * w[0]).abs() < 1e-12 * (w[0].abs() + w[1].abs()));
        // The continuous boundary-layer form keeps driving e_y towards 0.
        let mut b = bl.clone();
        b.step(h, &alpha, &[u], &[y]).unwrap();
        assert!((y - b.state()[1]).abs() < 0.1 * eps);
    }
    // Inside the dead zone the step is the one without injection.
    let y = -0.2 + 0.005;
    free.step(h, &alpha, &[u], &[y]).unwrap();
    dz.step(h, &alpha, &[u], &[y]).unwrap();
    bl.step(h, &alpha, &[u], &[y]).unwrap();
    assert_eq!(dz.state(), free.state());
}
