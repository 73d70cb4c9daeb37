//! Branch-free arithmetic for the IK kernels: an accurate [`atan2`] of urkin's own and a small
//! lane abstraction, so that one piece of code runs on one value (`f64`) or on `W` values at once
//! (`Lanes`, crate-internal), which LLVM turns into SIMD instructions on stable Rust.
//!
//! Every lane operation is a correctly rounded IEEE operation (add, subtract, multiply, divide,
//! square root, the fused multiply-add of `atan2`'s polynomial, compare, select, sign
//! manipulation), so a value computed on a lane of a `Lanes` is bit-identical to the same value
//! computed on an `f64`, on any CPU. That is what makes the batched IK
//! ([`crate::solve_flange_batch`]) give exactly the scalar solver's results. The multiply-adds are
//! written explicitly (`mul_add`, never contracted by the compiler); the solvers run them as
//! hardware FMA instructions where the CPU has them (chosen at run time on x86-64) and otherwise
//! through libm's `fma`, which gives the same bits more slowly where it is exactly rounded, as
//! IEEE 754 requires and glibc and musl provide (some older Windows C runtimes do not).

// Every lane operation is `out[i] = f(a[i], b[i])` over fixed-size arrays: indexing by lane
// number reads as the per-lane arithmetic it is, and LLVM vectorises it.
#![allow(clippy::needless_range_loop)]

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx;
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// `tan(pi/8) = sqrt(2) - 1`: below it `atan` is evaluated directly.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// `q(z)` in `atan(t) = t + t z q(z)`, `z = t^2`, `|t| <= tan(pi/8)`, lowest power first.
///
/// Coefficients of a minimax (Remez) fit of the relative error of `atan` on `[0, tan(pi/8)]`;
/// the tests bound the error of the whole [`atan2`] against `f64::atan2`.
const ATAN_Q: [f64; 10] = [
    -0.333_333_333_333_301_5,
    0.199_999_999_990_889_58,
    -0.142_857_141_952_616_62,
    0.111_111_066_536_030_98,
    -0.090_907_824_128_439_5,
    0.076_900_683_056_806_31,
    -0.066_411_212_316_280_62,
    0.056_925_391_671_597_776,
    -0.043_590_956_524_437_834,
    0.021_259_847_946_894_866,
];

/// `atan2(y, x)` without branches, as accurate as the IK needs; unlike `f64::atan2` (a call into
/// libm) it inlines and vectorises when many are evaluated together.
///
/// Its polynomial uses fused multiply-adds: in code compiled with FMA (as urkin's solvers are,
/// chosen at run time) they are single instructions; in code compiled for a target without FMA
/// (the default x86-64 target) each is a call to libm's `fma`, with the same result but slower.
///
/// The quadrant is reduced with `|x|`, `|y|` to an angle in `[0, pi/2]`, that angle to
/// `atan(t)` with `|t| <= tan(pi/8)` plus a multiple of `pi/4` (one division), and `atan(t)` is a
/// degree-21 odd polynomial. Error: at most 3 units in the last place of `f64::atan2`'s result
/// (tested on special values and on random inputs of every magnitude; `f64::atan2` itself is
/// within about 0.5 units of the exact value).
///
/// Special values follow IEEE 754 and `f64::atan2`: signed zeros (`atan2(+-0, -0) = +-pi`,
/// `atan2(+-0, +0) = +-0`), infinities (`atan2(inf, inf) = pi/4`, ...), and NaN in, NaN out. The
/// function is odd in `y` bit for bit: `atan2(-y, x) == -atan2(y, x)`.
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    atan2_lanes(y, x)
}

