//! Fault-detection residual and its evaluation (docs/theory/ch4.md#residual,
//! (4.18)–(4.20)):
//!
//! ```text
//!   r_k = V (y_k − C x̂_k) = V ν_k,
//!   J_k = (1/n) Σ_{m = k−n+1}^{k} ‖r_m‖²,   n = min(k, W)   (mean square)
//!   J_k = √(that)                                           (RMS)
//!   alarm  ⇔  k ≥ warm-up  and  J_k > J_th.
//! ```
//!
//! `W = 0` selects the growing window of the book, `n = k` (the discrete
//! form of `J(t) = (1/t) ∫₀ᵗ Rₑᵀ Rₑ dτ`: the `Δt` cancels).  The
//! default is the mean square (no root, docs/theory/ch4.md#c4-19); the decision is the same
//! for both forms if `J_th` is computed with the same form.
//!
//! **Errors leave the state unchanged**: a non-finite `ν` returns
//! [`RtError::NonFinite`], an overflowing `‖r‖²` [`RtError::Overflow`].
//! The running window sum is recomputed from the stored samples every `W`
//! samples, so rounding does not accumulate; with `W = 0` it is a plain
//! running sum (in `f32` prefer a finite window for long runs).

use crate::blend::Mat;
use crate::error::RtError;
use crate::real::{all_finite, Real};

/// Mean square or its root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluation {
    /// `J = mean ‖r‖²` (the default, docs/theory/ch4.md#residual).
    MeanSquare,
    /// `J = √(mean ‖r‖²)`.
    Rms,
}

/// One detector output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision<R: Real, const NR: usize> {
    /// The residual `r = V ν`.
    pub residual: [R; NR],
    /// The evaluation `J_k`.
    pub j: R,
    /// `k ≥ warm-up` and `J_k > J_th`.
    pub alarm: bool,
}

/// Residual weighting `V` (`NR × NY`), windowed evaluation over `W`
/// samples (`W = 0`: from the start) and threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detector<R: Real, const NR: usize, const NY: usize, const W: usize> {
    v: Mat<R, NR, NY>,
    threshold: R,
    warmup: u64,
    evaluation: Evaluation,
    window: [R; W],
    head: usize,
    sum: R,
    count: u64,
}

impl<R: Real, const NR: usize, const NY: usize, const W: usize> Detector<R, NR, NY, W> {
    /// `warmup` is the number of samples before an alarm may be raised
    /// (`t_w / Δt`, docs/theory/ch4.md#residual).  Errors ([`RtError::InvalidData`]) for a
    /// non-finite `V` or a negative or NaN `threshold` (`+∞` never alarms).
    pub fn new(
        v: Mat<R, NR, NY>,
        threshold: R,
        warmup: u64,
        evaluation: Evaluation,
    ) -> Result<Self, RtError> {
        if !(v.iter().all(|r| all_finite(r)) && threshold >= R::ZERO) {
            return Err(RtError::InvalidData);
        }
        Ok(Detector {
            v,
            threshold,
            warmup,
            evaluation,
            window: [R::ZERO; W],
            head: 0,
            sum: R::ZERO,
            count: 0,
        })
    }

    /// Samples seen so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.window = [R::ZERO; W];
        self.head = 0;
        self.sum = R::ZERO;
        self.count = 0;
    }

    /// `r = V ν` without touching the state.
    pub fn residual(&self, innovation: &[R; NY]) -> [R; NR] {
        let mut r = [R::ZERO; NR];
        for (ri, row) in r.iter_mut().zip(&self.v) {
            for (&vij, &nj) in row.iter().zip(innovation) {
                *ri += vij * nj;
            }
        }
        r
    }

    /// Adds the sample `ν_k = y_k − C x̂_k` (as returned by
    /// [`crate::observer::Observer::step`]) and decides.
    pub fn update(&mut self, innovation: &[R; NY]) -> Result<Decision<R, NR>, RtError> {
        if !all_finite(innovation) {
            return Err(RtError::NonFinite);
        }
        let r = self.residual(innovation);
        let mut q = R::ZERO;
        for &ri in &r {
            q += ri * ri;
        }
        if !q.is_finite() {
            return Err(RtError::Overflow);
        }
        let (sum, n) = if W == 0 {
            (self.sum + q, self.count.saturating_add(1))
        } else {
            let n = (self.count.saturating_add(1)).min(W as u64);
            (self.sum + q - self.window[self.head], n)
        };
        if !sum.is_finite() {
            return Err(RtError::Overflow);
        }
        self.sum = sum;
        self.count = self.count.saturating_add(1);
        if W > 0 {
            self.window[self.head] = q;
            self.head += 1;
            if self.head == W {
                self.head = 0;
                let mut s = R::ZERO;
                for &w in &self.window {
                    s += w;
                }
                self.sum = s;
            }
        }
        if self.sum < R::ZERO {
            self.sum = R::ZERO;
        }
        let ms = self.sum / R::from_f64(n as f64);
        let j = match self.evaluation {
            Evaluation::MeanSquare => ms,
            Evaluation::Rms => ms.sqrt(),
        };
        Ok(Decision {
            residual: r,
            j,
            alarm: self.count >= self.warmup && j > self.threshold,
        })
    }
}
