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
        /// Name of the matrix (`a`, `b`, `c` or `d`).
        field: &'static str,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// The shape it should have, e.g. "4×2".
        expected: String,
    },
    /// A matrix entry is NaN or infinite.
    #[error("matrix `{field}` has the non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        /// Name of the matrix.
        field: &'static str,
        /// 0-based row of the entry.
        row: usize,
        /// 0-based column of the entry.
        col: usize,
        /// The entry, NaN or ±∞.
        value: f64,
    },
    /// The sample time of a discrete-time system is not finite and positive.
    #[error("sample time must be finite and positive, got {0}")]
    SampleTime(f64),
    /// The operation exists for continuous-time systems only (for now).
    #[error("{operation} is implemented for continuous-time systems only")]
    DiscreteTime {
        /// The operation that was asked of a discrete-time system.
        operation: &'static str,
    },
    /// A frequency is negative or not a number.
    #[error("frequency `{field}` must be finite and ≥ 0 (or +∞ where allowed), got {value}")]
    Frequency {
        /// Name of the argument.
        field: &'static str,
        /// The rejected frequency (rad/s).
        value: f64,
    },
    /// A frequency band with `low > high`.
    #[error("frequency band [{low}, {high}] is empty: need low ≤ high")]
    Band {
        /// Lower edge (rad/s).
        low: f64,
        /// Upper edge (rad/s).
        high: f64,
    },
    /// `jωI − A` is singular: `A` has an eigenvalue at `jω`.
    #[error("jωI − A is singular at ω = {omega}: the system has a pole on the imaginary axis")]
    SingularResolvent {
        /// The frequency ω (rad/s) at which the resolvent was evaluated.
        omega: f64,
    },
    /// `A` has an eigenvalue on the imaginary axis, so σ_max(G(jω)) is unbounded.
    #[error("A has the eigenvalue {re:+e}{im:+e}i on the imaginary axis: the frequency response is unbounded")]
    ImaginaryAxisPole {
        /// Real part of the eigenvalue (≈ 0).
        re: f64,
        /// Imaginary part of the eigenvalue, the frequency of the pole (rad/s).
        im: f64,
    },
    /// An eigenvalue or singular value iteration of faer did not converge.
    #[error("{what} did not converge")]
    NoConvergence {
        /// The decomposition that failed (e.g. "Schur decomposition of A").
        what: &'static str,
    },
    /// `γ` is (to working precision) a singular value of `D`, so
    /// `R = γ²I − DᵀD` is singular and the Hamiltonian `H(γ)` is undefined.
    #[error("γ = {gamma} is a singular value of D: R = γ²I − DᵀD is singular, H(γ) is undefined")]
    HamiltonianUndefined {
        /// The level γ tried.
        gamma: f64,
    },
    /// The Lyapunov operator X ↦ AX + XAᵀ is singular (λᵢ(A) + λⱼ(A) = 0 for some i, j).
    #[error(
        "the Lyapunov equation has no unique solution: λᵢ(A) + λⱼ(A) ≈ 0 (residual {residual:e})"
    )]
    LyapunovSingular {
        /// Relative residual ‖AX + XAᵀ + Q‖ / (2‖A‖‖X‖ + ‖Q‖) of the computed solution
        /// (+∞ when a zero pivot stopped the solve).
        residual: f64,
    },
    /// The Riccati equation has no stabilising solution (or it could not be
    /// computed reliably); `reason` says which check failed.
    #[error("the Riccati equation has no stabilising solution: {reason}")]
    RiccatiNoStabilizingSolution {
        /// The check that failed.
        reason: &'static str,
    },
    /// `I + D₁D₂` of a feedback interconnection is singular (algebraic loop).
    #[error("the feedback loop is ill-posed: I + D₁·D₂ is singular")]
    IllPosedFeedback,
    /// Two systems of an interconnection live in different time domains.
    #[error("{operation}: the systems have different time domains")]
    TimeDomainMismatch {
        /// The interconnection (series, parallel, feedback).
        operation: &'static str,
    },
    /// The problem is too large for a dense method.
    #[error("{what} of order {n} exceeds the limit {max} of the dense method")]
    TooLarge {
        /// The computation.
        what: &'static str,
        /// The order of the problem.
        n: usize,
        /// The largest order the dense method accepts.
        max: usize,
    },
}
