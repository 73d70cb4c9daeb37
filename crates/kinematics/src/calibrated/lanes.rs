//! Newton's method for four or eight starts at once, one per SIMD lane: the same steps as
//! [`super::refine::newton`] (the chain's product, the pose error, elimination with partial
//! pivoting, the step shortened to [`MAX_STEP`]), each lane stopping where its own start
//! converges or fails; and likewise the deflated and the damped iterations of the searches.
//! Most of a calibrated IK is these iterations, and the eight slots' are independent
//! (docs/calibrated-arms.md). Every lane's arithmetic is the same whatever the group's width and
//! register type, so a start's result has the same bits in any group.

use nalgebra::Vector3;

use crate::angles::same_configuration;
#[cfg(doc)]
use crate::calibrated::chain::ChainFrames;
use crate::calibrated::chain::{JointChain, PARALLEL_AXES};
use crate::calibrated::refine::{
    FALLBACK_NEWTON_STEPS, MAX_NEWTON_STEPS, MAX_STEP, REFINE_TOLERANCE, Root, StallTest, damping,
};
use crate::fastmath::{HALF_PI_PARTS, Lane, LaneArray, Lanes, ROUNDING_SHIFT, sin_cos_terms_fused};
use crate::fk::{FlangeFrame, Joints};
use crate::ik::DUPLICATE_TOLERANCE;

/// Longest plain Newton step (the sum of its |dq|, rad) after which a lane takes the result as
/// its root without evaluating the chain again ([`iterate`]). The step solves the chain's linear
/// model, and the model's error after a step of length h is at most h^2 / 2 times the chain's
/// largest second derivative: the length of its links (seven, at most
/// [`JointChain::MAX_OFFSET`] each) for the position, 1 for the rotation; at 1e-8 that is below
/// 4e-15, within the tolerance. The singular factors, taken from the frames before the step, are
/// those of the root to about 1e-8, finer than a root next to a fold is itself known.
const FINAL_STEP: f64 = 1e-8;

/// Starts per group on a CPU without AVX-512, and for groups of at most this many on one with it
/// (a wider register would only carry empty lanes).
const NARROW: usize = 4;

/// Starts per group where the CPU has AVX-512: all eight slots of a pose in one group.
#[cfg(target_arch = "x86_64")]
const WIDE: usize = 8;

type Vec3<V> = [V; 3];

/// One evaluation of the chain in every lane: each joint's axis (times its sign) and a point
/// on it, and the flange.
struct Frames<V> {
    axes: [Vec3<V>; 6],
    points: [Vec3<V>; 6],
    /// Row-major: `rotation[row][column]`.
    rotation: [Vec3<V>; 3],
    position: Vec3<V>,
}

#[inline(always)]
fn splat3<V: Lane>(v: &Vector3<f64>) -> Vec3<V> {
    [V::splat(v.x), V::splat(v.y), V::splat(v.z)]
}

#[inline(always)]
fn cross<V: Lane>(a: &Vec3<V>, b: &Vec3<V>) -> Vec3<V> {
    [
        a[1].mul_add(b[2], -(a[2] * b[1])),
        a[2].mul_add(b[0], -(a[0] * b[2])),
        a[0].mul_add(b[1], -(a[1] * b[0])),
    ]
}

/// `a - b` without its component along the unit vector `n`.
#[inline(always)]
fn across<V: Lane>(a: &Vec3<V>, b: &Vec3<V>, n: &Vec3<V>) -> Vec3<V> {
    let v = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let along = dot(&v, n);
    [
        (-n[0]).mul_add(along, v[0]),
        (-n[1]).mul_add(along, v[1]),
        (-n[2]).mul_add(along, v[2]),
    ]
}

/// `a . b`, fused.
#[inline(always)]
fn dot<V: Lane>(a: &Vec3<V>, b: &Vec3<V>) -> V {
    a[0].mul_add(b[0], a[1].mul_add(b[1], a[2] * b[2]))
}

#[inline(always)]
fn norm<V: Lane>(a: &Vec3<V>) -> V {
    dot(a, a).sqrt()
}

