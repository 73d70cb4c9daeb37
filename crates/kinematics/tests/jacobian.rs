//! The Jacobian against finite differences of FK, det J against eq 46, the singularity report
//! against nalgebra's SVD and the margin identity.

mod common;

use std::f64::consts::PI;

use common::*;
use nalgebra::{Matrix6, UnitQuaternion, Vector3};
use urkin_kinematics::{DhAngles, det_closed_form, geometric_jacobian};
use urkin_kinematics::{Family, RobotModel};

/// Central differences of the flange pose: linear velocity and angular velocity per joint.
fn finite_difference_jacobian(robot: &RobotModel, q: &[f64; 6]) -> Matrix6<f64> {
    let h = 1e-6;
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let mut plus = *q;
        let mut minus = *q;
        plus[i] += h;
        minus[i] -= h;
        let a = robot.forward(&plus).unwrap();
        let b = robot.forward(&minus).unwrap();
        let v = (a.translation.vector - b.translation.vector) / (2.0 * h);
        let relative: UnitQuaternion<f64> = a.rotation * b.rotation.inverse();
        let w: Vector3<f64> = relative.scaled_axis() / (2.0 * h);
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
    }
    j
}

#[test]
fn geometric_jacobian_matches_finite_differences_of_fk() {
    let mut rng = rng(7);
    for name in ["ur5-paper", "ur5e", "ur30"] {
        let robot = RobotModel::preset(name).unwrap();
        for _ in 0..200 {
            let q = random_joints(&mut rng, PI);
            let analytic = geometric_jacobian(robot.dh(), &robot.dh_angles(&q));
            let numeric = finite_difference_jacobian(&robot, &q);
            let err = (analytic - numeric).abs().max();
            assert!(err < 1e-8, "{name}: Jacobian differs by {err} at {q:?}");
            assert_eq!(
                robot.jacobian(&q).unwrap(),
                analytic,
                "{name}: no joint map"
            );
        }
    }
}

/// With a joint map, the model's Jacobian is taken with respect to the controller's angles:
/// finite differences of FK in those angles, with columns 2 to 4 of a Techman arm reversed
/// against the DH Jacobian, and det J of the same sign as eq 46 times the signs' product.
#[test]
fn a_mapped_models_jacobian_is_in_the_controllers_angles() {
    let mut rng = rng(17);
    for name in ["tm5-700", "tm12"] {
        let robot = RobotModel::preset(name).unwrap();
        for _ in 0..200 {
            let q = random_joints_within(&mut rng, &robot);
            let analytic = robot.jacobian(&q).unwrap();
            let numeric = finite_difference_jacobian(&robot, &q);
            let err = (analytic - numeric).abs().max();
            assert!(err < 1e-8, "{name}: Jacobian differs by {err} at {q:?}");
            let report = robot.singularity_report(&q).unwrap();
            let det = numeric.determinant();
            assert!(
                (report.det_numeric_m3 - det).abs() < 1e-6 * det.abs().max(1e-6),
                "{name}: {} against {det}",
                report.det_numeric_m3
            );
            assert!(
                (report.det_closed_form_m3 - det).abs() < 1e-6 * det.abs().max(1e-6),
                "{name}: eq 46 gives {} against {det}",
                report.det_closed_form_m3
            );
        }
    }
}

