//! Tool and base frames, unreachable and exactly singular targets, duplicates, windings.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::*;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use urkin_kinematics::{
    JointLimits, RobotModel, SlotStatus, SolverSettings, WeightedDistance, least_motion,
};

fn tool_and_base() -> (Isometry3<f64>, Isometry3<f64>) {
    let tool = Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.15),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.4)),
    );
    let base = Isometry3::from_parts(
        Translation3::new(1.0, 0.5, 0.8),
        UnitQuaternion::from_scaled_axis(Vector3::new(PI, 0.0, 0.0)),
    );
    (tool, base)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn ik_of_a_tcp_pose_removes_tool_and_base_exactly(q in prop::array::uniform6(-PI..PI)) {
        let (tool, base) = tool_and_base();
        let robot = RobotModel::preset("ur10e").unwrap().with_tool(tool).unwrap().with_base(base).unwrap();
        let bare = RobotModel::preset("ur10e").unwrap();
        let tcp = robot.forward(&q).unwrap();
        // The TCP pose is the flange pose moved by both transforms.
        let flange = bare.forward(&q).unwrap();
        let (dp, dr) = iso_errors(&tcp, &(base * flange * tool));
        prop_assert!(dp < 1e-12 && dr < 1e-12);
        let solutions = robot.inverse(&tcp, &SolverSettings::DEFAULT).unwrap();
        for (_, s) in solutions.valid() {
            let (dp, dr) = iso_errors(&tcp, &robot.forward(&s).unwrap());
            prop_assert!(dp < 1e-12, "position error {dp}");
            prop_assert!(dr < 1e-12, "rotation error {dr}");
        }
        if !near_singular(&robot, &q, 1e-6) {
            prop_assert!(solutions.valid().any(|(_, s)| same_mod_2pi(&s, &q, 1e-7)));
        }
    }

    #[test]
    fn continuous_policy_returns_the_original_winding_from_nearby(
        q in prop::array::uniform6(-1.9 * PI..1.9 * PI),
        noise in prop::array::uniform6(-0.01f64..0.01),
    ) {
        let robot = RobotModel::preset("ur5e").unwrap();
        // The noise moves `previous` by up to 0.01 * sqrt(6) = 0.025 rad; the other branch of a
        // family is about twice the family's margin away, so with margins below ~0.03 it can be
        // the nearer one and the property does not hold (e.g. q3 = 0.0033 with noise -0.0066).
        prop_assume!(!near_singular(&robot, &q, 0.05));
        let pose = robot.forward(&q).unwrap();
        let previous: [f64; 6] = std::array::from_fn(|i| q[i] + noise[i]);
        let one = robot.select_algorithm1(&pose, &previous, &SolverSettings::DEFAULT).unwrap();
        let chosen = one.selected.unwrap().joints;
        for i in 0..6 {
            prop_assert!((chosen[i] - q[i]).abs() < 1e-7, "joint {}: {} vs {}", i + 1, chosen[i], q[i]);
        }
        // Algorithm 2 decides joint by joint, so noise may lead it to another branch; from the
        // exact configuration every per-joint choice is the original one.
        let outcome = robot.select_algorithm2(&pose, &q, &SolverSettings::DEFAULT).unwrap();
        let exact = outcome.selected.unwrap().joints;
        for i in 0..6 {
            prop_assert!((exact[i] - q[i]).abs() < 1e-7, "Algorithm 2, joint {}", i + 1);
        }
    }

    #[test]
    fn far_poses_are_unreachable_in_every_slot(direction in prop::array::uniform3(-1.0f64..1.0)) {
        let robot = RobotModel::preset("ur5").unwrap();
        let d = Vector3::from(direction);
        prop_assume!(d.norm() > 0.1);
        let p = d.normalize() * 3.0; // beyond any reach of a UR5
        let pose = Isometry3::from_parts(Translation3::from(p), UnitQuaternion::identity());
        let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
        prop_assert_eq!(solutions.valid_count(), 0);
        for slot in &solutions.slots {
            prop_assert!(matches!(slot.status, SlotStatus::Unreachable | SlotStatus::OutOfReach));
        }
    }
}