/// `(sin x, cos x)` lane by lane: the reduction of [`crate::fastmath::sin_cos6`] and its Taylor
/// polynomials with fused multiply-adds, within one ulp of libm's (`|x|` below the reduction
/// limit, which the caller checks).
#[inline(always)]
fn sin_cos<V: Lane>(x: V) -> (V, V) {
    const SHIFT: f64 = ROUNDING_SHIFT;
    let k = (x * V::splat(std::f64::consts::FRAC_2_PI) + V::splat(SHIFT)) - V::splat(SHIFT);
    let r = ((x - k * V::splat(HALF_PI_PARTS[0])) - k * V::splat(HALF_PI_PARTS[1]))
        - k * V::splat(HALF_PI_PARTS[2]);
    let (s, c) = sin_cos_terms_fused(r);
    // k mod 4 as -2..=2 (k - 4 round(k / 4)), then the quadrant's swaps and signs.
    let m = k - V::splat(4.0) * ((k * V::splat(0.25) + V::splat(SHIFT)) - V::splat(SHIFT));
    let odd = m.abs().eq(V::splat(1.0));
    let (sin, cos) = (V::select(odd, c, s), V::select(odd, s, c));
    let (one, two, minus_one) = (V::splat(1.0), V::splat(2.0), V::splat(-1.0));
    let far = m.abs().eq(two);
    let negate_sin = far | m.eq(minus_one);
    let negate_cos = far | m.eq(one);
    (
        V::select(negate_sin, -sin, sin),
        V::select(negate_cos, -cos, cos),
    )
}

impl JointChain {
    /// [`JointChain::frames`] in every lane.
    #[inline(always)]
    fn lane_frames<V: Lane>(&self, q: &[V; 6]) -> Frames<V> {
        let m = &self.rotations[0];
        let mut r = [[V::splat(0.0); 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = V::splat(m[(i, j)]);
            }
        }
        let mut p = splat3(&self.translations[0]);
        // Filled joint by joint; a value other than zero keeps the compiler from calling memset.
        let mut axes = [p; 6];
        let mut points = [p; 6];
        // All six sines and cosines first, so that their constants are loaded once.
        let mut turns = [(p[0], p[0]); 6];
        for (turn, (angle, sign)) in turns.iter_mut().zip(q.iter().zip(&self.signs)) {
            *turn = sin_cos(V::splat(*sign) * *angle);
        }
        for i in 0..6 {
            points[i] = p;
            let sign = V::splat(self.signs[i]);
            axes[i] = [r[0][2] * sign, r[1][2] * sign, r[2][2] * sign];
            let (s, c) = turns[i];
            for row in &mut r {
                let (x, y) = (row[0], row[1]);
                row[0] = x.mul_add(c, y * s);
                row[1] = y.mul_add(c, -(x * s));
            }
            let t = splat3(&self.translations[i + 1]);
            for (k, row) in r.iter().enumerate() {
                p[k] = row[0].mul_add(t[0], row[1].mul_add(t[1], row[2].mul_add(t[2], p[k])));
            }
            let next = &self.rotations[i + 1];
            for row in &mut r {
                let old = *row;
                for (j, v) in row.iter_mut().enumerate() {
                    let column = [next[(0, j)], next[(1, j)], next[(2, j)]].map(V::splat);
                    *v = dot(&old, &column);
                }
            }
        }
        Frames {
            axes,
            points,
            rotation: r,
            position: p,
        }
    }
}

impl<V: Lane> Frames<V> {
    /// [`crate::calibrated::chain::pose_error`] in every lane.
    #[inline(always)]
    fn error_to(&self, target: &FlangeFrame) -> [V; 6] {
        let t = &target.rotation;
        let e = |i: usize, j: usize| {
            dot(
                &[t[(i, 0)], t[(i, 1)], t[(i, 2)]].map(V::splat),
                &self.rotation[j],
            )
        };
        let half = V::splat(0.5);
        [
            V::splat(target.position.x) - self.position[0],
            V::splat(target.position.y) - self.position[1],
            V::splat(target.position.z) - self.position[2],
            half * (e(2, 1) - e(1, 2)),
            half * (e(0, 2) - e(2, 0)),
            half * (e(1, 0) - e(0, 1)),
        ]
    }

    /// Each joint's Jacobian column, `[z x (p_flange - p); z]`, in every lane.
    #[inline(always)]
    fn jacobian_columns(&self) -> [[V; 6]; 6] {
        let mut columns = [[V::splat(0.0); 6]; 6];
        for (column, (z, point)) in columns.iter_mut().zip(self.axes.iter().zip(&self.points)) {
            let arm = [
                self.position[0] - point[0],
                self.position[1] - point[1],
                self.position[2] - point[2],
            ];
            let linear = cross(z, &arm);
            *column = [linear[0], linear[1], linear[2], z[0], z[1], z[2]];
        }
        columns
    }

