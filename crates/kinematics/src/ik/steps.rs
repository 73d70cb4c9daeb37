//! The analytic steps of docs/kinematics.md, section 3, one per function, shared by the
//! eight-slot solver, the batched solver and Algorithm 2's state machine so that all three
//! compute bit-identical angles.
//!
//! The steps carry sines and cosines, not angles: `(s1, c1)` comes from the two atan2 arguments of
//! eq 14 by the angle-sum formula, `(s6, c6)` and `(s234, c234)` are the atan2 arguments of eq 18
//! and eq 20 divided by their length, and q2's two atan2 of eq 28 become one (the angle
//! difference). No step calls `sin` or `cos`; the only transcendental function is
//! [`crate::fastmath::atan2`], evaluated once per output angle, 20 per pose. The q5 `-` branch
//! reuses the `+` branch: q5 changes sign, and q6 and q234 turn by pi.
//!
//! Every step is generic over [`Lane`] and free of branches on the data, so the same code solves
//! one pose on `f64` and many poses at once on [`crate::fastmath::Lanes`].

use std::f64::consts::{PI, TAU};

use crate::angles::AnglePolicy;
use crate::fastmath::Lane;
use crate::fk::FlangeFrame;
use crate::model::{JointLimits, RobotModel};
use crate::settings::SolverSettings;

/// Sign of a `+-` branch of eq 14 (q1), eq 16 (q5) or eq 24 (q3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Sign {
    /// The `+` branch (tried first).
    Plus,
    /// The `-` branch.
    Minus,
}

impl Sign {
    /// Both signs in the order of docs/kinematics.md, section 3, `+` first.
    pub const BOTH: [Sign; 2] = [Sign::Plus, Sign::Minus];

    /// `+1.0` or `-1.0`.
    pub fn factor(self) -> f64 {
        match self {
            Sign::Plus => 1.0,
            Sign::Minus => -1.0,
        }
    }

    /// 0 for `+`, 1 for `-`.
    pub fn index(self) -> usize {
        match self {
            Sign::Plus => 0,
            Sign::Minus => 1,
        }
    }

    /// The other branch.
    pub fn flipped(self) -> Sign {
        match self {
            Sign::Plus => Sign::Minus,
            Sign::Minus => Sign::Plus,
        }
    }

    /// `"+"` or `"-"`.
    pub fn symbol(self) -> &'static str {
        match self {
            Sign::Plus => "+",
            Sign::Minus => "-",
        }
    }
}

/// Everything of the model and the settings that the steps read, as plain numbers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Consts {
    pub d1: f64,
    pub a2: f64,
    pub a3: f64,
    pub d4: f64,
    pub d5: f64,
    pub d6: f64,
    /// `1 / (2 a2 a3)`.
    pub inv_two_a2a3: f64,
    /// `|a2 + a3|`, the stretched arm.
    pub reach: f64,
    /// `|a2 - a3|`, the folded arm.
    pub fold: f64,
    pub wrist_sin: f64,
    pub elbow_sin: f64,
    pub shoulder_m: f64,
    pub elbow_reach_slack: f64,
    pub shoulder_reach_slack_m2: f64,
    /// The paper policy's snap tolerance; `None` for continuous angles.
    pub snap: Option<f64>,
    pub lower: [f64; 6],
    pub upper: [f64; 6],
    /// Every joint's limits contain `[-pi, pi]`, so every canonical angle is inside them (or the
    /// model maps its joints and its limits are tested later).
    pub limits_cover_a_turn: bool,
}

