//! The IK of a calibrated chain, slot by slot, from the analytic solution of its nearby UR-type
//! table (docs/calibrated-arms.md).
//!
//! Each slot's seed goes to the target by Newton's method on the chain's full 6-DOF pose error,
//! the slots side by side in SIMD lanes ([`lanes`]). Near a singular surface, where that may
//! land on the neighbouring branch's root, the slot starts again from a corrected seed: the
//! analytic branch solved for a target moved by the calibration's error at the last answer, so
//! that the answer's chain pose approaches the real target while it stays an exact analytic
//! solution of the slot's branch (its sign pattern cannot change).

use nalgebra::Vector6;

use crate::angles::same_configuration;
use crate::calibrated::Calibration;
use crate::calibrated::chain::{JointChain, pose_error};
use crate::calibrated::lanes;
use crate::fk::{FlangeFrame, Joints, flange_closed_form};
use crate::ik::kernel::{self, OneSlot, SlotSource};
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

/// The stall test of an iteration: near a singular surface the residual falls linearly (about
/// halving per step); one that stops falling is at the nearest point of a branch that does not
/// reach the target.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StallTest {
    best: f64,
    stalled: usize,
}

impl StallTest {
    pub(crate) const NEW: Self = Self {
        best: f64::INFINITY,
        stalled: 0,
    };

    /// Records the residual `r` of the next step; true once [`STALL_STEPS`] steps in a row have
    /// stayed above [`STALL_RATIO`] of the best residual so far.
    pub(crate) fn gives_up(&mut self, r: f64) -> bool {
        if r > STALL_RATIO * self.best {
            self.stalled += 1;
        } else {
            self.stalled = 0;
        }
        self.best = self.best.min(r);
        self.stalled == STALL_STEPS
    }
}

/// The damping of the fall-backs' Levenberg-Marquardt steps at residual `r`.
pub(crate) fn damping(r: f64) -> f64 {
    (r * r).min(1e-6)
}

/// Newton steps of the fall-backs near a singular surface.
pub(crate) const FALLBACK_NEWTON_STEPS: usize = 40;

/// Seed-target corrections before Newton's method takes over. Each divides the error by about
/// the calibration's relative size (1e-2 for the largest tested), so three leave micrometres.
const SEED_ROUNDS: usize = 3;

/// Error (m, rad) below which the seed stage hands over to Newton's method.
const SEED_HANDOVER: f64 = 1e-7;

/// Largest change of any joint (rad) in one Newton step; longer steps are shortened, so a step
/// near a singularity cannot throw the configuration far.
pub(crate) const MAX_STEP: f64 = 0.25;

/// A configuration that reaches the target, with the chain's singular factors there
/// ([`crate::calibrated::chain::ChainFrames::singular_factors`]), evaluated once on the frames
/// of the last Newton step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Root {
    pub q: Joints,
    pub factors: (f64, f64, f64),
}

impl Root {
    /// The slot of its branch on the chain's own factors.
    pub fn slot(&self) -> usize {
        let (s3, s5, shoulder) = self.factors;
        Branch::of_factors(s3, s5, shoulder).slot()
    }
}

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
    seed_from(
        model,
        &kernel::solve_slot(k, &Target::of(seed_target), slot),
    )
}

fn seed_of<S: SlotSource>(model: &RobotModel, core: &S, slot: usize) -> (Joints, SlotStatus) {
    let g = slot >> 1;
    let one = OneSlot {
        reachable: core.reachable(),
        wrist_singular: core.wrist_singular(g >> 1),
        out_of_reach: core.out_of_reach(g),
        joints: std::array::from_fn(|j| core.joint(slot, j)),
    };
    seed_from(model, &one)
}

/// A seed from the kernel's answer for its slot: the controller's angles, and the status in the
/// analytic solver's order.
#[inline(always)]
fn seed_from(model: &RobotModel, one: &OneSlot) -> (Joints, SlotStatus) {
    let status = if !one.reachable {
        SlotStatus::Unreachable
    } else if one.wrist_singular {
        SlotStatus::WristSingular
    } else if one.out_of_reach {
        SlotStatus::OutOfReach
    } else {
        SlotStatus::Valid
    };
    let q = std::array::from_fn(|j| model.controller_angle(j, one.joints[j]));
    (q, status)
}

