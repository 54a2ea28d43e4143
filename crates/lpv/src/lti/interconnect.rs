//! Series, parallel and feedback interconnections (python-control's
//! `series`, `parallel`, `feedback`).

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::error::LtiError;
use super::state_space::StateSpace;

/// `[[a, b], [c, d]]` from four blocks.
fn blocks(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Mat<f64> {
    let (r1, c1) = (a.nrows(), a.ncols());
    Mat::from_fn(r1 + c.nrows(), c1 + b.ncols(), |i, j| {
        match (i < r1, j < c1) {
            (true, true) => a[(i, j)],
            (true, false) => b[(i, j - c1)],
            (false, true) => c[(i - r1, j)],
            (false, false) => d[(i - r1, j - c1)],
        }
    })
}

fn same_domain(g1: &StateSpace, g2: &StateSpace, operation: &'static str) -> Result<(), LtiError> {
    if g1.time_domain() == g2.time_domain() {
        Ok(())
    } else {
        Err(LtiError::TimeDomainMismatch { operation })
    }
}

fn dims_agree(
    field: &'static str,
    got: (usize, usize),
    want: (usize, usize),
) -> Result<(), LtiError> {
    if got == want {
        Ok(())
    } else {
        Err(LtiError::Shape {
            field,
            rows: got.0,
            cols: got.1,
            expected: format!("{}×{}", want.0, want.1),
        })
    }
}

impl StateSpace {
    /// `G₂ G₁`: the output of `self` (= G₁) drives `g2`; state `[x₁; x₂]`,
    ///
    /// ```text
    ///   A = [[A₁, 0], [B₂C₁, A₂]],  B = [B₁; B₂D₁],  C = [D₂C₁, C₂],  D = D₂D₁.
    /// ```
    pub fn series(&self, g2: &StateSpace) -> Result<StateSpace, LtiError> {
        same_domain(self, g2, "series")?;
        dims_agree(
            "D of the second system (inputs = outputs of the first)",
            (g2.noutputs(), g2.ninputs()),
            (g2.noutputs(), self.noutputs()),
        )?;
        let (n1, n2) = (self.nstates(), g2.nstates());
        let a = blocks(self.a(), &Mat::zeros(n1, n2), &(g2.b() * self.c()), g2.a());
        let b = blocks(
            self.b(),
            &Mat::zeros(n1, 0),
            &(g2.b() * self.d()),
            &Mat::zeros(n2, 0),
        );
        let c = blocks(
            &(g2.d() * self.c()),
            g2.c(),
            &Mat::zeros(0, n1),
            &Mat::zeros(0, n2),
        );
        StateSpace::with_time_domain(a, b, c, g2.d() * self.d(), self.time_domain())
    }

    /// `G₁ + G₂` (same inputs, outputs added).
    pub fn parallel(&self, g2: &StateSpace) -> Result<StateSpace, LtiError> {
        same_domain(self, g2, "parallel")?;
        dims_agree(
            "D of the second system",
            (g2.noutputs(), g2.ninputs()),
            (self.noutputs(), self.ninputs()),
        )?;
        let (n1, n2) = (self.nstates(), g2.nstates());
        let a = blocks(self.a(), &Mat::zeros(n1, n2), &Mat::zeros(n2, n1), g2.a());
        let b = blocks(self.b(), &Mat::zeros(n1, 0), g2.b(), &Mat::zeros(n2, 0));
        let c = blocks(self.c(), g2.c(), &Mat::zeros(0, n1), &Mat::zeros(0, n2));
        StateSpace::with_time_domain(a, b, c, self.d() + g2.d(), self.time_domain())
    }

    /// Negative feedback `y = G₁ e`, `e = r − G₂ y`: the system from `r` to
    /// `y`, `G₁ (I + G₂ G₁)⁻¹`.  With `E = (I + D₂D₁)⁻¹`, `F = (I + D₁D₂)⁻¹`:
    ///
    /// ```text
    ///   A = [[A₁ − B₁ E D₂ C₁, −B₁ E C₂], [B₂ F C₁, A₂ − B₂ F D₁ C₂]],
    ///   B = [B₁ E; B₂ F D₁],  C = [F C₁, −F D₁ C₂],  D = F D₁.
    /// ```
    ///
    /// Errors with [`LtiError::IllPosedFeedback`] if `I + D₁D₂` is singular.
    pub fn feedback(&self, g2: &StateSpace) -> Result<StateSpace, LtiError> {
        same_domain(self, g2, "feedback")?;
        dims_agree(
            "D of the feedback system",
            (g2.noutputs(), g2.ninputs()),
            (self.ninputs(), self.noutputs()),
        )?;
        let (p, m) = (self.noutputs(), self.ninputs());
        let (d1, d2) = (self.d(), g2.d());
        let inv = |x: Mat<f64>| -> Result<Mat<f64>, LtiError> {
            let k = x.nrows();
            let y = x.partial_piv_lu().solve(Mat::<f64>::identity(k, k));
            let ok = (0..k).all(|j| (0..k).all(|i| y[(i, j)].is_finite()));
            let resid = (&x * &y - Mat::<f64>::identity(k, k)).norm_max();
            if ok && resid < 1e-8 {
                Ok(y)
            } else {
                Err(LtiError::IllPosedFeedback)
            }
        };
        let e = inv(Mat::<f64>::identity(m, m) + d2 * d1)?;
        let f = inv(Mat::<f64>::identity(p, p) + d1 * d2)?;
        let (a1, b1, c1) = (self.a(), self.b(), self.c());
        let (a2, b2, c2) = (g2.a(), g2.b(), g2.c());
        let a = blocks(
            &(a1 - b1 * &e * d2 * c1),
            &(-(b1 * &e * c2)),
            &(b2 * &f * c1),
            &(a2 - b2 * &f * d1 * c2),
        );
        let b = blocks(
            &(b1 * &e),
            &Mat::zeros(a1.nrows(), 0),
            &(b2 * &f * d1),
            &Mat::zeros(a2.nrows(), 0),
        );
        let c = blocks(
            &(&f * c1),
            &(-(&f * d1 * c2)),
            &Mat::zeros(0, a1.nrows()),
            &Mat::zeros(0, a2.nrows()),
        );
        StateSpace::with_time_domain(a, b, c, &f * d1, self.time_domain())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::ss;
    use faer::c64;

    fn close(x: &Mat<c64>, y: &Mat<c64>) -> bool {
        (0..x.nrows()).all(|i| {
            (0..x.ncols())
                .all(|j| (x[(i, j)] - y[(i, j)]).norm() < 1e-12 * (1.0 + y[(i, j)].norm()))
        })
    }

    fn g1() -> StateSpace {
        ss(
            &[[0.0, 1.0], [-2.0, -0.5]],
            &[[0.0], [1.0]],
            &[[1.0, 0.3]],
            &[[0.2]],
        )
        .unwrap()
    }
    fn g2() -> StateSpace {
        ss(&[[-3.0]], &[[2.0]], &[[1.5]], &[[0.1]]).unwrap()
    }

    #[test]
    fn interconnections_match_products_of_frequency_responses() {
        // Independent truth: G(jω) algebra on the transfer values.
        for w in [0.0, 0.3, 1.4, 7.0] {
            let (x, y) = (g1().freqresp(w).unwrap(), g2().freqresp(w).unwrap());
            let s = g1().series(&g2()).unwrap().freqresp(w).unwrap();
            assert!(close(&s, &(&y * &x)));
            let p = g1().parallel(&g2()).unwrap().freqresp(w).unwrap();
            assert!(close(&p, &(&x + &y)));
            let f = g1().feedback(&g2()).unwrap().freqresp(w).unwrap();
            let one = c64::new(1.0, 0.0);
            let want = x[(0, 0)] / (one + y[(0, 0)] * x[(0, 0)]);
            assert!((f[(0, 0)] - want).norm() < 1e-12 * (1.0 + want.norm()));
        }
    }

    #[test]
    fn ill_posed_feedback_and_shape_errors() {
        let minus_one = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| -1.0)).unwrap();
        let one = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 1.0)).unwrap();
        assert_eq!(
            one.feedback(&minus_one).unwrap_err(),
            LtiError::IllPosedFeedback
        );
        let two_out = StateSpace::static_gain(Mat::zeros(2, 1)).unwrap();
        assert!(matches!(two_out.series(&g2()), Err(LtiError::Shape { .. })));
    }
}
