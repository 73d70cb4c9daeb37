//! Building validated poses from the forms users have: homogeneous matrices, UR's
//! `p[x, y, z, rx, ry, rz]` and quaternions.

use nalgebra::{
    Isometry3, Matrix3, Matrix4, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use crate::error::{KinematicsError, Result, ensure_finite};

/// How far the quaternion of an `Isometry3` may be from unit length. nalgebra keeps its unit
/// quaternions unit to rounding (about 1e-16); one further off was built unchecked, and the
/// solvers would silently use its rotation scaled.
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-9;

/// How far a rotation matrix (max |R^T R - I|) or a quaternion given as numbers may be from
/// orthonormal or unit length; it is then normalised exactly. Values written to 7 significant
/// digits (a 45 degree turn as `0.7071068`) are off by up to a few 1e-7; anything further off is
/// a mistake rather than rounding, and is refused.
pub const INPUT_TOLERANCE: f64 = 1e-6;

/// Checks that a pose has finite numbers and a unit quaternion (within
/// [`ORTHONORMAL_TOLERANCE`]).
///
/// `Isometry3` can be built unchecked; the solvers call this so such a pose is an error, not NaN.
pub fn validate_isometry(pose: &Isometry3<f64>, what: &str) -> Result<()> {
    let t = &pose.translation.vector;
    for (axis, v) in ["x", "y", "z"].iter().zip(t.iter()) {
        ensure_finite(|| format!("{what} translation {axis}"), *v)?;
    }
    let q = pose.rotation.quaternion();
    for (name, v) in ["w", "x", "y", "z"].iter().zip([q.w, q.i, q.j, q.k]) {
        ensure_finite(|| format!("{what} quaternion {name}"), v)?;
    }
    let norm = q.norm();
    if (norm - 1.0).abs() > ORTHONORMAL_TOLERANCE {
        return Err(KinematicsError::NotUnitQuaternion {
            norm,
            tolerance: ORTHONORMAL_TOLERANCE,
        });
    }
    Ok(())
}

/// Checks that `r` is a proper rotation: finite, orthonormal within [`INPUT_TOLERANCE`],
/// determinant +1.
pub fn validate_rotation_matrix(r: &Matrix3<f64>) -> Result<()> {
    for i in 0..3 {
        for j in 0..3 {
            ensure_finite(
                || format!("rotation element ({}, {})", i + 1, j + 1),
                r[(i, j)],
            )?;
        }
    }
    let deviation = (r.transpose() * r - Matrix3::identity()).abs().max();
    if deviation > INPUT_TOLERANCE {
        return Err(KinematicsError::NotOrthonormal {
            reason: format!("max |R^T R - I| = {deviation:e}"),
            tolerance: INPUT_TOLERANCE,
        });
    }
    let det = r.determinant();
    if det < 0.0 {
        return Err(KinematicsError::NotOrthonormal {
            reason: format!("determinant is {det} (a reflection, not a rotation)"),
            tolerance: INPUT_TOLERANCE,
        });
    }
    Ok(())
}

/// A pose from a 4x4 homogeneous matrix, refusing anything that is not a rigid transform.
///
/// ```
/// use nalgebra::Matrix4;
/// use urkin_kinematics::pose_from_matrix;
/// let shear = Matrix4::new(1.0, 0.1, 0.0, 0.0,
///                          0.0, 1.0, 0.0, 0.0,
///                          0.0, 0.0, 1.0, 0.0,
///                          0.0, 0.0, 0.0, 1.0);
/// assert!(pose_from_matrix(&shear).is_err());
/// assert!(pose_from_matrix(&Matrix4::identity()).is_ok());
/// ```
pub fn pose_from_matrix(m: &Matrix4<f64>) -> Result<Isometry3<f64>> {
    for i in 0..4 {
        for j in 0..4 {
            ensure_finite(|| format!("pose element ({}, {})", i + 1, j + 1), m[(i, j)])?;
        }
    }
    let row = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    if row != [0.0, 0.0, 0.0, 1.0] {
        return Err(KinematicsError::NotHomogeneous { row });
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    validate_rotation_matrix(&r)?;
    // Within the tolerance but not exactly orthonormal, the matrix gives a quaternion just off
    // unit length; normalised, it is the nearest rotation to within that deviation.
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::new_normalize(q.into_inner()),
    ))
}

