//! Figures as data, drawn to SVG and PNG with `plotters` (no system
//! libraries: the PNG text uses the DejaVu Sans font compiled into the
//! binary).
//!
//! A [`Figure`] is a column of [`Panel`]s sharing a title.  A panel holds
//! line or point [`Series`], horizontal/vertical reference lines, a shaded
//! x-band (e.g. the certified frequency band), circles (pole regions, cone
//! positions) and an optional log-scaled x axis.  Everything an engineer
//! reads is labelled: axis names with units, a legend per panel.
//!
//! ```
//! use lpvev_apps::plot::{Figure, Panel, Series};
//! let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
//! let fig = Figure::new("yaw rate").panel(
//!     Panel::new("t [s]", "r [rad/s]")
//!         .series(Series::line("measured", t.iter().map(|&t| (t, t.sin())))),
//! );
//! let svg = fig.to_svg().unwrap();
//! assert!(svg.contains("<svg"));
//! let png = fig.to_png().unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::error::AppError;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// A solid polyline.
    Line,
    /// A dashed polyline.
    Dashed,
    /// Unconnected markers (poles, samples).
    Points,
    /// Crosses (open-loop poles, alarms).
    Crosses,
}

/// One named curve of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// (x, y) samples; non-finite samples break the line and are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub mark: Mark,
    /// Colour index into the palette (defaults to the series position).
    pub colour: Option<usize>,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::with_mark(label, points, Mark::Line)
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::with_mark(label, points, Mark::Dashed)
    }

    /// Markers only.
    pub fn points(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::with_mark(label, points, Mark::Points)
    }

    /// Crosses only.
    pub fn crosses(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        Self::with_mark(label, points, Mark::Crosses)
    }

    /// Series from a time vector and a value vector of the same length.
    pub fn trace(label: impl Into<String>, t: &[f64], y: &[f64]) -> Self {
        Self::line(label, t.iter().copied().zip(y.iter().copied()))
    }

    /// Any style.
    pub fn with_mark(
        label: impl Into<String>,
        points: impl IntoIterator<Item = (f64, f64)>,
        mark: Mark,
    ) -> Self {
        Series {
            label: label.into(),
            points: points.into_iter().collect(),
            mark,
            colour: None,
        }
    }

    /// Fixes the palette colour (so that "uncontrolled" has one colour in
    /// every panel).
    pub fn colour(mut self, index: usize) -> Self {
        self.colour = Some(index);
        self
    }
}

/// A labelled reference line.
#[derive(Clone, Debug, PartialEq)]
pub struct RefLine {
    /// Position on the axis it is perpendicular to.
    pub at: f64,
    /// Legend entry.
    pub label: String,
}

/// A circle in data coordinates (pole-region disk, cone).
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    /// Centre x.
    pub cx: f64,
    /// Centre y.
    pub cy: f64,
    /// Radius (data units; use with [`Panel::equal_aspect`]).
    pub r: f64,
    /// Legend entry.
    pub label: String,
}

/// One set of axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Panel title (above the axes), may be empty.
    pub title: String,
    /// x-axis name with unit.
    pub x_label: String,
    /// y-axis name with unit.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Horizontal reference lines (thresholds, bounds).
    pub hlines: Vec<RefLine>,
    /// Vertical reference lines (fault time, alarm time).
    pub vlines: Vec<RefLine>,
    /// A shaded x interval with its label (certified band).
    pub band: Option<(f64, f64, String)>,
    /// Circles (pole regions).
    pub circles: Vec<Circle>,
    /// Logarithmic x axis (x values must be positive; others are dropped).
    pub log_x: bool,
    /// Same scale on both axes (pole maps, trajectories at true shape).
    pub equal_aspect: bool,
    /// Fixed x range instead of the data range.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range instead of the data range.
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    /// Empty panel with axis labels.
    pub fn new(x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Panel {
            title: String::new(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            band: None,
            circles: Vec::new(),
            log_x: false,
            equal_aspect: false,
            x_range: None,
            y_range: None,
        }
    }

    /// Sets the panel title.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = title.into();
        self
    }

    /// Adds a curve.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a horizontal reference line.
    pub fn hline(mut self, at: f64, label: impl Into<String>) -> Self {
        self.hlines.push(RefLine {
            at,
            label: label.into(),
        });
        self
    }

    /// Adds a vertical reference line.
    pub fn vline(mut self, at: f64, label: impl Into<String>) -> Self {
        self.vlines.push(RefLine {
            at,
            label: label.into(),
        });
        self
    }

    /// Shades the x interval `[lo, hi]`.
    pub fn band(mut self, lo: f64, hi: f64, label: impl Into<String>) -> Self {
        self.band = Some((lo, hi, label.into()));
        self
    }

    /// Adds a circle.
    pub fn circle(mut self, cx: f64, cy: f64, r: f64, label: impl Into<String>) -> Self {
        self.circles.push(Circle {
            cx,
            cy,
            r,
            label: label.into(),
        });
        self
    }

    /// Logarithmic x axis.
    pub fn log_x(mut self) -> Self {
        self.log_x = true;
        self
    }

    /// Equal scales on both axes.
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Fixes the x range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }
}

