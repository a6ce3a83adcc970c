//! Forward-mode dual numbers (docs/method.md §4.10): a value and `K` partial derivatives,
//! carried through the generated kernels and the runtime's own control and integration
//! code unchanged, because [`Dual`] is a [`generated::Scalar`] (and a one-lane
//! [`crate::lanes::Lanes`]).
//!
//! Every operation applies the chain rule to the partials: `(a, a') · (b, b') =
//! (a b, a' b + a b')`, `sin (a, a') = (sin a, cos a · a')`, `sqrt (a, a') = (√a, a' / (2√a))`.
//! The value is computed by exactly the `f64` operations the plain simulation does
//! (the fused `mul_add` family included), so a dual's value is bit for bit the `f64`
//! result and its partials are the exact derivatives of that computation (up to
//! rounding).

use crate::lanes::{Lanes, MAX_LANES};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use generated::Scalar;

/// A value with `K` partial derivatives, `∂value/∂p_i` in `partials[i]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const K: usize> {
    /// The value.
    pub value: f64,
    /// The partial derivatives with respect to the `K` seeded inputs.
    pub partials: [f64; K],
}

impl<const K: usize> Dual<K> {
    /// A constant: every partial zero.
    #[inline(always)]
    pub fn constant(value: f64) -> Self {
        Dual {
            value,
            partials: [0.0; K],
        }
    }

    /// The input `p_index` itself: partial 1 at `index`, 0 elsewhere.
    #[inline(always)]
    pub fn variable(value: f64, index: usize) -> Self {
        let mut partials = [0.0; K];
        partials[index] = 1.0;
        Dual { value, partials }
    }

    /// The chain rule for a function of one argument: its `value` and its derivative
    /// `slope` there, times the argument's `partials`.
    #[inline(always)]
    fn chain(value: f64, slope: f64, partials: &[f64; K]) -> Self {
        Dual {
            value,
            partials: partials.map(|p| slope * p),
        }
    }
}

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        Dual {
            value: self.value + rhs.value,
            partials: std::array::from_fn(|i| self.partials[i] + rhs.partials[i]),
        }
    }
}

impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, rhs: Self) -> Self {
        Dual {
            value: self.value - rhs.value,
            partials: std::array::from_fn(|i| self.partials[i] - rhs.partials[i]),
        }
    }
}

// the product and quotient rules add and subtract partials
#[allow(clippy::suspicious_arithmetic_impl)]
impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, rhs: Self) -> Self {
        Dual {
            value: self.value * rhs.value,
            partials: std::array::from_fn(|i| {
                self.partials[i] * rhs.value + self.value * rhs.partials[i]
            }),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl<const K: usize> Div for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, rhs: Self) -> Self {
        let value = self.value / rhs.value;
        // (a/b)' = (a' - (a/b) b') / b
        Dual {
            value,
            partials: std::array::from_fn(|i| {
                (self.partials[i] - value * rhs.partials[i]) / rhs.value
            }),
        }
    }
}

impl<const K: usize> Neg for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Dual {
            value: -self.value,
            partials: self.partials.map(|p| -p),
        }
    }
}

