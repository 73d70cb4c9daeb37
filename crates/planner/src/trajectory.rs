//! The planner's output: a timed joint trajectory sampled at the controller rate.

use nalgebra::Isometry3;
use urkin_kinematics::Joints;

/// One controller-period sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedSample {
    /// Time since the start (s).
    pub t: f64,
    /// Joint positions (rad), continuous windings.
    pub q: Joints,
    /// Joint velocities (rad/s).
    pub qd: Joints,
    /// Joint accelerations (rad/s^2).
    pub qdd: Joints,
    /// TCP pose in the world frame, FK of `q`.
    pub tcp: Isometry3<f64>,
    /// The IK slot (branch) of the path sample this one is interpolated from.
    pub slot: usize,
}

/// A timed trajectory: samples at a fixed controller period, starting and ending at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The controller period (s), e.g. 0.002 for e-Series.
    pub period: f64,
    /// Samples at `t = 0, period, 2 period, ...`; the last one is at the end time.
    pub samples: Vec<TimedSample>,
}

impl Trajectory {
    /// The duration (s).
    pub fn duration(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.t)
    }
}

/// The jerk of every joint by finite differences of the positions of `samples`, `period`
/// apart, as an independent checker measures it: the third difference of every four
/// consecutive positions over `period^3`, `(q[k+1] - 3 q[k] + 3 q[k-1] - q[k-2]) / period^3`,
/// with the arm held at rest on the first sample before it and on the last after it (as it is
/// before and after a replay). Value `k` (for `k = 0 ..= n`, `n + 1 = samples.len()`, so
/// `n + 2` values) spans samples `k - 2 ..= k + 1` and belongs to time `(k - 1/2) period`;
/// every other window of four is at rest. Empty for no samples.
pub fn finite_difference_jerk(samples: &[TimedSample], period: f64) -> Vec<Joints> {
    jerk_values(samples, period).collect()
}

/// The values of [`finite_difference_jerk`], one at a time.
fn jerk_values(samples: &[TimedSample], period: f64) -> impl Iterator<Item = Joints> + '_ {
    let last = samples.len() as isize - 1;
    let values = if samples.is_empty() {
        0..0
    } else {
        0..last + 2
    };
    let at = move |i: isize| samples[i.clamp(0, last) as usize].q;
    let scale = 1.0 / (period * period * period);
    values.map(move |k| {
        let (a, b, c, d) = (at(k + 1), at(k), at(k - 1), at(k - 2));
        std::array::from_fn(|j| (a[j] - 3.0 * b[j] + 3.0 * c[j] - d[j]) * scale)
    })
}

impl Trajectory {
    /// [`finite_difference_jerk`] of the samples at the trajectory's period.
    pub fn jerk(&self) -> Vec<Joints> {
        finite_difference_jerk(&self.samples, self.period)
    }

    /// The largest finite-difference jerk of each joint ([`Self::jerk`]) in rad/s^3.
    pub fn peak_jerk(&self) -> Joints {
        jerk_values(&self.samples, self.period).fold([0.0; 6], |peak, j| {
            std::array::from_fn(|i| f64::max(peak[i], j[i].abs()))
        })
    }
}
