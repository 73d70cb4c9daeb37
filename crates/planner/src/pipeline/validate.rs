//! Stage 0: the definition and the settings are checked before anything is computed, and the
//! errors the sampling stages raise are worded here.

use std::f64::consts::PI;

use nalgebra::Isometry3;
use urkin_kinematics::{IkSolutions, Joints, RobotModel, SlotStatus};

use crate::error::PlanError;
use crate::path::{PathDefinition, PtpTarget, Segment, SegmentKind};
use crate::plan::{MAX_JERK_WINDOW_SAMPLES, MAX_SEGMENT_SAMPLES};
use crate::settings::{NOMINAL_ANGULAR_SPEED, NOMINAL_LINEAR_SPEED, PlanSettings};
use crate::strategy::Solver;

/// Names the segment (`index` from 0) in a definition error found in its geometry.
pub(super) fn in_segment(index: usize, error: PlanError) -> PlanError {
    match error {
        PlanError::Definition(reason) => {
            PlanError::Definition(format!("segment {}: {reason}", index + 1))
        }
        other => other,
    }
}

/// The sample count `n` of segment `segment` as a count, refused beyond [`MAX_SEGMENT_SAMPLES`].
pub(super) fn check_sample_count(segment: usize, n: f64) -> Result<usize, PlanError> {
    if n.is_nan() || n > MAX_SEGMENT_SAMPLES as f64 {
        return Err(PlanError::Definition(format!(
            "segment {}: the sampling would cut it into {n:.0} samples (at most \
             {MAX_SEGMENT_SAMPLES}); raise max_linear_step / max_angular_step",
            segment + 1
        )));
    }
    Ok((n as usize).max(1))
}

/// Shortest controller period accepted (s): 100 kHz.
const MIN_CONTROLLER_PERIOD: f64 = 1e-5;
/// Longest controller period accepted (s): 1 Hz.
const MAX_CONTROLLER_PERIOD: f64 = 1.0;

/// Refuses a definition or settings the stages cannot work with.
pub(super) fn validate(
    model: &RobotModel,
    def: &PathDefinition,
    s: &PlanSettings,
) -> Result<(), PlanError> {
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
        if let Some(jerk) = s.max_jerk
            && !(jerk[j].is_finite() && jerk[j] > 0.0)
        {
            return Err(PlanError::Definition(format!(
                "max_jerk of joint {} = {} rad/s^3 must be a positive finite number (\"none\" \
                 turns the jerk limit off)",
                j + 1,
                jerk[j]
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
    if let Some(jerk) = s.max_jerk {
        check_jerk_window(&s.max_acceleration, &jerk, s.controller_period)?;
    }
    for (i, segment) in def.segments.iter().enumerate() {
        check_segment(segment).map_err(|reason| in_segment(i, PlanError::Definition(reason)))?;
    }
    Ok(())
}

/// Refuses a segment with non-finite numbers or a speed cap that is not positive: a path file
/// cannot hold one (its parser refuses them), a definition built in code can, and the stages
/// would otherwise work on it at length before failing with a misleading reason.
fn check_segment(segment: &Segment) -> Result<(), String> {
    let finite_pose = |what: &str, pose: &Isometry3<f64>| {
        urkin_kinematics::validate_isometry(pose, what).map_err(|e| e.to_string())
    };
    match &segment.kind {
        SegmentKind::Ptp(PtpTarget::Joints(q)) => {
            if let Some(j) = q.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "PTP target joint {} = {} is not finite",
                    j + 1,
                    q[j]
                ));
            }
        }
        SegmentKind::Ptp(PtpTarget::Pose(pose)) => finite_pose("PTP target pose", pose)?,
        SegmentKind::Lin(pose) => finite_pose("LIN target pose", pose)?,
        SegmentKind::Circ { via, end } => {
            finite_pose("CIRC via pose", via)?;
            finite_pose("CIRC end pose", end)?;
        }
    }
    for (what, cap) in [
        ("max_linear_speed", segment.max_linear_speed),
        ("max_angular_speed", segment.max_angular_speed),
    ] {
        if let Some(v) = cap
            && !(v.is_finite() && v > 0.0)
        {
            return Err(format!("{what} = {v} must be a positive finite number"));
        }
    }
    Ok(())
}

/// Refuses jerk limits so small that ramping a joint's acceleration up and down takes more than
/// [`MAX_JERK_WINDOW_SAMPLES`] controller periods: the trajectory could not finish within that
/// many samples.
fn check_jerk_window(amax: &Joints, jerk: &Joints, period: f64) -> Result<(), PlanError> {
    let samples = crate::timing::jerk_window(amax, jerk) / period;
    let j = (0..6)
        .max_by(|&a, &b| (amax[a] / jerk[a]).total_cmp(&(amax[b] / jerk[b])))
        .unwrap_or(0);
    if samples > MAX_JERK_WINDOW_SAMPLES as f64 {
        return Err(PlanError::Definition(format!(
            "max_jerk of joint {} = {} rad/s^3 is too small for max_acceleration {} rad/s^2: \
             ramping the acceleration would take {samples:.0} samples at the controller period \
             (at most {MAX_JERK_WINDOW_SAMPLES}); raise max_jerk or set it to \"none\"",
            j + 1,
            jerk[j],
            amax[j]
        )));
    }
    Ok(())
}

/// The per-joint jump limit of a segment: `max joint speed x step time`, the step time being the
/// sampling step over the segment's speed cap (or the nominal speed without one).
pub(super) fn jump_limit(model: &RobotModel, s: &PlanSettings, segment: &Segment) -> Joints {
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

fn statuses(solutions: &IkSolutions) -> String {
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

/// The error for a pose without a valid IK solution, with the solver's reason.
pub(super) fn no_solution(
    solver: &Solver,
    sample: usize,
    segment: usize,
    pose: &Isometry3<f64>,
) -> PlanError {
    let why = solver
        .inverse(pose)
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
