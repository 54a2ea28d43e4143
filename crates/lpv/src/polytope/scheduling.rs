//! Scheduling maps: measured parameters `θ` ↦ weights `η(θ)` on the unit
//! simplex, the vertex points they interpolate, and bounds on `η̇`.
//!
//! Every map names a *premise space* — the coordinates `ρ` in which the
//! model is affine (or multi-affine) — and the vertex points `ρ⁽ⁱ⁾` of a
//! polytope containing the reachable premises.  The weights satisfy
//! `ηᵢ ≥ 0`, `Σ ηᵢ = 1` and `Σ ηᵢ ρ⁽ⁱ⁾ = ρ̃(θ)`, where `ρ̃ = ρ(θ)` exactly
//! for the exact maps and within [`SchedulingMap::premise_error_bound`] for
//! the two approximate ones (docs/theory/ch1.md#polytope-two-vertex, #polytope-taylor).
//!
//! | map | θ | premises ρ | N | source |
//! |---|---|---|---|---|
//! | [`SchedulingMap::Single`] | — | — | 1 | an LTI system |
//! | [`SchedulingMap::Box`] | `θ ∈ ℝᵖ` | `θ` | `2ᵖ` | docs/theory/ch1.md#box-weights (multilinear / sector weights) |
//! | [`SchedulingMap::InverseSpeed`] | `vx` | `1/vx` | 2 | ch. 5 (5.18)–(5.19) |
//! | [`SchedulingMap::InverseSpeedRectangle`] | `vx` | `(1/vx, 1/vx²)` | 4 | docs/theory/ch1.md#polytope-rectangle, ch. 2 |
//! | [`SchedulingMap::InverseSpeedTrapezoid`] | `vx` | `(1/vx, 1/vx²)` | 4 | docs/theory/ch1.md#polytope-trapezoid |
//! | [`SchedulingMap::InverseSpeedTriangle`] | `vx` | `(1/vx, 1/vx²)` | 3 | docs/theory/ch1.md#polytope-triangle; ch. 3 chord polytope (3.4)–(3.6) |
//! | [`SchedulingMap::InverseSpeedTwoVertex`] | `vx` | `(1/vx, 1/vx²)` | 2 | docs/theory/ch1.md#polytope-two-vertex, approximate |
//! | [`SchedulingMap::Taylor`] | `vx` | `(1/vx, 1/vx²)` | 2 | (1.56)–(1.57), approximate |
//!
//! In the speed maps `a = 1/v_max`, `b = 1/v_min` and
//! `s = (1/vx − a)/(b − a) ∈ [0, 1]` (`s = 0` at `v_max`).

use crate::error::LpvError;

/// Relative slack allowed on `θ` outside its range before it is rejected
/// (rounding of a value read at the bound); inside the slack `θ` is clamped.
const RANGE_SLACK: f64 = 1e-12;

/// Points of the sweep that bounds `dη/dvx` for the speed maps.
const RATE_SWEEP_POINTS: usize = 4001;

