//! The sideslip observers `replay` and `simulate` step (a Luenberger or a
//! sliding-mode observer of `[β, r]` with the yaw rate, and possibly the
//! lateral acceleration, as outputs), and the
//! observer of an observer-based feedback with the speed measurement that
//! schedules it.

use lpvev_lpv::model::Measurement;
use lpvev_rt::RtError;
use lpvev_vehicle::sensors::Measurement as Sample;

use crate::recipe::design_file::NX;
use crate::recipe::measurements::{Sensed, MAX_OUTPUTS};

/// A sideslip observer with the estimate `x̂ = [β̂, r̂]` and the measured
/// outputs of its design ([`SideslipObserver::outputs`]: the yaw rate,
/// and the lateral acceleration where the design measures it), as
/// `replay` and `simulate` run it: the Luenberger observers of chapters
/// 1 and 3 ([`crate::recipe::bicycle::online::OnlineObserver`]) and the
/// chapter-2 sliding-mode observer
/// ([`crate::recipe::sliding_mode_observer::online::OnlineSmo`]).
/// Vectors of outputs hold the design's outputs first, in its order, and
/// zeros after them.
pub trait SideslipObserver {
    /// `x̂ = [β̂, r̂]`.
    fn estimate(&self) -> [f64; NX];
    /// The measured outputs of the design, in its order.
    fn outputs(&self) -> &[Measurement];
    /// `C(η) x̂ + D(η) u`: the outputs the observer expects at the speed
    /// `vx` with the yaw moment `mz` and the steering angle `delta`.
    fn predicted(&self, vx: f64, mz: f64, delta: f64) -> Result<[f64; MAX_OUTPUTS], RtError>;
    /// One exact step over the interval `h` (in s) with the measured speed
    /// `vx`, yaw moment `M_z`, steering angle `δ` and outputs `y` held:
    /// `(innovation y − C x̂ − D u, switching gain κ)` (`κ = 0` for a
    /// Luenberger observer).  Errors leave `x̂` unchanged; an output of
    /// the design missing from `y` is [`RtError::NonFinite`].
    fn advance(
        &mut self,
        vx: f64,
        mz: f64,
        delta: f64,
        y: &Sensed,
        h: f64,
    ) -> Result<([f64; MAX_OUTPUTS], f64), RtError>;
    /// The sideslip estimate of the inner observer of a kinematic blend
    /// ([`crate::recipe::kinematic::Kinematic`]), which
    /// [`SideslipObserver::estimate`] replaces by the blend's; `None` for
    /// an observer without a blend.
    fn anchor(&self) -> Option<f64> {
        None
    }
    /// Whether the observer corrects the lateral acceleration for the roll
    /// gravity online and so needs the measured roll rate
    /// ([`crate::recipe::kinematic`]).
    fn needs_roll_rate(&self) -> bool {
        false
    }
    /// Whether the observer's blend is anchored to a GNSS receiver
    /// ([`crate::recipe::gnss`]) and so takes its samples
    /// ([`Sensed::gnss`]).
    fn uses_gnss(&self) -> bool {
        false
    }
    /// Whether the GNSS receiver anchors the estimate now (a fused sample
    /// measured at most the timeout ago); `false` without a receiver.
    fn gnss_fresh(&self) -> bool {
        false
    }
    /// The accelerometer's `reading` corrected for the roll gravity as the
    /// next step will correct it (`None` without a correction, or for a
    /// non-finite reading).
    fn corrected_ay(&self, _reading: f64) -> Option<f64> {
        None
    }
}

/// The observer of an observer-based feedback and the speed measurement
/// that schedules it.
pub type LoopObserver = (Box<dyn SideslipObserver>, fn(&Sample) -> f64);