/// A titled column of panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title over all panels.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels (SVG user units).
    pub width: u32,
    /// Height of one panel in pixels.
    pub panel_height: u32,
}

impl Figure {
    /// Empty figure, 900 px wide, 320 px per panel.
    pub fn new(title: impl Into<String>) -> Self {
        Figure {
            title: title.into(),
            panels: Vec::new(),
            width: 900,
            panel_height: 320,
        }
    }

    /// Appends a panel.
    pub fn panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Sets the size.
    pub fn size(mut self, width: u32, panel_height: u32) -> Self {
        self.width = width;
        self.panel_height = panel_height;
        self
    }

    fn height(&self) -> u32 {
        TITLE_HEIGHT + self.panel_height * self.panels.len().max(1) as u32
    }

    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> Result<String, AppError> {
        let mut svg = String::new();
        {
            let root =
                SVGBackend::with_string(&mut svg, (self.width, self.height())).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(plot_error)?;
        }
        Ok(svg)
    }

    /// The figure as a PNG image (8-bit RGB).
    pub fn to_png(&self) -> Result<Vec<u8>, AppError> {
        let (w, h) = (self.width, self.height());
        let mut buffer = vec![0u8; (w as usize) * (h as usize) * 3];
        // The raster text renderer places glyphs one by one and cannot
        // stack combining accents (β̂, σ̄, ẋ); they become spacing accents.
        let raster = self.map_text(spacing_accents);
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            raster.draw(&root)?;
            root.present().map_err(plot_error)?;
        }
        let mut png_bytes = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut png_bytes, w, h);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder
                .write_header()
                .map_err(|e| AppError::Plot(e.to_string()))?;
            writer
                .write_image_data(&buffer)
                .map_err(|e| AppError::Plot(e.to_string()))?;
        }
        Ok(png_bytes)
    }

    /// The same figure with every text passed through `f`.
    fn map_text(&self, f: fn(&str) -> String) -> Figure {
        let mut fig = self.clone();
        fig.title = f(&fig.title);
        for p in &mut fig.panels {
            p.title = f(&p.title);
            p.x_label = f(&p.x_label);
            p.y_label = f(&p.y_label);
            for s in &mut p.series {
                s.label = f(&s.label);
            }
            for l in p.hlines.iter_mut().chain(p.vlines.iter_mut()) {
                l.label = f(&l.label);
            }
            for c in &mut p.circles {
                c.label = f(&c.label);
            }
            if let Some(band) = &mut p.band {
                band.2 = f(&band.2);
            }
        }
        fig
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), AppError>
    where
        DB::ErrorType: 'static,
    {
        register_fonts();
        root.fill(&WHITE).map_err(plot_error)?;
        let (top, rest) = root.split_vertically(TITLE_HEIGHT);
        top.titled(&self.title, ("sans-serif", 22))
            .map_err(plot_error)?;
        if self.panels.is_empty() {
            return Ok(());
        }
        let areas = rest.split_evenly((self.panels.len(), 1));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area)?;
        }
        Ok(())
    }
}

