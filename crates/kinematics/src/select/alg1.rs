//! Algorithm 1 (docs/kinematics.md, section 6): among all valid slots, the one with the least
//! joint motion.

use crate::error::Result;
use crate::fk::{FlangeFrame, Joints};
use crate::ik::{IkSolutions, solve_flange};
use crate::model::RobotModel;
use crate::select::{Selected, Selection, SelectionWork, validate_previous};
use crate::settings::SolverSettings;

/// A selection criterion: smaller is better. Steps 1-5 of Algorithm 1 do not depend on it.
pub trait JointCost {
    /// The cost of moving from `previous` to `candidate` (both as placed by the angle policy).
    fn cost(&self, previous: &Joints, candidate: &Joints) -> f64;
}

/// `sqrt(sum_i w_i (q_prev,i - q_i)^2)`; with unit weights this is eq 47.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WeightedDistance {
    /// Non-negative weight per joint.
    pub weights: [f64; 6],
}

impl WeightedDistance {
    /// Unit weights: the paper's criterion.
    pub const UNIT: WeightedDistance = WeightedDistance { weights: [1.0; 6] };
}

impl Default for WeightedDistance {
    fn default() -> Self {
        Self::UNIT
    }
}

impl JointCost for WeightedDistance {
    #[inline]
    fn cost(&self, previous: &Joints, candidate: &Joints) -> f64 {
        (0..6)
            .map(|i| self.weights[i] * (previous[i] - candidate[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

impl<F: Fn(&Joints, &Joints) -> f64> JointCost for F {
    fn cost(&self, previous: &Joints, candidate: &Joints) -> f64 {
        self(previous, candidate)
    }
}

/// Runs Algorithm 1 on a flange pose in the robot base frame: solves all eight slots, then
/// [`least_motion`] picks one. The slots come back with the choice, so a caller that also
/// needs them solves once.
pub fn algorithm1<C: JointCost + ?Sized>(
    model: &RobotModel,
    target: &FlangeFrame,
    previous: &Joints,
    settings: &SolverSettings,
    cost: &C,
) -> Selection {
    let solutions = solve_flange(model, target, settings);
    Selection {
        selected: least_motion(model, &solutions, previous, settings, cost),
        work: SelectionWork::AllSlots(solutions),
    }
}

/// Step 6: the valid slot of least cost from `previous`; ties go to the lower slot.
///
/// Each valid slot is first placed by the angle policy relative to `previous`; a slot with a
/// joint that cannot be placed inside its limits is skipped.
pub fn least_motion<C: JointCost + ?Sized>(
    model: &RobotModel,
    solutions: &IkSolutions,
    previous: &Joints,
    settings: &SolverSettings,
    cost: &C,
) -> Option<Selected> {
    let mut best: Option<(Selected, f64)> = None;
    for (slot, q) in solutions.valid() {
        let Some(joints) = settings.angles.place_all(&q, previous, model.limits()) else {
            continue;
        };
        let c = cost.cost(previous, &joints);
        if best.as_ref().is_none_or(|(_, b)| c < *b) {
            best = Some((Selected { slot, joints }, c));
        }
    }
    best.map(|(s, _)| s)
}

impl RobotModel {
    /// Runs Algorithm 1 on a TCP pose in the world frame with the paper's criterion (unit
    /// weights); [`RobotModel::select_algorithm1_by`] takes any [`JointCost`].
    pub fn select_algorithm1(
        &self,
        tcp_in_world: &nalgebra::Isometry3<f64>,
        previous: &Joints,
        settings: &SolverSettings,
    ) -> Result<Selection> {
        self.select_algorithm1_by(tcp_in_world, previous, settings, &WeightedDistance::UNIT)
    }

    /// Runs Algorithm 1 on a TCP pose in the world frame with the criterion `cost` (for
    /// instance per-joint weights, [`WeightedDistance`]), after the same checks of the settings,
    /// the previous configuration and the pose as [`RobotModel::select_algorithm1`].
    ///
    /// ```
    /// use urkin_kinematics::{RobotModel, SolverSettings, WeightedDistance};
    /// let robot = RobotModel::preset("ur5e").unwrap();
    /// let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
    /// let pose = robot.forward(&q).unwrap();
    /// let settings = SolverSettings::DEFAULT;
    /// let unit = robot.select_algorithm1_by(&pose, &q, &settings, &WeightedDistance::UNIT).unwrap();
    /// assert_eq!(unit, robot.select_algorithm1(&pose, &q, &settings).unwrap());
    /// ```
    pub fn select_algorithm1_by<C: JointCost + ?Sized>(
        &self,
        tcp_in_world: &nalgebra::Isometry3<f64>,
        previous: &Joints,
        settings: &SolverSettings,
        cost: &C,
    ) -> Result<Selection> {
        settings.validate()?;
        validate_previous(previous)?;
        let target = self.flange_target(tcp_in_world)?;
        Ok(algorithm1(self, &target, previous, settings, cost))
    }
}
