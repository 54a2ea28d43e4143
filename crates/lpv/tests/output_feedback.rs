//! Chapter 5, Theorems 5.1/5.2: the change of variables, the controller
//! reconstruction and the certified design, checked against independent
//! truths (algebraic round trips, a second realisation, the equivalent
//! book ordering, the prototype's reference γ of docs/theory/ch5.md#checks, a
//! time-domain simulation with fast-varying parameters).

use faer::linalg::solvers::Solve;
use faer::Mat;
use lpvev_lpv::synthesis::output_feedback::{
    change_of_variables, closed_loop, output_feedback, reconstruct, theorem51_margins, BlockOrder,
    DynamicController, Factorisation, OutputFeedbackOptions, OutputFeedbackPlant,
};
use lpvev_lpv::SchedulingMap;
use rand::{Rng, SeedableRng};

fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The chapter-5 design model with the prototype data of docs/theory/ch5.md#checks
/// (Physical mode: s_a = −1, κ1 = l/3 with l = 0.10 m, κ2 = 0.0625,
/// b_eff = 100, I_z = 2000, C_f0 = C_r0 = 80 000, 40 % uncertainty).
fn ch5_plant() -> OutputFeedbackPlant {
    let (iz, lf, lr, b_eff) = (2000.0, 1.3, 1.4, 100.0);
    let (cf0, cr0) = (80_000.0, 80_000.0);
    let (sa, k1, k2) = (-1.0, 0.10 / 3.0, 0.0625);
    let (cft, crt) = (0.4 * cf0, 0.4 * cr0);
    let (p1, p2, p3) = (cft / b_eff, cft / iz, crt / iz);
    let mut a0 = Vec::new();
    let mut e1 = Vec::new();
    for th in [1.0 / 40.0, 1.0 / 20.0] {
        a0.push(mat(&[
            &[sa * k1 * cf0 / b_eff, -sa * k1 * cf0 * lf * th / b_eff],
            &[cf0 * lf / iz, -(cf0 * lf * lf + cr0 * lr * lr) * th / iz],
        ]));
        e1.push(mat(&[
            &[sa * k1 * p1, -sa * k1 * lf * p1 * th],
            &[lf * p2, -lf * lf * p2 * th],
            &[0.0, -lr * lr * p3 * th],
        ]));
    }
    OutputFeedbackPlant::new(
        a0,
        mat(&[&[k2 / b_eff], &[1.0 / iz]]),
        Mat::identity(2, 2),
        mat(&[&[0.0, 1.0]]),
        mat(&[&[0.0, 1.0]]),
        mat(&[&[1.0, 0.0, 0.0], &[0.0, 1.0, 1.0]]),
        e1,
        SchedulingMap::InverseSpeed {
            v_min: 20.0,
            v_max: 40.0,
        },
    )
    .unwrap()
}

fn rand_mat(rng: &mut impl Rng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0))
}

fn max_rel(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    (a - b).norm_max() / b.norm_max().max(1e-300)
}

#[test]
fn plant_matrices_match_the_prototype_vertices() {
    let p = ch5_plant();
    // docs/theory/ch5.md#checks, Physical mode: A01, A02, first rows of E11.
    let want = [
        [[-26.667, 0.86667], [52.0, -3.65]],
        [[-26.667, 1.7333], [52.0, -7.3]],
    ];
    for (i, w) in want.iter().enumerate() {
        for (r, row) in w.iter().enumerate() {
            for (c, &want) in row.iter().enumerate() {
                assert!((p.a0(i)[(r, c)] - want).abs() < 1e-3 * want.abs().max(1.0));
            }
        }
    }
    let e = p.e1(0);
    for (got, want) in [
        (e[(0, 0)], -10.667),
        (e[(0, 1)], 0.34667),
        (e[(1, 0)], 20.8),
        (e[(1, 1)], -0.676),
        (e[(2, 1)], -0.784),
    ] {
        assert!((got - want).abs() < 1e-3 * want.abs());
    }
}