/// [`atan2`] on any [`Lane`] type, lane by lane.
#[inline(always)]
pub(crate) fn atan2_lanes<V: Lane>(y: V, x: V) -> V {
    let a = x.abs();
    let b = y.abs();
    let zero = V::splat(0.0);
    // `>=` and `b > 0` send atan2(inf, inf) to the middle range and atan2(0, 0) to the low one.
    let positive = b.gt(zero);
    let mid = b.ge(V::splat(TAN_PI_8) * a) & positive;
    // b > tan(3 pi/8) a, written so that it cannot overflow (and for a = 0 when tan(pi/8) b
    // underflows).
    let high = a.lt(V::splat(TAN_PI_8) * b) | (a.eq(zero) & positive);
    // (b - a) / (b + a) in the middle range, on values scaled by 1/4 (exactly) when they are so
    // large that b + a could overflow; `a == b` keeps infinities finite there.
    let scale = V::select(a.gt(V::splat(1e300)), V::splat(0.25), V::splat(1.0));
    let (a_mid, b_mid) = (a * scale, b * scale);
    let num = V::select(
        high,
        -a,
        V::select(mid, V::select(a.eq(b), zero, b_mid - a_mid), b),
    );
    let den = V::select(high, b, V::select(mid, b_mid + a_mid, a));
    // Only atan2(0, 0) reaches a zero denominator (with a zero numerator).
    let den = V::select(den.eq(zero), V::splat(1.0), den);
    let t = num / den;
    let z = t * t;
    let mut q = V::splat(ATAN_Q[9]);
    for c in ATAN_Q[..9].iter().rev() {
        q = q.mul_add(z, V::splat(*c));
    }
    let atan_t = t.mul_add(z * q, t);
    let offset = V::select(
        high,
        V::splat(FRAC_PI_2),
        V::select(mid, V::splat(FRAC_PI_4), zero),
    );
    let first_quadrant = offset + atan_t;
    let half_plane = V::select(
        x.sign_negative(),
        V::splat(PI) - first_quadrant,
        first_quadrant,
    );
    half_plane.copysign(y)
}

/// `pi/2` in three parts, the first two of 33 significant bits, so that `k` times either is exact
/// for `|k| < 2^20`: the reduction of [`sin_cos6`] loses no bits for `|x| <` [`REDUCTION_LIMIT`].
pub(crate) const HALF_PI_PARTS: [f64; 3] = [
    1.570_796_326_734_125_6,
    6.077_100_506_303_966e-11,
    2.022_266_248_795_950_6e-21,
];

/// `1.5 * 2^52`: a sum with it has no fraction bits, so `(y + SHIFT) - SHIFT` is `y` rounded to
/// the nearest integer (ties to even) for `|y| < 2^51`.
pub(crate) const ROUNDING_SHIFT: f64 = 6_755_399_441_055_744.0;

/// Largest `|x|` [`sin_cos6`] reduces itself; beyond (never for a joint angle) it calls libm.
pub(crate) const REDUCTION_LIMIT: f64 = 1e5;

/// `1 / n!` for the odd `n` from 3 to 17 with their signs: `sin r = r + r^3 P(r^2)` on
/// `|r| <= pi/4`, where the first omitted term is below 1e-19 of `r`.
const SIN_TAYLOR: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];

/// `1 / n!` for the even `n` from 4 to 18 with their signs: `cos r = 1 - r^2 / 2 + r^4 Q(r^2)`.
const COS_TAYLOR: [f64; 8] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
];

/// `p(z)` by Horner's rule, highest coefficient last.
#[inline(always)]
fn horner<V: Lane>(coefficients: &[f64; 8], z: V) -> V {
    let mut acc = V::splat(0.0);
    for c in coefficients.iter().rev() {
        acc = acc * z + V::splat(*c);
    }
    acc
}

/// `p(z)` by Horner's rule with fused multiply-adds, highest coefficient last.
#[inline(always)]
fn horner_fused<V: Lane>(coefficients: &[f64; 8], z: V) -> V {
    let mut acc = V::splat(0.0);
    for c in coefficients.iter().rev() {
        acc = acc.mul_add(z, V::splat(*c));
    }
    acc
}

/// [`sin_cos_terms`] with fused multiply-adds: fewer operations, and results that may differ
/// from it in the last bit.
#[inline(always)]
pub(crate) fn sin_cos_terms_fused<V: Lane>(r: V) -> (V, V) {
    let z = r * r;
    let s = (r * z).mul_add(horner_fused(&SIN_TAYLOR, z), r);
    let c = (z * z).mul_add(
        horner_fused(&COS_TAYLOR, z),
        V::splat(-0.5).mul_add(z, V::splat(1.0)),
    );
    (s, c)
}

/// `(sin r, cos r)` of a reduced angle `|r| <= pi/4` by the Taylor polynomials.
#[inline(always)]
pub(crate) fn sin_cos_terms<V: Lane>(r: V) -> (V, V) {
    let z = r * r;
    let s = r + r * z * horner(&SIN_TAYLOR, z);
    let c = V::splat(1.0) - V::splat(0.5) * z + z * z * horner(&COS_TAYLOR, z);
    (s, c)
}

