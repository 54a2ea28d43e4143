//! Reference paths (docs/theory/simulator.md#manoeuvres): built from a curvature profile κ(s) or
//! from a
//! lateral profile y(x), projected onto locally, with the Frenet quantities
//! of the book's (6.1)–(6.2).
//!
//! From κ(s): `ψ_p = ∫κ ds`, `X_p = ∫cos ψ_p ds`, `Y_p = ∫sin ψ_p ds` (trapezoid,
//! Δs = 0.05 m by default).

use crate::error::VehicleError;

/// A sampled planar path.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Path {
    /// Arc length of each sample `[m]`.
    pub s: Vec<f64>,
    /// X of each sample `[m]`.
    pub x: Vec<f64>,
    /// Y of each sample `[m]`.
    pub y: Vec<f64>,
    /// Heading of each sample `[rad]`.
    pub psi: Vec<f64>,
    /// Curvature of each sample [1/m], positive for left turns.
    pub kappa: Vec<f64>,
}

/// The projection of a point onto the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Index of the nearest sample at or before the foot point.
    pub index: usize,
    /// Arc length of the foot point s* `[m]`.
    pub s: f64,
    /// Lateral error e `[m]`, positive when the point is left of the path.
    pub e: f64,
    /// Path heading at s* `[rad]`.
    pub psi: f64,
    /// Path curvature at s* [1/m].
    pub kappa: f64,
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut w = a % two_pi;
    if w > std::f64::consts::PI {
        w -= two_pi;
    } else if w <= -std::f64::consts::PI {
        w += two_pi;
    }
    w
}

impl Path {
    /// Integrates a curvature profile from the origin heading along +X.
    pub fn from_curvature(
        kappa: impl Fn(f64) -> f64,
        length: f64,
        ds: f64,
    ) -> Result<Self, VehicleError> {
        if !(length.is_finite() && length > 0.0 && ds.is_finite() && ds > 0.0 && ds < length) {
            return Err(VehicleError::InvalidManoeuvre {
                field: "path",
                reason: format!("need 0 < ds < length, got ds = {ds}, length = {length}"),
            });
        }
        let n = (length / ds).ceil() as usize + 1;
        let mut p = Path {
            s: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            psi: Vec::with_capacity(n),
            kappa: Vec::with_capacity(n),
        };
        let (mut x, mut y, mut psi) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let s = k as f64 * ds;
            let kap = kappa(s);
            if k > 0 {
                let s0 = s - ds;
                let psi_new = psi + 0.5 * ds * (kappa(s0) + kap);
                x += 0.5 * ds * (psi.cos() + psi_new.cos());
                y += 0.5 * ds * (psi.sin() + psi_new.sin());
                psi = psi_new;
            }
            p.s.push(s);
            p.x.push(x);
            p.y.push(y);
            p.psi.push(psi);
            p.kappa.push(kap);
        }
        Ok(p)
    }

    /// Samples `y(x)` on `[x0, x1]` every `dx`; heading and curvature follow
    /// from finite differences.
    pub fn from_lateral_profile(
        y_of_x: impl Fn(f64) -> f64,
        x0: f64,
        x1: f64,
        dx: f64,
    ) -> Result<Self, VehicleError> {
        if !(x1 > x0 && dx > 0.0 && dx < x1 - x0) {
            return Err(VehicleError::InvalidManoeuvre {
                field: "path",
                reason: format!("need x0 < x1 and 0 < dx < x1 − x0, got {x0}, {x1}, {dx}"),
            });
        }
        let n = ((x1 - x0) / dx).ceil() as usize + 1;
        let xs: Vec<f64> = (0..n).map(|k| x0 + k as f64 * dx).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| y_of_x(x)).collect();
        let mut s = vec![0.0; n];
        for k in 1..n {
            s[k] = s[k - 1] + (xs[k] - xs[k - 1]).hypot(ys[k] - ys[k - 1]);
        }
        let psi: Vec<f64> = (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                (ys[b] - ys[a]).atan2(xs[b] - xs[a])
            })
            .collect();
        let kappa: Vec<f64> = (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                wrap_angle(psi[b] - psi[a]) / (s[b] - s[a])
            })
            .collect();
        Ok(Path {
            s,
            x: xs,
            y: ys,
            psi,
            kappa,
        })
    }

    /// Total length `[m]`.
    pub fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// Point, heading and curvature at arc length `s` (clamped to the path).
    pub fn at(&self, s: f64) -> (f64, f64, f64, f64) {
        let n = self.s.len();
        let ds = if n > 1 { self.s[1] - self.s[0] } else { 1.0 };
        let mut k = ((s - self.s[0]) / ds).floor().clamp(0.0, (n - 2) as f64) as usize;
        while k + 1 < n - 1 && self.s[k + 1] < s {
            k += 1;
        }
        while k > 0 && self.s[k] > s {
            k -= 1;
        }
        let t = ((s - self.s[k]) / (self.s[k + 1] - self.s[k])).clamp(0.0, 1.0);
        let lerp = |v: &[f64]| v[k] + t * (v[k + 1] - v[k]);
        (
            lerp(&self.x),
            lerp(&self.y),
            self.psi[k] + t * wrap_angle(self.psi[k + 1] - self.psi[k]),
            lerp(&self.kappa),
        )
    }

    /// Projects `(x, y)` onto the path by a local search from sample `hint`
    /// (monotone along the path, no global search).
    pub fn project(&self, x: f64, y: f64, hint: usize) -> Projection {
        let n = self.s.len();
        let d2 = |k: usize| (self.x[k] - x).powi(2) + (self.y[k] - y).powi(2);
        let mut k = hint.min(n - 1);
        while k + 1 < n && d2(k + 1) <= d2(k) {
            k += 1;
        }
        while k > 0 && d2(k - 1) < d2(k) {
            k -= 1;
        }
        // Foot point on the segment [k, k+1] (or [k−1, k]).
        let seg = if k + 1 < n { k } else { k.saturating_sub(1) };
        let (ax, ay) = (self.x[seg], self.y[seg]);
        let (bx, by) = (self.x[seg + 1], self.y[seg + 1]);
        let (tx, ty) = (bx - ax, by - ay);
        let len2 = tx * tx + ty * ty;
        let t = (((x - ax) * tx + (y - ay) * ty) / len2).clamp(0.0, 1.0);
        let s = self.s[seg] + t * (self.s[seg + 1] - self.s[seg]);
        let (px, py, psi, kappa) = self.at(s);
        let e = -(x - px) * psi.sin() + (y - py) * psi.cos();
        Projection {
            index: seg,
            s,
            e,
            psi,
            kappa,
        }
    }
}

