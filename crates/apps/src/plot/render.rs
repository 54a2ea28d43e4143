//! Drawing a [`Figure`] with `plotters`: the SVG and PNG backends, the
//! title, and each panel as a sequence of layers (axes and mesh, shaded
//! band, circles, series, reference lines, legend).

use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use super::axes::{format_tick, ranges};
use super::figure::{Figure, Mark, Panel, Series};
use super::thin::{split_finite, thin};
use crate::error::AppError;

impl Figure {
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
    let (x, y) = ranges(panel, plot_w, plot_h);
    let extent = Extent { x, y };
    let mut chart = axes_and_mesh(panel, area, extent)?;
    draw_band(&mut chart, panel, extent)?;
    draw_circles(&mut chart, panel)?;
    let mut colour_slot = 0usize;
    for series in &panel.series {
        let c = series.colour.unwrap_or_else(|| {
            let c = colour_slot;
            colour_slot += 1;
            c
        });
        let colour = PALETTE[c % PALETTE.len()];
        draw_series(&mut chart, series, colour, panel.log_x, extent, plot_w)?;
    }
    draw_reference_lines(&mut chart, panel, extent)?;
    draw_legend(
        &mut chart,
        panel,
        legend_corner(panel, extent, plot_w, plot_h),
    )
}

/// The corner of the legend box: of the four, the one that covers the
/// fewest data points (the upper right on a tie).  The box is sized from
/// the entries as the legend draws them (13-px labels, 18-px rows).
fn legend_corner(panel: &Panel, extent: Extent, plot_w: f64, plot_h: f64) -> SeriesLabelPosition {
    let entries = panel.series.len() + panel.hlines.len() + panel.vlines.len();
    let longest = panel
        .series
        .iter()
        .map(|s| s.label.chars().count())
        .chain(panel.hlines.iter().map(|l| l.label.chars().count()))
        .chain(panel.vlines.iter().map(|l| l.label.chars().count()))
        .max()
        .unwrap_or(0);
    let fw = ((7.0 * longest as f64 + 45.0) / plot_w).min(1.0);
    let fh = ((18.0 * entries.max(1) as f64 + 12.0) / plot_h).min(1.0);
    let ((x0, x1), (y0, y1)) = (extent.x, extent.y);
    let (dx, dy) = (
        (x1 - x0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let covered = |right: bool, upper: bool| -> usize {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|&&(x, y)| {
                let (u, v) = ((axis_x(panel.log_x, x) - x0) / dx, (y - y0) / dy);
                let in_x = if right { u >= 1.0 - fw } else { u <= fw };
                let in_y = if upper { v >= 1.0 - fh } else { v <= fh };
                u.is_finite() && v.is_finite() && in_x && in_y
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|&(_, right, upper)| covered(right, upper))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0)
}

/// The chart with its caption, axis descriptions, tick labels and grid.
fn axes_and_mesh<'a, DB: DrawingBackend>(
    panel: &Panel,
    area: &'a DrawingArea<DB, Shift>,
    extent: Extent,
) -> Result<Chart<'a, DB>, AppError>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = (extent.x, extent.y);
    let log = panel.log_x;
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
        let shade = RGBColor(0, 114, 178).mix(0.12);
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

/// One series in its colour: lines split at non-finite samples and
/// thinned to the `plot_w` pixel columns (one legend entry), or markers.
fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    series: &Series,
    colour: RGBColor,
    log: bool,
    extent: Extent,
    plot_w: f64,
) -> Result<(), AppError>
where
    DB::ErrorType: 'static,
{
    let style = ShapeStyle::from(&colour).stroke_width(2);
    let segments = split_finite(&series.points, |x| axis_x(log, x));
    match series.mark {
        Mark::Line | Mark::Dashed => {
            let mut first = true;
            let columns = plot_w.ceil() as usize;
            for segment in segments {
                let segment = thin(segment, extent.x, columns);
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
                vec![(axis_x(log, line.at), y0), (axis_x(log, line.at), y1)],
                10,
                5,
                style,
            ))
            .map_err(plot_error)?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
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
            .label_font(("sans-serif", 13))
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

    #[test]
    fn the_legend_goes_to_the_corner_with_the_fewest_points() {
        // Hand-made case: a ramp that fills the upper right and lower left;
        // the two free corners are the upper left and the lower right, and
        // the upper left comes first in the order of preference.
        let ramp: Vec<(f64, f64)> = (0..=100).map(|k| (k as f64, k as f64)).collect();
        let p = Panel::new("x", "y").series(Series::line("ramp", ramp.clone()));
        let e = Extent {
            x: (0.0, 100.0),
            y: (0.0, 100.0),
        };
        assert!(matches!(
            legend_corner(&p, e, 800.0, 300.0),
            SeriesLabelPosition::UpperLeft
        ));
        // Points only in the upper half: a lower corner.
        let top =
            Panel::new("x", "y").series(Series::line("top", ramp.iter().map(|&(x, _)| (x, 95.0))));
        assert!(matches!(
            legend_corner(&top, e, 800.0, 300.0),
            SeriesLabelPosition::LowerRight
        ));
        // An empty panel keeps the upper right.
        assert!(matches!(
            legend_corner(&Panel::new("x", "y"), e, 800.0, 300.0),
            SeriesLabelPosition::UpperRight
        ));
    }

    #[test]
    fn combining_accents_become_spacing_accents() {
        assert_eq!(spacing_accents("β\u{0302} σ\u{0304} x\u{0307}"), "βˆ σ¯ x˙");
    }
}
