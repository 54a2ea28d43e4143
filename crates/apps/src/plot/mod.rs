//! Figures as data, drawn to SVG and PNG with `plotters` (no system
//! libraries: the PNG text uses the DejaVu Sans font compiled into the
//! binary).
//!
//! A [`Figure`] is a column of [`Panel`]s sharing a title.  A panel holds
//! line or point [`Series`], horizontal/vertical reference lines, a shaded
//! x-band (e.g. the certified frequency band), circles (pole regions, cone
//! positions) and an optional log-scaled x axis.  Everything an engineer
//! reads is labelled: axis names with units ([`states_unit`]: a bracketed
//! unit, `[-]` for a dimensionless quantity; a chapter's figure without one
//! is an error), a legend per panel placed where it hides no data (the
//! y axis grows at the top when no corner is free).  Each palette colour
//! has its own dash pattern, so curves stay apart in a grey-scale print.
//! An observer comparison adds an error panel ([`Panel::errors_against`],
//! [`Figure::comparison`]: estimate − truth in the same colours), and a
//! singular-value plot its certified bound ([`Panel::certified_bound`]).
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
//!
//! The module holds one idea per file: the figure description
//! ([`Figure`], [`Panel`], [`Series`] and their builders), the axis ranges
//! and tick labels, the thinning of long lines to what a pixel column can
//! show, and the drawing with `plotters`.

mod axes;
mod figure;
mod render;
mod thin;

pub use figure::{states_unit, Circle, Figure, Mark, Panel, RefLine, Series, ERROR_PANEL_TITLE};
pub use render::PALETTE;