/// Frenet rates of (6.1)–(6.2) with the exact `ė_ψ = r − κ ṡ`:
/// `ṡ = (v_x cos e_ψ − v_y sin e_ψ)/(1 − e κ)`, `ė = v_x sin e_ψ + v_y cos e_ψ`.
/// Returns `(ṡ, ė, ė_ψ)`.
pub fn frenet_rates(vx: f64, vy: f64, r: f64, e: f64, e_psi: f64, kappa: f64) -> (f64, f64, f64) {
    let (s, c) = e_psi.sin_cos();
    let s_dot = (vx * c - vy * s) / (1.0 - e * kappa);
    (s_dot, vx * s + vy * c, r - kappa * s_dot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_from_constant_curvature() {
        let r = 40.0;
        let p = Path::from_curvature(|_| 1.0 / r, std::f64::consts::PI * r, 0.05).unwrap();
        // Half circle: at s = πR the path is at (0, 2R) heading −X.
        let (x, y, psi, _) = p.at(std::f64::consts::PI * r);
        assert!(x.abs() < 1e-3 && (y - 2.0 * r).abs() < 1e-3, "{x} {y}");
        assert!((psi - std::f64::consts::PI).abs() < 1e-6);
        let proj = p.project(0.0, 2.0 * r - 1.0, 0);
        assert!((proj.e - 1.0).abs() < 1e-3, "{}", proj.e);
    }

    #[test]
    fn lateral_profile_projection_sign() {
        let p = Path::from_lateral_profile(|_| 0.0, 0.0, 100.0, 0.1).unwrap();
        let pr = p.project(30.0, 0.5, 0);
        assert!((pr.s - 30.0).abs() < 1e-9 && (pr.e - 0.5).abs() < 1e-12);
        assert!(Path::from_lateral_profile(|_| 0.0, 1.0, 0.0, 0.1).is_err());
    }
}
