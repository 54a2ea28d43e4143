//! ISO 3888-2 obstacle-avoidance double lane change, simplified
//! (docs/theory/simulator.md#manoeuvres, AS-15).
//!
//! Sections along x from `x0`: entry lane 12 m wide `w1 = 1.1 W + 0.25` at y = 0;
//! transition 13.5 m; side lane 11 m, `w3 = W + 1`, centre `w1/2 + 1 + w3/2`;
//! transition 12.5 m; exit lane 12 m, `w5 = max(1.3 W + 0.25, 3)`, centre
//! `(w5 − w1)/2`. Cones on both lane edges at the start, middle and end of
//! sections 1, 3, 5. The cone positions of the standard itself are finer and
//! should be checked against its text.
//!
//! # Planned path and the friction limit
//!
//! The lane-centre reference (quintic transitions over 13.5 m and 12.5 m)
//! needs 51 m/s² of lateral acceleration at 80 km/h; no driver can follow it,
//! so a fast run must use the lane widths. [`IsoDoubleLaneChange::plan_path`]
//! finds the path of smallest peak curvature through the lanes (all four body
//! corners inside every lane, with a margin) by forward reachability over a
//! grid of lateral position and heading (curvature |κ| ≤ κ_max, bisection on
//! κ_max), then smooths it. Estimate of the friction limit: the same search
//! on a finer grid (Δx = 0.2 m, Δy = 1 cm, Δθ = 3 mrad, no margin) gave a
//! smallest peak curvature of 0.0225 1/m for the 1.6 m-wide EGV (body
//! 3.49 m) and the CommonRoad vehicle 2, i.e. `v² κ = 11.1 m/s²` at 80 km/h
//! (≈ 75 km/h at 1 g) — more than μ = 1 tyres give, whatever the driver. It
//! is an estimate, not a bound: the grid rounding lets the search gain up to
//! half a cell per step. The closed-loop runs agree: the preview driver
//! passes at 60 km/h and fails from about 65 km/h on μ = 1.

use super::path::Path;
use crate::error::VehicleError;

/// A cone position `[m]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cone {
    /// x `[m]`.
    pub x: f64,
    /// y `[m]`.
    pub y: f64,
}

/// The ISO 3888-2 layout for a vehicle of width `width`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IsoDoubleLaneChange {
    /// Vehicle width W `[m]`.
    pub width: f64,
    /// Start of section 1 `[m]`.
    pub x0: f64,
}

impl IsoDoubleLaneChange {
    /// Extra clearance `[m]` the grid path of [`IsoDoubleLaneChange::plan_path`]
    /// keeps so that the smoothing, which cuts the apexes, cannot eat the margin.
    pub const SMOOTHING_ALLOWANCE: f64 = 0.1;

    /// Body length assumed for the corner checks: wheelbase + 0.8 m overhang
    /// at each end (AS; the parameter sets carry no body length).
    pub fn body_length(p: &crate::VehicleParams) -> f64 {
        p.wheelbase() + 1.6
    }

    /// Section lengths `[m]`.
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

    /// Whether a body rectangle of `length` × `body_width` at pose `(x, y, ψ)`
    /// (CG at its centre) has every corner inside the lane wherever that
    /// corner is within a lane section (the lanes are those of `self.width`).
    pub fn inside_lanes_body(&self, length: f64, body_width: f64, pose: (f64, f64, f64)) -> bool {
        self.lane_violation(length, body_width, pose) <= 0.0
    }

    /// How far `[m]` the worst corner of a `length` × `body_width` body at
    /// `pose` lies beyond its lane edge (≤ 0: inside, the value is then the
    /// negated smallest clearance of the corners inside a lane section).
    pub fn lane_violation(&self, length: f64, body_width: f64, pose: (f64, f64, f64)) -> f64 {
        let (x, y, psi) = pose;
        let (s, c) = psi.sin_cos();
        let lanes = self.lanes();
        let st = self.starts();
        let mut worst = f64::NEG_INFINITY;
        for (dx, dy) in [(0.5, 0.5), (0.5, -0.5), (-0.5, 0.5), (-0.5, -0.5)] {
            let (lx, ly) = (dx * length, dy * body_width);
            let (cx, cy) = (x + lx * c - ly * s, y + lx * s + ly * c);
            for (k, &(yc, w)) in lanes.iter().enumerate() {
                if cx >= st[2 * k] && cx <= st[2 * k + 1] {
                    worst = worst.max((cy - yc).abs() - w / 2.0);
                }
            }
        }
        worst
    }