/// Adds `step` to `q`, shortened so that no joint moves more than [`MAX_STEP`] (a step near a
/// singularity cannot throw the configuration far); `None` for a step that is not finite.
fn take_step(q: &mut Joints, mut step: Vector6<f64>) -> Option<()> {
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
    Some(())
}

/// Newton's method from `q` on the chain's pose error; `None` when it does not reach
/// [`REFINE_TOLERANCE`] in [`MAX_NEWTON_STEPS`] (a singular Jacobian on the way).
pub(crate) fn newton(chain: &JointChain, target: &FlangeFrame, q: Joints) -> Option<Root> {
    newton_steps(chain, target, q, MAX_NEWTON_STEPS)
}

/// Newton's method with a step budget: the fall-backs near a singularity, where it converges
/// only linearly, get [`FALLBACK_NEWTON_STEPS`].
pub(crate) fn newton_steps(
    chain: &JointChain,
    target: &FlangeFrame,
    mut q: Joints,
    steps: usize,
) -> Option<Root> {
    let mut stall = StallTest::NEW;
    for _ in 0..=steps {
        let frames = chain.frames(&q);
        let error = frames.error_to(target);
        let r = residual(&error);
        if r <= REFINE_TOLERANCE {
            let factors = frames.singular_factors(chain.signs());
            return Some(Root { q, factors });
        }
        if !r.is_finite() {
            return None;
        }
        if stall.gives_up(r) {
            return None;
        }
        let step: Vector6<f64> = if steps > MAX_NEWTON_STEPS {
            let jacobian = frames.jacobian();
            // Damped (Levenberg-Marquardt) steps for the fall-backs, which start near a
            // singular surface where plain Newton steps overshoot.
            let normal =
                jacobian.transpose() * jacobian + nalgebra::Matrix6::identity() * damping(r);
            normal.cholesky()?.solve(&(jacobian.transpose() * error))
        } else {
            frames.newton_step(&error)?
        };
        take_step(&mut q, step)?;
    }
    None
}

/// Where Newton's method starts for a slot whose seed `first` (the analytic slot at the
/// target, with its flags) is not enough: the seed after its corrections. `Err` holds the
/// status of a slot that got no angles. `first_flange` is the chain's flange at the seed where
/// the caller has it.
#[inline(always)]
fn corrected_start(
    model: &RobotModel,
    chain: &JointChain,
    k: &Consts,
    target: &FlangeFrame,
    slot: usize,
    first: (Joints, SlotStatus),
    first_flange: Option<FlangeFrame>,
) -> Result<Joints, SlotStatus> {
    let (mut q, mut status) = first;
    for round in 0..=SEED_ROUNDS {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(match status {
                SlotStatus::Valid => SlotStatus::WristSingular,
                other => other,
            });
        }
        if round == SEED_ROUNDS {
            break;
        }
        let exact = match first_flange {
            Some(exact) if round == 0 => exact,
            _ => chain.flange(&q),
        };
        if residual(&pose_error(&exact, target)) <= SEED_HANDOVER {
            break;
        }
        // The seed target that the chain's error at q would carry onto the real target:
        // T C(q)^-1 N(q), in matrices (a quaternion round trip costs more than the products).
        let nominal = flange_closed_form(model.dh(), &model.dh_angles(&q));
        let undo = target.rotation * exact.rotation.transpose();
        let corrected = FlangeFrame {
            rotation: undo * nominal.rotation,
            position: target.position + undo * (nominal.position - exact.position),
        };
        let before = status;
        (q, status) = analytic_slot(model, k, &corrected, slot);
        // A slot that two rounds leave out of the table's reach stays there: each round moves
        // the target by about a hundredth of the round before. Not so near the wrist
        // singularity, where the table's q6 (divided by s5) and with it its reach follow the
        // calibration's error (step 7).
        if round >= 1
            && status == before
            && status != SlotStatus::Valid
            && model.dh_angles(&q)[4].sin().abs() > NEAR_SINGULAR
        {
            break;
        }
    }
    if status != SlotStatus::Valid {
        return Err(status);
    }
    Ok(q)
}

