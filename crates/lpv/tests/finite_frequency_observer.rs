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