    /// The path of (nearly) smallest peak curvature through the lanes for a
    /// body of `length` with every corner at least `margin` `[m]` inside the
    /// lane edges, from `x0 − run_in` (straight, in lane 1) to 50 m beyond
    /// the exit. Returns the path and its peak curvature [1/m] (multiply by
    /// v² for the lateral acceleration it needs).
    ///
    /// Method: forward reachability over a grid (Δx = 0.25 m, Δy = 2 cm,
    /// Δθ = 5 mrad, |θ| ≤ 0.35) of the kinematic path `θ' = κ`, `y' = tan θ`
    /// with five curvature levels in `[−κ_max, κ_max]`, bisection on κ_max
    /// (9 steps on [0, 0.064] 1/m, resolution 1.25e−4 1/m),
    /// backtracking of one feasible grid path, and a ±0.5 m moving average
    /// of its lateral position (the smoothing is why the final path is
    /// checked again with the true body: the grid keeps `margin +`
    /// [`Self::SMOOTHING_ALLOWANCE`], and it is an error if the smoothed
    /// path keeps less than `margin`).
    /// The returned peak curvature is the grid bound κ_max.
    pub fn plan_path(
        &self,
        length: f64,
        margin: f64,
        run_in: f64,
    ) -> Result<(Path, f64), VehicleError> {
        if !(length > 0.0 && (0.0..0.5).contains(&margin) && run_in >= 0.0) {
            return Err(VehicleError::InvalidManoeuvre {
                field: "iso3888.plan_path",
                reason: format!("need length > 0, 0 <= margin < 0.5, run_in >= 0; got {length}, {margin}, {run_in}"),
            });
        }
        // The grid path keeps `margin` plus an allowance for the smoothing.
        let inflate = margin + Self::SMOOTHING_ALLOWANCE;
        let (grid, hi) = self.bisect_curvature(length, inflate)?;
        let ys = grid
            .reach(self, hi)
            .and_then(|sets| grid.backtrack(&sets, hi))
            .ok_or_else(|| VehicleError::InvalidManoeuvre {
                field: "iso3888.plan_path",
                reason: "backtracking failed".into(),
            })?;
        // Two passes of a ±0.5 m moving average of y on the grid (removes the
        // 2 cm quantisation steps).
        let half = (0.5 / grid.dx).round() as usize;
        let mut smooth = ys.clone();
        for _ in 0..2 {
            let prev = smooth.clone();
            for (k, out) in smooth.iter_mut().enumerate() {
                let (a, b) = (k.saturating_sub(half), (k + half).min(prev.len() - 1));
                *out = prev[a..=b].iter().sum::<f64>() / (b - a + 1) as f64;
            }
        }
        let (x_start, dx) = (grid.x_start, grid.dx);
        let st = self.starts();
        let y_end = *smooth.last().unwrap_or(&0.0);
        let y_of_x = |x: f64| {
            let u = (x - x_start) / dx;
            if u <= 0.0 {
                return smooth[0];
            }
            let k = u.floor() as usize;
            if k + 1 >= smooth.len() {
                return y_end;
            }
            smooth[k] + (u - k as f64) * (smooth[k + 1] - smooth[k])
        };
        let path = Path::from_lateral_profile(
            y_of_x,
            (self.x0 - run_in).min(x_start),
            st[5] + 50.0,
            0.05,
        )?;
        // Check the smoothed path with the body at the path heading.
        let mut worst = f64::NEG_INFINITY;
        for k in 0..path.s.len() {
            let v = self.lane_violation(length, self.width, (path.x[k], path.y[k], path.psi[k]));
            worst = worst.max(v);
        }
        if worst > -margin {
            return Err(VehicleError::InvalidManoeuvre {
                field: "iso3888.plan_path",
                reason: format!(
                    "smoothed path keeps only {:.3} m of the margin {margin} m",
                    -worst
                ),
            });
        }
        Ok((path, hi))
    }

