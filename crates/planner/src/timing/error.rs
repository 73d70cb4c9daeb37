//! Typed errors of the time parameterisation. Bad input ends here, never in a panic.

use thiserror::Error;

/// Everything [`super::parameterize`] and [`super::TimedPath::resample`] can refuse.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TimingError {
    /// A path needs a start and an end.
    #[error("a path needs at least 2 samples, got {got}")]
    TooFewSamples {
        /// How many joint samples were given.
        got: usize,
    },
    /// One of the per-sample or per-interval slices does not match the joint samples.
    #[error("{what} has length {got}, expected {expected}")]
    LengthMismatch {
        /// Which slice, e.g. `"tcp"` or `"caps"`.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{what} at index {index} is not finite")]
    NonFinite {
        /// Which quantity, e.g. `"joint sample"`, `"tcp pose"`, `"max_velocity"`.
        what: &'static str,
        /// The sample, interval or joint index of the offending value.
        index: usize,
    },
    /// A limit or cap that must be strictly positive is not.
    #[error("{what} at index {index} must be positive, got {value}")]
    NonPositive {
        /// Which quantity, e.g. `"max_acceleration"` or `"linear cap"`.
        what: &'static str,
        /// The joint or interval index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A controller period that is not a positive finite number.
    #[error("controller period must be positive and finite, got {period}")]
    InvalidPeriod {
        /// The period asked for (s).
        period: f64,
    },
    /// Resampling would produce an unreasonable number of ticks (duration / period too large).
    #[error("resampling would produce {ticks} samples (limit {limit})")]
    TooManySamples {
        /// Ticks the request implies.
        ticks: f64,
        /// The largest number accepted.
        limit: usize,
    },
    /// The speed profile came to rest strictly inside the path, so the path cannot be finished.
    /// Not expected for valid input; reported instead of an infinite duration.
    #[error("speed profile stalls at path parameter s = {s}")]
    Stalled {
        /// Where along the path (same units as the path parameter).
        s: f64,
    },
}
