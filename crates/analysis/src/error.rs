//! Errors of the analysis crate.

use std::path::PathBuf;

/// Everything a sweep can fail on. Each message names the file, field or setting at fault.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The experiment definition is wrong (unknown robot, impossible region, bad field...).
    #[error("experiment: {0}")]
    Experiment(String),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A data frame or Parquet operation failed.
    #[error("{context}: {source}")]
    Polars {
        /// What was being done.
        context: String,
        /// The polars error.
        source: polars::error::PolarsError,
    },
    /// A kinematics call refused its input.
    #[error(transparent)]
    Kinematics(#[from] urkin_kinematics::KinematicsError),
    /// The planner refused a path.
    #[error(transparent)]
    Plan(#[from] urkin_planner::PlanError),
    /// A model file could not be loaded.
    #[error(transparent)]
    ModelFile(#[from] urkin_formats::ModelFileError),
}

impl From<urkin_formats::ExperimentError> for AnalysisError {
    fn from(error: urkin_formats::ExperimentError) -> Self {
        match error {
            urkin_formats::ExperimentError::Invalid(message) => AnalysisError::Experiment(message),
            urkin_formats::ExperimentError::Kinematics(e) => AnalysisError::Kinematics(e),
        }
    }
}

impl AnalysisError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> AnalysisError {
        AnalysisError::Io {
            path: path.into(),
            source,
        }
    }

    /// A polars error while doing `context`.
    pub fn polars(context: impl Into<String>, source: polars::error::PolarsError) -> AnalysisError {
        AnalysisError::Polars {
            context: context.into(),
            source,
        }
    }
}

/// Result with [`AnalysisError`].
pub type Result<T> = std::result::Result<T, AnalysisError>;