impl Consts {
    pub fn new(model: &RobotModel, settings: &SolverSettings) -> Consts {
        let dh = model.dh();
        let th = &settings.thresholds;
        let limits: &JointLimits = model.limits();
        Consts {
            d1: dh.d1,
            a2: dh.a2,
            a3: dh.a3,
            d4: dh.d4,
            d5: dh.d5,
            d6: dh.d6,
            inv_two_a2a3: 1.0 / (2.0 * dh.a2 * dh.a3),
            reach: (dh.a2 + dh.a3).abs(),
            fold: (dh.a2 - dh.a3).abs(),
            wrist_sin: th.wrist_sin,
            elbow_sin: th.elbow_sin,
            shoulder_m: th.shoulder_m,
            elbow_reach_slack: th.elbow_reach_slack,
            shoulder_reach_slack_m2: th.shoulder_reach_slack_m2,
            snap: match settings.angles {
                AnglePolicy::Paper { snap_tolerance } => Some(snap_tolerance),
                AnglePolicy::Continuous => None,
            },
            lower: limits.lower,
            upper: limits.upper,
            // A mapped model's limits are tested after its angles are mapped
            // (`kernel::map_to_controller_angles`), a calibrated one's after refinement, so the
            // kernel's test on the seeds' DH angles is skipped.
            limits_cover_a_turn: model.mapped_joints().is_some()
                || model.calibration().is_some()
                || (0..6).all(|j| limits.lower[j] <= -PI && limits.upper[j] >= PI),
        }
    }
}

/// A flange pose, one per lane: rotation `r[row][col]` and position.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Target<V> {
    pub r: [[V; 3]; 3],
    pub p: [V; 3],
}

impl Target<f64> {
    pub fn of(frame: &FlangeFrame) -> Target<f64> {
        let m = &frame.rotation;
        Target {
            r: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
            p: [frame.position.x, frame.position.y, frame.position.z],
        }
    }
}

/// `(y, x) / |(y, x)|`, the sine and cosine of `atan2(y, x)`; `(0, +-1)` for a zero vector, with
/// the signs `f64::atan2` gives it.
#[inline(always)]
fn direction<V: Lane>(y: V, x: V) -> (V, V) {
    let h = (x * x + y * y).sqrt();
    let zero = V::splat(0.0);
    let degenerate = h.eq(zero);
    let inv = V::splat(1.0) / V::select(degenerate, V::splat(1.0), h);
    let s = V::select(degenerate, zero.copysign(y), y * inv);
    let c = V::select(degenerate, V::splat(1.0).copysign(x), x * inv);
    (s, c)
}

/// Step 1 (eq 14-15): what both q1 candidates need. `q1 = phi +- theta` with
/// `phi = atan2(B, -A)` and `theta = atan2(sqrt(B^2 + A^2 - d4^2), d4)`.
#[derive(Clone, Copy)]
pub(crate) struct ShoulderTerms<V: Lane> {
    /// `B^2 + A^2 - d4^2 >= -slack`: q1 has real solutions.
    pub reachable: V::Mask,
    s_phi: V,
    c_phi: V,
    s_theta: V,
    c_theta: V,
}

#[inline(always)]
pub(crate) fn shoulder_terms<V: Lane>(k: &Consts, t: &Target<V>) -> ShoulderTerms<V> {
    let a = t.p[1] - V::splat(k.d6) * t.r[1][2];
    let b = t.p[0] - V::splat(k.d6) * t.r[0][2];
    let d4 = V::splat(k.d4);
    let discriminant = b * b + a * a - d4 * d4;
    let zero = V::splat(0.0);
    let reachable = discriminant.ge(V::splat(-k.shoulder_reach_slack_m2));
    let root = V::select(discriminant.ge(zero), discriminant, zero).sqrt();
    let (s_phi, c_phi) = direction(b, -a);
    let (s_theta, c_theta) = direction(root, d4);
    ShoulderTerms {
        reachable,
        s_phi,
        c_phi,
        s_theta,
        c_theta,
    }
}

impl<V: Lane> ShoulderTerms<V> {
    /// `(s1, c1)` of the q1 root of sign `sign` (`+-1` per lane); q1 itself is `atan2(s1, c1)`.
    #[inline(always)]
    pub fn root(&self, sign: V) -> (V, V) {
        let s1 = self.s_phi * self.c_theta + sign * (self.c_phi * self.s_theta);
        let c1 = self.c_phi * self.c_theta - sign * (self.s_phi * self.s_theta);
        (s1, c1)
    }
}

