//! Calibrated arms: the exact kinematics of one real arm as a chain of joint origins, solved by
//! refining the analytic solution of the UR-type table it perturbs (docs/calibrated-arms.md).
//!
//! A factory-calibrated Universal Robots arm is a UR-type arm only approximately: its joint axes
//! are a fraction of a milliradian off parallel and its links a fraction of a millimetre off
//! their nominal lengths, so the analytic solution misses its TCP by millimetres. A calibrated
//! [`RobotModel`] keeps the nearby UR-type table ([`RobotModel::dh`], [`RobotModel::joint_map`])
//! as the source of IK seeds, branch labels and singularity factors, and a [`JointChain`] as its
//! exact forward kinematics; every IK slot is the analytic seed refined by Newton's method on
//! the chain to [`REFINE_TOLERANCE`].

pub(crate) mod chain;
pub mod compare;
mod lanes;
pub(crate) mod refine;

use std::sync::Arc;

pub use chain::JointChain;
pub use refine::{MAX_NEWTON_STEPS, REFINE_TOLERANCE};

use crate::error::{KinematicsError, Result};
use crate::fk::Joints;
use crate::model::RobotModel;
use crate::pose::pose_distance;
use crate::settings::SolverSettings;

/// Which kinematics a model computes with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Geometry {
    /// An exact UR-type DH table: closed-form FK and IK.
    UrTypeDh,
    /// A calibrated chain of joint origins: its product as FK, analytic seeds refined by Newton's
    /// method as IK.
    CalibratedChain,
}

impl Geometry {
    /// Kebab-case name, as printed and serialised.
    pub fn name(self) -> &'static str {
        match self {
            Geometry::UrTypeDh => "ur-type-dh",
            Geometry::CalibratedChain => "calibrated-chain",
        }
    }
}

/// A calibrated model's chain and what the calibration file said of itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    chain: JointChain,
    hash: Option<String>,
    check: CalibrationCheck,
}

/// What the check at construction measured over its sample of configurations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CalibrationCheck {
    /// Configurations sampled.
    pub samples: usize,
    /// Of those, how many the IK recovered (among the slots with angles, within 1e-9 rad).
    pub recovered: usize,
    /// Largest distance (m) between the chain's flange and the nearby UR-type table's for the
    /// same joints: the calibration's size, which bounds how far the IK's fall-backs search.
    pub max_seed_offset_m: f64,
    /// Largest rotation angle (rad) between them.
    pub max_seed_rotation_rad: f64,
}

impl Calibration {
    /// The exact kinematics.
    pub fn chain(&self) -> &JointChain {
        &self.chain
    }

    /// The calibration's identifier as the file gives it (`calib_...` in Universal Robots'
    /// files), if any.
    pub fn hash(&self) -> Option<&str> {
        self.hash.as_deref()
    }

    /// What the check at construction measured.
    pub fn check(&self) -> &CalibrationCheck {
        &self.check
    }
}

/// Configurations the construction check samples.
const CHECK_SAMPLES: usize = 256;

/// Fewest of them the IK must recover; below, the chain is too far from its UR-type table for
/// the analytic seeds to converge. A real calibration recovers every one; a synthetic one of
/// 5 mm and 0.01 rad per joint misses about 0.4 % of configurations, near singular surfaces.
const CHECK_MIN_RECOVERED: usize = CHECK_SAMPLES - 6;

/// Points of the unit cube `[0, 1)^6` from splitmix64: the same on every run and machine.
fn uniform_configurations(seed: u64) -> impl Iterator<Item = [f64; 6]> {
    let mut state: u64 = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    std::iter::repeat(()).map(move |()| std::array::from_fn(|_| next()))
}

/// The check's configurations: every joint in `[-pi, pi)`.
fn check_configurations() -> impl Iterator<Item = Joints> {
    uniform_configurations(0x5eed_ca11_b4a7_e001)
        .take(CHECK_SAMPLES)
        .map(|u| u.map(|x| (x * 2.0 - 1.0) * std::f64::consts::PI))
}

