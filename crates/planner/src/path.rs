//! Path definitions: what the planner is asked to follow, and the TOML file that describes it.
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
use urkin_kinematics::{Joints, RobotModel};
use urkin_kinematics::{pose_from_quaternion, pose_from_rotation_vector};

use crate::error::PlanError;

/// How one IK solution is chosen per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    /// Greedy: Algorithm 1 against the previous sample.
    Alg1,
    /// Greedy: Algorithm 2 (the state machine) against the previous sample.
    Alg2,
    /// Least total weighted joint travel over all candidates of all samples, with as few
    /// defects as possible: singular crossings, and steps beyond the jump limit that
    /// subdivision does not make smooth (a shortest path over the layered candidate graph).
    Optimal,
}

impl Strategy {
    /// Parses `alg1`, `alg2` or `optimal`.
    pub fn from_name(name: &str) -> Result<Strategy, PlanError> {
        match name {
            "alg1" => Ok(Strategy::Alg1),
            "alg2" => Ok(Strategy::Alg2),
            "optimal" => Ok(Strategy::Optimal),
            other => Err(PlanError::Definition(format!(
                "unknown strategy {other:?}; known: alg1, alg2, optimal"
            ))),
        }
    }

    /// The name as written in files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Alg1 => "alg1",
            Strategy::Alg2 => "alg2",
            Strategy::Optimal => "optimal",
        }
    }
}

/// Where a point-to-point segment goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PtpTarget {
    /// A joint vector (rad).
    Joints(Joints),
    /// A TCP pose in the world frame; the IK solution is chosen by Algorithm 1 from the segment's
    /// start configuration.
    Pose(Isometry3<f64>),
}

/// The geometry of one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentKind {
    /// Joint-space interpolation.
    Ptp(PtpTarget),
    /// Straight line in position, SLERP in orientation.
    Lin(Isometry3<f64>),
    /// Circular arc through `via` to `end` in position, SLERP in orientation from start to end.
    Circ {
        /// A pose on the arc (only its position is used).
        via: Isometry3<f64>,
        /// The end pose.
        end: Isometry3<f64>,
    },
}

/// One segment with its optional Cartesian speed caps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Its geometry.
    pub kind: SegmentKind,
    /// Largest TCP speed along it (m/s).
    pub max_linear_speed: Option<f64>,
    /// Largest TCP angular speed along it (rad/s).
    pub max_angular_speed: Option<f64>,
}

/// Everything a plan needs besides its settings.
#[derive(Debug, Clone, PartialEq)]
pub struct PathDefinition {
    /// The robot, with the path's tool applied.
    pub model: RobotModel,
    /// Start configuration (rad).
    pub start: Joints,
    /// The segments, in order.
    pub segments: Vec<Segment>,
}

/// Settings that a path file may give (each overrides a default in [`crate::PlanSettings`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathFileSettings {
    /// `strategy`.
    pub strategy: Option<Strategy>,
    /// `[sampling] max_linear_step` (m).
    pub max_linear_step: Option<f64>,
    /// `[sampling] max_angular_step` (rad).
    pub max_angular_step: Option<f64>,
    /// `[sampling] controller_rate` (Hz).
    pub controller_rate: Option<f64>,
    /// `[limits] max_acceleration` (rad/s^2).
    pub max_acceleration: Option<Joints>,
    /// `[limits] jump_limit` (rad).
    pub jump_limit: Option<Joints>,
    /// `[limits] midpoint_tolerance` (m).
    pub midpoint_tolerance: Option<f64>,
    /// `[limits] orientation_tolerance` (rad).
    pub orientation_tolerance: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFile {
    robot: String,
    strategy: Option<String>,
    start: Vec<f64>,
    tool: Option<FrameSpec>,
    sampling: Option<SamplingSpec>,
    limits: Option<LimitsSpec>,
    segments: Vec<SegmentSpec>,
}

/// A `[tool]` table: flange -> TCP as a translation (m) and a rotation vector (rad) or a
/// quaternion `[w, x, y, z]`. Experiment files use the same table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Translation (m), default zero.
    pub translation: Option<Vec<f64>>,
    /// Rotation vector (rad).
    pub rotation_vector: Option<Vec<f64>>,
    /// Unit quaternion `[w, x, y, z]`.
    pub quaternion: Option<Vec<f64>>,
}

