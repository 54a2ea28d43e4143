//! Where a panel's legend goes: the corner that covers no sample, line or
//! reference line, else headroom above the data, else the strip (the
//! placement rules of the parent module).

use super::*;

/// Where a panel's data and legend go: the drawn ranges and the legend's
/// corner.
pub(super) struct Layout {
    pub(super) extent: Extent,
    pub(super) corner: SeriesLabelPosition,
}

/// The legend entries of a panel, in the order the legend lists them.
pub(super) fn legend_labels(panel: &Panel) -> Vec<&str> {
    let mut labels: Vec<&str> = Vec::new();
    labels.extend(panel.band.iter().map(|b| b.2.as_str()));
    labels.extend(
        panel
            .circles
            .iter()
            .map(|c| c.label.as_str())
            .filter(|l| !l.is_empty()),
    );
    labels.extend(panel.series.iter().map(|s| s.label.as_str()));
    labels.extend(
        panel
            .hlines
            .iter()
            .chain(&panel.vlines)
            .map(|l| l.label.as_str())
            .filter(|l| !l.is_empty()),
    );
    labels
}

/// The legend box's size as fractions of a `plot_w` × `plot_h` plotting
/// area, estimated as plotters lays it out: rows of `LEGEND_FONT`-px text
/// (1.25 line height, average glyph 0.6 em), a 30-px sample, 10-px
/// margins and the 5-px offset from the corner.
pub(super) fn legend_size(panel: &Panel, plot_w: f64, plot_h: f64) -> (f64, f64) {
    let (w, h) = legend_px(panel);
    ((w / plot_w).min(1.0), (h / plot_h).min(1.0))
}

/// The legend box's width and height in pixels (see [`legend_size`]).
pub(super) fn legend_px(panel: &Panel) -> (f64, f64) {
    let labels = legend_labels(panel);
    let f = LEGEND_FONT as f64;
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    (
        0.5 * f * longest as f64 + 30.0 + 20.0 + 5.0,
        1.25 * f * labels.len() as f64 + 20.0 + 5.0,
    )
}

