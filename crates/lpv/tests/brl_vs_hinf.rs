//! The bounded-real lemma against the Hamiltonian H∞ norm.
//!
//! For `ẋ = Ax + Bw, z = Cx + Dw` with `A` Hurwitz, `‖G‖∞ < γ` iff there is
//! `P ≻ 0` with
//!
//! ```text
//!   ⎡ AᵀP + PA   PB    Cᵀ ⎤
//!   ⎢   BᵀP     −γI    Dᵀ ⎥ ≺ 0,
//!   ⎣    C        D   −γI ⎦
//! ```
//!
//! so the LMI optimum `γ* = min γ` is the H∞ norm.  On random stable
//! systems γ* must equal the Bruinsma–Steinbuch norm to 1e-6 (relative) and
//! lie above the dense-sweep lower bound.  Checked twice: with the SDP
//! written by hand in SDPA form for `lpvev_sdp` (an independent check of the
//! solver), and through the LMI modelling layer `lpvev_lmi`.

mod common;

use common::{random_stable, rel_close};
use faer::Mat;
use lpvev_lpv::StateSpace;
use lpvev_sdp::{Block, Problem, Settings, Status};
use rand::rngs::StdRng;
use rand::SeedableRng;

const SYSTEMS: usize = 30;
const SEED: u64 = 0xb21;

fn systems() -> Vec<StateSpace> {
    let mut rng = StdRng::seed_from_u64(SEED);
    (0..SYSTEMS).map(|_| random_stable(&mut rng)).collect()
}

/// `min γ` s.t. `P ⪰ 0`, `−M(P, γ) ⪰ 0` in SDPA form
/// `min cᵀx s.t. Σ xᵢFᵢ − F₀ ⪰ 0`, with `x = (vech P, γ)`.
///
/// Block 0 is `P`.  Block 1 is `−M = Σₖ pₖ(−Mₖ) + γ·diag(0, I, I) − M₀`,
/// where `Mₖ` is `M` for `P = Eₖ` (the symmetric unit matrix of the k-th
/// entry of P) with `γ = 0` and no `C`, `D` terms, and `M₀` holds `C`, `D`.
fn brl_sdpa(g: &StateSpace) -> Problem {
    let (a, b, c, d) = (g.a(), g.b(), g.c(), g.d());
    let (n, m, p) = (g.nstates(), g.ninputs(), g.noutputs());
    let size = n + m + p;
    let entries: Vec<(usize, usize)> = (0..n).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
    let gamma_var = entries.len() + 1;
    let mut cost = vec![0.0; gamma_var];
    cost[gamma_var - 1] = 1.0;
    let mut sdp = Problem::new(vec![Block::Psd(n), Block::Psd(size)], cost).unwrap();
    for (k, &(i, j)) in entries.iter().enumerate() {
        let var = k + 1;
        sdp.add_entry(var, 0, i, j, 1.0).unwrap();
        let e = Mat::from_fn(n, n, |r, s| {
            if (r, s) == (i, j) || (r, s) == (j, i) {
                1.0
            } else {
                0.0
            }
        });
        let mut mk = Mat::<f64>::zeros(size, size);
        let lyap = a.transpose() * &e + &e * a;
        let eb = &e * b;
        mk.as_mut().submatrix_mut(0, 0, n, n).copy_from(&lyap);
        mk.as_mut().submatrix_mut(0, n, n, m).copy_from(&eb);
        mk.as_mut()
            .submatrix_mut(n, 0, m, n)
            .copy_from(eb.transpose());
        for col in 0..size {
            for row in 0..=col {
                if mk[(row, col)] != 0.0 {
                    sdp.add_entry(var, 1, row, col, -mk[(row, col)]).unwrap();
                }
            }
        }
    }
    for r in n..size {
        sdp.add_entry(gamma_var, 1, r, r, 1.0).unwrap();
    }
    // M₀: Cᵀ at (x, z) and Dᵀ at (w, z); upper triangle only.
    for i in 0..p {
        for j in 0..n {
            sdp.add_entry(0, 1, j, n + m + i, c[(i, j)]).unwrap();
        }
        for j in 0..m {
            sdp.add_entry(0, 1, n + j, n + m + i, d[(i, j)]).unwrap();
        }
    }
    sdp.finish()
}

/// Runs `brl` (γ* of the bounded-real LMI, or why it failed) on every
/// system and checks it against the Bruinsma–Steinbuch norm and the sweep,
/// reporting all failures at once.
fn check_against_hinf(brl: impl Fn(&StateSpace) -> Result<f64, String>) {
    let mut failures = Vec::new();
    for (k, g) in systems().iter().enumerate() {
        let hinf = g.hinf_norm().unwrap();
        let (sweep, _) = g.hinf_lower_bound_sweep(2000).unwrap();
        match brl(g) {
            Err(why) => failures.push(format!("system {k} (H∞ = {hinf}): {why}")),
            Ok(gamma) if !rel_close(gamma, hinf, 1e-6) => failures.push(format!(
                "system {k} (n = {}): LMI γ* = {gamma}, Bruinsma–Steinbuch {hinf}",
                g.nstates()
            )),
            Ok(gamma) if gamma < sweep * (1.0 - 1e-7) => {
                failures.push(format!("system {k}: γ* = {gamma} below the sweep {sweep}"))
            }
            Ok(_) => {}
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {SYSTEMS} systems failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn bounded_real_lemma_in_sdpa_form_gives_the_hinf_norm() {
    check_against_hinf(|g| {
        let sol = lpvev_sdp::solve(&brl_sdpa(g), &Settings::default());
        let gamma = sol.x[sol.x.len() - 1];
        if sol.status == Status::Optimal {
            Ok(gamma)
        } else {
            Err(format!(
                "status {} at γ = {gamma}, {:?}",
                sol.status.as_str(),
                sol.info
            ))
        }
    });
}

#[test]
fn bounded_real_lemma_through_the_lmi_layer_gives_the_hinf_norm() {
    use lpvev_lmi::{block, Star};
    check_against_hinf(|g| {
        let (a, b, c, d) = (g.a(), g.b(), g.c(), g.d());
        let (n, m, p) = (g.nstates(), g.ninputs(), g.noutputs());
        let mut lmi = lpvev_lmi::Problem::new();
        let pm = lmi.symmetric("P", n);
        let gamma = lmi.scalar("γ");
        #[rustfmt::skip]
        let brl = block![
            [(&pm * a).he(), &pm * b,                            c.transpose().to_owned()],
            [Star,           -gamma.times(&Mat::identity(m, m)), d.transpose().to_owned()],
            [Star,           Star,                               -gamma.times(&Mat::identity(p, p))],
        ];
        lmi.negative_definite("bounded real", &brl)
            .map_err(|e| e.to_string())?;
        lmi.positive_definite("P ≻ 0", &pm)
            .map_err(|e| e.to_string())?;
        lmi.minimise(&gamma).map_err(|e| e.to_string())?;
        let sol = lmi
            .solve(&lpvev_lmi::Settings::default())
            .map_err(|e| e.to_string())?;
        sol.scalar(&gamma).map_err(|e| e.to_string())
    });
}
