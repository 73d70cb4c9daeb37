//! Every bad input gives its typed error, never a panic.

use std::f64::consts::FRAC_PI_4;

use nalgebra::{Isometry3, Matrix4, Quaternion, Translation3, UnitQuaternion};
use urkin_kinematics::{
    AnglePolicy, DhParameters, JointLimits, KinematicsError, MAX_JOINT_ANGLE, RobotModel,
    SolverSettings, ValidityThresholds,
};
use urkin_kinematics::{
    pose_from_matrix, pose_from_quaternion, pose_from_rotation_vector, pose_from_row_major,
};

fn ur5e() -> RobotModel {
    RobotModel::preset("ur5e").unwrap()
}

#[test]
fn non_finite_joints_are_refused_by_fk_and_the_singularity_report() {
    let robot = ur5e();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let q = [0.0, 0.1, bad, 0.0, 0.0, 0.0];
        let e = robot.forward(&q).unwrap_err();
        assert!(
            matches!(&e, KinematicsError::NonFinite { what, .. } if what == "joint 3"),
            "{e}"
        );
        assert!(matches!(
            robot.singularity_report(&q),
            Err(KinematicsError::NonFinite { .. })
        ));
    }
}

#[test]
fn non_finite_pose_numbers_are_refused() {
    let e = pose_from_rotation_vector(&[0.1, f64::NAN, 0.3, 0.0, 0.0, 0.0]).unwrap_err();
    assert_eq!(e.to_string(), "pose y is not finite (NaN)");
    let mut m = Matrix4::identity();
    m[(1, 2)] = f64::INFINITY;
    assert!(matches!(
        pose_from_matrix(&m),
        Err(KinematicsError::NonFinite { .. })
    ));
    assert!(pose_from_quaternion(&[0.0, 0.0, f64::NAN], &[1.0, 0.0, 0.0, 0.0]).is_err());
}

#[test]
fn an_unchecked_pose_with_nan_is_refused_by_ik() {
    let robot = ur5e();
    let pose = Isometry3::from_parts(
        Translation3::new(0.3, f64::NAN, 0.2),
        UnitQuaternion::identity(),
    );
    let e = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap_err();
    assert!(matches!(e, KinematicsError::NonFinite { .. }), "{e}");
    let not_unit = Isometry3::from_parts(
        Translation3::new(0.3, 0.1, 0.2),
        UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0)),
    );
    let e = robot
        .inverse(&not_unit, &SolverSettings::DEFAULT)
        .unwrap_err();
    assert!(
        matches!(e, KinematicsError::NotUnitQuaternion { .. }),
        "{e}"
    );
    let e = robot
        .select_algorithm2(&not_unit, &[0.0; 6], &SolverSettings::DEFAULT)
        .unwrap_err();
    assert!(
        matches!(e, KinematicsError::NotUnitQuaternion { .. }),
        "{e}"
    );
    // The in-place form refuses the same poses and leaves the caller's result untouched.
    let good = robot.forward(&[0.2, -1.0, 1.1, -0.7, 1.2, 0.1]).unwrap();
    let mut solutions = robot.inverse(&good, &SolverSettings::DEFAULT).unwrap();
    let before = solutions.clone();
    for bad in [pose, not_unit] {
        assert!(
            robot
                .inverse_into(&bad, &SolverSettings::DEFAULT, &mut solutions)
                .is_err()
        );
        assert_eq!(solutions, before);
    }
}

#[test]
fn non_orthonormal_rotations_are_refused_with_the_tolerance_named() {
    let mut m = Matrix4::identity();
    m[(0, 1)] = 2e-6; // just beyond 1e-6
    let e = pose_from_matrix(&m).unwrap_err();
    assert!(matches!(e, KinematicsError::NotOrthonormal { .. }), "{e}");
    assert!(e.to_string().contains("1e-6"), "{e}");
    m[(0, 1)] = 5e-7; // within tolerance
    assert!(pose_from_matrix(&m).is_ok());
    let reflection = Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, 1.0, -1.0, 1.0));
    let e = pose_from_matrix(&reflection).unwrap_err();
    assert!(e.to_string().contains("reflection"), "{e}");
}

#[test]
fn a_matrix_that_is_not_homogeneous_is_refused() {
    let mut values = [0.0; 16];
    for i in 0..4 {
        values[5 * i] = 1.0;
    }
    values[12] = 0.5;
    let e = pose_from_row_major(&values).unwrap_err();
    assert!(matches!(e, KinematicsError::NotHomogeneous { .. }), "{e}");
}

