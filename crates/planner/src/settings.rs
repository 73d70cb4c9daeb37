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

/// The presets that are CB3 arms (125 Hz controller); every other preset is e-Series, UR20 or
/// UR30 (500 Hz). `ur5-paper` is the paper's UR5, a CB3 arm.
pub const CB3_PRESETS: [&str; 4] = ["ur3", "ur5", "ur10", "ur5-paper"];

/// Whether a model is a CB3 arm (125 Hz controller) rather than e-Series, UR20 or UR30 (500 Hz).
///
/// Decided by the model's geometry, not its name: a model file names its model freely (a file
/// `ur5.toml` may hold an e-Series arm, and `preset = "ur5"` in a file called `cell-3.toml`
/// gives a CB3 model named `cell-3`), but a model built from a preset keeps that preset's DH
/// lengths exactly, whatever limits, tool, base or name the file adds. So a model is CB3 when
/// its DH lengths equal those of a CB3 preset bit for bit. The CB3 and e-Series tables differ
/// in several lengths, so no e-Series arm matches. A hand-written `[dh]` table that differs from
/// the published CB3 table (a calibrated arm, say) is not recognised and gets the 500 Hz
/// default; `controller_rate` in the path file or `--rate` sets the rate explicitly.
pub fn is_cb3(model: &RobotModel) -> bool {
    urkin_kinematics::presets::PRESETS
        .iter()
        .any(|p| CB3_PRESETS.contains(&p.name) && p.dh == *model.dh())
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

#[cfg(test)]
mod tests {
    use super::*;
    use urkin_kinematics::presets::PRESETS;
    use urkin_model_files::parse_toml_model;

    /// The controller period a model gets by default (s).
    fn period(model: &RobotModel) -> f64 {
        PlanSettings::defaults_for(model).controller_period
    }

    #[test]
    fn every_preset_gets_its_controllers_period() {
        for p in PRESETS {
            let model = RobotModel::preset(p.name).unwrap();
            let expected = if CB3_PRESETS.contains(&p.name) {
                0.008
            } else {
                0.002
            };
            assert_eq!(period(&model), expected, "{}", p.name);
        }
    }

    #[test]
    fn a_model_file_gets_the_period_of_its_preset_not_of_its_name() {
        // preset = "ur5" (CB3) under another name, with its own limits and tool: 125 Hz.
        let cb3 = parse_toml_model(
            "name = \"cell-3\"\npreset = \"ur5\"\n[limits]\nlower = [-3.0, -3.0, -3.0, -3.0, \
             -3.0, -3.0]\nupper = [3.0, 3.0, 3.0, 3.0, 3.0, 3.0]\n[tool]\ntranslation = [0.0, \
             0.0, 0.1]\n",
            "fallback",
        )
        .unwrap();
        assert_eq!(cb3.name(), "cell-3");
        assert_eq!(period(&cb3), 0.008);
        // A file named after a CB3 preset that holds e-Series geometry: 500 Hz.
        let e_series = parse_toml_model("preset = \"ur5e\"\n", "ur5").unwrap();
        assert_eq!(e_series.name(), "ur5");
        assert_eq!(period(&e_series), 0.002);
        let ur10 = parse_toml_model("name = \"ur10\"\npreset = \"ur10e\"\n", "x").unwrap();
        assert_eq!(period(&ur10), 0.002);
        // The CB3 table written out as [dh] is the same arm.
        let written = parse_toml_model(
            "[dh]\nd1 = 0.1519\na2 = -0.24365\na3 = -0.21325\nd4 = 0.11235\nd5 = 0.08535\n\
             d6 = 0.0819\n",
            "my-ur3",
        )
        .unwrap();
        assert_eq!(period(&written), 0.008);
    }
}
