//! Inverse kinematics: all eight analytic candidates in eight fixed slots.
//!
//! Slot `4 i1 + 2 i5 + i3` holds q1 branch `i1`, q5 branch `i5` and q3 branch `i3` (0 = `+`,
//! 1 = `-`), the order of docs/kinematics.md, section 3. A slot index therefore always names the
//! same branch, whatever the target; its [`SlotStatus`] says whether the candidate is usable.

pub(crate) mod kernel;
pub(crate) mod steps;

use nalgebra::Isometry3;

pub use steps::Sign;
use steps::{Consts, Target};

use crate::error::Result;
use crate::fk::{FlangeFrame, Joints};
use crate::model::RobotModel;
use crate::pose::validate_isometry;
use crate::settings::SolverSettings;

/// Number of IK slots.
pub const SLOT_COUNT: usize = 8;

/// Two slots whose angles agree within this (rad, per joint, modulo 2 pi) are duplicates.
///
/// At an exactly singular target the two coinciding branches come back up to a few 1e-8 rad
/// apart (the pose fixes q3 and q1 there only to the square root of the rounding error), so the
/// tolerance sits above that.
pub const DUPLICATE_TOLERANCE: f64 = 1e-6;

/// The branch a slot holds: one sign per `+-` choice of the analytic solution.
///
/// Names follow the usual UR vocabulary, defined here by the branch signs:
/// shoulder *left* / *right* = the `+` / `-` root of q1 (eq 14); wrist *up* / *down* = `s5 > 0` /
/// `s5 < 0` (eq 16); elbow *up* / *down* = `s3 > 0` / `s3 < 0` (eq 24). The signs are of the DH
/// angles, so a slot keeps its branch whatever the controller calls its joints: on a Techman arm
/// ([`crate::JointMap`]) elbow *up* is a negative joint 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub struct Branch {
    /// q1 root.
    pub shoulder: Sign,
    /// q5 sign.
    pub wrist: Sign,
    /// q3 sign.
    pub elbow: Sign,
}

impl Branch {
    /// The branch held by `slot` (0..8).
    pub fn of_slot(slot: usize) -> Branch {
        let sign = |bit: usize| if bit == 0 { Sign::Plus } else { Sign::Minus };
        Branch {
            shoulder: sign((slot >> 2) & 1),
            wrist: sign((slot >> 1) & 1),
            elbow: sign(slot & 1),
        }
    }

    /// The branch a joint vector lies on, from the signs that define the branches: the q1 root
    /// (`+` where the shoulder term `d5 s234 + a2 c2 + a3 c23` is negative, as eq 14 gives it),
    /// the sign of `s5` and the sign of `s3`. Exactly singular factors count as `+`.
    pub fn of_joints(dh: &crate::DhParameters, q: &crate::DhAngles) -> Branch {
        let (s3, s5, shoulder) = crate::jacobian::singular_factors(dh, q);
        Branch::of_factors(s3, s5, shoulder)
    }

    /// The branch of a configuration whose singular factors are `(s3, s5, shoulder term)`, as
    /// [`Branch::of_joints`] reads them.
    pub fn of_factors(s3: f64, s5: f64, shoulder: f64) -> Branch {
        let sign = |negative: bool| if negative { Sign::Minus } else { Sign::Plus };
        Branch {
            shoulder: sign(shoulder > 0.0),
            wrist: sign(s5 < 0.0),
            elbow: sign(s3 < 0.0),
        }
    }

    /// The slot holding this branch.
    pub fn slot(&self) -> usize {
        4 * self.shoulder.index() + 2 * self.wrist.index() + self.elbow.index()
    }

    /// A readable label, e.g. `"shoulder left, wrist up, elbow down"`.
    pub fn label(&self) -> String {
        let pick = |s: Sign, plus: &'static str, minus: &'static str| match s {
            Sign::Plus => plus,
            Sign::Minus => minus,
        };
        format!(
            "shoulder {}, wrist {}, elbow {}",
            pick(self.shoulder, "left", "right"),
            pick(self.wrist, "up", "down"),
            pick(self.elbow, "up", "down")
        )
    }