/// How the weights `η(θ)` are computed from the measured parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum SchedulingMap {
    /// One vertex, `η = (1)`: a linear time-invariant system.
    Single,
    /// A box `lower ≤ θ ≤ upper` in `p` parameters with the multilinear
    /// weights `ηᵢ = Πⱼ wⱼ^{bⱼ(i)}(θⱼ)`, `wⱼ⁰ = (θ̄ⱼ − θⱼ)/Δⱼ`, `wⱼ¹ = 1 − wⱼ⁰`;
    /// vertex `i` (from 1) has bit `bⱼ(i) = ⌊(i−1)/2^{j−1}⌋ mod 2`
    /// (0 = lower bound).  Exact for every multi-affine model (docs/theory/ch1.md#box-weights).
    Box {
        /// Lower bound θ̲ⱼ of each parameter.
        lower: Vec<f64>,
        /// Upper bound θ̄ⱼ of each parameter (> the lower bound).
        upper: Vec<f64>,
    },
    /// Two vertices in `ρ = 1/vx`: `η₁ = (b − 1/vx)/(b − a)` (vertex 1 at
    /// `v_max`), `η₂ = 1 − η₁`.  Exact for models affine in `1/vx` (ch. 5).
    InverseSpeed {
        /// Lowest scheduled longitudinal speed vx, m/s (> 0); `b = 1/v_min`.
        v_min: f64,
        /// Highest scheduled longitudinal speed vx, m/s (> `v_min`); `a = 1/v_max`.
        v_max: f64,
    },
    /// The rectangle `[a, b] × [a², b²]` in `(1/vx, 1/vx²)`, vertices
    /// `(a,a²), (b,a²), (a,b²), (b,b²)`, multilinear weights.
    InverseSpeedRectangle {
        /// Lowest scheduled longitudinal speed vx, m/s (> 0); `b = 1/v_min`.
        v_min: f64,
        /// Highest scheduled longitudinal speed vx, m/s (> `v_min`); `a = 1/v_max`.
        v_max: f64,
    },
    /// The tight trapezoid around the arc `ρ₂ = ρ₁²`: vertices `(a, a²)`,
    /// `((a+m)/2, am)`, `((m+b)/2, mb)`, `(b, b²)`, `m = (a+b)/2`, with the
    /// piecewise quadratic Bernstein weights of docs/theory/ch1.md#polytope-trapezoid.
    InverseSpeedTrapezoid {
        /// Lowest scheduled longitudinal speed vx, m/s (> 0); `b = 1/v_min`.
        v_min: f64,
        /// Highest scheduled longitudinal speed vx, m/s (> `v_min`); `a = 1/v_max`.
        v_max: f64,
    },
    /// The triangle `(a, a²)`, `((a+b)/2, ab)` (end tangents' intersection),
    /// `(b, b²)` with weights `((1−s)², 2s(1−s), s²)` — the chord polytope of
    /// chapter 3, (3.4)–(3.6).
    InverseSpeedTriangle {
        /// Lowest scheduled longitudinal speed vx, m/s (> 0); `b = 1/v_min`.
        v_min: f64,
        /// Highest scheduled longitudinal speed vx, m/s (> `v_min`); `a = 1/v_max`.
        v_max: f64,
    },
    /// Two vertices in `1/vx` with `1/vx²` replaced by the chord shifted down
    /// by `d/2`, `d = (b − a)²/4`: vertex `i` is `(ρ₁⁽ⁱ⁾, (a+b)ρ₁⁽ⁱ⁾ − ab − d/2)`,
    /// `η₁ = 1 − s`.  The remainder `|ρ₂ − ρ̃₂| ≤ d/2` is left to a
    /// norm-bounded term (docs/theory/ch1.md#polytope-two-vertex).
    InverseSpeedTwoVertex {
        /// Lowest scheduled longitudinal speed vx, m/s (> 0); `b = 1/v_min`.
        v_min: f64,
        /// Highest scheduled longitudinal speed vx, m/s (> `v_min`); `a = 1/v_max`.
        v_max: f64,
    },
    /// First-order Taylor model (1.56)–(1.57): `1/vx = 1/V₀ + θ/V₁` exactly,
    /// `1/vx² ≈ (1 + 2V₀θ/V₁)/V₀²`, `θ ∈ [−1, 1]`, vertex 1 at `θ = −1`
    /// (`v_min`), `η₁ = (1 − θ)/2`.  Neglected term `θ²/V₁² ∈ [0, 1/V₁²]`.
    Taylor {
        /// Lowest scheduled longitudinal speed vx, m/s (> 0); θ = −1 there.
        v_min: f64,
        /// Highest scheduled longitudinal speed vx, m/s (> `v_min`); θ = +1 there.
        v_max: f64,
    },
}

