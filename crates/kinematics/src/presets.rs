//! Named robot presets.
//!
//! `ur5-paper` is the paper's Table 1 (given there in millimetres, stored here in metres, positive
//! `a2`, `a3`). The `ur` presets are Universal Robots' published DH tables (negative `a2`, `a3`,
//! so joint angles mean what the teach pendant shows). The two UR5 models differ in where `q = 0`
//! points the arm; see [`crate::ZeroConvention`].
//!
//! The `tm` presets are Techman's nominal kinematics (the joint origins of the `tm_description`
//! package of Techman's ROS 2 driver, `TechmanRobotInc/tmr_ros2`, commit 54136799), with
//! Techman's default joint limits and speeds from the same files. The DH lengths are positive and
//! a [`JointMap`] turns them into Techman's joint angles: at all zeros the arm stands upright,
//! and joints 2 to 4 count against the DH axes.
//!
//! The `aubo` presets are AUBO's i3, i5, i7 and i10 as AUBO's own robot description gives them
//! (the joint origins, limits and speeds of the URDFs in `AuboRobot/aubo_description`, commits
//! 04caffc1, 649a11db and e094857c; see the table): two full turns on every joint and AUBO's
//! joint names. Their DH lengths are positive too; at all zeros an AUBO arm stands upright as a
//! Techman arm does, and their joint map differs from Techman's only in that joints 2 and 4 turn
//! with the DH axes and joint 3 alone against it.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::error::{KinematicsError, Result};
use crate::model::{DhParameters, JointLimits, JointMap, RobotModel, UR_JOINT_NAMES};