#[test]
fn a_point_on_axis_1_inside_the_d4_cylinder_is_unreachable() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let pose = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.5), UnitQuaternion::identity());
    let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    assert!(!solutions.reachable());
    assert!(
        solutions
            .slots
            .iter()
            .all(|s| s.status == SlotStatus::Unreachable && s.joints.is_none())
    );
}

#[test]
fn an_exactly_wrist_singular_target_marks_its_slots_and_their_duplicates() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let q = [0.4, -1.1, 1.3, -0.7, 0.0, 0.5];
    let pose = robot.forward(&q).unwrap();
    let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    let singular: Vec<usize> = (0..8)
        .filter(|&i| solutions.slots[i].status == SlotStatus::WristSingular)
        .collect();
    // The shoulder branch holding q1 = 0.4 has s5 = 0 for both wrist signs: four slots.
    assert_eq!(singular.len(), 4, "{:?}", solutions.slots);
    let first = singular[0];
    for &i in &singular[1..] {
        assert!(
            solutions.slots[i].duplicate_of.is_some(),
            "slot {i} should duplicate {first}"
        );
    }
}

#[test]
fn an_exactly_elbow_singular_target_pairs_its_slots() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let q = [0.4, -1.1, 0.0, -0.7, 0.9, 0.5];
    let pose = robot.forward(&q).unwrap();
    let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    let elbow: Vec<usize> = (0..8)
        .filter(|&i| solutions.slots[i].status == SlotStatus::ElbowSingular)
        .collect();
    assert!(!elbow.is_empty(), "{:?}", solutions.slots);
    for pair in elbow.chunks(2) {
        assert_eq!(pair.len(), 2);
        assert_eq!(solutions.slots[pair[1]].duplicate_of, Some(pair[0]));
    }
    // The stretched arm still reproduces the pose.
    for &i in &elbow {
        let back = robot.forward(&solutions.slots[i].joints.unwrap()).unwrap();
        assert!(iso_errors(&pose, &back).0 < 1e-9);
    }
}

#[test]
fn an_exactly_shoulder_singular_target_makes_both_q1_branches_coincide() {
    let robot = RobotModel::preset("ur5-paper").unwrap();
    let dh = *robot.dh();
    // Choose q4 so that d5 s234 + a2 c2 + a3 c23 = 0: s234 = -(a2 c2 + a3 c23) / d5.
    let (q2, q3) = (1.2f64, 1.0f64);
    let s234 = -(dh.a2 * q2.cos() + dh.a3 * (q2 + q3).cos()) / dh.d5;
    assert!(s234.abs() <= 1.0);
    let q4 = s234.asin() - q2 - q3;
    let q = [0.3, q2, q3, q4, 0.8, -0.4];
    let pose = robot.forward(&q).unwrap();
    let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    let shoulder = solutions
        .slots
        .iter()
        .filter(|s| s.status == SlotStatus::ShoulderSingular)
        .count();
    assert!(shoulder >= 2, "{:?}", solutions.slots);
    assert_eq!(
        solutions.valid_count(),
        0,
        "every branch shares the shoulder term"
    );
}

#[test]
fn slots_keep_their_branch_along_a_smooth_motion() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let start = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
    let start_solutions = robot
        .inverse(&robot.forward(&start).unwrap(), &SolverSettings::DEFAULT)
        .unwrap();
    let mut previous: Vec<Option<[f64; 6]>> =
        start_solutions.slots.iter().map(|s| s.joints).collect();
    for step in 1..=100 {
        let t = f64::from(step) * 1e-3;
        let q = [0.3 + t, -1.2 + t, 1.4 - t, -0.9, 1.1 + t, 0.2];
        let solutions = robot
            .inverse(&robot.forward(&q).unwrap(), &SolverSettings::DEFAULT)
            .unwrap();
        for (i, slot) in solutions.slots.iter().enumerate() {
            let (Some(now), Some(before)) = (slot.joints, previous[i]) else {
                continue;
            };
            for j in 0..6 {
                assert!(
                    angle_gap(now[j], before[j]) < 0.05,
                    "slot {i} jumped on joint {}",
                    j + 1
                );
            }
        }
        previous = solutions.slots.iter().map(|s| s.joints).collect();
    }
}

