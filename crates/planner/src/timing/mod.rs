//! Time-optimal parameterisation of a joint path under joint velocity and acceleration limits and
//! Cartesian speed caps, and resampling at the controller rate.
//!
//! [`parameterize`] turns a [`TimingProblem`] into a [`TimedPath`]; [`TimedPath::resample`]
//! produces controller ticks with `t, q, qd, qdd`, starting and ending at rest. The steps, one
//! file each:
//!
//! 1. `spline` — the path `q(s)`: a piecewise cubic per joint through the samples, with `s` the
//!    cumulative joint-space chord length (rad); C1 everywhere, C2 along smooth stretches where
//!    every joint moves monotonically, only C1 at kinks (chords turning by more than 0.25 rad,
//!    e.g. a corner between two Cartesian moves, where a C2 spline would ring) and where a
//!    joint's tangent is limited so that no segment leaves the range of the two samples it
//!    joins, per joint (zero at a joint's turning point): so the path stays within the joint
//!    limits wherever its samples do. Consecutive samples within [`MERGE_TOLERANCE`] of each
//!    other are one knot, so repeated samples are zero-length intervals that take no time.
//! 2. `grid` — a grid in `s` containing every knot, each segment cut into at least two pieces,
//!    about 2000 intervals over the path.
//! 3. `profile` — TOPP-RA style backward (controllability) and forward (greedy) passes on
//!    `x = sdot^2`, linear in `s` on each grid interval (constant `sddot`), from rest to rest.
//!    Joint accelerations are constrained at both ends of every grid interval; joint velocities
//!    and Cartesian caps at every grid point. This is the time-optimal profile of the
//!    discretised problem, solved exactly in O(grid) without an LP solver.
//! 4. `verify` — the exact maxima of joint velocity and acceleration *between* grid points (the
//!    acceleration is a quadratic in `s` on a grid interval, the velocity peaks where it
//!    vanishes), and the certificate: the tightest constraint at every grid point.
//!    `refine` repeats 3–4, splitting intervals where the grid is too coarse and scaling a
//!    limit down by the small excess elsewhere; a uniform time scaling is the final backstop.
//!    The accepted profile keeps every joint velocity, joint acceleration and TCP chord speed at
//!    or below [`ACCEPTED_RATIO`] of its limit *at every instant*.
//! 5. `resample` — exact evaluation of the profile at `k * period`.
//! 6. `smooth` — with a jerk limit ([`TimingProblem::max_jerk`]), the motion of 1–5 averaged
//!    over a sliding window of `T = max_j 2 a_j / J_j` seconds, which bounds every joint's jerk
//!    by its limit at every instant and keeps every bound 1–5 give; the motion takes `T`
//!    longer (see that module).
//!
//! Why the limits hold on the exported samples: the trajectory is C1 in time with bounded
//! `qdd`, so a first difference `(q[k+1] - q[k]) / dt` is the mean of `qd` over the tick
//! interval and a central second difference `(q[k+1] - 2 q[k] + q[k-1]) / dt^2` is a weighted
//! mean of `qdd` over two tick intervals; both are bounded by the continuous-time maxima, which
//! step 4 bounds. The gap between [`ACCEPTED_RATIO`] and 1 absorbs floating-point noise.
//!
//! Cartesian caps apply to the TCP *chord* speed: between two samples the TCP is taken to move
//! along the straight line (and the single-axis rotation) between their poses at a rate
//! proportional to `s`. This is what can be checked without forward kinematics; the FK speed
//! between samples differs from it by the chord error of the sampling. Where neighbouring chord
//! rates differ the cap is blended continuously between samples, never above either (see
//! `grid::cap_bounds`), which avoids braking at every sample.

mod error;
mod grid;
mod profile;
mod refine;
mod resample;
mod smooth;
mod spline;
mod verify;

#[cfg(test)]
mod tests;

pub use error::TimingError;
pub use smooth::jerk_window;

use nalgebra::Isometry3;
use urkin_kinematics::Joints;

use grid::{Grid, SegmentCaps};
use profile::Profile;
use spline::JointSpline;

/// Optional Cartesian speed caps on one interval of the path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CartesianCaps {
    /// Largest TCP speed (m/s).
    pub linear: Option<f64>,
    /// Largest TCP angular speed (rad/s).
    pub angular: Option<f64>,
}

