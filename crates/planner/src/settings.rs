//! Plan settings and their documented defaults.

use urkin_kinematics::{DhParameters, Joints, RobotModel, SolverSettings};
use urkin_kinematics::{PRESETS, PresetSpec};

use crate::path::{PathFileSettings, Strategy};

/// Nominal TCP speeds (m/s, rad/s) that turn the sampling into the default jump limit when a
/// segment has no caps: a step needing more joint motion than `max joint speed x step / nominal
/// speed` cannot be played at that speed.
pub const NOMINAL_LINEAR_SPEED: f64 = 0.25;
/// See [`NOMINAL_LINEAR_SPEED`].
pub const NOMINAL_ANGULAR_SPEED: f64 = 1.0;

/// Default of [`PlanSettings::orientation_tolerance`] (rad, 0.29 degrees): the default
/// 0.5 mm position tolerance seen at the end of a 0.1 m tool. Unbounded, the exported samples of
/// 428 plans of seeded random paths turned up to 4.7 mrad from the commanded orientations next to
/// corners (median 0.29 mrad).
pub const DEFAULT_ORIENTATION_TOLERANCE: f64 = 5e-3;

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
    /// Joint jerk limits (rad/s^3), kept at every exported sample by finite differences;
    /// `None` (`max_jerk = "none"` in a path file) for the acceleration-limited optimum.
    pub max_jerk: Option<Joints>,
    /// Per-joint change between consecutive samples beyond which a step is a jump candidate
    /// (rad); `None` derives it per segment from the speed limits and the sampling.
    pub jump_limit: Option<Joints>,
    /// How far the TCP at the joint-space mid-point of a step, and every exported TCP on a
    /// Cartesian segment, may leave the path (m).
    pub midpoint_tolerance: f64,
    /// How far every exported TCP orientation on a Cartesian segment may turn from the commanded
    /// orientations of its path step's poses within `midpoint_tolerance` of it (rad). Where the
    /// tool turns fast, the orientation at a given position may therefore differ from the
    /// commanded one there by this plus the turn over `midpoint_tolerance` of travel (about
    /// 0.05 rad on a move turning 1.26 rad over 13 mm).
    pub orientation_tolerance: f64,
    /// Joint weights of the travel cost: of Algorithm 1's choice, the optimal search and the
    /// reported travel.
    pub weights: Joints,
    /// Validity thresholds and angle policy of every IK solve (continuous windings: the planner
    /// places every solution at the windings nearest the previous sample). Not part of the
    /// serialised settings.
    #[serde(skip)]
    pub solver: SolverSettings,
    /// Plan despite jumps (they are then reported, not refused).
    pub allow_jumps: bool,
}

/// The presets that are CB3 arms (125 Hz controller); every other preset is e-Series, UR20, UR30
/// (500 Hz), Techman or AUBO (given 500 Hz too). `ur5-paper` is the paper's UR5, a CB3 arm.
pub const CB3_PRESETS: [&str; 4] = ["ur3", "ur5", "ur10", "ur5-paper"];

/// How far (m) each DH length of a model may lie from a preset's for the model to count as that
/// preset's arm when choosing the controller rate. A calibrated or hand-measured table moves a
/// length by a millimetre or so; each CB3 table differs from every e-Series, UR20 and UR30 table
/// by at least 18.7 mm in some length (d4 of the UR3 against the UR3e), so a length within 5 mm
/// of a preset's cannot be as close to another generation's.
pub const SAME_ARM_TOLERANCE: f64 = 5e-3;

/// The largest difference of one DH length between two tables. `a2` and `a3` are compared by
/// magnitude: the paper's table and Universal Robots' describe the same arm with opposite signs.
pub fn dh_distance(a: &DhParameters, b: &DhParameters) -> f64 {
    [
        (a.d1, b.d1),
        (a.a2.abs(), b.a2.abs()),
        (a.a3.abs(), b.a3.abs()),
        (a.d4, b.d4),
        (a.d5, b.d5),
        (a.d6, b.d6),
    ]
    .into_iter()
    .map(|(x, y)| (x - y).abs())
    .fold(0.0, f64::max)
}

/// The preset whose DH lengths are nearest a model's, if every length lies within
/// [`SAME_ARM_TOLERANCE`] of it: the arm the model describes, whatever its name.
pub fn same_arm_preset(model: &RobotModel) -> Option<&'static PresetSpec> {
    PRESETS
        .iter()
        .map(|p| (p, dh_distance(&p.dh, model.dh())))
        .filter(|(_, d)| *d <= SAME_ARM_TOLERANCE)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| p)
}

/// Whether a model is a CB3 arm (125 Hz controller) rather than e-Series, UR20, UR30, Techman or
/// AUBO (500 Hz).
///
/// Decided by the model's geometry, not its name: a model file names its model freely (a file
/// `ur5.toml` may hold an e-Series arm, and `preset = "ur5"` in a file called `cell-3.toml`
/// gives a CB3 model named `cell-3`). So a model is CB3 when its DH lengths lie within
/// [`SAME_ARM_TOLERANCE`] of a CB3 preset's ([`same_arm_preset`]), which also takes a calibrated
/// CB3 table for what it is. A table near no preset (another make of arm) gets the 500 Hz
/// default; `controller_rate` in the path file or `--rate` sets the rate explicitly.
pub fn is_cb3(model: &RobotModel) -> bool {
    same_arm_preset(model).is_some_and(|p| CB3_PRESETS.contains(&p.name))
}

