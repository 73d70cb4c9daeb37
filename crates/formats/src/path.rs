//! Path files: the TOML file that describes what the planner is asked to follow, parsed into the
//! planner's own [`PathDefinition`] and [`PathFileSettings`].
//!
//! ```toml
//! robot = "ur5e"                      # a preset, or a model file (relative to this file)
//! strategy = "optimal"                # optional: alg1 | alg2 | optimal (default optimal)
//! start = [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]   # start joints (rad)
//!
//! [tool]                              # optional flange -> TCP, replaces the model's tool
//! translation = [0.0, 0.0, 0.1]       # m
//! rotation_vector = [0.0, 0.0, 0.0]   # rad (or quaternion = [w, x, y, z])
//!
//! [sampling]                          # optional
//! max_linear_step = 0.005             # m between samples
//! max_angular_step = 0.02             # rad between samples (TCP orientation, and PTP joints)
//! controller_rate = 500.0             # Hz; default 500 (e-Series, UR20, UR30) or 125 (CB3)
//!
//! [limits]                            # optional
//! max_acceleration = [...]            # rad/s^2 per joint; default: see PlanSettings
//! max_jerk = [...]                    # rad/s^3 per joint, or "none"; default: see PlanSettings
//! jump_limit = [...]                  # rad per joint and step; default: from speeds and sampling
//! midpoint_tolerance = 0.0005         # m
//! orientation_tolerance = 0.005       # rad
//!
//! [[segments]]
//! type = "lin"                        # ptp | lin | circ
//! pose = [0.4, -0.2, 0.3, 0.0, 3.1416, 0.0]   # UR's p[x, y, z, rx, ry, rz]
//! max_linear_speed = 0.25             # optional caps: m/s ...
//! max_angular_speed = 1.0             # ... and rad/s
//!
//! [[segments]]
//! type = "ptp"
//! joints = [0.0, -1.2, 1.2, -1.5, -1.5, 0.0]  # or pose = ...
//!
//! [[segments]]
//! type = "circ"
//! via = { position = [0.5, 0.0, 0.3], quaternion = [0.0, 1.0, 0.0, 0.0] }  # quaternion form
//! pose = [0.4, 0.2, 0.3, 0.0, 3.1416, 0.0]
//! ```

use std::f64::consts::PI;

use nalgebra::Isometry3;
use serde::Deserialize;
use thiserror::Error;
use urkin_kinematics::RobotModel;
use urkin_kinematics::{pose_from_quaternion, pose_from_rotation_vector};
use urkin_planner::{PathDefinition, PathFileSettings, PtpTarget, Segment, SegmentKind, Strategy};

use crate::frame::{FrameTable, tool_frame};
use crate::numbers::{NumbersError, finite_array};
use crate::toml_text::one_line;

