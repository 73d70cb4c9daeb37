//! Analytic kinematics of UR/TM-type 6R arms (three parallel middle axes, offset wrist).
//!
//! What is here, following the project's reference (`spec/ur-kinematics.md`, after Villalobos,
//! Sanchez and Martell, *Robotics* 2022):
//! - [`RobotModel`]: DH lengths in metres, joint limits and names, base and tool frames, and a
//!   [`JointMap`] from the controller's joint angles to the DH angles; the [`presets`]
//!   `ur5-paper`, `ur3` .. `ur30`, Techman's `tm5-700` .. `tm14` and AUBO's `aubo-i3` ..
//!   `aubo-i10`.
//!
//! Joint angles in and out of [`RobotModel`]'s methods are the controller's; the free functions
//! that take [`DhParameters`] ([`fk::flange_closed_form`], [`jacobian::geometric_jacobian`],
//! [`Branch::of_joints`], ...) take DH angles ([`RobotModel::dh_angles`]). The two are the same
//! for Universal Robots' arms.
//! - Forward kinematics in closed form and as the DH product ([`fk`]).
//! - Inverse kinematics in eight fixed slots with a status each ([`ik`]).
//! - The geometric Jacobian, det J by eq 46 ([`jacobian`]) and a scale-aware
//!   [`SingularityReport`] ([`singularity`]).
//! - Selection of one solution by Algorithm 1 or Algorithm 2 ([`select`]).
//!
//! The crate does no I/O; every length is in metres and every angle in radians. Bad input gives
//! a [`KinematicsError`], never a panic.
//!
//! ```
//! use urkin_kinematics::{RobotModel, SolverSettings, algorithm1, WeightedDistance};
//!
//! let robot = RobotModel::preset("ur5e")?;
//! let pose = robot.forward(&[0.5, -1.0, 1.2, -1.7, -1.5, 0.3])?;
//! let settings = SolverSettings::DEFAULT;
//! let solutions = robot.inverse(&pose, &settings)?;
//! for (slot, q) in solutions.valid() {
//!     let back = robot.forward(&q)?;
//!     assert!((back.translation.vector - pose.translation.vector).norm() < 1e-12, "slot {slot}");
//! }
//! let home = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
//! let chosen = algorithm1(&robot, &solutions, &home, &settings, &WeightedDistance::UNIT).unwrap();
//! println!("slot {} ({})", chosen.slot, urkin_kinematics::Branch::of_slot(chosen.slot).label());
//! # Ok::<(), urkin_kinematics::KinematicsError>(())
//! ```

pub mod angles;
pub mod batch;
pub mod calibrated;
pub mod error;
pub mod fastmath;
pub mod fk;
pub mod ik;
pub mod jacobian;
pub mod model;
pub mod pose;
pub mod presets;
pub mod reference;
pub mod select;
pub mod settings;
pub mod singularity;

pub use angles::AnglePolicy;
pub use batch::{FlangeBatch, solve_flange_batch};
pub use calibrated::{Calibration, CalibrationCheck, Geometry, JointChain};
pub use error::{KinematicsError, Result};
pub use fk::{FlangeFrame, Joints};
pub use ik::{Branch, IkSolutions, SLOT_COUNT, Sign, Slot, SlotStatus};
pub use model::{DhParameters, JointLimits, JointMap, MAX_JOINT_ANGLE, RobotModel, ZeroConvention};
pub use select::{
    Alg2Outcome, FsmState, JointCost, Selected, WeightedDistance, algorithm1, algorithm2,
    joint_distance,
};
pub use settings::{SolverSettings, ValidityThresholds};
pub use singularity::{Family, Margins, SingularityReport};
