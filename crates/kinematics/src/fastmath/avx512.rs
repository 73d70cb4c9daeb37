//! Eight `f64` lanes in one AVX-512 register: the calibrated IK's Newton iterations run all eight
//! slots of a pose in one group where the CPU has AVX-512, half the instructions of two groups of
//! four ([`super::avx::F64x4`]).
//!
//! Each operation is the IEEE operation of [`super::Lanes`] on the same lane (no contraction
//! of multiplies and adds), so a computation gives the same bits in either form, and the same
//! bits as the four-lane form.
//!
//! Safety: the intrinsics need AVX-512F and FMA. A value of these types is made only inside code
//! compiled with `#[target_feature(enable = "avx512f,fma")]`, which is entered only after
//! [`super::has_avx512_fma`] (the callers' contract); the operations are `#[inline(always)]` so
//! they compile into that code.

use std::arch::x86_64::{
    __m512d, __mmask8, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm512_add_pd,
    _mm512_and_epi64, _mm512_andnot_epi64, _mm512_castpd_si512, _mm512_castsi512_pd,
    _mm512_cmp_pd_mask, _mm512_cmplt_epi64_mask, _mm512_div_pd, _mm512_fmadd_pd, _mm512_loadu_pd,
    _mm512_mask_blend_pd, _mm512_mul_pd, _mm512_or_epi64, _mm512_set1_epi64, _mm512_set1_pd,
    _mm512_setzero_si512, _mm512_sqrt_pd, _mm512_storeu_pd, _mm512_sub_pd, _mm512_xor_epi64,
};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use super::{Lane, LaneArray};

/// Eight lanes in a 512-bit register.
#[derive(Debug, Clone, Copy)]
pub(crate) struct F64x8(__m512d);

/// One boolean per lane of an [`F64x8`]: bit `l` of a mask register.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mask64x8(__mmask8);

macro_rules! binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for F64x8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                // SAFETY: see the module's documentation.
                F64x8(unsafe { $intrinsic(self.0, other.0) })
            }
        }
    };
}
binary!(Add, add, _mm512_add_pd);
binary!(Sub, sub, _mm512_sub_pd);
binary!(Mul, mul, _mm512_mul_pd);
binary!(Div, div, _mm512_div_pd);

impl BitAnd for Mask64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        Mask64x8(self.0 & other.0)
    }
}

impl BitOr for Mask64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, other: Self) -> Self {
        Mask64x8(self.0 | other.0)
    }
}

impl Not for Mask64x8 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Mask64x8(!self.0)
    }
}

/// The sign bit of every lane, as integers (AVX-512F's bitwise operations are on integers).
#[inline(always)]
fn sign_bits() -> std::arch::x86_64::__m512i {
    // SAFETY: see the module's documentation.
    unsafe { _mm512_set1_epi64(i64::MIN) }
}

impl Neg for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x8(unsafe {
            _mm512_castsi512_pd(_mm512_xor_epi64(_mm512_castpd_si512(self.0), sign_bits()))
        })
    }
}

macro_rules! compare {
    ($method:ident, $predicate:ident) => {
        #[inline(always)]
        fn $method(self, other: Self) -> Mask64x8 {
            // SAFETY: see the module's documentation. Ordered, non-signalling predicates: false
            // where either side is NaN, as Rust's comparisons.
            Mask64x8(unsafe { _mm512_cmp_pd_mask::<$predicate>(self.0, other.0) })
        }
    };
}

impl Lane for F64x8 {
    type Mask = Mask64x8;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module's documentation.
        F64x8(unsafe { _mm512_set1_pd(x) })
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x8(unsafe { _mm512_fmadd_pd(self.0, a.0, b.0) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x8(unsafe { _mm512_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module's documentation.
        F64x8(unsafe {
            _mm512_castsi512_pd(_mm512_andnot_epi64(
                sign_bits(),
                _mm512_castpd_si512(self.0),
            ))
        })
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        // SAFETY: see the module's documentation.
        F64x8(unsafe {
            _mm512_castsi512_pd(_mm512_or_epi64(
                _mm512_andnot_epi64(sign_bits(), _mm512_castpd_si512(self.0)),
                _mm512_and_epi64(sign_bits(), _mm512_castpd_si512(sign.0)),
            ))
        })
    }
    compare!(lt, _CMP_LT_OQ);
    compare!(le, _CMP_LE_OQ);
    compare!(gt, _CMP_GT_OQ);
    compare!(ge, _CMP_GE_OQ);
    compare!(eq, _CMP_EQ_OQ);
    #[inline(always)]
    fn sign_negative(self) -> Mask64x8 {
        // SAFETY: see the module's documentation. A lane read as an integer is negative exactly
        // when its sign bit is set.
        Mask64x8(unsafe {
            _mm512_cmplt_epi64_mask(_mm512_castpd_si512(self.0), _mm512_setzero_si512())
        })
    }
    #[inline(always)]
    fn select(mask: Mask64x8, a: Self, b: Self) -> Self {
        // SAFETY: see the module's documentation. The blend takes its second operand where the
        // mask's bit is set.
        F64x8(unsafe { _mm512_mask_blend_pd(mask.0, b.0, a.0) })
    }
    #[inline(always)]
    fn mask_splat(value: bool) -> Mask64x8 {
        Mask64x8(if value { 0xff } else { 0 })
    }
}

impl LaneArray<8> for F64x8 {
    #[inline(always)]
    fn from_array(values: [f64; 8]) -> Self {
        // SAFETY: see the module's documentation; the load reads the eight values of the array.
        F64x8(unsafe { _mm512_loadu_pd(values.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 8] {
        let mut out = [0.0; 8];
        // SAFETY: see the module's documentation; the store writes the eight values of `out`.
        unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
    #[inline(always)]
    fn mask_bits(mask: Mask64x8) -> u32 {
        u32::from(mask.0)
    }
    #[inline(always)]
    fn mask_from_bits(bits: u32) -> Mask64x8 {
        Mask64x8((bits & 0xff) as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fastmath::avx::tests::{assert_same_bits_as_arrays, results};

    #[target_feature(enable = "avx512f,fma")]
    fn register_results(a: [f64; 8], b: [f64; 8], c: [f64; 8]) -> Vec<[u64; 8]> {
        results::<F64x8, 8>(a, b, c)
    }

    #[test]
    fn every_operation_gives_the_bits_of_the_array_lanes() {
        if !crate::fastmath::has_avx512_fma() {
            return;
        }
        // SAFETY: the CPU has AVX-512F and FMA, checked above.
        assert_same_bits_as_arrays(|a, b, c| unsafe { register_results(a, b, c) });
    }
}
