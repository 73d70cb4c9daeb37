//! The export error type.

use std::path::PathBuf;

/// Why an export or a table read failed.
///
/// Input problems come first and name the sample and field, so a caller can report them without
/// looking at the file; the rest wrap the I/O and encoder errors with the path involved.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The trajectory has no samples; an empty file would look like a successful export.
    #[error("the trajectory has no samples")]
    EmptyTrajectory,

    /// URScript asked for a model whose joint angles are not a Universal Robots controller's.
    #[error(
        "URScript runs on Universal Robots controllers, but model {model:?} maps its joint \
         angles to the DH angles differently (its joint map is not the identity, as on a Techman \
         arm), so a UR controller would read them as another configuration; export CSV, Parquet \
         or MCAP instead"
    )]
    NotUniversalRobots {
        /// The model's name.
        model: String,
    },

    /// The controller period is not a positive finite number.
    #[error("controller period must be positive and finite, got {period} s")]
    InvalidPeriod {
        /// The period (s).
        period: f64,
    },

    /// A sample holds NaN or an infinity.
    #[error("sample {sample}: {field} is not finite ({value})")]
    NonFinite {
        /// Index of the sample.
        sample: usize,
        /// The field, e.g. `q3` or `tcp.qw`.
        field: String,
        /// The offending value.
        value: f64,
    },

    /// A sample's time is negative (MCAP log times are unsigned nanoseconds).
    #[error("sample {sample}: time {t} s is negative")]
    NegativeTime {
        /// Index of the sample.
        sample: usize,
        /// Its time (s).
        t: f64,
    },

    /// A sample's time does not fit MCAP's u64 nanosecond clock.
    #[error("sample {sample}: time {t} s is too large for a nanosecond timestamp")]
    TimeTooLarge {
        /// Index of the sample.
        sample: usize,
        /// Its time (s).
        t: f64,
    },

    /// Sample times are not strictly increasing.
    #[error("sample {sample}: time {t} s does not come after the previous sample's {previous} s")]
    TimeNotIncreasing {
        /// Index of the sample.
        sample: usize,
        /// The previous sample's time (s).
        previous: f64,
        /// This sample's time (s).
        t: f64,
    },

    /// Two samples are not one controller period apart; `servoj` replays every sample for
    /// exactly one period, so a URScript export would run at the wrong speed.
    #[error(
        "sample {sample}: spacing {dt} s differs from the controller period {period} s; \
         URScript replay needs evenly spaced samples"
    )]
    NonUniformSpacing {
        /// Index of the sample.
        sample: usize,
        /// Its distance in time from the previous sample (s).
        dt: f64,
        /// The trajectory's period (s).
        period: f64,
    },

    /// A sample's IK slot does not fit the table's u32 `slot` column.
    #[error("sample {sample}: slot {slot} does not fit a u32")]
    SlotOutOfRange {
        /// Index of the sample.
        sample: usize,
        /// The slot.
        slot: usize,
    },

    /// An acceleration limit is not a positive finite number.
    #[error("acceleration limit of joint {joint} must be positive and finite, got {value} rad/s^2")]
    InvalidAccelerationLimit {
        /// Joint number, 1-based.
        joint: usize,
        /// The limit (rad/s^2).
        value: f64,
    },

    /// [`crate::read_table`] was given a path whose extension is not `.csv` or `.parquet`.
    #[error("{}: not a table file (expected a .csv or .parquet extension)", path.display())]
    NotATable {
        /// The path.
        path: PathBuf,
    },

    /// A table read back does not have the layout of [`crate::COLUMNS`].
    #[error("{}: {reason}", path.display())]
    TableLayout {
        /// The path.
        path: PathBuf,
        /// What is wrong (missing or extra columns, nulls, values out of range).
        reason: String,
    },

    /// The file system refused (missing directory, permissions, full disk, ...).
    #[error("{}: {source}", path.display())]
    Io {
        /// The path being written or read.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },

    /// Encoding the trajectory into a file failed (a full disk, say): the file and the encoder's
    /// reason with its causes.
    #[error("{}: {reason}", path.display())]
    Write {
        /// The file being written.
        path: PathBuf,
        /// The encoder's error and its causes, e.g. `mcap: I/O error ...: No space left on device`.
        reason: String,
    },

    /// Polars failed to encode or decode a table.
    #[error("polars: {0}")]
    Polars(#[from] polars::error::PolarsError),

    /// The MCAP writer failed.
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),

    /// A message or metadata value failed to serialise.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
}

impl ExportError {
    /// The error of encoding into `path`: an encoder's error gets the path and its causes (an
    /// MCAP I/O error does not print the OS error it wraps); the others already say enough.
    pub(crate) fn writing(self, path: &std::path::Path) -> Self {
        let source: &dyn std::error::Error = match &self {
            ExportError::Polars(e) => e,
            ExportError::Mcap(e) => e,
            ExportError::Json(e) => e,
            _ => return self,
        };
        let mut reason = self.to_string();
        let mut cause = source.source();
        while let Some(e) = cause {
            let text = e.to_string();
            if !reason.contains(&text) {
                reason = format!("{reason}: {text}");
            }
            cause = e.source();
        }
        ExportError::Write {
            path: path.to_path_buf(),
            reason,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ExportError::Io {
            path: path.into(),
            source,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk_full() -> std::io::Error {
        std::io::Error::from_raw_os_error(28)
    }

    #[test]
    fn an_encoder_error_names_the_file_and_the_os_error_it_wraps() {
        let path = std::path::Path::new("/cell/t.mcap");
        let mcap = ExportError::Mcap(mcap::McapError::Io(disk_full())).writing(path);
        let text = mcap.to_string();
        assert!(text.starts_with("/cell/t.mcap: mcap: "), "{text}");
        assert!(text.contains(&disk_full().to_string()), "{text}");
        let polars = ExportError::Polars(polars::error::PolarsError::from(disk_full()))
            .writing(std::path::Path::new("t.csv"));
        let text = polars.to_string();
        assert!(text.starts_with("t.csv: polars: "), "{text}");
        assert!(text.contains(&disk_full().to_string()), "{text}");
        // Said once, not once per cause that repeats it.
        assert_eq!(text.matches("os error 28").count(), 1, "{text}");
        // Errors that already name what is wrong are left as they are.
        let io = ExportError::io("t.script", disk_full()).writing(path);
        assert!(io.to_string().starts_with("t.script: "), "{io}");
    }
}
