//! Lane access for the scalar types the simulation runs on (SPEC §4: the swarm's
//! candidates are simulated in SIMD batches through the generic generated code).
//!
//! [`generated::Scalar`] is all the generated kernels need; the simulation also
//! has to put different values into the lanes (one candidate gain per lane) and
//! read them back (costs, errors, divergence checks). [`Lanes`] adds exactly that.

use generated::Scalar;
use wide::f64x4;

/// The widest batch any [`Lanes`] type has; lane buffers are sized by it.
pub const MAX_LANES: usize = 4;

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
}

impl Lanes for f64 {
    #[inline(always)]
    fn from_lanes(values: &[f64]) -> Self {
        values[0]
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; MAX_LANES] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

impl Lanes for f64x4 {
    #[inline(always)]
    fn from_lanes(values: &[f64]) -> Self {
        f64x4::from([values[0], values[1], values[2], values[3]])
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; MAX_LANES] {
        self.to_array()
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64x4::max(self, other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_trip_and_stay_independent() {
        let x = f64x4::from_lanes(&[1.0, -2.0, 3.5, -0.25]);
        assert_eq!(x.to_lanes(), [1.0, -2.0, 3.5, -0.25]);
        assert_eq!(Lanes::abs(x).to_lanes(), [1.0, 2.0, 3.5, 0.25]);
        let y = f64x4::from_lanes(&[0.0, -3.0, 4.0, 1.0]);
        assert_eq!(Lanes::max(x, y).to_lanes(), [1.0, -2.0, 4.0, 1.0]);
        assert_eq!(f64::from_lanes(&[7.0]).to_lanes()[0], 7.0);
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
