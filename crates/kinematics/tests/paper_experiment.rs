//! The paper's experiment (docs/kinematics.md, section 8) on ur5-paper with q_prev = 0.

use urkin_kinematics::{
    Margins, RobotModel, SolverSettings, ValidityThresholds, WeightedDistance, algorithm2,
    joint_distance, least_motion,
};
use urkin_kinematics::{PAPER_ROBOT, PAPER_TABLE2};

#[test]
fn the_paper_profile_converts_the_millimetre_shoulder_threshold() {
    // 1e-9 mm in the paper's table is 1e-12 m here; reusing "1e-9" in metres would be 1000x off.
    assert!((ValidityThresholds::PAPER.shoulder_m - 1e-12).abs() < 1e-24);
    let paper = RobotModel::preset(PAPER_ROBOT).unwrap();
    assert!((paper.dh().a2 - 0.425).abs() < 1e-15);
    assert!((paper.dh().d5 - 0.09475).abs() < 1e-15);
}

#[test]
fn only_tests_7_and_9_are_non_singular_as_given() {
    let robot = RobotModel::preset(PAPER_ROBOT).unwrap();
    for (i, q) in PAPER_TABLE2.iter().enumerate() {
        let (_, margin) = Margins::of(&robot, q).nearest();
        let regular = margin > 1e-9;
        assert_eq!(
            regular,
            i == 6 || i == 8,
            "test {}: nearest margin {margin}",
            i + 1
        );
    }
}

#[test]
fn both_algorithms_follow_their_definitions_on_the_ten_poses() {
    let robot = RobotModel::preset(PAPER_ROBOT).unwrap();
    let settings = SolverSettings::PAPER;
    let zero = [0.0; 6];
    for (i, q) in PAPER_TABLE2.iter().enumerate() {
        let pose = robot.forward(q).unwrap();
        let solutions = robot.inverse(&pose, &settings).unwrap();
        let alg1 = least_motion(
            &robot,
            &solutions,
            &zero,
            &settings,
            &WeightedDistance::UNIT,
        );
        let alg2 = algorithm2(
            &robot,
            &robot.flange_target(&pose).unwrap(),
            &zero,
            &settings,
        );
        assert_eq!(alg1.is_some(), alg2.selected.is_some(), "test {}", i + 1);
        if let Some(a1) = alg1 {
            // Algorithm 1's choice is the least-motion valid set: check against every valid slot.
            for (_, s) in solutions.valid() {
                assert!(joint_distance(&zero, &a1.joints) <= joint_distance(&zero, &s) + 1e-15);
            }
            // In the paper's convention every angle is wrapped into [-pi, pi].
            assert!(a1.joints.iter().all(|a| a.abs() <= std::f64::consts::PI));
        }
        if let Some(a2) = alg2.selected {
            assert!(solutions.slots[a2.slot].is_valid(), "test {}", i + 1);
            let trace: Vec<u8> = alg2.trace().iter().map(|s| s.number()).collect();
            assert_eq!(trace[0], 1);
            assert_eq!(*trace.last().unwrap(), 24, "a success ends in State 24");
        }
        // The non-singular tests are solved, and the given vector is among the solutions.
        if i == 6 || i == 8 {
            assert!(solutions.valid().any(|(_, s)| {
                s.iter()
                    .zip(q)
                    .all(|(a, b)| urkin_kinematics::wrap_to_pi(a - b).abs() < 1e-9)
            }));
        }
    }
}
