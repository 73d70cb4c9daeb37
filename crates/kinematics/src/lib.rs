//! Analytic kinematics of UR/TM-type 6R arms (three parallel middle axes, offset wrist).
//!
//! What is here (after Villalobos, Sanchez and Martell, *Robotics* 2022):
//! - [`RobotModel`]: DH lengths in metres, joint limits and names, base and tool frames, and a
//!   [`JointMap`] from the controller's joint angles to the DH angles; the presets
//!   ([`preset_names`]) `ur5-paper`, `ur3` .. `ur30`, Techman's `tm5-700` .. `tm14` and AUBO's
//!   `aubo-i3` .. `aubo-i10`; a factory-calibrated arm's exact [`JointChain`].
//!
//! Joint angles in and out of [`RobotModel`]'s methods are the controller's ([`Joints`]); the
//! free functions that take [`DhParameters`] ([`flange_closed_form`], [`geometric_jacobian`],
//! [`Branch::of_joints`], ...) take [`DhAngles`], which [`RobotModel::dh_angles`] gives. The two
//! are equal for Universal Robots' arms.
//! - Forward kinematics in closed form and as the DH product ([`RobotModel::forward`]).
//! - Inverse kinematics in eight fixed slots with a status each ([`RobotModel::inverse`],
//!   [`solve_flange_batch`]).
//! - The geometric Jacobian, det J by eq 46 ([`det_closed_form`]) and a scale-aware
//!   [`SingularityReport`].
//! - Selection of one solution by Algorithm 1 or Algorithm 2 ([`algorithm1`], [`algorithm2`]):
//!   the same inputs, one [`Selection`] out.
//!
//! The method is written up in the repository's `docs/kinematics.md`.
//!
//! The crate does no I/O; every length is in metres and every angle in radians. Bad input gives
//! a [`KinematicsError`], never a panic.
//!
//! ```
//! use urkin_kinematics::{RobotModel, SolverSettings};
//!
//! let robot = RobotModel::preset("ur5e")?;
//! let pose = robot.forward(&[0.5, -1.0, 1.2, -1.7, -1.5, 0.3])?;
//! let settings = SolverSettings::DEFAULT;
//! let solutions = robot.inverse(&pose, &settings)?;
//! for (slot, q) in solutions.valid() {
//!     let back = robot.forward(&q)?;
//!     assert!((back.translation.vector - pose.translation.vector).norm() < 1e-12, "slot {slot}");
//! }
//! // Both algorithms take the same inputs and return a `Selection`.
//! let home = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
//! let one = robot.select_algorithm1(&pose, &home, &settings)?;
//! let two = robot.select_algorithm2(&pose, &home, &settings)?;
//! let chosen = one.selected.unwrap();
//! println!("slot {} ({})", chosen.slot, urkin_kinematics::Branch::of_slot(chosen.slot).label());
//! println!("Algorithm 2 visited states {:?}", two.trace());
//! # Ok::<(), urkin_kinematics::KinematicsError>(())
//! ```

// Every module is private: the crate's surface is the list below, by topic.
mod angles;
mod batch;
mod calibrated;
mod error;
mod fastmath;
mod fk;
mod ik;
mod jacobian;
mod model;
mod pose;
mod presets;
mod reference;
mod select;
mod settings;
mod singularity;

// Robot models: the DH table, limits, the controller-to-DH joint map, presets.
pub use model::{
    DhParameters, JointLimits, JointMap, MAX_JOINT_ANGLE, RobotModel, UR_JOINT_NAMES,
    ZeroConvention,
};
pub use presets::{PRESETS, PresetSpec, preset_names};

// Calibrated arms: the exact joint chain and how far it is from its nominal table.
pub use calibrated::compare::{AxisOffset, CalibrationComparison, Spread, compare_with_nominal};
pub use calibrated::{
    Calibration, CalibrationCheck, Geometry, JointChain, MAX_NEWTON_STEPS, REFINE_TOLERANCE,
};

// Joint angles: the controller's (`Joints`) and the DH table's (`DhAngles`), windings.
pub use angles::{AnglePolicy, nearest_winding, windings, wrap_to_pi};
pub use fk::{DhAngles, Joints};

// Poses: validated construction and distances.
pub use pose::{
    INPUT_TOLERANCE, MAX_ROTATION_VECTOR, ORTHONORMAL_TOLERANCE, pose_distance, pose_from_matrix,
    pose_from_quaternion, pose_from_rotation_vector, pose_from_row_major, rotation_vector_pose,
    validate_isometry, validate_rotation_matrix,
};

// Forward kinematics on a DH table (the model's methods cover calibrated arms too).
pub use fk::{
    DH_ALPHA, FlangeFrame, dh_frames, dh_transform, flange_closed_form, flange_dh_product,
};

// Inverse kinematics: eight fixed slots, one at a time or in batches.
pub use batch::{FlangeBatch, solve_flange_batch};
pub use ik::{
    Branch, DUPLICATE_TOLERANCE, IkSolutions, SLOT_COUNT, Sign, Slot, SlotStatus, solve_flange,
    solve_flange_into,
};

// The Jacobian, det J in closed form, singular margins.
pub use jacobian::{det_closed_form, geometric_jacobian, singular_factors};
pub use singularity::{Family, Margins, SingularityReport};

// Choosing one solution.
pub use select::{
    FsmState, JointCost, Selected, Selection, SelectionWork, WeightedDistance, algorithm1,
    algorithm2, joint_distance, least_motion,
};

// Settings and errors.
pub use error::{KinematicsError, Result};
pub use settings::{SolverSettings, ValidityThresholds};

// The reference experiment's data (docs/kinematics.md, the paper's Table 2).
pub use reference::{PAPER_ROBOT, PAPER_TABLE2};