    fn bisect_curvature(&self, length: f64, inflate: f64) -> Result<(PlanGrid, f64), VehicleError> {
        let grid = PlanGrid::new(self, length + 2.0 * inflate, self.width + 2.0 * inflate);
        let (mut lo, mut hi) = (0.0, 0.064);
        if grid.reach(self, hi).is_none() {
            return Err(VehicleError::InvalidManoeuvre {
                field: "iso3888.plan_path",
                reason: format!(
                    "no path through the lanes for a {length} m body kept {inflate} m inside"
                ),
            });
        }
        for _ in 0..9 {
            let mid = 0.5 * (lo + hi);
            if grid.reach(self, mid).is_some() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok((grid, hi))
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

/// The reachability grid of [`IsoDoubleLaneChange::plan_path`].
struct PlanGrid {
    x_start: f64,
    dx: f64,
    nx: usize,
    y_lo: f64,
    dy: f64,
    ny: usize,
    t_lo: f64,
    dt: f64,
    nt: usize,
    // The (inflated) body the lanes are checked for.
    length: f64,
    width: f64,
}

impl PlanGrid {
    const LEVELS: usize = 5;

    fn new(lay: &IsoDoubleLaneChange, length: f64, width: f64) -> Self {
        let lanes = lay.lanes();
        let y_lo = lanes
            .iter()
            .map(|l| l.0 - l.1 / 2.0)
            .fold(f64::INFINITY, f64::min)
            - 0.5;
        let y_hi = lanes
            .iter()
            .map(|l| l.0 + l.1 / 2.0)
            .fold(f64::NEG_INFINITY, f64::max)
            + 0.5;
        let dx = 0.25;
        let x_start = lay.x0 - 2.0;
        let x_end = lay.starts()[5] + length;
        Self {
            x_start,
            dx,
            nx: ((x_end - x_start) / dx).ceil() as usize,
            y_lo,
            dy: 0.02,
            ny: ((y_hi - y_lo) / 0.02).ceil() as usize + 1,
            t_lo: -0.35,
            dt: 0.005,
            nt: 141,
            length,
            width,
        }
    }

    fn step(&self, iy: usize, it: usize, kappa: f64) -> Option<(usize, usize, f64, f64)> {
        let y = self.y_lo + iy as f64 * self.dy;
        let th = self.t_lo + it as f64 * self.dt;
        let th2 = th + kappa * self.dx;
        let y2 = y + self.dx * (0.5 * (th + th2)).tan();
        let jy = ((y2 - self.y_lo) / self.dy).round();
        let jt = ((th2 - self.t_lo) / self.dt).round();
        if jy < 0.0 || jt < 0.0 || jy >= self.ny as f64 || jt >= self.nt as f64 {
            return None;
        }
        Some((jy as usize, jt as usize, y2, th2))
    }

    /// Reachable sets after each x step, or `None` if the lanes cannot be passed.
    fn reach(&self, lay: &IsoDoubleLaneChange, km: f64) -> Option<Vec<Vec<bool>>> {
        let (ny, nt) = (self.ny, self.nt);
        let mut set = vec![false; ny * nt];
        let t0 = ((0.0 - self.t_lo) / self.dt).round() as usize;
        for iy in 0..ny {
            let y = self.y_lo + iy as f64 * self.dy;
            if lay.inside_lanes_body(self.length, self.width, (self.x_start, y, 0.0))
                && y.abs() < 0.5 * lay.width
            {
                set[iy * nt + t0] = true;
            }
        }
        let mut sets = vec![set];
        for k in 0..self.nx {
            let x2 = self.x_start + (k + 1) as f64 * self.dx;
            let cur = &sets[k];
            let mut next = vec![false; ny * nt];
            let mut any = false;
            for iy in 0..ny {
                for it in 0..nt {
                    if !cur[iy * nt + it] {
                        continue;
                    }
                    for l in 0..Self::LEVELS {
                        let kap = -km + 2.0 * km * l as f64 / (Self::LEVELS - 1) as f64;
                        if let Some((jy, jt, y2, th2)) = self.step(iy, it, kap) {
                            if !next[jy * nt + jt]
                                && lay.inside_lanes_body(self.length, self.width, (x2, y2, th2))
                            {
                                next[jy * nt + jt] = true;
                                any = true;
                            }
                        }
                    }
                }
            }
            if !any {
                return None;
            }
            sets.push(next);
        }
        Some(sets)
    }

    /// Lateral positions of one grid path through the reachable sets,
    /// preferring the straightest end state.
    fn backtrack(&self, sets: &[Vec<bool>], km: f64) -> Option<Vec<f64>> {
        let nt = self.nt;
        let last = sets.last()?;
        let t0 = ((0.0 - self.t_lo) / self.dt).round() as usize;
        let mut cell = (0..last.len())
            .filter(|&c| last[c])
            .min_by_key(|&c| (c % nt).abs_diff(t0))?;
        let mut ys = vec![0.0; sets.len()];
        for k in (0..sets.len()).rev() {
            ys[k] = self.y_lo + (cell / nt) as f64 * self.dy;
            if k == 0 {
                break;
            }
            let prev = &sets[k - 1];
            // Any predecessor that maps onto `cell` under one of the levels.
            let (cy, ct) = (cell / nt, cell % nt);
            let mut found = None;
            let span = (km * self.dx / self.dt).ceil() as usize + 2;
            'search: for pt in ct.saturating_sub(span)..(ct + span + 1).min(nt) {
                for l in 0..Self::LEVELS {
                    let kap = -km + 2.0 * km * l as f64 / (Self::LEVELS - 1) as f64;
                    let th = self.t_lo + pt as f64 * self.dt;
                    let th2 = th + kap * self.dx;
                    let y_prev = ys[k] - self.dx * (0.5 * (th + th2)).tan();
                    let py0 = ((y_prev - self.y_lo) / self.dy).round().max(0.0) as usize;
                    for py in py0.saturating_sub(2)..(py0 + 3).min(self.ny) {
                        if !prev[py * nt + pt] {
                            continue;
                        }
                        if let Some((jy, jt, _, _)) = self.step(py, pt, kap) {
                            if jy == cy && jt == ct {
                                found = Some(py * nt + pt);
                                break 'search;
                            }
                        }
                    }
                }
            }
            cell = found?;
        }
        Some(ys)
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
