//! The plan report's figures of the path samples: branch changes, margins, travel. The timing's
//! figures are filled in by [`super::assemble`].

use urkin_kinematics::{Margins, RobotModel};

use super::subdivide::nearest_singularity;
use super::{Context, PathSamples, StepKind};
use crate::error::PlanError;
use crate::plan::PathPoint;
use crate::report::{BranchChange, Jump, JumpCause, MinimumMargin, PlanReport};
use crate::strategy::travel;

/// The report's figures of `path` (its jumps, branch changes, margins, travel); the timing's
/// figures are left at zero.
pub(super) fn path_report(ctx: &Context, path: &PathSamples) -> Result<PlanReport, PlanError> {
    let (model, settings) = (ctx.solver.model, ctx.settings);
    let points = &path.points;
    let (branch_changes, travel_rad, largest_joint_step_rad) = step_figures(ctx, path);
    let minimum = minimum_margin(model, points, &path.jumps)?;
    Ok(PlanReport {
        robot: model.name().to_string(),
        strategy: settings.strategy.name(),
        duration_s: 0.0,
        path_samples: points.len(),
        refined_samples: path.inserted,
        trajectory_samples: 0,
        controller_period_s: settings.controller_period,
        jumps: path.jumps.clone(),
        branch_changes,
        minimum_margin: minimum,
        travel_rad,
        selection_travel_rad: path.selection_travel_rad,
        largest_joint_step_rad,
        peak_velocity_fraction: [0.0; 6],
        peak_acceleration_fraction: [0.0; 6],
        peak_jerk: [0.0; 6],
        peak_jerk_fraction: None,
        jerk_window_s: 0.0,
        cap_scale: 1.0,
        max_velocity: model.limits().max_velocity,
        max_acceleration: settings.max_acceleration,
        max_jerk: settings.max_jerk,
        max_path_deviation_m: 0.0,
        max_orientation_deviation_rad: 0.0,
    })
}

/// The branch changes, the weighted travel and the largest joint step over `path`'s steps.
fn step_figures(ctx: &Context, path: &PathSamples) -> (Vec<BranchChange>, f64, f64) {
    let model = ctx.solver.model;
    let settings = ctx.settings;
    let points = &path.points;
    let mut branch_changes = Vec::new();
    let mut travel_rad = 0.0;
    let mut largest_joint_step_rad: f64 = 0.0;
    for pair in points.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        travel_rad += travel(&settings.weights, &a.q, &b.q);
        for j in 0..6 {
            largest_joint_step_rad = largest_joint_step_rad.max((b.q[j] - a.q[j]).abs());
        }
    }
    // A jump played as a joint move is one step from its start to where it lands: a branch
    // change on the way is the jump's, counted once.
    let mut k = 0;
    while k + 1 < points.len() {
        let end = match path.steps[k] {
            StepKind::Jump => path
                .jumps
                .iter()
                .find(|j| j.sample == k)
                .map_or(k + 1, |j| j.end_sample),
            _ => k + 1,
        };
        let (a, b) = (&points[k], &points[end]);
        if a.slot != b.slot {
            let changes: Vec<f64> = (0..6).map(|j| (b.q[j] - a.q[j]).abs()).collect();
            let (nearest_family, margin) = nearest_singularity(model, &a.q, &b.q);
            branch_changes.push(BranchChange {
                sample: end,
                segment: b.segment + 1,
                from: a.slot,
                to: b.slot,
                continuous: !path.steps[k].is_jump(),
                joints: (0..6)
                    .filter(|&j| changes[j] > 1e-9)
                    .map(|j| j + 1)
                    .collect(),
                size_rad: changes.iter().copied().fold(0.0, f64::max),
                nearest_family,
                margin,
            });
        }
        k = end;
    }
    (branch_changes, travel_rad, largest_joint_step_rad)
}

/// The smallest margin over the path samples `points`, lowered to the crossings among `jumps`.
fn minimum_margin(
    model: &RobotModel,
    points: &[PathPoint],
    jumps: &[Jump],
) -> Result<MinimumMargin, PlanError> {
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
    lower_to_crossings(&mut minimum, jumps, points, model, None)?;
    Ok(minimum)
}

/// Lowers the reported minimum margin to the crossings among `jumps`: the continuous motion
/// passes through the singular set inside a crossing step, so the margin there is the crossing's
/// (0 for a sign change of a factor, see [`crate::plan::factor_sign_change`]), below what any sample shows.
/// `t` is the trajectory time just before the crossing, when it was found on the trajectory.
pub(super) fn lower_to_crossings(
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
