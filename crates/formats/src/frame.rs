//! The one frame table of urkin's files: a `[tool]` or `[base]` frame as a translation (m) and
//! a rotation vector (rad) or a unit quaternion `[w, x, y, z]`.
//!
//! Model, path and experiment files share [`FrameTable`] and [`parse_frame`]; each format words
//! a [`FrameError`] in its own style (model files with line and column), so their messages stay
//! what their users know.

use std::ops::Range;

use nalgebra::Isometry3;
use serde::Deserialize;
use thiserror::Error;
use toml::Spanned;
use urkin_kinematics::KinematicsError;
use urkin_kinematics::{pose_from_quaternion, pose_from_rotation_vector};

use crate::numbers::{NumbersError, finite_array};

/// A frame table as written: every key optional, at most one rotation.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameTable {
    /// Translation `[x, y, z]` (m), default zero.
    pub translation: Option<Spanned<Vec<f64>>>,
    /// Rotation vector `[rx, ry, rz]` (rad, axis * angle, UR style).
    pub rotation_vector: Option<Spanned<Vec<f64>>>,
    /// Unit quaternion `[w, x, y, z]`.
    pub quaternion: Option<Spanned<Vec<f64>>>,
}

/// A key of a [`FrameTable`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKey {
    /// `translation`.
    Translation,
    /// `rotation_vector`.
    RotationVector,
    /// `quaternion`.
    Quaternion,
}

impl FrameKey {
    /// The key as written in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Translation => "translation",
            Self::RotationVector => "rotation_vector",
            Self::Quaternion => "quaternion",
        }
    }

    /// How many values the key takes.
    pub fn count(self) -> usize {
        match self {
            Self::Translation | Self::RotationVector => 3,
            Self::Quaternion => 4,
        }
    }

    /// What the values are, with units.
    pub fn meaning(self) -> &'static str {
        match self {
            Self::Translation => "x, y, z in m",
            Self::RotationVector => "rx, ry, rz in rad",
            Self::Quaternion => "w, x, y, z",
        }
    }
}

/// Why a frame table is refused.
#[derive(Debug, Clone, Error)]
pub enum FrameError {
    /// A key with the wrong number of values.
    #[error("`{}` has {found} values, expected {}", key.name(), key.count())]
    Length {
        /// The key.
        key: FrameKey,
        /// How many values it has.
        found: usize,
        /// Where its array is in the text (bytes).
        span: Range<usize>,
    },
    /// A value that is infinite or NaN (only with [`NonFinite::Refuse`]).
    #[error("`{}` contains {value}, which is not finite", key.name())]
    NotFinite {
        /// The key.
        key: FrameKey,
        /// The first such value.
        value: f64,
    },
    /// Both `rotation_vector` and `quaternion` are given.
    #[error("both `rotation_vector` and `quaternion` are given")]
    BothRotations {
        /// Where the quaternion is in the text (bytes).
        quaternion: Range<usize>,
    },
    /// The core refused the transform (e.g. a quaternion not of unit length).
    #[error(transparent)]
    Invalid(#[from] KinematicsError),
}

/// Whether [`parse_frame`] refuses infinite and NaN values itself or leaves them to the core.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonFinite {
    /// Refused as [`FrameError::NotFinite`], naming the key (path and experiment files).
    Refuse,
    /// Passed on, so the core's error names them (model files).
    ToCore,
}

fn values<const N: usize>(
    key: FrameKey,
    values: &Spanned<Vec<f64>>,
    non_finite: NonFinite,
) -> Result<[f64; N], FrameError> {
    let items = values.get_ref();
    match finite_array::<N>(items) {
        Ok(array) => Ok(array),
        Err(NumbersError::Length { found }) => Err(FrameError::Length {
            key,
            found,
            span: values.span(),
        }),
        Err(NumbersError::NotFinite { value, .. }) => match non_finite {
            NonFinite::Refuse => Err(FrameError::NotFinite { key, value }),
            NonFinite::ToCore => Ok(std::array::from_fn(|i| items[i])),
        },
    }
}

/// The transform a frame table describes, checked in file order: translation, the choice of
/// rotation, the rotation's values, then the core's checks.
pub fn parse_frame(
    table: &FrameTable,
    non_finite: NonFinite,
) -> Result<Isometry3<f64>, FrameError> {
    let [x, y, z] = match &table.translation {
        Some(t) => values::<3>(FrameKey::Translation, t, non_finite)?,
        None => [0.0; 3],
    };
    let pose = match (&table.rotation_vector, &table.quaternion) {
        (Some(_), Some(q)) => {
            return Err(FrameError::BothRotations {
                quaternion: q.span(),
            });
        }
        (Some(r), None) => {
            let [rx, ry, rz] = values::<3>(FrameKey::RotationVector, r, non_finite)?;
            pose_from_rotation_vector(&[x, y, z, rx, ry, rz])
        }
        (None, Some(q)) => {
            let q = values::<4>(FrameKey::Quaternion, q, non_finite)?;
            pose_from_quaternion(&[x, y, z], &q)
        }
        (None, None) => pose_from_rotation_vector(&[x, y, z, 0.0, 0.0, 0.0]),
    };
    Ok(pose?)
}

/// The `[tool]` frame of a path or experiment file, with errors worded as those files have
/// always worded them (`tool.translation has 2 values, expected 3`, `tool: ...`).
pub fn tool_frame(table: &FrameTable) -> Result<Isometry3<f64>, String> {
    parse_frame(table, NonFinite::Refuse).map_err(|e| match e {
        FrameError::Length { key, found, .. } => format!(
            "tool.{} has {found} values, expected {}",
            key.name(),
            key.count()
        ),
        FrameError::NotFinite { key, value } => {
            format!("tool.{} contains {value}, which is not finite", key.name())
        }
        FrameError::BothRotations { .. } => {
            "tool: give rotation_vector or quaternion, not both".to_owned()
        }
        FrameError::Invalid(e) => format!("tool: {e}"),
    })
}