#[test]
fn ur_ready_pose_with_q5_minus_half_pi_and_q6_zero_is_solved() {
    // c5 = 0 and s6 = 0 make the paper's eq 20 read atan2(0, 0); the solver must not care.
    let robot = RobotModel::preset("ur5e").unwrap();
    let q = [0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];
    let pose = robot.forward(&q).unwrap();
    let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    assert!(
        solutions.valid().any(|(_, s)| same_mod_2pi(&s, &q, 1e-12)),
        "{:?}",
        solutions.slots
    );
}

#[test]
fn joint_limits_narrower_than_a_turn_exclude_candidates() {
    let mut limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
    limits.lower[0] = -0.5;
    limits.upper[0] = 0.5;
    let ur5e = RobotModel::preset("ur5e").unwrap();
    let robot = RobotModel::new("narrow", *ur5e.dh(), limits).unwrap();
    let q = [0.2, -1.2, 1.4, -0.9, 1.1, 0.2];
    let pose = robot.forward(&q).unwrap();
    let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    assert!(
        solutions
            .slots
            .iter()
            .any(|s| s.status == SlotStatus::OutsideLimits)
    );
    for (_, s) in solutions.valid() {
        assert!((-0.5..=0.5).contains(&s[0]));
    }
    let chosen = least_motion(
        &robot,
        &solutions,
        &[3.0; 6],
        &SolverSettings::DEFAULT,
        &WeightedDistance::UNIT,
    )
    .unwrap();
    assert!((-0.5..=0.5).contains(&chosen.joints[0]));
    let alg2 = robot
        .select_algorithm2(&pose, &[3.0; 6], &SolverSettings::DEFAULT)
        .unwrap();
    assert!((-0.5..=0.5).contains(&alg2.selected.unwrap().joints[0]));
}

#[test]
fn weights_change_the_choice_and_ties_go_to_the_lower_slot() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
    let pose = robot.forward(&q).unwrap();
    let settings = SolverSettings::DEFAULT;
    let solutions = robot.inverse(&pose, &settings).unwrap();
    let constant = |_: &[f64; 6], _: &[f64; 6]| 1.0;
    let first_valid = solutions.valid().next().unwrap().0;
    assert_eq!(
        least_motion(&robot, &solutions, &q, &settings, &constant)
            .unwrap()
            .slot,
        first_valid
    );
    // Only joint 1 counts: every slot sharing the original q1 ties, and the lowest of them wins.
    let joint1 = WeightedDistance {
        weights: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    };
    let chosen = least_motion(&robot, &solutions, &q, &settings, &joint1).unwrap();
    let lowest_with_q1 = solutions
        .valid()
        .find(|(_, s)| (s[0] - q[0]).abs() < 1e-9)
        .unwrap()
        .0;
    assert_eq!(chosen.slot, lowest_with_q1);
}

#[test]
fn random_poses_get_eight_slots_whose_valid_members_all_round_trip() {
    let robot = RobotModel::preset("ur16e").unwrap();
    let mut rng = rng(42);
    let mut reachable = 0;
    for _ in 0..2000 {
        let pose = random_pose(&mut rng, 1.0);
        let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
        reachable += usize::from(solutions.valid_count() > 0);
        for (_, s) in solutions.valid() {
            let (dp, dr) = iso_errors(&pose, &robot.forward(&s).unwrap());
            assert!(dp < 1e-12 && dr < 1e-12, "{dp} {dr}");
            assert!(s.iter().all(|a| a.abs() <= PI));
        }
    }
    assert!(
        reachable > 200,
        "only {reachable} of 2000 random poses reachable"
    );
}

