//! Step 4, verify, independently of the LMI certificate: a dense sweep of
//! `σ̄` of the frozen error system `δ → β − β̂` over the band on a grid of
//! speeds and uncertainty values `N ∈ [−1, 1]`, the true band peak
//! (Bruinsma–Steinbuch, cross-checked by the exact GKYP LMI) and with it the
//! tightness `γ / true peak` of the main and the tight design
//! (docs/theory/ch3.md#tightness), and the poles of `Āᵢ − LᵢC` at the
//! vertices against the open-loop poles and the disk.

use std::f64::consts::PI;

use faer::Mat;
use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    FfObserverDesign, UncertainBicycle, TRUE_PEAK_GRID,
};

use super::bands::BandDesigns;
use super::{DISK, V_MAX, V_MIN};
use crate::error::AppError;
use crate::{ChapterOutput, RunOptions};

/// The eigenvalues `(re, im)` of `a`.
pub(super) fn poles_of(a: &Mat<f64>) -> Result<Vec<(f64, f64)>, AppError> {
    let sys = lpvev_lpv::StateSpace::new(
        a.clone(),
        Mat::zeros(a.nrows(), 1),
        Mat::zeros(1, a.nrows()),
        Mat::zeros(1, 1),
    )
    .map_err(|e| AppError::Other(format!("poles: {e}")))?;
    Ok(sys
        .poles()
        .map_err(|e| AppError::Other(format!("poles: {e}")))?
        .into_iter()
        .map(|z| (z.re, z.im))
        .collect())
}

/// The band sweep of the main design.
pub(super) struct Sweep {
    /// The frequencies of each frozen system [rad/s].
    pub freqs: Vec<f64>,
    /// The largest σ̄ found.
    pub peak: f64,
    /// The number of frozen `(vx, N)` systems.
    pub count: usize,
}

/// The error and plant poles at the three vertices.
pub(super) struct VertexPoles {
    /// Poles of `Āᵢ − LᵢC`.
    pub error: Vec<Vec<(f64, f64)>>,
    /// Poles of `Āᵢ`.
    pub open: Vec<Vec<(f64, f64)>>,
    /// Whether every error pole lies in the disk.
    pub in_disk: bool,
    /// Vertices whose slowest error pole is faster than the plant's.
    pub faster_count: usize,
}

/// The sweep over `|ω| ≤ 0.8π` on a grid of frozen `(vx, N)`.
pub(super) fn sweep(main: &FfObserverDesign, opts: &RunOptions) -> Result<Sweep, AppError> {
    // --- Independent sweep of the main design ------------------------------
    let omega_b = 0.8 * PI;
    let nf = if opts.quick { 400 } else { 2000 };
    let freqs: Vec<f64> = (0..=nf).map(|k| omega_b * k as f64 / nf as f64).collect();
    let speeds: Vec<f64> = (0..if opts.quick { 10 } else { 37 })
        .map(|k| V_MIN + (V_MAX - V_MIN) * k as f64 / if opts.quick { 9.0 } else { 36.0 })
        .collect();
    let ns = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let mut sweep_peak: f64 = 0.0;
    let mut sweep_count = 0;
    for &v in &speeds {
        for &nn in &ns {
            let sys = main
                .augmented_system(v, nn)
                .map_err(AppError::design("frozen error system"))?;
            let s = sys
                .sigma_sweep(&freqs)
                .map_err(|e| AppError::Other(format!("sweep: {e}")))?;
            sweep_peak = sweep_peak.max(s.into_iter().fold(0.0, f64::max));
            sweep_count += 1;
        }
    }
    Ok(Sweep {
        freqs,
        peak: sweep_peak,
        count: sweep_count,
    })
}

/// The poles at the vertices `ρ = (1/vx, 1/vx²)` of the polytope.
pub(super) fn vertex_poles(
    model: &UncertainBicycle,
    main: &FfObserverDesign,
) -> Result<VertexPoles, AppError> {
    // --- Vertex poles -------------------------------------------------------
    let (a_v, b_v) = (1.0 / V_MAX, 1.0 / V_MIN);
    let rho = [
        (a_v, a_v * a_v),
        (0.5 * (a_v + b_v), a_v * b_v),
        (b_v, b_v * b_v),
    ];
    let mut vertex_poles = Vec::new();
    let mut open_vertex = Vec::new();
    let mut in_disk = true;
    let mut faster_count = 0;
    for (l, (r1, r2)) in rho.iter().enumerate() {
        let abar = model.a_block(model.cf, model.cr, *r1, *r2, 1.0);
        let lg = &main.gains[l];
        let ae = Mat::from_fn(2, 2, |i, j| {
            abar[(i, j)] - if j == 1 { lg[(i, 0)] } else { 0.0 }
        });
        let pe = poles_of(&ae)?;
        let po = poles_of(&abar)?;
        let max_e = pe.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max);
        let max_o = po.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max);
        in_disk &= pe.iter().all(|z| (z.0 + DISK).hypot(z.1) < DISK);
        faster_count += usize::from(max_e < max_o);
        vertex_poles.push(pe);
        open_vertex.push(po);
    }
    Ok(VertexPoles {
        error: vertex_poles,
        open: open_vertex,
        in_disk,
        faster_count,
    })
}

