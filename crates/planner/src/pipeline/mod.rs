//! The planner as a pipeline of stages, each in its own file, passing one [`PathSamples`] value:
//!
//! 1. [`validate`]: the definition and the settings, before anything is computed;
//! 2. [`sample`]: each segment cut into samples, one segment after the other (a segment starts
//!    where the previous one's chosen configuration ends), with
//! 3. [`select`]: the strategy's IK choice on each Cartesian segment's samples;
//! 4. [`continuity`]: every Cartesian step checked and subdivided ([`subdivide`]), the real
//!    discontinuities kept as jumps;
//! 5. [`time`]: time-optimal timing within the caps ([`caps`]), its excursions off the path
//!    measured ([`deviation`]) and the steps there halved, in rounds;
//! 6. [`assemble`]: the exported samples, their checks, and the finished [`Plan`]'s report
//!    ([`figures`] holds the report's path figures).

mod assemble;
mod caps;
mod continuity;
mod deviation;
mod figures;
mod sample;
mod select;
mod subdivide;
mod time;
mod validate;

use urkin_kinematics::Joints;

use crate::error::PlanError;
use crate::geometry::CartesianPath;
use crate::path::PathDefinition;
use crate::plan::{PathPoint, Plan};
use crate::report::Jump;
use crate::settings::PlanSettings;
use crate::strategy::Solver;
use crate::timing::CartesianCaps;

/// What the step between two consecutive path samples is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StepKind {
    /// Follows a Cartesian segment's path through IK choices at both ends (before the
    /// continuity stage: a step still to be checked).
    Cartesian,
    /// Follows a Cartesian segment's path, but a singular factor changes sign across it: a
    /// singular crossing, reported as a jump.
    Crossing,
    /// Joint-space interpolation: a PTP segment's step.
    JointMove,
    /// The first step of a jump (a discontinuity finer sampling does not resolve), played as a
    /// joint move when jumps are allowed.
    Jump,
    /// A step of a jump played as a joint move, after its first: the jump's own, so its branch
    /// changes and its excursion off the path are reported with the jump.
    InsideJump,
}

impl StepKind {
    /// Whether the step follows a Cartesian path through IK choices: only such steps can cross a
    /// singularity in the sense of the report (a joint move through `q5 = 0` is harmless), and
    /// only their exported samples are measured against the path.
    pub fn follows_path(self) -> bool {
        matches!(self, StepKind::Cartesian | StepKind::Crossing)
    }

    /// Whether the step is reported as a jump.
    pub fn is_jump(self) -> bool {
        matches!(self, StepKind::Crossing | StepKind::Jump)
    }
}

/// One segment as the stages see it.
#[derive(Debug, Clone)]
pub(crate) struct SegmentPath {
    /// The commanded line or arc of a LIN or CIRC segment; `None` for PTP.
    pub geometry: Option<CartesianPath>,
    /// Per-joint change beyond which a step is a jump candidate (rad).
    pub jump_limit: Joints,
    /// The segment's Cartesian speed caps.
    pub caps: CartesianCaps,
}

/// The path samples every stage works on.
#[derive(Debug, Clone)]
pub(crate) struct PathSamples {
    /// Per segment of the definition.
    pub segments: Vec<SegmentPath>,
    /// The samples; the first is the start.
    pub points: Vec<PathPoint>,
    /// `steps[i]`: the step from `points[i]` to `points[i + 1]`.
    pub steps: Vec<StepKind>,
    /// The jumps, each at the index of the sample before it (the steps marked as jumps).
    pub jumps: Vec<Jump>,
    /// How many samples the continuity and deviation checks inserted.
    pub inserted: usize,
    /// Weighted joint travel over the samples the strategy chose.
    pub selection_travel_rad: f64,
}

impl PathSamples {
    /// Appends a sample and the step into it.
    pub fn push(&mut self, step: StepKind, point: PathPoint) {
        self.steps.push(step);
        self.points.push(point);
    }
}

/// What every stage reads: the definition, the settings and the IK solver.
pub(crate) struct Context<'a> {
    pub def: &'a PathDefinition,
    pub settings: &'a PlanSettings,
    pub solver: Solver<'a>,
}

/// The joints a fraction `i / n` (for `i` in `1..=n`) of the way from `a` to `b`, with the
/// fraction: one joint-space interpolation for PTP segments and jumps played as joint moves.
pub(crate) fn joint_move(a: Joints, b: Joints, n: usize) -> impl Iterator<Item = (f64, Joints)> {
    (1..=n).map(move |i| {
        let f = i as f64 / n as f64;
        (f, std::array::from_fn(|j| a[j] + f * (b[j] - a[j])))
    })
}

/// Plans a path: the stages in order.
pub(crate) fn run(def: &PathDefinition, settings: &PlanSettings) -> Result<Plan, PlanError> {
    let model = &def.model;
    validate::validate(model, def, settings)?;
    let ctx = Context {
        def,
        settings,
        solver: Solver::new(model, settings.solver, settings.weights),
    };
    let sampled = sample::sample(&ctx)?;
    let mut path = continuity::check(&ctx, sampled);
    let report = figures::path_report(&ctx, &path)?;
    if !report.jumps.is_empty() && !settings.allow_jumps {
        return Err(PlanError::Jumps(Box::new(report)));
    }
    let timed = time::time(&ctx, &mut path)?;
    let report = if timed.rounds > 0 {
        figures::path_report(&ctx, &path)?
    } else {
        report
    };
    assemble::assemble(&ctx, path, timed, report)
}
