//! Number checks shared by the file formats. Each format words the errors itself, so these
//! return what is wrong, not a message.

use thiserror::Error;

/// Why a list of numbers is refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum NumbersError {
    /// The list has the wrong length.
    #[error("{found} values")]
    Length {
        /// How many values it has.
        found: usize,
    },
    /// A value is infinite or NaN.
    #[error("item {index} is {value}")]
    NotFinite {
        /// Its index (0-based).
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Exactly `N` finite numbers; the length is checked first.
pub fn finite_array<const N: usize>(values: &[f64]) -> Result<[f64; N], NumbersError> {
    let array: [f64; N] = values.try_into().map_err(|_| NumbersError::Length {
        found: values.len(),
    })?;
    match array.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(NumbersError::NotFinite {
            index,
            value: array[index],
        }),
        None => Ok(array),
    }
}

/// `value` if it is positive and finite, else the message every format gives for it.
pub fn positive(what: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{what} = {value} must be a positive finite number"))
    }
}