    /// The signs as `"q1+ q5- q3+"`.
    pub fn signs(&self) -> String {
        format!(
            "q1{} q5{} q3{}",
            self.shoulder.symbol(),
            self.wrist.symbol(),
            self.elbow.symbol()
        )
    }
}

/// Whether a slot's candidate is a usable solution, and if not, why not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SlotStatus {
    /// A regular solution inside the joint limits.
    Valid,
    /// `|s5|` at or below the threshold: axes 4 and 6 parallel, q6 undetermined.
    WristSingular,
    /// `|s3|` at or below the threshold: arm stretched or folded.
    ElbowSingular,
    /// The shoulder term at or below the threshold: the wrist centre line crosses axis 1.
    ShoulderSingular,
    /// `c3^2 > 1` for this (q1, q5): the wrist point is beyond the arm's reach.
    OutOfReach,
    /// q1 has no real solution: no slot can reach the pose.
    Unreachable,
    /// A regular solution, but some joint has no admissible angle inside its position limits.
    OutsideLimits,
    /// Calibrated arms only: Newton's method did not take the analytic seed to the target on the
    /// calibrated chain, or took it to a configuration of another branch.
    NotConverged,
}

impl SlotStatus {
    /// Kebab-case name, as printed and serialised.
    pub fn name(self) -> &'static str {
        match self {
            SlotStatus::Valid => "valid",
            SlotStatus::WristSingular => "wrist-singular",
            SlotStatus::ElbowSingular => "elbow-singular",
            SlotStatus::ShoulderSingular => "shoulder-singular",
            SlotStatus::OutOfReach => "out-of-reach",
            SlotStatus::Unreachable => "unreachable",
            SlotStatus::OutsideLimits => "outside-limits",
            SlotStatus::NotConverged => "not-converged",
        }
    }
}

/// One of the eight IK candidates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slot {
    /// The branch this slot always holds.
    pub branch: Branch,
    /// Whether the candidate is usable.
    pub status: SlotStatus,
    /// All six angles in the policy's canonical form (`(-pi, pi]`), where they are determined:
    /// `None` for unreachable, out-of-reach and wrist-singular candidates.
    pub joints: Option<Joints>,
    /// The shoulder term `d5 s234 + a2 c2 + a3 c23` (m) where `joints` is known. It is computed
    /// once per q1 root from the target (the value the planar step solves for), so the slots of
    /// one shoulder branch share it.
    pub shoulder_term: Option<f64>,
    /// The lowest-numbered slot this one coincides with, if any (common at singular targets).
    pub duplicate_of: Option<usize>,
}

impl Slot {
    fn empty(index: usize, status: SlotStatus) -> Slot {
        Slot {
            branch: Branch::of_slot(index),
            status,
            joints: None,
            shoulder_term: None,
            duplicate_of: None,
        }
    }

    /// Whether the candidate is a usable solution.
    pub fn is_valid(&self) -> bool {
        self.status == SlotStatus::Valid
    }
}

/// The eight slots for one target pose.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolutions {
    /// Slot `i` holds [`Branch::of_slot`]`(i)`.
    pub slots: [Slot; SLOT_COUNT],
}

impl IkSolutions {
    /// Every slot [`SlotStatus::Unreachable`].
    pub(crate) fn unreachable() -> IkSolutions {
        IkSolutions {
            slots: std::array::from_fn(|i| Slot::empty(i, SlotStatus::Unreachable)),
        }
    }

    /// Whether q1 has a real solution (otherwise every slot is [`SlotStatus::Unreachable`]).
    pub fn reachable(&self) -> bool {
        self.slots[0].status != SlotStatus::Unreachable
    }

