//! Stage 1: each segment cut into samples, from where the previous one's chosen configuration
//! ends. PTP segments become joint moves; a Cartesian segment's samples get their IK choices from
//! the strategy ([`super::select`]) on a grid made finer where the joints move fast.

use nalgebra::Isometry3;
use urkin_kinematics::Joints;

use super::select::choose_cartesian;
use super::subdivide::CartesianStep;
use super::validate::{check_sample_count, in_segment, jump_limit, no_solution};
use super::{Context, PathSamples, SegmentPath, StepKind, joint_move};
use crate::error::PlanError;
use crate::geometry::CartesianPath;
use crate::path::{PtpTarget, Segment, SegmentKind, Strategy};
use crate::plan::PathPoint;
use crate::strategy::{Choice, travel};
use crate::timing::CartesianCaps;

/// Samples every segment, and the strategy's choices on the Cartesian ones.
pub(super) fn sample(ctx: &Context) -> Result<PathSamples, PlanError> {
    let model = ctx.solver.model;
    let start = ctx.def.start;
    let mut path = PathSamples {
        segments: Vec::with_capacity(ctx.def.segments.len()),
        points: vec![PathPoint {
            q: start,
            slot: model.branch_of(&start).slot(),
            segment: 0,
            u: 0.0,
            target: Some(model.forward(&start)?),
        }],
        steps: Vec::new(),
        jumps: Vec::new(),
        inserted: 0,
        selection_travel_rad: 0.0,
    };
    for (index, segment) in ctx.def.segments.iter().enumerate() {
        let last = *path.points.last().expect("the start point is there");
        let from = Choice {
            q: last.q,
            slot: last.slot,
        };
        let from_pose = model.forward(&from.q)?;
        let jump_limit = jump_limit(model, ctx.settings, segment);
        let geometry = match &segment.kind {
            SegmentKind::Ptp(target) => {
                let goal = ptp_goal(ctx, target, &from.q, index, path.points.len())?;
                sample_joint_move(ctx, index, &from.q, goal, &mut path)?;
                None
            }
            SegmentKind::Lin(_) | SegmentKind::Circ { .. } => {
                let geometry = cartesian_path(index, segment, from_pose)?;
                let step = CartesianStep {
                    solver: ctx.solver,
                    geometry: &geometry,
                    limit: jump_limit,
                    tolerance: ctx.settings.midpoint_tolerance,
                };
                sample_cartesian(ctx, &step, index, &from, &mut path)?;
                Some(geometry)
            }
        };
        path.segments.push(SegmentPath {
            geometry,
            jump_limit,
            caps: CartesianCaps {
                linear: segment.max_linear_speed,
                angular: segment.max_angular_speed,
            },
        });
    }
    path.selection_travel_rad = path
        .points
        .windows(2)
        .map(|w| travel(&ctx.settings.weights, &w[0].q, &w[1].q))
        .sum();
    Ok(path)
}

/// The joints a PTP segment moves to: its joint target (within the limits), or Algorithm 1's
/// solution for its pose nearest `from`.
fn ptp_goal(
    ctx: &Context,
    target: &PtpTarget,
    from: &Joints,
    index: usize,
    sample: usize,
) -> Result<Joints, PlanError> {
    match target {
        PtpTarget::Joints(q) => {
            for (j, v) in q.iter().enumerate() {
                if !ctx.solver.model.limits().contains(j, *v) {
                    return Err(PlanError::Definition(format!(
                        "segment {}: joint {} target {v} rad is outside its limits",
                        index + 1,
                        j + 1
                    )));
                }
            }
            Ok(*q)
        }
        PtpTarget::Pose(pose) => Ok(ctx
            .solver
            .greedy(Strategy::Alg1, pose, from)?
            .ok_or_else(|| no_solution(&ctx.solver, sample, index, pose))?
            .q),
    }
}

/// A PTP segment's joint steps of at most `max_angular_step`.
fn sample_joint_move(
    ctx: &Context,
    index: usize,
    from: &Joints,
    goal: Joints,
    path: &mut PathSamples,
) -> Result<(), PlanError> {
    let largest = (0..6)
        .map(|j| (goal[j] - from[j]).abs())
        .fold(0.0, f64::max);
    let n = check_sample_count(index, (largest / ctx.settings.max_angular_step).ceil())?;
    for (u, q) in joint_move(*from, goal, n) {
        let point = PathPoint {
            q,
            slot: ctx.solver.model.branch_of(&q).slot(),
            segment: index,
            u,
            target: None,
        };
        path.push(StepKind::JointMove, point);
    }
    Ok(())
}

/// The line or arc of a Cartesian segment from `from_pose`.
fn cartesian_path(
    index: usize,
    segment: &Segment,
    from_pose: Isometry3<f64>,
) -> Result<CartesianPath, PlanError> {
    match &segment.kind {
        SegmentKind::Lin(end) => {
            CartesianPath::line(from_pose, *end).map_err(|e| in_segment(index, e))
        }
        SegmentKind::Circ { via, end } => {
            CartesianPath::arc(from_pose, via, *end).map_err(|e| in_segment(index, e))
        }
        SegmentKind::Ptp(_) => unreachable!("PTP segments are joint moves"),
    }
}

/// A Cartesian segment's samples, on the adaptive grid, with the strategy's choices.
fn sample_cartesian(
    ctx: &Context,
    step: &CartesianStep,
    index: usize,
    from: &Choice,
    path: &mut PathSamples,
) -> Result<(), PlanError> {
    let settings = ctx.settings;
    let geometry = step.geometry;
    let (length, angle) = geometry.extent();
    check_sample_count(
        index,
        (length / settings.max_linear_step)
            .ceil()
            .max((angle / settings.max_angular_step).ceil()),
    )?;
    let n = geometry.steps(settings.max_linear_step, settings.max_angular_step);
    let base: Vec<f64> = (1..=n).map(|i| i as f64 / n as f64).collect();
    let grid = step.adaptive_grid(from, &base);
    let poses: Vec<Isometry3<f64>> = grid.iter().map(|u| geometry.pose(*u)).collect();
    let first_sample = path.points.len();
    let choices = choose_cartesian(settings, step, &grid, &poses, from, first_sample, index)?;
    for ((choice, pose), u) in choices.iter().zip(&poses).zip(&grid) {
        let point = PathPoint {
            q: choice.q,
            slot: choice.slot,
            segment: index,
            u: *u,
            target: Some(*pose),
        };
        path.push(StepKind::Cartesian, point);
    }
    Ok(())
}
