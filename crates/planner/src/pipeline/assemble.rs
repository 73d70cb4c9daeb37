//! Stage 5: the timed states become the exported samples, which are checked (joint limits,
//! margins, crossings between ticks), and the plan is finished with its report.

use urkin_kinematics::{Margins, RobotModel};

use super::figures::lower_to_crossings;
use super::time::Timed;
use super::{Context, PathSamples, StepKind};
use crate::error::PlanError;
use crate::plan::{PathPoint, Plan};
use crate::report::{Jump, JumpCause, MinimumMargin, PlanReport};
use crate::singular::SignTracker;
use crate::trajectory::{TimedSample, Trajectory};

/// The finished plan of the timed `path`, with `report` (the path's figures) completed.
pub(super) fn assemble(
    ctx: &Context,
    path: PathSamples,
    timed: Timed,
    mut report: PlanReport,
) -> Result<Plan, PlanError> {
    let (model, settings) = (ctx.solver.model, ctx.settings);
    let Timed {
        ticks,
        cap_scales,
        deviation,
        ..
    } = timed;
    let mut samples = ticks.samples;
    report.max_path_deviation_m = deviation.largest.1;
    report.max_orientation_deviation_rad = deviation.largest_angle.1;
    let inside = deviation.inside_jumps(&path, &samples, settings.midpoint_tolerance);
    for (jump, (distance, angle)) in report.jumps.iter_mut().zip(inside) {
        jump.path_deviation_m = distance;
        jump.orientation_deviation_rad = angle;
    }
    report.cap_scale = cap_scales.iter().copied().fold(1.0, f64::min);
    // The path step (between path samples `i` and `i + 1`) each exported sample lies in.
    let intervals = deviation.steps;
    for (sample, &step) in samples.iter_mut().zip(&intervals) {
        // On a Cartesian step the branch is the IK choice at its samples; a joint move (PTP, or
        // a jump played as one) may pass from one branch to another between two samples, so
        // each of its ticks is labelled by its own joints.
        sample.slot = if path.steps.get(step).is_some_and(|s| s.follows_path()) {
            path.points[step].slot
        } else {
            model.branch_of(&sample.q).slot()
        };
    }
    peak_fractions(&mut report, &samples);
    check_position_limits(model, &samples)?;
    trajectory_margins(ctx, &path, &samples, &intervals, &mut report)?;
    let trajectory = Trajectory {
        period: settings.controller_period,
        samples,
    };
    check_jerk(&mut report, &trajectory)?;
    report.duration_s = trajectory.duration();
    report.trajectory_samples = trajectory.samples.len();
    Ok(Plan {
        model: model.clone(),
        settings: settings.clone(),
        path: path.points,
        cap_scales,
        trajectory,
        report,
    })
}

/// The peak joint speeds and accelerations of `samples` as fractions of the limits.
fn peak_fractions(report: &mut PlanReport, samples: &[TimedSample]) {
    for s in samples {
        for j in 0..6 {
            report.peak_velocity_fraction[j] =
                report.peak_velocity_fraction[j].max(s.qd[j].abs() / report.max_velocity[j]);
            report.peak_acceleration_fraction[j] = report.peak_acceleration_fraction[j]
                .max(s.qdd[j].abs() / report.max_acceleration[j]);
        }
    }
}

/// The peak jerk of the exported samples by finite differences, against the limits: the
/// averaging keeps it within them by construction, so a violation means something upstream is
/// broken, and the plan is refused rather than exported.
fn check_jerk(report: &mut PlanReport, trajectory: &Trajectory) -> Result<(), PlanError> {
    report.peak_jerk = trajectory.peak_jerk();
    let Some(limits) = report.max_jerk else {
        return Ok(());
    };
    report.jerk_window_s = crate::timing::jerk_window(&report.max_acceleration, &limits);
    let fraction: [f64; 6] = std::array::from_fn(|j| report.peak_jerk[j] / limits[j]);
    report.peak_jerk_fraction = Some(fraction);
    if let Some(j) = (0..6).find(|&j| fraction[j] > 1.0 + JERK_ROUNDING) {
        return Err(PlanError::Timing(format!(
            "joint {} reaches a jerk of {} rad/s^3 by finite differences, above its max_jerk \
             of {} rad/s^3",
            j + 1,
            report.peak_jerk[j],
            limits[j]
        )));
    }
    Ok(())
}

