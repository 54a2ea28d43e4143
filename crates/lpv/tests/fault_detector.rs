//! Chapter 4 detector design (Corollary 4.1) checked against independent
//! truths (docs/theory/ch4.md#checks, T4.2, T4.5, T4.6): a dense frequency sweep of the
//! frozen residual system evaluated with hand-written 2×2 complex algebra
//! (not the library's frequency response), pole locations from
//! eigenvalues, and the Table 4.1 trend of `β*` over the band.

use faer::{c64, Mat};

use lpvev_lpv::synthesis::fault_detector::{
    fault_detector, DetectorDesign, DetectorModel, DetectorSettings, FrozenPoint,
};

/// The placeholders of docs/theory/ch3.md#defaults (not the book's identified values).
fn placeholder_model() -> DetectorModel {
    DetectorModel {
        m: 880.0,
        lf: 1.082,
        lr: 0.808,
        iz: 1000.0,
        cf: 55_000.0,
        cr: 80_000.0,
        dcf: 11_000.0,
        dcr: 16_000.0,
        v_min: 1.0,
        v_max: 10.0,
        kappa: 0.1,
    }
}

/// `(jωI − M)⁻¹ v` for a real 2×2 `M` by Cramer's rule.
fn resolvent(m: &Mat<f64>, w: f64, v: [c64; 2]) -> [c64; 2] {
    let s = c64::new(0.0, w);
    let a = s - m[(0, 0)];
    let b = c64::new(-m[(0, 1)], 0.0);
    let c = c64::new(-m[(1, 0)], 0.0);
    let d = s - m[(1, 1)];
    let det = a * d - b * c;
    [(d * v[0] - b * v[1]) / det, (a * v[1] - c * v[0]) / det]
}

/// `(|G_f(jω)|, |G_d(jω)|)` of the residual `Rₑ = ω − ω̂` from the block
/// structure: `X = (jω − A_p)⁻¹ B_p u`, `E = (jω − Ā + L C_y)⁻¹((A_p − Ā) X + b u)`
/// with `b = B_p` (fault) or `B_p − B̄` (`δ_d`).
fn gains(model: &DetectorModel, d: &DetectorDesign, p: &FrozenPoint, w: f64) -> (f64, f64) {
    let (ap, bp) = model.uncertain_plant(p).unwrap();
    let (an, bn) = model.nominal(p.vx_hat).unwrap();
    let l = d.gain(p.vx_hat).unwrap();
    let mut ae = an.clone();
    ae[(0, 1)] -= l[(0, 0)];
    ae[(1, 1)] -= l[(1, 0)];
    let x = resolvent(
        &ap,
        w,
        [c64::new(bp[(0, 0)], 0.0), c64::new(bp[(1, 0)], 0.0)],
    );
    let coupling = |i: usize| (ap[(i, 0)] - an[(i, 0)]) * x[0] + (ap[(i, 1)] - an[(i, 1)]) * x[1];
    let chan = |b: [f64; 2]| {
        let e = resolvent(&ae, w, [coupling(0) + b[0], coupling(1) + b[1]]);
        e[1].norm()
    };
    (
        chan([bp[(0, 0)], bp[(1, 0)]]),
        chan([bp[(0, 0)] - bn[(0, 0)], bp[(1, 0)] - bn[(1, 0)]]),
    )
}

fn disk_ratio(m: &Mat<f64>, centre: f64, radius: f64) -> f64 {
    // Eigenvalues of a real 2×2 from the characteristic polynomial.
    let tr = m[(0, 0)] + m[(1, 1)];
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let disc = c64::new(tr * tr / 4.0 - det, 0.0).sqrt();
    [
        c64::new(tr / 2.0, 0.0) + disc,
        c64::new(tr / 2.0, 0.0) - disc,
    ]
    .iter()
    .map(|l| (l + centre).norm() / radius)
    .fold(0.0, f64::max)
}

/// Deterministic pseudo-random numbers in [−1, 1].
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// The 0.5 Hz design, solved once for all tests of this file.
fn half_hertz() -> &'static DetectorDesign {
    static D: std::sync::OnceLock<DetectorDesign> = std::sync::OnceLock::new();
    D.get_or_init(|| design(std::f64::consts::PI))
}