#[test]
fn quaternions_off_unit_length_are_refused() {
    let e = pose_from_quaternion(&[0.0; 3], &[1.0, 0.1, 0.0, 0.0]).unwrap_err();
    assert!(
        matches!(e, KinematicsError::NotUnitQuaternion { .. }),
        "{e}"
    );
}

#[test]
fn degenerate_geometry_is_refused() {
    let limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
    let good = *ur5e().dh();
    for (field, dh) in [
        ("a2", DhParameters { a2: 0.0, ..good }),
        ("a3", DhParameters { a3: 0.0, ..good }),
    ] {
        let e = RobotModel::new("bad", dh, limits).unwrap_err();
        assert!(matches!(e, KinematicsError::DegenerateGeometry(_)), "{e}");
        assert!(e.to_string().contains(field), "{e}");
    }
    let e = RobotModel::new(
        "bad",
        DhParameters {
            d5: f64::NAN,
            ..good
        },
        limits,
    )
    .unwrap_err();
    assert!(e.to_string().contains("d5"), "{e}");
}

#[test]
fn contradictory_limits_are_refused() {
    let dh = *ur5e().dh();
    let mut limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
    limits.lower[2] = 1.0;
    limits.upper[2] = -1.0;
    let e = RobotModel::new("bad", dh, limits).unwrap_err();
    assert!(e.to_string().contains("joint 3"), "{e}");
    let mut limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
    limits.max_velocity[0] = 0.0;
    assert!(matches!(
        RobotModel::new("bad", dh, limits),
        Err(KinematicsError::InvalidLimits(_))
    ));
}

#[test]
fn impossible_settings_are_refused() {
    let robot = ur5e();
    let pose = robot.forward(&[0.1; 6]).unwrap();
    let negative = SolverSettings {
        thresholds: ValidityThresholds {
            wrist_sin: -1.0,
            ..ValidityThresholds::DEFAULT
        },
        ..SolverSettings::DEFAULT
    };
    let e = robot.inverse(&pose, &negative).unwrap_err();
    assert!(e.to_string().contains("wrist_sin"), "{e}");
    let everything_singular = SolverSettings {
        thresholds: ValidityThresholds {
            elbow_sin: 1.0,
            ..ValidityThresholds::DEFAULT
        },
        ..SolverSettings::DEFAULT
    };
    assert!(robot.inverse(&pose, &everything_singular).is_err());
    let nan_snap = SolverSettings {
        angles: AnglePolicy::Paper {
            snap_tolerance: f64::NAN,
        },
        ..SolverSettings::PAPER
    };
    assert!(robot.inverse(&pose, &nan_snap).is_err());
    assert!(SolverSettings::profile("fast").is_err());
}

#[test]
fn a_non_finite_previous_configuration_is_refused() {
    let robot = ur5e();
    let pose = robot.forward(&[0.1; 6]).unwrap();
    let e = robot
        .select_algorithm1(
            &pose,
            &[0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0],
            &SolverSettings::DEFAULT,
        )
        .unwrap_err();
    assert!(e.to_string().contains("previous joint 4"), "{e}");
    let far = [1e308, 0.0, 0.0, 0.0, 0.0, 0.0];
    let errors = [
        robot
            .select_algorithm1(&pose, &far, &SolverSettings::DEFAULT)
            .unwrap_err(),
        robot
            .select_algorithm2(&pose, &far, &SolverSettings::DEFAULT)
            .unwrap_err(),
    ];
    for e in errors {
        assert!(
            e.to_string()
                .contains("previous joint 1 = 1e308 rad is beyond"),
            "{e}"
        );
    }
}

#[test]
fn unknown_presets_are_refused_with_the_known_names() {
    let e = RobotModel::preset("ur7").unwrap_err();
    assert!(e.to_string().contains("ur5e"), "{e}");
}

#[test]
fn bad_tool_and_base_transforms_are_refused() {
    let nan = Isometry3::from_parts(
        Translation3::new(f64::NAN, 0.0, 0.0),
        UnitQuaternion::identity(),
    );
    assert!(ur5e().with_tool(nan).is_err());
    assert!(ur5e().with_base(nan).is_err());
}

