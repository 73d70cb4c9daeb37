//! Four `f64` lanes in one AVX register, for the loops whose lanes LLVM does not keep in vector
//! registers when they are arrays (the calibrated IK's Newton iterations, where the array form
//! compiled to lane-by-lane branches and memory traffic).
//!
//! Each operation is the IEEE operation of [`super::Lanes`] on the same lane (no contraction
//! of multiplies and adds), so a computation gives the same bits in either form.
//!
//! Safety: the intrinsics need AVX2 and FMA. A value of these types is made only inside code
//! compiled with `#[target_feature(enable = "avx2,fma")]`, which is entered only after
//! [`super::has_avx2_fma`] (the callers' contract); the operations are `#[inline(always)]` so
//! they compile into that code.

use std::arch::x86_64::{
    __m256d, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm256_add_pd,
    _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_pd, _mm256_castpd_si256, _mm256_castsi256_pd,
    _mm256_cmp_pd, _mm256_cmpgt_epi64, _mm256_div_pd, _mm256_fmadd_pd, _mm256_loadu_pd,
    _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_set_epi64x, _mm256_set1_epi64x,
    _mm256_set1_pd, _mm256_setzero_si256, _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_sub_pd,
    _mm256_xor_pd,
};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use super::{Lane, LaneArray};

/// Four lanes in a 256-bit register.
#[derive(Debug, Clone, Copy)]
pub(crate) struct F64x4(__m256d);

/// One boolean per lane of an [`F64x4`]: all ones (true) or all zeros, as comparisons give.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mask64x4(__m256d);

macro_rules! binary {
    ($type:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for $type {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                // SAFETY: see the module's documentation.
                $type(unsafe { $intrinsic(self.0, other.0) })
            }
        }
    };
}
binary!(F64x4, Add, add, _mm256_add_pd);
binary!(F64x4, Sub, sub, _mm256_sub_pd);
binary!(F64x4, Mul, mul, _mm256_mul_pd);
binary!(F64x4, Div, div, _mm256_div_pd);
binary!(Mask64x4, BitAnd, bitand, _mm256_and_pd);
binary!(Mask64x4, BitOr, bitor, _mm256_or_pd);

/// The sign bit of every lane.
#[inline(always)]
fn sign_bits() -> __m256d {
    // SAFETY: see the module's documentation.
    unsafe { _mm256_set1_pd(-0.0) }
}

impl Neg for F64x4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_xor_pd(self.0, sign_bits()) })
    }
}

impl Not for Mask64x4 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        // SAFETY: see the module's documentation.
        Mask64x4(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
}

macro_rules! compare {
    ($method:ident, $predicate:ident) => {
        #[inline(always)]
        fn $method(self, other: Self) -> Mask64x4 {
            // SAFETY: see the module's documentation. Ordered, non-signalling predicates: false
            // where either side is NaN, as Rust's comparisons.
            Mask64x4(unsafe { _mm256_cmp_pd::<$predicate>(self.0, other.0) })
        }
    };
}

impl Lane for F64x4 {
    type Mask = Mask64x4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_fmadd_pd(self.0, a.0, b.0) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe { _mm256_andnot_pd(sign_bits(), self.0) })
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x4(unsafe {
            _mm256_or_pd(
                _mm256_andnot_pd(sign_bits(), self.0),
                _mm256_and_pd(sign_bits(), sign.0),
            )
        })
    }
    compare!(lt, _CMP_LT_OQ);
    compare!(le, _CMP_LE_OQ);
    compare!(gt, _CMP_GT_OQ);
    compare!(ge, _CMP_GE_OQ);
    compare!(eq, _CMP_EQ_OQ);
    #[inline(always)]
    fn sign_negative(self) -> Mask64x4 {
        // SAFETY: see the module's documentation. A lane read as an integer is negative exactly
        // when its sign bit is set.
        Mask64x4(unsafe {
            _mm256_castsi256_pd(_mm256_cmpgt_epi64(
                _mm256_setzero_si256(),
                _mm256_castpd_si256(self.0),
            ))
        })
    }
    #[inline(always)]
    fn select(mask: Mask64x4, a: Self, b: Self) -> Self {
        // SAFETY: see the module's documentation. `blendv` takes its second operand where the
        // mask's top bit is set; a mask's lanes are all ones or all zeros.
        F64x4(unsafe { _mm256_blendv_pd(b.0, a.0, mask.0) })
    }
    #[inline(always)]
    fn mask_splat(value: bool) -> Mask64x4 {
        // SAFETY: see the module's documentation.
        Mask64x4(unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(-i64::from(value))) })
    }
}

