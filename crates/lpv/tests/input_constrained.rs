//! Theorem 7.2 (input-constrained H∞ state feedback with norm-bounded
//! uncertainty) on a small open-loop unstable plant: the certified bounds
//! hold for *arbitrary* admissible uncertainty (full `N₁`, not only the
//! corners the certificate samples) by a dense frequency sweep; `γ₁*` is
//! the infimum (slightly less is infeasible); the input constraint binds.

use faer::Mat;
use lpvev_lpv::lti::logspace;
use lpvev_lpv::synthesis::input_constrained::{
    fixed_gain_gammas, gamma1_min, input_constrained, InputConstraint, UncertainPlant,
    UncertainVertex,
};
use lpvev_lpv::synthesis::DesignOptions;
use lpvev_lpv::{LpvError, SchedulingMap, StateSpace};
use rand::{Rng, SeedableRng};

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// `A†(θ) = [[−1, 1 + θ], [1.5, −0.5]]` (unstable), `Ã = 0.1 I`,
/// `B₂†(θ) = [1, θ]ᵀ`, `B̃₂ = [0.1, 0]ᵀ`, `B₁† = [0, 1]ᵀ`, `B̃₁ = [0, 0.1]ᵀ`,
/// `C = I`, `θ ∈ [0, 1]`.
fn plant() -> UncertainPlant {
    let vertex = |th: f64| UncertainVertex {
        a_nom: m(&[&[-1.0, 1.0 + th], &[1.5, -0.5]]),
        a_unc: m(&[&[0.1, 0.0], &[0.0, 0.1]]),
        b2_nom: m(&[&[1.0], &[th]]),
        b2_unc: m(&[&[0.1], &[0.0]]),
    };
    UncertainPlant {
        map: SchedulingMap::Box {
            lower: vec![0.0],
            upper: vec![1.0],
        },
        vertices: vec![vertex(0.0), vertex(1.0)],
        b1_nom: m(&[&[0.0], &[1.0]]),
        b1_unc: m(&[&[0.0], &[0.1]]),
        c: Mat::identity(2, 2),
    }
}

fn opts() -> DesignOptions {
    DesignOptions {
        grid_points: 21,
        ..DesignOptions::default()
    }
}

const CONSTRAINT: InputConstraint = InputConstraint {
    u_max: 10.0,
    zeta: 1.0,
};

#[test]
fn bounds_hold_for_random_admissible_uncertainty() {
    let p = plant();
    let g1 = gamma1_min(&p, &CONSTRAINT, &opts()).unwrap();
    let d = input_constrained(&p, &CONSTRAINT, 1.5 * g1, &opts()).unwrap();
    assert!(d.lmi.holds() && d.grid_d.holds() && d.grid_w.holds());
    assert!(d.input_peak <= CONSTRAINT.u_max * (1.0 + 1e-6));
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let w = logspace(-3.0, 3.0, 1500);
    for _ in 0..60 {
        let th: f64 = rng.gen_range(0.0..1.0);
        // full 2 × 2 N₁ with ‖N₁‖₂ ≤ 1 (scaled by its Frobenius norm ≥ ‖·‖₂)
        let mut n1 = Mat::from_fn(2, 2, |_, _| rng.gen_range(-1.0..1.0));
        let fro = n1.norm_l2();
        n1 = faer::Scale(rng.gen_range(0.0..1.0) / fro) * &n1;
        let n2: f64 = rng.gen_range(-1.0..1.0);
        let n3: f64 = rng.gen_range(-1.0..1.0);
        let a = m(&[&[-1.0, 1.0 + th], &[1.5, -0.5]]) + faer::Scale(0.1) * &n1;
        let b1 = m(&[&[0.0], &[1.0 + 0.1 * n2]]);
        let b2 = m(&[&[1.0 + 0.1 * n3], &[th]]);
        let k = d.gain(&[th]).unwrap();
        let acl = &a + &b1 * &k;
        let td = StateSpace::new(
            acl.clone(),
            Mat::identity(2, 2),
            Mat::identity(2, 2),
            Mat::zeros(2, 2),
        )
        .unwrap();
        let tw = StateSpace::new(acl, b2, Mat::identity(2, 2), Mat::zeros(2, 1)).unwrap();
        assert!(td.spectral_abscissa().unwrap() < 0.0);
        for (sys, bound) in [(&td, d.gamma1), (&tw, d.gamma2)] {
            let peak = sys.sigma_sweep(&w).unwrap().into_iter().fold(0.0, f64::max);
            assert!(peak <= bound, "θ {th}: sweep {peak} > γ {bound}");
        }
        // |u| ≤ u_max on the ellipsoid: max_{ξᵀQ⁻¹ξ ≤ ζ} |Kξ| = √(ζ K Q Kᵀ)
        let kq = (&k * &d.q * k.transpose())[(0, 0)];
        assert!((CONSTRAINT.zeta * kq).sqrt() <= CONSTRAINT.u_max * (1.0 + 1e-6));
    }
}

