//! Polylines prepared for drawing: split at non-finite samples and thinned
//! to the points a pixel column can show.

/// The points of a polyline that a `columns`-pixel-wide plot of the x
/// range `xr` can show: when `x` is non-decreasing and the line has more
/// than four points per pixel column, each column keeps its first, lowest,
/// highest and last point (in x order), so every column spans the same
/// vertical extent and joins its neighbours as the full line does.  Other
/// lines (fewer points, or `x` going back, e.g. a trajectory) are returned
/// unchanged.
pub(super) fn thin(points: Vec<(f64, f64)>, xr: (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    let span = xr.1 - xr.0;
    let monotone = points.windows(2).all(|w| w[1].0 >= w[0].0);
    if columns == 0 || points.len() <= 4 * columns || !monotone || span.is_nan() || span <= 0.0 {
        return points;
    }
    let column = |x: f64| {
        (((x - xr.0) / span * columns as f64).floor().max(-1.0) as i64).min(columns as i64)
    };
    let mut out = Vec::with_capacity(4 * columns + 8);
    let mut start = 0;
    while start < points.len() {
        let c = column(points[start].0);
        let mut end = start + 1;
        while end < points.len() && column(points[end].0) == c {
            end += 1;
        }
        let bucket = &points[start..end];
        let (mut lo, mut hi) = (0, 0);
        for (k, p) in bucket.iter().enumerate() {
            if p.1 < bucket[lo].1 {
                lo = k;
            }
            if p.1 > bucket[hi].1 {
                hi = k;
            }
        }
        let mut keep = [0, lo.min(hi), lo.max(hi), bucket.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(bucket[k]);
                last = k;
            }
        }
        start = end;
    }
    out
}

/// Splits a polyline at non-finite samples, transforming x.
pub(super) fn split_finite(points: &[(f64, f64)], tx: impl Fn(f64) -> f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for &(x, y) in points {
        let x = tx(x);
        if x.is_finite() && y.is_finite() {
            current.push((x, y));
        } else if !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    if out.is_empty() {
        out.push(Vec::new());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_every_pixel_column_extent_and_leaves_other_lines_alone() {
        // Independent truth: the per-column min/max and the end points
        // recomputed from the full line.
        let n = 200_000;
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let x = k as f64 * 1e-3;
                (
                    x,
                    (0.7 * x).sin() + 0.1 * ((k * 7919 % 1000) as f64 / 1000.0 - 0.5),
                )
            })
            .collect();
        let xr = (0.0, 200.0);
        let columns = 800;
        let thinned = thin(pts.clone(), xr, columns);
        assert!(thinned.len() <= 4 * (columns + 1), "{}", thinned.len());
        assert_eq!(thinned.first(), pts.first());
        assert_eq!(thinned.last(), pts.last());
        let col = |x: f64| ((x - xr.0) / (xr.1 - xr.0) * columns as f64).floor() as i64;
        let extent = |v: &[(f64, f64)], c: i64| {
            v.iter()
                .filter(|p| col(p.0) == c)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.1), hi.max(p.1))
                })
        };
        for c in [0, 1, 137, 400, 799, 800] {
            assert_eq!(extent(&thinned, c), extent(&pts, c), "column {c}");
        }
        assert!(thinned.windows(2).all(|w| w[1].0 >= w[0].0));
        // A line going back in x (a trajectory) and a short line are kept.
        let back: Vec<(f64, f64)> = (0..10_000)
            .map(|k| ((k as f64 * 1e-3).sin(), k as f64))
            .collect();
        assert_eq!(thin(back.clone(), (-1.0, 1.0), 100), back);
        let short = pts[..3000].to_vec();
        assert_eq!(thin(short.clone(), xr, columns), short);
    }

    #[test]
    fn log_axis_drops_nonpositive_x() {
        let s = split_finite(&[(-1.0, 1.0), (1.0, 2.0), (10.0, 3.0)], f64::log10);
        assert_eq!(s, vec![vec![(0.0, 2.0), (1.0, 3.0)]]);
    }
}
