//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Matrix4, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use urkin_kinematics::{Joints, Margins, RobotModel};

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn random_joints(rng: &mut ChaCha8Rng, range: f64) -> Joints {
    std::array::from_fn(|_| rng.random_range(-range..range))
}

/// A configuration inside the model's joint limits and within +-pi of zero on every joint (all
/// of a Universal Robots arm's canonical angles; a Techman arm's elbow stops short of +-pi).
pub fn random_joints_within(rng: &mut ChaCha8Rng, model: &RobotModel) -> Joints {
    let limits = model.limits();
    std::array::from_fn(|j| rng.random_range(limits.lower[j].max(-PI)..limits.upper[j].min(PI)))
}

pub fn random_pose(rng: &mut ChaCha8Rng, reach: f64) -> Isometry3<f64> {
    let t = Vector3::new(
        rng.random_range(-reach..reach),
        rng.random_range(-reach..reach),
        rng.random_range(-reach..reach),
    );
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let angle = rng.random_range(0.0..PI);
    Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_scaled_axis(axis.normalize() * angle),
    )
}

/// Largest difference of position (m) and of rotation-matrix elements between two poses.
/// The element difference bounds the rotation angle between them to first order.
pub fn pose_errors(a: &Matrix4<f64>, b: &Matrix4<f64>) -> (f64, f64) {
    let dp = (a.fixed_view::<3, 1>(0, 3) - b.fixed_view::<3, 1>(0, 3)).norm();
    let dr = (a.fixed_view::<3, 3>(0, 0) - b.fixed_view::<3, 3>(0, 0))
        .abs()
        .max();
    (dp, dr)
}

pub fn iso_errors(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    pose_errors(&a.to_homogeneous(), &b.to_homogeneous())
}

/// Circular difference of two angles, in [0, pi].
pub fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

pub fn same_mod_2pi(a: &Joints, b: &Joints, tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| angle_gap(*x, *y) <= tol)
}

pub fn near_singular(model: &RobotModel, q: &Joints, margin: f64) -> bool {
    let m = Margins::of(model, q);
    m.wrist <= margin || m.elbow <= margin || m.shoulder <= margin
}

pub fn all_presets() -> Vec<RobotModel> {
    urkin_kinematics::preset_names()
        .map(|n| RobotModel::preset(n).expect("presets are valid"))
        .collect()
}

/// One URDF joint's origin in its parent link: translation (m) and roll, pitch, yaw (rad).
pub type Origin = ([f64; 3], [f64; 3]);

/// A URDF chain as ROS builds it: each joint's origin (translation, then roll-pitch-yaw), then
/// the joint's turn about its z axis; shares no code with urkin's kinematics.
pub fn urdf_forward(origins: &[Origin; 6], q: &[f64; 6]) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for ((xyz, [roll, pitch, yaw]), angle) in origins.iter().zip(q) {
        let origin = Isometry3::from_parts(
            Translation3::from(Vector3::from(*xyz)),
            UnitQuaternion::from_euler_angles(*roll, *pitch, *yaw),
        );
        let turn = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *angle),
        );
        pose = pose * origin * turn;
    }
    pose
}