impl RobotModel {
    /// The same arm with `chain` as its exact kinematics, the model's own DH table and joint map
    /// becoming the nearby UR-type table that seeds the IK ([`crate::JointChain`]). Limits, names,
    /// base and tool stay.
    ///
    /// The chain is checked on 256 seeded configurations: the IK must recover at least 250 of
    /// them, or the chain is refused as too far from UR-type for the seeds to converge
    /// ([`KinematicsError::DegenerateGeometry`], with what was measured).
    ///
    /// ```
    /// use nalgebra::{Isometry3, Vector3};
    /// use urkin_kinematics::{Geometry, JointChain, RobotModel, SolverSettings};
    /// let nominal = RobotModel::preset("ur5e")?;
    /// let exact = JointChain::of_dh(nominal.dh(), nominal.joint_map());
    /// // The elbow's axis 0.5 mrad off parallel and 0.3 mm further out.
    /// let mut origins = *exact.origins();
    /// origins[2] = origins[2]
    ///     * Isometry3::new(Vector3::new(0.0003, 0.0, 0.0), Vector3::new(0.0005, 0.0, 0.0));
    /// let chain = JointChain::new(origins, *exact.flange_offset(), *exact.signs())?;
    /// let robot = nominal.with_calibration(chain, Some("calib_example".into()))?;
    /// assert_eq!(robot.geometry(), Geometry::CalibratedChain);
    ///
    /// let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
    /// let pose = robot.forward(&q)?;
    /// let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT)?;
    /// for (_, s) in solutions.valid() {
    ///     let back = robot.forward(&s)?;
    ///     assert!((back.translation.vector - pose.translation.vector).norm() < 1e-12);
    /// }
    /// assert!(solutions.valid().any(|(_, s)| s.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9)));
    /// # Ok::<(), urkin_kinematics::KinematicsError>(())
    /// ```
    pub fn with_calibration(self, chain: JointChain, hash: Option<String>) -> Result<Self> {
        let mut nearby = self;
        nearby.calibration = None;
        let settings = SolverSettings::DEFAULT;
        let mut check = CalibrationCheck {
            samples: CHECK_SAMPLES,
            recovered: 0,
            max_seed_offset_m: 0.0,
            max_seed_rotation_rad: 0.0,
        };
        for q in check_configurations() {
            let exact = chain.flange(&q);
            let seed = nearby.flange_pose(&q)?;
            let (offset, rotation) = pose_distance(&exact.to_isometry(), &seed.to_isometry());
            check.max_seed_offset_m = check.max_seed_offset_m.max(offset);
            check.max_seed_rotation_rad = check.max_seed_rotation_rad.max(rotation);
        }
        // The IK's searches reach as far as the offsets just measured.
        let mut candidate = nearby.clone();
        candidate.calibration = Some(Arc::new(Calibration {
            chain: chain.clone(),
            hash: None,
            check,
        }));
        for q in check_configurations() {
            let exact = chain.flange(&q);
            let mut solutions = crate::ik::IkSolutions::unreachable();
            crate::ik::solve_flange_into(&candidate, &exact, &settings, &mut solutions);
            // Within the limits or not: the check is of the solver, not of the arm's range.
            let found = solutions
                .slots
                .iter()
                .filter_map(|s| s.joints)
                .any(|s| crate::angles::same_configuration(&s, &q, 1e-9));
            if found {
                check.recovered += 1;
            }
        }
        if check.recovered < CHECK_MIN_RECOVERED {
            return Err(KinematicsError::DegenerateGeometry(format!(
                "the calibrated chain is too far from the UR-type table {} for its analytic \
                 seeds to converge: the IK recovered {} of {} sampled configurations (at least \
                 {} needed); the chain's flange is up to {:.4} m and {:.4} rad from the table's \
                 for the same joints",
                nearby.name(),
                check.recovered,
                check.samples,
                CHECK_MIN_RECOVERED,
                check.max_seed_offset_m,
                check.max_seed_rotation_rad
            )));
        }
        candidate.calibration = Some(Arc::new(Calibration { chain, hash, check }));
        Ok(candidate)
    }

    /// Which kinematics the model computes with.
    pub fn geometry(&self) -> Geometry {
        match self.calibration {
            None => Geometry::UrTypeDh,
            Some(_) => Geometry::CalibratedChain,
        }
    }

    /// The calibration, for a calibrated model.
    pub fn calibration(&self) -> Option<&Calibration> {
        self.calibration.as_deref()
    }

    /// The same model without its calibration: the nearby UR-type table alone.
    pub fn nominal(&self) -> RobotModel {
        let mut model = self.clone();
        model.calibration = None;
        model
    }
}
