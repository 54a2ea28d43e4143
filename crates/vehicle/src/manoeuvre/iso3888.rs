//! ISO 3888-2 obstacle-avoidance double lane change, simplified (§5.2, AS-15).
//!
//! Sections along x from `x0`: entry lane 12 m wide `w1 = 1.1 W + 0.25` at y = 0;
//! transition 13.5 m; side lane 11 m, `w3 = W + 1`, centre `w1/2 + 1 + w3/2`;
//! transition 12.5 m; exit lane 12 m, `w5 = max(1.3 W + 0.25, 3)`, centre
//! `(w5 − w1)/2`. Cones on both lane edges at the start, middle and end of
//! sections 1, 3, 5. The cone positions of the standard itself are finer and
//! should be checked against its text.

use super::path::Path;
use crate::error::VehicleError;

/// A cone position [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// x [m].
    pub x: f64,
    /// y [m].
    pub y: f64,
}

/// The ISO 3888-2 layout for a vehicle of width `width`.
#[derive(Clone, Debug, PartialEq)]
pub struct IsoDoubleLaneChange {
    /// Vehicle width W [m].
    pub width: f64,
    /// Start of section 1 [m].
    pub x0: f64,
}

impl IsoDoubleLaneChange {
    /// Section lengths [m].
    pub const SECTIONS: [f64; 5] = [12.0, 13.5, 11.0, 12.5, 12.0];

    fn lanes(&self) -> [(f64, f64); 3] {
        let w = self.width;
        let w1 = 1.1 * w + 0.25;
        let w3 = w + 1.0;
        let w5 = (1.3 * w + 0.25).max(3.0);
        [
            (0.0, w1),
            (w1 / 2.0 + 1.0 + w3 / 2.0, w3),
            ((w5 - w1) / 2.0, w5),
        ]
    }

    fn starts(&self) -> [f64; 6] {
        let mut s = [self.x0; 6];
        for k in 0..5 {
            s[k + 1] = s[k] + Self::SECTIONS[k];
        }
        s
    }

    /// Cones (both edges × start, middle, end of sections 1, 3, 5).
    pub fn cones(&self) -> Vec<Cone> {
        let lanes = self.lanes();
        let st = self.starts();
        let mut cones = Vec::new();
        for (k, &(yc, w)) in lanes.iter().enumerate() {
            let (a, b) = (st[2 * k], st[2 * k + 1]);
            for x in [a, 0.5 * (a + b), b] {
                cones.push(Cone { x, y: yc - w / 2.0 });
                cones.push(Cone { x, y: yc + w / 2.0 });
            }
        }
        cones
    }

    /// Lane-centre reference y(x): constant in the lanes, quintic smooth-step
    /// `y_a + (y_b − y_a)(10ξ³ − 15ξ⁴ + 6ξ⁵)` across the transitions.
    pub fn reference_y(&self, x: f64) -> f64 {
        let lanes = self.lanes();
        let st = self.starts();
        let smooth = |xi: f64| {
            let xi = xi.clamp(0.0, 1.0);
            xi * xi * xi * (10.0 - 15.0 * xi + 6.0 * xi * xi)
        };
        if x < st[1] {
            lanes[0].0
        } else if x < st[2] {
            lanes[0].0 + (lanes[1].0 - lanes[0].0) * smooth((x - st[1]) / (st[2] - st[1]))
        } else if x < st[3] {
            lanes[1].0
        } else if x < st[4] {
            lanes[1].0 + (lanes[2].0 - lanes[1].0) * smooth((x - st[3]) / (st[4] - st[3]))
        } else {
            lanes[2].0
        }
    }

    /// The reference path from `x0 − run_in` to 50 m beyond the exit.
    pub fn path(&self, run_in: f64) -> Result<Path, VehicleError> {
        let st = self.starts();
        Path::from_lateral_profile(
            |x| self.reference_y(x),
            self.x0 - run_in,
            st[5] + 50.0,
            0.05,
        )
    }

    /// Whether a body rectangle (length `length`, this width) at pose
    /// `(x, y, ψ)` (CG at the rectangle centre) hits no cone line of
    /// sections 1, 3, 5: every corner inside the lane where the lane is defined.
    pub fn inside_lanes(&self, length: f64, pose: (f64, f64, f64)) -> bool {
        let (x, y, psi) = pose;
        let (s, c) = psi.sin_cos();
        let lanes = self.lanes();
        let st = self.starts();
        for (dx, dy) in [(0.5, 0.5), (0.5, -0.5), (-0.5, 0.5), (-0.5, -0.5)] {
            let (lx, ly) = (dx * length, dy * self.width);
            let (cx, cy) = (x + lx * c - ly * s, y + lx * s + ly * c);
            for (k, &(yc, w)) in lanes.iter().enumerate() {
                if cx >= st[2 * k] && cx <= st[2 * k + 1] && (cy - yc).abs() > w / 2.0 {
                    return false;
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_61_m_and_lanes_align() {
        let d = IsoDoubleLaneChange {
            width: 1.75,
            x0: 0.0,
        };
        let st = d.starts();
        assert!((st[5] - 61.0).abs() < 1e-12);
        let cones = d.cones();
        assert_eq!(cones.len(), 18);
        // Right edges of lanes 1 and 5 aligned.
        let w1 = 1.1 * 1.75 + 0.25;
        assert!((cones[12].y + w1 / 2.0).abs() < 1e-12);
        // Side lane left of the entry lane by 1 m edge-to-edge.
        assert!((cones[6].y - (w1 / 2.0 + 1.0)).abs() < 1e-12);
        assert!(d.inside_lanes(4.0, (5.0, 0.0, 0.0)));
        assert!(!d.inside_lanes(4.0, (5.0, 1.0, 0.0)));
    }
}
