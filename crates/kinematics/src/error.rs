//! Typed errors of the kinematics core. Every bad input ends here, never in a panic.

use thiserror::Error;

/// Everything the kinematics core can refuse.
///
/// An unreachable or singular target is *not* an error: it is reported per IK slot
/// ([`crate::SlotStatus`]). Errors are reserved for input that cannot be computed with at all.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KinematicsError {
    /// A number that must be finite is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which quantity, e.g. `"joint 3"` or `"pose element (1, 2)"`.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A rotation matrix whose columns are not orthonormal, or whose determinant is not +1.
    #[error("rotation is not orthonormal: {reason} (tolerance {tolerance:e})")]
    NotOrthonormal {
        /// What failed, with the measured deviation.
        reason: String,
        /// The tolerance that was exceeded.
        tolerance: f64,
    },
    /// A homogeneous matrix whose last row is not `[0 0 0 1]`.
    #[error("homogeneous transform has last row {row:?}, expected [0, 0, 0, 1]")]
    NotHomogeneous {
        /// The last row as given.
        row: [f64; 4],
    },
    /// A unit quaternion that is not of unit length.
    #[error("quaternion has norm {norm}, expected 1 within {tolerance:e}")]
    NotUnitQuaternion {
        /// The measured norm.
        norm: f64,
        /// The tolerance that was exceeded.
        tolerance: f64,
    },
    /// DH parameters the analytic solution cannot use.
    #[error("degenerate robot geometry: {0}")]
    DegenerateGeometry(String),
    /// Joint limits that contradict themselves.
    #[error("invalid joint limits: {0}")]
    InvalidLimits(String),
    /// A setting outside its meaningful range.
    #[error("invalid setting: {0}")]
    InvalidSetting(String),
    /// A numerical routine failed to converge (not expected for finite input).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A preset name that does not exist.
    #[error("unknown robot preset {name:?}; known presets: {known}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
}

/// Result type of the kinematics core.
pub type Result<T> = std::result::Result<T, KinematicsError>;

pub(crate) fn ensure_finite(what: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(KinematicsError::NonFinite {
            what: what(),
            value,
        })
    }
}

pub(crate) fn ensure_finite_joints(q: &[f64; 6]) -> Result<()> {
    for (i, &v) in q.iter().enumerate() {
        ensure_finite(|| format!("joint {}", i + 1), v)?;
    }
    Ok(())
}