/// `(sin x, cos x)` of six angles, within 1 unit in the last place of libm's (tested), without
/// a call per angle: the chain's forward kinematics evaluates six of them per product and libm's
/// `sincos` was most of its cost. Plain multiplies and adds (no fused ones), so the bits are the
/// same on every CPU. Non-finite or huge angles (`|x| >= 1e5`) go to libm.
#[inline]
pub(crate) fn sin_cos6(x: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
    if !x.iter().all(|v| v.abs() < REDUCTION_LIMIT) {
        let pairs = x.map(f64::sin_cos);
        return (pairs.map(|p| p.0), pairs.map(|p| p.1));
    }
    let mut sines = [0.0; 6];
    let mut cosines = [0.0; 6];
    for j in 0..6 {
        // Rounded to the nearest integer by adding and removing 1.5 * 2^52 (`round` is a libm
        // call on the baseline x86-64 target).
        let k = (x[j] * std::f64::consts::FRAC_2_PI + ROUNDING_SHIFT) - ROUNDING_SHIFT;
        let r = ((x[j] - k * HALF_PI_PARTS[0]) - k * HALF_PI_PARTS[1]) - k * HALF_PI_PARTS[2];
        let (s, c) = sin_cos_terms(r);
        // The quadrant: sin and cos of x are (s, c), (c, -s), (-s, -c), (-c, s).
        let quadrant = (k as i64) & 3;
        let (swap, negate_sin, negate_cos) = (
            quadrant & 1 == 1,
            quadrant >= 2,
            quadrant == 1 || quadrant == 2,
        );
        let (sin, cos) = if swap { (c, s) } else { (s, c) };
        sines[j] = if negate_sin { -sin } else { sin };
        cosines[j] = if negate_cos { -cos } else { cos };
    }
    (sines, cosines)
}

/// Whether the CPU runs the `"avx2,fma"` kernels: the precondition of every call into a function
/// compiled with `#[target_feature(enable = "avx2,fma")]`.
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Whether the CPU runs the `"avx512f,fma"` kernels: the precondition of every call into a
/// function compiled with `#[target_feature(enable = "avx512f,fma")]`.
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx512_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("fma")
}

/// A number or a fixed group of numbers that every kernel operation applies to lane by lane.
pub(crate) trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// One boolean per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// `self * a + b` rounded once (a fused multiply-add).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `self` with the sign bit of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn eq(self, other: Self) -> Self::Mask;
    /// Whether the sign bit is set (also for -0 and NaN with the bit set).
    fn sign_negative(self) -> Self::Mask;
    /// `if mask { a } else { b }`, lane by lane.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// `value` on every lane.
    fn mask_splat(value: bool) -> Self::Mask;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn sign_negative(self) -> bool {
        self.is_sign_negative()
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn mask_splat(value: bool) -> bool {
        value
    }
}

/// `W` lanes that can be loaded from and stored to an array: [`Lanes<W>`], and on x86-64 the
/// register forms [`avx::F64x4`] and [`avx512::F64x8`], which give the same bits.
pub(crate) trait LaneArray<const W: usize>: Lane {
    /// The lanes `values`.
    fn from_array(values: [f64; W]) -> Self;
    /// The lanes as an array.
    fn to_array(self) -> [f64; W];
    /// Bit `l` set where lane `l` of `mask` is.
    fn mask_bits(mask: Self::Mask) -> u32;
    /// Lane `l` set where bit `l` of `bits` is.
    fn mask_from_bits(bits: u32) -> Self::Mask;
}

impl<const W: usize> LaneArray<W> for Lanes<W> {
    #[inline(always)]
    fn from_array(values: [f64; W]) -> Self {
        Lanes(values)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; W] {
        self.0
    }
    #[inline(always)]
    fn mask_bits(mask: LaneMask<W>) -> u32 {
        (0..W).fold(0, |bits, l| bits | u32::from(mask.get(l)) << l)
    }
    #[inline(always)]
    fn mask_from_bits(bits: u32) -> LaneMask<W> {
        LaneMask::from_fn(|l| bits >> l & 1 == 1)
    }
}

/// `W` numbers processed together; every operation applies lane by lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lanes<const W: usize>(pub [f64; W]);

impl<const W: usize> Lanes<W> {
    /// Every lane repeated `N / W` times: lane `i` of the result is lane `i * W / N` of `self`.
    #[inline(always)]
    pub fn widen<const N: usize>(self) -> Lanes<N> {
        let mut out = [0.0; N];
        for (i, v) in out.iter_mut().enumerate() {
            *v = self.0[i * W / N];
        }
        Lanes(out)
    }
}

