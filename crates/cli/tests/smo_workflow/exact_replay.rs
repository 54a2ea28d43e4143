//! Both switching forms replay a synthetic log as the offline observer
//! stepped here exactly.

use super::*;

/// The exact step of `replay` (`crates/cli/SPECS.md`, "Stepping, sample
/// rate and scheduling range") rebuilt from the library pieces, per row:
/// the library's weights (`SchedulingMap`), `L = F(α̂)⁻¹L̂(α̂)` (faer LU),
/// the zero-order hold of `(A − LC, [B₁ L])` by `lpvev-lpv`'s `c2d_zoh`
/// (Padé exponential, not the runtime's Taylor series), the switching gain
/// of (2.16) from the design's `P`, `B₂ⱼ`, `δ₂`, `ψ`, `ζ`, the
/// `n × n` implicit solve of the offline code and its dead-zone stop.
/// Returns `x̂(t_k)` per row.
fn offline_exact_replay(
    d: &SlidingModeDesign,
    switching: Switching,
    t: &[f64],
    vx: &[f64],
    delta: &[f64],
    r: &[f64],
) -> Vec<[f64; 2]> {
    use faer::linalg::solvers::Solve;
    use faer::Mat;
    let map = d.problem.sys.map();
    let (lo, hi) = map.speed_range().unwrap();
    let verts = d.problem.sys.vertices();
    let c = verts[0].c.clone();
    let w = d.p.partial_piv_lu().solve(c.transpose().to_owned());
    let blend = |ms: &[&Mat<f64>], alpha: &[f64]| -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(ms[0].nrows(), ms[0].ncols());
        for (m, a) in ms.iter().zip(alpha) {
            out += faer::Scale(*a) * *m;
        }
        out
    };
    let mut x = [0.0f64, 0.0];
    let mut out = Vec::with_capacity(t.len());
    for i in 0..t.len() {
        out.push(x);
        if i + 1 == t.len() {
            break;
        }
        let h = t[i + 1] - t[i];
        let alpha = map.weights(&[vx[i].clamp(lo, hi)]).unwrap();
        let a = blend(&verts.iter().map(|v| &v.a).collect::<Vec<_>>(), &alpha);
        let b1 = blend(&verts.iter().map(|v| &v.b).collect::<Vec<_>>(), &alpha);
        let f = blend(&d.f.iter().collect::<Vec<_>>(), &alpha);
        let lh = blend(&d.l_hat.iter().collect::<Vec<_>>(), &alpha);
        let l = f.partial_piv_lu().solve(&lh);
        let m = &a - &l * &c;
        let rows2 = |k: &Mat<f64>| -> Vec<Vec<f64>> {
            (0..k.nrows())
                .map(|p| (0..k.ncols()).map(|q| k[(p, q)]).collect())
                .collect()
        };
        let bl: Vec<Vec<f64>> = (0..2).map(|p| vec![b1[(p, 0)], l[(p, 0)]]).collect();
        let sys = lpvev_lpv::lti::ss(&rows2(&m), &bl, &[[1.0, 0.0]], &[[0.0, 0.0]]).unwrap();
        let z = sys.c2d_zoh(h).unwrap();
        let free = Mat::from_fn(2, 1, |p, _| {
            z.a()[(p, 0)] * x[0]
                + z.a()[(p, 1)] * x[1]
                + z.b()[(p, 0)] * delta[i]
                + z.b()[(p, 1)] * r[i]
        });
        let ey = r[i] - (c[(0, 0)] * x[0] + c[(0, 1)] * x[1]);
        // κ = (c₁(α̂) + c₂(α̂) x̂ᵀx̂)/(2 e_yᵀe_y), c₁ⱼ = δ₂²/ψ₃ ‖P B₂ⱼ‖²,
        // c₂ⱼ = ψ₁(1 + ψ₄) ζⱼ² (2.16).
        let (mut c1, mut c2) = (0.0, 0.0);
        for (j, v) in verts.iter().enumerate() {
            let pb = &d.p * &v.e;
            if d.psi[2] > 0.0 {
                c1 += alpha[j] * d.delta2 * d.delta2 / d.psi[2] * pb.squared_norm_l2();
            }
            c2 += alpha[j] * d.psi[0] * (1.0 + d.psi4) * d.zeta[j] * d.zeta[j];
        }
        let cc = c1 + c2 * (x[0] * x[0] + x[1] * x[1]);
        let n2 = ey * ey;
        let kappa = match switching {
            Switching::DeadZone { eps_y } => {
                if n2.sqrt() > eps_y {
                    cc / (2.0 * n2)
                } else {
                    0.0
                }
            }
            Switching::BoundaryLayer { eps_y } => cc / (2.0 * n2.max(eps_y * eps_y)),
            Switching::Off => 0.0,
        };
        let next = if kappa > 0.0 {
            let hk = h * kappa;
            let ym = Mat::from_fn(1, 1, |_, _| r[i]);
            let lhs = Mat::<f64>::identity(2, 2) + faer::Scale(hk) * (&w * &c);
            let rhs = &free + faer::Scale(hk) * (&w * &ym);
            let implicit = lhs.partial_piv_lu().solve(&rhs);
            match switching {
                Switching::DeadZone { eps_y } => {
                    let e0 = r[i] - (&c * &free)[(0, 0)];
                    let e1 = r[i] - (&c * &implicit)[(0, 0)];
                    if e0 * e0 <= eps_y * eps_y {
                        free
                    } else if e1 * e1 >= eps_y * eps_y {
                        implicit
                    } else {
                        // e0 + θ(e1 − e0) = ±ε_y, the smallest θ ∈ [0, 1].
                        let dd = e1 - e0;
                        let (aa, bb, cc) = (dd * dd, e0 * dd, e0 * e0 - eps_y * eps_y);
                        let disc = (bb * bb - aa * cc).max(0.0);
                        let th = ((-bb - disc.sqrt()) / aa).clamp(0.0, 1.0);
                        &free + faer::Scale(th) * (&implicit - &free)
                    }
                }
                _ => implicit,
            }
        } else {
            free
        };
        x = [next[(0, 0)], next[(1, 0)]];
    }
    out
}