impl SchedulingMap {
    /// The chord polytope of chapter 3 (three vertices, max speed first).
    pub fn chord_polytope(v_min: f64, v_max: f64) -> Result<SchedulingMap, LpvError> {
        let map = SchedulingMap::InverseSpeedTriangle { v_min, v_max };
        map.validate()?;
        Ok(map)
    }

    /// Checks the ranges (`lower < upper`, `0 < v_min < v_max`, finite).
    pub fn validate(&self) -> Result<(), LpvError> {
        match self {
            SchedulingMap::Single => Ok(()),
            SchedulingMap::Box { lower, upper } => {
                if lower.len() != upper.len() {
                    return Err(LpvError::Count {
                        what: "box scheduling map: number of upper bounds",
                        got: upper.len(),
                        expected: lower.len(),
                    });
                }
                if lower.is_empty() {
                    return Err(LpvError::Count {
                        what: "box scheduling map: number of parameters",
                        got: 0,
                        expected: 1,
                    });
                }
                for (&lo, &hi) in lower.iter().zip(upper) {
                    if !lo.is_finite() {
                        return Err(param("lower", lo, "must be finite"));
                    }
                    if !(hi.is_finite() && hi > lo) {
                        return Err(param("upper", hi, "must be finite and > lower"));
                    }
                }
                Ok(())
            }
            _ => {
                let (v_min, v_max) = self.speed_range().unwrap_or((0.0, 0.0));
                if !(v_min.is_finite() && v_min > 0.0) {
                    return Err(param("v_min", v_min, "must be finite and > 0"));
                }
                if !(v_max.is_finite() && v_max > v_min) {
                    return Err(param("v_max", v_max, "must be finite and > v_min"));
                }
                Ok(())
            }
        }
    }

    /// `(v_min, v_max)` of a speed map, `None` for `Single` and `Box`.
    pub fn speed_range(&self) -> Option<(f64, f64)> {
        match *self {
            SchedulingMap::Single | SchedulingMap::Box { .. } => None,
            SchedulingMap::InverseSpeed { v_min, v_max }
            | SchedulingMap::InverseSpeedRectangle { v_min, v_max }
            | SchedulingMap::InverseSpeedTrapezoid { v_min, v_max }
            | SchedulingMap::InverseSpeedTriangle { v_min, v_max }
            | SchedulingMap::InverseSpeedTwoVertex { v_min, v_max }
            | SchedulingMap::Taylor { v_min, v_max } => Some((v_min, v_max)),
        }
    }

    /// Number of vertices `N`.
    pub fn nvertices(&self) -> usize {
        match self {
            SchedulingMap::Single => 1,
            SchedulingMap::Box { lower, .. } => 1 << lower.len(),
            SchedulingMap::InverseSpeed { .. }
            | SchedulingMap::InverseSpeedTwoVertex { .. }
            | SchedulingMap::Taylor { .. } => 2,
            SchedulingMap::InverseSpeedTriangle { .. } => 3,
            SchedulingMap::InverseSpeedRectangle { .. }
            | SchedulingMap::InverseSpeedTrapezoid { .. } => 4,
        }
    }

    /// Number of measured parameters (length of `θ`).
    pub fn nparameters(&self) -> usize {
        match self {
            SchedulingMap::Single => 0,
            SchedulingMap::Box { lower, .. } => lower.len(),
            _ => 1,
        }
    }

    /// Dimension of the premise space.
    pub fn npremises(&self) -> usize {
        match self {
            SchedulingMap::Single => 0,
            SchedulingMap::Box { lower, .. } => lower.len(),
            SchedulingMap::InverseSpeed { .. } => 1,
            _ => 2,
        }
    }

    /// `(a, b) = (1/v_max, 1/v_min)`.
    fn inverse_range(&self) -> (f64, f64) {
        let (v_min, v_max) = self.speed_range().unwrap_or((1.0, 1.0));
        (1.0 / v_max, 1.0 / v_min)
    }

