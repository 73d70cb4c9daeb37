//! Trajectory export for urkin: CSV and Parquet tables, MCAP recordings for Foxglove, URScript.
//!
//! One entry point, [`write_trajectory`], validates an [`ExportInput`] and writes it in a
//! [`Format`]. Every write is atomic: the file is built next to the target under a temporary name,
//! synced, then renamed over the target, so a reader (or a robot controller picking the script up)
//! never sees a half-written file, and a failed export leaves whatever was there before untouched.
//!
//! - **CSV / Parquet**: one row per sample with the columns of [`COLUMNS`]; [`read_table`] reads
//!   either back into [`TableRow`]s.
//! - **MCAP**: JSON messages with Foxglove's well-known schemas, `/joint_states`
//!   (`foxglove.JointStates`) and `/tf` (`foxglove.FrameTransforms`, the frames of
//!   [`TF_FRAMES`]), plus a metadata record `urkin` holding the limits and the plan report.
//! - **URScript**: a `movej` to the first sample, one `servoj` per sample at the controller period,
//!   `stopj` at the end.
//!
//! ```no_run
//! use std::path::Path;
//! use urkin_export::{ExportInput, Format, write_trajectory};
//! # fn demo(model: &urkin_kinematics::RobotModel, trajectory: &urkin_planner::trajectory::Trajectory)
//! # -> Result<(), urkin_export::ExportError> {
//! let report = serde_json::json!({ "status": "ok" });
//! let input = ExportInput {
//!     model,
//!     trajectory,
//!     strategy: "alg2",
//!     acceleration_limits: [5.0; 6],
//!     report: &report,
//! };
//! let path = Path::new("out/trajectory.mcap");
//! write_trajectory(path, Format::from_path(path).unwrap(), &input)?;
//! # Ok(()) }
//! ```

#![warn(missing_docs)]

mod error;
mod mcap_file;
mod table;
mod urscript;
mod validate;

use std::path::Path;

use urkin_kinematics::RobotModel;
use urkin_planner::Plan;
use urkin_planner::trajectory::Trajectory;

pub use error::ExportError;
pub use mcap_file::{
    FRAME_TRANSFORMS_SCHEMA, FRAME_TRANSFORMS_SCHEMA_NAME, JOINT_STATES_SCHEMA,
    JOINT_STATES_SCHEMA_NAME, JOINT_STATES_TOPIC, METADATA_NAME, TF_FRAMES, TF_TOPIC,
};
pub use table::{COLUMNS, TableRow, read_table};

/// An output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Comma-separated table, floats in shortest round-trip notation.
    Csv,
    /// Apache Parquet table (zstd-compressed), typed columns.
    Parquet,
    /// MCAP recording with Foxglove JSON schemas.
    Mcap,
    /// A Universal Robots script program that replays the trajectory with `servoj`.
    UrScript,
}

impl Format {
    /// Every format, in documentation order.
    pub const ALL: [Format; 4] = [Format::Csv, Format::Parquet, Format::Mcap, Format::UrScript];

