//! The limits of a design against a log's rate, shared by `design`,
//! `replay` and `simulate` (`crates/cli/SPECS.md`, "Stepping, sample rate
//! and scheduling range").
//!
//! **Pole-rate rule.**  `|λ|max` is the largest modulus of the eigenvalues
//! of the frozen observer error matrix `M(vx) = A(η) − L(η) C(η)` over
//! [`GRID`] speeds spaced evenly in `[v_min, v_max]` (the vertex speeds
//! included; for the chapter-2 observer `L = F(α̂)⁻¹ L̂(α̂)`, the
//! switching injection not counted).  The rule holds for a row interval
//! `h` when `|λ|max · h ≤ 1`, i.e. `h ≤ h_max = 1/|λ|max`.  Why `1`:
//! `replay` and `simulate` step the observer exactly for held inputs
//! (zero-order hold, `lpvev_rt::observer::Observer::step_exact`), so a
//! larger `h` is still stable; but the fastest mode then decays by more
//! than `e⁻¹` within one interval, so the estimate follows the held
//! samples (a staircase) rather than the continuous-time design whose
//! bandwidth and `γ*` were certified; and the exported explicit-Euler step
//! (`|1 + hλ| < 1` needs `h < 2|Re λ|/|λ|² ≤ 2/|λ|`) is within a factor 2
//! of instability.  What to do: log (or run the ECU task) at
//! `h ≤ h_max`, or redesign with a pole region that bounds `|λ|`
//! (chapter 3: a smaller `disk`).
//!
//! **Scheduling range.**  A row whose speed is outside `[v_min, v_max]`
//! (a zero or negative speed included) is run with the weights of the
//! nearest bound (`lpvev_rt::weights`); [`OutsideRange`] counts those rows
//! and the time they hold, and [`RangeMode`] chooses whether the error
//! metrics include them.

use serde::Serialize;

/// Speeds of the grid of [`PoleRate`].
pub const GRID: usize = 401;

/// The fastest frozen observer pole of a design and the largest interval
/// of the pole-rate rule (module doc).  Written to `design.json` under
/// `certificate.sample_rate` (every observer recipe) and to
/// `metrics.json` of `replay` and `simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoleRate {
    /// `|λ|max` in 1/s.
    pub fastest_pole_1ps: f64,
    /// The grid speed where it occurs, in m/s.
    pub at_speed_mps: f64,
    /// `h_max = 1/|λ|max`, in s.
    pub max_sample_period_s: f64,
}

/// Largest eigenvalue modulus of a 2 × 2 matrix (closed form).
pub fn fastest_pole(m: &[[f64; 2]; 2]) -> f64 {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc < 0.0 {
        // Complex pair: |λ|² = det.
        det.abs().sqrt()
    } else {
        let s = disc.sqrt();
        (0.5 * tr + s).abs().max((0.5 * tr - s).abs())
    }
}

/// The [`GRID`] speeds of `[lo, hi]` the pole rate is evaluated at (both
/// ends included).
pub fn grid(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (0..GRID).map(move |k| {
        if k + 1 == GRID {
            hi
        } else {
            lo + (hi - lo) * k as f64 / (GRID - 1) as f64
        }
    })
}

/// The fastest of the `(vx, |λ|max)` points (non-finite ones skipped);
/// `None` when no pole is faster than 0.
pub fn worst(points: impl Iterator<Item = (f64, f64)>) -> Option<PoleRate> {
    let (v, l) = points
        .filter(|p| p.1.is_finite())
        .fold(None, |best: Option<(f64, f64)>, p| match best {
            Some(b) if b.1 >= p.1 => Some(b),
            _ => Some(p),
        })?;
    (l > 0.0).then(|| PoleRate {
        fastest_pole_1ps: l,
        at_speed_mps: v,
        max_sample_period_s: 1.0 / l,
    })
}

/// The text `design` prints after the certificate line.
pub fn design_line(p: &PoleRate) -> String {
    format!(
        "fastest frozen observer pole |λ| = {:.4e} 1/s (at vx = {:.3} m/s): the estimate follows the continuous-time design for sample periods h ≤ 1/|λ| = {:.4e} s",
        p.fastest_pole_1ps, p.at_speed_mps, p.max_sample_period_s
    )
}

/// The warning of `replay`/`simulate` when an interval `h_largest` breaks
/// the rule, with `count` such intervals.
pub fn warning(p: &PoleRate, h_largest: f64, count: usize) -> String {
    format!(
        "warning: the design's fastest observer pole |λ| = {:.4e} 1/s (at vx = {:.3} m/s) is too fast for this rate: \
         {count} interval(s) exceed h_max = 1/|λ| = {:.4e} s (largest {h_largest} s, |λ|·h = {:.3}); \
         the observer is stepped exactly, but the estimate then follows the held samples rather than the \
         continuous-time design; log faster (h ≤ {:.4e} s) or redesign with a pole region that bounds |λ|",
        p.fastest_pole_1ps,
        p.at_speed_mps,
        p.max_sample_period_s,
        p.fastest_pole_1ps * h_largest,
        p.max_sample_period_s
    )
}

