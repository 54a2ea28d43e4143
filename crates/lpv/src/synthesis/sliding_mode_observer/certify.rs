//! The certificate of a design: the LMI eigenvalues at the solver's point
//! and the frozen grid verification over the weight-error corners and the
//! speeds (module doc of [`super`], "Certificate").

use super::*;

#[allow(clippy::too_many_arguments)]
pub(super) fn certify(
    problem: &SmoProblem,
    options: &SmoOptions,
    s: Solved,
    delta3: Vec<f64>,
    zeta: Vec<f64>,
    delta2: f64,
    lambda_trials: Vec<(f64, f64)>,
) -> Result<SlidingModeDesign, LpvError> {
    if !s.lmi.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("LMI {:?}", s.lmi.first_failure().map(|e| &e.name)),
        });
    }
    let corners = k_corners(problem);
    let mut merged: Option<GridReport> = None;
    for k in &corners {
        let report = verify_on_grid(
            &problem.sys,
            options.grid_points,
            Some(s.gamma),
            None,
            |eta| frozen(problem, &s.f, &s.l_hat, eta, k),
        )?;
        merged = Some(match merged {
            None => report,
            Some(mut m) => {
                m.worst_abscissa = m.worst_abscissa.max(report.worst_abscissa);
                m.worst_hinf = m.worst_hinf.max(report.worst_hinf);
                m.points.extend(report.points);
                m
            }
        });
    }
    let grid = merged.unwrap_or(GridReport {
        points: vec![],
        bound: Some(s.gamma),
        region: None,
        worst_abscissa: f64::NEG_INFINITY,
        worst_hinf: 0.0,
    });
    if let Some(why) = grid.failure() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: why,
        });
    }
    let psi4 = if s.psi[1] > s.psi[0] {
        s.psi[0] / (s.psi[1] - s.psi[0])
    } else {
        0.0
    };
    Ok(SlidingModeDesign {
        problem: problem.clone(),
        p: s.p,
        f: s.f,
        l_hat: s.l_hat,
        psi: s.psi,
        psi4,
        psi5: s.psi5,
        lambda: s.lambda,
        gamma: s.gamma,
        zeta,
        delta3,
        delta2,
        lambda_trials,
        lmi: s.lmi,
        grid,
        k_corners: corners.len(),
        decay_rate: options.decay_rate,
    })
}

/// The weight-error corners of the verification: every `k ∈ {k̲ᵢ, k̄ᵢ}ᴺ`
/// and `k = 1` (only `k = 1` with exact weights).
pub(super) fn k_corners(problem: &SmoProblem) -> Vec<Vec<f64>> {
    let n = problem.sys.nvertices();
    match &problem.weight_error {
        Some(w) => {
            let (lo, hi) = w.bounds();
            let mut c: Vec<Vec<f64>> = (0..1usize << n)
                .map(|code| {
                    (0..n)
                        .map(|i| if code >> i & 1 == 1 { hi[i] } else { lo[i] })
                        .collect()
                })
                .collect();
            c.push(vec![1.0; n]);
            c
        }
        None => vec![vec![1.0; n]],
    }
}

/// `(Σ α̂ᵢ kᵢ Aᵢ − L C, [Σ α̂ᵢ (kᵢ − 1) B₁ᵢ, −L D], G, 0)`.
pub(super) fn frozen(
    problem: &SmoProblem,
    f: &[Mat<f64>],
    l_hat: &[Mat<f64>],
    alpha_hat: &[f64],
    k: &[f64],
) -> Result<StateSpace, LpvError> {
    let v = problem.sys.vertices();
    check_weights(alpha_hat, v.len())?;
    if k.len() != v.len() {
        return Err(LpvError::Count {
            what: "weight errors k",
            got: k.len(),
            expected: v.len(),
        });
    }
    let l = crate::synthesis::left_divide(RECIPE, &blend(f, alpha_hat), &blend(l_hat, alpha_hat))?;
    let ak: Vec<f64> = alpha_hat.iter().zip(k).map(|(a, k)| a * k).collect();
    let dk: Vec<f64> = alpha_hat
        .iter()
        .zip(k)
        .map(|(a, k)| a * (k - 1.0))
        .collect();
    let a_true = blend(&v.iter().map(|x| x.a.clone()).collect::<Vec<_>>(), &ak);
    let db1 = blend(&v.iter().map(|x| x.b.clone()).collect::<Vec<_>>(), &dk);
    let c = output_matrix(&problem.sys, alpha_hat);
    let d = &v[0].f;
    let (nx, nu) = (db1.nrows(), db1.ncols());
    let ld = &l * d;
    let nv = ld.ncols();
    let b = Mat::from_fn(nx, nu + nv, |r, col| {
        if col < nu {
            db1[(r, col)]
        } else {
            -ld[(r, col - nu)]
        }
    });
    let nz = problem.g.nrows();
    Ok(StateSpace::new(
        &a_true - &l * &c,
        b,
        problem.g.clone(),
        Mat::zeros(nz, nu + nv),
    )?)
}

/// `C(α̂)`: the common `C` when every vertex has the same one (bit for bit
/// the constant-`C` design), else `Σ α̂ᵢ Cᵢ`.
pub(super) fn output_matrix(sys: &PolytopicSystem, alpha_hat: &[f64]) -> Mat<f64> {
    let v = sys.vertices();
    if v.iter().all(|x| x.c == v[0].c) {
        v[0].c.clone()
    } else {
        blend(
            &v.iter().map(|x| x.c.clone()).collect::<Vec<_>>(),
            alpha_hat,
        )
    }
}