    /// [`ChainFrames::newton_step`] in every lane; the mask marks the lanes whose Jacobian was
    /// exactly singular or whose step is not finite.
    // Indexed loops: the iterator forms compiled to lane-by-lane branches here.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn newton_step(&self, error: &[V; 6]) -> ([V; 6], V::Mask) {
        let columns = self.jacobian_columns();
        let mut rows = [[V::splat(0.0); 7]; 6];
        for k in 0..6 {
            for i in 0..6 {
                rows[k][i] = columns[i][k];
            }
            rows[k][6] = error[k];
        }
        solve(rows)
    }

    /// The damped (Levenberg-Marquardt) step of the fall-backs, `(J^T J + damping I)^-1 J^T
    /// error`, in every lane (see [`super::refine::newton_steps`]); the mask as for
    /// [`Frames::newton_step`].
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn damped_step(&self, error: &[V; 6], damping: V) -> ([V; 6], V::Mask) {
        let columns = self.jacobian_columns();
        let zero = V::splat(0.0);
        let mut rows = [[zero; 7]; 6];
        for a in 0..6 {
            for b in a..6 {
                let mut entry = zero;
                for k in 0..6 {
                    entry = columns[a][k].mul_add(columns[b][k], entry);
                }
                rows[a][b] = entry;
                rows[b][a] = entry;
            }
            rows[a][a] = rows[a][a] + damping;
            let mut gradient = zero;
            for k in 0..6 {
                gradient = columns[a][k].mul_add(error[k], gradient);
            }
            rows[a][6] = gradient;
        }
        solve(rows)
    }

    /// [`ChainFrames::singular_factors`] in every lane, as arrays (`s3`, `s5`, the shoulder
    /// term), lane last.
    #[inline(always)]
    fn singular_factors<const W: usize>(&self, signs: &[f64; 6]) -> [[f64; W]; 3]
    where
        V: LaneArray<W>,
    {
        // The axes themselves, not times their signs.
        let mut z = self.axes;
        for (axis, sign) in z.iter_mut().zip(signs) {
            for v in axis.iter_mut() {
                *v = *v * V::splat(*sign);
            }
        }
        let p = &self.points;
        let s5 = dot(&cross(&z[3], &z[5]), &z[4]);
        let n = &z[2];
        let (upper, fore) = (across(&p[2], &p[1], n), across(&p[3], &p[2], n));
        let s3 = dot(&cross(&upper, &fore), n) / (norm(&upper) * norm(&fore));
        // The wrist point: the point of axis 6 nearest axis 5 (axis 6's own point where the
        // two are parallel), as in `closest_point_on_line`.
        let (u, v) = (&z[5], &z[4]);
        let w = [p[5][0] - p[4][0], p[5][1] - p[4][1], p[5][2] - p[4][2]];
        let (uv, uw, vw) = (dot(u, v), dot(u, &w), dot(v, &w));
        let denominator = (-uv).mul_add(uv, V::splat(1.0));
        let t = V::select(
            denominator.lt(V::splat(PARALLEL_AXES)),
            V::splat(0.0),
            uv.mul_add(vw, -uw) / denominator,
        );
        let wrist = [
            u[0].mul_add(t, p[5][0]),
            u[1].mul_add(t, p[5][1]),
            u[2].mul_add(t, p[5][2]),
        ];
        let sideways = cross(&z[0], &z[1]);
        let length = norm(&sideways);
        let arm = [wrist[0] - p[0][0], wrist[1] - p[0][1], wrist[2] - p[0][2]];
        let shoulder = dot(&arm, &sideways) / length;
        [s3.to_array(), s5.to_array(), shoulder.to_array()]
    }
}

/// The singular factors of one evaluation's frames, computed for all lanes the first time a lane
/// asks for its own.
struct LaneFactors<const W: usize>(Option<[[f64; W]; 3]>);

impl<const W: usize> LaneFactors<W> {
    #[inline(always)]
    fn of_lane<V: LaneArray<W>>(
        &mut self,
        frames: &Frames<V>,
        signs: &[f64; 6],
        l: usize,
    ) -> (f64, f64, f64) {
        let f = match self.0 {
            Some(f) => f,
            None => *self.0.insert(frames.singular_factors(signs)),
        };
        (f[0][l], f[1][l], f[2][l])
    }
}