macro_rules! lanes_binary {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const W: usize> $trait for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                let mut out = self.0;
                for i in 0..W {
                    out[i] $op other.0[i];
                }
                Lanes(out)
            }
        }
    };
}
lanes_binary!(Add, add, +=);
lanes_binary!(Sub, sub, -=);
lanes_binary!(Mul, mul, *=);
lanes_binary!(Div, div, /=);

impl<const W: usize> Neg for Lanes<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = -*v;
        }
        Lanes(out)
    }
}

/// One boolean per lane of a [`Lanes`], stored as a 64-bit integer per lane (`-1` = true,
/// `0` = false) so that it has the layout of a SIMD comparison result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LaneMask<const W: usize>(pub [i64; W]);

impl<const W: usize> LaneMask<W> {
    /// Lane `l` set to `f(l)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> Self {
        LaneMask(std::array::from_fn(|l| -i64::from(f(l))))
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn get(&self, l: usize) -> bool {
        self.0[l] != 0
    }
}

impl<const W: usize> BitAnd for LaneMask<W> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        let mut out = self.0;
        for i in 0..W {
            out[i] &= other.0[i];
        }
        LaneMask(out)
    }
}

impl<const W: usize> BitOr for LaneMask<W> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, other: Self) -> Self {
        let mut out = self.0;
        for i in 0..W {
            out[i] |= other.0[i];
        }
        LaneMask(out)
    }
}

impl<const W: usize> Not for LaneMask<W> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let mut out = self.0;
        for m in &mut out {
            *m = !*m;
        }
        LaneMask(out)
    }
}

macro_rules! lanes_compare {
    ($method:ident, $op:tt) => {
        #[inline(always)]
        fn $method(self, other: Self) -> LaneMask<W> {
            let mut out = [0; W];
            for i in 0..W {
                out[i] = -i64::from(self.0[i] $op other.0[i]);
            }
            LaneMask(out)
        }
    };
}

