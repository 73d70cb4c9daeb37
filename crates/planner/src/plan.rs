//! The planner: sample the path, choose IK solutions, check continuity, time it.

use std::f64::consts::PI;

use nalgebra::Isometry3;
use urkin_kinematics::{Family, Joints, Margins, RobotModel, SlotStatus};

use crate::deviation::PathDeviation;
use crate::error::PlanError;
use crate::geometry::CartesianPath;
use crate::path::{PathDefinition, PtpTarget, Segment, SegmentKind, Strategy};
use crate::report::{BranchChange, Jump, JumpCause, MinimumMargin, PlanReport};
use crate::settings::{NOMINAL_ANGULAR_SPEED, NOMINAL_LINEAR_SPEED, PlanSettings};
use crate::strategy::{self, Choice, is_jump, travel};
use crate::timing::{CartesianCaps, TimingProblem, parameterize};
use crate::trajectory::{TimedSample, Trajectory};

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

/// Names the segment (`index` from 0) in a definition error found in its geometry.
fn in_segment(index: usize, error: PlanError) -> PlanError {
    match error {
        PlanError::Definition(reason) => {
            PlanError::Definition(format!("segment {}: {reason}", index + 1))
        }
        other => other,
    }
}

fn check_sample_count(segment: usize, n: f64) -> Result<usize, PlanError> {
    if n.is_nan() || n > MAX_SEGMENT_SAMPLES as f64 {
        return Err(PlanError::Definition(format!(
            "segment {}: the sampling would cut it into {n:.0} samples (at most \
             {MAX_SEGMENT_SAMPLES}); raise max_linear_step / max_angular_step",
            segment + 1
        )));
    }
    Ok((n as usize).max(1))
}

/// Margins below this inside an unresolvable step make its cause a singular crossing.
pub const CROSSING_MARGIN: f64 = 1e-3;

/// The sign of each singular factor (docs/kinematics.md, section 4: `s5` wrist, `s3` elbow, the
/// shoulder term) where it was last seen nonzero along one continuous motion.
///
/// Joints move continuously along every path and trajectory urkin builds, so a factor that turns
/// up with the opposite sign has passed through zero in between (intermediate value theorem): the
/// motion crossed that singular set, however far from it the samples are. This makes a crossing
/// independent of the sampling: a step across `s5 = 0` with ends at `s5 = +-0.01` is a crossing
/// as much as one with an end at `1e-5`, and so is `+0.01, 0, -0.01` over two steps. A factor
/// that only touches zero, or starts or ends there (a path leaving UR's zero pose, say), does not
/// cross; the margin there is still reported.
#[derive(Debug, Clone, Copy)]
struct FactorSigns([f64; 3]);

impl FactorSigns {
    /// The signs at the start of a motion.
    fn at(model: &RobotModel, q: &Joints) -> FactorSigns {
        let mut signs = FactorSigns([0.0; 3]);
        signs.advance(model, q);
        signs
    }

    /// Moves on to `q`: the first family (wrist, elbow, shoulder) whose factor changed sign
    /// since it was last nonzero.
    fn advance(&mut self, model: &RobotModel, q: &Joints) -> Option<Family> {
        let (s3, s5, shoulder) = model.singular_factors(q);
        let mut crossed = None;
        let families = [Family::Wrist, Family::Elbow, Family::Shoulder];
        for ((family, last), factor) in families
            .into_iter()
            .zip(&mut self.0)
            .zip([s5, s3, shoulder])
        {
            if factor != 0.0 {
                // Signs compared, not multiplied: a product of two tiny factors can underflow.
                if *last != 0.0 && (*last > 0.0) != (factor > 0.0) && crossed.is_none() {
                    crossed = Some(family);
                }
                *last = factor;
            }
        }
        crossed
    }
}

/// The first singularity family (wrist, elbow, shoulder) whose factor has opposite nonzero signs
/// at `a` and `b`: the motion from `a` to `b` crosses it (see [`FactorSigns`]).
pub fn factor_sign_change(model: &RobotModel, a: &Joints, b: &Joints) -> Option<Family> {
    FactorSigns::at(model, a).advance(model, b)
}

/// Whether `family`'s factor has opposite nonzero signs at `a` and `b`.
fn crosses(model: &RobotModel, a: &Joints, b: &Joints, family: Family) -> bool {
    let f = match family {
        Family::Wrist => 0,
        Family::Elbow => 1,
        Family::Shoulder => 2,
    };
    strategy::factor_signs(model, a)[f] * strategy::factor_signs(model, b)[f] < 0.0
}

/// Checks every exported sample against the joint position limits: the spline keeps each joint
/// within the range of the path samples it joins, and the samples are within the limits, so this
/// never fires unless something upstream is broken; if it does, the plan is refused rather than
/// exported.
fn check_position_limits(model: &RobotModel, samples: &[TimedSample]) -> Result<(), PlanError> {
    let limits = model.limits();
    for (index, sample) in samples.iter().enumerate() {
        for (j, &value) in sample.q.iter().enumerate() {
            if !limits.contains(j, value) {
                return Err(PlanError::JointLimit {
                    joint: j + 1,
                    sample: index,
                    t: sample.t,
                    value,
                    lower: limits.lower[j],
                    upper: limits.upper[j],
                });
            }
        }
    }
    Ok(())
}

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

/// Shortest controller period accepted (s): 100 kHz.
const MIN_CONTROLLER_PERIOD: f64 = 1e-5;
/// Longest controller period accepted (s): 1 Hz.
const MAX_CONTROLLER_PERIOD: f64 = 1.0;