/// The solution of the 6 x 6 system whose augmented rows are `rows`, in every lane: Gaussian
/// elimination with partial pivoting, then back substitution; the mask marks the lanes with a
/// zero pivot or a solution that is not finite. Its divisions are the pivots' reciprocals, each
/// taken beside the elimination rather than in its sequence of dependent operations: an
/// iteration waits on this solve, so its length in sequence is much of an evaluation's time.
#[inline(always)]
fn solve<V: Lane>(mut rows: [[V; 7]; 6]) -> ([V; 6], V::Mask) {
    let zero = V::splat(0.0);
    let mut failed = V::mask_splat(false);
    // One call per column, so that every loop below has constant bounds and unrolls into
    // straight-line vector code.
    let mut inverses = [zero; 6];
    inverses[0] = eliminate::<V, 0>(&mut rows, &mut failed);
    inverses[1] = eliminate::<V, 1>(&mut rows, &mut failed);
    inverses[2] = eliminate::<V, 2>(&mut rows, &mut failed);
    inverses[3] = eliminate::<V, 3>(&mut rows, &mut failed);
    inverses[4] = eliminate::<V, 4>(&mut rows, &mut failed);
    inverses[5] = eliminate::<V, 5>(&mut rows, &mut failed);
    let mut step = [zero; 6];
    substitute::<V, 5>(&rows, &inverses, &mut step);
    substitute::<V, 4>(&rows, &inverses, &mut step);
    substitute::<V, 3>(&rows, &inverses, &mut step);
    substitute::<V, 2>(&rows, &inverses, &mut step);
    substitute::<V, 1>(&rows, &inverses, &mut step);
    substitute::<V, 0>(&rows, &inverses, &mut step);
    for s in &step {
        failed = failed | !s.abs().lt(V::splat(f64::INFINITY));
    }
    (step, failed)
}

/// Column `C` of the elimination of [`solve`]: partial pivoting lane by lane (each larger
/// candidate swapped up in turn), then the rows below cleared; `failed` gains the lanes whose
/// pivot is zero. Returns the pivot's reciprocal, for the back substitution.
///
/// A row below is cleared as `pivot * row - entry * head` rather than `row - (entry / pivot) *
/// head`: the same row scaled by the pivot, so the solution is the same, without a division
/// before the next column can start. The scale of the rows grows with the product of the
/// pivots so far: for a chain's Jacobian (entries at most 7 x [`JointChain::MAX_OFFSET`]) or its
/// damped normal matrix it stays many orders of magnitude inside the range of `f64`.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn eliminate<V: Lane, const C: usize>(rows: &mut [[V; 7]; 6], failed: &mut V::Mask) -> V {
    for candidate in C + 1..6 {
        let larger = rows[candidate][C].abs().gt(rows[C][C].abs());
        for k in C..7 {
            let (a, b) = (rows[C][k], rows[candidate][k]);
            rows[C][k] = V::select(larger, b, a);
            rows[candidate][k] = V::select(larger, a, b);
        }
    }
    let head = rows[C];
    let pivot = head[C];
    *failed = *failed | pivot.eq(V::splat(0.0));
    for row in C + 1..6 {
        let below = -rows[row][C];
        for k in C + 1..7 {
            rows[row][k] = below.mul_add(head[k], pivot * rows[row][k]);
        }
    }
    V::splat(1.0) / pivot
}

/// Unknown `C` of the back substitution of [`solve`], the later ones known: their terms summed
/// from the first one found, so that the one found last is added last (the shortest wait).
#[inline(always)]
fn substitute<V: Lane, const C: usize>(rows: &[[V; 7]; 6], inverses: &[V; 6], step: &mut [V; 6]) {
    let row = &rows[C];
    let mut known = V::splat(0.0);
    for k in (C + 1..6).rev() {
        known = row[k].mul_add(step[k], known);
    }
    step[C] = (row[6] - known) * inverses[C];
}

/// Newton's method from each start, in groups of lanes; each result is what
/// [`super::refine::newton`] gives from that start up to rounding (no stall test: within its
/// few steps plain Newton gives up by its step budget alone).
#[inline(always)]
pub(crate) fn newton_group(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    out: &mut [Option<Root>],
) {
    iterate::<MAX_NEWTON_STEPS, false>(chain, target, starts, &[], out);
}

/// Newton's method deflated at the roots `known`, from each start, in groups of lanes: what
/// [`super::refine::deflated_newton`] gives from that start up to rounding. A lane that
/// converges to a known root gives `None`.
#[inline(always)]
pub(crate) fn deflated_group(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    known: &[Joints],
    out: &mut [Option<Root>],
) {
    iterate::<FALLBACK_NEWTON_STEPS, false>(chain, target, starts, known, out);
}

/// The fall-backs' damped Newton from each start, in groups of lanes: what
/// [`super::refine::newton_steps`] with [`FALLBACK_NEWTON_STEPS`] gives from that start up to
/// rounding (the same damping, stall test and step budget).
#[inline(always)]
pub(crate) fn damped_group(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    out: &mut [Option<Root>],
) {
    iterate::<FALLBACK_NEWTON_STEPS, true>(chain, target, starts, &[], out);
}

