//! A serial chain of six revolute joints given by their origin transforms, the way a URDF (and
//! Universal Robots' `ur_description`) builds an arm: each joint's frame sits at a fixed
//! transform from the previous one and turns about its own z axis.

use nalgebra::{Isometry3, Matrix3, Matrix6, Vector3, Vector6};

use crate::error::{KinematicsError, Result, ensure_finite};
use crate::fk::{DH_ALPHA, FlangeFrame, Joints};
use crate::model::{DhParameters, JointMap};
use crate::pose::validate_isometry;

/// Six revolute joints, each turning about the z axis of its own frame.
///
/// The flange pose in the base frame is
/// `origins[0] Rz(s1 q1) origins[1] Rz(s2 q2) ... origins[5] Rz(s6 q6) flange`, with `q` the
/// controller's joint angles and `s` the axis signs (`+1` for every Universal Robots joint).
/// `origins[i]` is joint `i + 1`'s frame at zero angle in the frame of joint `i` (the base frame
/// for joint 1), as a URDF joint's `<origin>`; `flange` is the flange (`tool0`) in joint 6's frame.
///
/// ```
/// use urkin_kinematics::{JointChain, RobotModel};
/// let robot = RobotModel::preset("ur5e").unwrap();
/// let chain = JointChain::of_dh(robot.dh(), robot.joint_map());
/// let q = [0.4, -1.1, 1.3, -0.2, 0.9, 0.1];
/// let analytic = robot.forward(&q).unwrap();
/// let product = chain.flange(&q).to_isometry();
/// assert!((analytic.translation.vector - product.translation.vector).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct JointChain {
    origins: [Isometry3<f64>; 6],
    flange: Isometry3<f64>,
    pub(super) signs: [f64; 6],
    /// The seven fixed transforms as matrices, the form the products use.
    pub(super) rotations: [Matrix3<f64>; 7],
    pub(super) translations: [Vector3<f64>; 7],
}

/// The frames of one evaluation: each joint's axis and a point on it, and the flange.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChainFrames {
    /// Joint axes in the base frame, times the joint's axis sign.
    pub axes: [Vector3<f64>; 6],
    /// Joint frame origins in the base frame.
    pub points: [Vector3<f64>; 6],
    pub flange: FlangeFrame,
}

