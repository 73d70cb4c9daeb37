//! AUBO presets against AUBO's own description of the arms: the joint origins of the URDFs in
//! AUBO's robot description (`AuboRobot/aubo_description`, `urdf/aubo_<model>.urdf`; the i3 and
//! i5 at commit 04caffc1, the i7 at 649a11db, the i10 at e094857c), chained here as a URDF is
//! (origin translation, origin roll-pitch-yaw, then the joint's turn about its z axis) from
//! `base_link` to `wrist3_Link`. The files write pi and pi/2 to 31 digits, which are `PI` and
//! `FRAC_PI_2` in f64; the i7's wrist 3 origin carries a yaw of 1.7907e-15 rad, kept here.
//!
//! This chain shares no code with urkin's DH kinematics, so agreement at rounding level checks
//! the DH lengths, the joint map (zeros and directions) and the flange frame at once.

mod common;

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use common::*;
use nalgebra::Vector3;
use urkin_kinematics::{RobotModel, SlotStatus, SolverSettings};

/// The six joint origins of an AUBO i-series URDF, from the numbers that vary between models, as
/// the files write them: the shoulder joint's z, the upper arm joint's y, the forearm and wrist 1
/// joints' x, the wrist 2 and wrist 3 joints' y, and the wrist 3 joint's yaw.
fn aubo_origins(
    shoulder_z: f64,
    upper_arm_y: f64,
    fore_arm_x: f64,
    wrist1_x: f64,
    wrist2_y: f64,
    wrist3_y: f64,
    wrist3_yaw: f64,
) -> [Origin; 6] {
    [
        ([0.0, 0.0, shoulder_z], [0.0, 0.0, PI]),
        ([0.0, upper_arm_y, 0.0], [-FRAC_PI_2, -FRAC_PI_2, 0.0]),
        ([fore_arm_x, 0.0, 0.0], [-PI, 0.0, 0.0]),
        ([wrist1_x, 0.0, 0.0], [PI, 0.0, FRAC_PI_2]),
        ([0.0, wrist2_y, 0.0], [-FRAC_PI_2, 0.0, 0.0]),
        ([0.0, wrist3_y, 0.0], [FRAC_PI_2, 0.0, wrist3_yaw]),
    ]
}

/// (preset, URDF joint origins, joint speed limits in rad/s as the URDF gives them).
// The URDFs' own digits: 3.1416 there is 180 deg/s rounded, not pi.
#[allow(clippy::excessive_precision, clippy::approx_constant)]
fn aubo_arms() -> Vec<(&'static str, [Origin; 6], [f64; 6])> {
    vec![
        (
            "aubo-i3",
            aubo_origins(0.157, 0.119, 0.266, 0.2565, 0.1025, -0.094, 0.0),
            [3.1104877758314784539234092903757; 6],
        ),
        (
            "aubo-i5",
            aubo_origins(0.122, 0.1215, 0.408, 0.376, 0.1025, -0.094, 0.0),
            [2.5964, 2.5964, 2.5964, 3.1105, 3.1105, 3.1105],
        ),
        (
            "aubo-i7",
            aubo_origins(0.122, 0.1215, 0.368, 0.316, 0.1025, -0.094, 1.7907e-15),
            [2.5964, 2.5964, 2.5964, 3.1105, 3.1105, 3.1105],
        ),
        (
            "aubo-i10",
            aubo_origins(0.1632, 0.2013, 0.647, 0.6005, 0.1025, -0.094, 0.0),
            [3.1416, 3.1416, 2.5656, 3.1416, 3.1416, 3.1416],
        ),
    ]
}

const AUBO_JOINT_NAMES: [&str; 6] = [
    "shoulder_joint",
    "upperArm_joint",
    "foreArm_joint",
    "wrist1_joint",
    "wrist2_joint",
    "wrist3_joint",
];

