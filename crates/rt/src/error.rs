//! The error flags of the runtime.  Every step function either succeeds
//! or returns one of these and leaves its state exactly as it was.

/// Why a runtime call did nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RtError {
    /// An input (measurement, parameter, weight or control) was NaN or ±∞.
    NonFinite,
    /// The result overflowed to ±∞ or NaN although the inputs were finite
    /// (e.g. a gain of 1e300 in f64, or 1e30 in f32).
    Overflow,
    /// The matrix to be solved is singular to working precision (a pivot
    /// `|u_kk| ≤ n ε max|F|`).
    Singular,
    /// Invalid constructor data: a range with `lower ≥ upper`, a speed
    /// range not `0 < v_min < v_max`, a vertex count `N ≠ 2ᵖ`, saturation
    /// bounds `lo > hi`, or non-finite data.
    InvalidData,
}

impl core::fmt::Display for RtError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            RtError::NonFinite => "non-finite input",
            RtError::Overflow => "result overflowed",
            RtError::Singular => "singular matrix",
            RtError::InvalidData => "invalid constructor data",
        })
    }
}
