//! Drawing a [`Figure`] with `plotters`: the SVG and PNG backends, the
//! title, and each panel as a sequence of layers (axes and mesh, shaded
//! band, circles, series, reference lines, legend).

use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};

use super::axes::{format_tick, ranges};
use super::figure::{Figure, Mark, Panel, Series};
use super::thin::{split_finite, thin};
use crate::error::AppError;

mod legend;
use legend::*;

impl Figure {
    fn height(&self) -> u32 {
        TITLE_HEIGHT + self.panel_height * self.panels.len().max(1) as u32
    }

    /// The width of the legend strip on the right of every panel: 0 when
    /// every legend fits inside its panel (a free corner, or headroom of
    /// at most [`MAX_HEADROOM`]); otherwise the widest legend, the same in
    /// every panel so that the x axes stay aligned.  The strip widens the
    /// figure, so the plotting areas keep their size.
    fn legend_strip(&self) -> u32 {
        let inside = self.panels.iter().all(|p| {
            let (w, h) = plot_size(p, (self.width, self.panel_height), 0);
            layout(p, w, h).is_some()
        });
        if inside {
            return 0;
        }
        self.panels
            .iter()
            .filter(|p| !legend_labels(p).is_empty())
            .map(|p| legend_px(p).0.ceil() as u32 + LEGEND_GAP)
            .max()
            .unwrap_or(0)
    }

    fn total_width(&self) -> u32 {
        self.width + self.legend_strip()
    }

    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> Result<String, AppError> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (self.total_width(), self.height()))
                .into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(plot_error)?;
        }
        Ok(svg)
    }

    /// The figure as a PNG image (8-bit RGB).
    pub fn to_png(&self) -> Result<Vec<u8>, AppError> {
        let (w, h) = (self.total_width(), self.height());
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
        top.titled(&self.title, ("sans-serif", TITLE_FONT))
            .map_err(plot_error)?;
        if self.panels.is_empty() {
            return Ok(());
        }
        let areas = rest.split_evenly((self.panels.len(), 1));
        let strip = self.legend_strip();
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area, strip)?;
        }
        Ok(())
    }
}

const TITLE_HEIGHT: u32 = 40;

/// Font sizes in pixels at the SVG's native size, chosen to stay readable
/// when a 900-px figure fills a slide: figure title, panel title, axis
/// titles, tick labels, legend entries.
/// plotters writes an SVG font size of `size / 1.24`: tick labels and
/// legend come out at 12.9 and 12.1 px, axis and panel titles at 16.1 px,
/// the figure title at 19.4 px.
const TITLE_FONT: u32 = 24;
const CAPTION_FONT: u32 = 20;
const AXIS_TITLE_FONT: u32 = 20;
const TICK_FONT: u32 = 16;
const LEGEND_FONT: u32 = 15;

/// The largest fraction of a panel's height given to a legend above the
/// data; a taller legend goes into a strip on the right.
const MAX_HEADROOM: f64 = 0.4;
/// The gap between the plotting area and a legend strip.
const LEGEND_GAP: u32 = 12;

/// The pixels around the plotting area: left (tick labels and y title),
/// bottom (tick labels and x title), right, and the top margin plus the
/// panel title.
const Y_LABEL_AREA: u32 = 84;
const X_LABEL_AREA: u32 = 50;
const MARGIN: u32 = 8;
const MARGIN_RIGHT: u32 = 20;

/// Dash pattern (dash, gap in pixels) of each palette colour, so that the
/// curves stay apart in a grey-scale print; `None` is solid.
const DASHES: [Option<(u32, u32)>; 8] = [
    None,
    Some((14, 4)),
    Some((5, 3)),
    Some((2, 3)),
    Some((22, 5)),
    Some((9, 3)),
    Some((3, 7)),
    Some((11, 8)),
];

/// The pattern of a `Mark::Dashed` series whose colour is drawn solid.
const DEFAULT_DASH: (u32, u32) = (8, 5);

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

/// The chart of one panel: f64 axes in data coordinates.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The x coordinate on the drawn axis (`log10 x` on a log axis).
fn axis_x(log: bool, x: f64) -> f64 {
    if log {
        x.log10()
    } else {
        x
    }
}

/// The drawn x and y ranges of a panel.
#[derive(Clone, Copy)]
struct Extent {
    x: (f64, f64),
    y: (f64, f64),
}