#[test]
fn aubo_presets_match_aubos_urdf_chain() {
    let mut rng = rng(0xa0b0);
    for (name, origins, _) in aubo_arms() {
        let robot = RobotModel::preset(name).unwrap();
        let (mut worst_dp, mut worst_dr) = (0.0_f64, 0.0_f64);
        for _ in 0..2000 {
            let q = random_joints(&mut rng, 4.0);
            let (dp, dr) = iso_errors(&robot.forward(&q).unwrap(), &urdf_forward(&origins, &q));
            worst_dp = worst_dp.max(dp);
            worst_dr = worst_dr.max(dr);
        }
        eprintln!("{name}: position {worst_dp:.2e} m, rotation {worst_dr:.2e}");
        assert!(
            worst_dp < 1e-14,
            "{name}: {worst_dp:e} m from the URDF chain"
        );
        assert!(worst_dr < 1e-14, "{name}: {worst_dr:e} from the URDF chain");
        // At all zeros the arm stands upright: the flange at the height of the base, shoulder,
        // both arm links and wrist 2 together, beside the base axis by the shoulder and wrist 3
        // offsets, its z axis level.
        let zero = robot.forward(&[0.0; 6]).unwrap();
        let at = zero.translation.vector;
        let d = robot.dh();
        let expected = Vector3::new(0.0, -(d.d4 + d.d6), d.d1 + d.a2 + d.a3 + d.d5);
        assert!((at - expected).norm() < 1e-12, "{name}: {at:?}");
        let z = zero.rotation * Vector3::z();
        assert!(
            (z - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12,
            "{name}: {z:?}"
        );
    }
}

#[test]
fn aubo_presets_carry_aubos_limits_speeds_and_names() {
    for (name, _, speeds) in aubo_arms() {
        let robot = RobotModel::preset(name).unwrap();
        assert_eq!(robot.limits().upper, [TAU; 6], "{name}");
        assert_eq!(robot.limits().lower, [-TAU; 6], "{name}");
        for (j, speed) in speeds.iter().enumerate() {
            let got = robot.limits().max_velocity[j];
            assert!(
                (got - speed).abs() < 1e-12,
                "{name} joint {}: {got} rad/s",
                j + 1
            );
        }
        assert_eq!(*robot.joint_names(), AUBO_JOINT_NAMES, "{name}");
        assert_eq!(robot.joint_map().signs, [1.0, 1.0, -1.0, 1.0, 1.0, 1.0]);
        assert_eq!(
            robot.joint_map().offsets,
            [0.0, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0, PI]
        );
    }
}

/// IK of the pose of a random configuration inside AUBO's limits holds that configuration, valid,
/// on the slot of its branch.
#[test]
fn aubo_configurations_are_recovered_on_their_slots() {
    let settings = SolverSettings::DEFAULT;
    let mut rng = rng(0xa0b1);
    for (name, _, _) in aubo_arms() {
        let robot = RobotModel::preset(name).unwrap();
        let mut checked = 0;
        while checked < 500 {
            let q = random_joints_within(&mut rng, &robot);
            if near_singular(&robot, &q, 1e-3) {
                continue;
            }
            checked += 1;
            let solutions = robot
                .inverse(&robot.forward(&q).unwrap(), &settings)
                .unwrap();
            let found = &solutions.slots[robot.branch_of(&q).slot()];
            assert_eq!(found.status, SlotStatus::Valid, "{name}: {q:?}");
            let joints = found.joints.unwrap();
            assert!(
                same_mod_2pi(&joints, &q, 1e-9),
                "{name}: {joints:?} against {q:?}"
            );
        }
    }
}

/// Algorithm 2 started at an AUBO configuration finds that configuration and goes straight
/// through its states (1, 5, 6, 3, 24), as on the Techman arms.
#[test]
fn algorithm2_from_an_aubo_configuration_goes_straight_to_it() {
    let settings = SolverSettings::DEFAULT;
    let mut rng = rng(0xa0b2);
    for (name, _, _) in aubo_arms() {
        let robot = RobotModel::preset(name).unwrap();
        let mut checked = 0;
        while checked < 200 {
            let q = random_joints_within(&mut rng, &robot);
            if near_singular(&robot, &q, 1e-3) {
                continue;
            }
            checked += 1;
            let pose = robot.forward(&q).unwrap();
            let outcome = robot.select_algorithm2(&pose, &q, &settings).unwrap();
            let found = outcome.selected.expect("a solution").joints;
            assert!(
                same_mod_2pi(&found, &q, 1e-9),
                "{name}: {found:?} from {q:?}"
            );
            let states: Vec<u8> = outcome.trace().iter().map(|s| s.number()).collect();
            assert_eq!(states, [1, 5, 6, 3, 24], "{name}: {q:?}");
        }
    }
}