const TITLE_HEIGHT: u32 = 36;

/// Colour-blind-friendly palette (Okabe–Ito), black first for "truth".
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
];

/// Replaces combining accents by their spacing forms (β̂ → βˆ, σ̄ → σ¯).
fn spacing_accents(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\u{0302}' => '\u{02C6}',
            '\u{0303}' => '\u{02DC}',
            '\u{0304}' | '\u{0305}' => '\u{00AF}',
            '\u{0307}' => '\u{02D9}',
            '\u{0308}' => '\u{00A8}',
            other => other,
        })
        .collect()
}

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; registering can only fail on a corrupt
        // font, in which case text is simply not drawn.
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

fn plot_error<E: std::error::Error + Send + Sync + 'static>(
    e: DrawingAreaErrorKind<E>,
) -> AppError {
    AppError::Plot(e.to_string())
}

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

/// The panel's data ranges after log transform, padding and aspect.
fn ranges(panel: &Panel, width_px: f64, height_px: f64) -> ((f64, f64), (f64, f64)) {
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

fn format_tick(v: f64, log: bool) -> String {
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

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    let plot_w = (w as f64 - 90.0).max(10.0);
    let plot_h = (h as f64 - 70.0).max(10.0);
    let ((x0, x1), (y0, y1)) = ranges(panel, plot_w, plot_h);
    let log = panel.log_x;
    let tx = move |x: f64| if log { x.log10() } else { x };

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(8)
        .margin_right(20)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_error)?;
    let x_fmt = |v: &f64| format_tick(*v, log);
    let y_fmt = |v: &f64| format_tick(*v, false);
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(plot_error)?;

    if let Some((lo, hi, label)) = &panel.band {
        let shade = RGBColor(0, 114, 178).mix(0.12);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(tx(*lo).max(x0), y0), (tx(*hi).min(x1), y1)],
                shade.filled(),
            )))
            .map_err(plot_error)?
            .label(label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], shade.filled()));
    }

    let mut colour_slot = 0usize;
    let mut next_colour = |explicit: Option<usize>| -> RGBColor {
        let c = explicit.unwrap_or_else(|| {
            let c = colour_slot;
            colour_slot += 1;
            c
        });
        PALETTE[c % PALETTE.len()]
    };

    for circle in &panel.circles {
        let colour = RGBColor(120, 120, 120);
        let n = 200;
        let pts: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                (
                    circle.cx + circle.r * a.cos(),
                    circle.cy + circle.r * a.sin(),
                )
            })
            .collect();
        let style = ShapeStyle::from(&colour).stroke_width(1);
        let series = chart
            .draw_series(DashedLineSeries::new(pts, 6, 4, style))
            .map_err(plot_error)?;
        if !circle.label.is_empty() {
            series.label(circle.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(1))
            });
        }
    }

    for series in &panel.series {
        let colour = next_colour(series.colour);
        let style = ShapeStyle::from(&colour).stroke_width(2);
        let segments = split_finite(&series.points, tx);
        match series.mark {
            Mark::Line | Mark::Dashed => {
                let mut first = true;
                let columns = plot_w.ceil() as usize;
                for segment in segments {
                    let segment = thin(segment, (x0, x1), columns);
                    let drawn = if series.mark == Mark::Line {
                        chart
                            .draw_series(LineSeries::new(segment, style))
                            .map_err(plot_error)?
                    } else {
                        chart
                            .draw_series(DashedLineSeries::new(segment, 8, 5, style))
                            .map_err(plot_error)?
                    };
                    if first {
                        first = false;
                        let dashed = series.mark == Mark::Dashed;
                        drawn.label(series.label.as_str()).legend(move |(x, y)| {
                            if dashed {
                                PathElement::new(vec![(x, y), (x + 8, y)], style)
                            } else {
                                PathElement::new(vec![(x, y), (x + 18, y)], style)
                            }
                        });
                    }
                }
            }
            Mark::Points => {
                let pts: Vec<(f64, f64)> = segments.into_iter().flatten().collect();
                chart
                    .draw_series(
                        pts.into_iter()
                            .map(|p| plotters::element::Circle::new(p, 3, colour.filled())),
                    )
                    .map_err(plot_error)?
                    .label(series.label.as_str())
                    .legend(move |(x, y)| {
                        plotters::element::Circle::new((x + 9, y), 3, colour.filled())
                    });
            }
            Mark::Crosses => {
                let pts: Vec<(f64, f64)> = segments.into_iter().flatten().collect();
                chart
                    .draw_series(
                        pts.into_iter()
                            .map(|p| Cross::new(p, 4, colour.stroke_width(2))),
                    )
                    .map_err(plot_error)?
                    .label(series.label.as_str())
                    .legend(move |(x, y)| Cross::new((x + 9, y), 4, colour.stroke_width(2)));
            }
        }
    }

    let grey = RGBColor(90, 90, 90);
    for (k, line) in panel.hlines.iter().enumerate() {
        let colour = if k == 0 { RGBColor(200, 30, 30) } else { grey };
        let style = ShapeStyle::from(&colour).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, line.at), (x1, line.at)],
                10,
                5,
                style,
            ))
            .map_err(plot_error)?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    for line in &panel.vlines {
        let colour = RGBColor(130, 60, 160);
        let style = ShapeStyle::from(&colour).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(tx(line.at), y0), (tx(line.at), y1)],
                10,
                5,
                style,
            ))
            .map_err(plot_error)?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }

    let has_legend = !panel.series.is_empty()
        || !panel.hlines.is_empty()
        || !panel.vlines.is_empty()
        || panel.band.is_some();
    if has_legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}

