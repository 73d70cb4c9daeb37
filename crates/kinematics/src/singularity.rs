//! How close a joint vector is to each singularity family, on a scale that does not depend on the
//! robot's size.
//!
//! # Margins
//!
//! Each family has a dimensionless margin in `[0, 1]`, 0 on the singular set:
//! - wrist: `|s5|`;
//! - elbow: `|s3|`;
//! - shoulder: `|d5 s234 + a2 c2 + a3 c23| / L` with `L = |a2| + |a3| + |d5|`, the largest value the
//!   shoulder term can take, i.e. the wrist point's distance from axis 1 (in the arm plane) as a
//!   fraction of the longest it can be.
//!
//! With these, `det J / (a2 a3 L) = s3 s5 (shoulder term / L)`: the product of the three signed
//! margins, so `|det J|` is exactly `|a2 a3| L` times the product of the margins.
//!
//! # Conditioning
//!
//! The singular values come from the Jacobian with its linear rows divided by `L`
//! (`J_s = diag(I/L, I) J`), so that metres and radians weigh alike whatever the robot's size;
//! `condition_number = sigma_max / sigma_min` and `manipulability = sqrt(det(J_s J_s^T)) =
//! |det J| / L^3` are of that scaled Jacobian.

use faer::Mat;
use nalgebra::Matrix6;

use crate::error::{KinematicsError, Result, ensure_finite_joints};
use crate::fk::Joints;
use crate::jacobian::{det_from_factors, geometric_jacobian};
use crate::model::{DhParameters, RobotModel};

/// A singularity family (docs/kinematics.md, section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// `s5 = 0`: axes 4 and 6 parallel.
    Wrist,
    /// `s3 = 0`: arm stretched or folded.
    Elbow,
    /// Shoulder term `= 0`: the wrist centre line crosses axis 1.
    Shoulder,
}

impl Family {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Wrist => "wrist",
            Family::Elbow => "elbow",
            Family::Shoulder => "shoulder",
        }
    }
}

/// Dimensionless distance to each family (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Margins {
    /// `|s5|`.
    pub wrist: f64,
    /// `|s3|`.
    pub elbow: f64,
    /// `|shoulder term| / L`.
    pub shoulder: f64,
}

impl Margins {
    /// Margins of a joint vector, from the factors of eq 46 only (cheap: no Jacobian).
    pub fn of(model: &RobotModel, q: &Joints) -> Margins {
        Margins::with_det(model, q).0
    }

    /// The margins and `det J` (eq 46, m^3) of a joint vector, from one evaluation of eq 46's
    /// factors; the same values as [`Margins::of`] and
    /// [`det_closed_form`](crate::det_closed_form), for half the sines and cosines of
    /// calling both. `q` is in the controller's angles and `det J` is that of the Jacobian with
    /// respect to them: the DH one times [`JointMap::determinant_sign`](crate::JointMap).
    ///
    /// ```
    /// use urkin_kinematics::{Margins, RobotModel, det_closed_form};
    /// let robot = RobotModel::preset("ur5e").unwrap();
    /// let q = [0.3, -1.1, 1.4, -0.6, 0.9, 0.2];
    /// let (margins, det) = Margins::with_det(&robot, &q);
    /// assert_eq!(margins, Margins::of(&robot, &q));
    /// assert_eq!(det, det_closed_form(robot.dh(), &robot.dh_angles(&q)));
    /// ```
    ///
    /// On a calibrated model ([`RobotModel::with_calibration`]) the margins are those of the
    /// nearby UR-type table at `q` (approximations, off by about the calibration's size) and
    /// `det J` is the calibrated chain's, computed numerically.
    pub fn with_det(model: &RobotModel, q: &Joints) -> (Margins, f64) {
        let dh = model.dh();
        let (s3, s5, shoulder) = model.singular_factors(q);
        let det = match model.calibration() {
            Some(calibration) => calibration.chain().jacobian(q).determinant(),
            None => model
                .joint_map()
                .controller_determinant(det_from_factors(dh, s3, s5, shoulder)),
        };
        (Margins::from_factors(dh, s3, s5, shoulder), det)
    }

    /// The margins from eq 46's factors (as [`crate::jacobian::singular_factors`] returns them).
    fn from_factors(dh: &DhParameters, s3: f64, s5: f64, shoulder: f64) -> Margins {
        Margins {
            wrist: s5.abs(),
            elbow: s3.abs(),
            shoulder: shoulder.abs() / dh.characteristic_length(),
        }
    }

    /// The family with the smallest margin and that margin (wrist first on a tie).
    pub fn nearest(&self) -> (Family, f64) {
        let mut nearest = (Family::Wrist, self.wrist);
        for (family, margin) in [
            (Family::Elbow, self.elbow),
            (Family::Shoulder, self.shoulder),
        ] {
            if margin < nearest.1 {
                nearest = (family, margin);
            }
        }
        nearest
    }
}