/// Step 2 (eq 16-18): what q5 and q6 need for one q1.
#[derive(Clone, Copy)]
pub(crate) struct WristTerms<V: Lane> {
    pub s1: V,
    pub c1: V,
    /// `D = c1 r22 - s1 r12 = s5 s6`.
    pub d: V,
    /// `E = s1 r11 - c1 r21 = s5 c6`.
    pub e: V,
    /// `|s5| = sqrt(E^2 + D^2)`.
    pub s5_abs: V,
    /// `c5 = s1 r13 - c1 r23`.
    pub c5: V,
    /// Both q5 candidates are wrist-singular together: they differ only in sign.
    pub singular: V::Mask,
}

#[inline(always)]
pub(crate) fn wrist_terms<V: Lane>(k: &Consts, t: &Target<V>, s1: V, c1: V) -> WristTerms<V> {
    let r = &t.r;
    let d = c1 * r[1][1] - s1 * r[0][1];
    let e = s1 * r[0][0] - c1 * r[1][0];
    let s5_abs = (e * e + d * d).sqrt();
    let c5 = s1 * r[0][2] - c1 * r[1][2];
    WristTerms {
        s1,
        c1,
        d,
        e,
        s5_abs,
        c5,
        singular: s5_abs.le(V::splat(k.wrist_sin)),
    }
}

impl<V: Lane> WristTerms<V> {
    /// The atan2 arguments of the `+` candidate of q5, in `[0, pi]`; the `-` candidate is its
    /// negative.
    #[inline(always)]
    pub fn q5_args(&self) -> (V, V) {
        (self.s5_abs, self.c5)
    }
}

/// Step 3 (eq 18-20) for the q5 `+` branch: q6 and q234 as atan2 arguments and as unit vectors.
///
/// q234 comes from eq 20, `atan2(r31 F - s6 C, F C + s6 r31)` with `F = c5 c6`, which uses q6
/// and so keeps the rounding of q4 and q6 consistent next to the wrist singularity (it is what
/// keeps the orientation error at 1e-13 rad there). Eq 20 divides, in effect, by
/// `F^2 + s6^2 = 1 - s5^2 c6^2`, which vanishes at `c5 = 0, s6 = 0` (UR's common
/// `q5 = -pi/2, q6 = 0` pose, not a singularity of the arm). Where that factor is below 1/2 the
/// approach vector is used instead, `-s234 s5 = r33`, `-c234 s5 = c1 r13 + s1 r23`: there
/// `|s5| > 0.7`, so it is well conditioned. Both are exact wherever they are used.
///
/// For the q5 `-` branch, `(s6, c6)` and `(s234, c234)` change sign: q6 and q234 turn by pi
/// ([`turn_by_pi`]). Valid only where the wrist is not singular.
#[derive(Clone, Copy)]
pub(crate) struct WristAngles<V> {
    /// `(s234, c234)` of the `+` branch.
    pub q234_direction: (V, V),
    pub q6_args: (V, V),
    pub q234_args: (V, V),
}

#[inline(always)]
pub(crate) fn wrist_angles<V: Lane>(t: &Target<V>, w: &WristTerms<V>) -> WristAngles<V> {
    let r = &t.r;
    let inv = V::splat(1.0) / w.s5_abs;
    let s6 = w.d * inv;
    let c6 = w.e * inv;
    let f = w.c5 * c6;
    let use_eq20 = (f * f + s6 * s6).ge(V::splat(0.5));
    let c = w.c1 * r[0][0] + w.s1 * r[1][0];
    let r31 = r[2][0];
    let approach = w.c1 * r[0][2] + w.s1 * r[1][2];
    let y = V::select(use_eq20, r31 * f - s6 * c, -r[2][2]);
    let x = V::select(use_eq20, f * c + s6 * r31, -approach);
    WristAngles {
        q234_direction: direction(y, x),
        q6_args: (w.d, w.e),
        q234_args: (y, x),
    }
}

