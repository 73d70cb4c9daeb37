//! The plan report: what the planner found along the path.

use serde::Serialize;
use urkin_kinematics::Family;

/// Why a step is a jump.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum JumpCause {
    /// The branch (IK slot) changes across the step and no finer sampling joins the two sides.
    BranchChange {
        /// Slot before.
        from: usize,
        /// Slot after.
        to: usize,
    },
    /// The step crosses (or touches) a singularity: the margin falls below 1e-3 inside it.
    SingularCrossing {
        /// The family.
        family: Family,
        /// The smallest margin found inside the step.
        margin: f64,
    },
    /// Some point inside the step has no valid IK solution.
    NoSolution,
    /// Same branch, but a joint turns by about a full turn: the winding nearest the previous
    /// value left the joint limits.
    Winding,
    /// The joints change faster than finer sampling can resolve, on the same branch.
    Unresolved,
}

impl JumpCause {
    /// One phrase for messages.
    pub fn describe(&self) -> String {
        match self {
            JumpCause::BranchChange { from, to } => {
                format!("branch change from slot {from} to {to}")
            }
            JumpCause::SingularCrossing { family, margin } => {
                format!(
                    "{} singularity crossed (margin {margin:.1e})",
                    family.name()
                )
            }
            JumpCause::NoSolution => "no IK solution inside the step".into(),
            JumpCause::Winding => "a joint changes winding (its limit is reached)".into(),
            JumpCause::Unresolved => "unresolved at the finest subdivision".into(),
        }
    }
}

/// One jump.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Jump {
    /// Index of the path sample before the jump (the jump is to the next one).
    pub sample: usize,
    /// Segment number (1-based).
    pub segment: usize,
    /// Joints (1-based) whose change exceeds the limit, or all moving joints for a mid-point jump.
    pub joints: Vec<usize>,
    /// Largest joint change across the step (rad).
    pub size_rad: f64,
    /// Largest deviation of the TCP at the joint-space mid-point from the path (m).
    pub midpoint_deviation_m: f64,
    /// Why.
    pub cause: JumpCause,
}

/// One change of IK slot between consecutive path samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchChange {
    /// Index of the sample after the change.
    pub sample: usize,
    /// Segment number (1-based).
    pub segment: usize,
    /// Slot before.
    pub from: usize,
    /// Slot after.
    pub to: usize,
    /// Whether the joints stay continuous across it (e.g. moving through a wrist flip smoothly).
    pub continuous: bool,
    /// Joints (1-based) that change by more than 1e-9 rad across the step.
    pub joints: Vec<usize>,
    /// Largest joint change across the step (rad).
    pub size_rad: f64,
    /// The singularity family nearest at the change, and its margin: a change of slot while
    /// the joints stay continuous happens where a branch sign passes through zero.
    pub nearest_family: urkin_kinematics::Family,
    /// See `nearest_family`.
    pub margin: f64,
}

/// Where the path comes closest to a singularity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MinimumMargin {
    /// The margin (dimensionless, see `urkin_kinematics::singularity`).
    pub margin: f64,
    /// Its family.
    pub family: Family,
    /// Path sample index.
    pub sample: usize,
    /// Segment number (1-based).
    pub segment: usize,
    /// TCP position there (m).
    pub tcp_position_m: [f64; 3],
}

/// Everything `urkin plan` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// Robot name.
    pub robot: String,
    /// Strategy name.
    pub strategy: &'static str,
    /// Duration (s).
    pub duration_s: f64,
    /// Path samples after refinement.
    pub path_samples: usize,
    /// Samples inserted where finer sampling resolved an apparent jump.
    pub refined_samples: usize,
    /// Trajectory samples at the controller rate.
    pub trajectory_samples: usize,
    /// Controller period (s).
    pub controller_period_s: f64,
    /// Jumps that finer sampling could not resolve.
    pub jumps: Vec<Jump>,
    /// Changes of IK slot.
    pub branch_changes: Vec<BranchChange>,
    /// The closest approach to a singularity.
    pub minimum_margin: MinimumMargin,
    /// Total weighted joint travel over the path samples, refinement included (rad).
    pub travel_rad: f64,
    /// Total weighted joint travel over the samples the strategy chose from, before refinement:
    /// the quantity the `optimal` strategy minimises (rad).
    pub selection_travel_rad: f64,
    /// Largest single-joint change between consecutive path samples (rad).
    pub largest_joint_step_rad: f64,
    /// Peak |qd| over the trajectory as a fraction of each joint's speed limit.
    pub peak_velocity_fraction: [f64; 6],
    /// Peak |qdd| as a fraction of each joint's acceleration limit.
    pub peak_acceleration_fraction: [f64; 6],
    /// Factor the Cartesian caps were tightened by so that they hold between the timing's grid
    /// points too (1 when they held at once).
    pub cap_scale: f64,
    /// Joint speed limits used (rad/s).
    pub max_velocity: [f64; 6],
    /// Joint acceleration limits used (rad/s^2).
    pub max_acceleration: [f64; 6],
}
