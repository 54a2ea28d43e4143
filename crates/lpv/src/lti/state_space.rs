//! Validated state-space models `ẋ = Ax + Bu, y = Cx + Du`.

use faer::Mat;

use super::error::LtiError;

/// Whether a model evolves in continuous or discrete time.
///
/// Only [`TimeDomain::Continuous`] is analysed so far; discrete-time models
/// can be built and carried around (e.g. for export) and the analysis
/// functions answer [`LtiError::DiscreteTime`] for them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeDomain {
    /// `ẋ(t) = A x(t) + B u(t)`.
    Continuous,
    /// `x[k+1] = A x[k] + B u[k]`, with sample time `sample_time` seconds.
    Discrete {
        /// The sample time `T > 0`, s.
        sample_time: f64,
    },
}

/// A linear time-invariant system in state-space form,
///
/// ```text
///   ẋ = A x + B u,    y = C x + D u,     A ∈ ℝⁿˣⁿ, B ∈ ℝⁿˣᵐ, C ∈ ℝᵖˣⁿ, D ∈ ℝᵖˣᵐ,
/// ```
///
/// with transfer matrix `G(s) = C (sI − A)⁻¹ B + D`.  The matrices are checked
/// once, at construction (shapes agree, every entry finite), so every method
/// can rely on them.  `n = 0` (a static gain) is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    time: TimeDomain,
}

impl StateSpace {
    /// A continuous-time system; errors name the field with the wrong shape
    /// or the non-finite entry.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self, LtiError> {
        Self::with_time_domain(a, b, c, d, TimeDomain::Continuous)
    }

    /// A discrete-time system with sample time `sample_time` > 0 seconds.
    pub fn new_discrete(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        sample_time: f64,
    ) -> Result<Self, LtiError> {
        Self::with_time_domain(a, b, c, d, TimeDomain::Discrete { sample_time })
    }

    /// A system in the given time domain.
    pub fn with_time_domain(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        time: TimeDomain,
    ) -> Result<Self, LtiError> {
        let n = a.nrows();
        let (p, m) = (d.nrows(), d.ncols());
        check_shape("A", &a, n, n, || format!("square ({n}×{n})"))?;
        check_shape("B", &b, n, m, || {
            format!("{n}×{m} (rows of A × columns of D)")
        })?;
        check_shape("C", &c, p, n, || {
            format!("{p}×{n} (rows of D × columns of A)")
        })?;
        for (field, mat) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check_finite(field, mat)?;
        }
        if let TimeDomain::Discrete { sample_time } = time {
            if !(sample_time.is_finite() && sample_time > 0.0) {
                return Err(LtiError::SampleTime(sample_time));
            }
        }
        Ok(StateSpace { a, b, c, d, time })
    }

    /// The static gain `y = D u` (no states).
    pub fn static_gain(d: Mat<f64>) -> Result<Self, LtiError> {
        let (p, m) = (d.nrows(), d.ncols());
        Self::new(Mat::zeros(0, 0), Mat::zeros(0, m), Mat::zeros(p, 0), d)
    }

    /// State matrix `A` (n × n).
    pub fn a(&self) -> &Mat<f64> {
        &self.a
    }
    /// Input matrix `B` (n × m).
    pub fn b(&self) -> &Mat<f64> {
        &self.b
    }
    /// Output matrix `C` (p × n).
    pub fn c(&self) -> &Mat<f64> {
        &self.c
    }
    /// Feedthrough matrix `D` (p × m).
    pub fn d(&self) -> &Mat<f64> {
        &self.d
    }
    /// Continuous or discrete time.
    pub fn time_domain(&self) -> TimeDomain {
        self.time
    }
    /// Number of states `n`.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs `m`.
    pub fn ninputs(&self) -> usize {
        self.d.ncols()
    }
    /// Number of outputs `p`.
    pub fn noutputs(&self) -> usize {
        self.d.nrows()
    }

    /// Errors unless the system is in continuous time.
    pub(crate) fn require_continuous(&self, operation: &'static str) -> Result<(), LtiError> {
        match self.time {
            TimeDomain::Continuous => Ok(()),
            TimeDomain::Discrete { .. } => Err(LtiError::DiscreteTime { operation }),
        }
    }
}

fn check_shape(
    field: &'static str,
    mat: &Mat<f64>,
    rows: usize,
    cols: usize,
    expected: impl FnOnce() -> String,
) -> Result<(), LtiError> {
    if mat.nrows() == rows && mat.ncols() == cols {
        Ok(())
    } else {
        Err(LtiError::Shape {
            field,
            rows: mat.nrows(),
            cols: mat.ncols(),
            expected: expected(),
        })
    }
}

