//! Stage 4: the path timed within the limits and caps ([`super::caps`]). Where the timed
//! trajectory leaves a Cartesian segment's path, or turns from its orientation, by more than the
//! tolerances (the spline bowing out next to a corner between two moves, whose samples all lie on
//! the path), the steps there are halved and the path timed again. With a jerk limit the
//! averaged motion also cuts where the path bends, by an amount that shrinks with the square of
//! the speed there rather than with the steps, so those steps, and the steps the averaging
//! window reaches from them, are slowed down as well.

use urkin_kinematics::Joints;

use super::caps::{Ticks, time_within_caps};
use super::deviation::PathDeviation;
use super::subdivide::CartesianStep;
use super::{Context, PathSamples, StepKind};
use crate::error::PlanError;
use crate::plan::{DEVIATION_ROUNDS, PathPoint};
use crate::timing::CartesianCaps;
use crate::trajectory::TimedSample;

/// The timed path: its ticks at the controller period (TCP poses included), each path step's cap
/// scale, how far the ticks leave the path, and how many halving rounds it took.
pub(super) struct Timed {
    pub ticks: Ticks,
    pub cap_scales: Vec<f64>,
    pub deviation: PathDeviation,
    pub rounds: usize,
}

/// Times `path`, halving its steps next to excursions off the path (at most
/// [`DEVIATION_ROUNDS`] times, then the plan is refused).
pub(super) fn time(ctx: &Context, path: &mut PathSamples) -> Result<Timed, PlanError> {
    let (model, settings) = (ctx.solver.model, ctx.settings);
    let mut rounds = 0;
    // Per path step, the speeds it is slowed to for the jerk limit's averaging (none at first).
    let mut slow = vec![CartesianCaps::default(); path.points.len().saturating_sub(1)];
    loop {
        let q: Vec<Joints> = path.points.iter().map(|p| p.q).collect();
        let tcp = path
            .points
            .iter()
            .map(|p| model.forward(&p.q))
            .collect::<Result<Vec<_>, _>>()?;
        let caps: Vec<CartesianCaps> = path.points[1..]
            .iter()
            .map(|p| path.segments[p.segment].caps)
            .collect();
        let (ticks, cap_scales) = time_within_caps(model, settings, &q, &tcp, &caps, &slow)?;
        let tolerance = settings.midpoint_tolerance;
        let deviation = PathDeviation::of(path, &ticks, tolerance);
        let over = deviation.steps_beyond(tolerance, settings.orientation_tolerance);
        if over.is_empty() {
            return Ok(Timed {
                ticks,
                cap_scales,
                deviation,
                rounds,
            });
        }
        let slowed = rounds < DEVIATION_ROUNDS && slow_down(ctx, &ticks, &deviation, &mut slow);
        let added = if rounds < DEVIATION_ROUNDS {
            halve(ctx, &over, path, &mut slow)
        } else {
            0
        };
        if slowed && added == 0 {
            rounds += 1;
            continue;
        }
        if added == 0 {
            return Err(refusal(ctx, path, &ticks.samples, &deviation, rounds));
        }
        path.inserted += added;
        rounds += 1;
    }
}

/// The error for an excursion off the path that halving no longer reduces.
fn refusal(
    ctx: &Context,
    path: &PathSamples,
    samples: &[TimedSample],
    deviation: &PathDeviation,
    rounds: usize,
) -> PlanError {
    let settings = ctx.settings;
    let segment_of = |k: usize| path.points[deviation.steps[k] + 1].segment + 1;
    let (k, deviation_m) = deviation.largest;
    if deviation_m > settings.midpoint_tolerance {
        return PlanError::PathDeviation {
            sample: k,
            t: samples[k].t,
            segment: segment_of(k),
            deviation_m,
            tolerance_m: settings.midpoint_tolerance,
            rounds,
        };
    }
    let (k, deviation_rad) = deviation.largest_angle;
    PlanError::OrientationDeviation {
        sample: k,
        t: samples[k].t,
        segment: segment_of(k),
        deviation_rad,
        tolerance_rad: settings.orientation_tolerance,
        rounds,
    }
}

