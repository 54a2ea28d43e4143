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
}
