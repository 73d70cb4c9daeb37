//! Path definitions: what the planner is asked to follow. The path file format that describes
//! them is read by `urkin-formats` (`urkin_formats::path`); the planner itself reads no files.

use nalgebra::Isometry3;
use urkin_kinematics::{Joints, RobotModel};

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
    /// `[limits] max_jerk` (rad/s^3): `Some(None)` for `"none"`, the acceleration-limited
    /// optimum.
    pub max_jerk: Option<Option<Joints>>,
    /// `[limits] jump_limit` (rad).
    pub jump_limit: Option<Joints>,
    /// `[limits] midpoint_tolerance` (m).
    pub midpoint_tolerance: Option<f64>,
    /// `[limits] orientation_tolerance` (rad).
    pub orientation_tolerance: Option<f64>,
}
