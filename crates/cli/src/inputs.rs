//! Turning command-line text into checked values: number lists, robots, settings.

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use thiserror::Error;
use urkin_kinematics::pose_from_rotation_vector;
use urkin_kinematics::{KinematicsError, RobotModel, SolverSettings};

use crate::args::{Profile, RobotArgs};

/// Everything a command can fail with; printed as one line, exit code 2.
#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    #[error(transparent)]
    ModelFile(#[from] urkin_formats::ModelFileError),
    #[error(transparent)]
    Plan(#[from] urkin_planner::PlanError),
    #[error(transparent)]
    Export(#[from] urkin_export::ExportError),
    #[error(transparent)]
    Analysis(#[from] urkin_analysis::AnalysisError),
    #[error(transparent)]
    Report(#[from] urkin_report::ReportError),
    #[error("cannot serialise output: {0}")]
    Json(#[from] serde_json::Error),
}

/// Parses exactly `N` comma-separated finite numbers for option `--{option}`.
pub fn parse_numbers<const N: usize>(option: &str, text: &str) -> Result<[f64; N], CliError> {
    let parts: Vec<&str> = text
        .trim()
        .trim_start_matches("p[")
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .map(str::trim)
        .collect();
    if parts.len() != N {
        return Err(CliError::Input(format!(
            "--{option} needs {N} comma-separated numbers, got {} in {text:?}",
            parts.len()
        )));
    }
    let mut values = [0.0; N];
    for (i, part) in parts.iter().enumerate() {
        let value: f64 = part.parse().map_err(|_| {
            CliError::Input(format!(
                "--{option}: item {} ({part:?}) is not a number",
                i + 1
            ))
        })?;
        if !value.is_finite() {
            return Err(CliError::Input(format!(
                "--{option}: item {} is {value}, which is not finite",
                i + 1
            )));
        }
        values[i] = value;
    }
    Ok(values)
}

/// A preset by name, else a model file by path (relative paths resolved against `base`).
pub fn resolve_robot(name: &str, base: &Path) -> Result<RobotModel, CliError> {
    if urkin_kinematics::preset_names().any(|p| p == name) {
        return Ok(RobotModel::preset(name)?);
    }
    let path = base.join(name);
    if path.exists() {
        Ok(urkin_formats::load_model(&path)?)
    } else {
        Err(CliError::Input(format!(
            "robot {name:?} is neither a preset ({}) nor an existing model file",
            urkin_kinematics::preset_names()
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }
}

/// The model file a robot name in an input file stands for, if it is not a preset (the path
/// [`resolve_robot`] reads).
pub fn robot_file(name: &str, base: &Path) -> Option<PathBuf> {
    let is_preset = urkin_kinematics::preset_names().any(|p| p == name);
    (!is_preset).then(|| base.join(name))
}

/// Whether two paths name one existing file (through links and relative parts).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Refuses an output path that is one of the command's input files: the atomic write would
/// replace the input with the output.
pub fn refuse_output_over_inputs(
    option: &str,
    out: &Path,
    inputs: &[PathBuf],
) -> Result<(), CliError> {
    match inputs.iter().find(|input| same_file(out, input)) {
        Some(input) => Err(CliError::Input(format!(
            "{option} {} is the input file {}; writing it would replace the input",
            out.display(),
            input.display()
        ))),
        None => Ok(()),
    }
}

/// The robot of `--robot` (and `--tool`).
pub fn load_robot(args: &RobotArgs) -> Result<RobotModel, CliError> {
    let model = resolve_robot(&args.robot, Path::new("")).map_err(|e| match e {
        CliError::Input(message) => CliError::Input(format!("--{message}")),
        other => other,
    })?;
    match &args.tool {
        Some(text) => {
            let tool = pose_from_rotation_vector(&parse_numbers::<6>("tool", text)?)?;
            Ok(model.with_tool(tool)?)
        }
        None => Ok(model),
    }
}

pub fn settings(profile: Profile) -> SolverSettings {
    match profile {
        Profile::Default => SolverSettings::DEFAULT,
        Profile::Paper => SolverSettings::PAPER,
    }
}

pub fn profile_name(profile: Profile) -> &'static str {
    match profile {
        Profile::Default => "default",
        Profile::Paper => "paper",
    }
}

/// A TCP pose from `--pose` (UR's p[...]) or `--matrix` (16 numbers, row-major).
pub fn target_pose(pose: Option<&str>, matrix: Option<&str>) -> Result<Isometry3<f64>, CliError> {
    match (pose, matrix) {
        (Some(p), None) => Ok(pose_from_rotation_vector(&parse_numbers::<6>("pose", p)?)?),
        (None, Some(m)) => Ok(urkin_kinematics::pose_from_row_major(
            &parse_numbers::<16>("matrix", m)?,
        )?),
        _ => Err(CliError::Input(
            "give exactly one of --pose and --matrix".into(),
        )),
    }
}
