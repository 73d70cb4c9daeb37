//! All eight slots without branches on the data: the steps of [`super::steps`] for every
//! branch, the 20 atan2 of a pose evaluated together, then canonical angles, limit checks and the
//! flags that the slot assembly ([`assemble_into`]) needs.
//!
//! Two arrangements of the same per-lane arithmetic:
//! - [`solve_one`]: one pose, its branches side by side on SIMD lanes (2 q1 roots, 4 (q1, q5)
//!   groups, 8 slots), for [`super::solve_flange`];
//! - [`solve_lanes`]: `W` poses side by side, one branch after the other, for the batched solver.
//!
//! Every value is produced by the same sequence of IEEE operations in both (a branch sign is a
//! `+-1` lane either way), so both give bit-identical results.

use super::steps::{
    Consts, ElbowTerms, ShoulderTerms, Target, WristAngles, WristTerms, canonical, elbow_terms,
    q2_args, q234_direction, reduce, shoulder_terms, slot_angles, wrist_angles, wrist_terms,
};
use super::{Branch, DUPLICATE_TOLERANCE, IkSolutions, SLOT_COUNT, SlotStatus, mark_duplicates};
use crate::angles::AnglePolicy;
use crate::fastmath::{Lane, LaneMask, Lanes, atan2_lanes};
use crate::model::{JointLimits, RobotModel};

/// What [`assemble_into`] reads about one pose. Groups are `g = 2 i1 + i5`, slots `2 g + i3`.
pub(crate) trait SlotSource {
    /// q1 has real solutions.
    fn reachable(&self) -> bool;
    /// Both q5 of q1 root `i1` are wrist-singular.
    fn wrist_singular(&self, i1: usize) -> bool;
    /// Group `g` is out of reach.
    fn out_of_reach(&self, g: usize) -> bool;
    /// Group `g` is elbow-singular.
    fn elbow_singular(&self, g: usize) -> bool;
    /// Group `g` is shoulder-singular.
    fn shoulder_singular(&self, g: usize) -> bool;
    /// The shoulder term of group `g` (m).
    fn shoulder_term(&self, g: usize) -> f64;
    /// The canonical angle of joint `j` (0-based) of `slot` (meaningful where the slot's status
    /// determines it).
    fn joint(&self, slot: usize, j: usize) -> f64;
    /// Every joint of `slot` inside its limits as it stands.
    fn in_limits(&self, slot: usize) -> bool;
    /// Whether duplicates need the full pairwise comparison.
    fn check_duplicates(&self) -> bool;
}

/// Whether two canonical angles may be duplicates: `|a - b|` modulo 2 pi within
/// [`DUPLICATE_TOLERANCE`], with a margin so that no pair the exact test accepts is missed.
#[inline(always)]
fn may_coincide<V: Lane>(a: V, b: V) -> V::Mask {
    reduce(a - b)
        .abs()
        .le(V::splat(DUPLICATE_TOLERANCE + 1e-12))
}

/// Every joint of `q` (canonical angles) inside the limits.
#[inline(always)]
fn inside_limits<V: Lane>(k: &Consts, q: &[V; 6]) -> V::Mask {
    if k.limits_cover_a_turn {
        // -pi < q <= pi for canonical angles.
        return V::mask_splat(true);
    }
    let mut inside = q[0].ge(V::splat(k.lower[0])) & q[0].le(V::splat(k.upper[0]));
    for (j, v) in q.iter().enumerate().skip(1) {
        inside = inside & v.ge(V::splat(k.lower[j])) & v.le(V::splat(k.upper[j]));
    }
    inside
}

/// One pose, branches on lanes (see the module documentation).
pub(crate) struct OneCore {
    reachable: bool,
    wrist_singular: LaneMask<2>,
    out_of_reach: LaneMask<4>,
    elbow_singular: LaneMask<4>,
    shoulder_singular: LaneMask<4>,
    shoulder_term: Lanes<4>,
    /// Per joint, lanes = slots.
    joints: [Lanes<8>; 6],
    in_limits: LaneMask<8>,
    check_duplicates: bool,
}

impl<const W: usize> Target<Lanes<W>> {
    #[inline(always)]
    fn splat(t: &Target<f64>) -> Self {
        let mut out = Target {
            r: [[Lanes([0.0; W]); 3]; 3],
            p: [Lanes([0.0; W]); 3],
        };
        for i in 0..3 {
            for j in 0..3 {
                out.r[i][j] = Lanes([t.r[i][j]; W]);
            }
            out.p[i] = Lanes([t.p[i]; W]);
        }
        out
    }
}