/// T5.4: a random controller through the hats and back, for random
/// `S ≻ 0`, `R` with `R − S⁻¹ ≻ 0` and random invertible `M`.
#[test]
fn change_of_variables_round_trip() {
    let plant = ch5_plant();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for _ in 0..20 {
        let k = DynamicController {
            ak: (0..2)
                .map(|_| (0..2).map(|_| rand_mat(&mut rng, 2, 2)).collect())
                .collect(),
            bk: (0..2).map(|_| rand_mat(&mut rng, 2, 1)).collect(),
            ck: (0..2).map(|_| rand_mat(&mut rng, 1, 2)).collect(),
            dk: rand_mat(&mut rng, 1, 1),
            map: plant.map().clone(),
        };
        let g = rand_mat(&mut rng, 2, 2);
        let s = &g * g.transpose() + Mat::<f64>::identity(2, 2);
        let s_inv = s.partial_piv_lu().solve(Mat::<f64>::identity(2, 2));
        let g2 = rand_mat(&mut rng, 2, 2);
        let r = &s_inv + &g2 * g2.transpose() + faer::Scale(0.1) * Mat::<f64>::identity(2, 2);
        let m = rand_mat(&mut rng, 2, 2) + faer::Scale(2.0) * Mat::<f64>::identity(2, 2);
        let isr = Mat::<f64>::identity(2, 2) - &s * &r;
        // N = (I − S R)ᵀ M⁻ᵀ so that M Nᵀ = I − S R.
        let n = isr.transpose().to_owned()
            * m.transpose()
                .to_owned()
                .partial_piv_lu()
                .solve(Mat::<f64>::identity(2, 2));
        let hats = change_of_variables(&plant, &k, &r, &s, &m, &n);
        let rec = reconstruct(&plant, &hats, Factorisation::Svd).unwrap();
        // Another factorisation gives another state basis: compare the
        // input–output data, the frozen closed loops' spectra and responses.
        for eta in [[1.0, 0.0], [0.0, 1.0], [0.3, 0.7]] {
            let a = closed_loop(&plant, &k, &eta, 0.4, 0.0).unwrap();
            let b = closed_loop(&plant, &rec.controller, &eta, 0.4, 0.0).unwrap();
            for w in [0.0, 0.7, 5.0, 60.0] {
                let ga = a.sigma_max(w).unwrap();
                let gb = b.sigma_max(w).unwrap();
                assert!((ga - gb).abs() <= 1e-8 * ga.max(1e-12), "{ga} vs {gb}");
            }
        }
        assert!(max_rel(&rec.controller.dk, &k.dk) < 1e-9);
        // With the hats built from the reconstruction's own M, N, the
        // original matrices come back exactly.
        let hats2 = change_of_variables(&plant, &k, &r, &s, &rec.m, &rec.n);
        let back = reconstruct(&plant, &hats2, Factorisation::Svd).unwrap();
        for j in 0..2 {
            assert!(max_rel(&back.controller.bk[j], &k.bk[j]) < 1e-8);
            assert!(max_rel(&back.controller.ck[j], &k.ck[j]) < 1e-8);
            for i in 0..2 {
                assert!(max_rel(&back.controller.ak[i][j], &k.ak[i][j]) < 1e-8);
            }
        }
        // P F₁ = F₂ and P ≻ 0 (the coupling [S I; I R] ≻ 0 holds here).
        let p = &rec.p;
        let ev = p.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        assert!(ev[0] > 0.0);
        let f1 = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
            (true, true) => s[(i, j)],
            (true, false) => f64::from(u8::from(i == j - 2)),
            (false, true) => rec.m[(j, i - 2)],
            _ => 0.0,
        });
        let f2 = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
            (true, true) => f64::from(u8::from(i == j)),
            (true, false) => r[(i, j - 2)],
            (false, true) => 0.0,
            _ => rec.n[(j - 2, i - 2)],
        });
        assert!(max_rel(&(p * &f1), &f2) < 1e-9);
    }
}

fn quick_options() -> OutputFeedbackOptions {
    OutputFeedbackOptions {
        epsilons: vec![1.0, 10.0, 100.0],
        grid_points: 41,
        ..OutputFeedbackOptions::default()
    }
}

