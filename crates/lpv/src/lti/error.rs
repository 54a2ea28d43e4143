//! Errors of the LTI toolkit.

/// Everything that can go wrong building or analysing an LTI system.
///
/// Input errors name the offending field and the value or shape found, so a
/// message can be shown to a user as is.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LtiError {
    /// A state-space matrix has the wrong shape.
    #[error("state-space matrix `{field}` is {rows}×{cols}, expected {expected}")]
    Shape {
        field: &'static str,
        rows: usize,
        cols: usize,
        expected: String,
    },
    /// A matrix entry is NaN or infinite.
    #[error("matrix `{field}` has the non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        field: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// The sample time of a discrete-time system is not finite and positive.
    #[error("sample time must be finite and positive, got {0}")]
    SampleTime(f64),
    /// The operation exists for continuous-time systems only (for now).
    #[error("{operation} is implemented for continuous-time systems only")]
    DiscreteTime { operation: &'static str },
    /// A frequency is negative or not a number.
    #[error("frequency `{field}` must be finite and ≥ 0 (or +∞ where allowed), got {value}")]
    Frequency { field: &'static str, value: f64 },
    /// A frequency band with `low > high`.
    #[error("frequency band [{low}, {high}] is empty: need low ≤ high")]
    Band { low: f64, high: f64 },
    /// `jωI − A` is singular: `A` has an eigenvalue at `jω`.
    #[error("jωI − A is singular at ω = {omega}: the system has a pole on the imaginary axis")]
    SingularResolvent { omega: f64 },
    /// `A` has an eigenvalue on the imaginary axis, so σ_max(G(jω)) is unbounded.
    #[error("A has the eigenvalue {re:+e}{im:+e}i on the imaginary axis: the frequency response is unbounded")]
    ImaginaryAxisPole { re: f64, im: f64 },
    /// An eigenvalue or singular value iteration of faer did not converge.
    #[error("{what} did not converge")]
    NoConvergence { what: &'static str },
    /// `γ` is (to working precision) a singular value of `D`, so
    /// `R = γ²I − DᵀD` is singular and the Hamiltonian `H(γ)` is undefined.
    #[error("γ = {gamma} is a singular value of D: R = γ²I − DᵀD is singular, H(γ) is undefined")]
    HamiltonianUndefined { gamma: f64 },
    /// The Lyapunov operator X ↦ AX + XAᵀ is singular (λᵢ(A) + λⱼ(A) = 0 for some i, j).
    #[error(
        "the Lyapunov equation has no unique solution: λᵢ(A) + λⱼ(A) ≈ 0 (residual {residual:e})"
    )]
    LyapunovSingular { residual: f64 },
    /// The Riccati equation has no stabilising solution (or it could not be
    /// computed reliably); `reason` says which check failed.
    #[error("the Riccati equation has no stabilising solution: {reason}")]
    RiccatiNoStabilizingSolution { reason: &'static str },
    /// `I + D₁D₂` of a feedback interconnection is singular (algebraic loop).
    #[error("the feedback loop is ill-posed: I + D₁·D₂ is singular")]
    IllPosedFeedback,
    /// Two systems of an interconnection live in different time domains.
    #[error("{operation}: the systems have different time domains")]
    TimeDomainMismatch { operation: &'static str },
    /// The problem is too large for a dense method.
    #[error("{what} of order {n} exceeds the limit {max} of the dense method")]
    TooLarge {
        what: &'static str,
        n: usize,
        max: usize,
    },
}