impl FrameSpec {
    /// The validated transform; errors name the `tool.*` field at fault.
    pub fn isometry(&self) -> Result<Isometry3<f64>, PlanError> {
        frame(self)
    }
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
    jump_limit: Option<Vec<f64>>,
    midpoint_tolerance: Option<f64>,
    orientation_tolerance: Option<f64>,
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

fn fixed<const N: usize>(what: &str, values: &[f64]) -> Result<[f64; N], PlanError> {
    let array: [f64; N] = values.try_into().map_err(|_| {
        PlanError::Definition(format!("{what} has {} values, expected {N}", values.len()))
    })?;
    if let Some(bad) = array.iter().find(|v| !v.is_finite()) {
        return Err(PlanError::Definition(format!(
            "{what} contains {bad}, which is not finite"
        )));
    }
    Ok(array)
}

fn pose(what: &str, spec: &PoseSpec) -> Result<Isometry3<f64>, PlanError> {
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
    result.map_err(|e| PlanError::Definition(format!("{what}: {e}")))
}

fn frame(spec: &FrameSpec) -> Result<Isometry3<f64>, PlanError> {
    let t = match &spec.translation {
        Some(t) => fixed::<3>("tool.translation", t)?,
        None => [0.0; 3],
    };
    let result = match (&spec.rotation_vector, &spec.quaternion) {
        (Some(_), Some(_)) => {
            return Err(PlanError::Definition(
                "tool: give rotation_vector or quaternion, not both".into(),
            ));
        }
        (Some(r), None) => {
            let r = fixed::<3>("tool.rotation_vector", r)?;
            pose_from_rotation_vector(&[t[0], t[1], t[2], r[0], r[1], r[2]])
        }
        (None, Some(q)) => pose_from_quaternion(&t, &fixed::<4>("tool.quaternion", q)?),
        (None, None) => pose_from_rotation_vector(&[t[0], t[1], t[2], 0.0, 0.0, 0.0]),
    };
    result.map_err(|e| PlanError::Definition(format!("tool: {e}")))
}

fn positive(what: &str, value: Option<f64>) -> Result<Option<f64>, PlanError> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => Err(PlanError::Definition(format!(
            "{what} = {v} must be a positive finite number"
        ))),
        other => Ok(other),
    }
}

fn segment(index: usize, spec: &SegmentSpec) -> Result<Segment, PlanError> {
    let n = index + 1;
    let name = |key: &str| format!("segment {n}: {key}");
    let kind = match spec.kind.as_str() {
        "ptp" => {
            if spec.via.is_some() {
                return Err(PlanError::Definition(name("ptp takes no via")));
            }
            match (&spec.joints, &spec.pose) {
                (Some(j), None) => {
                    SegmentKind::Ptp(PtpTarget::Joints(fixed::<6>(&name("joints"), j)?))
                }
                (None, Some(p)) => SegmentKind::Ptp(PtpTarget::Pose(pose(&name("pose"), p)?)),
                _ => {
                    return Err(PlanError::Definition(name(
                        "ptp needs exactly one of joints and pose",
                    )));
                }
            }
        }
        "lin" | "circ" => {
            if spec.joints.is_some() {
                return Err(PlanError::Definition(name(
                    "joints are only for ptp segments",
                )));
            }
            let end = pose(
                &name("pose"),
                spec.pose
                    .as_ref()
                    .ok_or_else(|| PlanError::Definition(name("pose is missing")))?,
            )?;
            if spec.kind == "lin" {
                if spec.via.is_some() {
                    return Err(PlanError::Definition(name("lin takes no via")));
                }
                SegmentKind::Lin(end)
            } else {
                let via = pose(
                    &name("via"),
                    spec.via
                        .as_ref()
                        .ok_or_else(|| PlanError::Definition(name("circ needs a via pose")))?,
                )?;
                SegmentKind::Circ { via, end }
            }
        }
        other => {
            return Err(PlanError::Definition(name(&format!(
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
/// model; the planner itself reads no files.
pub fn parse_path_file(
    text: &str,
    resolve_robot: impl FnOnce(&str) -> Result<RobotModel, String>,
) -> Result<(PathDefinition, PathFileSettings), PlanError> {
    let file: PathFile = toml::from_str(text).map_err(|e| {
        PlanError::Definition(format!("path file: {}", e.to_string().replace('\n', " ")))
    })?;
    let mut model = resolve_robot(&file.robot).map_err(PlanError::Definition)?;
    if let Some(tool) = &file.tool {
        model = model
            .with_tool(frame(tool)?)
            .map_err(|e| PlanError::Definition(format!("tool: {e}")))?;
    }
    let start = fixed::<6>("start", &file.start)?;
    if file.segments.is_empty() {
        return Err(PlanError::Definition("the path has no segments".into()));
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
            .transpose()?,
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
        return Err(PlanError::Definition(format!(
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