/// A pose from a row-major list of 16 numbers (the CLI's `--matrix`).
pub fn pose_from_row_major(values: &[f64; 16]) -> Result<Isometry3<f64>> {
    pose_from_matrix(&Matrix4::from_row_slice(values))
}

/// Longest rotation vector (rad) [`pose_from_rotation_vector`] accepts. Its length is the rotation
/// angle, at most pi in UR's own poses; far longer vectors are a mistake (or overflow when
/// squared), not an orientation.
pub const MAX_ROTATION_VECTOR: f64 = 1000.0;

/// A pose from UR's `p[x, y, z, rx, ry, rz]`: metres and a rotation vector (axis times angle, rad)
/// at most [`MAX_ROTATION_VECTOR`] long.
pub fn pose_from_rotation_vector(p: &[f64; 6]) -> Result<Isometry3<f64>> {
    for (name, v) in ["x", "y", "z", "rx", "ry", "rz"].iter().zip(p.iter()) {
        ensure_finite(|| format!("pose {name}"), *v)?;
    }
    // The components first, so that the length cannot overflow.
    let too_long = p[3..].iter().any(|v| v.abs() > MAX_ROTATION_VECTOR)
        || Vector3::new(p[3], p[4], p[5]).norm() > MAX_ROTATION_VECTOR;
    if too_long {
        return Err(KinematicsError::InvalidSetting(format!(
            "rotation vector [{:e}, {:e}, {:e}] rad is longer than {MAX_ROTATION_VECTOR} rad; a \
             rotation vector is an axis times an angle of at most pi",
            p[3], p[4], p[5]
        )));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_scaled_axis(Vector3::new(p[3], p[4], p[5])),
    ))
}

/// A pose from a position (m) and a quaternion `[w, x, y, z]`, which must be of unit length
/// within [`INPUT_TOLERANCE`] (it is then normalised exactly).
///
/// ```
/// use urkin_kinematics::pose_from_quaternion;
/// // A quarter turn about z written to 7 digits: accepted, and normalised.
/// let pose = pose_from_quaternion(&[0.4, 0.0, 0.3], &[0.7071068, 0.0, 0.0, 0.7071068]).unwrap();
/// assert!((pose.rotation.quaternion().norm() - 1.0).abs() < 1e-15);
/// // Off by 1e-5: a mistake, not rounding.
/// assert!(pose_from_quaternion(&[0.4, 0.0, 0.3], &[0.7071, 0.0, 0.0, 0.7071]).is_err());
/// ```
pub fn pose_from_quaternion(position: &[f64; 3], wxyz: &[f64; 4]) -> Result<Isometry3<f64>> {
    for (name, v) in ["x", "y", "z"].iter().zip(position.iter()) {
        ensure_finite(|| format!("position {name}"), *v)?;
    }
    for (name, v) in ["w", "x", "y", "z"].iter().zip(wxyz.iter()) {
        ensure_finite(|| format!("quaternion {name}"), *v)?;
    }
    let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let norm = q.norm();
    if (norm - 1.0).abs() > INPUT_TOLERANCE {
        return Err(KinematicsError::NotUnitQuaternion {
            norm,
            tolerance: INPUT_TOLERANCE,
        });
    }
    Ok(Isometry3::from_parts(
        Translation3::new(position[0], position[1], position[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// UR's `p[x, y, z, rx, ry, rz]` of a pose; the rotation angle lies in `[0, pi]`.
pub fn rotation_vector_pose(pose: &Isometry3<f64>) -> [f64; 6] {
    let t = pose.translation.vector;
    let r = pose.rotation.scaled_axis();
    [t.x, t.y, t.z, r.x, r.y, r.z]
}

/// Distance between two poses: translation (m) and rotation angle (rad).
///
/// The angle is `2 atan2(|v|, |w|)` of the relative quaternion, which stays accurate for tiny
/// angles (an `acos` of `w` would lose half the digits there).
pub fn pose_distance(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let relative = a.rotation.inverse() * b.rotation;
    let q = relative.quaternion();
    let dr = 2.0 * q.imag().norm().atan2(q.w.abs());
    (dt, dr)
}