fn validate(model: &RobotModel, def: &PathDefinition, s: &PlanSettings) -> Result<(), PlanError> {
    if def.segments.is_empty() {
        return Err(PlanError::Definition("the path has no segments".into()));
    }
    let bad = |what: &str, v: f64| {
        Err(PlanError::Definition(format!(
            "{what} = {v} must be a positive finite number"
        )))
    };
    for (what, v) in [
        ("max_linear_step", s.max_linear_step),
        ("max_angular_step", s.max_angular_step),
        ("controller period", s.controller_period),
        ("midpoint_tolerance", s.midpoint_tolerance),
        ("orientation_tolerance", s.orientation_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return bad(what, v);
        }
    }
    // Robot controllers run at 125 Hz to a few kHz; far outside, the rate is a unit mistake
    // (and a period of 1e300 s would overflow the exported timestamps).
    if !(MIN_CONTROLLER_PERIOD..=MAX_CONTROLLER_PERIOD).contains(&s.controller_period) {
        return Err(PlanError::Definition(format!(
            "controller period = {:e} s (a rate of {:e} Hz) is outside {MIN_CONTROLLER_PERIOD:e} \
             to {MAX_CONTROLLER_PERIOD} s (1 Hz to 100 kHz)",
            s.controller_period,
            1.0 / s.controller_period
        )));
    }
    for j in 0..6 {
        if !(s.max_acceleration[j].is_finite() && s.max_acceleration[j] > 0.0) {
            return bad(
                &format!("max_acceleration of joint {}", j + 1),
                s.max_acceleration[j],
            );
        }
        if !(s.weights[j].is_finite() && s.weights[j] >= 0.0) {
            return Err(PlanError::Definition(format!(
                "weight of joint {} = {} must be finite and non-negative",
                j + 1,
                s.weights[j]
            )));
        }
        if let Some(limit) = s.jump_limit
            && !(limit[j] > 0.0 && limit[j] < PI)
        {
            return Err(PlanError::Definition(format!(
                "jump limit of joint {} = {} rad must lie in (0, pi)",
                j + 1,
                limit[j]
            )));
        }
        let q = def.start[j];
        if !model.limits().contains(j, q) {
            return Err(PlanError::Definition(format!(
                "start joint {} = {q} rad is outside its limits [{}, {}]",
                j + 1,
                model.limits().lower[j],
                model.limits().upper[j]
            )));
        }
    }
    Ok(())
}

/// The per-joint jump limit of a segment: `max joint speed x step time`, the step time being the
/// sampling step over the segment's speed cap (or the nominal speed without one).
fn jump_limit(model: &RobotModel, s: &PlanSettings, segment: &Segment) -> Joints {
    if let Some(limit) = s.jump_limit {
        return limit;
    }
    let linear = segment.max_linear_speed.unwrap_or(NOMINAL_LINEAR_SPEED);
    let angular = segment.max_angular_speed.unwrap_or(NOMINAL_ANGULAR_SPEED);
    let step_time = (s.max_linear_step / linear).max(s.max_angular_step / angular);
    model
        .limits()
        .max_velocity
        .map(|v| (v * step_time).min(0.5 * PI))
}

fn statuses(solutions: &urkin_kinematics::IkSolutions) -> String {
    let mut names: Vec<&str> = solutions.slots.iter().map(|s| s.status.name()).collect();
    names.dedup();
    if solutions
        .slots
        .iter()
        .all(|s| s.status == SlotStatus::Unreachable)
    {
        return "the pose is out of the robot's reach".into();
    }
    format!("slot statuses {}", names.join(", "))
}

fn no_solution(
    model: &RobotModel,
    sample: usize,
    segment: usize,
    pose: &Isometry3<f64>,
) -> PlanError {
    let why = model
        .inverse(pose, &strategy::SETTINGS)
        .map(|s| statuses(&s))
        .unwrap_or_else(|e| e.to_string());
    let p = pose.translation.vector;
    PlanError::NoSolution {
        sample,
        segment: segment + 1,
        x: p.x,
        y: p.y,
        z: p.z,
        why,
    }
}

/// The singularity family nearest to either end of a step, and its margin.
fn nearest_singularity(model: &RobotModel, a: &Joints, b: &Joints) -> (Family, f64) {
    let (fa, ma) = Margins::of(model, a).nearest();
    let (fb, mb) = Margins::of(model, b).nearest();
    if ma <= mb { (fa, ma) } else { (fb, mb) }
}

struct Step<'a> {
    model: &'a RobotModel,
    geometry: &'a CartesianPath,
    limit: Joints,
    tolerance: f64,
}

enum Refinement {
    /// Points to insert between the two ends (possibly none).
    Resolved(Vec<(f64, Choice)>),
    /// A real discontinuity, with its cause.
    Discontinuity(JumpCause),
}

