//! Planner: continuous, timed joint trajectories from Cartesian paths for UR/TM-type arms.
//!
//! A [`PathDefinition`] (robot, tool, start joints, PTP / LIN / CIRC segments with optional speed
//! caps) is turned into a [`Plan`] in five steps, the stages of a pipeline (one file each under
//! `pipeline/`, see docs/planning.md) that pass one value of path samples whose steps say what
//! they are (Cartesian step, crossing, joint move, jump):
//!
//! 1. **Sampling**: Cartesian segments are cut into equal steps of at most `max_linear_step` and
//!    `max_angular_step`, halved where Algorithm 1's greedy path or the start's own branch moves
//!    the joints fast; PTP segments into joint steps of at most `max_angular_step`.
//! 2. **IK selection** per sample, by the chosen [`Strategy`], always with continuous windings:
//!    greedy Algorithm 1, greedy Algorithm 2, or `optimal`, the fewest defects (singular
//!    crossings, jumps) and then the least total weighted joint travel over every valid slot and
//!    winding of every sample (a shortest path over the layered graph).
//! 3. **Continuity**: a step whose joint change exceeds the jump limit, or whose joint-space
//!    mid-point puts the TCP more than `midpoint_tolerance` off the path, is halved recursively.
//!    If finer sampling makes it smooth, the new samples are kept (a sampling artefact); if not,
//!    it is a jump with a cause (branch change, singular crossing, no solution). A step of a
//!    Cartesian segment across which a singular factor (`s5`, `s3`, the shoulder term) changes
//!    sign is a singular crossing too, however far from zero its two samples are: the motion
//!    passes through the singular set in between. Jumps are an error unless `allow_jumps` is
//!    set.
//! 4. **Timing**: time-optimal along the path for the joint speed and acceleration limits and
//!    the Cartesian caps, from rest to rest ([`timing`]), on a C1 piecewise cubic that never
//!    leaves the range of the samples it joins (so the joint limits hold between samples too).
//! 5. **Resampling** at the controller period, with FK of every sample. Every exported sample
//!    is checked against the joint position limits (a violation refuses the plan) and for
//!    singular crossings between samples on Cartesian segments; the reported minimum margin is
//!    taken over the path samples, the exported samples and the crossings. On Cartesian
//!    segments every exported TCP must lie within `midpoint_tolerance` of the commanded path,
//!    and its orientation within `orientation_tolerance` of the commanded ones near it:
//!    where the spline bows out further (next to a corner between two moves), the path steps
//!    there are halved and the path is timed again ([`plan::DEVIATION_ROUNDS`] times at most,
//!    then the plan is refused).

pub mod error;
pub mod geometry;
pub mod path;
mod pipeline;
pub mod plan;
pub mod report;
pub mod settings;
mod singular;
pub mod strategy;
pub mod timing;
pub mod trajectory;

pub use error::PlanError;
pub use path::{PathDefinition, PathFileSettings, PtpTarget, Segment, SegmentKind, Strategy};
pub use plan::{PathPoint, Plan, plan};
pub use report::{BranchChange, Jump, JumpCause, MinimumMargin, PlanReport};
pub use settings::PlanSettings;
pub use trajectory::{TimedSample, Trajectory, finite_difference_jerk};
