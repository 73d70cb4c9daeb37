//! The IK of a calibrated chain, slot by slot, from the analytic solution of its nearby UR-type
//! table (docs/calibrated-arms.md).
//!
//! Each slot is solved in two stages. First the *seed target* is corrected: the analytic branch
//! is solved for a target moved by the calibration's error at the last answer, so that the
//! answer's chain pose approaches the real target while it stays an exact analytic solution of
//! the slot's branch (its sign pattern cannot change). Then Newton's method on the chain's full
//! 6-DOF pose error takes it to [`REFINE_TOLERANCE`].

use nalgebra::Vector6;

use crate::angles::same_configuration;
use crate::calibrated::chain::{JointChain, pose_error};
use crate::fk::{FlangeFrame, Joints, flange_closed_form};
use crate::ik::kernel::{self, SlotSource};
use crate::ik::steps::{Consts, Target};
use crate::ik::{
    Branch, DUPLICATE_TOLERANCE, IkSolutions, SLOT_COUNT, SlotStatus, mark_duplicates,
};
use crate::model::RobotModel;
use crate::settings::SolverSettings;

/// Residual (m for the position, rad for the rotation) at which a slot has converged: a tenth of
/// the 1e-12 promised, so that evaluating the result again in another order of operations (with
/// a tool and a base, say) stays within the promise.
pub const REFINE_TOLERANCE: f64 = 1e-13;

/// Newton steps before a slot is given up.
pub const MAX_NEWTON_STEPS: usize = 8;

/// A step that leaves the residual above this fraction of the best so far has stalled; after
/// [`STALL_STEPS`] of them in a row the iteration is given up.
const STALL_RATIO: f64 = 0.95;

/// See [`STALL_RATIO`].
const STALL_STEPS: usize = 8;

/// Newton steps of the fall-backs near a singular surface.
const FALLBACK_NEWTON_STEPS: usize = 40;

/// Seed-target corrections before Newton's method takes over. Each divides the error by about
/// the calibration's relative size (1e-2 for the largest tested), so three leave micrometres.
const SEED_ROUNDS: usize = 4;

/// Error (m, rad) below which the seed stage hands over to Newton's method.
const SEED_HANDOVER: f64 = 1e-7;

/// Largest change of any joint (rad) in one Newton step; longer steps are shortened, so a step
/// near a singularity cannot throw the configuration far.
const MAX_STEP: f64 = 0.25;

fn residual(error: &Vector6<f64>) -> f64 {
    error
        .fixed_rows::<3>(0)
        .norm()
        .max(error.fixed_rows::<3>(3).norm())
}

/// Slot `slot` of the nearby table's analytic solution for `seed_target`, in the controller's
/// angles, with the kernel's flags for it; the angles are computed with clamped square roots, so
/// they exist (nearest the target) even where the slot is out of reach.
#[inline(always)]
fn analytic_slot(
    model: &RobotModel,
    k: &Consts,
    seed_target: &FlangeFrame,
    slot: usize,
) -> (Joints, SlotStatus) {
    let core = kernel::solve_one(k, &Target::of(seed_target));
    seed_of(model, &core, slot)
}

fn seed_of<S: SlotSource>(model: &RobotModel, core: &S, slot: usize) -> (Joints, SlotStatus) {
    let g = slot >> 1;
    let status = if !core.reachable() {
        SlotStatus::Unreachable
    } else if core.wrist_singular(g >> 1) {
        SlotStatus::WristSingular
    } else if core.out_of_reach(g) {
        SlotStatus::OutOfReach
    } else {
        SlotStatus::Valid
    };
    let q = std::array::from_fn(|j| model.controller_angle(j, core.joint(slot, j)));
    (q, status)
}

/// Newton's method from `q` on the chain's pose error; `None` when it does not reach
/// [`REFINE_TOLERANCE`] in [`MAX_NEWTON_STEPS`] (a singular Jacobian on the way).
pub(crate) fn newton(chain: &JointChain, target: &FlangeFrame, q: Joints) -> Option<Joints> {
    newton_steps(chain, target, q, MAX_NEWTON_STEPS)
}

