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