impl Step<'_> {
    fn midpoint_deviation(&self, u0: f64, a: &Joints, u1: f64, b: &Joints) -> f64 {
        let mid: Joints = std::array::from_fn(|j| 0.5 * (a[j] + b[j]));
        let Ok(tcp) = self.model.forward(&mid) else {
            return f64::INFINITY;
        };
        let wanted = self.geometry.pose(0.5 * (u0 + u1));
        (tcp.translation.vector - wanted.translation.vector).norm()
    }

    fn is_smooth(&self, u0: f64, a: &Joints, u1: f64, b: &Joints) -> bool {
        !is_jump(&self.limit, a, b) && self.midpoint_deviation(u0, a, u1, b) <= self.tolerance
    }

    fn classify(&self, a: &Choice, b: &Choice) -> JumpCause {
        let (family, margin) = nearest_singularity(self.model, &a.q, &b.q);
        if margin < CROSSING_MARGIN {
            JumpCause::SingularCrossing { family, margin }
        } else if a.slot != b.slot {
            JumpCause::BranchChange {
                from: a.slot,
                to: b.slot,
            }
        } else if (0..6).any(|j| (b.q[j] - a.q[j]).abs() > PI) {
            JumpCause::Winding
        } else {
            JumpCause::Unresolved
        }
    }

    /// The sampling every strategy chooses on: the equal steps `base`, plus the samples that make
    /// Algorithm 1's greedy path smooth where the joints move fast (next to a singularity), plus
    /// those that make the start's own branch smooth for as long as it continues. With one grid
    /// for all strategies, legitimately fast motion is not mistaken for a jump by the optimal
    /// search, and the strategies' travels compare like for like. The start's branch needs its
    /// own samples: past a near miss of the wrist singular set, Algorithm 1 takes the other wrist
    /// branch, while staying on the start's turns q4 and q6 by up to pi within a few base steps,
    /// and a step of more than pi would be taken at the wrong winding.
    fn adaptive_grid(&self, from: &Choice, base: &[f64]) -> Vec<f64> {
        let mut grid = Vec::with_capacity(base.len());
        let mut previous = (0.0, *from);
        let mut branch = Vec::new();
        // Where the start's branch has been followed to; `None` once it did not continue.
        let mut branch_end = Some((0.0, *from));
        for &u in base {
            // One solve per base sample serves both the greedy path and the branch.
            let Ok(solutions) = self
                .model
                .inverse(&self.geometry.pose(u), &strategy::SETTINGS)
            else {
                return base.to_vec();
            };
            let Some(choice) = strategy::least_motion(self.model, &solutions, &previous.1.q) else {
                // No solution here: the strategy will say so; keep the plain sampling.
                return base.to_vec();
            };
            if let Refinement::Resolved(extra) = self.refine(previous.0, &previous.1, u, &choice, 0)
            {
                grid.extend(extra.iter().map(|(v, _)| *v));
            }
            grid.push(u);
            previous = (u, choice);
            if let Some((u0, a)) = branch_end {
                let start = branch.len();
                let followed = strategy::slot_solution(self.model, &solutions, &a.q, a.slot)
                    .is_some_and(|b| self.follow_branch_to(u0, &a, u, &b, 0, &mut branch));
                branch_end = if followed {
                    branch.last().copied()
                } else {
                    branch.truncate(start);
                    None
                };
            }
        }
        grid.extend(branch.iter().map(|(v, _)| *v));
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        grid
    }

    /// Follows `a`'s branch from `u0` to `u1`, halving every step that is not smooth, and
    /// appends the samples after `u0` up to `u1` to `out`. Each sample takes the windings nearest
    /// the one before it, so a joint that turns more than pi over the whole step is carried
    /// along. False if the branch has no solution somewhere, or is still not smooth after
    /// [`MAX_SUBDIVISION_DEPTH`] halvings.
    fn follow_branch(
        &self,
        u0: f64,
        a: &Choice,
        u1: f64,
        depth: u32,
        out: &mut Vec<(f64, Choice)>,
    ) -> bool {
        let pose = self.geometry.pose(u1);
        let Ok(Some(b)) = strategy::in_slot(self.model, &pose, &a.q, a.slot) else {
            return false;
        };
        self.follow_branch_to(u0, a, u1, &b, depth, out)
    }

    /// [`Step::follow_branch`] with the branch's solution `b` at `u1` already found.
    fn follow_branch_to(
        &self,
        u0: f64,
        a: &Choice,
        u1: f64,
        b: &Choice,
        depth: u32,
        out: &mut Vec<(f64, Choice)>,
    ) -> bool {
        if self.is_smooth(u0, &a.q, u1, &b.q) {
            out.push((u1, *b));
            return true;
        }
        if depth >= MAX_SUBDIVISION_DEPTH {
            return false;
        }
        let um = 0.5 * (u0 + u1);
        if !self.follow_branch(u0, a, um, depth + 1, out) {
            return false;
        }
        let mid = out.last().expect("a followed step ends at um").1;
        self.follow_branch(um, &mid, u1, depth + 1, out)
    }

    /// Halves the step until every piece is smooth, or until it is clear that it cannot be.
    fn refine(&self, u0: f64, a: &Choice, u1: f64, b: &Choice, depth: u32) -> Refinement {
        if self.is_smooth(u0, &a.q, u1, &b.q) {
            return Refinement::Resolved(Vec::new());
        }
        if depth >= MAX_SUBDIVISION_DEPTH {
            return Refinement::Discontinuity(self.classify(a, b));
        }
        let um = 0.5 * (u0 + u1);
        let pose = self.geometry.pose(um);
        let mid = match strategy::greedy(self.model, Strategy::Alg1, &pose, &a.q) {
            Ok(Some(choice)) => choice,
            _ => return Refinement::Discontinuity(JumpCause::NoSolution),
        };
        let left = self.refine(u0, a, um, &mid, depth + 1);
        let right = self.refine(um, &mid, u1, b, depth + 1);
        match (left, right) {
            (Refinement::Resolved(mut l), Refinement::Resolved(r)) => {
                l.push((um, mid));
                l.extend(r);
                Refinement::Resolved(l)
            }
            (Refinement::Discontinuity(cause), _) | (_, Refinement::Discontinuity(cause)) => {
                Refinement::Discontinuity(cause)
            }
        }
    }
}

/// What halving a path step needs: the model, each segment's geometry (`None` for PTP) and jump
/// limit, and the mid-point tolerance.
struct Steps<'a> {
    model: &'a RobotModel,
    geometries: &'a [Option<CartesianPath>],
    limits: &'a [Joints],
    tolerance: f64,
}

impl Steps<'_> {
    /// Inserts a path sample in the middle of each Cartesian step `over` (indices into `points`,
    /// increasing), on the branch of one of the step's ends and at its windings, where both
    /// halves are smooth; moves the jumps' sample indices along. Returns how many were inserted.
    fn halve(
        &self,
        over: &[usize],
        points: &mut Vec<PathPoint>,
        ik_step: &mut Vec<bool>,
        jumps: &mut [Jump],
    ) -> usize {
        let mut added = 0;
        for &i in over.iter().rev() {
            let (a, b) = (points[i], points[i + 1]);
            let Some(geometry) = &self.geometries[b.segment] else {
                continue;
            };
            let step = Step {
                model: self.model,
                geometry,
                limit: self.limits[b.segment],
                tolerance: self.tolerance,
            };
            let u0 = a.u_before(&b);
            let um = 0.5 * (u0 + b.u);
            let pose = geometry.pose(um);
            let mid = [a.slot, b.slot].into_iter().find_map(|slot| {
                strategy::in_slot(self.model, &pose, &a.q, slot)
                    .ok()
                    .flatten()
                    .filter(|m| {
                        step.is_smooth(u0, &a.q, um, &m.q) && step.is_smooth(um, &m.q, b.u, &b.q)
                    })
            });
            let Some(mid) = mid else {
                continue;
            };
            points.insert(
                i + 1,
                PathPoint {
                    q: mid.q,
                    slot: mid.slot,
                    segment: b.segment,
                    u: um,
                    target: Some(pose),
                },
            );
            ik_step.insert(i + 1, true);
            for jump in jumps.iter_mut().filter(|j| j.sample > i) {
                jump.sample += 1;
            }
            added += 1;
        }
        added
    }
}

