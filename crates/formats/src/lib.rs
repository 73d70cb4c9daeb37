//! urkin's input file formats, all parsed here and nowhere else:
//!
//! - robot model files ([`parse_toml_model`], [`parse_ur_kinematics_yaml`], [`load_model`]);
//! - path files ([`path`], [`parse_path_file`]) into the planner's [`urkin_planner::PathDefinition`];
//! - experiment files ([`experiment`], [`parse_experiment`]) into an [`Experiment`], plain data
//!   that `urkin-analysis` runs;
//! - report set files ([`report_set`], [`parse_report_set`]): what a report is built from.
//!
//! They share one frame parser ([`frame`]), the number checks ([`numbers`]) and the reading of
//! TOML text. The crate depends on the kinematics core and the planner only (no data frames), so
//! a binding can read every format without the analysis stack.
//!
//! Two model formats are read into a validated [`RobotModel`]:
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
//! use urkin_formats::parse_toml_model;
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
//! # Ok::<(), urkin_formats::ModelFileError>(())
//! ```

use std::path::Path;

use urkin_kinematics::RobotModel;

pub mod error;
pub mod experiment;
pub mod frame;
pub mod numbers;
pub mod path;
pub mod path_stats;
pub mod region;
pub mod report_set;
pub mod toml_model;
mod toml_text;
pub mod ur_yaml;

pub use error::{ModelFileError, ModelFormat, TextLocation};
pub use experiment::{Experiment, ExperimentError, SweepSpec, parse_experiment};
pub use frame::{FrameError, FrameTable};
pub use path::{PathFileError, parse_path_file};
pub use report_set::{ReportSetError, ReportSetFile, parse_report_set};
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