/// One preset's table row.
#[derive(Debug, Clone, Copy)]
pub struct PresetSpec {
    /// Preset name, as accepted by [`RobotModel::preset`](crate::RobotModel::preset).
    pub name: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// DH lengths (m).
    pub dh: DhParameters,
    /// Joint speed limits (deg/s), joints 1 to 6.
    pub max_velocity_deg: [f64; 6],
    /// Joint position limits (deg), joints 1 to 6: each joint may turn this far either way.
    pub position_limit_deg: [f64; 6],
    /// How the controller's joint angles map to the DH angles.
    pub joint_map: JointMap,
    /// The controller's joint names, base to flange.
    pub joint_names: [&'static str; 6],
}

const fn dh(d1: f64, a2: f64, a3: f64, d4: f64, d5: f64, d6: f64) -> DhParameters {
    DhParameters {
        d1,
        a2,
        a3,
        d4,
        d5,
        d6,
    }
}

const SPEEDS_UR3: [f64; 6] = [180.0, 180.0, 180.0, 360.0, 360.0, 360.0];
const SPEEDS_UR5: [f64; 6] = [180.0; 6];
const SPEEDS_UR10: [f64; 6] = [120.0, 120.0, 180.0, 180.0, 180.0, 180.0];
const SPEEDS_UR20: [f64; 6] = [120.0, 120.0, 150.0, 210.0, 210.0, 210.0];

const SPEEDS_TM5: [f64; 6] = [180.0, 180.0, 180.0, 225.0, 225.0, 225.0];
const SPEEDS_TM12: [f64; 6] = [120.0, 120.0, 180.0, 180.0, 180.0, 180.0];
const SPEEDS_TM14: [f64; 6] = [120.0, 120.0, 180.0, 150.0, 150.0, 180.0];

/// Speeds given in rad/s, as AUBO's URDFs give them, in deg/s.
const fn deg_per_s(rad_per_s: [f64; 6]) -> [f64; 6] {
    let mut deg = [0.0; 6];
    let mut j = 0;
    while j < 6 {
        deg[j] = rad_per_s[j].to_degrees();
        j += 1;
    }
    deg
}

// AUBO's URDFs give the speeds as rad/s: 3000 rpm through the 101:1 or 121:1 gears (100 pi / 101,
// written out on the i3 and rounded to 3.1105 on the others; 100 pi / 121 rounded to 2.5964), and
// 3.1416 and 2.5656 (180 and 147 deg/s) on the i10.
// The values exactly as the URDFs write them (3.1416 is their rounding of 180 deg/s, not pi).
#[allow(clippy::excessive_precision)]
const SPEEDS_AUBO_I3: [f64; 6] = deg_per_s([3.1104877758314784539234092903757; 6]);
const SPEEDS_AUBO_I5: [f64; 6] = deg_per_s([2.5964, 2.5964, 2.5964, 3.1105, 3.1105, 3.1105]);
#[allow(clippy::approx_constant)]
const SPEEDS_AUBO_I10: [f64; 6] = deg_per_s([3.1416, 3.1416, 2.5656, 3.1416, 3.1416, 3.1416]);

/// Universal Robots' range: two full turns on every joint.
const FULL_TURNS: [f64; 6] = [360.0; 6];

/// Techman's default limits (deg); only the elbow's differs between models.
const fn tm_limits(elbow_deg: f64) -> [f64; 6] {
    [270.0, 180.0, elbow_deg, 180.0, 180.0, 270.0]
}

/// Techman's joint zeros and directions against the DH table (verified against the URDF chain in
/// the crate's tests): the upper arm and wrist 1 start a quarter turn up, the flange a half turn
/// round, and joints 2 to 4 turn the other way.
const TM_JOINT_MAP: JointMap = JointMap {
    signs: [1.0, -1.0, -1.0, -1.0, 1.0, 1.0],
    offsets: [0.0, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0, PI],
};

const TM_JOINT_NAMES: [&str; 6] = [
    "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
];

/// AUBO's joint zeros and directions against the DH table (verified against the URDF chain in the
/// crate's tests): as on a Techman arm, the upper arm and wrist 1 start a quarter turn up and the
/// flange a half turn round, but only the elbow turns the other way.
const AUBO_JOINT_MAP: JointMap = JointMap {
    signs: [1.0, 1.0, -1.0, 1.0, 1.0, 1.0],
    offsets: [0.0, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0, PI],
};

const AUBO_JOINT_NAMES: [&str; 6] = [
    "shoulder_joint",
    "upperArm_joint",
    "foreArm_joint",
    "wrist1_joint",
    "wrist2_joint",
    "wrist3_joint",
];

/// A Universal Robots preset: full turns, no joint map, UR's joint names.
const fn ur(
    name: &'static str,
    description: &'static str,
    dh: DhParameters,
    max_velocity_deg: [f64; 6],
) -> PresetSpec {
    PresetSpec {
        name,
        description,
        dh,
        max_velocity_deg,
        position_limit_deg: FULL_TURNS,
        joint_map: JointMap::IDENTITY,
        joint_names: UR_JOINT_NAMES,
    }
}

/// A Techman preset: Techman's limits, joint map and joint names.
const fn tm(
    name: &'static str,
    description: &'static str,
    dh: DhParameters,
    max_velocity_deg: [f64; 6],
    elbow_limit_deg: f64,
) -> PresetSpec {
    PresetSpec {
        name,
        description,
        dh,
        max_velocity_deg,
        position_limit_deg: tm_limits(elbow_limit_deg),
        joint_map: TM_JOINT_MAP,
        joint_names: TM_JOINT_NAMES,
    }
}

/// An AUBO preset: two full turns on every joint (AUBO's URDFs give +-2 pi), AUBO's joint map
/// and joint names.
const fn aubo(
    name: &'static str,
    description: &'static str,
    dh: DhParameters,
    max_velocity_deg: [f64; 6],
) -> PresetSpec {
    PresetSpec {
        name,
        description,
        dh,
        max_velocity_deg,
        position_limit_deg: FULL_TURNS,
        joint_map: AUBO_JOINT_MAP,
        joint_names: AUBO_JOINT_NAMES,
    }
}

/// Millimetres per metre, for the paper's table.
const MM: f64 = 1e-3;

/// Every preset, in the order `urkin robots` lists them.
pub const PRESETS: [PresetSpec; 18] = [
    ur(
        "ur5-paper",
        "UR5 as in Villalobos et al. 2022, Table 1 (positive a2, a3)",
        dh(
            89.2 * MM,
            425.0 * MM,
            392.0 * MM,
            109.3 * MM,
            94.75 * MM,
            82.5 * MM,
        ),
        SPEEDS_UR5,
    ),
    ur(
        "ur3",
        "Universal Robots UR3 (CB3)",
        dh(0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
        SPEEDS_UR3,
    ),
    ur(
        "ur5",
        "Universal Robots UR5 (CB3)",
        dh(0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
        SPEEDS_UR5,
    ),
    ur(
        "ur10",
        "Universal Robots UR10 (CB3)",
        dh(0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
        SPEEDS_UR10,
    ),
    ur(
        "ur3e",
        "Universal Robots UR3e (e-Series)",
        dh(0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921),
        SPEEDS_UR3,
    ),
    ur(
        "ur5e",
        "Universal Robots UR5e (e-Series)",
        dh(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
        SPEEDS_UR5,
    ),
    ur(
        "ur10e",
        "Universal Robots UR10e (e-Series)",
        dh(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
        SPEEDS_UR10,
    ),
    ur(
        "ur16e",
        "Universal Robots UR16e (e-Series)",
        dh(0.1807, -0.4784, -0.36, 0.17415, 0.11985, 0.11655),
        SPEEDS_UR10,
    ),
    ur(
        "ur20",
        "Universal Robots UR20",
        dh(0.2363, -0.862, -0.7287, 0.201, 0.1593, 0.1543),
        SPEEDS_UR20,
    ),
    ur(
        "ur30",
        "Universal Robots UR30",
        dh(0.2363, -0.637, -0.5037, 0.201, 0.1593, 0.1543),
        SPEEDS_UR20,
    ),
    tm(
        "tm5-700",
        "Techman TM5-700",
        dh(0.1452, 0.329, 0.3115, 0.1223, 0.106, 0.11315),
        SPEEDS_TM5,
        155.0,
    ),
    tm(
        "tm5-900",
        "Techman TM5-900",
        dh(0.1452, 0.429, 0.4115, 0.1223, 0.106, 0.11315),
        SPEEDS_TM5,
        155.0,
    ),
    tm(
        "tm12",
        "Techman TM12",
        dh(0.1652, 0.6361, 0.5579, 0.1563, 0.106, 0.11315),
        SPEEDS_TM12,
        166.0,
    ),
    tm(
        "tm14",
        "Techman TM14",
        dh(0.1652, 0.5361, 0.4579, 0.1563, 0.106, 0.11315),
        SPEEDS_TM14,
        163.0,
    ),
    // AUBO's robot description, `AuboRobot/aubo_description`, `urdf/aubo_<model>.urdf`: the i3
    // and i5 at commit 04caffc1 (the i5 unchanged at e094857c), the i7 at 649a11db, the i10 at
    // e094857c; the flange is the frame of `wrist3_Link`. d1 is the shoulder joint's height, a2
    // and a3 the x offsets of the forearm and wrist 1 joints, d4 the upper arm joint's y offset,
    // d5 and d6 the y offsets of the wrist 2 and wrist 3 joints.
    aubo(
        "aubo-i3",
        "AUBO i3",
        dh(0.157, 0.266, 0.2565, 0.119, 0.1025, 0.094),
        SPEEDS_AUBO_I3,
    ),
    aubo(
        "aubo-i5",
        "AUBO i5",
        dh(0.122, 0.408, 0.376, 0.1215, 0.1025, 0.094),
        SPEEDS_AUBO_I5,
    ),
    aubo(
        "aubo-i7",
        "AUBO i7",
        dh(0.122, 0.368, 0.316, 0.1215, 0.1025, 0.094),
        SPEEDS_AUBO_I5,
    ),
    aubo(
        "aubo-i10",
        "AUBO i10",
        dh(0.1632, 0.647, 0.6005, 0.2013, 0.1025, 0.094),
        SPEEDS_AUBO_I10,
    ),
];

/// The preset names, in listing order.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|p| p.name)
}

/// Builds the named preset (names are matched exactly, lower case).
pub fn preset(name: &str) -> Result<RobotModel> {
    let spec =
        PRESETS
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| KinematicsError::UnknownPreset {
                name: name.to_owned(),
                known: preset_names().collect::<Vec<_>>().join(", "),
            })?;
    spec.model()
}

impl PresetSpec {
    /// The preset's joint limits.
    pub fn limits(&self) -> JointLimits {
        let upper = self.position_limit_deg.map(f64::to_radians);
        JointLimits {
            lower: upper.map(|u| -u),
            upper,
            max_velocity: self.max_velocity_deg.map(f64::to_radians),
        }
    }

    /// Builds the preset's model.
    pub fn model(&self) -> Result<RobotModel> {
        RobotModel::new(self.name, self.dh, self.limits())?
            .with_joint_names(self.joint_names.map(String::from))
            .with_joint_map(self.joint_map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn universal_robots_presets_keep_two_full_turns_exactly() {
        for spec in PRESETS.iter().filter(|p| p.name.starts_with("ur")) {
            let model = spec.model().unwrap();
            assert_eq!(
                model.limits().lower,
                [-std::f64::consts::TAU; 6],
                "{}",
                spec.name
            );
            assert_eq!(
                model.limits().upper,
                [std::f64::consts::TAU; 6],
                "{}",
                spec.name
            );
            assert!(model.joint_map().is_identity(), "{}", spec.name);
        }
    }
}
