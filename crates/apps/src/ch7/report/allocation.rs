//! Verify the allocation: the closed form (7.48) against a QP minimiser of
//! (7.44) on random cases, the demands of T7-09, the slip-circle weights
//! of T7-10, and the bounded allocation against a box-constrained
//! minimiser (the random cases share one seeded generator, in this order).

use lpvev_rt::allocation::{
    allocate, allocate_bounded, feasible_demand, load_fractions, AllocationParams,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::ch7::allocation_check;
use crate::ch7::model::DesignData;
use crate::{AppError, ChapterOutput};

/// The allocation numbers reported in `summary.json`.
pub(super) struct AllocationStep {
    /// Geometry and weights.
    pub(super) ap: AllocationParams<f64>,
    /// Largest relative difference (7.48) vs QP.
    pub(super) qp_err: f64,
    /// Random cases of that comparison.
    pub(super) cases: usize,
    /// T7-09: `Σ F_x` and `M_z`.
    pub(super) sum709: f64,
    /// T7-09: `M_z`.
    pub(super) mz709: f64,
    /// T7-10: the forces at `ψ₃ = 0.2`.
    pub(super) f710_02: [f64; 4],
    /// T7-10: `Σ F_x` per `ψ₃`.
    pub(super) sums: Vec<f64>,
    /// Largest relative difference bounded allocation vs box minimiser.
    pub(super) box_err: f64,
    /// Random cases of that comparison.
    pub(super) box_cases: usize,
}

/// Runs the allocation checks.
pub(super) fn allocation(
    out: &mut ChapterOutput,
    data: &DesignData,
    quick: bool,
) -> Result<AllocationStep, AppError> {
    let ap = AllocationParams::new(
        data.ls,
        data.lf,
        data.lr,
        data.h_cg,
        [0.0768; 4],
        [0.359, 0.359, 0.319, 0.319],
    );
    let mut rng = StdRng::seed_from_u64(7);
    let mut step = unbounded(out, data, ap, &mut rng, quick)?;
    let (box_err, box_cases) = bounded(out, &ap, &mut rng, quick)?;
    step.box_err = box_err;
    step.box_cases = box_cases;
    Ok(step)
}

/// (7.48) against the QP, T7-09 and T7-10.
fn unbounded(
    out: &mut ChapterOutput,
    data: &DesignData,
    ap: AllocationParams<f64>,
    rng: &mut StdRng,
    quick: bool,
) -> Result<AllocationStep, AppError> {
    let cases = if quick { 300 } else { 1000 };
    let mut qp_err = 0.0f64;
    for _ in 0..cases {
        let f_d = rng.gen_range(-6000.0..3000.0);
        let m_z = rng.gen_range(-3000.0..3000.0);
        let c = load_fractions(&ap, rng.gen_range(-6.0..4.0), rng.gen_range(-6.0..6.0))
            .map_err(|e| AppError::Other(format!("load fractions: {e}")))?;
        let w: [f64; 4] = std::array::from_fn(|_| ap.w0 / rng.gen_range(0.05f64..1.0).powi(2));
        let cf = allocate(&ap, f_d, m_z, &c, &w)
            .map_err(|e| AppError::Other(format!("allocation: {e}")))?;
        let qp = allocation_check::minimise(&ap, f_d, m_z, &c, &w);
        let diff = (0..4).map(|i| (cf[i] - qp[i]).powi(2)).sum::<f64>().sqrt();
        let norm = qp.iter().map(|x| x * x).sum::<f64>().sqrt().max(1.0);
        qp_err = qp_err.max(diff / norm);
    }
    out.check(
        "allocation_equals_qp_minimiser",
        qp_err < 1e-9,
        format!("{cases} random cases: max ‖F_(7.48) − F_QP‖/‖F_QP‖ = {qp_err:.2e} (QP by finite-difference Newton on (7.44))"),
    );
    let w1 = [ap.w0; 4];
    let f709 = allocate(&ap, -4000.0, 1500.0, &[0.25; 4], &w1)
        .map_err(|e| AppError::Other(e.to_string()))?;
    let sum709: f64 = f709.iter().sum();
    let mz709 = data.ls * (-f709[0] + f709[1] - f709[2] + f709[3]);
    out.check(
        "allocation_meets_demands",
        (sum709 + 4000.0).abs() < 0.03 * 4000.0 && (mz709 - 1500.0).abs() < 0.03 * 1500.0,
        format!("F_D = −4000 N, M_z = 1500 N·m, ψ = 1: Σ F_x = {sum709:.1} N, M_z = {mz709:.1} N·m (prototype −3990, 1466)"),
    );
    let c710 = [0.27, 0.23, 0.27, 0.23];
    let mut fx3 = Vec::new();
    let mut sums = Vec::new();
    let mut f710_02 = [0.0; 4];
    for k in 0..=19 {
        let psi3 = 1.0 - 0.05 * k as f64;
        let mut w = [ap.w0; 4];
        w[2] = ap.w0 / (psi3 * psi3);
        let f = allocate(&ap, -4000.0, 1500.0, &c710, &w)
            .map_err(|e| AppError::Other(e.to_string()))?;
        if (psi3 - 0.2).abs() < 1e-9 {
            f710_02 = f;
        }
        fx3.push(f[2]);
        sums.push(f.iter().sum::<f64>());
    }
    let monotone = fx3.windows(2).all(|p| p[1].abs() <= p[0].abs());
    // ψ₃ ≥ 0.2 (the first 17 points); at the floor the sum drifts further.
    let sum_ok = sums[..17]
        .iter()
        .all(|s| (s + 4000.0).abs() < 0.02 * 4000.0);
    out.check(
        "allocation_slip_circle_moves_force",
        monotone && sum_ok,
        format!(
            "ψ₃: 1 → 0.05: |F_x3| {:.0} → {:.0} N monotone = {monotone}, Σ F_x within 2 % for ψ₃ ≥ 0.2 = {sum_ok} (at ψ₃ = 0.05: {:.0} N); at ψ₃ = 0.2: F_x1 = {:.0}, F_x3 = {:.0}, Σ = {:.0} N (prototype −2185, −687, −3950)",
            fx3[0].abs(),
            fx3[fx3.len() - 1].abs(),
            sums[sums.len() - 1],
            f710_02[0],
            f710_02[2],
            f710_02.iter().sum::<f64>()
        ),
    );
    Ok(AllocationStep {
        ap,
        qp_err,
        cases,
        sum709,
        mz709,
        f710_02,
        sums,
        box_err: 0.0,
        box_cases: 0,
    })
}

/// The bounded allocation against the box minimiser: `(max error, cases)`.
fn bounded(
    out: &mut ChapterOutput,
    ap: &AllocationParams<f64>,
    rng: &mut StdRng,
    quick: bool,
) -> Result<(f64, usize), AppError> {
    let mut box_err = 0.0f64;
    let mut demand_ok = true;
    let box_cases = if quick { 60 } else { 300 };
    for _ in 0..box_cases {
        let f_d = rng.gen_range(-6000.0..3000.0);
        let m_z = rng.gen_range(-3000.0..3000.0);
        let c = load_fractions(ap, rng.gen_range(-6.0..4.0), rng.gen_range(-6.0..6.0))
            .map_err(|e| AppError::Other(format!("load fractions: {e}")))?;
        let w: [f64; 4] = std::array::from_fn(|_| ap.w0 / rng.gen_range(0.05f64..1.0).powi(2));
        let lo: [f64; 4] = std::array::from_fn(|_| -rng.gen_range(0.0..1500.0));
        let hi: [f64; 4] = std::array::from_fn(|_| rng.gen_range(0.0..800.0));
        let (fd2, mz2) = feasible_demand(ap, f_d, m_z, &lo, &hi)
            .map_err(|e| AppError::Other(format!("feasible demand: {e}")))?;
        // the limited demand is met exactly by some forces in the box
        let d = mz2 / ap.ls;
        let (sr, sl) = (0.5 * (fd2 + d), 0.5 * (fd2 - d));
        let tol = 1e-9 * (1.0 + f_d.abs() + m_z.abs());
        demand_ok &= sl >= lo[0] + lo[2] - tol
            && sl <= hi[0] + hi[2] + tol
            && sr >= lo[1] + lo[3] - tol
            && sr <= hi[1] + hi[3] + tol;
        let x = allocate_bounded(ap, fd2, mz2, &c, &w, &lo, &hi)
            .map_err(|e| AppError::Other(format!("bounded allocation: {e}")))?;
        let y = allocation_check::minimise_box(ap, fd2, mz2, &c, &w, &lo, &hi);
        let diff = (0..4).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>().sqrt();
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt().max(1.0);
        box_err = box_err.max(diff / norm);
    }
    out.check(
        "bounded_allocation_equals_box_minimiser",
        box_err < 1e-6 && demand_ok,
        format!("{box_cases} random cases with random boxes: limited demands reachable in the box = {demand_ok}; max ‖F_box − F_FISTA‖/‖F_FISTA‖ = {box_err:.2e} (projected accelerated gradient on (7.44), 20 000 iterations)"),
    );
    Ok((box_err, box_cases))
}