/// The plotting area's size (pixels) of a panel drawn in an area of
/// `(w, h)` pixels with a legend strip of `strip` pixels on the right.
fn plot_size(panel: &Panel, (w, h): (u32, u32), strip: u32) -> (f64, f64) {
    let caption = if panel.title.is_empty() {
        0
    } else {
        CAPTION_FONT + 6
    };
    (
        (w as f64 - (Y_LABEL_AREA + MARGIN + MARGIN_RIGHT + strip) as f64).max(10.0),
        (h as f64 - (X_LABEL_AREA + 2 * MARGIN + caption) as f64).max(10.0),
    )
}

/// One panel; `strip > 0`: its legend in a strip of that width on the
/// right of the plotting area instead of inside it.
fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    strip: u32,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let (plot_w, plot_h) = plot_size(panel, area.dim_in_pixel(), strip);
    let layout = match (strip, layout(panel, plot_w, plot_h)) {
        (0, Some(l)) => l,
        _ => {
            let (x, y) = ranges(panel, plot_w, plot_h, 0.0);
            Layout {
                extent: Extent { x, y },
                corner: SeriesLabelPosition::Coordinate(plot_w as i32 + LEGEND_GAP as i32, 0),
            }
        }
    };
    let extent = layout.extent;
    let mut chart = axes_and_mesh(panel, area, extent, strip)?;
    if strip > 0 {
        // plotters clips its own legend to the plotting area: the strip's
        // legend is drawn on the panel, right of the plotting area.
        let (left, top) = {
            let (x, y) = chart.plotting_area().get_pixel_range();
            (
                x.end - area.get_base_pixel().0 + LEGEND_GAP as i32,
                y.start - area.get_base_pixel().1,
            )
        };
        draw_strip_legend(panel, area, (left, top))?;
    }
    draw_band(&mut chart, panel, extent)?;
    draw_circles(&mut chart, panel)?;
    for (series, c) in panel.series.iter().zip(panel.colours()) {
        draw_series(&mut chart, series, c, panel.log_x, extent, plot_w)?;
    }
    draw_reference_lines(&mut chart, panel, extent)?;
    if strip > 0 {
        return Ok(());
    }
    draw_legend(&mut chart, panel, layout.corner)
}

/// The dash pattern of a line series of palette colour `c`.
fn dash_of(mark: Mark, c: usize) -> Option<(u32, u32)> {
    match (mark, DASHES[c % DASHES.len()]) {
        (_, Some(d)) => Some(d),
        (Mark::Dashed, None) => Some(DEFAULT_DASH),
        _ => None,
    }
}

/// The colours of the first horizontal line (the bound), the others, the
/// vertical lines and the band.
const RED_LINE: RGBColor = RGBColor(200, 30, 30);
const GREY_LINE: RGBColor = RGBColor(90, 90, 90);
const PURPLE_LINE: RGBColor = RGBColor(130, 60, 160);
const BAND_SHADE: RGBAColor = RGBAColor(0, 114, 178, 0.12);

/// The chart with its caption, axis descriptions, tick labels and grid.
fn axes_and_mesh<'a, DB: DrawingBackend>(
    panel: &Panel,
    area: &'a DrawingArea<DB, Shift>,
    extent: Extent,
    strip: u32,
) -> Result<Chart<'a, DB>, AppError>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = (extent.x, extent.y);
    let log = panel.log_x;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", CAPTION_FONT))
        .margin(MARGIN)
        .margin_right(MARGIN_RIGHT + strip)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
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
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", AXIS_TITLE_FONT))
        .draw()
        .map_err(plot_error)?;
    Ok(chart)
}

/// The shaded x interval, clipped to the drawn range.
fn draw_band<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
    extent: Extent,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = (extent.x, extent.y);
    let log = panel.log_x;
    if let Some((lo, hi, label)) = &panel.band {
        let shade = BAND_SHADE;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [
                    (axis_x(log, *lo).max(x0), y0),
                    (axis_x(log, *hi).min(x1), y1),
                ],
                shade.filled(),
            )))
            .map_err(plot_error)?
            .label(label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], shade.filled()));
    }
    Ok(())
}

/// The circles, dashed grey, as 200-segment polygons.
fn draw_circles<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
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
    Ok(())
}