#[test]
fn limits_beyond_two_turns_each_way_are_refused() {
    let dh = *ur5e().dh();
    for (joint, limit) in [(5, 60.0), (0, -1e300), (3, MAX_JOINT_ANGLE * (1.0 + 1e-15))] {
        let mut limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
        if limit > 0.0 {
            limits.upper[joint] = limit;
        } else {
            limits.lower[joint] = limit;
        }
        let e = RobotModel::new("wide", dh, limits).unwrap_err();
        assert!(matches!(e, KinematicsError::InvalidLimits(_)), "{e}");
        let text = e.to_string();
        assert!(text.contains(&format!("joint {}", joint + 1)), "{text}");
        assert!(text.contains("two turns"), "{text}");
    }
    let mut limits = JointLimits::full_turns_with_speeds_deg([180.0; 6]);
    limits.lower = [-MAX_JOINT_ANGLE; 6];
    limits.upper = [MAX_JOINT_ANGLE; 6];
    let widest = RobotModel::new("widest", dh, limits).unwrap();
    let q = [0.3, -1.2, 1.1, -0.9, 1.1, 0.2];
    let solutions = widest
        .inverse(&widest.forward(&q).unwrap(), &SolverSettings::DEFAULT)
        .unwrap();
    assert!(solutions.valid_count() > 0);
}

#[test]
fn lengths_and_frame_offsets_beyond_any_cell_are_refused() {
    let ur5e = ur5e();
    // UR5e's table in millimetres.
    let dh = ur5e.dh();
    let millimetres = DhParameters {
        d1: dh.d1 * 1000.0,
        a2: dh.a2 * 1000.0,
        a3: dh.a3 * 1000.0,
        d4: dh.d4 * 1000.0,
        d5: dh.d5 * 1000.0,
        d6: dh.d6 * 1000.0,
    };
    let e = RobotModel::new("mm", millimetres, *ur5e.limits()).unwrap_err();
    assert!(
        e.to_string().contains("d1 = 162.5 m") && e.to_string().contains("millimetres"),
        "{e}"
    );
    // The longest accepted length still gives a model.
    let long = DhParameters {
        a2: -DhParameters::MAX_LENGTH,
        ..*dh
    };
    assert!(RobotModel::new("long", long, *ur5e.limits()).is_ok());

    let far = Isometry3::from_parts(
        Translation3::new(1.7e308, 1.7e308, 0.0),
        UnitQuaternion::identity(),
    );
    for e in [
        ur5e.clone().with_tool(far).unwrap_err(),
        ur5e.clone().with_base(far).unwrap_err(),
    ] {
        assert!(e.to_string().contains("beyond 1000 m"), "{e}");
    }
    let edge = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, RobotModel::MAX_FRAME_OFFSET),
        UnitQuaternion::identity(),
    );
    let q = [0.3, -1.2, 1.1, -0.9, 1.1, 0.2];
    let moved = ur5e.with_base(edge).unwrap();
    assert!(
        moved
            .forward(&q)
            .unwrap()
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite())
    );
}

#[test]
fn rotation_vectors_longer_than_the_bound_are_refused_by_length() {
    use urkin_kinematics::MAX_ROTATION_VECTOR;
    // Each component within the bound, the length (about 1559 rad) beyond it.
    let e = pose_from_rotation_vector(&[0.4, 0.0, 0.3, 900.0, 900.0, 900.0]).unwrap_err();
    assert!(e.to_string().contains("longer than 1000 rad"), "{e}");
    let e = pose_from_rotation_vector(&[0.4, 0.0, 0.3, 1e300, 0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("longer than 1000 rad"), "{e}");
    let edge = MAX_ROTATION_VECTOR / 3f64.sqrt() * (1.0 - 1e-12);
    assert!(pose_from_rotation_vector(&[0.4, 0.0, 0.3, edge, edge, edge]).is_ok());
}

/// Rotations typed to 7 significant digits are rounding, not mistakes: accepted, normalised
/// exactly, and solvable (the solvers hold an `Isometry3` to unit length within 1e-9).
#[test]
#[allow(clippy::approx_constant)] // the rounded value is the point
fn rotations_written_to_seven_digits_are_accepted_and_normalised() {
    let robot = RobotModel::preset("ur5e").unwrap();
    let c = 0.7071068; // cos 45 deg to 7 digits, 3.2e-8 above
    let turned = pose_from_row_major(&[
        c, -c, 0.0, 0.3, c, c, 0.0, 0.1, 0.0, 0.0, 1.0, 0.4, 0.0, 0.0, 0.0, 1.0,
    ])
    .unwrap();
    let quarter =
        pose_from_quaternion(&[0.3, 0.1, 0.4], &[0.0, 0.7071068, 0.7071068, 0.0]).unwrap();
    for pose in [turned, quarter] {
        assert!((pose.rotation.quaternion().norm() - 1.0).abs() < 1e-15);
        let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
        assert!(solutions.valid_count() > 0);
    }
    let exact = UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), FRAC_PI_4);
    assert!(turned.rotation.angle_to(&exact) < 1e-7);
}