/// The largest `γ / true peak` the tight synthesis may have
/// (docs/theory/ch3.md#tight-checks).
pub(super) const TIGHT_FACTOR: f64 = 2.0;
/// Relative agreement of the σ̄ sweep with the true band peak.
const SWEEP_AGREEMENT: f64 = 1e-3;

/// The tightness of the main (book) and of the tight design.
pub(super) struct Tightnesses {
    /// The as-printed `[0, 0.8π]` design.
    pub main: Tightness,
    /// The tight synthesis.
    pub tight: Tightness,
}

/// `γ / true peak` of both designs on the grid [`TRUE_PEAK_GRID`].
pub(super) fn tightness(bands: &BandDesigns) -> Result<Tightnesses, AppError> {
    let (ns, nn) = TRUE_PEAK_GRID;
    let of = |d: &FfObserverDesign, what: &str| {
        d.tightness(ns, nn, &d.options.settings)
            .map_err(AppError::design(format!(
                "true band peak of the {what} design"
            )))
    };
    Ok(Tightnesses {
        main: of(&bands.main, "main")?,
        tight: of(&bands.tight, "tight")?,
    })
}

/// The checks that can fail (docs/theory/ch3.md#tight-checks): the σ̄
/// sweep agrees with the true band peak (two algorithms, two grids that
/// share the corners), and the tight synthesis is certified within
/// [`TIGHT_FACTOR`] of its true peak and below the book's `γ*`.
pub(super) fn check_tightness(
    out: &mut ChapterOutput,
    sweep: &Sweep,
    t: &Tightnesses,
    bands: &BandDesigns,
) {
    let truth = t.main.true_peak;
    out.check(
        "sweep_agrees_with_true_band_peak",
        sweep.peak <= truth * (1.0 + 1e-9) && sweep.peak >= truth * (1.0 - SWEEP_AGREEMENT),
        format!(
            "max σ̄ over |ω| ≤ 0.8π ({} frequencies) on {} frozen (vx, N): {:.6}; true band peak {:.6} \
             (relative agreement {SWEEP_AGREEMENT:e}; {})",
            sweep.freqs.len(),
            sweep.count,
            sweep.peak,
            truth,
            t.main.how
        ),
    );
    out.check(
        "tight_gamma_within_factor_of_true_peak",
        t.tight.within(TIGHT_FACTOR, 1e-6) && bands.tight.gamma < bands.main.gamma,
        format!(
            "tight synthesis γ = {:.6}, true peak {:.6}: gamma_over_true_peak = {:.4} ≤ {TIGHT_FACTOR} \
             (book design: γ* = {:.4}, true peak {:.6}, ratio {:.2})",
            t.tight.certified, t.tight.true_peak, t.tight.ratio, t.main.certified, t.main.true_peak, t.main.ratio
        ),
    );
}

/// The check of the vertex error poles: in the disk, and faster than the
/// plant's at every vertex (the model with `L = 0` has the plant's poles,
/// which lie in the disk too, so the disk alone cannot fail for it;
/// docs/theory/ch3.md#pole-check).
pub(super) fn check_poles(out: &mut ChapterOutput, poles: &VertexPoles) {
    let (vertex_poles, open_vertex) = (&poles.error, &poles.open);
    out.check(
        "observer_vertex_poles_in_disk_and_faster_than_plant",
        poles.in_disk && poles.faster_count == poles.error.len(),
        format!(
            "slowest error pole per vertex {:?} vs plant {:?} (1/s), all in the disk |λ + {DISK}| < {DISK}; faster than the plant at {} of 3 vertices \
             (L = 0: the plant's poles, in the disk as well, faster at none)",
            vertex_poles.iter().map(|p| p.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max)).map(|x| (x * 10.0).round() / 10.0).collect::<Vec<_>>(),
            open_vertex.iter().map(|p| p.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max)).map(|x| (x * 10.0).round() / 10.0).collect::<Vec<_>>(),
            poles.faster_count
        ),
    );
}