#[test]
fn singular_values_match_an_independent_svd_and_margins_multiply_to_det() {
    let mut rng = rng(8);
    for robot in all_presets() {
        let dh = *robot.dh();
        let l = dh.characteristic_length();
        for _ in 0..300 {
            let q = random_joints(&mut rng, PI);
            let report = robot.singularity_report(&q).unwrap();
            let mut scaled = robot.jacobian(&q).unwrap();
            for r in 0..3 {
                for c in 0..6 {
                    scaled[(r, c)] /= l;
                }
            }
            let sv = scaled.singular_values();
            let (lo, hi) = (sv.min(), sv.max());
            assert!(
                (report.sigma_min - lo).abs() < 1e-12 * hi,
                "{} vs {lo}",
                report.sigma_min
            );
            assert!((report.sigma_max - hi).abs() < 1e-12 * hi);
            assert!(
                (report.manipulability - report.det_numeric_m3.abs() / l.powi(3)).abs() < 1e-10
            );
            let m = report.margins;
            let product = (dh.a2 * dh.a3).abs() * l * m.wrist * m.elbow * m.shoulder;
            assert!((product - report.det_closed_form_m3.abs()).abs() < 1e-12 * (1.0 + product));
            let det =
                det_closed_form(&dh, &robot.dh_angles(&q)) * robot.joint_map().determinant_sign();
            assert_eq!(det, report.det_closed_form_m3);
        }
    }
}

#[test]
fn the_nearest_family_is_the_one_made_singular() {
    let robot = RobotModel::preset("ur10e").unwrap();
    let wrist = robot
        .singularity_report(&[0.2, -1.0, 1.5, -0.5, 1e-4, 0.3])
        .unwrap();
    assert_eq!(wrist.nearest, Family::Wrist);
    let elbow = robot
        .singularity_report(&[0.2, -1.0, 1e-4, -0.5, 1.0, 0.3])
        .unwrap();
    assert_eq!(elbow.nearest, Family::Elbow);
    assert!(elbow.condition_number > 1e3);
    let regular = robot
        .singularity_report(&[0.2, -1.0, 1.5, -0.5, 1.0, 0.3])
        .unwrap();
    assert!(regular.nearest_margin > 0.05);
    assert!(regular.condition_number < 100.0);
    // Exactly singular: the smallest singular value vanishes to rounding.
    let exact = robot
        .singularity_report(&[0.2, -1.0, 1.5, -0.5, 0.0, 0.3])
        .unwrap();
    assert!(exact.sigma_min < 1e-12 && exact.det_closed_form_m3 == 0.0);
}

/// The one-pass margins and det J (the sweep's, and the singularity report's) are exactly eq 46
/// and the margin definitions of docs/kinematics.md, section 4, written out here from the joints.
#[test]
fn margins_with_det_are_eq_46_and_the_margin_definitions() {
    let mut rng = rng(9);
    for robot in all_presets() {
        let dh = *robot.dh();
        let map = *robot.joint_map();
        for _ in 0..500 {
            let joints = random_joints(&mut rng, 2.0 * PI);
            let q: [f64; 6] = std::array::from_fn(|j| map.signs[j] * joints[j] + map.offsets[j]);
            let (s3, s5) = (q[2].sin(), q[4].sin());
            let shoulder = q[1].cos() * dh.a2
                + (q[1] + q[2]).cos() * dh.a3
                + (q[1] + q[2] + q[3]).sin() * dh.d5;
            let length = dh.a2.abs() + dh.a3.abs() + dh.d5.abs();
            let (margins, det) = urkin_kinematics::Margins::with_det(&robot, &joints);
            assert_eq!(margins.wrist, s5.abs(), "{q:?}");
            assert_eq!(margins.elbow, s3.abs(), "{q:?}");
            assert_eq!(margins.shoulder, shoulder.abs() / length, "{q:?}");
            let eq_46 = s3 * s5 * dh.a2 * dh.a3 * shoulder;
            let sign: f64 = map.signs.iter().product();
            assert_eq!(det.to_bits(), (eq_46 * sign).to_bits(), "{q:?}");
            assert_eq!(
                det_closed_form(&dh, &DhAngles(q)).to_bits(),
                eq_46.to_bits()
            );
            let report = robot.singularity_report(&joints).unwrap();
            assert_eq!(report.margins, margins);
            assert_eq!(report.det_closed_form_m3.to_bits(), det.to_bits());
            assert_eq!(
                (report.s3, report.s5, report.shoulder_term_m),
                (s3, s5, shoulder)
            );
        }
    }
}