    /// The vertex points `ρ⁽ⁱ⁾` in premise space, in vertex order.
    pub fn vertex_premises(&self) -> Vec<Vec<f64>> {
        let (a, b) = self.inverse_range();
        let m = 0.5 * (a + b);
        let d = 0.25 * (b - a) * (b - a);
        match self {
            SchedulingMap::Single => vec![vec![]],
            SchedulingMap::Box { lower, upper } => (0..self.nvertices())
                .map(|i| {
                    (0..lower.len())
                        .map(|j| if bit(i, j) { upper[j] } else { lower[j] })
                        .collect()
                })
                .collect(),
            SchedulingMap::InverseSpeed { .. } => vec![vec![a], vec![b]],
            SchedulingMap::InverseSpeedRectangle { .. } => vec![
                vec![a, a * a],
                vec![b, a * a],
                vec![a, b * b],
                vec![b, b * b],
            ],
            SchedulingMap::InverseSpeedTrapezoid { .. } => vec![
                vec![a, a * a],
                vec![0.5 * (a + m), a * m],
                vec![0.5 * (m + b), m * b],
                vec![b, b * b],
            ],
            SchedulingMap::InverseSpeedTriangle { .. } => {
                vec![vec![a, a * a], vec![m, a * b], vec![b, b * b]]
            }
            SchedulingMap::InverseSpeedTwoVertex { .. } => [a, b]
                .iter()
                .map(|&r| vec![r, (a + b) * r - a * b - 0.5 * d])
                .collect(),
            SchedulingMap::Taylor { .. } => {
                let (v0, v1) = self.taylor_speeds();
                [-1.0, 1.0]
                    .iter()
                    .map(|&t| vec![1.0 / v0 + t / v1, (1.0 + 2.0 * v0 * t / v1) / (v0 * v0)])
                    .collect()
            }
        }
    }

    /// `(V₀, V₁)` of (1.57): `V₀ = 2 v_min v_max/(v_min + v_max)`,
    /// `V₁ = −2 v_min v_max/(v_max − v_min)`.
    pub fn taylor_speeds(&self) -> (f64, f64) {
        let (v_min, v_max) = self.speed_range().unwrap_or((1.0, 2.0));
        (
            2.0 * v_min * v_max / (v_min + v_max),
            -2.0 * v_min * v_max / (v_max - v_min),
        )
    }

    /// The exact premises `ρ(θ)`: `θ` for a box, `1/vx` or `(1/vx, 1/vx²)`.
    pub fn premises(&self, theta: &[f64]) -> Result<Vec<f64>, LpvError> {
        let theta = self.check_theta(theta)?;
        Ok(match self {
            SchedulingMap::Single => vec![],
            SchedulingMap::Box { .. } => theta,
            SchedulingMap::InverseSpeed { .. } => vec![1.0 / theta[0]],
            _ => vec![1.0 / theta[0], 1.0 / (theta[0] * theta[0])],
        })
    }

    /// Largest `|ρₖ(θ) − Σᵢ ηᵢ ρₖ⁽ⁱ⁾|` over the range, per premise
    /// coordinate: zero for the exact maps, `d/2` on `1/vx²` for
    /// [`SchedulingMap::InverseSpeedTwoVertex`], `1/V₁²` for [`SchedulingMap::Taylor`].
    pub fn premise_error_bound(&self) -> Vec<f64> {
        let (a, b) = self.inverse_range();
        match self {
            SchedulingMap::InverseSpeedTwoVertex { .. } => vec![0.0, (b - a) * (b - a) / 8.0],
            SchedulingMap::Taylor { .. } => {
                let (_, v1) = self.taylor_speeds();
                vec![0.0, 1.0 / (v1 * v1)]
            }
            _ => vec![0.0; self.npremises()],
        }
    }

    /// Whether `Σ ηᵢ ρ⁽ⁱ⁾ = ρ(θ)` exactly on the whole range.
    pub fn is_exact(&self) -> bool {
        self.premise_error_bound().iter().all(|&e| e == 0.0)
    }