/// The IK choices of a Cartesian segment's samples at `grid` (their poses `poses`), from `from`.
fn choose_cartesian(
    settings: &PlanSettings,
    step: &Step,
    grid: &[f64],
    poses: &[Isometry3<f64>],
    from: &Choice,
    first_sample: usize,
    segment: usize,
) -> Result<Vec<Choice>, PlanError> {
    let model = step.model;
    match settings.strategy {
        Strategy::Optimal => {
            let limits = vec![step.limit; poses.len()];
            // A step the continuity check will subdivide into smooth pieces is no jump.
            let mut resolves = |k: usize, a: &Choice, b: &Choice| {
                let u0 = if k == 0 { 0.0 } else { grid[k - 1] };
                matches!(step.refine(u0, a, grid[k], b, 0), Refinement::Resolved(_))
            };
            strategy::optimal(
                model,
                poses,
                from,
                &settings.weights,
                &limits,
                &mut resolves,
            )
            .map_err(|i| no_solution(model, first_sample + i, segment, &poses[i]))
        }
        greedy => {
            let mut previous = *from;
            let mut out = Vec::with_capacity(poses.len());
            for (i, pose) in poses.iter().enumerate() {
                let choice = strategy::greedy(model, greedy, pose, &previous.q)?
                    .ok_or_else(|| no_solution(model, first_sample + i, segment, pose))?;
                out.push(choice);
                previous = choice;
            }
            Ok(out)
        }
    }
}

/// Resampled states, the TCP pose (FK) of each, and the cap scale used on each path step.
type TimedStates = (
    Vec<crate::timing::ResampledState>,
    Vec<Isometry3<f64>>,
    Vec<f64>,
);

/// How many times the timing is redone with tighter caps when the resampled TCP speed (measured
/// by finite differences of FK, as a user would) exceeds a cap between the timing's grid points.
const CAP_ITERATIONS: usize = 8;

/// Times the path so that the joint limits hold (the timing guarantees those on its output) and
/// the Cartesian caps hold on the resampled output too: the caps are enforced at the grid points,
/// and the joint-space spline between them can carry the TCP slightly faster, so the caps of the
/// path steps where it does are tightened by the measured excess until the output complies. The
/// other steps keep their caps: one global scale would slow the whole path for one fast tick.
/// Returns the states, their TCP poses (kept for the output) and each path step's cap scale (1
/// where no tightening was needed).
fn time_within_caps(
    model: &RobotModel,
    settings: &PlanSettings,
    q: &[Joints],
    tcp: &[Isometry3<f64>],
    caps: &[CartesianCaps],
) -> Result<TimedStates, PlanError> {
    let mut scales = vec![1.0; caps.len()];
    let last = caps.len().saturating_sub(1);
    for _ in 0..CAP_ITERATIONS {
        let scaled: Vec<CartesianCaps> = caps
            .iter()
            .zip(&scales)
            .map(|(c, &scale)| CartesianCaps {
                linear: c.linear.map(|v| v * scale),
                angular: c.angular.map(|w| w * scale),
            })
            .collect();
        let problem = TimingProblem {
            q,
            tcp,
            caps: &scaled,
            max_velocity: model.limits().max_velocity,
            max_acceleration: settings.max_acceleration,
        };
        let timed = parameterize(&problem).map_err(|e| PlanError::Timing(e.to_string()))?;
        let states = timed
            .resample(settings.controller_period)
            .map_err(|e| PlanError::Timing(e.to_string()))?;
        let poses = states
            .iter()
            .map(|s| model.forward(&s.q))
            .collect::<Result<Vec<_>, _>>()?;
        // Per path step, the largest ratio of a tick's speed to the step's own caps.
        let mut excess = vec![1.0_f64; caps.len()];
        for (k, pair) in states.windows(2).enumerate() {
            let dt = pair[1].t - pair[0].t;
            if dt <= 0.0 {
                continue;
            }
            let (a, b) = (&poses[k], &poses[k + 1]);
            let v = (b.translation.vector - a.translation.vector).norm() / dt;
            let w = urkin_kinematics::pose_distance(a, b).1 / dt;
            // A tick step that leaves a capped step for an uncapped one (a LIN into a PTP) is
            // still partly on the capped one, so the caps of every step it touches hold on it.
            let from = pair[0].interval.min(last);
            let to = pair[1].interval.min(last);
            for step in from.min(to)..=from.max(to) {
                let cap = &caps[step];
                for (speed, limit) in [(v, cap.linear), (w, cap.angular)] {
                    if let Some(limit) = limit {
                        excess[step] = excess[step].max(speed / limit);
                    }
                }
            }
        }
        if excess.iter().all(|&e| e <= 1.0) {
            return Ok((states, poses, scales));
        }
        for (scale, &e) in scales.iter_mut().zip(&excess) {
            if e > 1.0 {
                // The excess is not proportional to the scale (it comes from the spline between
                // grid points, partly in phases that no cap binds), so over-correct to converge
                // in few rounds; only the steps that were too fast pay for it.
                *scale /= e * e * (1.0 + 1e-3);
            }
        }
    }
    Err(PlanError::Timing(format!(
        "the Cartesian speed caps still do not hold after {CAP_ITERATIONS} tightenings"
    )))
}

