//! The tight finite-frequency observer synthesis and the tightness of the
//! certificates (docs/theory/ch3.md#tight, #tightness), checked against a
//! dense frequency sweep of frozen error systems rebuilt here from the
//! model's matrices (the independent truth).

use faer::Mat;
use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::model::{MeasuredOutput, Measurement, MeasurementSet};
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, finite_frequency_observer_with, FfObserverDesign, FfObserverOptions,
    FfSynthesis, UncertainBicycle,
};
use lpvev_lpv::{LpvError, StateSpace};
use std::f64::consts::PI;

/// The placeholder vehicle of docs/theory/ch3.md#defaults.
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

/// A model of the size the chapter-3 identification gives (`κ = 2/3`).
fn identified_like() -> UncertainBicycle {
    UncertainBicycle::from_max_stiffness(880.0, 1.082, 0.808, 630.0, 43_200.0, 55_400.0, 2.0 / 3.0)
}

fn options(synthesis: FfSynthesis) -> FfObserverOptions {
    FfObserverOptions {
        band: Band::Low { omega: 0.8 * PI },
        synthesis,
        grid_speeds: 12,
        grid_uncertainty: 3,
        ..FfObserverOptions::default()
    }
}

/// The frozen error system rebuilt from the force balance: with
/// `(A, B)` at `c + Δc·N` and `(Ā, B̄)` at `c`,
/// `ė = (Ā − L C)e + (A − Ā)x + (B − B̄)δ`, `ẋ = Ax + Bδ`, `z = e_β`.
fn error_system(d: &FfObserverDesign, vx: f64, n: f64) -> StateSpace {
    let (a, b) = d.model.matrices(vx, n);
    let (an, bn) = d.model.matrices(vx, 0.0);
    let l = d.gain(vx).unwrap();
    let aa = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
        (true, true) => an[(i, j)] - if j == 1 { l[(i, 0)] } else { 0.0 },
        (true, false) => a[(i, j - 2)] - an[(i, j - 2)],
        (false, true) => 0.0,
        (false, false) => a[(i - 2, j - 2)],
    });
    let bb = Mat::from_fn(4, 1, |i, _| {
        if i < 2 {
            b[(i, 0)] - bn[(i, 0)]
        } else {
            b[(i - 2, 0)]
        }
    });
    let g = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
    StateSpace::new(aa, bb, g, Mat::zeros(1, 1)).unwrap()
}

/// The largest σ̄ over 801 frequencies of the band on 46 speeds × 9 values
/// of `N` (corners included).
fn dense_sweep(d: &FfObserverDesign) -> f64 {
    let w = 0.8 * PI;
    let freqs: Vec<f64> = (0..=800).map(|k| w * k as f64 / 800.0).collect();
    let mut peak: f64 = 0.0;
    for s in 0..46 {
        let vx = 1.0 + 9.0 * s as f64 / 45.0;
        for t in 0..9 {
            let n = -1.0 + 0.25 * t as f64;
            let sw = error_system(d, vx, n).sigma_sweep(&freqs).unwrap();
            peak = sw.into_iter().fold(peak, f64::max);
        }
    }
    peak
}

#[test]
fn tight_synthesis_is_certified_within_twice_the_dense_sweep_and_the_book_is_not() {
    for model in [placeholder(), identified_like()] {
        let book =
            finite_frequency_observer(&model, 1.0, 10.0, &options(FfSynthesis::Book)).unwrap();
        let tight =
            finite_frequency_observer(&model, 1.0, 10.0, &options(FfSynthesis::Tight)).unwrap();
        let (pb, pt) = (dense_sweep(&book), dense_sweep(&tight));
        // Sound: no frozen system of the sweep exceeds its certificate.
        assert!(
            pb <= book.gamma && pt <= tight.gamma * (1.0 + 1e-6),
            "{pb} {pt}"
        );
        // Tight: γ within twice the true worst case (the sweep is a lower
        // bound of the supremum, so this ratio is an upper bound).
        let ratio = tight.gamma / pt;
        eprintln!(
            "book γ {:.6} sweep {pb:.6} ({:.2}×); tight γ {:.6} sweep {pt:.6} ({ratio:.4}×), history {:?}",
            book.gamma,
            book.gamma / pb,
            tight.gamma,
            tight.tight_history
        );
        assert!(
            ratio <= 2.0,
            "tight γ {} / sweep {pt} = {ratio}",
            tight.gamma
        );
        // The book's certificate is far above its own true peak: the ratio
        // tells the two apart.
        assert!(book.gamma / pb > 5.0, "book γ {} / sweep {pb}", book.gamma);
        // Never worse than the book's γ, and non-increasing over the iteration
        // (which starts from the analysis of the book's gains).
        assert!(tight.gamma < book.gamma);
        let h = &tight.tight_history;
        assert!(!h.is_empty() && h.windows(2).all(|w| w[1] <= w[0]));
        assert_eq!(*h.last().unwrap(), tight.gamma);
        assert!(book.tight_history.is_empty());
        // The library's tightness: its true peak (Bruinsma–Steinbuch on the
        // band, a second algorithm) agrees with the sweep here.
        let t = tight.tightness(46, 9, &tight.options.settings).unwrap();
        assert!(t.true_peak >= pt * (1.0 - 1e-9), "{} vs {pt}", t.true_peak);
        assert!((t.true_peak - pt) / pt < 1e-3, "{} vs {pt}", t.true_peak);
        assert!((t.ratio - tight.gamma / t.true_peak).abs() < 1e-12);
        assert!(t.within(2.0, 1e-6));
        assert!(t.how.contains("GKYP"), "{}", t.how);
    }
}

#[test]
fn tight_synthesis_refuses_outputs_it_does_not_implement() {
    let set = MeasurementSet::new(vec![
        MeasuredOutput {
            quantity: Measurement::YawRate,
            noise_weight: 0.01,
        },
        MeasuredOutput {
            quantity: Measurement::LateralAcceleration,
            noise_weight: 0.1,
        },
    ])
    .unwrap();
    let e = finite_frequency_observer_with(
        &placeholder(),
        1.0,
        10.0,
        &options(FfSynthesis::Tight),
        &set,
    )
    .unwrap_err();
    assert!(matches!(e, LpvError::Unsupported { .. }), "{e}");
}