/// What to time: a continuous joint path through samples, with limits.
#[derive(Debug, Clone, Copy)]
pub struct TimingProblem<'a> {
    /// Joint positions at the path samples (continuous windings, no jumps); at least two.
    pub q: &'a [Joints],
    /// TCP pose in the world frame at each sample (same length as `q`), for the caps.
    pub tcp: &'a [Isometry3<f64>],
    /// Caps on each interval `i` between samples `i` and `i + 1` (length `q.len() - 1`).
    pub caps: &'a [CartesianCaps],
    /// Joint speed limits (rad/s).
    pub max_velocity: [f64; 6],
    /// Joint acceleration limits (rad/s^2).
    pub max_acceleration: [f64; 6],
    /// Joint jerk limits (rad/s^3); `None` for the acceleration-limited optimum.
    pub max_jerk: Option<[f64; 6]>,
}

/// Consecutive joint samples within this Euclidean distance (rad) of the current knot are
/// treated as repeats of it. Exact repeats are common (a Cartesian path that dwells); IK noise
/// at 1e-15 would otherwise become a knot with a huge spline curvature and force a near-stop.
pub const MERGE_TOLERANCE: f64 = 1e-10;

/// Largest ratio to a limit the accepted profile may reach anywhere in continuous time. The gap
/// to 1 is far larger than the floating-point noise of finite differences at a 2 ms period.
pub const ACCEPTED_RATIO: f64 = 1.0 - 1e-7;

/// Which limit a [`ActiveConstraint`] refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    /// `|qd_j| <= max_velocity[j]` for joint `j`.
    JointVelocity(usize),
    /// `|qdd_j| <= max_acceleration[j]` for joint `j` (either side of the grid point).
    JointAcceleration(usize),
    /// The TCP chord speed cap of an adjacent interval.
    TcpLinearSpeed,
    /// The TCP chord angular speed cap of an adjacent interval.
    TcpAngularSpeed,
}

/// The tightest constraint at one grid point of the profile: the optimality certificate.
///
/// A time-optimal profile has at least one constraint at its limit at every point (otherwise it
/// could go faster there). Ratios are to the limits as given, so 0.99 means within 1 %. Joint
/// accelerations count on either side of the point (`sddot` is constant per grid interval and
/// may switch at the point). A Cartesian cap's ratio is to the cap as enforced, the chord-rate
/// bound blended between samples, which equals the chord cap wherever neighbouring samples have
/// the same chord rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveConstraint {
    /// Path parameter of the grid point (rad of joint-space chord length).
    pub s: f64,
    /// Time at the grid point (s).
    pub t: f64,
    /// The tightest constraint.
    pub kind: ConstraintKind,
    /// Its value divided by its limit.
    pub ratio: f64,
}

/// Peak usage of each limit over the whole motion, in continuous time, as a fraction of the
/// limit (computed exactly between grid points, not sampled).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeakUsage {
    /// Largest `|qd_j| / max_velocity[j]`.
    pub velocity: [f64; 6],
    /// Largest `|qdd_j| / max_acceleration[j]`.
    pub acceleration: [f64; 6],
    /// Largest TCP chord speed over its cap, on capped intervals; `None` if none is capped.
    pub tcp_linear: Option<f64>,
    /// Largest TCP chord angular speed over its cap, on capped intervals; `None` if none.
    pub tcp_angular: Option<f64>,
}

/// One grid point of the speed profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Path parameter (rad of joint-space chord length).
    pub s: f64,
    /// Time (s).
    pub t: f64,
    /// Path speed `ds/dt`.
    pub sdot: f64,
    /// Path acceleration on the interval leaving this point (0 at the end).
    pub sddot: f64,
}

/// One controller tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResampledState {
    /// Time since the start (s).
    pub t: f64,
    /// Path parameter (rad of joint-space chord length), see
    /// [`TimedPath::path_parameter_at_samples`].
    pub s: f64,
    /// Joint positions (rad).
    pub q: Joints,
    /// Joint velocities (rad/s).
    pub qd: Joints,
    /// Joint accelerations (rad/s^2); on the interval after the tick where the profile switches.
    pub qdd: Joints,
    /// Index `i` of the input interval (between samples `i` and `i + 1`) the tick lies in, so the
    /// caller can attach per-sample labels such as the IK branch.
    pub interval: usize,
}