impl LaneArray<4> for F64x4 {
    #[inline(always)]
    fn from_array(values: [f64; 4]) -> Self {
        // SAFETY: see the module's documentation; the load reads the four values of the array.
        F64x4(unsafe { _mm256_loadu_pd(values.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: see the module's documentation; the store writes the four values of `out`.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
    #[inline(always)]
    fn mask_bits(mask: Mask64x4) -> u32 {
        // SAFETY: see the module's documentation.
        (unsafe { _mm256_movemask_pd(mask.0) }) as u32
    }
    #[inline(always)]
    fn mask_from_bits(bits: u32) -> Mask64x4 {
        let lane = |l: u32| -i64::from(bits >> l & 1 == 1);
        // SAFETY: see the module's documentation.
        Mask64x4(unsafe {
            _mm256_castsi256_pd(_mm256_set_epi64x(lane(3), lane(2), lane(1), lane(0)))
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fastmath::Lanes;
    use rand::{RngExt, SeedableRng};

    const SPECIAL: [f64; 10] = [
        0.0,
        -0.0,
        1.0,
        -2.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -f64::NAN,
        f64::MIN_POSITIVE,
        1e300,
    ];

    /// Every operation of a lane type on `a`, `b` and `c`, as bits.
    pub(crate) fn results<V: LaneArray<W>, const W: usize>(
        a: [f64; W],
        b: [f64; W],
        c: [f64; W],
    ) -> Vec<[u64; W]> {
        let (x, y, z) = (V::from_array(a), V::from_array(b), V::from_array(c));
        let bits = |v: V| v.to_array().map(f64::to_bits);
        let mask = |m: V::Mask| {
            let m = V::mask_bits(m);
            std::array::from_fn(|l| u64::from(m >> l & 1))
        };
        vec![
            bits(x + y),
            bits(x - y),
            bits(x * y),
            bits(x / y),
            bits(-x),
            bits(x.mul_add(y, z)),
            bits(x.sqrt()),
            bits(x.abs()),
            bits(x.copysign(y)),
            mask(x.lt(y)),
            mask(x.le(y)),
            mask(x.gt(y)),
            mask(x.ge(y)),
            mask(x.eq(y)),
            mask(x.sign_negative()),
            mask(!x.lt(y) | x.eq(z) & y.gt(z)),
            bits(V::select(x.lt(y), x, z)),
            mask(V::mask_from_bits(V::mask_bits(x.le(z)))),
            mask(V::mask_splat(true)),
            mask(V::mask_splat(false)),
            bits(V::splat(a[1])),
        ]
    }

    /// Checks that `registers` (a register lane type's [`results`] on random and special inputs)
    /// gives the bits of [`Lanes<W>`], over 20,000 draws.
    pub(crate) fn assert_same_bits_as_arrays<const W: usize>(
        registers: impl Fn([f64; W], [f64; W], [f64; W]) -> Vec<[u64; W]>,
    ) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let pick = |rng: &mut rand_chacha::ChaCha8Rng| -> [f64; W] {
            std::array::from_fn(|_| {
                if rng.random_range(0..4) == 0 {
                    SPECIAL[rng.random_range(0..SPECIAL.len())]
                } else {
                    rng.random_range(-10.0..10.0)
                }
            })
        };
        for _ in 0..20_000 {
            let (a, b, c) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
            let from_registers = registers(a, b, c);
            let arrays = results::<Lanes<W>, W>(a, b, c);
            for (k, (r, w)) in from_registers.iter().zip(&arrays).enumerate() {
                // NaN payloads may differ between the two; a NaN must stay a NaN.
                for l in 0..W {
                    let (r, w) = (f64::from_bits(r[l]), f64::from_bits(w[l]));
                    assert!(
                        r.to_bits() == w.to_bits() || (r.is_nan() && w.is_nan()),
                        "operation {k}, lane {l}: {a:?} {b:?} {c:?}: {r} vs {w}"
                    );
                }
            }
        }
    }

    #[target_feature(enable = "avx2,fma")]
    fn register_results(a: [f64; 4], b: [f64; 4], c: [f64; 4]) -> Vec<[u64; 4]> {
        results::<F64x4, 4>(a, b, c)
    }

    #[test]
    fn every_operation_gives_the_bits_of_the_array_lanes() {
        if !crate::fastmath::has_avx2_fma() {
            return;
        }
        // SAFETY: the CPU has AVX2 and FMA, checked above.
        assert_same_bits_as_arrays(|a, b, c| unsafe { register_results(a, b, c) });
    }
}
