//! The figure as data: a [`Figure`] is a titled column of [`Panel`]s, each
//! holding [`Series`], reference lines, a shaded band and circles, built
//! with chained setters.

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

    /// Draws the certified bound `gamma` of a singular-value or H∞-norm
    /// plot as the first (red) horizontal line, labelled
    /// `certified γ = …`; with the true worst-case peak, a second (grey)
    /// line at the peak and the ratio `γ / true peak` in the label, so
    /// that the tightness of the bound shows.
    pub fn certified_bound(mut self, gamma: f64, true_peak: Option<f64>) -> Self {
        let mut label = format!("certified γ = {}", significant(gamma));
        if let Some(peak) = true_peak.filter(|p| p.is_finite() && *p > 0.0) {
            label.push_str(&format!(" (γ / true peak = {:.3})", gamma / peak));
            self.hlines.insert(
                0,
                RefLine {
                    at: peak,
                    label: format!("true worst-case peak = {}", significant(peak)),
                },
            );
        }
        self.hlines.insert(0, RefLine { at: gamma, label });
        self
    }

    /// The palette index of every series as drawn: its own colour, or the
    /// next free slot in the order of the series without one.
    pub fn colours(&self) -> Vec<usize> {
        let mut slot = 0usize;
        self.series
            .iter()
            .map(|s| {
                s.colour.unwrap_or_else(|| {
                    slot += 1;
                    slot - 1
                })
            })
            .collect()
    }

    /// The error panel of an observer comparison: every series of this
    /// panel except the one labelled `truth`, minus `truth` (linearly
    /// interpolated at the series' x), in the colour and style it has here,
    /// on the same x range.  Titled [`ERROR_PANEL_TITLE`]; `y_label` names
    /// the error and its unit (e.g. `β̂ − β [rad]`).  `None` when no series
    /// is labelled `truth`.
    pub fn errors_against(&self, truth: &str, y_label: impl Into<String>) -> Option<Panel> {
        let k = self.series.iter().position(|s| s.label == truth)?;
        let mut reference: Vec<(f64, f64)> = self.series[k]
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite())
            .collect();
        reference.sort_by(|a, b| a.0.total_cmp(&b.0));
        let colours = self.colours();
        let mut panel = Panel::new(self.x_label.clone(), y_label)
            .title(format!("{ERROR_PANEL_TITLE} (truth: {truth})"));
        panel.log_x = self.log_x;
        panel.x_range = self.x_range;
        for (j, s) in self.series.iter().enumerate() {
            if j == k {
                continue;
            }
            let points = s
                .points
                .iter()
                .map(|&(x, y)| (x, y - interpolate(&reference, x)));
            panel = panel.series(
                Series::with_mark(format!("{} − truth", s.label), points, s.mark)
                    .colour(colours[j]),
            );
        }
        Some(panel)
    }
}

/// The title (prefix) of the panels made by [`Panel::errors_against`].
pub const ERROR_PANEL_TITLE: &str = "estimation error: estimate − truth";

/// `v` with four significant digits, without a trailing exponent for
/// ordinary magnitudes.
fn significant(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        let decimals = (3 - v.abs().max(1e-300).log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.decimals$}")
    }
}

/// `y(x)` of the polyline `points` (sorted by x), linear between samples;
/// NaN outside the sampled interval.
fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    let i = points.partition_point(|p| p.0 < x);
    match (i.checked_sub(1).map(|j| points[j]), points.get(i)) {
        (_, Some(&(x1, y1))) if x1 == x => y1,
        (Some((x0, y0)), Some(&(x1, y1))) => y0 + (y1 - y0) * (x - x0) / (x1 - x0),
        _ => f64::NAN,
    }
}