/// The singular crossings of the exported trajectory that the path samples do not show: a
/// singular factor changing sign ([`FactorSigns`]) over consecutive exported samples
/// (`intervals[k]`: the path step sample `k` lies in) that lie on steps following a Cartesian
/// path through IK choices (`ik_step[i + 1]` for step `i`) and not already jumps (`jump_steps`,
/// indexed by step). Each comes with the time of the exported sample before it.
fn trajectory_crossings(
    model: &RobotModel,
    samples: &[TimedSample],
    intervals: &[usize],
    points: &[PathPoint],
    ik_step: &[bool],
    jump_steps: &[bool],
) -> Vec<(Jump, f64)> {
    let mut new_crossings = Vec::new();
    // Followed along each run of ticks on Cartesian steps; a joint move or a jump ends it.
    let mut signs: Option<FactorSigns> = None;
    for k in 0..samples.len().saturating_sub(1) {
        let (a, b) = (&samples[k], &samples[k + 1]);
        let (ia, ib) = (intervals[k], intervals[k + 1]);
        if !(ia..=ib).all(|i| ik_step[i + 1] && !jump_steps[i]) {
            signs = None;
            continue;
        }
        let step = ia;
        let tracked = signs.get_or_insert_with(|| FactorSigns::at(model, &a.q));
        if let Some(family) = tracked.advance(model, &b.q) {
            let changes: Vec<f64> = (0..6).map(|j| (b.q[j] - a.q[j]).abs()).collect();
            new_crossings.push((
                Jump {
                    sample: step,
                    segment: points[step + 1].segment + 1,
                    joints: (0..6)
                        .filter(|&j| changes[j] > 0.0)
                        .map(|j| j + 1)
                        .collect(),
                    size_rad: changes.iter().copied().fold(0.0, f64::max),
                    midpoint_deviation_m: 0.0,
                    cause: JumpCause::SingularCrossing {
                        family,
                        margin: 0.0,
                    },
                },
                a.t,
            ));
        }
    }
    new_crossings
}

/// Lowers the reported minimum margin to the crossings among `jumps`: the continuous motion
/// passes through the singular set inside a crossing step, so the margin there is the crossing's
/// (0 for a sign change of a factor, see [`factor_sign_change`]), below what any sample shows.
/// `t` is the trajectory time just before the crossing, when it was found on the trajectory.
fn lower_to_crossings(
    minimum: &mut MinimumMargin,
    jumps: &[Jump],
    points: &[PathPoint],
    model: &RobotModel,
    t: Option<f64>,
) -> Result<(), PlanError> {
    for jump in jumps {
        if let JumpCause::SingularCrossing { family, margin } = jump.cause
            && margin < minimum.margin
        {
            let tcp = model.forward(&points[jump.sample].q)?.translation.vector;
            *minimum = MinimumMargin {
                margin,
                family,
                sample: jump.sample,
                segment: jump.segment,
                tcp_position_m: [tcp.x, tcp.y, tcp.z],
                trajectory_time_s: t,
            };
        }
    }
    Ok(())
}

/// The jump flag of every step of `count` path samples (step `i`: samples `i` and `i + 1`).
fn jump_steps(count: usize, jumps: &[Jump]) -> Vec<bool> {
    let mut steps = vec![false; count];
    for jump in jumps {
        steps[jump.sample] = true;
    }
    steps
}

/// The report's figures of the path samples `points` (branch changes, margins, travel); the
/// timing's figures are filled in later.
fn path_report(
    model: &RobotModel,
    settings: &PlanSettings,
    points: &[PathPoint],
    jumps: Vec<Jump>,
    inserted: usize,
    selection_travel_rad: f64,
) -> Result<PlanReport, PlanError> {
    let jump_steps = jump_steps(points.len(), &jumps);
    let mut branch_changes = Vec::new();
    let mut travel_rad = 0.0;
    let mut largest_joint_step_rad: f64 = 0.0;
    for (k, pair) in points.windows(2).enumerate() {
        let (a, b) = (&pair[0], &pair[1]);
        travel_rad += travel(&settings.weights, &a.q, &b.q);
        for j in 0..6 {
            largest_joint_step_rad = largest_joint_step_rad.max((b.q[j] - a.q[j]).abs());
        }
        if a.slot != b.slot {
            let changes: Vec<f64> = (0..6).map(|j| (b.q[j] - a.q[j]).abs()).collect();
            let (nearest_family, margin) = nearest_singularity(model, &a.q, &b.q);
            branch_changes.push(BranchChange {
                sample: k + 1,
                segment: b.segment + 1,
                from: a.slot,
                to: b.slot,
                continuous: !jump_steps[k],
                joints: (0..6)
                    .filter(|&j| changes[j] > 1e-9)
                    .map(|j| j + 1)
                    .collect(),
                size_rad: changes.iter().copied().fold(0.0, f64::max),
                nearest_family,
                margin,
            });
        }
    }
    let mut minimum: Option<MinimumMargin> = None;
    for (k, p) in points.iter().enumerate() {
        let (family, margin) = Margins::of(model, &p.q).nearest();
        if minimum.as_ref().is_none_or(|m| margin < m.margin) {
            let tcp = model.forward(&p.q)?.translation.vector;
            minimum = Some(MinimumMargin {
                margin,
                family,
                sample: k,
                segment: p.segment + 1,
                tcp_position_m: [tcp.x, tcp.y, tcp.z],
                trajectory_time_s: None,
            });
        }
    }
    let mut minimum = minimum.expect("a path has at least its start point");
    lower_to_crossings(&mut minimum, &jumps, points, model, None)?;
    Ok(PlanReport {
        robot: model.name().to_string(),
        strategy: settings.strategy.name(),
        duration_s: 0.0,
        path_samples: points.len(),
        refined_samples: inserted,
        trajectory_samples: 0,
        controller_period_s: settings.controller_period,
        jumps,
        branch_changes,
        minimum_margin: minimum,
        travel_rad,
        selection_travel_rad,
        largest_joint_step_rad,
        peak_velocity_fraction: [0.0; 6],
        peak_acceleration_fraction: [0.0; 6],
        cap_scale: 1.0,
        max_velocity: model.limits().max_velocity,
        max_acceleration: settings.max_acceleration,
        max_path_deviation_m: 0.0,
        max_orientation_deviation_rad: 0.0,
    })
}

