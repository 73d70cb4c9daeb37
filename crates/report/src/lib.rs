//! Readable reports from urkin sweeps and plans: plots (PNG and SVG), a Markdown and a
//! self-contained HTML page, and a manifest, written atomically.
//!
//! The crate is generic and data-in, files-out: it knows nothing of kinematics, experiments,
//! plans or exports. Each plot function
//! takes plain data (slices, a [`Grid2`] of cell values, small structs), a title and axis labels
//! with units, and writes `<stem>.png` and `<stem>.svg` into a directory. Text is drawn with an
//! embedded DejaVu Sans ([`fonts`]), so PNGs render on machines with no fonts installed.
//!
//! The full urkin report that `urkin report` writes (report sets, running the experiments,
//! planning and exporting the example trajectory) is built on top of this crate by the
//! application layer, `urkin-report-run`, which hands it plain tables, grids and series.
//!
//! A report is built in a [`ReportWriter`]'s staging directory and swapped into place on
//! [`ReportWriter::commit`]:
//!
//! ```
//! use urkin_report::{Document, Labels, LineChartOptions, Provenance, ReportWriter, Series, line_chart};
//!
//! # fn main() -> Result<(), urkin_report::ReportError> {
//! let tmp = tempfile::tempdir().unwrap();
//! let out = tmp.path().join("report");
//! let provenance = Provenance {
//!     experiment: "demo".into(),
//!     robots: vec!["ur5e".into()],
//!     seed: Some(7),
//!     urkin_version: "0.1.0".into(),
//! };
//! let mut writer = ReportWriter::create(&out, provenance)?;
//! let files = line_chart(
//!     writer.dir(),
//!     "rate",
//!     &Labels::new("Agreement rate", "distance (rad)", "rate (-)"),
//!     &[Series::new("wrist", vec![(0.01, 0.5), (0.1, 0.9), (1.0, 1.0)])],
//!     &LineChartOptions { log_x: true, markers: true, y_range: Some((0.0, 1.05)) },
//! )?;
//! writer.describe_plot(&files, "agreement rate of the two algorithms", None);
//! let mut doc = Document::new("Demo report");
//! doc.heading(2, "Agreement").figure("Agreement rate", &files);
//! let manifest = writer.commit(&doc)?;
//! assert!(out.join("index.html").is_file() && out.join("rate.png").is_file());
//! assert_eq!(manifest.files.len(), 4); // index.html, index.md, rate.png, rate.svg
//! # Ok(())
//! # }
//! ```

#![warn(missing_docs)]

pub mod document;
pub mod error;
pub mod fonts;
pub mod grid;
pub mod html;
pub mod output;
pub mod plots;
mod render;
pub mod style;

pub use document::{Block, Document, FigureRef, Table};
pub use error::{ReportError, Result};
pub use grid::Grid2;
pub use output::{Manifest, ManifestEntry, Provenance, ReportWriter};
pub use plots::discrete::{Category, discrete_heatmap};
pub use plots::family_map::{Family, FamilyCell, FamilyMapOptions, family_map};
pub use plots::heatmap::{HeatmapOptions, scalar_heatmap};
pub use plots::histogram::{
    HistogramOptions, Sample, grouped_histogram, histogram_counts, uniform_bins,
};
pub use plots::joints::{JointSeries, joint_panels};
pub use plots::lines::{LineChartOptions, Series, line_chart};
pub use plots::tcp_path::tcp_path;
pub use style::{Labels, PlotFiles, Rgb};