/// Whether the segment `p`–`q` (unit coordinates of the plotting area)
/// meets the box `u0..u1` × `v0..v1` (Liang–Barsky clipping).
pub(super) fn segment_meets_box(
    p: (f64, f64),
    q: (f64, f64),
    (u0, u1): (f64, f64),
    (v0, v1): (f64, f64),
) -> bool {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (d, lo, hi, start) in [(dx, u0, u1, p.0), (dy, v0, v1, p.1)] {
        if d == 0.0 {
            if start < lo || start > hi {
                return false;
            }
        } else {
            let (a, b) = ((lo - start) / d, (hi - start) / d);
            let (a, b) = if a < b { (a, b) } else { (b, a) };
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// How much of the panel's data a legend box of `size` (fractions) in the
/// corner (`right`, `upper`) would hide: the samples inside it, the line
/// segments through it and the reference lines across it.
pub(super) fn covered(
    panel: &Panel,
    extent: Extent,
    size: (f64, f64),
    right: bool,
    upper: bool,
) -> usize {
    let ((x0, x1), (y0, y1)) = (extent.x, extent.y);
    let (dx, dy) = (
        (x1 - x0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let (fw, fh) = size;
    let bu = if right { (1.0 - fw, 1.0) } else { (0.0, fw) };
    let bv = if upper { (1.0 - fh, 1.0) } else { (0.0, fh) };
    let unit = |&(x, y): &(f64, f64)| ((axis_x(panel.log_x, x) - x0) / dx, (y - y0) / dy);
    let inside = |(u, v): (f64, f64)| u >= bu.0 && u <= bu.1 && v >= bv.0 && v <= bv.1;
    let mut n = 0;
    for s in &panel.series {
        let pts: Vec<(f64, f64)> = s.points.iter().map(unit).collect();
        n += pts
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && inside(**p))
            .count();
        if matches!(s.mark, Mark::Line | Mark::Dashed) {
            n += pts
                .windows(2)
                .filter(|w| {
                    w.iter().all(|p| p.0.is_finite() && p.1.is_finite())
                        && !inside(w[0])
                        && !inside(w[1])
                        && segment_meets_box(w[0], w[1], bu, bv)
                })
                .count();
        }
    }
    n += panel
        .hlines
        .iter()
        .filter(|l| {
            let v = (l.at - y0) / dy;
            v >= bv.0 && v <= bv.1
        })
        .count();
    n += panel
        .vlines
        .iter()
        .filter(|l| {
            let u = (axis_x(panel.log_x, l.at) - x0) / dx;
            u >= bu.0 && u <= bu.1
        })
        .count();
    n
}

/// The corner of the legend box that hides the least data (the upper
/// right on a tie), with what it hides.
pub(super) fn best_corner(
    panel: &Panel,
    extent: Extent,
    size: (f64, f64),
) -> (SeriesLabelPosition, usize) {
    [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ]
    .into_iter()
    .map(|(c, right, upper)| (c, covered(panel, extent, size, right, upper)))
    .min_by_key(|c| c.1)
    .unwrap_or((SeriesLabelPosition::UpperRight, 0))
}

/// The ranges and the legend corner of a panel: the corner that hides no
/// data if there is one; otherwise the y axis grows at the top until the
/// legend fits above the data (headroom of the legend's height); `None`
/// when that would take more than [`MAX_HEADROOM`] of the height.
pub(super) fn layout(panel: &Panel, plot_w: f64, plot_h: f64) -> Option<Layout> {
    let size = legend_size(panel, plot_w, plot_h);
    let (x, y) = ranges(panel, plot_w, plot_h, 0.0);
    let extent = Extent { x, y };
    if legend_labels(panel).is_empty() {
        return Some(Layout {
            extent,
            corner: SeriesLabelPosition::UpperRight,
        });
    }
    let (corner, hidden) = best_corner(panel, extent, size);
    if hidden == 0 {
        return Some(Layout { extent, corner });
    }
    let headroom = size.1 + 0.03;
    if headroom > MAX_HEADROOM {
        return None;
    }
    let (x, y) = ranges(panel, plot_w, plot_h, headroom);
    let extent = Extent { x, y };
    // Data clipped by a fixed y range can still cross the headroom.
    [
        (SeriesLabelPosition::UpperRight, true),
        (SeriesLabelPosition::UpperLeft, false),
    ]
    .into_iter()
    .find(|&(_, right)| covered(panel, extent, size, right, true) == 0)
    .map(|(corner, _)| Layout { extent, corner })
}

/// How a legend entry shows its curve.
pub(super) enum Sample {
    /// The shaded band.
    Band,
    /// A line in a colour, width and dash pattern (`None`: solid).
    Line(RGBColor, u32, Option<(u32, u32)>),
    /// A marker.
    Point(RGBColor),
    /// A cross.
    Cross(RGBColor),
}

/// The legend entries with their samples, in the order of
/// [`legend_labels`] and in the styles the layers draw.
pub(super) fn legend_samples(panel: &Panel) -> Vec<(&str, Sample)> {
    let mut entries: Vec<(&str, Sample)> = Vec::new();
    if let Some(band) = &panel.band {
        entries.push((band.2.as_str(), Sample::Band));
    }
    let grey = RGBColor(120, 120, 120);
    for c in panel.circles.iter().filter(|c| !c.label.is_empty()) {
        entries.push((c.label.as_str(), Sample::Line(grey, 1, Some((6, 4)))));
    }
    for (series, c) in panel.series.iter().zip(panel.colours()) {
        let colour = PALETTE[c % PALETTE.len()];
        let sample = match series.mark {
            Mark::Line | Mark::Dashed => Sample::Line(colour, 2, dash_of(series.mark, c)),
            Mark::Points => Sample::Point(colour),
            Mark::Crosses => Sample::Cross(colour),
        };
        entries.push((series.label.as_str(), sample));
    }
    for (k, line) in panel.hlines.iter().enumerate() {
        let colour = hline_colour(panel, k);
        if !line.label.is_empty() {
            entries.push((line.label.as_str(), Sample::Line(colour, 2, Some((10, 5)))));
        }
    }
    for line in panel.vlines.iter().filter(|l| !l.label.is_empty()) {
        entries.push((
            line.label.as_str(),
            Sample::Line(PURPLE_LINE, 2, Some((10, 5))),
        ));
    }
    entries
}

/// The legend in the strip right of the plotting area, from its upper
/// left corner `at` (pixels of the panel's area): one row per entry.
pub(super) fn draw_strip_legend<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let row = (1.25 * LEGEND_FONT as f64).round() as i32;
    let text = TextStyle::from(("sans-serif", LEGEND_FONT).into_font())
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (label, sample)) in legend_samples(panel).into_iter().enumerate() {
        let (x, y) = (at.0, at.1 + row * k as i32 + row / 2);
        match sample {
            Sample::Band => area.draw(&Rectangle::new(
                [(x, y - 5), (x + 26, y + 5)],
                BAND_SHADE.filled(),
            )),
            Sample::Line(colour, width, dash) => {
                let (on, off) = dash.unwrap_or((100, 1));
                let style = ShapeStyle::from(&colour).stroke_width(width);
                area.draw(&DashedPathElement::new(
                    vec![(x, y), (x + 26, y)],
                    on,
                    off,
                    style,
                ))
            }
            Sample::Point(colour) => area.draw(&plotters::element::Circle::new(
                (x + 13, y),
                3,
                colour.filled(),
            )),
            Sample::Cross(colour) => area.draw(&Cross::new((x + 13, y), 4, colour.stroke_width(2))),
        }
        .map_err(plot_error)?;
        area.draw(&Text::new(label.to_string(), (x + 34, y), text.clone()))
            .map_err(plot_error)?;
    }
    Ok(())
}

/// The colour of horizontal line `k`: the first line red, the others
/// grey; a line without a label (the mirror of a ± pair) takes the
/// colour of the line before it.
pub(super) fn hline_colour(panel: &Panel, k: usize) -> RGBColor {
    let own = (0..=k)
        .rev()
        .find(|&j| j == 0 || !panel.hlines[j].label.is_empty())
        .unwrap_or(0);
    if own == 0 {
        RED_LINE
    } else {
        GREY_LINE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mirror_of_a_pair_has_the_colour_of_its_line() {
        let p = Panel::new("t [s]", "e [m]")
            .hline(1.0, "lane edge")
            .hline(-1.0, "")
            .hline(2.0, "limit")
            .hline(-2.0, "");
        let c: Vec<RGBColor> = (0..4).map(|k| hline_colour(&p, k)).collect();
        assert_eq!(c, [RED_LINE, RED_LINE, GREY_LINE, GREY_LINE]);
    }
}