/// Each slot's start taken to the target by Newton's method, the starts run side by side in
/// SIMD lanes ([`lanes::newton_group`]).
#[inline(always)]
fn refine_all(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Result<Joints, SlotStatus>; SLOT_COUNT],
) -> [Result<Root, SlotStatus>; SLOT_COUNT] {
    let mut slots = [0; SLOT_COUNT];
    let mut queued = [[0.0; 6]; SLOT_COUNT];
    let mut n = 0;
    for (i, start) in starts.iter().enumerate() {
        if let Ok(q) = start {
            slots[n] = i;
            queued[n] = *q;
            n += 1;
        }
    }
    let mut roots = [None; SLOT_COUNT];
    lanes::newton_group(chain, target, &queued[..n], &mut roots[..n]);
    let mut results = starts.map(|start| start.map(|_| Root::default()));
    for (root, &slot) in roots[..n].iter().zip(&slots) {
        results[slot] = root.ok_or(SlotStatus::NotConverged);
    }
    results
}

/// A singular factor (`|s3|`, `|s5|`, or the shoulder's relative to the arm's size) within which
/// a solution counts as near that singular surface, where the chain's roots may meet or split
/// differently from the nearby table's and a twin is searched for.
const NEAR_SINGULAR: f64 = 0.2;

/// How far a seed's chain pose may be from the target for its slot to be searched (the
/// fall-backs, a twin across a singular surface), in multiples of the largest distance between
/// the chain's and the nearby table's flange that the calibration's check measured: a clamped
/// seed further off belongs to a branch whose chain cannot reach the target either. Generous:
/// at 3 and 10 times, a few poses near a singular surface lost a root.
const FALLBACK_REACH: f64 = 30.0;

/// How near the wrist singularity (`|s5|`, in multiples of the largest rotation between the
/// chain's and the nearby table's flange) an out-of-reach group's seed must be for
/// [`search_wrist_turns`] to look for its slots.
const WRIST_SEARCH_REACH: f64 = 4.0;

/// Starts of [`search_wrist_turns`] per slot: q6 a quarter turn apart, side by side in lanes.
const WRIST_TURNS: usize = 4;

/// Starts of a twin search ([`search_twins`]): the flipped wrist, and a short step to either
/// side along the fold's direction.
const TWIN_STARTS: usize = 3;

/// How near a singular surface (its factor, in multiples of the largest rotation between the
/// chain's and the nearby table's flange, and at most [`NEAR_SINGULAR`]) a solution must be for
/// [`search_twins`] to look for its twin: the chain's roots split differently from the table's
/// only within about the calibration's size of a surface, so a small calibration needs a narrow
/// band.
const TWIN_REACH: f64 = 20.0;

/// Length of the first step along the Jacobian's null direction from a root near a fold.
const FOLD_STEP: f64 = 1e-3;

/// `q`'s wrist flipped: q4 and q6 half a turn, q5 mirrored across the chain's own wrist
/// singularity (`s5` its factor there), where the wrist twin of a near-singular root lies.
fn wrist_flipped(model: &RobotModel, q: &Joints, s5: f64) -> Joints {
    let dh_q5 = model.dh_angles(q)[4];
    let turn = -2.0 * s5.clamp(-1.0, 1.0).asin();
    let mut flipped = *q;
    flipped[4] += model.joint_map().signs[4] * if dh_q5.cos() >= 0.0 { turn } else { -turn };
    flipped[3] += std::f64::consts::PI;
    flipped[5] += std::f64::consts::PI;
    flipped
}

/// The singular surfaces (bits 1 elbow, 2 wrist, 4 shoulder, as in slot numbers) within `reach`
/// of a configuration with the chain's singular factors `(s3, s5, shoulder)`, and the factors as
/// compared (`|s3|`, `|s5|`, shoulder over the arm's size).
fn near_surfaces(
    model: &RobotModel,
    (s3, s5, shoulder): (f64, f64, f64),
    reach: f64,
) -> (usize, [f64; 3]) {
    let factors = [
        s3.abs(),
        s5.abs(),
        shoulder.abs() / model.dh().characteristic_length(),
    ];
    let bits = factors
        .iter()
        .zip([1, 2, 4])
        .filter(|(f, _)| **f <= reach)
        .fold(0, |bits, (_, bit)| bits | bit);
    (bits, factors)
}