/// Default joint accelerations: each joint reaches its speed limit in 0.5 s (2 x the speed limit
/// per second). Universal Robots publishes no joint acceleration limits; this is conservative
/// against the pendant's range and keeps UR20/UR30 base joints gentle.
pub fn default_acceleration(model: &RobotModel) -> Joints {
    model.limits().max_velocity.map(|v| 2.0 * v)
}

/// Default jerk limit per unit of joint speed limit (1/s^2): [`default_jerk`].
pub const DEFAULT_JERK_PER_SPEED: f64 = 100.0;

/// Default joint jerk limits: [`DEFAULT_JERK_PER_SPEED`] x each joint's speed limit (314
/// rad/s^3 for each joint of a UR5e), so that with [`default_acceleration`] a joint's
/// acceleration ramps from 0 to its limit in 20 ms. Universal Robots publishes no jerk limits.
/// 20 ms is 10 cycles of an e-Series controller and 2.5 of a CB3 one, so a swing of the
/// acceleration is spread over many `servoj` steps instead of one, for 40 ms more per motion
/// (the averaging window); longer ramps round corners more (`docs/planning.md`).
pub fn default_jerk(model: &RobotModel) -> Joints {
    model
        .limits()
        .max_velocity
        .map(|v| DEFAULT_JERK_PER_SPEED * v)
}

impl PlanSettings {
    /// Defaults for a model: optimal strategy, 5 mm / 0.02 rad sampling, the model's controller
    /// rate, [`default_acceleration`], [`default_jerk`], derived jump limits, 0.5 mm mid-point tolerance,
    /// [`DEFAULT_ORIENTATION_TOLERANCE`], unit weights, the solver's default thresholds.
    pub fn defaults_for(model: &RobotModel) -> PlanSettings {
        PlanSettings {
            strategy: Strategy::Optimal,
            max_linear_step: 0.005,
            max_angular_step: 0.02,
            controller_period: if is_cb3(model) { 0.008 } else { 0.002 },
            max_acceleration: default_acceleration(model),
            max_jerk: Some(default_jerk(model)),
            jump_limit: None,
            midpoint_tolerance: 5e-4,
            orientation_tolerance: DEFAULT_ORIENTATION_TOLERANCE,
            weights: [1.0; 6],
            solver: SolverSettings::DEFAULT,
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
        if let Some(v) = file.max_jerk {
            s.max_jerk = v;
        }
        s.jump_limit = file.jump_limit.or(s.jump_limit);
        if let Some(v) = file.midpoint_tolerance {
            s.midpoint_tolerance = v;
        }
        if let Some(v) = file.orientation_tolerance {
            s.orientation_tolerance = v;
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// A preset's model with every DH length moved by `delta` (m).
    fn moved(preset: &PresetSpec, delta: [f64; 6]) -> RobotModel {
        let d = preset.dh;
        let dh = DhParameters {
            d1: d.d1 + delta[0],
            a2: d.a2 + delta[1],
            a3: d.a3 + delta[2],
            d4: d.d4 + delta[3],
            d5: d.d5 + delta[4],
            d6: d.d6 + delta[5],
        };
        let limits = *RobotModel::preset(preset.name).unwrap().limits();
        RobotModel::new("calibrated", dh, limits).unwrap()
    }

    #[test]
    fn arms_of_different_controllers_lie_far_apart() {
        // The tolerance separates the generations only if no CB3 table lies within twice it of
        // another generation's; the doc comment states the nearest pair.
        let mut nearest = f64::INFINITY;
        for a in PRESETS.iter().filter(|p| CB3_PRESETS.contains(&p.name)) {
            for b in PRESETS.iter().filter(|p| !CB3_PRESETS.contains(&p.name)) {
                nearest = nearest.min(dh_distance(&a.dh, &b.dh));
            }
        }
        assert!((nearest - 0.0187).abs() < 1e-9, "{nearest}");
        assert!(nearest > 2.0 * SAME_ARM_TOLERANCE);
    }

    proptest::proptest! {
        #[test]
        fn a_calibrated_table_gets_the_period_of_its_arm(
            index in 0..PRESETS.len(),
            delta in proptest::array::uniform6(-SAME_ARM_TOLERANCE..=SAME_ARM_TOLERANCE),
        ) {
            let preset = &PRESETS[index];
            let expected = if CB3_PRESETS.contains(&preset.name) { 0.008 } else { 0.002 };
            let model = moved(preset, delta);
            proptest::prop_assert_eq!(period(&model), expected, "{} {:?}", preset.name, delta);
        }

        #[test]
        fn a_cb3_table_with_one_length_well_off_gets_the_default_period(
            index in proptest::sample::select(
                PRESETS
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| CB3_PRESETS.contains(&p.name))
                    .map(|(i, _)| i)
                    .collect::<Vec<_>>(),
            ),
            joint in 0..6usize,
            offset in 0.0055..0.05f64,
            sign in proptest::bool::ANY,
        ) {
            // Not this arm, nor the other UR5 table (the CB3 UR5 and the paper's differ by at
            // most 0.25 mm), nor an e-Series one (each differs from every CB3 table in at least
            // two lengths): another make of arm, at the default rate.
            let mut delta = [0.0; 6];
            delta[joint] = if sign { offset } else { -offset };
            let model = moved(&PRESETS[index], delta);
            proptest::prop_assert!(same_arm_preset(&model).is_none());
            proptest::prop_assert_eq!(period(&model), 0.002);
        }
    }
}