/// The reference design of docs/theory/ch5.md#checks (X5.1 w_u = 0.1, X5.2 r_d = 200): the
/// prototype (cvxpy + Clarabel) found γ ≈ 0.187 at ε₁ = 10, a worst frozen
/// H∞ norm of 0.149 and closed-loop |eig| ≤ 179.
#[test]
fn reference_design_is_certified_and_matches_the_prototype() {
    let plant = ch5_plant();
    let t0 = std::time::Instant::now();
    let d = output_feedback(&plant, &quick_options()).unwrap();
    println!(
        "γ = {:.4} at ε₁ = {}, analysis γ = {:.4}, worst frozen H∞ {:.4}, max |pole| nominal {:.1} / all {:.1}, cond(I−SR) {:.3e}, Dk {:.4e}, a-posteriori λmax {:.3e}, sweep {:?}, {:.1} s",
        d.gamma,
        d.epsilon1,
        d.analysis.gamma,
        d.grid.worst_hinf,
        d.max_nominal_pole_modulus,
        d.max_pole_modulus,
        d.reconstruction.cond_i_minus_sr,
        d.controller.dk[(0, 0)],
        d.a_posteriori.worst(),
        d.sweep,
        t0.elapsed().as_secs_f64()
    );
    assert!((d.gamma / 0.187 - 1.0).abs() < 0.15, "γ = {}", d.gamma);
    assert!(d.a_posteriori.holds());
    assert!(d.analysis.gamma <= d.gamma * (1.0 + 1e-4));
    assert!(d.grid.holds() && d.grid.worst_hinf <= d.gamma * (1.0 + 1e-6));
    assert!(d.max_nominal_pole_modulus < 200.0);

    // docs/theory/ch5.md#tightness: the reported true peak against this
    // test's own sweep of σ̄ on a log grid (400 frequencies, 10⁻² … 10⁴
    // rad/s) of the unbalanced frozen loops on the same vx × λ grid.
    let t1 = std::time::Instant::now();
    let (tight, analysed) = lpvev_lpv::synthesis::output_feedback::tightness::tightness(
        &plant,
        &d,
        21,
        5,
        &quick_options().settings,
    )
    .unwrap();
    println!("tightness {:.2} s: {tight:?}", t1.elapsed().as_secs_f64());
    let mut peak = 0.0f64;
    for k in 0..21 {
        let vx = 20.0 + 20.0 * k as f64 / 20.0;
        let eta = plant.map().weights(&[vx]).unwrap();
        for lambda in [-1.0, -0.5, 0.0, 0.5, 1.0] {
            let t = closed_loop(&plant, &d.controller, &eta, lambda, d.effort_weight_si).unwrap();
            for q in 0..400 {
                let w = 10f64.powf(-2.0 + 6.0 * q as f64 / 399.0);
                peak = peak.max(t.sigma_max(w).unwrap());
            }
        }
    }
    assert!(
        peak <= tight.true_peak * (1.0 + 1e-9) && peak >= tight.true_peak * (1.0 - 1e-2),
        "sweep {peak} vs true peak {}",
        tight.true_peak
    );
    assert!(
        d.gamma >= tight.true_peak && (tight.ratio - d.gamma / peak).abs() <= 1e-2 * tight.ratio
    );
    assert!(analysed.certified == d.analysis.gamma && analysed.true_peak == tight.true_peak);

    // T5.9: the M = I factorisation gives another state basis of the same
    // controller: identical frozen closed-loop responses.
    let alt = reconstruct(
        &plant.with_input_scale(1000.0),
        &d.hats,
        Factorisation::IdentityM,
    )
    .unwrap()
    .controller
    .with_output_scale(1000.0);
    for vx in [20.0, 31.0, 40.0] {
        let eta = plant.map().weights(&[vx]).unwrap();
        let a = closed_loop(&plant, &d.controller, &eta, -1.0, d.effort_weight_si).unwrap();
        let b = closed_loop(&plant, &alt, &eta, -1.0, d.effort_weight_si).unwrap();
        for w in [0.0, 1.0, 10.0, 100.0] {
            let (ga, gb) = (a.sigma_max(w).unwrap(), b.sigma_max(w).unwrap());
            assert!((ga - gb).abs() <= 1e-7 * ga, "vx {vx} ω {w}: {ga} vs {gb}");
        }
    }

    // T5.10: the book's ordering at (P/γ², ε₁ γ²) holds exactly when the
    // corrected one holds at (P, ε₁).
    let g = d.gamma;
    let p_book = faer::Scale(1.0 / (g * g)) * &d.reconstruction.p;
    let book = theorem51_margins(
        &plant,
        &d.controller,
        d.effort_weight_si,
        &p_book,
        d.epsilon1 * g * g,
        g,
        BlockOrder::Book,
    )
    .unwrap();
    assert!(book.holds(), "{book:?}");
    // … and no P can certify a γ below the worst frozen H∞ norm.
    let low = 0.3 * g;
    assert!(low < d.grid.worst_hinf);
    let m = theorem51_margins(
        &plant,
        &d.controller,
        d.effort_weight_si,
        &d.reconstruction.p,
        d.epsilon1,
        low,
        BlockOrder::Corrected,
    )
    .unwrap();
    assert!(!m.holds());
}