/// `d` moved by whole turns into `[-pi, pi]` (to rounding), lane by lane.
#[inline(always)]
fn wrapped<V: Lane>(d: V) -> V {
    let tau = V::splat(std::f64::consts::TAU);
    let turns = (d / tau + V::splat(ROUNDING_SHIFT)) - V::splat(ROUNDING_SHIFT);
    V::select(
        d.abs().le(V::splat(std::f64::consts::PI)),
        d,
        d - turns * tau,
    )
}

/// The deflated step: the plain one divided by `1 - (grad log m) . step`, `m = prod (1 / |q -
/// k|^2 + 1)` (see [`super::refine::deflated_newton`]); the mask marks lanes standing on a
/// known root.
#[inline(always)]
fn deflate<V: Lane>(q: &[V; 6], known: &[Joints], step: &mut [V; 6]) -> V::Mask {
    let zero = V::splat(0.0);
    let mut dot = zero;
    let mut on_root = V::mask_splat(false);
    for k in known {
        let mut d = [zero; 6];
        for j in 0..6 {
            d[j] = wrapped(q[j] - V::splat(k[j]));
        }
        let mut n2 = zero;
        let mut d_step = zero;
        for j in 0..6 {
            n2 = d[j].mul_add(d[j], n2);
            d_step = d[j].mul_add(step[j], d_step);
        }
        on_root = on_root | n2.eq(zero);
        dot = dot - d_step * (V::splat(2.0) / (n2 * (V::splat(1.0) + n2)));
    }
    let divisor = V::splat(1.0) - dot;
    for s in step.iter_mut() {
        *s = *s / divisor;
    }
    on_root
}

/// The iteration of [`newton_group`], [`deflated_group`] and [`damped_group`] from `starts`, one
/// result per start in `out`: eight starts to a group where the CPU has AVX-512, four otherwise
/// (and for the last four or fewer). Each group's iteration is compiled on its own for AVX-512,
/// or AVX2 and FMA, where the CPU has them: inlined into its callers it was too large for the
/// compiler to keep its lanes in registers.
fn iterate<const STEPS: usize, const DAMPED: bool>(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    known: &[Joints],
    out: &mut [Option<Root>],
) {
    debug_assert_eq!(starts.len(), out.len());
    let mut done = 0;
    while done < starts.len() {
        let left = starts.len() - done;
        #[cfg(target_arch = "x86_64")]
        if left > NARROW && crate::fastmath::has_avx512_fma() {
            let n = left.min(WIDE);
            let (group, results) = (&starts[done..done + n], &mut out[done..done + n]);
            // SAFETY: the CPU supports AVX-512F and FMA, checked just above.
            unsafe { iterate_avx512::<STEPS, DAMPED>(chain, target, group, known, results) };
            done += n;
            continue;
        }
        let n = left.min(NARROW);
        let (group, results) = (&starts[done..done + n], &mut out[done..done + n]);
        iterate_narrow::<STEPS, DAMPED>(chain, target, group, known, results);
        done += n;
    }
}