    /// The valid slots with their joints, in slot order.
    pub fn valid(&self) -> impl Iterator<Item = (usize, Joints)> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.is_valid())
            .filter_map(|(i, s)| s.joints.map(|q| (i, q)))
    }

    /// How many slots are valid.
    pub fn valid_count(&self) -> usize {
        self.valid().count()
    }

    /// How many angle values the eight-slot solution computed, counted like Algorithm 2's
    /// [`crate::Selection::angles_computed`]: two per step and branch reached (38 at most).
    pub fn angles_computed(&self) -> usize {
        if !self.reachable() {
            return 0;
        }
        let mut count = 2; // q1 +-
        for shoulder in [0, 4] {
            count += 2; // q5 +-
            for pair in [shoulder, shoulder + 2] {
                match self.slots[pair].status {
                    SlotStatus::WristSingular => {}
                    SlotStatus::OutOfReach => count += 2, // q6, q234
                    _ => count += 2 + 2 + 2 * 2,          // q6, q234; q3 +-; (q2, q4) per q3
                }
            }
        }
        count
    }
}

/// Solves for the flange pose in the robot base frame (no base or tool transform applied).
///
/// Pure and allocation-free; `target` must hold finite numbers and a rotation matrix, and
/// `settings` should be valid ([`SolverSettings::validate`]). The eight slots are computed
/// together without branches on the data: sines and cosines are carried from the atan2
/// arguments of each step instead of calling `sin`/`cos`, and the 20 output angles come from
/// urkin's own `atan2` evaluated on SIMD lanes (four lane groups). [`crate::solve_flange_batch`]
/// gives bit-identical results for many poses at once.
pub fn solve_flange(
    model: &RobotModel,
    target: &FlangeFrame,
    settings: &SolverSettings,
) -> IkSolutions {
    let mut out = IkSolutions::unreachable();
    solve_flange_into(model, target, settings, &mut out);
    out
}