/// `q + pi` reduced into `(-pi, pi]`, for `q` in `[-pi, pi]`.
#[inline(always)]
pub(crate) fn turn_by_pi<V: Lane>(q: V) -> V {
    V::select(q.gt(V::splat(0.0)), q - V::splat(PI), q + V::splat(PI))
}

/// An angle of the q5 `+` branch carried to the q5 branch of sign `sign` (`+-1` per lane): q6
/// and q234 turn by pi.
#[inline(always)]
pub(crate) fn for_wrist_sign<V: Lane>(q_plus: V, sign: V) -> V {
    V::select(sign.lt(V::splat(0.0)), turn_by_pi(q_plus), q_plus)
}

/// `(s234, c234)` of the q5 branch of sign `sign` (`+-1` per lane), from the `+` branch's.
#[inline(always)]
pub(crate) fn q234_direction<V: Lane>((s234, c234): (V, V), sign: V) -> (V, V) {
    (sign * s234, sign * c234)
}

/// Step 4 (eq 21-25): the planar two-link problem of joints 2 and 3 for one (q1, q5) pair.
#[derive(Clone, Copy)]
pub(crate) struct ElbowTerms<V: Lane> {
    /// `KC = c23 a3 + c2 a2`.
    pub kc: V,
    /// `KS = s23 a3 + s2 a2`.
    pub ks: V,
    pub c3: V,
    /// `|s3|`, 0 when exactly singular.
    pub s3_abs: V,
    /// `c3^2 > 1` beyond the slack: both q3 candidates out of reach.
    pub out_of_reach: V::Mask,
    /// `|s3|` at or below the threshold (and not out of reach): both q3 candidates singular.
    pub singular: V::Mask,
    /// The shoulder term `d5 s234 + a2 c2 + a3 c23 = c1 px + s1 py + c234 s5 d6` (m), the same
    /// for both q3 (and both q5) branches of one q1.
    pub shoulder_term: V,
}

/// Step 4 for the q1 root `(s1, c1)` with `|s5|` (from [`WristTerms`]), the q5 sign `q5_sign`
/// (`+-1` per lane) and that branch's `(s234, c234)` ([`q234_direction`]).
#[inline(always)]
pub(crate) fn elbow_terms<V: Lane>(
    k: &Consts,
    t: &Target<V>,
    (s1, c1, s5_abs): (V, V, V),
    q5_sign: V,
    (s234, c234): (V, V),
) -> ElbowTerms<V> {
    let p = &t.p;
    let s5 = q5_sign * s5_abs;
    let d5 = V::splat(k.d5);
    let d6 = V::splat(k.d6);
    let shoulder_term = c1 * p[0] + s1 * p[1] + c234 * s5 * d6;
    let kc = shoulder_term - s234 * d5;
    let ks = p[2] - V::splat(k.d1) + c234 * d5 + s234 * s5 * d6;
    // 1 - c3 and 1 + c3 in factored form, ((a2 + a3)^2 - r^2) / (2 a2 a3) and
    // (r^2 - (a2 - a3)^2) / (2 a2 a3): next to the stretched or folded arm these are differences
    // of nearly equal lengths, and taking them as `|a2 +- a3| -+ r` keeps the digits that
    // `(r^2 - a2^2 - a3^2) / (2 a2 a3)` would cancel away (it resolves |s3| only to ~1e-7 when
    // the arm is folded).
    let r = (ks * ks + kc * kc).sqrt();
    let inv = V::splat(k.inv_two_a2a3);
    let reach = V::splat(k.reach);
    let fold = V::splat(k.fold);
    let one = V::splat(1.0);
    let one_minus_c3 = (reach - r) * (reach + r) * inv;
    let one_plus_c3 = (r - fold) * (r + fold) * inv;
    let c3 = V::select(
        one_minus_c3.le(one_plus_c3),
        one - one_minus_c3,
        one_plus_c3 - one,
    );
    let s3_squared = one_minus_c3 * one_plus_c3;
    let zero = V::splat(0.0);
    let regular = s3_squared.gt(zero);
    let s3_abs = V::select(regular, s3_squared, zero).sqrt();
    let out_of_reach = s3_squared.lt(V::splat(-k.elbow_reach_slack));
    ElbowTerms {
        kc,
        ks,
        c3: V::select(regular, c3, one.copysign(c3)),
        s3_abs,
        out_of_reach,
        singular: !out_of_reach & (!regular | s3_abs.le(V::splat(k.elbow_sin))),
        shoulder_term,
    }
}