impl ChainFrames {
    /// The geometric Jacobian of the flange origin, rows `[v; omega]`, with respect to the
    /// controller's angles.
    pub fn jacobian(&self) -> Matrix6<f64> {
        let end = self.flange.position;
        let mut jacobian = Matrix6::zeros();
        for i in 0..6 {
            let z = self.axes[i];
            let linear = z.cross(&(end - self.points[i]));
            jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        jacobian
    }

    /// The Newton step `J^-1 error`: Gaussian elimination with partial pivoting on the Jacobian
    /// written straight into its rows (cheaper than forming the matrix for nalgebra's general
    /// LU); `None` for an exactly singular Jacobian or a step that is not finite.
    #[inline(always)]
    pub fn newton_step(&self, error: &Vector6<f64>) -> Option<Vector6<f64>> {
        let end = self.flange.position;
        let mut rows = [[0.0; 7]; 6];
        for (i, (z, point)) in self.axes.iter().zip(&self.points).enumerate() {
            let linear = z.cross(&(end - point));
            for k in 0..3 {
                rows[k][i] = linear[k];
                rows[k + 3][i] = z[k];
            }
        }
        for (row, e) in rows.iter_mut().zip(error.iter()) {
            row[6] = *e;
        }
        for column in 0..6 {
            let pivot = (column..6)
                .max_by(|&a, &b| rows[a][column].abs().total_cmp(&rows[b][column].abs()))
                .unwrap_or(column);
            rows.swap(column, pivot);
            let head = rows[column];
            if head[column] == 0.0 {
                return None;
            }
            for row in rows.iter_mut().skip(column + 1) {
                let factor = row[column] / head[column];
                for k in column..7 {
                    row[k] -= factor * head[k];
                }
            }
        }
        let mut step = Vector6::zeros();
        for column in (0..6).rev() {
            let row = &rows[column];
            let known: f64 = (column + 1..6).map(|k| row[k] * step[k]).sum();
            step[column] = (row[6] - known) / row[column];
        }
        step.iter().all(|v| v.is_finite()).then_some(step)
    }

    /// The pose error `[p_target - p; omega]` that takes the flange to `target`, `omega` the
    /// rotation vector of `R_target R^T` to first order (exact direction, `sin` of the angle).
    pub fn error_to(&self, target: &FlangeFrame) -> Vector6<f64> {
        pose_error(&self.flange, target)
    }
}

impl ChainFrames {
    /// The chain's own `(s3, s5, shoulder term)`: the quantities that vanish where its elbow
    /// stretches or folds, its wrist axes 4 and 6 line up, and its wrist point crosses the
    /// plane of axes 1 and 2. They are defined on the axes' lines (not on where a file puts the
    /// joint frames) and equal the UR-type factors of the DH angles on an exact UR-type chain,
    /// so the calibrated arm's branches are split by its own singular surfaces.
    pub fn singular_factors(&self, signs: &[f64; 6]) -> (f64, f64, f64) {
        let z: [Vector3<f64>; 6] = std::array::from_fn(|i| self.axes[i] * signs[i]);
        let p = &self.points;
        let s5 = z[3].cross(&z[5]).dot(&z[4]);
        let n = z[2];
        let across = |v: Vector3<f64>| v - n * v.dot(&n);
        let (upper, fore) = (across(p[2] - p[1]), across(p[3] - p[2]));
        let s3 = upper.cross(&fore).dot(&n) / (upper.norm() * fore.norm());
        let wrist_point = closest_point_on_line(p[5], z[5], p[4], z[4]);
        let sideways = z[0].cross(&z[1]).normalize();
        let shoulder = (wrist_point - p[0]).dot(&sideways);
        (s3, s5, shoulder)
    }
}

/// `1 - (u . v)^2` below which two unit axes count as parallel for their nearest points.
pub(crate) const PARALLEL_AXES: f64 = 1e-12;

/// The error `[p_target - p; omega]` that takes `from` to `target`, `omega` the rotation vector
/// of `R_target R^T` to first order (exact direction, `sin` of the angle).
pub(crate) fn pose_error(from: &FlangeFrame, target: &FlangeFrame) -> Vector6<f64> {
    let dp = target.position - from.position;
    let e = target.rotation * from.rotation.transpose();
    Vector6::new(
        dp.x,
        dp.y,
        dp.z,
        0.5 * (e[(2, 1)] - e[(1, 2)]),
        0.5 * (e[(0, 2)] - e[(2, 0)]),
        0.5 * (e[(1, 0)] - e[(0, 1)]),
    )
}

/// The point of the line `(a, u)` nearest the line `(b, v)` (`u`, `v` unit vectors); `a` when
/// they are parallel.
fn closest_point_on_line(
    a: Vector3<f64>,
    u: Vector3<f64>,
    b: Vector3<f64>,
    v: Vector3<f64>,
) -> Vector3<f64> {
    let w = a - b;
    let (uv, uw, vw) = (u.dot(&v), u.dot(&w), v.dot(&w));
    let denominator = 1.0 - uv * uv;
    if denominator < PARALLEL_AXES {
        return a;
    }
    a + u * ((uv * vw - uw) / denominator)
}

/// `Rz(theta) Tz(d) Tx(a) Rx(alpha)`, one row of a standard DH table without the joint's turn.
fn dh_link(theta: f64, a: f64, d: f64, alpha: f64) -> Isometry3<f64> {
    Isometry3::rotation(Vector3::z() * theta)
        * Isometry3::translation(0.0, 0.0, d)
        * Isometry3::translation(a, 0.0, 0.0)
        * Isometry3::rotation(Vector3::x() * alpha)
}

/// Quarter turns written exactly: `Rotation3::from_axis_angle(pi/2)` leaves 6e-17 where 0 is.
fn exact_quarter_turns(mut m: Matrix3<f64>) -> Matrix3<f64> {
    for v in m.iter_mut() {
        for exact in [-1.0, 0.0, 1.0] {
            if (*v - exact).abs() < 1e-15 {
                *v = exact;
            }
        }
    }
    m
}

impl JointChain {
    /// Largest length (m) of a joint origin's translation: longer than any link of this kind of
    /// arm; a larger value is almost always a table in millimetres.
    pub const MAX_OFFSET: f64 = DhParameters::MAX_LENGTH;

    /// A chain of joint origins (see the type's documentation), checked to be finite, proper
    /// rigid transforms with translations at most [`Self::MAX_OFFSET`] long, and axis signs of
    /// `+1` or `-1`.
    pub fn new(
        origins: [Isometry3<f64>; 6],
        flange: Isometry3<f64>,
        signs: [f64; 6],
    ) -> Result<Self> {
        for (i, origin) in origins.iter().chain(std::iter::once(&flange)).enumerate() {
            let what = if i < 6 {
                format!("origin of joint {}", i + 1)
            } else {
                "flange transform".to_owned()
            };
            validate_isometry(origin, &what)?;
            let length = origin.translation.vector.norm();
            if length > Self::MAX_OFFSET {
                return Err(KinematicsError::DegenerateGeometry(format!(
                    "{what} is {length} m from its parent, beyond {} m (lengths are in metres)",
                    Self::MAX_OFFSET
                )));
            }
        }
        for (j, sign) in signs.iter().enumerate() {
            if *sign != 1.0 && *sign != -1.0 {
                return Err(KinematicsError::InvalidSetting(format!(
                    "joint {}: axis sign {sign} is not 1 or -1",
                    j + 1
                )));
            }
        }
        let mut rotations = [Matrix3::identity(); 7];
        let mut translations = [Vector3::zeros(); 7];
        for (i, t) in origins.iter().chain(std::iter::once(&flange)).enumerate() {
            rotations[i] = exact_quarter_turns(*t.rotation.to_rotation_matrix().matrix());
            translations[i] = t.translation.vector;
        }
        Ok(Self {
            origins,
            flange,
            signs,
            rotations,
            translations,
        })
    }