/// One group of at most [`NARROW`] starts.
fn iterate_narrow<const STEPS: usize, const DAMPED: bool>(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    known: &[Joints],
    out: &mut [Option<Root>],
) {
    #[cfg(target_arch = "x86_64")]
    if crate::fastmath::has_avx2_fma() {
        // SAFETY: the CPU supports AVX2 and FMA, checked just above.
        return unsafe { iterate_avx2::<STEPS, DAMPED>(chain, target, starts, known, out) };
    }
    iterate_generic::<Lanes<NARROW>, NARROW, STEPS, DAMPED>(chain, target, starts, known, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn iterate_avx2<const STEPS: usize, const DAMPED: bool>(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    known: &[Joints],
    out: &mut [Option<Root>],
) {
    iterate_generic::<crate::fastmath::avx::F64x4, NARROW, STEPS, DAMPED>(
        chain, target, starts, known, out,
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn iterate_avx512<const STEPS: usize, const DAMPED: bool>(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    known: &[Joints],
    out: &mut [Option<Root>],
) {
    iterate_generic::<crate::fastmath::avx512::F64x8, WIDE, STEPS, DAMPED>(
        chain, target, starts, known, out,
    )
}

#[inline(always)]
fn iterate_generic<V: LaneArray<W>, const W: usize, const STEPS: usize, const DAMPED: bool>(
    chain: &JointChain,
    target: &FlangeFrame,
    starts: &[Joints],
    known: &[Joints],
    out: &mut [Option<Root>],
) {
    debug_assert!(starts.len() <= W && out.len() == starts.len());
    let n = starts.len();
    if n == 0 {
        return;
    }
    let mut q = [V::splat(0.0); 6];
    for (j, v) in q.iter_mut().enumerate() {
        let mut lanes = [0.0; W];
        for (l, x) in lanes.iter_mut().enumerate() {
            *x = starts[l.min(n - 1)][j];
        }
        *v = V::from_array(lanes);
    }
    // Bit `l` set while lane `l` iterates: the form a lane mask is made from.
    let mut running: u32 = (1 << n) - 1;
    for o in out.iter_mut() {
        *o = None;
    }
    // The damped iteration's stall test and damping, lane by lane, as in `newton_steps`.
    let mut stalls = [StallTest::NEW; W];
    let mut dampings = [0.0; W];
    for _ in 0..=STEPS {
        let limit = V::splat(crate::fastmath::REDUCTION_LIMIT);
        let inside = q
            .iter()
            .fold(V::mask_splat(true), |m, v| m & v.abs().lt(limit));
        let outside = running & !V::mask_bits(inside);
        if outside != 0 {
            // Huge or non-finite angles: the scalar iteration takes those lanes on (libm's
            // reduction), the others go on here.
            for (l, slot) in out.iter_mut().enumerate() {
                if outside >> l & 1 == 1 {
                    let start: Joints = std::array::from_fn(|j| q[j].to_array()[l]);
                    *slot = if known.is_empty() {
                        super::refine::newton_steps(chain, target, start, STEPS)
                    } else {
                        super::refine::deflated_newton(chain, target, start, known)
                    };
                }
            }
            running &= !outside;
            if running == 0 {
                return;
            }
        }
        let frames = chain.lane_frames(&q);
        let error = frames.error_to(target);
        let position = norm(&[error[0], error[1], error[2]]).to_array();
        let rotation = norm(&[error[3], error[4], error[5]]).to_array();
        let mut factors = LaneFactors(None);
        let mut q_lanes = [[0.0; W]; 6];
        for (lanes, v) in q_lanes.iter_mut().zip(&q) {
            *lanes = v.to_array();
        }
        for l in 0..n {
            if running >> l & 1 == 0 {
                continue;
            }
            let r = position[l].max(rotation[l]);
            if r <= REFINE_TOLERANCE {
                let mut q_l: Joints = [0.0; 6];
                for (x, lanes) in q_l.iter_mut().zip(&q_lanes) {
                    *x = lanes[l];
                }
                let new = !known
                    .iter()
                    .any(|k| same_configuration(k, &q_l, DUPLICATE_TOLERANCE));
                if new {
                    out[l] = Some(Root {
                        q: q_l,
                        factors: factors.of_lane(&frames, chain.signs(), l),
                    });
                }
                running &= !(1 << l);
            } else if !r.is_finite() {
                running &= !(1 << l);
            } else if DAMPED {
                if stalls[l].gives_up(r) {
                    running &= !(1 << l);
                }
                dampings[l] = damping(r);
            }
        }
        if running == 0 {
            return;
        }
        let (mut step, mut failed) = if DAMPED {
            frames.damped_step(&error, V::from_array(dampings))
        } else {
            frames.newton_step(&error)
        };
        if !known.is_empty() {
            failed = failed | deflate(&q, known, &mut step);
        }
        running &= !V::mask_bits(failed);
        let max_step = V::splat(MAX_STEP);
        let mut long = V::mask_splat(false);
        for s in &step {
            long = long | s.abs().gt(max_step);
        }
        // Steps to shorten are rare (far from a root); the others skip the division. A running
        // lane's step is finite, so its `long` is its longest component's test.
        if V::mask_bits(long) & running != 0 {
            let mut longest = step[0].abs();
            for s in &step[1..] {
                let a = s.abs();
                longest = V::select(a.gt(longest), a, longest);
            }
            let scale = max_step / longest;
            for s in step.iter_mut() {
                *s = V::select(long, *s * scale, *s);
            }
        }
        let moving = V::mask_from_bits(running);
        let mut length = V::splat(0.0);
        for (v, s) in q.iter_mut().zip(&step) {
            *v = V::select(moving, *v + *s, *v);
            length = length + s.abs();
        }
        // A plain Newton step this short lands within the tolerance (see FINAL_STEP). A deflated
        // one does not solve the linear model (the deflation scales it, by up to twice the
        // inverse distance to a known root), so a deflated lane evaluates its result.
        if known.is_empty() && !DAMPED {
            let length = length.to_array();
            for l in 0..n {
                if running >> l & 1 == 0 || length[l] > FINAL_STEP {
                    continue;
                }
                let q = std::array::from_fn(|j| q[j].to_array()[l]);
                out[l] = Some(Root {
                    q,
                    factors: factors.of_lane(&frames, chain.signs(), l),
                });
                running &= !(1 << l);
            }
        }
        if running == 0 {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fastmath::tests::sin_cos_ulps;
    use crate::model::RobotModel;
    use nalgebra::Isometry3;
    use rand::{RngExt, SeedableRng};

    /// `preset`'s exact chain with every joint origin moved by `offset` (m) and turned by the
    /// rotation vector `turn` (rad).
    fn perturbed(preset: &str, offset: [f64; 3], turn: [f64; 3]) -> JointChain {
        let nominal = RobotModel::preset(preset).unwrap();
        let exact = JointChain::of_dh(nominal.dh(), nominal.joint_map());
        let origins = exact.origins().map(|o| {
            o * Isometry3::new(
                nalgebra::Vector3::from(offset),
                nalgebra::Vector3::from(turn),
            )
        });
        JointChain::new(origins, *exact.flange_offset(), *exact.signs()).unwrap()
    }

    /// The lanes' sine and cosine (fused multiply-adds, so not the bits of
    /// [`crate::fastmath::sin_cos6`]) stay within one unit in the last place of libm's.
    #[test]
    fn lane_sin_cos_is_within_one_ulp_of_libm() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut worst = 0.0_f64;
        for round in 0..50_000 {
            let scale = [1e-8, 1.0, 4.0, 40.0, 9e4][round % 5];
            let x: [f64; 4] = std::array::from_fn(|_| rng.random_range(-scale..scale));
            let (s, c) = sin_cos(Lanes(x));
            for (l, v) in x.iter().enumerate() {
                let (ls, lc) = v.sin_cos();
                worst = worst
                    .max(sin_cos_ulps(s.0[l], ls))
                    .max(sin_cos_ulps(c.0[l], lc));
            }
        }
        // Whole quadrants, where the reduction's rounding decides the quadrant.
        for k in -64..=64 {
            let x = f64::from(k) * std::f64::consts::FRAC_PI_2;
            let (s, c) = sin_cos(Lanes::<4>::splat(x));
            worst = worst
                .max(sin_cos_ulps(s.0[0], x.sin()))
                .max(sin_cos_ulps(c.0[0], x.cos()));
        }
        assert!(worst <= 1.0, "worst error {worst} ulps");
    }

    /// The register lanes (AVX2 in groups of up to four, AVX-512 in groups of five to eight,
    /// where the CPU has them) and the array lanes give the same bits: plain, deflated and damped
    /// Newton from random starts near random roots of a perturbed chain.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_register_lanes_give_the_bits_of_the_array_lanes() {
        if !crate::fastmath::has_avx2_fma() {
            return;
        }
        let chain = perturbed("ur10e", [-0.001, 0.002, 0.001], [0.002, -0.003, 0.001]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut compared = 0;
        for trial in 0..400 {
            let q: Joints = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let target = chain.flange(&q);
            let n = 1 + trial % 8;
            let spread = if trial % 2 == 0 { 0.3 } else { 0.02 };
            let starts: Vec<Joints> = (0..n)
                .map(|_| q.map(|v| v + rng.random_range(-spread..spread)))
                .collect();
            // Plain, deflated and damped Newton in turn.
            let mode = trial % 3;
            let known: Vec<Joints> = if mode == 1 { vec![q] } else { vec![] };
            let mut registers = vec![None; n];
            let mut arrays = vec![None; n];
            match mode {
                0 => {
                    iterate::<MAX_NEWTON_STEPS, false>(
                        &chain,
                        &target,
                        &starts,
                        &[],
                        &mut registers,
                    );
                    iterate_generic::<Lanes<8>, 8, MAX_NEWTON_STEPS, false>(
                        &chain,
                        &target,
                        &starts,
                        &[],
                        &mut arrays,
                    );
                }
                1 => {
                    deflated_group(&chain, &target, &starts, &known, &mut registers);
                    iterate_generic::<Lanes<8>, 8, FALLBACK_NEWTON_STEPS, false>(
                        &chain,
                        &target,
                        &starts,
                        &known,
                        &mut arrays,
                    );
                }
                _ => {
                    damped_group(&chain, &target, &starts, &mut registers);
                    iterate_generic::<Lanes<8>, 8, FALLBACK_NEWTON_STEPS, true>(
                        &chain,
                        &target,
                        &starts,
                        &[],
                        &mut arrays,
                    );
                }
            }
            for (a, b) in registers.iter().zip(&arrays) {
                let bits = |r: &Option<Root>| {
                    r.map(|r| {
                        (
                            r.q.map(f64::to_bits),
                            [r.factors.0, r.factors.1, r.factors.2].map(f64::to_bits),
                        )
                    })
                };
                assert_eq!(bits(a), bits(b), "trial {trial}");
                compared += usize::from(a.is_some());
            }
        }
        assert!(compared > 300, "only {compared} roots compared");
    }

    /// A perturbed UR5e chain: lane Newton from random starts near random roots finds what the
    /// scalar iteration finds, lane by lane, in groups of one to eight.
    #[test]
    fn a_group_of_lanes_converges_where_the_scalar_iteration_does() {
        let chain = perturbed("ur5e", [0.002, -0.001, 0.0015], [0.003, 0.002, -0.004]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut converged = 0;
        for trial in 0..500 {
            let q: Joints = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let target = chain.flange(&q);
            let n = 1 + trial % 8;
            let starts: Vec<Joints> = (0..n)
                .map(|_| q.map(|v| v + rng.random_range(-0.02..0.02)))
                .collect();
            let mut lanes = vec![None; n];
            newton_group(&chain, &target, &starts, &mut lanes);
            for (start, lane) in starts.iter().zip(&lanes) {
                let scalar = crate::calibrated::refine::newton(&chain, &target, *start);
                assert_eq!(
                    lane.is_some(),
                    scalar.is_some(),
                    "trial {trial} from {start:?}"
                );
                if let (Some(a), Some(b)) = (lane, scalar) {
                    assert!(crate::angles::same_configuration(&a.q, &b.q, 1e-9));
                    // A lane may take its factors from the frames before a final step of up
                    // to FINAL_STEP.
                    assert!((a.factors.0 - b.factors.0).abs() < 10.0 * FINAL_STEP);
                    assert!((a.factors.1 - b.factors.1).abs() < 10.0 * FINAL_STEP);
                    let back = chain.flange(&a.q);
                    assert!((back.position - target.position).norm() <= REFINE_TOLERANCE);
                    converged += 1;
                }
            }
        }
        assert!(converged > 1000, "only {converged} lanes converged");
    }

    /// The fall-backs' damped Newton in lanes finds what the scalar damped iteration finds, lane
    /// by lane: from starts near roots, near the elbow's fold (q3 about 0), where the steps are
    /// damped and converge slowly, and beyond the fold's reach, where they stall.
    #[test]
    fn damped_lanes_converge_where_the_scalar_damped_iteration_does() {
        let chain = perturbed("ur5e", [0.002, -0.001, 0.0015], [0.003, 0.002, -0.004]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let (mut converged, mut gave_up) = (0, 0);
        for trial in 0..300 {
            let mut q: Joints = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            if trial % 2 == 0 {
                q[2] = rng.random_range(-0.02..0.02);
            }
            let mut target = chain.flange(&q);
            if trial % 4 == 0 {
                // Stretched out and 5 mm further: out of reach, where the steps stall.
                target.position *= 1.0 + 0.005 / target.position.norm();
            }
            let n = 1 + trial % 8;
            let starts: Vec<Joints> = (0..n)
                .map(|_| q.map(|v| v + rng.random_range(-0.2..0.2)))
                .collect();
            let mut lanes = vec![None; n];
            damped_group(&chain, &target, &starts, &mut lanes);
            for (start, lane) in starts.iter().zip(&lanes) {
                let scalar = crate::calibrated::refine::newton_steps(
                    &chain,
                    &target,
                    *start,
                    FALLBACK_NEWTON_STEPS,
                );
                assert_eq!(
                    lane.is_some(),
                    scalar.is_some(),
                    "trial {trial} from {start:?}"
                );
                match (lane, scalar) {
                    (Some(a), Some(b)) => {
                        // Next to the fold a residual of 1e-13 leaves the angles up to about
                        // 1e-8 from the root (docs/calibrated-arms.md, step 8).
                        assert!(crate::angles::same_configuration(&a.q, &b.q, 1e-7));
                        let back = chain.flange(&a.q);
                        assert!((back.position - target.position).norm() <= REFINE_TOLERANCE);
                        converged += 1;
                    }
                    _ => gave_up += 1,
                }
            }
        }
        assert!(converged > 300, "only {converged} lanes converged");
        assert!(gave_up > 50, "only {gave_up} lanes gave up");
    }
}