/// Concatenates two pairs of lanes.
#[inline(always)]
fn pair(a: Lanes<2>, b: Lanes<2>) -> Lanes<4> {
    Lanes([a.0[0], a.0[1], b.0[0], b.0[1]])
}

#[inline(always)]
pub(crate) fn solve_one(k: &Consts, t: &Target<f64>) -> OneCore {
    // Per q1 root: lanes [+, -].
    let t2 = Target::<Lanes<2>>::splat(t);
    let shoulder = shoulder_terms(k, &t2);
    let (s1, c1) = shoulder.root(Lanes([1.0, -1.0]));
    let wrist = wrist_terms(k, &t2, s1, c1);
    let angles = wrist_angles(&t2, &wrist);
    // Per (q1, q5) group: lanes [++, +-, -+, --].
    let t4 = Target::<Lanes<4>>::splat(t);
    let sign5 = Lanes([1.0, -1.0, 1.0, -1.0]);
    let (s234, c234) = angles.q234_direction;
    let elbow = elbow_terms(
        k,
        &t4,
        (s1.widen(), c1.widen(), wrist.s5_abs.widen()),
        sign5,
        q234_direction((s234.widen(), c234.widen()), sign5),
    );
    // Per slot.
    let (kc, ks, c3, s3) = elbow.planar();
    let planar = (kc.widen(), ks.widen(), c3.widen(), s3.widen());
    let (y2, x2) = q2_args(
        k,
        planar,
        Lanes([1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
    );
    // The 20 atan2: [q1, q5] and [q6, q234] per root, q3 per group, q2 per slot.
    let (y5, x5) = wrist.q5_args();
    let (y6, x6) = angles.q6_args;
    let (y234, x234) = angles.q234_args;
    let (y3, x3) = elbow.q3_args();
    let q1_q5 = atan2_lanes(pair(s1, y5), pair(c1, x5));
    let q6_q234 = atan2_lanes(pair(y6, y234), pair(x6, x234));
    let q3 = atan2_lanes(y3, x3);
    let q2 = atan2_lanes(y2, x2);
    let spread = |v: Lanes<4>, first: usize| Lanes::<2>([v.0[first], v.0[first + 1]]).widen::<8>();
    let raw = slot_angles(
        [
            spread(q1_q5, 0),
            spread(q1_q5, 2),
            spread(q6_q234, 0),
            spread(q6_q234, 2),
            q3.widen(),
            q2,
        ],
        Lanes([1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0, -1.0]),
        Lanes([1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
    );
    let mut joints = raw;
    for q in &mut joints {
        *q = canonical(k, *q);
    }
    let in_limits = inside_limits(k, &joints);

    let reachable = shoulder.reachable.get(0);
    let mut complex = may_coincide(joints[0].0[0], joints[0].0[4]);
    for i1 in 0..2 {
        complex |= may_coincide(joints[4].0[4 * i1], joints[4].0[4 * i1 + 2]);
    }
    for g in 0..4 {
        let q3_known = !(wrist.singular.get(g >> 1) | elbow.out_of_reach.get(g));
        complex |= q3_known & may_coincide(joints[2].0[2 * g], joints[2].0[2 * g + 1]);
    }
    let shoulder_singular = elbow.shoulder_term.abs().le(Lanes::splat(k.shoulder_m));
    OneCore {
        reachable,
        wrist_singular: wrist.singular,
        out_of_reach: elbow.out_of_reach,
        elbow_singular: elbow.singular,
        shoulder_singular,
        shoulder_term: elbow.shoulder_term,
        joints,
        in_limits,
        check_duplicates: reachable & complex,
    }
}

impl SlotSource for OneCore {
    #[inline(always)]
    fn reachable(&self) -> bool {
        self.reachable
    }
    #[inline(always)]
    fn wrist_singular(&self, i1: usize) -> bool {
        self.wrist_singular.get(i1)
    }
    #[inline(always)]
    fn out_of_reach(&self, g: usize) -> bool {
        self.out_of_reach.get(g)
    }
    #[inline(always)]
    fn elbow_singular(&self, g: usize) -> bool {
        self.elbow_singular.get(g)
    }
    #[inline(always)]
    fn shoulder_singular(&self, g: usize) -> bool {
        self.shoulder_singular.get(g)
    }
    #[inline(always)]
    fn shoulder_term(&self, g: usize) -> f64 {
        self.shoulder_term.0[g]
    }
    #[inline(always)]
    fn joint(&self, slot: usize, j: usize) -> f64 {
        self.joints[j].0[slot]
    }
    #[inline(always)]
    fn in_limits(&self, slot: usize) -> bool {
        self.in_limits.get(slot)
    }
    #[inline(always)]
    fn check_duplicates(&self) -> bool {
        self.check_duplicates
    }
}

/// `W` poses, one per lane (see the module documentation).
pub(crate) struct Core<const W: usize> {
    reachable: LaneMask<W>,
    /// Per q1 root.
    wrist_singular: [LaneMask<W>; 2],
    /// Per (q1, q5) group.
    out_of_reach: [LaneMask<W>; 4],
    elbow_singular: [LaneMask<W>; 4],
    shoulder_singular: [LaneMask<W>; 4],
    shoulder_term: [Lanes<W>; 4],
    /// Per slot and joint.
    joints: [[Lanes<W>; 6]; SLOT_COUNT],
    in_limits: [LaneMask<W>; SLOT_COUNT],
    check_duplicates: LaneMask<W>,
}

/// What one q1 root gives: its direction, the wrist terms and the atan2 of q1, q5, q6 and q234
/// (`+` branches).
struct RootPart<V: Lane> {
    s1: V,
    c1: V,
    wrist: WristTerms<V>,
    angles: WristAngles<V>,
    /// q1, q5, q6, q234.
    q: [V; 4],
}

#[inline(always)]
fn root_part<V: Lane>(
    k: &Consts,
    t: &Target<V>,
    shoulder: &ShoulderTerms<V>,
    sign: V,
) -> RootPart<V> {
    let (s1, c1) = shoulder.root(sign);
    let wrist = wrist_terms(k, t, s1, c1);
    let angles = wrist_angles(t, &wrist);
    let (y5, x5) = wrist.q5_args();
    let (y6, x6) = angles.q6_args;
    let (y234, x234) = angles.q234_args;
    RootPart {
        s1,
        c1,
        wrist,
        angles,
        q: [
            atan2_lanes(s1, c1),
            atan2_lanes(y5, x5),
            atan2_lanes(y6, x6),
            atan2_lanes(y234, x234),
        ],
    }
}

/// What one (q1, q5) group gives: the elbow terms and the atan2 of q3 (`+` branch) and of q2 for
/// both q3 branches.
struct GroupPart<V: Lane> {
    elbow: ElbowTerms<V>,
    q3: V,
    q2: [V; 2],
}

#[inline(always)]
fn group_part<V: Lane>(
    k: &Consts,
    t: &Target<V>,
    root: &RootPart<V>,
    sign5: V,
    [plus, minus]: [V; 2],
) -> GroupPart<V> {
    let elbow = elbow_terms(
        k,
        t,
        (root.s1, root.c1, root.wrist.s5_abs),
        sign5,
        q234_direction(root.angles.q234_direction, sign5),
    );
    let (y3, x3) = elbow.q3_args();
    let (yp, xp) = q2_args(k, elbow.planar(), plus);
    let (ym, xm) = q2_args(k, elbow.planar(), minus);
    GroupPart {
        elbow,
        q3: atan2_lanes(y3, x3),
        q2: [atan2_lanes(yp, xp), atan2_lanes(ym, xm)],
    }
}

/// The canonical angles of one slot.
#[inline(always)]
fn slot_part<V: Lane>(
    k: &Consts,
    root: &RootPart<V>,
    group: &GroupPart<V>,
    (sign5, sign3): (V, V),
    i3: usize,
) -> [V; 6] {
    let [q1, q5, q6, q234] = root.q;
    let raw = slot_angles([q1, q5, q6, q234, group.q3, group.q2[i3]], sign5, sign3);
    [
        canonical(k, raw[0]),
        canonical(k, raw[1]),
        canonical(k, raw[2]),
        canonical(k, raw[3]),
        canonical(k, raw[4]),
        canonical(k, raw[5]),
    ]
}

/// What [`solve_slot`] gives for its slot.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OneSlot {
    /// q1 has real solutions.
    pub reachable: bool,
    /// The slot's q1 root is wrist-singular.
    pub wrist_singular: bool,
    /// The slot's group is out of reach.
    pub out_of_reach: bool,
    /// The canonical angles (meaningful where the flags determine them).
    pub joints: [f64; 6],
}

/// One slot of one pose, the steps of its branch alone: what the calibrated IK's seed
/// corrections need (one slot of a moved target). The same IEEE operations as that slot's lane of
/// [`solve_one`], so the same bits, at about a quarter of its work.
#[inline(always)]
pub(crate) fn solve_slot(k: &Consts, t: &Target<f64>, slot: usize) -> OneSlot {
    let sign = |bit: usize| if slot & bit == 0 { 1.0 } else { -1.0 };
    let shoulder = shoulder_terms(k, t);
    let root = root_part(k, t, &shoulder, sign(4));
    let group = group_part(k, t, &root, sign(2), [1.0, -1.0]);
    OneSlot {
        reachable: shoulder.reachable,
        wrist_singular: root.wrist.singular,
        out_of_reach: group.elbow.out_of_reach,
        joints: slot_part(k, &root, &group, (sign(2), sign(1)), slot & 1),
    }
}

/// Written out branch by branch (no loops over branches, no closures) so that after inlining it
/// is one straight block whose values stay in registers, in the caller's instruction set.
#[inline(always)]
pub(crate) fn solve_lanes<const W: usize>(k: &Consts, t: &Target<Lanes<W>>) -> Core<W> {
    let p = Lanes::<W>::splat(1.0);
    let m = Lanes::<W>::splat(-1.0);
    let shoulder = shoulder_terms(k, t);
    let r = [root_part(k, t, &shoulder, p), root_part(k, t, &shoulder, m)];
    let g = [
        group_part(k, t, &r[0], p, [p, m]),
        group_part(k, t, &r[0], m, [p, m]),
        group_part(k, t, &r[1], p, [p, m]),
        group_part(k, t, &r[1], m, [p, m]),
    ];
    let joints = [
        slot_part(k, &r[0], &g[0], (p, p), 0),
        slot_part(k, &r[0], &g[0], (p, m), 1),
        slot_part(k, &r[0], &g[1], (m, p), 0),
        slot_part(k, &r[0], &g[1], (m, m), 1),
        slot_part(k, &r[1], &g[2], (p, p), 0),
        slot_part(k, &r[1], &g[2], (p, m), 1),
        slot_part(k, &r[1], &g[3], (m, p), 0),
        slot_part(k, &r[1], &g[3], (m, m), 1),
    ];
    let in_limits = [
        inside_limits(k, &joints[0]),
        inside_limits(k, &joints[1]),
        inside_limits(k, &joints[2]),
        inside_limits(k, &joints[3]),
        inside_limits(k, &joints[4]),
        inside_limits(k, &joints[5]),
        inside_limits(k, &joints[6]),
        inside_limits(k, &joints[7]),
    ];
    let wrist_singular = [r[0].wrist.singular, r[1].wrist.singular];
    let out_of_reach = [
        g[0].elbow.out_of_reach,
        g[1].elbow.out_of_reach,
        g[2].elbow.out_of_reach,
        g[3].elbow.out_of_reach,
    ];
    let q3_known = |i: usize| !(wrist_singular[i >> 1] | out_of_reach[i]);
    let complex = may_coincide(joints[0][0], joints[4][0])
        | may_coincide(joints[0][4], joints[2][4])
        | may_coincide(joints[4][4], joints[6][4])
        | (q3_known(0) & may_coincide(joints[0][2], joints[1][2]))
        | (q3_known(1) & may_coincide(joints[2][2], joints[3][2]))
        | (q3_known(2) & may_coincide(joints[4][2], joints[5][2]))
        | (q3_known(3) & may_coincide(joints[6][2], joints[7][2]));
    let shoulder_m = Lanes::splat(k.shoulder_m);
    Core {
        reachable: shoulder.reachable,
        wrist_singular,
        out_of_reach,
        elbow_singular: [
            g[0].elbow.singular,
            g[1].elbow.singular,
            g[2].elbow.singular,
            g[3].elbow.singular,
        ],
        shoulder_singular: [
            g[0].elbow.shoulder_term.abs().le(shoulder_m),
            g[1].elbow.shoulder_term.abs().le(shoulder_m),
            g[2].elbow.shoulder_term.abs().le(shoulder_m),
            g[3].elbow.shoulder_term.abs().le(shoulder_m),
        ],
        shoulder_term: [
            g[0].elbow.shoulder_term,
            g[1].elbow.shoulder_term,
            g[2].elbow.shoulder_term,
            g[3].elbow.shoulder_term,
        ],
        joints,
        in_limits,
        check_duplicates: shoulder.reachable & complex,
    }
}

/// Lane `l` of a [`Core`].
pub(crate) struct LaneView<'a, const W: usize> {
    pub core: &'a Core<W>,
    pub l: usize,
}

impl<const W: usize> SlotSource for LaneView<'_, W> {
    #[inline(always)]
    fn reachable(&self) -> bool {
        self.core.reachable.get(self.l)
    }
    #[inline(always)]
    fn wrist_singular(&self, i1: usize) -> bool {
        self.core.wrist_singular[i1].get(self.l)
    }
    #[inline(always)]
    fn out_of_reach(&self, g: usize) -> bool {
        self.core.out_of_reach[g].get(self.l)
    }
    #[inline(always)]
    fn elbow_singular(&self, g: usize) -> bool {
        self.core.elbow_singular[g].get(self.l)
    }
    #[inline(always)]
    fn shoulder_singular(&self, g: usize) -> bool {
        self.core.shoulder_singular[g].get(self.l)
    }
    #[inline(always)]
    fn shoulder_term(&self, g: usize) -> f64 {
        self.core.shoulder_term[g].0[self.l]
    }
    #[inline(always)]
    fn joint(&self, slot: usize, j: usize) -> f64 {
        self.core.joints[slot][j].0[self.l]
    }
    #[inline(always)]
    fn in_limits(&self, slot: usize) -> bool {
        self.core.in_limits[slot].get(self.l)
    }
    #[inline(always)]
    fn check_duplicates(&self) -> bool {
        self.core.check_duplicates.get(self.l)
    }
}

/// The eight slots of one pose, written into `out` (whatever it held before).
///
/// Duplicates: when [`SlotSource::check_duplicates`] is false, slots of different groups cannot
/// coincide (each such pair differs in a q1 or q5 whose two candidates are apart) and the two
/// slots of a group coincide exactly when q3 is undetermined (wrist-singular or out of reach: both
/// hold the same angles), so the second is marked a duplicate of the first; otherwise every pair
/// is compared, as [`mark_duplicates`] does.
#[inline(always)]
pub(crate) fn assemble_into<S: SlotSource>(
    src: &S,
    policy: &AnglePolicy,
    limits: &JointLimits,
    out: &mut IkSolutions,
) {
    let reachable = src.reachable();
    let continuous = matches!(policy, AnglePolicy::Continuous);
    // Every field of every slot is written on every path, and the status is picked from flags
    // rather than by nested branches: the statuses of neighbouring poses differ unpredictably
    // (out-of-reach groups are common), and mispredicted branches cost more than the stores.
    for (i, slot) in out.slots.iter_mut().enumerate() {
        let g = i >> 1;
        let wrist = src.wrist_singular(g >> 1);
        let far = src.out_of_reach(g);
        let elbow = src.elbow_singular(g);
        let shoulder = src.shoulder_singular(g);
        let determined = reachable & !wrist & !far;
        slot.branch = Branch::of_slot(i);
        slot.duplicate_of = None;
        // Written in place, element by element (a temporary array would be copied).
        let q = slot.joints.insert([0.0; 6]);
        for (j, v) in q.iter_mut().enumerate() {
            *v = src.joint(i, j);
        }
        // Only where the canonical angles leave the limits does another winding need a look
        // (never for limits that cover a turn).
        let inside = src.in_limits(i)
            || (determined && continuous && policy.place_all(q, q, limits).is_some());
        slot.shoulder_term = Some(src.shoulder_term(g));
        if !determined {
            slot.joints = None;
            slot.shoulder_term = None;
        }
        slot.status = if !reachable {
            SlotStatus::Unreachable
        } else if wrist {
            SlotStatus::WristSingular
        } else if far {
            SlotStatus::OutOfReach
        } else if elbow {
            SlotStatus::ElbowSingular
        } else if shoulder {
            SlotStatus::ShoulderSingular
        } else if inside {
            SlotStatus::Valid
        } else {
            SlotStatus::OutsideLimits
        };
    }
    if !reachable {
        return;
    }
    let slots = &mut out.slots;
    if src.check_duplicates() {
        let partial: [[Option<f64>; 6]; SLOT_COUNT] = std::array::from_fn(|i| {
            let q: [f64; 6] = std::array::from_fn(|j| src.joint(i, j));
            match slots[i].status {
                SlotStatus::Unreachable => [None; 6],
                SlotStatus::WristSingular => [Some(q[0]), None, None, None, Some(q[4]), None],
                SlotStatus::OutOfReach => [Some(q[0]), None, None, None, Some(q[4]), Some(q[5])],
                _ => q.map(Some),
            }
        });
        mark_duplicates(slots, &partial);
    } else {
        for g in 0..4 {
            if matches!(
                slots[2 * g].status,
                SlotStatus::WristSingular | SlotStatus::OutOfReach
            ) {
                slots[2 * g + 1].duplicate_of = Some(2 * g);
            }
        }
    }
}

/// For a model with a [`crate::JointMap`]: turns the DH angles [`assemble_into`] wrote into the
/// controller's (canonical under `policy`) and decides within or outside the limits on those.
/// The kernel's own limit test was skipped for such a model (`Consts::limits_cover_a_turn`), so
/// every slot not singular came out `Valid`; the singular statuses rank above the limits and stay.
pub(crate) fn map_to_controller_angles(
    policy: &AnglePolicy,
    model: &RobotModel,
    out: &mut IkSolutions,
) {
    let Some(map) = model.mapped_joints() else {
        return;
    };
    for slot in &mut out.slots {
        let Some(q) = slot.joints.as_mut() else {
            continue;
        };
        for (j, v) in q.iter_mut().enumerate() {
            *v = policy.canonical(map.from_dh(j, *v));
        }
        if slot.status == SlotStatus::Valid && policy.place_all(q, q, model.limits()).is_none() {
            slot.status = SlotStatus::OutsideLimits;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::flange_closed_form;
    use crate::settings::SolverSettings;
    use nalgebra::{Rotation3, Vector3};
    use rand::{RngExt, SeedableRng};

    /// Each slot alone gives the bits and flags of its lane of the whole pose's solve: on poses
    /// of every preset, at random reachable and unreachable targets, with and without snapping.
    #[test]
    fn one_slot_alone_gives_the_bits_of_its_lane_of_the_whole_solve() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let mut compared = [0usize; 3];
        for name in crate::presets::preset_names() {
            let model = RobotModel::preset(name).unwrap();
            for settings in [SolverSettings::DEFAULT, SolverSettings::PAPER] {
                let k = Consts::new(&model, &settings);
                for trial in 0..2_000 {
                    let q: [f64; 6] = std::array::from_fn(|_| rng.random_range(-3.2..3.2));
                    let mut target = flange_closed_form(model.dh(), &model.dh_angles(&q));
                    if trial % 4 == 1 {
                        // Anywhere in a cube twice the arm's size, turned at random.
                        let size = 2.0 * model.dh().characteristic_length();
                        target.position = Vector3::from_fn(|_, _| rng.random_range(-size..size));
                        target.rotation =
                            *Rotation3::new(Vector3::from_fn(|_, _| rng.random_range(-3.0..3.0)))
                                .matrix();
                    } else if trial % 4 == 2 {
                        // Next to the wrist singularity.
                        let mut near = q;
                        near[4] = rng.random_range(-1e-6..1e-6);
                        target = flange_closed_form(model.dh(), &model.dh_angles(&near));
                    }
                    let t = Target::of(&target);
                    let whole = solve_one(&k, &t);
                    for slot in 0..SLOT_COUNT {
                        let g = slot >> 1;
                        let one = solve_slot(&k, &t, slot);
                        assert_eq!(one.reachable, whole.reachable(), "{name} trial {trial}");
                        assert_eq!(one.wrist_singular, whole.wrist_singular(g >> 1));
                        assert_eq!(one.out_of_reach, whole.out_of_reach(g));
                        for j in 0..6 {
                            let (a, b) = (one.joints[j], whole.joint(slot, j));
                            assert!(
                                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                                "{name} trial {trial} slot {slot} joint {j}: {a} vs {b}"
                            );
                        }
                        let kind = if !one.reachable {
                            2
                        } else {
                            usize::from(one.out_of_reach)
                        };
                        compared[kind] += 1;
                    }
                }
            }
        }
        // In reach, out of reach, and (rarer: within d4 of the base axis) unreachable.
        assert!(
            compared[0] > 100_000 && compared[1] > 10_000 && compared[2] > 100,
            "compared {compared:?}"
        );
    }
}
