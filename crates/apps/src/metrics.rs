//! The error measures the book reports.

/// Euclidean 2-norm `sqrt(Σ eᵢ²)` of samples.
pub fn norm2(e: &[f64]) -> f64 {
    e.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// ∞-norm `max |eᵢ|` of samples (NaN if any sample is NaN).
pub fn norm_inf(e: &[f64]) -> f64 {
    e.iter().fold(0.0f64, |m, v| {
        if v.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    })
}

/// Root mean square.
pub fn rms(e: &[f64]) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt()
}

/// Samples of `y(t)` at `t = 0, period, 2·period, …` taken from a trace on
/// an increasing time grid (the sample at or just after each instant).
pub fn sample_every(t: &[f64], y: &[f64], period: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut next = t.first().copied().unwrap_or(0.0);
    for (&ti, &yi) in t.iter().zip(y) {
        if ti + 1e-9 >= next {
            out.push(yi);
            next += period;
        }
    }
    out
}

/// Relative improvement `(reference − candidate) / reference` in percent.
pub fn improvement_percent(reference: f64, candidate: f64) -> f64 {
    100.0 * (reference - candidate) / reference
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        assert_eq!(norm2(&[3.0, 4.0]), 5.0);
        assert_eq!(norm_inf(&[-3.0, 2.0]), 3.0);
        assert!(norm_inf(&[1.0, f64::NAN]).is_nan());
        assert_eq!(rms(&[1.0, -1.0]), 1.0);
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let s = sample_every(&t, &t, 0.1);
        assert_eq!(s.len(), 11);
        assert!((s[10] - 1.0).abs() < 1e-12);
        assert_eq!(improvement_percent(2.0, 1.0), 50.0);
    }
}