/// Whether an axis label states its unit: a non-empty bracketed unit
/// (`t [s]`, `β [rad]`, `[-]` for a dimensionless quantity).
pub fn states_unit(label: &str) -> bool {
    label.match_indices('[').any(|(i, _)| {
        label[i + 1..]
            .find(']')
            .is_some_and(|j| !label[i + 1..i + 1 + j].trim().is_empty())
            && !label[..i].trim().is_empty()
    })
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

    /// Appends `panel` and, under it, its error panel against the series
    /// labelled `truth` ([`Panel::errors_against`]; only `panel` when
    /// there is no such series).
    pub fn comparison(self, panel: Panel, truth: &str, error_label: &str) -> Self {
        let errors = panel.errors_against(truth, error_label);
        let fig = self.panel(panel);
        match errors {
            Some(e) => fig.panel(e),
            None => fig,
        }
    }

    /// The axes whose label states no unit ([`states_unit`]), as
    /// `panel N: x/y label "…"`.
    pub fn axes_without_unit(&self) -> Vec<String> {
        let mut missing = Vec::new();
        for (k, p) in self.panels.iter().enumerate() {
            for (axis, label) in [("x", &p.x_label), ("y", &p.y_label)] {
                if !states_unit(label) {
                    missing.push(format!("panel {}: {axis} label \"{label}\"", k + 1));
                }
            }
        }
        missing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_is_a_non_empty_bracket_after_the_quantity() {
        for ok in [
            "t [s]",
            "β [rad]",
            "λ [-]",
            "J [(rad/s)²]",
            "speed [km/h] (index)",
        ] {
            assert!(states_unit(ok), "{ok}");
        }
        for bad in ["γ", "statistic / its threshold", "x []", "[s]", "‖T‖∞ [ ]"] {
            assert!(!states_unit(bad), "{bad}");
        }
        let fig = Figure::new("f")
            .panel(Panel::new("t [s]", "β [rad]"))
            .panel(Panel::new("ε₁", "γ [-]"));
        assert_eq!(fig.axes_without_unit(), vec!["panel 2: x label \"ε₁\""]);
    }

    #[test]
    fn the_error_panel_is_estimate_minus_truth_in_the_same_colours() {
        let truth: Vec<(f64, f64)> = (0..=10).map(|k| (k as f64, k as f64)).collect();
        let p = Panel::new("t [s]", "β [rad]")
            .x_range(0.0, 10.0)
            .series(Series::line("true", truth))
            .series(Series::dashed(
                "observer 1",
                [(0.5, 1.0), (2.0, 1.0), (11.0, 0.0)],
            ))
            .series(Series::line("observer 2", [(3.0, 3.0)]).colour(5));
        let e = p.errors_against("true", "β̂ − β [rad]").unwrap();
        assert!(e.title.starts_with(ERROR_PANEL_TITLE));
        assert_eq!(e.x_range, p.x_range);
        assert_eq!(e.series.len(), 2);
        // Observer 1 took slot 1 after the truth's slot 0.
        assert_eq!(e.series[0].colour, Some(1));
        assert_eq!(e.series[0].mark, Mark::Dashed);
        assert_eq!(e.series[1].colour, Some(5));
        let e1 = &e.series[0].points;
        assert!((e1[0].1 - 0.5).abs() < 1e-12 && (e1[1].1 + 1.0).abs() < 1e-12);
        assert!(e1[2].1.is_nan(), "beyond the truth's samples");
        assert_eq!(e.series[1].points, vec![(3.0, 0.0)]);
        assert!(p.errors_against("nothing", "e [rad]").is_none());
        let fig = Figure::new("f").comparison(p, "true", "β̂ − β [rad]");
        assert_eq!(fig.panels.len(), 2);
    }

    #[test]
    fn the_certified_bound_is_the_first_line_with_its_tightness() {
        let p = Panel::new("ω [rad/s]", "σ̄ [-]")
            .hline(5.0, "other")
            .certified_bound(1.2346, Some(1.2));
        assert_eq!(p.hlines[0].at, 1.2346);
        assert_eq!(
            p.hlines[0].label,
            "certified γ = 1.235 (γ / true peak = 1.029)"
        );
        assert_eq!(p.hlines[1].label, "true worst-case peak = 1.200");
        assert_eq!(p.hlines[2].label, "other");
        let q = Panel::new("ω [rad/s]", "σ̄ [-]").certified_bound(250.0, None);
        assert_eq!(q.hlines.len(), 1);
        assert_eq!(q.hlines[0].label, "certified γ = 250.0");
    }
}
