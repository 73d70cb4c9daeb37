//! How far a calibrated arm is from a nominal table: per joint, and at the TCP over a seeded
//! sample of the joint space (what `urkin calibration` prints).

use nalgebra::Vector3;

use crate::calibrated::JointChain;
use crate::error::{KinematicsError, Result};
use crate::fk::Joints;
use crate::model::RobotModel;
use crate::pose::pose_distance;
use crate::select::{WeightedDistance, least_motion};
use crate::settings::SolverSettings;

/// How one joint axis of the calibrated arm lies against the nominal one, both at zero angles.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AxisOffset {
    /// Angle between the two axes (rad).
    pub tilt_rad: f64,
    /// Distance (m) from the nominal joint frame's origin to the calibrated axis.
    pub shift_m: f64,
}

/// Median and largest value over the sample.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Median.
    pub median: f64,
    /// Largest value.
    pub max: f64,
}

impl Spread {
    fn of(mut values: Vec<f64>) -> Spread {
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let median = if n % 2 == 1 {
            values[n / 2]
        } else {
            0.5 * (values[n / 2 - 1] + values[n / 2])
        };
        Spread {
            median,
            max: values[n - 1],
        }
    }
}

/// A calibrated arm against a nominal table ([`compare_with_nominal`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CalibrationComparison {
    /// Joint axes 1 to 6.
    pub axes: [AxisOffset; 6],
    /// The flange at zero angles: distance (m) and rotation angle (rad) between the two.
    pub zero_pose_offset_m: f64,
    /// See [`Self::zero_pose_offset_m`].
    pub zero_pose_rotation_rad: f64,
    /// Configurations sampled.
    pub samples: usize,
    /// The seed of the sample.
    pub seed: u64,
    /// TCP of the nominal table against the calibrated arm's for the same joints (m).
    pub same_joints_position_m: Spread,
    /// The same, rotation angle (rad).
    pub same_joints_rotation_rad: Spread,
    /// How many sampled targets the nominal IK had a valid solution for.
    pub nominal_ik_solved: usize,
    /// The calibrated arm's TCP, sent the nominal IK's joints for a target it reached, against
    /// that target (m).
    pub nominal_ik_miss_position_m: Spread,
    /// The same, rotation angle (rad).
    pub nominal_ik_miss_rotation_rad: Spread,
    /// The same with the calibrated model's own IK (m), for contrast.
    pub calibrated_ik_miss_position_m: Spread,
    /// The same, rotation angle (rad).
    pub calibrated_ik_miss_rotation_rad: Spread,
}

/// Joint axes (direction, point) in the base frame at zero angles.
fn axes_at_zero(chain: &JointChain) -> [(Vector3<f64>, Vector3<f64>); 6] {
    let frames = chain.frames(&[0.0; 6]);
    std::array::from_fn(|i| (frames.axes[i] * chain.signs()[i], frames.points[i]))
}

fn axis_offset(
    nominal: (Vector3<f64>, Vector3<f64>),
    actual: (Vector3<f64>, Vector3<f64>),
) -> AxisOffset {
    let (u, p) = nominal;
    let (v, r) = actual;
    let tilt = u.cross(&v).norm().atan2(u.dot(&v));
    // Distance from p to the line through r along v.
    let shift = (p - r).cross(&v).norm() / v.norm();
    AxisOffset {
        tilt_rad: tilt,
        shift_m: shift,
    }
}

/// Compares `calibrated` with `nominal` over `samples` configurations drawn (seeded) inside the
/// calibrated model's limits and within +-pi: the same joints on both, and the nominal model's
/// IK (Algorithm 1 from the original joints) sent to the calibrated arm for a target the
/// calibrated arm reaches. The nominal model is given the calibrated model's base and tool.
pub fn compare_with_nominal(
    calibrated: &RobotModel,
    nominal: &RobotModel,
    samples: usize,
    seed: u64,
) -> Result<CalibrationComparison> {
    let Some(calibration) = calibrated.calibration() else {
        return Err(KinematicsError::InvalidSetting(format!(
            "{} is not a calibrated model (its kinematics is an exact UR-type table)",
            calibrated.name()
        )));
    };
    if samples == 0 {
        return Err(KinematicsError::InvalidSetting(
            "the sample needs at least one configuration".into(),
        ));
    }
    let nominal = nominal
        .nominal()
        .with_base(*calibrated.base())?
        .with_tool(*calibrated.tool())?;
    let nominal_chain = JointChain::of_dh(nominal.dh(), nominal.joint_map());
    let nominal_axes = axes_at_zero(&nominal_chain);
    let actual_axes = axes_at_zero(calibration.chain());
    let axes = std::array::from_fn(|i| axis_offset(nominal_axes[i], actual_axes[i]));
    let (zero_pose_offset_m, zero_pose_rotation_rad) = pose_distance(
        &nominal_chain.flange(&[0.0; 6]).to_isometry(),
        &calibration.chain().flange(&[0.0; 6]).to_isometry(),
    );

    let settings = SolverSettings::DEFAULT;
    let limits = calibrated.limits();
    let mut same = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    let mut miss = (Vec::new(), Vec::new());
    let mut exact = (Vec::new(), Vec::new());
    for u in super::uniform_configurations(seed).take(samples) {
        let q: Joints = std::array::from_fn(|j| {
            let (lo, hi) = (
                limits.lower[j].max(-std::f64::consts::PI),
                limits.upper[j].min(std::f64::consts::PI),
            );
            lo + (hi - lo) * u[j]
        });
        let target = calibrated.forward(&q)?;
        let (dp, dr) = pose_distance(&nominal.forward(&q)?, &target);
        same.0.push(dp);
        same.1.push(dr);
        let solutions = nominal.inverse(&target, &settings)?;
        if let Some(pick) =
            least_motion(&nominal, &solutions, &q, &settings, &WeightedDistance::UNIT)
        {
            let (dp, dr) = pose_distance(&calibrated.forward(&pick.joints)?, &target);
            miss.0.push(dp);
            miss.1.push(dr);
        }
        let solutions = calibrated.inverse(&target, &settings)?;
        if let Some(pick) = least_motion(
            calibrated,
            &solutions,
            &q,
            &settings,
            &WeightedDistance::UNIT,
        ) {
            let (dp, dr) = pose_distance(&calibrated.forward(&pick.joints)?, &target);
            exact.0.push(dp);
            exact.1.push(dr);
        }
    }
    let spread = |v: Vec<f64>| {
        if v.is_empty() {
            Spread {
                median: f64::NAN,
                max: f64::NAN,
            }
        } else {
            Spread::of(v)
        }
    };
    let nominal_ik_solved = miss.0.len();
    Ok(CalibrationComparison {
        axes,
        zero_pose_offset_m,
        zero_pose_rotation_rad,
        samples,
        seed,
        same_joints_position_m: spread(same.0),
        same_joints_rotation_rad: spread(same.1),
        nominal_ik_solved,
        nominal_ik_miss_position_m: spread(miss.0),
        nominal_ik_miss_rotation_rad: spread(miss.1),
        calibrated_ik_miss_position_m: spread(exact.0),
        calibrated_ik_miss_rotation_rad: spread(exact.1),
    })
}
