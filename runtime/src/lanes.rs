//! Lane access for the scalar types the simulation runs on (docs/method.md §4: the swarm's
//! candidates are simulated in SIMD batches through the generic generated code).
//!
//! [`generated::Scalar`] is all the generated kernels need; the simulation also
//! has to put different values into the lanes (one candidate gain per lane) and
//! read them back (costs, errors, divergence checks). [`Lanes`] adds exactly that.

use generated::Scalar;
use wide::f64x4;

/// The widest batch any [`Lanes`] type has; lane buffers are sized by it.
pub const MAX_LANES: usize = 8;

/// A [`Scalar`] whose lanes can be written and read one by one.
pub trait Lanes: Scalar + Send + Sync {
    /// The value `values[i]` in lane `i`; `values` has at least `Self::LANES` entries.
    fn from_lanes(values: &[f64]) -> Self;
    /// All lanes, in the first `Self::LANES` entries of the result.
    fn to_lanes(self) -> [f64; MAX_LANES];
    /// Lane-wise absolute value.
    fn abs(self) -> Self;
    /// Lane-wise maximum of two values that are not NaN.
    fn max(self, other: Self) -> Self;
    /// Whether every lane of every value has `|x| <= limit` (false for NaN).
    fn all_within(values: &[Self], limit: f64) -> bool;
}

impl Lanes for f64 {
    #[inline(always)]
    fn from_lanes(values: &[f64]) -> Self {
        values[0]
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; MAX_LANES] {
        let mut out = [0.0; MAX_LANES];
        out[0] = self;
        out
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn all_within(values: &[Self], limit: f64) -> bool {
        values.iter().all(|x| x.abs() <= limit)
    }
}

impl Lanes for f64x4 {
    #[inline(always)]
    fn from_lanes(values: &[f64]) -> Self {
        f64x4::from([values[0], values[1], values[2], values[3]])
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; MAX_LANES] {
        let mut out = [0.0; MAX_LANES];
        out[..4].copy_from_slice(&self.to_array());
        out
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64x4::max(self, other)
    }
    #[inline(always)]
    fn all_within(values: &[Self], limit: f64) -> bool {
        let limit = f64x4::splat(limit);
        let mut inside = f64x4::splat(f64::from_bits(u64::MAX));
        for &x in values {
            // ordered comparison: NaN lanes are outside
            inside &= f64x4::abs(x).simd_le(limit);
        }
        inside.all()
    }
}

/// Eight `f64` lanes (AVX-512 where the target has it), for the generated code.
///
/// A local newtype because [`Scalar`] is implemented by `generated` only for
/// `f64x4`; the trait needs nothing but arithmetic, `sin_cos` and `sqrt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F64x8(pub wide::f64x8);

macro_rules! binary_ops {
    ($($trait:ident $method:ident $assign_trait:ident $assign:ident),*) => {$(
        impl core::ops::$trait for F64x8 {
            type Output = F64x8;
            #[inline(always)]
            fn $method(self, rhs: F64x8) -> F64x8 {
                F64x8(core::ops::$trait::$method(self.0, rhs.0))
            }
        }
        impl core::ops::$assign_trait for F64x8 {
            #[inline(always)]
            fn $assign(&mut self, rhs: F64x8) {
                self.0 = core::ops::$trait::$method(self.0, rhs.0);
            }
        }
    )*};
}
binary_ops!(Add add AddAssign add_assign, Sub sub SubAssign sub_assign, Mul mul MulAssign mul_assign, Div div DivAssign div_assign);

impl core::ops::Neg for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn neg(self) -> F64x8 {
        F64x8(-self.0)
    }
}

impl Scalar for F64x8 {
    const LANES: usize = 8;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        F64x8(wide::f64x8::splat(x))
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.0.sin_cos();
        (F64x8(s), F64x8(c))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x8(self.0.sqrt())
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        F64x8(self.0.mul_add(a.0, b.0))
    }
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        F64x8(self.0.mul_sub(a.0, b.0))
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        F64x8(self.0.mul_neg_add(a.0, b.0))
    }
}

impl Lanes for F64x8 {
    #[inline(always)]
    fn from_lanes(values: &[f64]) -> Self {
        let mut lanes = [0.0; 8];
        lanes.copy_from_slice(&values[..8]);
        F64x8(wide::f64x8::from(lanes))
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; MAX_LANES] {
        self.0.to_array()
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F64x8(self.0.abs())
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        F64x8(self.0.max(other.0))
    }
    #[inline(always)]
    fn all_within(values: &[Self], limit: f64) -> bool {
        let limit = wide::f64x8::splat(limit);
        let mut inside = wide::f64x8::splat(f64::from_bits(u64::MAX));
        for x in values {
            inside &= x.0.abs().simd_le(limit);
        }
        inside.all()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_trip_and_stay_independent() {
        let x = f64x4::from_lanes(&[1.0, -2.0, 3.5, -0.25]);
        assert_eq!(x.to_lanes()[..4], [1.0, -2.0, 3.5, -0.25]);
        assert_eq!(Lanes::abs(x).to_lanes()[..4], [1.0, 2.0, 3.5, 0.25]);
        let y = f64x4::from_lanes(&[0.0, -3.0, 4.0, 1.0]);
        assert_eq!(Lanes::max(x, y).to_lanes()[..4], [1.0, -2.0, 4.0, 1.0]);
        let wide8 = F64x8::from_lanes(&[1.0, -2.0, 3.0, 4.0, 5.0, 6.0, 7.0, f64::NAN]);
        assert_eq!(wide8.to_lanes()[..7], [1.0, -2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        assert!(!F64x8::all_within(&[wide8], 100.0));
        assert!(F64x8::all_within(&[F64x8::from_f64(-2.0)], 2.0));
        assert_eq!(f64::from_lanes(&[7.0]).to_lanes()[0], 7.0);
        assert!(f64x4::all_within(&[x, y], 4.0));
        assert!(!f64x4::all_within(&[x, y], 3.9));
        let nan = f64x4::from_lanes(&[0.0, f64::NAN, 0.0, 0.0]);
        assert!(!f64x4::all_within(&[x, nan], 10.0));
        let inf = f64x4::from_lanes(&[0.0, 0.0, 0.0, f64::INFINITY]);
        assert!(!f64x4::all_within(&[inf], 1e300));
        assert!(f64::all_within(&[1.0, -2.0], 2.0) && !f64::all_within(&[f64::NAN], 1.0));
    }

    #[test]
    fn simd_sin_cos_lane_matches_the_same_lane_computed_alone() {
        // The swarm's best particle is re-simulated in lane 0 for its record: every
        // lane must compute exactly what it would compute with other neighbours.
        let values = [0.3, -1.2, 2.9, 0.0];
        let (s, c) = f64x4::from_lanes(&values).sin_cos();
        for (i, &v) in values.iter().enumerate() {
            let (s1, c1) = f64x4::splat(v).sin_cos();
            assert_eq!(s.to_lanes()[i].to_bits(), s1.to_lanes()[0].to_bits());
            assert_eq!(c.to_lanes()[i].to_bits(), c1.to_lanes()[0].to_bits());
            assert!((s.to_lanes()[i] - v.sin()).abs() < 1e-15);
        }
    }
}