#[test]
fn both_switching_forms_replay_as_the_offline_observer() {
    let dir = scratch("smo-forms");
    std::fs::write(dir.join("map.toml"), MAP).unwrap();
    let lib = library_design();
    // Dead zone: 1 ms rows with noise, so `y` changes at every step.  (With
    // inputs held over several steps the estimate stops *on* the boundary
    // ‖e_y‖ = ε_y and the next step's dead-zone test is a tie that rounding
    // decides: two correct implementations then differ by O(h ė_y).)
    // Boundary layer: 20 ms rows, inputs held over 20 steps.
    let eps_bl = 0.5f64.to_radians();
    for (form, extra, dt, rows, noise, switching, tol) in [
        (
            "dead_zone",
            "",
            1e-3,
            20_000,
            0.03,
            Switching::DeadZone { eps_y: 0.01 },
            1e-9,
        ),
        (
            "boundary_layer",
            "switching = \"boundary_layer\"\neps_y = \"0.5 deg/s\"",
            0.02,
            1500,
            0.0,
            Switching::BoundaryLayer { eps_y: eps_bl },
            // The offline n × n implicit solve rounds like ε·hκ (module
            // doc of lpvev_rt::sliding_mode).
            1e-8,
        ),
    ] {
        let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml"))
            .unwrap()
            .replace("k_max = 1.1", &format!("k_max = 1.1\n{extra}"));
        std::fs::write(dir.join("spec.toml"), spec).unwrap();
        let design = dir.join(format!("{form}.json"));
        ok(&lpvev(&[
            "design",
            &s(&dir.join("spec.toml")),
            "-o",
            &s(&design),
            "--quiet",
        ]));
        let d = json(&design);
        assert_eq!(d["switching"], form);
        if form == "boundary_layer" {
            close(num(&d, "eps_y_radps"), eps_bl, 1e-15, "ε_y");
        }
        let (text, [t, v, r, dl]) = synthetic_log(dt, rows, noise);
        std::fs::write(dir.join("log.csv"), text).unwrap();
        let rp = dir.join(format!("replay_{form}"));
        ok(&replay(
            &dir.join("log.csv"),
            &design,
            &dir.join("map.toml"),
            &rp,
            true,
        ));
        let got = csv(&rp.join("replay.csv"));
        let want = offline_exact_replay(&lib, switching, &t, &v, &dl, &r);
        let (bx, rx) = (column(&got, "beta_hat_rad"), column(&got, "r_hat_radps"));
        let mut worst = 0.0f64;
        for (k, w) in want.iter().enumerate() {
            worst = worst.max((bx[k] - w[0]).abs()).max((rx[k] - w[1]).abs());
        }
        eprintln!("{form}: replay vs the exact step rebuilt offline: {worst:e}");
        assert!(
            worst < tol,
            "{form}: replay vs the exact step rebuilt offline: {worst:e}"
        );
        let kappa = &column(&got, "kappa_1ps")[..rows - 1];
        if form == "dead_zone" {
            // Both sides of the dead zone occur.
            assert!(kappa.iter().any(|&k| k > 0.0) && kappa.contains(&0.0));
        } else {
            // In the boundary layer κ never switches off.
            assert!(kappa.iter().all(|&k| k > 0.0));
        }
    }
}