/// Puts `root` into `found`, in the slot of its branch on the chain's own factors. Where that
/// slot holds another root, the two are on one side of a singular surface whose factor, an
/// approximation, puts it a little off where they meet: the one nearer the surface goes across
/// it, the surfaces within [`NEAR_SINGULAR`] tried nearest first. A duplicate, or a root with no
/// free slot across such a surface, is dropped.
fn place(model: &RobotModel, root: Root, found: &mut [Option<Root>; SLOT_COUNT]) {
    if found
        .iter()
        .flatten()
        .any(|f| same_configuration(&f.q, &root.q, DUPLICATE_TOLERANCE))
    {
        return;
    }
    let home = root.slot();
    let Some(held) = found[home] else {
        found[home] = Some(root);
        return;
    };
    let (_, mine) = near_surfaces(model, root.factors, NEAR_SINGULAR);
    let (_, theirs) = near_surfaces(model, held.factors, NEAR_SINGULAR);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| mine[a].total_cmp(&mine[b]));
    for family in order {
        // Far from every surface, a second root of one branch is one more root than the eight
        // slots hold, not a twin put on the wrong side.
        if mine[family] > NEAR_SINGULAR {
            return;
        }
        let across = home ^ [1, 2, 4][family];
        if found[across].is_none() {
            if mine[family] <= theirs[family] {
                found[across] = Some(root);
            } else {
                found[across] = Some(held);
                found[home] = Some(root);
            }
            return;
        }
    }
}

/// Newton's method deflated at the configurations `known` (the deflation of Farrell, Birkisson
/// and Funke, shift 1, power 2): each step is Newton's on `F(q) prod (1 / |q - k|^2 + 1)`, which
/// pushes it away from the roots already found towards another one.
pub(crate) fn deflated_newton(
    chain: &JointChain,
    target: &FlangeFrame,
    mut q: Joints,
    known: &[Joints],
) -> Option<Root> {
    for _ in 0..=FALLBACK_NEWTON_STEPS {
        let frames = chain.frames(&q);
        let error = frames.error_to(target);
        let r = residual(&error);
        if !r.is_finite() {
            return None;
        }
        if r <= REFINE_TOLERANCE {
            let new = !known
                .iter()
                .any(|k| same_configuration(k, &q, DUPLICATE_TOLERANCE));
            return new.then(|| Root {
                q,
                factors: frames.singular_factors(chain.signs()),
            });
        }
        let newton = frames.newton_step(&error)?;
        // The gradient of log m, m = prod (1 / |q - k|^2 + 1); by Sherman-Morrison the deflated
        // step is the plain one divided by 1 - (grad log m) . step.
        let mut log_gradient = Vector6::zeros();
        for k in known {
            let d = Vector6::from_fn(|j, _| crate::angles::wrap_to_pi(q[j] - k[j]));
            let n2 = d.norm_squared();
            if n2 == 0.0 {
                return None;
            }
            log_gradient -= d * (2.0 / (n2 * (1.0 + n2)));
        }
        take_step(&mut q, newton / (1.0 - log_gradient.dot(&newton)))?;
    }
    None
}