/// One series in the palette colour `c` and its dash pattern: lines
/// split at non-finite samples and thinned to the `plot_w` pixel columns
/// (one legend entry), or markers.
fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    series: &Series,
    c: usize,
    log: bool,
    extent: Extent,
    plot_w: f64,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let colour = PALETTE[c % PALETTE.len()];
    let style = ShapeStyle::from(&colour).stroke_width(2);
    let segments = split_finite(&series.points, |x| axis_x(log, x));
    match series.mark {
        Mark::Line | Mark::Dashed => {
            let dash = dash_of(series.mark, c);
            let mut first = true;
            let columns = plot_w.ceil() as usize;
            for segment in segments {
                let segment = thin(segment, extent.x, columns);
                let drawn = match dash {
                    None => chart
                        .draw_series(LineSeries::new(segment, style))
                        .map_err(plot_error)?,
                    Some((on, off)) => chart
                        .draw_series(DashedLineSeries::new(segment, on, off, style))
                        .map_err(plot_error)?,
                };
                if first {
                    first = false;
                    drawn.label(series.label.as_str()).legend(move |(x, y)| {
                        // A solid line is a dash longer than the sample.
                        let (on, off) = dash.unwrap_or((100, 1));
                        DashedPathElement::new(vec![(x, y), (x + 26, y)], on, off, style)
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
    Ok(())
}

/// The horizontal lines (the first red, the others grey) and the vertical
/// lines (purple), dashed across the drawn range.
fn draw_reference_lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
    extent: Extent,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = (extent.x, extent.y);
    let log = panel.log_x;
    for (k, line) in panel.hlines.iter().enumerate() {
        let colour = legend::hline_colour(panel, k);
        let style = ShapeStyle::from(&colour).stroke_width(2);
        let drawn = chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, line.at), (x1, line.at)],
                10,
                5,
                style,
            ))
            .map_err(plot_error)?;
        // A line without a label (the mirror of a ± pair) has no entry.
        if !line.label.is_empty() {
            drawn
                .label(line.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    for line in &panel.vlines {
        let style = ShapeStyle::from(&PURPLE_LINE).stroke_width(2);
        let drawn = chart
            .draw_series(DashedLineSeries::new(
                vec![(axis_x(log, line.at), y0), (axis_x(log, line.at), y1)],
                10,
                5,
                style,
            ))
            .map_err(plot_error)?;
        if !line.label.is_empty() {
            drawn
                .label(line.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    Ok(())
}

/// The legend box in the corner `corner`, when the panel has entries.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    panel: &Panel,
    corner: SeriesLabelPosition,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let has_legend = !panel.series.is_empty()
        || !panel.hlines.is_empty()
        || !panel.vlines.is_empty()
        || panel.band.is_some();
    if has_legend {
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", LEGEND_FONT))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// The legend box of `layout` of `panel` on an 800 × 250 px plotting
    /// area, in unit coordinates.
    fn legend_box(panel: &Panel, l: &Layout) -> ((f64, f64), (f64, f64)) {
        let (fw, fh) = legend_size(panel, 800.0, 250.0);
        match l.corner {
            SeriesLabelPosition::UpperRight => ((1.0 - fw, 1.0), (1.0 - fh, 1.0)),
            SeriesLabelPosition::UpperLeft => ((0.0, fw), (1.0 - fh, 1.0)),
            SeriesLabelPosition::LowerRight => ((1.0 - fw, 1.0), (0.0, fh)),
            _ => ((0.0, fw), (0.0, fh)),
        }
    }

    /// The samples of `panel` that fall inside the legend box of `l`.
    fn hidden_points(panel: &Panel, l: &Layout) -> usize {
        let ((u0, u1), (v0, v1)) = legend_box(panel, l);
        let ((x0, x1), (y0, y1)) = (l.extent.x, l.extent.y);
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|&&(x, y)| {
                let (u, v) = ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
                u >= u0 && u <= u1 && v >= v0 && v <= v1
            })
            .count()
    }

    #[test]
    fn the_legend_goes_to_the_corner_without_data() {
        // Data filling the upper right quarter: the legend goes to the
        // upper left, the first free corner in the order of preference.
        let cloud: Vec<(f64, f64)> = (0..400)
            .map(|k| (50.0 + (k % 20) as f64 * 2.5, 50.0 + (k / 20) as f64 * 2.5))
            .chain([(0.0, 0.0)])
            .collect();
        let p = Panel::new("x [m]", "y [m]").series(Series::points("cloud", cloud));
        let l = layout(&p, 800.0, 250.0).unwrap();
        assert!(matches!(l.corner, SeriesLabelPosition::UpperLeft));
        assert_eq!(hidden_points(&p, &l), 0);
        // A ramp leaves the upper left and lower right free; its line
        // segments, not only its two samples, count.
        let ramp =
            Panel::new("x [m]", "y [m]").series(Series::line("ramp", [(0.0, 0.0), (1.0, 1.0)]));
        assert!(matches!(
            layout(&ramp, 800.0, 250.0).unwrap().corner,
            SeriesLabelPosition::UpperLeft
        ));
        // A panel without legend entries keeps the upper right.
        let empty = layout(&Panel::new("x [m]", "y [m]"), 800.0, 250.0).unwrap();
        assert!(matches!(empty.corner, SeriesLabelPosition::UpperRight));
    }

    #[test]
    fn a_legend_without_a_free_corner_gets_headroom_above_the_data() {
        // A sine over the whole width touches all four corners.
        let sine: Vec<(f64, f64)> = (0..=2000)
            .map(|k| {
                let t = k as f64 * 0.01;
                (t, (2.0 * std::f64::consts::PI * t).sin())
            })
            .collect();
        let p = Panel::new("t [s]", "y [m]")
            .series(Series::line("sine", sine.clone()))
            .series(Series::dashed(
                "shifted",
                sine.iter().map(|&(t, y)| (t, -y)),
            ))
            .hline(1.0, "upper bound");
        let plain = ranges(&p, 800.0, 250.0, 0.0);
        let l = layout(&p, 800.0, 250.0).unwrap();
        assert!(l.extent.y.1 > plain.1 .1, "the y axis grew at the top");
        assert_eq!(l.extent.y.0, plain.1 .0);
        assert!(matches!(
            l.corner,
            SeriesLabelPosition::UpperRight | SeriesLabelPosition::UpperLeft
        ));
        assert_eq!(hidden_points(&p, &l), 0);
        assert_eq!(
            covered(
                &p,
                l.extent,
                legend_size(&p, 800.0, 250.0),
                l_right(&l),
                true
            ),
            0,
            "no sample, segment or reference line under the legend"
        );
    }

    fn l_right(l: &Layout) -> bool {
        matches!(
            l.corner,
            SeriesLabelPosition::UpperRight | SeriesLabelPosition::LowerRight
        )
    }

    #[test]
    fn a_legend_too_tall_for_headroom_goes_beside_every_panel() {
        let sine: Vec<(f64, f64)> = (0..=200)
            .map(|k| (k as f64, (k as f64 * 0.3).sin()))
            .collect();
        let mut tall = Panel::new("t [s]", "y [m]");
        for k in 0..9 {
            tall = tall.series(Series::line(format!("curve {k}"), sine.clone()));
        }
        assert!(layout(&tall, 800.0, 230.0).is_none());
        let fig = Figure::new("f")
            .panel(tall)
            .panel(Panel::new("t [s]", "y [m]").series(Series::line("the only curve", sine)));
        let svg = fig.to_svg().unwrap();
        // Both panels keep their legend entries with their samples, now in
        // a strip that widens the figure.
        assert!(svg.contains("curve 8") && svg.contains("the only curve"));
        assert_eq!(legend_samples(&fig.panels[0]).len(), 9);
        assert!(fig.legend_strip() > 0 && fig.total_width() > fig.width);
        assert!(svg.contains(&format!("width=\"{}\"", fig.total_width())));
        assert!(fig.to_png().is_ok());
    }

    #[test]
    fn figures_use_presentation_fonts_and_dashes() {
        let fig = Figure::new("f").panel(
            Panel::new("t [s]", "y [m]")
                .series(Series::line("a", [(0.0, 0.0), (1.0, 1.0)]))
                .series(Series::line("b", [(0.0, 1.0), (1.0, 0.0)])),
        );
        let svg = fig.to_svg().unwrap();
        let sizes: Vec<f64> = svg
            .match_indices("font-size=\"")
            .filter_map(|(i, m)| {
                let rest = &svg[i + m.len()..];
                rest[..rest.find('"')?].trim_end_matches("px").parse().ok()
            })
            .collect();
        assert!(!sizes.is_empty());
        assert!(sizes.iter().all(|&s| s >= 12.0), "{sizes:?}");
        assert!(sizes.iter().any(|&s| s >= 16.0), "axis titles: {sizes:?}");
        // The second series is dashed: more path pieces than two solid lines.
        assert_ne!(DASHES[0], DASHES[1]);
        assert!(DASHES.iter().skip(1).all(|d| d.is_some()));
    }

    #[test]
    fn combining_accents_become_spacing_accents() {
        assert_eq!(spacing_accents("β\u{0302} σ\u{0304} x\u{0307}"), "βˆ σ¯ x˙");
    }
}