/// The profile and everything needed to evaluate it; absent for a zero-length path.
#[derive(Debug, Clone)]
pub(crate) struct Motion {
    pub(crate) spline: JointSpline,
    pub(crate) grid: Grid,
    pub(crate) profile: Profile,
    /// Time at each grid point.
    pub(crate) t: Vec<f64>,
    pub(crate) check: verify::Check,
    /// Input interval each spline segment belongs to.
    pub(crate) segment_interval: Vec<usize>,
    /// Grid point of each knot.
    pub(crate) knot_point: Vec<usize>,
    pub(crate) q_last: Joints,
    pub(crate) last_interval: usize,
    /// The averaging window of a jerk limit.
    pub(crate) smooth: Option<smooth::Smoothing>,
}

/// A time-optimal timing of a joint path: the spline, the speed profile over it and its
/// certificate, and with a jerk limit the window the motion is averaged over. Evaluate it with
/// [`TimedPath::resample`] or [`TimedPath::state_at`].
#[derive(Debug, Clone)]
pub struct TimedPath {
    motion: Option<Motion>,
    q_first: Joints,
    /// Knot of each input sample.
    sample_knot: Vec<usize>,
    /// `s` of each knot.
    knot_s: Vec<f64>,
}

impl TimedPath {
    /// Duration of the motion (s), from rest to rest; 0 for a zero-length path.
    pub fn duration(&self) -> f64 {
        self.motion.as_ref().map_or(0.0, Motion::total_duration)
    }

    /// The averaging window of the jerk limit (s): how much longer than the
    /// acceleration-limited optimum the motion takes; 0 without a jerk limit.
    pub fn jerk_window(&self) -> f64 {
        self.motion
            .as_ref()
            .and_then(|m| m.smooth.as_ref())
            .map_or(0.0, |s| s.window)
    }

    /// Time at which the motion passes each input sample (repeated samples share a time). With
    /// a jerk limit, the time at which the sample is the middle of the averaging window (the
    /// averaged motion passes near it, not through it, where the path bends).
    pub fn time_at_samples(&self) -> Vec<f64> {
        let half = 0.5 * self.jerk_window();
        match &self.motion {
            None => vec![0.0; self.sample_knot.len()],
            Some(m) => self
                .sample_knot
                .iter()
                .map(|&k| m.t[m.knot_point[k]] + half)
                .collect(),
        }
    }

    /// Path parameter `s` of each input sample (cumulative joint-space chord length, rad).
    pub fn path_parameter_at_samples(&self) -> Vec<f64> {
        self.sample_knot.iter().map(|&k| self.knot_s[k]).collect()
    }

    /// Total path length in `s` (rad).
    pub fn path_length(&self) -> f64 {
        self.knot_s.last().copied().unwrap_or(0.0)
    }

    /// The state at time `t`. Before 0 it is the start (at rest), after [`Self::duration`] the
    /// arm rests on the last sample.
    pub fn state_at(&self, t: f64) -> ResampledState {
        match &self.motion {
            Some(m) => m.exported_at(t),
            None => self.rest(t),
        }
    }

    /// Samples at the controller rate: at `t = k * period` for `k = 0 ..= K` with
    /// `K = ceil(duration / period)`.
    ///
    /// The first sample is the first path sample at rest. The last sample is at `K * period`,
    /// at rest on the last path sample exactly: if the duration is not a whole number of periods
    /// the arm holds there for the remainder (less than one period), so every tick is exactly
    /// one period apart and finite differences need no special case. A zero-length path gives a
    /// single sample.
    pub fn resample(&self, period: f64) -> Result<Vec<ResampledState>, TimingError> {
        self.resample_with(period, Ok)
    }

    /// [`TimedPath::resample`] with each state turned into a `T` as it is computed, so that a
    /// long trajectory is held once, in the caller's form. Stops at the first error of `each`.
    pub fn resample_with<T, E: From<TimingError>>(
        &self,
        period: f64,
        mut each: impl FnMut(ResampledState) -> Result<T, E>,
    ) -> Result<Vec<T>, E> {
        if !(period.is_finite() && period > 0.0) {
            return Err(TimingError::InvalidPeriod { period }.into());
        }
        match &self.motion {
            Some(m) => m.resample(period, each),
            None => Ok(vec![each(self.rest(0.0))?]),
        }
    }

