//! Stage 3: every Cartesian step checked for continuity. A step that finer sampling makes smooth
//! keeps the new samples (a sampling artefact); one that stays discontinuous is a jump with its
//! cause, played as a joint move when jumps are allowed. A smooth step across which a singular
//! factor changes sign is a singular crossing.

use super::subdivide::{CartesianStep, Refinement};
use super::{Context, PathSamples, StepKind, joint_move};
use crate::plan::PathPoint;
use crate::report::{Jump, JumpCause};
use crate::singular::{FactorSigns, SignTracker};
use crate::strategy::Choice;

/// The path with every Cartesian step of `sampled` refined or turned into a jump.
pub(super) fn check(ctx: &Context, sampled: PathSamples) -> PathSamples {
    let PathSamples {
        segments,
        points,
        selection_travel_rad,
        ..
    } = sampled;
    let mut path = PathSamples {
        segments: Vec::new(),
        points: Vec::with_capacity(points.len()),
        steps: Vec::with_capacity(points.len()),
        jumps: Vec::new(),
        inserted: 0,
        selection_travel_rad,
    };
    path.points.push(points[0]);
    // The factors' signs along the current run of smooth Cartesian steps.
    let mut signs: Option<SignTracker> = None;
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let Some(step) = CartesianStep::on(ctx, &segments[b.segment]) else {
            signs = None;
            path.push(StepKind::JointMove, b);
            continue;
        };
        let u0 = a.u_before(&b);
        match step.refine(u0, &a.choice(), b.u, &b.choice(), 0) {
            Refinement::Resolved(extra) => {
                let tracked = signs.get_or_insert_with(|| SignTracker::at(ctx.solver.model, &a.q));
                add_smooth(&mut path, &step, tracked, (u0, a.q), extra, b);
            }
            Refinement::Discontinuity(cause) => {
                signs = None;
                add_jump(ctx, &mut path, &step, u0, &a, &b, cause);
            }
        }
    }
    path.segments = segments;
    path
}

/// Appends a smooth step's samples `extra` and its end `b`, from `start` (its parameter and
/// joints). A smooth step can still change the sign of a singular factor between its samples (a
/// continuous branch change through `s5 = 0`, say): that piece is a crossing.
fn add_smooth(
    path: &mut PathSamples,
    step: &CartesianStep,
    signs: &mut SignTracker,
    start: (f64, urkin_kinematics::Joints),
    extra: Vec<(f64, Choice)>,
    b: PathPoint,
) {
    path.inserted += extra.len();
    let pieces = extra.into_iter().map(|(u, c)| PathPoint {
        q: c.q,
        slot: c.slot,
        segment: b.segment,
        u,
        target: Some(step.geometry.pose(u)),
    });
    let mut previous = start;
    for point in pieces.chain([b]) {
        let mut kind = StepKind::Cartesian;
        if let Some(family) = signs.advance(step.solver.model, &point.q) {
            let deviation = step.midpoint_deviation(previous.0, &previous.1, point.u, &point.q);
            // The factor is zero somewhere inside the step.
            let cause = JumpCause::SingularCrossing {
                family,
                margin: 0.0,
            };
            let before = path.points.len() - 1;
            let jump = Jump::across(
                before,
                b.segment,
                &previous.1,
                &point.q,
                None,
                deviation,
                cause,
            );
            path.jumps.push(jump);
            kind = StepKind::Crossing;
        }
        previous = (point.u, point.q);
        path.push(kind, point);
    }
}

/// Appends the jump from `a` to `b` (`cause`: what the subdivision found), played as a joint move
/// when jumps are allowed.
fn add_jump(
    ctx: &Context,
    path: &mut PathSamples,
    step: &CartesianStep,
    u0: f64,
    a: &PathPoint,
    b: &PathPoint,
    cause: JumpCause,
) {
    let model = ctx.solver.model;
    // A singular crossing or a hole in the solutions is seen inside the step; a branch or winding
    // change is a property of the step's own two ends (the subdivision's intermediate choices
    // may sit on other branches).
    let cause = match cause {
        // Across a sign change of the factor the motion passes through zero, below the margin
        // the finest subdivision's ends show.
        JumpCause::SingularCrossing { family, .. }
            if FactorSigns::of(model, &a.q).changes(&FactorSigns::of(model, &b.q), family) =>
        {
            JumpCause::SingularCrossing {
                family,
                margin: 0.0,
            }
        }
        JumpCause::SingularCrossing { .. } | JumpCause::NoSolution => cause,
        _ => step.classify(&a.choice(), &b.choice()),
    };
    let deviation = step.midpoint_deviation(u0, &a.q, b.u, &b.q);
    let before = path.points.len() - 1;
    let jump = Jump::across(
        before,
        b.segment,
        &a.q,
        &b.q,
        Some(&step.limit),
        deviation,
        cause,
    );
    let size_rad = jump.size_rad;
    path.jumps.push(jump);
    let mut kind = StepKind::Jump;
    if ctx.settings.allow_jumps {
        // Played as a joint move, so the timing sees a path, not a step.
        let n = ((size_rad / ctx.settings.max_angular_step).ceil() as usize).max(1);
        for (_, q) in joint_move(a.q, b.q, n).take(n - 1) {
            let point = PathPoint {
                q,
                slot: model.branch_of(&q).slot(),
                segment: b.segment,
                u: b.u,
                target: None,
            };
            path.push(kind, point);
            kind = StepKind::InsideJump;
        }
    }
    path.push(kind, *b);
    if let Some(jump) = path.jumps.last_mut() {
        jump.end_sample = path.points.len() - 1;
    }
}