/// Relative excess of a finite-difference jerk over its limit that is rounding: the third
/// difference of positions of order 1 rad over a period of 2 ms cubed amplifies their rounding
/// (1e-16 rad) to about 1e-7 rad/s^3, far below this fraction of any accepted limit.
const JERK_ROUNDING: f64 = 1e-6;

/// The exported trajectory between the path samples: its smallest margin, and crossings the
/// samples did not see (a singular factor changing sign between two ticks while the path samples
/// around them agree, e.g. the spline dipping through the shoulder singularity on a near miss).
/// Steps already reported as jumps are not counted twice. A new crossing refuses the plan unless
/// jumps are allowed.
fn trajectory_margins(
    ctx: &Context,
    path: &PathSamples,
    samples: &[TimedSample],
    intervals: &[usize],
    report: &mut PlanReport,
) -> Result<(), PlanError> {
    let model = ctx.solver.model;
    let points = &path.points;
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
    let new_crossings = trajectory_crossings(model, samples, intervals, points, &path.steps);
    if new_crossings.is_empty() {
        return Ok(());
    }
    for (jump, t) in new_crossings {
        lower_to_crossings(
            &mut report.minimum_margin,
            std::slice::from_ref(&jump),
            points,
            model,
            Some(t),
        )?;
        report.jumps.push(jump);
    }
    report.jumps.sort_by_key(|j| j.sample);
    if !ctx.settings.allow_jumps {
        return Err(PlanError::Jumps(Box::new(report.clone())));
    }
    Ok(())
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

/// The singular crossings of the exported trajectory that the path samples do not show: a
/// singular factor changing sign ([`SignTracker`]) over consecutive exported samples
/// (`intervals[k]`: the path step sample `k` lies in) that lie on [`StepKind::Cartesian`] steps
/// (following a Cartesian path through IK choices, and not already jumps). Each comes with the
/// time of the exported sample before it.
fn trajectory_crossings(
    model: &RobotModel,
    samples: &[TimedSample],
    intervals: &[usize],
    points: &[PathPoint],
    steps: &[StepKind],
) -> Vec<(Jump, f64)> {
    let mut new_crossings = Vec::new();
    // Followed along each run of ticks on Cartesian steps; a joint move or a jump ends it.
    let mut signs: Option<SignTracker> = None;
    for k in 0..samples.len().saturating_sub(1) {
        let (a, b) = (&samples[k], &samples[k + 1]);
        let (ia, ib) = (intervals[k], intervals[k + 1]);
        if !(ia..=ib).all(|i| steps[i] == StepKind::Cartesian) {
            signs = None;
            continue;
        }
        let step = ia;
        let tracked = signs.get_or_insert_with(|| SignTracker::at(model, &a.q));
        if let Some(family) = tracked.advance(model, &b.q) {
            let cause = JumpCause::SingularCrossing {
                family,
                margin: 0.0,
            };
            let segment = points[step + 1].segment;
            new_crossings.push((
                Jump::across(step, segment, &a.q, &b.q, None, 0.0, cause),
                a.t,
            ));
        }
    }
    new_crossings
}

#[cfg(test)]
mod tests {
    use nalgebra::Isometry3;
    use urkin_kinematics::{Family, Joints};

    use super::*;
    use crate::singular::factor_sign_change;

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
            &[StepKind::Cartesian, StepKind::Cartesian],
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
            &[StepKind::Cartesian, StepKind::JointMove],
        );
        assert!(ptp.is_empty());
        let known = trajectory_crossings(
            &model,
            &samples,
            &intervals,
            &points,
            &[StepKind::Cartesian, StepKind::Crossing],
        );
        assert!(known.is_empty());
        // Starting, ending or touching at zero is no crossing; passing through an exact zero
        // over two steps is one; same signs throughout are not.
        assert_eq!(factor_sign_change(&model, &q(0.0), &q(0.2)), None);
        assert_eq!(factor_sign_change(&model, &q(0.2), &q(0.0)), None);
        let mut signs = SignTracker::at(&model, &q(0.01));
        assert_eq!(signs.advance(&model, &q(0.0)), None);
        assert_eq!(signs.advance(&model, &q(-0.01)), Some(Family::Wrist));
        let mut touch = SignTracker::at(&model, &q(0.01));
        assert_eq!(touch.advance(&model, &q(0.0)), None);
        assert_eq!(touch.advance(&model, &q(0.01)), None);
        assert_eq!(factor_sign_change(&model, &q(0.01), &q(0.2)), None);
        assert_eq!(
            factor_sign_change(&model, &q(1e-200), &q(-1e-200)),
            Some(Family::Wrist)
        );
    }
}