/// The least `γ₁`, `γ₂` the designed gains earn (Π₂, Π₃ with the gains
/// fixed): no larger than the design's (its own `Q` is feasible there), and
/// still above the worst σ̄ of random admissible plants swept here (full
/// `N₁`), so a bound that holds.  The prescribed `γ₁ = 1.5 γ₁*` is never
/// minimised: the analysis must find it slack.
#[test]
fn fixed_gain_gammas_are_sound_and_below_the_design() {
    let p = plant();
    let g1 = gamma1_min(&p, &CONSTRAINT, &opts()).unwrap();
    let d = input_constrained(&p, &CONSTRAINT, 1.5 * g1, &opts()).unwrap();
    let least = fixed_gain_gammas(&p, &CONSTRAINT, &d.gains, &opts().settings).unwrap();
    assert!(
        least.gamma1 <= d.gamma1 * (1.0 + 1e-6),
        "{least:?} vs {}",
        d.gamma1
    );
    assert!(
        least.gamma2 <= d.gamma2 * (1.0 + 1e-6),
        "{least:?} vs {}",
        d.gamma2
    );
    assert!(
        least.gamma1 < 0.95 * d.gamma1,
        "{least:?}: γ₁ = 1.5 γ₁* is not slack"
    );
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let w = logspace(-3.0, 3.0, 1500);
    let (mut pd, mut pw) = (0.0f64, 0.0f64);
    for _ in 0..40 {
        let th: f64 = rng.gen_range(0.0..1.0);
        let mut n1 = Mat::from_fn(2, 2, |_, _| rng.gen_range(-1.0..1.0));
        let fro = n1.norm_l2();
        n1 = faer::Scale(rng.gen_range(0.0..1.0) / fro) * &n1;
        let (n2, n3): (f64, f64) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let a = m(&[&[-1.0, 1.0 + th], &[1.5, -0.5]]) + faer::Scale(0.1) * &n1;
        let b1 = m(&[&[0.0], &[1.0 + 0.1 * n2]]);
        let b2 = m(&[&[1.0 + 0.1 * n3], &[th]]);
        let acl = &a + &b1 * &d.gain(&[th]).unwrap();
        let c = Mat::identity(2, 2);
        let td = StateSpace::new(
            acl.clone(),
            Mat::identity(2, 2),
            c.clone(),
            Mat::zeros(2, 2),
        );
        let tw = StateSpace::new(acl, b2, c, Mat::zeros(2, 1)).unwrap();
        let peak = |s: &StateSpace| s.sigma_sweep(&w).unwrap().into_iter().fold(0.0, f64::max);
        pd = pd.max(peak(&td.unwrap()));
        pw = pw.max(peak(&tw));
    }
    assert!(
        pd <= least.gamma1 && pw <= least.gamma2,
        "{pd} {pw} {least:?}"
    );
}

#[test]
fn gamma1_star_is_the_infimum() {
    let p = plant();
    let g1 = gamma1_min(&p, &CONSTRAINT, &opts()).unwrap();
    assert!(input_constrained(&p, &CONSTRAINT, 1.02 * g1, &opts()).is_ok());
    let below = input_constrained(&p, &CONSTRAINT, 0.97 * g1, &opts());
    assert!(
        matches!(below, Err(ref e) if e.is_infeasible()),
        "{below:?}"
    );
}

#[test]
fn a_tighter_input_bound_costs_performance_and_binds() {
    let p = plant();
    let g1 = gamma1_min(
        &p,
        &InputConstraint {
            u_max: 1e3,
            zeta: 1.0,
        },
        &opts(),
    )
    .unwrap();
    let loose = input_constrained(
        &p,
        &InputConstraint {
            u_max: 1e3,
            zeta: 1.0,
        },
        2.0 * g1,
        &opts(),
    )
    .unwrap();
    let tight_c = InputConstraint {
        u_max: 2.0,
        zeta: 1.0,
    };
    let g1t = gamma1_min(&p, &tight_c, &opts()).unwrap();
    assert!(g1t >= g1 * (1.0 - 1e-6));
    let tight = input_constrained(&p, &tight_c, 2.0 * g1t.max(g1), &opts()).unwrap();
    assert!(
        tight.gamma2 > loose.gamma2,
        "{} vs {}",
        tight.gamma2,
        loose.gamma2
    );
    // the constraint is active: the peak sits at u_max
    assert!(
        tight.input_peak > 0.99 * tight_c.u_max && tight.input_peak <= tight_c.u_max * (1.0 + 1e-6)
    );
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let p = plant();
    let e = input_constrained(
        &p,
        &InputConstraint {
            u_max: 0.0,
            zeta: 1.0,
        },
        5.0,
        &opts(),
    )
    .unwrap_err();
    assert!(
        matches!(e, LpvError::Parameter { field: "u_max", .. }),
        "{e}"
    );
    let e = input_constrained(&p, &CONSTRAINT, f64::NAN, &opts()).unwrap_err();
    assert!(
        matches!(
            e,
            LpvError::Parameter {
                field: "gamma1",
                ..
            }
        ),
        "{e}"
    );
    let mut short = plant();
    short.vertices.pop();
    assert!(matches!(
        input_constrained(&short, &CONSTRAINT, 5.0, &opts()),
        Err(LpvError::Count { .. })
    ));
}
