//! The data ranges of a panel's axes (padding, log transform, equal
//! aspect) and the tick labels.

use super::figure::Panel;

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then_some((lo, hi))
}

fn padded((lo, hi): (f64, f64), fraction: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= f64::EPSILON * (lo.abs() + hi.abs()).max(1e-300) {
        let d = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        (lo - d, hi + d)
    } else {
        (lo - fraction * span, hi + fraction * span)
    }
}

/// The panel's data ranges after log transform, padding and aspect;
/// `headroom` is the fraction of the height kept free above the data (for
/// the legend), `0` for none.
pub(super) fn ranges(
    panel: &Panel,
    width_px: f64,
    height_px: f64,
    headroom: f64,
) -> ((f64, f64), (f64, f64)) {
    let tx = |x: f64| if panel.log_x { x.log10() } else { x };
    let xs = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| tx(p.0)))
        .chain(panel.circles.iter().flat_map(|c| [c.cx - c.r, c.cx + c.r]))
        .chain(panel.vlines.iter().map(|l| tx(l.at)));
    let ys = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(panel.circles.iter().flat_map(|c| [c.cy - c.r, c.cy + c.r]))
        .chain(panel.hlines.iter().map(|l| l.at));
    let mut x = match panel.x_range {
        Some((lo, hi)) => (tx(lo), tx(hi)),
        None => {
            let r = finite_range(xs).unwrap_or((0.0, 1.0));
            if panel.equal_aspect {
                padded(r, 0.05)
            } else if r.1 > r.0 {
                r
            } else {
                padded(r, 0.0)
            }
        }
    };
    let mut y = match panel.y_range {
        Some(r) => r,
        None => padded(finite_range(ys).unwrap_or((0.0, 1.0)), 0.06),
    };
    if headroom > 0.0 && headroom < 1.0 {
        y.1 = y.0 + (y.1 - y.0) / (1.0 - headroom);
    }
    if panel.equal_aspect && width_px > 0.0 && height_px > 0.0 {
        // Grow the smaller extent so one data unit has the same length on
        // both axes.
        let sx = (x.1 - x.0) / width_px;
        let sy = (y.1 - y.0) / height_px;
        if sx > sy {
            let c = 0.5 * (y.0 + y.1);
            let half = 0.5 * sx * height_px;
            y = (c - half, c + half);
        } else {
            let c = 0.5 * (x.0 + x.1);
            let half = 0.5 * sy * width_px;
            x = (c - half, c + half);
        }
    }
    (x, y)
}

/// A short tick label: powers of ten on a log axis, otherwise at most
/// three decimals, scientific notation for very large or small values.
pub(super) fn format_tick(v: f64, log: bool) -> String {
    if log {
        let p = 10f64.powf(v);
        if (v - v.round()).abs() < 1e-9 {
            format!("1e{}", v.round() as i64)
        } else {
            format!("{p:.2}")
        }
    } else if v.abs() < 1e-12 {
        // Exact zero and rounding residue of a tick at zero.
        "0".to_string()
    } else if v.abs() >= 1e4 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::Series;

    #[test]
    fn equal_aspect_has_equal_scales() {
        let p = Panel::new("Re", "Im")
            .equal_aspect()
            .series(Series::points("poles", [(-10.0, 1.0), (0.0, -1.0)]));
        let ((x0, x1), (y0, y1)) = ranges(&p, 400.0, 200.0, 0.0);
        let sx = (x1 - x0) / 400.0;
        let sy = (y1 - y0) / 200.0;
        assert!((sx - sy).abs() < 1e-12 * sx);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(format_tick(0.25, false), "0.25");
        assert_eq!(format_tick(2.0, true), "1e2");
        assert_eq!(format_tick(12345.0, false), "1.2e4");
        assert_eq!(format_tick(-2.2e-16, false), "0");
    }
}