impl<V: Lane> ElbowTerms<V> {
    /// The atan2 arguments of the `+` candidate of q3; the `-` candidate is its negative.
    #[inline(always)]
    pub fn q3_args(&self) -> (V, V) {
        (self.s3_abs, self.c3)
    }

    /// The planar terms q2 needs, `(KC, KS, c3, |s3|)`, for [`q2_args`].
    #[inline(always)]
    pub fn planar(&self) -> (V, V, V, V) {
        (self.kc, self.ks, self.c3, self.s3_abs)
    }
}

/// Step 5 (eq 26-28): the atan2 arguments of q2 for the q3 branch of sign `sign` (`+-1` per
/// lane), `q2 = atan2(KS, KC) - atan2(s3 a3, c3 a3 + a2)` as one angle difference.
#[inline(always)]
pub(crate) fn q2_args<V: Lane>(k: &Consts, (kc, ks, c3, s3_abs): (V, V, V, V), sign: V) -> (V, V) {
    let s3 = sign * s3_abs;
    let u = c3 * V::splat(k.a3) + V::splat(k.a2);
    let v = s3 * V::splat(k.a3);
    (ks * u - kc * v, kc * u + ks * v)
}

/// `sign * q` (`+-1` per lane), for the q5 and q3 candidates.
#[inline(always)]
pub(crate) fn signed<V: Lane>(q: V, sign: V) -> V {
    sign * q
}

/// The six raw angles of one slot from the atan2 results of its branches (`q5`, `q6`, `q234`
/// and `q3` of the `+` branches), with `sign5` and `sign3` (`+-1` per lane), each in `[-pi, pi]`.
#[inline(always)]
pub(crate) fn slot_angles<V: Lane>(
    [q1, q5, q6, q234, q3, q2]: [V; 6],
    sign5: V,
    sign3: V,
) -> [V; 6] {
    let q234 = for_wrist_sign(q234, sign5);
    let q3 = signed(q3, sign3);
    [
        q1,
        q2,
        q3,
        q4(q234, q2, q3),
        signed(q5, sign5),
        for_wrist_sign(q6, sign5),
    ]
}

/// An angle in `[-3 pi, 3 pi]` reduced into `(-pi, pi]`.
#[inline(always)]
pub(crate) fn reduce<V: Lane>(q: V) -> V {
    let step = |q: V| {
        V::select(
            q.gt(V::splat(PI)),
            q - V::splat(TAU),
            V::select(q.le(V::splat(-PI)), q + V::splat(TAU), q),
        )
    };
    step(step(q))
}

/// Step 5 (eq 29): `q4 = q234 - q2 - q3`, in `(-pi, pi]`.
#[inline(always)]
pub(crate) fn q4<V: Lane>(q234: V, q2: V, q3: V) -> V {
    reduce(q234 - q2 - q3)
}

/// [`AnglePolicy::canonical`] for an angle in `[-pi, pi]`, lane by lane (bit-identical to it).
#[inline(always)]
pub(crate) fn canonical<V: Lane>(k: &Consts, q: V) -> V {
    let pi = V::splat(PI);
    let wrapped = V::select(q.eq(-pi), pi, q);
    match k.snap {
        None => wrapped,
        Some(tol) => {
            let tol = V::splat(tol);
            let m = wrapped.abs();
            V::select(
                m.le(tol),
                V::splat(0.0),
                V::select((pi - m).le(tol), pi, wrapped),
            )
        }
    }
}