macro_rules! assign_ops {
    ($($assign_trait:ident $assign:ident $op:tt),*) => {$(
        impl<const K: usize> $assign_trait for Dual<K> {
            #[inline(always)]
            fn $assign(&mut self, rhs: Self) {
                *self = *self $op rhs;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl<const K: usize> Scalar for Dual<K> {
    const LANES: usize = 1;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        Dual::constant(x)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        // the values through the same path as `f64`'s (one lane of `sin_cos_array`)
        let (sin, cos) = f64::sin_cos_array([self.value]);
        (
            Dual::chain(sin[0], cos[0], &self.partials),
            Dual::chain(cos[0], -sin[0], &self.partials),
        )
    }
    #[inline(always)]
    fn sin_cos_array<const M: usize>(x: [Self; M]) -> ([Self; M], [Self; M]) {
        let (sin, cos) = f64::sin_cos_array(x.map(|d| d.value));
        (
            std::array::from_fn(|k| Dual::chain(sin[k], cos[k], &x[k].partials)),
            std::array::from_fn(|k| Dual::chain(cos[k], -sin[k], &x[k].partials)),
        )
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let root = self.value.sqrt();
        Dual::chain(root, 0.5 / root, &self.partials)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Dual {
            value: Scalar::mul_add(self.value, a.value, b.value),
            partials: std::array::from_fn(|i| {
                self.partials[i] * a.value + self.value * a.partials[i] + b.partials[i]
            }),
        }
    }
    #[inline(always)]
    fn mul_sub(self, a: Self, b: Self) -> Self {
        Dual {
            value: Scalar::mul_sub(self.value, a.value, b.value),
            partials: std::array::from_fn(|i| {
                self.partials[i] * a.value + self.value * a.partials[i] - b.partials[i]
            }),
        }
    }
    #[inline(always)]
    fn neg_mul_add(self, a: Self, b: Self) -> Self {
        Dual {
            value: Scalar::neg_mul_add(self.value, a.value, b.value),
            partials: std::array::from_fn(|i| {
                b.partials[i] - self.partials[i] * a.value - self.value * a.partials[i]
            }),
        }
    }
}

/// One lane, the value. Lets the runtime's integrators run on duals; the adaptive
/// one chooses its steps from the values, so its partials are those of the
/// computation with the step sizes it chose.
impl<const K: usize> Lanes for Dual<K> {
    #[inline(always)]
    fn from_lanes(values: &[f64]) -> Self {
        Dual::constant(values[0])
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; MAX_LANES] {
        let mut out = [0.0; MAX_LANES];
        out[0] = self.value;
        out
    }
    #[inline(always)]
    fn abs(self) -> Self {
        if self.value < 0.0 {
            -self
        } else {
            self
        }
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if other.value > self.value {
            other
        } else {
            self
        }
    }
    #[inline(always)]
    fn all_within(values: &[Self], limit: f64) -> bool {
        values.iter().all(|x| x.value.abs() <= limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn products_quotients_and_sums_follow_the_calculus_rules() {
        // f(x, y) = (x y + x) / (y - 3) at (2, 5): ∂f/∂x = (y + 1)/(y - 3) = 3,
        // ∂f/∂y = (x (y - 3) - (x y + x)) / (y - 3)² = (4 - 12) / 4 = -2
        let x = Dual::<2>::variable(2.0, 0);
        let y = Dual::<2>::variable(5.0, 1);
        let f = (x * y + x) / (y - Dual::from_f64(3.0));
        assert_eq!(f.value, 6.0);
        assert!(close(f.partials[0], 3.0, 1e-15) && close(f.partials[1], -2.0, 1e-15));
        let mut g = -x;
        g += y;
        g *= y;
        g -= x;
        g /= x; // ((y - x) y - x) / x: ∂/∂x = -y/x - (y - x) y / x² = -2.5 - 3.75
        assert!(close(g.value, 6.5, 1e-15));
        assert!(close(g.partials[0], -6.25, 1e-15));
        // ∂/∂y = (2 y - x) / x = 4
        assert!(close(g.partials[1], 4.0, 1e-15));
    }

    #[test]
    fn sin_cos_sqrt_and_fused_ops_have_their_closed_form_derivatives() {
        for &v in &[-2.7, -0.3, 0.0, 0.9, 3.1] {
            let x = Dual::<1>::variable(v, 0);
            let (s, c) = x.sin_cos();
            assert_eq!(s.value.to_bits(), f64::sin_cos_array([v]).0[0].to_bits());
            assert!(close(s.partials[0], v.cos(), 1e-15));
            assert!(close(c.partials[0], -v.sin(), 1e-15));
            // sin(3x)^2 through the array path: derivative 6 sin(3x) cos(3x)
            let (s3, _) = Dual::sin_cos_array([x * Dual::from_f64(3.0)]);
            let square = s3[0] * s3[0];
            assert!(close(
                square.partials[0],
                6.0 * (3.0 * v).sin() * (3.0 * v).cos(),
                1e-14
            ));
        }
        for &v in &[1e-4, 0.5, 2.0, 1e6] {
            let r = Dual::<1>::variable(v, 0).sqrt();
            assert_eq!(r.value, v.sqrt());
            assert!(close(r.partials[0], 0.5 / v.sqrt(), 1e-15));
        }
        let (a, b, c) = (
            Dual::<3>::variable(1.5, 0),
            Dual::<3>::variable(-2.0, 1),
            Dual::<3>::variable(0.25, 2),
        );
        let fma = a.mul_add(b, c); // a b + c
        assert_eq!(fma.partials, [-2.0, 1.5, 1.0]);
        let fms = a.mul_sub(b, c); // a b - c
        assert_eq!(fms.partials, [-2.0, 1.5, -1.0]);
        let nma = a.neg_mul_add(b, c); // c - a b
        assert_eq!(nma.partials, [2.0, -1.5, 1.0]);
        assert_eq!(nma.value, 0.25 + 3.0);
    }

    #[test]
    fn one_lane_access_reads_the_value() {
        let x = Dual::<2>::variable(-3.0, 1);
        assert_eq!(x.to_lanes()[0], -3.0);
        assert_eq!(Lanes::abs(x).partials, [0.0, -1.0]);
        let y = Dual::<2>::from_lanes(&[4.0]);
        assert_eq!(Lanes::max(x, y), y);
        assert!(Dual::all_within(&[x, y], 4.0) && !Dual::all_within(&[x, y], 3.5));
    }
}