/// Searches for the twins of the solutions found that lie within `twin_reach` of a singular
/// surface with a slot across it still empty. Near a fold (two roots about to meet, the elbow's
/// or the shoulder's) the twin lies along the Jacobian's smallest singular direction: deflated
/// Newton from a short step that way, to both sides. Near the wrist singularity it lies across
/// the wrist: deflated Newton from the flipped wrist first. The searches of a pass run side by
/// side in lanes, each deflated at the roots known when the pass began; a second pass searches
/// from the roots the first one placed.
fn search_twins(
    model: &RobotModel,
    chain: &JointChain,
    target: &FlangeFrame,
    plausible: &[bool; SLOT_COUNT],
    twin_reach: f64,
    found: &mut [Option<Root>; SLOT_COUNT],
) {
    let mut searched: [Option<Joints>; SLOT_COUNT] = [None; SLOT_COUNT];
    for _ in 0..2 {
        let mut starts = [[0.0; 6]; TWIN_STARTS * SLOT_COUNT];
        let mut count = 0;
        for i in 0..SLOT_COUNT {
            let Some(Root { q: x, factors }) = found[i] else {
                continue;
            };
            let (near, _) = near_surfaces(model, factors, twin_reach);
            let empty_across = (1..SLOT_COUNT)
                .any(|m| m & !near == 0 && found[i ^ m].is_none() && plausible[i ^ m]);
            if !empty_across || searched[i] == Some(x) {
                continue;
            }
            searched[i] = Some(x);
            let svd = chain.jacobian(&x).svd(false, true);
            let Some(v_t) = svd.v_t else { continue };
            let null = v_t.row(svd.singular_values.imin()).transpose();
            let along = |side: f64| -> Joints { std::array::from_fn(|j| x[j] + side * null[j]) };
            if near & 2 != 0 {
                starts[count] = wrist_flipped(model, &x, factors.1);
                count += 1;
            }
            starts[count] = along(FOLD_STEP);
            starts[count + 1] = along(-FOLD_STEP);
            count += 2;
        }
        if count == 0 {
            return;
        }
        let mut known = [[0.0; 6]; SLOT_COUNT];
        let mut n = 0;
        for root in found.iter().flatten() {
            known[n] = root.q;
            n += 1;
        }
        let mut roots = [None; TWIN_STARTS * SLOT_COUNT];
        lanes::deflated_group(
            chain,
            target,
            &starts[..count],
            &known[..n],
            &mut roots[..count],
        );
        for root in roots[..count].iter().flatten() {
            place(model, *root, found);
        }
    }
}

/// Looks for the slots of groups that the nearby table cannot reach but whose seed lies within
/// `wrist_reach` of the wrist singularity (`|s5|`). There the table's q6, divided by `s5`, is
/// decided by the calibration's error rather than the target, so the group's wrist point, and
/// with it the reach, is off; the chain may reach the target on that branch all the same. Damped
/// Newton from the clamped seed with q6 turned by quarter turns (q4 turned back so that the
/// orientation about the parallel axes stays); every root found for an empty slot of its own
/// branch is placed.
fn search_wrist_turns(
    model: &RobotModel,
    chain: &JointChain,
    target: &FlangeFrame,
    seeds: &[(Joints, SlotStatus); SLOT_COUNT],
    wrist_reach: f64,
    found: &mut [Option<Root>; SLOT_COUNT],
) {
    let signs = model.joint_map().signs;
    for (i, (seed, status)) in seeds.iter().enumerate() {
        if found[i].is_some()
            || *status != SlotStatus::OutOfReach
            || !seed.iter().all(|v| v.is_finite())
        {
            continue;
        }
        let (s5, c5) = model.dh_angles(seed)[4].sin_cos();
        if s5.abs() > wrist_reach {
            continue;
        }
        let mut starts = [*seed; WRIST_TURNS];
        for (k, start) in starts.iter_mut().enumerate() {
            let turn = std::f64::consts::TAU * k as f64 / WRIST_TURNS as f64;
            start[5] += signs[5] * turn;
            start[3] -= signs[3] * c5.signum() * turn;
        }
        // The turns side by side, their roots taken in turn order.
        let mut roots = [None; WRIST_TURNS];
        lanes::damped_group(chain, target, &starts, &mut roots);
        for root in roots.into_iter().flatten() {
            // Only into an empty slot of its own branch: these starts are not near the roots
            // they find, so a root is not put across a surface as a near twin would be.
            if found[root.slot()].is_none() {
                place(model, root, found);
                if found[i].is_some() {
                    break;
                }
            }
        }
    }
}

/// A fold factor (`|s3|`, or the shoulder term over the arm's size) below which a converged root
/// takes one more Newton step ([`polished`]).
const POLISH_NEAR_FOLD: f64 = 0.01;

/// `root` after one more Newton step, where that does not raise the residual. Next to a fold the
/// Jacobian's smallest singular value is small, so a residual at [`REFINE_TOLERANCE`] still
/// leaves the angles up to about 1e-8 rad from the exact root; a step from there takes them to
/// the rounding of the chain product (docs/calibrated-arms.md, step 8).
fn polished(chain: &JointChain, target: &FlangeFrame, root: Root) -> Root {
    let frames = chain.frames(&root.q);
    let error = frames.error_to(target);
    let mut q = root.q;
    if frames
        .newton_step(&error)
        .and_then(|step| take_step(&mut q, step))
        .is_none()
    {
        return root;
    }
    let after = chain.frames(&q);
    if residual(&after.error_to(target)) <= residual(&error) {
        Root {
            q,
            factors: after.singular_factors(chain.signs()),
        }
    } else {
        root
    }
}

