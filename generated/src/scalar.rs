//! The scalar abstraction the generated kernels are written against.
//!
//! Every generated function is generic over `S: Scalar`, so the same code runs on
//! `f64`, `f32`, and SIMD lanes (`wide::f64x4`, `wide::f32x8`) that evaluate a
//! batch of states or parameter sets in one call.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A number type the generated kernels run on: `f64`, `f32`, SIMD lanes or a dual number.
pub trait Scalar:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// Number of independent lanes (1 for plain floats).
    const LANES: usize;
    /// The constant `x` in every lane.
    fn from_f64(x: f64) -> Self;
    /// `(sin self, cos self)`, lane by lane.
    fn sin_cos(self) -> (Self, Self);
    /// The square root, lane by lane.
    fn sqrt(self) -> Self;
    /// `sin` and `cos` of several values at once (the generated kernels call this
    /// once with every joint angle they need, so a type can vectorise it).
    #[inline(always)]
    fn sin_cos_array<const K: usize>(x: [Self; K]) -> ([Self; K], [Self; K]) {
        let mut sin = x;
        let mut cos = x;
        for k in 0..K {
            (sin[k], cos[k]) = x[k].sin_cos();
        }
        (sin, cos)
    }
    /// `self * a + b`, fused (one rounding) where the target has FMA.
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    /// `self * a - b`, fused where the target has FMA.
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        self * a - b
    }
    /// `b - self * a`, fused where the target has FMA.
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        b - self * a
    }
    #[inline(always)]
    /// `0` in every lane.
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    #[inline(always)]
    /// `1` in every lane.
    fn one() -> Self {
        Self::from_f64(1.0)
    }
}

impl Scalar for f64 {
    const LANES: usize = 1;
    /// All angles in one `wide::f64x4` / `f64x8` evaluation (within 1 ulp of
    /// `f64::sin_cos`) instead of one libm call each. A single angle takes the
    /// same path, so an angle's sin/cos does not depend on which others are
    /// computed with it (`RobotModel::joint_trig` relies on that).
    #[inline(always)]
    fn sin_cos_array<const K: usize>(x: [Self; K]) -> ([Self; K], [Self; K]) {
        let mut sin = [0.0; K];
        let mut cos = [0.0; K];
        if K > 4 {
            // one 8-lane evaluation (AVX-512 where the target has it)
            let mut start = 0;
            while start < K {
                let len = (K - start).min(8);
                let mut lanes = [0.0; 8];
                lanes[..len].copy_from_slice(&x[start..start + len]);
                let (s, c) = wide::f64x8::from(lanes).sin_cos();
                sin[start..start + len].copy_from_slice(&s.to_array()[..len]);
                cos[start..start + len].copy_from_slice(&c.to_array()[..len]);
                start += 8;
            }
            return (sin, cos);
        }
        let mut lanes = [0.0; 4];
        lanes[..K].copy_from_slice(&x);
        let (s, c) = wide::f64x4::from(lanes).sin_cos();
        sin.copy_from_slice(&s.to_array()[..K]);
        cos.copy_from_slice(&c.to_array()[..K]);
        (sin, cos)
    }
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[cfg(target_feature = "fma")]
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, b)
    }
    #[cfg(target_feature = "fma")]
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        f64::mul_add(self, a, -b)
    }
    #[cfg(target_feature = "fma")]
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        f64::mul_add(-self, a, b)
    }
}

impl Scalar for f32 {
    const LANES: usize = 1;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f32::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[cfg(target_feature = "fma")]
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
    #[cfg(target_feature = "fma")]
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, -b)
    }
    #[cfg(target_feature = "fma")]
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(-self, a, b)
    }
}

impl Scalar for wide::f64x4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        wide::f64x4::splat(x)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        wide::f64x4::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        wide::f64x4::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        wide::f64x4::mul_add(self, a, b)
    }
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        wide::f64x4::mul_sub(self, a, b)
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        wide::f64x4::mul_neg_add(self, a, b)
    }
}

impl Scalar for wide::f32x8 {
    const LANES: usize = 8;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        wide::f32x8::splat(x as f32)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        wide::f32x8::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        wide::f32x8::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        wide::f32x8::mul_add(self, a, b)
    }
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        wide::f32x8::mul_sub(self, a, b)
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        wide::f32x8::mul_neg_add(self, a, b)
    }
}
