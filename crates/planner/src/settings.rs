//! Plan settings and their documented defaults.

use urkin_kinematics::{Joints, RobotModel};

use crate::path::{PathFileSettings, Strategy};

/// Nominal TCP speeds (m/s, rad/s) that turn the sampling into the default jump limit when a
/// segment has no caps: a step needing more joint motion than `max joint speed x step / nominal
/// speed` cannot be played at that speed.
pub const NOMINAL_LINEAR_SPEED: f64 = 0.25;
/// See [`NOMINAL_LINEAR_SPEED`].
pub const NOMINAL_ANGULAR_SPEED: f64 = 1.0;

/// How a plan is made.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlanSettings {
    /// IK selection strategy.
    pub strategy: Strategy,
    /// Largest TCP translation between path samples (m).
    pub max_linear_step: f64,
    /// Largest TCP rotation (and, on PTP segments, joint change) between path samples (rad).
    pub max_angular_step: f64,
    /// Controller period of the output (s).
    pub controller_period: f64,
    /// Joint acceleration limits (rad/s^2).
    pub max_acceleration: Joints,
    /// Per-joint change between consecutive samples beyond which a step is a jump candidate
    /// (rad); `None` derives it per segment from the speed limits and the sampling.
    pub jump_limit: Option<Joints>,
    /// How far the TCP at the joint-space mid-point of a step may leave the path (m).
    pub midpoint_tolerance: f64,
    /// Joint weights of the travel cost.
    pub weights: Joints,
    /// Plan despite jumps (they are then reported, not refused).
    pub allow_jumps: bool,
}

/// Whether a model is a CB3 arm (125 Hz controller) rather than e-Series, UR20 or UR30 (500 Hz).
pub fn is_cb3(model: &RobotModel) -> bool {
    matches!(model.name(), "ur3" | "ur5" | "ur10" | "ur5-paper")
}

/// Default joint accelerations: each joint reaches its speed limit in 0.5 s (2 x the speed limit
/// per second). Universal Robots publishes no joint acceleration limits; this is conservative
/// against the pendant's range and keeps UR20/UR30 base joints gentle.
pub fn default_acceleration(model: &RobotModel) -> Joints {
    model.limits().max_velocity.map(|v| 2.0 * v)
}

impl PlanSettings {
    /// Defaults for a model: optimal strategy, 5 mm / 0.02 rad sampling, the model's controller
    /// rate, [`default_acceleration`], derived jump limits, 0.5 mm mid-point tolerance.
    pub fn defaults_for(model: &RobotModel) -> PlanSettings {
        PlanSettings {
            strategy: Strategy::Optimal,
            max_linear_step: 0.005,
            max_angular_step: 0.02,
            controller_period: if is_cb3(model) { 0.008 } else { 0.002 },
            max_acceleration: default_acceleration(model),
            jump_limit: None,
            midpoint_tolerance: 5e-4,
            weights: [1.0; 6],
            allow_jumps: false,
        }
    }

    /// The defaults with a path file's settings applied.
    pub fn from_file(model: &RobotModel, file: &PathFileSettings) -> PlanSettings {
        let mut s = Self::defaults_for(model);
        if let Some(v) = file.strategy {
            s.strategy = v;
        }
        if let Some(v) = file.max_linear_step {
            s.max_linear_step = v;
        }
        if let Some(v) = file.max_angular_step {
            s.max_angular_step = v;
        }
        if let Some(rate) = file.controller_rate {
            s.controller_period = 1.0 / rate;
        }
        if let Some(v) = file.max_acceleration {
            s.max_acceleration = v;
        }
        s.jump_limit = file.jump_limit.or(s.jump_limit);
        if let Some(v) = file.midpoint_tolerance {
            s.midpoint_tolerance = v;
        }
        s
    }
}