    /// A chain from a standard DH table: joint `i` adds `Rz(theta_i + q_i) Tz(d_i) Tx(a_i)
    /// Rx(alpha_i)`, as Universal Robots' controllers report their calibrated kinematics
    /// (`theta` holds the joints' zero offsets).
    pub fn from_dh_table(
        theta: [f64; 6],
        a: [f64; 6],
        d: [f64; 6],
        alpha: [f64; 6],
    ) -> Result<Self> {
        for j in 0..6 {
            for (name, value) in [
                ("theta", theta[j]),
                ("a", a[j]),
                ("d", d[j]),
                ("alpha", alpha[j]),
            ] {
                ensure_finite(|| format!("DH {name} of joint {}", j + 1), value)?;
            }
        }
        let links: [Isometry3<f64>; 6] =
            std::array::from_fn(|j| dh_link(theta[j], a[j], d[j], alpha[j]));
        let origins = std::array::from_fn(|i| {
            if i == 0 {
                Isometry3::identity()
            } else {
                links[i - 1]
            }
        });
        Self::new(origins, links[5], [1.0; 6])
    }

    /// The chain of a UR-type DH table and joint map: the same kinematics as the analytic model,
    /// written as a product (used as the unperturbed reference of a calibration).
    pub fn of_dh(dh: &DhParameters, map: &JointMap) -> JointChain {
        let a = [0.0, dh.a2, dh.a3, 0.0, 0.0, 0.0];
        let d = [dh.d1, 0.0, 0.0, dh.d4, dh.d5, dh.d6];
        let links: [Isometry3<f64>; 6] =
            std::array::from_fn(|j| dh_link(map.offsets[j], a[j], d[j], DH_ALPHA[j]));
        let origins = std::array::from_fn(|i| {
            if i == 0 {
                Isometry3::identity()
            } else {
                links[i - 1]
            }
        });
        Self::new(origins, links[5], map.signs)
            .expect("a validated DH table and joint map make a valid chain")
    }

    /// The joint origins (see the type's documentation).
    pub fn origins(&self) -> &[Isometry3<f64>; 6] {
        &self.origins
    }

    /// The flange in joint 6's frame.
    pub fn flange_offset(&self) -> &Isometry3<f64> {
        &self.flange
    }

    /// `+1` where a joint turns about its frame's `+z`, `-1` where about `-z`.
    pub fn signs(&self) -> &[f64; 6] {
        &self.signs
    }

    /// The flange pose in the base frame; `q` must be finite.
    pub fn flange(&self, q: &Joints) -> FlangeFrame {
        self.frames(q).flange
    }

    /// Every joint frame of configuration `q` (controller angles), the axes and points a Jacobian
    /// needs and the flange.
    #[inline(always)]
    pub(crate) fn frames(&self, q: &Joints) -> ChainFrames {
        let mut r = self.rotations[0];
        let mut p = self.translations[0];
        let mut axes = [Vector3::zeros(); 6];
        let mut points = [Vector3::zeros(); 6];
        let (sines, cosines) =
            crate::fastmath::sin_cos6(&std::array::from_fn(|i| self.signs[i] * q[i]));
        for i in 0..6 {
            points[i] = p;
            axes[i] = r.column(2) * self.signs[i];
            let (s, c) = (sines[i], cosines[i]);
            let (x, y) = (r.column(0).into_owned(), r.column(1).into_owned());
            r.set_column(0, &(x * c + y * s));
            r.set_column(1, &(y * c - x * s));
            p += r * self.translations[i + 1];
            r *= self.rotations[i + 1];
        }
        ChainFrames {
            axes,
            points,
            flange: FlangeFrame {
                rotation: r,
                position: p,
            },
        }
    }

    /// Each joint's frame in the previous one's (the first in the base frame), turned by `q`,
    /// the flange folded into the last: the six transforms whose product is the flange pose,
    /// as a viewer's frame tree draws them.
    pub fn relative_links(&self, q: &Joints) -> [Isometry3<f64>; 6] {
        std::array::from_fn(|i| {
            let link = self.origins[i] * Isometry3::rotation(Vector3::z() * (self.signs[i] * q[i]));
            if i == 5 { link * self.flange } else { link }
        })
    }

    /// The geometric Jacobian of the flange origin in the base frame, rows `[v; omega]`, with
    /// respect to the controller's angles.
    pub fn jacobian(&self, q: &Joints) -> Matrix6<f64> {
        self.frames(q).jacobian()
    }
}
