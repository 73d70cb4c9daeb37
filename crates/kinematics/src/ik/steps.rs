//! The analytic steps of spec section 3, one per function, shared by the eight-slot solver and
//! by Algorithm 2's state machine so that both compute bit-identical angles.

use crate::fk::FlangeFrame;
use crate::model::DhParameters;
use crate::settings::ValidityThresholds;

/// Sign of a `+-` branch of eq 14 (q1), eq 16 (q5) or eq 24 (q3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Sign {
    /// The `+` branch (tried first).
    Plus,
    /// The `-` branch.
    Minus,
}

impl Sign {
    /// Both signs in the spec's order, `+` first.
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

/// Step 1 (eq 14-15): both q1 candidates, or `None` when `B^2 + A^2 - d4^2 < 0` (unreachable).
pub(crate) fn shoulder_angles(
    dh: &DhParameters,
    target: &FlangeFrame,
    thresholds: &ValidityThresholds,
) -> Option<[f64; 2]> {
    let r = &target.rotation;
    let p = &target.position;
    let a = p.y - dh.d6 * r[(1, 2)];
    let b = p.x - dh.d6 * r[(0, 2)];
    let discriminant = b * b + a * a - dh.d4 * dh.d4;
    let root = if discriminant >= 0.0 {
        discriminant.sqrt()
    } else if discriminant >= -thresholds.shoulder_reach_slack_m2 {
        0.0
    } else {
        return None;
    };
    let base = b.atan2(-a);
    let half = root.atan2(dh.d4);
    Some([half + base, -half + base])
}

/// Step 2 (eq 16-18): what q5 and q6 need for one q1.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WristTerms {
    pub s1: f64,
    pub c1: f64,
    /// `D = c1 r22 - s1 r12 = s5 s6`.
    pub d: f64,
    /// `E = s1 r11 - c1 r21 = s5 c6`.
    pub e: f64,
    /// `|s5| = sqrt(E^2 + D^2)`.
    pub s5_abs: f64,
    /// `c5 = s1 r13 - c1 r23`.
    pub c5: f64,
    /// The `+` candidate of q5, in `[0, pi]`; the `-` candidate is its negative.
    pub q5_plus: f64,
}

impl WristTerms {
    pub fn q5(&self, sign: Sign) -> f64 {
        sign.factor() * self.q5_plus
    }

    /// Both q5 candidates are wrist-singular together: they differ only in sign.
    pub fn is_singular(&self, thresholds: &ValidityThresholds) -> bool {
        self.s5_abs <= thresholds.wrist_sin
    }
}

pub(crate) fn wrist_terms(target: &FlangeFrame, q1: f64) -> WristTerms {
    let r = &target.rotation;
    let (s1, c1) = q1.sin_cos();
    let d = c1 * r[(1, 1)] - s1 * r[(0, 1)];
    let e = s1 * r[(0, 0)] - c1 * r[(1, 0)];
    let s5_abs = e.hypot(d);
    let c5 = s1 * r[(0, 2)] - c1 * r[(1, 2)];
    WristTerms {
        s1,
        c1,
        d,
        e,
        s5_abs,
        c5,
        q5_plus: s5_abs.atan2(c5),
    }
}

/// Step 3 (eq 18-20): q6 and q234 for one q5 branch (requires a non-singular wrist).
///
/// q234 comes from eq 20, `atan2(r31 F - s6 C, F C + s6 r31)` with `F = c5 c6`, which uses the
/// computed q6 and so keeps the rounding of q4 and q6 consistent next to the wrist singularity
/// (it is what keeps the orientation error at 1e-13 rad there). Eq 20 divides, in effect, by
/// `F^2 + s6^2 = 1 - s5^2 c6^2`, which vanishes at `c5 = 0, s6 = 0` (UR's common
/// `q5 = -pi/2, q6 = 0` pose, not a singularity of the arm). Where that factor is below 1/2 the
/// approach vector is used instead, `-s234 s5 = r33`, `-c234 s5 = c1 r13 + s1 r23`: there
/// `|s5| > 0.7`, so it is well conditioned. Both are exact wherever they are used.
pub(crate) fn wrist_angles(target: &FlangeFrame, wrist: &WristTerms, q5_sign: Sign) -> (f64, f64) {
    let r = &target.rotation;
    let sigma = q5_sign.factor();
    let q6 = (sigma * wrist.d).atan2(sigma * wrist.e);
    let (s6, c6) = q6.sin_cos();
    let f = wrist.c5 * c6;
    let q234 = if f * f + s6 * s6 >= 0.5 {
        let c = wrist.c1 * r[(0, 0)] + wrist.s1 * r[(1, 0)];
        let r31 = r[(2, 0)];
        (r31 * f - s6 * c).atan2(f * c + s6 * r31)
    } else {
        let approach = wrist.c1 * r[(0, 2)] + wrist.s1 * r[(1, 2)];
        (-sigma * r[(2, 2)]).atan2(-sigma * approach)
    };
    (q6, q234)
}

