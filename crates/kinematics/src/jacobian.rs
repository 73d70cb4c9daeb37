//! The geometric Jacobian and its determinant (docs/kinematics.md, section 4).

use nalgebra::{Matrix6, Vector3};

use crate::fk::{DhAngles, dh_frames};
use crate::model::DhParameters;

/// The 6x6 geometric Jacobian of the flange origin in the base frame, rows `[v; omega]`.
///
/// Column `i` is `[z_{i-1} x (p_6 - p_{i-1}); z_{i-1}]`. Its determinant does not depend on the
/// reference point or the frame it is written in, so eq 46 holds for any tool and base.
pub fn geometric_jacobian(dh: &DhParameters, q: &DhAngles) -> Matrix6<f64> {
    let frames = dh_frames(dh, q);
    let end: Vector3<f64> = frames[6].fixed_view::<3, 1>(0, 3).into_owned();
    let mut jacobian = Matrix6::zeros();
    for (i, frame) in frames[..6].iter().enumerate() {
        let z: Vector3<f64> = frame.fixed_view::<3, 1>(0, 2).into_owned();
        let origin: Vector3<f64> = frame.fixed_view::<3, 1>(0, 3).into_owned();
        let linear = z.cross(&(end - origin));
        jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
        jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
    }
    jacobian
}

/// The three factors of eq 46 that vanish at the singularities: `(s3, s5, shoulder term)`.
pub fn singular_factors(dh: &DhParameters, q: &DhAngles) -> (f64, f64, f64) {
    let s3 = q[2].sin();
    let s5 = q[4].sin();
    let shoulder =
        q[1].cos() * dh.a2 + (q[1] + q[2]).cos() * dh.a3 + (q[1] + q[2] + q[3]).sin() * dh.d5;
    (s3, s5, shoulder)
}

/// `det J = s3 s5 a2 a3 (c2 a2 + c23 a3 + s234 d5)` (eq 46), in m^3.
///
/// ```
/// use urkin_kinematics::{RobotModel, det_closed_form, geometric_jacobian};
/// let robot = RobotModel::preset("ur10e").unwrap();
/// let q = robot.dh_angles(&[0.1, -1.0, 1.2, 0.4, -0.8, 2.0]);
/// let closed = det_closed_form(robot.dh(), &q);
/// let numeric = geometric_jacobian(robot.dh(), &q).determinant();
/// assert!((closed - numeric).abs() <= 1e-9 * closed.abs());
/// ```
pub fn det_closed_form(dh: &DhParameters, q: &DhAngles) -> f64 {
    let (s3, s5, shoulder) = singular_factors(dh, q);
    det_from_factors(dh, s3, s5, shoulder)
}

/// Eq 46 from its factors (as [`singular_factors`] returns them), so that a caller that needs
/// the factors too evaluates them once.
pub(crate) fn det_from_factors(dh: &DhParameters, s3: f64, s5: f64, shoulder: f64) -> f64 {
    s3 * s5 * dh.a2 * dh.a3 * shoulder
}