/// Plans a path: see the crate documentation for the steps.
pub fn plan(def: &PathDefinition, settings: &PlanSettings) -> Result<Plan, PlanError> {
    let model = &def.model;
    validate(model, def, settings)?;
    let start_pose = model.forward(&def.start)?;
    let mut points = vec![PathPoint {
        q: def.start,
        slot: model.branch_of(&def.start).slot(),
        segment: 0,
        u: 0.0,
        target: Some(start_pose),
    }];
    let mut geometries: Vec<Option<CartesianPath>> = Vec::with_capacity(def.segments.len());
    let mut limits: Vec<Joints> = Vec::with_capacity(def.segments.len());
    for (index, segment) in def.segments.iter().enumerate() {
        let last = *points.last().expect("the start point is there");
        let from = Choice {
            q: last.q,
            slot: last.slot,
        };
        let from_pose = model.forward(&from.q)?;
        let limit = jump_limit(model, settings, segment);
        limits.push(limit);
        let geometry = match &segment.kind {
            SegmentKind::Ptp(target) => {
                let goal = match target {
                    PtpTarget::Joints(q) => {
                        for (j, v) in q.iter().enumerate() {
                            if !model.limits().contains(j, *v) {
                                return Err(PlanError::Definition(format!(
                                    "segment {}: joint {} target {v} rad is outside its limits",
                                    index + 1,
                                    j + 1
                                )));
                            }
                        }
                        *q
                    }
                    PtpTarget::Pose(pose) => {
                        strategy::greedy(model, Strategy::Alg1, pose, &from.q)?
                            .ok_or_else(|| no_solution(model, points.len(), index, pose))?
                            .q
                    }
                };
                let largest = (0..6)
                    .map(|j| (goal[j] - from.q[j]).abs())
                    .fold(0.0, f64::max);
                let n = check_sample_count(index, (largest / settings.max_angular_step).ceil())?;
                for i in 1..=n {
                    let u = i as f64 / n as f64;
                    let q: Joints = std::array::from_fn(|j| from.q[j] + u * (goal[j] - from.q[j]));
                    points.push(PathPoint {
                        q,
                        slot: model.branch_of(&q).slot(),
                        segment: index,
                        u,
                        target: None,
                    });
                }
                None
            }
            SegmentKind::Lin(end) => {
                Some(CartesianPath::line(from_pose, *end).map_err(|e| in_segment(index, e))?)
            }
            SegmentKind::Circ { via, end } => {
                Some(CartesianPath::arc(from_pose, via, *end).map_err(|e| in_segment(index, e))?)
            }
        };
        if let Some(path) = &geometry {
            let (length, angle) = path.extent();
            check_sample_count(
                index,
                (length / settings.max_linear_step)
                    .ceil()
                    .max((angle / settings.max_angular_step).ceil()),
            )?;
            let n = path.steps(settings.max_linear_step, settings.max_angular_step);
            let base: Vec<f64> = (1..=n).map(|i| i as f64 / n as f64).collect();
            let step = Step {
                model,
                geometry: path,
                limit,
                tolerance: settings.midpoint_tolerance,
            };
            let grid = step.adaptive_grid(&from, &base);
            let poses: Vec<Isometry3<f64>> = grid.iter().map(|u| path.pose(*u)).collect();
            let choices =
                choose_cartesian(settings, &step, &grid, &poses, &from, points.len(), index)?;
            for ((choice, pose), u) in choices.iter().zip(&poses).zip(&grid) {
                points.push(PathPoint {
                    q: choice.q,
                    slot: choice.slot,
                    segment: index,
                    u: *u,
                    target: Some(*pose),
                });
            }
        }
        geometries.push(geometry);
    }

    let selection_travel_rad: f64 = points
        .windows(2)
        .map(|w| travel(&settings.weights, &w[0].q, &w[1].q))
        .sum();

    // Continuity: refine apparent jumps, keep the real ones.
    let mut refined = Vec::with_capacity(points.len());
    // `ik_step[i]`: the step into `refined[i]` follows a Cartesian path through IK choices (not a
    // joint move: a PTP segment or a jump played as one). Only those steps can cross a
    // singularity in the sense of the report; a joint move through `q5 = 0` is harmless.
    let mut ik_step = Vec::with_capacity(points.len());
    let mut jumps = Vec::new();
    let mut inserted = 0;
    refined.push(points[0]);
    ik_step.push(false);
    // The factors' signs along the current run of smooth Cartesian steps.
    let mut signs: Option<FactorSigns> = None;
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let mut b_ik = false;
        let mut smooth_ik = false;
        if let Some(geometry) = &geometries[b.segment] {
            let u0 = a.u_before(&b);
            let step = Step {
                model,
                geometry,
                limit: limits[b.segment],
                tolerance: settings.midpoint_tolerance,
            };
            let (ca, cb) = (
                Choice {
                    q: a.q,
                    slot: a.slot,
                },
                Choice {
                    q: b.q,
                    slot: b.slot,
                },
            );
            match step.refine(u0, &ca, b.u, &cb, 0) {
                Refinement::Resolved(extra) => {
                    inserted += extra.len();
                    // A smooth step can still change the sign of a singular factor between its
                    // samples (a continuous branch change through s5 = 0, say): a crossing.
                    let mut previous = (u0, a.q);
                    let tracked = signs.get_or_insert_with(|| FactorSigns::at(model, &a.q));
                    let mut crossing = |u: f64, q: &Joints, before: usize| {
                        if let Some(family) = tracked.advance(model, q) {
                            let changes: Vec<f64> =
                                (0..6).map(|j| (q[j] - previous.1[j]).abs()).collect();
                            jumps.push(Jump {
                                sample: before,
                                segment: b.segment + 1,
                                joints: (0..6)
                                    .filter(|&j| changes[j] > 0.0)
                                    .map(|j| j + 1)
                                    .collect(),
                                size_rad: changes.iter().copied().fold(0.0, f64::max),
                                midpoint_deviation_m: step.midpoint_deviation(
                                    previous.0,
                                    &previous.1,
                                    u,
                                    q,
                                ),
                                // The factor is zero somewhere inside the step.
                                cause: JumpCause::SingularCrossing {
                                    family,
                                    margin: 0.0,
                                },
                            });
                        }
                        previous = (u, *q);
                    };
                    for (u, c) in extra {
                        crossing(u, &c.q, refined.len() - 1);
                        refined.push(PathPoint {
                            q: c.q,
                            slot: c.slot,
                            segment: b.segment,
                            u,
                            target: Some(geometry.pose(u)),
                        });
                        ik_step.push(true);
                    }
                    crossing(b.u, &b.q, refined.len() - 1);
                    b_ik = true;
                    smooth_ik = true;
                }
                Refinement::Discontinuity(cause) => {
                    // A singular crossing or a hole in the solutions is seen inside the step; a
                    // branch or winding change is a property of the step's own two ends (the
                    // subdivision's intermediate choices may sit on other branches).
                    let cause = match cause {
                        // Across a sign change of the factor the motion passes through zero,
                        // below the margin the finest subdivision's ends show.
                        JumpCause::SingularCrossing { family, .. }
                            if crosses(model, &a.q, &b.q, family) =>
                        {
                            JumpCause::SingularCrossing {
                                family,
                                margin: 0.0,
                            }
                        }
                        JumpCause::SingularCrossing { .. } => cause,
                        JumpCause::NoSolution => cause,
                        _ => step.classify(&ca, &cb),
                    };
                    let changes: Vec<f64> = (0..6).map(|j| (b.q[j] - a.q[j]).abs()).collect();
                    let limit = &limits[b.segment];
                    let mut joints: Vec<usize> = (0..6)
                        .filter(|&j| changes[j] > limit[j])
                        .map(|j| j + 1)
                        .collect();
                    if joints.is_empty() {
                        joints = (0..6)
                            .filter(|&j| changes[j] > 0.0)
                            .map(|j| j + 1)
                            .collect();
                    }
                    let size_rad = changes.iter().copied().fold(0.0, f64::max);
                    jumps.push(Jump {
                        sample: refined.len() - 1,
                        segment: b.segment + 1,
                        joints,
                        size_rad,
                        midpoint_deviation_m: step.midpoint_deviation(u0, &a.q, b.u, &b.q),
                        cause,
                    });
                    if settings.allow_jumps {
                        // Played as a joint move, so the timing sees a path, not a step.
                        let n = ((size_rad / settings.max_angular_step).ceil() as usize).max(1);
                        for i in 1..n {
                            let f = i as f64 / n as f64;
                            let q: Joints = std::array::from_fn(|j| a.q[j] + f * (b.q[j] - a.q[j]));
                            refined.push(PathPoint {
                                q,
                                slot: model.branch_of(&q).slot(),
                                segment: b.segment,
                                u: b.u,
                                target: None,
                            });
                            ik_step.push(false);
                        }
                    }
                }
            }
        }
        if !smooth_ik {
            signs = None;
        }
        refined.push(b);
        ik_step.push(b_ik);
    }
    let mut points = refined;

    let mut report = path_report(
        model,
        settings,
        &points,
        jumps,
        inserted,
        selection_travel_rad,
    )?;
    if !report.jumps.is_empty() && !settings.allow_jumps {
        return Err(PlanError::Jumps(Box::new(report)));
    }

    // Timing. Where the timed trajectory leaves a Cartesian segment's path, or turns from its
    // orientation, by more than the tolerances (the spline bowing out next to a corner between
    // two moves, whose samples all lie on the path), the steps there are halved and the path
    // timed again.
    let mut rounds = 0;
    let (states, poses, cap_scales, deviation) = loop {
        let q: Vec<Joints> = points.iter().map(|p| p.q).collect();
        let tcp = points
            .iter()
            .map(|p| model.forward(&p.q))
            .collect::<Result<Vec<_>, _>>()?;
        let caps: Vec<CartesianCaps> = points[1..]
            .iter()
            .map(|p| {
                let segment = &def.segments[p.segment];
                CartesianCaps {
                    linear: segment.max_linear_speed,
                    angular: segment.max_angular_speed,
                }
            })
            .collect();
        let (states, poses, cap_scales) = time_within_caps(model, settings, &q, &tcp, &caps)?;
        let deviation = PathDeviation::of(
            &points,
            &ik_step,
            &geometries,
            &states,
            &poses,
            settings.midpoint_tolerance,
        );
        let over =
            deviation.steps_beyond(settings.midpoint_tolerance, settings.orientation_tolerance);
        if over.is_empty() {
            break (states, poses, cap_scales, deviation);
        }
        let added = if rounds < DEVIATION_ROUNDS {
            let steps = Steps {
                model,
                geometries: &geometries,
                limits: &limits,
                tolerance: settings.midpoint_tolerance,
            };
            steps.halve(&over, &mut points, &mut ik_step, &mut report.jumps)
        } else {
            0
        };
        if added == 0 {
            let segment_of = |k: usize| points[deviation.steps[k] + 1].segment + 1;
            let (k, deviation_m) = deviation.largest;
            if deviation_m > settings.midpoint_tolerance {
                return Err(PlanError::PathDeviation {
                    sample: k,
                    t: states[k].t,
                    segment: segment_of(k),
                    deviation_m,
                    tolerance_m: settings.midpoint_tolerance,
                    rounds,
                });
            }
            let (k, deviation_rad) = deviation.largest_angle;
            return Err(PlanError::OrientationDeviation {
                sample: k,
                t: states[k].t,
                segment: segment_of(k),
                deviation_rad,
                tolerance_rad: settings.orientation_tolerance,
                rounds,
            });
        }
        inserted += added;
        rounds += 1;
    };
    if rounds > 0 {
        report = path_report(
            model,
            settings,
            &points,
            std::mem::take(&mut report.jumps),
            inserted,
            selection_travel_rad,
        )?;
    }
    report.max_path_deviation_m = deviation.largest.1;
    report.max_orientation_deviation_rad = deviation.largest_angle.1;
    report.cap_scale = cap_scales.iter().copied().fold(1.0, f64::min);
    let jump_steps = jump_steps(points.len(), &report.jumps);
    // The path step (between path samples `i` and `i + 1`) each exported sample lies in.
    let intervals = deviation.steps;
    let mut samples = Vec::with_capacity(states.len());
    for ((state, tcp), &step) in states.into_iter().zip(poses).zip(&intervals) {
        // On a Cartesian step the branch is the IK choice at its samples; a joint move (PTP, or
        // a jump played as one) may pass from one branch to another between two samples, so
        // each of its ticks is labelled by its own joints.
        let slot = if ik_step.get(step + 1).copied().unwrap_or(false) {
            points[step].slot
        } else {
            model.branch_of(&state.q).slot()
        };
        samples.push(TimedSample {
            t: state.t,
            q: state.q,
            qd: state.qd,
            qdd: state.qdd,
            tcp,
            slot,
        });
    }
    for s in &samples {
        for j in 0..6 {
            report.peak_velocity_fraction[j] =
                report.peak_velocity_fraction[j].max(s.qd[j].abs() / report.max_velocity[j]);
            report.peak_acceleration_fraction[j] = report.peak_acceleration_fraction[j]
                .max(s.qdd[j].abs() / report.max_acceleration[j]);
        }
    }
    check_position_limits(model, &samples)?;

    // The exported trajectory between the path samples: its smallest margin, and crossings the
    // samples did not see (a singular factor changing sign between two ticks while the path
    // samples around them agree, e.g. the spline dipping through the shoulder singularity on a
    // near miss). Steps already reported as jumps are not counted twice.
    for (k, s) in samples.iter().enumerate() {
        let (family, margin) = Margins::of(model, &s.q).nearest();
        if margin < report.minimum_margin.margin {
            let interval = intervals[k];
            let p = s.tcp.translation.vector;
            report.minimum_margin = MinimumMargin {
                margin,
                family,
                sample: interval,
                segment: points[(interval + 1).min(points.len() - 1)].segment + 1,
                tcp_position_m: [p.x, p.y, p.z],
                trajectory_time_s: Some(s.t),
            };
        }
    }
    let new_crossings =
        trajectory_crossings(model, &samples, &intervals, &points, &ik_step, &jump_steps);
    if !new_crossings.is_empty() {
        for (jump, t) in new_crossings {
            lower_to_crossings(
                &mut report.minimum_margin,
                std::slice::from_ref(&jump),
                &points,
                model,
                Some(t),
            )?;
            report.jumps.push(jump);
        }
        report.jumps.sort_by_key(|j| j.sample);
        if !settings.allow_jumps {
            return Err(PlanError::Jumps(Box::new(report)));
        }
    }

    let trajectory = Trajectory {
        period: settings.controller_period,
        samples,
    };
    report.duration_s = trajectory.duration();
    report.trajectory_samples = trajectory.samples.len();
    Ok(Plan {
        model: model.clone(),
        settings: settings.clone(),
        path: points,
        cap_scales,
        trajectory,
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, q: Joints) -> TimedSample {
        TimedSample {
            t,
            q,
            qd: [0.0; 6],
            qdd: [0.0; 6],
            tcp: Isometry3::identity(),
            slot: 0,
        }
    }

    fn point(q: Joints) -> PathPoint {
        PathPoint {
            q,
            slot: 0,
            segment: 0,
            u: 0.0,
            target: None,
        }
    }

    #[test]
    fn a_sample_outside_the_limits_refuses_the_plan() {
        let model = RobotModel::preset("ur5e").unwrap();
        let tau = std::f64::consts::TAU;
        let inside = [0.0, -1.9, 1.9, -1.5, -1.5, tau];
        assert!(check_position_limits(&model, &[sample(0.0, inside)]).is_ok());
        let mut outside = inside;
        outside[5] = tau + 1e-12;
        let error = check_position_limits(&model, &[sample(0.0, inside), sample(0.002, outside)])
            .unwrap_err();
        match &error {
            PlanError::JointLimit {
                joint: 6,
                sample: 1,
                ..
            } => {}
            other => panic!("{other:?}"),
        }
        assert!(error.to_string().contains("joint 6"), "{error}");
    }

    #[test]
    fn a_factor_sign_change_between_ticks_is_a_crossing_unless_already_a_jump() {
        let model = RobotModel::preset("ur5e").unwrap();
        let q = |q5: f64| [0.3, -1.6, 1.6, -1.4, q5, 0.2];
        // Three path samples on the same side of s5 = 0, and ticks between the last two that
        // dip through it (as an interpolant could between samples).
        let points = [point(q(0.3)), point(q(0.2)), point(q(0.1))];
        let samples = [
            sample(0.0, q(0.3)),
            sample(0.1, q(0.2)),
            sample(0.2, q(-0.01)),
            sample(0.3, q(0.1)),
        ];
        let intervals = [0, 1, 1, 1];
        let found = trajectory_crossings(
            &model,
            &samples,
            &intervals,
            &points,
            &[false, true, true],
            &[false; 3],
        );
        let families: Vec<_> = found.iter().map(|(j, t)| (j.sample, j.cause, *t)).collect();
        let wrist = JumpCause::SingularCrossing {
            family: Family::Wrist,
            margin: 0.0,
        };
        assert_eq!(families, vec![(1, wrist, 0.1), (1, wrist, 0.2)]);
        // Not on a joint move (a PTP step), and not twice for a step already reported.
        let ptp = trajectory_crossings(
            &model,
            &samples,
            &intervals,
            &points,
            &[false, true, false],
            &[false; 3],
        );
        assert!(ptp.is_empty());
        let known = trajectory_crossings(
            &model,
            &samples,
            &intervals,
            &points,
            &[false, true, true],
            &[false, true, false],
        );
        assert!(known.is_empty());
        // Starting, ending or touching at zero is no crossing; passing through an exact zero
        // over two steps is one; same signs throughout are not.
        assert_eq!(factor_sign_change(&model, &q(0.0), &q(0.2)), None);
        assert_eq!(factor_sign_change(&model, &q(0.2), &q(0.0)), None);
        let mut signs = FactorSigns::at(&model, &q(0.01));
        assert_eq!(signs.advance(&model, &q(0.0)), None);
        assert_eq!(signs.advance(&model, &q(-0.01)), Some(Family::Wrist));
        let mut touch = FactorSigns::at(&model, &q(0.01));
        assert_eq!(touch.advance(&model, &q(0.0)), None);
        assert_eq!(touch.advance(&model, &q(0.01)), None);
        assert_eq!(factor_sign_change(&model, &q(0.01), &q(0.2)), None);
        assert_eq!(
            factor_sign_change(&model, &q(1e-200), &q(-1e-200)),
            Some(Family::Wrist)
        );
    }
}