/// Step 4 (eq 21-25): the planar two-link problem of joints 2 and 3 for one (q1, q5) pair.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ElbowTerms {
    /// `KC = c23 a3 + c2 a2`.
    pub kc: f64,
    /// `KS = s23 a3 + s2 a2`.
    pub ks: f64,
    pub c3: f64,
    /// `|s3|`, 0 when out of reach.
    pub s3_abs: f64,
    pub outcome: ElbowOutcome,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ElbowOutcome {
    Regular,
    Singular,
    OutOfReach,
}

pub(crate) fn elbow_terms(
    dh: &DhParameters,
    target: &FlangeFrame,
    wrist: &WristTerms,
    q5_sign: Sign,
    q234: f64,
    thresholds: &ValidityThresholds,
) -> ElbowTerms {
    let p = &target.position;
    let (s234, c234) = q234.sin_cos();
    let s5 = q5_sign.factor() * wrist.s5_abs;
    let kc = wrist.c1 * p.x + wrist.s1 * p.y - s234 * dh.d5 + c234 * s5 * dh.d6;
    let ks = p.z - dh.d1 + c234 * dh.d5 + s234 * s5 * dh.d6;
    // 1 - c3 and 1 + c3 in factored form, ((a2 + a3)^2 - r^2) / (2 a2 a3) and
    // (r^2 - (a2 - a3)^2) / (2 a2 a3): next to the stretched or folded arm these are differences
    // of nearly equal lengths, and taking them as `|a2 +- a3| -+ r` keeps the digits that
    // `(r^2 - a2^2 - a3^2) / (2 a2 a3)` would cancel away (it resolves |s3| only to ~1e-7 when
    // the arm is folded).
    let r = ks.hypot(kc);
    let two_a2a3 = 2.0 * dh.a2 * dh.a3;
    let reach = (dh.a2 + dh.a3).abs();
    let fold = (dh.a2 - dh.a3).abs();
    let one_minus_c3 = (reach - r) * (reach + r) / two_a2a3;
    let one_plus_c3 = (r - fold) * (r + fold) / two_a2a3;
    let c3 = if one_minus_c3 <= one_plus_c3 {
        1.0 - one_minus_c3
    } else {
        one_plus_c3 - 1.0
    };
    let s3_squared = one_minus_c3 * one_plus_c3;
    let (c3, s3_abs, outcome) = if s3_squared < -thresholds.elbow_reach_slack {
        (c3, 0.0, ElbowOutcome::OutOfReach)
    } else if s3_squared <= 0.0 {
        (c3.signum(), 0.0, ElbowOutcome::Singular)
    } else {
        let s3 = s3_squared.sqrt();
        let outcome = if s3 <= thresholds.elbow_sin {
            ElbowOutcome::Singular
        } else {
            ElbowOutcome::Regular
        };
        (c3, s3, outcome)
    };
    ElbowTerms {
        kc,
        ks,
        c3,
        s3_abs,
        outcome,
    }
}

impl ElbowTerms {
    pub fn q3(&self, sign: Sign) -> f64 {
        (sign.factor() * self.s3_abs).atan2(self.c3)
    }
}

/// Step 5 (eq 26-30): q2, q4 and the shoulder term `d5 s234 + a2 c2 + a3 c23` for one q3 branch.
pub(crate) fn arm_angles(
    dh: &DhParameters,
    elbow: &ElbowTerms,
    q3_sign: Sign,
    q234: f64,
) -> (f64, f64, f64, f64) {
    let q3 = elbow.q3(q3_sign);
    let s3 = q3_sign.factor() * elbow.s3_abs;
    let q2 = elbow.ks.atan2(elbow.kc) - (s3 * dh.a3).atan2(elbow.c3 * dh.a3 + dh.a2);
    let q4 = q234 - q2 - q3;
    let shoulder_term = dh.d5 * q234.sin() + dh.a2 * q2.cos() + dh.a3 * (q2 + q3).cos();
    (q2, q3, q4, shoulder_term)
}