/// Inserts a path sample in the middle of each Cartesian step `over` (indices into the steps,
/// increasing), on the branch of one of the step's ends and at its windings, where both halves
/// are smooth; moves the jumps' sample indices along. The first half keeps the step's kind (and
/// its jump), the second follows the path. Returns how many were inserted.
fn halve(
    ctx: &Context,
    over: &[usize],
    path: &mut PathSamples,
    slow: &mut Vec<CartesianCaps>,
) -> usize {
    let mut added = 0;
    for &i in over.iter().rev() {
        let (a, b) = (path.points[i], path.points[i + 1]);
        let Some(step) = CartesianStep::on(ctx, &path.segments[b.segment]) else {
            continue;
        };
        let geometry = step.geometry;
        let u0 = a.u_before(&b);
        let um = 0.5 * (u0 + b.u);
        let pose = geometry.pose(um);
        let mid = [a.slot, b.slot].into_iter().find_map(|slot| {
            ctx.solver
                .in_slot(&pose, &a.q, slot)
                .ok()
                .flatten()
                .filter(|m| {
                    step.is_smooth(u0, &a.q, um, &m.q) && step.is_smooth(um, &m.q, b.u, &b.q)
                })
        });
        let Some(mid) = mid else {
            continue;
        };
        let point = PathPoint {
            q: mid.q,
            slot: mid.slot,
            segment: b.segment,
            u: um,
            target: Some(pose),
        };
        path.points.insert(i + 1, point);
        path.steps.insert(i + 1, StepKind::Cartesian);
        slow.insert(i + 1, slow[i]);
        for jump in path.jumps.iter_mut().filter(|j| j.sample > i) {
            jump.sample += 1;
            jump.end_sample += 1;
        }
        added += 1;
    }
    added
}

/// With a jerk limit, caps the TCP speeds of the path steps the averaging window reaches from
/// each exported sample beyond a tolerance ([`PathDeviation`]) to a fraction of the speeds
/// measured on them: the averaging's cut grows with the square of the speed, so the fraction is
/// the square root of the tolerance over the excursion, with a margin. Whether anything changed
/// (nothing without a jerk limit).
fn slow_down(
    ctx: &Context,
    ticks: &Ticks,
    deviation: &PathDeviation,
    slow: &mut [CartesianCaps],
) -> bool {
    let settings = ctx.settings;
    let Some(jerk) = settings.max_jerk else {
        return false;
    };
    let reach = (0.5 * crate::timing::jerk_window(&settings.max_acceleration, &jerk)
        / settings.controller_period)
        .ceil() as usize
        + 1;
    let last = slow.len().saturating_sub(1);
    let samples = &ticks.samples;
    let step = |k: usize| ticks.intervals[k].min(last);
    // The fastest tick pair touching each step.
    let mut speeds = vec![(0.0_f64, 0.0_f64); slow.len()];
    for k in 0..samples.len().saturating_sub(1) {
        let dt = samples[k + 1].t - samples[k].t;
        let (a, b) = (&samples[k].tcp, &samples[k + 1].tcp);
        let v = (b.translation.vector - a.translation.vector).norm() / dt;
        let w = urkin_kinematics::pose_distance(a, b).1 / dt;
        let (from, to) = (step(k), step(k + 1));
        for s in &mut speeds[from.min(to)..=from.max(to)] {
            *s = (s.0.max(v), s.1.max(w));
        }
    }
    // The largest excursion over its tolerance the window reaches each step from.
    let mut excess = vec![0.0_f64; slow.len()];
    for (k, &(d, a)) in deviation.deviations.iter().enumerate() {
        let ratio = (d / settings.midpoint_tolerance).max(a / settings.orientation_tolerance);
        if ratio <= 1.0 {
            continue;
        }
        let window = k.saturating_sub(reach)..(k + reach + 1).min(samples.len());
        for i in window {
            let e = &mut excess[step(i)];
            *e = e.max(ratio);
        }
    }
    let mut changed = false;
    for ((cap, &ratio), &(v, w)) in slow.iter_mut().zip(&excess).zip(&speeds) {
        if ratio <= 1.0 {
            continue;
        }
        let f = (SLOW_MARGIN / ratio).sqrt().clamp(0.3, SLOW_MARGIN);
        for (limit, speed) in [(&mut cap.linear, v), (&mut cap.angular, w)] {
            if speed > 0.0 {
                *limit = Some(limit.map_or(f * speed, |l| l.min(f * speed)));
                changed = true;
            }
        }
    }
    changed
}

/// Fraction of the speed that would just meet the tolerance that [`slow_down`] aims for.
const SLOW_MARGIN: f64 = 0.9;
