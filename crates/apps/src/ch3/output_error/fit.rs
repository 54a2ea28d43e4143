//! The weighted output-error residual with the linear parameters
//! projected out (variable projection), and its full Jacobian for the
//! covariance (docs/theory/ch3.md#output-error).
//!
//! Residual rows: for each segment, for each row `k`, the yaw-rate row
//! `w_r^{1/2}(r_m,k − r̂_k)`, with a lateral acceleration the row
//! `w_a^{1/2}(a_m,k − â_k)`, and with a measured sideslip the row
//! `w_β^{1/2}(β_m,k − β̂_k)` ([`Channel`]).  The outputs are affine in the linear
//! parameters `ξ = (x₀ per segment, b_δ, b_r, b_a)`:
//! `ŷ = y_δ(φ) + G(φ) ξ`; for a given `φ`, `ξ̂(φ)` is the weighted
//! least-squares solution and `e(φ) = z − G ξ̂`.

use faer::Mat;

use super::lm::{normal, solve};
use super::model::{responses, states, Physical, Responses};
use super::{Known, Record, Relaxation, Settings};

/// One measured output of the fit, in the order of its residual rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// The yaw rate.
    YawRate = 0,
    /// The lateral acceleration.
    LateralAcceleration = 1,
    /// The sideslip (a navigation system's, the book's Step 2).
    Sideslip = 2,
}

/// The measured data of channel `c` in `rec` (`None`: not in the log).
pub fn measured(rec: &Record, c: Channel) -> Option<&[f64]> {
    match c {
        Channel::YawRate => Some(&rec.r),
        Channel::LateralAcceleration => rec.ay.as_deref(),
        Channel::Sideslip => rec.beta.as_deref(),
    }
}

/// The channels of `rec`, in row order: the yaw rate, then the lateral
/// acceleration and the sideslip when the log has them.
pub fn channels(rec: &Record) -> Vec<Channel> {
    let mut c = vec![Channel::YawRate];
    if rec.ay.is_some() {
        c.push(Channel::LateralAcceleration);
    }
    if rec.beta.is_some() {
        c.push(Channel::Sideslip);
    }
    c
}

/// One identification problem on one log.
pub struct Problem<'a> {
    /// The log.
    pub rec: &'a Record,
    /// Known constants.
    pub known: &'a Known,
    /// Options.
    pub set: &'a Settings,
    /// The usable segments.
    pub segs: Vec<std::ops::Range<usize>>,
    /// Weights `[w_r, w_a, w_β]` (inverse noise variances), indexed by
    /// [`Channel`]; those of absent channels are unused.
    pub w: [f64; 3],
}

/// The assembled weighted data of one `φ`.
pub struct Assembled {
    /// `z = W^{1/2}(y_m − y_δ)`.
    pub z: Vec<f64>,
    /// `W^{1/2} G`, `rows × q`.
    pub g: Mat<f64>,
}

