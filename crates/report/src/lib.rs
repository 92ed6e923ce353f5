//! Metrics, SVG figures and the HTML report of a `tsl` run.
//!
//! - [`stats`]: percentiles (numpy's "linear" method), mean and median of error values;
//! - [`figures`]: line charts (optionally log-y), scatter plots, overlaid histograms with
//!   marker lines, bar charts with error bars, curves with translucent bands (such as a mean
//!   with its p25-p75 band against z), grouped box plots with a box per series side by side in
//!   each category (e.g. a score per game of each agent against each player), all 640x420 SVG
//!   on the common chart frame ([`frame`], which the tasks' own figures draw on too);
//! - [`arms`]: grids of planar robot arm drawings with a shared, equal-aspect world window
//!   (teacher and student configurations, Fig. 10 of the paper);
//! - [`html`]: a self-contained HTML report page referring to the SVG files, with recorded
//!   sessions played back on a canvas (the scene drawing it shares with `tsl play --web`).
//!
//! The crate depends on nothing else of the project: callers pass plain numbers and get
//! SVG or HTML text back, and write the files themselves. It uses `plotters` (SVG backend
//! only; text is written as SVG `<text>` elements, so no font files or system libraries are
//! needed), `serde`/`serde_json` and `thiserror`.

pub mod arms;
pub mod error;
pub mod figures;
pub mod frame;
pub mod html;
pub mod stats;

pub use arms::{Arc, ArmDrawing, ArmPanel, arm_grid, arm_grid_with_arcs};
pub use error::ReportError;
pub use figures::{
    Band, BoxGroup, HeatGrid, HistogramSeries, Overlay, Series, bar_chart, bin_counts, curves_with_bands,
    grouped_box_plot, heat_map, histogram, line_chart, scatter, side_by_side,
};
pub use html::{Report, SCENE_JS, escape_html};
pub use stats::{Percentiles, mean, median, percentiles, quantile, spearman};