    /// The format told by a file extension (case-insensitive): `.csv`, `.parquet`, `.mcap`,
    /// `.script` or `.urscript`.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "csv" => Some(Format::Csv),
            "parquet" => Some(Format::Parquet),
            "mcap" => Some(Format::Mcap),
            "script" | "urscript" => Some(Format::UrScript),
            _ => None,
        }
    }

    /// The format told by a name as a user would type it on a command line (case-insensitive):
    /// `csv`, `parquet`, `mcap`, `urscript` or `script`.
    pub fn from_name(name: &str) -> Option<Format> {
        match name.to_ascii_lowercase().as_str() {
            "csv" => Some(Format::Csv),
            "parquet" => Some(Format::Parquet),
            "mcap" => Some(Format::Mcap),
            "urscript" | "script" => Some(Format::UrScript),
            _ => None,
        }
    }

    /// The canonical name, the one [`Format::from_name`] documents first.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
            Format::Mcap => "mcap",
            Format::UrScript => "urscript",
        }
    }

    /// The usual file extension (without the dot).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
            Format::Mcap => "mcap",
            Format::UrScript => "script",
        }
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything an export needs besides the path.
///
/// The limits travel with the trajectory because the MCAP metadata and the URScript header record
/// what the trajectory was timed against, and the URScript `movej` to the start pose uses them.
#[derive(Debug, Clone, Copy)]
pub struct ExportInput<'a> {
    /// The robot the trajectory was planned for (name, joint names, base and tool frames,
    /// velocity limits).
    pub model: &'a RobotModel,
    /// The timed trajectory.
    pub trajectory: &'a Trajectory,
    /// The IK selection strategy the plan used (`alg1`, `alg2` or `optimal`); recorded, not
    /// interpreted.
    pub strategy: &'a str,
    /// Joint acceleration limits (rad/s^2) the trajectory was timed with.
    pub acceleration_limits: [f64; 6],
    /// The plan report: stored whole as MCAP metadata, summarised in the URScript header.
    pub report: &'a serde_json::Value,
}

impl<'a> ExportInput<'a> {
    /// The export input of a finished plan, with its report as JSON (`report`).
    pub fn of_plan(plan: &'a Plan, report: &'a serde_json::Value) -> ExportInput<'a> {
        ExportInput {
            model: &plan.model,
            trajectory: &plan.trajectory,
            strategy: plan.settings.strategy.name(),
            acceleration_limits: plan.settings.max_acceleration,
            report,
        }
    }
}

/// Whether `model`'s trajectories can be exported in `format`, known before anything is planned:
/// URScript only for a model whose joint map is the identity (a Universal Robots arm), since a UR
/// controller would read a mapped model's angles as another configuration.
pub fn check_format(model: &RobotModel, format: Format) -> Result<(), ExportError> {
    if format == Format::UrScript && !model.joint_map().is_identity() {
        return Err(ExportError::NotUniversalRobots {
            model: model.name().to_owned(),
        });
    }
    Ok(())
}

/// Validates `input` and writes it to `path` in `format`, atomically.
///
/// Validation (non-empty trajectory, finite numbers, strictly increasing non-negative times,
/// positive limits; for URScript also samples exactly one period apart) runs before the file
/// system is touched. On any error the target is left as it was and no temporary file remains.
pub fn write_trajectory(
    path: &Path,
    format: Format,
    input: &ExportInput,
) -> Result<(), ExportError> {
    validate::validate(input, format)?;
    urkin_atomic_files::write_atomic_with(
        path,
        |p, e| ExportError::io(p, e),
        |file| {
            match format {
                Format::Csv => table::write_csv(file, input.trajectory),
                Format::Parquet => table::write_parquet(file, input.trajectory),
                Format::Mcap => mcap_file::write_mcap(file, input),
                Format::UrScript => {
                    urscript::write_urscript(file, input).map_err(|e| ExportError::Io {
                        path: path.to_path_buf(),
                        source: e,
                    })
                }
            }
            .map_err(|e| e.writing(path))
        },
    )
}

/// Writes a finished plan to `path` in `format`, atomically: its trajectory, with its model, its
/// strategy, the acceleration limits it was timed with and its report (see [`write_trajectory`]).
pub fn write_plan(path: &Path, format: Format, plan: &Plan) -> Result<(), ExportError> {
    let report = serde_json::to_value(&plan.report)?;
    write_trajectory(path, format, &ExportInput::of_plan(plan, &report))
}

/// The URScript program [`write_trajectory`] would write, as a string (after the same
/// validation), for callers that send it to a controller instead of saving it.
pub fn urscript_program(input: &ExportInput) -> Result<String, ExportError> {
    validate::validate(input, Format::UrScript)?;
    Ok(urscript::program(input))
}