fn design(band: f64) -> DetectorDesign {
    let settings = DetectorSettings {
        band,
        ..DetectorSettings::default()
    };
    fault_detector(&placeholder_model(), &settings).unwrap()
}

#[test]
fn half_hertz_design_meets_its_h_minus_and_h_inf_claims_on_a_dense_sweep() {
    let model = placeholder_model();
    let d = half_hertz();
    // An independent prototype solved the same problem: β* ≈ 0.2625 (s₀ = 100).
    assert!((d.beta - 0.2625).abs() < 0.01, "β* = {}", d.beta);
    assert!(d.lmi_margin() > 0.0);
    let mut seed = 7u64;
    let (mut worst_f, mut worst_d) = (f64::INFINITY, 0.0f64);
    for k in 0..24 {
        let p = FrozenPoint {
            vx_hat: 1.0 + 9.0 * (k as f64 / 23.0),
            n1: lcg(&mut seed),
            m1: lcg(&mut seed),
        };
        // 20 001 frequencies on [0, ϖ], band edges included.
        for q in 0..=20_000 {
            let w = d.band * q as f64 / 20_000.0;
            let (gf, gd) = gains(&model, d, &p, w);
            worst_f = worst_f.min(gf);
            worst_d = worst_d.max(gd);
        }
        let (ap, _) = model.uncertain_plant(&p).unwrap();
        let (an, _) = model.nominal(p.vx_hat).unwrap();
        let l = d.gain(p.vx_hat).unwrap();
        let mut ae = an.clone();
        ae[(0, 1)] -= l[(0, 0)];
        ae[(1, 1)] -= l[(1, 0)];
        assert!(
            disk_ratio(&ap, 1000.0, 1000.0) <= 1.0,
            "plant poles at {p:?}"
        );
        assert!(disk_ratio(&ae, 800.0, 800.0) <= 1.0, "error poles at {p:?}");
    }
    assert!(worst_f >= d.beta, "min |G_f| = {worst_f} < β* = {}", d.beta);
    assert!(
        worst_d <= d.gamma,
        "max |G_d| = {worst_d} > γ = {}",
        d.gamma
    );
    // The library's own verification saw the same picture.
    let v = &d.verification;
    assert!((v.worst_fault_gain - worst_f).abs() < 0.05 * worst_f.max(v.worst_fault_gain));
}

#[test]
fn frozen_residual_systems_pass_the_exact_gkyp_analysis() {
    // A second algorithm: the (lossless) GKYP LMI of each frozen residual
    // system gives its exact band index / gain, which must respect β*, γ.
    use lpvev_lpv::analysis::finite_frequency::{
        finite_frequency_gain, finite_frequency_index, Band,
    };
    use lpvev_lpv::synthesis::fault_detector::verify::residual_channels;
    let model = placeholder_model();
    let d = half_hertz();
    let band = Band::Low { omega: d.band };
    let settings = lpvev_lmi::Settings::default();
    for p in [
        FrozenPoint {
            vx_hat: 1.0,
            n1: 1.0,
            m1: -1.0,
        },
        FrozenPoint {
            vx_hat: 3.3,
            n1: -1.0,
            m1: 1.0,
        },
        FrozenPoint {
            vx_hat: 10.0,
            n1: 0.4,
            m1: 0.9,
        },
    ] {
        let (gf, gd) = residual_channels(&model, d, &p).unwrap();
        let beta = finite_frequency_index(&gf, &band, &settings).unwrap().value;
        let gamma = finite_frequency_gain(&gd, &band, &settings).unwrap().value;
        assert!(
            beta >= d.beta && gamma <= d.gamma,
            "{p:?}: β {beta}, γ {gamma}"
        );
    }
}

#[test]
fn beta_decreases_as_the_band_widens_like_table_4_1() {
    let pi = std::f64::consts::PI;
    let betas = [
        design(0.2 * pi).beta,
        half_hertz().beta,
        design(20.0 * pi).beta,
    ];
    assert!(
        betas[0] >= betas[1] * (1.0 - 1e-4) && betas[1] > betas[2],
        "{betas:?}"
    );
    assert!(betas[2] > 0.0);
}