/// Everything about a joint vector's closeness to singularity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SingularityReport {
    /// `sin q3` of the DH angle q3 (the controller's angle through the [`crate::JointMap`]).
    pub s3: f64,
    /// `sin q5` of the DH angle q5.
    pub s5: f64,
    /// `d5 s234 + a2 c2 + a3 c23` (m).
    pub shoulder_term_m: f64,
    /// Dimensionless margins.
    pub margins: Margins,
    /// The family with the smallest margin.
    pub nearest: Family,
    /// That margin.
    pub nearest_margin: f64,
    /// `L = |a2| + |a3| + |d5|` (m), the normalising length.
    pub characteristic_length_m: f64,
    /// det J by eq 46 (m^3), of the Jacobian with respect to the controller's angles.
    pub det_closed_form_m3: f64,
    /// det J of the numeric 6x6 Jacobian with respect to the controller's angles (m^3).
    pub det_numeric_m3: f64,
    /// Smallest singular value of the scaled Jacobian.
    pub sigma_min: f64,
    /// Largest singular value of the scaled Jacobian.
    pub sigma_max: f64,
    /// `sigma_max / sigma_min` of the scaled Jacobian (infinite at a singularity).
    pub condition_number: f64,
    /// `sqrt(det(J_s J_s^T))` of the scaled Jacobian.
    pub manipulability: f64,
}

impl RobotModel {
    /// The geometric Jacobian of the flange origin in the base frame, rows `[v; omega]`, with
    /// respect to the controller's joint angles `q`: [`geometric_jacobian`] of the DH angles with
    /// each column multiplied by its joint's sign ([`crate::JointMap`]).
    ///
    /// ```
    /// use urkin_kinematics::RobotModel;
    /// let robot = RobotModel::preset("tm5-900").unwrap();
    /// let q = [0.1, -0.4, 1.2, 0.3, 1.0, 0.2];
    /// let h = 1e-6;
    /// let mut plus = q;
    /// plus[2] += h;
    /// let moved = (robot.forward(&plus).unwrap().translation.vector
    ///     - robot.forward(&q).unwrap().translation.vector) / h;
    /// let column = robot.jacobian(&q).unwrap().fixed_view::<3, 1>(0, 2).into_owned();
    /// assert!((moved - column).norm() < 1e-5);
    /// ```
    pub fn jacobian(&self, q: &Joints) -> Result<Matrix6<f64>> {
        ensure_finite_joints(q)?;
        Ok(match self.calibration() {
            Some(calibration) => calibration.chain().jacobian(q),
            None => self.jacobian_of_dh_angles(&self.dh_angles(q)),
        })
    }

    fn jacobian_of_dh_angles(&self, dh_angles: &crate::DhAngles) -> Matrix6<f64> {
        let mut jacobian = geometric_jacobian(self.dh(), dh_angles);
        for (j, sign) in self.joint_map().signs.iter().enumerate() {
            if *sign < 0.0 {
                jacobian.column_mut(j).neg_mut();
            }
        }
        jacobian
    }

    /// The singularity report of a joint vector (in the controller's angles).
    ///
    /// ```
    /// use urkin_kinematics::{Family, RobotModel};
    /// let robot = RobotModel::preset("ur5e").unwrap();
    /// // q5 = 0.001: nearly wrist-singular.
    /// let report = robot.singularity_report(&[0.2, -1.0, 1.5, -0.5, 1e-3, 0.0]).unwrap();
    /// assert_eq!(report.nearest, Family::Wrist);
    /// assert!((report.margins.wrist - 1e-3).abs() < 1e-9);
    /// ```
    pub fn singularity_report(&self, q: &Joints) -> Result<SingularityReport> {
        ensure_finite_joints(q)?;
        let dh = self.dh();
        let length = dh.characteristic_length();
        let dh_angles = self.dh_angles(q);
        let (s3, s5, shoulder) = self.singular_factors(q);
        let margins = Margins::from_factors(dh, s3, s5, shoulder);
        let (nearest, nearest_margin) = margins.nearest();
        let map = self.joint_map();
        let jacobian = match self.calibration() {
            Some(calibration) => calibration.chain().jacobian(q),
            None => self.jacobian_of_dh_angles(&dh_angles),
        };
        let scaled = Mat::<f64>::from_fn(6, 6, |i, j| {
            if i < 3 {
                jacobian[(i, j)] / length
            } else {
                jacobian[(i, j)]
            }
        });
        let sigma = scaled.singular_values().map_err(|e| {
            KinematicsError::Numerical(format!("SVD of the Jacobian did not converge: {e:?}"))
        })?;
        let sigma_max = sigma[0];
        let sigma_min = sigma[5];
        Ok(SingularityReport {
            s3,
            s5,
            shoulder_term_m: shoulder,
            margins,
            nearest,
            nearest_margin,
            characteristic_length_m: length,
            det_closed_form_m3: map.controller_determinant(det_from_factors(dh, s3, s5, shoulder)),
            det_numeric_m3: jacobian.determinant(),
            sigma_min,
            sigma_max,
            condition_number: if sigma_min > 0.0 {
                sigma_max / sigma_min
            } else {
                f64::INFINITY
            },
            manipulability: sigma.iter().product(),
        })
    }
}
