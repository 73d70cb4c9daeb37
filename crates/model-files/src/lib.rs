//! Robot model files for urkin.
//!
//! Two formats are read into a validated [`RobotModel`]:
//! - urkin's own TOML format ([`parse_toml_model`], documented in [`toml_model`]): a preset or
//!   six DH lengths, optional joint limits, joint names, tool and base frames, and optionally the
//!   calibrated DH table a controller reports (`[calibration]`); SI units only.
//! - Universal Robots' ROS kinematics YAML ([`parse_ur_kinematics_yaml`], documented in
//!   [`ur_yaml`]): a nominal file loads as the exact UR-type table, a calibrated one (as
//!   `ur_calibration` writes it) as a calibrated chain with that table as its seed
//!   (docs/calibrated-arms.md); a file too far from UR-type for that is refused.
//!
//! The parsers work on text and do no I/O; [`load_model`] is the one convenience that reads a
//! file and picks the parser by extension.
//!
//! ```
//! use urkin_model_files::parse_toml_model;
//! let model = parse_toml_model(
//!     r#"
//!     name = "custom"
//!     [dh]
//!     d1 = 0.1625
//!     a2 = -0.425
//!     a3 = -0.3922
//!     d4 = 0.1333
//!     d5 = 0.0997
//!     d6 = 0.0996
//!     "#,
//!     "unused",
//! )?;
//! assert_eq!(model.name(), "custom");
//! assert_eq!(model.limits().max_velocity[2], 150f64.to_radians());
//! # Ok::<(), urkin_model_files::ModelFileError>(())
//! ```

use std::path::Path;

use urkin_kinematics::RobotModel;

pub mod error;
pub mod toml_model;
pub mod ur_yaml;

pub use error::{ModelFileError, ModelFormat, TextLocation};
pub use toml_model::parse_toml_model;
pub use ur_yaml::{
    CALIBRATION_ROTATION_LIMIT, CALIBRATION_TRANSLATION_LIMIT, LAYOUT_ROTATION_TOLERANCE,
    LAYOUT_TRANSLATION_TOLERANCE, parse_ur_kinematics_yaml,
};

/// Joint speed limits (deg/s) used when a file gives no speeds and no preset: the most
/// conservative Universal Robots value of each joint (the lowest over urkin's UR presets),
/// 120, 120, 150, 180, 180, 180 deg/s. Models hold them converted to rad/s.
pub const CONSERVATIVE_MAX_VELOCITY_DEG: [f64; 6] = [120.0, 120.0, 150.0, 180.0, 180.0, 180.0];

/// Parses `text` in the given format; `name` is the TOML fallback name or the YAML model name.
pub fn parse_model(
    text: &str,
    format: ModelFormat,
    name: &str,
) -> Result<RobotModel, ModelFileError> {
    match format {
        ModelFormat::Toml => parse_toml_model(text, name),
        ModelFormat::UrKinematicsYaml => parse_ur_kinematics_yaml(text, name),
    }
}

/// Reads a model file and parses it by extension: `.toml` with [`parse_toml_model`], `.yaml` or
/// `.yml` with [`parse_ur_kinematics_yaml`]. The file stem is the model name (the TOML fallback).
///
/// A read failure is [`ModelFileError::Read`], an unknown extension
/// [`ModelFileError::UnknownExtension`] (checked before reading); an error in the content comes
/// wrapped in [`ModelFileError::InFile`] so its message names the path.
pub fn load_model(path: &Path) -> Result<RobotModel, ModelFileError> {
    let format = path
        .extension()
        .and_then(|e| e.to_str())
        .and_then(ModelFormat::from_extension)
        .ok_or_else(|| ModelFileError::UnknownExtension {
            path: path.to_owned(),
        })?;
    let text = std::fs::read_to_string(path).map_err(|source| ModelFileError::Read {
        path: path.to_owned(),
        source,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_owned());
    parse_model(&text, format, &stem).map_err(|error| ModelFileError::InFile {
        path: path.to_owned(),
        error: Box::new(error),
    })
}