    /// The optimality certificate: the tightest constraint and its ratio at every grid point of
    /// the acceleration-limited profile (before any averaging for a jerk limit), both ends included (there the arm is at rest and the acceleration binds).
    /// The repair loop refines the grid until every ratio is at least 0.995 for all but
    /// pathological inputs (rounds and grid growth are bounded; the limits hold regardless).
    /// Empty for a zero-length path.
    pub fn active_constraints(&self) -> Vec<ActiveConstraint> {
        let Some(m) = &self.motion else {
            return Vec::new();
        };
        m.check
            .points
            .iter()
            .enumerate()
            .map(|(i, &(kind, ratio))| ActiveConstraint {
                s: m.grid.s[i],
                t: m.t[i],
                kind,
                ratio,
            })
            .collect()
    }

    /// Peak usage of every limit over the acceleration-limited motion (fractions of the limits,
    /// continuous time); the averaging for a jerk limit does not raise any of them.
    pub fn peak_usage(&self) -> PeakUsage {
        self.motion
            .as_ref()
            .map_or_else(PeakUsage::default, |m| m.check.peak)
    }

    /// The acceleration-limited speed profile at its grid points.
    pub fn profile(&self) -> Vec<ProfilePoint> {
        let Some(m) = &self.motion else {
            return vec![ProfilePoint {
                s: 0.0,
                t: 0.0,
                sdot: 0.0,
                sddot: 0.0,
            }];
        };
        (0..m.t.len())
            .map(|i| ProfilePoint {
                s: m.grid.s[i],
                t: m.t[i],
                sdot: m.profile.x[i].sqrt(),
                sddot: m.profile.u.get(i).copied().unwrap_or(0.0),
            })
            .collect()
    }

    fn rest(&self, t: f64) -> ResampledState {
        ResampledState {
            t,
            s: 0.0,
            q: self.q_first,
            qd: [0.0; 6],
            qdd: [0.0; 6],
            interval: 0,
        }
    }
}

fn validate(p: &TimingProblem<'_>) -> Result<(), TimingError> {
    let n = p.q.len();
    if n < 2 {
        return Err(TimingError::TooFewSamples { got: n });
    }
    if p.tcp.len() != n {
        return Err(TimingError::LengthMismatch {
            what: "tcp",
            expected: n,
            got: p.tcp.len(),
        });
    }
    if p.caps.len() != n - 1 {
        return Err(TimingError::LengthMismatch {
            what: "caps",
            expected: n - 1,
            got: p.caps.len(),
        });
    }
    for (what, limits) in [
        ("max_velocity", &p.max_velocity),
        ("max_acceleration", &p.max_acceleration),
    ]
    .into_iter()
    .chain(p.max_jerk.as_ref().map(|j| ("max_jerk", j)))
    {
        for (index, &value) in limits.iter().enumerate() {
            if !value.is_finite() {
                return Err(TimingError::NonFinite { what, index });
            }
            if value <= 0.0 {
                return Err(TimingError::NonPositive { what, index, value });
            }
        }
    }
    if let Some(index) = p.q.iter().position(|q| !q.iter().all(|v| v.is_finite())) {
        return Err(TimingError::NonFinite {
            what: "joint sample",
            index,
        });
    }
    if let Some(index) = p.tcp.iter().position(|x| {
        !(x.translation.vector.iter().all(|v| v.is_finite())
            && x.rotation.coords.iter().all(|v| v.is_finite()))
    }) {
        return Err(TimingError::NonFinite {
            what: "tcp pose",
            index,
        });
    }
    for (index, c) in p.caps.iter().enumerate() {
        for (what, cap) in [("linear cap", c.linear), ("angular cap", c.angular)] {
            if let Some(value) = cap {
                if !value.is_finite() {
                    return Err(TimingError::NonFinite { what, index });
                }
                if value <= 0.0 {
                    return Err(TimingError::NonPositive { what, index, value });
                }
            }
        }
    }
    Ok(())
}