/// Newton's method with a step budget: the fall-backs near a singularity, where it converges
/// only linearly, get [`FALLBACK_NEWTON_STEPS`].
fn newton_steps(
    chain: &JointChain,
    target: &FlangeFrame,
    mut q: Joints,
    steps: usize,
) -> Option<Joints> {
    let (mut best, mut stalled) = (f64::INFINITY, 0);
    for _ in 0..=steps {
        let frames = chain.frames(&q);
        let error = frames.error_to(target);
        let r = residual(&error);
        if r <= REFINE_TOLERANCE {
            return Some(q);
        }
        if !r.is_finite() {
            return None;
        }
        // Near a singular surface the residual falls linearly (about halving per step); one
        // that stops falling is at the nearest point of a branch that does not reach the target.
        if r > STALL_RATIO * best {
            stalled += 1;
            if stalled == STALL_STEPS {
                return None;
            }
        } else {
            stalled = 0;
        }
        best = best.min(r);
        let jacobian = frames.jacobian();
        let mut step: Vector6<f64> = if steps > MAX_NEWTON_STEPS {
            // Damped (Levenberg-Marquardt) steps for the fall-backs, which start near a
            // singular surface where plain Newton steps overshoot.
            let damping = (r * r).min(1e-6);
            let normal = jacobian.transpose() * jacobian + nalgebra::Matrix6::identity() * damping;
            normal.cholesky()?.solve(&(jacobian.transpose() * error))
        } else {
            jacobian.lu().solve(&error)?
        };
        let longest = step.amax();
        if !longest.is_finite() {
            return None;
        }
        if longest > MAX_STEP {
            step *= MAX_STEP / longest;
        }
        for (v, d) in q.iter_mut().zip(step.iter()) {
            *v += d;
        }
    }
    None
}

/// Takes `first` (the analytic slot at the target, with its flags) towards the target: seed
/// corrections, then Newton's method. `Err` holds the status of a slot that got no angles.
#[inline(always)]
fn candidate_from(
    model: &RobotModel,
    chain: &JointChain,
    k: &Consts,
    target: &FlangeFrame,
    slot: usize,
    first: (Joints, SlotStatus),
) -> Result<Joints, SlotStatus> {
    let (mut q, mut status) = first;
    let target_pose = target.to_isometry();
    for round in 0..SEED_ROUNDS {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(match status {
                SlotStatus::Valid => SlotStatus::WristSingular,
                other => other,
            });
        }
        let exact = chain.flange(&q);
        if residual(&pose_error(&exact, target)) <= SEED_HANDOVER || round + 1 == SEED_ROUNDS {
            break;
        }
        // The seed target that the chain's error at q would carry onto the real target:
        // T C(q)^-1 N(q).
        let nominal = flange_closed_form(model.dh(), &model.dh_angles(&q)).to_isometry();
        let corrected = target_pose * exact.to_isometry().inverse() * nominal;
        (q, status) = analytic_slot(model, k, &FlangeFrame::from_isometry(&corrected), slot);
    }
    if status != SlotStatus::Valid {
        return Err(status);
    }
    newton(chain, target, q).ok_or(SlotStatus::NotConverged)
}

/// `|s3|` or `|s5|` within which a configuration counts as near its elbow or wrist singularity.
const NEAR_SINGULAR: f64 = 0.2;

/// How far a seed's chain pose may be from the target, relative to the arm's size in position
/// and in rad, for the fall-backs to start from it: several times a large calibration.
const FALLBACK_REACH: f64 = 0.15;

/// How far (in `s3`) to each side of the chain's elbow singularity [`elbow_moved`] seeds a pair
/// of slots that got neither solution.
const ELBOW_SIDE: f64 = 0.02;

/// The DH angle change that takes `sin(angle)` from `s` to `wanted` on the same side of the
/// quarter turn.
fn sine_turn(angle: f64, s: f64, wanted: f64) -> f64 {
    let turn = wanted.clamp(-1.0, 1.0).asin() - s.clamp(-1.0, 1.0).asin();
    if angle.cos() >= 0.0 { turn } else { -turn }
}

/// Near a stretched or folded elbow the chain's two elbow solutions lie on either side of its
/// own elbow singularity, which is a little away from the nearby table's, and the analytic seeds
/// may give one of them or neither. Newton's method from `q` with its elbow turned until the
/// chain's `s3` is about `s3_wanted` (shoulder and wrist pitch moved to keep the wrist where it
/// is, to first order) finds the one on that side.
fn elbow_moved(
    model: &RobotModel,
    chain: &JointChain,
    target: &FlangeFrame,
    q: &Joints,
    s3_wanted: f64,
) -> Option<Joints> {
    let (s3, _, _) = model.singular_factors(q);
    if s3.abs() > NEAR_SINGULAR {
        return None;
    }
    let dh = model.dh();
    let signs = model.joint_map().signs;
    let turn = sine_turn(model.dh_angles(q)[2], s3, s3_wanted);
    let shoulder_share = dh.a3 / (dh.a2 + dh.a3);
    let mut seed = *q;
    seed[2] += signs[2] * turn;
    seed[1] -= signs[1] * shoulder_share * turn;
    seed[3] -= signs[3] * (1.0 - shoulder_share) * turn;
    newton_steps(chain, target, seed, FALLBACK_NEWTON_STEPS)
}