/// Splits a polyline at non-finite samples, transforming x.
/// The points of a polyline that a `columns`-pixel-wide plot of the x
/// range `xr` can show: when `x` is non-decreasing and the line has more
/// than four points per pixel column, each column keeps its first, lowest,
/// highest and last point (in x order), so every column spans the same
/// vertical extent and joins its neighbours as the full line does.  Other
/// lines (fewer points, or `x` going back, e.g. a trajectory) are returned
/// unchanged.
fn thin(points: Vec<(f64, f64)>, xr: (f64, f64), columns: usize) -> Vec<(f64, f64)> {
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

fn split_finite(points: &[(f64, f64)], tx: impl Fn(f64) -> f64) -> Vec<Vec<(f64, f64)>> {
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
    fn empty_and_degenerate_panels_draw() {
        let fig = Figure::new("empty")
            .panel(Panel::new("x", "y"))
            .panel(Panel::new("x", "y").series(Series::line("const", [(0.0, 1.0), (1.0, 1.0)])))
            .panel(
                Panel::new("x", "y")
                    .series(Series::line("nan", [(f64::NAN, 1.0), (0.0, f64::INFINITY)])),
            );
        assert!(fig.to_svg().is_ok());
        assert!(fig.to_png().is_ok());
    }

    #[test]
    fn equal_aspect_has_equal_scales() {
        let p = Panel::new("Re", "Im")
            .equal_aspect()
            .series(Series::points("poles", [(-10.0, 1.0), (0.0, -1.0)]));
        let ((x0, x1), (y0, y1)) = ranges(&p, 400.0, 200.0);
        let sx = (x1 - x0) / 400.0;
        let sy = (y1 - y0) / 200.0;
        assert!((sx - sy).abs() < 1e-12 * sx);
    }

    #[test]
    fn log_axis_drops_nonpositive_x() {
        let s = split_finite(&[(-1.0, 1.0), (1.0, 2.0), (10.0, 3.0)], f64::log10);
        assert_eq!(s, vec![vec![(0.0, 2.0), (1.0, 3.0)]]);
    }

    #[test]
    fn combining_accents_become_spacing_accents() {
        assert_eq!(spacing_accents("β\u{0302} σ\u{0304} x\u{0307}"), "βˆ σ¯ x˙");
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(format_tick(0.25, false), "0.25");
        assert_eq!(format_tick(2.0, true), "1e2");
        assert_eq!(format_tick(12345.0, false), "1.2e4");
        assert_eq!(format_tick(-2.2e-16, false), "0");
    }
}
