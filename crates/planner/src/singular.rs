//! The one test for a singular crossing: a singular factor with opposite nonzero signs at two
//! configurations of one continuous motion.

use urkin_kinematics::{Family, Joints, RobotModel};

/// The families in the order their factors are kept and tested.
const FAMILIES: [Family; 3] = [Family::Wrist, Family::Elbow, Family::Shoulder];

/// Whether two factor values have opposite nonzero signs. Signs are compared, not multiplied: a
/// product of two tiny factors can underflow.
fn opposite(a: f64, b: f64) -> bool {
    (a > 0.0 && b < 0.0) || (a < 0.0 && b > 0.0)
}

/// The singular factors (docs/kinematics.md, section 4) at one configuration, in the order
/// `s5` (wrist), `s3` (elbow), the shoulder term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FactorSigns([f64; 3]);

impl FactorSigns {
    /// The factors at `q`.
    pub fn of(model: &RobotModel, q: &Joints) -> FactorSigns {
        let (s3, s5, shoulder) = model.singular_factors(q);
        FactorSigns([s5, s3, shoulder])
    }

    /// The first family (wrist, elbow, shoulder) whose factor has opposite nonzero signs here and
    /// at `other`: a continuous motion between the two crosses that singular set.
    pub fn first_change(&self, other: &FactorSigns) -> Option<Family> {
        FAMILIES
            .into_iter()
            .zip(self.0.iter().zip(&other.0))
            .find(|(_, (a, b))| opposite(**a, **b))
            .map(|(family, _)| family)
    }

    /// Whether `family`'s factor has opposite nonzero signs here and at `other`.
    pub fn changes(&self, other: &FactorSigns, family: Family) -> bool {
        let f = FAMILIES
            .iter()
            .position(|&x| x == family)
            .expect("every family has a factor");
        opposite(self.0[f], other.0[f])
    }
}

/// The sign of each singular factor where it was last seen nonzero along one continuous motion.
///
/// Joints move continuously along every path and trajectory urkin builds, so a factor that turns
/// up with the opposite sign has passed through zero in between (intermediate value theorem): the
/// motion crossed that singular set, however far from it the samples are. This makes a crossing
/// independent of the sampling: a step across `s5 = 0` with ends at `s5 = +-0.01` is a crossing
/// as much as one with an end at `1e-5`, and so is `+0.01, 0, -0.01` over two steps. A factor
/// that only touches zero, or starts or ends there (a path leaving UR's zero pose, say), does not
/// cross; the margin there is still reported.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SignTracker(FactorSigns);

impl SignTracker {
    /// The signs at the start of a motion.
    pub fn at(model: &RobotModel, q: &Joints) -> SignTracker {
        SignTracker(FactorSigns::of(model, q))
    }

    /// Moves on to `q`: the first family whose factor changed sign since it was last nonzero.
    pub fn advance(&mut self, model: &RobotModel, q: &Joints) -> Option<Family> {
        let now = FactorSigns::of(model, q);
        let crossed = self.0.first_change(&now);
        for (last, factor) in self.0.0.iter_mut().zip(now.0) {
            if factor != 0.0 {
                *last = factor;
            }
        }
        crossed
    }
}

/// The first singularity family (wrist, elbow, shoulder) whose factor has opposite nonzero signs
/// at `a` and `b`: the motion from `a` to `b` crosses it (the planner tracks these signs along
/// a path).
pub fn factor_sign_change(model: &RobotModel, a: &Joints, b: &Joints) -> Option<Family> {
    FactorSigns::of(model, a).first_change(&FactorSigns::of(model, b))
}