/// The metrics of the pole-rate rule for the intervals `h` (in s).
pub fn rate_metrics(
    p: &PoleRate,
    h: &[f64],
) -> (serde_json::Map<String, serde_json::Value>, Option<String>) {
    let largest = h.iter().copied().fold(0.0, f64::max);
    let count = h.iter().filter(|&&x| x > p.max_sample_period_s).count();
    let mut m = serde_json::Map::new();
    m.insert("fastest_pole_1ps".into(), p.fastest_pole_1ps.into());
    m.insert("max_sample_period_s".into(), p.max_sample_period_s.into());
    m.insert("largest_interval_s".into(), largest.into());
    m.insert("intervals_above_max_sample_period".into(), count.into());
    let w = (count > 0).then(|| warning(p, largest, count));
    (m, w)
}

/// Whether the error metrics include the rows outside the scheduling range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum RangeMode {
    /// Every row counts (default).
    #[default]
    Include,
    /// Rows outside `[v_min, v_max]` are left out of the error metrics.
    Exclude,
}

impl RangeMode {
    /// `"include"` or `"exclude"`.
    pub fn name(self) -> &'static str {
        match self {
            RangeMode::Include => "include",
            RangeMode::Exclude => "exclude",
        }
    }
}

/// The rows of a log (or the steps of a simulation) whose scheduling speed
/// is outside the design range.
#[derive(Clone, Debug, PartialEq)]
pub struct OutsideRange {
    /// Per row: outside `[v_min, v_max]` (or not finite).
    pub mask: Vec<bool>,
    /// Rows outside.
    pub rows: usize,
    /// `rows / total`.
    pub fraction: f64,
    /// `Σ (t_{k+1} − t_k)` over the rows `k` outside (the last row holds
    /// no interval), in s.
    pub time_s: f64,
    /// The range, in m/s.
    pub range: (f64, f64),
}

impl OutsideRange {
    /// Counts the rows of `vx` (time stamps `t`) outside `[lo, hi]`.
    pub fn count(t: &[f64], vx: &[f64], lo: f64, hi: f64) -> Self {
        let mask: Vec<bool> = vx.iter().map(|&v| !(v >= lo && v <= hi)).collect();
        let rows = mask.iter().filter(|&&m| m).count();
        let time_s = (0..t.len().saturating_sub(1))
            .filter(|&k| mask[k])
            .fold(0.0, |acc, k| acc + (t[k + 1] - t[k]));
        OutsideRange {
            fraction: rows as f64 / mask.len().max(1) as f64,
            mask,
            rows,
            time_s,
            range: (lo, hi),
        }
    }

    /// The metrics keys `outside_range_*` (`crates/cli/SPECS.md`).
    pub fn metrics(&self, mode: RangeMode) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        m.insert("outside_range_rows".into(), self.rows.into());
        m.insert("outside_range_fraction".into(), self.fraction.into());
        m.insert("outside_range_time_s".into(), self.time_s.into());
        m.insert("outside_range".into(), mode.name().into());
        m
    }

    /// The warning, when any row is outside.
    pub fn warning(&self, what: &str, mode: RangeMode) -> Option<String> {
        (self.rows > 0).then(|| {
            format!(
                "warning: {} of {} {what} ({:.2} %, {} s) have a speed outside the design's scheduling range [{}, {}] m/s \
                 (or ≤ 0); the observer ran them with the weights of the nearest bound; the error metrics {} them \
                 (--outside-range {})",
                self.rows,
                self.mask.len(),
                100.0 * self.fraction,
                self.time_s,
                self.range.0,
                self.range.1,
                match mode {
                    RangeMode::Include => "include",
                    RangeMode::Exclude => "leave out",
                },
                mode.name()
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fastest_pole_of_hand_cases() {
        // Real poles −3, −37 000: diag; complex pair −2 ± 5i: |λ| = √29.
        assert_eq!(fastest_pole(&[[-3.0, 0.0], [0.0, -37_000.0]]), 37_000.0);
        let m = [[-2.0, 5.0], [-5.0, -2.0]];
        assert!((fastest_pole(&m) - 29f64.sqrt()).abs() < 1e-12);
        // Triangular: the diagonal.
        assert!((fastest_pole(&[[-10.0, 3.0], [0.0, 4.0]]) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn outside_range_counts_rows_and_their_intervals() {
        let t = [0.0, 0.1, 0.3, 0.6, 1.0];
        let vx = [5.0, 0.0, -1.0, 40.0, 40.0];
        let o = OutsideRange::count(&t, &vx, 2.0, 30.0);
        assert_eq!(o.mask, vec![false, true, true, true, true]);
        assert_eq!(o.rows, 4);
        assert!((o.time_s - (0.2 + 0.3 + 0.4)).abs() < 1e-15);
        assert!(o.warning("rows", RangeMode::Include).is_some());
        assert!(OutsideRange::count(&t, &[5.0; 5], 2.0, 30.0)
            .warning("rows", RangeMode::Include)
            .is_none());
    }
}
