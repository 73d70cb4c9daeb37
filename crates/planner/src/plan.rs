//! The planner's output and entry point: [`plan`] runs the stages of the pipeline
//! (`pipeline.rs`).

use nalgebra::Isometry3;
use urkin_kinematics::{Joints, RobotModel};

use crate::error::PlanError;
use crate::path::PathDefinition;
use crate::report::PlanReport;
use crate::settings::PlanSettings;
use crate::strategy::Choice;
use crate::trajectory::Trajectory;

pub use crate::singular::factor_sign_change;

/// How many times a suspicious step is halved before it counts as a real discontinuity: 2^10
/// times finer than the sampling (5 um for 5 mm steps).
pub const MAX_SUBDIVISION_DEPTH: u32 = 10;

/// How many times the steps next to the timed trajectory's excursions off the path (in position
/// or orientation) are halved (each time followed by a new timing) before the plan is refused:
/// 2^8 times finer than the sampling there. An excursion shrinks with the step it lies in.
pub const DEVIATION_ROUNDS: usize = 8;

/// Most samples one segment may be cut into; beyond this the sampling is refused as impossible
/// (the optimal search keeps up to 512 candidates per sample in memory).
pub const MAX_SEGMENT_SAMPLES: usize = 100_000;

/// Most controller periods the averaging window of a jerk limit may take (the time the limit
/// adds to a motion, `max_j 2 a_j / J_j`); a smaller jerk limit is refused as a mistake (at
/// 500 Hz this allows a UR5e base limit down to 0.063 rad/s^3, a 200 s ramp).
pub const MAX_JERK_WINDOW_SAMPLES: usize = 100_000;

/// Margins below this inside an unresolvable step make its cause a singular crossing.
pub const CROSSING_MARGIN: f64 = 1e-3;

/// One path sample with its chosen configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Joint angles (rad, continuous windings).
    pub q: Joints,
    /// IK slot (branch) of `q`.
    pub slot: usize,
    /// Segment index (0-based); the start point belongs to segment 0.
    pub segment: usize,
    /// Parameter along the segment, in [0, 1].
    pub u: f64,
    /// The requested TCP pose (world frame) on Cartesian segments.
    pub target: Option<Isometry3<f64>>,
}

impl PathPoint {
    /// Where the step from `self` to `next` starts on `next`'s segment: at `self.u`, or at 0 when
    /// `self` ends the previous segment.
    pub(crate) fn u_before(&self, next: &PathPoint) -> f64 {
        if self.segment == next.segment {
            self.u
        } else {
            0.0
        }
    }

    /// The configuration chosen at this sample.
    pub(crate) fn choice(&self) -> Choice {
        Choice {
            q: self.q,
            slot: self.slot,
        }
    }
}

/// A finished plan.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The robot (with the path's tool).
    pub model: RobotModel,
    /// The settings used.
    pub settings: PlanSettings,
    /// The path samples, after refinement.
    pub path: Vec<PathPoint>,
    /// Per path step (between `path[i]` and `path[i + 1]`), the factor its segment's Cartesian
    /// caps were tightened by so that they hold between the timing's grid points too (1 where
    /// they held at once, and on steps without caps).
    pub cap_scales: Vec<f64>,
    /// The timed trajectory at the controller rate.
    pub trajectory: Trajectory,
    /// The report.
    pub report: PlanReport,
}

/// Plans a path: see the crate documentation for the steps.
pub fn plan(def: &PathDefinition, settings: &PlanSettings) -> Result<Plan, PlanError> {
    crate::pipeline::run(def, settings)
}