/// The wrist's counterpart of [`elbow_moved`]: `q`'s wrist flipped (q4 and q6 half a turn, q5
/// mirrored across the chain's own wrist singularity).
fn wrist_flipped(
    model: &RobotModel,
    chain: &JointChain,
    target: &FlangeFrame,
    q: &Joints,
) -> Option<Joints> {
    let (_, s5, _) = model.singular_factors(q);
    if s5.abs() > NEAR_SINGULAR {
        return None;
    }
    let signs = model.joint_map().signs;
    let mut seed = *q;
    seed[4] += signs[4] * sine_turn(model.dh_angles(q)[4], s5, -s5);
    seed[3] += std::f64::consts::PI;
    seed[5] += std::f64::consts::PI;
    newton_steps(chain, target, seed, FALLBACK_NEWTON_STEPS)
}

/// The shoulder's counterpart of [`elbow_moved`]: near the shoulder singularity the two q1
/// roots are about `2 shoulder / d4` apart, the other joints nearly the same; both directions
/// are tried.
fn shoulder_flipped(
    model: &RobotModel,
    chain: &JointChain,
    target: &FlangeFrame,
    q: &Joints,
) -> [Option<Joints>; 2] {
    let (_, _, shoulder) = model.singular_factors(q);
    let offset = model.dh().d4.abs();
    let turn = 2.0 * shoulder.abs() / offset;
    if turn > NEAR_SINGULAR {
        return [None, None];
    }
    [1.0, -1.0].map(|side| {
        let mut seed = *q;
        seed[0] += side * turn;
        newton_steps(chain, target, seed, FALLBACK_NEWTON_STEPS)
    })
}