/// All eight slots of a calibrated model's IK at a flange target, written into `out`.
///
/// Every slot's seed is taken to the target (Newton's method, and seed corrections where it
/// strays near a singular surface); a slot whose seed does not get there is tried again by
/// damped Newton from its uncorrected seed. Each configuration found goes into the slot of its
/// branch on the chain's own singular factors ([`place`]): near a singular surface, where the
/// calibrated arm's branches are split a little away from the nearby table's, a seed may land on
/// its neighbour's branch, and the twin of a solution may be missing ([`search_twins`]); near
/// the wrist singularity a group the table cannot reach may be reached by the chain
/// ([`search_wrist_turns`]); a root next to a fold takes one more step ([`polished`]). Statuses
/// are decided on the refined angles as the analytic solver decides them (the factors against
/// the settings' thresholds, then the limits); a slot left without angles takes the status its
/// seed had (unreachable, wrist-singular, out of reach) or [`SlotStatus::NotConverged`].
// Inlined into the IK's dispatch so that, on a CPU with FMA, the analytic kernel's atan2 runs
// with hardware fused multiply-adds here too (a libm call per operation otherwise).
#[inline(always)]
pub(crate) fn solve_calibrated(
    model: &RobotModel,
    calibration: &Calibration,
    target: &FlangeFrame,
    settings: &SolverSettings,
    out: &mut IkSolutions,
) {
    let chain = calibration.chain();
    let k = Consts::new(model, settings);
    let core = kernel::solve_one(&k, &Target::of(target));
    let seeds: [(Joints, SlotStatus); SLOT_COUNT] =
        std::array::from_fn(|i| seed_of(model, &core, i));
    let mut found: [Option<Root>; SLOT_COUNT] = [None; SLOT_COUNT];
    let mut failed = [SlotStatus::NotConverged; SLOT_COUNT];
    let check = calibration.check();
    let (reach_m, reach_rad) = (
        FALLBACK_REACH * check.max_seed_offset_m,
        FALLBACK_REACH * check.max_seed_rotation_rad,
    );
    let near_target = |exact: &FlangeFrame| {
        let error = pose_error(exact, target);
        error.fixed_rows::<3>(0).norm() <= reach_m && error.fixed_rows::<3>(3).norm() <= reach_rad
    };
    // Slots whose branch may reach the target on the chain: the seed's did, or the seed (clamped
    // where the table's branch does not reach) is within the calibration's reach of it.
    let mut plausible = [false; SLOT_COUNT];
    let mut retry = [false; SLOT_COUNT];
    // A loop, not `array::from_fn`: its closure would be compiled outside the FMA dispatch.
    let mut starts = [Err(SlotStatus::NotConverged); SLOT_COUNT];
    let mut near = [None; SLOT_COUNT];
    // The chain's flange at each seed that is not valid: the reach check's, and the first
    // correction round's.
    let mut seed_flanges: [Option<FlangeFrame>; SLOT_COUNT] = [None; SLOT_COUNT];
    for i in 0..SLOT_COUNT {
        let (q, status) = seeds[i];
        if status == SlotStatus::Valid {
            starts[i] = Ok(q);
            continue;
        }
        if !q.iter().all(|v| v.is_finite()) {
            near[i] = Some(false);
            starts[i] = Err(status);
            continue;
        }
        // Out of reach, an elbow's two slots share the clamped seed.
        let shared = (0..i).find_map(|j| match seed_flanges[j] {
            Some(exact) if seeds[j].0 == q => Some((exact, near[j] == Some(true))),
            _ => None,
        });
        let (exact, is_near) = match shared {
            Some(known) => known,
            None => {
                let exact = chain.flange(&q);
                (exact, near_target(&exact))
            }
        };
        seed_flanges[i] = Some(exact);
        near[i] = Some(is_near);
        starts[i] = if is_near {
            corrected_start(model, chain, &k, target, i, seeds[i], Some(exact))
        } else {
            // A seed clamped far from the target belongs to a branch whose chain cannot reach
            // it either.
            Err(status)
        };
    }
    let mut refined = refine_all(chain, target, &starts);
    // Newton's method from a valid seed near a singular surface may land on the neighbouring
    // branch's root (kept, for placing); that slot starts again from its corrected seed, which
    // stays an exact solution of its own branch on the way.
    let mut strays = [None; SLOT_COUNT];
    let mut again = [Err(SlotStatus::NotConverged); SLOT_COUNT];
    let mut redone = [false; SLOT_COUNT];
    for i in 0..SLOT_COUNT {
        let (q, status) = seeds[i];
        let landed_home = matches!(refined[i], Ok(root) if root.slot() == i);
        if status != SlotStatus::Valid || landed_home {
            continue;
        }
        let nominal = crate::jacobian::singular_factors(model.dh(), &model.dh_angles(&q));
        if near_surfaces(model, nominal, NEAR_SINGULAR).0 == 0 {
            continue;
        }
        strays[i] = refined[i].ok();
        again[i] = corrected_start(model, chain, &k, target, i, seeds[i], None);
        redone[i] = true;
    }
    if redone.contains(&true) {
        let second = refine_all(chain, target, &again);
        for i in 0..SLOT_COUNT {
            if redone[i] {
                refined[i] = second[i];
            }
        }
    }
    for (i, (seed, result)) in seeds.iter().zip(refined).enumerate() {
        match result {
            Ok(root) => {
                plausible[i] = true;
                place(model, root, &mut found);
            }
            Err(status) => {
                failed[i] = status;
                retry[i] = near[i].unwrap_or_else(|| {
                    seed.0.iter().all(|v| v.is_finite()) && near_target(&chain.flange(&seed.0))
                });
                plausible[i] = retry[i] || seed.1 == SlotStatus::Valid;
            }
        }
    }
    for stray in strays.into_iter().flatten() {
        place(model, stray, &mut found);
    }
    // The fall-backs, side by side in lanes, placed in slot order.
    let mut tried = [false; SLOT_COUNT];
    let mut fallbacks = [[0.0; 6]; SLOT_COUNT];
    let mut count = 0;
    for i in 0..SLOT_COUNT {
        // Out of reach, an elbow's two slots share the clamped seed, and the same start finds
        // the same root.
        if !retry[i] || found[i].is_some() || (0..i).any(|j| tried[j] && seeds[j].0 == seeds[i].0) {
            continue;
        }
        tried[i] = true;
        fallbacks[count] = seeds[i].0;
        count += 1;
    }
    let mut fallback_roots = [None; SLOT_COUNT];
    lanes::damped_group(
        chain,
        target,
        &fallbacks[..count],
        &mut fallback_roots[..count],
    );
    for root in fallback_roots[..count].iter().flatten() {
        place(model, *root, &mut found);
    }
    let twin_reach = (TWIN_REACH * check.max_seed_rotation_rad).min(NEAR_SINGULAR);
    search_twins(model, chain, target, &plausible, twin_reach, &mut found);
    let wrist_reach = WRIST_SEARCH_REACH * check.max_seed_rotation_rad;
    search_wrist_turns(model, chain, target, &seeds, wrist_reach, &mut found);
    for root in found.iter_mut().flatten() {
        let (_, [elbow, _, shoulder]) = near_surfaces(model, root.factors, NEAR_SINGULAR);
        if elbow.min(shoulder) < POLISH_NEAR_FOLD {
            *root = polished(chain, target, *root);
        }
    }
    let thresholds = &settings.thresholds;
    let policy = &settings.angles;
    for (i, slot) in out.slots.iter_mut().enumerate() {
        slot.branch = Branch::of_slot(i);
        slot.duplicate_of = None;
        let Some(Root { q, factors }) = found[i] else {
            slot.joints = None;
            slot.shoulder_term = None;
            slot.status = failed[i];
            continue;
        };
        // Whole turns leave the factors as they are.
        let q = q.map(|a| policy.canonical(a));
        let (s3, s5, shoulder) = factors;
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
        } else if (0..6).all(|j| model.limits().contains(j, q[j]))
            || policy.place_all(&q, &q, model.limits()).is_some()
        {
            // Canonical angles inside the limits place under every policy; only others need
            // the windings looked at (as in the analytic kernel).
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