impl<const W: usize> Lane for Lanes<W> {
    type Mask = LaneMask<W>;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; W])
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        let mut out = self.0;
        for i in 0..W {
            out[i] = f64::mul_add(out[i], a.0[i], b.0[i]);
        }
        Lanes(out)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = v.sqrt();
        }
        Lanes(out)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = v.abs();
        }
        Lanes(out)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        let mut out = self.0;
        for i in 0..W {
            out[i] = out[i].copysign(sign.0[i]);
        }
        Lanes(out)
    }
    lanes_compare!(lt, <);
    lanes_compare!(le, <=);
    lanes_compare!(gt, >);
    lanes_compare!(ge, >=);
    lanes_compare!(eq, ==);
    #[inline(always)]
    fn sign_negative(self) -> LaneMask<W> {
        let mut out = [0; W];
        for i in 0..W {
            // The sign bit spread over the lane: -1 when set, 0 otherwise.
            out[i] = (self.0[i].to_bits() as i64) >> 63;
        }
        LaneMask(out)
    }
    #[inline(always)]
    fn select(mask: LaneMask<W>, a: Self, b: Self) -> Self {
        let mut out = b.0;
        for i in 0..W {
            out[i] = if mask.0[i] != 0 { a.0[i] } else { b.0[i] };
        }
        Lanes(out)
    }
    #[inline(always)]
    fn mask_splat(value: bool) -> LaneMask<W> {
        LaneMask([-i64::from(value); W])
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// `|a - b|` in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        let exponent = f64::from_bits(b.abs().to_bits() & 0x7ff0_0000_0000_0000);
        (a - b).abs() / (exponent * f64::EPSILON).max(5e-324)
    }

    /// [`ulps`], or `|a - b|` over the machine epsilon where that is smaller: a sine or cosine
    /// near zero is held to an absolute error, its ulp there being far below its argument's.
    pub(crate) fn sin_cos_ulps(a: f64, b: f64) -> f64 {
        ulps(a, b).min((a - b).abs() / f64::EPSILON)
    }

    #[test]
    fn special_values_match_std() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1e300,
            -1e300,
            f64::MAX,
            -f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.414_213_562_373_095_03,
            2.414_213_562_373_095,
        ];
        for &y in &specials {
            for &x in &specials {
                let ours = atan2(y, x);
                let std = y.atan2(x);
                assert!(
                    ours.to_bits() == std.to_bits() || ulps(ours, std) <= 3.0,
                    "atan2({y:e}, {x:e}) = {ours:e}, std {std:e}"
                );
                assert_eq!(
                    ours.is_sign_negative(),
                    std.is_sign_negative(),
                    "sign of atan2({y:e}, {x:e})"
                );
            }
        }
        assert!(atan2(f64::NAN, 1.0).is_nan());
        assert!(atan2(1.0, f64::NAN).is_nan());
        assert!(atan2(0.0, f64::NAN).is_nan());
        assert_eq!(atan2(0.0, -0.0), PI);
        assert_eq!(atan2(-0.0, -0.0), -PI);
        assert_eq!(atan2(-0.0, 0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(atan2(f64::INFINITY, f64::INFINITY), FRAC_PI_4);
    }

    #[test]
    fn lanes_and_scalar_agree_bit_for_bit_and_atan2_is_odd() {
        let mut state = 0x1234_5678_9abc_def0_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..10_000 {
            let y: [f64; 8] = std::array::from_fn(|_| next());
            let x: [f64; 8] = std::array::from_fn(|_| next());
            let v = atan2_lanes(Lanes(y), Lanes(x));
            for i in 0..8 {
                assert_eq!(v.0[i].to_bits(), atan2(y[i], x[i]).to_bits());
                assert_eq!((-atan2(y[i], x[i])).to_bits(), atan2(-y[i], x[i]).to_bits());
            }
        }
    }

    #[test]
    fn random_inputs_are_within_three_ulps_of_std() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut worst_abs = 0.0f64;
        let mut worst_ulps = 0.0f64;
        for i in 0..2_000_000u32 {
            let (y, x) = match i % 4 {
                // Uniform in the square.
                0 => {
                    let a = (next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
                    let b = (next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
                    (a, b)
                }
                // On the unit circle, as the IK's sine/cosine pairs.
                1 => {
                    let t = (next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * PI - PI;
                    t.sin_cos()
                }
                // Any finite bit patterns (all magnitudes, subnormals included).
                2 => loop {
                    let a = f64::from_bits(next());
                    let b = f64::from_bits(next());
                    if a.is_finite() && b.is_finite() {
                        break (a, b);
                    }
                },
                // Near the reduction boundaries and the axes.
                _ => {
                    let k = [0.0, TAN_PI_8, 1.0, 1.0 / TAN_PI_8, 1e8, 1e-8][(next() % 6) as usize];
                    let e = ((next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e-12;
                    let s = if next() % 2 == 0 { 1.0 } else { -1.0 };
                    let c = if next() % 2 == 0 { 1.0 } else { -1.0 };
                    (s * (k + e), c)
                }
            };
            let ours = atan2(y, x);
            let std = y.atan2(x);
            let abs = (ours - std).abs();
            worst_abs = worst_abs.max(abs);
            if std != 0.0 {
                worst_ulps = worst_ulps.max(ulps(ours, std));
            }
        }
        assert!(worst_abs <= 4.5e-16, "worst absolute error {worst_abs:e}");
        assert!(worst_ulps <= 3.0, "worst error {worst_ulps} ulps");
    }

    #[test]
    fn sin_cos6_is_within_one_ulp_of_libm() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut worst, mut worst_abs) = (0.0_f64, 0.0_f64);
        for round in 0..200_000 {
            let scale = [1e-8, 1.0, 4.0, 30.0, 1e3, 9e4][round % 6];
            let x: [f64; 6] = std::array::from_fn(|_| (next() * 2.0 - 1.0) * scale);
            let (s, c) = sin_cos6(&x);
            for j in 0..6 {
                let (ls, lc) = x[j].sin_cos();
                worst_abs = worst_abs.max((s[j] - ls).abs()).max((c[j] - lc).abs());
                worst = worst
                    .max(sin_cos_ulps(s[j], ls))
                    .max(sin_cos_ulps(c[j], lc));
            }
        }
        assert!(worst <= 1.0, "worst error {worst} ulps");
        assert!(worst_abs <= 2.3e-16, "worst absolute error {worst_abs:e}");
        let special = [0.0, -0.0, f64::NAN, f64::INFINITY, 1e5, -3e7, 1e300];
        let x: [f64; 6] = std::array::from_fn(|j| special[j + 1]);
        let (s, c) = sin_cos6(&x);
        for j in 0..6 {
            let (ls, lc) = x[j].sin_cos();
            assert!(s[j].to_bits() == ls.to_bits() || (s[j].is_nan() && ls.is_nan()));
            assert!(c[j].to_bits() == lc.to_bits() || (c[j].is_nan() && lc.is_nan()));
        }
        assert_eq!(sin_cos6(&[0.0; 6]), ([0.0; 6], [1.0; 6]));
    }
}
