//! Why a plan can fail.

use thiserror::Error;

use crate::report::PlanReport;

/// Everything the planner refuses.
#[derive(Debug, Clone, Error)]
pub enum PlanError {
    /// A malformed or impossible path definition or setting.
    #[error("{0}")]
    Definition(String),
    /// Bad numbers reaching the kinematics core.
    #[error(transparent)]
    Kinematics(#[from] urkin_kinematics::KinematicsError),
    /// A sample of the path has no valid IK solution.
    #[error(
        "sample {sample} (segment {segment}, TCP at [{x:.4}, {y:.4}, {z:.4}] m) has no valid IK solution: {why}"
    )]
    NoSolution {
        /// Path sample index.
        sample: usize,
        /// Segment number (1-based).
        segment: usize,
        /// TCP position.
        x: f64,
        /// TCP position.
        y: f64,
        /// TCP position.
        z: f64,
        /// The slot statuses, summarised.
        why: String,
    },
    /// The path cannot be followed without a jump under the chosen strategy.
    #[error("{}", jump_summary(.0))]
    Jumps(Box<PlanReport>),
    /// A sample of the timed trajectory lies outside a joint's position limits. The plan is
    /// refused instead of exported; the planner's construction should make this impossible, so
    /// it points at a defect, not at the path.
    #[error(
        "the timed trajectory leaves the position limits of joint {joint} at sample {sample} \
         (t = {t:.4} s): {value} rad outside [{lower}, {upper}]; the plan is refused"
    )]
    JointLimit {
        /// Joint number (1-based).
        joint: usize,
        /// Trajectory sample index.
        sample: usize,
        /// Its time (s).
        t: f64,
        /// The joint angle there (rad).
        value: f64,
        /// The joint's lower limit (rad).
        lower: f64,
        /// The joint's upper limit (rad).
        upper: f64,
    },
    /// The timed trajectory leaves a Cartesian segment's path by more than `midpoint_tolerance`,
    /// and halving the path steps there [`crate::plan::DEVIATION_ROUNDS`] times did not bring it
    /// back.
    #[error(
        "the timed trajectory leaves the path of segment {segment} by {deviation_m:.3e} m at \
         sample {sample} (t = {t:.4} s), beyond the tolerance of {tolerance_m:.3e} m \
         (midpoint_tolerance), after halving the path steps there {rounds} times; the plan is \
         refused"
    )]
    PathDeviation {
        /// Trajectory sample index.
        sample: usize,
        /// Its time (s).
        t: f64,
        /// Segment number (1-based).
        segment: usize,
        /// The TCP's distance from the path there (m).
        deviation_m: f64,
        /// The tolerance (m).
        tolerance_m: f64,
        /// How many times the steps were halved.
        rounds: usize,
    },
    /// The timed trajectory's TCP orientation turns from a Cartesian segment's commanded
    /// orientations near it (those of the poses within `midpoint_tolerance`) by more than
    /// `orientation_tolerance`, and halving the path steps there
    /// [`crate::plan::DEVIATION_ROUNDS`] times did not bring it back.
    #[error(
        "the timed trajectory turns from the orientation of segment {segment} by {deviation_rad:.3e} \
         rad at sample {sample} (t = {t:.4} s), beyond the tolerance of {tolerance_rad:.3e} rad \
         (orientation_tolerance), after halving the path steps there {rounds} times; the plan is \
         refused"
    )]
    OrientationDeviation {
        /// Trajectory sample index.
        sample: usize,
        /// Its time (s).
        t: f64,
        /// Segment number (1-based).
        segment: usize,
        /// The angle between the TCP's orientation and the nearest commanded one near it (rad).
        deviation_rad: f64,
        /// The tolerance (rad).
        tolerance_rad: f64,
        /// How many times the steps were halved.
        rounds: usize,
    },
    /// The time parameterisation failed.
    #[error("timing: {0}")]
    Timing(String),
}

impl From<crate::timing::TimingError> for PlanError {
    fn from(e: crate::timing::TimingError) -> Self {
        PlanError::Timing(e.to_string())
    }
}

fn jump_summary(report: &PlanReport) -> String {
    let first = &report.jumps[0];
    format!(
        "the path cannot be followed without a jump under strategy {}: {} jump(s), the first \
         between samples {} and {} (segment {}, joints {:?}, {:.3} rad, {}); use --allow-jumps \
         to plan anyway",
        report.strategy,
        report.jumps.len(),
        first.sample,
        first.sample + 1,
        first.segment,
        first.joints,
        first.size_rad,
        first.cause.describe()
    )
}