#[test]
fn without_uncertainty_the_residual_ignores_the_driver_command() {
    // Exact model (N₁ = m₁ = 0): G_d ≡ 0, while G_f(0) = C_y(−Ā + L C_y)⁻¹ B̄ ≠ 0.
    let model = placeholder_model();
    let d = half_hertz();
    let p = FrozenPoint {
        vx_hat: 4.0,
        n1: 0.0,
        m1: 0.0,
    };
    for w in [0.0, 0.5, 3.0] {
        let (gf, gd) = gains(&model, d, &p, w);
        assert!(
            gd < 1e-12 && gf > d.beta,
            "ω = {w}: |G_f| = {gf}, |G_d| = {gd}"
        );
    }
}

#[test]
fn bad_settings_are_errors_naming_the_field() {
    let model = placeholder_model();
    let s = DetectorSettings {
        error_disk: (100.0, 200.0),
        ..DetectorSettings::default()
    };
    let e = fault_detector(&model, &s).unwrap_err().to_string();
    assert!(e.contains("error_disk.1"), "{e}");
    let mut m = model.clone();
    m.kappa = 1.5;
    let e = fault_detector(&m, &DetectorSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("kappa"), "{e}");
}

/// docs/theory/ch4.md#tightness: the reported true band peak of `|G_d|`
/// and band minimum of `|G_f|` agree with an independent sweep — the
/// hand-written 2×2 algebra of [`gains`] on 1001 equally spaced
/// frequencies at the same frozen points — to that grid's resolution; the
/// least `γ` of Theorem 4.6 with the gains fixed is sound (≥ the true
/// peak) and far below the fixed `γ = 100`, whose reported ratio is
/// `100 / (this sweep's peak)`; `β*` is below the true minimum and its
/// ratio is `true minimum / β*`.
#[test]
fn tightness_agrees_with_an_independent_sweep_of_the_frozen_grid() {
    use lpvev_lpv::synthesis::fault_detector::tightness::{tightness, true_extremes};
    let model = placeholder_model();
    let d = half_hertz();
    let settings = DetectorSettings {
        band: d.band,
        ..DetectorSettings::default()
    };
    let t0 = std::time::Instant::now();
    let t = tightness(d, &settings, 11, 3).unwrap();
    eprintln!(
        "tightness on 11 × 3 × 3: {:.2} s\n{t:#?}",
        t0.elapsed().as_secs_f64()
    );
    let ex = true_extremes(d, 11, 3).unwrap();
    assert_eq!(ex.count, 11 * 9);
    let (mut peak, mut minimum) = (0.0f64, f64::INFINITY);
    for s in 0..11 {
        for a in 0..3 {
            for b in 0..3 {
                let p = FrozenPoint {
                    vx_hat: 1.0 + 0.9 * s as f64,
                    n1: -1.0 + a as f64,
                    m1: -1.0 + b as f64,
                };
                for q in 0..=1000 {
                    let (gf, gd) = gains(&model, d, &p, d.band * q as f64 / 1000.0);
                    peak = peak.max(gd);
                    minimum = minimum.min(gf);
                }
            }
        }
    }
    let truth = t.fixed_gamma.true_peak;
    assert!(
        peak <= truth * (1.0 + 1e-9) && peak >= truth * (1.0 - 1e-3),
        "{peak} vs {truth}"
    );
    let true_min = t.beta.true_peak;
    assert!(
        minimum >= true_min * (1.0 - 1e-9) && minimum <= true_min * (1.0 + 1e-3),
        "{minimum} vs {true_min}"
    );
    assert!((t.fixed_gamma.ratio - 100.0 / peak).abs() <= 1e-3 * t.fixed_gamma.ratio);
    let least = t.least_gamma.certified;
    // The design is feasible at its fixed γ, so the least γ is at most that.
    assert!(
        least >= truth * (1.0 - 1e-6) && least <= d.gamma * (1.0 + 1e-6),
        "{least}"
    );
    assert!(d.beta <= minimum && (t.beta.ratio - minimum / d.beta).abs() <= 1e-3 * t.beta.ratio);
}