    /// Validates `θ` (length, finite, inside the range up to a relative
    /// 1e-12, then clamped).
    fn check_theta(&self, theta: &[f64]) -> Result<Vec<f64>, LpvError> {
        self.validate()?;
        if theta.len() != self.nparameters() {
            return Err(LpvError::Count {
                what: "scheduling parameters θ",
                got: theta.len(),
                expected: self.nparameters(),
            });
        }
        let ranges: Vec<(f64, f64)> = match self {
            SchedulingMap::Single => vec![],
            SchedulingMap::Box { lower, upper } => {
                lower.iter().copied().zip(upper.iter().copied()).collect()
            }
            _ => vec![self.speed_range().unwrap_or((0.0, 0.0))],
        };
        theta
            .iter()
            .zip(&ranges)
            .map(|(&t, &(lo, hi))| {
                let slack = RANGE_SLACK * lo.abs().max(hi.abs()).max(1.0);
                if !t.is_finite() {
                    Err(param("θ", t, "must be finite"))
                } else if t < lo - slack || t > hi + slack {
                    Err(param("θ", t, "lies outside the scheduling range"))
                } else {
                    Ok(t.clamp(lo, hi))
                }
            })
            .collect()
    }

    /// The weights `η(θ)` (on the unit simplex).  Errors when `θ` has the
    /// wrong length, is not finite or lies outside the range.
    pub fn weights(&self, theta: &[f64]) -> Result<Vec<f64>, LpvError> {
        let theta = self.check_theta(theta)?;
        Ok(match self {
            SchedulingMap::Single => vec![1.0],
            SchedulingMap::Box { lower, upper } => multilinear(&theta, lower, upper),
            _ => self.speed_weights(self.speed_coordinate(theta[0])),
        })
    }

    /// `s = (1/vx − a)/(b − a)`.
    fn speed_coordinate(&self, vx: f64) -> f64 {
        let (a, b) = self.inverse_range();
        ((1.0 / vx - a) / (b - a)).clamp(0.0, 1.0)
    }

    /// Weights of a speed map as functions of `s`.
    fn speed_weights(&self, s: f64) -> Vec<f64> {
        let (a, b) = self.inverse_range();
        match self {
            SchedulingMap::InverseSpeed { .. } | SchedulingMap::InverseSpeedTwoVertex { .. } => {
                vec![1.0 - s, s]
            }
            SchedulingMap::Taylor { .. } => vec![s, 1.0 - s],
            SchedulingMap::InverseSpeedTriangle { .. } => {
                vec![(1.0 - s) * (1.0 - s), 2.0 * s * (1.0 - s), s * s]
            }
            SchedulingMap::InverseSpeedTrapezoid { .. } => {
                if s <= 0.5 {
                    let g = 2.0 * s;
                    vec![
                        (1.0 - g) * (1.0 - g),
                        2.0 * g * (1.0 - g) + 0.5 * g * g,
                        0.5 * g * g,
                        0.0,
                    ]
                } else {
                    let g = 2.0 * s - 1.0;
                    vec![
                        0.0,
                        0.5 * (1.0 - g) * (1.0 - g),
                        0.5 * (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - g),
                        g * g,
                    ]
                }
            }
            SchedulingMap::InverseSpeedRectangle { .. } => {
                let rho1 = a + s * (b - a);
                let rho2 = rho1 * rho1;
                multilinear(&[rho1, rho2], &[a, a * a], &[b, b * b])
            }
            SchedulingMap::Single | SchedulingMap::Box { .. } => vec![],
        }
    }