/// Errors with the first non-finite entry of `mat`, naming `field`.
pub(crate) fn check_finite(field: &'static str, mat: &Mat<f64>) -> Result<(), LtiError> {
    for j in 0..mat.ncols() {
        for i in 0..mat.nrows() {
            let value = mat[(i, j)];
            if !value.is_finite() {
                return Err(LtiError::NonFinite {
                    field,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// A continuous-time system from the rows of its matrices, python-control's
/// `ss(A, B, C, D)`: `ss(&[[-1.0]], &[[1.0]], &[[1.0]], &[[0.0]])` is
/// `1/(s + 1)`.  Errors name the matrix with ragged rows, a wrong shape or
/// a non-finite entry.  (A system without states has empty `B` and `C`
/// whose shapes rows cannot express: use [`StateSpace::static_gain`].)
pub fn ss<RA, RB, RC, RD>(a: &[RA], b: &[RB], c: &[RC], d: &[RD]) -> Result<StateSpace, LtiError>
where
    RA: AsRef<[f64]>,
    RB: AsRef<[f64]>,
    RC: AsRef<[f64]>,
    RD: AsRef<[f64]>,
{
    StateSpace::new(
        mat_from_rows("A", a)?,
        mat_from_rows("B", b)?,
        mat_from_rows("C", c)?,
        mat_from_rows("D", d)?,
    )
}

/// A matrix from its rows; every row must have the same length.
///
/// Convenient for literals and for data read from files:
/// `mat_from_rows("A", &[[0.0, 1.0], [-2.0, -3.0]])`.
pub fn mat_from_rows<R: AsRef<[f64]>>(
    field: &'static str,
    rows: &[R],
) -> Result<Mat<f64>, LtiError> {
    let nrows = rows.len();
    let ncols = rows.first().map_or(0, |r| r.as_ref().len());
    for r in rows {
        if r.as_ref().len() != ncols {
            return Err(LtiError::Shape {
                field,
                rows: nrows,
                cols: r.as_ref().len(),
                expected: format!("every row of length {ncols}"),
            });
        }
    }
    let mat = Mat::from_fn(nrows, ncols, |i, j| rows[i].as_ref()[j]);
    check_finite(field, &mat)?;
    Ok(mat)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_checked_and_named() {
        let err = StateSpace::new(
            Mat::zeros(2, 2),
            Mat::zeros(3, 1),
            Mat::zeros(1, 2),
            Mat::zeros(1, 1),
        )
        .unwrap_err();
        assert!(matches!(
            err,
            LtiError::Shape {
                field: "B",
                rows: 3,
                cols: 1,
                ..
            }
        ));
        let err = StateSpace::new(
            Mat::zeros(2, 3),
            Mat::zeros(2, 1),
            Mat::zeros(1, 2),
            Mat::zeros(1, 1),
        )
        .unwrap_err();
        assert!(matches!(err, LtiError::Shape { field: "A", .. }));
        let err = StateSpace::new(
            Mat::zeros(2, 2),
            Mat::zeros(2, 1),
            Mat::zeros(2, 2),
            Mat::zeros(1, 1),
        )
        .unwrap_err();
        assert!(matches!(err, LtiError::Shape { field: "C", .. }));
    }

    #[test]
    fn non_finite_entries_are_rejected() {
        let mut c = Mat::zeros(1, 2);
        c[(0, 1)] = f64::NAN;
        let err =
            StateSpace::new(Mat::zeros(2, 2), Mat::zeros(2, 1), c, Mat::zeros(1, 1)).unwrap_err();
        assert!(matches!(
            err,
            LtiError::NonFinite {
                field: "C",
                row: 0,
                col: 1,
                ..
            }
        ));
        assert!(err.to_string().contains("`C`"));
    }

    #[test]
    fn sample_time_must_be_positive() {
        let err = StateSpace::new_discrete(
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            0.0,
        )
        .unwrap_err();
        assert_eq!(err, LtiError::SampleTime(0.0));
    }

    #[test]
    fn static_gain_has_no_states() {
        let g = StateSpace::static_gain(Mat::from_fn(2, 3, |i, j| (i + j) as f64)).unwrap();
        assert_eq!((g.nstates(), g.ninputs(), g.noutputs()), (0, 3, 2));
    }

    #[test]
    fn ragged_rows_are_rejected() {
        let err = mat_from_rows("A", &[vec![1.0, 2.0], vec![3.0]]).unwrap_err();
        assert!(matches!(err, LtiError::Shape { field: "A", .. }));
    }
}