impl Problem<'_> {
    /// Whether the lateral acceleration is an output.
    pub fn uses_ay(&self) -> bool {
        self.rec.ay.is_some()
    }

    /// The channels of the log, in row order.
    pub fn channels(&self) -> Vec<Channel> {
        channels(self.rec)
    }

    /// The number of nonlinear parameters.
    pub fn n_phi(&self) -> usize {
        2 + usize::from(self.known.iz.is_none())
            + usize::from(self.set.relaxation == Relaxation::Fit)
    }

    /// The physical parameters of `φ = (ln c_f, ln c_r[, ln I_z][, ln σ])`.
    pub fn physical(&self, phi: &[f64]) -> Physical {
        let mut i = 2;
        let mut next = || {
            let v = phi[i].exp();
            i += 1;
            v
        };
        let iz = match self.known.iz {
            Some(iz) => iz,
            None => next(),
        };
        let sigma = match self.set.relaxation {
            Relaxation::None => 0.0,
            Relaxation::Known(s) => s,
            Relaxation::Fit => next(),
        };
        Physical {
            m: self.known.m,
            lf: self.known.lf,
            lr: self.known.lr,
            cf: phi[0].exp(),
            cr: phi[1].exp(),
            iz,
            sigma,
        }
    }

    /// The names of the linear parameters, in the column order of `G`.
    pub fn linear_names(&self, n: usize) -> Vec<String> {
        let mut names = Vec::new();
        for s in 0..self.segs.len() {
            for j in 0..n {
                names.push(format!("x0[{s}][{j}]"));
            }
        }
        let o = &self.set.offsets;
        for (on, name) in [
            (o.steering, "steering_offset"),
            (o.yaw_rate, "yaw_rate_offset"),
            (
                o.lateral_acceleration && self.uses_ay(),
                "lateral_acceleration_offset",
            ),
        ] {
            if on {
                names.push(name.into());
            }
        }
        names
    }

    /// The rows of each sample (`groups`), the segment of each sample, and
    /// the row index of each sample (for plotting).
    pub fn layout(&self) -> (Vec<Vec<usize>>, Vec<usize>, Vec<usize>) {
        let per = self.channels().len();
        let (mut groups, mut seg_of, mut samples) = (Vec::new(), Vec::new(), Vec::new());
        let mut row = 0;
        for (s, seg) in self.segs.iter().enumerate() {
            for k in seg.clone() {
                groups.push((row..row + per).collect());
                seg_of.push(s);
                samples.push(k);
                row += per;
            }
        }
        (groups, seg_of, samples)
    }

    /// `z` and `W^{1/2} G` at `φ` (`None` when the model is not finite).
    pub fn assemble(&self, p: &Physical) -> Option<Assembled> {
        let n = states(p);
        let chans = self.channels();
        let per = chans.len();
        let rows: usize = self.segs.iter().map(|s| s.len()).sum::<usize>() * per;
        let names = self.linear_names(n);
        let q = names.len();
        let o = &self.set.offsets;
        let col_db = n * self.segs.len();
        let col_br = col_db + usize::from(o.steering);
        let col_ba = col_br + usize::from(o.yaw_rate);
        let sw = self.w.map(f64::sqrt);
        let mut z = Vec::with_capacity(rows);
        let mut g = Mat::zeros(rows, q);
        let mut row = 0;
        let rec = self.rec;
        for (s, seg) in self.segs.iter().enumerate() {
            let resp: Responses =
                responses(p, &rec.t, &rec.vx, &rec.delta, seg.clone(), o.steering)?;
            let cols = resp.cols;
            for (i, k) in seg.clone().enumerate() {
                let base = i * cols;
                // One row per output: the weighted residual, the response
                // sensitivities of segment `s`, the steering offset's and
                // the output's own offset column.
                let mut push = |w: f64, y: f64, resp: &[f64], offset: Option<usize>| {
                    z.push(w * (y - resp[base]));
                    for j in 0..n {
                        g[(row, s * n + j)] = w * resp[base + 1 + j];
                    }
                    if o.steering {
                        g[(row, col_db)] = w * resp[base + 1 + n];
                    }
                    if let Some(c) = offset {
                        g[(row, c)] = w;
                    }
                    row += 1;
                };
                for &c in &chans {
                    let (model, offset) = match c {
                        Channel::YawRate => (&resp.r, o.yaw_rate.then_some(col_br)),
                        Channel::LateralAcceleration => {
                            (&resp.ay, o.lateral_acceleration.then_some(col_ba))
                        }
                        Channel::Sideslip => (&resp.beta, None),
                    };
                    if let Some(y) = measured(rec, c) {
                        push(sw[c as usize], y[k], model, offset);
                    }
                }
            }
        }
        z.iter()
            .all(|v| v.is_finite())
            .then_some(Assembled { z, g })
    }

    /// `ξ̂` minimising `‖z − G ξ‖` (column-scaled normal equations).
    pub fn project(a: &Assembled) -> Option<Vec<f64>> {
        let (gtg, gtz) = normal(&a.g, &a.z);
        let q = gtz.len();
        let d: Vec<f64> = (0..q).map(|i| gtg[(i, i)].sqrt().max(1e-300)).collect();
        let s = Mat::from_fn(q, q, |i, j| gtg[(i, j)] / (d[i] * d[j]));
        let rhs: Vec<f64> = (0..q).map(|i| gtz[i] / d[i]).collect();
        let y = solve(&s, &rhs)?;
        Some(y.iter().zip(&d).map(|(v, di)| v / di).collect())
    }

    /// `z − G ξ`.
    pub fn residual_at(a: &Assembled, xi: &[f64]) -> Vec<f64> {
        (0..a.z.len())
            .map(|i| a.z[i] - (0..xi.len()).map(|j| a.g[(i, j)] * xi[j]).sum::<f64>())
            .collect()
    }

    /// The projected residual `e(φ)`.
    pub fn residual(&self, phi: &[f64]) -> Option<Vec<f64>> {
        let a = self.assemble(&self.physical(phi))?;
        let xi = Self::project(&a)?;
        Some(Self::residual_at(&a, &xi))
    }

    /// The Jacobian of `e(φ, ξ) = z(φ) − G(φ) ξ` in `(φ, ξ)` at `(φ, ξ̂)`:
    /// central differences in `φ`, `−G` in `ξ`.
    pub fn full_jacobian(&self, phi: &[f64], xi: &[f64], h: f64) -> Option<Mat<f64>> {
        let f = |ph: &[f64]| {
            let a = self.assemble(&self.physical(ph))?;
            Some(Self::residual_at(&a, xi))
        };
        let a = self.assemble(&self.physical(phi))?;
        let jphi = super::lm::jacobian(&f, phi, a.z.len(), h)?;
        let (np, q) = (phi.len(), xi.len());
        Some(Mat::from_fn(a.z.len(), np + q, |i, j| {
            if j < np {
                jphi[(i, j)]
            } else {
                -a.g[(i, j - np)]
            }
        }))
    }
}
