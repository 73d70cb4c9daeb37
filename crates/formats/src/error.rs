//! The errors of model-file parsing. Every message is one line and says what to fix.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;
use urkin_kinematics::KinematicsError;

/// Which file format an error comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelFormat {
    /// urkin's own TOML model format ([`crate::parse_toml_model`]).
    Toml,
    /// Universal Robots' `default_kinematics.yaml` ([`crate::parse_ur_kinematics_yaml`]).
    UrKinematicsYaml,
}

impl ModelFormat {
    /// The format told by a file extension: `toml`, or `yaml` / `yml` (case-insensitive).
    pub fn from_extension(extension: &str) -> Option<Self> {
        match extension.to_ascii_lowercase().as_str() {
            "toml" => Some(Self::Toml),
            "yaml" | "yml" => Some(Self::UrKinematicsYaml),
            _ => None,
        }
    }
}

impl fmt::Display for ModelFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Toml => "TOML",
            Self::UrKinematicsYaml => "YAML",
        })
    }
}

/// A position in the parsed text, both 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TextLocation {
    /// Line number, starting at 1.
    pub line: usize,
    /// Column (in characters), starting at 1.
    pub column: usize,
}

impl TextLocation {
    /// The line and column of byte offset `offset` in `text` (clamped to the text's end).
    pub fn of_offset(text: &str, offset: usize) -> Self {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Self {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for TextLocation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// Formats `" at line L, column C"` or nothing.
struct At(Option<TextLocation>);

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(location) => write!(f, " at {location}"),
            None => Ok(()),
        }
    }
}

fn at(location: &Option<TextLocation>) -> At {
    At(*location)
}

/// Everything reading a model file can refuse.
///
/// The `Display` text is a single line that includes the cause (also for wrapped errors), so a
/// front end can print just `error.to_string()`.
#[derive(Debug, Error)]
pub enum ModelFileError {
    /// The text is not valid TOML or YAML at all.
    #[error("{format} syntax error{}: {message}", at(location))]
    Syntax {
        /// The format being parsed.
        format: ModelFormat,
        /// Where the parser stopped, when it says.
        location: Option<TextLocation>,
        /// The parser's message.
        message: String,
    },
    /// Well-formed text that does not follow the model schema: unknown or missing keys, wrong
    /// types, wrong array lengths, contradicting keys.
    #[error("{format} model error{}: {message}", at(location))]
    Schema {
        /// The format being parsed.
        format: ModelFormat,
        /// Where the offending item is, when known.
        location: Option<TextLocation>,
        /// What is wrong.
        message: String,
    },
    /// A `default_kinematics.yaml` whose geometry is further from the UR-type layout than any
    /// calibration of a UR-type arm ([`crate::ur_yaml::CALIBRATION_TRANSLATION_LIMIT`],
    /// [`crate::ur_yaml::CALIBRATION_ROTATION_LIMIT`]).
    #[error(
        "link `{link}`: {component} = {value}, but the UR-type layout needs {expected} \
         (off by {deviation:e}, more than the {tolerance:e} a calibration of a UR-type arm may \
         be); this geometry is not UR-type and is refused"
    )]
    NotUrType {
        /// The link (`shoulder`, `upper_arm`, `forearm`, `wrist_1`, `wrist_2`, `wrist_3`).
        link: &'static str,
        /// The component: `x`, `y`, `z` (m) or `rotation (roll, pitch, yaw)` (rad).
        component: &'static str,
        /// The value as written, with its unit.
        value: String,
        /// The nominal value, with its unit.
        expected: String,
        /// How far the value is from the nominal one: metres, or the rotation angle in radians
        /// between the written and the nominal rotation matrix.
        deviation: f64,
        /// The tolerance exceeded (same unit as `deviation`).
        tolerance: f64,
    },
    /// The core refused the model built from the file (degenerate DH lengths, bad limits,
    /// a tool quaternion that is not of unit length, an unknown preset, ...).
    #[error("invalid {context}: {source}")]
    Invalid {
        /// Which part of the file, e.g. `[dh]` or `[tool]`.
        context: String,
        /// The core's error.
        #[source]
        source: KinematicsError,
    },
    /// The model file could not be read.
    #[error("cannot read model file {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A model file whose extension is none of `.toml`, `.yaml`, `.yml`.
    #[error(
        "model file {} has no known extension; use .toml (urkin model) or .yaml / .yml \
         (Universal Robots' default_kinematics.yaml)",
        path.display()
    )]
    UnknownExtension {
        /// The file.
        path: PathBuf,
    },
    /// An error in a file read by [`crate::load_model`], with the file's path.
    #[error("{}: {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with its content.
        #[source]
        error: Box<ModelFileError>,
    },
}

impl ModelFileError {
    /// The error itself, with any [`ModelFileError::InFile`] wrapper taken off.
    pub fn content_error(&self) -> &Self {
        match self {
            Self::InFile { error, .. } => error.content_error(),
            other => other,
        }
    }

    pub(crate) fn schema(
        format: ModelFormat,
        location: Option<TextLocation>,
        message: impl Into<String>,
    ) -> Self {
        Self::Schema {
            format,
            location,
            message: message.into(),
        }
    }

    pub(crate) fn invalid(context: impl Into<String>) -> impl FnOnce(KinematicsError) -> Self {
        let context = context.into();
        move |source| Self::Invalid { context, source }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_map_to_one_based_lines_and_columns() {
        let text = "ab\ncdé\nf";
        assert_eq!(
            TextLocation::of_offset(text, 0),
            TextLocation { line: 1, column: 1 }
        );
        assert_eq!(
            TextLocation::of_offset(text, 3),
            TextLocation { line: 2, column: 1 }
        );
        // 'é' is two bytes; offset 7 is the newline after it.
        assert_eq!(
            TextLocation::of_offset(text, 7),
            TextLocation { line: 2, column: 4 }
        );
        assert_eq!(
            TextLocation::of_offset(text, 99),
            TextLocation { line: 3, column: 2 }
        );
    }
}
