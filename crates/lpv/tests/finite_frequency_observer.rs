//! Theorem 3.2 / Corollary 3.1 (docs/theory/ch3.md#thm-3-2, #bands) with the
//! placeholder vehicle: independent checks of the designs (dense frequency
//! sweeps of frozen augmented systems, pole locations, reassembled
//! polytopic matrices) and the prototype regression numbers (T3.6 of docs/theory/ch3.md#checks).

use faer::Mat;
use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, FfObserverOptions, GkypCoupling, UncertainBicycle,
};
use lpvev_lpv::SchedulingMap;
use std::f64::consts::PI;

fn placeholder() -> UncertainBicycle {
    UncertainBicycle {
        m: 880.0,
        lf: 1.082,
        lr: 0.808,
        iz: 1000.0,
        cf: 55_000.0,
        cr: 80_000.0,
        dcf: 11_000.0,
        dcr: 16_000.0,
    }
}

fn options(band: Band, coupling: GkypCoupling) -> FfObserverOptions {
    FfObserverOptions {
        band,
        coupling,
        grid_speeds: 10,
        grid_uncertainty: 3,
        ..FfObserverOptions::default()
    }
}

#[test]
fn triangle_weights_reproduce_the_model_exactly() {
    let m = placeholder();
    let map = SchedulingMap::InverseSpeedTriangle {
        v_min: 1.0,
        v_max: 10.0,
    };
    let (a, b) = (0.1, 1.0);
    let verts = [(a, a * a), (0.5 * (a + b), a * b), (b, b * b)];
    for k in 0..200 {
        let vx = 1.0 + 9.0 * k as f64 / 199.0;
        let w = map.weights(&[vx]).unwrap();
        assert!(w.iter().all(|x| *x >= -1e-15) && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mut am = Mat::<f64>::zeros(2, 2);
        for (l, (r1, r2)) in verts.iter().enumerate() {
            am += faer::Scale(w[l]) * m.a_block(m.cf, m.cr, *r1, *r2, 1.0);
        }
        let (ax, _) = m.matrices(vx, 0.0);
        assert!((&am - &ax).norm_max() < 1e-9 * ax.norm_max(), "vx = {vx}");
    }
}

#[test]
fn design_at_the_book_band_is_certified_by_dense_sweeps() {
    let m = placeholder();
    let omega = 0.8 * PI;
    let d = finite_frequency_observer(
        &m,
        1.0,
        10.0,
        &options(Band::Low { omega }, GkypCoupling::AsPrinted),
    )
    .unwrap();
    // Prototype regression (T3.6, docs/theory/ch3.md#checks): 1.914 (2–3 significant digits).
    assert!((d.gamma - 1.914).abs() < 0.03, "γ* = {}", d.gamma);
    // Independent: a dense sweep of σ̄ over |ω| ≤ ϖ at frozen speeds and N.
    let grid: Vec<f64> = (0..=2000).map(|k| omega * k as f64 / 2000.0).collect();
    let mut worst: f64 = 0.0;
    for s in 0..15 {
        let vx = 1.0 + 9.0 * s as f64 / 14.0;
        for n in [-1.0, -0.3, 0.0, 0.6, 1.0] {
            let sys = d.augmented_system(vx, n).unwrap();
            let peak = sys
                .sigma_sweep(&grid)
                .unwrap()
                .into_iter()
                .fold(0.0, f64::max);
            worst = worst.max(peak);
            for z in sys.poles().unwrap() {
                assert!(
                    (z.re + 500.0).hypot(z.im) < 500.0,
                    "pole {z} outside the disk at vx = {vx}"
                );
            }
        }
    }
    assert!(worst <= d.gamma, "sweep {worst} > γ* {}", d.gamma);
    // The observer error poles lie left of the plant's (faster observer).
    for vx in [1.0, 5.5, 10.0] {
        let sys = d.augmented_system(vx, 0.0).unwrap();
        let ab = sys.spectral_abscissa().unwrap();
        assert!(ab < 0.0);
    }
}

#[test]
fn gamma_grows_with_the_band_and_the_decoupled_variant_is_never_worse() {
    let m = placeholder();
    let mut printed = Vec::new();
    let mut decoupled = Vec::new();
    for omega in [0.1, 1.0, 0.8 * PI] {
        let band = Band::Low { omega };
        printed.push(
            finite_frequency_observer(&m, 1.0, 10.0, &options(band, GkypCoupling::AsPrinted))
                .unwrap()
                .gamma,
        );
        decoupled.push(
            finite_frequency_observer(&m, 1.0, 10.0, &options(band, GkypCoupling::Decoupled))
                .unwrap()
                .gamma,
        );
    }
    for k in 1..3 {
        assert!(printed[k] >= printed[k - 1] * (1.0 - 1e-5), "{printed:?}");
        assert!(
            decoupled[k] >= decoupled[k - 1] * (1.0 - 1e-5),
            "{decoupled:?}"
        );
    }
    for k in 0..3 {
        assert!(
            decoupled[k] <= printed[k] * (1.0 + 1e-5),
            "{decoupled:?} vs {printed:?}"
        );
    }
    // Prototype numbers: 1.6656, 1.7143 (as printed), 1.6654, 1.7115, 1.8006 (decoupled).
    assert!(
        (printed[0] - 1.666).abs() < 0.03 && (printed[1] - 1.714).abs() < 0.03,
        "{printed:?}"
    );
    assert!((decoupled[2] - 1.801).abs() < 0.03, "{decoupled:?}");
    let entire = finite_frequency_observer(
        &m,
        1.0,
        10.0,
        &options(Band::Entire, GkypCoupling::AsPrinted),
    )
    .unwrap();
    assert!(
        (entire.gamma - 1.382).abs() < 0.03,
        "BRL γ* = {}",
        entire.gamma
    );
}

/// γ* of the decoupled family for `band` with the strict margin `eps`.
fn decoupled_gamma(band: Band, eps: f64) -> f64 {
    let o = FfObserverOptions {
        settings: lpvev_lmi::Settings {
            strict_margin: eps,
            ..lpvev_lmi::Settings::default()
        },
        ..options(band, GkypCoupling::Decoupled)
    };
    finite_frequency_observer(&placeholder(), 1.0, 10.0, &o)
        .unwrap()
        .gamma
}

/// The decoupled family (docs/theory/ch3.md#entire-limit): γ* is
/// non-decreasing in ϖ and below the entire-range member (a certificate for
/// a larger band is one for a smaller band, and the entire member's
/// certificate is one for every band), and γ*(ϖ) reaches the entire member
/// as ϖ grows — two different LMIs, the limit derived by hand.  Tolerance:
/// the solver's accuracy on γ*, 1e-6 relative.
#[test]
fn decoupled_family_is_monotone_and_tends_to_its_entire_member() {
    let tol = 1e-6;
    let entire = decoupled_gamma(Band::Entire, 1e-6);
    let bands = [0.1, 1.0, 10.0, 100.0, 1000.0];
    let g: Vec<f64> = bands
        .iter()
        .map(|&omega| decoupled_gamma(Band::Low { omega }, 1e-6))
        .collect();
    for k in 1..g.len() {
        assert!(g[k] >= g[k - 1] * (1.0 - tol), "{g:?}");
    }
    for x in &g {
        assert!(*x <= entire * (1.0 + tol), "{g:?} vs entire {entire}");
    }
    // The limit: at ϖ = 1000 the band is the entire member to 1e-5.
    assert!(
        (g[4] - entire).abs() <= 1e-5 * entire,
        "γ*(1000) = {} vs entire {entire}",
        g[4]
    );
    // And the entire member is well above the block-diagonal bounded-real
    // bound, which the band families' slack structure excludes.
    let brl = finite_frequency_observer(
        &placeholder(),
        1.0,
        10.0,
        &options(Band::Entire, GkypCoupling::AsPrinted),
    )
    .unwrap()
    .gamma;
    assert!(brl < g[0], "block-diagonal {brl} vs band {g:?}");
}

/// The strict margin of the decoupled band LMIs does not scale with ϖ
/// (docs/theory/ch3.md#margin): at ϖ = 100 the margin 1e-6 gives the same
/// γ* as a margin a thousand times smaller, to 1e-5 (before the
/// normalisation the margin was multiplied by ϖ² and γ*(100) rose above
/// the entire-range limit).
#[test]
fn decoupled_margin_does_not_scale_with_the_band() {
    for omega in [10.0, 100.0] {
        let (a, b) = (
            decoupled_gamma(Band::Low { omega }, 1e-6),
            decoupled_gamma(Band::Low { omega }, 1e-9),
        );
        assert!((a - b).abs() <= 1e-5 * b, "ϖ = {omega}: {a} vs {b}");
    }
}

/// Every row's certificate is checked by a dense sweep of σ̄ of the frozen
/// augmented systems over its band (the entire row up to 10⁵ rad/s, beyond
/// every pole of the disk 𝒟(−500, 500)): the sweep never exceeds γ*.
#[test]
fn dense_sweeps_never_exceed_any_rows_gamma() {
    let m = placeholder();
    for band in [Band::Low { omega: 10.0 }, Band::Entire] {
        let d = finite_frequency_observer(&m, 1.0, 10.0, &options(band, GkypCoupling::Decoupled))
            .unwrap();
        let grid: Vec<f64> = match band {
            Band::Low { omega } => (0..=1000).map(|k| omega * k as f64 / 1000.0).collect(),
            _ => (0..=1400)
                .map(|k| 10f64.powf(-2.0 + 7.0 * k as f64 / 1400.0))
                .collect(),
        };
        for s in 0..8 {
            let vx = 1.0 + 9.0 * s as f64 / 7.0;
            for n in [-1.0, 0.0, 0.5, 1.0] {
                let sys = d.augmented_system(vx, n).unwrap();
                let peak = sys
                    .sigma_sweep(&grid)
                    .unwrap()
                    .into_iter()
                    .fold(0.0, f64::max);
                assert!(peak <= d.gamma, "{band:?}: sweep {peak} > γ* {}", d.gamma);
            }
        }
    }
}

/// The as-printed family forces Re λ(Āᵢ − LᵢC) < −ϖ²/2 while the disk
/// 𝒟(−k, r) keeps Re λ > −(k + r): it is infeasible for ϖ ≥ √(2(k + r))
/// (docs/theory/ch3.md#entire-limit), here just above that bound.
#[test]
fn as_printed_family_is_infeasible_above_the_decay_bound() {
    let o = options(Band::Low { omega: 1.0 }, GkypCoupling::AsPrinted);
    let bound = (2.0 * (o.k + o.r)).sqrt();
    let e = finite_frequency_observer(
        &placeholder(),
        1.0,
        10.0,
        &FfObserverOptions {
            band: Band::Low {
                omega: 1.01 * bound,
            },
            ..o
        },
    )
    .unwrap_err();
    assert!(e.is_infeasible(), "{e}");
}