/// [`solve_flange`] writing into `out` (whatever it held before), so that a caller solving
/// many poses reuses one [`IkSolutions`] instead of receiving a fresh one each time.
pub fn solve_flange_into(
    model: &RobotModel,
    target: &FlangeFrame,
    settings: &SolverSettings,
    out: &mut IkSolutions,
) {
    #[cfg(target_arch = "x86_64")]
    if crate::fastmath::has_avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA, checked just above.
        return unsafe { solve_flange_avx2(model, target, settings, out) };
    }
    solve_flange_generic(model, target, settings, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn solve_flange_avx2(
    model: &RobotModel,
    target: &FlangeFrame,
    settings: &SolverSettings,
    out: &mut IkSolutions,
) {
    solve_flange_generic(model, target, settings, out)
}

#[inline(always)]
fn solve_flange_generic(
    model: &RobotModel,
    target: &FlangeFrame,
    settings: &SolverSettings,
    out: &mut IkSolutions,
) {
    if let Some(calibration) = model.calibration() {
        return crate::calibrated::refine::solve_calibrated(
            model,
            calibration,
            target,
            settings,
            out,
        );
    }
    let k = Consts::new(model, settings);
    let core = kernel::solve_one(&k, &Target::of(target));
    kernel::assemble_into(&core, &settings.angles, model.limits(), out);
    kernel::map_to_controller_angles(&settings.angles, model, out);
}

fn same_angle(a: f64, b: f64) -> bool {
    crate::angles::wrap_to_pi(a - b).abs() <= DUPLICATE_TOLERANCE
}

/// Marks each slot that repeats a lower one: the lowest slot that is not itself a duplicate and
/// whose determined angles (`partial`, `None` past the step that rejected the candidate) all
/// agree with it within [`DUPLICATE_TOLERANCE`].
pub(crate) fn mark_duplicates(
    slots: &mut [Slot; SLOT_COUNT],
    partial: &[[Option<f64>; 6]; SLOT_COUNT],
) {
    for i in 1..SLOT_COUNT {
        if slots[i].status == SlotStatus::Unreachable {
            continue;
        }
        let found = (0..i).find(|&j| {
            slots[j].duplicate_of.is_none()
                && partial[j]
                    .iter()
                    .zip(&partial[i])
                    .all(|(a, b)| match (a, b) {
                        (Some(a), Some(b)) => same_angle(*a, *b),
                        (None, None) => true,
                        _ => false,
                    })
        });
        slots[i].duplicate_of = found;
    }
}

impl RobotModel {
    /// All eight IK slots for a TCP pose given in the world frame.
    ///
    /// The base and tool transforms are removed exactly first. Fails only on a malformed pose
    /// (non-finite numbers, a non-unit quaternion) or invalid settings; an unreachable or singular
    /// target is reported through the slot statuses.
    ///
    /// ```
    /// use urkin_kinematics::{RobotModel, SolverSettings, SlotStatus};
    /// let robot = RobotModel::preset("ur5e").unwrap();
    /// let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.2];
    /// let pose = robot.forward(&q).unwrap();
    /// let solutions = robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap();
    /// assert_eq!(solutions.valid_count(), 8);
    /// let found = solutions.valid().any(|(_, s)| s.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9));
    /// assert!(found);
    /// ```
    pub fn inverse(
        &self,
        tcp_in_world: &Isometry3<f64>,
        settings: &SolverSettings,
    ) -> Result<IkSolutions> {
        let mut solutions = IkSolutions::unreachable();
        self.inverse_into(tcp_in_world, settings, &mut solutions)?;
        Ok(solutions)
    }

    /// [`RobotModel::inverse`] writing into `out` (whatever it held before), so that a caller
    /// solving many poses reuses one [`IkSolutions`] instead of receiving (and copying) a fresh
    /// one each time. On an error `out` is left as it was.
    ///
    /// ```
    /// use urkin_kinematics::{IkSolutions, RobotModel, SolverSettings};
    /// let robot = RobotModel::preset("ur10e").unwrap();
    /// let mut solutions = robot.inverse(&robot.forward(&[0.0; 6]).unwrap(), &SolverSettings::DEFAULT).unwrap();
    /// for q3 in [0.5, 1.0, 1.5] {
    ///     let pose = robot.forward(&[0.2, -1.0, q3, -0.7, 1.2, 0.1]).unwrap();
    ///     robot.inverse_into(&pose, &SolverSettings::DEFAULT, &mut solutions).unwrap();
    ///     assert_eq!(solutions, robot.inverse(&pose, &SolverSettings::DEFAULT).unwrap());
    /// }
    /// ```
    pub fn inverse_into(
        &self,
        tcp_in_world: &Isometry3<f64>,
        settings: &SolverSettings,
        out: &mut IkSolutions,
    ) -> Result<()> {
        settings.validate()?;
        let target = self.flange_target(tcp_in_world)?;
        solve_flange_into(self, &target, settings, out);
        Ok(())
    }

    /// The flange pose in the base frame for a TCP pose in the world frame, after validation.
    pub fn flange_target(&self, tcp_in_world: &Isometry3<f64>) -> Result<FlangeFrame> {
        validate_isometry(tcp_in_world, "pose")?;
        // Identity frames (the presets') change nothing but the sign of zero components: skip
        // the two products, which cost as much as a quarter of the IK.
        let identity = Isometry3::identity();
        let flange = match (self.base() == &identity, self.tool() == &identity) {
            (true, true) => *tcp_in_world,
            (true, false) => tcp_in_world * self.tool().inverse(),
            (false, true) => self.base().inverse() * tcp_in_world,
            (false, false) => self.base().inverse() * tcp_in_world * self.tool().inverse(),
        };
        Ok(FlangeFrame::from_isometry(&flange))
    }
}
