//! Forward kinematics: the closed form of the paper (eq 1-13) and the product of DH transforms.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Result, ensure_finite_joints};
use crate::model::{DhParameters, RobotModel};

/// A joint vector in the controller's angles (rad), joints 1 to 6: what every method of
/// [`RobotModel`] takes and returns.
pub type Joints = [f64; 6];

/// Joint angles in a DH table's own convention (rad), joints 1 to 6: what the free functions on
/// [`DhParameters`] take. They equal the controller's angles for Universal Robots' arms and
/// differ by the [`crate::JointMap`] for Techman and AUBO arms; [`RobotModel::dh_angles`]
/// converts. A type of its own keeps a controller angle from reaching a DH table unconverted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhAngles(pub [f64; 6]);

impl std::ops::Deref for DhAngles {
    type Target = [f64; 6];

    fn deref(&self) -> &[f64; 6] {
        &self.0
    }
}

/// The DH twist angles alpha_1..alpha_6 of every UR/TM-type arm.
pub const DH_ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
const SIN_ALPHA: [f64; 6] = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0];
const COS_ALPHA: [f64; 6] = [0.0, 1.0, 1.0, 0.0, 0.0, 1.0];

/// Rotation and translation of frame 6 (the flange) in the base frame, as computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlangeFrame {
    /// Rotation matrix `[r_ij]`.
    pub rotation: Matrix3<f64>,
    /// Position `(px, py, pz)` in metres.
    pub position: Vector3<f64>,
}

impl FlangeFrame {
    /// As a 4x4 homogeneous matrix.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.position);
        m
    }

    /// As a rigid transform.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.position),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rotation)),
        )
    }

    /// From a rigid transform.
    pub fn from_isometry(pose: &Isometry3<f64>) -> Self {
        Self {
            rotation: *pose.rotation.to_rotation_matrix().matrix(),
            position: pose.translation.vector,
        }
    }
}

/// The flange pose by the paper's closed form (docs/kinematics.md, section 2). No checks: `q`
/// must be finite.
pub fn flange_closed_form(dh: &DhParameters, q: &DhAngles) -> FlangeFrame {
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let (s5, c5) = q[4].sin_cos();
    let (s6, c6) = q[5].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let (s234, c234) = (q[1] + q[2] + q[3]).sin_cos();

    let r11 = c1 * c234 * c5 * c6 + c6 * s1 * s5 - c1 * s234 * s6;
    let r21 = c234 * c5 * c6 * s1 - c1 * c6 * s5 - s1 * s234 * s6;
    let r31 = c5 * c6 * s234 + c234 * s6;
    let r12 = -c1 * c234 * c5 * s6 - s1 * s5 * s6 - c1 * c6 * s234;
    let r22 = -c234 * c5 * s1 * s6 + c1 * s5 * s6 - c6 * s1 * s234;
    let r32 = -c5 * s234 * s6 + c234 * c6;
    let r13 = -c1 * c234 * s5 + c5 * s1;
    let r23 = -c234 * s1 * s5 - c1 * c5;
    let r33 = -s234 * s5;
    let arm = s234 * dh.d5 + c23 * dh.a3 + c2 * dh.a2;
    let px = r13 * dh.d6 + c1 * arm + s1 * dh.d4;
    let py = r23 * dh.d6 + s1 * arm - c1 * dh.d4;
    let pz = r33 * dh.d6 - c234 * dh.d5 + s23 * dh.a3 + s2 * dh.a2 + dh.d1;

    FlangeFrame {
        rotation: Matrix3::new(r11, r12, r13, r21, r22, r23, r31, r32, r33),
        position: Vector3::new(px, py, pz),
    }
}

/// The standard DH transform of joint `i` (0-based) at angle `theta`.
pub fn dh_transform(dh: &DhParameters, i: usize, theta: f64) -> Matrix4<f64> {
    let a = [0.0, dh.a2, dh.a3, 0.0, 0.0, 0.0][i];
    let d = [dh.d1, 0.0, 0.0, dh.d4, dh.d5, dh.d6][i];
    // Exact sines and cosines of the twists: cos(pi/2) evaluates to 6e-17, not 0.
    let (sa, ca) = (SIN_ALPHA[i], COS_ALPHA[i]);
    let (st, ct) = theta.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct,
        st,
        ct * ca,
        -ct * sa,
        a * st,
        0.0,
        sa,
        ca,
        d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// The base-frame transforms of DH frames 0 (base, identity) to 6 (flange).
pub fn dh_frames(dh: &DhParameters, q: &DhAngles) -> [Matrix4<f64>; 7] {
    let mut frames = [Matrix4::identity(); 7];
    for i in 0..6 {
        frames[i + 1] = frames[i] * dh_transform(dh, i, q[i]);
    }
    frames
}

/// The flange pose as the product of the six DH transforms.
pub fn flange_dh_product(dh: &DhParameters, q: &DhAngles) -> Matrix4<f64> {
    dh_frames(dh, q)[6]
}

impl RobotModel {
    /// Flange pose in the robot base frame (closed form, or the chain's product for a calibrated
    /// model), after checking `q` is finite; `q` is in the controller's angles
    /// ([`crate::JointMap`]).
    pub fn flange_pose(&self, q: &Joints) -> Result<FlangeFrame> {
        ensure_finite_joints(q)?;
        if let Some(calibration) = self.calibration() {
            return Ok(calibration.chain().flange(q));
        }
        // Borrowed on the UR path rather than copied by `dh_angles`; one call site, so the
        // closed form stays inlined.
        let q = match self.mapped_joints() {
            None => DhAngles(*q),
            Some(map) => map.to_dh(q),
        };
        Ok(flange_closed_form(self.dh(), &q))
    }

    /// TCP pose in the world frame: `base * flange(q) * tool`.
    ///
    /// ```
    /// use urkin_kinematics::RobotModel;
    /// let robot = RobotModel::preset("ur5e").unwrap();
    /// // UR's zero pose: arm stretched horizontally along -x of the base.
    /// let pose = robot.forward(&[0.0; 6]).unwrap();
    /// let p = pose.translation.vector;
    /// assert!((p.x - (-0.425 - 0.3922)).abs() < 1e-12);
    /// assert!((p.y - (-0.1333 - 0.0996)).abs() < 1e-12);
    /// assert!((p.z - (0.1625 - 0.0997)).abs() < 1e-12);
    /// ```
    pub fn forward(&self, q: &Joints) -> Result<Isometry3<f64>> {
        let flange = self.flange_pose(q)?.to_isometry();
        Ok(self.base() * flange * self.tool())
    }
}
