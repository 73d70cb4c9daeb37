//! Choosing one IK solution: Algorithm 1 (all solutions, least joint motion) and Algorithm 2
//! (a finite state machine that computes one solution).

mod alg1;
mod alg2;

use crate::error::{KinematicsError, Result};
use crate::fk::Joints;
use crate::ik::IkSolutions;

pub use alg1::{JointCost, WeightedDistance, algorithm1, least_motion};
pub use alg2::{FsmState, algorithm2};

/// What either algorithm returns: its choice, and the work it did to make it.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The solution, or `None` when no slot is valid (or none can be placed within the limits).
    pub selected: Option<Selected>,
    /// How the choice was made.
    pub work: SelectionWork,
}

/// The work behind a [`Selection`]: Algorithm 1 solves every slot, Algorithm 2 walks its states.
// Unboxed on purpose: a sweep returns one per sample, and a box would allocate each time.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum SelectionWork {
    /// Algorithm 1: the eight slots it chose among.
    AllSlots(IkSolutions),
    /// Algorithm 2: every state visited, in order, and how many angle values they computed (two
    /// per state visit, none for q3 when it is out of reach).
    StateMachine {
        /// The states visited.
        trace: Vec<FsmState>,
        /// Angle values computed.
        angles_computed: usize,
    },
}

impl Selection {
    /// The angle values computed to make the choice (eight slots' worth for Algorithm 1, less
    /// where a slot is out of reach).
    pub fn angles_computed(&self) -> usize {
        match &self.work {
            SelectionWork::AllSlots(solutions) => solutions.angles_computed(),
            SelectionWork::StateMachine {
                angles_computed, ..
            } => *angles_computed,
        }
    }

    /// Algorithm 2's states in the order visited; empty for Algorithm 1.
    pub fn trace(&self) -> &[FsmState] {
        match &self.work {
            SelectionWork::AllSlots(_) => &[],
            SelectionWork::StateMachine { trace, .. } => trace,
        }
    }

    /// The slots Algorithm 1 chose among; `None` for Algorithm 2, which solves only one.
    pub fn solutions(&self) -> Option<&IkSolutions> {
        match &self.work {
            SelectionWork::AllSlots(solutions) => Some(solutions),
            SelectionWork::StateMachine { .. } => None,
        }
    }
}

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