/// All eight slots of a calibrated model's IK at a flange target, written into `out`.
///
/// Every slot's seed is taken to the target (seed corrections, then Newton's method); a slot
/// whose seed does not get there is tried again by Newton's method from its uncorrected seed.
/// Each configuration found goes into the slot of its branch on the chain's own singular
/// factors ([`RobotModel::branch_of`]): near a singular surface, where the calibrated arm's
/// branches are split a little away from the nearby table's, a seed may land on its neighbour's
/// branch. Statuses are decided on the refined angles as the analytic solver decides them (the
/// factors against the settings' thresholds, then the limits); a slot left without angles takes
/// the status its seed had (unreachable, wrist-singular, out of reach) or
/// [`SlotStatus::NotConverged`].
// Inlined into the IK's dispatch so that, on a CPU with FMA, the analytic kernel's atan2 runs
// with hardware fused multiply-adds here too (a libm call per operation otherwise).
#[inline(always)]
pub(crate) fn solve_calibrated(
    model: &RobotModel,
    chain: &JointChain,
    target: &FlangeFrame,
    settings: &SolverSettings,
    out: &mut IkSolutions,
) {
    let k = Consts::new(model, settings);
    let core = kernel::solve_one(&k, &Target::of(target));
    let seeds: [(Joints, SlotStatus); SLOT_COUNT] =
        std::array::from_fn(|i| seed_of(model, &core, i));
    let mut found: [Option<(Joints, usize)>; SLOT_COUNT] = [None; SLOT_COUNT];
    let mut failed = [SlotStatus::NotConverged; SLOT_COUNT];
    let length = model.dh().characteristic_length();
    let place = |q: Joints, from: usize, found: &mut [Option<(Joints, usize)>; SLOT_COUNT]| {
        if found
            .iter()
            .flatten()
            .any(|(f, _)| same_configuration(f, &q, DUPLICATE_TOLERANCE))
        {
            return;
        }
        let home = model.branch_of(&q).slot();
        let Some((_, holder)) = found[home] else {
            found[home] = Some((q, from));
            return;
        };
        // Two solutions on one side of a singular surface: the chain's factor, an approximation,
        // puts the surface a little off where they meet. The one nearer the surface belongs
        // across it.
        let (s3, s5, shoulder) = model.singular_factors(&q);
        let nearest = [s3.abs(), s5.abs(), shoulder.abs() / length]
            .into_iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(family, _)| [1, 2, 4][family])
            .expect("three factors");
        let across = home ^ nearest;
        if found[across].is_none() {
            if holder == home || from != home {
                found[across] = Some((q, from));
            } else {
                found[across] = found[home];
                found[home] = Some((q, from));
            }
        }
    };
    // The fall-backs start only from seeds whose chain pose is within a calibration's size of
    // the target: a clamped seed far from it belongs to a branch that cannot reach the target.
    let near_target = |q: &Joints| {
        q.iter().all(|v| v.is_finite()) && {
            let error = pose_error(&chain.flange(q), target);
            error.fixed_rows::<3>(0).norm() <= FALLBACK_REACH * length
                && error.fixed_rows::<3>(3).norm() <= FALLBACK_REACH
        }
    };
    let mut retry = [false; SLOT_COUNT];
    for (i, seed) in seeds.iter().enumerate() {
        match candidate_from(model, chain, &k, target, i, *seed) {
            Ok(q) => place(q, i, &mut found),
            Err(status) => {
                failed[i] = status;
                retry[i] = near_target(&seed.0);
            }
        }
    }
    for i in 0..SLOT_COUNT {
        if retry[i]
            && found[i].is_none()
            && let Some(q) = newton_steps(chain, target, seeds[i].0, FALLBACK_NEWTON_STEPS)
        {
            place(q, i, &mut found);
        }
    }
    // Twins across the chain's own singular surfaces, for slots still empty: the elbow's, the
    // wrist's, then the shoulder's, each from every configuration found so far.
    for _ in 0..2 {
        for i in 0..SLOT_COUNT {
            let Some((q, _)) = found[i] else { continue };
            let mut tries = [None; 4];
            if found[i ^ 1].is_none() {
                let (s3, _, _) = model.singular_factors(&q);
                tries[0] = elbow_moved(model, chain, target, &q, -s3);
            }
            if found[i ^ 2].is_none() {
                tries[1] = wrist_flipped(model, chain, target, &q);
            }
            if found[i ^ 4].is_none() {
                [tries[2], tries[3]] = shoulder_flipped(model, chain, target, &q);
            }
            for twin in tries.into_iter().flatten() {
                let home = model.branch_of(&twin).slot();
                if found[home].is_none() {
                    place(twin, home, &mut found);
                }
            }
        }
    }
    for g in 0..SLOT_COUNT / 2 {
        let (plus, minus) = (2 * g, 2 * g + 1);
        let (seed, _) = seeds[plus];
        if found[plus].is_some() || found[minus].is_some() || !near_target(&seed) {
            continue;
        }
        for (slot, side) in [(plus, ELBOW_SIDE), (minus, -ELBOW_SIDE)] {
            if let Some(q) = elbow_moved(model, chain, target, &seed, side) {
                place(q, slot, &mut found);
            }
        }
    }
    let thresholds = &settings.thresholds;
    let policy = &settings.angles;
    for (i, slot) in out.slots.iter_mut().enumerate() {
        slot.branch = Branch::of_slot(i);
        slot.duplicate_of = None;
        let Some((q, _)) = found[i] else {
            slot.joints = None;
            slot.shoulder_term = None;
            slot.status = failed[i];
            continue;
        };
        let q = q.map(|a| policy.canonical(a));
        let (s3, s5, shoulder) = model.singular_factors(&q);
        slot.shoulder_term = Some(shoulder);
        slot.joints = Some(q);
        slot.status = if s5.abs() <= thresholds.wrist_sin {
            slot.joints = None;
            slot.shoulder_term = None;
            SlotStatus::WristSingular
        } else if s3.abs() <= thresholds.elbow_sin {
            SlotStatus::ElbowSingular
        } else if shoulder.abs() <= thresholds.shoulder_m {
            SlotStatus::ShoulderSingular
        } else if policy.place_all(&q, &q, model.limits()).is_some() {
            SlotStatus::Valid
        } else {
            SlotStatus::OutsideLimits
        };
    }
    if out
        .slots
        .iter()
        .all(|s| s.status == SlotStatus::Unreachable)
    {
        return;
    }
    let partial: [[Option<f64>; 6]; SLOT_COUNT] =
        std::array::from_fn(|i| match out.slots[i].joints {
            Some(q) => q.map(Some),
            None => [None; 6],
        });
    mark_duplicates(&mut out.slots, &partial);
    // Slots without angles coincide only with their group's twin, as in the analytic solver.
    for i in 0..SLOT_COUNT {
        if out.slots[i].joints.is_none() {
            let twin = i ^ 1;
            out.slots[i].duplicate_of = (i % 2 == 1
                && out.slots[twin].joints.is_none()
                && out.slots[twin].status == out.slots[i].status
                && out.slots[i].status != SlotStatus::NotConverged)
                .then_some(twin);
        }
    }
}