/// Why a path file is refused. Every message is one line that names the key at fault.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum PathFileError {
    /// Not TOML, or keys and types that do not match the format.
    #[error("path file: {0}")]
    Syntax(String),
    /// The `robot` entry could not be resolved (the resolver's message).
    #[error("{0}")]
    Robot(String),
    /// A value the format refuses.
    #[error("{0}")]
    Definition(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFile {
    robot: String,
    strategy: Option<String>,
    start: Vec<f64>,
    tool: Option<FrameTable>,
    sampling: Option<SamplingSpec>,
    limits: Option<LimitsSpec>,
    segments: Vec<SegmentSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SamplingSpec {
    max_linear_step: Option<f64>,
    max_angular_step: Option<f64>,
    controller_rate: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsSpec {
    max_acceleration: Option<Vec<f64>>,
    max_jerk: Option<JerkSpec>,
    jump_limit: Option<Vec<f64>>,
    midpoint_tolerance: Option<f64>,
    orientation_tolerance: Option<f64>,
}

/// `max_jerk`: six limits, or a word (only `"none"` is accepted).
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum JerkSpec {
    Limits(Vec<f64>),
    Word(String),
}

/// The jerk limits of `max_jerk`: `None` for `"none"`; each must be positive and finite.
fn jerk(spec: &JerkSpec) -> Result<Option<[f64; 6]>, PathFileError> {
    match spec {
        JerkSpec::Word(word) if word == "none" => Ok(None),
        JerkSpec::Word(word) => Err(PathFileError::Definition(format!(
            "max_jerk = {word:?}: give six limits in rad/s^3 or \"none\""
        ))),
        JerkSpec::Limits(values) => {
            let limits = fixed::<6>("max_jerk", values)?;
            if let Some((j, v)) = limits.iter().enumerate().find(|(_, v)| **v <= 0.0) {
                return Err(PathFileError::Definition(format!(
                    "max_jerk of joint {} = {v} rad/s^3 must be positive (\"none\" turns the \
                     jerk limit off)",
                    j + 1
                )));
            }
            Ok(Some(limits))
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum PoseSpec {
    RotationVector(Vec<f64>),
    Quaternion {
        position: Vec<f64>,
        quaternion: Vec<f64>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentSpec {
    #[serde(rename = "type")]
    kind: String,
    joints: Option<Vec<f64>>,
    pose: Option<PoseSpec>,
    via: Option<PoseSpec>,
    max_linear_speed: Option<f64>,
    max_angular_speed: Option<f64>,
}

fn fixed<const N: usize>(what: &str, values: &[f64]) -> Result<[f64; N], PathFileError> {
    finite_array::<N>(values).map_err(|e| {
        PathFileError::Definition(match e {
            NumbersError::Length { found } => format!("{what} has {found} values, expected {N}"),
            NumbersError::NotFinite { value, .. } => {
                format!("{what} contains {value}, which is not finite")
            }
        })
    })
}

fn pose(what: &str, spec: &PoseSpec) -> Result<Isometry3<f64>, PathFileError> {
    let result = match spec {
        PoseSpec::RotationVector(p) => pose_from_rotation_vector(&fixed::<6>(what, p)?),
        PoseSpec::Quaternion {
            position,
            quaternion,
        } => pose_from_quaternion(
            &fixed::<3>(&format!("{what}.position"), position)?,
            &fixed::<4>(&format!("{what}.quaternion"), quaternion)?,
        ),
    };
    result.map_err(|e| PathFileError::Definition(format!("{what}: {e}")))
}

fn positive(what: &str, value: Option<f64>) -> Result<Option<f64>, PathFileError> {
    value
        .map(|v| crate::numbers::positive(what, v))
        .transpose()
        .map_err(PathFileError::Definition)
}

fn segment(index: usize, spec: &SegmentSpec) -> Result<Segment, PathFileError> {
    let n = index + 1;
    let name = |key: &str| format!("segment {n}: {key}");
    let kind = match spec.kind.as_str() {
        "ptp" => {
            if spec.via.is_some() {
                return Err(PathFileError::Definition(name("ptp takes no via")));
            }
            match (&spec.joints, &spec.pose) {
                (Some(j), None) => {
                    SegmentKind::Ptp(PtpTarget::Joints(fixed::<6>(&name("joints"), j)?))
                }
                (None, Some(p)) => SegmentKind::Ptp(PtpTarget::Pose(pose(&name("pose"), p)?)),
                _ => {
                    return Err(PathFileError::Definition(name(
                        "ptp needs exactly one of joints and pose",
                    )));
                }
            }
        }
        "lin" | "circ" => {
            if spec.joints.is_some() {
                return Err(PathFileError::Definition(name(
                    "joints are only for ptp segments",
                )));
            }
            let end = pose(
                &name("pose"),
                spec.pose
                    .as_ref()
                    .ok_or_else(|| PathFileError::Definition(name("pose is missing")))?,
            )?;
            if spec.kind == "lin" {
                if spec.via.is_some() {
                    return Err(PathFileError::Definition(name("lin takes no via")));
                }
                SegmentKind::Lin(end)
            } else {
                let via = pose(
                    &name("via"),
                    spec.via
                        .as_ref()
                        .ok_or_else(|| PathFileError::Definition(name("circ needs a via pose")))?,
                )?;
                SegmentKind::Circ { via, end }
            }
        }
        other => {
            return Err(PathFileError::Definition(name(&format!(
                "unknown type {other:?}; known: ptp, lin, circ"
            ))));
        }
    };
    Ok(Segment {
        kind,
        max_linear_speed: positive(&name("max_linear_speed"), spec.max_linear_speed)?,
        max_angular_speed: positive(&name("max_angular_speed"), spec.max_angular_speed)?,
    })
}

/// Parses a path file. `resolve_robot` turns the `robot` entry (a preset name or a path) into a
/// model; the parser itself reads no files.
pub fn parse_path_file(
    text: &str,
    resolve_robot: impl FnOnce(&str) -> Result<RobotModel, String>,
) -> Result<(PathDefinition, PathFileSettings), PathFileError> {
    let file: PathFile = toml::from_str(text).map_err(|e| PathFileError::Syntax(one_line(&e)))?;
    let mut model = resolve_robot(&file.robot).map_err(PathFileError::Robot)?;
    if let Some(tool) = &file.tool {
        model = model
            .with_tool(tool_frame(tool).map_err(PathFileError::Definition)?)
            .map_err(|e| PathFileError::Definition(format!("tool: {e}")))?;
    }
    let start = fixed::<6>("start", &file.start)?;
    if file.segments.is_empty() {
        return Err(PathFileError::Definition("the path has no segments".into()));
    }
    let segments = file
        .segments
        .iter()
        .enumerate()
        .map(|(i, s)| segment(i, s))
        .collect::<Result<Vec<_>, _>>()?;
    let sampling = file.sampling.as_ref();
    let limits = file.limits.as_ref();
    let six =
        |what: &str, v: &Option<Vec<f64>>| v.as_ref().map(|v| fixed::<6>(what, v)).transpose();
    let settings = PathFileSettings {
        strategy: file
            .strategy
            .as_deref()
            .map(Strategy::from_name)
            .transpose()
            .map_err(|e| PathFileError::Definition(e.to_string()))?,
        max_linear_step: positive("max_linear_step", sampling.and_then(|s| s.max_linear_step))?,
        max_angular_step: positive(
            "max_angular_step",
            sampling.and_then(|s| s.max_angular_step),
        )?,
        controller_rate: positive("controller_rate", sampling.and_then(|s| s.controller_rate))?,
        max_acceleration: six(
            "max_acceleration",
            &limits.and_then(|l| l.max_acceleration.clone()),
        )?,
        max_jerk: limits
            .and_then(|l| l.max_jerk.as_ref())
            .map(jerk)
            .transpose()?,
        jump_limit: six("jump_limit", &limits.and_then(|l| l.jump_limit.clone()))?,
        midpoint_tolerance: positive(
            "midpoint_tolerance",
            limits.and_then(|l| l.midpoint_tolerance),
        )?,
        orientation_tolerance: positive(
            "orientation_tolerance",
            limits.and_then(|l| l.orientation_tolerance),
        )?,
    };
    if let Some(limit) = settings.jump_limit
        && let Some(bad) = limit.iter().find(|v| !(**v > 0.0 && **v < PI))
    {
        return Err(PathFileError::Definition(format!(
            "jump_limit {bad} rad must lie in (0, pi): a larger limit cannot tell windings apart"
        )));
    }
    Ok((
        PathDefinition {
            model,
            start,
            segments,
        },
        settings,
    ))
}