fn distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Rotation angle between two poses, robust for small angles (unlike `acos` of the scalar part).
fn rotation_angle(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    let rel = a.rotation.inverse() * b.rotation;
    2.0 * rel
        .quaternion()
        .imag()
        .norm()
        .atan2(rel.quaternion().w.abs())
}

/// Time-parameterises the path: the time-optimal motion from rest to rest along the spline
/// through the samples that keeps every joint velocity and acceleration and every Cartesian cap
/// within its limit at every instant; with a jerk limit, that motion averaged over a window that
/// keeps every joint's jerk within its limit too. See the [module documentation](self) for the
/// method.
pub fn parameterize(problem: &TimingProblem<'_>) -> Result<TimedPath, TimingError> {
    validate(problem)?;
    let q = problem.q;

    // Knots: the first sample of every run of repeats, except that the last run is represented
    // by the last sample so the motion ends on it exactly.
    let mut knot_sample = vec![0usize];
    let mut sample_knot = Vec::with_capacity(q.len());
    for (i, qi) in q.iter().enumerate() {
        let k = knot_sample.len() - 1;
        if distance(qi, &q[knot_sample[k]]) > MERGE_TOLERANCE {
            knot_sample.push(i);
        }
        sample_knot.push(knot_sample.len() - 1);
    }
    let knots = knot_sample.len();
    let last_sample = q.len() - 1;
    if knots > 1 {
        knot_sample[knots - 1] = last_sample;
    }
    let knot_q: Vec<Joints> = knot_sample.iter().map(|&i| q[i]).collect();
    let mut knot_s = vec![0.0; knots];
    for k in 1..knots {
        knot_s[k] = knot_s[k - 1] + distance(&knot_q[k - 1], &knot_q[k]);
    }
    if knots == 1 {
        return Ok(TimedPath {
            motion: None,
            q_first: q[0],
            sample_knot,
            knot_s,
        });
    }

    // Run boundaries: segment k moves from the last sample of run k to the first of run k + 1.
    let run_start: Vec<usize> = (0..knots)
        .map(|k| sample_knot.partition_point(|&x| x < k))
        .collect();
    let segment_interval: Vec<usize> = (0..knots - 1).map(|k| run_start[k + 1] - 1).collect();
    let caps: Vec<SegmentCaps> = (0..knots - 1)
        .map(|k| {
            let (a, b) = (knot_sample[k], knot_sample[k + 1]);
            let h = knot_s[k + 1] - knot_s[k];
            let (ta, tb) = (&problem.tcp[a], &problem.tcp[b]);
            let span = &problem.caps[run_start[k]..run_start[k + 1]];
            let tightest =
                |f: fn(&CartesianCaps) -> Option<f64>| span.iter().filter_map(f).reduce(f64::min);
            SegmentCaps {
                lin_rate: (tb.translation.vector - ta.translation.vector).norm() / h,
                ang_rate: rotation_angle(ta, tb) / h,
                lin_cap: tightest(|c| c.linear),
                ang_cap: tightest(|c| c.angular),
            }
        })
        .collect();

    let spline = JointSpline::new(knot_s.clone(), knot_q);
    let (vmax, amax) = (&problem.max_velocity, &problem.max_acceleration);

    let refine::Solution {
        grid,
        profile,
        check,
    } = refine::solve(&spline, &caps, vmax, amax);

    let t = profile::times(&grid, &profile.x).map_err(|i| TimingError::Stalled { s: grid.s[i] })?;
    let mut knot_point = Vec::with_capacity(knots);
    knot_point.push(0);
    for (i, p) in grid.pieces.iter().enumerate() {
        if p.tb == spline.segment_length(p.seg) {
            knot_point.push(i + 1);
        }
    }
    let mut motion = Motion {
        spline,
        grid,
        profile,
        t,
        check,
        segment_interval,
        knot_point,
        q_last: q[last_sample],
        last_interval: last_sample - 1,
        smooth: None,
    };
    if let Some(jerk) = &problem.max_jerk {
        let window = jerk_window(amax, jerk);
        motion.smooth = Some(smooth::Smoothing::new(&motion, window));
    }
    Ok(TimedPath {
        motion: Some(motion),
        q_first: q[0],
        sample_knot,
        knot_s,
    })
}
