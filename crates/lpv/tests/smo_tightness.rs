//! The tightness of the chapter-2 certificate (docs/theory/ch2.md#tightness)
//! against a sweep written here: the frozen error systems rebuilt from the
//! design's vertex matrices, slack matrices and weights (the rectangle's
//! multilinear weights by hand, `L = F⁻¹ L̂` by the 2 × 2 inverse), their
//! `σ̄` on a logarithmic frequency grid.

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::polytope::WeightError;
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope, sliding_mode_observer, LambdaSearch, SlidingModeDesign, SmoOptions, SmoProblem,
    TRUE_PEAK_SPEEDS,
};

fn design(uncertain: bool) -> SlidingModeDesign {
    let problem = SmoProblem {
        sys: egv_polytope(&BicycleParams::egv(), 1.0, 10.0).unwrap(),
        weight_error: uncertain.then(|| WeightError::uniform(4, 0.9, 1.1).unwrap()),
        delta1: 5922.0,
        g: Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.03),
        grid_points: 41,
        ..SmoOptions::default()
    };
    sliding_mode_observer(&problem, &options).unwrap()
}

/// The rectangle's weights in `(1/vx, 1/vx²)`, canonical vertex order
/// `(a, a²), (b, a²), (a, b²), (b, b²)` (docs/theory/ch1.md#polytope-rectangle).
fn rectangle(vx: f64) -> [f64; 4] {
    let (a, b) = (0.1, 1.0);
    let t1 = (1.0 / vx - a) / (b - a);
    let t2 = (1.0 / (vx * vx) - a * a) / (b * b - a * a);
    [
        (1.0 - t1) * (1.0 - t2),
        t1 * (1.0 - t2),
        (1.0 - t1) * t2,
        t1 * t2,
    ]
}

/// `max σ̄` over `freqs` of `z = e_β` for `ė = M e + B ν` (2 states, 2 inputs).
fn sigma_peak(m: [[f64; 2]; 2], b: [[f64; 2]; 2], freqs: &[f64]) -> f64 {
    let mut peak: f64 = 0.0;
    for &w in freqs {
        // (jω − m00)(jω − m11) − m01 m10 and the first row of the inverse.
        let (p, q) = (-m[0][0], -m[1][1]);
        let det = (p * q - w * w - m[0][1] * m[1][0], w * (p + q));
        let inv0 = [(q, w), (m[0][1], 0.0)];
        let d2 = det.0 * det.0 + det.1 * det.1;
        let s2: f64 = (0..2)
            .map(|col| {
                let num = (
                    inv0[0].0 * b[0][col] + inv0[1].0 * b[1][col],
                    inv0[0].1 * b[0][col] + inv0[1].1 * b[1][col],
                );
                (num.0 * num.0 + num.1 * num.1) / d2
            })
            .sum();
        peak = peak.max(s2.sqrt());
    }
    peak
}

/// The largest `σ̄` of the rebuilt frozen error systems on every fifth speed
/// of the true-peak grid × the `k` corners.
fn rebuilt_peak(d: &SlidingModeDesign, corners: &[[f64; 4]]) -> f64 {
    let v = d.problem.sys.vertices();
    let mut freqs = vec![0.0];
    freqs.extend((0..=1400).map(|k| 10f64.powf(-3.0 + 7.0 * k as f64 / 1400.0)));
    let mut peak: f64 = 0.0;
    for s in (0..TRUE_PEAK_SPEEDS).step_by(5) {
        let vx = 1.0 + 9.0 * s as f64 / (TRUE_PEAK_SPEEDS - 1) as f64;
        let al = rectangle(vx);
        let blend = |f: &dyn Fn(usize) -> f64| (0..4).map(|i| al[i] * f(i)).sum::<f64>();
        let f: [[f64; 2]; 2] =
            core::array::from_fn(|r| core::array::from_fn(|c| blend(&|i| d.f[i][(r, c)])));
        let lh = [0, 1].map(|r| blend(&|i| d.l_hat[i][(r, 0)]));
        let det = f[0][0] * f[1][1] - f[0][1] * f[1][0];
        let l = [
            (f[1][1] * lh[0] - f[0][1] * lh[1]) / det,
            (-f[1][0] * lh[0] + f[0][0] * lh[1]) / det,
        ];
        for k in corners {
            let m: [[f64; 2]; 2] = core::array::from_fn(|r| {
                core::array::from_fn(|c| {
                    (0..4).map(|i| al[i] * k[i] * v[i].a[(r, c)]).sum::<f64>()
                        - l[r] * v[0].c[(0, c)]
                })
            });
            let b: [[f64; 2]; 2] = core::array::from_fn(|r| {
                [
                    (0..4).map(|i| al[i] * (k[i] - 1.0) * v[i].b[(r, 0)]).sum(),
                    -l[r] * v[0].f[(0, 0)],
                ]
            });
            peak = sigma_peak(m, b, &freqs).max(peak);
        }
    }
    peak
}

#[test]
fn observer1_true_peak_is_the_rebuilt_sweeps_and_below_gamma() {
    let d = design(true);
    let t = d
        .tightness(TRUE_PEAK_SPEEDS, &SmoOptions::default().settings)
        .unwrap();
    let mut corners: Vec<[f64; 4]> = (0..16)
        .map(|code| core::array::from_fn(|i| if code >> i & 1 == 1 { 1.1 } else { 0.9 }))
        .collect();
    corners.push([1.0; 4]);
    let peak = rebuilt_peak(&d, &corners);
    // The sweep's grid is a subset of the true-peak grid: never above it,
    // and within the frequency grid's resolution of it.
    assert!(peak <= t.true_peak * (1.0 + 1e-9), "{peak} vs {t:?}");
    assert!(peak >= t.true_peak * (1.0 - 1e-3), "{peak} vs {t:?}");
    assert!(t.true_peak <= d.gamma * (1.0 + 1e-6), "{t:?}");
    assert!((t.ratio - d.gamma / t.true_peak).abs() <= 1e-12 * t.ratio);
    // The certificate covers arbitrarily fast α̂(t), k(t): the frozen peak is
    // a lower bound, the ratio above 1 (docs/theory/ch2.md#tightness).
    assert!(t.ratio > 1.0, "{t:?}");
}

#[test]
fn observer2_bounds_a_vanishing_channel_at_the_solvers_floor() {
    let d = design(false);
    let settings = SmoOptions::default().settings;
    let t = d.tightness(TRUE_PEAK_SPEEDS, &settings).unwrap();
    let peak = rebuilt_peak(&d, &[[1.0; 4]]);
    assert!(peak <= t.true_peak * (1.0 + 1e-9), "{peak} vs {t:?}");
    assert!(peak >= t.true_peak * (1.0 - 1e-3), "{peak} vs {t:?}");
    // With exact weights the only channel is v → −L D v and the infimum of
    // γ is 0 (L = 0): the LMI stops at its strict margin, μ* = γ*² ≈ margin,
    // and the true peak is orders of magnitude below.
    assert!(
        d.gamma * d.gamma <= 1.1 * settings.strict_margin,
        "{}",
        d.gamma
    );
    assert!(t.true_peak <= 1e-2 * d.gamma, "{t:?}");
}
