//! Techman presets against Techman's own description of the arms: the joint origins of the
//! nominal URDFs in Techman's ROS 2 driver (`TechmanRobotInc/tmr_ros2`, `tm_description/xacro/
//! macro.<model>-nominal.urdf.xacro`, commit 54136799), chained here as a URDF is (origin
//! translation, origin roll-pitch-yaw, then the joint's turn about its z axis). The files write
//! the quarter turns as 1.570796; they are taken as pi/2 here.
//!
//! This chain shares no code with urkin's DH kinematics, so agreement at rounding level checks
//! the DH lengths, the joint map (zeros and directions) and the flange frame at once.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::*;
use urkin_kinematics::{JointMap, RobotModel, SlotStatus, SolverSettings};

/// The six joint origins of a Techman URDF, from the four numbers that vary between models.
fn techman_origins(d1: f64, a2: f64, a3: f64, d4: f64, d6: f64) -> [Origin; 6] {
    [
        ([0.0, 0.0, d1], [0.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [-FRAC_PI_2, -FRAC_PI_2, 0.0]),
        ([a2, 0.0, 0.0], [0.0, 0.0, 0.0]),
        ([a3, 0.0, -d4], [0.0, 0.0, FRAC_PI_2]),
        ([0.0, -0.106, 0.0], [FRAC_PI_2, 0.0, 0.0]),
        ([0.0, -d6, 0.0], [FRAC_PI_2, 0.0, 0.0]),
    ]
}

/// (preset, URDF joint origins, position limits in degrees as the URDF's macro defaults give them).
fn techman_arms() -> Vec<(&'static str, [Origin; 6], [f64; 6])> {
    vec![
        (
            "tm5-700",
            techman_origins(0.1452, 0.329, 0.3115, 0.1223, 0.11315),
            [270.0, 180.0, 155.0, 180.0, 180.0, 270.0],
        ),
        (
            "tm5-900",
            techman_origins(0.1452, 0.429, 0.4115, 0.1223, 0.11315),
            [270.0, 180.0, 155.0, 180.0, 180.0, 270.0],
        ),
        (
            "tm12",
            techman_origins(0.1652, 0.6361, 0.5579, 0.1563, 0.11315),
            [270.0, 180.0, 166.0, 180.0, 180.0, 270.0],
        ),
        (
            "tm14",
            techman_origins(0.1652, 0.5361, 0.4579, 0.1563, 0.11315),
            [270.0, 180.0, 163.0, 180.0, 180.0, 270.0],
        ),
    ]
}

#[test]
fn techman_presets_match_techmans_urdf_chain() {
    let mut rng = rng(0x7ec4);
    for (name, origins, _) in techman_arms() {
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
        // At all zeros the arm stands upright: the flange above the base, at the height of the
        // base, shoulder, both arm links and wrist 2 together.
        let zero = robot.forward(&[0.0; 6]).unwrap().translation.vector;
        let d = robot.dh();
        assert!(
            (zero.z - (d.d1 + d.a2 + d.a3 + d.d5)).abs() < 1e-12,
            "{name}: {zero:?}"
        );
    }
}

#[test]
fn techman_presets_carry_techmans_limits_and_names() {
    for (name, _, limits_deg) in techman_arms() {
        let robot = RobotModel::preset(name).unwrap();
        for (j, degrees) in limits_deg.iter().enumerate() {
            let limit = degrees.to_radians();
            assert_eq!(robot.limits().upper[j], limit, "{name} joint {}", j + 1);
            assert_eq!(robot.limits().lower[j], -limit, "{name} joint {}", j + 1);
        }
        assert_eq!(robot.joint_names()[1], "joint_2");
        assert!(!robot.joint_map().is_identity());
    }
}

/// A pose reached with the elbow past Techman's +-155 degrees is solved, and the slot holding
/// that configuration is reported outside the limits; the same pose with the elbow inside them
/// is recovered on its own slot.
#[test]
fn techman_limits_are_applied_to_the_controllers_angles() {
    let robot = RobotModel::preset("tm5-700").unwrap();
    let settings = SolverSettings::DEFAULT;
    for (elbow, expected) in [(2.8, SlotStatus::OutsideLimits), (2.6, SlotStatus::Valid)] {
        let q = [0.4, -0.3, elbow, 0.5, 1.1, -0.2];
        let solutions = robot
            .inverse(&robot.forward(&q).unwrap(), &settings)
            .unwrap();
        let slot = robot.branch_of(&q).slot();
        let found = &solutions.slots[slot];
        assert_eq!(found.status, expected, "elbow {elbow}");
        let joints = found.joints.unwrap();
        assert!(same_mod_2pi(&joints, &q, 1e-9), "{joints:?} against {q:?}");
    }
}

#[test]
fn a_joint_map_must_have_unit_signs_and_finite_offsets() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let mut half = JointMap::IDENTITY;
    half.signs[2] = 0.5;
    let error = robot.clone().with_joint_map(half).unwrap_err().to_string();
    assert!(
        error.contains("joint 3") && error.contains("0.5"),
        "{error}"
    );
    let mut nan = JointMap::IDENTITY;
    nan.offsets[4] = f64::NAN;
    let error = robot.clone().with_joint_map(nan).unwrap_err().to_string();
    assert!(
        error.contains("joint 5") && error.contains("NaN"),
        "{error}"
    );
    let mut far = JointMap::IDENTITY;
    far.offsets[0] = 7.0;
    let error = robot.with_joint_map(far).unwrap_err().to_string();
    assert!(error.contains("joint 1") && error.contains("7"), "{error}");
}

/// Algorithm 2 started at a Techman configuration finds that configuration and goes straight
/// through its states (1, 5, 6, 3, 24): every candidate it keeps is the one nearer the previous
/// joint angles, compared in Techman's angles.
#[test]
fn algorithm2_from_a_techman_configuration_goes_straight_to_it() {
    let settings = SolverSettings::DEFAULT;
    let mut rng = rng(0x7ec5);
    for (name, _, _) in techman_arms() {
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