    /// `dη/ds` of a speed map.
    fn speed_weight_slopes(&self, s: f64) -> Vec<f64> {
        let (a, b) = self.inverse_range();
        match self {
            SchedulingMap::InverseSpeed { .. } | SchedulingMap::InverseSpeedTwoVertex { .. } => {
                vec![-1.0, 1.0]
            }
            SchedulingMap::Taylor { .. } => vec![1.0, -1.0],
            SchedulingMap::InverseSpeedTriangle { .. } => {
                vec![-2.0 * (1.0 - s), 2.0 - 4.0 * s, 2.0 * s]
            }
            SchedulingMap::InverseSpeedTrapezoid { .. } => {
                if s <= 0.5 {
                    let g = 2.0 * s;
                    // dσ/ds = 2
                    vec![-4.0 * (1.0 - g), 2.0 * (2.0 - 4.0 * g + g), 2.0 * g, 0.0]
                } else {
                    let g = 2.0 * s - 1.0;
                    vec![
                        0.0,
                        -2.0 * (1.0 - g),
                        2.0 * (-(1.0 - g) + 2.0 - 4.0 * g),
                        4.0 * g,
                    ]
                }
            }
            SchedulingMap::InverseSpeedRectangle { .. } => {
                let rho1 = a + s * (b - a);
                let (w1, dw1) = ([1.0 - s, s], [-1.0, 1.0]);
                let q = (rho1 * rho1 - a * a) / (b * b - a * a);
                let dq = 2.0 * rho1 * (b - a) / (b * b - a * a);
                let (w2, dw2) = ([1.0 - q, q], [-dq, dq]);
                (0..4)
                    .map(|i| {
                        let (j1, j2) = (i & 1, (i >> 1) & 1);
                        dw1[j1] * w2[j2] + w1[j1] * dw2[j2]
                    })
                    .collect()
            }
            SchedulingMap::Single | SchedulingMap::Box { .. } => vec![],
        }
    }

    /// `dη/dvx` at the speed `vx` (speed maps only; empty otherwise).
    pub fn weight_slopes_in_speed(&self, vx: f64) -> Vec<f64> {
        let (a, b) = self.inverse_range();
        let ds_dv = -1.0 / (vx * vx * (b - a));
        self.speed_weight_slopes(self.speed_coordinate(vx))
            .into_iter()
            .map(|g| g * ds_dv)
            .collect()
    }

