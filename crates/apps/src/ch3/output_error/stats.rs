//! The statistics around the fit (docs/theory/ch3.md#output-error): the
//! usable segments of a log, the model-free noise estimate, the
//! residual autocorrelation and the autocorrelation-robust (Newey–West)
//! covariance.

use faer::Mat;

/// Contiguous runs of rows with `vx ≥ v_min` lasting at least `min_len`
/// seconds, as row ranges.
pub fn segments(t: &[f64], vx: &[f64], v_min: f64, min_len: f64) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for k in 0..=t.len() {
        let ok = k < t.len() && vx[k] >= v_min;
        match (ok, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                if k - s >= 2 && t[k - 1] - t[s] >= min_len {
                    out.push(s..k);
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// The noise variance of a sampled smooth signal plus white noise from
/// its second differences: `E[(y_{k+1} − 2y_k + y_{k−1})²] = 6σ²` for white
/// noise (the smooth part's curvature is negligible at the sample rate).
pub fn second_difference_variance(y: &[f64], segs: &[std::ops::Range<usize>]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for seg in segs {
        for k in seg.start + 1..seg.end.saturating_sub(1) {
            let d = y[k + 1] - 2.0 * y[k] + y[k - 1];
            s += d * d;
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        s / (6.0 * n as f64)
    }
}

/// RMS of `y − mean(y)` over the rows of `segs`.
pub fn rms_deviation(y: &[f64], segs: &[std::ops::Range<usize>]) -> f64 {
    let vals: Vec<f64> = segs
        .iter()
        .flat_map(|s| y[s.clone()].iter().copied())
        .collect();
    let n = vals.len().max(1) as f64;
    let mean = vals.iter().sum::<f64>() / n;
    (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// The autocorrelation of `e` at lag `l` (0 when `e` is constant).
pub fn autocorrelation(e: &[f64], l: usize) -> f64 {
    let n = e.len();
    if l >= n {
        return 0.0;
    }
    let mean = e.iter().sum::<f64>() / n as f64;
    let c0: f64 = e.iter().map(|v| (v - mean).powi(2)).sum();
    if c0 <= 0.0 {
        return 0.0;
    }
    let cl: f64 = (0..n - l).map(|k| (e[k] - mean) * (e[k + l] - mean)).sum();
    cl / c0
}

/// The Bartlett lag of the Newey–West estimate: the first lag at which
/// the autocorrelation of every residual sequence of `seqs` is below 0.05,
/// at most a quarter of the shortest sequence.
pub fn bartlett_lag(seqs: &[&[f64]]) -> usize {
    let cap = seqs.iter().map(|s| s.len() / 4).min().unwrap_or(0).max(1);
    (1..=cap)
        .find(|&l| seqs.iter().all(|s| autocorrelation(s, l).abs() < 0.05))
        .unwrap_or(cap)
}

/// `H⁻¹ S H⁻¹` with `S = Σ_{|l|≤L} (1 − |l|/(L+1)) Σ_k g_k g_{k+l}ᵀ`, the
/// scores `g_k = Σ_rows∈k J_rowᵀ e_row` grouped by sample (`groups[k]`
/// lists the residual rows of sample `k`, in time order within each
/// segment; lags do not cross segments: `seg_of[k]`).
pub fn newey_west(
    h_inv: &Mat<f64>,
    jac: &Mat<f64>,
    e: &[f64],
    groups: &[Vec<usize>],
    seg_of: &[usize],
    lag: usize,
) -> Mat<f64> {
    let q = jac.ncols();
    let scores: Vec<Vec<f64>> = groups
        .iter()
        .map(|rows| {
            (0..q)
                .map(|j| rows.iter().map(|&i| jac[(i, j)] * e[i]).sum())
                .collect()
        })
        .collect();
    let mut s = Mat::<f64>::zeros(q, q);
    for (k, gk) in scores.iter().enumerate() {
        for l in 0..=lag {
            let Some(gl) = scores.get(k + l) else { break };
            if seg_of[k + l] != seg_of[k] {
                break;
            }
            let w = 1.0 - l as f64 / (lag + 1) as f64;
            for a in 0..q {
                for b in 0..q {
                    let v = gk[a] * gl[b];
                    if l == 0 {
                        s[(a, b)] += v;
                    } else {
                        s[(a, b)] += w * v;
                        s[(b, a)] += w * v;
                    }
                }
            }
        }
    }
    h_inv * &s * h_inv
}

/// `fit = 1 − ‖y − ŷ‖₂ / ‖y − mean(y)‖₂` (1: perfect, 0: no better than the mean).
pub fn fit(measured: &[f64], model: &[f64]) -> f64 {
    super::super::identification::fit(measured, model)
}

/// RMS of `a − b`.
pub fn rms_error(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().max(1) as f64;
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn segments_keep_long_enough_runs_above_the_speed() {
        let t: Vec<f64> = (0..100).map(|k| 0.1 * k as f64).collect();
        let vx: Vec<f64> = (0..100)
            .map(|k| {
                if (10..40).contains(&k) || (50..55).contains(&k) || k >= 70 {
                    5.0
                } else {
                    1.0
                }
            })
            .collect();
        assert_eq!(segments(&t, &vx, 3.0, 1.0), vec![10..40, 70..100]);
    }

    #[test]
    fn second_differences_recover_the_variance_of_white_noise_on_a_smooth_signal() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let n = 20_000;
        let y: Vec<f64> = (0..n)
            .map(|k| (0.01 * k as f64).sin() + 0.01 * (rng.gen::<f64>() - 0.5) * 12f64.sqrt())
            .collect();
        let v = second_difference_variance(&y, std::slice::from_ref(&(0..n)));
        assert!((v / 1e-4 - 1.0).abs() < 0.05, "{v}");
    }

    #[test]
    fn the_autocorrelation_of_an_ar1_sequence_is_its_coefficient() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut e = vec![0.0f64; 50_000];
        for k in 1..e.len() {
            e[k] = 0.8 * e[k - 1] + rng.gen::<f64>() - 0.5;
        }
        assert!((autocorrelation(&e, 1) - 0.8).abs() < 0.01);
        assert!((autocorrelation(&e, 2) - 0.64).abs() < 0.02);
        // 0.8^l < 0.05 first at l = 14.
        assert!((13..=16).contains(&bartlett_lag(&[&e])));
    }
}
