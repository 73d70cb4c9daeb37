//! Timing within the Cartesian caps: the caps hold at the timing's grid points, and are tightened
//! on the path steps where the resampled output still exceeds them.

use nalgebra::Isometry3;
use urkin_kinematics::{Joints, RobotModel};

use crate::error::PlanError;
use crate::settings::PlanSettings;
use crate::timing::{CartesianCaps, TimingProblem, jerk_window, parameterize};
use crate::trajectory::TimedSample;

/// The resampled motion in the form it is exported: one sample per controller tick with its TCP
/// pose (FK), held once however long the trajectory (their slots are set when the plan is
/// assembled, [`super::assemble`]); and per tick the timing's input interval it lies in (the
/// path step, up to the last one).
pub(super) struct Ticks {
    pub samples: Vec<TimedSample>,
    pub intervals: Vec<usize>,
}

/// The ticks, and the cap scale used on each path step.
pub(super) type TimedStates = (Ticks, Vec<f64>);

/// How many times the timing is redone with tighter caps when the resampled TCP speed (measured
/// by finite differences of FK, as a user would) exceeds a cap between the timing's grid points.
const CAP_ITERATIONS: usize = 8;

/// Times the path so that the joint limits hold (the timing guarantees those on its output) and
/// the Cartesian caps hold on the resampled output too: the caps are enforced at the grid points,
/// and the joint-space spline between them can carry the TCP slightly faster, so the caps of the
/// path steps where it does are tightened by the measured excess until the output complies. The
/// other steps keep their caps: one global scale would slow the whole path for one fast tick.
/// `slow` holds further caps per step that are applied but not checked: the slowdowns that keep
/// a jerk-limited motion on the path ([`super::time`]).
/// Returns the ticks and each path step's cap scale (1 where no tightening was needed).
pub(super) fn time_within_caps(
    model: &RobotModel,
    settings: &PlanSettings,
    q: &[Joints],
    tcp: &[Isometry3<f64>],
    caps: &[CartesianCaps],
    slow: &[CartesianCaps],
) -> Result<TimedStates, PlanError> {
    let mut scales = vec![1.0; caps.len()];
    // With a jerk limit, the caps of the steps an averaging window spans from a too fast tick
    // of a capped step: the window also averages the speeds of its neighbours.
    let mut spread = vec![CartesianCaps::default(); caps.len()];
    let reach = settings.max_jerk.map(|jerk| {
        (0.5 * jerk_window(&settings.max_acceleration, &jerk) / settings.controller_period).ceil()
            as usize
            + 1
    });
    for _ in 0..CAP_ITERATIONS {
        let scaled: Vec<CartesianCaps> = caps
            .iter()
            .zip(&scales)
            .zip(spread.iter().zip(slow))
            .map(|((c, &scale), (spread, slow))| {
                let own = CartesianCaps {
                    linear: c.linear.map(|v| v * scale),
                    angular: c.angular.map(|w| w * scale),
                };
                tighter(&tighter(&own, spread), slow)
            })
            .collect();
        let problem = TimingProblem {
            q,
            tcp,
            caps: &scaled,
            max_velocity: model.limits().max_velocity,
            max_acceleration: settings.max_acceleration,
            max_jerk: settings.max_jerk,
        };
        let timed = parameterize(&problem)?;
        let mut intervals = Vec::new();
        let samples = timed.resample_with(settings.controller_period, |state| {
            intervals.push(state.interval);
            Ok::<_, PlanError>(TimedSample {
                t: state.t,
                q: state.q,
                qd: state.qd,
                qdd: state.qdd,
                tcp: model.forward(&state.q)?,
                slot: 0,
            })
        })?;
        intervals.shrink_to_fit();
        let ticks = Ticks { samples, intervals };
        let (excess, fast) = excess(&ticks, caps);
        if excess.iter().all(|&e| e <= 1.0) {
            return Ok((ticks, scales));
        }
        // With a jerk limit a tick is also too fast where the window reaches into a faster
        // neighbour: the neighbours get the step's cap, and the step's own cap is only
        // tightened where its neighbours already had it.
        let last = caps.len().saturating_sub(1);
        let intervals = &ticks.intervals;
        let window = |k: usize, reach: usize| {
            (k.saturating_sub(reach)..(k + reach + 2).min(intervals.len()))
                .map(move |tick| intervals[tick].min(last))
        };
        let scaled = |i: usize, scales: &[f64]| CartesianCaps {
            linear: caps[i].linear.map(|v| v * scales[i]),
            angular: caps[i].angular.map(|w| w * scales[i]),
        };
        let mut spreading = vec![false; caps.len()];
        if let Some(reach) = reach {
            for &(k, i) in &fast {
                let cap = scaled(i, &scales);
                spreading[i] |= window(k, reach).any(|step| {
                    let now = tighter(&scaled(step, &scales), &spread[step]);
                    tighter(&now, &cap) != now
                });
            }
        }
        for (i, &e) in excess.iter().enumerate() {
            if e > 1.0 && !spreading[i] {
                // The excess is not proportional to the scale (it comes from the spline between
                // grid points, partly in phases that no cap binds), so over-correct to converge
                // in few rounds; only the steps that were too fast pay for it.
                scales[i] /= e * e * (1.0 + 1e-3);
            }
        }
        if let Some(reach) = reach {
            for &(k, i) in &fast {
                let cap = scaled(i, &scales);
                for step in window(k, reach).filter(|&step| step != i) {
                    spread[step] = tighter(&spread[step], &cap);
                }
            }
        }
    }
    Err(PlanError::Timing(format!(
        "the Cartesian speed caps still do not hold after {CAP_ITERATIONS} tightenings"
    )))
}

/// Per path step, the largest ratio of a tick's speed (by finite differences of the ticks' TCP
/// poses) to the step's own caps, 1 where no cap is exceeded; and every tick step `k` (from tick
/// `k` to tick `k + 1`) that exceeds the caps of a path step `i`, as `(k, i)`.
fn excess(ticks: &Ticks, caps: &[CartesianCaps]) -> (Vec<f64>, Vec<(usize, usize)>) {
    let last = caps.len().saturating_sub(1);
    let mut excess = vec![1.0_f64; caps.len()];
    let mut fast = Vec::new();
    for (k, pair) in ticks.samples.windows(2).enumerate() {
        let dt = pair[1].t - pair[0].t;
        if dt <= 0.0 {
            continue;
        }
        let (a, b) = (&pair[0].tcp, &pair[1].tcp);
        let v = (b.translation.vector - a.translation.vector).norm() / dt;
        let w = urkin_kinematics::pose_distance(a, b).1 / dt;
        // A tick step that leaves a capped step for an uncapped one (a LIN into a PTP) is
        // still partly on the capped one, so the caps of every step it touches hold on it.
        let from = ticks.intervals[k].min(last);
        let to = ticks.intervals[k + 1].min(last);
        for step in from.min(to)..=from.max(to) {
            let cap = &caps[step];
            for (speed, limit) in [(v, cap.linear), (w, cap.angular)] {
                if let Some(limit) = limit {
                    excess[step] = excess[step].max(speed / limit);
                    if speed > limit {
                        fast.push((k, step));
                    }
                }
            }
        }
    }
    (excess, fast)
}

/// The tighter of two sets of caps, per cap.
pub(super) fn tighter(a: &CartesianCaps, b: &CartesianCaps) -> CartesianCaps {
    let min = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, y) => x.or(y),
    };
    CartesianCaps {
        linear: min(a.linear, b.linear),
        angular: min(a.angular, b.angular),
    }
}
