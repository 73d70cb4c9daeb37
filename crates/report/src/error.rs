//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while drawing a plot or writing a report.
///
/// Every variant names the plot, file or directory at fault.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The embedded fonts could not be registered with plotters.
    #[error("cannot register the embedded font {0}")]
    Font(String),
    /// The data handed to a plot function cannot be drawn (empty, mismatched lengths, NaN where
    /// a number is required, a bad file stem, ...).
    #[error("plot `{plot}`: {reason}")]
    InvalidData {
        /// The plot's file stem (or a description of the plot).
        plot: String,
        /// What is wrong with the data.
        reason: String,
    },
    /// plotters failed while drawing or encoding a file.
    #[error("plot `{plot}`: drawing {file} failed: {reason}")]
    Draw {
        /// The plot's file stem.
        plot: String,
        /// The file being drawn.
        file: String,
        /// plotters' message.
        reason: String,
    },
    /// The document model is inconsistent (e.g. a table row with the wrong number of cells).
    #[error("document: {0}")]
    InvalidDocument(String),
    /// A file or directory could not be read, written, renamed or removed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path at fault.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The report cannot be committed (missing linked file, target is not a report, ...).
    #[error("report {}: {reason}", path.display())]
    Report {
        /// The report directory (or the file in it) at fault.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A report set, experiment or path file (or a results directory given with `--from`) is
    /// invalid; nothing has been computed or written.
    #[error("{file}: {reason}")]
    Input {
        /// The file (or directory) at fault, as the user named it.
        file: String,
        /// What is wrong, naming the field where possible.
        reason: String,
    },
    /// A stage of building a report failed (running an experiment, reading its results,
    /// planning or exporting the trajectory).
    #[error("{stage}: {reason}")]
    Stage {
        /// The stage, e.g. `experiment report-ur5e`.
        stage: String,
        /// The underlying error's message.
        reason: String,
    },
    /// The manifest could not be serialised.
    #[error("manifest {}: {source}", path.display())]
    Json {
        /// The manifest path.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: serde_json::Error,
    },
}

impl ReportError {
    /// Shorthand for [`ReportError::InvalidData`].
    pub(crate) fn data(plot: &str, reason: impl Into<String>) -> Self {
        Self::InvalidData {
            plot: plot.to_string(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`ReportError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// The crate's result type.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;