    /// Bounds `[φᵢ₁, φᵢ₂] ∋ η̇ᵢ` for all `θ` in range and
    /// `θ̇ⱼ ∈ [rates[j].0, rates[j].1]` (docs/theory/ch1.md#weight-rates, (1.9)).
    ///
    /// * Box: the corner enumeration of docs/theory/ch1.md#weight-rates (`4ᵖ` evaluations of
    ///   `η̇ᵢ = Σⱼ sᵢⱼ θ̇ⱼ/Δⱼ Π_{m≠j} w_m`), exact.
    /// * Speed maps: `η̇ᵢ = (dηᵢ/dvx)·v̇x`; `dηᵢ/dvx` (closed form) is
    ///   swept over 4001 speeds, `v_min` and `v_max` included, and the
    ///   bounds are widened by 1e-3 of their spread to cover the sweep's
    ///   resolution (the slopes are smooth, piecewise quadratic in `s`).
    /// * `Single`: `[0, 0]`.
    pub fn weight_rate_bounds(&self, rates: &[(f64, f64)]) -> Result<Vec<(f64, f64)>, LpvError> {
        self.validate()?;
        if rates.len() != self.nparameters() {
            return Err(LpvError::Count {
                what: "rate bounds of θ",
                got: rates.len(),
                expected: self.nparameters(),
            });
        }
        for &(lo, hi) in rates {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(param(
                    "rate bound",
                    if lo.is_finite() { hi } else { lo },
                    "needs finite lower ≤ upper",
                ));
            }
        }
        Ok(match self {
            SchedulingMap::Single => vec![(0.0, 0.0)],
            SchedulingMap::Box { lower, upper } => box_rate_bounds(lower, upper, rates),
            _ => {
                let (v_min, v_max) = self.speed_range().unwrap_or((1.0, 2.0));
                let (lo, hi) = rates[0];
                let n = self.nvertices();
                let mut bounds = vec![(0.0f64, 0.0f64); n];
                for k in 0..RATE_SWEEP_POINTS {
                    let vx = v_min + (v_max - v_min) * k as f64 / (RATE_SWEEP_POINTS - 1) as f64;
                    for (i, g) in self.weight_slopes_in_speed(vx).into_iter().enumerate() {
                        for r in [g * lo, g * hi] {
                            bounds[i].0 = bounds[i].0.min(r);
                            bounds[i].1 = bounds[i].1.max(r);
                        }
                    }
                }
                bounds
                    .into_iter()
                    .map(|(l, h)| {
                        let pad = 1e-3 * (h - l);
                        (
                            if l < 0.0 { l - pad } else { l },
                            if h > 0.0 { h + pad } else { h },
                        )
                    })
                    .collect()
            }
        })
    }

    /// A grid of `points` values of `θ` per parameter over the range
    /// (tensor grid for a box; uniform in `vx` for the speed maps; the empty
    /// `θ` for `Single`).
    pub fn grid(&self, points: usize) -> Vec<Vec<f64>> {
        let points = points.max(2);
        let lin = |lo: f64, hi: f64| -> Vec<f64> {
            (0..points)
                .map(|k| lo + (hi - lo) * k as f64 / (points - 1) as f64)
                .collect()
        };
        match self {
            SchedulingMap::Single => vec![vec![]],
            SchedulingMap::Box { lower, upper } => {
                let axes: Vec<Vec<f64>> =
                    lower.iter().zip(upper).map(|(&l, &h)| lin(l, h)).collect();
                let mut grid = vec![vec![]];
                for axis in &axes {
                    grid = grid
                        .into_iter()
                        .flat_map(|g: Vec<f64>| {
                            axis.iter().map(move |&t| {
                                let mut g = g.clone();
                                g.push(t);
                                g
                            })
                        })
                        .collect();
                }
                grid
            }
            _ => {
                let (v_min, v_max) = self.speed_range().unwrap_or((1.0, 2.0));
                lin(v_min, v_max).into_iter().map(|v| vec![v]).collect()
            }
        }
    }
}

fn param(field: &'static str, value: f64, reason: &'static str) -> LpvError {
    LpvError::Parameter {
        field,
        value,
        reason,
    }
}

/// Bit `j` (from 0) of vertex `i` (from 0): `true` = upper bound.
fn bit(i: usize, j: usize) -> bool {
    (i >> j) & 1 == 1
}

/// Multilinear weights of docs/theory/ch1.md#box-weights (vertex `i` from 0, bit j = upper).
fn multilinear(z: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
    let p = z.len();
    (0..1usize << p)
        .map(|i| {
            (0..p)
                .map(|j| {
                    let w1 = (z[j] - lower[j]) / (upper[j] - lower[j]);
                    if bit(i, j) {
                        w1
                    } else {
                        1.0 - w1
                    }
                })
                .product()
        })
        .collect()
}

/// Corner enumeration of docs/theory/ch1.md#weight-rates for the multilinear weights.
fn box_rate_bounds(lower: &[f64], upper: &[f64], rates: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let p = lower.len();
    let n = 1usize << p;
    (0..n)
        .map(|i| {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            // factor corners (wₘ ∈ {0, 1}) × rate corners
            for wc in 0..(1usize << p) {
                for rc in 0..(1usize << p) {
                    let eta_dot: f64 = (0..p)
                        .map(|j| {
                            let s = if bit(i, j) { 1.0 } else { -1.0 };
                            let zdot = if bit(rc, j) { rates[j].1 } else { rates[j].0 };
                            let others: f64 = (0..p)
                                .filter(|&m| m != j)
                                .map(|m| if bit(wc, m) { 1.0 } else { 0.0 })
                                .product();
                            s * zdot / (upper[j] - lower[j]) * others
                        })
                        .sum();
                    lo = lo.min(eta_dot);
                    hi = hi.max(eta_dot);
                }
            }
            (lo, hi)
        })
        .collect()
}

#[cfg(test)]
mod tests;
