//! Choosing one IK solution: Algorithm 1 (all solutions, least joint motion) and Algorithm 2
//! (a finite state machine that computes one solution).

pub mod alg1;
pub mod alg2;

use crate::error::{KinematicsError, Result};
use crate::fk::Joints;

pub use alg1::{JointCost, WeightedDistance, algorithm1};
pub use alg2::{Alg2Outcome, FsmState, algorithm2};

/// A chosen solution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Selected {
    /// The IK slot it comes from (its branch).
    pub slot: usize,
    /// Joint angles as placed by the angle policy relative to the previous configuration.
    pub joints: Joints,
}

/// Eq 48: `sqrt(sum_i (q_prev,i - q_i)^2)`, the plain Euclidean joint displacement (rad).
pub fn joint_distance(previous: &Joints, q: &Joints) -> f64 {
    previous
        .iter()
        .zip(q)
        .map(|(p, c)| (p - c) * (p - c))
        .sum::<f64>()
        .sqrt()
}

/// Checks that the previous configuration is finite and within [`crate::MAX_JOINT_ANGLE`], the
/// widest joint range a model can have: beyond it, it is no configuration of the arm, and the
/// joint motion from it (eq 47, 48) is meaningless or infinite.
pub(crate) fn validate_previous(previous: &Joints) -> Result<()> {
    for (i, v) in previous.iter().enumerate() {
        if !v.is_finite() {
            return Err(KinematicsError::NonFinite {
                what: format!("previous joint {}", i + 1),
                value: *v,
            });
        }
        if v.abs() > crate::MAX_JOINT_ANGLE {
            return Err(KinematicsError::InvalidSetting(format!(
                "previous joint {} = {v:e} rad is beyond +-{:.6} rad, the widest joint range",
                i + 1,
                crate::MAX_JOINT_ANGLE
            )));
        }
    }
    Ok(())
}
