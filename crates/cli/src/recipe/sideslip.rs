//! The sideslip observers `replay` and `simulate` step (a Luenberger or a
//! sliding-mode observer of `[β, r]` with the yaw rate as output), and the
//! observer of an observer-based feedback with the speed measurement that
//! schedules it.

use lpvev_rt::RtError;
use lpvev_vehicle::sensors::Measurement;

use crate::recipe::design_file::NX;

/// A sideslip observer with the estimate `x̂ = [β̂, r̂]` and the measured
/// yaw rate as output, as `replay` and `simulate` run it: the Luenberger
/// observers of chapters 1 and 3 ([`crate::recipe::bicycle::online::OnlineObserver`]) and the chapter-2
/// sliding-mode observer ([`crate::recipe::sliding_mode_observer::online::OnlineSmo`]).
pub trait SideslipObserver {
    /// `x̂ = [β̂, r̂]`.
    fn estimate(&self) -> [f64; NX];
    /// `C x̂` (the estimated yaw rate).
    fn output(&self) -> f64;
    /// One exact step over the interval `h` (in s) with the measured speed
    /// `vx`, yaw moment `M_z`, steering angle `δ` and yaw rate `y` held:
    /// `(innovation y − C x̂, switching gain κ)` (`κ = 0` for a Luenberger
    /// observer).  Errors leave `x̂` unchanged.
    fn advance(
        &mut self,
        vx: f64,
        mz: f64,
        delta: f64,
        y: f64,
        h: f64,
    ) -> Result<(f64, f64), RtError>;
}

/// The observer of an observer-based feedback and the speed measurement
/// that schedules it.
pub type LoopObserver = (Box<dyn SideslipObserver>, fn(&Measurement) -> f64);