#[test]
fn random_exactly_elbow_singular_targets_are_labelled_singular_in_the_default_profile() {
    let mut rng = rng(11);
    for name in ["ur5e", "ur10e", "ur5-paper"] {
        let robot = RobotModel::preset(name).unwrap();
        for k in 0..200 {
            let mut q = random_joints(&mut rng, PI);
            q[2] = if k % 2 == 0 { 0.0 } else { PI };
            // Only the elbow is singular; the other two families stay clear. (Next to a second
            // singularity the wrist point carries more rounding, and |s3| ~ sqrt(that error)
            // can pass 1e-7: the conditioning of the problem, not a defect of the formula.)
            let m = urkin_kinematics::Margins::of(&robot, &q);
            if m.wrist < 1e-2 || m.shoulder < 1e-2 {
                continue;
            }
            let pose = robot.forward(&q).unwrap();
            let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
            let pair: Vec<usize> = (0..8)
                .filter(|&i| {
                    solutions.slots[i].joints.is_some_and(|s| {
                        angle_gap(s[0], q[0]) < 1e-6 && angle_gap(s[4], q[4]) < 1e-6
                    })
                })
                .collect();
            assert_eq!(pair.len(), 2, "{name} {q:?}: {:?}", solutions.slots);
            for &i in &pair {
                assert_eq!(
                    solutions.slots[i].status,
                    SlotStatus::ElbowSingular,
                    "{name} {q:?}"
                );
            }
            let first = solutions.slots[pair[0]].duplicate_of.unwrap_or(pair[0]);
            assert_eq!(
                solutions.slots[pair[1]].duplicate_of,
                Some(first),
                "{name} {q:?}: {:?}",
                solutions.slots
            );
        }
    }
}

#[test]
fn random_exactly_shoulder_singular_targets_have_no_valid_slot_in_the_default_profile() {
    let mut rng = rng(12);
    let mut tried = 0;
    for name in ["ur5e", "ur10e", "ur5-paper"] {
        let robot = RobotModel::preset(name).unwrap();
        let dh = *robot.dh();
        while tried < 200 {
            let mut q = random_joints(&mut rng, PI);
            let s234 = -(dh.a2 * q[1].cos() + dh.a3 * (q[1] + q[2]).cos()) / dh.d5;
            if s234.abs() > 1.0 {
                continue;
            }
            q[3] = s234.asin() - q[1] - q[2];
            let m = urkin_kinematics::Margins::of(&robot, &q);
            if m.wrist < 1e-3 || m.elbow < 1e-3 {
                continue;
            }
            tried += 1;
            let pose = robot.forward(&q).unwrap();
            let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
            assert_eq!(
                solutions.valid_count(),
                0,
                "{name} {q:?}: {:?}",
                solutions.slots
            );
        }
        tried = 0;
    }
}

#[test]
fn configurations_just_outside_the_thresholds_are_valid_and_recovered() {
    let robot = RobotModel::preset("ur5e").unwrap();
    for q in [
        [0.3, -1.2, 1e-5, -0.9, 1.1, 0.2],
        [0.3, -1.2, 1.4, -0.9, 1e-5, 0.2],
        [0.3, -1.2, PI - 1e-5, -0.9, 1.1, 0.2],
    ] {
        let pose = robot.forward(&q).unwrap();
        let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
        assert!(
            solutions.valid().any(|(_, s)| same_mod_2pi(&s, &q, 1e-7)),
            "{q:?}: {:?}",
            solutions.slots
        );
    }
}

#[test]
fn robot_models_can_be_shared_across_threads() {
    fn shareable<T: Send + Sync>() {}
    shareable::<RobotModel>();
}
